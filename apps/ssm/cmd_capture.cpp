// `ssm capture --out SESSION --calibration FILE [--frames N | --seconds S] [options]`
// Implements: REQ-PER-007, REQ-PER-008, REQ-PER-014
// SPDX-License-Identifier: Apache-2.0
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli.hpp"
#ifdef SSM_HAVE_REALSENSE
#include "ssm/json/strict.hpp"
#include "ssm/realsense/capture.hpp"
#endif

namespace ssm::cli {
namespace {
std::string build_note() {
#ifdef SSM_HAVE_REALSENSE
    return "with librealsense " + std::to_string(RS2_API_MAJOR_VERSION) + "." + std::to_string(RS2_API_MINOR_VERSION) +
           "." + std::to_string(RS2_API_PATCH_VERSION) + ".\n";
#else
    return "without librealsense.\n";
#endif
}
}  // namespace

const CommandSpec& capture_spec() {
    static const CommandSpec spec{
        "capture",
        "--out SESSION --calibration FILE [--frames N | --seconds S] [--live]",
        std::string("Live RealSense capture (librealsense2) into the recorded-session layout of\n"
                    "spec/session.md: depth aligned to colour (rs2::align), 16-bit depth and colour\n"
                    "PNGs, the colour stream's intrinsics with the device's depth scale, the\n"
                    "calibration (copied), and session.json. Then run OpenPose on the colour frames,\n"
                    "  openpose --image_dir SESSION/color --write_json SESSION/keypoints\n"
                    "and `ssm lift SESSION` or `ssm replay SESSION`. Written as SESSION.partial and\n"
                    "renamed at the end: a failed or killed capture leaves nothing at SESSION\n"
                    "(without --live).\n"
                    "Frames whose timestamp does not increase are dropped and counted. Without\n"
                    "--frames or --seconds it records until SIGINT (Ctrl-C) or SIGTERM; either signal\n"
                    "also ends a limited capture early, and the session is then finished as at its\n"
                    "limit.\n"
                    "\n"
                    "--live writes SESSION as a live folder for `ssm perceive`'s source\n"
                    "folder:SESSION (spec/channel.md) instead: SESSION itself, its session.json\n"
                    "(without frames), intrinsics and calibration before the first frame, then each\n"
                    "frame's depth and colour PNG written under a hidden name and renamed into place,\n"
                    "depth first; its modification time, the frame's capture time there (ASM-14), is\n"
                    "set to the frameset's arrival at the host when librealsense gives it.\n"
                    "Once the first frame is in, \"session ready\" is printed: start perceive then (it\n"
                    "takes the frames completed after its start). OpenPose must write\n"
                    "SESSION/keypoints/N_keypoints.json for each colour frame N as it comes (OpenPose\n"
                    "itself is not part of ssm-kernel). At the end session.json gains its frames, so\n"
                    "SESSION is also a recorded session. On a failure after the first frame, the\n"
                    "frames already published stay (perceive may have sent them) with the live\n"
                    "session.json, and the message says how many; before it nothing of it is left, and\n"
                    "a SESSION it was to replace (--force) stays until the first frame replaces it.\n"
                    "\n"
                    "Only in builds configured with -DSSM_WITH_REALSENSE=ON (the SDK is not a Debian\n"
                    "package; scripts/build_librealsense.sh builds it). This build: " +
                    build_note()),
        {{"out", "SESSION", "output session folder"},
         {"calibration", "FILE", "camera-to-robot calibration (ssm calibrate --out)"},
         {"frames", "N", "frames to record"},
         {"seconds", "S", "seconds to record"},
         {"serial", "SERIAL", "the device with this serial number (default: the first)"},
         {"bag", "FILE", "play a .bag recording instead of a device"},
         {"width", "W", "stream width (default 640)"},
         {"height", "H", "stream height (default 480)"},
         {"fps", "F", "frame rate (default 30)"},
         {"pose-model", "M", "COCO18, BODY25 or BODY25B (written into session.json)"},
         {"no-color", "", "no colour images"},
         {"live", "", "write SESSION as a live folder (ssm perceive's source folder:SESSION)"},
         {"force", "", "replace an existing SESSION"}}};
    return spec;
}

#ifdef SSM_HAVE_REALSENSE
namespace {
volatile std::sig_atomic_t g_capture_stop = 0;
extern "C" void on_capture_stop(int) { g_capture_stop = 1; }

// The options of a capture, each checked (UsageError names the bad one).
realsense::CaptureOptions capture_options(const Args& a) {
    if (!a.positional.empty())
        throw UsageError("unexpected argument '" + a.positional[0] + "' (see --help)");
    if (!a.get("out"))
        throw UsageError("--out SESSION is required");
    if (!a.get("calibration"))
        throw UsageError("--calibration FILE is required (ssm calibrate --out writes one)");
    if (a.get("frames") && a.get("seconds"))
        throw UsageError("give at most one of --frames N and --seconds S");
    if (a.get("serial") && a.get("bag"))
        throw UsageError("give --serial or --bag, not both");
    realsense::CaptureOptions o;
    o.out = *a.get("out");
    o.calibration = *a.get("calibration");
    o.pose_model = a.get("pose-model").value_or("COCO18");
    o.overwrite = a.get("force").has_value();
    o.color = !a.get("no-color").has_value();
    o.live = a.get("live").has_value();
    o.stop = &g_capture_stop;
    o.frames = size_t(whole_option(a, "frames", 0, 1, 10000000));
    if (auto s = a.get("seconds")) {
        o.seconds = ssm::json::decimal(*s).value_or(0.0);
        if (!(o.seconds > 0) || o.seconds > 1e6)
            throw UsageError("--seconds: '" + *s + "' must be a positive number of seconds");
    }
    return o;
}
}  // namespace
#endif

int cmd_capture(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, capture_spec());
    if (a.help) {
        out << help_text(capture_spec());
        return 0;
    }
#ifndef SSM_HAVE_REALSENSE
    (void)err;
    throw UsageError(
        "this build has no RealSense support: configure with -DSSM_WITH_REALSENSE=ON after "
        "scripts/build_librealsense.sh (README.md, \"Live capture\")");
#else
    const realsense::CaptureOptions o = capture_options(a);
    const int w = int(whole_option(a, "width", 640, 1, 10000)), h = int(whole_option(a, "height", 480, 1, 10000)),
              fps = int(whole_option(a, "fps", 30, 1, 1000));
    err << "ssm capture: "
        << (a.get("bag") ? "recording " + *a.get("bag") : "device " + a.get("serial").value_or("(first)")) << " -> "
        << o.out << (o.frames == 0 && !(o.seconds > 0) ? " until SIGINT (Ctrl-C) or SIGTERM" : "") << "\n";
    struct sigaction sa {};
    sa.sa_handler = on_capture_stop;
    sa.sa_flags = SA_RESTART;  // only the flag: librealsense's own calls go on
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    try {
        const realsense::CaptureSummary s = realsense::capture_pipeline(
            a.get("serial").value_or(""), a.get("bag").value_or(""), w, h, fps, o, [&](size_t n) {
                if (o.live && n == 1)
                    err << "ssm capture: session ready: " << o.out << " (ssm perceive CELL --source folder:" << o.out
                        << ")\n";
                if (n % 30 == 0)
                    err << "  " << n << " frames\n";
            });
        err << "ssm capture: " << s.frames << " frames (" << s.width << "x" << s.height << ", " << s.duration_s
            << " s, depth scale " << s.depth_scale << " m); skipped " << s.skipped_incomplete << " incomplete, "
            << s.skipped_out_of_order << " out of order" << (g_capture_stop ? "; ended by a signal" : "") << "\n";
        out << o.out << "\n";
    } catch (const realsense::CaptureError& e) {
        err << "ssm capture: " << e.what() << "\n";
        return 1;
    }
    return 0;
#endif
}

}  // namespace ssm::cli
