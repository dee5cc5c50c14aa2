#pragma once
//! \file bake.h
//! \brief Baking of the atlas textures by ray casting into the INPUT mesh (seed §6 "Texture mapping"):
//! one colour atlas shared by every level, one tangent-space normal map per level, optionally an
//! object-space normal map, with gutters dilated so that bilinear and mip sampling never see
//! background.
//!
//! Per texel of a chart (gutters included):
//! - colour (and object-space normal), for texels inside a chart triangle of any level (and their
//!   8-neighbours with BakeOptions::bilinear_ring; other texels are dilated): the texel's view line, i.e. a ray along -Chart::view through
//!   the texel centre on the chart's image plane, through the finest level's surface (at the finest
//!   triangle under the texel, or the nearest one for gutter texels), within a bound either way;
//!   the accepted hit nearest to that surface point (below) gives the colour (barycentric vertex colour, or the
//!   input texture sampled bilinearly at the hit's interpolated UV, sRGB). Because the chart map is
//!   linear, every level's UVs see the same view line: the colour atlas is exact for all levels.
//!   patch_uv charts cast along the finest level's interpolated normal instead.
//! - tangent-space normal of level k: the input's interpolated smooth normal at a hit, expressed in
//!   the TBN of level k's triangle interpolated at the texel exactly as a glTF viewer does it (and as
//!   the writers ship it): N = normalize(interpolated NORMAL), T = interpolated TANGENT.xyz
//!   Gram-Schmidt against N, B = cross(N, T) * w of the triangle's first vertex; stored as
//!   (x, y, z) * 0.5 + 0.5 in 8 bits, and in 16 bits too on request (+X right, +Y up); a normal
//!   whose z is below 0.05 (pointing into the level's surface, where the input folds under it) is
//!   tilted up to z = 0.05 keeping its tangent-plane direction, so no texel points inwards. The hit is, by BakeOptions::normal_rays,
//!   the colour ray's (view), or a ray along level k's interpolated normal (the usual "cage" bake), or
//!   along level k's triangle normal (default: the closest-point correspondence between level k and
//!   the input, hence the smallest normal error when level k is compared with the input).
//!   A level's own ray is not cast where it crosses the input triangle that the same texel's
//!   view ray hit, or one reached from it by walking at most three edge neighbours towards the
//!   crossing, within a quarter of its bound of the level and on a face oriented like it: that
//!   crossing (Moller-Trumbore in double precision, as a cast refines its hit) is its hit, the one a
//!   cast finds unless another sheet lies nearer still (bunny: 11.0M of 11.7M such rays are not
//!   cast; evalbake normal errors of levels 0-2 unchanged to 1e-3 degrees).
//!   The input's smooth normal interpolates its own vertex normals (TriangleMesh::normals) where
//!   the file has them, else its geometric vertex_normals(); the object-space map bakes the same.
//! - every ray runs from the bound outside its point on the level surface to the bound inside and
//!   keeps the hit nearest to that point on an input face oriented like the level (its normal
//!   against the ray's inward direction): the sheet the level approximates there, not a separate
//!   part lying over it (the avocado's stone over its cut face) nor the far side of a thin part;
//!   faces of the other orientation are stepped over, and an accepted hit farther outside than a
//!   texel and a tenth of the bound is only a candidate (the ray goes on past it);
//! - a texel whose rays all miss is flagged, counted (when its centre is inside a chart triangle)
//!   and filled from its neighbours.
//! Dilation: every texel of a chart rectangle that was not baked (gutters, misses) takes the value of
//! the chart's nearest baked texel (exact Euclidean distance transform inside the rectangle), so
//! the mip levels that stay inside the rectangle (AtlasOptions::align) read only the chart's own
//! colours; then every texel outside the rectangles takes its nearest rectangle texel's value
//! (the same transform over the whole atlas): no mip level reads a flat background colour.
//!
//! Determinism: charts are processed in parallel (TBB), each writing only its own rectangle; ray
//! batches are per-element; the result is identical at any thread count.

#include "quadparam/export/atlas.h"
#include "quadparam/mesh/image_io.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Which hit a level's normal map reads.
enum class NormalRays {
  view,         //!< the colour ray's hit (one ray set for every map)
  level_normal, //!< a ray along the level's interpolated normal (one ray set per coarser level; the
                //!< finest level shares the colour rays)
  face_normal,  //!< a ray along the level triangle's own normal: the closest-point correspondence
                //!< between a level and the input (what evalbake.py measures); finest level shares
                //!< the colour rays
};

