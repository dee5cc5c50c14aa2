#pragma once
//! \file decimation.h
//! \brief Medium-resolution copy for domain extraction on large inputs (§6 "two different versions
//! of the input model"), and the map of its results back onto the full input.

#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/mesh/surface_query.h"

#include <array>
#include <vector>

namespace quadparam {

//! Options of decimate_mesh().
struct DecimationOptions {
  long long target_faces = 500000; //!< about this many triangles (quadric error collapses)
  //! Edges (vertex pairs of the input) to keep: their vertices are locked.
  std::vector<std::array<int, 2>> locked_edges;
};

//! Result of decimate_mesh().
struct DecimationResult {
  TriangleMesh mesh;                              //!< the decimated copy (positions, triangles)
  std::vector<std::array<int, 2>> locked_edges;   //!< DecimationOptions::locked_edges in its indices
};

//! Quadric-error decimation with OpenMesh's decimater (ModQuadricT), topology preserving.
//! \throw ProcessingError if the mesh cannot be handed to OpenMesh (non-manifold)
DecimationResult decimate_mesh(const TriangleMesh& mesh, const DecimationOptions& options);

//! After extraction on a decimated copy: moves the corners of M_B to the nearest vertices of the
//! full input (so they lie on it), maps the border paths likewise, and gives every full-input
//! triangle the region of the decimated triangle closest to its barycentre.
//! \param triangle_region in: per decimated triangle; out: per full-input triangle
void map_to_full_input(const TriangleMesh& full, const SurfaceQuery& full_surface, const TriangleMesh& decimated,
                       const SurfaceQuery& decimated_surface, CoarseMesh& coarse, std::vector<int>& triangle_region);

} // namespace quadparam
