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
    // capture_ns (the monotonic clock, not the frame's own time). With
    // robot_q (the kernel's joints of the cell's chain, in its order, as a
    // JOINTS message carries them, mimic joints included) and robot_mask, the
    // robot is masked at that pose instead of the one the source pictures
    // (REQ-CHN-015).
    const ssm_human_input& lift(size_t k, int64_t capture_ns, const std::vector<double>* robot_q = nullptr);
    // The first joint of the cell's robot that the cell's chain does not have
    // (its pose cannot be made from a JOINTS message), or "" when none.
    std::string joint_not_in_chain() const;
    size_t persons() const { return persons_; }
    // The last lifted frame as an `ssm monitor` frame line (its robot part a placeholder).
    const std::string& last_line() const { return line_; }

private:
    const ReplaySource& src_;
    const config::CellConfig& cc_;
    bool mask_;
    std::shared_ptr<const sim::SimRobot> robot_;
    std::vector<std::string> names_, kernel_names_, inputs_;
    std::vector<size_t> chain_of_;  // per joint of robot_'s motion: its slot in cc_.joint_names (size(): none)
    std::vector<double> zeros_;
    ReplayFrameIn in_;
    perception::SkeletonHistory skeleton_;
    std::optional<perception::PersonTracker> tracker_;
    Frame scratch_;
    size_t persons_ = 0;
    std::string line_;
};

// The robot's recent poses as its JOINTS messages gave them (capture time,
// the cell's input joints), for the folder source's robot mask
// (REQ-CHN-015). Keeps the last `capacity` samples in increasing capture time.
class JointHistory {
public:
    explicit JointHistory(size_t capacity = 256) : capacity_(capacity) {}
    // False (not kept) for a value that is not finite or a capture time not
    // after the last one kept.
    bool add(int64_t capture_ns, const std::vector<double>& q);
    // The sample captured nearest to t_ns (the earlier of two as near), if
    // that is at most max_age_ns away: its capture time and values.
    std::optional<std::pair<int64_t, std::vector<double>>> nearest(int64_t t_ns, int64_t max_age_ns) const;
    size_t size() const { return samples_.size(); }

private:
    size_t capacity_;
    std::vector<std::pair<int64_t, std::vector<double>>> samples_;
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
