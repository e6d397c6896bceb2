/*
 * ives_scenario: the scenario keys (name, default, min, max, unit, meaning)
 * and the runs a scenario asks for. The defaults are the paper's Table 1 and,
 * where the paper is silent, the choices argued in docs/model.md.
 */
#include "ives_scenario.h"

#include "ives_latency.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ives_file.h"

_Static_assert(ROAD_PATH_MAX == CFG_PATH_MAX, "road.csv_path is stored through the config table");
_Static_assert(CONTROLLER_NAME_MAX <= CFG_PATH_MAX, "gains names fit a config string");

#define OFF(f) offsetof(struct ives_scenario, f)
#define KD(sec, nm, f, d, lo, hi, u, h) {sec, nm, CFG_DOUBLE, OFF(f), d, lo, hi, u, NULL, NULL, h}
#define KI(sec, nm, f, d, lo, hi, u, h) {sec, nm, CFG_INT, OFF(f), d, lo, hi, u, NULL, NULL, h}
#define KB(sec, nm, f, d, h) {sec, nm, CFG_BOOL, OFF(f), d, 0, 1, "", NULL, NULL, h}
#define KE(sec, nm, f, d, names, h) {sec, nm, CFG_ENUM, OFF(f), 0, 0, 0, "", d, names, h}
#define KP(sec, nm, f, d, h) {sec, nm, CFG_PATH, OFF(f), 0, 0, 0, "", d, NULL, h}
#define KS(sec, nm, f, d, h) {sec, nm, CFG_STRING, OFF(f), 0, 0, 0, "", d, NULL, h}
#define KLD(sec, nm, f, d, lo, hi, u, h) {sec, nm, CFG_DOUBLE_LIST, OFF(f), 0, lo, hi, u, d, NULL, h}
#define KLI(sec, nm, f, d, lo, hi, u, h) {sec, nm, CFG_INT_LIST, OFF(f), 0, lo, hi, u, d, NULL, h}
#define KKP(sec, nm, f, d, lo, hi, u, h) {sec, nm, CFG_KEYED_PATHS, OFF(f), 0, lo, hi, u, d, NULL, h}

static const char *const road_profiles[] = {"iso", "sine", "bump", "csv", NULL};
static const char *const iso_classes[] = {"A", "B", "C", "D", "E", "F", "G", "H", NULL};
static const char *const tire_models[] = {"spring", "rrm", "fct", NULL};
static const char *const structures[] = {"passive", "dvas", "ass_dvas", NULL};
/* How the distributed services keep time (docs/architecture.md). */
static const char *const run_modes[] = {"lockstep", "realtime", NULL};
static const char *const schedules[] = {"fixed", "measured", NULL};
static const char *const plant_integrators[] = {"erk", "bdf", NULL};

#define CASE_KEYS(n, sec, st, g) \
    KE(sec, "structure", cases[n].structure, st, structures, "quarter-car structure (eq. 19, 20 or 21)"), \
    KP(sec, "gains", cases[n].gains, g, "gains JSON of the ASS controller (ass_dvas only)")

#define LATENCY_KEYS(k, topic) \
    KD("latency", topic "_delay_ms", latency.delay_ms[k], 0.0, 0.0, 10000.0, "ms", "fixed delay added to " topic), \
    KS("latency", topic "_jitter", latency.jitter[k], "none", "none, uniform:W, normal:SD or exp:MEAN (ms) on " topic), \
    KD("latency", topic "_loss_pct", latency.loss_pct[k], 0.0, 0.0, 100.0, "%", "samples of " topic " dropped"), \
    KD("latency", topic "_step_ms", latency.step_ms[k], 0.0, 0.0, 10000.0, "ms", \
       "delay added to " topic " from " topic "_step_at_s on (a step in the delay)"), \
    KD("latency", topic "_step_at_s", latency.step_at_s[k], 0.0, 0.0, 600.0, "s", \
       "simulation time of the step in the delay of " topic)

