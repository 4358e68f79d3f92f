// Reference forward kinematics with Eigen, independent of the kernel's code
// (used to test it, and by adapters that need poses).
// Implements: REQ-ROB-002
// SPDX-License-Identifier: Apache-2.0
#include <stdexcept>

#include "ssm/robots/robots.hpp"

namespace ssm::robots {
namespace {
Eigen::Isometry3d iso(const double r[9], const double t[3]) {
    Eigen::Matrix3d m;
    m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = m;
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return T;
}
}  // namespace

std::vector<Eigen::Vector3d> forward_eigen(const ssm_chain& c, const std::vector<double>& q) {
    if (q.size() != c.n_joints)
        throw std::invalid_argument("forward_eigen: wrong number of joint values");
    const Eigen::Isometry3d base = iso(c.base_rot, c.base_xyz_m);
    std::vector<Eigen::Isometry3d> frames(c.n_joints);
    for (uint32_t k = 0; k < c.n_joints; ++k) {
        const ssm_joint& j = c.joints[k];
        const Eigen::Isometry3d& parent = j.parent == SSM_NO_INDEX ? base : frames.at(j.parent);
        const Eigen::Vector3d axis(j.axis[0], j.axis[1], j.axis[2]);
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        if (j.type == SSM_JOINT_REVOLUTE)
            motion.linear() = Eigen::AngleAxisd(q[k], axis).toRotationMatrix();
        else
            motion.translation() = q[k] * axis;
        frames[k] = parent * iso(j.origin_rot, j.origin_xyz_m) * motion;
    }
    std::vector<Eigen::Vector3d> out;
    for (uint32_t k = 0; k < c.n_keypoints; ++k) {
        const ssm_chain_keypoint& kp = c.keypoints[k];
        const Eigen::Isometry3d& f = kp.joint == SSM_NO_INDEX ? base : frames.at(kp.joint);
        out.push_back(f * Eigen::Vector3d(kp.offset_m[0], kp.offset_m[1], kp.offset_m[2]));
    }
    return out;
}

}  // namespace ssm::robots
