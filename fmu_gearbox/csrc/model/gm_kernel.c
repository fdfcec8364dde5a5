/* gm_kernel.c -- the equations of motion and the two integrators.
 *
 * The equations are those of physics/dynamics/reference.py (the readable numpy twin; its
 * docstring and docs/dynamics.md derive them), written as scalar loops.  The operation order
 * follows the former numba kernel, which this code replaced after matching it bit for bit on the
 * nonlinear test runs.  Nothing here checks its input: gm_model.c builds every array.
 */
#include "gm_internal.h"
#include "gm_ring.h"
#include "gm_housing.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define TWO_PI (2.0 * 3.14159265358979323846)
#define INV_TWO_PI (1.0 / TWO_PI)
#define JUMP_CAP (8 * GM_MAX_PLANETS)   /* switching instants one step can cross (2 meshes x 4 per planet) */


/* One flank in contact: force, and with energy its spring energy and damper power (a contact
 * cannot pull). */
static inline double flank(double comp, double rate, double k, double c, int always, double *pe, double *pd,
                           int energy) {
    double f = k * comp + c * rate;
    if (f < 0.0 && !always) f = 0.0;
    if (energy) {
        *pe += 0.5 * k * comp * comp;
        *pd += (f - k * comp) * rate;
    }
    return f;
}

/* Penetration of a radial dead zone of width gap; returns whether it is in contact. */
static inline int dead_zone(double x, double y, double gap, double *px, double *py) {
    if (gap <= 0.0) { *px = x; *py = y; return 1; }
    double rr = sqrt(x * x + y * y);
    if (rr > gap) {
        double sc = 1.0 - gap / rr;
        *px = x * sc;
        *py = y * sc;
        return 1;
    }
    *px = 0.0;
    *py = 0.0;
    return 0;
}

/* A radial bearing between a body at d (carrier axes) moving at dv and the housing (or another
 * body): stiffness and damping in housing axes.  Returns the force on the body, carrier axes. */
static inline void radial_bearing(const double *Cj, double cs, double sn, double w_c, double dx, double dy,
                                  double dvx, double dvy, double *pe, double *pd, double *fbx, double *fby,
                                  int energy) {
    double vx = dvx - w_c * dy;
    double vy = dvy + w_c * dx;
    double hx = cs * dx - sn * dy;
    double hy = sn * dx + cs * dy;
    double hvx = cs * vx - sn * vy;
    double hvy = sn * vx + cs * vy;
    double px, py;
    int on = dead_zone(hx, hy, Cj[C_GAP], &px, &py);
    double fhx = -Cj[C_KX] * px;
    double fhy = -Cj[C_KY] * py;
    if (on) {
        fhx -= Cj[C_CX] * hvx;
        fhy -= Cj[C_CY] * hvy;
        if (energy) *pd += Cj[C_CX] * hvx * hvx + Cj[C_CY] * hvy * hvy;
    }
    if (energy) *pe += 0.5 * (Cj[C_KX] * px * px + Cj[C_KY] * py * py);
    *fbx = cs * fhx + sn * fhy;
    *fby = -sn * fhx + cs * fhy;
}

/* -- the 3-D model's terms (docs/three-d-dynamics.md; d->x3 NULL: none of this runs) ----------
 *
 * Out-of-plane coordinates of body b (carrier 0, ring 1, sun 2, planet k 3 + k): z, theta_1,
 * theta_2 at q[nqp + 3 b].  A flank's compression in transverse units is the planar one plus
 * row . q_oop (row: x3->g->mesh_row, 6 coefficients on the gear's and the planet's z, theta_1,
 * theta_2); its force F then loads the out-of-plane coordinates with -F row. */

/* row . (values of the gear's and the planet's out-of-plane coordinates) */
static inline double oop_dot(const double *row, const double *x, int gear_at, int planet_at) {
    return gm3_oop_dot(row, x, gear_at, planet_at);
}

static inline void oop_add(const double *row, double f, double *acc, int gear_at, int planet_at) {
    acc[gear_at] += f * row[0];
    acc[gear_at + 1] += f * row[1];
    acc[gear_at + 2] += f * row[2];
    acc[planet_at] += f * row[3];
    acc[planet_at + 1] += f * row[4];
    acc[planet_at + 2] += f * row[5];
}

/* the row of planet k's flank (mesh 0 sun, 1 ring; flank 0 A, 1 B) in x3->g->mesh_row / tilt_row */
static inline const double *x3_row(const double *rows, int k, int mesh, int fl) {
    return rows + ((size_t)k * 4 + 2 * mesh + fl) * GM3_ROW;
}

static inline int x3_gear_at(const gm3_arrays_t *x3, int mesh) {
    return x3->nqp + 3 * (mesh == 0 ? GM_SUN : GM_RING);
}

static inline int x3_planet_at(const gm3_arrays_t *x3, int k) { return x3->nqp + 3 * (3 + k); }

/* The out-of-plane part of a flank's compression [m] at q (or of its rate at v): added to the
 * planar compression by every reader of it (evaluate, loaded_flank, loaded_rate). */
static inline double x3_flank(const gm_arrays_t *d, const double *x, int k, int mesh, int fl) {
    const gm3_arrays_t *x3 = d->x3;
    if (!x3->mesh_row_on[4 * k + 2 * mesh + fl]) return 0.0;   /* a spur flank: no out-of-plane part */
    return oop_dot(x3_row(x3->g->mesh_row, k, mesh, fl), x, x3_gear_at(x3, mesh), x3_planet_at(x3, k));
}

/* Axial runout: body b's toothing tilted by the wobble angle about an in-plane axis turning with
 * the body (its angle from the carrier frame, a planet's from its radial axis) -- the tilt the
 * meshes see in addition to the body's own (e[0..1], its theta_1, theta_2 components).  Like the
 * planar runout it enters the compressions, not their rates. */
static inline void x3_wobble(const gm_arrays_t *d, const double *q, int b, double *e) {
    gm3_wobble(d->x3->g, q, b, e);
}

/* row . the runout tilts of the gear and planet k (0 without runout data) */
static inline double x3_wobble_dot(const gm_arrays_t *d, const double *row, const double *q, int k, int mesh) {
    if (!d->x3->g->n_wobble) return 0.0;
    double eg[2], ep[2];
    x3_wobble(d, q, mesh == 0 ? GM_SUN : GM_RING, eg);
    x3_wobble(d, q, 3 + k, ep);
    return row[1] * eg[0] + row[2] * eg[1] + row[4] * ep[0] + row[5] * ep[1];
}

static inline double x3_flank_runout(const gm_arrays_t *d, const double *q, int k, int mesh, int fl) {
    if (!d->x3->mesh_row_on[4 * k + 2 * mesh + fl]) return 0.0;
    return x3_wobble_dot(d, x3_row(d->x3->g->mesh_row, k, mesh, fl), q, k, mesh);
}

/* Face-load factor K_H-beta (peak over mean load per unit face width) of a flank with compression
 * c [m] and tilting moment stiffness kt at mean stiffness k, face width b, face tilt th [rad]: the
 * compression along the face is c + g s (s in [-b/2, b/2]) with g = 12 kt th / (k b^2) (the
 * gradient whose linear load reproduces the moment kt th); the load is k / b max(0, c + g s).
 * Full contact (|g| b / 2 <= c): 1 + |g| b / (2 c).  Partial contact: the loaded length L carries
 * the flank's force k c as a triangle of slope k g / b, so L = sqrt(2 c b / |g|) and the peak over
 * the mean is sqrt(2 |g| b / c) -- ISO 6336-1's linear case, sqrt(2 F_beta_y c_gamma / (F_m / b))
 * with F_beta_y = |g| b, c_gamma = k / b, F_m = k c.  Both give 2 at |g| b / 2 = c.  0: the flank
 * is out of contact. */
static inline double face_load_factor(double c, double th, double kt, double k, double b) {
    if (!(c > 0.0) || !(b > 0.0) || !(k > 0.0)) return 0.0;
    double g = fabs(12.0 * kt * th / (k * b * b));
    if (g * 0.5 * b <= c) return 1.0 + g * b / (2.0 * c);
    return sqrt(2.0 * g * b / c);
}

/* -- the line spring's partial face contact (docs/three-d-dynamics.md "Partial face contact") ------
 *
 * A flank (each half of a double helix over its own half face) is a line spring of stiffness k / (2 a)
 * per unit length over s in [-a, a] with damping c_m / (2 a), compressed by w(s) = c + th s at the rate
 * r(s) = c' + th' s; a = sqrt(3 k_t / k) (k_t = k tkm: the tilting stiffness, so that full contact is
 * the flank law and the tilting spring exactly).  The load per unit length is <k w + c_m r>_+ / (2 a)
 * where w > 0 (the face slices' law per slice, n -> infinity), its potential (k / 4 a) Int <w>_+^2 ds.
 * With u = |th| a and xi = c / u, partial contact (-u < c < u) has the closed forms
 *     F_k = k u (1 + xi)^2 / 4,  M_k = k_t th (1 + xi)^2 (2 - xi) / 4,  E = k u^2 (1 + xi)^3 / 12,
 * full contact (c >= u) F_k = k c, M_k = k_t th, E = k c^2 / 2 + k_t th^2 / 2; F_k = dE/dc, M_k = dE/dth
 * and their derivatives are continuous across c = u and c = -u.  The damper's share is integrated over
 * the stretch I of the contact J where the load per length is positive (A + B s > 0, A = k c + c_m c',
 * B = k th + c_m th'): a piecewise polynomial, 0 as the contact length goes to 0. */
typedef struct {
    double F, M;   /* the load [N] and its moment about the face centre [N m] */
    double Fk;     /* the springs' part of F (unclamped: the profile error's power) [N] */
    double E, P;   /* the potential [J] and the damper's power (load less spring, times rate) [W] */
    double khb;    /* peak over mean of the springs' load per length (0: open) */
} x3_face_t;

/* the integrals of 1, s, s^2 over [x0, x1] */
static inline void x3_moments(double x0, double x1, double *m) {
    m[0] = x1 - x0;
    m[1] = 0.5 * (x1 * x1 - x0 * x0);
    m[2] = (x1 * x1 * x1 - x0 * x0 * x0) / 3.0;
}

/* One face (or half face) of half-length a [m], stiffness k [N/m], damping cm [N s/m]; c, th its
 * centre compression [m] and tilt [rad], r, thr their rates. */
static void x3_face_law(double c, double th, double r, double thr, double a, double k, double cm, x3_face_t *o) {
    o->F = o->M = o->Fk = o->E = o->P = o->khb = 0.0;
    double u = fabs(th) * a;
    if (!(c + u > 0.0)) return;   /* open */
    if (!(a > 0.0)) {   /* no tilting stiffness: a point contact, the flank law */
        double f = k * c + cm * r;
        o->F = f > 0.0 ? f : 0.0;
        o->Fk = k * c;
        o->E = 0.5 * k * c * c;
        o->P = (o->F - k * c) * r;
        o->khb = 1.0;
        return;
    }
    double s0 = -a, s1 = a;   /* the contact J */
    if (u > c) {
        double xi = c / u, w1 = 1.0 + xi, sz = -c / th;
        if (th > 0.0) s0 = sz;
        else s1 = sz;
        o->Fk = 0.25 * k * u * w1 * w1;
        o->E = k * u * u * w1 * w1 * w1 / 12.0;
        o->khb = 4.0 / w1;
    } else {
        o->Fk = k * c;
        o->E = 0.5 * k * c * c + k * a * a * th * th / 6.0;
        o->khb = 1.0 + u / c;
    }
    /* the stretch I of J where the load per length pushes, and J \ I where it is clamped */
    double A = k * c + cm * r, B = k * th + cm * thr, i0 = s0, i1 = s1, k0 = s0, k1 = s0;
    if (B > 0.0) {   /* pushes right of -A / B */
        double sz = -A / B;
        if (sz > s0) {
            i0 = sz < s1 ? sz : s1;
            k1 = i0;
        }
    } else if (B < 0.0) {   /* pushes left of -A / B */
        double sz = -A / B;
        if (sz < s1) {
            i1 = sz > s0 ? sz : s0;
            k0 = i1;
            k1 = s1;
        }
    } else if (!(A > 0.0)) {
        i1 = s0;
        k1 = s1;
    }
    double m[3], inv = 0.5 / a, pk = 0.0, pc = 0.0;
    if (i1 > i0) {
        x3_moments(i0, i1, m);
        o->F = (A * m[0] + B * m[1]) * inv;
        o->M = (A * m[1] + B * m[2]) * inv;
        pc = cm * (r * r * m[0] + 2.0 * r * thr * m[1] + thr * thr * m[2]);
    }
    if (k1 > k0) {
        x3_moments(k0, k1, m);
        pk = k * (c * r * m[0] + (c * thr + th * r) * m[1] + th * thr * m[2]);
    }
    o->P = (pc - pk) * inv;
}

/* 1: body b's axial spring has play (three_d.axial_gap_m > 0): x3_axial's, not in the remainder */
static inline int x3_axial_play(const gm_three_d *g, int b) { return g->n_axial_gap && g->axial_gap_m[b] > 0.0; }

/* The axial bearings with clearance (the dead zone +/- gap on the body's axial deflection,
 * station_row 4: body minus support): forces into f (nq) and their axial support forces into rec3
 * (always: the run summary and the outputs read them).  The springs without play stay in the
 * linear remainder (x3_supports), as before the clearance existed. */
static void x3_axial(const gm_arrays_t *d, const double *q, const double *v, double *f, double *rec3, double *pe,
                     double *pd) {
    const gm_three_d *g = d->x3->g;
    const int n = d->n, nb = n + 3;
    if (!g->n_axial_gap) return;
    for (int b = 0; b < nb; b++) {
        if (!x3_axial_play(g, b)) continue;
        const double *st = g->station + (size_t)7 * b;
        const double *pr = g->station_row + ((size_t)b * GM3_STATION_ROWS + 4) * GM3_ROW_PAIRS * 2;
        double dq = 0.0, dv = 0.0, gap = d->x3->no_clearance ? 0.0 : g->axial_gap_m[b], fa = 0.0;
        for (int p = 0; p < GM3_ROW_PAIRS; p++) {
            int i = (int)pr[2 * p];
            if (i < 0) continue;
            dq += pr[2 * p + 1] * q[i];
            dv += pr[2 * p + 1] * v[i];
        }
        double pen = dq > gap ? dq - gap : (dq < -gap ? dq + gap : 0.0);
        if (pen != 0.0 || gap == 0.0) {   /* in contact (the static start's linear model: always) */
            fa = -(st[5] * pen + st[6] * dv);
            *pe += 0.5 * st[5] * pen * pen;
            *pd += st[6] * dv * dv;
            for (int p = 0; p < GM3_ROW_PAIRS; p++) {
                int i = (int)pr[2 * p];
                if (i >= 0) f[i] += fa * pr[2 * p + 1];
            }
        }
        rec3[GM3_R_PER_PLANET * n + 2 * nb + b] = fa;
    }
}

/* The supports' linear remainder (K_b3d - K_b planar, C likewise; gm3_arrays_t): forces on every
 * coordinate into f (nq); with energy, its spring energy 0.5 q.K q and damper power v.C v (read
 * only by rows and the run summary).  One loop over both triangles' entries, the rows in turn:
 * the former upper-triangle loop updated the same row of f entry after entry (a chain of stores
 * and loads) and summed the energy on every call. */
static void x3_supports(const gm3_arrays_t *x3, const double *q, const double *v, double *f, double *pe, double *pd,
                        int energy) {
    const int ne = x3->nsr;
    const int *ti = x3->sr_i, *tj = x3->sr_j;
    const double *tk = x3->sr_k, *tc = x3->sr_c;
    if (!energy) {
        for (int t = 0; t < ne; t++) f[ti[t]] -= tk[t] * q[tj[t]] + tc[t] * v[tj[t]];
        return;
    }
    double e = 0.0, p = 0.0;
    for (int t = 0; t < ne; t++) {
        int i = ti[t], j = tj[t];
        double fk = tk[t] * q[j], fc = tc[t] * v[j];
        f[i] -= fk + fc;
        e += q[i] * fk;
        p += v[i] * fc;
    }
    *pe += 0.5 * e;
    *pd += p;
}

/* The central members' bearing bores misaligned in the housing (three_d.bore_misalignment, housing
 * axes; three_d.py _bore_misalignment): the support's zero q0_h is fixed in the housing, so in the
 * carrier frame, at the carrier's angle phi_c from the housing (cs, sn its cosine and sine), it is
 * q0 = R(-phi_c) q0_h, turning at -w_c: q0' = w_c (q0_y, -q0_x) for each pair (x, y) and (theta_1,
 * theta_2).  Every support spring of the member deflects by row . (q - q0): the remainder's part is
 * the load K q0 + C q0' (K, C isotropic about the axis: R(-phi_c) of K q0_h, the derivative of
 * R(-phi_c) C q0_h), its energy -q . K q0 (the rest, 0.5 q0 . K q0, is constant) and the damper's
 * power (v - q0') . C (v - q0') in place of v . C v.  Out: per member q0 and q0' at x, y (the planar
 * bearing reads q - q0), and the station rows' offsets and their rates (bo: A x, A y, B x, B y, then
 * the four rates: x3_station, x3_station_bearing).  The record: the zero's motion in the kernel frame
 * does work on the member, (-K (q - q0) - C (v - q0')) . q0' = -q . K q0' - (v - q0') . C q0' (q0 . K q0'
 * = 0: K isotropic about the axis), into p_ext (external: the housing's, outside the recorded energies;
 * the planar bearing's part needs none, its rates and its kinetic energy's being the housing frame's). */
static inline void x3_turn(const double *h, double cs, double sn, double w_c, double *x, double *xv) {
    x[0] = cs * h[0] + sn * h[1];
    x[1] = -sn * h[0] + cs * h[1];
    xv[0] = w_c * x[1];
    xv[1] = -w_c * x[0];
}

static void x3_bore(const gm3_arrays_t *x3, double cs, double sn, double w_c, const double *q, const double *v,
                    double *f, double bq[3][4], double bo[3][8], double *pe, double *pd, double *p_ext, int energy) {
    for (int j = 0; j < 3; j++) {
        const double *h = x3->g->bore + (size_t)j * GM3_BORE;
        const int at[4] = {3 * j, 3 * j + 1, x3->nqp + 3 * j + 1, x3->nqp + 3 * j + 2};   /* x, y, theta_1, theta_2 */
        double q0[4], q0v[4], fk[4], fkv[4], fc[4], fcv[4];
        for (int p = 0; p < 2; p++) {
            x3_turn(h + 2 * p, cs, sn, w_c, q0 + 2 * p, q0v + 2 * p);
            x3_turn(h + 4 + 2 * p, cs, sn, w_c, fk + 2 * p, fkv + 2 * p);
            x3_turn(h + 8 + 2 * p, cs, sn, w_c, fc + 2 * p, fcv + 2 * p);   /* fcv: C q0' */
            x3_turn(h + 12 + 2 * p, cs, sn, w_c, bo[j] + 2 * p, bo[j] + 4 + 2 * p);
        }
        for (int i = 0; i < 4; i++) {
            f[at[i]] += fk[i] + fcv[i];
            if (energy) {
                *pe -= fk[i] * q[at[i]];
                *pd += (q0v[i] - 2.0 * v[at[i]]) * fcv[i];
                *p_ext -= q[at[i]] * fkv[i] + (v[at[i]] - q0v[i]) * fcv[i];
            }
        }
        bq[j][0] = q0[0];
        bq[j][1] = q0[1];
        bq[j][2] = q0v[0];
        bq[j][3] = q0v[1];
    }
}

#if defined(__GNUC__)
#define GM3_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GM3_ALWAYS_INLINE inline
#endif

/* A line-spring flank's face (docs/three-d-dynamics.md "Partial face contact"): its tilt and rate, a
 * double helix's half difference and rate, the most the face adds to the centre's compression
 * (|th| a + |dq|), and, in partial contact (partial 1: x3_line_partial), its moment, difference,
 * springs' force and face-load factor. */
typedef struct {
    double th, thv;              /* the face tilt [rad] and its rate [rad/s] */
    double dq, dv;               /* double helix: the halves' half-difference compression [m], rate [m/s] */
    double reach;                /* [m] */
    double moment, diff, spring, khb;
    int partial;
} x3_line_t;

/* The face of planet k's flank (mesh, fl) at q: its tilt (the elastic ring's out-of-plane part th_el,
 * NULL: none; the lead slope; the runout), a double helix's half difference and the reach, a the half
 * length of the face (of a helix's half face) [m].  Their rates: x3_line_rates, for a flank whose
 * face touches (an open flank, the back flank mostly, needs none). */
static inline void x3_line_tilt(const gm_arrays_t *d, const double *q, int k, int mesh, int fl, const double *th_el,
                                double a, x3_line_t *s) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const int gat = x3_gear_at(x3, mesh), pat = x3_planet_at(x3, k), i = 2 * mesh + fl;
    const double *trow = x3_row(g->tilt_row, k, mesh, fl);
    double th = oop_dot(trow, q, gat, pat);
    if (th_el) th += th_el[i];
    if (g->n_tilt_offset > 0) th += g->tilt_offset[4 * k + i];
    if (g->n_wobble > 0) th += x3_wobble_dot(d, trow, q, k, mesh);
    s->th = th;
    s->thv = s->dv = 0.0;
    s->dq = g->double_helical ? oop_dot(x3_row(g->dh_row, k, mesh, fl), q, gat, pat) : 0.0;
    s->reach = fabs(th) * a + fabs(s->dq);
    s->partial = 0;   /* the loads are x3_line_partial's, read only where it ran */
}

/* x3_line_tilt's rates at v (the runout enters the tilt, not its rate) */
static inline void x3_line_rates(const gm_arrays_t *d, const double *v, int k, int mesh, int fl, const double *th_el,
                                 x3_line_t *s) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const int gat = x3_gear_at(x3, mesh), pat = x3_planet_at(x3, k);
    double thv = oop_dot(x3_row(g->tilt_row, k, mesh, fl), v, gat, pat);
    if (th_el) thv += th_el[4 + 2 * mesh + fl];
    s->thv = thv;
    if (g->double_helical) s->dv = oop_dot(x3_row(g->dh_row, k, mesh, fl), v, gat, pat);
}

/* 1 when the flank (centre compression comp [m], rate [m/s], stiffness kk, damping cm, half length a)
 * pushes along its whole face -- every half in contact over its whole face and its load per length
 * k w + c_m r > 0 at both ends -- where the distributed law is exactly the flank law, the tilting
 * spring and the double helix's difference spring (flank(), x3_mesh_body): the run takes them, as it
 * did before partial contact existed. */
static inline int x3_line_full(int dh, double comp, double rate, double kk, double cm, double a, const x3_line_t *s) {
    if (!(comp > 0.0) || !(comp >= s->reach)) return 0;
    double kh = dh ? 0.5 * kk : kk, ch = dh ? 0.5 * cm : cm, edge = fabs(kh * s->th + ch * s->thv) * a;
    if (!dh) return kh * comp + ch * rate >= edge;
    return kh * (comp + s->dq) + ch * (rate + s->dv) >= edge && kh * (comp - s->dq) + ch * (rate - s->dv) >= edge;
}

/* The flank in partial face contact (x3_line_full 0): each half of a double helix (sigma = +1, -1;
 * centre comp + sigma dq, k / 2, c_m / 2) over its own half face, one helix over the face (x3_face_law).
 * Returns the flank force [N]; the moment, the halves' difference, the springs' force and the larger
 * half's face-load factor into s; with energy the potential and the damper power. */
static double x3_line_partial(int dh, double comp, double rate, double kk, double cm, double a, x3_line_t *s,
                              double *pe, double *pd, int energy) {
    const int nh = dh ? 2 : 1;
    double F = 0.0, M = 0.0, D = 0.0, Fk = 0.0, khb = 0.0;
    for (int h = 0; h < nh; h++) {
        double sg = h == 0 ? 1.0 : -1.0;
        x3_face_t o;
        x3_face_law(comp + sg * s->dq, s->th, rate + sg * s->dv, s->thv, a, kk / nh, cm / nh, &o);
        F += o.F;
        M += o.M;
        D += sg * o.F;
        Fk += o.Fk;
        if (o.khb > khb) khb = o.khb;
        if (energy) {
            *pe += o.E;
            *pd += o.P;
        }
    }
    s->moment = M;
    s->diff = dh ? D : 0.0;
    s->spring = Fk;
    s->khb = khb;
    s->partial = 1;
    return F;
}

