// Implements: REQ-SIM-001
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/body.hpp"

#include "ssm/model/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ssm::sim {

const std::vector<std::string>& coco18_names() { return model::coco18_names(); }

namespace {
using V = Eigen::Vector3d;

// Two-link limb from `root` towards `target`: the far joint reaches the
// target when it can (else it points at it, fully stretched); the middle
// joint bends towards `bend` (a direction). Returns {middle, end}.
std::pair<V, V> two_link(const V& root, const V& target, double l1, double l2, const V& bend) {
    V u = target - root;
    double dist = u.norm();
    if (dist < 1e-9) {
        u = -V::UnitZ();
        dist = 1e-9;
    }
    u /= dist;
    const double D = std::clamp(dist, std::abs(l1 - l2) + 1e-6, l1 + l2 - 1e-6);
    V w = bend - u * bend.dot(u);
    if (w.norm() < 1e-9) w = u.unitOrthogonal();
    w.normalize();
    const double ca = std::clamp((l1 * l1 + D * D - l2 * l2) / (2 * l1 * D), -1.0, 1.0);
    const V mid = root + l1 * (ca * u + std::sqrt(1 - ca * ca) * w);
    const V end = root + D * u;
    return {mid, end};
}
}  // namespace

Body human_body(const HumanDims& d, const HumanPose& p, double floor_z) {
    const double H = d.stature;
    const V f(std::cos(p.yaw), std::sin(p.yaw), 0.0);  // forward
    const V l(-f.y(), f.x(), 0.0);                      // left
    const V up = V::UnitZ();
    const V ground(p.x, p.y, floor_z);
    // Legs: ankles stay on the floor, the pelvis comes down by `crouch` and the knees bend forward.
    const double hip_h = d.hip_height * H - std::clamp(p.crouch, 0.0, 0.4);
    const V pelvis = ground + up * hip_h;
    const V hip_r = pelvis - l * (0.25 * d.hip_width * H), hip_l = pelvis + l * (0.25 * d.hip_width * H);
    const double thigh = (d.hip_height - d.knee_height) * H, shank = (d.knee_height - d.ankle_height) * H;
    const V ankle_r = ground - l * (0.25 * d.hip_width * H) + up * (d.ankle_height * H);
    const V ankle_l = ground + l * (0.25 * d.hip_width * H) + up * (d.ankle_height * H);
    const V knee_r = two_link(hip_r, ankle_r, thigh, shank, f).first;
    const V knee_l = two_link(hip_l, ankle_l, thigh, shank, f).first;
    // Trunk, neck and head rotate by `lean` about the hip axis (l).
    const double cl = std::cos(p.lean), sl = std::sin(p.lean);
    auto trunk = [&](double fwd, double side, double height_above_pelvis) {
        // point of the upright trunk at (forward, left, up) from the pelvis, leaned
        return V(pelvis + l * side + f * (fwd * cl + height_above_pelvis * sl) + up * (height_above_pelvis * cl - fwd * sl));
    };
    const double sh = (d.shoulder_height - d.hip_height) * H;  // pelvis to shoulders
    const double half_sh = 0.5 * d.shoulder_width * H - 0.04;  // shoulder joint centres inside the acromia
    const V sh_r = trunk(0, -half_sh, sh), sh_l = trunk(0, half_sh, sh);
    const V neck = trunk(0, 0, sh + 0.02);
    const double eye = (d.eye_height - d.hip_height) * H;
    const V head_lo = trunk(0.0, 0, eye - 0.07), head_hi = trunk(0.0, 0, eye + 0.04);
    const V nose = trunk(d.r_head + 0.01, 0, eye - 0.03);
    const V eye_r = trunk(d.r_head - 0.01, -0.032, eye), eye_l = trunk(d.r_head - 0.01, 0.032, eye);
    const V ear_r = trunk(-0.01, -(d.r_head - 0.01), eye - 0.02), ear_l = trunk(-0.01, d.r_head - 0.01, eye - 0.02);
    // Arms: hanging rest target below the shoulder, blended towards the reach target.
    const double ua = d.upper_arm * H, fa = d.forearm * H, hand = d.hand * H;
    auto arm = [&](const V& shoulder, double side, double s, const V& target) {
        const V rest = shoulder + (ua + fa) * (-up * 0.97 + l * (side * 0.1) + f * 0.2).normalized();
        const V tgt = rest + std::clamp(s, 0.0, 1.0) * (target - rest);
        const auto [elbow, wrist] = two_link(shoulder, tgt, ua, fa, -up - f * 0.3 + l * (side * 0.3));
        const V tip = wrist + hand * (wrist - elbow).normalized();
        return std::array<V, 3>{elbow, wrist, tip};
    };
    const auto ar = arm(sh_r, -1, p.reach_r, p.target_r), al = arm(sh_l, 1, p.reach_l, p.target_l);
    const V toe_r = ankle_r + f * (d.foot * H * 0.75) - up * (d.ankle_height * H * 0.6);
    const V toe_l = ankle_l + f * (d.foot * H * 0.75) - up * (d.ankle_height * H * 0.6);

    Body b;
    b.keypoints.assign(kCocoCount, V::Zero());
    b.keypoints[kNose] = nose;
    b.keypoints[kNeck] = neck;
    b.keypoints[kRShoulder] = sh_r;
    b.keypoints[kRElbow] = ar[0];
    b.keypoints[kRWrist] = ar[1];
    b.keypoints[kLShoulder] = sh_l;
    b.keypoints[kLElbow] = al[0];
    b.keypoints[kLWrist] = al[1];
    b.keypoints[kRHip] = hip_r;
    b.keypoints[kRKnee] = knee_r;
    b.keypoints[kRAnkle] = ankle_r;
    b.keypoints[kLHip] = hip_l;
    b.keypoints[kLKnee] = knee_l;
    b.keypoints[kLAnkle] = ankle_l;
    b.keypoints[kREye] = eye_r;
    b.keypoints[kLEye] = eye_l;
    b.keypoints[kREar] = ear_r;
    b.keypoints[kLEar] = ear_l;
    auto add = [&](const V& a, const V& c, double r, int ka, int kb, const char* name) {
        b.parts.push_back({Capsule{a, c, r}, ka, kb, name});
    };
    add(head_lo, head_hi, d.r_head, -1, -1, "head");
    add(neck, head_lo, d.r_neck, kNeck, -1, "neck");
    const V chest_r = trunk(0, -0.08, sh - 0.06), chest_l = trunk(0, 0.08, sh - 0.06);
    const V belly_r = trunk(0, -0.08, 0.06), belly_l = trunk(0, 0.08, 0.06);
    add(belly_r, chest_r, d.r_trunk, -1, -1, "trunk_r");
    add(belly_l, chest_l, d.r_trunk, -1, -1, "trunk_l");
    add(sh_r, sh_l, 0.06, kRShoulder, kLShoulder, "shoulders");
    add(hip_r, hip_l, d.r_trunk, kRHip, kLHip, "pelvis");
    add(sh_r, ar[0], d.r_upper_arm, kRShoulder, kRElbow, "r_upper_arm");
    add(ar[0], ar[1], d.r_forearm, kRElbow, kRWrist, "r_forearm");
    add(ar[1], ar[2], d.r_hand, kRWrist, -1, "r_hand");
    add(sh_l, al[0], d.r_upper_arm, kLShoulder, kLElbow, "l_upper_arm");
    add(al[0], al[1], d.r_forearm, kLElbow, kLWrist, "l_forearm");
    add(al[1], al[2], d.r_hand, kLWrist, -1, "l_hand");
    add(hip_r, knee_r, d.r_thigh, kRHip, kRKnee, "r_thigh");
    add(knee_r, ankle_r, d.r_shank, kRKnee, kRAnkle, "r_shank");
    add(ankle_r, toe_r, d.r_foot, kRAnkle, -1, "r_foot");
    add(hip_l, knee_l, d.r_thigh, kLHip, kLKnee, "l_thigh");
    add(knee_l, ankle_l, d.r_shank, kLKnee, kLAnkle, "l_shank");
    add(ankle_l, toe_l, d.r_foot, kLAnkle, -1, "l_foot");
    return b;
}

