// Tests of the chart packer and the atlas layout (charts, UVs, tangents) on procedural domains.
#include "fixture.h"

#include "quadparam/export/atlas.h"
#include "quadparam/export/pack.h"

#include <catch2/catch.hpp>

#include <random>

using namespace quadparam;

namespace {

bool rects_overlap(int ax, int ay, int aw, int ah, int bx, int by, int bw, int bh) {
  return ax < bx + bw && bx < ax + aw && ay < by + bh && by < ay + ah;
}

std::vector<PackRect> random_rects(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> side(16, 80);
  std::uniform_real_distribution<double> aspect(0.8, 1.25);
  std::vector<PackRect> r(n);
  for (auto& q : r) {
    q.width = side(rng);
    q.height = std::max(1, static_cast<int>(q.width * aspect(rng)));
  }
  return r;
}

// No texel centre of any level lies in two triangles.
void check_no_overlap(const AtlasLayout& a) {
  for (const LevelMesh& m : a.levels) {
    long long overlap = -1;
    atlas_coverage(m, a.width, a.height, &overlap);
    INFO("level " << m.level);
    CHECK(overlap == 0);
  }
}

} // namespace

TEST_CASE("packing random near-square rectangles: no overlap, inside the bin, dense", "[atlas]") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto rects = random_rects(600, seed);
    double area = 0;
    for (const auto& r : rects) area += static_cast<double>(r.width) * r.height;
    // Smallest square bin that packs, found by a linear search from the area bound.
    int size = static_cast<int>(std::ceil(std::sqrt(area)));
    PackResult p;
    for (;; size += 4) {
      p = pack_rectangles(rects, size, size);
      if (p.success) break;
    }
    const double fill = area / (static_cast<double>(size) * size);
    INFO("seed " << seed << " bin " << size << " fill " << fill);
    CHECK(fill >= 0.92);
    REQUIRE(p.placements.size() == rects.size());
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const auto& a = p.placements[i];
      const int aw = a.rotated ? rects[i].height : rects[i].width, ah = a.rotated ? rects[i].width : rects[i].height;
      REQUIRE(a.x >= 0);
      REQUIRE(a.y >= 0);
      REQUIRE(a.x + aw <= size);
      REQUIRE(a.y + ah <= size);
      for (std::size_t j = i + 1; j < rects.size(); ++j) {
        const auto& b = p.placements[j];
        const int bw = b.rotated ? rects[j].height : rects[j].width, bh = b.rotated ? rects[j].width : rects[j].height;
        REQUIRE_FALSE(rects_overlap(a.x, a.y, aw, ah, b.x, b.y, bw, bh));
      }
    }
  }
  // A bin that is too small fails cleanly.
  const auto rects = random_rects(50, 9);
  CHECK_FALSE(pack_rectangles(rects, 40, 40).success);
  CHECK_THROWS_AS(pack_rectangles(std::vector<PackRect>{{0, 5}}, 10, 10), std::invalid_argument);
}

