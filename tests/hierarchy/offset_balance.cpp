// The finest level centred on the input (hierarchy/offset_balance.cpp): a least-squares placement
// instead of vertices on the input, whose flat faces cut under a convex surface. A quad cube over
// a coarse icosphere (its facets known), then real scans.
#include "quadparam/hierarchy/build_hierarchy.h"

#include "quadparam/domain/build_domain.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"
#include "test_common.h"
#include "level_checks.h"
#include "test_domains.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

namespace {

// Largest distance of a finest-level vertex from the input, in units of its shortest edge.
double largest_offset_in_edges(const SurfaceQuery& query, const PolyMesh& m) {
  std::vector<double> shortest(m.n_vertices(), 1e300);
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      const double len = (m.positions[a] - m.positions[b]).norm();
      shortest[a] = std::min(shortest[a], len);
      shortest[b] = std::min(shortest[b], len);
    }
  }
  double worst = 0;
  for (int v = 0; v < m.n_vertices(); ++v)
    worst = std::max(worst, query.closest_point(m.positions[v]).distance / shortest[v]);
  return worst;
}

} // namespace

TEST_CASE("the finest level centred on a sphere keeps its volume", "[hierarchy]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const SurfaceQuery query(sphere);
  const Domain domain = qptest::sphere_cube_domain(1.0);
  HierarchyOptions on;
  on.levels = 4;
  HierarchyOptions off = on;
  off.finest_offset_passes = 0;
  const Hierarchy h_on = build_hierarchy(sphere, query, domain, on);
  const Hierarchy h_off = build_hierarchy(sphere, query, domain, off);
  const SurfaceDistance d_on = measure_surface_distance(sphere, query, h_on.finest());
  const SurfaceDistance d_off = measure_surface_distance(sphere, query, h_off.finest());
  INFO("volume ratio " << d_off.volume_ratio << " -> " << d_on.volume_ratio << ", RMS " << d_off.rms << " -> "
                       << d_on.rms << ", Hausdorff " << d_off.hausdorff << " -> " << d_on.hausdorff);
  // on the input, the 384 faces lose volume; centred, a quarter of that at most (measured: volume
  // ratio 0.98393 -> 1.00054, RMS 0.00166 -> 0.00057, Hausdorff 0.00312 -> 0.00191)
  REQUIRE(std::abs(1 - d_off.volume_ratio) > 0.001);
  CHECK(std::abs(1 - d_on.volume_ratio) < 0.25 * std::abs(1 - d_off.volume_ratio));
  CHECK(d_on.rms < 0.75 * d_off.rms);
  CHECK(d_on.hausdorff < d_off.hausdorff);
  CHECK(d_on.flipped_faces == 0);
  CHECK(count_self_intersections(h_on.finest()).faces == 0);
  // the vertices moved off the input by a share of an edge, within the step bound
  const double moved = largest_offset_in_edges(query, h_on.finest());
  CHECK(moved > 1e-4);
  CHECK(moved <= on.finest_offset_passes * on.finest_offset_step * 2);
  CHECK(largest_offset_in_edges(query, h_off.finest()) < 1e-9);
  // the coarser levels are the synthesis of the details: only the finest changed
  for (int k = 0; k + 1 < h_on.n_levels(); ++k) CHECK(h_on.levels[k].positions == h_off.levels[k].positions);
  qptest::check_levels_keep_topology(h_on, summarize_topology(sphere, build_topology(sphere)));
  CHECK(build_hierarchy(sphere, query, domain, on).finest().positions == h_on.finest().positions);
}

TEST_CASE("the finest level centred on a flat input stays on it", "[hierarchy]") {
  const TriangleMesh cube = qptest::make_cube_grid(8);
  const SurfaceQuery query(cube);
  const Hierarchy h = build_hierarchy(cube, query, build_domain(cube));
  const SurfaceDistance d = measure_surface_distance(cube, query, h.finest());
  CHECK(d.hausdorff < 1e-6);
  CHECK(std::abs(1 - d.volume_ratio) < 1e-9);
}

TEST_CASE("the finest level centred on real scans: volume and RMS closer, the distance target kept",
          "[hierarchy][shared]") {
  for (const char* file : {"bunny_closed.obj", "ycb_banana/textured_simple_reoriented.obj", "fertility.obj"}) {
    INFO(file);
    const TriangleMesh input = load_mesh(qptest::shared_data(file).string()).mesh;
    const SurfaceQuery query(input);
    const Domain domain = build_domain(input, query, DomainOptions{});
    HierarchyOptions off;
    off.finest_offset_passes = 0;
    const Hierarchy h_on = build_hierarchy(input, query, domain);
    const Hierarchy h_off = build_hierarchy(input, query, domain, off);
    const SurfaceDistance d_on = measure_surface_distance(input, query, h_on.finest());
    const SurfaceDistance d_off = measure_surface_distance(input, query, h_off.finest());
    INFO("volume ratio " << d_off.volume_ratio << " -> " << d_on.volume_ratio << ", RMS " << d_off.rms << " -> "
                         << d_on.rms << ", Hausdorff " << d_off.hausdorff << " -> " << d_on.hausdorff << ", flipped "
                         << d_off.flipped_faces << " -> " << d_on.flipped_faces);
    // measured: volume ratio 0.999802 -> 0.999999, 0.999262 -> 1.00003, 0.999684 -> 1.00001; RMS
    // 7.4e-5 -> 5.6e-5, 5.8e-5 -> 4.1e-5, 4.5e-5 -> 3.5e-5; Hausdorff 0.00136 -> 0.00147, 0.00064 ->
    // 0.00057, 0.00072 -> 0.00058
    CHECK(std::abs(1 - d_on.volume_ratio) < 0.5 * std::abs(1 - d_off.volume_ratio));
    CHECK(std::abs(1 - d_on.volume_ratio) <= 0.0005);
    CHECK(d_on.rms < d_off.rms);
    CHECK(d_on.hausdorff <= 0.0025);
    CHECK(d_on.flipped_faces <= d_off.flipped_faces);
    qptest::check_levels_keep_topology(h_on, summarize_topology(input, build_topology(input)));
  }
}
