// The VOSCH family (GRSD2, C3-HLAC, VOSCH, ConVOSCH): layouts, additivity, rotation
// behaviour, the paper's Fig. 3 (die vs cube, colours of one shape), the relation of GRSD2 to
// PCL's GRSD, and Otsu's thresholds.

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <pcl/features/grsd.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/rsd.h>
#include <pcl/search/kdtree.h>

#include "descriptors/c3hlac.h"
#include "descriptors/descriptor_common.h"
#include "descriptors/grsd.h"
#include "descriptors/grsd2.h"
#include "descriptors/test_clouds.h"
#include "descriptors/vosch.h"
#include "descriptors/voxel_grid.h"
#include "util/random.h"

namespace evalrun::descriptors_testing {
namespace {

using vosch_internal::Cell;
using vosch_internal::VoxelGrid;

const ViewPoint kView{0.5, 0.6, 1.15, 0.0};

// Bin of (i, j), i <= j, in GRSD2's upper triangle (the same as PCL GRSD's).
int Bin(int i, int j) { return i * 6 - i * (i - 1) / 2 + (j - i); }

// A random blob of cells (a connected-ish lump in a 7^3 box) with random or one colour.
VoxelGrid RandomGrid(uint64_t seed, bool one_colour) {
  Rng rng(seed);
  std::vector<Cell> cells;
  std::vector<Eigen::Vector3d> colours;
  for (int x = -3; x <= 3; ++x) {
    for (int y = -3; y <= 3; ++y) {
      for (int z = -3; z <= 3; ++z) {
        if ((rng() >> 40) % 100 < 45) continue;
        cells.push_back({x, y, z});
        colours.emplace_back(one_colour ? Eigen::Vector3d(200, 90, 30)
                                        : Eigen::Vector3d((rng() >> 40) % 256, (rng() >> 40) % 256,
                                                          (rng() >> 40) % 256));
      }
    }
  }
  return vosch_internal::FromCells(cells, colours);
}

std::vector<int8_t> RandomClasses(const VoxelGrid& grid, uint64_t seed) {
  Rng rng(seed);
  std::vector<int8_t> classes;
  for (size_t v = 0; v < grid.size(); ++v)
    classes.push_back(static_cast<int8_t>((rng() >> 40) % 5));
  return classes;
}

void ExpectNear(const std::vector<float>& a, const std::vector<float>& b, double relative,
                const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i)
    EXPECT_NEAR(a[i], b[i], relative * (1 + std::abs(a[i]))) << what << " bin " << i;
}

TEST(VoschLayout, ThirteenDisplacementsInTheStatedOrderAndTheirNegationsCoverTheRest) {
  const auto& d = vosch_internal::kDisplacements;
  EXPECT_EQ(d[0], (Cell{-1, -1, -1}));
  EXPECT_EQ(d[1], (Cell{-1, 0, -1}));
  EXPECT_EQ(d[8], (Cell{1, 1, -1}));
  EXPECT_EQ(d[9], (Cell{-1, -1, 0}));
  EXPECT_EQ(d[11], (Cell{1, -1, 0}));
  EXPECT_EQ(d[12], (Cell{-1, 0, 0}));
  std::set<Cell> all;
  for (const Cell& c : d) {
    all.insert(c);
    all.insert({-c[0], -c[1], -c[2]});
  }
  EXPECT_EQ(all.size(), 26u);
  EXPECT_EQ(all.count({0, 0, 0}), 0u);
}

TEST(VoschLayout, DimensionsAndRegistry) {
  Document document;
  document.path = "test.json";
  const auto create = [&](const nlohmann::json& spec) {
    return CreateDescriptor(spec, "descriptors[0]", document);
  };
  EXPECT_EQ(create({{"type", "grsd2"}})->dimension(), 20u);
  EXPECT_EQ(create({{"type", "c3hlac"}})->dimension(), 117u);
  EXPECT_EQ(create({{"type", "c3hlac"}, {"form", 981}})->dimension(), 981u);
  EXPECT_EQ(create({{"type", "vosch"}})->dimension(), 137u);
  EXPECT_EQ(create({{"type", "convosch"}})->dimension(), 1001u);
  EXPECT_THROW(create({{"type", "c3hlac"}, {"form", 118}}), InputError);
  EXPECT_THROW(create({{"type", "vosch"}, {"thresholds", {1, 2}}}), InputError);
  EXPECT_THROW(create({{"type", "vosch"}, {"thresholds", {1, 2, 300}}}), InputError);
  const Observation cube = RenderObservation("cube_red", kView);
  for (const char* type : {"grsd2", "c3hlac", "vosch", "convosch"}) {
    const auto descriptor = create({{"type", type}});
    const std::vector<float> h = descriptor->Compute(cube).histograms.at(0);
    EXPECT_EQ(h.size(), descriptor->dimension()) << type;
    EXPECT_EQ(descriptor->default_distance(), DistanceType::kChiSquare) << type;
  }
  const std::vector<float> convosch = create({{"type", "convosch"}})->Compute(cube).histograms[0];
  EXPECT_EQ(*std::max_element(convosch.begin(), convosch.end()), 1.0f);
  EXPECT_GE(*std::min_element(convosch.begin(), convosch.end()), 0.0f);
}

TEST(VoschLayout, VoschIsGrsd2ThenC3Hlac117) {
  const Observation o = RenderObservation("torus_green", kView);
  const std::vector<float> vosch = CreateVosch()->Compute(o).histograms.at(0);
  const std::vector<float> grsd2 = CreateGrsd2()->Compute(o).histograms.at(0);
  const std::vector<float> c3 = CreateC3Hlac()->Compute(o).histograms.at(0);
  std::vector<float> expected = grsd2;
  expected.insert(expected.end(), c3.begin(), c3.end());
  EXPECT_EQ(vosch, expected);
}

TEST(C3Hlac, OneVoxelAndOnePairByHand) {
  // One voxel of colour (255, 0, 127.5 + 1): c = (255, 0, 0, 255, s, k), bits (1, 0, 1).
  const double v = 128.5;
  const double s = 255 * std::sin(v * M_PI / 510), k = 255 * std::cos(v * M_PI / 510);
  const VoxelGrid one = vosch_internal::FromCells({{0, 0, 0}}, {Eigen::Vector3d(255, 0, v)});
  const std::vector<float> h =
      vosch_internal::C3HlacHistogram(one, Eigen::Vector3d::Constant(127.5), 117);
  const double c[6] = {255, 255 * std::cos(M_PI / 2), 0, 255, s, k};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(h[i], c[i] / 255, 1e-6) << i;
  for (int i = 6; i < 42; ++i) EXPECT_EQ(h[i], 0.0f) << "no neighbours";
  EXPECT_NEAR(h[42], c[0] * c[0] / 65025, 1e-6);      // (r, r)
  EXPECT_NEAR(h[42 + 4], c[0] * c[4] / 65025, 1e-6);  // (r, b)
  const float bits[6] = {1, 0, 0, 1, 1, 0};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(h[63 + i], bits[i]) << i;
  // Self, cross-channel: RG (r g, r g', r' g, r' g'), RB, GB.
  const float self[12] = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(h[105 + i], self[i]) << i;

  // Two voxels: (0,0,0) and (-1,0,0) = (0,0,0) + a_12. Only a_12's block is non-zero in form
  // 981, and it holds f(x) f(x + a_12)^T for x = (0,0,0).
  const VoxelGrid two = vosch_internal::FromCells(
      {{0, 0, 0}, {-1, 0, 0}}, {Eigen::Vector3d(255, 0, 0), Eigen::Vector3d(0, 255, 0)});
  const std::vector<float> f =
      vosch_internal::C3HlacHistogram(two, Eigen::Vector3d::Constant(127.5), 981);
  ASSERT_EQ(f.size(), 981u);
  for (int block = 0; block < 13; ++block) {
    double sum = 0;
    for (int i = 0; i < 36; ++i) sum += f[6 + 36 * block + i];
    if (block != 12) {
      EXPECT_EQ(sum, 0.0) << block;
    }
  }
  // x = (0,0,0) is red: c = (255, ~0, 0, 255, 0, 255); its neighbour green c' = (0, 255, 255,
  // ~0, 0, 255). (r, r') = 255 * 255 / 65025 = 1.
  EXPECT_NEAR(f[6 + 36 * 12 + 1], 1.0, 1e-6);
  EXPECT_NEAR(f[501 + 36 * 12 + 1], 1.0, 1e-6);  // binarised: r_b * (1 - r_b') = 1
}

TEST(Additivity, Grsd2AndC3HlacAreSumsOverAnySplitOfTheReferenceVoxels) {
  // Parts are sets of reference voxels; every voxel still sees its neighbours in the whole
  // grid, so a pair across the cut is counted once from each side, as in the whole.
  for (uint64_t seed : {1u, 2u, 3u}) {
    const VoxelGrid grid = RandomGrid(seed, false);
    const std::vector<int8_t> classes = RandomClasses(grid, seed + 10);
    vosch_internal::ReferenceMask left(grid.size()), right(grid.size());
    for (size_t v = 0; v < grid.size(); ++v) {
      left[v] = grid.cells[v][0] < 1;  // cut at x = 1
      right[v] = !left[v];
    }
    const std::vector<float> whole = vosch_internal::Grsd2Histogram(grid, classes);
    std::vector<float> sum = vosch_internal::Grsd2Histogram(grid, classes, &left);
    const std::vector<float> b = vosch_internal::Grsd2Histogram(grid, classes, &right);
    for (size_t i = 0; i < sum.size(); ++i) sum[i] += b[i];
    EXPECT_EQ(sum, whole);  // integer counts: exact
    for (int form : {117, 981}) {
      const Eigen::Vector3d t = Eigen::Vector3d::Constant(127.5);
      const std::vector<float> all = vosch_internal::C3HlacHistogram(grid, t, form);
      std::vector<float> parts = vosch_internal::C3HlacHistogram(grid, t, form, &left);
      const std::vector<float> other = vosch_internal::C3HlacHistogram(grid, t, form, &right);
      for (size_t i = 0; i < parts.size(); ++i) parts[i] += other[i];
      ExpectNear(parts, all, 1e-5, "c3hlac");
    }
  }
}

TEST(Additivity, HoldsOnARenderedViewThroughTheRsdClasses) {
  const Observation o = RenderObservation("cylinder_orange", kView);
  const VoxelGrid grid = vosch_internal::BuildVoxelGrid(o.points, 0.01);
  const std::vector<int8_t> classes =
      vosch_internal::ObservationClasses("grsd2", o, grid, 0.02, 5, 0.2);
  vosch_internal::ReferenceMask top(grid.size()), bottom(grid.size());
  for (size_t v = 0; v < grid.size(); ++v) {
    top[v] = grid.cells[v][1] < 0;
    bottom[v] = !top[v];
  }
  std::vector<float> sum = vosch_internal::Grsd2Histogram(grid, classes, &top);
  const std::vector<float> b = vosch_internal::Grsd2Histogram(grid, classes, &bottom);
  for (size_t i = 0; i < sum.size(); ++i) sum[i] += b[i];
  EXPECT_EQ(sum, vosch_internal::Grsd2Histogram(grid, classes));
  EXPECT_EQ(vosch_internal::Grsd2Histogram(grid, classes), CreateGrsd2()->Compute(o).histograms[0]);
}

// The grid turned a quarter about `axis`, `turns` times: (x, y, z) -> (-y, x, z) about z etc.
VoxelGrid Turned(const VoxelGrid& grid, int axis, int turns) {
  std::vector<Cell> cells = grid.cells;
  for (Cell& c : cells) {
    for (int t = 0; t < turns; ++t) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const int32_t u = c[a];
      c[a] = -c[b];
      c[b] = u;
    }
  }
  return vosch_internal::FromCells(cells, grid.colours);
}

