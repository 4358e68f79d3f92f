// Configuration validation and separation matrices.
// SPDX-License-Identifier: Apache-2.0
#include "internal.hpp"

namespace ssm {
namespace detail {
namespace {

// The upper limit of each length, time and confidence field of the
// configuration (REQ-KER-001); -1 for a field without one. The one table:
// validation and ssm_field_max both read it.
double field_max(uint32_t field) {
    switch (field) {
        case SSM_FIELD_H_S:
        case SSM_FIELD_H_COMPEN:
        case SSM_FIELD_R_S:
        case SSM_FIELD_R_COMPEN:
        case SSM_FIELD_S_P:
        case SSM_FIELD_S_P_RED:
        case SSM_FIELD_PAIR_EXTRA:
        case SSM_FIELD_SPEED_S_P:
        case SSM_FIELD_SPEED_S_P_DIR:
            return SSM_MAX_OFFSET_M;
        case SSM_FIELD_HYSTERESIS:
            return SSM_MAX_HYSTERESIS_M;
        case SSM_FIELD_HOLD:
            return SSM_MAX_HOLD_S;
        case SSM_FIELD_MAX_HUMAN_AGE:
        case SSM_FIELD_MAX_ROBOT_AGE:
        case SSM_FIELD_REACH_GAP:
            return SSM_MAX_AGE_S;
        case SSM_FIELD_REACH_SPEED:
            return SSM_MAX_REACH_SPEED_M_S;
        case SSM_FIELD_MIN_CONFIDENCE:
        case SSM_FIELD_MIN_SPEED_FRACTION:
            return 1.0;
        case SSM_FIELD_SPEED_V_R:
            return SSM_MAX_ROBOT_SPEED_M_S;
        case SSM_FIELD_LIMB_LENGTH:
            return SSM_MAX_LIMB_M;
        case SSM_FIELD_CHANNEL_MAX_DELAY:
        case SSM_FIELD_CHANNEL_TIMEOUT:
            return SSM_CHANNEL_MAX_DELAY_S * 1e9;  // the channel's times are in ns
        case SSM_FIELD_CHANNEL_HOLD:
            return SSM_MAX_HOLD_S * 1e9;
        default:
            return -1.0;
    }
}

struct Check {
    ssm_config_error* err;
    bool failed;
    // Records the first failure only.
    void fail(ssm_field field, uint32_t index, ssm_reason reason, double value) {
        if (failed) {
            return;
        }
        failed = true;
        write_error(err, field, index, reason, value);
    }
    // A length in [0, max] (lo_open: in (0, max]), finite, not subnormal;
    // max is the field's limit (field_max).
    void length(ssm_field field, uint32_t index, double v, bool lo_open) {
        const double max = field_max(field);
        if (!is_finite(v)) {
            fail(field, index, SSM_REASON_NOT_FINITE, 0.0);
        } else if (v < 0.0) {
            fail(field, index, SSM_REASON_NEGATIVE, v);
        } else if (lo_open && !(v > 0.0)) {
            fail(field, index, SSM_REASON_NOT_POSITIVE, v);
        } else if (is_subnormal(v)) {
            fail(field, index, SSM_REASON_SUBNORMAL, v);
        } else if (v > max) {
            fail(field, index, SSM_REASON_TOO_LARGE, v);
        }
    }
};

// The sections of the configuration, each checked in the order of the
// error report (REQ-KER-001: the first failure is the one reported).
// n_human and n_robot within the capacities.
void check_counts(const ssm_config* cfg, Check& c) {
    if (cfg->n_human == 0u) {
        c.fail(SSM_FIELD_N_HUMAN, SSM_NO_INDEX, SSM_REASON_ZERO_COUNT, 0.0);
    } else if (cfg->n_human > SSM_MAX_HUMAN_TYPES) {
        c.fail(SSM_FIELD_N_HUMAN, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY,
               static_cast<double>(cfg->n_human));
    }
    if (cfg->n_robot == 0u) {
        c.fail(SSM_FIELD_N_ROBOT, SSM_NO_INDEX, SSM_REASON_ZERO_COUNT, 0.0);
    } else if (cfg->n_robot > SSM_MAX_ROBOT_KEYPOINTS) {
        c.fail(SSM_FIELD_N_ROBOT, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY,
               static_cast<double>(cfg->n_robot));
    }
}

// Offsets, thresholds, times and the confidence within their ranges (REQ-KER-030).
void check_lengths(const ssm_config* cfg, Check& c) {
    for (uint32_t i = 0; i < cfg->n_human; ++i) {
        c.length(SSM_FIELD_H_S, i, cfg->h_s_m[i], false);
        c.length(SSM_FIELD_H_COMPEN, i, cfg->h_compen_m[i], false);
    }
    for (uint32_t j = 0; j < cfg->n_robot; ++j) {
        c.length(SSM_FIELD_R_S, j, cfg->r_s_m[j], false);
        c.length(SSM_FIELD_R_COMPEN, j, cfg->r_compen_m[j], false);
    }
    c.length(SSM_FIELD_S_P, SSM_NO_INDEX, cfg->s_p_m, false);
    c.length(SSM_FIELD_S_P_RED, SSM_NO_INDEX, cfg->s_p_red_m, false);
    if (!c.failed && cfg->s_p_red_m < cfg->s_p_m) {
        c.fail(SSM_FIELD_S_P_RED, SSM_NO_INDEX, SSM_REASON_BELOW_S_P, cfg->s_p_red_m);
    }
    c.length(SSM_FIELD_HYSTERESIS, SSM_NO_INDEX, cfg->hysteresis_m, false);
    c.length(SSM_FIELD_HOLD, SSM_NO_INDEX, cfg->hold_s, false);
    c.length(SSM_FIELD_MAX_HUMAN_AGE, SSM_NO_INDEX, cfg->max_human_age_s, true);
    c.length(SSM_FIELD_MAX_ROBOT_AGE, SSM_NO_INDEX, cfg->max_robot_age_s, true);
    c.length(SSM_FIELD_MIN_CONFIDENCE, SSM_NO_INDEX, cfg->min_confidence, false);
}

// Restart and missing-keypoint policies.
void check_enums(const ssm_config* cfg, Check& c) {
    if (cfg->restart >= SSM_RESTART_COUNT) {
        c.fail(SSM_FIELD_RESTART, SSM_NO_INDEX, SSM_REASON_BAD_ENUM,
               static_cast<double>(cfg->restart));
    }
    if (cfg->missing_policy >= SSM_MISSING_COUNT) {
        c.fail(SSM_FIELD_MISSING_POLICY, SSM_NO_INDEX, SSM_REASON_BAD_ENUM,
               static_cast<double>(cfg->missing_policy));
    }
}

// Selectively modified pairs: known indices, a range, no pair twice.
void check_pairs(const ssm_config* cfg, Check& c) {
    if (cfg->n_pair_offsets > SSM_MAX_PAIR_OFFSETS) {
        c.fail(SSM_FIELD_N_PAIR_OFFSETS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY,
               static_cast<double>(cfg->n_pair_offsets));
    } else {
        for (uint32_t k = 0; k < cfg->n_pair_offsets; ++k) {
            const ssm_pair_offset& p = cfg->pair_offsets[k];
            if (p.human >= cfg->n_human) {
                c.fail(SSM_FIELD_PAIR_HUMAN, k, SSM_REASON_UNKNOWN_INDEX,
                       static_cast<double>(p.human));
            } else if (p.robot >= cfg->n_robot) {
                c.fail(SSM_FIELD_PAIR_ROBOT, k, SSM_REASON_UNKNOWN_INDEX,
                       static_cast<double>(p.robot));
            }
            c.length(SSM_FIELD_PAIR_EXTRA, k, p.extra_m, false);
            for (uint32_t q = 0; q < k; ++q) {
                if (cfg->pair_offsets[q].human == p.human &&
                    cfg->pair_offsets[q].robot == p.robot) {
                    c.fail(SSM_FIELD_PAIR_HUMAN, k, SSM_REASON_DUPLICATE,
                           static_cast<double>(p.human));
                }
            }
        }
    }
}

// Skeleton limbs: known, distinct types, a length, no limb twice.
void check_limbs(const ssm_config* cfg, Check& c) {
    if (cfg->n_limbs > SSM_MAX_LIMBS) {
        c.fail(SSM_FIELD_N_LIMBS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY,
               static_cast<double>(cfg->n_limbs));
    } else {
        for (uint32_t k = 0; k < cfg->n_limbs; ++k) {
            const ssm_limb& l = cfg->limbs[k];
            if (l.a >= cfg->n_human) {
                c.fail(SSM_FIELD_LIMB_A, k, SSM_REASON_UNKNOWN_INDEX, static_cast<double>(l.a));
            } else if (l.b >= cfg->n_human) {
                c.fail(SSM_FIELD_LIMB_B, k, SSM_REASON_UNKNOWN_INDEX, static_cast<double>(l.b));
            } else if (l.a == l.b) {
                c.fail(SSM_FIELD_LIMB_B, k, SSM_REASON_SELF_LIMB, static_cast<double>(l.b));
            }
            c.length(SSM_FIELD_LIMB_LENGTH, k, l.max_length_m, true);
            for (uint32_t q = 0; q < k; ++q) {
                const ssm_limb& o = cfg->limbs[q];
                const bool same = (o.a == l.a && o.b == l.b) || (o.a == l.b && o.b == l.a);
                if (same) {
                    c.fail(SSM_FIELD_LIMB_A, k, SSM_REASON_DUPLICATE, static_cast<double>(l.a));
                }
            }
        }
    }
}

// The speed policy (REQ-KER-070): the paper's leaves the level fields 0; the
// iso15066 one needs 2..SSM_MAX_SPEED_LEVELS levels whose S_p lie in
// [0, SSM_MAX_OFFSET_M] (the range the comparison proof covers) and never
// decrease, and a minimum useful fraction in [0, 1].
void check_speed(const ssm_config* cfg, Check& c) {
    if (cfg->speed_policy >= SSM_SPEED_POLICY_COUNT) {
        c.fail(SSM_FIELD_SPEED_POLICY, SSM_NO_INDEX, SSM_REASON_BAD_ENUM,
               static_cast<double>(cfg->speed_policy));
        return;
    }
    if (cfg->speed_policy == SSM_SPEED_PAPER) {
        if (cfg->n_speed_levels != 0u) {
            c.fail(SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_NOT_ZERO,
                   static_cast<double>(cfg->n_speed_levels));
        } else if (!(bits_of(cfg->min_speed_fraction) == 0u)) {
            c.fail(SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, SSM_REASON_NOT_ZERO,
                   cfg->min_speed_fraction);
        }
        return;
    }
    if (cfg->n_speed_levels < 2u) {
        c.fail(SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_TOO_FEW,
               static_cast<double>(cfg->n_speed_levels));
        return;
    }
    if (cfg->n_speed_levels > SSM_MAX_SPEED_LEVELS) {
        c.fail(SSM_FIELD_N_SPEED_LEVELS, SSM_NO_INDEX, SSM_REASON_OVER_CAPACITY,
               static_cast<double>(cfg->n_speed_levels));
        return;
    }
    c.length(SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, cfg->min_speed_fraction, false);
    for (uint32_t k = 0; k < cfg->n_speed_levels; ++k) {
        c.length(SSM_FIELD_SPEED_S_P, k, cfg->speed_s_p_m[k], false);
        if (!c.failed && k > 0u && cfg->speed_s_p_m[k] < cfg->speed_s_p_m[k - 1u]) {
            c.fail(SSM_FIELD_SPEED_S_P, k, SSM_REASON_DECREASING, cfg->speed_s_p_m[k]);
        }
    }
}

// The reachability bound (REQ-KER-072): off (speed and gap 0), or a speed in
// (0, SSM_MAX_REACH_SPEED_M_S] and a gap in (0, SSM_MAX_AGE_S].
void check_reach(const ssm_config* cfg, Check& c) {
    c.length(SSM_FIELD_REACH_SPEED, SSM_NO_INDEX, cfg->reach_speed_m_s, false);
    if (c.failed) {
        return;
    }
    if (!(cfg->reach_speed_m_s > 0.0)) {  // 0 or -0: off
        if (bits_of(cfg->reach_gap_s) != 0u) {
            c.fail(SSM_FIELD_REACH_GAP, SSM_NO_INDEX, SSM_REASON_NOT_ZERO, cfg->reach_gap_s);
        }
        return;
    }
    c.length(SSM_FIELD_REACH_GAP, SSM_NO_INDEX, cfg->reach_gap_s, true);
}

// Directed speed off: every directed field must be 0 (REQ-KER-073).
void check_directed_off(const ssm_config* cfg, Check& c) {
    if (bits_of(cfg->speed_v_r_m_s) != 0u) {
        c.fail(SSM_FIELD_SPEED_V_R, SSM_NO_INDEX, SSM_REASON_NOT_ZERO, cfg->speed_v_r_m_s);
    }
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
        for (uint32_t k = 0; k < SSM_MAX_SPEED_LEVELS; ++k) {
            if (bits_of(cfg->speed_s_p_dir_m[q][k]) != 0u) {
                c.fail(SSM_FIELD_SPEED_S_P_DIR, q * SSM_MAX_SPEED_LEVELS + k, SSM_REASON_NOT_ZERO,
                       cfg->speed_s_p_dir_m[q][k]);
            }
        }
    }
}

// The robot's speed toward the person (REQ-KER-073): only with iso15066; v_r
// in [SSM_MIN_ROBOT_SPEED_M_S, SSM_MAX_ROBOT_SPEED_M_S] (the range of
// proofs/coq/Directed.v); each column's entries in [0, SSM_MAX_OFFSET_M],
// never decreasing with the level, and at most the entry of the next faster
// column (column 8 is the undirected table).
void check_directed(const ssm_config* cfg, Check& c) {
    if (cfg->directed_speed > 1u) {
        c.fail(SSM_FIELD_DIRECTED_SPEED, SSM_NO_INDEX, SSM_REASON_BAD_ENUM,
               static_cast<double>(cfg->directed_speed));
        return;
    }
    if (cfg->directed_speed == 0u) {
        check_directed_off(cfg, c);
        return;
    }
    if (cfg->speed_policy != SSM_SPEED_ISO15066) {
        c.fail(SSM_FIELD_DIRECTED_SPEED, SSM_NO_INDEX, SSM_REASON_NOT_ZERO, 1.0);
        return;
    }
    c.length(SSM_FIELD_SPEED_V_R, SSM_NO_INDEX, cfg->speed_v_r_m_s, true);
    if (!c.failed && cfg->speed_v_r_m_s < SSM_MIN_ROBOT_SPEED_M_S) {
        c.fail(SSM_FIELD_SPEED_V_R, SSM_NO_INDEX, SSM_REASON_TOO_SMALL, cfg->speed_v_r_m_s);
    }
    // Runs only after check_speed passed: 2 <= n_speed_levels <= SSM_MAX_SPEED_LEVELS.
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
        for (uint32_t k = 0; k < cfg->n_speed_levels; ++k) {
            const uint32_t idx = q * SSM_MAX_SPEED_LEVELS + k;
            const double v = cfg->speed_s_p_dir_m[q][k];
            const double faster = q + 1u < SSM_SPEED_DIRECTIONS ? cfg->speed_s_p_dir_m[q + 1u][k]
                                                                : cfg->speed_s_p_m[k];
            c.length(SSM_FIELD_SPEED_S_P_DIR, idx, v, false);
            if (!c.failed && k > 0u && v < cfg->speed_s_p_dir_m[q][k - 1u]) {
                c.fail(SSM_FIELD_SPEED_S_P_DIR, idx, SSM_REASON_DECREASING, v);
            }
            if (!c.failed && v > faster) {
                c.fail(SSM_FIELD_SPEED_S_P_DIR, idx, SSM_REASON_ABOVE_FASTER, v);
            }
        }
    }
}

}  // namespace

