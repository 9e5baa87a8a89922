// LSM and SVM classifiers and bin scaling: hand-made cases with known answers, separable
// synthetic clusters, agreement with OpenCV's own prediction, determinism and threads.

#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "config/check.h"
#include "match/classifier.h"
#include "util/random.h"

namespace evalrun {
namespace {

double Uniform(Rng& rng) { return static_cast<double>(rng() >> 11) / 9007199254740992.0; }

// `objects` clusters in `dimension` bins: object o's vectors are non-negative combinations of
// three object-specific random directions (so each object spans a 3-D subspace, as an additive
// histogram's views do) plus a little noise. Returns the database and held-out queries.
struct Clusters {
  Database training{1};
  std::vector<std::vector<float>> queries;
  std::vector<int32_t> truth;
};

Clusters MakeClusters(int objects, size_t dimension, int per_object, uint64_t seed) {
  Rng rng(seed);
  Clusters c;
  c.training = Database(dimension);
  std::vector<std::vector<std::vector<double>>> bases(static_cast<size_t>(objects));
  for (auto& basis : bases) {
    basis.resize(3, std::vector<double>(dimension));
    for (auto& v : basis) {
      for (double& x : v) x = Uniform(rng) < 0.3 ? 10 * Uniform(rng) : 0;
    }
  }
  const auto sample = [&](int o) {
    std::vector<float> h(dimension);
    const double w[3] = {0.5 + Uniform(rng), 0.5 + Uniform(rng), 0.5 + Uniform(rng)};
    for (size_t i = 0; i < dimension; ++i) {
      double x = 0.05 * Uniform(rng);
      for (int k = 0; k < 3; ++k) x += w[k] * bases[static_cast<size_t>(o)][k][i];
      h[i] = static_cast<float>(x);
    }
    return h;
  };
  for (int o = 0; o < objects; ++o) {
    for (int v = 0; v < per_object; ++v) c.training.Add(sample(o), EntryLabel{o, v, 0});
    for (int q = 0; q < 5; ++q) {
      c.queries.push_back(sample(o));
      c.truth.push_back(o);
    }
  }
  return c;
}

TEST(BinScaling, MapsEachBinsTrainingRangeOntoZeroOne) {
  Database db(3);
  db.Add(std::vector<float>{1, 5, 7}, EntryLabel{0, 0, 0});
  db.Add(std::vector<float>{3, 1, 7}, EntryLabel{1, 0, 0});
  db.Add(std::vector<float>{2, 3, 7}, EntryLabel{1, 1, 0});
  const BinScaling s = BinScaling::Fit(db);
  EXPECT_EQ(s.min, (std::vector<float>{1, 1, 7}));
  EXPECT_EQ(s.max, (std::vector<float>{3, 5, 7}));
  EXPECT_EQ(s.Apply(std::vector<float>{1, 5, 7}), (std::vector<float>{0, 1, 0}));
  EXPECT_EQ(s.Apply(std::vector<float>{2, 2, 9}), (std::vector<float>{0.5f, 0.25f, 0}));
  // Outside the training range: not clamped; a constant bin is always 0.
  EXPECT_EQ(s.Apply(std::vector<float>{5, -3, -1}), (std::vector<float>{2, -1, 0}));
  EXPECT_THROW(s.Apply(std::vector<float>{1, 2}), std::logic_error);
  EXPECT_THROW(BinScaling::Fit(Database(3)), std::logic_error);
}

TEST(Lsm, HandMadeTwoDimensionalSubspaces) {
  // Object 0 lies along x, object 1 along y: a query's score is its cosine to each axis.
  Database db(2);
  db.Add(std::vector<float>{1, 0}, EntryLabel{0, 0, 0});
  db.Add(std::vector<float>{2, 0}, EntryLabel{0, 1, 0});
  db.Add(std::vector<float>{0, 3}, EntryLabel{1, 0, 0});
  LsmOptions options;
  options.pca_dims = 0;
  options.object_dims = 3;  // more than the rank (1): the null space must not count
  options.scale_bins = false;
  const auto lsm = TrainLsm(db, options);
  EXPECT_EQ(lsm->name(), "lsm");
  const auto ranked = lsm->Rank(std::vector<float>{3, 1});
  ASSERT_EQ(ranked.size(), 2u);
  EXPECT_EQ(ranked[0].first, 0);
  EXPECT_NEAR(ranked[0].second, 3 / std::sqrt(10.0), 1e-6);
  EXPECT_EQ(ranked[1].first, 1);
  EXPECT_NEAR(ranked[1].second, 1 / std::sqrt(10.0), 1e-6);
  // Scale-free (additive descriptors: a part of an object scores as the whole).
  EXPECT_NEAR(lsm->Rank(std::vector<float>{30, 10})[0].second, ranked[0].second, 1e-6);
  // A tie goes to the lower id; a zero query scores 0 everywhere.
  EXPECT_EQ(lsm->Rank(std::vector<float>{1, 1})[0].first, 0);
  EXPECT_EQ(lsm->Rank(std::vector<float>{0, 0})[0].second, 0.0f);
  // Two training vectors of object 0 spanning the plane: every query fits it fully.
  db.Add(std::vector<float>{0, 1}, EntryLabel{0, 2, 0});
  options.object_dims = 2;
  EXPECT_NEAR(TrainLsm(db, options)->Rank(std::vector<float>{0.3f, 5})[0].second, 1.0, 1e-6);
}

TEST(Lsm, SeparableClustersAreAllRight) {
  const Clusters c = MakeClusters(20, 137, 8, 11);
  for (int pca_dims : {50, 0}) {
    LsmOptions options;
    options.pca_dims = pca_dims;
    const auto lsm = TrainLsm(c.training, options);
    for (size_t q = 0; q < c.queries.size(); ++q) {
      const auto ranked = lsm->Rank(c.queries[q]);
      ASSERT_EQ(ranked.size(), 20u);
      EXPECT_EQ(ranked[0].first, c.truth[q]) << "pca " << pca_dims << " query " << q;
      for (size_t k = 1; k < ranked.size(); ++k) EXPECT_GE(ranked[k - 1].second, ranked[k].second);
    }
  }
}

TEST(Lsm, OneTrainingVectorPerObjectInManyBins) {
  // The paper's synthetic study: one whole-object example per object, 1,001 bins (ConVOSCH),
  // PCA to 50 > 20 training vectors (the rank).
  const Clusters c = MakeClusters(20, 1001, 1, 12);
  const auto lsm = TrainLsm(c.training, LsmOptions{});
  int right = 0;
  for (size_t q = 0; q < c.queries.size(); ++q)
    right += lsm->Rank(c.queries[q])[0].first == c.truth[q];
  std::printf("[ lsm      ] one example per object: %d / %zu right\n", right, c.queries.size());
  EXPECT_GE(right, static_cast<int>(c.queries.size() * 9 / 10));
}

TEST(Lsm, PcaToMoreDimensionsThanTrainingVectorsKeepsTheRanking) {
  // The synthetic study's setting: 49 objects with one vector each, PCA to d = 50 > 49 (the
  // rank). The PCA keeps the span of the training vectors, which holds every object subspace,
  // so P_i^T z is unchanged and only |z| shrinks by a factor common to all objects: the ranking
  // is the uncompressed one (cosine similarity to each object's training vector).
  const Clusters c = MakeClusters(49, 137, 1, 21);
  LsmOptions compressed;
  compressed.pca_dims = 50;
  LsmOptions uncompressed;
  uncompressed.pca_dims = 0;
  const auto a = TrainLsm(c.training, compressed);
  const auto b = TrainLsm(c.training, uncompressed);
  for (size_t q = 0; q < c.queries.size(); ++q) {
    const auto ra = a->Rank(c.queries[q]);
    const auto rb = b->Rank(c.queries[q]);
    ASSERT_EQ(ra.size(), rb.size());
    for (size_t k = 0; k < 5; ++k) EXPECT_EQ(ra[k].first, rb[k].first) << "query " << q;
    // Compressed scores are the uncompressed ones over |Pz| / |z| <= 1.
    EXPECT_GE(ra[0].second, rb[0].second * (1 - 1e-5f)) << "query " << q;
  }
}

TEST(Svm, HandMadeTwoDimensionalCase) {
  // Two classes left and right of x = 0.5 (scaled space), a third one on top.
  Database db(2);
  int view = 0;
  for (float y : {0.0f, 0.5f, 1.0f}) {
    db.Add(std::vector<float>{0.0f, y * 0.6f}, EntryLabel{3, view++, 0});
    db.Add(std::vector<float>{1.0f, y * 0.6f}, EntryLabel{7, view++, 0});
  }
  db.Add(std::vector<float>{0.5f, 1.0f}, EntryLabel{9, view++, 0});
  db.Add(std::vector<float>{0.4f, 1.0f}, EntryLabel{9, view++, 0});
  SvmOptions options;
  options.gamma = 2;
  const auto svm = TrainSvm(db, options);
  EXPECT_EQ(svm->name(), "svm");
  EXPECT_EQ(svm->Rank(std::vector<float>{0.1f, 0.2f})[0].first, 3);
  EXPECT_EQ(svm->Rank(std::vector<float>{0.9f, 0.3f})[0].first, 7);
  EXPECT_EQ(svm->Rank(std::vector<float>{0.5f, 0.95f})[0].first, 9);
  const auto ranked = svm->Rank(std::vector<float>{0.05f, 0.1f});
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].first, 3);
  EXPECT_GE(ranked[0].second, 2.0f - 0.5f);  // won both of its pairs
}

