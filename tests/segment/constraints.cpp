// Constraint edges (§5): boundaries always, dihedral angle and explicit edges optional.
#include "quadparam/segment/constraints.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace quadparam;

TEST_CASE("boundaries are always constraints", "[segment]") {
  const TriangleMesh cyl = qptest::make_open_cylinder(16, 4);
  const Constraints c = find_constraints(cyl, build_topology(cyl));
  CHECK(c.boundary_edges == 32);
  CHECK(c.interior_edges() == 0);
}

TEST_CASE("dihedral feature edges of a cube", "[segment]") {
  const TriangleMesh cube = qptest::make_cube_grid(3);
  const MeshTopology topo = build_topology(cube);
  CHECK(find_constraints(cube, topo).interior_edges() == 0);
  ConstraintOptions opt;
  opt.feature_angle_deg = 45;
  const Constraints c = find_constraints(cube, topo, opt);
  CHECK(c.dihedral_edges == 12 * 3); // 12 cube edges, 3 mesh edges each
  int flagged = 0;
  for (auto f : c.corner_constrained) flagged += f;
  CHECK(flagged == 2 * 36);
}

TEST_CASE("explicit feature edges", "[segment]") {
  const TriangleMesh grid = qptest::make_grid(3, 3);
  const MeshTopology topo = build_topology(grid);
  ConstraintOptions opt;
  opt.feature_edges = {{5, 6}, {6, 5}, {5, 9}}; // (6,5) repeats (5,6)
  const Constraints c = find_constraints(grid, topo, opt);
  CHECK(c.explicit_edges == 2);
  opt.feature_edges = {{0, 15}};
  CHECK_THROWS_AS(find_constraints(grid, topo, opt), InputError);
  opt.feature_edges = {{0, 999}};
  CHECK_THROWS_AS(find_constraints(grid, topo, opt), InputError);
}

TEST_CASE("short lone creases are dropped, feature lines and creases reaching a boundary stay", "[segment]") {
  // The cube's 36 dihedral edges form one connected set: kept at any minimum up to 36.
  const TriangleMesh cube = qptest::make_cube_grid(3);
  const MeshTopology topo = build_topology(cube);
  ConstraintOptions opt;
  opt.feature_angle_deg = 45;
  opt.min_feature_edges = 36;
  CHECK(find_constraints(cube, topo, opt).dihedral_edges == 36);
  opt.min_feature_edges = 37; // closed: nothing anchors it
  const Constraints dropped = find_constraints(cube, topo, opt);
  CHECK(dropped.dihedral_edges == 0);
  CHECK(dropped.dropped_short_edges == 36);
  CHECK(std::count(dropped.corner_constrained.begin(), dropped.corner_constrained.end(), 1) == 0);
  // An explicit feature edge stays whatever the minimum.
  opt.feature_edges = {{cube.triangles[0][0], cube.triangles[0][1]}};
  CHECK(find_constraints(cube, topo, opt).interior_edges() >= 1);
  // A grid folded by 60 degrees along x = 1/3: a crease of three edges between two boundary vertices.
  TriangleMesh grid = qptest::make_grid(3, 3);
  for (Vec3& p : grid.positions)
    if (p.x() > 1.0 / 3 + 1e-9) p.z() = (p.x() - 1.0 / 3) * std::sqrt(3.0);
  const MeshTopology gt = build_topology(grid);
  ConstraintOptions fold;
  fold.feature_angle_deg = 40;
  const Constraints c = find_constraints(grid, gt, fold); // default minimum 4
  CHECK(c.dihedral_edges == 3);
  CHECK(c.dropped_short_edges == 0);
}

TEST_CASE("a cube is a machined part, a sphere and a torus are not", "[segment]") {
  {
    // flat faces cut into triangles, twelve edges bent by 90 degrees: 12 edges of length 1 over a
    // diagonal of sqrt(3)
    const TriangleMesh cube = qptest::make_cube_grid(4);
    const MachinedEdges m = detect_machined_edges(cube, build_topology(cube));
    CHECK(m.machined);
    CHECK(m.feature_angle_deg == 40);
    CHECK(m.sharp_edges == 12 * 4);
    CHECK(m.sharp_length == Approx(12.0 / std::sqrt(3.0)).epsilon(1e-9));
    CHECK(m.flat_share > 0.5);
  }
  {
    // every edge bends a little, none by 40 degrees
    const TriangleMesh sphere = qptest::make_icosphere(3);
    const MachinedEdges m = detect_machined_edges(sphere, build_topology(sphere));
    CHECK_FALSE(m.machined);
    CHECK(m.feature_angle_deg == 0);
    CHECK(m.flat_share == 0);
    CHECK(m.sharp_edges == 0);
  }
  {
    const TriangleMesh torus = qptest::make_torus(32, 16);
    CHECK_FALSE(detect_machined_edges(torus, build_topology(torus)).machined);
  }
}

TEST_CASE("machined: flat faces without long sharp lines are not enough", "[segment]") {
  // a flat grid: every edge flat, no sharp edge at all
  const TriangleMesh grid = qptest::make_grid(8, 8);
  const MachinedEdges m = detect_machined_edges(grid, build_topology(grid));
  CHECK(m.flat_share == 1.0);
  CHECK(m.sharp_length == 0);
  CHECK_FALSE(m.machined);
  // and a cube whose sharp lines are asked to be longer than they are
  const TriangleMesh cube = qptest::make_cube_grid(2);
  MachinedEdgeOptions opt;
  opt.min_sharp_length = 7.0; // the cube has 6.93 diagonals of sharp edges
  CHECK_FALSE(detect_machined_edges(cube, build_topology(cube), opt).machined);
}
