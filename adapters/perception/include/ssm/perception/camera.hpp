// RealSense camera model: intrinsics with the six librealsense distortion
// models, projection and deprojection, depth scale; loaders for the
// rs2_intrinsics JSON fields, OpenCV FileStorage YAML/JSON and ROS
// camera_info (YAML and INI). Adapter code.
//
// Deprojection is a true inverse of projection for every model: the
// Brown-Conrady family is inverted by fixed-point iteration to convergence
// (|residual| < 1e-15 in normalised coordinates), as librealsense does for
// inverse Brown-Conrady since 2.45 (there with a fixed 10 steps in float);
// modified Brown-Conrady, which librealsense refuses to deproject, is inverted
// the same way; F-theta and Kannala-Brandt4 are inverted exactly (tan) and by
// Newton's method. A pixel the model cannot invert gives no point.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <array>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace ssm::perception {

enum class Distortion { None, ModifiedBrownConrady, InverseBrownConrady, FTheta, BrownConrady, KannalaBrandt4 };

struct CameraError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Intrinsics {
    int width = 0, height = 0;
    double ppx = 0, ppy = 0, fx = 0, fy = 0;
    Distortion model = Distortion::None;
    std::array<double, 5> coeffs{};  // [k1,k2,p1,p2,k3] for Brown-Conrady; [k1..k4,-] KB4; [w] F-theta
    double depth_scale = 0.001;      // metres per raw depth unit (D400: 0.001, D405: 0.0001, SR300: 0.000125)
};

Distortion distortion_from_name(const std::string& name);  // throws CameraError
std::string distortion_name(Distortion d);

// Pixel of a camera-frame point (z > 0); nullopt when z <= 0.
std::optional<Eigen::Vector2d> project(const Intrinsics& in, const Eigen::Vector3d& p);
// Camera-frame point of pixel (u, v) at depth z (along the optical axis, m).
std::optional<Eigen::Vector3d> deproject(const Intrinsics& in, double u, double v, double z);

// Loaders; errors name the file and the field.
Intrinsics load_rs2_json(
    const std::string& path);  // {"width", "height", "ppx", "ppy", "fx", "fy", "model", "coeffs", "depth_scale"}
Intrinsics load_opencv_filestorage(
    const std::string& path);  // camera_matrix / distortion_coefficients (any case), image_width/height
Intrinsics load_ros_camera_info(const std::string& path);  // .yaml or .ini (camera_calibration_parsers)
Intrinsics load_intrinsics(const std::string& path);       // by content and extension

}  // namespace ssm::perception
