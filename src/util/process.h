#pragma once

namespace evalrun {

// Keeps glibc from returning freed heap to the kernel and from serving large blocks with mmap.
// On these VMs a freshly touched page costs ~10 us, and llvmpipe allocates per frame: without
// this a 4 ms render takes 15 ms. Call once at start-up, before any threads.
void ConfigureAllocatorForThroughput();

}  // namespace evalrun
