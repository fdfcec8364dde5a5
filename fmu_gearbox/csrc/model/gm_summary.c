/* gm_summary.c -- the run summary: statistics of every sample since gm_summary_start, in memory
 * that does not grow with the run (layout: gm_model.h GS_*).
 *
 * `fmu-gearbox simulate` reports load sharing, force and TE extremes, contact fractions, bearing
 * forces and the power balance of runs of any length.  Keeping every step and reducing afterwards
 * (physics/dynamics/results.py RunResult, the readable twin the tests hold this file to) costs
 * memory in proportion to the run; here each sample of the integrators' grid is folded into
 * running minima, maxima, sums and trapezoidal integrals as the kernel passes it, and each mesh
 * cycle's shares into the load-sharing extremes as the cycle completes.
 *
 * The samples are the integrators' own (gm_kernel.c): a call's start and the end of each step,
 * each grid time once (a call's start is the previous call's end, taken only for the very first
 * sample).  A sample enters when its time is >= the summary's start time (the transient left
 * out).  The mesh cycle of the first sample and the cycle still running at the end are not
 * complete and do not enter the load sharing (RunResult's rule).
 */
#include <math.h>
#include <string.h>

#include "gm_housing.h"
#include "gm_internal.h"

#define INV_TWO_PI 0.15915494309189533577


void gm_summary_clear(double *s, int n, double from_s) {
    memset(s, 0, sizeof(double) * GM_SUMMARY_WIDTH(n));
    s[GS_FROM] = from_s;
    s[GS_TE_SC_MIN] = INFINITY;
    s[GS_TE_SC_MAX] = -INFINITY;
    for (int i = 0; i < 3; i++) s[GS_BEARING_SQ + i] = -INFINITY;
    for (int g = 0; g < 4; g++)
        for (int k = 0; k < n; k++) {
            s[GS_BLOCK(n, GS_F_MIN + g) + k] = INFINITY;
            s[GS_BLOCK(n, GS_F_MAX + g) + k] = -INFINITY;
        }
    for (int g = 0; g < 2; g++)
        for (int k = 0; k < n; k++) {
            s[GS_BLOCK(n, GS_TE_MIN + g) + k] = INFINITY;
            s[GS_BLOCK(n, GS_TE_MAX + g) + k] = -INFINITY;
        }
    for (int k = 0; k < n; k++) s[GS_BLOCK(n, GS_BEARING_PLANET_SQ) + k] = -INFINITY;
}

/* Kinetic plus elastic energy [J] at a state (the first sample's; the end's is read from a row). */
static double stored_energy(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                            const double *U) {
    double a[d->nq], rec[GM_REC_MAX];   /* nq: with an elastic ring's or a housing's modes, beyond 6 (N + 3) */
    gm_evaluate(d, q, v, tref, U, a, rec, 1);
    int b = GM_R_PER_PLANET * d->n;
    return rec[b + R_KE] + rec[b + R_PE];
}

static inline void fold_min_max(double *s, int n, int min_block, int max_block, int k, double x) {
    double *lo = s + GS_BLOCK(n, min_block) + k, *hi = s + GS_BLOCK(n, max_block) + k;
    if (x < *lo) *lo = x;
    if (x > *hi) *hi = x;
}

