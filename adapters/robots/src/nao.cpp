// Nao V3.3+ arms as kernel chains (torso frame: X forward, Y left, Z up).
// Left: Tr(0, 98, 100) Ry(LShoulderPitch) Rz(LShoulderRoll) Tr(105, 15, 0)
// Rx(LElbowYaw) Rz(LElbowRoll) Tr(55.95, 0, 0) Rx(LWristYaw) Tr(57.75, 0, -12.31) (mm);
// the right arm negates the Y offsets and mirrors the roll limits.
// Implements: REQ-ROB-001
// SPDX-License-Identifier: Apache-2.0
#include <stdexcept>

#include "ssm/robots/robots.hpp"

namespace ssm::robots {
namespace {

void identity(double r[9]) {
    for (int k = 0; k < 9; ++k)
        r[k] = (k % 4 == 0) ? 1.0 : 0.0;
}

struct JointSpec {
    const char* name;
    double ox, oy, oz;    // origin translation (m)
    double ax, ay, az;    // axis
    double lower, upper;  // rad
};

// ShoulderOffsetY and ShoulderOffsetZ (Aldebaran documentation).
constexpr double kShoulderOffsetY = 0.098, kShoulderOffsetZ = 0.100;

void add_arm(BuiltinChain& b, bool left, const std::string& prefix) {
    const double s = left ? 1.0 : -1.0;
    const char* side = left ? "L" : "R";
    const JointSpec js[5] = {
        {"ShoulderPitch", 0.0, s * kShoulderOffsetY, kShoulderOffsetZ, 0, 1, 0, -2.0857, 2.0857},
        {"ShoulderRoll", 0.0, 0.0, 0.0, 0, 0, 1, left ? -0.3142 : -1.3265, left ? 1.3265 : 0.3142},
        {"ElbowYaw", 0.105, s * 0.015, 0.0, 1, 0, 0, -2.0857, 2.0857},
        {"ElbowRoll", 0.0, 0.0, 0.0, 0, 0, 1, left ? -1.5446 : 0.0349, left ? -0.0349 : 1.5446},
        {"WristYaw", 0.05595, 0.0, 0.0, 1, 0, 0, -1.8238, 1.8238},
    };
    const uint32_t first = b.chain.n_joints;
    for (int k = 0; k < 5; ++k) {
        ssm_joint& j = b.chain.joints[b.chain.n_joints];
        j.parent = k == 0 ? SSM_NO_INDEX : b.chain.n_joints - 1;
        j.type = SSM_JOINT_REVOLUTE;
        identity(j.origin_rot);
        j.origin_xyz_m[0] = js[k].ox;
        j.origin_xyz_m[1] = js[k].oy;
        j.origin_xyz_m[2] = js[k].oz;
        j.axis[0] = js[k].ax;
        j.axis[1] = js[k].ay;
        j.axis[2] = js[k].az;
        j.lower = js[k].lower;
        j.upper = js[k].upper;
        b.joint_names.push_back(std::string(side) + js[k].name);
        ++b.chain.n_joints;
    }
    // Keypoints: end effector (after the wrist yaw, offset HandOffsetX/Z),
    // wrist (origin of the wrist yaw joint), elbow (origin of the elbow yaw joint).
    struct Kp {
        const char* name;
        uint32_t joint;
        double x, y, z;
        double r_compen;
    };
    const Kp kps[3] = {{"end_effector", first + 4, 0.05775, 0.0, -0.01231, 0.06},
                       {"wrist", first + 4, 0.0, 0.0, 0.0, 0.05},
                       {"elbow", first + 2, 0.0, 0.0, 0.0, 0.06}};
    for (const Kp& k : kps) {
        ssm_chain_keypoint& c = b.chain.keypoints[b.chain.n_keypoints++];
        c.joint = k.joint;
        c.reserved = 0;
        c.offset_m[0] = k.x;
        c.offset_m[1] = k.y;
        c.offset_m[2] = k.z;
        b.keypoint_names.push_back(prefix + k.name);
        b.r_compen_m.push_back(k.r_compen);
    }
}

}  // namespace

BuiltinChain builtin_chain(const std::string& name) {
    BuiltinChain b{};
    b.chain.struct_size = sizeof(ssm_chain);
    identity(b.chain.base_rot);
    if (name == "nao_left_arm") {
        add_arm(b, true, "");
    } else if (name == "nao_right_arm") {
        add_arm(b, false, "");
    } else if (name == "nao_arms") {
        add_arm(b, true, "l_");
        add_arm(b, false, "r_");
    } else {
        throw std::invalid_argument("unknown built-in chain '" + name + "' (nao_left_arm, nao_right_arm, nao_arms)");
    }
    ssm_config_error e;
    ssm_config_error_init(&e);
    if (ssm_chain_validate(&b.chain, &e) != SSM_OK)
        throw std::logic_error(std::string("built-in chain refused by the kernel: ") + ssm_field_name(e.field));
    return b;
}

std::vector<std::string> builtin_chain_names() { return {"nao_left_arm", "nao_right_arm", "nao_arms"}; }

Eigen::Vector3d nao_shoulder(bool left) {
    return Eigen::Vector3d(0.0, (left ? 1.0 : -1.0) * kShoulderOffsetY, kShoulderOffsetZ);
}

}  // namespace ssm::robots
