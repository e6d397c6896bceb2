/*
 * ives_lab_samples: the samples of the lab's data topics: taking them from
 * DDS (the run's, believed, of our scenario), the lockstep get (the
 * sample stamped exactly t, waited for while its publisher lives), the put,
 * the pools of in-memory samples, and the counts from sequence numbers
 * (docs/architecture.md, "Lockstep over DDS").
 */
#include "ives_lab.h"
#include <stddef.h>
#include <inttypes.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_array.h"
#include "ives_clock.h"
#include "ives_lab_node.h"
#include "ives_num.h"
#include "ives_lab_topics.h"
#include "ives_scenario.h"

static int key_cmp(uint32_t ra, int64_t ta, uint32_t rb, int64_t tb)
{
    if (ra != rb)
        return ra < rb ? -1 : 1;
    return ta < tb ? -1 : ta > tb ? 1 : 0;
}

void *lab_pool_get(struct lab_pool *p, size_t size)
{
    return p->len > 0 ? p->free[--p->len] : malloc(size);
}

void lab_pool_put(struct lab_pool *p, void *mem)
{
    if (!mem)
        return;
    void **f = ives_array_reserve(p->free, &p->cap, p->len + 1, sizeof *f, 16);
    if (!f) {
        free(mem);
        return;
    }
    p->free = f;
    p->free[p->len++] = mem;
}

void lab_pool_free(struct lab_pool *p)
{
    for (size_t i = 0; i < p->len; i++)
        free(p->free[i]);
    free(p->free);
    memset(p, 0, sizeof *p);
}

/* One sample of t into its queue: IVES_RC_OK, IVES_RC_NONE when none is
 * waiting, or IVES_RC_ERROR. */
static ives_return_t lab_take_one(struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_input *in = &l->in[t];
    void *idl = NULL;
    const void *copied = NULL;
    struct lab_header h;
    ives_return_t rc = in->copies ? lab_take_copy(l, t, &copied, &h, err) : lab_take(l, in->reader, t, &idl, &h, err);
    if (rc != IVES_RC_OK)
        return rc;
    if (in->copies)
        idl = (void *)copied;
    lab_count_seq(in, h.seq);
    void *mem = lab_pool_get(&in->pool, ti->mem_size);
    if (!mem) {
        rc = ives_err_set(err, "out of memory");
        goto out_return_loan;
    }
    if (ti->to_mem(idl, mem, err) < 0) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_prefix(err, "%s sample of run %u at t = %.6f s from the %s: ", ti->name,
                             (unsigned)h.run_index, h.t_ns * 1e-9, lab_service_name(ti->publisher));
        goto out_return_loan;
    }
    if (ti->mem_t_ns(mem) != h.t_ns) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_set(err, "%s: inconsistent time stamp", ti->name);
        goto out_return_loan;
    }
    struct lab_item *q = ives_array_reserve(in->q, &in->q_cap, in->q_len + 1, sizeof *q, 16);
    if (!q) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_set(err, "out of memory");
        goto out_return_loan;
    }
    in->q = q;
    in->q[in->q_len++] = (struct lab_item){.run_index = h.run_index, .t_ns = h.t_ns, .meta = h.meta, .mem = mem};

out_return_loan:
    if (!in->copies)
        dds_return_loan(in->reader, &idl, 1);
    return rc;
}

int lab_writer_state(struct ives_lab *l, enum ives_topic t, bool *matched, bool *alive,
                     struct ives_err *err)
{
    dds_liveliness_changed_status_t ls;
    dds_subscription_matched_status_t sm;
    struct lab_input *in = &l->in[t];
    DDS_CHECK(dds_get_liveliness_changed_status(in->reader, &ls), "liveliness status");
    DDS_CHECK(dds_get_subscription_matched_status(in->reader, &sm), "matched status");
    /* the matched writers are sorted again only when they changed (reading
     * the status resets its changes; nothing else reads it after the
     * handshake) */
    if (!in->writers_sorted || sm.total_count_change != 0 || sm.current_count_change != 0) {
        in->writers_ours = lab_pin_matched_count(l, in->reader, &in->pins, (int)ives_topic_table[t].publisher,
                                                 lab_input_topic_name(l->o.external, l->self, t), &in->writers_foreign);
        in->writers_sorted = true;
    }
    *matched = sm.current_count > 0 && in->writers_ours > 0;
    /* an intruder's writer must not keep a dead publisher looking alive (one
     * that is there at all makes the run untrusted: ives_lab_foreign_writers) */
    *alive = (int)ls.alive_count > in->writers_foreign;
    return 0;
}

