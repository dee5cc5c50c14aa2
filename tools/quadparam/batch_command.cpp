// quadparam batch: one `convert` child process per model (the quadparam executable itself, no shell),
// at most --jobs at once, each in its own process group with its wall-time and memory caps; status
// lines, resume, shards and the summary. DESIGN.md's command-line contract; README "Batch".
#include "batch.h"
#include "batch_inputs.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace qp_tool {

namespace {

sigset_t batch_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) sigaddset(&set, sig);
  return set;
}

int available_cpus() {
  cpu_set_t cpus;
  if (sched_getaffinity(0, sizeof cpus, &cpus) == 0) return std::max(1, CPU_COUNT(&cpus));
  return std::max(1u, std::thread::hardware_concurrency());
}

//! "--name" of a "--name=value" or "--name" token; empty for a value.
std::string option_name(const std::string& token) {
  if (token.rfind("--", 0) != 0) return "";
  return token.substr(2, token.find('=') == std::string::npos ? std::string::npos : token.find('=') - 2);
}

//! The batch's forwarded options, with those a model's manifest line names replaced by its own.
std::vector<std::string> merged_args(const std::vector<std::string>& global, const std::vector<std::string>& own) {
  std::vector<std::string> names;
  for (const auto& t : own)
    if (!option_name(t).empty()) names.push_back(option_name(t));
  std::vector<std::string> out;
  for (const auto& t : global)
    if (std::find(names.begin(), names.end(), option_name(t)) == names.end()) out.push_back(t);
  out.insert(out.end(), own.begin(), own.end());
  return out;
}

// --- completeness ---------------------------------------------------------------------------------

bool wants(const RunSettings& s, const char* format) {
  return std::find(s.formats.begin(), s.formats.end(), format) != s.formats.end();
}

bool nonempty_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0 && !ec;
}

bool has_staging_leftovers(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(".quadparam-staging", 0) == 0) return true;
  return false;
}

//! A model folder is complete when report.json is a regular file that parses as the report of a
//! convert run (input, domain, hierarchy and atlas blocks), every file that report and the model's
//! options imply is there and not empty (coarse.obj, domain.obj, regions.ply, hierarchy.qph, the
//! colour atlas, level{k}.obj and atlas_normal_level{k}.png for the report's levels, asset.glb and a
//! non-empty lod/ folder for glb, asset.gltf + asset.bin, asset.usdz, asset.usda + textures/), and no
//! staging folder is left. convert renames report.json into place last, after every other file.
struct Completeness {
  bool complete = false;
  std::string missing; //!< the first thing missing, for the status line
  json report;
};

