#include "perturb/corruption.h"

#include <fmt/format.h>

#include "config/check.h"
#include "util/error.h"

namespace evalrun {

namespace {

constexpr const char* kClean = "clean";

// Why each level is what it is: docs/corruptions.md.
const std::vector<CorruptionSpec>* MakeSuite() {
  return new std::vector<CorruptionSpec>{
      // ---- depth sensor
      {"depth_noise",
       "depth sensor",
       "Gaussian depth noise, sigma in mm",
       R"({"type": "depth_noise"})",
       {R"({"sigma_mm": 0.5})", R"({"sigma_mm": 1})", R"({"sigma_mm": 2})", R"({"sigma_mm": 4})",
        R"({"sigma_mm": 8})"}},
      {"kinect",
       "depth sensor",
       "Kinect v1 noise model (axial by distance and angle, lateral, 1/8 px disparity, edge "
       "loss), axial and lateral sigma scaled",
       R"({"type": "kinect_noise"})",
       {R"({"axial_scale": 0.25, "lateral_sigma_px": 0.2})",
        R"({"axial_scale": 0.5, "lateral_sigma_px": 0.4})",
        R"({"axial_scale": 1, "lateral_sigma_px": 0.8})",
        R"({"axial_scale": 2, "lateral_sigma_px": 1.6})",
        R"({"axial_scale": 4, "lateral_sigma_px": 3.2})"}},
      {"disparity",
       "depth sensor",
       "disparity quantisation alone, steps per pixel",
       R"({"type": "kinect_noise", "axial_scale": 0, "lateral_sigma_px": 0,
           "edge_dropout_px": 0})",
       {R"({"disparity_subpixel": 32})", R"({"disparity_subpixel": 16})",
        R"({"disparity_subpixel": 8})", R"({"disparity_subpixel": 4})",
        R"({"disparity_subpixel": 2})"}},
      {"dropout",
       "depth sensor",
       "random loss of single depth samples, probability",
       R"({"type": "kinect_noise", "axial_scale": 0, "lateral_sigma_px": 0,
           "disparity_subpixel": 0, "edge_dropout_px": 0})",
       {R"({"dropout_fraction": 0.02})", R"({"dropout_fraction": 0.05})",
        R"({"dropout_fraction": 0.1})", R"({"dropout_fraction": 0.2})",
        R"({"dropout_fraction": 0.4})"}},
      {"holes",
       "depth sensor",
       "blobs of lost depth (8 px mean radius), share of the object",
       R"({"type": "holes", "radius_px": 8})",
       {R"({"fraction": 0.02})", R"({"fraction": 0.05})", R"({"fraction": 0.1})",
        R"({"fraction": 0.2})", R"({"fraction": 0.35})"}},
      {"flying_pixels",
       "depth sensor",
       "mixed depths at depth edges, share of edge pixels",
       R"({"type": "flying_pixels"})",
       {R"({"probability": 0.1})", R"({"probability": 0.25})", R"({"probability": 0.5})",
        R"({"probability": 0.75})", R"({"probability": 1})"}},
      {"outliers",
       "depth sensor",
       "spurious returns within 0.2 m, share of the object's pixels",
       R"({"type": "outliers"})",
       {R"({"fraction": 0.005})", R"({"fraction": 0.01})", R"({"fraction": 0.02})",
        R"({"fraction": 0.05})", R"({"fraction": 0.1})"}},
      // ---- light and colour
      {"low_light",
       "light and colour",
       "scene illuminance in lux, exposure fixed at 230 lux",
       R"({"type": "illumination"})",
       {R"({"lux": 150})", R"({"lux": 100})", R"({"lux": 50})", R"({"lux": 25})",
        R"({"lux": 10})"}},
      {"over_exposure",
       "light and colour",
       "scene illuminance in lux, exposure fixed at 230 lux",
       R"({"type": "illumination"})",
       {R"({"lux": 350})", R"({"lux": 500})", R"({"lux": 800})", R"({"lux": 1200})",
        R"({"lux": 2000})"}},
      {"colour_temperature",
       "light and colour",
       "light colour in kelvin, white balance fixed at 6500 K",
       R"({"type": "colour_temperature"})",
       {R"({"kelvin": 5000})", R"({"kelvin": 4000})", R"({"kelvin": 3200})", R"({"kelvin": 2700})",
        R"({"kelvin": 2200})"}},
      {"light_direction",
       "light and colour",
       "light from the side: angle to the optical axis in degrees, random azimuth",
       R"({"type": "light_direction", "random_azimuth": true})",
       {R"({"angle_deg": 15})", R"({"angle_deg": 30})", R"({"angle_deg": 45})",
        R"({"angle_deg": 60})", R"({"angle_deg": 75})"}},
      {"motion_blur",
       "light and colour",
       "colour smeared along a line, length in px",
       R"({"type": "motion_blur", "angle_deg": 0})",
       {R"({"length_px": 3})", R"({"length_px": 5})", R"({"length_px": 9})", R"({"length_px": 15})",
        R"({"length_px": 25})"}},
      {"defocus_blur",
       "light and colour",
       "Gaussian blur of the colour image, sigma in px",
       R"({"type": "blur"})",
       {R"({"sigma_px": 0.5})", R"({"sigma_px": 1})", R"({"sigma_px": 1.5})",
        R"({"sigma_px": 2.5})", R"({"sigma_px": 4})"}},
      {"sensor_noise",
       "light and colour",
       "shot and read noise of smaller pixels: full well and read noise in electrons",
       R"({"type": "illumination"})",
       {R"({"full_well_electrons": 4000, "read_noise_electrons": 5})",
        R"({"full_well_electrons": 2000, "read_noise_electrons": 6})",
        R"({"full_well_electrons": 1000, "read_noise_electrons": 8})",
        R"({"full_well_electrons": 500, "read_noise_electrons": 12})",
        R"({"full_well_electrons": 250, "read_noise_electrons": 16})"}},
      {"jpeg",
       "light and colour",
       "JPEG compression of the colour image, quality",
       R"({"type": "jpeg"})",
       {R"({"quality": 90})", R"({"quality": 70})", R"({"quality": 50})", R"({"quality": 30})",
        R"({"quality": 10})"}},
      // ---- geometry and scene
      {"occlusion",
       "geometry and scene",
       "a board hiding a share of the object's pixels",
       R"({"type": "occlusion"})",
       {R"({"fraction": 0.1})", R"({"fraction": 0.2})", R"({"fraction": 0.3})",
        R"({"fraction": 0.4})", R"({"fraction": 0.5})"}},
      {"distance",
       "geometry and scene",
       "camera farther away, factor on the distance",
       R"({"type": "distance"})",
       {R"({"scale": 1.25})", R"({"scale": 1.5})", R"({"scale": 2})", R"({"scale": 3})",
        R"({"scale": 4})"}},
      {"clutter",
       "geometry and scene",
       "look-alike distractors (spheres and boxes), count",
       R"({"type": "clutter"})",
       {R"({"count": 1})", R"({"count": 2})", R"({"count": 3})", R"({"count": 4})",
        R"({"count": 6})"}},
  };
}

