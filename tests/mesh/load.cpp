// Reader tests: procedural meshes written by the tests in every format, read back by load_mesh().
#include "quadparam/mesh/image_io.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/mesh/write_mesh.h"

#include "mesh_files.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

using namespace quadparam;
namespace fs = std::filesystem;

namespace {

TopologySummary summarize(const TriangleMesh& m) { return summarize_topology(m, build_topology(m)); }

//! Counts agree with the procedural mesh (topology checked independently through summaries).
void check_same_topology(const TriangleMesh& loaded, const TriangleMesh& expected) {
  const TopologySummary a = summarize(loaded), b = summarize(expected);
  CHECK(a.vertices == b.vertices);
  CHECK(a.faces == b.faces);
  CHECK(a.edges == b.edges);
  CHECK(a.components == b.components);
  CHECK(a.boundary_loops == b.boundary_loops);
  CHECK(a.genus == b.genus);
  CHECK(a.non_manifold_edges == 0);
  CHECK(a.non_manifold_vertices == 0);
}

//! Every loaded vertex lies on an expected vertex (float precision of the files).
void check_positions(const TriangleMesh& loaded, const TriangleMesh& expected, double tol = 1e-6) {
  for (const Vec3& p : loaded.positions) {
    double best = 1e30;
    for (const Vec3& q : expected.positions) best = std::min(best, (p - q).norm());
    REQUIRE(best < tol);
  }
}

Image checker(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &im.rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(((x / 4 + y / 4) % 2) * 200 + 20);
      p[1] = static_cast<std::uint8_t>(x * 4);
      p[2] = static_cast<std::uint8_t>(y * 4);
      p[3] = 255;
    }
  return im;
}

//! Corner UVs for a mesh: a function of the corner's position and triangle (so seams exist).
TriangleMesh with_corner_uvs(TriangleMesh m) {
  m.corner_uvs.resize(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.positions[m.triangles[t][k]];
      m.corner_uvs[t][k] = Vec2f(float(0.25 + 0.5 * (p.x() + 0.5) * 0.5 + 0.01 * (t % 7)), float(0.125 + 0.25 * (p.y() + 0.5)));
    }
  return m;
}

} // namespace

TEST_CASE("OBJ: cube, torus and open cylinder round trip", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_obj");
  for (const auto& [name, mesh] : {std::pair{"cube", qptest::make_cube_triangles()}, std::pair{"torus", qptest::make_torus(24, 12)},
                                   std::pair{"cyl", qptest::make_open_cylinder(16, 4)}, std::pair{"tet", qptest::make_tetrahedron()}}) {
    const fs::path p = dir / (std::string(name) + ".obj");
    qptest::write_obj(p, mesh);
    const LoadResult r = load_mesh(p.string());
    INFO(name);
    CHECK(r.report.format == "obj");
    CHECK(r.report.file_vertices == static_cast<long long>(mesh.positions.size()));
    CHECK(r.report.file_faces == static_cast<long long>(mesh.triangles.size()));
    CHECK(r.report.repairs.empty());
    check_same_topology(r.mesh, mesh);
    check_positions(r.mesh, mesh);
    CHECK_FALSE(r.mesh.has_colors());
    CHECK_FALSE(r.mesh.has_uvs());
    REQUIRE(r.mesh.file_vertex_to_vertex.size() == mesh.positions.size());
  }
}

TEST_CASE("OBJ: quads, negative indices, comments and CRLF", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_obj_quads");
  const std::string text =
      "# quad cube\r\nv -1 -1 -1\r\nv 1 -1 -1\r\nv 1 1 -1\r\nv -1 1 -1\r\nv -1 -1 1\r\nv 1 -1 1\r\nv 1 1 1\r\nv -1 1 1\r\n"
      "f -8 -5 -6 -7\r\nf 5 6 7 8 # top\r\nf 1 2 6 5\r\nf 2 3 7 6\r\nf 3 4 8 7\r\nf 4 1 5 8\r\n";
  qptest::write_text(dir / "q.obj", text);
  const LoadResult r = load_mesh((dir / "q.obj").string());
  CHECK(r.report.file_faces == 6);
  CHECK(r.report.file_triangles == 12);
  const TopologySummary s = summarize(r.mesh);
  CHECK(s.vertices == 8);
  CHECK(s.faces == 12);
  CHECK(s.edges == 18);
  CHECK(s.genus == 0);
  CHECK(s.boundary_loops == 0);
}

