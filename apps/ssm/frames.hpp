// Frame lines (`ssm monitor` input) and decision lines (its output).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"

namespace ssm::cli {

struct Frame {
    double t = 0;  // human capture time, s
    int64_t human_ns = 0, robot_ns = 0, now_ns = 0;
    std::unique_ptr<ssm_human_input> human = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_robot_input> robot = std::make_unique<ssm_robot_input>();
    std::unique_ptr<ssm_joint_input> joints = std::make_unique<ssm_joint_input>();
    bool use_joints = false;  // "robot": {"joints": {...}}: keypoints by the kernel's FK
};

// Parses one frame line. On a malformed line returns false and sets `problem`
// (and `t` when it could be read).
bool parse_frame(const std::string& line, const config::CellConfig& cc, Frame& f, std::string& problem,
                 std::optional<double>& t);

// One frame line through the kernel: a line that parses is stepped as it is;
// a malformed one steps the kernel with an input it must refuse (too many
// persons), so that STOP comes from the kernel's own fault and restart policy.
// `last_now_ns` carries the latest accepted time between calls.
struct LineResult {
    ssm_decision decision;
    std::string problem;      // empty when the line parsed
    std::optional<double> t;  // the frame's t when it could be read
};
LineResult step_line(ssm_monitor& mon, const config::CellConfig& cc, const std::string& line, Frame& scratch,
                     int64_t& last_now_ns);

// One decision line (no trailing newline).
std::string decision_line(const ssm_decision& d, const config::CellConfig& cc, std::optional<double> t,
                          const std::string& problem, std::optional<long> frame_index);

// Seconds to monotonic nanoseconds; false when not representable.
bool seconds_to_ns(double s, int64_t& ns);

}  // namespace ssm::cli
