// report.json blocks for the domain, the hierarchy and the atlas.
#include "report.h"

#include <cstdio>

#include "quadparam/metrics/quad_quality.h"

#include <cmath>

namespace qp_tool {

using nlohmann::json;

json domain_block(const quadparam::Domain& domain) {
  json j;
  j["coarse_faces"] = domain.coarse.n_faces();
  j["quads"] = domain.base.n_faces();
  const quadparam::QuadQuality q = quadparam::measure_quad_quality(domain.base);
  json valence = json::object();
  for (const auto& [v, count] : q.valence_histogram) valence[std::to_string(v)] = count;
  j["valence_histogram"] = valence;
  j["irregular_vertices"] = q.irregular_vertices;
  j["regular_fraction"] = q.regular_fraction;
  j["shape_number"] = {{"mean", q.shape_mean},
                       {"max", q.shape_max},
                       {"histogram", {{"bins", q.shape_bin_edges}, {"counts", q.shape_counts}}}};
  const auto& st = domain.stats;
  j["stages"] = {{"normal_regions", st.normal_regions},
                 {"passed_shape_test", st.passed_shape_test},
                 {"spatial_generators", st.spatial_generators},
                 {"cleanup_splits", st.cleanup_splits},
                 {"collapsed_edges", st.collapsed_edges},
                 {"crease_borders", st.crease_borders},
                 {"retracted_curve_edges", st.retracted_curve_edges},
                 {"triangles_after_quadrangulation", st.triangles_after_quadrangulation},
                 {"subdivided_chords", st.subdivided_chords},
                 {"removed_valence_two", st.removed_valence_two}};
  return j;
}

json hierarchy_block(const quadparam::Hierarchy& h, const quadparam::SurfaceDistance& d,
                     const quadparam::SelfIntersections& si, const quadparam::InheritedIntersections& inherited) {
  json j;
  j["levels"] = h.n_levels();
  json faces = json::array();
  for (const auto& level : h.levels) faces.push_back(level.n_faces());
  j["faces_per_level"] = faces;
  j["hausdorff"] = d.hausdorff;
  j["mean_distance"] = d.mean;
  j["rms"] = d.rms;
  j["volume_ratio"] = std::isfinite(d.volume_ratio) ? json(d.volume_ratio) : json(nullptr);
  j["flipped_faces"] = d.flipped_faces;
  j["self_intersections"] = si.faces; // faces of level{L-1} crossing a face they share no vertex with
  j["self_intersections_inherited"] = inherited.faces; // of them, where the input crosses itself
  j["input_to_finest"] = {{"max", d.input_to_mesh.max}, {"mean", d.input_to_mesh.mean}, {"rms", d.input_to_mesh.rms}};
  j["finest_to_input"] = {{"max", d.mesh_to_input.max}, {"mean", d.mesh_to_input.mean}, {"rms", d.mesh_to_input.rms}};
  return j;
}

json refinement_block(const quadparam::FittedHierarchy& fitted) {
  json rounds = json::array();
  for (const auto& r : fitted.rounds) {
    const auto& f = r.figures;
    rounds.push_back({{"regions_split", r.regions_split},
                      {"feature_angle_deg", r.feature_angle_deg},
                      {"coarse_faces", f.coarse_faces},
                      {"quads", f.quads},
                      {"hausdorff", f.hausdorff},
                      {"rms", f.rms},
                      {"flipped_faces", f.flipped_faces},
                      {"self_intersections", f.self_intersections},
                      {"self_intersections_inherited", f.self_intersections_inherited},
                      {"volume_ratio", std::isfinite(f.volume_ratio) ? json(f.volume_ratio) : json(nullptr)},
                      {"shape_max", f.shape_max},
                      {"shape_mean", f.shape_mean},
                      {"regular_fraction", f.regular_fraction},
                      {"targets_missed", r.missed},
                      {"missed", r.missed_figures}});
  }
  return {{"rounds", static_cast<int>(fitted.rounds.size()) - 1}, {"kept", fitted.kept}, {"per_round", rounds}};
}

json components_block(const quadparam::TriangleMesh& mesh, const quadparam::MeshTopology& topology,
                      const quadparam::FittedHierarchy& fitted) {
  const int n = topology.n_components;
  json out = json::array();
  const quadparam::Domain& d = fitted.domain;
  if (n <= 1 || d.triangle_region.size() != mesh.triangles.size() ||
      topology.triangle_component.size() != mesh.triangles.size())
    return out;
  struct Part {
    long long triangles = 0, finest = 0, flipped = 0, crossing = 0;
    double area = 0, shape_max = 0;
    int coarse = 0, quads = 0;
  };
  std::vector<Part> parts(n);
  const std::vector<double> areas = quadparam::face_areas(mesh);
  double total = 0;
  std::vector<int> region_part(d.coarse.n_faces(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int c = topology.triangle_component[t];
    ++parts[c].triangles;
    parts[c].area += areas[t];
    total += areas[t];
    const int r = d.triangle_region[t];
    if (r >= 0 && r < static_cast<int>(region_part.size()) && region_part[r] < 0) region_part[r] = c;
  }
  for (int r : region_part)
    if (r >= 0) ++parts[r].coarse;
  const quadparam::QuadQuality q = quadparam::measure_quad_quality(d.base);
  std::vector<int> base_part(d.base.n_faces(), -1);
  for (int b = 0; b < d.base.n_faces() && b < static_cast<int>(d.base_face_region.size()); ++b) {
    const int r = d.base_face_region[b];
    if (r < 0 || r >= static_cast<int>(region_part.size()) || region_part[r] < 0) continue;
    base_part[b] = region_part[r];
    ++parts[base_part[b]].quads;
    parts[base_part[b]].shape_max = std::max(parts[base_part[b]].shape_max, q.shape_numbers[b]);
  }
  const quadparam::Hierarchy& h = fitted.hierarchy;
  if (!h.face_base.empty() && h.n_levels() > 0) {
    const std::vector<int>& face_base = h.face_base.back();
    const int nf = h.finest().n_faces();
    for (int f = 0; f < nf && f < static_cast<int>(face_base.size()); ++f) {
      const int b = face_base[f];
      if (b < 0 || b >= static_cast<int>(base_part.size()) || base_part[b] < 0) continue;
      Part& p = parts[base_part[b]];
      ++p.finest;
      if (f < static_cast<int>(fitted.distance.flipped.size()) && fitted.distance.flipped[f]) ++p.flipped;
      if (f < static_cast<int>(fitted.self_intersections.intersecting.size()) && fitted.self_intersections.intersecting[f])
        ++p.crossing;
    }
  }
  for (int c = 0; c < n; ++c) {
    const Part& p = parts[c];
    out.push_back({{"component", c},
                   {"triangles", p.triangles},
                   {"area_fraction", total > 0 ? p.area / total : 0.0},
                   {"coarse_faces", p.coarse},
                   {"quads", p.quads},
                   {"shape_max", p.shape_max},
                   {"finest_faces", p.finest},
                   {"flipped_faces", p.flipped},
                   {"self_intersecting_faces", p.crossing}});
  }
  return out;
}

json quality_block(const std::vector<quadparam::MissedTarget>& misses, const quadparam::FitTargets& t) {
  json missed = json::array();
  for (const auto& m : misses)
    missed.push_back({{"figure", m.figure}, {"stage", m.stage}, {"value", m.value}, {"target", m.target}});
  return {{"targets",
           {{"hausdorff", t.hausdorff},
            {"hausdorff_under_" + std::to_string(t.low_poly_triangles) + "_triangles", t.hausdorff_low_poly},
            {"rms", t.rms},
            {"volume_ratio_deviation", t.volume},
            {"flipped_faces", 0},
            {"self_intersection_fraction", t.self_intersection_fraction},
            {"shape_max", t.shape_max},
            {"shape_mean", t.shape_mean},
            {"regular_fraction", t.regular_fraction}}},
          {"met", misses.empty()},
          {"missed", missed}};
}

std::string missed_target_line(const std::string& file, const quadparam::MissedTarget& m) {
  char buf[256];
  const bool at_least = m.figure == "regular_fraction";
  std::snprintf(buf, sizeof buf, "%s: quality target missed: %s %.6g (target %s %.6g; %s stage)", file.c_str(),
                m.figure.c_str(), m.value, at_least ? ">=" : "<=", m.target, m.stage.c_str());
  if (m.figure == "volume_ratio")
    std::snprintf(buf, sizeof buf, "%s: quality target missed: volume_ratio %.6g (target |1 - ratio| <= %.6g; %s stage)",
                  file.c_str(), m.value, m.target, m.stage.c_str());
  return buf;
}

json atlas_block(const quadparam::AtlasLayout& layout, const quadparam::BakeResult& baked) {
  json j;
  j["width"] = layout.width;
  j["height"] = layout.height;
  j["charts"] = layout.stats.charts;
  j["utilization"] = layout.stats.utilization;
  j["missed_texels"] = baked.stats.missed_texels;
  j["texel_density"] = layout.stats.texel_density;
  j["gutter"] = layout.gutter;
  // How the charts map the surface (atlas.h): orthographic with the parallelogram, the rectangle or
  // the projective (corner homography) basis, the patch grid for coverage, the patch grid because every view folds; and the charts with
  // more than 1 % of their input area facing away from their view (occluded texels).
  const quadparam::AtlasStats& st = layout.stats;
  j["chart_projections"] = {{"skewed", st.skewed_charts},
                            {"rectangle", st.rectangle_charts},
                            {"projective", st.projective_charts},
                            {"patch_grid", st.grid_charts},
                            {"folded_patch_grid", st.fallback_charts}};
  j["occluded_charts"] = st.occluded_charts;
  return j;
}

} // namespace qp_tool
