// A cell for the safety channel's tests (tests/unit/test_channel.cpp,
// tests/property/test_channel_model.cpp): the paper's configuration with a
// one-joint arm (three keypoints on a link turning about z at the origin),
// the three streams' endpoints, and inputs with a person far from the arm.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "paper_config.hpp"
#include "ssm/ssm.h"

namespace ssm_test {

constexpr int64_t kMs = 1000000;
constexpr uint32_t kPerception = 10, kMonitor = 20, kRobot = 30;

inline ssm_channel_config endpoint(uint32_t kind, uint32_t src, uint32_t dst, uint32_t n_items,
                                   int64_t max_delay_ns = 50 * kMs, int64_t timeout_ns = 100 * kMs) {
    ssm_channel_config c;
    ssm_channel_config_init(&c);
    c.kind = kind;
    c.source_id = src;
    c.dest_id = dst;
    c.n_items = n_items;
    c.max_delay_ns = max_delay_ns;
    c.timeout_ns = timeout_ns;
    return c;
}
inline ssm_channel_config human_cfg() { return endpoint(SSM_MSG_HUMAN, kPerception, kMonitor, kCocoCount); }
inline ssm_channel_config joints_cfg() { return endpoint(SSM_MSG_JOINTS, kRobot, kMonitor, 1); }

inline ssm_human_input person_at(double x, int64_t capture_ns) {
    ssm_human_input h;
    ssm_human_input_init(&h);
    h.n_persons = 1;
    h.capture_ns = capture_ns;
    h.persons[0].id = 7;
    for (unsigned i = 0; i < kCocoCount; ++i) {
        h.persons[0].kp[i].p = ssm_vec3{x + 0.01 * i, 0.5, 0.1 * i};
        h.persons[0].kp[i].confidence = 0.9;
        h.persons[0].kp[i].valid = 1;
    }
    return h;
}
inline ssm_joint_input joints_at(double q, int64_t capture_ns) {
    ssm_joint_input j;
    ssm_joint_input_init(&j);
    j.n_joints = 1;
    j.capture_ns = capture_ns;
    j.q[0] = q;
    return j;
}

// The paper's cell 'A' with the one-joint arm; false when the kernel refuses it.
inline bool init_one_joint_cell(ssm_monitor& mon, uint32_t restart, double hold_s) {
    ssm_config cfg = paper_config('A');
    cfg.restart = restart;
    cfg.hold_s = hold_s;
    if (ssm_monitor_init(&mon, &cfg, nullptr) != SSM_OK) return false;
    ssm_chain ch;
    ssm_chain_init(&ch);
    ch.n_joints = 1;
    ch.n_keypoints = 3;
    for (int k = 0; k < 9; k += 4) ch.base_rot[k] = ch.joints[0].origin_rot[k] = 1.0;
    ch.joints[0].parent = SSM_NO_INDEX;
    ch.joints[0].type = SSM_JOINT_REVOLUTE;
    ch.joints[0].axis[2] = 1.0;
    ch.joints[0].lower = -2.0;
    ch.joints[0].upper = 2.0;
    for (unsigned k = 0; k < 3; ++k) {
        ch.keypoints[k].joint = 0;
        ch.keypoints[k].offset_m[0] = 0.1 * k;
    }
    return ssm_monitor_set_chain(&mon, &ch, nullptr) == SSM_OK;
}

// The senders' buffers start dirty: a byte the encoder leaves unwritten shows
// (a reserved field is then nonzero, a value wrong).
constexpr uint8_t kDirt = 0xA5;
inline std::vector<uint8_t> encode_human(ssm_channel_tx& tx, const ssm_human_input& h, int64_t send_ns) {
    std::vector<uint8_t> b(SSM_MSG_MAX_BYTES, kDirt);
    size_t n = 0;
    EXPECT_EQ(SSM_OK, ssm_channel_send_human(&tx, &h, send_ns, b.data(), b.size(), &n));
    b.resize(n);
    return b;
}
inline std::vector<uint8_t> encode_joints(ssm_channel_tx& tx, const ssm_joint_input& j, int64_t send_ns) {
    std::vector<uint8_t> b(SSM_MSG_MAX_BYTES, kDirt);
    size_t n = 0;
    EXPECT_EQ(SSM_OK, ssm_channel_send_joints(&tx, &j, send_ns, b.data(), b.size(), &n));
    b.resize(n);
    return b;
}
inline void put32(std::vector<uint8_t>& m, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) m[at + k] = static_cast<uint8_t>(v >> (8 * k));
}
// Re-seal a message after an edit, so that only the edited field is wrong.
inline void reseal(std::vector<uint8_t>& m) { put32(m, m.size() - 4, ssm_crc32c(m.data(), m.size() - 4)); }

}  // namespace ssm_test
