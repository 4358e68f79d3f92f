// Simulation, replay, scenarios and the ground-truth safety test.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <map>
#include <set>
#include <random>

#include "ssm/pipeline/errors.hpp"
#include "ssm/pipeline/ground_truth.hpp"
#include "ssm/pipeline/online.hpp"
#include "ssm/pipeline/replay.hpp"
#include "ssm/config/cell_config.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/scene.hpp"

namespace fs = std::filesystem;
using namespace ssm;
using Eigen::Vector3d;

namespace {
std::string src(const std::string& rel) { return std::string(SSM_SOURCE_DIR) + "/" + rel; }

sim::SimParams fast() {
    sim::SimParams p;
    p.windows_only = true;  // bit-identical depth where the lifter looks (tested below)
    p.color = false;
    return p;
}

bool head(const std::string& n) {
    return n == "nose" || n == "neck" || n == "r_eye" || n == "l_eye" || n == "r_ear" || n == "l_ear";
}
}  // namespace

// Verifies: REQ-SIM-001
TEST(Geometry, SegmentDistanceAndRayCastAgreeWithBruteForce) {
    std::mt19937 g(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 300; ++k) {
        const Vector3d p0(u(g), u(g), u(g)), p1(u(g), u(g), u(g)), q0(u(g), u(g), u(g));
        const Vector3d q1 = k % 5 == 0 ? Vector3d(q0 + 0.7 * (p1 - p0)) : Vector3d(u(g), u(g), u(g));  // some parallel
        double brute = 1e9;
        for (int i = 0; i <= 200; ++i)
            for (int j = 0; j <= 200; ++j)
                brute = std::min(brute, ((p0 + (p1 - p0) * (i / 200.0)) - (q0 + (q1 - q0) * (j / 200.0))).norm());
        const double d = sim::segment_distance(p0, p1, q0, q1);
        EXPECT_LE(d, brute + 1e-12);
        EXPECT_GE(d, brute - 0.02);  // the grid's resolution
    }
    const sim::Capsule c{Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.2};
    const auto h = sim::ray_capsule(Vector3d(-2, 0, 0.5), Vector3d(1, 0, 0), c);
    ASSERT_TRUE(h);
    EXPECT_NEAR(1.8, h->s, 1e-12);
    const auto top = sim::ray_capsule(Vector3d(0, 0, 3), Vector3d(0, 0, -1), c);
    ASSERT_TRUE(top);
    EXPECT_NEAR(1.8, top->s, 1e-12);  // the hemispherical end
    EXPECT_FALSE(sim::ray_capsule(Vector3d(-2, 0.3, 0.5), Vector3d(1, 0, 0), c));
}

// Verifies: REQ-CMP-001
TEST(Compensation, SamplingBoundHoldsOnShapesWithKnownAnswers) {
    // Sphere, keypoint at the centre: r. Capsule with keypoints at both ends:
    // sqrt((L/2)^2 + r^2) (the rim of the bisecting disc). Box, keypoint at the
    // centre: half the diagonal. Capsule with one keypoint at an end: L + r.
    struct Case {
        const char* name;
        std::vector<Vector3d> pts;
        std::vector<Vector3d> kps;
        double delta;
        double exact;
    };
    for (const char* dn : {"coarse", "default", "fine"}) {
        SCOPED_TRACE(dn);
        const sim::Density d = sim::density_named(dn);
        std::vector<Case> cases;
        double delta = 0;
        auto s1 = sim::sample_capsule(sim::Capsule{Vector3d(0.1, 0.2, 0.3), Vector3d(0.1, 0.2, 0.3), 0.12}, d, delta);
        cases.push_back({"sphere", s1, {Vector3d(0.1, 0.2, 0.3)}, delta, 0.12});
        const Vector3d a(0, 0, 0), b(0.3, 0.1, -0.2);
        auto s2 = sim::sample_capsule(sim::Capsule{a, b, 0.05}, d, delta);
        cases.push_back({"capsule", s2, {a, b}, delta, std::hypot(0.5 * (b - a).norm(), 0.05)});
        auto s4 = sim::sample_capsule(sim::Capsule{a, b, 0.05}, d, delta);
        cases.push_back({"capsule, one keypoint", s4, {a}, delta, (b - a).norm() + 0.05});
        auto s3 = sim::sample_box(Vector3d(1, 1, 1), Vector3d(0.2, 0.1, 0.05), d, delta);
        cases.push_back({"box", s3, {Vector3d(1, 1, 1)}, delta, Vector3d(0.2, 0.1, 0.05).norm()});
        for (const Case& c : cases) {
            SCOPED_TRACE(c.name);
            sim::Coverage cov;
            sim::accumulate(c.pts, c.kps, c.delta, 0, cov);
            for (double sampled : cov.sampled) {
                EXPECT_LE(sampled, c.exact + 1e-12);           // samples lie in the body
                EXPECT_GE(sampled + c.delta, c.exact - 1e-12);  // never short by more than the bound
            }
            EXPECT_GT(c.delta, 0.0);
        }
    }
    // Finer sampling: smaller bound.
    double dc = 0, df = 0;
    sim::sample_capsule(sim::Capsule{Vector3d(0, 0, 0), Vector3d(0.3, 0, 0), 0.05}, sim::density_named("coarse"), dc);
    sim::sample_capsule(sim::Capsule{Vector3d(0, 0, 0), Vector3d(0.3, 0, 0), 0.05}, sim::density_named("fine"), df);
    EXPECT_LT(df, dc);
}

// Verifies: REQ-CMP-002
TEST(Compensation, CoefficientsCoverRandomBodyPointsAtNewPoses) {
    // The coefficients of a coverage computed on some poses cover dense
    // random points of the same bodies; at poses not sampled they are checked
    // by ssm verify (compensation coverage).
    const sim::Coverage arm = sim::nao_arm_coverage(200, sim::density_named("default"), 3);
    const auto coef = arm.coefficient();
    EXPECT_NEAR(0.05, arm.sampled[0], 0.005);  // the hand's tip: 0.02 m past the end effector plus 0.03 m radius
    std::mt19937 g(11);
    std::uniform_real_distribution<double> u(0, 1);
    const auto chain = robots::builtin_chain("nao_left_arm");
    // Pose 0 of the coverage is q = 0 clamped into the limits: check it densely.
    std::vector<double> q;
    for (uint32_t j = 0; j < chain.chain.n_joints; ++j)
        q.push_back(std::clamp(0.0, chain.chain.joints[j].lower, chain.chain.joints[j].upper));
    const sim::Body b = sim::nao_left_arm_body(sim::nao_left_arm_keypoints(q));
    for (const sim::Part& p : b.parts)
        for (int k = 0; k < 2000; ++k) {
            const Vector3d axis = p.c.b - p.c.a;
            Vector3d off(u(g) * 2 - 1, u(g) * 2 - 1, u(g) * 2 - 1);
            if (off.norm() > 1) continue;
            const Vector3d x = p.c.a + u(g) * axis + p.c.r * off;
            EXPECT_LE(sim::coverage_excess(x, b.keypoints, coef), 1e-12);
        }
}

// Verifies: REQ-SIM-002
TEST(Simulate, WindowedRenderIsBitIdenticalWhereTheLifterLooks) {
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams full;
    full.color = false;
    const sim::SimParams win = fast();
    const sim::Camera cam = sim::default_camera();
    for (size_t k : {0u, 120u, 230u}) {
        const sim::SimFrame a = sim::render_frame(s, full, cam, k), b = sim::render_frame(s, win, cam, k);
        ASSERT_EQ(a.keypoints.people.size(), b.keypoints.people.size());
        for (size_t i = 0; i < a.keypoints.people[0].kp.size(); ++i) {
            const auto &x = a.keypoints.people[0].kp[i], &y = b.keypoints.people[0].kp[i];
            EXPECT_EQ(x.present, y.present);
            EXPECT_EQ(x.x, y.x);
            EXPECT_EQ(x.confidence, y.confidence);
            if (!x.present) continue;
            const int cu = int(std::lround(x.x)), cv = int(std::lround(x.y));
            for (int dv = -2; dv <= 2; ++dv)
                for (int du = -2; du <= 2; ++du) {
                    const int u = std::clamp(cu + du, 0, a.depth.width - 1), v = std::clamp(cv + dv, 0, a.depth.height - 1);
                    EXPECT_EQ(a.depth.at(u, v), b.depth.at(u, v));
                }
        }
    }
    // Deterministic for a seed; another seed gives other noise.
    const sim::SimFrame c = sim::render_frame(s, win, cam, 120);
    EXPECT_EQ(c.depth.raw, sim::render_frame(s, win, cam, 120).depth.raw);
    sim::SimParams other = win;
    other.seed = 2;
    EXPECT_NE(c.depth.raw, sim::render_frame(s, other, cam, 120).depth.raw);
}

