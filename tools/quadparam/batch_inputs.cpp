// The models of a batch: folder search, manifests, the output folder of each model and its checks.
#include "batch_inputs.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;

namespace qp_tool {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

//! Whether `path` (canonical) lies inside `root` (canonical) or is it.
bool is_within(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue; // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

fs::path canonical_or_absolute(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  if (ec) c = fs::absolute(p, ec).lexically_normal();
  return c;
}

struct Collector {
  const BatchSettings& settings;
  BatchInputs result;
  fs::path outroot_canonical;
  std::map<fs::path, std::string> seen; // canonical input -> the input that took it

  //! Adds a model unless its file was already taken by another input (one conversion per file).
  void add(BatchModel model) {
    const fs::path key = canonical_or_absolute(model.path);
    if (model.refused.empty()) {
      const auto [it, inserted] = seen.emplace(key, model.input);
      if (!inserted) {
        result.problems.push_back(model.input + ": the same file as " + it->second + "; converted once");
        return;
      }
    }
    result.models.push_back(std::move(model));
  }

  void search_folder(const std::string& input) {
    const fs::path root(input);
    std::error_code ec;
    const fs::path root_canonical = fs::canonical(root, ec);
    if (ec) {
      result.errors.push_back(input + ": cannot read the folder: " + ec.message());
      return;
    }
    std::vector<fs::path> found;
    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
    if (ec) {
      result.errors.push_back(input + ": cannot read the folder: " + ec.message());
      return;
    }
    for (; it != end; it.increment(ec)) {
      if (ec) {
        result.problems.push_back(input + ": " + ec.message() + "; the rest of the folder is searched");
        ec.clear();
        continue;
      }
      const fs::directory_entry& entry = *it;
      const std::string name = entry.path().filename().string();
      std::error_code e2;
      if (entry.is_directory(e2)) {
        // Hidden folders (staging folders among them) and OUTROOT are never searched; folder
        // symlinks are not followed (the iterator's default), so a link cannot lead outside.
        if (!name.empty() && name[0] == '.') it.disable_recursion_pending();
        else if (fs::equivalent(entry.path(), outroot_canonical, e2)) it.disable_recursion_pending();
        if (entry.is_symlink(e2))
          result.problems.push_back(input + ": " + fs::relative(entry.path(), root, e2).generic_string() +
                                    ": folder symlink not followed");
        continue;
      }
      if (!name.empty() && name[0] == '.') continue;
      if (!is_model_file_name(entry.path())) continue;
      found.push_back(entry.path());
    }
    std::sort(found.begin(), found.end()); // the directory's order is the file system's: not stable
    for (const fs::path& file : found) {
      BatchModel model;
      model.path = file;
      model.output = file.lexically_relative(root).generic_string();
      model.input = (root / model.output).string();
      std::error_code e3;
      if (fs::is_symlink(file, e3)) {
        const fs::path target = fs::canonical(file, e3);
        if (e3) {
          model.refused = "broken_symlink";
          model.message = "symlink leads nowhere";
        } else if (!is_within(target, root_canonical)) {
          model.refused = "symlink_outside";
          model.message = "symlink leads out of the input folder, to " + target.string();
        }
      }
      add(std::move(model));
    }
  }

  void add_file(const std::string& input) {
    BatchModel model;
    model.input = input;
    model.path = input;
    model.output = fs::path(input).filename().string();
    add(std::move(model));
  }

  void read_manifest(const std::string& manifest) {
    std::ifstream in(manifest, std::ios::binary);
    if (!in) {
      result.errors.push_back(manifest + ": cannot read the manifest");
      return;
    }
    const fs::path base = fs::path(manifest).parent_path();
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      line = line.substr(first, line.find_last_not_of(" \t") - first + 1);
      const std::string where = manifest + ":" + std::to_string(number);
      std::string problem;
      BatchModel model;
      std::string output;
      if (line[0] == '{') {
        json j = json::parse(line, nullptr, false);
        if (j.is_discarded() || !j.is_object()) problem = "not a JSON object";
        else if (!j.contains("input") || !j["input"].is_string() || j["input"].get<std::string>().empty())
          problem = "no \"input\" path";
        else {
          model.input = j["input"].get<std::string>();
          for (const auto& [key, value] : j.items()) {
            if (key == "input") continue;
            if (key == "output") {
              if (!value.is_string()) problem = "\"output\" is not a string";
              else output = value.get<std::string>();
            } else if (key == "options") {
              if (!value.is_array()) problem = "\"options\" is not an array of strings";
              else
                for (const auto& o : value) {
                  if (!o.is_string()) problem = "\"options\" is not an array of strings";
                  else model.options.push_back(o.get<std::string>());
                }
            } else {
              problem = "unknown key \"" + key + "\" (input, output, options)";
            }
            if (!problem.empty()) break;
          }
        }
      } else {
        model.input = line;
      }
      if (problem.empty()) {
        const fs::path p(model.input);
        model.path = p.is_absolute() ? p : base / p;
        std::error_code ec;
        const auto status = fs::status(model.path, ec);
        if (!fs::exists(status)) problem = model.input + ": no such file";
        else if (fs::is_directory(status)) problem = model.input + ": a folder (give folders on the command line)";
        else if (!is_model_file_name(model.path)) problem = model.input + ": not a readable format (obj ply off stl glb gltf)";
      }
      if (problem.empty()) {
        if (!output.empty()) {
          if (!is_safe_output_name(fs::path(output).lexically_normal().generic_string()) || output.back() == '/')
            problem = "\"output\" " + output + " is not a relative folder inside OUTROOT";
          else model.output = fs::path(output).lexically_normal().generic_string();
        } else {
          // A relative path that stays below the manifest's folder keeps its folders; any other
          // (absolute, or climbing with "..") is named by its file name alone.
          const fs::path p = fs::path(model.input).lexically_normal();
          const std::string rel = p.generic_string();
          model.output = !p.is_absolute() && is_safe_output_name(rel) ? rel : p.filename().string();
        }
      }
      if (problem.empty() && !model.options.empty() && settings.parse_model_args) {
        std::string error;
        if (!settings.parse_model_args(model.options, error)) problem = "options: " + error;
      }
      if (!problem.empty()) {
        result.problems.push_back(where + ": " + problem + "; line skipped");
        ++result.invalid_manifest_lines;
        continue;
      }
      model.input = where + ": " + model.input;
      add(std::move(model));
    }
  }

  //! Two models never share a folder and no model's folder holds another's: the first in the sorted
  //! order keeps its name, a later one with the same name gets "~2", "~3"..., one nested inside
  //! another's folder is refused. Then sorted by output: the order shards count in.
  void assign_outputs() {
    auto by_output = [](const BatchModel& a, const BatchModel& b) {
      return a.output != b.output ? a.output < b.output : a.input < b.input;
    };
    std::sort(result.models.begin(), result.models.end(), by_output);
    std::set<std::string> taken;
    for (BatchModel& m : result.models) {
      if (!is_safe_output_name(m.output)) { // a file name such as ".." given on the command line
        m.refused = "unsafe_output";
        m.message = "output folder " + m.output + " would not be inside OUTROOT";
        continue;
      }
      if (!taken.count(m.output)) {
        taken.insert(m.output);
        continue;
      }
      for (int k = 2;; ++k) {
        const std::string candidate = m.output + "~" + std::to_string(k);
        if (!taken.count(candidate)) {
          result.problems.push_back(m.input + ": output folder " + m.output + " already taken; written to " + candidate);
          m.message = "output folder " + m.output + " already taken by another input";
          m.output = candidate;
          taken.insert(candidate);
          break;
        }
      }
    }
    std::sort(result.models.begin(), result.models.end(), by_output);
    for (BatchModel& m : result.models) {
      if (!m.refused.empty()) continue;
      for (fs::path parent = fs::path(m.output).parent_path(); !parent.empty(); parent = parent.parent_path())
        if (taken.count(parent.generic_string())) {
          m.refused = "output_clash";
          m.message = "output folder " + m.output + " lies inside the output folder of " + parent.generic_string();
          break;
        }
    }
  }
};

} // namespace

