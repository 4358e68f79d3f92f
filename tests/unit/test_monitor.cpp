// Monitor step semantics: decisions, faults, time, missing keypoints, resume.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "internal.hpp"  // ssm::kernel_internal
#include "../support/paper_config.hpp"
#include "../support/stack.hpp"

using namespace ssm_test;

namespace {
constexpr long long kMs = 1000000;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Fixture {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    long long t = 1000 * kMs;
    explicit Fixture(const ssm_config& c) {
        ssm_config_error e; ssm_config_error_init(&e);
        EXPECT_EQ(SSM_OK, ssm_monitor_init(mon.get(), &c, &e)) << ssm_field_name(e.field);
    }
    // One step with the right wrist of person 0 at distance `d` along +x from
    // the end effector at (0,0,0); other robot keypoints and human types far away.
    ssm_decision wrist_at(double d, long long dt = 50 * kMs) {
        t += dt;
        return step(person_with_wrist_at(d));
    }
    ssm_human_input person_with_wrist_at(double d) const {
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        for (unsigned i = 0; i < kCocoCount; ++i) {
            ssm_human_keypoint& k = h.persons[0].kp[i];
            k.p = {3.0, 3.0 + 0.01 * i, 3.0};
            k.confidence = 0.9;
            k.valid = 1;
        }
        h.persons[0].kp[kRWrist].p = {d, 0.0, 0.0};
        return h;
    }
    ssm_robot_input robot() const {
        ssm_robot_input r = robot_at(t, kRobotCount, 0, 0, 0);
        r.kp[kRobotWrist] = {-5.0, -5.0, -5.0};
        r.kp[kRobotElbow] = {-5.0, -5.2, -5.0};
        return r;
    }
    ssm_decision step(const ssm_human_input& h) {
        ssm_robot_input r = robot();
        ssm_decision d = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(mon.get(), &h, &r, t, &d));
        return d;
    }
};
}  // namespace

// Verifies: REQ-KER-005, REQ-KER-006, REQ-KER-007, REQ-KER-008, REQ-KER-013
TEST(Monitor, PaperScenarioAWristApproachAndLeave) {
    Fixture f(paper_config('A'));  // S_d = 0.26, S_d_red = 0.41 for wrist/end effector
    ssm_decision d = f.wrist_at(1.0);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(1.0, d.speed_fraction);
    ASSERT_EQ(1u, d.has_pair);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
    EXPECT_EQ(uint32_t(kEndEffector), d.pair.robot);
    EXPECT_NEAR(1.0, d.distance_m, 1e-12);
    EXPECT_NEAR(0.41, d.threshold_m, 1e-12);
    EXPECT_NEAR(0.59, d.margin_m, 1e-12);
    d = f.wrist_at(0.40);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    EXPECT_EQ(0.5, d.speed_fraction);
    EXPECT_NEAR(-0.01, d.margin_m, 1e-12);
    d = f.wrist_at(0.25);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(0.0, d.speed_fraction);
    EXPECT_NEAR(0.26, d.threshold_m, 1e-12);
    EXPECT_NEAR(-0.01, d.margin_m, 1e-12);
    d = f.wrist_at(0.30);  // margin 0, hold 0: follows the data at once
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    d = f.wrist_at(0.9);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.faults);
}

// Verifies: REQ-KER-005, INV-02
TEST(Monitor, EqualityCountsAsViolation) {
    ssm_config c = paper_config('A');
    c.s_p_m = 0.25;  // S_d(wrist, ee) = 0.15 + 0.25 + 0.06 = 0.46
    c.s_p_red_m = 0.5;
    Fixture f(c);
    // 0.5 is exact in binary64, the threshold 0.46 is not; test exact equality
    // via a threshold that is exactly representable: h_compen 0.25+0.25 = 0.5.
    ssm_config c2 = paper_config('A');
    c2.h_compen_m[kRWrist] = 0.25;
    c2.r_compen_m[kEndEffector] = 0.0;
    c2.s_p_m = 0.25;
    c2.s_p_red_m = 0.75;
    Fixture g(c2);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.wrist_at(0.5).mode);      // d == S_d
    // Within the conservative band (REQ-KER-032): SSM_SQUARED_MARGIN_M2/(2T) =
    // 0.93 nm above T = 0.5 m still counts as a violation; beyond it does not.
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.wrist_at(std::nextafter(0.5, 1.0)).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.wrist_at(0.5 + 0.9e-9).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), g.wrist_at(0.5 + 1.0e-9).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), g.wrist_at(1.0).mode);   // d == S_d_red
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), g.wrist_at(1.0 + 1e-6).mode);
}

// Verifies: REQ-KER-009
TEST(Monitor, NobodyDetectedMeansNoHumanConstraint) {
    Fixture f(paper_config('A'));
    f.t += 10 * kMs;
    ssm_decision d = f.step(empty_human(f.t));
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.has_pair);
}

// Verifies: REQ-KER-020, INV-06
TEST(Monitor, NonFiniteInputGivesStopWithFault) {
    Fixture f(paper_config('A'));
    ASSERT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[7].p.y_m = kNaN;
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_TRUE(d.faults & SSM_FAULT_NONFINITE);
    // Automatic restart: clears when the input is good again (hold 0).
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    // Non-finite in an invalid slot is still a fault ("anywhere in the input").
    h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[3].valid = 0;
    h.persons[0].kp[3].confidence = std::numeric_limits<double>::infinity();
    EXPECT_TRUE(f.step(h).faults & SSM_FAULT_NONFINITE);
}

// Verifies: REQ-KER-020, REQ-KER-031
TEST(Monitor, RangeAndInputFaults) {
    Fixture f(paper_config('A'));
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[2].p.x_m = 100.5;
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_TRUE(d.faults & SSM_FAULT_RANGE);
    h.persons[0].kp[2].p.x_m = 3;
    h.persons[0].kp[2].confidence = 1.5;
    h.capture_ns = f.t += 10 * kMs;
    EXPECT_TRUE(f.step(h).faults & SSM_FAULT_INPUT);
    h.persons[0].kp[2].confidence = 0.5;
    h.persons[0].kp[2].valid = 2;
    EXPECT_TRUE(f.step(h).faults & SSM_FAULT_INPUT);
    h.persons[0].kp[2].valid = 1;
    h.n_persons = SSM_MAX_PERSONS + 1;
    EXPECT_TRUE(f.step(h).faults & SSM_FAULT_INPUT);
    h.n_persons = 1;
    ssm_robot_input r = f.robot();
    r.n_keypoints = 2;
    ssm_decision out = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_TRUE(out.faults & SSM_FAULT_INPUT);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), out.mode);
    r = f.robot();
    r.kp[1].z_m = -101;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_TRUE(out.faults & SSM_FAULT_RANGE);
    r.kp[1].z_m = kNaN;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_TRUE(out.faults & SSM_FAULT_NONFINITE);
    // A robot out of range runs the detailed classification: it reads the
    // given persons only, not the slots past n_persons (a NaN there is no
    // fault of this input).
    r.kp[1].z_m = -101;
    h.persons[1].kp[0].p.x_m = kNaN;
    h.persons[1].kp[0].valid = 1;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), out.faults);
}

// Verifies: REQ-KER-021
TEST(Monitor, StaleBackwardsOutOfOrderAndFutureData) {
    Fixture f(paper_config('A'));  // max ages 0.5 s
    ASSERT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    ssm_human_input h = empty_human(f.t);
    ssm_robot_input r = f.robot();
    ssm_decision d = blank_decision();
    // Stale human: now is 0.6 s after capture.
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t + 600 * kMs, &d));
    EXPECT_TRUE(d.faults & SSM_FAULT_STALE_HUMAN);
    EXPECT_TRUE(d.faults & SSM_FAULT_STALE_ROBOT);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    // Exactly at the allowed age is not stale.
    f.t += 600 * kMs;
    h.capture_ns = f.t - 500 * kMs;
    r.capture_ns = f.t;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(0u, d.faults);
    // Clock backwards.
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t - 1, &d));
    EXPECT_TRUE(d.faults & SSM_FAULT_TIME);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    // Out-of-order human data.
    f.t += kMs;
    h.capture_ns = f.t - 502 * kMs;  // before the last accepted capture
    r.capture_ns = f.t;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_TRUE(d.faults & SSM_FAULT_TIME);
    // Data from the future.
    h.capture_ns = f.t + 1;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_TRUE(d.faults & SSM_FAULT_TIME);
    r.capture_ns = f.t + 1;
    h.capture_ns = f.t;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_TRUE(d.faults & SSM_FAULT_TIME);
    // Extreme timestamps do not overflow into "fresh".
    h.capture_ns = std::numeric_limits<int64_t>::min();
    r.capture_ns = f.t;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_NE(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
}

// Verifies: REQ-KER-022, REQ-KER-023, INV-10
TEST(Monitor, ManualRestartLatchesUntilReset) {
    ssm_config c = paper_config('A');
    c.restart = SSM_RESTART_MANUAL;
    Fixture f(c);
    ASSERT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[0].p.x_m = kNaN;
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.step(h).mode);
    for (int k = 0; k < 5; ++k) {
        ssm_decision d = f.wrist_at(2.0);
        EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
        EXPECT_TRUE(d.faults & SSM_FAULT_NONFINITE);
        EXPECT_TRUE(d.flags & SSM_FLAG_LATCHED);
    }
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(f.mon.get()));
    ssm_decision d = f.wrist_at(2.0);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.faults);
}

// A reset forgets the time history: the clock may start anywhere again, also
// before 0 (an int64 clock of any epoch), with no time fault.
// Verifies: REQ-KER-021, REQ-KER-023
TEST(Monitor, ResetForgetsTheTimeHistory) {
    Fixture f(paper_config('A'));
    f.t = -1000 * kMs;
    EXPECT_EQ(0u, f.wrist_at(2.0).faults);  // a fresh monitor: any time
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(f.mon.get()));
    f.t = -3000 * kMs;  // earlier than before the reset
    const ssm_decision d = f.wrist_at(2.0);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
}

// Verifies: REQ-KER-011, REQ-KER-012, INV-08, INV-09
TEST(Monitor, HysteresisAndHoldDelayResumeButNotStop) {
    ssm_config c = paper_config('A');
    c.hysteresis_m = 0.05;
    c.hold_s = 0.2;
    Fixture f(c);
    // Initial STOP until clear for the hold time.
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.wrist_at(2.0).mode);
    EXPECT_TRUE(f.wrist_at(2.0, 100 * kMs).flags & SSM_FLAG_HOLDING);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0, 100 * kMs).mode);
    // Stop at once.
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.wrist_at(0.2).mode);
    // Cleared S_d but within the hysteresis margin (0.26 < 0.28 <= 0.31): stays STOP.
    for (int k = 0; k < 6; ++k) EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.wrist_at(0.28).mode);
    // Clear by the margin (0.35 > 0.31) for less than the hold time: still STOP.
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.wrist_at(0.35).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.wrist_at(0.35, 100 * kMs).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(0.35, 100 * kMs).mode);
    // A relapse restarts the hold.
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(1.0).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(0.44, 100 * kMs).mode);  // within margin of 0.41
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(1.0, 100 * kMs).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(1.0, 100 * kMs).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(1.0, 100 * kMs).mode);
}

// Verifies: REQ-KER-024
TEST(Monitor, MissingKeypointBoundedThroughSkeleton) {
    Fixture f(paper_config('A'));
    // Wrist missing; the right elbow is present at 0.60 m; the limb elbow-wrist
    // is at most 0.35 m: wrist may be at 0.25 m < S_d(wrist)=0.26: STOP.
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[kRWrist].valid = 0;
    h.persons[0].kp[kRElbow].p = {0.60, 0.0, 0.0};
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
    EXPECT_NEAR(0.25, d.distance_m, 1e-12);  // lower bound 0.60 - 0.35
    // Low confidence counts as missing.
    h.persons[0].kp[kRWrist].valid = 1;
    h.persons[0].kp[kRWrist].confidence = 0.05;
    h.persons[0].kp[kRWrist].p = {5, 5, 5};
    h.capture_ns = f.t += 10 * kMs;
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.step(h).mode);
    // Far enough: elbow at 1.0: wrist lower bound 0.65 > 0.41: NORMAL.
    h.persons[0].kp[kRElbow].p = {1.0, 0.0, 0.0};
    h.capture_ns = f.t += 10 * kMs;
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.step(h).mode);
    // Between the two: elbow at 0.65, wrist lower bound 0.30 in (0.26, 0.41]:
    // REDUCED from the bounded keypoint (a mutant that drops the REDUCED test
    // of the general path, `red || ...` as `red && ...`, gave NORMAL here).
    h.persons[0].kp[kRElbow].p = {0.65, 0.0, 0.0};
    h.capture_ns = f.t += 10 * kMs;
    d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    // Only one present keypoint, with no limb to it from the others? In COCO
    // every type is connected; drop all but the nose: the others are bounded
    // through the skeleton from the nose.
    for (unsigned i = 1; i < kCocoCount; ++i) h.persons[0].kp[i].valid = 0;
    h.capture_ns = f.t += 10 * kMs;
    d = f.step(h);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_FALSE(d.flags & SSM_FLAG_MISSING_UNBOUNDED);
}

// Verifies: REQ-KER-024
TEST(Monitor, UnboundedMissingKeypointGivesStop) {
    ssm_config c = paper_config('A');
    c.n_limbs = 0;  // no skeleton: nothing can be bounded
    Fixture f(c);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[kLAnkle].valid = 0;
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_UNBOUNDED);
    EXPECT_EQ(1u, d.has_pair);  // exactly 1 (ssm.h), naming the keypoint without a robot partner
    EXPECT_EQ(0u, d.pair.person);
    EXPECT_EQ(uint32_t(kLAnkle), d.pair.human);
    EXPECT_EQ(SSM_NO_INDEX, d.pair.robot);
    // A person with no present keypoint at all also gives STOP.
    Fixture g(paper_config('A'));
    h = empty_human(g.t += 10 * kMs);
    h.n_persons = 1;
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.step(h).mode);
    // Policy STOP: any missing keypoint stops.
    ssm_config s = paper_config('A');
    s.missing_policy = SSM_MISSING_STOP;
    Fixture k(s);
    h = empty_human(k.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[kLEar].valid = 0;
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), k.step(h).mode);
}

