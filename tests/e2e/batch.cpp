// End-to-end tests of `quadparam batch` (DESIGN.md's command-line contract, README "Batch"): the
// same bytes as convert at any --jobs and shard, the shard partition, resume after SIGTERM, the
// time and memory caps, path safety and manifests. Small procedural models, --levels 2
// --atlas-size 256 --formats glb, so each test takes seconds.
#include "test_common.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kFast = " --levels 2 --atlas-size 256 --formats glb";

std::string exe() { return qptest::quadparam_exe().string(); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

//! The comparable bytes of an output file: report.json without its run-dependent keys.
std::string comparable(const fs::path& p) {
  std::string bytes = slurp(p);
  if (p.filename() == "report.json") {
    json j = json::parse(bytes);
    j.erase("timings_s");
    j.erase("peak_rss_mb");
    bytes = j.dump(1);
  }
  return bytes;
}

//! Relative path -> comparable bytes of every file under dir.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).generic_string()] = comparable(e.path());
  return m;
}

//! Every file of `a` equals `b`'s (and the same names); the names that differ.
std::string differences(const fs::path& a, const fs::path& b) {
  const auto ca = contents(a), cb = contents(b);
  std::string d;
  for (const auto& [name, bytes] : ca) {
    const auto it = cb.find(name);
    if (it == cb.end()) d += name + " missing in " + b.string() + "; ";
    else if (it->second != bytes) d += name + " differs; ";
  }
  for (const auto& [name, bytes] : cb)
    if (!ca.count(name)) d += name + " missing in " + a.string() + "; ";
  return d;
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(json::parse(line)); // throws (fails) on a broken line
  return lines;
}

//! status line of each output in a batch.jsonl
std::map<std::string, json> by_output(const std::vector<json>& lines) {
  std::map<std::string, json> m;
  for (const auto& l : lines) m[l["output"].get<std::string>()] = l;
  return m;
}

//! No staging folder and no stray temporary anywhere under dir.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".quadparam-staging") != std::string::npos || name.find(".tmp-") != std::string::npos)
      found.push_back(e.path().string());
  }
  return found;
}

//! A small library: four procedural models, one in a sub-folder.
void write_library(const fs::path& dir) {
  fs::create_directories(dir / "sub");
  qptest::write_obj(dir / "cube.obj", qptest::make_cube_grid(4));
  qptest::write_obj(dir / "torus.obj", qptest::make_torus(24, 12));
  qptest::write_obj(dir / "sub" / "sphere.obj", qptest::make_icosphere(2));
  qptest::write_obj(dir / "sub" / "tube.obj", qptest::make_open_cylinder(16, 6));
  std::ofstream(dir / "notes.txt") << "not a model\n";
}

//! Runs convert on one model into out (the reference a batch folder must equal).
void reference_convert(const fs::path& model, const fs::path& out, const std::string& extra = "") {
  const auto r = qptest::run_command(exe() + " convert " + model.string() + " -o " + out.string() + kFast +
                                     " --threads 2 --quiet" + extra);
  REQUIRE(r.exit_code == 0);
}

//! Starts the quadparam executable with args in the background (stdout, stderr to files).
pid_t start_background(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  std::vector<std::string> all{exe()};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int count_lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

} // namespace

TEST_CASE("batch --jobs 2 writes every model exactly as convert does", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-folder");
  write_library(dir / "lib");
  const auto r = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " + (dir / "out").string() +
                                     kFast + " --jobs 2 --threads 1", 300);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto lines = json_lines(r.out);
  REQUIRE(lines.size() == 4);
  CHECK(slurp(dir / "out" / "batch.jsonl") == r.out); // the same lines, appended to batch.jsonl
  for (const auto& l : lines) {
    CHECK(l["status"] == "done");
    CHECK(l["exit_code"] == 0);
    CHECK(l["hausdorff"].is_number());
    CHECK(l["coarse_faces"].get<int>() > 0);
    CHECK(l["peak_mb"].get<double>() > 1);
  }
  const auto status = by_output(lines);
  for (const std::string rel : {"cube.obj", "torus.obj", "sub/sphere.obj", "sub/tube.obj"}) {
    REQUIRE(status.count(rel));
    const fs::path ref = dir / "ref" / rel;
    reference_convert(dir / "lib" / rel, ref);
    CHECK(differences(dir / "out" / rel, ref) == "");
  }
  // summary.csv: a header and one row per model; the summary line on stderr.
  CHECK(count_lines(dir / "out" / "summary.csv") == 5);
  CHECK(r.err.find("4 models: 4 done, 0 failed") != std::string::npos);
  CHECK(leftovers(dir / "out").empty());
  // The input folder is never written.
  CHECK(std::distance(fs::recursive_directory_iterator(dir / "lib"), {}) == 6);
  // Without --resume the finished folders are not replaced: convert refuses them (usage) one by one.
  const auto again = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " +
                                         (dir / "out").string() + kFast + " --quiet");
  CHECK(again.exit_code == 3);
  for (const auto& l : json_lines(again.out)) CHECK(l["reason"] == "usage");
  CHECK(differences(dir / "out" / "cube.obj", dir / "ref" / "cube.obj") == "");
  fs::remove_all(dir);
}

