// Constraint curves (§5 "Clustering"): input boundaries are always constraints ("for open meshes,
// boundaries are automatically detected and treated as constraints"); sharp edges by dihedral angle
// (automatic detection) and user feature edges are optional.
#include "quadparam/segment/constraints.h"

#include <cmath>
#include <string>

namespace quadparam {

Constraints find_constraints(const TriangleMesh& mesh, const MeshTopology& topology,
                             const ConstraintOptions& options) {
  const int n_corners = static_cast<int>(topology.opposite.size());
  Constraints out;
  out.corner_constrained.assign(n_corners, 0);
  for (int c = 0; c < n_corners; ++c)
    if (topology.opposite[c] < 0) {
      out.corner_constrained[c] = 1;
      ++out.boundary_edges;
    }
  if (options.feature_angle_deg > 0) {
    const std::vector<Vec3> normals = face_normals(mesh);
    const double cos_limit = std::cos(options.feature_angle_deg * M_PI / 180.0);
    for (int c = 0; c < n_corners; ++c) {
      const int o = topology.opposite[c];
      if (o < c) continue; // boundary or counted from the other side
      if (normals[c / 3].dot(normals[o / 3]) < cos_limit) {
        out.corner_constrained[c] = out.corner_constrained[o] = 1;
        ++out.dihedral_edges;
      }
    }
  }
  const int n_vert = static_cast<int>(mesh.positions.size());
  for (const auto& e : options.feature_edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= n_vert || e[1] >= n_vert || e[0] == e[1])
      throw InputError("feature edges", "vertex pair " + std::to_string(e[0]) + " " +
                                            std::to_string(e[1]) + " is not an edge of the mesh");
    int found = -1;
    for (int k = topology.vertex_offsets[e[0]]; k < topology.vertex_offsets[e[0] + 1] && found < 0; ++k) {
      const int c = topology.vertex_corners[k];
      const int t = c / 3, i = c % 3;
      if (mesh.triangles[t][(i + 1) % 3] == e[1]) found = c;             // edge e0 -> e1
      else if (mesh.triangles[t][(i + 2) % 3] == e[1]) found = 3 * t + (i + 2) % 3; // edge e1 -> e0
    }
    if (found < 0)
      throw InputError("feature edges", "vertex pair " + std::to_string(e[0]) + " " +
                                            std::to_string(e[1]) + " is not an edge of the mesh");
    const int o = topology.opposite[found];
    if (out.corner_constrained[found]) continue;
    out.corner_constrained[found] = 1;
    if (o >= 0) out.corner_constrained[o] = 1;
    ++out.explicit_edges;
  }
  return out;
}

} // namespace quadparam
