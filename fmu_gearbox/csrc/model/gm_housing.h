/* gm_housing.h -- the flexible housing's terms of the equations of motion (docs/housing.md, "Time
 * domain"), included by gm_kernel.c only (static inline: the kernel's hot path).
 *
 * The housing is linear (its own mass and stiffness, read by physics/superelement.py), so it
 * enters in its own free modes: one coordinate eta_j (unit modal mass, omega_j, modal damping
 * 2 zeta omega_j) each after the planar coordinates.  Its seats move with the modes,
 * s = sum_j phi_j eta_j (x, y, theta of the carrier's, ring's and sun's seat, housing axes); a seated
 * member's bearing acts on its motion relative to its seat, and the bearing's reaction loads the
 * modes through the same rows (phi_j . F): the coupling is symmetric, so the energy balance holds.
 */
#ifndef GM_HOUSING_H
#define GM_HOUSING_H

#include "gm_internal.h"
#include "gm_ring.h"       /* gmr_bolt_deflection */

/* Seats of six directions (gm_model.h housing.modes_3d, housing.support_3d): the out-of-plane rows
 * (GMH_MODE3 per mode: z, tilt_x, tilt_y of carrier, ring, sun) and the members' support blocks
 * follow phi in the arrays' one allocation (gm_housing_build.h). */
static inline const double *gmh_phi3(const gmh_arrays_t *xh) { return xh->phi + (size_t)9 * xh->ne; }
static inline const double *gmh_support3(const gmh_arrays_t *xh) {
    return xh->phi + (size_t)(9 + GMH_MODE3) * xh->ne;
}
/* Per-bolt seats (gm_model.h housing.ring_bolts): per mode, per bolt (h_r, h_t), after the supports' blocks. */
static inline const double *gmh_bolts(const gmh_arrays_t *xh) {
    return xh->phi + (size_t)(9 + GMH_MODE3) * xh->ne + 3 * GMH_SUPPORT3_MEMBER;
}
static inline int gmh_six(const gmh_arrays_t *xh) {
    return (xh->seated[0] | xh->seated[1] | xh->seated[2]) & GMH_SEATED_3D;
}

/* The seats' out-of-plane motion s3 (9: z, tilt_x, tilt_y of carrier, ring, sun, housing axes) and
 * its rate sv3. */
static inline void gmh_seats3(const gmh_arrays_t *xh, const double *eta, const double *etav, double *s3,
                              double *sv3) {
    const double *phi3 = gmh_phi3(xh);
    for (int i = 0; i < 9; i++) s3[i] = sv3[i] = 0.0;
    for (int j = 0; j < xh->ne; j++) {
        const double *p = phi3 + (size_t)GMH_MODE3 * j;
        for (int i = 0; i < 9; i++) {
            s3[i] += p[i] * eta[j];
            sv3[i] += p[i] * etav[j];
        }
    }
}

/* The seats' motion s (9: x, y, theta of carrier, ring, sun) and its rate sv from the modal
 * coordinates eta and their rates etav. */
static inline void gmh_seats(const gmh_arrays_t *xh, const double *eta, const double *etav, double *s, double *sv) {
    for (int i = 0; i < 9; i++) s[i] = sv[i] = 0.0;
    for (int j = 0; j < xh->ne; j++) {
        const double *p = xh->phi + (size_t)9 * j;
        for (int i = 0; i < 9; i++) {
            s[i] += p[i] * eta[j];
            sv[i] += p[i] * etav[j];
        }
    }
}

/* The 3-D model's view of a seat (gm_kernel.c evaluate_body, three_d 4): the seat's x, y (housing
 * axes, s; its rate sv) as a support zero in the carrier frame at the carrier's angle (cs, sn),
 * the frame turning at w_c: out[0..1] q0 = R(-phi_c) s, out[2..3] its carrier-frame rate
 * q0' = R(-phi_c) sv - w_c J q0 (J (x, y) = (-y, x)), out[4..5] R(-phi_c) sv, the seat's
 * housing-frame rate in carrier axes (the station bearings read rates in the housing frame). */
static inline void gmh_seat_in_carrier(const double *s, const double *sv, double cs, double sn, double w_c,
                                       double *out) {
    out[0] = cs * s[0] + sn * s[1];
    out[1] = -sn * s[0] + cs * s[1];
    out[4] = cs * sv[0] + sn * sv[1];
    out[5] = -sn * sv[0] + cs * sv[1];
    out[2] = out[4] + w_c * out[1];
    out[3] = out[5] - w_c * out[0];
}

