// Test domains (see test_domains.h).
#include "test_domains.h"

#include "quadparam/mesh/poly_mesh.h"

#include "internal/subdivision.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cmath>
#include <map>
#include <stdexcept>

using namespace quadparam;

namespace qptest {

Domain sphere_cube_domain(double radius) {
  Domain d;
  d.base.positions = {Vec3(-1, -1, -1), Vec3(1, -1, -1), Vec3(1, 1, -1), Vec3(-1, 1, -1),
                      Vec3(-1, -1, 1),  Vec3(1, -1, 1),  Vec3(1, 1, 1),  Vec3(-1, 1, 1)};
  for (Vec3& p : d.base.positions) p = radius * p.normalized();
  d.base.add_face({0, 3, 2, 1});
  d.base.add_face({4, 5, 6, 7});
  d.base.add_face({0, 1, 5, 4});
  d.base.add_face({1, 2, 6, 5});
  d.base.add_face({2, 3, 7, 6});
  d.base.add_face({3, 0, 4, 7});
  d.coarse = d.base;
  return d;
}

Domain cylinder_domain(int nq, int nu, double r, double h) {
  if (nu % nq != 0) throw std::invalid_argument("cylinder_domain: nu must be a multiple of nq");
  Domain d;
  PolyMesh& b = d.base;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < nq; ++i) {
      const double u = 2 * M_PI * i / nq;
      b.positions.emplace_back(r * std::cos(u), r * std::sin(u), j == 0 ? -h / 2 : h / 2);
    }
  auto id = [&](int i, int j) { return j * nq + (i % nq); };
  for (int i = 0; i < nq; ++i) b.add_face({id(i, 0), id(i + 1, 0), id(i + 1, 1), id(i, 1)});
  const int per = nu / nq;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < nq; ++i) {
      b.sharp_edges.push_back({id(i, j), id(i + 1, j)});
      ConstraintCurve c;
      c.ends = {id(i, j), id(i + 1, j)};
      for (int k = 0; k <= per; ++k) {
        const double u = 2 * M_PI * (i * per + k) / nu;
        c.points.emplace_back(r * std::cos(u), r * std::sin(u), j == 0 ? -h / 2 : h / 2);
      }
      d.base_curves.push_back(std::move(c));
    }
  d.coarse = d.base;
  return d;
}

namespace {

struct Traits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

} // namespace

Domain decimated_domain(const TriangleMesh& input, int target_vertices) {
  OMesh om;
  std::vector<OMesh::VertexHandle> vh(input.positions.size());
  for (std::size_t i = 0; i < input.positions.size(); ++i) {
    const Vec3& p = input.positions[i];
    vh[i] = om.add_vertex(OMesh::Point(p.x(), p.y(), p.z()));
  }
  for (const auto& t : input.triangles) om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
  OpenMesh::VPropHandleT<int> orig;
  om.add_property(orig);
  for (std::size_t i = 0; i < vh.size(); ++i) om.property(orig, vh[i]) = static_cast<int>(i);
  om.update_face_normals();
  {
    OpenMesh::Decimater::DecimaterT<OMesh> dec(om);
    OpenMesh::Decimater::ModQuadricT<OMesh>::Handle hq;
    OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle hn;
    dec.add(hq);
    dec.add(hn);
    dec.module(hn).set_max_normal_deviation(60.0);
    dec.initialize();
    dec.decimate_to(static_cast<std::size_t>(target_vertices));
  }
  om.garbage_collection();
  // Coarse triangle mesh with input vertex ids.
  PolyMesh tri;
  std::vector<int> coarse_to_input;
  for (auto v : om.vertices()) {
    const auto& p = om.point(v);
    tri.positions.emplace_back(p[0], p[1], p[2]);
    coarse_to_input.push_back(om.property(orig, v));
  }
  for (auto f : om.faces()) {
    std::vector<int> fv;
    for (auto v : om.fv_range(f)) fv.push_back(v.idx());
    tri.add_face(fv);
  }
  for (auto e : om.edges())
    if (om.is_boundary(e)) {
      const auto h = om.halfedge_handle(e, 0);
      tri.sharp_edges.push_back({om.from_vertex_handle(h).idx(), om.to_vertex_handle(h).idx()});
    }
  const internal::CatmullClarkStep step(tri);
  Domain d;
  d.coarse = tri;
  d.base = step.refined();
  // Input boundary successor along directed boundary edges (face on the left).
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : input.triangles)
    for (int k = 0; k < 3; ++k) directed[{t[k], t[(k + 1) % 3]}]++;
  std::vector<int> next(input.positions.size(), -1);
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) next[e.first] = e.second;
  // Base vertex children / edge children.
  const auto& origin = step.vertex_origin();
  std::vector<int> vchild(tri.n_vertices(), -1);
  std::map<std::pair<int, int>, int> echild;
  for (std::size_t v = 0; v < origin.size(); ++v) {
    if (origin[v][0] == 2) vchild[origin[v][1]] = static_cast<int>(v);
    if (origin[v][0] == 1) {
      const auto& ce = step.coarse_edges()[origin[v][1]];
      echild[std::minmax(ce[0], ce[1])] = static_cast<int>(v);
    }
  }
  for (int v = 0; v < tri.n_vertices(); ++v) d.base.positions[vchild[v]] = tri.positions[v];
  // Oriented coarse boundary edges: a -> b with the face on the left.
  for (int f = 0; f < tri.n_faces(); ++f) {
    const auto fv = tri.face(f);
    for (int k = 0; k < 3; ++k) {
      const int a = fv[k], b = fv[(k + 1) % 3];
      const int ia = coarse_to_input[a], ib = coarse_to_input[b];
      if (next[ia] < 0) continue;
      bool boundary = false;
      for (const auto& se : tri.sharp_edges) boundary |= (se[0] == a && se[1] == b) || (se[0] == b && se[1] == a);
      if (!boundary) continue;
      std::vector<Vec3> path{input.positions[ia]};
      int x = ia;
      for (std::size_t guard = 0; x != ib && guard < input.positions.size(); ++guard) {
        x = next[x];
        if (x < 0) break;
        path.push_back(input.positions[x]);
      }
      if (x != ib) throw std::runtime_error("decimated_domain: boundary path not found");
      // split at half the arc length
      std::vector<double> acc(path.size(), 0.0);
      for (std::size_t i = 1; i < path.size(); ++i) acc[i] = acc[i - 1] + (path[i] - path[i - 1]).norm();
      const double half = 0.5 * acc.back();
      std::size_t i = 1;
      while (i + 1 < path.size() && acc[i] < half) ++i;
      const double w = acc[i] > acc[i - 1] ? (half - acc[i - 1]) / (acc[i] - acc[i - 1]) : 0.0;
      const Vec3 mid = (1 - w) * path[i - 1] + w * path[i];
      const int m = echild.at(std::minmax(a, b));
      d.base.positions[m] = mid;
      ConstraintCurve c1, c2;
      c1.ends = {vchild[a], m};
      c1.points.assign(path.begin(), path.begin() + static_cast<long>(i));
      c1.points.push_back(mid);
      c2.ends = {m, vchild[b]};
      c2.points.push_back(mid);
      c2.points.insert(c2.points.end(), path.begin() + static_cast<long>(i), path.end());
      d.base_curves.push_back(std::move(c1));
      d.base_curves.push_back(std::move(c2));
    }
  }
  return d;
}

} // namespace qptest
