// Robot adapters: built-in kinematic chains (Nao arms) and an Eigen
// reference forward kinematics. Adapter code (may allocate, may throw).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ssm/ssm.h"

namespace ssm::robots {

struct BuiltinChain {
    ssm_chain chain;                       // validated by the kernel
    std::vector<std::string> joint_names;  // NAOqi names, chain order
    std::vector<std::string> keypoint_names;
    std::vector<double> r_compen_m;  // the paper's values (Table I, robot)
};

// "nao_left_arm", "nao_right_arm" (keypoints end_effector, wrist, elbow) and
// "nao_arms" (l_/r_ prefixed). Nao V3.3+ lengths from the Aldebaran
// documentation (shared/reference/domain.md section 5). Throws
// std::invalid_argument for an unknown name.
BuiltinChain builtin_chain(const std::string& name);
std::vector<std::string> builtin_chain_names();

// The Nao arm's shoulder (the ShoulderPitch joint) in the torso frame, m: the
// origin of the built-in chains' first joint (ShoulderOffsetY/Z), for the arm
// geometry of the simulator and the replay overlay.
Eigen::Vector3d nao_shoulder(bool left);

// Reference forward kinematics with Eigen (Isometry3d, AngleAxisd), written
// independently of the kernel's: keypoint positions for joint values q.
std::vector<Eigen::Vector3d> forward_eigen(const ssm_chain& chain, const std::vector<double>& q);

}  // namespace ssm::robots
