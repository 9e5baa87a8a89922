#include "pose/scaling_series.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "config/check.h"
#include "util/random.h"

namespace evalrun {
namespace {

// A particle: the model's orientation and where its bounding-box centre sits, camera frame.
// Sampling the centre rather than the translation keeps position and orientation independent:
// turning a particle turns the model about its own centre.
struct Particle {
  Eigen::Matrix3f rotation;
  Eigen::Vector3f centre;
};

Pose ToPose(const Particle& particle, const Eigen::Vector3f& model_centre) {
  return Pose(particle.rotation.cast<double>(),
              (particle.centre - particle.rotation * model_centre).cast<double>());
}

Eigen::Matrix3f UniformRotation(Rng& rng) {
  std::normal_distribution<float> normal;
  Eigen::Quaternionf q(normal(rng), normal(rng), normal(rng), normal(rng));
  if (q.norm() < 1e-6f) return Eigen::Matrix3f::Identity();
  return q.normalized().toRotationMatrix();
}

// A point uniform in the ball of `radius` around the origin (rejection from the cube: the ball
// fills 52 % of it in 3-D, so two draws on average).
Eigen::Vector3f UniformInBall(float radius, Rng& rng) {
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  for (;;) {
    const Eigen::Vector3f v(unit(rng), unit(rng), unit(rng));
    if (v.squaredNorm() <= 1.f) return radius * v;
  }
}

// A rotation whose rotation vector is uniform in the ball of `radius` radians; the whole group
// once the ball reaches pi.
Eigen::Matrix3f RotationInBall(float radius, Rng& rng) {
  if (radius >= static_cast<float>(M_PI)) return UniformRotation(rng);
  const Eigen::Vector3f v = UniformInBall(radius, rng);
  const float angle = v.norm();
  if (angle < 1e-9f) return Eigen::Matrix3f::Identity();
  return Eigen::AngleAxisf(angle, v / angle).toRotationMatrix();
}

// Evenly strided subset of at most `count` points.
std::vector<Eigen::Vector3f> Stride(const std::vector<Eigen::Vector3f>& points, size_t count) {
  if (points.size() <= count) return points;
  std::vector<Eigen::Vector3f> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) out.push_back(points[i * points.size() / count]);
  return out;
}

// The inliers within `epsilon` and, in *truncated, the sum of min(distance, epsilon) (metres):
// a finer score that still orders poses whose inlier fractions tie at 1.
size_t CountInliers(const std::vector<Eigen::Vector3f>& observed, const DistanceField& field,
                    const Eigen::Matrix3f& rotation, const Eigen::Vector3f& translation,
                    float epsilon, float* truncated = nullptr) {
  // model = R^T (z - t): one transposed product per point.
  const Eigen::Matrix3f model_from_cam = rotation.transpose();
  const Eigen::Vector3f offset = -(model_from_cam * translation);
  size_t inliers = 0;
  float sum = 0;
  for (const Eigen::Vector3f& z : observed) {
    const float d = field.Distance(model_from_cam * z + offset);
    inliers += d <= epsilon;
    sum += std::min(d, epsilon);
  }
  if (truncated != nullptr) *truncated = sum;
  return inliers;
}

}  // namespace

void ScalingSeriesOptions::Check() const {
  CheckRange("initial_epsilon_mm", initial_epsilon_mm, 0, 1e5);
  CheckPositive("final_epsilon_mm", final_epsilon_mm);
  if (initial_epsilon_mm > 0 && initial_epsilon_mm < final_epsilon_mm)
    throw OptionError("initial_epsilon_mm",
                      fmt::format("expected 0 or at least final_epsilon_mm ({}), found {}",
                                  final_epsilon_mm, initial_epsilon_mm));
  CheckRange("iterations", iterations, 0, 200);
  CheckRange("position_radius_mm", position_radius_mm, 0, 1e5);
  CheckRange("particles", particles, 1, 1e7);
  CheckRange("samples_per_particle", samples_per_particle, 1, 1e6);
  if (samples_per_particle > particles)
    throw OptionError(
        "samples_per_particle",
        fmt::format("expected at most particles ({}), found {}", particles, samples_per_particle));
  CheckRange("points", points, 1, 1e7);
  CheckRange("likelihood_mean", likelihood_mean, 0, 1);
  CheckPositive("likelihood_sigma", likelihood_sigma);
  CheckRange("field_cell_mm", field_cell_mm, 0.1, 1000);
  CheckRange("modes", modes, 1, 100);
}

