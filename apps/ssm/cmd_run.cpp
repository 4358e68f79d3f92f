// `ssm run CELL --source sim --script NAME`: the online pipeline's three
// processes (ssm monitor --listen, ssm robot, ssm perceive) started together
// on Unix datagram sockets, with a live status line (spec/channel.md).
// Implements: REQ-CHN-012
// SPDX-License-Identifier: Apache-2.0
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "online.hpp"

namespace ssm::cli {
using nlohmann::json;
namespace fs = std::filesystem;

const CommandSpec& run_spec() {
    static const CommandSpec spec{
        "run",
        "CONFIG --source sim --script NAME",
        "The online pipeline in one command (spec/channel.md): starts the online `ssm monitor`,\n"
        "`ssm robot` and `ssm perceive` as three processes joined by the safety\n"
        "channel on Unix datagram sockets in a fresh folder (the frames and the joint values\n"
        "on sockets of their own at the monitor), and shows a live status line on\n"
        "standard error: the time, the mode and speed, the deciding pair and its distance,\n"
        "the perception latency (capture to the monitor's receipt) and any channel fault.\n"
        "It ends when the script has played (--loops times), or on Ctrl-C (SIGINT) or\n"
        "SIGTERM: perceive stops first, then the monitor (its last decision is STOP), then the\n"
        "robot, which commands speed 0. The logs (monitor.jsonl, robot.jsonl,\n"
        "robot_stats.json and each process's standard error) stay in --out, or in the\n"
        "folder named at the start. Prints the robot's latency summary at the end.\n"
        "A cell without joint values (robot.chain or robot.urdf) is refused before anything\n"
        "starts. If one of the three fails (refuses an argument, or ends while the script\n"
        "plays), the others are stopped in the same order and the run fails, naming it with\n"
        "its exit code and the last line of its standard error.",
        {{"source", "KIND", "sim (the only source)"},
         {"script", "NAME", "wrist, head, workbench or random:SEED"},
         {"seed", "S", "noise seed (default 1)"},
         {"fps", "F", "camera rate (default 30)"},
         {"loops", "N", "play the script N times (default 1)"},
         {"out", "DIR", "where the logs go (a new folder; default: a fresh one under /tmp)"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 success (all three ended well), 1 failure, 2 usage error (also one of the three's)"};
    return spec;
}

namespace {

volatile sig_atomic_t g_run_stop = 0;
extern "C" void on_run_stop(int) { g_run_stop = 1; }

std::string self_exe() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw std::runtime_error("cannot find the ssm executable (/proc/self/exe): " + ec.message());
    return p.string();
}

// Starts `ssm ARGS` with its standard output to out_fd and its standard error to err_file.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, int out_fd, const std::string& err_file) {
    std::vector<char*> argv;
    std::vector<std::string> all = {"ssm"};
    all.insert(all.end(), args.begin(), args.end());
    for (std::string& a : all)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0)
        throw std::runtime_error(std::string("cannot start a process: ") + std::strerror(errno));
    if (pid == 0) {
        // REQ-CHN-012: if ssm run dies (even by SIGKILL), each child gets SIGINT and ends as on
        // Ctrl-C (the robot at speed 0); a parent already gone before this line: end now.
        if (prctl(PR_SET_PDEATHSIG, SIGINT) != 0 || getppid() != parent)
            _exit(127);
        const int e = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (e >= 0)
            dup2(e, 2);
        dup2(out_fd, 1);
        signal(SIGINT, SIG_DFL);
        execv(exe.c_str(), argv.data());
        _exit(127);
    }
    return pid;
}

int exit_code(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st); }

// One of the three: its exit code once it has ended (-1 while it runs).
struct Child {
    const char* name;
    pid_t pid;
    std::string err_file;
    int rc = -1;

    bool ended() {
        int st = 0;
        if (rc < 0 && waitpid(pid, &st, WNOHANG) == pid)
            rc = exit_code(st);
        return rc >= 0;
    }
    int wait() {
        int st = 0;
        while (rc < 0) {
            const pid_t w = waitpid(pid, &st, 0);
            if (w == pid)
                rc = exit_code(st);
            else if (errno != EINTR)
                throw std::runtime_error(std::string("cannot wait for ssm ") + name + ": " + std::strerror(errno));
        }
        return rc;
    }
    void stop() {
        if (rc < 0)
            kill(pid, SIGINT);
    }
    // The last line it wrote to its standard error (its error message, when it refused).
    std::string last_error() const {
        std::ifstream in(err_file);
        std::string line, last;
        while (std::getline(in, line))
            if (!line.empty())
                last = line;
        return last;
    }
};

// A field of a decision line as text ("?" when absent or not a string / number).
std::string text_of(const json& j, const char* k) {
    if (!j.is_object() || !j.contains(k))
        return "?";
    const json& v = j[k];
    if (v.is_string())
        return v.get<std::string>();
    if (v.is_number()) {
        std::ostringstream s;
        s.setf(std::ios::fixed);
        s.precision(2);
        s << v.get<double>();
        return s.str();
    }
    return "?";
}

std::string status_of(const json& d, double t) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(1);
    s << "t " << t << " s  " << text_of(d, "mode") << "  speed " << text_of(d, "speed");
    if (d.contains("pair") && d["pair"].is_object())
        s << "  " << text_of(d["pair"], "human") << "/" << text_of(d["pair"], "robot") << " " << text_of(d, "distance")
          << " m";
    if (d.contains("capture_ns") && d["capture_ns"].is_number() && d.contains("now_ns") && d["now_ns"].is_number())
        s << "  latency " << std::lround(double(d["now_ns"].get<int64_t>() - d["capture_ns"].get<int64_t>()) * 1e-6)
          << " ms";
    if (d.contains("channel") && d["channel"].is_object()) {
        const std::string h = d["channel"].value("human", json::array()).dump(),
                          r = d["channel"].value("robot", json::array()).dump();
        if (h != "[]" || r != "[]")
            s << "  channel " << h << r;
    }
    return s.str();
}

// Reads the monitor's decision lines (a pipe), keeps the last, shows it twice a second.
struct StatusLine {
    int fd;
    std::string buf;
    json last;
    int64_t t0 = 0, shown = 0;
    std::ofstream log;

