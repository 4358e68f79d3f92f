// Implements: REQ-SIM-001
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/body.hpp"

#include "ssm/model/body.hpp"
#include "ssm/robots/robots.hpp"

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
    if (w.norm() < 1e-9)
        w = u.unitOrthogonal();
    w.normalize();
    const double ca = std::clamp((l1 * l1 + D * D - l2 * l2) / (2 * l1 * D), -1.0, 1.0);
    const V mid = root + l1 * (ca * u + std::sqrt(1 - ca * ca) * w);
    const V end = root + D * u;
    return {mid, end};
}
}  // namespace

namespace {
// The body's frame: forward and left of the person's yaw, the pelvis, and the
// trunk leaned by `lean` about the hip axis (l).
struct Frame {
    V f, l, up = V::UnitZ(), pelvis;
    double cl, sl;
    // The point of the upright trunk at (forward, left, up) from the pelvis, leaned.
    V trunk(double fwd, double side, double height_above_pelvis) const {
        return V(pelvis + l * side + f * (fwd * cl + height_above_pelvis * sl) +
                 up * (height_above_pelvis * cl - fwd * sl));
    }
};

// Every joint and surface point the keypoints and capsules are built from.
struct Skeleton {
    V hip_r, hip_l, knee_r, knee_l, ankle_r, ankle_l, toe_r, toe_l;
    V sh_r, sh_l, neck, head_lo, head_hi, nose, eye_r, eye_l, ear_r, ear_l;
    V chest_r, chest_l, belly_r, belly_l;
    std::array<V, 3> ar, al;  // elbow, wrist, hand tip
};

// Legs: ankles stay on the floor, the pelvis comes down by `crouch` and the knees bend forward.
void legs(const HumanDims& d, const Frame& fr, const V& ground, Skeleton& k) {
    const double H = d.stature;
    const V& l = fr.l;
    const V& up = fr.up;
    k.hip_r = fr.pelvis - l * (0.25 * d.hip_width * H);
    k.hip_l = fr.pelvis + l * (0.25 * d.hip_width * H);
    const double thigh = (d.hip_height - d.knee_height) * H, shank = (d.knee_height - d.ankle_height) * H;
    k.ankle_r = ground - l * (0.25 * d.hip_width * H) + up * (d.ankle_height * H);
    k.ankle_l = ground + l * (0.25 * d.hip_width * H) + up * (d.ankle_height * H);
    k.knee_r = two_link(k.hip_r, k.ankle_r, thigh, shank, fr.f).first;
    k.knee_l = two_link(k.hip_l, k.ankle_l, thigh, shank, fr.f).first;
    k.toe_r = k.ankle_r + fr.f * (d.foot * H * 0.75) - up * (d.ankle_height * H * 0.6);
    k.toe_l = k.ankle_l + fr.f * (d.foot * H * 0.75) - up * (d.ankle_height * H * 0.6);
}

// Trunk, neck and head (leaned with the trunk).
void upper_body(const HumanDims& d, const Frame& fr, Skeleton& k) {
    const double H = d.stature;
    const double sh = (d.shoulder_height - d.hip_height) * H;  // pelvis to shoulders
    const double half_sh = 0.5 * d.shoulder_width * H - 0.04;  // shoulder joint centres inside the acromia
    k.sh_r = fr.trunk(0, -half_sh, sh);
    k.sh_l = fr.trunk(0, half_sh, sh);
    k.neck = fr.trunk(0, 0, sh + 0.02);
    const double eye = (d.eye_height - d.hip_height) * H;
    k.head_lo = fr.trunk(0.0, 0, eye - 0.07);
    k.head_hi = fr.trunk(0.0, 0, eye + 0.04);
    k.nose = fr.trunk(d.r_head + 0.01, 0, eye - 0.03);
    k.eye_r = fr.trunk(d.r_head - 0.01, -0.032, eye);
    k.eye_l = fr.trunk(d.r_head - 0.01, 0.032, eye);
    k.ear_r = fr.trunk(-0.01, -(d.r_head - 0.01), eye - 0.02);
    k.ear_l = fr.trunk(-0.01, d.r_head - 0.01, eye - 0.02);
    k.chest_r = fr.trunk(0, -0.08, sh - 0.06);
    k.chest_l = fr.trunk(0, 0.08, sh - 0.06);
    k.belly_r = fr.trunk(0, -0.08, 0.06);
    k.belly_l = fr.trunk(0, 0.08, 0.06);
}

// Arms: hanging rest target below the shoulder, blended towards the reach target.
std::array<V, 3> arm(const HumanDims& d, const Frame& fr, const V& shoulder, double side, double s, const V& target) {
    const double H = d.stature;
    const double ua = d.upper_arm * H, fa = d.forearm * H, hand = d.hand * H;
    const V& up = fr.up;
    const V rest = shoulder + (ua + fa) * (-up * 0.97 + fr.l * (side * 0.1) + fr.f * 0.2).normalized();
    const V tgt = rest + std::clamp(s, 0.0, 1.0) * (target - rest);
    const auto [elbow, wrist] = two_link(shoulder, tgt, ua, fa, -up - fr.f * 0.3 + fr.l * (side * 0.3));
    const V tip = wrist + hand * (wrist - elbow).normalized();
    return std::array<V, 3>{elbow, wrist, tip};
}

std::vector<V> coco_keypoints(const Skeleton& k) {
    std::vector<V> kp(kCocoCount, V::Zero());
    kp[kNose] = k.nose;
    kp[kNeck] = k.neck;
    kp[kRShoulder] = k.sh_r;
    kp[kRElbow] = k.ar[0];
    kp[kRWrist] = k.ar[1];
    kp[kLShoulder] = k.sh_l;
    kp[kLElbow] = k.al[0];
    kp[kLWrist] = k.al[1];
    kp[kRHip] = k.hip_r;
    kp[kRKnee] = k.knee_r;
    kp[kRAnkle] = k.ankle_r;
    kp[kLHip] = k.hip_l;
    kp[kLKnee] = k.knee_l;
    kp[kLAnkle] = k.ankle_l;
    kp[kREye] = k.eye_r;
    kp[kLEye] = k.eye_l;
    kp[kREar] = k.ear_r;
    kp[kLEar] = k.ear_l;
    return kp;
}

std::vector<Part> capsules(const HumanDims& d, const Skeleton& k) {
    std::vector<Part> parts;
    auto add = [&](const V& a, const V& c, double r, int ka, int kb, const char* name) {
        parts.push_back({Capsule{a, c, r}, ka, kb, name});
    };
    add(k.head_lo, k.head_hi, d.r_head, -1, -1, "head");
    add(k.neck, k.head_lo, d.r_neck, kNeck, -1, "neck");
    add(k.belly_r, k.chest_r, d.r_trunk, -1, -1, "trunk_r");
    add(k.belly_l, k.chest_l, d.r_trunk, -1, -1, "trunk_l");
    add(k.sh_r, k.sh_l, 0.06, kRShoulder, kLShoulder, "shoulders");
    add(k.hip_r, k.hip_l, d.r_trunk, kRHip, kLHip, "pelvis");
    add(k.sh_r, k.ar[0], d.r_upper_arm, kRShoulder, kRElbow, "r_upper_arm");
    add(k.ar[0], k.ar[1], d.r_forearm, kRElbow, kRWrist, "r_forearm");
    add(k.ar[1], k.ar[2], d.r_hand, kRWrist, -1, "r_hand");
    add(k.sh_l, k.al[0], d.r_upper_arm, kLShoulder, kLElbow, "l_upper_arm");
    add(k.al[0], k.al[1], d.r_forearm, kLElbow, kLWrist, "l_forearm");
    add(k.al[1], k.al[2], d.r_hand, kLWrist, -1, "l_hand");
    add(k.hip_r, k.knee_r, d.r_thigh, kRHip, kRKnee, "r_thigh");
    add(k.knee_r, k.ankle_r, d.r_shank, kRKnee, kRAnkle, "r_shank");
    add(k.ankle_r, k.toe_r, d.r_foot, kRAnkle, -1, "r_foot");
    add(k.hip_l, k.knee_l, d.r_thigh, kLHip, kLKnee, "l_thigh");
    add(k.knee_l, k.ankle_l, d.r_shank, kLKnee, kLAnkle, "l_shank");
    add(k.ankle_l, k.toe_l, d.r_foot, kLAnkle, -1, "l_foot");
    return parts;
}
}  // namespace

