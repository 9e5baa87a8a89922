// C-SVC with an RBF kernel (the VOSCH paper's Sec. V-B), trained by OpenCV's cv::ml::SVM.
//
// Prediction does not go through OpenCV: its thread safety is not documented, and its predict
// gives one label, not a ranking. The trained model is copied out (support vectors, and per
// pair of classes its coefficients and rho) and evaluated here with OpenCV's rule: for the
// pair (i, j), i < j in ascending label order, s = sum_k alpha_k K(sv_k, x) - rho votes for i
// when s > 0, else for j. Scores: votes plus a tie-breaker below half a vote from the sum of
// the object's decision values (s for i, -s for j), so the first object is predict()'s label
// except where votes tie (predict takes the lower label, we the larger margin).

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "match/classifier.h"

namespace evalrun {
namespace {

struct PairFunction {
  int first = 0;  // class indices, first < second
  int second = 0;
  double rho = 0;
  std::vector<int32_t> support;  // indices into the support vectors
  std::vector<double> alpha;
};

class SvmClassifier : public Classifier {
 public:
  SvmClassifier(const Database& database, const SvmOptions& options)
      : dimension_(database.dimension()), scale_(options.scale_bins), gamma_(options.gamma) {
    if (database.empty()) throw std::logic_error("TrainSvm: empty database");
    if (scale_) scaling_ = BinScaling::Fit(database);
    for (size_t e = 0; e < database.size(); ++e) classes_.push_back(database.label(e).object);
    std::sort(classes_.begin(), classes_.end());
    classes_.erase(std::unique(classes_.begin(), classes_.end()), classes_.end());
    if (classes_.size() < 2) return;  // nothing to separate

    const int n = static_cast<int>(database.size());
    const int d = static_cast<int>(dimension_);
    cv::Mat samples(n, d, CV_32F);
    cv::Mat responses(n, 1, CV_32S);
    for (int e = 0; e < n; ++e) {
      Scaled(database.histogram(static_cast<size_t>(e)), samples.ptr<float>(e));
      responses.at<int32_t>(e) = database.label(static_cast<size_t>(e)).object;
    }
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::RBF);
    svm->setC(options.c);
    svm->setGamma(options.gamma);
    // libsvm's stopping tolerance (1e-3); OpenCV's default stops after 1,000 iterations, which
    // can end SMO before it converges on a few thousand views.
    svm->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 10000000, 1e-3));
    try {
      if (!svm->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses)))
        throw std::runtime_error("cv::ml::SVM::train failed");
    } catch (const cv::Exception& e) {
      throw std::runtime_error(std::string("TrainSvm: OpenCV: ") + e.what());
    }
    const cv::Mat support = svm->getSupportVectors();  // CV_32F, one per row
    support_count_ = support.rows;
    support_.resize(static_cast<size_t>(support.rows) * dimension_);
    for (int s = 0; s < support.rows; ++s)
      std::copy(support.ptr<float>(s), support.ptr<float>(s) + d, &support_[s * dimension_]);
    const int count = static_cast<int>(classes_.size());
    int index = 0;
    for (int i = 0; i < count; ++i) {
      for (int j = i + 1; j < count; ++j, ++index) {
        PairFunction pair;
        pair.first = i;
        pair.second = j;
        cv::Mat alpha, indices;
        pair.rho = svm->getDecisionFunction(index, alpha, indices);
        alpha.convertTo(alpha, CV_64F);
        indices.convertTo(indices, CV_32S);
        for (int k = 0; k < static_cast<int>(alpha.total()); ++k) {
          pair.alpha.push_back(alpha.at<double>(k));
          pair.support.push_back(indices.at<int32_t>(k));
        }
        pairs_.push_back(std::move(pair));
      }
    }
  }

  std::string_view name() const override { return "svm"; }

  std::vector<std::pair<int32_t, float>> Rank(Bins histogram) const override {
    if (histogram.size != dimension_)
      throw std::logic_error("SVM: histogram of " + std::to_string(histogram.size) +
                             " bins, trained on " + std::to_string(dimension_));
    const size_t count = classes_.size();
    std::vector<std::pair<int32_t, float>> ranked;
    if (count == 1) {
      ranked.emplace_back(classes_[0], 1.0f);
      return ranked;
    }
    std::vector<float> x(dimension_);
    Scaled(histogram, x.data());
    std::vector<double> kernel(static_cast<size_t>(support_count_));
    for (size_t s = 0; s < kernel.size(); ++s) {
      const float* v = &support_[s * dimension_];
      double squared = 0;
      for (size_t i = 0; i < dimension_; ++i) {
        const double diff = static_cast<double>(x[i]) - v[i];
        squared += diff * diff;
      }
      kernel[s] = std::exp(-gamma_ * squared);
    }
    std::vector<int> votes(count, 0);
    std::vector<double> margins(count, 0.0);
    for (const PairFunction& pair : pairs_) {
      double sum = -pair.rho;
      for (size_t k = 0; k < pair.alpha.size(); ++k)
        sum += pair.alpha[k] * kernel[static_cast<size_t>(pair.support[k])];
      ++votes[static_cast<size_t>(sum > 0 ? pair.first : pair.second)];
      margins[static_cast<size_t>(pair.first)] += sum;
      margins[static_cast<size_t>(pair.second)] -= sum;
    }
    ranked.reserve(count);
    for (size_t c = 0; c < count; ++c) {
      const double tie_breaker = 0.45 * std::tanh(margins[c] / static_cast<double>(count - 1));
      ranked.emplace_back(classes_[c], static_cast<float>(votes[c] + tie_breaker));
    }
    classifier_internal::SortBestFirst(&ranked);
    return ranked;
  }

 private:
  void Scaled(Bins histogram, float* out) const {
    classifier_internal::ScaledCopy(scaling_, scale_, histogram, out);
  }

  size_t dimension_;
  bool scale_;
  double gamma_;
  BinScaling scaling_;
  std::vector<int32_t> classes_;  // ascending, OpenCV's class order
  int support_count_ = 0;
  std::vector<float> support_;  // support_count_ x dimension_
  std::vector<PairFunction> pairs_;
};

}  // namespace

std::unique_ptr<Classifier> TrainSvm(const Database& database, const SvmOptions& options) {
  options.Check();
  return std::make_unique<SvmClassifier>(database, options);
}

}  // namespace evalrun
