/* gm_balance.c -- the harmonic balance's samples of the model (gm_balance.h).
 *
 * The balance needs, at N time samples of a trial periodic solution, the accelerations and their
 * Jacobians with respect to the vibration and its rate: N (4 nq + 1) evaluations of the model.
 * Building those states as arrays in Python cost twice the evaluations themselves; here each
 * state is formed in place, one coordinate perturbed at a time, and gm_evaluate -- the model's
 * own equations, as the integrators step them -- is called on it.  The arithmetic of the state
 * and of the differences is written in the order of the numpy formulation it replaces
 * (physics/steady/gear.py and system.py), so both give the same numbers. */
#include "gm_balance.h"

#include <math.h>

#include "gm_internal.h"
#include "gm_housing.h"
#include "gm_housing_build.h"
#include "gm_ring_build.h"
#include "gm_three_d_build.h"

#include <stdlib.h>

/* The largest model's coordinates (the balance model's handle checks its nq against it): the
 * planar ones of GM_MAX_PLANETS or the 3-D ones of GM3_MAX_PLANETS, an elastic ring's modes and a
 * flexible housing's.  Four such vectors sit on the stack of a sample (some 30 kB). */
#define PLANAR_DOF (3 * (GM_MAX_PLANETS + 3))
#define DOF_3D (6 * (GM3_MAX_PLANETS + 3))
#define MAX_DOF ((PLANAR_DOF > DOF_3D ? PLANAR_DOF : DOF_3D) + GMR_MAX_MODES + GMH_MAX_MODES)

/* q = (q0 + vn t) + x and v = vn + xv, with x[j] replaced by xj (a perturbed coordinate) when
 * j >= 0 -- the numpy order: the perturbation is added to the vibration, not to the angle. */
static void state_of(int nq, double t, const double *q0, const double *vn, const double *x, const double *xv,
                     int jx, double xj, int jv, double vj, double *q, double *v) {
    for (int i = 0; i < nq; i++) {
        q[i] = (q0[i] + t * vn[i]) + (i == jx ? xj : x[i]);
        v[i] = vn[i] + (i == jv ? vj : xv[i]);
    }
}

/* The samples of gm_balance_samples on the arrays d (the plain ones, or with the elastic ring's). */
static void samples_on(const gm_arrays_t *d, int K, const double *t, const double *x, const double *v,
                       const double *q0, const double *vn, const double *tref0, const double *U, const double *hx,
                       const double *hv, int central, double *F, double *JX, double *JV) {
    const int nq = d->nq;
    double q[MAX_DOF], vv[MAX_DOF], tref[3], ap[MAX_DOF], am[MAX_DOF];
    double rec[GM_REC_MAX];
    for (int k = 0; k < K; k++) {
        const double tk = t[k], *xk = x + (size_t)k * nq, *vk = v + (size_t)k * nq;
        for (int j = 0; j < 3; j++) tref[j] = tref0[j] + tk * U[U_SPEED + j];
        state_of(nq, tk, q0, vn, xk, vk, -1, 0.0, -1, 0.0, q, vv);
        gm_evaluate(d, q, vv, tref, U, F + (size_t)k * nq, rec, 0);
        if (!JX || !JV) continue;
        double *jx = JX + (size_t)k * nq * nq, *jv = JV + (size_t)k * nq * nq;
        const double *f0 = F + (size_t)k * nq;
        if (!central) {
            /* forward differences from the sample's own accelerations: half the evaluations */
            for (int j = 0; j < nq; j++) {
                state_of(nq, tk, q0, vn, xk, vk, j, xk[j] + hx[j], -1, 0.0, q, vv);
                gm_evaluate(d, q, vv, tref, U, ap, rec, 0);
                for (int i = 0; i < nq; i++) jx[(size_t)i * nq + j] = (ap[i] - f0[i]) / hx[j];
                state_of(nq, tk, q0, vn, xk, vk, -1, 0.0, j, vk[j] + hv[j], q, vv);
                gm_evaluate(d, q, vv, tref, U, ap, rec, 0);
                for (int i = 0; i < nq; i++) jv[(size_t)i * nq + j] = (ap[i] - f0[i]) / hv[j];
            }
            continue;
        }
        for (int j = 0; j < nq; j++) {
            state_of(nq, tk, q0, vn, xk, vk, j, xk[j] + hx[j], -1, 0.0, q, vv);
            gm_evaluate(d, q, vv, tref, U, ap, rec, 0);
            state_of(nq, tk, q0, vn, xk, vk, j, xk[j] - hx[j], -1, 0.0, q, vv);
            gm_evaluate(d, q, vv, tref, U, am, rec, 0);
            for (int i = 0; i < nq; i++) jx[(size_t)i * nq + j] = (ap[i] - am[i]) / (2.0 * hx[j]);
            state_of(nq, tk, q0, vn, xk, vk, -1, 0.0, j, vk[j] + hv[j], q, vv);
            gm_evaluate(d, q, vv, tref, U, ap, rec, 0);
            state_of(nq, tk, q0, vn, xk, vk, -1, 0.0, j, vk[j] - hv[j], q, vv);
            gm_evaluate(d, q, vv, tref, U, am, rec, 0);
            for (int i = 0; i < nq; i++) jv[(size_t)i * nq + j] = (ap[i] - am[i]) / (2.0 * hv[j]);
        }
    }
}

