// Sample 01: the quad parameterization domain of a scan (Boier-Martin et al. 2004, §3-§4.1).
//
//   01_quad_domain MESH OUT_PREFIX
//
// Loads a mesh, builds the coarse polygon mesh M_B and the all-quad domain M_H0, prints their quality
// and writes OUT_PREFIX_coarse.obj and OUT_PREFIX_domain.obj. Exits 3 when the domain is not what
// §4.1 promises (CI runs the sample against the installed library: samples/run_samples.sh).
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

  // 5. Check the result: M_H0 is all quads (every coarse polygon split into quads, §4.1), it has
  //    more faces than M_B, its vertices lie on the scan's bounding box, and every quad has a finite
  //    shape number (1 for a square).
  const auto box = bounding_box(loaded.mesh.positions);
  const double slack = 1e-6 * (box[1] - box[0]).norm();
  bool inside = true;
  for (const Vec3& p : domain.base.positions)
    inside = inside && (p.array() >= box[0].array() - slack).all() && (p.array() <= box[1].array() + slack).all();
  const char* problem = nullptr;
  if (domain.coarse.n_faces() < 1) problem = "no coarse faces";
  else if (!domain.base.is_all_quads()) problem = "the domain is not all quads";
  else if (domain.base.n_faces() < domain.coarse.n_faces()) problem = "fewer quads than coarse faces";
  else if (!inside) problem = "a domain vertex lies outside the scan's bounding box";
  else if (!(quality.shape_mean >= 1.0 && quality.shape_max < 1e6)) problem = "a quad's shape number is not finite";
  if (problem) {
    std::fprintf(stderr, "check FAILED: %s\n", problem);
    return 3;
  }
  std::printf("check passed: %d coarse faces, %d quads, shape max %.3f\n", domain.coarse.n_faces(),
              domain.base.n_faces(), quality.shape_max);
  return 0;
}
