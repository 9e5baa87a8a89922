#pragma once

// A clustered stand-in for a VCSH training database, for the matching tests and benchmark:
// objects are shape × colour (like primitives49: 7 × 7), each histogram has 8 colour regions
// × 120 shape bins = 960 bins, normalised. A view's shape part is four 30-bin bumps (one per
// VCSH shape feature) whose positions and second peaks move smoothly with azimuth and
// elevation, so an object's views form a 2-D manifold, not one noisy blob; its colour part puts
// 75 % of the mass in the colour's region and 25 % in the next (smooth colour ranging), the
// other regions exactly 0. Bins get multiplicative noise. Training views lie on a
// 36 azimuth × 35 elevation grid (1,260 per object); queries are random off-grid views with
// more noise.

#include <cstdint>
#include <memory>
#include <vector>

#include "match/database.h"
#include "util/random.h"

namespace evalrun::testing {

struct SyntheticOptions {
  int shapes = 7;
  int colours = 7;
  int azimuths = 36;
  int elevations = 35;
  double train_noise = 0.05;  // relative, per bin, uniform in ±noise
  uint64_t seed = 1;
};

struct SyntheticQuery {
  std::vector<float> histogram;
  int object = 0;
};

class SyntheticHistograms {
 public:
  static constexpr int kRegions = 8;
  static constexpr int kShapeBins = 120;
  static constexpr int kBins = kRegions * kShapeBins;

  explicit SyntheticHistograms(const SyntheticOptions& options = {});

  int objects() const { return options_.shapes * options_.colours; }
  int views() const { return options_.azimuths * options_.elevations; }

  // One view of `object` (shape = object / colours, colour = object % colours), angles in
  // radians, normalised to sum 1.
  std::vector<float> View(int object, double azimuth, double elevation, double noise,
                          Rng& rng) const;
  // Every object's grid views, labelled (object, view index, 0).
  std::shared_ptr<Database> MakeDatabase() const;
  // `count` random off-grid views of random objects.
  std::vector<SyntheticQuery> MakeQueries(int count, double noise, uint64_t seed) const;

 private:
  struct Bump {
    double centre, width, shift_azimuth, shift_elevation, phase;
  };
  SyntheticOptions options_;
  std::vector<Bump> bumps_;  // shapes × 4 features × 2 peaks
};

}  // namespace evalrun::testing
