// Perception adapters: camera model (six distortion models), intrinsics
// loaders, OpenPose and COCO-17 readers on real fixtures, depth lifting,
// camera-to-robot calibration.
// Verifies: REQ-PER-001, REQ-PER-002, REQ-PER-003, REQ-PER-004, REQ-PER-009, REQ-PER-010, REQ-PER-011, REQ-PER-013
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/png.hpp"
#include "ssm/perception/openpose.hpp"
#include "ssm/perception/session.hpp"
#include "ssm/perception/tracking.hpp"
#include "ssm/config/keypoint_sets.hpp"
#include "ssm/model/body.hpp"

#include "../support/make_session.hpp"

using namespace ssm::perception;
namespace fs = std::filesystem;

namespace {
const std::string kData = std::string(SSM_SOURCE_DIR) + "/tests/data/perception/";

Intrinsics d435() {
    Intrinsics in;
    in.width = 640; in.height = 480;
    in.fx = in.fy = 384.207489013672;
    in.ppx = 319.480407714844;
    in.ppy = 236.351501464844;
    return in;
}
Intrinsics sr300(Distortion m) {
    Intrinsics in;
    in.width = 640; in.height = 480;
    in.fx = in.fy = 475.900726318359375;
    in.ppx = 310.743988037109375;
    in.ppy = 245.1811676025390625;
    in.model = m;
    in.coeffs = {0.14655706286430358887, 0.078352205455303192139, 0.0026113723870366811752,
                 0.0029218809213489294052, 0.066788062453269958496};
    return in;
}
std::string msg(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no error)";
}
}  // namespace

TEST(Camera, D435ReferenceVector) {
    const auto p = deproject(d435(), 400, 300, 1500 * 0.001);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(0.3143598, p->x(), 5e-8);
    EXPECT_NEAR(0.2484927, p->y(), 5e-8);
    EXPECT_NEAR(1.5, p->z(), 1e-15);
}

TEST(Camera, RoundTripsForEveryModel) {
    std::vector<Intrinsics> models = {d435(), sr300(Distortion::InverseBrownConrady), sr300(Distortion::ModifiedBrownConrady)};
    Intrinsics bc = load_intrinsics(kData + "camera/ros/turtlebot3_autorace_camerav2_320x240_30fps.yaml");
    ASSERT_EQ(Distortion::BrownConrady, bc.model);
    models.push_back(bc);
    Intrinsics ft = d435();
    ft.model = Distortion::FTheta;
    ft.coeffs = {0.9, 0, 0, 0, 0};
    models.push_back(ft);
    Intrinsics kb = d435();
    kb.model = Distortion::KannalaBrandt4;
    kb.coeffs = {-0.012, 0.0031, -0.0009, 0.0002, 0};
    models.push_back(kb);
    for (const Intrinsics& in : models) {
        SCOPED_TRACE(distortion_name(in.model));
        double worst_px = 0, worst_m = 0;
        int n = 0;
        for (int u = 0; u < in.width; u += in.width / 16)
            for (int v = 0; v < in.height; v += in.height / 12)
                for (double z : {0.3, 1.0, 2.5, 6.0}) {
                    const auto p = deproject(in, u, v, z);
                    ASSERT_TRUE(p.has_value()) << u << "," << v;
                    const auto px = project(in, *p);
                    ASSERT_TRUE(px.has_value());
                    worst_px = std::max(worst_px, (px.value() - Eigen::Vector2d(u, v)).norm());
                    const auto back = deproject(in, px->x(), px->y(), z);
                    worst_m = std::max(worst_m, (*back - *p).norm());
                    ++n;
                }
        EXPECT_LT(worst_px, 1e-9);
        EXPECT_LT(worst_m, 1e-12);
        EXPECT_GT(n, 400);
    }
}

TEST(Camera, LoadersOnEveryCameraFixture) {
    const Intrinsics tb = load_intrinsics(kData + "camera/ros/turtlebot3_autorace_camerav2_320x240_30fps.yaml");
    EXPECT_EQ(320, tb.width);
    EXPECT_DOUBLE_EQ(164.595714370777, tb.fx);
    EXPECT_DOUBLE_EQ(108.2763701447475, tb.ppy);
    EXPECT_DOUBLE_EQ(-0.2909375306628219, tb.coeffs[0]);  // K, not the rectified P
    for (const char* f : {"kinova_kortex_vision_default_depth_calib_424x240.ini", "kinova_kortex_vision_default_depth_calib_480x270.ini",
                          "kinova_kortex_vision_default_color_calib_640x480.ini"}) {
        const Intrinsics k = load_intrinsics(kData + "camera/ros/" + f);
        EXPECT_GT(k.fx, 100.0) << f;
        EXPECT_EQ(Distortion::None, k.model) << f;
    }
    const Intrinsics ki = load_intrinsics(kData + "camera/ros/kinova_kortex_vision_default_depth_calib_424x240.ini");
    EXPECT_EQ(424, ki.width);
    EXPECT_DOUBLE_EQ(314.624969482422, ki.fx);
    EXPECT_DOUBLE_EQ(212.25749206543, ki.ppx);
    const Intrinsics cv = load_intrinsics(kData + "camera/opencv/opencv_tutorial_out_camera_data.yml");
    EXPECT_EQ(640, cv.width);
    EXPECT_DOUBLE_EQ(657.46697810243404, cv.fx);
    EXPECT_EQ(Distortion::BrownConrady, cv.model);
    EXPECT_DOUBLE_EQ(-0.57843596847939704, cv.coeffs[4]);
    const std::string rs = (fs::temp_directory_path() / "ssm_rs2.json").string();
    std::ofstream(rs) << R"({"width":640,"height":480,"ppx":310.74,"ppy":245.18,"fx":475.9,"fy":475.9,
        "model":"inverse_brown_conrady","coeffs":[0.1465,0.0783,0.0026,0.0029,0.0667],"depth_scale":0.000125})";
    const Intrinsics r = load_intrinsics(rs);
    EXPECT_EQ(Distortion::InverseBrownConrady, r.model);
    EXPECT_DOUBLE_EQ(0.000125, r.depth_scale);
    std::ofstream(rs) << R"({"width":640,"height":480,"ppx":310.74,"ppy":245.18,"fx":0,"fy":475.9,"model":"none","coeffs":[0,0,0,0,0]})";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(rs); }).find("fx: 0.000000: must be finite and > 0"));
    std::ofstream(rs) << R"({"width":640,"height":480,"ppx":1,"ppy":1,"fx":1,"fy":1,"model":"fisheye9","coeffs":[0,0,0,0,0]})";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(rs); }).find("/model: unknown distortion model 'fisheye9'"));
    fs::remove(rs);
    // OpenCV YAML outside the subset OpenCV writes is refused before OpenCV reads
    // it: these three lines made OpenCV's parser end in std::terminate.
    const std::string yml = (fs::temp_directory_path() / "ssm_cv.yml").string();
    std::ofstream(yml) << "%YAML:1.\n o:5\n :";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(yml); }).find("line 1: the first line must be %YAML:1.0"));
    std::ofstream(yml) << "%YAML:1.0\n o:5\n :";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(yml); }).find("line 2: expected `key: value`"));
    std::ofstream(yml) << "%YAML:1.0\nK: !!opencv-matrix\n   rows: 3\n   data: [ 1, 2,\n   3, x ]\n";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(yml); }).find("line 5: a matrix's data must be numbers"));
    std::ofstream(yml) << "%YAML:1.0\nK: !!opencv-matrix\n   data: [ 1, 2,\n";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(yml); }).find("not closed with ]"));
    std::ofstream(yml) << "%YAML:1.0\nname:\n  nested: 1\n";
    EXPECT_NE(std::string::npos, msg([&] { load_intrinsics(yml); }).find("line 2: a key without a scalar value"));
    // Within the subset but refused by OpenCV: its message, as one line (spec/inputs.md rule 7).
    std::ofstream(yml) << "%YAML:1.0\nK: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: d\n   data: [ 1e5e ]\n";
    const std::string cv_error = msg([&] { load_intrinsics(yml); });
    EXPECT_NE(std::string::npos, cv_error.find("not OpenCV FileStorage: ")) << cv_error;
    EXPECT_EQ(std::string::npos, cv_error.find('\n')) << cv_error;
    fs::remove(yml);
}

