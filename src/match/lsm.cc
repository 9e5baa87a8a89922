// Linear subspace method (Watanabe and Pakvasa 1973; as used with C3-HLAC by Kanezaki et al.
// 2010 and for VOSCH, 2011, Sec. V-A).

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "match/classifier.h"

namespace evalrun {
namespace {

// Eigenvalues at or below this fraction of the largest are rank deficiency (an object with one
// training vector spans one direction, not object_dims): their eigenvectors are arbitrary
// directions of the null space and would inflate every query's score.
constexpr double kRankTolerance = 1e-10;

// The top `count` eigenvectors (columns, largest eigenvalue first) of rows^T rows, rows being
// n x d, restricted to the numerical rank. Through the n x n Gram matrix when n < d (a few
// training views of a 1,001-bin histogram): rows rows^T u = mu u gives rows^T u / sqrt(mu).
Eigen::MatrixXd TopEigenvectors(const Eigen::MatrixXd& rows, int count) {
  // Nothing to decompose (every bin constant, so the PCA kept no direction): no subspace, and
  // every score is then 0. Eigen's solver must not see a 0 x 0 matrix.
  if (rows.rows() == 0 || rows.cols() == 0) return Eigen::MatrixXd(rows.cols(), 0);
  const bool gram = rows.rows() < rows.cols();
  const Eigen::MatrixXd product =
      gram ? Eigen::MatrixXd(rows * rows.transpose()) : Eigen::MatrixXd(rows.transpose() * rows);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(product);
  if (solver.info() != Eigen::Success) throw std::runtime_error("LSM: eigen decomposition failed");
  const Eigen::VectorXd& values = solver.eigenvalues();  // ascending
  const Eigen::Index n = values.size();
  const double largest = n > 0 ? values[n - 1] : 0;
  Eigen::Index kept = 0;
  while (kept < count && kept < n && values[n - 1 - kept] > kRankTolerance * largest &&
         values[n - 1 - kept] > 0)
    ++kept;
  Eigen::MatrixXd vectors(rows.cols(), kept);
  for (Eigen::Index k = 0; k < kept; ++k) {
    const Eigen::VectorXd u = solver.eigenvectors().col(n - 1 - k);
    vectors.col(k) =
        gram ? Eigen::VectorXd(rows.transpose() * u / std::sqrt(values[n - 1 - k])) : u;
  }
  return vectors;
}

class LsmClassifier : public Classifier {
 public:
  LsmClassifier(const Database& database, const LsmOptions& options)
      : dimension_(database.dimension()), scale_(options.scale_bins) {
    if (database.empty()) throw std::logic_error("TrainLsm: empty database");
    if (scale_) scaling_ = BinScaling::Fit(database);
    const Eigen::Index n = static_cast<Eigen::Index>(database.size());
    const Eigen::Index d = static_cast<Eigen::Index>(dimension_);
    Eigen::MatrixXd x(n, d);
    std::vector<float> row(dimension_);
    for (Eigen::Index e = 0; e < n; ++e) {
      Scaled(database.histogram(static_cast<size_t>(e)), row.data());
      for (Eigen::Index i = 0; i < d; ++i) x(e, i) = row[static_cast<size_t>(i)];
    }
    // The PCA is of the autocorrelation (no mean subtracted), like the object subspaces: the
    // projection stays linear, so a part's histogram (additive descriptors) projects to the
    // part of the whole's and the score |P^T z| / |z| stays independent of the object's size.
    compress_ = options.pca_dims > 0 && options.pca_dims < d;
    Eigen::MatrixXd z = x;
    if (compress_) {
      const Eigen::MatrixXd w = TopEigenvectors(x, options.pca_dims);
      projection_ = w.cast<float>();
      z = x * w;
    }
    std::vector<int32_t> objects;
    for (size_t e = 0; e < database.size(); ++e) objects.push_back(database.label(e).object);
    std::sort(objects.begin(), objects.end());
    objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
    for (int32_t object : objects) {
      std::vector<Eigen::Index> members;
      for (size_t e = 0; e < database.size(); ++e) {
        if (database.label(e).object == object) members.push_back(static_cast<Eigen::Index>(e));
      }
      Eigen::MatrixXd own(static_cast<Eigen::Index>(members.size()), z.cols());
      for (size_t k = 0; k < members.size(); ++k)
        own.row(static_cast<Eigen::Index>(k)) = z.row(members[k]);
      objects_.push_back(object);
      subspaces_.push_back(TopEigenvectors(own, options.object_dims).cast<float>());
    }
  }

  std::string_view name() const override { return "lsm"; }

  std::vector<std::pair<int32_t, float>> Rank(Bins histogram) const override {
    if (histogram.size != dimension_)
      throw std::logic_error("LSM: histogram of " + std::to_string(histogram.size) +
                             " bins, trained on " + std::to_string(dimension_));
    Eigen::VectorXf x(static_cast<Eigen::Index>(dimension_));
    Scaled(histogram, x.data());
    const Eigen::VectorXf z = compress_ ? Eigen::VectorXf(projection_.transpose() * x) : x;
    const float norm = z.norm();
    std::vector<std::pair<int32_t, float>> ranked;
    ranked.reserve(objects_.size());
    for (size_t k = 0; k < objects_.size(); ++k) {
      const float score = norm > 0 ? (subspaces_[k].transpose() * z).norm() / norm : 0.0f;
      ranked.emplace_back(objects_[k], score);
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
  BinScaling scaling_;
  bool compress_ = false;
  Eigen::MatrixXf projection_;  // dimension_ x pca dims, when compress_
  std::vector<int32_t> objects_;
  std::vector<Eigen::MatrixXf> subspaces_;  // per object: (pca dims) x (its subspace dims)
};

}  // namespace

std::unique_ptr<Classifier> TrainLsm(const Database& database, const LsmOptions& options) {
  options.Check();
  return std::make_unique<LsmClassifier>(database, options);
}

}  // namespace evalrun