/* The line springs' flank energies per unit stiffness (the run summary's parametric work and the
 * profile error's step form, gm_summary.c): planet k's flanks (sun A, sun B, ring A, ring B) at their
 * centre compressions comp [m] and the faces' tilts at q (x3_line_tilt, the elastic ring's out-of-plane
 * part too).  The flank's potential is linear in its stiffness, E = k eps(c, th, dq), in full contact and
 * in partial (x3_face_law: the flank law, the tilting spring and a double helix's difference spring in
 * full contact, the distributed law's energy in partial), and its spring force F_k = k f(c, th, dq): both
 * geometric (the damper's clamping does not enter them).  eps [m^2] and fkk = F_k / k [m] out, 0 for an
 * open flank.  d: a 3-D model with line springs (no face slices). */
void gm3_line_flank_energy(const gm_arrays_t *d, const double *q, const double *v, int k, const double *comp,
                           double *eps, double *fkk) {
    const gm3_arrays_t *x3 = d->x3;
    const gmr_arrays_t *xr = d->xr;
    const int dh = x3->g->double_helical, nh = dh ? 2 : 1;
    double th_el[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    const int oop = xr && gmo_on(xr);
    if (oop) {   /* evaluate_body's: the ring's twist and slope tilt the ring flanks' faces */
        double orow[4 * GMR_MAX_MODES];
        gmo_sums os;
        const double *L = d->PL + (size_t)k * GM_NL;
        gmo_at(xr, L[L_PSI] - (q[5] - q[2]), -(v[5] - v[2]), q + xr->nqp + xr->nip, v + xr->nqp + xr->nip, orow, &os);
        th_el[2] = os.t[0];
        th_el[3] = os.t[1];
    }
    for (int i = 0; i < 4; i++) {
        const int mesh = i / 2, fl = i % 2;
        const double a = sqrt(3.0 * x3->g->tilt_stiffness_Nm_per_rad[mesh] / x3->k_mean[mesh]);
        x3_line_t s;
        x3_line_tilt(d, q, k, mesh, fl, oop ? th_el : NULL, a, &s);
        eps[i] = fkk[i] = 0.0;
        for (int h = 0; h < nh; h++) {
            x3_face_t o;
            x3_face_law(comp[i] + (h == 0 ? 1.0 : -1.0) * s.dq, s.th, 0.0, 0.0, a, 1.0 / nh, 0.0, &o);
            eps[i] += o.E;
            fkk[i] += o.Fk;
        }
    }
}

/* The meshes' out-of-plane loads of planet k: F (sun A, sun B, ring A, ring B) the flanks' forces
 * [N], kk their contact stiffness (0: open), comp their compressions [m], S their faces (x3_line_tilt;
 * in partial contact their loads, x3_line_partial), tkm and tcm per mesh the tilting stiffness per
 * unit mesh stiffness [m^2/rad] and the tilting damping [N m s/rad]; into f (nq) and rec3.  outputs:
 * also the face-load factors and the energy and power of these terms (rows and the run summary read
 * them; a step does not).  extras (a constant at each call, x3_mesh): 0 compiles the double helix
 * out, so a set without it runs the code it ran before it existed. */
static GM3_ALWAYS_INLINE void x3_mesh_body(const gm_arrays_t *d, int k, const double *F, const double *kk,
                                           const double *comp, const x3_line_t *S, const double *tkm,
                                           const double *tcm, double *f, double *rec3, double *pe, double *pd,
                                           int outputs, const int extras, double *mo_el) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const int n = d->n, pat = x3_planet_at(x3, k), fl_loaded = d->P[P_LOADED_B] > 0.0;
    const int dh = extras && g->double_helical;
    double e = 0.0, p = 0.0;
    for (int mesh = 0; mesh < 2; mesh++) {
        int gat = x3_gear_at(x3, mesh);
        double c_mesh = dh ? d->P[mesh == 0 ? P_CM_S : P_CM_R] : 0.0;
        double axial = 0.0, moment = 0.0;
        for (int fl = 0; fl < 2; fl++) {
            int i = 2 * mesh + fl;
            const x3_line_t *s = S + i;
            const double *trow = x3_row(g->tilt_row, k, mesh, fl);
            if (F[i] != 0.0 && x3->mesh_row_on[4 * k + i]) {   /* a spur flank's row is 0: no out-of-plane load */
                const double *row = x3_row(g->mesh_row, k, mesh, fl);
                oop_add(row, -F[i], f, gat, pat);
                axial -= F[i] * row[3];
            }
            if (dh && kk[i] > 0.0) {
                /* the two helices' half-difference: a spring with the flank's stiffness and damping
                 * (three_d.py _mesh_rows: the halves in full contact, exactly), or the halves' loads */
                const double *drow = x3_row(g->dh_row, k, mesh, fl);
                double fd = s->partial ? s->diff : kk[i] * s->dq + c_mesh * s->dv;
                oop_add(drow, -fd, f, gat, pat);
                axial -= fd * drow[3];
                if (!s->partial) {
                    e += 0.5 * kk[i] * s->dq * s->dq;
                    p += c_mesh * s->dv * s->dv;
                }
            }
            if (kk[i] > 0.0) {
                /* full contact: the tilting stiffness follows the flank's stiffness wave; partial: the
                 * distributed load's moment (its energy and power counted with its force) */
                double mo;
                if (s->partial) {
                    mo = s->moment;
                } else {
                    double kt = kk[i] * tkm[mesh], ct = tcm[mesh], th = s->th, thv = s->thv;
                    mo = kt * th + ct * thv;
                    e += 0.5 * kt * th * th;
                    p += ct * thv * thv;
                }
                if (mo_el) mo_el[i] = mo;
                oop_add(trow, -mo, f, gat, pat);
                moment += mo;
            }
        }
        rec3[mesh * n + k] = axial;
        rec3[(2 + mesh) * n + k] = moment;
        if (outputs) {
            int il = 2 * mesh + fl_loaded;
            double kt0 = g->tilt_stiffness_Nm_per_rad[mesh];
            rec3[(4 + mesh) * n + k] =
                S[il].partial ? S[il].khb
                              : face_load_factor(comp[il], S[il].th,
                                                 g->n_face_tilt ? g->face_tilt_stiffness_Nm_per_rad[mesh] : kt0,
                                                 x3->k_mean[mesh], g->face_width_m[mesh]);
        }
    }
    if (outputs) {
        *pe += e;
        *pd += p;
    }
}

/* mo_el (NULL: none): the flanks' tilting moments out (0 for a flank out of contact), for the
 * elastic ring's out-of-plane modes */
static GM3_ALWAYS_INLINE void x3_mesh(const gm_arrays_t *d, int k, const double *F, const double *kk,
                                      const double *comp, const x3_line_t *S, const double *tkm, const double *tcm,
                                      double *f, double *rec3, double *pe, double *pd, int outputs, double *mo_el) {
    if (d->x3->g->double_helical)
        x3_mesh_body(d, k, F, kk, comp, S, tkm, tcm, f, rec3, pe, pd, outputs, 1, mo_el);
    else
        x3_mesh_body(d, k, F, kk, comp, S, tkm, tcm, f, rec3, pe, pd, outputs, 0, mo_el);
}

/* -- face-sliced meshes (three_d.face_slices = n >= 2; docs/three-d-dynamics.md) -------------
 *
 * Each flank (each helix of a double helix, over its own half face) is n springs k(t) / (n H) (H
 * helices) with dampers c_m / (n H) at the offsets s_i along the face from the helix's centre
 * (x3->slice_s: the midpoints, stretched so that the slices' tilting stiffness is the mesh's).  Slice
 * i of helix h (sigma_h = +1, -1; one helix: +1 and no difference row) compresses by
 *     d_i = c + sigma_h (dh_row . q) + theta_w s_i,
 * c the flank's compression at the face centre, theta_w its face tilt (tilt_row . q, the lead slope,
 * the runout), and acts only while d_i > 0 (a contact cannot pull), so the slices replace the flank
 * law, the tilting spring and the double helix's difference spring with one conservative law:
 * potential sum 1/2 k_i max(0, d_i)^2.  Its loads: the flank force F = sum f_i on the mesh row (as
 * the line spring's), the moment M = sum f_i s_i on the tilt row, the helices' difference
 * D = sum sigma_h f_hi on the difference row. */
typedef struct {
    double th, thv;              /* the face tilt [rad] and its rate [rad/s] */
    double dq, dv;               /* double helix: the halves' half-difference compression [m], rate [m/s] */
    double reach;                /* the most any slice adds to the centre's compression [m] */
    double moment, diff, khb;    /* M [N m], D [N], the face-load factor (max slice load / mean) */
    double spring;               /* the springs' part of F, sum k_i d_i [N] (the profile error's power) */
} x3_slice_t;

/* The face tilt, the double helix's difference and their reach for planet k's flank (mesh, fl); its
 * loads zeroed (they stay 0 while the flank is open). */
static inline void x3_slice_tilt(const gm_arrays_t *d, const double *q, const double *v, int k, int mesh, int fl,
                                 x3_slice_t *s) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    int gat = x3_gear_at(x3, mesh), pat = x3_planet_at(x3, k);
    const double *trow = x3_row(g->tilt_row, k, mesh, fl);
    double th = oop_dot(trow, q, gat, pat);
    if (g->n_tilt_offset) th += g->tilt_offset[4 * k + 2 * mesh + fl];
    if (g->n_wobble) th += x3_wobble_dot(d, trow, q, k, mesh);   /* runout: in the tilt, not its rate */
    s->th = th;
    s->thv = oop_dot(trow, v, gat, pat);
    s->dq = s->dv = 0.0;
    if (g->double_helical) {
        const double *drow = x3_row(g->dh_row, k, mesh, fl);
        s->dq = oop_dot(drow, q, gat, pat);
        s->dv = oop_dot(drow, v, gat, pat);
    }
    s->reach = fabs(th) * x3->slice_s[mesh][x3->slices - 1] + fabs(s->dq);
    s->moment = s->diff = s->khb = 0.0;
}

/* The slices of a flank with centre compression comp [m] and rate [m/s], stiffness kk [N/m] and
 * damping cm [N s/m] (the whole flank's): returns the flank force [N]; the moment, difference and
 * face-load factor into s; with energy their spring energy and damper power (flank()'s law per
 * slice).  always: the linear law (the static start's), every slice engaged. */
static double x3_slices(const gm3_arrays_t *x3, int mesh, double comp, double rate, double kk, double cm,
                        int always, x3_slice_t *s, double *pe, double *pd, int energy) {
    const int ns = x3->slices, nh = x3->g->double_helical ? 2 : 1;
    const double *sp = x3->slice_s[mesh];
    const double ki = kk / (ns * nh), ci = cm / (ns * nh);
    double F = 0.0, M = 0.0, D = 0.0, khb = 0.0, spring = 0.0;
    for (int h = 0; h < nh; h++) {
        double sg = h == 0 ? 1.0 : -1.0;
        double c0 = comp + sg * s->dq, r0 = rate + sg * s->dv, fh = 0.0, peak = 0.0;
        for (int i = 0; i < ns; i++) {
            double di = c0 + s->th * sp[i];
            if (!(di > 0.0) && !always) continue;
            double ri = r0 + s->thv * sp[i];
            double f = ki * di + ci * ri;
            if (f < 0.0 && !always) f = 0.0;
            spring += ki * di;
            if (energy) {
                *pe += 0.5 * ki * di * di;
                *pd += (f - ki * di) * ri;
            }
            fh += f;
            M += f * sp[i];
            if (f > peak) peak = f;
        }
        F += fh;
        D += sg * fh;
        if (fh > 0.0 && ns * peak / fh > khb) khb = ns * peak / fh;   /* per helix: max over its mean */
    }
    s->moment = M;
    s->diff = D;
    s->khb = khb;
    s->spring = spring;
    return F;
}

/* The sliced meshes' out-of-plane loads of planet k (x3_mesh's, with S the flanks' x3_slices
 * results): F on the mesh rows, M on the tilt rows, D on the difference rows; axial forces, moments
 * and (outputs) the loaded flanks' face-load factors into rec3. */
static void x3_mesh_sliced(const gm_arrays_t *d, int k, const double *F, const x3_slice_t *S, double *f,
                           double *rec3, int outputs) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const int n = d->n, pat = x3_planet_at(x3, k), fl_loaded = d->P[P_LOADED_B] > 0.0;
    for (int mesh = 0; mesh < 2; mesh++) {
        int gat = x3_gear_at(x3, mesh);
        double axial = 0.0, moment = 0.0;
        for (int fl = 0; fl < 2; fl++) {
            int i = 2 * mesh + fl;
            if (F[i] != 0.0 && x3->mesh_row_on[4 * k + i]) {
                const double *row = x3_row(g->mesh_row, k, mesh, fl);
                oop_add(row, -F[i], f, gat, pat);
                axial -= F[i] * row[3];
            }
            if (S[i].moment != 0.0) {
                oop_add(x3_row(g->tilt_row, k, mesh, fl), -S[i].moment, f, gat, pat);
                moment += S[i].moment;
            }
            if (S[i].diff != 0.0) {
                const double *drow = x3_row(g->dh_row, k, mesh, fl);
                oop_add(drow, -S[i].diff, f, gat, pat);
                axial -= S[i].diff * drow[3];
            }
        }
        rec3[mesh * n + k] = axial;
        rec3[(2 + mesh) * n + k] = moment;
        if (outputs) rec3[(4 + mesh) * n + k] = S[2 * mesh + fl_loaded].khb;
    }
}

/* 1 when every slice of planet k's flank (mesh, fl) with centre compression comp [m] touches at q
 * (the line spring: its whole face, x3_line_tilt's reach |th| a + |dq|, without an elastic ring's
 * out-of-plane tilt): the flank is then the flank law k c, whose step averages (gm_sample_forces,
 * gm_evaluate_sampled) and damper correction (loaded_forces_at) the rows of stepped waves take. */
static int x3_full_face(const gm_arrays_t *d, const double *q, int k, int mesh, int fl, double comp) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    int gat = x3_gear_at(x3, mesh), pat = x3_planet_at(x3, k);
    const double *trow = x3_row(g->tilt_row, k, mesh, fl);
    double th = oop_dot(trow, q, gat, pat);   /* x3_slice_tilt's tilt and reach, without the rates */
    if (g->n_tilt_offset) th += g->tilt_offset[4 * k + 2 * mesh + fl];
    if (g->n_wobble) th += x3_wobble_dot(d, trow, q, k, mesh);
    double dq = g->double_helical ? fabs(oop_dot(x3_row(g->dh_row, k, mesh, fl), q, gat, pat)) : 0.0;
    if (x3->slices) return comp - (fabs(th) * x3->slice_s[mesh][x3->slices - 1] + dq) > 0.0;
    /* the line spring: comp - dq > |th| a, a^2 = 3 k_tilt / k_mean (no square root a step) */
    double free = comp - dq;
    return free > 0.0 && free * free * x3->k_mean[mesh] > 3.0 * g->tilt_stiffness_Nm_per_rad[mesh] * th * th;
}

/* Support forces of body b at its stations A and B and on its axial spring (rec3): the planar
 * radial force (fx, fy: on the body, in its axes) shared between the stations, plus the linear
 * station terms of the tilts (station deflection minus the mass centre's); bo (NULL: none) a
 * misaligned bore's station offsets and their rates (x3_bore). */
static void x3_station(const gm_arrays_t *d, const double *q, const double *v, int b, double fx, double fy,
                       double *rec3, const double *bo) {
    const gm_three_d *g = d->x3->g;
    const int n = d->n, nb = n + 3;
    const double *st = g->station + (size_t)7 * b;
    const double *rows = g->station_row + (size_t)b * GM3_STATION_ROWS * GM3_ROW_PAIRS * 2;
    double dq[GM3_STATION_ROWS], dv[GM3_STATION_ROWS];
    for (int r = 0; r < GM3_STATION_ROWS; r++) {
        const double *pr = rows + r * GM3_ROW_PAIRS * 2;
        dq[r] = dv[r] = 0.0;
        for (int p = 0; p < GM3_ROW_PAIRS; p++) {
            int i = (int)pr[2 * p];
            if (i < 0) continue;
            dq[r] += pr[2 * p + 1] * q[i];
            dv[r] += pr[2 * p + 1] * v[i];
        }
        if (g->n_station_offset && r < 4) dq[r] -= g->station_offset[4 * b + r];   /* a tilted pin */
        if (bo && r < 4) {   /* a misaligned bore (x3_bore) */
            dq[r] -= bo[r];
            dv[r] -= bo[4 + r];
        }
    }
    double share[2] = {st[0], 1.0 - st[0]};
    for (int s = 0; s < 2; s++) {
        double ax = share[s] * (fx - st[1] * dq[2 * s] - st[3] * dv[2 * s]);
        double ay = share[s] * (fy - st[2] * dq[2 * s + 1] - st[4] * dv[2 * s + 1]);
        rec3[GM3_R_PER_PLANET * n + s * nb + b] = sqrt(ax * ax + ay * ay);
    }
    if (!x3_axial_play(g, b)) rec3[GM3_R_PER_PLANET * n + 2 * nb + b] = -(st[5] * dq[4] + st[6] * dv[4]);
}

/* 1: body b's radial bearing acts at its two stations (three_d.station_gap_m), not at its mass centre */
static inline int x3_at_stations(const gm3_arrays_t *x3, int b) {
    return x3->g->n_station_gap && x3->g->station_gap_m[2 * b] >= 0.0;
}

/* The radial bearing of body b at its stations A and B: the station's deflection is the mass
 * centre's (dx, dy: body minus support, in the body's axes; dvx, dvy its rate) plus the station
 * row's out-of-plane part; each station has its share of the stiffness and damping and its own
 * clearance dead zone.  Returns the in-plane resultant on the body (*fbx, *fby, as the planar
 * bearing), puts the tilts' (and the support's) generalized forces into f, the station forces
 * into rec3.  bo (NULL: none): a misaligned bore's station offsets and their rates (x3_bore; dx, dy
 * are then already taken from the bore's zero).
 * slip (a central member's; NULL: a planet, whose pin turns with the frame): w_c z x q + q0', the rate at
 * which the mass centre's housing-frame motion and a misaligned bore's moving zero (q0', x3_bore) leave
 * the carrier-frame potential behind.  The record's kinetic energy is the housing frame's, the stations'
 * potential the carrier frame's, so their loads do work from outside the record: per station
 * F_k . (slip + bo') + F_d . bo' (F_k, F_d its spring and damper force, bo' its offset's rate; the damper
 * acts on the housing-frame rate), added to *work (p3ext: the frame's moment of the spring force, which
 * the remainder's in-plane loads have in x3_accelerations, and the moving zero's work, which the
 * remainder's has in x3_bore; docs/three-d-dynamics.md "The numpy twin of the 3-D evaluation"). */
static void x3_station_bearing(const gm_arrays_t *d, const double *q, const double *v, int b, double dx, double dy,
                               double dvx, double dvy, double *f, double *rec3, double *pe, double *pd, double *fbx,
                               double *fby, const double *bo, const double *slip, double *work) {
    const gm_three_d *g = d->x3->g;
    const int n = d->n, nb = n + 3;
    const double *st = g->station + (size_t)7 * b;
    const double *rows = g->station_row + (size_t)b * GM3_STATION_ROWS * GM3_ROW_PAIRS * 2;
    double share[2] = {st[0], 1.0 - st[0]};
    *fbx = *fby = 0.0;
    for (int s = 0; s < 2; s++) {
        double sq[2] = {dx, dy}, sv[2] = {dvx, dvy}, fs[2] = {0.0, 0.0};
        for (int c = 0; c < 2; c++) {
            const double *pr = rows + (2 * s + c) * GM3_ROW_PAIRS * 2;
            for (int p = 0; p < GM3_ROW_PAIRS; p++) {
                int i = (int)pr[2 * p];
                if (i < 0) continue;
                sq[c] += pr[2 * p + 1] * q[i];
                sv[c] += pr[2 * p + 1] * v[i];
            }
            if (g->n_station_offset) sq[c] -= g->station_offset[4 * b + 2 * s + c];
            if (bo) {   /* a misaligned bore (x3_bore) */
                sq[c] -= bo[2 * s + c];
                sv[c] -= bo[4 + 2 * s + c];
            }
        }
        double px, py;
        double gap = d->x3->no_clearance ? 0.0 : g->station_gap_m[2 * b + s];
        if (share[s] > 0.0 && dead_zone(sq[0], sq[1], gap, &px, &py)) {
            fs[0] = -share[s] * (st[1] * px + st[3] * sv[0]);
            fs[1] = -share[s] * (st[2] * py + st[4] * sv[1]);
            *pe += 0.5 * share[s] * (st[1] * px * px + st[2] * py * py);
            *pd += share[s] * (st[3] * sv[0] * sv[0] + st[4] * sv[1] * sv[1]);
            if (slip) {
                double kx = -share[s] * st[1] * px, ky = -share[s] * st[2] * py;
                double box = bo ? bo[4 + 2 * s] : 0.0, boy = bo ? bo[4 + 2 * s + 1] : 0.0;
                *work += kx * (slip[0] + box) + ky * (slip[1] + boy)
                         - share[s] * (st[3] * sv[0] * box + st[4] * sv[1] * boy);
            }
            for (int c = 0; c < 2; c++) {
                const double *pr = rows + (2 * s + c) * GM3_ROW_PAIRS * 2;
                for (int p = 0; p < GM3_ROW_PAIRS; p++) {
                    int i = (int)pr[2 * p];
                    if (i >= 0) f[i] += fs[c] * pr[2 * p + 1];
                }
            }
        }
        *fbx += fs[0];
        *fby += fs[1];
        rec3[GM3_R_PER_PLANET * n + s * nb + b] = sqrt(fs[0] * fs[0] + fs[1] * fs[1]);
    }
    if (!x3_axial_play(g, b)) {   /* the axial spring's force (x3_station's, which this body skips) */
        const double *pr = rows + 4 * GM3_ROW_PAIRS * 2;
        double aq = 0.0, av = 0.0;
        for (int p = 0; p < GM3_ROW_PAIRS; p++) {
            int i = (int)pr[2 * p];
            if (i < 0) continue;
            aq += pr[2 * p + 1] * q[i];
            av += pr[2 * p + 1] * v[i];
        }
        rec3[GM3_R_PER_PLANET * n + 2 * nb + b] = -(st[5] * aq + st[6] * av);
    }
}

/* The crown's drop [m] at the centres of a roller's ns laminae, u_j = (2 j + 1) / ns - 1 along it
 * (three_d.roller_contact: kind, drop or scale; docs/three-d-dynamics.md): circular in its small-drop
 * (parabolic) form D u^2 with D the drop at the roller's ends (the arc z^2 / 2R differs from it by
 * about D (D / L)^2, far below a micrometre's drop); logarithmic Lundberg's A ln(1 / (1 - u^2)),
 * unbounded at the very ends, finite at every lamina's centre (|u_j| <= 1 - 1 / ns). */
static void x3_roller_crown(const double *contact, int ns, double *crown) {
    const int kind = (int)contact[1];
    for (int j = 0; j < ns; j++) {
        double u = (2.0 * j + 1.0) / ns - 1.0;
        crown[j] = kind == GM3_CROWN_CIRCULAR ? contact[2] * u * u
                   : kind == GM3_CROWN_LOGARITHMIC ? -contact[2] * log1p(-u * u) : 0.0;
    }
}

/* A sliced rolling-element planet bearing (three_d.roller_slices = ns >= 1; docs/three-d-dynamics.md
 * "Rolling-element planet bearings"): stations A and B are each a row of the planar law's Z rollers at
 * the cage angle (ang0 = cage x the planet's spin relative to the carrier) + 2 pi i / Z, row s with
 * its share w_s of the contact stiffness K; each roller's line contact of length L is split into ns
 * laminae at z_j = z_s - L/2 + (j + 1/2) L / ns.  Lamina j of roller i deflects by the planet's
 * transverse deflection relative to the pin at z_j (the mass centre's dr, dt plus (a0 + z_j a1) . the
 * tilts: three_d.roller_rows) along e_i, less the clearance gap, and carries w_s K / ns <delta>_+^e: a
 * uniform deflection gives w_s K delta^e per roller, the planar law.  With three_d.roller_contact (the
 * line-contact law) each row is a whole row of rollers, lamina j carrying K_L / ns <delta - crown_j>_+^(10/9)
 * (K_L = c_L L^(8/9), Palmgren's length law, so an aligned uncrowned roller is K_L delta^(10/9) for any ns;
 * crown_j: x3_roller_crown).  The forces' generalized parts
 * go to the planet's and the carrier's tilts (f), their in-plane resultant to *fbr, *fbt (as the
 * planar bearing's, with its damper on the mass centre's rate while any lamina touches); station
 * outputs (with outputs: rows and the run summary): each row's resultant (and its share of the
 * damper), and the axial spring's force.  The static start's linear model
 * (no_clearance) puts the linear bearing (kpr, kpt) at the two stations instead, as the planar
 * bearing plus the remainder's station springs that the rollers replace. */