TEST(OpenPose, RealOutputShapes) {
    // BODY_25 v1.2, run with --face --hand; 3 body keypoints missing.
    const Frame2D spin = read_openpose(kData + "openpose/spin/im1010_openpose.json", PoseModel::Body25);
    EXPECT_DOUBLE_EQ(1.2, spin.version);
    ASSERT_EQ(1u, spin.people.size());
    int missing = 0;
    for (const auto& k : spin.people[0].kp) missing += !k.present;
    EXPECT_EQ(3, missing);
    // BODY_25 v1.3 with person_id, one missing keypoint, a very large image.
    const Frame2D pro = read_openpose(kData + "openpose/prohmr/pexels-anete-lusina-4793258_keypoints.json", PoseModel::Body25);
    EXPECT_DOUBLE_EQ(1.3, pro.version);
    EXPECT_EQ(-1, pro.people[0].person_id);
    // BODY_25B, chosen by configuration: several people, many missing keypoints.
    const Frame2D b = read_openpose(kData + "openpose/pose2sim/cam1_json/cam01.0037.json", PoseModel::Body25B);
    ASSERT_EQ(3u, b.people.size());
    std::vector<int> miss;
    for (const auto& p : b.people) {
        int m = 0;
        for (const auto& k : p.kp) m += !k.present;
        miss.push_back(m);
    }
    std::sort(miss.begin(), miss.end());
    EXPECT_EQ(11, miss[1]);
    EXPECT_EQ(13, miss[2]);
    // The BODY_25B order on a real frame: neck between nose and shoulders, head top above the eyes.
    const Frame2D f0 = read_openpose(kData + "openpose/pose2sim/cam1_json/cam01.0000.json", PoseModel::Body25B);
    const auto& names = pose_model_names(PoseModel::Body25B);
    auto y = [&](const char* n) { return f0.people[0].kp[size_t(std::find(names.begin(), names.end(), n) - names.begin())].y; };
    EXPECT_GT(y("neck"), y("nose"));
    EXPECT_LT(y("neck"), y("l_shoulder"));
    EXPECT_LT(y("head_top"), y("l_eye"));
    EXPECT_GT(y("l_heel"), y("l_knee"));
    // A file that is not what it claims: 75 numbers read as COCO-18.
    EXPECT_NE(std::string::npos, msg([] { read_openpose(kData + "openpose/spin/im1010_openpose.json", PoseModel::Coco18); })
                                     .find("/people/0/pose_keypoints_2d: 75 numbers, 54 expected"));
    EXPECT_NE(std::string::npos, msg([] { read_openpose(kData + "coco17/mmpose_test_coco.json", PoseModel::Body25); }).find("/people: missing"));
    // A folder of frames in natural order.
    const auto files = openpose_folder(kData + "openpose/pose2sim/cam1_json");
    ASSERT_EQ(4u, files.size());
    EXPECT_NE(std::string::npos, files[3].find("cam01.0037.json"));
    // people: [] (nobody seen) and a single-line 1.3 file written here.
    const std::string t = (fs::temp_directory_path() / "ssm_000000000000_keypoints.json").string();
    std::ofstream(t) << R"({"version":1.3,"people":[]})";
    EXPECT_TRUE(read_openpose(t, PoseModel::Coco18).people.empty());
    fs::remove(t);
}

TEST(Coco17, AnnotationsAndResults) {
    const auto ann = read_coco17(kData + "coco17/mmpose_test_coco.json");
    EXPECT_EQ(4u, ann.size());
    size_t persons = 0;
    for (const auto& f : ann) persons += f.people.size();
    EXPECT_GE(persons, 4u);
    const auto res = read_coco17(kData + "coco17/cocoapi_person_keypoints_val2014_fakekeypoints100_results.json");
    EXPECT_GT(res.size(), 10u);
    size_t absent = 0, total = 0;
    for (const auto& f : res)
        for (const auto& p : f.people)
            for (const auto& k : p.kp) {
                absent += !k.present;  // v = 0 (filled with the box centroid) is missing
                ++total;
            }
    EXPECT_EQ(125u * 17u, total);
    EXPECT_GT(absent, 0u);
    EXPECT_EQ(17u, pose_model_names(PoseModel::Coco17).size());
}

TEST(Lift, RobustDepthWithHolesEdgesAndOutliers) {
    DepthImage d;
    d.width = 640;
    d.height = 480;
    d.raw.assign(size_t(640 * 480), 1000);  // 1.0 m at scale 0.001
    LiftParams p;
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 100, 100, p), 1e-12);
    // Holes: the window mostly zeros -> fewer than min_valid -> no depth (not zero).
    for (int y = 195; y <= 205; ++y)
        for (int x = 195; x <= 205; ++x) d.raw[size_t(y * 640 + x)] = 0;
    d.raw[size_t(200 * 640 + 200)] = 1000;
    EXPECT_FALSE(keypoint_depth(d, 0.001, 200, 200, p).has_value());
    // An outlier (65 m glint) in the window is ignored.
    d.raw[size_t(300 * 640 + 301)] = 65000;
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 300, 300, p), 1e-12);
    // A depth edge: the left columns at 1.0 m, the right at 3.0 m: the surface
    // under the keypoint wins.
    for (int y = 0; y < 480; ++y)
        for (int x = 402; x < 640; ++x) d.raw[size_t(y * 640 + x)] = 3000;
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 401, 250, p), 1e-12);
    EXPECT_NEAR(3.0, *keypoint_depth(d, 0.001, 403, 250, p), 1e-12);
    // A hole under the keypoint on the silhouette: the nearest surface with at
    // least min_valid pixels (the body, not the background behind it).
    d.raw[size_t(250 * 640 + 403)] = 0;
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 403, 250, p), 1e-12);
    // A near glint under the keypoint (fewer than min_valid pixels) is skipped.
    d.raw[size_t(250 * 640 + 500)] = 500;
    d.raw[size_t(251 * 640 + 500)] = 500;
    EXPECT_NEAR(3.0, *keypoint_depth(d, 0.001, 500, 250, p), 1e-12);
    // Range limits and the image border.
    LiftParams near = p;
    near.max_depth_m = 0.5;
    EXPECT_FALSE(keypoint_depth(d, 0.001, 100, 100, near).has_value());
    EXPECT_FALSE(keypoint_depth(d, 0.001, -3, 10, p).has_value());
    EXPECT_FALSE(keypoint_depth(d, 0.001, 10, 480.6, p).has_value());
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 0, 0, p), 1e-12);  // corner: 9 valid pixels
}

