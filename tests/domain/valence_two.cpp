// Removal of the interior M_H0 vertices of valence 2 (domain/valence_two.h): two quads with a
// straight angle at their shared corner become the quad of their other corners; a folded pair,
// a vertex on a boundary or a constraint is left as it is.
#include "quadparam/domain/valence_two.h"

#include <catch2/catch.hpp>

using namespace quadparam;

namespace {

// v = (1, 1) between a = (0, 1) and b = (2, 1), a straight angle in both quads; f1 below, f2 above
BaseMesh straight_pair(double f2_y = 2.0) {
  BaseMesh base;
  base.mesh.positions = {{1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {2, 1, 0}, {1, f2_y, 0}};
  base.mesh.add_face({0, 1, 2, 3}); // (v, a, f1, b)
  base.mesh.add_face({0, 3, 4, 1}); // (v, b, f2, a)
  base.face_coarse_face = {0, 1};
  base.triangle_base_face = {0, 1, 1, 0};
  return base;
}

} // namespace

TEST_CASE("a valence-2 vertex at a straight angle is removed and its two quads merged", "[domain]") {
  BaseMesh base = straight_pair();
  CHECK(remove_valence_two_vertices(base) == 1);
  REQUIRE(base.mesh.n_faces() == 1);
  REQUIRE(base.mesh.n_vertices() == 4);
  CHECK(base.mesh.is_all_quads());
  CHECK(base.face_coarse_face == std::vector<int>{0});
  CHECK(base.triangle_base_face == std::vector<int>{0, 0, 0, 0});
  // the merged quad is the diamond a, f1, b, f2 (renumbered: v was vertex 0)
  const auto f = base.mesh.face(0);
  CHECK(std::vector<int>(f.begin(), f.end()) == std::vector<int>{0, 1, 2, 3});
  CHECK(base.mesh.positions[0] == Vec3(0, 1, 0));
}

TEST_CASE("a folded pair, a sharp vertex or a disabled pass keeps its valence-2 vertex", "[domain]") {
  BaseMesh folded = straight_pair(0.5); // f2 on f1's side of a-b: the merged quad would be a bow-tie
  CHECK(remove_valence_two_vertices(folded) == 0);
  CHECK(folded.mesh.n_faces() == 2);
  BaseMesh sharp = straight_pair();
  sharp.mesh.sharp_vertices = {0};
  CHECK(remove_valence_two_vertices(sharp) == 0);
  BaseMesh crease = straight_pair();
  crease.mesh.sharp_edges = {{0, 1}};
  CHECK(remove_valence_two_vertices(crease) == 0);
  BaseMesh off = straight_pair();
  ValenceTwoOptions opt;
  opt.enabled = false;
  CHECK(remove_valence_two_vertices(off, opt) == 0);
  CHECK(off.mesh.n_faces() == 2);
}
