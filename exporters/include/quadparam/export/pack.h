#pragma once
//! \file pack.h
//! \brief Packing of axis-aligned rectangles (atlas charts grown by their gutters) into one bin, with
//! optional 90-degree rotation. A MaxRects packer (best short side fit, rotation chosen per rectangle,
//! largest rectangles first); if it fails, stb_rect_pack's skyline best-fit packer with every
//! rectangle landscape, then portrait. The first attempt that fits wins.
//! Deterministic: the result depends only on the input rectangles and the bin.

#include <span>
#include <vector>

namespace quadparam {

//! One rectangle to place, in texels (gutters included).
struct PackRect {
  int width = 0;  //!< texels, >= 1
  int height = 0; //!< texels, >= 1
};

//! Where a rectangle went. When rotated, it occupies height x width texels at (x, y).
struct PackPlacement {
  int x = 0, y = 0;     //!< top-left corner in the bin, texels (x right, y down)
  bool rotated = false; //!< turned by 90 degrees: the occupied extent is (height, width)
};

//! Options of pack_rectangles().
struct PackOptions {
  bool allow_rotation = true; //!< rectangles may be turned by 90 degrees
};

//! Result of pack_rectangles().
struct PackResult {
  bool success = false;                   //!< every rectangle found a place inside the bin
  std::vector<PackPlacement> placements;  //!< one per input rectangle (valid when success)
  int used_width = 0;                     //!< right-most occupied texel + 1
  int used_height = 0;                    //!< bottom-most occupied texel + 1
};

//! Packs rectangles into a bin of width x height texels without overlaps.
//! \param rects the rectangles; each must have positive width and height.
//! \param width, height bin size in texels, > 0.
//! \throw std::invalid_argument for a non-positive rectangle or bin size.
PackResult pack_rectangles(std::span<const PackRect> rects, int width, int height,
                           const PackOptions& options = {});

} // namespace quadparam
