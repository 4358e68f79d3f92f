// URDF import on the real URDFs of tests/data/urdf (Nao V5, Franka Panda,
// KUKA iiwa, UR5: mimic and continuous joints, package:// meshes, gazebo and
// transmission blocks) and on small ones written for the tests.
// Verifies: REQ-ROB-003
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <urdf_parser/urdf_parser.h>

#include "ssm/robots/robots.hpp"
#include "ssm/robots/urdf_chain.hpp"

using namespace ssm::robots;

namespace {
const std::string kDir = std::string(SSM_SOURCE_DIR) + "/tests/data/urdf/";

std::vector<ssm_vec3> kernel_fk(const UrdfChain& u, const std::vector<double>& q) {
    std::vector<ssm_vec3> out(u.chain.n_keypoints);
    EXPECT_EQ(SSM_OK, ssm_chain_forward(&u.chain, q.data(), q.size(), out.data(), out.size()));
    return out;
}

// Independent reference: walk the URDF from the link up to the base,
// composing every joint (fixed ones included) with Eigen, no folding.
Eigen::Vector3d naive_fk(const std::string& file, const std::string& base, const std::string& link,
                         const Eigen::Vector3d& offset, const std::map<std::string, double>& q) {
    const auto model = urdf::parseURDFFile(file);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (auto l = model->getLink(link); l->name != base; l = model->getLink(l->parent_joint->parent_link_name)) {
        const auto& j = l->parent_joint;
        const auto& p = j->parent_to_joint_origin_transform;
        Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
        o.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
        o.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
        Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
        const Eigen::Vector3d ax = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
        double v = q.count(j->name) ? q.at(j->name) : 0.0;
        if (j->mimic) v = j->mimic->multiplier * q.at(j->mimic->joint_name) + j->mimic->offset;
        if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) m.linear() = Eigen::AngleAxisd(v, ax).toRotationMatrix();
        if (j->type == urdf::Joint::PRISMATIC) m.translation() = v * ax;
        T = o * m * T;
    }
    return T * offset;
}

// Random joint values within the limits, by name, for the input joints.
std::map<std::string, double> random_pose(const UrdfChain& u, std::mt19937& g) {
    std::map<std::string, double> q;
    for (size_t k = 0; k < u.joint_names.size(); ++k) {
        const ssm_joint& j = u.chain.joints[k];
        const double lo = std::max(j.lower, -3.2), hi = std::min(j.upper, 3.2);
        q[u.joint_names[k]] = std::uniform_real_distribution<double>(lo, hi)(g);
    }
    return q;
}

void expect_matches_naive(const std::string& file, const std::string& base, const std::vector<UrdfKeypoint>& kps,
                          int poses = 50) {
    const UrdfChain u = chain_from_urdf(kDir + file, base, kps);
    std::mt19937 g(11);
    for (int n = 0; n < poses; ++n) {
        const auto named = random_pose(u, g);
        const auto got = kernel_fk(u, u.joint_values(named));
        for (size_t k = 0; k < kps.size(); ++k) {
            const Eigen::Vector3d want =
                naive_fk(kDir + file, base, kps[k].link, Eigen::Vector3d(kps[k].offset_m[0], kps[k].offset_m[1], kps[k].offset_m[2]), named);
            EXPECT_NEAR(want.x(), got[k].x_m, 1e-9) << file << " " << kps[k].name;
            EXPECT_NEAR(want.y(), got[k].y_m, 1e-9) << file << " " << kps[k].name;
            EXPECT_NEAR(want.z(), got[k].z_m, 1e-9) << file << " " << kps[k].name;
        }
    }
}
}  // namespace

TEST(Urdf, NaoV5LeftArmEqualsTheBuiltInChain) {
    const UrdfChain u = chain_from_urdf(kDir + "nao_v50.urdf", "torso",
                                        {{"end_effector", "l_wrist", {0.05775, 0.0, -0.01231}},
                                         {"wrist", "l_wrist", {0, 0, 0}},
                                         {"elbow", "LElbow", {0, 0, 0}}});
    EXPECT_EQ((std::vector<std::string>{"LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"}),
              u.joint_names);
    const BuiltinChain b = builtin_chain("nao_left_arm");
    std::mt19937 g(5);
    for (int n = 0; n < 100; ++n) {
        std::vector<double> q(5);
        for (size_t k = 0; k < 5; ++k)
            q[k] = std::uniform_real_distribution<double>(b.chain.joints[k].lower, b.chain.joints[k].upper)(g);
        std::vector<ssm_vec3> a(3), c(3);
        ASSERT_EQ(SSM_OK, ssm_chain_forward(&u.chain, q.data(), 5, a.data(), 3));
        ASSERT_EQ(SSM_OK, ssm_chain_forward(&b.chain, q.data(), 5, c.data(), 3));
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(a[k].x_m, c[k].x_m, 1e-12);
            EXPECT_NEAR(a[k].y_m, c[k].y_m, 1e-12);
            EXPECT_NEAR(a[k].z_m, c[k].z_m, 1e-12);
        }
    }
    EXPECT_NEAR(-2.08567, u.chain.joints[0].lower, 1e-12);  // the URDF's own limits
}

