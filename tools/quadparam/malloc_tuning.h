#pragma once
// The allocator settings of `quadparam` (and of the benchmarks, so that they measure the same
// configuration): transparent huge pages and a padded heap top through glibc's tunables, freed
// memory kept in the heap. Header-only; used by the tool's main() and the bench_* programs.
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <string>
#include <unistd.h>

namespace qp_tool {

// Transparent huge pages for malloc's large blocks: the pipeline's arrays (meshes, levels, maps,
// ray batches) then take a fraction of the page faults and TLB misses (measured on the bunny:
// convert 4.3-4.4 s -> 3.8-4.0 s, the hierarchy stage 0.95 s -> 0.6-0.75 s). The heap grows 256 MiB
// beyond each request (glibc.malloc.top_pad): grown in steps of 128 KiB, its new top is not
// huge-page aligned and is faulted in 4 KiB pages (bunny: 19,300-23,000 minor page faults and
// 0.40-0.90 s of system time without it, 1,100-1,450 and 0.25-0.38 s with it, peak RSS 337 -> 320
// MB; address space is reserved, memory is used only where touched). glibc reads its tunables
// once, at start-up, so the command runs itself again, once, with glibc.malloc.hugetlb=1 and
// glibc.malloc.top_pad added to GLIBC_TUNABLES; a user's own setting of either is kept, and where
// the kernel has no transparent huge pages hugetlb does nothing. If the re-run cannot start, the
// command goes on as it is.
inline void use_huge_pages(char** argv) {
  const char* set = std::getenv("GLIBC_TUNABLES");
  std::string tunables = set ? set : "";
  bool added = false;
  for (const char* t : {"glibc.malloc.hugetlb=1", "glibc.malloc.top_pad=268435456"}) {
    const std::string name(t, std::strchr(t, '='));
    if (tunables.find(name) != std::string::npos) continue;
    tunables += tunables.empty() ? t : std::string(":") + t;
    added = true;
  }
  if (!added) return;
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
}

// Large blocks stay in malloc's heap after they are freed instead of going back to the kernel and
// being faulted in (and zeroed) again by the next stage: the stages allocate and free arrays of
// tens of megabytes in turn (ray batches, per-level maps, distance samples). Blocks up to 32 MiB
// come from the heap (glibc's default moves the mmap threshold up to that only after a free), and
// the heap top is returned to the kernel only beyond 1 GiB of free space. Measured on the bunny:
// minor page faults 37,500-41,400 -> 30,200-31,500, system time 0.60-1.06 s -> 0.51-0.62 s.
inline void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

} // namespace qp_tool
