// Timestamped joint angles (encoder logs) in CSV or JSON lines, for replay.
// CSV: a header "t,<joint>,<joint>,..." then one row per sample (s, rad/m).
// JSON lines: {"t": s, "joints": {"<joint>": value, ...}} per line.
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace ssm::robots {

struct JointLogError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct JointLog {
    std::vector<std::string> joints;     // column order
    std::vector<double> t;               // s, non-decreasing
    std::vector<std::vector<double>> q;  // q[sample][joint]
};

// By extension: .csv or .jsonl/.ndjson. Errors: "FILE:LINE: what".
JointLog read_joint_log(const std::string& path);
// Writes atomically (temporary file, then rename): nothing half-written. A
// .csv log whose joint name would not read back as itself (a comma, white
// space at either end) is refused (JointLogError) before anything is written.
void write_joint_log(const std::string& path, const JointLog& log);
// One JSON line for sample k (the joint-line protocol of the robot side).
std::string joint_line(const JointLog& log, size_t k);

}  // namespace ssm::robots
