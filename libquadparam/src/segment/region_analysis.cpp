// Region boundary analysis: R1 (connected disk: one boundary loop, Euler characteristic 1, simple
// boundary) and the corners of §3.4 / §6 ("vertices at the confluence of three or more clusters",
// "empty space counts as a region when boundaries are present").
#include "region_analysis.h"

#include <array>

namespace quadparam::internal {

RegionAnalysis analyze_regions(const TriangleMesh& mesh, const MeshTopology& topo, const Partition& part,
                               std::span<const std::uint8_t> constrained) {
  const int n_tri = static_cast<int>(mesh.triangles.size());
  const int n_vert = static_cast<int>(mesh.positions.size());
  const int n_reg = part.n_regions;
  const auto& region = part.triangle_region;
  RegionAnalysis a;
  a.faces.assign(n_reg, 0);
  a.euler.assign(n_reg, 0);
  a.n_loops.assign(n_reg, 0);
  a.simple.assign(n_reg, 1);
  a.corner.assign(n_vert, 0);
  a.junction.assign(n_vert, 0);
  a.region_loops.assign(n_reg, {});
  for (int t = 0; t < n_tri; ++t) ++a.faces[region[t]];
  for (int r = 0; r < n_reg; ++r) a.euler[r] += a.faces[r];

  auto is_region_boundary = [&](int c) {
    const int o = topo.opposite[c];
    return o < 0 || region[o / 3] != region[c / 3];
  };
  // Edges: an interior edge of a region is counted once, a region-boundary edge once per side.
  for (int c = 0; c < 3 * n_tri; ++c) {
    const int o = topo.opposite[c];
    if (o >= 0 && region[o / 3] == region[c / 3]) {
      if (c < o) --a.euler[region[c / 3]];
    } else {
      --a.euler[region[c / 3]];
    }
  }
  // Constraint degree of every vertex (curve ends and branchings become corners, §5).
  const std::vector<int> degree = constrained.empty() ? std::vector<int>{} : constraint_degree(mesh, topo, constrained);
  // Vertices: per distinct region around the vertex; corners.
  for (int v = 0; v < n_vert; ++v) {
    std::array<int, 16> seen{};
    int n_seen = 0, overflow_distinct = 0;
    bool boundary = false;
    for (int k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k) {
      const int c = topo.vertex_corners[k];
      const int t = c / 3;
      if (topo.opposite[c] < 0 || topo.opposite[3 * t + (c % 3 + 2) % 3] < 0) boundary = true;
      const int r = region[t];
      bool found = false;
      for (int s = 0; s < n_seen; ++s) found = found || seen[s] == r;
      if (found) continue;
      if (n_seen < 16) {
        seen[n_seen++] = r;
        ++a.euler[r];
      } else {
        ++overflow_distinct; // a vertex of more than 16 regions: count conservatively
        ++a.euler[r];
      }
    }
    const int distinct = n_seen + overflow_distinct + (boundary ? 1 : 0);
    if (distinct >= 3) a.corner[v] = a.junction[v] = 1;
    if (!degree.empty() && degree[v] != 0 && degree[v] != 2 && distinct >= 2)
      a.corner[v] = 1;
  }
  // Boundary loops, the region on the left.
  std::vector<std::uint8_t> visited(3 * static_cast<std::size_t>(n_tri), 0);
  auto next_boundary = [&](int c) {
    int n = 3 * (c / 3) + (c % 3 + 1) % 3;
    for (int guard = 0; guard < 3 * n_tri + 3; ++guard) {
      if (is_region_boundary(n)) return n;
      const int o = topo.opposite[n];
      n = 3 * (o / 3) + (o % 3 + 1) % 3;
    }
    return -1;
  };
  for (int c = 0; c < 3 * n_tri; ++c) {
    if (visited[c] || !is_region_boundary(c)) continue;
    std::vector<int> loop;
    int cur = c;
    bool ok = true;
    do {
      visited[cur] = 1;
      loop.push_back(cur);
      cur = next_boundary(cur);
      if (cur < 0 || (visited[cur] && cur != c) || loop.size() > 3 * static_cast<std::size_t>(n_tri)) {
        ok = false;
        break;
      }
    } while (cur != c);
    const int r = region[c / 3];
    if (!ok) a.simple[r] = 0; // broken loop (non-manifold input): never accept as a disk
    a.region_loops[r].push_back(static_cast<int>(a.loops.size()));
    a.loop_region.push_back(r);
    a.loops.push_back(std::move(loop));
    ++a.n_loops[r];
  }
  // Simple boundaries: no vertex visited twice by the loops of one region.
  std::vector<int> stamp(n_vert, -1);
  for (int r = 0; r < n_reg; ++r)
    for (int l : a.region_loops[r])
      for (int c : a.loops[l]) {
        const int v = edge_from(mesh, c);
        if (stamp[v] == r) a.simple[r] = 0;
        stamp[v] = r;
      }
  return a;
}

} // namespace quadparam::internal