bool lab_publisher_hidden(const struct ives_lab *l, enum ives_topic t)
{
    return l->in[t].writers_foreign > 0;
}

int lab_hidden_publisher_err(const struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    int n = l->in[t].writers_foreign;
    return ives_err_set(err, "cannot tell whether the %s lives: %d foreign %s writer%s matched beside its own "
                        "(another program in the lab's domain and partition, logged above), and Cyclone DDS counts "
                        "the alive writers, not which; fewer have been alive than that for %g s",
                        lab_service_name(ti->publisher), n, ti->name, n == 1 ? " is" : "s are", LAB_DEAD_NS * 1e-9);
}

ives_return_t ives_lab_get(struct ives_lab *l, enum ives_topic t, uint32_t run_index, int64_t t_ns,
                 bool allow_missing, const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_input *in = &l->in[t];
    double deadline = -1.0, dead_since = -1.0;
    bool last_look = false;
    if (in->reader <= 0)
        return ives_err_set(err, "the %s does not read %s", lab_service_name(l->self), ti->name);
    l->run_index = run_index;
    l->t_ns = t_ns;
    if (lab_signalled())
        return IVES_RC_STOPPED;
    for (;;) {
        /* Drop what is older than the request; the front is then the answer,
         * a sample after it (one was lost), or nothing yet. */
        size_t drop = 0;
        while (drop < in->q_len && key_cmp(in->q[drop].run_index, in->q[drop].t_ns, run_index, t_ns) < 0)
            lab_pool_put(&in->pool, in->q[drop++].mem);
        if (drop) {
            memmove(in->q, in->q + drop, (size_t)(in->q_len - drop) * sizeof in->q[0]);
            in->q_len -= drop;
        }
        if (in->q_len > 0) {
            const struct lab_item *f = &in->q[0];
            if (f->run_index == run_index && f->t_ns == t_ns) {
                *sample = f->mem;
                if (meta)
                    *meta = f->meta;
                return 0;
            }
            if (allow_missing)
                return IVES_RC_MISSING;
            return ives_err_set(err, "%s of run %u at t = %.6f s is missing: the next sample from "
                                "the %s is for run %u at t = %.6f s", ti->name, (unsigned)run_index,
                                t_ns * 1e-9, lab_service_name(ti->publisher),
                                (unsigned)f->run_index, f->t_ns * 1e-9);
        }
        ives_return_t got = lab_take_one(l, t, err);
        if (got == IVES_RC_ERROR)
            return IVES_RC_ERROR;
        if (got == IVES_RC_OK) {
            /* The publisher is progressing, if on earlier stamps: --timeout
             * bounds a silent publisher, not the length of its runs. */
            deadline = -1.0;
            continue;
        }
        /* Nothing there: is anybody still going to send it? */
        if (lab_signalled())
            return IVES_RC_STOPPED;
        if (lab_poll_status(l, err) < 0)
            return lab_signal_follows() ? IVES_RC_STOPPED : -1;
        bool matched = false, alive = false;
        if (lab_writer_state(l, t, &matched, &alive, err) < 0)
            return -1;
        double now = ives_clock_s();
        if (!matched || !alive) {
            /* What a writer sent before it went may still be on its way: give
             * it one more tick and look again before giving up. */
            if (dead_since < 0)
                dead_since = now;
            if (!matched && last_look) {
                ives_err_set(err, "lost the %s: its %s writer is gone while the %s waits for run %u at t = %.6f s",
                             lab_service_name(ti->publisher), ti->name, lab_service_name(l->self),
                             (unsigned)run_index, t_ns * 1e-9);
                return lab_blame(err, ti->publisher);
            }
            if (now - dead_since > LAB_DEAD_NS * 1e-9 && matched && lab_publisher_hidden(l, t))
                return lab_hidden_publisher_err(l, t, err);
            if (now - dead_since > LAB_DEAD_NS * 1e-9) {
                ives_err_set(err, "lost the %s: its %s writer has not been alive for %g s (lease %g s) while the "
                             "%s waits for run %u at t = %.6f s", lab_service_name(ti->publisher), ti->name,
                             LAB_DEAD_NS * 1e-9, LAB_LEASE_NS * 1e-9, lab_service_name(l->self),
                             (unsigned)run_index, t_ns * 1e-9);
                return lab_blame(err, ti->publisher);
            }
            last_look = !matched;
        } else {
            dead_since = -1.0;
            last_look = false;
        }
        if (deadline < 0)
            deadline = now + l->o.timeout_s;
        else if (now > deadline) {
            ives_err_set(err, "timeout: no %s for run %u at t = %.6f s from the %s within %g s (its writer is "
                         "alive, and silent)", ti->name, (unsigned)run_index, t_ns * 1e-9,
                         lab_service_name(ti->publisher), l->o.timeout_s);
            return lab_blame(err, ti->publisher);
        }
        dds_return_t rc = dds_waitset_wait(in->waitset, NULL, 0, LAB_TICK_NS);
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}

static void lab_read_header(enum ives_topic t, const void *idl_in, struct lab_header *h, uint64_t *hash)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    const char *idl = idl_in;
    memcpy(&h->run_index, idl + ti->off_run_index, sizeof h->run_index);
    memcpy(&h->t_ns, idl + ti->off_t_ns, sizeof h->t_ns);
    memcpy(&h->seq, idl + ti->off_seq, sizeof h->seq);
    memcpy(hash, idl + ti->off_hash, sizeof *hash);
    struct ives_lab_meta *meta = &h->meta;
    memset(meta, 0, sizeof *meta);
    memcpy(&meta->wall_ns, idl + ti->off_wall_ns, sizeof meta->wall_ns);
    meta->ref_wall_ns = meta->ref_t_ns = meta->tau_real_ns = meta->act_latency_ns = -1;
    if (ti->off_ref_wall_ns != SIZE_MAX) {
        memcpy(&meta->ref_wall_ns, idl + ti->off_ref_wall_ns, sizeof meta->ref_wall_ns);
        memcpy(&meta->ref_t_ns, idl + ti->off_ref_t_ns, sizeof meta->ref_t_ns);
    }
    if (ti->off_tau_real_ns != SIZE_MAX) {
        memcpy(&meta->tau_real_ns, idl + ti->off_tau_real_ns, sizeof meta->tau_real_ns);
        memcpy(&meta->act_latency_ns, idl + ti->off_act_latency_ns, sizeof meta->act_latency_ns);
    }
}

