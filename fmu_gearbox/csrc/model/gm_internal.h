/* gm_internal.h -- what the gear model's source files share (not part of the API). */
#ifndef GM_INTERNAL_H
#define GM_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "gm_layout.h"
#include "gm_model.h"

/* Append a line to an error buffer (lines separated by '\n'). */
void gm_put(char *err, size_t errlen, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Fractional part in [0, 1), snapping round-off just below an integer to 0 (phasing.py frac). */
double gm_frac(double x);
const char *gm_model_name(int model);
const char *gm_member_name(int member);
int gm_model_index(const char *word);
int gm_member_index(const char *word);

int gm_mesh_tables(const gm_gearset *gs, int mesh, int n, double *drive, double *back, double *te,
                   double *back_phase, char *err, size_t errlen);
void gm_band_limit(double *row, int m, double width, double *scratch);
/* The switching instants of a stepped table (gm_band_limit's criterion: a step between neighbouring
 * samples of more than a quarter of the table's range).  The table's interpolant ramps from one
 * sample to the next, so each jump gives two instants, the ramp's ends, each as (position
 * [cycles], stiffness there): the largest and the smallest force around the jump sit on them.
 * Returns their count, 0 for a table that is not stepped or has more than max / 2 jumps. */
int gm_table_jumps(const double *row, int m, double jt[][2], int max);

/* Periodic interpolation of a table of m samples over one cycle at tau [cycles]: the stiffness and
 * TE tables' lookup (the kernel's hot path and the run summary's; inline here so every file
 * compiles it in place).
 *
 * Linear for a table with kinks or steps of its own (a rectangular or trapezoidal wave, tip relief,
 * a user's table: the interpolant is the model's law).  A table sampled from a trigonometric series
 * (a Fourier wave, a profile error without tip relief: cubic = 1, P_CUBIC's bits) is read by the
 * cubic through its four nearest samples (Catmull-Rom: continuous with its slope): the linear
 * interpolant's kinks at every sample are a roughness at the m-th harmonic of the mesh, 2e-6 of a
 * 45 % first-harmonic wave at m = 1024 -- a few hundredths of a newton on seed 000's 16 kN mesh,
 * which set the accuracy floor of the steady state's peaks and of every comparison with it
 * (docs/steady-state.md "Peaks on the orbit") -- the cubic's error is below 1e-8 of the wave's
 * amplitude (docs/dynamics.md "Tables"), and it has no kink.
 *
 * A non-finite tau (a state gone NaN or infinite) makes x NaN: converting that to int is undefined
 * (x86 gives INT_MIN, an index far outside the table, which crashed fmi2DoStep before the kernel's
 * non-finite check could report), so the index is clamped into [0, m - 1] before the conversion and
 * the NaN is carried by w to the result. */
static inline int gm_table_index(int m, double tau, double *w) {
    double x = (tau - floor(tau)) * m;
    double fi = floor(x);
    *w = x - fi;
    return fi >= 0.0 ? (fi < (double)m ? (int)fi : m - 1) : 0;   /* NaN compares false: 0 */
}

/* The cubic's index: one floor of tau m (floor is a library call at the baseline x86-64 target
 * the binaries are built for -- half the linear lookup's time went into its two; with one the
 * cubic costs what the linear lookup did), the sample number modulo m by a mask (m a power of two,
 * GM_TABLE_SAMPLES) or a remainder.  A non-finite tau: index 0, w NaN. */
static inline int gm_table_index1(int m, double tau, double *w) {
    double x = tau * m;
    double fi = floor(x);
    *w = x - fi;
    if (!(fabs(fi) < 4e18)) { *w = x - x; return 0; }
    int64_t k = (int64_t)fi;
    if ((m & (m - 1)) == 0) return (int)(k & (m - 1));
    k %= m;
    return (int)(k < 0 ? k + m : k);
}

static inline double gm_table(const double *table, int m, double tau, int cubic) {
    double w;
    if (!cubic) {
        int i = gm_table_index(m, tau, &w);
        int j = i + 1 < m ? i + 1 : 0;
        return table[i] + w * (table[j] - table[i]);
    }
    int i = gm_table_index1(m, tau, &w);
    int j = i + 1 < m ? i + 1 : 0;
    int h = i > 0 ? i - 1 : m - 1, l = j + 1 < m ? j + 1 : 0;
    double p0 = table[h], p1 = table[i], p2 = table[j], p3 = table[l];
    return p1 + 0.5 * w * ((p2 - p0) + w * ((2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) + w * (3.0 * (p1 - p2) + p3 - p0)));
}

/* The slope d/dtau [per cycle] of gm_table's interpolant at tau (the same segment). */
static inline double gm_table_slope(const double *table, int m, double tau, int cubic) {
    double w;
    if (!cubic) {
        int i = gm_table_index(m, tau, &w);
        int j = i + 1 < m ? i + 1 : 0;
        return (table[j] - table[i]) * m;
    }
    int i = gm_table_index1(m, tau, &w);
    int j = i + 1 < m ? i + 1 : 0;
    int h = i > 0 ? i - 1 : m - 1, l = j + 1 < m ? j + 1 : 0;
    double p0 = table[h], p1 = table[i], p2 = table[j], p3 = table[l];
    return (0.5 * (p2 - p0) + w * ((2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) + 1.5 * w * (3.0 * (p1 - p2) + p3 - p0))) * m;
}

/* Whether table `bit` of P_CUBIC's bits is read by the cubic: K_SUN .. K_RING_BACK are bits 0-3,
 * E_SUN, E_RING bits 4, 5 (GM_CUBIC_E). */
#define GM_CUBIC_E(e) (GM_NK + (e))
static inline int gm_cubic(const double *P, int bit) { return ((int)P[P_CUBIC] >> bit) & 1; }

/* The 3-D model's arrays (gm_model.h gm_three_d; docs/three-d-dynamics.md).  The out-of-plane
 * coordinates follow the planar ones: body b's z, theta_1, theta_2 at q[nqp + 3 b ..]. */
#define GM3_MAX_SLICES 64   /* three_d.face_slices: at most this many slices per flank (per helix) */
typedef struct {
    const gm_three_d *g;          /* rows, bodies, stations */
    int nqp, n3;                  /* planar coordinates 3 (N + 3), out-of-plane ones 3 (N + 3) */
    int nt;                       /* the supports' linear remainder: f_i -= k q_j + c v_j (nt entries of g) */
    double k_mean[2];             /* mean mesh stiffness of the sun and ring mesh [N/m] */
    /* 1: every evaluation writes the station forces and face-load factors (the run summary samples
     * them); 0: only recorded rows (want_rec) do -- they cost a third of the 3-D terms */
    int outputs_always;
    /* The static start's models (gm_model.c): 1, the linear model: the axial and station clearances read
     * as 0 and a sliced roller bearing is the linear bearing at its stations (gm_kernel.c
     * x3_roller_bearing); 2, the start's nonlinear pass (nonlinear_start): the clearances still 0 but the
     * sliced rollers their own law behind the bearing clearance; 0: the run's model */
    int no_clearance;
    /* Derived once from g for the hot path (gm_model.c three_d_arrays; docs/three-d-dynamics.md
     * "Speed").  mesh_row_on[4 k + 2 mesh + fl]: 1 when planet k's flank has a nonzero mesh row;
     * 0 (a spur flank) means its compression has no out-of-plane part, and its force no
     * out-of-plane load, so evaluate skips that row (nothing but zeros would be added). */
    unsigned char mesh_row_on[4 * GM3_MAX_PLANETS];
    double inv_mass[GM3_MAX_BODIES], inv_id[GM3_MAX_BODIES];   /* 1 / axial mass [1/kg], 1 / diametral inertia [1/(kg m^2)] */
    /* The supports' remainder as one list of both triangles' entries (from g's upper-triangle
     * terms): f[sr_i] -= sr_k q[sr_j] + sr_c v[sr_j], nsr of them, in an order that takes the rows
     * in turn (round robin) so that consecutive entries rarely update the same f (x3_supports). */
    int nsr;
    int *sr_i, *sr_j;
    double *sr_k, *sr_c;
    /* Face-sliced meshes (g->face_slices >= 2; 0: none): per mesh the slices' offsets along the face
     * from their helix's centre [m] (x3_slices; gm_model.c three_d_arrays places them) */
    int slices;
    double slice_s[2][GM3_MAX_SLICES];
} gm3_arrays_t;

/* row . (the gear's, planet's three out-of-plane coordinates of x at gear_at, planet_at): a 3-D mesh
 * row's projection (the kernel's lines of action, tilts and half differences; the balance's slices) */
static inline double gm3_oop_dot(const double *row, const double *x, int gear_at, int planet_at) {
    return row[0] * x[gear_at] + row[1] * x[gear_at + 1] + row[2] * x[gear_at + 2] + row[3] * x[planet_at]
           + row[4] * x[planet_at + 1] + row[5] * x[planet_at + 2];
}

/* body b's runout tilt (its theta_1, theta_2 components) at q: the amplitude and phase of g->wobble
 * turning with the body (the kernel's x3_wobble, the balance's slices) */
static inline void gm3_wobble(const gm_three_d *g, const double *q, int b, double *e) {
    const double *w = g->wobble + 2 * b;
    if (w[0] == 0.0) { e[0] = e[1] = 0.0; return; }
    double phi = b < 3 ? q[3 * b + 2] - q[2] : q[GM_N_CENTRAL_DOF + 3 * (b - 3) + 2];
    e[0] = w[0] * cos(phi + w[1]);
    e[1] = w[0] * sin(phi + w[1]);
}
/* Recorded values of the 3-D model after the planar ones: per planet blocks of N (axial mesh force
 * on the planet sun mesh, ring mesh [N]; tilting mesh moment sun, ring [N m]; face-load factor of
 * the loaded flank sun, ring), then per body blocks of N + 3 (carrier, ring, sun, planets: support
 * force at station A, at station B [N], axial support force [N]). */
#define GM3_R_PER_PLANET 6
#define GM3_R_PER_BODY 3
#define GM3_REC(n) (GM3_R_PER_PLANET * (n) + GM3_R_PER_BODY * ((n) + 3))
#define GM_REC_MAX (GM_R_PER_PLANET * GM_MAX_PLANETS + GM_N_R_SCALARS + GM3_REC(GM3_MAX_PLANETS))

/* The elastic ring's arrays (gm_model.h gm_elastic_ring; docs/elastic-ring.md): its ne modal
 * coordinates follow the planar ones (3-D: the out-of-plane ones), q[nqp + j].  Per mode: nodal diameter, orientation (1: sin),
 * W, V, B [m], omega^2 [1/s^2], 2 zeta omega [1/s]; per support s and mode j the mode's radial and
 * tangential displacement at the support, sup_w[s * ne + j], sup_v[s * ne + j]. */
typedef struct {
    int nqp, ne, ns;
    int nip;                      /* the in-plane modes, the first nip; 3-D: out-of-plane ones after them (gm_ring_oop.h) */
    int *nd, *sin_or;
    double *W, *V, *B, *w2, *cd;
    double *sup_w, *sup_v, *sup_cos, *sup_sin;
    double *op;                   /* the out-of-plane modes' coefficients (gm_ring_oop.h GMO_COEF per mode) */
    double k_rad, k_tan, R;
    double c_rad, c_tan;          /* each bolt's radial and tangential damper [N s/m] (0: none) */
    /* bolts with out-of-plane modes (gm_ring_oop.h gmo_bolts; k_ax = k_tilt = 0 and no arrays without):
     * each bolt's axial [N/m] and tilting [N m/rad] spring, per bolt b and out-of-plane mode j the
     * mode's axial deflection W c(n phi_b) [m] and twist PHI c(n phi_b) [rad] at the bolt,
     * sup_ow[b * (ne - nip) + j], sup_ophi[...] */
    double k_ax, k_tilt;
    double *sup_ow, *sup_ophi;
    /* 3-D bolts: each bolt's axial [N s/m] and tilting [N m s/rad] damper (0: none; gm_ring_oop.h
     * gmo_bolt_dampers: the whole damper force, rigid part and modes, with or without the out-of-plane modes) */
    double c_ax, c_tilt;
} gmr_arrays_t;
/* Recorded values of the elastic ring after the planar ones: the ring's elastic radial deflection
 * w (outward) and tangential deflection u_t at each planet's mesh point [m] (N each); with
 * out-of-plane modes (GMR_REC_OOP) then its axial deflection [m] and twist [rad] there (N each). */
#define GMR_REC(n) (2 * (n))
#define GMR_REC_OOP(n) (4 * (n))
/* GM_REC_MAX holds them: planar, GMR_REC(32) <= GM3_REC(12); in 3-D (N <= GM3_MAX_PLANETS) the
 * ring's block follows the 3-D one, and 10 N + 7 + GM3_REC(N) + GMR_REC_OOP(N) fits for N <= 12 */

/* The flexible housing's arrays (gm_model.h gm_housing; docs/housing.md "Time domain"): its ne
 * modal coordinates follow the planar ones and the elastic ring's modes if any, q[nqp + j].  Per mode omega^2 [1/s^2], 2 zeta omega
 * [1/s] and phi[9 j ..]: the seat motion x, y, theta of carrier, ring, sun per unit coordinate
 * (housing axes).  seated[b]: member b's radial bearing sits on the housing (a nonzero x or y
 * row); torsion[b]: its torsional spring (a held or speed-driven member's) turns with the seat. */
typedef struct {
    int nqp, ne;
    double *w2, *cd, *phi;
    int seated[3], torsion[3];
} gmh_arrays_t;

/* The arrays one evaluation runs on (gm_layout.h). */
typedef struct {
    int n, nq, m;                 /* planets, coordinates (3-D: planar then out-of-plane), table samples */
    const gm3_arrays_t *x3;       /* NULL: the planar model */
    const gmr_arrays_t *xr;       /* NULL: the rigid ring */
    const gmh_arrays_t *xh;       /* NULL: the rigid housing */
    double P[GM_NP];
    double C[3][GM_NC];
    double *PL;                   /* n x GM_NL */
    double *KT;                   /* GM_NK x m */
    double *ET;                   /* GM_NE x m */
    int MODE[3];
    /* The switching instants of each stepped stiffness table (gm_table_jumps), found before the
     * table is band-limited: NJ[k] of them at mesh position JT[k][j][0] [cycles] with the
     * stiffness JT[k][j][1] [N/m] there.  The integrators evaluate the loaded flank's force at
     * every instant a step crosses (gm_kernel.c jump_extremes). */
    int NJ[GM_NK];
    double JT[GM_NK][GM_MAX_INSTANTS][2];
} gm_arrays_t;

/* The elastic ring's recorded values (0: the rigid ring) */
static inline int gmr_rec_width(const gm_arrays_t *d) {
    return d->xr ? (d->xr->ne > d->xr->nip ? GMR_REC_OOP(d->n) : GMR_REC(d->n)) : 0;
}

/* Recorded values per evaluation: 10 n + 7, and GM3_REC(n) more in 3-D (after the planar ones),
 * GMR_REC(n) more with the elastic ring (after those). */
static inline int gm_rec_size(const gm_arrays_t *d) {
    return GM_R_PER_PLANET * d->n + GM_N_R_SCALARS + (d->x3 ? GM3_REC(d->n) : 0) + gmr_rec_width(d);
}

/* Where the elastic ring's recorded values start in rec (after the planar and any 3-D ones), and
 * its block of the run summary after GM_SUMMARY_WIDTH(n) (after any 3-D block: 3 GM3_REC(n)). */
static inline int gmr_rec_at(const gm_arrays_t *d) {
    return GM_R_PER_PLANET * d->n + GM_N_R_SCALARS + (d->x3 ? GM3_REC(d->n) : 0);
}
static inline int gmr_summary_at(const gm_arrays_t *d) { return d->x3 ? 3 * GM3_REC(d->n) : 0; }

/* Per-bolt seats (gm_model.h housing.ring_bolts): the bolts S, 0 without them. */
static inline int gmh_bolt_count(const gm_arrays_t *d) {
    return d->xh && d->xr && d->xr->ns && (d->xh->seated[GM_RING] & GMH_SEATED_BOLTS) ? d->xr->ns : 0;
}
/* The per-bolt seats' block of the run summary, the summary's last (after GM_SUMMARY_WIDTH(n) and the
 * elastic ring's 3 gmr_rec_width values): GMH_BOLT_STATS blocks of S, the largest over the samples of
 * each bolt's housing end |h_r|, |h_t|, sqrt(h_r^2 + h_t^2) [m] and of its force (spring and damper) |F_r|, |F_t|,
 * sqrt(F_r^2 + F_t^2) [N] (gm_housing.h gmh_ring_bolt_ends; 0 before a sample). */
#define GMH_BOLT_STATS 6
static inline int gmh_bolt_summary_at(const gm_arrays_t *d) { return gmr_summary_at(d) + 3 * gmr_rec_width(d); }

/* 3-D bolts under the ring's out-of-plane modes (gm_ring_oop.h gmo_bolt_ends, k_ax and k_tilt in the text):
 * the bolts S, 0 without them (the rigid ring, the planar model, no out-of-plane modes). */
static inline int gmo_bolt_count(const gm_arrays_t *d) {
    return d->xr && d->x3 && d->xr->ns && d->xr->ne > d->xr->nip ? d->xr->ns : 0;
}
/* Their block of the run summary, after the per-bolt seats' (so the summary's last): GMO_BOLT_STATS blocks
 * of S, the largest over the samples of each bolt's |axial deflection| [m], |twist| [rad], |axial force| [N]
 * and |tilting moment| [N m] (spring and damper; 0 before a sample). */
#define GMO_BOLT_STATS 4
static inline int gmo_bolt_summary_at(const gm_arrays_t *d) {
    return gmh_bolt_summary_at(d) + GMH_BOLT_STATS * gmh_bolt_count(d);
}

/* The arrays of one planar evaluation from plain arrays (gm_layout.h), as the batch entry points and
 * the harmonic balance (gm_balance.c) hand them: no switching instants of stepped waves, no 3-D. */
gm_arrays_t gm_plain_arrays(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                            const double *ET, const int *MODE);

/* Accelerations a (nq) and, when want_rec, the recorded values rec (10 n + 7); the loaded flank's
 * forces and deflections are always written (the cycle bookkeeping uses them). */
void gm_evaluate(const gm_arrays_t *d, const double *q, const double *v, const double *tref, const double *U,
                 double *a, double *rec, int want_rec);

/* Oversampled loaded-flank mesh forces of one advance call: M samples per mesh at the call's
 * times k T / M (k = 1 .. M, the last at its end), linearly interpolated between the internal
 * steps' samples (gm_set_oversampling).  out: 2 N x M (mesh-major), prev: 2 N. */
typedef struct {
    int M;
    double *out, *prev;
} gm_oversample;

/* The loaded flanks' forces at the switching instants of one advance call, in the order met:
 * 4 doubles each (time [s], sun mesh clock [cycles], flank: sun-planet 1..N then ring-planet
 * 1..N as 0 .. 2 N - 1, force [N]); count may exceed cap (the surplus is not written). */
typedef struct {
    double *buf;
    int cap, count;
} gm_instants;

/* The run summary's updates (gm_summary.c; s NULL: off).  gm_summary_sample: one sample of the
 * grid at time t (call_start: a call's first, the previous call's end); gm_summary_cycle: a mesh
 * cycle completed with these loaded-flank maxima (2 N: sun-planet, ring-planet); gm_summary_hits:
 * the loaded flanks' forces at switching instants (mesh_of < 0: skipped). */
void gm_summary_clear(double *s, int n, double from_s);
void gm_summary_clear3(double *s, int n);   /* the 3-D block after GM_SUMMARY_WIDTH(n) */
/* the line springs' flank energy and spring force per unit stiffness (gm_kernel.c; gm_summary.c) */
void gm3_line_flank_energy(const gm_arrays_t *d, const double *q, const double *v, int k, const double *comp,
                           double *eps, double *fkk);
void gm_summary_clear_ring(double *s, int n, int w);   /* the elastic ring's block (w: gmr_rec_width) after GM_SUMMARY_WIDTH(n) (s: + gmr_summary_at) */
void gm_summary_clear_bolts(double *s, int nb);   /* the per-bolt seats' block (s: at gmh_bolt_summary_at) */
void gm_summary_clear_bolts_oop(double *s, int nb);   /* the out-of-plane bolts' block (s: at gmo_bolt_summary_at) */
void gm_summary_sample(double *s, const gm_arrays_t *d, double t, const double *q, const double *v,
                       const double *tref, const double *U, const double *rec, int call_start);
void gm_summary_cycle(double *s, int n, double cycle, const double *maxima);
void gm_summary_hits(double *s, int n, int hits, const int *mesh_of, const double *force, const double *time);

/* Integrators over n_steps of h from (q, v, tref) in place; rows as gm_advance; os, log and
 * summary may be NULL.
 * Returns rows written, or -(step + 1) when the state became non-finite. */
int gm_integrate_verlet(const gm_arrays_t *d, double *q, double *v, double *tref, double t0, double h, int n_steps,
                        const double *U, double *out, int cap, int every, double *aux, double *work,
                        gm_oversample *os, gm_instants *log, double *summary);
int gm_integrate_rk4(const gm_arrays_t *d, double *q, double *v, double *tref, double t0, double h, int n_steps,
                     const double *U, double *out, int cap, int every, double *aux, double *work, gm_oversample *os,
                     gm_instants *log, double *summary);
size_t gm_work_size(const gm_arrays_t *d);   /* doubles of scratch the integrators need */
int gm_has_jumps(const gm_arrays_t *d);
/* rec's loaded-flank forces of a stepped wave replaced by their average over the step h [s]
 * around (q, v), as Verlet's rows and statistics record them (gm_kernel.c). */
void gm_sample_forces(const gm_arrays_t *d, const double *q, const double *v, double *rec, double h);
/* gm_evaluate at (q, v) for a row of a stepped wave: forces and accelerations of the step-averaged
 * forces (gm_kernel.c). */
void gm_evaluate_sampled(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                         const double *U, double *a, double *rec, double h);

/* Least squares (minimum norm, singular values below rcond * max dropped) of the n x n system
 * A x = b, A row-major; A is overwritten; work: n*n + n doubles.  Returns 0, or 1 if it did not converge. */
int gm_lstsq(int n, double *A, double *b, double *x, double rcond, double *work);
/* The singular value decomposition of the n x n matrix A (row-major) by one-sided Jacobi: A is
 * overwritten by U S (column j: s_j u_j), V (n*n, row-major) gets the right singular vectors as
 * columns, s (n) the singular values, unsorted.  Returns 0, or 1 if it did not converge. */
int gm_svd(int n, double *A, double *V, double *s);
/* Largest |eigenvalue| of the n x n matrix A (row-major); work: n*n + n doubles. NAN: no convergence. */
double gm_spectral_radius(int n, const double *A, double *work);

#endif
