// libFuzzer target: the safety channel's receiving check (spec/channel.md).
// The input is a script: send a valid message, deliver it damaged (a bit, a
// byte, a length, a field changed and resealed or not), replay, reorder,
// deliver raw bytes, let time pass, step. Invariants:
// - an accepted message re-encodes, from the payload the kernel decoded and
//   the header's ids, times and sequence number, to exactly its own bytes;
//   and its sequence number is one more than the previously accepted one;
// - a refused message changes no accepted payload, and its fault is pending
//   at the next take;
// - a monitor step with a fault pending on either receiver is STOP with
//   SSM_FAULT_CHANNEL, and so is a robot-side decision;
// - every receive returns SSM_OK with a named fault.
// Verifies: REQ-CHN-002, REQ-CHN-003, REQ-CHN-005, REQ-CHN-006, REQ-CHN-007, REQ-CHN-008
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "byte_reader.hpp"
#include "ssm/ssm.h"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {

constexpr int64_t kMs = 1000000;
constexpr uint32_t kTypes = 18;

uint64_t get64(const uint8_t* p) {
    uint64_t v = 0;
    for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
    return v;
}

struct Stream {
    ssm_channel_tx tx;
    ssm_channel_rx rx;
    uint32_t kind;
    std::vector<uint8_t> last_sent;
};

void init_stream(Stream& s, uint32_t kind, uint32_t src, uint32_t dst, uint32_t items, int64_t hold) {
    ssm_channel_config c;
    ssm_channel_config_init(&c);
    c.kind = kind;
    c.source_id = src;
    c.dest_id = dst;
    c.n_items = items;
    c.max_delay_ns = 40 * kMs;
    c.timeout_ns = 100 * kMs;
    c.hold_ns = hold;
    FUZZ_CHECK(ssm_channel_tx_init(&s.tx, &c, nullptr) == SSM_OK);
    FUZZ_CHECK(ssm_channel_rx_init(&s.rx, &c, 0, nullptr) == SSM_OK);
    s.kind = kind;
}

// A valid message of the stream's kind with fuzzer-chosen content.
std::vector<uint8_t> make(Stream& s, ssm_fuzz::ByteReader& in, int64_t now) {
    std::vector<uint8_t> b(SSM_MSG_MAX_BYTES);
    size_t n = 0;
    const int64_t capture = now - static_cast<int64_t>(in.below(60)) * kMs;
    const int64_t send = now - static_cast<int64_t>(in.below(60)) * kMs;
    ssm_status st = SSM_OK;
    if (s.kind == SSM_MSG_HUMAN) {
        static ssm_human_input h;
        ssm_human_input_init(&h);
        h.n_persons = in.below(SSM_MAX_PERSONS + 1);
        h.capture_ns = capture;
        for (uint32_t p = 0; p < h.n_persons; ++p) {
            h.persons[p].id = in.below(4);
            for (uint32_t i = 0; i < kTypes; ++i) {
                ssm_human_keypoint& k = h.persons[p].kp[i];
                k.p = ssm_vec3{in.value(-5, 5), in.sane(-5, 5), in.sane(-1, 2)};
                k.confidence = in.sane(0, 1);
                k.valid = in.below(3) == 0 ? 0u : 1u;
            }
        }
        st = ssm_channel_send_human(&s.tx, &h, send, b.data(), b.size(), &n);
    } else if (s.kind == SSM_MSG_JOINTS) {
        ssm_joint_input j;
        ssm_joint_input_init(&j);
        j.n_joints = 1;
        j.capture_ns = capture;
        j.q[0] = in.value(-2, 2);
        st = ssm_channel_send_joints(&s.tx, &j, send, b.data(), b.size(), &n);
    } else {
        ssm_decision d;
        ssm_decision_init(&d);
        d.mode = in.below(3);
        d.speed_fraction = in.value(0, 1);
        d.faults = in.u8();
        st = ssm_channel_send_decision(&s.tx, &d, capture, send, b.data(), b.size(), &n);
    }
    FUZZ_CHECK(st == SSM_OK);
    b.resize(n);
    return b;
}

// What the sender would have encoded for the payload the receiver accepted.
std::vector<uint8_t> reencode(const Stream& s, const std::vector<uint8_t>& m) {
    const ssm_channel_config c = s.rx.cfg;
    ssm_channel_tx tx;
    FUZZ_CHECK(ssm_channel_tx_init(&tx, &c, nullptr) == SSM_OK);
    tx.next_seq = get64(m.data() + 16);
    const int64_t capture = static_cast<int64_t>(get64(m.data() + 24));
    const int64_t send = static_cast<int64_t>(get64(m.data() + 32));
    std::vector<uint8_t> b(SSM_MSG_MAX_BYTES);
    size_t n = 0;
    ssm_status st = SSM_OK;
    if (s.kind == SSM_MSG_HUMAN) {
        st = ssm_channel_send_human(&tx, &s.rx.last.human, send, b.data(), b.size(), &n);
    } else if (s.kind == SSM_MSG_JOINTS) {
        st = ssm_channel_send_joints(&tx, &s.rx.last.joints, send, b.data(), b.size(), &n);
    } else {
        st = ssm_channel_send_decision(&tx, &s.rx.last.decision, capture, send, b.data(), b.size(), &n);
    }
    FUZZ_CHECK(st == SSM_OK);
    b.resize(n);
    return b;
}

