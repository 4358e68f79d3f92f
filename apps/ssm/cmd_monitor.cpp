// `ssm monitor CONFIG [FRAMES]`
// Implements: REQ-CLI-002, REQ-CLI-008, REQ-CLI-009
// SPDX-License-Identifier: Apache-2.0
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>

#include "cli.hpp"
#include "online.hpp"
#include "ssm/json/strict.hpp"
#include "ssm/pipeline/frames.hpp"

namespace ssm::cli {
using namespace ssm::pipeline;

const CommandSpec& monitor_spec() {
    static const CommandSpec spec{
        "monitor",
        "CONFIG [FRAMES]",
        "Runs the kernel on a stream of frames, one JSON object a line, from FRAMES or\n"
        "standard input (FRAMES - or absent), and writes one decision line per frame line.\n"
        "Frame: {\"t\": s, \"now\": s (optional, default max(t, robot.t)),\n"
        "        \"persons\": [{\"keypoints\": {\"nose\": [x, y, z, confidence], ...}}],\n"
        "        \"robot\": {\"t\": s (optional), \"keypoints\": {\"end_effector\": [x, y, z], ...},\n"
        "                  \"velocities\": {\"end_effector\": [vx, vy, vz], ...} (optional: each keypoint's\n"
        "                  velocity at full speed, m/s; used by a cell with \"directed_speed\")}}\n"
        "   or, with a kinematic chain in the configuration (robot.chain):\n"
        "        \"robot\": {\"t\": s, \"joints\": {\"LShoulderPitch\": rad, ...}} (keypoints by the kernel's FK)\n"
        "Positions in the robot frame (m); a human keypoint absent from the object is missing.\n"
        "Decision: {\"t\", \"mode\": STOP|REDUCED|NORMAL, \"speed\": 0|0.5|1, \"pair\": {\"person\",\n"
        "        \"human\", \"robot\"}, \"distance\", \"threshold\", \"margin\", \"faults\", \"flags\",\n"
        "        \"config_hash\"}.\n"
        "A malformed, blank or over-long (1 MiB) line gives a STOP decision with the fault\n"
        "FRAME and a \"problem\", and a message on standard error; it is never skipped.\n"
        "Every decision line is flushed as it is written. When no line arrives within the\n"
        "deadline, a STOP decision with the kernel's stale-data faults is written, again at\n"
        "each deadline, until frames return (then the cell's resume rules apply). The end\n"
        "of the input gives a last STOP decision with the problem \"end of input\".\n"
        "FRAMES may be a regular file, a FIFO (waits for its writer) or a character device.\n"
        "With manual restart, latched faults hold STOP until the operator releases them:\n"
        "send SIGUSR1 (kill -USR1 PID); the release is written as a STOP decision line\n"
        "with the problem \"latch released (SIGUSR1)...\" and the next frames decide.\n"
        "\n"
        "With --listen ADDR --decisions-to ADDR (spec/channel.md) it is the monitor process of\n"
        "the online pipeline instead: it receives HUMAN messages from `ssm perceive` (id 1) and\n"
        "JOINTS messages from `ssm robot` (id 3) on ADDR, checks each with the kernel's safety\n"
        "channel, steps the kernel on every frame (ssm_monitor_step_channel: STOP with the\n"
        "fault CHANNEL on any failed check or timeout), and sends each decision to\n"
        "--decisions-to as a DECISION message; each step is also written as a decision line\n"
        "with \"capture_ns\", \"now_ns\", \"channel\" (the faults found, per stream) and\n"
        "\"joints\" (the robot's joint values the step used).\n"
        "When no step came within --timeout it steps anyway (TIMEOUT), whatever joint\n"
        "messages arrived meanwhile. On SIGINT or SIGTERM it sends a last STOP and ends; its\n"
        "last line on standard error counts the steps, each stream's checks, and the decision\n"
        "messages sent and those the socket refused (not_sent).\n"
        "With --listen-joints ADDR2 the joint messages arrive on ADDR2 instead, in a queue of\n"
        "their own: on a Unix socket Linux queues 10 datagrams, 0.1 s of joint messages, so a\n"
        "stalled monitor's queue is then never filled by them and a frame still finds room\n"
        "(the robot sends to ADDR2). When both have datagrams waiting, the joint messages are\n"
        "taken first, so that a frame is stepped with the newest joint values. Needs a cell\n"
        "with robot.chain or robot.urdf. Addresses: udp:127.0.0.1:PORT (loopback only), unix:PATH.",
        {{"deadline", "MS",
          "longest wait for a line before a STOP (default: the cell's smaller maximum\n"
          "data age; 0: none)"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"},
         {"listen", "ADDR", "online: receive frames and joint values here (see above)"},
         {"listen-joints", "ADDR", "online: receive the joint values here instead, in a queue of their own"},
         {"decisions-to", "ADDR", "online: send the decisions here"},
         {"max-delay", "MS", "online: oldest message accepted (default 50)"},
         {"timeout", "MS", "online: longest silence of a stream before STOP (default: the cell's smaller data age)"},
         {"steps", "N", "online: end after N steps (default: run until SIGINT/SIGTERM)"}},
        "0 success, 1 failure, 2 usage error",
        1};
    return spec;
}

namespace {

// SIGUSR1 asks to release a manual-restart latch (REQ-CLI-009): the handler
// only sets this flag; the loop acts on it between lines.
volatile sig_atomic_t g_release = 0;
extern "C" void on_release(int) { g_release = 1; }

constexpr size_t kMaxLine = size_t(1) << 20;  // a frame line: at most 1 MiB (REQ-INP-004)

// Lines from a descriptor, with a deadline: poll() never blocks longer than
// the time left, a line above kMaxLine is reported (and the rest of it
// skipped) instead of filling memory, and data that never forms a line (as
// /dev/zero) still lets the deadline fire.
class LineSource {
public:
    enum Kind { kLine, kTooLong, kTimeout, kEnd, kError, kRelease };
    explicit LineSource(int fd) : fd_(fd) {}
    // deadline_ms < 0: none.
    Kind next(std::string& line, int64_t deadline_ms, std::string& error) {
        const auto t0 = std::chrono::steady_clock::now();
        for (;;) {
            if (g_release) {
                g_release = 0;
                return kRelease;
            }
            const size_t nl = buf_.find('\n', scanned_);
            if (nl != std::string::npos) {
                line.assign(buf_, 0, nl);
                buf_.erase(0, nl + 1);
                scanned_ = 0;
                if (skipping_) {
                    skipping_ = false;
                    continue;  // the tail of a line already reported as too long
                }
                return kLine;
            }
            scanned_ = buf_.size();
            if (buf_.size() > kMaxLine) {
                buf_.clear();
                scanned_ = 0;
                if (!skipping_) {
                    skipping_ = true;
                    return kTooLong;
                }
            }
            if (eof_) {
                if (buf_.empty() || skipping_)
                    return kEnd;
                line.swap(buf_);
                buf_.clear();
                scanned_ = 0;
                return kLine;
            }
            int wait = -1;
            if (deadline_ms >= 0) {
                const auto spent =
                    std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
                        .count();
                if (spent >= deadline_ms)
                    return kTimeout;
                wait = int(std::min<int64_t>(deadline_ms - spent, 1 << 30));
            }
            const Fill r = fill(wait, error);
            if (r == kFillError)
                return kError;
            if (r == kFillTimeout)
                return kTimeout;
        }
    }

private:
    enum Fill { kFilled, kFillTimeout, kFillError };
    // Waits up to `wait` ms (-1: no limit) for input and appends what arrives
    // (kFilled also after a signal or at the end of input, which sets eof_).
    Fill fill(int wait, std::string& error) {
        pollfd p{fd_, POLLIN, 0};
        const int pr = ::poll(&p, 1, wait);
        if (pr < 0) {
            if (errno == EINTR)
                return kFilled;
            error = std::string("poll: ") + std::strerror(errno);
            return kFillError;
        }
        if (pr == 0)
            return kFillTimeout;
        char chunk[65536];
        const ssize_t n = ::read(fd_, chunk, sizeof chunk);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN)
                return kFilled;
            error = std::string("read error: ") + std::strerror(errno);
            return kFillError;
        }
        if (n == 0)
            eof_ = true;
        else
            buf_.append(chunk, size_t(n));
        return kFilled;
    }
    int fd_;
    std::string buf_;
    size_t scanned_ = 0;
    bool skipping_ = false, eof_ = false;
};

// FRAMES: a regular file, a FIFO or a character device (a stream); a
// directory or socket is refused naming it.
int open_frames(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw UsageError(path + ": cannot open frames file (" + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !(S_ISREG(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode))) {
        ::close(fd);
        throw UsageError(path + ": is " + (S_ISDIR(st.st_mode) ? "a directory" : "not a file or stream") +
                         ", not a frames file");
    }
    return fd;
}

// The deadline: by default the cell's smaller maximum data age; -1 = none.
int64_t deadline_ms_of(const Args& a, const config::CellConfig& cc) {
    int64_t deadline_ms =
        int64_t(std::llround(1000.0 * std::min(cc.kernel->max_human_age_s, cc.kernel->max_robot_age_s)));
    if (const auto d = a.get("deadline")) {
        const double v = ssm::json::decimal(*d).value_or(-1.0);
        if (!(v >= 0.0 && v <= 3600000.0) || v != std::floor(v))
            throw UsageError("--deadline: '" + *d + "' is not a whole number of milliseconds in [0, 3600000]");
        deadline_ms = v == 0.0 ? -1 : int64_t(v);
    }
    return deadline_ms;
}

std::unique_ptr<ssm_monitor> make_monitor(const config::CellConfig& cc) {
    auto mon = std::make_unique<ssm_monitor>();
    ssm_config_error e;
    ssm_config_error_init(&e);
    if (ssm_monitor_init(mon.get(), cc.kernel.get(), &e) != SSM_OK)
        throw std::runtime_error("kernel refused a validated configuration");
    if (cc.chain && ssm_monitor_set_chain(mon.get(), cc.chain.get(), &e) != SSM_OK)
        throw std::runtime_error(std::string("kernel refused the chain: ") + ssm_field_name(e.field));
    return mon;
}

// What `ssm monitor` carries from one line to the next, and what each kind of
// input event does to the kernel and the output.
struct Stream {
    const config::CellConfig& cc;
    ssm_monitor& mon;
    std::ostream& out;
    std::ostream& err;
    Frame f;
    int64_t last_now = 0;
    bool last_ok = false;
    int64_t line_now = 0;  // the kernel time after the last line
    long lineno = 0;
    std::chrono::steady_clock::time_point last_line = std::chrono::steady_clock::now();

