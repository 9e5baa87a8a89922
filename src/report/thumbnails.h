#pragma once

// Small PNG pictures of a view for the HTML report's failure gallery: the colour image (with
// poses drawn over it or without), the depth image colour-mapped, the mask. Each is cut to
// `crop` (the whole image when its width is 0), scaled to `max_width` pixels wide (aspect kept),
// written atomically, and the number of bytes written returned, so the gallery can bound its
// total size.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace evalrun {

// A pixel rectangle inside the image; width 0: the whole image.
struct Crop {
  int x = 0, y = 0, width = 0, height = 0;
};

// Around the pixel box [x_begin, x_end) x [y_begin, y_end) (RenderedView's), with room on every
// side and the image's aspect ratio, inside the image; the whole image for an empty box.
Crop CropAround(int x_begin, int x_end, int y_begin, int y_end, int width, int height);

// rgb: width * height * 3 bytes, row-major, interleaved RGB, row 0 at the top.
size_t WriteRgbThumbnail(const std::string& path, int width, int height,
                         const std::vector<uint8_t>& rgb, const Crop& crop, int max_width);
// mask: width * height bytes, 255 where the object is.
size_t WriteMaskThumbnail(const std::string& path, int width, int height,
                          const std::vector<uint8_t>& mask, const Crop& crop, int max_width);
// depth: metres, 0 or non-finite where there is none (drawn black). Near is red, far blue
// (OpenCV's turbo map reversed) over the view's 2nd to 98th percentile of valid depths.
size_t WriteDepthThumbnail(const std::string& path, int width, int height,
                           const std::vector<float>& depth, const Crop& crop, int max_width);

// A picture of many views of one scene: rows of cells under column headings, each cell a view's
// colour image above its depth, all cut to one crop and colour-mapped over one depth range so
// the cells compare (docs/corruptions.png: a corruption a row, its severities the columns).
struct ContactSheet {
  struct Cell {
    const std::vector<uint8_t>* rgb;  // width * height * 3
    const std::vector<float>* depth;  // width * height, metres
  };
  int width = 0, height = 0;  // of every view
  Crop crop;
  float near_m = 0.5f, far_m = 1.5f;
  int cell_width = 120;  // px
  std::vector<std::string> column_labels, row_labels;
  std::vector<std::vector<Cell>> cells;  // [row][column]
};

// Writes the sheet as a PNG, atomically; returns its bytes.
size_t WriteContactSheet(const std::string& path, const ContactSheet& sheet);

}  // namespace evalrun
