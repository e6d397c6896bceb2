/*
 * test_inputs: inputs that cannot hang or mislead, and outputs that go to
 * regular files only (docs/reliability.md, "Inputs"). The scenario reader
 * reads lines of up to 4096 bytes whole (a key inside a long comment is not
 * applied, and the line numbers after it stay right), refuses a longer line
 * and a NUL byte naming the line; named inputs (scenario, gains, CSV road)
 * must be regular files under their caps, so a FIFO or /dev/zero is refused
 * at once; an output that is a symlink, a device or a FIFO is refused and
 * left as it was. Issue 14: numbers are decimal only (no hexadecimal float,
 * inf or nan), a CSV road's header is known by its column names only, no
 * output replaces an input (by device and inode), a write error names its
 * file and errno, and a failed --out removes the folder it made.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ives_file.h"
#include "ives_gains.h"
#include "ives_num.h"
#include "ives_report.h"
#include "ives_scenario.h"
#include "ives_test.h"
#include "road_model.h"

static char tmp_dir[256];

/* A scenario from text; 0 or -1 with err. */
static int load_text(struct ives_scenario *s, const char *text, size_t len, struct ives_err *err)
{
    int rc = ives_scenario_load_text(s, "t.ini", text, len, NULL, 0, err);
    if (rc == 0)
        ives_scenario_free(s);
    return rc;
}

/* "[run]\n; <n bytes of comment hiding 'speed_mps = 3'>\n" + tail. */
static char *long_comment(size_t n, const char *tail, size_t *len)
{
    const char *head = "[run]\n;";
    const char *hidden = " speed_mps = 3";
    size_t total = strlen(head) + n + 1 + strlen(tail);
    char *t = malloc(total + 1);
    if (!t)
        return NULL;
    size_t p = strlen(head);
    memcpy(t, head, p);
    memset(t + p, 'c', n);
    memcpy(t + p + n - strlen(hidden), hidden, strlen(hidden));
    p += n;
    t[p++] = '\n';
    memcpy(t + p, tail, strlen(tail) + 1);
    *len = total;
    return t;
}

static void test_long_lines(void)
{
    static struct ives_scenario s;
    struct ives_err err = {{0}, 0};
    size_t len;
    /* a comment of 4000 bytes with a key inside it: read whole, not applied */
    char *t = long_comment(3999, "duration_s = 2.0\n", &len);
    CHECK(t && ives_scenario_load_text(&s, "t.ini", t, len, NULL, 0, &err) == 0, "4000-byte comment: %s", err.msg);
    if (t && s.origins) {
        CHECK(s.run.speed_mps != 3.0, "the key inside the comment was applied");
        CHECK(s.run.duration_s == 2.0, "the line after the comment was lost");
        CHECK(strcmp(cfg_where(ives_scenario_table(), s.origins, "run", "duration_s"),
                     "t.ini:3: key 'run.duration_s'") == 0, "origin %s",
              cfg_where(ives_scenario_table(), s.origins, "run", "duration_s"));
        ives_scenario_free(&s);
    }
    free(t);
    /* ... and the next line's error names its own line */
    t = long_comment(3999, "bogus = 1\n", &len);
    CHECK(t && load_text(&s, t, len, &err) < 0 && strstr(err.msg, "t.ini:3: key 'run.bogus': unknown key"),
          "error after a long comment: %s", err.msg);
    free(t);
    /* 4096 bytes is the longest line; one more is refused, naming it */
    const size_t comments[] = {4095, 4096, 4999};
    for (size_t i = 0; i < sizeof comments / sizeof comments[0]; i++) {
        const bool fits = comments[i] < 4096;
        t = long_comment(comments[i], "", &len);
        int rc = t ? load_text(&s, t, len, &err) : -1;
        CHECK(t && (fits ? rc == 0 : rc < 0 && strstr(err.msg, "t.ini:2: line longer than 4096")),
              "a %zu-byte line: %s", comments[i] + 1, rc == 0 ? "read" : err.msg);
        free(t);
    }
    /* a value longer than a value can be is refused, not cut */
    char big[3000];
    int n = snprintf(big, sizeof big, "[tables]\ntable3_tau_ms = 0");
    while (n < 2000)
        n += snprintf(big + n, sizeof big - (size_t)n, ", 0");
    big[n++] = '\n';
    CHECK(load_text(&s, big, (size_t)n, &err) < 0 && strstr(err.msg, "t.ini:2: key 'tables.table3_tau_ms': "
                                                                     "value is longer than"),
          "a long list: %s", err.msg);
}

