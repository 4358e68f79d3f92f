// Step time of the kernel beside a plain scalar loop with sqrt over the same
// pairs, measured in the same run (report ratios, not absolute times).
// Cases: the paper (18 x 3), 25 x 16, 8 persons x 25 x 32 (6400 pairs), and
// every capacity (8 x 32 x 64, 16384 pairs, all present); BM_WorstCaseStep(Iso):
// the capacities with keypoints missing, hysteresis and FK (below);
// BM_KernelStepIso is the same step under the iso15066 speed policy (21
// levels, spec/iso15066.md): its extra binary search over the levels;
// BM_KernelStepIsoDirected adds robot keypoint velocities and the directed
// columns (REQ-KER-073): a column test per present pair and pass.
// BM_BareLoopV3 / BM_BareLoopBase: the reference of issue #18, the mode alone
// from squared thresholds (bare_loop.hpp), for x86-64-v3 and for the baseline
// ISA. tools/bench_ratios.py runs this binary and prints every kernel case as
// a ratio to the references measured in the same run.
// SPDX-License-Identifier: Apache-2.0
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include "bare_loop.hpp"
#include "ssm/ssm.h"

namespace {

struct Case {
    std::unique_ptr<ssm_config> cfg = std::make_unique<ssm_config>();
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_robot_input> r = std::make_unique<ssm_robot_input>();
    std::vector<double> sd, sr;
    Case(unsigned persons, unsigned types, unsigned robots, bool iso = false, bool directed = false) {
        ssm_config_init(cfg.get());
        cfg->n_human = types;
        cfg->n_robot = robots;
        std::mt19937 g(42);
        std::uniform_real_distribution<double> off(0.0, 0.2), pos(-1.5, 1.5);
        for (unsigned i = 0; i < types; ++i) { cfg->h_s_m[i] = off(g); cfg->h_compen_m[i] = off(g); }
        for (unsigned j = 0; j < robots; ++j) { cfg->r_s_m[j] = off(g); cfg->r_compen_m[j] = off(g); }
        cfg->s_p_m = 0.05;
        cfg->s_p_red_m = 0.20;
        cfg->max_human_age_s = 10;
        cfg->max_robot_age_s = 10;
        cfg->restart = SSM_RESTART_AUTOMATIC;
        if (iso) {
            cfg->speed_policy = SSM_SPEED_ISO15066;
            cfg->n_speed_levels = 21;
            for (unsigned k = 0; k < 21; ++k) cfg->speed_s_p_m[k] = 0.05 + 0.01 * k;
        }
        if (directed) {
            cfg->directed_speed = 1;
            cfg->speed_v_r_m_s = 1.0;
            for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q)
                for (unsigned k = 0; k < 21; ++k) cfg->speed_s_p_dir_m[q][k] = cfg->speed_s_p_m[k] * (q + 1) / 9.0;
        }
        if (ssm_monitor_init(mon.get(), cfg.get(), nullptr) != SSM_OK) std::abort();
        std::memset(h.get(), 0, sizeof *h);
        std::memset(r.get(), 0, sizeof *r);
        h->struct_size = sizeof *h;
        r->struct_size = sizeof *r;
        h->n_persons = persons;
        r->n_keypoints = robots;
        // Clear of the robot; the capacity case (16384 pairs) 1 m farther, as
        // so many draws come nearer (the smaller cases keep their old scenes).
        const double out = size_t{persons} * types * robots > 6400u ? 3.5 : 2.5;
        for (unsigned p = 0; p < persons; ++p)
            for (unsigned i = 0; i < types; ++i)
                h->persons[p].kp[i] = {{pos(g) + out, pos(g), pos(g)}, 0.9, 1, 0};
        for (unsigned j = 0; j < robots; ++j) r->kp[j] = {pos(g) * 0.3, pos(g) * 0.3, pos(g) * 0.3};
        if (directed) {  // half of v_r in random directions
            r->has_velocity = 1;
            for (unsigned j = 0; j < robots; ++j) {
                const double x = pos(g), y = pos(g), z = pos(g), n = std::sqrt(x * x + y * y + z * z) + 1e-9;
                r->v[j] = {0.5 * x / n, 0.5 * y / n, 0.5 * z / n};
            }
        }
        sd.resize(size_t{types} * robots);
        sr.resize(sd.size());
        if (ssm_separation_matrices(cfg.get(), nullptr, sd.data(), sr.data(), sd.size(), nullptr) != SSM_OK)
            std::abort();
    }
};

