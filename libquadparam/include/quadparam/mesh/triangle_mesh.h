#pragma once
//! \file triangle_mesh.h
//! \brief The input mesh as every stage sees it: welded positions, triangles and the colour sources.

#include "quadparam/mesh/types.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace quadparam {

//! An 8-bit RGBA image, sRGB-encoded colour, row 0 at the top (as image files store it).
struct Image {
  int width = 0;                   //!< texels
  int height = 0;                  //!< texels
  std::vector<std::uint8_t> rgba;  //!< width * height * 4 bytes, row-major from the top row
  std::string source;              //!< where it came from (file path or "embedded image N"), for messages

  bool empty() const { return width <= 0 || height <= 0; }
};

//! A triangle mesh with optional colour sources, in the units and frame of the input file.
//!
//! Vertices are welded by position: seams of the texture parametrization are carried per corner
//! (corner_uvs), so the topology is that of the welded surface.
struct TriangleMesh {
  std::vector<Vec3> positions;               //!< one per vertex, model units
  std::vector<std::array<int, 3>> triangles; //!< counter-clockwise vertex indices

  //! Optional per-vertex colour, sRGB-encoded in [0,1]; empty or one per vertex.
  std::vector<Vec3f> colors;

  //! Optional per-vertex shading normals as stored in the input file (OBJ vn, PLY nx/ny/nz, glTF
  //! NORMAL under the node's inverse-transpose); empty or one per vertex. After load_mesh() /
  //! validate_mesh() every entry is a unit vector: where welding merges vertices, or where an OBJ
  //! vertex gets different vn on its corners, the vertex takes the angle-weighted mean of those
  //! normals (each corner weighted by its interior angle, so the result does not depend on how the
  //! faces are triangulated); a non-finite or zero-length normal is replaced by the geometric
  //! vertex_normals() of that vertex; when a connected component's normals mostly point against its
  //! (repaired) orientation, they are negated; when the file has normals on some vertices only, none
  //! are kept. Empty when the file has none: use vertex_normals() then.
  std::vector<Vec3f> normals;

  //! Optional per-corner texture coordinates; empty or one triple per triangle. glTF convention:
  //! (0,0) is the top-left corner of the image, u to the right, v down, in image widths/heights.
  std::vector<std::array<Vec2f, 3>> corner_uvs;
  //! Optional per-triangle texture index into textures (-1: none); empty or one per triangle.
  std::vector<int> triangle_texture;
  //! Colour textures (OBJ map_Kd, glTF baseColorTexture), decoded.
  std::vector<Image> textures;
  //! Optional per-material constant colour (sRGB [0,1]) used where a triangle has no texture;
  //! indexed like textures by triangle_texture when the texture at that index is empty.
  std::vector<Vec3f> texture_fallback_color;

  //! For every vertex of the file as read (before welding and repairs): the vertex it became, or -1
  //! if it was dropped. Used to map user constraint edges ("--features") onto this mesh.
  std::vector<int> file_vertex_to_vertex;

  std::size_t n_vertices() const { return positions.size(); }
  std::size_t n_triangles() const { return triangles.size(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_uvs() const { return !corner_uvs.empty(); }
  bool has_texture() const {
    for (const Image& t : textures)
      if (!t.empty()) return true;
    return false;
  }
};

//! Unit face normals (zero for degenerate faces).
std::vector<Vec3> face_normals(const TriangleMesh& mesh);
//! Unit area-weighted vertex normals (angle-weighted where areas vanish).
std::vector<Vec3> vertex_normals(const TriangleMesh& mesh);
//! Area of each triangle.
std::vector<double> face_areas(const TriangleMesh& mesh);
//! Axis-aligned bounding box of the positions: {min, max}. Zero box for an empty mesh.
std::array<Vec3, 2> bounding_box(const std::vector<Vec3>& positions);
//! Length of the bounding box diagonal.
double bounding_box_diagonal(const std::vector<Vec3>& positions);

} // namespace quadparam
