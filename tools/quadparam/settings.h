#pragma once
// Settings of the `domain` and `convert` commands: one field per option of DESIGN.md's command-line
// contract, with its default.
#include <string>
#include <vector>

namespace qp_tool {

struct RunSettings {
  std::string mesh;   //!< input file
  std::string outdir; //!< -o OUTDIR
  bool convert = false; //!< false: `domain` (domain outputs only)

  // domain options
  int target_patches = 0;       //!< 0 = automatic (§3.2)
  double feature_angle = 0;     //!< degrees; 0 = off
  bool feature_angle_auto = true; //!< --feature-angle auto (FitRefinementOptions::auto_features)
  std::string features_file;    //!< "i j" vertex pairs of the file as read, one per line
  long long extract_faces = 0; //!< 0 = automatic (DomainOptions::auto_extract_above), N = decimate to about N faces

  // convert options
  int levels = 4;          //!< --levels L, or the most levels (auto) when levels_auto
  bool levels_auto = true; //!< --levels auto (the default): fewer levels for large domains
  long long max_triangles = 0; //!< the finest exported LOD's triangle cap; 0 = the input's count
  double max_size_mb = 8;      //!< asset.glb budget in megabytes (10^6 bytes); 0 = none
  int atlas_size = 2048;
  int gutter = 4; //!< with the atlas's 8-texel chart grid: mip-aware up to mip 3
  double texel_density = 0; //!< texels per model unit; 0 = from atlas_size
  std::vector<std::string> formats{"glb", "usdz"};
  std::string texture_format = "png"; //!< glTF colour atlas: png, jpg or webp (lossy; JPEG for the files and USD)
  std::string normal_format;          //!< glTF normal maps: png or webp (lossless); empty = webp with a webp texture_format
  bool texture_fallback = false;      //!< WebP textures also carry their PNG / JPEG image (EXT_texture_webp used, not required)
  bool compress = false;
  bool previews = false; //!< --previews: previews/*.png ray-traced with Embree
  double roughness = 1.0;
  std::string up_axis = "Y";
  double unit_scale = 1.0;
  int refine_rounds = 2; //!< the fit's loop back to the domain (hierarchy/fit_refinement.h)
  bool strict = false;   //!< exit 3 when a quality target is missed

  // common options
  unsigned long long seed = 0;
  int threads = 0; //!< 0 = all cores
  bool force = false;
  bool quiet = false;
};

//! Runs `domain` or `convert`; returns the exit code (0, 2 invalid input, 3 processing failure).
int run_pipeline(const RunSettings& settings);

} // namespace qp_tool
