// The safety channel's transport (spec/channel.md, REQ-CHN-009): datagram
// sockets on the loopback interface (UDP, 127.0.0.0/8 only) or Unix datagram
// sockets, one message per datagram, every wait bounded by a timeout. Nothing
// here decides anything: the receiving check is the kernel's
// (ssm_channel_receive); a datagram too long for a message is handed on with
// one byte more than the largest message, so the kernel names it WRONG_LENGTH.
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ssm::channel {

// A bad address or a socket that cannot be opened, bound or written; the
// message names the address and the system's reason.
struct ChannelError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// "udp:127.0.0.1:PORT" (any 127.x.y.z, PORT 1..65535) or "unix:PATH"
// (absolute or relative, at most 107 bytes).
struct Address {
    enum Kind { kUdp, kUnix } kind = kUdp;
    uint32_t ipv4 = 0;  // host order
    uint16_t port = 0;
    std::string path;
    std::string text;  // as given
};
// Throws ChannelError naming the address and what is wrong with it.
Address parse_address(const std::string& text);
// The same endpoint: kind, host and port, or one path as the file system
// resolves it (symbolic links and . or .. of its existing part).
bool same_address(const Address& a, const Address& b);

// The largest datagram handed on: one byte more than the largest message.
constexpr size_t kMaxDatagram = 10364 + 1;

class Socket {
public:
    // A socket receiving at `local` (a Unix path is created and removed on
    // close; an existing file there is replaced only if it is a socket).
    static Socket bind(const Address& local);
    // A socket for sending only, of the address's kind.
    static Socket sender(const Address& remote);
    Socket(Socket&& o) noexcept;
    Socket& operator=(Socket&& o) noexcept;
    Socket(const Socket&) = delete;
    Socket& operator=(const Socket&) = delete;
    ~Socket();

    // Sends one datagram; false when the peer is not there (ECONNREFUSED,
    // ENOENT, a full Unix queue): the loss is the receiver's to detect.
    // Throws ChannelError for anything else.
    bool send_to(const Address& remote, const uint8_t* data, size_t n);
    // Waits at most timeout_ms (>= 0) for one datagram and returns its
    // length (at most kMaxDatagram: a longer one is cut there), or nothing
    // on timeout or when interrupted by a signal.
    std::optional<size_t> receive(std::vector<uint8_t>& buf, int timeout_ms);
    // The same over several sockets: waits at most timeout_ms (>= 0) for a
    // datagram on any of the n, then receives one from the first ready socket
    // in the order given, so an earlier socket takes precedence. Its length
    // and the socket's index, or nothing on timeout or a signal.
    struct Received {
        size_t length;
        size_t socket;
    };
    static std::optional<Received> receive_first(Socket* const* sockets, size_t n, std::vector<uint8_t>& buf,
                                                 int timeout_ms);
    int fd() const { return fd_; }

private:
    Socket(int fd, std::string unlink_path) : fd_(fd), unlink_(std::move(unlink_path)) {}
    int fd_ = -1;
    std::string unlink_;
};

// CLOCK_MONOTONIC in ns: the clock every end of the channel reads (ASM-13).
int64_t monotonic_ns();

}  // namespace ssm::channel
