#pragma once
//! \file self_intersection.h
//! \brief Self-intersections of a polygon mesh (a hierarchy level), for the quality report (§6
//! lists flips and self-intersections among what a resampled level must avoid).
//!
//! Method: every polygon is fanned into triangles; each edge (polygon edges once, plus the fan
//! diagonals) is cast as a segment against the mesh (Embree, through SurfaceQuery::intersect_all:
//! every crossing along the whole segment) and every polygon it pierces that shares no vertex with
//! a polygon containing the segment marks both. Two non-coplanar triangles intersect exactly when an
//! edge of one pierces the other, so this finds every such pair; coplanar overlaps and pairs of
//! faces that share a vertex (folds around one vertex) are not counted.
//! Deterministic: the result depends only on the mesh.

#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <vector>

namespace quadparam {

//! Options of count_self_intersections().
struct SelfIntersectionOptions {
  //! Ends of each edge segment left out, as a fraction of the edge length (touching at a shared
  //! vertex is not an intersection).
  double end_margin = 1e-6;
};

//! Result of count_self_intersections().
struct SelfIntersections {
  long long faces = 0; //!< polygons that intersect a polygon they share no vertex with
  long long edges_tested = 0; //!< edge segments cast
  std::vector<std::uint8_t> intersecting; //!< per polygon: 1 when it is one of the faces counted
};

//! Counts the polygons of mesh that intersect another polygon they share no vertex with.
//! \pre face indices in range.
//! \throw std::invalid_argument when an index is out of range.
SelfIntersections count_self_intersections(const PolyMesh& mesh, const SelfIntersectionOptions& options = {});

//! The same count on a triangle mesh (an input): intersecting[t] per triangle.
SelfIntersections count_self_intersections(const TriangleMesh& mesh, const SelfIntersectionOptions& options = {});

//! Result of inherited_intersections().
struct InheritedIntersections {
  long long faces = 0;                  //!< faces counted in `found` that lie where the input crosses itself
  std::vector<std::uint8_t> inherited;  //!< per polygon of the mesh: 1 for those faces
  long long input_triangles = 0;        //!< triangles of the input that cross another input triangle
};

//! The self-intersections a fit inherits from its input: a model whose parts overlap (a fruit's
//! stone through its skin, a lid through its pot) crosses itself, and so does any faithful fit of
//! it. A face counted in `found` (count_self_intersections() of mesh) is inherited when an input
//! triangle that crosses another input triangle (input_crossing: count_self_intersections() of
//! the input) lies within the face's longest edge of its centroid.
//! \pre found.intersecting has one entry per face of mesh, input_crossing one per input triangle.
//! 	hrow std::invalid_argument when a size does not match.
InheritedIntersections inherited_intersections(const PolyMesh& mesh, const SelfIntersections& found,
                                               const TriangleMesh& input, const SelfIntersections& input_crossing);

} // namespace quadparam
