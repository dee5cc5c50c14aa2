// Cluster cleanup, §3.3 (R1-R3 of §3, tested as in §6): R3 failures are split with normal-based
// clustering (Alg. 1 on normals), R1/R2 failures with spatial clustering (Alg. 2 samples + Alg. 1 on
// barycentres) inside the region; tiny regions are merged; a bounded forced phase reaches R1.
#include "quadparam/segment/cleanup.h"

#include "center_clustering.h"
#include "region_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string>

namespace quadparam {

namespace {

class Cleaner {
public:
  Cleaner(const TriangleMesh& mesh, const MeshTopology& topo, std::span<const Vec3> normals,
          std::span<const std::uint8_t> blocked, const CleanupOptions& opt)
      : mesh_(mesh), topo_(topo), normals_(normals), blocked_(blocked), opt_(opt), bary_(barycenters(mesh)) {}

  void build_lists(const Partition& p) {
    offsets_.assign(p.n_regions + 1, 0);
    faces_.resize(p.triangle_region.size());
    for (int r : p.triangle_region) ++offsets_[r + 1];
    std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
    std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
    for (int t = 0; t < static_cast<int>(faces_.size()); ++t) faces_[fill[p.triangle_region[t]]++] = t;
  }
  std::span<const int> faces_of(int r) const {
    return {faces_.data() + offsets_[r], static_cast<std::size_t>(offsets_[r + 1] - offsets_[r])};
  }

  // Writes new labels (starting at next) for the faces of r; returns the number of distinct labels.
  // Alg. 1 on the normals of the region with two generators: the normal farthest from the mean
  // and the normal farthest from that one (a binary split; repeated rounds split further).
  int split_normal(const Partition& p, int r, std::vector<int>& labels, int& next) {
    const auto f = faces_of(r);
    Vec3 mean = Vec3::Zero();
    for (int t : f) mean += normals_[t];
    mean = mean.norm() > 0 ? Vec3(mean.normalized()) : Vec3::UnitZ();
    int a = f[0];
    for (int t : f)
      if (normals_[t].dot(mean) < normals_[a].dot(mean)) a = t;
    int b = f[0];
    for (int t : f)
      if (normals_[t].dot(normals_[a]) < normals_[b].dot(normals_[a])) b = t;
    if (normals_[a].dot(normals_[b]) > 0.9999) return 1;
    internal::CenterClusteringOptions copt;
    copt.max_iterations = opt_.normal_max_iterations;
    const auto run = internal::cluster_centers(normals_, f, {normals_[a], normals_[b]}, copt);
    return apply(f, run.labels, labels, next);
  }
  int split_spatial(const Partition& p, int r, std::vector<int>& labels, int& next) {
    const auto f = faces_of(r);
    RegionSampling s = sample_faces(mesh_, topo_, p.triangle_region, r, f, opt_.sampling, 2);
    int distinct = 1;
    if (s.generators.size() >= 2) {
      const std::vector<int> lab = cluster_spatial_of(bary_, f, s.generators, opt_.spatial);
      distinct = apply(f, lab, labels, next);
    }
    if (distinct < 2) distinct = split_halves(f, labels, next);
    return distinct;
  }
  // Fallback: first and second half of a breadth-first order inside the region (always 2 pieces).
  int split_halves(std::span<const int> f, std::vector<int>& labels, int& next) {
    if (f.size() < 2) return 1;
    const int r = labels[f[0]];
    std::vector<int> order{f[0]};
    std::vector<std::uint8_t> seen_local;
    std::map<int, int> index;
    for (std::size_t k = 0; k < f.size(); ++k) index[f[k]] = static_cast<int>(k);
    seen_local.assign(f.size(), 0);
    seen_local[0] = 1;
    for (std::size_t k = 0; k < order.size(); ++k)
      for (int i = 0; i < 3; ++i) {
        const int o = topo_.opposite[3 * order[k] + i];
        if (o < 0) continue;
        auto it = index.find(o / 3);
        if (it == index.end() || seen_local[it->second]) continue;
        seen_local[it->second] = 1;
        order.push_back(o / 3);
      }
    for (std::size_t k = 0; k < f.size(); ++k)
      if (!seen_local[k]) order.push_back(f[k]);
    const int a = next++, b = next++;
    for (std::size_t k = 0; k < order.size(); ++k) labels[order[k]] = k < order.size() / 2 ? a : b;
    (void)r;
    return 2;
  }

