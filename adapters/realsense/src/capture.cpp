// Implements: REQ-PER-007
// SPDX-License-Identifier: Apache-2.0
#include "ssm/realsense/capture.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"

namespace ssm::realsense {
namespace fs = std::filesystem;
namespace {

void write_text(const fs::path& f, const std::string& text) {
    std::ofstream o(f);
    if (!o) throw CaptureError(f.string() + ": cannot write");
    o << text;
    if (!o) throw CaptureError(f.string() + ": write failed");
}

// rs2_distortion values in librealsense's order (none, modified Brown-Conrady,
// inverse Brown-Conrady, F-theta, Brown-Conrady, Kannala-Brandt 4), which
// perception::Distortion follows.
perception::Distortion model_of(rs2_distortion d) {
    switch (int(d)) {
        case 0: return perception::Distortion::None;
        case 1: return perception::Distortion::ModifiedBrownConrady;
        case 2: return perception::Distortion::InverseBrownConrady;
        case 3: return perception::Distortion::FTheta;
        case 4: return perception::Distortion::BrownConrady;
        case 5: return perception::Distortion::KannalaBrandt4;
        default: throw CaptureError("colour stream: unknown distortion model " + std::to_string(int(d)));
    }
}

// The decimal a float was written as (0.001f -> 0.001, not 0.0010000000475).
double shortest(float f) {
    char b[32];
    for (int prec = 1; prec <= 9; ++prec) {
        std::snprintf(b, sizeof b, "%.*g", prec, double(f));
        if (std::strtof(b, nullptr) == f) break;
    }
    return std::strtod(b, nullptr);
}

}  // namespace

CaptureSummary capture(const std::function<bool(rs2::frameset&)>& next, float depth_scale, const CaptureOptions& o,
                       const std::function<void(size_t)>& progress) {
    if (o.out.empty()) throw CaptureError("no output folder");
    if (o.frames == 0 && !(o.seconds > 0)) throw CaptureError("give a frame count or a duration");
    if (!(depth_scale > 0) || !std::isfinite(depth_scale)) throw CaptureError("depth scale " + std::to_string(depth_scale) + " is not positive");
    if (o.pose_model != "COCO18" && o.pose_model != "BODY25" && o.pose_model != "BODY25B")
        throw CaptureError("pose model '" + o.pose_model + "' (COCO18, BODY25, BODY25B)");
    const fs::path target(o.out);
    if (fs::exists(target) && !o.overwrite) throw CaptureError(o.out + ": already exists (use --force to replace it)");
    // The calibration is read (and so checked) before anything is written.
    try {
        perception::load_calibration(o.calibration);
    } catch (const std::exception& e) {
        throw CaptureError(std::string("calibration: ") + e.what());
    }
    fs::path tmp = target;
    tmp += ".partial";
    fs::remove_all(tmp);
    CaptureSummary s;
    s.depth_scale = depth_scale;
    try {
        fs::create_directories(tmp / "depth");
        fs::create_directories(tmp / "keypoints");
        if (o.color) fs::create_directories(tmp / "color");
        rs2::align align(RS2_STREAM_COLOR);
        nlohmann::json frames = nlohmann::json::array(), intr;
        double t0 = 0, last = -1;
        bool extrinsics_checked = false;
        rs2::frameset fs_in;
        while ((o.frames == 0 || s.frames < o.frames) && next(fs_in)) {
            if (!fs_in.get_depth_frame() || !fs_in.get_color_frame()) {  // the syncer found no partner
                ++s.skipped_incomplete;
                continue;
            }
            if (!extrinsics_checked) {
                // rs2::align needs the depth-to-colour extrinsics; without them
                // librealsense 2.13 crashes instead of failing, so ask first.
                try {
                    fs_in.get_depth_frame().get_profile().get_extrinsics_to(fs_in.get_color_frame().get_profile());
                } catch (const rs2::error& e) {
                    throw CaptureError(std::string("the source has no depth-to-colour extrinsics (") + e.what() +
                                       "): depth cannot be aligned to colour");
                }
            }
            extrinsics_checked = true;
            rs2::frameset al = align.process(fs_in);
            rs2::depth_frame depth = al.get_depth_frame();
            rs2::video_frame color = al.get_color_frame();
            if (!depth || !color) {
                ++s.skipped_incomplete;
                continue;
            }
            const double stamp = color.get_timestamp() / 1000.0;
            if (!std::isfinite(stamp)) {  // a time the session cannot order
                ++s.skipped_out_of_order;
                continue;
            }
            if (s.frames == 0) t0 = stamp;
            const double t = stamp - t0;
            if (s.frames > 0 && !(t > last)) {
                ++s.skipped_out_of_order;
                continue;
            }
            if (o.seconds > 0 && t > o.seconds) break;
            const int w = color.get_width(), h = color.get_height();
            if (s.frames == 0) {
                const rs2_intrinsics in = color.get_profile().as<rs2::video_stream_profile>().get_intrinsics();
                s.width = w;
                s.height = h;
                intr = {{"width", in.width}, {"height", in.height}, {"ppx", in.ppx}, {"ppy", in.ppy}, {"fx", in.fx}, {"fy", in.fy},
                        {"model", perception::distortion_name(model_of(in.model))},
                        {"coeffs", {in.coeffs[0], in.coeffs[1], in.coeffs[2], in.coeffs[3], in.coeffs[4]}},
                        {"depth_scale", shortest(depth_scale)}};
            } else if (w != s.width || h != s.height) {
                throw CaptureError("frame " + std::to_string(s.frames) + ": colour is " + std::to_string(w) + "x" + std::to_string(h) +
                                   ", the session's first frame " + std::to_string(s.width) + "x" + std::to_string(s.height));
            }
            if (depth.get_width() != w || depth.get_height() != h)
                throw CaptureError("frame " + std::to_string(s.frames) + ": aligned depth is not the colour frame's size");
            char name[32];
            std::snprintf(name, sizeof name, "%06zu", s.frames);
            const std::string dp = std::string("depth/") + name + ".png";
            const cv::Mat d(h, w, CV_16UC1, const_cast<void*>(depth.get_data()), size_t(depth.get_stride_in_bytes()));
            if (!cv::imwrite((tmp / dp).string(), d)) throw CaptureError((tmp / dp).string() + ": cannot write PNG");
            nlohmann::json fr = {{"t", t}, {"keypoints", std::string("keypoints/") + name + "_keypoints.json"}, {"depth", dp}};
            if (o.color) {
                const rs2_format f = color.get_profile().format();
                if (f != RS2_FORMAT_RGB8 && f != RS2_FORMAT_BGR8)
                    throw CaptureError("colour format " + std::string(rs2_format_to_string(f)) + " (RGB8 or BGR8 are written)");
                const cv::Mat c(h, w, CV_8UC3, const_cast<void*>(color.get_data()), size_t(color.get_stride_in_bytes()));
                cv::Mat bgr;
                if (f == RS2_FORMAT_RGB8) cv::cvtColor(c, bgr, cv::COLOR_RGB2BGR);
                else bgr = c;
                const std::string cp = std::string("color/") + name + ".png";
                if (!cv::imwrite((tmp / cp).string(), bgr)) throw CaptureError((tmp / cp).string() + ": cannot write PNG");
                fr["color"] = cp;
            }
            frames.push_back(fr);
            last = t;
            s.duration_s = t;
            ++s.frames;
            if (progress) progress(s.frames);
        }
        if (s.frames == 0) throw CaptureError("no complete frame (depth and colour) was received");
        write_text(tmp / "intrinsics.json", intr.dump(1) + "\n");
        fs::copy_file(o.calibration, tmp / "calibration.json");  // byte for byte (keeps its fit record)
        const nlohmann::json sj = {{"format", "ssm-session/1"},
                                   {"pose_model", o.pose_model},
                                   {"intrinsics", "intrinsics.json"},
                                   {"calibration", "calibration.json"},
                                   {"depth_scale", shortest(depth_scale)},
                                   {"capture", {{"generator", "ssm capture"}, {"librealsense", std::to_string(RS2_API_MAJOR_VERSION) + "." + std::to_string(RS2_API_MINOR_VERSION) + "." +
                                                                    std::to_string(RS2_API_PATCH_VERSION)},
                                                {"skipped_incomplete", s.skipped_incomplete},
                                                {"skipped_out_of_order", s.skipped_out_of_order}}},
                                   {"frames", frames}};
        write_text(tmp / "session.json", sj.dump(1) + "\n");
        if (fs::exists(target)) fs::remove_all(target);
        fs::rename(tmp, target);
    } catch (const rs2::error& e) {
        fs::remove_all(tmp);
        throw CaptureError(std::string("librealsense: ") + e.get_failed_function() + ": " + e.what());
    } catch (...) {
        fs::remove_all(tmp);
        throw;
    }
    return s;
}

CaptureSummary capture_pipeline(const std::string& serial, const std::string& bag, int width, int height, int fps,
                                const CaptureOptions& o, const std::function<void(size_t)>& progress) {
    try {
        rs2::config cfg;
        if (!bag.empty()) {
            if (!fs::exists(bag)) throw CaptureError(bag + ": cannot open file");
            cfg.enable_device_from_file(bag, false);
        } else {
            if (!serial.empty()) cfg.enable_device(serial);
            cfg.enable_stream(RS2_STREAM_DEPTH, width, height, RS2_FORMAT_Z16, fps);
            cfg.enable_stream(RS2_STREAM_COLOR, width, height, RS2_FORMAT_RGB8, fps);
        }
        rs2::pipeline pipe;
        rs2::pipeline_profile prof = pipe.start(cfg);
        float scale = 0;
        for (rs2::sensor& sn : prof.get_device().query_sensors())
            if (rs2::depth_sensor ds = sn.as<rs2::depth_sensor>()) scale = ds.get_depth_scale();
        if (!(scale > 0)) throw CaptureError("the device reports no depth sensor (no depth scale)");
        // A live device must deliver; a recording ends (wait_for_frames then times out).
        auto next = [&](rs2::frameset& f) {
            try {
                f = pipe.wait_for_frames(bag.empty() ? 5000 : 1000);
                return true;
            } catch (const rs2::error&) {
                if (!bag.empty()) return false;
                throw;
            }
        };
        CaptureSummary s = capture(next, scale, o, progress);
        pipe.stop();
        return s;
    } catch (const rs2::error& e) {
        throw CaptureError(std::string("librealsense: ") + e.get_failed_function() + ": " + e.what());
    }
}

}  // namespace ssm::realsense
