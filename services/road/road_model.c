/*
 * road_model: road elevation z_r(x) for the tyre (paper eq. 11, ISO 8608).
 *
 * iso:  z(x) = sum_{k=1..M} sqrt(2 G_d(n_k) dn) sin(2 pi n_k x + phi_k),
 *       G_d(n) = G_d(n0) (n/n0)^-2, n0 = 0.1 cycle/m, dn = (n_max - n_min)/M,
 *       n_k = n_min + (k - 1/2) dn, phi_k uniform in [0, 2 pi).
 *       This is eq. 11 with G_q(f) = G_d(n)/v and f = n v: sqrt(2 G_q(f) df)
 *       = sqrt(2 G_d(n) dn) and 2 pi f t = 2 pi n x at x = v t. It is written
 *       in space so that the tyre can read the profile over its contact patch
 *       (eq. 15-17 need z at several x at once), and so that the profile does
 *       not change when the speed does.
 *       The sum is sampled once on a grid of spacing dx and read back with
 *       Catmull-Rom cubic interpolation.
 * sine: z(x) = A sin(2 pi f x / v_set).
 * bump: z(x) = h sin(pi (x - x_b) / L) on [x_b, x_b + L], 0 elsewhere.
 * csv:  rows "distance_m,elevation_m", linear interpolation.
 * Units: m, cycle/m, m^3 (displacement PSD G_d), m/s.
 */
#include "road_model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_array.h"
#include "ives_file.h"
#include "ives_num.h"

#define ROAD_N0_CPM 0.1
#define ROAD_ISO_CLASSES 8
/* Samples added beyond each end of the requested range: Catmull-Rom reads one
 * sample before and two after the interval, and a little slack keeps the
 * range ends away from the grid ends after rounding. */
#define ROAD_GRID_MARGIN 3
/* The rotation recurrence is restarted from exact sin/cos this often, which
 * bounds its round-off growth to ~1000 eps of the amplitude. */
#define ROAD_RESEED_SAMPLES 1000
/* Harmonics are processed in groups of this size (padded with zero-amplitude
 * harmonics) so that the inner loop has independent accumulators. */
#define ROAD_LANES 4
/* Memory guards: 5e7 samples is 400 MB; M beyond 1e6 buys nothing. */
#define ROAD_GRID_MAX 50000000LL
#define ROAD_HARMONICS_MAX 1000000
#define ROAD_CSV_TOKEN 48

struct road_model {
    struct road_params p;
    double speed_mps;
    double x_min_m;
    double x_max_m;
    /* iso */
    int harm_count;
    double *harm_n_cpm;
    double *harm_amp_m;
    double *harm_phase_rad;
    long long grid_i0;      /* grid sample j sits at (grid_i0 + j) * dx_m */
    long long grid_count;
    double *grid_z_m;
    double level_m;        /* raw elevation at x = 0, subtracted from every read, m */
    /* csv */
    long long csv_count;
    double *csv_x_m;
    double *csv_z_m;
};

/* ---------- deterministic phases: xoshiro256** seeded by splitmix64 ---------- */

/* splitmix64 (Steele, Lea, Flood 2014; reference code by S. Vigna). */
static uint64_t road_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

struct road_xoshiro {
    uint64_t s[4];
};

static uint64_t road_rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

/* xoshiro256** 1.0 (Blackman, Vigna 2018). */
static uint64_t road_xoshiro_next(struct road_xoshiro *g)
{
    uint64_t *s = g->s;
    uint64_t result = road_rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = road_rotl(s[3], 45);
    return result;
}

static void road_xoshiro_seed(struct road_xoshiro *g, int seed)
{
    uint64_t sm = (uint64_t)(int64_t)seed;
    for (int i = 0; i < 4; i++)
        g->s[i] = road_splitmix64(&sm);
}

/* Uniform in [0, 2 pi): the top 53 bits give a double in [0, 1) exactly. */
static double road_phase(struct road_xoshiro *g)
{
    double u = (double)(road_xoshiro_next(g) >> 11) * 0x1.0p-53;
    double phi = u * (2.0 * M_PI);
    return phi < 2.0 * M_PI ? phi : 0.0;
}

