// Tests of the USD writer: usdz zip structure (stored, 64-byte aligned, root layer first, CRC-32),
// the package and layer parsed by three.js's USDLoader under Node, and a structural check of the
// layer text (stage metadata, catmullClark base domain with creases behind /root's reference, one
// lod variant per level with points, topology, st and its material binding composed over it in
// USD's strength order, UsdPreviewSurface materials).
#include "quadparam/export/usd_writer.h"

#include "../gltf/asset_fixture.h"
#include "test_common.h"
#include "usd_layer.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstring>
#include <regex>
#include <sstream>

using namespace quadparam;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Bitwise CRC-32 (independent of the writer's table-driven one).
std::uint32_t crc32_bitwise(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

struct ZipFile {
  std::string name;
  std::size_t data_offset = 0;
  std::size_t size = 0;
};

std::uint32_t u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  REQUIRE(at + 4 <= b.size());
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
std::uint16_t u16(const std::vector<std::uint8_t>& b, std::size_t at) {
  REQUIRE(at + 2 <= b.size());
  std::uint16_t v;
  std::memcpy(&v, b.data() + at, 2);
  return v;
}

// Walks the archive through the end-of-central-directory record and the central directory, checks
// every local header against it, and returns the files in archive order.
std::vector<ZipFile> check_usdz(const std::vector<std::uint8_t>& z) {
  REQUIRE(z.size() >= 22);
  const std::size_t eocd = z.size() - 22; // no archive comment
  REQUIRE(u32(z, eocd) == 0x06054b50u);
  const std::size_t n = u16(z, eocd + 10);
  REQUIRE(u16(z, eocd + 8) == n);
  const std::size_t cd_size = u32(z, eocd + 12), cd_offset = u32(z, eocd + 16);
  REQUIRE(cd_offset + cd_size == eocd);
  std::vector<ZipFile> files;
  std::size_t at = cd_offset;
  std::size_t expected_local = 0;
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(u32(z, at) == 0x02014b50u);
    CHECK(u16(z, at + 10) == 0); // stored
    const std::uint32_t crc = u32(z, at + 16);
    const std::size_t csize = u32(z, at + 20), usize = u32(z, at + 24);
    CHECK(csize == usize);
    const std::size_t name_len = u16(z, at + 28), extra_len = u16(z, at + 30), comment_len = u16(z, at + 32);
    const std::size_t local = u32(z, at + 42);
    CHECK(local == expected_local); // local headers in the same order, back to back
    ZipFile f;
    f.name.assign(reinterpret_cast<const char*>(z.data()) + at + 46, name_len);
    // Local header.
    REQUIRE(u32(z, local) == 0x04034b50u);
    CHECK((u16(z, local + 6) & 0x0009) == 0); // no encryption, no data descriptor
    CHECK(u16(z, local + 8) == 0);            // stored
    CHECK(u32(z, local + 14) == crc);
    CHECK(u32(z, local + 18) == csize);
    CHECK(u32(z, local + 22) == usize);
    const std::size_t lname = u16(z, local + 26), lextra = u16(z, local + 28);
    CHECK(std::string(reinterpret_cast<const char*>(z.data()) + local + 30, lname) == f.name);
    f.data_offset = local + 30 + lname + lextra;
    f.size = usize;
    CHECK(f.data_offset % 64 == 0);
    REQUIRE(f.data_offset + f.size <= cd_offset);
    CHECK(crc32_bitwise(z.data() + f.data_offset, f.size) == crc);
    // Extra field: well-formed (id, size) records covering it exactly.
    std::size_t e = local + 30 + lname;
    while (e < f.data_offset) {
      REQUIRE(e + 4 <= f.data_offset);
      e += 4 + u16(z, e + 2);
    }
    CHECK(e == f.data_offset);
    expected_local = f.data_offset + f.size;
    files.push_back(f);
    at += 46 + name_len + extra_len + comment_len;
  }
  CHECK(at == eocd);
  return files;
}

// Number of elements of `decl = [ ... ]` in `block` (tuples counted as one element); -1 when absent.
long array_length(const std::string& block, const std::string& decl) {
  const std::size_t at = block.find(decl + " = [");
  if (at == std::string::npos) return -1;
  const std::size_t open = at + decl.size() + 3;
  const std::size_t close = block.find(']', open);
  REQUIRE(close != std::string::npos);
  const std::string body = block.substr(open + 1, close - open - 1);
  if (body.find_first_not_of(" \n") == std::string::npos) return 0;
  long count = 1, depth = 0;
  for (char c : body) {
    if (c == '(') ++depth;
    else if (c == ')') --depth;
    else if (c == ',' && depth == 0) ++count;
  }
  return count;
}

std::vector<double> numbers(const std::string& block, const std::string& decl) {
  const std::size_t at = block.find(decl + " = [");
  REQUIRE(at != std::string::npos);
  const std::size_t open = at + decl.size() + 3;
  std::string body = block.substr(open + 1, block.find(']', open) - open - 1);
  for (char& c : body)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::istringstream in(body);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

} // namespace

TEST_CASE("usdz: stored zip, 64-byte aligned data, root layer first, correct CRCs", "[usd]") {
  for (const bool jpeg : {false, true}) {
    qptest::TestAssetOptions o;
    o.jpeg_color = jpeg;
    o.texture_size = 13; // odd sizes make unaligned offsets likely without padding
    const AssetContent content = qptest::make_test_asset(o);
    const auto usdz = make_usdz(content);
    const auto files = check_usdz(usdz);
    REQUIRE(files.size() == 3 + content.levels.size());
    CHECK(files[0].name == "asset.usda");
    CHECK(files[1].name == "base_domain.usda");
    CHECK(files[2].name == std::string("textures/") + (jpeg ? "atlas_color.jpg" : "atlas_color.png"));
    CHECK(std::string(reinterpret_cast<const char*>(usdz.data()) + files[0].data_offset, files[0].size) ==
          make_usdz_root_layer(content));
    CHECK(std::string(reinterpret_cast<const char*>(usdz.data()) + files[1].data_offset, files[1].size) ==
          make_usdz_base_layer(content));
    CHECK(std::vector<std::uint8_t>(usdz.begin() + files[2].data_offset,
                                    usdz.begin() + files[2].data_offset + files[2].size) == content.color.bytes);
    for (std::size_t k = 0; k < content.levels.size(); ++k) {
      const ZipFile& f = files[3 + k];
      CHECK(f.name == "textures/atlas_normal_LOD" + std::to_string(content.levels.size() - 1 - k) + ".png");
      CHECK(std::vector<std::uint8_t>(usdz.begin() + f.data_offset, usdz.begin() + f.data_offset + f.size) ==
            content.normal_maps[k].bytes);
    }
  }
  // The CRC used for the check is the standard one.
  const char* check = "123456789";
  CHECK(crc32_bitwise(reinterpret_cast<const std::uint8_t*>(check), 9) == 0xCBF43926u);
}

TEST_CASE("USD files: asset.usdz, asset.usda + textures/", "[usd]") {
  const AssetContent content = qptest::make_test_asset({});
  const fs::path dir = qptest::temp_dir("usd_files");
  UsdOptions options;
  options.write_usda = true;
  const AssetFiles written = write_usd_assets(content, dir, options);
  CHECK(written.files == std::vector<std::string>{"asset.usdz", "asset.usda", "textures/atlas_color.png",
                                                  "textures/atlas_normal_LOD2.png", "textures/atlas_normal_LOD1.png",
                                                  "textures/atlas_normal_LOD0.png"});
  for (const auto& f : written.files) CHECK(fs::exists(dir / f));
  CHECK(qptest::read_file_bytes(dir / "textures/atlas_normal_LOD0.png") == content.normal_maps[2].bytes);
  const auto text = qptest::read_file_bytes(dir / "asset.usda");
  CHECK(std::string(text.begin(), text.end()) == make_usda(content));
  CHECK(qptest::read_file_bytes(dir / "asset.usdz") == make_usdz(content));
}

TEST_CASE("USD layer: stage metadata, catmullClark base domain, lod variants, materials", "[usd]") {
  qptest::TestAssetOptions o;
  o.levels = 3;
  o.up_axis = UpAxis::z;
  o.unit_scale = 0.001;
  const AssetContent content = qptest::make_test_asset(o);
  const int L = o.levels;
  const std::string layer = make_usda(content);
  REQUIRE(layer.rfind("#usda 1.0\n", 0) == 0);
  const std::string header = layer.substr(0, layer.find("\n)\n"));
  CHECK(header.find("defaultPrim = \"root\"") != std::string::npos);
  CHECK(header.find("upAxis = \"Y\"") != std::string::npos);
  CHECK(header.find("metersPerUnit = 0.001\n") != std::string::npos);

  // /root Xform with the Mesh "mesh" and its lod variant set; the base domain in the class prim
  // /base_domain that /root references.
  const std::size_t root_at = layer.find("def Xform \"root\"");
  REQUIRE(root_at != std::string::npos);
  const std::string root = qptest::usda_block(layer, root_at);
  const qptest::UsdRootMesh rm = qptest::read_root_mesh(layer);
  CHECK(rm.root_metadata.find("prepend references = </base_domain>") != std::string::npos);
  CHECK(rm.mesh_metadata.find("string lod = \"LOD0\"") != std::string::npos);
  CHECK(rm.mesh_metadata.find("prepend variantSets = \"lod\"") != std::string::npos);
  const std::size_t mesh_at = root.find("def Mesh \"mesh\"");
  REQUIRE(mesh_at != std::string::npos);
  std::size_t mesh_meta_end = 0;
  qptest::usda_metadata(root, mesh_at, &mesh_meta_end);
  const std::string mesh = qptest::usda_block(root, mesh_meta_end);
  const std::size_t vset_at = mesh.find("variantSet \"lod\" = {");
  REQUIRE(vset_at != std::string::npos);
  const std::string variants = qptest::usda_block(mesh, vset_at);
  const std::size_t class_at = layer.find("\nclass \"base_domain\"");
  REQUIRE(class_at != std::string::npos);
  const std::string cls = qptest::usda_block(layer, class_at);
  const std::string base = qptest::usda_block(cls, cls.find("over \"mesh\"")); // the base domain's opinions

  // Composition (LIVRPS): /root/mesh authors no property itself (its local opinions would beat
  // every variant); with level k selected, the variant's opinions cover every property of the base
  // but the two subdivision-only tokens, which subdivisionScheme "none" ignores; with none selected,
  // the mesh is the base domain.
  CHECK(rm.local.empty());
  CHECK(rm.lod.size() == static_cast<std::size_t>(L));
  CHECK(qptest::compose_root_mesh(rm, "") == rm.base);
  for (int k = 0; k < L; ++k) {
    const std::string sel = "LOD" + std::to_string(L - 1 - k);
    const auto composed = qptest::compose_root_mesh(rm, sel);
    for (const auto& [name, value] : composed) {
      INFO(sel << ": " << name);
      if (name == "faceVaryingLinearInterpolation" || name == "interpolateBoundary") continue;
      CHECK(rm.lod.at(sel).count(name) == 1);
    }
    CHECK(composed.at("subdivisionScheme").find("\"none\"") != std::string::npos);
    CHECK(qptest::usda_array_length(composed.at("points")) == qptest::usda_array_length(rm.lod.at(sel).at("points")));
  }
  CHECK(rm.base.at("subdivisionScheme").find("\"catmullClark\"") != std::string::npos);
  // asset.usdz: the same composition with the base domain in the package's base_domain.usda,
  // referenced by asset path (no class prim in its root layer).
  const qptest::UsdRootMesh zm = qptest::read_root_mesh(make_usdz_root_layer(content), make_usdz_base_layer(content));
  CHECK(zm.root_metadata.find("prepend references = @./base_domain.usda@") != std::string::npos);
  CHECK(zm.base == rm.base);
  CHECK(zm.local.empty());
  for (int k = -1; k < L; ++k) {
    const std::string sel = k < 0 ? "" : "LOD" + std::to_string(k);
    CHECK(qptest::compose_root_mesh(zm, sel) == qptest::compose_root_mesh(rm, sel));
  }
  // The base's binding targets a path inside the referenced prim (mapped to /root/materials/base);
  // a target outside it would be dropped by the reference.
  CHECK(rm.base.at("material:binding").find("</base_domain/materials/base>") != std::string::npos);

  // Base: the quad domain as a catmullClark surface with creases and corners.
  const PolyMesh& b = content.base;
  CHECK(base.find("uniform token subdivisionScheme = \"catmullClark\"") != std::string::npos);
  CHECK(base.find("uniform token interpolateBoundary = \"edgeOnly\"") != std::string::npos);
  CHECK(array_length(base, "point3f[] points") == b.n_vertices());
  CHECK(array_length(base, "int[] faceVertexCounts") == b.n_faces());
  CHECK(numbers(base, "int[] faceVertexCounts") == std::vector<double>(b.n_faces(), 4.0));
  CHECK(array_length(base, "int[] faceVertexIndices") == static_cast<long>(b.face_vertices.size()));
  CHECK(array_length(base, "int[] creaseIndices") == static_cast<long>(2 * b.sharp_edges.size()));
  CHECK(numbers(base, "int[] creaseLengths") == std::vector<double>(b.sharp_edges.size(), 2.0));
  CHECK(numbers(base, "float[] creaseSharpnesses") == std::vector<double>(b.sharp_edges.size(), 10.0));
  CHECK(numbers(base, "int[] cornerIndices") == std::vector<double>(b.sharp_vertices.begin(), b.sharp_vertices.end()));
  CHECK(numbers(base, "float[] cornerSharpnesses") == std::vector<double>(b.sharp_vertices.size(), 10.0));
  CHECK(array_length(base, "int[] primvars:st:indices") == static_cast<long>(b.face_vertices.size()));
  CHECK(base.find("texCoord2f[] primvars:st = [") != std::string::npos);
  // Points are Y-up in input units (metersPerUnit carries the scale).
  const auto pts = numbers(base, "point3f[] points");
  REQUIRE(pts.size() == 3 * static_cast<std::size_t>(b.n_vertices()));
  for (int v = 0; v < b.n_vertices(); ++v) {
    const Vec3 e = to_y_up(b.positions[v], UpAxis::z);
    for (int c = 0; c < 3; ++c) CHECK(pts[3 * v + c] == Approx(e[c]).margin(1e-6));
  }
  // st of the base = (u, 1 - v) of level 0's UVs at the matching corners.
  const auto st = numbers(base, "texCoord2f[] primvars:st");
  const auto st_idx = numbers(base, "int[] primvars:st:indices");
  const auto fv_uv = face_varying_uvs(b, content.levels[0]);
  for (std::size_t i = 0; i < st_idx.size(); ++i) {
    const auto j = static_cast<std::size_t>(st_idx[i]);
    REQUIRE(2 * j + 1 < st.size());
    CHECK(st[2 * j] == Approx(fv_uv[i].x()));
    CHECK(st[2 * j + 1] == Approx(1.0 - fv_uv[i].y()));
  }

  // One variant per level, each a polygonal mesh with its own material.
  CHECK(count_of(variants, "\" {") == static_cast<std::size_t>(L));
  for (int k = 0; k < L; ++k) {
    const std::string name = "\"LOD" + std::to_string(L - 1 - k) + "\" {";
    const std::size_t at = variants.find(name);
    REQUIRE(at != std::string::npos);
    const std::string v = qptest::usda_block(variants, at);
    const LevelMesh& lm = content.levels[k];
    const int n_points = *std::max_element(lm.vertex_source.begin(), lm.vertex_source.end()) + 1;
    CHECK(array_length(v, "point3f[] points") == n_points);
    CHECK(array_length(v, "int[] faceVertexCounts") == static_cast<long>(lm.n_triangles()));
    const auto fvi = numbers(v, "int[] faceVertexIndices");
    CHECK(fvi.size() == lm.indices.size());
    for (double i : fvi) CHECK((i >= 0 && i < n_points));
    CHECK(array_length(v, "texCoord2f[] primvars:st") == static_cast<long>(lm.n_vertices()));
    CHECK(array_length(v, "int[] primvars:st:indices") == static_cast<long>(lm.indices.size()));
    CHECK(v.find("interpolation = \"faceVarying\"") != std::string::npos);
    CHECK((array_length(v, "normal3f[] normals") == n_points ||
           array_length(v, "normal3f[] primvars:normals") == static_cast<long>(lm.n_vertices())));
    CHECK(v.find("uniform token subdivisionScheme = \"none\"") != std::string::npos);
    CHECK(v.find("rel material:binding = </root/materials/LOD" + std::to_string(L - 1 - k) + ">") != std::string::npos);
    CHECK(array_length(v, "int[] creaseIndices") == 0);
    CHECK(array_length(v, "int[] cornerIndices") == 0);
  }

  // Materials: UsdPreviewSurface + UsdUVTexture + UsdPrimvarReader_float2.
  const std::size_t mats_at = root.find("def Scope \"materials\"");
  REQUIRE(mats_at != std::string::npos);
  const std::string mats = qptest::usda_block(root, mats_at);
  for (int k = 0; k < L; ++k) {
    const std::size_t at = mats.find("def Material \"LOD" + std::to_string(L - 1 - k) + "\"");
    REQUIRE(at != std::string::npos);
    const std::string m = qptest::usda_block(mats, at);
    CHECK(count_of(m, "info:id = \"UsdPreviewSurface\"") == 1);
    CHECK(count_of(m, "info:id = \"UsdUVTexture\"") == 2);
    CHECK(count_of(m, "info:id = \"UsdPrimvarReader_float2\"") == 1);
    CHECK(m.find("asset inputs:file = @./textures/atlas_color.png@") != std::string::npos);
    const std::size_t nt = m.find("def Shader \"normal_texture\"");
    REQUIRE(nt != std::string::npos);
    const std::string normal = qptest::usda_block(m, nt);
    CHECK(normal.find("@./textures/atlas_normal_LOD" + std::to_string(L - 1 - k) + ".png@") != std::string::npos);
    CHECK(normal.find("float4 inputs:scale = (2, 2, 2, 1)") != std::string::npos);
    CHECK(normal.find("float4 inputs:bias = (-1, -1, -1, 0)") != std::string::npos);
    CHECK(normal.find("token inputs:sourceColorSpace = \"raw\"") != std::string::npos);
    const std::string color = qptest::usda_block(m, m.find("def Shader \"color_texture\""));
    CHECK(color.find("token inputs:sourceColorSpace = \"sRGB\"") != std::string::npos);
    CHECK(m.find("normal3f inputs:normal.connect = </root/materials/LOD" + std::to_string(L - 1 - k) +
                 "/normal_texture.outputs:rgb>") != std::string::npos);
    CHECK(m.find("float inputs:roughness = 0.75") != std::string::npos);
  }
  CHECK(mats.find("def Material \"base\"") != std::string::npos);
  // Every relationship / connection target names a prim that exists.
  const std::regex target("<(/root/[A-Za-z0-9_/]+)(\\.[A-Za-z0-9_:]+)?>");
  for (auto it = std::sregex_iterator(layer.begin(), layer.end(), target); it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[1];
    const std::string leaf = path.substr(path.rfind('/') + 1);
    CHECK(layer.find("\"" + leaf + "\"") != std::string::npos);
  }
}

// three.js's USDLoader unzips the package and parses its layers. It resolves asset-path references
// to files in the package but not internal ones, and composes no variant set of a prim's own (only
// variants on ancestors): in asset.usdz it reads the base domain through /root's reference to
// base_domain.usda (merged into /root, triangulated and de-indexed: 2 triangles per quad, 3 positions
// per triangle) and /root/mesh without points; in asset.usda (internal reference) only the latter.
TEST_CASE("three.js USDLoader reads the base domain from asset.usdz, nothing composed from asset.usda", "[usd]") {
  const AssetContent content = qptest::make_test_asset({});
  const fs::path dir = qptest::temp_dir("usd_three");
  UsdOptions options;
  options.write_usda = true;
  write_usd_assets(content, dir, options);
  std::istringstream lines(qptest::run_node_script(
      "read_usd.mjs", (dir / "asset.usdz").string() + " " + (dir / "asset.usda").string()));
  int files = 0;
  const std::size_t quads = static_cast<std::size_t>(content.base.n_faces());
  REQUIRE(quads > 0);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    ++files;
    const Json r = Json::parse(line);
    INFO(r.dump(1));
    const bool usdz = r["file"].get<std::string>().find(".usdz") != std::string::npos;
    REQUIRE(r["meshes"].size() == (usdz ? 2u : 1u));
    const Json& m = r["meshes"][usdz ? 1 : 0];
    CHECK(m["name"] == "mesh");
    CHECK(m["positions"].get<std::size_t>() == 0);
    if (usdz) {
      const Json& b = r["meshes"][0];
      CHECK(b["name"] == "root");
      CHECK(b["triangles"].get<std::size_t>() == 2 * quads);
      CHECK(b["positions"].get<std::size_t>() == 6 * quads);
    }
  }
  CHECK(files == 2);
}

