// Hostile and broken input, generated here, run through the real command line (`quadparam info` and
// `quadparam convert`, which must leave no output folder) under an address-space limit: every case must exit 2 with exactly one "Error: <file>: ..." line
// on stderr, never a signal, within a few seconds. Valid but unkind meshes must load (exit 0).
#include "quadparam/mesh/image_io.h"

#include "mesh_files.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <limits>
#include <random>

namespace fs = std::filesystem;
using quadparam::TriangleMesh;
using quadparam::Vec2f;
using quadparam::Vec3;

namespace {

struct Case {
  std::string name;
  fs::path path;
};

std::string random_bytes(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xFF);
  return s;
}

void put32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s[at + k] = static_cast<char>((v >> (8 * k)) & 0xFF);
}

const char* tri_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

//! A valid glTF cube document to break in one place.
qptest::GltfBuilder cube_gltf() {
  qptest::GltfBuilder b;
  const TriangleMesh cube = qptest::make_cube_triangles();
  std::vector<Vec2f> uvs(cube.n_vertices(), Vec2f(0.5f, 0.5f));
  const int mesh = b.add_mesh(cube, uvs);
  b.set_scene({b.add_node({{"mesh", mesh}})});
  return b;
}

std::vector<Case> make_corpus(const fs::path& dir) {
  std::vector<Case> cases;
  auto add = [&](const std::string& name, const std::string& file, const std::string& content) {
    qptest::write_text(dir / file, content);
    cases.push_back({name, dir / file});
  };
  auto add_gltf = [&](const std::string& name, const std::string& file, const qptest::GltfBuilder& b, bool glb) {
    if (glb) b.write_glb(dir / file);
    else b.write_gltf(dir / file, fs::path(file).stem().string() + ".bin");
    cases.push_back({name, dir / file});
  };

  // ---- every reader: empty and random bytes ----
  for (const char* ext : {"obj", "ply", "off", "stl", "gltf", "glb"}) {
    add(std::string("empty ") + ext, std::string("empty.") + ext, "");
    add(std::string("random bytes ") + ext, std::string("random.") + ext, random_bytes(4096, std::hash<std::string>{}(ext)));
  }

  // ---- OBJ ----
  add("obj index 0", "zero.obj", std::string(tri_obj) + "f 0 1 2\n");
  add("obj index out of range", "range.obj", std::string(tri_obj) + "f 1 2 9\n");
  add("obj negative index beyond start", "negative.obj", std::string(tri_obj) + "f -1 -2 -5\n");
  add("obj NaN coordinate", "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  add("obj Inf coordinate", "inf.obj", "v 0 inf 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  add("obj 1e30 coordinate", "huge.obj", "v 0 0 1e30\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  add("obj vertices without faces", "nofaces.obj", tri_obj);
  add("obj faces with < 3 vertices", "twovert.obj", std::string(tri_obj) + "f 1 2\nf 2 3\n");
  add("obj all faces degenerate", "degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n");
  add("obj malformed number", "badnum.obj", "v 0 abc 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  add("obj texture index out of range", "vt.obj", std::string(tri_obj) + "vt 0 0\nf 1/1 2/2 3/3\n");
  add("obj comments only", "comments.obj", "# nothing here\n# at all\n");
  add("obj index beyond 64 bits", "bigindex.obj", std::string(tri_obj) + "f 1 2 99999999999999999999\n");

  // ---- PLY ----
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string ply_body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  add("ply magic only", "magic.ply", "ply\n");
  add("ply no end_header", "noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  add("ply ascii vertex count 2^31-1", "count31.ply",
      "ply\nformat ascii 1.0\nelement vertex 2147483647\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + ply_body);
  add("ply count beyond int", "count64.ply",
      "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + ply_body);
  add("ply negative count", "countneg.ply",
      "ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + ply_body);
  add("ply unknown format", "format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n");
  add("ply unknown property type", "ptype.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\nend_header\n" + ply_body);
  add("ply no x y z", "noxyz.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float a\nproperty float b\nproperty float c\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  add("ply list count 0", "list0.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n0\n");
  add("ply face index out of range", "prange.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  add("ply negative face index", "pneg.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  add("ply NaN ascii", "pnan.ply", ply_head + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  add("ply ascii list count 1e30 for a uchar", "pcount30.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n1e30 0 1 2\n");
  add("ply ascii list count 256 for a uchar", "pcount256.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n");
  add("ply ascii index 1e19 for an int", "pidx19.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 10000000000000000000\n");
  {
    // Binary: a valid cube, then lies and truncations at every section.
    const fs::path valid = dir / "valid_bin.ply";
    qptest::write_ply(valid, qptest::make_cube_triangles(), qptest::PlyEncoding::binary_le);
    const std::string bin = qptest::read_text(valid);
    fs::remove(valid);
    const std::size_t header_end = bin.find("end_header\n") + 11;
    const std::size_t vertex_end = header_end + 8 * 12;
    add("ply binary truncated in header", "trunc_header.ply", bin.substr(0, header_end / 2));
    add("ply binary truncated after header", "trunc_after.ply", bin.substr(0, header_end));
    add("ply binary truncated in vertices", "trunc_vertex.ply", bin.substr(0, header_end + 40));
    add("ply binary truncated in faces", "trunc_face.ply", bin.substr(0, vertex_end + 30));
    std::string lie = bin;
    lie.replace(lie.find("element vertex 8"), 16, "element vertex 2147483647");
    add("ply binary vertex count 2^31-1", "bin31.ply", lie);
    std::string flie = bin;
    flie.replace(flie.find("element face 12"), 15, "element face 2147483647");
    add("ply binary face count 2^31-1", "binface31.ply", flie);
    std::string l255 = bin;
    l255[vertex_end] = static_cast<char>(255); // first face claims 255 corners
    add("ply binary list count 255", "list255.ply", l255);
    std::string nanb = bin;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&nanb[header_end + 4], &nan, 4);
    add("ply binary NaN coordinate", "binnan.ply", nanb);
    std::string negb = bin;
    const std::int32_t minus_one = -1;
    std::memcpy(&negb[vertex_end + 1 + 4], &minus_one, 4); // first face, second corner
    add("ply binary negative face index", "binneg.ply", negb);
    std::string rangeb = bin;
    const std::int32_t eight = 8;
    std::memcpy(&rangeb[vertex_end + 13 + 1], &eight, 4); // second face, first corner: 8 vertices
    add("ply binary face index out of range", "binrange.ply", rangeb);
    std::string uintb = bin;
    uintb.replace(uintb.find("list uchar int"), 14, "list uchar uint");
    std::memcpy(&uintb[uintb.find("end_header\n") + 11 + 8 * 12 + 1], &minus_one, 4); // 4294967295 as uint
    add("ply binary uint face index 2^32-1", "binuint.ply", uintb);
  }

  // ---- OFF ----
  add("off counts exceed the file", "count.off", "OFF\n2147483647 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  add("off truncated face list", "trunc.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0");
  add("off index out of range", "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  add("off bad header", "header.off", "FOO\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  add("off no faces", "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  add("off Inf coordinate", "inf.off", "OFF\n3 1 0\n0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n");

  // ---- STL ----
  {
    const fs::path valid = dir / "valid.stl";
    qptest::write_stl(valid, qptest::make_tetrahedron(), true);
    const std::string bin = qptest::read_text(valid);
    fs::remove(valid);
    std::string lie = bin;
    put32(lie, 80, 1000000);
    add("stl binary count exceeds the file", "count.stl", lie);
    std::string lie32 = bin;
    put32(lie32, 80, 0xFFFFFFFFu);
    add("stl binary count 2^32-1", "count32.stl", lie32);
    add("stl binary truncated", "trunc.stl", bin.substr(0, 84 + 50 + 20));
    std::string zero = bin.substr(0, 84);
    put32(zero, 80, 0);
    add("stl binary without facets", "zero.stl", zero);
    std::string degenerate = bin;
    for (int f = 0; f < 4; ++f)
      for (int k = 0; k < 9; ++k) std::memset(&degenerate[84 + 50 * f + 12 + 4 * k], 0, 4);
    add("stl all facets degenerate", "degenerate.stl", degenerate);
  }
  add("stl ascii truncated", "trunc_ascii.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n");
  add("stl ascii bad vertex", "badvertex.stl",
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 x\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");

  // ---- glTF / GLB ----
  add("gltf invalid JSON", "json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
  add("gltf not version 2", "version.gltf", "{\"asset\": {\"version\": \"1.0\"}}");
  add("gltf JSON nested a million deep", "deep.gltf", "{\"asset\":{\"version\":\"2.0\"},\"x\":" + std::string(1000000, '[') +
                                                          std::string(1000000, ']') + "}");
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["accessors"][0]["count"] = 9; // 9 VEC3 > 8 in the view
    add_gltf("gltf accessor overruns its bufferView", "overrun.gltf", b, false);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["accessors"][0]["count"] = 2147483647;
    add_gltf("glb accessor count 2^31-1", "count31.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["bufferViews"][0]["byteStride"] = 6;
    add_gltf("gltf bad byteStride", "stride.gltf", b, false);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["bufferViews"][0]["byteStride"] = 8; // smaller than a VEC3 float
    add_gltf("gltf stride smaller than an element", "stride8.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["accessors"][0]["componentType"] = 5130;
    add_gltf("gltf unknown component type", "ctype.gltf", b, false);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["bufferViews"][1]["byteLength"] = 100000;
    add_gltf("gltf bufferView overruns its buffer", "viewoverrun.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.write_gltf(dir / "missingbin.gltf", "missing.bin");
    fs::remove(dir / "missing.bin");
    cases.push_back({"gltf missing buffer file", dir / "missingbin.gltf"});
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc.erase("buffers");
    add_gltf("gltf without buffers", "nobuffers.gltf", b, false);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    nlohmann::json d = b.doc;
    d["buffers"][0]["uri"] = "../outside.bin";
    qptest::write_text(dir / "dotdot.gltf", d.dump());
    cases.push_back({"gltf buffer URI with ..", dir / "dotdot.gltf"});
    d["buffers"][0]["uri"] = "/etc/passwd";
    qptest::write_text(dir / "absolute.gltf", d.dump());
    cases.push_back({"gltf absolute buffer URI", dir / "absolute.gltf"});
    d["buffers"][0]["uri"] = "file:///etc/passwd";
    qptest::write_text(dir / "scheme.gltf", d.dump());
    cases.push_back({"gltf file:// buffer URI", dir / "scheme.gltf"});
    d["buffers"][0]["uri"] = "data:application/octet-stream,AAAA";
    qptest::write_text(dir / "nobase64.gltf", d.dump());
    cases.push_back({"gltf data URI not base64", dir / "nobase64.gltf"});
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@!!!!";
    qptest::write_text(dir / "badbase64.gltf", d.dump());
    cases.push_back({"gltf data URI with invalid base64", dir / "badbase64.gltf"});
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["images"] = {{{"uri", "../../texture.png"}}};
    b.doc["textures"] = {{{"source", 0}}};
    b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    b.doc["meshes"][0]["primitives"][0]["material"] = 0;
    add_gltf("gltf image URI with ..", "imagedotdot.glb", b, true);
    b.doc["images"] = {{{"uri", "data:image/png,notbase64"}}};
    add_gltf("gltf image data URI not base64", "imagedata.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    const std::uint32_t bad[3] = {0, 1, 99};
    const int v = b.add_view(bad, sizeof bad);
    b.doc["meshes"][0]["primitives"][0]["indices"] = b.add_accessor(v, 5125, 3, "SCALAR");
    add_gltf("gltf index out of range", "index.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["nodes"][0]["children"] = {0};
    add_gltf("gltf node cycle", "cycle.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
    add_gltf("gltf primitive without POSITION", "noposition.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["accessors"][0]["sparse"] = {{"count", 1}};
    add_gltf("gltf sparse accessor", "sparse.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    add_gltf("gltf requires Draco", "draco.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0};
    add_gltf("gltf node matrix of 15 numbers", "matrix.glb", b, true);
  }
  {
    qptest::GltfBuilder b = cube_gltf();
    b.write_glb(dir / "tmp.glb");
    std::string glb = qptest::read_text(dir / "tmp.glb");
    fs::remove(dir / "tmp.glb");
    add("glb truncated", "trunc.glb", glb.substr(0, glb.size() - 40));
    std::string longer = glb;
    put32(longer, 8, static_cast<std::uint32_t>(glb.size() * 4));
    add("glb length beyond the file", "length.glb", longer);
    std::string version = glb;
    put32(version, 4, 1);
    add("glb version 1", "version.glb", version);
    std::string chunk = glb;
    put32(chunk, 12, 0x7FFFFFFFu);
    add("glb JSON chunk length beyond the file", "chunk.glb", chunk);
    // No BIN chunk: cut after the JSON chunk and fix the length.
    const std::uint32_t json_len = static_cast<unsigned char>(glb[12]) | (static_cast<unsigned char>(glb[13]) << 8) |
                                   (static_cast<unsigned char>(glb[14]) << 16) | (static_cast<unsigned char>(glb[15]) << 24);
    std::string nobin = glb.substr(0, 20 + json_len);
    put32(nobin, 8, static_cast<std::uint32_t>(nobin.size()));
    add("glb buffer without BIN chunk", "nobin.glb", nobin);
  }

  // ---- paths ----
  fs::create_directories(dir / "folder.obj");
  cases.push_back({"a directory as input", dir / "folder.obj"});
  cases.push_back({"a missing file", dir / "does_not_exist.ply"});
  add("unsupported extension", "mesh.xyz", tri_obj);
  add("no extension", "mesh", tri_obj);
  return cases;
}

std::string quoted(const fs::path& p) { return std::string(1, '"').append(p.string()).append(1, '"'); }

//! A shell command running quadparam with args. 4 GB of address space: a reader that believed a
//! lying header would fail to allocate. Not under AddressSanitizer, which reserves terabytes of
//! shadow memory (its own allocator reports oversized allocations instead).
std::string limited_quadparam(const std::string& args) {
#ifdef QUADPARAM_SANITIZED
  std::string cmd;
#else
  std::string cmd = "ulimit -v 4000000; ";
#endif
  return cmd.append(quoted(qptest::quadparam_exe())).append(1, ' ').append(args);
}

//! `quadparam info INPUT`, or `quadparam convert INPUT -o CONVERT_OUT` when convert_out is given.
std::string shell_run(const fs::path& input, const fs::path& convert_out = {}) {
  if (convert_out.empty()) return limited_quadparam(std::string("info ").append(quoted(input)));
  return limited_quadparam(std::string("convert ").append(quoted(input)).append(" -o ").append(quoted(convert_out)).append(" --quiet"));
}

} // namespace

TEST_CASE("hostile input: exit 2, one line naming the file, bounded time and memory, no output", "[mesh][robustness]") {
  const fs::path dir = qptest::temp_dir("bad_input");
  const std::vector<Case> cases = make_corpus(dir);
  CHECK(cases.size() >= 40);
  // Through `quadparam info`, and through `quadparam convert`, which must also leave no OUTDIR (the
  // convert pass only in the normal build: under the sanitizers the info pass covers the same
  // readers, and the sanitized suite keeps its time budget).
#ifdef QUADPARAM_SANITIZED
  const std::vector<bool> passes = {false};
#else
  const std::vector<bool> passes = {false, true};
#endif
  const fs::path out = dir / "convert_out";
  for (const Case& c : cases)
    for (const bool convert : passes) {
    INFO(c.name << " (" << c.path.string() << ")" << (convert ? " via convert" : " via info"));
    fs::remove_all(out);
    const auto t0 = std::chrono::steady_clock::now();
    const qptest::RunResult r = qptest::run_command(shell_run(c.path, convert ? out : fs::path()), 30);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO("stderr: " << r.err << " stdout: " << r.out.substr(0, 200));
    CHECK_FALSE(r.signaled);
    CHECK(r.exit_code == 2);
    CHECK(seconds < 10.0);
    CHECK(r.out.empty());
    // Exactly one line, "Error: <file>: <problem>".
    REQUIRE_FALSE(r.err.empty());
    CHECK(r.err.back() == '\n');
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.rfind(std::string("Error: ").append(c.path.string()).append(": "), 0) == 0);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("hostile feature-edge files: exit 2, one line naming the file, nothing written", "[mesh][robustness]") {
  // `quadparam domain cube.obj --features F -o OUT` for generated broken feature-edge files F (format:
  // read_features.h); the cube's file vertices 0..7, edge 0-1 exists, 0-6 is a diagonal of no face.
  const fs::path dir = qptest::temp_dir("bad_features");
  const fs::path cube = dir / "cube.obj";
  qptest::write_text(cube, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                           "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n");
  std::vector<std::pair<std::string, std::string>> bad = {
      {"one index", "0\n"},
      {"not a number", "0 x\n"},
      {"three indices", "0 1 2\n"},
      {"index out of range", "0 99\n"},
      {"negative index", "-1 2\n"},
      {"index 2^31", "2147483648 1\n"},
      {"index beyond 64 bits", "99999999999999999999 1\n"},
      {"exponent notation", "1e3 2\n"},
      {"vertex paired with itself", "0 0\n"},
      {"pair that is not an edge", "0 1\n0 6\n"},
      {"NUL inside a line", std::string("0 1\n0\0 1\n", 9)},
      {"valid line then a truncated one", "0 1\n1"},
      {"a 2 MB line of digits", std::string(2u << 20, '7') + " 1\n"},
  };
  for (std::uint64_t seed = 1; seed <= 4; ++seed) bad.emplace_back(std::string("random bytes ").append(std::to_string(seed)), random_bytes(512, seed));
  std::vector<std::pair<std::string, fs::path>> cases;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const fs::path f = dir / std::string("features").append(std::to_string(i)).append(".txt");
    qptest::write_text(f, bad[i].second);
    cases.emplace_back(bad[i].first, f);
  }
  fs::create_directories(dir / "a_directory.txt");
  cases.emplace_back("a directory", dir / "a_directory.txt");
  cases.emplace_back("a missing file", dir / "missing.txt");
  CHECK(cases.size() >= 19);
  auto domain_cmd = [&](const fs::path& f, const fs::path& out) {
    return limited_quadparam(std::string("domain ").append(quoted(cube)).append(" --features ").append(quoted(f))
                                 .append(" -o ").append(quoted(out)).append(" --quiet"));
  };
  for (const auto& [name, f] : cases) {
    INFO(name << " (" << f.string() << ")");
    const fs::path out = dir / "out";
    fs::remove_all(out);
    const qptest::RunResult r = qptest::run_command(domain_cmd(f, out), 30);
    INFO("stderr: " << r.err);
    CHECK_FALSE(r.signaled);
    CHECK(r.exit_code == 2);
    REQUIRE_FALSE(r.err.empty());
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.rfind(std::string("Error: ").append(f.string()).append(": "), 0) == 0);
    CHECK_FALSE(fs::exists(out));
  }
  // Valid feature files: comments, blank lines, CRLF, tabs, an empty file.
  for (const std::string& text : {std::string(""), std::string("# only a comment\n\n"), std::string("0 1\r\n1 2 # edge\n"),
                                 std::string("\t0\t1\t\n")}) {
    INFO("valid: " << text);
    const fs::path f = dir / "valid.txt";
    qptest::write_text(f, text);
    const fs::path out = dir / "out_valid";
    fs::remove_all(out);
    const qptest::RunResult r = qptest::run_command(domain_cmd(f, out), 60);
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(out / "domain.obj"));
  }
  fs::remove_all(dir);
}

TEST_CASE("unkind but valid meshes load (exit 0)", "[mesh][robustness]") {
  const fs::path dir = qptest::temp_dir("unkind_input");
  std::vector<fs::path> files;
  auto add = [&](const std::string& file, const std::string& content) {
    qptest::write_text(dir / file, content);
    files.push_back(dir / file);
  };
  add("single_triangle.obj", std::string(tri_obj) + "f 1 2 3\n");
  add("bowtie.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n");
  add("fin.obj", "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  add("duplicate_flipped.obj", std::string(tri_obj) + "v 1 1 0\nf 1 2 3\nf 1 3 2\nf 2 4 3\nf 2 4 3\n");
  add("ngon.obj", "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 2 2 0\nv 0 2 0\nv -1 1 0\nf 1 2 3 4 5 6\n");
  {
    std::string big = std::string(tri_obj) + "v 1 1 0\nf";
    for (int k = 0; k < 100000; ++k) big += k % 2 ? " 2" : " 1";
    add("huge_polygon.obj", big + "\nf 2 4 3\n");
  }
  add("some_small_faces.obj", std::string(tri_obj) + "f 1 2\nf 1 2 3\n");
  add("mixed_degenerate.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 3\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n"
                             "3 0 1 2\n3 0 1 3\n3 1 1 2\n");
  TriangleMesh far = qptest::make_tetrahedron();
  TriangleMesh b = qptest::make_tetrahedron();
  const int off = static_cast<int>(far.positions.size());
  for (const Vec3& p : b.positions) far.positions.push_back(p + Vec3(1e5, 0, 0));
  for (auto t : b.triangles) far.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  qptest::write_obj(dir / "far_apart.obj", far);
  files.push_back(dir / "far_apart.obj");
  TriangleMesh many;
  for (int k = 0; k < 300; ++k) {
    const TriangleMesh t = qptest::make_tetrahedron();
    const int o = static_cast<int>(many.positions.size());
    for (const Vec3& p : t.positions) many.positions.push_back(p * 0.1 + Vec3(k % 20, k / 20, 0));
    for (auto tri : t.triangles) many.triangles.push_back({tri[0] + o, tri[1] + o, tri[2] + o});
  }
  qptest::write_obj(dir / "many_components.obj", many);
  files.push_back(dir / "many_components.obj");
  for (double scale : {1e-7, 1e6}) {
    TriangleMesh s = qptest::make_torus(16, 8);
    for (Vec3& p : s.positions) p *= scale;
    const fs::path p = dir / ("torus_scale_" + std::to_string(scale) + ".ply");
    qptest::write_ply(p, s, qptest::PlyEncoding::binary_le);
    files.push_back(p);
  }
  {
    TriangleMesh s = qptest::make_torus(16, 8);
    for (Vec3& p : s.positions) p += Vec3(1e6, 1e6, 1e6);
    qptest::write_obj(dir / "torus_offset.obj", s);
    files.push_back(dir / "torus_offset.obj");
  }
  for (const fs::path& f : files) {
    INFO(f.string());
    const qptest::RunResult r = qptest::run_command(shell_run(f) + " --json", 30);
    INFO("stderr: " << r.err);
    CHECK_FALSE(r.signaled);
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("\"triangles\":") != std::string::npos);
  }
}
