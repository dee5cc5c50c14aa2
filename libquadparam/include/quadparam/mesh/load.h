#pragma once
//! \file load.h
//! \brief Reading a mesh file (OBJ, PLY, OFF, STL, glTF/GLB) with validation and repair.
//!
//! Untrusted input: every reader is bounded by the file's real size (a header that claims more
//! elements than the file can hold is rejected before anything is allocated for it).
//! \throw InputError for unreadable or invalid input (one line: file and problem).

#include "quadparam/mesh/triangle_mesh.h"

#include <string>
#include <vector>

namespace quadparam {

//! Options of load_mesh().
struct LoadOptions {
  //! Weld vertices closer than this fraction of the bounding-box diagonal.
  double weld_tolerance = 1e-7;
  //! Drop connected components with fewer triangles than this fraction of all triangles (and fewer
  //! than min_component_triangles), with a logged repair. 0 keeps every component.
  double tiny_component_fraction = 1e-4;
  int min_component_triangles = 4;
  //! Decode textures (OBJ map_Kd, glTF baseColorTexture). Off: UVs are kept, images are not read.
  bool load_textures = true;
  //! Files larger than this are rejected before reading (bytes).
  unsigned long long max_file_bytes = 4ULL << 30;
  //! Receives warnings; the library never prints.
  LogCallback log;
};

//! What the file held and what validation did to it.
struct LoadReport {
  std::string file;             //!< path as given
  std::string format;           //!< "obj", "ply", "off", "stl", "gltf", "glb"
  //! Every file read (the mesh, OBJ materials and textures, glTF buffers and images), sorted.
  std::vector<std::string> files_read;
  long long file_vertices = 0;  //!< vertices as stored in the file
  long long file_faces = 0;     //!< faces (polygons) as stored in the file
  long long file_triangles = 0; //!< triangles after triangulating the stored faces
  std::vector<std::string> repairs; //!< one line per repair, e.g. "dropped 12 degenerate triangles"
};

//! A loaded, validated mesh.
struct LoadResult {
  TriangleMesh mesh;
  LoadReport report;
};

//! Reads and validates a mesh file; the format is chosen by the extension (.obj, .ply, .off, .stl,
//! .gltf, .glb, case-insensitive). Polygons are triangulated as fans; the mesh then goes through
//! validate_mesh() (validate.h), whose repairs are listed in LoadReport::repairs after the reader's.
//! Textures are read only from the input's folder: glTF URIs that leave it (absolute, "..") are
//! rejected; OBJ/PLY texture names that leave it are looked up by their file name beside the input.
//! A missing or undecodable texture file is a logged repair (the mesh keeps its UVs).
//! \throw InputError when the file is missing, unreadable, malformed or invalid (one line:
//!        "<path>: <problem>"), including when memory runs out while reading it.
LoadResult load_mesh(const std::string& path, const LoadOptions& options = {});

} // namespace quadparam
