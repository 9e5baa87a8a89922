// OUR-CVFH: its reference frames (direction, handedness, rigid-motion equivariance), PCL's
// no-cluster fallback, agreement with pcl::OURCVFHEstimation, and the degenerate region that
// made PCL abort.

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <pcl/features/our_cvfh.h>

#include "descriptors/ourcvfh.h"
#include "descriptors/pcl_conversion.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

const ViewPoint kView{0.5, 0.6, 1.15, 0.0};

Pose SomeMotion() {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix();
  return Pose(r, Eigen::Vector3d(0.05, -0.12, 0.3));
}

double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationAngleBetween(a, b) * 180.0 / M_PI;
}

TEST(OurCvfh, FramesAreRotationsAtTheRegionsFacingTheCamera) {
  const auto ourcvfh = CreateOurCvfh();
  for (const char* id : {"cube_red", "cone_red", "cylinder_red"}) {
    const Observation o = RenderObservation(id, kView);
    const Signature s = ourcvfh->Compute(o);
    ASSERT_FALSE(s.empty()) << id;
    ASSERT_EQ(s.frames.size(), s.histograms.size()) << id;
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3f& p : o.points.xyz) box.extend(p.cast<double>());
    for (size_t i = 0; i < s.frames.size(); ++i) {
      ASSERT_TRUE(s.frame_valid[i]) << id;
      const Pose& f = s.frames[i];
      EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-9) << id;
      EXPECT_TRUE((f.rotation.transpose() * f.rotation).isIdentity(1e-9)) << id;
      // The origin is a region's centroid, inside the object's box; z is the region's mean
      // normal, which faces the camera.
      EXPECT_TRUE(box.contains(f.translation)) << id;
      const Eigen::Vector3d to_camera = -f.translation.normalized();
      EXPECT_GT(f.rotation.col(2).dot(to_camera), 0.2) << id;
    }
  }
}

TEST(OurCvfh, FramesFollowARigidMotionOfTheObservation) {
  // Moving the points, normals and viewpoint by M must give frames M * cam_from_frame: the
  // frame_from_cam direction of PCL's transforms, inverted, and the viewpoint shift undone.
  // Views whose smooth regions have a defined in-plane axis (see contract_test.cc: a square face
  // or a disk leaves SGURF's x axis to rounding).
  const auto ourcvfh = CreateOurCvfh();
  const Pose motion = SomeMotion();
  for (const char* id : {"cone_red", "torus_red", "cracker_box", "mustard_bottle"}) {
    const Observation o = RenderObservation(id, kView);
    const Signature before = ourcvfh->Compute(o);
    const Signature after = ourcvfh->Compute(Transformed(o, motion));
    ASSERT_EQ(after.frames.size(), before.frames.size()) << id;
    for (size_t i = 0; i < before.frames.size(); ++i) {
      const Pose expected = motion * before.frames[i];
      double best_angle = std::numeric_limits<double>::infinity(), best_offset = 0;
      for (const Pose& f : after.frames) {
        const double angle = AngleDeg(f.rotation, expected.rotation);
        if (angle < best_angle) {
          best_angle = angle;
          best_offset = (f.translation - expected.translation).norm();
        }
      }
      std::printf("[ frame    ] %s frame %zu: %.3f deg, %.3f mm off\n", id, i, best_angle,
                  best_offset * 1000);
      EXPECT_LT(best_angle, 2.0) << id << " frame " << i;
      EXPECT_LT(best_offset, 0.002) << id << " frame " << i;
    }
  }
}

TEST(OurCvfh, AligningFramesRecoversTheMotion) {
  // The pose path of the pipeline: cam_from_model = cam_from_frame_scene * frame_from_cam_train
  // * train_cam_from_model, here with the training view as the "model".
  const Observation train = RenderObservation("cone_red", kView);
  const Pose motion = SomeMotion();
  const auto ourcvfh = CreateOurCvfh();
  const Signature a = ourcvfh->Compute(train);
  const Signature b = ourcvfh->Compute(Transformed(train, motion));
  ASSERT_FALSE(a.frames.empty());
  ASSERT_EQ(a.frames.size(), b.frames.size());
  const Pose recovered = b.frames[0] * a.frames[0].Inverse();
  EXPECT_LT(AngleDeg(recovered.rotation, motion.rotation), 2.0);
  EXPECT_LT((recovered.translation - motion.translation).norm(), 0.005);
}

