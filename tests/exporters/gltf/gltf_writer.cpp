// Tests of the glTF writer: Khronos validator on every output, the MSFT_lod chain read back with
// tinygltf, external textures of asset.gltf, meshopt-compressed buffers decoded and compared with
// the uncompressed asset, determinism, bad input.
#include "quadparam/export/gltf_writer.h"
#include "quadparam/mesh/image_io.h"
#include "quadparam/mesh/load.h"

#include "asset_fixture.h"
#include "test_common.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#ifdef QUADPARAM_HAS_MESHOPT
#include <meshoptimizer.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

using namespace quadparam;
using Json = nlohmann::json;

namespace {

namespace fs = std::filesystem;

// Validator result lines, one JSON object per file.
std::vector<Json> validate(const std::vector<fs::path>& files) {
  std::string args;
  for (const auto& f : files) args.append(1, ' ').append(f.string());
  std::istringstream lines(qptest::run_node_script("validate_gltf.mjs", args));
  std::vector<Json> reports;
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) reports.push_back(Json::parse(line));
  REQUIRE(reports.size() == files.size());
  return reports;
}

void require_clean(const std::vector<Json>& reports) {
  for (const Json& r : reports) {
    INFO(r.dump(1));
    CHECK(r["errors"].get<int>() == 0);
    CHECK(r["warnings"].get<int>() == 0);
  }
}

tinygltf::Model load_glb(const std::vector<std::uint8_t>& glb) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
        return true; // images are compared as bytes, not decoded
      },
      nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), static_cast<unsigned>(glb.size()));
  INFO(err << warn);
  REQUIRE(ok);
  return model;
}

// Float values of an accessor (float components only).
std::vector<float> read_floats(const tinygltf::Model& m, int accessor_index) {
  const auto& a = m.accessors[accessor_index];
  REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
  const auto& v = m.bufferViews[a.bufferView];
  const int comps = tinygltf::GetNumComponentsInType(a.type);
  std::vector<float> out(a.count * comps);
  std::memcpy(out.data(), m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset, out.size() * 4);
  return out;
}

std::vector<std::uint32_t> read_indices(const tinygltf::Model& m, int accessor_index) {
  const auto& a = m.accessors[accessor_index];
  const auto& v = m.bufferViews[a.bufferView];
  const std::uint8_t* p = m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset;
  std::vector<std::uint32_t> out(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t s;
      std::memcpy(&s, p + 2 * i, 2);
      out[i] = s;
    } else {
      REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
      std::memcpy(&out[i], p + 4 * i, 4);
    }
  }
  return out;
}

std::vector<std::uint8_t> image_bytes(const tinygltf::Model& m, int image_index) {
  const auto& img = m.images[image_index];
  REQUIRE(img.bufferView >= 0);
  const auto& v = m.bufferViews[img.bufferView];
  const auto* p = m.buffers[v.buffer].data.data() + v.byteOffset;
  return std::vector<std::uint8_t>(p, p + v.byteLength);
}

Vec3f expected_position(const AssetContent& c, int level, std::size_t i) {
  return to_y_up(c.levels[level].positions[i], c.up_axis) * static_cast<float>(c.unit_scale);
}

} // namespace

TEST_CASE("glTF writer writes the DESIGN.md files and the validator reports no errors or warnings", "[gltf]") {
  for (const bool compress : {false, true}) {
    if (compress && !gltf_compression_available()) continue;
    DYNAMIC_SECTION("compress " << compress) {
      qptest::TestAssetOptions o;
      o.levels = 3;
      o.up_axis = UpAxis::z;
      o.unit_scale = 0.001;
      o.jpeg_color = compress; // both colour formats
      const AssetContent content = qptest::make_test_asset(o);
      const fs::path dir = qptest::temp_dir("gltf_files");
      GltfOptions options;
      options.write_gltf = true;
      options.compress = compress;
      const AssetFiles written = write_gltf_assets(content, dir, options);
      const std::string color = compress ? "atlas_color.jpg" : "atlas_color.png";
      // lod/LOD{i}.glb in content order (coarsest first); normal maps named by LOD index too.
      const std::vector<std::string> expected = {"asset.glb", "lod/LOD2.glb", "lod/LOD1.glb", "lod/LOD0.glb",
                                                 "asset.bin", "asset.gltf", color, "atlas_normal_LOD2.png",
                                                 "atlas_normal_LOD1.png", "atlas_normal_LOD0.png"};
      CHECK(written.files == expected);
      std::vector<fs::path> to_validate;
      for (const auto& f : written.files) {
        REQUIRE(fs::exists(dir / f));
        if (f.ends_with(".glb") || f.ends_with(".gltf")) to_validate.push_back(dir / f);
      }
      REQUIRE(to_validate.size() == 5);
      const auto reports = validate(to_validate);
      require_clean(reports);
      for (const Json& r : reports) {
        // MSFT_lod / EXT_meshopt_compression are only noted as unsupported (infos), never errors.
        for (const auto& m : r["messages"]) CHECK(m.get<std::string>().rfind("error", 0) != 0);
      }
    }
  }
}