bool is_model_file_name(const fs::path& path) {
  static const std::set<std::string> extensions{".obj", ".ply", ".off", ".stl", ".glb", ".gltf"};
  return extensions.count(lower(path.extension().string())) > 0;
}

bool is_safe_output_name(const std::string& name) {
  if (name.empty() || name.find('\0') != std::string::npos || name.front() == '/') return false;
  const fs::path p(name);
  if (p.is_absolute() || p.has_root_name()) return false;
  bool first = true;
  for (const auto& part : p) {
    const std::string s = part.string();
    if (s.empty() || s == "." || s == ".." || s.rfind(".quadparam-staging", 0) == 0) return false;
    if (first && (s == "batch.jsonl" || s == "summary.csv" || (s.rfind("batch-", 0) == 0 && s.size() > 6 &&
                                                              lower(s).ends_with(".jsonl")) ||
                  (s.rfind("summary-", 0) == 0 && lower(s).ends_with(".csv"))))
      return false;
    first = false;
  }
  return true;
}

BatchInputs collect_models(const BatchSettings& settings) {
  Collector c{settings, {}, canonical_or_absolute(settings.outroot), {}};
  for (const std::string& input : settings.inputs) {
    std::error_code ec;
    const auto status = fs::status(input, ec);
    if (fs::is_directory(status)) c.search_folder(input);
    else if (fs::exists(status)) {
      const std::string ext = lower(fs::path(input).extension().string());
      if (is_model_file_name(input)) c.add_file(input);
      else if (ext == ".txt" || ext == ".jsonl" || ext == ".list") c.read_manifest(input); // a manifest
      else c.result.errors.push_back(input + ": not a folder, a readable format (obj ply off stl glb gltf) or a manifest "
                                     "(.txt .jsonl .list)");
    } else {
      c.result.errors.push_back(input + ": no such file or folder");
    }
  }
  for (const std::string& manifest : settings.manifests) c.read_manifest(manifest);
  c.assign_outputs();
  return std::move(c.result);
}

} // namespace qp_tool
