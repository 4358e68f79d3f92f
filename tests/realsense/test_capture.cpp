// `ssm capture`'s writer on a librealsense software device: the simulator's
// depth and colour frames go in as a D435-like camera's streams, through
// librealsense's syncer and rs2::align, into the session layout; the session
// then lifts like the simulator's own. Built only with SSM_WITH_REALSENSE.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <unistd.h>

#include <librealsense2/hpp/rs_internal.hpp>
#include <librealsense2/rs.hpp>
#include <opencv2/imgproc.hpp>

#include "ssm/perception/lift.hpp"
#include "ssm/perception/png.hpp"
#include "ssm/perception/openpose.hpp"
#include "ssm/perception/session.hpp"
#include "ssm/pipeline/live_folder.hpp"
#include "ssm/realsense/capture.hpp"
#include "ssm/sim/scene.hpp"

namespace fs = std::filesystem;
using namespace ssm;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("ssm_test_capture_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d / name;
}

// A software D435: depth (Z16) and colour (RGB8) with the simulator camera's
// intrinsics, identity extrinsics (the simulator renders depth in the colour
// frame), depth units 1 mm.
struct SoftCamera {
    rs2::software_device dev;
    rs2::software_sensor depth = dev.add_sensor("Depth");
    rs2::software_sensor color = dev.add_sensor("Color");
    rs2::stream_profile dp, cp;
    rs2::syncer sync;
    std::vector<std::vector<uint8_t>> keep;  // frame buffers outlive the frames (no deleter)

    bool started = false;
    explicit SoftCamera(const perception::Intrinsics& in, bool start = true) {
        rs2_intrinsics ri{};
        ri.width = in.width;
        ri.height = in.height;
        ri.ppx = float(in.ppx);
        ri.ppy = float(in.ppy);
        ri.fx = float(in.fx);
        ri.fy = float(in.fy);
        ri.model = RS2_DISTORTION_BROWN_CONRADY;
        dp = depth.add_video_stream({RS2_STREAM_DEPTH, 0, 0, in.width, in.height, 15, 2, RS2_FORMAT_Z16, ri});
        cp = color.add_video_stream({RS2_STREAM_COLOR, 0, 1, in.width, in.height, 15, 3, RS2_FORMAT_RGB8, ri});
        depth.add_read_only_option(RS2_OPTION_DEPTH_UNITS, 0.001f);
        dp.register_extrinsics_to(cp, {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}});
        dev.create_matcher(RS2_MATCHER_DEFAULT);
        if (!start) return;  // a recorder opens the sensors instead
        depth.open(dp);
        color.open(cp);
        depth.start(sync);
        color.start(sync);
        started = true;
    }
    ~SoftCamera() {
        if (!started) return;
        depth.stop();
        color.stop();
    }
    // arrival_ms >= 0: the frames' TIME_OF_ARRIVAL metadata (ms, system clock), as a device's.
    void push(const sim::SimFrame& f, double t_ms, int number, long long arrival_ms = -1) {
        if (arrival_ms >= 0) {
            depth.set_metadata(RS2_FRAME_METADATA_TIME_OF_ARRIVAL, arrival_ms);
            color.set_metadata(RS2_FRAME_METADATA_TIME_OF_ARRIVAL, arrival_ms);
        }
        keep.emplace_back(f.depth.raw.size() * 2);
        std::memcpy(keep.back().data(), f.depth.raw.data(), keep.back().size());
        depth.on_video_frame({keep.back().data(), [](void*) {}, f.depth.width * 2, 2, t_ms, RS2_TIMESTAMP_DOMAIN_HARDWARE_CLOCK, number,
                              dp});
        cv::Mat rgb;
        cv::cvtColor(f.color, rgb, cv::COLOR_BGR2RGB);
        keep.emplace_back(rgb.data, rgb.data + rgb.total() * 3);
        color.on_video_frame({keep.back().data(), [](void*) {}, rgb.cols * 3, 3, t_ms, RS2_TIMESTAMP_DOMAIN_HARDWARE_CLOCK, number, cp});
    }
};

fs::path calibration_file(const sim::Camera& cam) {
    const fs::path p = scratch("calibration.json");
    perception::save_calibration(p.string(), cam.pose, 0.0, 0.0, 0);
    return p;
}

}  // namespace

