#pragma once
//! \file domain.h
//! \brief The quad parameterization domain (§3-§4.1): the coarse polygon mesh M_B, the all-quad base
//! domain M_H0, and the maps from input triangles to their faces.

#include "quadparam/mesh/poly_mesh.h"

#include <vector>

namespace quadparam {

//! Per-stage figures of the domain construction, for the report.
struct DomainStats {
  int normal_regions = 0;      //!< regions after normal clustering (§3.1)
  bool passed_shape_test = false; //!< every normal region passed R1-R3 (went straight to §3.4)
  int spatial_generators = 0;  //!< generators from region sampling (§3.2)
  int cleanup_splits = 0;      //!< regions split in cleanup (§3.3)
  int collapsed_edges = 0;     //!< short collinear edges collapsed (§3.4)
  int crease_borders = 0;      //!< region borders on input creases made constraint edges (§5)
  int retracted_curve_edges = 0; //!< constraint edges dropped from curves ending between two regions (§5)
  int triangles_after_quadrangulation = 0; //!< triangles left by odd-sided faces (§4.1)
  int subdivided_chords = 0;    //!< chords of elongated quads split before the subdivision step
  int removed_valence_two = 0;  //!< interior M_H0 vertices of valence 2 removed (domain/valence_two.h)
  // Added by the domain stage (additive):
  int input_faces = 0;          //!< triangles of the input
  int extraction_faces = 0;     //!< triangles stages 1-6 ran on (< input_faces when decimated, §6)
  int constraint_edges = 0;     //!< interior constraint edges (dihedral + explicit), boundaries aside
  int boundary_edges = 0;       //!< input boundary edges (always constraints, §5)
  int normal_iterations = 0;    //!< Alg. 1 passes of the normal clustering
  int shape_test_passed = 0;    //!< normal regions passing R1-R3
  int spatial_regions = 0;      //!< regions after spatial clustering (before cleanup)
  int cleanup_rounds = 0;       //!< test-and-split rounds of the cleanup
  int cleanup_normal_splits = 0;  //!< R3 failures split by normal clustering
  int cleanup_spatial_splits = 0; //!< R1/R2 failures split by spatial clustering
  int cleanup_merges = 0;       //!< tiny regions merged
  int cleanup_sliver_merges = 0; //!< slivers merged after the forced splits (§3.3)
  int cleanup_forced_splits = 0;  //!< splits to reach R1 after the rounds
  int accepted_failing = 0;     //!< final regions accepted though failing R2 or R3
  int natural_corners = 0;      //!< corners where >= 3 regions meet (or curves end)
  int inserted_corners = 0;     //!< corners added for valid polygons
  int coarse_faces = 0;         //!< faces of M_B
  int coarse_vertices = 0;      //!< vertices of M_B
  int irregular_after_quadrangulation = 0; //!< irregular vertices of the quadrangulated M_B
  //! the same with the valence preference off (shape number only): what the preference gains
  int irregular_without_valence_preference = 0;
  int triangles_without_valence_preference = 0;
  int base_quads = 0;           //!< faces of M_H0
  //! stage wall times in seconds (not part of determinism)
  double seconds_normal = 0, seconds_refine = 0, seconds_cleanup = 0, seconds_coarse = 0, seconds_base = 0,
         seconds_total = 0;
  double seconds_decimation = 0; //!< the decimated copy (§6), where one was made
  double seconds_map = 0;        //!< its regions, corners and borders mapped onto the full input
};

//! A constraint curve between two vertices of a PolyMesh, as a polyline on the input surface (§5).
struct ConstraintCurve {
  std::array<int, 2> ends{-1, -1}; //!< vertices of the PolyMesh it joins (a sharp edge)
  std::vector<Vec3> points;        //!< polyline from ends[0] to ends[1], input positions, >= 2 points
};

//! The domain. Input triangles are indexed as in the TriangleMesh it was built from.
struct Domain {
  PolyMesh coarse;                    //!< M_B: one face per region; sharp edges = constraint edges
  PolyMesh base;                      //!< M_H0: all quads, vertices on the input surface
  std::vector<int> triangle_region;   //!< input triangle -> face of coarse
  std::vector<int> triangle_base_face;//!< input triangle -> face of base
  std::vector<int> base_face_region;  //!< face of base -> face of coarse
  //! For every sharp edge of base: the input curve it follows, for arc-length resampling (§5).
  std::vector<ConstraintCurve> base_curves;
  DomainStats stats;
};

} // namespace quadparam
