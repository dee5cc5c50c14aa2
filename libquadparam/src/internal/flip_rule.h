#pragma once
// The one rule for a polygon facing against the input (not installed): used by the metrics'
// flipped-face count (§6) and by the hierarchy's coverage pass, which must not create such faces.
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <vector>

namespace quadparam::internal {

//! A polygon with vector area `area` (any positive multiple), whose centroid's closest input point
//! is c, faces against the input when it points against both the input's interpolated vertex
//! normal at c and the normal of c's triangle.
inline bool faces_against_input(const Vec3& area, const TriangleMesh& input, const std::vector<Vec3>& vertex_normals,
                                const std::vector<Vec3>& face_normals, const ClosestPoint& c) {
  const auto& t = input.triangles[c.triangle];
  const Vec3 n = (1 - c.u - c.v) * vertex_normals[t[0]] + c.u * vertex_normals[t[1]] + c.v * vertex_normals[t[2]];
  return area.dot(n) < 0 && area.dot(face_normals[c.triangle]) < 0;
}

} // namespace quadparam::internal