/* A seat of six directions' z, tilts (s3) and rates (sv3, housing axes) as the member's own coordinates
 * (z, theta_1, theta_2: qs; rates qsv), its tilts in the carrier frame as gmh_seat_in_carrier. */
static inline void gmh_seat3_in_carrier(const double *s3, const double *sv3, double cs, double sn, double w_c,
                                        double *qs, double *qsv) {
    double t[6];
    gmh_seat_in_carrier(s3 + 1, sv3 + 1, cs, sn, w_c, t);
    qs[0] = s3[0];
    qs[1] = t[0];
    qs[2] = t[1];
    qsv[0] = sv3[0];
    qsv[1] = t[2];
    qsv[2] = t[3];
}

/* A seat of six directions under the 3-D model (gm_kernel.c evaluate_body, three_d 4): member b's
 * housing supports' block of the remainder, K and C over (z, theta_1, theta_2) (gmh_support3),
 * which x3_supports applied against ground, now against the seat.  s3, sv3: the seat's z, tilt_x,
 * tilt_y and rates (housing axes); the seat's tilts in the carrier frame at the carrier's angle
 * (cs, sn), the frame turning at w_c, as gmh_seat_in_carrier.  Every spring deflects by
 * q - qs, so the member gains K qs + C qs' (into f at its z, theta_1, theta_2: at[3]), the seat
 * takes K (q - qs) + C (v - qs') (its carrier-axes tilt moments turned to housing axes, into F3: z,
 * tilt_x, tilt_y); energy 0.5 (q - qs) K (q - qs) in place of 0.5 q K q, damper power
 * (v - qs') C (v - qs') in place of v C v. */
static inline void gmh_support_at_seat(const double *KC, const int *at, const double *s3, const double *sv3,
                                       double cs, double sn, double w_c, const double *q, const double *v,
                                       double *f, double *F3, double *pe, double *pd, int energy) {
    double qs[3], qsv[3];
    gmh_seat3_in_carrier(s3, sv3, cs, sn, w_c, qs, qsv);
    const double *K = KC, *C = KC + 9;
    double g[3];
    for (int r = 0; r < 3; r++) {
        double fk = 0.0, fc = 0.0, gk = 0.0;
        for (int c = 0; c < 3; c++) {
            fk += K[3 * r + c] * qs[c];
            fc += C[3 * r + c] * qsv[c];
            gk += K[3 * r + c] * q[at[c]] + C[3 * r + c] * v[at[c]];
        }
        f[at[r]] += fk + fc;
        g[r] = gk - fk - fc;
        if (energy) {
            *pe += (0.5 * qs[r] - q[at[r]]) * fk;
            *pd += (qsv[r] - 2.0 * v[at[r]]) * fc;
        }
    }
    /* R(phi_c) g written with the signs inside (as gm_kernel.c's seat reaction: the rotation's plain
     * form becomes a complex multiply-add under GCC -O3 -march=native despite fp-contract=off); the
     * same numbers exactly */
    F3[0] += g[0];
    F3[1] -= sn * g[2] - cs * g[1];
    F3[2] -= -(sn * g[1]) - cs * g[2];
}

/* The seat's share in the member's recorded axial support force (axial_support_force_N): x3_station
 * records the supports' z row against ground, -(K q + C v)_z; against the seat the member gains
 * (K qs + C qs')_z (gmh_support_at_seat's force on its z), returned here for the record. */
static inline double gmh_seat_axial_record(const double *KC, const double *s3, const double *sv3, double cs,
                                           double sn, double w_c) {
    double qs[3], qsv[3], f = 0.0;
    gmh_seat3_in_carrier(s3, sv3, cs, sn, w_c, qs, qsv);
    for (int c = 0; c < 3; c++) f += KC[c] * qs[c] + KC[9 + c] * qsv[c];
    return f;
}

/* gm_kernel.c's radial_bearing with the housing's side at the seat: the body at d (carrier axes,
 * rate dv in the turning frame), the seat at (sx, sy) moving at (svx, svy), housing axes.  The
 * force on the body in carrier axes (fbx, fby) and in housing axes (fhx, fhy: the seat gets minus
 * it); spring energy and damper power into pe, pd. */