// Verifies: REQ-PER-007
TEST(Capture, SoftwareDeviceFramesBecomeASessionThatLiftsLikeTheSimulatorsOwn) {
    rs2::log_to_console(RS2_LOG_SEVERITY_WARN);
    const sim::Script script = sim::builtin_script("wrist");
    sim::SimParams p;
    p.noise.depth_sigma_at_1m = 0;  // noise-free depth: what align does to it shows
    p.noise.depth_holes = 0;
    const sim::Camera cam = sim::default_camera(p.width, p.height);
    SoftCamera sc(cam.in);
    std::vector<sim::SimFrame> sent;
    std::vector<size_t> complete;  // which sent frames came out of the syncer with both streams
    size_t k = 0;
    auto next = [&](rs2::frameset& fs_out) {
        if (k >= 8) return false;
        sent.push_back(sim::render_frame(script, p, cam, 10 * k));
        sc.push(sent.back(), 1000.0 * sent.back().t + 5000.0, int(k + 1));
        ++k;
        // The syncer may hand out a lone frame at start-up (the writer skips it).
        fs_out = sc.sync.wait_for_frames(2000);
        if (fs_out.get_depth_frame() && fs_out.get_color_frame()) {
            EXPECT_EQ(fs_out.get_depth_frame().get_frame_number(), fs_out.get_color_frame().get_frame_number());
            complete.push_back(size_t(fs_out.get_color_frame().get_frame_number() - 1));
        }
        return true;
    };
    realsense::CaptureOptions o;
    o.out = scratch("session").string();
    o.calibration = calibration_file(cam).string();
    o.frames = 5;
    const realsense::CaptureSummary s = realsense::capture(next, 0.001f, o);
    ASSERT_EQ(5u, s.frames);
    ASSERT_EQ(5u, complete.size());
    EXPECT_EQ(k - 5, s.skipped_incomplete);
    EXPECT_EQ(640, s.width);
    EXPECT_FALSE(fs::exists(o.out + ".partial"));
    // OpenPose's part: keypoint files next to the colour frames.
    for (size_t n = 0; n < 5; ++n) {
        char name[48];
        std::snprintf(name, sizeof name, "/keypoints/%06zu_keypoints.json", n);
        std::ofstream(o.out + name) << sim::openpose_json(sent[complete[n]].keypoints) << "\n";
    }
    const perception::Session ses = perception::load_session(o.out);
    ASSERT_EQ(5u, ses.frames.size());
    EXPECT_DOUBLE_EQ(0.0, ses.frames[0].t);
    EXPECT_NEAR(sent[complete[4]].t - sent[complete[0]].t, ses.frames[4].t, 1e-6);
    EXPECT_NEAR(cam.in.fx, ses.intrinsics.fx, 1e-3);
    EXPECT_NEAR(cam.in.ppy, ses.intrinsics.ppy, 1e-3);
    EXPECT_DOUBLE_EQ(0.001, ses.intrinsics.depth_scale);
    for (size_t n = 0; n < 5; ++n) {
        const sim::SimFrame& in = sent[complete[n]];
        // The depth went through rs2::align with identity extrinsics. It maps each
        // depth pixel's footprint and keeps the nearest depth where footprints
        // overlap, so a pixel may take a neighbour's value: within 1 % (+1 unit)
        // of what was sent at 98 % of the pixels.
        const perception::DepthImage d = perception::load_depth_png(ses.frames[n].depth);
        ASSERT_EQ(in.depth.raw.size(), d.raw.size());
        size_t same = 0;
        for (size_t i = 0; i < d.raw.size(); ++i) same += std::abs(int(d.raw[i]) - int(in.depth.raw[i])) <= 1 + in.depth.raw[i] / 100;
        EXPECT_GT(double(same) / double(d.raw.size()), 0.98) << "frame " << n;
        // And the keypoints lift to the same robot-frame points (within 1 cm).
        const auto f2d = perception::read_openpose(ses.frames[n].keypoints, ses.model);
        const auto mine = perception::lift_frame(ses, f2d, d);
        const auto ref = perception::lift_frame(ses, f2d, in.depth);
        ASSERT_EQ(ref.size(), mine.size());
        size_t compared = 0;
        for (size_t q = 0; q < ref.size(); ++q)
            for (size_t j = 0; j < ref[q].kp.size(); ++j)
                if (ref[q].kp[j].present && mine[q].kp[j].present) {
                    EXPECT_LT((ref[q].kp[j].p - mine[q].kp[j].p).norm(), 0.01) << "frame " << n << " keypoint " << j;
                    ++compared;
                }
        EXPECT_GT(compared, 5u) << "frame " << n;
    }
    const cv::Mat c = ssm::perception::read_png_bgr(ses.frames[2].color);
    ASSERT_FALSE(c.empty());
    EXPECT_EQ(0, cv::norm(c, sent[complete[2]].color, cv::NORM_INF));  // colour written as BGR again, bit for bit
}

