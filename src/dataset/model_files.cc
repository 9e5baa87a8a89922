#include "dataset/model_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "util/error.h"

namespace evalrun {

Mesh LoadModelFile(const std::string& path, TextureCache* textures, Hasher* content) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".obj") return LoadObj(path, textures, content);
  if (extension == ".ply") return LoadPly(path, content);
  if (extension == ".pcd") return LoadPcd(path, content);
  throw InputError(path + ": unknown model format '" + extension +
                   "' (expected .obj, .ply or .pcd)");
}

}  // namespace evalrun
