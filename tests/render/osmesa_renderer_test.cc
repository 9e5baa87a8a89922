#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "config/check.h"
#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/error.h"

namespace evalrun {
namespace {

using testing::MakeCube;
using testing::MakeQuad;
using testing::MakeSphere;
using testing::MakeSpherePointCloud;

constexpr double kDeg = M_PI / 180.0;
const Rgb8 kRed{200, 40, 30};

Pose Translation(double x, double y, double z) {
  return Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z));
}

// The pose of a camera on a view sphere around `target` (model frame) instead of the origin.
Pose LookAt(const ViewPoint& view_point, const Eigen::Vector3d& target) {
  return CamFromModelForView(view_point) * Translation(-target.x(), -target.y(), -target.z());
}

Eigen::Vector3d BoundsCentre(const Mesh& mesh) { return mesh.Bounds().center().cast<double>(); }

// The documented shading formula (renderer.h, Lighting) in double precision, 0..255 unclamped
// to the 8-bit range only at the end. p and n in the camera frame.
Eigen::Vector3d ExpectedColor(const Eigen::Vector3d& albedo_255, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& n, const Lighting& lighting,
                              const Pose& cam_from_model) {
  Eigen::Vector3d diffuse = lighting.ambient, specular = Eigen::Vector3d::Zero();
  const Eigen::Vector3d to_eye = -p.normalized();
  for (const Light& light : lighting.lights) {
    const bool model = light.frame == Light::Frame::kModel;
    Eigen::Vector3d l;
    double attenuation = 1.0;
    if (light.type == Light::Type::kDirectional) {
      l = -(model ? cam_from_model.rotation * light.direction : light.direction).normalized();
    } else {
      const Eigen::Vector3d d = (model ? cam_from_model * light.position : light.position) - p;
      l = d.normalized();
      attenuation = 1.0 / d.squaredNorm();
    }
    const Eigen::Vector3d radiance = attenuation * light.intensity * light.color;
    diffuse += radiance * std::max(0.0, n.dot(l));
    const Eigen::Vector3d h = (l + to_eye).normalized();
    specular += radiance * std::pow(std::max(0.0, n.dot(h)), lighting.shininess);
  }
  const Eigen::Vector3d out =
      (albedo_255 / 255.0).cwiseProduct(diffuse) + lighting.specular * specular;
  return 255.0 * out.cwiseMax(0.0).cwiseMin(1.0);
}

Eigen::Vector3d PixelRgb(const RenderedView& view, int x, int y) {
  const size_t i = 3 * (static_cast<size_t>(y) * view.width() + x);
  return Eigen::Vector3d(view.rgb[i], view.rgb[i + 1], view.rgb[i + 2]);
}

float PixelDepth(const RenderedView& view, int x, int y) {
  return view.depth[static_cast<size_t>(y) * view.width() + x];
}

bool IsCovered(const RenderedView& view, int x, int y) {
  return view.mask[static_cast<size_t>(y) * view.width() + x] != 0;
}

// Pixels whose 8 neighbours are all covered: away from silhouettes, where a pixel centre just
// inside the edge is still a clean sample but its colour may mix filtered texels.
bool IsInterior(const RenderedView& view, int x, int y) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= view.width() || yy >= view.height()) return false;
      if (!IsCovered(view, xx, yy)) return false;
    }
  }
  return true;
}

// Checks the view's invariants: the mask is exactly depth > 0, uncovered pixels are all zero,
// depth is within the clip range, and the rectangle is the tight box around the mask.
void ExpectConsistentView(const RenderedView& view, const RenderOptions& options = {}) {
  const int w = view.width(), h = view.height();
  ASSERT_EQ(view.rgb.size(), static_cast<size_t>(3 * w * h));
  ASSERT_EQ(view.depth.size(), static_cast<size_t>(w * h));
  ASSERT_EQ(view.mask.size(), static_cast<size_t>(w * h));
  int x0 = w, x1 = 0, y0 = h, y1 = 0;
  size_t bad = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float d = PixelDepth(view, x, y);
      if (IsCovered(view, x, y)) {
        bad += !(d >= options.near_plane * 0.999 && d <= options.far_plane * 1.001);
        bad += view.mask[static_cast<size_t>(y) * w + x] != 255;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y + 1);
      } else {
        bad += d != 0.0f || PixelRgb(view, x, y) != Eigen::Vector3d::Zero();
      }
    }
  }
  EXPECT_EQ(bad, 0u);
  if (x0 >= x1) {
    EXPECT_EQ(view.x_begin, view.x_end);
    EXPECT_EQ(view.y_begin, view.y_end);
  } else {
    EXPECT_EQ(view.x_begin, x0);
    EXPECT_EQ(view.x_end, x1);
    EXPECT_EQ(view.y_begin, y0);
    EXPECT_EQ(view.y_end, y1);
  }
}

