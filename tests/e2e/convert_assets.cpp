// End-to-end: `quadparam convert` on the bundled sample and on every scan in ../shared/data, with the
// outputs read back by third-party readers: the Khronos glTF validator and three.js's USDLoader (npm,
// under Node), and for the [shared] cases the independent measures of ../shared/eval (Python).
#include "test_common.h"
#include "usd_layer.h"

#include "quadparam/mesh/image_io.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string q(const fs::path& p) { return std::string(1, '"').append(p.string()).append(1, '"'); }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// The JSON chunk of a GLB file.
json glb_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(b.size() >= 20);
  const auto u32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) | (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16) | (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24);
  };
  const std::uint32_t n = u32(12);
  REQUIRE(20 + static_cast<std::size_t>(n) <= b.size());
  return json::parse(b.substr(20, n));
}

json node_json(const std::string& script, const fs::path& file) {
  const fs::path scripts = fs::path(QUADPARAM_SOURCE_DIR) / "tests" / "e2e" / "node";
  const auto r = qptest::run_command("node " + q(scripts / script) + " " + q(QUADPARAM_NODE_DIR) + " " + q(file), 300);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return json::parse(r.out.substr(0, r.out.find('\n')));
}

//! Validates one glTF file: 0 errors, 0 warnings (MSFT_lod and EXT_meshopt_compression are only
//! noted as unsupported extensions, which the validator reports as infos).
void check_gltf_valid(const fs::path& file) {
  const json v = node_json("validate_gltf.mjs", file);
  INFO(file.string() << ": " << v.dump());
  CHECK(v["errors"].get<int>() == 0);
  CHECK(v["warnings"].get<int>() == 0);
}

//! Every output file of DESIGN.md's table for the given formats, and no staging leftovers: the
//! hierarchy's level{k}.obj and, per LOD of the chain (report.json's lods), lod/LOD{i}.glb and
//! atlas_normal_LOD{i}.png, and no LOD file beyond the chain.
void check_output_files(const fs::path& out, int levels, bool gltf, bool usda) {
  const json report = read_json(out / "report.json");
  // the colour atlas: PNG, unless the size budget chose JPEG
  const bool jpeg = report.contains("budget") && report["budget"]["color_format"] == "jpg";
  std::vector<std::string> names{"coarse.obj", "domain.obj", "regions.ply", "report.json", "hierarchy.qph",
                                 jpeg ? "atlas_color.jpg" : "atlas_color.png", "asset.glb", "asset.usdz"};
  for (int k = 0; k < levels; ++k) names.push_back("level" + std::to_string(k) + ".obj");
  const int lods = static_cast<int>(report["lods"].size());
  CHECK(lods >= 1);
  for (int i = 0; i < lods; ++i) {
    names.push_back("atlas_normal_LOD" + std::to_string(i) + ".png");
    names.push_back("lod/LOD" + std::to_string(i) + ".glb");
  }
  CHECK_FALSE(fs::exists(out / ("atlas_normal_LOD" + std::to_string(lods) + ".png")));
  CHECK_FALSE(fs::exists(out / "lod" / ("LOD" + std::to_string(lods) + ".glb")));
  if (gltf) {
    names.push_back("asset.gltf");
    names.push_back("asset.bin");
  }
  if (usda) names.push_back("asset.usda");
  for (const auto& n : names) {
    INFO(n);
    CHECK(fs::is_regular_file(out / n));
  }
  for (const auto& e : fs::directory_iterator(out)) CHECK(e.path().filename().string().rfind(".quadparam", 0) != 0);
}

void check_report_keys(const json& r) {
  for (const char* k : {"file", "vertices", "faces", "triangles", "boundary_loops", "genus", "genus_per_component",
                        "components", "bbox_diagonal", "repairs"})
    CHECK(r["input"].contains(k));
  for (const char* k : {"coarse_faces", "quads", "valence_histogram", "irregular_vertices", "regular_fraction",
                        "shape_number"})
    CHECK(r["domain"].contains(k));
  for (const char* k : {"levels", "faces_per_level", "hausdorff", "mean_distance", "rms", "volume_ratio", "flipped_faces"})
    CHECK(r["hierarchy"].contains(k));
  for (const char* k : {"width", "height", "charts", "utilization", "missed_texels", "chart_projections", "occluded_charts"})
    CHECK(r["atlas"].contains(k));
  if (r["atlas"].contains("chart_projections")) { // every chart has exactly one projection
    int sum = 0;
    for (const char* k : {"skewed", "rectangle", "projective", "patch_grid", "folded_patch_grid"}) sum += r["atlas"]["chart_projections"].value(k, -1000000);
    CHECK(sum == r["atlas"]["charts"].get<int>());
    CHECK(r["atlas"]["occluded_charts"].get<int>() >= 0);
    CHECK(r["atlas"]["occluded_charts"].get<int>() <= r["atlas"]["charts"].get<int>());
  }
  for (const char* k : {"load", "domain", "hierarchy", "bake", "metrics", "export", "total"}) CHECK(r["timings_s"].contains(k));
  CHECK(r.contains("peak_rss_mb"));
}