TEST_CASE("sphere atlas: one chart per base quad, no overlap, UVs inside own charts, glTF tangents", "[atlas]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 4);
  AtlasOptions opt;
  opt.atlas_size = 1024;
  opt.min_orthographic_fill = 0; // orthographic everywhere (checked below)
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, opt);
  REQUIRE(a.charts.size() == 24);
  REQUIRE(a.levels.size() == 4);
  CHECK(a.width == 1024);
  CHECK(a.height == 1024);
  CHECK(a.stats.fallback_charts == 0);
  CHECK(a.stats.skewed_charts + a.stats.rectangle_charts == 24);
  // Chart rectangles are disjoint and inside the atlas.
  for (std::size_t i = 0; i < a.charts.size(); ++i) {
    const Chart& c = a.charts[i];
    REQUIRE(c.x >= 0);
    REQUIRE(c.y >= 0);
    REQUIRE(c.x + c.width <= a.width);
    REQUIRE(c.y + c.height <= a.height);
    for (std::size_t j = i + 1; j < a.charts.size(); ++j) {
      const Chart& d = a.charts[j];
      REQUIRE_FALSE(rects_overlap(c.x, c.y, c.width, c.height, d.x, d.y, d.width, d.height));
    }
    // The view is the patch's average normal: on a sphere, close to the radial direction of its centre.
    const auto fv = s.hierarchy.levels[0].face(c.base_face);
    Vec3 centre = Vec3::Zero();
    for (int v : fv) centre += s.hierarchy.levels[0].positions[v];
    CHECK(c.view.dot(centre.normalized()) > 0.995);
  }
  for (const LevelMesh& m : a.levels) {
    long long overlap = -1;
    const double cov = atlas_coverage(m, a.width, a.height, &overlap);
    INFO("level " << m.level << " coverage " << cov);
    CHECK(overlap == 0);
    CHECK(cov > 0.5);
    REQUIRE(m.triangle_chart.size() == m.n_triangles());
    REQUIRE(m.tangents.size() == m.n_vertices());
    for (std::size_t t = 0; t < m.n_triangles(); ++t) {
      const Chart& c = a.charts[m.triangle_chart[t]];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = m.indices[3 * t + k];
        const double x = m.uvs[v].x() * a.width, y = m.uvs[v].y() * a.height;
        // inside the chart's content (the rectangle minus its gutter)
        REQUIRE(x >= c.x + a.gutter - 1e-3);
        REQUIRE(x <= c.x + c.width - a.gutter + 1e-3);
        REQUIRE(y >= c.y + a.gutter - 1e-3);
        REQUIRE(y <= c.y + c.height - a.gutter + 1e-3);
        // the orthographic chart map gives the vertex UV
        const Vec2 tx = c.texel(m.positions[v].cast<double>());
        REQUIRE(std::abs(tx.x() - x) < 1e-2);
        REQUIRE(std::abs(tx.y() - y) < 1e-2);
      }
    }
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const Vec3f n = m.normals[v], t = m.tangents[v].head<3>();
      REQUIRE(std::abs(n.norm() - 1) < 1e-4);
      REQUIRE(std::abs(t.norm() - 1) < 1e-4);
      REQUIRE(std::abs(n.dot(t)) < 1e-4);
      // Non-mirrored charts: bitangent = cross(N, T) with w = +1.
      CHECK(m.tangents[v].w() == 1.0f);
      // Smooth normals on a sphere: radial.
      REQUIRE(n.dot(m.positions[v].normalized()) > 0.98f);
    }
  }
  // Finest-level coverage is the utilization.
  CHECK(a.stats.utilization == Approx(atlas_coverage(a.levels.back(), a.width, a.height)));
  CHECK(a.stats.utilization > 0.6);
}

TEST_CASE("tangents follow +u and the bitangent points up in the image", "[atlas]") {
  const qpfix::Scene s = qpfix::make_cube_scene(3, 4, false);
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, {});
  REQUIRE(a.charts.size() == 6);
  for (const Chart& c : a.charts) {
    // views are the face normals
    const auto fv = s.hierarchy.levels[0].face(c.base_face);
    const auto& P = s.hierarchy.levels[0].positions;
    const Vec3 n = (P[fv[1]] - P[fv[0]]).cross(P[fv[2]] - P[fv[0]]).normalized();
    CHECK(c.view.dot(n) > 1 - 1e-9);
    CHECK(c.projection != ChartProjection::patch_uv);
  }
  for (const LevelMesh& m : a.levels)
    for (std::size_t t = 0; t < m.n_triangles(); ++t) {
      const std::uint32_t* id = &m.indices[3 * t];
      const Vec3 p0 = m.positions[id[0]].cast<double>(), p1 = m.positions[id[1]].cast<double>(), p2 = m.positions[id[2]].cast<double>();
      const Vec2 u0 = m.uvs[id[0]].cast<double>(), u1 = m.uvs[id[1]].cast<double>(), u2 = m.uvs[id[2]].cast<double>();
      const Vec2 d1 = u1 - u0, d2 = u2 - u0;
      const double det = d1.x() * d2.y() - d1.y() * d2.x();
      REQUIRE(std::abs(det) > 0);
      const Vec3 dpdu = ((p1 - p0) * d2.y() - (p2 - p0) * d1.y()) / det;
      const Vec3 dpdv = ((p2 - p0) * d1.x() - (p1 - p0) * d2.x()) / det;
      for (int k = 0; k < 3; ++k) {
        const Vec3 T = m.tangents[id[k]].head<3>().cast<double>();
        const Vec3 N = m.normals[id[k]].cast<double>();
        const Vec3 B = N.cross(T) * m.tangents[id[k]].w();
        // T = dP/du made orthogonal to the (smooth) vertex normal; B on the side of -dP/dv ("up").
        const Vec3 tu = (dpdu - N * N.dot(dpdu)).normalized();
        REQUIRE(T.dot(tu) > 0.999);
        REQUIRE(B.dot(-dpdv) > 0);
      }
    }
}

