// The online pipeline's perception source and joint map (REQ-CHN-010).
// Implements: REQ-CHN-010, REQ-CHN-015
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/online.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ssm/perception/openpose.hpp"

namespace ssm::pipeline {
namespace {

std::vector<std::string> input_joints(const config::CellConfig& cc) {
    return cc.urdf ? cc.urdf->input_joints : cc.joint_names;
}

// One frame line through the parser `ssm monitor` uses; a line the adapter
// made itself that does not parse is a defect, not an input error.
void parse_own(const std::string& line, const config::CellConfig& cc, Frame& f) {
    std::string problem;
    std::optional<double> t;
    if (!parse_frame(line, cc, f, problem, t))
        throw std::runtime_error("online pipeline: an own frame line does not parse: " + problem);
}

}  // namespace

Perceiver::Perceiver(const ReplaySource& src, const config::CellConfig& cc, bool robot_mask)
    : src_(src),
      cc_(cc),
      mask_(robot_mask),
      robot_(src.robot ? src.robot : cell_robot(cc)),
      names_(perception::pose_model_names(src.session.model)),
      inputs_(input_joints(cc)),
      zeros_(input_joints(cc).size(), 0.0) {
    for (const std::string& n : cc.human)  // REQ-PER-012, as the replay checks it
        if (std::find(names_.begin(), names_.end(), n) == names_.end())
            throw RequestError(cc.file + ": /human/keypoints: '" + n +
                               "' is not a keypoint of the source's pose model " +
                               perception::pose_model_name(src.session.model));
    for (const std::string& j : robot_->motion.joints)
        chain_of_.push_back(
            size_t(std::find(cc.joint_names.begin(), cc.joint_names.end(), j) - cc.joint_names.begin()));
    for (const std::string& n : names_)
        kernel_names_.push_back(std::find(cc.human.begin(), cc.human.end(), n) != cc.human.end() ? n : "");
    if (cc.kernel->reach_speed_m_s > 0.0) {  // REQ-PER-011
        perception::TrackerParams tp;
        tp.speed_m_s = cc.kernel->reach_speed_m_s;
        tp.max_gap_s = cc.kernel->reach_gap_s;
        tracker_.emplace(tp);
    }
}

std::string Perceiver::joint_not_in_chain() const {
    for (size_t j = 0; j < chain_of_.size(); ++j)
        if (chain_of_[j] >= cc_.joint_names.size())
            return robot_->motion.joints[j];
    return "";
}

const ssm_human_input& Perceiver::lift(size_t k, int64_t capture_ns, const std::vector<double>* robot_q) {
    in_.robot_q.clear();
    src_.frame(k, in_);
    if (robot_q) {  // REQ-CHN-015: the pose the robot reported (chain order), put in its motion's joint order
        if (robot_q->size() != cc_.joint_names.size() || !joint_not_in_chain().empty())
            throw std::logic_error("Perceiver::lift: the chain's joint values do not give the robot's pose");
        in_.pictured_q.clear();
        for (size_t slot : chain_of_)
            in_.pictured_q.push_back((*robot_q)[slot]);
    }
    std::vector<perception::RobotCapsule> mask;
    if (mask_ && !in_.pictured_q.empty())
        mask = robot_capsules(*robot_, in_.pictured_q);
    const auto persons = perception::lift_frame(src_.session, in_.keypoints, in_.depth, &skeleton_, in_.t,
                                                mask.empty() ? nullptr : &mask);
    persons_ = persons.size();
    std::vector<uint32_t> ids;
    if (tracker_)
        ids = tracker_->assign(in_.t, persons);
    // The robot part of the line is a placeholder the parser needs; only the
    // human input is used (the robot's state comes from the robot).
    line_ = frame_json(in_.t, kernel_names_, persons, &inputs_, &zeros_, in_.t, tracker_ ? &ids : nullptr).dump();
    parse_own(line_, cc_, scratch_);
    scratch_.human->capture_ns = capture_ns;
    return *scratch_.human;
}

bool JointHistory::add(int64_t capture_ns, const std::vector<double>& q) {
    if (!std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); }) ||
        (!samples_.empty() && capture_ns <= samples_.back().first))
        return false;
    if (samples_.size() == capacity_)
        samples_.erase(samples_.begin());
    samples_.emplace_back(capture_ns, q);
    return true;
}

std::optional<std::pair<int64_t, std::vector<double>>> JointHistory::nearest(int64_t t_ns, int64_t max_age_ns) const {
    const std::pair<int64_t, std::vector<double>>* best = nullptr;
    for (const auto& s : samples_) {
        const int64_t d = s.first > t_ns ? s.first - t_ns : t_ns - s.first;
        if (d <= max_age_ns && (!best || d < (best->first > t_ns ? best->first - t_ns : t_ns - best->first)))
            best = &s;
    }
    if (!best)
        return std::nullopt;
    return *best;
}

JointMapper::JointMapper(const config::CellConfig& cc, const std::vector<std::string>& robot_joints)
    : cc_(cc), inputs_(input_joints(cc)) {
    for (const std::string& n : inputs_) {
        const auto it = std::find(robot_joints.begin(), robot_joints.end(), n);
        if (it == robot_joints.end())
            throw RequestError(cc.file + ": joint '" + n + "' is not a joint of the simulated robot");
        slot_.push_back(size_t(it - robot_joints.begin()));
    }
}

const ssm_joint_input& JointMapper::map(const std::vector<double>& q, int64_t capture_ns) {
    std::vector<double> in;
    for (size_t s : slot_)
        in.push_back(s < q.size() ? q[s] : 0.0);
    parse_own(frame_json(0.0, {}, {}, &inputs_, &in, 0.0).dump(), cc_, scratch_);
    scratch_.joints->capture_ns = capture_ns;
    return *scratch_.joints;
}

}  // namespace ssm::pipeline