//! Options of bake_textures().
struct BakeOptions {
  int supersample = 1;              //!< 1 or 2: rays per texel along each axis (2 = 2x2)
  bool color = true;                //!< bake the colour atlas
  bool normal_maps = true;          //!< bake one tangent-space normal map per level
  bool object_space_normals = false;//!< also bake an object-space normal map (level independent)
  //! 8, or 16: the tangent-space maps are also stored at 16 bits per channel
  //! (BakeResult::normal16_per_level, written as 16-bit PNG by encode_image()), the same normals
  //! without the 8-bit rounding; the 8-bit maps are baked either way.
  int normal_bits = 8;
  NormalRays normal_rays = NormalRays::face_normal; //!< hits used by the tangent-space maps
  //! A level's own ray takes its crossing with the input triangle its texel's view ray hit (or one
  //! a few edge neighbours on) instead of a traversal, where that crossing lies near the level
  //! (see the file comment); false: every such ray is cast.
  bool reuse_view_hits = true;
  //! Bake the input's own vertex normals (TriangleMesh::normals) where it has them; false: the
  //! smooth normals of its geometry (vertex_normals()). `quadparam convert` sets it for glTF input,
  //! whose NORMAL attribute is the asset's shading normal by the glTF 2.0 specification; for OBJ vn
  //! and PLY nx/ny/nz, which scanning software often estimates from the points, it bakes the
  //! geometry's own normals.
  bool use_input_normals = true;
  //! Largest distance from a level surface to the input along a ray (each way), model units;
  //! 0 = automatic (per chart and level: 0.75 x its longest triangle edge, at least 1e-3 x the input
  //! diagonal).
  double ray_bound = 0;
  Vec3f default_color = Vec3f(1, 1, 1); //!< sRGB colour where the input has no colour source
  bool fill_background = true;      //!< fill texels outside every chart with their nearest chart texel
  //! Also bake the 8-neighbours of the texels inside a level's triangles (the bilinear support at
  //! full size: a sample on a chart border reads the surface beyond it). false (default): only
  //! the texels inside (the colour atlas: inside any level's triangles; a level's normal map:
  //! inside its own), every other texel of the chart's rectangle takes its nearest such texel, so
  //! that the mip levels' texels along a border average the chart's own texels and their copies,
  //! not the surface's continuation across the border (evalseams.py: gutter_fill and the mip
  //! levels' differences from the chart's own texels).
  bool bilinear_ring = false;
  LogCallback log;                  //!< optional messages
};

//! Figures of the bake, for the report.
struct BakeStats {
  long long rays = 0;                    //!< rays cast
  long long reused_hits = 0;             //!< normal-map rays answered by a view ray's hit (not cast)
  long long covered_texels = 0;          //!< texels whose centre lies in a finest-level triangle
  long long missed_texels = 0;           //!< covered texels whose colour rays all missed (filled from neighbours)
  std::vector<long long> missed_normal_texels; //!< per level: covered texels of that level whose normal rays missed
  long long dilated_texels = 0;          //!< colour texels filled by dilation (misses, gutters, background)
  bool has_color_source = false;         //!< the input had vertex colours or a texture
  double seconds = 0;                    //!< wall time of bake_textures
};

//! The baked textures (8-bit RGBA, row 0 at the top, layout.width x layout.height).
struct BakeResult {
  Image color;                       //!< sRGB colour (BakeOptions::default_color without a source)
  std::vector<Image> normal_per_level; //!< normal_per_level[k]: tangent space of layout.levels[k]
  Image object_normal;               //!< object-space normals * 0.5 + 0.5 (if requested)
  //! normal16_per_level[k]: normal_per_level[k] at 16 bits per channel (BakeOptions::normal_bits 16)
  std::vector<Image16> normal16_per_level;
  BakeStats stats;
};

//! Bakes the atlas textures of a layout from the input mesh.
//! \param input the input mesh (positions, triangles, colours / texture, optional normals).
//! \param surface ray queries over the same input mesh.
//! \param layout the atlas from build_atlas() for this input.
//! \param topology build_topology(input), when the caller has it (the coarser levels' crossings
//!        walk it); nullptr: built here when the crossings need it.
//! \pre layout has at least one level and a positive size; supersample is 1 or 2; topology, when
//!      given, has three corners per input triangle.
//! \throw std::invalid_argument when a precondition fails.
BakeResult bake_textures(const TriangleMesh& input, const SurfaceQuery& surface, const AtlasLayout& layout,
                         const BakeOptions& options = {}, const MeshTopology* topology = nullptr);

//! Fills invalid texels of image inside the rectangle [x0, x0 + w) x [y0, y0 + h) ring by ring: a
//! texel next to valid ones (8-neighbourhood, earlier rings) takes their mean. Reads and writes only
//! inside the rectangle.
//! \param valid one byte per image texel (row-major, image size); nonzero = valid; filled texels
//!        become valid.
//! \param max_rings rings to fill (< 0: until nothing is left to fill).
//! \return number of texels filled.
//! \pre valid.size() == width * height of image; the rectangle lies inside the image.
//! \throw std::invalid_argument when a precondition fails.
long long dilate_image(Image& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int max_rings = -1);

//! A tangent-space normal map reduced by `factor` (a power of two, 1 = a copy) along each axis: each
//! output texel decodes its factor x factor block ((c / 255) * 2 - 1), averages, renormalizes and
//! re-encodes the mean normal (alpha 255), as a mip level of the map. The size is rounded up; a
//! block past the border averages the texels it has. Used for the smaller maps of coarser LODs.
//! \throw std::invalid_argument for an empty image or a factor that is not a power of two >= 1.
Image reduce_normal_map(const Image& map, int factor);

//! An RGBA image reduced by `factor` (a power of two, 1 = a copy) along each axis, each texel the
//! rounded mean of its factor x factor block (the box filter of a mip level); size rounded up.
//! \throw std::invalid_argument as reduce_normal_map().
Image reduce_image(const Image& image, int factor);

//! The same for a 16-bit image.
long long dilate_image(Image16& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int max_rings = -1);

} // namespace quadparam