TEST_CASE("asset.glb: finest node in the scene, coarser levels through MSFT_lod", "[gltf]") {
  qptest::TestAssetOptions o;
  o.levels = 4;
  o.up_axis = UpAxis::z;
  o.unit_scale = 0.01;
  const AssetContent content = qptest::make_test_asset(o);
  const int L = o.levels;
  const auto glb = make_glb(content);
  const tinygltf::Model m = load_glb(glb);

  // Extensions: MSFT_lod used, not required.
  CHECK(std::count(m.extensionsUsed.begin(), m.extensionsUsed.end(), "MSFT_lod") == 1);
  CHECK(m.extensionsRequired.empty());
  REQUIRE(m.scenes.size() == 1);
  REQUIRE(m.scenes[0].nodes.size() == 1);
  const tinygltf::Node& root = m.nodes[m.scenes[0].nodes[0]];
  REQUIRE(root.mesh >= 0);
  CHECK(root.name == "model_LOD0");
  CHECK(m.meshes[root.mesh].name == "model_LOD0");
  REQUIRE(root.extensions.count("MSFT_lod") == 1);
  const tinygltf::Value& ids = root.extensions.at("MSFT_lod").Get("ids");
  REQUIRE(ids.IsArray());
  REQUIRE(ids.ArrayLen() == static_cast<std::size_t>(L - 1));
  std::set<int> lod_nodes;
  for (std::size_t i = 0; i < ids.ArrayLen(); ++i) {
    const int node = ids.Get(static_cast<int>(i)).GetNumberAsInt();
    REQUIRE(node >= 0);
    REQUIRE(node < static_cast<int>(m.nodes.size()));
    CHECK(node != m.scenes[0].nodes[0]);
    lod_nodes.insert(node);
    // finest -> coarsest: ids[i] is LOD i + 1
    CHECK(m.nodes[node].mesh >= 0);
    CHECK(m.meshes[m.nodes[node].mesh].name == "model_LOD" + std::to_string(i + 1));
    CHECK(m.nodes[node].extensions.empty());
  }
  CHECK(lod_nodes.size() == static_cast<std::size_t>(L - 1));
  // Screen coverage: one decreasing value per LOD.
  REQUIRE(root.extras.Has("MSFT_screencoverage"));
  const tinygltf::Value& cov = root.extras.Get("MSFT_screencoverage");
  REQUIRE(cov.ArrayLen() == static_cast<std::size_t>(L));
  for (int i = 1; i < L; ++i) CHECK(cov.Get(i).GetNumberAsDouble() < cov.Get(i - 1).GetNumberAsDouble());
  // ... following the triangle counts: LOD i down to triangles(LOD i+1) / triangles(LOD0), the last 0.
  const double finest = static_cast<double>(content.levels[L - 1].n_triangles());
  for (int i = 0; i + 1 < L; ++i)
    CHECK(cov.Get(i).GetNumberAsDouble() ==
          Approx(std::min(0.5, static_cast<double>(content.levels[L - 2 - i].n_triangles()) / finest)));
  CHECK(cov.Get(L - 1).GetNumberAsDouble() == 0.0);

  // One mesh per level with the level's geometry, converted to Y-up metres.
  REQUIRE(m.meshes.size() == static_cast<std::size_t>(L));
  REQUIRE(m.materials.size() == static_cast<std::size_t>(L));
  for (int k = 0; k < L; ++k) {
    const auto mesh_it = std::find_if(m.meshes.begin(), m.meshes.end(),
                                      [&](const tinygltf::Mesh& x) { return x.name == "model_LOD" + std::to_string(L - 1 - k); });
    REQUIRE(mesh_it != m.meshes.end());
    REQUIRE(mesh_it->primitives.size() == 1);
    // extras: the LOD index and where the LOD came from
    REQUIRE(mesh_it->extras.Has("lod"));
    CHECK(mesh_it->extras.Get("lod").GetNumberAsInt() == L - 1 - k);
    CHECK(mesh_it->extras.Get("hierarchy_level").GetNumberAsInt() == content.levels[k].level);
    CHECK(mesh_it->extras.Get("geometry").Get<std::string>() == content.levels[k].geometry);
    CHECK(mesh_it->extras.Get("triangles").GetNumberAsInt() == static_cast<int>(content.levels[k].n_triangles()));
    const tinygltf::Primitive& p = mesh_it->primitives[0];
    for (const char* a : {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"}) REQUIRE(p.attributes.count(a) == 1);
    const LevelMesh& lm = content.levels[k];
    const auto pos = read_floats(m, p.attributes.at("POSITION"));
    REQUIRE(pos.size() == 3 * lm.n_vertices());
    for (std::size_t i = 0; i < lm.n_vertices(); i += 7) {
      const Vec3f e = expected_position(content, k, i);
      for (int c = 0; c < 3; ++c) CHECK(pos[3 * i + c] == Approx(e[c]).margin(1e-7));
    }
    const auto& pa = m.accessors[p.attributes.at("POSITION")];
    REQUIRE(pa.minValues.size() == 3);
    REQUIRE(pa.maxValues.size() == 3);
    const auto uv = read_floats(m, p.attributes.at("TEXCOORD_0"));
    for (std::size_t i = 0; i < lm.n_vertices(); ++i) {
      CHECK(uv[2 * i] == lm.uvs[i].x());
      CHECK(uv[2 * i + 1] == lm.uvs[i].y());
    }
    const auto tan = read_floats(m, p.attributes.at("TANGENT"));
    for (std::size_t i = 0; i < lm.n_vertices(); ++i) CHECK(std::abs(tan[4 * i + 3]) == 1.0f);
    CHECK(read_indices(m, p.indices) == lm.indices);
    // Material: shared colour texture, level k's normal map, metallic 0, roughness from content.
    const tinygltf::Material& mat = m.materials[p.material];
    CHECK(mat.name == "model_LOD" + std::to_string(L - 1 - k));
    CHECK(mat.pbrMetallicRoughness.metallicFactor == 0.0);
    CHECK(mat.pbrMetallicRoughness.roughnessFactor == Approx(content.roughness));
    const int color_tex = mat.pbrMetallicRoughness.baseColorTexture.index;
    REQUIRE(color_tex >= 0);
    CHECK(m.images[m.textures[color_tex].source].name == "atlas_color");
    CHECK(image_bytes(m, m.textures[color_tex].source) == content.color.bytes);
    REQUIRE(mat.normalTexture.index >= 0);
    const int normal_image = m.textures[mat.normalTexture.index].source;
    CHECK(m.images[normal_image].name == "atlas_normal_LOD" + std::to_string(L - 1 - k));
    CHECK(image_bytes(m, normal_image) == content.normal_maps[k].bytes);
  }
  // The colour image is stored once.
  int color_images = 0;
  for (const auto& img : m.images) color_images += img.name == "atlas_color";
  CHECK(color_images == 1);
  CHECK(m.images.size() == static_cast<std::size_t>(L + 1));
}

TEST_CASE("lod/LOD{i}.glb are standalone single-LOD assets", "[gltf]") {
  const AssetContent content = qptest::make_test_asset({});
  for (int k = 0; k < 3; ++k) {
    const tinygltf::Model m = load_glb(make_glb(content, {k, false}));
    REQUIRE(m.meshes.size() == 1);
    CHECK(m.meshes[0].name == "model_LOD" + std::to_string(2 - k));
    REQUIRE(m.nodes.size() == 1);
    CHECK(m.nodes[0].extensions.empty());
    CHECK(m.extensionsUsed.empty());
    REQUIRE(m.images.size() == 2);
    CHECK(m.accessors[m.meshes[0].primitives[0].attributes.at("POSITION")].count == content.levels[k].n_vertices());
    CHECK(image_bytes(m, 1) == content.normal_maps[k].bytes);
  }
}

TEST_CASE("asset.gltf references the texture files once and asset.bin holds the buffer", "[gltf]") {
  const AssetContent content = qptest::make_test_asset({});
  const fs::path dir = qptest::temp_dir("gltf_text");
  GltfOptions options;
  options.write_glb = false;
  options.write_lod_files = false;
  options.write_gltf = true;
  write_gltf_assets(content, dir, options);
  CHECK_FALSE(fs::exists(dir / "asset.glb"));
  const auto text = qptest::read_file_bytes(dir / "asset.gltf");
  const Json doc = Json::parse(text.begin(), text.end());
  REQUIRE(doc["buffers"].size() == 1);
  CHECK(doc["buffers"][0]["uri"] == "asset.bin");
  CHECK(doc["buffers"][0]["byteLength"].get<std::size_t>() == fs::file_size(dir / "asset.bin"));
  std::multiset<std::string> uris;
  for (const auto& img : doc["images"]) {
    REQUIRE(img.contains("uri"));
    CHECK_FALSE(img.contains("bufferView"));
    uris.insert(img["uri"].get<std::string>());
  }
  CHECK(uris == std::multiset<std::string>{"atlas_color.png", "atlas_normal_LOD0.png", "atlas_normal_LOD1.png",
                                           "atlas_normal_LOD2.png"});
  CHECK(qptest::read_file_bytes(dir / "atlas_color.png") == content.color.bytes);
  CHECK(qptest::read_file_bytes(dir / "atlas_normal_LOD1.png") == content.normal_maps[1].bytes);
  // No image bytes inside asset.bin: it only holds geometry.
  std::size_t geometry = 0;
  for (const auto& v : doc["bufferViews"]) geometry += v["byteLength"].get<std::size_t>();
  CHECK(fs::file_size(dir / "asset.bin") < geometry + 4 * doc["bufferViews"].size());
}

#ifdef QUADPARAM_HAS_MESHOPT
TEST_CASE("compressed asset: meshopt buffers decode to the uncompressed geometry", "[gltf]") {
  qptest::TestAssetOptions o;
  o.levels = 4;
  o.up_axis = UpAxis::z;
  o.unit_scale = 0.5;
  const AssetContent content = qptest::make_test_asset(o);
  const auto plain_glb = make_glb(content);
  const auto packed_glb = make_glb(content, {-1, true});
  CHECK(packed_glb.size() < plain_glb.size());
  const tinygltf::Model plain = load_glb(plain_glb);
  const qptest::GlbChunks chunks = qptest::split_glb(packed_glb);
  const Json doc = Json::parse(chunks.json);

  // Extension declarations (EXT_meshopt_compression spec "Fallback buffers"; KHR_mesh_quantization).
  std::set<std::string> used(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end());
  std::set<std::string> required(doc["extensionsRequired"].begin(), doc["extensionsRequired"].end());
  CHECK(used == std::set<std::string>{"EXT_meshopt_compression", "KHR_mesh_quantization", "MSFT_lod"});
  CHECK(required == std::set<std::string>{"EXT_meshopt_compression", "KHR_mesh_quantization"});
  REQUIRE(doc["buffers"].size() == 2);
  CHECK_FALSE(doc["buffers"][0].contains("uri"));
  CHECK(doc["buffers"][0]["byteLength"].get<std::size_t>() <= chunks.bin.size());
  const Json& fallback = doc["buffers"][1];
  CHECK_FALSE(fallback.contains("uri"));
  CHECK(fallback["extensions"]["EXT_meshopt_compression"]["fallback"] == true);
  const std::size_t fallback_length = fallback["byteLength"].get<std::size_t>();

  // Decode every compressed view.
  std::vector<std::vector<std::uint8_t>> decoded(doc["bufferViews"].size());
  int compressed_views = 0;
  for (std::size_t i = 0; i < doc["bufferViews"].size(); ++i) {
    const Json& v = doc["bufferViews"][i];
    if (!v.contains("extensions")) {
      CHECK(v["buffer"] == 0); // images stay plain in the GLB chunk
      continue;
    }
    ++compressed_views;
    CHECK(v["buffer"] == 1);
    CHECK(v["byteOffset"].get<std::size_t>() + v["byteLength"].get<std::size_t>() <= fallback_length);
    const Json& e = v["extensions"]["EXT_meshopt_compression"];
    CHECK(e["buffer"] == 0);
    const std::size_t count = e["count"], stride = e["byteStride"], offset = e["byteOffset"], length = e["byteLength"];
    CHECK(v["byteLength"].get<std::size_t>() == count * stride);
    REQUIRE(offset + length <= chunks.bin.size());
    decoded[i].resize(count * stride);
    int rc = -1;
    if (e["mode"] == "ATTRIBUTES") {
      CHECK(stride % 4 == 0);
      CHECK(v["byteStride"].get<std::size_t>() == stride);
      rc = meshopt_decodeVertexBuffer(decoded[i].data(), count, stride, chunks.bin.data() + offset, length);
    } else {
      CHECK(e["mode"] == "TRIANGLES");
      CHECK(count % 3 == 0);
      CHECK_FALSE(v.contains("byteStride"));
      rc = meshopt_decodeIndexBuffer(decoded[i].data(), count, stride, chunks.bin.data() + offset, length);
    }
    REQUIRE(rc == 0);
  }
  CHECK(compressed_views == 5 * o.levels);

  // Node transform dequantizes positions; all nodes share it.
  const Json& node0 = doc["nodes"][0];
  REQUIRE(node0.contains("translation"));
  REQUIRE(node0.contains("scale"));
  for (const auto& n : doc["nodes"]) {
    CHECK(n["translation"] == node0["translation"]);
    CHECK(n["scale"] == node0["scale"]);
  }
  const double step = node0["scale"][0];
  const Json& lod = node0["extensions"]["MSFT_lod"]["ids"];
  CHECK(lod.size() == static_cast<std::size_t>(o.levels - 1));

  auto component = [&](const Json& accessor, std::size_t i, int c) -> double {
    const auto& data = decoded[accessor["bufferView"].get<std::size_t>()];
    const std::size_t stride = doc["bufferViews"][accessor["bufferView"].get<std::size_t>()]["byteStride"];
    const int type = accessor["componentType"];
    const std::uint8_t* p = data.data() + i * stride;
    if (type == 5123) {
      std::uint16_t s;
      std::memcpy(&s, p + 2 * c, 2);
      return accessor.value("normalized", false) ? s / 65535.0 : double(s);
    }
    REQUIRE(type == 5122);
    std::int16_t s;
    std::memcpy(&s, p + 2 * c, 2);
    return std::max(s / 32767.0, -1.0);
  };

  for (std::size_t mi = 0; mi < doc["meshes"].size(); ++mi) {
    const Json& mesh = doc["meshes"][mi];
    const std::string name = mesh["name"];
    const auto pm = std::find_if(plain.meshes.begin(), plain.meshes.end(),
                                 [&](const tinygltf::Mesh& x) { return x.name == name; });
    REQUIRE(pm != plain.meshes.end());
    const Json& prim = mesh["primitives"][0];
    const auto& pprim = pm->primitives[0];
    const Json& pos_acc = doc["accessors"][prim["attributes"]["POSITION"].get<std::size_t>()];
    const std::size_t n = pos_acc["count"];
    const auto ppos = read_floats(plain, pprim.attributes.at("POSITION"));
    const auto pnrm = read_floats(plain, pprim.attributes.at("NORMAL"));
    const auto ptan = read_floats(plain, pprim.attributes.at("TANGENT"));
    const auto puv = read_floats(plain, pprim.attributes.at("TEXCOORD_0"));
    REQUIRE(ppos.size() == 3 * n);
    const Json& nrm_acc = doc["accessors"][prim["attributes"]["NORMAL"].get<std::size_t>()];
    const Json& tan_acc = doc["accessors"][prim["attributes"]["TANGENT"].get<std::size_t>()];
    const Json& uv_acc = doc["accessors"][prim["attributes"]["TEXCOORD_0"].get<std::size_t>()];
    double max_pos = 0, max_nrm = 0, max_uv = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double p = node0["translation"][c].get<double>() + step * component(pos_acc, i, c);
        max_pos = std::max(max_pos, std::abs(p - ppos[3 * i + c]));
        max_nrm = std::max(max_nrm, std::abs(component(nrm_acc, i, c) - pnrm[3 * i + c]));
      }
      for (int c = 0; c < 4; ++c) max_nrm = std::max(max_nrm, std::abs(component(tan_acc, i, c) - ptan[4 * i + c]));
      for (int c = 0; c < 2; ++c) max_uv = std::max(max_uv, std::abs(component(uv_acc, i, c) - puv[2 * i + c]));
    }
    CHECK(max_pos <= 0.51 * step + 1e-7);
    CHECK(max_nrm <= 0.6 / 32767.0);
    CHECK(max_uv <= 0.6 / 65535.0);
    // Indices decode to the same triangles.
    const Json& idx_acc = doc["accessors"][prim["indices"].get<std::size_t>()];
    const auto& idata = decoded[idx_acc["bufferView"].get<std::size_t>()];
    const auto pidx = read_indices(plain, pprim.indices);
    REQUIRE(idx_acc["count"].get<std::size_t>() == pidx.size());
    std::vector<std::uint32_t> didx(pidx.size());
    for (std::size_t i = 0; i < pidx.size(); ++i) {
      if (idx_acc["componentType"] == 5123) {
        std::uint16_t s;
        std::memcpy(&s, idata.data() + 2 * i, 2);
        didx[i] = s;
      } else {
        std::memcpy(&didx[i], idata.data() + 4 * i, 4);
      }
    }
    // The triangle codec keeps the triangle order and winding but may rotate a triangle's corners.
    for (std::size_t t = 0; t < pidx.size(); t += 3) {
      bool same = false;
      for (int r = 0; r < 3; ++r)
        same = same || (didx[t] == pidx[t + r] && didx[t + 1] == pidx[t + (r + 1) % 3] &&
                        didx[t + 2] == pidx[t + (r + 2) % 3]);
      REQUIRE(same);
    }
  }
}

