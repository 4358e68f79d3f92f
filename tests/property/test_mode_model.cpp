// Model-based test tying spec/model/mode.pml to the C++: a line-by-line
// transcription of the Promela step (PromelaModel below, same names) and the
// real kernel monitor are driven side by side with the same inputs (data
// mode, hysteresis mode, fault, stale, time step, reset); their modes must
// agree after every step. One Promela tick is 50 ms; HOLD = 2 ticks.
// Verifies: REQ-KER-011, REQ-KER-012, REQ-KER-022, REQ-KER-023, INV-08, INV-09, INV-10
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cstring>
#include <limits>
#include <memory>

#include "ssm/ssm.h"

namespace {

constexpr int kHold = 2;  // HOLD in mode.pml
constexpr int64_t kTick = 50'000'000;

// Transcription of mode.pml (monitor(), mode_transition(), the reset branch).
struct PromelaModel {
    int mode = SSM_MODE_STOP, pending = 0, pending_mode = SSM_MODE_STOP, held = 0, latched_faults = 0;
    bool manual_restart;
    explicit PromelaModel(bool manual) : manual_restart(manual) {}
    void step(int raw, int relaxed, bool fault, bool stale, int dt) {
        if (fault || stale) { raw = SSM_MODE_STOP; relaxed = SSM_MODE_STOP; }
        if (manual_restart && (fault || stale)) latched_faults = 1;
        const bool fault_active = fault || stale || latched_faults;
        if (fault_active) { mode = SSM_MODE_STOP; pending = 0; return; }
        if (raw < mode) { mode = raw; pending = 0; return; }
        if (relaxed <= mode) { pending = 0; return; }
        if (pending == 0) { pending = 1; held = 0; pending_mode = relaxed; }
        else { pending_mode = std::min(pending_mode, relaxed); held = std::min(held + dt, kHold); }
        if (held >= kHold) { mode = pending_mode; pending = 0; }
    }
    void reset() { latched_faults = 0; mode = SSM_MODE_STOP; pending = 0; pending_mode = SSM_MODE_STOP; held = 0; }
};

// The real kernel with one human type and one robot keypoint: S_d = 0.3 m,
// S_d_red = 0.6 m, hysteresis 0.05 m, so a distance chooses (raw, relaxed).
struct Kernel {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    int64_t now = 1'000'000'000;
    explicit Kernel(bool manual) {
        ssm_config c;
        ssm_config_init(&c);
        c.n_human = 1; c.n_robot = 1; c.s_p_m = 0.3; c.s_p_red_m = 0.6;
        c.hysteresis_m = 0.05; c.hold_s = double(kHold) * 0.05; c.min_confidence = 0.0;
        c.max_human_age_s = 0.5; c.max_robot_age_s = 0.5;
        c.restart = manual ? SSM_RESTART_MANUAL : SSM_RESTART_AUTOMATIC;
        RC_ASSERT(ssm_monitor_init(mon.get(), &c, nullptr) == SSM_OK);
    }
    uint32_t step(double d, bool fault, bool stale, int dt) {
        now += dt * kTick;
        ssm_human_input h;
        std::memset(&h, 0, sizeof h);
        h.struct_size = sizeof h;
        h.capture_ns = stale ? now - 600'000'000 : now;
        h.n_persons = 1;
        h.persons[0].kp[0] = {{d, 0, 0}, fault ? std::numeric_limits<double>::quiet_NaN() : 1.0, 1, 0};
        ssm_robot_input r;
        std::memset(&r, 0, sizeof r);
        r.struct_size = sizeof r;
        r.capture_ns = now;
        r.n_keypoints = 1;
        ssm_decision out;
        out.struct_size = sizeof out;
        RC_ASSERT(ssm_monitor_step(mon.get(), &h, &r, now, &out) == SSM_OK);
        return out.mode;
    }
};

// (distance, raw, relaxed) with S_d 0.3, S_d_red 0.6, hysteresis 0.05.
struct Level { double d; int raw, relaxed; };
const Level kLevels[] = {{0.2, SSM_MODE_STOP, SSM_MODE_STOP},       {0.32, SSM_MODE_REDUCED, SSM_MODE_STOP},
                         {0.45, SSM_MODE_REDUCED, SSM_MODE_REDUCED}, {0.62, SSM_MODE_NORMAL, SSM_MODE_REDUCED},
                         {0.9, SSM_MODE_NORMAL, SSM_MODE_NORMAL}};

}  // namespace

RC_GTEST_PROP(ModeModel, PromelaTranscriptionAgreesWithTheKernel, ()) {
    const bool manual = *rc::gen::arbitrary<bool>();
    PromelaModel model(manual);
    Kernel kernel(manual);
    const int n = *rc::gen::inRange(1, 80);
    bool stale_prev = false;
    for (int k = 0; k < n; ++k) {
        if (*rc::gen::inRange(0, 25) == 0) {
            model.reset();
            RC_ASSERT(ssm_monitor_reset(kernel.mon.get()) == SSM_OK);
            continue;
        }
        const Level lv = kLevels[*rc::gen::inRange(0, 5)];
        const bool fault = *rc::gen::inRange(0, 12) == 0;
        // A stale capture time 0.6 s back must not go backwards against the
        // previous step's capture (that would be a TIME fault, also a fault).
        const bool stale = !stale_prev && *rc::gen::inRange(0, 12) == 0;
        const int dt = *rc::gen::inRange(0, 2);
        model.step(lv.raw, lv.relaxed, fault, stale, dt);
        const uint32_t got = kernel.step(lv.d, fault, stale, dt);
        RC_ASSERT(int(got) == model.mode);
        stale_prev = stale;
    }
}