// Every number of a ROS camera file is a whole token (REQ-INP-005): a token
// that is not a number is refused by name, never skipped or read in part, and
// a YAML list's items are the text between its commas.
// Verifies: REQ-INP-005, REQ-PER-001
TEST(Camera, EveryNumberOfARosCameraFileIsAWholeToken) {
    const auto slurp = [](const std::string& path) {
        std::ifstream in(path);
        return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    const std::string yaml = slurp(kData + "camera/ros/turtlebot3_autorace_camerav2_320x240_30fps.yaml");
    const std::string ini = slurp(kData + "camera/ros/kinova_kortex_vision_default_color_calib_640x480.ini");
    const auto edited = [](std::string text, const std::string& from, const std::string& to) {
        const size_t at = text.find(from);
        EXPECT_NE(std::string::npos, at) << from;
        return at == std::string::npos ? text : text.replace(at, from.size(), to);
    };
    const std::string dir = (fs::temp_directory_path() / ("ssm_ros_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir);
    const auto load = [&](const std::string& text, const char* ext) {
        const std::string f = dir + "/cam" + ext;
        std::ofstream(f) << text;
        return msg([&] { (void)load_intrinsics(f); });
    };
    EXPECT_EQ("(no error)", load(yaml, ".yaml"));
    EXPECT_EQ("(no error)", load(ini, ".ini"));
    const std::string k = "data: [164.595714370777, 0, 155.7296974048595";
    const std::pair<std::string, std::string> yaml_bad[] = {
        {edited(yaml, k, "data: [164.595714370777, 0, 155.7296974048595, junk"), "camera_matrix/data: 'junk' is not a number"},
        {edited(yaml, "image_width: 320", "image_width: 0x140"), "image_width: '0x140' is not a number"},
        {edited(yaml, "image_height: 240", "image_height: 240abc"), "image_height: '240abc' is not a number"},
        {edited(yaml, k, "data: [164.595714370777 0 155.7296974048595"), "'164.595714370777 0 155.7296974048595' is not a number"},
        {edited(yaml, k, "data: [164.595714370777,, 0, 155.7296974048595"), "camera_matrix/data: '' is not a number"},
        {edited(yaml, "0.05890305811963341", "0.05890305811963341x"), "distortion_coefficients/data: '0.05890305811963341x' is not a number"}};
    for (const auto& [text, want] : yaml_bad)
        EXPECT_NE(std::string::npos, load(text, ".yaml").find(want)) << load(text, ".yaml");
    const std::pair<std::string, std::string> ini_bad[] = {
        {edited(ini, "653.68229 0.00000 311.753415", "653.68229 0.00000 311.753415 oops"), "[camera matrix]: 'oops' is not a number"},
        {edited(ini, "653.68229 0.00000", "653.68229x 0.00000"), "[camera matrix]: '653.68229x' is not a number"},
        {edited(ini, "\n640\n", "\n640px\n"), "[width]: '640px' is not a number"}};
    for (const auto& [text, want] : ini_bad)
        EXPECT_NE(std::string::npos, load(text, ".ini").find(want)) << load(text, ".ini");
    fs::remove_all(dir);
}

// Calibration pairs in CSV: each cell the whole of a number (white space around
// it allowed), or the file and line are named with the cell.
// Verifies: REQ-INP-005, REQ-PER-004
TEST(Calibration, EveryCellOfAPairsCsvIsAWholeNumber) {
    const std::string f = (fs::temp_directory_path() / ("ssm_pairs_" + std::to_string(::getpid()) + ".csv")).string();
    const std::string head = "cx,cy,cz,rx,ry,rz\n0,0,0,1,1,1\n1,0,0,2,1,1\n0,1,0,1,2,1\n0,0,1,1,1,";
    std::vector<Eigen::Vector3d> cam, rob;
    std::ofstream(f) << head << " 2 \r\n";
    EXPECT_EQ("(no error)", msg([&] { load_pairs(f, cam, rob); }));
    ASSERT_EQ(4u, rob.size());
    EXPECT_EQ(2.0, rob[3].z());
    std::ofstream(f) << head << "1\n0,0,,1,1,1\n";  // an empty cell is no number (nor 0)
    EXPECT_NE(std::string::npos, msg([&] { load_pairs(f, cam, rob); }).find(":6: '' is not a number"))
        << msg([&] { load_pairs(f, cam, rob); });
    for (const char* bad : {"1abc", "2e", "0x10", "nan", "inf", "1.5.2"}) {
        std::ofstream(f) << head << bad << "\n";
        EXPECT_NE(std::string::npos, msg([&] { load_pairs(f, cam, rob); }).find(":5: '" + std::string(bad) + "' is not a number"))
            << bad << ": " << msg([&] { load_pairs(f, cam, rob); });
    }
    // A trailing comma is a seventh, empty cell (it was dropped unread).
    std::ofstream(f) << head << "1,\n";
    EXPECT_NE(std::string::npos, msg([&] { load_pairs(f, cam, rob); }).find(":5: '' is not a number"))
        << msg([&] { load_pairs(f, cam, rob); });
    // The first line is the header: a pair written there would be dropped.
    std::ofstream(f) << "0,0,0,1,1,1\n1,0,0,2,1,1\n";
    EXPECT_EQ(f + ":1: reads as numbers: the first line is a header (cx,cy,cz,rx,ry,rz)",
              msg([&] { load_pairs(f, cam, rob); }));
    // A cell is quoted as one line of UTF-8 text (found by fuzz_tables).
    std::ofstream(f) << head << "1\xd9\xd9\x0a";
    EXPECT_NE(std::string::npos, msg([&] { load_pairs(f, cam, rob); }).find(":5: '1\\xd9\\xd9' is not a number"))
        << msg([&] { load_pairs(f, cam, rob); });
    fs::remove(f);
}

TEST(Calibration, RecoversAKnownTransformUnderNoise) {
    CameraToRobot truth;
    truth.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).toRotationMatrix();
    truth.t = Eigen::Vector3d(0.3, -1.2, 0.8);
    std::mt19937 g(42);
    std::uniform_real_distribution<double> box(-0.5, 0.5);
    for (double noise : {0.0, 0.001, 0.005, 0.02}) {
        std::normal_distribution<double> n(0.0, noise);
        std::vector<Eigen::Vector3d> cam, rob;
        for (int k = 0; k < 20; ++k) {
            const Eigen::Vector3d c(box(g), box(g), 1.5 + box(g));
            cam.push_back(c);
            rob.push_back(truth.apply(c) + Eigen::Vector3d(n(g), n(g), n(g)));
        }
        const Fit f = fit_rigid(cam, rob);
        const double rot_err = Eigen::AngleAxisd(f.transform.R * truth.R.transpose()).angle();
        const double t_err = (f.transform.t - truth.t).norm();
        std::printf("calibration: noise %.3f m -> rotation error %.2e rad, translation error %.2e m, rms %.2e m, max %.2e m\n",
                    noise, rot_err, t_err, f.rms_m, f.max_m);
        EXPECT_LT(rot_err, 1e-9 + 10 * noise);
        EXPECT_LT(t_err, 1e-9 + 10 * noise);
        EXPECT_NEAR(f.transform.R.determinant(), 1.0, 1e-12);
    }
    EXPECT_NE(std::string::npos, msg([] { fit_rigid({{0, 0, 1}, {1, 0, 1}}, {{0, 0, 0}, {1, 0, 0}}); }).find("at least 3"));
    EXPECT_NE(std::string::npos, msg([] { fit_rigid({{0, 0, 1}, {1, 0, 1}, {2, 0, 1}}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}); })
                                     .find("collinear"));
}



// Verifies: REQ-PER-005
TEST(Session, LiftsToTheRobotFrameAndLeavesUntrustworthyKeypointsMissing) {
    const auto syn = ssm_test::make_session((fs::temp_directory_path() / "ssm_session_unit").string());
    const Session s = load_session(syn.dir);
    ASSERT_EQ(1u, s.frames.size());
    EXPECT_DOUBLE_EQ(0.000125, s.intrinsics.depth_scale);
    const Frame2D f = read_openpose(s.frames[0].keypoints, s.model);
    const auto persons = lift_frame(s, f, load_depth_png(s.frames[0].depth));
    ASSERT_EQ(1u, persons.size());
    for (size_t i = 0; i < 18; ++i) {
        SCOPED_TRACE(i);
        if (int(i) == syn.hole || int(i) == syn.undetected) {
            EXPECT_FALSE(persons[0].kp[i].present);  // missing, not a point at zero depth
            continue;
        }
        ASSERT_TRUE(persons[0].kp[i].present);
        EXPECT_LT((persons[0].kp[i].p - syn.truth[i]).norm(), 1e-9);
        EXPECT_DOUBLE_EQ(0.8, persons[0].kp[i].confidence);
    }
    std::ofstream(syn.dir + "/session.json") << R"({"format":"ssm-session/1","pose_model":"BODY26"})";
    EXPECT_NE(std::string::npos, msg([&] { load_session(syn.dir); }).find("/pose_model: \"BODY26\": unknown pose model 'BODY26'"));
    fs::remove_all(syn.dir);
}

// Verifies: REQ-PER-005
// Every file a session names is inside its folder: a relative path without
// '..', of UTF-8 text without control characters (REQ-INP-006). An absolute path was read
// as it was (fuzz_session's invariant said otherwise; its fuzzing never made
// one, the regression input in its corpus does).
TEST(Session, EveryFileItNamesIsInsideTheFolder) {
    const auto syn = ssm_test::make_session((fs::temp_directory_path() / "ssm_session_paths").string());
    const std::string text = [&] {
        std::ifstream in(syn.dir + "/session.json");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    const nlohmann::json base = nlohmann::json::parse(text);
    const std::string why = "must be a relative path inside the session folder";
    const std::pair<const char*, const char*> cases[] = {
        {"/frames/0/keypoints", "/etc/hostname"}, {"/frames/0/depth", "../depth.png"},
        {"/frames/0/keypoints", "keypoints/../../x.json"}, {"/intrinsics", "a\nb.json"},
        {"/calibration", ""}, {"/frames/0/keypoints", "//host/x.json"}, {"/frames/0/depth", "d\x7f.png"}};
    for (const auto& [ptr, value] : cases) {
        nlohmann::json j = base;
        j[nlohmann::json::json_pointer(ptr)] = value;
        std::ofstream(syn.dir + "/session.json") << j.dump();
        const std::string m = msg([&] { load_session(syn.dir); });
        // A control character is refused by the strict reader's string accessor, before the path rule.
        const bool control = std::string(value).find_first_of("\n\x7f") != std::string::npos;
        EXPECT_NE(std::string::npos, m.find(std::string(ptr) + ": ")) << ptr << " " << value << ": " << m;
        EXPECT_NE(std::string::npos, m.find(control ? "must be text without control characters" : why)) << m;
        EXPECT_EQ(std::string::npos, m.find('\n')) << m;
    }
    nlohmann::json j = base;
    j["frames"][0]["keypoints"] = "./keypoints/../keypoints.json";  // '..' anywhere is refused
    std::ofstream(syn.dir + "/session.json") << j.dump();
    EXPECT_NE(std::string::npos, msg([&] { load_session(syn.dir); }).find(why));
    std::ofstream(syn.dir + "/session.json") << base.dump();  // the folder's own names still load
    EXPECT_EQ("(no error)", msg([&] { load_session(syn.dir); }));
    fs::remove_all(syn.dir);
}

namespace {
// A COCO-18 session with a 640x480 pinhole camera (f 500 px, depth in mm) at
// the robot frame's origin.
Session pinhole_session() {
    Session s;
    s.model = PoseModel::Coco18;
    s.intrinsics.width = 640;
    s.intrinsics.height = 480;
    s.intrinsics.fx = s.intrinsics.fy = 500;
    s.intrinsics.ppx = 320;
    s.intrinsics.ppy = 240;
    s.intrinsics.depth_scale = 0.001;
    return s;
}
}  // namespace

// Verifies: REQ-PER-006
TEST(Session, SkeletonCheckDropsKeypointsLiftedOntoTheWrongSurface) {
    // A standing person 2 m in front of a pinhole camera (camera = robot frame),
    // on a 4 m background; the nose's window covers an occluder at 0.8 m, the
    // l_wrist's pixel lies just off the silhouette (background all around).
    Session s = pinhole_session();
    const double z = 2.0;
    const std::vector<Eigen::Vector2d> body = {  // x, y in metres at z = 2 m, COCO-18 order
        {0, -0.65}, {0, -0.5}, {-0.18, -0.5}, {-0.2, -0.2}, {-0.2, 0.05}, {0.18, -0.5}, {0.2, -0.2}, {0.2, 0.05},
        {-0.09, 0.0}, {-0.09, 0.43}, {-0.09, 0.85}, {0.09, 0.0}, {0.09, 0.43}, {0.09, 0.85},
        {-0.03, -0.68}, {0.03, -0.68}, {-0.07, -0.66}, {0.07, -0.66}};
    DepthImage d;
    d.width = 640;
    d.height = 480;
    d.raw.assign(size_t(640 * 480), 4000);
    Frame2D f;
    Person2D p;
    for (size_t i = 0; i < body.size(); ++i) {
        Keypoint2D k;
        k.x = 320 + 500 * body[i].x() / z;
        k.y = 240 + 500 * body[i].y() / z;
        k.confidence = 0.9;
        k.present = true;
        p.kp.push_back(k);
        const bool off_silhouette = i == 7;
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx)
                if (!off_silhouette) d.raw[size_t((int(std::lround(k.y)) + dy) * 640 + int(std::lround(k.x)) + dx)] = 2000;
    }
    const int nu = int(std::lround(p.kp[0].x)), nv = int(std::lround(p.kp[0].y));
    for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) d.raw[size_t((nv + dy) * 640 + nu + dx)] = 800;  // occluder over the nose
    f.people.push_back(p);
    const auto lifted = lift_frame(s, f, d);
    ASSERT_EQ(1u, lifted.size());
    EXPECT_FALSE(lifted[0].kp[0].present);  // nose on the occluder: 1.2 m off its eyes and neck
    EXPECT_FALSE(lifted[0].kp[7].present);  // l_wrist on the background: 2 m behind its elbow
    for (size_t i = 1; i < body.size(); ++i)
        if (i != 7) {
            EXPECT_TRUE(lifted[0].kp[i].present) << i;
        }
    // Without the check both survive at the wrong depth.
    s.lift.skeleton_slack_m = -1;
    const auto raw = lift_frame(s, f, d);
    EXPECT_TRUE(raw[0].kp[0].present);
    EXPECT_NEAR(0.8, raw[0].kp[0].p.z(), 1e-9);
    EXPECT_TRUE(raw[0].kp[7].present);
    EXPECT_NEAR(4.0, raw[0].kp[7].p.z(), 1e-9);
    // A set merely disconnected (r_elbow not detected) stays: r_wrist has no
    // agreeing or disagreeing limb to the rest.
    s.lift.skeleton_slack_m = 0.15;
    f.people[0].kp[3].present = false;
    const auto gap = lift_frame(s, f, d);
    EXPECT_TRUE(gap[0].kp[4].present);
}