// ---- Error models (REQ-SIM-008)
namespace {
// A clean full render (no base depth noise or holes) to compare depth effects against.
sim::SimParams clean() {
    sim::SimParams p;
    p.color = true;
    p.noise.depth_holes = 0;
    p.noise.depth_sigma_at_1m = 0;
    return p;
}
const std::vector<std::string>& names18() {
    static const std::vector<std::string> n = {"nose",    "neck",    "r_shoulder", "r_elbow", "r_wrist", "l_shoulder",
                                               "l_elbow", "l_wrist", "r_hip",      "r_knee",  "r_ankle", "l_hip",
                                               "l_knee",  "l_ankle", "r_eye",      "l_eye",   "r_ear",   "l_ear"};
    return n;
}
bool same(const perception::Keypoint2D& a, const perception::Keypoint2D& b) {
    return a.present == b.present && a.x == b.x && a.y == b.y && a.confidence == b.confidence;
}
}  // namespace

// Verifies: REQ-SIM-008
TEST(ErrorModels, ASwapTradesTheLeftAndRightKeypointsOfTheArmsOrTheLegs) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    sim::SimParams base = fast(), sw = fast();
    sw.noise.errors.swap = 1.0;
    std::set<std::string> groups;
    for (size_t k = 0; k < 40; ++k) {
        const auto a = sim::render_frame(s, base, cam, k).keypoints.people, b = sim::render_frame(s, sw, cam, k).keypoints.people;
        ASSERT_EQ(1u, a.size());
        ASSERT_EQ(1u, b.size());
        std::string swapped;
        for (size_t i = 0; i < 18; ++i) {
            const std::string& n = names18()[i];
            if (same(a[0].kp[i], b[0].kp[i]))
                continue;
            ASSERT_TRUE(n.rfind("r_", 0) == 0 || n.rfind("l_", 0) == 0) << n;
            const std::string other = (n[0] == 'r' ? "l_" : "r_") + n.substr(2);
            const size_t j = size_t(std::find(names18().begin(), names18().end(), other) - names18().begin());
            EXPECT_TRUE(same(a[0].kp[i], b[0].kp[j])) << "frame " << k << ": " << n;
            swapped += n.substr(2) + " ";
        }
        // One group per frame (a pair whose two keypoints are both missing shows no change).
        const bool arm = swapped.find("shoulder") != std::string::npos || swapped.find("elbow") != std::string::npos ||
                         swapped.find("wrist") != std::string::npos;
        const bool leg = swapped.find("hip") != std::string::npos || swapped.find("knee") != std::string::npos ||
                         swapped.find("ankle") != std::string::npos;
        EXPECT_FALSE(arm && leg) << "frame " << k << ": " << swapped;
        groups.insert(swapped);
    }
    // Both groups occur whole (the eyes and ears never trade places).
    EXPECT_TRUE(groups.count("shoulder elbow wrist shoulder elbow wrist ")) << groups.size();
    EXPECT_TRUE(groups.count("hip knee ankle hip knee ankle ")) << groups.size();
}

// Verifies: REQ-SIM-008
TEST(ErrorModels, AGhostIsASecondPartialPersonAndTheRealOneIsUnchanged) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    sim::SimParams base = fast(), gp = fast();
    gp.noise.errors.ghost = 1.0;
    std::set<size_t> sizes;
    for (size_t k = 0; k < 30; ++k) {
        const auto a = sim::render_frame(s, base, cam, k).keypoints.people, b = sim::render_frame(s, gp, cam, k).keypoints.people;
        ASSERT_EQ(2u, b.size());
        for (size_t i = 0; i < 18; ++i) EXPECT_TRUE(same(a[0].kp[i], b[0].kp[i]));
        size_t n = 0;
        for (const auto& kp : b[1].kp) {
            if (!kp.present) continue;
            ++n;
            EXPECT_GE(kp.confidence, 0.15);
            EXPECT_LE(kp.confidence, 0.6);
            EXPECT_TRUE(kp.x >= 0 && kp.x <= 639 && kp.y >= 0 && kp.y <= 479);
        }
        EXPECT_GE(n, 1u);
        EXPECT_LE(n, 8u);
        sizes.insert(n);
    }
    EXPECT_GE(sizes.size(), 3u);  // the count varies
    gp.noise.errors.ghost = 0.3;
    size_t with = 0;
    for (size_t k = 0; k < 200; ++k) with += sim::render_frame(s, gp, cam, k).keypoints.people.size() - 1;
    EXPECT_GT(with, 35u);
    EXPECT_LT(with, 85u);
}

// The robot detected as a person (REQ-SIM-008, REQ-SIM-010): a second
// detection of right shoulder, elbow and wrist on the arm's joints; with the
// robot mask none of them is lifted, and a cell stops for a person it cannot
// bound rather than running past her.
// Verifies: REQ-SIM-008, REQ-SIM-010, REQ-PER-013
TEST(ErrorModels, TheRobotDetectedAsAPersonLiesOnTheArmAndIsMasked) {
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams base = fast(), rp = fast();
    rp.noise.errors.robot_person = 1.0;
    const sim::Camera cam = sim::camera_for(rp);
    const auto q = sim::open_loop_joints(s, rp);
    perception::Session ses;
    ses.intrinsics = cam.in;
    ses.calibration = cam.pose;
    const Eigen::Matrix3d Rt = cam.pose.R.transpose();
    size_t detections = 0, on_robot = 0, lifted = 0, seen = 0, frames = 0;
    for (size_t k = 0; k < q.size(); k += 10, ++frames) {
        const sim::SimFrame a = sim::render_frame(s, base, cam, k, &q[k]), b = sim::render_frame(s, rp, cam, k, &q[k]);
        ASSERT_EQ(1u, a.keypoints.people.size());
        if (b.keypoints.people.size() == 1) continue;  // the arm hidden (the occluder passing in front of it)
        ASSERT_EQ(2u, b.keypoints.people.size()) << k;
        ++seen;
        for (size_t i = 0; i < 18; ++i) EXPECT_TRUE(same(a.keypoints.people[0].kp[i], b.keypoints.people[0].kp[i]));
        const auto arm = sim::nao_left_arm_keypoints(q[k]);
        const Vector3d at[] = {robots::nao_shoulder(true), arm[2], arm[1]};
        const auto& ghost = b.keypoints.people[1];
        for (size_t i = 0; i < 18; ++i) {
            if (!ghost.kp[i].present) continue;
            ASSERT_TRUE(i >= 2 && i <= 4) << i;  // r_shoulder, r_elbow, r_wrist
            const auto px = perception::project(cam.in, Rt * (at[i - 2] - cam.pose.t));
            ASSERT_TRUE(px);
            EXPECT_LT((*px - Eigen::Vector2d(ghost.kp[i].x, ghost.kp[i].y)).norm(), 10.0);
            EXPECT_GE(ghost.kp[i].confidence, 0.15);
            EXPECT_LE(ghost.kp[i].confidence, 0.6);
            ++detections;
        }
        std::vector<perception::RobotCapsule> mask;
        for (const sim::Part& part : sim::nao_left_arm_body(arm).parts) mask.push_back({part.c.a, part.c.b, part.c.r});
        const auto persons = perception::lift_frame(ses, b.keypoints, b.depth, nullptr, b.t, &mask);
        for (const auto& kp : persons[1].kp) {
            on_robot += kp.why == perception::Missing::on_robot;
            lifted += kp.present;
        }
    }
    std::printf("the robot as a person: in %zu of %zu frames, %zu detections, %zu on the robot, %zu lifted\n", seen, frames,
                detections, on_robot, lifted);
    EXPECT_GE(seen + 3, frames);
    EXPECT_GE(detections, 40u);
    EXPECT_EQ(0u, lifted);  // the shoulder's point sits inside the upper arm's capsule, so it is masked too
    EXPECT_GE(on_robot * 10, detections * 9);  // the rest: no depth around the pixel
    // What the kernel does with it: a person with no keypoint it can bound stops the robot.
    const config::CellConfig cc = config::load_cell_config(src("examples/paper/scenario_a.json"));
    rp.fps = 5;
    const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(s, rp), cc, {});
    EXPECT_EQ(0.0, r.summary["time_in_mode_s"]["NORMAL"].get<double>());
    EXPECT_GT(r.summary["by_cause"]["unbounded_person"]["frames_stop"].get<size_t>(), 0u);
    EXPECT_THROW((void)sim::parse_errors("robot-person=1.5"), std::invalid_argument);
    EXPECT_EQ(0.25, sim::parse_errors("robot-person=0.25").robot_person);
}

