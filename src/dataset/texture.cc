#include "dataset/texture.h"

#include <cstdint>
#include <exception>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"

namespace evalrun {

namespace {

// Width and height from a PNG's IHDR chunk, or false for any other file.
bool PngSize(const std::string& bytes, int* width, int* height) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 24 || bytes.compare(0, 8, reinterpret_cast<const char*>(kSignature), 8) != 0 ||
      bytes.compare(12, 4, "IHDR") != 0)
    return false;
  const auto big_endian = [&](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  const uint32_t w = big_endian(16), h = big_endian(20);
  if (w == 0 || h == 0 || w > (1u << 15) || h > (1u << 15)) return false;
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  return true;
}

}  // namespace

Texture DecodeTexture(const std::string& bytes, const std::string& path_for_errors) {
  Texture texture;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    // IMREAD_COLOR gives 8-bit BGR for grey, alpha and 16-bit files alike.
    const int flags = cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION;
    int width = 0, height = 0;
    if (PngSize(bytes, &width, &height)) {
      // Decoding straight into the texture's storage saves a second 50 MB buffer for a 4096^2
      // texture: ~130 ms of first-touch page faults on these VMs, and a copy.
      texture.rgb.resize(static_cast<size_t>(width) * height * 3);
      cv::Mat image(height, width, CV_8UC3, texture.rgb.data());
      cv::imdecode(buffer, flags, &image);
      if (!image.empty() && image.data == texture.rgb.data()) {
        // In place: cvtColor with src == dst clones the source (another 50 MB).
        uint8_t* pixel = texture.rgb.data();
        for (size_t i = 0, n = texture.rgb.size(); i < n; i += 3) std::swap(pixel[i], pixel[i + 2]);
        texture.width = width;
        texture.height = height;
        return texture;
      }
      texture.rgb.clear();  // the header lied about the size: decode the general way
    }
    const cv::Mat bgr = cv::imdecode(buffer, flags);
    if (bgr.empty() || bgr.type() != CV_8UC3)
      throw InputError(path_for_errors + ": not an image OpenCV can read (PNG, JPEG, ...)");
    texture.width = bgr.cols;
    texture.height = bgr.rows;
    texture.rgb.resize(static_cast<size_t>(bgr.cols) * bgr.rows * 3);
    cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, texture.rgb.data());
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  } catch (const cv::Exception& e) {
    throw InputError(path_for_errors + ": cannot decode image: " + e.what());
  }
  return texture;
}

const TextureCache::Entry& TextureCache::Get(const std::string& path,
                                             const std::string& referenced_by) {
  std::promise<Entry> promise;
  std::shared_future<Entry> future;
  bool load_here = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(path);
    if (it == entries_.end()) {
      it = entries_.emplace(path, promise.get_future().share()).first;
      load_here = true;
    }
    future = it->second;
  }
  if (load_here) {
    try {
      std::string bytes;
      try {
        bytes = ReadFile(path);
      } catch (const InputError& e) {
        throw InputError(referenced_by + ": " + e.what());
      }
      Entry entry;
      entry.file_hash = Hasher().Add(bytes).Digest();
      try {
        entry.texture = std::make_shared<const Texture>(DecodeTexture(bytes, path));
      } catch (const InputError& e) {
        throw InputError(referenced_by + ": " + e.what());
      }
      promise.set_value(std::move(entry));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }
  // The shared state is also held by the map's copy, so the reference outlives `future`.
  return future.get();
}

size_t TextureCache::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace evalrun
