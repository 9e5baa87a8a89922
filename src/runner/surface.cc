#include "runner/surface.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dataset/point_normals.h"
#include "dataset/surface_sampling.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

// Standard normal draws by Box-Muller from Uniform01 (dataset/surface_sampling.h): the same on
// every standard library, unlike std::normal_distribution. Both values of a
// pair are used.
class Gaussian {
 public:
  explicit Gaussian(Rng* rng) : rng_(rng) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform01(rng_);  // (0, 1]: log is finite
    const double u2 = Uniform01(rng_);
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2 * M_PI * u2);
  }

 private:
  Rng* rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

Rgb8 TexelAt(const Texture& texture, const Eigen::Vector2d& uv) {
  // OBJ's v = 0 is the bottom of the image, the texture's row 0 its top; repeat wrapping, as
  // the renderer's GL_REPEAT.
  const double s = uv.x() - std::floor(uv.x());
  const double t = (1.0 - uv.y()) - std::floor(1.0 - uv.y());
  const int x = std::min(texture.width - 1, static_cast<int>(s * texture.width));
  const int y = std::min(texture.height - 1, static_cast<int>(t * texture.height));
  const size_t at =
      (static_cast<size_t>(y) * static_cast<size_t>(texture.width) + static_cast<size_t>(x)) * 3;
  return {texture.rgb[at], texture.rgb[at + 1], texture.rgb[at + 2]};
}

uint8_t MixChannel(double a, double b, double c, double wa, double wb, double wc) {
  return static_cast<uint8_t>(std::clamp(std::lround(wa * a + wb * b + wc * c), 0L, 255L));
}

// Area-uniform samples of a triangle mesh with their colours, model frame.
void SampleMesh(const Mesh& mesh, size_t count, Rng* rng, PointSet* out) {
  std::vector<SurfaceSample> samples;
  SampleSurface(mesh, count, rng, &samples);
  const auto& p = mesh.positions;
  const bool textured = mesh.texture != nullptr && mesh.uvs.size() == p.size() &&
                        mesh.texture->width > 0 && mesh.texture->height > 0;
  const bool coloured = !textured && mesh.colors.size() == p.size();
  out->xyz.reserve(samples.size());
  out->normals.reserve(samples.size());
  out->rgb.reserve(samples.size());
  for (const SurfaceSample& sample : samples) {
    const Eigen::Vector3i& t = mesh.triangles[sample.triangle];
    const double wa = sample.wa, wb = sample.wb, wc = sample.wc;
    out->xyz.push_back(sample.point);
    out->normals.push_back(sample.normal);
    if (textured) {
      const Eigen::Vector2d uv = wa * mesh.uvs[t[0]].cast<double>() +
                                 wb * mesh.uvs[t[1]].cast<double>() +
                                 wc * mesh.uvs[t[2]].cast<double>();
      out->rgb.push_back(TexelAt(*mesh.texture, uv));
    } else if (coloured) {
      const Rgb8 &ca = mesh.colors[t[0]], &cb = mesh.colors[t[1]], &cc = mesh.colors[t[2]];
      out->rgb.push_back({MixChannel(ca[0], cb[0], cc[0], wa, wb, wc),
                          MixChannel(ca[1], cb[1], cc[1], wa, wb, wc),
                          MixChannel(ca[2], cb[2], cc[2], wa, wb, wc)});
    } else {
      out->rgb.push_back(mesh.base_color);
    }
  }
}

// A point-cloud model: its points evenly subsampled (no area to sample by).
void SubsampleCloud(const Mesh& mesh, size_t count, PointSet* out) {
  const size_t n = mesh.positions.size();
  const size_t keep = std::min(n, count);
  for (size_t i = 0; i < keep; ++i) {
    const size_t j = i * n / keep;
    out->xyz.push_back(mesh.positions[j]);
    out->rgb.push_back(mesh.colors.size() == n ? mesh.colors[j] : mesh.base_color);
    if (mesh.normals.size() == n) out->normals.push_back(mesh.normals[j]);
  }
  if (out->normals.size() == out->xyz.size()) return;
  if (out->xyz.size() < 3) {
    out->normals.assign(out->xyz.size(), Eigen::Vector3f::UnitZ());
    return;
  }
  out->normals = AnalysePointNeighbourhoods(out->xyz, 10).normals;
  // Outward for a roughly convex object.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& q : out->xyz) centroid += q.cast<double>();
  centroid /= static_cast<double>(out->xyz.size());
  for (size_t i = 0; i < out->xyz.size(); ++i)
    if ((out->xyz[i].cast<double>() - centroid).dot(out->normals[i].cast<double>()) < 0)
      out->normals[i] = -out->normals[i];
}

