/*
 * ives-srm-sweep: the paper's Fig. 3a,b. Mean and standard deviation of the
 * total SRM torque (N*m) over turn-on angles 0..12 deg and turn-off angles
 * 22..30 deg (step 1 deg, mechanical, from the unaligned position), with the
 * drive at a constant wheel speed omega = speed / radius (rad/s) and the
 * current reference held at i_max (srm_torque_stats). The motor, the speed
 * (run.speed_mps) and the radius (wheel.r_t) come from a scenario file and
 * its --set overrides, or from the scenario defaults when none is given.
 *
 * Exit status: 0 ok, 1 model failure, 2 bad arguments.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_args.h"
#include "ives_err.h"
#include "ives_scenario.h"
#include "srm_model.h"

#define SWEEP_ON_MIN 0
#define SWEEP_ON_MAX 12
#define SWEEP_OFF_MIN 22
#define SWEEP_OFF_MAX 30
#define SWEEP_N_ON (SWEEP_ON_MAX - SWEEP_ON_MIN + 1)
#define SWEEP_N_OFF (SWEEP_OFF_MAX - SWEEP_OFF_MIN + 1)
#define SWEEP_MARK_ON 4
#define SWEEP_MARK_OFF 28
#define SWEEP_MAX_REVS 1000

static void sweep_usage(FILE *f)
{
    fprintf(f, "usage: ives-srm-sweep [SCENARIO.ini] [--set section.key=value ...] [--revs N]\n"
               "  SCENARIO.ini  motor (srm.*), speed (run.speed_mps) and radius (wheel.r_t);\n"
               "                the scenario defaults when omitted\n"
               "  --set         override one scenario key (repeatable)\n"
               "  --revs N      measured revolutions after one of settling (default 3)\n");
}

static int sweep_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    if (strcmp(argv[*i], "--revs") != 0)
        return 0;
    long v;
    if (ives_args_int(argc, argv, i, 1, SWEEP_MAX_REVS, &v, err) < 0)
        return -1;
    *(int *)user = (int)v;
    return 1;
}

static void sweep_print_table(const char *title, double table[SWEEP_N_ON][SWEEP_N_OFF])
{
    printf("\n%s\n", title);
    printf("on\\off ");
    for (int b = 0; b < SWEEP_N_OFF; b++)
        printf(" %8d", SWEEP_OFF_MIN + b);
    printf("\n");
    for (int a = 0; a < SWEEP_N_ON; a++) {
        printf("%6d ", SWEEP_ON_MIN + a);
        for (int b = 0; b < SWEEP_N_OFF; b++) {
            int marked = SWEEP_ON_MIN + a == SWEEP_MARK_ON && SWEEP_OFF_MIN + b == SWEEP_MARK_OFF;
            printf(" %7.2f%c", table[a][b], marked ? '*' : ' ');
        }
        printf("\n");
    }
}

int main(int argc, char **argv)
{
    int revs = 3;
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-srm-sweep", false, sweep_parse_opt, &revs, sweep_usage);
    if (rc >= 0)
        return rc;
    struct ives_err err = {{0}, 0};
    struct ives_scenario sc;
    if (ives_args_load_scenario(&args, &sc, &err) < 0) {
        fprintf(stderr, "ives-srm-sweep: %s\n", err.msg);
        return 1;
    }
    double speed_mps = sc.run.speed_mps, radius_m = sc.wheel.r_t;
    double omega = speed_mps / radius_m;
    struct srm_params p = sc.srm;
    ives_scenario_free(&sc);
    static double mean[SWEEP_N_ON][SWEEP_N_OFF], stdev[SWEEP_N_ON][SWEEP_N_OFF];
    for (int a = 0; a < SWEEP_N_ON; a++) {
        for (int b = 0; b < SWEEP_N_OFF; b++) {
            if (srm_torque_stats(&p, omega, SWEEP_ON_MIN + a, SWEEP_OFF_MIN + b, revs,
                                 &mean[a][b], &stdev[a][b], &err) < 0) {
                fprintf(stderr, "ives-srm-sweep: %s\n", err.msg);
                return 1;
            }
        }
    }
    printf("# ives-srm-sweep: SRM torque vs turn-on/turn-off angle (paper Fig. 3a,b)\n");
    printf("# speed %g m/s, radius %g m, omega %.4f rad/s, i_ref = i_max = %g A, "
           "band %g A, V_dc %g V, dt %g us\n",
           speed_mps, radius_m, omega, p.i_max_a, p.i_band_a, p.v_dc_v, p.dt_us);
    printf("# %d revolution(s) measured after 1 of settling; rows theta_on (deg), "
           "columns theta_off (deg); * marks (%d, %d)\n", revs, SWEEP_MARK_ON, SWEEP_MARK_OFF);
    sweep_print_table("T_mean (N*m)", mean);
    sweep_print_table("T_std (N*m)", stdev);
    return 0;
}