    void pump(std::ostream& err, int wait_ms) {
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, wait_ms) > 0) {
            char chunk[65536];
            const ssize_t n = read(fd, chunk, sizeof chunk);
            if (n > 0)
                buf.append(chunk, size_t(n));
        }
        for (size_t nl; (nl = buf.find('\n')) != std::string::npos; buf.erase(0, nl + 1)) {
            log << buf.substr(0, nl + 1);
            try {
                last = json::parse(buf.substr(0, nl));
            } catch (const json::exception&) {
            }
        }
        const int64_t now =
            std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
                .count();
        if (!last.is_null() && now - shown >= 500) {
            try {
                err << "\r" << status_of(last, double(now - t0) * 1e-3) << "\x1b[K" << std::flush;
            } catch (const json::exception&) {  // a line of another shape: no status this time
            }
            shown = now;
        }
    }
};

// The last lines of `ssm run`: how it ended, and each process that failed
// with its exit code and last error line. 0 when all three ended well, 2
// when one refused its arguments (a usage error), 1 otherwise.
int report_end(const Child& p, const Child& m, const Child& r, const Child* early, const std::string& dir,
               std::ostream& err) {
    int code = early ? 1 : 0;
    for (const Child* c : {&p, &m, &r})
        if (c->rc != 0) {
            err << "ssm run: ssm " << c->name << " ended with exit " << c->rc << "; the last line of " << c->name
                << ".err: " << c->last_error() << "\n";
            code = c->rc == 2 ? 2 : std::max(code, 1);
        }
    const std::string how = g_run_stop ? "stopped by signal"
                            : early    ? std::string("ssm ") + early->name + " ended while the script played"
                            : p.rc     ? std::string("ssm perceive failed")
                                       : std::string("script done");
    err << "ssm run: " << how << "; the robot stopped (exit " << r.rc << "); logs in " << dir << "\n";
    return code;
}

