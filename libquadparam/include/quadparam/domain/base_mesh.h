#pragma once
//! \file base_mesh.h
//! \brief The all-quad base domain M_H0 (§4.1): one Catmull-Clark step of the quadrangulated coarse
//! mesh, vertices placed on the input, constraint curves split along with the sharp edges (§5).

#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/domain/domain.h"
#include "quadparam/domain/quadrangulation.h"
#include "quadparam/mesh/surface_query.h"

#include <vector>

namespace quadparam {

//! Options of build_base_mesh().
struct BaseMeshOptions {
  //! Project the vertices that are not placed on the input exactly onto it (closest point).
  bool project = true;
  //! false (default, as §4.1): vertex points and edge points of untagged coarse elements take the
  //! Catmull-Clark position projected onto the input, which evens out the coarse corners' angles;
  //! tagged (constraint) corners stay on their input vertex and edge points of constraint edges sit
  //! at the arc-length middle of their curve. true: every corner stays exactly on its input vertex
  //! and every region-border edge point at its border's middle.
  bool exact_corners = false;
  //! Tangential relaxation of M_H0 after placement: passes of moving every untagged interior vertex
  //! halfway to the mean of its neighbours, then back onto the input (closest point). Evens out the
  //! quads (shape number) without leaving the surface; tagged vertices and boundaries stay. 0 = off.
  int relaxation_passes = 3;
  //! Repair after placement: faces of M_H0 whose shape number (DESIGN.md; a corner that turns
  //! the wrong way, folded over, counts as degenerate) is above this get their untagged vertices
  //! moved, one independent set at a time, to the best of a few positions on the input
  //! (projections of the neighbours' mean, of the halfway point, of the subdivided position and of
  //! the exact_corners placement, onto the whole input or only the regions of the vertex's faces),
  //! each move lowering the worst shape number around the vertex. A face point whose faces stay
  //! folded or collapsed at every such position but not at its subdivided one keeps that. 0 = off.
  double untangle_shape = 4;
  //! Then passes evening out the quads: each face point and edge point moves where the sum of its
  //! faces' shape numbers drops (a pattern search in its tangent plane, then onto the input, kept
  //! only on the regions of its faces; an edge point on a region border along the border's input
  //! path). Face points move in parallel (no two share a face), then edge points in index order.
  //! The corners of M_B stay: where three or more regions meet is often a tip of the shape, and
  //! moving them lost tips on armadillo. 0 = off. Measured on the 17 scans of ../shared/data
  //! against 0: the mean shape number drops on every scan (bunny 1.180 -> 1.159, fandisk 1.312 ->
  //! 1.281, springer_chess 1.350 -> 1.306, anchor_cad 1.416 -> 1.368, pipe 1.568 -> 1.522); the
  //! finest level's Hausdorff distance drops on 11 (armadillo 0.00575 -> 0.00358, springer
  //! 0.00459 -> 0.00378, igea_large 0.00199 -> 0.00165) and rises on 6 (bunny 0.00204 -> 0.00228,
  //! eight 0.00258 -> 0.00278, rocker_arm 0.00091 -> 0.00114, pipe 0.0134 -> 0.0169). Moving the
  //! corners too (and edge points off their borders) lowered the shape numbers further (fandisk
  //! 1.248, eight 1.213) but broke the fit of pipe (Hausdorff 0.10).
  int shape_passes = 4;
  //! Farthest a vertex moves from its place in one pass, in mean lengths of its edges.
  double shape_reach = 0.3;
};

//! Result of build_base_mesh().
struct BaseMesh {
  PolyMesh mesh;                         //!< M_H0, all quads, sharp tags from the constraints
  std::vector<int> face_coarse_face;     //!< face of M_H0 -> face of M_B (= region)
  std::vector<ConstraintCurve> curves;   //!< one per sharp edge of M_H0: the input curve it follows
  std::vector<int> triangle_base_face;   //!< input triangle -> face of M_H0 (nearest in its region)
};

//! One Catmull-Clark step (OpenSubdiv, through the private adapter) of the quadrangulation, then
//! vertex placement on the input.
//! \param triangle_region input triangle -> face of coarse.mesh
//! \throw ProcessingError if the subdivision rejects the topology
BaseMesh build_base_mesh(const TriangleMesh& mesh, const SurfaceQuery& surface, const CoarseMesh& coarse,
                         const Quadrangulation& quads, const std::vector<int>& triangle_region,
                         const BaseMeshOptions& options = {});

} // namespace quadparam