// The view point whose CamFromModelForView has `cam_from_model`'s rotation and camera centre.
ViewPoint ViewPointOf(const Pose& cam_from_model) {
  const Eigen::Vector3d eye = cam_from_model.Inverse().translation;
  ViewPoint view;
  view.distance = eye.norm();
  view.azimuth = std::atan2(eye.y(), eye.x());
  view.elevation = std::atan2(eye.z(), std::hypot(eye.x(), eye.y()));
  // CamFromModelForView's rotation is Rz(roll)^T * R0 with R0 its roll-free rotation.
  const Eigen::Matrix3d relative =
      cam_from_model.rotation * CamFromModelForView(view).rotation.transpose();
  view.roll = std::atan2(relative(0, 1), relative(0, 0));
  return view;
}

}  // namespace

Eigen::Matrix3d UniformRotation(Rng* rng) {
  const double u1 = Uniform01(rng), u2 = Uniform01(rng), u3 = Uniform01(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2),
                             a * std::cos(2 * M_PI * u2), b * std::sin(2 * M_PI * u3));
  return q.normalized().toRotationMatrix();
}

SurfaceView MakeSurfaceView(const ObjectModel& object, const ViewSetOptions& options,
                            uint64_t experiment_seed, std::string_view set, int view) {
  EVALRUN_CHECK(options.sampler == ViewSetOptions::Sampler::kSurface,
                "MakeSurfaceView for a view set that is not sampler surface");
  const std::string view_name = std::to_string(view);
  const Mesh& mesh = object.mesh;
  const Eigen::Vector3d centre = mesh.positions.empty()
                                     ? Eigen::Vector3d::Zero()
                                     : Eigen::Vector3d(mesh.Bounds().center().cast<double>());
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (options.random_rotation) {
    Rng rng = MakeRng(experiment_seed, {"surface-rotation", set, object.id, view_name});
    rotation = UniformRotation(&rng);
  }
  ViewPoint camera;
  camera.distance = options.distance;
  // x' = centre + R (x - centre): turned about the centre, which stays where it was.
  const Pose turned(rotation, centre - rotation * centre);
  SurfaceView result;
  result.cam_from_model = CamFromModelForView(camera) * turned;
  result.view_point = ViewPointOf(result.cam_from_model);

  PointSet& points = result.points;
  const size_t count = static_cast<size_t>(options.surface_points);
  if (mesh.is_point_cloud || mesh.triangles.empty()) {
    SubsampleCloud(mesh, count, &points);
  } else {
    Rng rng = MakeRng(experiment_seed, {"surface-sample", set, object.id, view_name});
    SampleMesh(mesh, count, &rng, &points);
  }
  Rng noise_rng = MakeRng(experiment_seed, {"surface-noise", set, object.id, view_name});
  Gaussian gaussian(&noise_rng);
  const double sigma = options.surface_noise_mm * 1e-3;
  const Eigen::Matrix3f r = result.cam_from_model.rotation.cast<float>();
  const Eigen::Vector3d t = result.cam_from_model.translation;
  for (size_t i = 0; i < points.xyz.size(); ++i) {
    Eigen::Vector3d x = result.cam_from_model.rotation * points.xyz[i].cast<double>() + t;
    for (int k = 0; k < 3; ++k) x[k] += sigma * gaussian();
    points.xyz[i] = x.cast<float>();
    points.normals[i] = (r * points.normals[i]).normalized();
  }
  points.viewpoint = Eigen::Vector3f::Zero();
  return result;
}

}  // namespace evalrun