TEST_CASE("USD: a content origin becomes /root's translate, in Y-up input units", "[usd]") {
  qptest::TestAssetOptions o;
  o.levels = 2;
  o.up_axis = UpAxis::z;
  AssetContent content = qptest::make_test_asset(o);
  const std::string at_zero = make_usda(content);
  CHECK(at_zero.find("xformOp") == std::string::npos);
  content.origin = Vec3(250000, 4000000.25, 120);
  for (const std::string& layer : {make_usda(content), make_usdz_root_layer(content)}) {
    const auto root = layer.find("def Xform \"root\"");
    const auto at = layer.find("double3 xformOp:translate = (250000, 120, -4000000.25)");
    CHECK(at != std::string::npos);
    CHECK(at > root);
    CHECK(at < layer.find("def Mesh \"mesh\"", root));
    CHECK(layer.find("uniform token[] xformOpOrder = [\"xformOp:translate\"]") != std::string::npos);
  }
  CHECK(make_usdz_base_layer(content).find("xformOp") == std::string::npos); // referenced under /root
}

TEST_CASE("USD output bytes are deterministic, bad content is rejected", "[usd]") {
  AssetContent content = qptest::make_test_asset({});
  CHECK(make_usdz(content) == make_usdz(content));
  content.unit_scale = 0.0;
  CHECK_THROWS_AS(make_usda(content), std::invalid_argument);
  content = qptest::make_test_asset({});
  content.base_uvs.assign(3, Vec2f::Zero());
  CHECK_THROWS_AS(make_usda(content), std::invalid_argument);
}

