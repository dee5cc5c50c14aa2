// Quadrangulation by diagonals (§4.1).
#include "quadparam/domain/quadrangulation.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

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

// Unit normal (Newell's) of face f of m.
Vec3 face_normal(const PolyMesh& m, int f) {
  const auto fv = m.face(f);
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < fv.size(); ++i) n += m.positions[fv[i]].cross(m.positions[fv[(i + 1) % fv.size()]]);
  return n.normalized();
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

namespace {
PolyMesh polygon(const std::vector<Vec3>& corners) {
  PolyMesh m;
  std::vector<int> f;
  for (const Vec3& p : corners) {
    f.push_back(static_cast<int>(m.positions.size()));
    m.positions.push_back(p);
  }
  m.add_face(f);
  return m;
}

// Newell normal of a face (twice its area vector)
Vec3 area_vector(const PolyMesh& m, int f) {
  const auto fv = m.face(f);
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < fv.size(); ++i)
    n += m.positions[fv[i]].cross(m.positions[fv[(i + 1) % fv.size()]]);
  return 0.5 * n;
}

// Every piece convex about the polygon's normal with corners in [12, 168] degrees, and the pieces
// tile the polygon (their areas add up: no piece reaches outside).
void check_pieces_inside(const PolyMesh& poly, const Quadrangulation& q) {
  const Vec3 n = area_vector(poly, 0).normalized();
  double area = 0;
  for (int f = 0; f < q.mesh.n_faces(); ++f) {
    const auto fv = q.mesh.face(f);
    const int s = static_cast<int>(fv.size());
    INFO("piece " << f << " of " << s << " corners");
    for (int i = 0; i < s; ++i) {
      const Vec3& p = q.mesh.positions[fv[i]];
      const Vec3 a = q.mesh.positions[fv[(i + 1) % s]] - p, b = q.mesh.positions[fv[(i + s - 1) % s]] - p;
      const double angle = std::atan2(a.cross(b).dot(n), a.dot(b)) * 180 / M_PI; // < 0: reflex
      CHECK(angle >= 12 - 1e-9);
      CHECK(angle <= 168 + 1e-9);
    }
    area += area_vector(q.mesh, f).dot(n);
  }
  CHECK(area == Approx(area_vector(poly, 0).norm()));
}
} // namespace

TEST_CASE("flat corners along a straight curve are split by diagonals from them", "[domain]") {
  SECTION("a quad with a T-junction corner: two triangles") {
    const PolyMesh m = polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}});
    const Quadrangulation q = quadrangulate(m);
    CHECK(q.triangles == 2);
    CHECK(q.quads == 0);
    CHECK(q.diagonals == 1);
    const auto f0 = q.mesh.face(0);
    CHECK(std::find(f0.begin(), f0.end(), 1) != f0.end()); // the diagonal starts at the flat corner
    CHECK(std::find(f0.begin(), f0.end(), 3) != f0.end());
    check_pieces_inside(m, q);
  }
  SECTION("a pentagon with two adjacent flat corners: three triangles") {
    // one quad and one triangle would keep a flat corner in a piece (one diagonal has two ends)
    const PolyMesh m = polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {1.5, 1.2, 0}});
    const Quadrangulation q = quadrangulate(m);
    CHECK(q.triangles == 3);
    CHECK(q.diagonals == 2);
    check_pieces_inside(m, q);
  }
  SECTION("a hexagon with one flat corner: two quads split at it") {
    const PolyMesh m = polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2.5, 1, 0}, {1, 1.6, 0}, {-0.5, 1, 0}});
    const Quadrangulation q = quadrangulate(m);
    CHECK(q.quads == 2);
    CHECK(q.triangles == 0);
    check_pieces_inside(m, q);
  }
}

TEST_CASE("a reflex corner is split and no piece reaches outside the polygon", "[domain]") {
  // A coarse pentagon of fandisk (feature angle 60) whose corner 1 is reflex, where a feature curve
  // bends: the lowest shape number quad leaves the triangle (4, 0, 1) -- outside the polygon,
  // in its notch. Its Catmull-Clark face point then lies across the polygon's border and projects
  // onto the curve: M_H0 quads of zero area.
  const PolyMesh m = polygon({{2.51946, 13.2110, -2.32945},
                              {2.42790, 13.1952, -2.32666},
                              {2.42790, 13.0807, -2.30648},
                              {1.88930, 13.2903, -2.34340},
                              {2.31570, 13.5387, -2.38720}});
  const Quadrangulation q = quadrangulate(m);
  CHECK(q.quads + q.triangles == q.mesh.n_faces());
  check_pieces_inside(m, q);
  for (int f = 0; f < q.mesh.n_faces(); ++f) {
    const auto fv = q.mesh.face(f);
    auto has = [&](int v) { return std::find(fv.begin(), fv.end(), v) != fv.end(); };
    const bool notch = fv.size() == 3 && has(0) && has(1) && has(2);
    CHECK_FALSE(notch);
  }
  SECTION("the plain rule (test off) cuts the notch triangle, as the paper's rule alone does") {
    QuadrangulationOptions plain;
    plain.min_corner_angle_deg = 0;
    const Quadrangulation p = quadrangulate(m, plain);
    REQUIRE(p.mesh.n_faces() == 2);
    const auto tri = p.mesh.face(p.mesh.face_size(0) == 3 ? 0 : 1);
    std::vector<int> sorted(tri.begin(), tri.end());
    std::sort(sorted.begin(), sorted.end());
    CHECK(sorted == std::vector<int>{0, 1, 2});
  }
}

