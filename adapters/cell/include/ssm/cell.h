/*
 * ssm/cell.h - cell files for C callers: the loader `ssm` itself uses.
 *
 * Outside the certified boundary (libssm_cell.so allocates, is written in C++
 * and links libstdc++, the JSON reader and liburdfdom); what it hands back is
 * the kernel's own ssm_config and ssm_chain, already validated by the kernel
 * (libssm_kernel.so, which it links), so a C or Python program steps the
 * kernel with exactly the configuration `ssm` would load from the same file,
 * and can check it by its hash (the one `ssm` prints and --expect-hash takes).
 *
 * Errors are the text `ssm` prints, "FILE: POINTER: VALUE: REASON", written
 * (NUL-terminated, truncated to fit) into a caller buffer. No function throws
 * or aborts; each returns an ssm_cell_status.
 *
 * Implements: REQ-CLI-012
 *
 * SPDX-License-Identifier: Apache-2.0
 */
#ifndef SSM_CELL_H
#define SSM_CELL_H

#include <stddef.h>
#include <stdint.h>

#include "ssm/ssm.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__) || defined(__clang__)
#define SSM_CELL_API __attribute__((visibility("default")))
#else
#define SSM_CELL_API
#endif

/* A buffer of this size holds every message the loader writes untruncated
 * (longer file names or values are cut at the end). */
#define SSM_CELL_ERROR_SIZE 4096u

typedef enum ssm_cell_status {
    SSM_CELL_OK = 0,
    SSM_CELL_REFUSED = 1,       /* the file (or a file it names) was refused; see the message */
    SSM_CELL_BAD_ARGUMENT = 2,  /* NULL pointer, index out of range, wrong count */
    SSM_CELL_NO_MEMORY = 3,     /* allocation failed */
    SSM_CELL_NO_CHAIN = 4       /* the cell gives robot keypoints, not joint values */
} ssm_cell_status;

/* A loaded cell. Opaque; owned by the caller, released with ssm_cell_free. */
typedef struct ssm_cell ssm_cell;

/* Loads and validates the cell file at `path` (JSON, spec/cell_config.md),
 * with the URDF it names where it has one. On success *out is the cell; on any
 * failure *out is NULL and `err` (when err_size > 0) holds the message. */
SSM_CELL_API ssm_cell_status ssm_cell_load(const char *path, ssm_cell **out, char *err, size_t err_size);
SSM_CELL_API void ssm_cell_free(ssm_cell *cell); /* NULL is allowed */

/* The kernel configuration (valid for ssm_monitor_init) and, for a cell whose
 * robot keypoints come from joint values, its kinematic chain (NULL when there
 * is none). Both live as long as the cell; copy them to keep them longer. */
SSM_CELL_API const ssm_config *ssm_cell_config(const ssm_cell *cell);
SSM_CELL_API const ssm_chain *ssm_cell_chain(const ssm_cell *cell);

/* The configuration hash (64 hex digits; `ssm` prints it as sha256:HASH) and
 * the cell's name. */
SSM_CELL_API const char *ssm_cell_hash(const ssm_cell *cell);
SSM_CELL_API const char *ssm_cell_name(const ssm_cell *cell);

/* Names in the kernel's index order: human keypoint types (index of
 * ssm_person.kp), robot keypoints (ssm_robot_input.kp), and the joints a caller
 * gives values for (for a URDF chain with mimic joints these are fewer than the
 * chain's joints; see ssm_cell_joint_input). NULL when `i` is out of range. */
SSM_CELL_API uint32_t ssm_cell_human_count(const ssm_cell *cell);
SSM_CELL_API const char *ssm_cell_human_name(const ssm_cell *cell, uint32_t i);
SSM_CELL_API uint32_t ssm_cell_robot_count(const ssm_cell *cell);
SSM_CELL_API const char *ssm_cell_robot_name(const ssm_cell *cell, uint32_t i);
SSM_CELL_API uint32_t ssm_cell_input_joint_count(const ssm_cell *cell);
SSM_CELL_API const char *ssm_cell_input_joint_name(const ssm_cell *cell, uint32_t i);

/* The kernel's joint input from the caller's values q[0..n_q), given in
 * ssm_cell_input_joint_name order: mimic joints are filled from their masters
 * exactly as `ssm` fills them. n_q must equal ssm_cell_input_joint_count.
 * Values are copied as given (a NaN reaches the kernel, which stops). */
SSM_CELL_API ssm_cell_status ssm_cell_joint_input(const ssm_cell *cell, const double *q, size_t n_q,
                                                  int64_t capture_ns, ssm_joint_input *out, char *err,
                                                  size_t err_size);

#ifdef __cplusplus
}
#endif

#endif /* SSM_CELL_H */