static const struct cfg_key scenario_keys[] = {
    /* run */
    KS("run", "name", run.name, "unnamed", "scenario name printed in reports"),
    KD("run", "duration_s", run.duration_s, 3.0, 0.01, 600.0, "s", "simulated time"),
    KD("run", "rms_start_s", run.rms_start_s, 1.0, 0.0, 600.0, "s", "start of the RMS window"),
    KD("run", "rms_end_s", run.rms_end_s, 2.0, 0.0, 600.0, "s", "end of the RMS window"),
    KD("run", "speed_mps", run.speed_mps, 40.0, 0.5, 80.0, "m/s", "set vehicle speed"),
    KI("run", "exchange_us", run.exchange_us, 1000, 10, 100000, "us", "base exchange step = plant period"),
    KI("run", "substep_us", run.substep_us, 100, 10, 10000, "us", "block sample spacing and record interval"),
    KB("run", "uemf", run.uemf, 1, "UEMF coupling in the Table 2 and 3 runs"),
    KE("run", "mode", run.mode, "lockstep", run_modes,
       "lab services: lockstep = simulation time, advance when inputs arrive; realtime = wall-clock periods"),

    /* road */
    KE("road", "profile", road.profile, "iso", road_profiles, "road profile"),
    KE("road", "iso_class", road.iso_class, "B", iso_classes, "ISO 8608 class"),
    KD("road", "n_min_cpm", road.n_min_cpm, 0.011, 1e-4, 100.0, "cycle/m", "lowest spatial frequency"),
    KD("road", "n_max_cpm", road.n_max_cpm, 2.83, 1e-4, 100.0, "cycle/m", "highest spatial frequency"),
    KI("road", "harmonics", road.harmonics, 1000, 1, 100000, "", "number of harmonics M (eq. 11)"),
    KI("road", "seed", road.seed, 1, 0, 2147483647, "", "seed of the random phases"),
    KD("road", "dx_m", road.dx_m, 0.005, 1e-4, 0.1, "m", "road grid spacing"),
    KD("road", "sine_amplitude_m", road.sine_amplitude_m, 0.005, 0.0, 1.0, "m", "sine: amplitude"),
    KD("road", "sine_frequency_hz", road.sine_frequency_hz, 5.0, 0.01, 1000.0, "Hz", "sine: frequency at the set speed"),
    KD("road", "bump_height_m", road.bump_height_m, 0.02, 0.0, 1.0, "m", "bump: height"),
    KD("road", "bump_length_m", road.bump_length_m, 0.5, 0.01, 100.0, "m", "bump: length"),
    KD("road", "bump_start_m", road.bump_start_m, 40.0, 0.0, 1e6, "m", "bump: start position"),
    KP("road", "csv_path", road.csv_path, "", "csv: file of distance_m,elevation_m rows"),
    KD("road", "window_back_m", road.window_back_m, 0.3, 0.0, 10.0, "m", "window behind the wheel"),
    KD("road", "window_ahead_m", road.window_ahead_m, 0.3, 0.0, 10.0, "m", "window ahead beyond the look-ahead"),
    KI("road", "period_steps", road_period_steps, 10, 1, 1000, "steps", "road period in base steps"),

    /* srm */
    KD("srm", "la0", srm.la_coef[0], 0.080, 1e-6, 10.0, "H", "L_a(i) coefficient a0"),
    KD("srm", "la1", srm.la_coef[1], -2.0e-3, -1.0, 1.0, "H/A", "L_a(i) coefficient a1"),
    KD("srm", "la2", srm.la_coef[2], 1.6e-5, -1.0, 1.0, "H/A^2", "L_a(i) coefficient a2"),
    KD("srm", "la3", srm.la_coef[3], 0.0, -1.0, 1.0, "H/A^3", "L_a(i) coefficient a3"),
    KD("srm", "lm0", srm.lm_coef[0], 0.035, 1e-6, 10.0, "H", "L_m(i) coefficient b0"),
    KD("srm", "lm1", srm.lm_coef[1], -6.0e-4, -1.0, 1.0, "H/A", "L_m(i) coefficient b1"),
    KD("srm", "lm2", srm.lm_coef[2], 5.0e-6, -1.0, 1.0, "H/A^2", "L_m(i) coefficient b2"),
    KD("srm", "lm3", srm.lm_coef[3], 0.0, -1.0, 1.0, "H/A^3", "L_m(i) coefficient b3"),
    KD("srm", "lu_h", srm.lu_h, 0.006, 1e-6, 10.0, "H", "unaligned inductance L_u"),
    KD("srm", "r_phase_ohm", srm.r_phase_ohm, 0.5, 0.0, 100.0, "ohm", "phase resistance"),
    KD("srm", "v_dc_v", srm.v_dc_v, 600.0, 1.0, 5000.0, "V", "DC-link voltage"),
    KD("srm", "i_max_a", srm.i_max_a, 23.0, 0.1, 1000.0, "A", "chopping current limit"),
    KD("srm", "i_band_a", srm.i_band_a, 1.0, 0.01, 100.0, "A", "hysteresis band (full width)"),
    KD("srm", "theta_on_deg", srm.theta_on_deg, 4.0, 0.0, 30.0, "deg", "turn-on angle"),
    KD("srm", "theta_off_deg", srm.theta_off_deg, 28.0, 0.0, 30.0, "deg", "turn-off angle"),
    KD("srm", "pole_arc_stator_deg", srm.pole_arc_stator_deg, 20.0, 1.0, 45.0, "deg", "stator pole arc"),
    KD("srm", "pole_arc_rotor_deg", srm.pole_arc_rotor_deg, 22.0, 1.0, 60.0, "deg", "rotor pole arc"),
    KD("srm", "air_gap_m", srm.air_gap_m, 0.8e-3, 1e-5, 0.01, "m", "nominal air gap l_g"),
    KD("srm", "dt_us", srm.dt_us, 5.0, 0.01, 50.0, "us", "internal integration step"),
    KD("srm", "speed_kp", srm.speed_kp, 200.0, 0.0, 1e5, "A/(m/s)", "speed loop proportional gain"),
    KD("srm", "speed_ki", srm.speed_ki, 400.0, 0.0, 1e6, "A/m", "speed loop integral gain"),
    KI("srm", "period_steps", srm_period_steps, 1, 1, 1000, "steps", "SRM period in base steps"),

    /* tire */
    KE("tire", "model", tire.model, "fct", tire_models, "spring, rrm or fct"),
    KD("tire", "q_v1", tire.q_v1, 8.5352e-8, 0.0, 1.0, "m*s^2", "vertical stiffness coefficient q_V1"),
    KD("tire", "q_v2", tire.q_v2, 8.81e-4, 0.0, 1.0, "s", "q_V2 (Table 1 typo fixed)"),
    KD("tire", "q_fz1", tire.q_fz1, 1.4389e5, 1.0, 1e8, "N/m", "q_Fz1"),
    KD("tire", "q_fz2", tire.q_fz2, 4.5090e6, 0.0, 1e10, "N/m^2", "q_Fz2"),
    KI("tire", "n_tr", tire.n_tr, 20, 1, 1000, "", "radial elements N_tr"),
    KD("tire", "sigma_c_m", tire.sigma_c_m, 0.06, 1e-4, 0.3, "m", "half contact length"),
    KD("tire", "k_trd", tire.k_trd, 2000.0, 0.0, 1e8, "N/m", "radial element stiffness"),
    KD("tire", "c_trd", tire.c_trd, 10.0, 0.0, 1e6, "N*s/m", "radial element damping"),
    KD("tire", "damping_ramp_m", tire.damping_ramp_m, 0.5e-3, 1e-7, 0.1, "m", "element damping fade-in"),
    KD("tire", "mf_b", tire.mf_b, 10.0, 0.0, 100.0, "", "magic formula B"),
    KD("tire", "mf_c", tire.mf_c, 1.9, 0.0, 10.0, "", "magic formula C"),
    KD("tire", "mf_d", tire.mf_d, 1.0, 0.0, 5.0, "", "magic formula D (peak F_x/F_z)"),
    KD("tire", "mf_e", tire.mf_e, 0.97, -10.0, 1.0, "", "magic formula E"),
    KI("tire", "period_steps", tire_period_steps, 1, 1, 1000, "steps", "tyre period in base steps"),

    /* recorder (docs/topics.md, "The recorder's copies") */
    KI("recorder", "batch_steps", recorder_batch_steps, 20, 1, 100, "steps",
       "base steps of samples each publisher gathers into one message of the recorder's copy"),

    /* wheel (eq. 10) */
    KD("wheel", "r_t", wheel.r_t, 0.3160, 0.05, 2.0, "m", "effective rolling radius R_t"),
    KD("wheel", "mu_rr", wheel.mu_rr, 0.0066, 0.0, 1.0, "", "rolling resistance coefficient"),
    KD("wheel", "i_t", wheel.i_t, 0.546, 1e-3, 100.0, "kg*m^2", "wheel inertia I_t"),
    KD("wheel", "m_quarter", wheel.m_quarter, 389.0, 1.0, 1e5, "kg", "quarter vehicle mass (sum m)"),
    KD("wheel", "cda_m2", wheel.cda_m2, 0.0, 0.0, 10.0, "m^2", "drag area per quarter car"),
    KD("wheel", "rho_air", wheel.rho_air, 1.2, 0.0, 10.0, "kg/m^3", "air density"),

    /* plant (Table 1) */
    KD("plant", "m_s", plant.m_s, 332.0, 1.0, 1e5, "kg", "quarter sprung mass"),
    KD("plant", "m_ams", plant.m_ams, 34.5, 0.01, 1e4, "kg", "passive: stator + axle mass"),
    KD("plant", "m_mr", plant.m_mr, 22.5, 0.01, 1e4, "kg", "rotor mass"),
    KD("plant", "m_ms", plant.m_ms, 9.5, 0.01, 1e4, "kg", "DVAS: stator mass"),
    KD("plant", "m_ax", plant.m_ax, 25.0, 0.01, 1e4, "kg", "DVAS: axle mass"),
    KD("plant", "m_t", plant.m_t, 6.15, 0.01, 1e4, "kg", "tyre ring mass"),
    KD("plant", "k_s", plant.k_s, 3.2e4, 1.0, 1e9, "N/m", "suspension stiffness"),
    KD("plant", "c_s", plant.c_s, 1.8e3, 0.0, 1e7, "N*s/m", "suspension damping"),
    KD("plant", "k_b", plant.k_b, 2.08e7, 1.0, 1e11, "N/m", "motor bearing stiffness"),
    KD("plant", "k_d", plant.k_d, 5.3e4, 1.0, 1e9, "N/m", "DVAS stiffness"),
    KD("plant", "c_d", plant.c_d, 1.9e3, 0.0, 1e7, "N*s/m", "DVAS damping"),
    KD("plant", "k_t", plant.k_t, 1.8e6, 1.0, 1e10, "N/m", "tyre sidewall stiffness"),
    KD("plant", "c_t", plant.c_t, 510.0, 0.0, 1e7, "N*s/m", "tyre damping"),
    KE("plant", "integrator", plant.integrator, "erk", plant_integrators,
       "erk: ARKODE explicit Runge-Kutta, order 4, stopping at every input kink; bdf: CVODE BDF, Newton on the analytic Jacobian"),
    KD("plant", "rtol", plant.rtol, 1e-6, 1e-12, 1e-2, "", "the integrator's relative tolerance"),
    KD("plant", "atol_m", plant.atol_m, 1e-9, 1e-15, 1e-3, "m", "the integrator's absolute tolerance (velocities x100 /s)"),

    /* controller */
    KD("controller", "tau_ms", controller.tau_ms, 0.0, 0.0, 1000.0, "ms", "extra pure delay of the Table 2 runs"),
    KD("controller", "u_max_n", controller.u_max_n, 2500.0, 1.0, 1e6, "N", "actuator force limit"),
    KI("controller", "period_steps", controller.period_steps, 1, 1, 1000, "steps", "controller period in base steps"),
    KD("controller", "z1_max_m", controller.z1_max_m, 0.08, 1e-4, 1.0, "m", "suspension travel limit z_1max (eq. 24)"),
    KD("controller", "z2_max_m", controller.z2_max_m, 2.15e-3, 1e-6, 0.1, "m", "tyre deflection limit z_2max (eq. 24)"),
    KE("controller", "schedule", controller.schedule, "fixed", schedules,
       "fixed: each ass_dvas case has its gains file; measured: an ass_dvas case without one interpolates "
       "controller.gains_schedule on the loop delay"),
    KKP("controller", "gains_schedule", controller.gains_schedule, "", 0.0, 1000.0, "ms",
        "DELAY:GAINS.json, ... ascending: the designs the scheduled controller interpolates between"),

    /* H-infinity synthesis (ives-synth) */
    KD("synth", "tau_max_ms", synth.tau_max_ms, 40.0, 0.01, 1000.0, "ms", "delay bound of the delay-dependent design"),
    KD("synth", "rho_min", synth.rho_min, 1e-3, 1e-12, 1e12, "", "smallest rho of eqs. 32 and 34 tried"),
    KD("synth", "rho_max", synth.rho_max, 1.0, 1e-12, 1e12, "", "largest rho tried"),
    KI("synth", "rho_points", synth.rho_points, 4, 1, 100, "", "log-spaced rho values tried"),
    KD("synth", "eta_min", synth.eta_min, 1e-2, 1e-9, 1e9, "", "smallest eta of the eq. 31 search"),
    KD("synth", "eta_max", synth.eta_max, 1e3, 1e-9, 1e9, "", "largest eta of the eq. 31 search"),
    KI("synth", "eta_points", synth.eta_points, 3, 1, 200, "", "log-spaced eta values tried"),

    /* the four cases of the paper */
    CASE_KEYS(0, "case1", "passive", ""),
    CASE_KEYS(1, "case2", "dvas", ""),
    CASE_KEYS(2, "case3", "ass_dvas", ""),
    CASE_KEYS(3, "case4", "ass_dvas", ""),
    /* further cases, for the project's own comparisons */
    CASE_KEYS(4, "case5", "passive", ""),
    CASE_KEYS(5, "case6", "passive", ""),
    CASE_KEYS(6, "case7", "passive", ""),
    CASE_KEYS(7, "case8", "passive", ""),

    /* real-time pacing (run.mode = realtime) */
    KI("realtime", "phase_us", realtime.phase_us, 500, 0, 100000, "us",
       "wake-up of the plant state's readers after the plant's slot starts"),
    KD("realtime", "start_lead_ms", realtime.start_lead_ms, 200.0, 10.0, 10000.0, "ms",
       "from the plant's start announcement to the common start"),
    KD("realtime", "stale_periods", realtime.stale_periods, 2.0, 0.5, 1000.0, "periods",
       "an input older than this many producer periods, beyond its injected delay, is stale"),
    KI("realtime", "passive_after_periods", realtime.passive_after_periods, 3, 1, 1000000, "periods",
       "controller periods without a fresh command after which the plant applies u = 0"),
    KI("realtime", "max_stale_periods", realtime.max_stale_periods, 5, 1, 1000000, "periods",
       "a physics input stale for more consecutive periods of its producer than this is a physics outage: not trusted"),
    KD("realtime", "max_miss_pct", realtime.max_miss_pct, 10.0, 0.0, 100.0, "%",
       "a process that missed more of its periods than this did not keep real time: not trusted"),
    /* a quarter of a 1 kHz period: docs/deploying.md, "Clocks" */
    KD("realtime", "max_clock_uncertainty_ms", realtime.max_clock_uncertainty_ms, 0.25, 0.001, 1000.0, "ms",
       "a host's clock offset from the plant's known less well than this marks the run's latency figures uncorrected"),
    /* asked for, and used where it is granted: docs/performance.md, "Reception in the listeners" */
    KI("realtime", "sched_fifo", realtime.sched_fifo, 50, 0, 99, "", "SCHED_FIFO priority to ask for (0: none)"),
    KB("realtime", "lock_memory", realtime.lock_memory, 0, "lock the process's memory (mlockall)"),

    /* latency injected on the receiving side (run.mode = realtime) */
    LATENCY_KEYS(IVES_LINK_PLANT_STATE, "plant_state"),
    LATENCY_KEYS(IVES_LINK_CONTROL, "control"),
    LATENCY_KEYS(IVES_LINK_ROAD_WINDOW, "road_window"),
    LATENCY_KEYS(IVES_LINK_SRM_BLOCK, "srm_block"),
    LATENCY_KEYS(IVES_LINK_TIRE_BLOCK, "tire_block"),

    /* which runs */
    KLI("tables", "table2_cases", tables.table2_cases, "1, 2, 3, 4", 1, IVES_NCASES, "", "cases of Table 2"),
    KLI("tables", "table3_cases", tables.table3_cases, "3, 4", 1, IVES_NCASES, "", "cases of Table 3"),
    KLD("tables", "table3_tau_ms", tables.table3_tau_ms, "0, 15, 30", 0.0, 1000.0, "ms", "delays of Table 3"),
    KI("tables", "fig9_case", tables.fig9_case, 1, 0, IVES_NCASES, "", "case run with UEMF on and off (0: none)"),
};

