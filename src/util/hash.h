#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace evalrun {

// 64-bit FNV-1a over bytes, finished with a SplitMix64 avalanche. Stable across platforms and
// runs: it keys caches and seeds RNGs, so it must never change silently.
class Hasher {
 public:
  Hasher& AddBytes(const void* data, size_t size);
  Hasher& Add(std::string_view text);  // length-prefixed, so ("ab","c") != ("a","bc")
  Hasher& Add(uint64_t value);
  Hasher& Add(double value);
  uint64_t Digest() const;
  std::string HexDigest() const;  // 16 lower-case hex digits

 private:
  uint64_t state_ = 0xcbf29ce484222325ULL;
};

// Hash of a file's whole content; throws InputError naming the file if it cannot be read.
uint64_t HashFile(const std::string& path);

}  // namespace evalrun