/* Fails naming the sample (of topic `what`, from `from`) that came with another scenario's hash. */
static void lab_hash_err(const struct ives_lab *l, const char *what, const struct lab_header *h, uint64_t hash,
                         const char *from, struct ives_err *err)
{
    ives_err_set(err, "%s sample of run %u at t = %.6f s comes from a %.15s with another scenario "
                 "(hash %016" PRIx64 ", ours %016" PRIx64 ")", what, (unsigned)h->run_index, h->t_ns * 1e-9, from,
                 hash, l->hash);
}

ives_return_t lab_take(struct ives_lab *l, dds_entity_t reader, enum ives_topic t, void **loan,
                       struct lab_header *h, struct ives_err *err)
{
    for (;;) {
        void *ptrs[1] = {NULL};
        dds_sample_info_t info;
        dds_return_t n = dds_take(reader, ptrs, &info, 1, 1);
        if (n < 0)
            return ives_err_set(err, "taking %s: %s", t < IVES_NTOPICS ? ives_topic_table[t].name : "ives_run_stats",
                                dds_strretcode(n));
        if (n == 0)
            return IVES_RC_NONE;
        int64_t now = ives_mono_ns();
        const char *run_id = NULL;
        uint64_t hash = 0;
        if (info.valid_data && t < IVES_NTOPICS) {
            run_id = (const char *)ptrs[0] + ives_topic_table[t].off_run_id;
            lab_read_header(t, ptrs[0], h, &hash);
        } else if (info.valid_data) {
            const ives_RunStats *st = ptrs[0];
            run_id = st->run_id;
            memset(h, 0, sizeof *h);
            h->run_index = st->run_index;
            h->t_ns = st->t_ns;
            h->seq = st->seq;
            h->meta.wall_ns = st->wall_ns;
            hash = st->scenario_hash;
        }
        /* another run sharing the partition name: not ours */
        if (!run_id || strncmp(run_id, l->o.run_id, IVES_RUN_ID_MAX) != 0) {
            dds_return_loan(reader, ptrs, n);
            continue;
        }
        /* a writer of another process than the publisher's: dropped before
         * anything in it (hash, values) can be believed or blamed on a peer */
        bool believed;
        if (t < IVES_NTOPICS) {
            believed = lab_pin_writer(l, reader, &l->in[t].pins, (int)ives_topic_table[t].publisher,
                                      info.publication_handle, ives_topic_table[t].name) == 1;
        } else {
            const ives_RunStats *st = ptrs[0];
            int from = -1;
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (strncmp(st->service, lab_service_name(s), sizeof st->service) == 0)
                    from = s;
            believed = lab_pin_writer(l, reader, &l->stats_pins, from, info.publication_handle,
                                      "ives_run_stats") == 1;
        }
        if (!believed) {
            dds_return_loan(reader, ptrs, n);
            continue;
        }
        h->meta.arrival_ns = h->meta.release_ns = now;
        if (hash != l->hash) {
            lab_hash_err(l, t < IVES_NTOPICS ? ives_topic_table[t].name : "ives_run_stats", h, hash,
                         t < IVES_NTOPICS ? lab_service_name(ives_topic_table[t].publisher)
                                          : ((const ives_RunStats *)ptrs[0])->service, err);
            dds_return_loan(reader, ptrs, n);
            return -1;
        }
        *loan = ptrs[0];
        return IVES_RC_OK;
    }
}

