#pragma once
//! \file lod_chain.h
//! \brief The LOD chain an asset ships, chosen from the hierarchy: levels whose vertices lie on the
//! fitted surface (not the control points), the finest LOD capped to a triangle budget, and a coarse
//! LOD simplified from the finest one along its chart borders.
//!
//! Geometry of a LOD (LodGeometry):
//! - `limit`: the Catmull-Clark limit positions of the level's control mesh (the point of the limit
//!   surface each control vertex converges to: (n^2 v + 4 sum e + sum f) / (n (n + 5)) at a smooth
//!   vertex of valence n with edge neighbours e and opposite quad corners f, (e0 + 4 v + e1) / 6 on a
//!   boundary or crease curve, v at a corner), the same rules as the library's OpenSubdiv adapter
//!   (edge-only boundary interpolation, sharp edges and vertices infinitely sharp);
//! - `fitted` (the default): those limit positions moved to their closest point on the input (the
//!   fitted surface approximates the input; a limit point lies near it, so its closest point is on
//!   the same sheet), then 0.4 of the control point's offset from its limit point added back: flat
//!   triangles between points of a curved surface cut inside it on convex parts and the control cage
//!   lies outside, so a point slightly off the surface in the cage's direction keeps the LOD's area
//!   and lowers its distance to the input (spot's M_H0: area 0.976 -> 1.006 of the input's,
//!   Hausdorff 1.36 % -> 0.96 % of the diagonal);
//! - `control`: the control points themselves (level{k}.obj).
//!
//! The coarse LOD (simplify_lod()): meshoptimizer's edge-collapse simplifier on the finest kept LOD's
//! triangles with its chart seams (vertices split per chart, at equal positions) kept as seams: a
//! seam vertex only collapses along its seam, both sides at once, so every triangle stays inside one
//! chart, its vertices keep their atlas UVs and the chart borders stay closed. Vertices where three
//! or more charts meet are kept.
//!
//! Deterministic: the results depend only on the inputs.

#include "quadparam/export/level_mesh.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"

#include <vector>

namespace quadparam {

//! Which points a LOD's vertices are.
enum class LodGeometry { control, limit, fitted };

//! "control", "limit", "fitted".
const char* to_string(LodGeometry geometry);

//! Catmull-Clark limit positions of a control mesh's vertices (see the file comment). Faces that are
//! not quads contribute their centroid as the opposite point; a non-manifold vertex keeps its position.
std::vector<Vec3> limit_positions(const PolyMesh& control);

//! The hierarchy's levels 0 .. n_levels-1 with their positions replaced by the chosen surface points
//! (faces, face_base and tags kept; details and face_parent left empty).
//! \param input the input's queries (needed for LodGeometry::fitted, else may be nullptr).
//! \param n_levels how many levels to keep (< 0 or above the hierarchy's: all).
//! \throw std::invalid_argument for `fitted` without input.
Hierarchy surface_levels(const Hierarchy& hierarchy, LodGeometry geometry, const SurfaceQuery* input,
                         int n_levels = -1);

//! Triangle count of a level once triangulated: its quads give two triangles, an n-gon n - 2.
long long triangulated_count(const PolyMesh& level);

//! Options of choose_lod_levels().
struct LodChainOptions {
  long long max_triangles = 0; //!< the finest LOD has at most this many triangles (> 0)
};

//! Which hierarchy levels the chain keeps as they are: 0 .. K, K the finest level with at most
//! max_triangles triangles.
//! \return the kept levels, coarsest first (empty when level 0 is above the cap).
std::vector<int> choose_lod_levels(const Hierarchy& hierarchy, const LodChainOptions& options);

//! Simplifies a LOD to about target_triangles along its chart seams (file comment). The result keeps
//! the source's uvs and triangle_chart; vertex_source maps to the source's control vertices; its
//! normals are area-weighted over the simplified triangles (smooth across seams) and its tangents
//! recomputed; level = source.level.
//! \return the simplified mesh, or an empty mesh when this build has no meshoptimizer.
LevelMesh simplify_lod(const LevelMesh& source, long long target_triangles);

//! The coarse LOD of region charts (AtlasOptions::region_charts): each chart of `level` (M_H0's
//! triangles, one chart per region of M_B) becomes its corner polygon, the border vertices where the
//! chart across the border changes or three or more charts meet (M_B's corners), triangulated by ear
//! clipping in the chart's UVs: about M_B's own polygons, the chart borders kept as chords between
//! shared corners (watertight: both sides choose the same corners). A chart that is not a disk, has
//! fewer than three corners or cannot be clipped keeps its triangles. Normals and tangents recomputed.
//! \return the mesh (simplified = true), or an empty mesh when level has no triangle_chart /
//!         vertex_source.
LevelMesh region_polygon_lod(const LevelMesh& level);

//! The coarse LOD of region charts refined towards the surface: each chart of `level` (normally the
//! finest LOD, whose vertices lie on the fitted surface) starts as its corner polygon (as
//! region_polygon_lod()), triangulated Delaunay in its UVs with the polygon's edges kept; then, one at
//! a time, the chart vertex farthest from the LOD (the 3D distance between the vertex and the LOD's
//! point at the vertex's UV) is inserted, anywhere in the mesh (a priority queue over the charts):
//! inside its chart (the triangle under it split in three), or on its chart's border, where it
//! splits the border chord on both sides (the chart across takes its own copy of the vertex), so
//! the charts stay closed and every triangle stays in one chart. Stops before target_triangles
//! (each insertion adds two). The polygons' fans and chords are what put region_polygon_lod()'s
//! triangles far from the surface; the inserted points are the input's farthest points from them.
//! A chart that is not a disk, or whose polygon has fewer than three corners or cannot be clipped,
//! keeps its triangles, and the charts across keep its border vertices in their polygons.
//! \return the mesh (simplified = true; level, geometry, UVs and vertex_source from `level`), or an
//!         empty mesh when `level` has no triangle_chart / vertex_source.
LevelMesh refined_region_lod(const LevelMesh& level, long long target_triangles);

//! Recomputes a triangulated mesh's normals (area-weighted, shared by vertices with the same
//! vertex_source, or the same position where vertex_source is empty) and glTF tangents from its UVs.
void compute_normals_and_tangents(LevelMesh& mesh);

} // namespace quadparam
