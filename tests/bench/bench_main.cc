// The one main of every benchmark program: the allocator is set up as evalrun's own main sets
// it (util/process.h), so benchmarks measure what a run would see.

#include <benchmark/benchmark.h>

#include "util/process.h"

int main(int argc, char** argv) {
  // Before any thread and any large allocation.
  evalrun::ConfigureAllocatorForThroughput();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
