// Determinism of the command line (DESIGN.md "Determinism covers every output byte except
// timings_s and peak_rss_mb"): the same input and seed give byte-identical files across reruns and
// across --threads 1 / --threads 2. Every file of OUTDIR is hashed (report.json after dropping
// those two keys); the runs use the same -o path (each result moved aside afterwards) so a path
// written into an output cannot make runs differ.
#include "test_common.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

//! 64-bit FNV-1a over the bytes, printed as hex, with the size.
std::string fingerprint(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%016llx/%zu", static_cast<unsigned long long>(h), bytes.size());
  return buf;
}

//! The comparable content of one output file: report.json without its run-dependent keys.
std::string comparable(const fs::path& p) {
  std::string bytes = slurp(p);
  if (p.filename() == "report.json") {
    nlohmann::json j = nlohmann::json::parse(bytes); // throws (fails the test) on malformed JSON
    j.erase("timings_s");
    j.erase("peak_rss_mb");
    bytes = j.dump(1);
  }
  return bytes;
}

//! Relative path -> fingerprint of every file under dir.
std::map<std::string, std::string> hashes(const fs::path& dir) {
  std::map<std::string, std::string> h;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) h[fs::relative(e.path(), dir).string()] = fingerprint(comparable(e.path()));
  return h;
}

std::string differences(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  std::ostringstream s;
  for (const auto& [name, h] : a) {
    const auto it = b.find(name);
    if (it == b.end())
      s << name << " only in the first run; ";
    else if (it->second != h)
      s << name << " differs (" << h << " vs " << it->second << "); ";
  }
  for (const auto& [name, h] : b)
    if (!a.count(name)) s << name << " only in the second run; ";
  return s.str();
}

//! Runs quadparam COMMAND on input into dir/out, moves the result to dir/<tag>, returns its hashes.
std::map<std::string, std::string> run(const std::string& command, const fs::path& input, const fs::path& dir,
                                       const std::string& tag, const std::string& options) {
  const fs::path out = dir / "out";
  fs::remove_all(out);
  const std::string cmd = qptest::quadparam_exe().string() + " " + command + " " + input.string() + " -o " +
                          out.string() + " " + options + " --quiet";
  const auto r = qptest::run_command(cmd, 1800);
  INFO(cmd << "\nexit " << r.exit_code << "\n" << r.err);
  REQUIRE_FALSE(r.signaled);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(out / "report.json"));
  fs::rename(out, dir / tag);
  return hashes(dir / tag);
}

void check_deterministic(const std::string& command, const fs::path& input, const std::string& options) {
  const fs::path dir = qptest::temp_dir("determinism");
  const auto a = run(command, input, dir, "a", options + " --threads 2");
  const auto b = run(command, input, dir, "b", options + " --threads 2");
  const auto c = run(command, input, dir, "c", options + " --threads 1");
  std::printf("determinism: %s %s: %zu files compared across 3 runs\n", command.c_str(), input.filename().c_str(),
              a.size());
  CHECK(a.size() >= 4); // the domain outputs at least
  INFO("rerun: " << differences(a, b));
  CHECK(a == b);
  INFO("--threads 1 vs 2: " << differences(a, c));
  CHECK(a == c);
  fs::remove_all(dir);
}

} // namespace

TEST_CASE("fingerprints see every byte", "[e2e][determinism]") {
  CHECK(fingerprint("abc") == fingerprint("abc"));
  CHECK(fingerprint("abc") != fingerprint("abd"));
  CHECK(fingerprint(std::string("a\0b", 3)) != fingerprint(std::string("a\0c", 3)));
}

TEST_CASE("convert is byte-deterministic on a procedural mesh (reruns, --threads 1 vs 2)", "[e2e][determinism]") {
  const fs::path dir = qptest::temp_dir("determinism-in");
  // A torus (genus 1) with per-vertex colours, so colour baking has work.
  quadparam::TriangleMesh m = qptest::make_torus(48, 24);
  for (const auto& p : m.positions)
    m.colors.emplace_back(static_cast<float>(0.5 + 0.4 * p.x()), static_cast<float>(0.5 + 0.4 * p.y()),
                          static_cast<float>(0.5 + 0.8 * p.z()));
  qptest::write_obj(dir / "torus.obj", m);
  check_deterministic("convert", dir / "torus.obj",
                      "--seed 7 --atlas-size 512 --levels 3 --formats glb,gltf,usdz,usda");
  check_deterministic("convert", dir / "torus.obj", "--seed 3 --atlas-size 256 --levels 2 --compress --formats glb");
  check_deterministic("domain", dir / "torus.obj", "--seed 11");
  fs::remove_all(dir);
}

TEST_CASE("convert is byte-deterministic on the textured sample (reruns, --threads 1 vs 2)", "[e2e][determinism]") {
  const fs::path spot = qptest::samples_dir() / "spot_textured" / "spot.obj";
  REQUIRE(fs::exists(spot));
  check_deterministic("convert", spot, "--seed 1 --atlas-size 1024 --levels 3 --formats glb,gltf,usdz,usda");
  // with a size budget (maps halved, JPEG colour, compressed geometry)
  check_deterministic("convert", spot, "--seed 1 --levels 3 --max-size 1.5 --formats glb,usdz");
}
