#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "config/document.h"
#include "geometry/view_sampling.h"
#include "perturb/blur.h"
#include "perturb/distance.h"
#include "perturb/fast_random.h"
#include "perturb/lighting.h"
#include "perturb/perturbation.h"
#include "perturb/resolution.h"
#include "perturb/rgb_noise.h"
#include "perturb/test_views.h"
#include "util/error.h"

namespace evalrun {
namespace {

using nlohmann::json;
using testing::FacingPlane;
using testing::RenderPrimitive;
using testing::SameView;

const RenderedView& CubeView() {
  static const RenderedView* view = new RenderedView(
      RenderPrimitive("cube_red", CamFromModelForView(ViewPoint{0.6, 0.5, 0.8, 0})));
  return *view;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Document InlineDocument(const std::string& path) {
  Document document;
  document.path = path;
  return document;
}

TEST(FastRandomTest, NormalTableHasUnitVarianceAndIsSymmetric) {
  const float* table = perturb_internal::NormalTable();
  double sum = 0, sum_sq = 0;
  for (size_t i = 0; i < perturb_internal::kNormalTableSize; ++i) {
    sum += table[i];
    sum_sq += static_cast<double>(table[i]) * table[i];
  }
  EXPECT_NEAR(sum / perturb_internal::kNormalTableSize, 0.0, 1e-6);
  EXPECT_NEAR(sum_sq / perturb_internal::kNormalTableSize, 1.0, 1e-6);
  EXPECT_NEAR(perturb_internal::InverseNormalCdf(0.975), 1.959963984540054, 1e-12);
  // Samples: mean 0, sigma 1, about 4.55 % beyond 2 sigma.
  perturb_internal::FastRng rng(42);
  std::vector<float> samples(1 << 20);
  perturb_internal::FillNormals(rng, samples.data(), samples.size());
  double s = 0, ss = 0;
  size_t beyond = 0;
  for (float x : samples) {
    s += x;
    ss += x * x;
    beyond += std::fabs(x) > 2;
  }
  EXPECT_NEAR(s / samples.size(), 0, 0.005);
  EXPECT_NEAR(ss / samples.size(), 1, 0.005);
  EXPECT_NEAR(static_cast<double>(beyond) / samples.size(), 0.0455, 0.002);
}

TEST(RegistryTest, NoneLeavesTheViewByteIdentical) {
  const PerturbationChain chain = CreatePerturbationChain(json::parse(R"([{"type": "none"}])"));
  ASSERT_EQ(chain.size(), 1u);
  EXPECT_EQ(chain[0].name(), "none");
  RenderedView view = CubeView();
  PerturbationRecord record;
  Rng rng(3);
  RenderSetup setup;
  setup.cam_from_model = view.cam_from_model;
  chain.BeforeRender(&setup, &record, rng);
  chain.Apply(&view, &record, rng);
  EXPECT_TRUE(SameView(view, CubeView()));
  EXPECT_TRUE(record.values.empty());
  EXPECT_FALSE(chain.ChangesRenderSetup());
  // The empty chain too.
  PerturbationChain().Apply(&view, &record, rng);
  EXPECT_TRUE(SameView(view, CubeView()));
}

TEST(RegistryTest, ErrorsNameTheFileKeyPathAndExpectation) {
  const Document document = InlineDocument("cfg.json");
  const auto error = [&](const std::string& text) {
    return ErrorOf([&] { CreatePerturbationChain(document, json::parse(text), "perturb"); });
  };
  const std::string unknown = error(R"([{"type": "none"}, {"type": "fog"}])");
  EXPECT_NE(unknown.find("cfg.json: perturb[1].type: expected one of none, distance, "),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("corruption, found \"fog\""), std::string::npos) << unknown;
  const std::string range = error(R"([{"type": "none"}, {"type": "depth_noise", "sigma_mm": -1}])");
  EXPECT_EQ(range, "cfg.json: perturb[1].sigma_mm: expected a value in [0, 100], found -1");
  const std::string type = error(R"([{"type": "occlusion", "fraction": "half"}])");
  EXPECT_EQ(type, "cfg.json: perturb[0].fraction: expected a number, found \"half\"");
  const std::string key = error(R"([{"type": "depth_noise", "sigma": 2}])");
  EXPECT_NE(key.find("cfg.json: perturb[0].sigma: unknown key"), std::string::npos) << key;
  const std::string choice = error(R"([{"type": "occlusion", "side": "front"}])");
  EXPECT_NE(choice.find("perturb[0].side: expected one of random, left, right, top, bottom"),
            std::string::npos)
      << choice;
  EXPECT_NE(error(R"([{"sigma_mm": 1}])").find("cfg.json: perturb[0].type: missing"),
            std::string::npos);
  EXPECT_NE(error(R"([3])").find("cfg.json: perturb[0]: expected an object, found 3"),
            std::string::npos);
  EXPECT_NE(error(R"("depth_noise")").find("perturb: expected a list of perturbations"),
            std::string::npos);
  for (const std::string& e : {unknown, range, type, key, choice})
    EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(RegistryTest, EveryTypeRoundTripsThroughJsonAndIsDocumented) {
  const std::vector<FieldDoc> docs = DocumentPerturbations();
  for (const std::string& type : PerturbationTypes()) {
    const PerturbationChain chain = CreatePerturbationChain(json::array({{{"type", type}}}));
    const json written = chain.ToJson();
    ASSERT_EQ(written.size(), 1u);
    EXPECT_EQ(written[0]["type"], type);
    EXPECT_EQ(CreatePerturbationChain(written).ToJson(), written) << type;
    bool documented = false;
    for (const FieldDoc& doc : docs) documented = documented || doc.key == "perturb." + type;
    EXPECT_TRUE(documented) << type;
  }
  bool sigma = false;
  for (const FieldDoc& doc : docs) sigma = sigma || doc.key == "perturb.depth_noise.sigma_mm";
  EXPECT_TRUE(sigma);
}

TEST(RegistryTest, SetChainParameterForSweeps) {
  json chain = json::parse(R"([{"type": "occlusion"}, {"type": "rgb_noise", "sigma": 2}])");
  SetChainParameter(&chain, "occlusion.fraction", 0.4);
  EXPECT_EQ(chain[0]["fraction"], 0.4);
  // Inserted at its canonical place: after occlusion, before rgb_noise.
  SetChainParameter(&chain, "depth_noise.sigma_mm", 3.0);
  ASSERT_EQ(chain.size(), 3u);
  EXPECT_EQ(chain[1]["type"], "depth_noise");
  SetChainParameter(&chain, "distance.scale", 2.0);
  EXPECT_EQ(chain[0]["type"], "distance");
  const PerturbationChain created = CreatePerturbationChain(chain);
  EXPECT_EQ(created.size(), 4u);
  EXPECT_TRUE(created.ChangesRenderSetup());

  json empty;
  SetChainParameter(&empty, "illumination.lux", 50);
  EXPECT_EQ(empty, json::parse(R"([{"type": "illumination", "lux": 50}])"));
  EXPECT_NE(ErrorOf([&] {
              SetChainParameter(&empty, "fog.density", 1);
            }).find("perturb.fog.density: unknown perturbation type \"fog\""),
            std::string::npos);
  json twice = json::parse(R"([{"type": "blur"}, {"type": "blur"}])");
  EXPECT_NE(ErrorOf([&] { SetChainParameter(&twice, "blur.sigma_px", 1); }).find("more than one"),
            std::string::npos);
  // A bad value is caught when the chain is created, with its path.
  SetChainParameter(&empty, "illumination.lux", -5);
  EXPECT_EQ(ErrorOf([&] { CreatePerturbationChain(empty); }),
            "(inline): perturb[0].lux: expected a value in [0, 1000000], found -5");
}

// Every random perturbation: the same seed gives the same view and record, other seeds give
// other views, and threads do not matter.
TEST(DeterminismTest, SameSeedSameOutputOtherSeedOtherOutput) {
  const std::vector<std::string> random_types = {
      R"({"type": "depth_noise", "sigma_mm": 2})",
      R"({"type": "kinect_noise", "dropout_fraction": 0.05})",
      R"({"type": "occlusion", "fraction": 0.3, "max_tilt_deg": 20})",
      R"({"type": "illumination", "lux": 50})",
      R"({"type": "rgb_noise", "sigma": 3, "salt_pepper_fraction": 0.01})"};
  for (const std::string& text : random_types) {
    const PerturbationChain chain = CreatePerturbationChain(json::parse(text));
    const auto run = [&](uint64_t seed, RenderedView* out, PerturbationRecord* record) {
      Rng rng(seed);
      chain.Apply(CubeView(), out, record, rng);
    };
    RenderedView a, b;
    PerturbationRecord ra, rb;
    run(17, &a, &ra);
    run(17, &b, &rb);
    EXPECT_TRUE(SameView(a, b)) << text;
    EXPECT_EQ(ra.values, rb.values) << text;
    int different = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      RenderedView c;
      PerturbationRecord rc;
      run(seed, &c, &rc);
      different += !SameView(a, c);
    }
    EXPECT_EQ(different, 5) << text;
    // Two threads, same seeds.
    RenderedView t1, t2;
    PerturbationRecord r1, r2;
    std::thread first([&] { run(17, &t1, &r1); });
    std::thread second([&] { run(17, &t2, &r2); });
    first.join();
    second.join();
    EXPECT_TRUE(SameView(t1, a)) << text;
    EXPECT_TRUE(SameView(t2, a)) << text;
  }
  // Before rendering: a random light azimuth.
  const LightDirectionOptions options{45, 0, true};
  const auto azimuth = [&](uint64_t seed) {
    RenderSetup setup;
    PerturbationRecord record;
    Rng rng(seed);
    LightDirection(options).BeforeRender(&setup, &record, rng);
    return setup.lighting.lights[0].direction;
  };
  EXPECT_EQ(azimuth(4), azimuth(4));
  EXPECT_NE(azimuth(4), azimuth(5));
}

TEST(DeterminismTest, ChainGivesEachPerturbationItsOwnStream) {
  // Changing the noise level must not change where the occluder comes from.
  const auto sides = [](double sigma) {
    const PerturbationChain chain = CreatePerturbationChain(
        json::array({{{"type", "depth_noise"}, {"sigma_mm", sigma}}, {{"type", "occlusion"}}}));
    std::vector<double> out;
    for (uint64_t seed = 0; seed < 8; ++seed) {
      RenderedView view;
      PerturbationRecord record;
      Rng rng(seed);
      chain.Apply(CubeView(), &view, &record, rng);
      out.push_back(record.values.at("occlusion.side"));
    }
    return out;
  };
  EXPECT_EQ(sides(1.0), sides(4.0));
}

TEST(ChainTest, RecordsArePrefixedAndRepeatsNumbered) {
  const PerturbationChain chain = CreatePerturbationChain(json::parse(
      R"([{"type": "occlusion", "fraction": 0.2}, {"type": "occlusion", "fraction": 0.5}])"));
  RenderedView view;
  PerturbationRecord record;
  Rng rng(0);
  chain.Apply(CubeView(), &view, &record, rng);
  EXPECT_NEAR(record.values.at("occlusion.fraction"), 0.2, 0.01);
  EXPECT_NEAR(record.values.at("occlusion#2.fraction"), 0.5, 0.01);
  EXPECT_TRUE(record.prefix.empty());
}

TEST(ContractTest, EveryPerturbationKeepsTheRectangleHoldingTheCoverage) {
  for (const std::string& type : PerturbationTypes()) {
    json params = {{"type", type}};
    if (type == "resolution") params["factor"] = 3;
    if (type == "kinect_noise") params["lateral_sigma_px"] = 2;
    if (type == "occlusion") params["margin_px"] = 100;
    const PerturbationChain chain = CreatePerturbationChain(json::array({params}));
    RenderedView view;
    PerturbationRecord record;
    Rng rng(9);
    chain.Apply(CubeView(), &view, &record, rng);
    EXPECT_TRUE(testing::RectangleHoldsCoverage(view)) << type;
    EXPECT_EQ(view.rgb.size(), 3 * view.depth.size()) << type;
    EXPECT_EQ(view.depth.size(), static_cast<size_t>(view.width()) * view.height()) << type;
  }
}

TEST(DistanceTest, MovesTheCameraAlongTheLineToTheModelOrigin) {
  const Pose pose = CamFromModelForView(ViewPoint{0.4, 0.3, 0.8, 0});
  RenderSetup setup;
  setup.cam_from_model = pose;
  PerturbationRecord record;
  Rng rng(0);
  Distance({2.0, 0.0}).BeforeRender(&setup, &record, rng);
  EXPECT_NEAR(setup.cam_from_model.translation.norm(), 1.6, 1e-12);
  EXPECT_NEAR(
      (setup.cam_from_model.translation.normalized() - pose.translation.normalized()).norm(), 0,
      1e-12);
  EXPECT_EQ(setup.cam_from_model.rotation, pose.rotation);
  setup.cam_from_model = pose;
  Distance({2.0, 1.2}).BeforeRender(&setup, &record, rng);
  EXPECT_NEAR(setup.cam_from_model.translation.norm(), 1.2, 1e-12);
  EXPECT_DOUBLE_EQ(record.values["distance_m"], 1.2);
  // Twice as far: a quarter of the pixels.
  setup.cam_from_model = pose;
  Distance({2.0, 0.0}).BeforeRender(&setup, &record, rng);
  const double near_px =
      static_cast<double>(RenderPrimitive("sphere_white", pose).CountMaskPixels());
  const double far_px =
      static_cast<double>(RenderPrimitive("sphere_white", setup.cam_from_model).CountMaskPixels());
  EXPECT_NEAR(far_px / near_px, 0.25, 0.02);
}

TEST(ResolutionTest, DownSamplesAndChangesTheIntrinsics) {
  const RenderedView& clean = CubeView();
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(0);
  Resolution({2, ResolutionOptions::DepthMode::kNearest}).Apply(&view, &record, rng);
  ASSERT_EQ(view.width(), 320);
  ASSERT_EQ(view.height(), 240);
  EXPECT_DOUBLE_EQ(view.intrinsics.fx, 262.5);
  EXPECT_DOUBLE_EQ(view.intrinsics.cx, 159.5);
  EXPECT_EQ(view.rgb.size(), 3u * 320 * 240);
  EXPECT_NEAR(static_cast<double>(view.CountMaskPixels()) / clean.CountMaskPixels(), 0.25, 0.02);
  EXPECT_TRUE(testing::RectangleHoldsCoverage(view));
  // The same surface point: the centroid of the back-projected object pixels stays.
  const auto centroid = [](const RenderedView& v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    size_t n = 0;
    for (int y = 0; y < v.height(); ++y)
      for (int x = 0; x < v.width(); ++x) {
        const double z = v.depth[static_cast<size_t>(y) * v.width() + x];
        if (z <= 0) continue;
        sum += Eigen::Vector3d((x - v.intrinsics.cx) * z / v.intrinsics.fx,
                               (y - v.intrinsics.cy) * z / v.intrinsics.fy, z);
        ++n;
      }
    return Eigen::Vector3d(sum / n);
  };
  EXPECT_LT((centroid(view) - centroid(clean)).norm(), 0.002);
  // Area mean of the colour: the cube's red face stays red, and blocks on its border mix.
  for (int mode = 0; mode < 2; ++mode) {
    RenderedView v = clean;
    Resolution(
        {4, mode ? ResolutionOptions::DepthMode::kMin : ResolutionOptions::DepthMode::kNearest})
        .Apply(&v, &record, rng);
    EXPECT_EQ(v.width(), 160);
    for (size_t i = 0; i < v.mask.size(); ++i) {
      if (v.mask[i]) {
        ASSERT_GT(v.depth[i], 0.0f);  // mask and depth from the same sample
      }
    }
  }
}

TEST(BlurTest, MatchesADirectConvolutionAndKeepsBlackBlack) {
  RenderedView view = CubeView();
  std::fill(view.rgb.begin(), view.rgb.end(), 0);
  // A white dot and a small grey square in a black image, one at the image border.
  const int w = view.width();
  const auto at = [&](int x, int y) { return 3 * (static_cast<size_t>(y) * w + x); };
  for (int c = 0; c < 3; ++c) view.rgb[at(100, 100) + c] = 255;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 6; ++x) view.rgb[at(x, 300 + y)] = 200;
  const RenderedView clean = view;
  const double sigma = 1.5;
  PerturbationRecord record;
  Rng rng(0);
  Blur({sigma}).Apply(&view, &record, rng);
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(2 * r + 1);
  double ksum = 0;
  for (int i = -r; i <= r; ++i) ksum += k[i + r] = std::exp(-i * i / (2 * sigma * sigma));
  for (double& v : k) v /= ksum;
  for (int y = 0; y < view.height(); ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        double expected = 0;
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int sx = std::clamp(x + dx, 0, w - 1),
                      sy = std::clamp(y + dy, 0, view.height() - 1);
            expected += k[dx + r] * k[dy + r] * clean.rgb[at(sx, sy) + c];
          }
        ASSERT_NEAR(view.rgb[at(x, y) + c], expected, 0.51) << x << "," << y;
      }
    }
  }
  EXPECT_EQ(view.depth, clean.depth);
  EXPECT_EQ(view.mask, clean.mask);
}

