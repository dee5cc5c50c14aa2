// Progress lines / bars on stderr for the quadparam tool.
#include "progress.h"

#include <sys/resource.h>
#include <unistd.h>

namespace qp_tool {

Progress::Progress(bool quiet, int total_stages)
    : quiet_(quiet), tty_(::isatty(STDERR_FILENO) == 1), total_(total_stages) {}

void Progress::stage(const std::string& name) {
  done();
  current_ = name;
  ++index_;
  start_ = std::chrono::steady_clock::now();
  if (quiet_) return;
  if (tty_) {
    const int width = 24;
    const int filled = total_ > 0 ? (width * (index_ - 1)) / total_ : 0;
    std::fprintf(stderr, "\r[%-*s] %d/%d %-40s", width, std::string(filled, '#').c_str(), index_, total_, name.c_str());
  } else {
    std::fprintf(stderr, "quadparam: [%d/%d] %s\n", index_, total_, name.c_str());
  }
  std::fflush(stderr);
}

void Progress::done() {
  if (current_.empty()) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!quiet_) {
    if (tty_)
      std::fprintf(stderr, "\r%-80s\r", "");
    std::fprintf(stderr, "quadparam: %s done in %.2f s\n", current_.c_str(), s);
    std::fflush(stderr);
  }
  current_.clear();
}

void Progress::warn(const std::string& message) {
  if (quiet_) return;
  if (tty_) std::fprintf(stderr, "\r%-80s\r", "");
  std::fprintf(stderr, "Warning: %s\n", message.c_str());
  std::fflush(stderr);
}

void Progress::note(const std::string& message) {
  if (quiet_) return;
  if (tty_) std::fprintf(stderr, "\r%-80s\r", "");
  std::fprintf(stderr, "quadparam: %s\n", message.c_str());
  std::fflush(stderr);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0; // ru_maxrss is KiB on Linux
}

} // namespace qp_tool
