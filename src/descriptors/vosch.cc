#include "descriptors/vosch.h"

#include <algorithm>
#include <string>

#include "descriptors/c3hlac.h"
#include "descriptors/descriptor_common.h"
#include "descriptors/grsd2.h"
#include "descriptors/voxel_grid.h"

namespace evalrun {

void VoschOptions::Check() const {
  Grsd2Options shape;
  shape.voxel_size = voxel_size;
  shape.normal_radius = normal_radius;
  shape.subdivisions = subdivisions;
  shape.plane_radius = plane_radius;
  shape.Check();
  C3HlacOptions colour;
  colour.voxel_size = voxel_size;
  colour.thresholds = thresholds;
  colour.Check();
}

namespace {

class VoschDescriptor : public Descriptor {
 public:
  VoschDescriptor(const VoschOptions& options, bool concatenated)
      : options_(options), concatenated_(concatenated) {}
  std::string_view name() const override { return concatenated_ ? "convosch" : "vosch"; }
  bool uses_color() const override { return true; }
  size_t dimension() const override { return concatenated_ ? 1001 : 137; }
  // Non-negative bins spanning orders of magnitude (GRSD2's free-space counts, C3-HLAC's
  // first-order sums, mostly-zero binarised blocks): chi-squared weighs each difference by the
  // bin's size. The paper classifies with LSM and SVM after bin-wise scaling
  // (src/match/classifier.h); this is the nearest-neighbour baseline's distance.
  DistanceType default_distance() const override { return DistanceType::kChiSquare; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = std::string(name());
    return json;
  }
  bool learns_from_training() const override { return options_.otsu; }
  std::shared_ptr<const Descriptor> Fit(
      const std::vector<const Observation*>& training) const override {
    VoschOptions fitted = options_;
    fitted.thresholds = FittedThresholds(training, options_.voxel_size);
    fitted.otsu = false;
    return std::make_shared<VoschDescriptor>(fitted, concatenated_);
  }
  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, options_.normal_radius == 0);
    if (observation.points.rgb.size() != observation.points.size())
      descriptors_internal::Fail(name(), observation, "the points have no colours");
    const vosch_internal::VoxelGrid grid =
        vosch_internal::ObservationGrid(name(), observation, options_.voxel_size);
    Signature signature;
    std::vector<float>& histogram = signature.histograms.emplace_back(
        vosch_internal::Grsd2Histogram(grid, vosch_internal::ObservationClasses(
                                                 name(), observation, grid, options_.normal_radius,
                                                 options_.subdivisions, options_.plane_radius)));
    const std::vector<float> colour =
        vosch_internal::C3HlacHistogram(grid, options_.thresholds, concatenated_ ? 981 : 117);
    histogram.insert(histogram.end(), colour.begin(), colour.end());
    if (concatenated_) {
      // All bins are non-negative and GRSD2 counts 26 neighbours per voxel, so the largest bin
      // is positive.
      const float largest = *std::max_element(histogram.begin(), histogram.end());
      for (float& value : histogram) value /= largest;
    }
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  VoschOptions options_;
  bool concatenated_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateVosch(const VoschOptions& options) {
  options.Check();
  return std::make_unique<VoschDescriptor>(options, false);
}

std::unique_ptr<Descriptor> CreateConvosch(const ConvoschOptions& options) {
  options.Check();
  return std::make_unique<VoschDescriptor>(options, true);
}

}  // namespace evalrun
