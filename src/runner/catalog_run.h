#pragma once

#include <map>
#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "geometry/view_sampling.h"
#include "runner/experiment.h"

namespace evalrun {

// One rendered view of the catalog run.
struct ViewRecord {
  std::string object;
  std::string view_set;  // "train" or "test"
  int view = 0;          // index within the object's view set
  ViewPoint view_point;
  size_t mask_pixels = 0;
  size_t points = 0;                    // valid back-projected points
  double depth_min = 0, depth_max = 0;  // metres, over covered pixels (0 when none)
  double mean_rgb[3] = {0, 0, 0};       // over covered pixels
  double t_render_ms = 0;
  double t_perturb_ms = 0;
  double t_backproject_ms = 0;
  std::map<std::string, double> perturbation;  // what the test view's perturbations achieved
};

// Per object: what the model is and how its views came out.
struct ObjectRecord {
  std::string id;
  std::string source;
  std::string symmetry;
  size_t vertices = 0;
  size_t triangles = 0;
  bool textured = false;
  bool point_cloud = false;
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // bounding-box size, metres
  double t_load_ms = 0;
};

struct CatalogRunSettings {
  int threads = 0;  // 0: all cores
  bool progress = true;
  std::string views_folder;  // non-empty: write every view's files under it
};

struct CatalogRunResult {
  std::vector<ObjectRecord> objects;
  std::vector<ViewRecord> views;  // in (object, set, view) order, whatever the thread count
  int threads = 1;
  double wall_seconds = 0;
};

// Renders every train and test view of every catalog object and measures it: the
// foundation's real workload (and the renderer's throughput in the run's own numbers). Test
// views go through the experiment's perturbation chain, seeded per (object, view).
CatalogRunResult RunCatalog(const Experiment& experiment, const Catalog& catalog,
                            const CatalogRunSettings& settings);

}  // namespace evalrun
