#pragma once

// Perturbations of test views: what changes between the clean rendering a descriptor was
// trained on and the view it is tested with (sensor noise, occlusion, light, distance ...).
//
// A perturbation acts at one or both of two points of a trial:
//   BeforeRender  on the RenderSetup (camera pose, lighting) the view will be rendered with;
//   Apply         on the rendered view, in place (rgb, depth, mask, intrinsics, rectangle).
// Each is a pure function of (input, options, rng state): every random draw comes from the Rng
// the caller passes (seeded from experiment seed + trial, util/random.h), so results do not
// depend on threads or order. Perturbations are immutable after construction; their const
// methods are safe to call from many threads at once.
//
// What the view's fields mean after Apply (RenderedView's own contract, extended):
//   depth  metric z of whatever the sensor sees, 0 where it reports nothing. After occlusion
//          that includes the occluder; after noise, dropout and lateral jitter it is no longer
//          zero exactly off the object.
//   mask   255 on the pixels where the *object* is visible, i.e. what a perfect segmenter
//          would label as the object: occluded pixels are 0 even though they have depth;
//          depth noise and dropout do not change it (a pixel can be mask 255 with depth 0 after
//          dropout, or mask 0 with depth > 0 after lateral jitter). Down-sampling re-samples it.
//   rgb    the colour image; image-wide perturbations (illumination, rgb noise) change the
//          background too, which then is no longer black.
//   x_begin..y_end  still holds every pixel with depth > 0 or mask > 0 (perturbations that add
//          such pixels grow it); pixels outside it can have non-zero rgb.
// Each perturbation's header states what it does to each field.
//
// A Renderer that reuses a view's buffers clears only the rectangle it last drew. Perturbing
// that view in place and rendering into it again can leave stale background pixels (rgb noise,
// illumination); use PerturbationChain::Apply(rendered, &out, ...) to perturb a copy instead.

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/document.h"
#include "config/fields.h"
#include "geometry/pose.h"
#include "render/renderer.h"
#include "util/random.h"

namespace evalrun {

// What may change before rendering. The renderer's intrinsics are fixed when it is created, so
// changes of resolution happen after rendering, on the view (resolution.h).
struct RenderSetup {
  Pose cam_from_model;
  Lighting lighting;
};

// What the perturbations achieved in one trial, e.g. {"occlusion.fraction": 0.2503}: keys are
// "<label>.<key>", the label being the perturbation's type, or "<type>#2", "#3" ... for the
// second and later occurrences of a type in one chain.
struct PerturbationRecord {
  std::map<std::string, double> values;
  std::string prefix;  // set by PerturbationChain before each perturbation runs

  void Set(const std::string& key, double value) { values[prefix + key] = value; }
};

class Perturbation {
 public:
  virtual ~Perturbation() = default;

  // The registry type name ("depth_noise").
  virtual std::string_view name() const = 0;
  // The resolved options, with "type": what CreatePerturbation reads back to an equal object.
  virtual nlohmann::json ToJson() const = 0;

  // True when BeforeRender can change the setup: a runner may then not share one clean
  // rendering between conditions that differ in this perturbation.
  virtual bool ChangesRenderSetup() const { return false; }

  virtual void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const {}
  virtual void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {}
};

// The common part of the perturbations below: an options struct (VisitFields + Check), checked
// on construction (OptionError on a bad value), and written back by ToJson.
template <class OptionsT>
class PerturbationWithOptions : public Perturbation {
 public:
  using Options = OptionsT;
  explicit PerturbationWithOptions(const Options& options) : options_(options) { options_.Check(); }
  const Options& options() const { return options_; }
  nlohmann::json ToJson() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = std::string(name());
    return json;
  }

 protected:
  Options options_;
};

// `none`: the identity, for a baseline condition in a sweep.
struct NoPerturbationOptions {
  template <class V>
  void VisitFields(V&) {}
  void Check() const {}
};
class NoPerturbation : public PerturbationWithOptions<NoPerturbationOptions> {
 public:
  static constexpr const char* kType = "none";
  explicit NoPerturbation(const Options& options = {}) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
};

// An ordered list of perturbations; empty is the identity.
class PerturbationChain {
 public:
  PerturbationChain() = default;
  explicit PerturbationChain(std::vector<std::unique_ptr<Perturbation>> items);

  // Each draws exactly one number from `rng` (even for an empty chain) and gives every
  // perturbation its own stream derived from that number and its position, so changing one
  // perturbation's parameters does not change the random draws of the others (common random
  // numbers across a sweep).
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const;
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const;
  // Copies `rendered` into `out` (reusing out's buffers) and perturbs the copy.
  void Apply(const RenderedView& rendered, RenderedView* out, PerturbationRecord* record,
             Rng& rng) const;

  bool ChangesRenderSetup() const;
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  const Perturbation& operator[](size_t i) const { return *items_[i]; }
  // The resolved chain: a list of option objects.
  nlohmann::json ToJson() const;

 private:
  std::vector<std::unique_ptr<Perturbation>> items_;
  std::vector<std::string> prefixes_;  // "label." per item
};

// ---- Registry (registry.cc) ------------------------------------------------------------

// The known types in their canonical chain order (scene, optics, sensor sampling, depth
// sensor, colour sensor): none, distance, light_direction, ambient_ratio, colour_temperature,
// occlusion, clutter, background, blur, motion_blur, resolution, depth_noise, kinect_noise,
// holes, flying_pixels, outliers, illumination, gain, gamma, hue_shift, rgb_noise, jpeg,
// corruption (a suite entry, last: it may stand for any of the others).
const std::vector<std::string>& PerturbationTypes();

// Creates one perturbation from a JSON object {"type": T, ...T's options} at `key_path` of
// `document` (e.g. "perturb[1]"). Errors are InputError one-liners naming the file and key
// path: an unknown type lists the known ones, an unknown option or a bad value is reported
// with its path ("cfg.json: perturb[1].sigma_mm: expected a value in [0, 100], found -1").
std::unique_ptr<Perturbation> CreatePerturbation(const Document& document,
                                                 const nlohmann::json& node,
                                                 const std::string& key_path);

// A chain from a list of such objects (a single object is a chain of one).
PerturbationChain CreatePerturbationChain(const Document& document, const nlohmann::json& node,
                                          const std::string& key_path);
// The same for JSON that did not come from a file; errors name the file as "(inline)".
PerturbationChain CreatePerturbationChain(const nlohmann::json& node,
                                          const std::string& key_path = "perturb");

// Sets one parameter of a chain's JSON before it is created, for sweeps over
// "perturb.<type>.<param>": `type_dot_param` is "<type>.<param>" ("occlusion.fraction").
// When the chain has no element of that type, one is inserted at its canonical position
// (PerturbationTypes order) with just that parameter set; a type that occurs more than once
// is ambiguous (address it as perturb[i].param instead). Throws InputError for an unknown type
// or an ambiguous one; the value itself is checked when the chain is created.
void SetChainParameter(nlohmann::json* chain, const std::string& type_dot_param,
                       const nlohmann::json& value);

// Documentation of every type's options, keys "perturb.<type>.<option>" (for `evalrun list`).
std::vector<FieldDoc> DocumentPerturbations();

}  // namespace evalrun
