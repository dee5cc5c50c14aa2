// Tests of the texture baker on procedural inputs: exact per-face colours on a cube (vertex colours
// and texture), an analytic colour field and known normals on a sphere, seams, dilation, determinism.
#include "../atlas/fixture.h"

#include "quadparam/export/atlas.h"
#include "quadparam/export/bake.h"
#include "quadparam/mesh/image_io.h"
#include "quadparam/mesh/surface_query.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <type_traits>

using namespace quadparam;

namespace {

Vec3 texel_rgb(const Image& im, int x, int y) {
  const std::uint8_t* p = &im.rgba[(static_cast<std::size_t>(y) * im.width + x) * 4];
  return Vec3(p[0], p[1], p[2]);
}

Vec3 texel_rgb(const Image16& im, int x, int y) {
  const std::uint16_t* p = &im.rgba[(static_cast<std::size_t>(y) * im.width + x) * 4];
  return Vec3(p[0], p[1], p[2]);
}

// Bilinear read as a glTF viewer does (and evalbake.py): 0..255 (0..65535 for a 16-bit image).
template <class Img> Vec3 bilinear(const Img& im, const Vec2& uv) {
  const double x = uv.x() * im.width - 0.5, y = uv.y() * im.height - 0.5;
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, im.width - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, im.height - 1);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  return texel_rgb(im, x0, y0) * (1 - fx) * (1 - fy) + texel_rgb(im, x1, y0) * fx * (1 - fy) +
         texel_rgb(im, x0, y1) * (1 - fx) * fy + texel_rgb(im, x1, y1) * fx * fy;
}

struct Sample {
  Vec3 position, normal, tangent;
  double w;
  Vec2 uv;
};

Sample at(const LevelMesh& m, std::size_t t, const Vec3& b) {
  Sample s{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 1, Vec2::Zero()};
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t v = m.indices[3 * t + k];
    s.position += b[k] * m.positions[v].cast<double>();
    s.normal += b[k] * m.normals[v].cast<double>();
    s.tangent += b[k] * m.tangents[v].head<3>().cast<double>();
    s.uv += b[k] * m.uvs[v].cast<double>();
  }
  s.w = m.tangents[m.indices[3 * t]].w();
  s.normal.normalize();
  return s;
}

// Normal map decoded through the level's interpolated TBN (glTF / evalbake.py convention).
template <class Img> Vec3 mapped_normal(const Img& map, const Sample& s) {
  Vec3 t = s.tangent - s.normal * s.normal.dot(s.tangent);
  t.normalize();
  const Vec3 b = s.normal.cross(t) * s.w;
  const double full = std::is_same_v<Img, Image16> ? 65535.0 : 255.0;
  const Vec3 c = bilinear(map, s.uv) / full * 2 - Vec3::Ones();
  return (t * c.x() + b * c.y() + s.normal * c.z()).normalized();
}

double angle_deg(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI; }

// A per-vertex normal field of the input, interpolated at a hit and normalized.
template <class PerVertex> Vec3 normal_at(const TriangleMesh& input, const RayHit& h, PerVertex&& per_vertex) {
  const auto& tr = input.triangles[h.triangle];
  return Vec3(((1 - h.u - h.v) * per_vertex(tr[0]) + h.u * per_vertex(tr[1]) + h.v * per_vertex(tr[2])).normalized());
}

// A sphere scene whose input alone carries bumps: r = 1 + 0.02 sin(9x) sin(9y) sin(9z).
qpfix::Scene bumpy_sphere() {
  qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 6);
  for (Vec3& p : s.input.positions) {
    const Vec3 u = p.normalized();
    p = u * (1 + 0.02 * std::sin(9 * u.x()) * std::sin(9 * u.y()) * std::sin(9 * u.z()));
  }
  return s;
}

