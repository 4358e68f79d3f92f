// Allocation trap with a positive control (after Eigen's test/nomalloc.cpp):
// replace the global allocation functions, show the trap fires on a real
// allocation, then run the kernel's whole API and show it never trips.
// Verifies: REQ-KER-041
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "../support/paper_config.hpp"

namespace {
thread_local bool g_armed = false;
thread_local long g_trapped = 0;
void note() {
    if (g_armed) ++g_trapped;
}
struct Armed {
    Armed() { g_trapped = 0; g_armed = true; }
    ~Armed() { g_armed = false; }
};
}  // namespace

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // the replacements pair malloc/free themselves
void* operator new(std::size_t n) {
    note();
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    note();
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { note(); std::free(p); }
void operator delete[](void* p) noexcept { note(); std::free(p); }
void operator delete(void* p, std::size_t) noexcept { note(); std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { note(); std::free(p); }

TEST(AllocTrap, PositiveControlFires) {
    long seen = 0;
    {
        Armed a;
        auto v = std::make_unique<std::vector<int>>(100, 1);
        v->push_back(2);
        seen = g_trapped;
    }
    EXPECT_GE(seen, 2);
}

TEST(AllocTrap, KernelNeverAllocates) {
    using namespace ssm_test;
    auto mon = std::make_unique<ssm_monitor>();
    auto h = std::make_unique<ssm_human_input>(empty_human(1000));
    auto r = std::make_unique<ssm_robot_input>(robot_at(1000, kRobotCount, 0, 0, 0));
    ssm_config c = paper_config('A');
    std::vector<double> buf(size_t{c.n_human} * c.n_robot);
    place_person(*h, 0, kCocoCount, 0.3, 0.0, 0.0);
    place_person(*h, 1, kCocoCount, 2.0, 0.0, 0.0);
    h->persons[1].kp[kRWrist].valid = 0;  // exercise the skeleton bound too
    long trapped = -1;
    {
        Armed a;
        ssm_config_error e;
        ssm_config_error_init(&e);
        bool ok = ssm_config_validate(&c, &e) == SSM_OK;
        ok = ok && ssm_separation_matrices(&c, buf.data(), buf.data(), buf.data(), buf.size(), &e) == SSM_OK;
        ok = ok && ssm_monitor_init(mon.get(), &c, &e) == SSM_OK;
        ssm_decision d;
        d.struct_size = sizeof d;
        for (int k = 0; k < 100 && ok; ++k)
            ok = ssm_monitor_step(mon.get(), h.get(), r.get(), 1000 + k, &d) == SSM_OK;
        ok = ok && ssm_monitor_reset(mon.get()) == SSM_OK;
        trapped = g_trapped;
        EXPECT_TRUE(ok);
    }
    EXPECT_EQ(0, trapped);
}