TEST_CASE("convex polygons keep the plain rule's split", "[domain]") {
  // the admissibility test changes nothing where every piece of the plain rule is admissible
  for (int n = 4; n <= 10; ++n) {
    const PolyMesh m = regular_polygon(n);
    QuadrangulationOptions plain;
    plain.min_corner_angle_deg = 0;
    const Quadrangulation a = quadrangulate(m), b = quadrangulate(m, plain);
    CHECK(a.mesh.face_vertices == b.mesh.face_vertices);
    CHECK(a.mesh.face_offsets == b.mesh.face_offsets);
  }
}

TEST_CASE("no piece stands across its polygon", "[domain]") {
  // the corner polygon of a region that wraps round a rounded edge of a CAD part (from the
  // anchor scan): its corners 6, 0, 1, 2 run along the rim, and the quad they span is nearly
  // perpendicular to the polygon, so its M_H0 points would project onto the neighbouring face
  PolyMesh m;
  m.positions = {{0.005, 0.063, 0.163}, {0.058, 0.097, 0.11}, {0.07, 0.096, 0.098}, {0.13, 0.096, 0.162},
                 {0.162, 0.097, 0.215}, {0.077, 0.049, 0.248}, {-0.007, 0.033, 0.175}};
  m.add_face({0, 1, 2, 3, 4, 5, 6});
  const Vec3 n = face_normal(m, 0);
  auto max_tilt = [&](const Quadrangulation& q) {
    double worst = 0;
    for (int f = 0; f < q.mesh.n_faces(); ++f)
      worst = std::max(worst, std::acos(std::clamp(face_normal(q.mesh, f).dot(n), -1.0, 1.0)) * 180 / M_PI);
    return worst;
  };
  QuadrangulationOptions off;
  off.max_piece_tilt_deg = 0;
  const Quadrangulation plain = quadrangulate(m, off), tested = quadrangulate(m);
  CHECK(max_tilt(plain) > 80);
  CHECK(max_tilt(tested) <= 80);
  CHECK(tested.quads == 2);
  CHECK(tested.triangles == 1);
}

TEST_CASE("angles at sharp corners are measured in the polygon's plane", "[domain]") {
  // a tall wall (2 x 10, in the xz-plane) whose top side bends by 90 degrees in the horizontal
  // plane at a fifth corner: a feature curve (the rim of a wall round a rounded edge of a CAD
  // part) that turns there in 3D while the face, seen along its normal, runs straight on. The
  // corner is flat in the face's plane, so a piece with a corner there gives quads that fold
  // over the rim in M_H0.
  PolyMesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {2, 0, 10}, {1, 1, 10}, {0, 0, 10}};
  m.add_face({0, 1, 2, 3, 4});
  const Vec3 n = face_normal(m, 0);
  // largest interior angle, seen along the polygon's normal, at vertex 3 over the pieces that
  // have it as a corner
  auto angle_at_3 = [&](const Quadrangulation& q) {
    double worst = 0;
    for (int f = 0; f < q.mesh.n_faces(); ++f) {
      const auto fv = q.mesh.face(f);
      const int s = static_cast<int>(fv.size());
      for (int i = 0; i < s; ++i) {
        if (fv[i] != 3) continue;
        Vec3 u = q.mesh.positions[fv[(i + 1) % s]] - q.mesh.positions[3];
        Vec3 w = q.mesh.positions[fv[(i + s - 1) % s]] - q.mesh.positions[3];
        u -= n.dot(u) * n;
        w -= n.dot(w) * n;
        worst = std::max(worst, std::atan2(u.cross(w).norm(), u.dot(w)) * 180 / M_PI);
      }
    }
    return worst;
  };
  const Quadrangulation plain = quadrangulate(m);
  CHECK(angle_at_3(plain) > 168);
  m.sharp_vertices = {3};
  const Quadrangulation tested = quadrangulate(m);
  CHECK(angle_at_3(tested) < 168);
  CHECK(tested.mesh.n_faces() >= 2);
}
