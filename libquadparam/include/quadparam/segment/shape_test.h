#pragma once
//! \file shape_test.h
//! \brief The shape test of §6: R1 (disk), R2 (convex coarse polygon close to the region boundary)
//! and R3 (height field: normal cone and flatness) for every region of a partition.

#include "quadparam/mesh/triangle_mesh.h"
#include "quadparam/segment/partition.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Options of test_shapes(). §6 fixes the flatness tolerance and leaves the others open.
struct ShapeTestOptions {
  //! R3: every (smoothed) face normal within this angle (degrees) of the region's average normal
  //! (up to cone_outlier_fraction of the area). 60 degrees: a clear margin below the height-field
  //! limit of 90 (orthographic texture cameras see every face at <= 60 degrees), above the ~35
  //! degree radius of the cells of the 26 cube directions, so regions from normal clustering pass,
  //! and tolerant of the small-scale normal noise of scans that 10 smoothing passes leave.
  double cone_angle_deg = 60;
  //! R3: region vertices within this fraction of the model's bounding-box diagonal of the plane
  //! perpendicular to the average normal through the region's bounding-box centre (§6: 5 %), the
  //! plane moved into the slab of the region's vertices along that normal where the centre lies
  //! outside it. (Unmoved, the wedges of a cone along the diagonal cube directions, whose box
  //! centre lies off the surface, failed while those along the axes passed: a 1024-triangle cone
  //! came apart into 448 coarse faces. Through the region's area-weighted centroid or the middle
  //! of its slab, the test passes thicker regions: eight.obj's mean shape number 1.282 -> 1.280
  //! or 1.198, but two flipped faces on pipe or on springer_chess.)
  double flatness = 0.05;
  //! R2: boundary curves within this many average edge lengths (of the region) of the coarse edges,
  //! measured in the plane perpendicular to the average normal (so jaggedness of face boundaries,
  //! one or two edge lengths on scans, is ignored, §6).
  double boundary_tolerance = 4.0;
  //! R2: ... but never less than this fraction of the coarse edge's length (a circular arc of
  //! 45 degrees bends by 0.10 of its chord, of 60 degrees by 0.13). 0 = edge lengths only.
  double boundary_chord_fraction = 0.1;
  //! R2: interior angles of the coarse polygon may exceed 180 degrees by this much (degrees).
  double convexity_slack_deg = 10;
  //! R3: area fraction of the region whose normals may lie outside the cone (scan noise).
  double cone_outlier_fraction = 0.02;
};

//! Verdict for one region.
struct RegionShape {
  bool disk = false;         //!< R1: one simple boundary loop, Euler characteristic 1
  int corners = 0;           //!< corners on its boundary (>= 3 regions meet, empty space counts)
  bool convex = false;       //!< R2: coarse polygon convex (needs >= 3 corners and R1)
  bool boundary_close = false; //!< R2: boundary curves within tolerance of the coarse edges
  bool height_field = false; //!< R3: normal cone and flatness
  double max_normal_angle_deg = 0; //!< R3 figure
  bool passes() const { return disk && convex && boundary_close && height_field; }
};

//! Result of test_shapes().
struct ShapeTest {
  std::vector<RegionShape> regions; //!< one per region
  int passed = 0;                   //!< regions passing R1-R3
  bool all_passed() const { return passed == static_cast<int>(regions.size()); }
};

//! Runs R1-R3 on every region.
//! \param normals per-triangle unit normals used for R3: the domain pipeline passes the smoothed
//!        normals of §3.1 (feature preserving), so scan noise does not fail the cone
//! \param constrained empty or one flag per corner: constraint curve ends count as corners
ShapeTest test_shapes(const TriangleMesh& mesh, const MeshTopology& topology, const Partition& partition,
                      std::span<const Vec3> normals, std::span<const std::uint8_t> constrained = {},
                      const ShapeTestOptions& options = {});

} // namespace quadparam
