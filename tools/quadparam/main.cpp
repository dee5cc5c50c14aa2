// quadparam: the command line. A thin main: parse arguments into settings structs, then call one
// function per subcommand. Commands and options are exactly those of DESIGN.md's command-line
// contract. Exit codes: 0 success, 1 usage error, 2 unreadable or invalid input, 3 processing failure.
#include "commands.h"
#include "malloc_tuning.h"
#include "output_dir.h"
#include "settings.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <unistd.h>

namespace {

void add_domain_options(CLI::App* cmd, qp_tool::RunSettings& s) {
  cmd->add_option("MESH", s.mesh, "input mesh (OBJ, PLY, OFF, STL, glTF, GLB)")->required();
  cmd->add_option("-o,--output", s.outdir, "output folder (created; must be empty unless --force)")->required();
  cmd->add_option("--target-patches", s.target_patches, "aim for about N coarse faces (default: automatic, §3.2)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--feature-angle", s.feature_angle, "sharp edges above DEG become constraints (default: off)")
      ->check(CLI::Range(0.0, 180.0));
  cmd->add_option("--features", s.features_file,
                  "extra constraint edges: one \"i j\" pair of 0-based vertex indices of the input file per line");
  cmd->add_option("--extract-faces", s.extract_faces,
                  "extract the domain on a copy decimated to about N faces (default: automatic above a few million)")
      ->check(CLI::Range(0LL, 1000000000LL));
}

void add_common_options(CLI::App* cmd, qp_tool::RunSettings& s) {
  cmd->add_option("--seed", s.seed, "random seed (default 0)");
  cmd->add_option("--threads", s.threads, "worker threads, 0 = all cores (default 0)")->check(CLI::Range(0, 1024));
  cmd->add_flag("--force", s.force, "replace quadparam's files in an existing non-empty OUTDIR");
  cmd->add_flag("--quiet", s.quiet, "no progress output");
}

} // namespace

int main(int argc, char** argv) {
  qp_tool::use_huge_pages(argv);
  qp_tool::keep_freed_memory();
  qp_tool::install_interrupt_handler();

  CLI::App app{"quadparam: quad-domain parameterization, Catmull-Clark hierarchies and baked game/web assets "
               "from 3D scans"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "quadparam 0.1.0");
  app.footer("Run 'quadparam COMMAND --help' for a command's options.");

  qp_tool::InfoSettings info;
  CLI::App* info_cmd = app.add_subcommand("info", "Print counts, topology and attributes of a mesh");
  info_cmd->add_option("MESH", info.mesh, "input mesh (OBJ, PLY, OFF, STL, glTF, GLB)")->required();
  info_cmd->add_flag("--json", info.json, "print one JSON object (the report's input block)");
  info_cmd->footer("Example: quadparam info scan.ply --json");

  qp_tool::RunSettings domain;
  CLI::App* domain_cmd = app.add_subcommand(
      "domain", "Build the quad parameterization domain: coarse.obj, domain.obj, regions.ply, report.json");
  add_domain_options(domain_cmd, domain);
  add_common_options(domain_cmd, domain);
  domain_cmd->footer("Example: quadparam domain bunny.obj -o out/bunny --target-patches 150");

  qp_tool::RunSettings convert;
  convert.convert = true;
  CLI::App* convert_cmd = app.add_subcommand(
      "convert", "Scan to assets: domain, Catmull-Clark hierarchy, baked atlas, glTF/USD with LODs, report.json");
  add_domain_options(convert_cmd, convert);
  convert_cmd->add_option("--levels", convert.levels, "hierarchy levels M_H0..M_H(L-1) (default 4)")
      ->check(CLI::Range(1, 7));
  convert_cmd->add_option("--max-triangles", convert.max_triangles,
                          "the finest exported LOD has at most N triangles (default: the input's count); the LOD "
                          "chain is chosen from the fitted levels")
      ->check(CLI::Range(1LL, 1000000000LL));
  convert_cmd->add_option("--max-size", convert.max_size_mb,
                          "asset.glb fits in MB megabytes (map sizes, codecs and the LODs kept are chosen; "
                          "report.json's budget says what; default 8, 0 = no budget)")
      ->check(CLI::Range(0.0, 1e6));
  convert_cmd->add_option("--atlas-size", convert.atlas_size, "atlas width = height in texels (default 2048)")
      ->check(CLI::Range(64, 16384));
  convert_cmd->add_option("--gutter", convert.gutter, "padding texels on EACH side of a chart (default 4, mip-aware: charts sit on a grid of 2G texels, so mip levels up to log2(2G) of a chart never read another chart)")
      ->check(CLI::Range(0, 64));
  convert_cmd->add_option("--texel-density", convert.texel_density,
                          "texels per model unit (overrides --atlas-size)")
      ->check(CLI::PositiveNumber);
  convert_cmd->add_option("--formats", convert.formats, "any of glb,gltf,usdz,usda (default glb,usdz)")
      ->delimiter(',')
      ->check(CLI::IsMember({"glb", "gltf", "usdz", "usda"}));
  convert_cmd->add_option("--texture-format", convert.texture_format,
                          "png or jpg for colour (default png; normal maps always png)")
      ->check(CLI::IsMember({"png", "jpg"}));
  convert_cmd->add_flag("--compress", convert.compress, "EXT_meshopt_compression + KHR_mesh_quantization in glTF");
  convert_cmd->add_option("--roughness", convert.roughness, "PBR roughness (default 1)")->check(CLI::Range(0.0, 1.0));
  convert_cmd->add_option("--up-axis", convert.up_axis, "up axis of the INPUT, Y or Z (default Y); outputs are Y-up")
      ->check(CLI::IsMember({"Y", "Z", "y", "z"}));
  convert_cmd->add_option("--unit-scale", convert.unit_scale,
                          "metres per input unit (default 1); glTF is metres, USD gets metersPerUnit")
      ->check(CLI::PositiveNumber);
  add_common_options(convert_cmd, convert);
  convert_cmd->footer("Example: quadparam convert scan.ply -o out/scan --levels 4 --atlas-size 4096 "
                      "--formats glb,usdz --up-axis Z --unit-scale 0.001");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;
  }
  try {
    if (*info_cmd) return qp_tool::run_info(info);
    if (*domain_cmd) return qp_tool::run_pipeline(domain);
    if (*convert_cmd) return qp_tool::run_pipeline(convert);
  } catch (const qp_tool::UsageError& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 3;
  }
  return 1;
}
