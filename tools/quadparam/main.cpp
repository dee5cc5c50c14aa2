// quadparam: command line. Parses arguments into settings structs and calls one function per
// subcommand; the commands and options are those of DESIGN.md's command-line contract.
#include "commands.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"quadparam: quad-domain parameterization and Catmull-Clark assets from 3D scans"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "quadparam 0.1.0");

  qp_tool::InfoSettings info;
  CLI::App* info_cmd = app.add_subcommand("info", "Print counts, topology and attributes of a mesh");
  info_cmd->add_option("MESH", info.mesh, "input mesh (OBJ, PLY, OFF, STL, glTF, GLB)")->required();
  info_cmd->add_flag("--json", info.json, "print one JSON object");
  info_cmd->footer("Example: quadparam info scan.ply --json");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    if (*info_cmd) return qp_tool::run_info(info);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 3;
  }
  return 1;
}