// Verifies: REQ-KER-010, REQ-KER-026
TEST(Monitor, ApiMisuseWritesStop) {
    Fixture f(paper_config('A'));
    ssm_human_input h = empty_human(f.t);
    ssm_robot_input r = f.robot();
    ssm_decision d = blank_decision();
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step(f.mon.get(), nullptr, &r, f.t, &d));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    d = blank_decision();
    h.struct_size = 8;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(0.0, d.speed_fraction);
    h.struct_size = sizeof h;
    ssm_decision zero;
    std::memset(&zero, 0, sizeof zero);  // a zeroed decision reads STOP
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), zero.mode);
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_init(nullptr, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_reset(nullptr));
    auto fresh = std::make_unique<ssm_monitor>();
    std::memset(fresh.get(), 0, sizeof(ssm_monitor));
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_reset(fresh.get()));
    fresh->struct_size = sizeof(ssm_monitor);
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_reset(fresh.get()));
}

// Verifies: REQ-KER-026
TEST(Monitor, StateIsMemcpyable) {
    Fixture f(paper_config('A'));
    f.wrist_at(0.35);
    auto copy = std::make_unique<ssm_monitor>();
    std::memcpy(copy.get(), f.mon.get(), sizeof(ssm_monitor));
    ssm_human_input h = empty_human(f.t += 50 * kMs);
    place_person(h, 0, kCocoCount, 0.3, 0.0, 0.0);
    ssm_robot_input r = f.robot();
    ssm_decision a = blank_decision(), b = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &a));
    ASSERT_EQ(SSM_OK, ssm_monitor_step(copy.get(), &h, &r, f.t, &b));
    EXPECT_EQ(0, std::memcmp(&a, &b, sizeof a));
    EXPECT_EQ(0, std::memcmp(f.mon.get(), copy.get(), sizeof(ssm_monitor)));
}

// Verifies: REQ-KER-011, REQ-KER-013
TEST(ModeTransition, TableOfCases) {
    using ssm::detail::ModeState;
    using ssm::detail::mode_transition;
    ModeState s{SSM_MODE_NORMAL, 0, 0, 0};
    s = mode_transition(s, SSM_MODE_REDUCED, SSM_MODE_REDUCED, false, 10, 0);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), s.mode);
    s = mode_transition(s, SSM_MODE_NORMAL, SSM_MODE_NORMAL, true, 20, 0);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), s.mode);
    s = mode_transition(s, SSM_MODE_NORMAL, SSM_MODE_NORMAL, false, 30, 100);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), s.mode);
    EXPECT_EQ(1u, s.pending);
    s = mode_transition(s, SSM_MODE_NORMAL, SSM_MODE_REDUCED, false, 90, 100);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), s.mode);
    s = mode_transition(s, SSM_MODE_NORMAL, SSM_MODE_NORMAL, false, 130, 100);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), s.mode);  // least released mode of the period
}

// Slots past n_human are never read, also where the lane padding of the
// all-present path stands (3 types: padded to 4 with two lanes or four):
// valid keypoints at the robot in slots 3 and 4 change nothing.
// Verifies: REQ-KER-004, REQ-KER-074
TEST(Monitor, SlotsPastTheConfiguredTypesAreNeverRead) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 3;
    c.n_robot = 1;
    c.s_p_m = 0.5;
    c.s_p_red_m = 0.75;
    c.restart = SSM_RESTART_AUTOMATIC;
    Fixture f(c);
    for (int extra = 0; extra < 2; ++extra) {
        ssm_human_input h = empty_human(f.t += 10 * kMs);
        place_person(h, 0, 3, 3.0, 0.0, 0.0);
        if (extra == 1) {
            for (unsigned i = 3; i < 5; ++i) h.persons[0].kp[i] = {{0.0, 0.0, 0.0}, 0.9, 1, 0};
        }
        ssm_robot_input r = robot_at(f.t, 1, 0, 0, 0);
        ssm_decision d = blank_decision();
        ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode) << "extra slots " << extra;
        EXPECT_EQ(0u, d.faults);
        EXPECT_EQ(0u, d.flags & (SSM_FLAG_MISSING_BOUNDED | SSM_FLAG_MISSING_UNBOUNDED));
        EXPECT_LT(d.pair.human, 3u);
        EXPECT_NEAR(3.0, d.distance_m, 0.03);
    }
}

// The fast gate at every boundary of every field it reads (x, y, z,
// confidence, valid), in a later type of a later person: both ISA forms of
// the gate (REQ-KER-074) must pass each bad value to the detailed checks.
// Verifies: REQ-KER-020, REQ-KER-074
TEST(Monitor, FastGateAtEveryFieldBoundary) {
    Fixture f(paper_config('A'));
    const double inf = std::numeric_limits<double>::infinity();
    const double above = std::nextafter(100.0, inf);
    struct Case {
        int field;  // 0..2 coordinate, 3 confidence, 4 valid
        double value;
        uint32_t faults;
    };
    const Case cases[] = {{0, above, SSM_FAULT_RANGE},   {1, -above, SSM_FAULT_RANGE},
                          {2, above, SSM_FAULT_RANGE},   {0, 100.0, 0u},
                          {1, -100.0, 0u},               {2, -inf, SSM_FAULT_NONFINITE},
                          {0, -kNaN, SSM_FAULT_NONFINITE}, {3, std::nextafter(1.0, 2.0), SSM_FAULT_INPUT},
                          {3, 1.0, 0u},                  {3, 0.0, 0u},
                          {3, -0.0, 0u},                 {3, -std::numeric_limits<double>::denorm_min(), SSM_FAULT_INPUT},
                          {3, -kNaN, SSM_FAULT_NONFINITE}, {3, inf, SSM_FAULT_NONFINITE},
                          {4, 2.0, SSM_FAULT_INPUT}};
    for (const Case& c : cases) {
        ssm_human_input h = empty_human(f.t += kMs);
        place_person(h, 0, kCocoCount, 3, 3, 3);
        place_person(h, 1, kCocoCount, 3, -3, 3);
        ssm_human_keypoint& k = h.persons[1].kp[kCocoCount - 1];
        k.confidence = 0.5;
        if (c.field < 3) {
            (c.field == 0 ? k.p.x_m : c.field == 1 ? k.p.y_m : k.p.z_m) = c.value;
        } else if (c.field == 3) {
            k.confidence = c.value;
        } else {
            k.valid = uint32_t(c.value);
        }
        EXPECT_EQ(c.faults, f.step(h).faults) << "field " << c.field << " value " << c.value;
    }
    // Every field the gate reads bad at once (nothing in range to trip a
    // gate that compares the wrong way round).
    ssm_human_input h = empty_human(f.t += kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    for (unsigned i = 0; i < kCocoCount; ++i) h.persons[0].kp[i] = {{kNaN, -inf, inf}, kNaN, 1, 0};
    EXPECT_EQ(uint32_t(SSM_FAULT_NONFINITE), f.step(h).faults);
    // A valid flag of 2 where every other slot of the person is invalid: the
    // gate's OR of the flags is then 2 itself (3 beside a flag of 1).
    h = empty_human(f.t += kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    for (unsigned i = 0; i < kCocoCount; ++i) h.persons[0].kp[i].valid = 0;
    h.persons[0].kp[kCocoCount - 1].valid = 2;
    EXPECT_EQ(uint32_t(SSM_FAULT_INPUT), f.step(h).faults);
}

// Every operand of the input checks and of the API checks, one at a time.
// Verifies: REQ-KER-020, REQ-KER-026, REQ-KER-010, REQ-KER-024
TEST(Monitor, EachInputCheckOnItsOwn) {
    Fixture f(paper_config('A'));
    auto human_fault = [&](void (*mut)(ssm_human_keypoint&)) {
        ssm_human_input h = empty_human(f.t += kMs);
        place_person(h, 0, kCocoCount, 3, 3, 3);
        mut(h.persons[0].kp[5]);
        return f.step(h).faults;
    };
    EXPECT_EQ(SSM_FAULT_RANGE, human_fault([](ssm_human_keypoint& k) { k.p.y_m = -100.5; }));
    EXPECT_EQ(SSM_FAULT_RANGE, human_fault([](ssm_human_keypoint& k) { k.p.z_m = 101.0; }));
    EXPECT_EQ(SSM_FAULT_INPUT, human_fault([](ssm_human_keypoint& k) { k.confidence = -0.1; }));
    EXPECT_EQ(0u, human_fault([](ssm_human_keypoint& k) { k.valid = 0; k.p.x_m = 500.0; }));  // an invalid slot may hold anything finite
    auto robot_fault = [&](void (*mut)(ssm_vec3&)) {
        ssm_human_input h = empty_human(f.t += kMs);
        ssm_robot_input r = f.robot();
        mut(r.kp[2]);
        ssm_decision d = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        return d.faults;
    };
    EXPECT_EQ(SSM_FAULT_RANGE, robot_fault([](ssm_vec3& v) { v.x_m = 100.25; }));
    EXPECT_EQ(SSM_FAULT_RANGE, robot_fault([](ssm_vec3& v) { v.y_m = 200.0; }));
    EXPECT_EQ(SSM_FAULT_RANGE, robot_fault([](ssm_vec3& v) { v.z_m = -200.0; }));
    EXPECT_EQ(SSM_FAULT_NONFINITE, robot_fault([](ssm_vec3& v) { v.z_m = NAN; }));
    // API checks, one argument at a time.
    ssm_human_input h = empty_human(f.t);
    ssm_robot_input r = f.robot();
    ssm_decision d = blank_decision();
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step(nullptr, &h, &r, f.t, &d));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step(f.mon.get(), &h, nullptr, f.t, &d));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step(f.mon.get(), &h, &r, f.t, nullptr));
    r.struct_size = 3;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    r.struct_size = sizeof r;
    d.struct_size = 7;  // a wrong-sized output is not written
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(7u, d.struct_size);
    d.struct_size = sizeof d;
    f.mon->struct_size = 1;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    f.mon->struct_size = sizeof(ssm_monitor);
    ssm_config_init(nullptr);        // tolerated
    ssm_config_error_init(nullptr);  // tolerated
    ssm_config bad = paper_config('A');
    bad.s_p_m = -1;
    double buf[64];
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_separation_matrices(&bad, buf, nullptr, nullptr, 64, nullptr));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_separation_matrices(&(f.mon->cfg), nullptr, buf, nullptr, 3, nullptr));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_separation_matrices(&(f.mon->cfg), nullptr, nullptr, buf, 3, nullptr));
}

// A skeleton with a cycle: the shortest path is found through a later limb.
// Verifies: REQ-KER-024
TEST(Monitor, SkeletonShortestPathThroughACycle) {
    ssm_config c = paper_config('A');
    c.n_limbs = 3;
    c.limbs[0] = {kRWrist, kRElbow, 2.5};    // direct but long
    c.limbs[1] = {kRElbow, kRShoulder, 0.3};
    c.limbs[2] = {kRShoulder, kRWrist, 0.4};  // wrist-shoulder-elbow: 0.7 < 2.5
    Fixture f(c);
    EXPECT_NEAR(0.7, f.mon->path_m[kRWrist][kRElbow], 1e-15);
    ssm_human_input h = empty_human(f.t += kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[kRWrist].valid = 0;
    h.persons[0].kp[kRShoulder].valid = 0;
    // Wrist missing: nearest present neighbour is the elbow via the shoulder (0.7 m);
    // the shoulder is missing too, bounded from the elbow (0.3 m). Elbow 1.0 m away:
    // wrist lower bound 0.3 m < S_d_red 0.41: REDUCED, not NORMAL.
    h.persons[0].kp[kRElbow].p = {1.0, 0.0, 0.0};
    const ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
    EXPECT_NEAR(0.3, d.distance_m, 1e-12);
}

// At the full capacity of 32 human types (an even count: no lane padding),
// every type is evaluated with its own coordinates: keypoint 0 near the robot
// stops it although keypoint 31 is far away. (A mutant of the padding count,
// (n + kLanes - 0) / kLanes * kLanes, wrote past the x row into y[0] and made
// keypoint 0 look far.)
// Verifies: REQ-KER-004, REQ-KER-005, REQ-KER-008
TEST(Monitor, FullHumanCapacityUsesEveryTypesOwnCoordinates) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = SSM_MAX_HUMAN_TYPES;
    c.n_robot = 1;
    c.s_p_m = 0.1;
    c.s_p_red_m = 0.2;
    c.missing_policy = SSM_MISSING_STOP;
    Fixture f(c);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, SSM_MAX_HUMAN_TYPES, 3.0, 3.0, 3.0);
    h.persons[0].kp[0].p = {0.05, 0.0, 0.0};
    h.persons[0].kp[SSM_MAX_HUMAN_TYPES - 1].p = {50.0, 60.0, 70.0};
    ssm_robot_input r = robot_at(f.t, 1, 0, 0, 0);
    ssm_decision d = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(0u, d.pair.human);
    EXPECT_NEAR(0.05, d.distance_m, 1e-12);
    // The near keypoint in each lane group in turn, the rest 3 m away: the
    // fast column test must see it in whichever group it stands (a pass that
    // read another group's coordinates, h.y - i for h.y + i, found the column
    // clear on the x86-64-v3 build), and the pair must name it.
    for (unsigned k = 0; k < SSM_MAX_HUMAN_TYPES; ++k) {
        h = empty_human(f.t += 10 * kMs);
        place_person(h, 0, SSM_MAX_HUMAN_TYPES, 3.0, 3.0, 3.0);
        h.persons[0].kp[k].p = {0.05, 0.0, 0.0};
        r = robot_at(f.t, 1, 0, 0, 0);
        d = blank_decision();
        ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.raw_mode) << "type " << k;
        EXPECT_EQ(k, d.pair.human) << "type " << k;
        EXPECT_NEAR(0.05, d.distance_m, 1e-12) << "type " << k;
    }
}

// The same for the robot side: 64 robot keypoints, the last one next to the
// person, every other one far away.
// Verifies: REQ-KER-004, REQ-KER-005
TEST(Monitor, FullRobotCapacityUsesEveryKeypointsOwnCoordinates) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 1;
    c.n_robot = SSM_MAX_ROBOT_KEYPOINTS;
    c.s_p_m = 0.1;
    c.s_p_red_m = 0.2;
    Fixture f(c);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    place_person(h, 0, 1, 0.0, 0.0, 0.0);
    ssm_robot_input r = robot_at(f.t, SSM_MAX_ROBOT_KEYPOINTS, 5.0, 0.0, 0.0);
    r.kp[SSM_MAX_ROBOT_KEYPOINTS - 1] = {0.05, 0.0, 0.0};
    ssm_decision d = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(SSM_MAX_ROBOT_KEYPOINTS - 1, d.pair.robot);
    EXPECT_NEAR(0.05, d.distance_m, 1e-12);
}

