// Compensation coefficients from geometry (the paper's Section III-D): every
// point of a body is assigned to its nearest keypoint; a keypoint's
// coefficient is the largest distance to a point assigned to it, maximised
// over poses. Bodies are sampled on the surface and inside; the samples come
// with their covering radius delta (every body point lies within delta of a
// sample), and the coefficient reported is the sampled maximum plus delta,
// which covers every body point (spec/compensation.md). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ssm/sim/body.hpp"

namespace ssm::sim {

struct Density {
    int axial = 12;               // intervals along a capsule's axis
    int around = 32;              // samples around it
    int radial = 4;               // layers from the axis to the surface
    int polar = 8;                // polar intervals of a hemispherical end
    int box = 16;                 // intervals per box edge
    double mesh_surface = 0.008;  // m, longest edge of the subdivided mesh triangles
    double mesh_volume = 0.016;   // m, spacing of the grid inside a mesh
};
Density density_named(const std::string& name);  // coarse, default, fine; throws std::invalid_argument

// Samples of a capsule (a = b: a sphere) and of an axis-aligned box given by
// its centre and half sizes; `delta` is set to the covering radius.
std::vector<Eigen::Vector3d> sample_capsule(const Capsule& c, const Density& d, double& delta);
// A solid cylinder of radius r and length `length` along z, centred at the
// origin (the URDF convention), on the capsule's cylinder grid (both end
// discs are grid stations).
std::vector<Eigen::Vector3d> sample_cylinder(double r, double length, const Density& d, double& delta);
std::vector<Eigen::Vector3d> sample_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, const Density& d,
                                        double& delta);

struct Coverage {
    std::vector<std::string> names;
    std::vector<double> sampled;  // largest distance to an assigned sample, over poses
    std::vector<double> worst_t;  // where it happened (pose label)
    double delta = 0;             // largest covering radius of any sampling used
    size_t samples = 0, poses = 0;
    std::vector<double> coefficient() const;  // sampled + delta
};

// Assigns the points to the nearest of `keypoints` (ties: the lower index)
// and raises each keypoint's sampled maximum. `label` marks the pose.
void accumulate(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& keypoints, double delta,
                double label, Coverage& c);
// Samples every part of a body and accumulates it against its keypoints.
void accumulate_body(const Body& b, const Density& d, double label, Coverage& c);

// The default human (HumanDims) in COCO-18 over `poses` poses drawn from the
// simulator's scripts (random approaches, reaches, leans; seeded).
Coverage human_coverage(int poses, const Density& d, uint64_t seed);
// The Nao left arm geometry (nao_left_arm_body) over `poses` joint values
// drawn uniformly within the joint limits (seeded).
Coverage nao_arm_coverage(int poses, const Density& d, uint64_t seed);

// Smallest value of (distance to keypoint k - coefficient k) over k, for a
// point: <= 0 when some keypoint's coefficient covers it.
double coverage_excess(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& keypoints,
                       const std::vector<double>& coef);

}  // namespace ssm::sim