// Calls visit(sample, hit) for a barycentric grid of spacing `step` (first point at step / 2) on
// every triangle of m, hit = its correspondent on the input along the triangle normal (the
// closest-point pairing the face-normal rays use); every correspondent must exist.
template <class Visit> void for_each_correspondent(const LevelMesh& m, const SurfaceQuery& sq, double step, Visit&& visit) {
  for (std::size_t t = 0; t < m.n_triangles(); ++t) {
    const std::uint32_t* id = &m.indices[3 * t];
    const Vec3 fn = (m.positions[id[1]] - m.positions[id[0]]).cross(m.positions[id[2]] - m.positions[id[0]]).cast<double>().normalized();
    for (double f1 = step / 2; f1 < 1; f1 += step)
      for (double f2 = step / 2; f1 + f2 < 1; f2 += step) {
        const Sample p = at(m, t, Vec3(1 - f1 - f2, f1, f2));
        const RayHit h = sq.intersect(p.position + 0.5 * fn, -fn, 0, 1.0);
        REQUIRE(h.hit());
        visit(p, h);
      }
  }
}

} // namespace

TEST_CASE("cube with per-face colours: every chart texel holds its face colour exactly", "[bake]") {
  for (bool textured : {false, true}) {
    const qpfix::Scene s = qpfix::make_cube_scene(3, 8, textured);
    AtlasOptions ao;
    ao.atlas_size = 256;
    const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
    const SurfaceQuery sq(s.input);
    BakeOptions bo;
    bo.object_space_normals = true;
    const BakeResult r = bake_textures(s.input, sq, a, bo);
    INFO("textured " << textured);
    REQUIRE(r.color.width == a.width);
    CHECK(r.stats.has_color_source);
    CHECK(r.stats.missed_texels == 0);
    CHECK(r.stats.covered_texels > 0);
    REQUIRE(r.normal_per_level.size() == 3);
    for (const Chart& c : a.charts) {
      const auto fv = s.hierarchy.levels[0].face(c.base_face);
      const auto& P = s.hierarchy.levels[0].positions;
      const Vec3 n = (P[fv[1]] - P[fv[0]]).cross(P[fv[2]] - P[fv[0]]).normalized();
      int axis = 0;
      for (int k = 1; k < 3; ++k) if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
      const Vec3 expect = (qpfix::cube_face_color(axis, n[axis] > 0 ? 1 : -1) * 255.0f).cast<double>();
      long long wrong = 0, flat_wrong = 0;
      // Every texel of the chart rectangle, gutters included (dilation keeps the chart's own colour).
      for (int y = c.y; y < c.y + c.height; ++y)
        for (int x = c.x; x < c.x + c.width; ++x) {
          if ((texel_rgb(r.color, x, y) - expect).cwiseAbs().maxCoeff() > 0.5) ++wrong;
          // flat faces: tangent-space normal (0, 0, 1) away from the smooth-normal cube edges
          const bool inner = x > c.x + a.gutter + 2 && x < c.x + c.width - a.gutter - 3 && y > c.y + a.gutter + 2 &&
                             y < c.y + c.height - a.gutter - 3;
          if (inner) {
            const Vec3 on = texel_rgb(r.object_normal, x, y) / 255.0 * 2 - Vec3::Ones();
            if (angle_deg(on.normalized(), n) > 1.0) ++flat_wrong;
          }
        }
      CHECK(wrong == 0);
      CHECK(flat_wrong == 0);
    }
    // Outside the chart rectangles every texel is its nearest chart texel: one of the six face
    // colours exactly, never a mixture of two (a ring-by-ring mean would blend them between charts)
    // nor a flat background colour.
    std::set<std::array<int, 3>> face_colors;
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        const Vec3f c = qpfix::cube_face_color(axis, sign) * 255.0f;
        face_colors.insert({static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())),
                            static_cast<int>(std::lround(c.z()))});
      }
    long long mixed = 0;
    for (int y = 0; y < r.color.height; ++y)
      for (int x = 0; x < r.color.width; ++x) {
        const Vec3 t = texel_rgb(r.color, x, y);
        mixed += !face_colors.count({static_cast<int>(t.x()), static_cast<int>(t.y()), static_cast<int>(t.z())});
      }
    CHECK(mixed == 0);
  }
}

