#include "render/vertex_order.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "util/error.h"

namespace evalrun {
namespace {

constexpr int kCacheSize = 32;
constexpr float kLastTriangleScore = 0.75f;
constexpr float kCacheDecayPower = 1.5f;
constexpr float kValenceBoostScale = 2.0f;
constexpr float kValenceBoostPower = 0.5f;

// Forsyth's vertex score: high for vertices just used (but not the last triangle's, to favour
// strips that move on) and for vertices with few triangles left (so none is stranded).
float VertexScore(int cache_position, int remaining_triangles) {
  if (remaining_triangles == 0) return -1.0f;
  float score = 0.0f;
  if (cache_position >= 0) {
    if (cache_position < 3) {
      score = kLastTriangleScore;
    } else {
      const float scale = 1.0f / (kCacheSize - 3);
      score = std::pow(1.0f - (cache_position - 3) * scale, kCacheDecayPower);
    }
  }
  return score + kValenceBoostScale *
                     std::pow(static_cast<float>(remaining_triangles), -kValenceBoostPower);
}

void CheckIndices(const std::vector<uint32_t>& indices, size_t vertex_count) {
  EVALRUN_CHECK(indices.size() % 3 == 0, "index count is not a multiple of 3");
  for (uint32_t i : indices) EVALRUN_CHECK(i < vertex_count, "index out of range");
}

}  // namespace

std::vector<uint32_t> OptimizeTriangleOrder(const std::vector<uint32_t>& indices,
                                            size_t vertex_count) {
  CheckIndices(indices, vertex_count);
  const size_t triangle_count = indices.size() / 3;
  // Triangles of each vertex, as offsets into one array (CSR).
  std::vector<uint32_t> offsets(vertex_count + 1, 0);
  for (uint32_t v : indices) ++offsets[v + 1];
  for (size_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  std::vector<uint32_t> vertex_triangles(indices.size());
  {
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (size_t t = 0; t < triangle_count; ++t) {
      for (int k = 0; k < 3; ++k) {
        vertex_triangles[fill[indices[3 * t + k]]++] = static_cast<uint32_t>(t);
      }
    }
  }
  std::vector<int> remaining(vertex_count);  // triangles not yet emitted, per vertex
  for (size_t v = 0; v < vertex_count; ++v) remaining[v] = offsets[v + 1] - offsets[v];
  std::vector<int> cache_position(vertex_count, -1);
  std::vector<float> vertex_score(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) vertex_score[v] = VertexScore(-1, remaining[v]);
  std::vector<float> triangle_score(triangle_count);
  std::vector<char> emitted(triangle_count, 0);
  for (size_t t = 0; t < triangle_count; ++t) {
    triangle_score[t] = vertex_score[indices[3 * t]] + vertex_score[indices[3 * t + 1]] +
                        vertex_score[indices[3 * t + 2]];
  }

  std::vector<uint32_t> out;
  out.reserve(indices.size());
  std::vector<uint32_t> cache;  // most recent first, up to kCacheSize + 3 while updating
  cache.reserve(kCacheSize + 3);
  size_t scan = 0;  // first triangle that may still be pending, for the fallback search
  size_t best = triangle_count;
  float best_score = -1.0f;
  for (size_t t = 0; t < triangle_count; ++t) {
    if (triangle_score[t] > best_score) {
      best_score = triangle_score[t];
      best = t;
    }
  }
  while (best < triangle_count) {
    emitted[best] = 1;
    const uint32_t* tri = &indices[3 * best];
    out.insert(out.end(), tri, tri + 3);
    // Move the triangle's vertices to the front of the LRU cache.
    std::vector<uint32_t> next_cache(tri, tri + 3);
    for (uint32_t v : cache) {
      if (v != tri[0] && v != tri[1] && v != tri[2]) next_cache.push_back(v);
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tri[k];
      --remaining[v];
      // Drop the emitted triangle from the vertex's list of pending triangles.
      uint32_t* begin = &vertex_triangles[offsets[v]];
      uint32_t* end = begin + remaining[v] + 1;
      std::iter_swap(std::find(begin, end, static_cast<uint32_t>(best)), end - 1);
    }
    // Rescore every vertex that is or was in the cache, then their pending triangles.
    for (size_t i = 0; i < next_cache.size(); ++i) {
      const uint32_t v = next_cache[i];
      cache_position[v] = i < static_cast<size_t>(kCacheSize) ? static_cast<int>(i) : -1;
      vertex_score[v] = VertexScore(cache_position[v], remaining[v]);
    }
    best = triangle_count;
    best_score = -1.0f;
    for (uint32_t v : next_cache) {
      for (int i = 0; i < remaining[v]; ++i) {
        const uint32_t t = vertex_triangles[offsets[v] + i];
        const float score = vertex_score[indices[3 * t]] + vertex_score[indices[3 * t + 1]] +
                            vertex_score[indices[3 * t + 2]];
        triangle_score[t] = score;
        if (score > best_score) {
          best_score = score;
          best = t;
        }
      }
    }
    if (next_cache.size() > static_cast<size_t>(kCacheSize)) next_cache.resize(kCacheSize);
    cache.swap(next_cache);
    if (best == triangle_count) {
      // Nothing pending touches the cache: continue with the first pending triangle.
      while (scan < triangle_count && emitted[scan]) ++scan;
      best = scan;
    }
  }
  return out;
}

std::vector<uint32_t> VertexOrderOfFirstUse(const std::vector<uint32_t>& indices,
                                            size_t vertex_count) {
  CheckIndices(indices, vertex_count);
  constexpr uint32_t kUnset = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> new_from_old(vertex_count, kUnset);
  uint32_t next = 0;
  for (uint32_t v : indices) {
    if (new_from_old[v] == kUnset) new_from_old[v] = next++;
  }
  for (uint32_t& n : new_from_old) {
    if (n == kUnset) n = next++;
  }
  return new_from_old;
}

double AverageCacheMissRatio(const std::vector<uint32_t>& indices, size_t vertex_count,
                             int cache_size) {
  CheckIndices(indices, vertex_count);
  if (indices.empty()) return 0.0;
  std::deque<uint32_t> fifo;
  std::vector<char> cached(vertex_count, 0);
  size_t misses = 0;
  for (uint32_t v : indices) {
    if (cached[v]) continue;
    ++misses;
    fifo.push_back(v);
    cached[v] = 1;
    if (fifo.size() > static_cast<size_t>(cache_size)) {
      cached[fifo.front()] = 0;
      fifo.pop_front();
    }
  }
  return static_cast<double>(misses) / (indices.size() / 3);
}

}  // namespace evalrun