static void x3_roller_bearing(const gm_arrays_t *d, const double *q, const double *v, int k, double phi, double dr,
                              double dt, double dvr, double dvt, double *f, double *rec3, double *pe, double *pd,
                              double *fbr, double *fbt, int energy, int outputs) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const double *P = d->P, *rw = g->roller_row + (size_t)k * GM3_ROLLER_ROW, *rs = g->roller_station;
    const int n = d->n, nb = n + 3, ns = g->roller_slices, pat = x3_planet_at(x3, k);
    const int at[4] = {pat + 1, pat + 2, x3->nqp + 1, x3->nqp + 2};   /* planet theta_1, theta_2, carrier's */
    double a[4] = {-rw[16], -rw[17], -rw[18], -rw[19]}, av[4] = {0.0, 0.0, 0.0, 0.0};   /* a0_r, a0_t, a1_r, a1_t */
    for (int i = 0; i < 4; i++)
        for (int c = 0; c < 4; c++) {
            a[c] += rw[4 * c + i] * q[at[i]];
            av[c] += rw[4 * c + i] * v[at[i]];
        }
    const double share[2] = {rs[2], 1.0 - rs[2]}, len = rs[3], dz = len / ns;
    double fr[2] = {0.0, 0.0}, ft[2] = {0.0, 0.0};   /* each row's force on the planet */
    double mr = 0.0, mt = 0.0;                        /* and its sum of z times it (the a1 rows' load) */
    double dfr = 0.0, dft = 0.0;                      /* the damper's force (at the mass centre) */
    if (x3->no_clearance == 1) {
        /* the start's linear model: the linear bearing at the stations, bilateral (no_clearance 2, the
         * start's nonlinear pass in gm_model.c nonlinear_start: the rollers' own law below) */
        for (int s = 0; s < 2; s++) {
            double z = rs[s];
            double xr = dr + a[0] + z * a[2], xt = dt + a[1] + z * a[3];
            fr[s] = -share[s] * P[P_KPR] * xr;
            ft[s] = -share[s] * P[P_KPT] * xt;
            mr += z * fr[s];
            mt += z * ft[s];
            if (energy) *pe += 0.5 * share[s] * (P[P_KPR] * xr * xr + P[P_KPT] * xt * xt);
        }
        dfr = -P[P_CPR] * dvr;
        dft = -P[P_CPT] * dvt;
    } else {
        /* the line-contact law (three_d.roller_contact): each row's roller its own K_L, 10/9, the crown's
         * drop at each lamina; else the planar law's K shared between the rows and its exponent */
        const int line = g->n_roller_contact != 0;
        const int nz = (int)P[P_NROLL];
        const double kr = line ? g->roller_contact[0] : P[P_KROLL], ex = line ? 10.0 / 9.0 : P[P_NEXP];
        const double gap = P[P_GAP_P], lin = ex == 1.0;
        double crown[100];   /* the crown's drop at each lamina's centre (roller_slices <= 100, gm_model.c) */
        if (line) x3_roller_crown(g->roller_contact, ns, crown);
        double ca[GM3_MAX_ROLLERS], sa[GM3_MAX_ROLLERS];
        double c0 = cos(P[P_CAGE] * phi), s0 = sin(P[P_CAGE] * phi);
        double c_step = cos(TWO_PI / nz), s_step = sin(TWO_PI / nz);
        for (int e = 0; e < nz; e++) {   /* the planar law's recurrence */
            ca[e] = c0;
            sa[e] = s0;
            double c_new = c0 * c_step - s0 * s_step;
            s0 = s0 * c_step + c0 * s_step;
            c0 = c_new;
        }
        int hit = 0;
        for (int s = 0; s < 2; s++) {
            if (!(share[s] > 0.0)) continue;
            /* a line-contact row is a whole row of rollers (three_d.py takes shares 0, 1/2, 1 only) */
            double kl = line ? kr / ns : share[s] * kr / ns, z0 = rs[s] - 0.5 * len + 0.5 * dz;
            double xr = dr + a[0] + z0 * a[2], xt = dt + a[1] + z0 * a[3];   /* at the first lamina */
            for (int e = 0; e < nz; e++) {
                double d0 = xr * ca[e] + xt * sa[e] - gap, dd = (a[2] * ca[e] + a[3] * sa[e]) * dz;
                /* the whole roller is open (a crown only takes deflection away) */
                if (d0 <= 0.0 && d0 + (ns - 1) * dd <= 0.0) continue;
                double fs = 0.0, fz = 0.0;
                for (int j = 0; j < ns; j++) {
                    double dj = line ? d0 + j * dd - crown[j] : d0 + j * dd;
                    if (dj > 0.0) {
                        double fk = kl * (lin ? dj : pow(dj, ex));
                        fs += fk;
                        fz += fk * (z0 + j * dz);
                        if (energy) *pe += fk * dj / (ex + 1.0);
                    }
                }
                if (fs > 0.0) hit = 1;
                fr[s] -= fs * ca[e];
                ft[s] -= fs * sa[e];
                mr -= fz * ca[e];
                mt -= fz * sa[e];
            }
        }
        if (hit) {
            dfr = -P[P_CPR] * dvr;
            dft = -P[P_CPT] * dvt;
        }
    }
    if (energy) *pd += -(dfr * dvr + dft * dvt);
    for (int i = 0; i < 4; i++)
        f[at[i]] += (fr[0] + fr[1]) * rw[i] + (ft[0] + ft[1]) * rw[4 + i] + mr * rw[8 + i] + mt * rw[12 + i];
    *fbr = fr[0] + fr[1] + dfr;
    *fbt = ft[0] + ft[1] + dft;
    if (!outputs) return;   /* station and axial outputs: rows and the run summary only (as x3_station) */
    for (int s = 0; s < 2; s++) {
        double ax = fr[s] + share[s] * dfr, ay = ft[s] + share[s] * dft;
        rec3[GM3_R_PER_PLANET * n + s * nb + 3 + k] = sqrt(ax * ax + ay * ay);
    }
    if (!x3_axial_play(g, 3 + k)) {   /* the axial spring's force (x3_station's, which this body skips) */
        const double *st = g->station + (size_t)7 * (3 + k);
        const double *pr = g->station_row + ((size_t)(3 + k) * GM3_STATION_ROWS + 4) * GM3_ROW_PAIRS * 2;
        double aq = 0.0, avz = 0.0;
        for (int p = 0; p < GM3_ROW_PAIRS; p++) {
            int i = (int)pr[2 * p];
            if (i < 0) continue;
            aq += pr[2 * p + 1] * q[i];
            avz += pr[2 * p + 1] * v[i];
        }
        rec3[GM3_R_PER_PLANET * n + 2 * nb + 3 + k] = -(st[5] * aq + st[6] * avz);
    }
}

/* The out-of-plane accelerations (a[nqp ..]) from the generalized forces f[nqp ..]: axial gravity
 * and base motion, and for the tilts of each spinning body the rotor equations in the carrier
 * frame at the current speeds (docs/three-d-dynamics.md):
 *   I_d th1'' = M1 - g_b th2' - s_b th1 - e_b th2 - I_d p' - q (I_p W - I_d w)
 *   I_d th2'' = M2 + g_b th1' - s_b th2 + e_b th1 - I_d q' + p (I_p W - I_d w)
 * with (p, q, w) the carrier frame's angular velocity (housing rates plus the carrier's spin), W the
 * body's absolute spin, g_b = I_p W - 2 I_d w, s_b = w (I_p W - I_d w), e_b = I_p W' - I_d w'.
 * The in-plane translations get the fictitious terms of the axial position (zero in the plane).
 * The record: the Jacobi integral's potential 0.5 s_b |theta|^2 (pe) and the tilts' kinetic energy
 * (ke); its rate differs from the generalized forces' power by two works with no potential, both
 * counted as external power (p_ext: work the spins, whose equations carry no reaction to the tilts,
 * do on the tilts; docs/three-d-dynamics.md "Energy"): the circulatory terms' e_b (th1 th2' - th2 th1')
 * and the potential's own change with the speeds, 0.5 s_b' |theta|^2, s_b' = w' h_b + w e_b
 * (h_b = I_p W - I_d w; zero at constant speeds, where the Jacobi integral is exact). */
static void x3_accelerations(const gm_arrays_t *d, const double *q, const double *v, const double *U, double *a,
                             const double *f, double w_c, double wx, double wy, double w_z, double dw_z,
                             double cs, double sn, double *ke, double *pe, double *p_ext, int want_rec,
                             int energy) {
    const gm3_arrays_t *x3 = d->x3;
    const gm_three_d *g = x3->g;
    const int n = d->n, nqp = x3->nqp;
    double odx = cs * U[U_OMEGA_DOT] + sn * U[U_OMEGA_DOT + 1], ody = -sn * U[U_OMEGA_DOT] + cs * U[U_OMEGA_DOT + 1];
    double pdot = odx + w_c * wy, qdot = ody - w_c * wx;   /* rates of the frame's transverse components */
    double gz = U[U_GRAVITY + 2], a0z = U[U_ACCEL + 2];   /* along the axis: the same in every frame */
    double w2 = wx * wx + wy * wy + w_z * w_z;
    /* a housing turning about its axis only (or still): the frame's transverse rates are 0, and with
     * them every term that couples the axial and tilting motion to the in-plane one; the axial
     * position's centripetal terms cancel (w_z^2 r_z - w2 r_z, exactly 0), so only these remain */
    if (wx == 0.0 && wy == 0.0 && pdot == 0.0 && qdot == 0.0) {
        for (int b = 0; b < n + 3; b++) {
            const double *bd = g->body + 4 * (size_t)b;
            double id = bd[1], ip = bd[2];
            int iz = nqp + 3 * b, iw = b < 3 ? 3 * b + 2 : GM_N_CENTRAL_DOF + 3 * (b - 3) + 2;
            double W = b < 3 ? U[U_OMEGA + 2] + v[iw] : w_z + v[iw], Wdot = b < 3 ? U[U_OMEGA_DOT + 2] + a[iw] : dw_z + a[iw];
            a[iz] = f[iz] * x3->inv_mass[b] + gz - a0z;
            double t1 = q[iz + 1], t2 = q[iz + 2], t1v = v[iz + 1], t2v = v[iz + 2];
            double gb = ip * W - 2.0 * id * w_z, sb = w_z * (ip * W - id * w_z), eb = ip * Wdot - id * dw_z;
            a[iz + 1] = (f[iz + 1] - gb * t2v - sb * t1 - eb * t2) * x3->inv_id[b];
            a[iz + 2] = (f[iz + 2] + gb * t1v - sb * t2 + eb * t1) * x3->inv_id[b];
            if (energy) {
                double r2 = t1 * t1 + t2 * t2, sbv = dw_z * (ip * W - id * w_z) + w_z * eb;
                *pe += 0.5 * sb * r2;
                *p_ext += eb * (t1 * t2v - t2 * t1v) + 0.5 * sbv * r2;
            }
            if (want_rec) *ke += 0.5 * (bd[0] * v[iz] * v[iz] + id * (t1v * t1v + t2v * t2v));
        }
        return;
    }
    for (int b = 0; b < n + 3; b++) {
        const double *bd = g->body + 4 * (size_t)b;
        double m = bd[0], id = bd[1], ip = bd[2], zg = bd[3];
        int iz = nqp + 3 * b, ix, iy;
        double p, qq, pd_, qd_, px, py, W, Wdot;
        if (b < 3) {
            ix = 3 * b;
            iy = ix + 1;
            p = wx; qq = wy; pd_ = pdot; qd_ = qdot;
            px = q[ix];
            py = q[iy];
            W = U[U_OMEGA + 2] + v[3 * b + 2];
            Wdot = U[U_OMEGA_DOT + 2] + a[3 * b + 2];
        } else {
            const double *L = d->PL + (size_t)(b - 3) * GM_NL;
            double cp = L[L_COS], sp = L[L_SIN];
            ix = GM_N_CENTRAL_DOF + 3 * (b - 3);
            iy = ix + 1;
            p = wx * cp + wy * sp; qq = -wx * sp + wy * cp;
            pd_ = pdot * cp + qdot * sp; qd_ = -pdot * sp + qdot * cp;
            px = d->P[P_RC] + q[ix];
            py = q[iy];
            W = w_z + v[ix + 2];
            Wdot = dw_z + a[ix + 2];
        }
        double rz = zg + q[iz], vz = v[iz];
        /* axial: gravity, base acceleration and the fictitious terms of the turning housing */
        double fict_z = a0z + (pd_ * py - qd_ * px) + w_z * (p * px + qq * py + w_z * rz) - w2 * rz
                        + 2.0 * (p * v[iy] - qq * v[ix]);
        a[iz] = f[iz] * x3->inv_mass[b] + gz - fict_z;
        /* in plane: what the axial position and velocity add to the planar fictitious terms */
        a[ix] -= qd_ * rz + p * w_z * rz + 2.0 * qq * vz;
        a[iy] -= -pd_ * rz + qq * w_z * rz - 2.0 * p * vz;
        double t1 = q[iz + 1], t2 = q[iz + 2], t1v = v[iz + 1], t2v = v[iz + 2];
        double gb = ip * W - 2.0 * id * w_z, sb = w_z * (ip * W - id * w_z), eb = ip * Wdot - id * dw_z;
        double hb = ip * W - id * w_z;
        a[iz + 1] = (f[iz + 1] - gb * t2v - sb * t1 - eb * t2 - id * pd_ - qq * hb) * x3->inv_id[b];
        a[iz + 2] = (f[iz + 2] + gb * t1v - sb * t2 + eb * t1 - id * qd_ + p * hb) * x3->inv_id[b];
        /* the rotor's energy in the turning frame (exact for constant speeds: the Jacobi integral),
         * the works without a potential as above, and the housing's rates' moments on the tilts
         * (-I_d p' - q h_b, -I_d q' + p h_b: no potential, their work at the tilts' rates) */
        if (energy) {
            double r2 = t1 * t1 + t2 * t2, sbv = dw_z * hb + w_z * eb;
            *pe += 0.5 * sb * r2;
            *p_ext += eb * (t1 * t2v - t2 * t1v) + 0.5 * sbv * r2;
            *p_ext += (-id * pd_ - qq * hb) * t1v + (-id * qd_ + p * hb) * t2v;
        }
        if (want_rec) *ke += 0.5 * (m * vz * vz + id * (t1v * t1v + t2v * t2v));
    }
}

/* ks (2 N, sun mesh then ring mesh, NAN: none): the loaded flanks' stiffness [N/m, before the
 * back-side scale] held over a sub-step of a stepped wave (gm_integrate_verlet); NULL: the tables. */
/* The record's external power of a moving housing (docs/three-d-dynamics.md "Energy", "The work of a
 * moving housing"): the record's kinetic energy is the housing frame's (each body's velocity u relative
 * to the housing, spins relative to it), and in that frame a body of mass m at r feels, besides its
 * real loads, m (g - a0 - W' x r - W x (W x r)) - 2 m W x u (W, W': the housing's angular velocity and
 * acceleration; the carrier's own turning is no load there: the kernel's carrier-frame terms in
 * w_c, w_c' are the kinematics of u).  Gravity has no potential in the record, so its work counts;
 * the Coriolis force does none on u (its own velocity: (W x u) . u = 0); the rest is m F . u.  Vectors
 * in the body's carrier-frame axes, r_z and u_z 0 in the planar model; m_xy the in-plane mass the
 * kernel's planar rows use, m_z the axial one (the 3-D body table's). */
static double housing_frame_power(double m_xy, double m_z, const double r[3], const double u[3], const double g[3],
                                  const double a0[3], const double om[3], const double omd[3]) {
    const double dot = om[0] * r[0] + om[1] * r[1] + om[2] * r[2];
    const double w2 = om[0] * om[0] + om[1] * om[1] + om[2] * om[2];
    double f[3];
    f[0] = g[0] - a0[0] - (omd[1] * r[2] - omd[2] * r[1]) - (om[0] * dot - w2 * r[0]);
    f[1] = g[1] - a0[1] - (omd[2] * r[0] - omd[0] * r[2]) - (om[1] * dot - w2 * r[1]);
    f[2] = g[2] - a0[2] - (omd[0] * r[1] - omd[1] * r[0]) - (om[2] * dot - w2 * r[2]);
    return m_xy * (f[0] * u[0] + f[1] * u[1]) + m_z * f[2] * u[2];
}

/* Any base motion in the inputs (gravity, housing rates, their rates, linear acceleration): without it
 * the record's external power is left as it was, to the bit (housing_frame_power's terms all 0). */
static int has_base_motion(const double *U) {
    for (int i = U_GRAVITY; i < U_ACCEL + 3; i++)
        if (U[i] != 0.0) return 1;
    return 0;
}

#if defined(__GNUC__)
#define GM_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GM_ALWAYS_INLINE inline
#endif

/* three_d is a constant at each of the call sites below (evaluate): the planar instance has
 * every 3-D term compiled out, so the planar model runs the code it ran before the 3-D one; 1 the
 * 3-D model, 2 the 3-D model with face-sliced meshes (an instance of its own, so the default 3-D
 * model runs the code it ran before the slices), 3 the 3-D model with the elastic ring (slices tested
 * at run time). */
