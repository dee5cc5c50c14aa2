#pragma once
// Coverage of the input after a level's projection and regularization (Alg. 3 of Boier-Martin,
// Rushmeier & Jin, SGP 2004, §4.2, after the final projection step): every control point lies on
// the input M_I, but the input between them need not lie on the level; the input samples the level
// misses pull its nearest free vertices onto themselves (an addition to the paper's Alg. 3).
// Private, internal.
#include "quadparam/hierarchy/build_hierarchy.h"

#include "hierarchy/poly_adjacency.h"
#include "hierarchy/resampling.h"

#include <cstdint>
#include <vector>

namespace quadparam::hierarchy_detail {

//! The coverage's share of HierarchyOptions (the fields of the same names, cover_ prefixed).
struct CoverageOptions {
  int passes = 10;
  double distance = 0.0005; //!< of the input's bounding-box diagonal
  bool partial = true;
  double coarse_edges = 0.25;
  double edge_angle_deg = 10.0;
  double edge_distance = 0.0001;
  int edge_min_length = 6;
  double edge_reach = 0.5;
  double min_face_fill = 1e-3;
};

//! The coverage passes of one hierarchy build, with the input samples they share across levels.
class Coverage {
public:
  Coverage(const InputSurface& input, const CoverageOptions& options);

  //! A level between M_H0 and the finest, after its regularization, against options.coarse_edges of
  //! its median edge (at least options.distance); nothing when coarse_edges is 0.
  void cover_coarse(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
                    ResamplingLevelStats& st);
  //! The finest level, after the final projection, against options.distance, with the input's
  //! creased edges sampled too (options.edge_angle_deg > 0).
  void cover_final(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
                   ResamplingLevelStats& st);

private:
  void cover(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
             ResamplingLevelStats& st, double limit, bool final_level);
  void add_edge_samples(double spacing, long long max_samples);

  const InputSurface& input_;
  const CoverageOptions options_;
  // cover()'s input samples (vertices, then triangle centroids), their normals and spatial order,
  // the same at every level: built by the first cover() call
  std::vector<Vec3> cover_points_, cover_normals_;
  std::vector<std::uint32_t> cover_order_;
  std::size_t cover_base_samples_ = 0; // vertices and centroids; after them, points on edges
  double input_diagonal_ = 0; // the input's bounding-box diagonal
  double cover_floor_ = 0;    // options_.distance as a length
};

} // namespace quadparam::hierarchy_detail