static const struct cfg_table scenario_table = {
    scenario_keys, sizeof scenario_keys / sizeof scenario_keys[0],
};

const struct cfg_table *ives_scenario_table(void)
{
    return &scenario_table;
}

const char *ives_link_name(enum ives_link k)
{
    static const char *const names[IVES_NLINKS] = {
        [IVES_LINK_PLANT_STATE] = "plant_state", [IVES_LINK_ROAD_WINDOW] = "road_window",
        [IVES_LINK_SRM_BLOCK] = "srm_block", [IVES_LINK_TIRE_BLOCK] = "tire_block",
        [IVES_LINK_CONTROL] = "control",
    };
    return k < IVES_NLINKS ? names[k] : "?";
}

const char *ives_structure_name(int structure)
{
    return structure >= 0 && structure < 3 ? structures[structure] : "?";
}

double ives_static_load(const struct ives_scenario *s, int structure)
{
    const struct plant_params *p = &s->plant;
    double mass = structure == PLANT_PASSIVE ? p->m_s + p->m_ams + p->m_mr + p->m_t
                                             : p->m_s + p->m_mr + p->m_ms + p->m_ax + p->m_t;
    return 9.81 * mass;
}

int64_t ives_exchange_ns(const struct ives_scenario *s)
{
    return (int64_t)s->run.exchange_us * 1000;
}

