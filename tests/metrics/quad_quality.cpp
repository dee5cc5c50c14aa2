// Quad quality metrics: valence histogram and shape numbers (DESIGN.md definitions).
#include "quadparam/metrics/quad_quality.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("quad cube: eight valence-3 vertices, square faces", "[metrics]") {
  const QuadQuality q = measure_quad_quality(qptest::make_quad_cube());
  CHECK(q.vertices == 8);
  CHECK(q.quads == 6);
  CHECK(q.irregular_vertices == 8);
  CHECK(q.regular_fraction == 0.0);
  CHECK(q.valence_histogram.size() == 1);
  CHECK(q.valence_histogram.at(3) == 8);
  CHECK(q.shape_mean == Approx(1.0));
  CHECK(q.shape_max == Approx(1.0));
  CHECK(q.shape_counts[0] == 6);
  CHECK(q.shape_bin_edges.size() == q.shape_counts.size() + 1);
}

TEST_CASE("grid of rectangles: boundary valence 2 and 3 regular, shape 1.25", "[metrics]") {
  PolyMesh m;
  const int nx = 4, ny = 3;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.positions.emplace_back(2.0 * i, 1.0 * j, 0.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      m.add_face({a, a + 1, a + nx + 2, a + nx + 1});
    }
  const QuadQuality q = measure_quad_quality(m);
  CHECK(q.vertices == 20);
  // corners have valence 1 (irregular), boundary edges' vertices valence 2, interior valence 4
  CHECK(q.valence_histogram.at(1) == 4);
  CHECK(q.valence_histogram.at(2) == 10);
  CHECK(q.valence_histogram.at(4) == 6);
  CHECK(q.irregular_vertices == 4);
  CHECK(q.regular_fraction == Approx(16.0 / 20.0));
  CHECK(q.shape_mean == Approx(1.25));
  CHECK(q.shape_counts[2] == 12); // bin [1.2, 1.3)
}

TEST_CASE("triangles are counted but carry no shape number", "[metrics]") {
  PolyMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.add_face({0, 1, 2});
  const QuadQuality q = measure_quad_quality(m);
  CHECK(q.faces == 1);
  CHECK(q.quads == 0);
  CHECK(q.shape_mean == 0);
}
