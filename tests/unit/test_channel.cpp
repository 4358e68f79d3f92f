// The safety channel (spec/channel.md): message format, CRC-32C, and the
// receiving check inside the kernel, one named fault per way a message can go
// wrong; the monitor and robot sides giving STOP on any of them.
// Verifies: REQ-CHN-001, REQ-CHN-002, REQ-CHN-003, REQ-CHN-004, REQ-CHN-005, REQ-CHN-006,
// REQ-CHN-007, REQ-CHN-008
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "../support/channel_cell.hpp"
#include "ssm/ssm.h"

namespace {

using namespace ssm_test;

ssm_channel_config decision_cfg() {
    ssm_channel_config c = endpoint(SSM_MSG_DECISION, kMonitor, kRobot, 0);
    c.hold_ns = 30 * kMs;
    return c;
}
std::vector<uint8_t> send_human(ssm_channel_tx& tx, const ssm_human_input& h, int64_t send_ns) {
    return encode_human(tx, h, send_ns);
}
std::vector<uint8_t> send_joints(ssm_channel_tx& tx, const ssm_joint_input& j, int64_t send_ns) {
    return encode_joints(tx, j, send_ns);
}
std::vector<uint8_t> send_decision(ssm_channel_tx& tx, const ssm_decision& d, int64_t capture_ns, int64_t send_ns) {
    std::vector<uint8_t> b(SSM_MSG_MAX_BYTES, ssm_test::kDirt);
    size_t n = 0;
    EXPECT_EQ(SSM_OK, ssm_channel_send_decision(&tx, &d, capture_ns, send_ns, b.data(), b.size(), &n));
    b.resize(n);
    return b;
}
uint32_t receive(ssm_channel_rx& rx, const std::vector<uint8_t>& m, int64_t now) {
    uint32_t f = 99;
    EXPECT_EQ(SSM_OK, ssm_channel_receive(&rx, m.data(), m.size(), now, &f));
    return f;
}
struct Fixture : ::testing::Test {
    ssm_channel_tx tx;
    ssm_channel_rx rx;
    void SetUp() override {
        const ssm_channel_config c = human_cfg();
        ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&tx, &c, nullptr));
        ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    }
};

TEST(Crc32c, TheTableIsTheCastagnoliPolynomialAndTheCheckValueHolds) {
    const char* check = "123456789";
    EXPECT_EQ(0xE3069283u, ssm_crc32c(reinterpret_cast<const uint8_t*>(check), 9));
    EXPECT_EQ(0u, ssm_crc32c(nullptr, 0));
    std::vector<uint8_t> big(SSM_MSG_MAX_BYTES + 1, 0xAB);
    EXPECT_EQ(0u, ssm_crc32c(big.data(), big.size()));
    // Bit-by-bit reference over one byte of each value: every table entry.
    for (unsigned v = 0; v < 256; ++v) {
        uint32_t c = 0xFFFFFFFFu ^ v;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
        const uint8_t byte = static_cast<uint8_t>(v);
        ASSERT_EQ(c ^ 0xFFFFFFFFu, ssm_crc32c(&byte, 1)) << v;
    }
}

