// OSMesa (llvmpipe) back-end of Renderer: a GL 3.3 core context per renderer drawing into a
// framebuffer object with an RGBA8 colour target, an R32F target carrying metric camera-frame z
// and a depth buffer. Only the projected bounding box of the object is cleared, drawn and read
// back, straight into the caller's full-size buffers. Scene renders draw several objects and
// tell them apart by an instance id written to the colour target's alpha channel.

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "render/renderer.h"
#include "render/vertex_order.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr int kMaxLights = 8;

// Textures are box-filtered down to this size before upload. Mip-mapping makes the per-view
// cost independent of the size (the banana's instruction count and cache misses are the same
// for 4096^2, 1024^2 and 512^2), but a full 4096^2 map costs every renderer 85 MB of texture
// memory and makes its first banana render take 0.2-0.6 s instead of 0.12-0.16 s (upload and
// mip-mapping). 1024^2 still has more texels than an object at working distance covers pixels,
// and the box filter keeps the mean colour.
constexpr int kMaxTextureSize = 1024;

// llvmpipe reads LP_NUM_THREADS once, when OSMesa creates its screen for the first context,
// and gives every context that many rasterizer threads of its own. Default 0: rasterize in the
// calling thread. evalrun runs one renderer per worker thread, and extra rasterizer threads
// only compete with the other workers. Measured with render_bench (banana, 640x480, median per
// view and thread, 2-core VM): one renderer LP_NUM_THREADS=0 1.22-1.30 ms, =1 1.25-1.40 ms,
// =2 1.32-1.37 ms (with =1 or =2 the hand-off eats what the second core gains); two renderers
// in two threads =0 1.34-1.48 ms, =1 2.2-2.8 ms, =2 2.1-3.0 ms. A value the user set wins.
// setenv is not thread-safe against concurrent getenv; this runs once, before Mesa reads it.
void ConfigureProcessOnce() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
}

// Shader variants, compiled on first use: a switch on a uniform would keep the discard of the
// splat shader (which disables early depth testing in llvmpipe) and unused texture fetches in
// every triangle shader.
enum VariantBits : int {
  kPoints = 1,
  kNormals = 2,
  kTexture = 4,
  kColors = 8,
};

constexpr const char* kVertexShader = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_color;
uniform mat4 u_clip_from_model;
uniform mat4 u_cam_from_model;
uniform float u_splat_scale;
#ifdef HAS_NORMALS
out vec3 v_normal;
#endif
#ifdef HAS_TEXTURE
out vec2 v_uv;
#endif
#ifdef HAS_COLORS
out vec3 v_color;
#endif
void main() {
  vec4 position = vec4(a_position, 1.0);
  gl_Position = u_clip_from_model * position;
#ifdef HAS_NORMALS
  v_normal = mat3(u_cam_from_model) * a_normal;
#endif
#ifdef HAS_TEXTURE
  // OBJ puts v = 0 at the bottom of the image; the texture's row 0 (t = 0) is its top.
  v_uv = vec2(a_uv.x, 1.0 - a_uv.y);
#endif
#ifdef HAS_COLORS
  v_color = a_color;
#endif
#ifdef POINTS
  gl_PointSize = max(1.0, u_splat_scale / gl_Position.w);
#endif
}
)";

