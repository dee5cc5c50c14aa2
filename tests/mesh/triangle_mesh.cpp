// Tests for basic mesh geometry: normals, areas, bounding box.
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("face normals of the cube point outward", "[mesh]") {
  const TriangleMesh cube = qptest::make_cube_triangles(2.0);
  const auto normals = face_normals(cube);
  REQUIRE(normals.size() == 12);
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) {
    const auto& tri = cube.triangles[t];
    const Vec3 c = (cube.positions[tri[0]] + cube.positions[tri[1]] + cube.positions[tri[2]]) / 3.0;
    CHECK(normals[t].dot(c) > 0);
    CHECK(normals[t].norm() == Approx(1.0));
  }
  double area = 0;
  for (double a : face_areas(cube)) area += a;
  CHECK(area == Approx(24.0));
}

TEST_CASE("vertex normals of a sphere are radial", "[mesh]") {
  const TriangleMesh s = qptest::make_icosphere(3);
  const auto n = vertex_normals(s);
  for (std::size_t v = 0; v < s.positions.size(); ++v) CHECK(n[v].dot(s.positions[v].normalized()) > 0.99);
}

TEST_CASE("bounding box and diagonal", "[mesh]") {
  const TriangleMesh cube = qptest::make_cube_triangles(1.0);
  const auto box = bounding_box(cube.positions);
  CHECK(box[0].x() == Approx(-0.5));
  CHECK(box[1].z() == Approx(0.5));
  CHECK(bounding_box_diagonal(cube.positions) == Approx(std::sqrt(3.0)));
}
