// Step time of the kernel beside a plain scalar loop with sqrt over the same
// pairs, measured in the same run (report ratios, not absolute times).
// Cases: the paper (18 x 3), 25 x 16, and 8 persons x 25 x 32 (6400 pairs).
// SPDX-License-Identifier: Apache-2.0
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include "ssm/ssm.h"

namespace {

struct Case {
    std::unique_ptr<ssm_config> cfg = std::make_unique<ssm_config>();
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_robot_input> r = std::make_unique<ssm_robot_input>();
    std::vector<double> sd, sr;
    Case(unsigned persons, unsigned types, unsigned robots) {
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
        if (ssm_monitor_init(mon.get(), cfg.get(), nullptr) != SSM_OK) std::abort();
        std::memset(h.get(), 0, sizeof *h);
        std::memset(r.get(), 0, sizeof *r);
        h->struct_size = sizeof *h;
        r->struct_size = sizeof *r;
        h->n_persons = persons;
        r->n_keypoints = robots;
        for (unsigned p = 0; p < persons; ++p)
            for (unsigned i = 0; i < types; ++i)
                h->persons[p].kp[i] = {{pos(g) + 2.5, pos(g), pos(g)}, 0.9, 1, 0};  // clear of the robot
        for (unsigned j = 0; j < robots; ++j) r->kp[j] = {pos(g) * 0.3, pos(g) * 0.3, pos(g) * 0.3};
        sd.resize(size_t{types} * robots);
        sr.resize(sd.size());
        if (ssm_separation_matrices(cfg.get(), nullptr, sd.data(), sr.data(), sd.size(), nullptr) != SSM_OK)
            std::abort();
    }
};

void BM_KernelStep(benchmark::State& st) {
    Case c(unsigned(st.range(0)), unsigned(st.range(1)), unsigned(st.range(2)));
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

#define SSM_CASES ->Args({1, 18, 3})->Args({1, 25, 16})->Args({8, 25, 32})
BENCHMARK(BM_KernelStep) SSM_CASES;
BENCHMARK(BM_ScalarSqrtBaseline) SSM_CASES;

}  // namespace

BENCHMARK_MAIN();