void kernel_step(benchmark::State& st, bool iso, bool directed = false) {
    Case c(unsigned(st.range(0)), unsigned(st.range(1)), unsigned(st.range(2)), iso, directed);
    ssm_decision d;
    d.struct_size = sizeof d;
    int64_t t = 1000;
    for (auto _ : st) {
        c.h->capture_ns = c.r->capture_ns = t;
        if (ssm_monitor_step(c.mon.get(), c.h.get(), c.r.get(), t, &d) != SSM_OK) std::abort();
        benchmark::DoNotOptimize(d);
        t += 1000;
    }
    st.counters["pairs"] = double(st.range(0) * st.range(1) * st.range(2));
    if (d.mode != SSM_MODE_NORMAL) st.SkipWithError("scene not clear");
}
void BM_KernelStep(benchmark::State& st) { kernel_step(st, false); }
void BM_KernelStepIso(benchmark::State& st) { kernel_step(st, true); }
void BM_KernelStepIsoDirected(benchmark::State& st) { kernel_step(st, true, true); }

// Baseline: the obvious loop, sqrt per pair, min margin and mode, no checks.
void BM_ScalarSqrtBaseline(benchmark::State& st) {
    Case c(unsigned(st.range(0)), unsigned(st.range(1)), unsigned(st.range(2)));
    const unsigned np = unsigned(st.range(0)), nt = unsigned(st.range(1)), nr = unsigned(st.range(2));
    for (auto _ : st) {
        int mode = 2;
        double best = 1e9;
        for (unsigned p = 0; p < np; ++p)
            for (unsigned i = 0; i < nt; ++i) {
                const ssm_vec3& hp = c.h->persons[p].kp[i].p;
                for (unsigned j = 0; j < nr; ++j) {
                    const ssm_vec3& rp = c.r->kp[j];
                    const double dx = hp.x_m - rp.x_m, dy = hp.y_m - rp.y_m, dz = hp.z_m - rp.z_m;
                    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
                    const double sdv = c.sd[i * nr + j], srv = c.sr[i * nr + j];
                    if (d <= sdv) mode = 0;
                    else if (d <= srv && mode > 1) mode = 1;
                    if (d - srv < best) best = d - srv;
                }
            }
        benchmark::DoNotOptimize(mode);
        benchmark::DoNotOptimize(best);
    }
    st.counters["pairs"] = double(st.range(0) * st.range(1) * st.range(2));
}

// The bare loop over the same scene (structure of arrays, lanes past the last
// type repeat it, as the kernel pads).
bare::Data bare_data(const Case& c, unsigned np, unsigned nt, unsigned nr) {
    bare::Data d;
    d.persons = np;
    d.types = nt;
    d.robots = nr;
    d.padded = (nt + 3u) / 4u * 4u;  // a multiple of both lane counts
    for (unsigned p = 0; p < np; ++p)
        for (unsigned i = 0; i < d.padded; ++i) {
            const ssm_vec3& hp = c.h->persons[p].kp[i < nt ? i : nt - 1].p;
            d.hx.push_back(hp.x_m);
            d.hy.push_back(hp.y_m);
            d.hz.push_back(hp.z_m);
        }
    for (unsigned j = 0; j < nr; ++j) {
        d.rx.push_back(c.r->kp[j].x_m);
        d.ry.push_back(c.r->kp[j].y_m);
        d.rz.push_back(c.r->kp[j].z_m);
        for (unsigned i = 0; i < d.padded; ++i) {
            const unsigned t = i < nt ? i : nt - 1;
            d.td2.push_back(c.sd[t * nr + j] * c.sd[t * nr + j]);
            d.tr2.push_back(c.sr[t * nr + j] * c.sr[t * nr + j]);
        }
    }
    return d;
}
void bare_loop(benchmark::State& st, int (*mode)(const bare::Data&)) {
    Case c(unsigned(st.range(0)), unsigned(st.range(1)), unsigned(st.range(2)));
    const bare::Data d = bare_data(c, unsigned(st.range(0)), unsigned(st.range(1)), unsigned(st.range(2)));
    int m = 0;
    for (auto _ : st) {
        benchmark::DoNotOptimize(&d);
        m = mode(d);
        benchmark::DoNotOptimize(m);
    }
    st.counters["pairs"] = double(st.range(0) * st.range(1) * st.range(2));
    if (m != 2) st.SkipWithError("scene not clear");
}
void BM_BareLoopV3(benchmark::State& st) {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
        st.SkipWithError("this CPU has no x86-64-v3 (AVX2)");
        return;
    }
    bare_loop(st, bare::mode_v3);
}
void BM_BareLoopBase(benchmark::State& st) { bare_loop(st, bare::mode_base); }

