/*
 * test_lab: the lab's tables and sample checks, without DDS traffic.
 * Checks that every topic has exactly one publisher, which writes it and
 * which no other service writes; that the recorder reads every topic, as
 * its copy, whose publisher writes it besides the topic (and may read the
 * topic itself, for a publisher outside the lab); that
 * the visible stamp of a topic at a boundary is the latest one on its
 * publisher's grid at or before it (the exchange rule); that the last stamp
 * of each topic in a run matches the components' boundaries;
 * and that an arriving sample with a NaN or Inf anywhere, or too many block
 * samples, or an account of the commands the plant cannot have kept, is
 * refused with a message naming the field, while a clean one
 * round-trips exactly; and that the scenario hash follows the values and the
 * contents of the files they name; that sequence numbers give the lost and
 * late samples, and that a lost, late or foreign sample makes a lockstep
 * run untrusted (a lost or late one is survivable in real time, a foreign
 * one, or a foreign writer that sent nothing, never); that exactly the five
 * couplings inside the car are physics links; and that a real-time run
 * with a physics outage, or with a process that missed more than
 * realtime.max_miss_pct of its periods (overrun or skipped), is not
 * trusted, with the link or the process named, while one at the bound is;
 * and that a status reader keeps every sample while a status writer keeps
 * its last, transient-local; and that every lab QoS sets XCDR1 only.
 * Units: ns (stamps), SI payloads.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ives_lab_qos.h"
#include "ives_lab_topics.h"
#include "ives_run_result.h"
#include "ives_seq.h"
#include "ives_service.h"
#include "ives_test.h"

static void test_tables(void)
{
    for (int t = 0; t < IVES_NTOPICS; t++) {
        int writers = 0;
        for (int s = 0; s < IVES_NSERVICES; s++)
            writers += ives_service_writes((enum ives_service)s, (enum ives_topic)t);
        CHECK(writers == 1, "%s has %d writers", ives_topic_name((enum ives_topic)t), writers);
        CHECK(ives_service_writes(ives_topic_publisher((enum ives_topic)t), (enum ives_topic)t),
              "%s: its publisher does not write it", ives_topic_name((enum ives_topic)t));
        CHECK(ives_service_reads(IVES_S_RECORDER, (enum ives_topic)t), "the recorder misses %s",
              ives_topic_name((enum ives_topic)t));
        CHECK(!ives_service_reads(ives_topic_publisher((enum ives_topic)t), (enum ives_topic)t),
              "%s: its publisher reads it back", ives_topic_name((enum ives_topic)t));
    }
    /* the permissions each service asks for: the recorder subscribes the
     * five copies, and the five topics for publishers outside the lab
     * (--external); each publisher publishes its topic and its copy */
    for (int s = 0; s < IVES_NSERVICES; s++) {
        char buf[2048] = "";
        FILE *f = fmemopen(buf, sizeof buf - 1, "w");
        CHECK(f != NULL, "fmemopen");
        if (!f)
            return;
        ives_lab_print_topics(f, (enum ives_service)s);
        fclose(f);
        for (int t = 0; t < IVES_NTOPICS; t++) {
            const struct ives_topic_info *ti = &ives_topic_table[t];
            char topic[96], copy[96], pub_copy[96];
            snprintf(topic, sizeof topic, "subscribe %s\n", ti->name);
            snprintf(copy, sizeof copy, "subscribe %s\n", ti->copy_name);
            snprintf(pub_copy, sizeof pub_copy, "publish %s\n", ti->copy_name);
            const bool rec = s == IVES_S_RECORDER, pub = ives_topic_publisher((enum ives_topic)t) == (enum ives_service)s;
            CHECK((strstr(buf, copy) != NULL) == rec, "%s: subscribes %s: %d", ives_service_name((enum ives_service)s),
                  ti->copy_name, strstr(buf, copy) != NULL);
            CHECK((strstr(buf, topic) != NULL) == ives_service_reads((enum ives_service)s, (enum ives_topic)t),
                  "%s: subscribes %s: %d", ives_service_name((enum ives_service)s), ti->name,
                  strstr(buf, topic) != NULL);
            CHECK((strstr(buf, pub_copy) != NULL) == pub, "%s: publishes %s: %d",
                  ives_service_name((enum ives_service)s), ti->copy_name, strstr(buf, pub_copy) != NULL);
        }
    }
}

