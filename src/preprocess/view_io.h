#pragma once

#include <string>

#include "render/renderer.h"

namespace evalrun {

// Writes one rendered view into `folder` (created if missing), each file atomically:
//   rgb.png    8-bit RGB
//   depth.png  16-bit depth in millimetres (rounded; 0 = no depth)
//   mask.png   8-bit, 255 where the object is
//   cloud.pcd  the back-projected valid points (x y z rgb, metres, camera frame), see WritePcd
//   view.json  width, height, K (3x3 row-major, 9 values), cam_from_model (4x4 row-major, 16
//              values, metres), object, covered ([x_begin, y_begin, x_end, y_end]),
//              depth_unit_m (0.001: depth.png value * depth_unit_m = metres), ambient, lights
//              (type "directional"|"point", frame "camera"|"model", direction, position,
//              color, intensity), specular, shininess.
// Lives in preprocess, not render, because the cloud comes from BackProject.
// Throws InputError naming the file on failure.
void WriteViewFiles(const RenderedView& view, const Lighting& lighting, const std::string& folder);

}  // namespace evalrun