namespace {
// Two sets in conflict (COCO-18: 1 neck, 0 nose, 5 l_shoulder lifted 1 m behind
// onto the background; 2 r_shoulder, 3 r_elbow, 4 r_wrist where they are), with
// the confidences of each set.
Person3D conflicting_sets(double conf_back, double conf_arm) {
    Person3D p;
    p.kp.resize(18);
    const std::pair<size_t, Eigen::Vector3d> at[] = {
        {1, {2.0, 0.0, 0.5}}, {0, {2.0, 0.0, 0.75}}, {5, {2.0, 0.18, 0.5}},         // lifted 1 m behind
        {2, {1.0, -0.18, 0.5}}, {3, {1.0, -0.2, 0.2}}, {4, {1.0, -0.2, -0.1}}};     // where they are
    for (const auto& [i, x] : at) {
        p.kp[i].p = x;
        p.kp[i].present = true;
        p.kp[i].why = Missing::none;
        p.kp[i].confidence = i == 2 || i == 3 || i == 4 ? conf_arm : conf_back;
    }
    return p;
}
// '1' for each listed keypoint present, '0' for each missing.
std::string present_of(const Person3D& p, std::initializer_list<size_t> idx) {
    std::string s;
    for (size_t i : idx) s += p.kp[i].present ? '1' : '0';
    return s;
}
}  // namespace