// Issue 8: forward kinematics of a 7-joint arm with 8 keypoints inside the
// kernel plus the decision against 25 human keypoints, per step; beside it
// the same step with the 8 keypoint positions given (FK cost = the difference).
struct ArmCase {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_joint_input> q = std::make_unique<ssm_joint_input>();
    std::unique_ptr<ssm_robot_input> r = std::make_unique<ssm_robot_input>();
    ArmCase() {
        ssm_config c;
        ssm_config_init(&c);
        c.n_human = 25;
        c.n_robot = 8;
        for (unsigned i = 0; i < 25; ++i) c.h_compen_m[i] = 0.1;
        for (unsigned j = 0; j < 8; ++j) c.r_compen_m[j] = 0.08;
        c.s_p_m = 0.1; c.s_p_red_m = 0.3; c.max_human_age_s = 10; c.max_robot_age_s = 10;
        c.restart = SSM_RESTART_AUTOMATIC;
        if (ssm_monitor_init(mon.get(), &c, nullptr) != SSM_OK) std::abort();
        ssm_chain ch;
        std::memset(&ch, 0, sizeof ch);
        ch.struct_size = sizeof ch;
        ch.base_rot[0] = ch.base_rot[4] = ch.base_rot[8] = 1.0;
        ch.n_joints = 7;
        const double axes[7][3] = {{0, 0, 1}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0, 1}};
        for (unsigned k = 0; k < 7; ++k) {
            ssm_joint& j = ch.joints[k];
            j.parent = k == 0 ? SSM_NO_INDEX : k - 1;
            j.type = SSM_JOINT_REVOLUTE;
            j.origin_rot[0] = j.origin_rot[4] = j.origin_rot[8] = 1.0;
            j.origin_xyz_m[2] = k == 0 ? 0.34 : 0.2;
            for (int a = 0; a < 3; ++a) j.axis[a] = axes[k][a];
            j.lower = -2.9; j.upper = 2.9;
        }
        ch.n_keypoints = 8;
        for (unsigned k = 0; k < 8; ++k) {
            ch.keypoints[k].joint = k == 0 ? SSM_NO_INDEX : k - 1;
            ch.keypoints[k].offset_m[2] = 0.1;
        }
        if (ssm_monitor_set_chain(mon.get(), &ch, nullptr) != SSM_OK) std::abort();
        std::memset(h.get(), 0, sizeof *h);
        h->struct_size = sizeof *h;
        h->n_persons = 1;
        for (unsigned i = 0; i < 25; ++i) h->persons[0].kp[i] = {{2.0 + 0.01 * i, 0.5, 1.0}, 0.9, 1, 0};
        std::memset(q.get(), 0, sizeof *q);
        q->struct_size = sizeof *q;
        q->n_joints = 7;
        const double pose[7] = {0.1, 0.4, -0.2, -1.2, 0.3, 1.0, 0.2};
        for (unsigned k = 0; k < 7; ++k) q->q[k] = pose[k];
        std::memset(r.get(), 0, sizeof *r);
        r->struct_size = sizeof *r;
        r->n_keypoints = 8;
        if (ssm_chain_forward(&ch, q->q, 7, r->kp, 8) != SSM_OK) std::abort();
    }
};

