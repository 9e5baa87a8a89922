#include "descriptors/test_clouds.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <tuple>

#include "dataset/catalog.h"
#include "preprocess/backproject.h"
#include "preprocess/normals.h"
#include "render/renderer.h"
#include "util/random.h"

namespace evalrun::descriptors_testing {

const Catalog& Primitives() {
  static const Catalog* catalog =
      new Catalog(LoadCatalog(std::string(EVALRUN_SOURCE_DIR) + "/datasets/primitives49.json"));
  return *catalog;
}

const ObjectModel& FindObject(const std::string& object_id) {
  for (const ObjectModel& object : Primitives().objects) {
    if (object.id == object_id) return object;
  }
  static const Catalog* ycb = new Catalog(LoadCatalog(
      std::string(EVALRUN_SOURCE_DIR) + "/datasets/ycb.json", {"cracker_box", "mustard_bottle"}));
  return ycb->Find(object_id);
}

const Observation& CachedObservation(const std::string& object_id, const ViewPoint& view) {
  using Key = std::tuple<std::string, double, double, double, double>;
  static std::map<Key, Observation>* cache = new std::map<Key, Observation>;
  const Key key{object_id, view.azimuth, view.elevation, view.distance, view.roll};
  auto it = cache->find(key);
  if (it == cache->end()) it = cache->emplace(key, RenderObservation(object_id, view)).first;
  return it->second;
}

Observation RenderObservation(const std::string& object_id, const ViewPoint& view,
                              double normal_radius) {
  thread_local std::unique_ptr<Renderer> renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView rendered;
  renderer->Render(FindObject(object_id), CamFromModelForView(view), Lighting{}, &rendered);
  const Cloud cloud = BackProject(rendered);

  // The pipeline's own normals: integral images over the organized cloud, inside the mask.
  NormalOptions options;
  options.radius = normal_radius;
  Observation observation;
  observation.id = object_id + "/test";
  observation.points = ExtractPointsWithNormals(cloud, rendered.mask, rendered.intrinsics, options);
  return observation;
}

Observation Transformed(const Observation& observation, const Pose& motion) {
  Observation moved = observation;
  const Eigen::Matrix3f r = motion.rotation.cast<float>();
  for (size_t i = 0; i < moved.points.size(); ++i) {
    moved.points.xyz[i] = (motion * observation.points.xyz[i].cast<double>()).cast<float>();
    if (moved.points.has_normals()) moved.points.normals[i] = r * observation.points.normals[i];
  }
  moved.points.viewpoint = (motion * observation.points.viewpoint.cast<double>()).cast<float>();
  return moved;
}

Observation Shuffled(const Observation& observation, uint64_t seed) {
  std::vector<size_t> order(observation.points.size());
  std::iota(order.begin(), order.end(), size_t{0});
  Rng rng(seed);
  for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  Observation shuffled = observation;
  for (size_t k = 0; k < order.size(); ++k) {
    shuffled.points.xyz[k] = observation.points.xyz[order[k]];
    shuffled.points.rgb[k] = observation.points.rgb[order[k]];
    shuffled.points.normals[k] = observation.points.normals[order[k]];
  }
  return shuffled;
}

Observation Subsampled(const Observation& observation, size_t stride, size_t first) {
  Observation out;
  out.id = observation.id;
  out.points.viewpoint = observation.points.viewpoint;
  for (size_t i = first; i < observation.points.size(); i += stride) {
    out.points.xyz.push_back(observation.points.xyz[i]);
    out.points.rgb.push_back(observation.points.rgb[i]);
    out.points.normals.push_back(observation.points.normals[i]);
  }
  return out;
}

double RelativeL1(const std::vector<float>& a, const std::vector<float>& b) {
  double diff = 0, mass = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    diff += std::abs(static_cast<double>(a[i]) - b[i]);
    mass += std::abs(static_cast<double>(a[i])) + std::abs(static_cast<double>(b[i]));
  }
  return mass > 0 ? diff / mass : 0.0;
}

}  // namespace evalrun::descriptors_testing