static GM_ALWAYS_INLINE void evaluate_body(const gm_arrays_t *d, const double *q, const double *v,
                                           const double *tref, const double *U, double *a, double *rec,
                                           int want_rec, const double *ks, const int three_d, const int ring) {
    const int n = d->n, m = d->m;
    const double *P = d->P;
    const double *KT = d->KT, *ET = d->ET;
    double th_c = q[2], w_c = v[2];
    double cs = cos(th_c), sn = sin(th_c);
    double gx = cs * U[U_GRAVITY] + sn * U[U_GRAVITY + 1];
    double gy = -sn * U[U_GRAVITY] + cs * U[U_GRAVITY + 1];
    double wx = cs * U[U_OMEGA] + sn * U[U_OMEGA + 1];
    double wy = -sn * U[U_OMEGA] + cs * U[U_OMEGA + 1];
    double om_z = U[U_OMEGA + 2];
    double om_dot_z = U[U_OMEGA_DOT + 2];
    double a0x = cs * U[U_ACCEL] + sn * U[U_ACCEL + 1];
    double a0y = -sn * U[U_ACCEL] + cs * U[U_ACCEL + 1];
    double w_z = om_z + w_c;
    double w2 = wx * wx + wy * wy + w_z * w_z;

    double rbs = P[P_RBS], rbr = P[P_RBR], rbp = P[P_RBP], rc = P[P_RC];
    double sa_s = P[P_SA_S], ca_s = P[P_CA_S], sa_r = P[P_SA_R], ca_r = P[P_CA_R];
    double c_s = P[P_CM_S], c_r = P[P_CM_R];
    double b_s = P[P_B_S], b_r = P[P_B_R], ba_s = P[P_BA_S], ba_r = P[P_BA_R];
    double kpr = P[P_KPR], kpt = P[P_KPT], cpr = P[P_CPR], cpt = P[P_CPT], gap_p = P[P_GAP_P];
    int always = P[P_ALWAYS] > 0.0;
    int has_te = P[P_HAS_TE] > 0.0;
    const int cub = (int)P[P_CUBIC];     /* the tables read by the cubic (gm_table): one conversion, not one a lookup */
    int n_roll = (int)P[P_NROLL];
    double k_roll = P[P_KROLL], n_exp = P[P_NEXP], cage = P[P_CAGE];
    double c_step = 1.0, s_step = 0.0;
    if (n_roll > 0) {
        c_step = cos(TWO_PI / n_roll);
        s_step = sin(TWO_PI / n_roll);
    }
    const double *Cs = d->C[GM_SUN], *Cr = d->C[GM_RING], *Cc = d->C[GM_CARRIER];

    double phi_s = q[8] - th_c, phi_r = q[5] - th_c;
    double phv_s = v[8] - w_c, phv_r = v[5] - w_c;
    double xs_m = q[6], ys_m = q[7];
    if (Cs[C_RUN] != 0.0) {
        double ang = phi_s + Cs[C_RUN_PH];
        xs_m += Cs[C_RUN] * cos(ang);
        ys_m += Cs[C_RUN] * sin(ang);
    }
    double xr_m = q[3], yr_m = q[4];
    if (Cr[C_RUN] != 0.0) {
        double ang = phi_r + Cr[C_RUN_PH];
        xr_m += Cr[C_RUN] * cos(ang);
        yr_m += Cr[C_RUN] * sin(ang);
    }
    double tau_s = P[P_ZS] * phi_s * INV_TWO_PI;
    double tau_r = -P[P_ZR] * phi_r * INV_TWO_PI;
    double xc = q[0], yc = q[1], xcv = v[0], ycv = v[1];

    int loaded_b = P[P_LOADED_B] > 0.0;
    double fsx = 0.0, fsy = 0.0, frx = 0.0, fry = 0.0, fcx = 0.0, fcy = 0.0;
    double q_sun = 0.0, q_ring = 0.0, q_pl_sum = 0.0, m_pl = 0.0, pe = 0.0, pd = 0.0;
    double p_te = 0.0;   /* the profile error's power (has_te; the planets' loop) */
    double mp = P[P_MP], ip = P[P_IP];
    /* 3-D: the out-of-plane loads and the supports' remainder on every coordinate (f3), its outputs */
    const gm3_arrays_t *x3 = three_d ? d->x3 : NULL;
    double f3[6 * GM3_MAX_BODIES], *rec3 = rec + GM_R_PER_PLANET * n + GM_N_R_SCALARS;
    /* station forces, face-load factors and the energy and power of the 3-D terms: for rows and
     * the run summary only (a step reads none of them) */
    int out3 = x3 && (want_rec || x3->outputs_always);
    double tkm3[2] = {0.0, 0.0}, tcm3[2] = {0.0, 0.0};   /* x3_mesh_body's, once per evaluation */
    double ha3[2] = {0.0, 0.0};   /* the line spring's half face a = sqrt(3 tkm) [m] (x3_face_law) */
    /* The energy and power (rec's R_PE, R_PDISS) are read by rows and the run summary only: the 3-D
     * instance sums them only for those (the planar instance always, as before: a constant 1) */
    const int energy = !three_d || out3;
    const int wob3 = x3 && x3->g->n_wobble > 0, st3 = x3 && x3->g->n_station_gap > 0;   /* optional terms */
    const int sl3 = x3 && x3->g->roller_slices > 0;   /* sliced rolling-element planet bearings */
    /* misaligned bores (x3_bore): per central member the support's zero and its rate at x, y, the
     * station offsets and their rates */
    const int bore3 = x3 && x3->g->n_bore > 0;
    double bq3[3][4], bo3[3][8];
    double p3ext = 0.0;   /* external power of the 3-D terms (the record only: energy) */
    /* face-sliced meshes (x3_slices): a constant of the instance (three_d 2: sliced, 1: the line
     * springs, as before), tested at run time only in the 3-D elastic-ring instance (three_d 3) */
    const int sl = three_d == 2 || ((three_d == 3 || three_d == 4) && x3->slices);
    const int ln = x3 && !sl;   /* the line springs: partial face contact (x3_line_partial) */
    const int dh3 = x3 && x3->g->double_helical;
    /* the 3-D model on a flexible housing (three_d 4, evaluate_3d_housing): a seated member's in-plane
     * support zero is its seat's x, y (a rigid bore: both stations move with it), turned into the
     * carrier frame, hq: q0 x, y, their carrier-frame rate q0', the seat's housing-frame rate in
     * carrier axes; the reactions' in-plane parts into hF (housing axes: the seats' loads) */
    const gmh_arrays_t *xh = three_d == 4 ? d->xh : NULL;
    double hs[9], hsv[9], hq[3][6], hF[9];
    /* seats of six directions (docs/housing.md): the seats' z, tilts (hs3, rates hsv3; housing axes)
     * and their loads hF3; a tilted seat moves the bore's point at the member's mass centre z_G by
     * (tilt_y z_G, -tilt_x z_G), the in-plane support's zero there */
    const int six = xh && gmh_six(xh);
    double hs3[9], hsv3[9], hF3[9];
    if (xh) {
        gmh_seats(xh, q + xh->nqp, v + xh->nqp, hs, hsv);
        if (six) {
            gmh_seats3(xh, q + xh->nqp, v + xh->nqp, hs3, hsv3);
            for (int j = 0; j < 3; j++) {
                double z_g = x3->g->body[4 * j + 3];
                hs[3 * j] += z_g * hs3[3 * j + 2];
                hs[3 * j + 1] -= z_g * hs3[3 * j + 1];
                hsv[3 * j] += z_g * hsv3[3 * j + 2];
                hsv[3 * j + 1] -= z_g * hsv3[3 * j + 1];
            }
            for (int i = 0; i < 9; i++) hF3[i] = 0.0;
        }
        for (int j = 0; j < 3; j++) gmh_seat_in_carrier(hs + 3 * j, hsv + 3 * j, cs, sn, w_c, hq[j]);
        for (int i = 0; i < 9; i++) hF[i] = 0.0;
    }
    if (x3) {
        for (int mesh = 0; mesh < 2; mesh++) {
            tkm3[mesh] = x3->g->tilt_stiffness_Nm_per_rad[mesh] / x3->k_mean[mesh];
            tcm3[mesh] = P[mesh == 0 ? P_CM_S : P_CM_R] * tkm3[mesh];
            ha3[mesh] = sqrt(3.0 * tkm3[mesh]);
        }
        /* the planar and out-of-plane coordinates (an elastic ring's modes follow them: gm_model.c) */
        memset(f3, 0, sizeof(double) * (x3->nqp + x3->n3));
        x3_supports(x3, q, v, f3, &pe, &pd, out3);
        x3_axial(d, q, v, f3, rec3, &pe, &pd);
        if (x3->g->n_preload)   /* tilted pins: the supports' constant load, energy -f0 . q (+ a constant) */
            for (int i = 0; i < x3->nqp + x3->n3; i++) {
                f3[i] += x3->g->preload[i];
                pe -= x3->g->preload[i] * q[i];
            }
        if (bore3) x3_bore(x3, cs, sn, w_c, q, v, f3, bq3, bo3, &pe, &pd, &p3ext, energy);
        if (six)   /* the seated members' axial and tilting supports against their seats (gm_housing.h) */
            for (int j = 0; j < 3; j++)
                if (xh->seated[j] & GMH_SEATED_3D) {
                    const int at[3] = {x3->nqp + 3 * j, x3->nqp + 3 * j + 1, x3->nqp + 3 * j + 2};
                    gmh_support_at_seat(gmh_support3(xh) + GMH_SUPPORT3_MEMBER * j, at, hs3 + 3 * j, hsv3 + 3 * j, cs,
                                        sn, w_c, q, v, f3, hF3 + 3 * j, &pe, &pd, energy);
                }
        /* the turning frame's work (the record only): the central members' in-plane kinetic energy is
         * the housing frame's, m |v + w_c z x q|^2 / 2, their tilts' the carrier frame's (the rotor
         * equations' Jacobi integral), so the supports' remainder and the bore's load f3 (x, y) deliver
         * f3 . (w_c z x q) more to the record than to the carrier frame's potential: a moment w_c (q x f3)
         * about the axis, which the carrier's equation does not take.  External power, like the
         * turning bore zero's own work (x3_bore) */
        if (energy)
            for (int j = 0; j < 3; j++) p3ext += w_c * (f3[3 * j + 1] * q[3 * j] - f3[3 * j] * q[3 * j + 1]);
    }
    /* elastic ring (gm_ring.h): the modal forces gather in a[nqp ..]; the mesh rows at each planet's
     * material angle (wj, uj: per mode), the bolts' forces on the ring's rigid motion.  In 3-D the
     * modes follow the out-of-plane coordinates and their outputs the 3-D ones; the ring's share
     * enters the flank's in-plane (transverse) compression, whose force F is the normal force's
     * transverse component (three_d.py's rows are in transverse units): the modes take F as the
     * planar model does, the helix's axial component loads only the rigid ring's out-of-plane motion */
    const gmr_arrays_t *xr = ring ? d->xr : NULL;
    double wj[GMR_MAX_MODES], uj[GMR_MAX_MODES], *fe = NULL, ring_fx = 0.0, ring_fy = 0.0, ring_tq = 0.0;
    double ring_fz_damp = 0.0;   /* 3-D bolts: their axial dampers' rigid share on the ring (gmo_bolt_dampers) */
    /* 3-D: the ring's out-of-plane modes (gm_ring_oop.h; refused with face slices: gm_model.c) */
    const int oop = xr && x3 && gmo_on(xr);
    double orow[4 * GMR_MAX_MODES];
    double *recr = rec + gmr_rec_at(d);
    if (xr) {
        fe = a + xr->nqp;
        memset(fe, 0, sizeof(double) * xr->ne);
        if (xr->ns) gmr_supports(xr, q, v, cs, sn, w_c, tref[GM_RING], fe, &ring_fx, &ring_fy, &ring_tq, &pe, &pd);
        if (oop && xr->ns)   /* the bolts' axial and tilting springs on the out-of-plane modes */
            gmo_bolts(xr, q + x3->nqp + 3 * GM_RING, q + xr->nqp + xr->nip, cs, sn, w_c, fe + xr->nip,
                      f3 + x3->nqp + 3 * GM_RING, &pe, &p3ext);
        if (x3 && xr->ns && gmo_damped(xr))   /* ... and their dampers, whole (in-plane modes only too) */
            gmo_bolt_dampers(xr, q + x3->nqp + 3 * GM_RING, v + x3->nqp + 3 * GM_RING, v + xr->nqp + xr->nip, cs, sn,
                             w_c, fe + xr->nip, f3 + x3->nqp + 3 * GM_RING, &pd, &p3ext, &ring_fz_damp);
        /* a ring seat of six directions (three_d 4 only): the bolts' axial and tilting springs' cross
         * terms with the modes and their dampers against the seat's z and tilts (gm_housing.h
         * gmh_ring_bolts_seat3; the rigid part is gmh_support_at_seat's above) */
        if (three_d == 4 && six && xr->ns && (xh->seated[GM_RING] & GMH_SEATED_3D))
            gmh_ring_bolts_seat3(xr, q + x3->nqp + 3 * GM_RING, v + x3->nqp + 3 * GM_RING, q + xr->nqp + xr->nip,
                                 v + xr->nqp + xr->nip, xr->sup_ow ? xr->ne - xr->nip : 0, hs3 + 3 * GM_RING,
                                 hsv3 + 3 * GM_RING, cs, sn, w_c, fe + xr->nip, f3 + x3->nqp + 3 * GM_RING,
                                 hF3 + 3 * GM_RING, &pe, &pd, &p3ext);
    }

    /* Planets, part 1: internal forces; a[] holds them until the carrier acceleration is known
     * (zeta -> f_r, eta -> f_t, phi -> Q). */
    for (int k = 0; k < n; k++) {
        const double *L = d->PL + (size_t)k * GM_NL;
        int i0 = GM_N_CENTRAL_DOF + 3 * k;
        double zeta = q[i0], eta = q[i0 + 1], phi = q[i0 + 2];
        double zv = v[i0], ev = v[i0 + 1], phv = v[i0 + 2];
        double cp = L[L_COS], sp = L[L_SIN];
        double rz = zeta, re = eta;
        if (L[L_RUN] != 0.0) {
            double angp = phi + L[L_RUN_PH];
            rz += L[L_RUN] * cos(angp);
            re += L[L_RUN] * sin(angp);
        }
        double rot_s = rbs * phi_s + rbp * phi;
        double rot_r = rbr * phi_r - rbp * phi;
        double rotv_s = rbs * phv_s + rbp * phv;
        double rotv_r = rbr * phv_r - rbp * phv;
        double ts = tau_s - L[L_GS];
        double tr = tau_r - L[L_GR];
        double te_s = 0.0, te_r = 0.0;
        if (has_te) {
            te_s = gm_table(ET + E_SUN * m, m, ts, ((cub >> (GM_CUBIC_E(E_SUN))) & 1));
            te_r = gm_table(ET + E_RING * m, m, tr, ((cub >> (GM_CUBIC_E(E_RING))) & 1));
        }
        double esx = L[L_ES_X], esy = L[L_ES_Y], erx = L[L_ER_X], ery = L[L_ER_Y];
        double del_s = esx * xs_m + esy * ys_m - rz * sa_s - re * ca_s + rot_s - te_s;
        double del_r = erx * xr_m + ery * yr_m + rz * sa_r - re * ca_r + rot_r - te_r;
        double vel_s = esx * v[6] + esy * v[7] - zv * sa_s - ev * ca_s + rotv_s;
        double vel_r = erx * v[3] + ery * v[4] + zv * sa_r - ev * ca_r + rotv_r;
        double f_sd = 0.0, f_rd = 0.0, f_sb = 0.0, f_rb = 0.0;
        double kk3[4] = {0.0, 0.0, 0.0, 0.0};   /* 3-D: the flanks' contact stiffness (0: open) */
        double fk4[4] = {0.0, 0.0, 0.0, 0.0};   /* the flanks' spring forces (the profile error's power) */
        x3_slice_t S3[4];   /* face slices: each flank's tilt and loads (sun A, sun B, ring A, ring B) */
        if (sl) memset(S3, 0, sizeof(S3));
        x3_line_t T3[4];    /* line springs: each flank's face (x3_line_tilt) */
        double th_el[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};   /* the elastic ring's part of the tilts */
        gmr_sums rs;   /* elastic ring: its deflection at this planet's mesh point */
        double ring_d = 0.0, ring_dv = 0.0, ring_b = 0.0, ring_bv = 0.0;
        if (xr) {
            gmr_at(xr, L[L_PSI] - phi_r, q + xr->nqp, v + xr->nqp, wj, uj, &rs);
            double trans = -phv_r * (rs.dut * ca_r), transw = -phv_r * (rs.dw * sa_r);
            ring_d = rs.ut * ca_r - rs.w * sa_r;
            ring_b = rs.ut * ca_r + rs.w * sa_r;
            ring_dv = rs.utv * ca_r - rs.wv * sa_r + trans - transw;
            ring_bv = rs.utv * ca_r + rs.wv * sa_r + trans + transw;
            del_r += ring_d;
            vel_r += ring_dv;
        }
        gmo_sums os;   /* 3-D: the out-of-plane modes at this planet's mesh point (their rows in orow) */
        if (oop) {
            gmo_at(xr, L[L_PSI] - phi_r, -phv_r, q + xr->nqp + xr->nip, v + xr->nqp + xr->nip, orow, &os);
            del_r += os.c[0];
            vel_r += os.cv[0];
            ring_b -= os.c[1];   /* the back flank's compression is -(del_rb + b) */
            ring_bv -= os.cv[1];
            th_el[2] = os.t[0];   /* the ring's twist and slope tilt the ring flanks' faces */
            th_el[3] = os.t[1];
            th_el[6] = os.tv[0];
            th_el[7] = os.tv[1];
        }
        if (x3) {
            del_s += x3_flank(d, q, k, 0, 0);
            vel_s += x3_flank(d, v, k, 0, 0);
            del_r += x3_flank(d, q, k, 1, 0);
            vel_r += x3_flank(d, v, k, 1, 0);
            if (wob3) {
                del_s += x3_flank_runout(d, q, k, 0, 0);
                del_r += x3_flank_runout(d, q, k, 1, 0);
            }
        }
        if (ln) x3_line_tilt(d, q, k, 0, 0, oop ? th_el : NULL, ha3[0], &T3[0]);   /* line: while its face touches */
        if (ba_s >= 0.0) {
            double da = del_s - ba_s;
            if (sl) x3_slice_tilt(d, q, v, k, 0, 0, &S3[0]);   /* sliced: in contact while any slice is */
            if (sl || ln ? da + (sl ? S3[0].reach : T3[0].reach) > 0.0 || always : da > 0.0 || always) {
                double kk = ks && !loaded_b && !isnan(ks[k]) ? ks[k] : gm_table(KT + K_SUN * m, m, ts, ((cub >> (K_SUN)) & 1));
                if (ln) x3_line_rates(d, v, k, 0, 0, oop ? th_el : NULL, &T3[0]);
                if (sl) f_sd = x3_slices(x3, 0, da, vel_s, kk, c_s, always, &S3[0], &pe, &pd, energy);
                else if (ln && !always && !x3_line_full(dh3, da, vel_s, kk, c_s, ha3[0], &T3[0]))
                    f_sd = x3_line_partial(dh3, da, vel_s, kk, c_s, ha3[0], &T3[0], &pe, &pd, energy);
                else f_sd = flank(da, vel_s, kk, c_s, always, &pe, &pd, energy);
                kk3[0] = kk;
                fk4[0] = sl ? S3[0].spring : ln && T3[0].partial ? T3[0].spring : kk * da;
            }
        }
        if (ln) x3_line_tilt(d, q, k, 1, 0, oop ? th_el : NULL, ha3[1], &T3[2]);
        if (ba_r >= 0.0) {
            double da = del_r - ba_r;
            if (sl) x3_slice_tilt(d, q, v, k, 1, 0, &S3[2]);
            if (sl || ln ? da + (sl ? S3[2].reach : T3[2].reach) > 0.0 || always : da > 0.0 || always) {
                double kk = ks && !loaded_b && !isnan(ks[n + k]) ? ks[n + k] : gm_table(KT + K_RING * m, m, tr, ((cub >> (K_RING)) & 1));
                if (ln) x3_line_rates(d, v, k, 1, 0, oop ? th_el : NULL, &T3[2]);
                if (sl) f_rd = x3_slices(x3, 1, da, vel_r, kk, c_r, always, &S3[2], &pe, &pd, energy);
                else if (ln && !always && !x3_line_full(dh3, da, vel_r, kk, c_r, ha3[1], &T3[2]))
                    f_rd = x3_line_partial(dh3, da, vel_r, kk, c_r, ha3[1], &T3[2], &pe, &pd, energy);
                else f_rd = flank(da, vel_r, kk, c_r, always, &pe, &pd, energy);
                kk3[2] = kk;
                fk4[2] = sl ? S3[2].spring : ln && T3[2].partial ? T3[2].spring : kk * da;
            }
        }
        double esbx = L[L_ESB_X], esby = L[L_ESB_Y];
        double del_sb = esbx * xs_m + esby * ys_m + rz * sa_s - re * ca_s + rot_s - te_s;
        if (x3) del_sb -= x3_flank(d, q, k, 0, 1) + (wob3 ? x3_flank_runout(d, q, k, 0, 1) : 0.0);   /* the back flank's compression is -(del_sb + b) */
        if (ln) x3_line_tilt(d, q, k, 0, 1, oop ? th_el : NULL, ha3[0], &T3[1]);
        if (b_s >= 0.0) {
            double pen = -(del_sb + b_s);
            if (sl) x3_slice_tilt(d, q, v, k, 0, 1, &S3[1]);
            if (sl || ln ? pen + (sl ? S3[1].reach : T3[1].reach) > 0.0 || always : pen > 0.0 || always) {
                double vel_sb = esbx * v[6] + esby * v[7] + zv * sa_s - ev * ca_s + rotv_s;
                if (x3) vel_sb -= x3_flank(d, v, k, 0, 1);
                double kb = P[P_KB_S] * (ks && loaded_b && !isnan(ks[k]) ? ks[k] : gm_table(KT + K_SUN_BACK * m, m, tau_s - L[L_GSB], ((cub >> (K_SUN_BACK)) & 1)));
                if (ln) x3_line_rates(d, v, k, 0, 1, oop ? th_el : NULL, &T3[1]);
                if (sl) f_sb = x3_slices(x3, 0, pen, -vel_sb, kb, c_s, always, &S3[1], &pe, &pd, energy);
                else if (ln && !always && !x3_line_full(dh3, pen, -vel_sb, kb, c_s, ha3[0], &T3[1]))
                    f_sb = x3_line_partial(dh3, pen, -vel_sb, kb, c_s, ha3[0], &T3[1], &pe, &pd, energy);
                else f_sb = flank(pen, -vel_sb, kb, c_s, always, &pe, &pd, energy);
                kk3[1] = kb;
                fk4[1] = sl ? S3[1].spring : ln && T3[1].partial ? T3[1].spring : kb * pen;
            }
        }
        double erbx = L[L_ERB_X], erby = L[L_ERB_Y];
        double del_rb = erbx * xr_m + erby * yr_m - rz * sa_r - re * ca_r + rot_r - te_r;
        if (x3) del_rb -= x3_flank(d, q, k, 1, 1) + (wob3 ? x3_flank_runout(d, q, k, 1, 1) : 0.0);
        if (xr) del_rb += ring_b;
        if (ln) x3_line_tilt(d, q, k, 1, 1, oop ? th_el : NULL, ha3[1], &T3[3]);
        if (b_r >= 0.0) {
            double pen = -(del_rb + b_r);
            if (sl) x3_slice_tilt(d, q, v, k, 1, 1, &S3[3]);
            if (sl || ln ? pen + (sl ? S3[3].reach : T3[3].reach) > 0.0 || always : pen > 0.0 || always) {
                double vel_rb = erbx * v[3] + erby * v[4] - zv * sa_r - ev * ca_r + rotv_r;
                if (x3) vel_rb -= x3_flank(d, v, k, 1, 1);
                if (xr) vel_rb += ring_bv;
                double kb = P[P_KB_R] * (ks && loaded_b && !isnan(ks[n + k]) ? ks[n + k] : gm_table(KT + K_RING_BACK * m, m, tau_r - L[L_GRB], ((cub >> (K_RING_BACK)) & 1)));
                if (ln) x3_line_rates(d, v, k, 1, 1, oop ? th_el : NULL, &T3[3]);
                if (sl) f_rb = x3_slices(x3, 1, pen, -vel_rb, kb, c_r, always, &S3[3], &pe, &pd, energy);
                else if (ln && !always && !x3_line_full(dh3, pen, -vel_rb, kb, c_r, ha3[1], &T3[3]))
                    f_rb = x3_line_partial(dh3, pen, -vel_rb, kb, c_r, ha3[1], &T3[3], &pe, &pd, energy);
                else f_rb = flank(pen, -vel_rb, kb, c_r, always, &pe, &pd, energy);
                kk3[3] = kb;
                fk4[3] = sl ? S3[3].spring : ln && T3[3].partial ? T3[3].spring : kb * pen;
            }
        }
        if (has_te && energy) {
            /* The profile error's power (a record entry: summed only where the energy is, as pe, pd).  A flank's potential 1/2 k c^2 (per slice when sliced) depends on
             * the mesh clock tau through e(tau) as well as through k(tau): the law takes both as prescribed
             * (no reaction on the spins), so the error's rate does work from outside the equations,
             * dV/de e' = -F_k e' on the drive flank (c = delta - e - b) and +F_k e' on the back flank
             * (c = -(delta_b + b), delta_b holding -e), F_k the flank's spring force: into the external
             * power (the stiffness's own share is the parametric work, counted apart: gm_summary.c).
             * e' = de/dtau tau', tau' = Z_s (w_s - w_c) / 2 pi (sun mesh), -Z_r (w_r - w_c) / 2 pi (ring). */
            double ev_s = gm_table_slope(ET + E_SUN * m, m, ts, ((cub >> (GM_CUBIC_E(E_SUN))) & 1)) * P[P_ZS] * phv_s * INV_TWO_PI;
            double ev_r = -gm_table_slope(ET + E_RING * m, m, tr, ((cub >> (GM_CUBIC_E(E_RING))) & 1)) * P[P_ZR] * phv_r * INV_TWO_PI;
            p_te += (fk4[1] - fk4[0]) * ev_s + (fk4[3] - fk4[2]) * ev_r;
        }
        if (x3) {
            double F[4] = {f_sd, f_sb, f_rd, f_rb};
            if (sl) {
                x3_mesh_sliced(d, k, F, S3, f3, rec3, out3);
            } else {
                double comp[4] = {del_s - ba_s, -(del_sb + b_s), del_r - ba_r, -(del_rb + b_r)};
                if (oop) {   /* the ring's twist and slope tilt the ring flanks' faces (th_el); their moments load it */
                    double mo_el[4] = {0.0, 0.0, 0.0, 0.0};
                    x3_mesh(d, k, F, kk3, comp, T3, tkm3, tcm3, f3, rec3, &pe, &pd, out3, mo_el);
                    q_ring += gmo_load(xr, orow, &os, F + 2, mo_el + 2, fe + xr->nip);
                    recr[2 * n + k] = os.w;
                    recr[3 * n + k] = os.phi;
                } else {
                    x3_mesh(d, k, F, kk3, comp, T3, tkm3, tcm3, f3, rec3, &pe, &pd, out3, NULL);
                }
            }
        }
        fsx += -f_sd * esx + f_sb * esbx;
        fsy += -f_sd * esy + f_sb * esby;
        frx += -f_rd * erx + f_rb * erbx;
        fry += -f_rd * ery + f_rb * erby;
        q_sun += rbs * (f_sb - f_sd);
        q_ring += rbr * (f_rb - f_rd);
        if (xr) {
            /* the flank forces load the ring's modes (-F row, the back flank +F row) and, through
             * the rows' dependence on the material angle theta_k = psi_k - (theta_r - theta_c), the
             * ring's rotation (-G) and the carrier's (+G, through m_int below) */
            double cd_ = -(f_rd - f_rb) * ca_r, cw_ = (f_rd + f_rb) * sa_r;
            for (int j = 0; j < xr->nip; j++) fe[j] += cd_ * uj[j] + cw_ * wj[j];
            double G = -f_rd * (rs.dut * ca_r - rs.dw * sa_r) + f_rb * (rs.dut * ca_r + rs.dw * sa_r);
            q_ring -= G;
            recr[k] = rs.w;
            recr[n + k] = rs.ut;
        }
        double fz = sa_s * (f_sd + f_sb) - sa_r * (f_rd + f_rb);
        double fe = ca_s * (f_sd - f_sb) + ca_r * (f_rd - f_rb);
        double qp = rbp * (f_sb - f_sd) + rbp * (f_rd - f_rb);

        /* planet bearing (on the carrier pin) */
        double rel_r = zeta - (xc * cp + yc * sp) - L[L_PIN_R];
        double rel_t = eta - (-xc * sp + yc * cp) - L[L_PIN_T];
        double relv_r = zv - (xcv * cp + ycv * sp);
        double relv_t = ev - (-xcv * sp + ycv * cp);
        double fb_r = 0.0, fb_t = 0.0;
        if (sl3) {   /* 3-D: sliced rollers (the start's linear model has n_roll 0) */
            x3_roller_bearing(d, q, v, k, phi, rel_r, rel_t, relv_r, relv_t, f3, rec3, &pe, &pd, &fb_r, &fb_t, energy,
                              out3);
        } else if (n_roll > 0) {
            /* rolling elements at the cage angle + 2 pi i / Z from the radial axis */
            double ang0 = cage * phi;
            double ca = cos(ang0), sa = sin(ang0);
            int hit = 0;
            for (int e = 0; e < n_roll; e++) {
                double comp = rel_r * ca + rel_t * sa - gap_p;
                if (comp > 0.0) {
                    double fk = k_roll * pow(comp, n_exp);
                    fb_r -= fk * ca;
                    fb_t -= fk * sa;
                    if (energy) pe += k_roll * pow(comp, n_exp + 1.0) / (n_exp + 1.0);
                    hit = 1;
                }
                double c_new = ca * c_step - sa * s_step;
                sa = sa * c_step + ca * s_step;
                ca = c_new;
            }
            if (hit) {
                fb_r -= cpr * relv_r;
                fb_t -= cpt * relv_t;
                if (energy) pd += cpr * relv_r * relv_r + cpt * relv_t * relv_t;
            }
        } else if (st3 && x3_at_stations(x3, 3 + k)) {
            x3_station_bearing(d, q, v, 3 + k, rel_r, rel_t, relv_r, relv_t, f3, rec3, &pe, &pd, &fb_r, &fb_t, NULL, NULL,
                               NULL);
        } else {
            double pen_r, pen_t;
            if (dead_zone(rel_r, rel_t, gap_p, &pen_r, &pen_t)) {
                fb_r = -(kpr * pen_r + cpr * relv_r);
                fb_t = -(kpt * pen_t + cpt * relv_t);
                if (energy) {
                    pe += 0.5 * (kpr * pen_r * pen_r + kpt * pen_t * pen_t);
                    pd += cpr * relv_r * relv_r + cpt * relv_t * relv_t;
                }
            }
        }
        fz += fb_r;
        fe += fb_t;
        if (x3) {
            if (out3 && !(st3 && x3_at_stations(x3, 3 + k)) && !sl3) x3_station(d, q, v, 3 + k, fb_r, fb_t, rec3, NULL);
            fz += f3[i0];       /* the pin's remainder (station coupling of the tilts); its reaction */
            fe += f3[i0 + 1];   /* on the carrier is in f3's carrier rows, its torque in m_int */
        }
        fcx -= fb_r * cp - fb_t * sp;
        fcy -= fb_r * sp + fb_t * cp;

        q_pl_sum += qp;
        m_pl += (rc + zeta) * fe - eta * fz;
        a[i0] = fz;
        a[i0 + 1] = fe;
        a[i0 + 2] = qp;
        rec[k] = f_sd;
        rec[n + k] = f_sb;
        rec[2 * n + k] = f_rd;
        rec[3 * n + k] = f_rb;
        rec[4 * n + k] = del_s;
        rec[5 * n + k] = del_sb;
        rec[6 * n + k] = del_r;
        rec[7 * n + k] = del_rb;
        rec[8 * n + k] = -fb_r;   /* always: the interval envelopes read them (track_envelopes) */
        rec[9 * n + k] = -fb_t;
    }

    double m_int = -(q_sun + q_ring + q_pl_sum + (q[6] * fsy - q[7] * fsx) + (q[3] * fry - q[4] * frx)
                     + (xc * fcy - yc * fcx) + m_pl);

    /* Seed 000's topology: the carrier bearing between carrier and ring, not to the housing; the carrier
     * then has no housing bearing.  It loads the two members but not the carrier's equation (so after
     * m_int): its law is in housing axes (stiffness and clearance there, the damper on the housing-frame
     * relative rate), so its potential depends on theta_c and its Rayleigh function on theta_c', and in the
     * Lagrange equation of theta_c those two terms cancel the moment (q_c - q_r) x F that the translations'
     * equations bring in -- as for a housing bearing (docs/dynamics.md "The carrier equation").  The
     * damper's share of that moment was unrecorded work (docs/three-d-dynamics.md, the numpy twin). */
    int cb_ring = P[P_CB_RING] > 0.0;
    if (cb_ring) {
        double fbx, fby;
        radial_bearing(Cc, cs, sn, w_c, xc - q[3], yc - q[4], xcv - v[3], ycv - v[4], &pe, &pd, &fbx, &fby, energy);
        if (out3) x3_station(d, q, v, GM_CARRIER, fbx, fby, rec3, NULL);   /* no bore misalignment here (refused) */
        fcx += fbx;
        fcy += fby;
        frx -= fbx;
        fry -= fby;
    }

    /* Central members: housing bearings, shafts, gravity, unbalance. */
    double p_ext = 0.0, sh[3] = {0.0, 0.0, 0.0}, fx_tot[3], fy_tot[3];
    for (int j = 0; j < 3; j++) {
        const double *Cj = d->C[j];
        double fbx = 0.0, fby = 0.0;
        /* 3-D, a misaligned bore: the bearing deflects by q - q0 (x3_bore), at the rate v - q0' in the carrier
         * frame, i.e. the housing-frame rate of q (the bore does not move in the housing) */
        const double *bqj = bore3 ? bq3[j] : NULL, *boj = bore3 ? bo3[j] : NULL;
        const int seat_j = xh && xh->seated[j];
        double bz[4], hvx = 0.0, hvy = 0.0;   /* a seated member's zero: the bore's (if any) plus its seat's */
        if (seat_j) {
            for (int i = 0; i < 4; i++) bz[i] = (bqj ? bqj[i] : 0.0) + hq[j][i];
            bqj = bz;
            hvx = hq[j][4];
            hvy = hq[j][5];
        }
        double dxj = bqj ? q[3 * j] - bqj[0] : q[3 * j], dyj = bqj ? q[3 * j + 1] - bqj[1] : q[3 * j + 1];
        if (st3 && x3_at_stations(x3, j)) {   /* 3-D: at the stations (rates in the housing frame, as the planar) */
            /* the work their loads do from outside the record (x3_station_bearing's slip); not for a member
             * seated on a flexible housing, whose seat moves the zero too (not derived yet) */
            double slip[2] = {-w_c * q[3 * j + 1] + (bqj ? bqj[2] : 0.0), w_c * q[3 * j] + (bqj ? bqj[3] : 0.0)};
            x3_station_bearing(d, q, v, j, dxj, dyj, v[3 * j] - w_c * q[3 * j + 1] - hvx,
                               v[3 * j + 1] + w_c * q[3 * j] - hvy, f3, rec3, &pe, &pd, &fbx, &fby, boj,
                               seat_j ? NULL : slip, &p3ext);
        }
        else if (bqj && !(cb_ring && j == GM_CARRIER))
            radial_bearing(Cj, cs, sn, w_c, dxj, dyj, v[3 * j] - bqj[2], v[3 * j + 1] - bqj[3], &pe, &pd, &fbx, &fby,
                           energy);
        else if (!(cb_ring && j == GM_CARRIER))
            radial_bearing(Cj, cs, sn, w_c, q[3 * j], q[3 * j + 1], v[3 * j], v[3 * j + 1], &pe, &pd, &fbx, &fby, energy);
        if (seat_j) {   /* the seat takes the bearing's reaction, housing axes */
            /* -(R f), written with the signs inside: as -(cs fbx - sn fby), -(sn fbx + cs fby) GCC 12 at
             * -O3 -march=native makes the pair a complex multiply-add (vfmaddsub) despite fl_fpmode.h's
             * fp-contract=off (tests/fmu/test_any_host.py); these are the same numbers exactly */
            hF[3 * j] = sn * fby - cs * fbx;
            hF[3 * j + 1] = -(sn * fbx) - cs * fby;
        }
        double ux = 0.0, uy = 0.0;
        if (Cj[C_UNB] != 0.0) {
            double w_abs = v[3 * j + 2] + om_z;
            double angu = q[3 * j + 2] - th_c + Cj[C_UNB_PH];
            double unb = Cj[C_M] * Cj[C_UNB] * w_abs * w_abs;
            ux = unb * cos(angu);
            uy = unb * sin(angu);
        }
        double fix = j == GM_SUN ? fsx : (j == GM_RING ? frx : fcx);
        double fiy = j == GM_SUN ? fsy : (j == GM_RING ? fry : fcy);
        fx_tot[j] = fix + fbx + Cj[C_M] * gx + ux;
        fy_tot[j] = fiy + fby + Cj[C_M] * gy + uy;
        if (x3) {
            if (out3 && !(cb_ring && j == GM_CARRIER) && !(st3 && x3_at_stations(x3, j)))
                x3_station(d, q, v, j, fbx, fby, rec3, boj);
            fx_tot[j] += f3[3 * j];
            fy_tot[j] += f3[3 * j + 1];
        }
        if (xr && j == GM_RING) {   /* the bolts' terms that involve the ring's modes */
            fx_tot[j] += ring_fx;
            fy_tot[j] += ring_fy;
            /* the bolts' axial dampers' rigid share in the ring's recorded axial support force (the
             * record is the bolts' rigid equivalent's, x3_station) */
            if (x3 && out3 && xr->ns && gmo_damped(xr)) rec3[GM3_R_PER_PLANET * n + 2 * (n + 3) + GM_RING] += ring_fz_damp;
        }
        /* a ring seat of six directions: the record reads the ring's supports against the seat, not
         * ground (the rigid(-equivalent) block's share and the bolts' dampers', as the dynamics) */
        if (j == GM_RING && x3 && out3 && six && (xh->seated[GM_RING] & GMH_SEATED_3D) && !x3_axial_play(x3->g, GM_RING))
            rec3[GM3_R_PER_PLANET * n + 2 * (n + 3) + GM_RING] +=
                gmh_seat_axial_record(gmh_support3(xh) + GMH_SUPPORT3_MEMBER * GM_RING, hs3 + 3 * GM_RING,
                                      hsv3 + 3 * GM_RING, cs, sn, w_c) +
                (xr && xr->ns && gmo_damped(xr) ? gmh_ring_bolts_seat3_axial_record(xr, hsv3 + 3 * GM_RING) : 0.0);
        double s = 0.0;
        if (d->MODE[j] == MODE_COUPLED) {
            double twist = tref[j] - q[3 * j + 2];
            double slip = U[U_SPEED + j] - v[3 * j + 2];
            s = Cj[C_KT] * twist + Cj[C_CT] * slip;
            pe += 0.5 * Cj[C_KT] * twist * twist;
            pd += Cj[C_CT] * slip * slip;
            p_ext += s * U[U_SPEED + j];
        } else if (d->MODE[j] == MODE_TORQUE) {
            s = U[U_TORQUE + j];
            p_ext += s * v[3 * j + 2];
        }
        sh[j] = s;
    }

    double acc_c = (sh[GM_CARRIER] + m_int) / Cc[C_I] - om_dot_z;
    a[2] = acc_c;
    a[5] = (q_ring + sh[GM_RING]) / Cr[C_I] - om_dot_z;
    if (xr) a[5] += ring_tq / Cr[C_I];
    a[8] = (q_sun + sh[GM_SUN]) / Cs[C_I] - om_dot_z;
    double dw_z = om_dot_z + acc_c;

    for (int j = 0; j < 3; j++) {
        double px = q[3 * j], py = q[3 * j + 1], pvx = v[3 * j], pvy = v[3 * j + 1];
        double dot = wx * px + wy * py;
        double mj = d->C[j][C_M];
        a[3 * j] = fx_tot[j] / mj - (a0x - dw_z * py + wx * dot - w2 * px - 2.0 * w_z * pvy);
        a[3 * j + 1] = fy_tot[j] / mj - (a0y + dw_z * px + wy * dot - w2 * py + 2.0 * w_z * pvx);
    }

    double ke = 0.0;
    for (int k = 0; k < n; k++) {
        const double *L = d->PL + (size_t)k * GM_NL;
        int i0 = GM_N_CENTRAL_DOF + 3 * k;
        double cp = L[L_COS], sp = L[L_SIN];
        double g_r = gx * cp + gy * sp;
        double g_t = -gx * sp + gy * cp;
        double a0_r = a0x * cp + a0y * sp;
        double a0_t = -a0x * sp + a0y * cp;
        double wl_r = wx * cp + wy * sp;
        double wl_t = -wx * sp + wy * cp;
        double pr = rc + q[i0], pt = q[i0 + 1];
        double zv = v[i0], ev = v[i0 + 1], phv = v[i0 + 2];
        double dot = wl_r * pr + wl_t * pt;
        double fr = a[i0] + mp * g_r;
        double ft = a[i0 + 1] + mp * g_t;
        if (L[L_UNB] != 0.0) {
            double w_abs = w_c + om_z + phv;
            double angu = q[i0 + 2] + L[L_UNB_PH];
            double unb = mp * L[L_UNB] * w_abs * w_abs;
            fr += unb * cos(angu);
            ft += unb * sin(angu);
        }
        a[i0] = fr / mp - (a0_r - dw_z * pt + wl_r * dot - w2 * pr - 2.0 * w_z * ev);
        a[i0 + 1] = ft / mp - (a0_t + dw_z * pr + wl_t * dot - w2 * pt + 2.0 * w_z * zv);
        a[i0 + 2] = a[i0 + 2] / ip - acc_c - om_dot_z;
        if (want_rec) {
            ke += 0.5 * ip * (w_c + phv) * (w_c + phv);
            double ur = zv - w_c * pt, ut = ev + w_c * pr;
            ke += 0.5 * mp * (ur * ur + ut * ut);
        }
    }
    if (x3) x3_accelerations(d, q, v, U, a, f3, w_c, wx, wy, w_z, dw_z, cs, sn, &ke, &pe, &p3ext, want_rec, out3);
    if (xr) {
        /* the ring's modes: unit modal mass, modal stiffness omega^2, modal damping 2 zeta omega, in
         * the ring's material frame; a turning ring's Coriolis, centripetal and hoop-stress terms
         * at its absolute speed (gm_ring.h gmr_spin; none for a held ring) */
        const double *qe = q + xr->nqp, *ve = v + xr->nqp;
        double e = 0.0, p = 0.0, k2 = 0.0;
        for (int j = 0; j < xr->ne; j++) {
            fe[j] -= xr->w2[j] * qe[j] + xr->cd[j] * ve[j];
            e += xr->w2[j] * qe[j] * qe[j];
            p += xr->cd[j] * ve[j] * ve[j];
            k2 += ve[j] * ve[j];
        }
        if (gmr_turning(d, U)) gmr_spin(xr, qe, ve, v[5] + om_z, fe);
        pe += 0.5 * e;
        pd += p;
        if (want_rec) ke += 0.5 * k2;
    }
    if (xh) {
        /* the housing's modes under the seats' loads: the bearings' in-plane reactions (hF) and a
         * seated torsional support's reaction torque (its reference turned by the seat's theta in
         * evaluate_3d_housing, so the shaft power counted the seat's rate: taken off here) */
        double ke_h = 0.0;
        for (int j = 0; j < 3; j++)
            if (xh->torsion[j]) {
                hF[3 * j + 2] = -sh[j];
                p_ext -= sh[j] * hsv[3 * j + 2];
            }
        if (six)   /* the in-plane reactions at the mass centre's plane: their moments on the seat's tilts */
            for (int j = 0; j < 3; j++) {
                double z_g = x3->g->body[4 * j + 3];
                hF3[3 * j + 2] += z_g * hF[3 * j];
                hF3[3 * j + 1] -= z_g * hF[3 * j + 1];
            }
        gmh_modes(xh, q + xh->nqp, v + xh->nqp, hF, six ? hF3 : NULL, a + xh->nqp, &pe, &pd, &ke_h);
        if (want_rec) ke += ke_h;
    }
    /* the shaft torques and powers always (the run summary integrates them at every sample);
     * the kinetic energy, a loop of its own, only for a recorded row */
    int b = GM_R_PER_PLANET * n;
    rec[b + R_SHAFT_C] = sh[0];
    rec[b + R_SHAFT_R] = sh[1];
    rec[b + R_SHAFT_S] = sh[2];
    rec[b + R_PE] = pe;
    if (x3) p_ext += p3ext;   /* the 3-D terms' works with no potential (x3_accelerations, x3_bore) */
    if (has_te) p_ext += p_te;   /* the profile error's (the planets' loop) */
    if (energy && has_base_motion(U)) {
        /* a moving housing's loads on the translations (housing_frame_power) and on the spins: each
         * spin's equation carries -I W_z' (its speed relative to the housing), power -I W_z' times it */
        double odx = cs * U[U_OMEGA_DOT] + sn * U[U_OMEGA_DOT + 1], ody = -sn * U[U_OMEGA_DOT] + cs * U[U_OMEGA_DOT + 1];
        double g3[3] = {gx, gy, U[U_GRAVITY + 2]}, a3[3] = {a0x, a0y, U[U_ACCEL + 2]};
        double om3[3] = {wx, wy, om_z}, omd3[3] = {odx, ody, om_dot_z};
        double spin = Cc[C_I] * w_c + Cr[C_I] * v[5] + Cs[C_I] * v[8];
        for (int j = 0; j < 3; j++) {
            int iz = x3 ? x3->nqp + 3 * j : 0;
            double mz = x3 ? x3->g->body[4 * j] : 0.0;
            double r3[3] = {q[3 * j], q[3 * j + 1], x3 ? x3->g->body[4 * j + 3] + q[iz] : 0.0};
            double u3[3] = {v[3 * j] - w_c * q[3 * j + 1], v[3 * j + 1] + w_c * q[3 * j], x3 ? v[iz] : 0.0};
            p_ext += housing_frame_power(d->C[j][C_M], mz, r3, u3, g3, a3, om3, omd3);
        }
        for (int k = 0; k < n; k++) {
            const double *L = d->PL + (size_t)k * GM_NL;
            int i0 = GM_N_CENTRAL_DOF + 3 * k, iz = x3 ? x3->nqp + 3 * (3 + k) : 0;
            double cp = L[L_COS], sp = L[L_SIN];
            double mz = x3 ? x3->g->body[4 * (3 + k)] : 0.0;
            double pr = rc + q[i0], pt = q[i0 + 1];
            double r3[3] = {pr, pt, x3 ? x3->g->body[4 * (3 + k) + 3] + q[iz] : 0.0};
            double u3[3] = {v[i0] - w_c * pt, v[i0 + 1] + w_c * pr, x3 ? v[iz] : 0.0};
            double gl[3] = {g3[0] * cp + g3[1] * sp, -g3[0] * sp + g3[1] * cp, g3[2]};
            double al[3] = {a3[0] * cp + a3[1] * sp, -a3[0] * sp + a3[1] * cp, a3[2]};
            double wl[3] = {wx * cp + wy * sp, -wx * sp + wy * cp, om_z};
            double wdl[3] = {odx * cp + ody * sp, -odx * sp + ody * cp, om_dot_z};
            p_ext += housing_frame_power(mp, mz, r3, u3, gl, al, wl, wdl);
            spin += ip * (w_c + v[i0 + 2]);
        }
        p_ext -= om_dot_z * spin;
    }
    rec[b + R_PEXT] = p_ext;
    rec[b + R_PDISS] = pd;
    if (want_rec) {
        ke += 0.5 * (Cc[C_I] * w_c * w_c + Cr[C_I] * v[5] * v[5] + Cs[C_I] * v[8] * v[8]);
        for (int j = 0; j < 3; j++) {
            double vx = v[3 * j] - w_c * q[3 * j + 1];
            double vy = v[3 * j + 1] + w_c * q[3 * j];
            ke += 0.5 * d->C[j][C_M] * (vx * vx + vy * vy);
        }
        rec[b + R_KE] = ke;
    }
}