TEST(Svm, SeparableClustersAreAllRightAndAgreeWithOpenCvPredict) {
  const Clusters c = MakeClusters(15, 137, 6, 13);
  const SvmOptions options;
  const auto svm = TrainSvm(c.training, options);
  // OpenCV's own model on the same scaled data.
  const BinScaling scaling = BinScaling::Fit(c.training);
  cv::Mat samples(static_cast<int>(c.training.size()), 137, CV_32F);
  cv::Mat responses(static_cast<int>(c.training.size()), 1, CV_32S);
  for (size_t e = 0; e < c.training.size(); ++e) {
    scaling.Apply(c.training.histogram(e), samples.ptr<float>(static_cast<int>(e)));
    responses.at<int32_t>(static_cast<int>(e)) = c.training.label(e).object;
  }
  cv::Ptr<cv::ml::SVM> reference = cv::ml::SVM::create();
  reference->setType(cv::ml::SVM::C_SVC);
  reference->setKernel(cv::ml::SVM::RBF);
  reference->setC(options.c);
  reference->setGamma(options.gamma);
  reference->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 10000000, 1e-3));
  reference->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses));
  for (size_t q = 0; q < c.queries.size(); ++q) {
    const auto ranked = svm->Rank(c.queries[q]);
    ASSERT_EQ(ranked.size(), 15u);
    EXPECT_EQ(ranked[0].first, c.truth[q]) << q;
    const std::vector<float> x = scaling.Apply(c.queries[q]);
    const float predicted =
        reference->predict(cv::Mat(1, 137, CV_32F, const_cast<float*>(x.data())));
    EXPECT_EQ(ranked[0].first, static_cast<int32_t>(predicted)) << q;
  }
}