/* ---------- ISO 8608 ---------- */

double road_iso_gd0(int iso_class)
{
    if (iso_class < 0 || iso_class >= ROAD_ISO_CLASSES)
        return NAN;
    /* Class A is 16e-6 m^3 and each class is 4 times the one before. */
    return 16e-6 * ldexp(1.0, 2 * iso_class);
}

double road_iso_psd(int iso_class, double n_cpm)
{
    if (!(n_cpm > 0.0))
        return NAN;
    double r = n_cpm / ROAD_N0_CPM;
    return road_iso_gd0(iso_class) / (r * r);
}

double road_iso_band_variance(int iso_class, double n_min_cpm, double n_max_cpm)
{
    if (!(n_min_cpm > 0.0) || !(n_max_cpm > n_min_cpm))
        return NAN;
    return road_iso_gd0(iso_class) * ROAD_N0_CPM * ROAD_N0_CPM *
           (1.0 / n_min_cpm - 1.0 / n_max_cpm);
}

/* ---------- parameter checks ---------- */

static int road_check_finite(const char *key, double v, struct ives_err *err)
{
    if (!ives_finite(v))
        return ives_err_set(err, "%s must be a finite number, got %g", key, v);
    return 0;
}

static int road_check_params(const struct road_params *p, double speed_mps,
                             double x_min_m, double x_max_m, struct ives_err *err)
{
    if (road_check_finite("run.speed_mps (the road's set speed)", speed_mps, err) < 0 ||
        road_check_finite("road range start x_min", x_min_m, err) < 0 ||
        road_check_finite("road range end x_max", x_max_m, err) < 0 ||
        road_check_finite("road.dx_m", p->dx_m, err) < 0 ||
        road_check_finite("road.window_back_m", p->window_back_m, err) < 0 ||
        road_check_finite("road.window_ahead_m", p->window_ahead_m, err) < 0)
        return -1;
    if (!(x_max_m > x_min_m))
        return ives_err_set(err, "road range is empty: x_max %g m is not greater than x_min %g m",
                            x_max_m, x_min_m);
    if (!(p->dx_m > 0.0))
        return ives_err_set(err, "road.dx_m must be > 0 m, got %g", p->dx_m);
    if (fabs(x_min_m) / p->dx_m > 1e15 || fabs(x_max_m) / p->dx_m > 1e15)
        return ives_err_set(err, "road range [%g, %g] m is too large for road.dx_m %g m",
                            x_min_m, x_max_m, p->dx_m);
    if (p->window_back_m < 0.0)
        return ives_err_set(err, "road.window_back_m must be >= 0 m, got %g", p->window_back_m);
    if (p->window_ahead_m < 0.0)
        return ives_err_set(err, "road.window_ahead_m must be >= 0 m, got %g", p->window_ahead_m);

    switch (p->profile) {
    case ROAD_PROFILE_ISO:
        if (p->iso_class < 0 || p->iso_class >= ROAD_ISO_CLASSES)
            return ives_err_set(err, "road.iso_class must be 0..7 (A..H), got %d", p->iso_class);
        if (road_check_finite("road.n_min_cpm", p->n_min_cpm, err) < 0 ||
            road_check_finite("road.n_max_cpm", p->n_max_cpm, err) < 0)
            return -1;
        if (!(p->n_min_cpm > 0.0))
            return ives_err_set(err, "road.n_min_cpm must be > 0 cycle/m, got %g", p->n_min_cpm);
        if (!(p->n_max_cpm > p->n_min_cpm))
            return ives_err_set(err,
                "road.n_max_cpm (%g cycle/m) must be greater than road.n_min_cpm (%g cycle/m)",
                p->n_max_cpm, p->n_min_cpm);
        if (p->harmonics < 1 || p->harmonics > ROAD_HARMONICS_MAX)
            return ives_err_set(err, "road.harmonics must be 1..%d, got %d",
                                ROAD_HARMONICS_MAX, p->harmonics);
        if (!(p->n_max_cpm * p->dx_m < 0.5))
            return ives_err_set(err,
                "road.dx_m %g m cannot represent road.n_max_cpm %g cycle/m: "
                "the grid needs dx < 1/(2 n_max) = %g m", p->dx_m, p->n_max_cpm,
                0.5 / p->n_max_cpm);
        break;
    case ROAD_PROFILE_SINE:
        if (road_check_finite("road.sine_amplitude_m", p->sine_amplitude_m, err) < 0 ||
            road_check_finite("road.sine_frequency_hz", p->sine_frequency_hz, err) < 0)
            return -1;
        if (p->sine_frequency_hz < 0.0)
            return ives_err_set(err, "road.sine_frequency_hz must be >= 0 Hz, got %g",
                                p->sine_frequency_hz);
        if (!(speed_mps > 0.0))
            return ives_err_set(err,
                "the sine road needs a set speed > 0 m/s to turn road.sine_frequency_hz "
                "into a wavelength, got %g m/s", speed_mps);
        break;
    case ROAD_PROFILE_BUMP:
        if (road_check_finite("road.bump_height_m", p->bump_height_m, err) < 0 ||
            road_check_finite("road.bump_length_m", p->bump_length_m, err) < 0 ||
            road_check_finite("road.bump_start_m", p->bump_start_m, err) < 0)
            return -1;
        if (!(p->bump_length_m > 0.0))
            return ives_err_set(err, "road.bump_length_m must be > 0 m, got %g", p->bump_length_m);
        break;
    case ROAD_PROFILE_CSV:
        if (memchr(p->csv_path, '\0', sizeof p->csv_path) == NULL)
            return ives_err_set(err, "road.csv_path is longer than %d characters", ROAD_PATH_MAX - 1);
        if (p->csv_path[0] == '\0')
            return ives_err_set(err, "road.csv_path is empty but road.profile is csv");
        break;
    default:
        return ives_err_set(err, "road.profile %d is not one of iso, sine, bump, csv", p->profile);
    }
    return 0;
}

