// glTF reader placeholder.
#include "raw_mesh.h"
namespace quadparam::detail {
RawMesh read_gltf(const FileData& file, const LoadOptions&, bool) { throw InputError(file.path, "glTF not yet supported"); }
}