// Boundaries that mutation testing found unguarded (tools/mutation): each
// assertion below fails for one single-token change of kernel/src.
// Verifies: REQ-KER-020, REQ-KER-021
TEST(Monitor, InputAndTimeChecksAtTheirExactLimits) {
    Fixture f(paper_config('A'));  // max ages 0.5 s
    ASSERT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    // Robot data exactly at its allowed age is not stale (the human side is tested above).
    f.t += 600 * kMs;
    ssm_human_input h = empty_human(f.t);
    ssm_robot_input r = f.robot();
    r.capture_ns = f.t - 500 * kMs;
    ssm_decision d = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(0u, d.faults);
    f.t += kMs;
    r.capture_ns = f.t - 500 * kMs - 1;  // one nanosecond too old, and newer than the last accepted
    h.capture_ns = f.t;
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(uint32_t(SSM_FAULT_STALE_ROBOT), d.faults);

    // A valid keypoint of confidence exactly 0 is in range: when another keypoint
    // sends the frame to the detailed checks, only that one's fault is reported.
    Fixture g(paper_config('A'));
    h = empty_human(g.t += 10 * kMs);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[3].confidence = 0.0;
    h.persons[0].kp[2].p.x_m = 100.5;  // RANGE: the detailed pass runs
    d = g.step(h);
    EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), d.faults);
    // Slots beyond n_human are not inputs, even when the detailed pass runs.
    h.capture_ns = g.t += 10 * kMs;
    h.persons[0].kp[kCocoCount].p = {kNaN, kNaN, kNaN};
    h.persons[0].kp[kCocoCount].confidence = 7.0;
    h.persons[0].kp[kCocoCount].valid = 1;
    d = g.step(h);
    EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), d.faults);
    h.persons[0].kp[2].p.x_m = 3.0;
    h.capture_ns = g.t += 10 * kMs;
    d = g.step(h);
    EXPECT_EQ(0u, d.faults);
}

// Verifies: REQ-KER-007, REQ-KER-013
TEST(Monitor, FlagsAreExactlyTheConditionsThatHold) {
    Fixture f(paper_config('A'));
    ssm_decision d = f.wrist_at(1.0);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.flags);  // no missing keypoint, no hold, no latch
    EXPECT_EQ(0u, d.faults);
}

// A bounded missing keypoint leaves the person on the general path; there the
// data's own mode (raw_mode) must still reach STOP, not only the commanded mode.
// Verifies: REQ-KER-024
TEST(Monitor, GeneralPathReachesStopInTheDataMode) {
    Fixture f(paper_config('A'));
    ASSERT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(2.0).mode);
    f.t += 50 * kMs;
    ssm_human_input h = f.person_with_wrist_at(0.1);
    h.persons[0].kp[kNose].valid = 0;  // missing, bounded through the skeleton
    const ssm_decision d = f.step(h);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
}

// Two human types at one position with equal S_d tie bit for bit; the
// pre-filter lets the second through for this distance (2.4 % of random
// distances do), so the tie rule itself is what names the first.
// Verifies: REQ-KER-008
TEST(Monitor, ExactTieNamesTheFirstPair) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 2;
    c.n_robot = 1;
    c.s_p_m = 0.5608489999999999;
    c.s_p_red_m = 0.75;
    c.restart = SSM_RESTART_AUTOMATIC;
    Fixture f(c);
    ssm_human_input h = empty_human(f.t += 10 * kMs);
    h.n_persons = 1;
    for (unsigned i = 0; i < 2; ++i) h.persons[0].kp[i] = {{2.6608266489465167, 0.0, 0.0}, 0.9, 1, 0};
    ssm_robot_input r = robot_at(f.t, 1, 0, 0, 0);
    ssm_decision d = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    ASSERT_EQ(1u, d.has_pair);
    // The tie is real: the pre-filter bound b = S_d + margin squares above d^2.
    const double d2 = 2.6608266489465167 * 2.6608266489465167;
    const double b = c.s_p_m + ((std::sqrt(d2) - 0.0) - c.s_p_m);
    ASSERT_LT(d2, b * b);
    EXPECT_EQ(0u, d.pair.human);
    EXPECT_EQ(0u, d.pair.robot);
}

// A cell for the smallest-margin tests below: n_human types, n_robot keypoints,
// S_p 0 (S_d is h_s), S_p_red 0.5, one limb, automatic restart.
namespace {
ssm_config margin_cell(uint32_t n_human, uint32_t n_robot, ssm_limb limb) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = n_human;
    c.n_robot = n_robot;
    c.s_p_m = 0.0;
    c.s_p_red_m = 0.5;
    c.n_limbs = 1;
    c.limbs[0] = limb;
    c.restart = SSM_RESTART_AUTOMATIC;
    return c;
}
}  // namespace

// The smallest margin within an ulp (REQ-KER-008): type 0 (S_d 0.3) at the
// next double above 0.3 has margin 2^-54; type 1 (S_d 1.5) at exactly 1.5 has
// margin 0, after it in pass order. A filter b = fl(S_d + t) squared would
// skip type 1: fl(1.5 + 2^-54) = 1.5 and fl(1.5^2) = d^2 exactly (the
// kernel's filter before Filter.v named type 0). Every pair the filter skips
// must have a margin >= t, so type 1 is named, on both paths (with type 2
// missing, bounded 0.25 m from type 0 with S_d 0: margin 0.05, the general
// path).
// Verifies: REQ-KER-008
TEST(Monitor, TheSmallestMarginIsNamedWhenItIsAnUlpBelowAnother) {
    const double x0 = std::nextafter(0.3, 1.0);
    ASSERT_EQ(0x1p-54, x0 - 0.3);
    ASSERT_EQ(1.5, 1.5 + 0x1p-54);
    for (const bool general : {false, true}) {
        ssm_config c = margin_cell(3, 1, {2, 0, 0.25});
        c.h_s_m[0] = 0.3;
        c.h_s_m[1] = 1.5;
        c.h_s_m[2] = 0.0;
        Fixture f(c);
        ssm_human_input h = empty_human(f.t += 10 * kMs);
        h.n_persons = 1;
        h.persons[0].kp[0] = {{x0, 0.0, 0.0}, 0.9, 1, 0};
        h.persons[0].kp[1] = {{1.5, 0.0, 0.0}, 0.9, 1, 0};
        h.persons[0].kp[2] = {{9.0, 0.0, 0.0}, 0.9, general ? 0u : 1u, 0};
        ssm_robot_input r = robot_at(f.t, 1, 0, 0, 0);
        ssm_decision d = blank_decision();
        ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        EXPECT_EQ(general ? uint32_t(SSM_FLAG_MISSING_BOUNDED) : 0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
        EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
        ASSERT_EQ(1u, d.has_pair);
        EXPECT_EQ(1u, d.pair.human) << (general ? "general path" : "all present");
        EXPECT_EQ(0.0, d.margin_m);
        EXPECT_EQ(1.5, d.distance_m);
    }
}

// The filters' slack matters (REQ-KER-008): the smallest margin, 1e-7 m below
// the first column's, is in the second column, 2 m away (both columns' only
// near pair is type 0, S_d 0.5). A column test or lane filter that took
// 2^-20 off instead of adding it, or squared the bound wrongly, would skip
// that column and name robot keypoint 0; so would a filter that skipped every
// column 1 m or more away. With type 1 missing (bounded 0.1 m from type 0,
// S_d 0, margin 1.9) the general path's filter is held to the same.
// Verifies: REQ-KER-008
TEST(Monitor, TheSmallestMarginInALaterColumnOneTenthOfAMicronBelow) {
    for (const bool general : {false, true}) {
        ssm_config c = margin_cell(2, 2, {1, 0, 0.1});
        c.h_s_m[0] = 0.5;
        Fixture f(c);
        ssm_human_input h = empty_human(f.t += 10 * kMs);
        h.n_persons = 1;
        h.persons[0].kp[0] = {{2.0, 0.0, 0.0}, 0.9, 1, 0};
        h.persons[0].kp[1] = {{9.0, 0.0, 0.0}, 0.9, general ? 0u : 1u, 0};
        ssm_robot_input r = robot_at(f.t, 2, 0, 0, 0);
        r.kp[1] = {1e-7, 0.0, 0.0};
        ssm_decision d = blank_decision();
        ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        EXPECT_EQ(general ? uint32_t(SSM_FLAG_MISSING_BOUNDED) : 0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
        EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
        ASSERT_EQ(1u, d.has_pair) << (general ? "general path" : "all present");
        EXPECT_EQ(0u, d.pair.human);
        EXPECT_EQ(1u, d.pair.robot) << (general ? "general path" : "all present");
        const double dx = 2.0 - 1e-7;
        EXPECT_EQ(std::sqrt(dx * dx), d.distance_m);
    }
}

// Only the configured types are evaluated (REQ-KER-004, REQ-KER-074): a cell
// of 16 types fills whole lane groups at 2 and at 4 lanes, so no lane past
// type 15 is read. A step of a 20-type cell with types 16..19 at the robot
// comes first, so that whatever its person left on the stack where the next
// step keeps its positions is a keypoint in violation; the 16-type step of a
// person 3 m away is NORMAL, its pair one of its own types.
// Verifies: REQ-KER-004, REQ-KER-074
TEST(Monitor, NoLanePastTheLastTypeIsRead) {
    ssm_config wide = margin_cell(20, 1, {1, 0, 0.1});
    ssm_config narrow = margin_cell(16, 1, {1, 0, 0.1});
    Fixture a(wide), b(narrow);
    ssm_human_input near = empty_human(a.t);
    near.n_persons = 1;
    for (unsigned i = 0; i < 20; ++i) {
        near.persons[0].kp[i] = {{i < 16 ? 3.0 : 0.0, 0.0, 0.0}, 0.9, 1, 0};
    }
    ssm_human_input far = near;
    for (unsigned i = 16; i < 20; ++i) {
        far.persons[0].kp[i] = ssm_human_keypoint{};  // not a type of the narrow cell
    }
    const ssm_robot_input r = robot_at(a.t, 1, 0, 0, 0);
    ssm_decision da = blank_decision(), db = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(a.mon.get(), &near, &r, a.t, &da));
    ASSERT_EQ(SSM_OK, ssm_monitor_step(b.mon.get(), &far, &r, b.t, &db));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), da.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), db.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), db.raw_mode);
    ASSERT_EQ(1u, db.has_pair);
    EXPECT_LT(db.pair.human, 16u);
    EXPECT_EQ(3.0, db.distance_m);
}

// Exact equality at the squared thresholds of the data path (REQ-KER-005):
// with S_d_red = 1.0 exactly, the stored squared threshold is 1 + 2^-30
// (REQ-KER-032's margin), and x = 1 + 2^-31 has fl(x * x) = 1 + 2^-30
// exactly; that distance is a violation of S_d_red, and of S_d + hysteresis.
// Verifies: REQ-KER-005, REQ-KER-013, REQ-KER-032
TEST(Monitor, SquaredThresholdEqualityOnTheDataPath) {
    const double x = 1.0 + 0x1p-31;
    ASSERT_EQ(1.0 + 0x1p-30, x * x);
    ASSERT_EQ(1.0 + 0x1p-30, 1.0 * 1.0 + SSM_SQUARED_MARGIN_M2);
    ssm_config c = paper_config('A');
    c.h_compen_m[kRWrist] = 0.25;
    c.r_compen_m[kEndEffector] = 0.0;
    c.s_p_m = 0.25;      // S_d = 0.5
    c.s_p_red_m = 0.75;  // S_d_red = 1.0
    Fixture f(c);
    const ssm_decision red = f.wrist_at(x);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), red.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), red.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.wrist_at(std::nextafter(x, 2.0) + 1e-6).mode);
    // Hysteresis 0.5: leaving STOP needs d beyond S_d + 0.5 = 1.0; at x the
    // relaxed decision is still STOP, so STOP holds although the data say REDUCED.
    c.hysteresis_m = 0.5;
    Fixture g(c);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.wrist_at(0.1).mode);
    const ssm_decision held = g.wrist_at(x);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), held.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), held.mode);
}

// The hysteresis of the general path (a bounded missing keypoint elsewhere)
// widens S_d_red too: REDUCED holds while d is within S_d_red + hysteresis.
// Verifies: REQ-KER-013, REQ-KER-024
TEST(Monitor, GeneralPathHysteresisHoldsReduced) {
    ssm_config c = paper_config('A');  // S_d = 0.26, S_d_red = 0.41 for wrist / end effector
    c.hysteresis_m = 0.05;
    Fixture f(c);
    auto at = [&](double d) {
        f.t += 50 * kMs;
        ssm_human_input h = f.person_with_wrist_at(d);
        h.persons[0].kp[kNose].valid = 0;  // missing, bounded through the skeleton: the general path
        return f.step(h);
    };
    ASSERT_EQ(uint32_t(SSM_MODE_STOP), at(0.2).mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), at(0.35).mode);  // beyond 0.26 + 0.05
    const ssm_decision d = at(0.44);                       // beyond 0.41, within 0.41 + 0.05
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), at(0.47).mode);
}

// And STOP: on the general path a STOP holds while d is within S_d + hysteresis
// (released by the hysteresis-widened S_d, not a narrowed one).
// Verifies: REQ-KER-013, REQ-KER-024
TEST(Monitor, GeneralPathHysteresisHoldsStop) {
    ssm_config c = paper_config('A');  // S_d = 0.26, S_d_red = 0.41 for wrist / end effector
    c.hysteresis_m = 0.05;
    Fixture f(c);
    auto at = [&](double d) {
        f.t += 50 * kMs;
        ssm_human_input h = f.person_with_wrist_at(d);
        h.persons[0].kp[kNose].valid = 0;  // the general path
        return f.step(h);
    };
    ASSERT_EQ(uint32_t(SSM_MODE_STOP), at(0.2).mode);
    const ssm_decision held = at(0.29);  // beyond 0.26, within 0.26 + 0.05
    EXPECT_TRUE(held.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), held.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), held.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), at(0.32).mode);
}

