#include "util/hash.h"

#include <cstring>
#include <fstream>
#include <vector>

#include <fmt/format.h>

#include "util/error.h"

namespace evalrun {

Hasher& Hasher::AddBytes(const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    state_ ^= bytes[i];
    state_ *= 0x100000001b3ULL;
  }
  return *this;
}

Hasher& Hasher::Add(std::string_view text) {
  Add(static_cast<uint64_t>(text.size()));
  return AddBytes(text.data(), text.size());
}

Hasher& Hasher::Add(uint64_t value) {
  unsigned char bytes[8];
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<unsigned char>(value >> (8 * i));
  return AddBytes(bytes, sizeof(bytes));
}

Hasher& Hasher::Add(double value) {
  uint64_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  return Add(bits);
}

uint64_t Hasher::Digest() const {
  uint64_t z = state_ + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::string Hasher::HexDigest() const { return fmt::format("{:016x}", Digest()); }

uint64_t HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file for hashing");
  Hasher hasher;
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hasher.AddBytes(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  return hasher.Digest();
}

}  // namespace evalrun
