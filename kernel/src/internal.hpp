// Internal helpers of the certified kernel. Not part of the public API; tests
// may include this header, adapters may not.
//
// Design rules of every kernel source: no heap, freestanding headers only,
// loops bounded by the compile-time capacities, no recursion, no exceptions,
// no RTTI (checked by tests/audit/ and the kernel's compile flags).
// Implements: REQ-KER-041, REQ-KER-042, REQ-KER-043
// SPDX-License-Identifier: Apache-2.0
#ifndef SSM_KERNEL_INTERNAL_HPP
#define SSM_KERNEL_INTERNAL_HPP

#include <cstddef>
#include <cstdint>

#include "ssm/ssm.h"

namespace ssm {
namespace detail {

constexpr uint32_t kMonitorMagic = 0x53534D31u;  // "SSM1"

// The instruction set the kernel is compiled for (REQ-KER-074): the
// compiler's baseline, or x86-64-v3 with SSM_KERNEL_ARCH; named from the
// compiler's own macros, so the name is what the code was built for. The
// distance passes use vectors of kLanes doubles: 4 (one AVX register) when
// AVX is available, 2 (one SSE2 register, or plain pairs) otherwise. The
// arithmetic is lane-wise IEEE binary64 without contraction, so every ISA
// gives the same bits.
#if defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__) && defined(__BMI2__)
#define SSM_KERNEL_ISA_NAME "x86-64-v3"
#elif defined(__x86_64__)
#define SSM_KERNEL_ISA_NAME "x86-64"
#elif defined(__aarch64__)
#define SSM_KERNEL_ISA_NAME "aarch64"
#else
#define SSM_KERNEL_ISA_NAME "generic"
#endif
#if defined(__AVX__)
constexpr uint32_t kLanes = 4u;
#define SSM_KERNEL_LANES_TEXT "4"
#else
constexpr uint32_t kLanes = 2u;
#define SSM_KERNEL_LANES_TEXT "2"
#endif

// Bit-level classification: immune to -ffinite-math-only (REQ-KER-020).
inline uint64_t bits_of(double v) {
    uint64_t b = 0;
    __builtin_memcpy(&b, &v, sizeof b);
    return b;
}
inline bool is_finite(double v) { return ((bits_of(v) >> 52) & 0x7FFu) != 0x7FFu; }
inline bool is_subnormal(double v) {
    const uint64_t b = bits_of(v);
    return ((b >> 52) & 0x7FFu) == 0u && (b & 0x000FFFFFFFFFFFFFull) != 0u;
}
inline double abs_of(double v) { return v < 0.0 ? -v : v; }
inline double max_of(double a, double b) { return b > a ? b : a; }

// The caller's error record (may be NULL): write one error, or check its size
// and clear it before a validation (false: wrong struct_size).
inline void write_error(ssm_config_error* err, ssm_field field, uint32_t index, ssm_reason reason,
                        double value) {
    if (err != nullptr) {
        err->field = static_cast<uint32_t>(field);
        err->index = index;
        err->reason = static_cast<uint32_t>(reason);
        err->value = value;
    }
}
inline bool reset_error(ssm_config_error* err) {
    if (err != nullptr && err->struct_size != sizeof(ssm_config_error)) {
        return false;
    }
    write_error(err, SSM_FIELD_NONE, SSM_NO_INDEX, SSM_REASON_NONE, 0.0);
    return true;
}

// Squared, margin-inflated threshold: fl(fl(t*t) + M).
// Implements: REQ-KER-032
inline double inflate_sq(double t) { return t * t + SSM_SQUARED_MARGIN_M2; }

// The linear thresholds, summed left to right in exactly this order (the
// floating-point proof in proofs/gappa/ models this order). REQ-KER-002.
inline double sep_g(const ssm_config& c, uint32_t i, uint32_t j, double extra) {
    return ((c.h_s_m[i] + c.s_p_m) + c.r_s_m[j]) + extra;
}
inline double sep_d(const ssm_config& c, uint32_t i, uint32_t j, double extra) {
    return (c.h_compen_m[i] + sep_g(c, i, j, extra)) + c.r_compen_m[j];
}
inline double sep_d_red(const ssm_config& c, uint32_t i, uint32_t j, double extra) {
    return (c.h_compen_m[i] + (((c.h_s_m[i] + c.s_p_red_m) + c.r_s_m[j]) + extra)) +
           c.r_compen_m[j];
}
// The threshold of a pair at a protective separation distance sp (a speed
// level's, REQ-KER-071), summed in the order of sep_d_red.
inline double sep_level(const ssm_config& c, uint32_t i, uint32_t j, double extra, double sp) {
    return (c.h_compen_m[i] + (((c.h_s_m[i] + sp) + c.r_s_m[j]) + extra)) + c.r_compen_m[j];
}
// Extra offset of a selectively modified pair (0 when none).
double pair_extra(const ssm_config& c, uint32_t i, uint32_t j);

// Validation of a configuration (REQ-KER-001); fills err when not NULL.
ssm_status validate(const ssm_config* cfg, ssm_config_error* err);

// Mode state machine (REQ-KER-011..013, REQ-KER-021..023). Pure function so
// that tests and the Promela model (spec/model/mode.pml) use the same rules.
struct ModeState {
    uint32_t mode;          // ssm_mode commanded
    uint32_t pending;       // 1 while waiting for the hold time
    uint32_t pending_mode;  // least released mode seen while pending
    int64_t pending_since_ns;
};
// raw: mode of this step's data with the thresholds; relaxed: with the
// thresholds plus the hysteresis margin (relaxed <= raw); fault: a fault holds.
ModeState mode_transition(ModeState s, uint32_t raw, uint32_t relaxed, bool fault, int64_t now_ns,
                          int64_t hold_ns);

// One monitoring step after the API checks (monitor.cpp); extra_faults are
// faults found by the caller (joint checks), always forcing STOP.
void step_impl(ssm_monitor& m, const ssm_human_input& h, const ssm_robot_input& r, int64_t now_ns,
               uint32_t extra_faults, ssm_decision& out);

// A joint step after the API checks (fk.cpp): the joint checks, forward
// kinematics, then step_impl; extra_faults as there (the channel's, REQ-CHN-007).
void step_joints_impl(ssm_monitor& m, const ssm_human_input& h, const ssm_joint_input& j,
                      int64_t now_ns, uint32_t extra_faults, ssm_decision& out);

// A STOP decision without a pair into out (ssm_decision_init) when out is a
// decision of this ABI; a step refused at the API writes it first (REQ-KER-010).
void write_stop(ssm_decision* out);

// sin and cos without libm (fk.cpp); absolute error below 1e-15 for
// |x| <= SSM_MAX_JOINT_ANGLE_RAD.
void sin_cos(double x, double& s, double& c);

// Validation of a kinematic tree (fk.cpp, REQ-KER-051).
ssm_status validate_chain(const ssm_chain* c, ssm_config_error* err);

// Seconds to nanoseconds, truncated towards zero; s must be in [0, 60].
inline int64_t seconds_to_ns(double s) { return static_cast<int64_t>(s * 1e9); }

}  // namespace detail
}  // namespace ssm

#endif
