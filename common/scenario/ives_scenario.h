/*
 * ives_scenario: every key of a scenario file, in one table (ives_scenario.c),
 * and the list of runs that a scenario asks for (Tables 2 and 3, Fig. 9).
 * All processes load scenarios through this module, so they validate the
 * same way and report the same message.
 */
#ifndef IVES_SCENARIO_H
#define IVES_SCENARIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "ives_config.h"
#include "ives_err.h"
#include "ives_file.h"
#include "ives_params.h"

#define IVES_NCASES 8
#define IVES_MAX_RUNS 64

struct ives_run_params {
    char name[CFG_PATH_MAX];  /* scenario name, for reports */
    double duration_s;        /* simulated time, s */
    double rms_start_s;       /* RMS window start, s */
    double rms_end_s;         /* RMS window end, s */
    double speed_mps;         /* set vehicle speed, m/s */
    int exchange_us;          /* base exchange step (the plant's period), us */
    int substep_us;           /* block sample spacing and record interval, us */
    bool uemf;                /* UEMF coupling in the Table 2/3 runs */
    int mode;                 /* enum ives_run_mode */
};

/* run.mode: how the lab services advance (docs/architecture.md). */
enum ives_run_mode { IVES_MODE_LOCKSTEP, IVES_MODE_REALTIME };

/* The lab's data links, one per topic, in the lab's topic order
 * (common/lab/ives_lab.h checks it): what latency injection is keyed by. */
enum ives_link {
    IVES_LINK_PLANT_STATE,
    IVES_LINK_ROAD_WINDOW,
    IVES_LINK_SRM_BLOCK,
    IVES_LINK_TIRE_BLOCK,
    IVES_LINK_CONTROL,
    IVES_NLINKS
};

/* "plant_state", "road_window", "srm_block", "tire_block", "control". */
const char *ives_link_name(enum ives_link k);

/* [realtime]: how the lab paces itself in run.mode = realtime. */
struct ives_realtime_params {
    int phase_us;             /* wake-up offset of the plant state's readers after the plant's slot, us */
    double start_lead_ms;     /* from the plant's start announcement to the common start, ms */
    double stale_periods;     /* an input older than this many producer periods (beyond its
                                 injected delay) is stale */
    int passive_after_periods; /* controller periods without a fresh command before the plant
                                 goes passive (u = 0), periods */
    int max_stale_periods;    /* a physics input (the couplings inside the car) stale for more
                                 than this many consecutive periods of its producer is a physics
                                 outage: the run is not trusted, periods */
    double max_miss_pct;      /* a process that missed (overran or skipped) more than this share of
                                 its periods did not keep real time: not trusted, % */
    double max_clock_uncertainty_ms; /* a host's clock offset from the plant's estimated with a larger
                                 error bound leaves the latency figures marked uncorrected, ms */
    int sched_fifo;           /* SCHED_FIFO priority asked for, 0: the normal scheduler */
    bool lock_memory;         /* mlockall(MCL_CURRENT | MCL_FUTURE) */
};

enum ives_jitter_kind { IVES_JITTER_NONE, IVES_JITTER_UNIFORM, IVES_JITTER_NORMAL, IVES_JITTER_EXP };

/* Injected latency on one link, on the receiving side (ives_latency.c). */
struct ives_link_latency {
    double delay_ms;          /* fixed delay, ms */
    int jitter;               /* enum ives_jitter_kind */
    double jitter_ms;         /* uniform: width W; normal: SD; exp: mean; ms */
    double loss_pct;          /* samples dropped, % */
    double step_ms;           /* delay added to the samples stamped from step_at_ns on, ms */
    int64_t step_at_ns;       /* simulation time of that step, ns */
};

/* [latency]: the keys as written, and what they mean once checked. */
struct ives_latency_params {
    double delay_ms[IVES_NLINKS];
    char jitter[IVES_NLINKS][CFG_PATH_MAX];   /* none | uniform:W | normal:SD | exp:MEAN */
    double loss_pct[IVES_NLINKS];
    double step_ms[IVES_NLINKS];
    double step_at_s[IVES_NLINKS];
    struct ives_link_latency link[IVES_NLINKS]; /* parsed by the cross-checks */
};

struct ives_controller_params {
    double tau_ms;            /* extra pure delay of the Table 2 runs, ms */
    double u_max_n;           /* actuator limit, N */
    int period_steps;         /* controller period in base steps */
    double z1_max_m;          /* suspension travel limit z_1max of eq. 24, m */
    double z2_max_m;          /* tyre deflection limit z_2max of eq. 24, m */
    int schedule;             /* enum ives_schedule */
    struct cfg_keyed_paths gains_schedule; /* delay (ms) : gains file, ascending */
};