static inline void gmh_bearing(const double *Cj, double cs, double sn, double w_c, double dx, double dy, double dvx,
                               double dvy, const double *seat, const double *seat_v, double *pe, double *pd,
                               double *fbx, double *fby, double *fhx, double *fhy) {
    double vx = dvx - w_c * dy;
    double vy = dvy + w_c * dx;
    double hx = cs * dx - sn * dy - seat[0];
    double hy = sn * dx + cs * dy - seat[1];
    double hvx = cs * vx - sn * vy - seat_v[0];
    double hvy = sn * vx + cs * vy - seat_v[1];
    double px = hx, py = hy;
    int on = 1;
    double gap = Cj[C_GAP];
    if (gap > 0.0) {   /* the radial dead zone of a bearing with clearance, as radial_bearing's */
        double rr = sqrt(hx * hx + hy * hy);
        if (rr > gap) {
            double sc = 1.0 - gap / rr;
            px = hx * sc;
            py = hy * sc;
        } else {
            px = py = 0.0;
            on = 0;
        }
    }
    double gx = -Cj[C_KX] * px;
    double gy = -Cj[C_KY] * py;
    if (on) {
        gx -= Cj[C_CX] * hvx;
        gy -= Cj[C_CY] * hvy;
        *pd += Cj[C_CX] * hvx * hvx + Cj[C_CY] * hvy * hvy;
    }
    *pe += 0.5 * (Cj[C_KX] * px * px + Cj[C_KY] * py * py);
    *fhx = gx;
    *fhy = gy;
    *fbx = cs * gx + sn * gy;
    *fby = -sn * gx + cs * gy;
}

/* The modes' own springs and dampers and the seats' loads F (9, housing axes: the forces and
 * torques the bearings and shafts put on each seat) into the modal accelerations fh (unit modal
 * mass); their strain energy, damper power and kinetic energy into pe, pd, ke. */
static inline void gmh_modes(const gmh_arrays_t *xh, const double *eta, const double *etav, const double *F,
                             const double *F3, double *fh, double *pe, double *pd, double *ke) {
    double e = 0.0, p = 0.0, k2 = 0.0;
    const double *phi3 = F3 ? gmh_phi3(xh) : NULL;   /* F3: the out-of-plane loads (seats of six directions) */
    for (int j = 0; j < xh->ne; j++) {
        const double *ph = xh->phi + (size_t)9 * j;
        double g = 0.0;
        for (int i = 0; i < 9; i++) g += ph[i] * F[i];
        if (F3)
            for (int i = 0; i < 9; i++) g += phi3[(size_t)GMH_MODE3 * j + i] * F3[i];
        fh[j] = g - xh->w2[j] * eta[j] - xh->cd[j] * etav[j];
        e += xh->w2[j] * eta[j] * eta[j];
        p += xh->cd[j] * etav[j] * etav[j];
        k2 += etav[j] * etav[j];
    }
    *pe += 0.5 * e;
    *pd += p;
    *ke += 0.5 * k2;
}

/* The elastic ring's bolts on a flexible housing (docs/elastic-ring.md, "On a flexible housing"):
 * each bolt's housing end moves with the ring's seat, its radial and tangential components at the
 * bolt's angle phi_b, h_r = cos phi_b s_x + sin phi_b s_y, h_t = -sin phi_b s_x + cos phi_b s_y
 * + R s_theta.  The bolts' energy is sum k_r (g_r - h_r + e_r)^2 / 2 + k_t (g_t - h_t + e_t)^2 / 2
 * (g the ring's rigid motion at the bolt, e the modes' deflection there); the rigid parts, k (g - h)^2
 * / 2, are the lumped ring support against its seat (gmh_bearing, the torsional spring against the
 * seat's theta), and gm_ring.h gmr_supports has the cross terms k g e and k e^2 / 2 with the seat's
 * theta in g_t already when the ring's torsional spring turns with its seat (tref shifted).  Here
 * the rest: the cross terms -k h e with the seat's x, y (and its theta when tref was not shifted:
 * theta_h, else 0) -- their forces k h row on the modes (into fe) and their energy into pe -- and
 * the seat's load from every cross term, -d/ds of k (g - h) e: (k_r e_r cos - k_t e_t sin,
 * k_r e_r sin + k_t e_t cos, k_t e_t R), housing axes, into Fs (3).
 * The bolts' dampers (c_rad, c_tan) likewise: their rigid part c (g' - h')^2 is the lumped dampers'
 * against the seat (gmh_bearing, the seated torsional damper), gmr_supports has c (g' + e') on the
 * modes, c e' on the ring and c (2 g' e' + e'^2) of dissipation, so here the rest: c h' on the modes,
 * c e' (as k e above) on the seat, -2 c h' e' of dissipation into pd; h' the seat's rate at the bolt
 * with its theta rate always (gmr_supports takes the ring's absolute rotation rate, no reference).
 * ve: the modes' rates, seat_v: the seat's rates (housing axes). */
