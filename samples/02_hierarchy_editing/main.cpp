// Sample 02: a Catmull-Clark multiresolution hierarchy fitted to a scan, then edited (§4.2-§4.3).
//
//   02_hierarchy_editing MESH OUT_PREFIX
//
// Fits a 4-level hierarchy, measures it against the scan, then (a) removes the high-frequency
// details (seed Fig. 8d) and (b) pulls one coarse control point outward and re-synthesizes (seed
// Fig. 12). Writes OUT_PREFIX_fitted.obj, OUT_PREFIX_smooth.obj and OUT_PREFIX_edited.obj.
#include "quadparam/domain/build_domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/multires.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/write_mesh.h"
#include "quadparam/metrics/surface_distance.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MESH OUT_PREFIX\n", argv[0]);
    return 1;
  }
  using namespace quadparam;
  LoadResult loaded;
  try {
    loaded = load_mesh(argv[1]);
  } catch (const InputError& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 2;
  }
  const TriangleMesh& scan = loaded.mesh;

  // 1. Domain, then one ray-casting scene of the scan shared by resampling and the metrics.
  const Domain domain = build_domain(scan);
  const SurfaceQuery surface(scan);

  // 2. Alg. 3: subdivide / project / regularize level by level, then multiresolution analysis.
  HierarchyOptions options;
  options.levels = 4;
  const Hierarchy fitted = build_hierarchy(scan, surface, domain, options);

  // 3. How close is the finest level? Metro-style, as fractions of the bounding-box diagonal.
  const SurfaceDistance d = measure_surface_distance(scan, surface, fitted.finest());
  std::printf("levels: %d, finest faces: %d, Hausdorff %.5f, RMS %.6f\n", fitted.n_levels(), fitted.finest().n_faces(),
              d.hausdorff, d.rms);

  // 4. Editing (a): drop every detail above level 1; the rest is plain subdivision.
  Hierarchy smooth = fitted;
  filter_details(smooth, DetailFilter{1, 0.0});

  // 5. Editing (b): move one coarse control point along its offset from the centroid, re-synthesize;
  //    the details ride along in their local frames.
  Hierarchy edited = fitted;
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : edited.levels[0].positions) centroid += p;
  centroid /= static_cast<double>(edited.levels[0].n_vertices());
  const int vertex = 0;
  const Vec3 moved = edited.levels[0].positions[vertex] + 0.2 * (edited.levels[0].positions[vertex] - centroid);
  move_control_points(edited, 0, std::span<const int>(&vertex, 1), std::span<const Vec3>(&moved, 1));

  const std::string prefix = argv[2];
  write_obj(prefix + "_fitted.obj", fitted.finest());
  write_obj(prefix + "_smooth.obj", smooth.finest());
  write_obj(prefix + "_edited.obj", edited.finest());
  return 0;
}
