// End-to-end tests of the command-line contract (DESIGN.md): exit codes, output folder rules,
// atomic output, protection of the input.
#include "test_common.h"

#include <catch2/catch.hpp>

#include <fstream>

namespace fs = std::filesystem;

namespace {

std::string exe() { return qptest::quadparam_exe().string(); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

} // namespace

TEST_CASE("usage errors exit 1", "[e2e]") {
  CHECK(qptest::run_command(exe()).exit_code == 1);
  CHECK(qptest::run_command(exe() + " frobnicate x").exit_code == 1);
  CHECK(qptest::run_command(exe() + " convert").exit_code == 1);
  CHECK(qptest::run_command(exe() + " convert in.obj -o out --levels 0").exit_code == 1);
  CHECK(qptest::run_command(exe() + " convert in.obj -o out --formats fbx").exit_code == 1);
  CHECK(qptest::run_command(exe() + " convert in.obj -o out --max-triangles 0").exit_code == 1);
  CHECK(qptest::run_command(exe() + " convert in.obj -o out --max-size -1").exit_code == 1);
  CHECK(qptest::run_command(exe() + " --help").exit_code == 0);
  CHECK(qptest::run_command(exe() + " convert --help").out.find("Example:") != std::string::npos);
}

TEST_CASE("missing or invalid input exits 2 with one line and leaves no output", "[e2e]") {
  const fs::path dir = qptest::temp_dir("e2e-missing");
  const std::string cmd = exe() + " convert " + (dir / "nope.obj").string() + " -o " + (dir / "out").string();
  const auto r = qptest::run_command(cmd + " --quiet");
  CHECK(r.exit_code == 2);
  CHECK_FALSE(r.signaled);
  CHECK(count_lines(r.err) == 1); // with --quiet, the error is all there is
  CHECK(r.err.rfind("Error: ", 0) == 0);
  CHECK(r.err.find("nope.obj") != std::string::npos);
  const auto verbose = qptest::run_command(cmd); // progress lines, then one error line
  CHECK(verbose.exit_code == 2);
  CHECK(verbose.err.find("Error: ") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST_CASE("a non-empty output folder is refused without --force and left untouched", "[e2e]") {
  const fs::path dir = qptest::temp_dir("e2e-nonempty");
  qptest::write_obj(dir / "cube.obj", qptest::make_cube_grid(4));
  fs::create_directories(dir / "out");
  { std::ofstream(dir / "out" / "report.json") << "user data"; }
  { std::ofstream(dir / "out" / "notes.txt") << "keep me"; }
  const std::string cmd = exe() + " domain " + (dir / "cube.obj").string() + " -o " + (dir / "out").string() + " --quiet";
  const auto refused = qptest::run_command(cmd);
  CHECK(refused.exit_code == 1);
  CHECK(slurp(dir / "out" / "report.json") == "user data");
  const auto forced = qptest::run_command(cmd + " --force");
  CHECK(forced.exit_code == 0);
  CHECK(slurp(dir / "out" / "report.json") != "user data");
  CHECK(slurp(dir / "out" / "notes.txt") == "keep me"); // --force replaces only quadparam's files
  for (const auto& e : fs::directory_iterator(dir / "out"))
    CHECK(e.path().filename().string().rfind(".quadparam-staging", 0) != 0);
  fs::remove_all(dir);
}

TEST_CASE("outputs never replace the input", "[e2e]") {
  const fs::path dir = qptest::temp_dir("e2e-protect");
  // An input whose name is one of the outputs, in the output folder itself.
  qptest::write_obj(dir / "domain.obj", qptest::make_cube_grid(4));
  const std::string before = slurp(dir / "domain.obj");
  const auto r = qptest::run_command(exe() + " domain " + (dir / "domain.obj").string() + " -o " + dir.string() +
                                     " --force --quiet");
  CHECK(r.exit_code == 1);
  CHECK(slurp(dir / "domain.obj") == before);
  fs::remove_all(dir);
}
