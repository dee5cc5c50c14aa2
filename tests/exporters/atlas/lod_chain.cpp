// The LOD chain (lod_chain.h): limit positions, surface levels, the kept levels, the simplified LODs.
#include "fixture.h"

#include "quadparam/export/atlas.h"
#include "quadparam/export/lod_chain.h"

#include <catch2/catch.hpp>

#include <map>
#include <set>

using namespace quadparam;

namespace {

// Unit cube with 2 x 2 base quads per side, one region per side.
qpfix::Scene region_cube(int levels) { return qpfix::make_region_cube_scene(levels); }

// Undirected edges (welded by vertex_source) with the number of triangles on each.
std::map<std::pair<int, int>, int> welded_edges(const LevelMesh& m) {
  std::map<std::pair<int, int>, int> edges;
  for (std::size_t t = 0; t < m.n_triangles(); ++t)
    for (int i = 0; i < 3; ++i) {
      int a = m.vertex_source[m.indices[3 * t + i]], b = m.vertex_source[m.indices[3 * t + (i + 1) % 3]];
      if (a > b) std::swap(a, b);
      ++edges[{a, b}];
    }
  return edges;
}

} // namespace

TEST_CASE("Catmull-Clark limit positions: the cube's corners, flat grids, boundaries, corners", "[lod]") {
  // The unit cube's limit surface: a corner of valence 3 goes to (9 v + 4 sum e + sum f) / 24 =
  // v / 2 for the cube [-1/2, 1/2]^3 (each coordinate: 9/2 + 4 * 1/2 - 1/2 = 6 of 24 halves).
  const PolyMesh cube = qpfix::make_quad_cube_grid(1, 1.0);
  const std::vector<Vec3> limit = limit_positions(cube);
  REQUIRE(limit.size() == cube.positions.size());
  for (int v = 0; v < cube.n_vertices(); ++v)
    for (int c = 0; c < 3; ++c) CHECK(limit[v][c] == Approx(0.5 * cube.positions[v][c]).margin(1e-12));
  // A sharp vertex stays; a crease vertex between two sharp edges takes the curve rule.
  PolyMesh tagged = cube;
  tagged.sharp_vertices = {0};
  CHECK(limit_positions(tagged)[0] == cube.positions[0]);
  // A flat open 3 x 3 grid: every vertex stays on its plane; the interior and the straight boundary
  // vertices stay put; a boundary corner (one face) takes the boundary curve rule of edge-only
  // interpolation, (e0 + 4 v + e1) / 6, so (0, 0) goes to (1/6, 1/6).
  PolyMesh grid;
  for (int j = 0; j <= 3; ++j)
    for (int i = 0; i <= 3; ++i) grid.positions.emplace_back(i, j, 0);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) grid.add_face({4 * j + i, 4 * j + i + 1, 4 * (j + 1) + i + 1, 4 * (j + 1) + i});
  const std::vector<Vec3> gl = limit_positions(grid);
  for (int v = 0; v < grid.n_vertices(); ++v) {
    CHECK(gl[v].z() == 0.0);
    const int i = v % 4, j = v / 4;
    const bool corner = (i == 0 || i == 3) && (j == 0 || j == 3);
    if (!corner) CHECK((gl[v] - grid.positions[v]).norm() < 1e-12);
  }
  CHECK((gl[0] - Vec3(1.0 / 6, 1.0 / 6, 0)).norm() < 1e-12);
}

TEST_CASE("surface levels: limit and fitted positions, topology kept", "[lod]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 3, 4);
  const SurfaceQuery query(s.input);
  const Hierarchy control = surface_levels(s.hierarchy, LodGeometry::control, nullptr);
  CHECK(control.levels[2].positions == s.hierarchy.levels[2].positions);
  const Hierarchy fitted = surface_levels(s.hierarchy, LodGeometry::fitted, &query, 2);
  REQUIRE(fitted.n_levels() == 2);
  CHECK(fitted.face_base.size() == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(fitted.levels[k].face_vertices == s.hierarchy.levels[k].face_vertices);
    const std::vector<Vec3> limit = limit_positions(s.hierarchy.levels[k]);
    // On the input (an icosphere of radius 1) up to the chord offset: 0.4 of the control point's
    // distance from its limit point.
    for (int v = 0; v < fitted.levels[k].n_vertices(); ++v) {
      const double off = (s.hierarchy.levels[k].positions[v] - limit[v]).norm();
      const ClosestPoint c = query.closest_point(fitted.levels[k].positions[v]);
      CHECK(c.distance <= 0.4 * off + 1e-9);
    }
  }
  CHECK_THROWS_AS(surface_levels(s.hierarchy, LodGeometry::fitted, nullptr), std::invalid_argument);
  CHECK(std::string(to_string(LodGeometry::fitted)) == "fitted");
}

TEST_CASE("the kept levels: up to the triangle cap", "[lod]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 3); // 24 quads at level 0: 48, 192, 768, 3072 triangles
  CHECK(triangulated_count(s.hierarchy.levels[1]) == 192);
  CHECK(choose_lod_levels(s.hierarchy, {1000}) == std::vector<int>{0, 1, 2});
  CHECK(choose_lod_levels(s.hierarchy, {768}) == std::vector<int>{0, 1, 2});
  CHECK(choose_lod_levels(s.hierarchy, {100000}) == std::vector<int>{0, 1, 2, 3});
  CHECK(choose_lod_levels(s.hierarchy, {47}).empty());
}