TEST_CASE("batch --shard I/N covers every model exactly once, the same bytes in any shard", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-shard");
  write_library(dir / "lib");
  qptest::write_obj(dir / "lib" / "tetra.obj", qptest::make_tetrahedron());
  std::multiset<std::string> seen;
  for (int i = 0; i < 3; ++i) {
    const auto r = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " + (dir / "out").string() +
                                       kFast + " --threads 1 --quiet --shard " + std::to_string(i) + "/3", 300);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    const fs::path jsonl = dir / "out" / ("batch-" + std::to_string(i) + "-of-3.jsonl");
    REQUIRE(fs::exists(jsonl));
    for (const auto& l : json_lines(slurp(jsonl))) {
      CHECK(l["status"] == "done");
      seen.insert(l["output"].get<std::string>());
    }
    CHECK(fs::exists(dir / "out" / ("summary-" + std::to_string(i) + "-of-3.csv")));
  }
  CHECK(seen == std::multiset<std::string>{"cube.obj", "sub/sphere.obj", "sub/tube.obj", "tetra.obj", "torus.obj"});
  // Sorted order cube, sub/sphere, sub/tube, tetra, torus: shard 0 takes 0 and 3.
  CHECK(by_output(json_lines(slurp(dir / "out" / "batch-0-of-3.jsonl"))).count("tetra.obj") == 1);
  CHECK(qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o x --shard 3/3").exit_code == 1);
  CHECK(qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o x --shard 1").exit_code == 1);
  // The same model from an unsharded run with --jobs 2 and another thread count: the same bytes.
  const auto whole = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " +
                                         (dir / "whole").string() + kFast + " --jobs 2 --threads 2 --quiet", 300);
  CHECK(whole.exit_code == 0);
  for (const std::string rel : {"cube.obj", "sub/sphere.obj", "sub/tube.obj", "tetra.obj", "torus.obj"})
    CHECK(differences(dir / "out" / rel, dir / "whole" / rel) == "");
  fs::remove_all(dir);
}