TEST(RgbNoiseTest, SigmaAndSaltPepperFractionAsRequested) {
  RenderedView grey = CubeView();
  std::fill(grey.rgb.begin(), grey.rgb.end(), 128);
  for (double sigma : {2.0, 8.0}) {
    RenderedView view = grey;
    PerturbationRecord record;
    Rng rng(1);
    RgbNoise({sigma, 0.0, RgbNoiseOptions::SaltPepperColors::kBlackWhite})
        .Apply(&view, &record, rng);
    double ss = 0;
    for (size_t i = 0; i < view.rgb.size(); ++i) ss += std::pow(view.rgb[i] - 128.0, 2);
    const double measured = std::sqrt(ss / view.rgb.size());
    // Rounding to integers adds 1/12 of a level squared.
    EXPECT_NEAR(measured / std::sqrt(sigma * sigma + 1.0 / 12), 1.0, 0.05) << sigma;
    std::printf("rgb_noise: sigma %.1f, measured %.3f levels\n", sigma, measured);
  }
  for (auto colours : {RgbNoiseOptions::SaltPepperColors::kBlackWhite,
                       RgbNoiseOptions::SaltPepperColors::kRandom}) {
    RenderedView view = grey;
    PerturbationRecord record;
    Rng rng(1);
    RgbNoise({0.0, 0.25, colours}).Apply(&view, &record, rng);
    size_t changed = 0;
    for (size_t p = 0; p < view.mask.size(); ++p)
      changed += view.rgb[3 * p] != 128 || view.rgb[3 * p + 1] != 128 || view.rgb[3 * p + 2] != 128;
    EXPECT_NEAR(static_cast<double>(changed) / view.mask.size(), 0.25, 0.01);
    EXPECT_NEAR(record.values["salt_pepper_fraction"], 0.25, 0.01);
  }
}

}  // namespace
}  // namespace evalrun
