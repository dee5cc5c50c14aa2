#pragma once
//! \file usd_writer.h
//! \brief USD assets without OpenUSD: asset.usda (+ textures/) and asset.usdz, written as text
//! layers and an uncompressed, 64-byte aligned zip following the USD and usdz specifications.
//!
//! Layer layout (DESIGN.md "USD layout"): `defaultPrim = "root"`, `upAxis = "Y"`,
//! `metersPerUnit = AssetContent::unit_scale`; `/root` is an Xform; `/root/mesh` is a Mesh whose
//! attributes, with no variant selected, are the quad base domain with
//! `subdivisionScheme = "catmullClark"` (`interpolateBoundary = "edgeOnly"`,
//! `faceVaryingLinearInterpolation = "all"`, as the library's OpenSubdiv adapter), its sharp edges
//! as creases and sharp vertices as corners (sharpness 10 = infinitely sharp), face-varying indexed
//! `primvars:st` and a binding to the colour-only material `/root/materials/base`. A variant set
//! `lod` on that prim has one variant `LOD{i}` per LOD (i = 0 the finest) overriding points, faceVertexCounts /
//! faceVertexIndices (the level's triangles, control vertices welded through vertex_source),
//! normals, `primvars:st` (face-varying, indexed), `subdivisionScheme = "none"`, empty creases /
//! corners and the binding (to `/root/materials/LOD{i}`); the default selection is `LOD0`.
//! Materials are UsdPreviewSurface networks reading the atlas through UsdUVTexture (colour:
//! sourceColorSpace "sRGB"; normal maps: "raw", scale (2,2,2,1), bias (-1,-1,-1,0)) and a
//! UsdPrimvarReader_float2 for `st`. Texture paths are `textures/<DESIGN.md name>` relative to the
//! layer, in asset.usda and inside asset.usdz.
//!
//! Composition: in USD's strength order (LIVRPS) a prim's local opinions are stronger than its
//! variants', so the base domain is not authored on /root/mesh itself (the variants could not
//! override it): it is `over "mesh"` inside the class prim `/base_domain`, which `/root` references
//! (an internal reference, weaker than the variant set). A composing reader therefore sees LOD i
//! when `lod = LOD{i}` is selected and the subdivision base domain when no variant is selected.
//! The base's binding targets `/base_domain/materials/base`, inside the referenced prim, which the
//! reference maps to `/root/materials/base` (a target outside the referenced prim would be dropped).
//! A variant that does not author the base's kind of normals blocks it (`= None`).
//! In asset.usdz the base domain is a layer of its own, the package's second file base_domain.usda
//! (defaultPrim /base_domain, the mesh as `def Mesh "mesh"`), which /root references by asset path
//! (`@./base_domain.usda@`, resolved inside the package): the same composition, and readers that
//! resolve file references but compose no variants (three.js's USDLoader) read the base domain
//! from it. Readers that compose neither (three.js on asset.usda) see /root/mesh without geometry.
//!
//! Frames: points are the input's model units rotated to Y-up (not scaled: metersPerUnit carries the
//! unit); `st` = (u, 1 - v) of the glTF-convention atlas UVs (USD's t axis points up the image).
//!
//! Output bytes depend only on the content and options.

#include "quadparam/export/asset.h"
#include "quadparam/export/gltf_writer.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace quadparam {

//! Which USD files write_usd_assets() writes.
struct UsdOptions {
  bool write_usdz = true;  //!< asset.usdz: root layer asset.usda first, base_domain.usda, then the textures
  bool write_usda = false; //!< asset.usda + textures/atlas_*.png|jpg beside it
  LogCallback log;         //!< optional progress / diagnostic messages
};

//! Writes the USD files selected by `options` into `directory` (created if needed).
//! \return the files written, relative to `directory` (textures as "textures/<name>").
//! \throw std::invalid_argument when the content is inconsistent (validate_asset_content) or the
//!        base domain's face-varying UVs cannot be derived from level 0.
//! \throw ProcessingError when a file cannot be written or the usdz would exceed 4 GiB.
AssetFiles write_usd_assets(const AssetContent& content, const std::filesystem::path& directory,
                            const UsdOptions& options = {});

//! The text of asset.usda (the base domain in its class prim /base_domain).
//! \throw std::invalid_argument as write_usd_assets().
std::string make_usda(const AssetContent& content);

//! asset.usdz's root layer (its first file): as make_usda() but /root references the base domain
//! in the package's second file, `prepend references = @./base_domain.usda@`.
//! \throw std::invalid_argument as write_usd_assets().
std::string make_usdz_root_layer(const AssetContent& content);

//! asset.usdz's second file, base_domain.usda: defaultPrim /base_domain holding the base domain as
//! `def Mesh "mesh"`.
//! \throw std::invalid_argument as write_usd_assets().
std::string make_usdz_base_layer(const AssetContent& content);

//! The complete asset.usdz in memory.
//! \throw std::invalid_argument, ProcessingError as write_usd_assets().
std::vector<std::uint8_t> make_usdz(const AssetContent& content);

} // namespace quadparam
