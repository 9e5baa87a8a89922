#pragma once

// The image-based parts of a trial (Ekvall, Hoffmann and Kragic, "Object recognition and pose
// estimation for robotic manipulation using color cooccurrence histograms", IROS 2003):
// localisation of the object in the test image by a CCH window search, scored as the paper's
// Table I, and the yaw vote over the training images (pose.initial "yaw_vote").

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/fields.h"
#include "descriptors/cch_search.h"
#include "descriptors/descriptor.h"
#include "geometry/pose.h"
#include "match/database.h"
#include "pose/estimate.h"
#include "pose/yaw_vote.h"
#include "render/renderer.h"

namespace evalrun {

// The experiment's "localisation" block: for descriptor rows that can search an image (cch,
// xy_histogram), each test view's true object is searched for and the candidate windows scored
// (the paper's Table I searches every object in every image). Rows that failed before the
// search (no object points, a descriptor error) keep loc -1 and stay out of the rate.
struct LocalisationOptions {
  bool enabled = false;
  CchSearchOptions search;
  // A window "contains" the object when it holds this share of its pixels; the paper's lowest
  // INT among the objects it counted as found is 0.4.
  double min_integrity = kDefaultMinIntegrity;
  // Training signatures of the object used as references (evenly strided over its views);
  // the paper used one or two (front and back). 0: all.
  int references = 8;
  // What pose.initial "yaw_vote" describes: the best candidate's peak window (the window
  // position that voted highest, before growing), its grown window (more of the object, more
  // background), the grown window's pixels at the object's depth (the window segmented by the
  // depth image: within the predicted object's bounding radius of the peak window's median
  // depth), or the object's mask pixels (segmentation given).
  enum class YawQuery { kPeakWindow, kGrownWindow, kDepthWindow, kMask };
  YawQuery yaw_query = YawQuery::kPeakWindow;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled,
      "search each test image for its object (cch and xy_histogram rows) and score the windows "
      "as the CCH paper's Table I: loc, winnr, winsz, int in trials.csv");
    v("search", search, "the sliding-window search");
    v("min_integrity", min_integrity,
      "a window contains the object when it holds this share of the object's pixels");
    v("references", references,
      "training views of the object whose histograms vote (evenly strided; 0: all)");
    v("yaw_query", yaw_query,
      "what pose.initial yaw_vote describes: the best candidate's peak window, its grown window, "
      "its grown window's pixels at the object's depth (RGB-D), or the object's mask pixels",
      {{"peak_window", YawQuery::kPeakWindow},
       {"grown_window", YawQuery::kGrownWindow},
       {"depth_window", YawQuery::kDepthWindow},
       {"mask", YawQuery::kMask}});
  }
  void Check() const;
};

struct LocalisationOutcome {
  LocalisationScore score;  // against the view's mask
  // The best candidate's grown window and the window at its peak, if there is a candidate.
  std::optional<PixelRect> top_window, peak_window;
  double ms = 0;
};

// Searches `view` for `object_id` with `descriptor` (cch or xy_histogram) and the object's
// training signatures in `database` (database object index `object`), and scores the
// candidates against the view's mask (meaningful when `object_id` is the view's object).
// nullopt when the descriptor cannot search images. Throws DescriptorError when the search
// cannot run (an image smaller than the window).
std::optional<LocalisationOutcome> LocaliseObject(const Descriptor& descriptor,
                                                  const Database& database, int32_t object,
                                                  const std::string& object_id,
                                                  const RenderedView& view,
                                                  const LocalisationOptions& options);

// The histogram of `window` for `object_id` alone (its block; zeros in the others), as long as
// the descriptor's signatures: what the yaw vote compares with that object's training views
// when the object was found by the window search rather than given by a mask.
std::vector<float> WindowSignatureFor(const Descriptor& descriptor, const RenderedView& view,
                                      const PixelRect& window, const std::string& object_id);

// The same over the pixels of `window` whose depth is within band_m of the median depth of the
// pixels with depth in `peak` (the window search's best position, on the object): the depth
// image cuts the background and what stands in front or behind out of the window. Every
// object's block, normalised over those pixels, like a mask query. nullopt when the peak has
// no depth or fewer than 2 pixels are left (the search found no object there: the caller
// describes the window as it is).
std::optional<std::vector<float>> DepthWindowSignatureFor(const Descriptor& descriptor,
                                                          const RenderedView& view,
                                                          const PixelRect& window,
                                                          const PixelRect& peak, double band_m);

// The yaw of a camera about the model's vertical (z) axis: the azimuth of its centre in the
// model frame, radians.
double CameraYaw(const Pose& cam_from_model);

// `cam_from_model` as seen by a camera turned about the model's z axis from yaw `from` to yaw
// `to` (radians): R Rz(from - to), the translation unchanged.
Pose TurnedToYaw(const Pose& cam_from_model, double from, double to);

struct YawPose {
  Pose cam_from_model;
  YawEstimate estimate;
};

// The yaw vote (the CCH paper, section IV-C) over the training views of `object`: mu_i is the
// histogram intersection of `query` with each view's entry, alpha_i its camera yaw. The pose is
// the best-matching view's, turned to the estimated yaw (the camera turned about the model's
// vertical sees the turned object as before, so its visible centroid keeps its camera-frame
// place), then shifted to put that centroid on `observed_centroid_cam`. Throws DescriptorError when
// the object has no training entry or the match values are all equal (no estimate).
YawPose EstimateYawPose(const Database& database,
                        const std::vector<std::vector<TrainingView>>& views, int32_t object,
                        const std::vector<float>& query,
                        const Eigen::Vector3f& observed_centroid_cam,
                        const YawVoteOptions& options);

}  // namespace evalrun