TEST(OurCvfh, NoSmoothRegionGivesOneVfhWithAnInvalidFrame) {
  // 60 points: fewer than min_points (100), so PCL finds no cluster and falls back to a VFH.
  const Observation o = Subsampled(RenderObservation("sphere_red", kView), 35);
  ASSERT_LT(o.points.size(), 100u);
  ASSERT_GT(o.points.size(), 40u);
  const Signature s = CreateOurCvfh()->Compute(o);
  ASSERT_EQ(s.histograms.size(), 1u);
  ASSERT_EQ(s.frame_valid.size(), 1u);
  EXPECT_FALSE(s.frame_valid[0]);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : o.points.xyz) centroid += p.cast<double>();
  centroid /= static_cast<double>(o.points.size());
  EXPECT_LT((s.frames[0].translation - centroid).norm(), 1e-5);
  EXPECT_TRUE(s.frames[0].rotation.isIdentity());
}

TEST(OurCvfh, EachRegionHasOneToFourFrames) {
  const Observation o = RenderObservation("cube_red", kView);
  OurCvfhOptions options;
  const Signature s = CreateOurCvfh(options)->Compute(o);
  // A cube shows up to three faces: at most 3 regions x 4 frames.
  EXPECT_GE(s.histograms.size(), 1u);
  EXPECT_LE(s.histograms.size(), 12u);
  // A fresh PCL estimator per call: a second call gives as many frames, not twice as many.
  EXPECT_EQ(CreateOurCvfh(options)->Compute(o).frames.size(), s.frames.size());
}

// pcl::OURCVFHEstimation on exactly what the descriptor feeds it (viewpoint-centred points in
// canonical order, curvature as the descriptor estimates it), as a Signature.
Signature PclOurCvfh(const Observation& o, const OurCvfhOptions& options) {
  const Eigen::Vector3d origin = o.points.viewpoint.cast<double>();
  descriptors_internal::PclCloud cloud = descriptors_internal::ToPclCloud(o.points, origin, true);
  const descriptors_internal::PclTree::Ptr tree = descriptors_internal::MakeTree(cloud.xyz);
  const CvfhOptions& c = options.clusters;
  descriptors_internal::EstimateCurvature(*tree, c.curvature_radius, &cloud);
  pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> pcl_ourcvfh;
  pcl_ourcvfh.setSearchMethod(tree);
  pcl_ourcvfh.setInputCloud(cloud.xyz);
  pcl_ourcvfh.setInputNormals(cloud.normals);
  pcl_ourcvfh.setEPSAngleThreshold(static_cast<float>(c.eps_angle));
  pcl_ourcvfh.setCurvatureThreshold(static_cast<float>(c.curvature_threshold));
  pcl_ourcvfh.setClusterTolerance(static_cast<float>(c.cluster_tolerance));
  pcl_ourcvfh.setRadiusNormals(static_cast<float>(c.cluster_normal_radius));
  pcl_ourcvfh.setMinPoints(static_cast<size_t>(c.min_points));
  pcl_ourcvfh.setNormalizeBins(c.normalize_bins);
  pcl_ourcvfh.setRefineClusters(static_cast<float>(options.refine_clusters));
  pcl_ourcvfh.setAxisRatio(static_cast<float>(options.axis_ratio));
  pcl_ourcvfh.setMinAxisValue(static_cast<float>(options.min_axis_value));
  pcl::PointCloud<pcl::VFHSignature308> output;
  pcl_ourcvfh.compute(output);
  std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> transforms;
  std::vector<bool> valid;
  pcl_ourcvfh.getTransforms(transforms);
  pcl_ourcvfh.getValidTransformsVec(valid);
  Signature s;
  for (size_t i = 0; i < output.size(); ++i) {
    s.histograms.emplace_back(std::begin(output[i].histogram), std::end(output[i].histogram));
    // cam_from_frame as ourcvfh.cc makes it: PCL's frame_from_cam inverted, y flipped, the
    // rotation re-orthonormalised.
    const Eigen::Matrix4d m = transforms[i].cast<double>();
    Eigen::Matrix3d r = m.topLeftCorner<3, 3>().transpose();
    const Eigen::Vector3d t = -(r * m.topRightCorner<3, 1>()) + origin;
    if (r.determinant() < 0) r.col(1) = -r.col(1);
    r = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    s.frames.emplace_back(r, t);
    s.frame_valid.push_back(valid[i]);
  }
  return s;
}

