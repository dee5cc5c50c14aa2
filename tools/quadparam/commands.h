#pragma once
// The subcommands of the quadparam tool. Each returns the process exit code (DESIGN.md):
// 0 success, 1 usage error, 2 unreadable or invalid input, 3 processing failure.
#include <string>

namespace qp_tool {

struct InfoSettings {
  std::string mesh;  //!< input file
  bool json = false; //!< one JSON object instead of text
};

int run_info(const InfoSettings& settings);

} // namespace qp_tool