Body human_body(const HumanDims& d, const HumanPose& p, double floor_z) {
    Frame fr;
    fr.f = V(std::cos(p.yaw), std::sin(p.yaw), 0.0);  // forward
    fr.l = V(-fr.f.y(), fr.f.x(), 0.0);               // left
    const V ground(p.x, p.y, floor_z);
    const double hip_h = d.hip_height * d.stature - std::clamp(p.crouch, 0.0, 0.4);
    fr.pelvis = ground + fr.up * hip_h;
    fr.cl = std::cos(p.lean);
    fr.sl = std::sin(p.lean);
    Skeleton k;
    legs(d, fr, ground, k);
    upper_body(d, fr, k);
    k.ar = arm(d, fr, k.sh_r, -1, p.reach_r, p.target_r);
    k.al = arm(d, fr, k.sh_l, 1, p.reach_l, p.target_l);
    Body b;
    b.keypoints = coco_keypoints(k);
    b.parts = capsules(d, k);
    return b;
}

Body nao_left_arm_body(const std::vector<Eigen::Vector3d>& kp) { return nao_arm_body(kp, true); }

Body nao_arm_body(const std::vector<Eigen::Vector3d>& kp, bool left) {
    Body b;
    b.keypoints = kp;
    const V shoulder = robots::nao_shoulder(left);
    const V ee = kp.at(0), wrist = kp.at(1), elbow = kp.at(2);
    V dir = ee - wrist;
    if (dir.norm() > 1e-9)
        dir.normalize();
    b.parts.push_back({Capsule{shoulder, elbow, 0.035}, -1, 2, "upper_arm"});
    b.parts.push_back({Capsule{elbow, wrist, 0.03}, 2, 1, "forearm"});
    b.parts.push_back({Capsule{wrist, ee + 0.02 * dir, 0.03}, 1, 0, "hand"});
    return b;
}

bool nao_chain_body(const std::string& chain, const std::vector<Eigen::Vector3d>& kp, Body& out) {
    if (chain == "nao_left_arm" || chain == "nao_right_arm") {
        if (kp.size() != 3)
            return false;
        out = nao_arm_body(kp, chain == "nao_left_arm");
        return true;
    }
    if (chain == "nao_arms") {  // l_ then r_ keypoints, three each
        if (kp.size() != 6)
            return false;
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
        for (const Part& y : b.parts)
            best = std::min(best, capsule_distance(x.c, y.c));
    return best;
}

}  // namespace ssm::sim
