#include "runner/scene_source.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "dataset/organized_scan.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

bool EndsWith(std::string s, const std::string& suffix) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

void SceneFileOptions::Check() const {
  CheckNotEmpty("file", file);
  if (!EndsWith(file, ".pcd") && !EndsWith(file, ".png"))
    throw OptionError("file",
                      "expected an organized .pcd or a 16-bit depth .png, found '" + file + "'");
  CheckPositive("depth_unit_m", depth_unit_m);
  if (!pinhole.empty() && pinhole.size() != 4)
    throw OptionError("pinhole",
                      fmt::format("expected [fx, fy, cx, cy], found {} values", pinhole.size()));
  if (EndsWith(file, ".png") && pinhole.size() != 4)
    throw OptionError("pinhole", "expected [fx, fy, cx, cy] for a depth .png, found none");
  if (!pinhole.empty()) {
    CheckPositive("pinhole", pinhole[0]);
    CheckPositive("pinhole", pinhole[1]);
  }
  if (!cam_from_model.empty()) {
    if (cam_from_model.size() != 16)
      throw OptionError(
          "cam_from_model",
          fmt::format("expected 16 values (4x4 row-major), found {}", cam_from_model.size()));
    if (object.empty() || object == kNoObjectInScene)
      throw OptionError("cam_from_model",
                        "expected `object` (an object of the dataset) beside a ground-truth pose");
    const Pose pose = *TruthPose(*this);
    const Eigen::Matrix3d r = pose.rotation;
    if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-3 && r.determinant() > 0))
      throw OptionError("cam_from_model",
                        "expected a rigid transform (orthonormal rotation, determinant +1)");
  }
  if (object == kNoObjectInScene && !object_pixel.empty())
    throw OptionError("object_pixel",
                      "expected none in a scene without the dataset's objects (object \"none\")");
  if (!object_pixel.empty() && object_pixel.size() != 2)
    throw OptionError("object_pixel",
                      fmt::format("expected [u, v], found {} values", object_pixel.size()));
}

SceneSourceOptions::SceneSourceOptions() {
  // A real floor or table covers less of a Kinect frame than a rendered table does.
  plane.min_inlier_fraction = 0.15;
  plane.distance_threshold = 0.015;
  clustering.min_points = 300;
}

void SceneSourceOptions::Check() const {
  plane.Check();
  clustering.Check();
  CheckRange("max_depth_m", max_depth_m, 0, 1000);
  CheckRange("max_clusters", max_clusters, 1, 10000);
  CheckRange("min_extent_m", min_extent_m, 0, 1000);
}

std::optional<Pose> TruthPose(const SceneFileOptions& truth) {
  if (truth.cam_from_model.size() != 16) return std::nullopt;
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = truth.cam_from_model[static_cast<size_t>(r * 4 + c)];
  return Pose::FromMatrix(m);
}

LoadedScene LoadScene(const SceneFileOptions& options, const std::string& config_dir) {
  LoadedScene scene;
  scene.path = ResolvePath(config_dir, options.file);
  OrganizedScan scan;
  Intrinsics intrinsics;
  if (EndsWith(scene.path, ".pcd")) {
    scan = LoadOrganizedPcd(scene.path);
  } else {
    scan = LoadDepthPng(scene.path, options.rgb.empty() ? "" : ResolvePath(config_dir, options.rgb),
                        options.depth_unit_m, options.pinhole[0], options.pinhole[1],
                        options.pinhole[2], options.pinhole[3]);
  }
  intrinsics.width = scan.width;
  intrinsics.height = scan.height;
  if (options.pinhole.size() == 4) {
    intrinsics.fx = options.pinhole[0];
    intrinsics.fy = options.pinhole[1];
    intrinsics.cx = options.pinhole[2];
    intrinsics.cy = options.pinhole[3];
    scene.pinhole_note = "given";
  } else {
    const PinholeFit fit = FitPinhole(scan);
    if (!fit.ok)
      throw InputError(fmt::format(
          "{}: expected the points of a pinhole camera (one per pixel) to fit the pinhole, "
          "reprojection error {:.2f} px; give `pinhole` [fx, fy, cx, cy] for this scene",
          scene.path, fit.rms_px));
    intrinsics.fx = fit.fx;
    intrinsics.fy = fit.fy;
    intrinsics.cx = fit.cx;
    intrinsics.cy = fit.cy;
    scene.pinhole_note = fmt::format(
        "fitted to the points: fx {:.1f} fy {:.1f} cx {:.1f} cy {:.1f}, "
        "{:.3f} px rms",
        fit.fx, fit.fy, fit.cx, fit.cy, fit.rms_px);
  }
  const size_t pixels = static_cast<size_t>(scan.width) * scan.height;
  scene.has_color = scan.has_color();
  Cloud& cloud = scene.cloud;
  cloud.width = scan.width;
  cloud.height = scan.height;
  cloud.xyz = std::move(scan.xyz);
  cloud.rgb =
      scene.has_color ? std::move(scan.rgb) : std::vector<Rgb8>(pixels, Rgb8{128, 128, 128});
  RenderedView& view = scene.view;
  view.intrinsics = intrinsics;
  view.rgb.assign(pixels * 3, 0);
  view.depth.assign(pixels, 0.0f);
  view.mask.assign(pixels, 0);
  view.object_id = options.object;
  if (const std::optional<Pose> truth = TruthPose(options)) view.cam_from_model = *truth;
  int x0 = scan.width, x1 = 0, y0 = scan.height, y1 = 0;
  for (int y = 0; y < scan.height; ++y)
    for (int x = 0; x < scan.width; ++x) {
      const size_t i = static_cast<size_t>(y) * scan.width + x;
      for (int c = 0; c < 3; ++c) view.rgb[3 * i + c] = cloud.rgb[i][c];
      if (!cloud.IsValid(i)) {
        cloud.rgb[i] = Rgb8{0, 0, 0};
        continue;
      }
      ++cloud.valid_count;
      view.depth[i] = cloud.xyz[i].z();
      x0 = std::min(x0, x);
      x1 = std::max(x1, x + 1);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y + 1);
    }
  if (cloud.valid_count == 0)
    throw InputError(scene.path + ": empty scene: expected points with depth, found none");
  cloud.x_begin = view.x_begin = x0;
  cloud.x_end = view.x_end = x1;
  cloud.y_begin = view.y_begin = y0;
  cloud.y_end = view.y_end = y1;
  return scene;
}