TEST_CASE("coarse LODs: region polygons and the seam-keeping simplifier keep charts closed", "[lod]") {
  const qpfix::Scene s = region_cube(3);
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, {});
  REQUIRE(a.charts.size() == 6);
  // Region polygons: each side of the cube is one chart with four corners -> two triangles.
  const LevelMesh poly = region_polygon_lod(a.levels[0]);
  CHECK(poly.simplified);
  CHECK(poly.n_triangles() == 12);
  CHECK(poly.triangle_chart.size() == 12);
  std::map<int, int> per_chart;
  for (int c : poly.triangle_chart) ++per_chart[c];
  for (const auto& [c, n] : per_chart) CHECK(n == 2);
  // closed: every welded edge has two triangles
  for (const auto& [e, n] : welded_edges(poly)) CHECK(n == 2);
  // UVs are the source's at the same vertices; normals unit, tangents with w = +-1
  for (std::size_t v = 0; v < poly.n_vertices(); ++v) {
    CHECK(poly.normals[v].norm() == Approx(1.0f));
    CHECK(std::abs(poly.tangents[v].w()) == 1.0f);
  }
  // The seam-keeping simplifier (meshoptimizer) from the finest level: far fewer triangles, each in
  // one chart, the surface closed.
  const LevelMesh simple = simplify_lod(a.levels.back(), 50);
  if (simple.n_triangles() > 0) {
    CHECK(simple.n_triangles() < a.levels.back().n_triangles() / 4);
    for (const auto& [e, n] : welded_edges(simple)) CHECK(n == 2);
    std::set<int> charts(simple.triangle_chart.begin(), simple.triangle_chart.end());
    CHECK(charts.size() == 6);
    for (std::size_t v = 0; v < simple.n_vertices(); ++v) {
      CHECK(simple.uvs[v].x() >= 0.0f);
      CHECK(simple.uvs[v].x() <= 1.0f);
    }
  }
  // A mesh without charts gives nothing.
  LevelMesh bare = a.levels[0];
  bare.triangle_chart.clear();
  CHECK(region_polygon_lod(bare).n_triangles() == 0);
}

TEST_CASE("refined region LOD: corner polygons refined towards the surface, charts closed", "[lod]") {
  // Flat sides: the corner polygons are exact, nothing is inserted.
  {
    const qpfix::Scene s = region_cube(3);
    const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, {});
    const LevelMesh flat = refined_region_lod(a.levels.back(), 200);
    CHECK(flat.n_triangles() == 12);
    for (const auto& [e, n] : welded_edges(flat)) CHECK(n == 2);
  }
  // A sphere with one region per side of its cube: the corner polygons (two triangles per side) sag
  // far inside; the refined LOD takes the farthest points until the target.
  qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 4);
  for (int f = 0; f < s.domain.base.n_faces(); ++f) {
    Vec3 c = Vec3::Zero();
    for (int v : s.domain.base.face(f)) c += s.domain.base.positions[v];
    int axis = 0;
    c.cwiseAbs().maxCoeff(&axis);
    s.domain.base_face_region[f] = 2 * axis + (c[axis] > 0 ? 1 : 0);
  }
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, {});
  REQUIRE(a.charts.size() == 6);
  // Largest distance from the unit sphere of the triangles' centroids and the vertices.
  auto sag = [](const LevelMesh& m) {
    double worst = 0;
    for (std::size_t t = 0; t < m.n_triangles(); ++t) {
      const Vec3f c = (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) / 3.0f;
      worst = std::max(worst, std::abs(1.0 - static_cast<double>(c.norm())));
    }
    for (const Vec3f& p : m.positions) worst = std::max(worst, std::abs(1.0 - static_cast<double>(p.norm())));
    return worst;
  };
  const LevelMesh corners = region_polygon_lod(a.levels.back());
  REQUIRE(corners.n_triangles() == 12);
  const LevelMesh refined = refined_region_lod(a.levels.back(), 200);
  CHECK(refined.simplified);
  CHECK(refined.n_triangles() <= 200);
  CHECK(refined.n_triangles() >= 190);
  CHECK(sag(refined) < 0.25 * sag(corners));
  for (const auto& [e, n] : welded_edges(refined)) CHECK(n == 2); // closed
  // Every triangle keeps its chart's UV orientation (no fold), vertices are the source's.
  std::map<int, int> sign;
  for (std::size_t t = 0; t < refined.n_triangles(); ++t) {
    const Vec2f p = refined.uvs[refined.indices[3 * t]], q = refined.uvs[refined.indices[3 * t + 1]], r = refined.uvs[refined.indices[3 * t + 2]];
    const float d = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
    CHECK(d != 0.0f);
    const int sg = d > 0 ? 1 : -1;
    const auto [it, fresh] = sign.emplace(refined.triangle_chart[t], sg);
    CHECK(it->second == sg);
  }
  CHECK(sign.size() == 6);
  // The vertices are the finest level's points moved outwards by their triangles' mean sag: just
  // outside the sphere, the triangles' centroids just inside.
  for (std::size_t v = 0; v < refined.n_vertices(); ++v) {
    CHECK(refined.positions[v].norm() >= 1.0f);
    CHECK(refined.positions[v].norm() <= 1.04f);
  }
  // Deterministic.
  const LevelMesh again = refined_region_lod(a.levels.back(), 200);
  CHECK(again.indices == refined.indices);
  CHECK(again.positions == refined.positions);
  // No charts: nothing.
  LevelMesh bare = a.levels.back();
  bare.triangle_chart.clear();
  CHECK(refined_region_lod(bare, 200).n_triangles() == 0);
}
