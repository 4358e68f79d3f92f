// Implements: REQ-PER-007
// SPDX-License-Identifier: Apache-2.0
#include "ssm/realsense/capture.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"
#include "ssm/perception/png.hpp"
#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"

namespace ssm::realsense {
namespace fs = std::filesystem;
namespace {

void write_text(const fs::path& f, const std::string& text) {
    std::ofstream o(f);
    if (!o)
        throw CaptureError(f.string() + ": cannot write");
    o << text;
    o.close();
    if (!o)
        throw CaptureError(f.string() + ": write failed");
}

// rs2_distortion values in librealsense's order (none, modified Brown-Conrady,
// inverse Brown-Conrady, F-theta, Brown-Conrady, Kannala-Brandt 4), which
// perception::Distortion follows.
perception::Distortion model_of(rs2_distortion d) {
    switch (int(d)) {
        case 0:
            return perception::Distortion::None;
        case 1:
            return perception::Distortion::ModifiedBrownConrady;
        case 2:
            return perception::Distortion::InverseBrownConrady;
        case 3:
            return perception::Distortion::FTheta;
        case 4:
            return perception::Distortion::BrownConrady;
        case 5:
            return perception::Distortion::KannalaBrandt4;
        default:
            throw CaptureError("colour stream: unknown distortion model " + std::to_string(int(d)));
    }
}

// The decimal a float was written as (0.001f -> 0.001, not 0.0010000000475).
double shortest(float f) {
    char b[32];
    for (int prec = 1; prec <= 9; ++prec) {
        std::snprintf(b, sizeof b, "%.*g", prec, double(f));
        if (std::strtof(b, nullptr) == f)
            break;
    }
    return std::strtod(b, nullptr);
}

// Refuses options and inputs that cannot make a session, before anything is written.
void check_options(float depth_scale, const CaptureOptions& o) {
    if (o.out.empty())
        throw CaptureError("no output folder");
    if (o.frames == 0 && !(o.seconds > 0) && o.stop == nullptr)
        throw CaptureError("give a frame count, a duration or a stop flag");
    if (!(depth_scale > 0) || !std::isfinite(depth_scale))
        throw CaptureError("depth scale " + std::to_string(depth_scale) + " is not positive");
    if (o.pose_model != "COCO18" && o.pose_model != "BODY25" && o.pose_model != "BODY25B")
        throw CaptureError("pose model '" + o.pose_model + "' (COCO18, BODY25, BODY25B)");
    if (fs::exists(fs::path(o.out)) && !o.overwrite)
        throw CaptureError(o.out + ": already exists (use --force to replace it)");
    // The calibration is read (and so checked) before anything is written.
    try {
        perception::load_calibration(o.calibration);
    } catch (const std::exception& e) {
        throw CaptureError(std::string("calibration: ") + e.what());
    }
}

// Writes one session into `tmp`: frame by frame, then its description.
class SessionWriter {
public:
    // Live, the folder is made (an existing one replaced, --force) only at
    // the first frame: a capture that fails before it leaves the old one.
    SessionWriter(const fs::path& tmp, const CaptureOptions& o, float depth_scale) : tmp_(tmp), o_(o) {
        s_.depth_scale = depth_scale;
        if (!o_.live)
            make_folders();
    }

    // False when the time limit is passed (the capture ends).
    bool take(const rs2::frameset& fs_in) {
        if (!fs_in.get_depth_frame() || !fs_in.get_color_frame()) {  // the syncer found no partner
            ++s_.skipped_incomplete;
            return true;
        }
        check_extrinsics(fs_in);
        const int64_t arrival = arrival_ns(fs_in);  // before the alignment and the writing
        rs2::frameset al = align_.process(fs_in);
        rs2::depth_frame depth = al.get_depth_frame();
        rs2::video_frame color = al.get_color_frame();
        if (!depth || !color) {
            ++s_.skipped_incomplete;
            return true;
        }
        const double stamp = color.get_timestamp() / 1000.0;
        if (!std::isfinite(stamp)) {  // a time the session cannot order
            ++s_.skipped_out_of_order;
            return true;
        }
        if (s_.frames == 0)
            t0_ = stamp;
        const double t = stamp - t0_;
        if (s_.frames > 0 && !(t > last_)) {
            ++s_.skipped_out_of_order;
            return true;
        }
        if (o_.seconds > 0 && t > o_.seconds)
            return false;
        write_frame(depth, color, t, arrival);
        return true;
    }

