// Tests for the Embree-backed SurfaceQuery on analytic shapes.
#include "quadparam/mesh/surface_query.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <random>

using namespace quadparam;

TEST_CASE("rays hit the unit cube at the expected distance", "[mesh]") {
  const SurfaceQuery q(qptest::make_cube_grid(2, 2.0));
  const RayHit h = q.intersect(Vec3(0.1, 0.2, 5), Vec3(0, 0, -1));
  REQUIRE(h.hit());
  CHECK(h.t == Approx(4.0));
  CHECK_FALSE(q.intersect(Vec3(3, 3, 5), Vec3(0, 0, -1)).hit());
  CHECK_FALSE(q.intersect(Vec3(0, 0, 5), Vec3(0, 0, -1), 0, 3.5).hit());
}

TEST_CASE("closest points on a sphere are radial", "[mesh]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const SurfaceQuery q(sphere);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    if (p.norm() < 0.1) continue;
    const ClosestPoint c = q.closest_point(p);
    REQUIRE(c.found());
    CHECK(c.distance == Approx(std::abs(p.norm() - 1.0)).margin(0.01));
    CHECK((c.point - p).norm() == Approx(c.distance));
  }
  CHECK_FALSE(q.closest_point(Vec3(5, 0, 0), 1.0).found());
}

TEST_CASE("batched rays agree with single rays", "[mesh]") {
  const SurfaceQuery q(qptest::make_icosphere(3));
  std::vector<Ray> rays(1000);
  for (int i = 0; i < 1000; ++i) {
    const double a = i * 0.0123;
    rays[i].origin = Vec3(std::cos(a) * 0.5, std::sin(a) * 0.5, 3);
    rays[i].dir = Vec3(0, 0, -1);
  }
  std::vector<RayHit> hits(rays.size());
  q.intersect(rays, hits);
  for (int i = 0; i < 1000; i += 37) {
    const RayHit h = q.intersect(rays[i].origin, rays[i].dir);
    CHECK(h.triangle == hits[i].triangle);
    CHECK(h.t == Approx(hits[i].t));
  }
}
