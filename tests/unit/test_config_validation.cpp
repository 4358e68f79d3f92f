// Configuration validation: the first bad field is named, with index and reason.
// Verifies: REQ-KER-001, REQ-KER-003, REQ-KER-030, REQ-KER-033, REQ-KER-026
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "../support/paper_config.hpp"

using namespace ssm_test;

namespace {
struct Bad {
    std::string name;
    std::function<void(ssm_config&)> mutate;
    ssm_status status;
    ssm_field field;
    uint32_t index;
    ssm_reason reason;
};
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
const double kSub = std::numeric_limits<double>::denorm_min();
}  // namespace

TEST(ConfigValidation, PaperConfigurationsAreValid) {
    for (char s : {'A', 'B', 'C'}) {
        ssm_config c = paper_config(s);
        ssm_config_error e; ssm_config_error_init(&e);
        EXPECT_EQ(SSM_OK, ssm_config_validate(&c, &e));
        EXPECT_EQ(SSM_FIELD_NONE, e.field);
    }
}

TEST(ConfigValidation, DefaultInitIsNotValidUntilKeypointsAreSet) {
    ssm_config c; ssm_config_init(&c);
    ssm_config_error e; ssm_config_error_init(&e);
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_config_validate(&c, &e));
    EXPECT_EQ(SSM_FIELD_N_HUMAN, e.field);
    EXPECT_EQ(SSM_REASON_ZERO_COUNT, e.reason);
}

namespace {
// A valid iso15066 speed table of three levels (REQ-KER-070).
void iso(ssm_config& c) {
    c.speed_policy = SSM_SPEED_ISO15066;
    c.n_speed_levels = 3;
    c.speed_s_p_m[0] = 0.1;
    c.speed_s_p_m[1] = 0.2;
    c.speed_s_p_m[2] = 0.2;  // equal levels are allowed
}
// iso() with the robot's speed toward the person (REQ-KER-073): column q at
// (q + 1) / 9 of the undirected table.
void directed(ssm_config& c) {
    iso(c);
    c.directed_speed = 1;
    c.speed_v_r_m_s = 1.0;
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q)
        for (uint32_t k = 0; k < 3; ++k) c.speed_s_p_dir_m[q][k] = c.speed_s_p_m[k] * (q + 1) / 9.0;
}
}  // namespace

