// Procedural asset content for the glTF / USD writer tests.
#include "asset_fixture.h"

#include "test_common.h"

#include <catch2/catch.hpp>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace qptest {

using namespace quadparam;

namespace {

struct GeneratedLevel {
  PolyMesh control;
  LevelMesh mesh;
};

// Cube corners and faces (counter-clockwise seen from outside), as make_quad_cube().
const std::array<Vec3, 8> kCorners = {Vec3(-0.5, -0.5, -0.5), Vec3(0.5, -0.5, -0.5), Vec3(0.5, 0.5, -0.5),
                                      Vec3(-0.5, 0.5, -0.5),  Vec3(-0.5, -0.5, 0.5), Vec3(0.5, -0.5, 0.5),
                                      Vec3(0.5, 0.5, 0.5),    Vec3(-0.5, 0.5, 0.5)};
const std::array<std::array<int, 4>, 6> kFaces = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

Vec3 cube_point(int f, double s, double t) {
  const auto& q = kFaces[f];
  return (1 - s) * (1 - t) * kCorners[q[0]] + s * (1 - t) * kCorners[q[1]] + s * t * kCorners[q[2]] +
         (1 - s) * t * kCorners[q[3]];
}

Vec3 sphere_point(int f, double s, double t) { return cube_point(f, s, t).normalized() * 0.6; }

GeneratedLevel generate_level(int k) {
  const int n = 1 << k;
  GeneratedLevel g;
  g.mesh.level = k;
  std::map<std::array<long, 3>, int> weld;
  auto control_vertex = [&](int f, int i, int j) {
    const Vec3 c = cube_point(f, double(i) / n, double(j) / n);
    const std::array<long, 3> key{std::lround(c.x() * 8 * n), std::lround(c.y() * 8 * n), std::lround(c.z() * 8 * n)};
    auto [it, inserted] = weld.emplace(key, g.control.n_vertices());
    if (inserted) g.control.positions.push_back(sphere_point(f, double(i) / n, double(j) / n));
    return it->second;
  };
  for (int f = 0; f < 6; ++f) {
    // Chart f: one cell of a 3 x 2 grid in the atlas.
    const int cx = f % 3, cy = f / 3;
    const int first = static_cast<int>(g.mesh.positions.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double s = double(i) / n, t = double(j) / n;
        const Vec3 p = sphere_point(f, s, t);
        const Vec3 nrm = p.normalized();
        const double e = 1e-4;
        Vec3 ds = sphere_point(f, std::min(1.0, s + e), t) - sphere_point(f, std::max(0.0, s - e), t);
        const Vec3 dt = sphere_point(f, s, std::min(1.0, t + e)) - sphere_point(f, s, std::max(0.0, t - e));
        ds = (ds - nrm * nrm.dot(ds)).normalized();
        const float w = nrm.cross(ds).dot(dt) >= 0 ? 1.0f : -1.0f;
        g.mesh.positions.push_back(p.cast<float>());
        g.mesh.normals.push_back(nrm.cast<float>());
        g.mesh.tangents.push_back(Vec4f(float(ds.x()), float(ds.y()), float(ds.z()), w));
        g.mesh.uvs.push_back(Vec2f(float((cx + 0.05 + 0.9 * s) / 3.0), float((cy + 0.05 + 0.9 * t) / 2.0)));
        g.mesh.vertex_source.push_back(control_vertex(f, i, j));
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto v = [&](int a, int b) { return static_cast<std::uint32_t>(first + b * (n + 1) + a); };
        const int face = g.control.add_face({g.mesh.vertex_source[v(i, j)], g.mesh.vertex_source[v(i + 1, j)],
                                             g.mesh.vertex_source[v(i + 1, j + 1)], g.mesh.vertex_source[v(i, j + 1)]});
        for (std::uint32_t idx : {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j), v(i + 1, j + 1), v(i, j + 1)})
          g.mesh.indices.push_back(idx);
        g.mesh.triangle_face.push_back(face);
        g.mesh.triangle_face.push_back(face);
        g.mesh.triangle_chart.push_back(f);
        g.mesh.triangle_chart.push_back(f);
      }
  }
  return g;
}

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* p = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

} // namespace

std::vector<std::uint8_t> make_test_image(int w, int h, int seed, bool jpeg) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      p[0] = static_cast<std::uint8_t>((x * 37 + seed * 11) & 255);
      p[1] = static_cast<std::uint8_t>((y * 53 + seed * 7) & 255);
      p[2] = static_cast<std::uint8_t>(128 + seed);
    }
  std::vector<std::uint8_t> out;
  const int ok = jpeg ? stbi_write_jpg_to_func(append_bytes, &out, w, h, 3, rgb.data(), 90)
                      : stbi_write_png_to_func(append_bytes, &out, w, h, 3, rgb.data(), w * 3);
  REQUIRE(ok != 0);
  return out;
}

AssetContent make_test_asset(const TestAssetOptions& options) {
  AssetContent c;
  for (int k = 0; k < options.levels; ++k) {
    GeneratedLevel g = generate_level(k);
    if (k == 0) {
      c.base = g.control;
      // Constraint edges: the boundary of base face 1; a constraint corner at its first vertex.
      const auto f = c.base.face(1);
      for (int i = 0; i < 4; ++i) c.base.sharp_edges.push_back({f[i], f[(i + 1) % 4]});
      c.base.sharp_vertices.push_back(f[0]);
    }
    c.levels.push_back(std::move(g.mesh));
    c.normal_maps.push_back({make_test_image(options.texture_size, options.texture_size, 10 + k), "image/png"});
  }
  c.color = {make_test_image(options.texture_size, options.texture_size, 1, options.jpeg_color),
             options.jpeg_color ? "image/jpeg" : "image/png"};
  c.roughness = 0.75f;
  c.up_axis = options.up_axis;
  c.unit_scale = options.unit_scale;
  return c;
}

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

GlbChunks split_glb(const std::vector<std::uint8_t>& glb) {
  auto u32 = [&](std::size_t at) {
    REQUIRE(at + 4 <= glb.size());
    std::uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  GlbChunks c;
  REQUIRE(glb.size() >= 20);
  REQUIRE(u32(0) == 0x46546C67u);
  REQUIRE(u32(4) == 2u);
  REQUIRE(u32(8) == glb.size());
  const std::uint32_t json_len = u32(12);
  REQUIRE(u32(16) == 0x4E4F534Au);
  REQUIRE(json_len % 4 == 0);
  REQUIRE(20 + json_len <= glb.size());
  c.json.assign(reinterpret_cast<const char*>(glb.data()) + 20, json_len);
  const std::size_t at = 20 + json_len;
  if (at < glb.size()) {
    const std::uint32_t bin_len = u32(at);
    REQUIRE(u32(at + 4) == 0x004E4942u);
    REQUIRE(at + 8 + bin_len == glb.size());
    c.bin.assign(glb.begin() + static_cast<long>(at + 8), glb.end());
  }
  return c;
}

std::string run_node_script(const std::string& script, const std::string& args) {
  const std::filesystem::path node_dir = QUADPARAM_NODE_DIR;
  INFO("node readers folder " << node_dir << " (run tools/setup.sh to install them)");
  REQUIRE(std::filesystem::exists(node_dir / "node_modules"));
  const std::filesystem::path script_path = std::filesystem::path(QPX_NODE_SCRIPTS) / script;
  REQUIRE(std::filesystem::exists(script_path));
  const RunResult r = run_command("node " + script_path.string() + " " + node_dir.string() + " " + args, 300);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  return r.out;
}

} // namespace qptest
