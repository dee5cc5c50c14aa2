#pragma once
// Private OpenSubdiv adapter (never installed): uniform Catmull-Clark refinement of a PolyMesh with
// boundaries interpolated (edge-only) and sharp edges / vertices as infinitely sharp creases and
// corners (§4.1, §4.2 subdivideOnce, §5). OpenSubdiv's PascalCase stays inside subdivision.cpp.

#include "quadparam/mesh/poly_mesh.h"

#include <memory>
#include <span>
#include <vector>

namespace quadparam::internal {

//! One refinement step of a fixed topology. Built once, applied to any number of position sets.
class CatmullClarkStep {
public:
  //! \throw ProcessingError if OpenSubdiv rejects the topology (non-manifold, degenerate faces).
  explicit CatmullClarkStep(const PolyMesh& coarse);
  ~CatmullClarkStep();
  CatmullClarkStep(CatmullClarkStep&&) noexcept;
  CatmullClarkStep& operator=(CatmullClarkStep&&) noexcept;

  //! The refined topology (all quads) with the coarse positions subdivided, sharp tags carried down.
  const PolyMesh& refined() const;
  //! refined face -> coarse face it subdivides.
  const std::vector<int>& face_parent() const;
  //! Refined vertex -> kind of parent element (0 face point, 1 edge point, 2 vertex point) and its
  //! index in the coarse mesh (coarse face, coarse edge as numbered by coarse_edges(), coarse vertex).
  const std::vector<std::array<int, 2>>& vertex_origin() const;
  //! Coarse edges as OpenSubdiv numbers them (vertex pairs).
  const std::vector<std::array<int, 2>>& coarse_edges() const;
  //! Subdivides a set of coarse positions (one per coarse vertex) with the same rules.
  std::vector<Vec3> apply(std::span<const Vec3> coarse_positions) const;
  //! The transpose of apply(): accumulates fine values into the coarse vertices with the stencil
  //! weights (used by the least-squares restriction of §4.3). fine.size() must be refined vertices.
  std::vector<Vec3> apply_transpose(std::span<const Vec3> fine_values) const;

  //! The refinement as a sparse matrix S (double precision stencils, OpenSubdiv order): refined
  //! vertex i = sum over k in [offsets[i], offsets[i+1]) of weights[k] * coarse vertex indices[k].
  struct Stencils {
    std::vector<int> offsets{0};
    std::vector<int> indices;
    std::vector<double> weights;
  };
  const Stencils& stencils() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace quadparam::internal
