#pragma once

#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "dataset/mesh.h"

namespace evalrun {

// Decodes an image file's bytes (PNG, JPEG, ... as OpenCV reads them) into 8-bit RGB; grey and
// alpha images become RGB. Throws InputError naming `path_for_errors` when it is no image.
Texture DecodeTexture(const std::string& bytes, const std::string& path_for_errors);

// Textures read and decoded once per catalog load and shared by every object naming them: a
// 4096^2 texture is ~50 MB and half a second to decode. Thread-safe: objects load in parallel,
// and a second request for a texture being decoded waits for that decode.
class TextureCache {
 public:
  struct Entry {
    std::shared_ptr<const Texture> texture;
    uint64_t file_hash = 0;  // of the file's bytes, for content hashes
  };

  // `path` as resolved; `referenced_by` ("x.mtl: line 12: map_Kd") prefixes the error when the
  // file cannot be read or decoded.
  const Entry& Get(const std::string& path, const std::string& referenced_by);

  size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_future<Entry>> entries_;
};

}  // namespace evalrun