Completeness check_complete(const fs::path& dir, const RunSettings& s) {
  Completeness c;
  std::ifstream in(dir / "report.json", std::ios::binary);
  if (!in) {
    c.missing = "report.json";
    return c;
  }
  c.report = json::parse(in, nullptr, false);
  if (c.report.is_discarded() || !c.report.is_object() || !c.report.contains("input") || !c.report.contains("domain") ||
      !c.report.contains("hierarchy") || !c.report.contains("atlas")) {
    c.missing = "a valid report.json";
    c.report = json();
    return c;
  }
  int levels = s.levels;
  if (c.report["hierarchy"].contains("levels") && c.report["hierarchy"]["levels"].is_number_integer())
    levels = c.report["hierarchy"]["levels"].get<int>();
  // the colour atlas in the format the run chose (--max-size may switch it to JPEG)
  std::string color_format = s.texture_format == "jpg" ? "jpg" : "png";
  if (c.report.contains("budget") && c.report["budget"].contains("color_format") &&
      c.report["budget"]["color_format"].is_string())
    color_format = c.report["budget"]["color_format"].get<std::string>() == "jpg" ? "jpg" : "png";
  // report.json's textures block names the file's format (JPEG beside a WebP colour atlas in glTF)
  if (c.report.contains("textures") && c.report["textures"].is_object() && c.report["textures"].contains("color") &&
      c.report["textures"]["color"].is_object() && c.report["textures"]["color"].contains("file") &&
      c.report["textures"]["color"]["file"].is_string())
    color_format = c.report["textures"]["color"]["file"].get<std::string>() == "jpg" ? "jpg" : "png";
  std::vector<std::string> files{"coarse.obj", "domain.obj", "regions.ply", "hierarchy.qph",
                                 "atlas_color." + color_format};
  for (int k = 0; k < levels; ++k) files.push_back("level" + std::to_string(k) + ".obj");
  // one normal map per LOD of the chain report.json lists (and lod/LOD{i}.glb with glb)
  const int n_lods = c.report.contains("lods") && c.report["lods"].is_array() ? static_cast<int>(c.report["lods"].size()) : 0;
  if (n_lods == 0) {
    c.missing = "report.json's lods";
    c.report = json();
    return c;
  }
  for (int i = 0; i < n_lods; ++i) {
    files.push_back("atlas_normal_LOD" + std::to_string(i) + ".png");
    if (wants(s, "glb")) files.push_back("lod/LOD" + std::to_string(i) + ".glb");
  }
  if (wants(s, "glb")) files.push_back("asset.glb");
  if (wants(s, "gltf")) {
    files.push_back("asset.gltf");
    files.push_back("asset.bin");
  }
  if (wants(s, "usdz")) files.push_back("asset.usdz");
  if (wants(s, "usda")) files.push_back("asset.usda");
  for (const auto& f : files)
    if (!nonempty_file(dir / f)) {
      c.missing = f;
      return c;
    }
  std::error_code ec;
  for (const char* sub : {"lod", "textures"}) {
    if ((sub[0] == 'l' && !wants(s, "glb")) || (sub[0] == 't' && !wants(s, "usda"))) continue;
    if (!fs::is_directory(dir / sub, ec) || fs::is_empty(dir / sub, ec)) {
      c.missing = std::string(sub) + "/";
      return c;
    }
  }
  if (has_staging_leftovers(dir)) {
    c.missing = "no staging folder";
    return c;
  }
  c.complete = true;
  return c;
}

//! The headline figures of a report.json, null where absent.
json headline(const json& report) {
  auto get = [&](const char* block, const char* key) -> json {
    if (!report.is_object() || !report.contains(block) || !report[block].is_object() || !report[block].contains(key))
      return nullptr;
    return report[block][key];
  };
  json shape = nullptr;
  if (report.is_object() && report.contains("domain") && report["domain"].contains("shape_number") &&
      report["domain"]["shape_number"].contains("max"))
    shape = report["domain"]["shape_number"]["max"];
  return {{"hausdorff", get("hierarchy", "hausdorff")},
          {"flipped_faces", get("hierarchy", "flipped_faces")},
          {"coarse_faces", get("domain", "coarse_faces")},
          {"shape_max", shape}};
}

// --- output folders -------------------------------------------------------------------------------

//! Whether every folder between OUTROOT and OUTROOT/output that exists is a real folder (not a
//! symlink, not a file): then the model's files land inside OUTROOT.
bool output_path_is_safe(const fs::path& outroot, const std::string& output, std::string& why) {
  fs::path p = outroot;
  for (const auto& part : fs::path(output)) {
    p /= part;
    std::error_code ec;
    const auto st = fs::symlink_status(p, ec);
    if (!fs::exists(st)) return true;
    if (fs::is_symlink(st)) {
      why = p.string() + " is a symlink; the model's files would land outside OUTROOT";
      return false;
    }
    if (!fs::is_directory(st)) {
      why = p.string() + " exists and is not a folder";
      return false;
    }
  }
  return true;
}