void lab_copy_release(struct ives_lab *l, enum ives_topic t)
{
    struct lab_input *in = &l->in[t];
    if (in->copy_loan)
        (void)dds_return_loan(in->reader, &in->copy_loan, 1);
    in->copy_loan = NULL;
    in->copy_len = in->copy_next = 0;
}

ives_return_t lab_take_copy(struct ives_lab *l, enum ives_topic t, const void **idl, struct lab_header *h,
                            struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_input *in = &l->in[t];
    for (;;) {
        while (in->copy_next < in->copy_len) {
            const struct lab_copy_idl *b = in->copy_loan;
            const char *one = (const char *)b->samples._buffer + (size_t)in->copy_next++ * ti->idl_size;
            /* a batch is of one lab run; its samples are checked all the same */
            if (strncmp(one + ti->off_run_id, l->o.run_id, IVES_RUN_ID_MAX) != 0)
                continue;
            uint64_t hash;
            lab_read_header(t, one, h, &hash);
            h->meta.arrival_ns = h->meta.release_ns = in->copy_arrival_ns;
            if (hash != l->hash) {
                lab_hash_err(l, ti->copy_name, h, hash, lab_service_name(ti->publisher), err);
                lab_copy_release(l, t);
                return IVES_RC_ERROR;
            }
            *idl = one;
            return IVES_RC_OK;
        }
        lab_copy_release(l, t);
        void *ptrs[1] = {NULL};
        dds_sample_info_t info;
        dds_return_t n = dds_take(in->reader, ptrs, &info, 1, 1);
        if (n < 0)
            return ives_err_set(err, "taking %s: %s", ti->copy_name, dds_strretcode(n));
        if (n == 0)
            return IVES_RC_NONE;
        const int64_t now = ives_mono_ns();
        const struct lab_copy_idl *b = ptrs[0];
        /* another run's batch, or a foreign writer's (dropped, as lab_take
         * drops a sample, before anything in it is believed) */
        if (!info.valid_data || strncmp(b->run_id, l->o.run_id, IVES_RUN_ID_MAX) != 0 ||
            lab_pin_writer(l, in->reader, &in->pins, (int)ti->publisher, info.publication_handle, ti->copy_name) != 1) {
            dds_return_loan(in->reader, ptrs, n);
            continue;
        }
        in->copy_loan = ptrs[0];
        in->copy_len = b->samples._length;
        in->copy_next = 0;
        in->copy_arrival_ns = now;
    }
}

