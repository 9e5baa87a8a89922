#include "descriptors/cch_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "util/error.h"

namespace evalrun {

void CchSearchOptions::Check() const {
  CheckRange("stride", stride, 1, 4096);
  CheckRange("window_width", window_width, 2, 16384);
  CheckRange("window_height", window_height, 2, 16384);
  if (window_width % stride != 0 || window_height % stride != 0)
    throw OptionError("stride", "expected a divisor of window_width and window_height, found " +
                                    std::to_string(stride));
  // Consecutive windows must overlap by at least 50 % (sec. III).
  if (2 * stride > window_width || 2 * stride > window_height)
    throw OptionError("stride", "expected at most half the window (>= 50 % overlap), found " +
                                    std::to_string(stride));
  CheckRange("phi", phi, 0, 1);
  CheckRange("max_candidates", max_candidates, 1, 100000);
}

namespace cch_search_internal {

CchVoteMatrix EmptyVoteMatrix(int width, int height, const CchSearchOptions& options) {
  options.Check();
  if (width < options.window_width || height < options.window_height)
    throw DescriptorError("the image (" + std::to_string(width) + " x " + std::to_string(height) +
                          ") is smaller than the search window");
  CchVoteMatrix m;
  m.stride = options.stride;
  m.window_width = options.window_width;
  m.window_height = options.window_height;
  m.cols = (width - options.window_width) / options.stride + 1;
  m.rows = (height - options.window_height) / options.stride + 1;
  m.votes.assign(static_cast<size_t>(m.rows) * m.cols, 0.0f);
  return m;
}

std::vector<std::vector<float>> ReferenceBlocks(const std::vector<std::vector<float>>& references,
                                                size_t object, size_t block_size, size_t objects,
                                                const std::string& search) {
  if (object >= objects) throw std::invalid_argument(search + ": object out of range");
  if (references.empty()) throw std::invalid_argument(search + ": no reference histograms");
  const size_t dimension = block_size * objects;
  std::vector<std::vector<float>> blocks;
  for (const std::vector<float>& reference : references) {
    if (reference.size() != block_size && reference.size() != dimension)
      throw std::invalid_argument(search + ": a reference of " + std::to_string(reference.size()) +
                                  " bins, expected " + std::to_string(block_size) + " or " +
                                  std::to_string(dimension));
    blocks.push_back(cch_internal::BlockOf(reference, object, block_size, objects,
                                           "a signature or one block expected"));
  }
  return blocks;
}

float BestVote(const std::vector<float>& window, const std::vector<std::vector<float>>& blocks) {
  double best = 0;
  for (const std::vector<float>& block : blocks)
    best = std::max(best, HistogramIntersection(window.data(), block.data(), window.size()));
  return static_cast<float>(best);
}

}  // namespace cch_search_internal

namespace {

using cch_internal::PairIndex;

// Prefix sums over the cell grid of per-cell ordered pair counts: (cell_rows + 1) x
// (cell_cols + 1) matrices of K x K, entry (r, c) = the sum over cells [0, r) x [0, c).
// Cell (r, c) holds, for every pixel p of it with colour a, the colour counts of the other
// pixels within d_max - 1 of p in x and y (anywhere in the image) in row a.
std::vector<int32_t> CellPrefixSums(const std::vector<uint8_t>& labels, int width, int height,
                                    int k, int d_max, int stride, int cell_rows, int cell_cols) {
  const size_t kk = static_cast<size_t>(k) * k;
  const size_t prefix_cols = static_cast<size_t>(cell_cols) + 1;
  std::vector<int32_t> prefix((static_cast<size_t>(cell_rows) + 1) * prefix_cols * kk, 0);
  const auto cell = [&](int r, int c) {  // cell (r, c) accumulates at prefix entry (r+1, c+1)
    return prefix.data() + ((static_cast<size_t>(r) + 1) * prefix_cols + c + 1) * kk;
  };
  cch_internal::VisitPairBoxes(labels, width, height, k, d_max, cell_rows * stride,
                               cell_cols * stride, [&](int x, int y, int a, const int32_t* box) {
                                 int32_t* target =
                                     cell(y / stride, x / stride) + static_cast<size_t>(a) * k;
                                 for (int j = 0; j < k; ++j) target[j] += box[j];
                                 target[a] -= 1;  // p is in its own box
                               });
  // In-place 2-D prefix sums, row by row.
  for (int cr = 1; cr <= cell_rows; ++cr) {
    for (int cc = 1; cc <= cell_cols; ++cc) {
      int32_t* here = prefix.data() + (static_cast<size_t>(cr) * prefix_cols + cc) * kk;
      const int32_t* up = here - prefix_cols * kk;
      const int32_t* left = here - kk;
      const int32_t* diagonal = up - kk;
      for (size_t i = 0; i < kk; ++i) here[i] += up[i] + left[i] - diagonal[i];
    }
  }
  return prefix;
}

}  // namespace

CchSearchResult SearchCch(const CchModel& model, size_t object, const RgbImageView& image,
                          const std::vector<std::vector<float>>& references,
                          const CchSearchOptions& options) {
  const std::vector<std::vector<float>> blocks = cch_search_internal::ReferenceBlocks(
      references, object, model.block_size(), model.objects(), "SearchCch");
  if (model.options().distance_bins != 1)
    throw std::invalid_argument("SearchCch: pure colour CCHs (distance_bins 1) only");
  CchSearchResult result;
  result.votes = cch_search_internal::EmptyVoteMatrix(image.width, image.height, options);
  CchVoteMatrix& votes = result.votes;
  // The prefix sums are int32: every pixel adds at most (2 d_max - 1)^2 pairs.
  const int64_t box = 2 * static_cast<int64_t>(model.options().d_max) - 1;
  if (static_cast<int64_t>(image.width) * image.height * box * box >
      std::numeric_limits<int32_t>::max())
    throw std::invalid_argument("SearchCch: image too large for 32-bit pair counts");

  const std::vector<uint8_t> labels = cch_internal::ImageLabels(model, image, object);
  const int k = model.labels();
  const int s = options.stride;
  const int cell_rows = image.height / s, cell_cols = image.width / s;
  const std::vector<int32_t> prefix = CellPrefixSums(
      labels, image.width, image.height, k, model.options().d_max, s, cell_rows, cell_cols);
  const size_t kk = static_cast<size_t>(k) * k;
  const size_t prefix_cols = static_cast<size_t>(cell_cols) + 1;
  const auto at = [&](int r, int c) {
    return prefix.data() + (static_cast<size_t>(r) * prefix_cols + c) * kk;
  };
  const int wc = options.window_width / s, hc = options.window_height / s;
  std::vector<int32_t> ordered(kk);
  std::vector<float> window(model.block_size());
  for (int row = 0; row < votes.rows; ++row) {
    for (int col = 0; col < votes.cols; ++col) {
      const int32_t* a = at(row + hc, col + wc);
      const int32_t* b = at(row, col + wc);
      const int32_t* c = at(row + hc, col);
      const int32_t* d = at(row, col);
      for (size_t i = 0; i < kk; ++i) ordered[i] = a[i] - b[i] - c[i] + d[i];
      // Unordered bins from ordered counts: (a, b) and (b, a) together; the scale is common to
      // every bin and normalisation removes it.
      double total = 0;
      for (int p = 0; p < k; ++p) {
        const size_t pk = static_cast<size_t>(p) * k;
        window[PairIndex(p, p, k)] = static_cast<float>(ordered[pk + p]);
        total += ordered[pk + p];
        for (int q = p + 1; q < k; ++q) {
          const int32_t v = ordered[pk + q] + ordered[static_cast<size_t>(q) * k + p];
          window[PairIndex(p, q, k)] = static_cast<float>(v);
          total += v;
        }
      }
      if (!(total > 0)) continue;
      const float scale = static_cast<float>(1.0 / total);
      for (float& v : window) v *= scale;
      votes.votes[static_cast<size_t>(row) * votes.cols + col] =
          cch_search_internal::BestVote(window, blocks);
    }
  }
  result.candidates = CandidateWindows(votes, options);
  return result;
}

std::vector<CchCandidate> CandidateWindows(const CchVoteMatrix& votes,
                                           const CchSearchOptions& options) {
  options.Check();
  struct Peak {
    float vote;
    int row, col;
  };
  std::vector<Peak> peaks;
  for (int r = 0; r < votes.rows; ++r) {
    for (int c = 0; c < votes.cols; ++c) {
      const float v = votes.at(r, c);
      if (!(v > 0)) continue;
      bool is_max = true;
      for (int dr = -1; dr <= 1 && is_max; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int nr = r + dr, nc = c + dc;
          if ((dr == 0 && dc == 0) || nr < 0 || nc < 0 || nr >= votes.rows || nc >= votes.cols)
            continue;
          const float n = votes.at(nr, nc);
          // Among equal neighbours the first in raster order is the maximum.
          const bool before = dr < 0 || (dr == 0 && dc < 0);
          if (n > v || (n == v && before)) {
            is_max = false;
            break;
          }
        }
      }
      if (is_max) peaks.push_back({v, r, c});
    }
  }
  std::stable_sort(peaks.begin(), peaks.end(),
                   [](const Peak& a, const Peak& b) { return a.vote > b.vote; });