TEST_CASE("OBJ: vertex colours (0..1 and 0..255)", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_obj_colors");
  const TriangleMesh grid = qptest::make_grid(6, 4);
  qptest::write_obj(dir / "g.obj", grid);
  const LoadResult r = load_mesh((dir / "g.obj").string());
  REQUIRE(r.mesh.has_colors());
  check_same_topology(r.mesh, grid);
  REQUIRE(r.mesh.n_vertices() == grid.n_vertices());
  for (std::size_t v = 0; v < grid.n_vertices(); ++v) {
    const int w = r.mesh.file_vertex_to_vertex[v];
    REQUIRE(w >= 0);
    CHECK((r.mesh.colors[w] - grid.colors[v]).norm() < 1e-6f);
    CHECK((r.mesh.positions[w] - grid.positions[v]).norm() < 1e-12);
  }
  qptest::write_text(dir / "c255.obj", "v 0 0 0 255 0 0\nv 1 0 0 0 255 0\nv 0 1 0 0 0 255\nf 1 2 3\n");
  const LoadResult c = load_mesh((dir / "c255.obj").string());
  REQUIRE(c.mesh.has_colors());
  CHECK(c.mesh.colors[c.mesh.file_vertex_to_vertex[0]].isApprox(Vec3f(1, 0, 0)));
  CHECK(c.mesh.colors[c.mesh.file_vertex_to_vertex[2]].isApprox(Vec3f(0, 0, 1)));
}

TEST_CASE("OBJ: vt seams, mtllib with two textured materials, v flipped", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_obj_tex");
  TriangleMesh cube = with_corner_uvs(qptest::make_cube_triangles());
  cube.triangle_texture.resize(cube.triangles.size());
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) cube.triangle_texture[t] = t < 6 ? 0 : 1;
  write_image((dir / "a.png").string(), checker(32, 16));
  write_image((dir / "b.png").string(), checker(8, 8));
  qptest::write_obj_textured(dir / "cube.obj", cube, {"a.png", "b.png"});
  const LoadResult r = load_mesh((dir / "cube.obj").string());
  INFO((r.report.repairs.empty() ? std::string() : r.report.repairs.front()));
  CHECK(r.report.repairs.empty());
  check_same_topology(r.mesh, cube); // vt seams do not split the welded surface
  REQUIRE(r.mesh.has_uvs());
  REQUIRE(r.mesh.has_texture());
  REQUIRE(r.mesh.textures.size() == 2);
  CHECK(r.mesh.textures[0].width == 32);
  CHECK(r.mesh.textures[1].width == 8);
  CHECK(r.mesh.texture_fallback_color[0].isApprox(Vec3f(0.5f, 0.25f, 1.0f)));
  REQUIRE(r.mesh.triangle_texture.size() == cube.triangles.size());
  // Repairs keep triangle order here (none applied): corner UVs as written (glTF convention after the flip).
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) {
    CHECK(r.mesh.triangle_texture[t] == cube.triangle_texture[t]);
    for (int k = 0; k < 3; ++k) CHECK((r.mesh.corner_uvs[t][k] - cube.corner_uvs[t][k]).norm() < 1e-6f);
  }
  // load_textures = false keeps UVs, reads no image.
  LoadOptions no_tex;
  no_tex.load_textures = false;
  const LoadResult n = load_mesh((dir / "cube.obj").string(), no_tex);
  CHECK(n.mesh.has_uvs());
  CHECK_FALSE(n.mesh.has_texture());
  // A missing texture is a logged repair, not an error.
  fs::remove(dir / "b.png");
  const LoadResult m = load_mesh((dir / "cube.obj").string());
  CHECK(m.mesh.textures[0].width == 32);
  CHECK(m.mesh.textures[1].empty());
  REQUIRE(m.report.repairs.size() == 1);
  CHECK(m.report.repairs[0].find("b.png") != std::string::npos);
}