static GM_ALWAYS_INLINE void evaluate_planar(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                            const double *U, double *a, double *rec, int want_rec, const double *ks) {
    evaluate_body(d, q, v, tref, U, a, rec, want_rec, ks, 0, 0);
}

#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_3d(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                        const double *U, double *a, double *rec, int want_rec, const double *ks) {
    evaluate_body(d, q, v, tref, U, a, rec, want_rec, ks, 1, 0);
}

/* The 3-D model with face-sliced meshes (three_d.face_slices >= 2; x3_slices) */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_3d_sliced(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                               const double *U, double *a, double *rec, int want_rec, const double *ks) {
    evaluate_body(d, q, v, tref, U, a, rec, want_rec, ks, 2, 0);
}

#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_ring(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                          const double *U, double *a, double *rec, int want_rec, const double *ks) {
    evaluate_body(d, q, v, tref, U, a, rec, want_rec, ks, 0, 1);
}

/* The 3-D model with the elastic ring: an instance of its own, so that the rigid-ring 3-D model and
 * the planar elastic ring run the code they ran before (docs/elastic-ring.md, "In the 3-D model"). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_3d_ring(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                             const double *U, double *a, double *rec, int want_rec, const double *ks) {
    evaluate_body(d, q, v, tref, U, a, rec, want_rec, ks, 3, 1);
}

/* The flexible housing (gm_housing.h; docs/housing.md "Time domain"): the rigid housing's
 * evaluation, with each seated member's torsional spring referred to its seat's rotation (the
 * reference angle and speed shifted by the seat's), then its radial bearing moved from ground to the
 * seat (the ground bearing's force replaced: it enters only that member's translation), the seats'
 * loads onto the housing's modes.  A separate instance: the rigid housing runs the code it ran.
 * ring: the planar elastic ring's evaluation inside (its modes before the housing's); its lumped
 * support (held as a whole, or the bolts' rigid-ring equivalent) is then the seated bearing and
 * torsional spring above, and its bolts' cross terms with the modes see the seat (gmh_ring_bolts). */
static GM_ALWAYS_INLINE void housing_body(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                                          const double *U, double *a, double *rec, int want_rec, const double *ks,
                                          int ring) {
    const gmh_arrays_t *xh = d->xh;
    const double *eta = q + xh->nqp, *etav = v + xh->nqp;
    double s[9], sv[9], F[9], tr[3], Uh[GM_NU];
    gmh_seats(xh, eta, etav, s, sv);
    memcpy(Uh, U, sizeof Uh);
    /* A held elastic ring (a speed of 0: gm_ring.h gmr_turning) stays held on a turning seat: its
     * speed input is not shifted by the seat's rate (which would make it a turning ring, its
     * rotating-ring terms on at its vibration's speed), the torsional damper's seat-rate share is
     * added after the evaluation instead. */
    const int held_ring = ring && xh->torsion[GM_RING] && U[U_SPEED + GM_RING] == 0.0;
    for (int j = 0; j < 3; j++) {
        tr[j] = tref[j];
        if (xh->torsion[j]) {   /* twist = (tref + theta_seat) - theta, its rate with the seat's */
            tr[j] += s[3 * j + 2];
            if (!(held_ring && j == GM_RING)) Uh[U_SPEED + j] += sv[3 * j + 2];
        }
    }
    if (ring)
        evaluate_body(d, q, v, tr, Uh, a, rec, want_rec, ks, 0, 1);
    else
        evaluate_planar(d, q, v, tr, Uh, a, rec, want_rec, ks);
    const int b = GM_R_PER_PLANET * d->n, shaft[3] = {R_SHAFT_C, R_SHAFT_R, R_SHAFT_S};
    double cs = cos(q[2]), sn = sin(q[2]), w_c = v[2], pe = 0.0, pd = 0.0, p_ext = 0.0, ke = 0.0;
    if (held_ring) {   /* the damper on slip = seat rate - v: its torque, dissipation and shaft power */
        const double *Cr = d->C[GM_RING];
        double dv = sv[3 * GM_RING + 2], slip0 = -v[5], ct = Cr[C_CT] * dv;
        rec[b + R_SHAFT_R] += ct;
        a[5] += ct / Cr[C_I];
        pd += Cr[C_CT] * (2.0 * slip0 + dv) * dv;
        p_ext += rec[b + R_SHAFT_R] * dv;   /* as the shifted speed input counts it (taken off below) */
    }
    for (int j = 0; j < 3; j++) {
        F[3 * j] = F[3 * j + 1] = F[3 * j + 2] = 0.0;
        if (xh->seated[j]) {
            const double *Cj = d->C[j];
            double pe0 = 0.0, pd0 = 0.0, f0x, f0y, f1x, f1y, hx, hy;
            radial_bearing(Cj, cs, sn, w_c, q[3 * j], q[3 * j + 1], v[3 * j], v[3 * j + 1], &pe0, &pd0, &f0x, &f0y, 1);
            gmh_bearing(Cj, cs, sn, w_c, q[3 * j], q[3 * j + 1], v[3 * j], v[3 * j + 1], s + 3 * j, sv + 3 * j, &pe,
                        &pd, &f1x, &f1y, &hx, &hy);
            pe -= pe0;
            pd -= pd0;
            a[3 * j] += (f1x - f0x) / Cj[C_M];
            a[3 * j + 1] += (f1y - f0y) / Cj[C_M];
            F[3 * j] = -hx;
            F[3 * j + 1] = -hy;
        }
        if (xh->torsion[j]) {
            double t = rec[b + shaft[j]];   /* the shaft's torque on the member; the seat gets -t */
            F[3 * j + 2] = -t;
            p_ext -= t * sv[3 * j + 2];     /* evaluate_planar counted t (speed + seat rate) */
        }
    }
    const int bolt_seats = ring && d->xr->ns && (xh->seated[GM_RING] & GMH_SEATED_BOLTS);
    if (ring && d->xr->ns && !bolt_seats) {   /* the bolts' housing ends move with the ring's seat */
        const gmr_arrays_t *xr = d->xr;
        double Fs[3];
        gmh_ring_bolts(xr, q + xr->nqp, v + xr->nqp, s + 3 * GM_RING, sv + 3 * GM_RING,
                       xh->torsion[GM_RING] ? 0.0 : s[3 * GM_RING + 2], a + xr->nqp, Fs, &pe, &pd);
        for (int i = 0; i < 3; i++) F[3 * GM_RING + i] += Fs[i];
    }
    gmh_modes(xh, eta, etav, F, NULL, a + xh->nqp, &pe, &pd, &ke);
    if (bolt_seats) {   /* each bolt's housing end on its own seat (gm_housing.h gmh_ring_bolt_seats) */
        gmh_ring_bolt_seats(d->xr, xh, q + d->xr->nqp, eta, s + 3 * GM_RING, xh->torsion[GM_RING], a + d->xr->nqp,
                            a + xh->nqp, &pe);
        if (d->xr->c_rad != 0.0 || d->xr->c_tan != 0.0)
            gmh_ring_bolt_seat_dampers(d, q, v, sv + 3 * GM_RING, cs, sn, w_c, a, &pd);
    }
    rec[b + R_PE] += pe;
    rec[b + R_PDISS] += pd;
    rec[b + R_PEXT] += p_ext;
    if (want_rec) rec[b + R_KE] += ke;
}

