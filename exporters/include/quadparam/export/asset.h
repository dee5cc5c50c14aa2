#pragma once
//! \file asset.h
//! \brief What the asset writers ship: the hierarchy levels as renderable meshes, the quad base
//! domain, the encoded atlas textures, the material parameters and the unit / up-axis conversion.
//! Shared by the glTF writer (gltf_writer.h) and the USD writer (usd_writer.h).
//!
//! Frames: every position, normal and tangent in an AssetContent is in the INPUT frame and units,
//! relative to AssetContent::origin (zero unless the input lies far from (0, 0, 0)). The writers
//! convert: glTF gets Y-up metres (rotated when the input is Z-up, scaled by unit_scale); USD gets
//! Y-up points in input units with `metersPerUnit = unit_scale`. A non-zero origin becomes the
//! glTF nodes' translation and /root's `xformOp:translate` in USD (doubles), so that the single-
//! precision vertex data stay exact to a fraction of the model's size.
//!
//! File names inside an output folder follow DESIGN.md ("Command-line contract").

#include "quadparam/export/level_mesh.h"
#include "quadparam/mesh/poly_mesh.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace quadparam {

//! Up axis of the input model.
enum class UpAxis { y, z };

//! An encoded image file held in memory.
struct EncodedImage {
  std::vector<std::uint8_t> bytes; //!< complete PNG, JPEG, WebP or KTX2 file content
  std::string mime_type;           //!< "image/png", "image/jpeg", "image/webp" or "image/ktx2"
};

//! Everything an asset writer needs. levels[0] is the coarsest LOD, levels[L-1] the finest; the
//! files name them by their LOD index i = L-1-k (LOD0 the finest, the engines' convention).
struct AssetContent {
  //! The LOD chain, coarsest first, L >= 1; LevelMesh::level is the hierarchy level each came from.
  std::vector<LevelMesh> levels;
  //! The model's name: meshes, materials and nodes are `<name>_LOD{i}`.
  std::string name = "model";
  //! The quad base domain M_H0 after restriction (= level 0's control mesh), with sharp edges and
  //! corners; the USD writer ships it as a catmullClark surface. May be empty (no faces): the USD
  //! base prim then falls back to level 0's triangles.
  PolyMesh base;
  //! Face-varying atlas UVs of `base`, one per entry of base.face_vertices, glTF convention (v down).
  //! Empty: derived from levels[0] with face_varying_uvs().
  std::vector<Vec2f> base_uvs;
  //! The colour atlas (sRGB): "image/png" or "image/jpeg".
  EncodedImage color;
  //! One tangent-space normal map per LOD (PNG), baked against levels[k], glTF convention; their
  //! sizes may differ (coarser LODs are seen smaller).
  std::vector<EncodedImage> normal_maps;
  //! Optional compact images the glTF writer ships instead of `color` / `normal_maps`: WebP
  //! ("image/webp", EXT_texture_webp) or KTX2 ("image/ktx2", Basis Universal, KHR_texture_basisu),
  //! named atlas_color.{webp,ktx2} / atlas_normal_LOD{i}.{webp,ktx2} beside asset.gltf. Empty bytes (or an empty
  //! gltf_normal_maps) = the glTF asset uses the PNG / JPEG image. The USD writer and
  //! write_texture_files() always use `color` / `normal_maps`, which USD can read; the glTF writer
  //! may use them as the fallback images (GltfOptions::texture_fallback).
  EncodedImage gltf_color;
  //! Empty, or one per level (entries with empty bytes use normal_maps[k]).
  std::vector<EncodedImage> gltf_normal_maps;
  //! PBR roughness in [0, 1]; metallic is 0.
  float roughness = 1.0f;
  //! Up axis of the input; outputs are Y-up.
  UpAxis up_axis = UpAxis::y;
  //! Metres per input unit (> 0).
  double unit_scale = 1.0;
  //! Where the positions are relative to, input frame and units (finite).
  Vec3 origin = Vec3::Zero();
};

//! Rotates a vector of the input frame into the Y-up output frame: identity for UpAxis::y,
//! (x, y, z) -> (x, z, -y) for UpAxis::z (a proper rotation, -90 degrees about +X, so handedness and
//! winding are kept).
inline Vec3f to_y_up(const Vec3f& v, UpAxis up) {
  return up == UpAxis::z ? Vec3f(v.x(), v.z(), -v.y()) : v;
}
inline Vec3 to_y_up(const Vec3& v, UpAxis up) {
  return up == UpAxis::z ? Vec3(v.x(), v.z(), -v.y()) : v;
}

//! Face-varying UVs of a control mesh taken from its triangulated level: for every corner of every
//! face of `control`, the UV of the level vertex that triangle_face / vertex_source map to it.
//! \param control the level's control mesh (e.g. the base domain for level 0).
//! \param level the triangulated level whose triangle_face refer to control's faces.
//! \return one UV per entry of control.face_vertices (corners no triangle reaches get (0,0)).
//! \throw std::invalid_argument when triangle_face / vertex_source are missing or out of range.
std::vector<Vec2f> face_varying_uvs(const PolyMesh& control, const LevelMesh& level);

//! File name of the colour atlas for a MIME type: "atlas_color.png", "atlas_color.jpg",
//! "atlas_color.webp" or "atlas_color.ktx2".
//! \throw std::invalid_argument for another MIME type.
std::string color_texture_name(const std::string& mime_type);
//! File name of LOD i's normal map: "atlas_normal_LOD{i}.png" (.webp for "image/webp", .ktx2 for
//! "image/ktx2").
//! \throw std::invalid_argument for another MIME type.
std::string normal_texture_name(int lod, const std::string& mime_type = "image/png");

//! The image the glTF asset ships for the colour atlas: gltf_color when it has bytes, else color.
inline const EncodedImage& gltf_color_image(const AssetContent& content) {
  return content.gltf_color.bytes.empty() ? content.color : content.gltf_color;
}
//! The image the glTF asset ships as level k's normal map: gltf_normal_maps[k] when it has bytes,
//! else normal_maps[k].
inline const EncodedImage& gltf_normal_image(const AssetContent& content, std::size_t k) {
  return k < content.gltf_normal_maps.size() && !content.gltf_normal_maps[k].bytes.empty() ? content.gltf_normal_maps[k]
                                                                                            : content.normal_maps[k];
}

//! LOD index of content.levels[k]: L-1-k (0 = the finest).
inline int lod_index(const AssetContent& content, int k) { return static_cast<int>(content.levels.size()) - 1 - k; }
//! Name of content.levels[k]'s mesh, material and node: "<name>_LOD{i}".
inline std::string lod_name(const AssetContent& content, int k) {
  return content.name + "_LOD" + std::to_string(lod_index(content, k));
}

//! Checks an AssetContent before writing: at least one level, a non-empty name, consistent attribute sizes, indices
//! in range, one normal map per level, known MIME types (PNG / JPEG colour, PNG normal maps; the
//! glTF-only images WebP or KTX2), unit_scale > 0, roughness in [0, 1].
//! \throw std::invalid_argument naming the first problem.
void validate_asset_content(const AssetContent& content);

//! Writes the atlas textures under their DESIGN.md names into `directory` (created if needed):
//! atlas_color.{png,jpg} and atlas_normal_LOD{i}.png.
//! \return the files written, relative to `directory`, in writing order.
//! \throw ProcessingError when a file cannot be written.
std::vector<std::string> write_texture_files(const AssetContent& content,
                                             const std::filesystem::path& directory);

} // namespace quadparam