// A GLB from its JSON and binary chunks (both padded to 4 bytes).
std::vector<std::uint8_t> glb_from(std::string json, std::vector<std::uint8_t> bin) {
  while (json.size() % 4) json.push_back(' ');
  while (bin.size() % 4) bin.push_back(0);
  std::vector<std::uint8_t> out;
  auto u32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i))); };
  u32(0x46546C67);
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  u32(static_cast<std::uint32_t>(json.size()));
  u32(0x4E4F534A);
  out.insert(out.end(), json.begin(), json.end());
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942);
  out.insert(out.end(), bin.begin(), bin.end());
  return out;
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST_CASE("the reader decodes meshopt-compressed GLBs to the uncompressed geometry and refuses broken ones", "[gltf]") {
  qptest::TestAssetOptions o;
  o.levels = 2;
  const AssetContent content = qptest::make_test_asset(o);
  const fs::path dir = qptest::temp_dir("meshopt-read");
  write_bytes(dir / "plain.glb", make_glb(content));
  const auto packed = make_glb(content, {-1, true});
  write_bytes(dir / "packed.glb", packed);
  const LoadResult a = load_mesh((dir / "plain.glb").string());
  const LoadResult b = load_mesh((dir / "packed.glb").string());
  REQUIRE(a.mesh.positions.size() == b.mesh.positions.size());
  REQUIRE(a.mesh.triangles.size() == b.mesh.triangles.size());
  const auto box = bounding_box(a.mesh.positions);
  const double diagonal = (box[1] - box[0]).norm();
  // every triangle of the compressed file has one of the plain file's at the same place (the
  // encoder reorders vertices)
  auto centroid = [](const TriangleMesh& m, std::size_t t) {
    return Vec3((m.positions[m.triangles[t][0]] + m.positions[m.triangles[t][1]] + m.positions[m.triangles[t][2]]) / 3);
  };
  double worst = 0;
  for (std::size_t t = 0; t < b.mesh.triangles.size(); ++t) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t u = 0; u < a.mesh.triangles.size(); ++u)
      nearest = std::min(nearest, (centroid(b.mesh, t) - centroid(a.mesh, u)).norm());
    worst = std::max(worst, nearest);
  }
  CHECK(worst <= 2e-5 * diagonal); // 16-bit quantization: steps of 1/65535 of the extent
  CHECK(b.mesh.has_uvs());

  // Broken files: a clear InputError, no crash and no large allocation.
  const qptest::GlbChunks chunks = qptest::split_glb(packed);
  const Json doc = Json::parse(chunks.json);
  // the view of the finest level's positions (the scene's node)
  const int node = doc["scenes"][0]["nodes"][0].get<int>();
  const int mesh = doc["nodes"][node]["mesh"].get<int>();
  const int position = doc["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"].get<int>();
  const int view = doc["accessors"][position]["bufferView"].get<int>();
  REQUIRE(doc["bufferViews"][view].contains("extensions"));
  auto refused = [&](const Json& d, const std::vector<std::uint8_t>& bin, const std::string& expect) {
    write_bytes(dir / "bad.glb", glb_from(d.dump(), bin));
    try {
      load_mesh((dir / "bad.glb").string());
      FAIL("accepted: " << expect);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(expect) != std::string::npos);
    }
  };
  Json huge = doc;
  Json& ext = huge["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  const long long count = ext["count"].get<long long>() * 1000;
  ext["count"] = count;
  huge["bufferViews"][view]["byteLength"] = count * ext["byteStride"].get<long long>();
  refused(huge, chunks.bin, "more than the codecs give");
  Json mode = doc;
  mode["bufferViews"][view]["extensions"]["EXT_meshopt_compression"]["mode"] = "SPLINES";
  refused(mode, chunks.bin, "unknown mode");
  std::vector<std::uint8_t> garbled = chunks.bin;
  const Json& e0 = doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  const std::size_t at = e0.value("byteOffset", 0);
  for (std::size_t i = at; i < at + e0["byteLength"].get<std::size_t>(); ++i) garbled[i] = 0xFF;
  refused(doc, garbled, "do not decode");
  fs::remove_all(dir);
}