TEST_CASE("USD layer: long arrays (formatted in parallel chunks) read back in order, points exactly", "[usd]") {
  // Level 7 of the test asset: 98,306 welded points and 196,608 triangles, so points, indices and st
  // are formatted in chunks (more than 32,768 items); Z-up so that the points are converted.
  qptest::TestAssetOptions o;
  o.levels = 8;
  o.up_axis = UpAxis::z;
  const AssetContent content = qptest::make_test_asset(o);
  const std::string layer = make_usda(content);
  const LevelMesh& lm = content.levels.back();
  const std::string name = "\"LOD0\" {";
  const std::size_t at = layer.find(name);
  REQUIRE(at != std::string::npos);
  const std::string v = qptest::usda_block(layer, at);
  const int n_points = *std::max_element(lm.vertex_source.begin(), lm.vertex_source.end()) + 1;
  REQUIRE(n_points > 3 * 16384);
  std::vector<Vec3f> expected(n_points, Vec3f::Zero());
  for (std::size_t i = 0; i < lm.n_vertices(); ++i) expected[lm.vertex_source[i]] = to_y_up(lm.positions[i], UpAxis::z);
  const auto pts = numbers(v, "point3f[] points");
  REQUIRE(pts.size() == 3 * static_cast<std::size_t>(n_points));
  long wrong = 0;
  for (int p = 0; p < n_points; ++p)
    for (int c = 0; c < 3; ++c) wrong += static_cast<float>(pts[3 * p + c]) != expected[p][c];
  CHECK(wrong == 0); // shortest round-trip text: every float exactly
  const auto fvi = numbers(v, "int[] faceVertexIndices");
  REQUIRE(fvi.size() == lm.indices.size());
  wrong = 0;
  for (std::size_t c = 0; c < fvi.size(); ++c) wrong += fvi[c] != lm.vertex_source[lm.indices[c]];
  CHECK(wrong == 0);
  const auto st = numbers(v, "texCoord2f[] primvars:st");
  const auto st_idx = numbers(v, "int[] primvars:st:indices");
  REQUIRE(st_idx.size() == lm.indices.size());
  wrong = 0;
  for (std::size_t c = 0; c < st_idx.size(); ++c) {
    const auto j = static_cast<std::size_t>(st_idx[c]);
    const Vec2f uv = lm.uvs[lm.indices[c]];
    // st to 6 significant digits: within 10^-6 (0.002 texel of a 2048 atlas)
    wrong += 2 * j + 1 >= st.size() || std::abs(st[2 * j] - uv.x()) > 1e-6 || std::abs(st[2 * j + 1] - (1.0 - uv.y())) > 1e-6;
  }
  CHECK(wrong == 0);
  CHECK(array_length(v, "int[] faceVertexCounts") == static_cast<long>(lm.n_triangles()));
}
