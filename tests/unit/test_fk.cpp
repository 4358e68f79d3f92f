// Kernel forward kinematics: Nao reference poses, sin/cos accuracy, chain
// validation, the joint step, and a property against the Eigen reference.
// Verifies: REQ-KER-050, REQ-KER-051, REQ-KER-052, REQ-ROB-001, REQ-ROB-002
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "internal.hpp"  // ssm::kernel_internal
#include "ssm/robots/robots.hpp"
#include "../support/stack.hpp"

using ssm::robots::builtin_chain;

namespace {
std::vector<ssm_vec3> fk(const ssm_chain& c, const std::vector<double>& q) {
    std::vector<ssm_vec3> out(c.n_keypoints);
    EXPECT_EQ(SSM_OK, ssm_chain_forward(&c, q.data(), q.size(), out.data(), out.size()));
    return out;
}
void expect_mm(const ssm_vec3& p, double x, double y, double z) {
    EXPECT_NEAR(x / 1000.0, p.x_m, 1e-12);
    EXPECT_NEAR(y / 1000.0, p.y_m, 1e-12);
    EXPECT_NEAR(z / 1000.0, p.z_m, 1e-12);
}
}  // namespace

// The reference poses of shared/reference/domain.md section 5 (mm, torso frame).
TEST(Fk, NaoLeftArmReferencePoses) {
    const auto b = builtin_chain("nao_left_arm");
    ASSERT_EQ(5u, b.chain.n_joints);
    ASSERT_EQ((std::vector<std::string>{"end_effector", "wrist", "elbow"}), b.keypoint_names);
    EXPECT_EQ((std::vector<double>{0.06, 0.05, 0.06}), b.r_compen_m);
    auto p = fk(b.chain, {0, 0, 0, 0, 0});  // outside the elbow-roll limit: valid as maths
    expect_mm(p[2], 105, 113, 100);
    expect_mm(p[1], 160.95, 113, 100);
    expect_mm(p[0], 218.7, 113, 87.69);
    p = fk(b.chain, {M_PI / 2, 0, 0, 0, 0});
    expect_mm(p[2], 0, 113, -5);
    expect_mm(p[1], 0, 113, -60.95);
    expect_mm(p[0], -12.31, 113, -118.7);
}

TEST(Fk, NaoRightArmIsTheMirror) {
    const auto l = builtin_chain("nao_left_arm");
    const auto r = builtin_chain("nao_right_arm");
    const std::vector<double> ql = {0.3, 0.2, -0.4, -0.5, 0.1};
    const std::vector<double> qr = {0.3, -0.2, 0.4, 0.5, -0.1};  // mirrored roll and yaw
    const auto pl = fk(l.chain, ql), pr = fk(r.chain, qr);
    for (size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(pl[k].x_m, pr[k].x_m, 1e-12);
        EXPECT_NEAR(pl[k].y_m, -pr[k].y_m, 1e-12);
        EXPECT_NEAR(pl[k].z_m, pr[k].z_m, 1e-12);
    }
    EXPECT_EQ("RElbowRoll", r.joint_names[3]);
    EXPECT_DOUBLE_EQ(0.0349, r.chain.joints[3].lower);
    const auto both = builtin_chain("nao_arms");
    EXPECT_EQ(10u, both.chain.n_joints);
    EXPECT_EQ(6u, both.chain.n_keypoints);
    EXPECT_EQ("r_elbow", both.keypoint_names[5]);
    EXPECT_THROW(builtin_chain("pepper"), std::invalid_argument);
}

TEST(Fk, KernelSinCosIsAccurate) {
    double worst = 0.0;
    for (int k = -400000; k <= 400000; ++k) {
        const double x = SSM_MAX_JOINT_ANGLE_RAD * k / 400000.0;
        double s = 0, c = 0;
        ssm::detail::sin_cos(x, s, c);
        worst = std::max({worst, std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))});
    }
    EXPECT_LT(worst, 1e-15);
    RecordProperty("sin_cos_worst_abs_error", std::to_string(worst));
}

