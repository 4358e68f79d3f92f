// The paper's cell (Svarny et al., Tables I-IV) as a kernel configuration,
// for tests. COCO-18 human types, Nao end effector / wrist / elbow.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstring>

#include "ssm/ssm.h"

namespace ssm_test {

enum Coco : unsigned {
    kNose = 0, kNeck, kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist, kRHip, kRKnee,
    kRAnkle, kLHip, kLKnee, kLAnkle, kREye, kLEye, kREar, kLEar, kCocoCount
};
enum Robot : unsigned { kEndEffector = 0, kRobotWrist, kRobotElbow, kRobotCount };

// Table I human compensation, COCO-18 order.
inline const double kHCompen[kCocoCount] = {0.10, 0.25, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.0,
                                            0.0,  0.0,  0.0,  0.0,  0.0,  0.10, 0.10, 0.10, 0.10};
inline const double kRCompen[kRobotCount] = {0.06, 0.05, 0.06};

// COCO limbs (domain.md section 3) with generous adult upper bounds (m).
struct LimbDef { unsigned a, b; double len; };
inline const LimbDef kCocoLimbs[17] = {
    {1, 2, 0.30}, {1, 5, 0.30}, {2, 3, 0.40}, {3, 4, 0.35}, {5, 6, 0.40}, {6, 7, 0.35},
    {1, 8, 0.70}, {8, 9, 0.55}, {9, 10, 0.55}, {1, 11, 0.70}, {11, 12, 0.55}, {12, 13, 0.55},
    {1, 0, 0.30}, {0, 14, 0.08}, {14, 16, 0.15}, {0, 15, 0.08}, {15, 17, 0.15}};

inline bool is_head(unsigned i) {
    return i == kNose || i == kNeck || i == kREye || i == kLEye || i == kREar || i == kLEar;
}

// scenario 'A', 'B' (head h_s += 0.15) or 'C' (B plus end effector r_s += 0.10).
inline ssm_config paper_config(char scenario = 'A') {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = kCocoCount;
    c.n_robot = kRobotCount;
    for (unsigned i = 0; i < kCocoCount; ++i) {
        c.h_compen_m[i] = kHCompen[i];
        c.h_s_m[i] = (scenario != 'A' && is_head(i)) ? 0.15 : 0.0;
    }
    for (unsigned j = 0; j < kRobotCount; ++j) {
        c.r_compen_m[j] = kRCompen[j];
        c.r_s_m[j] = 0.0;
    }
    if (scenario == 'C') {
        c.r_s_m[kEndEffector] = 0.10;
    }
    c.s_p_m = 0.05;
    c.s_p_red_m = 0.20;
    c.max_human_age_s = 0.5;
    c.max_robot_age_s = 0.5;
    c.min_confidence = 0.1;
    c.restart = SSM_RESTART_AUTOMATIC;
    c.n_limbs = 17;
    for (unsigned k = 0; k < 17; ++k) {
        c.limbs[k].a = kCocoLimbs[k].a;
        c.limbs[k].b = kCocoLimbs[k].b;
        c.limbs[k].max_length_m = kCocoLimbs[k].len;
    }
    return c;
}

inline ssm_human_input empty_human(long long t_ns) {
    ssm_human_input h;
    std::memset(&h, 0, sizeof h);
    h.struct_size = sizeof h;
    h.capture_ns = t_ns;
    return h;
}

inline ssm_robot_input robot_at(long long t_ns, unsigned n, double x, double y, double z) {
    ssm_robot_input r;
    std::memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    r.capture_ns = t_ns;
    r.n_keypoints = n;
    for (unsigned j = 0; j < n; ++j) {
        r.kp[j].x_m = x + 0.05 * j;
        r.kp[j].y_m = y;
        r.kp[j].z_m = z;
    }
    return r;
}

// A person with every keypoint of `n` types present at `pos` + small spread.
inline void place_person(ssm_human_input& h, unsigned p, unsigned n, double x, double y, double z) {
    for (unsigned i = 0; i < n; ++i) {
        ssm_human_keypoint& k = h.persons[p].kp[i];
        k.p.x_m = x;
        k.p.y_m = y + 0.01 * i;
        k.p.z_m = z;
        k.confidence = 0.9;
        k.valid = 1;
    }
    if (h.n_persons < p + 1) h.n_persons = p + 1;
}

inline ssm_decision blank_decision() {
    ssm_decision d;
    std::memset(&d, 0xAB, sizeof d);
    d.struct_size = sizeof d;
    return d;
}

}  // namespace ssm_test
