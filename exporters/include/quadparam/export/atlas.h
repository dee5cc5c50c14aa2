#pragma once
//! \file atlas.h
//! \brief Per-patch orthographic charts, one texel density, packing into one atlas, and the
//! triangulated levels with their atlas UVs and tangents (seed §6 "Texture mapping").
//!
//! Chart granularity (default, AtlasOptions::region_charts): one chart per region of M_B, i.e. every
//! M_H0 quad of one face of the coarse mesh: a disk and a height field along its normal (the shape
//! test, §3.3), so one orthographic view usually sees it one-to-one; fewer, larger charts mean fewer
//! seams, and a coarse LOD can keep only M_B's corners (lod_chain.h). A region chart that folds along
//! every view is split into the few edge-connected groups of its quads whose triangles all face the
//! group's mean normal (grown greedily), and a group that still folds into its quads. With region_charts off (the rest of this paragraph): one
//! chart per 2 x 2 block of M_H0 quads where four quads of one region meet at
//! an interior vertex (typically the four children of one quad of the quadrangulated M_B, §4.1),
//! otherwise one chart per quad of M_H0 (the base domain). Blocks that fold along every view are
//! dissolved into their quads, and so is every block when that packs a small layout better
//! (AtlasOptions::small_layout_charts). Reasons:
//! - every face of every level lies inside exactly one M_H0 quad (Hierarchy::face_base), so the
//!   coarsest level's triangles never straddle two charts; a finer granularity would have to cut
//!   level-0 triangles, a coarser one (regions of M_B) would give hexagon-like charts that fill at
//!   most ~75 % of any rectangle;
//! - an M_H0 quad lies inside one region of M_B, so it is a height field along its average normal (R3,
//!   §3.3), and its image is a quadrilateral: the affine (skewed) image basis below maps its
//!   enclosing parallelogram onto the chart rectangle, or its own grid fills the rectangle;
//! - seams stay on the domain's own edges, where the per-chart vertex split happens anyway;
//! - blocks halve the chart count per side, so gutters (2G texels per chart and axis) cost half as
//!   much: with single M_H0 quads a 2048 atlas of a ~4000-quad domain loses ~45 % to gutters and
//!   packing, with blocks about a quarter.
//!
//! Camera of a chart: orthographic, looking along -view where view = the area-weighted average
//! normal of the input triangles of the patch (Domain::triangle_base_face). Image basis: the
//! minimum-area enclosing parallelogram of all projected level vertices (sides along convex-hull
//! edges, sine of its angle >= AtlasOptions::min_skew_sine) mapped onto a rectangle (skewed basis)
//! when it covers the patch better than the minimum-area bounding rectangle, else that rectangle
//! (image axes = its sides). Both are linear maps of the image plane, so one texel sees the same view
//! line from every level: for orthographic charts the colour bake is exact for all levels at once.
//!
//! One-to-one test: a chart is one-to-one when every level's triangles keep their orientation once
//! projected (no folded texels, hence no UV overlap). Charts failing it retry with other views (the
//! levels' own average normal, the quad's diagonal normal, a max-min normal search); a chart that
//! still folds falls back to the patch's own (u, v): its level faces are laid out on their regular
//! 2^k x 2^k grid (ChartProjection::patch_uv), and the baker casts along the surface normal there.
//! Input triangles facing away from the chosen view (occluded texels) are measured per chart.
//!
//! Coverage: many M_H0 quads are kites or trapezoids (children of quadrangulated hexagons) that fill
//! only 60-80 % of any enclosing parallelogram. Charts below AtlasOptions::min_orthographic_fill try
//! a projective image basis next: still an orthographic camera (texels see parallel view lines), but
//! the image plane goes to the chart through the homography that sends the patch's four projected
//! outer corners onto a rectangle, kept when one-to-one, fuller, and with the local texel area
//! varying by at most AtlasOptions::max_projective_scale. The finest level's colour is exact there as
//! on the affine charts (its triangles span a few texels, over which the homography is linear to
//! well below a texel); a coarser level's triangle interpolates its UVs linearly, so along a
//! projective chart's border its two sides read points a fraction of the triangle apart (on the
//! cube-sphere of the bake's seam test a bound of 16 lets its 12 corner patches take the projective
//! basis, and the coarsest level's mean seam difference rises from 1.0 to 2.6 of 255; the default
//! 4 leaves them affine). Charts
//! still below the threshold use the patch grid instead, which fills its rectangle. Their texels are baked along the finest
//! level's normals; coarser levels read the shared colour at the same patch parameter (the usual
//! LOD correspondence) rather than along one view line.
//!
//! Units and frames: positions are model units (input frame); atlas texel coordinates have x to the
//! right and y down, (0, 0) at the top-left corner of texel (0, 0); UVs are texel coordinates divided
//! by the atlas size (glTF: (0, 0) top-left, v down).

