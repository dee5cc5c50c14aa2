// libFuzzer target: the whole pipeline on tiny meshes, through the library functions `quadparam
// convert` calls, in its order: load + validate (as an OBJ written from the bytes) -> topology ->
// surface queries -> the domain / hierarchy / export stages that are built into the library.
//
// Byte layout (any bytes decode to some mesh, so the fuzzer spends its time on geometry and
// topology, not syntax): [0] vertex count 3..34, [1] scale exponent (1e-7 .. 1e7), [2] offset
// exponent (0 or 1e0 .. 1e6), then 3 bytes per vertex (signed grid coordinates), then 3 bytes per
// triangle (indices modulo the vertex count), at most 96 triangles; a last odd byte > 200 adds a
// duplicate of the first face flipped.
// Bad input must end in InputError, a stage that cannot cope in ProcessingError; anything else
// (a crash, sanitizer report, other exception, hang) is a finding.
#include "fuzz_common.h"

#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/topology.h"

#include <cmath>
#include <sstream>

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

void run_pipeline(const std::string& path) {
  quadparam::LoadOptions lo;
  lo.load_textures = false;
  const quadparam::LoadResult loaded = quadparam::load_mesh(path, lo);
  const quadparam::TriangleMesh& mesh = loaded.mesh;
  qpfuzz::check_mesh(mesh);
  const quadparam::MeshTopology topo = quadparam::build_topology(mesh);
  const quadparam::TopologySummary summary = quadparam::summarize_topology(mesh, topo);
  if (summary.faces != static_cast<int>(mesh.triangles.size())) qpfuzz::finding("topology", "face count");
  if (mesh.triangles.empty()) return;
  const quadparam::SurfaceQuery surface(mesh);
  (void)surface;
  // The domain, hierarchy, bake and export stages are appended here as they land in the library.
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string obj = decode_obj(data, size);
  const std::string path =
      qpfuzz::write_input(reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size(), "tiny.obj");
  try {
    run_pipeline(path);
  } catch (const quadparam::InputError&) {
  } catch (const quadparam::ProcessingError&) {
  } catch (const std::exception& e) {
    qpfuzz::finding("exception other than InputError / ProcessingError", e.what());
  }
  return 0;
}