int64_t ives_substep_ns(const struct ives_scenario *s)
{
    return (int64_t)s->run.substep_us * 1000;
}

#define WHERE(sec, nm) cfg_where(&scenario_table, s->origins, sec, nm)

/* Checks that involve more than one key. */
static int scenario_cross_check(struct ives_scenario *s, struct ives_err *err)
{
    const struct ives_run_params *r = &s->run;
    if (!(r->rms_end_s > r->rms_start_s))
        return ives_err_set(err, "%s: %g s is not after run.rms_start_s = %g s",
                            WHERE("run", "rms_end_s"), r->rms_end_s, r->rms_start_s);
    if (r->rms_end_s > r->duration_s)
        return ives_err_set(err, "%s: %g s is beyond run.duration_s = %g s",
                            WHERE("run", "rms_end_s"), r->rms_end_s, r->duration_s);
    if (r->exchange_us % r->substep_us != 0)
        return ives_err_set(err, "%s: %d us is not a whole multiple of run.substep_us = %d us",
                            WHERE("run", "exchange_us"), r->exchange_us, r->substep_us);
    int64_t ex_ns = ives_exchange_ns(s);
    int64_t dur_ns = (int64_t)llround(r->duration_s * 1e9);
    if (dur_ns % ex_ns != 0)
        return ives_err_set(err, "%s: %g s is not a whole number of exchange steps of %d us",
                            WHERE("run", "duration_s"), r->duration_s, r->exchange_us);
    const struct { const char *sec; int steps; } periods[] = {
        {"srm", s->srm_period_steps}, {"tire", s->tire_period_steps},
    };
    for (size_t i = 0; i < 2; i++) {
        int samples = ives_block_samples(periods[i].steps, r->exchange_us, r->substep_us);
        if (samples > IVES_BLOCK_MAX)
            return ives_err_set(err, "%s: a block of %d samples exceeds %d (raise run.substep_us)",
                                WHERE(periods[i].sec, "period_steps"), samples, IVES_BLOCK_MAX);
    }
    if (s->srm.theta_on_deg >= s->srm.theta_off_deg)
        return ives_err_set(err, "%s: %g deg is not after srm.theta_on_deg = %g deg",
                            WHERE("srm", "theta_off_deg"), s->srm.theta_off_deg, s->srm.theta_on_deg);
    /* the tyre reads the road up to sigma_c either side of the wheel centre,
     * plus one grid step each way for the slope */
    double reach = s->tire.sigma_c_m + 2.0 * s->road.dx_m;
    if (s->road.window_back_m < reach)
        return ives_err_set(err, "%s: %g m is shorter than the tyre's reach tire.sigma_c_m + 2 road.dx_m = %g m",
                            WHERE("road", "window_back_m"), s->road.window_back_m, reach);
    if (s->road.window_ahead_m < reach)
        return ives_err_set(err, "%s: %g m is shorter than the tyre's reach tire.sigma_c_m + 2 road.dx_m = %g m",
                            WHERE("road", "window_ahead_m"), s->road.window_ahead_m, reach);
    if (s->synth.rho_max < s->synth.rho_min)
        return ives_err_set(err, "%s: %g is below synth.rho_min = %g", WHERE("synth", "rho_max"),
                            s->synth.rho_max, s->synth.rho_min);
    if (s->synth.eta_max < s->synth.eta_min)
        return ives_err_set(err, "%s: %g is below synth.eta_min = %g", WHERE("synth", "eta_max"),
                            s->synth.eta_max, s->synth.eta_min);
    if (s->road.n_max_cpm <= s->road.n_min_cpm)
        return ives_err_set(err, "%s: %g cycle/m is not above road.n_min_cpm = %g cycle/m",
                            WHERE("road", "n_max_cpm"), s->road.n_max_cpm, s->road.n_min_cpm);
    if (s->road.profile == ROAD_PROFILE_CSV && s->road.csv_path[0] == '\0')
        return ives_err_set(err, "%s: road.profile = csv needs a file", WHERE("road", "csv_path"));
    if (s->road.profile != ROAD_PROFILE_CSV && s->road.csv_path[0] != '\0')
        return ives_err_set(err, "%s: a csv file is only read with road.profile = csv",
                            WHERE("road", "csv_path"));

    /* injected latency: parsed here, so that a bad jitter names its key */
    bool injects = false;
    for (int k = 0; k < IVES_NLINKS; k++) {
        char key[64];
        struct ives_link_latency *l = &s->latency.link[k];
        snprintf(key, sizeof key, "%s_jitter", ives_link_name((enum ives_link)k));
        if (ives_latency_parse_jitter(s->latency.jitter[k], &l->jitter, &l->jitter_ms, err) < 0)
            return ives_err_prefix(err, "%s: ", WHERE("latency", key));
        l->delay_ms = s->latency.delay_ms[k];
        l->loss_pct = s->latency.loss_pct[k];
        l->step_ms = s->latency.step_ms[k];
        l->step_at_ns = (int64_t)llround(s->latency.step_at_s[k] * 1e9);
        if (s->latency.step_at_s[k] > 0.0 && l->step_ms == 0.0) {
            snprintf(key, sizeof key, "%s_step_at_s", ives_link_name((enum ives_link)k));
            return ives_err_set(err, "%s: a step time without a step (%s_step_ms = 0)", WHERE("latency", key),
                                ives_link_name((enum ives_link)k));
        }
        if (ives_latency_active(l, 0.0) && !injects && r->mode != IVES_MODE_REALTIME) {
            snprintf(key, sizeof key, "%s_%s", ives_link_name((enum ives_link)k),
                     l->delay_ms > 0.0 ? "delay_ms" : l->loss_pct > 0.0 ? "loss_pct" : l->step_ms > 0.0 ? "step_ms" : "jitter");
            return ives_err_set(err, "%s: injected latency needs run.mode = realtime (lockstep advances in "
                                "simulation time, where a delay is a count of controller periods: "
                                "controller.tau_ms)", WHERE("latency", key));
        }
        injects |= ives_latency_active(l, 0.0) != 0;
    }
    if (r->mode == IVES_MODE_REALTIME && s->realtime.phase_us >= r->exchange_us)
        return ives_err_set(err, "%s: %d us is not within the base step run.exchange_us = %d us",
                            WHERE("realtime", "phase_us"), s->realtime.phase_us, r->exchange_us);

    /* delays must be whole controller periods in lockstep, where they are
     * counted in periods; in real time they are injected on the control link */
    double period_ms = (double)s->controller.period_steps * r->exchange_us * 1e-3;
    double taus[1 + CFG_LIST_MAX];
    int nt = 0;
    taus[nt++] = s->controller.tau_ms;
    for (int i = 0; i < s->tables.table3_tau_ms.count; i++)
        taus[nt++] = s->tables.table3_tau_ms.v[i];
    for (int i = 0; i < nt && r->mode == IVES_MODE_LOCKSTEP; i++) {
        double q = taus[i] / period_ms;
        if (fabs(q - round(q)) > 1e-9 * fmax(1.0, q))
            return ives_err_set(err, "%s: %g ms is not a whole multiple of the controller period %g ms",
                                i == 0 ? WHERE("controller", "tau_ms") : WHERE("tables", "table3_tau_ms"),
                                taus[i], period_ms);
    }

    for (int c = 0; c < IVES_NCASES; c++) {
        char sec[16];
        snprintf(sec, sizeof sec, "case%d", c + 1);
        if (s->cases[c].structure != PLANT_ASS_DVAS && s->cases[c].gains[0] != '\0')
            return ives_err_set(err, "%s: only an ass_dvas case has a controller", WHERE(sec, "gains"));
    }
    const struct cfg_keyed_paths *gs = &s->controller.gains_schedule;
    if (s->controller.schedule == IVES_SCHEDULE_FIXED && gs->count > 0)
        return ives_err_set(err, "%s: is used only with controller.schedule = measured",
                            WHERE("controller", "gains_schedule"));
    if (s->controller.schedule == IVES_SCHEDULE_MEASURED && gs->count < 2)
        return ives_err_set(err, "%s: controller.schedule = measured needs at least two designs to "
                            "interpolate between (DELAY:GAINS.json, DELAY:GAINS.json, ...)",
                            WHERE("controller", "gains_schedule"));
    for (int i = 0; i < s->tables.table3_cases.count; i++) {
        int c = s->tables.table3_cases.v[i];
        if (s->cases[c - 1].structure != PLANT_ASS_DVAS)
            return ives_err_set(err, "%s: case %d has no controller to delay",
                                WHERE("tables", "table3_cases"), c);
    }
    return 0;
}