static inline void gmh_ring_bolts(const gmr_arrays_t *xr, const double *qe, const double *ve, const double *seat,
                                  const double *seat_v, double theta_h, double *fe, double *Fs, double *pe,
                                  double *pd) {
    const int damped = xr->c_rad != 0.0 || xr->c_tan != 0.0;
    double p = 0.0;
    const int ne = xr->ne;
    /* the seat's load (fx, fy) = sum of (fr cb - ft sb, fr sb + ft cb) summed as four dot products:
     * written as that rotation in the loop, GCC 12 at -O3 -march=native makes it a complex
     * multiply-add (vfmaddsub) although fl_fpmode.h turns contraction off, and the FMU's sources
     * would no longer give the same bits under every compiler's flags (tests/fmu/test_any_host.py) */
    double e = 0.0, rc = 0.0, ts = 0.0, rs = 0.0, tc = 0.0, tq = 0.0;
    for (int b = 0; b < xr->ns; b++) {
        const double *sw = xr->sup_w + (size_t)b * ne, *sv = xr->sup_v + (size_t)b * ne;
        double cb = xr->sup_cos[b], sb = xr->sup_sin[b];
        double er, et;
        gmr_bolt_deflection(xr, qe, b, &er, &et);
        double hr = cb * seat[0] + sb * seat[1], ht = -sb * seat[0] + cb * seat[1] + xr->R * theta_h;
        double Hr = xr->k_rad * hr, Ht = xr->k_tan * ht;
        for (int j = 0; j < ne; j++) fe[j] += Hr * sw[j] + Ht * sv[j];
        e -= Hr * er + Ht * et;
        double fr = xr->k_rad * er, ft = xr->k_tan * et;
        if (damped) {
            double err, etr;
            gmr_bolt_deflection(xr, ve, b, &err, &etr);
            double hrv = cb * seat_v[0] + sb * seat_v[1], htv = -sb * seat_v[0] + cb * seat_v[1] + xr->R * seat_v[2];
            double Dr = xr->c_rad * hrv, Dt = xr->c_tan * htv;
            for (int j = 0; j < ne; j++) fe[j] += Dr * sw[j] + Dt * sv[j];
            p -= 2.0 * (Dr * err + Dt * etr);
            fr += xr->c_rad * err;
            ft += xr->c_tan * etr;
        }
        rc += fr * cb;
        ts += ft * sb;
        rs += fr * sb;
        tc += ft * cb;
        tq += ft * xr->R;
    }
    Fs[0] = rc - ts;
    Fs[1] = rs + tc;
    Fs[2] = tq;
    *pe += e;
    if (damped) *pd += p;
}

/* The elastic ring's bolts on a ring seat of six directions under the 3-D model (docs/elastic-ring.md
 * "The ring's seat in z and tilts").  Bolt b's axial spring deflects by
 *     w_b = (z - R tau_b + e_b) - (z_s - R tau_sb),   tau_sb = -sin phi_b t_x + cos phi_b t_y,
 * its tilting spring by phi_b = (tau_b + eps_b) - tau_sb (z_s, t_x, t_y: the seat's z and tilts, housing
 * axes, s3; the bolts stand in the housing, so the seat's tilts need no turning here).  The energy's
 * rigid part, k (g - g_s)^2 / 2, is the ring's rigid-equivalent support against the seat
 * (gmh_support_at_seat on housing.support_3d's ring block), gm_ring_oop.h gmo_bolts has the cross
 * terms k (g e + e^2 / 2) against ground; here the rest, -k_ax g_s e - k_tilt tau_s eps, g_s =
 * z_s - R tau_s: its forces on the out-of-plane modes (fo, no of them; none without: no = 0), its energy
 * into pe and the seat's load from the cross terms (k_ax e, and on tau_s -R k_ax e + k_tilt eps: into
 * F3, z, tilt_x, tilt_y).  The dampers (c_ax, c_tilt): gmo_bolt_dampers applied the whole force on the
 * ring's own rates against ground, F_a = c_ax u, M_t = c_tilt psi; here its seat's share, -c_ax u_s,
 * -c_tilt tau_s' on the modes and the ring's z and tilts (f3r, carrier frame, with the turning frame's
 * w_c rho (M_t - R F_a) share into pext as gmo_bolt_dampers), the whole damper's reaction on the seat,
 * and the dissipation's change c (u_s^2 - 2 u u_s) into pd, so pd is c (u - u_s)^2 in all. */