// Two sets in conflict (the right arm where it is, the neck, nose and left
// shoulder lifted 1 m behind onto the background): with equal weight neither
// survives (before, the set holding the lowest keypoint index was kept); with
// lower confidences the background set goes; with more confident keypoints a
// set wins whatever the confidences. A chain heavy - light - lighter drops both
// lighter sets. Verifies: REQ-PER-006
TEST(Session, SkeletonCheckWeighsSetsAndKeepsNeitherOfATie) {
    const auto limbs = skeleton_limbs(PoseModel::Coco18);
    // COCO-18: 1 neck, 0 nose, 5 l_shoulder; 2 r_shoulder, 3 r_elbow, 4 r_wrist.
    const auto person = conflicting_sets;
    const auto present = present_of;
    Person3D tie = person(0.9, 0.9);
    skeleton_check(tie, limbs, 0.15, 0.1);
    EXPECT_EQ("000000", present(tie, {1, 0, 5, 2, 3, 4}));  // which one is right cannot be told
    EXPECT_EQ(Missing::skeleton, tie.kp[1].why);
    EXPECT_EQ(Missing::skeleton, tie.kp[4].why);
    Person3D arm = person(0.5, 0.9);
    skeleton_check(arm, limbs, 0.15, 0.1);
    EXPECT_EQ("000111", present(arm, {1, 0, 5, 2, 3, 4}));
    Person3D back = person(0.9, 0.5);
    skeleton_check(back, limbs, 0.15, 0.1);
    EXPECT_EQ("111000", present(back, {1, 0, 5, 2, 3, 4}));
    // Below min_confidence a keypoint does not count: the arm's three at 0.05 weigh nothing.
    Person3D faint = person(0.2, 0.05);
    skeleton_check(faint, limbs, 0.15, 0.1);
    EXPECT_EQ("111000", present(faint, {1, 0, 5, 2, 3, 4}));
    // Four confident keypoints beat three more confident ones: the count comes first.
    Person3D four = person(0.3, 0.99);
    four.kp[14].p = {2.0, -0.03, 0.78};  // r_eye beside the nose, behind too
    four.kp[14].present = true;
    four.kp[14].confidence = 0.3;
    skeleton_check(four, limbs, 0.15, 0.1);
    EXPECT_EQ("1111000", present(four, {1, 0, 5, 14, 2, 3, 4}));
    // A chain: the torso set (neck, both shoulders, nose), the right elbow 1 m off, the
    // right wrist where it is but 1 m from the elbow: the elbow goes (lighter than the torso)
    // and so does the wrist (lighter than the elbow), though neither conflicts with the torso.
    Person3D chain;
    chain.kp.resize(18);
    const std::pair<size_t, Eigen::Vector3d> c[] = {{1, {1.0, 0.0, 0.5}},  {0, {1.0, 0.0, 0.75}},
                                                    {5, {1.0, 0.18, 0.5}}, {2, {1.0, -0.18, 0.5}},
                                                    {3, {2.0, -0.2, 0.2}}, {4, {1.0, -0.2, -0.1}}};
    for (const auto& [i, x] : c) {
        chain.kp[i].p = x;
        chain.kp[i].present = true;
        chain.kp[i].why = Missing::none;
        chain.kp[i].confidence = i == 4 ? 0.5 : 0.9;
    }
    skeleton_check(chain, limbs, 0.15, 0.1);
    EXPECT_EQ("111100", present(chain, {1, 0, 5, 2, 3, 4}));
}

// Agreement with the previous frame weighs after the count and before the
// confidences: of two sets of three, the one whose keypoints were where the
// previous frame had them survives though the other is more confident; a
// previous frame that saw neither (or nothing) decides nothing; the count
// still comes first. Verifies: REQ-PER-006
TEST(Session, SkeletonCheckPrefersTheSetThatAgreesWithThePreviousFrame) {
    const auto limbs = skeleton_limbs(PoseModel::Coco18);
    const auto person = conflicting_sets;  // as above
    auto present = [](const Person3D& p) { return present_of(p, {1, 0, 5, 2, 3, 4}); };
    // The previous frame: the arm 2 cm from here, the torso 1 m in front (where it really is).
    Person3D prev = person(0.9, 0.9);
    for (size_t i : {1, 0, 5})
        prev.kp[i].p.x() = 1.0;
    for (size_t i : {2, 3, 4})
        prev.kp[i].p.y() += 0.02;
    Person3D p = person(0.95, 0.6);  // the background set more confident
    skeleton_check(p, limbs, 0.15, 0.1, &prev, 0.15);
    EXPECT_EQ("000111", present(p));  // the arm agrees, the background set does not
    EXPECT_EQ(Missing::skeleton, p.kp[1].why);
    Person3D alone = person(0.95, 0.6);
    skeleton_check(alone, limbs, 0.15, 0.1);  // no previous frame: confidence decides
    EXPECT_EQ("111000", present(alone));
    Person3D far = person(0.95, 0.6);
    skeleton_check(far, limbs, 0.15, 0.1, &prev, 0.01);  // moved more than allowed: no agreement
    EXPECT_EQ("111000", present(far));
    Person3D blind = person(0.95, 0.6);
    Person3D none;
    none.kp.resize(18);  // the previous frame lifted nothing
    skeleton_check(blind, limbs, 0.15, 0.1, &none, 0.15);
    EXPECT_EQ("111000", present(blind));
    Person3D four = person(0.95, 0.6);  // a fourth background keypoint: the count wins
    four.kp[14].p = {2.0, -0.03, 0.78};
    four.kp[14].present = true;
    four.kp[14].confidence = 0.3;
    skeleton_check(four, limbs, 0.15, 0.1, &prev, 0.15);
    EXPECT_EQ("111000", present(four));
}

namespace {
// One COCO-18 person at z = 2 m of pinhole_session(): keypoints idx[n] at the
// metric image-plane positions xy[n] (500 px/m at 2 m), each painted as a 7x7
// patch at depth z(n) mm on a 4 m background, with confidence conf(n).
struct Paint {
    std::vector<size_t> idx;
    std::vector<Eigen::Vector2d> xy;
    std::function<double(int)> conf;
    std::function<uint16_t(int)> z;
};
void paint_person(const Paint& pt, Frame2D& f, DepthImage& d) {
    d.width = 640;
    d.height = 480;
    d.raw.assign(size_t(640 * 480), 4000);
    Person2D p;
    p.kp.resize(18);
    for (int n = 0; n < int(pt.idx.size()); ++n) {
        Keypoint2D& k = p.kp[pt.idx[size_t(n)]];
        k.x = 320 + 500 * pt.xy[size_t(n)].x() / 2.0;
        k.y = 240 + 500 * pt.xy[size_t(n)].y() / 2.0;
        k.present = true;
        k.confidence = pt.conf(n);
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx)
                d.raw[size_t((int(std::lround(k.y)) + dy) * 640 + int(std::lround(k.x)) + dx)] = pt.z(n);
    }
    f.people = {p};
}
}  // namespace

// lift_frame with the skeleton check's memory: in the second frame the neck,
// nose and left shoulder's pixels see the wall 1 m behind (and are more
// confident than the right arm); the arm agrees with the first frame, so it
// survives and the wall set goes. Without the memory, or past its gap, the
// confidences decide. Verifies: REQ-PER-006
TEST(Session, LiftFrameRemembersThePreviousFrameForTheSkeletonCheck) {
    const Session s = pinhole_session();
    const size_t idx[] = {1, 0, 5, 2, 3, 4};  // neck, nose, l_shoulder; r_shoulder, r_elbow, r_wrist
    const Eigen::Vector2d xy[] = {{0, -0.5}, {0, -0.65}, {0.18, -0.5}, {-0.18, -0.5}, {-0.2, -0.2}, {-0.2, 0.05}};
    auto frame = [&](bool wall, Frame2D& f, DepthImage& d) {
        paint_person({{std::begin(idx), std::end(idx)},
                      {std::begin(xy), std::end(xy)},
                      [](int n) { return n < 3 ? 0.95 : 0.6; },
                      [wall](int n) { return uint16_t(wall && n < 3 ? 3000 : 2000); }},
                     f, d);
    };
    auto present = [&](const std::vector<Person3D>& v) {
        std::string r;
        for (size_t i : idx) r += v.at(0).kp[i].present ? '1' : '0';
        return r;
    };
    Frame2D f1, f2;
    DepthImage d1, d2;
    frame(false, f1, d1);
    frame(true, f2, d2);
    SkeletonHistory h;
    EXPECT_EQ("111111", present(lift_frame(s, f1, d1, &h, 0.0)));
    EXPECT_TRUE(h.have);
    EXPECT_EQ("000111", present(lift_frame(s, f2, d2, &h, 1.0 / 15)));  // the arm agrees
    EXPECT_EQ("111000", present(lift_frame(s, f2, d2)));                  // no memory: confidence
    SkeletonHistory old;
    (void)lift_frame(s, f1, d1, &old, 0.0);
    EXPECT_EQ("111000", present(lift_frame(s, f2, d2, &old, 0.6)));  // past max_gap_s (0.5 s)
    SkeletonHistory back;
    (void)lift_frame(s, f1, d1, &back, 1.0);
    EXPECT_EQ("111000", present(lift_frame(s, f2, d2, &back, 0.9)));  // out of order: not used
}

