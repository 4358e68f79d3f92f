// Frame lines (`ssm monitor` input) and decision lines (its output).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"

namespace ssm::pipeline {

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

// A line that is no frame (too long, unreadable): steps the kernel with an
// input it must refuse, as for a malformed line; `problem` says why.
LineResult step_bad(ssm_monitor& mon, const config::CellConfig& cc, const std::string& problem, Frame& scratch,
                    int64_t& last_now_ns);

// No frame arrived (the deadline passed, or the input ended): steps the kernel
// with the last frame's data at the time of the last line plus the wall time
// since, but at least past the maximum data age, so the kernel's own
// stale-data faults give STOP and its resume and restart rules apply to the
// frames that follow. `last_ok` says whether `scratch` holds the last frame
// that parsed; otherwise the refused input of step_bad is used.
LineResult step_stale(ssm_monitor& mon, const config::CellConfig& cc, const std::string& problem, Frame& scratch,
                      bool last_ok, int64_t line_now_ns, int64_t elapsed_ns, int64_t& last_now_ns);

// One decision line (no trailing newline). A "problem" marks the frame fault
// FRAME unless `frame_fault` is false (a missing frame is no bad frame).
std::string decision_line(const ssm_decision& d, const config::CellConfig& cc, std::optional<double> t,
                          const std::string& problem, std::optional<long> frame_index, bool frame_fault = true);

// Seconds to monotonic nanoseconds; false when not representable.
bool seconds_to_ns(double s, int64_t& ns);

}  // namespace ssm::pipeline
