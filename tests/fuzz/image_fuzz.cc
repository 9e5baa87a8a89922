// Images: a texture (PNG or JPEG bytes, DecodeTexture) and a 16-bit depth PNG with the same
// bytes as its colour image (LoadDepthPng), the first byte choosing which.

#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/organized_scan.h"
#include "dataset/texture.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace evalrun;
  if (size == 0) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  fuzz::AcceptOrRefuse([&] {
    if (data[0] % 2 == 0) {
      DecodeTexture(bytes, "input.png");
    } else {
      const std::string path = fuzz::WriteInput(data + 1, size - 1, "png");
      LoadDepthPng(path, data[0] % 4 == 1 ? "" : path, 0.001, 525, 525, 319.5, 239.5);
    }
  });
  return 0;
}