TEST_CASE("batch killed with SIGTERM leaves nothing partial, --resume redoes nothing complete", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-resume");
  write_library(dir / "lib");
  qptest::write_obj(dir / "lib" / "sub" / "torus2.obj", qptest::make_torus(30, 14));
  const std::vector<std::string> args{"batch", (dir / "lib").string(), "-o", (dir / "out").string(), "--levels", "2",
                                      "--atlas-size", "256", "--formats", "glb", "--threads", "1", "--jobs", "1"};
  const pid_t pid = start_background(args, dir / "first.out", dir / "first.err");
  REQUIRE(pid > 0);
  // Wait for the first model to finish, then stop the batch while the second one runs.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_lines(dir / "out" / "batch.jsonl") < 1 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGTERM);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  INFO(slurp(dir / "first.err"));
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 128 + SIGTERM);
  const auto first = json_lines(slurp(dir / "out" / "batch.jsonl")); // every line whole
  REQUIRE(first.size() >= 1);
  REQUIRE(first.size() < 5);
  CHECK(leftovers(dir / "out").empty());
  // Every model folder is complete or absent; remember the finished ones' report.json times.
  std::map<std::string, fs::file_time_type> finished;
  for (const auto& l : first) {
    CHECK(l["status"] == "done");
    finished[l["output"]] = fs::last_write_time(dir / "out" / l["output"].get<std::string>() / "report.json");
  }
  for (const std::string rel : {"cube.obj", "torus.obj", "sub/sphere.obj", "sub/tube.obj", "sub/torus2.obj"})
    if (!finished.count(rel)) CHECK_FALSE(fs::exists(dir / "out" / rel));

  const auto resumed = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " +
                                           (dir / "out").string() + kFast + " --threads 1 --resume", 300);
  INFO(resumed.err);
  CHECK(resumed.exit_code == 0);
  const auto second = by_output(json_lines(resumed.out));
  REQUIRE(second.size() == 5);
  for (const auto& [rel, l] : second) {
    if (finished.count(rel)) {
      CHECK(l["status"] == "skipped");
      CHECK(l["reason"] == "complete");
      CHECK(fs::last_write_time(dir / "out" / rel / "report.json") == finished[rel]); // not redone
    } else {
      CHECK(l["status"] == "done");
    }
  }
  // The final summary equals an uninterrupted run's.
  const auto whole = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " +
                                         (dir / "whole").string() + kFast + " --threads 1 --jobs 2 --quiet", 300);
  CHECK(whole.exit_code == 0);
  CHECK(slurp(dir / "out" / "summary.csv") == slurp(dir / "whole" / "summary.csv"));
  for (const auto& [rel, l] : second) CHECK(differences(dir / "out" / rel, dir / "whole" / rel) == "");
  // A folder made incomplete (a file removed) is not complete: --resume converts it again.
  fs::remove(dir / "out" / "cube.obj" / "level1.obj");
  const auto repair = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " +
                                          (dir / "out").string() + kFast + " --threads 1 --resume --quiet", 300);
  CHECK(repair.exit_code == 0);
  const auto third = by_output(json_lines(repair.out));
  CHECK(third.at("cube.obj")["status"] == "done");
  CHECK(third.at("torus.obj")["status"] == "skipped");
  CHECK(differences(dir / "out" / "cube.obj", dir / "whole" / "cube.obj") == "");
  fs::remove_all(dir);
}

//! The pid of a child of `parent` whose command line holds `needle`, or -1.
pid_t find_child(pid_t parent, const std::string& needle) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::string stat = slurp(e.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 2));
    char state = 0;
    int ppid = 0;
    fields >> state >> ppid;
    if (ppid != parent) continue;
    std::string cmdline = slurp(e.path() / "cmdline");
    if (cmdline.find(needle) != std::string::npos) return static_cast<pid_t>(std::stoi(name));
  }
  return -1;
}

