// libFuzzer target: the monitor step on arbitrary inputs and timestamps.
// Invariants: never NORMAL (nor REDUCED) on a non-finite input; speed matches
// mode; a fault always gives STOP; the decision is never less severe than
// the reference model's; the commanded mode is never less severe than the
// step's own data (raw_mode). Under the iso15066 speed policy (REQ-KER-071):
// the fraction is a level k/(n-1) (0 on a fault), the mode reads it, and the
// reference model finds no pair inside the commanded level's thresholds.
// With the reachability bound on (REQ-KER-072), a second monitor with twice
// the reach speed is never less severe, and the reference model keeps its own
// tracks (of the accepted steps) for the comparisons; under manual restart
// after a fault it cannot tell which steps were accepted, and the comparisons
// skip the steps that used the bound.
// With the robot's speed toward the person (REQ-KER-073) the reference model
// takes each present keypoint's directed column with phi computed exactly.
// Verifies: REQ-KER-020, REQ-KER-021, REQ-KER-071, REQ-KER-072, REQ-KER-073, INV-02, INV-06, INV-07, INV-08, INV-10
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ssm/reference/reference_model.hpp"
#include "byte_reader.hpp"
#include "ssm/ssm.h"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ssm_fuzz::ByteReader in(data, size);
    static ssm_config c;
    ssm_config_init(&c);
    c.n_human = 1 + in.below(SSM_MAX_HUMAN_TYPES);
    c.n_robot = 1 + in.below(8);
    for (uint32_t i = 0; i < c.n_human; ++i) { c.h_s_m[i] = in.sane(0, 0.3); c.h_compen_m[i] = in.sane(0, 0.3); }
    for (uint32_t j = 0; j < c.n_robot; ++j) { c.r_s_m[j] = in.sane(0, 0.3); c.r_compen_m[j] = in.sane(0, 0.1); }
    c.s_p_m = in.sane(0, 0.5);
    c.s_p_red_m = c.s_p_m + in.sane(0, 0.5);
    c.hysteresis_m = (in.u8() & 1u) ? in.sane(0, 0.1) : 0.0;
    c.hold_s = (in.u8() & 1u) ? in.sane(0, 0.2) : 0.0;
    c.max_human_age_s = in.sane(0.01, 1);
    c.max_robot_age_s = in.sane(0.01, 1);
    c.min_confidence = in.sane(0, 1);
    c.restart = in.below(2);
    c.missing_policy = in.below(2);
    c.n_limbs = 0;
    for (uint32_t i = 1; i < c.n_human; ++i)
        if (in.u8() & 1u) c.limbs[c.n_limbs++] = ssm_limb{in.below(i), i, in.sane(0.01, 1)};
    const bool iso = (in.u8() & 3u) == 0u;
    if (iso) {
        c.speed_policy = SSM_SPEED_ISO15066;
        c.n_speed_levels = 2 + in.below(SSM_MAX_SPEED_LEVELS - 1);
        c.min_speed_fraction = (in.u8() & 1u) ? in.sane(0, 1) : 0.0;
        double sp = in.sane(0, 0.3);
        for (uint32_t k = 0; k < c.n_speed_levels; ++k) c.speed_s_p_m[k] = sp = sp + in.sane(0, 0.05);
        if (in.u8() & 1u) {  // the robot's speed toward the person (REQ-KER-073)
            c.directed_speed = 1;
            c.speed_v_r_m_s = in.sane(0.01, 2);
            double frac = 0.0;
            for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
                frac += in.sane(0, 1.0 / SSM_SPEED_DIRECTIONS);
                for (uint32_t k = 0; k < c.n_speed_levels; ++k) c.speed_s_p_dir_m[q][k] = frac * c.speed_s_p_m[k];
            }
        }
    }
    const bool reach = (in.u8() & 1u) != 0u;
    if (reach) {
        c.reach_speed_m_s = in.sane(0.1, 1.5);
        c.reach_gap_s = in.sane(0.01, 1);
    }
    if (ssm_config_validate(&c, nullptr) != SSM_OK) return 0;
    static ssm_monitor mon, faster;
    FUZZ_CHECK(ssm_monitor_init(&mon, &c, nullptr) == SSM_OK);
    static ssm_config c2;
    c2 = c;
    c2.reach_speed_m_s = 2.0 * c.reach_speed_m_s;
    FUZZ_CHECK(ssm_monitor_init(&faster, &c2, nullptr) == SSM_OK);

    static ssm_human_input h;
    static ssm_robot_input r;
    int64_t now = 1000000000;
    ref::Tracks tracks;
    bool tracks_known = true;
    const uint32_t steps = 1 + in.below(6);
    for (uint32_t s = 0; s < steps && !in.empty(); ++s) {
        std::memset(&h, 0, sizeof h);
        std::memset(&r, 0, sizeof r);
        h.struct_size = sizeof h;
        r.struct_size = sizeof r;
        now += int64_t(in.below(300000000)) - ((in.u8() % 16 == 0) ? 400000000 : 0);
        h.capture_ns = now - int64_t(in.below(600000000));
        r.capture_ns = now - int64_t(in.below(600000000));
        h.n_persons = in.below(SSM_MAX_PERSONS + 2);
        r.n_keypoints = (in.u8() % 32 == 0) ? in.below(9) : c.n_robot;
        bool nonfinite = false;
        r.has_velocity = (in.u8() % 16 == 0) ? in.below(3) : (in.u8() & 1u);
        for (uint32_t j = 0; j < c.n_robot; ++j) {
            r.kp[j] = {in.value(-1, 1), in.value(-1, 1), in.value(-1, 1)};
            nonfinite = nonfinite || !std::isfinite(r.kp[j].x_m) || !std::isfinite(r.kp[j].y_m) ||
                        !std::isfinite(r.kp[j].z_m);
            if (r.has_velocity == 1u) {
                r.v[j] = {in.value(-1, 1), in.value(-1, 1), in.value(-1, 1)};
                nonfinite = nonfinite || !std::isfinite(r.v[j].x_m) || !std::isfinite(r.v[j].y_m) ||
                            !std::isfinite(r.v[j].z_m);
            }
        }
        const uint32_t np = h.n_persons < SSM_MAX_PERSONS ? h.n_persons : SSM_MAX_PERSONS;
        for (uint32_t p = 0; p < np; ++p) {
            h.persons[p].id = in.below(4);  // 0 = untracked; a repeated id is an input fault
            for (uint32_t i = 0; i < c.n_human; ++i) {
                ssm_human_keypoint& k = h.persons[p].kp[i];
                k.p = {in.value(-2, 2), in.value(-2, 2), in.value(-2, 2)};
                k.confidence = in.value(0, 1);
                k.valid = (in.u8() % 8 == 0) ? in.below(3) : 1u;
                nonfinite = nonfinite || !std::isfinite(k.p.x_m) || !std::isfinite(k.p.y_m) ||
                            !std::isfinite(k.p.z_m) || !std::isfinite(k.confidence);
            }
        }
        ssm_decision d;
        d.struct_size = sizeof d;
        FUZZ_CHECK(ssm_monitor_step(&mon, &h, &r, now, &d) == SSM_OK);
        ssm_decision d2;
        d2.struct_size = sizeof d2;
        FUZZ_CHECK(ssm_monitor_step(&faster, &h, &r, now, &d2) == SSM_OK);
        FUZZ_CHECK(d2.raw_mode <= d.raw_mode && d2.faults == d.faults);
        const bool reach_unknown = (d.flags & SSM_FLAG_MISSING_REACH) != 0u && !tracks_known;
        FUZZ_CHECK(d.mode < SSM_MODE_COUNT);
        if (iso) {
            const double top = double(c.n_speed_levels - 1u);
            const double level = d.speed_fraction * top;
            const uint32_t k = uint32_t(std::lround(level));
            FUZZ_CHECK(d.speed_fraction >= 0.0 && d.speed_fraction <= 1.0 && std::fabs(level - k) < 1e-9);
            FUZZ_CHECK(d.speed_fraction == double(k) / top);
            FUZZ_CHECK((d.mode == SSM_MODE_STOP) == (k == 0u));
            FUZZ_CHECK((d.mode == SSM_MODE_NORMAL) == (k + 1u == c.n_speed_levels));
            FUZZ_CHECK(k == 0u || d.speed_fraction >= c.min_speed_fraction);
            if (d.faults == 0u && !reach_unknown) {
                // Never above the reference's level (no pair inside level k's thresholds).
                const ref::IsoLevel want = ref::decide_iso(c, h, r, &tracks);
                FUZZ_CHECK(k <= want.level || want.near_boundary);
            }
        } else {
            const double speed[] = {0.0, SSM_REDUCED_SPEED_FRACTION, 1.0};
            FUZZ_CHECK(d.speed_fraction == speed[d.mode]);
        }
        FUZZ_CHECK(d.mode <= d.raw_mode);
        if (nonfinite) FUZZ_CHECK(d.mode == SSM_MODE_STOP && (d.faults & SSM_FAULT_NONFINITE));
        if (d.faults != 0u) FUZZ_CHECK(d.mode == SSM_MODE_STOP);
        if (!iso && !reach_unknown) {
            const ref::Result want = ref::decide(c, h, r, &tracks);
            FUZZ_CHECK(d.raw_mode <= want.mode || d.faults != 0u);
            if (d.faults == 0u && !want.near_boundary) FUZZ_CHECK(d.raw_mode == want.mode);
        }
        if (c.restart == SSM_RESTART_MANUAL && d.faults != 0u) {
            tracks_known = false;  // a latched fault hides whether this step was accepted
        } else if (d.faults == 0u) {
            tracks.accept(c, h);
        }
        if (in.u8() % 16 == 0) {
            FUZZ_CHECK(ssm_monitor_reset(&mon) == SSM_OK);
            FUZZ_CHECK(ssm_monitor_reset(&faster) == SSM_OK);
            tracks.list.clear();
            tracks_known = true;
        }
    }
    return 0;
}
