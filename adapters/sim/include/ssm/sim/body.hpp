// Bodies made of capsules: a human with COCO-18 keypoints (segment lengths as
// fractions of stature after Drillis and Contini, as tabulated by Winter,
// "Biomechanics and Motor Control of Human Movement", 4th ed., Fig. 4.1;
// radii are estimates from typical body breadths, see spec/simulation.md),
// and the Nao left arm from its published link lengths. Used by
// `ssm simulate`, by the ground truth of `ssm replay` and by `ssm compensate`.
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ssm/sim/geometry.hpp"

namespace ssm::sim {

// COCO-18 order (the cell configuration's COCO18 set).
enum Coco : int {
    kNose,
    kNeck,
    kRShoulder,
    kRElbow,
    kRWrist,
    kLShoulder,
    kLElbow,
    kLWrist,
    kRHip,
    kRKnee,
    kRAnkle,
    kLHip,
    kLKnee,
    kLAnkle,
    kREye,
    kLEye,
    kREar,
    kLEar,
    kCocoCount
};
const std::vector<std::string>& coco18_names();

struct HumanDims {
    double stature = 1.75;  // m; lengths below are fractions of it
    // Segment lengths (fractions of stature, Winter Fig. 4.1).
    double hip_height = 0.530, knee_height = 0.285, ankle_height = 0.039, shoulder_height = 0.818;
    double upper_arm = 0.186, forearm = 0.146, hand = 0.108, foot = 0.152;
    double shoulder_width = 0.259, hip_width = 0.191;  // biacromial; hip breadth (joints at half of it)
    double eye_height = 0.936;
    // Radii (m), estimates: head 0.095 (breadth ~0.155, length ~0.195), neck 0.055,
    // trunk two capsules of 0.11, upper arm 0.045, forearm 0.037, hand 0.035,
    // thigh 0.075, shank 0.05, foot 0.035.
    double r_head = 0.095, r_neck = 0.055, r_trunk = 0.11, r_upper_arm = 0.045, r_forearm = 0.037, r_hand = 0.035,
           r_thigh = 0.075, r_shank = 0.05, r_foot = 0.035;
};

// A pose: where the person stands and what they do. World frame = robot frame
// (x forward from the robot, y left, z up), floor at `floor_z`.
struct HumanPose {
    double x = 1.5, y = 0.0;          // point on the floor below the pelvis
    double yaw = 3.14159265358979;    // facing direction (pi: facing the robot at the origin along -x)
    double lean = 0;                  // forward bend of the trunk at the hips, rad
    double crouch = 0;                // pelvis lowered by this (knees bend), m
    double reach_r = 0, reach_l = 0;  // 0 = arm hanging, 1 = wrist at the reach target
    Eigen::Vector3d target_r = Eigen::Vector3d::Zero(), target_l = Eigen::Vector3d::Zero();  // world
};

// One capsule of a body and the keypoints at its two ends (a keypoint index,
// or -1 for a point that is not a keypoint, such as a fingertip).
struct Part {
    Capsule c;
    int kp_a = -1, kp_b = -1;
    std::string name;
};
struct Body {
    std::vector<Eigen::Vector3d> keypoints;  // COCO-18 order for a human
    std::vector<Part> parts;
};

Body human_body(const HumanDims& d, const HumanPose& p, double floor_z);

// The Nao left arm (link lengths of the Aldebaran documentation: shoulder at
// (0, 98, 100) mm, upper arm 105 mm, forearm 55.95 mm, hand offset 57.75 mm);
// radii are estimates from the shell (upper arm 0.035, forearm 0.03, hand
// 0.03, fingers reaching 0.02 m past the end effector keypoint). Keypoints in
// the chain's order: end_effector, wrist, elbow; `kp` gives their positions.
Body nao_left_arm_body(const std::vector<Eigen::Vector3d>& kp);
// The same for either arm (the right arm's shoulder at y = -98 mm).
Body nao_arm_body(const std::vector<Eigen::Vector3d>& kp, bool left);
// The geometry of a built-in chain's arms (nao_left_arm, nao_right_arm,
// nao_arms) from its keypoints in chain order; false for another chain.
bool nao_chain_body(const std::string& chain, const std::vector<Eigen::Vector3d>& kp, Body& out);

// Smallest surface distance between any part of `a` and any part of `b`.
double body_distance(const Body& a, const Body& b);

}  // namespace ssm::sim
