// The online pipeline (spec/channel.md): `ssm perceive`, `ssm monitor
// --listen` and `ssm robot`, three processes joined by the safety channel.
// Every message is made and checked by the kernel (ssm_channel_*); these
// commands only read clocks, sockets and the simulator.
// Implements: REQ-CHN-010, REQ-CHN-011, REQ-CHN-014, REQ-CHN-015
// SPDX-License-Identifier: Apache-2.0
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <iostream>
#include <utility>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "online.hpp"
#include "ssm/channel/socket.hpp"
#include "ssm/output/atomic.hpp"
#include "ssm/pipeline/live_folder.hpp"
#include "ssm/pipeline/online.hpp"
#include "ssm/json/strict.hpp"
#include "ssm/perception/camera.hpp"
#include "ssm/perception/openpose.hpp"
#include "ssm/perception/session.hpp"
#include "ssm/robots/sim_nao.hpp"
#include "ssm/sim/scene.hpp"

namespace ssm::cli {
using channel::Address;
using channel::monotonic_ns;
using channel::Socket;
using nlohmann::json;

void need_chain(const config::CellConfig& cc, const std::string& option) {
    if (!cc.chain)
        throw UsageError((option.empty() ? "" : option + ": ") + "the cell " + cc.file +
                         " gives robot keypoints, not joint values: the online pipeline needs robot.chain or "
                         "robot.urdf (the robot sends its joint values)");
}

namespace {

volatile sig_atomic_t g_stop = 0;
extern "C" void on_stop(int) { g_stop = 1; }

// SIGINT and SIGTERM end the loops.
void catch_stop() {
    on_stop_signals(on_stop);
    g_stop = 0;
}

Address address_option(const Args& a, const std::string& key) {
    const auto v = a.get(key);
    if (!v)
        throw UsageError("--" + key + " ADDR is required (udp:127.0.0.1:PORT or unix:PATH)");
    try {
        return channel::parse_address(*v);
    } catch (const channel::ChannelError& e) {
        throw UsageError("--" + key + ": " + e.what());
    }
}

// The names of the fault bits of a mask (ssm_chan_fault_name).
json fault_names(uint32_t mask) {
    json out = json::array();
    for (uint32_t f = 1; f < SSM_CHAN_FAULT_COUNT; ++f)
        if (mask & (1u << f))
            out.push_back(ssm_chan_fault_name(f));
    return out;
}

json counts_json(const ssm_channel_rx& rx) {
    json out = json::object();
    for (uint32_t f = 0; f < SSM_CHAN_FAULT_COUNT; ++f)
        out[f == 0 ? "accepted" : ssm_chan_fault_name(f)] = rx.count[f];
    return out;
}

// The cell's smaller maximum data age (ms): the streams' age limit.
double data_age_ms(const config::CellConfig& cc) {
    return 1e3 * std::min(cc.kernel->max_human_age_s, cc.kernel->max_robot_age_s);
}

// --option ADDR must differ from each of the others (named), or a usage error.
void own_address(const std::string& option, const Address& at,
                 std::initializer_list<std::pair<const char*, const Address*>> others) {
    for (const auto& [name, other] : others)
        if (channel::same_address(at, *other))
            throw UsageError("--" + option + " " + at.text + " is also --" + name + ": it needs an address of its own");
}

void sleep_until(int64_t t_ns) {
    while (!g_stop) {
        const int64_t left = t_ns - monotonic_ns();
        if (left <= 0)
            return;
        const timespec ts{time_t(left / 1000000000), long(left % 1000000000)};
        nanosleep(&ts, nullptr);
    }
}

}  // namespace

ChannelStream stream_config(uint32_t kind, uint32_t src, uint32_t dst, uint32_t items, const Args& a,
                            double max_delay_ms, double timeout_ms, double hold_s) {
    ChannelStream s;
    ssm_channel_config_init(&s.cfg);
    s.cfg.kind = kind;
    s.cfg.source_id = src;
    s.cfg.dest_id = dst;
    s.cfg.n_items = items;
    const double delay = whole_option(a, "max-delay", long(max_delay_ms), 1, 10000);
    const double timeout = whole_option(a, "timeout", long(timeout_ms), 1, 10000);
    s.cfg.max_delay_ns = int64_t(delay) * 1000000;
    s.cfg.timeout_ns = int64_t(timeout) * 1000000;
    s.cfg.hold_ns = kind == SSM_MSG_DECISION ? int64_t(std::llround(hold_s * 1e9)) : 0;
    ssm_config_error e;
    ssm_config_error_init(&e);
    ssm_channel_tx probe;
    if (ssm_channel_tx_init(&probe, &s.cfg, &e) != SSM_OK)
        throw UsageError(std::string("channel ") + ssm_msg_kind_name(kind) + ": " + ssm_field_name(e.field) + " " +
                         ssm_reason_text(e.reason) + " (" + std::to_string(e.value) + ")");
    return s;
}

// ------------------------------------------------------------ ssm monitor --listen

namespace {

// The online monitor's state: the kernel monitor, the two receivers, the
// decision sender and the sockets.
struct Listener {
    const config::CellConfig& cc;
    Address to;
    Socket sock, dsock;
    std::optional<Socket> jsock;  // --listen-joints: the joint messages' own queue
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    std::unique_ptr<ssm_channel_rx> hrx = std::make_unique<ssm_channel_rx>(), jrx = std::make_unique<ssm_channel_rx>();
    ssm_channel_tx dtx{};
    std::vector<uint8_t> msg = std::vector<uint8_t>(SSM_MSG_MAX_BYTES);
    long sent = 0, not_sent = 0;  // decision messages; not_sent: refused by the socket

