// The descriptor registry: names, config errors, options round trips.

#include <string>

#include <gtest/gtest.h>

#include "descriptors/descriptor.h"
#include "util/error.h"

namespace evalrun {
namespace {

Document Experiment() {
  Document document;
  document.path = "exp.json";
  return document;
}

std::string ErrorOf(const nlohmann::json& spec, const std::string& key_path) {
  try {
    CreateDescriptor(spec, key_path, Experiment());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, NamesAreSorted) {
  EXPECT_EQ(DescriptorNames(),
            (std::vector<std::string>{"c3hlac", "cch", "convosch", "cvfh", "esf", "grsd", "grsd2",
                                      "ourcvfh", "vcsh", "vfh", "vosch", "xy_histogram"}));
}

TEST(Registry, UnknownTypeListsTheKnownOnes) {
  EXPECT_EQ(ErrorOf({{"type", "x"}}, "descriptors[1]"),
            "exp.json: descriptors[1].type: expected one of c3hlac, cch, convosch, cvfh, esf, "
            "grsd, grsd2, ourcvfh, vcsh, vfh, vosch, xy_histogram, "
            "found \"x\"");
  EXPECT_EQ(ErrorOf({{"type", 3}}, "descriptors[0]"),
            "exp.json: descriptors[0].type: expected one of c3hlac, cch, convosch, cvfh, esf, "
            "grsd, grsd2, ourcvfh, vcsh, vfh, vosch, xy_histogram, "
            "found 3");
  EXPECT_EQ(ErrorOf({{"radius", 0.1}}, "descriptors[2]"),
            "exp.json: descriptors[2].type: missing; expected one of c3hlac, cch, convosch, cvfh, "
            "esf, grsd, grsd2, ourcvfh, vcsh, vfh, vosch, xy_histogram");
  EXPECT_EQ(ErrorOf("esf", "descriptors[3]"),
            "exp.json: descriptors[3]: expected an object, found \"esf\"");
}

TEST(Registry, BadOptionsNameTheirKeyPath) {
  EXPECT_EQ(ErrorOf({{"type", "grsd"}, {"radius", -1}}, "descriptors[2]"),
            "exp.json: descriptors[2].radius: expected a value in [0.001, 10], found -1");
  EXPECT_EQ(ErrorOf({{"type", "esf"}, {"samples", "many"}}, "descriptors[0]"),
            "exp.json: descriptors[0].samples: expected an integer, found \"many\"");
  EXPECT_EQ(ErrorOf({{"type", "ourcvfh"}, {"min_points", 0}}, "d"),
            "exp.json: d.min_points: expected a value in [1, 1000000000], found 0");
  const std::string unknown = ErrorOf({{"type", "esf"}, {"sample", 5}}, "descriptors[0]");
  EXPECT_EQ(unknown.rfind("exp.json: descriptors[0].sample: unknown key (known here: ", 0), 0u)
      << unknown;
  EXPECT_NE(unknown.find("samples"), std::string::npos) << unknown;
}

TEST(Registry, OptionsAreReadAndWritten) {
  const auto grsd = CreateDescriptor({{"type", "grsd"}, {"radius", 0.03}}, "d", Experiment());
  EXPECT_EQ(grsd->name(), "grsd");
  EXPECT_DOUBLE_EQ(grsd->options().at("radius").get<double>(), 0.03);
  for (const std::string& name : DescriptorNames()) {
    const auto descriptor = CreateDescriptor({{"type", name}}, "d", Experiment());
    EXPECT_EQ(descriptor->name(), name);
    const nlohmann::json options = descriptor->options();
    EXPECT_EQ(CreateDescriptor(options, "d", Experiment())->options(), options) << name;
    EXPECT_FALSE(DescriptorOptionDocs(name).empty()) << name;
  }
}

TEST(Registry, DefaultDistances) {
  for (const char* name : {"esf", "vfh", "cvfh", "ourcvfh"})
    EXPECT_EQ(CreateDescriptor({{"type", name}}, "d", Experiment())->default_distance(),
              DistanceType::kL1);
  EXPECT_EQ(CreateDescriptor({{"type", "grsd"}}, "d", Experiment())->default_distance(),
            DistanceType::kChiSquare);
}

TEST(Registry, OptionDocsDescribeEachKey) {
  const std::vector<FieldDoc> docs = DescriptorOptionDocs("grsd", "descriptors[]");
  ASSERT_EQ(docs.size(), 3u);
  EXPECT_EQ(docs[0].key, "descriptors[].radius");
  EXPECT_EQ(docs[0].default_value, "0.025");
  EXPECT_FALSE(docs[0].doc.empty());
  EXPECT_THROW(DescriptorOptionDocs("sift"), InputError);
}

}  // namespace
}  // namespace evalrun