GM_API void gm_balance_samples(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                               const double *ET, const int *MODE, int K, const double *t, const double *x,
                               const double *v, const double *q0, const double *vn, const double *tref0,
                               const double *U, const double *hx, const double *hv, int central, double *F,
                               double *JX, double *JV) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    samples_on(&d, K, t, x, v, q0, vn, tref0, U, hx, hv, central, F, JX, JV);
}

/* The statistics of one column of K values: mean, RMS, alternating RMS (the standard deviation,
 * two passes as numpy's std), max, min, the fraction <= 0 (out of contact) and the fraction > 0
 * (in contact) -- the same numbers as the numpy reductions of physics/steady/api.py's record. */
static void column_statistics(int K, const double *f, int stride, double *out) {
    double sum = 0.0, sq = 0.0, hi = f[0], lo = f[0];
    int off = 0, on = 0;
    for (int k = 0; k < K; k++) {
        const double a = f[(size_t)k * stride];
        sum += a;
        sq += a * a;
        if (a > hi) hi = a;
        if (a < lo) lo = a;
        off += a <= 0.0;
        on += a > 0.0;
    }
    const double mean = sum / K;
    double var = 0.0;
    for (int k = 0; k < K; k++) {
        const double d = f[(size_t)k * stride] - mean;
        var += d * d;
    }
    out[0] = mean;
    out[1] = sqrt(sq / K);
    out[2] = sqrt(var / K);
    out[3] = hi;
    out[4] = lo;
    out[5] = (double)off / K;
    out[6] = (double)on / K;
}

/* The dense record of gm_balance_dense on the arrays d (the plain ones, or a balance model's): the
 * mesh forces are the planar record's first 4 n values in every model (gm_internal.h gm_rec_size). */
static void dense_on(const gm_arrays_t *d, int K, const double *t, const double *x, const double *v,
                     const double *q0, const double *vn, const double *tref0, const double *U, int loaded_b,
                     double *force, double *back, double *stats) {
    const int nq = d->nq, n = d->n, two_n = 2 * n;
    /* the recorded row's mesh forces: sun-planet flank A 1..n, flank B 1..n, ring-planet A, B */
    const int a = loaded_b ? 1 : 0, b = 1 - a;
    double q[MAX_DOF], vv[MAX_DOF], tref[3], acc[MAX_DOF], rec[GM_REC_MAX];
    for (int k = 0; k < K; k++) {
        const double tk = t[k];
        for (int j = 0; j < 3; j++) tref[j] = tref0[j] + tk * U[U_SPEED + j];
        state_of(nq, tk, q0, vn, x + (size_t)k * nq, v + (size_t)k * nq, -1, 0.0, -1, 0.0, q, vv);
        gm_evaluate(d, q, vv, tref, U, acc, rec, 1);
        double *fk = force + (size_t)k * two_n, *bk = back + (size_t)k * two_n;
        for (int i = 0; i < n; i++) {
            fk[i] = rec[a * n + i];
            fk[n + i] = rec[(2 + a) * n + i];
            bk[i] = rec[b * n + i];
            bk[n + i] = rec[(2 + b) * n + i];
        }
    }
    /* stats: 8 rows of 2 n -- mean, RMS, alternating RMS, peak, min, loss fraction of the loaded
     * flank's force; back-side contact fraction (row 7, from back's > 0) */
    double col[7];
    for (int c = 0; c < two_n; c++) {
        column_statistics(K, force + c, two_n, col);
        for (int r = 0; r < 6; r++) stats[(size_t)r * two_n + c] = col[r];
        column_statistics(K, back + c, two_n, col);
        stats[(size_t)6 * two_n + c] = col[6];
    }
}

