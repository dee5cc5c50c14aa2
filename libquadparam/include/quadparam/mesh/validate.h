#pragma once
//! \file validate.h
//! \brief Validation and repair of a triangle mesh as read from a file, so that every later stage
//! can rely on a clean, oriented 2-manifold.
//!
//! Each check either rejects the mesh (InputError naming the file) or repairs it and adds one line
//! to ValidateResult::repairs. In order:
//! 1. empty input (no vertices, no triangles): rejected;
//! 2. indices outside [0, n_vertices): rejected;
//! 3. NaN / Inf coordinates, or coordinates beyond ValidateOptions::max_abs_coordinate: rejected;
//! 4. duplicate vertices (closer than weld_tolerance times the bounding-box diagonal) are welded;
//!    per-corner UVs keep the texture seams, so the topology is that of the welded surface;
//! 5. degenerate triangles (a repeated vertex after welding) and zero-area triangles (area below
//!    zero_area_tolerance times the squared diagonal) are dropped;
//! 6. duplicate triangles (same three vertices, either orientation) are dropped, the first kept;
//! 7. non-manifold edges (more than two triangles) are cut: each triangle keeps its own copy of the
//!    edge, which becomes a boundary edge of each sheet. We split rather than reject because scans
//!    and photogrammetry output routinely contain a few such edges; the cut keeps every triangle;
//! 8. orientation is made consistent per connected component by a breadth-first walk; a closed
//!    component with negative signed volume is flipped to face outwards, an open one keeps the
//!    orientation of most of its input triangles; an edge that cannot be made consistent
//!    (a non-orientable component) is cut like a non-manifold edge;
//! 9. non-manifold vertices (whose triangles form several fans, e.g. bowties, or fans left by the
//!    cuts above) are split: one vertex per fan, the first fan keeping the original index;
//! 10. connected components smaller than tiny_component_fraction of all triangles and smaller than
//!     min_component_triangles are dropped with a warning (the largest component is always kept);
//! 11. unreferenced vertices are dropped.
//!
//! The result has every edge shared by at most two triangles with opposite directions and every
//! vertex on a single fan; this is checked at the end by building an OpenMesh TriMesh.

#include "quadparam/mesh/triangle_mesh.h"

#include <string>
#include <vector>

namespace quadparam {

//! Options of validate_mesh().
struct ValidateOptions {
  //! Weld vertices closer than this fraction of the bounding-box diagonal (0: exact duplicates only).
  double weld_tolerance = 1e-7;
  //! Triangles with area below this fraction of the squared bounding-box diagonal are dropped.
  double zero_area_tolerance = 1e-16;
  //! Coordinates with a larger magnitude are rejected (model units).
  double max_abs_coordinate = 1e15;
  //! Drop connected components with fewer triangles than this fraction of all triangles and fewer
  //! than min_component_triangles. 0 keeps every component.
  double tiny_component_fraction = 1e-4;
  int min_component_triangles = 4;
  //! Reorient components consistently (and closed ones outwards).
  bool reorient = true;
  //! Receives warnings (dropped components); the library never prints.
  LogCallback log;
};

//! The repaired mesh and what was done to it.
struct ValidateResult {
  TriangleMesh mesh;                //!< welded, repaired, manifold, consistently oriented
  std::vector<std::string> repairs; //!< one line per repair, e.g. "dropped 3 degenerate triangles"
};

//! Validates and repairs a mesh read from a file.
//! \param mesh vertices and triangles as read (unwelded); optional colours (one per vertex),
//!        corner UVs and triangle textures (one per triangle); file_vertex_to_vertex, if present,
//!        maps file vertices onto mesh.positions and is composed with the repairs (else identity).
//! \param file name used in error messages.
//! \param options tolerances and thresholds.
//! \pre attribute arrays are empty or sized as documented in TriangleMesh.
//! \throw std::invalid_argument when the precondition fails.
//! \throw InputError when the mesh is empty, has invalid indices or invalid coordinates, or nothing
//!        is left after the repairs.
ValidateResult validate_mesh(TriangleMesh mesh, const std::string& file, const ValidateOptions& options = {});

} // namespace quadparam