#include "quadparam/domain/domain.h"
#include "quadparam/export/level_mesh.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <Eigen/Core>

#include <vector>

namespace quadparam {

//! How a chart maps the surface to the atlas.
enum class ChartProjection {
  skewed,    //!< orthographic along -view, affine basis from the patch's enclosing parallelogram
  rectangle, //!< orthographic along -view, minimum-area bounding rectangle basis
  //! orthographic along -view, the image plane mapped by the homography that sends the patch's four
  //! projected corners onto a rectangle (a quad patch that is a kite or a trapezoid in its view fills
  //! its chart; texel density varies within the chart, bounded by AtlasOptions::max_projective_scale)
  projective,
  patch_uv,  //!< the patch's own grid (u, v) (folded patches, or poor orthographic coverage); not orthographic
};

//! Name of a ChartProjection ("skewed", "rectangle", "projective", "patch_uv").
const char* to_string(ChartProjection projection);

//! One chart: a patch of the domain with its camera and its place in the atlas.
struct Chart {
  int base_face = -1;            //!< the first face of M_H0 (Domain::base) it covers
  std::vector<int> base_faces;   //!< every face of M_H0 it covers (1, or 4 for a 2 x 2 block)
  int region = -1;               //!< the face of M_B containing it (-1 if unknown)
  ChartProjection projection = ChartProjection::skewed;
  Vec3 view = Vec3::UnitZ();     //!< unit, outward; the camera looks along -view (orthographic charts)
  //! World (model units) -> atlas texels: texel = to_texel * p + offset (skewed and rectangle charts;
  //! to_texel * view = 0). Includes the chart's rotation and placement in the atlas.
  Eigen::Matrix<double, 2, 3> to_texel = Eigen::Matrix<double, 2, 3>::Zero();
  Vec2 offset = Vec2::Zero();    //!< texels
  //! Projective charts: texel = (h.x, h.y) / h.z with h = homography * (to_image * p, 1); to_image
  //! projects onto the image plane (to_image * view = 0), homography includes the placement.
  Eigen::Matrix<double, 2, 3> to_image = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();
  int x = 0, y = 0;              //!< top-left of the chart's rectangle in the atlas, texels (gutter included)
  int width = 0, height = 0;     //!< rectangle size in texels, gutter included (as placed, after rotation)
  bool rotated = false;          //!< turned by 90 degrees when packed
  bool one_to_one = true;        //!< every level projects without folds (false only for patch_uv before fallback)
  int view_attempt = 0;          //!< which view candidate passed the one-to-one test (0 = input average normal)
  double backfacing_fraction = 0;//!< input area of the patch facing away from view / patch input area
  double input_area = 0;         //!< input area of the patch, model units^2

