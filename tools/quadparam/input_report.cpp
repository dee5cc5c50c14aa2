// The report's `input` block.
#include "input_report.h"

namespace qp_tool {

nlohmann::json input_block(const quadparam::LoadResult& loaded, const quadparam::TopologySummary& s) {
  nlohmann::json j;
  j["file"] = loaded.report.file;
  j["vertices"] = s.vertices;
  j["faces"] = loaded.report.file_faces;
  j["triangles"] = s.faces;
  j["boundary_loops"] = s.boundary_loops;
  j["genus"] = s.genus;
  j["genus_per_component"] = s.genus_per_component;
  j["components"] = s.components;
  j["bbox_diagonal"] = quadparam::bounding_box_diagonal(loaded.mesh.positions);
  j["repairs"] = loaded.report.repairs;
  return j;
}

} // namespace qp_tool