// Per-person limb lengths: a child's forearm (0.15 m) seen for 20 frames;
// then the wrist lifted 0.47 m from the elbow (within the configured 0.35 m +
// 0.15 m slack, beyond the child's own 0.15 + 0.15 m + slack) is dropped.
// With only 5 frames seen (fewer than min_samples), or without the memory,
// the configured bound decides and the wrist is kept. Verifies: REQ-PER-006
TEST(Session, TheSkeletonCheckLearnsEachPersonsOwnLimbLengths) {
    const Session s = pinhole_session();
    const size_t idx[] = {1, 2, 3, 4};  // neck, r_shoulder, r_elbow, r_wrist
    auto frame = [&](double wrist_y, Frame2D& f, DepthImage& d) {
        paint_person({{std::begin(idx), std::end(idx)},
                      {{0, -0.5}, {-0.18, -0.5}, {-0.18, -0.28}, {-0.18, wrist_y}},
                      [](int) { return 0.9; },
                      [](int) { return uint16_t(2000); }},
                     f, d);
    };
    Frame2D good, bad;
    DepthImage dg, db;
    frame(-0.13, good, dg);
    frame(0.19, bad, db);
    auto wrist_after = [&](int frames, SkeletonHistory* h) {
        for (int k = 0; k < frames; ++k)
            EXPECT_TRUE(lift_frame(s, good, dg, h, k / 15.0).at(0).kp[4].present);
        return lift_frame(s, bad, db, h, frames / 15.0).at(0).kp[4].present;
    };
    SkeletonHistory h;
    EXPECT_FALSE(wrist_after(20, &h));
    ASSERT_EQ(1u, h.lengths.size());
    SkeletonHistory few;
    EXPECT_TRUE(wrist_after(5, &few));  // fewer than min_samples lengths
    EXPECT_TRUE(lift_frame(s, bad, db).at(0).kp[4].present);  // no memory: the configured bound
}

// Every keypoint that does not reach the kernel says why, and is counted
// (a detection outside the image is not silently dropped).
// Verifies: REQ-PER-010
TEST(Session, EveryMissingKeypointIsCountedWithItsReason) {
    Session s = pinhole_session();
    s.lift.skeleton_slack_m = -1;  // no skeleton check here: each reason alone
    DepthImage d;
    d.width = 640;
    d.height = 480;
    d.raw.assign(size_t(640 * 480), 2000);
    for (int y = 100; y < 140; ++y)
        for (int x = 100; x < 140; ++x) d.raw[size_t(y * 640 + x)] = 0;  // a hole
    Frame2D f;
    Person2D p;
    const double px[][2] = {{320, 240}, {639.4, 479.4}, {639.6, 240}, {-0.6, 240}, {320, 479.6}, {120, 120}, {1e300, 0}, {0, 0}};
    for (const auto& uv : px) {
        Keypoint2D k;
        k.x = uv[0];
        k.y = uv[1];
        k.confidence = 0.9;
        k.present = true;
        p.kp.push_back(k);
    }
    p.kp[7].present = false;  // not detected
    p.kp.resize(18);          // the rest: not detected
    f.people.push_back(p);
    const auto lifted = lift_frame(s, f, d);
    ASSERT_EQ(1u, lifted.size());
    const Missing want[] = {Missing::none, Missing::none, Missing::outside_image, Missing::outside_image, Missing::outside_image,
                            Missing::no_depth, Missing::outside_image, Missing::not_detected};
    for (size_t i = 0; i < 8; ++i) {
        EXPECT_EQ(want[i], lifted[0].kp[i].why) << i;
        EXPECT_EQ(want[i] == Missing::none, lifted[0].kp[i].present) << i;
    }
    LiftCounts c;
    c.add(lifted);
    c.add(lifted);
    EXPECT_EQ(4u, c[Missing::none]);
    EXPECT_EQ(8u, c[Missing::outside_image]);
    EXPECT_EQ(2u, c[Missing::no_depth]);
    EXPECT_EQ(2u * 11u, c[Missing::not_detected]);
    EXPECT_EQ("4 lifted, 22 not detected, 8 outside the image, 2 without trustworthy depth, 0 not deprojectable, "
              "0 dropped by the skeleton check, 0 on the robot", c.text());
    // The skeleton check's drops say so too.
    s.lift.skeleton_slack_m = 0.15;
    Frame2D g;
    Person2D q;
    q.kp.resize(18);
    for (int i : {1, 2}) {  // neck and r_shoulder, 2 m apart in depth
        q.kp[size_t(i)].x = 320 + 40 * i;
        q.kp[size_t(i)].y = 240;
        q.kp[size_t(i)].confidence = 0.9;
        q.kp[size_t(i)].present = true;
    }
    for (int y = 230; y < 250; ++y)
        for (int x = 390; x < 410; ++x) d.raw[size_t(y * 640 + x)] = 4000;
    g.people.push_back(q);
    const auto dropped = lift_frame(s, g, d);
    // Equally heavy (one keypoint of 0.9 each): neither can be trusted, both go.
    EXPECT_EQ(Missing::skeleton, dropped[0].kp[1].why);
    EXPECT_EQ(Missing::skeleton, dropped[0].kp[2].why);
}

// Only a 16-bit single-channel PNG is depth; a converting decoder would turn
// the others into a plausible grey image.
// Verifies: REQ-PER-009
TEST(Depth, OnlySixteenBitGreyPngIsDepth) {
    const fs::path d = fs::temp_directory_path() / ("ssm_test_depth_" + std::to_string(::getpid()));
    fs::create_directories(d);
    auto err = [](const std::string& p) {
        try {
            (void)load_depth_png(p);
        } catch (const CameraError& e) {
            return std::string(e.what());
        }
        return std::string("(accepted)");
    };
    const struct {
        const char* name;
        int type;
        const char* what;
    } cases[] = {{"rgb16.png", CV_16UC3, "a 16-bit RGB PNG"}, {"rgba16.png", CV_16UC4, "a 16-bit RGBA PNG"},
                 {"grey8.png", CV_8UC1, "an 8-bit grey PNG"},
                 {"rgb8.png", CV_8UC3, "an 8-bit RGB PNG"}};
    for (const auto& c : cases) {
        const std::string p = (d / c.name).string();
        ASSERT_TRUE(write_png(p, cv::Mat(4, 5, c.type, cv::Scalar::all(1000 % (c.type == CV_8UC1 || c.type == CV_8UC3 ? 256 : 65536))))) << c.name;
        const std::string e = err(p);
        EXPECT_NE(std::string::npos, e.find(p + ": ")) << e;
        EXPECT_NE(std::string::npos, e.find("PNG, not a 16-bit single-channel depth image")) << e;
        EXPECT_NE(std::string::npos, e.find(std::string(c.what).substr(2))) << e;
    }
    const std::string good = (d / "grey16.png").string();
    ASSERT_TRUE(write_png(good, cv::Mat(4, 5, CV_16UC1, cv::Scalar(1234))));
    // Grey+alpha (OpenCV does not write it): the header of a grey PNG with colour type 4.
    {
        std::ifstream g(good, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
        bytes[25] = 4;
        std::ofstream((d / "ga16.png").string(), std::ios::binary) << bytes;
        EXPECT_NE(std::string::npos, err((d / "ga16.png").string()).find("a 16-bit grey+alpha PNG, not a 16-bit single-channel"));
    }
    const DepthImage img = load_depth_png(good);
    EXPECT_EQ(5, img.width);
    EXPECT_EQ(4, img.height);
    EXPECT_EQ(1234, img.at(2, 3));
    std::ofstream(d / "fake.png") << "not a png at all, just text";
    EXPECT_NE(std::string::npos, err((d / "fake.png").string()).find("not a PNG image"));
    EXPECT_NE(std::string::npos, err(d.string()).find("is a directory, not a regular file"));
    fs::remove_all(d);
}

// publish_png (a live folder's files, ssm capture --live): a watcher of the
// folder sees the finished file arrive by a rename (IN_MOVED_TO) and never
// sees it written in place, no temporary is left, an existing file is
// replaced whole; a failure leaves neither the temporary nor a file.
// Verifies: REQ-PER-015
TEST(Depth, PublishedPngArrivesCompleteByRename) {
    const fs::path d = fs::temp_directory_path() / ("ssm_publish_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    ASSERT_GE(fd, 0);
    ASSERT_GE(inotify_add_watch(fd, d.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO | IN_CREATE), 0);
    const std::string p = (d / "000007.png").string();
    ASSERT_TRUE(publish_png(p, cv::Mat(3, 4, CV_16UC1, cv::Scalar(700))));
    ASSERT_TRUE(publish_png(p, cv::Mat(3, 4, CV_16UC1, cv::Scalar(900))));  // replaces the first
    std::vector<std::string> events;
    alignas(inotify_event) char buf[4096];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
        for (char* q = buf; q < buf + n;) {
            const auto* ev = reinterpret_cast<const inotify_event*>(q);
            std::string name = ev->len ? ev->name : "";
            if (name.rfind(".000007.png.tmp-", 0) == 0)
                name = ".000007.png.tmp-*";  // the output module's unique hidden temporary
            events.push_back(((ev->mask & IN_MOVED_TO) ? "moved " : (ev->mask & IN_CREATE) ? "created " : "closed ") +
                             name);
            q += sizeof(inotify_event) + ev->len;
        }
    close(fd);
    const std::vector<std::string> want = {"created .000007.png.tmp-*", "closed .000007.png.tmp-*",
                                           "moved 000007.png", "created .000007.png.tmp-*",
                                           "closed .000007.png.tmp-*", "moved 000007.png"};
    EXPECT_EQ(want, events);
    EXPECT_EQ(900, load_depth_png(p).at(1, 1));
    EXPECT_EQ(1, std::distance(fs::directory_iterator(d), fs::directory_iterator()));  // no temporary left
    // A given modification time is the file's when it arrives (a frame's capture time).
    const int64_t when = int64_t(1700000000) * 1000000000 + 123456789;
    ASSERT_TRUE(publish_png(p, cv::Mat(3, 4, CV_16UC1, cv::Scalar(901)), when));
    struct stat st {};
    ASSERT_EQ(0, stat(p.c_str(), &st));
    EXPECT_EQ(when, int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec);
    // Failures: an image write_png refuses, a folder that is not there, and a
    // rename that fails after the temporary was written (a folder in the way).
    EXPECT_FALSE(publish_png((d / "f.png").string(), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1))));
    EXPECT_FALSE(publish_png((d / "no_such_folder" / "g.png").string(), cv::Mat(2, 2, CV_16UC1, cv::Scalar(1))));
    fs::create_directories(d / "h.png");
    EXPECT_FALSE(publish_png((d / "h.png").string(), cv::Mat(2, 2, CV_16UC1, cv::Scalar(1))));
    EXPECT_EQ(2, std::distance(fs::directory_iterator(d), fs::directory_iterator()));  // 000007.png and h.png/
    fs::remove_all(d);
}