// Verifies: REQ-KER-073
TEST(ConfigValidation, DirectedSpeedFieldsAreChecked) {
    auto refused = [](void (*edit)(ssm_config&), uint32_t field, uint32_t index, uint32_t reason) {
        ssm_config c = paper_config('A');
        directed(c);
        edit(c);
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_config_validate(&c, &e)) << ssm_field_name(field);
        EXPECT_EQ(field, e.field) << ssm_field_name(e.field);
        EXPECT_EQ(index, e.index) << ssm_field_name(field);
        EXPECT_EQ(reason, e.reason) << ssm_reason_text(e.reason);
    };
    ssm_config ok = paper_config('A');
    directed(ok);
    EXPECT_EQ(SSM_OK, ssm_config_validate(&ok, nullptr));
    const uint32_t L = SSM_MAX_SPEED_LEVELS;
    refused([](ssm_config& c) { c.directed_speed = 2; }, SSM_FIELD_DIRECTED_SPEED, SSM_NO_INDEX, SSM_REASON_BAD_ENUM);
    refused([](ssm_config& c) { c.speed_policy = SSM_SPEED_PAPER; c.n_speed_levels = 0; }, SSM_FIELD_DIRECTED_SPEED,
            SSM_NO_INDEX, SSM_REASON_NOT_ZERO);
    refused([](ssm_config& c) { c.directed_speed = 0; }, SSM_FIELD_SPEED_V_R, SSM_NO_INDEX, SSM_REASON_NOT_ZERO);
    refused([](ssm_config& c) { c.directed_speed = 0; c.speed_v_r_m_s = 0.0; }, SSM_FIELD_SPEED_S_P_DIR, 0u,
            SSM_REASON_NOT_ZERO);
    refused([](ssm_config& c) {
        c.directed_speed = 0; c.speed_v_r_m_s = 0.0;
        for (auto& col : c.speed_s_p_dir_m) for (double& x : col) x = 0.0;
        c.speed_s_p_dir_m[3][2] = 0.5;
    }, SSM_FIELD_SPEED_S_P_DIR, 3 * L + 2, SSM_REASON_NOT_ZERO);
    {
        ssm_config c = paper_config('A');
        directed(c);
        c.speed_policy = SSM_SPEED_PAPER;
        c.n_speed_levels = 0;
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_config_validate(&c, &e));
        EXPECT_EQ(1.0, e.value);  // the directed_speed value
    }
    refused([](ssm_config& c) { c.speed_v_r_m_s = 0.0; }, SSM_FIELD_SPEED_V_R, SSM_NO_INDEX, SSM_REASON_NOT_POSITIVE);
    refused([](ssm_config& c) { c.speed_v_r_m_s = std::nextafter(SSM_MIN_ROBOT_SPEED_M_S, 0.0); }, SSM_FIELD_SPEED_V_R,
            SSM_NO_INDEX, SSM_REASON_TOO_SMALL);
    refused([](ssm_config& c) { c.speed_v_r_m_s = std::nan(""); }, SSM_FIELD_SPEED_V_R, SSM_NO_INDEX,
            SSM_REASON_NOT_FINITE);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[0][2] = 0.0; }, SSM_FIELD_SPEED_S_P_DIR, 2u,
            SSM_REASON_DECREASING);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[3][1] = c.speed_s_p_dir_m[4][1] + 1e-12; }, SSM_FIELD_SPEED_S_P_DIR,
            3 * L + 1, SSM_REASON_ABOVE_FASTER);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[7][2] = c.speed_s_p_m[2] + 1e-12; }, SSM_FIELD_SPEED_S_P_DIR,
            7 * L + 2, SSM_REASON_ABOVE_FASTER);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[6][1] = c.speed_s_p_dir_m[7][1] + 1e-12; }, SSM_FIELD_SPEED_S_P_DIR,
            6 * L + 1, SSM_REASON_ABOVE_FASTER);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[0][1] = 0.0; }, SSM_FIELD_SPEED_S_P_DIR, 1u, SSM_REASON_DECREASING);
    refused([](ssm_config& c) { c.speed_s_p_dir_m[0][0] = -0.0 - 1e-300; }, SSM_FIELD_SPEED_S_P_DIR, 0u,
            SSM_REASON_NEGATIVE);
    // The limits themselves pass.
    ssm_config lim = ok;
    lim.speed_v_r_m_s = SSM_MIN_ROBOT_SPEED_M_S;
    EXPECT_EQ(SSM_OK, ssm_config_validate(&lim, nullptr));
    lim.speed_v_r_m_s = SSM_MAX_ROBOT_SPEED_M_S;
    EXPECT_EQ(SSM_OK, ssm_config_validate(&lim, nullptr));
    lim.speed_s_p_dir_m[7][2] = lim.speed_s_p_m[2];
    EXPECT_EQ(SSM_OK, ssm_config_validate(&lim, nullptr));
}

// Verifies: REQ-KER-070
TEST(ConfigValidation, AnIsoSpeedTableIsAccepted) {
    ssm_config c = paper_config('A');
    iso(c);
    c.min_speed_fraction = 1.0;
    ssm_config_error e; ssm_config_error_init(&e);
    EXPECT_EQ(SSM_OK, ssm_config_validate(&c, &e)) << ssm_field_name(e.field) << " " << ssm_reason_text(e.reason);
    c.n_speed_levels = SSM_MAX_SPEED_LEVELS;
    for (unsigned k = 3; k < SSM_MAX_SPEED_LEVELS; ++k) c.speed_s_p_m[k] = 0.2 + 0.01 * k;
    EXPECT_EQ(SSM_OK, ssm_config_validate(&c, &e)) << ssm_field_name(e.field) << " " << e.index;
    EXPECT_STREQ("speed_s_p_m", ssm_field_name(SSM_FIELD_SPEED_S_P));
    EXPECT_STREQ("must not be below the previous level's", ssm_reason_text(SSM_REASON_DECREASING));
}