SceneClusters ClusterScene(const LoadedScene& scene, const SceneSourceOptions& options) {
  SegmentationOptions segmentation;
  segmentation.enabled = true;
  segmentation.plane = options.plane;
  segmentation.clustering = options.clustering;
  const SceneSegmentation segmented = SegmentScene(scene.cloud, segmentation);
  SceneClusters result;
  result.plane_found = segmented.plane.found;
  result.plane_points = segmented.plane_points;
  const size_t pixels = scene.cloud.size();
  // Bounding boxes of every kept cluster, for the size limit.
  std::vector<Eigen::AlignedBox3d> boxes(segmented.clusters.size());
  for (size_t i = 0; i < pixels; ++i)
    if (segmented.labels[i] >= 0)
      boxes[static_cast<size_t>(segmented.labels[i])].extend(scene.cloud.xyz[i].cast<double>());
  std::map<int32_t, int32_t> new_index;
  for (size_t c = 0; c < segmented.clusters.size(); ++c) {
    const auto& found = segmented.clusters[c];
    const double extent = boxes[c].diagonal().norm();
    if (options.max_depth_m > 0 && found.centroid.norm() > options.max_depth_m) continue;
    if (extent < options.min_extent_m) continue;
    if (static_cast<int>(result.clusters.size()) >= options.max_clusters) break;
    new_index[static_cast<int32_t>(c)] = static_cast<int32_t>(result.clusters.size());
    SceneCluster cluster;
    cluster.points = found.points;
    cluster.centroid = found.centroid;
    cluster.pixel_centroid = found.pixel_centroid;
    cluster.extent_m = extent;
    cluster.mask.assign(pixels, 0);
    result.clusters.push_back(std::move(cluster));
  }
  result.labels.assign(pixels, -1);
  for (size_t i = 0; i < pixels; ++i) {
    const auto it = new_index.find(segmented.labels[i]);
    if (it == new_index.end()) continue;
    result.labels[i] = it->second;
    result.clusters[static_cast<size_t>(it->second)].mask[i] = 255;
  }
  return result;
}

int TruthCluster(const SceneClusters& clusters, const Intrinsics& intrinsics,
                 const SceneFileOptions& truth, const std::vector<Eigen::Vector3f>& model_points) {
  const int w = intrinsics.width, h = intrinsics.height;
  if (truth.object_pixel.size() == 2) {
    const int u = static_cast<int>(std::lround(truth.object_pixel[0]));
    const int v = static_cast<int>(std::lround(truth.object_pixel[1]));
    int best = -1;
    double best_d2 = 15.0 * 15.0 + 1e-9;
    for (int y = std::max(0, v - 15); y <= std::min(h - 1, v + 15); ++y)
      for (int x = std::max(0, u - 15); x <= std::min(w - 1, u + 15); ++x) {
        const int32_t label = clusters.labels[static_cast<size_t>(y) * w + x];
        const double d2 = static_cast<double>((x - u) * (x - u) + (y - v) * (y - v));
        if (label >= 0 && d2 < best_d2) {
          best = label;
          best_d2 = d2;
        }
      }
    return best;
  }
  const std::optional<Pose> pose = TruthPose(truth);
  if (!pose || clusters.clusters.empty()) return -1;
  std::vector<size_t> hits(clusters.clusters.size(), 0);
  for (const Eigen::Vector3f& p : model_points) {
    const Eigen::Vector3d c = pose->rotation * p.cast<double>() + pose->translation;
    if (c.z() <= 0) continue;
    const int x = static_cast<int>(std::lround(intrinsics.fx * c.x() / c.z() + intrinsics.cx));
    const int y = static_cast<int>(std::lround(intrinsics.fy * c.y() / c.z() + intrinsics.cy));
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const int32_t label = clusters.labels[static_cast<size_t>(y) * w + x];
    if (label >= 0) ++hits[static_cast<size_t>(label)];
  }
  const auto best = std::max_element(hits.begin(), hits.end());
  return *best == 0 ? -1 : static_cast<int>(best - hits.begin());
}

}  // namespace evalrun
