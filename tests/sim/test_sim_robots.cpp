// Any robot, not only the Nao (REQ-SIM-011): a URDF arm's motion, its capsules,
// its rendering, and the closed-loop replay of the industrial workbench
// scenario with the ground-truth check.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "ssm/config/cell_config.hpp"
#include "ssm/pipeline/errors.hpp"
#include "ssm/pipeline/replay.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/robot.hpp"
#include "ssm/sim/scene.hpp"
#include "ssm/sim/splitmix.hpp"
#include "ssm/sim/urdf_geometry.hpp"

using namespace ssm;
using Eigen::Vector3d;

namespace {
std::string src(const std::string& rel) { return std::string(SSM_SOURCE_DIR) + "/" + rel; }

struct Arm {
    const char* urdf;
    const char* base;
};
const Arm kArms[] = {{"tests/data/urdf/ur5.urdf", "base_link"},
                     {"tests/data/urdf/panda.urdf", "panda_link0"},
                     {"tests/data/urdf/kuka_iiwa.urdf", "lbr_iiwa_link_0"}};

sim::SimParams fast_ur5(const config::CellConfig& cc) {
    sim::SimParams p;
    p.windows_only = true;
    p.color = false;
    p.robot = pipeline::cell_robot(cc);
    return p;
}
}  // namespace

// At full speed with a short period (0.5 s, so that the velocity cut acts), every
// joint of each URDF arm stays within its limits and below its velocity limit,
// and |dq/dphase| stays within the motion's stated bound.
// Verifies: REQ-SIM-011
TEST(AnyRobot, TheUrdfMotionKeepsEveryJointWithinItsLimitsAndItsVelocity) {
    for (const Arm& arm : kArms) {
        const sim::RobotGeometry g =
            sim::load_robot_geometry(src(arm.urdf), arm.base, sim::density_named("coarse"));
        const double period = 0.5;
        const robots::ArmMotion m =
            sim::urdf_motion(g.joints, g.lower, g.upper, g.velocity, period);
        ASSERT_EQ(g.joints, m.joints) << arm.urdf;
        bool cut = false;  // some joint's amplitude was cut by its velocity limit
        const int n = 4000;
        for (int k = 0; k < n; ++k) {
            const double ph = double(k) / n, h = 1.0 / n;
            const std::vector<double> q = m.at(ph), q1 = m.at(ph + h);
            for (size_t j = 0; j < q.size(); ++j) {
                EXPECT_GE(q[j], g.lower[j] - 1e-12) << arm.urdf << " " << g.joints[j];
                EXPECT_LE(q[j], g.upper[j] + 1e-12) << arm.urdf << " " << g.joints[j];
                const double per_phase = std::abs(q1[j] - q[j]) / h;
                EXPECT_LE(per_phase, m.max_joint_per_phase * (1 + 1e-6))
                    << arm.urdf << " " << g.joints[j];
                if (g.velocity[j] > 0) {
                    EXPECT_LE(per_phase / period, 0.8 * g.velocity[j] * (1 + 1e-6))
                        << arm.urdf << " " << g.joints[j];
                    cut = cut || per_phase / period > 0.75 * g.velocity[j];
                }
            }
        }
        EXPECT_TRUE(cut)
            << arm.urdf
            << ": no joint near its velocity limit: the test would not see a missing cut";
    }
}

// Each moving link's capsule holds every collision sample of that link at
// random joint values (so the rendered, masked and measured robot is never
// smaller than its collision geometry).
// Verifies: REQ-SIM-011
TEST(AnyRobot, EveryLinkCapsuleHoldsItsCollisionGeometry) {
    for (const Arm& arm : kArms) {
        const sim::RobotGeometry g =
            sim::load_robot_geometry(src(arm.urdf), arm.base, sim::density_named("coarse"));
        const auto robot = sim::urdf_robot(src(arm.urdf), arm.base, {}, 4.0);
        uint64_t state = 7;
        for (int pose = 0; pose < 20; ++pose) {
            const std::vector<double> q = sim::draw_joints(g, state, pose == 0);
            const auto poses = g.link_poses(q);
            const sim::Body b = robot->body(q);
            size_t checked = 0;
            for (const sim::LinkGeometry& l : g.links) {
                const auto part =
                    std::find_if(b.parts.begin(), b.parts.end(),
                                 [&](const sim::Part& p) { return p.name == l.link; });
                ASSERT_NE(part, b.parts.end()) << arm.urdf << " " << l.link;
                for (const Vector3d& x : l.samples) {
                    const Vector3d w = poses.at(l.link) * x;
                    EXPECT_LE(sim::point_segment_distance(w, part->c.a, part->c.b),
                              part->c.r - l.delta + 1e-9)
                        << arm.urdf << " " << l.link;
                    ++checked;
                }
            }
            EXPECT_GT(checked, 100u);
        }
    }
}

