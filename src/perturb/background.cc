#include "perturb/background.h"

#include <cmath>
#include <random>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/check.h"
#include "perturb/view_utils.h"

namespace evalrun {

void BackgroundOptions::Check() const {
  if (cell_px.size() != 2 || cell_px[0] < 1 || cell_px[0] > cell_px[1] || cell_px[1] > 4096)
    throw OptionError("cell_px", fmt::format("expected [min, max] with 1 <= min <= max <= 4096, "
                                             "found [{}]",
                                             fmt::join(cell_px, ", ")));
  if (brightness.size() != 2 || brightness[0] < 0 || brightness[0] > brightness[1] ||
      brightness[1] > 1)
    throw OptionError("brightness", fmt::format("expected [min, max] with 0 <= min <= max <= 1, "
                                                "found [{}]",
                                                fmt::join(brightness, ", ")));
}

void Background::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  std::uniform_real_distribution<double> unit(0, 1);
  const int cell = static_cast<int>(
      std::lround(options_.cell_px[0] + unit(rng) * (options_.cell_px[1] - options_.cell_px[0])));
  const int offset_x = static_cast<int>(unit(rng) * cell),
            offset_y = static_cast<int>(unit(rng) * cell);
  const int width = view->width(), height = view->height();
  const int cols = (width + offset_x) / cell + 1, rows = (height + offset_y) / cell + 1;
  // One colour per cell, drawn in raster order whatever the view shows (same draws per view).
  std::vector<std::array<uint8_t, 3>> colours(static_cast<size_t>(rows) * cols);
  for (auto& c : colours) {
    const double scale =
        options_.brightness[0] + unit(rng) * (options_.brightness[1] - options_.brightness[0]);
    for (uint8_t& channel : c) channel = static_cast<uint8_t>(std::lround(255 * scale * unit(rng)));
  }
  size_t painted = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (view->depth[i] > 0 || view->mask[i] != 0) continue;
      const auto& c =
          colours[static_cast<size_t>((y + offset_y) / cell) * cols + (x + offset_x) / cell];
      for (int k = 0; k < 3; ++k) view->rgb[3 * i + k] = c[k];
      ++painted;
    }
  record->Set("pixels", static_cast<double>(painted));
  record->Set("cell_px", cell);
}

}  // namespace evalrun
