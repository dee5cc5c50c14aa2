// Tests for the Embree-backed SurfaceQuery on analytic shapes.
#include "quadparam/mesh/surface_query.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <limits>
#include <mutex>
#include <random>
#include <set>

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

TEST_CASE("closest_point_near gives closest_point's answer near and far from the surface", "[mesh]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const SurfaceQuery q(sphere);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  int near_points = 0;
  // Distances from 1e-6 to 3 radii: inside every bound of closest_point_near, between them and beyond.
  for (int i = 0; i < 2000; ++i) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    const double offset = std::pow(10.0, -6.0 + 6.5 * (i % 100) / 100.0) * (i % 2 ? 1 : -0.5);
    const Vec3 p = dir * (1.0 + offset);
    const ClosestPoint a = q.closest_point(p), b = q.closest_point_near(p);
    REQUIRE(b.found());
    REQUIRE(a.triangle == b.triangle);
    REQUIRE(a.distance == b.distance);
    REQUIRE(a.point == b.point);
    // After a bounded miss the rest of the search gives the same point.
    const double searched = 0.5 * a.distance;
    REQUIRE_FALSE(q.closest_point(p, searched).found());
    const ClosestPoint c = q.closest_point_near(p, searched);
    REQUIRE(c.triangle == a.triangle);
    REQUIRE(c.distance == a.distance);
    near_points += std::abs(offset) < 1e-3;
  }
  CHECK(near_points > 500);
  // Vertices and edge midpoints: equal distances to several triangles, the same one chosen.
  for (std::size_t v = 0; v < sphere.positions.size(); v += 7) {
    const Vec3 p = sphere.positions[v] * 1.0001;
    REQUIRE(q.closest_point(p).triangle == q.closest_point_near(p).triangle);
  }
  const auto& t = sphere.triangles[3];
  const Vec3 mid = 0.5 * (sphere.positions[t[0]] + sphere.positions[t[1]]);
  CHECK(q.closest_point(mid).triangle == q.closest_point_near(mid).triangle);
  // An empty mesh finds nothing.
  CHECK_FALSE(SurfaceQuery(TriangleMesh{}).closest_point_near(Vec3::Zero()).found());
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

TEST_CASE("a refittable query answers for moved vertices like a new one", "[mesh]") {
  TriangleMesh sphere = qptest::make_icosphere(3);
  SurfaceQuery q(sphere, SurfaceQuery::Build::refittable);
  // move every vertex: stretch along x and push one vertex far out (the structure must grow)
  for (Vec3& p : sphere.positions) p.x() *= 1.7;
  sphere.positions[5] *= 3.0;
  q.update_positions(sphere.positions);
  const SurfaceQuery fresh(sphere);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const ClosestPoint a = q.closest_point(p), b = fresh.closest_point(p);
    REQUIRE(a.found());
    REQUIRE(b.found());
    CHECK(a.distance == Approx(b.distance).epsilon(1e-12).margin(1e-12));
    const Vec3 d = Vec3(0.05, 0.1, 1).normalized();
    const RayHit ra = q.intersect(p, -p.normalized() + 0.1 * d), rb = fresh.intersect(p, -p.normalized() + 0.1 * d);
    CHECK(ra.hit() == rb.hit());
    if (ra.hit() && rb.hit()) CHECK(ra.t == Approx(rb.t).epsilon(1e-9));
  }
  // the far vertex is found where it moved to
  CHECK(q.closest_point(sphere.positions[5] * 1.01).distance < 0.05);
  // only a refittable query with the same vertex count can be updated
  CHECK_THROWS_AS(q.update_positions(std::vector<Vec3>(3, Vec3::Zero())), std::invalid_argument);
  SurfaceQuery fixed(sphere);
  CHECK_THROWS_AS(fixed.update_positions(sphere.positions), std::invalid_argument);
}

