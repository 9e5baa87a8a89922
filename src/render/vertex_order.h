#pragma once

// Triangle and vertex orders that let a GPU's post-transform vertex cache work, used by the
// renderer at upload. No GL here, so it can be tested on its own.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace evalrun {

// The triangles of `indices` (3 per triangle, each corner in [0, vertex_count)) in an order
// that reuses recently used vertices: Tom Forsyth's "Linear-Speed Vertex Cache Optimisation"
// (2006) for a 32-entry LRU cache. Each triangle keeps its corners in their cyclic order, so
// its winding is unchanged.
std::vector<uint32_t> OptimizeTriangleOrder(const std::vector<uint32_t>& indices,
                                            size_t vertex_count);

// A renumbering of the vertices in order of first use by `indices` (unused vertices last):
// new_from_old[old] = new. Makes nearby triangles refer to nearby indices, which llvmpipe's
// index-hashed vertex cache and the vertex fetch both like.
std::vector<uint32_t> VertexOrderOfFirstUse(const std::vector<uint32_t>& indices,
                                            size_t vertex_count);

// Vertex shader invocations per triangle for a FIFO cache of `cache_size` entries (average
// cache miss ratio, ACMR): 3 with no reuse, about 0.5 to 0.7 for a well-ordered closed mesh.
double AverageCacheMissRatio(const std::vector<uint32_t>& indices, size_t vertex_count,
                             int cache_size);

}  // namespace evalrun
