// Capsule geometry for the simulator, the ground truth and the compensation
// tool: segment-segment distances and ray casts. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <optional>

#include <Eigen/Core>

namespace ssm::sim {

// The set of points within `r` of the segment a-b.
struct Capsule {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    double r = 0;
};

// Smallest distance between the segments p0-p1 and q0-q1 (exact up to
// rounding; handles parallel and degenerate segments).
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1);
// Distance between two capsules' surfaces (negative when they overlap).
double capsule_distance(const Capsule& x, const Capsule& y);
// Distance from a point to the segment a-b.
double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// First hit of the ray o + s d (|d| = 1, s > 0) with the capsule: s, and the
// closest point of the axis to the hit (for the surface normal).
struct Hit {
    double s = 0;
    Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();
};
std::optional<Hit> ray_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c);

}  // namespace ssm::sim
