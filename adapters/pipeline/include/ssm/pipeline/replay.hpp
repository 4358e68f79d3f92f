// `ssm replay`: a session through the whole pipeline, frame by frame
// (OpenPose keypoints + aligned depth -> 3D -> robot frame; joints -> kernel
// FK; kernel step; the cell's simulated robot closing the loop), with the
// ground truth of simulated sessions checked against S_g. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "ssm/config/cell_config.hpp"
#include "ssm/pipeline/errors.hpp"
#include "ssm/perception/session.hpp"
#include "ssm/robots/joint_log.hpp"
#include "ssm/sim/scene.hpp"

namespace ssm::pipeline {

// The perception tolerance of the ground-truth check (spec/simulation.md):
// a lifted keypoint lies on the visible surface, up to the local body radius
// (at most 0.11 m, the trunk and pelvis) in front of the true joint, plus
// pixel and depth noise (0.04 m). The replay reports how many lifted keypoints stay within it; the
// check itself is on the true body distance.
constexpr double kPerceptionToleranceM = 0.15;

struct ReplayFrameIn {
    double t = 0;
    perception::Frame2D keypoints;
    perception::DepthImage depth;
    std::optional<sim::Truth> truth;
    std::string color_path;  // or
    cv::Mat color;
    // In: the robot's joint values at the frame time, when known before the
    // frame is made (closed loop: the simulated robot's). Out: those of the
    // robot in the picture (REQ-PER-013): a session's joint log at or before
    // the frame time, a simulated source's robot_q; empty when not known.
    std::vector<double> robot_q, pictured_q;
};
struct ReplaySource {
    perception::Session session;  // intrinsics, calibration, lift parameters, pose model
    size_t frames = 0;
    std::function<void(size_t, ReplayFrameIn&)> frame;  // fills frame k (reusing its buffers)
    std::optional<robots::JointLog> joints;             // the recorded arm motion, when the session has one
    std::vector<double> times;                          // frame times (s)
    std::optional<sim::Script> script;                  // simulated sessions: the script (ground truth between frames)
    std::string pictured;  // whose joint values pose the robot in the picture (summary robot_mask.pose)
    // The robot a simulated source renders (its SimParams' robot); null for a
    // session read from disk, whose robot in the picture is posed by the joint
    // log with the replayed cell's robot's joints.
    std::shared_ptr<const sim::SimRobot> robot;
};
// A recorded (or simulated) session folder.
ReplaySource session_source(const std::string& dir);
// A script rendered on the fly (no files): what the random-approach tests use.
// The robot in the picture is the closed-loop robot of the replay, or with
// robot_as_recorded the open-loop one, as write_session records it.
ReplaySource simulated_source(const sim::Script& s, const sim::SimParams& p, bool robot_as_recorded = false);

// The robot of a cell as the simulator and the replay drive it (REQ-SIM-011):
// the Nao left arm for robot.chain nao_left_arm, the URDF arm (sim::urdf_robot,
// one cycle per 4 s at full speed) for robot.urdf; throws RequestError for a
// cell whose robot keypoints do not come from joint values.
std::shared_ptr<const sim::SimRobot> cell_robot(const config::CellConfig& cc);

// The file name of pair (human, robot)'s distance plot: distance_HUMAN_ROBOT.svg
// (REQ-SIM-004). The replay refuses, before its first frame, a pair whose name
// holds '/' or is longer than 255 bytes, and two pairs with the same name.
std::string plot_file_name(const std::string& human, const std::string& robot);

struct ReplayOptions {
    bool closed_loop = true;  // the simulated arm follows the decisions; else the session's joint log
    std::vector<std::pair<std::string, std::string>> pairs = {{"r_wrist", "end_effector"}, {"nose", "end_effector"}};
    std::function<void(size_t, size_t)> progress;
    // Fault injection for the tests only (never in the kernel, no command-line
    // option): the robot is commanded full speed whatever the kernel decided,
    // so the ground-truth check must fail.
    bool test_force_normal = false;
    bool force = false;      // replace an existing non-empty DIR (never the session or the configuration)
    bool robot_mask = true;  // REQ-PER-013: mask the robot in the picture out of the depth (--no-robot-mask: off)
};

struct ReplayRecord {
    double t = 0;
    ssm_decision decision{};
    std::string problem;
    std::vector<double> joints;
    std::vector<std::optional<double>> pair_distance;  // per ReplayOptions::pairs
    bool moving = false;                               // the arm's phase rate > 0 at t
    std::optional<double> truth_distance;              // true human-to-arm surface distance at t
    std::optional<double> lift_error;                  // largest |lifted - true| of a keypoint the kernel used
    // Availability (simulated sessions, a cell the ground truth covers): below full speed
    // although every pair's true distance cleared its threshold for full speed plus the
    // tolerance (spurious); at full speed while some pair was below its S_g (missed).
    std::optional<bool> spurious, missed;
    std::string
        cause;  // why the robot was not at full speed: fault, unbounded_person, bounded_missing, measured ("" NORMAL)
    perception::Frame2D keypoints;  // for the overlay
};
struct ReplayResult {
    std::vector<ReplayRecord> records;
    std::vector<std::string> decision_lines;
    nlohmann::json summary;
    std::vector<double> s_d, s_d_red, s_g;  // per pair of ReplayOptions::pairs
    double s_g_min = 0;
    std::shared_ptr<const sim::SimRobot> robot;  // the cell's (for the overlay)
};

ReplayResult replay(const ReplaySource& src, const config::CellConfig& cc, const ReplayOptions& o);

// decisions.jsonl, summary.json, one distance plot per pair (SVG), overlay.png
// (the colour frame of the closest approach with keypoints, skeleton, the arm
// and the mode) and index.html; built beside `dir` and renamed into place.
void write_replay(const std::string& dir, const ReplaySource& src, const config::CellConfig& cc, const ReplayOptions& o,
                  const ReplayResult& r);

// The robot mask's geometry of a Nao-arm session (REQ-PER-013): the left arm's
// capsules (spec/simulation.md) at the joint log's sample at or before t;
// empty before the first sample. Throws RequestError for a log without one of
// the arm's joints (`file` names the log).
std::vector<perception::RobotCapsule> nao_arm_mask(const robots::JointLog& log, double t, const std::string& file);
// The robot mask's geometry of any simulated robot at joint values q (its motion's order).
std::vector<perception::RobotCapsule> robot_capsules(const sim::SimRobot& robot, const std::vector<double>& q);

// A frame line for `ssm monitor` from lifted persons and joint values; with
// `ids`, each person's tracker id ("id", left out when 0 = untracked). A
// keypoint whose name in `names` is empty is left out (one the cell does not
// monitor, REQ-PER-012).
nlohmann::json frame_json(double t, const std::vector<std::string>& names,
                          const std::vector<perception::Person3D>& persons, const std::vector<std::string>* joint_names,
                          const std::vector<double>* q, double joints_t, const std::vector<uint32_t>* ids = nullptr);

}  // namespace ssm::pipeline