//! The USD asset (usdz or usda): three.js's USDLoader parses it (package and layers; it resolves the
//! usdz's asset-path reference to base_domain.usda, so it reads the base domain as /root with two
//! triangles per quad, de-indexed; it composes neither asset.usda's internal reference nor the lod
//! variants, so /root/mesh has no points), and the layers composed in USD's strength order give,
//! with no variant, the quad domain of domain.obj and, with the default selection LOD0, the finest
//! LOD's triangles (report.json's lods[0]) on at most its hierarchy level's vertices.
void check_usdz(const fs::path& file, const json& report) {
  const json u = node_json("read_usd.mjs", file);
  INFO(u.dump().substr(0, 2000));
  const bool usdz = file.extension() == ".usdz";
  const long quads = report["domain"]["quads"].get<long>();
  REQUIRE(u["meshes"].size() == (usdz ? 2u : 1u));
  CHECK(u["meshes"][usdz ? 1 : 0]["name"] == "mesh");
  CHECK(u["meshes"][usdz ? 1 : 0]["positions"].get<long>() == 0);
  if (usdz) {
    CHECK(u["meshes"][0]["name"] == "root");
    CHECK(u["meshes"][0]["triangles"].get<long>() == 2 * quads);
    CHECK(u["meshes"][0]["positions"].get<long>() == 6 * quads);
  }
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  std::string layer = text, base_layer;
  if (usdz) { // the root layer is the first entry, base_domain.usda the second, both stored
    const auto u16 = [&](std::size_t at) { return static_cast<std::size_t>(bytes[at] | (bytes[at + 1] << 8)); };
    auto entry = [&](std::size_t header, std::string& name, std::size_t& data, std::size_t& size) {
      REQUIRE(header + 30 <= bytes.size());
      size = u16(header + 18) | (u16(header + 20) << 16);
      name = text.substr(header + 30, u16(header + 26));
      data = header + 30 + u16(header + 26) + u16(header + 28);
      REQUIRE(data + size <= bytes.size());
    };
    std::string name;
    std::size_t data = 0, size = 0;
    entry(0, name, data, size);
    CHECK(name == "asset.usda");
    layer = text.substr(data, size);
    entry(data + size, name, data, size);
    CHECK(name == "base_domain.usda");
    base_layer = text.substr(data, size);
  }
  const qptest::UsdRootMesh rm = qptest::read_root_mesh(layer, base_layer);
  const json& lod0 = report["lods"][0];
  const auto composed = qptest::compose_root_mesh(rm, "LOD0");
  CHECK(qptest::usda_array_length(composed.at("faceVertexCounts")) == lod0["triangles"].get<long>());
  CHECK(composed.at("subdivisionScheme").find("\"none\"") != std::string::npos);
  CHECK(rm.mesh_metadata.find("string lod = \"LOD0\"") != std::string::npos);
  CHECK(rm.lod.size() == report["lods"].size());
  const auto base = qptest::compose_root_mesh(rm, "");
  CHECK(qptest::usda_array_length(base.at("faceVertexCounts")) == quads);
  CHECK(base.at("subdivisionScheme").find("\"catmullClark\"") != std::string::npos);
  const fs::path dir = file.parent_path();
  const auto obj_vertices = [](const fs::path& obj) {
    long v = 0;
    std::ifstream in(obj);
    for (std::string line; std::getline(in, line);) v += line.rfind("v ", 0) == 0;
    return v;
  };
  CHECK(qptest::usda_array_length(base.at("points")) == obj_vertices(dir / "domain.obj"));
  const long level_vertices = obj_vertices(dir / ("level" + std::to_string(lod0["hierarchy_level"].get<int>()) + ".obj"));
  if (lod0["simplified"].get<bool>()) CHECK(qptest::usda_array_length(composed.at("points")) <= level_vertices);
  else CHECK(qptest::usda_array_length(composed.at("points")) == level_vertices);
}

fs::path eval_script(const std::string& name) { return fs::path(QUADPARAM_EVAL_DIR) / name; }

json eval_json(const std::string& cmd) {
  const auto r = qptest::run_command("/usr/bin/python3 " + cmd, 900);
  INFO(cmd << "\n" << r.err);
  REQUIRE(r.exit_code == 0);
  // Python's json writes NaN / Infinity (e.g. the shape number of a degenerate quad): read as null.
  static const std::regex non_finite(R"((-?Infinity|NaN)(?=[,}\]\s]))");
  return json::parse(std::regex_replace(r.out, non_finite, "null"));
}

//! Cross-checks report.json against ../shared/eval: HD and RMS within 10 %, |1 - volume ratio|
//! within 10 % or 1e-4, and the domain's valence figures exactly.
void cross_check(const fs::path& input, const fs::path& out, const json& report) {
  const int finest = report["hierarchy"]["levels"].get<int>() - 1;
  const json d = eval_json(q(eval_script("meshdist.py")) + " " + q(input) + " " + q(out / ("level" + std::to_string(finest) + ".obj")));
  const json& h = report["hierarchy"];
  INFO("meshdist: " << d.dump() << "\nreport: " << h.dump());
  // The Hausdorff distance is a maximum over samples, so two independent samplings would disagree
  // most on it. The library draws numpy's samples (default_rng(seed + 1) with the default --seed 0,
  // the input first, then the level as written to OBJ): the random points meshdist.py draws, bit for
  // bit, on every scan here. The measures then differ by their closest-point arithmetic (open3d in
  // float32) and by the vertex points meshio repeats at texture seams (OBJ corners split per (v, vt),
  // glTF's own split vertices), which move the RMS (by under 3 % on the banana) but not the maximum.
  // Where the finest level is the input itself (cube_quads.obj, whose edges are crease borders),
  // both are zero but for open3d's float32 rounding (1e-7 of the diagonal): a margin of 1e-6.
  CHECK(h["hausdorff"].get<double>() == Approx(d["hausdorff"].get<double>()).epsilon(0.10).margin(1e-6));
  const double rms_eval = std::max(d["ref_to_other"]["rms"].get<double>(), d["other_to_ref"]["rms"].get<double>());
  CHECK(h["rms"].get<double>() == Approx(rms_eval).epsilon(0.10).margin(1e-6));
  if (!h["volume_ratio"].is_null() && !d["volume_ratio"].is_null()) {
    const double ours = 1 - h["volume_ratio"].get<double>(), theirs = 1 - d["volume_ratio"].get<double>();
    CHECK(std::abs(ours - theirs) <= std::max(1e-4, 0.10 * std::abs(theirs)));
  }
  // flipped faces: the report counts faces with a fan triangle against the input (against any
  // input triangle tied for the closest one), flips.py the triangles themselves against the one its
  // float32 closest point picks: it finds at most both triangles of each face counted (and one
  // more, a nearly edge-on triangle its rounding judges otherwise)
  const json fl = eval_json(q(eval_script("flips.py")) + " " + q(input) + " " + q(out / ("level" + std::to_string(finest) + ".obj")));
  INFO("flips: " << fl.dump());
  CHECK(fl["flipped"].get<int>() <= 2 * h["flipped_faces"].get<int>() + 1);
  const json qs = eval_json(q(eval_script("quadstats.py")) + " " + q(out / "domain.obj"));
  CHECK(qs["irregular_vertices"].get<int>() == report["domain"]["irregular_vertices"].get<int>());
  CHECK(qs["faces"].get<int>() == report["domain"]["quads"].get<int>());
}

