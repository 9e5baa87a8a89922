#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/view_sampling.h"
#include "perturb/depth_noise.h"
#include "perturb/kinect_noise.h"
#include "perturb/test_views.h"

namespace evalrun {
namespace {

using testing::FacingPlane;
using testing::RenderPrimitive;

// Depth deviations of the perturbed view from the clean one, over pixels valid in both.
struct Deviations {
  double sum = 0, sum_sq = 0;
  size_t n = 0;
  void Add(const RenderedView& clean, const RenderedView& noisy) {
    for (size_t i = 0; i < clean.depth.size(); ++i) {
      if (clean.depth[i] <= 0.0f || noisy.depth[i] <= 0.0f) continue;
      const double d = static_cast<double>(noisy.depth[i]) - clean.depth[i];
      sum += d;
      sum_sq += d * d;
      ++n;
    }
  }
  double mean() const { return sum / n; }
  double sigma() const { return std::sqrt(sum_sq / n - mean() * mean()); }
};

TEST(DepthNoiseTest, SigmaOnAFlatSlabMatchesTheRequest) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.8));
  ASSERT_GT(clean.CountMaskPixels(), 5000u);
  for (double sigma_mm : {0.5, 1.0, 2.5, 5.0}) {
    RenderedView view = clean;
    PerturbationRecord record;
    Rng rng(7);
    DepthNoise({sigma_mm}).Apply(&view, &record, rng);
    Deviations dev;
    dev.Add(clean, view);
    EXPECT_EQ(dev.n, clean.CountMaskPixels());
    EXPECT_NEAR(dev.sigma() * 1e3 / sigma_mm, 1.0, 0.05) << sigma_mm;
    EXPECT_LT(std::fabs(dev.mean()), 4 * sigma_mm * 1e-3 / std::sqrt(dev.n));
    EXPECT_NEAR(record.values["sigma_mm"], dev.sigma() * 1e3, 0.01 * sigma_mm);
    // Only depth changes, only where there was depth.
    EXPECT_EQ(view.rgb, clean.rgb);
    EXPECT_EQ(view.mask, clean.mask);
    for (size_t i = 0; i < view.depth.size(); ++i) {
      if (clean.depth[i] == 0.0f) {
        ASSERT_EQ(view.depth[i], 0.0f);
      }
    }
    std::printf("depth_noise: requested %.1f mm, measured %.3f mm over %zu px\n", sigma_mm,
                dev.sigma() * 1e3, dev.n);
  }
}

// Nguyen, Izadi & Lovell 2012, written out independently of the implementation.
double NguyenAxialSigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }

KinectNoiseOptions AxialOnly() {
  KinectNoiseOptions options;
  options.lateral_sigma_px = 0;
  options.disparity_subpixel = 0;
  options.edge_dropout_px = 0;
  options.dropout_fraction = 0;
  return options;
}

TEST(KinectNoiseTest, AxialSigmaGrowsWithDistanceAsNguyenEtAl) {
  const KinectNoise kinect(AxialOnly());
  std::vector<double> measured;
  for (double z : {0.6, 1.5, 3.0}) {
    const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(z));
    ASSERT_GT(clean.CountMaskPixels(), 300u) << z;
    Deviations dev;
    for (uint64_t seed = 0; dev.n < 20000; ++seed) {
      RenderedView view = clean;
      PerturbationRecord record;
      Rng rng(seed);
      kinect.Apply(&view, &record, rng);
      dev.Add(clean, view);
    }
    const double expected = NguyenAxialSigma(z);
    EXPECT_NEAR(dev.sigma() / expected, 1.0, 0.10) << z;
    measured.push_back(dev.sigma());
    std::printf("kinect_noise axial: z %.1f m: formula %.3f mm, measured %.3f mm (%zu px)\n", z,
                expected * 1e3, dev.sigma() * 1e3, dev.n);
  }
  EXPECT_LT(measured[0], measured[1]);
  EXPECT_LT(measured[1], measured[2]);
}

