// Simulation, replay, scenarios and the ground-truth safety test.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <random>

#include "ssm/pipeline/errors.hpp"
#include "ssm/pipeline/ground_truth.hpp"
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

// Verifies: REQ-SIM-002, REQ-SIM-003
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
    const pipeline::ReplayResult mem = pipeline::replay(pipeline::simulated_source(s, p), cc, {});
    ASSERT_EQ(disk.decision_lines.size(), mem.decision_lines.size());
    for (size_t k = 0; k < disk.decision_lines.size(); ++k) EXPECT_EQ(disk.decision_lines[k], mem.decision_lines[k]) << k;
    EXPECT_EQ(disk.summary.dump(), mem.summary.dump());
    // The replay's output folder: decisions, summary, plots, overlay, page.
    const std::string out = dir + "_out";
    pipeline::write_replay(out, pipeline::session_source(dir), cc, {}, disk);
    for (const char* f : {"decisions.jsonl", "summary.json", "distance_r_wrist_end_effector.svg", "distance_nose_end_effector.svg",
                          "overlay.png", "index.html"})
        EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    fs::remove_all(dir);
    fs::remove_all(out);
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

// Verifies: REQ-SIM-005
TEST(GroundTruth, TwoHundredRandomApproachesKeepEveryPairAboveItsSgMinusTheTolerance) {
    // Whenever the simulated arm moves (at the frames and at 4x the frame rate
    // between them), every pair's true distance stays above that pair's S_g
    // minus the perception tolerance, on a cell whose compensation was
    // computed from the same geometry and whose S_p comes from the ISO/TS
    // 15066 terms of the simulated system.
    const config::CellConfig cc = config::load_cell_config(src("examples/sim/computed_cell.json"));
    std::map<std::string, size_t> verdicts;
    double worst = 1e9, worst_seed = -1, worst_t = 0;
    size_t instants = 0, moving_frames = 0, frames = 0, failures = 0, below_sg = 0, premise = 0, relevant = 0;
    size_t lifted = 0, over = 0;
    for (uint64_t seed = 1; seed <= 200; ++seed) {
        const sim::Script s = sim::random_script(seed);
        sim::SimParams p = fast();
        p.seed = seed;
        const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(s, p), cc, {});
        const auto& g = r.summary["ground_truth"];
        ++verdicts[g["verdict"].get<std::string>()];
        frames += r.records.size();
        moving_frames += g["frames_moving"].get<size_t>();
        instants += g["instants_moving"].get<size_t>();
        below_sg += g["violations_at_zero_tolerance"].get<size_t>();
        premise += g["premise_frames_violated"].get<size_t>();
        relevant += g["frames_bodies_within_max_s_g"].get<size_t>();
        for (const auto& [k, v] : g["lift_errors_per_keypoint"].items()) {
            lifted += v["lifted"].get<size_t>();
            over += v["over_tolerance"].get<size_t>();
        }
        if (!g["worst_margin_to_s_g_m"].is_null() && g["worst_margin_to_s_g_m"].get<double>() < worst) {
            worst = g["worst_margin_to_s_g_m"].get<double>();
            worst_seed = double(seed);
            worst_t = g["t_worst_margin"].get<double>();
        }
        EXPECT_TRUE(g["between_frames_checked"].get<bool>());
        for (const auto& v : g["violations"]) {
            ++failures;
            ADD_FAILURE() << "seed " << seed << ": t = " << v["t"] << " s, " << v["human"] << "/" << v["robot"]
                          << " true distance >= " << v["true_distance_lower_bound"] << " m, margin to S_g "
                          << v["margin_to_s_g"] << " m";
        }
    }
    std::string vs;
    for (const auto& [k, n] : verdicts) vs += (vs.empty() ? "" : ", ") + k + " " + std::to_string(n);
    std::printf("ground truth: 200 approaches, %zu frames (%zu with the arm moving, %zu instants checked at 4x the frame "
                "rate); verdicts: %s; instants below S_g - %.2f m: %zu; below S_g: %zu; worst margin to a pair's S_g "
                "%.4f m (seed %.0f, t = %.2f s); premise violated in %zu of %zu moving frames with the bodies within max "
                "S_g; lifted keypoints over the tolerance %zu/%zu\n",
                frames, moving_frames, instants, vs.c_str(), pipeline::kPerceptionToleranceM, failures, below_sg, worst, worst_seed,
                worst_t, premise, relevant, over, lifted);
    EXPECT_EQ(0u, failures);
    EXPECT_EQ(0u, verdicts["FAIL"]);
    EXPECT_GT(verdicts["PASS"], 100u);           // the check passes for most approaches, not only "premise violated"
    EXPECT_GT(moving_frames, frames / 4);        // the arm does move: the check is not vacuous
}
