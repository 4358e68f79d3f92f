/* A C program embedding the installed kernel, as an integrator would: the
 * monitor allocated from ssm_monitor_size/alignment, the inputs and the
 * decision from the initialisers. Exit 0 when the decisions are the expected
 * ones (REQ-KER-060, REQ-KER-061).
 * SPDX-License-Identifier: Apache-2.0 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ssm/ssm.h>

static int step_mode(ssm_monitor *mon, ssm_human_input *h, ssm_robot_input *r, double wrist_x, int64_t t) {
    ssm_decision d;
    ssm_decision_init(&d);
    h->capture_ns = r->capture_ns = t;
    h->persons[0].kp[1].p.x_m = wrist_x;
    if (ssm_monitor_step(mon, h, r, t, &d) != SSM_OK) return -1;
    return (int)d.mode;
}

int main(void) {
    ssm_config cfg;
    ssm_config_error err;
    ssm_monitor *mon;
    static ssm_human_input h;
    static ssm_robot_input r;
    size_t size = ssm_monitor_size(), align = ssm_monitor_alignment();
    int stop, reduced, normal;

    ssm_config_init(&cfg);
    ssm_config_error_init(&err);
    cfg.n_human = 2;
    cfg.n_robot = 1;
    cfg.h_compen_m[0] = 0.10;
    cfg.h_compen_m[1] = 0.15;
    cfg.r_compen_m[0] = 0.06;
    cfg.s_p_m = 0.05;     /* S_d(wrist) = 0.26 */
    cfg.s_p_red_m = 0.20; /* S_d_red(wrist) = 0.41 */
    cfg.restart = SSM_RESTART_AUTOMATIC;
    cfg.n_limbs = 1;
    cfg.limbs[0].a = 0;
    cfg.limbs[0].b = 1;
    cfg.limbs[0].max_length_m = 1.0;
    mon = (ssm_monitor *)aligned_alloc(align, (size + align - 1u) / align * align);
    if (mon == NULL) return 2;
    if (ssm_monitor_init(mon, &cfg, &err) != SSM_OK) {
        fprintf(stderr, "consumer: %s: %s\n", ssm_field_name(err.field), ssm_reason_text(err.reason));
        return 1;
    }
    ssm_human_input_init(&h);
    ssm_robot_input_init(&r);
    h.n_persons = 1;
    r.n_keypoints = 1;
    h.persons[0].kp[0].p.x_m = 2.0;
    h.persons[0].kp[0].confidence = 0.9;
    h.persons[0].kp[0].valid = 1;
    h.persons[0].kp[1].confidence = 0.9;
    h.persons[0].kp[1].valid = 1;
    stop = step_mode(mon, &h, &r, 0.25, 1000);
    reduced = step_mode(mon, &h, &r, 0.30, 2000);
    normal = step_mode(mon, &h, &r, 1.00, 3000);
    printf("consumer: ssm %s, monitor %zu bytes aligned to %zu: %s %s %s\n", ssm_version_string(), size, align,
           ssm_mode_name((uint32_t)stop), ssm_mode_name((uint32_t)reduced), ssm_mode_name((uint32_t)normal));
    free(mon);
    return stop == SSM_MODE_STOP && reduced == SSM_MODE_REDUCED && normal == SSM_MODE_NORMAL ? 0 : 1;
}
