/* gm_housing_build.h -- the flexible housing's arrays (gm_internal.h gmh_arrays_t) from the gear
 * set's housing block, checked (Python wrote it; an FMU may carry it from another version).
 * Included by gm_model.c only (a header, as gm_ring_build.h: every build that lists the model's
 * sources compiles it without a change there). */
#ifndef GM_HOUSING_BUILD_H
#define GM_HOUSING_BUILD_H

#include "gm_internal.h"

#include <stdlib.h>

static void gmh_free(gmh_arrays_t *xh) {
    free(xh->w2);
    xh->w2 = xh->cd = xh->phi = NULL;
}

/* nqp: the planar coordinates before the modal ones.  Returns 0, or 1 with a message. */
static int gmh_build(const gm_gearset *gs, gmh_arrays_t *xh, int nqp, char *err, size_t errlen) {
    const gm_housing *g = &gs->xh;
    /* the elastic ring runs on it (its modes before the housing's, nqp after them), planar and under the
     * 3-D model (gm_kernel.c evaluate_housing_ring, evaluate_3d_housing_ring), and so does the 3-D model
     * with the rigid ring (evaluate_3d_housing) */
    if (g->n_mode <= 0 || g->n_mode % GMH_MODE) {
        gm_put(err, errlen, "gear-set data: housing.modes: needs %d values per mode, got %d", GMH_MODE, g->n_mode);
        return 1;
    }
    int ne = g->n_mode / GMH_MODE;
    /* seats of six directions (3-D only): a second block of seat rows and the supports' blocks */
    const int six = g->n_mode3 > 0 || g->n_support3 > 0;
    if (six && !gs->x3.on) {
        gm_put(err, errlen, "gear-set data: housing.modes_3d: seats of six directions need the 3-D model (three_d.on 1)");
        return 1;
    }
    if (six && (g->n_mode3 != ne * GMH_MODE3 || g->n_support3 != 3 * GMH_SUPPORT3_MEMBER)) {
        gm_put(err, errlen, "gear-set data: housing.modes_3d: needs %d values per mode (%d modes: %d) and "
               "housing.support_3d %d values, got %d and %d", GMH_MODE3, ne, ne * GMH_MODE3, 3 * GMH_SUPPORT3_MEMBER,
               g->n_mode3, g->n_support3);
        return 1;
    }
    /* per-bolt seats (the elastic ring's bolts, each on a housing point of its own: x, y only) */
    const int nb = g->n_bolt > 0 ? g->n_bolt : 0;
    if (nb && (!gs->xr.on || gs->xr.n_support < 3 || nb != ne * 2 * gs->xr.n_support)) {
        gm_put(err, errlen, "gear-set data: housing.ring_bolts: per-bolt seats need the elastic ring on bolts "
               "and 2 values per bolt per mode (%d modes, %d bolts: %d), got %d", ne,
               gs->xr.on ? gs->xr.n_support : 0, ne * 2 * (gs->xr.on ? gs->xr.n_support : 0), nb);
        return 1;
    }
    xh->nqp = nqp;
    xh->ne = ne;
    /* one block: w2, cd, phi (9 per mode), then (gm_housing.h gmh_phi3, gmh_support3) the out-of-plane
     * rows (9 per mode) and the supports' blocks, zero for seats of three directions (never read then),
     * then (gmh_bolts) the per-bolt seats' rows */
    xh->w2 = calloc((size_t)ne * (11 + GMH_MODE3) + 3 * GMH_SUPPORT3_MEMBER + (size_t)nb, sizeof(double));
    if (!xh->w2) {
        gm_put(err, errlen, "gear model: out of memory");
        return 1;
    }
    xh->cd = xh->w2 + ne;
    xh->phi = xh->cd + ne;
    for (int b = 0; b < 3; b++) xh->seated[b] = xh->torsion[b] = 0;
    if (six) {
        double *phi3 = xh->phi + (size_t)9 * ne, *sup3 = phi3 + (size_t)GMH_MODE3 * ne;
        for (int i = 0; i < ne * GMH_MODE3; i++) {
            if (!isfinite(g->mode3[i])) {
                gm_put(err, errlen, "gear-set data: housing.modes_3d: value %d is not finite", i);
                return 1;
            }
            phi3[i] = g->mode3[i];
            if (g->mode3[i] != 0.0) xh->seated[(i % GMH_MODE3) / 3] |= GMH_SEATED_3D;
        }
        for (int i = 0; i < 3 * GMH_SUPPORT3_MEMBER; i++) {
            if (!isfinite(g->support3[i])) {
                gm_put(err, errlen, "gear-set data: housing.support_3d: value %d is not finite", i);
                return 1;
            }
            sup3[i] = g->support3[i];
        }
    }
    if (nb) {
        double *rows = xh->phi + (size_t)(9 + GMH_MODE3) * ne + 3 * GMH_SUPPORT3_MEMBER;
        for (int i = 0; i < nb; i++) {
            if (!isfinite(g->bolt[i])) {
                gm_put(err, errlen, "gear-set data: housing.ring_bolts: value %d is not finite", i);
                return 1;
            }
            rows[i] = g->bolt[i];
        }
        xh->seated[GM_RING] |= GMH_SEATED_BOLTS;
    }
    for (int j = 0; j < ne; j++) {
        const double *md = g->mode + (size_t)j * GMH_MODE;
        int ok = md[0] > 0.0 && isfinite(md[0]) && md[1] >= 0.0 && isfinite(md[1]);
        for (int i = 0; i < 9; i++) ok = ok && isfinite(md[2 + i]);
        if (!ok) {
            gm_put(err, errlen, "gear-set data: housing.modes: mode %d needs omega > 0, a damping coefficient >= 0 "
                   "and finite seat rows (omega %g, damping %g)", j, md[0], md[1]);
            return 1;
        }
        xh->w2[j] = md[0] * md[0];
        xh->cd[j] = md[1];
        for (int i = 0; i < 9; i++) {
            xh->phi[(size_t)9 * j + i] = md[2 + i];
            if (md[2 + i] != 0.0 && i % 3 < 2) xh->seated[i / 3] |= GMH_SEATED_XY;
        }
    }
    /* the elastic ring's one seat may move in z and tilt (its axial and tilting supports and its bolts'
     * out-of-plane springs against it: gm_kernel.c evaluate_3d_housing_ring); per-bolt seats carry each
     * bolt's x, y only, so a ring seat of six directions with them is refused */
    if (gs->xr.on && (xh->seated[GM_RING] & GMH_SEATED_3D) && (xh->seated[GM_RING] & GMH_SEATED_BOLTS)) {
        gm_put(err, errlen, "gear-set data: housing.modes_3d: on per-bolt seats (housing.ring_bolts) the elastic "
               "ring's seat moves in x, y, theta only (its z and tilt rows must be 0)");
        return 1;
    }
    if (xh->seated[GM_CARRIER] && gs->carrier_bearing_to_ring) {
        gm_put(err, errlen, "%s: housing.modes: a carrier seat, but the carrier bearing goes to the ring "
               "(carrier.bearing_to_ring 1), not to the housing", gs->origin);
        return 1;
    }
    return 0;
}

