#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "perturb/perturbation.h"

namespace evalrun {

// The RGB-D corruption suite (docs/corruptions.md): 18 corruptions in three groups, each with
// five severities whose parameters are fixed here, so that two studies' "robust to noise" mean
// the same thing (as ImageNet-C and ModelNet-C fix theirs). Level 3 is what a consumer RGB-D
// camera (Kinect v1, RealSense D4xx) gives in a normal room at the test views' 0.6-1.0 m.
// Changing a value changes every published score: add a corruption or a suite version instead.
struct CorruptionSpec {
  const char* name;   // "depth_noise"
  const char* group;  // "depth sensor", "light and colour", "geometry and scene"
  const char* what;   // one line for tables and `evalrun list corruptions`
  // The perturbation that makes it: {"type": ..., fixed options}; each level's options are
  // merged over it.
  const char* base;
  std::array<const char*, 5> levels;  // JSON objects, severity 1..5
};

// The suite, in table order (grouped).
const std::vector<CorruptionSpec>& CorruptionSuite();
// The corruption called `name`, or null.
const CorruptionSpec* FindCorruption(const std::string& name);
// The perturbation's JSON ({"type": ..., options}) of `spec` at `severity` (1..5).
nlohmann::json CorruptionPerturbationJson(const CorruptionSpec& spec, int severity);
// The suite as a Markdown table (name, group, perturbation, levels 1-5): docs/corruptions.md
// holds it verbatim (a test keeps the two equal) and `evalrun list corruptions` prints it.
std::string CorruptionSuiteMarkdown();

// `corruption`: one corruption of the suite at one severity, swept as
//   {"key": "perturb.corruption.name", "values": ["clean", "depth_noise", ...]} x
//   {"key": "perturb.corruption.severity", "values": [1, 2, 3, 4, 5]}.
// "clean" (or severity 0) is the identity at every severity: the clean error of the relative
// scores. Otherwise it acts exactly as the perturbation CorruptionPerturbationJson names, with
// the rng this one is given; its record keys are "<type>.<key>" ("corruption.holes.fraction").
struct CorruptionOptions {
  std::string name = "clean";
  int severity = 3;

  template <class V>
  void VisitFields(V& v) {
    v("name", name,
      "a corruption of the suite (evalrun list corruptions, docs/corruptions.md) or clean");
    v("severity", severity, "severity 1 (mild) to 5 (severe); 0: clean");
  }
  void Check() const;
};

class Corruption : public PerturbationWithOptions<CorruptionOptions> {
 public:
  static constexpr const char* kType = "corruption";
  explicit Corruption(const Options& options);
  ~Corruption() override;
  std::string_view name() const override { return kType; }
  bool ChangesRenderSetup() const override;
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const override;
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  std::unique_ptr<Perturbation> inner_;  // null when clean
  std::string inner_prefix_;             // "<type>."
};

}  // namespace evalrun