static void test_stamps(void)
{
    struct ives_service_ctx c;
    memset(&c, 0, sizeof c);
    c.s = *ives_test_defaults();
    c.x.h_ns = ives_exchange_ns(&c.s);
    CHECK(c.x.h_ns == 1000000, "base step %lld ns", (long long)c.x.h_ns);
    CHECK(ives_topic_period_ns(&c.s, IVES_T_ROAD_WINDOW) == 10 * c.x.h_ns, "road period");
    CHECK(ives_topic_period_ns(&c.s, IVES_T_PLANT_STATE) == c.x.h_ns, "plant period");
    /* the road window visible at 0..9 ms is the one stamped 0, at 10 ms the next */
    CHECK(ives_topic_visible_stamp(&c.s, IVES_T_ROAD_WINDOW, 9 * c.x.h_ns) == 0, "road at 9 ms");
    CHECK(ives_topic_visible_stamp(&c.s, IVES_T_ROAD_WINDOW, 10 * c.x.h_ns) == 10 * c.x.h_ns, "road at 10 ms");
    CHECK(ives_topic_visible_stamp(&c.s, IVES_T_ROAD_WINDOW, 25 * c.x.h_ns) == 20 * c.x.h_ns, "road at 25 ms");
    CHECK(ives_topic_visible_stamp(&c.s, IVES_T_SRM_BLOCK, 7 * c.x.h_ns) == 7 * c.x.h_ns, "srm at 7 ms");
    /* 3 s: boundaries 0..2999; the road's last is 2990, stamped 3000 ms;
     * 25 steps: the road's last boundary is 20, stamped 30 ms */
    c.x.n_steps = 3000;
    CHECK(ives_topic_last_stamp(&c, IVES_T_ROAD_WINDOW) == 3000 * c.x.h_ns, "road last, 3000 steps");
    CHECK(ives_topic_last_stamp(&c, IVES_T_SRM_BLOCK) == 3000 * c.x.h_ns, "srm last, 3000 steps");
    CHECK(ives_topic_last_stamp(&c, IVES_T_PLANT_STATE) == 3000 * c.x.h_ns, "plant last");
    c.x.n_steps = 25;
    CHECK(ives_topic_last_stamp(&c, IVES_T_ROAD_WINDOW) == 30 * c.x.h_ns, "road last, 25 steps");
    CHECK(ives_service_period_steps(&c.s, IVES_S_RECORDER) == 0, "the recorder has no period");
}

/* A clean control sample round-trips; a NaN in it is refused by field. */
static void test_control_checks(void)
{
    const struct ives_topic_info *ti = &ives_topic_table[IVES_T_CONTROL];
    struct ives_control in = {.t_ns = 5000000, .u_n = 123.5, .u_raw_n = -7.25}, out;
    ives_Control idl;
    memset(&idl, 0, sizeof idl);
    ti->to_idl(&in, &idl, NULL);
    struct ives_err err = {{0}, 0};
    CHECK(ti->to_mem(&idl, &out, &err) == 0, "clean control refused: %s", err.msg);
    CHECK(out.t_ns == in.t_ns && out.u_n == in.u_n && out.u_raw_n == in.u_raw_n, "control round trip");
    idl.u_raw_n = NAN;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "u_raw_n"), "NaN u_raw_n: '%s'", err.msg);
}

