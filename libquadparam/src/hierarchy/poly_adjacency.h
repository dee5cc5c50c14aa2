#pragma once
// Private helpers of the hierarchy stages: vertex -> face and vertex -> neighbour adjacency of a
// PolyMesh in CSR form, vector-area normals and the local frames of §4.3. Header-only, internal.
#include "quadparam/mesh/poly_mesh.h"

#include "internal/flip_rule.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace quadparam::hierarchy_detail {

//! Vertex -> incident faces (ascending face index) and vertex -> edge neighbours (ascending).
struct PolyAdjacency {
  std::vector<int> face_offsets, faces;          // CSR over vertices
  std::vector<int> neighbour_offsets, neighbours; // CSR over vertices
  std::vector<char> boundary;                    // vertex on a topological boundary edge

  explicit PolyAdjacency(const PolyMesh& m) {
    const int nv = m.n_vertices(), nf = m.n_faces();
    face_offsets.assign(nv + 1, 0);
    for (int v : m.face_vertices) ++face_offsets[v + 1];
    for (int v = 0; v < nv; ++v) face_offsets[v + 1] += face_offsets[v];
    faces.resize(m.face_vertices.size());
    std::vector<int> fill(face_offsets.begin(), face_offsets.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int v : m.face(f)) faces[fill[v]++] = f;
    // Directed edges (a, b) of all faces; neighbours are both directions, de-duplicated.
    neighbour_offsets.assign(nv + 1, 0);
    std::vector<int> tmp_off(nv + 1, 0);
    for (int f = 0; f < nf; ++f) {
      const auto fv = m.face(f);
      for (std::size_t i = 0; i < fv.size(); ++i) {
        ++tmp_off[fv[i] + 1];
        ++tmp_off[fv[(i + 1) % fv.size()] + 1];
      }
    }
    for (int v = 0; v < nv; ++v) tmp_off[v + 1] += tmp_off[v];
    std::vector<int> tmp(tmp_off[nv]);
    // directed-edge out list to detect boundary edges: for edge a->b count occurrences of b->a
    std::vector<int> out_off(nv + 1, 0);
    for (int f = 0; f < nf; ++f)
      for (int v : m.face(f)) ++out_off[v + 1];
    for (int v = 0; v < nv; ++v) out_off[v + 1] += out_off[v];
    std::vector<int> out(out_off[nv]);
    {
      std::vector<int> fo(out_off.begin(), out_off.end() - 1);
      std::vector<int> ft(tmp_off.begin(), tmp_off.end() - 1);
      for (int f = 0; f < nf; ++f) {
        const auto fv = m.face(f);
        for (std::size_t i = 0; i < fv.size(); ++i) {
          const int a = fv[i], b = fv[(i + 1) % fv.size()];
          out[fo[a]++] = b;
          tmp[ft[a]++] = b;
          tmp[ft[b]++] = a;
        }
      }
    }
    boundary.assign(nv, 0);
    for (int a = 0; a < nv; ++a)
      for (int k = out_off[a]; k < out_off[a + 1]; ++k) {
        const int b = out[k];
        bool twin = false;
        for (int j = out_off[b]; j < out_off[b + 1] && !twin; ++j) twin = out[j] == a;
        if (!twin) boundary[a] = boundary[b] = 1;
      }
    neighbours.reserve(tmp.size() / 2 + nv);
    for (int v = 0; v < nv; ++v) {
      auto b = tmp.begin() + tmp_off[v], e = tmp.begin() + tmp_off[v + 1];
      std::sort(b, e);
      e = std::unique(b, e);
      neighbour_offsets[v] = static_cast<int>(neighbours.size());
      neighbours.insert(neighbours.end(), b, e);
    }
    neighbour_offsets[nv] = static_cast<int>(neighbours.size());
  }
};

//! Vector area of a polygon (twice the area times the unit normal for planar faces / 2).
inline Vec3 face_vector_area(const PolyMesh& m, const std::vector<Vec3>& p, int f) {
  const auto fv = m.face(f);
  Vec3 s = Vec3::Zero();
  const Vec3& o = p[fv[0]];
  for (std::size_t i = 1; i + 1 < fv.size(); ++i) s += (p[fv[i]] - o).cross(p[fv[i + 1]] - o);
  return 0.5 * s;
}

//! Face f (positions p) faces along n (internal::polygon_along()).
inline bool face_along(const PolyMesh& m, const std::vector<Vec3>& p, int f, const Vec3& n) {
  return internal::polygon_along(m.face(f), p, n);
}

//! Unnormalized vertex normal: sum of incident faces' vector areas.
inline Vec3 vertex_area_normal(const PolyMesh& m, const PolyAdjacency& adj, const std::vector<Vec3>& p, int v) {
  Vec3 n = Vec3::Zero();
  for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) n += face_vector_area(m, p, adj.faces[k]);
  return n;
}

//! Vector areas of all faces (parallel, per-face writes).
inline std::vector<Vec3> face_vector_areas(const PolyMesh& m, const std::vector<Vec3>& p) {
  std::vector<Vec3> a(m.n_faces());
  tbb::parallel_for(tbb::blocked_range<int>(0, m.n_faces(), 2048), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) a[f] = face_vector_area(m, p, f);
  });
  return a;
}

//! Unnormalized vertex normal from precomputed face vector areas (sum in incident-face order).
inline Vec3 vertex_area_normal(const PolyAdjacency& adj, const std::vector<Vec3>& face_areas, int v) {
  Vec3 n = Vec3::Zero();
  for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) n += face_areas[adj.faces[k]];
  return n;
}

//! Orthonormal frame (tangent, bitangent, normal) as columns, see multires.h; face_areas are the
//! face vector areas of p.
inline Eigen::Matrix3d local_frame(const PolyMesh& m, const PolyAdjacency& adj, const std::vector<Vec3>& p,
                                   const std::vector<Vec3>& face_areas, int v) {
  Vec3 n = vertex_area_normal(adj, face_areas, v);
  const double nn = n.norm();
  n = nn > 1e-300 ? Vec3(n / nn) : Vec3(0, 0, 1);
  Vec3 e = Vec3::Zero();
  if (adj.face_offsets[v] < adj.face_offsets[v + 1]) {
    const auto fv = m.face(adj.faces[adj.face_offsets[v]]);
    for (std::size_t i = 0; i < fv.size(); ++i)
      if (fv[i] == v) {
        e = p[fv[(i + 1) % fv.size()]] - p[v];
        break;
      }
  }
  Vec3 t = e - e.dot(n) * n;
  if (!(t.norm() > 1e-12 * (e.norm() + 1e-300))) {
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(n[i]) < std::abs(n[axis])) axis = i;
    Vec3 a = Vec3::Zero();
    a[axis] = 1;
    t = a - a.dot(n) * n;
  }
  t.normalize();
  Eigen::Matrix3d F;
  F.col(0) = t;
  F.col(1) = n.cross(t);
  F.col(2) = n;
  return F;
}

} // namespace quadparam::hierarchy_detail
