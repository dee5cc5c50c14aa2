// Extraction on a decimated copy (§6, --extract-faces): decimate_mesh() keeps the topology, the
// input's own vertices and the locked edges (meshoptimizer and OpenMesh); build_domain() on a copy
// maps every input triangle and gives a domain with the input's topology; a sphere four times as
// dense, extracted automatically on a copy, gets the domain of the sphere at the copy's density.
#include "quadparam/domain/build_domain.h"
#include "quadparam/domain/decimation.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/metrics/quad_quality.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>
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
  REQUIRE(d.vertex_input.size() == d.mesh.positions.size());
  for (std::size_t v = 0; v < d.vertex_input.size(); ++v) CHECK(input.positions[d.vertex_input[v]] == d.mesh.positions[v]);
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
  SECTION("OpenMesh's decimater") {
    DecimationOptions o;
    o.target_faces = 4000;
    o.method = DecimationMethod::openmesh;
    const DecimationResult d = decimate_mesh(torus, o);
    CHECK(d.method == DecimationMethod::openmesh);
    check_copy(torus, d, o.target_faces);
  }
}

TEST_CASE("decimation keeps a small component whole", "[domain]") {
  TriangleMesh m = qptest::make_torus(240, 120); // 57,600 triangles
  const TriangleMesh ball = qptest::make_icosphere(2, 0.1); // 320 triangles
  const int base = static_cast<int>(m.positions.size());
  for (const Vec3& p : ball.positions) m.positions.push_back(p + Vec3(3, 0, 0));
  for (const auto& t : ball.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  DecimationOptions o;
  o.target_faces = 4000; // the ball at this ratio: 22 triangles, below min_component_faces
  const DecimationResult d = decimate_mesh(m, o);
  const TopologySummary s = summarize_topology(d.mesh, build_topology(d.mesh));
  CHECK(s.components == 2);
  CHECK(s.non_manifold_edges == 0);
  int ball_faces = 0;
  for (const auto& t : d.mesh.triangles) ball_faces += d.vertex_input[t[0]] >= base;
  CHECK(ball_faces == static_cast<int>(ball.triangles.size()));
  CHECK(std::abs(static_cast<double>(d.mesh.triangles.size()) - o.target_faces) <= 0.02 * o.target_faces + 4);
}

TEST_CASE("a dense sphere extracted on a decimated copy gets the domain of the sphere at the copy's density",
          "[domain]") {
  // the automatic path: above auto_extract_above the domain is extracted on a copy decimated to
  // auto_extract_faces; below, on the input itself
  DomainOptions o;
  o.auto_extract_above = 40000;
  o.auto_extract_faces = 20480;
  // a sphere with low-frequency bumps, as a scan: regions from spatial clustering and the cleanup.
  // (The plain icosphere's 26 normal regions pass R1-R3 as they are on its own regular triangles,
  // while a decimated copy's irregular ones give the normal clustering 40, and 132 coarse faces.)
  auto bumpy = [](int subdivisions) {
    TriangleMesh m = qptest::make_icosphere(subdivisions);
    for (Vec3& p : m.positions) p *= 1.0 + 0.15 * std::sin(3 * p.x()) * std::cos(2 * p.y()) + 0.1 * std::sin(2 * p.z());
    return m;
  };
  const TriangleMesh sphere = bumpy(5); // 20,480 triangles: direct
  const TriangleMesh dense = bumpy(6);  // 81,920 triangles: decimated
  const Domain direct = build_domain(sphere, o);
  const Domain copy = build_domain(dense, o);
  CHECK(direct.stats.extraction_faces == static_cast<int>(sphere.triangles.size()));
  CHECK(copy.stats.input_faces == static_cast<int>(dense.triangles.size()));
  CHECK(copy.stats.extraction_faces <= 20480);
  CHECK(copy.stats.extraction_faces > 19000);
  REQUIRE(copy.triangle_region.size() == dense.triangles.size());
  REQUIRE(copy.triangle_base_face.size() == dense.triangles.size());
  // the same size (within 15 %) and quality
  const int a = direct.coarse.n_faces(), b = copy.coarse.n_faces();
  INFO("coarse faces: direct " << a << ", decimated " << b << "; normal regions " << direct.stats.normal_regions << " / "
                                << copy.stats.normal_regions << ", passing R1-R3 " << direct.stats.shape_test_passed
                                << " / " << copy.stats.shape_test_passed);
  CHECK(std::abs(b - a) <= 0.15 * a);
  const QuadQuality qa = measure_quad_quality(direct.base), qb = measure_quad_quality(copy.base);
  INFO("shape numbers: direct max " << qa.shape_max << " mean " << qa.shape_mean << ", decimated max "
                                    << qb.shape_max << " mean " << qb.shape_mean);
  REQUIRE(copy.base.is_all_quads());
  CHECK(qb.shape_max <= 8);
  CHECK(qb.shape_mean <= 1.25);
  CHECK(qb.shape_mean <= qa.shape_mean + 0.05);
  // M_H0 of a sphere: closed, genus 0
  std::map<std::pair<int, int>, int> edges;
  for (int f = 0; f < copy.base.n_faces(); ++f) {
    const auto face = copy.base.face(f);
    for (std::size_t k = 0; k < face.size(); ++k) {
      const int u = face[k], v = face[(k + 1) % face.size()];
      ++edges[{std::min(u, v), std::max(u, v)}];
    }
  }
  for (const auto& [e, n] : edges) CHECK(n == 2);
  CHECK(copy.base.n_vertices() - static_cast<long long>(edges.size()) + copy.base.n_faces() == 2);
  // M_H0's vertices on the dense input: those on region borders lie on the copy's border edges
  // (chords of the dense surface), within 0.03 % of the diagonal (about 3.5) of it
  const SurfaceQuery surface(dense);
  for (const Vec3& p : copy.base.positions) CHECK(surface.closest_point(p).distance < 1e-3);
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