void gm_summary_sample(double *s, const gm_arrays_t *d, double t, const double *q, const double *v,
                       const double *tref, const double *U, const double *rec, int call_start) {
    if (!s || t < s[GS_FROM]) return;
    if (call_start && s[GS_SAMPLES] > 0.0) return;   /* the previous call's end, already in */
    const int n = d->n;
    const double *P = d->P;
    int first = s[GS_SAMPLES] == 0.0, loaded_b = P[P_LOADED_B] > 0.0;
    if (first) {
        s[GS_T_FIRST] = t;
        s[GS_CYCLE_FIRST] = floor(P[P_ZS] * (q[8] - q[2]) * INV_TWO_PI);
        s[GS_E_FIRST] = stored_energy(d, q, v, tref, U);
    }
    s[GS_SAMPLES] += 1.0;
    s[GS_T_LAST] = t;

    /* mesh forces: loaded and other flank of each mesh type (rec: sun A, sun B, ring A, ring B) */
    int lo = loaded_b ? n : 0, other = loaded_b ? 0 : n;
    for (int k = 0; k < n; k++) {
        double f[4] = {rec[lo + k], rec[other + k], rec[2 * n + lo + k], rec[2 * n + other + k]};
        for (int g = 0; g < 4; g++) {
            fold_min_max(s, n, GS_F_MIN + g, GS_F_MAX + g, k, f[g]);
            s[GS_BLOCK(n, GS_F_SUM + g) + k] += f[g];
        }
        /* the loaded flank's compression along the line of action (the mesh TE) */
        double te_s = loaded_b ? -rec[5 * n + k] : rec[4 * n + k];
        double te_r = loaded_b ? -rec[7 * n + k] : rec[6 * n + k];
        fold_min_max(s, n, GS_TE_MIN, GS_TE_MAX, k, te_s);
        fold_min_max(s, n, GS_TE_MIN + 1, GS_TE_MAX + 1, k, te_r);
        double br = rec[8 * n + k], bt = rec[9 * n + k], sq = br * br + bt * bt;
        double *bp = s + GS_BLOCK(n, GS_BEARING_PLANET_SQ) + k;
        if (sq > *bp) *bp = sq;
    }
    double te = P[P_RBS] * (q[8] - (1.0 + P[P_ZR] / P[P_ZS]) * q[2]);
    if (te < s[GS_TE_SC_MIN]) s[GS_TE_SC_MIN] = te;
    if (te > s[GS_TE_SC_MAX]) s[GS_TE_SC_MAX] = te;

    /* central members' housing bearings: the spring part in housing axes, clearance removed.
     * The displacement is in carrier axes; its length, and so the clearance, does not depend on
     * the frame, nor does the force of an isotropic bearing: the rotation only for kx != ky.  On a
     * flexible housing a seated member's bearing acts on its motion relative to its seat (housing
     * axes, gm_housing.h gmh_bearing), so the motion is turned into housing axes and the seat's
     * taken off (an unseated member's seat rows are zero). */
    double seat[9] = {0}, seat_v[9];
    if (d->xh) gmh_seats(d->xh, q + d->xh->nqp, v + d->xh->nqp, seat, seat_v);
    for (int j = 0; j < 3; j++) {
        const double *C = d->C[j];
        double hx = q[3 * j], hy = q[3 * j + 1];
        if (C[C_KX] != C[C_KY] || d->xh) {
            double cs = cos(q[2]), sn = sin(q[2]), x = hx;
            hx = cs * x - sn * hy;
            hy = sn * x + cs * hy;
        }
        hx -= seat[3 * j];
        hy -= seat[3 * j + 1];
        double r2 = hx * hx + hy * hy;
        if (C[C_GAP] > 0.0) {
            double r = sqrt(r2), scale = r > C[C_GAP] ? 1.0 - C[C_GAP] / r : 0.0;
            hx *= scale;
            hy *= scale;
        }
        double fx = C[C_KX] * hx, fy = C[C_KY] * hy, sq = fx * fx + fy * fy;
        if (sq > s[GS_BEARING_SQ + j]) s[GS_BEARING_SQ + j] = sq;
    }

    /* contact states and the parametric work of the time-varying stiffness (RunResult.contact,
     * .parametric_work): flank A is compressed when delta_A > b_A, flank B when delta_B < -b_B.
     * With a profile error (P_HAS_TE) the external power holds the error's power p = -/+ F_k e' of each
     * flank (gm_kernel.c), whose trapezoid on the samples is replaced here by the step's exact form for the
     * line law, -/+ 1/2 (F_k0 + F_k1) (e1 - e0) (flank A -, flank B +; F_k = k c): e(tau) is piecewise
     * linear in the clock, so its sampled slope aliases into the trapezoid (at a steps-per-mesh dividing
     * the table's samples every sample sits at the same place in a segment) where the difference of e
     * does not.  Such a model keeps the mesh clock tau and its rate in the GS_PREV_K slots of flank A and
     * B (the previous stiffness is looked up again from tau: the same number) and max(c, 0) in
     * GS_PREV_C2; face slices keep the trapezoid (their spring force is not k c).
     * 3-D line springs (docs/three-d-dynamics.md "Partial face contact"): the flank's potential is
     * k eps(c, th, dq) in full and in partial face contact (gm3_line_flank_energy), so its parametric work
     * is 1/2 (k1 - k0)(eps1 + eps0) (in full contact eps = c^2/2 + the tilting spring's (a^2/6) th^2 and a
     * double helix's dq^2/2, which the flank law's 1/2 dk c^2 left out) and its spring force in the
     * error's step form k fkk (fkk = c in full contact): eps in GS_PREV_E, fkk in GS_PREV_C2's place of
     * max(c, 0). */
    double tau[2] = {P[P_ZS] * (q[8] - q[2]) * INV_TWO_PI, -P[P_ZR] * (q[5] - q[2]) * INV_TWO_PI};
    const int off_a[2] = {P_BA_S, P_BA_R}, off_b[2] = {P_B_S, P_B_R}, scale_b[2] = {P_KB_S, P_KB_R};
    const int table_a[2] = {K_SUN, K_RING}, table_b[2] = {K_SUN_BACK, K_RING_BACK}, table_e[2] = {E_SUN, E_RING};
    const int col_a[2] = {L_GS, L_GR}, col_b[2] = {L_GSB, L_GRB};
    const int has_te = P[P_HAS_TE] > 0.0, te_line = has_te && !(d->x3 && d->x3->slices);
    double tauv[2] = {P[P_ZS] * (v[8] - v[2]) * INV_TWO_PI, -P[P_ZR] * (v[5] - v[2]) * INV_TWO_PI};
    double w_param = 0.0, w_te = 0.0, dt = first ? 0.0 : t - s[GS_PREV_T];
    const int line3 = d->x3 && !d->x3->slices;
    double eps3[4 * GM3_MAX_PLANETS], fkk3[4 * GM3_MAX_PLANETS];
    if (line3)
        for (int k = 0; k < n; k++) {
            double comp[4];
            for (int i = 0; i < 4; i++) {
                const int mesh = i / 2;
                comp[i] = i % 2 == 0 ? rec[(4 + 2 * mesh) * n + k] - P[mesh == 0 ? P_BA_S : P_BA_R]
                                     : -(rec[(5 + 2 * mesh) * n + k] + P[mesh == 0 ? P_B_S : P_B_R]);
            }
            gm3_line_flank_energy(d, q, v, k, comp, eps3 + 4 * k, fkk3 + 4 * k);
        }
    for (int mesh = 0; mesh < 2; mesh++) {
        int has_a = P[off_a[mesh]] >= 0.0, has_b = P[off_b[mesh]] >= 0.0;
        const double *ET = d->ET + (size_t)table_e[mesh] * d->m;
        const int ce = gm_cubic(P, GM_CUBIC_E(table_e[mesh]));
        for (int k = 0; k < n; k++) {
            const double *L = d->PL + (size_t)k * GM_NL;
            double ca = rec[(4 + 2 * mesh) * n + k] - P[off_a[mesh]];
            double cb = -(rec[(5 + 2 * mesh) * n + k] + P[off_b[mesh]]);
            int on_a = has_a && ca > 0.0, on_b = has_b && cb > 0.0;
            int drive = loaded_b ? on_b : on_a, back = loaded_b ? on_a : on_b;
            if (!drive && !back) s[GS_SEPARATION] += 1.0;
            else if (back && !drive) s[GS_BACK_ONLY] += 1.0;
            else if (back && drive) s[GS_WEDGING] += 1.0;
            /* a profile error: the previous sample's clock and rate (flank A's and B's GS_PREV_K slots) */
            double *pt = s + GS_BLOCK(n, GS_PREV_K + 2 * mesh) + k, *ptv = s + GS_BLOCK(n, GS_PREV_K + 2 * mesh + 1) + k;
            double e0 = 0.0, e1 = 0.0, p0 = 0.0, p1 = 0.0;
            if (te_line) {
                e1 = gm_table(ET, d->m, tau[mesh] - L[col_a[mesh]], ce);
                p1 = gm_table_slope(ET, d->m, tau[mesh] - L[col_a[mesh]], ce) * tauv[mesh];
                if (!first) {
                    e0 = gm_table(ET, d->m, *pt - L[col_a[mesh]], ce);
                    p0 = gm_table_slope(ET, d->m, *pt - L[col_a[mesh]], ce) * *ptv;
                }
            }
            for (int fl = 0; fl < 2; fl++) {
                if (!(fl == 0 ? has_a : has_b)) continue;
                double c = fl == 0 ? ca : cb, c2 = c > 0.0 ? c * c : 0.0;
                const double *KT = d->KT + (size_t)(fl == 0 ? table_a[mesh] : table_b[mesh]) * d->m;
                const int ck = gm_cubic(P, fl == 0 ? table_a[mesh] : table_b[mesh]);
                double kk = gm_table(KT, d->m, tau[mesh] - L[fl == 0 ? col_a[mesh] : col_b[mesh]], ck);
                if (fl == 1) kk *= P[scale_b[mesh]];
                int slot = 2 * mesh + fl;
                double *pk = s + GS_BLOCK(n, GS_PREV_K + slot) + k, *pc = s + GS_BLOCK(n, GS_PREV_C2 + slot) + k;
                double *pe3 = s + GS_BLOCK(n, GS_PREV_E + slot) + k;
                const double e3 = line3 ? eps3[4 * k + slot] : 0.0;
                if (has_te) {
                    double cpos = line3 ? fkk3[4 * k + slot] : c > 0.0 ? c : 0.0;
                    if (!first) {
                        double k0 = gm_table(KT, d->m, *pt - L[fl == 0 ? col_a[mesh] : col_b[mesh]], ck);
                        if (fl == 1) k0 *= P[scale_b[mesh]];
                        if (line3) w_param += 0.5 * (kk - k0) * (e3 + *pe3);
                        else w_param += 0.5 * (kk - k0) * 0.5 * (c2 + *pc * *pc);
                        if (te_line) {
                            double sign = fl == 0 ? -1.0 : 1.0, f0 = k0 * *pc, f1 = kk * cpos;
                            w_te += sign * (0.5 * (f0 + f1) * (e1 - e0) - 0.5 * (f0 * p0 + f1 * p1) * dt);
                        }
                    }
                    *pc = cpos;
                } else {
                    if (line3) {
                        if (!first) w_param += 0.5 * (kk - *pk) * (e3 + *pe3);
                    } else if (!first) {
                        w_param += 0.5 * (kk - *pk) * 0.5 * (c2 + *pc);
                    }
                    *pk = kk;
                    *pc = c2;
                }
                *pe3 = e3;
            }
            if (has_te) {
                *pt = tau[mesh];
                *ptv = tauv[mesh];
            }
        }
    }
    s[GS_W_PARAM] += w_param;
    s[GS_W_EXT] += w_te;   /* the profile error's work: the step's form in place of its power's trapezoid */

    /* work of the shaft boundaries, the dampers and each member's shaft (trapezoidal rule) */
    int b = GM_R_PER_PLANET * n;
    double p_ext = rec[b + R_PEXT], p_diss = rec[b + R_PDISS];
    double p_member[3] = {rec[b + R_SHAFT_C] * v[2], rec[b + R_SHAFT_R] * v[5], rec[b + R_SHAFT_S] * v[8]};
    if (!first) {
        double dt = t - s[GS_PREV_T];
        s[GS_W_EXT] += 0.5 * (p_ext + s[GS_PREV_PEXT]) * dt;
        s[GS_W_DISS] += 0.5 * (p_diss + s[GS_PREV_PDISS]) * dt;
        for (int j = 0; j < 3; j++) s[GS_W_MEMBER + j] += 0.5 * (p_member[j] + s[GS_PREV_PMEMBER + j]) * dt;
    }
    s[GS_PREV_T] = t;
    s[GS_PREV_PEXT] = p_ext;
    s[GS_PREV_PDISS] = p_diss;
    for (int j = 0; j < 3; j++) s[GS_PREV_PMEMBER + j] = p_member[j];
    if (d->x3) {
        /* 3-D: the minimum, maximum and sum of every 3-D output (gm_internal.h GM3_REC) */
        double *s3 = s + GM_SUMMARY_WIDTH(n);
        const double *r3 = rec + GM_R_PER_PLANET * n + GM_N_R_SCALARS;
        int w = GM3_REC(n);
        for (int i = 0; i < w; i++) {
            if (r3[i] < s3[i]) s3[i] = r3[i];
            if (r3[i] > s3[w + i]) s3[w + i] = r3[i];
            s3[2 * w + i] += r3[i];
        }
    }
    if (d->xr) {
        /* the elastic ring: the minimum, maximum and sum of its deflections at the mesh points */
        double *sr = s + GM_SUMMARY_WIDTH(n) + gmr_summary_at(d);   /* 3-D: after its block */
        const double *rr = rec + gmr_rec_at(d);
        int w = gmr_rec_width(d);
        for (int i = 0; i < w; i++) {
            if (rr[i] < sr[i]) sr[i] = rr[i];
            if (rr[i] > sr[w + i]) sr[w + i] = rr[i];
            sr[2 * w + i] += rr[i];
        }
    }
    const int nb = gmh_bolt_count(d);
    if (nb) {
        /* per-bolt seats: each bolt's housing end and whole force, spring and damper (they depend on
         * q and v alone, so this sample's are a row's of the same state), their largest |radial|,
         * |tangential|, total */
        double h[2 * GMR_MAX_SUPPORTS], f[2 * GMR_MAX_SUPPORTS];
        gmh_ring_bolt_ends(d->xr, d->xh, q, v, tref[GM_RING], h, f);
        double *sb = s + GM_SUMMARY_WIDTH(n) + gmh_bolt_summary_at(d);
        for (int b = 0; b < nb; b++)
            for (int k = 0; k < 2; k++) {
                const double *x = k ? f : h;
                double r = x[2 * b], t = x[2 * b + 1], tot = sqrt(r * r + t * t);
                double *m = sb + 3 * k * nb + b;
                if (fabs(r) > m[0]) m[0] = fabs(r);
                if (fabs(t) > m[nb]) m[nb] = fabs(t);
                if (tot > m[2 * nb]) m[2 * nb] = tot;
            }
    }
    const int no = gmo_bolt_count(d);
    if (no) {
        /* 3-D bolts under the ring's out-of-plane modes: each bolt's axial deflection and twist and its whole
         * axial force and tilting moment (spring and damper; q and v alone, so this sample's are the row's of
         * the same state: C gm_ring_bolt_out_of_plane), their largest |value| */
        const gmr_arrays_t *xr = d->xr;
        const int at3 = d->x3->nqp + 3 * GM_RING, ato = xr->nqp + xr->nip;
        double w[2 * GMR_MAX_SUPPORTS], f[2 * GMR_MAX_SUPPORTS];
        gmo_bolt_ends(xr, q + at3, v + at3, q + ato, v + ato, cos(q[2]), sin(q[2]), v[2], w, f);
        double *so = s + GM_SUMMARY_WIDTH(n) + gmo_bolt_summary_at(d);
        for (int b = 0; b < no; b++) {
            const double x[GMO_BOLT_STATS] = {fabs(w[2 * b]), fabs(w[2 * b + 1]), fabs(f[2 * b]), fabs(f[2 * b + 1])};
            for (int k = 0; k < GMO_BOLT_STATS; k++)
                if (x[k] > so[k * no + b]) so[k * no + b] = x[k];
        }
    }
}

