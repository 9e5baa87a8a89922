// The contract every descriptor of the registry faces (after PCL's feature tests): sizes,
// determinism across calls and threads, invariance to translation and point order, clean
// failures on degenerate input, and shape-only behaviour on the primitives.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "descriptors/descriptor.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

const Document& TestDocument() {
  static const Document* document = [] {
    auto* d = new Document;
    d->path = "contract_test.json";
    return d;
  }();
  return *document;
}

std::unique_ptr<Descriptor> Create(const std::string& type) {
  return CreateDescriptor({{"type", type}}, "descriptors[0]", TestDocument());
}

// A generic view of an 8 cm cube at 1.15 m: three faces, about 2,000 points.
const ViewPoint kView{0.5, 0.6, 1.15, 0.0};

const Observation& CachedView(const std::string& object_id) {
  return CachedObservation(object_id, kView);
}

// How far a translated copy may drift, relative L1: only a sample, point or voxel sitting on a
// bin edge can move (the log lines show the measured drift, mostly exactly 0).
constexpr double kTranslationTolerance = 0.01;

// Views to translate. OUR-CVFH's frames are ill-defined on faces whose in-plane spread is
// isotropic (the cube's squares, the cylinder's disk: any x axis fits), so rounding turns them
// and the octant half of the histogram with them; PCL's ambiguity test only looks at the sign
// of x. It gets views whose regions have a defined axis.
std::vector<std::string> TranslationViews(const std::string& type) {
  if (type == "ourcvfh") return {"cone_red", "torus_red", "mustard_bottle"};
  return {"cube_red", "sphere_red", "cone_red"};
}

class DescriptorContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { descriptor_ = Create(GetParam()); }
  std::unique_ptr<Descriptor> descriptor_;
};

TEST_P(DescriptorContract, HistogramsHaveTheDeclaredDimension) {
  EXPECT_EQ(descriptor_->name(), GetParam());
  const Observation& cube = CachedView("cube_red");
  ASSERT_GT(cube.points.size(), 1500u);
  ASSERT_LT(cube.points.size(), 3000u);
  const Signature signature = descriptor_->Compute(cube);
  ASSERT_FALSE(signature.empty());
  for (const std::vector<float>& h : signature.histograms) {
    EXPECT_EQ(h.size(), descriptor_->dimension());
    for (float v : h) EXPECT_TRUE(std::isfinite(v) && v >= 0) << v;
  }
  if (!signature.frames.empty()) {
    EXPECT_EQ(signature.frames.size(), signature.histograms.size());
    EXPECT_EQ(signature.frame_valid.size(), signature.histograms.size());
  }
  // A registered distance: its name parses back to it.
  const DistanceType distance = descriptor_->default_distance();
  EXPECT_EQ(ParseDistance(DistanceName(distance)), distance) << DistanceName(distance);
}

TEST_P(DescriptorContract, SameInputGivesIdenticalOutput) {
  const Observation& cube = CachedView("cube_red");
  const Signature a = descriptor_->Compute(cube);
  const Signature b = descriptor_->Compute(cube);
  EXPECT_EQ(a.histograms, b.histograms);
  EXPECT_EQ(a.frame_valid, b.frame_valid);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].rotation, b.frames[i].rotation);
    EXPECT_EQ(a.frames[i].translation, b.frames[i].translation);
  }
}

