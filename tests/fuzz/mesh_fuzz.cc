// Model files: the first byte picks the loader (OBJ, PLY, PCD as a model, PCD as an organized
// scan), the rest is the file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/model_files.h"
#include "dataset/organized_scan.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace evalrun;
  if (size == 0) return 0;
  const int format = data[0] % 4;
  static const char* kExtensions[] = {"obj", "ply", "pcd", "pcd"};
  const std::string path = fuzz::WriteInput(data + 1, size - 1, kExtensions[format]);
  fuzz::AcceptOrRefuse([&] {
    Hasher content;
    TextureCache textures;
    if (format == 3) {
      LoadOrganizedPcd(path);
    } else {
      LoadModelFile(path, &textures, &content);
    }
  });
  return 0;
}