// Verifies: REQ-KER-070, REQ-KER-072
TEST(ConfigValidation, EveryBadFieldIsNamed) {
    const std::vector<Bad> cases = {
        {"struct size", [](ssm_config& c) { c.struct_size = 4; }, SSM_ERR_STRUCT_SIZE, SSM_FIELD_STRUCT_SIZE, SSM_NO_INDEX, SSM_REASON_MISMATCH},
        {"abi", [](ssm_config& c) { c.abi_version = 99; }, SSM_ERR_ABI_VERSION, SSM_FIELD_ABI_VERSION, SSM_NO_INDEX, SSM_REASON_MISMATCH},
        {"n_human over", [](ssm_config& c) { c.n_human = 33; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_HUMAN, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY},
        {"n_human zero", [](ssm_config& c) { c.n_human = 0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_HUMAN, SSM_NO_INDEX, SSM_REASON_ZERO_COUNT},
        {"n_robot zero", [](ssm_config& c) { c.n_robot = 0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_ROBOT, SSM_NO_INDEX, SSM_REASON_ZERO_COUNT},
        {"n_robot over", [](ssm_config& c) { c.n_robot = 65; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_ROBOT, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY},
        {"h_s negative", [](ssm_config& c) { c.h_s_m[3] = -0.1; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_H_S, 3, SSM_REASON_NEGATIVE},
        {"h_s nan", [](ssm_config& c) { c.h_s_m[0] = kNaN; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_H_S, 0, SSM_REASON_NOT_FINITE},
        {"h_compen inf", [](ssm_config& c) { c.h_compen_m[5] = kInf; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_H_COMPEN, 5, SSM_REASON_NOT_FINITE},
        {"h_compen subnormal", [](ssm_config& c) { c.h_compen_m[2] = kSub; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_H_COMPEN, 2, SSM_REASON_SUBNORMAL},
        {"r_s too large", [](ssm_config& c) { c.r_s_m[1] = 10.5; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_R_S, 1, SSM_REASON_TOO_LARGE},
        {"r_compen negative", [](ssm_config& c) { c.r_compen_m[2] = -1e-3; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_R_COMPEN, 2, SSM_REASON_NEGATIVE},
        {"s_p nan", [](ssm_config& c) { c.s_p_m = kNaN; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_S_P, SSM_NO_INDEX, SSM_REASON_NOT_FINITE},
        {"s_p_red below s_p", [](ssm_config& c) { c.s_p_red_m = 0.04; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_S_P_RED, SSM_NO_INDEX, SSM_REASON_BELOW_S_P},
        {"s_p_red negative", [](ssm_config& c) { c.s_p_red_m = -0.2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_S_P_RED, SSM_NO_INDEX, SSM_REASON_NEGATIVE},
        {"hysteresis too large", [](ssm_config& c) { c.hysteresis_m = 2.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_HYSTERESIS, SSM_NO_INDEX, SSM_REASON_TOO_LARGE},
        {"hold negative", [](ssm_config& c) { c.hold_s = -1.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_HOLD, SSM_NO_INDEX, SSM_REASON_NEGATIVE},
        {"human age zero", [](ssm_config& c) { c.max_human_age_s = 0.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MAX_HUMAN_AGE, SSM_NO_INDEX, SSM_REASON_NOT_POSITIVE},
        {"robot age zero", [](ssm_config& c) { c.max_robot_age_s = 0.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MAX_ROBOT_AGE, SSM_NO_INDEX, SSM_REASON_NOT_POSITIVE},
        {"robot age too long", [](ssm_config& c) { c.max_robot_age_s = 11.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MAX_ROBOT_AGE, SSM_NO_INDEX, SSM_REASON_TOO_LARGE},
        {"confidence > 1", [](ssm_config& c) { c.min_confidence = 1.5; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MIN_CONFIDENCE, SSM_NO_INDEX, SSM_REASON_TOO_LARGE},
        {"restart enum", [](ssm_config& c) { c.restart = 7; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_RESTART, SSM_NO_INDEX, SSM_REASON_BAD_ENUM},
        {"restart enum at its count", [](ssm_config& c) { c.restart = SSM_RESTART_COUNT; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_RESTART, SSM_NO_INDEX, SSM_REASON_BAD_ENUM},
        {"missing enum", [](ssm_config& c) { c.missing_policy = 2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MISSING_POLICY, SSM_NO_INDEX, SSM_REASON_BAD_ENUM},
        {"pairs over", [](ssm_config& c) { c.n_pair_offsets = 65; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_PAIR_OFFSETS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY},
        {"pair human unknown", [](ssm_config& c) { c.n_pair_offsets = 1; c.pair_offsets[0] = {18, 0, 0.1}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_PAIR_HUMAN, 0, SSM_REASON_UNKNOWN_INDEX},
        {"pair robot unknown", [](ssm_config& c) { c.n_pair_offsets = 1; c.pair_offsets[0] = {1, 3, 0.1}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_PAIR_ROBOT, 0, SSM_REASON_UNKNOWN_INDEX},
        {"pair extra negative", [](ssm_config& c) { c.n_pair_offsets = 1; c.pair_offsets[0] = {1, 2, -0.1}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_PAIR_EXTRA, 0, SSM_REASON_NEGATIVE},
        {"pair duplicate", [](ssm_config& c) { c.n_pair_offsets = 2; c.pair_offsets[0] = {1, 2, 0.1}; c.pair_offsets[1] = {1, 2, 0.2}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_PAIR_HUMAN, 1, SSM_REASON_DUPLICATE},
        {"limbs over", [](ssm_config& c) { c.n_limbs = 65; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_LIMBS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY},
        {"limb unknown a", [](ssm_config& c) { c.limbs[4].a = 40; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_A, 4, SSM_REASON_UNKNOWN_INDEX},
        {"limb a at n_human", [](ssm_config& c) { c.limbs[4].a = c.n_human; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_A, 4, SSM_REASON_UNKNOWN_INDEX},
        {"limb unknown b", [](ssm_config& c) { c.limbs[2].b = 18; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_B, 2, SSM_REASON_UNKNOWN_INDEX},
        {"limb self", [](ssm_config& c) { c.limbs[0].b = c.limbs[0].a; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_B, 0, SSM_REASON_SELF_LIMB},
        {"limb zero length", [](ssm_config& c) { c.limbs[6].max_length_m = 0.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_LENGTH, 6, SSM_REASON_NOT_POSITIVE},
        {"limb too long", [](ssm_config& c) { c.limbs[6].max_length_m = 3.5; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_LENGTH, 6, SSM_REASON_TOO_LARGE},
        {"limb duplicate reversed", [](ssm_config& c) { c.limbs[1] = {c.limbs[0].b, c.limbs[0].a, 0.3}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_A, 1, SSM_REASON_DUPLICATE},
        {"limb duplicate same way", [](ssm_config& c) { c.limbs[1] = {c.limbs[0].a, c.limbs[0].b, 0.2}; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_LIMB_A, 1, SSM_REASON_DUPLICATE},
        // The speed policy (REQ-KER-070).
        {"speed policy enum", [](ssm_config& c) { c.speed_policy = 2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_POLICY, SSM_NO_INDEX, SSM_REASON_BAD_ENUM},
        {"paper with levels", [](ssm_config& c) { c.n_speed_levels = 3; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_NOT_ZERO},
        {"paper with a minimum fraction", [](ssm_config& c) { c.min_speed_fraction = 0.1; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, SSM_REASON_NOT_ZERO},
        {"paper with a minimum fraction -0", [](ssm_config& c) { c.min_speed_fraction = -0.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, SSM_REASON_NOT_ZERO},
        {"iso one level", [](ssm_config& c) { iso(c); c.n_speed_levels = 1; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_TOO_FEW},
        {"iso no level", [](ssm_config& c) { iso(c); c.n_speed_levels = 0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_TOO_FEW},
        {"iso levels over", [](ssm_config& c) { iso(c); c.n_speed_levels = 66; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY},
        {"iso level decreasing", [](ssm_config& c) { iso(c); c.speed_s_p_m[2] = 0.15; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_S_P, 2, SSM_REASON_DECREASING},
        {"iso level 1 below level 0", [](ssm_config& c) { iso(c); c.speed_s_p_m[1] = 0.05; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_S_P, 1, SSM_REASON_DECREASING},
        {"iso level nan", [](ssm_config& c) { iso(c); c.speed_s_p_m[1] = kNaN; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_S_P, 1, SSM_REASON_NOT_FINITE},
        {"iso level negative", [](ssm_config& c) { iso(c); c.speed_s_p_m[0] = -0.1; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_S_P, 0, SSM_REASON_NEGATIVE},
        {"iso level too large", [](ssm_config& c) { iso(c); c.speed_s_p_m[2] = 10.5; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_SPEED_S_P, 2, SSM_REASON_TOO_LARGE},
        {"iso minimum fraction negative", [](ssm_config& c) { iso(c); c.min_speed_fraction = -0.1; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, SSM_REASON_NEGATIVE},
        // The reachability bound (REQ-KER-072).
        {"reach speed negative", [](ssm_config& c) { c.reach_speed_m_s = -1.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_SPEED, SSM_NO_INDEX, SSM_REASON_NEGATIVE},
        {"reach speed too large", [](ssm_config& c) { c.reach_speed_m_s = 3.5; c.reach_gap_s = 0.2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_SPEED, SSM_NO_INDEX, SSM_REASON_TOO_LARGE},
        {"reach speed nan", [](ssm_config& c) { c.reach_speed_m_s = kNaN; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_SPEED, SSM_NO_INDEX, SSM_REASON_NOT_FINITE},
        {"reach speed -0 is off", [](ssm_config& c) { c.reach_speed_m_s = -0.0; c.reach_gap_s = 0.2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_GAP, SSM_NO_INDEX, SSM_REASON_NOT_ZERO},
        {"reach gap without speed", [](ssm_config& c) { c.reach_gap_s = 0.2; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_GAP, SSM_NO_INDEX, SSM_REASON_NOT_ZERO},
        {"reach speed without gap", [](ssm_config& c) { c.reach_speed_m_s = 1.6; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_GAP, SSM_NO_INDEX, SSM_REASON_NOT_POSITIVE},
        {"reach gap too long", [](ssm_config& c) { c.reach_speed_m_s = 1.6; c.reach_gap_s = 11.0; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_REACH_GAP, SSM_NO_INDEX, SSM_REASON_TOO_LARGE},
        {"iso minimum fraction nan", [](ssm_config& c) { iso(c); c.min_speed_fraction = kNaN; }, SSM_ERR_INVALID_CONFIG, SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, SSM_REASON_NOT_FINITE},
    };
    for (const Bad& b : cases) {
        SCOPED_TRACE(b.name);
        ssm_config c = paper_config('A');
        b.mutate(c);
        ssm_config_error e; ssm_config_error_init(&e);
        EXPECT_EQ(b.status, ssm_config_validate(&c, &e));
        EXPECT_EQ(uint32_t(b.field), e.field) << ssm_field_name(e.field);
        EXPECT_EQ(b.index, e.index);
        EXPECT_EQ(uint32_t(b.reason), e.reason) << ssm_reason_text(e.reason);
        // A value that is no number is reported as 0 (ssm.h), never as itself.
        if (b.reason == SSM_REASON_NOT_FINITE || b.reason == SSM_REASON_ZERO_COUNT) {
            EXPECT_EQ(0.0, e.value);  // a zero count reports the count itself, 0
        }
        EXPECT_STRNE("?", ssm_field_name(e.field));
        // An invalid configuration never yields a running monitor (REQ-KER-003).
        static ssm_monitor mon;
        std::memset(&mon, 0, sizeof mon);
        EXPECT_NE(SSM_OK, ssm_monitor_init(&mon, &c, nullptr));
        ssm_human_input h = empty_human(0);
        ssm_robot_input r = robot_at(0, 3, 1, 1, 1);
        ssm_decision d = blank_decision();
        EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_step(&mon, &h, &r, 0, &d));
        EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
        EXPECT_EQ(0.0, d.speed_fraction);
    }
}

TEST(ConfigValidation, FirstBadFieldWins) {
    ssm_config c = paper_config('A');
    c.h_s_m[4] = -1;
    c.s_p_m = kNaN;
    ssm_config_error e; ssm_config_error_init(&e);
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_config_validate(&c, &e));
    EXPECT_EQ(uint32_t(SSM_FIELD_H_S), e.field);
    EXPECT_EQ(4u, e.index);
    EXPECT_EQ(-1.0, e.value);
}

TEST(ConfigValidation, NullAndBadErrorRecord) {
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_config_validate(nullptr, nullptr));
    ssm_config c = paper_config('A');
    ssm_config_error e; ssm_config_error_init(&e);
    e.struct_size = 3;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_config_validate(&c, &e));
    EXPECT_EQ(SSM_OK, ssm_config_validate(&c, nullptr));
}

TEST(ConfigValidation, EqualThresholdsAndBoundaryValuesAccepted) {
    ssm_config c = paper_config('A');
    c.s_p_red_m = c.s_p_m;  // equal is allowed
    c.h_s_m[0] = SSM_MAX_OFFSET_M;
    c.limbs[0].max_length_m = SSM_MAX_LIMB_M;
    c.min_confidence = 1.0;
    c.max_human_age_s = SSM_MAX_AGE_S;
    c.hold_s = SSM_MAX_HOLD_S;
    c.hysteresis_m = SSM_MAX_HYSTERESIS_M;
    EXPECT_EQ(SSM_OK, ssm_config_validate(&c, nullptr));
    // Every limb and pair-offset slot in use: SSM_MAX_LIMBS distinct limbs,
    // SSM_MAX_PAIR_OFFSETS distinct pairs (18 x 3 = 54 pairs exist: use 22
    // human types of a custom set).
    ssm_config full = paper_config('A');
    full.n_human = 22;
    full.n_limbs = SSM_MAX_LIMBS;
    uint32_t k = 0;
    for (uint32_t a = 0; a < full.n_human && k < SSM_MAX_LIMBS; ++a)
        for (uint32_t b = a + 1; b < full.n_human && k < SSM_MAX_LIMBS; ++b) full.limbs[k++] = {a, b, 1.0};
    full.n_pair_offsets = SSM_MAX_PAIR_OFFSETS;
    k = 0;
    for (uint32_t i = 0; i < full.n_human && k < SSM_MAX_PAIR_OFFSETS; ++i)
        for (uint32_t j = 0; j < full.n_robot && k < SSM_MAX_PAIR_OFFSETS; ++j) full.pair_offsets[k++] = {i, j, 0.01};
    ssm_config_error e;
    ssm_config_error_init(&e);
    EXPECT_EQ(SSM_OK, ssm_config_validate(&full, &e)) << ssm_field_name(e.field) << " " << e.index;
}

// Slots past n_human and n_robot are not part of the configuration.
TEST(ConfigValidation, SlotsBeyondTheCountsAreNotValidated) {
    ssm_config c = paper_config('A');
    const double nan = std::numeric_limits<double>::quiet_NaN();
    c.r_s_m[c.n_robot] = nan;
    c.r_compen_m[c.n_robot] = -1.0;
    c.h_s_m[c.n_human] = nan;
    c.h_compen_m[c.n_human] = -1.0;
    ssm_config_error e;
    ssm_config_error_init(&e);
    EXPECT_EQ(SSM_OK, ssm_config_validate(&c, &e)) << ssm_field_name(e.field) << " " << e.index;
}

// ssm_field_max is the limit validation applies: the limit passes, the next
// double above it is TOO_LARGE, for every field that has one.
// Verifies: REQ-KER-060, REQ-KER-001
TEST(ConfigValidation, FieldMaxIsTheLimitValidationApplies) {
    struct Case {
        uint32_t field;
        double* (*slot)(ssm_config&);
    };
    const Case cases[] = {
        {SSM_FIELD_H_S, [](ssm_config& c) { return &c.h_s_m[0]; }},
        {SSM_FIELD_H_COMPEN, [](ssm_config& c) { return &c.h_compen_m[0]; }},
        {SSM_FIELD_R_S, [](ssm_config& c) { return &c.r_s_m[0]; }},
        {SSM_FIELD_R_COMPEN, [](ssm_config& c) { return &c.r_compen_m[0]; }},
        {SSM_FIELD_S_P, [](ssm_config& c) { return &c.s_p_m; }},
        {SSM_FIELD_S_P_RED, [](ssm_config& c) { return &c.s_p_red_m; }},
        {SSM_FIELD_PAIR_EXTRA, [](ssm_config& c) { return &c.pair_offsets[0].extra_m; }},
        {SSM_FIELD_HYSTERESIS, [](ssm_config& c) { return &c.hysteresis_m; }},
        {SSM_FIELD_HOLD, [](ssm_config& c) { return &c.hold_s; }},
        {SSM_FIELD_MAX_HUMAN_AGE, [](ssm_config& c) { return &c.max_human_age_s; }},
        {SSM_FIELD_MAX_ROBOT_AGE, [](ssm_config& c) { return &c.max_robot_age_s; }},
        {SSM_FIELD_MIN_CONFIDENCE, [](ssm_config& c) { return &c.min_confidence; }},
        {SSM_FIELD_LIMB_LENGTH, [](ssm_config& c) { return &c.limbs[0].max_length_m; }},
        {SSM_FIELD_SPEED_S_P, [](ssm_config& c) { iso(c); return &c.speed_s_p_m[2]; }},
        {SSM_FIELD_MIN_SPEED_FRACTION, [](ssm_config& c) { iso(c); return &c.min_speed_fraction; }},
        {SSM_FIELD_REACH_SPEED, [](ssm_config& c) { c.reach_gap_s = 0.2; return &c.reach_speed_m_s; }},
        {SSM_FIELD_REACH_GAP, [](ssm_config& c) { c.reach_speed_m_s = 1.6; return &c.reach_gap_s; }},
        {SSM_FIELD_SPEED_V_R, [](ssm_config& c) { directed(c); return &c.speed_v_r_m_s; }},
        {SSM_FIELD_SPEED_S_P_DIR, [](ssm_config& c) { directed(c); c.speed_s_p_m[2] = 10.0; return &c.speed_s_p_dir_m[7][2]; }},
    };
    uint32_t with_limit = 0;
    // The channel endpoint's fields (from SSM_FIELD_CHANNEL_STRUCT_SIZE on) are
    // not in ssm_config: tests/unit/test_channel.cpp checks their limits.
    for (uint32_t f = 0; f < SSM_FIELD_CHANNEL_STRUCT_SIZE; ++f) with_limit += ssm_field_max(f) > 0.0 ? 1u : 0u;
    EXPECT_EQ(sizeof cases / sizeof cases[0], with_limit) << "a field with a limit is not tested here";
    for (const Case& k : cases) {
        ssm_config c;
        ssm_config_init(&c);
        c.n_human = 2;
        c.n_robot = 1;
        c.n_pair_offsets = 1;
        c.n_limbs = 1;
        c.limbs[0] = {0, 1, 0.5};
        const double max = ssm_field_max(k.field);
        ASSERT_GT(max, 0.0) << ssm_field_name(k.field);
        if (k.field == SSM_FIELD_S_P) c.s_p_red_m = max;  // S_p_red >= S_p
        *k.slot(c) = max;
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_OK, ssm_config_validate(&c, &e)) << ssm_field_name(k.field) << " " << ssm_field_name(e.field);
        *k.slot(c) = std::nextafter(max, 1e9);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_config_validate(&c, &e)) << ssm_field_name(k.field);
        EXPECT_EQ(k.field, e.field);
        EXPECT_EQ(uint32_t(SSM_REASON_TOO_LARGE), e.reason) << ssm_field_name(k.field);
    }
    EXPECT_EQ(-1.0, ssm_field_max(SSM_FIELD_N_HUMAN));
    EXPECT_EQ(-1.0, ssm_field_max(SSM_FIELD_COUNT));
}

TEST(ConfigValidation, NamesAreTotal) {
    for (uint32_t f = 0; f < SSM_FIELD_COUNT; ++f) EXPECT_STRNE("?", ssm_field_name(f));
    for (uint32_t r = 0; r < SSM_REASON_COUNT; ++r) EXPECT_STRNE("?", ssm_reason_text(r));
    for (uint32_t s = 0; s < SSM_STATUS_COUNT; ++s) EXPECT_STRNE("?", ssm_status_name(s));
    for (uint32_t m = 0; m < SSM_MODE_COUNT; ++m) EXPECT_STRNE("?", ssm_mode_name(m));
    for (uint32_t b = 0; b < SSM_FAULT_COUNT; ++b) EXPECT_STRNE("?", ssm_fault_name(1u << b));
    for (uint32_t b = 0; b < SSM_FLAG_COUNT; ++b) EXPECT_STRNE("?", ssm_flag_name(1u << b));
    EXPECT_STREQ("?", ssm_flag_name(1u << SSM_FLAG_COUNT));
    EXPECT_STREQ("?", ssm_field_name(SSM_FIELD_COUNT));
    EXPECT_STREQ("?", ssm_reason_text(SSM_REASON_COUNT));
    EXPECT_STREQ("?", ssm_status_name(SSM_STATUS_COUNT));
    EXPECT_STREQ("?", ssm_mode_name(SSM_MODE_COUNT));
    EXPECT_STREQ("?", ssm_fault_name(0x8000u));
    EXPECT_EQ(SSM_ABI_VERSION, ssm_abi_version());
    EXPECT_STREQ("0.1.0", ssm_version_string());
}

// The kernel names the ISA it was configured for (SSM_KERNEL_ARCH) and its
// lane count; the baseline on x86-64 uses two lanes, x86-64-v3 four.
// Verifies: REQ-KER-074
TEST(Names, KernelNamesTheIsaItWasBuiltFor) {
#if defined(__x86_64__)
    const std::string want = std::string(SSM_TEST_KERNEL_ARCH).empty() ? "x86-64, 2 lanes" : "x86-64-v3, 4 lanes";
    EXPECT_EQ(want, ssm_kernel_isa());
#else
    EXPECT_NE(nullptr, std::strstr(ssm_kernel_isa(), " lanes"));
#endif
    EXPECT_EQ(SSM_MAX_HUMAN_TYPES, ssm_max_human_types());
    EXPECT_EQ(SSM_MAX_ROBOT_KEYPOINTS, ssm_max_robot_keypoints());
    EXPECT_EQ(SSM_MAX_PERSONS, ssm_max_persons());
}