/* controller.schedule: fixed gains, or gains interpolated on the loop delay. */
enum ives_schedule { IVES_SCHEDULE_FIXED, IVES_SCHEDULE_MEASURED };

struct ives_synth_params {
    double tau_max_ms;        /* delay bound of the delay-dependent design, ms */
    double rho_min;           /* rho search range of eqs. 32 and 34, - */
    double rho_max;
    int rho_points;           /* log-spaced rho values tried */
    double eta_min;           /* eta search range of eq. 31, - */
    double eta_max;
    int eta_points;           /* log-spaced eta values tried */
};

struct ives_case_params {
    int structure;            /* enum plant_structure */
    char gains[CFG_PATH_MAX]; /* gains JSON (ass_dvas only) */
};

struct ives_table_params {
    struct cfg_int_list table2_cases;     /* cases of Table 2 */
    struct cfg_int_list table3_cases;     /* cases of Table 3 */
    struct cfg_double_list table3_tau_ms; /* delays of Table 3, ms */
    int fig9_case;                        /* case compared with UEMF on/off (0: none) */
};

struct ives_scenario {
    char path[CFG_PATH_MAX];
    struct ives_run_params run;
    struct road_params road;
    int road_period_steps;
    struct srm_params srm;
    int srm_period_steps;
    struct tire_params tire;
    int tire_period_steps;
    int recorder_batch_steps;     /* base steps per batch of the recorder's copies */
    struct plant_params plant;
    struct wheel_params wheel;
    struct ives_controller_params controller;
    struct ives_synth_params synth;
    struct ives_case_params cases[IVES_NCASES];
    struct ives_table_params tables;
    struct ives_realtime_params realtime;
    struct ives_latency_params latency;
    struct cfg_origin *origins;   /* one per key of ives_scenario_table() */
};

/* One simulation the scenario asks for. */
struct ives_run_spec {
    int case_no;              /* 1..IVES_NCASES */
    int structure;            /* enum plant_structure */
    char gains[CFG_PATH_MAX]; /* "" when none */
    double tau_ms;
    bool uemf;
};

const struct cfg_table *ives_scenario_table(void);

/* Defaults, then the file (path may be NULL), then the overrides in order,
 * then the cross-key checks. On failure nothing is usable and err says why. */
int ives_scenario_load(struct ives_scenario *s, const char *path,
                       const char *const *overrides, int n_overrides, struct ives_err *err);
/* The same with the scenario file's text in memory (len bytes; name in
 * messages, relative paths as given): what a fuzzer feeds. */
int ives_scenario_load_text(struct ives_scenario *s, const char *name, const char *text, size_t len,
                            const char *const *overrides, int n_overrides, struct ives_err *err);
void ives_scenario_free(struct ives_scenario *s);

/* The most files a run of a scenario reads: the scenario file, each case's
 * gains, the CSV road and the schedule's designs. */
#define IVES_SCENARIO_INPUTS_MAX (2 + IVES_NCASES + CFG_KEYED_MAX)

/* The files a run of s reads, for the check that no output replaces one
 * (ives_file_check_not_input): the scenario file ("scenario file") and
 * every file it names, each under the key that names it ("case4.gains",
 * "controller.gains_schedule (15 ms)"), whether or not the run reads it.
 * Paths point into s. Returns how many were put in in[0..max). */
int ives_scenario_inputs(const struct ives_scenario *s, struct ives_file_input *in, int max);

/* Every distinct run of Table 2, Table 3 and Fig. 9, in that order. */
int ives_scenario_runs(const struct ives_scenario *s, struct ives_run_spec *runs, int max_runs,
                       struct ives_err *err);

const char *ives_structure_name(int structure);

/* Static tyre load: g times the sum of the structure's masses, N. */
double ives_static_load(const struct ives_scenario *s, int structure);

#define IVES_PLANT_HASH_LEN 32

/* "fnv1a64:<16 hex digits>" of the design-model parameters: plant.* masses,
 * springs and dampers, controller.u_max_n, z1_max_m, z2_max_m, and what the
 * linearised tyre contact depends on (tire.*, wheel.r_t, run.speed_mps). */
void ives_plant_hash(const struct ives_scenario *s, char out[IVES_PLANT_HASH_LEN]);

/* FNV-1a 64 of the effective scenario values (not of where they came from)
 * and of the contents of the files they name (gains, CSV road):
 * every lab sample carries it, so processes fed different scenarios refuse
 * each other's samples. */
int ives_scenario_hash(const struct ives_scenario *s, uint64_t *out, struct ives_err *err);

/* Time helpers in integer nanoseconds. */
int64_t ives_exchange_ns(const struct ives_scenario *s);
int64_t ives_substep_ns(const struct ives_scenario *s);

#endif