/* Calls fn on every file the scenario names (gains, a CSV road, the
 * schedule's designs), with its key and, in a keyed list, the item's key
 * (NULL for a plain path); stops at the first that fails. */
static int scenario_each_file(const struct ives_scenario *s,
                              int (*fn)(void *user, const struct cfg_key *k, const double *item, const char *path),
                              void *user)
{
    for (size_t i = 0; i < scenario_table.count; i++) {
        const struct cfg_key *k = &scenario_table.keys[i];
        const char *field = (const char *)s + k->offset;
        if (k->type == CFG_PATH && field[0] && fn(user, k, NULL, field) < 0)
            return -1;
        if (k->type != CFG_KEYED_PATHS)
            continue;
        const struct cfg_keyed_paths *kp = (const struct cfg_keyed_paths *)(const void *)field;
        for (int j = 0; j < kp->count; j++)
            if (fn(user, k, &kp->key[j], kp->path[j]) < 0)
                return -1;
    }
    return 0;
}

/* What the callbacks of scenario_each_file share. */
struct scenario_file_ctx {
    const struct ives_scenario *s;
    uint64_t h;                /* the hash, continued over each file */
    struct ives_err *err;
};

/* A named file that exists must be a regular file: every process that loads
 * the scenario refuses /dev/zero or a FIFO at once, whether or not it reads
 * that file itself. A missing file is its loader's to report. */