TEST(ChannelConfig, EachBadFieldIsNamed) {
    struct Case { const char* what; void (*mutate)(ssm_channel_config&); ssm_field field; ssm_reason reason; double value; };
    const Case cases[] = {
        {"kind 0", [](ssm_channel_config& c) { c.kind = 0; }, SSM_FIELD_CHANNEL_KIND, SSM_REASON_BAD_ENUM, 0},
        {"kind 4", [](ssm_channel_config& c) { c.kind = 4; }, SSM_FIELD_CHANNEL_KIND, SSM_REASON_BAD_ENUM, 4},
        {"source 0", [](ssm_channel_config& c) { c.source_id = 0; }, SSM_FIELD_CHANNEL_SOURCE, SSM_REASON_NOT_POSITIVE, 0},
        {"dest 0", [](ssm_channel_config& c) { c.dest_id = 0; }, SSM_FIELD_CHANNEL_DESTINATION, SSM_REASON_NOT_POSITIVE, 0},
        {"dest = source", [](ssm_channel_config& c) { c.dest_id = c.source_id; }, SSM_FIELD_CHANNEL_DESTINATION, SSM_REASON_DUPLICATE, 10},
        {"no types", [](ssm_channel_config& c) { c.n_items = 0; }, SSM_FIELD_CHANNEL_N_ITEMS, SSM_REASON_ZERO_COUNT, 0},
        {"33 types", [](ssm_channel_config& c) { c.n_items = 33; }, SSM_FIELD_CHANNEL_N_ITEMS, SSM_REASON_OVER_CAPACITY, 33},
        {"17 joints", [](ssm_channel_config& c) { c.kind = SSM_MSG_JOINTS; c.n_items = 17; }, SSM_FIELD_CHANNEL_N_ITEMS, SSM_REASON_OVER_CAPACITY, 17},
        {"decision items", [](ssm_channel_config& c) { c.kind = SSM_MSG_DECISION; }, SSM_FIELD_CHANNEL_N_ITEMS, SSM_REASON_NOT_ZERO, 18},
        {"reserved", [](ssm_channel_config& c) { c.reserved = 1; }, SSM_FIELD_CHANNEL_STRUCT_SIZE, SSM_REASON_NOT_ZERO, 1},
        {"delay 0", [](ssm_channel_config& c) { c.max_delay_ns = 0; }, SSM_FIELD_CHANNEL_MAX_DELAY, SSM_REASON_NOT_POSITIVE, 0},
        {"delay 10 s + 1", [](ssm_channel_config& c) { c.max_delay_ns = 10000000001; }, SSM_FIELD_CHANNEL_MAX_DELAY, SSM_REASON_TOO_LARGE, 10000000001.0},
        {"timeout -1", [](ssm_channel_config& c) { c.timeout_ns = -1; }, SSM_FIELD_CHANNEL_TIMEOUT, SSM_REASON_NOT_POSITIVE, -1},
        {"timeout 11 s", [](ssm_channel_config& c) { c.timeout_ns = 11000000000; }, SSM_FIELD_CHANNEL_TIMEOUT, SSM_REASON_TOO_LARGE, 11e9},
        {"hold on frames", [](ssm_channel_config& c) { c.hold_ns = 1; }, SSM_FIELD_CHANNEL_HOLD, SSM_REASON_NOT_ZERO, 1},
        {"hold -1", [](ssm_channel_config& c) { c.kind = SSM_MSG_DECISION; c.n_items = 0; c.hold_ns = -1; }, SSM_FIELD_CHANNEL_HOLD, SSM_REASON_NEGATIVE, -1},
        {"hold 61 s", [](ssm_channel_config& c) { c.kind = SSM_MSG_DECISION; c.n_items = 0; c.hold_ns = 61000000000; }, SSM_FIELD_CHANNEL_HOLD, SSM_REASON_TOO_LARGE, 61e9},
    };
    for (const Case& k : cases) {
        ssm_channel_config c = human_cfg();
        k.mutate(c);
        ssm_config_error e;
        ssm_config_error_init(&e);
        ssm_channel_rx rx;
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_channel_rx_init(&rx, &c, 0, &e)) << k.what;
        EXPECT_EQ(static_cast<uint32_t>(k.field), e.field) << k.what;
        EXPECT_EQ(static_cast<uint32_t>(k.reason), e.reason) << k.what;
        EXPECT_EQ(k.value, e.value) << k.what;  // the offending value itself
        EXPECT_STRNE("?", ssm_field_name(e.field)) << k.what;
        ssm_channel_tx tx;
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_channel_tx_init(&tx, &c, nullptr)) << k.what;
        // Left uninitialised: every use is refused.
        uint32_t f = 0;
        EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_channel_take_faults(&rx, 0, &f)) << k.what;
    }
    // The limits themselves are accepted, and ssm_field_max names them.
    ssm_channel_config c = decision_cfg();
    c.max_delay_ns = c.timeout_ns = 10000000000;
    c.hold_ns = 60000000000;
    ssm_channel_rx rx;
    EXPECT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    c.max_delay_ns = c.timeout_ns = 1;  // and the smallest ones: 1 ns, and no hold
    c.hold_ns = 0;
    EXPECT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    EXPECT_EQ(10e9, ssm_field_max(SSM_FIELD_CHANNEL_MAX_DELAY));
    EXPECT_EQ(10e9, ssm_field_max(SSM_FIELD_CHANNEL_TIMEOUT));
    EXPECT_EQ(60e9, ssm_field_max(SSM_FIELD_CHANNEL_HOLD));
    ssm_channel_config j = joints_cfg();
    j.n_items = SSM_MAX_JOINTS;
    EXPECT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &j, 0, nullptr));
}

TEST(ChannelConfig, ApiMisuseIsRefused) {
    ssm_channel_config c = human_cfg();
    ssm_channel_rx rx;
    ssm_channel_tx tx;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_rx_init(nullptr, &c, 0, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_tx_init(nullptr, &c, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_rx_init(&rx, nullptr, 0, nullptr));
    ssm_config_error e;
    ssm_config_error_init(&e);
    e.struct_size = 3;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_rx_init(&rx, &c, 0, &e));
    ssm_config_error_init(&e);
    c.struct_size = 4;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_tx_init(&tx, &c, &e));
    EXPECT_EQ(static_cast<uint32_t>(SSM_FIELD_CHANNEL_STRUCT_SIZE), e.field);
    ssm_channel_config_init(nullptr);  // ignored
    EXPECT_STREQ("WRONG_KIND", ssm_status_name(SSM_ERR_WRONG_KIND));
    EXPECT_STREQ("BAD_INPUT", ssm_status_name(SSM_ERR_BAD_INPUT));
    EXPECT_STREQ("CHANNEL", ssm_fault_name(SSM_FAULT_CHANNEL));
    EXPECT_STREQ("HUMAN", ssm_msg_kind_name(SSM_MSG_HUMAN));
    EXPECT_STREQ("DECISION", ssm_msg_kind_name(SSM_MSG_DECISION));
    EXPECT_STREQ("?", ssm_msg_kind_name(0));
    EXPECT_STREQ("?", ssm_msg_kind_name(SSM_MSG_KIND_COUNT));
    for (uint32_t f = 0; f < SSM_CHAN_FAULT_COUNT; ++f) EXPECT_STRNE("?", ssm_chan_fault_name(f));
    EXPECT_STREQ("TIMEOUT", ssm_chan_fault_name(SSM_CHAN_TIMEOUT));
    EXPECT_STREQ("?", ssm_chan_fault_name(SSM_CHAN_FAULT_COUNT));
}