using testing::Banana;

TEST(OsmesaRenderer, SphereSurfaceSilhouetteAndFrontSide) {
  const double r = 0.05, d = 0.6;
  const ObjectModel sphere = MakeSphere(r, 96, 48, kRed);
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  const double disk_radius = k.fx * r / std::sqrt(d * d - r * r);
  const double disk_area = M_PI * disk_radius * disk_radius;
  const std::vector<ViewPoint> view_points = {{0, 0, d, 0},
                                              {40 * kDeg, 20 * kDeg, d, 0},
                                              {130 * kDeg, -35 * kDeg, d, 0.4},
                                              {250 * kDeg, 70 * kDeg, d, 0},
                                              {0, 89 * kDeg, d, 1.0}};
  RenderedView view;
  Cloud cloud;
  for (const ViewPoint& vp : view_points) {
    SCOPED_TRACE(::testing::PrintToString(vp.azimuth) + " " +
                 ::testing::PrintToString(vp.elevation));
    const Pose cam_from_model = CamFromModelForView(vp);
    renderer->Render(sphere, cam_from_model, Lighting{}, &view);
    ExpectConsistentView(view);
    BackProject(view, &cloud);
    ASSERT_GT(cloud.valid_count, 1000u);
    const Eigen::Vector3f centre = cam_from_model.translation.cast<float>();
    double worst = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.IsValid(i)) continue;
      worst = std::max(worst, std::abs(static_cast<double>((cloud.xyz[i] - centre).norm()) - r));
    }
    EXPECT_LT(worst, 0.5e-3);
    const double area = static_cast<double>(view.CountMaskPixels());
    EXPECT_NEAR(area / disk_area, 1.0, 0.02);
    // The near side, not the far one: culling and the winding flip agree.
    EXPECT_NEAR(PixelDepth(view, 319, 239), d - r, 0.5e-3);
  }
}

TEST(OsmesaRenderer, CubeFacesArePlanes) {
  const double side = 0.1, d = 0.6;
  const ObjectModel cube = MakeCube(side, kRed);
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  RenderedView view;
  Cloud cloud;

  // Head-on: only the +x face, a square of f * side / (d - side / 2) pixels.
  Pose cam_from_model = CamFromModelForView({0, 0, d, 0});
  renderer->Render(cube, cam_from_model, Lighting{}, &view);
  ExpectConsistentView(view);
  BackProject(view, &cloud);
  const Pose model_from_cam = cam_from_model.Inverse();
  double worst = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.IsValid(i)) continue;
    const Eigen::Vector3d q = model_from_cam * cloud.xyz[i].cast<double>();
    worst = std::max(worst, std::abs(q.x() - side / 2));
  }
  EXPECT_LT(worst, 0.5e-3);
  const double square = std::pow(k.fx * side / (d - side / 2), 2);
  EXPECT_NEAR(static_cast<double>(view.CountMaskPixels()) / square, 1.0, 0.02);

  // Oblique views: every point on the surface, |q|_inf = side / 2.
  for (const ViewPoint& vp : std::vector<ViewPoint>{{30 * kDeg, 25 * kDeg, d, 0.3},
                                                    {200 * kDeg, -40 * kDeg, d, 0},
                                                    {315 * kDeg, 60 * kDeg, 0.45, 2.0}}) {
    cam_from_model = CamFromModelForView(vp);
    renderer->Render(cube, cam_from_model, Lighting{}, &view);
    ExpectConsistentView(view);
    BackProject(view, &cloud);
    ASSERT_GT(cloud.valid_count, 1000u);
    const Pose inverse = cam_from_model.Inverse();
    worst = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.IsValid(i)) continue;
      const Eigen::Vector3d q = inverse * cloud.xyz[i].cast<double>();
      worst = std::max(worst, std::abs(q.lpNorm<Eigen::Infinity>() - side / 2));
    }
    EXPECT_LT(worst, 0.5e-3);
  }
}