// Verifies: REQ-SIM-008
TEST(ErrorModels, JitterIsCorrelatedInTime) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    sim::SimParams base = fast(), jp = fast();
    base.noise.pixel_sigma = jp.noise.pixel_sigma = 0;
    jp.noise.errors.jitter_px = 3.0;
    jp.noise.errors.jitter_s = 0.5;
    std::vector<double> d;  // the neck's horizontal jitter, frame by frame at 15 fps
    for (size_t k = 0; k < 150; ++k) {
        const auto a = sim::render_frame(s, base, cam, k).keypoints.people[0].kp[1];
        const auto b = sim::render_frame(s, jp, cam, k).keypoints.people[0].kp[1];
        if (a.present && b.present) d.push_back(b.x - a.x);
    }
    ASSERT_GT(d.size(), 120u);
    double m = 0, v = 0, c = 0;
    for (double x : d) m += x / double(d.size());
    for (size_t i = 0; i < d.size(); ++i) {
        v += (d[i] - m) * (d[i] - m);
        if (i > 0) c += (d[i] - m) * (d[i - 1] - m);
    }
    const double sd = std::sqrt(v / double(d.size())), r1 = c / v;
    EXPECT_GT(r1, 0.8) << "lag-1 autocorrelation";  // white noise: about 0
    EXPECT_GT(sd, 1.0);
    EXPECT_LT(sd, 5.0);
}

// Verifies: REQ-SIM-008
TEST(ErrorModels, DepthEdgeEffectsActOnlyWhereTheyShould) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    const sim::SimParams base = clean();
    const sim::SimFrame a = sim::render_frame(s, base, cam, 120);
    const int W = a.depth.width, H = a.depth.height;
    auto z = [&](int u, int v) { return a.depth.at(u, v) * cam.in.depth_scale; };
    // Flying pixels: every changed pixel has a 4-neighbour across a depth edge, and lies between the two surfaces.
    sim::SimParams ep = base;
    ep.noise.errors.edge = 1.0;
    const sim::SimFrame e = sim::render_frame(s, ep, cam, 120);
    size_t changed = 0;
    for (int v = 1; v < H - 1; ++v)
        for (int u = 1; u < W - 1; ++u) {
            if (e.depth.at(u, v) == a.depth.at(u, v)) continue;
            ++changed;
            const double here = z(u, v), now = e.depth.at(u, v) * cam.in.depth_scale;
            bool explained = false;
            for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
                const double n = z(u + du, v + dv);
                if (std::abs(n - here) > 0.098 && now >= std::min(n, here) - 0.002 && now <= std::max(n, here) + 0.002)
                    explained = true;
            }
            EXPECT_TRUE(explained) << u << "," << v;
        }
    EXPECT_GT(changed, 200u);
    // IR shadow: every lost pixel has a surface > 0.1 m nearer within 4 px to its right.
    sim::SimParams sp = base;
    sp.noise.errors.shadow_px = 4;
    const sim::SimFrame sh = sim::render_frame(s, sp, cam, 120);
    size_t lost = 0;
    for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
            if (sh.depth.at(u, v) == a.depth.at(u, v)) continue;
            ++lost;
            EXPECT_EQ(0, sh.depth.at(u, v));
            bool nearer = false;
            for (int d = 1; d <= 4 && u + d < W; ++d) nearer = nearer || z(u + d, v) < z(u, v) - 0.098;
            EXPECT_TRUE(nearer) << u << "," << v;
        }
    EXPECT_GT(lost, 100u);
    // Dark surfaces: only pixels of luminance below 60 lose their depth.
    sim::SimParams dp = base;
    dp.noise.errors.dark_holes = 1.0;
    const sim::SimFrame dk = sim::render_frame(s, dp, cam, 120);
    size_t dark = 0;
    for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
            const cv::Vec3b c = a.color.at<cv::Vec3b>(v, u);
            const double lum = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
            if (dk.depth.at(u, v) != a.depth.at(u, v)) {
                ++dark;
                EXPECT_EQ(0, dk.depth.at(u, v));
                EXPECT_LT(lum, 60.01) << u << "," << v;  // the image's channels are rounded: +-0.5
            } else if (a.depth.at(u, v) != 0) {
                EXPECT_GE(lum, 58.99) << u << "," << v;  // dark = 1: every dark pixel loses it
            }
        }
    EXPECT_GT(dark, 50u);
}

// Verifies: REQ-SIM-008
TEST(ErrorModels, VisibilityAtTheReportedPixelChangesConfidencesNotPositions) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    sim::SimParams base = fast(), rv = fast();
    base.noise.pixel_sigma = rv.noise.pixel_sigma = 6.0;
    rv.noise.errors.visibility_at_reported = true;
    size_t differ = 0;
    for (size_t k = 0; k < 300; k += 2) {
        const auto a = sim::render_frame(s, base, cam, k).keypoints.people[0];
        const auto b = sim::render_frame(s, rv, cam, k).keypoints.people[0];
        for (size_t i = 0; i < 18; ++i) {
            EXPECT_EQ(a.kp[i].present, b.kp[i].present);
            EXPECT_EQ(a.kp[i].x, b.kp[i].x);
            EXPECT_EQ(a.kp[i].y, b.kp[i].y);
            differ += a.kp[i].confidence != b.kp[i].confidence;
        }
    }
    EXPECT_GT(differ, 10u);
}

// Verifies: REQ-SIM-008
TEST(ErrorModels, AWindowedRenderStaysBitIdenticalAndBadSpecsAreRefused) {
    const sim::Script s = sim::builtin_script("wrist");
    const sim::Camera cam = sim::default_camera();
    sim::SimParams full;
    full.color = false;
    full.noise.errors = sim::realistic_errors();
    full.noise.errors.ghost = 0.3;  // some ghosts in 30 frames
    sim::SimParams win = fast();
    win.noise.errors = full.noise.errors;
    size_t people = 0;
    for (size_t k = 0; k < 30; ++k) {
        const sim::SimFrame a = sim::render_frame(s, full, cam, k), b = sim::render_frame(s, win, cam, k);
        ASSERT_EQ(a.keypoints.people.size(), b.keypoints.people.size());
        people += a.keypoints.people.size();
        for (size_t p = 0; p < a.keypoints.people.size(); ++p)
            for (size_t i = 0; i < a.keypoints.people[p].kp.size(); ++i) {
                const auto &x = a.keypoints.people[p].kp[i], &y = b.keypoints.people[p].kp[i];
                ASSERT_TRUE(same(x, y)) << "frame " << k << " person " << p << " keypoint " << i;
                if (!x.present) continue;
                const int cu = int(std::lround(x.x)), cv = int(std::lround(x.y));
                for (int dv = -2; dv <= 2; ++dv)
                    for (int du = -2; du <= 2; ++du) {
                        const int u = std::clamp(cu + du, 0, a.depth.width - 1), v = std::clamp(cv + dv, 0, a.depth.height - 1);
                        ASSERT_EQ(a.depth.at(u, v), b.depth.at(u, v)) << "frame " << k << " pixel " << u << "," << v;
                    }
            }
    }
    EXPECT_GT(people, 30u);  // a ghost in some frame
    const sim::ErrorModels e = sim::parse_errors("swap=0.1,shadow=3,reported-visibility,jitter-s=1");
    EXPECT_EQ(0.1, e.swap);
    EXPECT_EQ(3, e.shadow_px);
    EXPECT_EQ(1.0, e.jitter_s);
    EXPECT_TRUE(e.visibility_at_reported);
    EXPECT_EQ(0.0, e.ghost);
    for (const auto& [bad, says] : std::vector<std::pair<std::string, std::string>>{
             {"swap=2", "swap='2': must be a probability per frame in [0, 1]"},
             {"shadow=2.5", "shadow='2.5': must be whole pixels in [0, 20]"},
             {"jitter=x", "jitter='x': must be pixels in [0, 50]"},
             {"jitter-s=0", "jitter-s='0': must be seconds in [0.05, 10]"},
             {"edge", "edge='': must be"},
             {"blur=1", "'blur=1': unknown error model"},
             {"swap=0.1,", "'': unknown error model"}}) {
        try {
            (void)sim::parse_errors(bad);
            ADD_FAILURE() << bad << " accepted";
        } catch (const std::invalid_argument& ex) {
            EXPECT_NE(std::string::npos, std::string(ex.what()).find(says)) << ex.what();
        }
    }
}

