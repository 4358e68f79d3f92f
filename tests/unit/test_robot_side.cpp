// Robot side: joint logs, the simulated Nao and its stopping model, and the
// closed loop kernel -> command sink -> simulated arm -> encoders -> kernel.
// Verifies: REQ-ROB-004, REQ-ROB-005, REQ-KER-052, REQ-INP-005
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "ssm/robots/joint_log.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/robots/sim_nao.hpp"

using namespace ssm::robots;
namespace fs = std::filesystem;

namespace {
std::string err_of(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
    try {
        read_joint_log(path);
    } catch (const JointLogError& e) {
        return e.what();
    }
    return "(no error)";
}
}  // namespace

TEST(JointLog, ReadsTheCommittedCsvAndRoundTrips) {
    const JointLog log = read_joint_log(std::string(SSM_SOURCE_DIR) + "/tests/data/joints/nao_left_arm.csv");
    ASSERT_EQ(5u, log.joints.size());
    ASSERT_EQ(3u, log.t.size());
    EXPECT_DOUBLE_EQ(0.162, log.q[2][1]);
    for (const char* ext : {".csv", ".jsonl"}) {
        const std::string p = (fs::temp_directory_path() / (std::string("ssm_joint_log") + ext)).string();
        write_joint_log(p, log);
        const JointLog back = read_joint_log(p);
        EXPECT_EQ(log.joints, back.joints);
        EXPECT_EQ(log.t, back.t);
        EXPECT_EQ(log.q, back.q);  // exact: %.17g and JSON round-trip
        for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))  // no temporary left beside it
            EXPECT_NE(0u, e.path().filename().string().rfind(fs::path(p).filename().string() + ".tmp-", 0)) << e.path();
        fs::remove(p);
    }
    // A name that would not read back as one CSV column is refused, nothing written; JSON
    // lines take it (before 2026-12-25 "a,b" was written as two columns).
    for (const char* name : {"a,b", " a", "a "}) {
        JointLog odd = log;
        odd.joints[1] = name;
        const std::string p = (fs::temp_directory_path() / "ssm_joint_log_odd.csv").string();
        fs::remove(p);
        EXPECT_THROW(write_joint_log(p, odd), JointLogError) << name;
        EXPECT_FALSE(fs::exists(p)) << name;
        const std::string q = (fs::temp_directory_path() / "ssm_joint_log_odd.jsonl").string();
        write_joint_log(q, odd);
        EXPECT_EQ(odd.joints, read_joint_log(q).joints) << name;
        fs::remove(q);
    }
    EXPECT_EQ("{\"t\":0.0,\"joints\":{\"LShoulderPitch\":0.5,\"LShoulderRoll\":0.1,\"LElbowYaw\":-1.2,\"LElbowRoll\":-1.0,\"LWristYaw\":0.0}}",
              joint_line(log, 0));
}

TEST(JointLog, ErrorsNameFileLineAndField) {
    const std::string d = fs::temp_directory_path().string();
    EXPECT_EQ(d + "/a.csv:3: LElbowRoll: 'x' is not a finite number",
              err_of(d + "/a.csv", "t,LShoulderRoll,LElbowRoll\n0.0,0.1,-1\n0.1,0.2,x\n"));
    EXPECT_EQ(d + "/b.csv:3: time 0.050000 s goes backwards", err_of(d + "/b.csv", "t,J\n0.1,0\n0.05,0\n"));
    EXPECT_EQ(d + "/c.csv:2: 2 columns, header has 3", err_of(d + "/c.csv", "t,J,K\n0.1,0\n"));
    EXPECT_EQ(d + "/d.csv:1: the first column must be t", err_of(d + "/d.csv", "time,J\n"));
    EXPECT_EQ(d + "/e.jsonl:2: joint J: missing or not a number",
              err_of(d + "/e.jsonl", "{\"t\":0,\"joints\":{\"J\":0}}\n{\"t\":1,\"joints\":{\"K\":0}}\n"));
    EXPECT_EQ(d + "/f.txt: unknown format (use .csv or .jsonl)", err_of(d + "/f.txt", "t,J\n"));
    EXPECT_EQ(d + "/g.csv:2: t: 'nan' is not a finite number", err_of(d + "/g.csv", "t,J\nnan,0\n"));
    // Each cell is the whole of a decimal (REQ-INP-005): no hexadecimal, no
    // trailing characters.
    EXPECT_EQ(d + "/h.csv:2: J: '0x1p-2' is not a finite number", err_of(d + "/h.csv", "t,J\n0,0x1p-2\n"));
    EXPECT_EQ(d + "/h.csv:2: J: '0.5rad' is not a finite number", err_of(d + "/h.csv", "t,J\n0,0.5rad\n"));
    EXPECT_EQ(d + "/h.csv:2: t: '1e' is not a finite number", err_of(d + "/h.csv", "t,J\n1e,0\n"));
    // A trailing comma is an empty last cell: a column more than the header.
    EXPECT_EQ(d + "/i.csv:2: 3 columns, header has 2", err_of(d + "/i.csv", "t,J\n0,1,\n"));
}