TEST(RotationInvariance, Form117IsInvariantUnderQuarterTurnsForOneColour) {
  for (uint64_t seed : {4u, 5u}) {
    const VoxelGrid grid = RandomGrid(seed, true);
    const Eigen::Vector3d t = Eigen::Vector3d::Constant(127.5);
    const std::vector<float> h = vosch_internal::C3HlacHistogram(grid, t, 117);
    const std::vector<float> f = vosch_internal::C3HlacHistogram(grid, t, 981);
    for (int axis = 0; axis < 3; ++axis) {
      for (int turns = 1; turns <= 3; ++turns) {
        const VoxelGrid turned = Turned(grid, axis, turns);
        ExpectNear(vosch_internal::C3HlacHistogram(turned, t, 117), h, 1e-5, "117");
        // The 981 form keeps the displacements apart: a quarter turn moves mass between them.
        EXPECT_GT(RelativeL1(vosch_internal::C3HlacHistogram(turned, t, 981), f), 0.001)
            << axis << " " << turns;
      }
    }
  }
}

TEST(RotationInvariance, Form117ForManyColoursIsInvariantUpToTransposedNeighbourBlocks) {
  // A turn maps some a_i onto -a_j, which transposes that displacement's c(x) c(x + a)^T: the
  // first-order and self parts and the symmetric part of the neighbour sums are invariant,
  // the neighbour sums themselves only where the products are symmetric.
  const VoxelGrid grid = RandomGrid(6, false);
  const Eigen::Vector3d t = Eigen::Vector3d::Constant(127.5);
  const std::vector<float> h = vosch_internal::C3HlacHistogram(grid, t, 117);
  const auto symmetric = [](const std::vector<float>& x, int offset) {
    std::vector<float> s(36);
    for (int k = 0; k < 6; ++k) {
      for (int l = 0; l < 6; ++l) s[6 * k + l] = x[offset + 6 * k + l] + x[offset + 6 * l + k];
    }
    return s;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<float> r = vosch_internal::C3HlacHistogram(Turned(grid, axis, 1), t, 117);
    for (int i : {0, 1, 2, 3, 4, 5, 42, 50, 62, 63, 68, 105, 116}) EXPECT_NEAR(r[i], h[i], 1e-4);
    ExpectNear(symmetric(r, 6), symmetric(h, 6), 1e-5, "real neighbours, symmetric part");
    ExpectNear(symmetric(r, 69), symmetric(h, 69), 1e-5, "binary neighbours, symmetric part");
  }
}