#endif

TEST_CASE("a content origin becomes every node's translation, in Y-up metres", "[gltf]") {
  qptest::TestAssetOptions o;
  o.levels = 3;
  o.up_axis = UpAxis::z;
  o.unit_scale = 0.01;
  AssetContent content = qptest::make_test_asset(o);
  const tinygltf::Model at_zero = load_glb(make_glb(content));
  for (const tinygltf::Node& n : at_zero.nodes) CHECK(n.translation.empty());
  content.origin = Vec3(300000, 5000000.5, -40); // input frame, Z-up, centimetres
  const Vec3 expected = Vec3(300000, -40, -5000000.5) * 0.01;
  const tinygltf::Model shifted = load_glb(make_glb(content));
  REQUIRE(shifted.nodes.size() == at_zero.nodes.size());
  for (const tinygltf::Node& n : shifted.nodes) {
    REQUIRE(n.translation.size() == 3);
    for (int c = 0; c < 3; ++c) CHECK(n.translation[c] == Approx(expected[c]).epsilon(1e-15));
  }
  // the vertex data stay as they were: the node puts them in place
  CHECK(shifted.buffers[0].data == at_zero.buffers[0].data);
  // compressed: the translation is the origin plus the quantization grid's own origin
  const qptest::GlbChunks plain = qptest::split_glb(make_glb(AssetContent(qptest::make_test_asset(o)), {-1, true}));
  const qptest::GlbChunks packed = qptest::split_glb(make_glb(content, {-1, true}));
  const Json a = Json::parse(plain.json), b = Json::parse(packed.json);
  for (std::size_t i = 0; i < a["nodes"].size(); ++i)
    for (int c = 0; c < 3; ++c)
      CHECK(b["nodes"][i]["translation"][c].get<double>() ==
            Approx(a["nodes"][i]["translation"][c].get<double>() + expected[c]).margin(1e-9));
  content.origin = Vec3(0, std::numeric_limits<double>::infinity(), 0);
  CHECK_THROWS_AS(make_glb(content), std::invalid_argument);
}

