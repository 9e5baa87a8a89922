// VCSH: colour weights of hand-computed points, hand-built patches with known bins, the
// histogram's mass, invariances, both alpha references, options and the registry.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "descriptors/test_clouds.h"
#include "descriptors/vcsh.h"
#include "util/error.h"

namespace evalrun::descriptors_testing {
namespace {

const ViewPoint kView{0.5, 0.6, 1.15, 0.0};

const Observation& CachedView(const std::string& object_id) {
  return CachedObservation(object_id, kView);
}

Document TestDocument() {
  Document document;
  document.path = "vcsh_test.json";
  return document;
}

std::string ErrorOf(const nlohmann::json& spec) {
  try {
    CreateDescriptor(spec, "descriptors[0]", TestDocument());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

VcshOptions WithAlpha(VcshAlphaReference reference) {
  VcshOptions options;
  options.alpha_reference = reference;
  return options;
}

// Sum of the bins of feature k (0 d_p, 1 d_c, 2 alpha, 3 beta) over all regions.
double FeatureMass(const std::vector<float>& h, int k) {
  double sum = 0;
  for (int m = 0; m < 8; ++m) {
    for (int i = 0; i < 30; ++i) sum += h[120 * m + 30 * k + i];
  }
  return sum;
}

// Bins of feature k summed over the regions: the shape part alone.
std::vector<double> ShapeOnly(const std::vector<float>& h, int k) {
  std::vector<double> out(30, 0.0);
  for (int m = 0; m < 8; ++m) {
    for (int i = 0; i < 30; ++i) out[i] += h[120 * m + 30 * k + i];
  }
  return out;
}

void ExpectWeights(const VcshColourWeights& w, std::array<int, 3> regions,
                   std::array<double, 3> weights) {
  EXPECT_EQ(w.region, regions);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(w.weight[k], weights[k], 1e-12) << "weight " << k;
}

TEST(VcshColour, PureRedIsAllRegionZero) {
  ExpectWeights(ComputeVcshColourWeights({255, 0, 0}), {0, 1, 7}, {1, 0, 0});
}

TEST(VcshColour, GreyIsAllAchromatic) {
  ExpectWeights(ComputeVcshColourWeights({100, 100, 100}), {0, 1, 6}, {0, 0, 1});
  ExpectWeights(ComputeVcshColourWeights({200, 200, 200}), {0, 1, 7}, {0, 0, 1});
  ExpectWeights(ComputeVcshColourWeights({0, 0, 0}), {0, 1, 6}, {0, 0, 1});  // black: V = 0
}

TEST(VcshColour, HueHalfwaySplitsEvenly) {
  // 60 * 127 / 254 = 30 degrees exactly: halfway between red (0) and yellow (60).
  ExpectWeights(ComputeVcshColourWeights({254, 127, 0}), {0, 1, 7}, {0.5, 0.5, 0});
  // 330 degrees, between purple (300) and red: region 5 wraps to 0.
  ExpectWeights(ComputeVcshColourWeights({254, 0, 127}), {5, 0, 7}, {0.5, 0.5, 0});
  // Pure green sits on its own region centre; 150 degrees is three quarters green.
  ExpectWeights(ComputeVcshColourWeights({0, 255, 0}), {2, 3, 7}, {1, 0, 0});
  ExpectWeights(ComputeVcshColourWeights({0, 240, 120}), {2, 3, 7}, {0.5, 0.5, 0});
  ExpectWeights(ComputeVcshColourWeights({0, 240, 60}), {2, 3, 7}, {0.75, 0.25, 0});
}

TEST(VcshColour, ValueJustUnderAndOverHalfPicksTheAchromaticRegion) {
  // Grey: V = 127/255 = 0.498 -> dark region 6; 128/255 = 0.502 -> bright region 7.
  ExpectWeights(ComputeVcshColourWeights({127, 127, 127}), {0, 1, 6}, {0, 0, 1});
  ExpectWeights(ComputeVcshColourWeights({128, 128, 128}), {0, 1, 7}, {0, 0, 1});
  // A pale red on either side: S = 63/127 and 64/128, w_C = S^(0.14 (1/V)^0.9), hue 0.
  const double c_under = std::pow(63.0 / 127, 0.14 * std::pow(255.0 / 127, 0.9));
  const double c_over = std::pow(64.0 / 128, 0.14 * std::pow(255.0 / 128, 0.9));
  EXPECT_NEAR(c_under, 0.832, 0.001);  // by hand: 0.4961^0.2622
  ExpectWeights(ComputeVcshColourWeights({127, 64, 64}), {0, 1, 6}, {c_under, 0, 1 - c_under});
  ExpectWeights(ComputeVcshColourWeights({128, 64, 64}), {0, 1, 7}, {c_over, 0, 1 - c_over});
  // The split is an option.
  VcshOptions low;
  low.achromatic_split = 0.3;
  EXPECT_EQ(ComputeVcshColourWeights({100, 100, 100}, low).region[2], 7);
}

TEST(VcshColour, ChromaticWeightFollowsTheSoftDecision) {
  // Saturation 1 is fully chromatic at any value; darker pale colours lean achromatic.
  ExpectWeights(ComputeVcshColourWeights({40, 0, 0}), {0, 1, 6}, {1, 0, 0});
  const double bright = ComputeVcshColourWeights({255, 128, 128}).weight[0];
  const double dark = ComputeVcshColourWeights({64, 32, 32}).weight[0];
  EXPECT_GT(bright, dark);  // same S = 0.5, lower V
  EXPECT_NEAR(bright, std::pow(127.0 / 255, 0.14), 1e-12);
}

TEST(VcshColour, WeightsPerPointSumToOne) {
  for (int r = 0; r < 256; r += 15) {
    for (int g = 0; g < 256; g += 17) {
      for (int b = 0; b < 256; b += 19) {
        const VcshColourWeights w = ComputeVcshColourWeights(
            {static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b)});
        EXPECT_NEAR(w.weight[0] + w.weight[1] + w.weight[2], 1.0, 1e-12);
        for (double x : w.weight) EXPECT_GE(x, -1e-15);
        EXPECT_NE(w.region[0], w.region[1]);
        EXPECT_LT(w.region[0], 6);
        EXPECT_LT(w.region[1], 6);
        EXPECT_GE(w.region[2], 6);
      }
    }
  }
}

// A flat patch facing the camera at the origin: points on z = 1 around (0, 0, 1), normals
// towards the camera, so v = n = (0, 0, -1) and every p - c is perpendicular to both.
PointSet FlatPatch(const Rgb8& colour) {
  PointSet points;
  for (float x : {-0.02f, 0.02f}) {
    for (float y : {-0.02f, 0.02f}) {
      points.xyz.emplace_back(x, y, 1.0f);
      points.rgb.push_back(colour);
      points.normals.emplace_back(0.0f, 0.0f, -1.0f);
    }
  }
  return points;
}

TEST(VcshHistogram, FlatRedPatchHasKnownBins) {
  // d_p all equal and d_c all 0: no spread, bin 0. alpha: angle(v, n) = 0 -> bin 0, or
  // angle(n, p - c) = 90 -> bin 29. beta = angle(v, p - c) = 90 -> bin 29. Region 0 only.
  const std::vector<float> viewpoint = ComputeVcshHistogram(
      FlatPatch({255, 0, 0}), WithAlpha(VcshAlphaReference::kViewpointVsNormal));
  const std::vector<float> offset =
      ComputeVcshHistogram(FlatPatch({255, 0, 0}), WithAlpha(VcshAlphaReference::kNormalVsOffset));
  ASSERT_EQ(viewpoint.size(), 960u);
  std::vector<float> expected(960, 0.0f);
  expected[0] = expected[30] = expected[60] = expected[90 + 29] = 1;
  EXPECT_EQ(viewpoint, expected);
  expected[60] = 0;
  expected[60 + 29] = 1;
  EXPECT_EQ(offset, expected);
}

TEST(VcshHistogram, GreyPatchGoesToTheAchromaticRegions) {
  const std::vector<float> dark = ComputeVcshHistogram(FlatPatch({127, 127, 127}));
  const std::vector<float> bright = ComputeVcshHistogram(FlatPatch({128, 128, 128}));
  EXPECT_FLOAT_EQ(dark[120 * 6], 1.0f);
  EXPECT_FLOAT_EQ(bright[120 * 7], 1.0f);
  EXPECT_FLOAT_EQ(std::accumulate(dark.begin(), dark.end(), 0.0f), 4.0f);
}

TEST(VcshHistogram, DistancesSpanThePatchsOwnRange) {
  // Four points at 1, 2, 3 and 4 cm from the centre line, x only: |p - c| = 1.5, 0.5, 0.5, 1.5
  // cm around the centroid 2.5 cm -> min 0.5 to bin 0, max 1.5 to bin 29. d_c is 0 for all
  // (one plane): no spread, bin 0.
  PointSet points;
  const float xs[] = {0.01f, 0.02f, 0.03f, 0.04f};
  for (float x : xs) {
    points.xyz.emplace_back(x, 0.0f, 1.0f);
    points.rgb.push_back({255, 0, 0});
    points.normals.emplace_back(0.0f, 0.0f, -1.0f);
  }
  points.viewpoint = Eigen::Vector3f(0.025f, 0.0f, 0.0f);
  const std::vector<float> h = ComputeVcshHistogram(points);
  EXPECT_FLOAT_EQ(h[0], 0.5f);   // the two inner points
  EXPECT_FLOAT_EQ(h[29], 0.5f);  // the two outer points
  EXPECT_FLOAT_EQ(h[30], 1.0f);
}

TEST(VcshHistogram, AnglesOver90ClampOrFold) {
  // One point whose normal leans against its offset: p0 - c = (-1, -1, 0) / sqrt 2, n = (1, 1,
  // -1) / sqrt 3, so cos alpha = -2 / sqrt 6 and alpha = 144.7 deg under eq. (5). Clamp: the
  // last bin; fold: 180 - 144.7 = 35.3 deg, bin 11.
  PointSet points = FlatPatch({255, 0, 0});
  points.normals[0] = Eigen::Vector3f(1.0f, 1.0f, -1.0f).normalized();
  VcshOptions options = WithAlpha(VcshAlphaReference::kNormalVsOffset);
  const std::vector<float> clamped = ComputeVcshHistogram(points, options);
  options.angles_over_90 = VcshAngleOver90::kFold;
  const std::vector<float> folded = ComputeVcshHistogram(points, options);
  EXPECT_FLOAT_EQ(clamped[60 + 29], 1.0f);  // three at 90 deg, one clamped from 144.7
  EXPECT_FLOAT_EQ(folded[60 + 29], 0.75f);
  EXPECT_FLOAT_EQ(folded[60 + 11], 0.25f);
}

TEST(VcshHistogram, SumsToFourOneUnitPerFeature) {
  for (const char* id : {"cube_red", "sphere_blue", "torus_white", "mustard_bottle"}) {
    for (auto reference :
         {VcshAlphaReference::kNormalVsOffset, VcshAlphaReference::kViewpointVsNormal}) {
      const std::vector<float> h =
          ComputeVcshHistogram(CachedView(id).points, WithAlpha(reference));
      ASSERT_EQ(h.size(), 960u);
      for (float v : h) EXPECT_GE(v, 0.0f);
      EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 4.0, 1e-5) << id;
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(FeatureMass(h, k), 1.0, 1e-5) << id << " " << k;
    }
  }
}

TEST(VcshHistogram, TranslationLeavesItUnchanged) {
  // Exactly for the hand-built patch moved by binary fractions (every coordinate stays exact).
  PointSet patch = FlatPatch({254, 127, 0});
  PointSet moved = patch;
  for (Eigen::Vector3f& p : moved.xyz) p += Eigen::Vector3f(0.25f, -0.5f, 0.125f);
  moved.viewpoint += Eigen::Vector3f(0.25f, -0.5f, 0.125f);
  EXPECT_EQ(ComputeVcshHistogram(moved), ComputeVcshHistogram(patch));
  // Nearly for rendered views (only a point on a bin edge can move).
  const auto descriptor = CreateVcsh();
  for (const char* id : {"cube_red", "cone_green", "mustard_bottle"}) {
    const Observation& view = CachedView(id);
    const Observation shifted =
        Transformed(view, Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.13, -0.07, 0.21)));
    const double drift = RelativeL1(descriptor->Compute(view).histograms[0],
                                    descriptor->Compute(shifted).histograms[0]);
    EXPECT_LE(drift, 2e-3) << id;
  }
}