TEST_CASE("PLY: binary face lists of polygons, uint indices and short faces, in either byte order", "[mesh][load]") {
  // a unit square as one quad plus a 2-corner face (dropped), uint indices; the little-endian file
  // takes the reader's in-place path for index lists, the big-endian one the general loop
  const fs::path dir = qptest::temp_dir("load_ply_lists");
  std::vector<LoadResult> loaded;
  for (bool big : {false, true}) {
    std::string body;
    auto put32 = [&](std::uint32_t v) {
      for (int k = 0; k < 4; ++k) body.push_back(static_cast<char>((v >> (8 * (big ? 3 - k : k))) & 255));
    };
    const float xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (const auto& p : xyz)
      for (float c : p) {
        std::uint32_t u;
        std::memcpy(&u, &c, 4);
        put32(u);
      }
    body.push_back(4);
    for (std::uint32_t v : {0u, 1u, 2u, 3u}) put32(v);
    body.push_back(2);
    for (std::uint32_t v : {0u, 2u}) put32(v);
    const std::string head = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                             " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 2\nproperty list uchar uint vertex_indices\nend_header\n";
    const fs::path p = dir / (big ? "be.ply" : "le.ply");
    qptest::write_text(p, head + body);
    loaded.push_back(load_mesh(p.string()));
  }
  for (const LoadResult& r : loaded) {
    CHECK(r.mesh.triangles.size() == 2);
    CHECK(r.mesh.positions.size() == 4);
    bool dropped = false;
    for (const std::string& line : r.report.repairs) dropped = dropped || line.find("fewer than 3") != std::string::npos;
    CHECK(dropped);
  }
  CHECK(loaded[0].mesh.triangles == loaded[1].mesh.triangles);
  CHECK(loaded[0].mesh.positions == loaded[1].mesh.positions);
}

TEST_CASE("PLY: ascii, binary little and big endian, uchar/float/RGBA colours", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_ply");
  const TriangleMesh torus = qptest::make_torus(20, 10);
  for (auto enc : {qptest::PlyEncoding::ascii, qptest::PlyEncoding::binary_le, qptest::PlyEncoding::binary_be}) {
    const fs::path p = dir / std::string("t").append(std::to_string(int(enc))).append(".ply");
    qptest::write_ply(p, torus, enc);
    const LoadResult r = load_mesh(p.string());
    INFO(int(enc));
    CHECK(r.report.format == "ply");
    check_same_topology(r.mesh, torus);
    check_positions(r.mesh, torus);
    CHECK(summarize(r.mesh).genus == 1);
  }
  const TriangleMesh grid = qptest::make_grid(5, 3);
  for (auto enc : {qptest::PlyEncoding::ascii, qptest::PlyEncoding::binary_le, qptest::PlyEncoding::binary_be})
    for (auto col : {qptest::PlyColor::uchar_rgb, qptest::PlyColor::uchar_rgba, qptest::PlyColor::float_rgb}) {
      const fs::path p = dir / std::string("g").append(std::to_string(int(enc))).append(std::to_string(int(col))).append(".ply");
      qptest::write_ply(p, grid, enc, col);
      const LoadResult r = load_mesh(p.string());
      INFO(int(enc) << " " << int(col));
      REQUIRE(r.mesh.has_colors());
      check_same_topology(r.mesh, grid);
      const float tol = col == qptest::PlyColor::float_rgb ? 1e-6f : 0.5f / 255.0f + 1e-6f;
      for (std::size_t v = 0; v < grid.n_vertices(); ++v)
        CHECK((r.mesh.colors[r.mesh.file_vertex_to_vertex[v]] - grid.colors[v]).cwiseAbs().maxCoeff() <= tol);
    }
}

