#pragma once
// report.json blocks beyond `input` (DESIGN.md "report.json keys"): domain, hierarchy, atlas.
#include "quadparam/domain/domain.h"
#include "quadparam/export/atlas.h"
#include "quadparam/export/bake.h"
#include "quadparam/hierarchy/fit_refinement.h"
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace qp_tool {

//! coarse_faces, quads, valence_histogram, irregular_vertices, regular_fraction, shape_number
//! {mean, max, histogram {bins, counts}}, plus the per-stage figures of the construction.
nlohmann::json domain_block(const quadparam::Domain& domain);
//! levels, faces_per_level, hausdorff, mean_distance, rms, volume_ratio (null for open inputs),
//! flipped_faces; distances as fractions of the input's bounding-box diagonal.
//! self_intersections counts every self-intersecting face of the finest level,
//! self_intersections_inherited those of them where the input crosses itself (measured when the
//! count is above its target; the target counts the others).
nlohmann::json hierarchy_block(const quadparam::Hierarchy& hierarchy, const quadparam::SurfaceDistance& distance,
                               const quadparam::SelfIntersections& self_intersections,
                               const quadparam::InheritedIntersections& inherited);
//! The fit's loop back to the domain: rounds run, the one kept, per round the regions split and the
//! headline figures (report.json domain.refinements).
nlohmann::json refinement_block(const quadparam::FittedHierarchy& fitted);

//! One entry per connected component of the mesh the domain was built on (topology's components,
//! in its order): triangles, share of the area, coarse faces and M_H0 quads, the worst quad's
//! shape number, and the finest level's faces, flipped faces and self-intersecting faces over it;
//! so a part that misses a target is named. Empty for a mesh of one component.
nlohmann::json components_block(const quadparam::TriangleMesh& mesh, const quadparam::MeshTopology& topology,
                                const quadparam::FittedHierarchy& fitted);
//! The targets and the ones missed (report.json quality {targets, missed [{figure, stage, value, target}]}).
nlohmann::json quality_block(const std::vector<quadparam::MissedTarget>& misses, const quadparam::FitTargets& targets);
//! One warning line for a missed target: file, figure, value, target, stage.
std::string missed_target_line(const std::string& file, const quadparam::MissedTarget& miss);
//! width, height, charts, utilization, missed_texels.
nlohmann::json atlas_block(const quadparam::AtlasLayout& layout, const quadparam::BakeResult& baked);

} // namespace qp_tool
