// CCH (Ekvall, Hoffmann, Kragic 2003), its X-Y histogram baseline and the window search, on
// small synthetic images whose histograms can be counted by hand.

#include "descriptors/cch.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "descriptors/cch_search.h"
#include "descriptors/xy_histogram.h"

namespace evalrun {
namespace {

using Colour = std::array<uint8_t, 3>;

constexpr Colour kRed{220, 30, 30};
constexpr Colour kBlue{30, 40, 210};

RenderedView BlankView(int width, int height) {
  RenderedView view;
  view.intrinsics.width = width;
  view.intrinsics.height = height;
  view.rgb.assign(static_cast<size_t>(width) * height * 3, 0);
  view.mask.assign(static_cast<size_t>(width) * height, 0);
  return view;
}

void SetPixel(RenderedView* view, int x, int y, const Colour& c, bool object = true) {
  const size_t p = static_cast<size_t>(y) * view->width() + x;
  for (int k = 0; k < 3; ++k) view->rgb[3 * p + k] = c[k];
  view->mask[p] = object ? 255 : 0;
}

// 4 x 4: columns 0-1 red, 2-3 blue, all object.
RenderedView TwoColourView() {
  RenderedView view = BlankView(4, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) SetPixel(&view, x, y, x < 2 ? kRed : kBlue);
  return view;
}

CchOptions TwoColourOptions(int d_max) {
  CchOptions options;
  options.colour.normalisation = CchNormalisation::kNone;
  options.colour.colors = 2;
  options.colour.max_colour_distance = 0;  // no "other" colour: three bins
  options.colour.palettes = {{"duo", {Eigen::Vector3d(220, 30, 30), Eigen::Vector3d(30, 40, 210)}}};
  options.d_max = d_max;
  options.train_pairs = CchTrainPairs::kAll;  // the paper's: every pair
  return options;
}

double Sum(const std::vector<float>& h) {
  double s = 0;
  for (float v : h) s += v;
  return s;
}

// A textured object: 12 px squares of six colours in a fixed irregular layout.
const std::vector<Colour>& ObjectColours() {
  static const std::vector<Colour> colours = {{230, 120, 20}, {20, 110, 60},  {240, 230, 200},
                                              {30, 30, 30},   {160, 40, 150}, {70, 160, 230}};
  return colours;
}
Colour ObjectPixel(int x, int y) {
  const int cell = (x / 12) * 7 + (y / 12) * 3 + ((x / 12) * (y / 12)) % 5;
  return ObjectColours()[static_cast<size_t>(cell) % ObjectColours().size()];
}

// The object (size x size) at (x0, y0) on a black background of width x height.
RenderedView ObjectView(int width, int height, int x0, int y0, int size = 96) {
  RenderedView view = BlankView(width, height);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) SetPixel(&view, x0 + x, y0 + y, ObjectPixel(x, y));
  return view;
}

// A training view of `object`, as the runner makes it (the id is only for messages).
Observation TrainingObservation(const RenderedView* view, const std::string& object, int n) {
  Observation o;
  o.view = view;
  o.id = object + "/train/" + std::to_string(n);
  o.training_object = object;
  return o;
}

Observation QueryObservation(const RenderedView* view, const std::string& id) {
  Observation o;
  o.view = view;
  o.id = id;
  return o;
}

std::unique_ptr<Descriptor> FittedCch(const std::vector<const RenderedView*>& views,
                                      CchOptions options = {}) {
  std::vector<Observation> observations;
  for (size_t i = 0; i < views.size(); ++i)
    observations.push_back(TrainingObservation(views[i], "thing", static_cast<int>(i)));
  std::vector<const Observation*> pointers;
  for (const Observation& o : observations) pointers.push_back(&o);
  const auto fitted = CreateCch(options)->Fit(pointers);
  return CreateDescriptor(fitted->options());
}

TEST(Cch, HandCountedTwoColourImage) {
  const RenderedView view = TwoColourView();
  // All pairs (training): 8 red, 8 blue pixels: rr = 8 * 7 / 2, rb = 64, bb = 28, of 120.
  const CchModel model(TwoColourOptions(2));
  ASSERT_EQ(model.block_size(), 3u);
  const std::vector<float> training = model.TrainingSignature(view, 0);
  EXPECT_FLOAT_EQ(training[0], 28.0f / 120);
  EXPECT_FLOAT_EQ(training[1], 64.0f / 120);
  EXPECT_FLOAT_EQ(training[2], 28.0f / 120);
  // d_max 2 (8-neighbours): 12 horizontal pairs (rr 4, rb 4, bb 4), 12 vertical (rr 6, bb 6),
  // 18 diagonal (rr 6, rb 6, bb 6): rr 16, rb 10, bb 16 of 42.
  const std::vector<float> query = model.MaskQuerySignature(view);
  EXPECT_FLOAT_EQ(query[0], 16.0f / 42);
  EXPECT_FLOAT_EQ(query[1], 10.0f / 42);
  EXPECT_FLOAT_EQ(query[2], 16.0f / 42);
  // A d_max past the image reaches every pair: the query equals the training histogram.
  EXPECT_EQ(CchModel(TwoColourOptions(10)).MaskQuerySignature(view), training);
}

TEST(Cch, LocalPairCountsAgreeWithTheDistanceBinnedCount) {
  // The running-box count (distance_bins 1) against the direct per-offset count summed over its
  // distance bins, on random labels with holes.
  std::mt19937_64 rng(3);
  const int w = 37, h = 29, k = 6;
  std::vector<uint8_t> labels(static_cast<size_t>(w) * h);
  for (uint8_t& l : labels)
    l = rng() % 5 == 0 ? CchModel::kExcluded : static_cast<uint8_t>(rng() % k);
  CchOptions pure;
  pure.colour.colors = k;
  pure.colour.palettes = {{"x", std::vector<Eigen::Vector3d>(k, Eigen::Vector3d::Zero())}};
  CchOptions binned = pure;
  binned.distance_bins = 9;
  const std::vector<float> a = CchModel(pure).Block(labels, w, h, false);
  const std::vector<float> b = CchModel(binned).Block(labels, w, h, false);
  ASSERT_EQ(b.size(), 9 * a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    double sum = 0;
    for (int d = 0; d < 9; ++d) sum += b[d * a.size() + i];
    EXPECT_NEAR(a[i], sum, 1e-6) << i;
  }
  EXPECT_NEAR(Sum(a), 1, 1e-5);
}

TEST(Cch, BlocksAreNormalisedAndIdenticalHistogramsIntersectToOne) {
  const RenderedView a = ObjectView(200, 150, 20, 30);
  const RenderedView b = ObjectView(200, 150, 80, 40, 60);
  std::vector<Observation> observations = {TrainingObservation(&a, "first", 0),
                                           TrainingObservation(&b, "second", 0)};
  const auto fitted = CreateCch()->Fit({&observations[0], &observations[1]});
  const size_t block = 51 * 52 / 2;  // 50 colours and "other"
  ASSERT_EQ(fitted->dimension(), 2 * block);
  const Signature train = fitted->Compute(observations[1]);
  ASSERT_EQ(train.histograms.size(), 1u);
  const std::vector<float>& t = train.histograms[0];
  // Training: only block 1 (object "second"), summing to 1.
  EXPECT_NEAR(Sum(std::vector<float>(t.begin(), t.begin() + block)), 0, 1e-9);
  EXPECT_NEAR(Sum(t), 1, 1e-5);
  // A query fills both blocks, each summing to 1.
  const std::vector<float> q = fitted->Compute(QueryObservation(&b, "second/test/0")).histograms[0];
  EXPECT_NEAR(Sum(std::vector<float>(q.begin(), q.begin() + block)), 1, 1e-5);
  EXPECT_NEAR(Sum(std::vector<float>(q.begin() + block, q.end())), 1, 1e-5);
  EXPECT_NEAR(HistogramIntersection(t, t), 1, 1e-5);
  EXPECT_NEAR(HistogramIntersection(q, q), 2, 1e-5);  // two blocks of 1
  // Intersection with a training entry = that block's intersection.
  const CchModel& model = *CchModelOf(*fitted);
  EXPECT_NEAR(HistogramIntersection(q, t),
              HistogramIntersection(model.BlockOf(q, 1), model.BlockOf(t, 1)), 1e-6);
  EXPECT_EQ(fitted->default_distance(), DistanceType::kIntersection);
}

TEST(Cch, TranslatingTheObjectInTheImageKeepsTheHistogram) {
  const RenderedView here = ObjectView(320, 240, 10, 20);
  const RenderedView there = ObjectView(320, 240, 201, 133);
  const auto cch = FittedCch({&here});
  for (const char* training_object : {"thing", ""}) {
    Observation a = QueryObservation(&here, "thing/0"), b = QueryObservation(&there, "thing/1");
    a.training_object = b.training_object = training_object;
    EXPECT_EQ(cch->Compute(a).histograms, cch->Compute(b).histograms) << training_object;
  }
}

TEST(Cch, GreyWorldMatchesATintedImageBetterThanNoNormalisation) {
  const RenderedView plain = ObjectView(160, 120, 30, 10);
  RenderedView tinted = plain;
  const double gains[3] = {0.6, 0.9, 1.25};  // a warm-to-cold illuminant change
  for (size_t i = 0; i < tinted.rgb.size(); ++i)
    tinted.rgb[i] = static_cast<uint8_t>(std::min(255.0, std::round(tinted.rgb[i] * gains[i % 3])));
  // match[method][0]: the untinted query, [1]: the tinted one, both against the training view.
  double match[2][2];
  int m = 0;
  for (CchNormalisation method : {CchNormalisation::kNone, CchNormalisation::kGreyWorld}) {
    CchOptions options;
    options.colour.normalisation = method;
    const auto cch = FittedCch({&plain}, options);
    const Observation train = TrainingObservation(&plain, "thing", 0);
    const std::vector<float> trained = cch->Compute(train).histograms[0];
    int v = 0;
    for (const RenderedView* view : {&plain, static_cast<const RenderedView*>(&tinted)}) {
      const Observation query = QueryObservation(view, "thing/test/0");
      match[m][v++] = HistogramIntersection(trained, cch->Compute(query).histograms[0]);
    }
    ++m;
  }
  std::printf(
      "[ tint     ] intersection untinted / tinted: none %.3f / %.3f, grey world %.3f / "
      "%.3f\n",
      match[0][0], match[0][1], match[1][0], match[1][1]);
  EXPECT_GT(match[1][1], match[0][1] + 0.2);
  // Grey world undoes the tint (but for the clipped blue channel): nearly the untinted match.
  EXPECT_GT(match[1][1], match[1][0] - 0.05);
  EXPECT_NEAR(match[0][0], match[1][0], 0.05);
}

TEST(Cch, DMaxTrainingPairsMatchTheirOwnQueryExactly) {
  const RenderedView plain = ObjectView(160, 120, 30, 10);
  const Observation train = TrainingObservation(&plain, "thing", 0);
  const Observation query = QueryObservation(&plain, "thing/test/0");
  double match[2];
  for (CchTrainPairs pairs : {CchTrainPairs::kDMax, CchTrainPairs::kAll}) {
    CchOptions options;
    options.train_pairs = pairs;
    const auto cch = FittedCch({&plain}, options);
    match[pairs == CchTrainPairs::kAll] =
        HistogramIntersection(cch->Compute(train).histograms[0], cch->Compute(query).histograms[0]);
  }
  EXPECT_NEAR(match[0], 1.0, 1e-5);  // the default: the same rule for both
  EXPECT_LT(match[1], 0.9);          // all pairs against local pairs: below 1 on the same image
}

TEST(Cch, FitIsDeterministicAndItsOptionsRebuildTheDescriptor) {
  const RenderedView a = ObjectView(160, 120, 30, 10);
  const auto first = FittedCch({&a});
  const auto second = FittedCch({&a});
  EXPECT_EQ(first->options(), second->options());
  EXPECT_EQ(first->options().at("palettes").size(), 1u);
  EXPECT_EQ(first->options().at("palettes")[0].at("object"), "thing");
  EXPECT_FALSE(first->learns_from_training());
  EXPECT_TRUE(CreateCch()->learns_from_training());
  // Another seed is another k-means++ start (same data): still a valid 50-colour palette.
  CchOptions other;
  other.colour.seed = 99;
  EXPECT_EQ(FittedCch({&a}, other)->options().at("palettes")[0].at("colours").size(), 50u);
  // The JSON round trip keeps the palette bit for bit, so the histograms agree.
  const auto rebuilt = CreateDescriptor(first->options());
  Observation o = TrainingObservation(&a, "thing", 0);
  EXPECT_EQ(rebuilt->Compute(o).histograms, first->Compute(o).histograms);
}

TEST(Cch, ConcurrentCallsGiveTheSingleThreadedResult) {
  const RenderedView a = ObjectView(200, 150, 20, 30);
  const RenderedView b = ObjectView(200, 150, 80, 40, 60);
  std::vector<Observation> observations = {TrainingObservation(&a, "first", 0),
                                           TrainingObservation(&b, "second", 0)};
  const auto cch = CreateCch()->Fit({&observations[0], &observations[1]});
  observations.push_back(QueryObservation(&b, "second/test/0"));
  std::vector<std::vector<float>> expected;
  for (const Observation& o : observations) expected.push_back(cch->Compute(o).histograms[0]);
  std::vector<std::vector<float>> results[2];
  std::thread threads[2];
  for (int t = 0; t < 2; ++t) {
    threads[t] = std::thread([&, t] {
      for (int round = 0; round < 3; ++round)
        for (size_t k = 0; k < observations.size(); ++k) {
          const size_t i = t == 0 ? k : observations.size() - 1 - k;
          if (round == 0) results[t].resize(observations.size());
          results[t][i] = cch->Compute(observations[i]).histograms[0];
        }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < 2; ++t) EXPECT_EQ(results[t], expected);
}

TEST(Cch, KMeansFindsWellSeparatedClusters) {
  std::vector<Eigen::Vector3d> colours;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> jitter(-3, 3);
  const Eigen::Vector3d centres[3] = {{20, 20, 200}, {200, 30, 30}, {120, 220, 90}};
  for (int i = 0; i < 300; ++i)
    colours.push_back(centres[i % 3] + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
  const std::vector<Eigen::Vector3d> palette = KMeansPalette(colours, 3, 7, 50);
  ASSERT_EQ(palette.size(), 3u);
  for (const Eigen::Vector3d& c : centres) {
    double nearest = 1e9;
    for (const Eigen::Vector3d& p : palette) nearest = std::min(nearest, (p - c).norm());
    EXPECT_LT(nearest, 1.5);
  }
  EXPECT_EQ(KMeansPalette(colours, 3, 7, 50), palette);
  // Fewer distinct colours than clusters: repeated centres, no failure.
  EXPECT_EQ(KMeansPalette({Eigen::Vector3d(1, 2, 3)}, 4, 1, 10).size(), 4u);
}

TEST(Cch, CloudOnlyAndUnfittedObservationsAreDescriptorErrors) {
  Observation cloud;
  cloud.id = "thing/test/0";
  const RenderedView a = ObjectView(160, 120, 30, 10);
  const auto fitted = FittedCch({&a});
  try {
    fitted->Compute(cloud);
    ADD_FAILURE() << "no error";
  } catch (const DescriptorError& e) {
    EXPECT_NE(std::string(e.what()).find("cch: thing/test/0: no image"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(CreateCch()->Compute(QueryObservation(&a, "thing/test/0")), DescriptorError);
  // A training view of an object Fit never saw.
  try {
    fitted->Compute(TrainingObservation(&a, "other", 0));
    ADD_FAILURE() << "no error";
  } catch (const DescriptorError& e) {
    EXPECT_NE(std::string(e.what()).find("cch: other/train/0: no palette was fitted for training "
                                         "object other"),
              std::string::npos)
        << e.what();
  }
  const RenderedView empty = BlankView(20, 20);
  EXPECT_THROW(fitted->Compute(QueryObservation(&empty, "thing/test/0")), DescriptorError);
}

TEST(Cch, FitOnCloudColoursWhenTheImagesAreNotKept) {
  // The runner's Fit sample keeps only the points; their colours are the object's pixels.
  const RenderedView a = ObjectView(160, 120, 30, 10);
  Observation with_view = TrainingObservation(&a, "thing", 0);
  Observation cloud_only;
  cloud_only.id = "thing/train/0";
  cloud_only.training_object = "thing";
  for (size_t p = 0; p < a.mask.size(); ++p)
    if (a.mask[p] != 0)
      cloud_only.points.rgb.push_back({a.rgb[3 * p], a.rgb[3 * p + 1], a.rgb[3 * p + 2]});
  const auto from_view = CreateCch()->Fit({&with_view});
  const auto from_cloud = CreateCch()->Fit({&cloud_only});
  EXPECT_EQ(from_view->options(), from_cloud->options());
}

TEST(Cch, TrainingObjectMakesATrainingViewAndItsAbsenceAQuery) {
  const RenderedView a = ObjectView(200, 150, 20, 30);
  const RenderedView b = ObjectView(200, 150, 80, 40, 60);
  const Observation first = TrainingObservation(&a, "ycb/banana", 0);
  const Observation second = TrainingObservation(&b, "ycb/mug", 0);
  for (const char* type : {"cch", "xy_histogram"}) {
    const auto fitted = CreateDescriptor({{"type", type}})->Fit({&first, &second});
    // The palettes' objects are the training_object values, not parsed from the ids.
    ASSERT_EQ(fitted->options().at("palettes").size(), 2u) << type;
    EXPECT_EQ(fitted->options().at("palettes")[1].at("object"), "ycb/mug") << type;
    const auto describe = [&](const Observation& o) { return fitted->Compute(o).histograms[0]; };
    std::vector<float> training, query;
    if (const CchModel* cch = CchModelOf(*fitted)) {
      training = cch->TrainingSignature(b, 1);
      query = cch->MaskQuerySignature(b);
    } else {
      const XyHistogramModel& xy = *XyHistogramModelOf(*fitted);
      training = xy.TrainingSignature(b, 1);
      query = xy.MaskQuerySignature(b);
    }
    ASSERT_NE(training, query) << type;
    EXPECT_EQ(describe(second), training) << type;
    // The id has no say: a training-looking id without training_object is a query, and
    // training_object on any id is a training view of that object.
    EXPECT_EQ(describe(QueryObservation(&b, "ycb/mug/train/0")), query) << type;
    Observation renamed = QueryObservation(&b, "view 7");
    renamed.training_object = "ycb/mug";
    EXPECT_EQ(describe(renamed), training) << type;
  }
  // Fit learns only from observations with training_object set.
  const Observation untagged = QueryObservation(&a, "ycb/banana/train/0");
  EXPECT_THROW(CreateCch()->Fit({&untagged}), DescriptorError);
}

TEST(Cch, OptionsAreChecked) {
  CchOptions bad;
  bad.d_max = 1;
  EXPECT_THROW(CreateCch(bad), OptionError);
  bad = CchOptions();
  bad.colour.colors = 300;
  EXPECT_THROW(CreateCch(bad), OptionError);
  bad = CchOptions();
  bad.colour.palettes = {{"x", {Eigen::Vector3d(1, 2, 3)}}};  // 1 colour, 50 expected
  EXPECT_THROW(CreateCch(bad), OptionError);
  EXPECT_THROW(CreateDescriptor({{"type", "cch"}, {"normalisation", "hsv"}}), InputError);
  EXPECT_EQ(CreateDescriptor({{"type", "cch"}, {"normalisation", "rgb_chromaticity"}})
                ->options()
                .at("normalisation"),
            "rgb_chromaticity");
}

TEST(Cch, ChromaticityRemovesIntensity) {
  const uint8_t bright[3] = {200, 100, 50}, dark[3] = {100, 50, 25};
  const RgbImageView a{bright, 1, 1}, b{dark, 1, 1};
  EXPECT_EQ(NormaliseColours(a, nullptr, CchNormalisation::kRgbChromaticity),
            NormaliseColours(b, nullptr, CchNormalisation::kRgbChromaticity));
  EXPECT_EQ(NormaliseColours(a, nullptr, CchNormalisation::kRgbChromaticity),
            (std::vector<uint8_t>{146, 73, 36}));
  // Grey world on one pixel: every channel to 128.
  EXPECT_EQ(NormaliseColours(a, nullptr, CchNormalisation::kGreyWorld),
            (std::vector<uint8_t>{128, 128, 128}));
}

// --- window search and Table I metrics ---

// 640 x 480 clutter: 16 px blocks of random colours (seeded), some from the object's own
// colours, with the object pasted at (x0, y0); the mask marks the object.
RenderedView ClutterScene(int x0, int y0, uint64_t seed) {
  RenderedView view = BlankView(640, 480);
  std::mt19937_64 rng(seed);
  for (int by = 0; by < 480; by += 16) {
    for (int bx = 0; bx < 640; bx += 16) {
      Colour c;
      if (rng() % 3 == 0) {
        c = ObjectColours()[rng() % ObjectColours().size()];
      } else {
        for (uint8_t& v : c) v = static_cast<uint8_t>(rng() % 256);
      }
      for (int y = by; y < by + 16; ++y)
        for (int x = bx; x < bx + 16; ++x) SetPixel(&view, x, y, c, false);
    }
  }
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) SetPixel(&view, x0 + x, y0 + y, ObjectPixel(x, y));
  return view;
}

TEST(CchSearch, FindsAPastedObjectInClutter) {
  const RenderedView train = ObjectView(160, 120, 30, 10);
  const auto cch = FittedCch({&train});
  const CchModel& model = *CchModelOf(*cch);
  const std::vector<float> reference = model.TrainingSignature(train, 0);
  for (const auto& [x0, y0] : {std::pair{300, 200}, std::pair{37, 351}}) {
    const RenderedView scene = ClutterScene(x0, y0, 17);
    const CchSearchResult result = SearchCch(model, 0, ImageOf(scene), {reference});
    EXPECT_EQ(result.votes.rows, (480 - 64) / 16 + 1);
    EXPECT_EQ(result.votes.cols, (640 - 64) / 16 + 1);
    ASSERT_FALSE(result.candidates.empty());
    const LocalisationScore score =
        ScoreLocalisation(result.candidates, scene.mask, scene.width(), scene.height());
    const PixelRect& top = result.candidates[0].window;
    std::printf(
        "[ search   ] object at (%d, %d): top window [%d, %d) x [%d, %d), vote %.3f, "
        "rank %d, INT %.2f, WINSZ %.4f\n",
        x0, y0, top.x_begin, top.x_end, top.y_begin, top.y_end, result.candidates[0].vote,
        score.window_rank, score.integrity, score.window_size);
    EXPECT_TRUE(score.located);
    EXPECT_EQ(score.window_rank, 1);
    EXPECT_GT(score.integrity, 0.8);
    EXPECT_LT(score.window_size, 0.1);
    for (size_t i = 1; i < result.candidates.size(); ++i)
      EXPECT_LE(result.candidates[i].vote, result.candidates[i - 1].vote);
  }
}

TEST(CchSearch, WindowVoteOfAUniformImageIsExact) {
  // Where every pair of the window is of one colour the border pairs cannot bias the
  // histogram: the vote equals the exact window CCH's intersection.
  RenderedView view = BlankView(128, 96);
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) SetPixel(&view, x, y, kRed);
  const CchModel model(TwoColourOptions(10));
  const std::vector<float> reference = {0.5f, 0.2f, 0.3f};
  const CchSearchResult result = SearchCch(model, 0, ImageOf(view), {reference});
  const double exact = HistogramIntersection(
      model.WindowQueryBlock(ImageOf(view), result.votes.WindowAt(1, 2), 0), reference);
  EXPECT_NEAR(result.votes.at(1, 2), exact, 1e-6);
  EXPECT_NEAR(exact, 0.5, 1e-6);
}

TEST(CchSearch, CandidatesGrowWhileTheBorderKeepsPhiOfThePeak) {
  CchVoteMatrix votes;
  votes.rows = 5;
  votes.cols = 6;
  votes.stride = 10;
  votes.window_width = votes.window_height = 20;
  // A peak of 1.0 at (2, 2); its right column 0.6, the one after 0.2; row above 0.55, the rest
  // 0.1; a second, lower peak at (4, 5).
  votes.votes.assign(30, 0.1f);
  const auto set = [&](int r, int c, float v) { votes.votes[r * 6 + c] = v; };
  set(2, 2, 1.0f);
  for (int r = 0; r < 5; ++r) set(r, 3, r == 2 ? 0.6f : 0.1f);
  set(1, 2, 0.55f);
  set(1, 3, 0.55f);
  set(4, 5, 0.4f);
  CchSearchOptions options;
  options.window_width = options.window_height = 20;
  options.stride = 10;
  options.phi = 0.5;
  const std::vector<CchCandidate> c = CandidateWindows(votes, options);
  // (0, 0) starts a plateau of 0.1s, so it is a local maximum too, ranked after both.
  ASSERT_GE(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0].vote, 1.0);
  // Right (0.6) first, then up (mean 0.55 of (1, 2), (1, 3)), then nothing reaches 0.5.
  EXPECT_EQ(c[0].col_begin, 2);
  EXPECT_EQ(c[0].col_last, 3);
  EXPECT_EQ(c[0].row_begin, 1);
  EXPECT_EQ(c[0].row_last, 2);
  EXPECT_EQ(c[0].window, (PixelRect{20, 50, 10, 40}));
  EXPECT_EQ(c[1].peak_row, 4);
  EXPECT_EQ(c[1].peak_col, 5);
  // phi 0.7 stops before the 0.6 column.
  options.phi = 0.7;
  EXPECT_EQ(CandidateWindows(votes, options)[0].window, (PixelRect{20, 40, 20, 40}));
}

TEST(CchSearch, TableOneMetricsOnHandValues) {
  std::vector<uint8_t> mask(100, 0);  // 10 x 10, object = [2, 6) x [2, 6): 16 pixels
  for (int y = 2; y < 6; ++y)
    for (int x = 2; x < 6; ++x) mask[y * 10 + x] = 255;
  EXPECT_DOUBLE_EQ(ObjectIntegrity({0, 4, 0, 10}, mask, 10, 10), 0.5);
  EXPECT_DOUBLE_EQ(ObjectIntegrity({0, 10, 0, 10}, mask, 10, 10), 1.0);
  EXPECT_DOUBLE_EQ(WindowSize({0, 5, 0, 4}, 10, 10), 0.2);
  EXPECT_DOUBLE_EQ(WindowSize({-5, 5, 0, 4}, 10, 10), 0.2);  // clipped
  // Ranked: a miss, a window with a quarter of the object (below 0.4), then one with half.
  const std::vector<PixelRect> ranked = {{7, 10, 7, 10}, {0, 10, 0, 3}, {0, 4, 0, 10}};
  EXPECT_DOUBLE_EQ(ObjectIntegrity(ranked[1], mask, 10, 10), 0.25);
  const LocalisationScore s = ScoreLocalisation(ranked, mask, 10, 10);
  EXPECT_TRUE(s.located);
  EXPECT_EQ(s.window_rank, 3);
  EXPECT_DOUBLE_EQ(s.integrity, 0.5);
  EXPECT_DOUBLE_EQ(s.window_size, 0.4);
  const LocalisationScore none = ScoreLocalisation({ranked[0]}, mask, 10, 10);
  EXPECT_FALSE(none.located);
  EXPECT_EQ(none.window_rank, 0);
  EXPECT_TRUE(std::isnan(none.integrity));
  EXPECT_TRUE(ScoreLocalisation({ranked[1]}, mask, 10, 10, 0.2).located);
}

TEST(CchSearch, BadGeometryIsRejected) {
  CchSearchOptions options;
  options.stride = 40;  // more than half the 64 px window
  EXPECT_THROW(options.Check(), OptionError);
  options.stride = 24;  // not a divisor
  EXPECT_THROW(options.Check(), OptionError);
  const CchModel model(TwoColourOptions(10));
  const RenderedView small = TwoColourView();
  EXPECT_THROW(SearchCch(model, 0, ImageOf(small), {{0.3f, 0.3f, 0.4f}}), DescriptorError);
}

// --- X-Y histograms ---

TEST(XyHistogram, HandCountedTwoColourImage) {
  XyHistogramOptions options;
  options.colour = TwoColourOptions(10).colour;
  options.strips = 2;
  const XyHistogramModel model(options);
  ASSERT_EQ(model.block_size(), 8u);
  // X strips: columns 0-1 all red (8), 2-3 all blue (8); Y strips: rows 0-1 and 2-3 each 4
  // red, 4 blue; over 2 * 16.
  const std::vector<float> h = model.TrainingSignature(TwoColourView(), 0);
  const std::vector<float> expected = {8, 0, 0, 8, 4, 4, 4, 4};
  for (size_t i = 0; i < 8; ++i) EXPECT_FLOAT_EQ(h[i], expected[i] / 32) << i;
}

TEST(XyHistogram, SearchVotesAreTheExactWindowHistograms) {
  const RenderedView train = ObjectView(160, 120, 30, 10);
  Observation o = TrainingObservation(&train, "thing", 0);
  const auto xy = CreateDescriptor(CreateXyHistogram()->Fit({&o})->options());
  const XyHistogramModel& model = *XyHistogramModelOf(*xy);
  const std::vector<float> reference = xy->Compute(o).histograms[0];
  const RenderedView scene = ClutterScene(300, 200, 17);
  const CchSearchResult result = SearchXyHistogram(model, 0, ImageOf(scene), {reference});
  for (const auto& [r, c] : {std::pair{0, 0}, std::pair{12, 18}, std::pair{26, 36}}) {
    const double exact = HistogramIntersection(
        model.WindowQueryBlock(ImageOf(scene), result.votes.WindowAt(r, c), 0), reference);
    EXPECT_NEAR(result.votes.at(r, c), exact, 1e-5) << r << ", " << c;
  }
  const LocalisationScore score =
      ScoreLocalisation(result.candidates, scene.mask, scene.width(), scene.height());
  std::printf("[ xy search] rank %d, INT %.2f, WINSZ %.4f\n", score.window_rank, score.integrity,
              score.window_size);
  EXPECT_TRUE(score.located);
}

}  // namespace
}  // namespace evalrun