// Fragment shaders are generated per lighting signature (the sequence of light types, and
// whether there is a specular term) with the light loop unrolled: llvmpipe predicates rather
// than branches, so a loop over a uniform light count with a uniform `if (specular)` cost every
// fragment the loop overhead and a pow(); unrolled, a banana view with the default lighting
// takes 13.7 M instead of 19.3 M instructions. Light vectors and colours stay uniforms.
//
// The camera-frame position comes from the window position and 1/w rather than from an
// interpolated varying: with this projection w is camera z, so z = 1 / gl_FragCoord.w is the
// exact metric depth, and a varying would add to llvmpipe's per-triangle set-up.
std::string FragmentShader(int variant, const std::string& light_types, bool specular,
                           bool two_sided) {
  const bool points = variant & kPoints, normals = variant & kNormals;
  const bool faceted = !normals && !points;
  const bool point_lights = light_types.find('p') != std::string::npos;
  const bool need_to_eye = specular || faceted || points;
  const bool need_position = point_lights || need_to_eye;
  std::string s = R"(
uniform vec4 u_window_to_ray;  // (1/fx, 1/fy, -(cx + 0.5)/fx, -(cy + 0.5)/fy)
#ifdef HAS_NORMALS
in vec3 v_normal;
#endif
#ifdef HAS_TEXTURE
in vec2 v_uv;
uniform sampler2D u_texture;
#endif
#ifdef HAS_COLORS
in vec3 v_color;
#endif
uniform vec3 u_base_color;
uniform vec3 u_ambient;
uniform vec4 u_light_vector[8];  // towards a directional light (unit), or a point light's position
uniform vec3 u_light_color[8];   // colour * intensity
uniform float u_specular;
uniform float u_shininess;
uniform float u_instance;  // (1 + object index) / 255 in scene renders, read back as alpha
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
void main() {
#ifdef POINTS
  vec2 offset = gl_PointCoord - vec2(0.5);
  if (dot(offset, offset) > 0.25) discard;  // round splats
#endif
  float z = 1.0 / gl_FragCoord.w;
)";
  if (need_position) {
    s += "  vec3 position = vec3((gl_FragCoord.xy * u_window_to_ray.xy + u_window_to_ray.zw) * z, "
         "z);\n";
  }
  if (need_to_eye) s += "  vec3 to_eye = normalize(-position);\n";
  if (normals) {
    s += "  vec3 n = normalize(v_normal);\n";
    if (points) {
      // A splat of the far side that shows through a sparse cloud: lit like its near side
      // rather than black.
      s += "  if (dot(n, to_eye) < 0.0) n = -n;\n";
    } else if (two_sided) {
      // The inside of an open mesh, when back faces are drawn.
      s += "  if (!gl_FrontFacing) n = -n;\n";
    }
  } else if (points) {
    s += "  vec3 n = to_eye;  // a splat without a normal faces the camera\n";
  } else {
    // Faceted: the plane of the triangle, turned towards the camera.
    s += "  vec3 n = normalize(cross(dFdx(position), dFdy(position)));\n"
         "  if (dot(n, to_eye) < 0.0) n = -n;\n";
  }
  s += R"(#if defined(HAS_TEXTURE)
  vec3 albedo = texture(u_texture, v_uv).rgb;
#elif defined(HAS_COLORS)
  vec3 albedo = v_color;
#else
  vec3 albedo = u_base_color;
#endif
  vec3 diffuse = u_ambient;
)";
  if (specular) s += "  vec3 specular = vec3(0.0);\n";
  for (size_t i = 0; i < light_types.size(); ++i) {
    const std::string k = std::to_string(i);
    s += "  {\n";
    if (light_types[i] == 'd') {
      s += "    vec3 l = u_light_vector[" + k +
           "].xyz;\n"
           "    vec3 radiance = u_light_color[" +
           k + "];\n";
    } else {
      s += "    vec3 d = u_light_vector[" + k +
           "].xyz - position;\n"
           "    float inv_d = inversesqrt(dot(d, d));\n"
           "    vec3 l = d * inv_d;\n"
           "    vec3 radiance = u_light_color[" +
           k + "] * (inv_d * inv_d);  // 1 at 1 m\n";
    }
    s += "    diffuse += radiance * max(dot(n, l), 0.0);\n";
    if (specular) {
      s += "    specular += radiance * pow(max(dot(n, normalize(l + to_eye)), 0.0), "
           "u_shininess);\n";
    }
    s += "  }\n";
  }
  s += specular ? "  vec3 color = albedo * diffuse + u_specular * specular;\n"
                : "  vec3 color = albedo * diffuse;\n";
  s += "  o_color = vec4(clamp(color, 0.0, 1.0), u_instance);\n"
       "  o_depth = z;\n"
       "}\n";
  return s;
}

// The interleaved vertex layout of every uploaded mesh.
struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
  uint8_t color[4];
};
static_assert(sizeof(Vertex) == 36, "packed vertex layout");

struct Rect {
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0;
  bool empty() const { return x_begin >= x_end || y_begin >= y_end; }
};

// The lights of one view in the camera frame, as the fragment shader takes them.
struct LightUniforms {
  std::string types;  // 'd' directional or 'p' point, one per light
  bool specular = false;
  std::array<float, 4 * kMaxLights> vectors{};  // towards the light (w = 0) or position (w = 1)
  std::array<float, 3 * kMaxLights> colors{};   // colour * intensity
};

LightUniforms CameraFrameLights(const Lighting& lighting, const Pose& cam_from_model) {
  if (lighting.lights.size() > static_cast<size_t>(kMaxLights)) {
    throw InputError(fmt::format("lighting: lights: expected at most {} lights, found {}",
                                 kMaxLights, lighting.lights.size()));
  }
  if (!(lighting.specular >= 0) || (lighting.specular > 0 && !(lighting.shininess > 0))) {
    throw InputError(fmt::format(
        "lighting: expected specular >= 0 and, with specular, shininess > 0, found {} and {}",
        lighting.specular, lighting.shininess));
  }
  LightUniforms out;
  out.specular = lighting.specular > 0;
  for (size_t i = 0; i < lighting.lights.size(); ++i) {
    const Light& light = lighting.lights[i];
    const bool in_model = light.frame == Light::Frame::kModel;
    Eigen::Vector4d vector;
    out.types += light.type == Light::Type::kDirectional ? 'd' : 'p';
    if (light.type == Light::Type::kDirectional) {
      const double norm = light.direction.norm();
      if (!(norm > 0) || !std::isfinite(norm)) {
        throw InputError(
            fmt::format("lighting: lights[{}].direction: expected a non-zero vector", i));
      }
      Eigen::Vector3d towards_light = -light.direction / norm;
      if (in_model) towards_light = cam_from_model.rotation * towards_light;
      vector << towards_light, 0.0;
    } else {
      vector << (in_model ? cam_from_model * light.position : light.position), 1.0;
    }
    const Eigen::Vector3d radiance = light.intensity * light.color;
    for (int k = 0; k < 4; ++k) out.vectors[4 * i + k] = static_cast<float>(vector[k]);
    for (int k = 0; k < 3; ++k) out.colors[3 * i + k] = static_cast<float>(radiance[k]);
  }
  return out;
}

struct Program {
  GLuint id = 0;
  GLint clip_from_model = -1, cam_from_model = -1, window_to_ray = -1, splat_scale = -1,
        base_color = -1, ambient = -1, light_vector = -1, light_color = -1, specular = -1,
        shininess = -1, texture = -1, instance = -1;
};

