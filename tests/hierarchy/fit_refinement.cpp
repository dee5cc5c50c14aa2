// The loop from the fit back to the domain (hierarchy/fit_refinement.h): automatic levels, the
// targets a fit misses, no rebuild where every target is met, and on a scan whose horns a coarse
// face cuts under ([shared]) a rebuild that splits the regions there and meets the targets.
#include "quadparam/hierarchy/fit_refinement.h"

#include "quadparam/domain/build_domain.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

TEST_CASE("automatic levels keep the finest level under its face budget", "[hierarchy]") {
  Domain d;
  for (int f = 0; f < 1000; ++f) {
    const int v = static_cast<int>(d.base.positions.size());
    for (int k = 0; k < 4; ++k) d.base.positions.push_back(Vec3(f, k, 0));
    d.base.add_face({v, v + 1, v + 2, v + 3});
  }
  CHECK(automatic_levels(d, 4, 500000) == 4); // 64,000 finest faces
  CHECK(automatic_levels(d, 4, 63999) == 3);  // 16,000
  CHECK(automatic_levels(d, 4, 1000) == 2);   // never below 2
  CHECK(automatic_levels(d, 1, 1000) == 1);
  CHECK(automatic_levels(d, 6, 0) == 6);      // no budget
}

TEST_CASE("missed targets name the figure, its value and the stage", "[hierarchy]") {
  FitFigures f;
  f.hausdorff = 0.003;
  f.rms = 0.0001;
  f.volume_ratio = std::nan("");
  f.finest_faces = 10000;
  f.self_intersections = 5; // the limit is 0.05 % of 10,000 = 5
  f.shape_max = 2;
  f.shape_mean = 1.1;
  f.regular_fraction = 0.9;
  auto misses = missed_targets(f, 5000);
  REQUIRE(misses.size() == 1);
  CHECK(misses[0].figure == "hausdorff");
  CHECK(misses[0].stage == "hierarchy");
  CHECK(misses[0].target == Approx(0.0025));
  CHECK(missed_targets(f, 500).empty()); // under 1,000 triangles the target is 0.004
  f.flipped_faces = 1;
  f.self_intersections = 6;
  f.shape_max = 9;
  f.regular_fraction = 0.7;
  f.volume_ratio = 0.999;
  misses = missed_targets(f, 500);
  std::vector<std::string> names;
  for (const auto& m : misses) names.push_back(m.figure);
  CHECK(names == std::vector<std::string>{"flipped_faces", "self_intersections", "volume_ratio", "shape_max",
                                          "regular_fraction"});
  // crossings where the input crosses itself are not the fit's: 6 with 2 of them inherited is 4
  f.self_intersections_inherited = 2;
  names.clear();
  for (const auto& m : missed_targets(f, 500)) names.push_back(m.figure);
  CHECK(names == std::vector<std::string>{"flipped_faces", "volume_ratio", "shape_max", "regular_fraction"});
}

TEST_CASE("a fit that meets every target is not rebuilt", "[hierarchy]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const SurfaceQuery query(sphere);
  const Domain domain = build_domain(sphere, query);
  const Hierarchy plain = build_hierarchy(sphere, query, domain, {});
  FitRefinementOptions opt;
  opt.targets.volume = 0.001; // the polyhedron's finest level keeps 0.9994 of its volume
  const FittedHierarchy fitted = fit_with_refinement(sphere, query, domain, {}, {}, opt);
  for (const auto& m : missed_targets(fitted.rounds[0].figures, static_cast<long long>(sphere.triangles.size()),
                                      opt.targets))
    UNSCOPED_INFO(m.figure << " " << m.value);
  REQUIRE(fitted.rounds.size() == 1);
  CHECK(fitted.rounds[0].missed == 0);
  CHECK(fitted.kept == 0);
  REQUIRE(fitted.hierarchy.n_levels() == plain.n_levels());
  CHECK(fitted.hierarchy.finest().positions == plain.finest().positions);
}

