// Allocation trap with a positive control (after Eigen's test/nomalloc.cpp):
// replace the global allocation functions, show the trap fires on a real
// allocation, then run the kernel's whole API and show it never trips.
// Verifies: REQ-KER-041, REQ-KER-052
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
    // A Nao-like 5-joint arm (built here: the robot adapters allocate).
    auto chain = std::make_unique<ssm_chain>();
    std::memset(chain.get(), 0, sizeof(ssm_chain));
    chain->struct_size = sizeof(ssm_chain);
    chain->base_rot[0] = chain->base_rot[4] = chain->base_rot[8] = 1.0;
    chain->n_joints = 5;
    for (unsigned k = 0; k < 5; ++k) {
        ssm_joint& j = chain->joints[k];
        j.parent = k == 0 ? SSM_NO_INDEX : k - 1;
        j.origin_rot[0] = j.origin_rot[4] = j.origin_rot[8] = 1.0;
        j.origin_xyz_m[0] = 0.05;
        j.axis[k % 3] = 1.0;
        j.lower = -2.0;
        j.upper = 2.0;
    }
    chain->n_keypoints = 3;
    for (unsigned k = 0; k < 3; ++k) chain->keypoints[k].joint = 2 + k;
    auto q = std::make_unique<ssm_joint_input>();
    std::memset(q.get(), 0, sizeof(ssm_joint_input));
    q->struct_size = sizeof(ssm_joint_input);
    q->n_joints = 5;
    q->capture_ns = 2000;
    ssm_vec3 kp[3];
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
        // The joint path: chain validation, FK and the joint step (REQ-KER-052).
        ok = ok && ssm_chain_validate(chain.get(), &e) == SSM_OK;
        ok = ok && ssm_chain_forward(chain.get(), q->q, 5, kp, 3) == SSM_OK;
        ok = ok && ssm_monitor_set_chain(mon.get(), chain.get(), &e) == SSM_OK;
        for (int k = 0; k < 100 && ok; ++k)
            ok = ssm_monitor_step_joints(mon.get(), h.get(), q.get(), 2000 + k, &d) == SSM_OK;
        trapped = g_trapped;
        EXPECT_TRUE(ok);
    }
    EXPECT_EQ(0, trapped);
}
