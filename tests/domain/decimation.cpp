// Extraction on a decimated copy (§6, --extract-faces): decimate_mesh() keeps the topology, the
// input's own vertices and the locked edges; build_domain() on a copy maps every input triangle and
// gives a domain with the input's topology.
#include "quadparam/domain/build_domain.h"
#include "quadparam/domain/decimation.h"
#include "quadparam/mesh/topology.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <map>

using namespace quadparam;

namespace {
void check_copy(const TriangleMesh& input, const DecimationResult& d, long long target) {
  const TopologySummary a = summarize_topology(input, build_topology(input));
  const TopologySummary b = summarize_topology(d.mesh, build_topology(d.mesh));
  CHECK(b.non_manifold_edges == 0);
  CHECK(b.non_manifold_vertices == 0);
  CHECK(b.components == a.components);
  CHECK(b.boundary_loops == a.boundary_loops);
  CHECK(b.genus_per_component == a.genus_per_component);
  CHECK(b.vertices == static_cast<int>(d.mesh.positions.size())); // no unused vertex left behind
  CHECK(std::abs(static_cast<double>(d.mesh.triangles.size()) - target) <= 0.02 * target + 4);
  // every vertex of the copy is one of the input's (within float rounding of OpenMesh's points)
  std::map<std::array<float, 3>, int> input_points;
  for (const Vec3& p : input.positions)
    input_points[{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())}] = 1;
  for (const Vec3& p : d.mesh.positions)
    CHECK(input_points.count({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())}) == 1);
}
} // namespace

TEST_CASE("decimation keeps the topology, the input's vertices and the locked edges", "[domain]") {
  const TriangleMesh torus = qptest::make_torus(240, 120); // 57,600 triangles, genus 1
  SECTION("a closed surface of genus 1") {
    DecimationOptions o;
    o.target_faces = 4000;
    const DecimationResult d = decimate_mesh(torus, o);
    check_copy(torus, d, o.target_faces);
  }
  SECTION("a small reduction") {
    DecimationOptions o;
    o.target_faces = 20000;
    const DecimationResult d = decimate_mesh(torus, o);
    check_copy(torus, d, o.target_faces);
  }
  SECTION("locked edges: the locked vertices and edges survive") {
    DecimationOptions o;
    o.target_faces = 4000;
    for (int i = 0; i < 240; ++i) o.locked_edges.push_back({i * 120, ((i + 1) % 240) * 120}); // a ring
    const DecimationResult d = decimate_mesh(torus, o);
    check_copy(torus, d, o.target_faces);
    CHECK(d.locked_edges.size() == o.locked_edges.size());
  }
  SECTION("an open surface keeps its rim") {
    const TriangleMesh grid = qptest::make_grid(150, 150); // 45,000 triangles, one boundary loop
    DecimationOptions o;
    o.target_faces = 3000;
    const DecimationResult d = decimate_mesh(grid, o);
    check_copy(grid, d, o.target_faces);
  }
}

TEST_CASE("a domain extracted on a decimated copy covers the full input with its topology", "[domain]") {
  const TriangleMesh torus = qptest::make_torus(240, 120);
  DomainOptions o;
  o.extract_faces = 5000;
  const Domain d = build_domain(torus, o);
  CHECK(d.stats.input_faces == static_cast<int>(torus.triangles.size()));
  CHECK(d.stats.extraction_faces < 6000);
  REQUIRE(d.triangle_region.size() == torus.triangles.size());
  REQUIRE(d.triangle_base_face.size() == torus.triangles.size());
  for (std::size_t t = 0; t < torus.triangles.size(); ++t) {
    REQUIRE(d.triangle_region[t] >= 0);
    REQUIRE(d.triangle_region[t] < d.coarse.n_faces());
    REQUIRE(d.triangle_base_face[t] >= 0);
    REQUIRE(d.triangle_base_face[t] < d.base.n_faces());
  }
  REQUIRE(d.base.is_all_quads());
  // M_H0 of a torus: closed, genus 1 (V - E + F = 0)
  std::map<std::pair<int, int>, int> edges;
  for (int f = 0; f < d.base.n_faces(); ++f) {
    const auto face = d.base.face(f);
    for (std::size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [e, n] : edges) CHECK(n == 2);
  CHECK(d.base.n_vertices() - static_cast<long long>(edges.size()) + d.base.n_faces() == 0);
  // corners of M_B are input vertices
  for (const Vec3& p : d.coarse.positions) {
    bool on_input = false;
    for (const Vec3& q : torus.positions) on_input = on_input || (p - q).norm() < 1e-12;
    CHECK(on_input);
  }
}