void ives_lab_distrust(const struct ives_lab_counts *k, int n, uint64_t forged, uint64_t foreign_writers,
                       bool realtime, char *why, size_t size)
{
    uint64_t foreign = forged, late = 0, lost = 0;
    for (int t = 0; t < n; t++) {
        foreign += k[t].foreign;
        late += k[t].late;
        lost += k[t].lost;
    }
    why[0] = '\0';
    if (foreign || foreign_writers)
        snprintf(why, size, "foreign writers were in the lab: %llu met, %llu samples or statuses from them dropped "
                 "(another program in the lab's domain and partition: see the foreign counts and the services' "
                 "logs)", (unsigned long long)foreign_writers, (unsigned long long)foreign);
    else if ((late || lost) && !realtime)
        snprintf(why, size, "in lockstep %llu samples were lost and %llu came late (at or before a sequence "
                 "number already seen)", (unsigned long long)lost, (unsigned long long)late);
}

void lab_count_seq(struct lab_input *in, uint64_t seq)
{
    uint64_t gap;
    in->counts.received++;
    if (ives_seq_take(&in->seq, seq, &gap))
        in->counts.lost += gap;
    else
        in->counts.late++;
}

/* Writes the batch gathered of output t's copy, if it holds a sample. */
static ives_return_t lab_copy_flush(struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    struct lab_output *o = &l->out[t];
    if (o->copy_len == 0)
        return IVES_RC_OK;
    struct lab_copy_idl b;
    memset(&b, 0, sizeof b);
    memcpy(b.run_id, l->o.run_id, sizeof b.run_id); /* both IVES_RUN_ID_MAX, NUL-padded */
    b.wall_ns = ives_mono_ns();
    b.samples._maximum = b.samples._length = (uint32_t)o->copy_len;
    b.samples._buffer = o->copy_samples;
    const int n = o->copy_len;
    o->copy_len = 0;
    dds_return_t rc = dds_write(o->copy_writer, &b);
    if (rc < 0)
        return ives_err_set(err, "writing %s (%d samples): %s", ives_topic_table[t].copy_name, n, dds_strretcode(rc));
    return IVES_RC_OK;
}

