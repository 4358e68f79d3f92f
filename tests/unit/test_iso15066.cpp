// Golden tests of the ISO/TS 15066 arithmetic, hand-computed in spec/iso15066.md.
// Verifies: REQ-CFG-010, REQ-CFG-011, REQ-CFG-012, REQ-CFG-016
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "ssm/config/iso15066.hpp"

using ssm::config::derive_iso15066;
using ssm::config::IsoParams;

namespace {
constexpr double kTol = 1e-12;
}

TEST(Iso15066, Set1GivenHumanSpeedConstantDeceleration) {
    IsoParams p;
    p.v_h = 1.6; p.v_r = 1.0; p.T_r = 0.1; p.sensing_latency = 0.05; p.deceleration = 2.0;
    p.Z_d = 0.05; p.Z_r = 0.01;
    const auto r = derive_iso15066(p);
    EXPECT_NEAR(0.15, r.full.T_r, kTol);
    EXPECT_NEAR(0.5, r.full.T_s, kTol);
    EXPECT_NEAR(1.04, r.full.S_h, kTol);
    EXPECT_NEAR(0.15, r.full.S_r, kTol);
    EXPECT_NEAR(0.25, r.full.S_s, kTol);
    EXPECT_NEAR(1.50, r.full.S_p, kTol);
    EXPECT_NEAR(0.64, r.reduced.S_h, kTol);
    EXPECT_NEAR(0.075, r.reduced.S_r, kTol);
    EXPECT_NEAR(0.0625, r.reduced.S_s, kTol);
    EXPECT_NEAR(0.8375, r.reduced.S_p, kTol);
    EXPECT_NEAR(0.40, r.slow_time_s, kTol);
    EXPECT_NEAR(0.64, r.transient_m, kTol);
    EXPECT_NEAR(1.50, r.s_p_red_m, kTol);
    EXPECT_NEAR(0.8375, r.s_p_m, kTol);
    EXPECT_EQ("given", r.full.v_h_rule);
}

TEST(Iso15066, Set2IsoDefaultTwoMetresPerSecondAndTransient) {
    IsoParams p;
    p.v_r = 0.25; p.T_r = 0.05; p.sensing_latency = 0.05; p.deceleration = 2.5; p.Z_d = 0.02;
    const auto r = derive_iso15066(p);
    EXPECT_EQ(2.0, r.full.v_h);
    EXPECT_NEAR(0.4575, r.full.S_p, kTol);
    EXPECT_EQ(2.0, r.reduced.v_h);
    EXPECT_NEAR(0.335625, r.reduced.S_p, kTol);
    EXPECT_NEAR(0.15, r.slow_time_s, kTol);
    EXPECT_NEAR(0.635625, r.s_p_red_m, kTol);
    EXPECT_NEAR(0.335625, r.s_p_m, kTol);
}

TEST(Iso15066, Set3IsoDefaultOnePointSixGivenStoppingData) {
    IsoParams p;
    p.v_r = 1.5; p.v_r_reduced = 0.75; p.T_r = 0.1; p.sensing_latency = 0.1; p.T_s = 0.3;
    p.stopping_distance = 0.2; p.C = 0.1; p.Z_d = 0.05; p.Z_r = 0.02;
    const auto r = derive_iso15066(p);
    EXPECT_EQ(1.6, r.full.v_h);
    EXPECT_NEAR(0.8, r.full.S_h, kTol);
    EXPECT_NEAR(1.47, r.full.S_p, kTol);
    EXPECT_NEAR(0.2, r.reduced.S_s, kTol);  // full-speed stopping data reused
    EXPECT_NEAR(1.32, r.reduced.S_p, kTol);
    EXPECT_NEAR(0.35, r.slow_time_s, kTol);
    EXPECT_NEAR(1.88, r.s_p_red_m, kTol);
    EXPECT_NEAR(1.32, r.s_p_m, kTol);
}

TEST(Iso15066, Set4FloorOfHalfAMetre) {
    IsoParams p;
    p.v_r = 0.2; p.T_r = 0.15; p.deceleration = 2.0;
    const auto r = derive_iso15066(p);
    EXPECT_EQ(1.6, r.full.v_h);
    EXPECT_NEAR(0.5, r.full.S_p, kTol);
    EXPECT_NEAR(0.46, r.full.S_h, kTol);
    EXPECT_NE(std::string::npos, r.full.v_h_rule.find("0.5 m"));
    EXPECT_EQ(2.0, r.reduced.v_h);
    EXPECT_NEAR(0.4175, r.reduced.S_p, kTol);
    EXPECT_NEAR(0.2, r.slow_time_s, kTol);
    EXPECT_NEAR(0.8175, r.s_p_red_m, kTol);
}

