// Midpoint refinement of coarse inputs before the domain (see refine.h): §6's two resolutions,
// the other way round.
#include "quadparam/mesh/refine.h"

#include "internal/edge_key.h"

#include <unordered_map>

namespace quadparam {

namespace {

using internal::edge_key;

// One step: every triangle into four. Midpoint vertices are numbered in triangle order.
void split_once(TriangleMesh& m, std::vector<std::array<int, 2>>& edges) {
  std::unordered_map<std::uint64_t, int> mid;
  mid.reserve(m.triangles.size() * 2);
  const bool colors = m.has_colors(), normals = m.has_normals();
  auto midpoint = [&](int a, int b) {
    const auto [it, inserted] = mid.try_emplace(edge_key(a, b), static_cast<int>(m.positions.size()));
    if (inserted) {
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      if (colors) m.colors.push_back(0.5f * (m.colors[a] + m.colors[b]));
      if (normals) {
        const Vec3f n = m.normals[a] + m.normals[b];
        m.normals.push_back(n.squaredNorm() > 1e-12f ? Vec3f(n.normalized()) : m.normals[a]);
      }
    }
    return it->second;
  };
  std::vector<std::array<int, 3>> tris;
  tris.reserve(m.triangles.size() * 4);
  std::vector<std::array<Vec2f, 3>> uvs;
  if (m.has_uvs()) uvs.reserve(m.triangles.size() * 4);
  std::vector<int> texture;
  if (!m.triangle_texture.empty()) texture.reserve(m.triangles.size() * 4);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto [a, b, c] = m.triangles[t];
    const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    tris.push_back({a, ab, ca});
    tris.push_back({ab, b, bc});
    tris.push_back({ca, bc, c});
    tris.push_back({ab, bc, ca});
    if (m.has_uvs()) {
      const auto& u = m.corner_uvs[t];
      const Vec2f uab = 0.5f * (u[0] + u[1]), ubc = 0.5f * (u[1] + u[2]), uca = 0.5f * (u[2] + u[0]);
      uvs.push_back({u[0], uab, uca});
      uvs.push_back({uab, u[1], ubc});
      uvs.push_back({uca, ubc, u[2]});
      uvs.push_back({uab, ubc, uca});
    }
    if (!m.triangle_texture.empty()) texture.insert(texture.end(), 4, m.triangle_texture[t]);
  }
  m.triangles = std::move(tris);
  if (m.has_uvs()) m.corner_uvs = std::move(uvs);
  if (!m.triangle_texture.empty()) m.triangle_texture = std::move(texture);
  std::vector<std::array<int, 2>> split;
  split.reserve(edges.size() * 2);
  for (const auto& e : edges) {
    const auto it = mid.find(edge_key(e[0], e[1]));
    if (it == mid.end() || e[0] == e[1]) {
      split.push_back(e);
      continue;
    }
    split.push_back({e[0], it->second});
    split.push_back({it->second, e[1]});
  }
  edges = std::move(split);
}

} // namespace

RefinedMesh refine_mesh(TriangleMesh mesh, const RefineOptions& options, std::span<const std::array<int, 2>> edges) {
  RefinedMesh out;
  out.mesh = std::move(mesh);
  out.edges.assign(edges.begin(), edges.end());
  if (out.mesh.triangles.empty()) return out;
  while (out.steps < options.max_steps && static_cast<long long>(out.mesh.triangles.size()) < options.min_triangles) {
    split_once(out.mesh, out.edges);
    ++out.steps;
  }
  return out;
}

} // namespace quadparam