  //! Atlas texel coordinates of a world point (orthographic charts).
  Vec2 texel(const Vec3& p) const {
    if (projection != ChartProjection::projective) return to_texel * p + offset;
    const Eigen::Vector3d h = homography * (to_image * p).homogeneous();
    return h.head<2>() / h.z();
  }
  //! Derivative of texel() at p (texels per model unit; its null space is the view line).
  Eigen::Matrix<double, 2, 3> texel_jacobian(const Vec3& p) const {
    if (projection != ChartProjection::projective) return to_texel;
    const Eigen::Vector3d h = homography * (to_image * p).homogeneous();
    const Vec2 t = h.head<2>() / h.z();
    const Eigen::Matrix2d d = (homography.topLeftCorner<2, 2>() - t * homography.block<1, 2>(2, 0)) / h.z();
    return d * to_image;
  }
};

//! Options of build_atlas().
struct AtlasOptions {
  int atlas_size = 2048;        //!< atlas width = height in texels (used when texel_density <= 0)
  double texel_density = 0;     //!< texels per model unit; > 0 overrides atlas_size (the atlas grows to fit)
  //! padding texels on EACH side of every chart; with `align` = 2^m and gutter >= 2^(m-1), no mip
  //! level up to m of a bilinear sample inside a chart reads another chart's texels (mip-aware)
  int gutter = 4;
  //! chart rectangles (gutters included) are multiples of `align` texels and placed on its grid, so
  //! every texel of mip levels up to log2(align) lies inside one chart's rectangle (a power of two)
  int align = 8;
  bool skewed_basis = true;     //!< allow the affine parallelogram basis (else minimum-area rectangles only)
  double min_skew_sine = 0.5;   //!< smallest sine of the parallelogram angle (texel spacing along its
                                //!< long diagonal grows as sqrt(1 + cos))
  int max_atlas_size = 16384;   //!< largest atlas side accepted when texel_density is given
  //! Orthographic charts whose finest level covers less than this fraction of their rectangle use
  //! the patch's own grid (u, v) instead (ChartProjection::patch_uv); 0 = orthographic wherever it
  //! is one-to-one.
  double min_orthographic_fill = 0.85;
  //! Orthographic charts below min_orthographic_fill try the projective image basis first (the
  //! homography taking the patch's four projected corners to a rectangle), kept when it is
  //! one-to-one, fills the rectangle better, and its local texel area varies across the chart by at
  //! most max_projective_scale (largest / smallest); false = skip it.
  bool projective_basis = true;
  double max_projective_scale = 4;
  //! one chart per region of M_B (every M_H0 quad of the region; a region is a disk and a height
  //! field along its normal, so one orthographic view usually sees it one-to-one); a region chart
  //! that folds along every view is split into groups of quads facing one way (then quads). Fewer, larger charts: fewer seams,
  //! and the coarse LOD can be simplified down to about M_B's polygons (lod_chain.h). false: the
  //! 2 x 2 blocks below.
  bool region_charts = true;
  bool block_charts = true;     //!< merge 2 x 2 blocks of M_H0 quads (one region) into one chart
  double block_min_cosine = 0.5;//!< a block's quad normals must be within acos(this) of their mean
  //! With at most this many charts, the layout with every block dissolved into its quads is also
  //! packed, and kept when it covers more of the atlas (few equal charts pack coarsely: six squares
  //! fill at most 2/3 of a square atlas, 24 quads of them ~0.9); 0 = never.
  int small_layout_charts = 256;
  LogCallback log;              //!< optional messages
};

//! Figures of the atlas, for the report.
struct AtlasStats {
  int charts = 0;               //!< number of charts
  int skewed_charts = 0;        //!< charts with the affine parallelogram basis
  int rectangle_charts = 0;     //!< charts with the minimum-area rectangle basis
  int projective_charts = 0;    //!< charts with the projective (corner homography) basis
  int fallback_charts = 0;      //!< charts that folded along every view and use the patch (u, v)
  int grid_charts = 0;          //!< one-to-one charts using the patch (u, v) for coverage (min_orthographic_fill)
  int retried_charts = 0;       //!< charts that folded along the input average normal (fixed by another view)
  int occluded_charts = 0;      //!< charts with more than 1 % of their input area facing away from the view
  double texel_density = 0;     //!< texels per model unit
  double utilization = 0;       //!< atlas texels whose centre is covered by a finest-level triangle / all texels
  double rectangle_fill = 0;    //!< sum of chart rectangle areas (with gutters) / atlas area
};

//! The atlas layout: charts, placements and every level with its UVs.
struct AtlasLayout {
  int width = 0, height = 0;          //!< atlas size in texels
  int gutter = 0;                     //!< padding texels on each side of every chart
  std::vector<Chart> charts;          //!< one per patch (a quad of M_H0 or a 2 x 2 block of them)
  std::vector<int> base_face_chart;   //!< face of M_H0 -> chart
  std::vector<LevelMesh> levels;      //!< levels[k] = hierarchy level k triangulated, k = 0 coarsest
  AtlasStats stats;
};

//! Builds the charts, packs them and triangulates every level with TEXCOORD_0, NORMAL and TANGENT.
//! Level k: each quad of Hierarchy::levels[k] becomes two triangles along its shorter diagonal
//! (other polygons a fan); vertices are split per chart; normals are area-weighted over the whole
//! level (smooth across seams); tangents follow glTF (+X = +u, +Y up = -v, bitangent = cross(N, T) * w).
//! \param input the input mesh the domain was built from (its triangles give the views).
//! \param domain base M_H0 and triangle_base_face (may be empty: then the finest level gives the views).
//! \param hierarchy levels (all-quad control meshes) and face_base.
//! \pre hierarchy has at least one level; face_base[k] has one entry per face of levels[k], each a
//!      face of domain.base; domain.triangle_base_face is empty or one entry per input triangle.
//! \throw std::invalid_argument when a precondition fails or an option is out of range.
//! \throw ProcessingError when the charts cannot be packed at the given texel density within
//!        max_atlas_size.
AtlasLayout build_atlas(const TriangleMesh& input, const Domain& domain, const Hierarchy& hierarchy,
                        const AtlasOptions& options = {});

//! Fraction of atlas texels whose centre lies strictly inside at least one triangle of the mesh
//! (UVs scaled by width, height). \param overlap_texels optional: receives the number of texels whose
//! centre lies strictly inside two or more triangles (UV overlap; 0 for a valid atlas).
double atlas_coverage(const LevelMesh& mesh, int width, int height, long long* overlap_texels = nullptr);

} // namespace quadparam