  std::vector<CchCandidate> candidates;
  for (const Peak& peak : peaks) {
    if (static_cast<int>(candidates.size()) >= options.max_candidates) break;
    if (options.suppress_nested) {
      bool nested = false;
      for (const CchCandidate& c : candidates)
        nested |= peak.row >= c.row_begin && peak.row <= c.row_last && peak.col >= c.col_begin &&
                  peak.col <= c.col_last;
      if (nested) continue;
    }
    CchCandidate c;
    c.vote = peak.vote;
    c.peak_row = c.row_begin = c.row_last = peak.row;
    c.peak_col = c.col_begin = c.col_last = peak.col;
    // Grow by the side whose new cells have the best mean vote while it is >= phi * peak.
    while (true) {
      double best_mean = -1;
      int best_side = -1;
      const auto consider = [&](int side, int r0, int r1, int c0, int c1) {
        if (r0 < 0 || c0 < 0 || r1 >= votes.rows || c1 >= votes.cols) return;
        double sum = 0;
        for (int r = r0; r <= r1; ++r)
          for (int col = c0; col <= c1; ++col) sum += votes.at(r, col);
        const double mean = sum / ((r1 - r0 + 1) * (c1 - c0 + 1));
        if (mean > best_mean) best_mean = mean, best_side = side;
      };
      consider(0, c.row_begin - 1, c.row_begin - 1, c.col_begin, c.col_last);  // top
      consider(1, c.row_last + 1, c.row_last + 1, c.col_begin, c.col_last);    // bottom
      consider(2, c.row_begin, c.row_last, c.col_begin - 1, c.col_begin - 1);  // left
      consider(3, c.row_begin, c.row_last, c.col_last + 1, c.col_last + 1);    // right
      if (best_side < 0 || best_mean < options.phi * peak.vote) break;
      if (best_side == 0) --c.row_begin;
      if (best_side == 1) ++c.row_last;
      if (best_side == 2) --c.col_begin;
      if (best_side == 3) ++c.col_last;
    }
    const PixelRect first = votes.WindowAt(c.row_begin, c.col_begin);
    const PixelRect last = votes.WindowAt(c.row_last, c.col_last);
    c.window = {first.x_begin, last.x_end, first.y_begin, last.y_end};
    candidates.push_back(c);
  }
  return candidates;
}

