#pragma once
// The one rule for a polygon facing against the input (not installed): used by the metrics'
// flipped-face count (§6), by the untangling's patch layouts and by the hierarchy's coverage pass,
// which must not create such faces.
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <algorithm>
#include <vector>

namespace quadparam::internal {

//! Zero-area fan triangles have no direction: below this |cross product| (twice the area), over
//! the squared largest extent of the mesh's box (at least 1), a triangle is not judged (the
//! independent measure, ../shared/eval/flips.py, counts them apart).
inline constexpr double kDegenerateFanArea = 1e-14;

//! A polygon (positions p of its vertices fv) faces against the input where one of its fan
//! triangles (v0, vi, vi+1) does: the triangle's normal points against the normal of the input
//! triangle closest to the triangle's centroid. The independent measure splits polygons so, and so
//! does a renderer that splits a quad along v0-v2: a quad whose corner 1 or 3 is reflex shows one
//! triangle turned over, whatever its vector area says. degenerate: kDegenerateFanArea times the
//! squared extent.
template <class Indices, class Positions>
bool fan_against_input(const Indices& fv, const Positions& p, const SurfaceQuery& query,
                       const std::vector<Vec3>& face_normals, double degenerate) {
  const std::size_t n = fv.size();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec3& a = p[fv[0]];
    const Vec3& b = p[fv[i]];
    const Vec3& c = p[fv[i + 1]];
    const Vec3 cross = (b - a).cross(c - a);
    if (!(cross.norm() > degenerate)) continue;
    const ClosestPoint q = query.closest_point_near((a + b + c) / 3.0);
    if (q.found() && cross.dot(face_normals[q.triangle]) < 0) return true;
  }
  return false;
}

//! The threshold of fan_against_input() for a mesh with this bounding-box extent (largest side).
inline double degenerate_fan_area(double extent) {
  const double e = std::max(1.0, extent);
  return kDegenerateFanArea * e * e;
}

} // namespace quadparam::internal
