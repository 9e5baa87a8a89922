#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "geometry/view_sampling.h"
#include "perturb/corruption.h"
#include "perturb/perturbation.h"
#include "perturb/test_views.h"
#include "util/error.h"

namespace evalrun {
namespace {

using nlohmann::json;

const RenderedView& View() {
  static const RenderedView* view = new RenderedView(
      testing::RenderPrimitive("cube_red", CamFromModelForView(ViewPoint{0.6, 0.5, 0.8, 0})));
  return *view;
}

// The corruption's output and the perturbation it names, run alone with the same rng, agree.
void ExpectSameAsItsPerturbation(const std::string& name, int severity) {
  const CorruptionSpec* spec = FindCorruption(name);
  ASSERT_NE(spec, nullptr) << name;
  const PerturbationChain direct =
      CreatePerturbationChain(json::array({CorruptionPerturbationJson(*spec, severity)}));
  const PerturbationChain corruption = CreatePerturbationChain(
      json::array({{{"type", "corruption"}, {"name", name}, {"severity", severity}}}));
  EXPECT_EQ(direct.ChangesRenderSetup(), corruption.ChangesRenderSetup()) << name;
  RenderSetup a{View().cam_from_model, Lighting{}}, b = a;
  PerturbationRecord ra, rb;
  Rng before_a(3), before_b(3);
  direct.BeforeRender(&a, &ra, before_a);
  corruption.BeforeRender(&b, &rb, before_b);
  EXPECT_TRUE(a.cam_from_model.ToMatrix().isApprox(b.cam_from_model.ToMatrix())) << name;
  EXPECT_EQ(a.lighting.ambient, b.lighting.ambient) << name;
  RenderedView va, vb;
  Rng after_a(4), after_b(4);
  direct.Apply(View(), &va, &ra, after_a);
  corruption.Apply(View(), &vb, &rb, after_b);
  EXPECT_TRUE(testing::SameView(va, vb)) << name << " " << severity;
  // Records carry the inner type: "corruption.holes.fraction" beside "holes.fraction".
  for (const auto& [key, value] : ra.values)
    EXPECT_EQ(rb.values["corruption." + key], value) << name << " " << key;
}

TEST(CorruptionTest, EveryEntryActsAsThePerturbationItNamesAtEverySeverity) {
  EXPECT_GE(CorruptionSuite().size(), 15u);
  for (const CorruptionSpec& spec : CorruptionSuite())
    for (int severity = 1; severity <= 5; ++severity)
      ExpectSameAsItsPerturbation(spec.name, severity);
}

TEST(CorruptionTest, NamesAreUniqueGroupedAndEveryLevelIsValid) {
  std::set<std::string> names, groups;
  for (const CorruptionSpec& spec : CorruptionSuite()) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    groups.insert(spec.group);
    for (int severity = 1; severity <= 5; ++severity)
      EXPECT_NO_THROW(CreatePerturbationChain(CorruptionPerturbationJson(spec, severity)))
          << spec.name << " " << severity;
  }
  EXPECT_EQ(groups,
            (std::set<std::string>{"depth sensor", "light and colour", "geometry and scene"}));
}

TEST(CorruptionTest, CleanAndSeverityZeroAreTheIdentity) {
  for (const json& options : {json{{"type", "corruption"}, {"name", "clean"}, {"severity", 4}},
                              json{{"type", "corruption"}, {"name", "holes"}, {"severity", 0}}}) {
    const PerturbationChain chain = CreatePerturbationChain(json::array({options}));
    RenderedView view;
    PerturbationRecord record;
    Rng rng(1);
    chain.Apply(View(), &view, &record, rng);
    EXPECT_TRUE(testing::SameView(view, View())) << options.dump();
    EXPECT_TRUE(record.values.empty());
  }
}

// Severity is monotone in what each corruption achieves: more holes, more outliers, ...
TEST(CorruptionTest, HigherSeverityAchievesMore) {
  const std::vector<std::pair<std::string, std::string>> measured = {
      {"holes", "corruption.holes.fraction"},
      {"outliers", "corruption.outliers.pixels"},
      {"flying_pixels", "corruption.flying_pixels.pixels"},
      {"occlusion", "corruption.occlusion.fraction"}};
  // A large face: the smallest holes are far smaller than the object.
  const RenderedView plane = testing::RenderPrimitive("plane_white", testing::FacingPlane(0.5));
  for (const auto& [name, key] : measured) {
    double previous = -1;
    for (int severity = 1; severity <= 5; ++severity) {
      const PerturbationChain chain = CreatePerturbationChain(
          json::array({{{"type", "corruption"}, {"name", name}, {"severity", severity}}}));
      RenderedView view;
      PerturbationRecord record;
      Rng rng(2);
      chain.Apply(plane, &view, &record, rng);
      ASSERT_TRUE(record.values.count(key)) << name;
      EXPECT_GT(record.values[key], previous) << name << " " << severity;
      previous = record.values[key];
    }
  }
}

TEST(CorruptionTest, UnknownNameOrSeverityIsAOneLineErrorListingTheSuite) {
  const auto error = [](const json& options) {
    try {
      CreatePerturbationChain(json::array({options}));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string name = error({{"type", "corruption"}, {"name", "fog"}});
  EXPECT_NE(name.find("perturb[0].name"), std::string::npos) << name;
  EXPECT_NE(name.find("clean, depth_noise"), std::string::npos) << name;
  EXPECT_NE(name.find("\"fog\""), std::string::npos) << name;
  const std::string severity = error({{"type", "corruption"}, {"name", "holes"}, {"severity", 6}});
  EXPECT_NE(severity.find("perturb[0].severity"), std::string::npos) << severity;
}

// docs/corruptions.md holds the suite's table as `evalrun list corruptions` prints it.
TEST(CorruptionTest, TheDocumentedTableIsTheSuite) {
  std::ifstream file(std::string(EVALRUN_SOURCE_DIR) + "/docs/corruptions.md");
  ASSERT_TRUE(file) << "docs/corruptions.md";
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_NE(text.str().find(CorruptionSuiteMarkdown()), std::string::npos)
      << "docs/corruptions.md: paste the output of `evalrun list corruptions`:\n"
      << CorruptionSuiteMarkdown();
}

}  // namespace
}  // namespace evalrun
