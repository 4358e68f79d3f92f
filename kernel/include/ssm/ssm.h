/*
 * ssm.h - the C API of the ssm-kernel certified boundary.
 *
 * Speed and separation monitoring (ISO/TS 15066) between robot keypoints and
 * human keypoints, after Svarny, Straka and Hoffmann, "Toward safe separation
 * distance monitoring from RGB-D sensors in human-robot interaction".
 *
 *   S_g[i][j]     = h_s[i] + S_p + r_s[j] + pair_extra[i][j]
 *   S_d[i][j]     = h_compen[i] + S_g[i][j] + r_compen[j]
 *   S_d_red[i][j] = h_compen[i] + h_s[i] + S_p_red + r_s[j] + r_compen[j] + pair_extra[i][j]
 *
 * This header is valid C99 and C++. All structs are caller-owned, fixed-size
 * and pointer-free: they may be copied with memcpy and need no free call. The
 * first field of every struct is its size (`struct_size`), checked at every
 * entry. Units are in the field names: _m metres, _s seconds, _ns nanoseconds
 * of a monotonic clock. Requirement and invariant IDs refer to spec/.
 *
 * Threading: the kernel has no globals and no mutable statics; distinct
 * monitor structs may be used from distinct threads.
 *
 * Implements: REQ-KER-044, REQ-KER-010
 *
 * SPDX-License-Identifier: Apache-2.0
 */
#ifndef SSM_SSM_H
#define SSM_SSM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__) || defined(__clang__)
#define SSM_NODISCARD __attribute__((warn_unused_result))
/* The shared library is built with hidden visibility: only SSM_API names
 * (all ssm_*) are exported, through a version script too (REQ-KER-061). */
#define SSM_API __attribute__((visibility("default")))
#else
#define SSM_NODISCARD
#define SSM_API
#endif

/* ---------------------------------------------------------------- version */
#define SSM_VERSION_MAJOR 0
#define SSM_VERSION_MINOR 1
#define SSM_VERSION_PATCH 0
/* Incremented whenever a public struct changes layout or meaning. */
#define SSM_ABI_VERSION 6u

/* ------------------------------------------------------------- capacities */
#define SSM_MAX_HUMAN_TYPES 32u      /* human keypoint types (COCO-18, BODY_25, custom) */
#define SSM_MAX_ROBOT_KEYPOINTS 64u  /* robot keypoints */
#define SSM_MAX_PERSONS 8u           /* persons per step */
#define SSM_MAX_PAIR_OFFSETS 64u     /* selectively modified (human, robot) pairs */
#define SSM_MAX_LIMBS 64u            /* skeleton limbs for the missing-keypoint bound */
#define SSM_MAX_JOINTS 16u           /* joints of a robot kinematic tree (REQ-KER-050) */
#define SSM_MAX_SPEED_LEVELS 65u     /* speed levels of the iso15066 policy (REQ-KER-070) */
#define SSM_SPEED_DIRECTIONS 8u      /* directed columns q = 0..7, phi = q/8 (REQ-KER-073) */

/* ------------------------------------------------ documented input ranges */
/* REQ-KER-030: every offset, S_p and S_p_red lies in [0, SSM_MAX_OFFSET_M] and
 * is not subnormal; limb lengths lie in (0, SSM_MAX_LIMB_M]. */
#define SSM_MAX_OFFSET_M 10.0
#define SSM_MAX_LIMB_M 3.0
/* REQ-KER-031: every used coordinate satisfies |c| <= SSM_MAX_COORD_M. */
#define SSM_MAX_COORD_M 100.0
/* Upper bound on any threshold the kernel compares against: 6 offset terms of
 * at most 10 m plus a skeleton path of at most 31 limbs of 3 m. */
#define SSM_MAX_THRESHOLD_M 160.0
/* REQ-KER-032: the squared-distance comparison uses thresholds inflated by this
 * absolute margin (m^2), 2^-30. It exceeds the worst rounding error of the
 * squared distance plus that of the squared threshold for inputs in the ranges
 * above (proofs/gappa/). Physically it moves a threshold outwards by at most
 * sqrt(2^-30) m = 30.5 um (at threshold 0) and by 2^-30/(2T) m above T. */
#define SSM_SQUARED_MARGIN_M2 9.313225746154785e-10
/* REQ-KER-051: revolute joint limits within +-SSM_MAX_JOINT_ANGLE_RAD, prismatic
 * within +-SSM_MAX_JOINT_TRAVEL_M, fixed translations within SSM_MAX_OFFSET_M. */
#define SSM_MAX_JOINT_ANGLE_RAD 12.566370614359172
#define SSM_MAX_JOINT_TRAVEL_M 10.0
#define SSM_MAX_AGE_S 10.0
#define SSM_MAX_HOLD_S 60.0
#define SSM_MAX_HYSTERESIS_M 1.0
/* REQ-KER-072: the reachability bound's human speed, at most this (m/s); with
 * a gap of at most SSM_MAX_AGE_S its widening stays within 30 m. */
#define SSM_MAX_REACH_SPEED_M_S 3.0
/* REQ-KER-073: the directed speed table's robot speed v_r lies in
 * [SSM_MIN_ROBOT_SPEED_M_S, SSM_MAX_ROBOT_SPEED_M_S] (2^-10 .. 10 m/s); each
 * component of a robot keypoint velocity within +-SSM_MAX_VELOCITY_M_S. */
#define SSM_MIN_ROBOT_SPEED_M_S 0.0009765625
#define SSM_MAX_ROBOT_SPEED_M_S 10.0
#define SSM_MAX_VELOCITY_M_S 100.0
#define SSM_REDUCED_SPEED_FRACTION 0.5

#define SSM_NO_INDEX 0xFFFFFFFFu