TEST_P(DescriptorContract, ConcurrentCallsGiveTheSingleThreadedResult) {
  const std::vector<std::string> objects = {"cube_red", "sphere_red", "cone_red", "torus_red"};
  std::vector<std::vector<std::vector<float>>> expected;
  for (const std::string& id : objects)
    expected.push_back(descriptor_->Compute(CachedView(id)).histograms);
  // One descriptor shared by two threads, each going through the views in a different order.
  std::vector<std::vector<std::vector<float>>> results[2];
  for (auto& r : results) r.resize(objects.size());
  std::thread threads[2];
  for (int t = 0; t < 2; ++t) {
    threads[t] = std::thread([&, t] {
      for (int round = 0; round < 2; ++round) {
        for (size_t k = 0; k < objects.size(); ++k) {
          const size_t i = t == 0 ? k : objects.size() - 1 - k;
          results[t][i] = descriptor_->Compute(CachedView(objects[i])).histograms;
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < 2; ++t) {
    for (size_t i = 0; i < objects.size(); ++i) EXPECT_EQ(results[t][i], expected[i]) << objects[i];
  }
}

// The largest relative L1 from each histogram of `a` to its nearest histogram in `b`.
double WorstNearestDistance(const Signature& a, const Signature& b) {
  double worst = 0;
  for (const auto& ha : a.histograms) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& hb : b.histograms) best = std::min(best, RelativeL1(ha, hb));
    worst = std::max(worst, best);
  }
  return worst;
}

TEST_P(DescriptorContract, TranslatingTheObservationKeepsTheDescriptor) {
  for (const std::string& id : TranslationViews(GetParam())) {
    const Observation& view = CachedView(id);
    const Signature original = descriptor_->Compute(view);
    // Points and viewpoint together (VFH and its kin depend on the viewpoint by design).
    const Signature moved = descriptor_->Compute(
        Transformed(view, Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.13, -0.07, 0.21))));
    ASSERT_EQ(moved.histograms.size(), original.histograms.size()) << id;
    const double drift =
        std::max(WorstNearestDistance(original, moved), WorstNearestDistance(moved, original));
    std::printf("[ drift    ] %s %s: relative L1 %.2e after translation\n", GetParam().c_str(),
                id.c_str(), drift);
    // GRSD2 re-estimates normals at 2 cm in float at the points' absolute position: moving the
    // cloud re-rounds them and flips a few voxels whose RSD radii sit on a class boundary (1.3 %
    // measured on the cube; PCL's GRSD, on the shared normals, drifts 0).
    const double tolerance =
        GetParam() == "grsd2" ? 2 * kTranslationTolerance : kTranslationTolerance;
    EXPECT_LE(drift, tolerance) << id;
  }
}

TEST_P(DescriptorContract, PointOrderDoesNotMatter) {
  // Exactly: every descriptor sorts the points into one canonical order first.
  for (const char* id : {"cube_red", "torus_red"}) {
    const Observation& view = CachedView(id);
    const Signature original = descriptor_->Compute(view);
    for (uint64_t seed : {1u, 2u}) {
      const Signature shuffled = descriptor_->Compute(Shuffled(view, seed));
      EXPECT_EQ(shuffled.histograms, original.histograms) << id;
      EXPECT_EQ(shuffled.frame_valid, original.frame_valid) << id;
    }
  }
}

TEST_P(DescriptorContract, FewerThanThreePointsIsADescriptorError) {
  for (size_t n = 0; n < 3; ++n) {
    Observation small = Subsampled(CachedView("cube_red"), 1);
    small.points.xyz.resize(n);
    small.points.rgb.resize(n);
    small.points.normals.resize(n);
    EXPECT_THROW(descriptor_->Compute(small), DescriptorError) << n << " points";
  }
}

// Never a crash or a hang: either a histogram of the right size or a DescriptorError.
void ExpectHistogramOrDescriptorError(const Descriptor& descriptor, const Observation& o,
                                      const std::string& what) {
  try {
    const Signature s = descriptor.Compute(o);
    ASSERT_FALSE(s.empty()) << what;
    for (const auto& h : s.histograms) {
      EXPECT_EQ(h.size(), descriptor.dimension()) << what;
      for (float v : h) EXPECT_TRUE(std::isfinite(v)) << what;
    }
  } catch (const DescriptorError& e) {
    EXPECT_NE(std::string(e.what()).find(std::string(descriptor.name())), std::string::npos)
        << e.what();
  }
}

