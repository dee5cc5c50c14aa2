// Constraint curves (§5 "Clustering"): input boundaries are always constraints ("for open meshes,
// boundaries are automatically detected and treated as constraints"); sharp edges by dihedral angle
// (automatic detection) and user feature edges are optional.
#include "quadparam/segment/constraints.h"

#include "internal/union_find.h"
#include "segment/region_analysis.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace quadparam {

namespace {

using internal::find_root;

// Connected sets of dihedral-angle edges (joined at shared vertices) with fewer than
// options.min_feature_edges edges and no vertex on an input boundary are no feature lines: their
// tags are removed again.
void drop_short_features(const TriangleMesh& mesh, const MeshTopology& topology, const ConstraintOptions& options,
                         Constraints& out) {
  const int n_corners = static_cast<int>(topology.opposite.size());
  const int nv = static_cast<int>(mesh.positions.size());
  std::vector<int> parent(nv);
  for (int v = 0; v < nv; ++v) parent[v] = v;
  std::vector<std::uint8_t> on_boundary(nv, 0);
  auto ends = [&](int c) { return std::array<int, 2>{mesh.triangles[c / 3][c % 3], mesh.triangles[c / 3][(c % 3 + 1) % 3]}; };
  std::vector<int> dihedral; // one corner per dihedral edge
  for (int c = 0; c < n_corners; ++c) {
    const int o = topology.opposite[c];
    if (o < 0) {
      for (int v : ends(c)) on_boundary[v] = 1;
    } else if (o > c && out.corner_constrained[c]) {
      dihedral.push_back(c);
      const auto [a, b] = ends(c);
      internal::unite(parent, a, b);
    }
  }
  std::vector<int> edges(nv, 0);
  std::vector<std::uint8_t> anchored(nv, 0);
  for (int c : dihedral) ++edges[find_root(parent, ends(c)[0])];
  for (int v = 0; v < nv; ++v)
    if (on_boundary[v]) anchored[find_root(parent, v)] = 1;
  for (int c : dihedral) {
    const int r = find_root(parent, ends(c)[0]);
    if (anchored[r] || edges[r] >= options.min_feature_edges) continue;
    out.corner_constrained[c] = out.corner_constrained[topology.opposite[c]] = 0;
    --out.dihedral_edges;
    ++out.dropped_short_edges;
  }
}

} // namespace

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
    if (options.min_feature_edges > 1 && out.dihedral_edges > 0) drop_short_features(mesh, topology, options, out);
  }
  const int n_vert = static_cast<int>(mesh.positions.size());
  for (const auto& e : options.feature_edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= n_vert || e[1] >= n_vert || e[0] == e[1])
      throw InputError("feature edges", "vertex pair " + std::to_string(e[0]) + " " +
                                            std::to_string(e[1]) + " is not an edge of the mesh");
    const int found = internal::edge_corner(mesh, topology, e[0], e[1]);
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

MachinedEdges detect_machined_edges(const TriangleMesh& mesh, const MeshTopology& topology,
                                    const MachinedEdgeOptions& options) {
  MachinedEdges out;
  const int n_corners = static_cast<int>(topology.opposite.size());
  if (n_corners == 0) return out;
  const std::vector<Vec3> normals = face_normals(mesh);
  const double cos_flat = std::cos(options.flat_angle_deg * M_PI / 180.0);
  const double cos_sharp = std::cos(options.sharp_angle_deg * M_PI / 180.0);
  long long interior = 0, flat = 0, sharp = 0;
  for (int c = 0; c < n_corners; ++c) {
    const int o = topology.opposite[c];
    if (o < c) continue; // boundary, non-manifold, or counted from the other side
    ++interior;
    const double d = normals[c / 3].dot(normals[o / 3]);
    if (d >= cos_flat) ++flat;
    if (d < cos_sharp) ++sharp;
  }
  if (interior == 0) return out;
  out.flat_share = static_cast<double>(flat) / static_cast<double>(interior);
  out.sharp_share = static_cast<double>(sharp) / static_cast<double>(interior);
  // the feature lines that find_constraints() would keep at the sharp angle
  ConstraintOptions copt;
  copt.feature_angle_deg = options.sharp_angle_deg;
  copt.min_feature_edges = options.min_feature_edges;
  const Constraints lines = find_constraints(mesh, topology, copt);
  double length = 0;
  for (int c = 0; c < n_corners; ++c) {
    const int o = topology.opposite[c];
    if (o < c || !lines.corner_constrained[c]) continue;
    const auto& tri = mesh.triangles[c / 3];
    length += (mesh.positions[tri[(c % 3 + 1) % 3]] - mesh.positions[tri[c % 3]]).norm();
  }
  out.sharp_edges = lines.dihedral_edges;
  const double diagonal = bounding_box_diagonal(mesh.positions);
  out.sharp_length = diagonal > 0 ? length / diagonal : 0.0;
  out.machined = out.flat_share >= options.min_flat_share && out.sharp_length >= options.min_sharp_length;
  out.feature_angle_deg = out.machined ? options.sharp_angle_deg : 0.0;
  return out;
}

} // namespace quadparam
