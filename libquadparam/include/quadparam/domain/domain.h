#pragma once
//! \file domain.h
//! \brief The quad parameterization domain (§3-§4.1): the coarse polygon mesh M_B, the all-quad base
//! domain M_H0, and the maps from input triangles to their faces.

#include "quadparam/mesh/poly_mesh.h"

#include <vector>

namespace quadparam {

//! Per-stage figures of the domain construction, for the report.
struct DomainStats {
  int normal_regions = 0;      //!< regions after normal clustering (§3.1)
  bool passed_shape_test = false; //!< every normal region passed R1-R3 (went straight to §3.4)
  int spatial_generators = 0;  //!< generators from region sampling (§3.2)
  int cleanup_splits = 0;      //!< regions split in cleanup (§3.3)
  int collapsed_edges = 0;     //!< short collinear edges collapsed (§3.4)
  int triangles_after_quadrangulation = 0; //!< triangles left by odd-sided faces (§4.1)
};

//! A constraint curve between two vertices of a PolyMesh, as a polyline on the input surface (§5).
struct ConstraintCurve {
  std::array<int, 2> ends{-1, -1}; //!< vertices of the PolyMesh it joins (a sharp edge)
  std::vector<Vec3> points;        //!< polyline from ends[0] to ends[1], input positions, >= 2 points
};

//! The domain. Input triangles are indexed as in the TriangleMesh it was built from.
struct Domain {
  PolyMesh coarse;                    //!< M_B: one face per region; sharp edges = constraint edges
  PolyMesh base;                      //!< M_H0: all quads, vertices on the input surface
  std::vector<int> triangle_region;   //!< input triangle -> face of coarse
  std::vector<int> triangle_base_face;//!< input triangle -> face of base
  std::vector<int> base_face_region;  //!< face of base -> face of coarse
  //! For every sharp edge of base: the input curve it follows, for arc-length resampling (§5).
  std::vector<ConstraintCurve> base_curves;
  DomainStats stats;
};

} // namespace quadparam