TEST_CASE("sphere: analytic colour field and normals within bounds", "[bake]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 5);
  AtlasOptions ao;
  ao.atlas_size = 1024;
  ao.min_orthographic_fill = 0;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  for (NormalRays mode : {NormalRays::face_normal, NormalRays::level_normal, NormalRays::view}) {
    BakeOptions bo;
    bo.normal_rays = mode;
    const BakeResult r = bake_textures(s.input, sq, a, bo);
    CHECK(r.stats.missed_texels == 0);
    // Colour: finest level, samples at triangle interiors.
    const LevelMesh& fm = a.levels.back();
    double err = 0, worst = 0;
    int n = 0;
    for (std::size_t t = 0; t < fm.n_triangles(); t += 7) {
      const Sample p = at(fm, t, Vec3(0.2, 0.3, 0.5));
      const Vec3 truth = qpfix::sphere_color(p.position.normalized()) * 255;
      const double e = (bilinear(r.color, p.uv) - truth).cwiseAbs().mean();
      err += e;
      worst = std::max(worst, e);
      ++n;
    }
    err /= n;
    INFO("colour MAE " << err << " max " << worst);
    CHECK(err < 1.0);
    CHECK(worst < 4);
    // Normals per level against the sphere's normal at the closest-point correspondent: the point of
    // the unit sphere on the line through the sample along its triangle's normal (as evalbake.py pairs
    // input and output points).
    for (int k = 0; k < static_cast<int>(a.levels.size()); ++k) {
      const LevelMesh& m = a.levels[k];
      double with = 0;
      int cnt = 0;
      for (std::size_t t = 0; t < m.n_triangles(); t += 1 + m.n_triangles() / 4000) {
        const std::uint32_t* id = &m.indices[3 * t];
        const Vec3 fn = (m.positions[id[1]] - m.positions[id[0]]).cross(m.positions[id[2]] - m.positions[id[0]]).cast<double>().normalized();
        for (const Vec3& b : {Vec3(0.6, 0.2, 0.2), Vec3(0.2, 0.6, 0.2), Vec3(0.2, 0.2, 0.6)}) {
          const Sample p = at(m, t, b);
          const double qn = p.position.dot(fn);
          const Vec3 truth = (p.position + fn * (-qn + std::sqrt(qn * qn - p.position.squaredNorm() + 1))).normalized();
          with += angle_deg(mapped_normal(r.normal_per_level[k], p), truth);
          ++cnt;
        }
      }
      with /= cnt;
      INFO("level " << k << " mode " << static_cast<int>(mode) << " with map " << with);
      // the icosphere input's own normals differ from the sphere's by ~0.2 degrees
      CHECK(with < (mode == NormalRays::face_normal || k == 3 ? 0.5 : 3.0));
    }
  }
}

TEST_CASE("coarser levels' rays answered by crossings give the maps that casting every ray gives", "[bake]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 5);
  AtlasOptions ao;
  ao.atlas_size = 1024;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  BakeOptions cast_all;
  cast_all.reuse_view_hits = false;
  const BakeResult reused = bake_textures(s.input, sq, a, BakeOptions{});
  const BakeResult cast = bake_textures(s.input, sq, a, cast_all);
  CHECK(cast.stats.reused_hits == 0);
  // most level rays are answered without a traversal (the sphere is one sheet)
  CHECK(reused.stats.reused_hits > 0);
  CHECK(reused.stats.rays + reused.stats.reused_hits <= cast.stats.rays); // a cast ray takes one or more steps
  CHECK(reused.stats.rays < cast.stats.rays / 2);
  REQUIRE(reused.normal_per_level.size() == cast.normal_per_level.size());
  for (std::size_t k = 0; k < cast.normal_per_level.size(); ++k) {
    const Image& x = reused.normal_per_level[k];
    const Image& y = cast.normal_per_level[k];
    REQUIRE(x.rgba.size() == y.rgba.size());
    long long off = 0;
    int worst = 0;
    for (std::size_t i = 0; i < x.rgba.size(); ++i) {
      const int d = std::abs(int(x.rgba[i]) - int(y.rgba[i]));
      worst = std::max(worst, d);
      off += d > 0;
    }
    INFO("level " << k << ": " << off << " of " << x.rgba.size() << " bytes differ, by at most " << worst);
    CHECK(worst <= 1); // the same hits up to the last bit of the barycentrics
    CHECK(off * 1000 <= static_cast<long long>(x.rgba.size()));
  }
  const bool same_colour = reused.color.rgba == cast.color.rgba; // the colour rays are cast either way
  CHECK(same_colour);
  // the caller's adjacency gives the maps the bake's own gives; another mesh's is refused
  const MeshTopology topology = build_topology(s.input);
  const BakeResult given = bake_textures(s.input, sq, a, BakeOptions{}, &topology);
  for (std::size_t k = 0; k < given.normal_per_level.size(); ++k)
    CHECK(given.normal_per_level[k].rgba == reused.normal_per_level[k].rgba);
  MeshTopology wrong = topology;
  wrong.opposite.pop_back();
  CHECK_THROWS_AS(bake_textures(s.input, sq, a, BakeOptions{}, &wrong), std::invalid_argument);
}