#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_housing(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                             const double *U, double *a, double *rec, int want_rec, const double *ks) {
    housing_body(d, q, v, tref, U, a, rec, want_rec, ks, 0);
}

/* The planar elastic ring on the flexible housing (docs/elastic-ring.md "On a flexible housing"). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_housing_ring(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                                  const double *U, double *a, double *rec, int want_rec, const double *ks) {
    housing_body(d, q, v, tref, U, a, rec, want_rec, ks, 1);
}

/* The 3-D model on the flexible housing (docs/housing.md "Under the 3-D model"): evaluate_body's
 * three_d 4 (the 3-D terms, face slices tested at run time) moves each seated member's in-plane
 * support zero with its seat and loads the modes (above); here, as in housing_body, a seated
 * torsional support's reference angle and speed are shifted by the seat's theta and its rate.  The
 * axial and tilting supports stay on rigid ground unless the seats have six directions
 * (housing.modes_3d: evaluate_body applies them against the seat, gm_housing.h gmh_support_at_seat).  An instance of its own: the 3-D model on the
 * rigid housing runs the code it ran. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_3d_housing(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                                const double *U, double *a, double *rec, int want_rec, const double *ks) {
    const gmh_arrays_t *xh = d->xh;
    double s[9], sv[9], tr[3], Uh[GM_NU];
    gmh_seats(xh, q + xh->nqp, v + xh->nqp, s, sv);
    memcpy(Uh, U, sizeof Uh);
    for (int j = 0; j < 3; j++) {
        tr[j] = tref[j];
        if (xh->torsion[j]) {
            tr[j] += s[3 * j + 2];
            Uh[U_SPEED + j] += sv[3 * j + 2];
        }
    }
    evaluate_body(d, q, v, tr, Uh, a, rec, want_rec, ks, 4, 0);
}

/* The 3-D model with the elastic ring on the flexible housing (docs/elastic-ring.md "On a flexible
 * housing", "In the 3-D model"): evaluate_body's three_d 4 with the ring (its lumped support -- held
 * as a whole, or the bolts' rigid-ring equivalent -- is the seated ring's bearing and torsional spring
 * there, against the seat's x, y, theta), and, as housing_body does for the planar ring, a held ring's
 * speed input left unshifted on a turning seat (its torsional damper's seat-rate share added here),
 * then the bolts' cross terms with the seat: on the ring's one seat (gmh_ring_bolts, its load onto the
 * modes through the ring's seat rows) or on per-bolt seats (gmh_ring_bolt_seats).  A ring seat of six
 * directions (housing.modes_3d's ring rows; the ring's one seat, not per-bolt seats: gm_housing_build.h)
 * carries the ring's axial and tilting supports too (evaluate_body: gmh_support_at_seat on the ring's
 * rigid(-equivalent) block, gmh_ring_bolts_seat3 for the bolts' cross terms with the out-of-plane modes
 * and their dampers); without it they stay on rigid ground.  An instance of its own: every other
 * combination runs the code it ran. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void evaluate_3d_housing_ring(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                                     const double *U, double *a, double *rec, int want_rec, const double *ks) {
    const gmh_arrays_t *xh = d->xh;
    const gmr_arrays_t *xr = d->xr;
    const double *eta = q + xh->nqp;
    double s[9], sv[9], tr[3], Uh[GM_NU];
    gmh_seats(xh, eta, v + xh->nqp, s, sv);
    memcpy(Uh, U, sizeof Uh);
    /* a held ring stays held on a turning seat (housing_body) */
    const int held_ring = xh->torsion[GM_RING] && U[U_SPEED + GM_RING] == 0.0;
    for (int j = 0; j < 3; j++) {
        tr[j] = tref[j];
        if (xh->torsion[j]) {
            tr[j] += s[3 * j + 2];
            if (!(held_ring && j == GM_RING)) Uh[U_SPEED + j] += sv[3 * j + 2];
        }
    }
    evaluate_body(d, q, v, tr, Uh, a, rec, want_rec, ks, 4, 1);
    const int b = GM_R_PER_PLANET * d->n;
    double pe = 0.0, pd = 0.0, p_ext = 0.0, Fs[3] = {0.0, 0.0, 0.0};
    if (held_ring) {
        /* the damper on slip = seat rate - v: its torque on the ring and (minus it) on the seat, its
         * dissipation; the shaft power evaluate_body took off for the seat's rate (-s0 dv) given back,
         * so a held shaft delivers none (as housing_body) */
        const double *Cr = d->C[GM_RING];
        double dv = sv[3 * GM_RING + 2], slip0 = -v[5], ct = Cr[C_CT] * dv;
        p_ext += rec[b + R_SHAFT_R] * dv;
        rec[b + R_SHAFT_R] += ct;
        a[5] += ct / Cr[C_I];
        pd += Cr[C_CT] * (2.0 * slip0 + dv) * dv;
        Fs[2] = -ct;
    }
    const int bolt_seats = xr->ns && (xh->seated[GM_RING] & GMH_SEATED_BOLTS);
    if (xr->ns && !bolt_seats) {   /* the bolts' housing ends move with the ring's seat */
        double Fb[3];
        gmh_ring_bolts(xr, q + xr->nqp, v + xr->nqp, s + 3 * GM_RING, sv + 3 * GM_RING,
                       xh->torsion[GM_RING] ? 0.0 : s[3 * GM_RING + 2], a + xr->nqp, Fb, &pe, &pd);
        for (int i = 0; i < 3; i++) Fs[i] += Fb[i];
    }
    if (Fs[0] != 0.0 || Fs[1] != 0.0 || Fs[2] != 0.0)   /* the ring seat's extra load onto the modes */
        for (int j = 0; j < xh->ne; j++) {
            const double *ph = xh->phi + (size_t)9 * j + 3 * GM_RING;
            a[xh->nqp + j] += ph[0] * Fs[0] + ph[1] * Fs[1] + ph[2] * Fs[2];
        }
    if (bolt_seats) {   /* each bolt's housing end on its own seat */
        gmh_ring_bolt_seats(xr, xh, q + xr->nqp, eta, s + 3 * GM_RING, xh->torsion[GM_RING], a + xr->nqp,
                            a + xh->nqp, &pe);
        if (xr->c_rad != 0.0 || xr->c_tan != 0.0)
            gmh_ring_bolt_seat_dampers(d, q, v, sv + 3 * GM_RING, cos(q[2]), sin(q[2]), v[2], a, &pd);
    }
    rec[b + R_PE] += pe;
    rec[b + R_PDISS] += pd;
    rec[b + R_PEXT] += p_ext;
}

/* ks (2 N, sun mesh then ring mesh, NAN: none): the loaded flanks' stiffness [N/m, before the
 * back-side scale] held over a sub-step of a stepped wave (gm_integrate_verlet); NULL: the tables. */
static inline void evaluate(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                            const double *U, double *a, double *rec, int want_rec, const double *ks) {
    if (d->x3 && d->xh && d->xr)
        evaluate_3d_housing_ring(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->x3 && d->xh)
        evaluate_3d_housing(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->x3 && d->xr)
        evaluate_3d_ring(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->xr && d->xh)
        evaluate_housing_ring(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->x3 && d->x3->slices)
        evaluate_3d_sliced(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->x3)
        evaluate_3d(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->xr)
        evaluate_ring(d, q, v, tref, U, a, rec, want_rec, ks);
    else if (d->xh)
        evaluate_housing(d, q, v, tref, U, a, rec, want_rec, ks);
    else
        evaluate_planar(d, q, v, tref, U, a, rec, want_rec, ks);
}

void gm_evaluate(const gm_arrays_t *d, const double *q, const double *v, const double *tref, const double *U,
                 double *a, double *rec, int want_rec) {
    evaluate(d, q, v, tref, U, a, rec, want_rec, NULL);
}

/* -- switching instants of stepped waves -------------------------------------------------------
 *
 * A rectangular wave's stiffness jumps at mesh positions known from the tables.  The step average
 * (gm_band_limit) already makes each jump's force impulse exact to first order; what a fixed step
 * misses is the force right at the jump: the loaded flank's largest force of a mesh cycle sits on
 * the up-jump and falls steeply after it, so its samples on the step grid come up to one step too
 * late, a different amount for each planet, and the load sharing read from them is off by several
 * per cent at 64 steps per mesh period (docs/dynamics.md).  So Verlet steps onto each switching
 * instant of a loaded flank (sub-steps ending on it, the level held on each side: substep_t,
 * next_instant and cross_instant below) and evaluates the flank's force on both sides exactly.
 * RK4 is not sub-stepped: after each step it finds the jumps the step crossed, interpolates the
 * flank's compression and its rate to that instant (cubic Hermite on the two ends' values and
 * rates: the compression is C1 across a jump) and evaluates the force with the stiffness on each
 * side, leaving its trajectory as it was (jump_extremes).  Either way both values enter the cycle
 * maxima, the per-call maxima, the interval minimum and the run summary. */

int gm_has_jumps(const gm_arrays_t *d) {
    for (int k = 0; k < GM_NK; k++)
        if (d->NJ[k] > 0) return 1;
    return 0;
}

/* The loaded flank of planet k on the sun (mesh 0) or ring (mesh 1) mesh at (q, v) (gm_evaluate's
 * formulas): its compression [m]; the part of it that is linear in q (no runout, no static TE, no
 * offset), whose time derivative is exactly the rate; the rate [m/s] (the damper's); the clock of
 * its stiffness table [cycles]. */
static void loaded_flank(const gm_arrays_t *d, const double *q, const double *v, int k, int mesh, double *comp,
                         double *lin, double *rate, double *clock) {
    const double *P = d->P, *L = d->PL + (size_t)k * GM_NL;
    const int m = d->m;
    int i0 = GM_N_CENTRAL_DOF + 3 * k, loaded_b = P[P_LOADED_B] > 0.0;
    int j = mesh == 0 ? GM_SUN : GM_RING;
    const double *Cj = d->C[j];
    double phi_j = q[3 * j + 2] - q[2], phv_j = v[3 * j + 2] - v[2];
    double xm = q[3 * j], ym = q[3 * j + 1];
    if (Cj[C_RUN] != 0.0) {
        double ang = phi_j + Cj[C_RUN_PH];
        xm += Cj[C_RUN] * cos(ang);
        ym += Cj[C_RUN] * sin(ang);
    }
    double zeta = q[i0], eta = q[i0 + 1], phi = q[i0 + 2], zv = v[i0], ev = v[i0 + 1], phv = v[i0 + 2];
    double rz = zeta, re = eta;
    if (L[L_RUN] != 0.0) {
        double angp = phi + L[L_RUN_PH];
        rz += L[L_RUN] * cos(angp);
        re += L[L_RUN] * sin(angp);
    }
    double rbp = P[P_RBP];
    if (mesh == 0) {
        double sa = P[P_SA_S], ca = P[P_CA_S];
        double tau = P[P_ZS] * phi_j * INV_TWO_PI;
        double rot = P[P_RBS] * phi_j + rbp * phi, rotv = P[P_RBS] * phv_j + rbp * phv;
        double te = P[P_HAS_TE] > 0.0 ? gm_table(d->ET + E_SUN * m, m, tau - L[L_GS], gm_cubic(P, GM_CUBIC_E(E_SUN))) : 0.0;
        if (!loaded_b) {
            *comp = L[L_ES_X] * xm + L[L_ES_Y] * ym - rz * sa - re * ca + rot - te - P[P_BA_S];
            *lin = L[L_ES_X] * q[6] + L[L_ES_Y] * q[7] - zeta * sa - eta * ca + rot;
            *rate = L[L_ES_X] * v[6] + L[L_ES_Y] * v[7] - zv * sa - ev * ca + rotv;
            *clock = tau - L[L_GS];
        } else {
            *comp = -(L[L_ESB_X] * xm + L[L_ESB_Y] * ym + rz * sa - re * ca + rot - te + P[P_B_S]);
            *lin = -(L[L_ESB_X] * q[6] + L[L_ESB_Y] * q[7] + zeta * sa - eta * ca + rot);
            *rate = -(L[L_ESB_X] * v[6] + L[L_ESB_Y] * v[7] + zv * sa - ev * ca + rotv);
            *clock = tau - L[L_GSB];
        }
    } else {
        double sa = P[P_SA_R], ca = P[P_CA_R];
        double tau = -P[P_ZR] * phi_j * INV_TWO_PI;
        double rot = P[P_RBR] * phi_j - rbp * phi, rotv = P[P_RBR] * phv_j - rbp * phv;
        double te = P[P_HAS_TE] > 0.0 ? gm_table(d->ET + E_RING * m, m, tau - L[L_GR], gm_cubic(P, GM_CUBIC_E(E_RING))) : 0.0;
        if (!loaded_b) {
            *comp = L[L_ER_X] * xm + L[L_ER_Y] * ym + rz * sa - re * ca + rot - te - P[P_BA_R];
            *lin = L[L_ER_X] * q[3] + L[L_ER_Y] * q[4] + zeta * sa - eta * ca + rot;
            *rate = L[L_ER_X] * v[3] + L[L_ER_Y] * v[4] + zv * sa - ev * ca + rotv;
            *clock = tau - L[L_GR];
        } else {
            *comp = -(L[L_ERB_X] * xm + L[L_ERB_Y] * ym - rz * sa - re * ca + rot - te + P[P_B_R]);
            *lin = -(L[L_ERB_X] * q[3] + L[L_ERB_Y] * q[4] - zeta * sa - eta * ca + rot);
            *rate = -(L[L_ERB_X] * v[3] + L[L_ERB_Y] * v[4] - zv * sa - ev * ca + rotv);
            *clock = tau - L[L_GRB];
        }
    }
    if (d->x3) {   /* 3-D: the flank's out-of-plane compression and rate (x3_flank: the same c as evaluate) */
        double cq = x3_flank(d, q, k, mesh, loaded_b), cv = x3_flank(d, v, k, mesh, loaded_b);
        *comp += cq;
        if (d->x3->g->n_wobble) *comp += x3_flank_runout(d, q, k, mesh, loaded_b);   /* runout: in comp, not lin (as the planar) */
        *lin += cq;
        *rate += cv;
    }
    if (d->xr && mesh == 1) {   /* elastic ring: the ring's deflection at the mesh point (gm_ring.h) */
        double e, ev;
        gmr_flank(d, q, v, k, loaded_b, &e, &ev);
        if (loaded_b) { e = -e; ev = -ev; }   /* the back flank's compression is -(del_rb + b) */
        *comp += e;
        *lin += e;
        *rate += ev;
    }
}

/* One flank's force at compression c and rate r (a contact cannot pull). */
static inline double contact_force(double c, double r, double k, double damping) {
    if (!(c > 0.0)) return 0.0;
    double f = k * c + damping * r;
    return f > 0.0 ? f : 0.0;
}

/* The loaded flanks' forces in rec recomputed with the velocities v.  Verlet evaluates the end of
 * a step at the predicted velocity v_n + h a_n, whose damping force is off by c h (a_n+1 - a_n) / 2:
 * second order where the acceleration is smooth, first order at a stiffness jump, where it jumps.
 * For stepped waves the statistics are therefore read at the step's final velocities (the
 * compressions in rec are exact: they depend on q only). */
/* The loaded flank's rate of planet k on the sun (mesh 0) or ring (mesh 1) mesh at velocities v. */
static inline double loaded_rate(const gm_arrays_t *d, const double *P, const double *L, const double *q,
                                 const double *v, int k, int mesh, int loaded_b) {
    int i0 = GM_N_CENTRAL_DOF + 3 * k;
    double oop = d->x3 ? x3_flank(d, v, k, mesh, loaded_b) : 0.0;   /* 3-D: the flank's out-of-plane rate */
    if (d->xr && mesh == 1) {   /* elastic ring: its rate at the mesh point, transport term included */
        double e, ev;
        gmr_flank(d, q, v, k, loaded_b, &e, &ev);
        oop += loaded_b ? -ev : ev;
    }
    double zv = v[i0], ev = v[i0 + 1], phv = v[i0 + 2];
    if (mesh == 0) {
        double rotv = P[P_RBS] * (v[8] - v[2]) + P[P_RBP] * phv;
        return oop + (loaded_b ? -(L[L_ESB_X] * v[6] + L[L_ESB_Y] * v[7] + zv * P[P_SA_S] - ev * P[P_CA_S] + rotv)
                               : L[L_ES_X] * v[6] + L[L_ES_Y] * v[7] - zv * P[P_SA_S] - ev * P[P_CA_S] + rotv);
    }
    double rotv = P[P_RBR] * (v[5] - v[2]) - P[P_RBP] * phv;
    return oop + (loaded_b ? -(L[L_ERB_X] * v[3] + L[L_ERB_Y] * v[4] - zv * P[P_SA_R] - ev * P[P_CA_R] + rotv)
                           : L[L_ER_X] * v[3] + L[L_ER_Y] * v[4] + zv * P[P_SA_R] - ev * P[P_CA_R] + rotv);
}

/* rec's loaded-flank forces, evaluated at the predicted velocities vp, moved to the velocities v:
 * the damper's share changes by c (rate(v) - rate(vp)); a force the contact clamped at zero while
 * the teeth touch is evaluated afresh (it needs the stiffness). */
static void loaded_forces_at(const gm_arrays_t *d, const double *q, const double *v, const double *vp, double *rec,
                             const double *ks) {
    const double *P = d->P;
    const int n = d->n, m = d->m, loaded_b = P[P_LOADED_B] > 0.0;
    const int sliced = d->x3 != NULL;   /* 3-D: face slices or partial face contact (x3_full_face) */
    for (int mesh = 0; mesh < 2; mesh++) {
        double offset = mesh == 0 ? (loaded_b ? P[P_B_S] : P[P_BA_S]) : (loaded_b ? P[P_B_R] : P[P_BA_R]);
        if (offset < 0.0) continue;
        double c = P[mesh == 0 ? P_CM_S : P_CM_R];
        int table = mesh == 0 ? (loaded_b ? K_SUN_BACK : K_SUN) : (loaded_b ? K_RING_BACK : K_RING);
        int gcol = mesh == 0 ? (loaded_b ? L_GSB : L_GS) : (loaded_b ? L_GRB : L_GR);
        double scale = loaded_b ? P[mesh == 0 ? P_KB_S : P_KB_R] : 1.0;
        double clock = mesh == 0 ? P[P_ZS] * (q[8] - q[2]) * INV_TWO_PI : -P[P_ZR] * (q[5] - q[2]) * INV_TWO_PI;
        int fcol = 2 * mesh * n + (loaded_b ? n : 0), dcol = (4 + 2 * mesh + loaded_b) * n;
        for (int k = 0; k < n; k++) {
            const double *L = d->PL + (size_t)k * GM_NL;
            double comp = loaded_b ? -(rec[dcol + k] + offset) : rec[dcol + k] - offset;
            double f = rec[fcol + k];
            if (!(comp > 0.0)) continue;   /* no contact: 0 whatever the velocity */
            if (sliced && !x3_full_face(d, q, k, mesh, loaded_b, comp)) continue;   /* partial face contact: the evaluation's */
            double r = loaded_rate(d, P, L, q, v, k, mesh, loaded_b);
            if (f > 0.0) {
                f += c * (r - loaded_rate(d, P, L, q, vp, k, mesh, loaded_b));
                rec[fcol + k] = f > 0.0 ? f : 0.0;
            } else {
                double kk = ks && !isnan(ks[mesh * n + k]) ? ks[mesh * n + k] : gm_table(d->KT + table * m, m, clock - L[gcol], gm_cubic(P, table));
                rec[fcol + k] = contact_force(comp, r, scale * kk, c);
            }
        }
    }
}

/* The mean over the window [c - w/2, c + w/2] [cycles] of a flat stepped wave (levels between
 * the middles of its jump ramps) and its first moment about c: kbar, m1 [N/m, N/m cycles]. */
static void box_moments(const gm_arrays_t *d, int table, double c, double w, double *kbar, double *m1) {
    int nm = d->NJ[table] / 2;
    double a = c - 0.5 * w, base = floor(a), f = a - base;
    int j = nm - 1;
    double lo = base + 0.5 * (d->JT[table][2 * nm - 2][0] + d->JT[table][2 * nm - 1][0]) - 1.0;
    for (int jj = 0; jj < nm; jj++) {
        double mid = 0.5 * (d->JT[table][2 * jj][0] + d->JT[table][2 * jj + 1][0]);
        if (mid <= f) { j = jj; lo = base + mid; }
    }
    double u = -0.5 * w, s0 = 0.0, s1 = 0.0, level = d->JT[table][2 * j + 1][1];
    for (int guard = 0; guard < 2 * nm + 2; guard++) {
        int jn = j + 1 == nm ? 0 : j + 1;
        double gap = 0.5 * (d->JT[table][2 * jn][0] + d->JT[table][2 * jn + 1][0])
                     - 0.5 * (d->JT[table][2 * j][0] + d->JT[table][2 * j + 1][0]);
        if (gap <= 0.0) gap += 1.0;
        double next = lo + gap - c;
        double end = next < 0.5 * w ? next : 0.5 * w;
        s0 += level * (end - u);
        s1 += level * 0.5 * (end * end - u * u);
        if (!(next < 0.5 * w)) break;
        u = next;
        lo += gap;
        j = jn;
        level = d->JT[table][2 * j + 1][1];
    }
    *kbar = s0 / w;
    *m1 = s1 / w;
}

/* The loaded flanks' forces of a stepped wave as a step sample records them: their average over
 * the step around the sample (box-filtered, then sampled), not the force at the instant.  A sample
 * of the exact force shows each jump at the next grid point, a delay of up to a step that differs
 * between planets, so the sampled planets' lines at the mesh frequency no longer cancel (half a
 * planet's line left in seed 004's net sun torque at 75 steps per mesh).  Over the window of one
 * step h (the clock's advance in h at the sample's speed: a box of exactly one step, whose
 * samples integrate a jump's ramp exactly wherever the grid falls) the
 * compression is delta + rate (t' - t) and the stiffness the wave's exact levels, so the average
 * is kbar delta + (m1 / clock rate + c) rate; the forces right at the jumps are read at the
 * instants.  Rows, the FMU's outputs and the statistics all read these. */
void gm_sample_forces(const gm_arrays_t *d, const double *q, const double *v, double *rec, double h) {
    const double *P = d->P;
    const int n = d->n, loaded_b = P[P_LOADED_B] > 0.0, always = P[P_ALWAYS] > 0.0;
    if (!(h > 0.0)) return;
    const int sliced = d->x3 != NULL;   /* 3-D: face slices or partial face contact (x3_full_face) */
    for (int mesh = 0; mesh < 2; mesh++) {
        double offset = mesh == 0 ? (loaded_b ? P[P_B_S] : P[P_BA_S]) : (loaded_b ? P[P_B_R] : P[P_BA_R]);
        int table = mesh == 0 ? (loaded_b ? K_SUN_BACK : K_SUN) : (loaded_b ? K_RING_BACK : K_RING);
        if (offset < 0.0 || d->NJ[table] == 0) continue;
        double c = P[mesh == 0 ? P_CM_S : P_CM_R];
        int gcol = mesh == 0 ? (loaded_b ? L_GSB : L_GS) : (loaded_b ? L_GRB : L_GR);
        double scale = loaded_b ? P[mesh == 0 ? P_KB_S : P_KB_R] : 1.0;
        double zc = mesh == 0 ? P[P_ZS] : -P[P_ZR];
        int jc = mesh == 0 ? 8 : 5;
        double clock = zc * (q[jc] - q[2]) * INV_TWO_PI, clock_rate = zc * (v[jc] - v[2]) * INV_TWO_PI;
        double w = fabs(clock_rate) * h;   /* the window: the clock's advance over one step */
        if (!(w > 0.0 && w < 1.0)) continue;
        int fcol = 2 * mesh * n + (loaded_b ? n : 0), dcol = (4 + 2 * mesh + loaded_b) * n;
        for (int k = 0; k < n; k++) {
            const double *L = d->PL + (size_t)k * GM_NL;
            double comp = loaded_b ? -(rec[dcol + k] + offset) : rec[dcol + k] - offset;
            /* a sliced flank in partial face contact keeps the sliced force at the instant */
            if (sliced && !always && !x3_full_face(d, q, k, mesh, loaded_b, comp)) continue;
            if (!(comp > 0.0 || always)) { rec[fcol + k] = 0.0; continue; }
            double kbar, m1;
            box_moments(d, table, clock - L[gcol], w, &kbar, &m1);
            double r = loaded_rate(d, P, L, q, v, k, mesh, loaded_b);
            double moment = clock_rate != 0.0 ? m1 / clock_rate : 0.0;
            double f = scale * (kbar * comp + moment * r) + c * r;
            rec[fcol + k] = f < 0.0 && !always ? 0.0 : f;
        }
    }
}