// Verifies: REQ-PER-007
TEST(Capture, DropsFramesWhoseTimeDoesNotIncreaseAndLeavesNothingOnFailure) {
    const sim::Script script = sim::builtin_script("wrist");
    sim::SimParams p;
    p.color = true;
    const sim::Camera cam = sim::default_camera(p.width, p.height);
    // Two devices' framesets interleaved (as after a device reset or a looped
    // recording): each syncer is in order, the stream is not. The syncer drops
    // a late frame of its own, so the writer's rule is tested this way.
    SoftCamera a(cam.in), b(cam.in);
    struct Step {
        SoftCamera* cam;
        double t_ms;
    };
    const Step steps[] = {{&a, 900}, {&a, 1000}, {&a, 1100}, {&b, 800}, {&b, 1050}, {&a, 1200}};  // b's 800: its warm-up
    size_t k = 0;
    auto next = [&](rs2::frameset& fs_out) {
        if (k >= 6) return false;
        steps[k].cam->push(sim::render_frame(script, p, cam, k), steps[k].t_ms, int(k + 1));
        fs_out = steps[k].cam->sync.wait_for_frames(2000);
        ++k;
        return true;
    };
    realsense::CaptureOptions o;
    o.out = scratch("ordered").string();
    o.calibration = calibration_file(cam).string();
    o.frames = 10;
    const realsense::CaptureSummary s = realsense::capture(next, 0.001f, o);
    EXPECT_EQ(3u, s.frames);  // 1000, 1100, 1200
    EXPECT_EQ(2u, s.skipped_incomplete);  // the two warm-ups
    EXPECT_EQ(1u, s.skipped_out_of_order);  // b's 1050 after a's 1100
    const perception::Session ses = [&] {
        for (size_t n = 0; n < 3; ++n) {
            char name[48];
            std::snprintf(name, sizeof name, "/keypoints/%06zu_keypoints.json", n);
            std::ofstream(o.out + name) << "{\"version\":1.3,\"people\":[]}\n";
        }
        return perception::load_session(o.out);
    }();
    EXPECT_NEAR(0.2, ses.frames[2].t, 1e-9);
    // A bad calibration: refused before anything is written.
    realsense::CaptureOptions bad = o;
    bad.out = scratch("refused").string();
    bad.calibration = scratch("no_such_calibration.json").string();
    try {
        realsense::capture(next, 0.001f, bad);
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("calibration: ")) << e.what();
    }
    EXPECT_FALSE(fs::exists(bad.out));
    EXPECT_FALSE(fs::exists(bad.out + ".partial"));
    // A source that ends before any frame: an error, and nothing left behind.
    realsense::CaptureOptions empty = o;
    empty.out = scratch("empty").string();
    try {
        realsense::capture([](rs2::frameset&) { return false; }, 0.001f, empty);
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("no complete frame")) << e.what();
    }
    EXPECT_FALSE(fs::exists(empty.out));
    EXPECT_FALSE(fs::exists(empty.out + ".partial"));
}