static inline void gmh_ring_bolts_seat3(const gmr_arrays_t *xr, const double *q3r, const double *v3r,
                                        const double *qo, const double *vo, int no, const double *s3,
                                        const double *sv3, double cs, double sn, double w_c, double *fo,
                                        double *f3r, double *F3, double *pe, double *pd, double *pext) {
    const double R = xr->R;
    const int springs = no > 0 && (xr->k_ax != 0.0 || xr->k_tilt != 0.0);
    const int damped = xr->c_ax != 0.0 || xr->c_tilt != 0.0;
    double th0 = cs * q3r[1] - sn * q3r[2], th1 = sn * q3r[1] + cs * q3r[2];
    double rx = v3r[1] - w_c * q3r[2], ry = v3r[2] + w_c * q3r[1];
    double thv0 = cs * rx - sn * ry, thv1 = sn * rx + cs * ry;
    double e_pot = 0.0, p = 0.0, turn = 0.0, fz = 0.0, fhx = 0.0, fhy = 0.0, sz = 0.0, stx = 0.0, sty = 0.0;
    for (int b = 0; b < xr->ns; b++) {
        double cb = xr->sup_cos[b], sb = xr->sup_sin[b];
        const double *ow = no ? xr->sup_ow + (size_t)b * no : NULL, *oph = no ? xr->sup_ophi + (size_t)b * no : NULL;
        double fs_z = 0.0, fs_tau = 0.0;   /* the seat's load: on z_s and on tau_sb */
        if (springs) {
            double ts = -sb * s3[1] + cb * s3[2], gs = s3[0] - R * ts, e = 0.0, eps = 0.0;
            for (int j = 0; j < no; j++) {
                e += ow[j] * qo[j];
                eps += oph[j] * qo[j];
            }
            double Ka = xr->k_ax * gs, Kt = xr->k_tilt * ts;
            for (int j = 0; j < no; j++) fo[j] += Ka * ow[j] + Kt * oph[j];
            e_pot -= Ka * e + Kt * eps;
            fs_z += xr->k_ax * e;
            fs_tau += -R * xr->k_ax * e + xr->k_tilt * eps;
        }
        if (damped) {
            double ev = 0.0, epsv = 0.0;
            for (int j = 0; j < no; j++) {
                ev += ow[j] * vo[j];
                epsv += oph[j] * vo[j];
            }
            double tauv = -sb * thv0 + cb * thv1, rho = cb * th0 + sb * th1;
            double u = v3r[0] - R * tauv + ev, psi = tauv + epsv;
            double tsv = -sb * sv3[1] + cb * sv3[2], us = sv3[0] - R * tsv;
            double dFa = -xr->c_ax * us, dMt = -xr->c_tilt * tsv;
            for (int j = 0; j < no; j++) fo[j] -= dFa * ow[j] + dMt * oph[j];
            double d_tau = -R * dFa + dMt;
            fz -= dFa;
            fhx += d_tau * sb;
            fhy -= d_tau * cb;
            turn += rho * d_tau;
            p += xr->c_ax * (us * us - 2.0 * u * us) + xr->c_tilt * (tsv * tsv - 2.0 * psi * tsv);
            double Fa = xr->c_ax * (u - us), Mt = xr->c_tilt * (psi - tsv);
            fs_z += Fa;
            fs_tau += -R * Fa + Mt;
        }
        sz += fs_z;
        stx -= sb * fs_tau;
        sty += cb * fs_tau;
    }
    F3[0] += sz;
    F3[1] += stx;
    F3[2] += sty;
    *pe += e_pot;
    if (damped) {
        f3r[0] += fz;
        f3r[1] += cs * fhx + sn * fhy;
        f3r[2] += -sn * fhx + cs * fhy;
        *pd += p;
        *pext += w_c * turn;
    }
}

/* The bolts' axial dampers' seat share in the ring's recorded axial support force: gmo_bolt_dampers
 * records their rigid share against ground, -sum_b c_ax (z' - R tau_b'); against the seat each damper
 * acts on u - u_s, so the ring gains sum_b c_ax u_s,b, u_s,b = z_s' - R tau_sb' (gmh_ring_bolts_seat3's
 * -dFa on the ring's z; sv3: the seat's rates, housing axes). */
