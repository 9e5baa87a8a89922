#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "dataset/mesh.h"
#include "geometry/pose.h"
#include "render/camera.h"

namespace evalrun {

// A light. Directional lights shine along `direction` (from the light into the scene); point
// lights sit at `position` and fall off with 1/d^2 normalised to 1 at 1 m. Vectors are in the
// camera frame or the model frame, as `frame` says (model-frame lights move with the object).
struct Light {
  enum class Type { kDirectional, kPoint };
  enum class Frame { kCamera, kModel };
  Type type = Type::kDirectional;
  Frame frame = Frame::kCamera;
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  double intensity = 0.7;

  template <class V>
  void VisitFields(V& v) {
    v("type", type, "directional or point light",
      {{"directional", Type::kDirectional}, {"point", Type::kPoint}});
    v("frame", frame, "frame of direction/position: camera (moves with the camera) or model",
      {{"camera", Frame::kCamera}, {"model", Frame::kModel}});
    v("direction", direction, "directional light: the direction it shines along");
    v("position", position, "point light: its position, metres");
    v("color", color, "light colour, linear RGB factors (1,1,1 = white)");
    v("intensity", intensity, "irradiance factor; 1 lights a facing white surface fully");
  }
  void Check() const {
    CheckRange("intensity", intensity, 0, 1e6);
    for (int i = 0; i < 3; ++i) CheckRange("color", color[i], 0, 1e6);
    if (type == Type::kDirectional && !(direction.norm() > 1e-9))
      throw OptionError("direction", "expected a non-zero vector, found [0, 0, 0]");
  }
};

// Shading: out = albedo * (ambient + sum_i intensity_i * color_i * max(0, n . l_i))
//              + specular * sum_i intensity_i * color_i * max(0, n . h_i)^shininess,
// clamped to [0, 1] and written as 8-bit (albedo is the texture or vertex or base colour / 255;
// no gamma: colours are display values, as in the texture files).
// The default is a white ambient 0.3 plus a white headlight 0.7 along the optical axis, so a
// surface facing the camera shows its albedo exactly.
struct Lighting {
  Eigen::Vector3d ambient = Eigen::Vector3d::Constant(0.3);
  std::vector<Light> lights{Light{}};  // at most 8 (the shader is generated per set-up)
  double specular = 0.0;
  double shininess = 32.0;

  template <class V>
  void VisitFields(V& v) {
    v("ambient", ambient, "ambient light, linear RGB factors");
    v("lights", lights, "directional and point lights");
    v("specular", specular, "Blinn-Phong specular weight (0 = pure Lambert)");
    v("shininess", shininess, "Blinn-Phong exponent");
  }
  void Check() const {
    for (int i = 0; i < 3; ++i) CheckRange("ambient", ambient[i], 0, 1e6);
    if (lights.size() > 8)
      throw OptionError("lights",
                        "expected at most 8 lights, found " + std::to_string(lights.size()));
    CheckRange("specular", specular, 0, 1e6);
    CheckRange("shininess", shininess, 1, 1e4);
  }
};

struct RenderOptions {
  double near_plane = 0.05;  // metres
  double far_plane = 20.0;   // metres
  bool cull_back_faces = true;

  template <class V>
  void VisitFields(V& v) {
    v("near", near_plane, "near clipping plane, metres");
    v("far", far_plane, "far clipping plane, metres");
    v("cull_back_faces", cull_back_faces, "skip triangles facing away (closed meshes only)");
  }
  void Check() const;  // throws OptionError (keys near, far) when near <= 0 or far <= near
};

// One rendered view. Buffers are row-major, row 0 at the top, and sized width * height (rgb
// times 3). A pixel the object does not cover has rgb 0, depth 0 and mask 0 (in a scene view,
// see RenderScene, a pixel no object covers has rgb 0 and depth 0, and the mask marks the
// target object only).
struct RenderedView {
  Intrinsics intrinsics;
  std::vector<uint8_t> rgb;
  std::vector<float> depth;   // metric z in the camera frame (not the z-buffer), metres
  std::vector<uint8_t> mask;  // 255 where the object is, 0 elsewhere
  Pose cam_from_model;
  std::string object_id;
  // Pixel rectangle [x_begin, x_end) x [y_begin, y_end) holding every covered pixel
  // (empty when nothing is visible).
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0;

  int width() const { return intrinsics.width; }
  int height() const { return intrinsics.height; }
  size_t CountMaskPixels() const;
};

// One object of a scene: the model (uploaded and cached by address like Render's, so it must
// outlive the renderer) and where it is.
struct SceneObject {
  const ObjectModel* object = nullptr;
  Pose cam_from_model;
};

// Renders objects into views. One renderer per thread: it owns a GL context that is bound to
// the thread that created it and reused across views; objects are uploaded once per renderer
// and found again by their address, so an ObjectModel must outlive the renderer.
class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual const Intrinsics& intrinsics() const = 0;
  // Fills `view` (its buffers are reused when already the right size, to avoid page faults).
  virtual void Render(const ObjectModel& object, const Pose& cam_from_model,
                      const Lighting& lighting, RenderedView* view) = 0;
  // Draws several objects into one view with depth testing (a target on a table, occluders).
  // rgb and depth hold every object; `mask`, `cam_from_model` and `object_id` are those of
  // objects[target]: the mask marks the target's visible pixels only. The covered rectangle
  // holds every pixel with depth, whichever object it shows. Model-frame lights move with the
  // target. `instance_ids`, when given, is resized to width * height and set per pixel to
  // 1 + the index of the object seen there (0 = none). At most 255 objects.
  virtual void RenderScene(const std::vector<SceneObject>& objects, size_t target,
                           const Lighting& lighting, RenderedView* view,
                           std::vector<uint8_t>* instance_ids = nullptr) = 0;
};

// The OSMesa (llvmpipe) back-end. Throws std::runtime_error if no context can be created.
std::unique_ptr<Renderer> CreateOsmesaRenderer(const Intrinsics& intrinsics,
                                               const RenderOptions& options = {});

}  // namespace evalrun