// An ObjectModel as uploaded to this context.
struct GpuObject {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei element_count = 0;  // indices, or points for a point cloud
  int variant = 0;
  GLuint texture = 0;
  Eigen::Vector3d bounds_min, bounds_max;  // model frame, grown by the splat radius
  // What the upload was made from, to notice an ObjectModel replaced at the same address.
  const void* positions = nullptr;
  size_t vertex_count = 0, triangle_count = 0;
  const Texture* texture_source = nullptr;
};

// What the last Render wrote into a view, so the next one clears only that rectangle. Trusted
// only for the same view object holding the same buffers.
struct LastFill {
  const RenderedView* view = nullptr;
  const uint8_t* rgb = nullptr;
  const float* depth = nullptr;
  const uint8_t* mask = nullptr;
  Rect rect;
};

std::string GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return fmt::format("GL error 0x{:x}", error);
  }
}

void CheckGl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    throw std::runtime_error(fmt::format("OSMesa renderer: {}: {}", what, GlErrorName(error)));
  }
}

GLuint CompileShader(GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::array<char, 4096> log{};
    glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteShader(shader);
    throw std::runtime_error(std::string("OSMesa renderer: shader compilation failed: ") +
                             log.data());
  }
  return shader;
}

Program BuildProgram(int variant, const std::string& light_types, bool specular, bool two_sided) {
  std::string header = "#version 330 core\n";
  if (variant & kPoints) header += "#define POINTS\n";
  if (variant & kNormals) header += "#define HAS_NORMALS\n";
  if (variant & kTexture) header += "#define HAS_TEXTURE\n";
  if (variant & kColors) header += "#define HAS_COLORS\n";
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, header + kVertexShader);
  const GLuint fs = CompileShader(
      GL_FRAGMENT_SHADER, header + FragmentShader(variant, light_types, specular, two_sided));
  Program p;
  p.id = glCreateProgram();
  glAttachShader(p.id, vs);
  glAttachShader(p.id, fs);
  glLinkProgram(p.id);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::array<char, 4096> log{};
    glGetProgramInfoLog(p.id, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteProgram(p.id);
    throw std::runtime_error(std::string("OSMesa renderer: shader link failed: ") + log.data());
  }
  p.clip_from_model = glGetUniformLocation(p.id, "u_clip_from_model");
  p.cam_from_model = glGetUniformLocation(p.id, "u_cam_from_model");
  p.window_to_ray = glGetUniformLocation(p.id, "u_window_to_ray");
  p.splat_scale = glGetUniformLocation(p.id, "u_splat_scale");
  p.base_color = glGetUniformLocation(p.id, "u_base_color");
  p.ambient = glGetUniformLocation(p.id, "u_ambient");
  p.light_vector = glGetUniformLocation(p.id, "u_light_vector");
  p.light_color = glGetUniformLocation(p.id, "u_light_color");
  p.specular = glGetUniformLocation(p.id, "u_specular");
  p.shininess = glGetUniformLocation(p.id, "u_shininess");
  p.texture = glGetUniformLocation(p.id, "u_texture");
  p.instance = glGetUniformLocation(p.id, "u_instance");
  glUseProgram(p.id);
  if (p.texture >= 0) glUniform1i(p.texture, 0);
  CheckGl("building a shader program");
  return p;
}

// Box filter by the smallest integer factor that brings the longer side to kMaxTextureSize or
// below (edge texels that do not fill a whole block are dropped).
Texture DownscaledTexture(const Texture& source, int factor) {
  Texture out;
  out.width = std::max(1, source.width / factor);
  out.height = std::max(1, source.height / factor);
  out.rgb.resize(static_cast<size_t>(out.width) * out.height * 3);
  const int fx = std::min(factor, source.width), fy = std::min(factor, source.height);
  const double inv = 1.0 / (fx * fy);
  std::vector<uint32_t> sum(static_cast<size_t>(out.width) * 3);
  for (int y = 0; y < out.height; ++y) {
    std::fill(sum.begin(), sum.end(), 0u);
    for (int sy = y * fy; sy < (y + 1) * fy; ++sy) {
      const uint8_t* row = source.rgb.data() + static_cast<size_t>(sy) * source.width * 3;
      for (int x = 0; x < out.width; ++x) {
        const uint8_t* block = row + static_cast<size_t>(x) * fx * 3;
        uint32_t* s = &sum[static_cast<size_t>(x) * 3];
        for (int k = 0; k < fx; ++k) {
          s[0] += block[3 * k];
          s[1] += block[3 * k + 1];
          s[2] += block[3 * k + 2];
        }
      }
    }
    uint8_t* dst = out.rgb.data() + static_cast<size_t>(y) * out.width * 3;
    for (size_t i = 0; i < sum.size(); ++i) {
      dst[i] = static_cast<uint8_t>(std::lround(sum[i] * inv));
    }
  }
  return out;
}

class OsmesaRenderer final : public Renderer {
 public:
  OsmesaRenderer(const Intrinsics& intrinsics, const RenderOptions& options);
  ~OsmesaRenderer() override;
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  const Intrinsics& intrinsics() const override { return intrinsics_; }
  void Render(const ObjectModel& object, const Pose& cam_from_model, const Lighting& lighting,
              RenderedView* view) override;
  void RenderScene(const std::vector<SceneObject>& objects, size_t target, const Lighting& lighting,
                   RenderedView* view, std::vector<uint8_t>* instance_ids) override;

