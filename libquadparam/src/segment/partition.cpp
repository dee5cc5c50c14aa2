// Connected pieces of a labelling (§3.1: "connected pieces of one normal cluster are separate
// regions"; §5: regions are clipped to constraint curves by region growing that never crosses them).
#include "quadparam/segment/partition.h"

#include <stdexcept>

namespace quadparam {

Partition connected_pieces(const MeshTopology& topology, std::span<const int> labels,
                           std::span<const std::uint8_t> blocked) {
  const int n_tri = static_cast<int>(labels.size());
  if (static_cast<std::size_t>(3 * n_tri) != topology.opposite.size())
    throw std::invalid_argument("connected_pieces: label count does not match the topology");
  if (!blocked.empty() && blocked.size() != topology.opposite.size())
    throw std::invalid_argument("connected_pieces: blocked flags must be one per corner");
  Partition out;
  out.triangle_region.assign(n_tri, -1);
  std::vector<int> stack;
  for (int seed = 0; seed < n_tri; ++seed) {
    if (out.triangle_region[seed] >= 0) continue;
    const int region = out.n_regions++;
    const int label = labels[seed];
    out.triangle_region[seed] = region;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const int c = 3 * t + i;
        const int o = topology.opposite[c];
        if (o < 0 || (!blocked.empty() && blocked[c])) continue;
        const int n = o / 3;
        if (out.triangle_region[n] >= 0 || labels[n] != label) continue;
        out.triangle_region[n] = region;
        stack.push_back(n);
      }
    }
  }
  return out;
}

std::vector<int> region_sizes(const Partition& partition) {
  std::vector<int> sizes(partition.n_regions, 0);
  for (int r : partition.triangle_region) ++sizes[r];
  return sizes;
}

} // namespace quadparam