/* ----------------------------------------------------------------- status */
typedef enum ssm_status {
    SSM_OK = 0,
    SSM_ERR_NULL_ARGUMENT = 1,   /* a required pointer is NULL */
    SSM_ERR_STRUCT_SIZE = 2,     /* a struct_size field differs from sizeof */
    SSM_ERR_ABI_VERSION = 3,     /* config abi_version differs from SSM_ABI_VERSION */
    SSM_ERR_INVALID_CONFIG = 4,  /* configuration refused; see ssm_config_error */
    SSM_ERR_NOT_INITIALIZED = 5, /* monitor was never (successfully) initialized */
    SSM_ERR_BUFFER_TOO_SMALL = 6,
    SSM_ERR_NO_CHAIN = 7,        /* a joint step on a monitor without a kinematic chain */
    SSM_ERR_WRONG_KIND = 8,      /* a channel endpoint used for another message kind (REQ-CHN-004) */
    SSM_ERR_BAD_INPUT = 9,       /* a payload that no message can carry (REQ-CHN-003) */
    SSM_STATUS_COUNT = 10
} ssm_status;

/* Modes. Zero means safe: a zeroed decision reads STOP (REQ-KER-010). */
typedef enum ssm_mode {
    SSM_MODE_STOP = 0,
    SSM_MODE_REDUCED = 1,
    SSM_MODE_NORMAL = 2,
    SSM_MODE_COUNT = 3
} ssm_mode;

/* Restart policy after a fault (REQ-KER-022). */
typedef enum ssm_restart {
    SSM_RESTART_MANUAL = 0,    /* faults latch STOP until ssm_monitor_reset */
    SSM_RESTART_AUTOMATIC = 1, /* a fault holds STOP only while it is present */
    SSM_RESTART_COUNT = 2
} ssm_restart;

/* Policy for missing or low-confidence human keypoints (REQ-KER-024). */
typedef enum ssm_missing_policy {
    SSM_MISSING_SKELETON = 0, /* bound through the skeleton limbs (default) */
    SSM_MISSING_STOP = 1,     /* any missing keypoint of a detected person gives STOP */
    SSM_MISSING_COUNT = 2
} ssm_missing_policy;

/* Speed policy (REQ-KER-070). */
typedef enum ssm_speed_policy {
    SSM_SPEED_PAPER = 0,    /* STOP, SSM_REDUCED_SPEED_FRACTION or 1 from S_p and S_p_red (default) */
    SSM_SPEED_ISO15066 = 1, /* the largest of n_speed_levels fractions k/(n-1) whose S_p every pair clears */
    SSM_SPEED_POLICY_COUNT = 2
} ssm_speed_policy;

/* Fault flags (bit mask). All of these force STOP (REQ-KER-020). */
#define SSM_FAULT_NONFINITE 0x0001u   /* NaN or infinity in the input */
#define SSM_FAULT_RANGE 0x0002u       /* coordinate outside +-SSM_MAX_COORD_M, or a robot velocity too fast (REQ-KER-073) */
#define SSM_FAULT_STALE_HUMAN 0x0004u /* human data older than max_human_age_s */
#define SSM_FAULT_STALE_ROBOT 0x0008u /* robot data older than max_robot_age_s */
#define SSM_FAULT_TIME 0x0010u        /* time backwards, out of order, or from the future */
#define SSM_FAULT_INPUT 0x0020u       /* bad count, confidence outside [0,1], bad valid flag */
#define SSM_FAULT_JOINT 0x0040u       /* joint value non-finite, outside its limits, or wrong count */
#define SSM_FAULT_CHANNEL 0x0080u     /* a safety channel check failed or timed out (REQ-CHN-006) */
#define SSM_FAULT_COUNT 8u

/* Decision flags (bit mask), informational; they do not latch. */
#define SSM_FLAG_MISSING_BOUNDED 0x0001u   /* a missing keypoint was bounded via the skeleton */
#define SSM_FLAG_MISSING_UNBOUNDED 0x0002u /* a missing keypoint could not be bounded: STOP */
#define SSM_FLAG_HOLDING 0x0004u           /* clear, waiting for the hold time to resume */
#define SSM_FLAG_LATCHED 0x0008u           /* a latched fault holds STOP (manual restart) */
#define SSM_FLAG_MISSING_REACH 0x0010u     /* a missing keypoint was bounded by where it was last seen (REQ-KER-072) */
#define SSM_FLAG_PAIR_REACH 0x0020u        /* the deciding pair's distance is that reachability bound's */
#define SSM_FLAG_COUNT 6u                  /* the flags are bits 0 .. SSM_FLAG_COUNT - 1 */

/* ---------------------------------------------------------- configuration */
typedef struct ssm_pair_offset {
    uint32_t human;  /* human keypoint type index */
    uint32_t robot;  /* robot keypoint index */
    double extra_m;  /* added to S_g, S_d and S_d_red of that pair, >= 0 */
} ssm_pair_offset;

typedef struct ssm_limb {
    uint32_t a;             /* human keypoint type index */
    uint32_t b;             /* human keypoint type index, != a */
    double max_length_m;    /* upper bound on the distance between a and b */
} ssm_limb;

