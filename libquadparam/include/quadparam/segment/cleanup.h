#pragma once
//! \file cleanup.h
//! \brief Cluster cleanup (§3.3): split regions until every region satisfies R1-R3, merge tiny
//! regions, and guarantee that the result can become a polygon mesh (every region a disk).

#include "quadparam/segment/normal_clustering.h"
#include "quadparam/segment/region_sampling.h"
#include "quadparam/segment/shape_test.h"
#include "quadparam/segment/spatial_clustering.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Options of cleanup_regions().
struct CleanupOptions {
  ShapeTestOptions shape;             //!< R1-R3 tolerances
  RegionSamplingOptions sampling;     //!< Alg. 2 for spatial splits (target_generators is ignored)
  SpatialClusteringOptions spatial;   //!< Alg. 1 on barycentres for spatial splits
  int normal_max_iterations = 50;     //!< Alg. 1 on normals for normal splits (§6)
  //! Rounds of test-and-split; after them failing R2/R3 regions are accepted as they are.
  int max_rounds = 8;
  //! Regions with fewer faces are merged into a compatible neighbour (merge_tiny_regions()) and
  //! are never split for R2/R3 unless they have twice as many. 0 = automatic: max(8, faces / 1000)
  //! (coarse meshes are not cut into single triangles).
  int min_region_faces = 0;
  //! Rounds of forced splitting of regions that are still not disks after max_rounds (R1 is
  //! required for a valid coarse mesh). Each round splits every such region into >= 2 pieces.
  int max_forced_rounds = 64;
  //! Regions smaller than twice min_region_faces whose (smoothed) normals reach beyond this angle
  //! from their mean are still split, down to a quarter of min_region_faces: they wrap round a
  //! tip, and their coarse face can face against the surface. 0 = off.
  double fold_angle_deg = 90;
  //! After the splits: neighbouring regions are merged where their union passes R1-R3 and no
  //! neighbour that passed starts failing (merge_passing_regions()), so no region is split further
  //! than the rules need.
  bool merge_passing = true;
  int target_regions = 0; //!< stop merging at this many regions (0 = while unions pass)
  int merge_rounds = 64;  //!< rounds of merge_passing_regions()
  //! a union with more corners (coarse polygon sides) than this is not merged: many-sided
  //! polygons give quads of poor shape (0 = no limit)
  int merge_max_corners = 8;
  //! While more than target_regions are left after that, a second round allows this many corners
  //! more (0 = none). gargoyle_vcolor: 309 -> 300 regions; Hausdorff distance of its finest level
  //! 0.00892 -> 0.00928, regular vertices 0.822 -> 0.817; no other scan of ../shared/data has more
  //! than 300 regions after the first round.
  int merge_extra_corners = 2;
  //! After the forced splits, regions with fewer than this fraction of min_region_faces merge into
  //! the neighbour they share the longest border with, whatever its normal, where the region they
  //! go into stays a disk. The forced splits can leave slivers of a few triangles: on
  //! bunny_original_holes a triangle face of M_B with sides a fifth of an input edge at a hole's
  //! rim crowded 137 finest-level vertices into 3e-4 and made 5 of its 9 flipped faces. Measured
  //! on the 17 scans of ../shared/data against 0: bunny_original_holes flipped faces 9 -> 4,
  //! self-intersecting faces 61 -> 29, max shape number 19.6 -> 3.7; bunny max shape 3.9 -> 2.7
  //! (self-intersecting faces 3 -> 9); gargoyle_vcolor Hausdorff distance 0.00408 -> 0.00297,
  //! flipped faces 1 -> 0, regular vertices 0.817 -> 0.828; the other 14 keep every figure (0.25
  //! changed the same three, gargoyle to 0.00428 with 4 flipped faces; 0.125 gave gargoyle
  //! 0.00347). Where merges would make a region fold (fold_angle_deg) when none of its parts did,
  //! the largest sliver going into it stays a region of its own and the others try again. 0 = off.
  double sliver_fraction = 0.5;
  //! With target_regions set: a region covering more than this many times the mean area of
  //! target_regions regions (input area / target_regions) is split by spatial clustering though it
  //! passes R1-R3, and the merges make none larger; 0 = off. The region sizes of Alg. 2 and of the
  //! merges count faces, so a part of the input made of few large triangles (springer_chess's base:
  //! rings of fan triangles 0.45 long, 20 times the area of the triangles elsewhere) stayed one
  //! region with M_H0 quads of up to 23 times the mean area, and the finest level cut the rings'
  //! creases (Hausdorff distance 0.00256). Measured on the 17 scans of ../shared/data against 0
  //! (convert, --feature-angle 40 on the CAD models): springer_chess Hausdorff distance 0.00256 ->
  //! 0.00162, RMS 0.000105 -> 0.000081, 260 -> 285 coarse faces, mean shape number 1.189 -> 1.194;
  //! avocado 0.00369 -> 0.00318; the other 15 are byte-identical. 5 to 12 gave springer the same or
  //! better; 4 gave it 6 flipped faces and 5 to 8 raised eight.obj's Hausdorff distance 0.00172 ->
  //! 0.00267 (one split more of its 56 regions); 15 left springer at 0.00194.
  double max_area_factor = 10;
  //! Local refinement (the fit's loop back to the domain, hierarchy/fit_refinement.h): empty, or
  //! one area limit per triangle (model units squared; 0 or less: none). A region over triangles
  //! with limits is split by spatial clustering until it covers no more than its smallest one (down
  //! to refine_min_faces triangles), pass or fail; no merge makes a union larger than the smallest
  //! limit of its triangles; such regions are not merged away as tiny while they keep
  //! refine_min_faces triangles.
  std::vector<double> area_limit;
  int refine_min_faces = 8; //!< see area_scale
};