TEST_CASE("bumpy sphere: the coarsest level's normal map is several times better than its geometry", "[bake]") {
  const qpfix::Scene s = bumpy_sphere();
  const std::vector<Vec3> vn = vertex_normals(s.input);
  AtlasOptions ao;
  ao.atlas_size = 1024;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  const BakeResult r = bake_textures(s.input, sq, a, {});
  const LevelMesh& m = a.levels.front();
  double with = 0, without = 0;
  int cnt = 0;
  for_each_correspondent(m, sq, 0.1, [&](const Sample& p, const RayHit& h) {
    const Vec3 truth = normal_at(s.input, h, [&](int v) { return vn[v]; });
    with += angle_deg(mapped_normal(r.normal_per_level[0], p), truth);
    without += angle_deg(p.normal, truth);
    ++cnt;
  });
  with /= cnt;
  without /= cnt;
  INFO("coarsest level: with map " << with << " without " << without);
  CHECK(with * 5 < without);
  CHECK(with < 1.0);
  // No texel of any map points into its level's surface (tangent-space z >= 0: blue >= 128).
  for (const Image& map : r.normal_per_level) {
    long long inward = 0;
    for (std::size_t i = 0; i < map.rgba.size(); i += 4) inward += map.rgba[i + 2] < 128;
    CHECK(inward == 0);
  }
  // A coarser LOD's smaller map: each texel the renormalized mean of its block.
  const Image half = reduce_normal_map(r.normal_per_level[0], 2);
  CHECK(half.width == (r.normal_per_level[0].width + 1) / 2);
  long long off = 0;
  for (int y = 0; y < half.height; y += 7)
    for (int x = 0; x < half.width; x += 7) {
      Vec3 sum = Vec3::Zero();
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) sum += texel_rgb(r.normal_per_level[0], 2 * x + dx, 2 * y + dy) / 255.0 * 2 - Vec3::Ones();
      const Vec3 got = texel_rgb(half, x, y) / 255.0 * 2 - Vec3::Ones();
      off += angle_deg(got.normalized(), sum.normalized()) > 1.0;
    }
  CHECK(off == 0);
  CHECK(reduce_normal_map(r.normal_per_level[0], 1).rgba == r.normal_per_level[0].rgba);
  CHECK_THROWS_AS(reduce_normal_map(r.normal_per_level[0], 3), std::invalid_argument);
}

