// The `ssm` command: shared option handling. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"

namespace ssm::cli {

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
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
// `value_options`: options that take a value; `flags`: options without.
Args parse_args(int argc, char** argv, int first, const std::vector<std::string>& value_options,
                const std::vector<std::string>& flags);

// The whole-number value of option `key` in lo..hi, or `def` when absent;
// throws UsageError naming the option and the value.
long whole_option(const Args& a, const std::string& key, long def, long lo, long hi);

// Loads CONFIG, prints "config: FILE sha256:HASH" to `log`, enforces
// --expect-hash (REQ-CFG-006). Throws ConfigError or UsageError.
config::CellConfig load_locked(const std::string& path, const Args& a, std::ostream& log);

int cmd_matrix(int argc, char** argv, std::ostream& out, std::ostream& err);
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