static void test_block_checks(void)
{
    static struct ives_tire_block in, out;
    static ives_TireSample scratch[IVES_BLOCK_MAX];
    const struct ives_topic_info *ti = &ives_topic_table[IVES_T_TIRE_BLOCK];
    in.t_ns = 1000000;
    in.dt_s = 1e-4;
    in.count = 11;
    for (int j = 0; j < in.count; j++) {
        in.fz_n[j] = 3000.0 + j;
        in.dfz_dz[j] = 4e5;
        in.zr_m[j] = 1e-3 * j;
    }
    ives_TireBlock idl;
    memset(&idl, 0, sizeof idl);
    ti->to_idl(&in, &idl, scratch);
    struct ives_err err = {{0}, 0};
    CHECK(ti->to_mem(&idl, &out, &err) == 0, "clean tire block refused: %s", err.msg);
    CHECK(out.count == 11 && out.fz_n[10] == 3010.0 && out.zr_m[3] == 3e-3, "tire block round trip");
    scratch[4].dfz_dzdot = INFINITY;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "samples"), "Inf in a sample: '%s'", err.msg);
    scratch[4].dfz_dzdot = 0.0;
    idl.samples._length = IVES_BLOCK_MAX + 1;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "more than"), "oversized block: '%s'", err.msg);
}

static void test_plant_checks(void)
{
    static struct ives_plant_msg in, out;
    static ives_PlantRecord scratch[IVES_BLOCK_MAX];
    const struct ives_topic_info *ti = &ives_topic_table[IVES_T_PLANT_STATE];
    in.st.t_ns = 2000000;
    in.st.v_mps = 40.0;
    in.st.x22[8] = -0.5;
    in.n_rec = 2;
    in.rec[1].sma = 0.75;
    in.rec[1].t_s = 0.002;
    ives_PlantState idl;
    memset(&idl, 0, sizeof idl);
    ti->to_idl(&in, &idl, scratch);
    struct ives_err err = {{0}, 0};
    CHECK(ti->to_mem(&idl, &out, &err) == 0, "clean plant state refused: %s", err.msg);
    CHECK(out.n_rec == 2 && out.rec[1].sma == 0.75 && out.st.x22[8] == -0.5 && out.st.v_mps == 40.0,
          "plant state round trip");
    /* the plant's account of the commands travels, and must be one it can have kept */
    in.st.act = (struct ives_actuation){.applied = 7, .clamped = 2, .outages = 1, .outage_start_ns = 1000000,
                                        .outage_end_ns = -1, .passive_ns = 1000000};
    ti->to_idl(&in, &idl, scratch);
    CHECK(ti->to_mem(&idl, &out, &err) == 0 && out.st.act.applied == 7 && out.st.act.clamped == 2 &&
              out.st.act.outages == 1 && out.st.act.outage_start_ns == 1000000 && out.st.act.outage_end_ns == -1 &&
              out.st.act.passive_ns == 1000000,
          "the actuation account round trip: %s", err.msg);
    idl.commands_clamped = 8;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "commands_clamped"), "more clamped than applied: '%s'",
          err.msg);
    idl.commands_clamped = 2;
    idl.outage_end_ns = 1000000;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "outage"), "an outage that ends as it begins: '%s'",
          err.msg);
    idl.outage_end_ns = -1;
    idl.x22[3] = NAN;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "x22[3]"), "NaN in x22: '%s'", err.msg);
    idl.x22[3] = 0.0;
    scratch[0].zr_m = -INFINITY;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "records"), "Inf in a record: '%s'", err.msg);
}

static void test_road_checks(void)
{
    static struct ives_road_window in, out;
    static double scratch[IVES_ROAD_WINDOW_MAX];
    const struct ives_topic_info *ti = &ives_topic_table[IVES_T_ROAD_WINDOW];
    in.t_ns = 0;
    in.x0_m = -0.3;
    in.dx_m = 0.005;
    in.count = 300;
    for (int i = 0; i < in.count; i++)
        in.z_m[i] = 1e-4 * sin(i);
    ives_RoadWindow idl;
    memset(&idl, 0, sizeof idl);
    ti->to_idl(&in, &idl, scratch);
    struct ives_err err = {{0}, 0};
    CHECK(ti->to_mem(&idl, &out, &err) == 0, "clean road window refused: %s", err.msg);
    CHECK(out.count == 300 && out.z_m[299] == in.z_m[299], "road window round trip");
    idl.dx_m = 0.0;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "dx_m"), "zero dx: '%s'", err.msg);
    idl.dx_m = 0.005;
    scratch[17] = NAN;
    CHECK(ti->to_mem(&idl, &out, &err) < 0 && strstr(err.msg, "z_m[17]"), "NaN elevation: '%s'", err.msg);
}

