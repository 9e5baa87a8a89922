// GRSD: the transition histogram on hand-made voxel layouts, and its bookkeeping on views.

#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <pcl/features/grsd.h>
#include <pcl/search/kdtree.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/grsd.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

constexpr double kLeaf = 0.025;  // the default radius

// Bin of the (i, j) entry, i <= j, of the upper triangle of the 6 x 6 transition matrix
// (types 0 noise, 1 plane, 2 cylinder, 3 sphere, 4 edge, 5 empty).
int Bin(int i, int j) { return i * 6 - i * (i - 1) / 2 + (j - i); }

// Points filling the cells (x, y, z) in [0, nx) x [0, ny) x [0, nz) of a kLeaf grid, 4 per
// axis and cell away from the cell faces, all with normal +z: every voxel is a plane (RSD sees
// no normal change). The layout is symmetric, so its centroid is its centre, which GRSD puts at
// a cell centre: with odd counts the cells stay the cells.
Observation Block(int nx, int ny, int nz) {
  Observation o;
  o.id = "block";
  const int per_axis[3] = {nx, ny, nz};
  std::vector<float> coords[3];
  for (int axis = 0; axis < 3; ++axis) {
    for (int cell = 0; cell < per_axis[axis]; ++cell) {
      for (double u : {0.2, 0.4, 0.6, 0.8}) {
        if (per_axis[axis] == 1 && u != 0.2) continue;  // one layer: a flat sheet
        coords[axis].push_back(static_cast<float>((cell + u - per_axis[axis] / 2.0) * kLeaf));
      }
    }
  }
  for (float x : coords[0]) {
    for (float y : coords[1]) {
      for (float z : coords[2]) {
        o.points.xyz.emplace_back(x, y, 1.0f + z);
        o.points.normals.emplace_back(0, 0, 1);
      }
    }
  }
  return o;
}

// Ordered pairs of 26-neighbouring cells inside an nx x ny x nz block.
int AdjacentPairs(int nx, int ny, int nz) {
  // Along one axis of n cells, the offsets -1, 0, 1 that stay inside sum to 3n - 2 over the
  // cells; the product over the axes counts (cell, neighbour-or-itself) pairs.
  return (3 * nx - 2) * (3 * ny - 2) * (3 * nz - 2) - nx * ny * nz;
}

TEST(Grsd, HandMadeLayoutsGiveTheUpperTriangleOfTPlusTTransposed) {
  const auto grsd = CreateGrsd();
  for (const auto& [nx, ny, nz] : {std::tuple{3, 3, 1}, {3, 1, 1}, {3, 3, 3}, {5, 3, 1}}) {
    const std::vector<float> h = grsd->Compute(Block(nx, ny, nz)).histograms.at(0);
    const int cells = nx * ny * nz;
    const int pairs = AdjacentPairs(nx, ny, nz);
    std::vector<float> expected(21, 0.0f);
    expected[Bin(1, 1)] = 2.0f * pairs;           // T(1,1) + T(1,1): the diagonal counts twice
    expected[Bin(1, 5)] = 26.0f * cells - pairs;  // T(1,5) + T(5,1), and T(5,1) = 0
    EXPECT_EQ(h, expected) << nx << "x" << ny << "x" << nz;
  }
}

// PCL's own GRSDEstimation on the observation shifted as ours shifts it.
std::vector<float> PclGrsd(const Observation& o) {
  const Eigen::Vector3d origin =
      descriptors_internal::Centroid(o.points) - Eigen::Vector3d::Constant(kLeaf / 2);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  for (size_t i = 0; i < o.points.size(); ++i) {
    const Eigen::Vector3f p = (o.points.xyz[i].cast<double>() - origin).cast<float>();
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    const Eigen::Vector3f& n = o.points.normals[i];
    normals->push_back(pcl::Normal(n.x(), n.y(), n.z()));
  }
  pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21> grsd;
  grsd.setInputCloud(cloud);
  grsd.setInputNormals(normals);
  grsd.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  grsd.setRadiusSearch(kLeaf);
  pcl::PointCloud<pcl::GRSDSignature21> out;
  grsd.compute(out);
  return std::vector<float>(std::begin(out[0].histogram), std::end(out[0].histogram));
}