TEST(OsmesaRenderer, PixelCentresAndImageOrientationFollowOpenCv) {
  // A square facing the camera whose edges project to u = 320.25 .. 395.75 and
  // v = 222.75 .. 298.25: with pixel centres at integers it covers columns 321..395 and rows
  // 223..298. Edge fractions .25 and .75 make a half-pixel shift either way change the count.
  const Intrinsics k;
  const double z = 0.7, scale = k.fx / z;  // 750 pixels per metre
  const double side = 75.5 / scale;
  const double u_left = 320.25, v_top = 222.75;
  const double tx = (u_left - k.cx) / scale + side / 2, ty = (v_top - k.cy) / scale + side / 2;
  const ObjectModel quad = MakeQuad(side, kRed);
  auto renderer = CreateOsmesaRenderer(k);
  RenderedView view;
  renderer->Render(quad, Translation(tx, ty, z), Lighting{}, &view);
  ExpectConsistentView(view);
  EXPECT_EQ(view.x_begin, 321);
  EXPECT_EQ(view.x_end, 396);
  EXPECT_EQ(view.y_begin, 223);
  EXPECT_EQ(view.y_end, 299);
  EXPECT_EQ(view.CountMaskPixels(), 75u * 76u);
  EXPECT_NEAR(PixelDepth(view, 350, 250), z, 1e-5);
  EXPECT_EQ(view.object_id, "quad");
  EXPECT_TRUE(view.cam_from_model.translation.isApprox(Eigen::Vector3d(tx, ty, z)));
}

