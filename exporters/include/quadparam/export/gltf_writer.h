#pragma once
//! \file gltf_writer.h
//! \brief glTF 2.0 assets with a LOD chain: asset.glb (MSFT_lod), lod/LOD{i}.glb and
//! asset.gltf + asset.bin, optionally compressed with EXT_meshopt_compression + KHR_mesh_quantization.
//!
//! Layout of every asset: one mesh per LOD named `<model>_LOD{i}` (i = 0 the finest, the engines'
//! convention; AssetContent::levels[k] is LOD L-1-k) with POSITION (min/max), NORMAL, TANGENT,
//! TEXCOORD_0 and indices, and `extras` {lod, hierarchy_level, geometry, simplified, triangles}
//! (LevelMesh); one PBR metallic-roughness material per LOD (named like its mesh) sharing the colour
//! atlas texture (sRGB base colour), normalTexture = `atlas_normal_LOD{i}`, metallic 0, roughness
//! from the content. In asset.glb / asset.gltf LOD0's node is the scene's only root node and lists
//! the coarser LODs' nodes in its MSFT_lod extension (finest -> coarsest) with MSFT_screencoverage
//! in its extras (LOD m down to the coverage triangles(LOD m+1) / triangles(LOD0), at most 0.5; the
//! coarsest 0); MSFT_lod is used, not required, so viewers without it show LOD0. Positions are Y-up
//! metres.
//!
//! Compression (GltfOptions::compress): vertex attributes are quantized (KHR_mesh_quantization:
//! POSITION uint16 with the dequantization in the node transform, NORMAL / TANGENT int16
//! normalized, TEXCOORD_0 uint16 normalized) and every vertex / index bufferView is encoded with
//! meshoptimizer (EXT_meshopt_compression, modes ATTRIBUTES / TRIANGLES). The parent bufferViews
//! point into a data-less fallback buffer (index 1, tagged `fallback`), so both extensions are in
//! extensionsRequired. Textures are never recompressed.
//!
//! Textures: the colour atlas and the normal maps as AssetContent gives them (gltf_color_image(),
//! gltf_normal_image()): PNG / JPEG in the core `source`, WebP through EXT_texture_webp, KTX2
//! (Basis Universal) through KHR_texture_basisu (see GltfOptions::texture_fallback for the
//! extension rules).
//!
//! Output bytes depend only on the content and options (no time stamps, no thread-order effects).

#include "quadparam/export/asset.h"
#include "quadparam/mesh/types.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace quadparam {

//! Which glTF files write_gltf_assets() writes, and how.
struct GltfOptions {
  bool write_glb = true;        //!< asset.glb: all levels, MSFT_lod chain, textures embedded
  bool write_lod_files = true;  //!< lod/LOD{i}.glb: each LOD as a standalone asset
  bool write_gltf = false;      //!< asset.gltf + asset.bin, textures referenced as files beside it
  //! With write_gltf: also write the PNG / JPEG texture files (write_texture_files():
  //! atlas_color.{png,jpg}, atlas_normal_LOD{i}.png). Turn off when the caller writes them itself.
  //! The WebP / KTX2 files asset.gltf references (AssetContent::gltf_color / gltf_normal_maps) are
  //! always written beside it.
  bool write_texture_files = true;
  //! WebP / KTX2 textures (EXT_texture_webp, KHR_texture_basisu) also carry the PNG / JPEG image
  //! (AssetContent::color / normal_maps) as their core `source`, for viewers without the
  //! extension, which is then only used, not required. Off: the WebP / KTX2 image alone, its
  //! extension required (smaller files).
  bool texture_fallback = false;
  //! EXT_meshopt_compression + KHR_mesh_quantization (needs a build with meshoptimizer).
  bool compress = false;
  LogCallback log; //!< optional progress / diagnostic messages
};

//! Files written by an asset writer.
struct AssetFiles {
  std::vector<std::string> files; //!< relative to the output directory, in writing order
};

//! Which glTF asset make_glb() builds.
struct GlbSelection {
  //! -1: every level with the MSFT_lod chain (asset.glb); k >= 0: AssetContent::levels[k] alone
  //! (lod/LOD{L-1-k}.glb).
  int level = -1;
  bool compress = false; //!< as GltfOptions::compress
  bool texture_fallback = false; //!< as GltfOptions::texture_fallback
};

//! Writes the glTF files selected by `options` into `directory` (created if needed).
//! \param content levels, textures and conversion; see AssetContent.
//! \param directory output folder; existing files with the same names are replaced.
//! \return the files written, relative to `directory`.
//! \throw std::invalid_argument when the content is inconsistent (validate_asset_content) or
//!        compression is asked for in a build without meshoptimizer.
//! \throw ProcessingError when a file cannot be written.
AssetFiles write_gltf_assets(const AssetContent& content, const std::filesystem::path& directory,
                             const GltfOptions& options = {});

//! Builds one GLB file in memory (the bytes write_gltf_assets() writes).
//! \throw std::invalid_argument as write_gltf_assets().
std::vector<std::uint8_t> make_glb(const AssetContent& content, const GlbSelection& selection = {});

//! Whether this build can write EXT_meshopt_compression.
bool gltf_compression_available();

} // namespace quadparam
