// Writes a small synthetic recorded session for tests: COCO-18 keypoints of
// one person at known camera-frame points, a 16-bit depth image with their
// depths painted around each pixel on a 3 m background, one keypoint over a
// depth hole and one not detected (no skeleton check: the points are not a
// body). Returns the true robot-frame points.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/png.hpp"

namespace ssm_test {

struct SyntheticSession {
    std::string dir;
    std::vector<Eigen::Vector3d> truth;  // robot frame, COCO-18 order
    int hole = 4;                        // r_wrist over a depth hole
    int undetected = 7;                  // l_wrist not detected
};

inline SyntheticSession make_session(const std::string& dir, const std::string& joints_csv = "") {
    namespace fs = std::filesystem;
    using namespace ssm::perception;
    fs::remove_all(dir);
    fs::create_directories(dir + "/keypoints");
    fs::create_directories(dir + "/depth");
    Intrinsics in;
    in.width = 640; in.height = 480;
    in.fx = in.fy = 475.900726318359375;
    in.ppx = 310.743988037109375; in.ppy = 245.1811676025390625;
    in.model = Distortion::InverseBrownConrady;
    in.coeffs = {0.14655706286430358887, 0.078352205455303192139, 0.0026113723870366811752,
                 0.0029218809213489294052, 0.066788062453269958496};
    in.depth_scale = 0.000125;  // SR300
    std::ofstream(dir + "/intrinsics.json") << nlohmann::json({{"width", 640}, {"height", 480}, {"ppx", in.ppx}, {"ppy", in.ppy},
                                                              {"fx", in.fx}, {"fy", in.fy}, {"model", "inverse_brown_conrady"},
                                                              {"coeffs", in.coeffs}, {"depth_scale", in.depth_scale}}).dump();
    CameraToRobot cal;
    cal.R = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // camera z forward -> robot
    cal.t = Eigen::Vector3d(0.1, -0.2, 0.9);
    save_calibration(dir + "/calibration.json", cal, 0.0, 0.0, 0);
    SyntheticSession s;
    s.dir = dir;
    cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(uint16_t(3.0 / in.depth_scale)));
    nlohmann::json kp = nlohmann::json::array();
    for (int i = 0; i < 18; ++i) {
        const Eigen::Vector3d pc(-0.3 + 0.035 * i, -0.25 + 0.03 * i, 1.2 + 0.02 * i);
        const Eigen::Vector2d px = *project(in, pc);
        const uint16_t raw = uint16_t(std::lround(pc.z() / in.depth_scale));
        const Eigen::Vector3d exact = *deproject(in, px.x(), px.y(), raw * in.depth_scale);  // quantised depth
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx)
                depth.at<uint16_t>(int(std::lround(px.y())) + dy, int(std::lround(px.x())) + dx) = i == s.hole ? 0 : raw;
        s.truth.push_back(cal.apply(exact));
        if (i == s.undetected) kp.insert(kp.end(), {0.0, 0.0, 0.0});
        else kp.insert(kp.end(), {px.x(), px.y(), 0.8});
    }
    ssm::perception::write_png(dir + "/depth/000000.png", depth);
    std::ofstream(dir + "/keypoints/000000_keypoints.json")
        << nlohmann::json({{"version", 1.3}, {"people", {{{"person_id", {-1}}, {"pose_keypoints_2d", kp}}}}}).dump();
    nlohmann::json sj = {{"format", "ssm-session/1"}, {"pose_model", "COCO18"}, {"intrinsics", "intrinsics.json"},
                         {"calibration", "calibration.json"},
                         {"lift", {{"skeleton_slack", -1}}},  // the points are not a body: no skeleton check
                         {"frames", {{{"t", 0.03}, {"keypoints", "keypoints/000000_keypoints.json"}, {"depth", "depth/000000.png"}}}}};
    if (!joints_csv.empty()) {
        fs::copy_file(joints_csv, dir + "/joints.csv");
        sj["joints"] = "joints.csv";
    }
    std::ofstream(dir + "/session.json") << sj.dump(1);
    return s;
}

}  // namespace ssm_test