typedef struct ssm_config {
    uint32_t struct_size;   /* = sizeof(ssm_config) */
    uint32_t abi_version;   /* = SSM_ABI_VERSION */
    uint32_t n_human;       /* human keypoint types, 1..SSM_MAX_HUMAN_TYPES */
    uint32_t n_robot;       /* robot keypoints, 1..SSM_MAX_ROBOT_KEYPOINTS */
    double h_s_m[SSM_MAX_HUMAN_TYPES];
    double h_compen_m[SSM_MAX_HUMAN_TYPES];
    double r_s_m[SSM_MAX_ROBOT_KEYPOINTS];
    double r_compen_m[SSM_MAX_ROBOT_KEYPOINTS];
    double s_p_m;           /* protective separation distance (stop) */
    double s_p_red_m;       /* reduced-speed distance, >= s_p_m */
    double hysteresis_m;    /* resume needs every pair clear by this margin */
    double hold_s;          /* ... continuously for this time */
    double max_human_age_s; /* human data older than this gives STOP, in (0, 10] */
    double max_robot_age_s; /* robot data older than this gives STOP, in (0, 10] */
    double min_confidence;  /* keypoints below this confidence are missing, [0, 1] */
    uint32_t restart;       /* ssm_restart */
    uint32_t missing_policy;/* ssm_missing_policy */
    uint32_t n_pair_offsets;
    uint32_t n_limbs;
    ssm_pair_offset pair_offsets[SSM_MAX_PAIR_OFFSETS];
    ssm_limb limbs[SSM_MAX_LIMBS];
    /* REQ-KER-070: the speed policy. With SSM_SPEED_PAPER the three fields
     * below must be 0. With SSM_SPEED_ISO15066, speed_s_p_m[k] is an upper
     * bound on the ISO/TS 15066 protective separation distance at the speed
     * fraction k / (n_speed_levels - 1), non-decreasing in k, each in
     * [0, SSM_MAX_OFFSET_M]; a level below min_speed_fraction commands 0. */
    uint32_t speed_policy;   /* ssm_speed_policy */
    uint32_t n_speed_levels; /* 2..SSM_MAX_SPEED_LEVELS with iso15066, else 0 */
    double min_speed_fraction; /* [0, 1] */
    double speed_s_p_m[SSM_MAX_SPEED_LEVELS];
    /* REQ-KER-072: the reachability bound for a missing keypoint of a tracked
     * person, last seen at p at capture time t: it lies within
     * reach_speed_m_s * (now - t) of p, for now - t <= reach_gap_s. Speed 0
     * turns the bound off (the gap must then be 0 too); else speed in
     * (0, SSM_MAX_REACH_SPEED_M_S] and gap in (0, SSM_MAX_AGE_S]. */
    double reach_speed_m_s;
    double reach_gap_s;
    /* REQ-KER-073: the robot's speed toward the person (iso15066 only). With
     * directed_speed 1 and robot velocities in the input, a pair whose human
     * keypoint is present uses column q of speed_s_p_dir_m when the robot
     * keypoint's speed toward it is provably at most (q/8) speed_v_r_m_s:
     * speed_s_p_dir_m[q][k] bounds S_p at level k with the robot's speed
     * term S_r at that directed speed. Each entry in [0, SSM_MAX_OFFSET_M],
     * non-decreasing in k and in q, and at most speed_s_p_m[k] (q = 8).
     * speed_v_r_m_s is the table's v_r, in [SSM_MIN_ROBOT_SPEED_M_S,
     * SSM_MAX_ROBOT_SPEED_M_S]. With directed_speed 0 these fields are 0. */
    uint32_t directed_speed; /* 0 or 1 */
    uint32_t reserved_dir;   /* set to 0 */
    double speed_v_r_m_s;
    double speed_s_p_dir_m[SSM_SPEED_DIRECTIONS][SSM_MAX_SPEED_LEVELS];
} ssm_config;

/* Which configuration field a validation error names. */
typedef enum ssm_field {
    SSM_FIELD_NONE = 0,
    SSM_FIELD_STRUCT_SIZE,
    SSM_FIELD_ABI_VERSION,
    SSM_FIELD_N_HUMAN,
    SSM_FIELD_N_ROBOT,
    SSM_FIELD_H_S,          /* index = human type */
    SSM_FIELD_H_COMPEN,     /* index = human type */
    SSM_FIELD_R_S,          /* index = robot keypoint */
    SSM_FIELD_R_COMPEN,     /* index = robot keypoint */
    SSM_FIELD_S_P,
    SSM_FIELD_S_P_RED,
    SSM_FIELD_HYSTERESIS,
    SSM_FIELD_HOLD,
    SSM_FIELD_MAX_HUMAN_AGE,
    SSM_FIELD_MAX_ROBOT_AGE,
    SSM_FIELD_MIN_CONFIDENCE,
    SSM_FIELD_RESTART,
    SSM_FIELD_MISSING_POLICY,
    SSM_FIELD_N_PAIR_OFFSETS,
    SSM_FIELD_PAIR_HUMAN,   /* index = pair offset entry */
    SSM_FIELD_PAIR_ROBOT,
    SSM_FIELD_PAIR_EXTRA,
    SSM_FIELD_N_LIMBS,
    SSM_FIELD_LIMB_A,       /* index = limb entry */
    SSM_FIELD_LIMB_B,
    SSM_FIELD_LIMB_LENGTH,
    SSM_FIELD_CHAIN_STRUCT_SIZE,
    SSM_FIELD_CHAIN_N_JOINTS,
    SSM_FIELD_CHAIN_N_KEYPOINTS, /* must equal the configuration's n_robot */
    SSM_FIELD_CHAIN_BASE,
    SSM_FIELD_JOINT_PARENT,     /* index = joint */
    SSM_FIELD_JOINT_TYPE,
    SSM_FIELD_JOINT_ORIGIN,
    SSM_FIELD_JOINT_AXIS,
    SSM_FIELD_JOINT_LIMITS,
    SSM_FIELD_CHAIN_KEYPOINT_JOINT,  /* index = keypoint */
    SSM_FIELD_CHAIN_KEYPOINT_OFFSET,
    SSM_FIELD_SPEED_POLICY,
    SSM_FIELD_N_SPEED_LEVELS,
    SSM_FIELD_MIN_SPEED_FRACTION,
    SSM_FIELD_SPEED_S_P,        /* index = speed level */
    SSM_FIELD_REACH_SPEED,
    SSM_FIELD_REACH_GAP,
    SSM_FIELD_DIRECTED_SPEED,
    SSM_FIELD_SPEED_V_R,
    SSM_FIELD_SPEED_S_P_DIR,    /* index = q * SSM_MAX_SPEED_LEVELS + level */
    SSM_FIELD_CHANNEL_STRUCT_SIZE, /* ssm_channel_config (REQ-CHN-004) */
    SSM_FIELD_CHANNEL_KIND,
    SSM_FIELD_CHANNEL_SOURCE,
    SSM_FIELD_CHANNEL_DESTINATION,
    SSM_FIELD_CHANNEL_N_ITEMS,
    SSM_FIELD_CHANNEL_MAX_DELAY,
    SSM_FIELD_CHANNEL_TIMEOUT,
    SSM_FIELD_CHANNEL_HOLD,
    SSM_FIELD_COUNT
} ssm_field;

