#pragma once
// Procedural inputs for the atlas and bake tests: a domain and a hierarchy built without the library's
// domain / hierarchy stages. The base domain is a quad cube with n x n quads per side (optionally
// projected onto a sphere); levels are midpoint quad subdivisions (projected too), so face_base is
// known exactly.
#include "quadparam/domain/domain.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <functional>

namespace qpfix {

struct Scene {
  quadparam::TriangleMesh input;
  quadparam::Domain domain;
  quadparam::Hierarchy hierarchy;
};

//! Quad cube [-size/2, size/2]^3 with n x n quads per side, welded, counter-clockwise outward.
quadparam::PolyMesh make_quad_cube_grid(int n, double size);
//! Base face of the quad cube grid (n per side) containing the direction of p (gnomonic cell).
int cube_grid_face(const quadparam::Vec3& p, int n);
//! One midpoint subdivision step (each quad -> 4), new vertices mapped through project.
quadparam::PolyMesh midpoint_subdivide(const quadparam::PolyMesh& mesh, std::vector<int>& parent,
                                       const std::function<quadparam::Vec3(const quadparam::Vec3&)>& project);
//! Hierarchy with `levels` levels over base (level 0 = base), face_base / face_parent filled.
quadparam::Hierarchy make_hierarchy(const quadparam::PolyMesh& base, int levels,
                                    const std::function<quadparam::Vec3(const quadparam::Vec3&)>& project);

//! Analytic colour field on the unit sphere (sRGB, in [0.1, 0.9]).
quadparam::Vec3 sphere_color(const quadparam::Vec3& unit_direction);

//! Sphere of radius r: input = icosphere(input_subdivisions) with colours sphere_color(); base = quad
//! cube grid with n per side projected onto the sphere.
Scene make_sphere_scene(int n, int levels, int input_subdivisions, double r = 1.0);

//! The six face colours of make_cube_scene (sRGB, exact in 8 bits).
quadparam::Vec3f cube_face_color(int axis, int sign);
//! Unit cube: input = six separate m x m triangle grids (not welded across faces) with per-face
//! vertex colours, or (textured) one 6 x 1 texture with the face colours and corner UVs at the texel
//! centres; base = 6-quad cube; flat levels.
Scene make_cube_scene(int levels, int m, bool textured);
//! The unit cube of make_cube_scene(levels, 4, false) with 2 x 2 base quads per side and one region
//! per side.
Scene make_region_cube_scene(int levels);

} // namespace qpfix