//! Removes what a failed or killed convert left: its staging folders, then the model folder and the
//! folders above it up to OUTROOT when they are empty.
void remove_leftovers(const fs::path& outroot, const std::string& output) {
  const fs::path dir = outroot / output;
  std::error_code ec;
  std::vector<fs::path> doomed;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(".quadparam-staging", 0) == 0) doomed.push_back(it->path());
  for (const auto& d : doomed) fs::remove_all(d, ec);
  for (fs::path p = dir; p != outroot && !p.empty() && p.has_relative_path(); p = p.parent_path()) {
    if (!fs::is_directory(p, ec) || !fs::is_empty(p, ec)) break;
    fs::remove(p, ec);
    if (p.lexically_relative(outroot).generic_string().find('/') == std::string::npos) break;
  }
}

// --- children -------------------------------------------------------------------------------------

struct Child {
  std::size_t model = 0;
  pid_t pid = -1;
  int err_fd = -1; //!< the child's stderr (a memfd)
  Clock::time_point start;
  std::string kill_reason; //!< "timeout" or "memory" when batch killed it
  double polled_peak_mb = 0;
};

//! Starts `argv` (argv[0] is only a name: the executable is /proc/self/exe) in a process group of
//! its own with stdin and stdout on /dev/null and stderr into err_fd; dies with the batch.
pid_t spawn_child(const std::vector<std::string>& args, int err_fd, double max_memory_mb) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // A backstop beside the polled resident-memory cap: address space for a runaway reservation.
  // Generous, because the allocator and thread stacks reserve far more than they touch.
  const rlim_t as_limit = static_cast<rlim_t>((max_memory_mb * 4 + 4096) * 1024 * 1024);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
#if !defined(__SANITIZE_ADDRESS__) // AddressSanitizer reserves terabytes of shadow address space
    if (max_memory_mb > 0) {
      rlimit rl{as_limit, as_limit};
      ::setrlimit(RLIMIT_AS, &rl);
    }
#endif
    const int null_fd = ::open("/dev/null", O_RDWR);
    if (null_fd >= 0) {
      ::dup2(null_fd, 0);
      ::dup2(null_fd, 1);
    }
    ::dup2(err_fd, 2);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGPIPE, SIG_DFL);
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid); // also here: no signal can reach the group before it exists
  return pid;
}

double resident_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/statm");
  long long size = 0, resident = 0;
  if (!(in >> size >> resident)) return 0;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

std::string read_all(int fd) {
  std::string s;
  if (::lseek(fd, 0, SEEK_SET) < 0) return s;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) {
    s.append(buf, static_cast<std::size_t>(n));
    if (s.size() > (1u << 20)) s.erase(0, s.size() - (1u << 19)); // the end is what matters
  }
  return s;
}

//! The child's last "Error: " line, or its last line.
std::string last_error_line(const std::string& err) {
  std::istringstream in(err);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("Error: ", 0) == 0) last_error = line;
  }
  return last_error.empty() ? last : last_error;
}

bool mentions_allocation_failure(const std::string& err) {
  for (const char* s : {"bad_alloc", "out of memory", "Cannot allocate memory", "cannot allocate memory",
                        "failed to map segment", "Resource temporarily unavailable"})
    if (err.find(s) != std::string::npos) return true;
  return false;
}

// --- the run --------------------------------------------------------------------------------------

struct Outcome {
  std::string status; //!< done, failed, skipped, refused
  std::string reason;
  json exit_code = nullptr;
  double seconds = 0;
  json peak_mb = nullptr;
  json figures = headline(json());
  std::string message;
};

class BatchRun {
public:
  explicit BatchRun(const BatchSettings& s) : s_(s) {}

