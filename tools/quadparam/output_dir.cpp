// Atomic output folder and interrupt handling for the quadparam tool.
#include "output_dir.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <pthread.h>
#include <random>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace qp_tool {

namespace {

std::mutex g_mutex;           // guards g_active and the commit phase
OutputDir* g_active = nullptr;
struct CleanupInfo {
  fs::path staging;
  fs::path outdir;
  bool remove_outdir = false;
};
CleanupInfo g_cleanup;
bool g_committed = false; // a run's files are in place: a signal no longer discards anything

// Removes the staging folder while other threads may still be writing into it: the folder is
// renamed away first (an atomic step; later writes into its old path fail, and a writer that
// re-creates the path is caught by the next round), then removed.
void discard_staging(const fs::path& staging) {
  std::error_code ec;
  for (int round = 0; round < 32 && fs::exists(staging, ec); ++round) {
    fs::path doomed = staging;
    doomed += ".discard-" + std::to_string(round);
    fs::rename(staging, doomed, ec);
    if (ec) {
      fs::remove_all(staging, ec);
      continue;
    }
    for (int k = 0; k < 8 && fs::exists(doomed, ec); ++k) fs::remove_all(doomed, ec);
  }
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

} // namespace

OutputDir::OutputDir(const fs::path& outdir, bool force, const std::vector<fs::path>& protected_inputs,
                     const std::vector<std::string>& names)
    : outdir_(outdir) {
  std::error_code ec;
  if (fs::exists(outdir_, ec) && !fs::is_directory(outdir_, ec))
    throw UsageError(outdir_.string() + ": exists and is not a folder");
  if (fs::is_directory(outdir_, ec)) {
    for (const auto& name : names)
      for (const auto& input : protected_inputs)
        if (same_file(outdir_ / name, input))
          throw UsageError(outdir_.string() + ": output '" + name + "' would replace the input file " + input.string() +
                           "; choose another -o folder");
    if (!force && fs::directory_iterator(outdir_, ec) != fs::directory_iterator())
      throw UsageError(outdir_.string() + ": folder exists and is not empty (use --force to replace quadparam's files in it)");
  } else {
    fs::create_directories(outdir_, ec);
    if (ec) throw UsageError(outdir_.string() + ": cannot create folder: " + ec.message());
    created_outdir_ = true;
  }
  std::mt19937_64 rng(static_cast<unsigned long long>(::getpid()) * 0x9E3779B97F4A7C15ull ^
                      static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count()));
  for (int attempt = 0;; ++attempt) {
    staging_ = outdir_ / (".quadparam-staging-" + std::to_string(::getpid()) + "-" + std::to_string(rng() % 1000000));
    if (fs::create_directory(staging_, ec)) break;
    if (attempt > 100) throw std::runtime_error(outdir_.string() + ": cannot create a staging folder");
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  g_active = this;
  g_cleanup = {staging_, outdir_, created_outdir_};
}

OutputDir::~OutputDir() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_active == this) g_active = nullptr;
  std::error_code ec;
  if (!committed_) {
    fs::remove_all(staging_, ec);
    if (created_outdir_) fs::remove(outdir_, ec); // only if still empty
  }
}

fs::path OutputDir::stage(const std::string& name) {
  const fs::path p = staging_ / name;
  fs::create_directories(p.parent_path());
  staged_.push_back(name);
  return p;
}

std::vector<std::string> OutputDir::commit() {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::vector<std::string> written;
  for (const auto& name : staged_) {
    const fs::path from = staging_ / name, to = outdir_ / name;
    std::error_code ec;
    if (!fs::exists(from, ec)) continue;
    fs::create_directories(to.parent_path());
    fs::rename(from, to); // throws on failure
    written.push_back(name);
  }
  std::error_code ec;
  fs::remove_all(staging_, ec);
  committed_ = true;
  g_committed = true;
  g_active = nullptr;
  return written;
}

void install_interrupt_handler() {
  static sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([] {
    for (int received = 0;; ++received) {
      int sig = 0;
      sigwait(&set, &sig);
      std::lock_guard<std::mutex> lock(g_mutex); // waits for a commit in progress
      // After the commit the outputs are complete and the run only prints its summary: it ends by
      // itself (a second signal still stops it at once).
      if (g_committed && received == 0) continue;
      if (g_active) {
        std::error_code ec;
        discard_staging(g_cleanup.staging);
        if (g_cleanup.remove_outdir) fs::remove(g_cleanup.outdir, ec);
        std::fprintf(stderr, "Error: interrupted by signal %d; no output written\n", sig);
      } else {
        std::fprintf(stderr, "Error: interrupted by signal %d\n", sig);
      }
      std::fflush(stderr);
      ::_exit(128 + sig);
    }
  }).detach();
}

} // namespace qp_tool
