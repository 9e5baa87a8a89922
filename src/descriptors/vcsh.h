#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "config/check.h"
#include "dataset/mesh.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// Viewpoint oriented Color-Shape Histogram (Wang, Chen, Xiao, Jiang, Zhang, "Real-time object
// recognition and 6D pose estimation ...", 2014, section 3.3), 960 bins: 8 colour regions x 4
// shape features x 30 bins, bin = IN + 120 m + 30 k for feature k of region m (eq. 7).
//
// Colour (3.3.1, HSV): six chromatic regions centred on hue 0, 60, ..., 300 and two achromatic
// ones (6: V < 0.5, 7: V >= 0.5). A hue H falls between regions u = floor(H / 60) and u + 1
// (5 wraps to 0) with weight (60 (u + 1) - H) / 60 for u, the rest for u + 1 -- eq. (2) as
// printed, (H - CR_{n+1}) / 60, is negative; this is the linear split it means. The chromatic
// share is w_C = S^(r (1/V)^r1) (eq. 3, Vadivel/Sural's soft decision), the achromatic
// w_G = 1 - w_C. Every point adds three weights summing to 1.
//
// Shape (3.3.2) per point p with unit normal n, patch centroid c and viewpoint direction v (the
// unit vector from c towards the camera centre, PointSet::viewpoint; normals face the camera,
// so n . v >= 0): d_p = |p - c|, d_c = |n . (p - c)| (the distance from c to p's tangent
// plane), alpha (see VcshAlphaReference), beta = angle(v, p - c).
//
// Quantisation (3.3.3): d_p and d_c into 30 bins between the patch's own minimum and maximum
// (the maximum falls in bin 29; a patch whose spread is under 1 um puts all in bin 0); angles
// into 30 bins of 3 degrees over 0-90 degrees, angles over 90 per VcshAngleOver90. Normalised by
// the point count: each feature's 240 bins sum to 1, the histogram to 4.
//
// Order-independent bit for bit and O(n) without sorting: the centroid is summed in fixed point
// and every point's weights are accumulated as integers, so addition order cannot change a bit.
enum class VcshAlphaReference {
  // Eq. (5): alpha = angle(n, p - c), the normal against the centroid offset.
  kNormalVsOffset,
  // Fig. 4's caption: alpha = angle(v, n), the normal against the viewpoint direction (VFH's
  // viewpoint component); in [0, 90] for normals oriented towards the camera.
  kViewpointVsNormal,
};

// The paper bins angles "with the range of 0 to 90 degrees" although both of eq. (5)'s angles
// reach 180 (concave parts, points behind the centroid).
enum class VcshAngleOver90 {
  kClamp,  // every angle over 90 degrees counts in the last bin (87-90)
  kFold,   // 90 + x counts as 90 - x (the angle between the lines, orientation ignored)
};

struct VcshOptions {
  // Defaults chosen by retrieval on household + YCB (configs/vcsh_household.json with 40 test
  // views per object, seed 7, and a fold variant of each: 480 clean off-grid views, 10 deg
  // grid): eq. (5)'s normal_vs_offset recognised 100 % and posed 86.5 % (5 deg, 2 cm) against
  // the caption's viewpoint_vs_normal's 99.4 % and 79.2 %; clamp beat fold (86.5 against 84.6 %
  // posed, same recognition).
  VcshAlphaReference alpha_reference = VcshAlphaReference::kNormalVsOffset;
  VcshAngleOver90 angles_over_90 = VcshAngleOver90::kClamp;
  double r = 0.14;
  double r1 = 0.9;
  double achromatic_split = 0.5;

  template <class V>
  void VisitFields(V& v) {
    v("alpha_reference", alpha_reference,
      "alpha is the angle of the normal to: normal_vs_offset = p - c (the paper's eq. 5; "
      "retrieves better), viewpoint_vs_normal = the viewpoint direction (its Fig. 4 caption)",
      {{"normal_vs_offset", VcshAlphaReference::kNormalVsOffset},
       {"viewpoint_vs_normal", VcshAlphaReference::kViewpointVsNormal}});
    v("angles_over_90", angles_over_90,
      "angles are binned over 0-90 degrees; larger ones: clamp (last bin) or fold (180 - angle)",
      {{"clamp", VcshAngleOver90::kClamp}, {"fold", VcshAngleOver90::kFold}});
    v("r", r, "chromatic weight S^(r (1/V)^r1): exponent r (the paper's 0.14)");
    v("r1", r1, "chromatic weight S^(r (1/V)^r1): exponent r1 (the paper's 0.9)");
    v("achromatic_split", achromatic_split,
      "value V below which the achromatic weight goes to the dark region 6, else to 7 (0.5)");
  }
  void Check() const {
    // The paper states r, r1 in [0, 1]; r = 0 would make every coloured point fully chromatic.
    CheckRange("r", r, 1e-6, 1);
    CheckRange("r1", r1, 0, 1);
    CheckRange("achromatic_split", achromatic_split, 0, 1);
  }
};

std::unique_ptr<Descriptor> CreateVcsh(const VcshOptions& options = {});

// One point's colour contributions: regions u, u + 1 (chromatic, 0..5) and 6 or 7
// (achromatic), with weights summing to 1 (up to rounding).
struct VcshColourWeights {
  std::array<int, 3> region{};
  std::array<double, 3> weight{};
};
VcshColourWeights ComputeVcshColourWeights(const Rgb8& rgb, const VcshOptions& options = {});

// The 960 bins of `points` (colours and normals required, viewpoint = camera centre). Throws
// DescriptorError for fewer than 3 points, missing colours or normals, a zero normal, or a
// viewpoint at the centroid.
std::vector<float> ComputeVcshHistogram(const PointSet& points, const VcshOptions& options = {});

}  // namespace evalrun