// The UR5 is in the picture: the depth at the projected pixel of a point on its
// forearm capsule's axis is the capsule's near surface there, and with
// --no-robot (render_robot off) it is the room behind.
// Verifies: REQ-SIM-011, REQ-SIM-010
TEST(AnyRobot, TheUr5IsRenderedAtItsJointValues) {
    const config::CellConfig cc = config::load_cell_config(src("examples/urdf/ur5_cell.json"));
    sim::SimParams p;
    p.color = false;
    p.robot = pipeline::cell_robot(cc);
    p.noise.depth_holes = 0;
    p.noise.depth_sigma_at_1m = 0;
    const sim::Script s = sim::builtin_script("workbench");
    const sim::Camera cam = sim::camera_for(p);
    const std::vector<double> q = p.robot->motion.at(0.3);
    const sim::Body b = p.robot->body(q);
    const auto fore = std::find_if(b.parts.begin(), b.parts.end(),
                                   [](const sim::Part& x) { return x.name == "forearm_link"; });
    ASSERT_NE(fore, b.parts.end());
    const Vector3d w = 0.5 * (fore->c.a + fore->c.b);
    const Vector3d pc = cam.pose.R.transpose() * (w - cam.pose.t);
    const auto px = perception::project(cam.in, pc);
    ASSERT_TRUE(px.has_value());
    const int u = int(std::lround(px->x())), v = int(std::lround(px->y()));
    const sim::SimFrame with = sim::render_frame(s, p, cam, 0, &q);
    const double z =
        with.depth.raw[size_t(v) * size_t(cam.in.width) + size_t(u)] * cam.in.depth_scale;
    // The forearm's near surface or a neighbouring link's capsule in front of it, not the room.
    EXPECT_LT(z, pc.z() + 1e-3);
    EXPECT_GT(z, pc.z() - 0.5);
    p.render_robot = false;
    const sim::SimFrame without = sim::render_frame(s, p, cam, 0, &q);
    const double z0 =
        without.depth.raw[size_t(v) * size_t(cam.in.width) + size_t(u)] * cam.in.depth_scale;
    EXPECT_GT(z0, pc.z() + 0.5) << "without the robot the pixel sees the room behind";
}

// The industrial scenario: the UR5 cell replays the workbench script in closed
// loop (the URDF arm follows the decisions, rendered and masked): it slows and
// stops as she walks up, resumes after she leaves, and the ground truth passes;
// the same replay with a robot that ignores the kernel fails it.
// Verifies: REQ-SIM-011, REQ-SIM-005, REQ-SIM-006
TEST(AnyRobot, TheUr5WorkbenchStopsForHerResumesAndPassesTheGroundTruth) {
    const config::CellConfig cc = config::load_cell_config(src("examples/urdf/ur5_cell.json"));
    const sim::SimParams p = fast_ur5(cc);
    const sim::Script s = sim::builtin_script("workbench");
    pipeline::ReplayOptions o;
    o.pairs = {{"r_wrist", "tool"}};
    const pipeline::ReplayResult r = pipeline::replay(pipeline::simulated_source(s, p), cc, o);
    const auto& sm = r.summary;
    // After the start-up hold, the first STOP that follows full speed: her, walking up.
    double stop_t = -1;
    for (size_t k = 1; k < r.records.size() && stop_t < 0; ++k)
        if (r.records[k].decision.mode == SSM_MODE_STOP &&
            r.records[k - 1].decision.mode != SSM_MODE_STOP && r.records[k].t > 1.0)
            stop_t = r.records[k].t;
    EXPECT_GT(stop_t, 1.0) << sm["transitions"].dump();
    EXPECT_LT(stop_t, 7.0) << sm["transitions"].dump();
    // She is out of every S_d_red by 19 s: the robot is back at full speed.
    EXPECT_EQ(SSM_MODE_NORMAL, r.records.back().decision.mode);
    bool moved_late = false;
    for (const auto& rec : r.records)
        moved_late = moved_late || (rec.t > 18.0 && rec.moving);
    EXPECT_TRUE(moved_late);
    const auto& g = sm["ground_truth"];
    EXPECT_EQ("PASS", g["verdict"].get<std::string>()) << g.dump();
    EXPECT_GT(g["instants_moving"].get<size_t>(), 100u);
    EXPECT_EQ(r.records.size(), sm["robot_mask"]["frames_masked"].get<size_t>());
    EXPECT_NE(std::string::npos, sm["robot"].get<std::string>().find("ur5.urdf"));
    std::printf(
        "[ ur5 workbench ] STOP %.2f s, REDUCED %.2f s, stopped for her at %.2f s; worst margin to "
        "S_g "
        "%.3f m; %zu keypoints on the robot\n",
        sm["time_in_mode_s"]["STOP"].get<double>(), sm["time_in_mode_s"]["REDUCED"].get<double>(),
        stop_t, g["worst_margin_to_s_g_m"].get<double>(),
        sm["keypoints"]["on_robot"].get<size_t>());
    o.test_force_normal = true;
    const pipeline::ReplayResult bad = pipeline::replay(pipeline::simulated_source(s, p), cc, o);
    EXPECT_EQ("FAIL", bad.summary["ground_truth"]["verdict"].get<std::string>())
        << bad.summary["ground_truth"].dump();
}

// A simulated source of one robot is refused with a cell of another, and a
// cell whose robot has no joints cannot be simulated.
// Verifies: REQ-SIM-011
TEST(AnyRobot, ACellOfAnotherRobotThanTheSourceIsRefused) {
    const config::CellConfig ur5 = config::load_cell_config(src("examples/urdf/ur5_cell.json"));
    sim::SimParams nao;
    nao.windows_only = true;
    nao.color = false;
    try {
        (void)pipeline::replay(pipeline::simulated_source(sim::builtin_script("wrist"), nao), ur5,
                               {});
        ADD_FAILURE() << "a Nao source replayed with the UR5 cell";
    } catch (const pipeline::RequestError& e) {
        EXPECT_NE(std::string::npos,
                  std::string(e.what()).find("is not the one the simulated source renders"))
            << e.what();
    }
    const config::CellConfig direct = config::parse_cell_config(
        R"({"format":"ssm-cell/1","human":{"keypoints":["a","b"]},)"
        R"("robot":{"keypoints":[{"name":"ee","r_compen":0.06}]},"separation":{"s_p":0.05,"s_p_red":0.2}})",
        "direct.json");
    EXPECT_THROW((void)pipeline::cell_robot(direct), pipeline::RequestError);
}
