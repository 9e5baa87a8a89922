#pragma once

// Observations of rendered primitives (datasets/primitives49.json) for the descriptor tests
// and benchmark: render, back-project, keep the object's points with the pipeline's normals.

#include <cstdint>
#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "descriptors/descriptor.h"
#include "geometry/pose.h"
#include "geometry/view_sampling.h"

namespace evalrun::descriptors_testing {

// The primitives catalog, loaded once per process (all 49 objects).
const Catalog& Primitives();

// A primitive, or the YCB cracker_box or mustard_bottle (datasets/ycb.json, loaded on first use).
const ObjectModel& FindObject(const std::string& object_id);

// One view of `object_id` (see FindObject) from `view` (Kinect intrinsics): the object's points
// in the camera frame with preprocess's integral-image normals over `normal_radius`, oriented
// towards the camera. One renderer per thread.
Observation RenderObservation(const std::string& object_id, const ViewPoint& view,
                              double normal_radius = 0.01);

// RenderObservation(object_id, view), rendered once per (object, view) and kept for the
// process (tests and benchmarks describe the same views many times). Not thread-safe: fill the
// cache from one thread before sharing the references.
const Observation& CachedObservation(const std::string& object_id, const ViewPoint& view);

// The observation moved rigidly: points, normals and viewpoint (x -> motion * x).
Observation Transformed(const Observation& observation, const Pose& motion);

// The same points in a random order (seeded).
Observation Shuffled(const Observation& observation, uint64_t seed);

// Every `stride`-th point, from `first`.
Observation Subsampled(const Observation& observation, size_t stride, size_t first = 0);

// Sum of |a_i - b_i| over the sum of both histograms' masses (0: identical, 1: disjoint).
double RelativeL1(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace evalrun::descriptors_testing