// ---- The SR300 camera (REQ-SIM-009)
// Verifies: REQ-SIM-010
TEST(Simulate, TheRobotIsInThePictureAtTheJointValuesGiven) {
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams p;
    p.noise.depth_holes = 0;
    p.noise.depth_sigma_at_1m = 0;
    const sim::Camera cam = sim::camera_for(p);
    const size_t k = 100;
    const std::vector<double> q = sim::open_loop_joints(s, p)[k];
    const sim::SimFrame with = sim::render_frame(s, p, cam, k, &q), without = sim::render_frame(s, p, cam, k);
    sim::SimParams off = p;
    off.render_robot = false;
    EXPECT_EQ(without.depth.raw, sim::render_frame(s, off, cam, k, &q).depth.raw);  // switched off: not rendered
    // Every part of the arm is seen where it is: at the pixel of its middle, the
    // depth is the arm's surface on that pixel's ray, nearer than without it.
    const sim::Body arm = sim::nao_left_arm_body(sim::nao_left_arm_keypoints(q));
    const Eigen::Matrix3d Rt = cam.pose.R.transpose();
    size_t seen = 0;
    for (const sim::Part& part : arm.parts) {
        const auto px = perception::project(cam.in, Rt * (0.5 * (part.c.a + part.c.b) - cam.pose.t));
        ASSERT_TRUE(px);
        const int u = int(std::lround(px->x())), v = int(std::lround(px->y()));
        ASSERT_TRUE(u >= 0 && v >= 0 && u < cam.in.width && v < cam.in.height) << part.name;
        const Vector3d d = cam.pose.R * Vector3d((u - cam.in.ppx) / cam.in.fx, (v - cam.in.ppy) / cam.in.fy, 1.0);
        double zc = 1e9;
        for (const sim::Part& a : arm.parts) {
            const auto hit = sim::ray_capsule(cam.pose.t, d.normalized(), a.c);
            if (hit) zc = std::min(zc, hit->s / d.norm());
        }
        ASSERT_LT(zc, 1e9) << part.name;
        EXPECT_NEAR(zc, with.depth.at(u, v) * cam.in.depth_scale, 0.001) << part.name;
        EXPECT_GT(without.depth.at(u, v) * cam.in.depth_scale, zc + 0.05) << part.name;
        const cv::Vec3b c = with.color.at<cv::Vec3b>(v, u), c0 = without.color.at<cv::Vec3b>(v, u);
        EXPECT_NE(c0, c) << part.name;
        EXPECT_LE(std::abs(int(c[0]) - int(c[2])), 10) << part.name;  // the grey-white shell
        ++seen;
    }
    EXPECT_EQ(3u, seen);
}

namespace {
// A camera behind the Nao looking past its swinging hand at the person, so
// that the arm covers parts of her in the picture.
sim::Camera through_the_arm(const sim::SimParams& p) {
    sim::Camera cam = sim::camera_for(p);
    cam.pose = sim::looking_at(Vector3d(-0.35, 0.1, 0.12), Vector3d(1.0, 0.0, 0.0));
    return cam;
}
}  // namespace

// Verifies: REQ-PER-013, REQ-SIM-010
TEST(RobotMask, KeypointsBehindTheArmAreNeverLiftedOntoIt) {
    // OpenPose often infers a joint hidden behind an occluder with a fair
    // confidence: reported here at 0.8. Lifted without the mask, such a
    // keypoint takes the arm's depth; with the mask it is missing (on_robot).
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams p = fast();
    p.noise.occluded_conf = 0.8;
    const sim::Camera cam = through_the_arm(p);
    perception::Session ses;
    ses.intrinsics = cam.in;
    ses.calibration = cam.pose;
    const auto q = sim::open_loop_joints(s, p);
    size_t onto_arm = 0, onto_arm_masked = 0, on_robot = 0, lifted_masked = 0;
    for (size_t k = 30; k < q.size(); k += 3) {
        const sim::SimFrame f = sim::render_frame(s, p, cam, k, &q[k]);
        const sim::Body arm = sim::nao_left_arm_body(sim::nao_left_arm_keypoints(q[k]));
        std::vector<perception::RobotCapsule> mask;
        for (const sim::Part& part : arm.parts) mask.push_back({part.c.a, part.c.b, part.c.r});
        const auto plain = perception::lift_frame(ses, f.keypoints, f.depth);
        const auto masked = perception::lift_frame(ses, f.keypoints, f.depth, nullptr, f.t, &mask);
        // A keypoint lifted onto the arm: within 0.02 m of its surface and off its true joint by more than the tolerance.
        auto on_arm = [&](const perception::Keypoint3D& kp, size_t i) {
            double d = 1e9;
            for (const sim::Part& part : arm.parts) d = std::min(d, sim::point_segment_distance(kp.p, part.c.a, part.c.b) - part.c.r);
            return kp.present && d < 0.02 && (kp.p - f.truth.human.keypoints[i]).norm() > 0.15;
        };
        ASSERT_EQ(1u, plain.size());
        for (size_t i = 0; i < plain[0].kp.size(); ++i) {
            onto_arm += on_arm(plain[0].kp[i], i);
            onto_arm_masked += on_arm(masked[0].kp[i], i);
            on_robot += masked[0].kp[i].why == perception::Missing::on_robot;
            lifted_masked += masked[0].kp[i].present;
        }
    }
    std::printf("through the arm: %zu keypoints lifted onto the arm without the mask, %zu with it (%zu on_robot, %zu lifted)\n",
                onto_arm, onto_arm_masked, on_robot, lifted_masked);
    EXPECT_GE(onto_arm, 10u);  // 13 here; the skeleton check drops most of the others
    EXPECT_EQ(0u, onto_arm_masked);
    EXPECT_GE(on_robot, onto_arm);
    EXPECT_GT(lifted_masked, 500u);
}

// Verifies: REQ-SIM-009
TEST(Sr300, DepthOnlyInItsRangeInItsUnitAndTheLensModelRoundTrips) {
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams p;
    p.camera = "sr300";
    p.color = false;
    const sim::Camera cam = sim::camera_for(p);
    EXPECT_EQ(perception::Distortion::InverseBrownConrady, cam.in.model);
    EXPECT_EQ(0.000125, cam.in.depth_scale);
    const sim::SimFrame f = sim::render_frame(s, p, cam, 150);  // t = 10 s: reaching, at the table
    size_t valid = 0;
    for (uint16_t raw : f.depth.raw) {
        if (raw == 0) continue;
        ++valid;
        const double z = raw * cam.in.depth_scale;
        EXPECT_GE(z, 0.2 - 0.01);
        EXPECT_LE(z, 1.5 + 0.01);
    }
    EXPECT_GT(valid, 20000u);
    EXPECT_LT(valid, f.depth.raw.size() * 9 / 10);  // the room beyond 1.5 m has none
    // The lens: every in-image keypoint's pixel deprojects back onto its ray (the renderer and the lifter agree).
    size_t in_image = 0;
    const Eigen::Matrix3d Rt = cam.pose.R.transpose();
    for (const Vector3d& k : f.truth.human.keypoints) {
        const Vector3d pc = Rt * (k - cam.pose.t);
        const auto px = perception::project(cam.in, pc);
        if (!px || px->x() < 0 || px->y() < 0 || px->x() > 639 || px->y() > 479) continue;
        ++in_image;
        const auto back = perception::deproject(cam.in, px->x(), px->y(), pc.z());
        ASSERT_TRUE(back);
        EXPECT_LT((*back - pc).norm(), 1e-9);
    }
    EXPECT_GE(in_image, 8u);
    sim::SimParams small = p;
    small.width = 320;
    small.height = 240;
    EXPECT_THROW((void)sim::camera_for(small), std::invalid_argument);
    sim::SimParams bad = p;
    bad.camera = "kinect";
    EXPECT_THROW((void)sim::camera_for(bad), std::invalid_argument);
}

// Verifies: REQ-SIM-009
TEST(Sr300, NoBodyPartIsCulledThroughTheLens) {
    // Every pixel's depth is no farther than the nearest body capsule on its
    // ray (cast here without any culling): the renderer's per-capsule pixel
    // boxes stay conservative through the lens model, also at the periphery.
    const sim::Script s = sim::builtin_script("wrist");
    sim::SimParams p = fast();
    p.windows_only = false;
    p.camera = "sr300";
    p.noise.depth_holes = 0;
    p.noise.depth_sigma_at_1m = 0;
    const sim::Camera centred = sim::camera_for(p);
    size_t checked = 0;
    // As placed, and turned 25 degrees either way so that the person at the
    // table is near the image's left and right edges, where the lens bends most.
    for (const double yaw : {0.0, 0.44, -0.44})
    for (size_t k : {120u, 150u}) {
        sim::Camera cam = centred;
        cam.pose.R = centred.pose.R * Eigen::AngleAxisd(yaw, Vector3d::UnitY()).toRotationMatrix();
        const sim::SimFrame f = sim::render_frame(s, p, cam, k);
        for (int v = 0; v < 480; v += 2)
            for (int u = 0; u < 640; u += 2) {
                const auto q = perception::deproject(cam.in, u, v, 1.0);
                ASSERT_TRUE(q);
                const Vector3d d = cam.pose.R * *q;
                double zc = 1e9;
                for (const auto& part : f.truth.human.parts) {
                    const auto hit = sim::ray_capsule(cam.pose.t, d.normalized(), part.c);
                    if (hit) zc = std::min(zc, hit->s / d.norm());
                }
                if (!(zc >= centred.min_range_m && zc <= centred.max_range_m - 0.01)) continue;
                ++checked;
                const uint16_t raw = f.depth.at(u, v);
                ASSERT_NE(0, raw) << "frame " << k << " pixel " << u << "," << v << ": a body at " << zc << " m, no depth";
                EXPECT_LE(raw * cam.in.depth_scale, zc + 0.001) << "frame " << k << " pixel " << u << "," << v;
            }
    }
    EXPECT_GT(checked, 5000u);
}