TEST(OsmesaRenderer, LambertColourOfAFaceSeenHeadOn) {
  const double d = 0.6;
  const ObjectModel quad = MakeQuad(0.2, kRed);
  const Pose cam_from_model = Translation(0, 0, d);
  const Eigen::Vector3d albedo(kRed[0], kRed[1], kRed[2]);
  const Eigen::Vector3d normal(0, 0, -1);  // camera frame

  std::vector<Lighting> setups;
  setups.emplace_back();  // default: shows the albedo exactly
  {
    Lighting l;  // white ambient 0.2 + directional 0.5 at 30 degrees off the optical axis
    l.ambient = Eigen::Vector3d::Constant(0.2);
    l.lights = {Light{}};
    l.lights[0].direction = Eigen::Vector3d(std::sin(30 * kDeg), 0, std::cos(30 * kDeg));
    l.lights[0].intensity = 0.5;
    setups.push_back(l);
  }
  {
    Lighting l;  // coloured ambient, a coloured point light and a coloured directional light
    l.ambient = Eigen::Vector3d(0.05, 0.1, 0.15);
    Light point;
    point.type = Light::Type::kPoint;
    point.position = Eigen::Vector3d(0.1, -0.15, 0.05);
    point.color = Eigen::Vector3d(1.0, 0.8, 0.4);
    point.intensity = 0.3;
    Light blue;
    blue.direction = Eigen::Vector3d(-0.3, 0.2, 1.0);
    blue.color = Eigen::Vector3d(0.2, 0.4, 1.0);
    blue.intensity = 0.4;
    l.lights = {point, blue};
    setups.push_back(l);
  }
  {
    Lighting l;  // Blinn-Phong highlight from a headlight
    l.ambient = Eigen::Vector3d::Constant(0.1);
    l.lights = {Light{}};
    l.lights[0].intensity = 0.6;
    l.specular = 0.4;
    l.shininess = 20;
    setups.push_back(l);
  }
  {
    Lighting l;  // no lights: ambient only
    l.ambient = Eigen::Vector3d(0.5, 0.25, 1.0);
    l.lights.clear();
    setups.push_back(l);
  }

  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  RenderedView view;
  for (size_t s = 0; s < setups.size(); ++s) {
    SCOPED_TRACE("lighting set-up " + std::to_string(s));
    renderer->Render(quad, cam_from_model, setups[s], &view);
    size_t checked = 0;
    double worst = 0;
    for (int y = view.y_begin; y < view.y_end; ++y) {
      for (int x = view.x_begin; x < view.x_end; ++x) {
        if (!IsInterior(view, x, y)) continue;
        const double z = PixelDepth(view, x, y);
        const Eigen::Vector3d p((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
        const Eigen::Vector3d expected =
            ExpectedColor(albedo, p, normal, setups[s], cam_from_model);
        worst = std::max(worst, (PixelRgb(view, x, y) - expected).lpNorm<Eigen::Infinity>());
        ++checked;
      }
    }
    EXPECT_GT(checked, 10000u);
    EXPECT_LE(worst, 3.0);
  }
  // The default lighting shows the albedo itself on a face turned to the camera.
  renderer->Render(quad, cam_from_model, Lighting{}, &view);
  EXPECT_LE((PixelRgb(view, 320, 240) - albedo).lpNorm<Eigen::Infinity>(), 1.0);
}

// A cube turned obliquely, per-face vertex colours or flat shading, lights in the model frame:
// every interior pixel matches the formula with its face's normal.
void ExpectCubeShading(const ObjectModel& cube, const Lighting& lighting,
                       const std::vector<Eigen::Vector3d>& face_albedo) {
  const double side = 0.1;
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  RenderedView view;
  for (const ViewPoint& vp :
       std::vector<ViewPoint>{{35 * kDeg, 25 * kDeg, 0.6, 0.2}, {160 * kDeg, -30 * kDeg, 0.5, 0}}) {
    const Pose cam_from_model = CamFromModelForView(vp);
    const Pose model_from_cam = cam_from_model.Inverse();
    renderer->Render(cube, cam_from_model, lighting, &view);
    size_t checked = 0;
    double worst = 0;
    for (int y = view.y_begin; y < view.y_end; ++y) {
      for (int x = view.x_begin; x < view.x_end; ++x) {
        if (!IsInterior(view, x, y)) continue;
        const double z = PixelDepth(view, x, y);
        const Eigen::Vector3d p((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
        const Eigen::Vector3d q = model_from_cam * p;
        // The face: the largest coordinate; skip pixels within 2 mm of a cube edge.
        int axis = 0;
        q.cwiseAbs().maxCoeff(&axis);
        Eigen::Vector3d rest = q.cwiseAbs();
        rest[axis] = 0;
        if (rest.maxCoeff() > side / 2 - 0.002) continue;
        Eigen::Vector3d n_model = Eigen::Vector3d::Zero();
        n_model[axis] = q[axis] > 0 ? 1 : -1;
        const int face = 2 * axis + (q[axis] > 0 ? 0 : 1);  // MakeCube's face order
        const Eigen::Vector3d expected = ExpectedColor(
            face_albedo[face], p, cam_from_model.rotation * n_model, lighting, cam_from_model);
        worst = std::max(worst, (PixelRgb(view, x, y) - expected).lpNorm<Eigen::Infinity>());
        ++checked;
      }
    }
    EXPECT_GT(checked, 3000u);
    EXPECT_LE(worst, 3.0);
  }
}

TEST(OsmesaRenderer, ModelFrameLightsVertexColoursAndFlatShading) {
  Lighting lighting;
  lighting.ambient = Eigen::Vector3d::Constant(0.15);
  Light sun;
  sun.frame = Light::Frame::kModel;
  sun.direction = Eigen::Vector3d(-1, -0.5, -2);
  sun.intensity = 0.6;
  sun.color = Eigen::Vector3d(1.0, 0.9, 0.7);
  Light lamp;
  lamp.frame = Light::Frame::kModel;
  lamp.type = Light::Type::kPoint;
  lamp.position = Eigen::Vector3d(0.3, 0.2, 0.4);
  lamp.intensity = 0.1;
  lighting.lights = {sun, lamp};

  // Vertex colours, one per face.
  ObjectModel coloured = MakeCube(0.1, kRed);
  const std::vector<Rgb8> faces = {{250, 20, 20},  {20, 250, 20},  {20, 20, 250},
                                   {240, 240, 20}, {20, 200, 200}, {128, 64, 200}};
  std::vector<Eigen::Vector3d> albedo;
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int v = 0; v < 4; ++v) coloured.mesh.colors.push_back(faces[f]);
    albedo.emplace_back(faces[f][0], faces[f][1], faces[f][2]);
  }
  {
    SCOPED_TRACE("vertex colours, vertex normals");
    ExpectCubeShading(coloured, lighting, albedo);
  }
  // No normals: the faceted path must give the same faces.
  const ObjectModel flat = MakeCube(0.1, kRed, /*with_normals=*/false);
  {
    SCOPED_TRACE("base colour, faceted normals");
    ExpectCubeShading(flat, lighting,
                      std::vector<Eigen::Vector3d>(6, Eigen::Vector3d(200, 40, 30)));
  }
}

TEST(OsmesaRenderer, TextureRowsAndUvOrigin) {
  // 4x4 texture of 2x2 blocks: top-left red, top-right green, bottom-left blue, bottom-right
  // yellow (rows from the top of the image, as in the files).
  auto texture = std::make_shared<Texture>();
  texture->width = texture->height = 4;
  const Rgb8 colors[2][2] = {{{255, 0, 0}, {0, 255, 0}}, {{0, 0, 255}, {255, 255, 0}}};
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      const Rgb8& c = colors[y / 2][x / 2];
      texture->rgb.insert(texture->rgb.end(), c.begin(), c.end());
    }
  }
  ObjectModel quad = MakeQuad(0.1, kRed);
  quad.mesh.texture = texture;
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(quad, Translation(0, 0, 0.5), Lighting{}, &view);
  // The quad spans 52.5 pixels either side of the centre; sample the quadrant centres.
  const int left = 293, right = 346, top = 213, bottom = 266;
  EXPECT_EQ(PixelRgb(view, left, top), Eigen::Vector3d(255, 0, 0));
  EXPECT_EQ(PixelRgb(view, right, top), Eigen::Vector3d(0, 255, 0));
  EXPECT_EQ(PixelRgb(view, left, bottom), Eigen::Vector3d(0, 0, 255));
  EXPECT_EQ(PixelRgb(view, right, bottom), Eigen::Vector3d(255, 255, 0));
}

