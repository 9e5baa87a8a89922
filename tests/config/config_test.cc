#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "config/document.h"
#include "config/fields.h"
#include "util/error.h"

namespace evalrun {
namespace {

struct InnerOptions {
  double radius = 0.5;
  std::string label = "a";
  template <class V>
  void VisitFields(V& v) {
    v("radius", radius, "a radius, metres");
    v("label", label, "a label");
  }
  void Check() const { CheckPositive("radius", radius); }
};

enum class Mode { kFast, kExact };

struct OuterOptions {
  int width = 640;
  bool flag = false;
  Mode mode = Mode::kFast;
  Eigen::Vector3d axis{0, 0, 1};
  std::vector<double> values{1, 2};
  InnerOptions inner;
  std::vector<InnerOptions> items;
  template <class V>
  void VisitFields(V& v) {
    v("width", width, "image width");
    v("flag", flag, "a flag");
    v("mode", mode, "how", {{"fast", Mode::kFast}, {"exact", Mode::kExact}});
    v("axis", axis, "an axis");
    v("values", values, "numbers");
    v("inner", inner, "nested");
    v("items", items, "list of nested");
  }
  void Check() const { CheckRange("width", width, 1, 16384); }
};

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("evalrun_config_test_" +
               std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (folder_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The InputError message of reading `text` as OuterOptions (empty if it reads fine).
  std::string ErrorOf(const std::string& name, const std::string& text) {
    try {
      ReadOptions<OuterOptions>(LoadDocument(Write(name, text)));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path folder_;
};

TEST_F(ConfigTest, JsonAndYamlGiveTheSameOptions) {
  const auto json = ReadOptions<OuterOptions>(LoadDocument(
      Write("a.json", R"({"width": 320, "flag": true, "mode": "exact", "axis": [1, 0, 0],
                   "inner": {"radius": 2.5}, "items": [{"label": "x"}, {"radius": 1}]})")));
  const auto yaml = ReadOptions<OuterOptions>(LoadDocument(Write("a.yaml", R"(
width: 320
flag: true
mode: exact
axis: [1, 0, 0]
inner:
  radius: 2.5
items:
  - label: x
  - radius: 1
)")));
  EXPECT_EQ(WriteOptions(json), WriteOptions(yaml));
  EXPECT_EQ(json.width, 320);
  EXPECT_TRUE(json.flag);
  EXPECT_EQ(json.mode, Mode::kExact);
  EXPECT_EQ(json.axis, Eigen::Vector3d(1, 0, 0));
  EXPECT_DOUBLE_EQ(json.inner.radius, 2.5);
  EXPECT_EQ(json.inner.label, "a");  // default kept
  ASSERT_EQ(json.items.size(), 2u);
  EXPECT_EQ(json.items[0].label, "x");
  EXPECT_DOUBLE_EQ(json.items[1].radius, 1.0);
}

TEST_F(ConfigTest, YamlQuotedNumbersStayStrings) {
  const auto options =
      ReadOptions<OuterOptions>(LoadDocument(Write("q.yml", "inner:\n  label: \"42\"\n")));
  EXPECT_EQ(options.inner.label, "42");
  EXPECT_NE(ErrorOf("q2.yml", "inner:\n  label: 42\n"), "");
}

TEST_F(ConfigTest, ErrorsNameFileKeyExpectedAndFound) {
  const std::string unknown = ErrorOf("u.json", R"({"inner": {"radiuss": 1}})");
  EXPECT_NE(unknown.find("u.json: inner.radiuss: unknown key"), std::string::npos) << unknown;
  const std::string type = ErrorOf("t.json", R"({"width": "wide"})");
  EXPECT_NE(type.find("t.json: width: expected an integer, found \"wide\""), std::string::npos)
      << type;
  const std::string range = ErrorOf("r.json", R"({"width": 0})");
  EXPECT_NE(range.find("r.json: width: expected a value in [1, 16384], found 0"), std::string::npos)
      << range;
  const std::string nested = ErrorOf("n.json", R"({"items": [{}, {"radius": -1}]})");
  EXPECT_NE(nested.find("n.json: items[1].radius: expected a positive number, found -1"),
            std::string::npos)
      << nested;
  const std::string choice = ErrorOf("c.json", R"({"mode": "slow"})");
  EXPECT_NE(choice.find("c.json: mode: expected one of fast, exact, found \"slow\""),
            std::string::npos)
      << choice;
  const std::string vector = ErrorOf("v.json", R"({"axis": [1, 2]})");
  EXPECT_NE(vector.find("v.json: axis: expected [x, y, z], found a list of 2"), std::string::npos)
      << vector;
  EXPECT_EQ(unknown.find('\n'), std::string::npos);  // one line
}

TEST_F(ConfigTest, SyntaxErrorsNameFileAndLine) {
  const std::string json = ErrorOf("bad.json", "{\n  \"width\": 3,\n  oops\n}");
  EXPECT_NE(json.find("bad.json: "), std::string::npos);
  EXPECT_NE(json.find("line 3"), std::string::npos) << json;
  const std::string yaml = ErrorOf("bad.yaml", "width: 3\ninner: [1, 2\n");
  EXPECT_NE(yaml.find("bad.yaml: line "), std::string::npos) << yaml;
  EXPECT_NE(ErrorOf("bad.txt", "{}").find("expected a .json, .yaml or .yml file"),
            std::string::npos);
  EXPECT_NE(ErrorOf("dup.yaml", "width: 1\nwidth: 2\n").find("duplicate key"), std::string::npos);
}

// "Billion laughs": nine aliases, each nine of the one before, stand for 9^9 values.
std::string YamlAliasBomb() {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    const std::string prev = "*a" + std::to_string(level - 1);
    text += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 9; ++i) text += (i ? ", " : "") + prev;
    text += "]\n";
  }
  return text;
}

TEST_F(ConfigTest, ExpansionAndNestingBombsAreRefused) {
  EXPECT_NE(ErrorOf("bomb.yaml", YamlAliasBomb()).find("expected at most 1000000 values"),
            std::string::npos);
  const std::string deep(30000, '[');
  const std::string json_error = ErrorOf("deep.json", "{\"values\": " + deep);
  EXPECT_NE(json_error.find("deep.json: values[0]"), std::string::npos) << json_error;
  EXPECT_NE(json_error.find("expected at most 64 levels of nesting"), std::string::npos);
  const std::string yaml_error =
      ErrorOf("deep.yaml", "values: " + deep + std::string(30000, ']') + "\n");
  EXPECT_NE(yaml_error.find("deep.yaml: line 1"), std::string::npos) << yaml_error;
  // 64 levels are fine, 65 are not.
  const std::string levels_64 = "{\"a\": " + std::string(63, '[') + std::string(63, ']') + "}";
  EXPECT_NO_THROW(LoadDocument(Write("ok.json", levels_64)));
  EXPECT_THROW(LoadDocument(Write("no.json", "[" + levels_64 + "]")), InputError);

  Document document = LoadDocument(Write("s.json", "{}"));
  try {
    ApplyOverride("values=" + deep + std::string(30000, ']'), &document);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set values: [0][0]"), std::string::npos) << e.what();
  }
  std::string long_key = "a";
  for (int i = 0; i < 100; ++i) long_key += ".a";
  EXPECT_THROW(ApplyOverride(long_key + "=1", &document), InputError);
}

TEST_F(ConfigTest, NumbersBeyondADoubleAreInputErrors) {
  EXPECT_NE(ErrorOf("big.json", "{\"width\": 1e999}").find("big.json: number overflow"),
            std::string::npos);
  EXPECT_NE(ErrorOf("big.yaml", "width: 1e999\n").find("big.yaml: line 1: number out of range"),
            std::string::npos);
  Document document = LoadDocument(Write("s.json", "{\"items\": []}"));
  EXPECT_THROW(ApplyOverride("width=1e999", &document), InputError);
  try {
    ApplyOverride("items[99999999999999999999].label=x", &document);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("item 99999999999999999999 is out of range"),
              std::string::npos)
        << e.what();
  }
}

// Found by tests/fuzz: a string that is not UTF-8 cannot even be written into an error.
TEST_F(ConfigTest, TextThatIsNotUtf8IsRefused) {
  EXPECT_NE(ErrorOf("bytes.yaml", "inner:\n  label: \xeb\xeb\n")
                .find("bytes.yaml: line 2: expected UTF-8"),
            std::string::npos);
  EXPECT_NE(ErrorOf("key.yaml", "\xeb: 1\n").find("expected UTF-8"), std::string::npos);
  Document document = LoadDocument(Write("s.json", "{}"));
  EXPECT_THROW(ApplyOverride("inner.label=\xeb\xeb", &document), InputError);
  EXPECT_THROW(ApplyOverride("inner.\xeb=1", &document), InputError);
  EXPECT_NE(ErrorOf("bytes.json", "{\"width\": \"\xeb\"}").find("bytes.json: "), std::string::npos);
}

TEST_F(ConfigTest, DuplicateJsonKeysAreRefusedWithTheirPath) {
  EXPECT_NE(ErrorOf("d.json", R"({"inner": {"label": "a", "label": "b"}})")
                .find("d.json: inner: duplicate key 'label'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("d.json", R"({"items": [{"label": "a"}, {"radius": 1, "radius": 2}]})")
                .find("d.json: items[1]: duplicate key 'radius'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("d.json", R"({"width": 1, "width": 2})")
                .find("d.json: the top level: duplicate key 'width'"),
            std::string::npos);
}

TEST_F(ConfigTest, OnlyRegularFilesAreRead) {
  const std::string fifo = (folder_ / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    LoadDocument(fifo);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pipe.json: expected a regular file"), std::string::npos)
        << e.what();
  }
  std::filesystem::create_directories(folder_ / "folder.json");
  EXPECT_THROW(LoadDocument((folder_ / "folder.json").string()), InputError);
}

TEST_F(ConfigTest, JsonCommentsAreAllowed) {
  const auto options = ReadOptions<OuterOptions>(
      LoadDocument(Write("c.json", "// what this answers\n{\"width\": 12 /* px */}")));
  EXPECT_EQ(options.width, 12);
}

TEST_F(ConfigTest, ExtendsMergesObjectsAndReplacesLists) {
  Write("base.json",
        R"({"width": 100, "values": [1, 2, 3], "inner": {"radius": 3, "label": "base"}})");
  const Document document = LoadDocument(
      Write("child.yaml", "extends: base.json\nvalues: [9]\ninner:\n  label: child\n"));
  const auto options = ReadOptions<OuterOptions>(document);
  EXPECT_EQ(options.width, 100);
  EXPECT_EQ(options.values, std::vector<double>{9});
  EXPECT_DOUBLE_EQ(options.inner.radius, 3);
  EXPECT_EQ(options.inner.label, "child");
  // Errors in inherited keys name the base file.
  EXPECT_NE(document.OriginOf("inner.radius").find("base.json"), std::string::npos);
  EXPECT_NE(document.OriginOf("inner.label").find("child.yaml"), std::string::npos);
  Write("bad_base.json", R"({"width": -5})");
  const std::string error = ErrorOf("c2.json", R"({"extends": "bad_base.json", "flag": true})");
  EXPECT_NE(error.find("bad_base.json: width: expected a value in"), std::string::npos) << error;
}

TEST_F(ConfigTest, ExtendsCyclesAndMissingFilesAreErrors) {
  Write("x.json", R"({"extends": "y.json"})");
  Write("y.json", R"({"extends": "x.json"})");
  EXPECT_NE(ErrorOf("z.json", R"({"extends": "x.json"})").find("cycle"), std::string::npos);
  EXPECT_NE(ErrorOf("m.json", R"({"extends": "missing.json"})").find("extends: no such file"),
            std::string::npos);
}

TEST_F(ConfigTest, SetOverridesAnyValue) {
  Document document = LoadDocument(Write("s.json", R"({"width": 100, "items": [{"label": "a"}]})"));
  ApplyOverride("width=200", &document);
  ApplyOverride("inner.label=plain words", &document);
  ApplyOverride("items[0].radius=4.5", &document);
  ApplyOverride("items[1].label=\"new\"", &document);  // appends
  ApplyOverride("values=[5, 6]", &document);
  const auto options = ReadOptions<OuterOptions>(document);
  EXPECT_EQ(options.width, 200);
  EXPECT_EQ(options.inner.label, "plain words");
  ASSERT_EQ(options.items.size(), 2u);
  EXPECT_DOUBLE_EQ(options.items[0].radius, 4.5);
  EXPECT_EQ(options.items[1].label, "new");
  EXPECT_EQ(options.values, (std::vector<double>{5, 6}));
  ApplyOverride("width=0", &document);
  try {
    ReadOptions<OuterOptions>(document);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--set: width: expected a value in", 0), 0u) << e.what();
  }
  EXPECT_THROW(ApplyOverride("noequals", &document), InputError);
  EXPECT_THROW(ApplyOverride("items[7].label=x", &document), InputError);
  EXPECT_THROW(ApplyOverride("a..b=1", &document), InputError);
}

TEST_F(ConfigTest, DocsListEveryFieldWithDefault) {
  const auto rows = DocumentOptions<OuterOptions>();
  auto find = [&rows](const std::string& key) -> const FieldDoc* {
    for (const auto& r : rows)
      if (r.key == key) return &r;
    return nullptr;
  };
  ASSERT_NE(find("width"), nullptr);
  EXPECT_EQ(find("width")->default_value, "640");
  EXPECT_EQ(find("width")->doc, "image width");
  ASSERT_NE(find("inner.radius"), nullptr);
  ASSERT_NE(find("items[].label"), nullptr);
  ASSERT_NE(find("mode"), nullptr);
  EXPECT_EQ(find("mode")->type, "fast|exact");
  EXPECT_EQ(find("mode")->default_value, "\"fast\"");
}

}  // namespace
}  // namespace evalrun
