#pragma once
//! \file region_sampling.h
//! \brief Region sampling, Alg. 2 (§3.2, §6): generators for spatial clustering placed inside the
//! regions of the normal partition.

#include "quadparam/mesh/triangle_mesh.h"
#include "quadparam/segment/partition.h"

#include <cstdint>
#include <vector>

namespace quadparam {

//! Options of sample_regions().
struct RegionSamplingOptions {
  double sample_fraction = 0.5;  //!< §6: F_R / 2 uniform samples per region ...
  double select_fraction = 0.25; //!< ... of which N = F_R / 4 are ordered farthest-first
  //! Cap on the uniform samples per region (the farthest-first pass costs O(samples) per pick).
  int max_samples = 4096;
  //! Cap on N. The choice of N0 is exact regardless: the max-min distance d_i never increases, so
  //! once d_i is not above the largest jump found, no later jump can be larger and the pass stops.
  int max_selected = 1024;
  //! Steering (--target-patches): if > 0, about this many generators in total, spread over the
  //! regions in proportion to their area (at least one each) instead of the automatic N0.
  int target_generators = 0;
  std::uint64_t seed = 0; //!< random stream of the uniform samples (per region: hash of seed, region)
};

//! Result of sample_regions().
struct RegionSampling {
  std::vector<Vec3> generators;      //!< union of the retained samples of all regions
  std::vector<int> generator_face;   //!< triangle each generator lies on
  std::vector<int> generator_region; //!< region it was drawn from
  std::vector<int> retained;         //!< per region: N0 (or the steered count)
};

//! Alg. 2 on every region: uniform samples on the region minus its boundary faces, s1 = the sample
//! farthest from the boundary, farthest-first order, N0 = index of the largest jump of the max-min
//! distance (d_1 = distance of s1 to the boundary). Deterministic for a given seed, any thread count.
RegionSampling sample_regions(const TriangleMesh& mesh, const MeshTopology& topology,
                              const Partition& partition, const RegionSamplingOptions& options = {});

//! Alg. 2 on one set of faces (the cleanup's spatial split, §3.3); returns at least min_count
//! generators when the faces allow it.
RegionSampling sample_faces(const TriangleMesh& mesh, const MeshTopology& topology,
                            std::span<const int> triangle_region, int region, std::span<const int> faces,
                            const RegionSamplingOptions& options, int min_count);

} // namespace quadparam
