// libFuzzer target: loading a recorded session (spec/session.md). The first
// byte picks the file that gets the rest of the input (session.json,
// intrinsics.json or calibration.json); the other two are valid. Invariants:
// a loaded session has frames with finite, non-decreasing times, every path
// inside the session folder, a positive finite depth scale and lift
// parameters in their documented ranges; a refusal is the session reader's
// own error type, names a file of the session and is one line of UTF-8 text.
// No other exception, no crash.
// Verifies: REQ-INP-001, REQ-INP-002, REQ-PER-005
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/openpose.hpp"
#include "ssm/perception/session.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {
const char* kSession =
    R"({"format": "ssm-session/1", "pose_model": "COCO18", "intrinsics": "intrinsics.json",
        "calibration": "calibration.json", "lift": {"window": 3, "min_valid": 5},
        "frames": [{"t": 0.0, "keypoints": "k0.json", "depth": "d0.png"}, {"t": 0.04, "keypoints": "k1.json", "depth": "d1.png"}]})";
const char* kIntrinsics =
    R"({"width": 640, "height": 480, "ppx": 320.5, "ppy": 240.5, "fx": 600.0, "fy": 600.0, "model": "inverse_brown_conrady", "coeffs": [0, 0, 0, 0, 0], "depth_scale": 0.001})";
const char* kCalibration = R"({"rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1], "translation_m": [0, 0, 0]})";

void put(const std::string& path, const char* data, size_t n) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(data, std::streamsize(n));
}
// A path inside the folder once '.' and '..' are resolved.
bool inside(const std::string& p, const std::string& dir) {
    return std::filesystem::path(p).lexically_normal().string().rfind(dir + "/", 0) == 0;
}
// A message that names a file of the session first, as one line of UTF-8 text.
bool names_file(const std::string& m, const std::string& dir) {
    return m.rfind(dir + "/", 0) == 0 && ssm_fuzz::utf8_text(m);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    using namespace ssm::perception;
    static const std::string dir = "/tmp/ssm_fuzz_session_" + std::to_string(getpid());
    static const bool made = std::filesystem::create_directories(dir) || true;
    (void)made;
    const char* names[] = {"session.json", "intrinsics.json", "calibration.json"};
    const char* bases[] = {kSession, kIntrinsics, kCalibration};
    const int which = data[0] % 3;
    for (int k = 0; k < 3; ++k) {
        const std::string p = dir + "/" + names[k];
        if (k == which) put(p, reinterpret_cast<const char*>(data + 1), size - 1);
        else put(p, bases[k], std::char_traits<char>::length(bases[k]));
    }
    try {
        const Session s = load_session(dir);
        FUZZ_CHECK(!s.frames.empty());
        for (size_t k = 0; k < s.frames.size(); ++k) {
            FUZZ_CHECK(std::isfinite(s.frames[k].t));
            FUZZ_CHECK(k == 0 || s.frames[k].t >= s.frames[k - 1].t);
            FUZZ_CHECK(inside(s.frames[k].keypoints, dir) && inside(s.frames[k].depth, dir));
        }
        FUZZ_CHECK(std::isfinite(s.intrinsics.depth_scale) && s.intrinsics.depth_scale > 0);
        FUZZ_CHECK(s.intrinsics.fx > 0 && s.intrinsics.fy > 0 && s.intrinsics.width > 0 && s.intrinsics.height > 0);
        FUZZ_CHECK(s.lift.window >= 0 && s.lift.window <= 32);
        FUZZ_CHECK(s.lift.min_valid >= 1 && s.lift.min_valid <= 65 * 65);
        FUZZ_CHECK(s.lift.min_depth_m < s.lift.max_depth_m);
        FUZZ_CHECK(std::isfinite(s.lift.max_spread_m) && std::isfinite(s.lift.skeleton_slack_m));
        FUZZ_CHECK(s.joints.empty() || inside(s.joints, dir));
    } catch (const CameraError& e) {
        FUZZ_CHECK(names_file(e.what(), dir));
    } catch (const CalibrationError& e) {
        FUZZ_CHECK(names_file(e.what(), dir));
    } catch (const PoseError& e) {
        FUZZ_CHECK(names_file(e.what(), dir));
    }
    return 0;
}