// Hue in degrees of an 8-bit colour, or NaN for greys.
double Hue(double r, double g, double b) {
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b}), c = hi - lo;
  if (c <= 0) return std::nan("");
  double h;
  if (hi == r) {
    h = std::fmod((g - b) / c, 6.0);
  } else if (hi == g) {
    h = (b - r) / c + 2;
  } else {
    h = (r - g) / c + 4;
  }
  return 60 * h;
}

struct HueMean {
  double sx = 0, sy = 0;
  size_t n = 0;
  void Add(double r, double g, double b) {
    const double h = Hue(r, g, b);
    if (std::isnan(h)) return;
    sx += std::cos(h * kDeg);
    sy += std::sin(h * kDeg);
    ++n;
  }
  double Degrees() const { return std::atan2(sy, sx) / kDeg; }
};

TEST(OsmesaRenderer, BananaShowsTheHueOfItsTexture) {
  const ObjectModel& banana = Banana();
  const Mesh& mesh = banana.mesh;
  ASSERT_NE(mesh.texture, nullptr);
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  ASSERT_GT(mesh.triangle_count(), 15000u);

  // The texels the UV map covers, found by rasterising the UV triangles on a 1024^2 grid.
  const Texture& tex = *mesh.texture;
  const int grid = 1024;
  std::vector<uint8_t> covered(static_cast<size_t>(grid) * grid, 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Vector2d uv[3];
    for (int k = 0; k < 3; ++k) {
      // Grid row 0 is the top of the image, where OBJ's v = 1.
      const Eigen::Vector2f& q = mesh.uvs[t[k]];
      uv[k] = Eigen::Vector2d(q.x() * grid, (1 - q.y()) * grid);
    }
    const auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& p) {
      return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    };
    const double area = edge(uv[0], uv[1], uv[2]);
    if (area == 0) continue;
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int x1 = std::min(
        grid - 1, static_cast<int>(std::ceil(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
    const int y1 = std::min(
        grid - 1, static_cast<int>(std::ceil(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);
        const double w0 = edge(uv[1], uv[2], p) / area, w1 = edge(uv[2], uv[0], p) / area,
                     w2 = edge(uv[0], uv[1], p) / area;
        if (w0 >= 0 && w1 >= 0 && w2 >= 0) covered[static_cast<size_t>(y) * grid + x] = 1;
      }
    }
  }
  HueMean texture_hue;
  size_t covered_count = 0;
  for (int y = 0; y < grid; ++y) {
    for (int x = 0; x < grid; ++x) {
      if (!covered[static_cast<size_t>(y) * grid + x]) continue;
      ++covered_count;
      const size_t tx = static_cast<size_t>((x + 0.5) * tex.width / grid);
      const size_t ty = static_cast<size_t>((y + 0.5) * tex.height / grid);
      const uint8_t* c = &tex.rgb[3 * (ty * tex.width + tx)];
      texture_hue.Add(c[0], c[1], c[2]);
    }
  }
  ASSERT_GT(covered_count, 10000u);

  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Eigen::Vector3d centre = BoundsCentre(mesh);
  HueMean rendered_hue;
  RenderedView view;
  for (const ViewPoint& vp : FibonacciViews(8, 0.6)) {
    renderer->Render(banana, LookAt(vp, centre), Lighting{}, &view);
    ASSERT_GT(view.CountMaskPixels(), 1000u);
    HueMean one_view;
    for (int y = view.y_begin; y < view.y_end; ++y) {
      for (int x = view.x_begin; x < view.x_end; ++x) {
        if (!IsCovered(view, x, y)) continue;
        const Eigen::Vector3d c = PixelRgb(view, x, y);
        rendered_hue.Add(c.x(), c.y(), c.z());
        one_view.Add(c.x(), c.y(), c.z());
      }
    }
    // Every single view is banana-coloured too, not just the average.
    EXPECT_NEAR(one_view.Degrees(), texture_hue.Degrees(), 10.0);
  }
  EXPECT_NEAR(rendered_hue.Degrees(), texture_hue.Degrees(), 3.0);
  // A yellow banana: the comparison above is not between two undefined hues.
  EXPECT_GT(texture_hue.Degrees(), 30.0);
  EXPECT_LT(texture_hue.Degrees(), 70.0);
}

struct Frame {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
  std::vector<uint8_t> mask;
  int rect[4];
  bool operator==(const Frame& o) const {
    return rgb == o.rgb && depth == o.depth && mask == o.mask && std::equal(rect, rect + 4, o.rect);
  }
};

Frame Capture(const RenderedView& v) {
  return Frame{v.rgb, v.depth, v.mask, {v.x_begin, v.x_end, v.y_begin, v.y_end}};
}

std::vector<Frame> RenderAll(Renderer* renderer, const ObjectModel& object,
                             const std::vector<Pose>& poses, const Lighting& lighting) {
  std::vector<Frame> frames;
  RenderedView view;
  for (const Pose& pose : poses) {
    renderer->Render(object, pose, lighting, &view);
    frames.push_back(Capture(view));
  }
  return frames;
}

TEST(OsmesaRenderer, DeterministicTwiceAndInTwoThreadsAtOnce) {
  const ObjectModel& banana = Banana();
  const Eigen::Vector3d centre = BoundsCentre(banana.mesh);
  std::vector<Pose> poses;
  for (const ViewPoint& vp : FibonacciViews(12, 0.7)) poses.push_back(LookAt(vp, centre));
  Lighting lighting;
  lighting.specular = 0.3;

  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const std::vector<Frame> reference = RenderAll(renderer.get(), banana, poses, lighting);
  EXPECT_TRUE(RenderAll(renderer.get(), banana, poses, lighting) == reference);

  std::vector<std::vector<Frame>> results(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      auto own = CreateOsmesaRenderer(Intrinsics{});
      for (int round = 0; round < 3; ++round) {
        std::vector<Frame> frames = RenderAll(own.get(), banana, poses, lighting);
        if (round == 0 || !(frames == results[t])) results[t] = std::move(frames);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 2; ++t) EXPECT_TRUE(results[t] == reference) << "thread " << t;
  // Not vacuous: the views differ from one another.
  EXPECT_FALSE(reference[0] == reference[1]);
}

TEST(OsmesaRenderer, ReusedViewEqualsFreshView) {
  // One view filled again and again (the fast path clears only the last rectangle) must equal
  // a fresh view every time, whatever the previous content.
  const ObjectModel sphere = MakeSphere(0.05, 64, 32, kRed);
  const ObjectModel cube = MakeCube(0.08, {30, 200, 60});
  const ObjectModel& banana = Banana();
  struct Job {
    const ObjectModel* object;
    Pose pose;
  };
  const std::vector<Job> jobs = {{&sphere, Translation(-0.1, -0.05, 0.5)},
                                 {&cube, Translation(0.15, 0.1, 0.6)},
                                 {&banana, LookAt({1.0, 0.5, 0.35, 0}, BoundsCentre(banana.mesh))},
                                 {&sphere, Translation(5.0, 0, 0.6)},  // off-screen
                                 {&cube, CamFromModelForView({0.3, 0.3, 0.3, 0})},
                                 {&sphere, Translation(0.0, 0.0, -0.6)},  // behind the camera
                                 {&sphere, Translation(0.02, 0.01, 0.8)}};
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  // A second renderer for the fresh views, so `renderer` only ever sees `reused`.
  auto reference = CreateOsmesaRenderer(Intrinsics{});
  RenderedView reused;
  for (size_t i = 0; i < jobs.size(); ++i) {
    SCOPED_TRACE("job " + std::to_string(i));
    renderer->Render(*jobs[i].object, jobs[i].pose, Lighting{}, &reused);
    RenderedView fresh;
    reference->Render(*jobs[i].object, jobs[i].pose, Lighting{}, &fresh);
    EXPECT_TRUE(Capture(reused) == Capture(fresh));
    ExpectConsistentView(reused);
  }
  // Off-screen and behind the camera give an empty view.
  RenderedView empty;
  renderer->Render(sphere, jobs[5].pose, Lighting{}, &empty);
  EXPECT_EQ(empty.CountMaskPixels(), 0u);
  EXPECT_EQ(empty.x_end - empty.x_begin, 0);

  // A view whose buffers were replaced behind the renderer's back is cleared in full.
  renderer->Render(sphere, jobs[0].pose, Lighting{}, &reused);
  reused.depth = std::vector<float>(reused.depth.size(), 1.0f);
  renderer->Render(sphere, jobs[6].pose, Lighting{}, &reused);
  ExpectConsistentView(reused);
}

TEST(OsmesaRenderer, PointCloudSplats) {
  const double r = 0.05, d = 0.6;
  const float splat = 0.0015f;
  const Rgb8 green{40, 180, 90};
  const ObjectModel points = MakeSpherePointCloud(r, 40000, green, splat);
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Intrinsics& k = renderer->intrinsics();
  RenderedView view;
  Cloud cloud;
  for (const ViewPoint& vp : std::vector<ViewPoint>{{0, 0, d, 0}, {1.0, 0.7, d, 0.5}}) {
    const Pose cam_from_model = CamFromModelForView(vp);
    renderer->Render(points, cam_from_model, Lighting{}, &view);
    ExpectConsistentView(view);
    BackProject(view, &cloud);
    const Eigen::Vector3f centre = cam_from_model.translation.cast<float>();
    double worst = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.IsValid(i)) continue;
      worst = std::max(worst, std::abs(static_cast<double>((cloud.xyz[i] - centre).norm()) - r));
    }
    // A splat is a disc facing the camera at its point's depth.
    EXPECT_LT(worst, splat + 0.5e-3);
    // No holes inside the silhouette, which grows by about the splat radius.
    const double inner = k.fx * r / std::sqrt(d * d - r * r) - 2;
    size_t holes = 0;
    for (int y = 0; y < view.height(); ++y) {
      for (int x = 0; x < view.width(); ++x) {
        if (std::hypot(x - k.cx, y - k.cy) < inner && !IsCovered(view, x, y)) ++holes;
      }
    }
    EXPECT_EQ(holes, 0u);
    const double grown = k.fx * (r + splat) / std::sqrt(d * d - (r + splat) * (r + splat));
    EXPECT_NEAR(view.CountMaskPixels() / (M_PI * grown * grown), 1.0, 0.05);
    EXPECT_NEAR(PixelDepth(view, 319, 239), d - r, 1e-3);
    EXPECT_LE((PixelRgb(view, 319, 239) - Eigen::Vector3d(green[0], green[1], green[2]))
                  .lpNorm<Eigen::Infinity>(),
              3.0);
  }
}

TEST(OsmesaRenderer, LargeSplatsAreNotCutByTheScissor) {
  // Three points, 2 cm splats at 0.5 m: discs of 42 pixels across, far outside the box of the
  // points themselves.
  ObjectModel points;
  points.id = "three_points";
  points.mesh.is_point_cloud = true;
  points.mesh.splat_radius = 0.02f;
  points.mesh.positions = {{-0.1f, 0, 0}, {0, 0, 0}, {0.1f, 0.05f, 0}};
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(points, Translation(0, 0, 0.5), Lighting{}, &view);
  ExpectConsistentView(view);
  const double disc = M_PI * std::pow(0.02 * renderer->intrinsics().fx / 0.5, 2);
  EXPECT_NEAR(view.CountMaskPixels() / (3 * disc), 1.0, 0.05);
}

TEST(OsmesaRenderer, BackFacesAreCulledOrLitFromTheirVisibleSide) {
  // The quad turned away from the camera, its edges at u, v = 268.03 and 370.97 (rows
  // 188.03 and 290.97): 102 x 102 pixel centres inside.
  const ObjectModel quad = MakeQuad(0.1, kRed);
  const Pose away(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                  Eigen::Vector3d(0, 0, 0.51));
  RenderedView view;
  CreateOsmesaRenderer(Intrinsics{})->Render(quad, away, Lighting{}, &view);
  EXPECT_EQ(view.CountMaskPixels(), 0u);
  RenderOptions two_sided;
  two_sided.cull_back_faces = false;
  CreateOsmesaRenderer(Intrinsics{}, two_sided)->Render(quad, away, Lighting{}, &view);
  EXPECT_EQ(view.CountMaskPixels(), 102u * 102u);
  EXPECT_LE((PixelRgb(view, 320, 240) - Eigen::Vector3d(kRed[0], kRed[1], kRed[2]))
                .lpNorm<Eigen::Infinity>(),
            1.0);
}

TEST(OsmesaRenderer, ObjectCrossingTheNearPlane) {
  // A 1 m square tilted 60 degrees about x, reaching behind the camera: the projected box is
  // unbounded, so the whole image is drawn, and the near plane clips the square.
  const ObjectModel quad = MakeQuad(1.0, kRed);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(60 * kDeg, Eigen::Vector3d::UnitX()).matrix();
  const Pose cam_from_model(tilt, Eigen::Vector3d(0, 0, 0.3));
  RenderOptions options;
  options.near_plane = 0.1;
  auto renderer = CreateOsmesaRenderer(Intrinsics{}, options);
  RenderedView view;
  renderer->Render(quad, cam_from_model, Lighting{}, &view);
  ExpectConsistentView(view, options);
  ASSERT_GT(view.CountMaskPixels(), 50000u);
  // Every point on the square's plane.
  const Cloud cloud = BackProject(view);
  const Pose inverse = cam_from_model.Inverse();
  double worst = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.IsValid(i)) {
      worst = std::max(worst, std::abs((inverse * cloud.xyz[i].cast<double>()).z()));
    }
  }
  EXPECT_LT(worst, 0.5e-3);
}

