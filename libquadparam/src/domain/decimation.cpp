// §6: "a medium resolution for base mesh extraction (i.e., to recover coarse shape), and a full
// resolution for resampling". Decimation by meshoptimizer's quadric simplifier (OpenMesh's decimater
// where meshoptimizer is absent or its copy changed the topology); mapping back by closest points
// (Embree, through SurfaceQuery).
#include "quadparam/domain/decimation.h"

#include "quadparam/mesh/topology.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#if QUADPARAM_HAS_MESHOPT
#include <meshoptimizer.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>

namespace quadparam {

namespace {
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

//! Vertices to keep in place: the locked edges' ends and, where asked, every vertex of a component
//! too small for the copy's ratio. Also the input's topology in the figures the copy must keep.
struct InputFacts {
  std::vector<std::uint8_t> locked;
  long long used_vertices = 0;
  long long edges = 0;
  long long boundary_edges = 0;
  int components = 0;
  long long euler() const { return used_vertices - edges; } // + faces by the caller
};

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

//! One pass over the triangles of a manifold, consistently oriented mesh: outgoing half-edges per
//! vertex (CSR), the boundary half-edges (no reverse), the components (union-find).
InputFacts input_facts(const TriangleMesh& mesh, const DecimationOptions& options) {
  const int nv = static_cast<int>(mesh.positions.size());
  const std::size_t nt = mesh.triangles.size();
  InputFacts f;
  f.locked.assign(nv, 0);
  std::vector<int> offset(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int v : t) ++offset[v + 1];
  for (int v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  std::vector<int> to(3 * nt);
  {
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) to[fill[t[k]]++] = t[(k + 1) % 3];
  }
  f.boundary_edges = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, nv), 0LL,
      [&](const tbb::blocked_range<int>& r, long long acc) {
        for (int a = r.begin(); a < r.end(); ++a)
          for (int i = offset[a]; i < offset[a + 1]; ++i) {
            const int b = to[i];
            const auto first = to.begin() + offset[b], last = to.begin() + offset[b + 1];
            if (std::find(first, last, a) == last) ++acc;
          }
        return acc;
      },
      [](long long x, long long y) { return x + y; });
  for (int v = 0; v < nv; ++v) f.used_vertices += offset[v + 1] > offset[v];
  f.edges = (3 * static_cast<long long>(nt) + f.boundary_edges) / 2;

  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : mesh.triangles) {
    const int a = find_root(parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const int b = find_root(parent, t[k]);
      if (a != b) parent[b] = a;
    }
  }
  std::vector<long long> component_faces(nv, 0);
  for (const auto& t : mesh.triangles) ++component_faces[find_root(parent, t[0])];
  for (int v = 0; v < nv; ++v) f.components += component_faces[v] > 0;
  const double ratio = nt > 0 ? static_cast<double>(options.target_faces) / static_cast<double>(nt) : 1.0;
  if (options.min_component_faces > 0 && ratio < 1)
    for (int v = 0; v < nv; ++v)
      if (offset[v + 1] > offset[v] &&
          static_cast<double>(component_faces[find_root(parent, v)]) * ratio < options.min_component_faces)
        f.locked[v] = 1;
  for (const auto& e : options.locked_edges)
    for (int v : e)
      if (v >= 0 && v < nv) f.locked[v] = 1;
  return f;
}

//! The copy keeps the input's components, boundary edges and Euler characteristic, every edge
//! between two faces and every vertex in one fan.
bool same_topology(const TriangleMesh& copy, const InputFacts& input, std::size_t input_faces) {
  if (copy.triangles.empty()) return false;
  const TopologySummary s = summarize_topology(copy, build_topology(copy));
  const long long chi = s.vertices - s.edges + s.faces;
  const long long input_chi = input.euler() + static_cast<long long>(input_faces);
  return s.non_manifold_edges == 0 && s.non_manifold_vertices == 0 && s.components == input.components &&
         s.boundary_edges == input.boundary_edges && chi == input_chi;
}

