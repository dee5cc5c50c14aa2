#pragma once
//! \file quad_quality.h
//! \brief Quality of a quad mesh (§6, DESIGN.md "Metric definitions"): vertex valences and face
//! shape numbers, as in the histograms H_v and H_S of Table 1.

#include "quadparam/mesh/poly_mesh.h"

#include <map>
#include <vector>

namespace quadparam {

//! Options of measure_quad_quality(): fixed histogram bins of the shape number.
struct QuadQualityOptions {
  double shape_bin_start = 1.0;  //!< lower edge of the first bin (the minimum shape number is 1)
  double shape_bin_width = 0.1;  //!< width of each bin
  int shape_bins = 10;           //!< number of bins; the last one also holds everything above
};

//! Valence and shape-number figures of a polygon mesh (shape numbers of its quads only).
struct QuadQuality {
  int vertices = 0;            //!< vertices used by at least one face
  int faces = 0;               //!< all faces
  int quads = 0;               //!< faces with four corners
  //! valence (faces around a vertex) -> vertices
  std::map<int, int> valence_histogram;
  int irregular_vertices = 0;  //!< valence != 4 inside, != 2 on a boundary
  double regular_fraction = 0; //!< 1 - irregular / vertices (1 for an empty mesh)
  std::vector<double> shape_numbers; //!< per face: shape number (quads), 0 for other faces
  double shape_mean = 0;       //!< mean over quads
  double shape_max = 0;        //!< max over quads
  std::vector<double> shape_bin_edges; //!< shape_bins + 1 edges
  std::vector<int> shape_counts;       //!< quads per bin
};

//! Measures valences (regular = 4 inside, 2 on a boundary) and shape numbers: per quad the mean
//! over its corners of (|a|^2 + |b|^2) / (2 |a x b|), a and b the edges leaving the corner.
QuadQuality measure_quad_quality(const PolyMesh& mesh, const QuadQualityOptions& options = {});

} // namespace quadparam
