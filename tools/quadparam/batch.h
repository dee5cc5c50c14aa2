#pragma once
// quadparam batch: converts a library of models, each in a child process of its own (the quadparam
// executable running `convert`) with its own time and memory caps, into OUTROOT/<relative path>/,
// exactly as `convert` writes it; a JSON status line per model, resumable, sharded by a stable order.
#include "settings.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace qp_tool {

//! Parses a list of domain / convert options (as `convert` takes them, without MESH and -o) into
//! the settings they give; returns the CLI's error message in `error` and nullopt when invalid.
using ModelArgsParser = std::function<std::optional<RunSettings>(const std::vector<std::string>& args, std::string& error)>;

struct BatchSettings {
  std::vector<std::string> inputs;    //!< folders (searched) and model files
  std::vector<std::string> manifests; //!< --manifest FILE (repeatable)
  std::string outroot;                //!< -o OUTROOT
  int jobs = 1;                       //!< models converted at once
  std::string shard;                  //!< "I/N": the models whose index in the stable order is I mod N
  bool resume = false;                //!< skip models whose complete output is there
  double max_seconds = 0;             //!< wall-time cap per model, 0 = none
  double max_memory_mb = 0;           //!< resident-memory cap per model, 0 = none
  int threads = 0;                    //!< --threads of each convert; 0 = the CPUs / jobs
  bool force = false;                 //!< passed to convert: replace quadparam's files in a model folder
  bool quiet = false;                 //!< no progress lines (status lines and the summary stay)
  //! Domain / convert options given to batch, forwarded to every convert ("--name=value" tokens,
  //! "--flag" for flags); a manifest line's own options replace those of the same name.
  std::vector<std::string> model_args;
  ModelArgsParser parse_model_args;
};

//! Blocks SIGINT, SIGTERM, SIGHUP and SIGCHLD in the calling thread (call first in main, before any
//! thread exists): batch waits for them itself, kills its children and exits 128+signal.
void block_batch_signals();

//! Runs the batch; returns the exit code: 0 every model done or already complete, 1 usage error,
//! 2 an input that cannot be read, 3 one or more models failed or were refused, 128+signal when
//! interrupted.
int run_batch(const BatchSettings& settings);

} // namespace qp_tool
