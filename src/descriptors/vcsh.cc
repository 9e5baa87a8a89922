#include "descriptors/vcsh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "descriptors/descriptor_common.h"

namespace evalrun {
namespace {

constexpr int kBinsPerFeature = 30;
constexpr int kFeatures = 4;
constexpr int kRegions = 8;
constexpr int kBinsPerRegion = kFeatures * kBinsPerFeature;  // 120
constexpr int kDimension = kRegions * kBinsPerRegion;        // 960
// Weights are accumulated as integers of 2^-24 (exact, so point order cannot change a bit): a
// uint64 bin holds 2^40 points' worth.
constexpr double kWeightUnit = 16777216.0;  // 2^24
constexpr uint32_t kWeightOne = 1u << 24;
// The centroid is summed in fixed point of 2^-32 m for the same reason; 20 m x 2^32 x 300,000
// points stays far below 2^63.
constexpr double kCoordinateUnit = 4294967296.0;  // 2^32
constexpr float kMinSpread = 1e-6f;               // metres: below it a distance is constant
constexpr float kDegreesPerRadian = static_cast<float>(180.0 / M_PI);

// What the binning pass needs of one point.
struct PointRecord {
  float d_p;
  float d_c;
  uint8_t alpha_bin;
  uint8_t beta_bin;
  uint8_t region[3];
  uint32_t weight[3];  // in units of 2^-24, summing to exactly 2^24
};

int AngleBin(float cosine, VcshAngleOver90 over_90) {
  cosine = std::clamp(cosine, -1.0f, 1.0f);
  if (over_90 == VcshAngleOver90::kFold) cosine = std::abs(cosine);
  const float degrees = std::acos(std::max(cosine, 0.0f)) * kDegreesPerRadian;  // clamp at 90
  return std::min(static_cast<int>(degrees * (kBinsPerFeature / 90.0f)), kBinsPerFeature - 1);
}

int DistanceBin(float d, float min, float spread) {
  if (spread < kMinSpread) return 0;
  return std::min(static_cast<int>(kBinsPerFeature * (d - min) / spread), kBinsPerFeature - 1);
}

class VcshDescriptor : public Descriptor {
 public:
  explicit VcshDescriptor(const VcshOptions& options) : options_(options) {}
  std::string_view name() const override { return "vcsh"; }
  bool uses_color() const override { return true; }
  size_t dimension() const override { return kDimension; }
  DistanceType default_distance() const override {
    return DistanceType::kChiSquare;
  }  // the paper's 3.4
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "vcsh";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    Signature signature;
    try {
      signature.histograms.push_back(ComputeVcshHistogram(observation.points, options_));
    } catch (const DescriptorError& e) {
      descriptors_internal::Fail(name(), observation, e.what());
    }
    return signature;
  }

 private:
  VcshOptions options_;
};

}  // namespace

VcshColourWeights ComputeVcshColourWeights(const Rgb8& rgb, const VcshOptions& options) {
  const int r = rgb[0], g = rgb[1], b = rgb[2];
  const int max = std::max({r, g, b});
  const int min = std::min({r, g, b});
  const int delta = max - min;
  const double value = max / 255.0;
  const double saturation = max == 0 ? 0.0 : static_cast<double>(delta) / max;
  double hue = 0;  // grey has no hue; its chromatic weight is 0 anyway (S = 0)
  if (delta > 0) {
    if (max == r) {
      hue = 60.0 * (g - b) / delta;
      if (hue < 0) hue += 360;
    } else if (max == g) {
      hue = 60.0 * (b - r) / delta + 120;
    } else {
      hue = 60.0 * (r - g) / delta + 240;
    }
  }
  const int u = std::min(static_cast<int>(hue / 60), 5);
  const double hue_weight_u = (60.0 * (u + 1) - hue) / 60;
  // S^(r (1/V)^r1): S = 0 (grey, black) gives 0, S = 1 gives 1 at any V.
  const double chromatic =
      saturation <= 0 ? 0.0 : std::pow(saturation, options.r * std::pow(1 / value, options.r1));
  VcshColourWeights out;
  out.region = {u, (u + 1) % 6, value < options.achromatic_split ? 6 : 7};
  out.weight = {hue_weight_u * chromatic, (1 - hue_weight_u) * chromatic, 1 - chromatic};
  return out;
}