// The equality at S_d + hysteresis on the general path: a distance whose
// square is exactly that threshold's inflated square holds STOP.
// Verifies: REQ-KER-013, REQ-KER-024, REQ-KER-032
TEST(Monitor, GeneralPathStopHysteresisEquality) {
    const double x = 1.0 + 0x1p-31;
    ASSERT_EQ(1.0 + 0x1p-30, x * x);
    ssm_config c = paper_config('A');
    c.h_compen_m[kRWrist] = 0.25;
    c.r_compen_m[kEndEffector] = 0.0;
    c.s_p_m = 0.5;          // S_d = 0.75
    c.s_p_red_m = 0.6;      // S_d_red = 0.85
    c.hysteresis_m = 0.25;  // S_d + hysteresis = 1.0
    Fixture f(c);
    auto at = [&](double d) {
        f.t += 50 * kMs;
        ssm_human_input h = f.person_with_wrist_at(d);
        h.persons[0].kp[kNose].valid = 0;  // the general path
        return f.step(h);
    };
    ASSERT_EQ(uint32_t(SSM_MODE_STOP), at(0.5).mode);
    const ssm_decision held = at(x);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), held.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), held.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), at(std::nextafter(x, 2.0) + 1e-6).mode);  // within S_d_red + hysteresis
}

// The same equality at S_d_red + hysteresis on the general path: a distance
// whose square is exactly that threshold's inflated square holds REDUCED.
// Verifies: REQ-KER-013, REQ-KER-024, REQ-KER-032
TEST(Monitor, GeneralPathReducedHysteresisEquality) {
    const double x = 1.0 + 0x1p-31;
    ASSERT_EQ(1.0 + 0x1p-30, x * x);
    ssm_config c = paper_config('A');
    c.h_compen_m[kRWrist] = 0.25;
    c.r_compen_m[kEndEffector] = 0.0;
    c.s_p_m = 0.25;      // S_d = 0.5
    c.s_p_red_m = 0.5;   // S_d_red = 0.75
    c.hysteresis_m = 0.25;  // S_d_red + hysteresis = 1.0
    Fixture f(c);
    auto at = [&](double d) {
        f.t += 50 * kMs;
        ssm_human_input h = f.person_with_wrist_at(d);
        h.persons[0].kp[kNose].valid = 0;  // the general path
        return f.step(h);
    };
    ASSERT_EQ(uint32_t(SSM_MODE_REDUCED), at(0.9).mode);  // from the initial STOP: within 1.0
    const ssm_decision held = at(x);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), held.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), held.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), at(std::nextafter(x, 2.0) + 1e-6).mode);
}

// At full capacity (SSM_MAX_HUMAN_TYPES types, a chain of limbs through all
// of them) a missing keypoint is bounded through its neighbour; the search
// for the neighbour reads only the configured types (under UBSan a read past
// the last type is an out-of-bounds index, not a silent neighbour), and a
// tracked person's track rows are written for the configured types only.
// Verifies: REQ-KER-024, REQ-KER-072
TEST(Monitor, AMissingKeypointAtFullCapacityIsBoundedThroughTheSkeleton) {
    ssm_config c = paper_config('A');
    c.n_human = SSM_MAX_HUMAN_TYPES;
    for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i) {
        c.h_s_m[i] = 0.1;
        c.h_compen_m[i] = 0.0;
    }
    c.n_limbs = SSM_MAX_HUMAN_TYPES - 1;
    for (uint32_t k = 0; k + 1 < SSM_MAX_HUMAN_TYPES; ++k) c.limbs[k] = ssm_limb{k, k + 1, 0.1};
    c.n_pair_offsets = 0;
    c.reach_speed_m_s = 1.6;  // tracking on (the reach bound's gap > 0)
    c.reach_gap_s = 0.2;
    Fixture f(c);
    f.t += 50 * kMs;
    ssm_human_input h = empty_human(f.t);
    h.n_persons = 1;
    for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i)
        h.persons[0].kp[i] = ssm_human_keypoint{{2.0 + 0.01 * i, 0.0, 0.0}, 0.9, 1u, 0u};
    h.persons[0].kp[SSM_MAX_HUMAN_TYPES - 1].valid = 0;  // the last type: bounded at type 30, 0.1 m
    h.persons[0].kp[0].valid = 0;                        // and the first: at type 1
    h.persons[0].id = 3;  // tracked: its track's rows are every type's too
    h.persons[1].kp[0] = ssm_human_keypoint{{2.0, 0.0, 0.0}, 0.9, 1u, 0u};  // past n_persons (the bytes after type 31)
    const ssm_decision d = f.step(h);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_FALSE(d.flags & SSM_FLAG_MISSING_UNBOUNDED);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);  // 2 m from the end effector
    EXPECT_EQ(0u, d.faults);
}

// Of two present neighbours at the same summed limb length, the missing
// keypoint is evaluated at the one with the lower type index.
// Verifies: REQ-KER-024
TEST(Monitor, MissingKeypointTieTakesTheLowerNeighbour) {
    ssm_config c = paper_config('A');
    c.n_limbs = 2;
    c.limbs[0] = {kNeck, kNose, 1.0};
    c.limbs[1] = {kNeck, kRWrist, 1.0};
    Fixture f(c);
    f.t += 50 * kMs;
    ssm_human_input h = f.person_with_wrist_at(1.0);  // nose far away, wrist 1 m out
    h.persons[0].kp[kNeck].valid = 0;
    const ssm_decision d = f.step(h);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    // At the nose (+1 m) the neck is far; at the wrist (+1 m) it would be a STOP.
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
    // The same limbs with the wrist first in index order: the wrist is then
    // not lower, so the nose stays the one used (the order of limbs does not matter).
    c.limbs[0] = {kNeck, kRWrist, 1.0};
    c.limbs[1] = {kNeck, kNose, 1.0};
    Fixture g(c);
    g.t += 50 * kMs;
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), g.step(h).mode);
}

// The input checks' fast gate and their detailed pass at their edges (killers
// of surviving mutants, tools/mutation full run):
// - every robot coordinate NaN (or beyond the range) and nobody seen: the fast
//   gate must still send the step to the detailed pass (fault, STOP);
// - a coordinate exactly at SSM_MAX_COORD_M is in range, also in the detailed pass
//   (sent there by an invalid slot's out-of-range coordinate, which it accepts);
// - robot slots past n_robot and person slots past n_persons are not inputs:
//   a NaN there, or a stale person repeating a real one's id, is no fault.
// Verifies: REQ-KER-020, REQ-KER-031, REQ-KER-072
TEST(Monitor, InputChecksAtTheirEdges) {
    Fixture f(paper_config('A'));
    auto step = [&](const ssm_human_input& h, const ssm_robot_input& r) {
        ssm_decision d = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
        return d;
    };
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), 200.0}) {
        f.t += kMs;
        ssm_robot_input r = f.robot();
        for (unsigned j = 0; j < kRobotCount; ++j) r.kp[j] = ssm_vec3{bad, bad, bad};
        const ssm_decision d = step(empty_human(f.t), r);
        EXPECT_EQ(uint32_t(std::isnan(bad) ? SSM_FAULT_NONFINITE : SSM_FAULT_RANGE), d.faults) << bad;
        EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    }
    f.t += kMs;
    ssm_human_input h = empty_human(f.t);
    place_person(h, 0, kCocoCount, 3, 3, 3);
    h.persons[0].kp[3].p = ssm_vec3{SSM_MAX_COORD_M, -SSM_MAX_COORD_M, SSM_MAX_COORD_M};
    h.persons[0].kp[5].valid = 0;
    h.persons[0].kp[5].p.x_m = 500.0;  // sends the step to the detailed pass, which accepts it
    ssm_robot_input r = f.robot();
    r.kp[kRobotElbow] = ssm_vec3{-SSM_MAX_COORD_M, SSM_MAX_COORD_M, 3.0};
    r.kp[kRobotCount] = ssm_vec3{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};  // past n_robot
    h.persons[1] = h.persons[0];  // past n_persons, with person 0's id
    h.persons[0].id = h.persons[1].id = 5u;
    const ssm_decision d = step(h, r);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
}

// Each person passes the gate just before its pairs are evaluated, and the
// first gate that flags classifies the whole input: the fault bits are those
// of checking everything first, a later person's fault discards what the
// earlier ones gave, and a gate that flags after the classification accepted
// the input (an invalid slot's out-of-range coordinate) changes nothing.
// Verifies: REQ-KER-020, REQ-KER-008
TEST(Monitor, GateOfEachPersonBeforeItsPairs) {
    Fixture f(paper_config('A'));
    // Person 0 at the end effector (STOP), person 1 with a NaN: a fault,
    // STOP, and no pair from person 0's evaluation.
    ssm_human_input h = f.person_with_wrist_at(0.05);
    place_person(h, 1, kCocoCount, 3, -3, 3);
    h.persons[1].kp[kCocoCount - 1].p.y_m = kNaN;
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_FAULT_NONFINITE), d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(0u, d.has_pair);
    // Person 0's invalid slot sends the step to the classification, which
    // also finds person 1's NaN.
    f.t += kMs;
    h = f.person_with_wrist_at(2.0);
    h.persons[0].kp[kNose].valid = 0;
    h.persons[0].kp[kNose].p.x_m = 500.0;
    place_person(h, 1, kCocoCount, 3, -3, 3);
    h.persons[1].kp[2].p.z_m = kNaN;
    EXPECT_EQ(uint32_t(SSM_FAULT_NONFINITE), f.step(h).faults);
    // Both persons with such a slot: accepted, both evaluated (person 1's
    // wrist at 0.3 m of the end effector gives REDUCED and the pair).
    f.t += kMs;
    h = f.person_with_wrist_at(2.0);
    h.persons[0].kp[kNose].valid = 0;
    h.persons[0].kp[kNose].p.x_m = 500.0;
    h.n_persons = 2;
    h.persons[1] = f.person_with_wrist_at(0.3).persons[0];
    h.persons[1].kp[kNose].valid = 0;
    h.persons[1].kp[kNose].p.x_m = -500.0;
    d = f.step(h);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(1u, d.has_pair);
    EXPECT_EQ(1u, d.pair.person);
    EXPECT_EQ(uint32_t(kRWrist), d.pair.human);
}

// The time history keeps the latest accepted values: a step with a time
// fault does not move it, so the clock stays checked against the last good step.
// Verifies: REQ-KER-021
TEST(Monitor, TimeHistoryMovesOnlyOnAcceptedSteps) {
    Fixture f(paper_config('A'));
    ssm_robot_input r = f.robot();
    ssm_decision d = blank_decision();
    auto step = [&](long long now, long long capture) {
        ssm_human_input h = f.person_with_wrist_at(2.0);
        h.capture_ns = capture;
        r.capture_ns = capture;
        EXPECT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, now, &d));
        return d.faults;
    };
    const long long t = f.t;
    EXPECT_EQ(0u, step(t, t - 10 * kMs));
    // The clock goes back (captures are before now, so only the clock is wrong).
    EXPECT_EQ(uint32_t(SSM_FAULT_TIME), step(t - 5 * kMs, t - 10 * kMs));
    // Still behind the last accepted step: still a time fault.
    EXPECT_EQ(uint32_t(SSM_FAULT_TIME), step(t - 2 * kMs, t - 10 * kMs));
    EXPECT_EQ(0u, step(t + kMs, t - 10 * kMs));
    // A capture older than the last accepted one (same clock direction).
    EXPECT_EQ(0u, step(t + 2 * kMs, t));
    EXPECT_EQ(uint32_t(SSM_FAULT_TIME), step(t + 3 * kMs, t - kMs));
}

// Person slots beyond n_persons are never read, also when the detailed input
// classification runs (here because of an out-of-range coordinate in a slot
// marked invalid, which it then accepts).
// Verifies: REQ-KER-020, REQ-KER-031
TEST(Monitor, PersonSlotsBeyondTheCountAreNotRead) {
    Fixture f(paper_config('A'));
    f.t += 50 * kMs;
    ssm_human_input h = f.person_with_wrist_at(2.0);
    h.persons[0].kp[kLEar].valid = 0;
    h.persons[0].kp[kLEar].p = {1e6, 0.0, 0.0};  // invalid slot: its coordinates do not count
    for (auto& k : h.persons[1].kp) {
        k.p = {kNaN, kNaN, kNaN};
        k.valid = 1;
    }
    const ssm_decision d = f.step(h);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
}

// A pair offset counts only within n_pair_offsets (REQ-KER-002): the slot
// past the count does not change the pair's thresholds.
// Verifies: REQ-KER-002
TEST(Monitor, PairOffsetSlotsBeyondTheCountAreIgnored) {
    ssm_config c = paper_config('A');
    c.n_pair_offsets = 0;
    c.pair_offsets[0] = {kRWrist, kEndEffector, 1.0};
    Fixture f(c);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(0.30).mode);  // S_d 0.26, not 1.26
    c.n_pair_offsets = 1;
    Fixture g(c);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), g.wrist_at(0.30).mode);
}

// With an odd number of human types the last lane group is padded with the
// last type: its coordinates (all three) and its thresholds, never those of
// the configuration slot past n_human, which is not part of the
// configuration and may hold anything.
// Verifies: REQ-KER-004, REQ-KER-005
TEST(Monitor, OddTypeCountPadsWithTheLastTypeOnly) {
    ssm_config c = paper_config('A');
    c.n_human = 3;  // nose, neck, r_shoulder
    c.n_limbs = 1;  // nose - neck
    c.limbs[0] = {kNose, kNeck, 0.3};
    for (unsigned i = 3; i < SSM_MAX_HUMAN_TYPES; ++i) {
        c.h_compen_m[i] = 5.0;  // slots past the count: ignored
        c.h_s_m[i] = 5.0;
    }
    Fixture f(c);
    auto person = [&](double z_last) {
        ssm_human_input h = empty_human(f.t += 50 * kMs);
        h.n_persons = 1;
        for (unsigned i = 0; i < 3; ++i) {
            h.persons[0].kp[i].p = {1.0, 0.2 * i, 0.0};
            h.persons[0].kp[i].confidence = 0.9;
            h.persons[0].kp[i].valid = 1;
        }
        h.persons[0].kp[2].p = {0.1, 0.0, z_last};  // r_shoulder: 3 m above the end effector
        return h;
    };
    ssm_human_input h = person(3.0);
    // Zero bytes below: a lane the step forgot to fill holds 0.0 (a point at
    // the robot's origin) rather than whatever an earlier call left there.
    ssm_test::fill_stack(0x00);
    ssm_decision d = f.step(h);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode) << "a padding lane used a threshold or coordinate of no type";
    h = person(0.2);  // the real last type close: STOP from its own lane
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), f.step(h).mode);
}

