// Quadrangulation by diagonals (§4.1).
#include "quadparam/domain/quadrangulation.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

namespace {
PolyMesh regular_polygon(int n) {
  PolyMesh m;
  std::vector<int> f;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    m.positions.emplace_back(std::cos(a), std::sin(a), 0.0);
    f.push_back(i);
  }
  m.add_face(f);
  return m;
}
} // namespace

TEST_CASE("shape number of squares and rectangles", "[domain]") {
  CHECK(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}) == Approx(1.0));
  CHECK(quad_shape_number({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}) == Approx(1.25));
}

TEST_CASE("2k-gons give k-1 quads, (2k+1)-gons k-1 quads and a triangle", "[domain]") {
  for (int n = 3; n <= 12; ++n) {
    const Quadrangulation q = quadrangulate(regular_polygon(n));
    const int k = n / 2;
    CHECK(q.mesh.n_faces() == (n % 2 == 0 ? k - 1 : k));
    CHECK(q.quads == k - 1);
    CHECK(q.triangles == n % 2);
    CHECK(q.other == 0);
    CHECK(q.diagonals == q.mesh.n_faces() - 1);
    CHECK(q.mesh.positions == regular_polygon(n).positions); // no Steiner points
    for (int f : q.face_parent) CHECK(f == 0);
    // all corners used, total corners = n + 2 * diagonals
    CHECK(static_cast<int>(q.mesh.face_vertices.size()) == n + 2 * q.diagonals);
  }
}

TEST_CASE("the lowest shape number quad is cut first", "[domain]") {
  // irregular hexagon: the chosen diagonal must give the lowest summed shape number of the 3
  PolyMesh m;
  const double xs[6] = {2, 1, -1, -2.5, -1, 1.2}, ys[6] = {0, 1, 1.3, 0, -1, -0.8};
  for (int i = 0; i < 6; ++i) m.positions.emplace_back(xs[i], ys[i], 0.0);
  m.add_face({0, 1, 2, 3, 4, 5});
  QuadrangulationOptions opt;
  opt.valence_weight = 0;
  const Quadrangulation q = quadrangulate(m, opt);
  REQUIRE(q.quads == 2);
  auto sum = [&](int i) { // diagonal i - i+3
    const auto& p = m.positions;
    return quad_shape_number(p[i], p[(i + 1) % 6], p[(i + 2) % 6], p[(i + 3) % 6]) +
           quad_shape_number(p[(i + 3) % 6], p[(i + 4) % 6], p[(i + 5) % 6], p[i]);
  };
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (sum(i) < sum(best)) best = i;
  const auto f0 = q.mesh.face(0);
  CHECK(std::min(f0.front(), f0.back()) == best);
  CHECK(std::max(f0.front(), f0.back()) == best + 3);
}

TEST_CASE("valence preference makes diagonal endpoints regular", "[domain]") {
  // hexagon whose vertices 1 and 4 already have valence 3 (two outer quads glued to each): the
  // diagonal 1-4 makes both regular
  PolyMesh m;
  const double xs[6] = {1, 0.5, -0.5, -1, -0.5, 0.5}, ys[6] = {0, 0.866, 0.866, 0, -0.866, -0.866};
  for (int i = 0; i < 6; ++i) m.positions.emplace_back(xs[i], ys[i], 0.0);
  m.positions.emplace_back(0.5, 2.0, 0.0);  // 6
  m.positions.emplace_back(1.5, 1.0, 0.0);  // 7
  m.positions.emplace_back(-0.5, -2.0, 0.0); // 8
  m.positions.emplace_back(-1.5, -1.0, 0.0); // 9
  m.add_face({0, 1, 2, 3, 4, 5});
  m.add_face({1, 0, 7, 6}); // vertex 1: 2 faces
  m.add_face({1, 6, 2});    // vertex 1: 3 faces
  m.add_face({4, 3, 9, 8}); // vertex 4: 2 faces
  m.add_face({4, 8, 5});    // vertex 4: 3 faces
  const Quadrangulation q = quadrangulate(m);
  const auto f0 = q.mesh.face(0);
  CHECK(std::min(f0.front(), f0.back()) == 1);
  CHECK(std::max(f0.front(), f0.back()) == 4);
}