/* Why a field was refused. */
typedef enum ssm_reason {
    SSM_REASON_NONE = 0,
    SSM_REASON_NOT_FINITE,     /* NaN or infinity */
    SSM_REASON_NEGATIVE,       /* must be >= 0 */
    SSM_REASON_NOT_POSITIVE,   /* must be > 0 */
    SSM_REASON_SUBNORMAL,      /* subnormal, outside the documented range */
    SSM_REASON_TOO_LARGE,      /* above the documented maximum */
    SSM_REASON_OVER_CAPACITY,  /* count above the compile-time capacity */
    SSM_REASON_ZERO_COUNT,     /* count must be >= 1 */
    SSM_REASON_UNKNOWN_INDEX,  /* refers to a type or keypoint that does not exist */
    SSM_REASON_DUPLICATE,      /* same pair or limb given twice */
    SSM_REASON_BELOW_S_P,      /* S_p_red < S_p */
    SSM_REASON_SELF_LIMB,      /* limb from a type to itself */
    SSM_REASON_BAD_ENUM,       /* enum value out of range */
    SSM_REASON_MISMATCH,       /* struct size or ABI version differs */
    SSM_REASON_NOT_ROTATION,   /* not an orthonormal, right-handed rotation (1e-9) */
    SSM_REASON_NOT_UNIT,       /* axis not of unit length (1e-9) */
    SSM_REASON_BAD_LIMITS,     /* lower > upper */
    SSM_REASON_DECREASING,     /* below the previous speed level's S_p */
    SSM_REASON_NOT_ZERO,       /* must be 0 (paper speed policy, reachability bound off) */
    SSM_REASON_TOO_FEW,        /* count must be >= 2 */
    SSM_REASON_TOO_SMALL,      /* below the documented minimum */
    SSM_REASON_ABOVE_FASTER,   /* above the entry for a faster speed toward the person */
    SSM_REASON_COUNT
} ssm_reason;

typedef struct ssm_config_error {
    uint32_t struct_size; /* = sizeof(ssm_config_error) */
    uint32_t field;       /* ssm_field */
    uint32_t index;       /* element index for array fields, else SSM_NO_INDEX */
    uint32_t reason;      /* ssm_reason */
    double value;         /* the offending value (0 when not numeric) */
} ssm_config_error;

/* ------------------------------------------------------------------ input */
typedef struct ssm_vec3 {
    double x_m, y_m, z_m;
} ssm_vec3;

typedef struct ssm_human_keypoint {
    ssm_vec3 p;         /* position in the robot frame */
    double confidence;  /* [0, 1] */
    uint32_t valid;     /* 1 = measured, 0 = missing; any other value is a fault */
    uint32_t reserved;  /* set to 0 */
} ssm_human_keypoint;

typedef struct ssm_person {
    ssm_human_keypoint kp[SSM_MAX_HUMAN_TYPES]; /* indexed by human type */
    uint32_t id;        /* the tracker's id of this person across steps; 0 = untracked (REQ-KER-072) */
    uint32_t reserved;  /* set to 0 */
} ssm_person;

typedef struct ssm_human_input {
    uint32_t struct_size; /* = sizeof(ssm_human_input) */
    uint32_t n_persons;   /* 0..SSM_MAX_PERSONS; 0 = nobody detected */
    int64_t capture_ns;   /* capture time of the human data */
    ssm_person persons[SSM_MAX_PERSONS];
} ssm_human_input;

typedef struct ssm_robot_input {
    uint32_t struct_size; /* = sizeof(ssm_robot_input) */
    uint32_t n_keypoints; /* must equal the configuration's n_robot */
    int64_t capture_ns;   /* capture time of the robot data */
    ssm_vec3 kp[SSM_MAX_ROBOT_KEYPOINTS];
    /* REQ-KER-073: 1 when v holds each keypoint's velocity (m/s, robot
     * frame) at full commanded speed: at speed fraction s the keypoint moves
     * at s v. 0: no velocities (the worst case v_r is used); other values
     * are an input fault. A non-finite component is a NONFINITE fault; a
     * component beyond SSM_MAX_VELOCITY_M_S, or (directed-speed cells) a
     * velocity not provably below speed_v_r_m_s (fl(|v|^2) above
     * fl(fl(v_r^2)(1 - 2^-20)), i.e. within about 2^-21 of v_r or faster),
     * a RANGE fault. */
    uint32_t has_velocity;
    uint32_t reserved;    /* set to 0 */
    ssm_vec3 v[SSM_MAX_ROBOT_KEYPOINTS];
} ssm_robot_input;

/* ----------------------------------------------------------------- output */
typedef struct ssm_pair_ref {
    uint32_t person;      /* SSM_NO_INDEX when there is no pair */
    uint32_t human;
    uint32_t robot;       /* SSM_NO_INDEX for an unbounded missing keypoint */
    uint32_t reserved;
} ssm_pair_ref;

typedef struct ssm_decision {
    uint32_t struct_size;  /* = sizeof(ssm_decision) */
    uint32_t mode;         /* ssm_mode commanded this step */
    uint32_t raw_mode;     /* ssm_mode of this step's data alone, before hysteresis/hold */
    uint32_t faults;       /* SSM_FAULT_* detected this step or latched */
    uint32_t flags;        /* SSM_FLAG_* */
    uint32_t has_pair;     /* 1 when `pair` is meaningful */
    double speed_fraction; /* paper: 0, SSM_REDUCED_SPEED_FRACTION or 1; iso15066: level / (n_speed_levels - 1) */
    ssm_pair_ref pair;     /* deciding pair */
    double distance_m;     /* its distance (a lower bound for a bounded keypoint) */
    double threshold_m;    /* its threshold: S_d in STOP, S_d_red otherwise */
    double margin_m;       /* distance_m - threshold_m: the smallest margin */
} ssm_decision;