/* A row of a stepped wave: gm_evaluate at (q, v) with each stepped flank's stiffness the one that
 * gives its step-averaged force (gm_sample_forces: k_eff = kbar + (m1 / clock rate) rate / delta),
 * so the row's accelerations are those of the step-averaged forces as well (a sample of the
 * exact accelerations aliases the jumps like the forces' would: seed 002's sun acceleration
 * showed its cancelled harmonics at 2.6 % of the in-phase one). */
void gm_evaluate_sampled(const gm_arrays_t *d, const double *q, const double *v, const double *tref,
                         const double *U, double *a, double *rec, double h) {
    const double *P = d->P;
    const int n = d->n, loaded_b = P[P_LOADED_B] > 0.0;
    double ks[2 * GM_MAX_PLANETS];
    for (int i = 0; i < 2 * n; i++) ks[i] = NAN;
    /* face slices: the step average below is the line spring's (its stiffness from the centre
     * compression); a sliced flank in partial face contact is not, so it keeps the instant's */
    const int sliced = d->x3 != NULL;
    for (int mesh = 0; mesh < 2 && h > 0.0; mesh++) {
        double offset = mesh == 0 ? (loaded_b ? P[P_B_S] : P[P_BA_S]) : (loaded_b ? P[P_B_R] : P[P_BA_R]);
        int table = mesh == 0 ? (loaded_b ? K_SUN_BACK : K_SUN) : (loaded_b ? K_RING_BACK : K_RING);
        if (offset < 0.0 || d->NJ[table] == 0) continue;
        double zc = mesh == 0 ? P[P_ZS] : -P[P_ZR];
        int jc = mesh == 0 ? 8 : 5;
        double clock_rate = zc * (v[jc] - v[2]) * INV_TWO_PI, w = fabs(clock_rate) * h;
        if (!(w > 0.0 && w < 1.0)) continue;
        for (int k = 0; k < n; k++) {
            double comp, lin, rate, clock, kbar, m1;
            loaded_flank(d, q, v, k, mesh, &comp, &lin, &rate, &clock);
            if (sliced && !x3_full_face(d, q, k, mesh, loaded_b, comp)) continue;
            box_moments(d, table, clock, w, &kbar, &m1);
            ks[mesh * n + k] = comp != 0.0 ? kbar + (m1 / clock_rate) * rate / comp : kbar;
        }
    }
    evaluate(d, q, v, tref, U, a, rec, 1, ks);
}

/* The loaded flanks' forces at every switching instant crossed by the step of h from (q0, v0) to
 * (q1, v1).  At the instant (fraction th of the step, from the mesh clock) the compression is the
 * full one at the linearly interpolated coordinates with its linear part replaced by the cubic
 * Hermite interpolant on the ends' values and rates (that part is C1 across a jump and its rate
 * is exact; runout and static TE are smooth functions of the angles, which interpolate linearly
 * to far below the step error).  Each hit gives its mesh (sun-planet 1..N, ring-planet 1..N), the
 * force and the mesh cycle (sun clock) of the instant; returns the number of hits (at most cap). */
static int jump_extremes(const gm_arrays_t *d, const double *q0, const double *v0, const double *q1,
                         const double *v1, double h, int *mesh_of, double *force, double *cycle, int cap, double *qt,
                         double *clk, double *frac) {
    const double *P = d->P;
    const int n = d->n, nq = d->nq, loaded_b = P[P_LOADED_B] > 0.0;
    int hits = 0;
    for (int mesh = 0; mesh < 2; mesh++) {
        int table = mesh == 0 ? (loaded_b ? K_SUN_BACK : K_SUN) : (loaded_b ? K_RING_BACK : K_RING);
        int nj = d->NJ[table];
        if (nj == 0) continue;
        if ((mesh == 0 ? (loaded_b ? P[P_B_S] : P[P_BA_S]) : (loaded_b ? P[P_B_R] : P[P_BA_R])) < 0.0) continue;
        double scale = loaded_b ? P[mesh == 0 ? P_KB_S : P_KB_R] : 1.0;
        double damping = P[mesh == 0 ? P_CM_S : P_CM_R];
        int gcol = mesh == 0 ? (loaded_b ? L_GSB : L_GS) : (loaded_b ? L_GRB : L_GR);
        int j = mesh == 0 ? GM_SUN : GM_RING;
        double zc = mesh == 0 ? P[P_ZS] : -P[P_ZR];
        double c0 = zc * (q0[3 * j + 2] - q0[2]) * INV_TWO_PI, c1 = zc * (q1[3 * j + 2] - q1[2]) * INV_TWO_PI;
        for (int k = 0; k < n; k++) {
            const double *L = d->PL + (size_t)k * GM_NL;
            double a0 = c0 - L[gcol], a1 = c1 - L[gcol];
            double f0 = a0 - floor(a0), da = a1 - a0;   /* the clock's place in its cycle, its advance */
            int have = 0;
            double comp0, lin0 = 0.0, rate0 = 0.0, comp1, lin1 = 0.0, rate1 = 0.0, dummy;
            for (int jj = 0; jj < nj; jj++) {
                const double *J = d->JT[table][jj];
                /* the clock's way to the instant, forward (in (0, 1]) or back (in [0, 1)): one
                 * floor per flank and step, not one per instant (floor is a libm call at -O2) */
                double th;
                if (da > 0.0) {
                    double w = J[0] - f0;
                    if (w <= 0.0) w += 1.0;
                    if (!(w <= da)) continue;
                    th = w / da;
                } else {
                    double w = f0 - J[0];
                    if (w < 0.0) w += 1.0;
                    if (!(w < -da)) continue;
                    th = w / -da;
                }
                if (hits == cap) continue;
                if (!have) {
                    loaded_flank(d, q0, v0, k, mesh, &comp0, &lin0, &rate0, &dummy);
                    loaded_flank(d, q1, v1, k, mesh, &comp1, &lin1, &rate1, &dummy);
                    have = 1;
                }
                for (int i = 0; i < nq; i++) qt[i] = q0[i] + th * (q1[i] - q0[i]);
                double comp_t, lin_t, rate_t;
                loaded_flank(d, qt, v0, k, mesh, &comp_t, &lin_t, &rate_t, &dummy);
                double t2 = th * th, t3 = t2 * th;
                double hermite = (2 * t3 - 3 * t2 + 1) * lin0 + (t3 - 2 * t2 + th) * h * rate0 + (-2 * t3 + 3 * t2) * lin1
                                 + (t3 - t2) * h * rate1;
                double c = comp_t + (hermite - lin_t);
                double r = ((6 * t2 - 6 * th) * lin0 + (3 * t2 - 4 * th + 1) * h * rate0 + (-6 * t2 + 6 * th) * lin1
                            + (3 * t2 - 2 * th) * h * rate1) / h;
                mesh_of[hits] = mesh * n + k;
                force[hits] = contact_force(c, r, scale * J[1], damping);
                clk[hits] = P[P_ZS] * (qt[8] - qt[2]) * INV_TWO_PI;
                cycle[hits] = floor(clk[hits]);
                frac[hits] = th;
                hits++;
            }
        }
    }
    return hits;
}


/* -- stepping onto the switching instants (Verlet) -------------------------------------------
 *
 * A step average of the stiffness (gm_band_limit) leaves an error at each jump that depends on
 * where the jump falls inside the step.  Planets whose mesh phases are not whole numbers of steps
 * apart meet their jumps at different places, so the error differs between them and does not drop
 * out of the load sharing: LSC - 1 was tens of per cent off wherever the step did not fit the
 * phases (63.7 or 65 steps per mesh, the FMU's 0.1 ms calls).  So Verlet splits every step at each
 * instant any loaded flank's wave switches: a sub-step ends exactly on it, the stiffness of every
 * flank is its exact (piecewise constant) value over each sub-step, and at the boundary the
 * closing half kick uses the old level and the next sub-step's opening half kick the new one.
 * Each jump is then integrated like any other sub-step boundary, the same for every planet.
 *
 * A jump is taken at the middle of its ramp in the table (one sample wide: the table's sampling of
 * a step), with the levels at the ramp's ends on either side (gm_table_jumps keeps only tables
 * that are flat between jumps).  The clock of a flank is linear in q, and a Verlet drift is
 * q + s v + s^2 a / 2, so the sub-step length that lands the clock on the instant solves a
 * quadratic exactly.  Per flank the state is the bracket of instants around its clock (absolute
 * clocks, so no wrap-around can hide a crossing) and the level inside it. */

#define SUB_CAP (2 * GM_MAX_PLANETS)

typedef struct {
    int count;                      /* flanks followed */
    int slot[SUB_CAP];              /* their index in ks: mesh * n + k */
    int table[SUB_CAP];
    double zc[SUB_CAP], off[SUB_CAP];   /* clock = zc (q_j - q_c) / 2 pi - off */
    int jcol[SUB_CAP];              /* q index of the member the flank meshes with */
    int jlo[SUB_CAP];               /* the jump behind the clock (its middle lo) ... */
    double lo[SUB_CAP], hi[SUB_CAP];    /* ... and the absolute clocks of the ones behind / ahead */
    double ks[SUB_CAP];             /* gm_evaluate's override, indexed by slot */
} substep_t;

static inline double jump_mid(const gm_arrays_t *d, int table, int j) {
    return 0.5 * (d->JT[table][2 * j][0] + d->JT[table][2 * j + 1][0]);
}

static inline double flank_clock(const substep_t *st, int i, const double *q) {
    return st->zc[i] * (q[st->jcol[i]] - q[2]) * INV_TWO_PI - st->off[i];
}

/* The flanks whose wave has switching instants, their brackets from the clocks at q. */
static void substep_init(const gm_arrays_t *d, const double *q, substep_t *st) {
    const double *P = d->P;
    const int n = d->n, loaded_b = P[P_LOADED_B] > 0.0;
    st->count = 0;
    for (int i = 0; i < 2 * n; i++) st->ks[i] = NAN;
    for (int mesh = 0; mesh < 2; mesh++) {
        int table = mesh == 0 ? (loaded_b ? K_SUN_BACK : K_SUN) : (loaded_b ? K_RING_BACK : K_RING);
        int nm = d->NJ[table] / 2;
        if (nm == 0) continue;
        if ((mesh == 0 ? (loaded_b ? P[P_B_S] : P[P_BA_S]) : (loaded_b ? P[P_B_R] : P[P_BA_R])) < 0.0) continue;
        int gcol = mesh == 0 ? (loaded_b ? L_GSB : L_GS) : (loaded_b ? L_GRB : L_GR);
        for (int k = 0; k < n; k++) {
            int i = st->count++;
            st->slot[i] = mesh * n + k;
            st->table[i] = table;
            st->zc[i] = mesh == 0 ? P[P_ZS] : -P[P_ZR];
            st->jcol[i] = mesh == 0 ? 8 : 5;
            st->off[i] = d->PL[(size_t)k * GM_NL + gcol];
            double c = flank_clock(st, i, q), base = floor(c), f = c - base;
            int j = nm - 1;
            double lo = base + jump_mid(d, table, nm - 1) - 1.0;   /* the last jump of the previous cycle */
            for (int jj = 0; jj < nm; jj++) {
                double mid = jump_mid(d, table, jj);
                if (mid <= f) { j = jj; lo = base + mid; }
            }
            int jn = j + 1 == nm ? 0 : j + 1;
            double gap = jump_mid(d, table, jn) - jump_mid(d, table, j);
            if (gap <= 0.0) gap += 1.0;
            st->jlo[i] = j;
            st->lo[i] = lo;
            st->hi[i] = lo + gap;
            st->ks[st->slot[i]] = d->JT[table][2 * j + 1][1];   /* the level after the jump behind */
        }
    }
}

/* The shortest sub-step s < r after which a flank's clock, drifting as q + s v + s^2 a / 2, lands
 * on an instant; the flanks that land within round-off of it go in which[] (returns how many, 0:
 * none before r). */
static int next_instant(const gm_arrays_t *d, const substep_t *st, const double *q, const double *v,
                        const double *a, double r, double *s_out, int *which, double *sdir) {
    (void)d;
    double s_min = r, s_of[SUB_CAP];
    int dir[SUB_CAP];
    for (int i = 0; i < st->count; i++) {
        int j = st->jcol[i];
        double c = flank_clock(st, i, q);
        double w = st->zc[i] * (v[j] - v[2]) * INV_TWO_PI, al = st->zc[i] * (a[j] - a[2]) * INV_TWO_PI;
        double s = INFINITY;
        dir[i] = 0;
        if (w > 0.0) {
            double D = st->hi[i] - c, disc = w * w + 2.0 * al * D;
            if (disc >= 0.0) s = D <= 0.0 ? 0.0 : 2.0 * D / (w + sqrt(disc));
            dir[i] = 1;
        } else if (w < 0.0) {
            double D = st->lo[i] - c, disc = w * w + 2.0 * al * D;
            if (disc >= 0.0) s = D >= 0.0 ? 0.0 : 2.0 * D / (w - sqrt(disc));
            dir[i] = -1;
        }
        s_of[i] = s;
        if (s < s_min) s_min = s;
    }
    if (!(s_min < r)) return 0;
    /* instants of flanks in phase (seed 004's planets in pairs) are one boundary, not two */
    double tol = s_min + 1e-9 * r;
    int count = 0;
    for (int i = 0; i < st->count; i++)
        if (s_of[i] <= tol && s_of[i] < r) {
            which[count] = i;
            sdir[count++] = dir[i];
        }
    *s_out = s_min;
    return count;
}

/* Flank i's clock has reached the instant ahead (dir 1) or behind (-1): its next level and bracket. */
static void cross_instant(const gm_arrays_t *d, substep_t *st, int i, int dir) {
    int table = st->table[i], nm = d->NJ[table] / 2, j = st->jlo[i];
    if (dir > 0) {
        j = j + 1 == nm ? 0 : j + 1;
        int jn = j + 1 == nm ? 0 : j + 1;
        double gap = jump_mid(d, table, jn) - jump_mid(d, table, j);
        if (gap <= 0.0) gap += 1.0;
        st->lo[i] = st->hi[i];
        st->hi[i] = st->lo[i] + gap;
        st->ks[st->slot[i]] = d->JT[table][2 * j + 1][1];
    } else {
        int jp = j == 0 ? nm - 1 : j - 1;
        double gap = jump_mid(d, table, j) - jump_mid(d, table, jp);
        if (gap <= 0.0) gap += 1.0;
        st->hi[i] = st->lo[i];
        st->lo[i] = st->hi[i] - gap;
        st->ks[st->slot[i]] = d->JT[table][2 * j][1];   /* the level before jump j */
        j = jp;
    }
    st->jlo[i] = j;
}

/* -- mesh-cycle bookkeeping and interval statistics (aux layout: gm_model.h) ------------------ */

static void track_maxima(double *aux, const double *q, const double *rec, const double *P, int n, double *summary) {
    int n2 = 2 * n;
    double cyc = floor(P[P_ZS] * (q[8] - q[2]) * INV_TWO_PI);
    if (cyc != aux[0]) {
        if (!isnan(aux[0])) {
            gm_summary_cycle(summary, n, aux[0], aux + 1);
            for (int i = 0; i < n2; i++) aux[1 + n2 + i] = aux[1 + i];
            aux[1 + 3 * n2] = 1.0;
        }
        for (int i = 0; i < n2; i++) aux[1 + i] = 0.0;
        aux[0] = cyc;
    }
    int off = P[P_LOADED_B] > 0.0 ? n : 0;   /* flank B loaded: its forces follow flank A's in rec */
    for (int k = 0; k < n; k++) {
        double fs = rec[off + k], fr = rec[2 * n + off + k];
        if (fs > aux[1 + k]) aux[1 + k] = fs;
        if (fr > aux[1 + n + k]) aux[1 + n + k] = fr;
        if (fs > aux[1 + 2 * n2 + k]) aux[1 + 2 * n2 + k] = fs;
        if (fr > aux[1 + 2 * n2 + n + k]) aux[1 + 2 * n2 + n + k] = fr;
    }
}

/* Fold jump hits into aux (hits already folded have mesh_of < 0): mode 1 those of the cycle the
 * bookkeeping is in (called before the end sample's track_maxima, which may start a new cycle),
 * mode 0 all the others (after it), mode 2 the others into the per-call maxima and the interval
 * minimum only (an RK4 call's last step: its end sample starts the next call's bookkeeping). */
static void fold_jumps(double *aux, int n, int hits, int *mesh_of, const double *force, const double *cycle,
                       int mode) {
    int n2 = 2 * n;
    double *fmin = aux + 3 + 6 * n + AUX_F_MIN * n2;
    for (int i = 0; i < hits; i++) {
        int e = mesh_of[i];
        if (e < 0 || (mode == 1 && cycle[i] != aux[0])) continue;
        if (mode != 2 && force[i] > aux[1 + e]) aux[1 + e] = force[i];
        if (force[i] > aux[1 + 2 * n2 + e]) aux[1 + 2 * n2 + e] = force[i];
        if (force[i] < fmin[e]) fmin[e] = force[i];
        mesh_of[i] = -1;
    }
}

/* Add one sample of weight w [s] (trapezoidal rule over the call's internal grid). */
static void track_stats(double *aux, const double *rec, const double *P, int n, double w) {
    int n2 = 2 * n, base = 3 + 6 * n;
    int loaded_b = P[P_LOADED_B] > 0.0;
    double *fmin = aux + base + AUX_F_MIN * n2, *fmean = aux + base + AUX_F_MEAN * n2;
    double *fms = aux + base + AUX_F_MS * n2, *tmin = aux + base + AUX_TE_MIN * n2;
    double *tmax = aux + base + AUX_TE_MAX * n2, *tmean = aux + base + AUX_TE_MEAN * n2;
    double *tms = aux + base + AUX_TE_MS * n2;
    for (int i = 0; i < n2; i++) {
        int k = i % n, ring = i >= n;
        double f = rec[(ring ? 2 * n : 0) + (loaded_b ? n : 0) + k];
        double te = loaded_b ? -rec[(ring ? 7 : 5) * n + k] : rec[(ring ? 6 : 4) * n + k];
        if (f < fmin[i]) fmin[i] = f;
        fmean[i] += w * f;
        fms[i] += w * f * f;
        if (te < tmin[i]) tmin[i] = te;
        if (te > tmax[i]) tmax[i] = te;
        tmean[i] += w * te;
        tms[i] += w * te * te;
    }
}

/* Sample i of n_steps (time i h into the call): hand the oversampled times it closes their values. */
static void oversample(gm_oversample *os, int i, int n_steps, const double *rec, const double *P, int n) {
    if (!os) return;
    int n2 = 2 * n, loaded_b = P[P_LOADED_B] > 0.0;
    double *cur = os->prev + n2;   /* scratch after prev */
    for (int j = 0; j < n2; j++) cur[j] = rec[(j >= n ? 2 * n : 0) + (loaded_b ? n : 0) + j % n];
    if (i > 0) {
        for (int k = 1; k <= os->M; k++) {
            double s = (double)k * n_steps / os->M;     /* the sample's time in steps */
            if (s > i || s <= i - 1) continue;
            double w = s - (i - 1);
            for (int j = 0; j < n2; j++) os->out[j * os->M + k - 1] = os->prev[j] + w * (cur[j] - os->prev[j]);
        }
    }
    memcpy(os->prev, cur, sizeof(double) * n2);
}

/* The envelopes of one sample (aux at GM_AUX_ENV, gm_model.h): the largest squared planet bearing
 * force, the other flank's largest and smallest force, the compound sun-to-carrier TE's extremes. */
static void track_envelopes(double *aux, const double *q, const double *rec, const double *P, int n) {
    double *e = aux + GM_AUX_ENV(n), *bmax = e + n, *bmin = e + 3 * n;
    const double *br = rec + 8 * n, *bt = rec + 9 * n;
    const double *back = rec + (P[P_LOADED_B] > 0.0 ? 0 : n);   /* the other flank's forces: sun, ring + 2n */
    for (int k = 0; k < n; k++) {
        double sq = br[k] * br[k] + bt[k] * bt[k];
        e[k] = sq > e[k] ? sq : e[k];
    }
    for (int k = 0; k < n; k++) {
        double fs = back[k], fr = back[2 * n + k];
        bmax[k] = fs > bmax[k] ? fs : bmax[k];
        bmin[k] = fs < bmin[k] ? fs : bmin[k];
        bmax[n + k] = fr > bmax[n + k] ? fr : bmax[n + k];
        bmin[n + k] = fr < bmin[n + k] ? fr : bmin[n + k];
    }
    double te = P[P_RBS] * (q[8] - (1.0 + P[P_ZR] / P[P_ZS]) * q[2]);
    if (te < e[5 * n]) e[5 * n] = te;
    if (te > e[5 * n + 1]) e[5 * n + 1] = te;
}

static void stats_begin(double *aux, int n) {
    int n2 = 2 * n, base = 3 + 6 * n;
    double *e = aux + GM_AUX_ENV(n);
    for (int i = 0; i < n; i++) e[i] = -INFINITY;
    for (int i = 0; i < n2; i++) {
        e[n + i] = -INFINITY;
        e[3 * n + i] = INFINITY;
    }
    e[5 * n] = INFINITY;
    e[5 * n + 1] = -INFINITY;
    aux[2 + 6 * n] = 0.0;
    for (int i = 0; i < n2; i++) {
        aux[base + AUX_F_MIN * n2 + i] = INFINITY;
        aux[base + AUX_F_MEAN * n2 + i] = 0.0;
        aux[base + AUX_F_MS * n2 + i] = 0.0;
        aux[base + AUX_TE_MIN * n2 + i] = INFINITY;
        aux[base + AUX_TE_MAX * n2 + i] = -INFINITY;
        aux[base + AUX_TE_MEAN * n2 + i] = 0.0;
        aux[base + AUX_TE_MS * n2 + i] = 0.0;
    }
}

static void stats_end(double *aux, int n, double T) {
    int n2 = 2 * n, base = 3 + 6 * n;
    aux[2 + 6 * n] = T;
    for (int b = AUX_F_MEAN; b <= AUX_TE_MS; b++) {
        if (b != AUX_F_MEAN && b != AUX_F_MS && b != AUX_TE_MEAN && b != AUX_TE_MS) continue;
        for (int i = 0; i < n2; i++) aux[base + b * n2 + i] /= T;
    }
}

static void write_row(double *r, double t, const double *q, const double *v, const double *a, const double *rec,
                      int nq, int n_rec) {
    r[0] = t;
    for (int i = 0; i < nq; i++) {
        r[1 + i] = q[i];
        r[1 + nq + i] = v[i];
        r[1 + 2 * nq + i] = a[i];
    }
    memcpy(r + 1 + 3 * nq, rec, sizeof(double) * n_rec);
}

/* Append a step's instant forces (times from the step start t and the fractions th) to the log. */
static void log_hits(gm_instants *log, int hits, const int *mesh_of, const double *force, const double *clock,
                     const double *time) {
    if (!log) return;
    for (int i = 0; i < hits; i++, log->count++) {
        if (log->count >= log->cap) continue;
        double *e = log->buf + 4 * (size_t)log->count;
        e[0] = time[i];
        e[1] = clock[i];
        e[2] = mesh_of[i];
        e[3] = force[i];
    }
}

/* The integrators' scratch, the elastic ring's Verlet coefficients (gm_ring.h: the modes' coupling
 * and two sets of step coefficients, used from inside the scratch on), then Verlet's resume cache
 * (verlet_cache) after both. */
#define RING_WORK_SIZE(d) ((d)->xr ? (size_t)(1 + 2 * GMR_NC) * (d)->xr->ne : 0)
#define VERLET_CACHE_AT(d) ((size_t)(11 * (d)->nq + gm_rec_size(d) + 8) + RING_WORK_SIZE(d))
#define VERLET_CACHE_SIZE(d) ((size_t)(2 + 4 * (d)->nq + 3 + GM_NU + 2 * (d)->n + gm_rec_size(d)))