// On a plane turned 65 degrees away, the angle term adds 0.1 mm / sqrt(z) * 12 = ~1.2 mm: the
// residuals divided by the full model sigma (normal known from the pose) have unit spread.
TEST(KinectNoiseTest, AxialSigmaFollowsTheSurfaceAngle) {
  const double tilt = 65.0 * M_PI / 180.0;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Pose facing = FacingPlane(0.0);
  const Pose pose(turn * facing.rotation, Eigen::Vector3d(0, 0, 0.9));
  const RenderedView clean = RenderPrimitive("plane_white", pose);
  const Eigen::Vector3d normal = pose.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d centre = pose * Eigen::Vector3d(0, 0, 0.0025);
  const Intrinsics& k = clean.intrinsics;
  const int w = clean.width();
  // Pixels on the front face, two pixels away from anything else.
  std::vector<uint8_t> front(clean.depth.size(), 0);
  std::vector<double> sigma(clean.depth.size(), 0);
  for (int y = 0; y < clean.height(); ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const Eigen::Vector3d ray((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1);
      const double z = normal.dot(centre) / normal.dot(ray);
      if (clean.depth[i] <= 0 || std::fabs(clean.depth[i] - z) > 5e-4) continue;
      front[i] = 1;
      const double theta = std::acos(std::fabs(normal.dot(ray.normalized())));
      const double r = theta / (M_PI / 2 - theta);
      sigma[i] = NguyenAxialSigma(z) + 0.0001 / std::sqrt(z) * r * r;
    }
  }
  for (const bool angle_term : {true, false}) {
    KinectNoiseOptions options = AxialOnly();
    options.angle_term = angle_term;
    const KinectNoise kinect(options);
    double sum_sq = 0;
    size_t n = 0;
    for (uint64_t seed = 0; n < 20000; ++seed) {
      RenderedView view = clean;
      PerturbationRecord record;
      Rng rng(seed);
      kinect.Apply(&view, &record, rng);
      for (int y = 2; y < clean.height() - 2; ++y) {
        for (int x = 2; x < w - 2; ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          bool inside = true;
          for (int dy = -2; dy <= 2 && inside; ++dy)
            for (int dx = -2; dx <= 2 && inside; ++dx) inside = front[i + dy * w + dx] != 0;
          if (!inside) continue;
          const double e = (view.depth[i] - clean.depth[i]) / sigma[i];
          sum_sq += e * e;
          ++n;
        }
      }
      ASSERT_GT(n, 0u);
    }
    const double spread = std::sqrt(sum_sq / n);
    if (angle_term) {
      EXPECT_NEAR(spread, 1.0, 0.07);
    } else {
      EXPECT_LT(spread, 0.85);  // without the term the model is too optimistic
    }
    std::printf("kinect_noise at 65 deg, angle_term %d: residual / model sigma = %.3f (%zu px)\n",
                angle_term, spread, n);
  }
}

TEST(KinectNoiseTest, AngleTermGrowsTowardsGrazingAngles) {
  EXPECT_DOUBLE_EQ(KinectNoise::AxialSigma(1.0, 0.0, true), NguyenAxialSigma(1.0));
  const double at60 = KinectNoise::AxialSigma(1.0, M_PI / 3, true);
  // 0.1 mm * (pi/3)^2 / (pi/6)^2 = 0.4 mm on top.
  EXPECT_NEAR(at60 - NguyenAxialSigma(1.0), 0.0004, 1e-9);
  EXPECT_DOUBLE_EQ(KinectNoise::AxialSigma(1.0, M_PI / 3, false), NguyenAxialSigma(1.0));
}

TEST(KinectNoiseTest, QuantisesDisparityInEighthPixels) {
  KinectNoiseOptions options = AxialOnly();
  options.axial_scale = 0;
  options.disparity_subpixel = 8;
  const double bf = options.baseline_m * options.ir_focal_px;
  for (double z : {0.6, 1.5, 3.0}) {
    const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(z));
    RenderedView view = clean;
    PerturbationRecord record;
    Rng rng(1);
    KinectNoise(options).Apply(&view, &record, rng);
    size_t checked = 0;
    for (size_t i = 0; i < view.depth.size(); ++i) {
      if (view.depth[i] <= 0.0f) continue;
      const double steps = 8 * bf / view.depth[i];
      ASSERT_NEAR(steps, std::round(steps), 2e-3) << z;
      // The nearest level: within half a step of the true depth.
      const double step = z * z / (8 * bf);
      ASSERT_LE(std::fabs(view.depth[i] - clean.depth[i]), 0.5 * step * 1.01 + 1e-6);
      ++checked;
    }
    EXPECT_EQ(checked, clean.CountMaskPixels());
  }
}