//! Removes the pockets a collapse pinched off: closed pieces joined to the rest only through a
//! non-manifold edge (meshoptimizer 0.18: armadillo split to 1.4M triangles and taken to 100,000
//! had 3), which count as components of their own. While the copy has more components than the
//! input, the smallest one on a non-manifold edge goes (a few triangles of the copy), unless it
//! holds a locked vertex.
//! \return the triangles kept, as indices of the input (for compact())
std::vector<unsigned> prune_pockets(const DecimationResult& copy, int input_components,
                                    const std::vector<std::uint8_t>& locked) {
  std::vector<unsigned> indices;
  indices.reserve(3 * copy.mesh.triangles.size());
  for (const auto& t : copy.mesh.triangles)
    for (int v : t) indices.push_back(static_cast<unsigned>(copy.vertex_input[v]));
  const MeshTopology topo = build_topology(copy.mesh);
  const int excess = topo.n_components - input_components;
  if (excess <= 0) return indices;
  std::vector<long long> size(topo.n_components, 0);
  std::vector<std::uint8_t> pinched(topo.n_components, 0), keep(topo.n_components, 0);
  for (std::size_t t = 0; t < copy.mesh.triangles.size(); ++t) {
    const int c = topo.triangle_component[t];
    ++size[c];
    for (int k = 0; k < 3; ++k) {
      pinched[c] |= topo.opposite[3 * t + k] == -2;
      keep[c] |= locked[copy.vertex_input[copy.mesh.triangles[t][k]]]; // a locked vertex stays
    }
  }
  std::vector<int> order;
  for (int c = 0; c < topo.n_components; ++c)
    if (pinched[c] && !keep[c]) order.push_back(c);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return size[a] != size[b] ? size[a] < size[b] : a < b; });
  std::vector<std::uint8_t> drop(topo.n_components, 0);
  for (int i = 0; i < excess && i < static_cast<int>(order.size()); ++i) drop[order[i]] = 1;
  std::size_t k = 0;
  for (std::size_t t = 0; t < copy.mesh.triangles.size(); ++t)
    if (!drop[topo.triangle_component[t]])
      for (int c = 0; c < 3; ++c) indices[k++] = indices[3 * t + c];
  indices.resize(k);
  return indices;
}

//! The copy's vertices (the input's, in input order) and triangles from an index list over the input.
void compact(const TriangleMesh& mesh, std::span<const unsigned> indices, DecimationResult& out) {
  std::vector<int> new_index(mesh.positions.size(), -1);
  out.mesh = TriangleMesh{};
  out.vertex_input.clear();
  for (unsigned v : indices) new_index[v] = -2; // used
  for (std::size_t v = 0; v < new_index.size(); ++v)
    if (new_index[v] == -2) {
      new_index[v] = static_cast<int>(out.vertex_input.size());
      out.vertex_input.push_back(static_cast<int>(v));
      out.mesh.positions.push_back(mesh.positions[v]);
    }
  out.mesh.triangles.reserve(indices.size() / 3);
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3)
    out.mesh.triangles.push_back({new_index[indices[i]], new_index[indices[i + 1]], new_index[indices[i + 2]]});
}

