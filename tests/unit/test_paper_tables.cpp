// Tables II, III and IV of the paper from the Table I compensation values.
// Verifies: REQ-KER-002, INV-01
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "../support/paper_config.hpp"

using namespace ssm_test;

namespace {
struct Matrices { std::vector<double> g, d, r; };
Matrices matrices(const ssm_config& c) {
    Matrices m;
    const size_t n = size_t{c.n_human} * c.n_robot;
    m.g.resize(n); m.d.resize(n); m.r.resize(n);
    ssm_config_error err; ssm_config_error_init(&err);
    EXPECT_EQ(SSM_OK, ssm_separation_matrices(&c, m.g.data(), m.d.data(), m.r.data(), n, &err));
    return m;
}
std::string cm(double v) { char b[32]; std::snprintf(b, sizeof b, "%.2f", v); return b; }
double at(const std::vector<double>& v, unsigned i, unsigned j) { return v[i * kRobotCount + j]; }

struct Row { char scenario; double sd_nose, sd_wrist, sr_nose, sr_wrist; };
class PaperTables : public ::testing::TestWithParam<Row> {};
}  // namespace

// Table II (A), Table III (B), Table IV (C): end-effector row, nose and right wrist.
TEST_P(PaperTables, EndEffectorRowMatchesPaper) {
    const Row row = GetParam();
    const Matrices m = matrices(paper_config(row.scenario));
    EXPECT_EQ(cm(row.sd_nose), cm(at(m.d, kNose, kEndEffector)));
    EXPECT_EQ(cm(row.sd_wrist), cm(at(m.d, kRWrist, kEndEffector)));
    EXPECT_EQ(cm(row.sr_nose), cm(at(m.r, kNose, kEndEffector)));
    EXPECT_EQ(cm(row.sr_wrist), cm(at(m.r, kRWrist, kEndEffector)));
    EXPECT_NEAR(row.sd_nose, at(m.d, kNose, kEndEffector), 1e-12);
    EXPECT_NEAR(row.sd_wrist, at(m.d, kRWrist, kEndEffector), 1e-12);
    EXPECT_NEAR(row.sr_nose, at(m.r, kNose, kEndEffector), 1e-12);
    EXPECT_NEAR(row.sr_wrist, at(m.r, kRWrist, kEndEffector), 1e-12);
}
INSTANTIATE_TEST_SUITE_P(Scenarios, PaperTables,
                         ::testing::Values(Row{'A', 0.21, 0.26, 0.36, 0.41},
                                           Row{'B', 0.36, 0.26, 0.51, 0.41},
                                           Row{'C', 0.46, 0.36, 0.61, 0.51}));

TEST(PaperTables, EveryPairFollowsTheFormulaAndIsOrdered) {
    for (char s : {'A', 'B', 'C'}) {
        const ssm_config c = paper_config(s);
        const Matrices m = matrices(c);
        for (unsigned i = 0; i < c.n_human; ++i) {
            for (unsigned j = 0; j < c.n_robot; ++j) {
                const double g = c.h_s_m[i] + c.s_p_m + c.r_s_m[j];
                EXPECT_NEAR(g, at(m.g, i, j), 1e-15);
                EXPECT_NEAR(c.h_compen_m[i] + g + c.r_compen_m[j], at(m.d, i, j), 1e-15);
                EXPECT_NEAR(at(m.d, i, j) + (c.s_p_red_m - c.s_p_m), at(m.r, i, j), 1e-15);
                EXPECT_LE(at(m.g, i, j), at(m.d, i, j));  // INV-01
                EXPECT_LE(at(m.d, i, j), at(m.r, i, j));
            }
        }
    }
}

TEST(PaperTables, SelectivelyModifiedPairAddsToAllThree) {
    ssm_config c = paper_config('A');
    c.n_pair_offsets = 1;
    c.pair_offsets[0] = ssm_pair_offset{kLWrist, kRobotElbow, 0.07};
    const Matrices base = matrices(paper_config('A'));
    const Matrices m = matrices(c);
    for (unsigned i = 0; i < c.n_human; ++i)
        for (unsigned j = 0; j < c.n_robot; ++j) {
            const double add = (i == kLWrist && j == kRobotElbow) ? 0.07 : 0.0;
            EXPECT_NEAR(at(base.g, i, j) + add, at(m.g, i, j), 1e-15);
            EXPECT_NEAR(at(base.d, i, j) + add, at(m.d, i, j), 1e-15);
            EXPECT_NEAR(at(base.r, i, j) + add, at(m.r, i, j), 1e-15);
        }
}

TEST(PaperTables, BufferTooSmallAndNullBuffers) {
    const ssm_config c = paper_config('A');
    std::vector<double> small(10);
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL,
              ssm_separation_matrices(&c, small.data(), nullptr, nullptr, small.size(), nullptr));
    EXPECT_EQ(SSM_OK, ssm_separation_matrices(&c, nullptr, nullptr, nullptr, 0, nullptr));
}