TEST_CASE("the loop splits the regions a fit misses its distance target under", "[hierarchy][shared]") {
  // goathead_horns: the horns' tips lie 0.0035 of the diagonal beyond the finest level fitted to
  // the default domain with its vertices on the input (centred on it, offset_balance.cpp, 0.00248)
  const TriangleMesh input = load_mesh(qptest::shared_data("corpus/goathead_horns.obj").string()).mesh;
  const SurfaceQuery query(input);
  const Domain domain = build_domain(input, query);
  FitRefinementOptions opt;
  opt.max_rounds = 2;
  HierarchyOptions on_input;
  on_input.finest_offset_passes = 0;
  const FittedHierarchy fitted = fit_with_refinement(input, query, domain, {}, on_input, opt);
  REQUIRE(fitted.rounds.size() >= 2);
  CHECK(fitted.rounds[0].figures.hausdorff > 0.0025);
  CHECK(fitted.rounds[0].missed > 0);
  CHECK(fitted.rounds[1].regions_split > 0);
  CHECK(fitted.kept > 0);
  const FitRound& kept = fitted.rounds[fitted.kept];
  CHECK(kept.missed == 0);
  CHECK(kept.figures.hausdorff <= 0.0025);
  CHECK(kept.figures.coarse_faces > fitted.rounds[0].figures.coarse_faces);
  CHECK(fitted.domain.coarse.n_faces() == kept.figures.coarse_faces);
  // every level keeps the input's topology
  const TopologySummary in = summarize_topology(input, build_topology(input));
  const TriangleMesh finest = triangulate(fitted.hierarchy.finest());
  const TopologySummary out = summarize_topology(finest, build_topology(finest));
  CHECK(out.genus == in.genus);
  CHECK(out.boundary_loops == in.boundary_loops);
  // deterministic
  const FittedHierarchy again = fit_with_refinement(input, query, domain, {}, on_input, opt);
  CHECK(again.kept == fitted.kept);
  CHECK(again.hierarchy.finest().positions == fitted.hierarchy.finest().positions);
}

TEST_CASE("auto features: a machined part that misses a target gets a round with its sharp edges", "[hierarchy]") {
  // the cube's targets set out of reach, so round 0 misses one and the machined test runs
  const TriangleMesh cube = qptest::make_cube_grid(6);
  const SurfaceQuery query(cube);
  const Domain domain = build_domain(cube, query);
  FitRefinementOptions opt;
  opt.auto_features = true;
  opt.max_rounds = 1;
  opt.targets.hausdorff = opt.targets.hausdorff_low_poly = 0; // no fit is that close
  HierarchyOptions hopt;
  hopt.levels = 3;
  const FittedHierarchy fitted = fit_with_refinement(cube, query, domain, {}, hopt, opt);
  CHECK(fitted.machined_tested);
  CHECK(fitted.machined.machined);
  REQUIRE(fitted.rounds.size() >= 2);
  CHECK(fitted.rounds[0].feature_angle_deg == 0);
  CHECK(fitted.rounds[1].feature_angle_deg == 40);
  CHECK(fitted.rounds[1].regions_split == 0);
  // the kept round is the best by the order of rounds: no other has fewer targets missed
  for (const auto& r : fitted.rounds) CHECK(fitted.rounds[fitted.kept].missed <= r.missed);
  // without auto features no round has constraints by angle, and nothing is tested
  opt.auto_features = false;
  const FittedHierarchy plain = fit_with_refinement(cube, query, domain, {}, hopt, opt);
  CHECK_FALSE(plain.machined_tested);
  for (const auto& r : plain.rounds) CHECK(r.feature_angle_deg == 0);
}

TEST_CASE("auto features: a smooth shape is tested and keeps no angle constraints", "[hierarchy]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const SurfaceQuery query(sphere);
  const Domain domain = build_domain(sphere, query);
  FitRefinementOptions opt;
  opt.auto_features = true;
  opt.max_rounds = 1;
  opt.targets.hausdorff = opt.targets.hausdorff_low_poly = 0;
  HierarchyOptions hopt;
  hopt.levels = 3;
  const FittedHierarchy fitted = fit_with_refinement(sphere, query, domain, {}, hopt, opt);
  CHECK(fitted.machined_tested);
  CHECK_FALSE(fitted.machined.machined);
  for (const auto& r : fitted.rounds) CHECK(r.feature_angle_deg == 0);
}