static void test_nul_and_syntax(void)
{
    static struct ives_scenario s;
    struct ives_err err = {{0}, 0};
    static const char nul[] = "[run]\nduration_s = 1.0\nspeed_mps = 2\0 0\n";
    CHECK(load_text(&s, nul, sizeof nul - 1, &err) < 0 && strstr(err.msg, "t.ini:3: a NUL byte at column 14"),
          "NUL byte: %s", err.msg);
    /* the syntax the shipped scenarios use: BOM, CRLF, ':' and inline comments, list continuation */
    static const char ok[] = "\xEF\xBB\xBF; c\r\n[run]\r\nduration_s: 2.5 ; s\r\n# c\r\n[tables]\r\n"
                             "table3_tau_ms = 0, 15,\r\n    30 ; ms\r\n\r\n";
    int rc = ives_scenario_load_text(&s, "t.ini", ok, sizeof ok - 1, NULL, 0, &err);
    CHECK(rc == 0, "accepted syntax: %s", err.msg);
    if (rc == 0) {
        CHECK(s.run.duration_s == 2.5, "duration %g", s.run.duration_s);
        CHECK(s.tables.table3_tau_ms.count == 3 && s.tables.table3_tau_ms.v[2] == 30.0, "the continued list");
        ives_scenario_free(&s);
    }
}

/* Opens within the test's time: a FIFO without a writer would block a
 * plain open(2) for ever, so the test itself relies on O_NONBLOCK. */