// The PNG codec (libpng): 16-bit values round-trip exactly (both byte orders
// matter), colour keeps its BGR order, any PNG reads as 8-bit BGR for the
// overlay, and a truncated or corrupted depth file is refused, not decoded.
// Verifies: REQ-PER-009
TEST(Depth, PngRoundTripsAndRefusesBrokenFiles) {
    const fs::path d = fs::temp_directory_path() / ("ssm_png_" + std::to_string(::getpid()));
    fs::create_directories(d);
    cv::Mat depth(3, 4, CV_16UC1);
    for (int i = 0; i < 12; ++i)
        depth.at<uint16_t>(i / 4, i % 4) = uint16_t(i * 5461 + 1);  // 1 .. 60072: both bytes vary
    const std::string dp = (d / "d.png").string();
    ASSERT_TRUE(write_png(dp, depth));
    const DepthImage back = load_depth_png(dp);
    ASSERT_EQ(4, back.width);
    for (int i = 0; i < 12; ++i)
        EXPECT_EQ(depth.at<uint16_t>(i / 4, i % 4), back.at(i % 4, i / 4)) << i;
    cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
    const std::string cp = (d / "c.png").string();
    ASSERT_TRUE(write_png(cp, bgr));
    const cv::Mat c = read_png_bgr(cp);
    ASSERT_EQ(CV_8UC3, c.type());
    EXPECT_EQ(cv::Vec3b(10, 20, 30), c.at<cv::Vec3b>(1, 1));
    const cv::Mat g = read_png_bgr(dp);  // 16-bit grey as colour: its high byte in each channel
    ASSERT_EQ(CV_8UC3, g.type());
    EXPECT_EQ(cv::Vec3b(234, 234, 234), g.at<cv::Vec3b>(2, 3));  // 60072 = 0xEAA8
    EXPECT_FALSE(write_png((d / "f.png").string(), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1))));  // not 8 or 16 bits
    std::ifstream in(dp, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream((d / "cut.png").string(), std::ios::binary) << bytes.substr(0, bytes.size() - 20);
    std::string flipped = bytes;
    flipped[flipped.size() - 20] = char(flipped[flipped.size() - 20] ^ 0x40);  // inside the image data
    std::ofstream((d / "flip.png").string(), std::ios::binary) << flipped;
    for (const char* bad : {"cut.png", "flip.png"}) {
        try {
            (void)load_depth_png((d / bad).string());
            ADD_FAILURE() << bad << " was decoded";
        } catch (const CameraError& e) {
            EXPECT_NE(std::string::npos, std::string(e.what()).find("cannot decode the PNG")) << e.what();
        }
    }
    EXPECT_TRUE(read_png_bgr((d / "cut.png").string()).empty());
    fs::remove_all(d);
}

// The skeleton check's limbs are the configuration's default limbs, bound for
// bound (one table, ASM-04), for the three built-in sets; the other pose models get
// every limb of that table their keypoints carry.
// Verifies: REQ-PER-006
TEST(Skeleton, LimbsAreTheConfigurationsDefaultLimbs) {
    const std::pair<const char*, ssm::perception::PoseModel> sets[] = {{"COCO18", ssm::perception::PoseModel::Coco18},
                                                                       {"BODY25", ssm::perception::PoseModel::Body25},
                                                                       {"BODY25B", ssm::perception::PoseModel::Body25B}};
    for (const auto& [name, model] : sets) {
        ssm::config::KeypointSet ks;
        ASSERT_TRUE(ssm::config::builtin_keypoint_set(name, ks));
        const auto& names = ssm::perception::pose_model_names(model);
        EXPECT_EQ(ks.names, names) << name;
        const auto limbs = ssm::perception::skeleton_limbs(model);
        ASSERT_EQ(ks.default_limbs.size(), limbs.size()) << name;
        for (size_t i = 0; i < limbs.size(); ++i) {
            EXPECT_EQ(ks.default_limbs[i].a, names[limbs[i].a]) << name << " limb " << i;
            EXPECT_EQ(ks.default_limbs[i].b, names[limbs[i].b]) << name << " limb " << i;
            EXPECT_EQ(ks.default_limbs[i].max_length_m, limbs[i].max_m) << name << " limb " << i;
        }
    }
    // COCO-18: 17 limbs (15 of the table, the neck to each hip).
    EXPECT_EQ(17u, ssm::model::default_limbs(ssm::model::coco18_names()).size());
    // BODY_25: 24 (mid_hip joins the hips; the feet).
    EXPECT_EQ(24u, ssm::model::default_limbs(ssm::model::body25_names()).size());
    // BODY_25B: 24 (no mid_hip: the neck to each hip; the feet; the neck to the top of the head).
    EXPECT_EQ(24u, ssm::model::default_limbs(ssm::model::body25b_names()).size());
    // COCO-17 has no neck: only the limbs among its keypoints.
    for (const auto& l : ssm::model::default_limbs(ssm::model::coco17_names())) {
        EXPECT_NE("neck", l.a);
        EXPECT_NE("neck", l.b);
    }
}

// ---- Person tracking (REQ-PER-011)
namespace {
ssm::perception::Person3D person_at(double x, double y, int present = 3) {
    ssm::perception::Person3D p;
    p.kp.resize(4);
    for (int i = 0; i < present; ++i) {
        p.kp[size_t(i)].present = true;
        p.kp[size_t(i)].p = Eigen::Vector3d(x + 0.1 * i, y, 1.0);
    }
    return p;
}
}  // namespace