GM_API void gm_balance_dense(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                             const double *ET, const int *MODE, int K, const double *t, const double *x,
                             const double *v, const double *q0, const double *vn, const double *tref0,
                             const double *U, int loaded_b, double *force, double *back, double *stats) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    dense_on(&d, K, t, x, v, q0, vn, tref0, U, loaded_b, force, back, stats);
}

/* sum_m q(m) u_a(m) u_b(m) for u = cos or sin (ta, tb: 0 cos, 1 sin) of k_a, k_b from the
 * Fourier sums C, S of q at k_a + k_b (plus) and k_a - k_b (minus), by the product formulas:
 * cm * X[minus] + cp * X[plus] with X = C (cos cos, sin sin) or S (sin cos, cos sin). */
static void product(int ta, int tb, int *use_sin, double *cm, double *cp) {
    *use_sin = ta != tb;
    if (ta == 0 && tb == 0) { *cm = 0.5; *cp = 0.5; }
    else if (ta == 1 && tb == 1) { *cm = 0.5; *cp = -0.5; }
    else if (ta == 1) { *cm = 0.5; *cp = 0.5; }       /* sin a cos b */
    else { *cm = -0.5; *cp = 0.5; }                    /* cos a sin b */
}

GM_API void gm_balance_jacobian(int nb, int n, int N, const int *type, const int *k, const double *w, const int *row,
                                const double *CG, const double *SG, const double *CH, const double *SH, double T,
                                double *J) {
    const size_t nn = (size_t)n * n;
    const double two_pi = 2.0 * 3.14159265358979323846;
    for (int a = 0; a < nb; a++) {
        for (int b = 0; b < nb; b++) {
            size_t plus = (size_t)row[(k[a] + k[b]) % N] * nn, minus = (size_t)row[((k[a] - k[b]) % N + N) % N] * nn;
            int sg, sh;
            double gm, gp, hm, hp;
            product(type[a], type[b], &sg, &gm, &gp);
            /* the derivative of basis function b: cos -> -2 pi k sin, sin -> 2 pi k cos */
            product(type[a], 1 - type[b], &sh, &hm, &hp);
            double db = (type[b] == 0 ? -two_pi : two_pi) * k[b] / T;
            hm *= db;
            hp *= db;
            const double *G = sg ? SG : CG, *H = sh ? SH : CH;
            const double *Gm = G + minus, *Gp = G + plus, *Hm = H + minus, *Hp = H + plus;
            double wa = -w[a];
            for (int i = 0; i < n; i++) {
                double *row = J + (((size_t)a * n + i) * nb + b) * n;
                size_t o = (size_t)i * n;
                for (int j = 0; j < n; j++)
                    row[j] = wa * ((gm * Gm[o + j] + gp * Gp[o + j]) + (hm * Hm[o + j] + hp * Hp[o + j]));
            }
        }
    }
}

/* -- the balance model: 3-D, elastic ring, flexible housing (docs/steady-state.md) ---------------
 * The 3-D model's out-of-plane coordinates, an elastic ring's modes and a flexible housing's modes
 * are more coordinates of the same residual: their arrays are built here from the gear-set text
 * the time-domain model was built from (gm_three_d_build.h, gm_ring_build.h, gm_housing_build.h:
 * the builders gm_model.c runs) and joined to the plain arrays at each call, in the time domain's
 * order (planar, out-of-plane, ring modes, housing modes), so the balance's samples run
 * gm_evaluate on the complete arrays the time domain steps (but for the stepped waves' switching
 * instants, which the planar balance does not see either). */
struct gm_balance_model {
    int n, nq, on3, onr, onh;
    gm3_arrays_t x3;
    gm_three_d x3g;
    gmr_arrays_t xr;
    gmh_arrays_t xh;
};

static void model_free(gm_balance_model *h) {
    if (!h) return;
    gm3_free(&h->x3);
    gmr_free(&h->xr);
    gmh_free(&h->xh);
    free(h);
}