    void emit(const LineResult& r, bool frame_fault) {
        if (!r.problem.empty())
            err << "ssm monitor: " << (frame_fault ? "line " + std::to_string(lineno) + ": " : "") << r.problem << "\n";
        out << decision_line(r.decision, cc, r.t, r.problem, std::nullopt, frame_fault) << std::endl;  // flushed
    }
    // The operator's acknowledgement, outside the data stream: latched faults
    // and the time history are cleared, the mode stays STOP until frames decide.
    void release() {
        if (ssm_monitor_reset(&mon) != SSM_OK)
            throw std::runtime_error("kernel refused the reset");
        ssm_decision d;
        std::memset(&d, 0, sizeof d);
        d.struct_size = sizeof d;
        d.mode = SSM_MODE_STOP;
        d.raw_mode = SSM_MODE_STOP;
        d.speed_fraction = 0.0;
        last_ok = false;
        last_now = line_now = 0;
        err << "ssm monitor: latch released (SIGUSR1)\n";
        out << decision_line(d, cc, std::nullopt, "latch released (SIGUSR1): STOP until the next frames decide",
                             std::nullopt, false)
            << std::endl;
    }
    // No frame: the deadline passed, or the input ended or failed.
    void stale(const std::string& problem) {
        const int64_t elapsed =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - last_line).count();
        emit(step_stale(mon, cc, problem, f, last_ok, line_now, elapsed, last_now), false);
    }
    void line(LineSource::Kind k, const std::string& text) {
        ++lineno;
        last_line = std::chrono::steady_clock::now();
        if (k == LineSource::kLine && text.size() > kMaxLine)
            k = LineSource::kTooLong;
        if (k == LineSource::kTooLong) {
            emit(step_bad(mon, cc, "line longer than " + std::to_string(kMaxLine) + " bytes", f, last_now), true);
            last_ok = false;
            line_now = last_now;
            return;
        }
        const LineResult r = step_line(mon, cc, text, f, last_now);
        last_ok = r.problem.empty();
        line_now = last_now;
        emit(r, true);
    }
};

}  // namespace

