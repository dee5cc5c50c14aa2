// Multiresolution analysis, synthesis and editing (§4.3, seed Figs. 8d and 12): exact round trip,
// detail filtering down to the plain subdivision of M_H0, control point moves.
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/multires.h"

#include "internal/subdivision.h"
#include "test_common.h"
#include "test_domains.h"

#include <catch2/catch.hpp>

#include <random>

using namespace quadparam;

namespace {

Hierarchy sphere_hierarchy(int levels = 4) {
  static const TriangleMesh sphere = qptest::make_icosphere(4);
  static const SurfaceQuery query(sphere);
  HierarchyOptions o;
  o.levels = levels;
  return build_hierarchy(sphere, query, qptest::sphere_cube_domain(1.0), o);
}

double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

} // namespace

TEST_CASE("synthesis rebuilds every level from levels[0] and the details", "[hierarchy]") {
  const Hierarchy h = sphere_hierarchy();
  // the stored levels are already a synthesis: re-synthesizing is bit-identical
  Hierarchy again = h;
  synthesize(again);
  for (int k = 0; k < h.n_levels(); ++k) CHECK(again.levels[k].positions == h.levels[k].positions);
  // analysis of arbitrary positions, then synthesis, gives them back to floating-point tolerance
  Hierarchy g = subdivide_hierarchy(h.levels[0], 4);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<std::vector<Vec3>> original(4);
  for (int k = 0; k < 4; ++k) {
    for (Vec3& p : g.levels[k].positions) p += Vec3(noise(rng), noise(rng), noise(rng));
    original[k] = g.levels[k].positions;
  }
  analyze(g);
  CHECK(g.levels[3].positions == original[3]);     // the finest level is kept
  CHECK(max_difference(g.levels[0].positions, original[0]) > 1e-6); // coarse levels are restricted
  const std::vector<Vec3> analyzed_finest = g.levels[3].positions;
  for (int k = 1; k < 4; ++k) g.levels[k].positions.assign(g.levels[k].positions.size(), Vec3::Zero());
  synthesize(g);
  CHECK(max_difference(g.levels[3].positions, analyzed_finest) < 1e-12);
  // details are small next to the positions: they hold what subdivision does not predict
  double dmax = 0;
  for (const Vec3& d : g.details[3]) dmax = std::max(dmax, d.norm());
  CHECK(dmax < 0.2);
}

TEST_CASE("dropping all details gives the plain subdivision of M_H0", "[hierarchy]") {
  Hierarchy h = sphere_hierarchy();
  filter_details(h, {0, 0.0});
  std::vector<Vec3> p = h.levels[0].positions;
  PolyMesh level = h.levels[0];
  for (int k = 1; k < h.n_levels(); ++k) {
    const internal::CatmullClarkStep step(level);
    p = step.apply(p);
    CHECK(h.levels[k].positions == p);
    level = step.refined();
  }
  for (int k = 1; k < h.n_levels(); ++k)
    for (const Vec3& d : h.details[k]) CHECK(d.isZero(0));
}

TEST_CASE("scaling details above a level keeps the coarser levels", "[hierarchy]") {
  const Hierarchy h = sphere_hierarchy();
  Hierarchy s = h;
  filter_details(s, {1, 0.5});
  CHECK(s.levels[0].positions == h.levels[0].positions);
  CHECK(s.levels[1].positions == h.levels[1].positions);
  CHECK(s.details[1] == h.details[1]);
  for (std::size_t v = 0; v < h.details[2].size(); ++v) CHECK((s.details[2][v] - 0.5 * h.details[2][v]).norm() < 1e-15);
  CHECK(max_difference(s.levels[3].positions, h.levels[3].positions) > 1e-6);
  CHECK_THROWS_AS(filter_details(s, {-1, 0.0}), std::invalid_argument);
}

TEST_CASE("moving a coarse control point re-synthesizes the finer levels locally", "[hierarchy]") {
  const Hierarchy h = sphere_hierarchy();
  Hierarchy e = h;
  const int v = 0;
  const Vec3 target = h.levels[0].positions[v] * 1.3;
  const std::vector<int> vs{v};
  const std::vector<Vec3> ps{target};
  move_control_points(e, 0, vs, ps);
  CHECK(e.levels[0].positions[v] == target);
  CHECK(e.details == h.details);
  CHECK(max_difference(e.finest().positions, h.finest().positions) > 0.01);
  // locality: a level-1 move changes the finest level near the point and not on the far side (a
  // level-1 vertex of the cube domain reaches up to about 130 degrees round the sphere through its
  // two-ring of level-1 faces: "far" is beyond 135 degrees)
  Hierarchy l1 = h;
  const Vec3 dir = h.levels[1].positions[v].normalized();
  const std::vector<Vec3> p1{h.levels[1].positions[v] * 1.2};
  move_control_points(l1, 1, vs, p1);
  int moved_near = 0, moved_far = 0;
  for (std::size_t i = 0; i < h.finest().positions.size(); ++i) {
    const bool moved = (l1.finest().positions[i] - h.finest().positions[i]).norm() > 1e-9;
    const double c = h.finest().positions[i].normalized().dot(dir);
    if (moved && c > 0.95) ++moved_near;
    if (moved && c < -0.7) ++moved_far;
  }
  CHECK(moved_near > 0);
  CHECK(moved_far == 0);
  // an edit on a finer level is kept in the details: synthesis from levels[0] reproduces it
  Hierarchy f = h;
  const std::vector<int> v2{5};
  const std::vector<Vec3> p2{h.levels[2].positions[5] * 1.1};
  move_control_points(f, 2, v2, p2);
  CHECK((f.levels[2].positions[5] - p2[0]).norm() < 1e-12);
  Hierarchy g = f;
  synthesize(g);
  CHECK(g.levels[3].positions == f.levels[3].positions);
  CHECK(f.levels[1].positions == h.levels[1].positions);
  CHECK_THROWS_AS(move_control_points(f, 4, v2, p2), std::invalid_argument);
  CHECK_THROWS_AS(move_control_points(f, 0, std::vector<int>{-1}, p2), std::invalid_argument);
}