TEST_F(Fixture, AFrameArrivesBitForBitWithItsHeader) {
    ssm_human_input h = person_at(1.0, 5 * kMs);
    h.n_persons = 2;
    h.persons[1] = h.persons[0];
    h.persons[1].id = 9;
    h.persons[1].kp[3].valid = 0;
    h.persons[1].kp[4].confidence = 0.05;
    const std::vector<uint8_t> m = send_human(tx, h, 6 * kMs);
    ASSERT_EQ(SSM_MSG_HEADER_BYTES + 8u + 2u * (8u + 18u * 40u) + 4u, m.size());
    // The header, field by field (spec/channel.md).
    EXPECT_EQ(0x53, m[0]);
    EXPECT_EQ(0x43, m[3]);
    EXPECT_EQ(SSM_MSG_HUMAN, m[6]);
    EXPECT_EQ(kPerception, m[8]);
    EXPECT_EQ(kMonitor, m[12]);
    EXPECT_EQ(1, m[16]);  // the first sequence number
    EXPECT_EQ(m.size() - 52u, static_cast<size_t>(m[40] | (m[41] << 8)));
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m, 10 * kMs));
    const ssm_human_input& got = rx.last.human;
    EXPECT_EQ(h.capture_ns, got.capture_ns);
    ASSERT_EQ(2u, got.n_persons);
    EXPECT_EQ(9u, got.persons[1].id);
    for (unsigned s = 0; s < 2; ++s)
        for (unsigned i = 0; i < ssm_test::kCocoCount; ++i) {
            EXPECT_EQ(0, std::memcmp(&h.persons[s].kp[i].p, &got.persons[s].kp[i].p, sizeof(ssm_vec3)));
            EXPECT_EQ(h.persons[s].kp[i].confidence, got.persons[s].kp[i].confidence);
            EXPECT_EQ(h.persons[s].kp[i].valid, got.persons[s].kp[i].valid);
        }
    EXPECT_EQ(0u, got.persons[1].kp[ssm_test::kCocoCount].valid);  // types beyond n_items stay zero
    EXPECT_EQ(1u, rx.count[SSM_CHAN_OK]);
    EXPECT_EQ(2u, tx.next_seq);
}

TEST_F(Fixture, AnEmptyFrameArrives) {  // nobody in view is a frame too
    ssm_human_input h = person_at(1.0, 5 * kMs);
    h.n_persons = 0;
    const std::vector<uint8_t> m = send_human(tx, h, 6 * kMs);
    ASSERT_EQ(SSM_MSG_HEADER_BYTES + 8u + 4u, m.size());
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m, 10 * kMs));
    EXPECT_EQ(0u, rx.last.human.n_persons);
    EXPECT_EQ(h.capture_ns, rx.last.human.capture_ns);
}