TEST_CASE("batch kills a hanging model at --max-seconds and carries on", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-hang");
  fs::create_directories(dir / "lib");
  // The readers refuse what is not a regular file, so a FIFO cannot make one wait (it is reported as
  // invalid input at once). The hang is made here instead: the first model's convert is stopped
  // (SIGSTOP) as soon as it starts, so it never ends; the batch must kill it at its cap and go on.
  REQUIRE(::mkfifo((dir / "lib" / "fifo.obj").c_str(), 0644) == 0);
  qptest::write_obj(dir / "lib" / "a_hang.obj", qptest::make_icosphere(6));
  qptest::write_obj(dir / "lib" / "ok.obj", qptest::make_cube_grid(4));
  const std::vector<std::string> args{"batch", (dir / "lib").string(), "-o", (dir / "out").string(), "--levels", "2",
                                      "--atlas-size", "256", "--formats", "glb", "--threads", "1", "--jobs", "1",
                                      "--max-seconds", "15"};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_background(args, dir / "batch.out", dir / "batch.err");
  REQUIRE(pid > 0);
  pid_t hung = -1;
  while (hung < 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    hung = find_child(pid, "a_hang.obj");
    if (hung < 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(hung > 0);
  ::kill(hung, SIGSTOP);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string err = slurp(dir / "batch.err");
  INFO(err);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 3); // a model failed
  const auto lines = by_output(json_lines(slurp(dir / "batch.out")));
  REQUIRE(lines.size() == 3);
  CHECK(lines.at("a_hang.obj")["status"] == "failed");
  CHECK(lines.at("a_hang.obj")["reason"] == "timeout");
  CHECK(lines.at("a_hang.obj")["exit_code"] == -SIGKILL);
  CHECK(lines.at("a_hang.obj")["seconds"].get<double>() >= 15.0);
  CHECK(lines.at("a_hang.obj")["seconds"].get<double>() < 17.0);
  CHECK(lines.at("fifo.obj")["status"] == "failed");
  CHECK(lines.at("fifo.obj")["reason"] == "invalid_input");
  CHECK(lines.at("fifo.obj")["exit_code"] == 2);
  CHECK(lines.at("fifo.obj")["message"].get<std::string>().find("not a regular file") != std::string::npos);
  CHECK(lines.at("ok.obj")["status"] == "done"); // the batch carried on after the hung model
  CHECK(seconds < 90);
  CHECK_FALSE(fs::exists(dir / "out" / "a_hang.obj")); // nothing partial
  CHECK_FALSE(fs::exists(dir / "out" / "fifo.obj"));
  CHECK(fs::exists(dir / "out" / "ok.obj" / "report.json"));
  CHECK(leftovers(dir / "out").empty());
  CHECK(err.find("2 failed (1 invalid_input, 1 timeout)") != std::string::npos);
  CHECK(::kill(hung, 0) == -1); // killed and reaped, not left stopped
  fs::remove_all(dir);
}

TEST_CASE("batch --max-memory kills a model beyond its cap and reports it as memory", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-memory");
  const fs::path spot = qptest::samples_dir() / "spot_textured" / "spot.obj";
  const auto r = qptest::run_command(exe() + " batch " + spot.string() + " -o " + (dir / "out").string() + kFast +
                                     " --threads 1 --max-memory 50", 120);
  INFO(r.err);
  CHECK(r.exit_code == 3);
  const auto lines = json_lines(r.out);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0]["output"] == "spot.obj");
  CHECK(lines[0]["status"] == "failed");
  CHECK(lines[0]["reason"] == "memory");
  CHECK_FALSE(fs::exists(dir / "out" / "spot.obj"));
  CHECK(leftovers(dir / "out").empty());
  fs::remove_all(dir);
}