  int apply(std::span<const int> f, const std::vector<int>& lab, std::vector<int>& labels, int& next) {
    std::map<int, int> remap;
    for (std::size_t k = 0; k < f.size(); ++k) {
      auto it = remap.find(lab[k]);
      if (it == remap.end()) it = remap.emplace(lab[k], next++).first;
      labels[f[k]] = it->second;
    }
    return static_cast<int>(remap.size());
  }

  const TriangleMesh& mesh_;
  const MeshTopology& topo_;
  std::span<const Vec3> normals_;
  std::span<const std::uint8_t> blocked_;
  const CleanupOptions& opt_;
  std::vector<Vec3> bary_;
  std::vector<int> offsets_, faces_;
};

// Per region: the widest angle (degrees) between a face's normal and the region's mean normal.
std::vector<double> widest_normal_angles(const Partition& p, std::span<const Vec3> normals) {
  std::vector<Vec3> mean(p.n_regions, Vec3::Zero());
  for (std::size_t t = 0; t < p.triangle_region.size(); ++t) mean[p.triangle_region[t]] += normals[t];
  for (Vec3& n : mean) n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  std::vector<double> min_cos(p.n_regions, 1.0);
  for (std::size_t t = 0; t < p.triangle_region.size(); ++t) {
    const int r = p.triangle_region[t];
    min_cos[r] = std::min(min_cos[r], std::clamp(mean[r].dot(normals[t]), -1.0, 1.0));
  }
  std::vector<double> out(p.n_regions);
  for (int r = 0; r < p.n_regions; ++r) out[r] = std::acos(min_cos[r]) * 180.0 / M_PI;
  return out;
}

// Per region: the smallest of max_area (when > 0) and the area limits of its triangles
// (CleanupOptions::area_limit); +inf where neither applies.
std::vector<double> region_area_limits(const Partition& p, double max_area, std::span<const double> area_limit) {
  const double none = std::numeric_limits<double>::infinity();
  std::vector<double> limit(p.n_regions, max_area > 0 ? max_area : none);
  if (area_limit.size() != p.triangle_region.size()) return limit;
  for (std::size_t t = 0; t < area_limit.size(); ++t)
    if (area_limit[t] > 0) limit[p.triangle_region[t]] = std::min(limit[p.triangle_region[t]], area_limit[t]);
  return limit;
}

// Per region: 1 where a triangle has an area limit (CleanupOptions::area_limit) and the region keeps
// at least min_faces triangles (such regions are not merged away as tiny); empty without limits.
std::vector<std::uint8_t> refined_regions(const Partition& p, std::span<const double> area_limit, int min_faces) {
  std::vector<std::uint8_t> keep;
  if (area_limit.size() != p.triangle_region.size()) return keep;
  keep.assign(p.n_regions, 0);
  const std::vector<int> sizes = region_sizes(p);
  for (std::size_t t = 0; t < area_limit.size(); ++t)
    if (area_limit[t] > 0 && sizes[p.triangle_region[t]] >= min_faces) keep[p.triangle_region[t]] = 1;
  return keep;
}

} // namespace

int merge_tiny_regions(const MeshTopology& topology, Partition& partition, int min_faces,
                       std::span<const Vec3> normals, double max_normal_angle_deg,
                       std::span<const std::uint8_t> blocked, std::span<const std::uint8_t> keep) {
  if (min_faces <= 1) return 0;
  const std::vector<int> sizes = region_sizes(partition);
  const int n_tri = static_cast<int>(partition.triangle_region.size());
  std::vector<Vec3> mean(partition.n_regions, Vec3::Zero());
  for (int t = 0; t < n_tri; ++t) mean[partition.triangle_region[t]] += normals[t];
  for (Vec3& n : mean) n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  const double cos_max = std::cos(max_normal_angle_deg * M_PI / 180.0);
  // Border lengths (in edges) between a tiny region and its neighbours.
  std::vector<std::map<int, int>> border(partition.n_regions);
  for (int c = 0; c < 3 * n_tri; ++c) {
    const int o = topology.opposite[c];
    if (o < 0 || (!blocked.empty() && blocked[c])) continue;
    const int a = partition.triangle_region[c / 3], b = partition.triangle_region[o / 3];
    if (a != b && sizes[a] < min_faces) ++border[a][b];
  }
  std::vector<int> target(partition.n_regions);
  std::iota(target.begin(), target.end(), 0);
  int merges = 0;
  // Smallest regions first (ties by index): each merges into its best neighbour.
  std::vector<int> order(partition.n_regions);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sizes[a] < sizes[b]; });
  for (int r : order) {
    if (sizes[r] >= min_faces || border[r].empty() || (!keep.empty() && keep[r])) continue;
    int best = -1, best_len = -1;
    for (const auto& [n, len] : border[r])
      if (mean[r].dot(mean[n]) >= cos_max && (len > best_len || (len == best_len && sizes[n] > sizes[best]))) {
        best = n;
        best_len = len;
      }
    auto find = [&](int x) {
      while (target[x] != x) x = target[x];
      return x;
    };
    if (best < 0) continue;
    const int a = find(r), b = find(best);
    if (best < 0 || a == b) continue;
    target[a] = b;
    ++merges;
  }
  if (merges == 0) return 0;
  std::vector<int> labels(n_tri);
  for (int t = 0; t < n_tri; ++t) {
    int x = partition.triangle_region[t];
    while (target[x] != x) x = target[x];
    labels[t] = x;
  }
  partition = connected_pieces(topology, labels, blocked);
  return merges;
}

