#include "match/classifier.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace evalrun {

Classifier::~Classifier() = default;

BinScaling BinScaling::Fit(const Database& database) {
  if (database.empty()) throw std::logic_error("BinScaling::Fit: empty database");
  BinScaling scaling;
  const Bins first = database.histogram(0);
  scaling.min.assign(first.data, first.data + first.size);
  scaling.max = scaling.min;
  for (size_t e = 1; e < database.size(); ++e) {
    const Bins h = database.histogram(e);
    for (size_t i = 0; i < h.size; ++i) {
      if (h.data[i] < scaling.min[i]) scaling.min[i] = h.data[i];
      if (h.data[i] > scaling.max[i]) scaling.max[i] = h.data[i];
    }
  }
  return scaling;
}

void BinScaling::Apply(Bins histogram, float* out) const {
  if (histogram.size != min.size())
    throw std::logic_error("BinScaling: histogram of " + std::to_string(histogram.size) +
                           " bins, trained on " + std::to_string(min.size()));
  for (size_t i = 0; i < histogram.size; ++i) {
    // In double: a float range like [1e6, 1e6 + 1] would lose the query's offset.
    const double range = static_cast<double>(max[i]) - min[i];
    out[i] = range > 0
                 ? static_cast<float>((histogram.data[i] - static_cast<double>(min[i])) / range)
                 : 0.0f;
  }
}

std::vector<float> BinScaling::Apply(Bins histogram) const {
  std::vector<float> out(histogram.size);
  Apply(histogram, out.data());
  return out;
}

namespace classifier_internal {

void ScaledCopy(const BinScaling& scaling, bool scale, Bins histogram, float* out) {
  if (scale) {
    scaling.Apply(histogram, out);
  } else {
    std::copy(histogram.data, histogram.data + histogram.size, out);
  }
}

void SortBestFirst(std::vector<std::pair<int32_t, float>>* ranked) {
  std::sort(ranked->begin(), ranked->end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
}

}  // namespace classifier_internal

}  // namespace evalrun
