#pragma once
//! \file write_mesh.h
//! \brief Plain-text OBJ and binary PLY writers for the domain and hierarchy outputs (coarse.obj,
//! domain.obj, level{k}.obj, regions.ply). Output is byte-deterministic: fixed number formatting.

#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace quadparam {

//! Writes a polygon mesh as OBJ (v / f lines, 1-based indices; sharp edges as a comment-free
//! `l` element list is not written: OBJ has no crease semantics).
//! \param offset added to every position as written: meshes processed relative to an origin far
//!        from (0, 0, 0) go back to the input frame. Positions have 9 significant digits when the
//!        offset is zero; otherwise the shortest digits that read back as the same double.
//! \throw std::runtime_error when the file cannot be written.
void write_obj(const std::string& path, const PolyMesh& mesh, const std::string& header_comment = {},
               const Vec3& offset = Vec3::Zero());

//! Writes a triangle mesh with one RGB colour per face as binary little-endian PLY
//! (vertex: float x y z, double when offset is not zero; face: uchar-count int vertex_indices,
//! uchar red green blue).
//! \param offset added to every position as written (see write_obj()).
//! \pre face_colors.size() == mesh.triangles.size()
//! \throw std::runtime_error when the file cannot be written.
void write_ply_face_colors(const std::string& path, const TriangleMesh& mesh,
                           const std::vector<std::array<std::uint8_t, 3>>& face_colors,
                           const Vec3& offset = Vec3::Zero());

//! A well-spread, deterministic colour for label i (golden-angle hue walk).
std::array<std::uint8_t, 3> label_color(int i);

} // namespace quadparam
