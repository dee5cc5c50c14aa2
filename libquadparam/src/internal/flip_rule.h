#pragma once
// The rules for a polygon facing against the input (not installed). faces_against_input() is the
// hierarchy's working rule (the untangling and the coverage pulls, §4.2); FlipJudge
// is the rule of the flipped-face count (§6), as an independent count applies it to a polygon
// mesh as written: each fan triangle (v0, vi, vi+1) against the normal of the input triangle
// nearest the fan triangle's centroid.
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <algorithm>
#include <span>
#include <vector>

namespace quadparam::internal {

//! Polygon fv (positions p) faces along n: a quad when one of its diagonals splits it into two
//! triangles that both point along n (dot products > 0), so that it can be written without a half
//! turned over (hierarchy/diagonals.cpp); another polygon when its vector area points along n.
inline bool polygon_along(std::span<const int> fv, const std::vector<Vec3>& p, const Vec3& n) {
  if (fv.size() == 4) {
    const Vec3 &a = p[fv[0]], &b = p[fv[1]], &c = p[fv[2]], &d = p[fv[3]];
    if ((b - a).cross(c - a).dot(n) > 0 && (c - a).cross(d - a).dot(n) > 0) return true;
    return (c - b).cross(d - b).dot(n) > 0 && (d - b).cross(a - b).dot(n) > 0;
  }
  Vec3 s = Vec3::Zero();
  for (std::size_t i = 1; i + 1 < fv.size(); ++i) s += (p[fv[i]] - p[fv[0]]).cross(p[fv[i + 1]] - p[fv[0]]);
  return s.dot(n) > 0;
}

//! Polygon fv (positions p), whose centroid's closest input point is c, faces against the input
//! when it faces along (polygon_along()) neither the input's interpolated vertex normal at c nor
//! the normal of c's triangle (either will do, so that sharp creases do not count).
inline bool faces_against_input(std::span<const int> fv, const std::vector<Vec3>& p, const TriangleMesh& input,
                                const std::vector<Vec3>& vertex_normals, const std::vector<Vec3>& face_normals,
                                const ClosestPoint& c) {
  const auto& t = input.triangles[c.triangle];
  const Vec3 n = (1 - c.u - c.v) * vertex_normals[t[0]] + c.u * vertex_normals[t[1]] + c.v * vertex_normals[t[2]];
  return !polygon_along(fv, p, n) && !polygon_along(fv, p, face_normals[c.triangle]);
}

//! Squared-area floor below which a triangle is degenerate (neither flipped nor not): 1e-14 of the
//! square of the mesh's largest extent (at least 1), on twice the area.
inline double degenerate_area(std::span<const Vec3> positions) {
  if (positions.empty()) return 0;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double extent = std::max(1.0, (hi - lo).maxCoeff());
  return 1e-14 * extent * extent;
}

//! faces_against_input() at the input point closest to polygon fv's centroid (false where none).
inline bool faces_against_input_at_centroid(std::span<const int> fv, const std::vector<Vec3>& p,
                                            const SurfaceQuery& query, const TriangleMesh& input,
                                            const std::vector<Vec3>& vertex_normals,
                                            const std::vector<Vec3>& face_normals) {
  Vec3 centroid = Vec3::Zero();
  for (int u : fv) centroid += p[u];
  const ClosestPoint c = query.closest_point_near(centroid / static_cast<double>(fv.size()));
  return c.found() && faces_against_input(fv, p, input, vertex_normals, face_normals, c);
}

//! The flipped-face count's judge of a triangle (a, b, c): it faces against the input when its
//! normal points against the normal of the input triangle closest to its centroid (dot < 0), or
//! against that of a triangle tied with it, where the closest point lies on an input edge or vertex
//! (within 1e-5 of it in barycentrics; a count in single precision may pick any of them).
class FlipJudge {
public:
  FlipJudge(const SurfaceQuery& query, const TriangleMesh& mesh, const std::vector<Vec3>& face_normals)
      : query_(query), mesh_(mesh), face_normals_(face_normals) {
    offsets_.assign(mesh.positions.size() + 1, 0);
    for (const auto& t : mesh.triangles)
      for (int v : t) ++offsets_[v + 1];
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) offsets_[v + 1] += offsets_[v];
    around_.resize(offsets_.back());
    std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int v : mesh.triangles[t]) around_[fill[v]++] = static_cast<int>(t);
  }

  //! 0: faces along, 1: against, -1: degenerate (twice its area not above min_area) or no closest
  //! point.
  int triangle(const Vec3& a, const Vec3& b, const Vec3& c, double min_area) const {
    const Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > min_area)) return -1;
    const ClosestPoint cp = query_.closest_point_near((a + b + c) / 3.0);
    if (!cp.found()) return -1;
    if (n.dot(face_normals_[cp.triangle]) < 0) return 1;
    const auto& t = mesh_.triangles[cp.triangle];
    const double w[3] = {1 - cp.u - cp.v, cp.u, cp.v};
    constexpr double tie = 1e-5;
    int support[3], ns = 0;
    for (int k = 0; k < 3; ++k)
      if (w[k] > tie) support[ns++] = t[k];
    if (ns == 3 || ns == 0) return 0;
    for (int i = offsets_[support[0]]; i < offsets_[support[0] + 1]; ++i) {
      const int o = around_[i];
      if (o == cp.triangle) continue;
      const auto& u = mesh_.triangles[o];
      if (ns == 2 && u[0] != support[1] && u[1] != support[1] && u[2] != support[1]) continue;
      if (n.dot(face_normals_[o]) < 0) return 1;
    }
    return 0;
  }

  const SurfaceQuery& query() const { return query_; }

private:
  const SurfaceQuery& query_;
  const TriangleMesh& mesh_;
  const std::vector<Vec3>& face_normals_;
  std::vector<int> offsets_, around_;
};

} // namespace quadparam::internal