    const CaptureSummary& summary() const { return s_; }
    // Live: true once the folder was made (at the first frame).
    bool started() const { return started_; }

    void finish() {
        if (s_.frames == 0)
            throw CaptureError("no complete frame (depth and colour) was received");
        if (o_.live)
            put("session.json", session_json(true).dump(1) + "\n");
        else
            write_description();
    }

private:
    // session.json: with its frames (a recorded session) or without (a live folder's, REQ-CHN-014).
    nlohmann::json session_json(bool with_frames) const {
        nlohmann::json sj = {
            {"format", "ssm-session/1"},
            {"pose_model", o_.pose_model},
            {"intrinsics", "intrinsics.json"},
            {"calibration", "calibration.json"},
            {"depth_scale", shortest(s_.depth_scale)},
            {"capture",
             {{"generator", "ssm capture"},
              {"librealsense", std::to_string(RS2_API_MAJOR_VERSION) + "." + std::to_string(RS2_API_MINOR_VERSION) +
                                   "." + std::to_string(RS2_API_PATCH_VERSION)},
              {"skipped_incomplete", s_.skipped_incomplete},
              {"skipped_out_of_order", s_.skipped_out_of_order}}}};
        if (with_frames)
            sj["frames"] = frames_;
        return sj;
    }

    // A file of the session: in place (into the folder renamed at the end),
    // or live through the output module (whole when it appears).
    void put(const char* name, const std::string& text) const {
        const std::string f = (tmp_ / name).string();
        if (!o_.live) {
            write_text(f, text);
            return;
        }
        try {
            output::write_file(f, text);
        } catch (const output::OutputError& e) {
            throw CaptureError(e.what());
        }
    }

    // intrinsics.json, the calibration (byte for byte: it keeps its fit
    // record) and session.json; live, session.json has no frames yet.
    void write_description() const {
        put("intrinsics.json", intr_.dump(1) + "\n");
        try {
            put("calibration.json", json::read_file(o_.calibration, size_t(1) << 20));
        } catch (const json::InputError& e) {
            throw CaptureError(std::string("calibration: ") + e.what());
        }
        put("session.json", session_json(!o_.live).dump(1) + "\n");
    }

    // A PNG of the session: in place, or published (live, with its
    // modification time when mtime_ns >= 0).
    void png(const std::string& rel, const cv::Mat& m, int64_t mtime_ns = -1) const {
        const std::string path = (tmp_ / rel).string();
        if (!(o_.live ? perception::publish_png(path, m, mtime_ns) : perception::write_png(path, m)))
            throw CaptureError(path + ": cannot write PNG");
    }

    // rs2::align needs the depth-to-colour extrinsics; without them
    // librealsense 2.13 crashes instead of failing, so ask first.
    void check_extrinsics(const rs2::frameset& fs_in) {
        if (extrinsics_checked_)
            return;
        try {
            fs_in.get_depth_frame().get_profile().get_extrinsics_to(fs_in.get_color_frame().get_profile());
        } catch (const rs2::error& e) {
            throw CaptureError(std::string("the source has no depth-to-colour extrinsics (") + e.what() +
                               "): depth cannot be aligned to colour");
        }
        extrinsics_checked_ = true;
    }

    // The first frame fixes the size and the intrinsics; every later one must have that size.
    void check_size(const rs2::depth_frame& depth, const rs2::video_frame& color) {
        const int w = color.get_width(), h = color.get_height();
        if (s_.frames == 0) {
            const rs2_intrinsics in = color.get_profile().as<rs2::video_stream_profile>().get_intrinsics();
            s_.width = w;
            s_.height = h;
            intr_ = {{"width", in.width},
                     {"height", in.height},
                     {"ppx", in.ppx},
                     {"ppy", in.ppy},
                     {"fx", in.fx},
                     {"fy", in.fy},
                     {"model", perception::distortion_name(model_of(in.model))},
                     {"coeffs", {in.coeffs[0], in.coeffs[1], in.coeffs[2], in.coeffs[3], in.coeffs[4]}},
                     {"depth_scale", shortest(s_.depth_scale)}};
        } else if (w != s_.width || h != s_.height) {
            throw CaptureError("frame " + std::to_string(s_.frames) + ": colour is " + std::to_string(w) + "x" +
                               std::to_string(h) + ", the session's first frame " + std::to_string(s_.width) + "x" +
                               std::to_string(s_.height));
        }
        if (depth.get_width() != w || depth.get_height() != h)
            throw CaptureError("frame " + std::to_string(s_.frames) + ": aligned depth is not the colour frame's size");
    }