TEST(Iso15066, Set5StoppingDataAtBothSpeeds) {
    IsoParams p;
    p.v_h = 2.0; p.v_r = 0.8; p.v_r_reduced = 0.3; p.T_r = 0.08; p.sensing_latency = 0.12;
    p.T_s = 0.4; p.stopping_distance = 0.16; p.T_s_reduced = 0.15; p.stopping_distance_reduced = 0.0225;
    p.Z_d = 0.03; p.Z_r = 0.01;
    const auto r = derive_iso15066(p);
    EXPECT_NEAR(1.56, r.full.S_p, kTol);
    EXPECT_NEAR(0.8225, r.reduced.S_p, kTol);
    EXPECT_NEAR(0.45, r.slow_time_s, kTol);
    EXPECT_NEAR(1.7225, r.s_p_red_m, kTol);
    EXPECT_NEAR(0.8225, r.s_p_m, kTol);
}

TEST(Iso15066, ImpossibleParametersAreRefusedByName) {
    auto base = [] { IsoParams p; p.v_r = 1.0; p.T_r = 0.1; p.deceleration = 2.0; return p; };
    struct Case { const char* name; IsoParams p; };
    IsoParams a = base(); a.v_h = 0.0;
    IsoParams b = base(); b.v_r = 0.0;
    IsoParams c = base(); c.v_r_reduced = 1.5;
    IsoParams d = base(); d.T_s = 0.3;  // both deceleration and stopping time
    IsoParams e = base(); e.deceleration.reset();  // neither
    IsoParams f = base(); f.T_r = -0.1;
    IsoParams g = base(); g.Z_d = -0.01;
    IsoParams h = base(); h.deceleration = 0.0;
    for (const Case& k : {Case{"v_h", a}, Case{"v_r", b}, Case{"v_r_reduced", c}, Case{"deceleration", d},
                          Case{"T_s", e}, Case{"T_r", f}, Case{"Z_d", g}, Case{"deceleration", h}}) {
        try {
            derive_iso15066(k.p);
            ADD_FAILURE() << k.name << " accepted";
        } catch (const std::invalid_argument& ex) {
            EXPECT_EQ(0u, std::string(ex.what()).rfind(k.name, 0)) << ex.what();
        }
    }
}

// The iso15066 speed policy's table: set 1 at k/4 of v_r, by hand:
// S_p(s) = 1.6 (0.15 + s/2) + 0.15 s + s^2/4 + 0.06, plus the 1e-9 m margin.
// Verifies: REQ-CFG-014
TEST(Iso15066, SpeedTableOfSet1) {
    IsoParams p;
    p.v_h = 1.6; p.v_r = 1.0; p.T_r = 0.1; p.sensing_latency = 0.05; p.deceleration = 2.0;
    p.Z_d = 0.05; p.Z_r = 0.01;
    const std::vector<double> t = ssm::config::iso_speed_table(p, 5);
    ASSERT_EQ(5u, t.size());
    const double want[5] = {0.30, 0.3 + 0.2 + 0.0375 + 0.015625, 0.8375, 0.3 + 0.6 + 0.1125 + 0.140625, 1.50};
    for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(want[k] + 1e-9, t[k], kTol) << k;
        EXPECT_GT(t[k], want[k]) << k;  // an upper bound
    }
    // The ends are the paper policy's S_p(0) and S_p(v_r).
    EXPECT_NEAR(derive_iso15066(p).full.S_p + 1e-9, t[4], kTol);
    EXPECT_THROW(ssm::config::iso_speed_table(p, 1), std::invalid_argument);
}