int merge_passing_regions(const TriangleMesh& mesh, const MeshTopology& topology, Partition& partition,
                          std::span<const Vec3> normals, std::span<const std::uint8_t> blocked,
                          const ShapeTestOptions& shape, int target_regions, int max_rounds, int max_corners,
                          double max_area, std::span<const double> area_limit) {
  const int n_tri = static_cast<int>(partition.triangle_region.size());
  int merges = 0;
  // pairs found not to merge, by (first triangle, size) of both regions: unchanged regions give
  // the same answer in later rounds
  std::set<std::array<int, 4>> rejected;
  if (max_rounds <= 0 || (target_regions > 0 && partition.n_regions <= target_regions)) return 0;
  ShapeTest before = test_shapes(mesh, topology, partition, normals, blocked, shape); // current partition
  const bool limited = max_area > 0 || area_limit.size() == partition.triangle_region.size();
  const std::vector<double> tri_area = limited ? face_areas(mesh) : std::vector<double>{};
  for (int round = 0; round < max_rounds; ++round) {
    if (target_regions > 0 && partition.n_regions <= target_regions) break;
    const std::vector<int> sizes = region_sizes(partition);
    std::vector<double> area(limited ? partition.n_regions : 0, 0.0);
    for (std::size_t t = 0; t < tri_area.size(); ++t) area[partition.triangle_region[t]] += tri_area[t];
    const std::vector<double> limit = region_area_limits(partition, max_area, area_limit);
    // edge neighbours (not across blocked edges: constraint curves stay region borders)
    std::vector<std::vector<int>> nbr(partition.n_regions);
    for (int c = 0; c < 3 * n_tri; ++c) {
      const int o = topology.opposite[c];
      if (o < 0 || (!blocked.empty() && blocked[c])) continue;
      const int a = partition.triangle_region[c / 3], b = partition.triangle_region[o / 3];
      if (a != b) nbr[a].push_back(b);
    }
    for (auto& n : nbr) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    // candidate pairs of neighbours, smallest union first (ties: ids)
    std::vector<int> first(partition.n_regions, -1);
    for (int t = 0; t < n_tri; ++t)
      if (first[partition.triangle_region[t]] < 0) first[partition.triangle_region[t]] = t;
    auto pair_key = [&](int a, int b) { return std::array<int, 4>{first[a], sizes[a], first[b], sizes[b]}; };
    std::vector<std::array<int, 3>> cand;
    for (int a = 0; a < partition.n_regions; ++a)
      for (int b : nbr[a])
        if (a < b && !rejected.count(pair_key(a, b)) &&
            !(limited && area[a] + area[b] > std::min(limit[a], limit[b])))
          cand.push_back({sizes[a] + sizes[b], a, b});
    std::sort(cand.begin(), cand.end());
    // pairs of regions that are neither in nor next to another chosen pair (neighbours may be
    // shared: a neighbour that the merges together make fail rejects them all)
    std::vector<std::uint8_t> taken(partition.n_regions, 0), near(partition.n_regions, 0);
    std::vector<std::array<int, 2>> chosen;
    for (const auto& [size, a, b] : cand) {
      if (taken[a] || taken[b] || near[a] || near[b]) continue;
      chosen.push_back({a, b});
      for (int x : {a, b}) {
        taken[x] = 1;
        for (int n : nbr[x]) near[n] = 1;
      }
    }
    if (chosen.empty()) break;
    // a merge stays when the union passes and no neighbour that passed fails; checked on the
    // partition with every chosen merge, then again with the accepted ones only
    std::vector<std::uint8_t> accepted(chosen.size(), 1);
    for (int check = 0; check < 4; ++check) {
      std::vector<int> into(partition.n_regions);
      std::iota(into.begin(), into.end(), 0);
      for (std::size_t i = 0; i < chosen.size(); ++i)
        if (accepted[i]) into[chosen[i][1]] = chosen[i][0];
      // the union of two edge neighbours is connected: ids by first triangle, as connected_pieces
      Partition trial;
      trial.triangle_region.resize(n_tri);
      std::vector<int> id(partition.n_regions, -1);
      for (int t = 0; t < n_tri; ++t) {
        int& r = id[into[partition.triangle_region[t]]];
        if (r < 0) r = trial.n_regions++;
        trial.triangle_region[t] = r;
      }
      ShapeTest after = test_shapes(mesh, topology, trial, normals, blocked, shape);
      // region of trial holding old region r: that of its first triangle
      auto passes_now = [&](int r) { return after.regions[trial.triangle_region[first[r]]].passes(); };
      bool changed = false;
      for (std::size_t i = 0; i < chosen.size(); ++i) {
        if (!accepted[i]) continue;
        const auto [a, b] = chosen[i];
        const RegionShape& merged = after.regions[trial.triangle_region[first[a]]];
        bool ok = merged.passes() && (max_corners <= 0 || merged.corners <= max_corners);
        for (int x : {a, b})
          for (int n : nbr[x])
            if (n != a && n != b && before.regions[n].passes() && !passes_now(n)) ok = false;
        if (!ok) {
          accepted[i] = 0;
          rejected.insert(pair_key(a, b));
          changed = true;
        }
      }
      // not below the target: the smallest unions stay
      if (!changed && target_regions > 0) {
        int room = partition.n_regions - target_regions;
        for (std::size_t i = 0; i < chosen.size(); ++i)
          if (accepted[i] && room-- <= 0) {
            accepted[i] = 0;
            changed = true;
          }
      }
      if (!changed) {
        const int kept = static_cast<int>(std::count(accepted.begin(), accepted.end(), 1));
        merges += kept;
        if (kept > 0) {
          partition = trial;
          before = std::move(after);
        }
        break;
      }
      if (check == 3) return merges; // not settled: keep the partition as it was
    }
  }
  return merges;
}