TEST(VcshHistogram, PointOrderAndThreadsDoNotChangeABit) {
  const auto descriptor = CreateVcsh();
  const Observation& view = CachedView("torus_red");
  const std::vector<float> original = descriptor->Compute(view).histograms[0];
  for (uint64_t seed : {1u, 2u, 3u})
    EXPECT_EQ(descriptor->Compute(Shuffled(view, seed)).histograms[0], original);
}

TEST(VcshHistogram, AlphaReferencesDifferOnlyInTheAlphaBlock) {
  for (const char* id : {"cube_red", "cone_yellow", "mustard_bottle"}) {
    const PointSet& points = CachedView(id).points;
    const std::vector<float> offset =
        ComputeVcshHistogram(points, WithAlpha(VcshAlphaReference::kNormalVsOffset));
    const std::vector<float> viewpoint =
        ComputeVcshHistogram(points, WithAlpha(VcshAlphaReference::kViewpointVsNormal));
    for (int m = 0; m < 8; ++m) {
      for (int i = 0; i < 120; ++i) {
        if (i / 30 == 2) continue;
        EXPECT_EQ(offset[120 * m + i], viewpoint[120 * m + i]) << id << " bin " << 120 * m + i;
      }
    }
    EXPECT_GT(RelativeL1(offset, viewpoint), 0.02) << id;
  }
}