static int scenario_check_file(void *user, const struct cfg_key *k, const double *item, const char *path)
{
    struct scenario_file_ctx *c = user;
    (void)item;
    if (ives_file_check_input(path, NULL, c->err) < 0)
        return ives_err_prefix(c->err, "%s: ", cfg_where(&scenario_table, c->s->origins, k->section, k->name));
    return 0;
}

/* What scenario_list_input gathers into: the inputs so far. */
struct scenario_inputs_ctx {
    struct ives_file_input *in;
    int n, max;
};

static int scenario_list_input(void *user, const struct cfg_key *k, const double *item, const char *path)
{
    struct scenario_inputs_ctx *c = user;
    if (c->n >= c->max)
        return -1;
    struct ives_file_input *f = &c->in[c->n++];
    f->path = path;
    if (item)
        snprintf(f->what, sizeof f->what, "%s.%s (%g %s)", k->section, k->name, *item, k->unit);
    else
        snprintf(f->what, sizeof f->what, "%s.%s", k->section, k->name);
    return 0;
}

int ives_scenario_inputs(const struct ives_scenario *s, struct ives_file_input *in, int max)
{
    struct scenario_inputs_ctx c = {.in = in, .max = max};
    if (s->path[0] && c.n < max)
        in[c.n++] = (struct ives_file_input){.path = s->path, .what = "scenario file"};
    /* a full list stops the walk: IVES_SCENARIO_INPUTS_MAX holds them all */
    (void)scenario_each_file(s, scenario_list_input, &c);
    return c.n;
}