static inline double gmh_ring_bolts_seat3_axial_record(const gmr_arrays_t *xr, const double *sv3) {
    double f = 0.0;
    for (int b = 0; b < xr->ns; b++) {
        double tsv = -xr->sup_sin[b] * sv3[1] + xr->sup_cos[b] * sv3[2];
        f += xr->c_ax * (sv3[0] - xr->R * tsv);
    }
    return f;
}

/* Bolt b's housing end (h_r, h_t) [m] at its angle on per-bolt seats: its rows (gmh_bolts, S bolts)
 * times the housing's coordinates eta. */
static inline void gmh_bolt_end(const gmh_arrays_t *xh, int ns, const double *eta, int b, double *hr,
                                double *ht) {
    const double *H = gmh_bolts(xh);
    double r = 0.0, t = 0.0;
    for (int j = 0; j < xh->ne; j++) {
        const double *Hj = H + ((size_t)j * ns + b) * 2;
        r += Hj[0] * eta[j];
        t += Hj[1] * eta[j];
    }
    *hr = r;
    *ht = t;
}

/* The elastic ring's bolts on per-bolt seats (docs/elastic-ring.md "On a flexible housing"): bolt b's
 * housing end moves by h_b = (h_r, h_t), its own rows (gmh_bolts) times the housing's coordinates eta.
 * The ring's seat rows are the bolts' rigid equivalent sbar (the stiffness-weighted least-squares rigid
 * motion of the h_b: sum_b T_b^T k (h_b - T_b sbar) = 0, T_b sbar = (cos sx + sin sy, -sin sx + cos sy
 * + R stheta)), so the bolts' energy sum_b (g_b - h_b + e_b)^T k (g_b - h_b + e_b) / 2 (g_b the ring's
 * rigid motion at bolt b, e_b the modes' deflection there) is
 *     the lumped ring support against sbar (gmh_bearing and the seated torsional spring)
 *   + k g e + k e^2 / 2 (gm_ring.h gmr_supports, g with sbar's theta when tref was shifted: shifted)
 *   - k h' e, h' = h_b less R sbar_theta tangentially when shifted (this function)
 *   + k d^2 / 2, d_b = h_b - T_b sbar: the flange's motion that no rigid seat has (this function).
 * Here: the forces k h' row on the ring's modes (into fe), the energy of the last two into pe, and the
 * generalised forces of the whole on the housing's modes into ah (added after gmh_modes): -d/d eta_j of
 * the cross terms k (g - h) e, sum_b H_bj^T k e_b (tref's shift cancels between the two pieces), and
 * of k d^2 / 2, -sum_b H_bj^T k d_b + sbar_j . sum_b T_b^T k d_b (the second ~0 by the fit; kept: the
 * exact gradient of the energy counted).  seat: sbar (gmh_seats' ring slots). */
static inline void gmh_ring_bolt_seats(const gmr_arrays_t *xr, const gmh_arrays_t *xh, const double *qe,
                                       const double *eta, const double *seat, int shifted, double *fe, double *ah,
                                       double *pe) {
    const int ne = xr->ne, ns = xr->ns, nh = xh->ne;
    const double *H = gmh_bolts(xh);
    const double R = xr->R, th_shift = shifted ? R * seat[2] : 0.0;
    double G[2 * GMR_MAX_SUPPORTS];
    /* sums kept apart (no rotation written as such: see gmh_ring_bolts on GCC's complex multiply-add) */
    double e = 0.0, rc = 0.0, ts = 0.0, rs = 0.0, tc = 0.0, tq = 0.0;
    for (int b = 0; b < ns; b++) {
        const double *sw = xr->sup_w + (size_t)b * ne, *sv = xr->sup_v + (size_t)b * ne;
        double cb = xr->sup_cos[b], sb = xr->sup_sin[b];
        double hr, ht;
        gmh_bolt_end(xh, ns, eta, b, &hr, &ht);
        double er, et;
        gmr_bolt_deflection(xr, qe, b, &er, &et);
        double Hr = xr->k_rad * hr, Ht = xr->k_tan * (ht - th_shift);
        for (int j = 0; j < ne; j++) fe[j] += Hr * sw[j] + Ht * sv[j];
        double dr = hr - (cb * seat[0] + sb * seat[1]);
        double dt = ht - (-(sb * seat[0]) + cb * seat[1] + R * seat[2]);
        double kdr = xr->k_rad * dr, kdt = xr->k_tan * dt;
        e += 0.5 * (kdr * dr + kdt * dt) - (Hr * er + Ht * et);
        G[2 * b] = xr->k_rad * er - kdr;
        G[2 * b + 1] = xr->k_tan * et - kdt;
        rc += kdr * cb;
        ts += kdt * sb;
        rs += kdr * sb;
        tc += kdt * cb;
        tq += kdt * R;
    }
    double P0 = rc - ts, P1 = rs + tc, P2 = tq;
    for (int j = 0; j < nh; j++) {
        const double *Hj = H + (size_t)j * ns * 2, *ph = xh->phi + (size_t)9 * j + 3 * GM_RING;
        double g = 0.0;
        for (int i = 0; i < 2 * ns; i++) g += Hj[i] * G[i];
        ah[j] += g + (ph[0] * P0 + ph[1] * P1 + ph[2] * P2);
    }
    *pe += e;
}