// The general path reads only the configured robot keypoints: with the stack
// below zeroed, a robot slot past n_robot would be a keypoint at the origin
// (its threshold 0 + ext), and a person whose wrist is at the origin while
// every real robot keypoint is 5 m away would stop the robot.
// Verifies: REQ-KER-024
TEST(Monitor, GeneralPathReadsOnlyTheConfiguredRobotKeypoints) {
    Fixture f(paper_config('A'));
    f.t += 50 * kMs;
    ssm_human_input h = f.person_with_wrist_at(0.0);
    h.persons[0].kp[kNose].valid = 0;  // missing, bounded through the skeleton: the general path
    ssm_robot_input r = robot_at(f.t, kRobotCount, 5.0, 5.0, 5.0);
    ssm_decision d = blank_decision();
    ssm_test::fill_stack(0x00);
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode) << "a robot slot past n_robot was evaluated";
}

// Exact equality at the data path's own squared thresholds (every keypoint
// present, the two-lane form): S_d = 1.0 exactly, stored squared as
// 1 + 2^-30, reached by x = 1 + 2^-31. A distance whose square equals it is a
// violation of S_d (STOP, not REDUCED); with S_d_red + hysteresis = 1.0 it
// holds REDUCED (killers of surviving mutants, tools/mutation seed 7).
// Verifies: REQ-KER-005, REQ-KER-013, REQ-KER-032
TEST(Monitor, PresentPathSquaredEqualityAtStopAndReducedHysteresis) {
    const double x = 1.0 + 0x1p-31;
    ASSERT_EQ(1.0 + 0x1p-30, x * x);
    ssm_config c = paper_config('A');
    c.h_compen_m[kRWrist] = 0.25;
    c.r_compen_m[kEndEffector] = 0.0;
    c.s_p_m = 0.75;      // S_d = 1.0
    c.s_p_red_m = 1.25;  // S_d_red = 1.5
    Fixture f(c);
    const ssm_decision stop = f.wrist_at(x);
    EXPECT_EQ(0u, stop.flags & (SSM_FLAG_MISSING_BOUNDED | SSM_FLAG_MISSING_UNBOUNDED));  // the data path
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), stop.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.wrist_at(std::nextafter(x, 2.0) + 1e-6).raw_mode);
    ssm_config h = c;
    h.s_p_m = 0.25;          // S_d = 0.5
    h.s_p_red_m = 0.5;       // S_d_red = 0.75
    h.hysteresis_m = 0.25;   // S_d_red + hysteresis = 1.0
    Fixture g(h);
    ASSERT_EQ(uint32_t(SSM_MODE_REDUCED), g.wrist_at(0.9).mode);  // from the initial STOP: within 1.0
    const ssm_decision held = g.wrist_at(x);
    EXPECT_EQ(0u, held.flags & (SSM_FLAG_MISSING_BOUNDED | SSM_FLAG_MISSING_UNBOUNDED));
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), held.raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), held.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), g.wrist_at(std::nextafter(x, 2.0) + 1e-6).mode);
}

// Confidence 0 and 1 are inside [0, 1] (no INPUT fault); just above 1 is a
// fault (killer of a surviving mutant, tools/mutation seed 7).
// Verifies: REQ-KER-020
TEST(Monitor, ConfidenceAtZeroAndOneIsValid) {
    Fixture f(paper_config('A'));
    ssm_human_input h = f.person_with_wrist_at(2.0);
    for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i) h.persons[0].kp[i].confidence = 1.0;
    EXPECT_EQ(0u, f.step(h).faults);
    h.persons[0].kp[kNose].confidence = 0.0;  // measured, confidence 0: missing, bounded, no fault
    f.t += 50 * kMs;
    h.capture_ns = f.t;
    const ssm_decision d = f.step(h);
    EXPECT_EQ(0u, d.faults);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    h.persons[0].kp[kNose].confidence = std::nextafter(1.0, 2.0);
    f.t += 50 * kMs;
    h.capture_ns = f.t;
    EXPECT_EQ(uint32_t(SSM_FAULT_INPUT), f.step(h).faults);
    // The same on the detailed classification, which runs only when the fast
    // gate fails (here: a coordinate beyond 100 m): confidences 0 and 1 add no
    // INPUT fault to the RANGE fault.
    Fixture g(paper_config('A'));
    ssm_human_input r = g.person_with_wrist_at(2.0);
    r.persons[0].kp[kLAnkle].p.x_m = 150.0;
    r.persons[0].kp[kNose].confidence = 1.0;
    r.persons[0].kp[kNeck].confidence = 0.0;
    EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), g.step(r).faults);
}

// Robot data out of order on its own (the human data and the clock move on).
// Verifies: REQ-KER-021
TEST(Monitor, OutOfOrderRobotDataAloneIsATimeFault) {
    Fixture f(paper_config('A'));
    ASSERT_EQ(0u, f.wrist_at(2.0).faults);
    const int64_t last_robot = f.t;
    f.t += 20 * kMs;
    ssm_human_input h = f.person_with_wrist_at(2.0);
    ssm_robot_input r = f.robot();
    r.capture_ns = last_robot - 10 * kMs;  // 30 ms old: not stale, but before the last accepted robot data
    ssm_decision d = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &d));
    EXPECT_EQ(uint32_t(SSM_FAULT_TIME), d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
}

// ---- The iso15066 speed policy (spec/iso15066.md)
namespace {
// Two human types joined by a 0.3 m limb, one robot keypoint at the origin;
// every pair's offsets sum to 0.15 m, so level k's threshold is 0.15 + S_p[k]:
// 0.35, 0.45, 0.55, 0.65, 0.75 for the fractions 0, 1/4, 1/2, 3/4, 1.
ssm_config iso_config(double hysteresis = 0.0, double hold_s = 0.0, double min_fraction = 0.0) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 2;
    c.n_robot = 1;
    c.h_s_m[0] = c.h_s_m[1] = 0.1;
    c.r_s_m[0] = 0.05;
    c.s_p_m = 0.2;
    c.s_p_red_m = 0.6;
    c.hysteresis_m = hysteresis;
    c.hold_s = hold_s;
    c.restart = SSM_RESTART_AUTOMATIC;
    c.n_limbs = 1;
    c.limbs[0] = ssm_limb{0, 1, 0.3};
    c.speed_policy = SSM_SPEED_ISO15066;
    c.n_speed_levels = 5;
    c.min_speed_fraction = min_fraction;
    const double table[5] = {0.2, 0.3, 0.4, 0.5, 0.6};
    for (unsigned k = 0; k < 5; ++k) c.speed_s_p_m[k] = table[k];
    return c;
}

// The monitor of Fixture, with one robot keypoint at the origin.
struct Iso : Fixture {
    using Fixture::Fixture;
    // Type 0 at distance d along +x, type 1 (present unless `missing1`) 1 m further.
    ssm_decision at(double d, bool missing1 = false, long long dt = 50 * kMs) {
        t += dt;
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        h.persons[0].kp[0] = ssm_human_keypoint{{d, 0.0, 0.0}, 0.9, 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{d + 1.0, 0.0, 0.0}, 0.9, missing1 ? 0u : 1u, 0u};
        return step(h);
    }
    ssm_decision step(const ssm_human_input& h) {
        ssm_robot_input r = robot_at(t, 1, 0, 0, 0);
        ssm_decision out = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(mon.get(), &h, &r, t, &out));
        return out;
    }
};
}  // namespace

// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, TheLargestLevelEveryPairClears) {
    Iso f(iso_config());
    struct Row { double d; double fraction; uint32_t mode; };
    const Row rows[] = {{1.0, 1.0, SSM_MODE_NORMAL},   {0.76, 1.0, SSM_MODE_NORMAL},
                        {0.75, 0.75, SSM_MODE_REDUCED}, {0.70, 0.75, SSM_MODE_REDUCED},
                        {0.65, 0.5, SSM_MODE_REDUCED},  {0.50, 0.25, SSM_MODE_REDUCED},
                        {0.45, 0.0, SSM_MODE_STOP},     {0.10, 0.0, SSM_MODE_STOP}};
    for (const Row& r : rows) {
        const ssm_decision d = f.at(r.d);
        EXPECT_EQ(r.fraction, d.speed_fraction) << "at " << r.d;  // equality counts as a violation
        EXPECT_EQ(r.mode, d.mode) << "at " << r.d;
        EXPECT_EQ(r.mode, d.raw_mode) << "at " << r.d;
        EXPECT_EQ(0u, d.faults);
        ASSERT_EQ(1u, d.has_pair);
        EXPECT_EQ(0u, d.pair.human);
        // The threshold of the commanded level: 0.15 + S_p[k].
        const double thr = 0.15 + (0.2 + 0.1 * (r.fraction * 4.0));
        EXPECT_NEAR(thr, d.threshold_m, 1e-12) << "at " << r.d;
        EXPECT_NEAR(r.d - thr, d.margin_m, 1e-12) << "at " << r.d;
    }
}

// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, FallsMonotonicallyAndReachesZeroByTheFirstLevelsThreshold) {
    Iso f(iso_config());
    double last = 1.0;
    for (int k = 0; k <= 1000; ++k) {
        const double d = 1.2 - 0.0011 * k;  // approaching
        const ssm_decision out = f.at(d);
        EXPECT_LE(out.speed_fraction, last) << "at " << d;
        last = out.speed_fraction;
        // The reference: the largest fraction whose real threshold d exceeds.
        double want = 0.0;
        for (int l = 4; l >= 1; --l) {
            if (d > 0.15 + 0.2 + 0.1 * l + 1e-9) { want = l / 4.0; break; }
            if (d > 0.15 + 0.2 + 0.1 * l - 1e-9) { want = -1.0; break; }  // too near a boundary to say
        }
        if (want >= 0.0) {
            EXPECT_EQ(want, out.speed_fraction) << "at " << d;
        }
        if (d <= 0.45) {
            EXPECT_EQ(0.0, out.speed_fraction) << "at " << d;
        }
    }
}

// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, BelowTheMinimumUsefulFractionCommandsZero) {
    Iso f(iso_config(0.0, 0.0, 0.6));
    EXPECT_EQ(0.75, f.at(0.70).speed_fraction);
    const ssm_decision d = f.at(0.60);  // level 2 (0.5) < 0.6
    EXPECT_EQ(0.0, d.speed_fraction);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.raw_mode);
}

// The minimum useful fraction is inclusive: a level whose fraction equals it is
// commanded (0 only below it).
// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, ALevelAtTheMinimumUsefulFractionIsCommanded) {
    Iso f(iso_config(0.0, 0.0, 0.25));
    EXPECT_EQ(0.25, f.at(0.50).speed_fraction);  // level 1 (0.25) clears 0.45, not 0.55
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), f.at(0.50).mode);
}

// Verifies: REQ-KER-071, REQ-KER-011, REQ-KER-012
TEST(SpeedPolicyIso, ALevelUpNeedsTheHysteresisClearForTheHoldTime) {
    Iso f(iso_config(0.05, 0.1));
    EXPECT_EQ(0.0, f.at(0.50).speed_fraction);  // level 1 needs 0.45 + 0.05 clear from STOP
    EXPECT_EQ(0.0, f.at(0.52).speed_fraction);  // clear: held
    ssm_decision d = f.at(0.52, false, 200 * kMs);
    EXPECT_EQ(0.25, d.speed_fraction);
    d = f.at(0.58);  // raw level 2, but not clear by the hysteresis (0.60)
    EXPECT_EQ(0.25, d.speed_fraction);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.raw_mode);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_HOLDING);
    d = f.at(0.62);  // clear by the hysteresis: held
    EXPECT_EQ(0.25, d.speed_fraction);
    EXPECT_NE(0u, d.flags & SSM_FLAG_HOLDING);
    d = f.at(0.62, false, 100 * kMs);
    EXPECT_EQ(0.5, d.speed_fraction);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_HOLDING);
    d = f.at(0.40);  // down at once
    EXPECT_EQ(0.0, d.speed_fraction);
}

// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, WithoutHysteresisALevelUpFollowsTheData) {
    Iso f(iso_config());
    EXPECT_EQ(0.0, f.at(0.30).speed_fraction);
    EXPECT_EQ(1.0, f.at(0.90).speed_fraction);
}

// Verifies: REQ-KER-071, REQ-KER-024
TEST(SpeedPolicyIso, MissingKeypointsFaultsAndNobody) {
    Iso f(iso_config());
    // Type 1 missing: bounded through the limb at type 0's position, 0.3 m wider.
    ssm_decision d = f.at(0.90, true);  // 0.90 > 0.55 + 0.3, not > 0.65 + 0.3
    EXPECT_EQ(0.5, d.speed_fraction);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
    d = f.at(0.98, true);
    EXPECT_EQ(0.75, d.speed_fraction);
    d = f.at(1.06, true);
    EXPECT_EQ(1.0, d.speed_fraction);
    // Both missing: unbounded, STOP with the keypoint named.
    f.t += 50 * kMs;
    ssm_human_input h = empty_human(f.t);
    h.n_persons = 1;
    d = f.step(h);
    EXPECT_EQ(0.0, d.speed_fraction);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_UNBOUNDED);
    EXPECT_EQ(SSM_NO_INDEX, d.pair.robot);
    // Nobody: the top level, no pair.
    f.t += 50 * kMs;
    d = f.step(empty_human(f.t));
    EXPECT_EQ(1.0, d.speed_fraction);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.has_pair);
    // A fault: 0.
    f.t += 50 * kMs;
    ssm_human_input nan = empty_human(f.t);
    place_person(nan, 0, 2, 2.0, 0.0, 0.0);
    nan.persons[0].kp[0].p.x_m = kNaN;
    d = f.step(nan);
    EXPECT_EQ(0.0, d.speed_fraction);
    EXPECT_NE(0u, d.faults & SSM_FAULT_NONFINITE);
    // Reset: level 0 again.
    EXPECT_EQ(1.0, f.at(2.0).speed_fraction);
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(f.mon.get()));
    EXPECT_EQ(0u, f.mon->level);
    EXPECT_EQ(0u, f.mon->level_pending);
}