TEST(Fk, ChainValidationNamesTheBadField) {
    // value: the error record's value (0 when it is not numeric, ssm.h); kAny: not checked.
    constexpr double kAny = -12345.0;
    struct Case { const char* name; void (*mutate)(ssm_chain&); ssm_field field; uint32_t index; ssm_reason reason; double value; };
    const Case cases[] = {
        {"forward parent", [](ssm_chain& c) { c.joints[1].parent = 3; }, SSM_FIELD_JOINT_PARENT, 1, SSM_REASON_UNKNOWN_INDEX, 3.0},
        {"self parent", [](ssm_chain& c) { c.joints[2].parent = 2; }, SSM_FIELD_JOINT_PARENT, 2, SSM_REASON_UNKNOWN_INDEX, 2.0},
        {"type", [](ssm_chain& c) { c.joints[0].type = 5; }, SSM_FIELD_JOINT_TYPE, 0, SSM_REASON_BAD_ENUM, 5.0},
        {"axis", [](ssm_chain& c) { c.joints[3].axis[0] = 0.5; }, SSM_FIELD_JOINT_AXIS, 3, SSM_REASON_NOT_UNIT, kAny},
        {"axis nan", [](ssm_chain& c) { c.joints[3].axis[2] = NAN; }, SSM_FIELD_JOINT_AXIS, 3, SSM_REASON_NOT_UNIT, kAny},
        {"rotation", [](ssm_chain& c) { c.joints[4].origin_rot[0] = 2.0; }, SSM_FIELD_JOINT_ORIGIN, 4, SSM_REASON_NOT_ROTATION, 0.0},
        {"reflection", [](ssm_chain& c) { c.joints[4].origin_rot[8] = -1.0; }, SSM_FIELD_JOINT_ORIGIN, 4, SSM_REASON_NOT_ROTATION, 0.0},
        {"origin far", [](ssm_chain& c) { c.joints[2].origin_xyz_m[0] = 11.0; }, SSM_FIELD_JOINT_ORIGIN, 2, SSM_REASON_TOO_LARGE, 0.0},
        {"limits reversed", [](ssm_chain& c) { c.joints[1].lower = 2.0; }, SSM_FIELD_JOINT_LIMITS, 1, SSM_REASON_BAD_LIMITS, kAny},
        {"limits too wide", [](ssm_chain& c) { c.joints[1].upper = 13.0; }, SSM_FIELD_JOINT_LIMITS, 1, SSM_REASON_TOO_LARGE, kAny},
        {"limits infinite", [](ssm_chain& c) { c.joints[1].upper = INFINITY; }, SSM_FIELD_JOINT_LIMITS, 1, SSM_REASON_NOT_FINITE, kAny},
        {"keypoint joint", [](ssm_chain& c) { c.keypoints[1].joint = 5; }, SSM_FIELD_CHAIN_KEYPOINT_JOINT, 1, SSM_REASON_UNKNOWN_INDEX, 5.0},
        {"keypoint offset", [](ssm_chain& c) { c.keypoints[0].offset_m[1] = NAN; }, SSM_FIELD_CHAIN_KEYPOINT_OFFSET, 0, SSM_REASON_TOO_LARGE, 0.0},
        {"no joints", [](ssm_chain& c) { c.n_joints = 0; }, SSM_FIELD_CHAIN_N_JOINTS, SSM_NO_INDEX, SSM_REASON_ZERO_COUNT, kAny},
        {"too many joints", [](ssm_chain& c) { c.n_joints = 17; }, SSM_FIELD_CHAIN_N_JOINTS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY, kAny},
        {"base", [](ssm_chain& c) { c.base_rot[1] = 0.3; }, SSM_FIELD_CHAIN_BASE, SSM_NO_INDEX, SSM_REASON_NOT_ROTATION, 0.0},
    };
    for (const Case& k : cases) {
        SCOPED_TRACE(k.name);
        ssm_chain c = builtin_chain("nao_left_arm").chain;
        k.mutate(c);
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&c, &e));
        EXPECT_EQ(uint32_t(k.field), e.field) << ssm_field_name(e.field);
        EXPECT_EQ(k.index, e.index);
        EXPECT_EQ(uint32_t(k.reason), e.reason) << ssm_reason_text(e.reason);
        EXPECT_STRNE("?", ssm_field_name(e.field));
        if (k.value != kAny) {
            EXPECT_EQ(k.value, e.value);
        }
    }
}

