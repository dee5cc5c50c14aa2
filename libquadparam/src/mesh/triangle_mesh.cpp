// Basic per-element geometry of a TriangleMesh: normals, areas, bounding box.
#include "quadparam/mesh/triangle_mesh.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace quadparam {

std::vector<Vec3> face_normals(const TriangleMesh& mesh) {
  std::vector<Vec3> normals(mesh.triangles.size(), Vec3::Zero());
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 n = (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                       .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double len = n.norm();
    if (len > 0 && std::isfinite(len)) normals[t] = n / len;
  });
  return normals;
}

std::vector<double> face_areas(const TriangleMesh& mesh) {
  std::vector<double> areas(mesh.triangles.size(), 0.0);
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t t) {
    const auto& tri = mesh.triangles[t];
    areas[t] = 0.5 * (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                         .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]])
                         .norm();
  });
  return areas;
}

std::vector<Vec3> vertex_normals(const TriangleMesh& mesh) {
  // Area weighting: the unnormalized cross product of each face, accumulated per vertex. The
  // accumulation runs sequentially in face order so the result is identical at any thread count.
  std::vector<Vec3> normals(mesh.positions.size(), Vec3::Zero());
  for (const auto& tri : mesh.triangles) {
    const Vec3 n = (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                       .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    for (int i = 0; i < 3; ++i) normals[tri[i]] += n;
  }
  // Vertices whose faces all have vanishing area fall back to unit face normals.
  std::vector<char> degenerate(mesh.positions.size(), 0);
  for (std::size_t v = 0; v < normals.size(); ++v) degenerate[v] = !(normals[v].norm() > 0);
  for (const auto& tri : mesh.triangles) {
    if (!degenerate[tri[0]] && !degenerate[tri[1]] && !degenerate[tri[2]]) continue;
    Vec3 n = (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                 .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    for (int i = 0; i < 3; ++i)
      if (degenerate[tri[i]]) normals[tri[i]] += n;
  }
  tbb::parallel_for(std::size_t(0), normals.size(), [&](std::size_t v) {
    const double len = normals[v].norm();
    normals[v] = len > 0 && std::isfinite(len) ? Vec3(normals[v] / len) : Vec3::UnitZ();
  });
  return normals;
}

std::array<Vec3, 2> bounding_box(const std::vector<Vec3>& positions) {
  if (positions.empty()) return {Vec3::Zero(), Vec3::Zero()};
  Vec3 lo = positions.front(), hi = positions.front();
  for (const Vec3& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

double bounding_box_diagonal(const std::vector<Vec3>& positions) {
  const auto box = bounding_box(positions);
  return (box[1] - box[0]).norm();
}

} // namespace quadparam
