#pragma once
// Morton (Z-curve) order of points: batches of closest-point queries issued in this order walk
// neighbouring parts of the BVH one after another and keep it in cache, where the points' own order
// (random samples, scan vertex order) misses it on nearly every query. Callers change only the
// order in which they ask; every result is stored at its point's own index, so outputs are those
// of the unordered loop.
#include "quadparam/mesh/triangle_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace quadparam::internal {

//! Indices of pts in Morton order of their position in the points' bounding box (21 bits per axis;
//! ties by index).
inline std::vector<std::uint32_t> spatial_order(const std::vector<Vec3>& pts) {
  std::vector<std::uint32_t> order(pts.size());
  if (pts.empty()) return order;
  const auto box = bounding_box(pts);
  const Vec3 ext = (box[1] - box[0]).cwiseMax(Vec3::Constant(1e-300));
  auto spread = [](std::uint64_t x) { // 21 bits -> every third bit
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(pts.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::uint64_t code = 0;
      for (int k = 0; k < 3; ++k) {
        const double u = std::isfinite(pts[i][k]) ? std::clamp((pts[i][k] - box[0][k]) / ext[k], 0.0, 1.0) : 0.0;
        code |= spread(static_cast<std::uint64_t>(u * 2097151.0)) << k;
      }
      keyed[i] = {code, static_cast<std::uint32_t>(i)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  for (std::size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

} // namespace quadparam::internal
