#pragma once
// Private: what the stages of the progressive resampling (Alg. 3, §4.2 of Boier-Martin, Rushmeier &
// Jin, SGP 2004) share: the input M_I with its normals, the constraint flags of the current level,
// the parts of the domain a level vertex may land in, and the vertex placements of one projection.
// Header-only, internal.
#include "quadparam/domain/domain.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include "hierarchy/poly_adjacency.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace quadparam::hierarchy_detail {

//! The input M_I and its normals (filled once the options and the domain are validated).
struct InputSurface {
  const TriangleMesh& mesh;
  const SurfaceQuery& query; //!< ray / closest-point queries on mesh
  std::vector<Vec3> face_normals;
  std::vector<Vec3> vertex_normals;

  //! The input's interpolated vertex normal at barycentrics (u, v) of triangle t (not unit).
  Vec3 normal_at(int t, double u, double v) const {
    const auto& tri = mesh.triangles[t];
    return (1 - u - v) * vertex_normals[tri[0]] + u * vertex_normals[tri[1]] + v * vertex_normals[tri[2]];
  }
};

//! The current level's vertices whose place the constraints decide (§5).
struct LevelConstraints {
  std::vector<char> fixed;    //!< constraint vertex (not smoothed)
  std::vector<char> on_curve; //!< position comes from a curve
};

//! The parts of the domain a level vertex may land in (§4.2: input regions are height fields over
//! their base faces): the input triangles of the base faces that share a vertex with a base face
//! around the vertex. Unrestricted when the domain has no valid triangle_base_face map.
class DomainRegions {
public:
  DomainRegions(const Domain& domain, std::size_t n_input_triangles)
      : triangle_base_face_(domain.triangle_base_face) {
    const PolyMesh& b = domain.base;
    face_base_.resize(b.n_faces());
    for (int f = 0; f < b.n_faces(); ++f) face_base_[f] = f;
    restrict_ = domain.triangle_base_face.size() == n_input_triangles;
    for (int t : domain.triangle_base_face)
      if (t < 0 || t >= b.n_faces()) restrict_ = false;
    if (restrict_) {
      const PolyAdjacency adj(b);
      base_nbr_offsets_.assign(1, 0);
      for (int f = 0; f < b.n_faces(); ++f) {
        std::vector<int> nb;
        for (int v : b.face(f))
          for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) nb.push_back(adj.faces[k]);
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
        base_nbr_.insert(base_nbr_.end(), nb.begin(), nb.end());
        base_nbr_offsets_.push_back(static_cast<int>(base_nbr_.size()));
      }
    }
  }

  //! Follows one subdivision step: face_parent[f] is the face of the current level that f refines.
  void refine(const std::vector<int>& face_parent) {
    std::vector<int> fb(face_parent.size());
    for (std::size_t f = 0; f < fb.size(); ++f) fb[f] = face_base_[face_parent[f]];
    face_base_ = std::move(fb);
  }

  //! Whether vertex v of the current level (adjacency adj) may land on input triangle t.
  bool allows(const PolyAdjacency& adj, int v, int triangle) const {
    if (!restrict_) return true;
    const int bf = triangle_base_face_[triangle];
    for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
      const int f = face_base_[adj.faces[k]];
      for (int j = base_nbr_offsets_[f]; j < base_nbr_offsets_[f + 1]; ++j)
        if (base_nbr_[j] == bf) return true;
    }
    return false;
  }

private:
  const std::vector<int>& triangle_base_face_;
  std::vector<int> face_base_; // current level: face -> base face
  // base face -> base faces sharing a vertex with it (itself included), CSR; empty when unrestricted
  std::vector<int> base_nbr_offsets_, base_nbr_;
  bool restrict_ = false;
};

//! What the resampling stages read of the input and the current level.
struct ResamplingContext {
  const InputSurface& input;
  const DomainRegions& regions;
  const LevelConstraints& constraints;
};

//! How a projection placed a vertex.
enum class Placement : std::uint8_t { ray, closest, kept, curve, fixed_projected };

//! A projection's vertex places before they become the level's positions.
struct Placements {
  std::vector<Vec3> positions;
  std::vector<Vec3> input_normals; //!< the input's normal at each vertex's new place (zero: kept)
  std::vector<Placement> how;
};

} // namespace quadparam::hierarchy_detail
