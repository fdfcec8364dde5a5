/* cs_stepper.c -- the Jacobi macro step over FMI function pointers (cs_stepper.h says why). The
 * order of operations is Master.step's for the Jacobi algorithm (fmu_gearbox/cosim/master.py), so
 * both paths give the same numbers; tests/cosim hold them together. */
#include "cs_stepper.h"

#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define FMI2_WARNING 1

GM_API int cs_record_width(const cs_plan *p) {
    int w = 0;
    for (int i = 0; i < p->n_inst; i++) {
        const cs_instance *s = &p->inst[i];
        w += s->n_real + s->n_int + s->n_bool + s->n_in;
    }
    return w;
}

static int fail(cs_plan *p, int inst, int call, int status, long long k) {
    p->fail_instance = inst;
    p->fail_call = call;
    p->fail_status = status;
    p->fail_step = k;
    return 1;
}

/* Hand one link's value on (an override replaces it); marks its target to be set. */
static void transfer(const cs_plan *p, const cs_link *l, unsigned char *dirty) {
    double v = l->has_override ? l->override_value : p->inst[l->source].real_val[l->source_pos];
    p->inst[l->target].in_val[l->target_pos] = v;
    dirty[l->target] = 1;
}

/* One setter call per marked target with all its linked inputs. */
static int set_marked(cs_plan *p, unsigned char *dirty, long long k, int call) {
    for (int i = 0; i < p->n_inst; i++) {
        if (!dirty[i]) continue;
        dirty[i] = 0;
        cs_instance *s = &p->inst[i];
        int st = s->set_real(s->component, s->in_vr, (size_t)s->n_in, s->in_val);
        if (st > FMI2_WARNING) return fail(p, i, call, st, k);
    }
    return 0;
}

static int macro_step(cs_plan *p, long long k) {
    long long t_ns = k * p->step_ns;
    p->fail_after = 0;
    for (int i = 0; i < p->n_inst; i++) {
        cs_instance *s = &p->inst[i];
        if (k % s->multiple) continue;
        if (s->n_extra) {
            int st = s->set_real(s->component, s->extra_vr, (size_t)s->n_extra, s->extra_val);
            if (st > FMI2_WARNING) return fail(p, i, CS_CALL_SET_EXTRA, st, k);
        }
        long long h_ns = (long long)s->multiple * p->step_ns;
        /* h as the difference of the two communication points' doubles (Master._do_step: then t + h
         * is exactly the next point's double, as libcosim computes it) */
        double t = (double)t_ns / 1e9;
        double h = (double)(t_ns + h_ns) / 1e9 - t;
        int st = s->do_step(s->component, t, h, s->no_set_prior);
        if (st > FMI2_WARNING) return fail(p, i, CS_CALL_DO_STEP, st, k);
        p->fail_after++;
    }
    long long next = k + 1;
    for (int i = 0; i < p->n_inst; i++) {
        cs_instance *s = &p->inst[i];
        if (next % s->multiple) continue;
        int st = 0;
        if (s->n_real) st = s->get_real(s->component, s->real_vr, (size_t)s->n_real, s->real_val);
        if (st <= FMI2_WARNING && s->n_int) st = s->get_integer(s->component, s->int_vr, (size_t)s->n_int, s->int_val);
        if (st <= FMI2_WARNING && s->n_bool) st = s->get_boolean(s->component, s->bool_vr, (size_t)s->n_bool, s->bool_val);
        if (st > FMI2_WARNING) return fail(p, i, CS_CALL_GET, st, next);
    }
    unsigned char dirty[256];
    memset(dirty, 0, sizeof dirty);
    for (int l = 0; l < p->n_links; l++)
        if (next % p->links[l].period == 0) transfer(p, &p->links[l], dirty);
    if (set_marked(p, dirty, next, CS_CALL_SET)) return 1;
    for (int g = 0; g < p->n_stages; g++) {
        const cs_stage *stage = &p->stages[g];
        int due = 0;
        for (int j = 0; j < stage->n_links; j++) due |= next % p->links[stage->links[j]].period == 0;
        if (!due) continue;
        cs_instance *s = &p->inst[stage->source];
        for (int j = 0; j < stage->n_pos; j++) {
            /* one value at a time into its place in the read buffer (a handful per stage) */
            int pos = stage->pos[j];
            int st = s->get_real(s->component, &s->real_vr[pos], 1, &s->real_val[pos]);
            if (st > FMI2_WARNING) return fail(p, stage->source, CS_CALL_GET_FEEDTHROUGH, st, next);
        }
        for (int j = 0; j < stage->n_links; j++) {
            const cs_link *l = &p->links[stage->links[j]];
            if (next % l->period == 0) transfer(p, l, dirty);
        }
        if (set_marked(p, dirty, next, CS_CALL_SET)) return 1;
    }
    return 0;
}

/* The record rows are written with non-temporal stores where the processor has them (SSE2): the
 * rows go to memory without being read into this core's cache first.  Why: an observer reads
 * them on another core (the MCAP logger's writer thread, while the next block runs), so ordinary
 * stores found each line in that core's cache and paid to take it back -- measured on
 * helicopter_loop, recording a row cost 0.39 us a step with four buffers in turn, and 0.1 us with
 * these stores, one buffer or four.  The sfence at the end of a call makes
 * them visible before the caller hands the block on. */
#if defined(__SSE2__)
static void put(double *dst, const double *src, int n) {
    for (int j = 0; j < n; j++) {
        long long bits;
        memcpy(&bits, &src[j], sizeof bits);
        _mm_stream_si64((long long *)&dst[j], bits);
    }
}
static void put1(double *dst, double v) {
    long long bits;
    memcpy(&bits, &v, sizeof bits);
    _mm_stream_si64((long long *)dst, bits);
}
static void fence(void) { _mm_sfence(); }
#else
static void put(double *dst, const double *src, int n) { memcpy(dst, src, sizeof(double) * (size_t)n); }
static void put1(double *dst, double v) { *dst = v; }
static void fence(void) {}
#endif

static void record(const cs_plan *p, double *row) {
    for (int i = 0; i < p->n_inst; i++) {
        const cs_instance *s = &p->inst[i];
        put(row, s->real_val, s->n_real);
        row += s->n_real;
        for (int j = 0; j < s->n_int; j++) put1(row++, s->int_val[j]);
        for (int j = 0; j < s->n_bool; j++) put1(row++, s->bool_val[j]);
        put(row, s->in_val, s->n_in);
        row += s->n_in;
    }
}

GM_API int cs_run(cs_plan *p, long long k0, int n, double *rec) {
    if (p->n_inst > 256) return fail(p, -1, 0, 3, k0), 0;
    int width = rec ? cs_record_width(p) : 0;
    for (int i = 0; i < n; i++) {
        if (macro_step(p, k0 + i)) { if (rec) fence(); return i; }
        if (rec) record(p, rec + (size_t)i * width);
    }
    if (rec) fence();
    return n;
}