TEST_CASE("16-bit normal maps: the 8-bit maps without their rounding, no less accurate, written as 16-bit PNG", "[bake]") {
  const qpfix::Scene s = bumpy_sphere();
  const std::vector<Vec3> vn = vertex_normals(s.input);
  AtlasOptions ao;
  ao.atlas_size = 512;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  BakeOptions bo;
  const BakeResult r8 = bake_textures(s.input, sq, a, bo);
  CHECK(r8.normal16_per_level.empty());
  bo.normal_bits = 16;
  const BakeResult r = bake_textures(s.input, sq, a, bo);
  REQUIRE(r.normal16_per_level.size() == a.levels.size());
  REQUIRE(r.normal_per_level.size() == a.levels.size());
  for (std::size_t k = 0; k < a.levels.size(); ++k) {
    CHECK(r.normal_per_level[k].rgba == r8.normal_per_level[k].rgba); // the 8-bit maps are unchanged
    const Image16& m16 = r.normal16_per_level[k];
    REQUIRE(m16.width == a.width);
    REQUIRE(m16.height == a.height);
    // Texels within one 8-bit step of their 8-bit value, but for a few dilated ones (means of
    // rounded means in 8 bits); far more distinct values than 8 bits hold.
    std::size_t close = 0, far = 0, opaque = 0;
    double worst = 0;
    std::set<std::uint16_t> distinct;
    for (std::size_t i = 0; i < m16.rgba.size(); ++i) {
      if (i % 4 == 3) {
        opaque += m16.rgba[i] == 65535;
        continue;
      }
      const double d = std::abs(m16.rgba[i] / 257.0 - r.normal_per_level[k].rgba[i]);
      (d <= 1.0 ? close : far) += 1;
      worst = std::max(worst, d);
      distinct.insert(m16.rgba[i]);
    }
    INFO("level " << k << ": " << far << " of " << close + far << " samples more than one 8-bit step off, worst " << worst);
    CHECK(opaque * 4 == m16.rgba.size());
    CHECK(far * 100 <= close);
    CHECK(worst <= 3.0);
    CHECK(distinct.size() > 1000);
  }
  const LevelMesh& m = a.levels.front();
  double e8 = 0, e16 = 0;
  int cnt = 0;
  for_each_correspondent(m, sq, 0.1, [&](const Sample& p, const RayHit& h) {
    const Vec3 truth = normal_at(s.input, h, [&](int v) { return vn[v]; });
    e8 += angle_deg(mapped_normal(r.normal_per_level[0], p), truth);
    e16 += angle_deg(mapped_normal(r.normal16_per_level[0], p), truth);
    ++cnt;
  });
  e8 /= cnt;
  e16 /= cnt;
  INFO("coarsest level: 8-bit map " << e8 << " deg, 16-bit map " << e16 << " deg");
  CHECK(e16 <= e8 + 1e-3);
  const std::vector<std::uint8_t> png = encode_image(r.normal16_per_level[0], "png");
  REQUIRE(png.size() > 26);
  CHECK(png[24] == 16);
  CHECK(png[25] == 2);
  const Image back = decode_image(png, "16-bit normal map");
  CHECK(back.width == a.width);
  bo.normal_bits = 12;
  CHECK_THROWS_AS(bake_textures(s.input, sq, a, bo), std::invalid_argument);
}