json convert(const fs::path& input, const fs::path& out, const std::string& extra = {}) {
  const auto r = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(input) + " -o " + q(out) +
                                         " --force --quiet " + extra,
                                     1800);
  INFO(input.string() << ": " << r.err);
  REQUIRE_FALSE(r.signaled);
  REQUIRE(r.exit_code == 0);
  return read_json(out / "report.json");
}

// The hierarchy's targets (kinds 1, 2, 3 and 5 of ../shared/data/README.md with default options,
// the CAD-like kind 4 with --feature-angle): Hausdorff distance <= 0.0025 and RMS <= 0.0005 of the
// diagonal, |1 - volume ratio| <= 0.0005 for closed inputs. Flipped faces (as written): at most
// max_flipped, 0 but where a scan still keeps some (a regression bound at the count measured).
void check_hierarchy_targets(const json& report, bool distance_targets, int max_flipped) {
  const json& h = report["hierarchy"];
  CHECK(h["flipped_faces"].get<int>() <= max_flipped);
  const long long crossing = h["self_intersections"].get<long long>();
  const long long inherited = h["self_intersections_inherited"].get<long long>();
  CHECK(inherited >= 0);
  CHECK(inherited <= crossing);
  if (!distance_targets) return;
  // self-intersecting faces, but where the input crosses itself (avocado: all 483 are)
  CHECK(static_cast<double>(crossing - inherited) <= 0.0005 * h["faces_per_level"].back().get<double>());
  CHECK(h["hausdorff"].get<double>() <= 0.0025);
  CHECK(h["rms"].get<double>() <= 0.0005);
  if (!h["volume_ratio"].is_null()) CHECK(std::abs(1 - h["volume_ratio"].get<double>()) <= 0.0005);
}

//! The LOD chain of report.json and asset.glb: LOD0 the finest with at most `cap` triangles, the
//! counts decreasing, one glTF mesh `<model>_LOD{i}` per LOD with extras naming its hierarchy level
//! and geometry, MSFT_screencoverage following the triangle counts.
void check_lod_chain(const fs::path& out, const json& report, long long cap, const std::string& model) {
  const json& lods = report["lods"];
  REQUIRE(lods.size() >= 1);
  INFO(lods.dump());
  // at most the cap, unless the chain is down to its coarsest LOD (an input of fewer triangles than
  // M_B's polygons: eight.obj's 634)
  CHECK((lods[0]["triangles"].get<long long>() <= cap || lods.size() == 1));
  for (std::size_t i = 0; i < lods.size(); ++i) {
    CHECK(lods[i]["lod"].get<int>() == static_cast<int>(i));
    CHECK(lods[i]["geometry"] == "fitted");
    if (i > 0) CHECK(lods[i]["triangles"].get<long long>() < lods[i - 1]["triangles"].get<long long>());
    CHECK(lods[i]["hierarchy_level"].get<int>() < report["hierarchy"]["levels"].get<int>());
  }
  const json g = glb_json(out / "asset.glb");
  REQUIRE(g["meshes"].size() == lods.size());
  const json& root = g["nodes"][g["scenes"][0]["nodes"][0].get<int>()];
  CHECK(root["name"] == model + "_LOD0");
  for (const json& mesh : g["meshes"]) {
    const int i = mesh["extras"]["lod"].get<int>();
    REQUIRE(i >= 0);
    REQUIRE(i < static_cast<int>(lods.size()));
    CHECK(mesh["name"] == model + "_LOD" + std::to_string(i));
    CHECK(mesh["extras"]["hierarchy_level"] == lods[i]["hierarchy_level"]);
    CHECK(mesh["extras"]["triangles"] == lods[i]["triangles"]);
    CHECK(mesh["extras"]["geometry"] == "fitted");
  }
  if (lods.size() > 1) {
    const json& cov = root["extras"]["MSFT_screencoverage"];
    REQUIRE(cov.size() == lods.size());
    for (std::size_t i = 0; i + 1 < lods.size(); ++i)
      CHECK(cov[i].get<double>() == Approx(std::min(0.5, lods[i + 1]["triangles"].get<double>() / lods[0]["triangles"].get<double>())));
    CHECK(cov.back().get<double>() == 0.0);
  }
}

void convert_and_check(const std::string& scan, const std::string& extra, bool distance_targets, int max_flipped) {
  const fs::path input = qptest::shared_data(scan);
  const fs::path out = qptest::temp_dir("e2e-scan");
  const json report = convert(input, out, extra);
  INFO(scan);
  check_hierarchy_targets(report, distance_targets, max_flipped);
  check_report_keys(report);
  check_lod_chain(out, report, report["input"]["triangles"].get<long long>(), fs::path(scan).stem().string());
  check_output_files(out, report["hierarchy"]["levels"].get<int>(), false, false);
  check_gltf_valid(out / "asset.glb");
  check_usdz(out / "asset.usdz", report);
  cross_check(input, out, report);
  fs::remove_all(out);
}

} // namespace

TEST_CASE("convert the bundled sample: every file with valid glTF and readable USD", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-sample");
  const json report = convert(input, out, "--formats glb,gltf,usdz,usda");
  check_report_keys(report);
  check_output_files(out, 4, true, true);
  check_gltf_valid(out / "asset.glb");
  check_gltf_valid(out / "asset.gltf");
  for (std::size_t i = 0; i < report["lods"].size(); ++i) check_gltf_valid(out / "lod" / ("LOD" + std::to_string(i) + ".glb"));
  // spot (5,856 triangles): LOD0 at most the input's count, a coarse LOD of at most 1,500
  check_lod_chain(out, report, 5856, "spot");
  CHECK(report["lods"].back()["triangles"].get<long long>() <= 1500);
  CHECK(report["lods"].size() >= 3);
  check_usdz(out / "asset.usdz", report);
  check_usdz(out / "asset.usda", report);
  CHECK(report["hierarchy"]["flipped_faces"].get<int>() == 0);
  CHECK(report["atlas"]["utilization"].get<double>() > 0);
  fs::remove_all(out);
}