TEST_CASE("explicit texel density sizes the atlas", "[atlas]") {
  const qpfix::Scene s = qpfix::make_cube_scene(2, 2, false);
  AtlasOptions opt;
  opt.texel_density = 100; // a unit face = 100 x 100 texels
  opt.gutter = 2;
  opt.align = 1;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, opt);
  CHECK(a.stats.texel_density == 100);
  // six 100 + 2 x 2 gutter squares need at least sqrt(6) * 104 texels per side
  CHECK(a.width >= 255);
  CHECK(a.width <= 420);
  for (const Chart& c : a.charts) {
    CHECK(c.width == 104);
    CHECK(c.height == 104);
  }
  // The density search fills a requested atlas.
  AtlasOptions fit;
  fit.atlas_size = 512;
  fit.gutter = 2;
  fit.align = 1;
  const AtlasLayout b = build_atlas(s.input, s.domain, s.hierarchy, fit);
  CHECK(b.width == 512);
  CHECK(b.stats.utilization > 0.6);
  opt.texel_density = 1e6;
  CHECK_THROWS_AS(build_atlas(s.input, s.domain, s.hierarchy, opt), ProcessingError);
}

TEST_CASE("a patch that folds along every view falls back to its own (u, v)", "[atlas]") {
  qpfix::Scene s = qpfix::make_cube_scene(3, 2, false);
  // Fold face 0's finest level: push its centre vertex far back through the face so that the
  // level's triangles face away from any single view together with the rest of the patch.
  Hierarchy& h = s.hierarchy;
  const int k = 2;
  // the level-2 vertices of base face 0 that are interior: move them in a zig-zag
  std::vector<int> interior;
  for (int f = 0; f < h.levels[k].n_faces(); ++f)
    if (h.face_base[k][f] == 0)
      for (int v : h.levels[k].face(f)) {
        const Vec3& p = h.levels[k].positions[v];
        if (std::abs(p.y()) < 0.49 && std::abs(p.z()) < 0.49) interior.push_back(v);
      }
  std::sort(interior.begin(), interior.end());
  interior.erase(std::unique(interior.begin(), interior.end()), interior.end());
  REQUIRE(interior.size() == 9);
  for (int v : interior) h.levels[k].positions[v].y() *= -1.8; // mirrored past the centre: folds
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, {});
  CHECK(a.stats.fallback_charts == 1);
  CHECK(a.charts[0].projection == ChartProjection::patch_uv);
  check_no_overlap(a);
}

TEST_CASE("patches that cover their rectangle poorly use their grid: no overlap, higher coverage", "[atlas]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 4);
  AtlasOptions ortho;
  ortho.atlas_size = 1024;
  ortho.min_orthographic_fill = 0;
  AtlasOptions grid = ortho;
  grid.min_orthographic_fill = 0.99;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ortho);
  const AtlasLayout b = build_atlas(s.input, s.domain, s.hierarchy, grid);
  CHECK(a.stats.grid_charts == 0);
  CHECK(b.stats.grid_charts == 24);
  CHECK(b.stats.fallback_charts == 0);
  CHECK(b.stats.utilization > a.stats.utilization);
  check_no_overlap(b);
}

TEST_CASE("few charts: a layout of single quads replaces blocks that pack coarsely", "[atlas]") {
  // Unit cube with 2 x 2 base quads per side, one region per side: six 2 x 2 blocks, which fill at
  // most 2/3 of a square atlas; their 24 quads pack much closer.
  qpfix::Scene s = qpfix::make_region_cube_scene(3);
  AtlasOptions blocks;
  blocks.atlas_size = 512;
  blocks.small_layout_charts = 0;
  blocks.region_charts = false;
  blocks.gutter = 2;
  blocks.align = 1;
  AtlasOptions small = blocks;
  small.small_layout_charts = 256;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, blocks);
  const AtlasLayout b = build_atlas(s.input, s.domain, s.hierarchy, small);
  CHECK(a.charts.size() == 6);
  CHECK(a.stats.utilization <= 2.0 / 3.0);
  CHECK(b.charts.size() == 24);
  CHECK(b.stats.utilization > 0.85);
  check_no_overlap(b);
  // Above the limit the blocks stay.
  small.small_layout_charts = 5;
  CHECK(build_atlas(s.input, s.domain, s.hierarchy, small).charts.size() == 6);
}

