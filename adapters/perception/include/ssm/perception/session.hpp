// Recorded sessions (spec/session.md): session.json plus frame folders tying
// together keypoint files, aligned 16-bit depth, colour, intrinsics, the
// camera-to-robot calibration, depth scale, timestamps and a joint log.
// The reader yields, per frame, every person's keypoints in the robot frame
// (missing where OpenPose or the depth has nothing trustworthy). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/openpose.hpp"

namespace ssm::perception {

struct SessionFrame {
    double t = 0;           // capture time, s
    std::string keypoints;  // OpenPose JSON (paths absolute after loading)
    std::string depth;      // 16-bit PNG aligned to colour
    std::string color;      // optional
};

struct Session {
    std::string dir;
    PoseModel model = PoseModel::Coco18;
    Intrinsics intrinsics;
    CameraToRobot calibration;
    LiftParams lift;
    std::vector<SessionFrame> frames;
    std::string joints;        // optional joint log (CSV or JSON lines)
    std::string ground_truth;  // simulated sessions: the ground-truth JSON lines (empty: none)
};

// Why a keypoint is missing after lifting (REQ-PER-010): each is counted and
// reported by ssm lift and ssm replay, none is dropped silently.
enum class Missing : unsigned char {
    none,             // lifted (present)
    not_detected,     // OpenPose gave no detection (confidence 0)
    outside_image,    // a detection whose pixel lies outside the image
    no_depth,         // no trustworthy depth around the pixel
    not_deprojected,  // the intrinsics could not deproject the pixel
    skeleton,         // lifted, then dropped by the skeleton check
    on_robot,         // its pixel shows the robot (the robot mask, REQ-PER-013)
};
const char* missing_name(Missing m);
struct Keypoint3D {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();  // robot frame, m
    double confidence = 0;
    bool present = false;
    Missing why = Missing::not_detected;
    double u = 0, v = 0;  // the detection's pixel (for reports)
};
struct Person3D {
    std::vector<Keypoint3D> kp;  // pose_model_names(model) order
};
// Keypoints by outcome, over any number of lifted frames.
struct LiftCounts {
    std::size_t by[7] = {0, 0, 0, 0, 0, 0, 0};  // indexed by Missing
    void add(const std::vector<Person3D>& persons);
    std::size_t operator[](Missing m) const { return by[static_cast<int>(m)]; }
    std::string text() const;  // "N lifted, N not detected, N outside the image, ..."
};

Session load_session(const std::string& dir);  // throws CameraError/PoseError naming file and field
// A folder being written live (`ssm perceive --source folder:DIR`): the same
// session.json without "frames" (refused if it has them); the frames are
// found as they are written (ssm/pipeline/live_folder.hpp).
Session load_live_session(const std::string& dir);
// Lifts one frame: OpenPose pixels + depth -> camera -> robot frame, then the
// skeleton check of each person (skeleton_check).
struct SkeletonLimb {
    size_t a, b;   // indices in pose_model_names(model)
    double max_m;  // keypoint-to-keypoint bound (the cell configuration's defaults)
};
std::vector<SkeletonLimb> skeleton_limbs(PoseModel model);
// The skeleton check (REQ-PER-006): two lifted keypoints joined by a limb agree
// when they are no farther apart than the limb's bound plus `slack`. Sets of
// keypoints connected by agreeing limbs are weighed by their keypoints of
// confidence >= min_conf: first their number, then how many of them agree with
// the previous frame (the same type of the matched previous person lifted
// within max_move_m; none without a previous person), then their summed
// confidence. A set that a disagreeing limb joins to a set at least as heavy
// becomes missing (Missing::skeleton): the lighter of two sets in conflict
// goes, and of two equally heavy ones both go, so a keypoint lifted onto an
// occluder or the background never survives by index order. A set merely
// disconnected from the others stays. limb_max: per limb, a bound to use in
// place of its max_m (the person's own estimate, never above max_m); NULL: max_m.
void skeleton_check(Person3D& p, const std::vector<SkeletonLimb>& limbs, double slack, double min_conf,
                    const Person3D* previous = nullptr, double max_move_m = 0.0,
                    const std::vector<double>* limb_max = nullptr);

// The skeleton check's memory of the previous frame (REQ-PER-006): its persons
// after the check and its time. A person of the new frame is matched to the
// previous person whose centre (mean of the lifted keypoints) is nearest,
// within gate_m + speed_m_s * dt, greedily in order of distance, each at most
// once; a keypoint agrees when it is within speed_m_s * dt + slack of the same
// type of its match. A memory older than max_gap_s is not used.
// Per person it also remembers the lengths of its limbs (both ends kept by the
// check and at least skeleton_min_confidence; the last max_samples of each):
// once a limb has min_samples, the person's bound for it is the median plus
// length_tolerance_m (the perception tolerance: two keypoints each within it
// of their joints lie at most twice it farther apart, the bound plus the
// slack), never more than the configured bound.
struct SkeletonHistory {
    double speed_m_s = 2.0;  // ISO 13855's human speed
    double gate_m = 0.5;
    double max_gap_s = 0.5;
    size_t min_samples = 15, max_samples = 64;
    double length_tolerance_m = 0.15;
    bool have = false;
    double t = 0.0;
    std::vector<Person3D> persons;
    std::vector<std::vector<std::vector<double>>> lengths;  // per person, per limb: its recent lengths (m)
};
// history: NULL lifts the frame alone; else the previous frame's memory (t is
// this frame's time, s), updated with this frame. robot: NULL lifts without a
// robot mask; else the robot's geometry at its pose when the frame was
// captured, masked with the session's lift.robot_margin (REQ-PER-013).
std::vector<Person3D> lift_frame(const Session& s, const Frame2D& f2d, const DepthImage& depth,
                                 SkeletonHistory* history = nullptr, double t = 0.0,
                                 const std::vector<RobotCapsule>* robot = nullptr);

}  // namespace ssm::perception
