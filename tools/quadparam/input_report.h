#pragma once
// The report's `input` block (DESIGN.md "report.json keys"), shared by `info --json` and report.json.
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"

#include <nlohmann/json.hpp>

namespace qp_tool {

//! DESIGN.md keys: file, vertices (used by triangles, after repairs), faces (as stored in the file),
//! triangles (after triangulation and repairs), boundary_loops, genus (total), genus_per_component,
//! components, bbox_diagonal, repairs [strings]. Extras: format, file_vertices (as stored), edges,
//! bbox {min, max}, has_colors, has_uvs, has_texture, textures [{source, width, height}].
nlohmann::json input_block(const quadparam::LoadResult& loaded, const quadparam::TopologySummary& topology);

} // namespace qp_tool