void reseal(std::vector<uint8_t>& m) {
    if (m.size() < 4) return;
    const uint32_t c = ssm_crc32c(m.data(), m.size() - 4);
    for (int k = 0; k < 4; ++k) m[m.size() - 4 + k] = static_cast<uint8_t>(c >> (8 * k));
}

void damage(std::vector<uint8_t>& m, ssm_fuzz::ByteReader& in) {
    switch (in.below(5)) {
        case 0: m[in.below(static_cast<uint32_t>(m.size()))] ^= static_cast<uint8_t>(1u << in.below(8)); break;
        case 1: m[in.below(static_cast<uint32_t>(m.size()))] = in.u8(); reseal(m); break;
        case 2: m.resize(in.below(static_cast<uint32_t>(m.size()) + 1)); if (in.u8() & 1u) reseal(m); break;
        case 3: m[in.below(52)] = in.u8(); reseal(m); break;  // a header field, resealed
        default: m.insert(m.end() - 4, in.below(16), in.u8()); reseal(m); break;
    }
}

// Delivers one datagram and checks the receive invariants; returns the fault.
uint32_t deliver(Stream& s, const std::vector<uint8_t>& m, int64_t now) {
    static ssm_channel_rx before;
    before = s.rx;
    uint32_t f = 99;
    FUZZ_CHECK(ssm_channel_receive(&s.rx, m.data(), m.size(), now, &f) == SSM_OK);
    FUZZ_CHECK(f < SSM_CHAN_FAULT_COUNT);
    if (f == SSM_CHAN_OK) {
        FUZZ_CHECK(reencode(s, m) == m);
        FUZZ_CHECK(before.have_seq == 0u || get64(m.data() + 16) == before.last_seq + 1u);
    } else {
        FUZZ_CHECK(std::memcmp(&before.last, &s.rx.last, sizeof before.last) == 0);
        FUZZ_CHECK((s.rx.pending & (1u << f)) != 0u);
    }
    return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ssm_fuzz::ByteReader in(data, size);
    static ssm_monitor mon;
    static Stream human, joints, decision;
    ssm_config cfg;
    ssm_config_init(&cfg);
    cfg.n_human = kTypes;
    cfg.n_robot = 1;
    cfg.s_p_m = 0.1;
    cfg.s_p_red_m = 0.3;
    cfg.max_human_age_s = cfg.max_robot_age_s = 0.2;
    cfg.restart = in.u8() & 1u ? SSM_RESTART_MANUAL : SSM_RESTART_AUTOMATIC;
    FUZZ_CHECK(ssm_monitor_init(&mon, &cfg, nullptr) == SSM_OK);
    ssm_chain ch;
    ssm_chain_init(&ch);
    ch.n_joints = 1;
    ch.n_keypoints = 1;
    ch.base_rot[0] = ch.base_rot[4] = ch.base_rot[8] = 1.0;
    ch.joints[0] = ssm_joint{SSM_NO_INDEX, SSM_JOINT_REVOLUTE, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}, {0, 0, 1}, -2.0, 2.0};
    ch.keypoints[0].joint = 0;
    ch.keypoints[0].offset_m[0] = 0.2;
    FUZZ_CHECK(ssm_monitor_set_chain(&mon, &ch, nullptr) == SSM_OK);
    init_stream(human, SSM_MSG_HUMAN, 1, 2, kTypes, 0);
    init_stream(joints, SSM_MSG_JOINTS, 3, 2, 1, 0);
    init_stream(decision, SSM_MSG_DECISION, 2, 3, 0, 20 * kMs);
    Stream* streams[3] = {&human, &joints, &decision};
    int64_t now = 0;
    for (int op = 0; op < 64 && !in.empty(); ++op) {
        Stream& s = *streams[in.below(3)];
        switch (in.below(7)) {
            case 0: s.last_sent = make(s, in, now); deliver(s, s.last_sent, now); break;
            case 1: { std::vector<uint8_t> m = make(s, in, now); s.last_sent = m; damage(m, in); deliver(s, m, now); break; }
            case 2: if (!s.last_sent.empty()) deliver(s, s.last_sent, now); break;  // replay
            case 3: { std::vector<uint8_t> m(in.below(80)); for (uint8_t& b : m) b = in.u8(); if (in.u8() & 1u) reseal(m); deliver(s, m, now); break; }
            case 4: now += static_cast<int64_t>(in.below(80)) * kMs; break;
            case 5: {
                const uint32_t hp = human.rx.pending, jp = joints.rx.pending;
                ssm_decision d;
                ssm_decision_init(&d);
                uint32_t hf = 0, rf = 0;
                FUZZ_CHECK(ssm_monitor_step_channel(&mon, &human.rx, &joints.rx, now, &d, &hf, &rf) == SSM_OK);
                FUZZ_CHECK((hf & hp) == hp && (rf & jp) == jp);  // nothing pending is lost
                if ((hf | rf) != 0u) FUZZ_CHECK(d.mode == SSM_MODE_STOP && (d.faults & SSM_FAULT_CHANNEL) != 0u);
                FUZZ_CHECK(human.rx.pending == 0u && joints.rx.pending == 0u);
                break;
            }
            default: {
                const uint32_t dp = decision.rx.pending;
                ssm_decision d;
                ssm_decision_init(&d);
                uint32_t f = 0;
                FUZZ_CHECK(ssm_channel_decision(&decision.rx, now, &d, &f) == SSM_OK);
                FUZZ_CHECK((f & dp) == dp);
                if (f != 0u) FUZZ_CHECK(d.mode == SSM_MODE_STOP && d.speed_fraction == 0.0);
                break;
            }
        }
    }
    return 0;
}