// Every sample has one value per joint, and the joints are named by text
// that can be quoted: found by fuzz_tables.
TEST(JointLog, TheColumnsAreNamedJointsAndQuotedAsOneLine) {
    const std::string d = fs::temp_directory_path().string();
    // A first JSON line without joints named no column; the next line's
    // joints were then taken as the columns, and the first sample had no
    // value for them (a read past its end where a joint was looked up).
    EXPECT_EQ(d + "/a.jsonl:1: /joints: {}: names no joint",
              err_of(d + "/a.jsonl", "{\"t\":0,\"joints\":{}}\n{\"t\":1,\"joints\":{\"J\":0.5}}\n"));
    EXPECT_EQ(d + "/b.csv:1: no joint column after t", err_of(d + "/b.csv", "t\n0\n"));
    // A joint name must be UTF-8 text without control characters (a name
    // that is not UTF-8 made joint_line throw the JSON library's exception).
    EXPECT_EQ(d + "/c.csv:1: column 2: joint name 'J\\xff' is not UTF-8 text without control characters",
              err_of(d + "/c.csv", "t,J\xff\n0,1\n"));
    EXPECT_EQ(d + "/c.jsonl:1: /joints: joint name 'J\\x0aK' is not UTF-8 text without control characters",
              err_of(d + "/c.jsonl", "{\"t\":0,\"joints\":{\"J\\nK\":0.5}}\n"));
    // Nor empty, in either format (JSON lines took "" before 2026-12-25; CSV never did).
    EXPECT_EQ(d + "/c.jsonl:1: /joints: \"\": empty joint name", err_of(d + "/c.jsonl", "{\"t\":0,\"joints\":{\"\":0.5}}\n"));
    EXPECT_EQ(d + "/c.csv:1: column 2: empty or duplicate joint name", err_of(d + "/c.csv", "t,\n0,1\n"));
    // A cell is quoted as one line of UTF-8 text, cut at 60 bytes.
    EXPECT_EQ(d + "/e.csv:2: J: '1\\x01\\xd9' is not a finite number", err_of(d + "/e.csv", "t,J\n0,1\x01\xd9\n"));
    EXPECT_EQ(d + "/e.csv:2: J: '" + std::string(57, '7') + "...' is not a finite number",
              err_of(d + "/e.csv", "t,J\n0," + std::string(5000, '7') + "x\n"));
}

TEST(SimNao, StopsWithinTheModelledDistanceAndHolds) {
    SimulatedNao sim;
    sim.command(0.0, 1.0);
    sim.sense(2.0);
    const double rate0 = sim.rate();
    EXPECT_NEAR(1.0 / 4.0, rate0, 1e-12);  // full speed: one cycle per 4 s
    const double phase0 = sim.phase();
    const std::vector<double> q0 = sim.sense(2.0);
    sim.command(2.0, 0.0);  // STOP
    std::vector<double> q = sim.sense(3.0);
    EXPECT_EQ(0.0, sim.rate());
    const double moved = sim.phase() - phase0;
    EXPECT_GT(moved, 0.0);
    EXPECT_LE(moved, sim.stopping_phase(rate0) + 1e-3 * rate0);  // one integration step of slack
    for (size_t k = 0; k < q.size(); ++k)
        EXPECT_LE(std::fabs(q[k] - q0[k]),
                  sim.max_joint_per_phase() * (sim.stopping_phase(rate0) + 1e-3 * rate0) + 1e-12);
    // Held: the sensed angles do not change while stopped.
    EXPECT_EQ(q, sim.sense(5.0));
    // Reduced speed: half the phase rate.
    sim.command(5.0, 0.5);
    sim.sense(7.0);
    EXPECT_NEAR(0.5 / 4.0, sim.rate(), 1e-12);
    sim.command(7.0, 2.0);  // nonsense command: halt
    sim.sense(8.0);
    EXPECT_EQ(0.0, sim.rate());
    EXPECT_THROW(sim.sense(1.0), std::invalid_argument);
}

