// The safety channel's transport (adapters/channel, spec/channel.md): the
// addresses it accepts and refuses, one message per datagram over UDP on
// 127.0.0.1 and a Unix datagram socket, an over-long datagram handed to the
// kernel one byte past the largest message (WRONG_LENGTH), a missing peer a
// lost message rather than an error, and a Unix path that is not a socket
// never replaced; several sockets read in a given precedence, and addresses
// compared as endpoints.
// Verifies: REQ-CHN-009
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "../support/channel_cell.hpp"
#include "ssm/channel/socket.hpp"
#include "ssm/ssm.h"

namespace {

using namespace ssm::channel;
namespace fs = std::filesystem;

std::string temp_dir() {
    char tmpl[] = "/tmp/ssm_socket_XXXXXX";
    return mkdtemp(tmpl);
}

TEST(ChannelSocket, AddressesAreLoopbackUdpOrUnixPathsElseRefusedByName) {
    const Address u = parse_address("udp:127.0.0.1:47001");
    EXPECT_EQ(Address::kUdp, u.kind);
    EXPECT_EQ(47001, u.port);
    EXPECT_EQ(0x7F000001u, u.ipv4);
    EXPECT_EQ(Address::kUnix, parse_address("unix:/tmp/x.sock").kind);
    EXPECT_EQ(0x7F000102u, parse_address("udp:127.0.1.2:1").ipv4);
    const char* bad[] = {"udp:10.0.0.1:47001",
                         "udp:0.0.0.0:1",
                         "udp:127.0.0.1:0",
                         "udp:127.0.0.1:65536",
                         "udp:127.0.0.1:",
                         "udp:127.0.0.1:4x",
                         "udp:localhost:5",
                         "udp:127.0.0.1",
                         "unix:",
                         "tcp:127.0.0.1:5",
                         ""};
    for (const char* b : bad) {
        try {
            parse_address(b);
            ADD_FAILURE() << b << " was accepted";
        } catch (const ChannelError& e) {
            EXPECT_NE(std::string::npos, std::string(e.what()).find(b)) << e.what();
        }
    }
    EXPECT_THROW(parse_address("unix:" + std::string(108, 'a')), ChannelError);
    try {
        parse_address("udp:192.168.1.5:9");
    } catch (const ChannelError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("loopback")) << e.what();
    }
}

void round_trip(const Address& a) {
    Socket rx = Socket::bind(a), tx = Socket::sender(a);
    std::vector<uint8_t> buf;
    EXPECT_FALSE(rx.receive(buf, 0).has_value());  // nothing yet: a bounded wait
    const std::vector<uint8_t> m1(100, 7), m2(SSM_MSG_MAX_BYTES, 9);
    ASSERT_TRUE(tx.send_to(a, m1.data(), m1.size()));
    ASSERT_TRUE(tx.send_to(a, m2.data(), m2.size()));
    auto n = rx.receive(buf, 1000);
    ASSERT_TRUE(n.has_value());
    EXPECT_EQ(m1.size(), *n);  // one message per datagram, in order
    n = rx.receive(buf, 1000);
    ASSERT_TRUE(n.has_value());
    EXPECT_EQ(m2.size(), *n);
    EXPECT_EQ(0, std::memcmp(buf.data(), m2.data(), m2.size()));
    // One longer than any message: cut one byte past the largest, and the
    // kernel names it.
    const std::vector<uint8_t> big(SSM_MSG_MAX_BYTES + 500, 1);
    ASSERT_TRUE(tx.send_to(a, big.data(), big.size()));
    n = rx.receive(buf, 1000);
    ASSERT_TRUE(n.has_value());
    EXPECT_EQ(kMaxDatagram, *n);
    EXPECT_EQ(size_t(SSM_MSG_MAX_BYTES) + 1, kMaxDatagram);
    const ssm_channel_config c = ssm_test::human_cfg();
    static ssm_channel_rx krx;
    ASSERT_EQ(SSM_OK, ssm_channel_rx_init(&krx, &c, 0, nullptr));
    uint32_t f = 0;
    ASSERT_EQ(SSM_OK, ssm_channel_receive(&krx, buf.data(), *n, 0, &f));
    EXPECT_EQ(uint32_t(SSM_CHAN_WRONG_LENGTH), f);
}

