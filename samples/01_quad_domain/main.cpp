// Sample 01: the quad parameterization domain of a scan (Boier-Martin et al. 2004, §3-§4.1).
//
//   01_quad_domain MESH OUT_PREFIX
//
// Loads a mesh, builds the coarse polygon mesh M_B and the all-quad domain M_H0, prints their quality
// and writes OUT_PREFIX_coarse.obj and OUT_PREFIX_domain.obj.
#include "quadparam/domain/build_domain.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/write_mesh.h"
#include "quadparam/metrics/quad_quality.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MESH OUT_PREFIX\n", argv[0]);
    return 1;
  }
  using namespace quadparam;

  // 1. Read and validate the scan. Every reader is bounded by the file size; repairs are listed.
  LoadResult loaded;
  try {
    loaded = load_mesh(argv[1]);
  } catch (const InputError& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 2;
  }
  for (const auto& repair : loaded.report.repairs) std::printf("repair: %s\n", repair.c_str());

  // 2. Build the domain. The options struct holds one options struct per stage with the paper's
  //    defaults (§6); here we only ask for about 150 coarse faces, like the paper's bunny.
  DomainOptions options;
  options.target_patches = 150;
  const Domain domain = build_domain(loaded.mesh, options);

  // 3. Measure it: valence (regular = 4 inside, 2 on a boundary) and the shape number of each quad.
  const QuadQuality quality = measure_quad_quality(domain.base);
  std::printf("%d input triangles -> %d coarse faces -> %d quads, %.1f %% regular vertices, mean shape %.3f\n",
              static_cast<int>(loaded.mesh.n_triangles()), domain.coarse.n_faces(), domain.base.n_faces(),
              100.0 * quality.regular_fraction, quality.shape_mean);

  // 4. Write both meshes.
  const std::string prefix = argv[2];
  write_obj(prefix + "_coarse.obj", domain.coarse);
  write_obj(prefix + "_domain.obj", domain.base);
  return 0;
}