// The directed columns (REQ-KER-073): set 1 with the robot's speed term at
// phi of each level's speed: S_p(s, phi) = 1.6 (0.15 + s/2) + 0.15 phi s +
// s^2/4 + 0.06; phi = 1 is the undirected table bit for bit.
// Verifies: REQ-CFG-017
TEST(Iso15066, DirectedColumnsOfSet1) {
    IsoParams p;
    p.v_h = 1.6; p.v_r = 1.0; p.T_r = 0.1; p.sensing_latency = 0.05; p.deceleration = 2.0;
    p.Z_d = 0.05; p.Z_r = 0.01;
    const std::vector<double> undirected = ssm::config::iso_speed_table(p, 5);
    EXPECT_EQ(undirected, ssm::config::iso_speed_table(p, 5, 1.0));
    for (double phi : {0.0, 0.375, 0.875}) {
        const std::vector<double> t = ssm::config::iso_speed_table(p, 5, phi);
        for (int k = 0; k < 5; ++k) {
            const double s = k / 4.0;
            const double want = 1.6 * (0.15 + s / 2) + 0.15 * phi * s + s * s / 4 + 0.06;
            EXPECT_NEAR(want + 1e-9, t[k], kTol) << phi << " " << k;
            EXPECT_GT(t[k], want) << phi << " " << k;
            EXPECT_LE(t[k], undirected[k]);
        }
    }
    EXPECT_THROW(ssm::config::iso_speed_table(p, 5, 1.5), std::invalid_argument);
    EXPECT_THROW(ssm::config::iso_speed_table(p, 5, -0.1), std::invalid_argument);
}

// Stopping data at reduced speed bound only the speeds up to it (ASM-10).
// Verifies: REQ-CFG-014
TEST(Iso15066, SpeedTableUsesReducedStoppingDataOnlyUpToThatSpeed) {
    IsoParams p;
    p.v_h = 2.0; p.v_r = 0.8; p.v_r_reduced = 0.3; p.T_r = 0.2;
    p.T_s = 0.4; p.stopping_distance = 0.16; p.T_s_reduced = 0.15; p.stopping_distance_reduced = 0.0225;
    const std::vector<double> t = ssm::config::iso_speed_table(p, 9);  // speeds 0, 0.1, ..., 0.8
    // 0.2 m/s (k = 2) uses the reduced data: 2.0 (0.2 + 0.15) + 0.2 * 0.2 + 0.0225.
    EXPECT_NEAR(0.7625 + 1e-9, t[2], kTol);
    // k = 3 is 3/8 * 0.8 = 0.30000000000000004 m/s in binary64, above 0.3: the
    // full-speed data (conservative): 2.0 (0.2 + 0.4) + 0.3 * 0.2 + 0.16.
    EXPECT_NEAR(1.42 + 1e-9, t[3], kTol);
    // 0.4 m/s (k = 4) the full-speed data: 2.0 (0.2 + 0.4) + 0.4 * 0.2 + 0.16.
    EXPECT_NEAR(1.44 + 1e-9, t[4], kTol);
    for (size_t k = 1; k < t.size(); ++k) EXPECT_GE(t[k], t[k - 1]) << k;
}

// The manufacturer's stopping data as a table (ISO 10218-1 Annex B style):
// each speed takes the first sample at or above it, by hand:
// S_p(v) = 2.0 (0.1 + T_s) + 0.1 v + S_s.
// Verifies: REQ-CFG-016
TEST(Iso15066, StoppingTableBoundsEachSpeedByTheNextSample) {
    IsoParams p;
    p.v_h = 2.0; p.v_r = 1.0; p.T_r = 0.1;
    p.stopping_table = {{0.25, 0.1, 0.0125}, {0.5, 0.2, 0.05}, {1.0, 0.45, 0.22}};
    const std::vector<double> t = ssm::config::iso_speed_table(p, 5);  // 0, 0.25, 0.5, 0.75, 1.0 m/s
    const double want[5] = {0.4125, 0.4375, 0.7, 1.395, 1.42};
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(want[k] + 1e-9, t[k], kTol) << k;
    const auto r = derive_iso15066(p);
    EXPECT_NEAR(1.42, r.full.S_p, kTol);
    EXPECT_NEAR(0.7, r.reduced.S_p, kTol);  // v_r_reduced defaults to 0.5 v_r
    EXPECT_NE(std::string::npos, r.full.stop_rule.find("stopping table")) << r.full.stop_rule;
}

