/* The C API used from strict C99, as an integrator would embed it.
 * Verifies: REQ-KER-044, REQ-KER-010, REQ-KER-005
 * SPDX-License-Identifier: Apache-2.0 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ssm/ssm.h"

static int failures = 0;
#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            ++failures;                                                    \
        }                                                                  \
    } while (0)

int main(void) {
    static ssm_monitor mon; /* caller-owned, static storage */
    static ssm_human_input human;
    static ssm_robot_input robot;
    ssm_config cfg;
    ssm_config_error err;
    ssm_decision d;
    ssm_status st;
    double sd[2];

    ssm_config_init(&cfg);
    ssm_config_error_init(&err);
    cfg.n_human = 2;
    cfg.n_robot = 1;
    cfg.h_compen_m[0] = 0.10; /* nose */
    cfg.h_compen_m[1] = 0.15; /* wrist */
    cfg.r_compen_m[0] = 0.06; /* end effector */
    cfg.s_p_m = 0.05;
    cfg.s_p_red_m = 0.20;
    cfg.restart = SSM_RESTART_AUTOMATIC;
    cfg.n_limbs = 1;
    cfg.limbs[0].a = 0;
    cfg.limbs[0].b = 1;
    cfg.limbs[0].max_length_m = 1.0;

    st = ssm_separation_matrices(&cfg, NULL, sd, NULL, 2, &err);
    CHECK(st == SSM_OK);
    CHECK(sd[0] > 0.2099 && sd[0] < 0.2101);
    CHECK(sd[1] > 0.2599 && sd[1] < 0.2601);

    st = ssm_monitor_init(&mon, &cfg, &err);
    CHECK(st == SSM_OK);

    memset(&human, 0, sizeof human);
    memset(&robot, 0, sizeof robot);
    human.struct_size = (uint32_t)sizeof human;
    robot.struct_size = (uint32_t)sizeof robot;
    human.n_persons = 1;
    human.capture_ns = 1000;
    robot.capture_ns = 1000;
    robot.n_keypoints = 1;
    human.persons[0].kp[0].p.x_m = 1.0;
    human.persons[0].kp[0].confidence = 0.9;
    human.persons[0].kp[0].valid = 1;
    human.persons[0].kp[1].p.x_m = 0.25; /* wrist inside S_d = 0.26 */
    human.persons[0].kp[1].confidence = 0.9;
    human.persons[0].kp[1].valid = 1;

    memset(&d, 0, sizeof d);
    d.struct_size = (uint32_t)sizeof d;
    st = ssm_monitor_step(&mon, &human, &robot, 2000, &d);
    CHECK(st == SSM_OK);
    CHECK(d.mode == SSM_MODE_STOP);
    CHECK(d.speed_fraction == 0.0);
    CHECK(d.has_pair == 1u && d.pair.human == 1u && d.pair.robot == 0u);

    human.persons[0].kp[1].p.x_m = 0.30; /* between S_d and S_d_red */
    st = ssm_monitor_step(&mon, &human, &robot, 3000, &d);
    CHECK(st == SSM_OK);
    CHECK(d.mode == SSM_MODE_REDUCED);
    CHECK(strcmp(ssm_mode_name(d.mode), "REDUCED") == 0);

    d.struct_size = 1; /* wrong size: refused, nothing written */
    st = ssm_monitor_step(&mon, &human, &robot, 4000, &d);
    CHECK(st == SSM_ERR_STRUCT_SIZE);

    if (failures == 0) {
        printf("c99 api: 1 passed, 0 failed\n");
        return EXIT_SUCCESS;
    }
    printf("c99 api: 0 passed, 1 failed\n");
    return EXIT_FAILURE;
}