// Verifies: REQ-SIM-009
TEST(Sr300, TheUpperBodyLiftsWithinTheToleranceAtTheTable) {
    // The distortion is in the rendered image and in the session's intrinsics:
    // lifted through them, the upper body at the table is where it truly is.
    const config::CellConfig cc = config::load_cell_config(src("examples/sim/computed_cell.json"));
    sim::SimParams p = fast();
    p.camera = "sr300";
    const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), p), cc, {});
    const auto& per = r.summary["ground_truth"]["lift_errors_per_keypoint"];
    size_t lifted = 0, over = 0;
    for (const char* n : {"nose", "neck", "r_shoulder", "l_shoulder", "r_elbow", "r_wrist"}) {
        ASSERT_TRUE(per.contains(n)) << n;
        lifted += per[n]["lifted"].get<size_t>();
        over += per[n]["over_tolerance"].get<size_t>();
    }
    std::printf("sr300, scenario A's script: upper-body keypoints lifted %zu, over the tolerance %zu\n", lifted, over);
    EXPECT_GT(lifted, 600u);
    EXPECT_LT(over * 20, lifted);  // under 5 %
    // A windowed render stays bit-identical where the lifter reads, through the lens model.
    sim::SimParams full = p;
    full.windows_only = false;
    const sim::Camera cam = sim::camera_for(p);
    for (size_t k : {60u, 150u}) {
        const sim::SimFrame a = sim::render_frame(sim::builtin_script("wrist"), full, cam, k);
        const sim::SimFrame b = sim::render_frame(sim::builtin_script("wrist"), p, cam, k);
        for (size_t i = 0; i < a.keypoints.people[0].kp.size(); ++i) {
            const auto& x = a.keypoints.people[0].kp[i];
            ASSERT_TRUE(same(x, b.keypoints.people[0].kp[i]));
            if (!x.present) continue;
            for (int dv = -2; dv <= 2; ++dv)
                for (int du = -2; du <= 2; ++du) {
                    const int u = std::clamp(int(std::lround(x.x)) + du, 0, 639), v = std::clamp(int(std::lround(x.y)) + dv, 0, 479);
                    ASSERT_EQ(a.depth.at(u, v), b.depth.at(u, v));
                }
        }
    }
}

// Verifies: REQ-SIM-002, REQ-SIM-003, REQ-INP-006
TEST(Replay, ASimulatedSessionOnDiskReplaysExactlyLikeTheFrameInMemory) {
    const std::string dir = (fs::temp_directory_path() / "ssm_sim_roundtrip").string();
    fs::remove_all(dir);
    const sim::Script s = sim::random_script(5);
    sim::SimParams p;
    p.fps = 5;
    size_t calls = 0;
    sim::write_session(dir, s, p, false, [&](size_t, size_t) { ++calls; });
    EXPECT_EQ(sim::frame_count(s, p), calls);
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))  // no temporary left beside it
        EXPECT_NE(0u, e.path().filename().string().rfind("ssm_sim_roundtrip.tmp-", 0)) << e.path();
    EXPECT_THROW(sim::write_session(dir, s, p, false, {}), std::runtime_error);  // never overwritten silently
    const config::CellConfig cc = config::load_cell_config(src("examples/paper/scenario_a.json"));
    const pipeline::ReplayResult disk = pipeline::replay(pipeline::session_source(dir), cc, {});
    // The robot in the picture as recorded (open loop), as write_session renders it.
    const pipeline::ReplayResult mem = pipeline::replay(pipeline::simulated_source(s, p, true), cc, {});
    ASSERT_EQ(disk.decision_lines.size(), mem.decision_lines.size());
    for (size_t k = 0; k < disk.decision_lines.size(); ++k) EXPECT_EQ(disk.decision_lines[k], mem.decision_lines[k]) << k;
    EXPECT_EQ(disk.summary.dump(), mem.summary.dump());
    // The replay's output folder: decisions, summary, plots, overlay, page.
    const std::string out = dir + "_out";
    pipeline::write_replay(out, pipeline::session_source(dir), cc, {}, disk);
    for (const char* f : {"decisions.jsonl", "summary.json", "distance_r_wrist_end_effector.svg", "distance_nose_end_effector.svg",
                          "overlay.png", "index.html"})
        EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    // A configuration path is text (REQ-INP-006) but may hold < & ": the page quotes it
    // escaped, never as markup (it was written raw before 2026-12-25).
    config::CellConfig odd = cc;
    odd.file = dir + "/<b>cell&\"x\".json";
    const std::string out2 = dir + "_out2";
    pipeline::write_replay(out2, pipeline::session_source(dir), odd, {}, disk);
    std::ifstream in(out2 + "/index.html");
    const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(std::string::npos, page.find("/&lt;b&gt;cell&amp;&quot;x&quot;.json (sha256:")) << page.substr(0, 400);
    EXPECT_EQ(std::string::npos, page.find("<b>")) << page.substr(0, 400);
    fs::remove_all(dir);
    fs::remove_all(out);
    fs::remove_all(out2);
}

namespace {
struct ScenarioRun {
    pipeline::ReplayResult r;
    config::CellConfig cc;
};
ScenarioRun scenario(const char* script, const char* cfg) {
    ScenarioRun run{{}, config::load_cell_config(src(std::string("examples/paper/") + cfg))};
    pipeline::ReplayOptions o;  // r_wrist first: seen_wrist() reads pair 0
    o.pairs = {{"r_wrist", "end_effector"}, {"nose", "end_effector"}, {"neck", "end_effector"}, {"r_elbow", "end_effector"}};
    run.r = pipeline::replay(pipeline::simulated_source(sim::builtin_script(script), fast()), run.cc, o);
    return run;
}
std::string human_of(const ScenarioRun& run, const ssm_decision& d) { return run.cc.human.at(d.pair.human); }
// The decision came from the right wrist as seen (not from a bound on a
// missing wrist): pair 0 of the default plot pairs is r_wrist / end_effector.
bool seen_wrist(const ScenarioRun& run, const pipeline::ReplayRecord& rec) {
    const ssm_decision& d = rec.decision;
    return d.has_pair && d.pair.robot != SSM_NO_INDEX && human_of(run, d) == "r_wrist" && rec.pair_distance[0] &&
           std::abs(*rec.pair_distance[0] - d.distance_m) < 1e-9;
}
}  // namespace

// Verifies: REQ-SIM-006
TEST(Scenarios, AWristApproachSlowsThenStopsTheRobotAndItResumes) {
    const ScenarioRun a = scenario("wrist", "scenario_a.json");
    std::optional<size_t> reduced, stop, resume;
    for (size_t k = 0; k < a.r.records.size(); ++k) {
        const ssm_decision& d = a.r.records[k].decision;
        const bool wrist = seen_wrist(a, a.r.records[k]);
        if (!reduced && wrist && d.mode == SSM_MODE_REDUCED) reduced = k;
        if (reduced && !stop && wrist && d.mode == SSM_MODE_STOP) stop = k;
        if (stop && !resume && d.mode == SSM_MODE_NORMAL) resume = k;
    }
    ASSERT_TRUE(reduced && stop && resume);
    EXPECT_LT(*reduced, *stop);
    EXPECT_LT(*stop, *resume);
    EXPECT_EQ(SSM_MODE_NORMAL, a.r.records.back().decision.mode);  // the person has left
    // The wrist stopped the robot below its S_d (0.26 m) and slowed it below S_d_red (0.41 m).
    EXPECT_LE(a.r.records[*stop].decision.distance_m, 0.26);
    EXPECT_LE(a.r.records[*reduced].decision.distance_m, 0.41);
    // No pair falls below its S_g - tolerance while the arm moves.
    EXPECT_EQ(0u, a.r.summary["ground_truth"]["violation_count"].get<size_t>()) << a.r.summary["ground_truth"].dump();
}

