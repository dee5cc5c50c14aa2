#pragma once
// The diagonal of each quad of the finest level (§6, output): a quad written to a file is split by
// its readers into the fan triangles (v0, v1, v2), (v0, v2, v3); a non-convex or folded-over quad
// the fit leaves (a reflex corner after the final projection, §4.2) can have one diagonal along
// which both halves face the input and one along which a half turns over. Each face is started at
// the corner whose fan faces the input best. Private, internal.
#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <vector>

namespace quadparam::hierarchy_detail {

//! Per face of m: 1 where m's quad f split from corner 1 has fewer fan triangles against the
//! input (internal::triangle_against_input()) than split from corner 0; 0 otherwise (ties,
//! polygons other than quads). face_normals: the input's. Deterministic at any thread count.
std::vector<std::uint8_t> choose_fan_starts(const SurfaceQuery& surface, const std::vector<Vec3>& face_normals,
                                            const PolyMesh& m);

//! Rotates each face f of m to start at corner start[f] (start empty: none).
void apply_fan_starts(PolyMesh& m, const std::vector<std::uint8_t>& start);

} // namespace quadparam::hierarchy_detail