  int run() {
    if (s_.inputs.empty() && s_.manifests.empty()) {
      std::fprintf(stderr, "Error: batch: no INPUTS and no --manifest\n");
      return 1;
    }
    int shard_index = 0, shard_count = 1;
    if (!s_.shard.empty()) {
      char tail = 0;
      if (std::sscanf(s_.shard.c_str(), "%d/%d%c", &shard_index, &shard_count, &tail) != 2 || shard_count < 1 ||
          shard_index < 0 || shard_index >= shard_count) {
        std::fprintf(stderr, "Error: --shard %s: expected I/N with 0 <= I < N\n", s_.shard.c_str());
        return 1;
      }
    }
    std::string error;
    const auto base = s_.parse_model_args(s_.model_args, error);
    if (!base) {
      std::fprintf(stderr, "Error: %s\n", error.c_str());
      return 1;
    }
    outroot_ = fs::path(s_.outroot);
    std::error_code ec;
    if (fs::exists(outroot_, ec) && !fs::is_directory(outroot_, ec)) {
      std::fprintf(stderr, "Error: %s: exists and is not a folder\n", s_.outroot.c_str());
      return 1;
    }

    for (const std::string& input : s_.inputs)
      if (fs::is_directory(input, ec) && fs::exists(outroot_, ec) && fs::equivalent(input, outroot_, ec)) {
        std::fprintf(stderr, "Error: %s: OUTROOT is the input folder %s; choose another -o folder\n",
                     s_.outroot.c_str(), input.c_str());
        return 1;
      }
    BatchInputs inputs = collect_models(s_);
    for (const auto& e : inputs.errors) std::fprintf(stderr, "Error: %s\n", e.c_str());
    if (!inputs.errors.empty()) return 2;
    for (const auto& p : inputs.problems) std::fprintf(stderr, "batch: %s\n", p.c_str());
    invalid_lines_ = inputs.invalid_manifest_lines;
    for (std::size_t i = 0; i < inputs.models.size(); ++i)
      if (static_cast<int>(i % static_cast<std::size_t>(shard_count)) == shard_index)
        models_.push_back(std::move(inputs.models[i]));
    total_ = models_.size();

    fs::create_directories(outroot_, ec);
    if (ec) {
      std::fprintf(stderr, "Error: %s: cannot create folder: %s\n", s_.outroot.c_str(), ec.message().c_str());
      return 1;
    }
    const std::string suffix = s_.shard.empty() ? "" : "-" + std::to_string(shard_index) + "-of-" + std::to_string(shard_count);
    jsonl_path_ = outroot_ / ("batch" + suffix + ".jsonl");
    summary_path_ = outroot_ / ("summary" + suffix + ".csv");
    jsonl_fd_ = ::open(jsonl_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (jsonl_fd_ < 0) {
      std::fprintf(stderr, "Error: %s: cannot open: %s\n", jsonl_path_.c_str(), std::strerror(errno));
      return 1;
    }
    threads_ = s_.threads > 0 ? s_.threads : std::max(1, available_cpus() / s_.jobs);
    outcomes_.resize(models_.size());
    settings_.resize(models_.size());

    // Models refused by their paths, or (with --resume) complete already, are settled first; the
    // rest are converted in the stable order.
    std::vector<std::size_t> queue;
    for (std::size_t i = 0; i < models_.size(); ++i) {
      const BatchModel& m = models_[i];
      std::string why;
      if (!m.refused.empty()) {
        settle(i, refused(m.refused, m.message));
        continue;
      }
      std::string parse_error;
      const auto parsed = s_.parse_model_args(merged_args(s_.model_args, m.options), parse_error);
      settings_[i] = parsed ? *parsed : *base;
      if (!output_path_is_safe(outroot_, m.output, why)) {
        settle(i, refused("unsafe_output", why));
        continue;
      }
      if (s_.resume) {
        const Completeness c = check_complete(outroot_ / m.output, settings_[i]);
        if (c.complete) {
          Outcome o;
          o.status = "skipped";
          o.reason = "complete";
          o.figures = headline(c.report);
          settle(i, o);
          continue;
        }
      }
      queue.push_back(i);
    }
    return convert_all(queue);
  }

private:
  static Outcome refused(const std::string& reason, const std::string& message) {
    Outcome o;
    o.status = "refused";
    o.reason = reason;
    o.message = message;
    return o;
  }

  int convert_all(const std::vector<std::size_t>& queue) {
    const sigset_t signals = batch_signals();
    std::size_t next = 0;
    while (next < queue.size() || !running_.empty()) {
      while (next < queue.size() && static_cast<int>(running_.size()) < s_.jobs) start(queue[next++]);
      // Wait for a child's end, a signal or the next cap check.
      double wait_s = 1.0;
      if (s_.max_memory_mb > 0) wait_s = 0.02;
      const auto now = Clock::now();
      for (const Child& c : running_)
        if (s_.max_seconds > 0 && c.kill_reason.empty())
          wait_s = std::min(wait_s, std::max(0.001, s_.max_seconds - seconds_since(c.start, now)));
      timespec ts{static_cast<time_t>(wait_s), static_cast<long>((wait_s - std::floor(wait_s)) * 1e9)};
      const int sig = ::sigtimedwait(&signals, nullptr, &ts);
      if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) return interrupted(sig);
      reap();
      enforce_caps();
    }
    return finish();
  }

