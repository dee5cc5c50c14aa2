#pragma once
//! \file partition.h
//! \brief A partition of the input triangles into regions (clusters), the common currency of the
//! segmentation stages (§3.1-§3.3), and the split of labels into edge-connected pieces.

#include "quadparam/mesh/topology.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Input triangle -> region. Regions are numbered 0..n_regions-1 in order of their smallest triangle.
struct Partition {
  std::vector<int> triangle_region; //!< one entry per input triangle
  int n_regions = 0;                //!< number of regions
};

//! Splits every label into its edge-connected pieces ("connected pieces of one cluster are separate
//! regions", §3.1), never connecting across a blocked edge (constraint curves clip regions, §5).
//! \param topology adjacency of the mesh the labels belong to
//! \param labels one label per triangle (any integers; negative labels are treated like others)
//! \param blocked empty, or one flag per corner (3 t + i): nonzero = the corner's edge is a constraint
//! \return the pieces, numbered in order of their smallest triangle (deterministic)
Partition connected_pieces(const MeshTopology& topology, std::span<const int> labels,
                           std::span<const std::uint8_t> blocked = {});

//! Number of triangles of every region.
std::vector<int> region_sizes(const Partition& partition);

} // namespace quadparam