TEST_F(Fixture, EveryWayAMessageCanGoWrongHasItsNamedFault) {
    const ssm_human_input h = person_at(1.0, 0);
    const std::vector<uint8_t> good = send_human(tx, h, 1 * kMs);
    struct Case { const char* what; void (*edit)(std::vector<uint8_t>&); uint32_t fault; };
    const Case cases[] = {
        {"bit flip in a keypoint", [](std::vector<uint8_t>& m) { m[100] ^= 0x04; }, SSM_CHAN_CORRUPT},
        {"bit flip in the CRC", [](std::vector<uint8_t>& m) { m.back() ^= 0x80; }, SSM_CHAN_CORRUPT},
        {"truncated", [](std::vector<uint8_t>& m) { m.resize(m.size() - 1); }, SSM_CHAN_CORRUPT},
        {"truncated, resealed", [](std::vector<uint8_t>& m) { m.resize(m.size() - 1); reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"shorter than a header", [](std::vector<uint8_t>& m) { m.resize(51); }, SSM_CHAN_WRONG_LENGTH},
        {"longer than the largest", [](std::vector<uint8_t>& m) { m.resize(SSM_MSG_MAX_BYTES + 1); reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"magic", [](std::vector<uint8_t>& m) { m[0] = 'X'; reseal(m); }, SSM_CHAN_CORRUPT},
        {"version", [](std::vector<uint8_t>& m) { m[4] = 2; reseal(m); }, SSM_CHAN_CORRUPT},
        {"header reserved", [](std::vector<uint8_t>& m) { m[44] = 1; reseal(m); }, SSM_CHAN_CORRUPT},
        {"payload length field", [](std::vector<uint8_t>& m) { m[40] ^= 8; reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"kind", [](std::vector<uint8_t>& m) { m[6] = SSM_MSG_JOINTS; reseal(m); }, SSM_CHAN_WRONG_KIND},
        {"source", [](std::vector<uint8_t>& m) { m[8] = kRobot; reseal(m); }, SSM_CHAN_WRONG_SOURCE},
        {"destination", [](std::vector<uint8_t>& m) { m[12] = kRobot; reseal(m); }, SSM_CHAN_WRONG_DESTINATION},
        {"type count", [](std::vector<uint8_t>& m) { m[52] = 17; reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"person count", [](std::vector<uint8_t>& m) { m[48] = 2; reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"9 persons", [](std::vector<uint8_t>& m) { m[48] = 9; reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"persons counted in an empty frame", [](std::vector<uint8_t>& m) { m.resize(SSM_MSG_HEADER_BYTES + 8 + 4); m[40] = 8; m[41] = 0; m[48] = 5; reseal(m); }, SSM_CHAN_WRONG_LENGTH},
        {"person reserved", [](std::vector<uint8_t>& m) { m[60] = 1; reseal(m); }, SSM_CHAN_CORRUPT},
        {"keypoint reserved", [](std::vector<uint8_t>& m) { m[64 + 36] = 1; reseal(m); }, SSM_CHAN_CORRUPT},
        {"captured after sent", [](std::vector<uint8_t>& m) { m[24 + 3] = 0x10; reseal(m); }, SSM_CHAN_STALE},
    };
    for (const Case& k : cases) {
        std::vector<uint8_t> m = good;
        k.edit(m);
        ssm_channel_rx r;
        const ssm_channel_config c = human_cfg();
        ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&r, &c, 0, nullptr));
        EXPECT_EQ(k.fault, receive(r, m, 2 * kMs)) << k.what;
        EXPECT_EQ(0u, r.have_valid) << k.what;
        uint32_t f = 0;
        ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&r, 2 * kMs, &f));
        EXPECT_EQ(1u << k.fault, f) << k.what;
        EXPECT_EQ(1u, r.count[k.fault]) << k.what;
        // The unedited message is still accepted after a refusal that did
        // not read its header as genuine.
        if (k.fault != SSM_CHAN_STALE) {
            EXPECT_EQ(SSM_CHAN_OK, receive(r, good, 2 * kMs)) << k.what;
        }
    }
}

TEST(ChannelCrc, EverySingleBitFlipOfALargestMessageIsRefused) {
    ssm_channel_config c = human_cfg();
    c.n_items = SSM_MAX_HUMAN_TYPES;
    ssm_channel_tx tx;
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&tx, &c, nullptr));
    ssm_human_input h = person_at(1.0, 0);
    h.n_persons = SSM_MAX_PERSONS;
    for (unsigned p = 1; p < SSM_MAX_PERSONS; ++p) h.persons[p] = h.persons[0];
    std::vector<uint8_t> m = send_human(tx, h, kMs);
    ASSERT_EQ(SSM_MSG_MAX_BYTES, m.size());
    const uint32_t crc = ssm_crc32c(m.data(), m.size() - 4);
    size_t passed = 0;
    for (size_t bit = 0; bit < 8 * (m.size() - 4); ++bit) {
        m[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
        passed += ssm_crc32c(m.data(), m.size() - 4) == crc ? 1u : 0u;
        m[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    }
    EXPECT_EQ(0u, passed);
    // And the receiver refuses a flip in the CRC field itself as well.
    ssm_channel_rx rx;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    for (size_t bit = 0; bit < 32; ++bit) {
        m[m.size() - 4 + bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
        EXPECT_EQ(SSM_CHAN_CORRUPT, receive(rx, m, 2 * kMs));
        m[m.size() - 4 + bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    }
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m, 2 * kMs));
}

TEST_F(Fixture, SequenceAndTimeFaults) {
    const auto m1 = send_human(tx, person_at(1.0, 0), 1 * kMs);
    const auto m2 = send_human(tx, person_at(1.1, 2 * kMs), 3 * kMs);
    const auto m3 = send_human(tx, person_at(1.2, 4 * kMs), 5 * kMs);
    const auto m4 = send_human(tx, person_at(1.3, 6 * kMs), 7 * kMs);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m1, 2 * kMs));
    EXPECT_EQ(SSM_CHAN_REPEATED, receive(rx, m1, 3 * kMs));
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m2, 4 * kMs));
    EXPECT_EQ(SSM_CHAN_REORDERED, receive(rx, m1, 4 * kMs));
    EXPECT_EQ(SSM_CHAN_LOST, receive(rx, m4, 8 * kMs));  // m3 never came
    EXPECT_EQ(SSM_CHAN_REORDERED, receive(rx, m3, 8 * kMs));  // m3 late, after m4
    // The payload of a refused message is never used: the last accepted is m2's.
    EXPECT_DOUBLE_EQ(1.1, rx.last.human.persons[0].kp[0].p.x_m);
    EXPECT_EQ(2 * kMs, rx.last.human.capture_ns);
    // A newer number sent earlier than the last accepted is reordered too.
    auto m5 = send_human(tx, person_at(1.4, 0), 6 * kMs);
    EXPECT_EQ(SSM_CHAN_REORDERED, receive(rx, m5, 9 * kMs));
    // In order but late, or sent in the future: stale.
    const auto m6 = send_human(tx, person_at(1.5, 10 * kMs), 10 * kMs);
    EXPECT_EQ(SSM_CHAN_LOST, receive(rx, m6, 11 * kMs));  // m5 was refused before it moved the sequence
    const auto m7 = send_human(tx, person_at(1.6, 12 * kMs), 12 * kMs);
    EXPECT_EQ(SSM_CHAN_STALE, receive(rx, m7, 12 * kMs + 50 * kMs + 1));
    const auto m8 = send_human(tx, person_at(1.7, 70 * kMs), 70 * kMs);
    EXPECT_EQ(SSM_CHAN_STALE, receive(rx, m8, 69 * kMs));
    const auto m9 = send_human(tx, person_at(1.8, 80 * kMs), 80 * kMs);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m9, 80 * kMs + 50 * kMs));  // exactly max_delay: accepted
    uint32_t f = 0;
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 130 * kMs, &f));
    EXPECT_EQ((1u << SSM_CHAN_REPEATED) | (1u << SSM_CHAN_REORDERED) | (1u << SSM_CHAN_LOST) |
                  (1u << SSM_CHAN_STALE),
              f);
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 130 * kMs, &f));
    EXPECT_EQ(0u, f);  // taken
}

TEST_F(Fixture, SilenceTimesOutAndKeepsTimingOutUntilAMessageComes) {
    uint32_t f = 0;
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 100 * kMs, &f));
    EXPECT_EQ(0u, f);  // exactly the timeout since init
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 100 * kMs + 1, &f));
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 200 * kMs, &f));
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
    EXPECT_EQ(2u, rx.count[SSM_CHAN_TIMEOUT]);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_human(tx, person_at(1.0, 200 * kMs), 200 * kMs), 201 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 250 * kMs, &f));
    EXPECT_EQ(0u, f);
    ASSERT_EQ(SSM_OK, ssm_channel_take_faults(&rx, 200 * kMs, &f));  // the clock went back
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
}