// Verifies: REQ-PER-011
TEST(Tracking, IdsFollowPersonsAcrossFrames) {
    ssm::perception::PersonTracker tr;
    EXPECT_EQ((std::vector<uint32_t>{1, 2}), tr.assign(0.0, {person_at(0, 0), person_at(2, 0)}));
    // Listed in the other order and moved a little: the ids follow the persons.
    EXPECT_EQ((std::vector<uint32_t>{2, 1}), tr.assign(0.1, {person_at(2.1, 0), person_at(0.1, 0)}));
    // A person with no present keypoint is untracked; a third person is new.
    EXPECT_EQ((std::vector<uint32_t>{1, 0, 3}), tr.assign(0.2, {person_at(0.2, 0), person_at(5, 5, 0), person_at(4, 4)}));
    // Beyond the gate (0.5 m + 2 m/s * 0.1 s): a new id, never a reused one.
    EXPECT_EQ((std::vector<uint32_t>{4}), tr.assign(0.3, {person_at(1.0, 0)}));
    // Within the gate grown by the time since the track was seen (0.5 + 2 * 0.3).
    EXPECT_EQ((std::vector<uint32_t>{2}), tr.assign(0.4, {person_at(3.0, 0)}));
}

// Verifies: REQ-PER-011
TEST(Tracking, NearestPairsFirstAndTracksExpire) {
    ssm::perception::TrackerParams p;
    p.max_gap_s = 0.5;
    ssm::perception::PersonTracker tr(p);
    EXPECT_EQ((std::vector<uint32_t>{1, 2}), tr.assign(0.0, {person_at(0, 0), person_at(0.6, 0)}));
    // Both persons within both gates: the nearest pair (the second person and
    // track 2, 0.05 m) is taken first, though track 2 is the first person's nearest too.
    EXPECT_EQ((std::vector<uint32_t>{1, 2}), tr.assign(0.05, {person_at(0.4, 0), person_at(0.55, 0)}));
    // The pairs are taken nearest first, not in the order the persons come:
    // the first person is within the gate of track 1 (0.5 m) but nearer track 2.
    ssm::perception::PersonTracker order(p);
    EXPECT_EQ((std::vector<uint32_t>{1, 2}), order.assign(0.0, {person_at(0, 0), person_at(0.6, 0)}));
    EXPECT_EQ((std::vector<uint32_t>{2, 1}), order.assign(0.05, {person_at(0.5, 0), person_at(0.05, 0)}));
    // Unseen for longer than the gap: the track is gone.
    EXPECT_EQ((std::vector<uint32_t>{3}), tr.assign(0.7, {person_at(0.2, 0)}));
}

// The robot mask (REQ-PER-013) on a synthetic scene in the camera frame (the
// calibration is the identity): a wall at 2 m, a person's torso at 1.5 m in
// columns 10..29, and in front of both a vertical robot arm of radius 0.03 m
// whose surface faces the camera at 1.0 m (columns 33..37, x = 0.02..0.10 m).
// Verifies: REQ-PER-013
TEST(RobotMask, NoHumanKeypointTakesItsDepthFromTheRobot) {
    Intrinsics in;
    in.width = 64; in.height = 48;
    in.fx = in.fy = 50;
    in.ppx = 32; in.ppy = 24;
    DepthImage d{64, 48, std::vector<uint16_t>(64 * 48, 2000)};
    for (int v = 0; v < 48; ++v) {
        for (int u = 10; u <= 29; ++u) d.raw[size_t(v) * 64 + size_t(u)] = 1500;
        for (int u = 33; u <= 37; ++u) d.raw[size_t(v) * 64 + size_t(u)] = 1000;
    }
    const std::vector<RobotCapsule> arm = {{Eigen::Vector3d(0.06, -1, 1.03), Eigen::Vector3d(0.06, 1, 1.03), 0.03}};
    const CameraToRobot identity;
    const RobotPixels mask(in, identity, arm, 0.03);
    LiftParams p;
    // The arm's own pixels are the robot's; the person's and the wall's are not.
    EXPECT_TRUE(mask.at(35, 24, 1000));
    EXPECT_TRUE(mask.at(33, 24, 1000));
    EXPECT_FALSE(mask.at(20, 24, 1500));
    EXPECT_FALSE(mask.at(35, 24, 0));  // no depth: never a robot pixel
    // A person in front of the arm (0.9 m, 0.13 m from its axis) keeps her pixel.
    EXPECT_FALSE(mask.at(35, 24, 900));
    // Only within the margin: a point 0.045 m from the axis (0.015 m outside the
    // radius) is the robot's with a margin of 0.03 m, not with none.
    EXPECT_TRUE(mask.at(35, 24, 985));
    EXPECT_FALSE(RobotPixels(in, identity, arm, 0.0).at(35, 24, 985));

    // A keypoint on the arm: without the mask it takes the arm's depth (1.0 m
    // in front of a person at 1.5 m), with it it has none, and says why.
    bool on_robot = false;
    ASSERT_TRUE(keypoint_depth(d, 0.001, 35, 24, p));
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 35, 24, p), 1e-12);
    EXPECT_FALSE(keypoint_depth(d, 0.001, 35, 24, p, &mask, &on_robot));
    EXPECT_TRUE(on_robot);
    // A keypoint on the torso whose window reaches no robot pixel: the same with the mask.
    on_robot = false;
    EXPECT_EQ(keypoint_depth(d, 0.001, 20, 24, p), keypoint_depth(d, 0.001, 20, 24, p, &mask, &on_robot));
    EXPECT_FALSE(on_robot);
    // A hole at the keypoint beside the arm: without the mask the nearest surface
    // of its window is the arm; with it, which surface is the person's cannot be
    // told, so it has no depth.
    d.raw[size_t(24) * 64 + 32] = 0;
    ASSERT_TRUE(keypoint_depth(d, 0.001, 32, 24, p));
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 32, 24, p), 1e-12);
    EXPECT_FALSE(keypoint_depth(d, 0.001, 32, 24, p, &mask, &on_robot));
    EXPECT_TRUE(on_robot);
    // A finger beside the arm (two pixels at 1.2 m, too few for a surface of its
    // own): without the mask the nearest surface is the arm's; the mask must not
    // fall back to the next one, the wall behind the person, 0.8 m too far.
    d.raw[size_t(24) * 64 + 32] = 1200;
    d.raw[size_t(23) * 64 + 32] = 1200;
    ASSERT_TRUE(keypoint_depth(d, 0.001, 32, 24, p));
    EXPECT_NEAR(1.0, *keypoint_depth(d, 0.001, 32, 24, p), 1e-12);
    on_robot = false;
    EXPECT_FALSE(keypoint_depth(d, 0.001, 32, 24, p, &mask, &on_robot));
    EXPECT_TRUE(on_robot);
    // The wall beside the arm (centre valid, two robot columns in its window)
    // is lifted from the wall's pixels only.
    on_robot = false;
    const auto wall = keypoint_depth(d, 0.001, 39, 24, p, &mask, &on_robot);
    ASSERT_TRUE(wall);
    EXPECT_NEAR(2.0, *wall, 1e-12);
    EXPECT_FALSE(on_robot);
}

// lift.robot_margin is read strictly (REQ-INP-001): in range, or refused naming it.
// Verifies: REQ-PER-013
TEST(RobotMask, TheMarginIsReadAndABadOneRefusedByName) {
    const auto syn = ssm_test::make_session((fs::temp_directory_path() / "ssm_session_margin").string());
    EXPECT_EQ(0.03, load_session(syn.dir).lift.robot_margin_m);
    const std::string path = syn.dir + "/session.json";
    std::ifstream in(path);
    const nlohmann::json base = nlohmann::json::parse(in);
    for (const auto& [value, ok] : std::vector<std::pair<nlohmann::json, bool>>{
             {0.0, true}, {0.1, true}, {0.5, true}, {-0.01, false}, {0.6, false}, {"0.03", false}, {nullptr, false}}) {
        nlohmann::json j = base;
        j["lift"]["robot_margin"] = value;
        std::ofstream(path) << j.dump(1);
        SCOPED_TRACE(value.dump());
        if (ok) {
            EXPECT_EQ(value.get<double>(), load_session(syn.dir).lift.robot_margin_m);
            continue;
        }
        try {
            (void)load_session(syn.dir);
            ADD_FAILURE() << "accepted";
        } catch (const std::exception& e) {
            EXPECT_NE(std::string::npos, std::string(e.what()).find("/lift/robot_margin")) << e.what();
        }
    }
}