TEST_CASE("authored normals: the maps reproduce the input's own normals, not its geometric ones", "[bake]") {
  // The input sphere's file normals are tilted away from the radial (geometric) direction by a known
  // smooth field of up to ~25 degrees; both the tangent-space map of the coarsest level and the
  // object-space map must give that field back.
  qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 5);
  auto field = [](const Vec3& p) {
    const Vec3 u = p.normalized();
    const Vec3 w(std::sin(3 * u.y()), std::sin(3 * u.z() + 1), std::sin(3 * u.x() + 2));
    return Vec3((u + 0.3 * (w - u * u.dot(w))).normalized());
  };
  for (const Vec3& p : s.input.positions) s.input.normals.push_back((field(p) * 2.0).cast<float>()); // not unit length
  REQUIRE(s.input.has_normals());
  const std::vector<Vec3> geometric = vertex_normals(s.input);
  AtlasOptions ao;
  ao.atlas_size = 1024;
  ao.min_orthographic_fill = 0;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  BakeOptions bo;
  bo.object_space_normals = true;
  const BakeResult r = bake_textures(s.input, sq, a, bo);
  CHECK(r.stats.missed_texels == 0);
  auto interpolate = [&](const RayHit& h, auto&& per_vertex) { return normal_at(s.input, h, per_vertex); };
  auto authored = [&](int v) { return Vec3(s.input.normals[v].cast<double>().normalized()); };
  auto geom = [&](int v) { return geometric[v]; };
  // Tangent space, coarsest level, at the closest-point correspondent (ray along the triangle normal).
  const LevelMesh& m = a.levels.front();
  double with = 0, without = 0, authored_vs_geometric = 0, object_space = 0;
  int cnt = 0;
  for_each_correspondent(m, sq, 0.2, [&](const Sample& p, const RayHit& h) {
    const Vec3 truth = interpolate(h, authored);
    with += angle_deg(mapped_normal(r.normal_per_level[0], p), truth);
    without += angle_deg(p.normal, truth);
    authored_vs_geometric += angle_deg(interpolate(h, geom), truth);
    ++cnt;
  });
  // Object space, finest level (its surface is within a fraction of a degree of the input's).
  const LevelMesh& fm = a.levels.back();
  int ocnt = 0;
  for (std::size_t t = 0; t < fm.n_triangles(); t += 5) {
    const Sample p = at(fm, t, Vec3(0.2, 0.3, 0.5));
    const Vec3 on = (bilinear(r.object_normal, p.uv) / 255.0 * 2 - Vec3::Ones()).normalized();
    object_space += angle_deg(on, field(p.position));
    ++ocnt;
  }
  with /= cnt;
  without /= cnt;
  authored_vs_geometric /= cnt;
  object_space /= ocnt;
  INFO("coarsest level: with map " << with << " without " << without << "; authored vs geometric " << authored_vs_geometric
                                   << "; object-space map " << object_space);
  REQUIRE(authored_vs_geometric > 5.0); // the field is far from the geometric normals
  CHECK(with < 1.0);
  CHECK(with * 5 < without);
  CHECK(object_space < 1.5);
}

TEST_CASE("no visible seams: both sides of a patch border read the same colour", "[bake]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 4, 5);
  AtlasOptions ao;
  ao.atlas_size = 1024;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  const BakeResult r = bake_textures(s.input, sq, a, {});
  for (const LevelMesh& m : {a.levels.front(), a.levels.back()}) {
    // border edges: the same control-vertex edge in two charts
    std::map<std::pair<int, int>, std::vector<std::pair<std::uint32_t, std::uint32_t>>> edges;
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a0 = m.indices[3 * t + k], a1 = m.indices[3 * t + (k + 1) % 3];
        int s0 = m.vertex_source[a0], s1 = m.vertex_source[a1];
        if (s0 > s1) std::swap(s0, s1);
        edges[{s0, s1}].push_back(m.vertex_source[a0] < m.vertex_source[a1] ? std::make_pair(a0, a1) : std::make_pair(a1, a0));
      }
    double sum = 0, worst = 0;
    int n = 0;
    for (const auto& [key, uses] : edges) {
      if (uses.size() != 2 || uses[0].first == uses[1].first) continue; // interior edge (same vertices)
      for (double f : {0.25, 0.5, 0.75}) {
        const Vec2 uv0 = (1 - f) * m.uvs[uses[0].first].cast<double>() + f * m.uvs[uses[0].second].cast<double>();
        const Vec2 uv1 = (1 - f) * m.uvs[uses[1].first].cast<double>() + f * m.uvs[uses[1].second].cast<double>();
        const double d = (bilinear(r.color, uv0) - bilinear(r.color, uv1)).cwiseAbs().mean();
        sum += d;
        worst = std::max(worst, d);
        ++n;
      }
    }
    REQUIRE(n > 0);
    INFO("level " << m.level << " seam samples " << n << " mean " << sum / n << " max " << worst);
    CHECK(sum / n < 2.0);
    CHECK(worst < 8.0);
  }
}