TEST(ChannelSend, ABufferOfExactlyTheMessagesSizeIsEnough) {
    // Heap buffers of exactly the message's size: the sanitizers see a byte
    // written past the end.
    const ssm_channel_config hc = human_cfg(), jc = joints_cfg(), dc = decision_cfg();
    ssm_channel_tx ht, jt, dt;
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&ht, &hc, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&jt, &jc, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&dt, &dc, nullptr));
    const ssm_human_input h = person_at(1.0, 0);
    const ssm_joint_input j = joints_at(0.1, 0);
    ssm_decision d;
    ssm_decision_init(&d);
    size_t n = 0;
    std::vector<uint8_t> hb(52 + 8 + 8 + 18 * 40, kDirt), jb(52 + 16, kDirt), db(52 + 72, kDirt);
    EXPECT_EQ(SSM_OK, ssm_channel_send_human(&ht, &h, 0, hb.data(), hb.size(), &n));
    EXPECT_EQ(hb.size(), n);
    EXPECT_EQ(SSM_OK, ssm_channel_send_joints(&jt, &j, 0, jb.data(), jb.size(), &n));
    EXPECT_EQ(jb.size(), n);
    EXPECT_EQ(SSM_OK, ssm_channel_send_decision(&dt, &d, 0, 0, db.data(), db.size(), &n));
    EXPECT_EQ(db.size(), n);
    // And each is received.
    ssm_channel_rx hr, jr, dr;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&hr, &hc, 0, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&jr, &jc, 0, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&dr, &dc, 0, nullptr));
    EXPECT_EQ(SSM_CHAN_OK, receive(hr, hb, 1));
    EXPECT_EQ(SSM_CHAN_OK, receive(jr, jb, 1));
    EXPECT_EQ(SSM_CHAN_OK, receive(dr, db, 1));
    // A receiver that is no receiver yields a fault, never none (fail safe).
    ssm_channel_rx bad = hr;
    bad.struct_size = 0;
    uint32_t f = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_take_faults(&bad, 1, &f));
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
    bad = hr;
    bad.magic = 0;
    f = 0;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_channel_take_faults(&bad, 1, &f));
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
}

TEST_F(Fixture, SendAndReceiveMisuseIsRefused) {
    ssm_human_input h = person_at(1.0, 0);
    uint8_t buf[SSM_MSG_MAX_BYTES];
    size_t n = 0;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_send_human(nullptr, &h, 0, buf, sizeof buf, &n));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_send_human(&tx, nullptr, 0, buf, sizeof buf, &n));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_send_human(&tx, &h, 0, nullptr, sizeof buf, &n));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_send_human(&tx, &h, 0, buf, sizeof buf, nullptr));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_channel_send_human(&tx, &h, 0, buf, 52 + 8 + 8 + 18 * 40 - 1, &n));
    h.n_persons = 9;
    EXPECT_EQ(SSM_ERR_BAD_INPUT, ssm_channel_send_human(&tx, &h, 0, buf, sizeof buf, &n));
    h.struct_size = 1;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_send_human(&tx, &h, 0, buf, sizeof buf, &n));
    EXPECT_EQ(1u, tx.next_seq);  // nothing was sent
    ssm_joint_input j = joints_at(0.1, 0);
    ssm_decision d;
    ssm_decision_init(&d);
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_channel_send_joints(&tx, &j, 0, buf, sizeof buf, &n));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_channel_send_decision(&tx, &d, 0, 0, buf, sizeof buf, &n));
    ssm_channel_tx jt, dt;
    const ssm_channel_config jc = joints_cfg(), dc = decision_cfg();
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&jt, &jc, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&dt, &dc, nullptr));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_channel_send_joints(&jt, &j, 0, buf, 52 + 15, &n));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_channel_send_decision(&dt, &d, 0, 0, buf, 52 + 71, &n));
    j.n_joints = 2;
    EXPECT_EQ(SSM_ERR_BAD_INPUT, ssm_channel_send_joints(&jt, &j, 0, buf, sizeof buf, &n));
    j.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_send_joints(&jt, &j, 0, buf, sizeof buf, &n));
    d.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_send_decision(&dt, &d, 0, 0, buf, sizeof buf, &n));
    ssm_channel_tx bad = tx;
    bad.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_send_human(&bad, &h, 0, buf, sizeof buf, &n));
    bad = tx;
    bad.magic = 0;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_channel_send_human(&bad, &h, 0, buf, sizeof buf, &n));

    uint32_t f = 0;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_receive(nullptr, buf, 60, 0, &f));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_receive(&rx, buf, 60, 0, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_receive(&rx, nullptr, 60, 0, &f));
    EXPECT_EQ(SSM_OK, ssm_channel_receive(&rx, nullptr, 0, 0, &f));  // an empty datagram
    EXPECT_EQ(static_cast<uint32_t>(SSM_CHAN_WRONG_LENGTH), f);
    ssm_channel_rx br = rx;
    br.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_receive(&br, buf, 60, 0, &f));
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_take_faults(&br, 0, &f));
    br = rx;
    br.magic = 0;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_channel_receive(&br, buf, 60, 0, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_CHAN_CORRUPT), f);
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_take_faults(nullptr, 0, &f));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_take_faults(&rx, 0, nullptr));
}

