#pragma once
//! \file hierarchy_io.h
//! \brief hierarchy.qph: the domain and the multiresolution details in one file, reloaded without
//! refitting (for baking, export and editing).
//!
//! Format, version 1. All integers little-endian; u32 = uint32, i32 = int32, f64 = IEEE-754 double.
//! \code
//! header   : char[4] magic "QPH1", u32 version (= 1), u32 flags (bit 0: a domain section follows,
//!            bit 1: a turned-faces section follows), u32 n_levels (1 .. 10)
//! mesh     : levels[0] (M_H0's control mesh after analysis), written as a "polymesh" block
//! details  : for k = 1 .. n_levels-1: u32 n (= vertex count of level k), then n x 3 f64
//!            (tangent, bitangent, normal components of details[k])
//! domain   : only if flags bit 0: polymesh coarse, polymesh base, intvec triangle_region,
//!            intvec triangle_base_face, intvec base_face_region, u32 n_curves and per curve
//!            i32 end0, i32 end1, u32 n_points, n_points x 3 f64; then 6 x i32 DomainStats
//!            (normal_regions, passed_shape_test (0/1), spatial_generators, cleanup_splits,
//!            collapsed_edges, triangles_after_quadrangulation)
//! turned   : only if flags bit 1: intvec of the finest level's faces started at their corner 1
//!            (Hierarchy::finest_fan_start), increasing
//! trailer  : u64 FNV-1a 64-bit hash of every preceding byte
//!
//! polymesh : u32 n_vertices, u32 n_faces, u32 n_face_vertices, u32 n_sharp_edges,
//!            u32 n_sharp_vertices; n_vertices x 3 f64 positions; n_faces x u32 face sizes;
//!            n_face_vertices x u32 vertex indices; n_sharp_edges x 2 u32; n_sharp_vertices x u32
//! intvec   : u32 n, n x i32
//! \endcode
//! Levels 1 .. n_levels-1 and the face maps are rebuilt on reading by subdivision and synthesis
//! (bit-identical to the levels build_hierarchy() returned). The reader is bounded: every count is
//! checked against the bytes left before anything is allocated, and against the sizes that the
//! subdivision implies.

#include "quadparam/domain/domain.h"
#include "quadparam/hierarchy/hierarchy.h"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace quadparam {

//! What a .qph file holds.
struct HierarchyFile {
  Hierarchy hierarchy;      //!< levels synthesized from levels[0] + details, face maps rebuilt
  bool has_domain = false;  //!< whether domain was stored
  Domain domain;            //!< the domain (empty unless has_domain)
};

//! Encodes a hierarchy (and optionally its domain) in the .qph format.
//! \param domain may be null (no domain section)
//! \param offset added to every stored position (levels[0], the domain's meshes and curve points;
//!        not the details, which live in local frames): a hierarchy computed relative to an origin
//!        is stored in the input frame, and the levels synthesized on reading are there too (to
//!        rounding: subdivision commutes with translation).
//! \throw std::invalid_argument if h has no levels or more than 10, or a count exceeds 2^32-1
std::vector<std::uint8_t> encode_hierarchy(const Hierarchy& h, const Domain* domain, const Vec3& offset = Vec3::Zero());

//! Decodes a .qph byte buffer. \param name used in error messages (file name)
//! \throw InputError ("name: problem") on a bad magic, version, hash, truncated data, a count that
//!        does not fit the remaining bytes or the subdivision, or an out-of-range index
HierarchyFile decode_hierarchy(std::span<const std::uint8_t> bytes, const std::string& name);

//! Writes encode_hierarchy(h, domain, offset) to path (through a temporary file renamed at the end).
//! \throw ProcessingError if the file cannot be written
void write_hierarchy(const std::filesystem::path& path, const Hierarchy& h, const Domain* domain,
                     const Vec3& offset = Vec3::Zero());

//! Reads a .qph file. \throw InputError if it cannot be read or is invalid (see decode_hierarchy)
HierarchyFile read_hierarchy(const std::filesystem::path& path);

} // namespace quadparam