// PclOurCvfh in a child process, since PCL aborts on some views (see below): the histograms and
// frames through a pipe, or nullopt when PCL died.
std::optional<Signature> PclOurCvfhInChild(const Observation& o, const OurCvfhOptions& options) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    const int null_fd = open("/dev/null", O_WRONLY);  // PCL's failed assertion, if it aborts
    if (null_fd >= 0) dup2(null_fd, 2);
    const Signature s = PclOurCvfh(o, options);
    std::vector<double> out{static_cast<double>(s.histograms.size())};
    for (size_t i = 0; i < s.histograms.size(); ++i) {
      out.insert(out.end(), s.histograms[i].begin(), s.histograms[i].end());
      const Eigen::Matrix3d& r = s.frames[i].rotation;
      out.insert(out.end(), r.data(), r.data() + 9);
      out.insert(out.end(), s.frames[i].translation.data(), s.frames[i].translation.data() + 3);
      out.push_back(s.frame_valid[i] ? 1 : 0);
    }
    const char* p = reinterpret_cast<const char*>(out.data());
    for (size_t left = out.size() * sizeof(double); left > 0;) {
      const ssize_t n = write(fds[1], p, left);
      if (n <= 0) _exit(2);
      p += n;
      left -= static_cast<size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::vector<double> in;
  double buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) > 0;) {
    EXPECT_EQ(n % static_cast<ssize_t>(sizeof(double)), 0);
    in.insert(in.end(), buffer, buffer + n / static_cast<ssize_t>(sizeof(double)));
  }
  close(fds[0]);
  int status = 0;
  EXPECT_EQ(waitpid(child, &status, 0), child);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  Signature s;
  size_t k = 1;
  for (size_t i = 0; i < static_cast<size_t>(in.at(0)); ++i) {
    s.histograms.emplace_back(in.begin() + static_cast<long>(k),
                              in.begin() + static_cast<long>(k + 308));
    k += 308;
    Eigen::Matrix3d r;
    std::copy(in.begin() + static_cast<long>(k), in.begin() + static_cast<long>(k + 9), r.data());
    const Eigen::Vector3d t(in.at(k + 9), in.at(k + 10), in.at(k + 11));
    s.frames.emplace_back(r, t);
    s.frame_valid.push_back(in.at(k + 12) != 0);
    k += 13;
  }
  return s;
}

TEST(OurCvfh, EqualsPclsEstimatorBitForBit) {
  // The descriptor runs PCL's algorithm from its parts (see ourcvfh.cc) to skip degenerate
  // regions; on every view PCL itself handles, its histograms must be PCL's exactly.
  std::vector<std::pair<std::string, OurCvfhOptions>> cases;
  OurCvfhOptions defaults;
  OurCvfhOptions fine_regions;  // smaller regions and a tighter refinement: more of them
  fine_regions.clusters.min_points = 20;
  fine_regions.clusters.eps_angle = 0.08;
  fine_regions.refine_clusters = 0.6;
  OurCvfhOptions raw_bins;
  raw_bins.clusters.normalize_bins = false;
  raw_bins.axis_ratio = 0.3;
  raw_bins.min_axis_value = 0.5;
  for (const char* id : {"cube_red", "cone_red", "cylinder_red", "torus_red", "sphere_red",
                         "cracker_box", "mustard_bottle"}) {
    cases.emplace_back(id, defaults);
    cases.emplace_back(id, fine_regions);
    cases.emplace_back(id, raw_bins);
  }
  size_t histograms = 0, valid_frames = 0, pcl_aborted = 0, dropped = 0;
  for (const auto& [id, options] : cases) {
    const Observation o = RenderObservation(id, kView);
    const std::optional<Signature> pcl_result = PclOurCvfhInChild(o, options);
    const Signature s = CreateOurCvfh(options)->Compute(o);  // never aborts
    if (!pcl_result) {
      ++pcl_aborted;
      continue;
    }
    const Signature& expected = *pcl_result;
    // Ours is PCL's output minus the histograms of regions whose SGURF is undefined (PCL's
    // values for those are uninitialised memory, when it does not abort): a subsequence, equal
    // bit for bit, frames included.
    size_t j = 0;
    for (size_t i = 0; i < expected.histograms.size(); ++i) {
      if (j < s.histograms.size() && s.histograms[j] == expected.histograms[i] &&
          s.frame_valid[j] == expected.frame_valid[i] &&
          s.frames[j].rotation == expected.frames[i].rotation &&
          s.frames[j].translation == expected.frames[i].translation) {
        valid_frames += s.frame_valid[j] ? 1 : 0;
        ++j;
      } else {
        ++dropped;
      }
    }
    EXPECT_EQ(j, s.histograms.size()) << id << ": histogram " << j << " is not PCL's";
    histograms += s.histograms.size();
  }
  std::printf(
      "[ compared ] %zu views (%zu where PCL aborted): %zu histograms equal, %zu frames; %zu of "
      "PCL's left out\n",
      cases.size(), pcl_aborted, histograms, valid_frames, dropped);
  EXPECT_GT(valid_frames, cases.size());  // the region path, not only the VFH fallback
  EXPECT_LT(dropped, 4u);                 // rare: regions refined to a point or two
}

