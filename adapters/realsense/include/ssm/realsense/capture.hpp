// Live RealSense capture into the recorded-session layout (spec/session.md):
// depth aligned to colour by librealsense2 (rs2::align), 16-bit depth and
// colour PNGs, the colour stream's intrinsics with the device's depth scale,
// the calibration, and session.json whose frames name the keypoint files
// OpenPose writes afterwards (--image_dir SESSION/color --write_json
// SESSION/keypoints). Built only with -DSSM_WITH_REALSENSE=ON (the SDK is
// not a Debian package; scripts/build_librealsense.sh). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <csignal>
#include <functional>
#include <stdexcept>
#include <string>

#include <librealsense2/rs.hpp>

namespace ssm::realsense {

struct CaptureError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct CaptureOptions {
    std::string out;          // the session folder (written as OUT.partial, renamed at the end; live: OUT itself)
    std::string calibration;  // camera-to-robot file (ssm calibrate --out), copied in; required
    std::string pose_model = "COCO18";  // what OpenPose will be run with (COCO18, BODY25, BODY25B)
    size_t frames = 0;                  // stop after this many framesets (0: by seconds)
    double seconds = 0;                 // stop after this much stream time (0: by frames)
    bool overwrite = false;
    bool color = true;  // write the colour PNGs (OpenPose needs them)
    // A live folder for `ssm perceive --source folder:OUT` (REQ-PER-014):
    // written into OUT itself, session.json without frames before the first
    // frame, each PNG renamed into place once complete; at the end
    // session.json gains its frames (a recorded session).
    bool live = false;
    // When given, nonzero ends the capture after the frameset being taken,
    // as its limit would (ssm capture: SIGINT, SIGTERM); then neither a frame
    // count nor a duration is needed.
    const volatile std::sig_atomic_t* stop = nullptr;
};

struct CaptureSummary {
    size_t frames = 0;                // written
    size_t skipped_incomplete = 0;    // framesets without depth or colour after alignment
    size_t skipped_out_of_order = 0;  // timestamp not after the previous one (dropped: t must increase)
    double duration_s = 0;            // last t
    float depth_scale = 0;
    int width = 0, height = 0;
};

// The writer: pulls framesets from `next` (false: no more) until the frame
// or time limit, aligns depth to colour, writes the session. Throws
// CaptureError naming the frame and what is wrong; on any error the partial
// folder is removed and nothing is left at `out`. Live (o.live): progress(1)
// comes once session.json and the first frame are in place; on an error
// before the first frame nothing of it is left at `out` (a folder it was
// to replace, o.overwrite, is replaced only at the first frame), after it the frames
// already published stay (a reader may have taken them) with the live
// session.json, and no temporary.
CaptureSummary capture(const std::function<bool(rs2::frameset&)>& next, float depth_scale, const CaptureOptions& o,
                       const std::function<void(size_t)>& progress = {});

// From a device (serial, or "" for the first) or a .bag recording (bag != ""),
// at width x height and fps for both streams (Z16 depth, RGB8 colour).
CaptureSummary capture_pipeline(const std::string& serial, const std::string& bag, int width, int height, int fps,
                                const CaptureOptions& o, const std::function<void(size_t)>& progress = {});

}  // namespace ssm::realsense
