#pragma once
// Atomic output: every file of a run is written into a staging folder inside OUTDIR and renamed into
// place only when the whole run succeeded. SIGINT / SIGTERM during a run remove the staging folder
// (and OUTDIR if this run created it) and exit non-zero, so no partial output is ever left.
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace qp_tool {

class OutputDir {
public:
  //! Prepares OUTDIR: refuses a non-empty OUTDIR without force, refuses outputs that would replace
  //! any of the protected input files. Throws UsageError (exit 1) on refusal.
  //! \param names the relative file names this run may write (used for the clash checks)
  OutputDir(const std::filesystem::path& outdir, bool force, const std::vector<std::filesystem::path>& protected_inputs,
            const std::vector<std::string>& names);
  ~OutputDir(); // removes the staging folder if commit() was not reached

  //! Path in the staging folder for a relative output name (sub-folders are created).
  std::filesystem::path stage(const std::string& name);
  //! The staging folder, for writers that put several files into a folder themselves; register
  //! what they wrote with adopt().
  const std::filesystem::path& staging() const { return staging_; }
  //! Registers files written directly into staging() (relative names).
  void adopt(const std::vector<std::string>& names) { staged_.insert(staged_.end(), names.begin(), names.end()); }
  //! Renames every staged file into OUTDIR (replacing only those names) and removes the staging folder.
  std::vector<std::string> commit();
  const std::filesystem::path& outdir() const { return outdir_; }

private:
  std::filesystem::path outdir_;
  std::filesystem::path staging_;
  std::vector<std::string> staged_;
  bool created_outdir_ = false;
  bool committed_ = false;
};

//! A refusal that is the caller's to fix (exit code 1).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

//! Blocks SIGINT/SIGTERM in the calling thread (call first in main, before any worker threads
//! exist) and starts a watcher thread that cleans up the active OutputDir and exits with 128+signal.
//! A first signal after OutputDir::commit() is ignored: the outputs are complete and the run ends.
void install_interrupt_handler();

} // namespace qp_tool
