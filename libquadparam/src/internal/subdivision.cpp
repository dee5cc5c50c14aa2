// OpenSubdiv adapter (Far::TopologyDescriptor + Far::StencilTableFactoryReal<double>), as in
// OpenSubdiv's far_tutorial_1_1 / far_tutorial_2_1. Implements §4.1's single Catmull-Clark step and
// §4.2's subdivideOnce. The step is stored as a double-precision sparse matrix (one stencil per
// refined vertex) so that apply() and its transpose are exact linear maps evaluated row by row
// (deterministic at any thread count).
#include "internal/subdivision.h"

#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <string>

namespace quadparam::internal {

namespace {

using namespace OpenSubdiv;

// Row-wise sparse product out[i] = sum_k w[k] * in[idx[k]] (per-row writes: deterministic).
std::vector<Vec3> sparse_apply(const std::vector<int>& offsets, const std::vector<int>& indices,
                               const std::vector<double>& weights, std::span<const Vec3> in) {
  const std::size_t rows = offsets.size() - 1;
  std::vector<Vec3> out(rows);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 2048), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      Vec3 s = Vec3::Zero();
      for (int k = offsets[i]; k < offsets[i + 1]; ++k) s += weights[k] * in[indices[k]];
      out[i] = s;
    }
  });
  return out;
}

} // namespace

struct CatmullClarkStep::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner; // the constructor's only: released once the step is built
  PolyMesh refined;
  std::vector<int> face_parent;
  std::vector<std::array<int, 2>> vertex_origin;
  std::vector<std::array<int, 2>> coarse_edges;
  Stencils stencils;
  Stencils transposed; // coarse vertex -> (refined vertex, weight), rows in ascending order
  int n_coarse = 0;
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
  // The step as a sparse matrix, double precision.
  {
    using StencilFactory = Far::StencilTableFactoryReal<double>;
    StencilFactory::Options so;
    so.interpolationMode = StencilFactory::INTERPOLATE_VERTEX;
    so.generateOffsets = true;
    so.generateControlVerts = false;
    so.generateIntermediateLevels = false;
    so.maxLevel = 1;
    std::unique_ptr<const Far::StencilTableReal<double>> table(StencilFactory::Create(*impl_->refiner, so));
    if (!table || table->GetNumStencils() != fine.GetNumVertices())
      throw ProcessingError("subdivision: OpenSubdiv could not build the refinement stencils");
    Stencils& s = impl_->stencils;
    const auto& sizes = table->GetSizes();
    s.offsets.assign(1, 0);
    s.offsets.reserve(sizes.size() + 1);
    for (int n : sizes) s.offsets.push_back(s.offsets.back() + n);
    s.indices.assign(table->GetControlIndices().begin(), table->GetControlIndices().end());
    s.weights.assign(table->GetWeights().begin(), table->GetWeights().end());
    impl_->n_coarse = coarse.n_vertices();
    Stencils& t = impl_->transposed;
    t.offsets.assign(impl_->n_coarse + 1, 0);
    for (int j : s.indices) ++t.offsets[j + 1];
    for (int j = 0; j < impl_->n_coarse; ++j) t.offsets[j + 1] += t.offsets[j];
    t.indices.resize(s.indices.size());
    t.weights.resize(s.weights.size());
    std::vector<int> fill(t.offsets.begin(), t.offsets.end() - 1);
    for (std::size_t i = 0; i + 1 < s.offsets.size(); ++i)
      for (int k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
        const int slot = fill[s.indices[k]]++;
        t.indices[slot] = static_cast<int>(i);
        t.weights[slot] = s.weights[k];
      }
  }
  impl_->refiner.reset(); // its topology of both levels is copied out above; the memory serves the next level
  out.positions = apply(coarse.positions);
}

CatmullClarkStep::~CatmullClarkStep() = default;
CatmullClarkStep::CatmullClarkStep(CatmullClarkStep&&) noexcept = default;
CatmullClarkStep& CatmullClarkStep::operator=(CatmullClarkStep&&) noexcept = default;

const PolyMesh& CatmullClarkStep::refined() const { return impl_->refined; }
const std::vector<int>& CatmullClarkStep::face_parent() const { return impl_->face_parent; }
const std::vector<std::array<int, 2>>& CatmullClarkStep::vertex_origin() const { return impl_->vertex_origin; }
const std::vector<std::array<int, 2>>& CatmullClarkStep::coarse_edges() const { return impl_->coarse_edges; }

const CatmullClarkStep::Stencils& CatmullClarkStep::stencils() const { return impl_->stencils; }

std::vector<Vec3> CatmullClarkStep::apply(std::span<const Vec3> coarse_positions) const {
  if (static_cast<int>(coarse_positions.size()) != impl_->n_coarse)
    throw std::invalid_argument("subdivision: position count does not match the control mesh");
  const Stencils& s = impl_->stencils;
  return sparse_apply(s.offsets, s.indices, s.weights, coarse_positions);
}

std::vector<Vec3> CatmullClarkStep::apply_transpose(std::span<const Vec3> fine_values) const {
  if (fine_values.size() + 1 != impl_->stencils.offsets.size())
    throw std::invalid_argument("subdivision: value count does not match the refined mesh");
  const Stencils& t = impl_->transposed;
  return sparse_apply(t.offsets, t.indices, t.weights, fine_values);
}

} // namespace quadparam::internal
