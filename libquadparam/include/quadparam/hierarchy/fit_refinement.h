#pragma once
//! \file fit_refinement.h
//! \brief The loop from the fit back to the domain: after the hierarchy is fitted (§4.2-§4.3), the
//! regions of the domain (§3.3) under which the finest level folds, cuts itself, stays farther
//! than the distance target from the input, or whose M_H0 quads are degenerate, are split (smaller
//! regions there, CleanupOptions::area_limit), the domain is rebuilt and the hierarchy fitted
//! again; the best round is kept. Bounded and deterministic.

#include "quadparam/domain/build_domain.h"
#include "quadparam/domain/domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"
#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"
#include "quadparam/segment/constraints.h"

#include <string>
#include <vector>

namespace quadparam {

//! The quality targets of a fit (fractions of the input's bounding-box diagonal).
struct FitTargets {
  double hausdorff = 0.0025;            //!< Hausdorff distance of the finest level
  double hausdorff_low_poly = 0.004;    //!< the same for inputs under low_poly_triangles
  long long low_poly_triangles = 1000;  //!< see hausdorff_low_poly
  double rms = 0.0005;                  //!< RMS distance
  double volume = 0.0005;               //!< |1 - volume ratio| on closed inputs
  double self_intersection_fraction = 0.0005; //!< self-intersecting faces over the finest level's
  double shape_max = 8;                 //!< worst shape number of an M_H0 quad
  double shape_mean = 1.25;             //!< mean shape number of M_H0
  double regular_fraction = 0.8;        //!< regular vertices of M_H0
  //! Hausdorff target for an input of this many triangles
  double hausdorff_for(long long triangles) const {
    return triangles < low_poly_triangles ? hausdorff_low_poly : hausdorff;
  }
};

//! One figure of a fit that misses its target.
struct MissedTarget {
  std::string figure; //!< "hausdorff", "rms", "volume_ratio", "flipped_faces", "self_intersections",
                      //!< "shape_max", "shape_mean", "regular_fraction"
  std::string stage;  //!< "hierarchy" or "domain"
  double value = 0;
  double target = 0;
};

//! The headline figures of one fit.
struct FitFigures {
  double hausdorff = 0, rms = 0, mean = 0;
  double volume_ratio = 0;         //!< NaN when not measured (open input or level)
  int flipped_faces = 0;
  long long self_intersections = 0;
  //! of them, where the input crosses itself (inherited_intersections(); measured only when the
  //! count is above its target, else 0): the self-intersection target counts the others
  long long self_intersections_inherited = 0;
  long long finest_faces = 0;
  int coarse_faces = 0;
  int quads = 0;
  double shape_max = 0, shape_mean = 0, regular_fraction = 0;
};

//! Figures of a fitted domain and hierarchy, and the targets they miss (input triangles decide the
//! Hausdorff target).
FitFigures fit_figures(const Domain& domain, const Hierarchy& hierarchy, const SurfaceDistance& distance,
                       const SelfIntersections& self_intersections);
std::vector<MissedTarget> missed_targets(const FitFigures& figures, long long input_triangles,
                                         const FitTargets& targets = {});

//! Options of fit_with_refinement().
struct FitRefinementOptions {
  int max_rounds = 2;          //!< rebuilds of the domain at most; 0: fit once
  FitTargets targets;
  //! A region that a defect lies in gets an area limit of this fraction of its area: split in two
  //! or more pieces by the rebuilt cleanup. Limits of later rounds multiply.
  double split_fraction = 0.5;
  //! The rebuilt domain may have this many more regions than the automatic cap per region split
  //! (DomainOptions::max_auto_patches or target_patches), so the merges do not coarsen the rest.
  int extra_patches_per_split = 1;
  //! No round is started where defects lie under more than this fraction of the regions: the
  //! input is what the fit misses (a triangle soup, a crumpled part), and splitting every region
  //! only multiplies the work. Measured on the corpus: soup_triangles 334 of 345 regions,
  //! two_cylinder_engine 2063 of 2205; a round still helped at 0.72 (cesium_milk_truck, flipped
  //! faces 16,967 -> 7,259) and 0.71 (ogre_multicomp).
  double max_split_fraction = 0.9;
  //! A round is not started when the rounds so far took more than this many seconds (0: no cap,
  //! byte-identical results on any machine; a cap makes the number of rounds depend on its speed).
  double max_seconds = 0;
  //! --levels auto: each round's hierarchy gets HierarchyOptions::levels at most, fewer where its
  //! finest level would have more than max_finest_faces faces (automatic_levels()); false: the
  //! levels asked for.
  bool automatic_levels = false;
  long long max_finest_faces = 500000; //!< see automatic_levels
  //! --feature-angle auto: when round 0 (a domain without angle constraints) misses a target and
  //! the input is a machined part (detect_machined_edges()), one round rebuilds the domain with
  //! the part's sharp edges as constraint curves (§5; DomainOptions::feature_angle_deg =
  //! machined.sharp_angle_deg) and fits it; the better of the two by the order of rounds is kept,
  //! and the refinement rounds go on from the better one. A scan is never given such constraints.
  //! Measured on the CAD parts of the corpus at 40 degrees against none: Hausdorff distance
  //! fixed_top_cad 0.0282 -> 0.0009, featuretype_cad 0.0135 -> 0.0014, conrod_cad 0.0126 ->
  //! 0.0015, plate_holes_cad 0.0133 -> 0.0020, tray_bottom_cad 0.0229 -> 0.0031, adis16480_cad
  //! 0.0318 -> 0.0177; with worse quads on others (block_cad, sharp_sphere, trim_star), where the
  //! round without is kept.
  bool auto_features = false;
  MachinedEdgeOptions machined; //!< see auto_features
  SurfaceDistanceOptions distance; //!< the measures of each round
  LogCallback log;                 //!< one line per round (may be empty)
};

//! Levels for a domain with --levels auto: the most levels, up to max_levels, whose finest level
//! (M_H0's quads times 4^(L-1)) has at most max_finest_faces faces; at least 2 (at least 1 when
//! max_levels is 1). An assembly of many parts has many coarse faces: cycloidal_vcolor (100
//! components, 27,574 quads in M_H0) would get 1.76 million finest faces at 4 levels.
int automatic_levels(const Domain& domain, int max_levels, long long max_finest_faces);

//! One round of the loop.
struct FitRound {
  int regions_split = 0;  //!< regions given limits before this round's domain (0 for round 0)
  double feature_angle_deg = 0; //!< the domain's feature angle (DomainOptions::feature_angle_deg)
  FitFigures figures;
  int missed = 0;         //!< targets missed
  std::vector<std::string> missed_figures; //!< their MissedTarget::figure names, in missed_targets() order
  double seconds = 0;     //!< wall time of the round (not part of determinism)
};

//! The kept domain and hierarchy with their measures.
struct FittedHierarchy {
  Domain domain;
  Hierarchy hierarchy;
  SurfaceDistance distance;
  SelfIntersections self_intersections;
  //! the self-intersecting faces over the input's own crossings (see FitFigures)
  InheritedIntersections inherited;
  std::vector<FitRound> rounds; //!< round 0 is the fit of the domain passed in
  int kept = 0;                 //!< the round kept
  //! FitRefinementOptions::auto_features: whether the input was tested (round 0 missed a
  //! target), and what the test found
  bool machined_tested = false;
  MachinedEdges machined;
};

//! Fits the hierarchy to domain, measures it, and while a target is missed (and rounds remain)
//! rebuilds the domain with the regions under the defects split and fits again. The round missing
//! the fewest targets is kept (ties: fewer flipped faces, fewer self-intersecting faces, lower
//! Hausdorff distance, the earlier round). The rebuilt domains are built on mesh with
//! domain_options plus the regions' limits; a domain built on a decimated copy (extraction, §6)
//! is not rebuilt.
//! \pre domain was built by build_domain(mesh, surface, domain_options) (or is to be kept as it is)
FittedHierarchy fit_with_refinement(const TriangleMesh& mesh, const SurfaceQuery& surface, Domain domain,
                                    const DomainOptions& domain_options, const HierarchyOptions& hierarchy_options,
                                    const FitRefinementOptions& options = {});

} // namespace quadparam