  static double seconds_since(Clock::time_point t, Clock::time_point now = Clock::now()) {
    return std::chrono::duration<double>(now - t).count();
  }

  void start(std::size_t i) {
    const BatchModel& m = models_[i];
    const fs::path dir = outroot_ / m.output;
    remove_leftovers(outroot_, m.output); // a killed earlier run's staging folders
    std::error_code ec;
    const bool folder_has_files = fs::is_directory(dir, ec) && !fs::is_empty(dir, ec);
    std::string path = m.path.string();
    if (!path.empty() && path[0] == '-') path = "./" + path;
    std::vector<std::string> args{"quadparam", "convert", path, "-o", dir.string(), "--quiet",
                                  "--threads", std::to_string(threads_)};
    // --resume redoes an incomplete folder: convert replaces its own files there (--force).
    if (s_.force || (s_.resume && folder_has_files)) args.push_back("--force");
    for (const auto& a : merged_args(s_.model_args, m.options)) args.push_back(a);
    Child c;
    c.model = i;
    c.err_fd = ::memfd_create("quadparam-batch-stderr", MFD_CLOEXEC);
    if (c.err_fd < 0) c.err_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    // The memfd must survive exec in the child only as its stderr: dup2 clears FD_CLOEXEC there.
    c.start = Clock::now();
    c.pid = spawn_child(args, c.err_fd, s_.max_memory_mb);
    if (c.pid < 0) {
      Outcome o;
      o.status = "failed";
      o.reason = "spawn";
      o.message = std::string("cannot start a child process: ") + std::strerror(errno);
      ::close(c.err_fd);
      settle(i, o);
      return;
    }
    running_.push_back(c);
  }

  //! The next running child that has exited, taken off running_; false when none has.
  bool next_exited(Child& c, int& status, rusage& usage) {
    for (;;) {
      status = 0;
      usage = rusage{};
      const pid_t pid = ::wait4(-1, &status, WNOHANG, &usage);
      if (pid <= 0) return false;
      auto it = std::find_if(running_.begin(), running_.end(), [&](const Child& r) { return r.pid == pid; });
      if (it == running_.end()) continue;
      c = *it;
      running_.erase(it);
      return true;
    }
  }

  void reap() {
    Child c;
    int status = 0;
    rusage usage{};
    while (next_exited(c, status, usage)) finished(c, status, usage);
  }

  void enforce_caps() {
    const auto now = Clock::now();
    for (Child& c : running_) {
      if (!c.kill_reason.empty()) continue;
      if (s_.max_seconds > 0 && seconds_since(c.start, now) >= s_.max_seconds) c.kill_reason = "timeout";
      else if (s_.max_memory_mb > 0) {
        const double mb = resident_mb(c.pid);
        c.polled_peak_mb = std::max(c.polled_peak_mb, mb);
        if (mb > s_.max_memory_mb) c.kill_reason = "memory";
      }
      if (!c.kill_reason.empty()) ::kill(-c.pid, SIGKILL);
    }
  }

