#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace evalrun {

// The most pixels an image file may claim before it is decoded: 2^28 (16384^2), ~805 MB as
// 8-bit RGB. OpenCV allocates the whole image from the header's claim before reading any
// data (its own bound, 2^30 pixels, is read from the environment when the library loads), so
// a 57-byte PNG could make it allocate gigabytes.
inline constexpr uint64_t kMaxImagePixels = uint64_t{1} << 28;

enum class ImageFormat { kPng, kJpeg, kTiff, kBmp, kPnm };

struct ImageSize {
  ImageFormat format = ImageFormat::kPng;
  uint64_t width = 0, height = 0;  // as the header claims them
};

// The format and size an image file's header claims, for the formats evalrun reads: PNG, JPEG,
// TIFF, BMP and PNM (PBM/PGM/PPM). Returns false for any other bytes, a header cut short, or a
// size of 0.
bool ReadImageSize(std::string_view bytes, ImageSize* size);

// Throws InputError ("PATH: expected a PNG, JPEG, ...", or "PATH: the header claims W x H
// pixels; expected at most ...") unless the bytes are an image of a readable format within
// kMaxImagePixels. Call it before handing the bytes to a decoder.
ImageSize CheckImageBeforeDecoding(std::string_view bytes, const std::string& path_for_errors);

}  // namespace evalrun
