#include "perturb/lighting.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "perturb/fast_random.h"

namespace evalrun {

namespace {
constexpr double kDisplayGamma = 1 / 2.2;
}

Eigen::Vector3d BlackbodyLinearSrgb(double kelvin) {
  // Kim, Kang, Lee, Yoo, Lee & Lee, "Design of advanced color temperature control system for
  // HDTV applications" (J. Korean Phys. Soc. 2002): the Planckian locus in CIE 1931 xy.
  const double t = kelvin, t2 = t * t, t3 = t2 * t;
  const double x = t <= 4000 ? -0.2661239e9 / t3 - 0.2343589e6 / t2 + 0.8776956e3 / t + 0.179910
                             : -3.0258469e9 / t3 + 2.1070379e6 / t2 + 0.2226347e3 / t + 0.240390;
  const double x2 = x * x, x3 = x2 * x;
  double y;
  if (t <= 2222) {
    y = -1.1063814 * x3 - 1.34811020 * x2 + 2.18555832 * x - 0.20219683;
  } else if (t <= 4000) {
    y = -0.9549476 * x3 - 1.37418593 * x2 + 2.09137015 * x - 0.16748867;
  } else {
    y = 3.0817580 * x3 - 5.87338670 * x2 + 3.75112997 * x - 0.37001483;
  }
  const Eigen::Vector3d xyz(x / y, 1.0, (1 - x - y) / y);
  Eigen::Matrix3d srgb_from_xyz;  // IEC 61966-2-1, D65
  srgb_from_xyz << 3.2406, -1.5372, -0.4986, -0.9689, 1.8758, 0.0415, 0.0557, -0.2040, 1.0570;
  return srgb_from_xyz * xyz;
}

ColourTemperature::ColourTemperature(const Options& options) : PerturbationWithOptions(options) {
  const Eigen::Vector3d light = BlackbodyLinearSrgb(options_.kelvin);
  const Eigen::Vector3d white = BlackbodyLinearSrgb(options_.white_balance_kelvin);
  Eigen::Vector3d linear = light.cwiseQuotient(white).cwiseMax(0.0);
  linear /= Eigen::Vector3d(0.2126, 0.7152, 0.0722).dot(linear);
  for (int i = 0; i < 3; ++i) gains_[i] = std::pow(linear[i], kDisplayGamma);
}

void ColourTemperature::BeforeRender(RenderSetup* setup, PerturbationRecord* record,
                                     Rng& rng) const {
  setup->lighting.ambient = setup->lighting.ambient.cwiseProduct(gains_);
  for (Light& light : setup->lighting.lights) light.color = light.color.cwiseProduct(gains_);
  record->Set("r_gain", gains_[0]);
  record->Set("g_gain", gains_[1]);
  record->Set("b_gain", gains_[2]);
}

void AmbientRatio::BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const {
  Lighting& lighting = setup->lighting;
  const double ambient = lighting.ambient.mean();
  double directed = 0;
  for (const Light& light : lighting.lights) directed += light.intensity;
  const double total = ambient + directed;
  if (!(total > 0)) {
    record->Set("ratio", 0);
    return;
  }
  const double ratio = lighting.lights.empty() ? 1.0 : options_.ratio;
  const double new_ambient = ratio * total;
  lighting.ambient = ambient > 0 ? Eigen::Vector3d(lighting.ambient * (new_ambient / ambient))
                                 : Eigen::Vector3d::Constant(new_ambient);
  const double new_directed = total - new_ambient;
  for (Light& light : lighting.lights) {
    light.intensity = directed > 0 ? light.intensity * (new_directed / directed)
                                   : new_directed / lighting.lights.size();
  }
  record->Set("ratio", ratio);
}

void LightDirection::BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::FastRng fast = perturb_internal::FastRng::From(rng);
  const double azimuth_deg =
      options_.random_azimuth ? 360.0 * fast.Uniform() : options_.azimuth_deg;
  const double a = options_.angle_deg * M_PI / 180.0, phi = azimuth_deg * M_PI / 180.0;
  // The light comes from (sin a cos phi, sin a sin phi, -cos a) and shines the opposite way.
  const Eigen::Vector3d shines(-std::sin(a) * std::cos(phi), -std::sin(a) * std::sin(phi),
                               std::cos(a));
  int turned = 0;
  for (Light& light : setup->lighting.lights) {
    if (light.type != Light::Type::kDirectional) continue;
    light.frame = Light::Frame::kCamera;
    light.direction = shines;
    ++turned;
  }
  record->Set("azimuth_deg", azimuth_deg);
  record->Set("lights", turned);
}

}  // namespace evalrun
