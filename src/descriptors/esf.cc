#include "descriptors/esf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "descriptors/descriptor_common.h"
#include "util/hash.h"
#include "util/random.h"

// Our implementation of the algorithm of PCL's ESFEstimation (pcl/features/impl/esf.hpp, from
// the ESF authors), bin for bin, with three changes: triples come from a seeded generator
// instead of rand() after srand(time()) (PCL's is neither deterministic nor thread-safe); the
// sampling gives up after kAttemptsPerSample * samples draws instead of looping forever on
// collinear or tiny clouds; triangle areas come from a cross product, not Heron's formula;
// coordinates that rounding puts just outside the grid are clamped (PCL indexes past its grid
// there).

namespace evalrun {
namespace {

constexpr int kGrid = 64;         // cells per axis of the voxel grid
constexpr int kHalf = kGrid / 2;  // the cloud is scaled to radius kHalf around its centroid
constexpr int kBins = 64;         // bins per sub-histogram
constexpr int kAttemptsPerSample = 10;

using Cell = std::array<int, 3>;

// Occupied cells of the grid, one bit each: 32 KB, so the line tracing stays in cache.
class Occupancy {
 public:
  Occupancy() : words_(kGrid * kGrid, 0) {}
  void Set(const Cell& c) { words_[c[0] * kGrid + c[1]] |= uint64_t{1} << c[2]; }
  bool Get(const Cell& c) const { return (words_[c[0] * kGrid + c[1]] >> c[2]) & 1u; }

 private:
  std::vector<uint64_t> words_;
};

// ESF's unit cells, mirrored about 0 (v in (0, 1] is cell 32, [-1, 0) cell 31), so a mirrored
// cloud gives a mirrored grid.
int CellOf(float v) {
  const int cell =
      v < 0 ? static_cast<int>(std::floor(v)) + kHalf : static_cast<int>(std::ceil(v)) + kHalf - 1;
  return std::clamp(cell, 0, kGrid - 1);
}

struct LineStats {
  int cells = 0;     // cells visited
  int occupied = 0;  // of which occupied
};

// 3D Bresenham from `from` towards `to` along the dominant axis, visiting max(steps, 1) cells:
// the start cell and every cell before the end cell (ESF's convention, which leaves the end out).
LineStats TraceLine(const Occupancy& occupancy, const Cell& from, const Cell& to) {
  Cell delta, step;
  for (int i = 0; i < 3; ++i) {
    delta[i] = std::abs(to[i] - from[i]);
    step[i] = to[i] < from[i] ? -1 : 1;
  }
  // Ties prefer x, then y, as ESF does (the visited cells depend on it).
  int major = 2;
  if (delta[0] >= delta[1] && delta[0] >= delta[2]) {
    major = 0;
  } else if (delta[1] >= delta[2]) {
    major = 1;
  }
  const int minor_a = major == 0 ? 1 : 0;
  const int minor_b = major == 2 ? 1 : 2;
  int error_a = 2 * delta[minor_a] - delta[major];
  int error_b = 2 * delta[minor_b] - delta[major];
  Cell cell = from;
  LineStats stats;
  const int count = std::max(delta[major], 1);
  for (int t = 0;; ++t) {
    ++stats.cells;
    stats.occupied += occupancy.Get(cell) ? 1 : 0;
    if (t + 1 == count) break;
    if (error_a > 0) {
      cell[minor_a] += step[minor_a];
      error_a -= 2 * delta[major];
    }
    if (error_b > 0) {
      cell[minor_b] += step[minor_b];
      error_b -= 2 * delta[major];
    }
    error_a += 2 * delta[minor_a];
    error_b += 2 * delta[minor_b];
    cell[major] += step[major];
  }
  return stats;
}

enum Class : uint8_t { kIn = 0, kOut = 1, kMixed = 2 };

// A line is inside the surface's dilated shell when at most one of its cells is free, outside
// when at most 7 are occupied (about the dilated cells around its two end points), else mixed.
Class ClassifyLine(const LineStats& line) {
  if (line.occupied >= line.cells - 1) return kIn;
  if (line.occupied <= 7) return kOut;
  return kMixed;
}

int BinOf(float fraction) {  // fraction in [0, 1] -> 0..63, rounded as ESF rounds
  return std::clamp(static_cast<int>(std::floor(fraction * (kBins - 1) + 0.5f)), 0, kBins - 1);
}

// An index uniform in [0, n) from the top 32 bits (multiply-shift: portable, unlike
// std::uniform_int_distribution, and the bias n / 2^32 is negligible).
uint32_t DrawIndex(Rng& rng, uint32_t n) {
  return static_cast<uint32_t>(((rng() >> 32) * n) >> 32);
}

float FoldedAngleBin(const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
  // The angle between the two lines, folded into [0, pi/2] as ESF does (orientation ignored).
  const float c = std::min(std::abs(u.dot(v)), 1.0f);
  return std::acos(c) / static_cast<float>(M_PI / 2);
}

class EsfDescriptor : public Descriptor {
 public:
  explicit EsfDescriptor(const EsfOptions& options) : options_(options) {}
  std::string_view name() const override { return "esf"; }
  size_t dimension() const override { return 640; }
  DistanceType default_distance() const override { return DistanceType::kL1; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "esf";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, false);
    const PointSet& points = observation.points;
    // Sorted points and a seed from their count only: re-ordering gives the same histogram bit
    // for bit, translating gives the same triples (so only float rounding differs), and views
    // with equal point counts share their draws, which makes their histograms' sampling noise
    // correlated rather than independent (common random numbers) -- harmless for matching.
    std::vector<Eigen::Vector3f> sorted;
    sorted.reserve(points.size());
    for (uint32_t i : descriptors_internal::CanonicalOrder(points)) sorted.push_back(points.xyz[i]);
    const uint64_t seed = Hasher().Add("esf").Add(static_cast<uint64_t>(sorted.size())).Digest();
    Signature signature;
    try {
      signature.histograms.push_back(ComputeEsfHistogram(sorted, options_.samples, seed));
    } catch (const DescriptorError& e) {
      descriptors_internal::Fail(name(), observation, e.what());
    }
    return signature;
  }

