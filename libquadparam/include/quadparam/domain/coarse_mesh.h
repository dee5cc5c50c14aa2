#pragma once
//! \file coarse_mesh.h
//! \brief Coarse mesh extraction (§3.4, §5): the polygon mesh M_B with one face per region, corners
//! where >= 3 regions meet (empty space counts), edges along region borders, tagged constraints,
//! and the selective collapse of short, almost collinear edges.

#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/segment/partition.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Options of extract_coarse_mesh().
struct CoarseMeshOptions {
  //! An edge (x, y) is collapsed into y when at x it continues almost straight into another edge
  //! (x is an unneeded bend), it is shorter than collapse_ratio x the mean edge length of its two
  //! faces, and the collapse keeps every face at >= 3 corners and the mesh manifold; x must not be
  //! tagged (tagged vertices stay fixed, §5). "Almost straight": within collinear_angle_deg.
  double collapse_ratio = 0.35;
  double collinear_angle_deg = 40; //!< 0 = no collapses
  //! Nearly exact continuations (T-junctions on straight borders, which would leave a 180 degree
  //! corner in a face and a degenerate quad in M_H0) collapse up to this longer ratio.
  double straight_ratio = 0.75;
  double straight_angle_deg = 15;
  //! Collapses along a feature curve (a constraint edge with triangles on both sides, §5): an M_B
  //! corner inside a curve whose two curve edges continue each other within collinear_angle_deg
  //! moves into its neighbour on the curve when their edge is shorter than curve_collapse_ratio x
  //! the mean edge length of its two faces, which keep >= 4 corners; the curve stays where it is.
  //! Where a region border meets a curve from one side only, its corner there is a straight angle
  //! in the face across; two such T-junctions a short way apart on opposite sides merge into one
  //! corner of four faces. Measured at --feature-angle 40 (mean shape number of M_H0 / M_B corners
  //! with a face angle above 160 degrees / finest level's Hausdorff distance): fandisk 1.281 ->
  //! 1.199 / 85 -> 37 / 0.00081 -> 0.00068, anchor_cad 1.346 -> 1.227 / 118 -> 59 / 0.00053 ->
  //! 0.00059, springer_chess 1.194 -> 1.176 / 65 -> 52 / 0.00162 -> 0.00226; no flipped face.
  //! A ratio of 0.75 (as straight_ratio) or 0.35 (as collapse_ratio) gave anchor_cad 1.237 / 1.243.
  bool collapse_along_curves = true;
  double curve_collapse_ratio = 0.5; //!< see collapse_along_curves
  //! A corner joining two constraint edges becomes a sharp vertex when the curve turns by more
  //! than this (degrees); corners on 1 or >= 3 constraint edges always are.
  double sharp_turn_deg = 60;
  //! A collapse joins the two region borders at the removed corner into one edge; it is refused
  //! when a vertex of the joined border lies farther than this fraction of the new edge's length
  //! from it, and farther than two of the border's mean input edge lengths (a chain of collapses
  //! would otherwise let one coarse edge run far round a rim).
  double max_path_deviation = 0.25;
  //! A region border between two corners whose farthest vertex lies more than this fraction of
  //! its chord from the chord (and farther than two of its mean input edge lengths) gets a corner
  //! there: a face side bent that far (round a rounded corner of the surface) leaves M_H0 quads
  //! whose points project past the bend and fold. 0 = off.
  double max_arc_bend = 0.3;
  //! The same for a border along a feature curve (a constraint edge with triangles on both sides,
  //! §5), with this fraction and no allowance for jagged input edges: a feature curve's polyline is
  //! exact, and a CAD model's arcs have few long input edges (a quarter circle bows 0.21 of its
  //! chord). On anchor_cad (--feature-angle 40) an arc between two corners bowing 0.23 of its chord
  //! into its face, where M_H0's face and diagonal points fall onto the border's middle, made 18 of
  //! the finest level's 19 flipped faces. 0 = as max_arc_bend.
  double max_feature_bend = 0.2;
  //! A region border (not on an input boundary) whose every input edge has a dihedral angle of at
  //! least this many degrees lies on a crease of the input: after the collapses it becomes a
  //! constraint edge (§5), its corners tagged, kept infinitely sharp by the hierarchy and resampled
  //! from its input path, with no --feature-angle given. Such borders must close into loops or end
  //! on other constraint edges (open ends are peeled off: a crease that fades out in a smooth
  //! part is no line between a part's faces). The normal clustering puts the borders of a machined part's faces on its creases; a
  //! subdivision surface rounds such a border off by about a level edge (pipe's rims: the finest
  //! level cut 0.016 of the diagonal off them). No region is clipped, so a crease the clustering
  //! did not follow stays smooth. 0 = off.
  double crease_border_deg = 60;
  //! A constraint curve (--feature-angle, --features) that ends on a region border where only two
  //! regions meet loses its last stretch, from that end back to its previous corner where three or
  //! more regions meet or curves branch (§5); that stretch stays a plain region border. Otherwise
  //! the free end is an M_B corner with two faces, a straight angle in both, which the
  //! quadrangulation turns into quads that fold: springer_chess at --feature-angle 40 had 6
  //! flipped faces at its finest level, 4 of them at two such ends (2 with the rule). false = off.
  bool retract_dangling_curves = true;
};

//! The coarse mesh M_B and its embedding in the input.
struct CoarseMesh {
  //! M_B: face f = region f; vertex positions = input vertices; sharp_edges = edges along
  //! constraint curves (input boundaries included), sharp_vertices = constraint corners.
  PolyMesh mesh;
  std::vector<int> vertex_input;             //!< M_B vertex -> input vertex it sits on
  std::vector<std::array<int, 2>> edges;     //!< M_B edges (vertex pairs, path direction)
  //! per edge: input vertices from the input vertex of edges[e][0] to that of edges[e][1] (>= 2)
  std::vector<std::vector<int>> edge_paths;
  std::vector<std::uint8_t> edge_sharp;      //!< per edge: along a constraint curve
  std::vector<std::uint8_t> vertex_tagged;   //!< per vertex: on a constraint curve (stays fixed)
  int natural_corners = 0;   //!< corners where >= 3 regions meet or curves end
  int inserted_corners = 0;  //!< corners added so that every face is a valid polygon
  int collapsed_edges = 0;   //!< short collinear edges collapsed
  int crease_borders = 0;    //!< region borders on input creases made constraint edges
  int retracted_curve_edges = 0; //!< constraint edges dropped from curves ending between two regions
};

//! Builds M_B from a partition whose regions are all disks.
//! \param constrained empty or one flag per corner of the input (constraint edges)
//! \throw ProcessingError if a region is not a disk (run cleanup_regions() first)
CoarseMesh extract_coarse_mesh(const TriangleMesh& mesh, const MeshTopology& topology, const Partition& partition,
                               std::span<const std::uint8_t> constrained, const CoarseMeshOptions& options = {});

} // namespace quadparam
