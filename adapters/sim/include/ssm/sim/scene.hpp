// Synthetic RGB-D sessions: a capsule human following a scripted path in
// front of a seated Nao, seen by a RealSense-like camera. Renders the aligned
// 16-bit depth and a colour image, writes OpenPose-format keypoints with pixel
// noise, confidences, dropouts and occlusion, the joint log of the arm, the
// intrinsics, the calibration and the ground truth. Deterministic for a seed.
// Layout: spec/session.md; model and parameters: spec/simulation.md.
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/openpose.hpp"
#include "ssm/sim/body.hpp"
#include "ssm/sim/robot.hpp"

namespace ssm::sim {

struct Keyframe {
    double t = 0;
    HumanPose pose;
};
// Something that passes between the camera and the person (partial occlusion):
// a capsule moving linearly from `from` to `to` during [t0, t1].
struct Occluder {
    double t0 = 0, t1 = 0;
    Capsule from, to;
};
struct Script {
    std::string name, description;
    double duration = 0;
    double floor_z = -0.95;  // the Nao sits on a table: its torso 0.95 m above the floor
    HumanDims dims;
    std::vector<Keyframe> keys;  // t increasing; poses blended with smoothstep between them
    std::vector<Occluder> occluders;
};
// "wrist" (approach with the right wrist, retreat, an occluder passing),
// "head" (the wrist to 0.30 m, then the head leaning in), "workbench" (an
// industrial arm's bench, REQ-SIM-011: she walks up and reaches in), or
// "random:SEED".
Script builtin_script(const std::string& name);
Script random_script(uint64_t seed);
HumanPose pose_at(const Script& s, double t);
std::vector<Capsule> occluders_at(const Script& s, double t);

struct Camera {
    perception::Intrinsics in;
    perception::CameraToRobot pose;  // camera -> robot frame
    std::string profile = "d435";
    double min_range_m = 0.0, max_range_m = 10.0;  // no depth outside (camera z)
};
// The pose of a camera at `eye` looking at `at` (robot frame), its image x
// horizontal: camera z forward, y down.
perception::CameraToRobot looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at);
// A D435-like colour camera (69 deg horizontal field) at `width` x `height`,
// placed at (-1.0, -1.3, 0.7) m in the robot frame (behind and beside the Nao)
// looking at (1.2, 0, -0.25): it sees the person from the front.
Camera default_camera(int width = 640, int height = 480);
// The paper's SR300 (REQ-SIM-009): 640 x 480, its inverse Brown-Conrady
// intrinsics (spec/simulation.md), depth unit 1/8 mm, depth only within
// 0.2..1.5 m; over the Nao's shoulder at (-0.3, 0.3, 0.4) looking at
// (1.0, -0.1, 0.3): the robot between camera and person, the person's upper
// body at the table about 1.2 m away (in range), farther away out of range.
Camera sr300_camera();

// Harder errors of a real RGB-D camera and of OpenPose (spec/simulation.md,
// "Error models", REQ-SIM-008). Each is off by default and has its own seeded
// stream, so switching one on changes nothing the others draw; with all off a
// frame is the same as without them, bit for bit.
struct ErrorModels {
    double swap = 0;  // per frame: probability that the left and right keypoints of the arms or of the legs are swapped
    double ghost = 0;       // per frame: probability of a ghost detection (a partial person on the background)
    double jitter_px = 0;   // px: temporally correlated keypoint jitter, its sigma at the knots
    double jitter_s = 0.5;  // s: the jitter's correlation time (knot spacing of its smooth noise)
    double edge = 0;        // probability that a pixel at a depth edge (> 0.1 m step) is a mixed ("flying") pixel
    int shadow_px = 0;      // px: IR shadow, no depth on the background up to this far left of a nearer surface
    double dark_holes = 0;  // probability that a dark pixel (luminance < 60 of 255) has no depth
    bool visibility_at_reported = false;  // occlusion judged at the reported (noisy) pixel, not the true one
    double robot_person = 0;  // per frame: probability that OpenPose reports the rendered arm as a person's arm
    bool any() const {
        return swap > 0 || ghost > 0 || jitter_px > 0 || edge > 0 || shadow_px > 0 || dark_holes > 0 ||
               visibility_at_reported || robot_person > 0;
    }
};
// The set `ssm simulate --errors realistic` switches on (spec/simulation.md).
ErrorModels realistic_errors();
// Parses `--errors` text: "realistic" or comma-separated NAME=VALUE (swap, ghost,
// jitter, jitter-s, edge, shadow, dark, robot-person) and the flag reported-visibility; throws
// std::invalid_argument naming the bad item and its allowed range.
ErrorModels parse_errors(const std::string& text);

