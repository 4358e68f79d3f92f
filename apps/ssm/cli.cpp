// Implements: REQ-CLI-003, REQ-CFG-006, REQ-CLI-007, REQ-CLI-010, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include "cli.hpp"
#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iostream>

namespace ssm::cli {

Args parse_args(int argc, char** argv, int first, const CommandSpec& spec) {
    Args a;
    bool options_end = false;
    // Arguments are quoted in messages and written into records (JSON, HTML, tables): each
    // must be text, so none can break a message line or a record (spec/inputs.md rule 7).
    for (int i = first; i < argc; ++i)
        if (!ssm::json::is_text(argv[i]))
            throw UsageError("argument " + std::to_string(i - first + 1) + " '" + ssm::json::show_text(argv[i]) +
                             "' is not text (UTF-8 without control characters)");
    for (int i = first; i < argc; ++i) {
        const std::string s = argv[i];
        if (options_end || s == "-" || s.empty() || s[0] != '-') {
            if (s == "-" && int(a.positional.size()) != spec.dash_positional)
                throw UsageError("'-' (standard input) is not accepted as argument " +
                                 std::to_string(a.positional.size() + 1) + " (see --help)");
            a.positional.push_back(s);
            continue;
        }
        if (s == "--") {
            options_end = true;
            continue;
        }
        if (s == "-h" || s == "--help") {
            a.help = true;
            continue;
        }
        if (s.rfind("--", 0) != 0)
            throw UsageError("unknown option " + s + " (options are --name; see --help)");
        std::string key = s.substr(2), val;
        const auto eq = key.find('=');
        const bool has_eq = eq != std::string::npos;
        if (has_eq) {
            val = key.substr(eq + 1);
            key = key.substr(0, eq);
        }
        const auto o =
            std::find_if(spec.options.begin(), spec.options.end(), [&](const Option& x) { return x.name == key; });
        if (o == spec.options.end())
            throw UsageError("unknown option --" + key + " (see --help)");
        if (a.options.count(key))
            throw UsageError("option --" + key + " given twice");
        if (o->metavar.empty()) {
            if (has_eq)
                throw UsageError("option --" + key + " takes no value");
            a.options[key] = "1";
            continue;
        }
        if (!has_eq) {
            if (i + 1 >= argc)
                throw UsageError("option --" + key + " needs a value");
            val = argv[++i];
        }
        if (val == "-" && !o->dash)
            throw UsageError("option --" + key + ": '-' (standard input or output) is not accepted here");
        a.options[key] = val;
    }
    return a;
}

std::vector<const CommandSpec*> command_specs() {
    return {&matrix_spec(),  &iso_spec(),      &calibrate_spec(), &lift_spec(),       &monitor_spec(),
            &verify_spec(),  &replay_spec(),   &simulate_spec(),  &compensate_spec(), &evidence_spec(),
            &capture_spec(), &perceive_spec(), &robot_spec(),     &run_spec()};
}

std::string help_text(const CommandSpec& spec) {
    std::string h = "usage: ssm " + spec.name + (spec.synopsis.empty() ? "" : " " + spec.synopsis) +
                    (spec.options.empty() ? "" : " [options]") + "\n\n" + spec.description;
    if (!h.empty() && h.back() != '\n')
        h += "\n";
    std::vector<std::pair<std::string, std::string>> rows;
    for (const Option& o : spec.options)
        rows.emplace_back("--" + o.name + (o.metavar.empty() ? "" : " " + o.metavar),
                          o.help + (o.dash ? " ('-': standard output)" : ""));
    rows.emplace_back("-h, --help", "this text");
    size_t w = 0;
    for (const auto& r : rows)
        w = std::max(w, r.first.size());
    h += "\nOptions:\n";
    for (const auto& [left, right] : rows) {
        std::string pad(w + 2 - left.size(), ' ');
        // Continuation lines of a multi-line help text line up under its first line.
        std::string text;
        for (char c : right)
            text += c == '\n' ? "\n" + std::string(w + 4, ' ') : std::string(1, c);
        h += "  " + left + pad + text + "\n";
    }
    h += "\nOptions are given once each; \"--\" ends them.\n";
    h += "Exit status: " + spec.exit_status + ".\n";
    return h;
}

config::CellConfig load_locked(const std::string& path, const Args& a, std::ostream& log) {
    config::CellConfig cc = config::load_cell_config(path);
    log << "config: " << path << " sha256:" << cc.hash << "\n";
    if (auto want = a.get("expect-hash")) {
        std::string w = *want;
        if (w.rfind("sha256:", 0) == 0)
            w = w.substr(7);
        if (w != cc.hash) {
            throw UsageError("configuration lock: " + path + " has sha256:" + cc.hash + ", expected sha256:" + w +
                             "; refusing to run");
        }
    }
    return cc;
}

namespace {
const char* kUsage =
    "usage: ssm <command> [options]\n"
    "\n"
    "Speed and separation monitoring kernel (ISO/TS 15066), after Svarny, Straka\n"
    "and Hoffmann. Commands:\n"
    "  matrix CONFIG [--format table|json|csv|markdown]   separation matrices S_g, S_d, S_d_red\n"
    "  monitor CONFIG [FRAMES]                           the kernel on a stream of JSON frames\n"
    "          (or CONFIG --listen ADDR --decisions-to ADDR: the online monitor on the safety channel)\n"
    "  perceive CONFIG --source sim --script NAME --to ADDR  online: the simulated camera, lifted frames\n"
    "          (or --source folder:DIR: a session folder written live by a camera and OpenPose)\n"
    "  robot CONFIG --listen ADDR --monitor ADDR         online: the simulated robot under the decisions\n"
    "  run CONFIG --source sim --script NAME             online: the three processes, with a live status line\n"
    "  iso CONFIG                                        ISO/TS 15066 term audit of S_p\n"
    "  calibrate PAIRS [--out FILE]                      camera-to-robot transform from point pairs\n"
    "  lift SESSION [--out FILE]                         a recorded session to 3D frame lines\n"
    "  verify CONFIG [--cases N] [--seed S] [--junit F]  checks this build keeps the guarantees on this cell\n"
    "  simulate --script NAME --out DIR                  a synthetic RGB-D session (capsule human, Nao)\n"
    "  replay SESSION --config CONFIG --out DIR          the whole pipeline on a session: decisions, plots\n"
    "  compensate (--human | --robot NAME | --cell CONFIG)  compensation coefficients from geometry\n"
    "  capture --out SESSION --calibration FILE          live RealSense capture (builds with librealsense2)\n"
    "  evidence CONFIG --out DIR [--quick]               certification evidence: report.html + index.json\n"
    "  version                                           kernel and ABI version\n"
    "\n"
    "Every command takes --help. Commands that read a cell configuration (matrix, monitor,\n"
    "iso, verify, replay, compensate --cell, evidence, perceive, robot, run) take --expect-hash HASH and refuse\n"
    "any other configuration. Exit status: 0 success, 1 failure, 2 usage error.\n";
}  // namespace

long whole_option(const Args& a, const std::string& key, long def, long lo, long hi) {
    const auto v = a.get(key);
    if (!v)
        return def;
    char* end = nullptr;
    errno = 0;
    const long x = std::strtol(v->c_str(), &end, 10);
    // Digits only, after an optional '-' (strtol also takes white space and '+').
    const bool digits = v->find_first_not_of("0123456789", v->compare(0, 1, "-") == 0 ? 1 : 0) == std::string::npos;
    if (v->empty() || !digits || *end != '\0' || errno != 0 || x < lo || x > hi)
        throw UsageError("--" + key + ": '" + *v + "' must be a whole number in " + std::to_string(lo) + ".." +
                         std::to_string(hi));
    return x;
}

std::optional<double> decimal_option(const Args& a, const std::string& key) {
    const auto v = a.get(key);
    if (!v)
        return std::nullopt;
    const std::optional<double> x = ssm::json::decimal(*v);
    if (!x)
        throw UsageError("--" + key + ": '" + *v + "' is not a number");
    return x;
}

void on_stop_signals(void (*handler)(int)) {
    struct sigaction sa {};
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

int dispatch(const std::string& cmd, int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err);

int run(int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err) {
    if (argc < 2) {
        err << kUsage;
        return 2;
    }
    const std::string cmd = argv[1];
    try {
        if (cmd == "-h" || cmd == "--help" || cmd == "help") {
            out << kUsage;
            return 0;
        }
        if (cmd == "version" || cmd == "--version") {
            out << "ssm " << ssm_version_string() << " (kernel ABI " << ssm_abi_version() << ", " << ssm_kernel_isa()
                << ")\n";
            return 0;
        }
        const int rc = dispatch(cmd, argc, argv, in, out, err);
        // A result on standard output that could not be written whole is a failure (REQ-OUT-003).
        output::check_written(out, "standard output");
        return rc;
    } catch (const pipeline::RequestError& e) {  // UsageError included
        err << "ssm " << cmd << ": " << e.what() << "\n";
        return 2;
    } catch (const config::ConfigError& e) {
        err << "ssm " << cmd << ": " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        err << "ssm " << cmd << ": " << e.what() << "\n";
        return 1;
    }
}

int dispatch(const std::string& cmd, int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err) {
    if (cmd == "matrix")
        return cmd_matrix(argc, argv, out, err);
    if (cmd == "monitor")
        return cmd_monitor(argc, argv, in, out, err);
    if (cmd == "iso")
        return cmd_iso(argc, argv, out, err);
    if (cmd == "calibrate")
        return cmd_calibrate(argc, argv, out, err);
    if (cmd == "lift")
        return cmd_lift(argc, argv, out, err);
    if (cmd == "verify")
        return cmd_verify(argc, argv, out, err);
    if (cmd == "simulate")
        return cmd_simulate(argc, argv, out, err);
    if (cmd == "replay")
        return cmd_replay(argc, argv, out, err);
    if (cmd == "compensate")
        return cmd_compensate(argc, argv, out, err);
    if (cmd == "evidence")
        return cmd_evidence(argc, argv, out, err);
    if (cmd == "capture")
        return cmd_capture(argc, argv, out, err);
    if (cmd == "perceive")
        return cmd_perceive(argc, argv, out, err);
    if (cmd == "robot")
        return cmd_robot(argc, argv, out, err);
    if (cmd == "run")
        return cmd_run(argc, argv, out, err);
    err << "ssm: unknown command '" << ssm::json::show_text(cmd) << "'\n" << kUsage;
    return 2;
}

}  // namespace ssm::cli