/* The out-of-plane bolts' block (gm_internal.h GMO_BOLT_STATS blocks of S, the summary's last; s: at it):
 * largest magnitudes, 0 before a sample. */
void gm_summary_clear_bolts_oop(double *s, int nb) { memset(s, 0, sizeof(double) * GMO_BOLT_STATS * (size_t)nb); }

/* The per-bolt seats' block (gm_internal.h GMH_BOLT_STATS blocks of S, the summary's last; s: at it): largest
 * magnitudes, 0 before a sample. */
void gm_summary_clear_bolts(double *s, int nb) { memset(s, 0, sizeof(double) * GMH_BOLT_STATS * (size_t)nb); }

/* The elastic ring's block (after GM_SUMMARY_WIDTH(n), and in 3-D after the 3-D block): minima, maxima,
 * sums of its w = gmr_rec_width recorded values, the ring's deflections at the planets' mesh points. */
void gm_summary_clear_ring(double *s, int n, int w) {
    double *sr = s + GM_SUMMARY_WIDTH(n);
    for (int i = 0; i < w; i++) {
        sr[i] = INFINITY;
        sr[w + i] = -INFINITY;
        sr[2 * w + i] = 0.0;
    }
}

/* The 3-D block of the summary (after GM_SUMMARY_WIDTH(n)): minima, maxima, sums of GM3_REC(n). */
void gm_summary_clear3(double *s, int n) {
    double *s3 = s + GM_SUMMARY_WIDTH(n);
    int w = GM3_REC(n);
    for (int i = 0; i < w; i++) {
        s3[i] = INFINITY;
        s3[w + i] = -INFINITY;
        s3[2 * w + i] = 0.0;
    }
}