ScalingSeriesSchedule MakeSchedule(const ScalingSeriesOptions& options,
                                   const DistanceField& field) {
  ScalingSeriesSchedule schedule;
  const double final_epsilon = options.final_epsilon_mm * 1e-3;
  const double initial_epsilon =
      options.initial_epsilon_mm > 0
          ? options.initial_epsilon_mm * 1e-3
          : std::max(final_epsilon, 0.5 * static_cast<double>(field.extent().maxCoeff()));
  int iterations = options.iterations;
  if (iterations == 0)
    iterations = std::max(
        1, static_cast<int>(std::lround(13.3 * std::log(initial_epsilon / final_epsilon))));
  // Geometric annealing from the initial width (the first iteration) to the target (the
  // last): each step narrows epsilon by the same factor, as the paper's "10 cm ... in a total
  // of 16 iterations shrunk to 3 cm".
  for (int n = 0; n < iterations; ++n)
    schedule.epsilon.push_back(
        iterations == 1 ? final_epsilon
                        : initial_epsilon * std::pow(final_epsilon / initial_epsilon,
                                                     static_cast<double>(n) / (iterations - 1)));
  schedule.position_radius = options.position_radius_mm > 0 ? options.position_radius_mm * 1e-3
                                                            : static_cast<double>(field.radius());
  return schedule;
}

double InlierFraction(const std::vector<Eigen::Vector3f>& observed_cam, const DistanceField& field,
                      const Pose& cam_from_model, double epsilon) {
  if (observed_cam.empty()) return 0;
  return static_cast<double>(
             CountInliers(observed_cam, field, cam_from_model.rotation.cast<float>(),
                          cam_from_model.translation.cast<float>(), static_cast<float>(epsilon))) /
         static_cast<double>(observed_cam.size());
}