// The .bag path of `ssm capture --bag`: the software camera recorded through
// rs2::recorder and played back by rs2::pipeline (the code of a live device:
// start, depth scale from the depth sensor, wait_for_frames until the end).
// librealsense 2.13 records no extrinsics for a software device, and its
// rs2::align crashes on such a recording; the capture refuses it instead,
// naming the reason, and leaves nothing behind.
// Verifies: REQ-PER-007
TEST(Capture, BagPlaybackWithoutExtrinsicsIsRefusedNotCrashed) {
    const sim::Script script = sim::builtin_script("head");
    sim::SimParams p;
    const sim::Camera cam = sim::default_camera(p.width, p.height);
    const fs::path bag = scratch("soft.bag");
    {
        SoftCamera sc(cam.in, false);
        rs2::recorder rec(bag.string(), sc.dev);
        std::vector<rs2::sensor> sens = rec.query_sensors();
        ASSERT_EQ(2u, sens.size());
        rs2::syncer sync;
        sens[0].open(sc.dp);
        sens[1].open(sc.cp);
        sens[0].start(sync);
        sens[1].start(sync);
        for (size_t k = 0; k < 6; ++k) sc.push(sim::render_frame(script, p, cam, 5 * k), 2000.0 + 1000.0 * k / 15.0, int(k + 1));
        rs2::frameset f;
        while (sync.poll_for_frames(&f)) {
        }
        sens[0].stop();
        sens[1].stop();
        sens[0].close();
        sens[1].close();
    }
    ASSERT_GT(fs::file_size(bag), 100000u);
    realsense::CaptureOptions o;
    o.out = scratch("from_bag").string();
    o.calibration = calibration_file(cam).string();
    o.frames = 100;
    try {
        realsense::capture_pipeline("", bag.string(), 640, 480, 15, o);
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("no depth-to-colour extrinsics")) << e.what();
    }
    EXPECT_FALSE(fs::exists(o.out));
    EXPECT_FALSE(fs::exists(o.out + ".partial"));
    // A bag that is not there: refused by name.
    try {
        realsense::capture_pipeline("", scratch("missing.bag").string(), 640, 480, 15, o);
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("missing.bag: cannot open file")) << e.what();
    }
}