/* The scenario hash changes with a value and with the contents of a file it
 * names, and not with anything else. */
static void test_scenario_hash(void)
{
    static struct ives_scenario s;
    s = *ives_test_defaults();
    char dir[256];
    if (!ives_test_mkdtemp(dir, sizeof dir, "test_lab")) {
        CHECK(0, "mkdtemp failed");
        return;
    }
    snprintf(s.cases[3].gains, sizeof s.cases[3].gains, "%s/gains.json", dir);
    FILE *f = fopen(s.cases[3].gains, "w");
    CHECK(f != NULL, "cannot write %s", s.cases[3].gains);
    if (!f)
        return;
    fputs("{\"K\": [1]}\n", f);
    fclose(f);
    uint64_t h0 = 0, h1 = 0, h2 = 0, h3 = 0;
    struct ives_err err = {{0}, 0};
    CHECK(ives_scenario_hash(&s, &h0, &err) == 0, "hash: %s", err.msg);
    CHECK(ives_scenario_hash(&s, &h1, &err) == 0 && h1 == h0, "the hash is not repeatable");
    f = fopen(s.cases[3].gains, "w");
    if (f) {
        fputs("{\"K\": [2]}\n", f);
        fclose(f);
    }
    CHECK(ives_scenario_hash(&s, &h2, &err) == 0 && h2 != h0, "a changed gains file keeps the hash");
    s.road.seed += 1;
    CHECK(ives_scenario_hash(&s, &h3, &err) == 0 && h3 != h2, "a changed seed keeps the hash");
    remove(s.cases[3].gains);
    remove(dir);
}

static void test_sequence_accounting(void)
{
    /* lockstep: counted from 0, so even a lost first sample shows */
    struct ives_seq s = {0};
    const uint64_t seqs[] = {1, 2, 5, 4, 5, 6};
    const bool fresh[] = {true, true, true, false, false, true};
    const uint64_t gaps[] = {1, 0, 2, 0, 0, 0};
    uint64_t lost = 0, late = 0;
    for (size_t i = 0; i < sizeof seqs / sizeof seqs[0]; i++) {
        uint64_t gap = 99;
        bool f = ives_seq_take(&s, seqs[i], &gap);
        CHECK(f == fresh[i] && gap == gaps[i], "seq %llu: %s with a gap of %llu (want %s, %llu)",
              (unsigned long long)seqs[i], f ? "new" : "late", (unsigned long long)gap, fresh[i] ? "new" : "late",
              (unsigned long long)gaps[i]);
        lost += gap;
        late += !f;
    }
    CHECK(lost == 3 && late == 2 && s.next == 7, "0, 3 and 4 lost; 4 and 5 late; 7 expected next");
    /* real time: from the first number seen (a run's start went elsewhere) */
    struct ives_seq r = {.from_first = true};
    uint64_t gap = 99;
    CHECK(ives_seq_take(&r, 40, &gap) && gap == 0, "the first number seen sets the base");
    CHECK(ives_seq_take(&r, 42, &gap) && gap == 1, "then 41 is lost");
    CHECK(!ives_seq_take(&r, 40, &gap) && gap == 0 && r.next == 43, "and 40 again is late, the highest kept");

    char why[256];
    struct ives_lab_counts k[3] = {{.received = 10}, {.received = 10}, {.received = 10}};
    ives_lab_distrust(k, 3, 0, 0, false, why, sizeof why);
    CHECK(why[0] == '\0', "clean counts are trusted in lockstep");
    ives_lab_distrust(k, 3, 0, 0, true, why, sizeof why);
    CHECK(why[0] == '\0', "and in real time");
    k[2].late = 1;
    ives_lab_distrust(k, 3, 0, 0, false, why, sizeof why);
    CHECK(strstr(why, "lockstep 0 samples were lost and 1 came late"), "one late sample: lockstep untrusted (%s)", why);
    k[2].late = 0;
    k[1].lost = 2;
    ives_lab_distrust(k, 3, 0, 0, false, why, sizeof why);
    CHECK(strstr(why, "2 samples were lost"), "two lost samples: lockstep untrusted (%s)", why);
    ives_lab_distrust(k, 3, 0, 0, true, why, sizeof why);
    CHECK(why[0] == '\0', "lost samples are survivable in real time (%s)", why);
    k[0].foreign = 5;
    ives_lab_distrust(k, 3, 0, 0, true, why, sizeof why);
    CHECK(strstr(why, "foreign writers were in the lab: 0 met, 5 samples or statuses from them dropped"),
          "foreign samples: untrusted in real time (%s)", why);
    k[0].foreign = 0;
    k[1].lost = 0;
    ives_lab_distrust(k, 3, 1, 0, false, why, sizeof why);
    CHECK(strstr(why, "0 met, 1 samples or statuses from them dropped"), "one forged status: untrusted (%s)", why);
    ives_lab_distrust(k, 3, 0, 1, true, why, sizeof why);
    CHECK(strstr(why, "1 met, 0 samples or statuses from them dropped"),
          "a foreign writer that sent nothing: untrusted, in real time too (%s)", why);
}

