#pragma once
// Points along an input path (a chain of input vertices, as CoarseMesh::edge_paths), by arc-length
// fraction; shared by the chord subdivision and the base mesh placement (not installed).
#include "quadparam/mesh/triangle_mesh.h"

#include <vector>

namespace quadparam::internal {

inline double path_length(const TriangleMesh& mesh, const std::vector<int>& path) {
  double total = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) total += (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
  return total;
}

// The point at arc-length fraction f (0..1) of the path, from its first vertex.
inline Vec3 path_point(const TriangleMesh& mesh, const std::vector<int>& path, double f) {
  const double target = f * path_length(mesh, path);
  double acc = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double len = (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
    if (acc + len >= target) {
      const double t = len > 0 ? (target - acc) / len : 0.0;
      return (1 - t) * mesh.positions[path[k]] + t * mesh.positions[path[k + 1]];
    }
    acc += len;
  }
  return mesh.positions[path.front()];
}

} // namespace quadparam::internal