/* --------------------------------------------------- kinematic tree (FK) */
/* REQ-KER-050. A tree of up to SSM_MAX_JOINTS joints; joint k's frame is its
 * parent's frame (the chain base for SSM_NO_INDEX) times the fixed origin
 * transform, times the joint motion: a rotation by q about `axis` (revolute)
 * or a translation by q along `axis` (prismatic). A keypoint is a point at
 * `offset_m` in the frame of joint `joint` (SSM_NO_INDEX: the base frame).
 * Rotations are row-major 3x3. Computed with the kernel's own sin/cos
 * (absolute error below 1e-15 for |q| <= SSM_MAX_JOINT_ANGLE_RAD). */
typedef enum ssm_joint_type {
    SSM_JOINT_REVOLUTE = 0,
    SSM_JOINT_PRISMATIC = 1,
    SSM_JOINT_TYPE_COUNT = 2
} ssm_joint_type;

typedef struct ssm_joint {
    uint32_t parent;           /* an earlier joint, or SSM_NO_INDEX for the base */
    uint32_t type;             /* ssm_joint_type */
    double origin_rot[9];      /* joint frame in the parent frame, row-major */
    double origin_xyz_m[3];
    double axis[3];            /* unit vector in the joint frame */
    double lower, upper;       /* limits, rad or m */
} ssm_joint;

typedef struct ssm_chain_keypoint {
    uint32_t joint;            /* frame the keypoint moves with, or SSM_NO_INDEX */
    uint32_t reserved;
    double offset_m[3];
} ssm_chain_keypoint;

typedef struct ssm_chain {
    uint32_t struct_size;      /* = sizeof(ssm_chain) */
    uint32_t n_joints;         /* 1..SSM_MAX_JOINTS */
    uint32_t n_keypoints;      /* = the configuration's n_robot */
    uint32_t reserved;
    double base_rot[9];        /* chain base in the robot frame, row-major */
    double base_xyz_m[3];
    ssm_joint joints[SSM_MAX_JOINTS];
    ssm_chain_keypoint keypoints[SSM_MAX_ROBOT_KEYPOINTS];
} ssm_chain;

typedef struct ssm_joint_input {
    uint32_t struct_size;      /* = sizeof(ssm_joint_input) */
    uint32_t n_joints;         /* must equal the chain's n_joints */
    int64_t capture_ns;        /* capture time of the encoder values */
    double q[SSM_MAX_JOINTS];  /* rad (revolute) or m (prismatic) */
} ssm_joint_input;

/* ---------------------------------------------------------------- monitor */
/* Caller-owned monitor state. The fields are private to the kernel; they are
 * visible only so that the caller can allocate the struct. memcpy-able. */
