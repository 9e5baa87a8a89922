#include "geometry/point_index.h"

#include <algorithm>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "geometry/test_shapes.h"

namespace evalrun {
namespace {

using test::RandomBox;

double BruteNearestSq(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : points) best = std::min(best, SquaredDistance(p.cast<double>(), q));
  return best;
}

TEST(PointIndexTest, MatchesBruteForce) {
  std::mt19937 rng(1);
  auto points = RandomBox(3000, Eigen::Vector3d(0.1, 0.05, 0.02), &rng);
  // Duplicates and a flat slab stress the median splits.
  for (int i = 0; i < 200; ++i) points.push_back(points[i]);
  for (int i = 0; i < 300; ++i) points.emplace_back(0.01f * i / 300, 0.0f, 0.0f);
  const PointIndex index(points);
  ASSERT_EQ(index.size(), points.size());
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 2000; ++i) {
    // Near queries and far ones (a wildly wrong pose puts the queries far from the model).
    const double scale = i % 2 ? 0.2 : 3.0;
    const Eigen::Vector3d q(scale * u(rng), scale * u(rng), scale * u(rng));
    size_t nearest = 0;
    const double d =
        index.NearestSquaredDistance(q, std::numeric_limits<double>::infinity(), &nearest);
    EXPECT_EQ(d, BruteNearestSq(points, q));
    EXPECT_EQ(SquaredDistance(index.points()[nearest], q), d);
    EXPECT_EQ(index.points()[nearest], points[index.original_index(nearest)].cast<double>());
  }
}

TEST(PointIndexTest, BoundIsReturnedWhenNothingIsCloser) {
  const PointIndex index({Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(2, 0, 0)});
  size_t nearest = 7;
  EXPECT_EQ(index.NearestSquaredDistance(Eigen::Vector3d::Zero(), 0.5, &nearest), 0.5);
  EXPECT_EQ(nearest, 7u);
  EXPECT_EQ(index.NearestSquaredDistance(Eigen::Vector3d::Zero(), 1.0, &nearest), 1.0);
  EXPECT_NEAR(index.NearestSquaredDistance(Eigen::Vector3d(1.9, 0, 0)), 0.01, 1e-15);
  const PointIndex empty{std::vector<Eigen::Vector3f>()};
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.NearestSquaredDistance(Eigen::Vector3d::Zero(), 3.0), 3.0);
}

}  // namespace
}  // namespace evalrun
