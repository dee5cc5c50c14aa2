// OpenSubdiv adapter (Far::TopologyDescriptor + Far::PrimvarRefiner), as in OpenSubdiv's
// far_tutorial_1_1. Implements §4.1's single Catmull-Clark step and §4.2's subdivideOnce.
#include "internal/subdivision.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <string>

namespace quadparam::internal {

namespace {

using namespace OpenSubdiv;

struct Point {
  Vec3 p = Vec3::Zero();
  void Clear(void* = nullptr) { p.setZero(); }
  void AddWithWeight(const Point& src, float w) { p += static_cast<double>(w) * src.p; }
};

} // namespace

struct CatmullClarkStep::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  PolyMesh refined;
  std::vector<int> face_parent;
  std::vector<std::array<int, 2>> vertex_origin;
  std::vector<std::array<int, 2>> coarse_edges;
};

CatmullClarkStep::CatmullClarkStep(const PolyMesh& coarse) : impl_(std::make_unique<Impl>()) {
  if (coarse.n_faces() <= 0) throw ProcessingError("subdivision: the control mesh has no faces");
  std::vector<int> verts_per_face(coarse.n_faces());
  for (int f = 0; f < coarse.n_faces(); ++f) verts_per_face[f] = coarse.face_size(f);
  std::vector<int> crease_pairs;
  std::vector<float> crease_weights;
  for (const auto& e : coarse.sharp_edges) {
    crease_pairs.push_back(e[0]);
    crease_pairs.push_back(e[1]);
    crease_weights.push_back(Sdc::Crease::SHARPNESS_INFINITE);
  }
  std::vector<float> corner_weights(coarse.sharp_vertices.size(), Sdc::Crease::SHARPNESS_INFINITE);

  Far::TopologyDescriptor desc;
  desc.numVertices = coarse.n_vertices();
  desc.numFaces = coarse.n_faces();
  desc.numVertsPerFace = verts_per_face.data();
  desc.vertIndicesPerFace = coarse.face_vertices.data();
  desc.numCreases = static_cast<int>(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = static_cast<int>(corner_weights.size());
  desc.cornerVertexIndices = coarse.sharp_vertices.data();
  desc.cornerWeights = corner_weights.data();

  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_ALL);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  Factory::Options opts(Sdc::SCHEME_CATMARK, sdc);
  opts.validateFullTopology = false;
  impl_->refiner.reset(Factory::Create(desc, opts));
  if (!impl_->refiner) throw ProcessingError("subdivision: OpenSubdiv rejected the control mesh topology");
  Far::TopologyRefiner::UniformOptions uniform(1);
  uniform.fullTopologyInLastLevel = true;
  impl_->refiner->RefineUniform(uniform);

  const Far::TopologyLevel& base = impl_->refiner->GetLevel(0);
  const Far::TopologyLevel& fine = impl_->refiner->GetLevel(1);
  impl_->coarse_edges.resize(base.GetNumEdges());
  for (int e = 0; e < base.GetNumEdges(); ++e) {
    const auto ev = base.GetEdgeVertices(e);
    impl_->coarse_edges[e] = {ev[0], ev[1]};
  }
  PolyMesh& out = impl_->refined;
  out.face_offsets.assign(1, 0);
  out.face_vertices.reserve(4 * fine.GetNumFaces());
  impl_->face_parent.resize(fine.GetNumFaces());
  for (int f = 0; f < fine.GetNumFaces(); ++f) {
    const auto fv = fine.GetFaceVertices(f);
    out.add_face(std::span<const int>(&fv[0], fv.size()));
    impl_->face_parent[f] = fine.GetFaceParentFace(f);
  }
  impl_->vertex_origin.assign(fine.GetNumVertices(), {-1, -1});
  for (int f = 0; f < base.GetNumFaces(); ++f) {
    const int c = base.GetFaceChildVertex(f);
    if (c >= 0) impl_->vertex_origin[c] = {0, f};
  }
  for (int e = 0; e < base.GetNumEdges(); ++e) {
    const int c = base.GetEdgeChildVertex(e);
    if (c >= 0) impl_->vertex_origin[c] = {1, e};
  }
  for (int v = 0; v < base.GetNumVertices(); ++v) {
    const int c = base.GetVertexChildVertex(v);
    if (c >= 0) impl_->vertex_origin[c] = {2, v};
  }
  for (int e = 0; e < fine.GetNumEdges(); ++e)
    if (Sdc::Crease::IsInfinite(fine.GetEdgeSharpness(e))) {
      const auto ev = fine.GetEdgeVertices(e);
      out.sharp_edges.push_back({ev[0], ev[1]});
    }
  for (int v : coarse.sharp_vertices) {
    const int c = base.GetVertexChildVertex(v);
    if (c >= 0) out.sharp_vertices.push_back(c);
  }
  out.positions = apply(coarse.positions);
}

CatmullClarkStep::~CatmullClarkStep() = default;
CatmullClarkStep::CatmullClarkStep(CatmullClarkStep&&) noexcept = default;
CatmullClarkStep& CatmullClarkStep::operator=(CatmullClarkStep&&) noexcept = default;

const PolyMesh& CatmullClarkStep::refined() const { return impl_->refined; }
const std::vector<int>& CatmullClarkStep::face_parent() const { return impl_->face_parent; }
const std::vector<std::array<int, 2>>& CatmullClarkStep::vertex_origin() const { return impl_->vertex_origin; }
const std::vector<std::array<int, 2>>& CatmullClarkStep::coarse_edges() const { return impl_->coarse_edges; }

std::vector<Vec3> CatmullClarkStep::apply(std::span<const Vec3> coarse_positions) const {
  const Far::TopologyRefiner& r = *impl_->refiner;
  if (static_cast<int>(coarse_positions.size()) != r.GetLevel(0).GetNumVertices())
    throw std::invalid_argument("subdivision: position count does not match the control mesh");
  std::vector<Point> src(coarse_positions.size()), dst(r.GetLevel(1).GetNumVertices());
  for (std::size_t i = 0; i < src.size(); ++i) src[i].p = coarse_positions[i];
  Point* s_ptr = src.data();
  Point* d_ptr = dst.data();
  Far::PrimvarRefiner(r).Interpolate(1, s_ptr, d_ptr);
  std::vector<Vec3> out(dst.size());
  for (std::size_t i = 0; i < dst.size(); ++i) out[i] = dst[i].p;
  return out;
}

} // namespace quadparam::internal
