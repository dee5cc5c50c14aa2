#pragma once
// Untangling after a projection of the progressive resampling (Alg. 3, §4.2 of Boier-Martin,
// Rushmeier & Jin, SGP 2004): the faces of a level whose normal points against the input's at their
// vertices' new places are unfolded, first by moving their free vertices to the projected centroid
// of their neighbours, then one by one to the centre of their kernel in the tangent plane, then by
// laying out the patches around the folds anew in a plane and casting them back onto the input
// (an addition to the paper's project()). Private, internal.
#include "quadparam/hierarchy/build_hierarchy.h"

#include "hierarchy/poly_adjacency.h"
#include "hierarchy/resampling.h"

#include <vector>

namespace quadparam::hierarchy_detail {

//! The untangling's share of HierarchyOptions (the fields of the same names, untangle_ prefixed).
struct UntangleOptions {
  int passes = 40;
  int kernel_passes = 10;
  int patch_rings = 6;
  int patch_sweeps = 40;
  double patch_budget = 0.5;
};

//! Unfolds the faces of m whose normal, with its vertices at placed.positions, points against the
//! input normals there (placed.input_normals; a face of kept vertices against its normal before,
//! face_areas: the vector areas of m's faces at m.positions). Moves only free vertices (neither
//! ctx.constraints.fixed nor on_curve), updating placed; patches: lay out the patches of the faces
//! the vertex moves leave folded (off for a projection that another follows). Counts moves in
//! st.untangled, skipped kernel centrings in st.kernel_skipped and the faces left folded in
//! st.flipped_left. Deterministic at any thread count.
void untangle(const ResamplingContext& ctx, const UntangleOptions& options, const PolyMesh& m,
              const PolyAdjacency& adj, const std::vector<Vec3>& face_areas, Placements& placed,
              ResamplingLevelStats& st, bool patches);

} // namespace quadparam::hierarchy_detail
