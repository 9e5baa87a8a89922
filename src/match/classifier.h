#pragma once

// Trained classifiers over a training Database, the alternative to nearest-neighbour search
// that the VOSCH paper evaluates (Kanezaki et al. 2011, Sec. V): the linear subspace method
// (LSM) and a C-SVC with an RBF kernel. Both map histograms bin-wise into [0, 1] first
// (BinScaling, the paper's Sec. V-C) unless told not to.
//
// A classifier is trained once and then only read: Rank is const, deterministic and safe to
// call from many threads at once. No OpenCV or Eigen in this header.

#include <cstdint>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "config/check.h"
#include "histogram/distance.h"
#include "match/database.h"

namespace evalrun {

class Classifier {
 public:
  virtual ~Classifier();
  virtual std::string_view name() const = 0;
  // Every trained object (ids as in the database's labels) ranked best first with its score,
  // higher is better; equal scores go to the lower object id. The histogram must have the
  // training database's dimension (std::logic_error otherwise).
  virtual std::vector<std::pair<int32_t, float>> Rank(Bins histogram) const = 0;
};

// Bin-wise scaling (the paper's Sec. V-C): each bin's training minimum..maximum maps onto
// [0, 1], for training and test vectors alike. Test values outside the training range map
// outside [0, 1] (not clamped, as libsvm's svm-scale); a bin constant over the training data
// maps to 0.
struct BinScaling {
  std::vector<float> min;
  std::vector<float> max;

  // The range of every bin over all entries of `database` (std::logic_error when empty).
  static BinScaling Fit(const Database& database);
  size_t dimension() const { return min.size(); }
  // `out` receives dimension() values (std::logic_error when the sizes differ).
  void Apply(Bins histogram, float* out) const;
  std::vector<float> Apply(Bins histogram) const;
};

namespace classifier_internal {
// `histogram` into `out`, through `scaling` when `scale` (LSM and SVM share the choice).
void ScaledCopy(const BinScaling& scaling, bool scale, Bins histogram, float* out);
// Best score first, ties to the lower object id: every classifier's ranking order.
void SortBestFirst(std::vector<std::pair<int32_t, float>>* ranked);
}  // namespace classifier_internal

// Linear subspace method. PCA over all training vectors to `pca_dims` dimensions (0, or at
// least the histogram's dimension: uncompressed, as the paper leaves GRSD2); then per object
// the top `object_dims` eigenvectors P_i of its training vectors' autocorrelation in the PCA
// space; an object's score is |P_i^T z| / |z| for the compressed query z (in [0, 1]).
struct LsmOptions {
  int pca_dims = 50;
  int object_dims = 3;
  bool scale_bins = true;

  template <class V>
  void VisitFields(V& v) {
    v("pca_dims", pca_dims,
      "dimensions kept by the PCA over all training vectors (the paper: 50 synthetic, 100 "
      "real); 0 keeps all");
    v("object_dims", object_dims,
      "eigenvectors per object subspace (the paper: 3 synthetic; 10 GRSD2, 50 others real)");
    v("scale_bins", scale_bins, "map each bin's training range onto [0, 1] first (Sec. V-C)");
  }
  void Check() const {
    CheckRange("pca_dims", pca_dims, 0, 100000);
    CheckRange("object_dims", object_dims, 1, 100000);
  }
};

// Trains on every entry of `database` (std::logic_error when it is empty).
std::unique_ptr<Classifier> TrainLsm(const Database& database, const LsmOptions& options = {});

// C-SVC with the RBF kernel exp(-gamma |x - y|^2), trained by OpenCV's cv::ml::SVM (libsvm's
// SMO). Objects are ranked by their one-vs-one votes (so the first is what SVM::predict
// returns, up to ties), ties and the rest by the sum of their pairwise decision values.
struct SvmOptions {
  double c = 128;
  double gamma = 0.0078125;
  bool scale_bins = true;

  template <class V>
  void VisitFields(V& v) {
    v("c", c, "C-SVC cost (the paper: 128; higher did not help)");
    v("gamma", gamma, "RBF kernel width (the paper: 0.0078125 = 2^-7; 0.5 for GRSD2)");
    v("scale_bins", scale_bins, "map each bin's training range onto [0, 1] first (Sec. V-C)");
  }
  void Check() const {
    CheckRange("c", c, 1e-9, 1e12);
    CheckRange("gamma", gamma, 1e-12, 1e6);
  }
};

// Trains on every entry of `database` (std::logic_error when it is empty). One object needs no
// SVM: it is always ranked first.
std::unique_ptr<Classifier> TrainSvm(const Database& database, const SvmOptions& options = {});

}  // namespace evalrun