// `ssm capture --live`: the folder is read live by the folder source of
// `ssm perceive` (pipeline::LiveFolder). session.json (without frames) is
// in place with the first frame; a watch started then takes each later frame
// once OpenPose's keypoints file comes beside its depth, in order, and never
// sees a file half-written (the PNGs are renamed into place). At the end
// session.json has its frames: the folder is a recorded session too.
// Verifies: REQ-PER-014
TEST(Capture, LiveFolderIsTakenFrameByFrameByTheFolderSource) {
    const sim::Script script = sim::builtin_script("wrist");
    sim::SimParams p;
    const sim::Camera cam = sim::default_camera(p.width, p.height);
    SoftCamera sc(cam.in);
    std::vector<sim::SimFrame> sent;
    std::vector<size_t> complete;  // the sent frame of each complete frameset
    std::vector<long long> arrival;  // of each sent frame
    size_t k = 0;
    auto next = [&](rs2::frameset& fs_out) {
        if (k >= 12) return false;
        sent.push_back(sim::render_frame(script, p, cam, 10 * k));
        // Arrived 0.3 s ago (+ k ms): the depth file's modification time, not the write's.
        arrival.push_back(std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::system_clock::now().time_since_epoch()).count() - 300 + static_cast<long long>(k));
        sc.push(sent.back(), 1000.0 * sent.back().t + 5000.0, int(k + 1), arrival.back());
        ++k;
        fs_out = sc.sync.wait_for_frames(2000);
        if (fs_out.get_depth_frame() && fs_out.get_color_frame())
            complete.push_back(size_t(fs_out.get_color_frame().get_frame_number() - 1));
        return true;
    };
    realsense::CaptureOptions o;
    o.out = scratch("live").string();
    o.calibration = calibration_file(cam).string();
    o.frames = 6;
    o.live = true;
    std::unique_ptr<pipeline::LiveFolder> watch;
    int raw = -1;  // how the PNGs arrive: written under a hidden name, renamed into place
    std::vector<pipeline::LiveFrame> seen;
    std::vector<std::string> notes;
    const auto stem = [](size_t n) {
        char b[16];
        std::snprintf(b, sizeof b, "%06zu", n);
        return std::string(b);
    };
    const auto keypoints = [&](size_t n) {
        std::ofstream(o.out + "/keypoints/" + stem(n) + "_keypoints.json") << sim::openpose_json(sent[complete[n]].keypoints)
                                                                           << "\n";
    };
    const realsense::CaptureSummary s = realsense::capture(next, 0.001f, o, [&](size_t n) {
        EXPECT_TRUE(fs::exists(o.out + "/depth/" + stem(n - 1) + ".png")) << n;
        EXPECT_TRUE(fs::exists(o.out + "/color/" + stem(n - 1) + ".png")) << n;
        if (n == 1) {  // session.json is there with the first frame, without frames
            const perception::Session meta = perception::load_live_session(o.out);
            EXPECT_NEAR(cam.in.fx, meta.intrinsics.fx, 1e-3);
            EXPECT_DOUBLE_EQ(0.001, meta.intrinsics.depth_scale);
            watch = std::make_unique<pipeline::LiveFolder>(o.out, int64_t(1000000000));
            raw = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
            for (const char* sub : {"/depth", "/color"})
                EXPECT_GE(inotify_add_watch(raw, (o.out + sub).c_str(), IN_CLOSE_WRITE | IN_MOVED_TO), 0);
            return;  // frame 0 was complete before the watch: it is not taken
        }
        keypoints(n - 1);  // OpenPose's part, as the colour frame comes
        const auto f = watch->next(2000, notes);
        ASSERT_TRUE(f.has_value()) << "frame " << n - 1;
        seen.push_back(*f);
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);  // the folder source's capture time is 0.3 s old
        EXPECT_GT(int64_t(now.tv_sec) * 1000000000 + now.tv_nsec - f->capture_ns, 250000000) << n;
    });
    ASSERT_EQ(6u, s.frames);
    ASSERT_EQ(5u, seen.size());
    size_t renamed = 0;
    alignas(inotify_event) char buf[8192];
    for (ssize_t got; (got = read(raw, buf, sizeof buf)) > 0;)
        for (char* c = buf; c < buf + got;) {
            const auto* ev = reinterpret_cast<const inotify_event*>(c);
            const std::string name = ev->len ? ev->name : "";
            if (ev->mask & IN_CLOSE_WRITE) {
                EXPECT_EQ('.', name[0]) << name << " was written in place";
            }
            renamed += (ev->mask & IN_MOVED_TO) != 0 && name[0] != '.';
            c += sizeof(inotify_event) + ev->len;
        }
    close(raw);
    EXPECT_EQ(10u, renamed);  // frames 1..5, depth and colour
    EXPECT_TRUE(notes.empty()) << notes.front();
    EXPECT_EQ(0u, watch->counts().out_of_order + watch->counts().unpaired + watch->counts().ignored);
    keypoints(0);
    const perception::Session ses = perception::load_session(o.out);  // now with its frames
    ASSERT_EQ(6u, ses.frames.size());
    for (size_t n = 1; n < 6; ++n) {
        EXPECT_EQ(stem(n), seen[n - 1].stem);
        EXPECT_EQ(ses.frames[n].depth, seen[n - 1].depth);
        EXPECT_EQ(ses.frames[n].keypoints, seen[n - 1].keypoints);
        EXPECT_EQ(sent[complete[n]].depth.raw.size(), perception::load_depth_png(seen[n - 1].depth).raw.size());
        struct stat st {};
        ASSERT_EQ(0, stat(seen[n - 1].depth.c_str(), &st));
        EXPECT_EQ(arrival[complete[n]] * 1000000, int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec) << n;
    }
    for (const char* sub : {"", "/depth", "/color", "/keypoints"})
        for (const auto& e : fs::directory_iterator(o.out + sub))
            EXPECT_NE('.', e.path().filename().string()[0]) << e.path();  // no temporary left

    // A failure after frames were published (a second camera of another size):
    // they stay, with the live session.json, and the message counts them.
    sim::SimParams small = p;
    small.width = 320;
    small.height = 240;
    const sim::Camera cam2 = sim::default_camera(small.width, small.height);
    SoftCamera sb(cam2.in);
    size_t q = 0;
    auto mixed = [&](rs2::frameset& fs_out) {
        if (q >= 12) return false;
        const bool second = q >= 4;
        const sim::SimFrame f = second ? sim::render_frame(script, small, cam2, q) : sim::render_frame(script, p, cam, q);
        (second ? sb : sc).push(f, 20000.0 + 100.0 * double(q), int(q + 1));
        fs_out = (second ? sb : sc).sync.wait_for_frames(2000);
        ++q;
        return true;
    };
    realsense::CaptureOptions o2 = o;
    o2.out = scratch("live_failed").string();
    o2.frames = 10;
    size_t published = 0;
    try {
        realsense::capture(mixed, 0.001f, o2, [&](size_t n) { published = n; });
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("colour is 320x240, the session's first frame 640x480"))
            << e.what();
        EXPECT_NE(std::string::npos, std::string(e.what()).find("keeps the " + std::to_string(published) + " frames"))
            << e.what();
    }
    ASSERT_GT(published, 0u);
    EXPECT_NO_THROW(perception::load_live_session(o2.out));
    size_t depth_files = 0;
    for (const char* sub : {"", "/depth", "/color"})
        for (const auto& e : fs::directory_iterator(o2.out + sub)) {
            EXPECT_NE('.', e.path().filename().string()[0]) << e.path();
            depth_files += std::string(sub) == "/depth";
        }
    EXPECT_EQ(published, depth_files);

    // A failure before the first frame: nothing is left.
    realsense::CaptureOptions o3 = o;
    o3.out = scratch("live_empty").string();
    try {
        realsense::capture([](rs2::frameset&) { return false; }, 0.001f, o3);
        ADD_FAILURE() << "no error";
    } catch (const realsense::CaptureError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("no complete frame")) << e.what();
    }
    EXPECT_FALSE(fs::exists(o3.out));
    // ... and a folder it was to replace (--force) is still there, whole.
    fs::create_directories(o3.out);
    std::ofstream(o3.out + "/session.json") << "the previous session\n";
    o3.overwrite = true;
    EXPECT_THROW(realsense::capture([](rs2::frameset&) { return false; }, 0.001f, o3), realsense::CaptureError);
    std::ifstream kept(o3.out + "/session.json");
    std::string line;
    std::getline(kept, line);
    EXPECT_EQ("the previous session", line);
    EXPECT_EQ(1, std::distance(fs::directory_iterator(o3.out), fs::directory_iterator()));
}

