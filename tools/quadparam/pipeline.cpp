// quadparam domain / convert: the pipeline, top to bottom as DESIGN.md's data flow:
//   load + validate -> domain (§3-§4.1) -> hierarchy (§4.2-§4.3) -> atlas + bake (§6) -> export
// with a timing per stage, all files staged and renamed at the end, and report.json.
#include "output_dir.h"
#include "progress.h"
#include "input_report.h"
#include "settings.h"

#include "quadparam/mesh/load.h"
#include "quadparam/mesh/read_features.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/mesh/write_mesh.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace fs = std::filesystem;
using nlohmann::json;

namespace qp_tool {

namespace {

std::vector<std::string> output_names(const RunSettings& s) {
  std::vector<std::string> names{"coarse.obj", "domain.obj", "regions.ply", "report.json"};
  if (!s.convert) return names;
  names.push_back("hierarchy.qph");
  names.push_back(s.texture_format == "jpg" ? "atlas_color.jpg" : "atlas_color.png");
  for (int k = 0; k < s.levels; ++k) {
    names.push_back("level" + std::to_string(k) + ".obj");
    names.push_back("atlas_normal_level" + std::to_string(k) + ".png");
  }
  for (const auto& f : s.formats) {
    if (f == "glb") {
      names.push_back("asset.glb");
      for (int k = 0; k < s.levels; ++k) names.push_back("lod/level" + std::to_string(k) + ".glb");
    } else if (f == "gltf") {
      names.push_back("asset.gltf");
      names.push_back("asset.bin");
    } else if (f == "usdz") {
      names.push_back("asset.usdz");
    } else if (f == "usda") {
      names.push_back("asset.usda");
    }
  }
  return names;
}

//! Files the run must never replace: the input and, when OUTDIR is the input's folder, every
//! existing file there whose name an output would take.
std::vector<fs::path> protected_inputs(const RunSettings& s) {
  std::vector<fs::path> files{fs::path(s.mesh)};
  if (!s.features_file.empty()) files.emplace_back(s.features_file);
  std::error_code ec;
  const fs::path in_dir = fs::absolute(fs::path(s.mesh), ec).parent_path();
  if (fs::exists(s.outdir, ec) && fs::equivalent(in_dir, fs::path(s.outdir), ec))
    for (const auto& name : output_names(s))
      if (fs::exists(in_dir / name, ec)) files.push_back(in_dir / name);
  return files;
}

void write_json(const fs::path& path, const json& j) {
  std::ofstream out(path, std::ios::binary);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

} // namespace

int run_pipeline(const RunSettings& s) {
  const int n_threads = s.threads > 0 ? s.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, n_threads);
  Timer total;
  Progress progress(s.quiet, s.convert ? 6 : 3);
  json report;
  json timings;

  // --- load + validate ----------------------------------------------------------------------
  progress.stage("load " + s.mesh);
  Timer t_load;
  quadparam::LoadOptions load_options;
  load_options.log = [&](quadparam::LogLevel level, std::string_view msg) {
    if (level == quadparam::LogLevel::warning) progress.warn(std::string(msg));
  };
  quadparam::LoadResult loaded;
  quadparam::FeatureEdges features;
  try {
    loaded = quadparam::load_mesh(s.mesh, load_options);
    if (!s.features_file.empty()) features = quadparam::read_feature_edges(s.features_file, loaded.mesh);
  } catch (const quadparam::InputError& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 2;
  }
  const quadparam::TriangleMesh& mesh = loaded.mesh;
  const quadparam::TopologySummary topo = quadparam::summarize_topology(mesh, quadparam::build_topology(mesh));
  report["input"] = input_block(loaded, topo);
  timings["load"] = t_load.seconds();

  OutputDir out(s.outdir, s.force, protected_inputs(s), output_names(s));

  // --- report + commit ------------------------------------------------------------------------
  progress.done();
  timings["total"] = total.seconds();
  report["timings_s"] = timings;
  report["peak_rss_mb"] = peak_rss_mb();
  write_json(out.stage("report.json"), report);
  const auto written = out.commit();
  if (!s.quiet)
    std::fprintf(stderr, "quadparam: wrote %zu files to %s in %.2f s\n", written.size(), s.outdir.c_str(),
                 total.seconds());
  return 0;
}

} // namespace qp_tool