namespace {
// Scenario A cell with the Nao left arm; the person's wrist at `pos`.
struct JointRig {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    ssm::robots::BuiltinChain arm = builtin_chain("nao_left_arm");
    int64_t t = 1'000'000'000;
    JointRig() {
        ssm_config c;
        ssm_config_init(&c);
        c.n_human = 1;
        c.n_robot = 3;
        c.h_compen_m[0] = 0.15;
        for (int j = 0; j < 3; ++j) c.r_compen_m[j] = arm.r_compen_m[j];
        c.s_p_m = 0.05;
        c.s_p_red_m = 0.20;
        c.restart = SSM_RESTART_AUTOMATIC;
        EXPECT_EQ(SSM_OK, ssm_monitor_init(mon.get(), &c, nullptr));
        EXPECT_EQ(SSM_OK, ssm_monitor_set_chain(mon.get(), &arm.chain, nullptr));
    }
    ssm_decision step(const std::vector<double>& q, ssm_vec3 wrist, uint32_t n = 5) {
        t += 20'000'000;
        ssm_human_input h;
        std::memset(&h, 0, sizeof h);
        h.struct_size = sizeof h;
        h.capture_ns = t;
        h.n_persons = 1;
        h.persons[0].kp[0] = {wrist, 0.9, 1, 0};
        ssm_joint_input j;
        std::memset(&j, 0, sizeof j);
        j.struct_size = sizeof j;
        j.capture_ns = t;
        j.n_joints = n;
        for (size_t k = 0; k < q.size(); ++k) j.q[k] = q[k];
        ssm_decision d;
        d.struct_size = sizeof d;
        EXPECT_EQ(SSM_OK, ssm_monitor_step_joints(mon.get(), &h, &j, t, &d));
        return d;
    }
};
const std::vector<double> kPose = {0.2, 0.1, -0.5, -0.6, 0.0};
}  // namespace

TEST(Fk, JointStepComputesKeypointsInTheKernel) {
    JointRig rig;
    const auto p = fk(rig.arm.chain, kPose);
    // Wrist of the person 0.30 m in front of the end effector: S_d = 0.26, S_d_red = 0.41.
    ssm_decision d = rig.step(kPose, {p[0].x_m + 0.30, p[0].y_m, p[0].z_m});
    EXPECT_EQ(uint32_t(SSM_MODE_REDUCED), d.mode);
    EXPECT_EQ(0u, d.pair.robot);
    EXPECT_NEAR(0.30, d.distance_m, 1e-12);
    d = rig.step(kPose, {p[0].x_m + 0.20, p[0].y_m, p[0].z_m});
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    d = rig.step(kPose, {p[0].x_m + 2.0, p[0].y_m, p[0].z_m});
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
}

// Joint slots past n_joints are not values of the chain: not read, not checked.
// Verifies: REQ-KER-051
TEST(Fk, JointSlotsBeyondTheCountAreNotRead) {
    JointRig rig;
    const ssm_vec3 far = {3.0, 0.0, 0.0};
    std::vector<double> q = kPose;
    q.resize(SSM_MAX_JOINTS, std::numeric_limits<double>::quiet_NaN());
    const ssm_decision d = rig.step(q, far);
    EXPECT_EQ(0u, d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), d.mode);
}

TEST(Fk, JointFaultsGiveStop) {
    JointRig rig;
    const ssm_vec3 far = {3.0, 0.0, 0.0};
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), rig.step(kPose, far).mode);
    std::vector<double> q = kPose;
    q[3] = 0.0;  // elbow roll outside its limit [-1.5446, -0.0349]
    ssm_decision d = rig.step(q, far);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_TRUE(d.faults & SSM_FAULT_JOINT);
    EXPECT_EQ(uint32_t(SSM_MODE_NORMAL), rig.step(kPose, far).mode);
    q = kPose;
    q[0] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(rig.step(q, far).faults & SSM_FAULT_JOINT);
    q = kPose;
    q[2] = -2.1;  // elbow yaw below its lower limit -2.0857
    EXPECT_TRUE(rig.step(q, far).faults & SSM_FAULT_JOINT);
    EXPECT_TRUE(rig.step(kPose, far, 4).faults & SSM_FAULT_JOINT);  // wrong joint count
    q = kPose;
    q[4] = 1.8238;  // exactly at the limit is allowed
    EXPECT_EQ(0u, rig.step(q, far).faults);
    q[4] = -1.8238;  // and at the lower one
    EXPECT_EQ(0u, rig.step(q, far).faults);
    // Without a chain: refused with a STOP decision.
    auto bare = std::make_unique<ssm_monitor>();
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 1; c.n_robot = 3; c.s_p_m = 0.05; c.s_p_red_m = 0.2;
    ASSERT_EQ(SSM_OK, ssm_monitor_init(bare.get(), &c, nullptr));
    ssm_human_input h;
    std::memset(&h, 0, sizeof h);
    h.struct_size = sizeof h;
    ssm_joint_input j;
    std::memset(&j, 0, sizeof j);
    j.struct_size = sizeof j;
    ssm_decision out;
    std::memset(&out, 0xFF, sizeof out);
    out.struct_size = sizeof out;
    EXPECT_EQ(SSM_ERR_NO_CHAIN, ssm_monitor_step_joints(bare.get(), &h, &j, 0, &out));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), out.mode);
    // A chain whose keypoint count differs from the configuration is refused.
    ssm_chain two = rig.arm.chain;
    two.n_keypoints = 2;
    ssm_config_error e;
    ssm_config_error_init(&e);
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_monitor_set_chain(bare.get(), &two, &e));
    EXPECT_EQ(uint32_t(SSM_FIELD_CHAIN_N_KEYPOINTS), e.field);
}

