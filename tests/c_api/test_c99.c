/* The C API used from strict C99, as an integrator would embed it.
 * Verifies: REQ-KER-044, REQ-KER-010, REQ-KER-005, REQ-KER-060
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

    /* The conveniences a binding needs (REQ-KER-060). */
    CHECK(ssm_monitor_size() == sizeof(ssm_monitor));
    CHECK(ssm_monitor_alignment() >= 8u && ssm_monitor_alignment() <= 64u);
    CHECK((ssm_monitor_alignment() & (ssm_monitor_alignment() - 1u)) == 0u);
    {
        static ssm_human_input h2;
        static ssm_robot_input r2;
        static ssm_joint_input j2;
        static ssm_chain c2;
        ssm_decision d2;
        memset(&h2, 0xAB, sizeof h2);
        memset(&r2, 0xAB, sizeof r2);
        memset(&j2, 0xAB, sizeof j2);
        memset(&c2, 0xAB, sizeof c2);
        memset(&d2, 0xAB, sizeof d2);
        ssm_human_input_init(&h2);
        ssm_robot_input_init(&r2);
        ssm_joint_input_init(&j2);
        ssm_chain_init(&c2);
        ssm_decision_init(&d2);
        CHECK(h2.struct_size == sizeof h2 && h2.n_persons == 0u && h2.capture_ns == 0 &&
              h2.persons[SSM_MAX_PERSONS - 1u].kp[SSM_MAX_HUMAN_TYPES - 1u].valid == 0u);
        CHECK(r2.struct_size == sizeof r2 && r2.n_keypoints == 0u && r2.kp[SSM_MAX_ROBOT_KEYPOINTS - 1u].z_m == 0.0);
        CHECK(j2.struct_size == sizeof j2 && j2.n_joints == 0u && j2.q[SSM_MAX_JOINTS - 1u] == 0.0);
        CHECK(c2.struct_size == sizeof c2 && c2.n_joints == 0u && c2.keypoints[SSM_MAX_ROBOT_KEYPOINTS - 1u].joint == 0u);
        CHECK(d2.struct_size == sizeof d2 && d2.mode == SSM_MODE_STOP && d2.raw_mode == SSM_MODE_STOP &&
              d2.speed_fraction == 0.0 && d2.has_pair == 0u && d2.faults == 0u && d2.flags == 0u &&
              d2.pair.person == SSM_NO_INDEX && d2.pair.human == SSM_NO_INDEX && d2.pair.robot == SSM_NO_INDEX &&
              d2.margin_m == 0.0);
        /* An initialised input is accepted as it stands: nobody there, an empty robot. */
        r2.n_keypoints = 1;
        r2.capture_ns = h2.capture_ns = 5000;
        st = ssm_monitor_step(&mon, &h2, &r2, 5000, &d2);
        CHECK(st == SSM_OK && d2.faults == 0u);
        ssm_human_input_init(NULL);
        ssm_robot_input_init(NULL);
        ssm_joint_input_init(NULL);
        ssm_chain_init(NULL);
        ssm_decision_init(NULL);
    }
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_MISSING_BOUNDED), "MISSING_BOUNDED") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_MISSING_UNBOUNDED), "MISSING_UNBOUNDED") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_HOLDING), "HOLDING") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_LATCHED), "LATCHED") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_MISSING_REACH), "MISSING_REACH") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_PAIR_REACH), "PAIR_REACH") == 0);
    CHECK(strcmp(ssm_flag_name(0x0040u), "?") == 0);
    CHECK(strcmp(ssm_flag_name(SSM_FLAG_HOLDING | SSM_FLAG_LATCHED), "?") == 0);

    if (failures == 0) {
        printf("c99 api: 1 passed, 0 failed\n");
        return EXIT_SUCCESS;
    }
    printf("c99 api: 0 passed, 1 failed\n");
    return EXIT_FAILURE;
}
