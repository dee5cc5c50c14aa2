// libFuzzer target: the whole pipeline on tiny meshes, through the library functions `quadparam
// convert` calls, in its order: load + validate (as an OBJ written from the bytes) -> topology ->
// surface queries -> domain on the input and on its split copy (refine_mesh: every input here is
// a low-polygon one; split to 128 triangles, not the CLI's 4096, which keeps an execution far
// inside libFuzzer's timeout), the one build_domain_or_refined() keeps -> hierarchy
// (build_hierarchy) on its mesh, checking the invariants of every result (indices in range,
// finite positions, all-quad base, 4x faces per level).
//
// Byte layout (any bytes decode to some mesh, so the fuzzer spends its time on geometry and
// topology, not syntax): [0] vertex count 3..34, [1] scale exponent (1e-7 .. 1e7), [2] offset
// exponent (0 or 1e0 .. 1e6), then 3 bytes per vertex (signed grid coordinates), then 3 bytes per
// triangle (indices modulo the vertex count), at most 96 triangles; a last odd byte > 200 adds a
// duplicate of the first face flipped; the last byte also picks the seed (0..3).
// Bad input must end in InputError, a stage that cannot cope in ProcessingError; anything else
// (a crash, sanitizer report, other exception, hang) is a finding.
#include "fuzz_common.h"

#include "quadparam/domain/build_domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/mesh/refine.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/topology.h"

#include <tbb/global_control.h>

#include <cmath>
#include <sstream>
#include <utility>