GM_API gm_balance_model *gm_balance_model_new(const char *text, int n, const int *MODE, char *err, size_t errlen) {
    if (errlen) err[0] = 0;
    gm_gearset *gs = malloc(sizeof(gm_gearset));
    gm_balance_model *h = calloc(1, sizeof(gm_balance_model));
    if (!gs || !h) {
        gm_put(err, errlen, "harmonic balance: out of memory");
        free(gs);
        free(h);
        return NULL;
    }
    int bad = gm_gearset_parse(text, gs, err, errlen);
    if (!bad && gs->planets != n) {
        gm_put(err, errlen, "harmonic balance: the gear-set text has %d planets, the model %d", gs->planets, n);
        bad = 1;
    }
    int nq = 3 * (n + 3);
    if (!bad && gs->x3.on) {
        bad = gm3_build(gs, &h->x3, &h->x3g, err, errlen);
        h->on3 = !bad;
        nq += 3 * (n + 3);
    }
    if (!bad && gs->xr.on) {
        bad = gmr_build(gs, &h->xr, nq, err, errlen);
        h->onr = !bad;
        if (!bad) nq += h->xr.ne;
    }
    if (!bad && gs->xh.on) {
        bad = gmh_build(gs, &h->xh, nq, err, errlen);
        if (!bad) {
            gmh_finish(&h->xh, MODE);   /* which seats turn a torsional spring: the model's MODE */
            h->onh = 1;
            nq += h->xh.ne;
        }
    }
    if (!bad && !(h->on3 || h->onr || h->onh)) {
        gm_put(err, errlen, "harmonic balance: the gear-set text has neither the 3-D model, the elastic ring nor the "
               "flexible housing (the plain arrays need no handle)");
        bad = 1;
    }
    if (!bad && nq > MAX_DOF) {
        gm_put(err, errlen, "harmonic balance: %d coordinates, at most %d", nq, MAX_DOF);
        bad = 1;
    }
    free(gs);
    h->n = n;
    h->nq = nq;
    if (bad) {
        model_free(h);
        return NULL;
    }
    (void)gmr_verlet_omega;   /* the time domain's, not used here */
    (void)gmh_step_omega;
    return h;
}

GM_API void gm_balance_model_free(gm_balance_model *h) { model_free(h); }

/* The plain arrays joined to the handle's parts (gm_model.c's order of the coordinates). */
static gm_arrays_t model_arrays(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                const double *PL, const double *KT, const double *ET, const int *MODE) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    d.x3 = h->on3 ? &h->x3 : NULL;
    d.xr = h->onr ? &h->xr : NULL;
    d.xh = h->onh ? &h->xh : NULL;
    d.nq = h->nq;
    return d;
}

/* The parts of the model, into parts[GM_BALANCE_PARTS] (gm_balance.h) */
GM_API int gm_balance_model_parts(const gm_balance_model *h, int *parts) {
    const gm_three_d *g = h->on3 ? h->x3.g : NULL;
    for (int i = 0; i < GM_BALANCE_PARTS; i++) parts[i] = 0;
    parts[0] = h->nq;
    parts[1] = h->on3 ? h->x3.n3 : 0;
    parts[2] = h->onr ? h->xr.ne : 0;
    parts[3] = h->onr ? h->xr.ne - h->xr.nip : 0;
    parts[4] = h->onh ? h->xh.ne : 0;
    gm_arrays_t d = {0};
    d.n = h->n;
    d.x3 = h->on3 ? &h->x3 : NULL;
    d.xr = h->onr ? &h->xr : NULL;
    parts[5] = gm_rec_size(&d);
    if (g) {
        const int nb = h->n + 3;
        parts[6] = h->x3.slices;
        parts[7] = g->roller_slices;
        for (int b = 0; b < g->n_axial_gap && b < nb; b++) parts[8] += g->axial_gap_m[b] > 0.0;
        for (int b = 0; g->n_station_gap && b < nb; b++) parts[9] += g->station_gap_m[2 * b] >= 0.0;
        parts[10] = g->double_helical;
        for (int b = 0; g->n_wobble && b < nb && b < 30; b++)
            if (g->wobble[2 * b] != 0.0) parts[11] |= 1 << b;
        for (int i = 0; i < g->n_bore; i++) parts[12] |= g->bore[i] != 0.0;
    }
    return h->nq;
}

/* The 3-D model's face widths of the sun and ring mesh [m] into w[2] (0 without the 3-D model). */
GM_API void gm_balance_model_face_widths(const gm_balance_model *h, double *w) {
    w[0] = h->on3 ? h->x3.g->face_width_m[0] : 0.0;
    w[1] = h->on3 ? h->x3.g->face_width_m[1] : 0.0;
}

