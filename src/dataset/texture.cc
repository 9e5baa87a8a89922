#include "dataset/texture.h"

#include <cstdint>
#include <exception>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dataset/image_size.h"
#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"

namespace evalrun {

Texture DecodeTexture(const std::string& bytes, const std::string& path_for_errors) {
  Texture texture;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    // IMREAD_COLOR gives 8-bit BGR for grey, alpha and 16-bit files alike.
    const int flags = cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION;
    const ImageSize size = CheckImageBeforeDecoding(bytes, path_for_errors);
    if (size.format == ImageFormat::kPng) {
      const int width = static_cast<int>(size.width), height = static_cast<int>(size.height);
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
