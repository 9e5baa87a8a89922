// RenderScene: several objects in one view, the mask marking the target only.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "dataset/primitives.h"
#include "geometry/view_sampling.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr double kDeg = M_PI / 180.0;

Pose Translation(double x, double y, double z) {
  return Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z));
}

// A 1 m x 1 m table top 2 cm thick whose top face is the z = 0 plane of its model frame.
ObjectModel MakeTableTop() {
  ObjectModel table;
  table.id = "table";
  table.mesh = MakeBox(Eigen::Vector3d(1.0, 1.0, 0.02));
  for (Eigen::Vector3f& p : table.mesh.positions) p.z() -= 0.01f;
  table.mesh.base_color = {120, 90, 60};
  return table;
}

size_t Index(const RenderedView& view, int x, int y) {
  return static_cast<size_t>(y) * view.width() + x;
}

// The rectangle is the tight box around every pixel with depth; pixels without depth are zero
// and outside the mask.
void ExpectRectangleHoldsEveryDepthPixel(const RenderedView& view) {
  int x0 = view.width(), x1 = 0, y0 = view.height(), y1 = 0;
  size_t bad = 0;
  for (int y = 0; y < view.height(); ++y) {
    for (int x = 0; x < view.width(); ++x) {
      const size_t i = Index(view, x, y);
      if (view.depth[i] > 0) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y + 1);
      } else {
        bad += view.mask[i] != 0 || view.rgb[3 * i] != 0 || view.rgb[3 * i + 1] != 0 ||
               view.rgb[3 * i + 2] != 0;
      }
    }
  }
  EXPECT_EQ(bad, 0u);
  ASSERT_LT(x0, x1);
  EXPECT_EQ(view.x_begin, x0);
  EXPECT_EQ(view.x_end, x1);
  EXPECT_EQ(view.y_begin, y0);
  EXPECT_EQ(view.y_end, y1);
}

TEST(RenderScene, TargetMaskIsItsAloneMaskMinusOccludedPixels) {
  const ObjectModel sphere = testing::MakeSphere(0.05, 96, 48, {200, 40, 30});
  const ObjectModel cube = testing::MakeCube(0.04, {30, 160, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Pose cam_from_sphere = CamFromModelForView({30 * kDeg, 20 * kDeg, 0.7, 0});
  // The cube in front of the sphere's right half, 15 cm closer to the camera.
  const Pose cam_from_cube =
      Translation(0.03, 0.01, 0.55) *
      Pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized())),
           Eigen::Vector3d::Zero());

  RenderedView sphere_alone, cube_alone, scene;
  renderer->Render(sphere, cam_from_sphere, Lighting{}, &sphere_alone);
  renderer->Render(cube, cam_from_cube, Lighting{}, &cube_alone);
  std::vector<uint8_t> ids;
  const std::vector<SceneObject> objects = {{&sphere, cam_from_sphere}, {&cube, cam_from_cube}};
  renderer->RenderScene(objects, 0, Lighting{}, &scene, &ids);

  EXPECT_EQ(scene.object_id, sphere.id);
  EXPECT_TRUE(scene.cam_from_model.translation.isApprox(cam_from_sphere.translation));
  ASSERT_EQ(ids.size(), scene.depth.size());
  size_t mask_errors = 0, depth_errors = 0, rgb_errors = 0, hidden = 0, visible = 0;
  for (size_t i = 0; i < scene.depth.size(); ++i) {
    const float ds = sphere_alone.depth[i], dc = cube_alone.depth[i];
    const bool sphere_here = sphere_alone.mask[i] != 0, cube_here = cube_alone.mask[i] != 0;
    const bool sphere_visible = sphere_here && !(cube_here && dc < ds);
    hidden += sphere_here && !sphere_visible;
    visible += sphere_visible;
    mask_errors += (scene.mask[i] != 0) != sphere_visible;
    const float expected_depth = sphere_visible ? ds : (cube_here ? dc : 0.0f);
    depth_errors += scene.depth[i] != expected_depth;
    const uint8_t expected_id = sphere_visible ? 1 : (cube_here ? 2 : 0);
    mask_errors += ids[i] != expected_id;
    if (sphere_visible) {
      for (int c = 0; c < 3; ++c) rgb_errors += scene.rgb[3 * i + c] != sphere_alone.rgb[3 * i + c];
    }
  }
  EXPECT_GT(hidden, 500u);  // the occluder really hides part of the sphere
  EXPECT_GT(visible, 2000u);
  EXPECT_EQ(mask_errors, 0u);
  EXPECT_EQ(depth_errors, 0u);
  EXPECT_EQ(rgb_errors, 0u);
  ExpectRectangleHoldsEveryDepthPixel(scene);

  // The other object as target: its mask is its whole silhouette (nothing hides it).
  RenderedView cube_target;
  renderer->RenderScene(objects, 1, Lighting{}, &cube_target);
  EXPECT_EQ(cube_target.object_id, cube.id);
  size_t cube_errors = 0;
  for (size_t i = 0; i < scene.depth.size(); ++i) {
    cube_errors += (cube_target.mask[i] != 0) != (cube_alone.mask[i] != 0);
    cube_errors += cube_target.depth[i] != scene.depth[i];
  }
  EXPECT_EQ(cube_errors, 0u);
}

