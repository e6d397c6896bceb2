/*
 * road_model: road elevation profiles for the tyre (paper eq. 11).
 *
 * ISO 8608 classes A..H: G_d(n) = G_d(n0) (n / n0)^-2, n0 = 0.1 cycle/m.
 * The profile is built in space by harmonic superposition,
 *   z(x) = sum_k sqrt(2 G_d(n_k) dn) sin(2 pi n_k x + phi_k),
 * which is eq. 11 written in spatial frequency (G_q(f) = G_d(n)/v, f = n v).
 * The sum is sampled once on a grid of spacing dx_m over the run's range and
 * read back by interpolation, so any position can be queried cheaply.
 * Other profiles: sine (amplitude, frequency in time at the set speed),
 * bump (half-sine), csv (distance, elevation, replayed with linear
 * interpolation). Units: m, cycle/m, m^3 (PSD).
 */
#ifndef ROAD_MODEL_H
#define ROAD_MODEL_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_file.h"
#include "ives_params.h"
#include "ives_signals.h"


struct road_model;

/* G_d(n0) of ISO 8608 class (0 = A ... 7 = H), geometric mean, m^3. */
double road_iso_gd0(int iso_class);
/* G_d(n) of that class, m^3. */
double road_iso_psd(int iso_class, double n_cpm);

/* Variance of the ISO band [n_min, n_max] of that class, the integral of G_d:
 * G_d(n0) n0^2 (1/n_min - 1/n_max), m^2. */
double road_iso_band_variance(int iso_class, double n_min_cpm, double n_max_cpm);


/* Builds the profile for positions x_min_m .. x_max_m. speed_mps is the set
 * speed (used by the sine profile). csv paths are opened as given. */
int road_model_create(struct road_model **out, const struct road_params *p,
                      double speed_mps, double x_min_m, double x_max_m,
                      struct ives_err *err);
void road_model_free(struct road_model *m);

/* A csv file must be a regular file (a FIFO or a device is refused before
 * anything is read) of at most this many bytes: about 3 million rows. */
#define ROAD_CSV_FILE_MAX IVES_FILE_INPUT_MAX

/* The same as road_model_create for a csv profile, with the file's text
 * given in memory (len bytes; p->csv_path only names it in messages). */
int road_model_create_csv_text(struct road_model **out, const struct road_params *p, double speed_mps,
                               double x_min_m, double x_max_m, const char *text, size_t len,
                               struct ives_err *err);

/* Elevation at x (any x inside the built range), m, levelled so that
 * z_r(0) = 0 (the start position). Fails outside the range. */
int road_elevation(const struct road_model *m, double x_m, double *z_m, struct ives_err *err);

/* The constant subtracted by that levelling: the profile's own value at 0, m. */
double road_level_offset(const struct road_model *m);

/* Harmonic k (0 .. harmonics-1) of an iso profile: spatial frequency n_k,
 * amplitude sqrt(2 G_d(n_k) dn) and phase phi_k, so that callers (and tests)
 * can evaluate eq. 11 independently. Fails for other profiles. */
int road_iso_harmonic(const struct road_model *m, int k, double *n_cpm,
                      double *amplitude_m, double *phase_rad, struct ives_err *err);

/*
 * The road's exchange step: a window of samples on the road grid covering
 * [x - window_back_m, x + v * lookahead_s + window_ahead_m], stamped t_ns.
 * lookahead_s is set by the exchange scheme (docs/architecture.md).
 */
int road_fill_window(const struct road_model *m, double x_m, double v_mps,
                     double lookahead_s, int64_t t_ns,
                     struct ives_road_window *out, struct ives_err *err);

#endif
