// The `ssm` command: shared option handling. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"
#include "ssm/pipeline/errors.hpp"

namespace ssm::cli {

// A bad command line. Like a pipeline RequestError it exits with 2.
struct UsageError : pipeline::RequestError {
    using pipeline::RequestError::RequestError;
};

// Parsed arguments: positionals and --key value / --flag options.
struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> options;
    bool help = false;
    std::optional<std::string> get(const std::string& k) const {
        auto it = options.find(k);
        return it == options.end() ? std::nullopt : std::optional<std::string>(it->second);
    }
};
// One option of a command: its name (without --), the metavariable of its
// value (empty: a flag without value) and its help line.
// `dash`: the value "-" means standard output (or input); any other option
// refuses "-" rather than create a file of that name.
struct Option {
    std::string name, metavar, help;
    bool dash = false;
};
// A command's definition: the parser accepts exactly `options` (and --help),
// and --help is generated from the same table (REQ-CLI-007).
struct CommandSpec {
    std::string name;         // "matrix"
    std::string synopsis;     // positional arguments and required options, e.g. "CONFIG [FRAMES]"
    std::string description;  // paragraphs without the option list
    std::vector<Option> options;
    std::string exit_status = "0 success, 1 failure, 2 usage error";
    int dash_positional = -1;  // the positional argument (index) that may be "-" for standard input
};
// Strict (REQ-CLI-010): an unknown option, an option given twice, a flag with
// a value or a value option without one is a UsageError; "--" ends the
// options (everything after it is positional); "-" is accepted only where the
// table says it means standard input or output.
Args parse_args(int argc, char** argv, int first, const CommandSpec& spec);
// usage line, description, one line per option, -h/--help, exit status.
std::string help_text(const CommandSpec& spec);
// Every command's definition (for tests: help and parser agree).
std::vector<const CommandSpec*> command_specs();

// The whole-number value of option `key` in lo..hi, or `def` when absent;
// throws UsageError naming the option and the value.
long whole_option(const Args& a, const std::string& key, long def, long lo, long hi);

// The decimal value of option `key` (the whole value, as json::decimal reads
// it: no hexadecimal, inf, nan or trailing characters), or nullopt when
// absent; throws UsageError naming the option and the value.
std::optional<double> decimal_option(const Args& a, const std::string& key);
// SIGINT and SIGTERM call `handler` (no SA_RESTART: a wait returns at once
// with EINTR, so a loop sees the flag its handler sets).
void on_stop_signals(void (*handler)(int));

// Loads CONFIG, prints "config: FILE sha256:HASH" to `log`, enforces
// --expect-hash (REQ-CFG-006). Throws ConfigError or UsageError.
config::CellConfig load_locked(const std::string& path, const Args& a, std::ostream& log);

const CommandSpec& matrix_spec();
const CommandSpec& iso_spec();
const CommandSpec& calibrate_spec();
const CommandSpec& lift_spec();
const CommandSpec& monitor_spec();
const CommandSpec& verify_spec();
const CommandSpec& replay_spec();
const CommandSpec& simulate_spec();
const CommandSpec& compensate_spec();
const CommandSpec& evidence_spec();
const CommandSpec& capture_spec();
const CommandSpec& perceive_spec();
const CommandSpec& robot_spec();
const CommandSpec& run_spec();
int cmd_matrix(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_perceive(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_robot(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_run(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_monitor(int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err);
int cmd_iso(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_calibrate(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_lift(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_verify(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_simulate(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_replay(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_compensate(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_evidence(int argc, char** argv, std::ostream& out, std::ostream& err);
int cmd_capture(int argc, char** argv, std::ostream& out, std::ostream& err);
int run(int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace ssm::cli
