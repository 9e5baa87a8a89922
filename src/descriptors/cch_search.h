#pragma once

// Localising an object in a scene image by CCH window search (Ekvall, Hoffmann, Kragic 2003,
// sec. III and III-A), and the paper's localisation metrics (its Table I).
//
// The image is normalised as a whole and quantised with the object's palette; a window of
// window_width x window_height pixels slides in steps of `stride` (at most half the window, so
// consecutive windows overlap by at least 50 %, as the paper requires); each window's match
// value mu = max over the object's reference histograms of the intersection (eq. 1) fills the
// vote matrix, one cell per window position. Every local maximum of the vote matrix starts a
// candidate window, which grows by one row or column of vote cells at a time (the side whose
// new cells have the highest average vote) while that average over the peak vote stays at or
// above phi (sec. III-A). Candidates are ranked by their peak vote, best first.
//
// Window histograms are sums of per-cell histograms (stride x stride cells, 2-D prefix sums over
// the cell grid), each cell holding the d_max pairs anchored at its pixels: a pair with both
// pixels inside the window counts from both ends, a pair reaching out of the window (its other
// pixel at most d_max - 1 px outside) from one, i.e. with half weight; after normalisation the
// histogram is the window's own d_max CCH up to those border pairs. This costs
// O(pixels K + windows K^2) instead of recounting O(window area d_max^2) pairs per window.
// The X-Y histogram baseline (xy_histogram.h) searches the same way (SearchXyHistogram).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "config/check.h"
#include "descriptors/cch.h"

namespace evalrun {

struct CchSearchOptions {
  int window_width = 64;  // pixels
  int window_height = 64;
  int stride = 16;  // pixels: 75 % overlap at the default window
  // The paper found similar results for phi in [0.3, 0.7]; 0.5, the middle, trades object
  // integrity (lower phi) against background in the window (higher phi) evenly.
  double phi = 0.5;
  int max_candidates = 10;
  // A local maximum inside an already grown, better candidate is the same object again.
  bool suppress_nested = true;

  template <class V>
  void VisitFields(V& v) {
    v("window_width", window_width, "search window width, pixels (a multiple of stride)");
    v("window_height", window_height, "search window height, pixels (a multiple of stride)");
    v("stride", stride, "window step, pixels; at most half the window (>= 50 % overlap)");
    v("phi", phi,
      "grow a candidate while the new border cells' mean vote / peak vote >= phi (the paper: "
      "similar for 0.3-0.7)");
    v("max_candidates", max_candidates, "candidate windows returned at most, best first");
    v("suppress_nested", suppress_nested,
      "skip a local maximum that lies inside a better candidate's grown window");
  }
  void Check() const;
};

// One vote per window position: window (row, col) covers
// [col stride, col stride + window_width) x [row stride, row stride + window_height).
struct CchVoteMatrix {
  int rows = 0, cols = 0;
  int stride = 0, window_width = 0, window_height = 0;
  std::vector<float> votes;  // row-major, rows * cols, match values in [0, 1]

  float at(int row, int col) const { return votes[static_cast<size_t>(row) * cols + col]; }
  PixelRect WindowAt(int row, int col) const {
    return {col * stride, col * stride + window_width, row * stride, row * stride + window_height};
  }
};

struct CchCandidate {
  PixelRect window;                // the grown window, pixels
  double vote = 0;                 // the peak's match value (the rank key)
  int peak_row = 0, peak_col = 0;  // the local maximum in the vote matrix
  // The grown range of vote cells, inclusive.
  int row_begin = 0, row_last = 0, col_begin = 0, col_last = 0;
};

struct CchSearchResult {
  CchVoteMatrix votes;
  std::vector<CchCandidate> candidates;  // best first
};

// Searches `image` for `object` (an index of `model`'s palettes) with `references`: the object's
// training signatures (full CCH signatures or their block `object`; the paper uses one or two,
// front and back). Pure colour CCHs only (distance_bins 1). Throws DescriptorError when the
// image is smaller than the window, and std::invalid_argument on no references, ones of the
// wrong size, distance bins, or an image past 2^31 / (2 d_max - 1)^2 pixels (5.9 Mpx at
// d_max 10).
CchSearchResult SearchCch(const CchModel& model, size_t object, const RgbImageView& image,
                          const std::vector<std::vector<float>>& references,
                          const CchSearchOptions& options = {});

// The vote-matrix part on its own: local maxima (a cell no 8-neighbour beats, the first in
// raster order among equals, vote > 0), grown and ranked as the header comment says.
std::vector<CchCandidate> CandidateWindows(const CchVoteMatrix& votes,
                                           const CchSearchOptions& options);

// --- Table I metrics (pure functions; `mask` width * height, nonzero = the object's pixels) ---

// INT, object integrity: the fraction of the object's pixels inside `window`, in [0, 1]
// (higher is better; the paper's CCH rows: 0.59-0.84). NaN when the mask is empty.
double ObjectIntegrity(const PixelRect& window, const std::vector<uint8_t>& mask, int width,
                       int height);

// WINSZ, window size: window area (clipped to the image) / image area, in [0, 1] (lower is
// better, less background; the paper reports it in percent: CCH 2.4-3.6 %). Only comparable
// between methods on the same images, as the paper says.
double WindowSize(const PixelRect& window, int width, int height);

// The paper's "a candidate window contains the object": at least `min_integrity` of the
// object's pixels inside it. The paper's located objects keep 59-84 % on average and "in some
// cases only 40 %", so the default is 0.4.
constexpr double kDefaultMinIntegrity = 0.4;

struct LocalisationScore {
  bool located = false;  // LOC: some candidate contains the object (higher rate is better)
  // WINNR: 1-based rank of the first candidate that contains it (lower is better; the paper's
  // CCH: 1.0-1.3); 0 when none does.
  int window_rank = 0;
  // WINSZ and INT of that candidate; NaN when none contains the object.
  double window_size = std::numeric_limits<double>::quiet_NaN();
  double integrity = std::numeric_limits<double>::quiet_NaN();
};

// LOC, WINNR, WINSZ and INT of ranked candidate windows (best first) against the object's mask.
LocalisationScore ScoreLocalisation(const std::vector<PixelRect>& candidates_best_first,
                                    const std::vector<uint8_t>& mask, int width, int height,
                                    double min_integrity = kDefaultMinIntegrity);
LocalisationScore ScoreLocalisation(const std::vector<CchCandidate>& candidates_best_first,
                                    const std::vector<uint8_t>& mask, int width, int height,
                                    double min_integrity = kDefaultMinIntegrity);

namespace cch_search_internal {

// The vote matrix geometry of a width x height image, votes 0. Throws DescriptorError when
// the image is smaller than one window.
CchVoteMatrix EmptyVoteMatrix(int width, int height, const CchSearchOptions& options);

// Block `object` of each reference (a full signature of `objects` blocks of `block_size` bins,
// or one block). Throws std::invalid_argument "<search>: ..." on an object out of range, no
// references, or one of another size.
std::vector<std::vector<float>> ReferenceBlocks(const std::vector<std::vector<float>>& references,
                                                size_t object, size_t block_size, size_t objects,
                                                const std::string& search);

// A window's vote: its best intersection with the reference blocks (eq. 1), 0 for none.
float BestVote(const std::vector<float>& window, const std::vector<std::vector<float>>& blocks);

}  // namespace cch_search_internal

}  // namespace evalrun
