#include "descriptors/c3hlac.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "descriptors/descriptor_common.h"
#include "descriptors/voxel_grid.h"

namespace evalrun {
namespace vosch_internal {

namespace {

using Vector6 = std::array<double, 6>;

void AddOuter(const Vector6& a, const Vector6& b, double* out36) {
  for (int k = 0; k < 6; ++k) {
    for (int l = 0; l < 6; ++l) out36[6 * k + l] += a[k] * b[l];
  }
}

}  // namespace

std::vector<float> C3HlacHistogram(const VoxelGrid& grid, const Eigen::Vector3d& thresholds,
                                   int form, const ReferenceMask* reference) {
  if (form != 117 && form != 981) throw std::invalid_argument("C3HlacHistogram: form 117 or 981");
  if (reference != nullptr && reference->size() != grid.size())
    throw std::invalid_argument("C3HlacHistogram: one flag per voxel expected");
  const size_t n = grid.size();
  std::vector<Vector6> real(n), binary(n);
  for (size_t v = 0; v < n; ++v) {
    for (int ch = 0; ch < 3; ++ch) {
      const double value = grid.colours[v][ch];
      const double angle = value * M_PI / 510;
      real[v][2 * ch] = 255 * std::sin(angle);
      real[v][2 * ch + 1] = 255 * std::cos(angle);
      const double bit = value > thresholds[ch] ? 1 : 0;
      binary[v][2 * ch] = bit;
      binary[v][2 * ch + 1] = 1 - bit;
    }
  }
  const int blocks = form == 117 ? 1 : 13;
  // Per half (real, binarised): first order, the neighbour blocks, the self products.
  struct Sums {
    double first[6] = {};
    double neighbour[13][36] = {};
    double self[36] = {};
  };
  Sums sums[2];
  const std::vector<Vector6>* vectors[2] = {&real, &binary};
  for (size_t v = 0; v < n; ++v) {
    if (reference != nullptr && !(*reference)[v]) continue;
    for (int half = 0; half < 2; ++half) {
      const std::vector<Vector6>& f = *vectors[half];
      Sums& s = sums[half];
      for (int k = 0; k < 6; ++k) s.first[k] += f[v][k];
      AddOuter(f[v], f[v], s.self);
      if (blocks == 1) {
        // sum_i f(x) f(x + a_i)^T = f(x) (sum_i f(x + a_i))^T: one product per voxel.
        Vector6 around = {};
        for (int i = 0; i < 13; ++i) {
          const int32_t u = grid.neighbours[v][i];
          if (u < 0) continue;
          for (int k = 0; k < 6; ++k) around[k] += f[u][k];
        }
        AddOuter(f[v], around, s.neighbour[0]);
      } else {
        for (int i = 0; i < 13; ++i) {
          const int32_t u = grid.neighbours[v][i];
          if (u >= 0) AddOuter(f[v], f[u], s.neighbour[i]);
        }
      }
    }
  }

  std::vector<float> histogram;
  histogram.reserve(static_cast<size_t>(form));
  const auto emit = [&](double value) { histogram.push_back(static_cast<float>(value)); };
  // Real half: ÷255 for the sums, ÷65025 for the products (÷13 more for the 117 form's pooled
  // neighbours).
  const Sums& r = sums[0];
  const double neighbour_scale = blocks == 1 ? 65025.0 * 13 : 65025.0;
  for (double value : r.first) emit(value / 255);
  for (int i = 0; i < blocks; ++i) {
    for (double value : r.neighbour[i]) emit(value / neighbour_scale);
  }
  for (int k = 0; k < 6; ++k) {
    for (int l = k; l < 6; ++l) emit(r.self[6 * k + l] / 65025);
  }
  // Binarised half: the 117 form divides the pooled neighbours by 13, the 981 form is unscaled.
  const Sums& b = sums[1];
  for (double value : b.first) emit(value);
  for (int i = 0; i < blocks; ++i) {
    for (double value : b.neighbour[i]) emit(blocks == 1 ? value / 13 : value);
  }
  for (int p = 0; p < 3; ++p) {
    for (int q = p + 1; q < 3; ++q) {
      for (int s = 0; s < 2; ++s) {
        for (int t = 0; t < 2; ++t) emit(b.self[6 * (2 * p + s) + 2 * q + t]);
      }
    }
  }
  return histogram;
}

}  // namespace vosch_internal

void C3HlacOptions::Check() const {
  CheckRange("voxel_size", voxel_size, 0.001, 1);
  if (!(thresholds.array() >= 0).all() || !(thresholds.array() <= 255).all())
    throw OptionError("thresholds", "expected [r, g, b] in 0..255");
  if (form != 117 && form != 981)
    throw OptionError("form", "expected 117 or 981, found " + std::to_string(form));
}

namespace {

class C3HlacDescriptor : public Descriptor {
 public:
  explicit C3HlacDescriptor(const C3HlacOptions& options) : options_(options) {}
  std::string_view name() const override { return "c3hlac"; }
  bool uses_color() const override { return true; }
  size_t dimension() const override { return static_cast<size_t>(options_.form); }
  // Non-negative, additive sums whose parts differ in scale by orders of magnitude (first-order
  // sums grow with the voxel count, the binarised blocks are 0 for most colours): chi-squared
  // weighs each bin's difference by its size. The paper classifies with LSM and SVM after
  // bin-wise scaling; this is the nearest-neighbour baseline's distance.
  DistanceType default_distance() const override { return DistanceType::kChiSquare; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "c3hlac";
    return json;
  }
  bool learns_from_training() const override { return options_.otsu; }
  std::shared_ptr<const Descriptor> Fit(
      const std::vector<const Observation*>& training) const override {
    C3HlacOptions fitted = options_;
    fitted.thresholds = FittedThresholds(training, options_.voxel_size);
    fitted.otsu = false;
    return std::make_shared<C3HlacDescriptor>(fitted);
  }
  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, false);
    if (observation.points.rgb.size() != observation.points.size())
      descriptors_internal::Fail(name(), observation, "the points have no colours");
    const vosch_internal::VoxelGrid grid =
        vosch_internal::ObservationGrid(name(), observation, options_.voxel_size);
    Signature signature;
    signature.histograms.push_back(
        vosch_internal::C3HlacHistogram(grid, options_.thresholds, options_.form));
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  C3HlacOptions options_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateC3Hlac(const C3HlacOptions& options) {
  options.Check();
  return std::make_unique<C3HlacDescriptor>(options);
}

std::array<double, 3> OtsuThresholds(const std::vector<const PointSet*>& training,
                                     double voxel_size) {
  std::array<std::array<double, 256>, 3> counts{};
  for (const PointSet* points : training) {
    if (points == nullptr || points->empty() || points->rgb.size() != points->size()) continue;
    const vosch_internal::VoxelGrid grid = vosch_internal::BuildVoxelGrid(*points, voxel_size);
    for (const Eigen::Vector3d& colour : grid.colours) {
      for (int ch = 0; ch < 3; ++ch)
        counts[ch][static_cast<size_t>(std::clamp(std::lround(colour[ch]), 0L, 255L))] += 1;
    }
  }
  std::array<double, 3> thresholds;
  for (int ch = 0; ch < 3; ++ch) {
    const std::array<double, 256>& h = counts[ch];
    double total = 0, total_sum = 0;
    for (int i = 0; i < 256; ++i) {
      total += h[i];
      total_sum += i * h[i];
    }
    // Between-class variance times total^2 for the split {<= t} / {> t}; over a gap between
    // modes it is the same number, bit for bit, so ties are exact.
    double best = 0, w0 = 0, sum0 = 0;
    int first = -1, last = -1;
    for (int t = 0; t < 255; ++t) {
      w0 += h[t];
      sum0 += t * h[t];
      const double w1 = total - w0;
      if (w0 == 0 || w1 == 0) continue;
      const double d = total_sum * w0 - sum0 * total;
      const double between = d * d / (w0 * w1);
      if (between > best) {
        best = between;
        first = last = t;
      } else if (between == best && last == t - 1) {
        last = t;
      }
    }
    thresholds[ch] = first < 0 ? 127.5 : (first + last) / 2.0 + 0.5;
  }
  return thresholds;
}

Eigen::Vector3d FittedThresholds(const std::vector<const Observation*>& training,
                                 double voxel_size) {
  std::vector<const PointSet*> clouds;
  for (const Observation* observation : training) clouds.push_back(&observation->points);
  const std::array<double, 3> t = OtsuThresholds(clouds, voxel_size);
  return Eigen::Vector3d(t[0], t[1], t[2]);
}

}  // namespace evalrun