std::string JoinOptions(const nlohmann::json& options) {
  std::string text;
  for (auto it = options.begin(); it != options.end(); ++it) {
    if (it.key() == "type") continue;
    text += (text.empty() ? "" : ", ") + it.key() + " " + it.value().dump();
  }
  return text;
}

}  // namespace

const std::vector<CorruptionSpec>& CorruptionSuite() {
  static const std::vector<CorruptionSpec>* suite = MakeSuite();
  return *suite;
}

const CorruptionSpec* FindCorruption(const std::string& name) {
  for (const CorruptionSpec& spec : CorruptionSuite())
    if (name == spec.name) return &spec;
  return nullptr;
}

nlohmann::json CorruptionPerturbationJson(const CorruptionSpec& spec, int severity) {
  EVALRUN_CHECK(severity >= 1 && severity <= 5, "a corruption severity in 1..5");
  nlohmann::json options = nlohmann::json::parse(spec.base);
  options.update(nlohmann::json::parse(spec.levels[static_cast<size_t>(severity - 1)]));
  return options;
}

std::string CorruptionSuiteMarkdown() {
  std::string text =
      "| corruption | group | perturbation | what | 1 | 2 | 3 | 4 | 5 |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const CorruptionSpec& spec : CorruptionSuite()) {
    const nlohmann::json base = nlohmann::json::parse(spec.base);
    const std::string fixed = JoinOptions(base);
    text += fmt::format("| {} | {} | {}{} | {} |", spec.name, spec.group,
                        base.at("type").get<std::string>(), fixed.empty() ? "" : " (" + fixed + ")",
                        spec.what);
    for (const char* level : spec.levels)
      text += " " + JoinOptions(nlohmann::json::parse(level)) + " |";
    text += "\n";
  }
  return text;
}

void CorruptionOptions::Check() const {
  if (name != kClean && FindCorruption(name) == nullptr) {
    std::string known = kClean;
    for (const CorruptionSpec& spec : CorruptionSuite()) known += std::string(", ") + spec.name;
    throw OptionError("name", "expected one of " + known + ", found \"" + name + "\"");
  }
  CheckRange("severity", severity, 0, 5);
}

Corruption::Corruption(const Options& options) : PerturbationWithOptions(options) {
  const CorruptionSpec* spec = FindCorruption(options_.name);
  if (spec == nullptr || options_.severity == 0) return;
  const nlohmann::json inner = CorruptionPerturbationJson(*spec, options_.severity);
  inner_prefix_ = inner.at("type").get<std::string>() + ".";
  Document suite;
  suite.path = "(corruption suite)";
  inner_ = CreatePerturbation(suite, inner, options_.name);
}

Corruption::~Corruption() = default;

bool Corruption::ChangesRenderSetup() const {
  return inner_ != nullptr && inner_->ChangesRenderSetup();
}

namespace {

// Adds the inner perturbation's type to the record's prefix for one call.
class PrefixScope {
 public:
  PrefixScope(PerturbationRecord* record, const std::string& inner)
      : record_(record), outer_(record->prefix) {
    record_->prefix = outer_ + inner;
  }
  ~PrefixScope() { record_->prefix = outer_; }
  PrefixScope(const PrefixScope&) = delete;
  PrefixScope& operator=(const PrefixScope&) = delete;

 private:
  PerturbationRecord* record_;
  std::string outer_;
};

}  // namespace

void Corruption::BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const {
  if (inner_ == nullptr) return;
  const PrefixScope scope(record, inner_prefix_);
  inner_->BeforeRender(setup, record, rng);
}

void Corruption::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  if (inner_ == nullptr) return;
  const PrefixScope scope(record, inner_prefix_);
  inner_->Apply(view, record, rng);
}

}  // namespace evalrun