// The stop flag (ssm capture's SIGINT and SIGTERM): set while a frameset is
// taken, the capture ends after it and finishes the session as at a limit,
// recorded (renamed into place) or live (session.json with its frames); with
// it neither a frame count nor a duration is needed, without it one is.
// Verifies: REQ-PER-007, REQ-PER-014
TEST(Capture, StopFlagEndsTheCaptureAndFinishesTheSession) {
    const sim::Script script = sim::builtin_script("head");
    sim::SimParams p;
    const sim::Camera cam = sim::default_camera(p.width, p.height);
    for (const bool live : {false, true}) {
        SoftCamera sc(cam.in);
        volatile std::sig_atomic_t stop = 0;
        size_t k = 0, complete = 0;
        auto next = [&](rs2::frameset& fs_out) {
            if (k >= 20) return false;
            sc.push(sim::render_frame(script, p, cam, k), 3000.0 + 100.0 * double(k), int(k + 1));
            ++k;
            fs_out = sc.sync.wait_for_frames(2000);
            complete += fs_out.get_depth_frame() && fs_out.get_color_frame();
            if (complete == 3) stop = 1;  // the signal, while the third frameset is taken
            return true;
        };
        realsense::CaptureOptions o;
        o.out = scratch(live ? "stopped_live" : "stopped").string();
        o.calibration = calibration_file(cam).string();
        o.live = live;
        try {
            realsense::capture(next, 0.001f, o);
            ADD_FAILURE() << "no limit and no stop flag: accepted";
        } catch (const realsense::CaptureError& e) {
            EXPECT_NE(std::string::npos, std::string(e.what()).find("give a frame count, a duration or a stop flag"));
        }
        EXPECT_FALSE(fs::exists(o.out));
        o.stop = &stop;
        const realsense::CaptureSummary s = realsense::capture(next, 0.001f, o);
        EXPECT_EQ(3u, s.frames) << live;
        EXPECT_FALSE(fs::exists(o.out + ".partial"));
        for (size_t n = 0; n < 3; ++n) {
            char name[48];
            std::snprintf(name, sizeof name, "/keypoints/%06zu_keypoints.json", n);
            std::ofstream(o.out + name) << "{\"version\":1.3,\"people\":[]}\n";
        }
        EXPECT_EQ(3u, perception::load_session(o.out).frames.size()) << live;
    }
}
