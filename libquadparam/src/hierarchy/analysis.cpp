// Multiresolution analysis of the resampled levels, §4.3 of Boier-Martin, Rushmeier & Jin, SGP
// 2004: the face maps of the hierarchy, the restriction from the finest level down with details in
// the local frames of the subdivided coarser level (analyze_with(), multires.cpp), then the
// synthesis the levels are stored as.
#include "hierarchy/analysis.h"

#include <string>

namespace quadparam::hierarchy_detail {

Hierarchy analyze_levels(std::vector<PolyMesh> levels, const LevelOperators& ops, const LogCallback& log,
                         std::chrono::steady_clock::time_point start) {
  const int L = static_cast<int>(levels.size());
  Hierarchy h;
  h.levels = std::move(levels);
  h.face_base.emplace_back(h.levels[0].n_faces());
  for (int f = 0; f < h.levels[0].n_faces(); ++f) h.face_base[0][f] = f;
  h.face_parent.emplace_back();
  for (int k = 1; k < L; ++k) {
    const std::vector<int>& parent = ops.steps[k - 1]->face_parent();
    h.face_parent.push_back(parent);
    std::vector<int> fb(parent.size());
    for (std::size_t f = 0; f < fb.size(); ++f) fb[f] = h.face_base[k - 1][parent[f]];
    h.face_base.push_back(std::move(fb));
  }
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  analyze_with(h, ops);
  log_message(log, LogLevel::debug, "hierarchy: analysis done at " + std::to_string(seconds()) + " s");
  synthesize_with(h, ops, 1);
  log_message(log, LogLevel::debug, "hierarchy: synthesis done at " + std::to_string(seconds()) + " s");
  return h;
}

} // namespace quadparam::hierarchy_detail