// Random trees and joint vectors: the kernel's FK equals the Eigen reference
// within 1e-12 m (translations up to 1 m, up to 16 joints).
RC_GTEST_PROP(FkProperty, KernelEqualsEigen, ()) {
    ssm_chain c;
    std::memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    auto unit = [] {
        double a[3];
        double n = 0;
        do {
            for (double& v : a) v = *rc::gen::inRange(-1000, 1001) / 1000.0;
            n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        } while (n < 0.1);
        return std::array<double, 3>{a[0] / n, a[1] / n, a[2] / n};
    };
    auto rotation = [&](double* r) {
        const auto ax = unit();
        const double ang = *rc::gen::inRange(-3141, 3142) / 1000.0;
        Eigen::Matrix3d m = Eigen::AngleAxisd(ang, Eigen::Vector3d(ax[0], ax[1], ax[2])).toRotationMatrix();
        for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) r[3 * i + j] = m(i, j);
    };
    rotation(c.base_rot);
    for (double& v : c.base_xyz_m) v = *rc::gen::inRange(-1000, 1001) / 1000.0;
    c.n_joints = uint32_t(*rc::gen::inRange(1, 17));
    std::vector<double> q(c.n_joints);
    for (uint32_t k = 0; k < c.n_joints; ++k) {
        ssm_joint& j = c.joints[k];
        j.parent = k == 0 || *rc::gen::inRange(0, 5) == 0 ? SSM_NO_INDEX : uint32_t(*rc::gen::inRange(0, int(k)));
        j.type = *rc::gen::inRange(0, 4) == 0 ? SSM_JOINT_PRISMATIC : SSM_JOINT_REVOLUTE;
        rotation(j.origin_rot);
        for (double& v : j.origin_xyz_m) v = *rc::gen::inRange(-1000, 1001) / 1000.0;
        const auto ax = unit();
        for (int i = 0; i < 3; ++i) j.axis[i] = ax[size_t(i)];
        const double lim = j.type == SSM_JOINT_REVOLUTE ? SSM_MAX_JOINT_ANGLE_RAD : 1.0;
        j.lower = -lim;
        j.upper = lim;
        q[k] = lim * (*rc::gen::inRange(-100000, 100001) / 100000.0);
    }
    c.n_keypoints = uint32_t(*rc::gen::inRange(1, 9));
    for (uint32_t k = 0; k < c.n_keypoints; ++k) {
        c.keypoints[k].joint = *rc::gen::inRange(0, 6) == 0 ? SSM_NO_INDEX : uint32_t(*rc::gen::inRange(0, int(c.n_joints)));
        for (double& v : c.keypoints[k].offset_m) v = *rc::gen::inRange(-300, 301) / 1000.0;
    }
    RC_ASSERT(ssm_chain_validate(&c, nullptr) == SSM_OK);
    std::vector<ssm_vec3> got(c.n_keypoints);
    RC_ASSERT(ssm_chain_forward(&c, q.data(), q.size(), got.data(), got.size()) == SSM_OK);
    const auto want = ssm::robots::forward_eigen(c, q);
    for (uint32_t k = 0; k < c.n_keypoints; ++k) {
        RC_ASSERT(std::fabs(got[k].x_m - want[k].x()) < 1e-12);
        RC_ASSERT(std::fabs(got[k].y_m - want[k].y()) < 1e-12);
        RC_ASSERT(std::fabs(got[k].z_m - want[k].z()) < 1e-12);
    }
}