 private:
  void SetUpContext();
  void DestroyContext();
  void MakeCurrent();
  const GpuObject& Upload(const ObjectModel& object);
  void ReleaseObject(GpuObject* gpu);
  GLuint UploadTexture(const std::shared_ptr<const Texture>& texture);
  const Program& ProgramFor(int variant, const LightUniforms& lights);
  Rect ScissorRect(const GpuObject& gpu, const Pose& cam_from_model) const;
  void SetUniforms(const Program& program, const ObjectModel& object, const Pose& cam_from_model,
                   const Lighting& lighting, const LightUniforms& lights) const;
  void PrepareView(RenderedView* view);
  // Reads the rectangle back into the view. With `instances` (a full-size buffer) the alpha
  // channel goes there and the mask marks `target_instance`; without, the mask marks depth.
  Rect ReadBack(const Rect& scissor, RenderedView* view, uint8_t* instances,
                uint8_t target_instance);
  void ClearTargets(const Rect& scissor);
  void Draw(const GpuObject& gpu, const ObjectModel& object, const Pose& cam_from_model,
            const Lighting& lighting, const LightUniforms& lights, int instance);
  void FinishView(const Rect& covered, const ObjectModel& target, const Pose& cam_from_target,
                  RenderedView* view);

  const Intrinsics intrinsics_;
  const RenderOptions options_;
  OSMesaContext context_ = nullptr;
  std::array<uint8_t, 4> default_framebuffer_{};  // OSMesa needs one; drawing goes to fbo_
  GLuint fbo_ = 0, color_rb_ = 0, depth_target_rb_ = 0, depth_rb_ = 0;
  Eigen::Matrix4d clip_from_cam_;
  std::map<std::string, Program> programs_;  // by ProgramKey
  std::unordered_map<const ObjectModel*, GpuObject> objects_;
  // Keeps the source alive so its address cannot be reused by another texture.
  std::unordered_map<const Texture*, std::pair<std::shared_ptr<const Texture>, GLuint>> textures_;
  LastFill last_fill_;
  std::vector<uint8_t> instance_scratch_;  // RenderScene's ids when the caller wants none
};

OsmesaRenderer::OsmesaRenderer(const Intrinsics& intrinsics, const RenderOptions& options)
    : intrinsics_(intrinsics), options_(options) {
  options_.Check();
  intrinsics_.Check();
  ConfigureProcessOnce();
  // Key, value pairs.
  // clang-format off
  const int attributes[] = {
      OSMESA_FORMAT, OSMESA_RGBA,  // of the 1x1 default framebuffer, which is never drawn to
      OSMESA_DEPTH_BITS, 0,        // the framebuffer object has its own
      OSMESA_STENCIL_BITS, 0,
      OSMESA_ACCUM_BITS, 0,
      OSMESA_PROFILE, OSMESA_CORE_PROFILE,
      OSMESA_CONTEXT_MAJOR_VERSION, 3,
      OSMESA_CONTEXT_MINOR_VERSION, 3,
      0};
  // clang-format on
  context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (context_ == nullptr) {
    throw std::runtime_error("OSMesa renderer: cannot create a GL 3.3 core context");
  }
  try {
    SetUpContext();
  } catch (...) {
    DestroyContext();
    throw;
  }
}

void OsmesaRenderer::SetUpContext() {
  MakeCurrent();
  const int w = intrinsics_.width, h = intrinsics_.height;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (w > max_size || h > max_size) {
    throw InputError(
        fmt::format("render: camera: {}x{} exceeds the largest image llvmpipe "
                    "renders ({} pixels a side)",
                    w, h, max_size));
  }
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const auto add_renderbuffer = [&](GLenum format, GLenum attachment) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
    return rb;
  };
  color_rb_ = add_renderbuffer(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  depth_target_rb_ = add_renderbuffer(GL_R32F, GL_COLOR_ATTACHMENT1);
  depth_rb_ = add_renderbuffer(GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
  const GLenum draw_buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, draw_buffers);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("OSMesa renderer: the framebuffer object is incomplete");
  }
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_SCISSOR_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  // The projection maps image row v to window row v, so memory order after glReadPixels is
  // image order. That mirrors the window, turning counter-clockwise front faces clockwise.
  glFrontFace(GL_CW);
  if (options_.cull_back_faces) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
  }
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, w);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  CheckGl("creating the framebuffer");

  // Clip space from the OpenCV camera frame (z forward, y down): window x = u + 0.5 and
  // window y = v + 0.5 for u = fx x/z + cx, v = fy y/z + cy; GL depth from near to far.
  const double n = options_.near_plane, f = options_.far_plane;
  clip_from_cam_.setZero();
  clip_from_cam_(0, 0) = 2.0 * intrinsics_.fx / w;
  clip_from_cam_(0, 2) = 2.0 * (intrinsics_.cx + 0.5) / w - 1.0;
  clip_from_cam_(1, 1) = 2.0 * intrinsics_.fy / h;
  clip_from_cam_(1, 2) = 2.0 * (intrinsics_.cy + 0.5) / h - 1.0;
  clip_from_cam_(2, 2) = (f + n) / (f - n);
  clip_from_cam_(2, 3) = -2.0 * f * n / (f - n);
  clip_from_cam_(3, 2) = 1.0;
}