TEST(ChannelJoints, JointValuesArriveAndTheirFaultsAreNamed) {
    ssm_channel_tx tx;
    ssm_channel_rx rx;
    ssm_channel_config c = joints_cfg();
    c.n_items = 3;
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&tx, &c, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    ssm_joint_input j = joints_at(0.25, 1 * kMs);
    j.n_joints = 3;
    j.q[1] = -1.5;
    j.q[2] = 1e-300;
    auto m = send_joints(tx, j, 2 * kMs);
    ASSERT_EQ(52u + 8u + 24u, m.size());
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, m, 3 * kMs));
    EXPECT_EQ(3u, rx.last.joints.n_joints);
    EXPECT_EQ(1 * kMs, rx.last.joints.capture_ns);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(j.q[k], rx.last.joints.q[k]);
    auto wrong_count = send_joints(tx, j, 4 * kMs);
    wrong_count[48] = 2;
    reseal(wrong_count);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(rx, wrong_count, 5 * kMs));
    auto reserved = send_joints(tx, j, 4 * kMs);
    reserved[52] = 1;
    reseal(reserved);
    EXPECT_EQ(SSM_CHAN_CORRUPT, receive(rx, reserved, 5 * kMs));
    auto cut = send_joints(tx, j, 4 * kMs);
    cut.resize(cut.size() - 8);
    put32(cut, 40, static_cast<uint32_t>(cut.size() - 52));
    reseal(cut);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(rx, cut, 5 * kMs));
    std::vector<uint8_t> tiny(52 + 4, 0);  // a payload too short for its counts
    std::memcpy(tiny.data(), m.data(), 48);
    put32(tiny, 40, 4);
    reseal(tiny);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(rx, tiny, 5 * kMs));
    // A human receiver refuses a too-short payload the same way.
    ssm_channel_config hc = human_cfg();
    ssm_channel_rx hr;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&hr, &hc, 0, nullptr));
    tiny[6] = SSM_MSG_HUMAN;
    tiny[8] = kPerception;
    tiny[12] = kMonitor;
    reseal(tiny);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(hr, tiny, 5 * kMs));
}

// The paper's cell with a one-joint arm: three keypoints on a link turning
// about z at the origin.
struct StepFixture : ::testing::Test {
    ssm_monitor mon;
    ssm_channel_tx htx, jtx;
    ssm_channel_rx hrx, jrx;
    void init(uint32_t restart) {
        ASSERT_TRUE(init_one_joint_cell(mon, restart, 0.05));
        const ssm_channel_config hc = human_cfg(), jc = joints_cfg();
        ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&htx, &hc, nullptr));
        ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&jtx, &jc, nullptr));
        ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&hrx, &hc, 0, nullptr));
        ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&jrx, &jc, 0, nullptr));
    }
    // Both messages of one instant, sent 1 ms after capture, received 1 ms later.
    void feed(int64_t t, double x = 3.0) {
        EXPECT_EQ(SSM_CHAN_OK, receive(hrx, send_human(htx, person_at(x, t), t + kMs), t + 2 * kMs));
        EXPECT_EQ(SSM_CHAN_OK, receive(jrx, send_joints(jtx, joints_at(0.3, t), t + kMs), t + 2 * kMs));
    }
    ssm_decision step(int64_t now, uint32_t* hf = nullptr, uint32_t* rf = nullptr) {
        ssm_decision d;
        ssm_decision_init(&d);
        EXPECT_EQ(SSM_OK, ssm_monitor_step_channel(&mon, &hrx, &jrx, now, &d, hf, rf));
        return d;
    }
};

TEST_F(StepFixture, NothingReceivedYetIsStopAndValidMessagesRun) {
    init(SSM_RESTART_AUTOMATIC);
    ssm_decision d = step(1 * kMs);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
    EXPECT_NE(0u, d.faults & SSM_FAULT_CHANNEL);  // with JOINT: no joint values yet
    int64_t t = 10 * kMs;
    for (int k = 0; k < 10; ++k, t += 10 * kMs) {
        feed(t);
        uint32_t hf = 9, rf = 9;
        d = step(t + 3 * kMs, &hf, &rf);
        EXPECT_EQ(0u, hf);
        EXPECT_EQ(0u, rf);
    }
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), d.mode);
    EXPECT_EQ(0u, d.faults);
    // Against a direct joint step on the same inputs: the same decision.
    ssm_monitor twin = mon;
    feed(t);
    ssm_decision a = step(t + 3 * kMs), b;
    ssm_decision_init(&b);
    const ssm_human_input h = person_at(3.0, t);
    const ssm_joint_input j = joints_at(0.3, t);
    ASSERT_EQ(SSM_OK, ssm_monitor_step_joints(&twin, &h, &j, t + 3 * kMs, &b));
    EXPECT_EQ(0, std::memcmp(&a, &b, sizeof a));
}

TEST_F(StepFixture, FramesWithoutAnyRobotStateAreStop) {
    init(SSM_RESTART_AUTOMATIC);
    for (int64_t t = 10 * kMs; t < 90 * kMs; t += 10 * kMs) {
        EXPECT_EQ(SSM_CHAN_OK, receive(hrx, send_human(htx, person_at(3.0, t), t + kMs), t + 2 * kMs));
        uint32_t hf = 9, rf = 9;
        const ssm_decision d = step(t + 3 * kMs, &hf, &rf);
        EXPECT_EQ(0u, hf | rf);  // no fault is pending, the robot is not timed out yet,
        EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);  // but no joint value came
        EXPECT_NE(0u, d.faults & SSM_FAULT_CHANNEL);
    }
}