/* The elastic ring's modes: their number; into amplitude (when not NULL, one a mode) the largest
 * of |W|, |V|, |B| [m per unit modal coordinate]: the scale of a modal coordinate is a deflection
 * over it.  (An out-of-plane mode's W is its axial deflection, B its twist times the radius.) */
GM_API int gm_balance_model_ring_modes(const gm_balance_model *h, double *amplitude) {
    if (!h->onr) return 0;
    const gmr_arrays_t *xr = &h->xr;
    for (int j = 0; amplitude && j < xr->ne; j++) {
        double a = fabs(xr->W[j]), b = fabs(xr->V[j]), c = fabs(xr->B[j]);
        amplitude[j] = a > b ? (a > c ? a : c) : (b > c ? b : c);
    }
    return xr->ne;
}

/* The largest nodal diameter of the ring's modes (the balance's sidebands must reach it) and, when
 * nd is not NULL, each mode's into nd (one a mode); the number of supports (bolts) into supports. */
GM_API int gm_balance_model_nodal_diameters(const gm_balance_model *h, int *nd, int *supports) {
    int top = 0;
    if (supports) *supports = h->onr ? h->xr.ns : 0;
    if (!h->onr) return 0;
    const gmr_arrays_t *xr = &h->xr;
    for (int j = 0; j < xr->ne; j++) {
        if (nd) nd[j] = xr->nd[j];
        if (xr->nd[j] > top) top = xr->nd[j];
    }
    return top;
}

/* The flexible housing's modes: their number; into seat (when not NULL, 9 a mode: x, y [m],
 * theta [rad] of the carrier's, ring's and sun's seat per unit modal coordinate, housing axes) and
 * seat3 (when not NULL, 9 a mode: z [m], tilt_x, tilt_y [rad] of the three seats; 0 for seats of
 * three directions). */
GM_API int gm_balance_model_housing_modes(const gm_balance_model *h, double *seat, double *seat3) {
    if (!h->onh) return 0;
    const gmh_arrays_t *xh = &h->xh;
    const double *phi3 = gmh_phi3(xh);
    for (int j = 0; j < xh->ne; j++)
        for (int i = 0; i < 9; i++) {
            if (seat) seat[9 * j + i] = xh->phi[(size_t)9 * j + i];
            if (seat3) seat3[9 * j + i] = phi3[(size_t)GMH_MODE3 * j + i];
        }
    return xh->ne;
}

GM_API void gm_balance_model_samples(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                     const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                     const double *t, const double *x, const double *v, const double *q0,
                                     const double *vn, const double *tref0, const double *U, const double *hx,
                                     const double *hv, int central, double *F, double *JX, double *JV) {
    gm_arrays_t d = model_arrays(h, n, m, P, C, PL, KT, ET, MODE);
    samples_on(&d, K, t, x, v, q0, vn, tref0, U, hx, hv, central, F, JX, JV);
}

GM_API void gm_balance_model_evaluate(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                      const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                      const double *Q, const double *V, const double *TREF, const double *U,
                                      double *A, double *REC) {
    gm_arrays_t d = model_arrays(h, n, m, P, C, PL, KT, ET, MODE);
    const int nq = d.nq, n_rec = gm_rec_size(&d);
    for (int k = 0; k < K; k++)
        gm_evaluate(&d, Q + (size_t)k * nq, V + (size_t)k * nq, TREF + (size_t)k * 3, U, A + (size_t)k * nq,
                    REC + (size_t)k * n_rec, 1);
}

GM_API void gm_balance_model_dense(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                   const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                   const double *t, const double *x, const double *v, const double *q0,
                                   const double *vn, const double *tref0, const double *U, int loaded_b,
                                   double *force, double *back, double *stats) {
    gm_arrays_t d = model_arrays(h, n, m, P, C, PL, KT, ET, MODE);
    dense_on(&d, K, t, x, v, q0, vn, tref0, U, loaded_b, force, back, stats);
}

/* -- face slices: each slice's offset from its flank's centre compression ----------------------
 * The kernel's slice i of helix h of a flank compresses by d_i = c + sigma_h (dh_row . q) +
 * theta_w s_i (gm_kernel.c x3_slices, x3_slice_tilt; docs/three-d-dynamics.md "Face-sliced
 * meshes"), c the flank's centre compression the record carries.  The balance's saltations need
 * each d_i (physics/steady/saltation.py); the record has only the flank's sums, so the tilt and
 * the half difference are formed here from the same rows, with the kernel's own projections
 * (gm_internal.h gm3_oop_dot, gm3_wobble). */