// Verifies: REQ-KER-071
TEST(SpeedPolicyIso, PairOffsetsEnterTheLevelThresholds) {
    ssm_config c = iso_config();
    c.n_pair_offsets = 1;
    c.pair_offsets[0] = ssm_pair_offset{0, 0, 0.1};
    Iso f(c);
    EXPECT_EQ(0.5, f.at(0.70).speed_fraction);  // 0.70 > 0.55 + 0.1, not > 0.65 + 0.1
    EXPECT_NEAR(0.65, f.at(0.70).threshold_m, 1e-12);
}

// Verifies: REQ-KER-071
// The level search when its first two probes miss. A table flat from level 5
// (S_p 0.5 m, threshold 0.65 m) and the person 0.3 nm beyond 0.65 m: the
// smallest-margin estimate says every level clears (0.3 nm > 0), the proved
// comparison (d^2 > threshold^2 + 2^-30 m^2, about 0.7 nm here) says none
// above 4 does. The search must still find level 4 by bisection, which this
// distance is the only way to reach in a test.
TEST(SpeedPolicyIso, TheLevelSearchFindsTheLevelWhenTheEstimateIsFarOff) {
    ssm_config c = iso_config();
    c.n_speed_levels = 17;
    const double low[5] = {0.2, 0.25, 0.3, 0.35, 0.4};
    for (unsigned k = 0; k < 17; ++k) c.speed_s_p_m[k] = k < 5 ? low[k] : 0.5;
    Iso f(c);
    const ssm_decision in_band = f.at(0.65 + 3e-10);
    EXPECT_EQ(4.0 / 16.0, in_band.speed_fraction);
    EXPECT_EQ(SSM_MODE_REDUCED, in_band.mode);
    EXPECT_NEAR(0.55, in_band.threshold_m, 1e-12);
    // Beyond the band every level clears; below 0.55 m level 3 is the last.
    EXPECT_EQ(1.0, f.at(0.65 + 2e-9).speed_fraction);
    EXPECT_EQ(3.0 / 16.0, f.at(0.52).speed_fraction);
}

// Verifies: REQ-KER-071, REQ-KER-032
// Exact equality in the level search's comparison: level 3's threshold is 1.0
// exactly (h_s 0.25 + S_p 0.75, r_s 0), stored squared as 1 + 2^-30 and reached
// by x = 1 + 2^-31: a violation (as everywhere: equality violates), so level 2.
TEST(SpeedPolicyIso, ALevelsThresholdReachedExactlyIsViolated) {
    const double x = 1.0 + 0x1p-31;
    ASSERT_EQ(1.0 + 0x1p-30, x * x);
    ssm_config c = iso_config();
    c.h_s_m[0] = c.h_s_m[1] = 0.25;
    c.r_s_m[0] = 0.0;
    c.s_p_m = 0.25;
    c.s_p_red_m = 0.75;
    c.n_speed_levels = 4;
    const double table[4] = {0.25, 0.5, 0.625, 0.75};  // thresholds 0.5, 0.75, 0.875, 1.0
    for (unsigned k = 0; k < 4; ++k) c.speed_s_p_m[k] = table[k];
    Iso f(c);
    EXPECT_EQ(2.0 / 3.0, f.at(x).speed_fraction);
    EXPECT_EQ(1.0, f.at(std::nextafter(x, 2.0) + 1e-6).speed_fraction);
}

// ---- The robot's speed toward the person (REQ-KER-073)

namespace {
// iso_config() with directed columns: column q (phi = q/8) at level k is
// S_p[k] - 0.2 (1 - q/8) k/4, so level k's threshold for a present keypoint
// with the robot moving straight away (q = 0) is 0.35 + 0.05 k; v_r = 1 m/s.
ssm_config directed_config() {
    ssm_config c = iso_config();
    c.directed_speed = 1;
    c.speed_v_r_m_s = 1.0;
    for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q)
        for (unsigned k = 0; k < 5; ++k)
            c.speed_s_p_dir_m[q][k] = c.speed_s_p_m[k] - 0.2 * (1.0 - q / 8.0) * (k / 4.0);
    return c;
}

// Iso with the robot keypoint's velocity given (has = 1) or not (has = 0).
struct Directed : Iso {
    using Iso::Iso;
    ssm_vec3 v{0.0, 0.0, 0.0};
    uint32_t has = 1u;
    ssm_decision step(const ssm_human_input& h) {
        ssm_robot_input r = robot_at(t, 1, 0, 0, 0);
        r.has_velocity = has;
        r.v[0] = v;
        ssm_decision out = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(mon.get(), &h, &r, t, &out));
        return out;
    }
    ssm_decision at(double d, bool missing0 = false) {
        t += 50 * kMs;
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        h.persons[0].kp[0] = ssm_human_keypoint{{d, 0.0, 0.0}, 0.9, missing0 ? 0u : 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{d + 1.0, 0.0, 0.0}, 0.9, 1u, 0u};
        return step(h);
    }
};
}  // namespace

// Verifies: REQ-KER-073
TEST(DirectedSpeed, MovingAwayUsesTheSlowColumnMovingTowardTheUndirectedTable) {
    Directed f(directed_config());
    f.v = {-0.999, 0.0, 0.0};  // straight away from the person: phi = 0
    const ssm_decision away = f.at(0.6);
    EXPECT_EQ(1.0, away.speed_fraction);       // column 0: 0.55 < 0.6
    EXPECT_NEAR(0.55, away.threshold_m, 1e-12);  // the pair's own column at the commanded level
    EXPECT_NEAR(0.05, away.margin_m, 1e-12);
    EXPECT_EQ(0.5, f.at(0.46).speed_fraction);  // column 0 at level 2: 0.45
    f.v = {0.999, 0.0, 0.0};  // straight at the person: the undirected table
    EXPECT_EQ(0.5, f.at(0.6).speed_fraction);
    f.v = {0.0, 0.999, 0.0};  // across: phi = 0, not provably below it: column 1
    const ssm_decision across = f.at(0.6);
    EXPECT_EQ(1.0, across.speed_fraction);
    EXPECT_NEAR(0.575, across.threshold_m, 1e-12);  // column 1 at level 4
    f.has = 0u;  // no velocities: the undirected table
    const ssm_decision none = f.at(0.6);
    EXPECT_EQ(0.5, none.speed_fraction);
    EXPECT_NEAR(0.55, none.threshold_m, 1e-12);  // S_p[2] = 0.4
}

// The column is the first whose test holds: at phi exactly 1/2 the test of
// column 4 fails by its 2^-20 slack and column 5 is used; just below, column 4.
// Verifies: REQ-KER-073
TEST(DirectedSpeed, TheColumnBoundaryKeepsItsSlack) {
    Directed f(directed_config());
    f.v = {0.5, 0.0, 0.0};
    EXPECT_EQ(0.75, f.at(0.66).speed_fraction);  // column 5: level 4 needs 0.675
    f.v = {0.5 - 1e-6, 0.0, 0.0};
    EXPECT_EQ(1.0, f.at(0.66).speed_fraction);  // column 4: level 4 needs 0.65
    f.v = {0.875, 0.0, 0.0};                     // phi = 7/8 exactly: no column fits
    EXPECT_EQ(0.5, f.at(0.6).speed_fraction);    // the undirected table
    f.v = {0.875 - 1e-6, 0.0, 0.0};              // column 7: level 3 needs 0.63125
    EXPECT_EQ(0.5, f.at(0.6).speed_fraction);
    EXPECT_EQ(0.75, f.at(0.64).speed_fraction);  // the undirected table would give 0.5 (0.65)
}

// Verifies: REQ-KER-073
TEST(DirectedSpeed, ABoundedKeypointUsesTheUndirectedTable) {
    Directed f(directed_config());
    f.v = {-0.999, 0.0, 0.0};
    // Type 0 missing: bounded by type 1 (1 m further) less the 0.3 m limb,
    // here 1.3 - 0.3 = 1.0 against the undirected thresholds 0.35 .. 0.75.
    const ssm_decision d = f.at(0.3, true);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_EQ(1.0, d.speed_fraction);
    // Bound 0.75 - 0.3 = 0.45: the undirected level 1 (0.45) is violated; with
    // column 0 (0.40) it would clear level 1. Type 1 at 0.75 clears column 0.
    const ssm_decision n = f.at(-0.25, true);
    EXPECT_EQ(0.0, n.speed_fraction);
    f.v = {0.0, 0.0, 0.0};
    f.has = 0u;
    EXPECT_EQ(0.0, f.at(-0.25, true).speed_fraction);
}

// Verifies: REQ-KER-073, REQ-KER-020
TEST(DirectedSpeed, BadVelocitiesAreFaults) {
    struct Row { ssm_vec3 v; uint32_t has; uint32_t fault; };
    const Row rows[] = {{{1.0, 0.0, 0.0}, 1u, SSM_FAULT_RANGE},  // |v| = v_r: not provably below it
                        {{0.6, 0.6, 0.6}, 1u, SSM_FAULT_RANGE},  // |v| = 1.04
                        {{kNaN, 0.0, 0.0}, 1u, SSM_FAULT_NONFINITE},
                        {{0.0, kNaN, 0.0}, 1u, SSM_FAULT_NONFINITE},
                        {{-150.0, 0.0, 0.0}, 1u, SSM_FAULT_RANGE},
                        {{0.0, 0.0, 100.5}, 1u, SSM_FAULT_RANGE},
                        {{0.0, 0.0, std::numeric_limits<double>::infinity()}, 1u, SSM_FAULT_NONFINITE},
                        {{0.0, 150.0, 0.0}, 1u, SSM_FAULT_RANGE},
                        {{0.0, 0.0, 0.0}, 2u, SSM_FAULT_INPUT}};
    for (const Row& r : rows) {
        Directed f(directed_config());
        f.v = r.v;
        f.has = r.has;
        const ssm_decision d = f.at(5.0);
        EXPECT_EQ(r.fault, d.faults) << r.v.x_m << " " << r.v.y_m << " " << r.v.z_m << " has " << r.has;
        EXPECT_EQ(0.0, d.speed_fraction);
    }
    Directed ok(directed_config());
    ok.v = {0.999, 0.0, 0.0};
    EXPECT_EQ(0u, ok.at(5.0).faults);
}

// Closer than 2^-20 m the direction is not used (the proof's lower bound on
// the distance); the pair is inside every level's threshold anyway.
// Verifies: REQ-KER-073
TEST(DirectedSpeed, CoincidentKeypointsUseTheUndirectedTable) {
    ssm_config c = directed_config();
    for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q) c.speed_s_p_dir_m[q][0] = 0.1;  // level 0 differs
    Directed f(c);
    f.v = {-0.999, 0.0, 0.0};
    const ssm_decision d = f.at(1e-7);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(0.0, d.speed_fraction);
    EXPECT_NEAR(0.35, d.threshold_m, 1e-12);  // the undirected level 0, not column 0's 0.25
}

// The comparisons at their exact edges: the column test at equality (a
// speed exactly at column 7's constant takes column 7), the distance guard
// at exactly 2^-20 m, and the velocity check at fl(|v|^2) equal to its limit.
// Verifies: REQ-KER-073
TEST(DirectedSpeed, TheTestsHoldAtTheirExactEdges) {
    {
        Directed f(directed_config());
        f.v = {0.875 - 0x1p-20, 0.0, 0.0};  // a = fl(w_7 l) exactly at d = 0.625 (l = 0.625)
        const ssm_decision d = f.at(0.625);
        EXPECT_EQ(0.5, d.speed_fraction);
        EXPECT_NEAR(0.15 + (0.4 - 0.2 * (1.0 / 8.0) * 0.5), d.threshold_m, 1e-12);  // column 7, not the table
    }
    {
        ssm_config c = directed_config();
        for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q) c.speed_s_p_dir_m[q][0] = 0.1;  // level 0 differs
        Directed f(c);
        f.v = {-0.999, 0.0, 0.0};
        EXPECT_NEAR(0.25, f.at(0x1p-20).threshold_m, 1e-12);   // d2 = 2^-40 exactly: directed
        EXPECT_NEAR(0.35, f.at(0x1p-21).threshold_m, 1e-12);   // closer: the undirected table
    }
    {
        ssm_config c = directed_config();
        c.speed_v_r_m_s = 0.7500003576281244;  // fl(fl(v_r^2) (1 - 2^-20)) = 0.5625 exactly
        Directed f(c);
        f.v = {0.75, 0.0, 0.0};  // fl(|v|^2) = 0.5625
        EXPECT_EQ(0u, f.at(5.0).faults);
        f.v = {std::nextafter(0.75, 1.0), 0.0, 0.0};
        EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), f.at(5.0).faults);
    }
}

// Velocity slots past n_robot are not read; every robot keypoint's column
// at full capacity.
// Verifies: REQ-KER-073
TEST(DirectedSpeed, OnlyTheConfiguredKeypointsVelocitiesAreRead) {
    Directed f(directed_config());
    ssm_human_input h = empty_human(f.t += 50 * kMs);
    h.n_persons = 1;
    h.persons[0].kp[0] = ssm_human_keypoint{{0.6, 0.0, 0.0}, 0.9, 1u, 0u};
    h.persons[0].kp[1] = ssm_human_keypoint{{1.6, 0.0, 0.0}, 0.9, 1u, 0u};
    ssm_robot_input r = robot_at(f.t, 1, 0, 0, 0);
    r.has_velocity = 1u;
    r.v[0] = {-0.999, 0.0, 0.0};
    r.v[1] = {kNaN, 1e9, 0.0};  // past n_robot
    ssm_decision out = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_EQ(0u, out.faults);
    EXPECT_EQ(1.0, out.speed_fraction);
}

