#pragma once
// Private: the Alg. 1 kernel (§3) shared by normal clustering (§3.1), spatial clustering (§3.2) and
// the splits of the cleanup (§3.3).
#include "quadparam/mesh/types.h"

#include <span>
#include <vector>

namespace quadparam::internal {

struct CenterClusteringOptions {
  int max_iterations = 50;          // §6: limit for faces flipping between clusters
  double min_change_fraction = 0;   // stop when fewer items than this fraction change (0: none)
  bool use_grid = false;            // nearest centre through a PointGrid (many centres)
};

struct CenterClusteringRun {
  std::vector<int> labels;      // per item: index of its centre
  std::vector<Vec3> centers;    // final centres
  int iterations = 0;           // assignment passes run
};

//! Alg. 1 in its batch (Lloyd) form: every pass assigns each item to its nearest centre (Euclidean
//! distance between data items, ties -> lowest centre index) in parallel, then each centre becomes
//! the mean of its items (summed sequentially in item order: identical at any thread count).
//! MacQueen's online update of Alg. 1 is inherently sequential; the batch form converges to the
//! same kind of centroidal partition and is deterministic. Empty clusters keep their centre.
CenterClusteringRun cluster_centers(std::span<const Vec3> data, std::span<const int> items,
                                    std::vector<Vec3> centers, const CenterClusteringOptions& options);

//! The 26 unit directions to the vertices, edge midpoints and face centres of a cube (§3.1).
std::vector<Vec3> cube_directions();

} // namespace quadparam::internal
