#pragma once
// Private: boundary structure of a partition (R1 test, corners where >= 3 regions meet with empty
// space counted as a region, boundary loops), shared by the shape test (§6), the cleanup (§3.3) and
// the coarse mesh extraction (§3.4).
#include "quadparam/mesh/topology.h"
#include "quadparam/mesh/triangle_mesh.h"
#include "quadparam/segment/partition.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam::internal {

struct RegionAnalysis {
  std::vector<int> faces;               // per region: triangles
  std::vector<int> euler;               // per region: V - E + F of its triangles
  std::vector<int> n_loops;             // per region: boundary loops
  std::vector<std::uint8_t> simple;     // per region: no boundary vertex visited twice
  std::vector<std::uint8_t> corner;     // per mesh vertex: >= 3 regions meet (empty space counts),
                                        // or a constraint curve ends / branches there
  std::vector<std::uint8_t> junction;   // per mesh vertex: >= 3 regions meet (empty space counts)
  std::vector<std::vector<int>> region_loops; // per region: its loops
  std::vector<std::vector<int>> loops;  // per loop: region-boundary corners (half-edges), in order,
                                        // the region on the left
  std::vector<int> loop_region;         // per loop: its region

  bool is_disk(int r) const { return n_loops[r] == 1 && euler[r] == 1 && simple[r]; }
};

//! Analyses the boundaries of every region. constrained: empty or one flag per corner.
RegionAnalysis analyze_regions(const TriangleMesh& mesh, const MeshTopology& topology,
                               const Partition& partition, std::span<const std::uint8_t> constrained);

//! Start vertex of corner c's edge / end vertex.
inline int edge_from(const TriangleMesh& m, int c) { return m.triangles[c / 3][c % 3]; }
inline int edge_to(const TriangleMesh& m, int c) { return m.triangles[c / 3][(c % 3 + 1) % 3]; }

//! Per vertex: the number of constraint edges at it (an interior edge once, with both of its
//! corners flagged). constrained: one flag per corner.
inline std::vector<int> constraint_degree(const TriangleMesh& m, const MeshTopology& topo,
                                          std::span<const std::uint8_t> constrained) {
  std::vector<int> degree(m.positions.size(), 0);
  for (int c = 0; c < static_cast<int>(constrained.size()); ++c) {
    const int o = topo.opposite[c];
    if (!constrained[c] || (o >= 0 && o < c)) continue;
    ++degree[edge_from(m, c)];
    ++degree[edge_to(m, c)];
  }
  return degree;
}

//! A corner along the input edge {a, b} (running a -> b or b -> a, the first met among a's
//! corners), or -1 when a and b share no edge.
inline int edge_corner(const TriangleMesh& m, const MeshTopology& topo, int a, int b) {
  for (int k = topo.vertex_offsets[a]; k < topo.vertex_offsets[a + 1]; ++k) {
    const int c = topo.vertex_corners[k];
    const int t = c / 3, i = c % 3;
    if (m.triangles[t][(i + 1) % 3] == b) return c;                  // a -> b
    if (m.triangles[t][(i + 2) % 3] == b) return 3 * t + (i + 2) % 3; // b -> a
  }
  return -1;
}

} // namespace quadparam::internal