TEST_CASE("OFF and COFF", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_off");
  const TriangleMesh tet = qptest::make_tetrahedron();
  qptest::write_off(dir / "tet.off", tet);
  const LoadResult r = load_mesh((dir / "tet.off").string());
  CHECK(r.report.format == "off");
  check_same_topology(r.mesh, tet);
  check_positions(r.mesh, tet, 1e-12);
  const TriangleMesh grid = qptest::make_grid(4, 4);
  qptest::write_off(dir / "grid.off", grid);
  const LoadResult g = load_mesh((dir / "grid.off").string());
  REQUIRE(g.mesh.has_colors());
  for (std::size_t v = 0; v < grid.n_vertices(); ++v)
    CHECK((g.mesh.colors[g.mesh.file_vertex_to_vertex[v]] - grid.colors[v]).cwiseAbs().maxCoeff() <= 0.5f / 255 + 1e-6f);
  // Counts on the keyword line, a quad with a face colour.
  qptest::write_text(dir / "q.off", "OFF 4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n");
  const LoadResult q = load_mesh((dir / "q.off").string());
  CHECK(q.report.file_faces == 1);
  CHECK(q.mesh.n_triangles() == 2);
  CHECK(summarize(q.mesh).boundary_loops == 1);
}

TEST_CASE("STL ascii and binary are welded into the surface", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_stl");
  const TriangleMesh cyl = qptest::make_open_cylinder(16, 4);
  for (bool binary : {false, true}) {
    const fs::path p = dir / (binary ? "b.stl" : "a.stl");
    qptest::write_stl(p, cyl, binary);
    const LoadResult r = load_mesh(p.string());
    INFO(binary);
    CHECK(r.report.format == "stl");
    CHECK(r.report.file_vertices == 3 * static_cast<long long>(cyl.triangles.size()));
    check_same_topology(r.mesh, cyl);
    CHECK(summarize(r.mesh).boundary_loops == 2);
    // Every file vertex maps onto a welded vertex at the same place.
    REQUIRE(r.mesh.file_vertex_to_vertex.size() == 3 * cyl.triangles.size());
    for (std::size_t t = 0; t < cyl.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int w = r.mesh.file_vertex_to_vertex[3 * t + k];
        REQUIRE(w >= 0);
        CHECK((r.mesh.positions[w] - cyl.positions[cyl.triangles[t][k]]).norm() < 1e-6);
      }
  }
  // A binary STL whose header starts with "solid" is still binary (recognised by its size).
  qptest::write_stl(dir / "s.stl", cyl, true);
  std::string bytes = qptest::read_text(dir / "s.stl");
  bytes.replace(0, 5, "solid");
  qptest::write_text(dir / "s.stl", bytes);
  CHECK(load_mesh((dir / "s.stl").string()).mesh.n_triangles() == cyl.n_triangles());
}

