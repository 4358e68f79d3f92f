// Depth lifting (16-bit depth aligned to colour) and the camera-to-robot
// transform, with its rigid calibration (Kabsch/Umeyama without scale).
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ssm/perception/camera.hpp"

namespace ssm::perception {

// A 16-bit depth image (raw units; 0 = no data), row-major.
struct DepthImage {
    int width = 0, height = 0;
    std::vector<uint16_t> raw;
    uint16_t at(int u, int v) const { return raw[size_t(v) * size_t(width) + size_t(u)]; }
};
DepthImage load_depth_png(const std::string& path);  // 16-bit PNG (OpenCV IMREAD_ANYDEPTH)

struct LiftParams {
    int window = 2;            // half size: a (2w+1)^2 window around the keypoint
    int min_valid = 5;         // fewer valid pixels: no trustworthy depth
    double min_depth_m = 0.2;  // range limits of a valid pixel
    double max_depth_m = 6.0;
    double max_spread_m = 0.10;  // the pixels of one surface agree within this
    // Skeleton consistency (lift_frame): keypoints farther from every present
    // skeleton neighbour than the limb bound plus this are dropped; < 0: off.
    double skeleton_slack_m = 0.15;
    double skeleton_min_confidence = 0.1;  // only keypoints this confident decide which set is kept
    // The robot mask (REQ-PER-013): a depth pixel within this of the robot's
    // geometry is the robot's, never a human keypoint's.
    double robot_margin_m = 0.03;
};

// The depth of a keypoint: the median of one surface of the window (valid:
// raw != 0 and within the range): the pixels within max_spread_m of the
// centre pixel when at least min_valid; else the nearest surface, the first
// run of at least min_valid depths agreeing within max_spread_m from the
// camera outwards; nullopt when there is neither. Never a point at zero depth.
// The pixel (u, v), rounded to the nearest, lies inside the image.
bool in_image(const DepthImage& d, double u, double v);
std::optional<double> keypoint_depth(const DepthImage& d, double depth_scale, double u, double v, const LiftParams& p);

// Pixel + depth -> camera point -> robot frame (p_robot = R p_camera + t).
struct CameraToRobot {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return R * p + t; }
};
CameraToRobot load_calibration(const std::string& path);  // {"rotation": [9, row-major], "translation_m": [3]}

// The robot in the picture (REQ-PER-013): its geometry as capsules (the points
// within r of the segment a-b) in the robot frame, at the pose it had when the
// frame was captured (forward kinematics of the joint values recorded then).
struct RobotCapsule {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    double r = 0;
};
// Which depth pixels show the robot: a pixel whose point (deprojected at its
// depth, in the robot frame) lies within r + margin of a capsule's axis. A
// person in front of the robot is farther than the margin from it and keeps
// her pixels; a pixel without depth is never a robot pixel.
class RobotPixels {
public:
    // Raw depth is in units of in.depth_scale.
    RobotPixels(const Intrinsics& in, const CameraToRobot& pose, const std::vector<RobotCapsule>& robot,
                double margin_m);
    bool at(int u, int v, uint16_t raw) const;

private:
    Intrinsics in_;
    CameraToRobot pose_;
    std::vector<RobotCapsule> robot_;  // radii widened by the margin
};
// keypoint_depth with the robot mask: robot pixels are left out of the window,
// and the keypoint has no depth (*on_robot set) when its centre pixel is a
// robot pixel, or when some pixel of its window is the robot's and the centre
// pixel's own surface does not decide (the nearest other surface beside the
// robot could be the one behind the person).
std::optional<double> keypoint_depth(const DepthImage& d, double depth_scale, double u, double v, const LiftParams& p,
                                     const RobotPixels* robot, bool* on_robot);
void save_calibration(const std::string& path, const CameraToRobot& c, double rms_m, double max_m, size_t pairs);

struct CalibrationError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct Fit {
    CameraToRobot transform;
    double rms_m = 0, max_m = 0;
};
// Rigid fit robot = R camera + t (Kabsch, no scale). Refuses fewer
// than 3 pairs, non-finite points, and (nearly) collinear camera points.
Fit fit_rigid(const std::vector<Eigen::Vector3d>& camera, const std::vector<Eigen::Vector3d>& robot);
// Point pairs from JSON ([{"camera": [x,y,z], "robot": [x,y,z]}]) or CSV
// (cx,cy,cz,rx,ry,rz with a header line).
void load_pairs(const std::string& path, std::vector<Eigen::Vector3d>& camera, std::vector<Eigen::Vector3d>& robot);

}  // namespace ssm::perception
