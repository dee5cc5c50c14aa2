#pragma once
//! \file spatial_clustering.h
//! \brief Spatial clustering (§3.2): Alg. 1 on face barycentres from the generators of Alg. 2.

#include "quadparam/mesh/triangle_mesh.h"
#include "quadparam/segment/partition.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Options of cluster_spatial().
struct SpatialClusteringOptions {
  int max_iterations = 50; //!< §6: stop on no change or after 50 passes
  //! Also stop when fewer than this fraction of the faces changed in a pass (faces on the border of
  //! two clusters flip back and forth, §6, and the batch form creeps towards its fixed point; the
  //! cleanup repairs what is left); 0 = only on no change.
  double min_change_fraction = 2e-2;
};

//! Result of cluster_spatial().
struct SpatialClustering {
  Partition partition;       //!< connected pieces of the spatial clusters = the regions P_S
  std::vector<Vec3> centers; //!< final generator positions
  int iterations = 0;        //!< Alg. 1 passes
};

//! Alg. 1 with d_f = barycentre(f) (batch form, nearest generator through a spatial grid, parallel
//! and deterministic), then connected pieces not crossing blocked edges.
SpatialClustering cluster_spatial(const TriangleMesh& mesh, const MeshTopology& topology,
                                  std::span<const Vec3> generators, const SpatialClusteringOptions& options = {},
                                  std::span<const std::uint8_t> blocked = {});

//! Barycentre of every triangle.
std::vector<Vec3> barycenters(const TriangleMesh& mesh);

//! Alg. 1 on the barycentres of a subset (the cleanup's spatial split, §3.3).
//! \return per face of `faces`: index of its generator
std::vector<int> cluster_spatial_of(std::span<const Vec3> barycentres, std::span<const int> faces,
                                    std::span<const Vec3> generators, const SpatialClusteringOptions& options = {});

} // namespace quadparam