static void test_physics_links(void)
{
    /* topic, consumer: the couplings inside the car (issue 14) */
    const struct { enum ives_topic t; enum ives_service s; } physics[] = {
        {IVES_T_ROAD_WINDOW, IVES_S_TIRE}, {IVES_T_PLANT_STATE, IVES_S_SRM}, {IVES_T_PLANT_STATE, IVES_S_TIRE},
        {IVES_T_SRM_BLOCK, IVES_S_PLANT}, {IVES_T_TIRE_BLOCK, IVES_S_PLANT}};
    int n = 0;
    for (int t = 0; t < IVES_NTOPICS; t++)
        for (int s = 0; s < IVES_NSERVICES; s++) {
            bool want = false;
            for (size_t i = 0; i < sizeof physics / sizeof physics[0]; i++)
                want |= physics[i].t == (enum ives_topic)t && physics[i].s == (enum ives_service)s;
            bool got = ives_link_is_physics((enum ives_topic)t, (enum ives_service)s);
            CHECK(got == want, "%s -> %s: physics %d, want %d", ives_topic_name((enum ives_topic)t),
                  ives_service_name((enum ives_service)s), got, want);
            CHECK(!got || ives_service_reads((enum ives_service)s, (enum ives_topic)t), "a physics link not read");
            n += got;
        }
    CHECK(n == 5, "%d physics links", n);
}

static void test_realtime_verdict(void)
{
    struct ives_scenario s = *ives_test_defaults();
    CHECK(s.realtime.max_stale_periods == 5, "max_stale_periods default %d", s.realtime.max_stale_periods);
    s.realtime.max_miss_pct = 2.0;
    static struct ives_rt_result rt;
    memset(&rt, 0, sizeof rt);
    struct ives_run_result runs[2];
    memset(runs, 0, sizeof runs);
    runs[1].rt = &rt;
    rt.n_services = 2;
    /* 1000 periods: 15 overrun and 5 skipped is 20 of 1005, under 2 % */
    rt.service[0] = (struct ives_rt_service){.name = "plant", .slots = 1000, .misses = 15, .skipped = 5};
    rt.service[1] = (struct ives_rt_service){.name = "tire", .slots = 1000, .misses = 0, .skipped = 0};
    CHECK(fabs(ives_rt_miss_pct(&rt.service[0]) - 100.0 * 20 / 1005) < 1e-12, "miss share %g",
          ives_rt_miss_pct(&rt.service[0]));
    rt.n_uses = 1;
    rt.use[0] = (struct ives_rt_use){.topic = "ives_plant_state", .publisher = "plant", .consumer = "controller",
                                     .physics = false, .stale = 40, .outages = 0};
    char why[1024];
    why[0] = '\0';
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(why[0] == '\0', "a run within the bounds is not trusted: '%s'", why);
    /* exactly at the bound: 20 of 1000 is 2 % */
    rt.service[0].slots = 995;
    why[0] = '\0';
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(why[0] == '\0', "a run at the bound is not trusted: '%s'", why);
    rt.service[1].misses = 21;
    why[0] = '\0';
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(strstr(why, "the machine could not keep real time: the tire missed 2.10 % of its periods in run 2") != NULL,
          "a slow tire: '%s'", why);
    rt.service[1].misses = 0;
    /* a short outage listed first: the verdict names the longest */
    rt.use[1] = (struct ives_rt_use){.topic = "ives_plant_state", .publisher = "plant", .consumer = "srm",
                                     .physics = true, .outages = 1, .outage_start_s = 0.2, .outage_s = 0.01,
                                     .outage_total_s = 0.01};
    rt.use[2] = (struct ives_rt_use){.topic = "ives_road_window", .publisher = "road", .consumer = "tire",
                                     .physics = true, .outages = 2, .outage_start_s = 1.5, .outage_s = 3.0,
                                     .outage_total_s = 3.25};
    rt.n_uses = 3;
    CHECK(ives_rt_longest_outage(&rt) == 2, "the longest outage: %d", ives_rt_longest_outage(&rt));
    why[0] = '\0';
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(strstr(why, "a physics outage in run 2: ives_road_window (road -> tire) was stale from t = 1.500 s for "
                      "3.000 s") != NULL && !strstr(why, "keep real time"), "an outage: '%s'", why);
    /* it appends to the reasons already found (the recorder's counts) */
    snprintf(why, sizeof why, "a foreign writer");
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(strncmp(why, "a foreign writer; a physics outage in run 2: ", 45) == 0, "appended: '%s'", why);
    /* lockstep runs have no account, and are not judged here */
    runs[1].rt = NULL;
    why[0] = '\0';
    ives_rt_distrust(&s, runs, 2, why, sizeof why);
    CHECK(why[0] == '\0', "lockstep: '%s'", why);
}

