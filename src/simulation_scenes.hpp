// Building blocks of the simulator's scenes, shared by the presets
// (simulation_presets.cpp) and the scene YAML reader (simulation_yaml.cpp).
// Internal to src/.
#pragma once

#include <vlcloc/simulator.hpp>

#include <Eigen/Core>

namespace vlcloc::detail {

// Camera looking up (optical axis = map +z when untilted): image x along map
// (cos yaw, sin yaw), then tilted by |tilt| about the horizontal axis tilt / |tilt|.
Eigen::Matrix3d upward_rotation(double yaw, const Eigen::Vector2d& tilt);

// upward_rotation in degrees, the tilt about the horizontal axis at tilt_axis_deg.
Pose upward_pose(const Eigen::Vector3d& position, double yaw_deg, double tilt_deg, double tilt_axis_deg);

// A rows x cols grid of lamps centred on the origin. Lamp k (row-major) gets
// frequency f_min * ratio^perm(k) and a duty cycle from a second permutation, so
// that neighbours in the grid differ in both and every (f, duty) pair is distinct.
LedMap lamp_grid(int rows, int cols, double spacing, double z, double radius, double f_min, double ratio,
                 double north_rad);

// The 1080p phone of the grid-walk scenes: 1400 px focal length, a mild lens.
Camera phone_camera();

// The default scene (preset grid-walk).
SimulationScene grid_walk();

}  // namespace vlcloc::detail