OsmesaRenderer::~OsmesaRenderer() { DestroyContext(); }

void OsmesaRenderer::DestroyContext() {
  // Destroying the context frees every GL object in it (none are shared).
  if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(context_);
  context_ = nullptr;
}

void OsmesaRenderer::MakeCurrent() {
  // Cheap when already current, which is the usual case of one renderer per thread.
  if (OSMesaGetCurrentContext() == context_) return;
  if (!OSMesaMakeCurrent(context_, default_framebuffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    throw std::runtime_error("OSMesa renderer: cannot make the context current");
  }
}

GLuint OsmesaRenderer::UploadTexture(const std::shared_ptr<const Texture>& texture) {
  const auto found = textures_.find(texture.get());
  if (found != textures_.end()) return found->second.second;
  const Texture& source = *texture;
  EVALRUN_CHECK(source.width > 0 && source.height > 0 &&
                    source.rgb.size() == static_cast<size_t>(source.width) * source.height * 3,
                "texture size does not match its pixel buffer");
  const int longer = std::max(source.width, source.height);
  const int factor = (longer + kMaxTextureSize - 1) / kMaxTextureSize;
  Texture scaled;
  if (factor > 1) scaled = DownscaledTexture(source, factor);
  const Texture& upload = factor > 1 ? scaled : source;
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, upload.width, upload.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
               upload.rgb.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  CheckGl("uploading a texture");
  textures_.emplace(texture.get(), std::make_pair(texture, id));
  return id;
}

void OsmesaRenderer::ReleaseObject(GpuObject* gpu) {
  glDeleteVertexArrays(1, &gpu->vao);
  glDeleteBuffers(1, &gpu->vbo);
  if (gpu->ebo != 0) glDeleteBuffers(1, &gpu->ebo);
}

const GpuObject& OsmesaRenderer::Upload(const ObjectModel& object) {
  const Mesh& mesh = object.mesh;
  const auto found = objects_.find(&object);
  if (found != objects_.end()) {
    const GpuObject& gpu = found->second;
    if (gpu.positions == mesh.positions.data() && gpu.vertex_count == mesh.vertex_count() &&
        gpu.triangle_count == mesh.triangle_count() && gpu.texture_source == mesh.texture.get()) {
      return gpu;
    }
    ReleaseObject(&found->second);
    objects_.erase(found);
  }
  const size_t n = mesh.vertex_count();
  const auto check_size = [&](size_t size, const char* what) {
    if (size != 0 && size != n) {
      throw InputError(fmt::format("{}: mesh has {} vertices but {} {}", object.id, n, size, what));
    }
  };
  check_size(mesh.normals.size(), "normals");
  check_size(mesh.uvs.size(), "texture coordinates");
  check_size(mesh.colors.size(), "colours");
  if (n == 0 || n > static_cast<size_t>(std::numeric_limits<GLint>::max())) {
    throw InputError(fmt::format("{}: mesh has {} vertices, cannot render it", object.id, n));
  }
  if (!mesh.is_point_cloud && mesh.triangles.empty()) {
    throw InputError(fmt::format("{}: mesh has no triangles", object.id));
  }

  GpuObject gpu;
  gpu.positions = mesh.positions.data();
  gpu.vertex_count = n;
  gpu.triangle_count = mesh.triangle_count();
  gpu.texture_source = mesh.texture.get();
  const bool has_normals = !mesh.normals.empty();
  const bool has_texture = mesh.texture != nullptr && !mesh.uvs.empty();
  const bool has_colors = !has_texture && !mesh.colors.empty();
  gpu.variant = (mesh.is_point_cloud ? kPoints : 0) | (has_normals ? kNormals : 0) |
                (has_texture ? kTexture : 0) | (has_colors ? kColors : 0);

  // Triangles in vertex-cache order, vertices renumbered in order of first use: llvmpipe shades
  // a vertex again whenever it fell out of its small index-hashed cache (YCB banana, 10.7k
  // vertices, 15.7k triangles: 15.5k vertex shader runs per draw in file order, 11.8k after;
  // the draw call went from 0.72 to 0.60 ms).
  std::vector<uint32_t> indices;
  std::vector<uint32_t> new_from_old(n);
  if (mesh.is_point_cloud) {
    for (size_t i = 0; i < n; ++i) new_from_old[i] = static_cast<uint32_t>(i);
  } else {
    indices.reserve(mesh.triangles.size() * 3);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) {
        if (t[k] < 0 || static_cast<size_t>(t[k]) >= n) {
          throw InputError(
              fmt::format("{}: a triangle refers to vertex {} of {}", object.id, t[k], n));
        }
        indices.push_back(static_cast<uint32_t>(t[k]));
      }
    }
    indices = OptimizeTriangleOrder(indices, n);
    new_from_old = VertexOrderOfFirstUse(indices, n);
    for (uint32_t& i : indices) i = new_from_old[i];
  }

  std::vector<Vertex> vertices(n);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (size_t i = 0; i < n; ++i) {
    Vertex& v = vertices[new_from_old[i]];
    const Eigen::Vector3f& p = mesh.positions[i];
    if (!p.allFinite()) {
      throw InputError(fmt::format("{}: vertex {} is not finite", object.id, i));
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    std::copy(p.data(), p.data() + 3, v.position);
    if (has_normals) std::copy(mesh.normals[i].data(), mesh.normals[i].data() + 3, v.normal);
    if (has_texture) std::copy(mesh.uvs[i].data(), mesh.uvs[i].data() + 2, v.uv);
    if (has_colors) {
      std::copy(mesh.colors[i].begin(), mesh.colors[i].end(), v.color);
      v.color[3] = 255;
    }
  }
  const double grow = mesh.is_point_cloud
                          ? mesh.splat_radius * std::max(1.0, intrinsics_.fy / intrinsics_.fx)
                          : 0.0;
  gpu.bounds_min = lo.cast<double>().array() - grow;
  gpu.bounds_max = hi.cast<double>().array() + grow;

  // The texture first: it is the only step left that can throw, and would leak the buffers.
  if (has_texture) gpu.texture = UploadTexture(mesh.texture);
  glGenVertexArrays(1, &gpu.vao);
  glBindVertexArray(gpu.vao);
  glGenBuffers(1, &gpu.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(n * sizeof(Vertex)), vertices.data(),
               GL_STATIC_DRAW);
  const auto attribute = [](GLuint index, GLint size, GLenum type, GLboolean normalized,
                            size_t offset) {
    glEnableVertexAttribArray(index);
    glVertexAttribPointer(index, size, type, normalized, sizeof(Vertex),
                          reinterpret_cast<const void*>(offset));
  };
  attribute(0, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, position));
  if (has_normals) attribute(1, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, normal));
  if (has_texture) attribute(2, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, uv));
  if (has_colors) attribute(3, 3, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(Vertex, color));
  if (mesh.is_point_cloud) {
    gpu.element_count = static_cast<GLsizei>(n);
  } else {
    glGenBuffers(1, &gpu.ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    gpu.element_count = static_cast<GLsizei>(indices.size());
  }
  glBindVertexArray(0);
  CheckGl("uploading a mesh");
  return objects_.emplace(&object, gpu).first->second;
}