void gm_summary_cycle(double *s, int n, double cycle, const double *maxima) {
    if (!s || s[GS_SAMPLES] == 0.0 || cycle == s[GS_CYCLE_FIRST]) return;
    for (int mesh = 0; mesh < 2; mesh++) {
        const double *peak = maxima + mesh * n;
        double total = 0.0;
        for (int k = 0; k < n; k++) total += peak[k];
        if (!(total > 0.0)) continue;   /* no planet carried load: no share (RunResult's rule) */
        for (int k = 0; k < n; k++) {
            double share = n * peak[k] / total, dev = fabs(share - 1.0);
            double *lsc = s + GS_BLOCK(n, GS_LSC_DEV + mesh) + k;
            if (dev > *lsc) *lsc = dev;
            s[GS_BLOCK(n, GS_SHARE_SUM + mesh) + k] += share;
        }
        s[mesh == 0 ? GS_CYCLES_SUN : GS_CYCLES_RING] += 1.0;
    }
}

void gm_summary_hits(double *s, int n, int hits, const int *mesh_of, const double *force, const double *time) {
    if (!s || s[GS_SAMPLES] == 0.0) return;
    for (int i = 0; i < hits; i++) {
        int e = mesh_of[i];
        if (e < 0 || time[i] < s[GS_FROM]) continue;
        int group = e >= n ? GS_F_MIN + 2 : GS_F_MIN;   /* the loaded flank of the sun or the ring mesh */
        fold_min_max(s, n, group, group - GS_F_MIN + GS_F_MAX, e % n, force[i]);
    }
}
