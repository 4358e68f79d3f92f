// Model-based test tying spec/model/channel.pml to the C++: a line-by-line
// transcription of the Promela round (ChannelModel below, same names) and the
// kernel's channel are driven side by side by the same network actions. The
// kernel gets real messages: encoded by ssm_channel_send_human, a bit flipped
// for "corrupt", the source id changed and resealed for "misrouted", and
// checked by ssm_channel_receive; its monitor steps with
// ssm_monitor_step_channel (the joint values arrive intact every round). The
// receive result must be the model's for every delivery, and the mode after
// every round. One Promela tick is 50 ms; MAXDELAY 1, TIMEOUT 2, HOLD 2 ticks.
// Verifies: REQ-CHN-005, REQ-CHN-006, REQ-CHN-007
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cstring>
#include <deque>
#include <vector>

#include "../support/channel_cell.hpp"
#include "ssm/ssm.h"

namespace {

using namespace ssm_test;

constexpr int kMaxDelay = 1, kTimeout = 2, kHold = 2;
constexpr int64_t kTick = 50 * kMs;
enum Act { kSend, kDeliver, kReorder, kLose, kCorrupt, kMisroute, kReplay, kTickAct, kActs };

// Transcription of channel.pml: receive() and monitor(), the same names.
struct ChannelModel {
    int now = 0;
    bool have_seq = false, have_valid = false, pending = false, holding = false;
    int last_seq = 0, last_send = 0, last_valid_ns = 0, clear_since = 0;
    int mode = 0;  // STOP 0, RUN 1
    int receive(int m_seq, int m_send, bool m_corrupt, bool m_wrong) {
        int result = SSM_CHAN_OK;
        if (m_corrupt) result = SSM_CHAN_CORRUPT;
        else if (m_wrong) result = SSM_CHAN_WRONG_SOURCE;
        else if (have_seq && m_seq == last_seq) result = SSM_CHAN_REPEATED;
        else if (have_seq && (m_seq < last_seq || m_send < last_send)) result = SSM_CHAN_REORDERED;
        else {
            result = (have_seq && m_seq != last_seq + 1) ? SSM_CHAN_LOST : SSM_CHAN_OK;
            have_seq = true; last_seq = m_seq; last_send = m_send;
            if (result == SSM_CHAN_OK && (m_send > now || now - m_send > kMaxDelay)) result = SSM_CHAN_STALE;
        }
        if (result == SSM_CHAN_OK) { have_valid = true; last_valid_ns = now; }
        else pending = true;
        return result;
    }
    void monitor() {
        const bool timed_out = now < last_valid_ns || now - last_valid_ns > kTimeout;
        if (pending || timed_out || !have_valid) { mode = 0; holding = false; }
        else if (mode == 0) {
            if (!holding) { holding = true; clear_since = now; }
            if (now - clear_since >= kHold) { mode = 1; holding = false; }
        }
        pending = false;
    }
};

struct InFlight {
    std::vector<uint8_t> bytes;
    int seq, send;
    bool corrupt, wrong;
};

// The kernel side of one run: a HUMAN stream through the network, a JOINTS
// stream delivered intact, the monitor.
struct Kernel {
    ssm_monitor mon;
    ssm_channel_tx htx, jtx;
    ssm_channel_rx hrx, jrx;
    void init() {
        RC_ASSERT(init_one_joint_cell(mon, SSM_RESTART_AUTOMATIC, kHold * kTick * 1e-9));
        const ssm_channel_config hc = endpoint(SSM_MSG_HUMAN, kPerception, kMonitor, kCocoCount, kMaxDelay * kTick,
                                               kTimeout * kTick);
        const ssm_channel_config jc = endpoint(SSM_MSG_JOINTS, kRobot, kMonitor, 1, kTick, kTimeout * kTick);
        RC_ASSERT(ssm_channel_tx_init(&htx, &hc, nullptr) == SSM_OK);
        RC_ASSERT(ssm_channel_tx_init(&jtx, &jc, nullptr) == SSM_OK);
        RC_ASSERT(ssm_channel_rx_init(&hrx, &hc, 0, nullptr) == SSM_OK);
        RC_ASSERT(ssm_channel_rx_init(&jrx, &jc, 0, nullptr) == SSM_OK);
    }
    uint32_t deliver(const InFlight& m, int64_t now, uint32_t flip_bit) {
        std::vector<uint8_t> b = m.bytes;
        if (m.wrong) {
            b[8] = static_cast<uint8_t>(kRobot);  // another sender's id, resealed
            reseal(b);
        }
        if (m.corrupt) b[flip_bit % b.size()] ^= static_cast<uint8_t>(1u << (flip_bit % 8));
        uint32_t f = 99;
        RC_ASSERT(ssm_channel_receive(&hrx, b.data(), b.size(), now, &f) == SSM_OK);
        return f;
    }
    uint32_t step(int64_t now) {
        const auto j = encode_joints(jtx, joints_at(0.3, now), now);
        uint32_t f = 99;
        RC_ASSERT(ssm_channel_receive(&jrx, j.data(), j.size(), now, &f) == SSM_OK);
        RC_ASSERT(f == static_cast<uint32_t>(SSM_CHAN_OK));
        ssm_decision d;
        ssm_decision_init(&d);
        RC_ASSERT(ssm_monitor_step_channel(&mon, &hrx, &jrx, now, &d, nullptr, nullptr) == SSM_OK);
        return d.mode;
    }
};

RC_GTEST_PROP(ChannelModel, KernelAgreesWithTheModelOnEveryDeliveryAndStep, ()) {
    const auto acts = *rc::gen::container<std::vector<int>>(*rc::gen::inRange<size_t>(1, 80), rc::gen::inRange(0, int(kActs)));
    const auto flips = *rc::gen::container<std::vector<uint32_t>>(acts.size(), rc::gen::arbitrary<uint32_t>());
    auto k = std::make_unique<Kernel>();
    k->init();
    ChannelModel model;
    std::deque<InFlight> q;
    bool have_d = false;
    InFlight last_d{};
    int sent = 0;
    for (size_t r = 0; r < acts.size(); ++r) {
        const int64_t now = model.now * kTick;
        bool delivered = false;
        InFlight m{};
        switch (acts[r]) {
            case kSend:
                if (q.size() < 2) {
                    ++sent;
                    q.push_back({encode_human(k->htx, person_at(3.0, now), now), sent, model.now, false, false});
                }
                break;
            case kDeliver:
            case kReorder: {
                const size_t at = acts[r] == kReorder && q.size() > 1 ? 1 : 0;
                if (q.size() > at) {
                    m = q[at];
                    q.erase(q.begin() + static_cast<long>(at));
                    delivered = true;
                }
                break;
            }
            case kLose:
                if (!q.empty()) q.pop_front();
                break;
            case kCorrupt:
                if (!q.empty()) q.front().corrupt = true;
                break;
            case kMisroute:
                if (!q.empty()) q.front().wrong = true;
                break;
            case kReplay:
                if (have_d) { m = last_d; delivered = true; }
                break;
            default:
                model.now += 1;
                break;
        }
        const int64_t t = model.now * kTick;
        if (delivered) {
            const int expect = model.receive(m.seq, m.send, m.corrupt, m.wrong);
            RC_ASSERT(k->deliver(m, t, flips[r]) == static_cast<uint32_t>(expect));
            if (!m.corrupt && !m.wrong) { have_d = true; last_d = m; }
        }
        model.monitor();
        const uint32_t mode = k->step(t);
        RC_ASSERT(mode == (model.mode == 1 ? uint32_t(SSM_MODE_NORMAL) : uint32_t(SSM_MODE_STOP)));
    }
}

}  // namespace