namespace {


// Vertex positions of an OBJ file (v lines).
std::vector<quadparam::Vec3> obj_vertices(const fs::path& file) {
  std::ifstream in(file);
  std::vector<quadparam::Vec3> v;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("v ", 0) == 0) {
      std::istringstream ss(line.substr(2));
      double x = 0, y = 0, z = 0;
      ss >> x >> y >> z;
      v.emplace_back(x, y, z);
    }
  return v;
}

} // namespace

TEST_CASE("an input far from the origin is processed relative to its centre, outputs in its frame", "[e2e]") {
  // A unit sphere at the origin and the same sphere 5e6 units away (a georeferenced scan: single
  // precision steps are 0.5 there). Its centre is a multiple of the rounding step (2), so the far
  // sphere is processed at the same place as the near one, to the input's double rounding.
  const fs::path dir = qptest::temp_dir("e2e-far");
  quadparam::TriangleMesh sphere = qptest::make_icosphere(4);
  qptest::write_obj(dir / "near.obj", sphere);
  const quadparam::Vec3 offset(300000, 5000000, 40);
  for (auto& p : sphere.positions) p += offset;
  qptest::write_obj(dir / "far.obj", sphere);
  // one fit (no refinement rounds): the sphere at 3 levels misses the volume target by a hair, and
  // whether a round finds a region to split depends on the inputs' last bits
  const json near = convert(dir / "near.obj", dir / "near", "--levels 3 --refine-rounds 0 --formats glb,usda");
  const json far = convert(dir / "far.obj", dir / "far", "--levels 3 --refine-rounds 0 --formats glb,usda");
  CHECK(near["input"]["origin"] == json::array({0.0, 0.0, 0.0}));
  CHECK(far["input"]["origin"] == json::array({offset.x(), offset.y(), offset.z()}));
  const double hd_near = near["hierarchy"]["hausdorff"].get<double>(), hd_far = far["hierarchy"]["hausdorff"].get<double>();
  INFO("Hausdorff near " << hd_near << " far " << hd_far);
  CHECK(hd_far <= 0.0025);
  CHECK(hd_far <= 2 * hd_near); // the same surface; the pipeline's choices differ with the input's last bits
  CHECK(far["domain"]["coarse_faces"] == near["domain"]["coarse_faces"]);
  // level files and the domain in the input frame: on the far sphere (radius 1 about offset)
  for (const char* name : {"level2.obj", "domain.obj", "coarse.obj"}) {
    const auto v = obj_vertices(dir / "far" / name);
    REQUIRE_FALSE(v.empty());
    double worst = 0;
    for (const auto& p : v) worst = std::max(worst, std::abs((p - offset).norm() - 1));
    INFO(name);
    CHECK(worst < 0.01);
  }
  {
    std::ifstream in(dir / "far" / "regions.ply", std::ios::binary);
    std::string header, line;
    while (std::getline(in, line) && line != "end_header") header += line + "\n";
    CHECK(header.find("property double x") != std::string::npos);
  }
  // glTF: single-precision vertices about the origin, the node translation puts them back
  check_gltf_valid(dir / "far" / "asset.glb");
  const json g = glb_json(dir / "far" / "asset.glb");
  REQUIRE(g["nodes"].size() == far["lods"].size());
  for (const json& node : g["nodes"]) {
    REQUIRE(node.contains("translation"));
    CHECK(node["translation"][0].get<double>() == Approx(offset.x()).margin(1e-6));
    CHECK(node["translation"][1].get<double>() == Approx(offset.y()).margin(1e-6));
    CHECK(node["translation"][2].get<double>() == Approx(offset.z()).margin(1e-6));
  }
  const json g_near = glb_json(dir / "near" / "asset.glb");
  for (const json& node : g_near["nodes"]) CHECK_FALSE(node.contains("translation"));
  const json& acc = g["accessors"][g["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
  CHECK(acc["max"][1].get<double>() < 1.1); // the coarsest LOD, about the sphere of radius 1
  CHECK(acc["min"][1].get<double>() > -1.1);
  // USD: /root's translate
  std::ifstream usda(dir / "far" / "asset.usda");
  const std::string text((std::istreambuf_iterator<char>(usda)), std::istreambuf_iterator<char>());
  const std::string key = "double3 xformOp:translate = (";
  const auto at = text.find(key);
  REQUIRE(at != std::string::npos);
  std::string numbers = text.substr(at + key.size(), text.find(')', at) - at - key.size());
  std::replace(numbers.begin(), numbers.end(), ',', ' ');
  std::istringstream ts(numbers);
  double tx = 0, ty = 0, tz = 0;
  ts >> tx >> ty >> tz;
  CHECK(tx == offset.x());
  CHECK(ty == offset.y());
  CHECK(tz == offset.z());
  CHECK(text.find("uniform token[] xformOpOrder = [\"xformOp:translate\"]") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("convert the sample with compression and JPEG colour", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-compress");
  convert(input, out, "--compress --texture-format jpg --levels 3 --formats glb --up-axis Z --unit-scale 0.01");
  CHECK(fs::is_regular_file(out / "atlas_color.jpg"));
  CHECK_FALSE(fs::exists(out / "asset.usdz"));
  check_gltf_valid(out / "asset.glb");
  // the compressed asset reads back as input: the scene's node is the finest LOD
  const auto info = qptest::run_command(q(qptest::quadparam_exe()) + " info --json " + q(out / "asset.glb"), 120);
  INFO(info.err);
  REQUIRE(info.exit_code == 0);
  const json report = read_json(out / "report.json");
  CHECK(json::parse(info.out)["triangles"].get<long long>() == report["lods"][0]["triangles"].get<long long>());
  fs::remove_all(out);
}

TEST_CASE("WebP textures: EXT_texture_webp in glTF, PNG / JPEG files and USD, validator clean", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-webp");
  // three levels and a 1024 atlas: quicker, the same code paths
  const std::string small = " --levels 3 --atlas-size 1024 --max-size 0";
  const json png = convert(input, out / "png", "--formats glb" + small);
  const json webp = convert(input, out / "webp", "--texture-format webp --formats glb,gltf,usdz" + small);
  const json fb = convert(input, out / "fallback", "--texture-format webp --texture-fallback --formats glb" + small);
  CHECK(webp["textures"]["color"]["gltf"] == "webp");
  CHECK(webp["textures"]["color"]["file"] == "jpg");
  CHECK(webp["textures"]["normal"]["gltf"] == "webp-lossless");
  CHECK(fb["textures"]["fallback"].get<bool>());
  // the files and USD keep what USD reads: a JPEG colour atlas, PNG normal maps; WebP beside asset.gltf
  CHECK(fs::is_regular_file(out / "webp" / "atlas_color.jpg"));
  CHECK(fs::is_regular_file(out / "webp" / "atlas_color.webp"));
  CHECK_FALSE(fs::exists(out / "webp" / "atlas_color.png"));
  for (std::size_t i = 0; i < webp["lods"].size(); ++i) {
    CHECK(fs::is_regular_file(out / "webp" / ("atlas_normal_LOD" + std::to_string(i) + ".png")));
    CHECK(fs::is_regular_file(out / "webp" / ("atlas_normal_LOD" + std::to_string(i) + ".webp")));
    check_gltf_valid(out / "webp" / "lod" / ("LOD" + std::to_string(i) + ".glb"));
  }
  check_gltf_valid(out / "webp" / "asset.glb");
  check_gltf_valid(out / "webp" / "asset.gltf");
  check_gltf_valid(out / "fallback" / "asset.glb");
  check_usdz(out / "webp" / "asset.usdz", webp);
  const json g = glb_json(out / "webp" / "asset.glb");
  CHECK(std::find(g["extensionsRequired"].begin(), g["extensionsRequired"].end(), "EXT_texture_webp") !=
        g["extensionsRequired"].end());
  for (const json& image : g["images"]) CHECK(image["mimeType"] == "image/webp");
  const json gf = glb_json(out / "fallback" / "asset.glb");
  CHECK_FALSE(gf.contains("extensionsRequired"));
  for (const json& t : gf["textures"]) {
    CHECK(t.contains("source"));
    CHECK(t["extensions"].contains("EXT_texture_webp"));
  }
  // the same LOD chain; the WebP asset much smaller than the PNG one, the fallback one larger
  CHECK(webp["lods"].size() == png["lods"].size());
  const auto png_size = fs::file_size(out / "png" / "asset.glb"), webp_size = fs::file_size(out / "webp" / "asset.glb");
  INFO("asset.glb: PNG " << png_size << " bytes, WebP " << webp_size << ", WebP with fallbacks "
                         << fs::file_size(out / "fallback" / "asset.glb"));
  CHECK(webp_size < png_size * 85 / 100); // spot at these options: 2.10 -> 1.63 MB
  CHECK(fs::file_size(out / "fallback" / "asset.glb") > png_size);
  for (std::size_t i = 0; i < webp["lods"].size(); ++i) {
    CHECK(webp["lods"][i]["normal_map"] == png["lods"][i]["normal_map"]);
    CHECK(webp["lods"][i]["normal_map_bytes"].get<long long>() < png["lods"][i]["normal_map_bytes"].get<long long>());
  }
  fs::remove_all(out);
}

TEST_CASE("with WebP asked for, --max-size chooses lossless WebP normal maps before halving any", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-webp-budget");
  const json plain = convert(input, out / "plain", "--formats glb --max-size 2");
  const json report = convert(input, out / "webp", "--formats glb --max-size 2 --normal-format webp");
  INFO(report["budget"].dump());
  CHECK(report["budget"]["fits"].get<bool>());
  CHECK(fs::file_size(out / "webp" / "asset.glb") <= 2000000);
  CHECK(report["budget"]["gltf_normal_format"] == "webp");
  CHECK(report["budget"]["gltf_color_format"] == "webp");
  CHECK(report["budget"]["color_format"] == "jpg");
  check_gltf_valid(out / "webp" / "asset.glb");
  // at least as many normal-map texels as the PNG / JPEG budget keeps, for every LOD
  long long texels_plain = 0, texels_webp = 0;
  for (const json& l : plain["lods"]) texels_plain += l["normal_map"][0].get<long long>() * l["normal_map"][1].get<long long>();
  for (const json& l : report["lods"]) texels_webp += l["normal_map"][0].get<long long>() * l["normal_map"][1].get<long long>();
  INFO("normal-map texels: PNG budget " << texels_plain << ", WebP budget " << texels_webp);
  CHECK(texels_webp >= texels_plain);
  fs::remove_all(out);
}

namespace {

//! Mean absolute difference of two previews' grey values over the pixels where every one of
//! `masks` shows the model (not the flat background), and that pixel count.
std::pair<double, long> preview_difference(const quadparam::Image& a, const quadparam::Image& b,
                                           const std::vector<const quadparam::Image*>& masks) {
  const auto background = [](const quadparam::Image& im, std::size_t p) {
    return im.rgba[4 * p] == 236 && im.rgba[4 * p + 1] == 236 && im.rgba[4 * p + 2] == 236;
  };
  double sum = 0;
  long n = 0;
  for (std::size_t p = 0; p < static_cast<std::size_t>(a.width) * a.height; ++p) {
    bool all = true;
    for (const quadparam::Image* m : masks) all = all && !background(*m, p);
    if (!all) continue;
    ++n;
    sum += std::abs(int(a.rgba[4 * p]) - int(b.rgba[4 * p]));
  }
  return {n > 0 ? sum / n : 1e9, n};
}

} // namespace

TEST_CASE("convert --previews: Embree-rendered PNGs, deterministic, the normal map visibly closer to the input", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-previews");
  const json report = convert(input, out / "a", "--formats glb --previews --levels 3 --atlas-size 1024");
  convert(input, out / "b", "--formats glb --previews --levels 3 --atlas-size 1024 --threads 1");
  const std::vector<std::string> names{"input", "coarsest_normal_map", "coarsest_no_normal_map", "finest_normal_map",
                                       "patches", "shape_numbers", "contact_sheet"};
  REQUIRE(report["previews"]["files"].size() == names.size());
  std::map<std::string, quadparam::Image> im;
  for (const std::string& n : names) {
    const fs::path f = out / "a" / "previews" / (n + ".png");
    INFO(f);
    REQUIRE(fs::is_regular_file(f));
    std::ifstream a(f, std::ios::binary), b(out / "b" / "previews" / (n + ".png"), std::ios::binary);
    const std::string ba((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
    const std::string bb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
    CHECK(ba == bb); // the same bytes at 1 and 2 threads
    im[n] = quadparam::read_image(f.string());
  }
  CHECK(im["input"].width == 512);
  CHECK(im["contact_sheet"].width > im["input"].width);
  // the model covers a good part of each view; the patch map has one colour per region and more
  for (const char* n : {"input", "coarsest_normal_map", "finest_normal_map", "patches", "shape_numbers"}) {
    long covered = 0;
    for (std::size_t p = 0; p < im[n].rgba.size(); p += 4) covered += im[n].rgba[p] != 236 || im[n].rgba[p + 1] != 236;
    INFO(n);
    CHECK(covered > 512 * 512 / 20);
  }
  std::set<std::uint32_t> colours;
  for (std::size_t p = 0; p < im["patches"].rgba.size(); p += 4)
    colours.insert((std::uint32_t(im["patches"].rgba[p]) << 16) | (im["patches"].rgba[p + 1] << 8) | im["patches"].rgba[p + 2]);
  CHECK(colours.size() > static_cast<std::size_t>(report["domain"]["coarse_faces"].get<int>()));
  // the coarsest LOD with its normal map shades closer to the input than without it
  const std::vector<const quadparam::Image*> masks{&im["input"], &im["coarsest_normal_map"], &im["coarsest_no_normal_map"]};
  const auto with = preview_difference(im["input"], im["coarsest_normal_map"], masks);
  const auto without = preview_difference(im["input"], im["coarsest_no_normal_map"], masks);
  INFO("mean grey difference to the input: " << with.first << " with the normal map, " << without.first << " without ("
                                             << with.second << " pixels)");
  CHECK(with.second > 20000);
  CHECK(with.first < 0.8 * without.first);
  fs::remove_all(out);
}

TEST_CASE("the finest LOD is capped by --max-triangles", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-maxtris");
  const json report = convert(input, out, "--max-triangles 2500 --formats glb");
  check_lod_chain(out, report, 2500, "spot");
  CHECK(report["lods"][0]["triangles"].get<long long>() > 1250); // simplified to the cap, not far below
  check_gltf_valid(out / "asset.glb");
  fs::remove_all(out);
}

TEST_CASE("asset.glb fits the --max-size budget and report.json says what was chosen", "[e2e]") {
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-maxsize");
  const json free_run = convert(input, out, "--formats glb");
  const auto free_size = fs::file_size(out / "asset.glb");
  REQUIRE(free_size > 2000000); // the budget below binds
  // the default budget (8 MB) binds nothing here; --max-size 0 turns it off
  CHECK(free_run["budget"]["max_mb"].get<double>() == 8.0);
  CHECK(free_run["budget"]["steps"].empty());
  CHECK_FALSE(convert(input, out, "--formats glb --max-size 0").contains("budget"));
  const json report = convert(input, out, "--max-size 2 --formats glb,usdz");
  INFO(report["budget"].dump());
  CHECK(fs::file_size(out / "asset.glb") <= 2000000);
  REQUIRE(report.contains("budget"));
  CHECK(report["budget"]["fits"].get<bool>());
  CHECK(report["budget"]["max_mb"].get<double>() == 2.0);
  CHECK(report["budget"]["asset_glb_mb"].get<double>() == Approx(fs::file_size(out / "asset.glb") / 1e6));
  CHECK_FALSE(report["budget"]["steps"].empty());
  check_gltf_valid(out / "asset.glb");
  for (std::size_t i = 0; i < report["lods"].size(); ++i) check_gltf_valid(out / "lod" / ("LOD" + std::to_string(i) + ".glb"));
  check_lod_chain(out, report, 5856, "spot");
  // A budget no asset can meet: the smallest choice is written and the run says so.
  const auto tiny = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(input) + " -o " + q(out) +
                                            " --force --formats glb --max-size 0.05",
                                        1800);
  CHECK(tiny.exit_code == 0);
  CHECK(tiny.err.find("above --max-size") != std::string::npos);
  CHECK_FALSE(read_json(out / "report.json")["budget"]["fits"].get<bool>());
  CHECK(read_json(out / "report.json")["lods"].size() == 1);
  fs::remove_all(out);
}

TEST_CASE("the LODs lie on the input's surface, closer than the control meshes", "[e2e][shared]") {
  // Each LOD of asset.glb against the input (meshdist.py): area within 2 % of the input's; a LOD that
  // is a hierarchy level as it is lies closer to the input (Hausdorff) than that level's control
  // mesh level{k}.obj (spot's M_H0: 1.0 % against the control mesh's 2.5 %).
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-surface");
  const json report = convert(input, out, "--formats glb");
  const json& lods = report["lods"];
  const int n = static_cast<int>(lods.size());
  for (int i = 0; i < n; ++i) {
    const int mesh = n - 1 - i; // glTF meshes are stored coarsest first
    const json d = eval_json(q(eval_script("meshdist.py")) + " " + q(input) + " " + q(out / "asset.glb") +
                             " --other-mesh " + std::to_string(mesh));
    INFO("LOD" << i << ": " << d.dump());
    CHECK(d["other_triangles"].get<long long>() == lods[i]["triangles"].get<long long>());
    CHECK(std::abs(1 - d["area_ratio"].get<double>()) <= 0.02);
    if (i == n - 1) {
      // The coarse LOD (region polygons refined with the farthest points: 1,500 triangles, 0.68 %)
      // against a quadric decimation of the input to the same count (decimate.py: 2.5 %).
      const fs::path dec = out / "decimated.obj";
      eval_json(q(eval_script("decimate.py")) + " " + q(input) + " " + lods[i]["triangles"].dump() + " " + q(dec));
      const json e = eval_json(q(eval_script("meshdist.py")) + " " + q(input) + " " + q(dec));
      INFO("decimation: " << e.dump());
      CHECK(d["hausdorff"].get<double>() <= 1.25 * e["hausdorff"].get<double>());
    }
    if (!lods[i]["simplified"].get<bool>()) {
      const json c = eval_json(q(eval_script("meshdist.py")) + " " + q(input) + " " +
                               q(out / ("level" + std::to_string(lods[i]["hierarchy_level"].get<int>()) + ".obj")));
      INFO("control mesh: " << c.dump());
      CHECK(d["hausdorff"].get<double>() < 0.75 * c["hausdorff"].get<double>());
    }
  }
  fs::remove_all(out);
}

TEST_CASE("a low-polygon torus converts on a copy split at its edge midpoints", "[e2e]") {
  // 192 triangles: at its own resolution the cleanup merges regions of a few triangles into 16
  // that all fail R1-R3, and the finest level was 9 % of the diagonal off the torus with half its
  // faces flipped. On the copy split three times (12,288 triangles, the same surface) the domain's
  // worst quad is better, so that copy is kept.
  const fs::path dir = qptest::temp_dir("e2e-lowpoly");
  qptest::write_obj(dir / "torus.obj", qptest::make_torus(12, 8));
  const json report = convert(dir / "torus.obj", dir / "out", "--formats glb");
  CHECK(report["input"]["triangles"].get<long long>() == 192);
  REQUIRE(report["input"].contains("refined"));
  CHECK(report["input"]["refined"]["steps"].get<int>() == 3);
  CHECK(report["input"]["refined"]["triangles"].get<long long>() == 12288);
  CHECK(report["input"]["refined"]["used"].get<bool>());
  const json& h = report["hierarchy"];
  CHECK(h["flipped_faces"].get<int>() == 0);
  CHECK(h["hausdorff"].get<double>() <= 0.0025);
  CHECK(std::abs(1 - h["volume_ratio"].get<double>()) <= 0.001);
  CHECK(report["domain"]["shape_number"]["mean"].get<double>() <= 1.25);
  check_gltf_valid(dir / "out" / "asset.glb");
  // a cube of 12 triangles: six squares either way
  qptest::write_obj(dir / "cube.obj", qptest::make_cube_grid(1));
  const json cube = convert(dir / "cube.obj", dir / "cube", "--formats glb");
  REQUIRE(cube["input"].contains("refined"));
  CHECK(cube["domain"]["coarse_faces"].get<int>() == 6);
  CHECK(cube["domain"]["shape_number"]["max"].get<double>() == Approx(1.0));
  fs::remove_all(dir);
}

TEST_CASE("pipe.obj keeps its own triangles: its split copy's domain has a degenerate quad", "[e2e][shared]") {
  // 320 triangles, walls of needles (1 x 0.027): the copy split twice gives sliver regions whose
  // domain has a quad of shape number 34; the input's own domain's worst is 4.5.
  const fs::path out = qptest::temp_dir("e2e-pipe-refine");
  const json report = convert(qptest::shared_data("pipe.obj"), out, "--formats glb");
  REQUIRE(report["input"].contains("refined"));
  CHECK_FALSE(report["input"]["refined"]["used"].get<bool>());
  CHECK(report["domain"]["shape_number"]["max"].get<double>() < 8);
  fs::remove_all(out);
}

#define QP_SCAN_TEST(name, file, extra, targets, max_flipped)                                            \
  TEST_CASE("convert " file ": valid assets and a report that agrees with the independent measures", "[e2e][shared]") { \
    convert_and_check(file, extra, targets, max_flipped);                                                \
  }

// The last argument: faces flipped as written at most, as measured (armadillo 1, bunny_original_holes
// 3, camelhead 1, gargoyle 2: folds at tips, rims and lips; anchor_cad 6 at --feature-angle 40,
// along its curves); the target is 0.
QP_SCAN_TEST(bunny, "bunny_closed.obj", "", true, 0)
QP_SCAN_TEST(armadillo, "armadillo.obj", "", true, 1)
QP_SCAN_TEST(spot, "spot_textured/spot.obj", "", true, 0)
QP_SCAN_TEST(fertility, "fertility.obj", "", true, 0)
QP_SCAN_TEST(rocker, "rocker_arm.obj", "", true, 0)
QP_SCAN_TEST(eight, "eight.obj", "", true, 0)
QP_SCAN_TEST(pipe, "pipe.obj", "", true, 0)
QP_SCAN_TEST(bunny_holes, "bunny_original_holes.obj", "", true, 3)
QP_SCAN_TEST(camelhead, "camelhead.obj", "", true, 1)
QP_SCAN_TEST(mountain, "mountain_terrain.obj", "", true, 0)
QP_SCAN_TEST(fandisk, "fandisk.obj", "--feature-angle 40", true, 0)
QP_SCAN_TEST(springer, "springer_chess.obj", "--feature-angle 40", true, 0)
QP_SCAN_TEST(anchor, "anchor_cad.obj", "--feature-angle 40", true, 6)
QP_SCAN_TEST(igea, "igea_large.ply", "", true, 0)
QP_SCAN_TEST(gargoyle, "gargoyle_vcolor.ply", "", false, 2)
QP_SCAN_TEST(avocado_gltf, "avocado_gltf/Avocado.gltf", "", true, 0)
QP_SCAN_TEST(avocado_glb, "avocado.glb", "", true, 0)
QP_SCAN_TEST(banana, "ycb_banana/textured_simple_reoriented.obj", "", true, 0)
QP_SCAN_TEST(cube, "cube_quads.obj", "", false, 0)
QP_SCAN_TEST(tube, "tube_open.obj", "", false, 0)

TEST_CASE("a missed quality target is a warning and a report entry, and --strict makes it exit 3", "[e2e]") {
  // one level (M_H0 alone) and no refinement rounds: the coarse domain misses the distance target
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path out = qptest::temp_dir("e2e-strict");
  const std::string args = " --levels 1 --refine-rounds 0 --formats glb --atlas-size 256";
  auto r = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(input) + " -o " + q(out) + args, 600);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("quality target missed: hausdorff") != std::string::npos);
  const json report = read_json(out / "report.json");
  CHECK_FALSE(report["quality"]["met"].get<bool>());
  REQUIRE(report["quality"]["missed"].size() >= 1);
  // the coarse level also has faces flipped as written (listed first); the distance miss is there
  bool hausdorff_missed = false;
  for (const json& m : report["quality"]["missed"])
    if (m["figure"] == "hausdorff") {
      hausdorff_missed = true;
      CHECK(m["stage"] == "hierarchy");
      CHECK(m["value"].get<double>() > m["target"].get<double>());
    }
  CHECK(hausdorff_missed);
  CHECK(report["domain"]["refinements"]["rounds"].get<int>() == 0);
  fs::remove_all(out);
  r = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(input) + " -o " + q(out) + args + " --strict", 600);
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("--strict") != std::string::npos);
  CHECK_FALSE(fs::exists(out)); // nothing written
  // the default run meets every target on the sample
  const json ok = convert(input, out, "--formats glb --atlas-size 256 --strict");
  CHECK(ok["quality"]["met"].get<bool>());
  CHECK(ok["quality"]["missed"].empty());
  fs::remove_all(out);
}

// A subset of the corpus sweep (tests/bench/quality_sweep.sh runs all of it): models of other kinds
// than the scans above that meet every quality target at default options, goathead_horns only
// after the fit's loop back to the domain (its horn tips).
TEST_CASE("corpus models meet every quality target at default options", "[e2e][shared][quality]") {
  for (const char* file : {"corpus/goathead_horns.obj", "corpus/lilium_flower.obj", "corpus/duck.glb",
                           "corpus/halftunnel_quads.off"}) {
    INFO(file);
    const fs::path out = qptest::temp_dir("e2e-corpus");
    const json report = convert(qptest::shared_data(file), out, "--formats glb --strict");
    CHECK(report["quality"]["met"].get<bool>());
    CHECK(report["hierarchy"]["flipped_faces"].get<int>() == 0);
    CHECK(report["domain"]["shape_number"]["max"].get<double>() <= 8);
    check_gltf_valid(out / "asset.glb");
    fs::remove_all(out);
  }
}

TEST_CASE("an input of several parts reports each part's figures", "[e2e]") {
  // two spheres side by side, one much smaller: each part has its own entry, and the entries add up
  // to the whole
  const fs::path dir = qptest::temp_dir("e2e-parts");
  quadparam::TriangleMesh two = qptest::make_icosphere(4, 1.0);
  const quadparam::TriangleMesh small = qptest::make_icosphere(3, 0.3);
  const int offset = static_cast<int>(two.positions.size());
  for (const quadparam::Vec3& p : small.positions) two.positions.push_back(p + quadparam::Vec3(2.5, 0, 0));
  for (const auto& t : small.triangles) two.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  qptest::write_obj(dir / "two.obj", two);
  const json report = convert(dir / "two.obj", dir / "out", "--formats glb --atlas-size 256");
  REQUIRE(report["components"].is_array());
  REQUIRE(report["components"].size() == 2);
  long long triangles = 0, finest = 0, flipped = 0;
  int coarse = 0, quads = 0;
  double area = 0, worst = 0;
  for (const json& c : report["components"]) {
    triangles += c["triangles"].get<long long>();
    coarse += c["coarse_faces"].get<int>();
    quads += c["quads"].get<int>();
    finest += c["finest_faces"].get<long long>();
    flipped += c["flipped_faces"].get<long long>();
    area += c["area_fraction"].get<double>();
    worst = std::max(worst, c["shape_max"].get<double>());
    CHECK(c["coarse_faces"].get<int>() >= 2); // a closed part needs at least two disks
  }
  CHECK(triangles == report["input"]["triangles"].get<long long>());
  CHECK(coarse == report["domain"]["coarse_faces"].get<int>());
  CHECK(quads == report["domain"]["quads"].get<int>());
  CHECK(finest == report["hierarchy"]["faces_per_level"].back().get<long long>());
  CHECK(flipped == report["hierarchy"]["flipped_faces"].get<long long>());
  CHECK(area == Approx(1.0));
  CHECK(worst == Approx(report["domain"]["shape_number"]["max"].get<double>()));
  // the small sphere's share of the area: 0.09 of the large one's
  CHECK(report["components"][1]["area_fraction"].get<double>() == Approx(0.09 / 1.09).epsilon(0.02));
  // one part: no list
  qptest::write_obj(dir / "one.obj", qptest::make_icosphere(4, 1.0));
  const json one = convert(dir / "one.obj", dir / "one", "--formats glb --atlas-size 256");
  CHECK(one["components"].empty());
  CHECK(one["domain"]["features"]["feature_angle"] == "auto");
  fs::remove_all(dir);
}

TEST_CASE("the feature angle option takes an angle or auto, and the report says which", "[e2e]") {
  const fs::path dir = qptest::temp_dir("e2e-feature-angle");
  qptest::write_obj(dir / "cube.obj", qptest::make_cube_grid(8));
  const json fixed = convert(dir / "cube.obj", dir / "fixed", "--formats glb --atlas-size 256 --feature-angle 40");
  CHECK(fixed["domain"]["features"]["feature_angle"].get<double>() == 40);
  CHECK(fixed["domain"]["features"]["angle_deg"].get<double>() == 40);
  for (const json& r : fixed["domain"]["refinements"]["per_round"]) CHECK(r["feature_angle_deg"].get<double>() == 40);
  const auto bad = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(dir / "cube.obj") + " -o " +
                                       q(dir / "bad") + " --feature-angle sharp");
  CHECK(bad.exit_code == 1);
  CHECK(bad.err.find("--feature-angle") != std::string::npos);
  CHECK(qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(dir / "cube.obj") + " -o " + q(dir / "bad") +
                            " --feature-angle 200")
            .exit_code == 1);
  CHECK_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}
