// Constraint edges (§5): boundaries always, dihedral angle and explicit edges optional.
#include "quadparam/segment/constraints.h"
#include "test_common.h"

#include <catch2/catch.hpp>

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