namespace {

//! A w x h RGBA8 pattern (opaque).
Image pattern_image(int w, int h, int seed) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &im.rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = static_cast<std::uint8_t>((x + y + seed) * 37);
      p[3] = 255;
    }
  return im;
}

//! The fixture with WebP glTF images (colour lossy, normal maps lossless).
AssetContent webp_asset() {
  AssetContent c = qptest::make_test_asset({});
  ImageWriteOptions lossless;
  lossless.webp_lossless = true;
  c.gltf_color = {encode_image(pattern_image(16, 16, 1), "webp"), "image/webp"};
  for (std::size_t k = 0; k < c.levels.size(); ++k)
    c.gltf_normal_maps.push_back({encode_image(pattern_image(8, 8, static_cast<int>(k)), "webp", lossless), "image/webp"});
  return c;
}

} // namespace

TEST_CASE("WebP textures through EXT_texture_webp: required alone, used with PNG / JPEG fallbacks", "[gltf]") {
  if (!webp_encoding_available()) {
    WARN("this build has no WebP encoder (libwebp-dev): EXT_texture_webp not tested");
    return;
  }
  const AssetContent content = webp_asset();
  for (const bool fallback : {false, true}) {
    DYNAMIC_SECTION("fallback " << fallback) {
      const fs::path dir = qptest::temp_dir("gltf_webp");
      GltfOptions options;
      options.write_gltf = true;
      options.texture_fallback = fallback;
      const AssetFiles written = write_gltf_assets(content, dir, options);
      // the PNG files (write_texture_files) and the WebP ones asset.gltf references beside it
      for (const char* f : {"atlas_color.png", "atlas_normal_LOD0.png", "atlas_color.webp", "atlas_normal_LOD0.webp",
                            "atlas_normal_LOD2.webp"})
        CHECK(std::find(written.files.begin(), written.files.end(), f) != written.files.end());
      CHECK(qptest::read_file_bytes(dir / "atlas_color.webp") == content.gltf_color.bytes);
      for (const char* f : {"asset.glb", "asset.gltf", "lod/LOD0.glb"}) {
        INFO(f);
        Json j;
        if (std::string(f).ends_with(".glb")) j = Json::parse(qptest::split_glb(qptest::read_file_bytes(dir / f)).json);
        else j = Json::parse(std::ifstream(dir / f));
        const auto& used = j["extensionsUsed"];
        CHECK(std::find(used.begin(), used.end(), "EXT_texture_webp") != used.end());
        const bool required = j.contains("extensionsRequired") &&
                              std::find(j["extensionsRequired"].begin(), j["extensionsRequired"].end(), "EXT_texture_webp") !=
                                  j["extensionsRequired"].end();
        CHECK(required == !fallback);
        for (const Json& t : j["textures"]) {
          REQUIRE(t.contains("extensions"));
          const int webp = t["extensions"]["EXT_texture_webp"]["source"].get<int>();
          const Json& image = j["images"][webp];
          if (image.contains("mimeType")) CHECK(image["mimeType"] == "image/webp");
          else CHECK(image["uri"].get<std::string>().ends_with(".webp"));
          CHECK(t.contains("source") == fallback);
          if (fallback) {
            const Json& core = j["images"][t["source"].get<int>()];
            if (core.contains("mimeType")) CHECK(core["mimeType"] == "image/png");
            else CHECK(core["uri"].get<std::string>().ends_with(".png"));
          }
        }
      }
      require_clean(validate({dir / "asset.glb", dir / "asset.gltf", dir / "lod" / "LOD0.glb", dir / "lod" / "LOD2.glb"}));
      // the glTF images are the WebP ones: asset.glb is smaller without the fallbacks
      const auto glb = make_glb(content, {-1, false, fallback});
      CHECK(glb == qptest::read_file_bytes(dir / "asset.glb"));
    }
  }
  CHECK(make_glb(content, {-1, false, false}).size() < make_glb(content, {-1, false, true}).size());
  // PNG primaries are still required for the files and USD; the glTF images must be WebP
  AssetContent bad = content;
  bad.gltf_color.mime_type = "image/png";
  CHECK_THROWS_AS(make_glb(bad), std::invalid_argument);
  bad = content;
  bad.gltf_normal_maps.pop_back();
  CHECK_THROWS_AS(make_glb(bad), std::invalid_argument);
  CHECK(normal_texture_name(1, "image/webp") == "atlas_normal_LOD1.webp");
  CHECK(color_texture_name("image/webp") == "atlas_color.webp");
  CHECK_THROWS_AS(normal_texture_name(1, "image/jpeg"), std::invalid_argument);
}