TEST(OsmesaRenderer, TwoRenderersInOneThreadTakeTurns) {
  const ObjectModel sphere = MakeSphere(0.05, 64, 32, kRed);
  Intrinsics small;
  small.width = 320;
  small.height = 240;
  small.fx = small.fy = 262.5;
  small.cx = 159.5;
  small.cy = 119.5;
  auto a = CreateOsmesaRenderer(Intrinsics{});
  auto b = CreateOsmesaRenderer(small);
  const Pose pose = Translation(0.03, -0.02, 0.6);
  RenderedView va, vb;
  a->Render(sphere, pose, Lighting{}, &va);
  const Frame first_a = Capture(va);
  b->Render(sphere, pose, Lighting{}, &vb);
  const Frame first_b = Capture(vb);
  EXPECT_EQ(vb.width(), 320);
  // Half the focal length, a quarter of the area.
  EXPECT_NEAR(static_cast<double>(vb.CountMaskPixels()) / va.CountMaskPixels(), 0.25, 0.02);
  for (int i = 0; i < 3; ++i) {
    RenderedView fa, fb;
    a->Render(sphere, pose, Lighting{}, &fa);
    b->Render(sphere, pose, Lighting{}, &fb);
    EXPECT_TRUE(Capture(fa) == first_a);
    EXPECT_TRUE(Capture(fb) == first_b);
  }
}

