// libFuzzer target: the GLB reader (load_mesh on a .glb file). Bad bytes must end in
// InputError; a crash, hang, other exception or an allocation beyond -malloc_limit_mb is a finding.
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  qpfuzz::load_and_check(qpfuzz::write_input(data, size, "input.glb"));
  return 0;
}