TEST_P(DescriptorContract, DegenerateInputFailsCleanly) {
  const Eigen::Vector3f normal(0, 0, -1);
  Observation three, line, same, nan;
  three.id = "three";
  line.id = "line";
  same.id = "same";
  nan.id = "nan";
  for (const Eigen::Vector3f& p :
       {Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0.05f, 0, 1), Eigen::Vector3f(0, 0.05f, 1.01f)}) {
    three.points.xyz.push_back(p);
    three.points.normals.push_back(normal);
  }
  for (int i = 0; i < 200; ++i) {
    line.points.xyz.emplace_back(0.001f * i, 0, 1);
    line.points.normals.push_back(normal);
    same.points.xyz.emplace_back(0.1f, 0.2f, 1);
    same.points.normals.push_back(normal);
  }
  nan = same;
  nan.points.xyz[7].x() = std::numeric_limits<float>::quiet_NaN();
  ExpectHistogramOrDescriptorError(*descriptor_, three, "three points");
  ExpectHistogramOrDescriptorError(*descriptor_, line, "collinear points");
  ExpectHistogramOrDescriptorError(*descriptor_, same, "coincident points");
  EXPECT_THROW(descriptor_->Compute(nan), DescriptorError);
}

TEST_P(DescriptorContract, ColourDoesNotMatter) {
  // Same geometry, other colour: the rendered depth and so the points are identical.
  const Signature red = descriptor_->Compute(CachedView("sphere_red"));
  const Signature blue = descriptor_->Compute(CachedView("sphere_blue"));
  // The VOSCH family's colour descriptors must see the change instead.
  const std::string type = GetParam();
  if (type == "c3hlac" || type == "vosch" || type == "convosch" || type == "vcsh") {
    EXPECT_NE(red.histograms, blue.histograms);
    return;
  }
  EXPECT_EQ(red.histograms, blue.histograms);
}

TEST_P(DescriptorContract, DifferentShapesGiveClearlyDifferentHistograms) {
  const Signature sphere = descriptor_->Compute(CachedView("sphere_red"));
  const Signature cube = descriptor_->Compute(CachedView("cube_red"));
  // Closest pair over the signatures' histograms, so multi-histogram descriptors count too.
  const double distance =
      std::min(WorstNearestDistance(sphere, cube), WorstNearestDistance(cube, sphere));
  std::printf("[ shapes   ] %s: sphere vs cube relative L1 %.3f\n", GetParam().c_str(), distance);
  EXPECT_GT(distance, 0.1);
}

TEST_P(DescriptorContract, OptionsRecreateTheSameDescriptor) {
  const nlohmann::json options = descriptor_->options();
  EXPECT_EQ(options.at("type"), GetParam());
  const auto copy = CreateDescriptor(options, "descriptors[0]", TestDocument());
  EXPECT_EQ(copy->options(), options);
  EXPECT_EQ(copy->Compute(CachedView("cone_red")).histograms,
            descriptor_->Compute(CachedView("cone_red")).histograms);
}

// Image descriptors (CCH and its X-Y histogram baseline, cch.h) describe Observation::view
// with palettes fitted to training images: these cloud-only observations are not their input
// (cch_test.cc holds their contract). Here they must only refuse such input cleanly.
bool IsImageDescriptor(const std::string& type) { return type == "cch" || type == "xy_histogram"; }

std::vector<std::string> CloudDescriptorNames() {
  std::vector<std::string> names;
  for (const std::string& name : DescriptorNames())
    if (!IsImageDescriptor(name)) names.push_back(name);
  return names;
}

TEST(ImageDescriptorContract, CloudOnlyObservationsAreDescriptorErrors) {
  for (const std::string& name : DescriptorNames()) {
    if (!IsImageDescriptor(name)) continue;
    EXPECT_THROW(Create(name)->Compute(CachedView("cube_red")), DescriptorError) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(AllDescriptors, DescriptorContract,
                         ::testing::ValuesIn(CloudDescriptorNames()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });

}  // namespace
}  // namespace evalrun::descriptors_testing
