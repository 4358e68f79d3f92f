// libFuzzer target: kinematic chains and joint steps.
// Invariants: a chain either validates or names a field; forward kinematics of
// a valid chain gives finite keypoints no farther from the base than the sum
// of its translations, offsets and prismatic travel; a joint step with a value
// outside its limits (or non-finite) is STOP with SSM_FAULT_JOINT, and never
// NORMAL; speed matches mode.
// Verifies: REQ-KER-050, REQ-KER-051, REQ-KER-052
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "byte_reader.hpp"
#include "ssm/ssm.h"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ssm_fuzz::ByteReader in(data, size);
    static ssm_chain c;
    std::memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    const bool wild = (in.u8() & 3u) == 0u;
    auto v = [&](double lo, double hi) { return wild ? in.value(lo, hi) : in.sane(lo, hi); };
    // Base: identity or a rotation about z.
    const double a = in.sane(-3.2, 3.2);
    c.base_rot[0] = std::cos(a); c.base_rot[1] = -std::sin(a); c.base_rot[3] = std::sin(a); c.base_rot[4] = std::cos(a);
    c.base_rot[8] = 1.0;
    for (double& t : c.base_xyz_m) t = v(-1, 1);
    c.n_joints = in.below(18);
    double reach = std::fabs(c.base_xyz_m[0]) + std::fabs(c.base_xyz_m[1]) + std::fabs(c.base_xyz_m[2]);
    for (uint32_t k = 0; k < SSM_MAX_JOINTS; ++k) {
        ssm_joint& j = c.joints[k];
        j.parent = (in.u8() % 5 == 0 || k == 0) ? SSM_NO_INDEX : in.below(k + 1);
        j.type = in.below(3) == 2 ? (in.u8() & 1u ? SSM_JOINT_PRISMATIC : 7u) : SSM_JOINT_REVOLUTE;
        j.origin_rot[0] = j.origin_rot[4] = j.origin_rot[8] = 1.0;
        if (in.u8() % 8 == 0) j.origin_rot[in.below(9)] = v(-1, 1);
        for (double& t : j.origin_xyz_m) t = v(-0.5, 0.5);
        const uint32_t ax = in.below(3);
        j.axis[ax] = (in.u8() & 1u) ? 1.0 : -1.0;
        if (in.u8() % 16 == 0) j.axis[(ax + 1) % 3] = v(-1, 1);
        j.lower = v(-4, 0);
        j.upper = v(0, 4);
    }
    c.n_keypoints = 1 + in.below(8);
    for (uint32_t k = 0; k < c.n_keypoints; ++k) {
        c.keypoints[k].joint = in.u8() % 6 == 0 ? SSM_NO_INDEX : in.below(c.n_joints + 1);
        for (double& t : c.keypoints[k].offset_m) t = v(-0.3, 0.3);
    }
    ssm_config_error e;
    ssm_config_error_init(&e);
    const ssm_status st = ssm_chain_validate(&c, &e);
    if (st != SSM_OK) {
        FUZZ_CHECK(e.field != SSM_FIELD_NONE && e.reason != SSM_REASON_NONE);
        return 0;
    }
    double q[SSM_MAX_JOINTS];
    for (uint32_t k = 0; k < c.n_joints; ++k) {
        q[k] = in.value(c.joints[k].lower, c.joints[k].upper);
        const ssm_joint& j = c.joints[k];
        reach += std::fabs(j.origin_xyz_m[0]) + std::fabs(j.origin_xyz_m[1]) + std::fabs(j.origin_xyz_m[2]);
        if (j.type == SSM_JOINT_PRISMATIC) reach += std::max(std::fabs(j.lower), std::fabs(j.upper));
    }
    double max_off = 0;
    for (uint32_t k = 0; k < c.n_keypoints; ++k)
        max_off = std::max(max_off, std::fabs(c.keypoints[k].offset_m[0]) + std::fabs(c.keypoints[k].offset_m[1]) +
                                        std::fabs(c.keypoints[k].offset_m[2]));
    bool in_limits = true;
    for (uint32_t k = 0; k < c.n_joints; ++k)
        in_limits = in_limits && std::isfinite(q[k]) && q[k] >= c.joints[k].lower && q[k] <= c.joints[k].upper;
    ssm_vec3 out[SSM_MAX_ROBOT_KEYPOINTS];
    if (in_limits) {
        FUZZ_CHECK(ssm_chain_forward(&c, q, c.n_joints, out, SSM_MAX_ROBOT_KEYPOINTS) == SSM_OK);
        for (uint32_t k = 0; k < c.n_keypoints; ++k) {
            FUZZ_CHECK(std::isfinite(out[k].x_m) && std::isfinite(out[k].y_m) && std::isfinite(out[k].z_m));
            const double n = std::sqrt(out[k].x_m * out[k].x_m + out[k].y_m * out[k].y_m + out[k].z_m * out[k].z_m);
            FUZZ_CHECK(n <= reach + max_off + 1e-9);
        }
    }
    // A joint step with a person far away.
    static ssm_monitor mon;
    ssm_config cfg;
    ssm_config_init(&cfg);
    cfg.n_human = 1;
    cfg.n_robot = c.n_keypoints;
    cfg.s_p_m = 0.05;
    cfg.s_p_red_m = 0.2;
    cfg.restart = SSM_RESTART_AUTOMATIC;
    FUZZ_CHECK(ssm_monitor_init(&mon, &cfg, nullptr) == SSM_OK);
    FUZZ_CHECK(ssm_monitor_set_chain(&mon, &c, nullptr) == SSM_OK);
    static ssm_human_input h;
    std::memset(&h, 0, sizeof h);
    h.struct_size = sizeof h;
    h.capture_ns = 1000;
    h.n_persons = 1;
    h.persons[0].kp[0] = {{90.0, 90.0, 90.0}, 1.0, 1, 0};
    static ssm_joint_input ji;
    std::memset(&ji, 0, sizeof ji);
    ji.struct_size = sizeof ji;
    ji.capture_ns = 1000;
    ji.n_joints = c.n_joints;
    for (uint32_t k = 0; k < c.n_joints; ++k) ji.q[k] = q[k];
    ssm_decision d;
    d.struct_size = sizeof d;
    FUZZ_CHECK(ssm_monitor_step_joints(&mon, &h, &ji, 1000, &d) == SSM_OK);
    const double speed[] = {0.0, SSM_REDUCED_SPEED_FRACTION, 1.0};
    FUZZ_CHECK(d.speed_fraction == speed[d.mode]);
    if (!in_limits) FUZZ_CHECK(d.mode == SSM_MODE_STOP && (d.faults & SSM_FAULT_JOINT));
    else FUZZ_CHECK((d.faults & SSM_FAULT_JOINT) == 0u);
    return 0;
}