/* After the arrays (MODE known): a member's torsional spring turns with its seat when it has one
 * (held or speed-driven: MODE_COUPLED) and the seat has a theta row. */
static void gmh_finish(gmh_arrays_t *xh, const int *mode) {
    for (int b = 0; b < 3; b++) {
        xh->torsion[b] = 0;
        if (mode[b] != MODE_COUPLED) continue;
        for (int j = 0; j < xh->ne; j++)
            if (xh->phi[(size_t)9 * j + 3 * b + 2] != 0.0) xh->torsion[b] = 1;
    }
}

/* The step bound with a flexible housing: a seated member's bearing and torsional dampers are
 * sized by the member's own mass (2 zeta sqrt(k m)) and act on its seat too, whose modal mass may be
 * far smaller: a damping rate c / m_seat that the highest natural frequency knows nothing of (a
 * light seat under a stiff, damped support is overdamped).  Verlet's step with the damper at the
 * predicted velocity is stable for a damped oscillator up to h c = 0.83 (zeta = 0.5), 0.94 (1),
 * 1.0 (4 and above), and h omega = 1 holds up to zeta ~ 0.37 (the amplification matrix's spectral
 * radius, scanned over zeta), so the bound uses max(omega_max, rho(da/dv) / 0.7), rho the spectral
 * radius of the damping Jacobian of the mean linear model at its equilibrium (central
 * differences: a is linear in the rates of the translations and modes, quadratic at most in the
 * carrier's).  jac, work: nq*nq and nq*nq + nq; a_p, a_m: nq each; rec: gm_rec_size. */
static double gmh_step_omega(const gm_arrays_t *lin, double omega_max, const double *q, double *v, const double *tref,
                             const double *U, double *jac, double *work, double *a_p, double *a_m, double *rec) {
    const int nq = lin->nq;
    const double dv = 1e-3;   /* m/s, rad/s, modal rate: exact for a polynomial of degree 2 */
    for (int i = 0; i < nq; i++) {
        double vi = v[i];
        v[i] = vi + dv;
        gm_evaluate(lin, q, v, tref, U, a_p, rec, 0);
        v[i] = vi - dv;
        gm_evaluate(lin, q, v, tref, U, a_m, rec, 0);
        v[i] = vi;
        for (int r = 0; r < nq; r++) jac[(size_t)r * nq + i] = (a_p[r] - a_m[r]) / (2 * dv);
    }
    double rate = gm_spectral_radius(nq, jac, work);
    return isfinite(rate) ? fmax(omega_max, rate / 0.7) : omega_max;
}

#endif