// Rare validation branches and API misuse of the FK entry points.
// Verifies: REQ-KER-051, REQ-KER-052
TEST(Fk, ApiMisuseAndEveryValidationOperand) {
    const ssm_chain good = builtin_chain("nao_left_arm").chain;
    ssm_config_error e;
    ssm_config_error_init(&e);
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_chain_validate(nullptr, &e));
    ssm_config_error small = e;
    small.struct_size = 2;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_chain_validate(&good, &small));
    ssm_chain c = good;
    c.struct_size = 12;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_chain_validate(&c, &e));
    EXPECT_EQ(uint32_t(SSM_FIELD_CHAIN_STRUCT_SIZE), e.field);
    auto field_of = [&](void (*mut)(ssm_chain&)) {
        ssm_chain k = good;
        mut(k);
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&k, &e));
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&k, nullptr));
        return std::make_pair(e.field, e.reason);
    };
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_CHAIN_N_KEYPOINTS), uint32_t(SSM_REASON_ZERO_COUNT)), field_of([](ssm_chain& k) { k.n_keypoints = 0; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_CHAIN_N_KEYPOINTS), uint32_t(SSM_REASON_OVER_CAPACITY)), field_of([](ssm_chain& k) { k.n_keypoints = 65; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_CHAIN_BASE), uint32_t(SSM_REASON_TOO_LARGE)), field_of([](ssm_chain& k) { k.base_xyz_m[1] = 11.0; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_CHAIN_BASE), uint32_t(SSM_REASON_TOO_LARGE)), field_of([](ssm_chain& k) { k.base_xyz_m[2] = -11.0; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_CHAIN_BASE), uint32_t(SSM_REASON_NOT_ROTATION)), field_of([](ssm_chain& k) { k.base_rot[4] = NAN; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_JOINT_ORIGIN), uint32_t(SSM_REASON_TOO_LARGE)), field_of([](ssm_chain& k) { k.joints[1].origin_xyz_m[2] = NAN; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_JOINT_LIMITS), uint32_t(SSM_REASON_NOT_FINITE)), field_of([](ssm_chain& k) { k.joints[1].lower = NAN; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_JOINT_LIMITS), uint32_t(SSM_REASON_TOO_LARGE)), field_of([](ssm_chain& k) { k.joints[1].lower = -13.0; }));
    EXPECT_EQ(std::make_pair(uint32_t(SSM_FIELD_JOINT_LIMITS), uint32_t(SSM_REASON_TOO_LARGE)),
              field_of([](ssm_chain& k) { k.joints[1].type = SSM_JOINT_PRISMATIC; k.joints[1].lower = -0.5; k.joints[1].upper = 10.5; }));
    // ssm_chain_forward argument checks.
    double q[5] = {0, 0, 0, -0.5, 0};
    ssm_vec3 out[3];
    c = good;
    c.joints[0].parent = 4;
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_forward(&c, q, 5, out, 3));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_chain_forward(&good, nullptr, 5, out, 3));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_chain_forward(&good, q, 5, nullptr, 3));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_chain_forward(&good, q, 4, out, 3));
    EXPECT_EQ(SSM_ERR_BUFFER_TOO_SMALL, ssm_chain_forward(&good, q, 5, out, 2));
    // ssm_monitor_set_chain and ssm_monitor_step_joints argument checks.
    JointRig rig;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_set_chain(nullptr, &good, nullptr));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_set_chain(rig.mon.get(), nullptr, nullptr));
    c = good;
    c.joints[2].type = 9;
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_monitor_set_chain(rig.mon.get(), &c, nullptr));
    auto bare = std::make_unique<ssm_monitor>();
    std::memset(bare.get(), 0, sizeof(ssm_monitor));
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_set_chain(bare.get(), &good, nullptr));
    bare->struct_size = sizeof(ssm_monitor);
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_set_chain(bare.get(), &good, nullptr));
    ssm_human_input h;
    std::memset(&h, 0, sizeof h);
    h.struct_size = sizeof h;
    ssm_joint_input j;
    std::memset(&j, 0, sizeof j);
    j.struct_size = sizeof j;
    ssm_decision d;
    d.struct_size = sizeof d;
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_joints(nullptr, &h, &j, 0, &d));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_joints(rig.mon.get(), nullptr, &j, 0, &d));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_joints(rig.mon.get(), &h, nullptr, 0, &d));
    EXPECT_EQ(SSM_ERR_NULL_ARGUMENT, ssm_monitor_step_joints(rig.mon.get(), &h, &j, 0, nullptr));
    j.struct_size = 5;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_joints(rig.mon.get(), &h, &j, 0, &d));
    j.struct_size = sizeof j;
    h.struct_size = 9;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_joints(rig.mon.get(), &h, &j, 0, &d));
    h.struct_size = sizeof h;
    d.struct_size = 9;  // a wrong-sized output is refused and not written
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_joints(rig.mon.get(), &h, &j, 0, &d));
    EXPECT_EQ(9u, d.struct_size);
    d.struct_size = sizeof d;
    rig.mon->struct_size = 3;
    EXPECT_EQ(SSM_ERR_STRUCT_SIZE, ssm_monitor_step_joints(rig.mon.get(), &h, &j, 0, &d));
    rig.mon->struct_size = sizeof(ssm_monitor);
    EXPECT_EQ(SSM_ERR_NOT_INITIALIZED, ssm_monitor_step_joints(bare.get(), &h, &j, 0, &d));
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
}

