// The robot of a simulated cell (REQ-SIM-011): its joints and periodic
// reference motion, its keypoints and the capsules the simulator renders, the
// robot mask removes and the ground truth measures. The Nao left arm (the
// paper's robot) or any URDF arm of a cell. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ssm/robots/sim_nao.hpp"
#include "ssm/robots/urdf_chain.hpp"
#include "ssm/sim/body.hpp"

namespace ssm::sim {

struct SimRobot {
    std::string name;                    // for summaries: "Nao left arm" or "URDF arm <file>"
    robots::ArmMotion motion;            // its joints (input order) and reference motion
    std::vector<std::string> keypoints;  // the body's keypoint names, in body order
    // Capsules and keypoints (robot frame) at joint values in motion.joints order.
    std::function<Body(const std::vector<double>& q)> body;
    bool nao = false;  // the Nao left arm (the robot-as-person error model knows only its joints)
};

// The Nao left arm: nao_motion, keypoints end_effector, wrist, elbow, the
// capsules of nao_left_arm_body.
std::shared_ptr<const SimRobot> nao_robot();

// A URDF arm below `base` with the cell's keypoints: each moving link's collision
// geometry (coarse samples) enclosed in one capsule (principal axis of its
// samples, radius the largest distance from it plus the samples' covering
// radius), links fixed to the base left out (as in spec/compensation.md); the
// motion urdf_motion. Throws robots::UrdfError / MeshError naming the file.
std::shared_ptr<const SimRobot> urdf_robot(const std::string& urdf, const std::string& base,
                                           const std::vector<robots::UrdfKeypoint>& keypoints, double period_s);

// The reference motion of a URDF arm (spec/simulation.md, "Any robot"): about
// the zero pose clamped into the limits, the first joint sweeps sin(2 pi phase)
// with amplitude 0.6 rad and every other joint swings cos(4 pi phase) with
// 0.25 rad (alternating sign), each amplitude cut to 45 % of the joint's range
// and so that at full speed (one cycle per period_s) no joint exceeds 80 % of
// its URDF velocity limit. Joint names, limits and velocities as given.
robots::ArmMotion urdf_motion(const std::vector<std::string>& joints, const std::vector<double>& lower,
                              const std::vector<double>& upper, const std::vector<double>& velocity, double period_s);

}  // namespace ssm::sim
