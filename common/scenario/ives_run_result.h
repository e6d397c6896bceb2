/*
 * ives_run_result: what one run of a scenario produced, whoever ran it (the
 * reference runner in one process, or the lab's recorder from the
 * plant_state topic). The records stream through it in time order: each is
 * written to the run's CSV time series (when an --out folder is being
 * written), and the RMS values of Tables 2 and 3 accumulate over the
 * scenario's RMS window in one pass. Only the window's SMA and ECC stay in
 * memory, for their spectrum, and at most IVES_SPECTRUM_SEGMENT samples of
 * them: a window longer than that gets the average of the spectra of its
 * whole segments (Welch's method with rectangular, non-overlapping
 * segments), so that a long run costs no more memory than a short one.
 * Units: m/s^2 (SMA), m (ECC, RS, TD), N, s.
 */
#ifndef IVES_RUN_RESULT_H
#define IVES_RUN_RESULT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "ives_err.h"
#include "ives_hist.h"
#include "ives_params.h"
#include "ives_scenario.h"
#include "ives_signals.h"
#include "ives_wk.h"

struct ives_rms {
    double sma;   /* m/s^2 */
    double sma_wk; /* the SMA weighted by ISO 2631-1 W_k (common/ives_wk.h), m/s^2 */
    double ecc;   /* m */
    double rs;    /* m */
    double td;    /* m */
};

/* The largest magnitudes over the whole run (eq. 24's constraints). */
struct ives_peaks {
    double rs;    /* max |z_s - z_ax|, m */
    double td;    /* max |z_ax - z_t|, m */
    double u;     /* max |u|, N */
};

/*
 * A real-time run's account (run.mode = realtime), gathered by the recorder
 * from every service's statistics: per link, what its consumers saw (counts,
 * and the latency from the sample's wall stamp to its hand-over: the DDS path
 * plus what is injected); per service, its pacing; and the loop delays the
 * plant measured. Latencies in ns.
 */
#define IVES_RT_MAX_SERVICES 8

struct ives_rt_link {
    char name[32];                 /* the topic */
    char publisher[16];
    int consumers;                 /* services that reported it as an input */
    uint64_t published;            /* samples its publisher wrote in the run */
    uint64_t received, lost, injected_lost, stale, reordered; /* summed over its consumers */
    uint64_t deadline_misses;      /* of its publisher */
    uint64_t recorder_lost;         /* sequence numbers the recorder's copy never had */
    struct ives_hist release;      /* at the consumers: hand-over minus the wall stamp */
    struct ives_hist arrival;      /* at the consumers: arrival minus the wall stamp (the DDS part) */
};

/* One consumer's use of a link: its stale uses, and on a physics link (a
 * coupling inside the car) its physics outages. */
#define IVES_RT_MAX_USES 12

struct ives_rt_use {
    char topic[32];
    char publisher[16], consumer[16];
    bool physics;
    uint64_t stale;                /* uses past the staleness bound */
    uint32_t outages;              /* physics outages */
    double outage_start_s;         /* the longest: its start, simulation time, s (-1: none) */
    double outage_s;               /* its length, s */
    double outage_total_s;         /* all of them, s */
};

struct ives_rt_service {
    char name[16];
    uint64_t slots, misses, skipped; /* periods run, overrun, skipped: the run has slots + skipped */
    int64_t overrun_max_ns, overrun_total_ns;
    struct ives_hist wake;         /* wake-up time minus the period's start */
    char sched[96];
};

/* A process's clock against the lab's, the plant's host's (docs/deploying.md, "Clocks"). */
struct ives_rt_clock {
    char name[16];                 /* the service */
    bool reference;                /* the plant: its clock is the lab's */
    double offset_ms;              /* its host's clock minus the plant's, applied to its stamps */
    double uncertainty_ms;         /* the error bound of that estimate */
    uint32_t probes;               /* estimates during the run */
    double drift_ms;               /* their largest distance from the applied one */
};

/* Real time: the passive outages of the plant (no fresh command for 3
 * controller periods: u = 0): the first IVES_RT_OUTAGES_MAX - 1 of a run
 * and its latest are kept, those between counted only. */
#define IVES_RT_OUTAGES_MAX 16

struct ives_rt_outage {
    double start_s;                /* simulation time, s */
    double end_s;                  /* when control resumed, s; < 0: it lasted to the run's end */
};

struct ives_rt_result {
    double duration_s;
    double injected_control_ms;    /* the fixed delay injected on the control link, tau included */
    struct ives_hist tau;          /* the plant's tau_real, every step */
    struct ives_hist tau_sched;    /* a delay-scheduled controller: the extra delay of its gain, every period */
    struct ives_rt_link link[IVES_NLINKS];
    int n_services;
    struct ives_rt_service service[IVES_RT_MAX_SERVICES];
    int n_clocks;
    struct ives_rt_clock clock[IVES_RT_MAX_SERVICES + 1]; /* the services', and the recorder's */
    bool clocks_uncertain;         /* one beyond realtime.max_clock_uncertainty_ms: latency uncorrected */
    int n_uses;
    struct ives_rt_use use[IVES_RT_MAX_USES];
    uint64_t commands_stale;       /* commands the plant refused as older than their bound */
    uint32_t outages;              /* passive outages the plant reported */
    double passive_s;              /* simulation time it ran passive in all, s */
    int n_windows;                 /* the outages kept, in order; the last is the latest */
    struct ives_rt_outage window[IVES_RT_OUTAGES_MAX];
    bool controller_lost;          /* the controller was lost: no statistics from it */
};