/* ---------- iso: harmonics and grid ---------- */

static int road_iso_build(struct road_model *m, struct ives_err *err)
{
    const struct road_params *p = &m->p;
    int count = p->harmonics;
    double dn = (p->n_max_cpm - p->n_min_cpm) / (double)count;

    m->harm_count = count;
    m->harm_n_cpm = malloc((size_t)count * sizeof *m->harm_n_cpm);
    m->harm_amp_m = malloc((size_t)count * sizeof *m->harm_amp_m);
    m->harm_phase_rad = malloc((size_t)count * sizeof *m->harm_phase_rad);
    if (!m->harm_n_cpm || !m->harm_amp_m || !m->harm_phase_rad)
        return ives_err_set(err, "road: out of memory for %d harmonics", count);

    struct road_xoshiro rng;
    road_xoshiro_seed(&rng, p->seed);
    for (int k = 0; k < count; k++) {
        double n = p->n_min_cpm + ((double)k + 0.5) * dn;
        m->harm_n_cpm[k] = n;
        m->harm_amp_m[k] = sqrt(2.0 * road_iso_psd(p->iso_class, n) * dn);
        m->harm_phase_rad[k] = road_phase(&rng);
    }

    double dx = p->dx_m;
    long long i_lo = (long long)floor(m->x_min_m / dx) - ROAD_GRID_MARGIN;
    long long i_hi = (long long)ceil(m->x_max_m / dx) + ROAD_GRID_MARGIN;
    long long n_grid = i_hi - i_lo + 1;
    if (n_grid > ROAD_GRID_MAX)
        return ives_err_set(err,
            "road range [%g, %g] m at road.dx_m %g m needs %lld samples, more than the limit %lld",
            m->x_min_m, m->x_max_m, dx, n_grid, ROAD_GRID_MAX);
    m->grid_i0 = i_lo;
    m->grid_count = n_grid;
    m->grid_z_m = malloc((size_t)n_grid * sizeof *m->grid_z_m);
    if (!m->grid_z_m)
        return ives_err_set(err, "road: out of memory for %lld grid samples", n_grid);

    /* Rotation recurrence per harmonic, kept as amplitude-scaled (a sin, a cos):
     * (s, c) <- (s cos d + c sin d, c cos d - s sin d), d = 2 pi n_k dx. The
     * harmonic loop is innermost so that the harmonics are independent chains
     * that the CPU can overlap; it is padded to a multiple of ROAD_LANES with
     * zero-amplitude harmonics. */
    int padded = (count + ROAD_LANES - 1) / ROAD_LANES * ROAD_LANES;
    double *buf = calloc((size_t)padded * 4, sizeof *buf);
    if (!buf)
        return ives_err_set(err, "road: out of memory for the harmonic recurrence");
    double *rs = buf;                 /* a sin(theta) */
    double *rc = buf + padded;        /* a cos(theta) */
    double *step_c = buf + 2 * padded;
    double *step_s = buf + 3 * padded;
    for (int k = 0; k < count; k++) {
        double d = 2.0 * M_PI * m->harm_n_cpm[k] * dx;
        step_c[k] = cos(d);
        step_s[k] = sin(d);
    }

    for (long long j0 = 0; j0 < n_grid; j0 += ROAD_RESEED_SAMPLES) {
        double x0 = (double)(i_lo + j0) * dx;
        for (int k = 0; k < count; k++) {
            double theta = 2.0 * M_PI * m->harm_n_cpm[k] * x0 + m->harm_phase_rad[k];
            rs[k] = m->harm_amp_m[k] * sin(theta);
            rc[k] = m->harm_amp_m[k] * cos(theta);
        }
        long long j1 = j0 + ROAD_RESEED_SAMPLES < n_grid ? j0 + ROAD_RESEED_SAMPLES : n_grid;
        for (long long j = j0; j < j1; j++) {
            double acc[ROAD_LANES] = {0.0};
            for (int k = 0; k < padded; k += ROAD_LANES) {
                for (int q = 0; q < ROAD_LANES; q++) {
                    double s = rs[k + q];
                    double c = rc[k + q];
                    acc[q] += s;
                    rs[k + q] = s * step_c[k + q] + c * step_s[k + q];
                    rc[k + q] = c * step_c[k + q] - s * step_s[k + q];
                }
            }
            m->grid_z_m[j] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
    }
    free(buf);
    return 0;
}

static double road_iso_eval(const struct road_model *m, double x_m)
{
    /* Index relative to the grid origin, computed from x/dx so that grid
     * points (multiples of dx) land on integers to the last bit. */
    double s = x_m / m->p.dx_m - (double)m->grid_i0;
    long long i = (long long)floor(s);
    double t = s - (double)i;
    const double *z = m->grid_z_m + i - 1;
    double p0 = z[0], p1 = z[1], p2 = z[2], p3 = z[3];
    /* Catmull-Rom: the cubic Hermite with central-difference slopes. */
    return p1 + 0.5 * t * ((p2 - p0) +
                t * ((2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) +
                t * (3.0 * (p1 - p2) + p3 - p0)));
}

/* ---------- csv ---------- */

static const char *road_skip_space(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

/* Copies at most ROAD_CSV_TOKEN-1 characters of [a, b) for messages. */
static void road_token(char *dst, const char *a, const char *b)
{
    size_t n = (size_t)(b - a);
    if (n > ROAD_CSV_TOKEN - 1)
        n = ROAD_CSV_TOKEN - 1;
    memcpy(dst, a, n);
    dst[n] = '\0';
}

/* The header's column names, the only header line a CSV road may have. */
#define ROAD_CSV_HEADER "distance_m,elevation_m"

/* Whether line is the header: its two column names, each with optional
 * spaces around it (as the numbers of a row may have). */
static int road_csv_is_header(const char *line)
{
    static const char *const names[2] = {"distance_m", "elevation_m"};
    const char *p = line;
    for (int i = 0; i < 2; i++) {
        p = road_skip_space(p);
        if (i == 1 && *p++ != ',')
            return 0;
        p = road_skip_space(p);
        if (strncmp(p, names[i], strlen(names[i])) != 0)
            return 0;
        p += strlen(names[i]);
    }
    return *road_skip_space(p) == '\0';
}

/* The reason a field that is not a decimal number is refused, into why:
 * a hexadecimal float, inf or nan named as such (strtod would take them),
 * else NULL and nothing written. */
static const char *road_csv_refused(const char *field, const char *what, char *why, size_t why_len)
{
    const char *r = ives_num_refusal(field);
    if (r) {
        char t[ROAD_CSV_TOKEN];
        road_token(t, field, field + strcspn(field, ", \t"));
        snprintf(why, why_len, "%s %s %s", what, t, r);
    }
    return r;
}

/* Parses "number , number" with optional spaces, the numbers decimal
 * (ives_num.h). On failure writes the reason into why; header_allowed: the
 * line could have been the header, and the reason says that it is not. On
 * success the tokens as written are kept in tok_x/tok_z. */
static int road_csv_parse_row(const char *line, int header_allowed, double *x, double *z,
                              char *tok_x, char *tok_z, char *why, size_t why_len)
{
    const char *a = road_skip_space(line);
    const char *end;
    if (ives_num_scan(a, &end, x) < 0) {
        char t[ROAD_CSV_TOKEN];
        road_token(t, a, a + strlen(a));
        if (road_csv_refused(a, "distance", why, why_len))
            return -1;
        if (header_allowed)
            snprintf(why, why_len, "'%s' is neither the header '" ROAD_CSV_HEADER "' (its column names) nor "
                     "a row of two numbers", t);
        else
            snprintf(why, why_len, "expected '" ROAD_CSV_HEADER "', got '%s'", t);
        return -1;
    }
    road_token(tok_x, a, end);
    const char *b = road_skip_space(end);
    if (*b != ',') {
        snprintf(why, why_len, "expected ',' after the distance %s", tok_x);
        return -1;
    }
    b = road_skip_space(b + 1);
    if (ives_num_scan(b, &end, z) < 0) {
        char t[ROAD_CSV_TOKEN];
        road_token(t, b, b + strlen(b));
        if (!road_csv_refused(b, "elevation", why, why_len))
            snprintf(why, why_len, "expected an elevation after the distance %s, got '%s'", tok_x, t);
        return -1;
    }
    road_token(tok_z, b, end);
    const char *c = road_skip_space(end);
    if (*c != '\0') {
        char t[ROAD_CSV_TOKEN];
        road_token(t, c, c + strlen(c));
        snprintf(why, why_len, "unexpected text '%s' after the elevation %s "
                 "(a row is exactly 'distance_m,elevation_m')", t, tok_z);
        return -1;
    }
    return 0;
}

/* The rows of a CSV road, from text (len bytes, text[len] == '\0'), which
 * is cut into lines in place; path names it in messages. */
static int road_csv_parse(struct road_model *m, const char *path, char *text, size_t len,
                          struct ives_err *err)
{
    size_t cap_x = 0, cap_z = 0;
    long long n = 0;
    long line_no = 0;
    int seen_header = 0;
    char prev_tok[ROAD_CSV_TOKEN] = "";

    for (size_t pos = 0; pos < len;) {
        char *line = text + pos;
        char *nl = memchr(line, '\n', len - pos);
        size_t ll = nl ? (size_t)(nl - line) : len - pos;
        pos += ll + (nl ? 1 : 0);
        line_no++;
        if (memchr(line, '\0', ll))
            return ives_err_set(err, "%s:%ld: a NUL byte: a CSV road is text", path, line_no);
        line[ll] = '\0';
        while (ll > 0 && (line[ll - 1] == '\r' || line[ll - 1] == ' ' || line[ll - 1] == '\t'))
            line[--ll] = '\0';
        const char *s = road_skip_space(line);
        if (*s == '\0' || *s == '#')
            continue;

        double x, z;
        char tok_x[ROAD_CSV_TOKEN], tok_z[ROAD_CSV_TOKEN], why[256];
        /* a header is known by its column names only: any other text is
         * an error, not a line skipped */
        if (road_csv_is_header(s)) {
            if (n > 0 || seen_header)
                return ives_err_set(err, "%s:%ld: the header '" ROAD_CSV_HEADER "' may come only once, "
                                    "before the first row", path, line_no);
            seen_header = 1;
            continue;
        }
        if (road_csv_parse_row(s, n == 0 && !seen_header, &x, &z, tok_x, tok_z, why, sizeof why) < 0)
            return ives_err_set(err, "%s:%ld: %s", path, line_no, why);
        if (!ives_finite(x))
            return ives_err_set(err, "%s:%ld: distance %s is not a finite number", path, line_no, tok_x);
        if (!ives_finite(z))
            return ives_err_set(err, "%s:%ld: elevation %s is not a finite number", path, line_no, tok_z);
        if (n > 0 && !(x > m->csv_x_m[n - 1]))
            return ives_err_set(err, "%s:%ld: distance %s is not greater than the previous %s",
                                path, line_no, tok_x, prev_tok);
        double *nx = ives_array_reserve(m->csv_x_m, &cap_x, (size_t)n + 1, sizeof *nx, 256);
        if (nx)
            m->csv_x_m = nx;
        double *nz = nx ? ives_array_reserve(m->csv_z_m, &cap_z, (size_t)n + 1, sizeof *nz, 256) : NULL;
        if (!nz)
            return ives_err_set(err, "%s:%ld: out of memory", path, line_no);
        m->csv_z_m = nz;
        m->csv_x_m[n] = x;
        m->csv_z_m[n] = z;
        n++;
        memcpy(prev_tok, tok_x, sizeof prev_tok);
    }
    m->csv_count = n;
    if (n < 2)
        return ives_err_set(err, "%s: needs at least 2 rows 'distance_m,elevation_m', found %lld", path, n);
    return 0;
}

/* The file is read whole, with a cap: a device or a FIFO is refused before
 * anything is read, and the rows cannot outgrow ROAD_CSV_FILE_MAX. */
static int road_csv_load(struct road_model *m, struct ives_err *err)
{
    char *text = NULL;
    size_t len = 0;
    if (ives_file_read_input(m->p.csv_path, "road.csv_path", ROAD_CSV_FILE_MAX, &text, &len, err) < 0)
        return -1;
    int rc = road_csv_parse(m, m->p.csv_path, text, len, err);
    free(text);
    return rc;
}

/*
 * Before the first row the road is flat at the first elevation, so a file
 * that starts at the wheel's start position still gives the window behind
 * the wheel. Past the last row there is no road: the run fails there, rather
 * than at creation, so a file needs to be only as long as the distance the
 * run actually drives.
 */
static int road_csv_eval(const struct road_model *m, double x_m, double *z_m, struct ives_err *err)
{
    if (x_m <= m->csv_x_m[0]) {
        *z_m = m->csv_z_m[0];
        return 0;
    }
    if (x_m > m->csv_x_m[m->csv_count - 1])
        return ives_err_set(err, "%s: the run needs the road at %.3f m, past its last row at %g m",
                            m->p.csv_path, x_m, m->csv_x_m[m->csv_count - 1]);
    /* Binary search for the last row with distance <= x. */
    long long lo = 0, hi = m->csv_count - 1;
    while (hi - lo > 1) {
        long long mid = lo + (hi - lo) / 2;
        if (m->csv_x_m[mid] <= x_m)
            lo = mid;
        else
            hi = mid;
    }
    double xa = m->csv_x_m[lo], xb = m->csv_x_m[hi];
    double f = (x_m - xa) / (xb - xa);
    *z_m = m->csv_z_m[lo] + f * (m->csv_z_m[hi] - m->csv_z_m[lo]);
    return 0;
}

/* ---------- public ---------- */

static int road_elevation_raw(const struct road_model *m, double x_m, double *z_m, struct ives_err *err);

/* csv_text NULL: a csv profile reads p->csv_path. */
static int road_model_build(struct road_model **out, const struct road_params *p, double speed_mps,
                            double x_min_m, double x_max_m, char *csv_text, size_t csv_len,
                            struct ives_err *err)
{
    *out = NULL;
    if (road_check_params(p, speed_mps, x_min_m, x_max_m, err) < 0)
        return -1;
    struct road_model *m = calloc(1, sizeof *m);
    if (!m)
        return ives_err_set(err, "road: out of memory");
    m->p = *p;
    m->speed_mps = speed_mps;
    m->x_min_m = x_min_m;
    m->x_max_m = x_max_m;

    if (p->profile == ROAD_PROFILE_ISO && road_iso_build(m, err) < 0)
        goto out_free_model;
    if (p->profile == ROAD_PROFILE_CSV &&
        (csv_text ? road_csv_parse(m, p->csv_path, csv_text, csv_len, err) : road_csv_load(m, err)) < 0)
        goto out_free_model;
    if (x_min_m <= 0.0 && x_max_m >= 0.0 && road_elevation_raw(m, 0.0, &m->level_m, err) < 0)
        goto out_free_model;
    *out = m;
    return 0;
out_free_model:
    road_model_free(m);
    return -1;
}

int road_model_create(struct road_model **out, const struct road_params *p,
                      double speed_mps, double x_min_m, double x_max_m,
                      struct ives_err *err)
{
    return road_model_build(out, p, speed_mps, x_min_m, x_max_m, NULL, 0, err);
}

int road_model_create_csv_text(struct road_model **out, const struct road_params *p, double speed_mps,
                               double x_min_m, double x_max_m, const char *text, size_t len,
                               struct ives_err *err)
{
    *out = NULL;
    if (p->profile != ROAD_PROFILE_CSV)
        return ives_err_set(err, "road_model_create_csv_text: road.profile is not csv");
    char *copy = malloc(len + 1);
    if (!copy)
        return ives_err_set(err, "road: out of memory");
    memcpy(copy, text, len);
    copy[len] = '\0';
    int rc = road_model_build(out, p, speed_mps, x_min_m, x_max_m, copy, len, err);
    free(copy);
    return rc;
}

void road_model_free(struct road_model *m)
{
    if (!m)
        return;
    free(m->harm_n_cpm);
    free(m->harm_amp_m);
    free(m->harm_phase_rad);
    free(m->grid_z_m);
    free(m->csv_x_m);
    free(m->csv_z_m);
    free(m);
}

static int road_elevation_raw(const struct road_model *m, double x_m, double *z_m, struct ives_err *err)
{
    if (!ives_finite(x_m))
        return ives_err_set(err, "road position must be finite, got %g", x_m);
    if (!(x_m >= m->x_min_m && x_m <= m->x_max_m))
        return ives_err_set(err,
            "road position %.6f m is outside the range [%.6f, %.6f] m the road was built for",
            x_m, m->x_min_m, m->x_max_m);
    switch (m->p.profile) {
    case ROAD_PROFILE_ISO:
        *z_m = road_iso_eval(m, x_m);
        break;
    case ROAD_PROFILE_SINE:
        *z_m = m->p.sine_amplitude_m *
               sin(2.0 * M_PI * m->p.sine_frequency_hz * x_m / m->speed_mps);
        break;
    case ROAD_PROFILE_BUMP: {
        double u = x_m - m->p.bump_start_m;
        if (u >= 0.0 && u <= m->p.bump_length_m)
            *z_m = m->p.bump_height_m * sin(M_PI * u / m->p.bump_length_m);
        else
            *z_m = 0.0;
        break;
    }
    case ROAD_PROFILE_CSV:
        return road_csv_eval(m, x_m, z_m, err);
    default:
        return ives_err_set(err, "road.profile %d is not one of iso, sine, bump, csv", m->p.profile);
    }
    return 0;
}

/*
 * Every profile is levelled so that z_r(0) = 0 at the wheel's start position.
 * The plant starts at static equilibrium on a level road; a random or
 * measured profile that starts 7 mm below the datum would otherwise throw
 * the wheel off the road at t = 0. A constant offset changes no dynamics and
 * no spectrum above 0 Hz.
 */
int road_elevation(const struct road_model *m, double x_m, double *z_m, struct ives_err *err)
{
    if (road_elevation_raw(m, x_m, z_m, err) < 0)
        return -1;
    *z_m -= m->level_m;
    return 0;
}

double road_level_offset(const struct road_model *m)
{
    return m->level_m;
}

int road_iso_harmonic(const struct road_model *m, int k, double *n_cpm,
                      double *amplitude_m, double *phase_rad, struct ives_err *err)
{
    if (m->p.profile != ROAD_PROFILE_ISO)
        return ives_err_set(err, "road: harmonics exist only for road.profile iso");
    if (k < 0 || k >= m->harm_count)
        return ives_err_set(err, "road: harmonic %d is outside 0..%d", k, m->harm_count - 1);
    *n_cpm = m->harm_n_cpm[k];
    *amplitude_m = m->harm_amp_m[k];
    *phase_rad = m->harm_phase_rad[k];
    return 0;
}

int road_fill_window(const struct road_model *m, double x_m, double v_mps,
                     double lookahead_s, int64_t t_ns,
                     struct ives_road_window *out, struct ives_err *err)
{
    if (!ives_finite(x_m))
        return ives_err_set(err, "road window: wheel position must be finite, got %g", x_m);
    if (!ives_finite(v_mps))
        return ives_err_set(err, "road window: speed must be finite, got %g", v_mps);
    if (!ives_finite(lookahead_s) || lookahead_s < 0.0)
        return ives_err_set(err, "road window: look-ahead must be finite and >= 0 s, got %g",
                            lookahead_s);
    double dx = m->p.dx_m;
    /* The wheel travels to x + v lookahead; a negative speed looks behind. */
    double x_far = x_m + v_mps * lookahead_s;
    double x_lo = fmin(x_m, x_far) - m->p.window_back_m;
    double x_hi = fmax(x_m, x_far) + m->p.window_ahead_m;
    if (fabs(x_lo) / dx > 1e15 || fabs(x_hi) / dx > 1e15)
        return ives_err_set(err, "road window [%g, %g] m is too far out for road.dx_m %g m",
                            x_lo, x_hi, dx);
    long long i_lo = (long long)floor(x_lo / dx);
    long long i_hi = (long long)ceil(x_hi / dx);
    /* x/dx can round onto the wrong side of an integer: make sure the
     * samples really enclose [x_lo, x_hi]. */
    while ((double)i_lo * dx > x_lo)
        i_lo--;
    while ((double)i_hi * dx < x_hi)
        i_hi++;
    if (i_hi < i_lo + 1)
        i_hi = i_lo + 1;
    long long count = i_hi - i_lo + 1;
    if (count > IVES_ROAD_WINDOW_MAX)
        return ives_err_set(err,
            "road window [%g, %g] m at road.dx_m %g m needs %lld samples, more than "
            "IVES_ROAD_WINDOW_MAX = %d (reduce the speed, look-ahead or window, or raise road.dx_m)",
            x_lo, x_hi, dx, count, IVES_ROAD_WINDOW_MAX);
    for (long long i = 0; i < count; i++) {
        double x = (double)(i_lo + i) * dx;
        if (road_elevation(m, x, &out->z_m[i], err) < 0)
            return ives_err_prefix(err, "road window for the wheel at %g m: ", x_m);
    }
    out->t_ns = t_ns;
    out->x0_m = (double)i_lo * dx;
    out->dx_m = dx;
    out->count = (int)count;
    return 0;
}
