// Version, capacities and diagnostic names. Read-only string tables only.
// SPDX-License-Identifier: Apache-2.0
#include "internal.hpp"

#define SSM_STR2(x) #x
#define SSM_STR(x) SSM_STR2(x)

extern "C" {

uint32_t ssm_abi_version(void) { return SSM_ABI_VERSION; }
const char* ssm_version_string(void) {
    return SSM_STR(SSM_VERSION_MAJOR) "." SSM_STR(SSM_VERSION_MINOR) "." SSM_STR(SSM_VERSION_PATCH);
}
// Implements: REQ-KER-074
const char* ssm_kernel_isa(void) { return SSM_KERNEL_ISA_NAME ", " SSM_KERNEL_LANES_TEXT " lanes"; }
uint32_t ssm_max_human_types(void) { return SSM_MAX_HUMAN_TYPES; }
uint32_t ssm_max_robot_keypoints(void) { return SSM_MAX_ROBOT_KEYPOINTS; }
uint32_t ssm_max_persons(void) { return SSM_MAX_PERSONS; }

const char* ssm_status_name(uint32_t status) {
    // clang-format off (a data table, laid out by hand)
    static const char* const names[SSM_STATUS_COUNT] = {"OK",
                                                        "NULL_ARGUMENT",
                                                        "STRUCT_SIZE",
                                                        "ABI_VERSION",
                                                        "INVALID_CONFIG",
                                                        "NOT_INITIALIZED",
                                                        "BUFFER_TOO_SMALL",
                                                        "NO_CHAIN",
                                                        "WRONG_KIND",
                                                        "BAD_INPUT"};
    // clang-format on
    return status < SSM_STATUS_COUNT ? names[status] : "?";
}

const char* ssm_mode_name(uint32_t mode) {
    static const char* const names[SSM_MODE_COUNT] = {"STOP", "REDUCED", "NORMAL"};
    return mode < SSM_MODE_COUNT ? names[mode] : "?";
}

const char* ssm_field_name(uint32_t field) {
    // clang-format off (a data table, laid out by hand)
    static const char* const names[SSM_FIELD_COUNT] = {"none",
                                                       "struct_size",
                                                       "abi_version",
                                                       "n_human",
                                                       "n_robot",
                                                       "h_s_m",
                                                       "h_compen_m",
                                                       "r_s_m",
                                                       "r_compen_m",
                                                       "s_p_m",
                                                       "s_p_red_m",
                                                       "hysteresis_m",
                                                       "hold_s",
                                                       "max_human_age_s",
                                                       "max_robot_age_s",
                                                       "min_confidence",
                                                       "restart",
                                                       "missing_policy",
                                                       "n_pair_offsets",
                                                       "pair_offsets.human",
                                                       "pair_offsets.robot",
                                                       "pair_offsets.extra_m",
                                                       "n_limbs",
                                                       "limbs.a",
                                                       "limbs.b",
                                                       "limbs.max_length_m",
                                                       "chain.struct_size",
                                                       "chain.n_joints",
                                                       "chain.n_keypoints",
                                                       "chain.base",
                                                       "joints.parent",
                                                       "joints.type",
                                                       "joints.origin",
                                                       "joints.axis",
                                                       "joints.limits",
                                                       "chain.keypoints.joint",
                                                       "chain.keypoints.offset_m",
                                                       "speed_policy",
                                                       "n_speed_levels",
                                                       "min_speed_fraction",
                                                       "speed_s_p_m",
                                                       "reach_speed_m_s",
                                                       "reach_gap_s",
                                                       "directed_speed",
                                                       "speed_v_r_m_s",
                                                       "speed_s_p_dir_m",
                                                       "channel.struct_size",
                                                       "channel.kind",
                                                       "channel.source_id",
                                                       "channel.dest_id",
                                                       "channel.n_items",
                                                       "channel.max_delay_ns",
                                                       "channel.timeout_ns",
                                                       "channel.hold_ns"};
    // clang-format on
    return field < SSM_FIELD_COUNT ? names[field] : "?";
}

const char* ssm_reason_text(uint32_t reason) {
    static const char* const names[SSM_REASON_COUNT] = {
        "no error",
        "must be finite",
        "must be >= 0",
        "must be > 0",
        "must not be subnormal",
        "above the documented maximum",
        "count above capacity",
        "count must be >= 1",
        "refers to an unknown index",
        "duplicate entry",
        "must be >= s_p_m",
        "limb must join two different types",
        "unknown enumeration value",
        "size or version mismatch",
        "must be an orthonormal right-handed rotation",
        "must be a unit vector",
        "lower limit above upper limit",
        "must not be below the previous level's",
        "must be 0 (under the paper speed policy, or with the reachability bound off)",
        "count must be >= 2",
        "below the documented minimum",
        "must not be above the entry for a faster speed toward the person"};
    return reason < SSM_REASON_COUNT ? names[reason] : "?";
}

const char* ssm_fault_name(uint32_t fault_bit) {
    switch (fault_bit) {
        case SSM_FAULT_NONFINITE:
            return "NONFINITE";
        case SSM_FAULT_RANGE:
            return "RANGE";
        case SSM_FAULT_STALE_HUMAN:
            return "STALE_HUMAN";
        case SSM_FAULT_STALE_ROBOT:
            return "STALE_ROBOT";
        case SSM_FAULT_TIME:
            return "TIME";
        case SSM_FAULT_INPUT:
            return "INPUT";
        case SSM_FAULT_JOINT:
            return "JOINT";
        case SSM_FAULT_CHANNEL:
            return "CHANNEL";
        default:
            return "?";
    }
}

const char* ssm_flag_name(uint32_t flag_bit) {
    switch (flag_bit) {
        case SSM_FLAG_MISSING_BOUNDED:
            return "MISSING_BOUNDED";
        case SSM_FLAG_MISSING_UNBOUNDED:
            return "MISSING_UNBOUNDED";
        case SSM_FLAG_HOLDING:
            return "HOLDING";
        case SSM_FLAG_LATCHED:
            return "LATCHED";
        case SSM_FLAG_MISSING_REACH:
            return "MISSING_REACH";
        case SSM_FLAG_PAIR_REACH:
            return "PAIR_REACH";
        default:
            return "?";
    }
}

// Implements: REQ-CHN-005
const char* ssm_chan_fault_name(uint32_t fault) {
    static const char* const names[SSM_CHAN_FAULT_COUNT] = {
        "OK",         "CORRUPT",  "WRONG_LENGTH", "WRONG_SOURCE", "WRONG_DESTINATION",
        "WRONG_KIND", "REPEATED", "REORDERED",    "LOST",         "STALE",
        "TIMEOUT"};
    return fault < SSM_CHAN_FAULT_COUNT ? names[fault] : "?";
}

const char* ssm_msg_kind_name(uint32_t kind) {
    static const char* const names[SSM_MSG_KIND_COUNT] = {"?", "HUMAN", "JOINTS", "DECISION"};
    return kind < SSM_MSG_KIND_COUNT ? names[kind] : "?";
}

// Implements: REQ-KER-060
size_t ssm_monitor_size(void) { return sizeof(ssm_monitor); }
size_t ssm_monitor_alignment(void) { return alignof(ssm_monitor); }

void ssm_human_input_init(ssm_human_input* human) {
    if (human != nullptr) {
        __builtin_memset(human, 0, sizeof *human);
        human->struct_size = static_cast<uint32_t>(sizeof *human);
    }
}
void ssm_robot_input_init(ssm_robot_input* robot) {
    if (robot != nullptr) {
        __builtin_memset(robot, 0, sizeof *robot);
        robot->struct_size = static_cast<uint32_t>(sizeof *robot);
    }
}
void ssm_joint_input_init(ssm_joint_input* joints) {
    if (joints != nullptr) {
        __builtin_memset(joints, 0, sizeof *joints);
        joints->struct_size = static_cast<uint32_t>(sizeof *joints);
    }
}
void ssm_chain_init(ssm_chain* chain) {
    if (chain != nullptr) {
        __builtin_memset(chain, 0, sizeof *chain);
        chain->struct_size = static_cast<uint32_t>(sizeof *chain);
    }
}
void ssm_decision_init(ssm_decision* out) {
    if (out != nullptr) {
        __builtin_memset(out, 0, sizeof *out);
        out->struct_size = static_cast<uint32_t>(sizeof *out);
        out->mode = static_cast<uint32_t>(SSM_MODE_STOP);
        out->raw_mode = static_cast<uint32_t>(SSM_MODE_STOP);
        out->pair.person = SSM_NO_INDEX;
        out->pair.human = SSM_NO_INDEX;
        out->pair.robot = SSM_NO_INDEX;
    }
}

}  // extern "C"