double ObjectIntegrity(const PixelRect& window, const std::vector<uint8_t>& mask, int width,
                       int height) {
  EVALRUN_CHECK(mask.size() == static_cast<size_t>(width) * static_cast<size_t>(height),
                "one mask value per pixel expected");
  int64_t inside = 0, total = 0;
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = mask.data() + static_cast<size_t>(y) * width;
    const bool row_in = y >= window.y_begin && y < window.y_end;
    for (int x = 0; x < width; ++x) {
      if (row[x] == 0) continue;
      ++total;
      if (row_in && x >= window.x_begin && x < window.x_end) ++inside;
    }
  }
  if (total == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(inside) / static_cast<double>(total);
}

double WindowSize(const PixelRect& window, int width, int height) {
  EVALRUN_CHECK(width > 0 && height > 0, "an image of positive size expected");
  const PixelRect clipped{std::max(window.x_begin, 0), std::min(window.x_end, width),
                          std::max(window.y_begin, 0), std::min(window.y_end, height)};
  return static_cast<double>(clipped.area()) /
         (static_cast<double>(width) * static_cast<double>(height));
}

LocalisationScore ScoreLocalisation(const std::vector<PixelRect>& candidates_best_first,
                                    const std::vector<uint8_t>& mask, int width, int height,
                                    double min_integrity) {
  LocalisationScore score;
  for (size_t i = 0; i < candidates_best_first.size(); ++i) {
    const double integrity = ObjectIntegrity(candidates_best_first[i], mask, width, height);
    if (!(integrity >= min_integrity)) continue;
    score.located = true;
    score.window_rank = static_cast<int>(i) + 1;
    score.window_size = WindowSize(candidates_best_first[i], width, height);
    score.integrity = integrity;
    break;
  }
  return score;
}

LocalisationScore ScoreLocalisation(const std::vector<CchCandidate>& candidates_best_first,
                                    const std::vector<uint8_t>& mask, int width, int height,
                                    double min_integrity) {
  std::vector<PixelRect> windows;
  for (const CchCandidate& c : candidates_best_first) windows.push_back(c.window);
  return ScoreLocalisation(windows, mask, width, height, min_integrity);
}

namespace cch_internal {

template <>
CchSearchResult PaletteDescriptor<CchModel>::Search(
    size_t object, const RgbImageView& image, const std::vector<std::vector<float>>& references,
    const CchSearchOptions& options) const {
  return SearchCch(model_, object, image, references, options);
}

}  // namespace cch_internal

}  // namespace evalrun