    // The colour PNG (BGR on disk), its path in the session.
    std::string write_color(const rs2::video_frame& color, const char* name) const {
        const rs2_format f = color.get_profile().format();
        if (f != RS2_FORMAT_RGB8 && f != RS2_FORMAT_BGR8)
            throw CaptureError("colour format " + std::string(rs2_format_to_string(f)) + " (RGB8 or BGR8 are written)");
        const cv::Mat c(color.get_height(), color.get_width(), CV_8UC3, const_cast<void*>(color.get_data()),
                        size_t(color.get_stride_in_bytes()));
        cv::Mat bgr;
        if (f == RS2_FORMAT_RGB8)
            cv::cvtColor(c, bgr, cv::COLOR_RGB2BGR);
        else
            bgr = c;
        const std::string cp = std::string("color/") + name + ".png";
        png(cp, bgr);
        return cp;
    }

    // Live, the depth file's modification time is the frame's capture time
    // for the folder source (ASM-14): the frameset's arrival at the host,
    // the earlier of its depth's and colour's librealsense TIME_OF_ARRIVAL
    // (ms, system clock), when both carry it and it is not in the future;
    // else -1 (the time of the write).
    static int64_t arrival_ns(const rs2::frameset& fs_in) {
        const rs2::frame fr[2] = {fs_in.get_depth_frame(), fs_in.get_color_frame()};
        int64_t ms = INT64_MAX;
        for (const rs2::frame& f : fr) {
            if (!f.supports_frame_metadata(RS2_FRAME_METADATA_TIME_OF_ARRIVAL))
                return -1;
            ms = std::min<int64_t>(ms, f.get_frame_metadata(RS2_FRAME_METADATA_TIME_OF_ARRIVAL));
        }
        const int64_t now_ms =
            std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
        return ms > 0 && ms <= now_ms ? ms * 1000000 : -1;
    }

    void write_frame(const rs2::depth_frame& depth, const rs2::video_frame& color, double t, int64_t arrival) {
        check_size(depth, color);
        char name[32];
        std::snprintf(name, sizeof name, "%06zu", s_.frames);
        const std::string dp = std::string("depth/") + name + ".png";
        const cv::Mat d(depth.get_height(), depth.get_width(), CV_16UC1, const_cast<void*>(depth.get_data()),
                        size_t(depth.get_stride_in_bytes()));
        if (o_.live && s_.frames == 0) {  // a reader of the live folder starts from session.json
            started_ = true;
            fs::remove_all(tmp_);
            make_folders();
            write_description();
        }
        png(dp, d, arrival);
        nlohmann::json fr = {
            {"t", t}, {"keypoints", std::string("keypoints/") + name + "_keypoints.json"}, {"depth", dp}};
        if (o_.color)
            fr["color"] = write_color(color, name);
        frames_.push_back(fr);
        last_ = t;
        s_.duration_s = t;
        ++s_.frames;
    }

    const fs::path tmp_;
    const CaptureOptions& o_;
    CaptureSummary s_;
    rs2::align align_{RS2_STREAM_COLOR};
    nlohmann::json frames_ = nlohmann::json::array(), intr_;
    double t0_ = 0, last_ = -1;
    bool extrinsics_checked_ = false;
    bool started_ = false;

