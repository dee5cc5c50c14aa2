#pragma once
//! \file refine.h
//! \brief Refinement of a coarse input before the domain: the counterpart, for meshes of few
//! triangles, of the medium-resolution extraction copy of §6.
//!
//! The regions of §3 are unions of input triangles, so their borders and the corners of M_B can
//! only run along the input's edges. On a low-polygon model (a 192-triangle torus, a 20-triangle
//! prism) the regions are a handful of triangles each: the cleanup (§3.3) merges them below its
//! minimum size into regions that fail R1-R3, and the coarse polygons cut across the shape (the
//! torus: Hausdorff distance 9 % of the diagonal, half the finest faces flipped). Splitting every
//! triangle into four at its edge midpoints leaves the surface, its colours and its texture
//! coordinates exactly as they were (every new value is the linear interpolation the input
//! itself defines) and gives the regions room.
#include "quadparam/mesh/triangle_mesh.h"

#include <array>
#include <span>
#include <vector>

namespace quadparam {

//! Options of refine_mesh().
struct RefineOptions {
  //! Split while the mesh has fewer triangles than this (each step multiplies them by four).
  //! 0 = never. 4096: the coarsest scans of ../shared/data (pipe 320, eight 634, avocado 682
  //! triangles) get two steps; every other one has more than 5,000 and is left as it is.
  long long min_triangles = 4096;
  int max_steps = 6; //!< at most this many steps (a single triangle: 4096)
};

//! Result of refine_mesh().
struct RefinedMesh {
  TriangleMesh mesh; //!< the refined mesh; the input's vertices keep their indices
  int steps = 0;     //!< midpoint steps made (0: mesh is a copy of the input)
  //! the edges passed in, each replaced by the chain of refined edges along it (an edge that is
  //! not an edge of the input stays as it was)
  std::vector<std::array<int, 2>> edges;
};

//! Splits every triangle (a, b, c) into (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca) at its
//! edge midpoints, step after step, while the mesh has fewer than options.min_triangles. Vertex
//! colours are averaged, shading normals averaged and normalized, per-corner UVs interpolated,
//! triangle textures inherited; file_vertex_to_vertex, textures and fallback colours are kept.
//! Deterministic. Children of triangle t of one step are triangles 4t .. 4t+3 of the next.
//! Takes the mesh by value: move it in (nothing is copied when no step is needed).
RefinedMesh refine_mesh(TriangleMesh mesh, const RefineOptions& options = {},
                        std::span<const std::array<int, 2>> edges = {});

} // namespace quadparam
