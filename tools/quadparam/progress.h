#pragma once
// Progress on stderr: a bar per stage when stderr is a terminal, plain stage lines when not, nothing
// with --quiet. Also collects wall-clock timings per stage.
#include <chrono>
#include <cstdio>
#include <string>

namespace qp_tool {

class Progress {
public:
  Progress(bool quiet, int total_stages);
  //! Starts a stage (ends the previous one).
  void stage(const std::string& name);
  //! Ends the current stage; prints its time.
  void done();
  //! A warning line ("Warning: ..."); nothing with --quiet.
  void warn(const std::string& message);
  //! An information line ("quadparam: ..."); nothing with --quiet.
  void note(const std::string& message);

private:
  bool quiet_;
  bool tty_;
  int total_;
  int index_ = 0;
  std::string current_;
  std::chrono::steady_clock::time_point start_;
};

//! Seconds since construction.
class Timer {
public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  std::chrono::steady_clock::time_point start_;
};

//! Peak resident set size of this process in MiB.
double peak_rss_mb();

} // namespace qp_tool