/* Defaults, then the file's text (NULL: none), then the overrides. */
static int scenario_load(struct ives_scenario *s, const char *path, const char *text, size_t len,
                         const char *const *overrides, int n_overrides, struct ives_err *err)
{
    memset(s, 0, sizeof *s);
    s->origins = calloc(scenario_table.count, sizeof *s->origins);
    if (!s->origins)
        return ives_err_set(err, "scenario: out of memory");
    if (cfg_set_defaults(&scenario_table, s, s->origins, err) < 0)
        goto out_free_origins;
    if (path) {
        if (strlen(path) >= sizeof s->path) {
            ives_err_set(err, "%s: path is too long", path);
            goto out_free_origins;
        }
        memcpy(s->path, path, strlen(path) + 1);
        if ((text ? cfg_parse_text(&scenario_table, s, s->origins, path, NULL, text, len, err)
                  : cfg_parse_file(&scenario_table, s, s->origins, path, err)) < 0)
            goto out_free_origins;
    }
    for (int i = 0; i < n_overrides; i++)
        if (cfg_parse_override(&scenario_table, s, s->origins, overrides[i], err) < 0)
            goto out_free_origins;
    if (scenario_cross_check(s, err) < 0)
        goto out_free_origins;
    struct scenario_file_ctx cc = {.s = s, .err = err};
    if (scenario_each_file(s, scenario_check_file, &cc) < 0)
        goto out_free_origins;
    return 0;

out_free_origins:
    free(s->origins);
    s->origins = NULL;
    return -1;
}

int ives_scenario_load(struct ives_scenario *s, const char *path,
                       const char *const *overrides, int n_overrides, struct ives_err *err)
{
    return scenario_load(s, path, NULL, 0, overrides, n_overrides, err);
}

int ives_scenario_load_text(struct ives_scenario *s, const char *name, const char *text, size_t len,
                            const char *const *overrides, int n_overrides, struct ives_err *err)
{
    return scenario_load(s, name, text, len, overrides, n_overrides, err);
}

void ives_scenario_free(struct ives_scenario *s)
{
    free(s->origins);
    s->origins = NULL;
}

static int add_run(struct ives_run_spec *runs, int *n, int max_runs, const struct ives_scenario *s,
                   int case_no, double tau_ms, bool uemf, struct ives_err *err)
{
    for (int i = 0; i < *n; i++)
        if (runs[i].case_no == case_no && runs[i].tau_ms == tau_ms && runs[i].uemf == uemf)
            return 0;
    if (*n >= max_runs)
        return ives_err_set(err, "scenario: more than %d runs", max_runs);
    struct ives_run_spec *r = &runs[(*n)++];
    memset(r, 0, sizeof *r);
    r->case_no = case_no;
    r->structure = s->cases[case_no - 1].structure;
    memcpy(r->gains, s->cases[case_no - 1].gains, sizeof r->gains);
    r->tau_ms = r->structure == PLANT_ASS_DVAS ? tau_ms : 0.0;
    r->uemf = uemf;
    return 0;
}

/* Whether case c is in Table 2, Table 3 or Fig. 9. */
static bool scenario_case_runs(const struct ives_scenario *s, int c)
{
    for (int i = 0; i < s->tables.table2_cases.count; i++)
        if (s->tables.table2_cases.v[i] == c)
            return true;
    for (int i = 0; i < s->tables.table3_cases.count; i++)
        if (s->tables.table3_cases.v[i] == c && s->tables.table3_tau_ms.count > 0)
            return true;
    return s->tables.fig9_case == c;
}

