#pragma once

// The HTML report's failure gallery: for each pipeline the trials that went worst, with
// thumbnails of what each saw and its estimate drawn beside the truth.

#include <cstddef>
#include <string>
#include <vector>

#include "runner/results.h"

namespace evalrun {

struct GalleryOptions {
  int per_row = 8;               // trials shown per pipeline (output.gallery)
  size_t max_bytes = 32u << 20;  // images stop once they hold this much (reported)
  int thumbnail_width = 240;     // pixels
};

struct GalleryTrial {
  const TrialRow* row = nullptr;
  std::string why;  // "took cube_red for sphere_red", "rotation error 41.0 deg", "failed: …"
  // Under the gallery's folder, empty when the trial could not be re-created or the size bound
  // was reached: the view's colour, depth (colour-mapped) and mask, and this row's overlay.
  std::string rgb, depth, mask, overlay;
};

struct Gallery {
  std::vector<std::vector<GalleryTrial>> rows;  // per descriptor, worst first
  size_t bytes = 0;                             // of the images written
  size_t trials_without_images = 0;             // size bound reached, or not re-creatable
  std::string note;                             // why images are missing, when they are
};

// Per descriptor (in `descriptors` order) its `per_row` worst trials of `rows`: a wrong answer
// first (failed, rejected, not found where the object was there, or another object: these by
// trial), then the largest rotation error, then translation error, among the recognised. Only the
// ranking; no images.
std::vector<std::vector<const TrialRow*>> WorstTrials(const std::vector<TrialRow>& rows,
                                                      const std::vector<std::string>& descriptors,
                                                      int per_row);

// WorstTrials with their pictures: each chosen test case is re-created once (RunViews, from
// the run's manifest; run from the folder the run was started in) and its thumbnails written
// to `out_folder`/g<trial>_{rgb,depth,mask}.png and g<trial>_<row>.png, until `max_bytes`.
// A run whose views cannot be re-created (whole-object observations, moved inputs) gets the
// gallery without images and the reason in `note`.
Gallery MakeGallery(const std::string& results_folder, const std::vector<TrialRow>& rows,
                    const std::vector<std::string>& descriptors, const std::string& out_folder,
                    const GalleryOptions& options);

}  // namespace evalrun
