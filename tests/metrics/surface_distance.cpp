// Metro-style surface distances, volume ratio and flipped faces (§6) on shapes with known answers.
#include "quadparam/metrics/surface_distance.h"

#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

namespace {

PolyMesh to_poly(const TriangleMesh& t, double scale = 1.0) {
  PolyMesh p;
  for (const Vec3& x : t.positions) p.positions.push_back(scale * x);
  for (const auto& tri : t.triangles) p.add_face({tri[0], tri[1], tri[2]});
  return p;
}

} // namespace

TEST_CASE("identical surfaces are at distance zero", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(3);
  const SurfaceQuery q(s);
  const SurfaceDistance d = measure_surface_distance(s, q, to_poly(s));
  CHECK(d.hausdorff < 1e-6);
  CHECK(d.rms < 1e-6);
  CHECK(d.volume_ratio == Approx(1.0).epsilon(1e-12));
  CHECK(d.flipped_faces == 0);
  CHECK(d.bbox_diagonal == Approx(bounding_box_diagonal(s.positions)));
  CHECK(d.input_to_mesh.points == 200000 + static_cast<long long>(s.positions.size()));
}

TEST_CASE("concentric spheres are at the radius difference", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(5);
  const SurfaceQuery q(s);
  SurfaceDistanceOptions o;
  o.samples = 50000;
  const SurfaceDistance d = measure_surface_distance(s, q, to_poly(s, 1.1), o);
  const double diag = bounding_box_diagonal(s.positions);
  // 0.1 apart, up to the icosphere's sagitta (< 1e-4)
  CHECK(d.hausdorff * diag == Approx(0.1).margin(3e-4));
  CHECK(d.mean * diag == Approx(0.1).margin(3e-4));
  CHECK(d.rms * diag == Approx(0.1).margin(3e-4));
  CHECK(d.input_to_mesh.max * diag == Approx(0.1).margin(3e-4));
  CHECK(d.mesh_to_input.max * diag == Approx(0.1 * 1.0).margin(3e-4));
  CHECK(d.volume_ratio == Approx(1.331).epsilon(1e-9));
}

TEST_CASE("a bump is found by the Hausdorff distance, not by the RMS", "[metrics]") {
  const TriangleMesh grid = qptest::make_grid(40, 40, 1.0);
  const SurfaceQuery q(grid);
  PolyMesh bumped = to_poly(grid);
  bumped.positions[20 * 41 + 20].z() = 0.05; // one vertex lifted
  const SurfaceDistance d = measure_surface_distance(grid, q, bumped);
  const double diag = bounding_box_diagonal(grid.positions);
  CHECK(d.mesh_to_input.max * diag == Approx(0.05).epsilon(1e-9));
  CHECK(d.rms * diag < 0.005);
  CHECK(std::isnan(d.volume_ratio)); // open surfaces have no volume ratio
  CHECK(d.flipped_faces == 0);
}

TEST_CASE("faces against the input normal are counted as flipped", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(2);
  const SurfaceQuery q(s);
  PolyMesh p = to_poly(s);
  for (int f = 0; f < 7; ++f) std::swap(p.face_vertices[3 * f + 1], p.face_vertices[3 * f + 2]);
  SurfaceDistanceOptions o;
  o.samples = 1000;
  CHECK(measure_surface_distance(s, q, p, o).flipped_faces == 7);
  o.count_flips = false;
  CHECK(measure_surface_distance(s, q, p, o).flipped_faces == -1);
}

TEST_CASE("sampling is seeded", "[metrics]") {
  const TriangleMesh s = qptest::make_torus(40, 20);
  const SurfaceQuery q(s);
  const TriangleMesh t = qptest::make_torus(12, 8);
  SurfaceDistanceOptions o;
  o.samples = 20000;
  const SurfaceDistance a = measure_surface_distance(s, q, to_poly(t), o);
  const SurfaceDistance b = measure_surface_distance(s, q, to_poly(t), o);
  CHECK(a.hausdorff == b.hausdorff);
  CHECK(a.rms == b.rms);
  o.seed = 5;
  const SurfaceDistance c = measure_surface_distance(s, q, to_poly(t), o);
  CHECK(c.rms != a.rms);
  CHECK(c.rms == Approx(a.rms).epsilon(0.05));
  CHECK_THROWS_AS(measure_surface_distance(s, q, PolyMesh{}), std::invalid_argument);
}
