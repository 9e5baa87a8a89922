#include "report/gallery.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "report/pose_overlay.h"
#include "report/show_trial.h"
#include "report/thumbnails.h"
#include "runner/test_source.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

// Not found is right in a scene without the objects (ScoreAbsence marks it correct).
bool Wrong(const TrialRow& row) {
  return !row.correct || row.status == TrialStatus::kFailed || row.status == TrialStatus::kRejected;
}

// What went wrong, in a few words.
std::string Why(const TrialRow& row) {
  if (row.status == TrialStatus::kFailed || row.status == TrialStatus::kRejected)
    return fmt::format("{}{}{}", StatusName(row.status), row.message.empty() ? "" : ": ",
                       row.message);
  if (row.status == TrialStatus::kNotFound) return row.correct ? "not here: right" : "not found";
  if (!row.correct)
    return fmt::format("took {} for {}",
                       row.predicted_object.empty() ? "nothing" : row.predicted_object, row.object);
  if (std::isnan(row.rot_err_deg)) return "no pose";
  return fmt::format("rotation error {:.1f} deg, translation error {:.1f} mm", row.rot_err_deg,
                     row.trans_err_mm);
}

double OrZero(double value) { return std::isnan(value) ? 0 : value; }

}  // namespace

std::vector<std::vector<const TrialRow*>> WorstTrials(const std::vector<TrialRow>& rows,
                                                      const std::vector<std::string>& descriptors,
                                                      int per_row) {
  std::map<std::string, size_t> index;
  for (size_t d = 0; d < descriptors.size(); ++d) index[descriptors[d]] = d;
  std::vector<std::vector<const TrialRow*>> worst(descriptors.size());
  for (const TrialRow& row : rows) {
    if (row.detection || row.status == TrialStatus::kUnscored) continue;
    const auto found = index.find(row.descriptor);
    if (found != index.end()) worst[found->second].push_back(&row);
  }
  const auto worse = [](const TrialRow* a, const TrialRow* b) {
    if (Wrong(*a) != Wrong(*b)) return Wrong(*a);
    if (!Wrong(*a)) {
      if (OrZero(a->rot_err_deg) != OrZero(b->rot_err_deg))
        return OrZero(a->rot_err_deg) > OrZero(b->rot_err_deg);
      if (OrZero(a->trans_err_mm) != OrZero(b->trans_err_mm))
        return OrZero(a->trans_err_mm) > OrZero(b->trans_err_mm);
    }
    return a->trial < b->trial;
  };
  for (auto& list : worst) {
    const size_t keep = std::min(list.size(), static_cast<size_t>(std::max(0, per_row)));
    std::partial_sort(list.begin(), list.begin() + static_cast<long>(keep), list.end(), worse);
    list.resize(keep);
  }
  return worst;
}

Gallery MakeGallery(const std::string& results_folder, const std::vector<TrialRow>& rows,
                    const std::vector<std::string>& descriptors, const std::string& out_folder,
                    const GalleryOptions& options) {
  Gallery gallery;
  const std::vector<std::vector<const TrialRow*>> worst =
      WorstTrials(rows, descriptors, options.per_row);
  std::map<int64_t, std::vector<GalleryTrial*>> by_trial;  // re-create each test case once
  gallery.rows.resize(worst.size());
  for (size_t d = 0; d < worst.size(); ++d)
    for (const TrialRow* row : worst[d])
      gallery.rows[d].push_back({row, Why(*row), "", "", "", ""});
  for (auto& list : gallery.rows)
    for (GalleryTrial& entry : list) by_trial[entry.row->trial].push_back(&entry);
  if (by_trial.empty()) return gallery;

  std::unique_ptr<RunViews> views;
  try {
    views = std::make_unique<RunViews>(results_folder);
  } catch (const InputError& e) {
    gallery.note =
        std::string("no images: the run's views cannot be re-created here (") + e.what() + ")";
  }
  const int width = options.thumbnail_width;
  for (auto& [trial, entries] : by_trial) {
    if (!views || gallery.bytes >= options.max_bytes) {
      gallery.trials_without_images += entries.size();
      continue;
    }
    try {
      const PreparedCase& prepared = views->Prepare(trial);
      const RenderedView* view = TestView(prepared);
      if (view == nullptr) {
        gallery.trials_without_images += entries.size();
        gallery.note = "no images for whole-object observations (test.sampler \"surface\")";
        continue;
      }
      const std::string stem = fmt::format("g{}", trial);
      const Crop crop = CropAround(view->x_begin, view->x_end, view->y_begin, view->y_end,
                                   view->width(), view->height());
      gallery.bytes += WriteRgbThumbnail(PathInside(out_folder, stem + "_rgb.png"), view->width(),
                                         view->height(), view->rgb, crop, width);
      gallery.bytes += WriteDepthThumbnail(PathInside(out_folder, stem + "_depth.png"),
                                           view->width(), view->height(), view->depth, crop, width);
      gallery.bytes += WriteMaskThumbnail(PathInside(out_folder, stem + "_mask.png"), view->width(),
                                          view->height(), view->mask, crop, width);
      for (GalleryTrial* entry : entries) {
        entry->rgb = stem + "_rgb.png";
        entry->depth = stem + "_depth.png";
        entry->mask = stem + "_mask.png";
        // No labels: the card says what each outline is, and a label would not survive the
        // thumbnail's scale.
        std::vector<OverlayPose> poses = views->Poses(*entry->row, prepared);
        for (OverlayPose& pose : poses) pose.label.clear();
        std::vector<uint8_t> drawn = view->rgb;
        DrawPoseOverlay(view->intrinsics, poses, &drawn);
        entry->overlay = fmt::format("{}_{}.png", stem, SafeFileName(entry->row->descriptor));
        gallery.bytes += WriteRgbThumbnail(PathInside(out_folder, entry->overlay), view->width(),
                                           view->height(), drawn, crop, width);
      }
    } catch (const InputError& e) {
      gallery.trials_without_images += entries.size();
      gallery.note = e.what();
    }
  }
  if (gallery.bytes >= options.max_bytes && gallery.trials_without_images > 0 &&
      gallery.note.empty())
    gallery.note = fmt::format("images stopped at {:.1f} MB (the gallery's bound)",
                               static_cast<double>(options.max_bytes) / (1 << 20));
  return gallery;
}

}  // namespace evalrun
