#pragma once
//! \file normal_clustering.h
//! \brief Normal smoothing and normal-based clustering (Alg. 1 on face normals, §3.1, §6).

#include "quadparam/mesh/types.h"
#include "quadparam/segment/partition.h"

#include <cstdint>
#include <span>
#include <vector>

namespace quadparam {

//! Options of smooth_normals() and cluster_normals().
struct NormalClusteringOptions {
  //! Laplacian smoothing passes on the face-normal field before clustering (§6: 10; raise for noise).
  int smoothing_iterations = 10;
  //! Smoothing is feature preserving: a neighbour whose normal differs by more than this angle
  //! (degrees) is not averaged in (sharp edges of CAD parts and coarse meshes survive).
  double smoothing_max_angle_deg = 60;
  //! Alg. 1 stops when no face changes cluster or after this many passes (§6: 50).
  int max_iterations = 50;
  //! ... or when fewer than this fraction of the faces changed in a pass (border faces flipping
  //! between two clusters, §6).
  double min_change_fraction = 1e-2;
  //! Connected pieces smaller than this fraction of all faces (islands of scan noise) are merged
  //! into the neighbour with the longest common border whose mean normal is within
  //! merge_angle_deg; 0 = keep every piece.
  double min_region_fraction = 0.005;
  double merge_angle_deg = 60; //!< see min_region_fraction
};

//! Result of cluster_normals().
struct NormalClustering {
  Partition partition;            //!< connected pieces of the normal clusters = the regions P_N
  std::vector<Vec3> normals;      //!< smoothed unit face normals (zero for degenerate faces)
  std::vector<int> cluster;       //!< per triangle: normal cluster (0..25, one per cube direction)
  int iterations = 0;             //!< Alg. 1 passes run
};

//! Laplacian smoothing of the face-normal field: each pass replaces a normal by the normalized mean
//! of itself and its edge neighbours (never across blocked edges), in parallel and deterministic.
//! \param blocked empty or one flag per corner (constraint edges)
std::vector<Vec3> smooth_normals(const TriangleMesh& mesh, const MeshTopology& topology, int iterations,
                                 std::span<const std::uint8_t> blocked = {}, double max_angle_deg = 180);

//! Normal-based clustering (§3.1): Alg. 1 with d_f = smoothed normal, initial generators the 26
//! directions from the centre of a cube to its vertices, edge midpoints and face centres. Alg. 1 runs
//! in batch (Lloyd) form, parallel and deterministic (the online MacQueen update is sequential).
//! Connected pieces (not crossing blocked edges) become separate regions.
//! \param blocked empty or one flag per corner (constraint edges clip regions, §5)
NormalClustering cluster_normals(const TriangleMesh& mesh, const MeshTopology& topology,
                                 const NormalClusteringOptions& options = {},
                                 std::span<const std::uint8_t> blocked = {});

//! Alg. 1 on the normals of a subset of faces (the cleanup's normal split, §3.3).
//! \return per face of `faces`: its cluster (0..25)
std::vector<int> cluster_normals_of(std::span<const Vec3> normals, std::span<const int> faces,
                                    int max_iterations = 50);

} // namespace quadparam