TEST(KinectNoiseTest, RandomDropoutRemovesTheRequestedFraction) {
  KinectNoiseOptions options = AxialOnly();
  options.dropout_fraction = 0.2;
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.6));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(3);
  KinectNoise(options).Apply(&view, &record, rng);
  size_t valid = 0;
  for (float d : view.depth) valid += d > 0.0f;
  const double lost = 1.0 - static_cast<double>(valid) / clean.CountMaskPixels();
  EXPECT_NEAR(lost, 0.2, 0.02);
  EXPECT_NEAR(record.values["dropout_fraction"], lost, 1e-9);
  EXPECT_EQ(view.mask, clean.mask);  // the object is still there, its depth is not
}

TEST(KinectNoiseTest, EdgeDropoutRemovesSamplesNearTheSilhouette) {
  KinectNoiseOptions options = AxialOnly();
  options.axial_scale = 0;
  options.edge_dropout_px = 2;
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.6));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(3);
  KinectNoise(options).Apply(&view, &record, rng);
  const int w = view.width();
  size_t kept = 0;
  for (int y = 2; y < view.height() - 2; ++y) {
    for (int x = 2; x < w - 2; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (clean.depth[i] <= 0.0f) continue;
      // Distance (Chebyshev) to the nearest pixel without depth.
      int nearest = 3;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (clean.depth[i + dy * w + dx] <= 0.0f)
            nearest = std::min(nearest, std::max(std::abs(dx), std::abs(dy)));
      // Within 2 px of the discontinuity, i.e. the two rings next to the background, are lost.
      if (nearest <= 2) {
        ASSERT_EQ(view.depth[i], 0.0f) << x << "," << y;
      } else {
        ASSERT_EQ(view.depth[i], clean.depth[i]) << x << "," << y;
        ++kept;
      }
    }
  }
  EXPECT_GT(kept, 5000u);
}

TEST(KinectNoiseTest, LateralJitterMakesTheSilhouetteRaggedAndKeepsTheRectangle) {
  KinectNoiseOptions options = AxialOnly();
  options.axial_scale = 0;
  options.lateral_sigma_px = 0.8;
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.6));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(5);
  KinectNoise(options).Apply(&view, &record, rng);
  size_t gained = 0, lost = 0, valid = 0;
  for (size_t i = 0; i < view.depth.size(); ++i) {
    gained += clean.depth[i] == 0.0f && view.depth[i] > 0.0f;
    lost += clean.depth[i] > 0.0f && view.depth[i] == 0.0f;
    valid += view.depth[i] > 0.0f;
  }
  EXPECT_GT(gained, 50u);
  EXPECT_GT(lost, 50u);
  // Shifts move samples across the border both ways: the area stays about the same.
  EXPECT_NEAR(static_cast<double>(valid) / clean.CountMaskPixels(), 1.0, 0.02);
  EXPECT_TRUE(testing::RectangleHoldsCoverage(view));
  EXPECT_EQ(view.mask, clean.mask);
}

TEST(KinectNoiseTest, DefaultModelOnARenderedSphereKeepsTheContract) {
  const ViewPoint vp{0.3, 0.5, 1.2, 0};
  const RenderedView clean = RenderPrimitive("sphere_white", CamFromModelForView(vp));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(11);
  KinectNoise(KinectNoiseOptions{}).Apply(&view, &record, rng);
  EXPECT_TRUE(testing::RectangleHoldsCoverage(view));
  EXPECT_GT(record.values["dropout_fraction"], 0.0);
  EXPECT_LT(record.values["dropout_fraction"], 0.3);
  // Mean model sigma at ~1.15 m: 1.2 + 1.9 * 0.75^2 = 2.27 mm, plus the angle term at the rim.
  EXPECT_GT(record.values["axial_sigma_mm"], 2.0);
  EXPECT_LT(record.values["axial_sigma_mm"], 4.0);
}

}  // namespace
}  // namespace evalrun