const Program& OsmesaRenderer::ProgramFor(int variant, const LightUniforms& lights) {
  const std::string key =
      fmt::format("{}/{}/{}", variant, lights.types, lights.specular ? "s" : "");
  auto found = programs_.find(key);
  if (found == programs_.end()) {
    found = programs_
                .emplace(key, BuildProgram(variant, lights.types, lights.specular,
                                           !options_.cull_back_faces))
                .first;
  }
  return found->second;
}

Rect OsmesaRenderer::ScissorRect(const GpuObject& gpu, const Pose& cam_from_model) const {
  const Rect full{0, intrinsics_.width, 0, intrinsics_.height};
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  double v_min = u_min, v_max = -u_min;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d model((corner & 1) ? gpu.bounds_max.x() : gpu.bounds_min.x(),
                                (corner & 2) ? gpu.bounds_max.y() : gpu.bounds_min.y(),
                                (corner & 4) ? gpu.bounds_max.z() : gpu.bounds_min.z());
    const Eigen::Vector3d p = cam_from_model * model;
    // The projection of a box reaching behind the near plane is unbounded.
    if (!(p.z() >= options_.near_plane)) return full;
    const double u = intrinsics_.fx * p.x() / p.z() + intrinsics_.cx;
    const double v = intrinsics_.fy * p.y() / p.z() + intrinsics_.cy;
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
  }
  // Pixel u is covered when its centre, at u itself, is; one pixel of margin for rounding.
  const auto clamp = [](double x, int hi) {
    return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(hi)));
  };
  Rect r;
  r.x_begin = clamp(std::floor(u_min) - 1, full.x_end);
  r.x_end = clamp(std::floor(u_max) + 2, full.x_end);
  r.y_begin = clamp(std::floor(v_min) - 1, full.y_end);
  r.y_end = clamp(std::floor(v_max) + 2, full.y_end);
  return r;
}

void OsmesaRenderer::SetUniforms(const Program& program, const ObjectModel& object,
                                 const Pose& cam_from_model, const Lighting& lighting,
                                 const LightUniforms& lights) const {
  const Eigen::Matrix4d cam_from_model_m = cam_from_model.ToMatrix();
  // Composed in double so the float the shader gets is the rounded product, not a product of
  // rounded factors.
  const Eigen::Matrix4f clip_from_model = (clip_from_cam_ * cam_from_model_m).cast<float>();
  const Eigen::Matrix4f cam_f = cam_from_model_m.cast<float>();
  glUniformMatrix4fv(program.clip_from_model, 1, GL_FALSE, clip_from_model.data());
  glUniformMatrix4fv(program.cam_from_model, 1, GL_FALSE, cam_f.data());
  const Intrinsics& k = intrinsics_;
  glUniform4f(program.window_to_ray, static_cast<float>(1.0 / k.fx), static_cast<float>(1.0 / k.fy),
              static_cast<float>(-(k.cx + 0.5) / k.fx), static_cast<float>(-(k.cy + 0.5) / k.fy));
  const Mesh& mesh = object.mesh;
  if (program.splat_scale >= 0) {
    glUniform1f(program.splat_scale, static_cast<float>(2.0 * mesh.splat_radius * intrinsics_.fx));
  }
  if (program.base_color >= 0) {
    glUniform3f(program.base_color, mesh.base_color[0] / 255.0f, mesh.base_color[1] / 255.0f,
                mesh.base_color[2] / 255.0f);
  }
  glUniform3f(program.ambient, static_cast<float>(lighting.ambient.x()),
              static_cast<float>(lighting.ambient.y()), static_cast<float>(lighting.ambient.z()));
  glUniform4fv(program.light_vector, kMaxLights, lights.vectors.data());
  glUniform3fv(program.light_color, kMaxLights, lights.colors.data());
  glUniform1f(program.specular, static_cast<float>(lighting.specular));
  glUniform1f(program.shininess, static_cast<float>(lighting.shininess));
}