int ives_scenario_runs(const struct ives_scenario *s, struct ives_run_spec *runs, int max_runs,
                       struct ives_err *err)
{
    int n = 0;
    /* Checked here rather than at load, so that the defaults alone form a
     * valid scenario for tools that run no case (ives-srm-sweep, tests). */
    bool measured = s->controller.schedule == IVES_SCHEDULE_MEASURED, scheduled = false;
    for (int c = 0; c < IVES_NCASES; c++) {
        char sec[16];
        snprintf(sec, sizeof sec, "case%d", c + 1);
        if (s->cases[c].structure != PLANT_ASS_DVAS || s->cases[c].gains[0] != '\0')
            continue;
        if (!measured)
            return ives_err_set(err, "%s: an ass_dvas case needs a gains file (or controller.schedule = "
                                "measured, which schedules the cases without one)", WHERE(sec, "gains"));
        scheduled |= scenario_case_runs(s, c + 1);
    }
    if (measured && !scheduled)
        return ives_err_set(err, "%s: no ass_dvas case that runs is without its own gains file, so none "
                            "would use controller.gains_schedule", WHERE("controller", "schedule"));
    for (int i = 0; i < s->tables.table2_cases.count; i++) {
        int c = s->tables.table2_cases.v[i];
        double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
        if (add_run(runs, &n, max_runs, s, c, tau, s->run.uemf, err) < 0)
            return -1;
    }
    for (int i = 0; i < s->tables.table3_cases.count; i++)
        for (int j = 0; j < s->tables.table3_tau_ms.count; j++)
            if (add_run(runs, &n, max_runs, s, s->tables.table3_cases.v[i],
                        s->tables.table3_tau_ms.v[j], s->run.uemf, err) < 0)
                return -1;
    if (s->tables.fig9_case > 0) {
        int c = s->tables.fig9_case;
        double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
        if (add_run(runs, &n, max_runs, s, c, tau, true, err) < 0 ||
            add_run(runs, &n, max_runs, s, c, tau, false, err) < 0)
            return -1;
    }
    return n;
}

/* FNV-1a 64 over len bytes, continuing from h. */
#define SCENARIO_FNV1A64_INIT 1469598103934665603ULL
static uint64_t scenario_fnv1a64(uint64_t h, const void *data, size_t len)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < len; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

/* The parameters the eq. 23/27 design model and the synthesis model's
 * linearised contact are built from, as text, hashed
 * with FNV-1a 64: a gains file records the hash of the plant it was designed for. */
void ives_plant_hash(const struct ives_scenario *s, char out[IVES_PLANT_HASH_LEN])
{
    const struct plant_params *p = &s->plant;
    const struct { const char *key; double v; } vals[] = {
        {"plant.m_s", p->m_s}, {"plant.m_mr", p->m_mr}, {"plant.m_ms", p->m_ms}, {"plant.m_ax", p->m_ax},
        {"plant.m_t", p->m_t}, {"plant.k_s", p->k_s}, {"plant.c_s", p->c_s}, {"plant.k_b", p->k_b},
        {"plant.k_d", p->k_d}, {"plant.c_d", p->c_d}, {"plant.k_t", p->k_t}, {"plant.c_t", p->c_t},
        {"controller.u_max_n", s->controller.u_max_n}, {"controller.z1_max_m", s->controller.z1_max_m},
        {"controller.z2_max_m", s->controller.z2_max_m},
        /* the synthesis model's contact comes from the tyre at the set speed */
        {"run.speed_mps", s->run.speed_mps}, {"wheel.r_t", s->wheel.r_t},
        {"tire.model", (double)s->tire.model}, {"tire.q_v1", s->tire.q_v1}, {"tire.q_v2", s->tire.q_v2},
        {"tire.q_fz1", s->tire.q_fz1}, {"tire.q_fz2", s->tire.q_fz2}, {"tire.n_tr", (double)s->tire.n_tr},
        {"tire.sigma_c_m", s->tire.sigma_c_m}, {"tire.k_trd", s->tire.k_trd}, {"tire.c_trd", s->tire.c_trd},
        {"tire.damping_ramp_m", s->tire.damping_ramp_m},
    };
    uint64_t h = SCENARIO_FNV1A64_INIT;
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        char text[96];
        int n = snprintf(text, sizeof text, "%s=%.17g;", vals[i].key, vals[i].v);
        h = scenario_fnv1a64(h, text, n < (int)sizeof text ? (size_t)n : sizeof text - 1);
    }
    snprintf(out, IVES_PLANT_HASH_LEN, "fnv1a64:%016llx", (unsigned long long)h);
}

/* h continued over the bytes of a named file. A missing file adds nothing
 * (its loader reports it); one that is not a regular file, or too large for
 * any loader, is refused here too, so that no process reads it forever. */
static int scenario_hash_file(void *user, const struct cfg_key *k, const double *item, const char *path)
{
    struct scenario_file_ctx *c = user;
    (void)item;
    const char *key = cfg_where(&scenario_table, c->s->origins, k->section, k->name);
    if (access(path, F_OK) != 0 && errno == ENOENT)
        return 0;
    int fd = ives_file_open_input(path, NULL, IVES_FILE_INPUT_MAX, c->err);
    if (fd < 0)
        return ives_err_prefix(c->err, "%s: ", key);
    char buf[4096];
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
        if (n > 0)
            c->h = scenario_fnv1a64(c->h, buf, (size_t)n);
    close(fd);
    return n < 0 ? ives_err_set(c->err, "%s: %s: cannot read: %s", key, path, strerror(errno)) : 0;
}

int ives_scenario_hash(const struct ives_scenario *s, uint64_t *out, struct ives_err *err)
{
    /* The effective values, as ives-sim --print-scenario prints them, without
     * where each came from: two processes agree when their values agree. */
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    if (!fp)
        return ives_err_set(err, "scenario hash: out of memory");
    cfg_dump(ives_scenario_table(), s, NULL, fp);
    if (fclose(fp) != 0) {
        free(text);
        return ives_err_set(err, "scenario hash: out of memory");
    }
    uint64_t h = scenario_fnv1a64(SCENARIO_FNV1A64_INIT, text, len);
    free(text);
    /* and what the files it names hold (gains, a CSV road): regenerating
     * the gains between two process starts must not go unnoticed */
    struct scenario_file_ctx hc = {.s = s, .h = h, .err = err};
    if (scenario_each_file(s, scenario_hash_file, &hc) < 0)
        return -1;
    h = hc.h;
    *out = h;
    return 0;
}