TEST_CASE("intersect_all reports every crossing between tnear and tfar", "[mesh]") {
  // Five parallel unit squares at z = 0..4, two triangles each.
  TriangleMesh stack;
  for (int k = 0; k < 5; ++k) {
    const int b = static_cast<int>(stack.positions.size());
    for (const Vec2& c : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)}) stack.positions.emplace_back(c.x(), c.y(), k);
    stack.triangles.push_back({b, b + 1, b + 2});
    stack.triangles.push_back({b, b + 2, b + 3});
  }
  const SurfaceQuery q(stack, SurfaceQuery::Build::fast);
  std::vector<Ray> rays(3);
  rays[0].origin = Vec3(0.3, 0.6, -1); // through all five squares
  rays[0].dir = Vec3(0, 0, 1);
  rays[1] = rays[0];                     // from z = 0.5 to z = 2.5: squares 1 and 2 only
  rays[1].tnear = 1.5;
  rays[1].tfar = 3.5;
  rays[2].origin = Vec3(2, 2, -1);       // outside the stack
  rays[2].dir = Vec3(0, 0, 1);
  std::mutex lock;
  std::vector<std::set<int>> layers(rays.size());
  q.intersect_all(rays, [&](std::size_t i, int t) {
    std::lock_guard<std::mutex> g(lock);
    layers[i].insert(t / 2);
  });
  CHECK(layers[0] == std::set<int>{0, 1, 2, 3, 4});
  CHECK(layers[1] == std::set<int>{1, 2});
  CHECK(layers[2].empty());
  // The nearest-hit queries are unchanged by the collecting filter.
  const RayHit h = q.intersect(rays[1].origin, rays[1].dir, rays[1].tnear, rays[1].tfar);
  REQUIRE(h.hit());
  CHECK(h.t == Approx(2.0));
}

TEST_CASE("rays and points Embree cannot take hit nothing instead of reaching it", "[mesh]") {
  // Debian's Embree asserts on a ray whose origin or direction is not finite or beyond about 1.8e18
  // in single precision; every query path turns such a ray or point into a miss.
  const SurfaceQuery q(qptest::make_icosphere(3));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<Vec3, Vec3>> bad = {{Vec3(nan, 0, 3), Vec3(0, 0, -1)},
                                                  {Vec3(0, 0, 3), Vec3(0, nan, -1)},
                                                  {Vec3(0, 0, inf), Vec3(0, 0, -1)},
                                                  {Vec3(0, 0, 1e39), Vec3(0, 0, -1)}, // finite, not in float
                                                  {Vec3(0, 0, 3), Vec3(0, 0, -1e30)}};
  for (const auto& [o, d] : bad) CHECK_FALSE(q.intersect(o, d).hit());
  CHECK_FALSE(q.closest_point(Vec3(nan, 0, 0)).found());
  CHECK_FALSE(q.closest_point(Vec3(0, 1e39, 0)).found());
  CHECK_FALSE(q.closest_point_near(Vec3(0, 0, -inf)).found());
  // Batched and collecting casts: the bad rays miss, the good ones among them still hit.
  std::vector<Ray> rays(600);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    rays[i].origin = Vec3(0.3 * std::cos(0.01 * i), 0.3 * std::sin(0.01 * i), 3);
    rays[i].dir = Vec3(0, 0, -1);
    if (i % 7 == 3) rays[i].origin = bad[i % bad.size()].first, rays[i].dir = bad[i % bad.size()].second;
  }
  std::vector<RayHit> hits(rays.size());
  q.intersect(rays, hits);
  std::vector<int> crossings(rays.size(), 0);
  std::mutex lock;
  q.intersect_all(rays, [&](std::size_t i, int) {
    std::lock_guard<std::mutex> g(lock);
    ++crossings[i];
  });
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const bool is_bad = i % 7 == 3;
    CHECK(hits[i].hit() == !is_bad);
    CHECK((crossings[i] > 0) == !is_bad);
  }
}

TEST_CASE("closest-point queries visit few triangles on a surface, many on a polygon soup", "[mesh]") {
  auto centres = [](const TriangleMesh& m) {
    std::vector<Vec3> c;
    for (const auto& t : m.triangles) c.push_back((m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0);
    return c;
  };
  const TriangleMesh sphere = qptest::make_icosphere(4); // 5120 triangles, edges about 0.06
  const double clean = SurfaceQuery(sphere).mean_closest_point_visits(centres(sphere));
  // the same triangles with every vertex moved by noise of about six edge lengths
  const TriangleMesh noisy = qptest::make_noisy_sphere();
  const double soup = SurfaceQuery(noisy).mean_closest_point_visits(centres(noisy));
  INFO("clean " << clean << ", soup " << soup);
  CHECK(clean >= 1);
  CHECK(clean < 20);
  CHECK(soup > 256);
  CHECK(SurfaceQuery(noisy).mean_closest_point_visits({}) == 0);
}