    // A datagram through its stream's check; true when it calls for a step
    // (every frame, and a joint message that failed a check).
    bool on_datagram(const std::vector<uint8_t>& buf, size_t n, int64_t now) {
        const bool joints = n >= 8 && (buf[6] | (buf[7] << 8)) == SSM_MSG_JOINTS;
        uint32_t fault = SSM_CHAN_OK;
        if (ssm_channel_receive(joints ? jrx.get() : hrx.get(), buf.data(), n, now, &fault) != SSM_OK)
            throw std::runtime_error("kernel refused its own receiver");
        return !joints || fault != SSM_CHAN_OK;
    }
    // One datagram from either socket, the joint messages' first: a frame is
    // stepped with the newest joint values that have arrived. Which socket a
    // message came on does not enter its check.
    std::optional<size_t> receive(std::vector<uint8_t>& buf, int timeout_ms) {
        if (!jsock)
            return sock.receive(buf, timeout_ms);
        Socket* const both[] = {&*jsock, &sock};
        const auto r = Socket::receive_first(both, 2, buf, timeout_ms);
        return r ? std::optional<size_t>(r->length) : std::nullopt;
    }
    void send(const ssm_decision& d, int64_t capture) {
        size_t len = 0;
        if (ssm_channel_send_decision(&dtx, &d, capture, monotonic_ns(), msg.data(), msg.size(), &len) != SSM_OK)
            throw std::runtime_error("kernel refused the decision message");
        ++sent;
        not_sent += dsock.send_to(to, msg.data(), len) ? 0 : 1;
    }
    // One kernel step at now, its decision sent and written as a line.
    void step(int64_t now, std::ostream& out) {
        ssm_decision d;
        ssm_decision_init(&d);
        uint32_t hf = 0, rf = 0;
        if (ssm_monitor_step_channel(mon.get(), hrx.get(), jrx.get(), now, &d, &hf, &rf) != SSM_OK)
            throw std::runtime_error("kernel refused its own monitor step");
        const int64_t capture = hrx->have_valid ? hrx->last.human.capture_ns : now;
        send(d, capture);
        json line = json::parse(pipeline::decision_line(d, cc, std::nullopt, "", std::nullopt));
        line["capture_ns"] = capture;
        line["now_ns"] = now;
        line["channel"] = {{"human", fault_names(hf)}, {"robot", fault_names(rf)}};
        const ssm_joint_input& q = jrx->last.joints;  // the robot's state the step used
        line["joints"] = std::vector<double>(q.q, q.q + std::min<uint32_t>(q.n_joints, SSM_MAX_JOINTS));
        out << line.dump() << "\n" << std::flush;
    }
};

Listener make_listener(const Args& a, const config::CellConfig& cc) {
    need_chain(cc, "--listen");
    const Address listen = address_option(a, "listen"), to = address_option(a, "decisions-to");
    const double age_ms = data_age_ms(cc);
    const ChannelStream hs =
        stream_config(SSM_MSG_HUMAN, kPerceptionId, kMonitorId, cc.kernel->n_human, a, 50, age_ms, 0);
    const ChannelStream js = stream_config(SSM_MSG_JOINTS, kRobotId, kMonitorId, cc.chain->n_joints, a, 50, age_ms, 0);
    const ChannelStream ds = stream_config(SSM_MSG_DECISION, kMonitorId, kRobotId, 0, a, 50, age_ms, 0);
    Listener l{cc, to, Socket::bind(listen), Socket::sender(to)};
    if (a.get("listen-joints")) {
        const Address joints = address_option(a, "listen-joints");
        own_address("listen-joints", joints, {{"listen", &listen}, {"decisions-to", &to}});
        l.jsock = Socket::bind(joints);
    }
    const int64_t t0 = monotonic_ns();
    if (ssm_monitor_init(l.mon.get(), cc.kernel.get(), nullptr) != SSM_OK ||
        ssm_monitor_set_chain(l.mon.get(), cc.chain.get(), nullptr) != SSM_OK ||
        ssm_channel_rx_init(l.hrx.get(), &hs.cfg, t0, nullptr) != SSM_OK ||
        ssm_channel_rx_init(l.jrx.get(), &js.cfg, t0, nullptr) != SSM_OK ||
        ssm_channel_tx_init(&l.dtx, &ds.cfg, nullptr) != SSM_OK)
        throw std::runtime_error("kernel refused a validated configuration");
    return l;
}

}  // namespace

// Implements: REQ-CHN-010
int monitor_listen(const Args& a, const config::CellConfig& cc, std::ostream& out, std::ostream& err) {
    Listener l = make_listener(a, cc);
    const long steps = whole_option(a, "steps", 0, 0, 1L << 40);
    const int deadline_ms = int(l.hrx->cfg.timeout_ns / 1000000);
    err << "ssm monitor: listening on " << a.get("listen").value_or("");
    if (l.jsock)
        err << ", joint values on " << a.get("listen-joints").value_or("");
    err << ", decisions to " << l.to.text << ", deadline " << deadline_ms << " ms\n";
    catch_stop();
    std::vector<uint8_t> buf;
    long done = 0;
    // The deadline runs from the last step: joint messages that check (every
    // 10 ms) do not hold it off, so a silent perception still steps (TIMEOUT).
    const int64_t deadline_ns = l.hrx->cfg.timeout_ns;
    int64_t last_step = monotonic_ns();
    while (!g_stop && (steps == 0 || done < steps)) {
        const int64_t left_ns = last_step + deadline_ns - monotonic_ns();
        const auto n = l.receive(buf, left_ns <= 0 ? 0 : int((left_ns + 999999) / 1000000));
        if (g_stop)
            break;  // interrupted: no step of its own (the last STOP follows)
        const int64_t now = monotonic_ns();
        // A frame or a refused message steps; so does the deadline, with or
        // without a datagram (the step finds the timeout).
        const bool calls = n && l.on_datagram(buf, *n, now);
        if (!calls && now - last_step < deadline_ns)
            continue;
        l.step(now, out);
        last_step = now;
        ++done;
    }
    // Leaving: a last STOP, so that the robot does not wait for its timeout;
    // with the last frame's capture time (it is not a decision on a new frame).
    ssm_decision stop;
    ssm_decision_init(&stop);
    l.send(stop, l.hrx->have_valid ? l.hrx->last.human.capture_ns : monotonic_ns());
    err << "ssm monitor: " << done << " steps; human " << counts_json(*l.hrx).dump() << "; robot "
        << counts_json(*l.jrx).dump() << "; decisions " << json{{"sent", l.sent}, {"not_sent", l.not_sent}}.dump()
        << "\n";
    return 0;
}

// ------------------------------------------------------------------ ssm robot

const CommandSpec& robot_spec() {
    static const CommandSpec spec{
        "robot",
        "CONFIG --listen ADDR --monitor ADDR",
        "The robot side of the online pipeline (spec/channel.md): the cell's simulated robot\n"
        "(the Nao arm, or the URDF arm of robot.urdf) in real time. It sends its joint values\n"
        "to the monitor every period (JOINTS messages), receives the monitor's decisions\n"
        "(DECISION messages), checks each with the kernel (ssm_channel_receive) and applies\n"
        "only what ssm_channel_decision gives: the last checked decision while it is fresh,\n"
        "STOP on any channel fault, when no valid decision came within the timeout, and for\n"
        "the cell's hold time after a fault. Writes one JSON line per applied change of\n"
        "speed and per new set of channel faults (not one per period while a fault lasts);\n"
        "on SIGINT or SIGTERM (or after --duration) it commands speed 0 and writes a last\n"
        "line \"robot side stopped\"; the latency summary (capture of the frame a decision\n"
        "was made from to the moment the robot applied it) goes to standard error and --stats.\n"
        "With --joints-to ADDR it also sends its joint values to ADDR, where `ssm perceive`\n"
        "listens for them (its listen-joints option) to mask the robot out of the folder\n"
        "source's depth: a stream of their own, robot to perception; what that socket\n"
        "refuses is counted, nothing else.\n"
        "Addresses: udp:127.0.0.1:PORT (loopback only) or unix:PATH.",
        {{"listen", "ADDR", "where the decisions arrive"},
         {"monitor", "ADDR", "where the monitor listens"},
         {"joints-to", "ADDR", "also send the joint values to ADDR (for ssm perceive's robot mask)"},
         {"period", "MS", "joint message period (default 10)"},
         {"timeout", "MS", "longest wait for a valid decision before STOP (default: the cell's smaller data age)"},
         {"max-delay", "MS", "oldest decision message accepted (default 50)"},
         {"duration", "S", "stop after S seconds (default: run until SIGINT/SIGTERM)"},
         {"stats", "FILE",
          "write the latency samples' summary, the joint messages sent and those the\n"
          "socket refused (not_sent), and the decision receiver's counts (JSON)"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 success, 1 failure, 2 usage error"};
    return spec;
}

namespace {

json latency_json(std::vector<double> ms) {
    json j = {{"samples", ms.size()}};
    if (ms.empty())
        return j;
    std::sort(ms.begin(), ms.end());
    auto at = [&](double q) { return ms[std::min(ms.size() - 1, size_t(std::ceil(q * double(ms.size())) - 1))]; };
    j["p50_ms"] = at(0.50);
    j["p99_ms"] = at(0.99);
    j["max_ms"] = ms.back();
    return j;
}

struct RobotLoop {
    Socket sock;
    Socket msock;
    Address monitor;
    robots::SimulatedArm arm;
    pipeline::JointMapper mapper;
    std::unique_ptr<ssm_channel_rx> drx = std::make_unique<ssm_channel_rx>();
    ssm_channel_tx jtx{};
    std::vector<double> latency_ms;
    int64_t last_capture = -1;
    double speed = 0.0;
    uint32_t last_faults = 0;
    long sent = 0, not_sent = 0;  // joint messages to the monitor; not_sent: refused by the socket
    // --joints-to: the same joint values to perception, a stream of its own (REQ-CHN-015).
    std::optional<Address> pto;
    std::optional<Socket> psock;
    ssm_channel_tx ptx{};
    long psent = 0, pnot_sent = 0;

    void on_datagram(const std::vector<uint8_t>& buf, size_t n, int64_t now, bool& fresh) {
        uint32_t f = 0;
        if (ssm_channel_receive(drx.get(), buf.data(), n, now, &f) != SSM_OK)
            throw std::runtime_error("kernel refused its own receiver");
        int64_t capture = 0;
        if (f == SSM_CHAN_OK)
            std::memcpy(&capture, buf.data() + 24, 8);  // little-endian host (x86-64, aarch64)
        fresh = f == SSM_CHAN_OK && capture != last_capture;
        if (fresh)
            last_capture = capture;
    }
    void apply(int64_t now, double t, bool fresh, std::ostream& out) {
        ssm_decision d;
        ssm_decision_init(&d);
        uint32_t f = 0;
        if (ssm_channel_decision(drx.get(), now, &d, &f) != SSM_OK)
            throw std::runtime_error("kernel refused its own decision receiver");
        if (fresh && f == 0 && d.faults != SSM_FAULT_CHANNEL)
            latency_ms.push_back(double(now - last_capture) * 1e-6);
        arm.command(t, d.speed_fraction);
        // A line per change of the applied speed, and per new kind of channel
        // fault (not one per control period while a fault lasts).
        if (d.speed_fraction != speed || (f != 0 && f != last_faults)) {
            json line = {{"t", t}, {"speed", d.speed_fraction}, {"mode", ssm_mode_name(d.mode)}};
            if (f != 0)
                line["channel"] = fault_names(f);
            out << line.dump() << "\n" << std::flush;
            speed = d.speed_fraction;
        }
        last_faults = f;
    }
    // --joints-to ADDR: an address of its own, and the stream to perception.
    void joints_to(const Address& to, const Address& listen, const ChannelStream& ps) {
        own_address("joints-to", to, {{"listen", &listen}, {"monitor", &monitor}});
        pto = to;
        psock = Socket::sender(to);
        if (ssm_channel_tx_init(&ptx, &ps.cfg, nullptr) != SSM_OK)
            throw std::runtime_error("kernel refused a validated channel configuration");
    }
    json stats() const {
        json j = {{"latency", latency_json(latency_ms)},
                  {"joint_messages", {{"sent", sent}, {"not_sent", not_sent}}},
                  {"decisions", counts_json(*drx)}};
        if (psock)
            j["joint_messages_to_perception"] = {{"sent", psent}, {"not_sent", pnot_sent}};
        return j;
    }
    void send_joints(int64_t now, double t) {
        const ssm_joint_input& j = mapper.map(arm.sense(t), now);
        std::vector<uint8_t> msg(SSM_MSG_MAX_BYTES);
        size_t len = 0;
        if (ssm_channel_send_joints(&jtx, &j, monotonic_ns(), msg.data(), msg.size(), &len) != SSM_OK)
            throw std::runtime_error("kernel refused the joint message");
        not_sent += msock.send_to(monitor, msg.data(), len) ? 0 : 1;
        ++sent;
        if (!psock)
            return;
        if (ssm_channel_send_joints(&ptx, &j, monotonic_ns(), msg.data(), msg.size(), &len) != SSM_OK)
            throw std::runtime_error("kernel refused the joint message");
        ++psent;
        pnot_sent += psock->send_to(*pto, msg.data(), len) ? 0 : 1;
    }
};

}  // namespace

// Implements: REQ-CHN-011
int cmd_robot(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, robot_spec());
    if (a.help) {
        out << help_text(robot_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected CONFIG (see --help)");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    need_chain(cc);
    const auto robot = pipeline::cell_robot(cc);
    const double age_ms = data_age_ms(cc);
    const ChannelStream ds = stream_config(SSM_MSG_DECISION, kMonitorId, kRobotId, 0, a, 50, age_ms, cc.kernel->hold_s);
    const ChannelStream js = stream_config(SSM_MSG_JOINTS, kRobotId, kMonitorId, cc.chain->n_joints, a, 50, age_ms, 0);
    const long period_ms = whole_option(a, "period", 10, 1, 1000);
    const long duration = whole_option(a, "duration", 0, 0, 86400);
    const Address listen = address_option(a, "listen"), monitor = address_option(a, "monitor");
    RobotLoop r{Socket::bind(listen), Socket::sender(monitor), monitor,
                robots::SimulatedArm(robots::SimNaoParams{}, robot->motion),
                pipeline::JointMapper(cc, robot->motion.joints)};
    if (a.get("joints-to"))
        r.joints_to(address_option(a, "joints-to"), listen,
                    stream_config(SSM_MSG_JOINTS, kRobotId, kPerceptionId, cc.chain->n_joints, a, 50, age_ms, 0));
    const int64_t t0 = monotonic_ns();
    if (ssm_channel_rx_init(r.drx.get(), &ds.cfg, t0, nullptr) != SSM_OK ||
        ssm_channel_tx_init(&r.jtx, &js.cfg, nullptr) != SSM_OK)
        throw std::runtime_error("kernel refused a validated channel configuration");
    err << "ssm robot: " << robot->name << ", joints every " << period_ms << " ms to " << monitor.text
        << ", decisions on " << listen.text << "\n";
    catch_stop();
    std::vector<uint8_t> buf;
    int64_t next = t0;
    while (!g_stop && (duration == 0 || monotonic_ns() - t0 < int64_t(duration) * 1000000000)) {
        // Rounded up: a wait of 0 below 1 ms would spin until the period ends.
        const int wait = int(std::max<int64_t>(0, (next - monotonic_ns() + 999999) / 1000000));
        const auto n = r.sock.receive(buf, wait);
        const int64_t now = monotonic_ns();
        const double t = double(now - t0) * 1e-9;
        bool fresh = false;
        if (n)
            r.on_datagram(buf, *n, now, fresh);
        r.apply(now, t, fresh, out);
        if (now >= next) {
            r.send_joints(now, t);
            next += int64_t(period_ms) * 1000000;
        }
    }
    const double t_end = double(monotonic_ns() - t0) * 1e-9;
    r.arm.command(t_end, 0.0);  // leaving: the robot stays stopped
    out << json{{"t", t_end}, {"speed", 0.0}, {"mode", "STOP"}, {"problem", "robot side stopped"}}.dump() << "\n"
        << std::flush;
    const json stats = r.stats();
    err << "ssm robot: " << stats.dump() << "\n";
    if (const auto f = a.get("stats"))
        output::write_file(*f, stats.dump(1) + "\n");
    return 0;
}

// --------------------------------------------------------------- ssm perceive

const CommandSpec& perceive_spec() {
    static const CommandSpec spec{
        "perceive",
        "CONFIG --source sim --script NAME --to ADDR | CONFIG --source folder:DIR --to ADDR",
        "The perception side of the online pipeline (spec/channel.md). Each frame is lifted\n"
        "to 3D in the robot frame as `ssm replay` lifts it and sent to the monitor as a\n"
        "HUMAN message with its capture time. Two sources:\n"
        "  sim         a simulated RGB-D camera in real time: frame k is captured at\n"
        "              start + k / fps on the monotonic clock and rendered by the simulator\n"
        "              (the script's person; the robot pictured as its motion runs at full\n"
        "              speed, and masked out of the depth). A frame whose rendering and\n"
        "              lifting overrun the period is sent late, not skipped.\n"
        "  folder:DIR  a session folder being written live: DIR/session.json (the session\n"
        "              format without \"frames\", spec/session.md) with its intrinsics and\n"
        "              calibration, OpenPose write_json files DIR/keypoints/N_keypoints.json\n"
        "              and aligned 16-bit depth DIR/depth/N.png (N a frame number). A frame is\n"
        "              taken once both files are complete (closed after writing or renamed\n"
        "              into place; files already there at the start are not, nor hidden\n"
        "              ones, a producer's temporaries), in increasing N; its capture time\n"
        "              is the depth file's modification time. A frame\n"
        "              completed after a later one, one whose other file does not come within\n"
        "              --pair-timeout, and one that does not read are not sent: each is named\n"
        "              on standard error, and the monitor's deadline stops the robot if\n"
        "              frames stop coming. The folder does not record the robot's pose: with\n"
        "              --listen-joints ADDR (where `ssm robot` sends its joint values, its\n"
        "              joints-to option) each frame is lifted with the robot masked out of\n"
        "              its depth at the pose the robot reported nearest to the frame's\n"
        "              capture time, if that report is at most --mask-age away; else (and\n"
        "              without --listen-joints) unmasked.\n"
        "A RealSense camera is not a source itself: `ssm capture` in its live mode (builds\n"
        "with librealsense) writes such a folder while it captures, and an OpenPose beside\n"
        "it must write its keypoints (OpenPose is not part of ssm-kernel).\n"
        "Ends after --frames, at the end of the script (sim), after --idle seconds without\n"
        "a frame (folder), or on SIGINT/SIGTERM; then writes one JSON line of counts:\n"
        "\"frames\" made and handed to the socket, \"not_sent\" of them the socket refused\n"
        "(nobody listening, or the listener's queue full; the monitor names the gap LOST).\n"
        "A datagram the socket took may still be lost on the way (the same LOST).\n"
        "Addresses: udp:127.0.0.1:PORT (loopback only) or unix:PATH.",
        {{"source", "KIND", "sim, or folder:DIR"},
         {"script", "NAME", "sim: wrist, head, workbench or random:SEED (ssm simulate --help)"},
         {"seed", "S", "sim: noise seed (default 1)"},
         {"fps", "F", "sim: camera rate (default 30)"},
         {"loops", "N", "sim: play the script N times (default 1)"},
         {"no-robot-mask", "", "sim: do not mask the pictured robot out of the depth"},
         {"pair-timeout", "MS", "folder: longest wait for a frame's other file (default 1000)"},
         {"idle", "S", "folder: end after S seconds without a frame (default 0: never)"},
         {"listen-joints", "ADDR", "folder: the robot's joint values (from ssm robot's joints-to), for its mask"},
         {"mask-age", "MS",
          "folder: farthest the mask's joint report may be from the frame's capture\n"
          "(default 20: two joint periods)"},
         {"frames", "N", "frames to send (default: the script's length; folder: no limit)"},
         {"log", "FILE",
          "one JSON line per frame handed to the socket: its number (folder: its file\n"
          "stem), capture time, whether the socket took it (and, folder, its persons\n"
          "and, with --listen-joints, the joint report its mask was made at, or null)"},
         {"to", "ADDR", "where the monitor listens"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 success, 1 failure, 2 usage error"};
    return spec;
}

namespace {

// The HUMAN stream to the monitor.
struct FrameSender {
    Address to;
    Socket sock;
    ssm_channel_tx tx{};
    std::vector<uint8_t> msg = std::vector<uint8_t>(SSM_MSG_MAX_BYTES);
    long sent = 0, not_sent = 0;

    FrameSender(const Args& a, const config::CellConfig& cc) : to(address_option(a, "to")), sock(Socket::sender(to)) {
        const ChannelStream hs =
            stream_config(SSM_MSG_HUMAN, kPerceptionId, kMonitorId, cc.kernel->n_human, a, 50, 200, 0);
        if (ssm_channel_tx_init(&tx, &hs.cfg, nullptr) != SSM_OK)
            throw std::runtime_error("kernel refused a validated channel configuration");
    }
    // False when the socket refused the datagram (counted in not_sent).
    bool send(const ssm_human_input& h) {
        size_t len = 0;
        if (ssm_channel_send_human(&tx, &h, monotonic_ns(), msg.data(), msg.size(), &len) != SSM_OK)
            throw std::runtime_error("kernel refused the frame message");
        const bool taken = sock.send_to(to, msg.data(), len);
        ++sent;
        not_sent += taken ? 0 : 1;
        return taken;
    }
};

// --log FILE: written atomically at the end (nothing at FILE before).
std::optional<output::AtomicFile> log_option(const Args& a) {
    if (const auto path = a.get("log"))
        return std::optional<output::AtomicFile>(std::in_place, *path);
    return std::nullopt;
}

void refuse_options(const Args& a, std::initializer_list<const char*> keys, const char* source) {
    for (const char* k : keys)
        if (a.get(k))
            throw UsageError(std::string("--") + k + ": not an option of --source " + source);
}

int perceive_sim(const Args& a, const config::CellConfig& cc, std::ostream& out, std::ostream& err) {
    refuse_options(a, {"pair-timeout", "idle", "listen-joints", "mask-age"}, "sim");
    sim::Script script;
    try {
        script = sim::builtin_script(a.get("script").value_or(""));
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--script: ") + e.what());
    }
    sim::SimParams p;
    p.seed = uint64_t(whole_option(a, "seed", 1, 0, 1L << 40));
    p.fps = double(whole_option(a, "fps", 30, 1, 120));
    p.robot = pipeline::cell_robot(cc);
    const pipeline::ReplaySource src = pipeline::simulated_source(script, p, true);
    pipeline::Perceiver per(src, cc, !a.get("no-robot-mask"));
    const long loops = whole_option(a, "loops", 1, 1, 1000);
    const long frames = whole_option(a, "frames", long(src.frames) * loops, 1, 1L << 30);
    FrameSender fs(a, cc);
    std::optional<output::AtomicFile> log = log_option(a);
    err << "ssm perceive: script " << script.name << ", " << frames << " frames at " << p.fps << " fps to "
        << fs.to.text << "\n";
    catch_stop();
    const int64_t period = int64_t(std::llround(1e9 / p.fps)), t0 = monotonic_ns();
    long late = 0;
    for (long k = 0; k < frames && !g_stop; ++k) {
        sleep_until(t0 + k * period);
        const int64_t capture = monotonic_ns();
        const bool taken = fs.send(per.lift(size_t(k % long(src.frames)), capture));
        late += monotonic_ns() - capture > period ? 1 : 0;
        if (log)
            log->write(json{{"frame", k}, {"capture_ns", capture}, {"sent", taken}}.dump() + "\n");
        if ((k + 1) % 300 == 0)
            err << "ssm perceive: " << (k + 1) << "/" << frames << " frames\n";
    }
    if (log)
        log->commit();
    err << "ssm perceive: " << fs.sent << " frames sent (" << fs.not_sent << " refused by the socket), " << late
        << " took longer than the frame period\n";
    out << json{{"frames", fs.sent}, {"not_sent", fs.not_sent}, {"late", late}}.dump() << "\n";
    return 0;
}

// --listen-joints (REQ-CHN-015): the robot's joint reports, checked by the
// kernel's receiver, kept for the folder source's robot mask.
struct MaskJoints {
    Address at;
    Socket sock;
    std::unique_ptr<ssm_channel_rx> rx = std::make_unique<ssm_channel_rx>();
    pipeline::JointHistory history = pipeline::JointHistory(256);  // 2.56 s of reports at 10 ms
    int64_t max_age_ns = 0;
    long masked = 0, unmasked = 0, not_kept = 0;
    std::vector<uint8_t> buf;

    // The datagrams waiting (at most 64: a flood does not hold the frames up),
    // through the check; the accepted ones kept.
    void drain() {
        for (int k = 0; k < 64; ++k) {
            const auto n = sock.receive(buf, 0);
            if (!n)
                return;
            uint32_t fault = SSM_CHAN_OK;
            if (ssm_channel_receive(rx.get(), buf.data(), *n, monotonic_ns(), &fault) != SSM_OK)
                throw std::runtime_error("kernel refused its own receiver");
            if (fault != SSM_CHAN_OK)
                continue;
            const ssm_joint_input& j = rx->last.joints;
            not_kept += history.add(j.capture_ns, std::vector<double>(j.q, j.q + j.n_joints)) ? 0 : 1;
        }
    }
    json counts() const {
        return {
            {"masked", masked}, {"unmasked", unmasked}, {"joints", counts_json(*rx)}, {"joints_not_kept", not_kept}};
    }
};

std::optional<MaskJoints> mask_joints(const Args& a, const config::CellConfig& cc, const pipeline::Perceiver& per,
                                      const Address& to) {
    if (!a.get("listen-joints")) {
        if (a.get("mask-age"))
            throw UsageError("--mask-age: needs --listen-joints ADDR");
        return std::nullopt;
    }
    // cmd_perceive has refused a cell without joint values, so cc.chain is set.
    if (const std::string j = per.joint_not_in_chain(); !j.empty())
        throw UsageError("--listen-joints: the cell's chain does not have its robot's joint " + j +
                         ", so the robot's pose cannot be made from its joint reports");
    const Address at = address_option(a, "listen-joints");
    own_address("listen-joints", at, {{"to", &to}});
    MaskJoints m{at, Socket::bind(at)};
    m.max_age_ns = int64_t(whole_option(a, "mask-age", 20, 0, 10000)) * 1000000;
    const double age_ms = data_age_ms(cc);
    const ChannelStream js =
        stream_config(SSM_MSG_JOINTS, kRobotId, kPerceptionId, cc.chain->n_joints, a, 50, age_ms, 0);
    if (ssm_channel_rx_init(m.rx.get(), &js.cfg, monotonic_ns(), nullptr) != SSM_OK)
        throw std::runtime_error("kernel refused a validated channel configuration");
    return m;
}

// A --log line of the folder source: the frame, whether the socket took it,
// its persons and (--listen-joints) the report its mask was made at.
std::string folder_log_line(const pipeline::LiveFrame& f, bool taken, const pipeline::Perceiver& per,
                            const std::optional<MaskJoints>& mj,
                            const std::optional<std::pair<int64_t, std::vector<double>>>& pose) {
    json line{{"stem", f.stem},
              {"capture_ns", f.capture_ns},
              {"sent", taken},
              {"persons", json::parse(per.last_line())["persons"]}};
    if (mj)
        line["mask"] = pose ? json{{"capture_ns", pose->first}, {"q", pose->second}} : json(nullptr);
    return line.dump();
}

// The folder source's last line: what was sent and what was passed over.
void report_folder(const pipeline::LiveCounts& c, const FrameSender& fs, long unreadable, int64_t oldest_ms,
                   const std::optional<MaskJoints>& mj, std::ostream& out, std::ostream& err) {
    json counts = {{"frames", fs.sent},
                   {"not_sent", fs.not_sent},
                   {"unreadable", unreadable},
                   {"out_of_order", c.out_of_order},
                   {"unpaired", c.unpaired},
                   {"ignored", c.ignored},
                   {"max_age_at_send_ms", oldest_ms}};
    if (mj)
        counts["mask"] = mj->counts();
    err << "ssm perceive: " << fs.sent << " frames sent; " << counts.dump() << "\n";
    out << counts.dump() << "\n";
}

// Implements: REQ-CHN-014, REQ-CHN-015
int perceive_folder(const Args& a, const config::CellConfig& cc, const std::string& dir, std::ostream& out,
                    std::ostream& err) {
    refuse_options(a, {"script", "seed", "fps", "loops", "no-robot-mask"}, "folder:DIR");  // the mask: --listen-joints
    const perception::Session meta = perception::load_live_session(dir);
    auto found = std::make_shared<std::vector<pipeline::LiveFrame>>();
    const pipeline::ReplaySource src = pipeline::live_source(meta, found);
    pipeline::Perceiver per(src, cc, a.get("listen-joints").has_value());
    const long limit = whole_option(a, "frames", 0, 0, 1L << 30);
    const int64_t idle_ns = int64_t(whole_option(a, "idle", 0, 0, 86400)) * 1000000000;
    pipeline::LiveFolder folder(dir, int64_t(whole_option(a, "pair-timeout", 1000, 1, 60000)) * 1000000);
    FrameSender fs(a, cc);
    std::optional<MaskJoints> mj = mask_joints(a, cc, per, fs.to);
    std::optional<output::AtomicFile> log = log_option(a);
    err << "ssm perceive: watching " << dir << "/keypoints and " << dir << "/depth, frames to " << fs.to.text
        << (mj ? ", the robot's joints on " + mj->at.text + " for its mask" : std::string(", no robot mask")) << "\n";
    catch_stop();
    long unreadable = 0;
    int64_t last_frame = monotonic_ns(), oldest_ms = 0;
    std::vector<std::string> notes;
    while (!g_stop && (limit == 0 || fs.sent < limit) && (idle_ns == 0 || monotonic_ns() - last_frame < idle_ns)) {
        const auto f = folder.next(mj ? 10 : 50, notes);  // a wait shorter than ten joint periods (a Unix queue)
        for (const std::string& n : notes)
            err << "ssm perceive: " << n << "\n";
        notes.clear();
        if (mj)
            mj->drain();
        if (!f)
            continue;
        last_frame = monotonic_ns();
        found->assign(1, *f);  // only the frame being lifted: a long run does not grow
        // What reading the two files throws (the file named) skips the frame; anything else is a defect.
        const auto skip = [&](const std::exception& e) {
            ++unreadable;
            err << "ssm perceive: frame " << f->stem << " not sent: " << e.what() << "\n";
        };
        const ssm_human_input* h = nullptr;
        const auto pose = mj ? mj->history.nearest(f->capture_ns, mj->max_age_ns) : std::nullopt;
        try {
            h = &per.lift(0, f->capture_ns, pose ? &pose->second : nullptr);
        } catch (const perception::PoseError& e) {
            skip(e);
        } catch (const perception::CameraError& e) {
            skip(e);
        } catch (const ssm::json::InputError& e) {
            skip(e);
        }
        if (!h)
            continue;
        const bool taken = fs.send(*h);
        oldest_ms = std::max(oldest_ms, (monotonic_ns() - f->capture_ns) / 1000000);
        if (mj)
            ++(pose ? mj->masked : mj->unmasked);
        if (log)
            log->write(folder_log_line(*f, taken, per, mj, pose) + "\n");
    }
    if (log)
        log->commit();
    report_folder(folder.counts(), fs, unreadable, oldest_ms, mj, out, err);
    return 0;
}

}  // namespace

// Implements: REQ-CHN-010
int cmd_perceive(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, perceive_spec());
    if (a.help) {
        out << help_text(perceive_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected CONFIG (see --help)");
    const std::string source = a.get("source").value_or("");
    if (source != "sim" && (source.rfind("folder:", 0) != 0 || source.size() == 7))
        throw UsageError("--source: '" + source + "': expected sim or folder:DIR");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    need_chain(cc);  // its frames carry the robot's joint values (the monitor needs them)
    if (source == "sim")
        return perceive_sim(a, cc, out, err);
    return perceive_folder(a, cc, source.substr(7), out, err);
}

}  // namespace ssm::cli