TEST(RotationInvariance, OnARenderedViewVoschKeepsAndConvoschChanges) {
  const Observation o = RenderObservation("cone_yellow", kView);
  const auto vosch = CreateVosch();
  const auto convosch = CreateConvosch();
  const std::vector<float> v = vosch->Compute(o).histograms[0];
  const std::vector<float> c = convosch->Compute(o).histograms[0];
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    w[axis] = M_PI / 2;
    const Pose turn(Eigen::AngleAxisd(M_PI / 2, w.normalized()).toRotationMatrix(),
                    Eigen::Vector3d(0.1, -0.2, 0.3));
    const Observation turned = Transformed(o, turn);
    const double dv = RelativeL1(vosch->Compute(turned).histograms[0], v);
    const double dc = RelativeL1(convosch->Compute(turned).histograms[0], c);
    std::printf("[ rotation ] axis %d: vosch relative L1 %.4f, convosch %.4f\n", axis, dv, dc);
    // Not 0: the turned points round differently, so a few points change cells and a few
    // voxels' RSD classes flip.
    EXPECT_LT(dv, 0.03);
    EXPECT_GT(dc, 3 * dv);
  }
}

// Each part of a one-colour C3-HLAC histogram divided by its sum: the same for every shape
// (a part is a count times a function of the colour).
std::vector<float> PartNormalised(const std::vector<float>& h) {
  std::vector<float> out = h;
  const int bounds[] = {0, 6, 42, 63, 69, 105, 117};
  for (int p = 0; p + 1 < 7; ++p) {
    double sum = 0;
    for (int i = bounds[p]; i < bounds[p + 1]; ++i) sum += h[i];
    for (int i = bounds[p]; i < bounds[p + 1]; ++i) out[i] = sum > 0 ? h[i] / sum : 0;
  }
  return out;
}