TEST(ChannelSocket, UdpOnLoopbackCarriesOneMessagePerDatagram) {
    // A port of this process's own choosing: bind 0 is not an address here,
    // so try a few until one is free.
    for (int port = 47300 + int(getpid() % 500); port < 47900; ++port) {
        try {
            round_trip(parse_address("udp:127.0.0.1:" + std::to_string(port)));
            return;
        } catch (const ChannelError& e) {
            if (std::string(e.what()).find("cannot bind") == std::string::npos)
                throw;
        }
    }
    FAIL() << "no free UDP port on 127.0.0.1";
}

TEST(ChannelSocket, UnixDatagramSocketsAndTheirPath) {
    const std::string d = temp_dir();
    const Address a = parse_address("unix:" + d + "/m.sock");
    round_trip(a);
    EXPECT_FALSE(fs::exists(d + "/m.sock"));  // removed on close
    // A stale socket file of an earlier run is replaced; any other file never.
    { Socket s = Socket::bind(a); }
    {
        Socket keep = Socket::bind(a);
        Socket again = Socket::bind(a);  // the same path bound again: the stale one replaced
    }
    std::ofstream(d + "/file.sock") << "data";
    try {
        Socket::bind(parse_address("unix:" + d + "/file.sock"));
        ADD_FAILURE() << "a regular file was replaced";
    } catch (const ChannelError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("not a socket")) << e.what();
    }
    EXPECT_TRUE(fs::exists(d + "/file.sock"));
    // A peer that is not there: a lost message, not an error.
    Socket tx = Socket::sender(a);
    const uint8_t m[4] = {1, 2, 3, 4};
    EXPECT_FALSE(tx.send_to(parse_address("unix:" + d + "/nobody.sock"), m, 4));
    fs::remove_all(d);
}

// Several sockets: the first ready in the order given is read first (the
// online monitor puts the joint messages' socket first), and each socket's
// datagrams stay in order; a wait on all of them is bounded.
TEST(ChannelSocket, ReceiveFirstTakesTheEarlierReadySocketFirst) {
    const std::string d = temp_dir();
    const Address fa = parse_address("unix:" + d + "/frames.sock"), ja = parse_address("unix:" + d + "/joints.sock");
    Socket frames = Socket::bind(fa), joints = Socket::bind(ja), tx = Socket::sender(fa);
    Socket* const order[] = {&joints, &frames};
    std::vector<uint8_t> buf;
    EXPECT_FALSE(Socket::receive_first(order, 2, buf, 0).has_value());
    const std::vector<uint8_t> f1(10, 1), f2(20, 2), j1(30, 3), j2(40, 4);
    ASSERT_TRUE(tx.send_to(fa, f1.data(), f1.size()));
    ASSERT_TRUE(tx.send_to(fa, f2.data(), f2.size()));
    ASSERT_TRUE(tx.send_to(ja, j1.data(), j1.size()));
    ASSERT_TRUE(tx.send_to(ja, j2.data(), j2.size()));
    std::vector<std::pair<size_t, size_t>> got;  // (socket, length)
    while (const auto r = Socket::receive_first(order, 2, buf, 100))
        got.emplace_back(r->socket, r->length);
    const std::vector<std::pair<size_t, size_t>> want = {{0, 30}, {0, 40}, {1, 10}, {1, 20}};
    EXPECT_EQ(want, got);
    fs::remove_all(d);
}

// The same endpoint in another spelling is the same address: a second bind
// there would replace the first's socket file.
TEST(ChannelSocket, SameAddressComparesEndpointsNotSpellings) {
    const std::string d = temp_dir();
    EXPECT_TRUE(same_address(parse_address("unix:" + d + "/m.sock"), parse_address("unix:" + d + "/./m.sock")));
    EXPECT_TRUE(same_address(parse_address("unix:" + d + "/m.sock"), parse_address("unix:" + d + "/x/../m.sock")));
    EXPECT_FALSE(same_address(parse_address("unix:" + d + "/m.sock"), parse_address("unix:" + d + "/n.sock")));
    EXPECT_TRUE(same_address(parse_address("udp:127.0.0.1:5000"), parse_address("udp:127.0.0.1:5000")));
    EXPECT_FALSE(same_address(parse_address("udp:127.0.0.1:5000"), parse_address("udp:127.0.0.1:5001")));
    EXPECT_FALSE(same_address(parse_address("udp:127.0.0.1:5000"), parse_address("udp:127.0.0.2:5000")));
    EXPECT_FALSE(same_address(parse_address("udp:127.0.0.1:5000"), parse_address("unix:5000")));
    fs::remove_all(d);
}

}  // namespace
