// Datagram sockets for the safety channel (REQ-CHN-009). Adapter code.
// Implements: REQ-CHN-009
// SPDX-License-Identifier: Apache-2.0
#include "ssm/channel/socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace ssm::channel {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& address) {
    throw ChannelError(what + " " + address + ": " + std::strerror(errno));
}

uint16_t port_of(const std::string& text, const std::string& p) {
    if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos)
        throw ChannelError("address '" + text + "': port '" + p + "' is not a number in 1..65535");
    const long v = std::stol(p);
    if (v < 1 || v > 65535)
        throw ChannelError("address '" + text + "': port " + p + " is not in 1..65535");
    return uint16_t(v);
}

Address udp_address(const std::string& text, const std::string& rest) {
    const size_t colon = rest.rfind(':');
    if (colon == std::string::npos)
        throw ChannelError("address '" + text + "': expected udp:127.0.0.1:PORT");
    Address a;
    a.kind = Address::kUdp;
    a.text = text;
    in_addr ip{};
    const std::string host = rest.substr(0, colon);
    if (inet_pton(AF_INET, host.c_str(), &ip) != 1)
        throw ChannelError("address '" + text + "': host '" + host + "' is not an IPv4 address");
    a.ipv4 = ntohl(ip.s_addr);
    if ((a.ipv4 >> 24) != 127u)
        throw ChannelError("address '" + text + "': host " + host +
                           " is not on the loopback interface (127.0.0.0/8); the channel has no "
                           "authentication and runs on one host (spec/channel.md)");
    a.port = port_of(text, rest.substr(colon + 1));
    return a;
}

sockaddr_in udp_sockaddr(const Address& a) {
    sockaddr_in s{};
    s.sin_family = AF_INET;
    s.sin_port = htons(a.port);
    s.sin_addr.s_addr = htonl(a.ipv4);
    return s;
}
sockaddr_un unix_sockaddr(const Address& a) {
    sockaddr_un s{};
    s.sun_family = AF_UNIX;
    std::memcpy(s.sun_path, a.path.data(), a.path.size());
    return s;
}

int open_socket(const Address& a) {
    const int fd = ::socket(a.kind == Address::kUdp ? AF_INET : AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        fail("cannot open a socket for", a.text);
    return fd;
}

// A stale socket file of an earlier run may be replaced; any other file never.
void clear_unix_path(const Address& a) {
    struct stat st {};
    if (::lstat(a.path.c_str(), &st) != 0)
        return;
    if (!S_ISSOCK(st.st_mode))
        throw ChannelError("address '" + a.text + "': " + a.path + " exists and is not a socket");
    ::unlink(a.path.c_str());
}

}  // namespace

Address parse_address(const std::string& text) {
    if (text.rfind("udp:", 0) == 0)
        return udp_address(text, text.substr(4));
    if (text.rfind("unix:", 0) == 0) {
        Address a;
        a.kind = Address::kUnix;
        a.text = text;
        a.path = text.substr(5);
        if (a.path.empty() || a.path.size() >= sizeof(sockaddr_un{}.sun_path))
            throw ChannelError("address '" + text + "': a Unix socket path of 1..107 bytes is needed");
        return a;
    }
    throw ChannelError("address '" + text + "': expected udp:127.0.0.1:PORT or unix:PATH");
}

bool same_address(const Address& a, const Address& b) {
    if (a.kind != b.kind)
        return false;
    if (a.kind == Address::kUdp)
        return a.ipv4 == b.ipv4 && a.port == b.port;
    // Paths are compared as the file system resolves them (./a and a are one
    // socket: binding the second would replace the first's).
    std::error_code ea, eb;
    const auto pa = std::filesystem::weakly_canonical(a.path, ea), pb = std::filesystem::weakly_canonical(b.path, eb);
    return ea || eb ? a.path == b.path : pa == pb;
}

Socket Socket::bind(const Address& local) {
    Socket s(open_socket(local), std::string());  // closes the descriptor on any refusal below
    int r = 0;
    if (local.kind == Address::kUdp) {
        const sockaddr_in sa = udp_sockaddr(local);
        r = ::bind(s.fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
    } else {
        clear_unix_path(local);
        const sockaddr_un sa = unix_sockaddr(local);
        r = ::bind(s.fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
    }
    if (r != 0)
        fail("cannot bind", local.text);
    // Only a path this socket was bound to is removed when it closes.
    if (local.kind == Address::kUnix)
        s.unlink_ = local.path;
    return s;
}

Socket Socket::sender(const Address& remote) { return Socket(open_socket(remote), std::string()); }

Socket::Socket(Socket&& o) noexcept : fd_(o.fd_), unlink_(std::move(o.unlink_)) {
    o.fd_ = -1;
    o.unlink_.clear();
}
Socket& Socket::operator=(Socket&& o) noexcept {
    if (this != &o) {
        this->~Socket();
        fd_ = o.fd_;
        unlink_ = std::move(o.unlink_);
        o.fd_ = -1;
        o.unlink_.clear();
    }
    return *this;
}
Socket::~Socket() {
    if (fd_ >= 0)
        ::close(fd_);
    if (!unlink_.empty())
        ::unlink(unlink_.c_str());
    fd_ = -1;
}

bool Socket::send_to(const Address& remote, const uint8_t* data, size_t n) {
    ssize_t r = 0;
    if (remote.kind == Address::kUdp) {
        const sockaddr_in sa = udp_sockaddr(remote);
        r = ::sendto(fd_, data, n, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
    } else {
        const sockaddr_un sa = unix_sockaddr(remote);
        r = ::sendto(fd_, data, n, MSG_NOSIGNAL | MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
    }
    if (r == ssize_t(n))
        return true;
    if (r < 0 && (errno == ECONNREFUSED || errno == ENOENT || errno == EAGAIN || errno == ENOBUFS || errno == EINTR))
        return false;
    fail("cannot send to", remote.text);
}

std::optional<size_t> Socket::receive(std::vector<uint8_t>& buf, int timeout_ms) {
    Socket* self = this;
    const auto r = receive_first(&self, 1, buf, timeout_ms);
    return r ? std::optional<size_t>(r->length) : std::nullopt;
}

std::optional<Socket::Received> Socket::receive_first(Socket* const* sockets, size_t n, std::vector<uint8_t>& buf,
                                                      int timeout_ms) {
    buf.resize(kMaxDatagram);
    std::vector<pollfd> p(n);
    for (size_t i = 0; i < n; ++i)
        p[i] = pollfd{sockets[i]->fd_, POLLIN, 0};
    const int r = ::poll(p.data(), nfds_t(n), timeout_ms < 0 ? 0 : timeout_ms);
    if (r == 0 || (r < 0 && errno == EINTR))
        return std::nullopt;
    if (r < 0)
        fail("cannot wait on", "socket");
    size_t i = 0;
    while (i < n && p[i].revents == 0)
        ++i;
    if (i == n)
        return std::nullopt;
    const ssize_t got = ::recv(p[i].fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (got < 0) {
        if (errno == EAGAIN || errno == EINTR || errno == ECONNREFUSED)
            return std::nullopt;
        fail("cannot receive on", "socket");
    }
    return Received{size_t(got), i};
}

int64_t monotonic_ns() {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace ssm::channel