// Verifies: REQ-CFG-016
TEST(Iso15066, StoppingTablesThatDoNotBoundTheirSpeedsAreRefused) {
    auto base = [] {
        IsoParams p;
        p.v_r = 1.0; p.T_r = 0.1;
        p.stopping_table = {{0.5, 0.2, 0.05}, {1.0, 0.45, 0.22}};
        return p;
    };
    struct Case { const char* why; IsoParams p; };
    IsoParams a = base(); a.stopping_table[1].T_s = 0.1;         // T_s decreases
    IsoParams b = base(); b.stopping_table[1].distance = 0.01;   // distance decreases
    IsoParams c = base(); c.stopping_table[1].speed = 0.5;       // speeds must increase
    IsoParams d = base(); d.v_r = 1.2;                           // does not cover full speed
    IsoParams e = base(); e.deceleration = 2.0;                  // two kinds of stopping data
    IsoParams f = base(); f.stopping_table[0].distance = -0.01;  // negative
    IsoParams g = base(); g.stopping_table[0].speed = 0.0;       // a sample at speed 0
    for (const Case& k : {Case{"sample 1: T_s decreases", a}, Case{"sample 1: distance decreases", b},
                          Case{"sample 1: speeds must increase", c}, Case{"below v_r", d}, Case{"either", e},
                          Case{"sample 0: distance must be", f}, Case{"sample 0: speed must be > 0", g}}) {
        try {
            (void)derive_iso15066(k.p);
            ADD_FAILURE() << k.why << " accepted";
        } catch (const std::invalid_argument& ex) {
            const std::string m = ex.what();
            EXPECT_EQ(0u, m.rfind("stopping_table: ", 0)) << m;
            EXPECT_NE(std::string::npos, m.find(k.why)) << m;
        }
    }
}

// The table's rounding is proved for bounded inputs only (proofs/gappa/
// iso_table_*.g); outside those ranges the parameters are refused by name.
// Verifies: REQ-CFG-014
TEST(Iso15066, ParametersOutsideTheProvedRangesAreRefusedByName) {
    auto base = [] {
        IsoParams p;
        p.v_r = 1.0;
        p.T_r = 0.1;
        p.deceleration = 2.0;
        return p;
    };
    struct Case {
        const char* name;
        IsoParams p;
    };
    IsoParams a = base();
    a.v_r = 10.5;
    IsoParams b = base();
    b.v_h = 12.0;
    IsoParams c = base();
    c.sensing_latency = 10.01;
    IsoParams d = base();
    d.deceleration = 0.005;
    IsoParams e = base();
    e.deceleration = 2000.0;
    IsoParams f = base();
    f.Z_r = 11.0;
    IsoParams g = base();
    g.deceleration.reset();
    g.T_s = 0.3;
    g.stopping_distance = 10.5;
    IsoParams h = base();
    h.deceleration.reset();
    h.stopping_table = {{1.0, 12.0, 0.2}};
    for (const Case& k :
         {Case{"v_r: must be at most 10 m/s", a}, Case{"v_h: must be at most 10 m/s", b},
          Case{"sensing_latency: must be at most 10 s", c},
          Case{"deceleration: must be at least 0.01 m/s^2", d},
          Case{"deceleration: must be at most 1000 m/s^2", e}, Case{"Z_r: must be at most 10 m", f},
          Case{"stopping_distance: must be at most 10 m", g},
          Case{"stopping_table: sample 0: T_s: must be at most 10 s", h}}) {
        try {
            (void)derive_iso15066(k.p);
            ADD_FAILURE() << k.name << " accepted";
        } catch (const std::invalid_argument& ex) {
            EXPECT_EQ(0u, std::string(ex.what()).rfind(k.name, 0)) << ex.what();
        }
    }
    IsoParams ok = base();
    ok.v_r = 10.0;
    ok.deceleration = 0.01;
    ok.T_r = 10.0;  // the ranges' ends
    EXPECT_NO_THROW((void)derive_iso15066(ok));
}

// Stopping data are chosen by a speed at least the real one: at level 1 of 4
// the binary64 speed fl(1/3 * 0.9) is 0.3, below the real product, so the
// sample at 0.3 m/s does not bound it and the next sample is taken.
// Verifies: REQ-CFG-014, REQ-CFG-016
TEST(Iso15066, StoppingDataAreChosenByTheRealSpeedNotItsRounding) {
    IsoParams p;
    p.v_h = 2.0;
    p.v_r = 0.9;
    p.T_r = 0.1;
    p.stopping_table = {{0.3, 0.1, 0.02}, {0.9, 0.3, 0.2}};
    const double s = 1.0 / 3.0, v = s * 0.9;
    ASSERT_EQ(0.3, v);  // the rounding this case needs
    const std::vector<double> t = ssm::config::iso_speed_table(p, 4);
    // The 0.9 m/s sample: 2.0 (0.1 + 0.3) + 0.3 * 0.1 + 0.2 (the 0.3 m/s one would give 0.45).
    EXPECT_NEAR(1.03 + 1e-9, t[1], kTol);
    // Speeds the rounding does not lower keep their own sample: 0 m/s takes 0.3 m/s's.
    EXPECT_NEAR(2.0 * 0.2 + 0.02 + 1e-9, t[0], kTol);
}