TEST(OsmesaRenderer, RejectsBadInput) {
  RenderOptions bad;
  bad.near_plane = 0;
  EXPECT_THROW(bad.Check(), OptionError);
  bad.near_plane = 1;
  bad.far_plane = 0.5;
  try {
    bad.Check();
    ADD_FAILURE() << "far < near accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "far");
  }
  EXPECT_NO_THROW(RenderOptions{}.Check());
  EXPECT_THROW(CreateOsmesaRenderer(Intrinsics{}, bad), OptionError);
  Intrinsics zero;
  zero.width = 0;
  EXPECT_THROW(CreateOsmesaRenderer(zero), OptionError);

  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const ObjectModel sphere = MakeSphere(0.05, 64, 32, kRed);
  RenderedView view;
  renderer->Render(sphere, Translation(0, 0, 0.6), Lighting{}, &view);
  const Frame before = Capture(view);

  Lighting too_many;
  too_many.lights.resize(9);
  EXPECT_THROW(renderer->Render(sphere, Translation(0.1, 0, 0.6), too_many, &view), InputError);
  Lighting no_direction;
  no_direction.lights[0].direction = Eigen::Vector3d::Zero();
  EXPECT_THROW(renderer->Render(sphere, Translation(0.1, 0, 0.6), no_direction, &view), InputError);
  // A rejected call leaves the view as it was.
  EXPECT_TRUE(Capture(view) == before);

  ObjectModel broken = sphere;
  broken.mesh.normals.pop_back();
  EXPECT_THROW(renderer->Render(broken, Translation(0, 0, 0.6), Lighting{}, &view), InputError);
  ObjectModel out_of_range = sphere;
  out_of_range.mesh.triangles[0][1] = static_cast<int>(sphere.mesh.vertex_count());
  EXPECT_THROW(renderer->Render(out_of_range, Translation(0, 0, 0.6), Lighting{}, &view),
               InputError);
}

}  // namespace
}  // namespace evalrun
