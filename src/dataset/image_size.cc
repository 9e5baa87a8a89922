#include "dataset/image_size.h"

#include <cctype>

#include <fmt/format.h>

#include "util/error.h"

namespace evalrun {
namespace {

// Unsigned integers of `n` bytes at `at`, big- or little-endian; 0 past the end (a size of 0
// is refused, so a header cut short reads as "no size").
uint64_t BigEndian(std::string_view bytes, size_t at, size_t n) {
  if (at + n > bytes.size()) return 0;
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
  return v;
}
uint64_t LittleEndian(std::string_view bytes, size_t at, size_t n) {
  if (at + n > bytes.size()) return 0;
  uint64_t v = 0;
  for (size_t i = n; i-- > 0;) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// bytes[at, at + n), shorter or empty past the end (string_view::substr throws there).
std::string_view Part(std::string_view bytes, size_t at, size_t n) {
  return at > bytes.size() ? std::string_view() : bytes.substr(at, n);
}

bool Png(std::string_view bytes, ImageSize* size) {
  if (bytes.substr(0, 8) != std::string_view("\x89PNG\r\n\x1a\n", 8) ||
      Part(bytes, 12, 4) != "IHDR")
    return false;
  *size = {ImageFormat::kPng, BigEndian(bytes, 16, 4), BigEndian(bytes, 20, 4)};
  return true;
}

// The first start-of-frame marker's size (JPEG's header is a list of length-prefixed segments).
bool Jpeg(std::string_view bytes, ImageSize* size) {
  if (BigEndian(bytes, 0, 2) != 0xFFD8) return false;
  size_t at = 2;
  while (at + 4 <= bytes.size()) {
    if (static_cast<unsigned char>(bytes[at]) != 0xFF) return false;
    const auto marker = static_cast<unsigned char>(bytes[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    const bool start_of_frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame) {
      *size = {ImageFormat::kJpeg, BigEndian(bytes, at + 7, 2), BigEndian(bytes, at + 5, 2)};
      return true;
    }
    if (marker == 0xDA || marker == 0xD9) return false;  // scan data or the end before a frame
    at += 2 + BigEndian(bytes, at + 2, 2);
  }
  return false;
}

// ImageWidth (256) and ImageLength (257) of the first image file directory.
bool Tiff(std::string_view bytes, ImageSize* size) {
  const bool little = bytes.substr(0, 4) == std::string_view("II*\0", 4);
  if (!little && bytes.substr(0, 4) != std::string_view("MM\0*", 4)) return false;
  const auto read = [&](size_t at, size_t n) {
    return little ? LittleEndian(bytes, at, n) : BigEndian(bytes, at, n);
  };
  size->format = ImageFormat::kTiff;
  const uint64_t directory = read(4, 4);
  const uint64_t entries = read(directory, 2);
  for (uint64_t i = 0; i < entries; ++i) {
    const size_t entry = directory + 2 + 12 * i;
    if (entry + 12 > bytes.size()) break;
    const uint64_t tag = read(entry, 2), type = read(entry + 2, 2);
    const uint64_t value = type == 3 ? read(entry + 8, 2) : type == 4 ? read(entry + 8, 4) : 0;
    if (tag == 256) size->width = value;
    if (tag == 257) size->height = value;
  }
  return true;
}

bool Bmp(std::string_view bytes, ImageSize* size) {
  if (bytes.substr(0, 2) != "BM") return false;
  if (LittleEndian(bytes, 14, 4) == 12) {  // OS/2 BITMAPCOREHEADER: 16-bit sizes
    *size = {ImageFormat::kBmp, LittleEndian(bytes, 18, 2), LittleEndian(bytes, 20, 2)};
    return true;
  }
  const auto magnitude = [](uint64_t v) {  // a negative height means top-down rows
    const auto s = static_cast<int32_t>(static_cast<uint32_t>(v));
    return s < 0 ? -static_cast<int64_t>(s) : static_cast<int64_t>(s);
  };
  *size = {ImageFormat::kBmp, static_cast<uint64_t>(magnitude(LittleEndian(bytes, 18, 4))),
           static_cast<uint64_t>(magnitude(LittleEndian(bytes, 22, 4)))};
  return true;
}

// P1..P6: the magic number, then width and height in ASCII, with '#' comments between.
bool Pnm(std::string_view bytes, ImageSize* size) {
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] < '1' || bytes[1] > '6') return false;
  size_t at = 2;
  uint64_t numbers[2] = {0, 0};
  for (uint64_t& number : numbers) {
    while (at < bytes.size() &&
           (std::isspace(static_cast<unsigned char>(bytes[at])) || bytes[at] == '#')) {
      if (bytes[at] == '#')
        while (at < bytes.size() && bytes[at] != '\n') ++at;
      else
        ++at;
    }
    size_t digits = 0;
    for (; at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at])); ++at) {
      // Saturates: any claim this large is refused, and the product cannot overflow.
      if (++digits <= 10) number = number * 10 + static_cast<uint64_t>(bytes[at] - '0');
    }
  }
  *size = {ImageFormat::kPnm, numbers[0], numbers[1]};
  return true;
}

}  // namespace

bool ReadImageSize(std::string_view bytes, ImageSize* size) {
  *size = {};
  const bool known = Png(bytes, size) || Jpeg(bytes, size) || Tiff(bytes, size) ||
                     Bmp(bytes, size) || Pnm(bytes, size);
  return known && size->width > 0 && size->height > 0;
}

ImageSize CheckImageBeforeDecoding(std::string_view bytes, const std::string& path_for_errors) {
  ImageSize size;
  if (!ReadImageSize(bytes, &size))
    throw InputError(path_for_errors +
                     ": not an image evalrun can read: expected a PNG, JPEG, TIFF, BMP or PNM "
                     "file with its size in the header (unknown format, or a header cut short)");
  // Each factor is checked first: a product of two 32-bit claims could overflow.
  if (size.width > kMaxImagePixels || size.height > kMaxImagePixels ||
      size.width * size.height > kMaxImagePixels)
    throw InputError(
        fmt::format("{}: the header claims {} x {} pixels; expected at most {} "
                    "(16384 x 16384)",
                    path_for_errors, size.width, size.height, kMaxImagePixels));
  return size;
}

}  // namespace evalrun
