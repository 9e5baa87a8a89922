#pragma once

#include <vector>

#include <Eigen/Core>

#include "geometry/pose.h"
#include "geometry/symmetry.h"

namespace evalrun {

// Pose errors between an estimated and the true `cam_from_model` of one object, both minimised
// over the object's declared symmetries: a pose the symmetry makes indistinguishable from the
// truth scores zero. Poses are in metres and radians; the errors are in the report units.

// RotationAngle (the angle of a rotation matrix) comes from geometry/pose.h.

// Angle between two non-zero vectors, radians in [0, pi] (atan2 form, for the same reason).
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Rotation error, degrees, lower is better: the smallest angle of R_est^T * R_gt * S over the
// rotations S that map the object onto itself (Hodan, Matas, Obdrzalek, "On Evaluation of 6D
// Object Pose Estimation", ECCVW 2016: an error is taken against the nearest pose that is
// indistinguishable from the truth).
//   kNone: angle(R_est^T R_gt).
//   kDiscrete: minimum over identity and the listed rotations.
//   kSphere: 0 (every rotation is a symmetry).
//   kContinuous: the symmetries are Rot(axis, theta) * F for every theta and F in identity plus
//     the listed flips (bop_toolkit's order: continuous turn after the discrete part). The
//     rotations R_gt * Rot(axis, theta) are exactly those that map `axis` to R_gt * axis, and
//     the smallest rotation between two directions is their angle, so the minimum over theta
//     is closed-form: min over F of the angle between R_est * F^T * axis and R_gt * axis. Only
//     the axis direction counts; a flip (F * axis = -axis) lets the axis point either way.
double RotationErrorDeg(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                        const Symmetry& symmetry = Symmetry::None());

// Translation error, millimetres, lower is better: the distance between the estimated and the
// true camera-frame position of the object's reference point, which is the symmetry `origin`
// for a symmetric object and the model origin for kNone:
//   || (R_est o + t_est) - (R_gt o + t_gt) ||.
// Why this point: a symmetry S about o maps the truth to the equally valid pose
// (R_gt S, t_gt + R_gt (I - S) o), so when o is not the model origin the model origin's true
// position is ambiguous while o's is not (R_gt S o + t_gt + R_gt (o - S o) = R_gt o + t_gt for
// every S). The error is therefore the same against every indistinguishable truth, continuous
// symmetries included, and needs no search over the group. When R_est = R_gt S exactly it
// equals ||t_est - t_gt - R_gt (I - S) o||, the translation error against that equivalent
// truth; otherwise the two differ by at most ||(R_est - R_gt S) o|| (rotation error times
// ||o||). With o = 0 (the usual case) it is plain ||t_est - t_gt||.
double TranslationErrorMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                          const Symmetry& symmetry = Symmetry::None());

// Yaw error, degrees in [0, 180], lower is better: the angle about the model's vertical axis
// (z: every dataset stands its objects z up) of the relative rotation R_gt^T R_est, taken by
// the swing-twist decomposition (the twist about z), minimised over the symmetries' listed
// rotations. The measure of methods that estimate only the turn of an object about the
// vertical (Ekvall, Hoffmann and Kragic, IROS 2003, section V: CCH pose from 70 training
// yaws). A symmetry about z (continuous, or a sphere) makes every yaw right: 0. An estimate
// whose vertical is more than 90 degrees off the truth's (on its side, upside down) scores
// 180: no turn about the vertical repairs it.
double YawErrorDeg(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                   const Symmetry& symmetry = Symmetry::None());

// The model-frame transforms x -> S (x - o) + o of a symmetry, identity first; a continuous
// symmetry sampled every `max_step_rad` or finer (bop_toolkit discretises the same way for
// MSSD). kSphere has no finite sampling: EVALRUN_CHECK fails; its callers special-case it.
std::vector<Pose> SymmetryTransforms(const Symmetry& symmetry, double max_step_rad);

}  // namespace evalrun