void BM_ArmJointsStep(benchmark::State& st) {
    ArmCase c;
    ssm_decision d;
    d.struct_size = sizeof d;
    int64_t t = 1000;
    for (auto _ : st) {
        c.h->capture_ns = c.q->capture_ns = t;
        if (ssm_monitor_step_joints(c.mon.get(), c.h.get(), c.q.get(), t, &d) != SSM_OK) std::abort();
        benchmark::DoNotOptimize(d);
        t += 1000;
    }
    if (d.mode != SSM_MODE_NORMAL) st.SkipWithError("scene not clear");
}
void BM_ArmPositionsStep(benchmark::State& st) {
    ArmCase c;
    ssm_decision d;
    d.struct_size = sizeof d;
    int64_t t = 1000;
    for (auto _ : st) {
        c.h->capture_ns = c.r->capture_ns = t;
        if (ssm_monitor_step(c.mon.get(), c.h.get(), c.r.get(), t, &d) != SSM_OK) std::abort();
        benchmark::DoNotOptimize(d);
        t += 1000;
    }
    if (d.mode != SSM_MODE_NORMAL) st.SkipWithError("scene not clear");
}
BENCHMARK(BM_ArmJointsStep);
BENCHMARK(BM_ArmPositionsStep);

// Issue #18's worst case: every capacity full (8 persons x 32 human types x
// 64 robot keypoints = 16384 pairs), the robot's keypoints through the kernel's
// FK (a 16-joint chain, 4 keypoints per joint), every other keypoint of every
// person missing (bounded through a 31-limb chain skeleton; under iso15066 also
// by the reachability bound: ids 1..8, all seen in a first step), and the mode
// held below NORMAL (hold 60 s, hysteresis 0.1 m), so every hysteresis pass
// runs: the paper policy's relaxed thresholds, iso15066's second level search
// (65 levels). The scene stays clear, so nothing short-circuits.
struct WorstCase {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_joint_input> q = std::make_unique<ssm_joint_input>();
    explicit WorstCase(bool iso) {
        auto c = std::make_unique<ssm_config>();
        ssm_config_init(c.get());
        c->n_human = SSM_MAX_HUMAN_TYPES;
        c->n_robot = SSM_MAX_ROBOT_KEYPOINTS;
        for (unsigned i = 0; i < c->n_human; ++i) c->h_compen_m[i] = 0.1;
        for (unsigned j = 0; j < c->n_robot; ++j) c->r_compen_m[j] = 0.05;
        c->s_p_m = 0.1; c->s_p_red_m = 0.3; c->max_human_age_s = 10; c->max_robot_age_s = 10;
        c->restart = SSM_RESTART_AUTOMATIC;
        c->hysteresis_m = 0.1;
        c->hold_s = SSM_MAX_HOLD_S;
        c->n_limbs = c->n_human - 1u;
        for (unsigned l = 0; l < c->n_limbs; ++l) c->limbs[l] = {l, l + 1u, 0.3};
        if (iso) {
            c->speed_policy = SSM_SPEED_ISO15066;
            c->n_speed_levels = SSM_MAX_SPEED_LEVELS;
            for (unsigned k = 0; k < SSM_MAX_SPEED_LEVELS; ++k) c->speed_s_p_m[k] = 0.1 + 0.005 * k;
            c->reach_speed_m_s = 2.0;
            c->reach_gap_s = 10.0;
        }
        if (ssm_monitor_init(mon.get(), c.get(), nullptr) != SSM_OK) std::abort();
        ssm_chain ch;
        ssm_chain_init(&ch);
        ch.base_rot[0] = ch.base_rot[4] = ch.base_rot[8] = 1.0;
        ch.n_joints = SSM_MAX_JOINTS;
        for (unsigned k = 0; k < SSM_MAX_JOINTS; ++k) {
            ssm_joint& j = ch.joints[k];
            j.parent = k == 0 ? SSM_NO_INDEX : k - 1;
            j.type = SSM_JOINT_REVOLUTE;
            j.origin_rot[0] = j.origin_rot[4] = j.origin_rot[8] = 1.0;
            j.origin_xyz_m[2] = 0.05;
            j.axis[k % 2 == 0 ? 2 : 1] = 1.0;
            j.lower = -2.9; j.upper = 2.9;
        }
        ch.n_keypoints = SSM_MAX_ROBOT_KEYPOINTS;
        for (unsigned k = 0; k < SSM_MAX_ROBOT_KEYPOINTS; ++k) {
            ch.keypoints[k].joint = k / 4u;
            ch.keypoints[k].offset_m[0] = 0.01 * (k % 4u);
        }
        if (ssm_monitor_set_chain(mon.get(), &ch, nullptr) != SSM_OK) std::abort();
        ssm_joint_input_init(q.get());
        q->n_joints = SSM_MAX_JOINTS;
        for (unsigned k = 0; k < SSM_MAX_JOINTS; ++k) q->q[k] = 0.1 * double(k % 3) - 0.1;
        ssm_human_input_init(h.get());
        h->n_persons = SSM_MAX_PERSONS;
        for (unsigned p = 0; p < SSM_MAX_PERSONS; ++p) {
            h->persons[p].id = p + 1u;
            for (unsigned i = 0; i < SSM_MAX_HUMAN_TYPES; ++i)
                h->persons[p].kp[i] = {{3.0 + 0.3 * p, -1.0 + 0.06 * i, 0.5 + 0.01 * i}, 0.9, 1, 0};
        }
        ssm_decision d;
        ssm_decision_init(&d);
        h->capture_ns = q->capture_ns = 1000;  // every keypoint seen once (the reach bound's tracks)
        if (ssm_monitor_step_joints(mon.get(), h.get(), q.get(), 1000, &d) != SSM_OK) std::abort();
        for (unsigned p = 0; p < SSM_MAX_PERSONS; ++p)
            for (unsigned i = 1; i < SSM_MAX_HUMAN_TYPES; i += 2) h->persons[p].kp[i].valid = 0;
    }
};