// Scenario A with the reachability bound (examples/paper/scenario_a_reach.json):
// the tracker gives the operator an id, and the frames where a keypoint
// missing for a moment was bounded through the skeleton and stopped the
// robot no longer stop it; the ground-truth check still passes.
// Verifies: REQ-KER-072, REQ-PER-011, REQ-SIM-007
TEST(Scenarios, AWithTheReachBoundDropoutsNoLongerStopTheRobot) {
    const ScenarioRun plain = scenario("wrist", "scenario_a.json");
    const ScenarioRun reach = scenario("wrist", "scenario_a_reach.json");
    auto stops_by = [](const ScenarioRun& run, const std::string& cause) {
        size_t n = 0;
        for (const auto& rec : run.r.records) n += rec.decision.raw_mode == SSM_MODE_STOP && rec.cause == cause;
        return n;
    };
    // A STOP of one or two frames between frames that are not STOP: a dropout, not an approach.
    auto short_stops = [](const ScenarioRun& run) {
        const auto& R = run.r.records;
        size_t n = 0;
        for (size_t k = 1; k + 2 < R.size(); ++k) {
            const auto stop = [&](size_t i) { return R[i].decision.raw_mode == SSM_MODE_STOP; };
            if (!stop(k - 1) && stop(k) && (!stop(k + 1) || !stop(k + 2)) && R[k].cause != "measured") ++n;
        }
        return n;
    };
    std::printf("[ scenario A ] short STOPs (1-2 frames) from missing keypoints: %zu, with the reach bound %zu\n",
                short_stops(plain), short_stops(reach));
    const size_t skeleton_before = stops_by(plain, "bounded_missing"), skeleton_after = stops_by(reach, "bounded_missing");
    std::printf("[ scenario A ] STOP frames from a missing keypoint's skeleton bound: %zu, with the reach bound %zu "
                "(by the reach bound: %zu); measured: %zu, %zu\n",
                skeleton_before, skeleton_after, stops_by(reach, "reach_missing"), stops_by(plain, "measured"),
                stops_by(reach, "measured"));
    std::printf("[ scenario A ] availability: spurious %s s, with the reach bound %s s; missed %.2f s, %.2f s\n",
                plain.r.summary["availability"]["spurious_by_cause_s"].dump().c_str(),
                reach.r.summary["availability"]["spurious_by_cause_s"].dump().c_str(),
                plain.r.summary["availability"]["missed_s"].get<double>(),
                reach.r.summary["availability"]["missed_s"].get<double>());
    // Fewer slowdowns that the true geometry did not need (REQ-SIM-007), none missed.
    EXPECT_LT(reach.r.summary["availability"]["spurious_s"].get<double>(),
              plain.r.summary["availability"]["spurious_s"].get<double>());
    EXPECT_EQ(0.0, reach.r.summary["availability"]["missed_s"].get<double>());
    EXPECT_GT(short_stops(plain), 0u);   // the three one-frame STOPs of scenario A ...
    EXPECT_EQ(0u, short_stops(reach));    // ... are gone with the tracked person's reach bound
    EXPECT_GT(skeleton_before, 0u);
    EXPECT_LT(skeleton_after + stops_by(reach, "reach_missing"), skeleton_before);
    size_t reached = 0;
    for (const auto& rec : reach.r.records) reached += (rec.decision.flags & SSM_FLAG_MISSING_REACH) != 0u;
    EXPECT_GT(reached, 0u);  // the tracker's ids reached the kernel
    EXPECT_TRUE(reach.r.summary["by_cause"].contains("reach_missing"));
    EXPECT_FALSE(plain.r.summary["by_cause"].contains("reach_missing"));
    EXPECT_EQ("PASS", reach.r.summary["ground_truth"]["verdict"].get<std::string>()) << reach.r.summary["ground_truth"].dump();
    EXPECT_EQ(0u, reach.r.summary["ground_truth"]["violation_count"].get<size_t>());
}

// Verifies: REQ-SIM-006
TEST(Scenarios, BTheHeadTriggersAtALargerDistanceThanTheWrist) {
    const ScenarioRun b = scenario("head", "scenario_b.json");
    std::optional<double> head_stop;
    bool wrist_reduced = false, wrist_stop = false;
    for (const auto& rec : b.r.records) {
        const ssm_decision& d = rec.decision;
        if (!d.has_pair || d.pair.robot == SSM_NO_INDEX) continue;
        const std::string h = human_of(b, d);
        if (seen_wrist(b, rec)) {
            wrist_reduced = wrist_reduced || d.mode == SSM_MODE_REDUCED;
            wrist_stop = wrist_stop || d.mode == SSM_MODE_STOP;
        }
        if (head(h) && d.mode == SSM_MODE_STOP && !head_stop) head_stop = d.distance_m;
    }
    EXPECT_TRUE(wrist_reduced);   // the wrist seen at ~0.3 m only slows the robot ...
    EXPECT_FALSE(wrist_stop);     // ... its S_d is 0.26 m (a missing wrist bounded from the elbow may stop it)
    ASSERT_TRUE(head_stop);       // the head stops it,
    EXPECT_GT(*head_stop, 0.26);  // farther out than the wrist ever could
    EXPECT_EQ(0u, b.r.summary["ground_truth"]["violation_count"].get<size_t>());
}

// Verifies: REQ-SIM-006
TEST(Scenarios, CBothThresholdsMoveOutByTenCentimetres) {
    const ScenarioRun b = scenario("head", "scenario_b.json"), c = scenario("head", "scenario_c.json");
    for (size_t i = 0; i < 4; ++i) {  // r_wrist, nose, neck, r_elbow against the end effector
        EXPECT_NEAR(b.r.s_d[i] + 0.10, c.r.s_d[i], 1e-12) << i;
        EXPECT_NEAR(b.r.s_d_red[i] + 0.10, c.r.s_d_red[i], 1e-12) << i;
    }
    // The same wrist hold (~0.3 m) that only slowed the robot in B stops it in C.
    bool wrist_stop = false;
    for (const auto& rec : c.r.records)
        wrist_stop = wrist_stop || (seen_wrist(c, rec) && rec.decision.mode == SSM_MODE_STOP);
    EXPECT_TRUE(wrist_stop);
    // And the robot slows earlier: the first REDUCED or STOP comes no later than in B.
    EXPECT_LE(c.r.summary["first_reduced_t"].get<double>(), b.r.summary["first_reduced_t"].get<double>());
}

// The paper's upper-body cell (examples/paper/scenario_a_upper_body.json, a
// custom list of 12 COCO-18 names) replays a COCO-18 session by name: before,
// every frame was refused for its hip, knee and ankle keypoints and the robot
// never left STOP. Now it slows, stops and resumes as in scenario A, and every
// decision names an upper-body keypoint; the whole-body ground truth is
// reported incomplete, never PASS. A cell keypoint the session lacks refuses
// the replay, naming it.
// Verifies: REQ-PER-012, REQ-CFG-003
TEST(Scenarios, TheUpperBodyCellReplaysACoco18SessionByName) {
    const ScenarioRun u = scenario("wrist", "scenario_a_upper_body.json");
    ASSERT_EQ(12u, u.cc.human.size());
    EXPECT_EQ(11u, u.cc.kernel->n_limbs);  // the body model's limbs among the 12 names (default)
    std::set<uint32_t> modes;
    for (const auto& rec : u.r.records) {
        modes.insert(rec.decision.mode);
        EXPECT_TRUE(rec.problem.empty()) << rec.t << ": " << rec.problem;
        if (rec.decision.has_pair) {
            const std::string h = human_of(u, rec.decision);
            EXPECT_TRUE(h.find("hip") == std::string::npos && h.find("knee") == std::string::npos &&
                        h.find("ankle") == std::string::npos)
                << h;
        }
    }
    EXPECT_EQ((std::set<uint32_t>{SSM_MODE_STOP, SSM_MODE_REDUCED, SSM_MODE_NORMAL}), modes);
    EXPECT_EQ(SSM_MODE_NORMAL, u.r.records.back().decision.mode);
    // The ground truth covers the whole body through every COCO-18 keypoint's S_g: with the
    // legs unmonitored it cannot pass, and it says so instead of passing on the arms alone.
    const auto& g = u.r.summary["ground_truth"];
    EXPECT_EQ(0u, g["verdict"].get<std::string>().rfind("incomplete: the cell does not monitor every COCO-18", 0))
        << g.dump();
    EXPECT_FALSE(g["pass"].get<bool>());

    nlohmann::json j = nlohmann::json::parse(std::ifstream(src("examples/paper/scenario_a_upper_body.json")));
    j["human"]["keypoints"].push_back("mid_hip");  // BODY_25's, not COCO-18's
    const fs::path bad = fs::temp_directory_path() / ("ssm_upper_body_mid_hip_" + std::to_string(::getpid()) + ".json");
    std::ofstream(bad) << j.dump();
    const config::CellConfig cc = config::load_cell_config(bad.string());
    fs::remove(bad);
    pipeline::ReplayOptions o;
    try {
        pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), fast()), cc, o);
        ADD_FAILURE() << "a cell keypoint the session lacks was replayed";
    } catch (const pipeline::RequestError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("'mid_hip' is not a keypoint of the session's pose model COCO18"))
            << e.what();
    }
}

