#include "match/matcher.h"

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "config/document.h"
#include "config/fields.h"
#include "match/brute_force.h"
#include "match/kdtree.h"
#include "util/error.h"

namespace evalrun {
namespace {

// The InputError message of reading {"matcher": <json>} ("" if it reads fine).
std::string ReadError(const std::string& json, MatcherOptions* out = nullptr) {
  Document document;
  document.path = "experiment.json";
  document.root = nlohmann::json::parse("{\"matcher\": " + json + "}");
  MatcherOptions options;
  try {
    ReadOptions(document, document.root["matcher"], "matcher", &options);
  } catch (const InputError& e) {
    return e.what();
  }
  if (out) *out = options;
  return "";
}

TEST(MatcherOptionsTest, ReadsAndWritesEveryField) {
  MatcherOptions options;
  EXPECT_EQ(ReadError(R"({"type": "kdtree", "distance": "l1", "k": 5, "trees": 8,
                          "checks": 1024, "early_abandoning": false})",
                      &options),
            "");
  EXPECT_EQ(options.type, MatcherType::kKdTree);
  EXPECT_EQ(options.distance, "l1");
  EXPECT_EQ(options.k, 5);
  EXPECT_EQ(options.trees, 8);
  EXPECT_EQ(options.checks, 1024);
  EXPECT_FALSE(options.early_abandoning);
  const nlohmann::json written = WriteOptions(options);
  EXPECT_EQ(written["type"], "kdtree");
  EXPECT_EQ(written["early_abandoning"], false);
  MatcherOptions again;
  EXPECT_EQ(ReadError(written.dump(), &again), "");
  EXPECT_EQ(WriteOptions(again), written);
  EXPECT_EQ(WriteOptions(MatcherOptions{})["type"], "brute_force");
}

TEST(MatcherOptionsTest, UnknownMatcherListsTheKnownOnes) {
  const std::string message = ReadError(R"({"type": "flann"})");
  EXPECT_NE(message.find("experiment.json: matcher.type"), std::string::npos) << message;
  EXPECT_NE(message.find("brute_force"), std::string::npos) << message;
  EXPECT_NE(message.find("kdtree"), std::string::npos) << message;
  EXPECT_NE(message.find("\"flann\""), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(MatcherOptionsTest, UnknownDistanceListsTheKnownOnes) {
  const std::string message = ReadError(R"({"distance": "emd"})");
  EXPECT_NE(message.find("matcher.distance"), std::string::npos) << message;
  for (const auto& name : DistanceNames())
    EXPECT_NE(message.find(name), std::string::npos) << message;
  EXPECT_NE(ReadError(R"({"type": "kdtree", "distance": "intersection"})").find("kdtree"),
            std::string::npos);
}

TEST(MatcherOptionsTest, OutOfRangeValuesAndUnknownKeys) {
  EXPECT_NE(ReadError(R"({"k": 0})").find("matcher.k"), std::string::npos);
  EXPECT_NE(ReadError(R"({"trees": 0})").find("matcher.trees"), std::string::npos);
  EXPECT_NE(ReadError(R"({"checks": -1})").find("matcher.checks"), std::string::npos);
  EXPECT_NE(ReadError(R"({"k": 2.5})").find("expected an integer"), std::string::npos);
  EXPECT_NE(ReadError(R"({"cheks": 10})").find("unknown key"), std::string::npos);
}

TEST(MatcherTest, ParseMatcherTypeListsTheKnownOnes) {
  EXPECT_EQ(ParseMatcherType("kdtree"), MatcherType::kKdTree);
  EXPECT_EQ(MatcherTypeNames(), (std::vector<std::string>{"brute_force", "kdtree"}));
  try {
    ParseMatcherType("lsh");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("brute_force, kdtree"), std::string::npos);
  }
}

TEST(MatcherTest, CreateMatcherUsesTheDescriptorDefaultDistance) {
  auto database = std::make_shared<Database>(2);
  database->Add(std::vector<float>{1, 0}, EntryLabel{0, 0, 0});
  MatcherOptions options;
  auto matcher = CreateMatcher(options, database, DistanceType::kChiSquare, 1);
  EXPECT_EQ(matcher->name(), "brute_force");
  EXPECT_EQ(matcher->distance(), DistanceType::kChiSquare);
  options.distance = "l2";
  EXPECT_EQ(CreateMatcher(options, database, DistanceType::kChiSquare, 1)->distance(),
            DistanceType::kL2);
  options.type = MatcherType::kKdTree;
  EXPECT_EQ(CreateMatcher(options, database, DistanceType::kChiSquare, 1)->name(), "kdtree");
  options.distance.clear();
  try {
    CreateMatcher(options, database, DistanceType::kIntersection, 1);
    FAIL() << "kd-tree over intersection";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("descriptor's default"), std::string::npos);
  }
  options = MatcherOptions{};
  options.distance = "nope";
  EXPECT_THROW(CreateMatcher(options, database, DistanceType::kL1, 1), InputError);
}

TEST(TopKTest, KeepsTheBestPerGroupSortedWithTiesByIndex) {
  Database database(1);
  for (int i = 0; i < 6; ++i) database.Add(std::vector<float>{0}, EntryLabel{i % 2, i, 0});
  TopK entries(3, MatchGroup::kEntry, database);
  EXPECT_TRUE(std::isinf(entries.bound()));
  entries.Offer(0.5f, 4, 0);
  entries.Offer(0.5f, 2, 0);
  entries.Offer(NAN, 0, 0);
  entries.Offer(0.7f, 1, 0);
  entries.Offer(0.1f, 5, 1);
  entries.Offer(0.1f, 5, 0);  // the same entry, not better: keeps histogram 1
  ASSERT_EQ(entries.matches().size(), 3u);
  EXPECT_EQ(entries.matches()[0], (Match{5, 0.1f, 1}));
  EXPECT_EQ(entries.matches()[1], (Match{2, 0.5f, 0}));
  EXPECT_EQ(entries.matches()[2], (Match{4, 0.5f, 0}));
  EXPECT_EQ(entries.bound(), 0.5f);

  TopK objects(2, MatchGroup::kObject, database);
  objects.Offer(0.3f, 0, 0);  // object 0
  objects.Offer(0.4f, 1, 0);  // object 1
  objects.Offer(0.2f, 2, 0);  // object 0 again, better
  objects.Offer(0.9f, 3, 0);  // object 1, worse
  ASSERT_EQ(objects.matches().size(), 2u);
  EXPECT_EQ(objects.matches()[0].entry, 2u);
  EXPECT_EQ(objects.matches()[1].entry, 1u);
}

}  // namespace
}  // namespace evalrun