/* The bolts' dampers on per-bolt seats (docs/elastic-ring.md "Bolt dampers"): bolt b's damper force
 * D_b = c (T_b u' + e_b' - h_b'), u' the ring's rigid rates (housing frame and axes: x, y, theta), T_b
 * its rows at the bolt (cos, sin, 0; -sin, cos, R), e_b' the modes' rates there, h_b' = H_b eta' its
 * housing end's.  The lumped dampers act on u' - sbar' (sbar the ring's seat, the bolts' stiffness-
 * weighted rigid fit: not the dampers' own), gmr_supports has c (T u' + e') on the modes and c e' on
 * the ring; here the rest, d_b = h_b' - T_b sbar' (the flange's rate that the seat's rigid motion
 * does not have):
 *   ring:     sum_b T_b^T c d_b  (turned into carrier axes, over the mass and the inertia, into a)
 *   modes:    sum_b W_b^T c h_b'  (into fe)
 *   housing:  sum_b (H_bj - T_b phi_j)^T c T_b u' + H_bj^T c (e_b' - h_b') + (T_b phi_j)^T c T_b sbar'
 *             (into ah; phi_j the ring seat's rows of housing mode j)
 *   dissipated: sum_b h' c h' - (T sbar')^T c (T sbar') - 2 (T u')^T c d - 2 e'^T c h'  (into pd)
 * (their power is minus the dissipation: the balance closes).  cs, sn, w_c: the carrier's angle and
 * rate (the ring's coordinates are carrier-frame); seat_v: sbar' (gmh_seats' ring slots). */
static inline void gmh_ring_bolt_seat_dampers(const gm_arrays_t *d, const double *q, const double *v,
                                              const double *seat_v, double cs, double sn, double w_c, double *a,
                                              double *pd) {
    const gmr_arrays_t *xr = d->xr;
    const gmh_arrays_t *xh = d->xh;
    const int ne = xr->ne, ns = xr->ns, nh = xh->ne;
    const double *ve = v + xr->nqp, *etav = v + xh->nqp, *H = gmh_bolts(xh);
    const double R = xr->R, c_r = xr->c_rad, c_t = xr->c_tan;
    double *fe = a + xr->nqp, *ah = a + xh->nqp;
    double vx = v[3] - w_c * q[4], vy = v[4] + w_c * q[3];
    double ux = cs * vx - sn * vy, uy = sn * vx + cs * vy, ut = v[5];
    double Fx = 0.0, Fy = 0.0, Tq = 0.0, p = 0.0;
    for (int b = 0; b < ns; b++) {
        const double *sw = xr->sup_w + (size_t)b * ne, *sv = xr->sup_v + (size_t)b * ne;
        double cb = xr->sup_cos[b], sb = xr->sup_sin[b];
        double hr, ht, er, et;
        gmh_bolt_end(xh, ns, etav, b, &hr, &ht);
        gmr_bolt_deflection(xr, ve, b, &er, &et);
        double ar = cb * ux + sb * uy, at = -sb * ux + cb * uy + R * ut;                 /* T_b u' */
        double sr = cb * seat_v[0] + sb * seat_v[1], st = -sb * seat_v[0] + cb * seat_v[1] + R * seat_v[2];
        double dr = hr - sr, dt = ht - st;
        double cdr = c_r * dr, cdt = c_t * dt;   /* the ring: T_b^T c d_b */
        Fx += cdr * cb - cdt * sb;
        Fy += cdr * sb + cdt * cb;
        Tq += cdt * R;
        for (int j = 0; j < ne; j++) fe[j] += c_r * hr * sw[j] + c_t * ht * sv[j];
        p += c_r * (hr * hr - sr * sr - 2.0 * ar * dr - 2.0 * er * hr)
             + c_t * (ht * ht - st * st - 2.0 * at * dt - 2.0 * et * ht);
        for (int j = 0; j < nh; j++) {
            const double *Hj = H + ((size_t)j * ns + b) * 2, *ph = xh->phi + (size_t)9 * j + 3 * GM_RING;
            double tr_ = cb * ph[0] + sb * ph[1], tt_ = -sb * ph[0] + cb * ph[1] + R * ph[2];   /* T_b phi_j */
            ah[j] += c_r * ((Hj[0] - tr_) * ar + Hj[0] * (er - hr) + tr_ * sr)
                     + c_t * ((Hj[1] - tt_) * at + Hj[1] * (et - ht) + tt_ * st);
        }
    }
    a[3] += (cs * Fx + sn * Fy) / d->C[GM_RING][C_M];
    a[4] += (-sn * Fx + cs * Fy) / d->C[GM_RING][C_M];
    a[5] += Tq / d->C[GM_RING][C_I];
    *pd += p;
}