// Implements: REQ-KER-001, REQ-KER-030, REQ-KER-033, REQ-KER-070, REQ-KER-072, REQ-KER-073
ssm_status validate(const ssm_config* cfg, ssm_config_error* err) {
    if (cfg == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (!reset_error(err)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    Check c{err, false};
    if (cfg->struct_size != sizeof(ssm_config)) {
        c.fail(SSM_FIELD_STRUCT_SIZE, SSM_NO_INDEX, SSM_REASON_MISMATCH,
               static_cast<double>(cfg->struct_size));
        return SSM_ERR_STRUCT_SIZE;
    }
    if (cfg->abi_version != SSM_ABI_VERSION) {
        c.fail(SSM_FIELD_ABI_VERSION, SSM_NO_INDEX, SSM_REASON_MISMATCH,
               static_cast<double>(cfg->abi_version));
        return SSM_ERR_ABI_VERSION;
    }
    check_counts(cfg, c);
    if (c.failed) {
        return SSM_ERR_INVALID_CONFIG;
    }
    check_lengths(cfg, c);
    check_enums(cfg, c);
    check_pairs(cfg, c);
    check_limbs(cfg, c);
    check_speed(cfg, c);
    check_reach(cfg, c);
    if (!c.failed) {
        check_directed(cfg, c);
    }
    return c.failed ? SSM_ERR_INVALID_CONFIG : SSM_OK;
}

double pair_extra(const ssm_config& c, uint32_t i, uint32_t j) {
    for (uint32_t k = 0; k < c.n_pair_offsets; ++k) {
        if (c.pair_offsets[k].human == i && c.pair_offsets[k].robot == j) {
            return c.pair_offsets[k].extra_m;
        }
    }
    return 0.0;
}

}  // namespace detail
}  // namespace ssm