TEST_CASE("glTF and GLB: node transforms, TEXCOORD_0, COLOR_0, embedded and file textures", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_gltf");
  const TriangleMesh cube = qptest::make_cube_triangles();
  // Per-vertex UVs on the shared cube vertices.
  std::vector<Vec2f> uvs;
  for (const Vec3& p : cube.positions) uvs.emplace_back(float(p.x() + 0.5), float(p.y() + 0.5));

  qptest::GltfBuilder b;
  const int mesh = b.add_mesh(cube, uvs, 0);
  const int n0 = b.add_node({{"mesh", mesh}, {"translation", {10.0, 0.0, 0.0}}});
  const int child = b.add_node({{"mesh", mesh}, {"scale", {2.0, 2.0, 2.0}}});
  const int n1 = b.add_node({{"translation", {0.0, 20.0, 0.0}}, {"children", {child}}});
  const int mirrored = b.add_node({{"mesh", mesh}, {"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -30, 0, 0, 1}}});
  b.set_scene({n0, n1, mirrored});
  const std::vector<std::uint8_t> png = encode_image(checker(16, 8), "png");
  const int iv = b.add_view(png.data(), png.size());
  b.doc["images"] = {{{"bufferView", iv}, {"mimeType", "image/png"}}};
  b.doc["textures"] = {{{"source", 0}}};
  b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}}}}};

  auto check = [&](const LoadResult& r) {
    const TopologySummary s = summarize(r.mesh);
    CHECK(s.components == 3);
    CHECK(s.faces == 36);
    CHECK(s.vertices == 24);
    CHECK(s.genus == 0);
    CHECK(s.boundary_loops == 0);
    CHECK(s.non_manifold_edges == 0);
    const auto box = bounding_box(r.mesh.positions);
    CHECK(box[0].x() == Approx(-30.5));
    CHECK(box[1].x() == Approx(10.5));
    CHECK(box[0].y() == Approx(-0.5));
    CHECK(box[1].y() == Approx(21.0));
    CHECK(box[0].z() == Approx(-1.0));
    CHECK(box[1].z() == Approx(1.0));
    // Outward orientation survives the mirroring node (no reorientation repair needed).
    for (const std::string& rep : r.report.repairs) CHECK(rep.find("reoriented") == std::string::npos);
    double volume = 0;
    for (const auto& t : r.mesh.triangles)
      volume += r.mesh.positions[t[0]].dot(r.mesh.positions[t[1]].cross(r.mesh.positions[t[2]])) / 6.0;
    CHECK(volume == Approx(1.0 + 8.0 + 1.0));
    REQUIRE(r.mesh.has_uvs());
    REQUIRE(r.mesh.has_texture());
    CHECK(r.mesh.textures[0].width == 16);
    CHECK(r.mesh.textures[0].height == 8);
    // UVs as stored (glTF convention kept): u = x + 0.5 in the node's local frame.
    bool found_first_instance = false;
    for (std::size_t t = 0; t < r.mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = r.mesh.positions[r.mesh.triangles[t][k]];
        if (p.x() > 5) {
          found_first_instance = true;
          CHECK(r.mesh.corner_uvs[t][k].x() == Approx(p.x() - 10 + 0.5).margin(1e-6));
          CHECK(r.mesh.corner_uvs[t][k].y() == Approx(p.y() + 0.5).margin(1e-6));
        }
      }
    CHECK(found_first_instance);
  };
  b.write_glb(dir / "scene.glb");
  const LoadResult glb = load_mesh((dir / "scene.glb").string());
  CHECK(glb.report.format == "glb");
  check(glb);

  // .gltf with an external .bin, and with a data URI; image as a file beside it.
  qptest::GltfBuilder g = b;
  write_image((dir / "tex.png").string(), checker(16, 8));
  g.doc["images"] = {{{"uri", "tex.png"}}};
  g.write_gltf(dir / "scene.gltf", "scene.bin");
  check(load_mesh((dir / "scene.gltf").string()));
  g.write_gltf(dir / "inline.gltf", "");
  check(load_mesh((dir / "inline.gltf").string()));
}

TEST_CASE("glTF COLOR_0 (linear) becomes sRGB vertex colour", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_gltf_color");
  const TriangleMesh grid = qptest::make_grid(3, 3);
  qptest::GltfBuilder b;
  const int mesh = b.add_mesh(grid);
  b.set_scene({b.add_node({{"mesh", mesh}})});
  b.write_glb(dir / "grid.glb");
  const LoadResult r = load_mesh((dir / "grid.glb").string());
  REQUIRE(r.mesh.has_colors());
  CHECK_FALSE(r.mesh.has_uvs());
  for (std::size_t v = 0; v < grid.n_vertices(); ++v)
    CHECK((r.mesh.colors[r.mesh.file_vertex_to_vertex[v]] - grid.colors[v]).cwiseAbs().maxCoeff() < 1e-4f);
}

TEST_CASE("glTF triangle strips and fans are read, points skipped", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_gltf_modes");
  qptest::GltfBuilder b;
  const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0};
  const int pv = b.add_view(pos, sizeof pos);
  const int pa = b.add_accessor(pv, 5126, 6, "VEC3");
  b.doc["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pa}}}, {"mode", 5}},
                                      {{"attributes", {{"POSITION", pa}}}, {"mode", 0}}}}}};
  b.set_scene({b.add_node({{"mesh", 0}})});
  b.write_glb(dir / "strip.glb");
  const LoadResult r = load_mesh((dir / "strip.glb").string());
  CHECK(r.mesh.n_triangles() == 4);
  const TopologySummary s = summarize(r.mesh);
  CHECK(s.boundary_loops == 1);
  CHECK(s.non_manifold_edges == 0);
  bool noted = false;
  for (const auto& rep : r.report.repairs) noted |= rep.find("point/line") != std::string::npos;
  CHECK(noted);
  for (const std::string& rep : r.report.repairs) CHECK(rep.find("reoriented") == std::string::npos);
}

