// quadparam info: what a mesh file holds (counts, topology, attributes, repairs), as text or as the
// report's `input` block in JSON. Errors: one line "Error: <file>: <problem>" on stderr, exit 2
// (unreadable or invalid input) or 3 (processing failure).
#include "commands.h"
#include "input_report.h"

#include "quadparam/mesh/load.h"
#include "quadparam/mesh/topology.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <new>
#include <string>

namespace qp_tool {

namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

void print_text(const nlohmann::json& j) {
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  std::printf("file:            %s\n", j["file"].get<std::string>().c_str());
  std::printf("format:          %s\n", j["format"].get<std::string>().c_str());
  std::printf("vertices:        %d (%lld in the file)\n", j["vertices"].get<int>(), j["file_vertices"].get<long long>());
  std::printf("faces:           %lld (as stored)\n", j["faces"].get<long long>());
  std::printf("triangles:       %d\n", j["triangles"].get<int>());
  std::printf("edges:           %lld\n", j["edges"].get<long long>());
  std::printf("components:      %d\n", j["components"].get<int>());
  std::printf("boundary loops:  %d\n", j["boundary_loops"].get<int>());
  std::string per;
  for (const auto& g : j["genus_per_component"]) per += (per.empty() ? "" : ", ") + std::to_string(g.get<int>());
  std::printf("genus:           %d (per component: %s)\n", j["genus"].get<int>(), per.c_str());
  const auto& mn = j["bbox"]["min"];
  const auto& mx = j["bbox"]["max"];
  std::printf("bounding box:    [%g, %g, %g] - [%g, %g, %g]\n", mn[0].get<double>(), mn[1].get<double>(), mn[2].get<double>(),
              mx[0].get<double>(), mx[1].get<double>(), mx[2].get<double>());
  std::printf("bbox diagonal:   %g\n", j["bbox_diagonal"].get<double>());
  std::printf("vertex colours:  %s\n", yes(j["has_colors"].get<bool>()));
  std::printf("texture coords:  %s\n", yes(j["has_uvs"].get<bool>()));
  std::printf("texture:         %s", yes(j["has_texture"].get<bool>()));
  for (const auto& t : j["textures"])
    std::printf(" [%s %dx%d]", t["source"].get<std::string>().c_str(), t["width"].get<int>(), t["height"].get<int>());
  std::printf("\n");
  if (j["repairs"].empty()) {
    std::printf("repairs:         none\n");
  } else {
    std::printf("repairs:\n");
    for (const auto& r : j["repairs"]) std::printf("  - %s\n", r.get<std::string>().c_str());
  }
}

} // namespace

int run_info(const InfoSettings& settings) {
  using namespace quadparam;
  try {
    LoadOptions options;
    options.load_textures = true; // report texture sizes; decoding also proves the texture is readable
    const LoadResult loaded = load_mesh(settings.mesh, options);
    const TopologySummary s = summarize_topology(loaded.mesh, build_topology(loaded.mesh));
    const nlohmann::json j = input_block(loaded, s);
    if (settings.json) std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    else print_text(j);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "Error: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "Error: %s: out of memory\n", one_line(settings.mesh).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s: %s\n", one_line(settings.mesh).c_str(), one_line(e.what()).c_str());
    return 3;
  }
}

} // namespace qp_tool