std::vector<float> ComputeVcshHistogram(const PointSet& points, const VcshOptions& options) {
  const size_t n = points.size();
  if (n < 3) throw DescriptorError(std::to_string(n) + " points, at least 3 are needed");
  if (points.rgb.size() != n) throw DescriptorError("the points have no colours");
  if (!points.has_normals()) throw DescriptorError("the points have no normals");

  // Pass 1: the centroid, in exact fixed point.
  int64_t sum[3] = {0, 0, 0};
  for (const Eigen::Vector3f& p : points.xyz) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1000.0f)
      throw DescriptorError("a point has non-finite or implausible (> 1 km) coordinates");
    for (int i = 0; i < 3; ++i) sum[i] += std::llround(static_cast<double>(p[i]) * kCoordinateUnit);
  }
  const Eigen::Vector3f centroid(
      static_cast<float>(static_cast<double>(sum[0]) / kCoordinateUnit / static_cast<double>(n)),
      static_cast<float>(static_cast<double>(sum[1]) / kCoordinateUnit / static_cast<double>(n)),
      static_cast<float>(static_cast<double>(sum[2]) / kCoordinateUnit / static_cast<double>(n)));
  const Eigen::Vector3f to_viewpoint = points.viewpoint - centroid;
  const float viewpoint_distance = to_viewpoint.norm();
  if (!(viewpoint_distance > kMinSpread))
    throw DescriptorError("the viewpoint coincides with the centroid (no viewpoint direction)");
  const Eigen::Vector3f v = to_viewpoint / viewpoint_distance;

  // Pass 2: each point's features and colour weights, and the distances' ranges. The distance
  // bins need the patch's own min and max, so the points' records (28 bytes each, one
  // allocation per call, none per point) wait for pass 3; no point is visited twice for math.
  std::vector<PointRecord> records(n);
  float min_p = std::numeric_limits<float>::max(), max_p = 0;
  float min_c = std::numeric_limits<float>::max(), max_c = 0;
  const bool alpha_to_offset = options.alpha_reference == VcshAlphaReference::kNormalVsOffset;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f offset = points.xyz[i] - centroid;
    const float length = std::sqrt(offset.squaredNorm());
    const float normal_length = points.normals[i].norm();
    if (!(normal_length > 1e-6f) || !std::isfinite(normal_length))
      throw DescriptorError("a normal is zero or not finite");
    const Eigen::Vector3f normal = points.normals[i] / normal_length;
    // The centroid itself has no direction: its angles count as 90 degrees (cosine 0).
    const Eigen::Vector3f direction =
        length > 0 ? Eigen::Vector3f(offset / length) : Eigen::Vector3f::Zero();
    PointRecord& record = records[i];
    record.d_p = length;
    record.d_c = std::abs(normal.dot(offset));
    record.alpha_bin = static_cast<uint8_t>(
        AngleBin(alpha_to_offset ? normal.dot(direction) : normal.dot(v), options.angles_over_90));
    record.beta_bin = static_cast<uint8_t>(AngleBin(v.dot(direction), options.angles_over_90));
    min_p = std::min(min_p, record.d_p);
    max_p = std::max(max_p, record.d_p);
    min_c = std::min(min_c, record.d_c);
    max_c = std::max(max_c, record.d_c);

    const VcshColourWeights colour = ComputeVcshColourWeights(points.rgb[i], options);
    // Quantised so the three sum to exactly one unit.
    const uint32_t w0 = static_cast<uint32_t>(std::lround(colour.weight[0] * kWeightUnit));
    const uint32_t w1 = std::min(static_cast<uint32_t>(std::lround(colour.weight[1] * kWeightUnit)),
                                 kWeightOne - std::min(w0, kWeightOne));
    record.weight[0] = std::min(w0, kWeightOne);
    record.weight[1] = w1;
    record.weight[2] = kWeightOne - record.weight[0] - w1;
    for (int k = 0; k < 3; ++k) record.region[k] = static_cast<uint8_t>(colour.region[k]);
  }

  // Pass 3: binning (integers: exact).
  uint64_t bins[kDimension] = {};
  const float spread_p = max_p - min_p, spread_c = max_c - min_c;
  for (const PointRecord& record : records) {
    const int in[kFeatures] = {DistanceBin(record.d_p, min_p, spread_p),
                               DistanceBin(record.d_c, min_c, spread_c), record.alpha_bin,
                               record.beta_bin};
    for (int k = 0; k < 3; ++k) {
      uint64_t* region = bins + kBinsPerRegion * record.region[k];
      for (int f = 0; f < kFeatures; ++f) region[kBinsPerFeature * f + in[f]] += record.weight[k];
    }
  }
  std::vector<float> histogram(kDimension);
  const double scale = 1.0 / (kWeightUnit * static_cast<double>(n));
  for (int i = 0; i < kDimension; ++i)
    histogram[i] = static_cast<float>(static_cast<double>(bins[i]) * scale);
  return histogram;
}

std::unique_ptr<Descriptor> CreateVcsh(const VcshOptions& options) {
  options.Check();
  return std::make_unique<VcshDescriptor>(options);
}

}  // namespace evalrun
