// ESF: our seeded re-implementation against PCL's ESFEstimation, and its degenerate inputs.

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <pcl/features/esf.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "descriptors/esf.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

const Observation& CubeView() {
  static const Observation* view =
      new Observation(RenderObservation("cube_red", ViewPoint{0.5, 0.6, 1.15, 0.0}));
  return *view;
}

std::vector<float> PclEsf(const std::vector<Eigen::Vector3f>& xyz, unsigned int srand_seed) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& p : xyz) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
  esf.setInputCloud(cloud);
  pcl::PointCloud<pcl::ESFSignature640> out;
  std::srand(srand_seed);  // PCL reseeds from time() anyway: its result varies per second
  esf.compute(out);
  return std::vector<float>(std::begin(out[0].histogram), std::end(out[0].histogram));
}

TEST(Esf, HistogramSumsToOne) {
  const std::vector<float> h = ComputeEsfHistogram(CubeView().points.xyz, 20000, 7);
  ASSERT_EQ(h.size(), 640u);
  double sum = 0;
  for (float v : h) {
    EXPECT_GE(v, 0.0f);
    sum += v;
  }
  EXPECT_NEAR(sum, 1.0, 1e-5);
}

TEST(Esf, SeedFixesTheSample) {
  const auto& xyz = CubeView().points.xyz;
  EXPECT_EQ(ComputeEsfHistogram(xyz, 20000, 7), ComputeEsfHistogram(xyz, 20000, 7));
  EXPECT_NE(ComputeEsfHistogram(xyz, 20000, 7), ComputeEsfHistogram(xyz, 20000, 8));
}

TEST(Esf, MatchesPclWithinSamplingNoise) {
  // Two of our seeds differ by sampling noise only; PCL's histogram must be as close to ours as
  // that (a binning or weighting mistake shows up as a several-fold larger distance).
  const auto& xyz = CubeView().points.xyz;
  const std::vector<float> ours_a = ComputeEsfHistogram(xyz, 20000, 1);
  const std::vector<float> ours_b = ComputeEsfHistogram(xyz, 20000, 2);
  const std::vector<float> pcl_a = PclEsf(xyz, 1);
  const double noise = RelativeL1(ours_a, ours_b);
  const double to_pcl = RelativeL1(ours_a, pcl_a);
  std::printf("[ esf      ] relative L1: ours vs ours %.4f, ours vs PCL %.4f\n", noise, to_pcl);
  EXPECT_LT(to_pcl, 1.5 * noise + 0.005);
  // Block by block too: each of the 10 sub-histograms has the same mass as PCL's.
  for (int block = 0; block < 10; ++block) {
    double ours = 0, theirs = 0;
    for (int i = 0; i < 64; ++i) {
      ours += ours_a[block * 64 + i];
      theirs += pcl_a[block * 64 + i];
    }
    EXPECT_NEAR(ours, theirs, 0.01 + 0.05 * theirs) << "block " << block;
  }
}

TEST(Esf, FewerSamplesStillNormalised) {
  const std::vector<float> h = ComputeEsfHistogram(CubeView().points.xyz, 500, 3);
  double sum = 0;
  for (float v : h) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
}

TEST(Esf, DegenerateCloudsThrowInsteadOfLooping) {
  std::vector<Eigen::Vector3f> line, same;
  for (int i = 0; i < 100; ++i) {
    line.emplace_back(0.001f * i, 0.002f * i, 1);
    same.emplace_back(0.5f, 0.5f, 1);
  }
  EXPECT_THROW(ComputeEsfHistogram(line, 20000, 1), DescriptorError);
  EXPECT_THROW(ComputeEsfHistogram(same, 20000, 1), DescriptorError);
  EXPECT_THROW(ComputeEsfHistogram({{0, 0, 1}, {1, 0, 1}}, 20000, 1), DescriptorError);
  const std::vector<float> triangle =
      ComputeEsfHistogram({{0, 0, 1}, {0.1f, 0, 1}, {0, 0.1f, 1}}, 20000, 1);
  EXPECT_EQ(triangle.size(), 640u);
}

TEST(Esf, NeedsNoNormals) {
  Observation observation = CubeView();
  observation.points.normals.clear();
  const auto esf = CreateEsf();
  EXPECT_EQ(esf->Compute(observation).histograms, esf->Compute(CubeView()).histograms);
}

}  // namespace
}  // namespace evalrun::descriptors_testing