struct NoiseParams {
    double pixel_sigma = 1.5;                 // px, Gaussian, per keypoint coordinate
    double dropout = 0.01;                    // probability that a keypoint is not detected (0,0,0)
    double conf_min = 0.55, conf_max = 0.95;  // confidence of a detected keypoint, uniform
    double occluded_conf = 0.05;  // a keypoint behind a foreign object: reported at its pixel with this confidence
    double self_occluded_factor = 0.7;  // behind the person's own body: confidence times this
    double depth_sigma_at_1m = 0.001;   // m, grows with z^2
    double depth_holes = 0.01;          // probability that a pixel has no depth
    ErrorModels errors;                 // off unless switched on
};

struct SimParams {
    std::string camera = "d435";  // or "sr300" (640 x 480 only)
    double fps = 15;
    uint64_t seed = 1;
    NoiseParams noise;
    int width = 640, height = 480;
    bool color = true;  // render the colour image
    // Render only the pixels the lifter and the occlusion test read: the true
    // pixel of every keypoint and +- window_radius around the reported one
    // (window_radius must be at least the session's lift window). The depth
    // there is bit-identical to a full render (per-pixel noise), the rest is
    // 0, no colour. For fast in-memory tests.
    bool windows_only = false;
    int window_radius = 2;
    // Render the robot (REQ-SIM-010): its capsules at the joint values given
    // to render_frame, into depth and colour; a foreign occluder to the
    // person's keypoints. write_session renders it at the recorded (open-loop)
    // joint values of each frame.
    bool render_robot = true;
    // The robot (REQ-SIM-011): null for the Nao left arm, else any SimRobot
    // (a URDF arm of a cell); its motion is the joint log's.
    std::shared_ptr<const SimRobot> robot;
};
// p.robot, or the Nao left arm.
const SimRobot& robot_of(const SimParams& p);

struct Truth {
    double t = 0;
    Body human;                  // true keypoints and capsules
    std::vector<double> joints;  // the robot's recorded joint values (open loop, full speed)
    double min_distance_m = 0;   // smallest human-to-robot surface distance at those joint values
};

struct SimFrame {
    double t = 0;
    perception::Frame2D keypoints;  // what OpenPose would have written
    perception::DepthImage depth;   // aligned 16-bit depth
    cv::Mat color;                  // BGR, empty when not rendered
    Truth truth;
};

// The camera of p.camera at p's size; throws std::invalid_argument for an
// unknown profile or an SR300 at another size than 640 x 480.
Camera camera_for(const SimParams& p);

// Renders frame k of a script (t = k / fps). Deterministic in (script, params, k,
// robot_q). With p.render_robot and robot_q, the robot (robot_of(p)) at those
// joint values is in the picture (REQ-SIM-010); without robot_q it is not.
SimFrame render_frame(const Script& s, const SimParams& p, const Camera& cam, size_t k,
                      const std::vector<double>* robot_q = nullptr);
// The same into `out`, reusing its buffers.
void render_frame_into(const Script& s, const SimParams& p, const Camera& cam, size_t k, SimFrame& out,
                       const std::vector<double>* robot_q = nullptr);
size_t frame_count(const Script& s, const SimParams& p);

// The robot's joint values at time t of the open-loop recording (the simulated
// arm of robot_of(p) at full speed from t = 0) for every frame time.
std::vector<std::vector<double>> open_loop_joints(const Script& s, const SimParams& p);
// Keypoints end_effector, wrist, elbow of the Nao left arm at joint values q.
std::vector<Eigen::Vector3d> nao_left_arm_keypoints(const std::vector<double>& q);

// OpenPose 1.3 JSON text of a frame (COCO-18 order).
std::string openpose_json(const perception::Frame2D& f);
nlohmann::json truth_json(const Truth& t, size_t frame);
Truth truth_from_json(const nlohmann::json& j);  // throws std::runtime_error naming the field

// Writes a whole session into `dir` (spec/session.md layout plus
// ground_truth.jsonl and simulation.json): built in a temporary folder beside
// it and renamed into place, so nothing half-written is ever left; refuses an
// existing `dir` unless `overwrite`. `progress(k, n)` is called per frame.
void write_session(const std::string& dir, const Script& s, const SimParams& p, bool overwrite,
                   const std::function<void(size_t, size_t)>& progress);

}  // namespace ssm::sim
