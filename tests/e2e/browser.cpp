// End-to-end: the assets `quadparam convert` writes, seen in a real browser. The bundled sample is
// converted (PNG textures, and WebP through EXT_texture_webp), and every LOD of asset.glb and of each
// lod/LOD{i}.glb is loaded with three.js's GLTFLoader in headless Chromium (tests/e2e/node/
// render_gltf.mjs: Debian's chromium driven by playwright-core, WebGL through SwiftShader, the files
// served from 127.0.0.1). Checked: no console error, no failed request, every LOD's screenshot covers
// the model with shading and texture (not blank), and the coarsest LOD rendered with its normal map
// is measurably closer to the input's rendering than the same LOD without it.
// Without a browser (no /usr/bin/chromium or QUADPARAM_CHROMIUM, or no playwright-core in the node
// folder: tools/setup.sh installs both) the test prints "SKIPPED: ..." and CTest reports it skipped.
#include "test_common.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string q(const fs::path& p) { return std::string(1, '"').append(p.string()).append(1, '"'); }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

fs::path chromium_path() {
  if (const char* env = std::getenv("QUADPARAM_CHROMIUM"); env != nullptr && *env != '\0') return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

//! Why the browser test cannot run here, or empty when it can.
std::string missing_browser() {
  const fs::path node_dir = QUADPARAM_NODE_DIR;
  const fs::path chromium = chromium_path();
  if (chromium.empty() || !fs::exists(chromium)) return "no Chromium (apt-get install chromium, or set QUADPARAM_CHROMIUM)";
  for (const char* module : {"playwright-core", "three"})
    if (!fs::exists(node_dir / "node_modules" / module))
      return std::string("no ") + module + " in " + node_dir.string() + "/node_modules (run tools/setup.sh)";
  if (qptest::run_command("node --version", 30).exit_code != 0) return "no node";
  return {};
}

json convert(const fs::path& input, const fs::path& out, const std::string& extra) {
  const auto r = qptest::run_command(q(qptest::quadparam_exe()) + " convert " + q(input) + " -o " + q(out) +
                                         " --force --quiet --formats glb " + extra,
                                     600);
  INFO(input.string() << ": " << r.err);
  REQUIRE_FALSE(r.signaled);
  REQUIRE(r.exit_code == 0);
  return read_json(out / "report.json");
}

//! Every LOD rendered: covers a good part of the frame, with shading and texture.
void check_not_blank(const json& node) {
  INFO(node.dump());
  CHECK(node["coverage"].get<double>() > 0.05);
  CHECK(node["luma_stddev"].get<double>() > 3.0);
  CHECK(node["colours"].get<int>() > 200);
}

} // namespace

TEST_CASE("browser: every LOD renders in headless Chromium with three.js, and the normal map helps", "[e2e][browser]") {
  const std::string missing = missing_browser();
  if (!missing.empty()) {
    // CTest's SKIP_REGULAR_EXPRESSION (tests/e2e/CMakeLists.txt) reports this test skipped
    std::printf("SKIPPED: browser test: %s\n", missing.c_str());
    std::fflush(stdout);
    return;
  }
  const fs::path input = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const fs::path dir = qptest::temp_dir("e2e-browser");
  const json png = convert(input, dir / "png", "");
  // the WebP asset only has to decode: two levels and a 1024 atlas keep it quick
  const json webp = convert(input, dir / "webp", "--texture-format webp --levels 2 --atlas-size 1024");
  REQUIRE(webp["textures"]["color"]["gltf"] == "webp");
  const int lods = static_cast<int>(png["lods"].size());
  REQUIRE(lods >= 2);
  std::string args = q(dir / "png" / "asset.glb");
  for (int i = 0; i < lods; ++i) args += " " + q(dir / "png" / "lod" / ("LOD" + std::to_string(i) + ".glb"));
  args += " " + q(dir / "webp" / "asset.glb");
  const fs::path script = fs::path(QUADPARAM_SOURCE_DIR) / "tests" / "e2e" / "node" / "render_gltf.mjs";
  const auto r = qptest::run_command("node " + q(script) + " " + q(QUADPARAM_NODE_DIR) + " " + q(chromium_path()) + " " +
                                         q(input) + " " + q(dir / "shots") + " " + args,
                                     240);
  INFO("stderr: " << r.err.substr(0, 4000));
  INFO("stdout: " << r.out.substr(0, 4000));
  REQUIRE(r.exit_code == 0);
  const json v = json::parse(r.out.substr(0, r.out.find('\n')));
  CHECK(v["console_errors"].empty());
  REQUIRE(v["files"].size() == static_cast<std::size_t>(lods + 2));
  // asset.glb: one node per LOD (finest first), each with its own mesh as report.json lists them
  for (const std::size_t f : {std::size_t(0), static_cast<std::size_t>(lods + 1)}) {
    const json& report = f == 0 ? png : webp;
    const json& nodes = v["files"][f]["nodes"];
    REQUIRE(nodes.size() == report["lods"].size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      CHECK(nodes[i]["name"] == "spot_LOD" + std::to_string(i));
      CHECK(nodes[i]["triangles"].get<long long>() == report["lods"][i]["triangles"].get<long long>());
      check_not_blank(nodes[i]);
    }
  }
  // lod/LOD{i}.glb: the LOD alone
  for (int i = 0; i < lods; ++i) {
    const json& nodes = v["files"][1 + i]["nodes"];
    REQUIRE(nodes.size() == 1);
    CHECK(nodes[0]["name"] == "spot_LOD" + std::to_string(i));
    CHECK(nodes[0]["triangles"].get<long long>() == png["lods"][i]["triangles"].get<long long>());
    check_not_blank(nodes[0]);
  }
  // the coarsest LOD: its normal map brings its shading closer to the input's
  const json& n = v["normal_map"];
  INFO(n.dump());
  CHECK(n["node"] == "spot_LOD" + std::to_string(lods - 1));
  CHECK(n["has_normal_map"].get<bool>());
  CHECK(n["pixels"].get<int>() > 10000);
  CHECK(n["error_with"].get<double>() < 0.8 * n["error_without"].get<double>());
  std::printf("browser test: %s; coarsest LOD (%lld triangles) against the input: mean luminance error %.2f with its "
              "normal map, %.2f without (%d pixels)\n",
              v["browser"].get<std::string>().c_str(), png["lods"][lods - 1]["triangles"].get<long long>(),
              n["error_with"].get<double>(), n["error_without"].get<double>(), n["pixels"].get<int>());
  fs::remove_all(dir);
}