TEST(Grsd, AgreesWithPclsGrsdEstimation) {
  // Exactly where RSD's reference point cannot matter (all normals equal)...
  const auto grsd = CreateGrsd();
  for (const Observation& block : {Block(3, 3, 1), Block(5, 3, 1), Block(3, 3, 3)})
    EXPECT_EQ(grsd->Compute(block).histograms.at(0), PclGrsd(block));
  // ... and closely on a view, where PCL's reference is an arbitrary neighbour and ours the
  // nearest to the voxel centroid: the same surface types for most voxels.
  const Observation cube = RenderObservation("cube_red", ViewPoint{0.5, 0.6, 1.15, 0.0});
  const double distance = RelativeL1(grsd->Compute(cube).histograms.at(0), PclGrsd(cube));
  std::printf("[ grsd     ] cube: relative L1 to PCL's GRSDEstimation %.3f\n", distance);
  EXPECT_LT(distance, 0.15);
}

TEST(Grsd, BinsAccountForEveryNeighbourOfEveryVoxel) {
  const auto grsd = CreateGrsd();
  for (const char* id : {"cube_red", "sphere_red", "cylinder_red", "torus_red"}) {
    const Observation o = RenderObservation(id, ViewPoint{0.5, 0.6, 1.15, 0.0});
    const std::vector<float> h = grsd->Compute(o).histograms.at(0);
    // The occupied voxels of the centroid-anchored grid, as PCL's VoxelGrid computes them.
    const Eigen::Vector3d origin =
        descriptors_internal::Centroid(o.points) - Eigen::Vector3d::Constant(kLeaf / 2);
    const float inverse_leaf = 1.0f / static_cast<float>(kLeaf);
    std::set<std::tuple<int, int, int>> voxels;
    for (const Eigen::Vector3f& p : o.points.xyz) {
      const Eigen::Vector3f q = (p.cast<double>() - origin).cast<float>();
      voxels.emplace(static_cast<int>(std::floor(q.x() * inverse_leaf)),
                     static_cast<int>(std::floor(q.y() * inverse_leaf)),
                     static_cast<int>(std::floor(q.z() * inverse_leaf)));
    }
    // Off-diagonal bins hold each 26-neighbour entry once, diagonal bins twice.
    double entries = 0;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) entries += (i == j ? 0.5 : 1.0) * h[Bin(i, j)];
    }
    EXPECT_EQ(entries, 26.0 * voxels.size()) << id;
    EXPECT_EQ(h[Bin(5, 5)], 0.0f) << id;  // empty voxels are never a source
  }
}

TEST(Grsd, RadiusSetsTheVoxelSize) {
  const Observation o = RenderObservation("cube_red", ViewPoint{0.5, 0.6, 1.15, 0.0});
  GrsdOptions fine;
  fine.radius = 0.01;
  const Signature coarse = CreateGrsd()->Compute(o);
  const Signature finer = CreateGrsd(fine)->Compute(o);
  double coarse_sum = 0, fine_sum = 0;
  for (float v : coarse.histograms.at(0)) coarse_sum += v;
  for (float v : finer.histograms.at(0)) fine_sum += v;
  EXPECT_GT(fine_sum, 4 * coarse_sum);  // 2.5x smaller voxels: about 6x more surface voxels
}

TEST(Grsd, NeedsNormals) {
  Observation o = Block(3, 3, 1);
  o.points.normals.clear();
  EXPECT_THROW(CreateGrsd()->Compute(o), DescriptorError);
}

}  // namespace
}  // namespace evalrun::descriptors_testing