TEST_CASE("batch writes nothing outside OUTROOT whatever the input paths hold", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-safety");
  write_library(dir / "lib");
  fs::create_directories(dir / "elsewhere");
  qptest::write_obj(dir / "elsewhere" / "outside.obj", qptest::make_tetrahedron());
  fs::create_directories(dir / "other");
  qptest::write_obj(dir / "other" / "cube.obj", qptest::make_tetrahedron()); // maps to cube.obj too
  fs::create_symlink(dir / "elsewhere" / "outside.obj", dir / "lib" / "link_out.obj");
  fs::create_symlink(dir / "lib" / "cube.obj", dir / "lib" / "sub" / "link_in.obj"); // inside: the same file
  fs::create_directory_symlink(dir / "elsewhere", dir / "lib" / "folder_link");
  // OUTROOT/torus.obj is a symlink to a folder outside: the model is refused, nothing goes there.
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "trap");
  fs::create_directory_symlink(dir / "trap", dir / "out" / "torus.obj");
  // A manifest climbing out with "..", an absolute path, and an "output" that escapes.
  fs::create_directories(dir / "m");
  std::ofstream(dir / "m" / "list.txt") << "../elsewhere/outside.obj\n"
                                        << (dir / "lib" / "sub" / "tube.obj").string() << "\n"
                                        << "{\"input\": \"../lib/sub/sphere.obj\", \"output\": \"../../evil\"}\n";
  const auto r = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " " + (dir / "other").string() +
                                     " --manifest " + (dir / "m" / "list.txt").string() + " -o " +
                                     (dir / "out").string() + kFast + " --threads 1 --jobs 2", 300);
  INFO(r.err);
  CHECK(r.exit_code == 3); // refusals are failures of the batch
  const auto status = by_output(json_lines(r.out));
  CHECK(status.at("link_out.obj")["status"] == "refused");
  CHECK(status.at("link_out.obj")["reason"] == "symlink_outside");
  CHECK(status.at("torus.obj")["status"] == "refused");
  CHECK(status.at("torus.obj")["reason"] == "unsafe_output");
  CHECK(fs::is_empty(dir / "trap"));
  // "../elsewhere/outside.obj" is named by its file name; the absolute tube is the same file as the
  // folder's sub/tube.obj (converted once); two cube.obj inputs: the second gets "cube.obj~2".
  CHECK(status.at("outside.obj")["status"] == "done");
  CHECK(status.at("cube.obj")["status"] == "done");
  CHECK(status.at("cube.obj~2")["status"] == "done");
  CHECK(status.at("sub/tube.obj")["status"] == "done");
  CHECK(status.count("sub/link_in.obj") == 0); // a symlink to cube.obj inside the folder: converted once
  CHECK(status.size() == 7);
  CHECK(r.err.find("list.txt:3") != std::string::npos); // the escaping "output" line is skipped
  CHECK(r.err.find("folder symlink not followed") != std::string::npos);
  // Nothing beside the inputs and OUTROOT was created, and the inputs are untouched.
  std::set<std::string> top;
  for (const auto& e : fs::directory_iterator(dir)) top.insert(e.path().filename().string());
  CHECK(top == std::set<std::string>{"elsewhere", "lib", "m", "other", "out", "trap"});
  CHECK(std::distance(fs::directory_iterator(dir / "elsewhere"), {}) == 1);
  CHECK(std::distance(fs::directory_iterator(dir / "other"), {}) == 1);
  CHECK_FALSE(fs::exists(dir.parent_path() / "evil"));
  // OUTROOT may not be an input folder (its models' folders would be named like its files).
  const auto same = qptest::run_command(exe() + " batch " + (dir / "lib").string() + " -o " + (dir / "lib").string());
  CHECK(same.exit_code == 1);
  CHECK(same.err.find("OUTROOT is the input folder") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("batch manifests: per-model options, invalid lines reported and skipped", "[e2e][batch]") {
  const fs::path dir = qptest::temp_dir("batch-manifest");
  fs::create_directories(dir / "lib");
  qptest::write_obj(dir / "lib" / "a.obj", qptest::make_cube_grid(4));
  qptest::write_obj(dir / "lib" / "b.obj", qptest::make_torus(24, 12));
  std::ofstream(dir / "list.jsonl") << "# models\n"
                                    << "lib/a.obj\n"
                                    << "{\"input\": \"lib/b.obj\", \"options\": [\"--up-axis\", \"Z\", \"--unit-scale\", \"0.01\"]}\n"
                                    << "{\"input\": \"lib/b.obj\"\n"
                                    << "{\"input\": \"lib/missing.obj\"}\n"
                                    << "{\"input\": \"lib/a.obj\", \"options\": [\"--levels\", \"99\"]}\n"
                                    << "{\"input\": \"lib/a.obj\", \"options\": [\"-o\", \"/tmp\"]}\n"
                                    << "{\"input\": \"lib/a.obj\", \"colour\": 1}\n";
  const auto r = qptest::run_command(exe() + " batch --manifest " + (dir / "list.jsonl").string() + " -o " +
                                     (dir / "out").string() + kFast + " --threads 1 --jobs 2", 300);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  const auto status = by_output(json_lines(r.out));
  REQUIRE(status.size() == 2);
  CHECK(status.at("lib/a.obj")["status"] == "done");
  CHECK(status.at("lib/b.obj")["status"] == "done");
  for (int line : {4, 5, 6, 7, 8}) CHECK(r.err.find("list.jsonl:" + std::to_string(line) + ":") != std::string::npos);
  CHECK(r.err.find("5 invalid manifest lines skipped") != std::string::npos);
  // b.obj got its own options: the same bytes as convert with them.
  reference_convert(dir / "lib" / "b.obj", dir / "ref_b", " --up-axis Z --unit-scale 0.01");
  CHECK(differences(dir / "out" / "lib" / "b.obj", dir / "ref_b") == "");
  reference_convert(dir / "lib" / "a.obj", dir / "ref_a");
  CHECK(differences(dir / "out" / "lib" / "a.obj", dir / "ref_a") == "");
  // A manifest named as an INPUT (by its extension) is read the same way.
  const auto positional = qptest::run_command(exe() + " batch " + (dir / "list.jsonl").string() + " -o " +
                                              (dir / "out2").string() + kFast + " --threads 1 --quiet", 300);
  CHECK(positional.exit_code == 0);
  CHECK(by_output(json_lines(positional.out)).size() == 2);
  CHECK(differences(dir / "out2" / "lib" / "b.obj", dir / "ref_b") == "");
  fs::remove_all(dir);
}
