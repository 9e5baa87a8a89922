#pragma once

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun {

// Generated primitives, in metres, centred at their bounding-box centre with z up. Curved
// surfaces carry the analytic (smooth) normals; flat faces their face normal, with vertices
// duplicated along creases so edges stay sharp. Triangles wind counter-clockwise seen from
// outside. `max_chord_error` bounds the distance between a triangle and the true surface.
// Colours are left to the caller (base_color).

Mesh MakeBox(const Eigen::Vector3d& extent);

// A box whose 12 edges are quarter cylinders and 8 corners sphere octants of `edge_radius`:
// the Minkowski sum of a smaller box and a sphere, so the surface is smooth everywhere.
Mesh MakeRoundedBox(const Eigen::Vector3d& extent, double edge_radius, double max_chord_error);

Mesh MakeCylinder(double radius, double height, double max_chord_error);

// Base of `radius` at z = -height/2, apex at z = +height/2.
Mesh MakeCone(double radius, double height, double max_chord_error);

Mesh MakeSphere(double radius, double max_chord_error);

// Axis z; the tube's centre circle has `major_radius`, the tube `minor_radius`.
Mesh MakeTorus(double major_radius, double minor_radius, double max_chord_error);

// Segments that split an arc of `angle` radians on a circle of `radius` so no chord is farther
// than `max_sagitta` from the arc; rounded up to a multiple of `multiple_of` (4 puts vertices
// on the axes, so bounding boxes are exact and quarter turns map vertices onto vertices).
int ArcSegments(double radius, double angle, double max_sagitta, int multiple_of = 1);

}  // namespace evalrun
