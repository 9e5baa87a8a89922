#include "match/kdtree.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "histogram/kernels.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {

namespace {

using histogram_internal::kLanes;

// FLANN's KDTreeIndex constants: points sampled for a node's mean and variance, and the
// number of highest-variance dimensions the split dimension is drawn from.
constexpr size_t kSampleMean = 100;
constexpr size_t kRandomDimensions = 5;

// Uniform in [0, n) from the raw generator: std::uniform_int_distribution and std::shuffle are
// implementation-defined, this is reproducible everywhere (the modulo bias, < n / 2⁶⁴, is
// irrelevant here).
size_t Draw(Rng& rng, size_t n) { return static_cast<size_t>(rng() % n); }

// A branch not yet searched: the subtree `node` of `tree`, at accumulated bound `mindist`.
struct Branch {
  float mindist;
  int32_t tree;
  int32_t node;
  // std::push_heap keeps the largest on top; the best branch must be "largest".
  bool operator<(const Branch& other) const {
    if (mindist != other.mindist) return mindist > other.mindist;
    if (tree != other.tree) return tree > other.tree;
    return node > other.node;
  }
};

}  // namespace

bool KdTreeSupports(DistanceType distance) { return distance != DistanceType::kIntersection; }

KdTreeMatcher::KdTreeMatcher(std::shared_ptr<const Database> database, DistanceType distance,
                             const KdTreeOptions& options)
    : Matcher(std::move(database), distance), options_(options) {
  if (!KdTreeSupports(distance))
    throw InputError("the kdtree matcher supports chi2, hellinger, l1 and l2, not \"" +
                     std::string(DistanceName(distance)) + "\"");
  EVALRUN_CHECK(options_.trees >= 1 && options_.checks >= 1, "kdtree trees and checks >= 1");
  EVALRUN_CHECK(this->database().size() < static_cast<size_t>(INT32_MAX / 2),
                "kdtree over more than 2^30 entries");
  Timer timer;
  auto forest = std::make_shared<Forest>(this->database().empty() ? 0 : options_.trees);
  ParallelFor(forest->size(), options_.threads,
              [&](size_t tree, int) { (*forest)[tree] = BuildTree(static_cast<int>(tree)); });
  trees_ = std::move(forest);
  build_seconds_ = timer.ElapsedSeconds();
}

KdTreeMatcher::KdTreeMatcher(const KdTreeMatcher& other, int checks)
    : Matcher(other),
      options_(other.options_),
      trees_(other.trees_),
      build_seconds_(other.build_seconds_) {
  EVALRUN_CHECK(checks >= 1, "kdtree checks >= 1");
  options_.checks = checks;
}

std::unique_ptr<KdTreeMatcher> KdTreeMatcher::WithChecks(int checks) const {
  return std::unique_ptr<KdTreeMatcher>(new KdTreeMatcher(*this, checks));
}

std::vector<KdTreeMatcher::Node> KdTreeMatcher::BuildTree(int tree) const {
  const Database& db = database();
  const size_t count = db.size();
  const size_t dimension = db.dimension();
  Rng rng(DeriveSeed(options_.seed, {"kdtree", std::to_string(tree)}));

  // Fisher-Yates, so that each node's first points are a random sample of it.
  std::vector<uint32_t> points(count);
  std::iota(points.begin(), points.end(), 0u);
  for (size_t i = count - 1; i > 0; --i) std::swap(points[i], points[Draw(rng, i + 1)]);

  std::vector<Node> nodes;
  nodes.reserve(2 * count - 1);
  nodes.push_back(Node{-1, -1, 0, 0});
  struct Task {
    int32_t node;
    size_t begin;
    size_t count;
  };
  // Depth-first with an explicit stack: a degenerate split sequence cannot overflow it.
  std::vector<Task> tasks{{0, 0, count}};
  // Float sums over at most 101 points, as FLANN's: vectorised, and precise enough to rank
  // variances.
  std::vector<float> mean(dimension), variance(dimension);
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    uint32_t* ind = points.data() + task.begin;
    const size_t n = task.count;
    if (n == 1) {
      nodes[task.node] = Node{-1, -1, static_cast<int32_t>(ind[0]), 0};
      continue;
    }
    // Mean and variance of the first (randomly ordered) points.
    const size_t samples = std::min(kSampleMean + 1, n);
    std::fill(mean.begin(), mean.end(), 0.0f);
    std::fill(variance.begin(), variance.end(), 0.0f);
    for (size_t s = 0; s < samples; ++s) {
      const float* row = db.row(ind[s]);
      for (size_t d = 0; d < dimension; ++d) mean[d] += row[d];
    }
    const float inverse = 1.0f / static_cast<float>(samples);
    for (size_t d = 0; d < dimension; ++d) mean[d] *= inverse;
    for (size_t s = 0; s < samples; ++s) {
      const float* row = db.row(ind[s]);
      for (size_t d = 0; d < dimension; ++d) {
        const float diff = row[d] - mean[d];
        variance[d] += diff * diff;
      }
    }
    // The kRandomDimensions largest variances (earlier dimension first on ties), one drawn.
    size_t top[kRandomDimensions];
    size_t found = 0;
    for (size_t d = 0; d < dimension; ++d) {
      if (found < kRandomDimensions || variance[d] > variance[top[found - 1]]) {
        size_t j = found < kRandomDimensions ? found++ : found - 1;
        top[j] = d;
        for (; j > 0 && variance[top[j]] > variance[top[j - 1]]; --j) std::swap(top[j], top[j - 1]);
      }
    }
    const size_t feature = top[Draw(rng, found)];
    const float cut = mean[feature];

    // Three-way partition: [0, lim1) < cut, [lim1, lim2) == cut, [lim2, n) > cut.
    const auto value = [&](size_t i) { return db.row(ind[i])[feature]; };
    size_t left = 0;
    size_t right = n;
    while (left < right) {
      if (value(left) < cut) {
        ++left;
      } else {
        std::swap(ind[left], ind[--right]);
      }
    }
    const size_t lim1 = left;
    right = n;
    while (left < right) {
      if (value(left) <= cut) {
        ++left;
      } else {
        std::swap(ind[left], ind[--right]);
      }
    }
    const size_t lim2 = left;
    // FLANN's choice of split position: balanced where the cut leaves room, and the middle
    // when every sampled value is equal (so both sides are never empty).
    size_t split = lim1 > n / 2 ? lim1 : (lim2 < n / 2 ? lim2 : n / 2);
    if (lim1 == n || lim2 == 0) split = n / 2;

    const auto child_left = static_cast<int32_t>(nodes.size());
    nodes.push_back(Node{-1, -1, 0, 0});
    const auto child_right = static_cast<int32_t>(nodes.size());
    nodes.push_back(Node{-1, -1, 0, 0});
    nodes[task.node] = Node{child_left, child_right, static_cast<int32_t>(feature), cut};
    tasks.push_back(Task{child_right, task.begin + split, n - split});
    tasks.push_back(Task{child_left, task.begin, split});
  }
  return nodes;
}