Body nao_left_arm_body(const std::vector<Eigen::Vector3d>& kp) { return nao_arm_body(kp, true); }

Body nao_arm_body(const std::vector<Eigen::Vector3d>& kp, bool left) {
    Body b;
    b.keypoints = kp;
    const V shoulder(0.0, left ? 0.098 : -0.098, 0.100);
    const V ee = kp.at(0), wrist = kp.at(1), elbow = kp.at(2);
    V dir = ee - wrist;
    if (dir.norm() > 1e-9) dir.normalize();
    b.parts.push_back({Capsule{shoulder, elbow, 0.035}, -1, 2, "upper_arm"});
    b.parts.push_back({Capsule{elbow, wrist, 0.03}, 2, 1, "forearm"});
    b.parts.push_back({Capsule{wrist, ee + 0.02 * dir, 0.03}, 1, 0, "hand"});
    return b;
}

bool nao_chain_body(const std::string& chain, const std::vector<Eigen::Vector3d>& kp, Body& out) {
    if (chain == "nao_left_arm" || chain == "nao_right_arm") {
        if (kp.size() != 3) return false;
        out = nao_arm_body(kp, chain == "nao_left_arm");
        return true;
    }
    if (chain == "nao_arms") {  // l_ then r_ keypoints, three each
        if (kp.size() != 6) return false;
        const Body l = nao_arm_body({kp[0], kp[1], kp[2]}, true), r = nao_arm_body({kp[3], kp[4], kp[5]}, false);
        out.keypoints = kp;
        out.parts = l.parts;
        for (Part p : r.parts) {
            p.kp_a = p.kp_a < 0 ? -1 : p.kp_a + 3;
            p.kp_b = p.kp_b < 0 ? -1 : p.kp_b + 3;
            out.parts.push_back(p);
        }
        return true;
    }
    return false;
}

double body_distance(const Body& a, const Body& b) {
    double best = std::numeric_limits<double>::infinity();
    for (const Part& x : a.parts)
        for (const Part& y : b.parts) best = std::min(best, capsule_distance(x.c, y.c));
    return best;
}

}  // namespace ssm::sim