TEST(PaperFigure3, DieAndCubeOfOneColourShareC3HlacButNotGrsd2) {
  const Observation die = RenderObservation("die_orange", kView);
  const Observation cube = RenderObservation("cube_orange", kView);
  const std::vector<float> c3_die = CreateC3Hlac()->Compute(die).histograms[0];
  const std::vector<float> c3_cube = CreateC3Hlac()->Compute(cube).histograms[0];
  // Up to the voxel and neighbour-pair counts the same: with one colour, shape enters C3-HLAC
  // only through how many voxels and pairs there are. (Not bit-identical on renders: the
  // rasteriser's edge pixels blend colours slightly differently on the two silhouettes.)
  const double c3 = RelativeL1(PartNormalised(c3_die), PartNormalised(c3_cube));
  const double grsd2 = RelativeL1(CreateGrsd2()->Compute(die).histograms[0],
                                  CreateGrsd2()->Compute(cube).histograms[0]);
  std::printf(
      "[ fig. 3   ] die vs cube: C3-HLAC (per part normalised) relative L1 %.4f, GRSD2 %.3f\n", c3,
      grsd2);
  EXPECT_LT(c3, 0.01);
  EXPECT_GT(grsd2, 5 * c3);
}

TEST(PaperFigure3, TwoColoursOfOneShapeShareGrsd2ButNotC3Hlac) {
  const Observation red = RenderObservation("die_red", kView);
  const Observation blue = RenderObservation("die_blue", kView);
  EXPECT_EQ(CreateGrsd2()->Compute(red).histograms, CreateGrsd2()->Compute(blue).histograms);
  const double c3 = RelativeL1(CreateC3Hlac()->Compute(red).histograms[0],
                               CreateC3Hlac()->Compute(blue).histograms[0]);
  std::printf("[ fig. 3   ] red vs blue die: C3-HLAC relative L1 %.3f\n", c3);
  EXPECT_GT(c3, 0.3);
}