typedef struct ssm_monitor {
    uint32_t struct_size;    /* = sizeof(ssm_monitor), set by ssm_monitor_init */
    uint32_t magic;          /* set when initialized with a valid configuration */
    ssm_config cfg;
    /* Precomputed at init (REQ-KER-002), indexed [robot][human] so that the
     * inner loop runs over human types: linear thresholds and their squared,
     * margin-inflated forms (suffix 2); the _hys forms include the hysteresis
     * margin. Names follow the spec: S_d and S_d_red. */
    double s_d_m[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    double s_d_red_m[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    double s_d2[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    double s_d_red2[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    double s_d_hys2[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    double s_d_red_hys2[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    /* Each pair's extra offset (pair_offsets, 0 when none), for the speed
     * levels' thresholds (REQ-KER-071). */
    double pair_extra_m[SSM_MAX_ROBOT_KEYPOINTS][SSM_MAX_HUMAN_TYPES];
    /* Shortest skeleton path length between human types, or a negative value
     * where not connected. */
    double path_m[SSM_MAX_HUMAN_TYPES][SSM_MAX_HUMAN_TYPES];
    int64_t max_human_age_ns;
    int64_t max_robot_age_ns;
    int64_t hold_ns;
    int64_t last_now_ns;
    int64_t last_human_ns;
    int64_t last_robot_ns;
    int64_t pending_since_ns;
    uint32_t have_last;      /* bit 0 now, bit 1 human, bit 2 robot */
    uint32_t mode;           /* ssm_mode currently commanded */
    uint32_t pending;        /* 1 while a less severe mode is waiting for the hold time */
    uint32_t pending_mode;   /* least-released mode seen during the pending period */
    uint32_t latched_faults;
    uint32_t has_chain;      /* 1 after ssm_monitor_set_chain */
    /* iso15066 policy (REQ-KER-071): the commanded speed level and its
     * pending release, as mode and pending_mode for the modes. */
    uint32_t level;
    uint32_t level_pending;
    uint32_t level_pending_to;
    uint32_t reserved;
    int64_t level_pending_since_ns;
    /* The reachability bound's tracks (REQ-KER-072): for each tracked person
     * of the last accepted step (id, 0 = free slot), where and when each
     * keypoint type was last seen present. */
    int64_t reach_gap_ns;
    uint32_t track_id[SSM_MAX_PERSONS];
    uint32_t track_seen[SSM_MAX_PERSONS][SSM_MAX_HUMAN_TYPES]; /* 1 = seen */
    int64_t track_t_ns[SSM_MAX_PERSONS][SSM_MAX_HUMAN_TYPES];
    ssm_vec3 track_p[SSM_MAX_PERSONS][SSM_MAX_HUMAN_TYPES];
    ssm_chain chain;
    /* REQ-KER-073 (proofs/coq/Directed.v): column q's test constant
     * fl(v_r (q/8 - 2^-20)) and the velocity limit fl(fl(v_r^2)(1 - 2^-20)). */
    double dir_w[SSM_SPEED_DIRECTIONS];
    double dir_v2;
    /* The largest S_d of each robot keypoint's row (s_d_m[j][*]): the exact
     * smallest-margin pass skips a row whose nearest keypoint is beyond it
     * plus the smallest margin so far (REQ-KER-008). */
    double s_d_max_m[SSM_MAX_ROBOT_KEYPOINTS];
    /* The largest value of each robot keypoint's row in the squared tables
     * the mode pass compares with: s_d2 and s_d_red2, and with the
     * hysteresis forms too (_hys2). A column whose squared distances all lie
     * above it and above the smallest-margin bound needs no further pass. */
    double s_cmp_max2[SSM_MAX_ROBOT_KEYPOINTS];
    double s_cmp_max_hys2[SSM_MAX_ROBOT_KEYPOINTS];
} ssm_monitor;

/* --------------------------------------------------------------- functions */

/* Version and capacities, also available as macros. */
SSM_API uint32_t ssm_abi_version(void);
SSM_API const char *ssm_version_string(void);
/* The instruction set this kernel was compiled for and its vector width:
 * "x86-64, 2 lanes" by default, "x86-64-v3, 4 lanes" when built with
 * SSM_KERNEL_ARCH=x86-64-v3. Every ISA gives bit-identical results
 * (REQ-KER-074). */
SSM_API const char *ssm_kernel_isa(void);
SSM_API uint32_t ssm_max_human_types(void);
SSM_API uint32_t ssm_max_robot_keypoints(void);
SSM_API uint32_t ssm_max_persons(void);

/* Names for diagnostics; never NULL ("?" for an unknown value). */
SSM_API const char *ssm_status_name(uint32_t status);
SSM_API const char *ssm_mode_name(uint32_t mode);
SSM_API const char *ssm_field_name(uint32_t field);
/* The upper limit ssm_config_validate applies to a length, time or
 * confidence field of the configuration (SSM_FIELD_H_S -> SSM_MAX_OFFSET_M,
 * SSM_FIELD_HOLD -> SSM_MAX_HOLD_S, ...), for a message that names it after
 * SSM_REASON_TOO_LARGE; -1.0 for every other field. */
SSM_API double ssm_field_max(uint32_t field);
SSM_API const char *ssm_reason_text(uint32_t reason);
/* Name of one fault bit (e.g. SSM_FAULT_STALE_HUMAN -> "STALE_HUMAN"). */
SSM_API const char *ssm_fault_name(uint32_t fault_bit);
/* Name of one flag bit (e.g. SSM_FLAG_HOLDING -> "HOLDING"). */
SSM_API const char *ssm_flag_name(uint32_t flag_bit);

/* REQ-KER-060. Size and alignment of ssm_monitor as this library was built,
 * so that a binding allocates exactly what the kernel writes. */
SSM_API size_t ssm_monitor_size(void);
SSM_API size_t ssm_monitor_alignment(void);

/* REQ-KER-060. Initialisers: every byte zero, struct_size set. The inputs
 * are empty (no person, no keypoint, time 0); the decision is STOP with
 * speed 0 and no pair (pair indices SSM_NO_INDEX). NULL is ignored. */
SSM_API void ssm_human_input_init(ssm_human_input *human);
SSM_API void ssm_robot_input_init(ssm_robot_input *robot);
SSM_API void ssm_joint_input_init(ssm_joint_input *joints);
SSM_API void ssm_chain_init(ssm_chain *chain);
SSM_API void ssm_decision_init(ssm_decision *out);

/* Fills *cfg with struct_size, abi_version and safe defaults: no keypoints
 * (so it does not validate until the caller sets them), manual restart,
 * skeleton missing policy, hysteresis 0, hold 0, ages 0.2 s, confidence 0.1. */
SSM_API void ssm_config_init(ssm_config *cfg);

/* Error record initialiser: struct_size set, no error. */
SSM_API void ssm_config_error_init(ssm_config_error *err);

/* REQ-KER-001. Validates a configuration. On refusal returns
 * SSM_ERR_INVALID_CONFIG (or STRUCT_SIZE/ABI_VERSION) and, when err is not
 * NULL and sized, names the first bad field, its index, the reason and value. */
SSM_API SSM_NODISCARD ssm_status ssm_config_validate(const ssm_config *cfg, ssm_config_error *err);

/* REQ-KER-002. Writes S_g, S_d and S_d_red, row-major [n_human][n_robot],
 * into caller buffers of `capacity` doubles each (any may be NULL to skip).
 * Validates the configuration first. INV-01: S_g <= S_d <= S_d_red. */
SSM_API SSM_NODISCARD ssm_status ssm_separation_matrices(const ssm_config *cfg, double *s_g, double *s_d,
                                                         double *s_d_red, size_t capacity,
                                                         ssm_config_error *err);

/* REQ-KER-003. Validates cfg and initialises *mon (mode STOP, nothing latched).
 * On any refusal *mon is left uninitialised (every step gives STOP). */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_init(ssm_monitor *mon, const ssm_config *cfg,
                                                  ssm_config_error *err);

/* REQ-KER-023. Clears latched faults and the time history; mode becomes STOP
 * and leaving it needs a clear hold period as usual. */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_reset(ssm_monitor *mon);

/* REQ-KER-004..REQ-KER-026. One monitoring step. Pure: no clock, no I/O.
 * Returns SSM_OK when a decision was computed (faults are reported in the
 * decision, not as a status). On any other status, *out (when it is non-NULL
 * and sized) holds STOP. Constant worst-case time: bounded by the capacities. */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_step(ssm_monitor *mon, const ssm_human_input *human,
                                                  const ssm_robot_input *robot, int64_t now_ns,
                                                  ssm_decision *out);

/* REQ-KER-050/051. Validates a kinematic tree (parents before children, valid
 * types, orthonormal right-handed rotations, unit axes, finite ordered limits
 * within range, keypoints on existing joints). */
SSM_API SSM_NODISCARD ssm_status ssm_chain_validate(const ssm_chain *chain, ssm_config_error *err);

/* Forward kinematics of a chain: keypoint positions (chain base applied) for
 * joint values q[0..n_q), written to out[0..n_keypoints). Validates the chain
 * (SSM_ERR_INVALID_CONFIG), needs n_q == n_joints and out_capacity >=
 * n_keypoints (SSM_ERR_BUFFER_TOO_SMALL). Pure maths: joint limits are NOT
 * checked here (ssm_monitor_step_joints checks them), so reference poses
 * outside the limits can be evaluated. */
SSM_API SSM_NODISCARD ssm_status ssm_chain_forward(const ssm_chain *chain, const double *q, size_t n_q,
                                                   ssm_vec3 *out, size_t out_capacity);

/* Attaches a validated chain to an initialised monitor; its n_keypoints must
 * equal the configuration's n_robot. Resets the monitor (mode STOP). */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_set_chain(ssm_monitor *mon, const ssm_chain *chain,
                                                       ssm_config_error *err);

/* REQ-KER-052. A monitoring step with joint encoder values instead of robot
 * keypoint positions: the keypoints are computed inside the kernel by forward
 * kinematics. A joint value that is non-finite or outside its limits, or a
 * wrong joint count, gives STOP with SSM_FAULT_JOINT. Otherwise as
 * ssm_monitor_step (the joint capture time is the robot data's time). */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_step_joints(ssm_monitor *mon, const ssm_human_input *human,
                                                         const ssm_joint_input *joints, int64_t now_ns,
                                                         ssm_decision *out);

/* ---------------------------------------------------------- safety channel */
/* REQ-CHN-001..012 (spec/channel.md). A black channel in the manner of
 * IEC 61784-3: every message carries what its receiver needs to detect
 * corruption, loss, repetition, wrong order, delay and wrong origin, and the
 * receiving check is this code, inside the certified boundary. A message is
 * one datagram, all integers little-endian, doubles as their IEEE binary64
 * bits:
 *
 *   offset  0  u32 magic SSM_MSG_MAGIC      offset 24  i64 capture_ns
 *           4  u16 version SSM_MSG_VERSION         32  i64 send_ns
 *           6  u16 kind (ssm_msg_kind)             40  u32 payload_bytes
 *           8  u32 source id                       44  u32 reserved (0)
 *          12  u32 destination id                  48  payload
 *          16  u64 sequence number        48 + payload u32 CRC-32C of all before it
 *
 * Payloads: HUMAN  u32 n_persons, u32 n_types, then per person u32 id,
 *                  u32 0, and per type x, y, z, confidence (f64), u32 valid, u32 0;
 *           JOINTS u32 n_joints, u32 0, then q[n_joints] (f64);
 *           DECISION u32 mode, raw_mode, faults, flags, has_pair, 0, f64 speed_fraction,
 *                  u32 pair.person, pair.human, pair.robot, 0, f64 distance_m,
 *                  threshold_m, margin_m.
 * Timestamps are of one monotonic clock shared by sender and receiver (one
 * host; spec/assumptions.md ASM-13). */
#define SSM_MSG_MAGIC 0x434D5353u /* the bytes "SSMC" */
#define SSM_MSG_VERSION 1u
#define SSM_MSG_HEADER_BYTES 48u
#define SSM_MSG_CRC_BYTES 4u
#define SSM_MSG_HUMAN_KEYPOINT_BYTES 40u
#define SSM_MSG_DECISION_BYTES 72u
/* The largest message: a HUMAN one with SSM_MAX_PERSONS persons of
 * SSM_MAX_HUMAN_TYPES types, 48 + 8 + 8 (8 + 32 * 40) + 4 bytes. */
#define SSM_MSG_MAX_BYTES 10364u
#define SSM_CHANNEL_MAX_DELAY_S 10.0 /* upper bound of max_delay_ns and timeout_ns */

typedef enum ssm_msg_kind {
    SSM_MSG_HUMAN = 1,    /* perception -> monitor: ssm_human_input */
    SSM_MSG_JOINTS = 2,   /* robot -> monitor: ssm_joint_input */
    SSM_MSG_DECISION = 3, /* monitor -> robot: ssm_decision */
    SSM_MSG_KIND_COUNT = 4
} ssm_msg_kind;

/* What a receiving check found (REQ-CHN-005). Bit (1 << fault) in the
 * fault masks below. */
typedef enum ssm_chan_fault {
    SSM_CHAN_OK = 0,
    SSM_CHAN_CORRUPT = 1,      /* CRC-32C mismatch, or a wrong magic, version or reserved field */
    SSM_CHAN_WRONG_LENGTH = 2, /* length differs from the header's or from the payload's counts */
    SSM_CHAN_WRONG_SOURCE = 3, /* source id is not the configured sender */
    SSM_CHAN_WRONG_DESTINATION = 4, /* destination id is not this receiver */
    SSM_CHAN_WRONG_KIND = 5,   /* another message kind than the endpoint's */
    SSM_CHAN_REPEATED = 6,     /* the sequence number of the last accepted message */
    SSM_CHAN_REORDERED = 7,    /* an older sequence number, or sent before the last accepted */
    SSM_CHAN_LOST = 8,         /* sequence numbers skipped: messages in between were lost */
    SSM_CHAN_STALE = 9,        /* sent more than max_delay_ns ago, sent in the future, or captured after sent */
    SSM_CHAN_TIMEOUT = 10,     /* no valid message for more than timeout_ns */
    SSM_CHAN_FAULT_COUNT = 11
} ssm_chan_fault;

/* One direction of one stream: who sends what to whom, and how late it may be. */
typedef struct ssm_channel_config {
    uint32_t struct_size;  /* = sizeof(ssm_channel_config) */
    uint32_t kind;         /* ssm_msg_kind */
    uint32_t source_id;    /* the sender, != 0 */
    uint32_t dest_id;      /* the receiver, != 0 and != source_id */
    uint32_t n_items;      /* HUMAN: human types per person (1..SSM_MAX_HUMAN_TYPES);
                              JOINTS: joints (1..SSM_MAX_JOINTS); DECISION: 0 */
    uint32_t reserved;     /* set to 0 */
    int64_t max_delay_ns;  /* a message sent longer ago is STALE, (0, 10 s] */
    int64_t timeout_ns;    /* no valid message for longer is TIMEOUT, (0, 10 s] */
    int64_t hold_ns;       /* DECISION only: STOP held this long after a fault, [0, 60 s]; else 0 */
} ssm_channel_config;

/* Sender state: the next sequence number. Caller-owned, memcpy-able. */
typedef struct ssm_channel_tx {
    uint32_t struct_size;  /* set by ssm_channel_tx_init */
    uint32_t magic;
    ssm_channel_config cfg;
    uint64_t next_seq;     /* the first message carries 1 */
} ssm_channel_tx;

/* Receiver state. Fields private to the kernel, visible for allocation. */
typedef struct ssm_channel_rx {
    uint32_t struct_size;  /* set by ssm_channel_rx_init */
    uint32_t magic;
    ssm_channel_config cfg;
    uint64_t last_seq;      /* sequence number of the last accepted message */
    int64_t last_send_ns;   /* its send time */
    int64_t last_valid_ns;  /* receiver time it was accepted (init time before any) */
    int64_t last_fault_ns;  /* receiver time of the last fault */
    uint32_t have_seq;      /* 1 after the first message with a valid header */
    uint32_t have_valid;    /* 1 after the first accepted message */
    uint32_t pending;       /* fault bits found since they were last taken */
    uint32_t last_fault;    /* ssm_chan_fault of the last receive */
    uint64_t count[SSM_CHAN_FAULT_COUNT]; /* receives per result; [0] = accepted; [TIMEOUT] = timeouts found */
    union {                 /* the last accepted payload, by cfg.kind */
        ssm_human_input human;
        ssm_joint_input joints;
        ssm_decision decision;
    } last;
} ssm_channel_rx;

SSM_API const char *ssm_chan_fault_name(uint32_t fault);
SSM_API const char *ssm_msg_kind_name(uint32_t kind);

/* Fills *cfg with struct_size and zeros (it does not validate as is). */
SSM_API void ssm_channel_config_init(ssm_channel_config *cfg);

/* REQ-CHN-004. Validate cfg and initialise a sender (next sequence 1) or a
 * receiver (nothing accepted; its timeout runs from now_ns). On refusal the
 * state is left uninitialised and err names the field. */
SSM_API SSM_NODISCARD ssm_status ssm_channel_tx_init(ssm_channel_tx *tx, const ssm_channel_config *cfg,
                                                     ssm_config_error *err);
SSM_API SSM_NODISCARD ssm_status ssm_channel_rx_init(ssm_channel_rx *rx, const ssm_channel_config *cfg,
                                                     int64_t now_ns, ssm_config_error *err);

/* REQ-CHN-003. Encode one message into buf[0..capacity) and set *len; the
 * sequence number advances on success only. HUMAN: n_persons <= SSM_MAX_PERSONS
 * (else SSM_ERR_BAD_INPUT), cfg.n_items types per person, capture time
 * human->capture_ns. JOINTS: n_joints must equal cfg.n_items (else
 * SSM_ERR_BAD_INPUT). DECISION: capture_ns is the capture time the decision
 * was made from. A tx of another kind gives SSM_ERR_WRONG_KIND. */
SSM_API SSM_NODISCARD ssm_status ssm_channel_send_human(ssm_channel_tx *tx, const ssm_human_input *human,
                                                        int64_t send_ns, uint8_t *buf, size_t capacity,
                                                        size_t *len);
SSM_API SSM_NODISCARD ssm_status ssm_channel_send_joints(ssm_channel_tx *tx, const ssm_joint_input *joints,
                                                         int64_t send_ns, uint8_t *buf, size_t capacity,
                                                         size_t *len);
SSM_API SSM_NODISCARD ssm_status ssm_channel_send_decision(ssm_channel_tx *tx, const ssm_decision *decision,
                                                           int64_t capture_ns, int64_t send_ns, uint8_t *buf,
                                                           size_t capacity, size_t *len);

/* REQ-CHN-005. The receiving check of one datagram msg[0..len) at receiver
 * time now_ns. *fault is SSM_CHAN_OK when the message is accepted: its
 * payload is then rx->last and its capture time the payload's capture_ns.
 * Otherwise the payload is not used, and bit (1 << *fault) is added to the
 * pending faults. Bounded by SSM_MSG_MAX_BYTES; no I/O. */
SSM_API SSM_NODISCARD ssm_status ssm_channel_receive(ssm_channel_rx *rx, const uint8_t *msg, size_t len,
                                                     int64_t now_ns, uint32_t *fault);

/* REQ-CHN-006. The pending fault bits at now_ns, the TIMEOUT bit included
 * when nothing was accepted for more than timeout_ns (or ever, since init,
 * for that long); they are cleared by this call (a timeout is found again at
 * the next call while it lasts). */
SSM_API SSM_NODISCARD ssm_status ssm_channel_take_faults(ssm_channel_rx *rx, int64_t now_ns, uint32_t *faults);

/* REQ-CHN-007. A monitoring step on the last payloads the two receivers
 * accepted (HUMAN and JOINTS kinds, n_items matching the monitor's n_human
 * and its chain's n_joints, else SSM_ERR_WRONG_KIND): as
 * ssm_monitor_step_joints, plus SSM_FAULT_CHANNEL (STOP, latched under manual
 * restart) when either receiver has pending faults, has timed out, or has
 * accepted nothing yet. The faults taken are written to *human_faults and
 * *robot_faults when those are non-NULL. */
SSM_API SSM_NODISCARD ssm_status ssm_monitor_step_channel(ssm_monitor *mon, ssm_channel_rx *human_rx,
                                                          ssm_channel_rx *robot_rx, int64_t now_ns,
                                                          ssm_decision *out, uint32_t *human_faults,
                                                          uint32_t *robot_faults);

/* REQ-CHN-008. The robot side: the decision to apply at now_ns from a
 * DECISION receiver. The last accepted decision when no fault is pending,
 * nothing has timed out and the last fault is more than cfg.hold_ns ago;
 * otherwise STOP (speed 0) with SSM_FAULT_CHANNEL (and SSM_FLAG_HOLDING while
 * only the hold keeps it). The faults taken go to *faults when non-NULL. */
SSM_API SSM_NODISCARD ssm_status ssm_channel_decision(ssm_channel_rx *rx, int64_t now_ns, ssm_decision *out,
                                                      uint32_t *faults);

/* The CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, initial value and
 * final xor 0xFFFFFFFF) of data[0..len), len <= SSM_MSG_MAX_BYTES (larger
 * lengths give 0). "123456789" gives 0xE3069283. */
SSM_API uint32_t ssm_crc32c(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SSM_SSM_H */
