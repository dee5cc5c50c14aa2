// quadparam info: what a mesh file holds.
#include "commands.h"

#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace qp_tool {

int run_info(const InfoSettings& settings) {
  using namespace quadparam;
  LoadResult loaded;
  try {
    loaded = load_mesh(settings.mesh);
  } catch (const InputError& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 2;
  }
  const TriangleMesh& m = loaded.mesh;
  const TopologySummary s = summarize_topology(m, build_topology(m));
  nlohmann::json j;
  j["file"] = settings.mesh;
  j["vertices"] = s.vertices;
  j["faces"] = loaded.report.file_faces;
  j["triangles"] = s.faces;
  j["edges"] = s.edges;
  j["components"] = s.components;
  j["boundary_loops"] = s.boundary_loops;
  j["genus"] = s.genus;
  j["genus_per_component"] = s.genus_per_component;
  j["bbox_diagonal"] = bounding_box_diagonal(m.positions);
  j["repairs"] = loaded.report.repairs;
  std::printf("%s\n", j.dump(settings.json ? -1 : 2).c_str());
  return 0;
}

} // namespace qp_tool
