// libFuzzer target: configuration validation and separation matrices.
// Invariants: a configuration either validates or is refused with a named
// field; a refused one never yields a running monitor; a valid one gives
// finite, ordered thresholds within the documented range.
// Verifies: REQ-KER-001, REQ-KER-003, REQ-KER-030, INV-01
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "byte_reader.hpp"
#include "ssm/ssm.h"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ssm_fuzz::ByteReader in(data, size);
    static ssm_config c;
    ssm_config_init(&c);
    const uint8_t mode = in.u8();
    if (mode % 17 == 0) c.struct_size = in.u32();
    if (mode % 19 == 0) c.abi_version = in.u32();
    c.n_human = in.below(36);
    c.n_robot = in.below(68);
    const bool wild = (mode & 1u) != 0u;
    auto val = [&](double lo, double hi) { return wild ? in.value(lo, hi) : in.sane(lo, hi); };
    for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i) { c.h_s_m[i] = val(0, 1); c.h_compen_m[i] = val(0, 1); }
    for (uint32_t j = 0; j < SSM_MAX_ROBOT_KEYPOINTS; ++j) { c.r_s_m[j] = val(0, 1); c.r_compen_m[j] = val(0, 1); }
    c.s_p_m = val(0, 2);
    c.s_p_red_m = val(0, 3);
    c.hysteresis_m = val(0, 0.5);
    c.hold_s = val(0, 2);
    c.max_human_age_s = val(0, 1);
    c.max_robot_age_s = val(0, 1);
    c.min_confidence = val(0, 1);
    c.restart = in.below(3);
    c.missing_policy = in.below(3);
    c.n_pair_offsets = in.below(70);
    for (uint32_t k = 0; k < SSM_MAX_PAIR_OFFSETS; ++k)
        c.pair_offsets[k] = ssm_pair_offset{in.below(34), in.below(66), val(0, 1)};
    c.n_limbs = in.below(70);
    for (uint32_t k = 0; k < SSM_MAX_LIMBS; ++k)
        c.limbs[k] = ssm_limb{in.below(34), in.below(34), val(0.01, 3)};

    ssm_config_error e;
    ssm_config_error_init(&e);
    const ssm_status st = ssm_config_validate(&c, &e);
    static ssm_monitor mon;
    std::memset(&mon, 0, sizeof mon);
    const ssm_status init = ssm_monitor_init(&mon, &c, nullptr);
    FUZZ_CHECK((st == SSM_OK) == (init == SSM_OK));
    if (st != SSM_OK) {
        FUZZ_CHECK(e.field != SSM_FIELD_NONE && e.field < SSM_FIELD_COUNT);
        FUZZ_CHECK(e.reason != SSM_REASON_NONE && e.reason < SSM_REASON_COUNT);
        static ssm_human_input h;
        static ssm_robot_input r;
        std::memset(&h, 0, sizeof h);
        std::memset(&r, 0, sizeof r);
        h.struct_size = sizeof h;
        r.struct_size = sizeof r;
        ssm_decision d;
        d.struct_size = sizeof d;
        FUZZ_CHECK(ssm_monitor_step(&mon, &h, &r, 0, &d) != SSM_OK);
        FUZZ_CHECK(d.mode == SSM_MODE_STOP && d.speed_fraction == 0.0);
        return 0;
    }
    static double g[SSM_MAX_HUMAN_TYPES * SSM_MAX_ROBOT_KEYPOINTS];
    static double sd[SSM_MAX_HUMAN_TYPES * SSM_MAX_ROBOT_KEYPOINTS];
    static double sr[SSM_MAX_HUMAN_TYPES * SSM_MAX_ROBOT_KEYPOINTS];
    FUZZ_CHECK(ssm_separation_matrices(&c, g, sd, sr, SSM_MAX_HUMAN_TYPES * SSM_MAX_ROBOT_KEYPOINTS, nullptr) == SSM_OK);
    const size_t n = size_t{c.n_human} * c.n_robot;
    for (size_t k = 0; k < n; ++k) {
        FUZZ_CHECK(g[k] >= 0.0);
        FUZZ_CHECK(g[k] <= sd[k]);
        FUZZ_CHECK(sd[k] <= sr[k]);
        FUZZ_CHECK(sr[k] <= SSM_MAX_THRESHOLD_M);
    }
    return 0;
}