CleanupResult cleanup_regions(const TriangleMesh& mesh, const MeshTopology& topology, Partition partition,
                              std::span<const Vec3> normals, std::span<const std::uint8_t> blocked,
                              const CleanupOptions& options) {
  CleanupResult out;
  const int n_tri = static_cast<int>(mesh.triangles.size());
  const int min_faces = options.min_region_faces > 0 ? options.min_region_faces : std::max(8, n_tri / 1000);
  Cleaner cleaner(mesh, topology, normals, blocked, options);
  const std::span<const Vec3> raw_normals = normals; // R3 on the smoothed normals (see ShapeTestOptions)
  const std::span<const double> area_limit = options.area_limit;
  out.merges += merge_tiny_regions(topology, partition, min_faces, normals, options.shape.cone_angle_deg, blocked,
                                   refined_regions(partition, area_limit, options.refine_min_faces));
  // the largest region area the splits leave and the merges make (options.max_area_factor)
  const std::vector<double> tri_area = face_areas(mesh);
  const double max_area = options.max_area_factor > 0 && options.target_regions > 0
                              ? options.max_area_factor * std::accumulate(tri_area.begin(), tri_area.end(), 0.0) /
                                    options.target_regions
                              : 0.0;
  for (int round = 0; round < options.max_rounds; ++round) {
    const ShapeTest test = test_shapes(mesh, topology, partition, raw_normals, blocked, options.shape);
    std::vector<double> area(partition.n_regions, 0.0);
    for (int t = 0; t < n_tri; ++t) area[partition.triangle_region[t]] += tri_area[t];
    const std::vector<double> limit = region_area_limits(partition, 0, area_limit); // local limits only
    cleaner.build_lists(partition);
    std::vector<int> labels = partition.triangle_region;
    int next = partition.n_regions;
    int splits = 0;
    for (int r = 0; r < partition.n_regions; ++r) {
      const RegionShape& s = test.regions[r];
      const int size = static_cast<int>(cleaner.faces_of(r).size());
      // a region over triangles the fit refines (area_limit) is split until it is below its
      // limit, pass or fail, down to refine_min_faces triangles
      if (area[r] > limit[r] && size >= 2 * options.refine_min_faces) {
        cleaner.split_spatial(partition, r, labels, next);
        ++out.area_splits;
        ++splits;
        continue;
      }
      // a region that passes but covers more than max_area (few large input triangles: its face
      // count gave it no spatial split) is split like one failing R2
      if (s.passes() && max_area > 0 && area[r] > max_area && size >= 2 * min_faces) {
        cleaner.split_spatial(partition, r, labels, next);
        ++out.area_splits;
        ++splits;
        continue;
      }
      if (s.passes()) continue;
      // Too small to split: accepted -- unless it folds (normals beyond 90 degrees of its mean: a
      // region wrapped round a tip, whose corner polygon can face against the surface and invert
      // every quad of it); those are split down to a quarter of the size.
      const bool folds = s.max_normal_angle_deg > options.fold_angle_deg && options.fold_angle_deg > 0;
      if (size < 2 * min_faces && s.disk && !(folds && size >= 2 * std::max(4, min_faces / 4))) continue;
      if (!s.height_field) {
        if (cleaner.split_normal(partition, r, labels, next) > 1) {
          ++out.normal_splits;
          ++splits;
          continue;
        }
      }
      if (size >= 2) {
        cleaner.split_spatial(partition, r, labels, next);
        ++out.spatial_splits;
        ++splits;
      }
    }
    out.rounds = round + 1;
    if (splits == 0) break;
    partition = connected_pieces(topology, labels, blocked);
    out.merges += merge_tiny_regions(topology, partition, min_faces, normals, options.shape.cone_angle_deg, blocked,
                                     refined_regions(partition, area_limit, options.refine_min_faces));
  }
  // Forced phase: R1 is required for the coarse mesh.
  for (int round = 0;; ++round) {
    const internal::RegionAnalysis a = internal::analyze_regions(mesh, topology, partition, blocked);
    std::vector<int> bad;
    for (int r = 0; r < partition.n_regions; ++r)
      if (!a.is_disk(r)) bad.push_back(r);
    if (bad.empty()) break;
    if (round >= options.max_forced_rounds)
      throw ProcessingError("domain: " + std::to_string(bad.size()) +
                            " regions are still not disks after the forced cleanup rounds");
    cleaner.build_lists(partition);
    std::vector<int> labels = partition.triangle_region;
    int next = partition.n_regions;
    for (int r : bad) {
      cleaner.split_spatial(partition, r, labels, next);
      ++out.forced_splits;
    }
    partition = connected_pieces(topology, labels, blocked);
  }
  // The forced splits can leave slivers of a few triangles (at a hole's rim, say), whose coarse
  // faces crowd every level's vertices into a point: they merge into their neighbour across the
  // longest border whatever its normal; those that went into a region that is then no disk stay,
  // and the rest merge again. A merge that makes a region fold (normals beyond fold_angle_deg of
  // its mean, see above) when none of its parts did would undo a fold split: the largest sliver
  // that went into it stays, and the rest merge again (keeping them all, as before, left a region
  // of 4 triangles on igea_large split once, 1.07M faces, and its M_B face a degenerate triangle:
  // M_H0's mean shape number 137.6, a quad of 250,021; now 1.123 and 1.72).
  if (options.sliver_fraction > 0) {
    const int sliver = std::max(2, static_cast<int>(options.sliver_fraction * min_faces));
    const std::vector<int> sizes = region_sizes(partition);
    const std::vector<double> widest = widest_normal_angles(partition, normals);
    std::vector<std::uint8_t> keep = refined_regions(partition, area_limit, options.refine_min_faces);
    keep.resize(partition.n_regions, 0);
    for (int pass = 0; pass < 24; ++pass) {
      Partition merged = partition;
      const int n = merge_tiny_regions(topology, merged, sliver, normals, 180.0, blocked, keep);
      if (n == 0) break;
      bool undo = false;
      if (options.fold_angle_deg > 0) {
        // widest angle of every merged region and of the widest part that went into it
        const std::vector<double> merged_widest = widest_normal_angles(merged, normals);
        std::vector<double> part_widest(merged.n_regions, 0.0);
        for (std::size_t t = 0; t < partition.triangle_region.size(); ++t) {
          const int m = merged.triangle_region[t];
          part_widest[m] = std::max(part_widest[m], widest[partition.triangle_region[t]]);
        }
        // per folding region, its largest sliver stays (the others may merge without it)
        std::vector<int> culprit(merged.n_regions, -1);
        for (std::size_t t = 0; t < partition.triangle_region.size(); ++t) {
          const int r = partition.triangle_region[t], m = merged.triangle_region[t];
          if (sizes[r] < sliver && !keep[r] && merged_widest[m] > options.fold_angle_deg &&
              part_widest[m] <= options.fold_angle_deg &&
              (culprit[m] < 0 || sizes[r] > sizes[culprit[m]] || (sizes[r] == sizes[culprit[m]] && r < culprit[m])))
            culprit[m] = r;
        }
        for (int r : culprit)
          if (r >= 0) {
            keep[r] = 1;
            undo = true;
          }
      }
      if (undo) continue;
      const internal::RegionAnalysis a = internal::analyze_regions(mesh, topology, merged, blocked);
      std::vector<std::uint8_t> not_disk(merged.n_regions, 0);
      bool disks = true;
      for (int r = 0; r < merged.n_regions; ++r)
        if (!a.is_disk(r)) not_disk[r] = 1, disks = false;
      if (disks) {
        partition = std::move(merged);
        out.sliver_merges = n;
        break;
      }
      // the slivers that went into a region that is no disk stay; the rest merge again
      bool kept = false;
      for (std::size_t t = 0; t < partition.triangle_region.size(); ++t) {
        const int r = partition.triangle_region[t];
        if (sizes[r] < sliver && !keep[r] && not_disk[merged.triangle_region[t]]) keep[r] = 1, kept = true;
      }
      if (!kept) break;
    }
  }
  if (options.merge_passing) {
    out.passing_merges = merge_passing_regions(mesh, topology, partition, raw_normals, blocked, options.shape,
                                               options.target_regions, options.merge_rounds,
                                               options.merge_max_corners, max_area, area_limit);
    // still above the requested count: unions of a few more corners may merge, down to it
    if (options.target_regions > 0 && partition.n_regions > options.target_regions && options.merge_max_corners > 0 &&
        options.merge_extra_corners > 0)
      out.passing_merges += merge_passing_regions(mesh, topology, partition, raw_normals, blocked, options.shape,
                                                  options.target_regions, options.merge_rounds,
                                                  options.merge_max_corners + options.merge_extra_corners, max_area,
                                                  area_limit);
  }
  const ShapeTest final_test = test_shapes(mesh, topology, partition, raw_normals, blocked, options.shape);
  out.accepted_failing = static_cast<int>(final_test.regions.size()) - final_test.passed;
  out.partition = std::move(partition);
  return out;
}

} // namespace quadparam
