#pragma once

// Pictures of 6D poses over an image, for looking at what a pose estimate got wrong: for each
// pose, the outline of the model's silhouette, its frame axes (x red, y green, z blue) at the
// model origin and a label, in the pose's colour; an estimate and its ground truth (or several
// hypotheses) go on one image in different colours.
//
// The silhouette comes from model points (a surface sample), not from rendering, so it needs no
// GL context: the points are projected, splatted into a mask, the gaps between them closed
// morphologically, and the mask's outer contours drawn.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/catalog.h"
#include "geometry/pose.h"
#include "render/camera.h"

namespace evalrun {

struct PoseOverlayOptions {
  int outline_px = 2;          // outline thickness, pixels
  int splat_radius_px = 1;     // each projected point fills a disc of this radius (0: one pixel)
  int close_radius_px = 0;     // gap-closing radius; 0: from the projected point density
  bool draw_axes = true;       // the model frame's axes at the projected origin
  double axis_fraction = 0.5;  // axis length as a fraction of the model radius (half the
                               // points' bounding-box diagonal)
  int axis_px = 2;             // axis line thickness, pixels
  double font_scale = 0.5;     // label size (OpenCV Hershey simplex scale; 0.5 is ~ 10 px high)
  double min_depth = 0.01;     // metres: points nearer to or behind the camera are not drawn

  void Check() const;  // throws OptionError for values out of range
};

// One pose to draw, with the points of its model: different objects may share one picture (a
// wrong recognition drawn against the ground truth).
struct OverlayPose {
  std::vector<Eigen::Vector3f> model_points;  // model frame, metres
  Pose cam_from_model;
  std::array<uint8_t, 3> color{0, 255, 0};  // RGB
  std::string label;                        // "" for none
};

// What happened to one pose. A pose whose points are partly behind the camera draws the part in
// front (kDrawn). The others draw no outline and no axes: only their label, in a legend down
// from the image's top-left corner, followed by the reason ("estimate (behind the camera)")
// unless the pose came without points on purpose (a row without an estimate).
enum class OverlayStatus {
  kDrawn,
  kNoPoints,      // model_points is empty
  kBehindCamera,  // every point is nearer than min_depth or behind the camera
  kOutsideImage,  // every point in front projects outside the image
};

std::string ToString(OverlayStatus status);

// Draws `poses`, in order, into `rgb`: intrinsics.width * intrinsics.height * 3 bytes, row-major,
// interleaved RGB, row 0 at the top (RenderedView::rgb). Returns one status per pose. Throws
// std::logic_error when rgb has the wrong size, OptionError when options fail Check().
std::vector<OverlayStatus> DrawPoseOverlay(const Intrinsics& intrinsics,
                                           const std::vector<OverlayPose>& poses,
                                           std::vector<uint8_t>* rgb,
                                           const PoseOverlayOptions& options = {});

// Draws `poses` onto a copy of `rgb` (as DrawPoseOverlay) and writes it as a PNG to `path`,
// atomically (temporary file + rename). Throws InputError when the file cannot be written.
std::vector<OverlayStatus> WritePoseOverlayPng(const std::string& path,
                                               const Intrinsics& intrinsics,
                                               const std::vector<uint8_t>& rgb,
                                               const std::vector<OverlayPose>& poses,
                                               const PoseOverlayOptions& options = {});

// Enough of `object`'s mesh vertices (evenly strided) for a closed silhouette at Kinect
// resolution, few enough to draw fast: OverlayPose::model_points.
std::vector<Eigen::Vector3f> OutlinePoints(const ObjectModel& object);

// `name` with every character but letters, digits, '-', '_' and '.' replaced by '_': a row
// label in a picture's file name.
std::string SafeFileName(std::string name);

}  // namespace evalrun