// The check can fail: fault injection in the replay harness (never in the
// kernel) and a cell whose compensation does not cover the body model.
// Verifies: REQ-SIM-005, REQ-SIM-007
TEST(GroundTruthCheck, FailsWhenTheRobotIgnoresTheKernel) {
    const config::CellConfig cc = config::load_cell_config(src("examples/sim/computed_cell.json"));
    pipeline::ReplayOptions o;
    const pipeline::ReplayResult ok = pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), fast()), cc, o);
    EXPECT_EQ("PASS", ok.summary["ground_truth"]["verdict"].get<std::string>()) << ok.summary["ground_truth"].dump();
    o.test_force_normal = true;
    const pipeline::ReplayResult bad = pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), fast()), cc, o);
    const auto& g = bad.summary["ground_truth"];
    EXPECT_EQ("FAIL", g["verdict"].get<std::string>()) << g.dump();
    EXPECT_GT(g["violation_count"].get<size_t>(), 0u);
    EXPECT_FALSE(g["pass_at_zero_tolerance"].get<bool>());
    // Availability (REQ-SIM-007): the kernel's replay misses no full-speed time (the forced
    // robot ignores decisions that are still right, so it misses none either; see the
    // uncompensated cell below for missed time).
    const auto& av = ok.summary["availability"];
    std::printf("[ availability ] computed cell, wrist: slowed %.2f s, spurious %.2f s %s, missed %.2f s of %.2f s "
                "at full speed\n",
                av["slowed_s"].get<double>(), av["spurious_s"].get<double>(), av["spurious_by_cause_s"].dump().c_str(),
                av["missed_s"].get<double>(), av["full_speed_moving_s"].get<double>());
    EXPECT_EQ(0.0, av["missed_s"].get<double>());
    EXPECT_LE(av["spurious_s"].get<double>(), av["slowed_s"].get<double>());
    EXPECT_GT(av["slowed_s"].get<double>(), 0.0);
}

// Verifies: REQ-SIM-005, REQ-SIM-007
TEST(GroundTruthCheck, FailsWhenTheCompensationDoesNotCoverTheBody) {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(src("examples/sim/computed_cell.json")));
    std::function<void(nlohmann::json&)> zero = [&](nlohmann::json& o) {
        if (o.is_object()) {
            for (auto& [k, v] : o.items()) {
                if (k == "h_compen" || k == "r_compen") v = 0.0;
                else zero(v);
            }
        } else if (o.is_array()) {
            for (auto& v : o) zero(v);
        }
    };
    zero(j);
    const config::CellConfig cc = config::parse_cell_config(j.dump(), "computed_cell_without_compensation.json");
    // The head leaning in: pairs fall below their S_g by more than the tolerance.
    const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(sim::builtin_script("head"), fast()), cc, {});
    EXPECT_EQ("FAIL", r.summary["ground_truth"]["verdict"].get<std::string>()) << r.summary["ground_truth"].dump();
    // Without compensation and without the reduced band (S_p_red = S_p) the kernel commands
    // full speed where a pair is below its S_g: availability counts that time as missed
    // (REQ-SIM-007); the same cell with its band slows down instead and misses none.
    EXPECT_EQ(0.0, r.summary["availability"]["missed_s"].get<double>());
    j["separation"] = {{"s_p", cc.kernel->s_p_m}, {"s_p_red", cc.kernel->s_p_m}};
    const config::CellConfig nb = config::parse_cell_config(j.dump(), "computed_cell_without_compensation_or_band.json");
    const pipeline::ReplayResult m = pipeline::replay(pipeline::simulated_source(sim::builtin_script("head"), fast()), nb, {});
    std::printf("[ availability ] uncompensated cell without the reduced band, head: missed %.2f s of %.2f s at full "
                "speed\n",
                m.summary["availability"]["missed_s"].get<double>(),
                m.summary["availability"]["full_speed_moving_s"].get<double>());
    EXPECT_GT(m.summary["availability"]["missed_s"].get<double>(), 0.0);
    // The wrist approach stays within the tolerance, but not within S_g itself:
    // never PASS, and the zero-tolerance count says why.
    const pipeline::ReplayResult w = pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), fast()), cc, {});
    EXPECT_NE("PASS", w.summary["ground_truth"]["verdict"].get<std::string>());
    EXPECT_GT(w.summary["ground_truth"]["violations_at_zero_tolerance"].get<size_t>(), 0u);
    EXPECT_FALSE(w.summary["ground_truth"]["pass_at_zero_tolerance"].get<bool>());
}

// The verdict's other outcomes, on constructed samples: a robot that never
// moves gives no verdict; a lift error over the tolerance while the bodies are
// within max S_g makes the premise violated (never a silent PASS); without the
// check between frames the result is incomplete.
// Verifies: REQ-SIM-005
TEST(GroundTruthCheck, NoMotionNoVerdictAndThePremiseCounts) {
    pipeline::TruthSample near;
    near.moving = true;
    near.truth.margin = 0.05;
    near.truth.human = 4;
    near.truth.robot = 0;
    near.truth.near = true;
    near.frame = 0;
    pipeline::LiftErrors fine, off;
    fine.all = {{4, 0.02}};
    off.all = {{4, 0.30}};
    off.over = {{4, 0.30}};
    const auto names = sim::coco18_names();
    const std::vector<std::string> rn = {"end_effector", "wrist", "elbow"};
    auto verdict = [&](std::vector<pipeline::TruthSample> s, std::vector<pipeline::LiftErrors> l, bool between) {
        return pipeline::ground_truth_summary(s, l, names, rn, 0.15, between)["verdict"].get<std::string>();
    };
    EXPECT_EQ("PASS", verdict({near}, {fine}, true));
    pipeline::TruthSample still = near;
    still.moving = false;
    EXPECT_EQ("no verdict: the robot never moved", verdict({still}, {fine}, true));
    EXPECT_EQ("premise violated", verdict({near}, {off}, true));
    EXPECT_EQ("incomplete: not checked between frames", verdict({near}, {fine}, false));
    pipeline::TruthSample below = near;
    below.truth.margin = -0.2;
    EXPECT_EQ("FAIL", verdict({below}, {fine}, true));
    EXPECT_EQ("FAIL", verdict({below}, {off}, true));  // a violation is a failure whatever the premise
    const auto g = pipeline::ground_truth_summary({near}, {off}, names, rn, 0.15, true);
    EXPECT_EQ(1u, g["lift_errors_per_keypoint"]["r_wrist"]["over_tolerance"].get<size_t>());
}

namespace {
// The ground-truth campaign over random approaches: every frame and 4x between
// frames while the arm moves, on the computed cell.
struct Campaign {
    std::map<std::string, size_t> verdicts;
    double worst = 1e9, worst_seed = -1, worst_t = 0;
    size_t instants = 0, moving_frames = 0, frames = 0, failures = 0, below_sg = 0, premise = 0,
           relevant = 0;
    size_t lifted = 0, over = 0;
};
Campaign ground_truth_campaign(uint64_t first, uint64_t last, const sim::ErrorModels& errors) {
    const config::CellConfig cc = config::load_cell_config(src("examples/sim/computed_cell.json"));
    Campaign c;
    for (uint64_t seed = first; seed <= last; ++seed) {
        const sim::Script s = sim::random_script(seed);
        sim::SimParams p = fast();
        p.seed = seed;
        p.noise.errors = errors;
        const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(s, p), cc, {});
        const auto& g = r.summary["ground_truth"];
        ++c.verdicts[g["verdict"].get<std::string>()];
        c.frames += r.records.size();
        c.moving_frames += g["frames_moving"].get<size_t>();
        c.instants += g["instants_moving"].get<size_t>();
        c.below_sg += g["violations_at_zero_tolerance"].get<size_t>();
        c.premise += g["premise_frames_violated"].get<size_t>();
        c.relevant += g["frames_bodies_within_max_s_g"].get<size_t>();
        for (const auto& [k, v] : g["lift_errors_per_keypoint"].items()) {
            c.lifted += v["lifted"].get<size_t>();
            c.over += v["over_tolerance"].get<size_t>();
        }
        if (!g["worst_margin_to_s_g_m"].is_null() &&
            g["worst_margin_to_s_g_m"].get<double>() < c.worst) {
            c.worst = g["worst_margin_to_s_g_m"].get<double>();
            c.worst_seed = double(seed);
            c.worst_t = g["t_worst_margin"].get<double>();
        }
        EXPECT_TRUE(g["between_frames_checked"].get<bool>());
        for (const auto& v : g["violations"]) {
            ++c.failures;
            ADD_FAILURE() << "seed " << seed << ": t = " << v["t"] << " s, " << v["human"] << "/"
                          << v["robot"] << " true distance >= " << v["true_distance_lower_bound"]
                          << " m, margin to S_g " << v["margin_to_s_g"] << " m";
        }
    }
    return c;
}
void print_campaign(const char* what, const Campaign& c) {
    std::string vs;
    for (const auto& [k, n] : c.verdicts)
        vs += (vs.empty() ? "" : ", ") + k + " " + std::to_string(n);
    std::printf(
        "ground truth, %s: %zu frames (%zu with the arm moving, %zu instants checked at 4x the "
        "frame "
        "rate); verdicts: %s; instants below S_g - %.2f m: %zu; below S_g: %zu; worst margin to a "
        "pair's S_g "
        "%.4f m (seed %.0f, t = %.2f s); premise violated in %zu of %zu moving frames with the "
        "bodies within max "
        "S_g; lifted keypoints over the tolerance %zu/%zu\n",
        what, c.frames, c.moving_frames, c.instants, vs.c_str(), pipeline::kPerceptionToleranceM,
        c.failures, c.below_sg, c.worst, c.worst_seed, c.worst_t, c.premise, c.relevant, c.over,
        c.lifted);
}
}  // namespace

