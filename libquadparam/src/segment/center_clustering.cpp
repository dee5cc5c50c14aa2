// Alg. 1 (§3, center-based clustering of mesh faces) in deterministic batch form, with a spatial
// grid over the centres for the spatial case (§3.2, §6) instead of an O(F x K) scan.
#include "center_clustering.h"

#include "point_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <limits>

namespace quadparam::internal {

std::vector<Vec3> cube_directions() {
  std::vector<Vec3> dirs;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) dirs.push_back(Vec3(x, y, z).normalized());
  return dirs;
}

CenterClusteringRun cluster_centers(std::span<const Vec3> data, std::span<const int> items,
                                    std::vector<Vec3> centers, const CenterClusteringOptions& options) {
  CenterClusteringRun run;
  const int n = static_cast<int>(items.size());
  const int k = static_cast<int>(centers.size());
  run.labels.assign(n, -1);
  if (k == 0 || n == 0) {
    run.centers = std::move(centers);
    return run;
  }
  const bool grid_mode = options.use_grid && k > 24;
  PointGrid grid;
  std::vector<double> sums(3 * static_cast<std::size_t>(k));
  std::vector<int> counts(k);
  const int max_iter = std::max(1, options.max_iterations);
  // Exact pruning (Elkan's bound): if an item is closer to its current centre c than half the
  // distance from c to every other centre, c is its unique nearest centre and the search is skipped.
  // The result is the one of the full search, so determinism is untouched.
  std::vector<double> half_gap2(k, 0.0);
  const bool prune = k <= 4096;
  for (int iter = 0; iter < max_iter; ++iter) {
    if (grid_mode) grid.build(centers);
    if (prune) {
      tbb::parallel_for(0, k, [&](int c) {
        double m = std::numeric_limits<double>::infinity();
        for (int j = 0; j < k; ++j)
          if (j != c) m = std::min(m, (centers[c] - centers[j]).squaredNorm());
        half_gap2[c] = 0.25 * m;
      });
    }
    const int changed = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, n, 1024), 0,
        [&](const tbb::blocked_range<int>& range, int acc) {
          for (int i = range.begin(); i < range.end(); ++i) {
            const Vec3& d = data[items[i]];
            const int prev = run.labels[i];
            if (prune && prev >= 0 && (centers[prev] - d).squaredNorm() < half_gap2[prev]) continue;
            int best = -1;
            if (grid_mode) {
              best = grid.nearest(d, nullptr, run.labels[i]);
            } else {
              double best_d2 = std::numeric_limits<double>::infinity();
              for (int c = 0; c < k; ++c) {
                const double d2 = (centers[c] - d).squaredNorm();
                if (d2 < best_d2) {
                  best_d2 = d2;
                  best = c;
                }
              }
            }
            if (best != run.labels[i]) {
              run.labels[i] = best;
              ++acc;
            }
          }
          return acc;
        },
        [](int a, int b) { return a + b; });
    run.iterations = iter + 1;
    if (changed == 0) break;
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    for (int i = 0; i < n; ++i) {
      const int c = run.labels[i];
      const Vec3& d = data[items[i]];
      sums[3 * c] += d.x();
      sums[3 * c + 1] += d.y();
      sums[3 * c + 2] += d.z();
      ++counts[c];
    }
    for (int c = 0; c < k; ++c)
      if (counts[c] > 0) centers[c] = Vec3(sums[3 * c], sums[3 * c + 1], sums[3 * c + 2]) / counts[c];
    if (iter > 0 && changed <= options.min_change_fraction * n) break;
  }
  run.centers = std::move(centers);
  return run;
}

} // namespace quadparam::internal