/* The longest stretch of the RMS window transformed at once: 2^17 records,
 * 13.1 s at the default 100 us. */
#define IVES_SPECTRUM_SEGMENT (1 << 17)

struct ives_run_result {
    struct ives_run_spec spec;
    char controller[CONTROLLER_NAME_MAX]; /* gains name or "none" */
    struct ives_rms rms;
    double u_max_abs;                    /* max |u| in the RMS window, N */
    struct ives_peaks peak;
    double saturated;                    /* share of the run's records with |u| at u_max, 1 */
    uint64_t commands_applied;           /* control commands the plant applied, each sample once */
    uint64_t commands_clamped;           /* of them, beyond +-u_max and clamped by the plant */
    size_t n_rec;                        /* records taken */
    size_t n_window;                     /* of them in the RMS window */
    /* while the run goes, between _begin and _end */
    double window_lo_s, window_hi_s;     /* the RMS window, with half a sample of slack */
    double substep_s;                    /* record spacing (the spectrum's sample time) */
    double sum_sq[5];                    /* SMA, ECC, RS, TD, W_k SMA squared, summed in time order */
    struct ives_wk_filter wk;            /* W_k over every record from the run's start */
    size_t n_saturated;                  /* records with |u| at u_max (the whole run) */
    double u_max_n;                      /* controller.u_max_n */
    double *win_sma, *win_ecc;           /* the window's records (of the current segment), for the spectrum */
    size_t win_cap;
    size_t win_fill;                     /* records in the buffers */
    size_t segment;                      /* 0: the whole window at once; else the segment length */
    double *seg_power;                   /* segments: their summed squared amplitudes, SMA then ECC */
    size_t n_segments;
    double t_last_s;
    FILE *csv;                           /* the run's time series, NULL when none is written */
    char dir[CFG_PATH_MAX];              /* where its files go ("" for none) */
    struct ives_rt_result *rt;           /* real time: the run's account (NULL in lockstep) */
};

/* The file-name stem of a run, e.g. "case4_tau15ms_uemfon". */
void ives_run_result_stem(const struct ives_run_result *r, char *buf, size_t len);

/* Starts a run: names it (spec, and the controller; NULL for "none") and,
 * when dir is not NULL, opens dir/<stem>.csv for its time series. */
int ives_run_result_begin(struct ives_run_result *res, const struct ives_scenario *s,
                          const struct ives_run_spec *spec, const char *controller, const char *dir,
                          struct ives_err *err);

/* Takes n records, in time order (a record earlier than the last is an
 * error). */
int ives_run_result_append(struct ives_run_result *res, const struct ives_plant_record *rec, size_t n,
                           struct ives_err *err);

/* The plant's account of the run's commands, cumulative up to a state's
 * stamp (every state may bring one): the counts, and in real time
 * (res->rt) the passive outages. */
void ives_run_result_actuation(struct ives_run_result *res, const struct ives_actuation *a);

/* Ends the run: the RMS values and u_max_abs over the window (an empty
 * window is an error), the spectrum file dir/<stem>_spectrum.csv, and the
 * time series closed. Frees what the run held; rms, peaks, counts and the
 * real-time account stay. */
int ives_run_result_end(struct ives_run_result *res, struct ives_err *err);

/* A real-time account for the run, empty (res->rt; fails only when out of memory). */
int ives_run_result_rt(struct ives_run_result *res);

/* The index of the run's longest physics outage in rt->use, -1: none. */
int ives_rt_longest_outage(const struct ives_rt_result *rt);

/* The share of its periods a service missed: overran or skipped, %. */
double ives_rt_miss_pct(const struct ives_rt_service *v);
/* Whether it kept real time: missed no more than realtime.max_miss_pct. */
bool ives_rt_kept_time(const struct ives_scenario *s, const struct ives_rt_service *v);

/* Appends to why ("; " after what it holds) why real-time runs cannot be
 * trusted; nothing when they can, or in lockstep: a physics outage (a
 * coupling inside the car went stale for more than
 * realtime.max_stale_periods), or a process that missed more than
 * realtime.max_miss_pct of its periods ("the machine could not keep real
 * time"). Each names the run, the link or the process, and the figures. */
void ives_rt_distrust(const struct ives_scenario *s, const struct ives_run_result *runs, int n_runs, char *why,
                      size_t size);

/* Frees everything a run holds, ended or not (an unfinished time series is
 * closed as it stands). */
void ives_run_result_free(struct ives_run_result *res);

#endif