// A binary PCD file's float fields, `fields` per point.
std::vector<float> ReadBinaryPcd(const std::string& path, size_t fields) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  size_t points = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "POINTS") words >> points;
    if (key == "DATA") {
      EXPECT_EQ(line, "DATA binary") << path;
      break;
    }
  }
  std::vector<float> values(points * fields);
  in.read(reinterpret_cast<char*>(values.data()),
          static_cast<std::streamsize>(values.size() * sizeof(float)));
  EXPECT_TRUE(in) << path << ": " << points << " points";
  return values;
}

TEST(OurCvfh, RegionRefinedToOnePointDoesNotAbort) {
  // A noisy sphere cap (r ~ 5 cm, 0.6 m away; viewpoint-centred, canonical order) whose one
  // smooth region (4606 points) PCL's refinement cuts to a single point. Its SGURF is 0/0, and
  // PCL's shape binning then indexes bin INT_MIN: Eigen's assertion aborted the process.
  // The degenerate region is dropped, which leaves PCL's no-region VFH.
  const std::string dir = std::string(EVALRUN_SOURCE_DIR) + "/tests/data/descriptors/";
  const std::vector<float> xyz = ReadBinaryPcd(dir + "ourcvfh_one_point_region_xyz.pcd", 3);
  const std::vector<float> normals =
      ReadBinaryPcd(dir + "ourcvfh_one_point_region_normals.pcd", 4);  // + curvature
  ASSERT_EQ(xyz.size() / 3, 5048u);
  ASSERT_EQ(normals.size() / 4, xyz.size() / 3);
  Observation o;
  o.id = "sphere_cap/one_point_region";
  for (size_t i = 0; i < xyz.size() / 3; ++i) {
    o.points.xyz.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    o.points.normals.emplace_back(normals[4 * i], normals[4 * i + 1], normals[4 * i + 2]);
  }

  const Signature s = CreateOurCvfh()->Compute(o);
  ASSERT_EQ(s.histograms.size(), 1u);
  ASSERT_EQ(s.frame_valid.size(), 1u);
  EXPECT_FALSE(s.frame_valid[0]);
  for (float v : s.histograms[0]) EXPECT_TRUE(std::isfinite(v));
  // The same as when no region is found at all.
  OurCvfhOptions no_regions;
  no_regions.clusters.min_points = 1000000;
  const Signature vfh = CreateOurCvfh(no_regions)->Compute(o);
  ASSERT_EQ(vfh.histograms.size(), 1u);
  EXPECT_EQ(s.histograms[0], vfh.histograms[0]);
  EXPECT_LT((s.frames[0].translation - vfh.frames[0].translation).norm(), 1e-12);
  // Refining less keeps the region, and with it a proper frame.
  OurCvfhOptions looser;
  looser.refine_clusters = 2.0;
  const Signature kept = CreateOurCvfh(looser)->Compute(o);
  ASSERT_FALSE(kept.empty());
  EXPECT_TRUE(kept.frame_valid[0]);
}

}  // namespace
}  // namespace evalrun::descriptors_testing