size_t gm_work_size(const gm_arrays_t *d) {
    return VERLET_CACHE_AT(d) + VERLET_CACHE_SIZE(d);
}

static int row_width(const gm_arrays_t *d) { return 1 + 3 * d->nq + gm_rec_size(d); }

int gm_integrate_rk4(const gm_arrays_t *d, double *q, double *v, double *tref, double t0, double h, int n_steps,
                     const double *U, double *out, int cap, int every, double *aux, double *work, gm_oversample *os,
                     gm_instants *log, double *summary) {
    const int nq = d->nq, n = d->n, n_rec = gm_rec_size(d);
    double *a1 = work, *a2 = a1 + nq, *a3 = a2 + nq, *a4 = a3 + nq, *qs = a4 + nq, *vs = qs + nq, *v23 = vs + nq;
    double *rec = v23 + nq, ts[3];
    double *q0 = rec + n_rec, *v0 = q0 + nq;
    int rows = 0, width = row_width(d), jumps = gm_has_jumps(d), hits = 0;
    int mesh_of[JUMP_CAP];
    double f_hit[JUMP_CAP], cyc[JUMP_CAP];
    stats_begin(aux, n);
    aux[GM_AUX_VP(n)] = 0.0;   /* RK4 restarts from the true velocities: nothing to continue */
    for (int step = 0; step < n_steps; step++) {
        int want = out != NULL && (step % every) == 0 && rows < cap;
        gm_evaluate(d, q, v, tref, U, a1, rec, want);
        track_maxima(aux, q, rec, d->P, n, summary);
        if (hits) fold_jumps(aux, n, hits, mesh_of, f_hit, cyc, 0);   /* the last step's, of a new cycle */
        if (jumps) {
            memcpy(q0, q, sizeof(double) * nq);
            memcpy(v0, v, sizeof(double) * nq);
        }
        track_stats(aux, rec, d->P, n, step == 0 ? 0.5 * h : h);
        track_envelopes(aux, q, rec, d->P, n);
        gm_summary_sample(summary, d, t0 + step * h, q, v, tref, U, rec, step == 0);
        oversample(os, step, n_steps, rec, d->P, n);
        if (want) write_row(out + (size_t)rows++ * width, t0 + step * h, q, v, a1, rec, nq, n_rec);
        double hh = 0.5 * h;
        for (int i = 0; i < nq; i++) {
            qs[i] = q[i] + hh * v[i];
            vs[i] = v[i] + hh * a1[i];
        }
        for (int j = 0; j < 3; j++) ts[j] = tref[j] + hh * U[U_SPEED + j];
        gm_evaluate(d, qs, vs, ts, U, a2, rec, 0);
        for (int i = 0; i < nq; i++) {
            double q2 = vs[i];
            qs[i] = q[i] + hh * q2;
            vs[i] = v[i] + hh * a2[i];
            a4[i] = q2;   /* keep v2 */
        }
        gm_evaluate(d, qs, vs, ts, U, a3, rec, 0);
        for (int i = 0; i < nq; i++) {
            double v3 = vs[i];
            qs[i] = q[i] + h * v3;
            vs[i] = v[i] + h * a3[i];
            a4[i] = a4[i] + v3;   /* v2 + v3 */
        }
        for (int j = 0; j < 3; j++) ts[j] = tref[j] + h * U[U_SPEED + j];
        for (int i = 0; i < nq; i++) v23[i] = a4[i];
        gm_evaluate(d, qs, vs, ts, U, a4, rec, 0);
        int ok = 1;
        for (int i = 0; i < nq; i++) {
            q[i] = q[i] + (h / 6.0) * (v[i] + 2.0 * v23[i] + vs[i]);
            v[i] = v[i] + (h / 6.0) * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            if (!(isfinite(q[i]) && isfinite(v[i]))) ok = 0;
        }
        for (int j = 0; j < 3; j++) tref[j] = tref[j] + h * U[U_SPEED + j];
        if (!ok) return -(step + 1);
        if (jumps) {
            double clk[JUMP_CAP], tt[JUMP_CAP];
            hits = jump_extremes(d, q0, v0, q, v, h, mesh_of, f_hit, cyc, JUMP_CAP, v0 + nq, clk, tt);
            for (int i = 0; i < hits; i++) tt[i] = t0 + (step + tt[i]) * h;
            log_hits(log, hits, mesh_of, f_hit, clk, tt);
            gm_summary_hits(summary, n, hits, mesh_of, f_hit, tt);
            fold_jumps(aux, n, hits, mesh_of, f_hit, cyc, 1);
        }
    }
    /* the interval's end sample (statistics only: the maxima keep the former kernel's rule) */
    gm_evaluate(d, q, v, tref, U, a1, rec, 0);
    if (hits) fold_jumps(aux, n, hits, mesh_of, f_hit, cyc, 2);
    track_stats(aux, rec, d->P, n, 0.5 * h);
    track_envelopes(aux, q, rec, d->P, n);
    gm_summary_sample(summary, d, t0 + n_steps * h, q, v, tref, U, rec, 0);
    oversample(os, n_steps, n_steps, rec, d->P, n);
    stats_end(aux, n, n_steps * h);
    return rows;
}

/* A resumed call opens with an evaluation at (q, the saved predicted velocities, tref, U, a stepped
 * wave's flank levels): exactly the previous call's closing one when none of these has changed
 * (held inputs, no state set in between).  The cache beside the scratch keeps that evaluation's
 * arguments, its a and its rec (a stepped wave's before gm_sample_forces), so such a call skips it
 * and reads the same bits.  Layout: valid flag, q, v, tref, U, ks (2 N; smooth waves: unused),
 * outputs_always, a, rec. */
typedef struct {
    double *valid, *q, *v, *tref, *U, *ks, *flag, *a, *rec;
} verlet_cache;

static verlet_cache verlet_cache_at(const gm_arrays_t *d, double *work) {
    verlet_cache c;
    c.valid = work + VERLET_CACHE_AT(d);
    c.q = c.valid + 1;
    c.v = c.q + d->nq;
    c.tref = c.v + d->nq;
    c.U = c.tref + 3;
    c.ks = c.U + GM_NU;
    c.flag = c.ks + 2 * d->n;
    c.a = c.flag + 1;
    c.rec = c.a + d->nq;
    return c;
}

/* The mark of Verlet's tail (aux GM_AUX_VP): a number in [1, 2) drawn from the bits of the (q, v) a
 * call closed with, so that the next call resumes only from the state the tail belongs to.  A state
 * set from outside (gm_set_state with other q or v: the Simulator's set_state, an FMU's state set
 * from a host) carries a stale tail whose mark no longer matches, and its call restarts from the
 * true velocities; a state restored with its aux (gm_get_state / gm_set_state, fmi2SetFMUstate)
 * keeps the tail valid.  Word-wise FNV-1a in four interleaved lanes (a chain of multiplies is the
 * cost: four run side by side), folded into one and mixed; each step is a bijection of its lane, so
 * a change of any one value changes the 64-bit hash, and the 52 bits kept miss it with a chance of
 * 2^-52. */
static double tail_mark(const double *q, const double *v, int nq) {
    const uint64_t prime = 0x100000001b3u;
    uint64_t lane[4] = {0xcbf29ce484222325u, 0x84222325cbf29ce4u, 0x9e3779b97f4a7c15u, 0xbf58476d1ce4e5b9u};
    for (int k = 0; k < 2; k++) {
        const double *x = k ? v : q;
        for (int i = 0; i < nq; i++) {
            uint64_t w;
            memcpy(&w, x + i, sizeof w);
            lane[i & 3] = (lane[i & 3] ^ w) * prime;
        }
    }
    uint64_t hsh = 0xcbf29ce484222325u;
    for (int j = 0; j < 4; j++) hsh = (hsh ^ lane[j]) * prime;
    hsh ^= hsh >> 29;   /* the high bits (kept below) from every word's low bits too */
    hsh *= 0xbf58476d1ce4e5b9u;
    hsh ^= hsh >> 32;
    return 1.0 + (double)(hsh >> 12) * 0x1p-52;
}

int gm_integrate_verlet(const gm_arrays_t *d, double *q, double *v, double *tref, double t0, double h, int n_steps,
                        const double *U, double *out, int cap, int every, double *aux, double *work,
                        gm_oversample *os, gm_instants *log, double *summary) {
    const int nq = d->nq, n = d->n, n_rec = gm_rec_size(d);
    double *a = work, *vp = a + nq, *rec = vp + nq;
    int rows = 0, width = row_width(d), jumps = gm_has_jumps(d);
    int mesh_of[JUMP_CAP];
    double f_hit[JUMP_CAP], cyc[JUMP_CAP];
    double hh = 0.5 * h;
    /* Elastic ring: its modes' own oscillators taken exactly (gm_ring.h gmr_flow_coeffs), the
     * planar coordinates (the first nqa) as before; g the modes' coupling accelerations, cf_h the
     * coefficients of a whole step, cf_s of a sub-step. */
    const gmr_arrays_t *xr = d->xr;
    const int nqa = xr ? xr->nqp : nq;
    /* a flexible housing's modes after the ring's (gm_model.c) take plain Verlet as the first nqa:
     * coordinates nq_tail .. nq - 1 (none without it) */
    const int nq_tail = xr ? xr->nqp + xr->ne : nq;
    double *g = rec + n_rec, *cf_h = xr ? g + xr->ne : NULL, *cf_s = xr ? cf_h + GMR_NC * xr->ne : NULL;
    if (xr) gmr_flow_coeffs(xr, h, cf_h);
    /* A stepped wave's flanks, their levels and the instants around them (see above); ks stays
     * NULL for smooth waves, whose path is the former one. */
    substep_t st;
    const double *ks = NULL;
    if (jumps) {
        substep_init(d, q, &st);
        ks = st.ks;
    }
    /* A call continues the previous call's step sequence, smooth and stepped waves alike: its first
     * acceleration at the velocities the last step used (the predicted ones), as a step inside a
     * call would.  The true velocities differ there by h (a_n+1 - a_n) / 2 (the dampers' forces by
     * c h (a_n+1 - a_n) / 2), so restarting from them made the run depend on where the calls cut
     * it.  Rows read the true velocities; a stepped wave's statistics too (gm_sample_forces), a
     * smooth wave's the step's closing evaluation, as inside a call.  The tail is used only with
     * the state it was written with (tail_mark); the first call of a run has none. */
    double *tail = aux + GM_AUX_VP(n);
    int resume = tail[0] > 0.0 && tail[0] == tail_mark(q, v, nq);
    const double *v_start = resume ? tail + 1 : v;
    if (resume && d->x3) {
        /* 3-D: the planar velocities in the tail, the out-of-plane ones (and an elastic ring's modal
         * ones after them) after the planar aux */
        memcpy(vp, tail + 1, sizeof(double) * d->x3->nqp);
        memcpy(vp + d->x3->nqp, aux + GM_AUX_WIDTH(n), sizeof(double) * (nq - d->x3->nqp));
        v_start = vp;
    } else if (resume && d->xr) {
        /* elastic ring: the same, its modal velocities (and a flexible housing's after them) after
         * the planar aux */
        memcpy(vp, tail + 1, sizeof(double) * d->xr->nqp);
        memcpy(vp + d->xr->nqp, aux + GM_AUX_WIDTH(n), sizeof(double) * (nq - d->xr->nqp));
        v_start = vp;
    } else if (resume && d->xh) {
        /* flexible housing: the same, its modal velocities after the planar aux */
        memcpy(vp, tail + 1, sizeof(double) * d->xh->nqp);
        memcpy(vp + d->xh->nqp, aux + GM_AUX_WIDTH(n), sizeof(double) * d->xh->ne);
        v_start = vp;
    }
    stats_begin(aux, n);
    verlet_cache cache = verlet_cache_at(d, work);
    double out3_flag = d->x3 && d->x3->outputs_always ? 1.0 : 0.0;
    size_t nqb = sizeof(double) * nq;
    /* (not with the elastic ring: its closing acceleration is split into the modes' coupling) */
    if (resume && !xr && cache.valid[0] == 1.0 && !memcmp(cache.q, q, nqb) && !memcmp(cache.v, v_start, nqb) &&
        !memcmp(cache.tref, tref, sizeof(double) * 3) && !memcmp(cache.U, U, sizeof(double) * GM_NU) &&
        (!ks || !memcmp(cache.ks, ks, sizeof(double) * 2 * n)) && cache.flag[0] == out3_flag) {
        memcpy(a, cache.a, nqb);
        memcpy(rec, cache.rec, sizeof(double) * n_rec);
    } else {
        /* a resumed call's opening evaluation is the previous closing one (no outputs: its first
         * row evaluates at the true velocities, as a row inside a call does) */
        evaluate(d, q, v_start, tref, U, a, rec, out != NULL && every <= n_steps && !jumps && !resume, ks);
    }
    cache.valid[0] = 0.0;
    if (xr) gmr_coupling(xr, q, a, g);
    if (jumps) gm_sample_forces(d, q, v, rec, h);
    track_maxima(aux, q, rec, d->P, n, summary);
    track_stats(aux, rec, d->P, n, hh);
    track_envelopes(aux, q, rec, d->P, n);
    gm_summary_sample(summary, d, t0, q, v, tref, U, rec, 1);
    oversample(os, 0, n_steps, rec, d->P, n);
    for (int step = 0; step < n_steps; step++) {
        if (out != NULL && (step % every) == 0 && rows < cap) {
            /* the row needs rec at (q, v); a stepped wave's, forces and accelerations alike, as
             * step samples (gm_evaluate_sampled) */
            if (jumps) {
                gm_evaluate_sampled(d, q, v, tref, U, vp, rec, h);
                write_row(out + (size_t)rows++ * width, t0 + step * h, q, v, vp, rec, nq, n_rec);
            } else {
                if (step > 0 || resume) evaluate(d, q, v, tref, U, vp, rec, 1, NULL);
                write_row(out + (size_t)rows++ * width, t0 + step * h, q, v, a, rec, nq, n_rec);
            }
        }
        int ok = 1, hits = 0;
        if (!jumps) {
            for (int i = 0; i < nqa; i++) {
                double vh = v[i] + hh * a[i];
                vp[i] = v[i] + h * a[i];
                v[i] = vh;
                q[i] = q[i] + h * vh;
            }
            for (int i = nq_tail; i < nq; i++) {
                double vh = v[i] + hh * a[i];
                vp[i] = v[i] + h * a[i];
                v[i] = vh;
                q[i] = q[i] + h * vh;
            }
            if (xr) gmr_flow_open(xr, cf_h, g, q, v, vp);
            for (int j = 0; j < 3; j++) tref[j] = tref[j] + h * U[U_SPEED + j];
            evaluate(d, q, vp, tref, U, a, rec, 0, NULL);
            if (xr) {
                gmr_coupling(xr, q, a, g);
                gmr_flow_close(xr, cf_h, g, v);
            }
            for (int i = 0; i < nq; i++) {
                if (i < nqa || i >= nq_tail) v[i] = v[i] + hh * a[i];
                if (!(isfinite(q[i]) && isfinite(v[i]))) ok = 0;
            }
        } else {
            /* sub-steps ending on each switching instant inside the step, the last at its end */
            double r = h, clk[JUMP_CAP], tt[JUMP_CAP];
            for (int boundaries = 0;; boundaries++) {
                int which[SUB_CAP];
                double dirs[SUB_CAP], s = r;
                int crossing = boundaries < 8 * n ? next_instant(d, &st, q, v, a, r, &s, which, dirs) : 0;
                double hs = crossing ? s : r, hhs = 0.5 * hs;
                const double *cf = cf_h;
                if (xr && hs != h) {
                    gmr_flow_coeffs(xr, hs, cf_s);
                    cf = cf_s;
                }
                for (int i = 0; i < nqa; i++) {
                    double vh = v[i] + hhs * a[i];
                    vp[i] = v[i] + hs * a[i];
                    v[i] = vh;
                    q[i] = q[i] + hs * vh;
                }
                for (int i = nq_tail; i < nq; i++) {
                    double vh = v[i] + hhs * a[i];
                    vp[i] = v[i] + hs * a[i];
                    v[i] = vh;
                    q[i] = q[i] + hs * vh;
                }
                if (xr) gmr_flow_open(xr, cf, g, q, v, vp);
                for (int j = 0; j < 3; j++) tref[j] = tref[j] + hs * U[U_SPEED + j];
                evaluate(d, q, vp, tref, U, a, rec, 0, ks);   /* the closing kick: the old levels */
                if (xr) {
                    gmr_coupling(xr, q, a, g);
                    gmr_flow_close(xr, cf, g, v);
                }
                for (int i = 0; i < nqa; i++) v[i] = v[i] + hhs * a[i];
                for (int i = nq_tail; i < nq; i++) v[i] = v[i] + hhs * a[i];
                if (!crossing) break;
                /* the switching flanks' forces on both sides of the instant, exact: the closing
                 * evaluation's (moved to the true velocities) and the opening one's */
                double clock = d->P[P_ZS] * (q[8] - q[2]) * INV_TWO_PI, tb = t0 + step * h + (h - r + hs);
                int fcol = d->P[P_LOADED_B] > 0.0 ? n : 0;
                loaded_forces_at(d, q, v, vp, rec, ks);
                for (int side = 0; side < 2; side++) {
                    if (side == 1) {
                        for (int c = 0; c < crossing; c++) cross_instant(d, &st, which[c], (int)dirs[c]);
                        /* the next sub-step opens with the new levels, at the true velocities */
                        evaluate(d, q, v, tref, U, a, rec, 0, ks);
                        if (xr) gmr_coupling(xr, q, a, g);
                    }
                    for (int c = 0; c < crossing && hits < JUMP_CAP; c++) {
                        int slot = st.slot[which[c]], mesh = slot / n, k = slot % n;
                        mesh_of[hits] = slot;
                        f_hit[hits] = rec[2 * mesh * n + fcol + k];
                        cyc[hits] = floor(clock);
                        clk[hits] = clock;
                        tt[hits++] = tb;
                    }
                }
                r -= hs;
            }
            log_hits(log, hits, mesh_of, f_hit, clk, tt);
            gm_summary_hits(summary, n, hits, mesh_of, f_hit, tt);
            for (int i = 0; i < nq; i++)
                if (!(isfinite(q[i]) && isfinite(v[i]))) ok = 0;
        }
        /* the statistics read the step's end at its true velocity; the instants' forces (the
         * sub-steps' boundaries) go into the cycle of each instant */
        if (jumps && ok) {
            if (step == n_steps - 1) memcpy(cache.rec, rec, sizeof(double) * n_rec);   /* the closing rec */
            gm_sample_forces(d, q, v, rec, h);
            fold_jumps(aux, n, hits, mesh_of, f_hit, cyc, 1);
        }
        track_maxima(aux, q, rec, d->P, n, summary);
        if (hits) fold_jumps(aux, n, hits, mesh_of, f_hit, cyc, 0);
        track_stats(aux, rec, d->P, n, step == n_steps - 1 ? hh : h);
        track_envelopes(aux, q, rec, d->P, n);
        if (ok) gm_summary_sample(summary, d, t0 + (step + 1) * h, q, v, tref, U, rec, 0);
        oversample(os, step + 1, n_steps, rec, d->P, n);
        if (!ok) return -(step + 1);
    }
    if (n_steps > 0) {
        tail[0] = tail_mark(q, v, nq);
        /* the closing evaluation's arguments, a and (a smooth wave's: a stepped wave's is kept above)
         * its rec for the next call */
        memcpy(cache.q, q, nqb);
        memcpy(cache.v, vp, nqb);
        memcpy(cache.tref, tref, sizeof(double) * 3);
        memcpy(cache.U, U, sizeof(double) * GM_NU);
        if (ks) memcpy(cache.ks, ks, sizeof(double) * 2 * n);
        if (!jumps) memcpy(cache.rec, rec, sizeof(double) * n_rec);
        cache.flag[0] = out3_flag;
        memcpy(cache.a, a, nqb);
        cache.valid[0] = 1.0;
        if (d->x3) {
            memcpy(tail + 1, vp, sizeof(double) * d->x3->nqp);
            memcpy(aux + GM_AUX_WIDTH(n), vp + d->x3->nqp, sizeof(double) * (nq - d->x3->nqp));
        } else if (d->xr) {
            memcpy(tail + 1, vp, sizeof(double) * d->xr->nqp);
            memcpy(aux + GM_AUX_WIDTH(n), vp + d->xr->nqp, sizeof(double) * (nq - d->xr->nqp));
        } else if (d->xh) {
            memcpy(tail + 1, vp, sizeof(double) * d->xh->nqp);
            memcpy(aux + GM_AUX_WIDTH(n), vp + d->xh->nqp, sizeof(double) * d->xh->ne);
        } else {
            memcpy(tail + 1, vp, sizeof(double) * nq);
        }
    }
    stats_end(aux, n, n_steps * h);
    return rows;
}

/* -- the kernel on caller-owned plain arrays (the tests hold it to the numpy twin with these) -- */

gm_arrays_t gm_plain_arrays(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                            const double *ET, const int *MODE) {
    gm_arrays_t d;
    d.n = n;
    d.nq = 3 * (n + 3);
    d.m = m;
    memcpy(d.P, P, sizeof(d.P));
    memcpy(d.C, C, sizeof(d.C));
    d.PL = (double *)PL;
    d.KT = (double *)KT;
    d.ET = (double *)ET;
    memcpy(d.MODE, MODE, sizeof(d.MODE));
    memset(d.NJ, 0, sizeof(d.NJ));   /* plain arrays carry no switching instants */
    d.x3 = NULL;                     /* nor the 3-D model */
    d.xr = NULL;                     /* nor the elastic ring */
    d.xh = NULL;                     /* nor the flexible housing */
    return d;
}

/* Accelerations and the recorded values of one state (rec: 10 n + 7 values). */
GM_API void gm_kernel_evaluate(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                               const double *ET, const int *MODE, const double *q, const double *v, const double *tref,
                               const double *U, double *a, double *rec) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    gm_evaluate(&d, q, v, tref, U, a, rec, 1);
}

/* gm_kernel_evaluate at K states in one call (the harmonic balance's time samples): row k of Q, V
 * (K x nq), TREF (K x 3) and U (K x GM_NU, or one row for all when u_stride is 0) gives row k of
 * A (K x nq) and, when REC is not NULL, of REC (K x (10 n + 7)). */
GM_API void gm_kernel_evaluate_batch(int n, int m, const double *P, const double *C, const double *PL,
                                     const double *KT, const double *ET, const int *MODE, int K, const double *Q,
                                     const double *V, const double *TREF, const double *U, int u_stride, double *A,
                                     double *REC) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    int nq = d.nq, n_rec = GM_R_PER_PLANET * n + GM_N_R_SCALARS;
    double scratch[GM_R_PER_PLANET * GM_MAX_PLANETS + GM_N_R_SCALARS];
    for (int k = 0; k < K; k++) {
        double *rec = REC ? REC + (size_t)k * n_rec : scratch;
        evaluate(&d, Q + (size_t)k * nq, V + (size_t)k * nq, TREF + (size_t)k * 3, U + (size_t)k * u_stride,
                 A + (size_t)k * nq, rec, REC != NULL, NULL);
    }
}

/* n_steps of h from state = (q, v, tref) in place, aux (GM_AUX_WIDTH(n)) updated; rows as gm_advance
 * (out NULL: none).  Returns rows written or -(step + 1) for a non-finite state. */
GM_API int gm_kernel_integrate(int integrator, int n, int m, const double *P, const double *C, const double *PL,
                               const double *KT, const double *ET, const int *MODE, double *state, double t0, double h,
                               int n_steps, const double *U, double *out, int cap, int every, double *aux, double *work) {
    gm_arrays_t d = gm_plain_arrays(n, m, P, C, PL, KT, ET, MODE);
    int nq = d.nq;
    return integrator == GM_VERLET
               ? gm_integrate_verlet(&d, state, state + nq, state + 2 * nq, t0, h, n_steps, U, out, cap, every, aux, work,
                                     NULL, NULL, NULL)
               : gm_integrate_rk4(&d, state, state + nq, state + 2 * nq, t0, h, n_steps, U, out, cap, every, aux, work,
                                  NULL, NULL, NULL);
}

GM_API int gm_kernel_work_size(int n) {
    gm_arrays_t d;
    d.n = n;
    d.nq = 3 * (n + 3);
    d.x3 = NULL;
    d.xr = NULL;
    d.xh = NULL;
    return (int)gm_work_size(&d);
}