static void test_named_inputs(void)
{
    struct ives_err err = {{0}, 0};
    char fifo[300], big[300], reg[300];
    snprintf(fifo, sizeof fifo, "%s/fifo", tmp_dir);
    snprintf(big, sizeof big, "%s/big", tmp_dir);
    snprintf(reg, sizeof reg, "%s/reg", tmp_dir);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo: %s", strerror(errno));
    char *text = NULL;
    size_t len = 0;
    CHECK(ives_file_read_input(fifo, "gains file", 1024, &text, &len, &err) < 0 &&
          strstr(err.msg, "gains file is a FIFO, not a regular file"), "FIFO: %s", err.msg);
    CHECK(ives_file_read_input("/dev/zero", NULL, 1024, &text, &len, &err) < 0 &&
          strstr(err.msg, "/dev/zero: is a character device"), "/dev/zero: %s", err.msg);
    CHECK(ives_file_read_input(tmp_dir, NULL, 1024, &text, &len, &err) < 0 && strstr(err.msg, "is a folder"),
          "folder: %s", err.msg);
    ives_test_write_file(reg, "abc", 3);
    CHECK(ives_file_read_input(reg, NULL, 3, &text, &len, &err) == 0 && len == 3 && strcmp(text, "abc") == 0,
          "a file at its cap: %s", err.msg);
    free(text);
    CHECK(ives_file_read_input(reg, NULL, 2, &text, &len, &err) < 0 && strstr(err.msg, "larger than 2 bytes"),
          "a file over its cap: %s", err.msg);
    /* a sparse file larger than the CSV road's cap is refused before it is read */
    int fd = open(big, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    CHECK(fd >= 0 && ftruncate(fd, (off_t)ROAD_CSV_FILE_MAX + 1) == 0, "sparse file");
    if (fd >= 0)
        close(fd);

    struct controller_gains g;
    CHECK(ives_gains_load("/dev/zero", &g, &err) < 0 && strstr(err.msg, "character device"),
          "gains from /dev/zero: %s", err.msg);
    CHECK(ives_gains_load(fifo, &g, &err) < 0 && strstr(err.msg, "FIFO"), "gains from a FIFO: %s", err.msg);
    /* found by fuzzing (tests/fuzz/crashes/gains/): a status beyond int was converted to int */
    static const char status[] = "{\"name\": \"x\", \"K\": [1,2,3,4,5,6,7,8,9], \"solver\": {\"status\": 2E54}}";
    CHECK(ives_gains_parse_text("s.json", status, sizeof status - 1, &g, &err) < 0 &&
          strstr(err.msg, "key 'solver.status': expected an integer"), "status 2E54: %s", err.msg);

    struct road_params p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_CSV;
    struct road_model *m = NULL;
    const char *bad[] = {"/dev/zero", fifo, big};
    const char *why[] = {"character device", "FIFO", "larger than"};
    for (int i = 0; i < 3; i++) {
        snprintf(p.csv_path, sizeof p.csv_path, "%s", bad[i]);
        CHECK(road_model_create(&m, &p, 20.0, 0.0, 10.0, &err) < 0 && strstr(err.msg, why[i]),
              "CSV road %s: %s", bad[i], err.msg);
        road_model_free(m);
        m = NULL;
    }
    /* the CSV road from memory, and a NUL byte named by its line */
    static const char csv[] = "distance_m,elevation_m\n0,0\n10,0.01\n20,0\n";
    snprintf(p.csv_path, sizeof p.csv_path, "mem.csv");
    CHECK(road_model_create_csv_text(&m, &p, 20.0, 0.0, 15.0, csv, sizeof csv - 1, &err) == 0, "CSV text: %s",
          err.msg);
    double z = 0.0;
    CHECK(m && road_elevation(m, 5.0, &z, &err) == 0 && z > 0.004 && z < 0.006, "CSV text elevation %g", z);
    road_model_free(m);
    m = NULL;
    static const char csvnul[] = "0,0\n10,0\0\n";
    CHECK(road_model_create_csv_text(&m, &p, 20.0, 0.0, 5.0, csvnul, sizeof csvnul - 1, &err) < 0 &&
          strstr(err.msg, "mem.csv:2: a NUL byte"), "CSV NUL: %s", err.msg);
    road_model_free(m);

    /* a scenario naming a FIFO is refused at load, by every process */
    static struct ives_scenario s;
    char set[400];
    snprintf(set, sizeof set, "case3.gains=%s", fifo);
    const char *sets[] = {set};
    CHECK(ives_scenario_load(&s, NULL, sets, 1, &err) < 0 && strstr(err.msg, "--set key 'case3.gains'") &&
          strstr(err.msg, "FIFO"), "scenario naming a FIFO: %s", err.msg);
    CHECK(ives_scenario_load(&s, fifo, NULL, 0, &err) < 0 && strstr(err.msg, "FIFO"), "FIFO scenario: %s",
          err.msg);
    unlink(fifo);
    unlink(big);
    unlink(reg);
}

static void test_outputs(void)
{
    struct ives_err err = {{0}, 0};
    char target[300], link[300], fifo[300], fresh[300];
    snprintf(target, sizeof target, "%s/target", tmp_dir);
    snprintf(link, sizeof link, "%s/link", tmp_dir);
    snprintf(fifo, sizeof fifo, "%s/out-fifo", tmp_dir);
    snprintf(fresh, sizeof fresh, "%s/fresh.json", tmp_dir);
    ives_test_write_file(target, "keep\n", 5);
    CHECK(symlink(target, link) == 0, "symlink: %s", strerror(errno));
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo: %s", strerror(errno));
    CHECK(ives_file_check_output(link, "--json", &err) < 0 && strstr(err.msg, "symbolic link"), "symlink: %s",
          err.msg);
    CHECK(ives_file_check_output("/dev/null", "--json", &err) < 0 && strstr(err.msg, "character device"),
          "/dev/null: %s", err.msg);
    CHECK(ives_file_check_output(fifo, "--json", &err) < 0 && strstr(err.msg, "FIFO"), "FIFO: %s", err.msg);
    CHECK(ives_file_write(link, "--json", "new", &err) < 0, "written through a symlink");
    char buf[16] = "";
    FILE *f = fopen(target, "r");
    CHECK(f && fgets(buf, sizeof buf, f) && strcmp(buf, "keep\n") == 0, "the symlink's target changed: '%s'", buf);
    if (f)
        fclose(f);
    struct stat st;
    CHECK(lstat(link, &st) == 0 && S_ISLNK(st.st_mode), "the symlink was replaced");
    CHECK(ives_file_write(fresh, "--json", "{}", &err) == 0, "regular output: %s", err.msg);
    f = fopen(fresh, "r");
    CHECK(f && fgets(buf, sizeof buf, f) && strcmp(buf, "{}\n") == 0, "written '%s'", buf);
    if (f)
        fclose(f);
    /* staged and discarded: nothing is left, the old file stays */
    struct ives_file_staged sf;
    CHECK(ives_file_stage(&sf, fresh, "--json", "[]", &err) == 0, "stage: %s", err.msg);
    CHECK(access(sf.tmp, F_OK) == 0, "no staged file");
    char staged[sizeof sf.tmp];
    snprintf(staged, sizeof staged, "%s", sf.tmp);
    ives_file_discard(&sf);
    CHECK(access(staged, F_OK) != 0, "the staged file was left");
    f = fopen(fresh, "r");
    CHECK(f && fgets(buf, sizeof buf, f) && strcmp(buf, "{}\n") == 0, "the old file changed: '%s'", buf);
    if (f)
        fclose(f);
    CHECK(ives_file_check_out_dir(link, "--out", &err) < 0 && strstr(err.msg, "symbolic link"), "--out link: %s",
          err.msg);
    CHECK(ives_file_check_out_dir(tmp_dir, "--out", &err) == 0, "--out folder: %s", err.msg);
    unlink(link);
    unlink(fifo);
    unlink(target);
    unlink(fresh);
}

/* Numbers are decimal: strtod's hexadecimal floats, inf and nan are refused
 * by the parser every text number goes through, with a reason. */
static void test_numbers(void)
{
    static const struct {
        const char *text;
        double v;
    } good[] = {{"1.5", 1.5}, {"-2e3", -2000.0}, {"+.5", 0.5}, {"5.", 5.0}, {"1E-3", 1e-3}, {"007", 7.0}};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        double v = -1.0;
        const char *why = NULL;
        CHECK(ives_num_parse(good[i].text, &v, &why) == 0 && v == good[i].v, "'%s': %s (%g)", good[i].text,
              why ? why : "", v);
    }
    static const struct {
        const char *text, *why;
    } bad[] = {{"0x1p1", "hexadecimal"}, {"0X10", "hexadecimal"}, {"-0x1.8p0", "hexadecimal"},
               {"inf", "not a finite number"}, {"-INF", "not a finite number"}, {"infinity", "not a finite number"},
               {"nan", "not a finite number"}, {"NaN(1)", "not a finite number"}, {"1e999", "not a finite number"},
               {"", "is empty"}, {" 1", "not a number"}, {"1 ", "not a number"}, {"1,5", "not a number"},
               {"e5", "not a number"}, {".", "not a number"}, {"1e5x", "not a number"},
               {"info", "not a number"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        double v = 0.0;
        const char *why = "";
        CHECK(ives_num_parse(bad[i].text, &v, &why) < 0 && strstr(why, bad[i].why), "'%s' accepted or '%s'",
              bad[i].text, why);
    }
    /* a prefix scan stops after the number: "1e" is 1 followed by "e" */
    const char *end = NULL;
    double v = 0.0;
    CHECK(ives_num_scan("1e,2", &end, &v) == 0 && v == 1.0 && strcmp(end, "e,2") == 0, "scan '1e,2'");
    CHECK(ives_num_scan("0x10,2", &end, &v) < 0, "scan '0x10' accepted");

    /* in a scenario, a list, a keyed list and --set: named by file, line and key */
    static struct ives_scenario s;
    struct ives_err err = {{0}, 0};
    static const char hex[] = "[run]\nduration_s = 0x1p1\n";
    CHECK(load_text(&s, hex, sizeof hex - 1, &err) < 0 && strstr(err.msg, "t.ini:2: key 'run.duration_s': "
          "value '0x1p1' is a hexadecimal number"), "scenario hex: %s", err.msg);
    static const char list[] = "[tables]\ntable3_tau_ms = 0, 0x0p0\n";
    CHECK(load_text(&s, list, sizeof list - 1, &err) < 0 && strstr(err.msg, "t.ini:2: key 'tables.table3_tau_ms': "
          "item '0x0p0' is a hexadecimal number"), "list hex: %s", err.msg);
    static const char inf[] = "[run]\n\nspeed_mps = infinity\n";
    CHECK(load_text(&s, inf, sizeof inf - 1, &err) < 0 && strstr(err.msg, "t.ini:3: key 'run.speed_mps': "
          "value 'infinity' is not a finite number"), "scenario infinity: %s", err.msg);
    const char *sets[] = {"run.duration_s=0x1p1"};
    CHECK(ives_scenario_load(&s, NULL, sets, 1, &err) < 0 && strstr(err.msg, "--set key 'run.duration_s': "
          "value '0x1p1' is a hexadecimal"), "--set hex: %s", err.msg);
    const char *jitter[] = {"run.mode=realtime", "latency.control_jitter=normal:0x1p1"};
    CHECK(ives_scenario_load(&s, NULL, jitter, 2, &err) < 0 && strstr(err.msg, "key 'latency.control_jitter'") &&
          strstr(err.msg, "hexadecimal"), "jitter hex: %s", err.msg);
}

/* A CSV road from text: 0, or -1 with err. */
static int csv_road(const char *text, struct ives_err *err)
{
    struct road_params p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_CSV;
    snprintf(p.csv_path, sizeof p.csv_path, "mem.csv");
    struct road_model *m = NULL;
    int rc = road_model_create_csv_text(&m, &p, 20.0, 0.0, 5.0, text, strlen(text), err);
    road_model_free(m);
    return rc;
}

/* A CSV road's header is its column names, once, before the first row; any
 * other text is an error naming the line, and its numbers are decimal. */
static void test_csv_header(void)
{
    struct ives_err err = {{0}, 0};
    CHECK(csv_road("# a road\n distance_m , elevation_m \r\n0,0\n10,0\n", &err) == 0, "the header: %s", err.msg);
    CHECK(csv_road("0,0\n10,0\n", &err) == 0, "no header: %s", err.msg);
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"hello garbage line\n0,0\n10,0\n", "mem.csv:1: 'hello garbage line' is neither the header"},
        {"x,z\n0,0\n10,0\n", "mem.csv:1: 'x,z' is neither the header 'distance_m,elevation_m'"},
        {"distance,elevation\n0,0\n10,0\n", "mem.csv:1: 'distance,elevation' is neither"},
        {"Distance_m,Elevation_m\n0,0\n10,0\n", "mem.csv:1: 'Distance_m,Elevation_m' is neither"},
        {"distance_m,elevation_m,slope\n0,0\n10,0\n", "mem.csv:1:"},
        {"distance_m,elevation_m\ndistance_m,elevation_m\n0,0\n10,0\n", "mem.csv:2: the header"},
        {"0,0\ndistance_m,elevation_m\n10,0\n", "mem.csv:2: the header 'distance_m,elevation_m' may come only once"},
        {"0,0\nabc\n10,0\n", "mem.csv:2: expected 'distance_m,elevation_m', got 'abc'"},
        {"0,0\n10,0x1p-7\n", "mem.csv:2: elevation 0x1p-7 is a hexadecimal number"},
        {"0x0,0\n10,0\n", "mem.csv:1: distance 0x0 is a hexadecimal number"},
        {"0,0\n10,inf\n", "mem.csv:2: elevation inf is not a finite number"},
        {"nan,0\n10,0\n", "mem.csv:1: distance nan is not a finite number"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(csv_road(bad[i].text, &err) < 0 && strstr(err.msg, bad[i].want), "CSV '%s': %s", bad[i].text,
              err.msg);
}

/* No output replaces an input: compared by device and inode, so another
 * spelling and a hard link are caught; the scenario lists its inputs under
 * their keys, and the report's path checks use them. */
static void test_outputs_not_inputs(void)
{
    struct ives_err err = {{0}, 0};
    char gains[300], other[300], spelled[320], hard[300], ini[300], out[300], in_out[340];
    snprintf(gains, sizeof gains, "%s/g.json", tmp_dir);
    snprintf(other, sizeof other, "%s/other.json", tmp_dir);
    snprintf(spelled, sizeof spelled, "%s/./g.json", tmp_dir);
    snprintf(hard, sizeof hard, "%s/hard.json", tmp_dir);
    snprintf(ini, sizeof ini, "%s/s.ini", tmp_dir);
    snprintf(out, sizeof out, "%s/out", tmp_dir);
    snprintf(in_out, sizeof in_out, "%s/out/case4_tau0ms_uemfon_spectrum.csv", tmp_dir);
    ives_test_write_file(gains, "{}", 2);
    ives_test_write_file(other, "{}", 2);
    CHECK(link(gains, hard) == 0, "link: %s", strerror(errno));
    const struct ives_file_input in[] = {{.path = gains, .what = "case4.gains"}};
    CHECK(ives_file_check_not_input(gains, "--json", in, 1, &err) < 0 &&
          strstr(err.msg, "--json") && strstr(err.msg, "is the run's input case4.gains (same file)"), "same: %s",
          err.msg);
    CHECK(ives_file_check_not_input(spelled, "--json", in, 1, &err) < 0 && strstr(err.msg, "same file as"),
          "another spelling: %s", err.msg);
    CHECK(ives_file_check_not_input(hard, "--json", in, 1, &err) < 0, "a hard link accepted");
    CHECK(ives_file_check_not_input(other, "--json", in, 1, &err) == 0, "another file: %s", err.msg);
    CHECK(ives_file_check_not_input(out, "--json", in, 1, &err) == 0, "an absent file: %s", err.msg);

    char text[1200];
    int n = snprintf(text, sizeof text, "[case4]\nstructure = ass_dvas\ngains = %s\n[controller]\nschedule = "
                     "measured\ngains_schedule = 0:%s, 15:%s\n[case3]\ngains =\n", gains, other, hard);
    static struct ives_scenario s;
    CHECK(ives_scenario_load_text(&s, ini, text, (size_t)n, NULL, 0, &err) == 0, "scenario: %s", err.msg);
    ives_test_write_file(ini, text, (size_t)n);
    struct ives_file_input list[IVES_SCENARIO_INPUTS_MAX];
    int k = s.origins ? ives_scenario_inputs(&s, list, IVES_SCENARIO_INPUTS_MAX) : 0;
    CHECK(k == 4 && strcmp(list[0].what, "scenario file") == 0 && strcmp(list[1].what, "controller.gains_schedule (0 ms)") == 0 &&
          strcmp(list[2].what, "controller.gains_schedule (15 ms)") == 0 && strcmp(list[3].what, "case4.gains") == 0,
          "inputs: %d: %s, %s, %s, %s", k, k > 0 ? list[0].what : "", k > 1 ? list[1].what : "",
          k > 2 ? list[2].what : "", k > 3 ? list[3].what : "");
    if (s.origins) {
        const struct ives_report_inputs ri = {.s = &s};
        CHECK(ives_report_check_paths(ini, NULL, &ri, &err) < 0 && strstr(err.msg, "scenario file"),
              "--json onto the scenario: %s", err.msg);
        CHECK(ives_report_check_paths(other, NULL, &ri, &err) < 0 &&
              strstr(err.msg, "controller.gains_schedule (0 ms)"), "--json onto a design: %s", err.msg);
        CHECK(ives_report_check_paths(NULL, gains, &ri, &err) < 0 && strstr(err.msg, "--out"),
              "--out onto a gains file: %s", err.msg);
        /* a file the report writes into --out */
        CHECK(mkdir(out, 0700) == 0 && link(gains, in_out) == 0, "setup: %s", strerror(errno));
        CHECK(ives_report_check_paths(NULL, out, &ri, &err) < 0 &&
              strstr(err.msg, "case4_tau0ms_uemfon_spectrum.csv: is the run's input "),
              "--out file onto a gains file: %s", err.msg);
        const char *names[] = {"mine.txt"};
        const struct ives_report_inputs own = {.more = in, .n_more = 1, .names = names, .n_names = 1};
        unlink(in_out);
        snprintf(in_out, sizeof in_out, "%s/out/mine.txt", tmp_dir);
        CHECK(link(gains, in_out) == 0, "link: %s", strerror(errno));
        CHECK(ives_report_check_paths(NULL, out, &own, &err) < 0 && strstr(err.msg, "mine.txt"),
              "--out's own file onto an input: %s", err.msg);
        CHECK(ives_report_check_paths(other, out, &(struct ives_report_inputs){.names = names, .n_names = 1},
                                      &err) == 0, "no inputs: %s", err.msg);
        unlink(in_out);
        rmdir(out);
        ives_scenario_free(&s);
    }
    unlink(gains);
    unlink(other);
    unlink(hard);
    unlink(ini);
}

/* A write error names the file and errno's reason; an --out folder that a
 * failed run created is removed, one that existed stays. */
static void test_write_errors(void)
{
    struct ives_err err = {{0}, 0};
    FILE *fp = fopen("/dev/full", "w");
    CHECK(fp != NULL, "/dev/full: %s", strerror(errno));
    if (fp) {
        for (int i = 0; i < 2000; i++)
            fprintf(fp, "%d,0.000000000\n", i);
        CHECK(ives_file_close_stream(fp, "/dev/full", &err) < 0 &&
              strstr(err.msg, "/dev/full: write failed: No space left on device"), "ENOSPC: %s", err.msg);
    }
    char dir[300], deep[340];
    snprintf(dir, sizeof dir, "%s/new", tmp_dir);
    snprintf(deep, sizeof deep, "%s/new/a/b", tmp_dir);
    struct ives_report_out o;
    CHECK(ives_report_out_begin(&o, deep, &err) == 0 && access(o.staging, F_OK) == 0, "begin: %s", err.msg);
    ives_report_out_abort(&o);
    CHECK(access(dir, F_OK) != 0, "a failed run left the --out folder it created");
    CHECK(mkdir(dir, 0700) == 0, "mkdir: %s", strerror(errno));
    CHECK(ives_report_out_begin(&o, dir, &err) == 0, "begin: %s", err.msg);
    ives_report_out_abort(&o);
    CHECK(access(dir, F_OK) == 0, "a failed run removed an --out folder that existed");
    struct ives_file_staged none = {.tmp = ""};
    CHECK(ives_report_out_begin(&o, deep, &err) == 0 && ives_report_commit(&o, &none, &err) == 0, "commit: %s",
          err.msg);
    ives_report_out_abort(&o);
    CHECK(access(deep, F_OK) == 0, "a run's --out removed after it succeeded");
    rmdir(deep);
    snprintf(deep, sizeof deep, "%s/new/a", tmp_dir);
    rmdir(deep);
    rmdir(dir);
}

int main(void)
{
    if (!ives_test_mkdtemp(tmp_dir, sizeof tmp_dir, "test_inputs")) {
        fprintf(stderr, "mkdtemp failed\n");
        return 1;
    }
    test_long_lines();
    test_nul_and_syntax();
    test_named_inputs();
    test_outputs();
    test_numbers();
    test_csv_header();
    test_outputs_not_inputs();
    test_write_errors();
    rmdir(tmp_dir);
    return ives_test_finish("inputs");
}
