#include "runner/image_trials.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "config/check.h"
#include "descriptors/cch_search.h"
#include "descriptors/image_search.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// The database entries of `object`, in view order.
std::vector<size_t> EntriesOf(const Database& database, int32_t object) {
  std::vector<size_t> entries;
  for (size_t e = 0; e < database.size(); ++e)
    if (database.label(e).object == object) entries.push_back(e);
  return entries;
}

}  // namespace

void LocalisationOptions::Check() const {
  search.Check();
  CheckRange("min_integrity", min_integrity, 0, 1);
  CheckRange("references", references, 0, 1e6);
}

std::optional<LocalisationOutcome> LocaliseObject(const Descriptor& descriptor,
                                                  const Database& database, int32_t object,
                                                  const std::string& object_id,
                                                  const RenderedView& view,
                                                  const LocalisationOptions& options) {
  const ImageSearch* search = descriptor.image_search();
  if (search == nullptr) return std::nullopt;
  const std::optional<size_t> palette = search->ObjectIndex(object_id);
  if (!palette) throw DescriptorError("no palette was fitted for " + object_id);
  const std::vector<size_t> entries = EntriesOf(database, object);
  if (entries.empty())
    throw DescriptorError("no training view of " + object_id + " to search with");
  const size_t wanted = options.references == 0
                            ? entries.size()
                            : std::min(entries.size(), static_cast<size_t>(options.references));
  std::vector<std::vector<float>> references;
  for (size_t k = 0; k < wanted; ++k) {
    const Bins bins = database.histogram(entries[k * entries.size() / wanted]);
    references.emplace_back(bins.data, bins.data + bins.size);
  }
  Timer timer;
  const RgbImageView image = ImageOf(view);
  const CchSearchResult result = search->Search(*palette, image, references, options.search);
  LocalisationOutcome outcome;
  outcome.score = ScoreLocalisation(result.candidates, view.mask, view.width(), view.height(),
                                    options.min_integrity);
  if (!result.candidates.empty()) {
    const CchCandidate& best = result.candidates.front();
    outcome.top_window = best.window;
    outcome.peak_window = result.votes.WindowAt(best.peak_row, best.peak_col);
  }
  outcome.ms = timer.ElapsedMs();
  return outcome;
}

std::vector<float> WindowSignatureFor(const Descriptor& descriptor, const RenderedView& view,
                                      const PixelRect& window, const std::string& object_id) {
  const ImageSearch* search = descriptor.image_search();
  if (search == nullptr)
    throw DescriptorError("only image-search descriptors (cch, xy_histogram) describe windows");
  const std::optional<size_t> object = search->ObjectIndex(object_id);
  if (!object) throw DescriptorError("no palette was fitted for " + object_id);
  return search->WindowSignature(ImageOf(view), window, *object);
}

std::optional<std::vector<float>> DepthWindowSignatureFor(const Descriptor& descriptor,
                                                          const RenderedView& view,
                                                          const PixelRect& window,
                                                          const PixelRect& peak, double band_m) {
  const ImageSearch* search = descriptor.image_search();
  if (search == nullptr)
    throw DescriptorError("only image-search descriptors (cch, xy_histogram) describe windows");
  const int width = view.width(), height = view.height();
  const auto clip = [&](const PixelRect& r) {
    return PixelRect{std::max(r.x_begin, 0), std::min(r.x_end, width), std::max(r.y_begin, 0),
                     std::min(r.y_end, height)};
  };
  const PixelRect at = clip(peak), crop = clip(window);
  std::vector<float> depths;
  for (int y = at.y_begin; y < at.y_end; ++y)
    for (int x = at.x_begin; x < at.x_end; ++x) {
      const float z = view.depth[static_cast<size_t>(y) * width + x];
      if (z > 0) depths.push_back(z);
    }
  if (depths.empty()) return std::nullopt;
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                   depths.end());
  const double median = depths[depths.size() / 2];
  // The window as a view of its own, its mask the pixels at the object's depth.
  thread_local RenderedView cut;
  cut.intrinsics = view.intrinsics;
  cut.intrinsics.width = crop.width();
  cut.intrinsics.height = crop.height();
  cut.intrinsics.cx -= crop.x_begin;
  cut.intrinsics.cy -= crop.y_begin;
  const size_t pixels = static_cast<size_t>(std::max(crop.width(), 0)) *
                        static_cast<size_t>(std::max(crop.height(), 0));
  cut.rgb.resize(3 * pixels);
  cut.depth.resize(pixels);
  cut.mask.assign(pixels, 0);
  size_t kept = 0, i = 0;
  for (int y = crop.y_begin; y < crop.y_end; ++y)
    for (int x = crop.x_begin; x < crop.x_end; ++x, ++i) {
      const size_t source = static_cast<size_t>(y) * width + x;
      const float z = view.depth[source];
      std::copy_n(&view.rgb[3 * source], 3, &cut.rgb[3 * i]);
      cut.depth[i] = z;
      if (z > 0 && std::abs(z - median) <= band_m) {
        cut.mask[i] = 255;
        ++kept;
      }
    }
  if (kept < 2) return std::nullopt;
  return search->MaskQuerySignature(cut);
}

double CameraYaw(const Pose& cam_from_model) {
  const Eigen::Vector3d centre = cam_from_model.Inverse().translation;
  return std::atan2(centre.y(), centre.x());
}

Pose TurnedToYaw(const Pose& cam_from_model, double from, double to) {
  // A camera turned by d about the model's z sees the model turned by -d.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(from - to, Eigen::Vector3d::UnitZ()).matrix();
  return Pose(cam_from_model.rotation * turn, cam_from_model.translation);
}

YawPose EstimateYawPose(const Database& database,
                        const std::vector<std::vector<TrainingView>>& views, int32_t object,
                        const std::vector<float>& query,
                        const Eigen::Vector3f& observed_centroid_cam,
                        const YawVoteOptions& options) {
  const std::vector<size_t> entries = EntriesOf(database, object);
  if (entries.empty()) throw DescriptorError("yaw vote: the object has no training entry");
  std::vector<double> match, yaw;
  size_t best = entries.front();
  double best_match = -1;
  for (size_t e : entries) {
    const Bins bins = database.histogram(e);
    if (bins.size != query.size())
      throw DescriptorError("yaw vote: the query and the database differ in size");
    const double mu = HistogramIntersection(query.data(), bins.data, bins.size);
    const TrainingView& view = views[static_cast<size_t>(object)][database.label(e).view];
    match.push_back(mu);
    yaw.push_back(CameraYaw(view.cam_from_model));
    if (mu > best_match) {
      best_match = mu;
      best = e;
    }
  }
  YawPose result;
  result.estimate = EstimateYaw(match, yaw, options);
  if (std::isnan(result.estimate.confidence))
    throw DescriptorError("yaw vote: every training view matches equally (no estimate)");
  const TrainingView& base = views[static_cast<size_t>(object)][database.label(best).view];
  const Pose turned = TurnedToYaw(base.cam_from_model, CameraYaw(base.cam_from_model),
                                  result.estimate.best.yaw_rad);
  // The turned camera sees the turned object as the base camera saw the base one, visible
  // centroid included (at base.centroid_cam): shift that onto the observed centroid.
  result.cam_from_model =
      Pose(turned.rotation, base.cam_from_model.translation +
                                (observed_centroid_cam - base.centroid_cam).cast<double>());
  return result;
}

}  // namespace evalrun