TEST_F(StepFixture, AChannelFaultStopsAndTheCellsResumeRulesApply) {
    init(SSM_RESTART_AUTOMATIC);
    int64_t t = 10 * kMs;
    for (int k = 0; k < 10; ++k, t += 10 * kMs) {
        feed(t);
        step(t + 3 * kMs);
    }
    ASSERT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), step(t).mode);
    // One corrupt frame: STOP at the next step, named in the human faults.
    std::vector<uint8_t> m = send_human(htx, person_at(3.0, t), t + kMs);
    m[70] ^= 1;
    EXPECT_EQ(SSM_CHAN_CORRUPT, receive(hrx, m, t + 2 * kMs));
    uint32_t hf = 0, rf = 0;
    ssm_decision d = step(t + 3 * kMs, &hf, &rf);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(SSM_FAULT_CHANNEL, d.faults);
    EXPECT_EQ(1u << SSM_CHAN_CORRUPT, hf);
    EXPECT_EQ(0u, rf);
    // Automatic restart: the next steps are clear, and NORMAL returns only
    // after the hold time (0.05 s) of clear steps.
    // The next frame's number skips the corrupt one's: LOST, STOP again.
    t += 10 * kMs;
    EXPECT_EQ(SSM_CHAN_LOST, receive(hrx, send_human(htx, person_at(3.0, t), t + kMs), t + 2 * kMs));
    EXPECT_EQ(SSM_CHAN_OK, receive(jrx, send_joints(jtx, joints_at(0.3, t), t + kMs), t + 2 * kMs));
    d = step(t + 3 * kMs, &hf, &rf);
    EXPECT_EQ(1u << SSM_CHAN_LOST, hf);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
    // Automatic restart: the following steps are clear, and NORMAL returns
    // only after the hold time (0.05 s) of clear steps.
    const int64_t last_fault = t + 3 * kMs;
    int64_t resumed = -1;
    t += 10 * kMs;
    for (int k = 0; k < 10; ++k, t += 10 * kMs) {
        feed(t);
        d = step(t + 3 * kMs, &hf, &rf);
        EXPECT_EQ(0u, hf | rf);
        if (d.mode == SSM_MODE_NORMAL && resumed < 0) resumed = t + 3 * kMs;
    }
    ASSERT_GT(resumed, 0);
    EXPECT_GE(resumed - last_fault, 50 * kMs);
    EXPECT_LE(resumed - last_fault, 70 * kMs);
    // The robot goes silent: TIMEOUT in the robot faults once 100 ms pass.
    feed(t);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), step(t + 3 * kMs).mode);
    EXPECT_EQ(SSM_CHAN_OK, receive(hrx, send_human(htx, person_at(3.0, t + 50 * kMs), t + 51 * kMs), t + 52 * kMs));
    d = step(t + 103 * kMs, &hf, &rf);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, rf);
    EXPECT_EQ(0u, hf);
}

TEST_F(StepFixture, ManualRestartLatchesAChannelFaultUntilReset) {
    init(SSM_RESTART_MANUAL);
    int64_t t = 10 * kMs;
    feed(t);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(jrx, std::vector<uint8_t>(), t + 2 * kMs));  // an empty datagram
    ssm_decision d = step(t + 3 * kMs);
    EXPECT_EQ(SSM_FAULT_CHANNEL, d.faults);
    for (int k = 0; k < 10; ++k) {
        t += 10 * kMs;
        feed(t);
        d = step(t + 3 * kMs);
        EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
        EXPECT_NE(0u, d.flags & SSM_FLAG_LATCHED);
    }
    ASSERT_EQ(SSM_OK, ssm_monitor_reset(&mon));
    for (int k = 0; k < 10; ++k) {
        t += 10 * kMs;
        feed(t);
        d = step(t + 3 * kMs);
    }
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), d.mode);
}

TEST_F(StepFixture, StepMisuseIsRefusedWithStop) {
    init(SSM_RESTART_AUTOMATIC);
    ssm_decision d;
    ssm_decision_init(&d);
    d.mode = SSM_MODE_NORMAL;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_channel(nullptr, &hrx, &jrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_channel(&mon, nullptr, &jrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_channel(&mon, &hrx, nullptr, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_channel(&mon, &hrx, &jrx, 0, nullptr, nullptr, nullptr));
    ssm_channel_rx bad = hrx;
    bad.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_channel(&mon, &bad, &jrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_channel(&mon, &hrx, &bad, 0, &d, nullptr, nullptr));
    ssm_monitor bm = mon;
    bm.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_channel(&bm, &hrx, &jrx, 0, &d, nullptr, nullptr));
    d.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_channel(&mon, &hrx, &jrx, 0, &d, nullptr, nullptr));
    ssm_decision_init(&d);
    bad = hrx;
    bad.magic = 0;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_step_channel(&mon, &bad, &jrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_step_channel(&mon, &hrx, &bad, 0, &d, nullptr, nullptr));
    bm = mon;
    bm.magic = 0;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_step_channel(&bm, &hrx, &jrx, 0, &d, nullptr, nullptr));
    bm = mon;
    bm.has_chain = 0;
    EXPECT_EQ(SSM_ERR_NO_CHAIN, ssm_monitor_step_channel(&bm, &hrx, &jrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_monitor_step_channel(&mon, &jrx, &hrx, 0, &d, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_monitor_step_channel(&mon, &hrx, &hrx, 0, &d, nullptr, nullptr));
    ssm_channel_rx other;
    ssm_channel_config c = human_cfg();
    c.n_items = 17;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&other, &c, 0, nullptr));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_monitor_step_channel(&mon, &other, &jrx, 0, &d, nullptr, nullptr));
    c = joints_cfg();
    c.n_items = 2;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&other, &c, 0, nullptr));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_monitor_step_channel(&mon, &hrx, &other, 0, &d, nullptr, nullptr));
}