TEST(SimNao, ClosedLoopWithTheKernel) {
    const BuiltinChain arm = builtin_chain("nao_left_arm");
    auto mon = std::make_unique<ssm_monitor>();
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 1;
    c.n_robot = 3;
    c.h_compen_m[0] = 0.15;
    for (int j = 0; j < 3; ++j) c.r_compen_m[j] = arm.r_compen_m[size_t(j)];
    c.s_p_m = 0.05;
    c.s_p_red_m = 0.20;
    c.restart = SSM_RESTART_AUTOMATIC;
    c.hysteresis_m = 0.02;
    c.hold_s = 0.3;
    ASSERT_EQ(SSM_OK, ssm_monitor_init(mon.get(), &c, nullptr));
    ASSERT_EQ(SSM_OK, ssm_monitor_set_chain(mon.get(), &arm.chain, nullptr));
    // Where the end effector is at the start of the motion: the person's wrist
    // 0.22 m from it, in the way of the swing, for 4 s; then they leave.
    SimulatedNao sim;
    std::vector<double> q = sim.sense(0.0);
    ssm_vec3 ee[3];
    ASSERT_EQ(SSM_OK, ssm_chain_forward(&arm.chain, q.data(), 5, ee, 3));
    const ssm_vec3 near{ee[0].x_m + 0.22, ee[0].y_m, ee[0].z_m};
    const ssm_vec3 away{ee[0].x_m + 2.0, ee[0].y_m, ee[0].z_m};
    auto h = std::make_unique<ssm_human_input>();
    auto j = std::make_unique<ssm_joint_input>();
    double stop_t = -1, stop_phase = 0, stop_rate = 0, resume_t = -1;
    bool stopped_seen = false;
    for (int k = 0; k <= 500; ++k) {  // 10 s at 50 Hz
        const double t = 0.02 * k;
        const int64_t ns = int64_t(std::llround(t * 1e9)) + 1'000'000'000;
        q = sim.sense(t);
        std::memset(h.get(), 0, sizeof *h);
        h->struct_size = sizeof *h;
        h->capture_ns = ns;
        h->n_persons = 1;
        h->persons[0].kp[0] = {t < 4.0 ? near : away, 0.9, 1, 0};
        std::memset(j.get(), 0, sizeof *j);
        j->struct_size = sizeof *j;
        j->capture_ns = ns;
        j->n_joints = 5;
        for (int n = 0; n < 5; ++n) j->q[n] = q[size_t(n)];
        ssm_decision d;
        d.struct_size = sizeof d;
        ASSERT_EQ(SSM_OK, ssm_monitor_step_joints(mon.get(), h.get(), j.get(), ns, &d));
        ASSERT_EQ(0u, d.faults);
        if (d.mode == SSM_MODE_STOP && stop_t < 0 && t > 0.1) {
            stop_t = t;
            stop_phase = sim.phase();
            stop_rate = sim.rate();
        }
        if (stop_t >= 0 && d.mode == SSM_MODE_STOP) {
            stopped_seen = true;
            // Once stopped, it never runs beyond its modelled stopping distance.
            EXPECT_LE(sim.phase() - stop_phase, sim.stopping_phase(stop_rate) + 1e-3 * stop_rate + 1e-12) << "t=" << t;
        }
        if (stopped_seen && resume_t < 0 && d.mode != SSM_MODE_STOP) {
            resume_t = t;
            EXPECT_GE(t, 4.0);  // only after the person left: the kernel allows it
        }
        sim.command(t, d.speed_fraction);
    }
    EXPECT_TRUE(stopped_seen);
    EXPECT_GT(stop_t, 0.0);
    EXPECT_GE(resume_t, 4.3);  // 0.3 s hold after the person left at t = 4 s
    EXPECT_GT(sim.rate(), 0.0);  // moving again at the end
}