TEST(Grsd2VsPcl, ClassRulesAreGrsdEstimationsSimpleType) {
  using Pcl = pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21>;
  // Half steps: no value sits on a threshold, where float and double literals differ.
  for (double r_min = 0.00125; r_min < 0.25; r_min += 0.0025) {
    for (double r_max = r_min; r_max < 0.3; r_max += 0.0025) {
      EXPECT_EQ(vosch_internal::ClassifyRadii(static_cast<float>(r_min), static_cast<float>(r_max)),
                Pcl::getSimpleType(static_cast<float>(r_min), static_cast<float>(r_max)))
          << r_min << " " << r_max;
    }
  }
}

// PCL's 21 bins from ours: T(i, j) + T(j, i), i.e. 2x between surface classes, 1x against
// empty, 0 for (empty, empty).
std::vector<float> AsPclGrsd(const std::vector<float>& ours) {
  std::vector<float> pcl(21, 0.0f);
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) {
      if (i == 5) continue;
      pcl[Bin(i, j)] = (j == 5 ? 1.0f : 2.0f) * ours[Bin(i, j)];
    }
  }
  return pcl;
}

// Points filling cells [0, nx) x [0, ny) x [0, nz) of a 1 cm grid, 3 per axis and cell,
// symmetric about the centre, normal +z: every voxel is a plane.
Observation Block(int nx, int ny, int nz) {
  Observation o;
  o.id = "block";
  const int n[3] = {nx, ny, nz};
  std::vector<float> coords[3];
  for (int a = 0; a < 3; ++a) {
    for (int cell = 0; cell < n[a]; ++cell) {
      for (double u : {0.25, 0.5, 0.75})
        coords[a].push_back(static_cast<float>((cell + u - n[a] / 2.0) * 0.01));
    }
  }
  for (float x : coords[0]) {
    for (float y : coords[1]) {
      for (float z : coords[2]) {
        o.points.xyz.emplace_back(x, y, 1.0f + z);
        o.points.normals.emplace_back(0, 0, 1);
        o.points.rgb.push_back({100, 100, 100});
      }
    }
  }
  return o;
}