ives_return_t ives_lab_put(struct ives_lab *l, enum ives_topic t, uint32_t run_index, const void *sample,
                 const struct ives_lab_meta *meta, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_output *o = &l->out[t];
    if (o->writer <= 0)
        return ives_err_set(err, "the %s does not write %s", lab_service_name(l->self), ti->name);
    /* with a copy, the sample is written where its batch gathers it */
    const bool copy = o->copy_writer > 0;
    char *idl = copy ? o->copy_samples + (size_t)o->copy_len * ti->idl_size : o->idl;
    void *scratch = o->scratch;
    if (copy && ti->scratch_size) {
        if (!o->copy_scratch[o->copy_len] && !(o->copy_scratch[o->copy_len] = malloc(ti->scratch_size)))
            return ives_err_set(err, "out of memory");
        scratch = o->copy_scratch[o->copy_len];
    }
    ti->to_idl(sample, idl, scratch);
    int64_t t_ns = ti->mem_t_ns(sample);
    uint64_t seq = o->seq++;
    strncpy(idl + ti->off_run_id, l->o.run_id, IVES_RUN_ID_MAX);
    memcpy(idl + ti->off_run_index, &run_index, sizeof run_index);
    memcpy(idl + ti->off_t_ns, &t_ns, sizeof t_ns);
    memcpy(idl + ti->off_seq, &seq, sizeof seq);
    memcpy(idl + ti->off_hash, &l->hash, sizeof l->hash);
    int64_t wall = meta && meta->wall_ns > 0 ? meta->wall_ns : ives_mono_ns();
    memcpy(idl + ti->off_wall_ns, &wall, sizeof wall);
    if (ti->off_ref_wall_ns != SIZE_MAX) {
        int64_t rw = meta ? meta->ref_wall_ns : -1, rt = meta ? meta->ref_t_ns : -1;
        memcpy(idl + ti->off_ref_wall_ns, &rw, sizeof rw);
        memcpy(idl + ti->off_ref_t_ns, &rt, sizeof rt);
    }
    if (ti->off_tau_real_ns != SIZE_MAX) {
        int64_t tau = meta ? meta->tau_real_ns : -1, act = meta ? meta->act_latency_ns : -1;
        memcpy(idl + ti->off_tau_real_ns, &tau, sizeof tau);
        memcpy(idl + ti->off_act_latency_ns, &act, sizeof act);
    }
    dds_return_t rc = dds_write(o->writer, idl);
    if (rc < 0)
        return ives_err_set(err, "writing %s of run %u at t = %.6f s: %s", ti->name, (unsigned)run_index,
                            t_ns * 1e-9, dds_strretcode(rc));
    if (copy && ++o->copy_len == o->copy_max)
        return lab_copy_flush(l, t, err);
    return IVES_RC_OK;
}

ives_return_t ives_lab_flush(struct ives_lab *l, struct ives_err *err)
{
    for (int t = 0; t < IVES_NTOPICS; t++)
        if (l->out[t].copy_writer > 0 && lab_copy_flush(l, (enum ives_topic)t, err) < 0)
            return IVES_RC_ERROR;
    return IVES_RC_OK;
}

int ives_lab_copy_batches(struct ives_lab *l, const struct ives_scenario *s, struct ives_err *err)
{
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct lab_output *o = &l->out[t];
        if (o->copy_writer <= 0)
            continue;
        const int period = ives_service_period_steps(s, ives_topic_table[t].publisher);
        int n = s->recorder_batch_steps / (period > 0 ? period : 1);
        n = n < 1 ? 1 : n > ives_BATCH_MAX ? ives_BATCH_MAX : n;
        char *samples = calloc((size_t)n, ives_topic_table[t].idl_size);
        void **scratch = calloc((size_t)n, sizeof *scratch);
        if (!samples || !scratch) {
            free(samples);
            free(scratch);
            return ives_err_set(err, "out of memory");
        }
        lab_copy_free(o);
        o->copy_samples = samples;
        o->copy_scratch = scratch;
        o->copy_max = n;
        o->copy_len = 0;
    }
    return 0;
}

void lab_copy_free(struct lab_output *o)
{
    for (int i = 0; o->copy_scratch && i < o->copy_max; i++)
        free(o->copy_scratch[i]);
    free(o->copy_scratch);
    free(o->copy_samples);
    o->copy_scratch = NULL;
    o->copy_samples = NULL;
    o->copy_max = o->copy_len = 0;
}

void ives_lab_counts(struct ives_lab *l, enum ives_topic t, struct ives_lab_counts *c)
{
    *c = l->in[t].counts;
    c->foreign = lab_pin_foreign(l, &l->in[t].pins);
    pthread_mutex_lock(&l->pin_lock);
    c->foreign_writers = l->in[t].pins.foreign_writers;
    pthread_mutex_unlock(&l->pin_lock);
    c->foreign_writers += lab_pin_watch_foreign(l, t);
}
