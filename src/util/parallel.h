#pragma once

#include <cstddef>
#include <functional>

namespace evalrun {

// Runs body(index, worker) for index in [0, count) on `threads` workers (0 = all cores).
// Indices are handed out dynamically; `worker` in [0, threads) lets a body use per-thread state
// such as a renderer. The first exception thrown by a body is rethrown after all workers stop.
void ParallelFor(size_t count, int threads,
                 const std::function<void(size_t index, int worker)>& body);

// The number of workers ParallelFor would use for `threads`.
int ResolveThreadCount(int threads);

}  // namespace evalrun