 private:
  EsfOptions options_;
};

}  // namespace

std::vector<float> ComputeEsfHistogram(const std::vector<Eigen::Vector3f>& xyz, int samples,
                                       uint64_t seed) {
  const size_t n = xyz.size();
  if (n < 3) throw DescriptorError(std::to_string(n) + " points, at least 3 are needed");
  if (samples < 1) throw DescriptorError("ESF needs at least one sample");

  // Centre on the centroid and scale the farthest point to kHalf cells.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : xyz) centroid += p.cast<double>();
  centroid /= static_cast<double>(n);
  double max_distance = 0;
  for (const Eigen::Vector3f& p : xyz)
    max_distance = std::max(max_distance, (p.cast<double>() - centroid).norm());
  if (!(max_distance > 0) || !std::isfinite(max_distance))
    throw DescriptorError("all points coincide");
  const double scale = kHalf / max_distance;
  std::vector<Eigen::Vector3f> q(n);
  std::vector<Cell> cells(n);
  Occupancy occupancy;
  for (size_t i = 0; i < n; ++i) {
    q[i] = ((xyz[i].cast<double>() - centroid) * scale).cast<float>();
    cells[i] = {CellOf(q[i].x()), CellOf(q[i].y()), CellOf(q[i].z())};
    // Each point occupies its cell dilated by one (the surface becomes a closed-ish shell).
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const Cell c = {cells[i][0] + dx, cells[i][1] + dy, cells[i][2] + dz};
          if (c[0] >= 0 && c[0] < kGrid && c[1] >= 0 && c[1] < kGrid && c[2] >= 0 && c[2] < kGrid)
            occupancy.Set(c);
        }
      }
    }
  }

  std::array<std::array<float, kBins>, 3> a3{};  // by class of the triangle
  std::array<float, kBins> mixed_ratio{};        // in-fraction of mixed lines
  std::vector<float> d2;                         // 3 per accepted triple
  std::vector<uint8_t> d2_class;
  std::vector<float> d3;  // 1 per accepted triple
  std::vector<uint8_t> d3_class;
  d2.reserve(3 * static_cast<size_t>(samples));
  d2_class.reserve(3 * static_cast<size_t>(samples));
  d3.reserve(samples);
  d3_class.reserve(samples);

  Rng rng(seed);
  const uint32_t count = static_cast<uint32_t>(n);
  const int64_t max_attempts = static_cast<int64_t>(kAttemptsPerSample) * samples;
  int accepted = 0;
  for (int64_t attempt = 0; attempt < max_attempts && accepted < samples; ++attempt) {
    const uint32_t i1 = DrawIndex(rng, count);
    const uint32_t i2 = DrawIndex(rng, count);
    const uint32_t i3 = DrawIndex(rng, count);
    if (i1 == i2 || i1 == i3 || i2 == i3) continue;
    const Eigen::Vector3f& p1 = q[i1];
    const Eigen::Vector3f& p2 = q[i2];
    const Eigen::Vector3f& p3 = q[i3];
    Eigen::Vector3f v21 = p2 - p1, v31 = p3 - p1, v23 = p2 - p3;
    const float a = v21.norm(), b = v31.norm(), c = v23.norm();
    // ESF uses Heron's formula, which cancels catastrophically on thin triangles (collinear
    // points pass as triangles of area ~0.5 cells); the cross product does not.
    const float area_squared = 0.25f * v21.cross(v31).squaredNorm();
    if (area_squared <= 0.001f) continue;  // (nearly) collinear: no angles, no area
    v21 /= a;
    v31 /= b;
    v23 /= c;
    // The angle at each corner, later weighted by the cells of the opposite side.
    const int angle_p1 = BinOf(FoldedAngleBin(v21, v31));
    const int angle_p3 = BinOf(FoldedAngleBin(v23, v31));
    const int angle_p2 = BinOf(FoldedAngleBin(v23, v21));

    const LineStats l12 = TraceLine(occupancy, cells[i1], cells[i2]);
    const LineStats l13 = TraceLine(occupancy, cells[i1], cells[i3]);
    const LineStats l23 = TraceLine(occupancy, cells[i2], cells[i3]);
    const LineStats* lines[3] = {&l12, &l13, &l23};
    const float lengths[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Class cls = ClassifyLine(*lines[k]);
      if (cls == kMixed) {
        mixed_ratio[BinOf(static_cast<float>(lines[k]->occupied) /
                          static_cast<float>(lines[k]->cells))] += 1;
      }
      d2.push_back(lengths[k]);
      d2_class.push_back(cls);
    }

    const int occupied = l12.occupied + l13.occupied + l23.occupied;
    const int visited = l12.cells + l13.cells + l23.cells;
    Class triangle = kMixed;
    if (occupied <= 21) {
      triangle = kOut;
    } else if (visited - occupied < 4) {
      triangle = kIn;
    }
    a3[triangle][angle_p1] += static_cast<float>(l23.cells) / kHalf;
    a3[triangle][angle_p3] += static_cast<float>(l12.cells) / kHalf;
    a3[triangle][angle_p2] += static_cast<float>(l13.cells) / kHalf;
    d3.push_back(std::sqrt(std::sqrt(area_squared)));  // sqrt of the area
    d3_class.push_back(triangle);
    ++accepted;
  }
  if (accepted == 0)
    throw DescriptorError("no three points span a triangle (points collinear or too few)");

  // D2 and D3 are binned relative to their largest sample.
  const float max_d2 = *std::max_element(d2.begin(), d2.end());
  const float max_d3 = *std::max_element(d3.begin(), d3.end());
  std::array<std::array<float, kBins>, 3> d2_hist{}, d3_hist{};
  for (size_t k = 0; k < d2.size(); ++k) d2_hist[d2_class[k]][BinOf(d2[k] / max_d2)] += 1;
  for (size_t k = 0; k < d3.size(); ++k) d3_hist[d3_class[k]][BinOf(d3[k] / max_d3)] += 1;

  // The blocks in ESF's order with ESF's weights, then normalised to sum 1.
  const std::array<std::pair<const std::array<float, kBins>*, float>, 10> blocks = {{
      {&a3[kIn], 0.5f},
      {&a3[kOut], 0.5f},
      {&a3[kMixed], 0.5f},
      {&d3_hist[kIn], 0.5f},
      {&d3_hist[kOut], 0.5f},
      {&d3_hist[kMixed], 1.0f},
      {&d2_hist[kIn], 0.5f},
      {&d2_hist[kOut], 2.0f},
      {&d2_hist[kMixed], 2.0f},
      {&mixed_ratio, 1.0f},
  }};
  std::vector<float> histogram;
  histogram.reserve(blocks.size() * kBins);
  double sum = 0;
  for (const auto& [block, weight] : blocks) {
    for (float value : *block) {
      histogram.push_back(value * weight);
      sum += histogram.back();
    }
  }
  for (float& value : histogram) value = static_cast<float>(value / sum);
  return histogram;
}

std::unique_ptr<Descriptor> CreateEsf(const EsfOptions& options) {
  options.Check();
  return std::make_unique<EsfDescriptor>(options);
}

}  // namespace evalrun