int cmd_monitor(int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, monitor_spec());
    if (a.help) {
        out << help_text(monitor_spec());
        return 0;
    }
    if (a.positional.empty() || a.positional.size() > 2)
        throw UsageError("expected CONFIG [FRAMES] (see --help)");
    const bool online = a.get("listen") || a.get("decisions-to");
    for (const char* k : {"max-delay", "timeout", "steps", "listen-joints"})
        if (!online && a.get(k))
            throw UsageError(std::string("--") + k + " is an option of the online monitor (--listen)");
    if (online && (a.positional.size() != 1 || a.get("deadline")))
        throw UsageError("--listen reads no FRAMES and has --timeout instead of --deadline (see --help)");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    if (online)
        return monitor_listen(a, cc, out, err);
    const int64_t deadline_ms = deadline_ms_of(a, cc);
    // A descriptor (the real standard input or FRAMES) is read with the
    // deadline; a stream handed in by an embedding caller (tests) line by line.
    int fd = -1;
    if (a.positional.size() == 2 && a.positional[1] != "-")
        fd = open_frames(a.positional[1]);
    else if (&in == &std::cin)
        fd = 0;
    const std::unique_ptr<ssm_monitor> mon = make_monitor(cc);
    Stream stream{cc, *mon, out, err, {}};
    LineSource source(fd);
    struct sigaction sa {};
    sa.sa_handler = on_release;  // no SA_RESTART: poll() returns EINTR and the loop sees the flag
    sigemptyset(&sa.sa_mask);
    if (fd >= 0)
        ::sigaction(SIGUSR1, &sa, nullptr);
    std::string line, error;
    for (;;) {
        LineSource::Kind k;
        if (fd >= 0) {
            k = source.next(line, deadline_ms, error);
        } else {
            k = std::getline(in, line) ? (line.size() > kMaxLine ? LineSource::kTooLong : LineSource::kLine)
                                       : LineSource::kEnd;
        }
        if (k == LineSource::kRelease) {
            stream.release();
        } else if (k == LineSource::kTimeout) {
            stream.stale("no frame within the deadline (" + std::to_string(deadline_ms) + " ms)");
        } else if (k == LineSource::kEnd || k == LineSource::kError) {
            stream.stale(k == LineSource::kEnd ? "end of input" : error);
            if (k == LineSource::kError)
                err << "ssm monitor: " << error << "\n";
            return k == LineSource::kError ? 1 : 0;
        } else {
            stream.line(k, line);
        }
    }
}

}  // namespace ssm::cli
