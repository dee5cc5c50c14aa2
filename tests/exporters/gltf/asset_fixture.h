#pragma once
// Procedural AssetContent for the asset-writer tests (glTF and USD): a quad cube base domain with
// sharp edges, levels made by splitting every base face into 2^k x 2^k quads pushed onto a sphere,
// one chart per base face (vertices split along base edges), small PNG textures.
#include "quadparam/export/asset.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace qptest {

//! Options of make_test_asset().
struct TestAssetOptions {
  int levels = 3;                                   //!< L
  quadparam::UpAxis up_axis = quadparam::UpAxis::y; //!< input frame
  double unit_scale = 1.0;                          //!< metres per unit
  bool jpeg_color = false;                          //!< colour texture as a (fake-free, real) JPEG
  int texture_size = 8;                             //!< texels per side
};

//! A complete AssetContent; level k has 6 * 4^k quads (12 * 4^k triangles).
quadparam::AssetContent make_test_asset(const TestAssetOptions& options = {});

//! Encodes a w x h RGB image with a simple pattern as PNG (or JPEG) bytes (stb_image_write).
std::vector<std::uint8_t> make_test_image(int w, int h, int seed, bool jpeg = false);

//! Reads a whole file.
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

//! Splits a GLB into its JSON text and BIN chunk; fails the test on a malformed container.
struct GlbChunks {
  std::string json;
  std::vector<std::uint8_t> bin;
};
GlbChunks split_glb(const std::vector<std::uint8_t>& glb);

//! Runs `node SCRIPT ARGS` with the node readers folder as first argument; returns stdout.
//! Fails the test (REQUIRE) when node or the readers are missing, or the script fails.
std::string run_node_script(const std::string& script, const std::string& args);

} // namespace qptest