TEST(Urdf, RealUrdfsMatchANaiveWalk) {
    expect_matches_naive("nao_v50.urdf", "torso",
                         {{"l_hand", "l_wrist", {0.05775, 0, -0.01231}}, {"r_hand", "r_wrist", {0.05775, 0, -0.01231}},
                          {"head", "Head", {0, 0, 0.05}}});
    expect_matches_naive("panda.urdf", "panda_link0",
                         {{"flange", "panda_link8", {0, 0, 0}}, {"left_finger", "panda_leftfinger", {0, 0.01, 0.05}},
                          {"right_finger", "panda_rightfinger", {0, -0.01, 0.05}}, {"elbow", "panda_link4", {0, 0, 0}}});
    expect_matches_naive("kuka_iiwa.urdf", "lbr_iiwa_link_0",
                         {{"flange", "lbr_iiwa_link_7", {0, 0, 0.045}}, {"elbow", "lbr_iiwa_link_4", {0, 0, 0}}});
    expect_matches_naive("ur5.urdf", "base_link", {{"tool", "tool0", {0, 0, 0.1}}, {"wrist", "wrist_2_link", {0, 0, 0}}});
}

TEST(Urdf, MimicJointIsFilledFromItsMaster) {
    const UrdfChain u = chain_from_urdf(kDir + "panda.urdf", "panda_link0",
                                        {{"left", "panda_leftfinger", {0, 0, 0}}, {"right", "panda_rightfinger", {0, 0, 0}}});
    ASSERT_EQ(1u, u.mimics.size());
    EXPECT_EQ("panda_finger_joint1", u.mimics[0].master);
    EXPECT_EQ(u.joint_names.size() - 1, u.input_joints.size());
    std::map<std::string, double> q;
    for (const auto& n : u.input_joints) q[n] = 0.0;
    q["panda_finger_joint1"] = 0.03;
    const auto v = u.joint_values(q);
    EXPECT_DOUBLE_EQ(0.03, v[u.mimics[0].joint]);
    q.erase("panda_finger_joint1");
    EXPECT_THROW(u.joint_values(q), UrdfError);
}

TEST(Urdf, TwoLinkHandComputed) {
    const UrdfChain u = chain_from_urdf(kDir + "two_link.urdf", "base", {{"tip", "slider", {0, 0, 0}}, {"elbow", "upper", {0.4, 0, 0}}});
    ASSERT_EQ((std::vector<std::string>{"shoulder", "elbow", "slide"}), u.joint_names);
    EXPECT_NEAR(-SSM_MAX_JOINT_ANGLE_RAD, u.chain.joints[1].lower, 0);  // continuous
    for (const auto& qv : std::vector<std::array<double, 3>>{{0, 0, 0}, {0.3, -0.7, 0.05}, {-1.2, 2.5, 0.1}}) {
        const auto p = kernel_fk(u, {qv[0], qv[1], qv[2]});
        const double a = qv[0], b = qv[0] + qv[1], s = qv[2];
        EXPECT_NEAR(0.4 * std::cos(a) + 0.3 * std::cos(b) + s * std::cos(b + M_PI / 2), p[0].x_m, 1e-12);
        EXPECT_NEAR(0.4 * std::sin(a) + 0.3 * std::sin(b) + s * std::sin(b + M_PI / 2), p[0].y_m, 1e-12);
        EXPECT_NEAR(0.5, p[0].z_m, 1e-12);
        EXPECT_NEAR(0.4 * std::cos(a), p[1].x_m, 1e-12);
    }
}

TEST(Urdf, ErrorsNameTheProblem) {
    auto msg = [](auto f) {
        try {
            f();
        } catch (const UrdfError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "unsupported_floating.urdf", "world", {{"b", "body", {0, 0, 0}}}); })
                                     .find("joint 'free': unsupported type"));
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "two_link.urdf", "base", {{"x", "forearm", {0, 0, 0}}}); })
                                     .find("link 'forearm' not in the model"));
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "two_link.urdf", "lower", {{"x", "upper", {0, 0, 0}}}); })
                                     .find("is not below base link 'lower'"));
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "two_link.urdf", "pelvis", {{"x", "upper", {0, 0, 0}}}); })
                                     .find("base link 'pelvis' not in the model"));
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "missing.urdf", "base", {{"x", "upper", {0, 0, 0}}}); })
                                     .find("cannot open file"));
    EXPECT_NE(std::string::npos, msg([] { chain_from_urdf(kDir + "SOURCES.md", "base", {{"x", "upper", {0, 0, 0}}}); })
                                     .find("SOURCES.md: not XML"));
}
