// §6: "a medium resolution for base mesh extraction (i.e., to recover coarse shape), and a full
// resolution for resampling". Decimation by OpenMesh's quadric decimater; mapping back by closest
// points (Embree, through SurfaceQuery).
#include "quadparam/domain/decimation.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>

namespace quadparam {

namespace {
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;
}

DecimationResult decimate_mesh(const TriangleMesh& mesh, const DecimationOptions& options) {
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
  for (const auto& e : options.locked_edges)
    for (int v : e)
      if (v >= 0 && v < static_cast<int>(vh.size())) om.status(vh[v]).set_locked(true);
  OpenMesh::Decimater::DecimaterT<OmMesh> dec(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle hq;
  dec.add(hq);
  dec.module(hq).unset_max_err();
  dec.initialize();
  dec.decimate_to_faces(0, static_cast<std::size_t>(std::max<long long>(options.target_faces, 4)));
  om.garbage_collection();
  DecimationResult out;
  std::vector<int> new_index(mesh.positions.size(), -1);
  for (const auto& v : om.vertices()) {
    const auto& p = om.point(v);
    new_index[om.property(origin, v)] = static_cast<int>(out.mesh.positions.size());
    out.mesh.positions.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto& f : om.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (const auto& v : om.fv_range(f)) tri[k++ < 3 ? k - 1 : 2] = v.idx();
    out.mesh.triangles.push_back(tri);
  }
  for (const auto& e : options.locked_edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= static_cast<int>(new_index.size()) || e[1] >= static_cast<int>(new_index.size()))
      continue;
    if (new_index[e[0]] >= 0 && new_index[e[1]] >= 0) out.locked_edges.push_back({new_index[e[0]], new_index[e[1]]});
  }
  return out;
}

void map_to_full_input(const TriangleMesh& full, const SurfaceQuery& full_surface, const TriangleMesh& decimated,
                       const SurfaceQuery& decimated_surface, CoarseMesh& coarse, std::vector<int>& triangle_region) {
  // decimated vertex -> nearest full vertex (through the closest full triangle)
  std::map<int, int> vmap;
  auto to_full = [&](int v) {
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
