// Shape test of §6 for R1-R3 (§3): coarse polygon per region with corners where >= 3 regions meet
// (empty space counts at boundaries); R2 = polygon convex (interior angles <= pi) and boundary curves
// within a constant x average edge length of the coarse edges; R3 = normals within a cone of the
// average normal and vertices within 5 % of the bbox diagonal of the perpendicular plane.
#include "quadparam/segment/shape_test.h"

#include "region_analysis.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace quadparam {

ShapeTest test_shapes(const TriangleMesh& mesh, const MeshTopology& topology, const Partition& partition,
                      std::span<const Vec3> normals, std::span<const std::uint8_t> constrained,
                      const ShapeTestOptions& options) {
  const internal::RegionAnalysis a = internal::analyze_regions(mesh, topology, partition, constrained);
  const int n_reg = partition.n_regions;
  const int n_tri = static_cast<int>(mesh.triangles.size());
  const double model_diag = bounding_box_diagonal(mesh.positions);
  // Per-region sums (sequential, in triangle order: deterministic).
  std::vector<Vec3> normal_sum(n_reg, Vec3::Zero());
  const std::vector<double> face_area = face_areas(mesh);
  std::vector<double> edge_sum(n_reg, 0.0);
  std::vector<double> area_sum(n_reg, 0.0);
  std::vector<Vec3> lo(n_reg, Vec3::Constant(1e300)), hi(n_reg, Vec3::Constant(-1e300));
  for (int t = 0; t < n_tri; ++t) {
    const int r = partition.triangle_region[t];
    normal_sum[r] += normals[t] * face_area[t];
    area_sum[r] += face_area[t];
    for (int i = 0; i < 3; ++i) {
      const Vec3& p = mesh.positions[mesh.triangles[t][i]];
      lo[r] = lo[r].cwiseMin(p);
      hi[r] = hi[r].cwiseMax(p);
      edge_sum[r] += (mesh.positions[mesh.triangles[t][(i + 1) % 3]] - p).norm();
    }
  }
  std::vector<Vec3> h(n_reg);
  for (int r = 0; r < n_reg; ++r) {
    const double len = normal_sum[r].norm();
    // Relative to the region's area, so the test does not depend on the model's scale.
    h[r] = len > 1e-9 * area_sum[r] && len > 0 ? Vec3(normal_sum[r] / len) : Vec3::UnitZ();
  }
  std::vector<double> min_dot(n_reg, 1.0), outside(n_reg, 0.0);
  // heights of the region's vertices along its average normal: the region lies in the slab
  // [lo_height, hi_height]
  std::vector<double> lo_height(n_reg, 1e300), hi_height(n_reg, -1e300);
  const double cos_cone = std::cos(options.cone_angle_deg * M_PI / 180.0);
  for (int t = 0; t < n_tri; ++t) {
    const int r = partition.triangle_region[t];
    if (normals[t].squaredNorm() > 0.5) {
      const double d = normals[t].dot(h[r]);
      min_dot[r] = std::min(min_dot[r], d);
      if (d < cos_cone) outside[r] += face_area[t];
    }
    for (int i = 0; i < 3; ++i) {
      const double y = mesh.positions[mesh.triangles[t][i]].dot(h[r]);
      lo_height[r] = std::min(lo_height[r], y);
      hi_height[r] = std::max(hi_height[r], y);
    }
  }
  // farthest vertex from the plane through the region's bounding-box centre, moved into the slab
  // the region fills where the centre lies outside it
  auto flat_height = [&](int r) {
    const double c = std::clamp(0.5 * (lo[r] + hi[r]).dot(h[r]), lo_height[r], hi_height[r]);
    return std::max(hi_height[r] - c, c - lo_height[r]);
  };
  ShapeTest out;
  out.regions.resize(n_reg);
  const double slack = std::sin(options.convexity_slack_deg * M_PI / 180.0);
  tbb::parallel_for(0, n_reg, [&](int r) {
    RegionShape& s = out.regions[r];
    s.disk = a.is_disk(r);
    s.max_normal_angle_deg = std::acos(std::clamp(min_dot[r], -1.0, 1.0)) * 180.0 / M_PI;
    s.height_field = outside[r] <= options.cone_outlier_fraction * area_sum[r] &&
                     flat_height(r) <= options.flatness * model_diag;
    if (!s.disk) return;
    const std::vector<int>& loop = a.loops[a.region_loops[r][0]];
    std::vector<int> corner_pos;
    for (int k = 0; k < static_cast<int>(loop.size()); ++k)
      if (a.corner[internal::edge_from(mesh, loop[k])]) corner_pos.push_back(k);
    s.corners = static_cast<int>(corner_pos.size());
    if (s.corners < 3) return;
    // Plane perpendicular to h.
    const Vec3 n = h[r];
    const Vec3 u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    const Vec3 w = n.cross(u);
    auto proj = [&](int v) {
      const Vec3& p = mesh.positions[v];
      return Vec2(p.dot(u), p.dot(w));
    };
    const int m = s.corners;
    std::vector<Vec2> poly(m);
    for (int i = 0; i < m; ++i) poly[i] = proj(internal::edge_from(mesh, loop[corner_pos[i]]));
    s.convex = true;
    for (int i = 0; i < m; ++i) {
      const Vec2 e0 = poly[i] - poly[(i + m - 1) % m];
      const Vec2 e1 = poly[(i + 1) % m] - poly[i];
      const double cross = e0.x() * e1.y() - e0.y() * e1.x();
      if (cross < -slack * e0.norm() * e1.norm()) s.convex = false;
    }
    const double avg_edge = edge_sum[r] / (3.0 * std::max(a.faces[r], 1));
    s.boundary_close = true;
    const int len = static_cast<int>(loop.size());
    for (int i = 0; i < m && s.boundary_close; ++i) {
      const int k0 = corner_pos[i], k1 = corner_pos[(i + 1) % m];
      const Vec2 p0 = poly[i], p1 = poly[(i + 1) % m];
      const Vec2 d = p1 - p0;
      const double dd = d.squaredNorm();
      // The tolerance counts in edges of this curve where they are shorter than the region's mean:
      // on coarse models with long, thin triangles the region's mean edge can exceed the region
      // itself, and a curve running far round a rim (a coarse edge cutting across a hole) would
      // pass.
      double curve_len = 0;
      int curve_edges = 0;
      for (int k = k0; k != k1; k = (k + 1) % len, ++curve_edges)
        curve_len += (mesh.positions[internal::edge_from(mesh, loop[(k + 1) % len])] -
                      mesh.positions[internal::edge_from(mesh, loop[k])]).norm();
      const double curve_edge = curve_edges > 0 ? curve_len / curve_edges : avg_edge;
      // Never tighter than boundary_chord_fraction of the chord: a smooth arc of a finely
      // tessellated curve (a cap's rim of a thousand edges) bends by more than a few of its own
      // edge lengths however it is cut, and every spatial split of a fan (all triangles round one
      // vertex) is a set of wedges meeting at that vertex.
      const double tol = std::max(options.boundary_tolerance * std::min(avg_edge, curve_edge),
                                  options.boundary_chord_fraction * std::sqrt(dd));
      for (int k = (k0 + 1) % len; k != k1; k = (k + 1) % len) {
        const Vec2 q = proj(internal::edge_from(mesh, loop[k]));
        const double t = dd > 0 ? std::clamp((q - p0).dot(d) / dd, 0.0, 1.0) : 0.0;
        if ((q - (p0 + t * d)).norm() > tol) {
          s.boundary_close = false;
          break;
        }
      }
    }
  });
  for (const RegionShape& s : out.regions) out.passed += s.passes() ? 1 : 0;
  return out;
}

} // namespace quadparam