// At these angles near the top of the reduced range |r| <= pi/4 the kernel's
// cos is the correctly rounded value (long double reference); a polynomial
// one term shorter (without 1/18!) is one ulp off at each of them.
// Verifies: REQ-KER-051
TEST(Fk, KernelCosIsCorrectlyRoundedAtTheTopOfTheRange) {
    for (const double x : {-0.7804171652380246, -0.7715763429951977, -0.7825124173716971, 0.7320539995352409}) {
        double s = 0, c = 0;
        ssm::detail::sin_cos(x, s, c);
        EXPECT_EQ(static_cast<double>(cosl(static_cast<long double>(x))), c) << x;
    }
}

// Points near pi/4 where the last Taylor term decides the rounding of sin
// (found by mutation testing: doubling or dropping 1/17! changed none of the
// tolerance tests); at each the kernel's sin is the correctly rounded value.
TEST(Fk, KernelSinIsCorrectlyRoundedWhereTheLastTermCounts) {
    // (The last four also change when the 1/17! term is dropped.)
    for (const double x : {0.7190641834234063, -0.7809325430388376, 0.7833703311329347, -0.7596927965510812,
                           0.7448507835521407, -0.7646583968171061, 0.7847651539308739, -0.7849231344589382,
                           0.7852436466528991, -0.7829634447214514}) {
        double s = 0, c = 0;
        ssm::detail::sin_cos(x, s, c);
        EXPECT_EQ(static_cast<double>(sinl(static_cast<long double>(x))), s) << x;
    }
}

// Limits that are allowed, exactly at the boundary (each one found unguarded
// by mutation testing).
// Verifies: REQ-KER-050
TEST(Fk, ChainValidationAcceptsItsExactLimits) {
    auto valid = [](const ssm_chain& c) {
        ssm_config_error e;
        ssm_config_error_init(&e);
        const ssm_status st = ssm_chain_validate(&c, &e);
        EXPECT_EQ(SSM_OK, st) << ssm_field_name(e.field) << " " << e.index << " " << ssm_reason_text(e.reason);
        return st == SSM_OK;
    };
    // SSM_MAX_JOINTS joints: the arm's five, then a chain of copies of the last.
    ssm_chain full = builtin_chain("nao_left_arm").chain;
    for (uint32_t k = full.n_joints; k < SSM_MAX_JOINTS; ++k) {
        full.joints[k] = full.joints[full.n_joints - 1];
        full.joints[k].parent = k - 1;
    }
    full.n_joints = SSM_MAX_JOINTS;
    EXPECT_TRUE(valid(full));
    // SSM_MAX_ROBOT_KEYPOINTS keypoints: the arm's, then copies of the last.
    ssm_chain many = builtin_chain("nao_left_arm").chain;
    for (uint32_t k = many.n_keypoints; k < SSM_MAX_ROBOT_KEYPOINTS; ++k) many.keypoints[k] = many.keypoints[0];
    many.n_keypoints = SSM_MAX_ROBOT_KEYPOINTS;
    EXPECT_TRUE(valid(many));
    // A joint axis is a unit vector within 1e-9 of |axis|^2 = 1: 0.9e-9 off
    // passes, 1.1e-9 off is refused (ssm.h SSM_REASON_NOT_UNIT, REQ-KER-050).
    ssm_chain near_unit = builtin_chain("nao_left_arm").chain;
    near_unit.joints[0].axis[0] = 0.0;
    near_unit.joints[0].axis[1] = std::sqrt(1.0 + 0.9e-9);
    near_unit.joints[0].axis[2] = 0.0;
    EXPECT_TRUE(valid(near_unit));
    near_unit.joints[0].axis[1] = std::sqrt(1.0 + 1.1e-9);
    ssm_config_error axis_err;
    ssm_config_error_init(&axis_err);
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&near_unit, &axis_err));
    EXPECT_EQ(uint32_t(SSM_FIELD_JOINT_AXIS), axis_err.field);
    EXPECT_EQ(uint32_t(SSM_REASON_NOT_UNIT), axis_err.reason);
    // A joint whose limits coincide (fixed in practice) is allowed.
    ssm_chain fixed = builtin_chain("nao_left_arm").chain;
    fixed.joints[1].lower = fixed.joints[1].upper;
    EXPECT_TRUE(valid(fixed));
    // Keypoint slots beyond n_keypoints are not part of the chain.
    ssm_chain slots = builtin_chain("nao_left_arm").chain;
    slots.keypoints[slots.n_keypoints].joint = 99;
    slots.keypoints[slots.n_keypoints].offset_m[0] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(valid(slots));
    // A vector field's error carries no value (ssm.h: 0 when not numeric).
    ssm_chain far = builtin_chain("nao_left_arm").chain;
    far.joints[2].origin_xyz_m[0] = 11.0;
    ssm_config_error e;
    ssm_config_error_init(&e);
    EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&far, &e));
    EXPECT_EQ(uint32_t(SSM_FIELD_JOINT_ORIGIN), e.field);
    EXPECT_EQ(0.0, e.value);
}

