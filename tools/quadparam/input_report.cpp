// The report's `input` block (DESIGN.md "report.json keys"), shared by `info --json` and report.json.
#include "input_report.h"

namespace qp_tool {

nlohmann::json input_block(const quadparam::LoadResult& loaded, const quadparam::TopologySummary& s) {
  const quadparam::TriangleMesh& m = loaded.mesh;
  const auto box = quadparam::bounding_box(m.positions);
  nlohmann::json j;
  // DESIGN.md keys.
  j["file"] = loaded.report.file;
  j["vertices"] = s.vertices;
  j["faces"] = loaded.report.file_faces;
  j["triangles"] = s.faces;
  j["boundary_loops"] = s.boundary_loops;
  j["genus"] = s.genus;
  j["genus_per_component"] = s.genus_per_component;
  j["components"] = s.components;
  j["bbox_diagonal"] = (box[1] - box[0]).norm();
  j["repairs"] = loaded.report.repairs;
  // Extras.
  j["format"] = loaded.report.format;
  j["file_vertices"] = loaded.report.file_vertices;
  j["edges"] = s.edges;
  j["bbox"] = {{"min", {box[0].x(), box[0].y(), box[0].z()}}, {"max", {box[1].x(), box[1].y(), box[1].z()}}};
  j["has_colors"] = m.has_colors();
  j["has_uvs"] = m.has_uvs();
  j["has_texture"] = m.has_texture();
  nlohmann::json textures = nlohmann::json::array();
  for (const quadparam::Image& t : m.textures)
    if (!t.empty()) textures.push_back({{"source", t.source}, {"width", t.width}, {"height", t.height}});
  j["textures"] = textures;
  return j;
}

} // namespace qp_tool
