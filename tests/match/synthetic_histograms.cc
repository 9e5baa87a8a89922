#include "match/synthetic_histograms.h"

#include <cmath>

namespace evalrun::testing {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kFeatures = 4;
constexpr int kFeatureBins = 30;
constexpr int kPeaks = 2;

double Uniform(Rng& rng, double low, double high) {
  return low + (high - low) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

SyntheticHistograms::SyntheticHistograms(const SyntheticOptions& options) : options_(options) {
  Rng rng(options.seed);
  for (int i = 0; i < options.shapes * kFeatures * kPeaks; ++i) {
    Bump bump;
    bump.centre = Uniform(rng, 6, 24);
    bump.width = Uniform(rng, 1.5, 3.5);
    bump.shift_azimuth = Uniform(rng, 1.5, 4);
    bump.shift_elevation = Uniform(rng, 1.5, 4);
    bump.phase = Uniform(rng, 0, 2 * kPi);
    bumps_.push_back(bump);
  }
}

std::vector<float> SyntheticHistograms::View(int object, double azimuth, double elevation,
                                             double noise, Rng& rng) const {
  const int shape = object / options_.colours;
  const int colour = object % options_.colours;
  double shape_bins[kShapeBins] = {};
  for (int feature = 0; feature < kFeatures; ++feature) {
    for (int peak = 0; peak < kPeaks; ++peak) {
      const Bump& bump = bumps_[(shape * kFeatures + feature) * kPeaks + peak];
      const double centre =
          bump.centre + bump.shift_azimuth * std::cos(azimuth + bump.phase) * std::cos(elevation) +
          bump.shift_elevation * std::sin(elevation + bump.phase);
      // The second peak's weight also changes with the view.
      const double weight = peak == 0 ? 1.0 : 0.4 + 0.3 * std::sin(2 * azimuth + bump.phase);
      for (int bin = 0; bin < kFeatureBins; ++bin) {
        const double z = (bin + 0.5 - centre) / bump.width;
        if (std::fabs(z) < 3)
          shape_bins[feature * kFeatureBins + bin] += weight * std::exp(-0.5 * z * z);
      }
    }
  }
  std::vector<float> histogram(kBins, 0.0f);
  const int regions[2] = {colour % kRegions, (colour + 1) % kRegions};
  const double region_weights[2] = {0.75, 0.25};
  double total = 0;
  for (int r = 0; r < 2; ++r) {
    for (int bin = 0; bin < kShapeBins; ++bin) {
      if (shape_bins[bin] == 0) continue;
      const double value = region_weights[r] * shape_bins[bin] * (1 + noise * Uniform(rng, -1, 1));
      histogram[regions[r] * kShapeBins + bin] = static_cast<float>(value);
      total += value;
    }
  }
  for (float& value : histogram) value = static_cast<float>(value / total);
  return histogram;
}

std::shared_ptr<Database> SyntheticHistograms::MakeDatabase() const {
  auto database = std::make_shared<Database>(kBins);
  database->Reserve(static_cast<size_t>(objects()) * static_cast<size_t>(views()));
  Rng rng(DeriveSeed(options_.seed, {"train"}));
  for (int object = 0; object < objects(); ++object) {
    for (int e = 0; e < options_.elevations; ++e) {
      const double elevation = -kPi / 2 + kPi * (e + 1) / (options_.elevations + 1);
      for (int a = 0; a < options_.azimuths; ++a) {
        const double azimuth = 2 * kPi * a / options_.azimuths;
        database->Add(View(object, azimuth, elevation, options_.train_noise, rng),
                      EntryLabel{object, e * options_.azimuths + a, 0});
      }
    }
  }
  return database;
}

std::vector<SyntheticQuery> SyntheticHistograms::MakeQueries(int count, double noise,
                                                             uint64_t seed) const {
  Rng rng(DeriveSeed(options_.seed, {"queries", std::to_string(seed)}));
  std::vector<SyntheticQuery> queries;
  for (int i = 0; i < count; ++i) {
    SyntheticQuery query;
    query.object = static_cast<int>(rng() % static_cast<uint64_t>(objects()));
    const double azimuth = Uniform(rng, 0, 2 * kPi);
    const double elevation = Uniform(rng, -kPi / 2 * 0.9, kPi / 2 * 0.9);
    query.histogram = View(query.object, azimuth, elevation, noise, rng);
    queries.push_back(std::move(query));
  }
  return queries;
}

}  // namespace evalrun::testing