// Verifies: REQ-KER-073
TEST(DirectedSpeed, EveryRobotKeypointAtCapacityTakesItsOwnColumn) {
    ssm_config c = directed_config();
    c.n_robot = SSM_MAX_ROBOT_KEYPOINTS;
    for (uint32_t j = 0; j < c.n_robot; ++j) c.r_s_m[j] = 0.05;
    Directed f(c);
    ssm_human_input h = empty_human(f.t += 50 * kMs);
    h.n_persons = 1;
    h.persons[0].kp[0] = ssm_human_keypoint{{0.6, 0.0, 0.0}, 0.9, 1u, 0u};
    h.persons[0].kp[1] = ssm_human_keypoint{{1.6, 0.0, 0.0}, 0.9, 1u, 0u};
    ssm_robot_input r = robot_at(f.t, SSM_MAX_ROBOT_KEYPOINTS, 0, 0, 0);
    r.has_velocity = 1u;
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        r.kp[j] = {0.0, 0.0, 0.0};
        r.v[j] = {-0.999, 0.0, 0.0};
    }
    ssm_decision out = blank_decision();
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t, &out));
    EXPECT_EQ(1.0, out.speed_fraction);
    r.v[SSM_MAX_ROBOT_KEYPOINTS - 1] = {0.999, 0.0, 0.0};  // the last one moves at the person
    ASSERT_EQ(SSM_OK, ssm_monitor_step(f.mon.get(), &h, &r, f.t += 50 * kMs, &out));
    EXPECT_EQ(0.5, out.speed_fraction);
}

// The column of a direction off the axes: the distance sums all three
// components. The keypoint at d = (0.36, 0.48, 0.64), |d|^2 = 0.7696; the
// robot moving along d at 0.999 v_r: the undirected table; moving along
// (0.36, 0.48, 0) / |d| (speed 0.684 m/s): phi = 0.36 / 0.7696 = 0.468,
// column 4, whose level 4 threshold is 0.65 (0.675 for column 5).
// Verifies: REQ-KER-073
TEST(DirectedSpeed, ADiagonalDirectionUsesTheFullDistance) {
    Directed f(directed_config());
    auto at_diag = [&](const ssm_vec3& v) {
        f.v = v;
        f.t += 50 * kMs;
        ssm_human_input h = empty_human(f.t);
        h.n_persons = 1;
        h.persons[0].kp[0] = ssm_human_keypoint{{0.36, 0.48, 0.64}, 0.9, 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{3.0, 3.0, 3.0}, 0.9, 1u, 0u};
        return f.step(h);
    };
    const double n = std::sqrt(0.7696);
    const ssm_decision at = at_diag({0.999 * 0.36 / n, 0.999 * 0.48 / n, 0.999 * 0.64 / n});
    EXPECT_EQ(1.0, at.speed_fraction);  // 0.877 > 0.75
    EXPECT_NEAR(0.75, at.threshold_m, 1e-12);
    const ssm_decision xy = at_diag({0.36 / n, 0.48 / n, 0.0});
    EXPECT_EQ(1.0, xy.speed_fraction);
    EXPECT_NEAR(0.65, xy.threshold_m, 1e-12);
}

// A cell without directed speed ignores velocities (checked for finiteness
// and range only): its decisions are those without them.
// Verifies: REQ-KER-073
TEST(DirectedSpeed, UndirectedCellsIgnoreVelocities) {
    Directed f(iso_config());
    f.v = {-5.0, 0.0, 0.0};
    EXPECT_EQ(0.5, f.at(0.6).speed_fraction);
    EXPECT_EQ(0u, f.at(0.6).faults);
    f.v = {0.0, 150.0, 0.0};
    EXPECT_EQ(uint32_t(SSM_FAULT_RANGE), f.at(0.6).faults);
    for (const ssm_vec3& v : {ssm_vec3{100.0, 0.0, 0.0}, ssm_vec3{0.0, -100.0, 0.0}, ssm_vec3{0.0, 0.0, 100.0}}) {
        f.v = v;  // each component's limit itself passes
        EXPECT_EQ(0u, f.at(0.6).faults) << v.x_m << " " << v.y_m << " " << v.z_m;
    }
}

// ---- The reachability bound for missing keypoints of tracked persons
namespace {
// Two types joined by a 0.3 m limb, one robot keypoint at the origin; S_d =
// 0.35 m, S_d_red = 0.55 m for both types. Reach: 1.6 m/s within 0.2 s.
ssm_config reach_config(double speed = 1.6, double gap = 0.2) {
    ssm_config c = iso_config();
    c.speed_policy = SSM_SPEED_PAPER;
    c.n_speed_levels = 0;
    c.s_p_red_m = 0.4;
    c.reach_speed_m_s = speed;
    c.reach_gap_s = gap;
    return c;
}
struct Reach : Iso {
    using Iso::Iso;
    // Type 0 at x0 (missing when x0 < 0), type 1 at x1; person id `id`.
    ssm_decision at2(double x0, double x1, uint32_t id, long long dt = 50 * kMs) {
        t += dt;
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        h.persons[0].id = id;
        h.persons[0].kp[0] = ssm_human_keypoint{{x0 < 0 ? 9.0 : x0, 0.0, 0.0}, 0.9, x0 < 0 ? 0u : 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{x1, 0.0, 0.0}, 0.9, 1u, 0u};
        return step(h);
    }
};
}  // namespace

// The level search with both bounds of a tracked dropout (REQ-KER-072 under
// REQ-KER-071): a level fails for the pair only when both bounds violate it,
// each widened by its own extension and, in the relaxed search, the hysteresis.
// Type 0 last seen at 0.7 m, missing 50 ms later: reach bound 0.7 - 0.08 =
// 0.62 m; skeleton bound through type 1 at 0.9 m: 0.9 - 0.3 = 0.6 m.
// Thresholds 0.35, 0.45, 0.55, 0.65, 0.75.
// Verifies: REQ-KER-071, REQ-KER-072
TEST(ReachBound, TheLevelSearchNeedsBothBoundsWidenedByTheirExtensions) {
    auto person = [](long long t, double x0, double x1) {
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        h.persons[0].id = 7;
        h.persons[0].kp[0] = ssm_human_keypoint{{x0 < 0 ? 9.0 : x0, 0.0, 0.0}, 0.9, x0 < 0 ? 0u : 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{x1, 0.0, 0.0}, 0.9, 1u, 0u};
        return h;
    };
    auto with_reach = [](ssm_config c) {
        c.reach_speed_m_s = 1.6;
        c.reach_gap_s = 0.2;
        return c;
    };
    {
        Iso f(with_reach(iso_config()));
        f.t += 50 * kMs;
        EXPECT_EQ(0.75, f.step(person(f.t, 0.7, 0.9)).speed_fraction);  // 0.7 clears 0.65, not 0.75
        f.t += 50 * kMs;
        const ssm_decision d = f.step(person(f.t, -1.0, 0.9));
        EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_REACH);
        EXPECT_EQ(0.5, d.speed_fraction);  // both bounds within 0.65: level 3 fails
    }
    {
        // Hysteresis 0.1 from level 0: the raw level is 2; the relaxed search
        // fails level 2 (both bounds within 0.55 + 0.1) and clears level 1.
        Iso f(with_reach(iso_config(0.1)));
        f.t += 50 * kMs;
        EXPECT_EQ(0.0, f.step(person(f.t, 0.7, 0.3)).speed_fraction);  // type 1 at 0.3: level 0
        f.t += 50 * kMs;
        const ssm_decision d = f.step(person(f.t, -1.0, 0.9));
        EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_REACH);
        EXPECT_EQ(0.25, d.speed_fraction);
    }
}

// With the bound off (gap 0) no track is kept: a keypoint missing in a step
// whose capture time equals the one it was seen in (age 0, within a gap of 0)
// still has only its skeleton bound.
// Verifies: REQ-KER-072
TEST(ReachBound, OffKeepsNoTracks) {
    Reach f(reach_config(0.0, 0.0));
    f.t += 50 * kMs;
    ssm_human_input h = empty_human(f.t);
    h.n_persons = 1;
    h.persons[0].id = 7;
    h.persons[0].kp[0] = ssm_human_keypoint{{0.7, 0.0, 0.0}, 0.9, 1u, 0u};
    h.persons[0].kp[1] = ssm_human_keypoint{{0.9, 0.0, 0.0}, 0.9, 1u, 0u};
    EXPECT_EQ(0u, f.step(h).faults);
    f.t += 10 * kMs;  // a later step, the same camera frame
    h.persons[0].kp[0].valid = 0;
    const ssm_decision d = f.step(h);
    EXPECT_EQ(0u, d.faults);
    EXPECT_TRUE(d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_FALSE(d.flags & SSM_FLAG_MISSING_REACH);
}

// Verifies: REQ-KER-072
TEST(ReachBound, ATrackedDropoutIsBoundedWhereItWasLastSeen) {
    for (uint32_t id : {0u, 7u}) {
        Reach f(reach_config());
        EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.at2(1.0, 0.7, id).mode);
        // Type 0 drops out: the skeleton puts it at type 1 (0.7) widened by 0.3:
        // 0.4 <= 0.55, REDUCED; tracked, it is within 1.6 * 0.05 = 0.08 of 1.0.
        const ssm_decision d = f.at2(-1.0, 0.7, id);
        if (id == 0u) {
            EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.raw_mode);
            EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
            EXPECT_EQ(0u, d.flags & SSM_FLAG_MISSING_REACH);
        } else {
            // Both bounds hold; the pair takes the tighter (reach: 0.92 > 0.4).
            EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
            EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_REACH);
            EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
            EXPECT_EQ(0u, d.flags & SSM_FLAG_PAIR_REACH);  // type 1 (0.7, measured) decides
            EXPECT_STREQ("MISSING_REACH", ssm_flag_name(SSM_FLAG_MISSING_REACH));
            EXPECT_STREQ("PAIR_REACH", ssm_flag_name(SSM_FLAG_PAIR_REACH));
        }
    }
}

// Verifies: REQ-KER-072
TEST(ReachBound, GrowsWithTheAgeAndEndsAtTheGap) {
    Reach f(reach_config());
    f.at2(1.0, 0.7, 7);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.at2(-1.0, 0.7, 7).raw_mode);  // 0.08
    // 0.15 s after the sighting: 0.24, 1.0 - 0.24 = 0.76 > 0.55 still.
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), f.at2(-1.0, 0.7, 7, 100 * kMs).raw_mode);
    // 0.25 s: past the gap, only the skeleton bound: REDUCED.
    const ssm_decision d = f.at2(-1.0, 0.7, 7, 100 * kMs);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.raw_mode);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_MISSING_REACH);
    // Seen again: a fresh sighting.
    f.at2(1.0, 0.7, 7);
    EXPECT_NE(0u, f.at2(-1.0, 0.7, 7).flags & SSM_FLAG_MISSING_REACH);
}

// A larger human speed never relaxes a decision (REQ-KER-072).
// Verifies: REQ-KER-072
TEST(ReachBound, AFasterHumanIsNeverLessSevere) {
    ssm_config cs = reach_config(1.0), cf = reach_config(3.0);
    cs.n_limbs = cf.n_limbs = 0;  // the reach bound alone
    Reach slow(cs), fast(cf);
    for (Reach* f : {&slow, &fast}) f->at2(0.8, 2.0, 3);
    for (long long dt : {50, 50, 50}) {
        const ssm_decision a = slow.at2(-1.0, 2.0, 3, dt * kMs), b = fast.at2(-1.0, 2.0, 3, dt * kMs);
        EXPECT_LE(b.raw_mode, a.raw_mode);
    }
    // At 0.15 s: 3.0 m/s reaches 0.45: 0.8 - 0.45 = 0.35 <= S_d: STOP; 1.0 m/s: 0.65, NORMAL.
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), fast.at2(-1.0, 2.0, 3, 0).raw_mode);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), slow.at2(-1.0, 2.0, 3, 0).raw_mode);
}

// Verifies: REQ-KER-072
TEST(ReachBound, EachPairTakesTheTighterOfBothBounds) {
    // The skeleton bound is tighter: 3.0 m/s * 0.19 s = 0.57 around 1.0 gives
    // 0.43 (REDUCED alone); type 1 at 2.0 less 0.3 gives 1.7: NORMAL.
    Reach f(reach_config(3.0, 0.2));
    f.at2(1.0, 2.0, 5);
    ssm_decision d = f.at2(-1.0, 2.0, 5, 190 * kMs);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_REACH);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
    EXPECT_EQ(0u, d.pair.human);  // type 0 decides (1.7 - 0.35 < 2.0 - 0.35), by the skeleton
    EXPECT_NEAR(1.7, d.distance_m, 1e-12);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_PAIR_REACH);
    // The reach bound is tighter: 1.6 * 0.05 = 0.08 around 1.0 gives 0.92,
    // the skeleton 1.2 - 0.3 = 0.9; type 0 decides through the reach bound.
    Reach g(reach_config());
    g.at2(1.0, 1.2, 5);
    d = g.at2(-1.0, 1.2, 5);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
    EXPECT_EQ(0u, d.pair.human);
    EXPECT_NEAR(0.92, d.distance_m, 1e-12);
    EXPECT_NE(0u, d.flags & SSM_FLAG_PAIR_REACH);
    // A pair is violated only when it violates both: last seen at 0.4, the
    // reach bound alone gives 0.4 - 0.08 = 0.32 <= S_d (STOP), the skeleton
    // 0.9 - 0.3 = 0.6 > S_d_red: NORMAL.
    Reach b(reach_config());
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), b.at2(0.4, 0.9, 5).raw_mode);
    d = b.at2(-1.0, 0.9, 5);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_REACH);
    EXPECT_NEAR(0.6, d.distance_m, 1e-12);
    // Without limbs a tracked dropout is bounded; an untracked one stops.
    ssm_config c = reach_config();
    c.n_limbs = 0;
    Reach n(c);
    n.at2(1.0, 0.9, 5);
    d = n.at2(-1.0, 0.9, 5);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_MISSING_UNBOUNDED);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
    d = n.at2(-1.0, 0.9, 0);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.raw_mode);
    EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_UNBOUNDED);
    // The missing-keypoint policy STOP ignores both bounds.
    c = reach_config();
    c.missing_policy = SSM_MISSING_STOP;
    Reach s(c);
    s.at2(1.0, 0.9, 5);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), s.at2(-1.0, 0.9, 5).raw_mode);
}