#define SLICE_INV_TWO_PI (1.0 / (2.0 * 3.14159265358979323846))   /* as gm_kernel.c's INV_TWO_PI */

GM_API int gm_balance_model_slices(const gm_balance_model *h, int m, const double *P, const double *PL,
                                   const double *KT, const double *ET, int K, const double *Q, const double *V,
                                   double *terms, double *offsets) {
    if (!h->on3 || !h->x3.slices) return 0;
    const gm3_arrays_t *x3 = &h->x3;
    const gm_three_d *g = x3->g;
    const int n = h->n, nq = h->nq, ns = x3->slices, has_te = terms && P[P_HAS_TE] > 0.0;   /* P: with terms */
    if (offsets)
        for (int mesh = 0; mesh < 2; mesh++)
            for (int i = 0; i < ns; i++) offsets[mesh * ns + i] = x3->slice_s[mesh][i];
    for (int s = 0; terms && s < K; s++) {
        const double *q = Q + (size_t)s * nq, *v = V + (size_t)s * nq;
        double *out = terms + (size_t)s * 16 * n;
        /* the mesh clocks and their rates (gm_kernel.c evaluate: relative to the carrier) */
        const double tau_s = P[P_ZS] * (q[8] - q[2]) * SLICE_INV_TWO_PI, tau_r = -P[P_ZR] * (q[5] - q[2]) * SLICE_INV_TWO_PI;
        const double phv_s = v[8] - v[2], phv_r = v[5] - v[2];
        for (int k = 0; k < n; k++) {
            const double *L = PL + (size_t)k * GM_NL;
            const int pat = x3->nqp + 3 * (3 + k);
            const double ts = tau_s - L[L_GS], tr = tau_r - L[L_GR];
            /* each flank's stiffness at its clock (sun A, sun B, ring A, ring B) and the static
             * TE's rate e' (te enters the drive flank's compression as -e, the back flank's as +e) */
            const double kf[4] = {gm_table(KT + K_SUN * m, m, ts, gm_cubic(P, K_SUN)),
                                  P[P_KB_S] * gm_table(KT + K_SUN_BACK * m, m, tau_s - L[L_GSB], gm_cubic(P, K_SUN_BACK)),
                                  gm_table(KT + K_RING * m, m, tr, gm_cubic(P, K_RING)),
                                  P[P_KB_R] * gm_table(KT + K_RING_BACK * m, m, tau_r - L[L_GRB], gm_cubic(P, K_RING_BACK))};
            const double ev_s = has_te ? gm_table_slope(ET + E_SUN * m, m, ts, gm_cubic(P, GM_CUBIC_E(E_SUN))) * P[P_ZS] * phv_s * SLICE_INV_TWO_PI : 0.0;
            const double ev_r = has_te ? -gm_table_slope(ET + E_RING * m, m, tr, gm_cubic(P, GM_CUBIC_E(E_RING))) * P[P_ZR] * phv_r * SLICE_INV_TWO_PI : 0.0;
            for (int mesh = 0; mesh < 2; mesh++) {
                const int gat = x3->nqp + 3 * (mesh == 0 ? GM_SUN : GM_RING);
                const double ev = mesh == 0 ? ev_s : ev_r;
                for (int fl = 0; fl < 2; fl++) {
                    const int i = 4 * k + 2 * mesh + fl;
                    const double *trow = g->tilt_row + (size_t)i * GM3_ROW;
                    double th = gm3_oop_dot(trow, q, gat, pat);
                    if (g->n_tilt_offset) th += g->tilt_offset[i];
                    if (g->n_wobble) {
                        double eg[2], ep[2];
                        gm3_wobble(g, q, mesh == 0 ? GM_SUN : GM_RING, eg);
                        gm3_wobble(g, q, 3 + k, ep);
                        th += trow[1] * eg[0] + trow[2] * eg[1] + trow[4] * ep[0] + trow[5] * ep[1];
                    }
                    out[4 * i] = th;
                    out[4 * i + 1] = g->double_helical ? gm3_oop_dot(g->dh_row + (size_t)i * GM3_ROW, q, gat, pat) : 0.0;
                    out[4 * i + 2] = kf[2 * mesh + fl];
                    out[4 * i + 3] = fl == 0 ? ev : -ev;
                }
            }
        }
    }
    return ns;
}
