#pragma once
// Private: the fixed-topology operators of a hierarchy (one Catmull-Clark step per level and the
// adjacency of every refined level), built once and shared by resampling, analysis and synthesis.
#include "quadparam/hierarchy/hierarchy.h"

#include "hierarchy/poly_adjacency.h"
#include "internal/subdivision.h"

#include <memory>
#include <span>
#include <vector>

namespace quadparam::hierarchy_detail {

struct LevelOperators {
  //! steps[k] refines level k into level k+1 (k = 0 .. L-2)
  std::vector<std::unique_ptr<internal::CatmullClarkStep>> steps;
  //! adjacency[k] of level k (k = 1 .. L-1; adjacency[0] is null)
  std::vector<std::unique_ptr<PolyAdjacency>> adjacency;

  //! Builds the operators of h's topology (levels[0] and n_levels()).
  static LevelOperators of(const Hierarchy& h);
  //! Appends the step refining mesh (the next coarsest level) and the adjacency of its refinement.
  void push(const PolyMesh& mesh);
};

//! analyze() with prebuilt operators.
void analyze_with(Hierarchy& h, const LevelOperators& ops);
//! Synthesizes levels first .. L-1 with prebuilt operators.
void synthesize_with(Hierarchy& h, const LevelOperators& ops, int first);
//! move_control_points() with prebuilt operators. \pre arguments checked
void move_control_points_with(Hierarchy& h, const LevelOperators& ops, int level, std::span<const int> vertices,
                              std::span<const Vec3> positions);

} // namespace quadparam::hierarchy_detail
