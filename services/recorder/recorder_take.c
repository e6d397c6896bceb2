/*
 * recorder_take: what the recorder does with each sample, in either mode
 * (recorder.h): the run's result, opened per run and fed with the plant's
 * records (ives_run_result: RMS, records, spectra), and the topic CSV row.
 * Shared by the lockstep path (recorder_service.c) and the real-time one
 * (recorder_rt.c).
 */
#include "recorder.h"

int recorder_begin_run(struct ives_service_ctx *c, struct recorder *r, uint32_t run, struct ives_err *err)
{
    const struct ives_run_spec *spec = &c->specs[run];
    return ives_run_result_begin(&r->results[run], &c->s, spec,
                                 spec->structure == PLANT_ASS_DVAS ? r->gains[spec->case_no - 1].name : NULL,
                                 ives_report_out_staging(&r->out), err);
}

int recorder_take(struct recorder *r, enum ives_topic t, uint32_t run, const void *sample,
                  const struct ives_lab_meta *meta, struct ives_err *err)
{
    if (t == IVES_T_PLANT_STATE) {
        const struct ives_plant_msg *m = sample;
        if (ives_run_result_append(&r->results[run], m->rec, (size_t)m->n_rec, err) < 0)
            return -1;
        ives_run_result_actuation(&r->results[run], &m->st.act);
    }
    if (r->csv_open && recorder_csv_write(&r->csv, t, run, sample, meta, err) < 0)
        return -1;
    return 0;
}