  void finished(const Child& c, int status, const rusage& usage) {
    const BatchModel& m = models_[c.model];
    Outcome o;
    o.seconds = seconds_since(c.start);
    o.peak_mb = std::max(c.polled_peak_mb, static_cast<double>(usage.ru_maxrss) / 1024.0);
    const std::string err = read_all(c.err_fd);
    ::close(c.err_fd);
    o.message = last_error_line(err);
    if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status)) o.exit_code = -WTERMSIG(status);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (!c.kill_reason.empty()) {
      o.status = "failed";
      o.reason = c.kill_reason;
      char buf[128];
      if (c.kill_reason == "timeout") std::snprintf(buf, sizeof buf, "killed after %.1f s (--max-seconds %g)", o.seconds, s_.max_seconds);
      else std::snprintf(buf, sizeof buf, "killed at %.0f MB resident (--max-memory %g)", c.polled_peak_mb, s_.max_memory_mb);
      o.message = buf;
    } else if (code == 0) {
      const Completeness done = check_complete(outroot_ / m.output, settings_[c.model]);
      o.status = done.complete ? "done" : "failed";
      o.reason = done.complete ? "ok" : "incomplete";
      if (!done.complete) o.message = "convert exited 0 but " + done.missing + " is missing";
      o.figures = headline(done.report);
    } else {
      o.status = "failed";
      if (s_.max_memory_mb > 0 && (mentions_allocation_failure(err) || code == 127 || !WIFEXITED(status)))
        o.reason = "memory";
      else if (code == 1) o.reason = "usage";
      else if (code == 2) o.reason = "invalid_input";
      else if (code == 3) o.reason = mentions_allocation_failure(err) ? "memory" : "processing";
      else if (code > 128) o.reason = "signal";
      else if (!WIFEXITED(status)) o.reason = "crash";
      else o.reason = "exit_" + std::to_string(code);
      if (!WIFEXITED(status) && o.message.empty()) o.message = std::string("killed by ") + strsignal(WTERMSIG(status));
    }
    if (o.status != "done") remove_leftovers(outroot_, m.output);
    settle(c.model, o);
  }

  //! Records a model's outcome: its status line (stdout and batch.jsonl, one write each), a progress line.
  void settle(std::size_t i, const Outcome& o) {
    outcomes_[i] = o;
    ++settled_;
    const BatchModel& m = models_[i];
    nlohmann::ordered_json line = {{"input", m.input}, {"output", m.output}, {"status", o.status}, {"reason", o.reason},
                 {"exit_code", o.exit_code}, {"seconds", std::round(o.seconds * 1000) / 1000}, {"peak_mb", o.peak_mb}};
    if (o.peak_mb.is_number()) line["peak_mb"] = std::round(o.peak_mb.get<double>() * 10) / 10;
    for (const auto& [k, v] : o.figures.items()) line[k] = v;
    if (!o.message.empty()) line["message"] = o.message;
    const std::string text = line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    for (std::size_t off = 0; off < text.size();) {
      const ssize_t n = ::write(jsonl_fd_, text.data() + off, text.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    if (!s_.quiet) {
      std::string detail = o.reason;
      if (o.status == "done") {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.1f s, %.0f MB", o.seconds, o.peak_mb.is_number() ? o.peak_mb.get<double>() : 0.0);
        detail = buf;
      } else if (!o.message.empty()) {
        detail += ": " + o.message;
      }
      std::fprintf(stderr, "batch: [%zu/%zu] %s %s (%s)\n", settled_, total_, o.status.c_str(), m.output.c_str(),
                   detail.c_str());
    }
  }

  int interrupted(int sig) {
    // Each child cleans up its staging folder on SIGTERM; one that has not ended in 10 s is killed
    // and cleaned up here. A child that finished its files before the signal is recorded as done.
    for (const Child& c : running_) ::kill(-c.pid, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    const sigset_t signals = batch_signals();
    while (!running_.empty() && Clock::now() < deadline) {
      timespec ts{0, 50 * 1000 * 1000};
      ::sigtimedwait(&signals, nullptr, &ts);
      reap_interrupted();
    }
    for (const Child& c : running_) ::kill(-c.pid, SIGKILL);
    while (!running_.empty()) {
      timespec ts{0, 50 * 1000 * 1000};
      ::sigtimedwait(&signals, nullptr, &ts);
      reap_interrupted();
    }
    std::fprintf(stderr, "Error: batch interrupted by signal %d; %zu of %zu models settled, the rest not started or "
                 "stopped with nothing left (rerun with --resume)\n", sig, settled_, total_);
    return 128 + sig;
  }

  void reap_interrupted() {
    Child c;
    int status = 0;
    rusage usage{};
    while (next_exited(c, status, usage)) {
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        finished(c, status, usage);
      } else {
        ::close(c.err_fd);
        remove_leftovers(outroot_, models_[c.model].output);
      }
    }
  }

  //! summary.csv (one row per model in the stable order: its state, not this run's timings, so an
  //! interrupted and resumed run ends with the same file as an uninterrupted one) and the summary line.
  int finish() {
    std::map<std::string, int> failed_by_reason, refused_by_reason;
    int done = 0, skipped = 0, failed = 0, refused = 0;
    const fs::path tmp = summary_path_.string() + ".tmp-" + std::to_string(::getpid());
    {
      std::ofstream csv(tmp, std::ios::binary);
      csv << "input,output,status,reason,hausdorff,flipped_faces,coarse_faces,shape_max\n";
      auto quote = [](const std::string& s) {
        std::string q = "\"";
        for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        return q + "\"";
      };
      for (std::size_t i = 0; i < models_.size(); ++i) {
        const Outcome& o = outcomes_[i];
        if (o.status == "done") ++done;
        else if (o.status == "skipped") ++skipped;
        else if (o.status == "refused") {
          ++refused;
          ++refused_by_reason[o.reason];
        } else {
          ++failed;
          ++failed_by_reason[o.reason];
        }
        const std::string state = o.status == "skipped" ? "done" : o.status;
        const std::string reason = o.status == "skipped" ? "ok" : o.reason;
        csv << quote(models_[i].input) << ',' << quote(models_[i].output) << ',' << state << ',' << reason;
        for (const char* k : {"hausdorff", "flipped_faces", "coarse_faces", "shape_max"}) {
          csv << ',';
          if (!o.figures[k].is_null()) csv << o.figures[k].dump();
        }
        csv << '\n';
      }
    }
    std::error_code ec;
    fs::rename(tmp, summary_path_, ec);
    ::close(jsonl_fd_);
    auto by_reason = [](const std::map<std::string, int>& counts) {
      std::string s;
      for (const auto& [r, n] : counts) s += (s.empty() ? " (" : ", ") + std::to_string(n) + " " + r;
      return s.empty() ? s : s + ")";
    };
    std::string line = "quadparam batch: " + std::to_string(models_.size()) + " models: " + std::to_string(done) +
                       " done, " + std::to_string(failed) + " failed" + by_reason(failed_by_reason) + ", " +
                       std::to_string(refused) + " refused" + by_reason(refused_by_reason) + ", " +
                       std::to_string(skipped) + " skipped (complete)";
    if (invalid_lines_) line += ", " + std::to_string(invalid_lines_) + " invalid manifest lines skipped";
    std::fprintf(stderr, "%s; %s\n", line.c_str(), summary_path_.c_str());
    return failed + refused > 0 ? 3 : 0;
  }

  const BatchSettings& s_;
  fs::path outroot_, jsonl_path_, summary_path_;
  int jsonl_fd_ = -1;
  int threads_ = 1;
  int invalid_lines_ = 0;
  std::vector<BatchModel> models_;
  std::vector<RunSettings> settings_;
  std::vector<Outcome> outcomes_;
  std::vector<Child> running_;
  std::size_t settled_ = 0, total_ = 0;
};

} // namespace

void block_batch_signals() {
  const sigset_t set = batch_signals();
  ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
  // A closed stdout (the reader of the status lines gone) must not kill the batch mid-run: the
  // lines still go to batch.jsonl. The children get the default back.
  ::signal(SIGPIPE, SIG_IGN);
}

int run_batch(const BatchSettings& settings) { return BatchRun(settings).run(); }

} // namespace qp_tool
