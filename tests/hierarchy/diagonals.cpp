// The finest level as written (§6, hierarchy/diagonals.cpp): the last folds moved out and each quad
// started at the corner whose fan triangulation faces the input, as the flipped-face count (each
// fan triangle against the input triangle nearest its centroid) judges a level file.
#include "quadparam/domain/build_domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/metrics/surface_distance.h"

#include "test_common.h"
#include "level_checks.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace quadparam;

namespace {

// The finest level with its turned faces turned back (as subdivided).
PolyMesh as_subdivided(const Hierarchy& h) {
  PolyMesh m = h.finest();
  for (std::size_t f = 0; f < h.finest_fan_start.size(); ++f)
    if (h.finest_fan_start[f] == 1) {
      auto first = m.face_vertices.begin() + m.face_offsets[f];
      std::rotate(first, first + m.face_size(static_cast<int>(f)) - 1, first + m.face_size(static_cast<int>(f)));
    }
  return m;
}

} // namespace

TEST_CASE("the finest level as written: folds moved out, quads split along the diagonal facing the input",
          "[hierarchy][shared]") {
  for (const char* file : {"bunny_closed.obj", "bunny_original_holes.obj"}) {
    INFO(file);
    const TriangleMesh input = load_mesh(qptest::shared_data(file).string()).mesh;
    const SurfaceQuery query(input);
    const Domain domain = build_domain(input, query, DomainOptions{});
    // the fold repair and the diagonals alone: the finest level on the input (no centring,
    // offset_balance.cpp)
    HierarchyOptions on;
    on.finest_offset_passes = 0;
    HierarchyOptions off = on;
    off.finest_fold_passes = 0;
    off.finest_diagonals = false;
    HierarchyOptions turn_only = off;
    turn_only.finest_diagonals = true;
    std::vector<ResamplingLevelStats> st;
    const Hierarchy h_off = build_hierarchy(input, query, domain, off);
    const Hierarchy h_turn = build_hierarchy(input, query, domain, turn_only);
    const Hierarchy h_on = build_hierarchy(input, query, domain, on, &st);
    CHECK(h_off.finest_fan_start.empty());
    const int f_off = measure_surface_distance(input, query, h_off.finest()).flipped_faces;
    const int f_turn = measure_surface_distance(input, query, h_turn.finest()).flipped_faces;
    const SurfaceDistance d_on = measure_surface_distance(input, query, h_on.finest());
    const SurfaceDistance d_off = measure_surface_distance(input, query, h_off.finest());
    INFO("flipped faces: as subdivided " << f_off << ", turned " << f_turn << ", repaired and turned "
                                         << d_on.flipped_faces << " (" << st.back().folds_repaired
                                         << " vertices moved); Hausdorff " << d_off.hausdorff << " -> " << d_on.hausdorff);
    // measured: flipped faces as subdivided / turned / repaired and turned: bunny_closed 24 / 1 / 0,
    // bunny_original_holes 40 / 4 / 3
    REQUIRE(f_off > 0);
    CHECK(f_turn < f_off);
    CHECK(d_on.flipped_faces <= f_turn);
    CHECK(d_on.hausdorff < 1.05 * d_off.hausdorff);
    // turning changes the faces' first corners only: the same positions and, turned back, the
    // same faces as subdivided
    REQUIRE_FALSE(h_turn.finest_fan_start.empty());
    CHECK(h_turn.finest().positions == h_off.finest().positions);
    CHECK(as_subdivided(h_turn).face_vertices == h_off.finest().face_vertices);
    // every level as written (the finest turned) is a manifold with the input's genus: no
    // triangle twice, no edge of three
    qptest::check_levels_keep_topology(h_on, summarize_topology(input, build_topology(input)));
    // moved vertices stay on the input; deterministic
    long off_input = 0;
    for (const Vec3& p : h_on.finest().positions) off_input += query.closest_point_near(p).distance > 1e-8 * d_on.bbox_diagonal;
    CHECK(off_input == 0);
    const Hierarchy again = build_hierarchy(input, query, domain, on);
    CHECK(again.finest().positions == h_on.finest().positions);
    CHECK(again.finest().face_vertices == h_on.finest().face_vertices);
  }
}