// The first element of every vector is checked like the others, the
// determinant against its own tolerance, and a limit error reports the value
// that is beyond the limit (killers of surviving mutants, tools/mutation).
// Verifies: REQ-KER-050
TEST(Fk, ChainValidationChecksEveryElementAndReportsTheOffendingValue) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto refuse = [](const ssm_chain& c, ssm_field field, ssm_reason reason) {
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&c, &e));
        EXPECT_EQ(uint32_t(field), e.field) << ssm_field_name(e.field);
        EXPECT_EQ(uint32_t(reason), e.reason) << ssm_reason_text(e.reason);
        return e;
    };
    // NaN in the first axis element: n2 is NaN too, which no tolerance test
    // catches; only the finiteness check does.
    ssm_chain axis = builtin_chain("nao_left_arm").chain;
    axis.joints[1].axis[0] = nan;
    EXPECT_EQ(1u, refuse(axis, SSM_FIELD_JOINT_AXIS, SSM_REASON_NOT_UNIT).index);
    // Orthonormal within 1e-9 (rows of squared length 1 + 9.8e-10) but a
    // determinant 1 + 1.47e-9: refused on the determinant alone.
    ssm_chain scaled = builtin_chain("nao_left_arm").chain;
    const double s = 1.0 + 4.9e-10;
    for (int k = 0; k < 9; ++k) scaled.base_rot[k] = k % 4 == 0 ? s : 0.0;
    refuse(scaled, SSM_FIELD_CHAIN_BASE, SSM_REASON_NOT_ROTATION);
    // lower exactly at the limit (allowed), upper beyond it: the error names upper.
    ssm_chain lim = builtin_chain("nao_left_arm").chain;
    lim.joints[0].type = SSM_JOINT_REVOLUTE;
    lim.joints[0].lower = -SSM_MAX_JOINT_ANGLE_RAD;
    lim.joints[0].upper = SSM_MAX_JOINT_ANGLE_RAD + 1.0;
    EXPECT_EQ(SSM_MAX_JOINT_ANGLE_RAD + 1.0, refuse(lim, SSM_FIELD_JOINT_LIMITS, SSM_REASON_TOO_LARGE).value);
    // Row 0 of a rotation is checked like the others: squared length 1 + 1.5e-9
    // is refused although the determinant (1 + 0.75e-9) is within its tolerance.
    ssm_chain row0 = builtin_chain("nao_left_arm").chain;
    for (int k = 0; k < 9; ++k) row0.base_rot[k] = k % 4 == 0 ? 1.0 : 0.0;
    row0.base_rot[0] = std::sqrt(1.0 + 1.5e-9);
    EXPECT_EQ(0.0, refuse(row0, SSM_FIELD_CHAIN_BASE, SSM_REASON_NOT_ROTATION).value);
    // "Within 1e-9" is inclusive: a rotation whose rows' dot product is exactly
    // the double 1e-9 (identity with r[1] = 1e-9: row 0 . row 1 = 1e-9 * 1, and
    // the determinant and squared lengths round to 1) is accepted; the next
    // double above is refused.
    ssm_chain edge = builtin_chain("nao_left_arm").chain;
    for (int k = 0; k < 9; ++k) edge.base_rot[k] = k % 4 == 0 ? 1.0 : 0.0;
    edge.base_rot[1] = 1e-9;
    {
        ssm_config_error e0;
        ssm_config_error_init(&e0);
        EXPECT_EQ(SSM_OK, ssm_chain_validate(&edge, &e0)) << ssm_field_name(e0.field);
    }
    edge.base_rot[1] = std::nextafter(1e-9, 1.0);
    refuse(edge, SSM_FIELD_CHAIN_BASE, SSM_REASON_NOT_ROTATION);
    // The base translation: each element up to SSM_MAX_OFFSET_M inclusive; beyond,
    // refused with no value (a vector field).
    ssm_chain base = builtin_chain("nao_left_arm").chain;
    base.base_xyz_m[0] = -SSM_MAX_OFFSET_M;
    base.base_xyz_m[1] = SSM_MAX_OFFSET_M;
    base.base_xyz_m[2] = SSM_MAX_OFFSET_M;
    {
        ssm_config_error e0;
        ssm_config_error_init(&e0);
        EXPECT_EQ(SSM_OK, ssm_chain_validate(&base, &e0)) << ssm_field_name(e0.field);
    }
    base.base_xyz_m[2] = std::nextafter(SSM_MAX_OFFSET_M, 11.0);
    EXPECT_EQ(0.0, refuse(base, SSM_FIELD_CHAIN_BASE, SSM_REASON_TOO_LARGE).value);
    // The joint type's enum ends before SSM_JOINT_TYPE_COUNT; a non-finite
    // limit is reported without a value.
    ssm_chain type = builtin_chain("nao_left_arm").chain;
    type.joints[2].type = SSM_JOINT_TYPE_COUNT;
    EXPECT_EQ(double(SSM_JOINT_TYPE_COUNT), refuse(type, SSM_FIELD_JOINT_TYPE, SSM_REASON_BAD_ENUM).value);
    ssm_chain lim_nan = builtin_chain("nao_left_arm").chain;
    lim_nan.joints[3].lower = nan;
    EXPECT_EQ(0.0, refuse(lim_nan, SSM_FIELD_JOINT_LIMITS, SSM_REASON_NOT_FINITE).value);
    // A successful validation leaves the error record cleared, value included.
    ssm_config_error e;
    ssm_config_error_init(&e);
    e.value = 5.0;
    e.field = SSM_FIELD_JOINT_AXIS;
    const ssm_chain ok = builtin_chain("nao_left_arm").chain;
    EXPECT_EQ(SSM_OK, ssm_chain_validate(&ok, &e));
    EXPECT_EQ(uint32_t(SSM_FIELD_NONE), e.field);
    EXPECT_EQ(uint32_t(SSM_REASON_NONE), e.reason);
    EXPECT_EQ(SSM_NO_INDEX, e.index);
    EXPECT_EQ(0.0, e.value);
}