/* Each bolt's housing end and the whole force it carries on per-bolt seats (docs/housing.md "Per-bolt
 * seats"; physics/dynamics/ring_bolt_seats.py is the readable twin): bolt b's housing end h_b = (h_r, h_t)
 * at its angle phi_b (its rows gmh_bolts times eta), and F_b = k u_b + c u_b', the spring on the bolt's
 * deflection u_b = g_b + e_b - h_b and its damper on that deflection's rate, with the ring's rigid motion
 * at the bolt g_b = (cos x + sin y, -sin x + cos y + R (theta_r - tref_r)) (x, y the ring's translation
 * in housing axes: the carrier-frame coordinates turned by the carrier's angle) and the ring modes'
 * deflection e_b there; F_r > 0: the bolt stretched outward (or stretching).  u_b' = T_b u' + e_b' - h_b',
 * u' the ring's rigid rates in housing axes (gmh_ring_bolt_seat_dampers: the same D_b), e_b' the modes'
 * rates at the bolt, h_b' its rows times eta'.  The kernel never forms F_b whole (gmh_ring_bolt_seats
 * and gmh_ring_bolt_seat_dampers split it); the run summary and the gearbox FMU read it here.  q, v: all
 * the coordinates and their rates (v NULL, or both dampers 0: the springs' share alone, the damped
 * sum is never formed so undamped outputs keep their bits); h, f: 2 S each (bolt-major: radial,
 * tangential). */
static inline void gmh_ring_bolt_ends(const gmr_arrays_t *xr, const gmh_arrays_t *xh, const double *q,
                                      const double *v, double tref_ring, double *h, double *f) {
    const int ns = xr->ns;
    const double *eta = q + xh->nqp, *qe = q + xr->nqp;
    const double cs = cos(q[2]), sn = sin(q[2]);
    const double x = cs * q[3] - sn * q[4], y = sn * q[3] + cs * q[4], tr = xr->R * (q[5] - tref_ring);
    const int damped = v && (xr->c_rad != 0.0 || xr->c_tan != 0.0);
    double ux = 0.0, uy = 0.0, ut = 0.0;
    if (damped) {   /* the ring's rigid rates in housing axes (as gmh_ring_bolt_seat_dampers has them) */
        const double vx = v[3] - v[2] * q[4], vy = v[4] + v[2] * q[3];
        ux = cs * vx - sn * vy;
        uy = sn * vx + cs * vy;
        ut = xr->R * v[5];
    }
    for (int b = 0; b < ns; b++) {
        double cb = xr->sup_cos[b], sb = xr->sup_sin[b], hr, ht, er, et;
        gmh_bolt_end(xh, ns, eta, b, &hr, &ht);
        gmr_bolt_deflection(xr, qe, b, &er, &et);
        double gr = cb * x + sb * y, gt = -(sb * x) + cb * y + tr;
        h[2 * b] = hr;
        h[2 * b + 1] = ht;
        f[2 * b] = xr->k_rad * (gr + er - hr);
        f[2 * b + 1] = xr->k_tan * (gt + et - ht);
        if (damped) {
            double hrv, htv, erv, etv;
            gmh_bolt_end(xh, ns, v + xh->nqp, b, &hrv, &htv);
            gmr_bolt_deflection(xr, v + xr->nqp, b, &erv, &etv);
            double grv = cb * ux + sb * uy, gtv = -(sb * ux) + cb * uy + ut;
            f[2 * b] += xr->c_rad * (grv + erv - hrv);
            f[2 * b + 1] += xr->c_tan * (gtv + etv - htv);
        }
    }
}

#endif
