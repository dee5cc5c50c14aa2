// Sample 02: a Catmull-Clark multiresolution hierarchy fitted to a scan, then edited (§4.2-§4.3).
//
//   02_hierarchy_editing MESH OUT_PREFIX
//
// Fits a 4-level hierarchy, measures it against the scan, then (a) removes the high-frequency
// details (seed Fig. 8d) and (b) pulls one coarse control point outward and re-synthesizes (seed
// Fig. 12). Writes OUT_PREFIX_fitted.obj, OUT_PREFIX_smooth.obj and OUT_PREFIX_edited.obj. Exits 3
// when a result is out of its bounds (CI runs the sample against the installed library).
#include "quadparam/domain/build_domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/multires.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/write_mesh.h"
#include "quadparam/metrics/surface_distance.h"

#include <algorithm>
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

  // 6. Check the results, as fractions of the scan's bounding-box diagonal:
  //    - the fitted finest level lies close to the scan (Hausdorff below 5 %);
  //    - the smoothed level has the same connectivity, differs from the fitted one (the details
  //      were removed) but by less than 5 % anywhere (they are small corrections);
  //    - the edit moved the surface near the control point, by no more than the point itself moved,
  //      and left the far side of the model where it was.
  const double diagonal = bounding_box_diagonal(scan.positions);
  auto max_offset = [](const PolyMesh& a, const PolyMesh& b) {
    double m = 0;
    for (int v = 0; v < a.n_vertices(); ++v) m = std::max(m, (a.positions[v] - b.positions[v]).norm());
    return m;
  };
  const PolyMesh& f = fitted.finest();
  const char* problem = nullptr;
  double smooth_offset = 0, edit_offset = 0, far_offset = 0;
  const double control_move = (moved - fitted.levels[0].positions[vertex]).norm();
  if (!(d.hausdorff < 0.05)) problem = "the fitted surface is far from the scan";
  else if (smooth.finest().n_vertices() != f.n_vertices() || edited.finest().n_vertices() != f.n_vertices())
    problem = "an edited level lost its connectivity";
  else {
    smooth_offset = max_offset(smooth.finest(), f);
    edit_offset = max_offset(edited.finest(), f);
    // The fitted vertex farthest from the moved control point should not move.
    int far = 0;
    for (int v = 0; v < f.n_vertices(); ++v)
      if ((f.positions[v] - moved).norm() > (f.positions[far] - moved).norm()) far = v;
    far_offset = (edited.finest().positions[far] - f.positions[far]).norm();
    if (!(smooth_offset > 1e-7 * diagonal)) problem = "the smoothed level equals the fitted one";
    else if (!(smooth_offset < 0.05 * diagonal)) problem = "the smoothed level moved too far";
    else if (!(edit_offset > 1e-7 * diagonal)) problem = "the edit changed nothing";
    else if (!(edit_offset <= control_move * (1 + 1e-9))) problem = "the edit moved the surface more than the control point";
    else if (!(far_offset < 1e-9 * diagonal)) problem = "the edit moved the far side of the model";
  }
  if (problem) {
    std::fprintf(stderr, "check FAILED: %s (Hausdorff %.5f, smoothing moved %.5f, edit %.5f of %.5f, far side %.2e; "
                 "diagonal %.4f)\n", problem, d.hausdorff, smooth_offset, edit_offset, control_move, far_offset, diagonal);
    return 3;
  }
  std::printf("check passed: smoothing moved the finest level by up to %.3f %% of the diagonal, the edit by up to "
              "%.3f %% (the control point %.3f %%)\n", 100 * smooth_offset / diagonal, 100 * edit_offset / diagonal,
              100 * control_move / diagonal);
  return 0;
}