TEST_CASE("PLY: per-face texcoord lists and per-vertex s/t with a TextureFile", "[mesh][load]") {
  const fs::path dir = qptest::temp_dir("load_ply_tex");
  write_image((dir / "tex.png").string(), checker(8, 4));
  const std::string head = "ply\nformat ascii 1.0\ncomment TextureFile tex.png\nelement vertex 4\nproperty float x\nproperty float y\n"
                           "property float z\n";
  qptest::write_text(dir / "face.ply", head + "element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                                              "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                                              "3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0 0 1 1 0 0.25\n");
  const LoadResult f = load_mesh((dir / "face.ply").string());
  REQUIRE(f.mesh.has_uvs());
  REQUIRE(f.mesh.has_texture());
  CHECK(f.mesh.textures[0].width == 8);
  REQUIRE(f.mesh.n_triangles() == 2);
  // v flipped to the glTF convention.
  CHECK(f.mesh.corner_uvs[0][1].isApprox(Vec2f(1, 1)));
  CHECK(f.mesh.corner_uvs[1][2].x() == Approx(0.0));
  CHECK(f.mesh.corner_uvs[1][2].y() == Approx(0.75));
  qptest::write_text(dir / "vert.ply", "ply\nformat ascii 1.0\ncomment TextureFile tex.png\nelement vertex 3\nproperty float x\n"
                                       "property float y\nproperty float z\nproperty float s\nproperty float t\nelement face 1\n"
                                       "property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n");
  const LoadResult v = load_mesh((dir / "vert.ply").string());
  REQUIRE(v.mesh.has_uvs());
  CHECK(v.mesh.has_texture());
  CHECK(v.mesh.corner_uvs[0][0].isApprox(Vec2f(0, 1)));
  CHECK(v.mesh.corner_uvs[0][2].isApprox(Vec2f(0, 0)));
}

TEST_CASE("OBJ and PLY outputs written with an offset read back in the offset frame", "[mesh]") {
  const auto dir = qptest::temp_dir("write-offset");
  const TriangleMesh sphere = qptest::make_icosphere(2);
  PolyMesh poly;
  poly.positions = sphere.positions;
  poly.face_offsets.push_back(0);
  for (const auto& t : sphere.triangles) {
    for (int v : t) poly.face_vertices.push_back(v);
    poly.face_offsets.push_back(static_cast<int>(poly.face_vertices.size()));
  }
  const Vec3 offset(300000, 5000000, -40);
  write_obj((dir / "plain.obj").string(), poly);
  write_obj((dir / "shifted.obj").string(), poly, "shifted", offset);
  std::vector<std::array<std::uint8_t, 3>> colors(sphere.triangles.size(), {10, 20, 30});
  write_ply_face_colors((dir / "shifted.ply").string(), sphere, colors, offset);
  const LoadResult plain = load_mesh((dir / "plain.obj").string());
  const LoadResult obj = load_mesh((dir / "shifted.obj").string());
  const LoadResult ply = load_mesh((dir / "shifted.ply").string());
  REQUIRE(obj.mesh.positions.size() == sphere.positions.size());
  REQUIRE(ply.mesh.positions.size() == sphere.positions.size());
  double obj_err = 0, ply_err = 0, plain_err = 0;
  for (std::size_t v = 0; v < sphere.positions.size(); ++v) {
    obj_err = std::max(obj_err, (obj.mesh.positions[v] - offset - sphere.positions[v]).norm());
    ply_err = std::max(ply_err, (ply.mesh.positions[v] - offset - sphere.positions[v]).norm());
    plain_err = std::max(plain_err, (plain.mesh.positions[v] - sphere.positions[v]).norm());
  }
  CHECK(obj_err < 1e-9); // double precision at 5e6 (single precision would be 0.5)
  CHECK(ply_err < 1e-9);
  CHECK(plain_err < 1e-8); // 9 significant digits about the origin
  std::ifstream in(dir / "shifted.ply", std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  header = header.substr(0, header.find("end_header"));
  CHECK(header.find("property double x") != std::string::npos);
  fs::remove_all(dir);
}
