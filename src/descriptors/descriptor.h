#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/document.h"
#include "config/fields.h"
#include "geometry/pose.h"
#include "histogram/distance.h"
#include "preprocess/point_set.h"
#include "render/renderer.h"

namespace evalrun {

// One view as every descriptor sees it: the segmented object's points with normals (computed
// once and shared by all descriptors) and, for image descriptors (CCH), the view itself.
struct Observation {
  PointSet points;                     // camera frame, metres; normals set
  const RenderedView* view = nullptr;  // rgb, depth, mask, intrinsics; null for cloud-only input
  std::string id;                      // "object/view", for error messages
  // Set on training views only: the object they show. Descriptors that learn per-object
  // parameters (CCH's palettes) describe a training view of object o differently from a
  // test view, whose object is what they must find.
  std::string training_object;
};

// What a descriptor computes for one observation. Global descriptors give one histogram;
// OUR-CVFH gives one per semi-global reference frame (SGURF). `frames[i]` belongs to
// `histograms[i]` when present: cam_from_frame, the frame's pose in the observation's camera
// frame (pose alignment of two views: cam_from_model = cam_from_frame_scene *
// frame_from_cam_train * train_cam_from_model).
struct Signature {
  std::vector<std::vector<float>> histograms;
  std::vector<Pose> frames;       // empty, or one per histogram
  std::vector<bool> frame_valid;  // per frame: false where the frame could not be built

  bool empty() const { return histograms.empty(); }
};

// A descriptor: created by name from the registry with its options, then used read-only.
// Compute must be const, re-entrant and thread-safe (one descriptor, many trial threads), and
// deterministic: any randomness comes from a seed derived from the observation's content, never
// from a global generator or the clock (PCL's ESF calls srand(time()): not through this).
class ImageSearch;  // descriptors/image_search.h

class Descriptor {
 public:
  virtual ~Descriptor() = default;
  virtual std::string_view name() const = 0;
  // Bins per histogram.
  virtual size_t dimension() const = 0;
  // The distance its paper matches with (the matcher's default for its rows).
  virtual DistanceType default_distance() const = 0;
  // Throws DescriptorError (a recorded trial failure, not a crash) when the observation cannot
  // be described, e.g. fewer points than the descriptor needs.
  virtual Signature Compute(const Observation& observation) const = 0;
  // Options as JSON, for cache keys and manifest.json.
  virtual nlohmann::json options() const = 0;

  // Descriptors with parameters learned from the training set (C3-HLAC's binarisation
  // thresholds, chosen by Otsu's method over the training colours) say so here; the runner then
  // calls Fit once with a strided sample of the training observations of every object before
  // describing any view, and uses the fitted descriptor for training and testing alike. Its
  // options() must hold what was learned, so that CreateDescriptor(options()) rebuilds it (the
  // training cache stores them).
  virtual bool learns_from_training() const { return false; }
  // Reads point or pixel colours: a scan without colour cannot be described (real PCD input).
  virtual bool uses_color() const { return false; }
  virtual std::shared_ptr<const Descriptor> Fit(
      const std::vector<const Observation*>& training) const {
    (void)training;
    return nullptr;
  }
  // Descriptors that can search a whole image for an object (cch, xy_histogram) return that
  // capability here (alive as long as the descriptor); null for the others.
  virtual const ImageSearch* image_search() const { return nullptr; }
};

// A per-trial failure: recorded with status and message, never stops a run.
class DescriptorError : public std::runtime_error {
 public:
  explicit DescriptorError(const std::string& message) : std::runtime_error(message) {}
};

// Creates a descriptor from a config entry {"type": "esf", ...its options}. `key_path` (e.g.
// "descriptors[2]") and `document` name the config in errors; an unknown type is an InputError
// listing the known ones.
std::unique_ptr<Descriptor> CreateDescriptor(const nlohmann::json& spec,
                                             const std::string& key_path, const Document& document);

// The same from JSON that did not come from a file (a cache's record); errors name "(inline)".
std::unique_ptr<Descriptor> CreateDescriptor(const nlohmann::json& spec);

// The registered type names, sorted.
std::vector<std::string> DescriptorNames();

// The documented options of descriptor `type` (for `evalrun list options`), keys prefixed with
// `prefix`; throws InputError listing the known types when `type` is unknown.
std::vector<FieldDoc> DescriptorOptionDocs(const std::string& type, const std::string& prefix = "");

}  // namespace evalrun
