#pragma once

// Real captures as test input (the `scenes` block of a config): each file is a scene seen by a
// depth camera. The scene is segmented (dominant plane removed, the rest clustered), and every
// cluster becomes an observation that every descriptor pipeline describes, matches, poses and
// verifies, exactly as a rendered test view; the runner then reports, per pipeline, the cluster
// it takes for the scene's object (scene_select.h).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "dataset/mesh.h"
#include "geometry/pose.h"
#include "preprocess/backproject.h"
#include "preprocess/segmentation.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace evalrun {

// scenes.files[].object of a scene without any of the dataset's objects: absence is scored.
inline constexpr const char* kNoObjectInScene = "none";

// One capture: an organized PCD, or a 16-bit depth PNG with its colour PNG and pinhole, and
// what is known about it. Paths are relative to the config file.
struct SceneFileOptions {
  std::string file;  // .pcd (organized) or .png (16-bit depth)
  std::string rgb;   // depth PNG only: its colour PNG, same size ("" = no colour)
  double depth_unit_m = 0.001;
  std::vector<double> pinhole;         // depth PNG: [fx, fy, cx, cy]; PCD: fitted when empty
  std::string object;                  // ground truth: the object id the scene is searched for
  std::vector<double> cam_from_model;  // ground truth pose, 16 values row-major, metres
  std::vector<double> object_pixel;    // [u, v] on the object: names its cluster

  template <class V>
  void VisitFields(V& v) {
    v("file", file,
      "an organized .pcd (x y z [rgb|rgba]) or a 16-bit depth .png, relative to the config");
    v("rgb", rgb, "depth .png only: the 8-bit colour .png of the same size");
    v("depth_unit_m", depth_unit_m, "depth .png only: metres per depth unit (0.001: millimetres)");
    v("pinhole", pinhole,
      "[fx, fy, cx, cy] pixels; required for a depth .png, fitted to the points of a .pcd when "
      "empty");
    v("object", object,
      "ground truth: id of the dataset object to find in the scene (empty: report the best "
      "verified detection, unscored; \"none\": the scene holds none of the dataset's objects, "
      "so any verified detection is a false positive and \"not here\" is right)");
    v("cam_from_model", cam_from_model,
      "ground truth pose of that object, 4x4 row-major (16 values), metres; empty: unknown "
      "(recognition is scored, the pose is not)");
    v("object_pixel", object_pixel,
      "[u, v] a pixel on the object: its cluster is the right one (else from cam_from_model; "
      "with neither, any cluster recognised as the object counts)");
  }
  void Check() const;
};

struct SceneSourceOptions {
  std::vector<SceneFileOptions> files;
  PlaneOptions plane;
  ClusteringOptions clustering;
  double max_depth_m = 0;      // clusters whose centroid is farther are dropped; 0: none
  int max_clusters = 12;       // the largest ones are kept
  double min_extent_m = 0.03;  // clusters smaller than this across are specks, not objects
  bool pictures = false;

  SceneSourceOptions();
  template <class V>
  void VisitFields(V& v) {
    v("files", files,
      "the scenes: [{\"file\": \"scene.pcd\", \"object\": \"milk\", ...}]; non-empty replaces "
      "the rendered test views");
    v("plane", plane, "dominant plane (table, floor) removal");
    v("clustering", clustering,
      "Euclidean clustering of what is left (`select` is unused: every cluster is an object "
      "candidate)");
    v("max_depth_m", max_depth_m,
      "drop clusters whose centroid is farther than this from the camera, metres (0: keep all)");
    v("max_clusters", max_clusters, "keep at most this many clusters, largest first");
    v("min_extent_m", min_extent_m,
      "drop clusters whose bounding-box diagonal is shorter than this, metres");
    v("pictures", pictures,
      "write pictures/<scene>_<row>.png: the scene with each pipeline's posed model outline and "
      "axes (and the ground truth in green)");
  }
  void Check() const;
};

// A loaded scene: the organized cloud the descriptors see and the image the 2-D pipelines see.
struct LoadedScene {
  std::string path;
  Cloud cloud;        // the file's own points (exact), camera frame
  RenderedView view;  // rgb, depth (z), intrinsics; mask empty (set per cluster)
  bool has_color = false;
  std::string pinhole_note;  // how the intrinsics were obtained, for the log
};

// Reads one scene. Throws InputError naming the file (unreadable, not organized, empty, a
// .png without pinhole).
LoadedScene LoadScene(const SceneFileOptions& options, const std::string& config_dir);

struct SceneCluster {
  std::vector<uint8_t> mask;  // width * height, 255 on the cluster
  size_t points = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel_centroid = Eigen::Vector2d::Zero();
  double extent_m = 0;  // bounding-box diagonal
};

struct SceneClusters {
  std::vector<SceneCluster> clusters;  // largest first
  size_t plane_points = 0;
  bool plane_found = false;
  std::vector<int32_t> labels;  // per pixel: index into clusters, or < 0
};

// Plane removal and clustering, then the depth, size and count limits. Deterministic.
SceneClusters ClusterScene(const LoadedScene& scene, const SceneSourceOptions& options);

// The cluster that holds the ground-truth object: the one under `object_pixel` (or the nearest
// labelled pixel within 15 px), else the one most of the model's points, posed at
// `cam_from_model`, project onto (model_points in the model frame); -1 when neither is given
// or nothing matches.
int TruthCluster(const SceneClusters& clusters, const Intrinsics& intrinsics,
                 const SceneFileOptions& truth, const std::vector<Eigen::Vector3f>& model_points);

// The ground-truth pose of a scene file, if it gives one.
std::optional<Pose> TruthPose(const SceneFileOptions& truth);

}  // namespace evalrun