TEST_CASE("bad atlas inputs are refused", "[atlas]") {
  qpfix::Scene s = qpfix::make_cube_scene(2, 2, false);
  AtlasOptions opt;
  opt.gutter = -1;
  CHECK_THROWS_AS(build_atlas(s.input, s.domain, s.hierarchy, opt), std::invalid_argument);
  Hierarchy empty;
  CHECK_THROWS_AS(build_atlas(s.input, s.domain, empty, {}), std::invalid_argument);
  s.hierarchy.face_base[1][0] = 99;
  CHECK_THROWS_AS(build_atlas(s.input, s.domain, s.hierarchy, {}), std::invalid_argument);
}

TEST_CASE("patches that fill their parallelogram poorly take the projective basis: exact map, no overlap", "[atlas]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 4);
  AtlasOptions on;
  on.atlas_size = 1024;
  on.max_projective_scale = 16; // the cube-sphere's corner patches vary more than the default allows
  AtlasOptions off = on;
  off.projective_basis = false;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, on);
  const AtlasLayout b = build_atlas(s.input, s.domain, s.hierarchy, off);
  INFO("projective " << a.stats.projective_charts << ", grid " << a.stats.grid_charts << " vs " << b.stats.grid_charts);
  CHECK(b.stats.projective_charts == 0);
  REQUIRE(a.stats.projective_charts > 0);
  // charts that took the projective basis would otherwise use the patch grid or an affine basis
  CHECK(a.stats.grid_charts < b.stats.grid_charts);
  CHECK(a.stats.charts - a.stats.grid_charts - a.stats.fallback_charts >
        b.stats.charts - b.stats.grid_charts - b.stats.fallback_charts);
  check_no_overlap(a);
  CHECK(a.stats.utilization > 0.6);
  int checked = 0;
  for (const LevelMesh& m : a.levels)
    for (std::size_t t = 0; t < m.n_triangles(); ++t) {
      const Chart& c = a.charts[m.triangle_chart[t]];
      if (c.projection != ChartProjection::projective) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = m.indices[3 * t + k];
        const Vec3 p = m.positions[v].cast<double>();
        // the chart map gives the vertex UV
        const Vec2 tx = c.texel(p);
        REQUIRE(std::abs(tx.x() - m.uvs[v].x() * a.width) < 1e-2);
        REQUIRE(std::abs(tx.y() - m.uvs[v].y() * a.height) < 1e-2);
        // the view line maps to one texel; the derivative matches central differences
        REQUIRE((c.texel(p + 0.1 * c.view) - tx).norm() < 1e-6);
        const Eigen::Matrix<double, 2, 3> J = c.texel_jacobian(p);
        for (int d = 0; d < 3; ++d) {
          const Vec3 h = 1e-5 * Vec3::Unit(d);
          const Vec2 fd = (c.texel(p + h) - c.texel(p - h)) / 2e-5;
          REQUIRE((J.col(d) - fd).norm() < 1e-4 * (1 + fd.norm()));
        }
        ++checked;
      }
      // not mirrored: the tangent frame keeps w = +1
      for (int k = 0; k < 3; ++k) REQUIRE(m.tangents[m.indices[3 * t + k]].w() == 1.0f);
    }
  CHECK(checked > 0);
}

TEST_CASE("mip-aware layout: chart rectangles on the 8-texel grid, one chart per region", "[atlas]") {
  // Unit cube, 2 x 2 base quads per side, one region per side (as above): with the defaults each
  // side is one chart whose rectangle is a multiple of 8 texels placed on multiples of 8, so every
  // texel of mip levels 1-3 lies inside one chart's rectangle.
  qpfix::Scene s = qpfix::make_region_cube_scene(3);
  AtlasOptions opt;
  opt.atlas_size = 512;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, opt);
  CHECK(a.gutter == 4);
  REQUIRE(a.charts.size() == 6);
  for (const Chart& c : a.charts) {
    CHECK(c.base_faces.size() == 4);
    CHECK(c.x % 8 == 0);
    CHECK(c.y % 8 == 0);
    CHECK(c.width % 8 == 0);
    CHECK(c.height % 8 == 0);
  }
  check_no_overlap(a);
  // Without alignment the rectangles are content + 2 gutters.
  opt.align = 1;
  opt.texel_density = 100;
  const AtlasLayout b = build_atlas(s.input, s.domain, s.hierarchy, opt);
  for (const Chart& c : b.charts) CHECK(c.width == 100 + 2 * 4);
  // region charts off: 2 x 2 blocks, which the few-charts rule dissolves into their 24 quads
  opt.region_charts = false;
  CHECK(build_atlas(s.input, s.domain, s.hierarchy, opt).charts.size() == 24);
  opt.align = 3;
  CHECK_THROWS_AS(build_atlas(s.input, s.domain, s.hierarchy, opt), std::invalid_argument);
}