void KdTreeMatcher::SearchInto(const std::vector<Bins>& histograms, TopK* result) const {
  const Database& db = database();
  const size_t stride = db.stride();
  const size_t blocks = stride / kLanes;
  const size_t max_checks = static_cast<size_t>(options_.checks);
  histogram_internal::WithMetric(distance(), [&](auto metric) {
    using M = decltype(metric);
    histogram_internal::AlignedVector<float> raw(stride), prepared(stride);
    std::vector<uint64_t> checked((db.size() + 63) / 64);
    std::vector<Branch> heap;
    for (size_t h = 0; h < histograms.size(); ++h) {
      std::fill(raw.begin(), raw.end(), 0.0f);
      std::copy(histograms[h].data, histograms[h].data + histograms[h].size, raw.begin());
      for (size_t i = 0; i < stride; ++i) prepared[i] = M::Prepare(raw[i]);
      const float offset = histogram_internal::QueryOffset(raw.data(), blocks);
      std::fill(checked.begin(), checked.end(), 0);
      heap.clear();
      size_t checks = 0;

      // FLANN's searchLevel: follow the query's side to a leaf, queueing the other sides with
      // mindist plus the split dimension's term (a heuristic bound: a dimension split twice on
      // the path counts twice, as in FLANN).
      const auto descend = [&](int32_t tree, int32_t node, float mindist) {
        const std::vector<Node>& nodes = (*trees_)[tree];
        while (true) {
          if (result->full() && M::Finish(mindist, offset) > result->bound()) return;
          const Node& n = nodes[node];
          if (n.left < 0) {
            const auto entry = static_cast<uint32_t>(n.feature);
            uint64_t& word = checked[entry / 64];
            const uint64_t bit = uint64_t{1} << (entry % 64);
            if ((word & bit) || (checks >= max_checks && result->full())) return;
            word |= bit;
            ++checks;
            float sum;
            if (histogram_internal::SumBlocksBounded<M>(prepared.data(), db.row(entry), blocks,
                                                        offset, result->BoundFor(entry), &sum))
              result->Offer(M::Finish(sum, offset), entry, static_cast<int32_t>(h));
            return;
          }
          const bool go_left = raw[n.feature] < n.cut;
          const float other = mindist + M::Term(prepared[n.feature], n.cut);
          if (!result->full() || M::Finish(other, offset) < result->bound()) {
            heap.push_back(Branch{other, tree, go_left ? n.right : n.left});
            std::push_heap(heap.begin(), heap.end());
          }
          node = go_left ? n.left : n.right;
        }
      };
      for (size_t tree = 0; tree < trees_->size(); ++tree)
        descend(static_cast<int32_t>(tree), 0, 0.0f);
      while (!heap.empty() && (checks < max_checks || !result->full())) {
        std::pop_heap(heap.begin(), heap.end());
        const Branch branch = heap.back();
        heap.pop_back();
        descend(branch.tree, branch.node, branch.mindist);
      }
    }
  });
}

}  // namespace evalrun