    void make_folders() const {
        fs::create_directories(tmp_ / "depth");
        fs::create_directories(tmp_ / "keypoints");
        if (o_.color)
            fs::create_directories(tmp_ / "color");
    }
};

// Frames from `next` into w until the frame limit or the end of the source.
void run(SessionWriter& w, const std::function<bool(rs2::frameset&)>& next, const CaptureOptions& o,
         const std::function<void(size_t)>& progress) {
    rs2::frameset fs_in;
    while (!(o.stop != nullptr && *o.stop != 0) && (o.frames == 0 || w.summary().frames < o.frames) && next(fs_in)) {
        const size_t before = w.summary().frames;
        if (!w.take(fs_in))
            break;
        if (progress && w.summary().frames != before)
            progress(w.summary().frames);
    }
    w.finish();
}

CaptureError librealsense_error(const rs2::error& e) {
    return CaptureError(std::string("librealsense: ") + e.get_failed_function() + ": " + e.what());
}

// Live: into the folder itself; what was published stays on failure. Before
// the first frame was published: the folder this capture began is removed,
// and a folder that was there (--force) stays unless the capture began its own.
// Implements: REQ-PER-014
CaptureSummary capture_live(const std::function<bool(rs2::frameset&)>& next, float depth_scale, const CaptureOptions& o,
                            const std::function<void(size_t)>& progress) {
    const fs::path dir(o.out);
    std::optional<SessionWriter> w;
    size_t published = 0;
    const auto undo = [&] {
        if (published == 0 && w && w->started())
            fs::remove_all(dir);
    };
    const auto note = [&](const std::string& what) {
        undo();
        if (published == 0)
            return CaptureError(what);
        return CaptureError(what + " (" + o.out + " keeps the " + std::to_string(published) +
                            " frames published before it, with the live session.json)");
    };
    try {
        w.emplace(dir, o, depth_scale);
        run(*w, next, o, [&](size_t n) {
            published = n;
            if (progress)
                progress(n);
        });
        return w->summary();
    } catch (const rs2::error& e) {
        throw note(librealsense_error(e).what());
    } catch (const CaptureError& e) {
        throw note(e.what());
    } catch (...) {
        undo();
        throw;
    }
}
}  // namespace

CaptureSummary capture(const std::function<bool(rs2::frameset&)>& next, float depth_scale, const CaptureOptions& o,
                       const std::function<void(size_t)>& progress) {
    check_options(depth_scale, o);
    if (o.live)
        return capture_live(next, depth_scale, o, progress);
    const fs::path target(o.out);
    fs::path tmp = target;
    tmp += ".partial";
    fs::remove_all(tmp);
    try {
        SessionWriter w(tmp, o, depth_scale);
        run(w, next, o, progress);
        if (fs::exists(target))
            fs::remove_all(target);
        fs::rename(tmp, target);
        return w.summary();
    } catch (const rs2::error& e) {
        fs::remove_all(tmp);
        throw librealsense_error(e);
    } catch (...) {
        fs::remove_all(tmp);
        throw;
    }
}

CaptureSummary capture_pipeline(const std::string& serial, const std::string& bag, int width, int height, int fps,
                                const CaptureOptions& o, const std::function<void(size_t)>& progress) {
    try {
        rs2::config cfg;
        if (!bag.empty()) {
            if (!fs::exists(bag))
                throw CaptureError(bag + ": cannot open file");
            cfg.enable_device_from_file(bag, false);
        } else {
            if (!serial.empty())
                cfg.enable_device(serial);
            cfg.enable_stream(RS2_STREAM_DEPTH, width, height, RS2_FORMAT_Z16, fps);
            cfg.enable_stream(RS2_STREAM_COLOR, width, height, RS2_FORMAT_RGB8, fps);
        }
        rs2::pipeline pipe;
        rs2::pipeline_profile prof = pipe.start(cfg);
        float scale = 0;
        for (rs2::sensor& sn : prof.get_device().query_sensors())
            if (rs2::depth_sensor ds = sn.as<rs2::depth_sensor>())
                scale = ds.get_depth_scale();
        if (!(scale > 0))
            throw CaptureError("the device reports no depth sensor (no depth scale)");
        // A live device must deliver; a recording ends (wait_for_frames then times out).
        auto next = [&](rs2::frameset& f) {
            try {
                f = pipe.wait_for_frames(bag.empty() ? 5000 : 1000);
                return true;
            } catch (const rs2::error&) {
                if (!bag.empty())
                    return false;
                throw;
            }
        };
        CaptureSummary s = capture(next, scale, o, progress);
        pipe.stop();
        return s;
    } catch (const rs2::error& e) {
        throw librealsense_error(e);
    }
}

}  // namespace ssm::realsense
