#pragma once
// The models of a batch: found in folders, named on the command line or listed in manifests, each
// with the folder under OUTROOT it is written to. The mapping is made over every input before any
// sharding, so every shard of a library sees the same list in the same order.
#include "batch.h"

#include <filesystem>
#include <string>
#include <vector>

namespace qp_tool {

struct BatchModel {
  std::string input;                //!< the input as the user named it (folder-relative for folder inputs)
  std::filesystem::path path;       //!< the file convert reads
  std::string output;               //!< folder under OUTROOT, '/'-separated, never "..", never absolute
  std::vector<std::string> options; //!< a manifest line's own options
  std::string refused;              //!< non-empty: not converted; the reason ("symlink_outside", "output_clash")
  std::string message;              //!< what was refused or renamed, for the status line
};

struct BatchInputs {
  std::vector<BatchModel> models;     //!< sorted by output: the stable order --shard counts in
  std::vector<std::string> problems;  //!< one line each: skipped manifest lines, duplicates, renamed outputs
  int invalid_manifest_lines = 0;
  std::vector<std::string> errors;    //!< inputs that cannot be read at all (missing folder, unreadable manifest)
};

//! The readable mesh formats by file extension (case-insensitive): obj ply off stl glb gltf.
bool is_model_file_name(const std::filesystem::path& path);

//! Whether a relative output name is safe under OUTROOT: not empty, not absolute, no "", "." or
//! ".." component, no staging name, not one of batch's own files.
bool is_safe_output_name(const std::string& name);

//! Collects the models of folders, files and manifests. OUTROOT is never searched.
BatchInputs collect_models(const BatchSettings& settings);

} // namespace qp_tool
