#include "dataset/image_size.h"

#include <string>

#include <gtest/gtest.h>

#include "dataset/organized_scan.h"
#include "dataset/texture.h"
#include "expect_error.h"
#include "temp_folder.h"
#include "util/files.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::TempFolder;

std::string BigEndian32(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

// A PNG signature and an IHDR chunk claiming width x height, with nothing after it.
std::string PngHeader(uint32_t width, uint32_t height) {
  return std::string("\x89PNG\r\n\x1a\n", 8) + BigEndian32(13) + "IHDR" + BigEndian32(width) +
         BigEndian32(height) + std::string("\x08\x02\0\0\0", 5) + BigEndian32(0);
}

ImageSize SizeOf(const std::string& bytes) {
  ImageSize size;
  EXPECT_TRUE(ReadImageSize(bytes, &size)) << bytes.size() << " bytes";
  return size;
}

TEST(ImageSizeTest, EachFormatsHeaderIsRead) {
  const std::string png =
      ReadFile(std::string(EVALRUN_SOURCE_DIR) + "/tests/data/dataset/checker_2x2.png");
  EXPECT_EQ(SizeOf(png).format, ImageFormat::kPng);
  EXPECT_EQ(SizeOf(png).width, 2u);
  EXPECT_EQ(SizeOf(PngHeader(640, 480)).height, 480u);
  // JPEG: an APP0 segment, then a baseline start of frame (height 0x01E0, width 0x0280).
  const std::string jpeg =
      std::string("\xFF\xD8\xFF\xE0\x00\x04JF\xFF\xC0\x00\x0B\x08\x01\xE0\x02\x80\x01", 19);
  EXPECT_EQ(SizeOf(jpeg).format, ImageFormat::kJpeg);
  EXPECT_EQ(SizeOf(jpeg).width, 640u);
  EXPECT_EQ(SizeOf(jpeg).height, 480u);
  // TIFF, little-endian: one directory at offset 8 with ImageWidth (SHORT) and ImageLength (LONG).
  const std::string tiff = std::string("II*\0\x08\0\0\0\x02\0", 10) +
                           std::string("\x00\x01\x03\0\x01\0\0\0\x80\x02\0\0", 12) +
                           std::string("\x01\x01\x04\0\x01\0\0\0\xE0\x01\0\0", 12);
  EXPECT_EQ(SizeOf(tiff).format, ImageFormat::kTiff);
  EXPECT_EQ(SizeOf(tiff).width, 640u);
  EXPECT_EQ(SizeOf(tiff).height, 480u);
  // BMP with a negative (top-down) height.
  std::string bmp = "BM" + std::string(24, '\0');
  bmp[14] = 40;
  bmp[18] = 3;
  bmp.replace(22, 4, std::string("\xFE\xFF\xFF\xFF", 4));
  EXPECT_EQ(SizeOf(bmp).format, ImageFormat::kBmp);
  EXPECT_EQ(SizeOf(bmp).width, 3u);
  EXPECT_EQ(SizeOf(bmp).height, 2u);
  EXPECT_EQ(SizeOf("P5\n# a comment\n640 480\n255\n").width, 640u);
  EXPECT_EQ(SizeOf("P6 7\t9 255 ").height, 9u);

  ImageSize size;
  for (const std::string& not_an_image :
       {std::string(), std::string("GIF89a"), PngHeader(0, 10), png.substr(0, 20),
        png.substr(0, 11), std::string("\xFF\xD8\xFF\xDA\x00\x02", 6), std::string("P5 640")})
    EXPECT_FALSE(ReadImageSize(not_an_image, &size)) << not_an_image.size() << " bytes";
}

TEST(ImageSizeTest, AClaimBeyondTheLimitIsRefusedBeforeDecoding) {
  // Found by tests/fuzz: a 57-byte PNG claiming 25551 x 24672 pixels made OpenCV allocate ~2 GB.
  const std::string bomb = PngHeader(25551, 24672);
  ExpectInputError([&] { DecodeTexture(bomb, "bomb.png"); },
                   {"bomb.png", "claims 25551 x 24672 pixels", "at most 268435456"});
  TempFolder folder;
  const std::string path = folder.Write("bomb_depth.png", bomb);
  ExpectInputError([&] { LoadDepthPng(path, "", 0.001, 525, 525, 319.5, 239.5); },
                   {"bomb_depth.png", "claims 25551 x 24672"});
  // 32-bit claims whose product overflows 64 bits are refused too.
  ExpectInputError([&] { DecodeTexture(PngHeader(0xFFFFFFFF, 0xFFFFFFFF), "wide.png"); },
                   {"wide.png", "claims 4294967295 x 4294967295"});
  ExpectInputError([&] { DecodeTexture("P6 99999999999999999999 2 255 ", "huge.ppm"); },
                   {"huge.ppm", "expected at most"});
  ExpectInputError([&] { DecodeTexture("GIF89a....", "anim.gif"); },
                   {"anim.gif", "expected a PNG, JPEG, TIFF, BMP or PNM file"});
  EXPECT_NO_THROW(CheckImageBeforeDecoding(PngHeader(16384, 16384), "largest.png"));
  EXPECT_EQ(DecodeTexture(
                ReadFile(std::string(EVALRUN_SOURCE_DIR) + "/tests/data/dataset/checker_2x2.png"),
                "checker_2x2.png")
                .width,
            2);
}

}  // namespace
}  // namespace evalrun