void OsmesaRenderer::PrepareView(RenderedView* view) {
  const size_t pixels = static_cast<size_t>(intrinsics_.width) * intrinsics_.height;
  const bool same_buffers =
      last_fill_.view == view && view->rgb.data() == last_fill_.rgb &&
      view->depth.data() == last_fill_.depth && view->mask.data() == last_fill_.mask &&
      view->rgb.size() == 3 * pixels && view->depth.size() == pixels &&
      view->mask.size() == pixels && view->intrinsics == intrinsics_ &&
      view->x_begin == last_fill_.rect.x_begin && view->x_end == last_fill_.rect.x_end &&
      view->y_begin == last_fill_.rect.y_begin && view->y_end == last_fill_.rect.y_end;
  const Rect r = last_fill_.rect;
  // Invalid until Render completes: an exception on the way leaves the view half written.
  last_fill_ = LastFill{};
  if (same_buffers) {
    // Everything outside the last rectangle is still zero; clear just that rectangle.
    const size_t w = static_cast<size_t>(intrinsics_.width);
    const size_t span = static_cast<size_t>(r.x_end - r.x_begin);
    for (int y = r.y_begin; y < r.y_end; ++y) {
      const size_t offset = y * w + r.x_begin;
      std::memset(view->rgb.data() + 3 * offset, 0, 3 * span);
      std::fill_n(view->depth.data() + offset, span, 0.0f);
      std::memset(view->mask.data() + offset, 0, span);
    }
  } else {
    // assign() reuses the allocation when it is large enough.
    view->rgb.assign(3 * pixels, 0);
    view->depth.assign(pixels, 0.0f);
    view->mask.assign(pixels, 0);
  }
  view->intrinsics = intrinsics_;
}

Rect OsmesaRenderer::ReadBack(const Rect& scissor, RenderedView* view, uint8_t* instances,
                              uint8_t target_instance) {
  const int w = intrinsics_.width;
  const int sw = scissor.x_end - scissor.x_begin, sh = scissor.y_end - scissor.y_begin;
  const size_t first = static_cast<size_t>(scissor.y_begin) * w + scissor.x_begin;
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(scissor.x_begin, scissor.y_begin, sw, sh, GL_RGB, GL_UNSIGNED_BYTE,
               view->rgb.data() + 3 * first);
  if (instances != nullptr) {
    glReadPixels(scissor.x_begin, scissor.y_begin, sw, sh, GL_ALPHA, GL_UNSIGNED_BYTE,
                 instances + first);
  }
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(scissor.x_begin, scissor.y_begin, sw, sh, GL_RED, GL_FLOAT,
               view->depth.data() + first);
  CheckGl("reading back the view");

  // The mask, and the tight rectangle around every pixel with depth.
  Rect covered{scissor.x_end, scissor.x_begin, scissor.y_end, scissor.y_begin};
  for (int y = scissor.y_begin; y < scissor.y_end; ++y) {
    const size_t row = static_cast<size_t>(y) * w;
    const float* depth = view->depth.data() + row;
    uint8_t* mask = view->mask.data() + row;
    int x_first = scissor.x_end, x_last = scissor.x_begin - 1;
    if (instances == nullptr) {
      for (int x = scissor.x_begin; x < scissor.x_end; ++x) {
        const bool hit = depth[x] > 0.0f;
        mask[x] = hit ? 255 : 0;
        if (hit) {
          x_first = std::min(x_first, x);
          x_last = x;
        }
      }
    } else {
      const uint8_t* instance = instances + row;
      for (int x = scissor.x_begin; x < scissor.x_end; ++x) {
        mask[x] = instance[x] == target_instance ? 255 : 0;
        if (depth[x] > 0.0f) {
          x_first = std::min(x_first, x);
          x_last = x;
        }
      }
    }
    if (x_last >= x_first) {
      covered.x_begin = std::min(covered.x_begin, x_first);
      covered.x_end = std::max(covered.x_end, x_last + 1);
      covered.y_begin = std::min(covered.y_begin, y);
      covered.y_end = y + 1;
    }
  }
  return covered.empty() ? Rect{} : covered;
}

void OsmesaRenderer::ClearTargets(const Rect& scissor) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glScissor(scissor.x_begin, scissor.y_begin, scissor.x_end - scissor.x_begin,
            scissor.y_end - scissor.y_begin);
  // Zero colour (alpha: no instance) and zero depth mean "not covered"; the scissor limits
  // the clears too.
  const float zero[4] = {0, 0, 0, 0};
  const float far_depth = 1.0f;
  glClearBufferfv(GL_COLOR, 0, zero);
  glClearBufferfv(GL_COLOR, 1, zero);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);
}