TEST(VcshHistogram, ColourSeparatesSameShapes) {
  // Same geometry, so the shape part (regions summed) agrees exactly; the colour part does not.
  const std::vector<float> red = ComputeVcshHistogram(CachedView("sphere_red").points);
  const std::vector<float> blue = ComputeVcshHistogram(CachedView("sphere_blue").points);
  for (int k = 0; k < 4; ++k) {
    const std::vector<double> a = ShapeOnly(red, k), b = ShapeOnly(blue, k);
    for (int i = 0; i < 30; ++i) EXPECT_NEAR(a[i], b[i], 1e-6);
  }
  EXPECT_GT(RelativeL1(red, blue), 0.5);
}

TEST(VcshHistogram, PointCountNormalisationKeepsSubsampledViewsClose) {
  // The paper normalises by the point count so density (distance) does not matter: half the
  // points stay far closer to the full view than another shape of the same colour is.
  const auto descriptor = CreateVcsh();
  const std::vector<float> full = descriptor->Compute(CachedView("cube_red")).histograms[0];
  const double half =
      RelativeL1(full, descriptor->Compute(Subsampled(CachedView("cube_red"), 2)).histograms[0]);
  const double other = RelativeL1(full, descriptor->Compute(CachedView("cone_red")).histograms[0]);
  std::printf("[ density  ] cube: half the points %.3f, cone %.3f relative L1\n", half, other);
  EXPECT_LT(half, 0.5 * other);
}

