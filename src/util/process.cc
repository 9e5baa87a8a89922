#include "util/process.h"

#include <malloc.h>

namespace evalrun {

void ConfigureAllocatorForThroughput() {
  // 1 GiB: freed memory stays in the process for reuse instead of being trimmed away.
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // 256 MiB: frame-sized blocks (a few MB) come from the heap, not from fresh mmap pages.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
}

}  // namespace evalrun
