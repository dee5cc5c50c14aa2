#pragma once
//! \file decimation.h
//! \brief Medium-resolution copy for domain extraction on large inputs (§6 "two different versions
//! of the input model"), and the map of its results back onto the full input.

#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/mesh/surface_query.h"

#include <array>
#include <span>
#include <vector>

namespace quadparam {

//! The simplifier of decimate_mesh().
enum class DecimationMethod {
  //! meshoptimizer's meshopt_simplify (quadric error, edge collapses onto existing vertices,
  //! borders locked), a few million triangles per second; where its copy does not keep the input's
  //! topology (version 0.18 does not test the link condition), the target is doubled (up to 3
  //! times) and OpenMesh takes the first copy that does the rest of the way; where none does,
  //! OpenMesh decimates the input. Without meshoptimizer (QUADPARAM_USE_MESHOPT=OFF): OpenMesh.
  meshopt,
  //! OpenMesh's decimater (ModQuadricT, halfedge collapses with its topology checks): about 20
  //! times slower (igea_large split twice, 4.3M triangles: 50 s).
  openmesh,
};

//! Options of decimate_mesh().
struct DecimationOptions {
  long long target_faces = 500000; //!< about this many triangles (quadric error collapses)
  //! Edges (vertex pairs of the input) to keep: their vertices are locked.
  std::vector<std::array<int, 2>> locked_edges;
  DecimationMethod method = DecimationMethod::meshopt;
  //! A connected component that would keep fewer than this many triangles at the copy's ratio
  //! (target_faces / input triangles) keeps all its vertices: small parts of a scan (a loose
  //! fragment, a pin) are not collapsed into slivers or away. 0 = off.
  int min_component_faces = 64;
};

//! Result of decimate_mesh().
struct DecimationResult {
  TriangleMesh mesh;                              //!< the decimated copy (positions, triangles)
  std::vector<std::array<int, 2>> locked_edges;   //!< DecimationOptions::locked_edges in its indices
  std::vector<int> vertex_input;                  //!< per vertex of the copy: the input vertex it is
  //! the simplifier that made the copy (openmesh also where it finished a meshopt copy)
  DecimationMethod method = DecimationMethod::meshopt;
  int attempts = 0; //!< meshopt runs (> 1: copies that changed the topology were refused)
};

//! Quadric-error decimation keeping the topology (components, boundary loops, genus), the border
//! vertices, the locked edges' vertices and the input's own vertex positions.
//! \throw ProcessingError if the mesh cannot be handed to OpenMesh (non-manifold)
DecimationResult decimate_mesh(const TriangleMesh& mesh, const DecimationOptions& options);

//! After extraction on a decimated copy: moves the corners of M_B to the nearest vertices of the
//! full input (so they lie on it), maps the border paths likewise, and gives every full-input
//! triangle the region of the decimated triangle closest to its barycentre.
//! \param vertex_input empty, or per vertex of the copy the input vertex it is
//!        (DecimationResult::vertex_input): then used instead of the nearest vertex
//! \param triangle_region in: per decimated triangle; out: per full-input triangle
void map_to_full_input(const TriangleMesh& full, const SurfaceQuery& full_surface, const TriangleMesh& decimated,
                       const SurfaceQuery& decimated_surface, CoarseMesh& coarse, std::vector<int>& triangle_region,
                       std::span<const int> vertex_input = {});

} // namespace quadparam