TEST(ChannelDecision, TheRobotAppliesOnlyFreshCheckedDecisionsAfterTheHold) {
    ssm_channel_tx tx;
    ssm_channel_rx rx;
    const ssm_channel_config c = decision_cfg();  // hold 30 ms, timeout 100 ms
    ASSERT_EQ(SSM_OK, ssm_channel_tx_init(&tx, &c, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    ssm_decision normal;
    ssm_decision_init(&normal);
    normal.mode = normal.raw_mode = SSM_MODE_NORMAL;
    normal.speed_fraction = 1.0;
    normal.has_pair = 1;
    normal.pair = ssm_pair_ref{3, 4, 2, 0};  // every field nonzero: each must be encoded
    normal.distance_m = 2.5;
    normal.threshold_m = 0.4;
    normal.margin_m = 2.1;
    normal.flags = SSM_FLAG_MISSING_BOUNDED;
    ssm_decision out;
    ssm_decision_init(&out);
    uint32_t f = 9;
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 1 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);  // nothing yet
    EXPECT_EQ(0.0, out.speed_fraction);
    EXPECT_EQ(SSM_FAULT_CHANNEL, out.faults);
    EXPECT_EQ(0u, out.flags);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_decision(tx, normal, 9 * kMs, 10 * kMs), 11 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 20 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);  // the hold runs from the start
    EXPECT_EQ(SSM_FLAG_HOLDING, out.flags);
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 31 * kMs, &out, &f));
    EXPECT_EQ(0, std::memcmp(&normal, &out, sizeof out));  // bit for bit
    EXPECT_EQ(0u, f);
    // A repeated decision: STOP, then the hold from that instant.
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_decision(tx, normal, 39 * kMs, 40 * kMs), 41 * kMs));
    const auto again = send_decision(tx, normal, 49 * kMs, 50 * kMs);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, again, 51 * kMs));
    EXPECT_EQ(SSM_CHAN_REPEATED, receive(rx, again, 52 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 53 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    EXPECT_EQ(1u << SSM_CHAN_REPEATED, f);
    EXPECT_EQ(0u, out.flags);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_decision(tx, normal, 59 * kMs, 60 * kMs), 61 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 82 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);  // 82 - 52 = 30 ms: still held
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 83 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), out.mode);
    // Silence: STOP once the timeout passes; the clock going back also stops.
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 162 * kMs, &out, &f));
    EXPECT_EQ(1u << SSM_CHAN_TIMEOUT, f);
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_decision(tx, normal, 199 * kMs, 200 * kMs), 201 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 240 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_NORMAL), out.mode);
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 150 * kMs, &out, &f));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 100 * kMs, &out, &f));  // before the last fault's time
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    // A fault stamped later than the instant asked about also holds STOP.
    EXPECT_EQ(SSM_CHAN_OK, receive(rx, send_decision(tx, normal, 209 * kMs, 210 * kMs), 211 * kMs));
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(rx, std::vector<uint8_t>(3), 260 * kMs));
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 255 * kMs, &out, &f));
    EXPECT_EQ(1u << SSM_CHAN_WRONG_LENGTH, f);
    ASSERT_EQ(SSM_OK, ssm_channel_decision(&rx, 259 * kMs, &out, nullptr));  // taken; 259 < 260
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    EXPECT_EQ(SSM_FLAG_HOLDING, out.flags);
    // A corrupt reserved field in the payload is refused.
    auto m = send_decision(tx, normal, 249 * kMs, 250 * kMs);
    m[48 + 20] = 1;
    reseal(m);
    EXPECT_EQ(SSM_CHAN_CORRUPT, receive(rx, m, 251 * kMs));
    m = send_decision(tx, normal, 249 * kMs, 250 * kMs);
    m[48 + 44] = 1;
    reseal(m);
    EXPECT_EQ(SSM_CHAN_CORRUPT, receive(rx, m, 251 * kMs));
    m = send_decision(tx, normal, 249 * kMs, 250 * kMs);
    m.resize(m.size() - 8);
    put32(m, 40, static_cast<uint32_t>(m.size() - 52));
    reseal(m);
    EXPECT_EQ(SSM_CHAN_WRONG_LENGTH, receive(rx, m, 251 * kMs));
}

TEST(ChannelDecision, MisuseIsRefusedWithStop) {
    ssm_channel_rx rx, hr;
    const ssm_channel_config c = decision_cfg(), h = human_cfg();
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&rx, &c, 0, nullptr));
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&hr, &h, 0, nullptr));
    ssm_decision out;
    ssm_decision_init(&out);
    out.mode = SSM_MODE_NORMAL;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_decision(nullptr, 0, &out, nullptr));
    EXPECT_EQ(static_cast<uint32_t>(SSM_MODE_STOP), out.mode);
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_channel_decision(&rx, 0, nullptr, nullptr));
    EXPECT_EQ(SSM_ERR_WRONG_KIND, ssm_channel_decision(&hr, 0, &out, nullptr));
    ssm_channel_rx bad = rx;
    bad.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_decision(&bad, 0, &out, nullptr));
    bad = rx;
    bad.magic = 1;
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_channel_decision(&bad, 0, &out, nullptr));
    out.struct_size = 0;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_channel_decision(&rx, 0, &out, nullptr));
}

}  // namespace