// Verifies: REQ-SIM-005
TEST(GroundTruth, TwoHundredRandomApproachesKeepEveryPairAboveItsSgMinusTheTolerance) {
    // Whenever the simulated arm moves (at the frames and at 4x the frame rate
    // between them), every pair's true distance stays above that pair's S_g
    // minus the perception tolerance, on a cell whose compensation was
    // computed from the same geometry and whose S_p comes from the ISO/TS
    // 15066 terms of the simulated system.
    const Campaign c = ground_truth_campaign(1, 200, {});
    print_campaign("200 approaches", c);
    EXPECT_EQ(0u, c.failures);
    EXPECT_EQ(0u, c.verdicts.count("FAIL"));
    EXPECT_GT(c.verdicts.at("PASS"),
              100u);  // the check passes for most approaches, not only "premise violated"
    EXPECT_GT(c.moving_frames, c.frames / 4);  // the arm does move: the check is not vacuous
}

// The same check with the realistic error models of a camera and of OpenPose
// (REQ-SIM-008: swaps, ghosts, correlated jitter, flying pixels, IR shadow,
// dark holes, visibility at the reported pixel) over 50 other approaches (the
// error models render more pixels: 100 took 3 minutes under the sanitizers).
// Verifies: REQ-SIM-005, REQ-SIM-008
TEST(GroundTruth, FiftyApproachesUnderTheRealisticErrorModelsKeepEveryPairAboveItsSgMinusTheTolerance) {
    const Campaign c = ground_truth_campaign(201, 250, sim::realistic_errors());
    print_campaign("50 approaches, realistic errors", c);
    EXPECT_EQ(0u, c.failures);
    EXPECT_EQ(0u, c.verdicts.count("FAIL"));
    EXPECT_GT(c.verdicts.count("PASS") ? c.verdicts.at("PASS") : 0u, 25u);
    EXPECT_GT(c.moving_frames, c.frames / 4);
}

// The folder source's robot mask from the robot's joint reports (REQ-CHN-015):
// a frame lifted with the pose given in the cell's input joints (as a JOINTS
// message carries it) is lifted exactly as with the pose the source pictures,
// and frames the mask changes show that it is applied; the history keeps
// finite reports in increasing time and gives the nearest within the age.
// Verifies: REQ-CHN-015
TEST(Online, RobotMaskFromJointReportsIsThePicturedPosesMask) {
    const config::CellConfig cc = config::load_cell_config(src("examples/paper/scenario_a.json"));
    sim::SimParams p = fast();
    p.fps = 5;
    p.width = 320;  // where the mask changes frames 51 and 54 (the wrist by the arm)
    p.height = 240;
    p.robot = pipeline::cell_robot(cc);
    const pipeline::ReplaySource s = pipeline::simulated_source(sim::builtin_script("wrist"), p, true);
    pipeline::Perceiver pictured(s, cc, true), reported(s, cc, true), none(s, cc, false), first(s, cc, true);
    EXPECT_EQ("", reported.joint_not_in_chain());
    pipeline::JointMapper to_input(cc, p.robot->motion.joints);
    size_t changed = 0, moved = 0;
    std::vector<double> q0;  // the arm's pose at frame 0, reported for every frame: not the pictured one
    for (size_t k = 0; k < s.frames; ++k) {
        pipeline::ReplayFrameIn in;
        s.frame(k, in);
        ASSERT_FALSE(in.pictured_q.empty());
        const ssm_joint_input& j = to_input.map(in.pictured_q, 0);
        const std::vector<double> q(j.q, j.q + j.n_joints);
        pictured.lift(k, 0);
        reported.lift(k, 0, &q);
        none.lift(k, 0);
        if (k == 0)
            q0 = q;
        first.lift(k, 0, &q0);
        EXPECT_EQ(pictured.last_line(), reported.last_line()) << "frame " << k;
        changed += none.last_line() != pictured.last_line();
        moved += first.last_line() != pictured.last_line();
    }
    EXPECT_GT(changed, 0u) << "no frame where the mask changes the persons: the test shows nothing";
    EXPECT_GT(moved, 0u) << "the reported pose does not enter the mask";
    const std::vector<double> short_q(1, 0.0);
    EXPECT_THROW(reported.lift(0, 0, &short_q), std::logic_error);
    // The Panda cell's chain has a mimic finger joint the robot's input does not
    // (9 kernel joints, 8 inputs): the reported values are the kernel's, in its order.
    const config::CellConfig panda = config::load_cell_config(src("examples/urdf/panda_cell.json"));
    ASSERT_NE(panda.joint_names.size(), panda.urdf->input_joints.size());
    sim::SimParams pp = p;
    pp.fps = 1;
    pp.robot = pipeline::cell_robot(panda);
    const pipeline::ReplaySource ps = pipeline::simulated_source(sim::builtin_script("workbench"), pp, true);
    pipeline::Perceiver panda_pictured(ps, panda, true), panda_reported(ps, panda, true);
    EXPECT_EQ("", panda_reported.joint_not_in_chain());
    pipeline::JointMapper panda_map(panda, pp.robot->motion.joints);
    for (size_t k = 0; k < ps.frames; ++k) {
        pipeline::ReplayFrameIn in;
        ps.frame(k, in);
        const ssm_joint_input& j = panda_map.map(in.pictured_q, 0);
        const std::vector<double> q(j.q, j.q + j.n_joints);
        panda_pictured.lift(k, 0);
        panda_reported.lift(k, 0, &q);
        EXPECT_EQ(panda_pictured.last_line(), panda_reported.last_line()) << "Panda frame " << k;
    }
    // A robot with a joint the cell's chain does not have: its pose cannot come from the reports.
    auto extra = std::make_shared<sim::SimRobot>(*p.robot);
    extra->motion.joints.push_back("LHand");
    pipeline::ReplaySource s2 = s;
    s2.robot = extra;
    const pipeline::Perceiver other(s2, cc, true);
    EXPECT_EQ("LHand", other.joint_not_in_chain());

    pipeline::JointHistory h(3);
    EXPECT_FALSE(h.nearest(0, 1000).has_value());
    EXPECT_TRUE(h.add(100, {1.0}));
    EXPECT_FALSE(h.add(100, {2.0}));                        // not after the last
    EXPECT_FALSE(h.add(150, {std::nan("")}));               // not finite
    EXPECT_FALSE(h.add(160, {HUGE_VAL}));
    EXPECT_TRUE(h.add(200, {2.0}));
    EXPECT_EQ(100, h.nearest(150, 50)->first);              // as near: the earlier
    EXPECT_EQ(200, h.nearest(151, 50)->first);
    EXPECT_EQ(2.0, h.nearest(151, 50)->second.at(0));
    EXPECT_FALSE(h.nearest(260, 59).has_value());           // farther than the age
    EXPECT_EQ(200, h.nearest(260, 60)->first);
    EXPECT_TRUE(h.add(300, {3.0}));
    EXPECT_TRUE(h.add(400, {4.0}));
    EXPECT_EQ(3u, h.size());
    EXPECT_EQ(200, h.nearest(0, 1000)->first);              // 100 left the history
}