// Verifies: REQ-KER-072, REQ-KER-023
TEST(ReachBound, TracksFollowIdsAndResetDropsThem) {
    Reach f(reach_config());
    // Two tracked persons, then the first leaves and a new id arrives.
    auto two = [&](uint32_t a, uint32_t b, bool drop_b0) {
        f.t += 50 * kMs;
        ssm_human_input h = empty_human(f.t);
        h.n_persons = 2;
        for (uint32_t p = 0; p < 2; ++p) {
            h.persons[p].id = p == 0 ? a : b;
            h.persons[p].kp[0] = ssm_human_keypoint{{1.0 + p, 0.0, 0.0}, 0.9, 1u, 0u};
            h.persons[p].kp[1] = ssm_human_keypoint{{0.7 + p, 0.0, 0.0}, 0.9, 1u, 0u};
        }
        if (drop_b0) h.persons[1].kp[0].valid = 0u;
        return f.step(h);
    };
    EXPECT_EQ(0u, two(1, 2, false).faults);
    EXPECT_NE(0u, two(1, 2, true).flags & SSM_FLAG_MISSING_REACH);  // id 2 in slot 1
    EXPECT_EQ(0u, two(3, 2, false).faults);                          // id 1 leaves, 3 takes its slot
    EXPECT_NE(0u, two(3, 2, true).flags & SSM_FLAG_MISSING_REACH);
    EXPECT_EQ(0u, two(4, 5, true).flags & SSM_FLAG_MISSING_REACH);  // both new: no track yet
    EXPECT_EQ(0u, two(4, 5, true).flags & SSM_FLAG_MISSING_REACH);  // 5's track has never seen its type 0
    // The same id twice in one step: an input fault.
    const ssm_decision d = two(6, 6, false);
    EXPECT_NE(0u, d.faults & SSM_FAULT_INPUT);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    // Reset: the tracks are gone.
    Reach g(reach_config());
    g.at2(1.0, 0.7, 7);
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(g.mon.get()));
    EXPECT_EQ(0u, g.at2(-1.0, 0.7, 7).flags & SSM_FLAG_MISSING_REACH);
}

// Verifies: REQ-KER-072, REQ-KER-071
TEST(ReachBound, AlsoUnderTheIsoSpeedPolicy) {
    ssm_config c = iso_config();
    c.reach_speed_m_s = 1.6;
    c.reach_gap_s = 0.2;
    Reach f(c);
    EXPECT_EQ(1.0, f.at2(1.0, 1.2, 9).speed_fraction);
    // Tracked: within 0.08 of 1.0: 0.92 > 0.75: full speed; untracked: the
    // skeleton's 1.2 - 0.3 = 0.9 > 0.75 as well, so move the neighbour nearer.
    EXPECT_EQ(1.0, f.at2(-1.0, 1.2, 9).speed_fraction);
    // With the neighbour at 0.9 the skeleton alone (0.6) clears level 2 only;
    // the reach bound (0.92) clears the top level, and either suffices.
    EXPECT_EQ(1.0, f.at2(1.0, 0.9, 9).speed_fraction);
    EXPECT_EQ(1.0, f.at2(-1.0, 0.9, 9).speed_fraction);
    EXPECT_EQ(0.5, f.at2(-1.0, 0.9, 0).speed_fraction);  // 0.9 - 0.3 = 0.6: level 2 (0.55)
}

// ---- Exact equality at the thresholds of the general path and of the reach
// bound (REQ-KER-005, REQ-KER-032): with the threshold exactly 1.0 the stored
// squared threshold is 1 + 2^-30, and x = 1 + 2^-31 has fl(x * x) = 1 + 2^-30.
namespace {
constexpr double kX = 1.0 + 0x1p-31;
// Two types joined by a 3 m limb, one robot keypoint on the x axis, every
// offset 0, so S_d = s_p and S_d_red = s_p_red exactly; reach 1 m/s, gap 0.3 s.
ssm_config exact_config(double s_p, double s_p_red, double hys) {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 2;
    c.n_robot = 1;
    c.s_p_m = s_p;
    c.s_p_red_m = s_p_red;
    c.hysteresis_m = hys;
    c.restart = SSM_RESTART_AUTOMATIC;
    c.n_limbs = 1;
    c.limbs[0] = ssm_limb{0, 1, 3.0};
    c.reach_speed_m_s = 1.0;
    c.reach_gap_s = 0.3;
    return c;
}
struct Exact : Fixture {
    using Fixture::Fixture;
    // Type 0 at x0 (missing when x0 < 0), type 1 at 2.0, the robot keypoint at rx; id 1.
    ssm_decision at(double x0, double rx, long long dt) {
        t += dt;
        ssm_human_input h = empty_human(t);
        h.n_persons = 1;
        h.persons[0].id = 1;
        h.persons[0].kp[0] = ssm_human_keypoint{{x0 < 0 ? 9.0 : x0, 0.0, 0.0}, 0.9, x0 < 0 ? 0u : 1u, 0u};
        h.persons[0].kp[1] = ssm_human_keypoint{{2.0, 0.0, 0.0}, 0.9, 1u, 0u};
        ssm_robot_input r = robot_at(t, 1, rx, 0, 0);
        ssm_decision out = blank_decision();
        EXPECT_EQ(SSM_OK, ssm_monitor_step(mon.get(), &h, &r, t, &out));
        return out;
    }
};
}  // namespace

// Verifies: REQ-KER-005, REQ-KER-024, REQ-KER-032
TEST(Monitor, GeneralPathSquaredEqualityAtStopAndReduced) {
    ASSERT_EQ(1.0 + 0x1p-30, kX * kX);
    for (const bool at_stop : {true, false}) {
        ssm_config c = paper_config('A');
        c.h_compen_m[kRWrist] = 0.25;
        c.r_compen_m[kEndEffector] = 0.0;
        c.s_p_m = at_stop ? 0.75 : 0.25;      // S_d = 1.0, or 0.5
        c.s_p_red_m = at_stop ? 1.25 : 0.75;  // S_d_red = 1.5, or 1.0
        Fixture f(c);
        f.t += 50 * kMs;
        ssm_human_input h = f.person_with_wrist_at(kX);
        h.persons[0].kp[kNose].valid = 0;  // missing, bounded far away: the general path
        const ssm_decision d = f.step(h);
        EXPECT_NE(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
        EXPECT_EQ(uint32_t(at_stop ? SSM_MODE_STOP : SSM_MODE_REDUCED), d.raw_mode) << at_stop;
    }
}

// The reach bound's own thresholds: seen at x = 1 + 2^-31, missing 0.25 s later
// (widening exactly 0.25 m), so its threshold S_d + 0.25 (or S_d_red + 0.25)
// is exactly 1.0; the skeleton bound (type 1 at 2.0 less 3 m) is violated
// everywhere, so the pair's verdict is the reach bound's.
// Verifies: REQ-KER-072, REQ-KER-005, REQ-KER-032
TEST(ReachBound, EqualityAtItsThresholdsIsAViolation) {
    ASSERT_EQ(0.25, 1.0 * (250000000.0 * 1e-9));  // the kernel's widening, exact here
    Exact a(exact_config(0.75, 1.25, 0.0));       // S_d + 0.25 = 1.0
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), a.at(kX, 0.0, 50 * kMs).raw_mode);
    ssm_decision d = a.at(-1.0, 0.0, 250 * kMs);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.raw_mode);
    Exact b(exact_config(0.5, 0.75, 0.0));  // S_d_red + 0.25 = 1.0
    b.at(kX, 0.0, 50 * kMs);
    d = b.at(-1.0, 0.0, 250 * kMs);
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.raw_mode);
    EXPECT_NE(0u, d.flags & SSM_FLAG_PAIR_REACH);  // x - 0.25 > 2.0 - 3.0: the reach bound decides
    EXPECT_NEAR(kX - 0.25, d.distance_m, 1e-15);
    // Just beyond: NORMAL.
    Exact n(exact_config(0.5, 0.75, 0.0));
    n.at(kX, 0.0, 50 * kMs);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), n.at(-1.0, -1e-6, 250 * kMs).raw_mode);
}

// The same under hysteresis: S_d_red + 0.25 + hysteresis = 1.0 holds REDUCED,
// S_d + 0.25 + hysteresis = 1.0 holds STOP; just beyond, neither holds.
// Verifies: REQ-KER-072, REQ-KER-013, REQ-KER-032
TEST(ReachBound, EqualityAtItsHysteresisThresholdsHolds) {
    for (const double beyond : {0.0, -1e-6}) {
        Exact r(exact_config(0.25, 0.5, 0.25));
        ASSERT_EQ(uint32_t(SSM_MODE_REDUCED), r.at(0.6, 0.0, 50 * kMs).mode);  // within 0.5 + 0.25
        ASSERT_EQ(uint32_t(SSM_MODE_REDUCED), r.at(kX, kX - 0.6, 50 * kMs).mode);  // seen at x, 0.6 away
        const ssm_decision d = r.at(-1.0, beyond, 250 * kMs);
        EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.raw_mode);
        EXPECT_EQ(uint32_t(beyond == 0.0 ? SSM_MODE_REDUCED : SSM_MODE_NORMAL), d.mode) << beyond;
        Exact s(exact_config(0.5, 0.6, 0.25));
        ASSERT_EQ(uint32_t(SSM_MODE_STOP), s.at(kX, kX - 0.55, 50 * kMs).mode);  // held: within 0.5 + 0.25
        const ssm_decision e = s.at(-1.0, beyond, 250 * kMs);
        EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), e.raw_mode);
        EXPECT_EQ(uint32_t(beyond == 0.0 ? SSM_MODE_STOP : SSM_MODE_REDUCED), e.mode) << beyond;
    }
}

// Without a skeleton bound the reach bound alone decides, and the decision
// names it (the two rows tie; a tie names the reach bound).
// Verifies: REQ-KER-072
TEST(ReachBound, AloneItNamesItself) {
    ssm_config c = reach_config();
    c.n_limbs = 0;
    Reach f(c);
    f.at2(1.0, 2.0, 5);
    const ssm_decision d = f.at2(-1.0, 2.0, 5);
    EXPECT_EQ(0u, d.pair.human);
    EXPECT_NEAR(0.92, d.distance_m, 1e-12);
    EXPECT_NE(0u, d.flags & SSM_FLAG_PAIR_REACH);
    EXPECT_EQ(0u, d.flags & SSM_FLAG_MISSING_BOUNDED);
}

// The gap is inclusive, in whole nanoseconds: 0.25 s is 250000000 ns exactly.
// Verifies: REQ-KER-072
TEST(ReachBound, TheGapEndsExactlyAtItsLength) {
    for (const long long extra : {0LL, 1LL}) {
        Reach f(reach_config(1.6, 0.25));
        f.at2(1.0, 0.7, 7);
        const ssm_decision d = f.at2(-1.0, 0.7, 7, 250 * kMs + extra);
        EXPECT_EQ(extra == 0 ? SSM_FLAG_MISSING_REACH : 0u, d.flags & SSM_FLAG_MISSING_REACH) << extra;
    }
}

// Only the persons the step counts keep their tracks: a person slot past
// n_persons that still holds an earlier id is not a person (REQ-KER-072).
// Verifies: REQ-KER-072
TEST(ReachBound, APersonPastTheCountLosesItsTrack) {
    Reach f(reach_config());
    auto two = [&](uint32_t n, bool drop) {
        f.t += 50 * kMs;
        ssm_human_input h = empty_human(f.t);
        for (uint32_t p = 0; p < 2; ++p) {
            h.persons[p].id = p + 1;
            h.persons[p].kp[0] = ssm_human_keypoint{{1.0 + p, 0.0, 0.0}, 0.9, 1u, 0u};
            h.persons[p].kp[1] = ssm_human_keypoint{{0.7 + p, 0.0, 0.0}, 0.9, 1u, 0u};
        }
        if (drop) h.persons[1].kp[0].valid = 0u;
        h.n_persons = n;  // the second slot keeps id 2's data when n is 1
        return f.step(h);
    };
    two(2, false);
    two(1, false);                                                  // id 2 is absent: its track goes
    EXPECT_EQ(0u, two(2, true).flags & SSM_FLAG_MISSING_REACH);     // a fresh track: type 0 never seen
    two(2, false);
    EXPECT_NE(0u, two(2, true).flags & SSM_FLAG_MISSING_REACH);     // the step before saw it
}

// Every one of the SSM_MAX_PERSONS slots can hold a track: seven tracked
// persons, then an eighth new id takes the last free slot.
// Verifies: REQ-KER-072
TEST(ReachBound, AllSlotsHoldTracks) {
    Reach f(reach_config());
    auto step = [&](uint32_t n, int drop) {
        f.t += 50 * kMs;
        ssm_human_input h = empty_human(f.t);
        h.n_persons = n;
        for (uint32_t p = 0; p < n; ++p) {
            h.persons[p].id = p + 1;
            h.persons[p].kp[0] = ssm_human_keypoint{{1.0 + p, 1.0, 0.0}, 0.9, p == uint32_t(drop) ? 0u : 1u, 0u};
            h.persons[p].kp[1] = ssm_human_keypoint{{1.0 + p, 2.0, 0.0}, 0.9, 1u, 0u};
        }
        return f.step(h);
    };
    step(SSM_MAX_PERSONS - 1, -1);
    step(SSM_MAX_PERSONS, -1);  // the eighth id is new
    EXPECT_NE(0u, step(SSM_MAX_PERSONS, int(SSM_MAX_PERSONS) - 1).flags & SSM_FLAG_MISSING_REACH);
}

// Reset forgets every track, whatever id comes next (id 1 included), and
// the shortest gap (1 ns) still keeps tracks.
// Verifies: REQ-KER-072, REQ-KER-023
TEST(ReachBound, ResetForgetsEveryIdAndTheShortestGapWorks) {
    Reach g(reach_config());
    g.at2(1.0, 0.7, 1);
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(g.mon.get()));
    EXPECT_EQ(0u, g.at2(-1.0, 0.7, 1).flags & SSM_FLAG_MISSING_REACH);
    ASSERT_EQ(1.0, 1e-9 * 1e9);  // the gap in whole nanoseconds: 1
    Reach s(reach_config(1.6, 1e-9));
    s.at2(1.0, 0.7, 3);
    EXPECT_NE(0u, s.at2(-1.0, 0.7, 3, 1).flags & SSM_FLAG_MISSING_REACH);  // 1 ns later
    s.at2(1.0, 0.7, 3);
    EXPECT_EQ(0u, s.at2(-1.0, 0.7, 3, 2).flags & SSM_FLAG_MISSING_REACH);  // 2 ns later
}