static void test_status_qos(void)
{
    /* The instance is (run_id, service), whoever writes it: a reader that
     * kept only the last let a forged plant status displace the plant's
     * READY (a start that waited for its timeout), or the plant's next
     * status displace the forged one (a run trusted that was not). */
    dds_qos_t *r = lab_status_qos(true), *w = lab_status_qos(false);
    dds_history_kind_t kind = DDS_HISTORY_KEEP_LAST;
    int32_t depth = 0;
    dds_durability_kind_t dur = DDS_DURABILITY_VOLATILE;
    CHECK(r && dds_qget_history(r, &kind, &depth) && kind == DDS_HISTORY_KEEP_ALL,
          "a status reader keeps every sample (history %d, depth %d)", (int)kind, (int)depth);
    CHECK(r && dds_qget_durability(r, &dur) && dur == DDS_DURABILITY_TRANSIENT_LOCAL,
          "and asks for the statuses written before it came");
    CHECK(w && dds_qget_history(w, &kind, &depth) && kind == DDS_HISTORY_KEEP_LAST && depth == 1,
          "a status writer keeps its last state (history %d, depth %d)", (int)kind, (int)depth);
    CHECK(w && dds_qget_durability(w, &dur) && dur == DDS_DURABILITY_TRANSIENT_LOCAL,
          "for a process that starts late");
    /* XCDR1 and only XCDR1 on every lab endpoint: what Fast DDS 2.9 reads
     * (docs/protocol.md), whatever a later Cyclone DDS would default to */
    dds_qos_t *d = lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE);
    const dds_qos_t *all[] = {r, w, d};
    for (int i = 0; i < 3; i++) {
        uint32_t n = 0;
        dds_data_representation_id_t *ids = NULL;
        bool set = all[i] && dds_qget_data_representation(all[i], &n, &ids);
        CHECK(set && n == 1 && ids[0] == DDS_DATA_REPRESENTATION_XCDR1,
              "QoS %d: the data representation is XCDR1 only (set %d, %u of them)", i, set, (unsigned)n);
        dds_free(ids);
    }
    dds_delete_qos(d);
    dds_delete_qos(r);
    dds_delete_qos(w);
}

int main(void)
{
    test_tables();
    test_stamps();
    test_control_checks();
    test_block_checks();
    test_plant_checks();
    test_road_checks();
    test_scenario_hash();
    test_sequence_accounting();
    test_physics_links();
    test_realtime_verdict();
    test_status_qos();
    return ives_test_finish("test_lab");
}