ScalingSeriesResult EstimateScalingSeries(const std::vector<Eigen::Vector3f>& observed_cam,
                                          const Eigen::Vector3f& foreground_centroid_cam,
                                          const DistanceField& field,
                                          const ScalingSeriesOptions& options, uint64_t seed) {
  ScalingSeriesResult result;
  if (observed_cam.empty()) return result;
  const ScalingSeriesSchedule schedule = MakeSchedule(options, field);
  const std::vector<Eigen::Vector3f> points =
      Stride(observed_cam, static_cast<size_t>(options.points));
  const Eigen::Vector3f model_centre = field.centre();
  Rng rng(seed);

  Eigen::Vector3f start = foreground_centroid_cam;
  if (start.norm() > 1e-6f) start += start.normalized() * (0.5f * field.radius());

  // The neighbourhood is a ball of radius delta_t around the centre times a ball of radius
  // delta_r in rotation-vector space; halving its 6-D volume per iteration (section 3.2)
  // scales both radii by 2^(-1/6).
  const float shrink = std::pow(2.f, -1.f / 6.f);
  float delta_t = static_cast<float>(schedule.position_radius);
  float delta_r = static_cast<float>(M_PI);
  const size_t capacity = static_cast<size_t>(options.particles);
  const size_t per_particle = static_cast<size_t>(options.samples_per_particle);
  const size_t survivors_wanted = std::max<size_t>(1, capacity / per_particle);
  const double two_sigma_sq = 2 * options.likelihood_sigma * options.likelihood_sigma;

  // The first proposal: uniform over the initial region.
  std::vector<Particle> proposal(capacity);
  for (Particle& p : proposal) {
    p.rotation = UniformRotation(rng);
    p.centre = start + UniformInBall(delta_t, rng);
  }
  std::vector<Particle> survivors;
  std::vector<double> log_weight;
  std::vector<size_t> inliers;
  std::vector<float> truncated;
  // Weighs the proposal at `epsilon`, then prunes it by systematic resampling into at most
  // survivors_wanted distinct particles (heavier ones first, so the cover below spends its
  // budget where the mass is).
  auto weigh_and_prune = [&](float epsilon, bool prune) {
    log_weight.resize(proposal.size());
    inliers.resize(proposal.size());
    truncated.resize(proposal.size());
    double best = -1e300;
    size_t best_index = 0;
    for (size_t i = 0; i < proposal.size(); ++i) {
      const Particle& p = proposal[i];
      inliers[i] = CountInliers(points, field, p.rotation, p.centre - p.rotation * model_centre,
                                epsilon, &truncated[i]);
      const double r = static_cast<double>(inliers[i]) / static_cast<double>(points.size());
      log_weight[i] = -(r - options.likelihood_mean) * (r - options.likelihood_mean) / two_sigma_sq;
      if (log_weight[i] > best || (log_weight[i] == best && truncated[i] < truncated[best_index])) {
        best = log_weight[i];
        best_index = i;
      }
    }
    result.evaluations += proposal.size();
    if (!prune) return;
    std::vector<double> cumulative(proposal.size());
    double total = 0;
    for (size_t i = 0; i < proposal.size(); ++i) {
      total += std::exp(log_weight[i] - best);  // relative to the best: no underflow to all-0
      cumulative[i] = total;
    }
    std::uniform_real_distribution<double> offset(0, 1);
    const double step = total / static_cast<double>(survivors_wanted);
    double u = offset(rng) * step;
    std::vector<std::pair<size_t, size_t>> chosen;  // (index, copies)
    for (size_t i = 0, k = 0; k < survivors_wanted; ++k, u += step) {
      while (i + 1 < proposal.size() && cumulative[i] < u) ++i;
      if (!chosen.empty() && chosen.back().first == i)
        ++chosen.back().second;
      else
        chosen.push_back({i, 1});
    }
    std::stable_sort(chosen.begin(), chosen.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    // The best particle leads the survivors whatever the resampling drew: with many near-ties
    // a systematic draw can step over it.
    survivors.assign(1, proposal[best_index]);
    for (const auto& [index, copies] : chosen)
      if (index != best_index) survivors.push_back(proposal[index]);
  };
  // Even-density cover of the survivors: M samples in each one's neighbourhood, the first
  // sample being the survivor itself (so the best pose found so far is never lost).
  auto cover = [&]() {
    proposal.clear();
    for (const Particle& parent : survivors) {
      if (proposal.size() + per_particle > capacity && !proposal.empty()) break;
      proposal.push_back(parent);
      for (size_t m = 1; m < per_particle; ++m) {
        Particle p;
        p.rotation = RotationInBall(delta_r, rng) * parent.rotation;
        p.centre = parent.centre + UniformInBall(delta_t, rng);
        proposal.push_back(p);
      }
    }
  };

  for (size_t n = 0; n < schedule.epsilon.size(); ++n) {
    if (n > 0) {
      delta_t *= shrink;
      delta_r *= shrink;
      cover();
    }
    weigh_and_prune(static_cast<float>(schedule.epsilon[n]), true);
    ++result.iterations;
  }
  // Final importance sampling at the target width: the highest-ranked sample is the answer
  // (section 3.3 starts ICP from "the highest ranked particle"). At the paper's 3 cm many
  // samples explain every point (weight ties at r = 1), so ties go to the smaller truncated
  // distance sum: the sample nearest the surface, a better start for ICP.
  delta_t *= shrink;
  delta_r *= shrink;
  cover();
  weigh_and_prune(static_cast<float>(schedule.epsilon.back()), false);
  std::vector<size_t> order(proposal.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return log_weight[a] > log_weight[b] ||
           (log_weight[a] == log_weight[b] && truncated[a] < truncated[b]);
  });
  const size_t best = order.front();
  // Modes: the best particles, skipping any within 15 degrees and 15 mm of one already taken.
  constexpr double kModeAngle = 15 * M_PI / 180, kModeDistance = 0.015;
  std::vector<size_t> taken;
  for (size_t i : order) {
    if (taken.size() >= static_cast<size_t>(options.modes)) break;
    const bool near = std::any_of(taken.begin(), taken.end(), [&](size_t t) {
      return RotationAngleBetween(proposal[i].rotation.cast<double>(),
                                  proposal[t].rotation.cast<double>()) < kModeAngle &&
             (proposal[i].centre - proposal[t].centre).norm() < kModeDistance;
    });
    if (!near) taken.push_back(i);
  }
  for (size_t i : taken) result.modes.push_back(ToPose(proposal[i], model_centre));
  result.cam_from_model = ToPose(proposal[best], model_centre);
  result.inlier_fraction = static_cast<double>(inliers[best]) / static_cast<double>(points.size());
  result.ok = true;
  return result;
}

}  // namespace evalrun