TEST(VcshHistogram, UndescribableInputIsADescriptorErrorNamingVcsh) {
  const auto descriptor = CreateVcsh();
  Observation no_colour = CachedView("cube_red");
  no_colour.points.rgb.clear();
  Observation no_normals = CachedView("cube_red");
  no_normals.points.normals.clear();
  Observation zero_normal = CachedView("cube_red");
  zero_normal.points.normals[3].setZero();
  Observation at_viewpoint;
  at_viewpoint.points = FlatPatch({255, 0, 0});
  at_viewpoint.points.viewpoint = Eigen::Vector3f(0, 0, 1);
  for (const Observation* o : {&no_colour, &no_normals, &zero_normal, &at_viewpoint}) {
    try {
      descriptor->Compute(*o);
      ADD_FAILURE() << "no error";
    } catch (const DescriptorError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("vcsh: ", 0), 0u) << e.what();
    }
  }
}

TEST(VcshRegistry, CreatedByNameWithThePapersDistance) {
  const std::vector<std::string> names = DescriptorNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "vcsh"), names.end());
  const auto vcsh = CreateDescriptor({{"type", "vcsh"}}, "descriptors[0]", TestDocument());
  EXPECT_EQ(vcsh->name(), "vcsh");
  EXPECT_EQ(vcsh->dimension(), 960u);
  EXPECT_EQ(vcsh->default_distance(), DistanceType::kChiSquare);
  EXPECT_EQ(vcsh->options().at("alpha_reference"), "normal_vs_offset");
  EXPECT_EQ(vcsh->options().at("angles_over_90"), "clamp");
  const auto viewpoint =
      CreateDescriptor({{"type", "vcsh"}, {"alpha_reference", "viewpoint_vs_normal"}},
                       "descriptors[0]", TestDocument());
  EXPECT_EQ(viewpoint->options().at("alpha_reference"), "viewpoint_vs_normal");
  EXPECT_EQ(CreateDescriptor(viewpoint->options(), "d", TestDocument())->options(),
            viewpoint->options());
  EXPECT_EQ(viewpoint->Compute(CachedView("cube_red")).histograms[0],
            ComputeVcshHistogram(CachedView("cube_red").points,
                                 WithAlpha(VcshAlphaReference::kViewpointVsNormal)));
}

TEST(VcshRegistry, BadOptionsAreRejected) {
  EXPECT_EQ(ErrorOf({{"type", "vcsh"}, {"alpha_reference", "normal"}}),
            "vcsh_test.json: descriptors[0].alpha_reference: expected one of normal_vs_offset, "
            "viewpoint_vs_normal, found \"normal\"");
  EXPECT_EQ(ErrorOf({{"type", "vcsh"}, {"angles_over_90", "wrap"}}),
            "vcsh_test.json: descriptors[0].angles_over_90: expected one of clamp, fold, found "
            "\"wrap\"");
  EXPECT_EQ(ErrorOf({{"type", "vcsh"}, {"r", 1.5}}),
            "vcsh_test.json: descriptors[0].r: expected a value in [1e-06, 1], found 1.5");
  EXPECT_NE(ErrorOf({{"type", "vcsh"}, {"r1", -0.1}}).find("descriptors[0].r1: expected"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"type", "vcsh"}, {"achromatic_split", 2}}).find("achromatic_split"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"type", "vcsh"}, {"bins", 30}}).find("descriptors[0].bins: unknown key"),
            std::string::npos);
  VcshOptions bad;
  bad.r1 = 3;
  EXPECT_THROW(CreateVcsh(bad), OptionError);
}

}  // namespace
}  // namespace evalrun::descriptors_testing