TEST_CASE("glTF output bytes are deterministic", "[gltf]") {
  const AssetContent content = qptest::make_test_asset({});
  CHECK(make_glb(content) == make_glb(content));
  CHECK(make_glb(content, {1, false}) == make_glb(content, {1, false}));
  if (gltf_compression_available()) CHECK(make_glb(content, {-1, true}) == make_glb(content, {-1, true}));
}

TEST_CASE("glTF writer rejects inconsistent content", "[gltf]") {
  AssetContent c = qptest::make_test_asset({});
  SECTION("missing normal map") {
    c.normal_maps.pop_back();
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
  SECTION("index out of range") {
    c.levels[1].indices[5] = static_cast<std::uint32_t>(c.levels[1].n_vertices());
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
  SECTION("bad MIME type") {
    c.color.mime_type = "image/webp";
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
  SECTION("no levels") {
    c.levels.clear();
    c.normal_maps.clear();
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
  SECTION("level out of range") { CHECK_THROWS_AS(make_glb(c, {7, false}), std::invalid_argument); }
  SECTION("empty model name") {
    c.name.clear();
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
  SECTION("negative hierarchy level") {
    c.levels[0].level = -1;
    CHECK_THROWS_AS(make_glb(c), std::invalid_argument);
  }
}

TEST_CASE("asset helpers: Z-up rotation, face-varying UVs of the base domain, texture names", "[gltf]") {
  // (x, y, z) of a Z-up input -> (x, z, -y): up (0,0,1) becomes +Y, a proper rotation.
  CHECK(to_y_up(Vec3(1, 2, 3), UpAxis::z) == Vec3(1, 3, -2));
  CHECK(to_y_up(Vec3(0, 0, 1), UpAxis::z) == Vec3(0, 1, 0));
  CHECK(to_y_up(Vec3(1, 2, 3), UpAxis::y) == Vec3(1, 2, 3));
  const Vec3f ex = to_y_up(Vec3f(1, 0, 0), UpAxis::z), ey = to_y_up(Vec3f(0, 1, 0), UpAxis::z),
              ez = to_y_up(Vec3f(0, 0, 1), UpAxis::z);
  CHECK(ex.cross(ey).dot(ez) == Approx(1.0f));
  // The fixture's level 0 has one chart per base face with its 4 vertices stored as the grid
  // (0,0), (1,0), (0,1), (1,1); the base face's corners run (0,0), (1,0), (1,1), (0,1).
  const AssetContent c = qptest::make_test_asset({});
  const auto uvs = face_varying_uvs(c.base, c.levels[0]);
  REQUIRE(uvs.size() == c.base.face_vertices.size());
  const int order[4] = {0, 1, 3, 2};
  for (int f = 0; f < c.base.n_faces(); ++f)
    for (int j = 0; j < 4; ++j) CHECK(uvs[4 * f + j] == c.levels[0].uvs[4 * f + order[j]]);
  CHECK(color_texture_name("image/jpeg") == "atlas_color.jpg");
  CHECK(normal_texture_name(3) == "atlas_normal_LOD3.png");
  LevelMesh no_faces = c.levels[0];
  no_faces.triangle_face.clear();
  CHECK_THROWS_AS(face_varying_uvs(c.base, no_faces), std::invalid_argument);
}
