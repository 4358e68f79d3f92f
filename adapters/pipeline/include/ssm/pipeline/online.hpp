// The online pipeline's adapter pieces (spec/channel.md, REQ-CHN-010): a
// perception source lifting one frame at a time to the cell's kernel input,
// and the map from a simulated robot's joint values to the cell's joint
// input. Both go through the same frame lines `ssm replay` and `ssm monitor`
// parse (frame_json, parse_frame), so the online kernel sees what the offline
// one does. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"
#include "ssm/perception/tracking.hpp"
#include "ssm/pipeline/frames.hpp"
#include "ssm/pipeline/replay.hpp"

namespace ssm::pipeline {

class Perceiver {
public:
    // src must outlive the Perceiver. robot_mask: mask the robot the source
    // pictures out of the depth (REQ-PER-013). Throws RequestError when the
    // cell monitors a keypoint the source's pose model does not have.
    Perceiver(const ReplaySource& src, const config::CellConfig& cc, bool robot_mask);
    // Frame k read or rendered, lifted and converted; its capture time is
    // capture_ns (the monotonic clock, not the frame's own time).
    const ssm_human_input& lift(size_t k, int64_t capture_ns);
    size_t persons() const { return persons_; }
    // The last lifted frame as an `ssm monitor` frame line (its robot part a placeholder).
    const std::string& last_line() const { return line_; }

private:
    const ReplaySource& src_;
    const config::CellConfig& cc_;
    bool mask_;
    std::shared_ptr<const sim::SimRobot> robot_;
    std::vector<std::string> names_, kernel_names_, inputs_;
    std::vector<double> zeros_;
    ReplayFrameIn in_;
    perception::SkeletonHistory skeleton_;
    std::optional<perception::PersonTracker> tracker_;
    Frame scratch_;
    size_t persons_ = 0;
    std::string line_;
};

class JointMapper {
public:
    // The cell's input joints from a robot whose joints (motion order) are
    // `robot_joints`; throws RequestError when one of the cell's is missing.
    JointMapper(const config::CellConfig& cc, const std::vector<std::string>& robot_joints);
    const ssm_joint_input& map(const std::vector<double>& q, int64_t capture_ns);

private:
    const config::CellConfig& cc_;
    std::vector<std::string> inputs_;
    std::vector<size_t> slot_;
    Frame scratch_;
};

}  // namespace ssm::pipeline