//! Removes pairs of triangles on the same three vertices (a fin: two faces back to back, which
//! meshoptimizer 0.18 leaves where a collapse closes a pocket; each of its edges then has four
//! faces). Removing both leaves the surface around them as it was.
void remove_fins(std::vector<unsigned>& indices) {
  const std::size_t nt = indices.size() / 3;
  std::vector<std::array<unsigned, 4>> keys(nt); // sorted corners, triangle
  for (std::size_t t = 0; t < nt; ++t) {
    std::array<unsigned, 3> c{indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    std::sort(c.begin(), c.end());
    keys[t] = {c[0], c[1], c[2], static_cast<unsigned>(t)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint8_t> drop(nt, 0);
  bool any = false;
  for (std::size_t i = 0; i + 1 < nt;) {
    std::size_t j = i + 1;
    while (j < nt && keys[j][0] == keys[i][0] && keys[j][1] == keys[i][1] && keys[j][2] == keys[i][2]) ++j;
    if (j - i == 2) {
      drop[keys[i][3]] = drop[keys[i + 1][3]] = 1;
      any = true;
    }
    i = j;
  }
  if (!any) return;
  std::size_t k = 0;
  for (std::size_t t = 0; t < nt; ++t)
    if (!drop[t])
      for (int c = 0; c < 3; ++c) indices[k++] = indices[3 * t + c];
  indices.resize(k);
}

#if QUADPARAM_HAS_MESHOPT
//! meshopt_simplify to about target triangles, borders and the locked vertices fixed. meshoptimizer
//! 0.18 has no per-vertex lock: a position shared by three or more vertices is a vertex it cannot
//! classify, which it never moves; each locked vertex gets two unreferenced copies.
std::vector<unsigned> simplify_meshopt(const TriangleMesh& mesh, const std::vector<std::uint8_t>& locked,
                                       long long target) {
  const std::size_t nv = mesh.positions.size();
  std::size_t n_locked = 0;
  for (std::uint8_t l : locked) n_locked += l;
  std::vector<float> positions(3 * (nv + 2 * n_locked));
  std::size_t extra = nv;
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = mesh.positions[v];
    const float x[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    std::copy(x, x + 3, positions.begin() + 3 * v);
    if (locked[v])
      for (int c = 0; c < 2; ++c) std::copy(x, x + 3, positions.begin() + 3 * extra++);
  }
  std::vector<unsigned> indices(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  std::vector<unsigned> out(indices.size());
  // target_error 1: the whole extent (relative), i.e. no error bound; the count decides
  const std::size_t n = meshopt_simplify(out.data(), indices.data(), indices.size(), positions.data(),
                                         nv + 2 * n_locked, 3 * sizeof(float), static_cast<std::size_t>(3 * target),
                                         1.0f, meshopt_SimplifyLockBorder, nullptr);
  out.resize(n);
  remove_fins(out);
  return out;
}
#endif

DecimationResult decimate_openmesh(const TriangleMesh& mesh, const DecimationOptions& options,
                                   const std::vector<std::uint8_t>& locked) {
  OmMesh om;
  om.request_vertex_status();
  om.request_edge_status();
  om.request_face_status();
  std::vector<OmMesh::VertexHandle> vh(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    vh[i] = om.add_vertex(OmMesh::Point(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  OpenMesh::VPropHandleT<int> origin;
  om.add_property(origin);
  for (std::size_t i = 0; i < vh.size(); ++i) om.property(origin, vh[i]) = static_cast<int>(i);
  int rejected = 0;
  for (const auto& t : mesh.triangles) {
    const auto f = om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    if (!f.is_valid()) ++rejected;
  }
  if (rejected > 0) throw ProcessingError("domain: decimation: " + std::to_string(rejected) + " triangles rejected (non-manifold)");
  for (std::size_t v = 0; v < vh.size(); ++v)
    if (locked[v]) om.status(vh[v]).set_locked(true);
  OpenMesh::Decimater::DecimaterT<OmMesh> dec(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle hq;
  dec.add(hq);
  dec.module(hq).unset_max_err();
  dec.initialize();
  dec.decimate_to_faces(0, static_cast<std::size_t>(std::max<long long>(options.target_faces, 4)));
  om.garbage_collection();
  // back to input indices, so that the copy is compacted as meshoptimizer's
  std::vector<unsigned> indices;
  indices.reserve(3 * om.n_faces());
  for (const auto& f : om.faces())
    for (const auto& v : om.fv_range(f)) indices.push_back(static_cast<unsigned>(om.property(origin, v)));
  DecimationResult out;
  compact(mesh, indices, out);
  out.method = DecimationMethod::openmesh;
  return out;
}

//! DecimationOptions::locked_edges in the copy's indices: false where one is no longer an edge of
//! it (a fin removed or a pocket pruned along it).
bool map_locked_edges(const TriangleMesh& mesh, const DecimationOptions& options, DecimationResult& out) {
  out.locked_edges.clear();
  std::vector<int> new_index(mesh.positions.size(), -1);
  for (std::size_t i = 0; i < out.vertex_input.size(); ++i) new_index[out.vertex_input[i]] = static_cast<int>(i);
  std::vector<std::array<int, 2>> copy_edges;
  for (const auto& t : out.mesh.triangles)
    for (int k = 0; k < 3; ++k) copy_edges.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  std::sort(copy_edges.begin(), copy_edges.end());
  bool all = true;
  for (const auto& e : options.locked_edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= static_cast<int>(new_index.size()) || e[1] >= static_cast<int>(new_index.size()))
      continue;
    const int a = new_index[e[0]], b = new_index[e[1]];
    if (a >= 0 && b >= 0 && std::binary_search(copy_edges.begin(), copy_edges.end(), std::array<int, 2>{std::min(a, b), std::max(a, b)}))
      out.locked_edges.push_back({a, b});
    else
      all = false;
  }
  return all;
}

DecimationResult decimate_copy(const TriangleMesh& mesh, const DecimationOptions& options) {
  const InputFacts facts = input_facts(mesh, options);
  const long long target = std::max<long long>(options.target_faces, 4);
  DecimationResult out;
  bool done = false;
#if QUADPARAM_HAS_MESHOPT
  if (options.method == DecimationMethod::meshopt) {
    // meshoptimizer 0.18 does not test the link condition: a collapse may join two sheets into a
    // non-manifold edge (a torus of 57,600 triangles taken to 20,000 had 2). Such a copy is
    // refused; the next attempt keeps twice the triangles (fewer, safer collapses), and OpenMesh's
    // decimater, which tests every collapse, takes that copy the rest of the way to the target.
    long long goal = target;
    for (int attempt = 1; attempt <= 4 && !done && goal < static_cast<long long>(mesh.triangles.size());
         ++attempt, goal *= 2) {
      const std::vector<unsigned> indices = simplify_meshopt(mesh, facts.locked, goal);
      compact(mesh, indices, out);
      out.attempts = attempt;
      done = same_topology(out.mesh, facts, mesh.triangles.size()) && map_locked_edges(mesh, options, out);
      if (!done) {
        compact(mesh, prune_pockets(out, facts.components, facts.locked), out);
        done = same_topology(out.mesh, facts, mesh.triangles.size()) && map_locked_edges(mesh, options, out);
      }
    }
    if (done && out.attempts > 1) {
      std::vector<std::uint8_t> locked(out.vertex_input.size());
      for (std::size_t v = 0; v < locked.size(); ++v) locked[v] = facts.locked[out.vertex_input[v]];
      DecimationOptions rest;
      rest.target_faces = target;
      const DecimationResult finished = decimate_openmesh(out.mesh, rest, locked);
      std::vector<int> vertex_input(finished.vertex_input.size());
      for (std::size_t v = 0; v < vertex_input.size(); ++v) vertex_input[v] = out.vertex_input[finished.vertex_input[v]];
      const int attempts = out.attempts;
      out = finished;
      out.vertex_input = std::move(vertex_input);
      out.attempts = attempts;
    }
  }
#endif
  if (!done) {
    const int attempts = out.attempts;
    out = decimate_openmesh(mesh, options, facts.locked);
    out.attempts = attempts;
  }
  return out;
}

} // namespace

DecimationResult decimate_mesh(const TriangleMesh& mesh, const DecimationOptions& options) {
  DecimationResult out = decimate_copy(mesh, options);
  map_locked_edges(mesh, options, out);
  return out;
}


void map_to_full_input(const TriangleMesh& full, const SurfaceQuery& full_surface, const TriangleMesh& decimated,
                       const SurfaceQuery& decimated_surface, CoarseMesh& coarse, std::vector<int>& triangle_region,
                       std::span<const int> vertex_input) {
  // decimated vertex -> the input vertex it is, or the nearest full vertex (through the closest
  // full triangle)
  std::map<int, int> vmap;
  auto to_full = [&](int v) {
    if (v >= 0 && static_cast<std::size_t>(v) < vertex_input.size()) return vertex_input[v];
    auto it = vmap.find(v);
    if (it != vmap.end()) return it->second;
    const Vec3& p = decimated.positions[v];
    const ClosestPoint cp = full_surface.closest_point_near(p);
    int best = 0;
    if (cp.found()) {
      double bd = 1e300;
      for (int k : full.triangles[cp.triangle]) {
        const double d = (full.positions[k] - p).squaredNorm();
        if (d < bd) {
          bd = d;
          best = k;
        }
      }
    }
    vmap.emplace(v, best);
    return best;
  };
  for (std::size_t i = 0; i < coarse.vertex_input.size(); ++i) {
    coarse.vertex_input[i] = to_full(coarse.vertex_input[i]);
    coarse.mesh.positions[i] = full.positions[coarse.vertex_input[i]];
  }
  for (auto& path : coarse.edge_paths) {
    for (int& v : path) v = to_full(v);
    path.erase(std::unique(path.begin(), path.end()), path.end());
    if (path.size() < 2) path.push_back(path.back());
  }
  std::vector<int> out(full.triangles.size(), 0);
  tbb::parallel_for(std::size_t(0), full.triangles.size(), [&](std::size_t t) {
    const auto& tri = full.triangles[t];
    const Vec3 c = (full.positions[tri[0]] + full.positions[tri[1]] + full.positions[tri[2]]) / 3.0;
    const ClosestPoint cp = decimated_surface.closest_point_near(c);
    out[t] = cp.found() ? triangle_region[cp.triangle] : 0;
  });
  triangle_region.swap(out);
}

} // namespace quadparam