TEST(Grsd2VsPcl, PclsGrsdIsOursWithTheTransposeAdded) {
  // Exactly on layouts where RSD's reference point cannot matter (all normals equal): PCL's
  // GRSDEstimation at a 1 cm radius voxelises and searches as GRSD2 does.
  Grsd2Options given_normals;
  given_normals.normal_radius = 0;
  const auto grsd2 = CreateGrsd2(given_normals);
  for (const Observation& block : {Block(3, 3, 1), Block(5, 3, 1), Block(3, 3, 3)}) {
    const std::vector<float> ours = grsd2->Compute(block).histograms.at(0);
    const Eigen::Vector3d origin =
        descriptors_internal::Centroid(block.points) - Eigen::Vector3d::Constant(0.005);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    for (size_t i = 0; i < block.points.size(); ++i) {
      const Eigen::Vector3f p = (block.points.xyz[i].cast<double>() - origin).cast<float>();
      cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      normals->push_back(pcl::Normal(0, 0, 1));
    }
    pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21> pcl_grsd;
    pcl_grsd.setInputCloud(cloud);
    pcl_grsd.setInputNormals(normals);
    pcl_grsd.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    pcl_grsd.setRadiusSearch(0.01);
    pcl::PointCloud<pcl::GRSDSignature21> out;
    pcl_grsd.compute(out);
    EXPECT_EQ(AsPclGrsd(ours),
              std::vector<float>(std::begin(out[0].histogram), std::end(out[0].histogram)));
  }
}

TEST(Grsd2VsPcl, OnViewsOurGrsdWrapperAt1cmIsAlmostTheSame) {
  // Our "grsd" (PCL's steps, sorted search) at radius 1 cm with the observation's normals:
  // the same voxels and classes up to float rounding of the voxel centroids.
  Grsd2Options given_normals;
  given_normals.normal_radius = 0;
  GrsdOptions grsd_options;
  grsd_options.radius = 0.01;
  const auto grsd2 = CreateGrsd2(given_normals);
  const auto grsd = CreateGrsd(grsd_options);
  for (const char* id : {"cube_red", "sphere_red", "torus_red", "die_red"}) {
    const Observation o = RenderObservation(id, kView);
    const double d =
        RelativeL1(AsPclGrsd(grsd2->Compute(o).histograms[0]), grsd->Compute(o).histograms[0]);
    std::printf("[ grsd2    ] %s: relative L1 to grsd at 1 cm %.4f\n", id, d);
    EXPECT_LT(d, 0.01) << id;
  }
}

// GRSD2's classes the way PCL computes them (the implementation before the grid search):
// NormalEstimation over `normal_radius` with a kd-tree, then RSDEstimation at the voxel
// centroids with a sorted kd-tree.
std::vector<int8_t> PclClasses(const VoxelGrid& grid, const std::vector<Eigen::Vector3f>& fallback,
                               const Eigen::Vector3f& viewpoint, double normal_radius) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& p : grid.xyz) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  cloud->is_dense = true;
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
  estimation.setRadiusSearch(normal_radius);
  const Eigen::Vector3f vp = viewpoint - grid.origin.cast<float>();
  estimation.setViewPoint(vp.x(), vp.y(), vp.z());
  estimation.compute(*normals);
  for (size_t k = 0; k < normals->size(); ++k) {
    pcl::Normal& n = (*normals)[k];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z))
      n = pcl::Normal(fallback[k].x(), fallback[k].y(), fallback[k].z());
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& c : grid.centroids)
    centroids->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
  pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
  rsd.setInputCloud(centroids);
  rsd.setSearchSurface(cloud);
  rsd.setInputNormals(normals);
  rsd.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(true)));
  rsd.setRadiusSearch(descriptors_internal::SafeRsdRadius(0.01));
  rsd.setNrSubdivisions(5);
  rsd.setPlaneRadius(0.2);
  pcl::PointCloud<pcl::PrincipalRadiiRSD> radii;
  rsd.compute(radii);
  std::vector<int8_t> classes;
  for (const auto& r : radii) classes.push_back(vosch_internal::ClassifyRadii(r.r_min, r.r_max));
  return classes;
}