TEST(Classifiers, DeterministicAndThreadSafe) {
  const Clusters c = MakeClusters(10, 60, 4, 14);
  const std::unique_ptr<Classifier> models[] = {TrainLsm(c.training), TrainSvm(c.training)};
  for (const auto& model : models) {
    std::vector<std::vector<std::pair<int32_t, float>>> expected;
    for (const auto& q : c.queries) expected.push_back(model->Rank(q));
    const auto again = model->name() == "lsm" ? TrainLsm(c.training) : TrainSvm(c.training);
    for (size_t q = 0; q < c.queries.size(); ++q) EXPECT_EQ(again->Rank(c.queries[q]), expected[q]);
    std::vector<int> mismatches(4, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        for (int round = 0; round < 20; ++round) {
          for (size_t q = 0; q < c.queries.size(); ++q)
            mismatches[static_cast<size_t>(t)] += model->Rank(c.queries[q]) != expected[q];
        }
      });
    }
    for (auto& thread : threads) thread.join();
    for (int m : mismatches) EXPECT_EQ(m, 0) << model->name();
    EXPECT_THROW(model->Rank(std::vector<float>(59)), std::logic_error);
  }
}

TEST(Classifiers, OptionsAreChecked) {
  LsmOptions lsm;
  lsm.object_dims = 0;
  EXPECT_THROW(lsm.Check(), OptionError);
  SvmOptions svm;
  svm.gamma = 0;
  EXPECT_THROW(svm.Check(), OptionError);
  EXPECT_THROW(TrainLsm(Database(4)), std::logic_error);
  EXPECT_THROW(TrainSvm(Database(4)), std::logic_error);
  Database one(2);
  one.Add(std::vector<float>{1, 2}, EntryLabel{4, 0, 0});
  EXPECT_EQ(TrainSvm(one)->Rank(std::vector<float>{0, 0})[0].first, 4);
  EXPECT_EQ(TrainLsm(one)->Rank(std::vector<float>{1, 2})[0].first, 4);
}

}  // namespace
}  // namespace evalrun
