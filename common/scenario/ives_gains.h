/*
 * ives_gains: the controller gains files (eq. 29's K), read once before any
 * run: the paper's published K_c and K_t (deploy/gains/paper-*.json) and the
 * project's own designs (ives-synth). Units: K in N/(m/s) on the five
 * velocities and N/m on the four deflections of the eq. 22 state.
 */
#ifndef IVES_GAINS_H
#define IVES_GAINS_H

#include "ives_err.h"
#include "ives_params.h"
#include "ives_scenario.h"

#define IVES_GAINS_FILE_MAX (1024 * 1024) /* bytes; larger gains files are refused */

/* Reads a gains JSON file (see also the keys written by ives-synth: plant_hash,
 * eta, rho and a "solver" object with status, status_text, rel_gap,
 * primal_obj, dual_obj, name): {"name": str, "K": [9 numbers], "gamma": num?,
 * "tau_max_ms": num?, "source": str?}. Unknown or repeated keys, a K of the
 * wrong length, non-finite numbers, gamma <= 0, tau_max_ms < 0, an empty name
 * and files over IVES_GAINS_FILE_MAX bytes are errors naming the file and
 * key. "source" is checked to be a string and not kept. *g is written only
 * on success. */
int ives_gains_load(const char *path, struct controller_gains *g, struct ives_err *err);

/* The same from len bytes of text in memory (path names it in messages).
 * The file itself must be a regular file (ives_file.h): a FIFO or a device
 * is refused before it is read. */
int ives_gains_parse_text(const char *path, const char *text, size_t len, struct controller_gains *g,
                          struct ives_err *err);

/* Reads the gains file of every case that has one, once, before any run,
 * and refuses a file designed for another plant (its plant_hash is not
 * this scenario's ives_plant_hash). gains[c - 1] is case c's. With
 * controller.schedule = measured, an ass_dvas case without a gains file
 * gets the scheduled controller "scheduled": every design of
 * controller.gains_schedule, under its delay (n_schedule > 0). */
int ives_gains_load_cases(const struct ives_scenario *s, struct controller_gains gains[IVES_NCASES],
                          struct ives_err *err);

#endif