void OsmesaRenderer::Draw(const GpuObject& gpu, const ObjectModel& object,
                          const Pose& cam_from_model, const Lighting& lighting,
                          const LightUniforms& lights, int instance) {
  const Program& program = ProgramFor(gpu.variant, lights);
  glUseProgram(program.id);
  SetUniforms(program, object, cam_from_model, lighting, lights);
  // Only scene renders read the alpha channel back.
  if (instance > 0) glUniform1f(program.instance, static_cast<float>(instance) / 255.0f);
  if (gpu.texture != 0) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, gpu.texture);
  }
  glBindVertexArray(gpu.vao);
  if (object.mesh.is_point_cloud) {
    glDrawArrays(GL_POINTS, 0, gpu.element_count);
  } else {
    glDrawElements(GL_TRIANGLES, gpu.element_count, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  CheckGl("drawing");
}

void OsmesaRenderer::FinishView(const Rect& covered, const ObjectModel& target,
                                const Pose& cam_from_target, RenderedView* view) {
  view->cam_from_model = cam_from_target;
  view->object_id = target.id;
  view->x_begin = covered.x_begin;
  view->x_end = covered.x_end;
  view->y_begin = covered.y_begin;
  view->y_end = covered.y_end;
  last_fill_ = {view, view->rgb.data(), view->depth.data(), view->mask.data(), covered};
}

void OsmesaRenderer::Render(const ObjectModel& object, const Pose& cam_from_model,
                            const Lighting& lighting, RenderedView* view) {
  EVALRUN_CHECK(view != nullptr, "Render needs a view to fill");
  // Everything that can throw on bad input runs before the view is touched.
  const LightUniforms lights = CameraFrameLights(lighting, cam_from_model);
  MakeCurrent();
  const GpuObject& gpu = Upload(object);
  const Rect scissor = ScissorRect(gpu, cam_from_model);
  PrepareView(view);
  Rect covered;
  if (!scissor.empty()) {
    ClearTargets(scissor);
    Draw(gpu, object, cam_from_model, lighting, lights, /*instance=*/0);
    covered = ReadBack(scissor, view, nullptr, 0);
  }
  FinishView(covered, object, cam_from_model, view);
}

void OsmesaRenderer::RenderScene(const std::vector<SceneObject>& objects, size_t target,
                                 const Lighting& lighting, RenderedView* view,
                                 std::vector<uint8_t>* instance_ids) {
  EVALRUN_CHECK(view != nullptr, "RenderScene needs a view to fill");
  if (objects.empty() || objects.size() > 255) {
    throw InputError(
        fmt::format("render scene: expected 1 to 255 objects, found {}", objects.size()));
  }
  if (target >= objects.size()) {
    throw InputError(fmt::format("render scene: target {} is not one of the {} objects", target,
                                 objects.size()));
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].object == nullptr) {
      throw InputError(fmt::format("render scene: objects[{}] has no model", i));
    }
  }
  const Pose& cam_from_target = objects[target].cam_from_model;
  const LightUniforms lights = CameraFrameLights(lighting, cam_from_target);
  MakeCurrent();
  // All uploads first: Upload may throw on a bad mesh, and references into objects_ stay
  // valid across later insertions.
  std::vector<const GpuObject*> gpus(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) gpus[i] = &Upload(*objects[i].object);
  std::vector<Rect> scissors(objects.size());
  Rect all{intrinsics_.width, 0, intrinsics_.height, 0};
  for (size_t i = 0; i < objects.size(); ++i) {
    scissors[i] = ScissorRect(*gpus[i], objects[i].cam_from_model);
    if (scissors[i].empty()) continue;
    all.x_begin = std::min(all.x_begin, scissors[i].x_begin);
    all.x_end = std::max(all.x_end, scissors[i].x_end);
    all.y_begin = std::min(all.y_begin, scissors[i].y_begin);
    all.y_end = std::max(all.y_end, scissors[i].y_end);
  }
  const size_t pixels = static_cast<size_t>(intrinsics_.width) * intrinsics_.height;
  // ReadBack fills only the drawn rectangle: the caller's ids are zeroed whole, the scratch
  // buffer is read only inside that rectangle.
  std::vector<uint8_t>* ids = instance_ids != nullptr ? instance_ids : &instance_scratch_;
  if (instance_ids != nullptr) {
    instance_ids->assign(pixels, 0);
  } else if (instance_scratch_.size() != pixels) {
    instance_scratch_.assign(pixels, 0);
  }
  PrepareView(view);
  Rect covered;
  if (!all.empty()) {
    // One scissor for every draw: each object's own rectangle lies inside it.
    ClearTargets(all);
    for (size_t i = 0; i < objects.size(); ++i) {
      if (scissors[i].empty()) continue;
      Draw(*gpus[i], *objects[i].object, objects[i].cam_from_model, lighting, lights,
           static_cast<int>(i) + 1);
    }
    covered = ReadBack(all, view, ids->data(), static_cast<uint8_t>(target + 1));
  }
  FinishView(covered, *objects[target].object, cam_from_target, view);
}

}  // namespace

std::unique_ptr<Renderer> CreateOsmesaRenderer(const Intrinsics& intrinsics,
                                               const RenderOptions& options) {
  return std::make_unique<OsmesaRenderer>(intrinsics, options);
}

}  // namespace evalrun