//! Result of cleanup_regions().
struct CleanupResult {
  Partition partition;      //!< final regions: all disks (R1)
  int rounds = 0;           //!< test-and-split rounds run
  int normal_splits = 0;    //!< regions split by normal clustering (failed R3)
  int spatial_splits = 0;   //!< regions split by spatial clustering (failed R1 or R2)
  int merges = 0;           //!< tiny regions merged into a neighbour
  int forced_splits = 0;    //!< splits after max_rounds to reach R1
  int accepted_failing = 0; //!< regions accepted although they fail R2 or R3
  int passing_merges = 0;   //!< pairs merged by merge_passing_regions()
  int sliver_merges = 0;    //!< slivers merged after the forced splits (sliver_fraction)
  int area_splits = 0;      //!< passing regions split for their area (max_area_factor)
};

//! Cleanup of §3.3: a region failing R3 is split by normal clustering (Alg. 1 on its normals with
//! two generators, the most different normals); a region failing R1 or R2
//! is split by spatial clustering (Alg. 2 + Alg. 1 inside the region); repeat. Terminates: rounds
//! are bounded, tiny regions are merged or accepted, and the forced phase splits non-disks until
//! every region is a disk (a single triangle is one).
//! \param normals smoothed face normals (NormalClustering::normals), also used for R3
//! \param blocked empty or one flag per corner: constraint edges, never crossed by a region
//! \throw ProcessingError if regions are still not disks after the forced rounds
CleanupResult cleanup_regions(const TriangleMesh& mesh, const MeshTopology& topology, Partition partition,
                              std::span<const Vec3> normals, std::span<const std::uint8_t> blocked,
                              const CleanupOptions& options = {});

//! Merges pairs of neighbouring regions when their union passes R1-R3 (ShapeTest) with at most
//! max_corners corners (0: any) and every neighbour that passed still does; per round a set of
//! pairs none of whose regions is in or next to another pair, smallest unions first, tested
//! together on one partition; a pair that fails is not tried again while both regions are
//! unchanged; a pair whose union covers more than max_area (0: no limit) is not tried. Stops at
//! target_regions (0: none), when no pair merges, or after max_rounds.
//! Returns the number of merges.
//! area_limit: empty, or one limit per triangle (CleanupOptions::area_limit): a union covering more
//! than the smallest limit of its triangles is not tried either.
int merge_passing_regions(const TriangleMesh& mesh, const MeshTopology& topology, Partition& partition,
                          std::span<const Vec3> normals, std::span<const std::uint8_t> blocked,
                          const ShapeTestOptions& shape, int target_regions = 0, int max_rounds = 16,
                          int max_corners = 0, double max_area = 0, std::span<const double> area_limit = {});

//! Merges regions with fewer than min_faces triangles into the edge neighbour sharing the longest
//! border among those whose mean normal is within max_normal_angle_deg of the tiny region's (so a
//! merge never undoes a normal split), never across blocked edges. Regions flagged in keep (empty
//! or one flag per region) are not merged themselves, though others may merge into them. Returns
//! the number of merges.
int merge_tiny_regions(const MeshTopology& topology, Partition& partition, int min_faces,
                       std::span<const Vec3> normals, double max_normal_angle_deg,
                       std::span<const std::uint8_t> blocked = {}, std::span<const std::uint8_t> keep = {});

} // namespace quadparam
