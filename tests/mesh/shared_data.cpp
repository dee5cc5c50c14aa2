// Every model in ../shared/data loads with the counts of its README (an independent reference:
// the table below is copied from /work/shared/data/README.md, "Summary" and "Per-file details").
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"

#include "test_common.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace quadparam;

namespace {

struct Expected {
  const char* file;
  int vertices;          // V used by faces
  long long faces;       // F as stored
  int triangles;         // after triangulation
  long long edges;       // E
  int boundary_loops;
  int components;
  std::vector<int> genus; // per component
  bool colors, uvs, texture;
  int texture_size;      // width of the colour texture, 0 if none
};

const std::vector<Expected>& table() {
  static const std::vector<Expected> t = {
      {"bunny_closed.obj", 34835, 69666, 69666, 104499, 0, 1, {0}, false, false, false, 0},
      {"armadillo.obj", 43243, 86482, 86482, 129723, 0, 1, {0}, false, false, false, 0},
      {"spot_textured/spot.obj", 2930, 5856, 5856, 8784, 0, 1, {0}, false, true, true, 1024},
      {"fertility.obj", 4494, 9000, 9000, 13500, 0, 1, {4}, false, false, false, 0},
      {"rocker_arm.obj", 10044, 20088, 20088, 30132, 0, 1, {1}, false, false, false, 0},
      {"eight.obj", 315, 634, 634, 951, 0, 1, {2}, false, false, false, 0},
      {"pipe.obj", 160, 320, 320, 480, 0, 1, {1}, false, false, false, 0},
      {"bunny_original_holes.obj", 34834, 69451, 69451, 104288, 5, 1, {0}, false, false, false, 0},
      {"camelhead.obj", 11381, 22704, 22704, 34084, 1, 1, {0}, false, false, false, 0},
      {"mountain_terrain.obj", 25600, 50562, 50562, 76161, 1, 1, {0}, false, false, false, 0},
      {"fandisk.obj", 6475, 12946, 12946, 19419, 0, 1, {0}, false, false, false, 0},
      {"springer_chess.obj", 9686, 19368, 19368, 29052, 0, 1, {0}, false, false, false, 0},
      {"anchor_cad.obj", 3793, 7598, 7598, 11397, 0, 1, {4}, false, false, false, 0},
      {"igea_large.ply", 134345, 268686, 268686, 403029, 0, 1, {0}, false, false, false, 0},
      {"gargoyle_vcolor.ply", 25002, 50000, 50000, 75000, 0, 1, {0}, true, false, false, 0},
      {"avocado_gltf/Avocado.gltf", 363, 682, 682, 1042, 1, 2, {0, 0}, false, true, true, 2048},
      {"avocado.glb", 363, 682, 682, 1042, 1, 2, {0, 0}, false, true, true, 2048},
      {"ycb_banana/textured_simple_reoriented.obj", 7866, 15728, 15728, 23592, 0, 1, {0}, false, true, true, 4096},
      // 6 quads -> 12 triangles; with the triangulation's 6 diagonals E = 12 + 6.
      {"cube_quads.obj", 8, 6, 12, 18, 0, 1, {0}, false, false, false, 0},
      // 36 quads -> 72 triangles; E = 84 + 36 diagonals.
      {"tube_open.obj", 48, 36, 72, 120, 2, 1, {0}, false, false, false, 0},
  };
  return t;
}

} // namespace

TEST_CASE("every shared model loads with the README's counts", "[mesh][load][shared]") {
  for (const Expected& e : table()) {
    INFO(e.file);
    const std::string path = qptest::shared_data(e.file).string();
    LoadResult r;
    REQUIRE_NOTHROW(r = load_mesh(path));
    const TopologySummary s = summarize_topology(r.mesh, build_topology(r.mesh));
    CHECK(s.vertices == e.vertices);
    CHECK(r.report.file_faces == e.faces);
    CHECK(s.faces == e.triangles);
    CHECK(s.edges == e.edges);
    CHECK(s.boundary_loops == e.boundary_loops);
    CHECK(s.components == e.components);
    CHECK(s.genus_per_component == e.genus);
    CHECK(s.non_manifold_edges == 0);
    CHECK(s.non_manifold_vertices == 0);
    CHECK(r.mesh.has_colors() == e.colors);
    CHECK(r.mesh.has_uvs() == e.uvs);
    CHECK(r.mesh.has_texture() == e.texture);
    if (e.texture_size) {
      bool found = false;
      for (const Image& t : r.mesh.textures) found |= t.width == e.texture_size;
      CHECK(found);
    }
    // Only expected repairs: welding of seam/STL-style duplicates and dropping unreferenced vertices.
    for (const std::string& rep : r.report.repairs) {
      INFO(rep);
      CHECK((rep.find("welded") == 0 || rep.find("unreferenced") != std::string::npos));
    }
  }
}

TEST_CASE("quadparam info --json on a shared model has the input block's keys", "[mesh][info][shared]") {
  const std::string path = qptest::shared_data("cube_quads.obj").string();
  const auto r = qptest::run_command(std::string("\"").append(qptest::quadparam_exe().string()).append("\" info \"").append(path).append("\" --json"), 60);
  REQUIRE(r.exit_code == 0);
  for (const char* key : {"\"file\"", "\"vertices\":8", "\"faces\":6", "\"triangles\":12", "\"boundary_loops\":0", "\"genus\":0",
                          "\"genus_per_component\":[0]", "\"components\":1", "\"bbox_diagonal\"", "\"repairs\":[]", "\"edges\":18",
                          "\"bbox\"", "\"has_colors\":false", "\"has_uvs\":false", "\"has_texture\":false", "\"format\":\"obj\""}) {
    INFO(key);
    CHECK(r.out.find(key) != std::string::npos);
  }
  const auto t = qptest::run_command(std::string("\"").append(qptest::quadparam_exe().string()).append("\" info \"").append(
                                         qptest::shared_data("gargoyle_vcolor.ply").string()).append("\""),
                                     60);
  REQUIRE(t.exit_code == 0);
  CHECK(t.out.find("vertex colours:  yes") != std::string::npos);
  CHECK(t.out.find("triangles:       50000") != std::string::npos);
}