TEST(Grsd2VsPcl, GridSearchGivesPclsNormalAndRsdClasses) {
  // The grid search replaced PCL's kd-trees for speed; the classes must stay PCL's up to float
  // rounding of the covariances (double here, float in PCL): at most a rare voxel whose
  // radius sits on a class threshold may differ. Rendered views, clean and with 3 mm noise.
  Rng rng(11);
  for (const char* id : {"cube_red", "sphere_red", "torus_red", "die_red", "cylinder_red"}) {
    for (double sigma : {0.0, 0.003}) {
      Observation o = RenderObservation(id, kView);
      for (Eigen::Vector3f& p : o.points.xyz) {
        for (int a = 0; a < 3; ++a) {
          // Uniform with the standard deviation sigma: enough to scatter the normals.
          const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5;
          p[a] += static_cast<float>(u * sigma * std::sqrt(12.0));
        }
      }
      const VoxelGrid grid = vosch_internal::BuildVoxelGrid(o.points, 0.01);
      std::vector<Eigen::Vector3f> fallback;
      for (uint32_t i : grid.order) fallback.push_back(o.points.normals[i]);
      const std::vector<int8_t> ours =
          vosch_internal::ClassifySurfaces(grid, fallback, o.points.viewpoint, 0.02, 5, 0.2);
      const std::vector<int8_t> pcl = PclClasses(grid, fallback, o.points.viewpoint, 0.02);
      ASSERT_EQ(ours.size(), pcl.size());
      size_t differ = 0;
      for (size_t v = 0; v < ours.size(); ++v) differ += ours[v] != pcl[v];
      std::printf("[ grsd2    ] %s sigma %.3f: %zu of %zu classes differ from PCL's\n", id, sigma,
                  differ, ours.size());
      EXPECT_LE(differ * 200, ours.size()) << id << " " << sigma;  // <= 0.5 %
    }
  }
}

TEST(Otsu, SplitsABimodalSetBetweenItsModes) {
  // Two clouds, one voxel per point: dark voxels around (40, 60, 200), bright ones around
  // (210, 190, 30), each channel spread by +-10.
  PointSet dark, bright;
  Rng rng(7);
  for (int i = 0; i < 300; ++i) {
    const float x = 0.02f * (i % 20), y = 0.02f * (i / 20);
    const auto jitter = [&] { return static_cast<int>((rng() >> 40) % 21) - 10; };
    dark.xyz.emplace_back(x, y, 0.0f);
    dark.rgb.push_back({static_cast<uint8_t>(40 + jitter()), static_cast<uint8_t>(60 + jitter()),
                        static_cast<uint8_t>(200 + jitter())});
    bright.xyz.emplace_back(x, y, 1.0f);
    bright.rgb.push_back({static_cast<uint8_t>(210 + jitter()),
                          static_cast<uint8_t>(190 + jitter()),
                          static_cast<uint8_t>(30 + jitter())});
  }
  const std::array<double, 3> t = OtsuThresholds({&dark, &bright});
  // The modes' inner edges: r 50 | 200, g 70 | 180, b 40 | 190; the middle of the gap.
  EXPECT_DOUBLE_EQ(t[0], 125.0);
  EXPECT_DOUBLE_EQ(t[1], 125.0);
  EXPECT_DOUBLE_EQ(t[2], 115.0);
  // One colour: no split, the default.
  PointSet grey;
  grey.xyz = dark.xyz;
  grey.rgb.assign(dark.size(), {90, 90, 90});
  EXPECT_EQ(OtsuThresholds({&grey}), (std::array<double, 3>{127.5, 127.5, 127.5}));
  EXPECT_EQ(OtsuThresholds({}), (std::array<double, 3>{127.5, 127.5, 127.5}));
}

TEST(Vosch, NeedsColours) {
  Observation o = Block(3, 3, 1);
  o.points.rgb.clear();
  EXPECT_THROW(CreateVosch()->Compute(o), DescriptorError);
  EXPECT_THROW(CreateC3Hlac()->Compute(o), DescriptorError);
  EXPECT_NO_THROW(CreateGrsd2()->Compute(o));
}

}  // namespace
}  // namespace evalrun::descriptors_testing