extern "C" {

void ssm_config_init(ssm_config* cfg) {
    if (cfg == nullptr) {
        return;
    }
    __builtin_memset(cfg, 0, sizeof(ssm_config));  // no temporary: the struct is large
    cfg->struct_size = sizeof(ssm_config);
    cfg->abi_version = SSM_ABI_VERSION;
    cfg->max_human_age_s = 0.2;
    cfg->max_robot_age_s = 0.2;
    cfg->min_confidence = 0.1;
    cfg->restart = SSM_RESTART_MANUAL;
    cfg->missing_policy = SSM_MISSING_SKELETON;
}

void ssm_config_error_init(ssm_config_error* err) {
    if (err == nullptr) {
        return;
    }
    *err = ssm_config_error{};
    err->struct_size = sizeof(ssm_config_error);
    err->index = SSM_NO_INDEX;
}

ssm_status ssm_config_validate(const ssm_config* cfg, ssm_config_error* err) {
    return ssm::detail::validate(cfg, err);
}

// Implements: REQ-KER-060
double ssm_field_max(uint32_t field) { return ssm::detail::field_max(field); }

// Implements: REQ-KER-002
ssm_status ssm_separation_matrices(const ssm_config* cfg, double* s_g, double* s_d, double* s_d_red,
                                   size_t capacity, ssm_config_error* err) {
    const ssm_status st = ssm::detail::validate(cfg, err);
    if (st != SSM_OK) {
        return st;
    }
    const size_t need = static_cast<size_t>(cfg->n_human) * cfg->n_robot;
    if ((s_g != nullptr || s_d != nullptr || s_d_red != nullptr) && capacity < need) {
        return SSM_ERR_BUFFER_TOO_SMALL;
    }
    for (uint32_t i = 0; i < cfg->n_human; ++i) {
        for (uint32_t j = 0; j < cfg->n_robot; ++j) {
            const size_t k = static_cast<size_t>(i) * cfg->n_robot + j;
            const double extra = ssm::detail::pair_extra(*cfg, i, j);
            if (s_g != nullptr) {
                s_g[k] = ssm::detail::sep_g(*cfg, i, j, extra);
            }
            if (s_d != nullptr) {
                s_d[k] = ssm::detail::sep_d(*cfg, i, j, extra);
            }
            if (s_d_red != nullptr) {
                s_d_red[k] = ssm::detail::sep_d_red(*cfg, i, j, extra);
            }
        }
    }
    return SSM_OK;
}

}  // extern "C"
