// `ssm verify`: checks that a cell configuration keeps the guarantees on the
// user's own cell and build. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"

namespace ssm::verify {

struct CheckResult {
    std::string name;
    std::string status;  // PASS, FAIL or SKIP
    size_t cases = 0;
    uint64_t seed = 0;
    std::string message;
    std::string counterexample;  // an ssm monitor frame line, where one applies
    double seconds = 0;
};

// The decision under test: the step's data mode (raw_mode) and faults of a
// fresh monitor on one scene. The default is the linked kernel.
struct Outcome {
    uint32_t raw_mode;
    uint32_t faults;
    double speed_fraction;  // the data's own under the iso15066 policy (no hysteresis, no hold)
};
using DecideFn = std::function<Outcome(const ssm_config&, const ssm_human_input&, const ssm_robot_input&)>;
Outcome kernel_decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r);

std::vector<CheckResult> run_verify(const config::CellConfig& cc, size_t cases, uint64_t seed, const DecideFn& decide,
                                    std::ostream& progress);
// JUnit XML of the results; the suite's properties name the configuration and its hash.
std::string junit_xml(const std::vector<CheckResult>& results, const std::string& config = "",
                      const std::string& config_hash = "");

}  // namespace ssm::verify