void worst_case(benchmark::State& st, bool iso) {
    WorstCase c(iso);
    ssm_decision d;
    ssm_decision_init(&d);
    int64_t t = 2000;
    for (auto _ : st) {
        c.h->capture_ns = c.q->capture_ns = t;
        if (ssm_monitor_step_joints(c.mon.get(), c.h.get(), c.q.get(), t, &d) != SSM_OK) std::abort();
        benchmark::DoNotOptimize(d);
        t += 1000;
    }
    st.counters["pairs"] = double(SSM_MAX_PERSONS * SSM_MAX_HUMAN_TYPES * SSM_MAX_ROBOT_KEYPOINTS);
    // Held below NORMAL by the hold time, with a clear scene and no fault: the worst path ran.
    const bool held = (d.flags & SSM_FLAG_HOLDING) != 0u && d.mode != SSM_MODE_NORMAL;
    if (d.faults != 0u || d.raw_mode != SSM_MODE_NORMAL || !held) st.SkipWithError("not the worst case's path");
}
void BM_WorstCaseStep(benchmark::State& st) { worst_case(st, false); }
void BM_WorstCaseStepIso(benchmark::State& st) { worst_case(st, true); }
BENCHMARK(BM_WorstCaseStep);
BENCHMARK(BM_WorstCaseStepIso);

#define SSM_CASES ->Args({1, 18, 3})->Args({1, 25, 16})->Args({8, 25, 32})->Args({8, 32, 64})
BENCHMARK(BM_KernelStep) SSM_CASES;
BENCHMARK(BM_KernelStepIso) SSM_CASES;
BENCHMARK(BM_KernelStepIsoDirected) SSM_CASES;
BENCHMARK(BM_ScalarSqrtBaseline) SSM_CASES;
BENCHMARK(BM_BareLoopV3) SSM_CASES;
BENCHMARK(BM_BareLoopBase) SSM_CASES;

}  // namespace

BENCHMARK_MAIN();
