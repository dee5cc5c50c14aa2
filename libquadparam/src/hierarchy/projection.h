#pragma once
// Projection onto the input, Alg. 3 (§4.2 of Boier-Martin, Rushmeier & Jin, SGP 2004), with the
// constrained resampling of feature and boundary curves by arc length (§5): the normal-shooting /
// closest-point scheme of [31] that puts a level's control points on the input M_I, and the
// constraint curves whose vertices are placed along them instead. Private, internal.
#include "quadparam/domain/domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"

#include "hierarchy/poly_adjacency.h"
#include "hierarchy/resampling.h"
#include "hierarchy/untangling.h"
#include "internal/subdivision.h"

#include <vector>

namespace quadparam::hierarchy_detail {

//! The projection's share of HierarchyOptions.
struct ProjectionOptions {
  double bound = 10.0;     //!< HierarchyOptions::projection_bound
  UntangleOptions untangle; //!< the untangling of the faces the projection folds
};

//! The constraint curves (domain.base_curves, parameterized by normalized arc length) and the
//! constraint edges of the current level, each with the stretch of its curve it covers (§5).
class ConstraintCurves {
public:
  //! The curves of domain.base_curves along the sharp edges of domain.base (level 0).
  //! \throw std::invalid_argument if a curve does not follow a sharp edge of the base
  explicit ConstraintCurves(const Domain& domain);

  //! The constraint flags of level m: fixed at the ends of its sharp edges and its sharp
  //! vertices, on_curve at the ends of its constraint edges that have a curve.
  LevelConstraints constraints_of(const PolyMesh& m) const;
  //! Puts the curve vertices of level m at their curve parameters; returns how many.
  int apply(PolyMesh& m) const;
  //! Follows one subdivision step: each constraint edge splits at its midpoint in the curve's
  //! parameter (an edge that is not an edge of the refined mesh is dropped).
  void refine(const internal::CatmullClarkStep& step);

private:
  // A constraint curve parameterized by normalized arc length.
  struct Curve {
    std::vector<Vec3> points;
    std::vector<double> cumulative; // arc length at each point / total
    Vec3 at(double s) const;
  };
  // A constraint edge of the current level and the stretch of its curve it covers.
  struct CurveEdge {
    int a = -1, b = -1;    // vertices of the current level
    int curve = -1;        // -1: no curve (the edge point is projected)
    double sa = 0, sb = 1; // curve parameter at a and b
  };
  std::vector<Curve> curves_;
  std::vector<CurveEdge> curve_edges_; // constraint edges of the current level
};

//! Projects the free vertices of level m (adjacency adj) onto the input: normal shooting both
//! ways, the nearest hit within options.bound mean edge lengths whose input normal faces the same
//! way and that ctx.regions allows, else the closest input point; curve vertices and fixed vertices
//! stay. Then untangle() (patches: with patch layouts). Counts ray hits, closest points and kept
//! vertices in st. Deterministic at any thread count.
void project(const ResamplingContext& ctx, const ProjectionOptions& options, PolyMesh& m,
             const PolyAdjacency& adj, ResamplingLevelStats& st, bool patches = true);

} // namespace quadparam::hierarchy_detail
