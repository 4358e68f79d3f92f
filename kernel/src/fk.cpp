// Forward kinematics of a joint tree inside the certified boundary: chain
// validation, the kernel's own sin/cos, keypoint positions, and the joint
// step. No heap, no libm, loops bounded by SSM_MAX_JOINTS and
// SSM_MAX_ROBOT_KEYPOINTS.
// Implements: REQ-KER-050, REQ-KER-051, REQ-KER-052
// SPDX-License-Identifier: Apache-2.0
#include "internal.hpp"

namespace ssm {
namespace detail {
namespace {

struct Frame {
    double r[9];  // row-major rotation
    double t[3];
};

// x = k * pi/2 + r with fdlibm's two-part pi/2 (pio2_1 has 33 significant
// bits, so k * pio2_1 is exact for the |k| <= 9 needed here).
constexpr double kPio2Hi = 1.57079632673412561417e+00;
constexpr double kPio2Lo = 6.07710050650619224932e-11;
constexpr double kTwoOverPi = 6.36619772367581382433e-01;

// Taylor polynomials on |r| <= pi/4 (+ a rounding ulp): the first omitted
// terms are below 2e-19 (sin, r^19/19!) and 1.5e-18 (cos, r^20/20!).
double sin_poly(double r) {
    const double z = r * r;
    double p = 1.0 / 355687428096000.0;  //  1/17!
    p = p * z - 1.0 / 1307674368000.0;   // -1/15!
    p = p * z + 1.0 / 6227020800.0;      //  1/13!
    p = p * z - 1.0 / 39916800.0;        // -1/11!
    p = p * z + 1.0 / 362880.0;          //  1/9!
    p = p * z - 1.0 / 5040.0;            // -1/7!
    p = p * z + 1.0 / 120.0;             //  1/5!
    p = p * z - 1.0 / 6.0;               // -1/3!
    return r + r * (z * p);
}
double cos_poly(double r) {
    const double z = r * r;
    double p = 1.0 / 6402373705728000.0;  //  1/18!
    p = p * z - 1.0 / 20922789888000.0;   // -1/16!
    p = p * z + 1.0 / 87178291200.0;      //  1/14!
    p = p * z - 1.0 / 479001600.0;        // -1/12!
    p = p * z + 1.0 / 3628800.0;          //  1/10!
    p = p * z - 1.0 / 40320.0;            // -1/8!
    p = p * z + 1.0 / 720.0;              //  1/6!
    p = p * z - 1.0 / 24.0;               // -1/4!
    p = p * z + 0.5;                      //  1/2!
    return 1.0 - z * p;
}

void compose(const Frame& a, const double r[9], const double t[3], Frame& out) {
    Frame o;
    for (size_t i = 0; i < 3u; ++i) {  // size_t: 3u * i indexes without widening
        for (size_t j = 0; j < 3u; ++j) {
            o.r[3u * i + j] =
                a.r[3u * i] * r[j] + a.r[3u * i + 1u] * r[3u + j] + a.r[3u * i + 2u] * r[6u + j];
        }
        o.t[i] = a.r[3u * i] * t[0] + a.r[3u * i + 1u] * t[1] + a.r[3u * i + 2u] * t[2] + a.t[i];
    }
    out = o;
}

// Rotation by q about the unit axis a (Rodrigues).
void axis_rotation(const double a[3], double q, double r[9]) {
    double s = 0.0, c = 1.0;
    sin_cos(q, s, c);
    const double v = 1.0 - c;
    r[0] = c + a[0] * a[0] * v;
    r[1] = a[0] * a[1] * v - a[2] * s;
    r[2] = a[0] * a[2] * v + a[1] * s;
    r[3] = a[1] * a[0] * v + a[2] * s;
    r[4] = c + a[1] * a[1] * v;
    r[5] = a[1] * a[2] * v - a[0] * s;
    r[6] = a[2] * a[0] * v - a[1] * s;
    r[7] = a[2] * a[1] * v + a[0] * s;
    r[8] = c + a[2] * a[2] * v;
}

bool finite_all(const double* v, uint32_t n) {
    for (uint32_t k = 0; k < n; ++k) {
        if (!is_finite(v[k])) {
            return false;
        }
    }
    return true;
}

// Orthonormal and right-handed within 1e-9.
bool is_rotation(const double r[9]) {
    if (!finite_all(r, 9u)) {
        return false;
    }
    for (size_t i = 0; i < 3u; ++i) {
        for (size_t j = 0; j < 3u; ++j) {
            const double d = r[3u * i] * r[3u * j] + r[3u * i + 1u] * r[3u * j + 1u] +
                             r[3u * i + 2u] * r[3u * j + 2u];
            const double want = i == j ? 1.0 : 0.0;
            if (abs_of(d - want) > 1e-9) {
                return false;
            }
        }
    }
    const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                       r[2] * (r[3] * r[7] - r[4] * r[6]);
    return abs_of(det - 1.0) <= 1e-9;
}

bool translation_ok(const double t[3]) {
    return finite_all(t, 3u) && abs_of(t[0]) <= SSM_MAX_OFFSET_M &&
           abs_of(t[1]) <= SSM_MAX_OFFSET_M && abs_of(t[2]) <= SSM_MAX_OFFSET_M;
}

inline void fail(ssm_config_error* err, ssm_field f, uint32_t index, ssm_reason reason,
                 double value) {
    write_error(err, f, index, reason, value);
}

// Forward kinematics of a validated chain into out[0..n_keypoints).
void forward(const ssm_chain& c, const double* q, ssm_vec3* out) {
    Frame frames[SSM_MAX_JOINTS];
    Frame base;
    for (uint32_t k = 0; k < 9u; ++k) {
        base.r[k] = c.base_rot[k];
    }
    base.t[0] = c.base_xyz_m[0];
    base.t[1] = c.base_xyz_m[1];
    base.t[2] = c.base_xyz_m[2];
    const double zero[3] = {0.0, 0.0, 0.0};
    const double ident[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    for (uint32_t k = 0; k < c.n_joints; ++k) {
        const ssm_joint& jt = c.joints[k];
        const Frame& parent = jt.parent == SSM_NO_INDEX ? base : frames[jt.parent];
        Frame at;
        compose(parent, jt.origin_rot, jt.origin_xyz_m, at);
        if (jt.type == SSM_JOINT_REVOLUTE) {
            double r[9];
            axis_rotation(jt.axis, q[k], r);
            compose(at, r, zero, frames[k]);
        } else {
            const double t[3] = {jt.axis[0] * q[k], jt.axis[1] * q[k], jt.axis[2] * q[k]};
            compose(at, ident, t, frames[k]);
        }
    }
    for (uint32_t k = 0; k < c.n_keypoints; ++k) {
        const ssm_chain_keypoint& kp = c.keypoints[k];
        const Frame& f = kp.joint == SSM_NO_INDEX ? base : frames[kp.joint];
        const double* o = kp.offset_m;
        out[k].x_m = f.r[0] * o[0] + f.r[1] * o[1] + f.r[2] * o[2] + f.t[0];
        out[k].y_m = f.r[3] * o[0] + f.r[4] * o[1] + f.r[5] * o[2] + f.t[1];
        out[k].z_m = f.r[6] * o[0] + f.r[7] * o[1] + f.r[8] * o[2] + f.t[2];
    }
}

}  // namespace

void sin_cos(double x, double& s, double& c) {
    // Nearest integer k to x * 2/pi (|x| <= 4 pi, so |k| <= 8).
    const double y = x * kTwoOverPi;
    const int64_t k = static_cast<int64_t>(y < 0.0 ? y - 0.5 : y + 0.5);
    const double kd = static_cast<double>(k);
    const double r = (x - kd * kPio2Hi) - kd * kPio2Lo;
    const double sr = sin_poly(r), cr = cos_poly(r);
    switch (static_cast<uint32_t>(k & 3)) {
        case 0u:
            s = sr;
            c = cr;
            break;
        case 1u:
            s = cr;
            c = -sr;
            break;
        case 2u:
            s = -sr;
            c = -cr;
            break;
        default:
            s = -cr;
            c = sr;
            break;
    }
}

namespace {

// The counts and the base transform (REQ-KER-051); false after recording the
// first failure in err.
bool shape_ok(const ssm_chain& c, ssm_config_error* err) {
    if (c.n_joints == 0u || c.n_joints > SSM_MAX_JOINTS) {
        fail(err, SSM_FIELD_CHAIN_N_JOINTS, SSM_NO_INDEX,
             c.n_joints == 0u ? SSM_REASON_ZERO_COUNT : SSM_REASON_OVER_CAPACITY,
             static_cast<double>(c.n_joints));
        return false;
    }
    if (c.n_keypoints == 0u || c.n_keypoints > SSM_MAX_ROBOT_KEYPOINTS) {
        fail(err, SSM_FIELD_CHAIN_N_KEYPOINTS, SSM_NO_INDEX,
             c.n_keypoints == 0u ? SSM_REASON_ZERO_COUNT : SSM_REASON_OVER_CAPACITY,
             static_cast<double>(c.n_keypoints));
        return false;
    }
    if (!is_rotation(c.base_rot)) {
        fail(err, SSM_FIELD_CHAIN_BASE, SSM_NO_INDEX, SSM_REASON_NOT_ROTATION, 0.0);
        return false;
    }
    if (!translation_ok(c.base_xyz_m)) {
        fail(err, SSM_FIELD_CHAIN_BASE, SSM_NO_INDEX, SSM_REASON_TOO_LARGE, 0.0);
        return false;
    }
    return true;
}

// Joint k's limits: finite, ordered, within the type's range.
bool limits_ok(const ssm_joint& j, uint32_t k, ssm_config_error* err) {
    const double lim =
        j.type == SSM_JOINT_REVOLUTE ? SSM_MAX_JOINT_ANGLE_RAD : SSM_MAX_JOINT_TRAVEL_M;
    if (!is_finite(j.lower) || !is_finite(j.upper)) {
        fail(err, SSM_FIELD_JOINT_LIMITS, k, SSM_REASON_NOT_FINITE, 0.0);
        return false;
    }
    if (j.lower > j.upper) {
        fail(err, SSM_FIELD_JOINT_LIMITS, k, SSM_REASON_BAD_LIMITS, j.lower);
        return false;
    }
    if (abs_of(j.lower) > lim || abs_of(j.upper) > lim) {
        fail(err, SSM_FIELD_JOINT_LIMITS, k, SSM_REASON_TOO_LARGE,
             abs_of(j.lower) > lim ? j.lower : j.upper);
        return false;
    }
    return true;
}

// Joint k: an earlier parent, a known type, a rigid origin, a unit axis, limits.
bool joint_ok(const ssm_joint& j, uint32_t k, ssm_config_error* err) {
    if (j.parent != SSM_NO_INDEX && j.parent >= k) {
        fail(err, SSM_FIELD_JOINT_PARENT, k, SSM_REASON_UNKNOWN_INDEX,
             static_cast<double>(j.parent));
        return false;
    }
    if (j.type >= SSM_JOINT_TYPE_COUNT) {
        fail(err, SSM_FIELD_JOINT_TYPE, k, SSM_REASON_BAD_ENUM, static_cast<double>(j.type));
        return false;
    }
    if (!is_rotation(j.origin_rot)) {
        fail(err, SSM_FIELD_JOINT_ORIGIN, k, SSM_REASON_NOT_ROTATION, 0.0);
        return false;
    }
    if (!translation_ok(j.origin_xyz_m)) {
        fail(err, SSM_FIELD_JOINT_ORIGIN, k, SSM_REASON_TOO_LARGE, 0.0);
        return false;
    }
    const double n2 = j.axis[0] * j.axis[0] + j.axis[1] * j.axis[1] + j.axis[2] * j.axis[2];
    if (!finite_all(j.axis, 3u) || abs_of(n2 - 1.0) > 1e-9) {
        fail(err, SSM_FIELD_JOINT_AXIS, k, SSM_REASON_NOT_UNIT, n2);
        return false;
    }
    return limits_ok(j, k, err);
}

// Keypoint k: a known joint (or the base), an offset in range.
bool keypoint_ok(const ssm_chain& c, uint32_t k, ssm_config_error* err) {
    const ssm_chain_keypoint& kp = c.keypoints[k];
    if (kp.joint != SSM_NO_INDEX && kp.joint >= c.n_joints) {
        fail(err, SSM_FIELD_CHAIN_KEYPOINT_JOINT, k, SSM_REASON_UNKNOWN_INDEX,
             static_cast<double>(kp.joint));
        return false;
    }
    if (!translation_ok(kp.offset_m)) {
        fail(err, SSM_FIELD_CHAIN_KEYPOINT_OFFSET, k, SSM_REASON_TOO_LARGE, 0.0);
        return false;
    }
    return true;
}

}  // namespace

ssm_status validate_chain(const ssm_chain* c, ssm_config_error* err) {
    if (c == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (!reset_error(err)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (c->struct_size != sizeof(ssm_chain)) {
        fail(err, SSM_FIELD_CHAIN_STRUCT_SIZE, SSM_NO_INDEX, SSM_REASON_MISMATCH,
             static_cast<double>(c->struct_size));
        return SSM_ERR_STRUCT_SIZE;
    }
    if (!shape_ok(*c, err)) {
        return SSM_ERR_INVALID_CONFIG;
    }
    for (uint32_t k = 0; k < c->n_joints; ++k) {
        if (!joint_ok(c->joints[k], k, err)) {
            return SSM_ERR_INVALID_CONFIG;
        }
    }
    for (uint32_t k = 0; k < c->n_keypoints; ++k) {
        if (!keypoint_ok(*c, k, err)) {
            return SSM_ERR_INVALID_CONFIG;
        }
    }
    return SSM_OK;
}

}  // namespace detail
}  // namespace ssm

using namespace ssm::detail;

extern "C" {

ssm_status ssm_chain_validate(const ssm_chain* chain, ssm_config_error* err) {
    return validate_chain(chain, err);
}

ssm_status ssm_chain_forward(const ssm_chain* chain, const double* q, size_t n_q, ssm_vec3* out,
                             size_t out_capacity) {
    const ssm_status st = validate_chain(chain, nullptr);
    if (st != SSM_OK) {
        return st;
    }
    if (q == nullptr || out == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (n_q != chain->n_joints || out_capacity < chain->n_keypoints) {
        return SSM_ERR_BUFFER_TOO_SMALL;
    }
    forward(*chain, q, out);
    return SSM_OK;
}

ssm_status ssm_monitor_set_chain(ssm_monitor* mon, const ssm_chain* chain, ssm_config_error* err) {
    if (mon == nullptr || chain == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (mon->struct_size != sizeof(ssm_monitor)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (mon->magic != kMonitorMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    const ssm_status st = validate_chain(chain, err);
    if (st != SSM_OK) {
        return st;
    }
    if (chain->n_keypoints != mon->cfg.n_robot) {
        fail(err, SSM_FIELD_CHAIN_N_KEYPOINTS, SSM_NO_INDEX, SSM_REASON_MISMATCH,
             static_cast<double>(chain->n_keypoints));
        return SSM_ERR_INVALID_CONFIG;
    }
    mon->chain = *chain;
    mon->has_chain = 1u;
    return ssm_monitor_reset(mon);
}

ssm_status ssm_monitor_step_joints(ssm_monitor* mon, const ssm_human_input* human,
                                   const ssm_joint_input* joints, int64_t now_ns,
                                   ssm_decision* out) {
    ssm::detail::write_stop(out);
    if (mon == nullptr || human == nullptr || joints == nullptr || out == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (mon->struct_size != sizeof(ssm_monitor) || human->struct_size != sizeof(ssm_human_input) ||
        joints->struct_size != sizeof(ssm_joint_input) ||
        out->struct_size != sizeof(ssm_decision)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (mon->magic != kMonitorMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    if (mon->has_chain != 1u) {
        return SSM_ERR_NO_CHAIN;
    }
    step_joints_impl(*mon, *human, *joints, now_ns, 0u, *out);
    return SSM_OK;
}

}  // extern "C"

namespace ssm {
namespace detail {

// Implements: REQ-KER-052
void step_joints_impl(ssm_monitor& m, const ssm_human_input& human, const ssm_joint_input& joints,
                      int64_t now_ns, uint32_t extra_faults, ssm_decision& out) {
    const ssm_chain& c = m.chain;
    uint32_t faults = extra_faults;
    if (joints.n_joints != c.n_joints) {
        faults |= SSM_FAULT_JOINT;
    }
    for (uint32_t k = 0; k < c.n_joints; ++k) {
        const double q = joints.q[k];
        // NaN fails both comparisons: `!(q >= lower)` catches it.
        if (!is_finite(q) || !(q >= c.joints[k].lower) || !(q <= c.joints[k].upper)) {
            faults |= SSM_FAULT_JOINT;
        }
    }
    ssm_robot_input r;
    r.struct_size = sizeof(ssm_robot_input);
    r.n_keypoints = c.n_keypoints;
    r.capture_ns = joints.capture_ns;
    r.has_velocity = 0u;  // no velocities: the worst case v_r (REQ-KER-073)
    r.reserved = 0u;
    for (uint32_t k = 0; k < SSM_MAX_ROBOT_KEYPOINTS; ++k) {
        r.kp[k] = ssm_vec3{0.0, 0.0, 0.0};
    }
    if (faults == 0u) {
        forward(c, joints.q, r.kp);  // REQ-KER-052: keypoints inside the boundary
    }
    step_impl(m, human, r, now_ns, faults, out);
}

}  // namespace detail
}  // namespace ssm
