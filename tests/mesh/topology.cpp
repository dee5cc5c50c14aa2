// Tests for corner adjacency and the topology summary on procedural meshes.
#include "quadparam/mesh/topology.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

namespace {
TopologySummary summarize(const TriangleMesh& m) { return summarize_topology(m, build_topology(m)); }
} // namespace

TEST_CASE("closed genus-0 meshes", "[mesh]") {
  const auto s = summarize(qptest::make_cube_grid(3));
  CHECK(s.faces == 6 * 9 * 2);
  CHECK(s.components == 1);
  CHECK(s.boundary_loops == 0);
  CHECK(s.genus == 0);
  CHECK(s.non_manifold_edges == 0);
  CHECK(s.vertices - s.edges + s.faces == 2);
}

TEST_CASE("torus has genus 1", "[mesh]") {
  const auto s = summarize(qptest::make_torus(24, 12));
  CHECK(s.genus == 1);
  CHECK(s.boundary_loops == 0);
  REQUIRE(s.genus_per_component.size() == 1);
}

TEST_CASE("open cylinder has two boundary loops", "[mesh]") {
  const auto s = summarize(qptest::make_open_cylinder(16, 4));
  CHECK(s.boundary_loops == 2);
  CHECK(s.boundary_edges == 32);
  CHECK(s.genus == 0);
}

TEST_CASE("two components and a non-manifold edge are detected", "[mesh]") {
  TriangleMesh m = qptest::make_tetrahedron();
  TriangleMesh b = qptest::make_tetrahedron();
  const int off = static_cast<int>(m.positions.size());
  for (auto p : b.positions) m.positions.push_back(p + Vec3(5, 0, 0));
  for (auto t : b.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  auto s = summarize(m);
  CHECK(s.components == 2);
  CHECK(s.genus_per_component.size() == 2);
  // a third face on edge (0,1) of the first tetrahedron
  m.positions.emplace_back(0, 0, 5);
  m.triangles.push_back({0, 1, static_cast<int>(m.positions.size()) - 1});
  s = summarize(m);
  CHECK(s.non_manifold_edges == 1);
}