namespace {

std::string decode_obj(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return {};
  const int nv = 3 + data[0] % 32;
  const double scale = std::pow(10.0, static_cast<int>(data[1] % 15) - 7);
  const double offset = data[2] % 8 == 0 ? 0.0 : std::pow(10.0, data[2] % 7);
  std::ostringstream obj;
  obj.precision(17);
  std::size_t p = 3;
  int written = 0;
  for (; written < nv && p + 3 <= size; ++written, p += 3)
    obj << "v " << offset + scale * static_cast<std::int8_t>(data[p]) << ' '
        << offset + scale * static_cast<std::int8_t>(data[p + 1]) << ' '
        << scale * static_cast<std::int8_t>(data[p + 2]) << '\n';
  if (written < 3) return obj.str();
  int faces = 0;
  std::string first;
  for (; faces < 96 && p + 3 <= size; ++faces, p += 3) {
    const int a = data[p] % written + 1, b = data[p + 1] % written + 1, c = data[p + 2] % written + 1;
    obj << "f " << a << ' ' << b << ' ' << c << '\n';
    if (faces == 0) first = "f " + std::to_string(c) + ' ' + std::to_string(b) + ' ' + std::to_string(a) + '\n';
  }
  if (p < size && data[p] > 200 && !first.empty()) obj << first;
  return obj.str();
}

//! Every index in range, every position finite.
void check_poly(const quadparam::PolyMesh& m, const char* what) {
  if (m.face_offsets.empty() || m.face_offsets.front() != 0 ||
      m.face_offsets.back() != static_cast<int>(m.face_vertices.size()))
    qpfuzz::finding(what, "face offsets");
  for (int f = 0; f < m.n_faces(); ++f)
    if (m.face_size(f) < 3) qpfuzz::finding(what, "face with fewer than 3 vertices");
  for (int v : m.face_vertices)
    if (v < 0 || v >= m.n_vertices()) qpfuzz::finding(what, "face vertex out of range");
  for (const auto& p : m.positions)
    if (!p.allFinite()) qpfuzz::finding(what, "non-finite position");
  for (const auto& e : m.sharp_edges)
    if (e[0] < 0 || e[1] < 0 || e[0] >= m.n_vertices() || e[1] >= m.n_vertices()) qpfuzz::finding(what, "sharp edge");
}

void check_domain(const quadparam::TriangleMesh& mesh, const quadparam::Domain& domain) {
  check_poly(domain.coarse, "domain.coarse");
  check_poly(domain.base, "domain.base");
  if (!domain.base.is_all_quads()) qpfuzz::finding("domain", "base domain is not all quads");
  if (domain.triangle_region.size() != mesh.triangles.size()) qpfuzz::finding("domain", "triangle_region size");
  if (domain.triangle_base_face.size() != mesh.triangles.size()) qpfuzz::finding("domain", "triangle_base_face size");
  for (int r : domain.triangle_region)
    if (r < 0 || r >= domain.coarse.n_faces()) qpfuzz::finding("domain", "triangle_region out of range");
  for (int f : domain.triangle_base_face)
    if (f < 0 || f >= domain.base.n_faces()) qpfuzz::finding("domain", "triangle_base_face out of range");
}

void run_pipeline(const std::string& path, std::uint64_t seed) {
  quadparam::LoadOptions lo;
  lo.load_textures = false;
  const quadparam::LoadResult loaded = quadparam::load_mesh(path, lo);
  qpfuzz::check_mesh(loaded.mesh);
  const quadparam::MeshTopology topo = quadparam::build_topology(loaded.mesh);
  const quadparam::TopologySummary summary = quadparam::summarize_topology(loaded.mesh, topo);
  if (summary.faces != static_cast<int>(loaded.mesh.triangles.size())) qpfuzz::finding("topology", "face count");
  if (loaded.mesh.triangles.empty()) return;
  quadparam::RefineOptions ropt;
  ropt.min_triangles = 128;
  quadparam::RefinedMesh refined = quadparam::refine_mesh(loaded.mesh, ropt);
  qpfuzz::check_mesh(refined.mesh);
  if (refined.mesh.triangles.size() != loaded.mesh.triangles.size() << (2 * refined.steps))
    qpfuzz::finding("refine", "triangle count");

  // Domain (§3-§4.1), as `quadparam convert` runs it with default options: on both meshes, the
  // one build_domain_or_refined() keeps.
  quadparam::DomainOptions dopt;
  dopt.seed = seed;
  const quadparam::SurfaceQuery own_surface(loaded.mesh);
  const quadparam::ChosenDomain chosen = quadparam::build_domain_or_refined(loaded.mesh, own_surface, std::move(refined), dopt);
  if (chosen.refined_used != chosen.refined_surface.has_value()) qpfuzz::finding("domain", "refined surface");
  const quadparam::TriangleMesh& mesh = chosen.refined_used ? chosen.refined.mesh : loaded.mesh;
  const quadparam::SurfaceQuery& surface = chosen.refined_used ? *chosen.refined_surface : own_surface;
  const quadparam::Domain& domain = chosen.domain;
  check_domain(mesh, domain);
  if (chosen.rejected) check_domain(chosen.refined_used ? loaded.mesh : chosen.refined.mesh, *chosen.rejected);

  // Hierarchy (§4.2-§4.3), three levels.
  quadparam::HierarchyOptions hopt;
  hopt.levels = 3;
  const quadparam::Hierarchy h = quadparam::build_hierarchy(mesh, surface, domain, hopt);
  if (h.n_levels() != hopt.levels) qpfuzz::finding("hierarchy", "level count");
  for (int k = 0; k < h.n_levels(); ++k) {
    check_poly(h.levels[k], "hierarchy level");
    if (k > 0 && h.levels[k].n_faces() != 4 * h.levels[k - 1].n_faces()) qpfuzz::finding("hierarchy", "refinement face count");
  }
}

} // namespace

// One thread: coverage (which libFuzzer steers by) then depends on the input, not on how TBB
// schedules the parallel loops, so a campaign with a fixed seed follows much the same inputs on
// every run (tools/run_fuzz.sh says what still differs).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string obj = decode_obj(data, size);
  const std::string path =
      qpfuzz::write_input(reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size(), "tiny.obj");
  try {
    run_pipeline(path, size > 0 ? data[size - 1] % 4 : 0);
  } catch (const quadparam::InputError&) {
  } catch (const quadparam::ProcessingError&) {
  } catch (const std::exception& e) {
    qpfuzz::finding("exception other than InputError / ProcessingError", e.what());
  }
  return 0;
}