TEST_CASE("dilation fills invalid texels ring by ring inside a rectangle", "[bake]") {
  Image im;
  im.width = 20;
  im.height = 10;
  im.rgba.assign(20 * 10 * 4, 0);
  std::vector<std::uint8_t> valid(200, 0);
  // one valid block of colour (100, 150, 200) at x 4..5, y 4..5
  for (int y = 4; y < 6; ++y)
    for (int x = 4; x < 6; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * 20 + x;
      valid[i] = 1;
      im.rgba[4 * i] = 100;
      im.rgba[4 * i + 1] = 150;
      im.rgba[4 * i + 2] = 200;
      im.rgba[4 * i + 3] = 255;
    }
  // limited to 2 rings inside the left half
  const long long filled = dilate_image(im, valid, 0, 0, 10, 10, 2);
  CHECK(filled == 6 * 6 - 4);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * 20 + x;
      const bool expect = x >= 2 && x < 8 && y >= 2 && y < 8;
      REQUIRE((valid[i] != 0) == expect);
      if (expect) REQUIRE(im.rgba[4 * i + 1] == 150);
    }
  // unlimited over the whole image: everything valid, same colour (outside the left half too)
  dilate_image(im, valid, 0, 0, 20, 10);
  for (std::size_t i = 0; i < 200; ++i) {
    REQUIRE(valid[i] == 1);
    REQUIRE(im.rgba[4 * i] == 100);
    REQUIRE(im.rgba[4 * i + 2] == 200);
  }
  // two colours: a texel between them takes the mean
  Image two = im;
  std::vector<std::uint8_t> v2(200, 0);
  auto set = [&](int x, int y, std::uint8_t g) {
    const std::size_t i = static_cast<std::size_t>(y) * 20 + x;
    v2[i] = 1;
    two.rgba[4 * i + 1] = g;
  };
  set(0, 0, 0);
  set(2, 0, 200);
  dilate_image(two, v2, 0, 0, 3, 1);
  CHECK(two.rgba[4 * 1 + 1] == 100);
  CHECK_THROWS_AS(dilate_image(two, v2, 0, 0, 21, 1), std::invalid_argument);
}

TEST_CASE("bake is identical at any thread count", "[bake]") {
  const qpfix::Scene s = qpfix::make_sphere_scene(2, 3, 4);
  AtlasOptions ao;
  ao.atlas_size = 256;
  const AtlasLayout a = build_atlas(s.input, s.domain, s.hierarchy, ao);
  const SurfaceQuery sq(s.input);
  BakeOptions bo;
  bo.supersample = 2;
  BakeResult one;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = bake_textures(s.input, sq, a, bo);
  }
  const BakeResult many = bake_textures(s.input, sq, a, bo);
  CHECK(one.color.rgba == many.color.rgba);
  REQUIRE(one.normal_per_level.size() == many.normal_per_level.size());
  for (std::size_t k = 0; k < one.normal_per_level.size(); ++k) CHECK(one.normal_per_level[k].rgba == many.normal_per_level[k].rgba);
  CHECK(one.stats.rays == many.stats.rays);
  bo.supersample = 3;
  CHECK_THROWS_AS(bake_textures(s.input, sq, a, bo), std::invalid_argument);
}

TEST_CASE("reduce_image: each texel the rounded mean of its block, sizes rounded up", "[bake]") {
  Image im;
  im.width = 5;
  im.height = 4;
  im.rgba.assign(5 * 4 * 4, 255);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) im.rgba[4 * (y * 5 + x)] = static_cast<std::uint8_t>(10 * x + y);
  const Image half = reduce_image(im, 2);
  REQUIRE(half.width == 3);
  REQUIRE(half.height == 2);
  // block (0, 0): 0, 10, 1, 11 -> 5.5 -> 6; the last column's block holds one column: 40, 41 -> 41
  CHECK(int(half.rgba[0]) == 6);
  CHECK(int(half.rgba[4 * 2]) == 41);
  CHECK(int(half.rgba[4 * (3 + 1)]) == 28); // block (1, 1): 22, 32, 23, 33 -> 27.5 -> 28
  CHECK(int(half.rgba[3]) == 255);
  CHECK(reduce_image(im, 1).rgba == im.rgba);
  CHECK_THROWS_AS(reduce_image(im, 6), std::invalid_argument);
}