TEST(RenderScene, DepthOnTheTableIsTheTablePlane) {
  const ObjectModel table = MakeTableTop();
  const ObjectModel sphere = testing::MakeSphere(0.05, 96, 48, {200, 40, 30});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  // World = table frame, z up; the sphere rests on the table; the camera looks down at 50 deg.
  const Pose cam_from_world =
      CamFromModelForView({20 * kDeg, 50 * kDeg, 0.8, 0}) * Translation(0, 0, -0.05);
  const std::vector<SceneObject> objects = {{&sphere, cam_from_world * Translation(0, 0, 0.05)},
                                            {&table, cam_from_world}};
  RenderedView view;
  std::vector<uint8_t> ids;
  renderer->RenderScene(objects, 0, Lighting{}, &view, &ids);
  ExpectRectangleHoldsEveryDepthPixel(view);

  // The table plane in the camera frame: n . x = n . (cam_from_world * 0).
  const Eigen::Vector3d n = cam_from_world.rotation * Eigen::Vector3d::UnitZ();
  const double offset = n.dot(cam_from_world.translation);
  size_t table_pixels = 0, sphere_pixels = 0;
  double worst = 0;
  for (int y = 0; y < view.height(); ++y) {
    for (int x = 0; x < view.width(); ++x) {
      const size_t i = Index(view, x, y);
      if (ids[i] == 1) {
        ++sphere_pixels;
        EXPECT_EQ(view.mask[i], 255);
      }
      if (ids[i] != 2) continue;
      ++table_pixels;
      EXPECT_EQ(view.mask[i], 0);
      const double z = view.depth[i];
      const Eigen::Vector3d p((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
      worst = std::max(worst, std::abs(n.dot(p) - offset));
    }
  }
  EXPECT_GT(table_pixels, 100000u);
  EXPECT_GT(sphere_pixels, 3000u);
  EXPECT_EQ(sphere_pixels, view.CountMaskPixels());
  EXPECT_LT(worst, 1e-4);  // float depth at up to ~1.5 m
}

// A scene render followed by a single-object render into the same view, and the other way
// round, gives the same buffers as rendering into fresh views (the partial clears are right).
TEST(RenderScene, ReusedViewEqualsFreshView) {
  const ObjectModel table = MakeTableTop();
  const ObjectModel cube = testing::MakeCube(0.06, {30, 160, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Pose cam_from_world = CamFromModelForView({0, 40 * kDeg, 0.9, 0});
  const std::vector<SceneObject> scene = {{&cube, cam_from_world * Translation(0, 0, 0.03)},
                                          {&table, cam_from_world}};
  const Pose lone_pose = Translation(0.1, 0, 0.5);
  RenderedView reused, fresh_scene, fresh_lone;
  renderer->RenderScene(scene, 0, Lighting{}, &fresh_scene);
  renderer->Render(cube, lone_pose, Lighting{}, &fresh_lone);
  for (int round = 0; round < 2; ++round) {
    renderer->RenderScene(scene, 0, Lighting{}, &reused);
    EXPECT_EQ(reused.rgb, fresh_scene.rgb);
    EXPECT_EQ(reused.depth, fresh_scene.depth);
    EXPECT_EQ(reused.mask, fresh_scene.mask);
    renderer->Render(cube, lone_pose, Lighting{}, &reused);
    EXPECT_EQ(reused.rgb, fresh_lone.rgb);
    EXPECT_EQ(reused.depth, fresh_lone.depth);
    EXPECT_EQ(reused.mask, fresh_lone.mask);
  }
}

TEST(RenderScene, OneObjectSceneEqualsRender) {
  const ObjectModel& banana = testing::Banana();
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Pose pose =
      CamFromModelForView({70 * kDeg, 30 * kDeg, 0.6, 0}) *
      Translation(-banana.mesh.Bounds().center().x(), -banana.mesh.Bounds().center().y(),
                  -banana.mesh.Bounds().center().z());
  RenderedView single, scene;
  renderer->Render(banana, pose, Lighting{}, &single);
  renderer->RenderScene({{&banana, pose}}, 0, Lighting{}, &scene);
  EXPECT_EQ(single.rgb, scene.rgb);
  EXPECT_EQ(single.depth, scene.depth);
  EXPECT_EQ(single.mask, scene.mask);
  EXPECT_EQ(single.x_begin, scene.x_begin);
  EXPECT_EQ(single.y_end, scene.y_end);
}

TEST(RenderScene, RejectsBadInput) {
  const ObjectModel cube = testing::MakeCube(0.06, {30, 160, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  const Pose pose = Translation(0, 0, 0.5);
  EXPECT_THROW(renderer->RenderScene({}, 0, Lighting{}, &view), InputError);
  EXPECT_THROW(renderer->RenderScene({{&cube, pose}}, 1, Lighting{}, &view), InputError);
  EXPECT_THROW(renderer->RenderScene({{nullptr, pose}}, 0, Lighting{}, &view), InputError);
  const std::vector<SceneObject> too_many(256, SceneObject{&cube, pose});
  EXPECT_THROW(renderer->RenderScene(too_many, 0, Lighting{}, &view), InputError);
}

}  // namespace
}  // namespace evalrun