int run_three(const Args& a, const std::string& cell, const std::string& dir, std::ostream& out, std::ostream& err) {
    // The joint messages have a socket of their own at the monitor, so that
    // they never fill the queue the frames arrive on.
    const std::string exe = self_exe(), mon = "unix:" + dir + "/monitor.sock",
                      joints = "unix:" + dir + "/monitor_joints.sock", rob = "unix:" + dir + "/robot.sock";
    int pipe_fd[2];
    if (pipe2(pipe_fd, O_CLOEXEC) != 0)
        throw std::runtime_error(std::string("cannot make a pipe: ") + std::strerror(errno));
    const int robot_out = open((dir + "/robot.jsonl").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644),
              perceive_out = open((dir + "/perceive.json").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    err << "ssm run: logs in " << dir << "\n";
    on_stop_signals(on_run_stop);  // g_run_stop: the three are then stopped in order
    Child m{"monitor",
            spawn(exe, {"monitor", cell, "--listen", mon, "--listen-joints", joints, "--decisions-to", rob}, pipe_fd[1],
                  dir + "/monitor.err"),
            dir + "/monitor.err"};
    Child r{"robot",
            spawn(exe, {"robot", cell, "--listen", rob, "--monitor", joints, "--stats", dir + "/robot_stats.json"},
                  robot_out, dir + "/robot.err"),
            dir + "/robot.err"};
    close(pipe_fd[1]);
    StatusLine status{pipe_fd[0]};
    status.log.open(dir + "/monitor.jsonl");
    status.t0 =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count();
    status.pump(err, 500);  // the monitor and the robot are up before the first frame
    std::vector<std::string> pargs = {"perceive", cell, "--source", "sim", "--script", *a.get("script"), "--to", mon};
    for (const char* k : {"seed", "fps", "loops"})
        if (a.get(k)) {
            pargs.push_back(std::string("--") + k);
            pargs.push_back(*a.get(k));
        }
    Child p{"perceive", spawn(exe, pargs, perceive_out, dir + "/perceive.err"), dir + "/perceive.err"};
    const Child* early = nullptr;  // the monitor or the robot, ended while perception ran
    try {
        while (!g_run_stop && !p.ended() && !early) {
            status.pump(err, 100);
            early = m.ended() ? &m : r.ended() ? &r : nullptr;
        }
    } catch (...) {
        g_run_stop = 1;  // stop the three in order below whatever went wrong here
    }
    // Stop in order: perception, then the monitor (a last STOP), then the robot (speed 0).
    p.stop();
    p.wait();
    m.stop();
    while (!m.ended())
        status.pump(err, 50);
    r.stop();
    r.wait();
    close(robot_out);
    close(perceive_out);
    err << "\n";
    std::ifstream stats(dir + "/robot_stats.json");
    std::stringstream ss;
    ss << stats.rdbuf();
    out << (ss.str().empty() ? std::string("{}\n") : ss.str());
    return report_end(p, m, r, early, dir, err);
}

}  // namespace

// Implements: REQ-CHN-012
int cmd_run(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, run_spec());
    if (a.help) {
        out << help_text(run_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected CONFIG (see --help)");
    if (a.get("source").value_or("") != "sim")
        throw UsageError("--source: '" + a.get("source").value_or("") + "': only 'sim' is implemented");
    if (!a.get("script"))
        throw UsageError("--script NAME is required (wrist, head, workbench, random:SEED)");
    const std::string cell = a.positional[0];
    need_chain(load_locked(cell, a, err));  // refuse a bad cell before anything starts
    std::string dir = a.get("out").value_or("");
    if (dir.empty()) {
        char tmpl[] = "/tmp/ssm_run_XXXXXX";
        if (!mkdtemp(tmpl))
            throw std::runtime_error(std::string("cannot make a folder under /tmp: ") + std::strerror(errno));
        dir = tmpl;
    } else if (!fs::create_directory(dir)) {
        throw UsageError("--out " + dir + ": exists already (give a new folder)");
    }
    return run_three(a, cell, dir, out, err);
}

}  // namespace ssm::cli
