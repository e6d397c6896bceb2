/*
 * ives_lab_topics: the topic table of the lab and the conversions between
 * the IDL samples (idl/ives.idl) and the in-memory structs of
 * common/ives_signals.h. Internal to common/lab.
 */
#ifndef IVES_LAB_TOPICS_H
#define IVES_LAB_TOPICS_H

#include <stddef.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_lab.h"

struct ives_topic_info {
    const char *name;                    /* DDS topic name */
    const dds_topic_descriptor_t *desc;  /* idlc's descriptor */
    size_t idl_size;                     /* sizeof the IDL struct */
    size_t mem_size;                     /* sizeof the in-memory struct */
    size_t scratch_size;                 /* sequence buffers for to_idl */
    enum ives_service publisher;
    /* The header every IDL struct starts with (idl/ives.idl), and the wall
     * stamps some carry besides (SIZE_MAX: this topic has none). */
    size_t off_run_id, off_run_index, off_t_ns, off_seq, off_hash, off_wall_ns;
    size_t off_ref_wall_ns, off_ref_t_ns, off_tau_real_ns, off_act_latency_ns;
    /* Checks an arrived sample (sizes, NaN, Inf) and copies it out. */
    int (*to_mem)(const void *idl, void *mem, struct ives_err *err);
    /* Fills the IDL sample's payload; sequences point into scratch or mem. */
    void (*to_idl)(const void *mem, void *idl, void *scratch);
    int64_t (*mem_t_ns)(const void *mem);
    /* The recorder's copy of the topic (idl/ives.idl, "The recorder's
     * copies"): its topic name and idlc's descriptor of its batch. */
    const char *copy_name;
    const dds_topic_descriptor_t *copy_desc;
};

/* The layout every batch of idl/ives.idl shares (ives_PlantStateBatch, ...;
 * checked in ives_lab_topics.c), so that one code reads and writes all
 * five: the samples are `samples._length` IDL structs of the topic, each
 * `idl_size` bytes. */
struct lab_copy_idl {
    char run_id[IVES_RUN_ID_MAX];
    int64_t wall_ns;
    struct {
        uint32_t _maximum, _length;
        void *_buffer;
        bool _release;
    } samples;
};

extern const struct ives_topic_info ives_topic_table[IVES_NTOPICS];

#endif
