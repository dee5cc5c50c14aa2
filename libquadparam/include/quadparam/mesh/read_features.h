#pragma once
//! \file read_features.h
//! \brief Reader for user constraint edges (`--features FILE`, §5): one "i j" pair of 0-based vertex
//! indices of the input file as read (before welding) per line; '#' starts a comment; blank lines
//! are ignored. Untrusted input: bounded by the file size, every index checked.

#include "quadparam/mesh/triangle_mesh.h"

#include <array>
#include <string>
#include <vector>

namespace quadparam {

//! Constraint edges mapped onto a loaded mesh.
struct FeatureEdges {
  std::vector<std::array<int, 2>> edges; //!< mesh vertex pairs (each an edge of the mesh), sorted, unique
  int dropped = 0;                        //!< pairs whose vertices were merged or removed by repairs
};

//! Reads a feature-edge file and maps it onto mesh (through mesh.file_vertex_to_vertex).
//! \throw InputError when the file is unreadable, a line is malformed, an index is out of range
//! or a pair is not an edge of the mesh.
FeatureEdges read_feature_edges(const std::string& path, const TriangleMesh& mesh);

} // namespace quadparam
