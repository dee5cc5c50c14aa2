#pragma once
// The report's `input` block (DESIGN.md "report.json keys"), shared by `info --json` and report.json.
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"

#include <nlohmann/json.hpp>

namespace qp_tool {

//! file, vertices, faces (as stored), triangles, boundary_loops, genus (total), genus_per_component,
//! components, bbox_diagonal, repairs.
nlohmann::json input_block(const quadparam::LoadResult& loaded, const quadparam::TopologySummary& topology);

} // namespace qp_tool
