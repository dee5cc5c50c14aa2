#pragma once
//! \file build_hierarchy.h
//! \brief Fits the Catmull-Clark hierarchy M_H0 .. M_H(L-1) to the input: progressive resampling
//! (Alg. 3, §4.2), constraint curves resampled by arc length (§5), then multiresolution analysis
//! (§4.3). \cite boier-martin-2004

#include "quadparam/domain/domain.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

namespace quadparam {

//! Options of build_hierarchy().
struct HierarchyOptions {
  int levels = 4;                 //!< number of levels L (M_H0 .. M_H(L-1)), 1 .. 10
  int regularize_steps = 3;       //!< tangential Laplacian steps after each projection (regularize())
  double regularize_weight = 0.5; //!< Laplacian step size in (0, 1]
  //! Levels coarser than this are not regularized (0: every level, as Alg. 3).
  int regularize_from_level = 0;
  //! Passes that move the vertices of faces pointing against the input normal to the projected
  //! centroid of their neighbours (the one-ring joins after 5 passes, the two-ring after 20).
  int untangle_passes = 40;
  //! Then passes that move each free vertex of a face still pointing against the input, one after
  //! another, to the centre of its kernel (the point of its tangent plane farthest inside every
  //! corner of its faces), projected onto the input (the one-ring joins after 3 passes, the two-ring
  //! after 6); a move is kept when fewer of the vertex's faces point against the input, or as many
  //! with a larger worst corner. 0: off. Found on the CAD scans: thin faces along a curved feature
  //! curve fold when a subdivision step moves the curve's vertices across the next row, and the
  //! centroid moves cannot unfold them while the curve's vertices stay fixed. A move never lands
  //! within 1 % of its mean edge of another vertex of its faces (closest points gather at the
  //! input's convex corners: coincident vertices, zero-area faces). Measured on the 17 scans of
  //! ../shared/data against 0, on the domain before BaseMeshOptions::shape_passes: flipped faces anchor_cad (--feature-angle 40) 76 -> 20,
  //! springer_chess (fa 40) 98 -> 34, bunny_original_holes 29 -> 8, camelhead 9 -> 0, fandisk (fa
  //! 40) 1 -> 0, gargoyle_vcolor 0 -> 1; Hausdorff distance camelhead 0.00519 -> 0.00379,
  //! springer 0.00439 -> 0.00459, anchor 0.00065 -> 0.00082; armadillo keeps every figure and the
  //! other 10 scans give byte-identical levels.
  int untangle_kernel_passes = 10;
  //! Then, for each face still pointing against the input (vertices gathered at a convex input
  //! corner or a hole's rim, a fold beside a fixed curve vertex): the patch of faces around its free
  //! vertices and those within rings - 1 rings of them is laid out anew in the plane of its input
  //! normals (each free vertex to the centre of its kernel there, sweep after sweep, at most
  //! untangle_patch_sweeps) and cast onto the input along that plane's normal; kept when fewer of
  //! the patch's faces point against the input, none more, and the patch cuts itself no more than
  //! before. 1 ring first, up to this many; 0: off. Measured on the 17 scans of ../shared/data
  //! against 0: flipped faces bunny_original_holes 4 -> 0, springer_chess (--feature-angle 40)
  //! 1 -> 0, anchor_cad (fa 40) 1 -> 0 (0 on every scan now); self-intersecting faces 29 -> 10,
  //! 8 -> 11, 24 -> 5; Hausdorff distance 0.00201 and 0.00162 kept, anchor 0.00056 -> 0.00053; the
  //! other scans had no fold left and give byte-identical levels. Patches of 1 ring fixed two of
  //! the holes' faces, 2 to 5 rings the others (5: two of the holes', one of anchor's).
  int untangle_patch_rings = 6;
  int untangle_patch_sweeps = 40; //!< kernel sweeps per patch layout
  //! Kernel-centre evaluations per level vertex (at least 4096) that the patch layouts of one
  //! projection may spend in all; the rest of the folds stay. The scans of ../shared/data need up to
  //! 6404 on 128,693 vertices (bunny_original_holes). A poor domain has many folds: springer_chess
  //! at the non-default --feature-angle 15 (2576 flipped faces) spent 269 s in the hierarchy
  //! without a bound; with 0.5, 8.1 s (2681 flipped); at 20, 27 s -> 3.2 s (207 -> 298 flipped); at
  //! 25, 6.0 s -> 2.0 s (56 -> 76); at 30 it keeps its 4 (1.3 s). 0.125 left 9 at 30.
  double untangle_patch_budget = 0.5;
  //! Ray hits farther than this many local edge lengths (mean length of the vertex's edges at the
  //! current level) are ignored; the vertex then falls back to its closest point on the input.
  //! Where a coarser level's faces cut under a rim (the bunny's ear rims, the camel's lips,
  //! gargoyle's horns), the subdivided vertices lie two to three level edges below it; bounded by
  //! two edges, their rays missed it and the closest points put them on the rim's flanks, so the
  //! finest level kept cutting under the rim. The ray's hit must still face the vertex's way and
  //! lie in its part of the domain, which keeps far hits on the right sheet. Measured on the 17
  //! scans of ../shared/data against 2: Hausdorff distance bunny_original_holes 0.00797 -> 0.00201,
  //! camelhead 0.00361 -> 0.00223, bunny 0.00228 -> 0.00164, armadillo 0.00358 -> 0.00294,
  //! gargoyle_vcolor 0.00928 -> 0.00366, pipe 0.0169 -> 0.0161; the other 11 keep theirs (3, 4, 6 and
  //! 8 gave the same or worse). Those figures are from before cover_coarse_edges; with it, 2 instead
  //! of 10 changes armadillo (0.00146 -> 0.00232) and gargoyle (0.00408 -> 0.00437) and little else.
  double projection_bound = 10.0;
  //! Coverage passes after the final projection: every input vertex farther than cover_distance
  //! (fraction of the input's bounding-box diagonal) from the finest level pulls the nearest free
  //! vertex of the level face nearest to it onto itself, when no face around that vertex folds.
  //! This closes the gaps where the level bridges across a protrusion tip or a rim that no
  //! projected vertex reached (every level vertex lies on the input, the input between them need
  //! not lie on the level). 0 passes: off. 0.0005 of the diagonal: measured against 0.001 on 14
  //! scans, the Hausdorff distance drops on 9 (mountain_terrain 0.00252 -> 0.00230, fandisk
  //! 0.00305 -> 0.00248, bunny 0.00404 -> 0.00344, fertility 0.00198 -> 0.00127) and rises on 2
  //! (pipe 0.0127 -> 0.0134, springer 0.00406 -> 0.00439); RMS drops on 13.
  int cover_passes = 10;
  double cover_distance = 0.0005;
  //! A pull longer than the vertex's mean edge that would fold or stretch its faces moves it half or
  //! a quarter of the way instead (onto the input, when no face around it then folds, cuts through
  //! the level or bridges farther than before), and later passes pull it on: tips a few level edges
  //! beyond the surrounding faces are reached step by step. Measured on the 17 scans of
  //! ../shared/data against without it: gargoyle_vcolor's Hausdorff distance 0.01199 -> 0.00944
  //! (RMS 0.000237 -> 0.000220, flipped faces 1 -> 0), bunny_original_holes' 0.00870 -> 0.00837;
  //! the other 15 keep theirs (armadillo and camelhead change only in self-intersecting faces,
  //! 112 -> 121 and 68 -> 60). Applied to every rejected pull (not only those longer than the mean
  //! edge) it made eight, mountain_terrain and springer_chess worse; without the crossing test the
  //! self-intersecting faces rose on most scans (gargoyle 209 -> 313). Those figures are from the
  //! domain before BaseMeshOptions::shape_passes; on the evened-out domain, off instead of on gave
  //! gargoyle 0.0092 -> 0.0083 and bunny_original_holes 0.0077 -> 0.0075 but camelhead 0.0036 ->
  //! 0.0047 (the other 14 keep their Hausdorff distances): on, for the larger relative change.
  bool cover_partial = true;
  //! Coverage passes on the levels between M_H0 and the finest, after their regularization, with
  //! this fraction of the level's median edge length as the distance limit (at least
  //! cover_distance): a protrusion that M_H0's faces cut under (armadillo's claws, a finger tip
  //! 1.3 M_H0 edges beyond the nearest face) lies one or two edges away at level 1, and only the
  //! levels subdivided from a level that reached it follow it; the finest level's own passes would
  //! have to pull it ten of its edges. A smooth surface's chords stay far below a quarter of an
  //! edge, so only such misses move. 0: off. Measured on the 17 scans of ../shared/data against
  //! off: Hausdorff distance armadillo 0.00294 -> 0.00146, eight 0.00278 -> 0.00204, camelhead
  //! 0.00223 -> 0.00124, bunny 0.00164 -> 0.00130, spot 0.00131 -> 0.00102, rocker_arm 0.00114 ->
  //! 0.00083, fertility 0.00096 -> 0.00079, avocado 0.00734 -> 0.00446; worse on springer_chess
  //! (--feature-angle 40) 0.00211 -> 0.00279, gargoyle_vcolor 0.00366 -> 0.00408, igea_large
  //! 0.00165 -> 0.00174; self-intersecting faces fall on 9 scans (armadillo 62 -> 19, eight 11 ->
  //! 0). 0.5 gained less, 0.125 lost more (springer 0.00299, eight 0.00253) and took twice the time.
  double cover_coarse_edges = 0.25;
  //! The finest level's coverage passes also sample the input's creased edges: every edge whose
  //! dihedral angle is at least cover_edge_angle_deg and that is at least cover_edge_min_length
  //! finest-level median edges long gets a point per median edge, and a point farther than
  //! cover_edge_distance (fraction of the bounding-box diagonal) from the level pulls the nearest
  //! free vertex, if it lies within cover_edge_reach of its mean edges, onto the edge, when that
  //! neither folds nor flips a face, nor makes an edge from it cut the level, nor leaves its faces
  //! farther from the input; a pull that fails is not tried again. Afterwards a pulled vertex whose
  //! faces cut the level (counted on the faces within two rings of the pulled vertices) goes back.
  //! Where an input edge runs between level vertices the level's faces cut under a convex edge and
  //! bridge a concave one: a coarse polyhedron loses volume (eight.obj, 634 triangles: volume
  //! ratio 0.99901). 0: off. Measured on the 17 scans of ../shared/data against off: volume ratio
  //! eight 0.99901 -> 0.99967; Hausdorff distance eight 0.00204 -> 0.00172, springer_chess 0.00279
  //! -> 0.00256, anchor_cad 0.00066 -> 0.00056, camelhead 0.00124 -> 0.00101, avocado 0.00446 ->
  //! 0.00369, but spot 0.00102 -> 0.00104, gargoyle 0.00297 -> 0.00305; RMS distance the same or
  //! lower on all 17 (eight 0.000135 -> 0.000085, springer_chess 0.000125 -> 0.000105, avocado
  //! 0.000152 -> 0.000091, spot 0.000065 -> 0.000049); flipped faces unchanged; self-intersecting
  //! faces eight 0 -> 4, gargoyle 148 -> 151, springer_chess 15 -> 10, camelhead 2 -> 0; 8 scans
  //! keep every figure. Sampling edges of 4 median edges changed more scans, armadillo's Hausdorff
  //! distance to 0.00186 and gargoyle's hierarchy time by 1.1 s; without the reach limit eight kept
  //! 2 flipped faces; without the check afterwards eight had 7 self-intersecting faces, spot 2.
  double cover_edge_angle_deg = 10.0;
  double cover_edge_distance = 0.0001;
  int cover_edge_min_length = 6; //!< in finest-level median edges: shorter input edges are not sampled
  double cover_edge_reach = 0.5;  //!< an edge sample pulls a vertex at most this many of its mean edges
  //! A coverage pull is refused when it shrinks a face around the moved vertex below this fraction
  //! of the area of the square with the face's perimeter (a sliver: vertices pulled onto one
  //! creased input edge lay a face's four corners on a line there, with an area of 1e-11 of its
  //! square). 0 = off. Measured on the 17 scans of ../shared/data against 0 (faces below 1e-3 of
  //! their square on the finest level): springer_chess (--feature-angle 40) 2 -> 0, spot 3 -> 0,
  //! with every distance figure, flip and self-intersection count kept; armadillo changes below
  //! the printed digits; the other 14 are byte-identical. (A bound relative to the face's own area
  //! before the pull, 1 %, also removed them but moved mountain_terrain's Hausdorff distance
  //! 0.00102 -> 0.00195.)
  double cover_min_face_fill = 1e-3;
  //! The finest level as written (§6, diagonals.cpp): a reader splits each quad of level{k}.obj into
  //! the fan triangles (v0, v1, v2), (v0, v2, v3), and the flipped-face count judges each such
  //! triangle against the input triangle nearest its centroid. Sweeps of passes that move the free
  //! vertices of faces with such a triangle along either diagonal (and their neighbours) to the
  //! input point closest to their neighbours' centroid, or halfway there, when fewer triangles
  //! around them then face against the input, and the vertex's old place stays within
  //! finest_fold_gap of its mean edge of its faces (0 passes: off); then, with finest_diagonals, each quad is
  //! started at the corner whose fan has fewer triangles against the input
  //! (Hierarchy::finest_fan_start). Measured on all 77 models of ../shared/data and its corpus at
  //! default options, the count as written: see README (quality table).
  int finest_fold_passes = 4;
  double finest_fold_gap = 0.25;
  //! then the folds no single vertex move opens: the free vertices within two rings of each
  //! relaxed together (kept when fewer triangles face against the input, within the same gap)
  bool finest_fold_patches = true;
  bool finest_diagonals = true;
  //! After the fold repair, before the diagonals: the finest level as a least-squares fit of the
  //! input, not an interpolation of it (offset_balance.cpp): finest_offset_passes Jacobi steps move
  //! each free vertex along its normal by minus the mean signed distance to the input under its hat
  //! function (Simpson's rule per face), at most finest_offset_step of its mean edge per step. Flat
  //! faces between points of a curved input cut under it (convex) or bridge it (concave); centred,
  //! the volume ratio, the RMS and the chords' share of the Hausdorff distance come closer. 0: off.
  int finest_offset_passes = 2;
  double finest_offset_step = 0.1;
  LogCallback log;                //!< progress and per-level counts (may be empty)
};

//! Per-level counts of the resampling, for logging and tests.
struct ResamplingLevelStats {
  int ray_hits = 0;        //!< vertices placed by normal shooting
  int closest_points = 0;  //!< vertices placed at their closest input point (fallback)
  int kept = 0;            //!< vertices left where they were (no input point found)
  int untangled = 0;       //!< moves of vertices of flipped faces to their neighbours' projected centroid
  int flipped_left = 0;    //!< faces still pointing against the input normal after the projection
  int on_curves = 0;       //!< vertices resampled from constraint curves by arc length
  int covered = 0;         //!< vertices pulled onto uncovered input (finest level; levels between with cover_coarse_edges)
  //! kernel centrings skipped: the vertex had more corner lines than the exact search takes (64,
  //! valence above ~32: a fan-triangulated cap's centre)
  int kernel_skipped = 0;
  //! finest level: vertices moved out of the last folds as written (faces with a triangle against
  //! the input along either diagonal, diagonals.cpp)
  int folds_repaired = 0;
};

//! Builds the hierarchy over domain.base and fits it to the input surface.
//!
//! Alg. 3: project / regularize M_H0, then per level subdivideOnce (OpenSubdiv, boundaries
//! interpolated, constraint edges infinitely sharp), project (normal shooting both ways, nearest hit
//! within the bound whose input normal faces the same way and whose triangle belongs to a base face
//! next to the vertex's (domain.triangle_base_face, when given), else the closest point; the vertices
//! of faces that then point against the input normal move to the projected centroid of their
//! neighbours), regularize (tangential Laplacian, constraint vertices fixed); a final projection puts the
//! finest control points on the input. Vertices on constraint edges are resampled from
//! domain.base_curves by arc length. The analysis then restricts from the finest level down (least
//! squares: S P(l-1) ~ P(l)) and stores details in the local frames of the subdivided coarser level;
//! the returned levels are the synthesis of levels[0] + details (so a hierarchy reloaded from a
//! .qph file is bit-identical). Deterministic at any thread count.
//!
//! \param input   the input mesh M_I (the one surface was built from)
//! \param surface ray / closest-point queries on input (built once per input, shared)
//! \param domain  domain.base = M_H0: polygons (normally quads) with vertices on the input;
//!                base.sharp_edges are the constraint edges (input boundaries included),
//!                base_curves their input polylines (a sharp edge without a curve is projected)
//! \param options see HierarchyOptions
//! \param stats   optional per-level resampling counts (resized to options.levels)
//! \pre options.levels in [1, 10], regularize_steps >= 0, regularize_weight in (0, 1],
//!      projection_bound > 0, cover_passes >= 0, cover_distance >= 0, cover_coarse_edges >= 0,
//!      cover_edge_angle_deg, cover_edge_distance, cover_edge_reach >= 0, cover_edge_min_length >= 1,
//!      cover_min_face_fill in [0, 1), untangle_passes, untangle_kernel_passes, untangle_patch_rings,
//!      untangle_patch_sweeps >= 0; every index of domain.base and base_curves in range; each
//!      curve's ends are a sharp edge of base
//! \throw std::invalid_argument on a violated precondition
//! \throw ProcessingError if the base mesh is empty or OpenSubdiv rejects its topology
Hierarchy build_hierarchy(const TriangleMesh& input, const SurfaceQuery& surface, const Domain& domain,
                          const HierarchyOptions& options = {},
                          std::vector<ResamplingLevelStats>* stats = nullptr);

} // namespace quadparam