// With a joint fault the step reports exactly that fault: the robot keypoints
// it did not compute are zero, not whatever was on the stack.
// Verifies: REQ-KER-052
TEST(Fk, JointFaultIsTheOnlyFault) {
    JointRig rig;
    std::vector<double> q = kPose;
    q[3] = 0.0;  // outside its limit
    ssm_test::fill_stack(0xFF);  // NaN bit patterns: a value the step forgot is NaN, not a lucky zero
    const ssm_decision d = rig.step(q, {3.0, 0.0, 0.0});
    EXPECT_EQ(uint32_t(SSM_FAULT_JOINT), d.faults);
    EXPECT_EQ(uint32_t(SSM_MODE_STOP), d.mode);
    EXPECT_EQ(0u, d.has_pair);  // a faulted step names no pair
}

// A limit beyond the kernel's range is reported with its own value, whichever
// of the two it is, when the other lies well inside (killer of a surviving
// mutant, tools/mutation seed 7: the existing case had the other exactly at the limit).
// Verifies: REQ-KER-050
TEST(Fk, ChainValidationReportsTheLimitThatIsTooLarge) {
    auto refused_value = [](double lower, double upper) {
        ssm_chain c = builtin_chain("nao_left_arm").chain;
        c.joints[1].lower = lower;
        c.joints[1].upper = upper;
        ssm_config_error e;
        ssm_config_error_init(&e);
        EXPECT_EQ(SSM_ERR_INVALID_CONFIG, ssm_chain_validate(&c, &e));
        EXPECT_EQ(uint32_t(SSM_FIELD_JOINT_LIMITS), e.field);
        EXPECT_EQ(uint32_t(SSM_REASON_TOO_LARGE), e.reason);
        EXPECT_EQ(1u, e.index);
        return e.value;
    };
    EXPECT_EQ(13.0, refused_value(0.0, 13.0));
    EXPECT_EQ(-13.0, refused_value(-13.0, 0.0));
}
