// The OpenSubdiv adapter (subdivideOnce of Alg. 3, §4.2) against hand-derived Catmull-Clark
// positions on the cube (as in OpenSubdiv regression/shapes/catmark_cube.h), with creases and
// corners (§5), and its transpose.
#include "internal/subdivision.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

using namespace quadparam;

namespace {

// Cube of side 1 centred at the origin, one smooth Catmull-Clark step. Expected positions (the
// values OpenSubdiv's catmark_cube regression shape gives): face points at the face centres; edge
// points = mean of the edge ends and the two face points = (0, +-3/8, +-3/8) and permutations;
// vertex points (valence 3: (F + 2R) / 3) = (+-5/18, +-5/18, +-5/18).
Vec3 face_centre(const PolyMesh& m, int f) {
  Vec3 c = Vec3::Zero();
  for (int v : m.face(f)) c += m.positions[v];
  return c / m.face_size(f);
}

} // namespace

TEST_CASE("one Catmull-Clark step of the cube matches the known positions", "[hierarchy]") {
  const PolyMesh cube = qptest::make_quad_cube(1.0);
  const internal::CatmullClarkStep step(cube);
  const PolyMesh& r = step.refined();
  REQUIRE(r.n_vertices() == 26);
  REQUIRE(r.n_faces() == 24);
  REQUIRE(r.is_all_quads());
  int faces = 0, edges = 0, verts = 0;
  for (int v = 0; v < r.n_vertices(); ++v) {
    const auto [kind, idx] = step.vertex_origin()[v];
    const Vec3& p = r.positions[v];
    if (kind == 0) {
      ++faces;
      CHECK((p - face_centre(cube, idx)).norm() < 1e-14);
      CHECK(p.cwiseAbs().maxCoeff() == Approx(0.5));
      CHECK(p.cwiseAbs().sum() == Approx(0.5));
    } else if (kind == 1) {
      ++edges;
      const auto e = step.coarse_edges()[idx];
      const Vec3 mid = 0.5 * (cube.positions[e[0]] + cube.positions[e[1]]);
      // the two non-zero coordinates of the midpoint shrink from 1/2 to 3/8
      for (int c = 0; c < 3; ++c) CHECK(p[c] == Approx(mid[c] * 0.75).margin(1e-14));
    } else {
      ++verts;
      const Vec3& c = cube.positions[idx];
      for (int k = 0; k < 3; ++k) CHECK(p[k] == Approx(c[k] * (5.0 / 9.0)).margin(1e-14)); // 0.5 -> 5/18
    }
  }
  CHECK(faces == 6);
  CHECK(edges == 12);
  CHECK(verts == 8);
  for (int f = 0; f < r.n_faces(); ++f) CHECK(step.face_parent()[f] == f / 4);
  // The same positions as an embedded table, compared as sorted sets.
  const double a = 5.0 / 18.0, e = 0.375, h = 0.5;
  std::vector<Vec3> expected = {
      {-a, -a, -a}, {a, -a, -a}, {a, a, -a}, {-a, a, -a}, {-a, -a, a}, {a, -a, a}, {a, a, a}, {-a, a, a},
      {0, -e, -e},  {e, 0, -e},  {0, e, -e}, {-e, 0, -e}, {0, -e, e},  {e, 0, e},  {0, e, e}, {-e, 0, e},
      {-e, -e, 0},  {e, -e, 0},  {e, e, 0},  {-e, e, 0},  {0, 0, -h},  {0, 0, h},  {0, -h, 0}, {h, 0, 0},
      {0, h, 0},    {-h, 0, 0}};
  std::vector<Vec3> got = r.positions;
  auto less = [](const Vec3& p, const Vec3& q) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(p[k] - q[k]) > 1e-9) return p[k] < q[k];
    return false;
  };
  std::sort(expected.begin(), expected.end(), less);
  std::sort(got.begin(), got.end(), less);
  for (std::size_t i = 0; i < expected.size(); ++i) CHECK((got[i] - expected[i]).norm() < 1e-14);
}

TEST_CASE("infinitely sharp creases and corners follow the crease rules", "[hierarchy]") {
  PolyMesh cube = qptest::make_quad_cube(1.0);
  // bottom face (z = -1/2) edges are creases; vertex 6 (top, +++) is a sharp corner
  cube.sharp_edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  cube.sharp_vertices = {6};
  const internal::CatmullClarkStep step(cube);
  const PolyMesh& r = step.refined();
  CHECK(r.sharp_edges.size() == 8);
  REQUIRE(r.sharp_vertices.size() == 1);
  for (int v = 0; v < r.n_vertices(); ++v) {
    const auto [kind, idx] = step.vertex_origin()[v];
    const Vec3& p = r.positions[v];
    if (kind == 1) {
      const auto e = step.coarse_edges()[idx];
      const Vec3 mid = 0.5 * (cube.positions[e[0]] + cube.positions[e[1]]);
      const bool crease = cube.positions[e[0]].z() < 0 && cube.positions[e[1]].z() < 0;
      if (crease) CHECK((p - mid).norm() < 1e-14); // crease edge point: the midpoint
    } else if (kind == 2) {
      const Vec3& c = cube.positions[idx];
      if (idx == 6) {
        CHECK((p - c).norm() < 1e-14); // corner stays
      } else if (c.z() < 0) {
        // crease vertex: (a + 6 v + b) / 8 with a, b its crease neighbours -> (x 3/4, y 3/4, z)
        CHECK(p.x() == Approx(0.75 * c.x()).margin(1e-14));
        CHECK(p.y() == Approx(0.75 * c.y()).margin(1e-14));
        CHECK(p.z() == Approx(c.z()).margin(1e-14));
      }
    }
  }
  CHECK((r.positions[r.sharp_vertices[0]] - cube.positions[6]).norm() < 1e-14);
}

TEST_CASE("apply_transpose is the transpose of apply", "[hierarchy]") {
  const PolyMesh cube = qptest::make_quad_cube(2.0);
  const internal::CatmullClarkStep s1(cube);
  const internal::CatmullClarkStep step(s1.refined());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> x(s1.refined().n_vertices()), y(step.refined().n_vertices());
  for (auto& v : x) v = Vec3(u(rng), u(rng), u(rng));
  for (auto& v : y) v = Vec3(u(rng), u(rng), u(rng));
  const std::vector<Vec3> sx = step.apply(x), sty = step.apply_transpose(y);
  double a = 0, b = 0;
  for (std::size_t i = 0; i < y.size(); ++i) a += sx[i].dot(y[i]);
  for (std::size_t i = 0; i < x.size(); ++i) b += x[i].dot(sty[i]);
  CHECK(a == Approx(b).epsilon(1e-12));
  // rows are affine combinations
  const auto& st = step.stencils();
  for (std::size_t i = 0; i + 1 < st.offsets.size(); ++i) {
    double w = 0;
    for (int k = st.offsets[i]; k < st.offsets[i + 1]; ++k) w += st.weights[k];
    CHECK(w == Approx(1.0).epsilon(1e-14));
  }
  CHECK_THROWS_AS(step.apply(y), std::invalid_argument);
}
