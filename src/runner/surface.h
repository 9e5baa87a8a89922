#pragma once

// Whole-object observations: the ViewSetOptions sampler "surface" (the VOSCH paper's synthetic
// study, Kanezaki et al. 2011, Sec. VI-B, trains and tests on the full surface of each object,
// not a partial view). Such an observation is not rendered, perturbed or preprocessed: it is the
// model's surface sampled by area, placed in front of a camera, optionally turned at random
// about the object's centre, with Gaussian noise on every coordinate.

#include <cstdint>
#include <string_view>

#include "dataset/mesh.h"
#include "geometry/pose.h"
#include "geometry/view_sampling.h"
#include "preprocess/point_set.h"
#include "runner/experiment.h"

namespace evalrun {

struct SurfaceView {
  // The camera's pose of the model, rotation included: the trial's ground truth.
  Pose cam_from_model;
  // That camera seen from the model (azimuth and elevation of its centre about the model
  // origin, distance, and the roll that makes CamFromModelForView(view_point) have this
  // rotation), for the trials.csv view columns.
  ViewPoint view_point;
  // options.surface_points points in the camera frame (metres) with colours and unit outward
  // normals (rotated, noise-free: descriptors that need normals of the noisy surface re-estimate
  // them, as GRSD2 and VOSCH do), viewpoint = the camera centre (0).
  PointSet points;
};

// The whole-object observation `view` of `object` in view set `set` ("train" or "test") under
// `options` (sampler surface). The camera sits as a view at azimuth 0, elevation 0 and
// options.distance would (so descriptors that use the viewpoint have one); with
// options.random_rotation the object is first turned by a uniformly random rotation about its
// bounding-box centre. Points are drawn uniformly by area over the triangles (a point-cloud
// model keeps its points, evenly subsampled); colours are the texture's texel at the point's uv
// (nearest texel, no filtering), else the barycentric mix of the vertex colours, else the base
// colour: the albedo the renderer starts from, without lighting. Noise: N(0, sigma^2) with
// sigma = options.surface_noise_mm on each coordinate, drawn in the camera frame.
//
// Seeded by DeriveSeed(experiment_seed, {stage, set, object.id, view}) with the stages
// "surface-rotation", "surface-sample" and "surface-noise": the same arguments give the same
// observation, whatever the thread; the noise draws do not depend on sigma (they are scaled), so
// every level of a noise sweep perturbs the same points the same way, only more.
SurfaceView MakeSurfaceView(const ObjectModel& object, const ViewSetOptions& options,
                            uint64_t experiment_seed, std::string_view set, int view);

// A uniformly distributed rotation (Shoemake 1992) from three uniform draws of `rng`; exposed
// for tests.
Eigen::Matrix3d UniformRotation(Rng* rng);

}  // namespace evalrun
