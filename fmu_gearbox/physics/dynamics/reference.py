r"""Readable numpy twin of the compiled kernel (csrc/model/gm_kernel.c): the same equations,
vectorised over planets.

It exists to test the kernel against (to round-off, bounded by the run's own amplification of
round-off: tests/physics/test_dynamics.py) and to read the model from; it is about two
orders of magnitude slower.  Array layouts and sign conventions are in :mod:`.layout`.

Equations of motion (carrier frame attached to the actual carrier angle, see layout.py):

* every translating body (centre p in carrier axes, mass m):
      m (d''  +  a0 + dW_z J p + W_xy (W_xy . p) - |W|^2 p + 2 W_z J p')  =  f
  with W = Omega_housing + theta_c' z the absolute angular velocity of the frame (carrier axes),
  dW_z = Omega_housing_z' + theta_c'', J = rotation by +90 deg, a0 the housing-origin
  acceleration: the in-plane part of the general rigid-frame formula of physics.md section 5;
* sun, ring: I (theta'' + Omega_housing_z') = Q_mesh + T_shaft;
* planet spin: I_p (phi'' + theta_c'' + Omega_housing_z') = Q_mesh;
* carrier: I_c (theta_c'' + Omega_housing_z') = T_shaft - sum_b (Q_b + p_b x f_b) over the
  *internal* forces (meshes, planet bearings) on every other body b.

The carrier equation is the Lagrange equation of theta_c with the other coordinates measured in
the carrier frame (derivation in docs/dynamics.md): with linearised mesh deflections the internal
forces are not exactly moment-free, and this form keeps the model exactly energy-conserving
(the plain Newton form, bearing moments only, drifts by the residual F (d_s - d_n) x e).
It stays explicit: theta_c'' is computed first, then every other acceleration.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from . import layout as L

TWO_PI = 2.0 * math.pi


def _lookup(table: np.ndarray, tau, cubic: bool = False):
    """Periodic interpolation of a table over one cycle at tau (cycles): linear, or (``cubic``: a
    table sampled from a trigonometric series, P_CUBIC) the cubic Hermite interpolant whose slopes
    at the samples are their central differences (docs/dynamics.md "Tables")."""
    m = table.shape[0]
    x = (np.asarray(tau) - np.floor(tau)) * m
    i = np.floor(x).astype(np.int64)
    w = x - i
    i = np.minimum(i, m - 1)
    j = (i + 1) % m
    if not cubic:
        return table[i] + w * (table[j] - table[i])
    y0, y1 = table[i], table[j]
    d0 = 0.5 * (table[j] - table[(i - 1) % m])            # slopes per sample spacing
    d1 = 0.5 * (table[(j + 1) % m] - table[i])
    w2, w3 = w * w, w * w * w
    return (2 * w3 - 3 * w2 + 1) * y0 + (w3 - 2 * w2 + w) * d0 + (-2 * w3 + 3 * w2) * y1 + (w3 - w2) * d1


def _lookup_slope(table: np.ndarray, tau, cubic: bool = False):
    """The slope d/dtau [per cycle] of :func:`_lookup`'s interpolant at tau (its segment's)."""
    m = table.shape[0]
    x = (np.asarray(tau) - np.floor(tau)) * m
    i = np.minimum(np.floor(x).astype(np.int64), m - 1)
    j = (i + 1) % m
    if not cubic:
        return (table[j] - table[i]) * m
    w = x - np.floor(x)
    y0, y1 = table[i], table[j]
    d0 = 0.5 * (table[j] - table[(i - 1) % m])
    d1 = 0.5 * (table[(j + 1) % m] - table[i])
    w2 = w * w
    return ((6 * w2 - 6 * w) * y0 + (3 * w2 - 4 * w + 1) * d0 + (-6 * w2 + 6 * w) * y1 + (3 * w2 - 2 * w) * d1) * m


def _cubic(P, row: int, te: bool = False) -> bool:
    """Whether KT row ``row`` (``te``: ET row) is read by the cubic: its bit of P_CUBIC."""
    return bool((int(P[L.P_CUBIC]) >> (row + (L.N_K if te else 0))) & 1)


def profile_error_rates(P, PL, ET, tau_s, tau_r, tauv_s, tauv_r):
    """The profile errors' rates e' [m/s] per planet, sun and ring mesh, at the mesh clocks tau (cycles)
    turning at tauv [cycles/s] (gm_kernel.c: the profile error's power)."""
    return (_lookup_slope(ET[L.E_SUN], tau_s - PL[:, L.L_GS], _cubic(P, L.E_SUN, te=True)) * tauv_s,
            _lookup_slope(ET[L.E_RING], tau_r - PL[:, L.L_GR], _cubic(P, L.E_RING, te=True)) * tauv_r)


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _clearance(rx, ry, gap):
    """Penetration vector of a radial dead zone of width gap (m) and a contact flag."""
    r = np.hypot(rx, ry)
    if gap <= 0.0:
        return rx, ry, np.ones_like(r, dtype=bool)
    contact = r > gap
    scale = np.where(contact, 1.0 - gap / np.where(contact, r, 1.0), 0.0)
    return rx * scale, ry * scale, contact


def _radial_bearing(Cj, dpos, dvel, cs, sn, w_c):
    """A radial bearing (stiffness, damping in housing axes, clearance) on a body displaced by dpos
    with velocity dvel (carrier axes, relative to what the bearing holds it to): (force on the body
    in carrier axes, spring energy, damper power)."""
    dx, dy = dpos
    vx, vy = dvel[0] - w_c * dy, dvel[1] + w_c * dx          # velocity relative to the support, carrier axes
    hx, hy = cs * dx - sn * dy, sn * dx + cs * dy            # displacement in housing axes
    hvx, hvy = cs * vx - sn * vy, sn * vx + cs * vy
    px, py, on = _clearance(np.array(hx), np.array(hy), Cj[L.C_GAP])
    fhx = -(Cj[L.C_KX] * px + (Cj[L.C_CX] * hvx if on else 0.0))
    fhy = -(Cj[L.C_KY] * py + (Cj[L.C_CY] * hvy if on else 0.0))
    e = 0.5 * (Cj[L.C_KX] * px ** 2 + Cj[L.C_KY] * py ** 2)
    p = Cj[L.C_CX] * hvx ** 2 + Cj[L.C_CY] * hvy ** 2 if on else 0.0
    return np.array([cs * fhx + sn * fhy, -sn * fhx + cs * fhy]), e, p


def frame_acceleration(p, pv, a0, w_xy, w_z, dw_z):
    """In-plane acceleration of a point relative to inertial space, minus its own relative
    acceleration, in carrier axes: a0 + dW_z J p + W x (W x p) + 2 W_z J p' (in-plane parts).

    p, pv: position and velocity in the carrier frame [m, m/s] (2-vectors); a0: housing-origin
    acceleration, carrier axes [m/s^2]; w_xy, w_z: the frame's absolute angular velocity
    (in-plane part and z) [rad/s]; dw_z: its z acceleration [rad/s^2].
    """
    p = np.asarray(p, dtype=float)
    pv = np.asarray(pv, dtype=float)
    w_xy = np.asarray(w_xy, dtype=float)
    w2 = w_xy @ w_xy + w_z * w_z
    return (np.asarray(a0, dtype=float)[:2] + dw_z * np.array([-p[1], p[0]]) + w_xy * (w_xy @ p) - w2 * p
            + 2.0 * w_z * np.array([-pv[1], pv[0]]))


def housing_frame_power(m, r, u, g, a0, om, om_dot):
    """Power of a moving housing's loads on one body [W] (docs/three-d-dynamics.md "The work of a
    moving housing"): seen from the housing, a body of mass m [kg] at r [m] moving at u [m/s] (its
    velocity relative to the housing) feels, besides its real loads, gravity g and the frame's
    m (-a0 - om_dot x r - om x (om x r)) - 2 m om x u; the Coriolis part does no work on u, and none
    of the rest has a potential in the record, so its power m (g - a0 - om_dot x r - om x (om x r)) . u
    is external.  3-vectors in one set of axes: g, a0 [m/s^2], om [rad/s], om_dot [rad/s^2] the
    housing's (not the carrier's: the carrier's own turning is the kinematics of u, no load)."""
    r, u = np.asarray(r, dtype=float), np.asarray(u, dtype=float)
    load = np.asarray(g, dtype=float) - np.asarray(a0, dtype=float) - np.cross(om_dot, r) - np.cross(om, np.cross(om, r))
    return m * float(load @ u)


def has_base_motion(U) -> bool:
    """Any base-motion input non-zero (gravity, the housing's rate and its rate, the linear
    acceleration): only then does the record count a moving housing's work (gm_kernel.c: rows
    without it keep their external power to the bit)."""
    return bool(np.any(np.asarray(U[L.U_GRAVITY:L.U_ACCEL + 3]) != 0.0))


def evaluate(q, v, tref, U, data, ks=None):
    """Accelerations and the recorded quantities for one state.

    ``ks`` (2 N: sun mesh then ring mesh, NaN: none): the loaded flanks' stiffness [N/m, before
    the back-side scale] that Verlet holds over a sub-step of a stepped wave (gm_kernel.c); None:
    the tables.

    Returns ``(a, rec)`` with ``a`` like ``q`` and ``rec`` a dict of the values the kernel records
    (forces, deflections, bearing forces, shaft torques, energies, powers).
    """
    P, C, PL, KT, ET, MODE = data.P, data.C, data.PL, data.KT, data.ET, data.MODE
    n = PL.shape[0]
    a = np.zeros_like(q)
    th_c, w_c = q[2], v[2]
    cs, sn = math.cos(th_c), math.sin(th_c)

    def to_carrier(vec):  # housing axes -> carrier axes (rotation by -theta_c)
        return np.array([cs * vec[0] + sn * vec[1], -sn * vec[0] + cs * vec[1], vec[2]])

    g = to_carrier(U[L.U_GRAVITY:L.U_GRAVITY + 3])
    om = to_carrier(U[L.U_OMEGA:L.U_OMEGA + 3])
    om_dot_z = U[L.U_OMEGA_DOT + 2]
    a0 = to_carrier(U[L.U_ACCEL:L.U_ACCEL + 3])
    w_xy = om[:2]
    w_z = om[2] + w_c
    w2 = w_xy @ w_xy + w_z * w_z

    d = [q[3 * j:3 * j + 2] for j in range(3)]
    dv = [v[3 * j:3 * j + 2] for j in range(3)]
    th = q[2:9:3]
    thv = v[2:9:3]
    phi_rel = th - th_c          # relative angles; phi_rel[CARRIER] = 0
    phiv_rel = thv - w_c

    zeta, eta, phi = q[9::3], q[10::3], q[11::3]
    zv, ev, phv = v[9::3], v[10::3], v[11::3]
    psi_c, psi_s = PL[:, L.L_COS], PL[:, L.L_SIN]

    # runout of sun/ring toothing: offset rotating with the member, in carrier axes
    rho = []
    for j in range(3):
        ang = phi_rel[j] + C[j, L.C_RUN_PH]
        rho.append(C[j, L.C_RUN] * np.array([math.cos(ang), math.sin(ang)]) if j != L.CARRIER else np.zeros(2))
    ang_p = phi + PL[:, L.L_RUN_PH]
    rz = zeta + PL[:, L.L_RUN] * np.cos(ang_p)
    re = eta + PL[:, L.L_RUN] * np.sin(ang_p)

    rbs, rbr, rbp, rc = P[L.P_RBS], P[L.P_RBR], P[L.P_RBP], P[L.P_RC]
    sa_s, ca_s, sa_r, ca_r = P[L.P_SA_S], P[L.P_CA_S], P[L.P_SA_R], P[L.P_CA_R]

    # --- meshes -------------------------------------------------------------------------------
    tau_s = P[L.P_ZS] * phi_rel[L.SUN] / TWO_PI
    tau_r = -P[L.P_ZR] * phi_rel[L.RING] / TWO_PI
    es = PL[:, [L.L_ES_X, L.L_ES_Y]]
    esb = PL[:, [L.L_ESB_X, L.L_ESB_Y]]
    er = PL[:, [L.L_ER_X, L.L_ER_Y]]
    erb = PL[:, [L.L_ERB_X, L.L_ERB_Y]]
    ds_m = d[L.SUN] + rho[L.SUN]
    dr_m = d[L.RING] + rho[L.RING]
    rot_s = rbs * phi_rel[L.SUN] + rbp * phi
    rot_r = rbr * phi_rel[L.RING] - rbp * phi
    rotv_s = rbs * phiv_rel[L.SUN] + rbp * phv
    rotv_r = rbr * phiv_rel[L.RING] - rbp * phv
    te_s = _lookup(ET[L.E_SUN], tau_s - PL[:, L.L_GS], _cubic(P, L.E_SUN, te=True))
    te_r = _lookup(ET[L.E_RING], tau_r - PL[:, L.L_GR], _cubic(P, L.E_RING, te=True))

    del_s = es @ ds_m - rz * sa_s - re * ca_s + rot_s - te_s
    del_sb = esb @ ds_m + rz * sa_s - re * ca_s + rot_s - te_s
    del_r = er @ dr_m + rz * sa_r - re * ca_r + rot_r - te_r
    del_rb = erb @ dr_m - rz * sa_r - re * ca_r + rot_r - te_r
    vel_s = es @ dv[L.SUN] - zv * sa_s - ev * ca_s + rotv_s
    vel_sb = esb @ dv[L.SUN] + zv * sa_s - ev * ca_s + rotv_s
    vel_r = er @ dv[L.RING] + zv * sa_r - ev * ca_r + rotv_r
    vel_rb = erb @ dv[L.RING] - zv * sa_r - ev * ca_r + rotv_r

    k_s = _lookup(KT[L.K_SUN], tau_s - PL[:, L.L_GS], _cubic(P, L.K_SUN))
    k_r = _lookup(KT[L.K_RING], tau_r - PL[:, L.L_GR], _cubic(P, L.K_RING))
    loaded_b = P[L.P_LOADED_B] > 0.0
    if ks is not None and not loaded_b:
        k_s = np.where(np.isnan(ks[:n]), k_s, ks[:n])
        k_r = np.where(np.isnan(ks[n:]), k_r, ks[n:])
    c_s, c_r = P[L.P_CM_S], P[L.P_CM_R]
    always = P[L.P_ALWAYS] > 0.0
    ba_s, ba_r = P[L.P_BA_S], P[L.P_BA_R]
    da_s, da_r = del_s - ba_s, del_r - ba_r
    on_s = ((da_s > 0.0) | always) & (ba_s >= 0.0)
    on_r = ((da_r > 0.0) | always) & (ba_r >= 0.0)
    # A contact cannot pull: when the damper would, the force is zero (not in the linear statics).
    floor = -np.inf if always else 0.0
    f_sd = np.where(on_s, np.maximum(k_s * da_s + c_s * vel_s, floor), 0.0)
    f_rd = np.where(on_r, np.maximum(k_r * da_r + c_r * vel_r, floor), 0.0)
    pe = 0.5 * np.sum(np.where(on_s, k_s * da_s ** 2, 0.0) + np.where(on_r, k_r * da_r ** 2, 0.0))
    spring = {"sd": np.where(on_s, k_s * da_s, 0.0), "rd": np.where(on_r, k_r * da_r, 0.0),
              "sb": np.zeros(n), "rb": np.zeros(n)}   # the flanks' spring forces (the profile error's power)
    pd = np.sum(np.where(on_s, (f_sd - k_s * da_s) * vel_s, 0.0) + np.where(on_r, (f_rd - k_r * da_r) * vel_r, 0.0))

    f_sb = np.zeros(n)
    f_rb = np.zeros(n)
    for mesh, b, kb_scale, kt_row, gcol, dl, vl, cm in (
            ("s", P[L.P_B_S], P[L.P_KB_S], L.K_SUN_BACK, L.L_GSB, del_sb, vel_sb, c_s),
            ("r", P[L.P_B_R], P[L.P_KB_R], L.K_RING_BACK, L.L_GRB, del_rb, vel_rb, c_r)):
        if b < 0.0:
            continue
        tau = (tau_s if mesh == "s" else tau_r) - PL[:, gcol]
        kl = _lookup(KT[kt_row], tau, _cubic(P, kt_row))
        if ks is not None and loaded_b:
            part = ks[:n] if mesh == "s" else ks[n:]
            kl = np.where(np.isnan(part), kl, part)
        kb = kb_scale * kl
        pen = -(dl + b)
        on = (pen > 0.0) | always
        f = np.where(on, np.maximum(kb * pen - cm * vl, floor), 0.0)
        spring[mesh + "b"] = np.where(on, kb * pen, 0.0)
        pe += 0.5 * np.sum(np.where(on, kb * pen ** 2, 0.0))
        pd -= np.sum(np.where(on, (f - kb * pen) * vl, 0.0))
        if mesh == "s":
            f_sb = f
        else:
            f_rb = f

    # generalised forces of the meshes (drive: -F grad(delta); back: +F grad(delta_b))
    f_sun = -(f_sd[:, None] * es).sum(0) + (f_sb[:, None] * esb).sum(0)
    f_ring = -(f_rd[:, None] * er).sum(0) + (f_rb[:, None] * erb).sum(0)
    q_sun = rbs * np.sum(f_sb - f_sd)
    q_ring = rbr * np.sum(f_rb - f_rd)
    fz = sa_s * (f_sd + f_sb) - sa_r * (f_rd + f_rb)
    fe = ca_s * (f_sd - f_sb) + ca_r * (f_rd - f_rb)
    q_pl = rbp * (f_sb - f_sd) + rbp * (f_rd - f_rb)

    # --- planet bearings (carrier pin <-> planet), planet local axes ---------------------------
    xc, yc = d[L.CARRIER]
    xcv, ycv = dv[L.CARRIER]
    dcr = xc * psi_c + yc * psi_s
    dct = -xc * psi_s + yc * psi_c
    rel_r = zeta - dcr - PL[:, L.L_PIN_R]
    rel_t = eta - dct - PL[:, L.L_PIN_T]
    relv_r = zv - (xcv * psi_c + ycv * psi_s)
    relv_t = ev - (-xcv * psi_s + ycv * psi_c)
    if P[L.P_NROLL] > 0:
        # rolling elements (seed 003): F = sum_i K <rel . e_i - gap>_+^n, e_i at the cage angle
        z = int(P[L.P_NROLL])
        alpha = P[L.P_CAGE] * phi[:, None] + 2 * math.pi * np.arange(z)[None, :] / z
        comp = rel_r[:, None] * np.cos(alpha) + rel_t[:, None] * np.sin(alpha) - P[L.P_GAP_P]
        comp = np.maximum(comp, 0.0)
        n_e = P[L.P_NEXP]
        fk = P[L.P_KROLL] * comp ** n_e
        hit = np.any(comp > 0.0, axis=1)
        fb_r = -np.sum(fk * np.cos(alpha), axis=1) - np.where(hit, P[L.P_CPR] * relv_r, 0.0)
        fb_t = -np.sum(fk * np.sin(alpha), axis=1) - np.where(hit, P[L.P_CPT] * relv_t, 0.0)
        pe += np.sum(P[L.P_KROLL] * comp ** (n_e + 1.0) / (n_e + 1.0))
        pd += np.sum(np.where(hit, P[L.P_CPR] * relv_r ** 2 + P[L.P_CPT] * relv_t ** 2, 0.0))
    else:
        pen_r, pen_t, on_b = _clearance(rel_r, rel_t, P[L.P_GAP_P])
        fb_r = -np.where(on_b, P[L.P_KPR] * pen_r + P[L.P_CPR] * relv_r, 0.0)
        fb_t = -np.where(on_b, P[L.P_KPT] * pen_t + P[L.P_CPT] * relv_t, 0.0)
        pe += 0.5 * np.sum(P[L.P_KPR] * pen_r ** 2 + P[L.P_KPT] * pen_t ** 2)
        pd += np.sum(np.where(on_b, P[L.P_CPR] * relv_r ** 2 + P[L.P_CPT] * relv_t ** 2, 0.0))
    fz = fz + fb_r
    fe = fe + fb_t
    # reaction on the carrier, back to carrier axes
    f_carrier = -np.array([np.sum(fb_r * psi_c - fb_t * psi_s), np.sum(fb_r * psi_s + fb_t * psi_c)])

    # --- moment the internal forces exert on the carrier (Lagrange form, see module doc) -------
    m_int = -(q_sun + q_ring + np.sum(q_pl)
              + _cross(d[L.SUN], f_sun) + _cross(d[L.RING], f_ring) + _cross(d[L.CARRIER], f_carrier)
              + np.sum((rc + zeta) * fe - eta * fz))

    # --- seed 000's topology: the carrier bearing between carrier and ring ---------------------
    # It loads both members but not the carrier's equation (so after m_int): its law is in housing
    # axes, so its potential depends on theta_c and its damper on theta_c', and in the Lagrange
    # equation of theta_c those terms cancel the moment (q_c - q_r) x F (docs/dynamics.md "The carrier
    # equation"), as for a housing bearing.
    cb_ring = P[L.P_CB_RING] > 0.0
    if cb_ring:
        fb, e, p = _radial_bearing(C[L.CARRIER], d[L.CARRIER] - d[L.RING], dv[L.CARRIER] - dv[L.RING], cs, sn, w_c)
        pe += e
        pd += p
        f_carrier = f_carrier + fb
        f_ring = f_ring - fb

    # --- central members: housing bearings, shafts, gravity, unbalance -------------------------
    f_int = {L.CARRIER: f_carrier, L.RING: f_ring, L.SUN: f_sun}
    q_int = {L.CARRIER: 0.0, L.RING: q_ring, L.SUN: q_sun}
    shaft = np.zeros(3)
    # the profile error's power: the flanks' potentials depend on the clock through e(tau) too, which the
    # law takes as prescribed, so e' does work from outside: -F_k e' (drive), +F_k e' (back)
    ev_s, ev_r = profile_error_rates(P, PL, ET, tau_s, tau_r, P[L.P_ZS] * phiv_rel[L.SUN] / TWO_PI,
                                     -P[L.P_ZR] * phiv_rel[L.RING] / TWO_PI)
    p_ext = float(np.sum((spring["sb"] - spring["sd"]) * ev_s + (spring["rb"] - spring["rd"]) * ev_r))
    f_tot = {}
    for j in range(3):
        if cb_ring and j == L.CARRIER:
            fb = np.zeros(2)    # the carrier's bearing is the internal one above
        else:
            fb, e, p = _radial_bearing(C[j], d[j], dv[j], cs, sn, w_c)
            pe += e
            pd += p
        w_abs = thv[j] + om[2]
        ang = phi_rel[j] + C[j, L.C_UNB_PH]
        f_unb = C[j, L.C_M] * C[j, L.C_UNB] * w_abs * w_abs * np.array([math.cos(ang), math.sin(ang)])
        f_tot[j] = f_int[j] + fb + C[j, L.C_M] * g[:2] + f_unb
        if MODE[j] == L.MODE_COUPLED:
            twist = tref[j] - th[j]
            slip = U[L.U_SPEED + j] - thv[j]
            shaft[j] = C[j, L.C_KT] * twist + C[j, L.C_CT] * slip
            pe += 0.5 * C[j, L.C_KT] * twist ** 2
            pd += C[j, L.C_CT] * slip ** 2
            p_ext += shaft[j] * U[L.U_SPEED + j]
        elif MODE[j] == L.MODE_TORQUE:
            shaft[j] = U[L.U_TORQUE + j]
            p_ext += shaft[j] * thv[j]

    # --- rotations ---------------------------------------------------------------------------------
    acc_c = (shaft[L.CARRIER] + m_int) / C[L.CARRIER, L.C_I] - om_dot_z
    a[2] = acc_c
    a[5] = (q_int[L.RING] + shaft[L.RING]) / C[L.RING, L.C_I] - om_dot_z
    a[8] = (q_int[L.SUN] + shaft[L.SUN]) / C[L.SUN, L.C_I] - om_dot_z
    a[11::3] = q_pl / P[L.P_IP] - acc_c - om_dot_z
    dw_z = om_dot_z + acc_c

    # --- translations ------------------------------------------------------------------------------
    for j in range(3):
        a[3 * j:3 * j + 2] = f_tot[j] / C[j, L.C_M] - frame_acceleration(d[j], dv[j], a0, w_xy, w_z, dw_z)
    mp = P[L.P_MP]
    # planet n in its local axes (e_r, e_t)
    def local(vec):
        return vec[0] * psi_c + vec[1] * psi_s, -vec[0] * psi_s + vec[1] * psi_c
    g_r, g_t = local(g)
    a0_r, a0_t = local(a0)
    wl_r, wl_t = local(w_xy)
    pr, pt = rc + zeta, eta
    dot = wl_r * pr + wl_t * pt
    w_abs_p = w_c + om[2] + phv
    ang = phi + PL[:, L.L_UNB_PH]
    unb = mp * PL[:, L.L_UNB] * w_abs_p ** 2
    fr_tot = fz + mp * g_r + unb * np.cos(ang)
    ft_tot = fe + mp * g_t + unb * np.sin(ang)
    a[9::3] = fr_tot / mp - (a0_r - dw_z * pt + wl_r * dot - w2 * pr - 2.0 * w_z * ev)
    a[10::3] = ft_tot / mp - (a0_t + dw_z * pr + wl_t * dot - w2 * pt + 2.0 * w_z * zv)

    # --- energy: the housing frame's (every velocity relative to the housing) ----------------------
    ke = 0.5 * (C[L.CARRIER, L.C_I] * w_c ** 2 + C[L.RING, L.C_I] * thv[1] ** 2 + C[L.SUN, L.C_I] * thv[2] ** 2
                + P[L.P_IP] * np.sum((w_c + phv) ** 2))
    for j in range(3):
        vx, vy = dv[j][0] - w_c * d[j][1], dv[j][1] + w_c * d[j][0]
        ke += 0.5 * C[j, L.C_M] * (vx * vx + vy * vy)
    ke += 0.5 * mp * np.sum((zv - w_c * pt) ** 2 + (ev + w_c * pr) ** 2)

    # --- a moving housing's work (docs/three-d-dynamics.md "The work of a moving housing") ---------
    # The kinetic energy above is the housing frame's, in which each body feels gravity and the
    # housing's fictitious loads; none has a potential in the record, so their power is external.  The
    # planar bodies lie in z = 0 and move in it (r_z = u_z = 0, so the transverse angular acceleration
    # does no work here).  Each spin's equation carries -I Omega_z' (I (w + Omega_z)' = T), which works
    # at the spin's speed relative to the housing.
    if has_base_motion(U):
        om_dot = to_carrier(U[L.U_OMEGA_DOT:L.U_OMEGA_DOT + 3])
        for j in range(3):
            r = np.array([d[j][0], d[j][1], 0.0])
            u = np.array([dv[j][0] - w_c * d[j][1], dv[j][1] + w_c * d[j][0], 0.0])
            p_ext += housing_frame_power(C[j, L.C_M], r, u, g, a0, om, om_dot)
        for k in range(n):   # each planet in its own axes (e_r, e_t, z) at psi_k
            cp, sp = psi_c[k], psi_s[k]

            def planet_axes(vec):
                return np.array([vec[0] * cp + vec[1] * sp, -vec[0] * sp + vec[1] * cp, vec[2]])

            r = np.array([pr[k], pt[k], 0.0])
            u = np.array([zv[k] - w_c * pt[k], ev[k] + w_c * pr[k], 0.0])
            p_ext += housing_frame_power(mp, r, u, planet_axes(g), planet_axes(a0), planet_axes(om), planet_axes(om_dot))
        spins = (C[L.CARRIER, L.C_I] * w_c + C[L.RING, L.C_I] * thv[L.RING] + C[L.SUN, L.C_I] * thv[L.SUN]
                 + P[L.P_IP] * np.sum(w_c + phv))
        p_ext -= om_dot_z * spins

    rec = {
        "f_sun": f_sd, "f_sun_back": f_sb, "f_ring": f_rd, "f_ring_back": f_rb,
        "delta_sun": del_s, "delta_sun_b": del_sb, "delta_ring": del_r, "delta_ring_b": del_rb, "bearing_radial": -fb_r, "bearing_tangential": -fb_t,
        "shaft": shaft, "kinetic_energy": ke, "potential_energy": pe,
        "external_power": p_ext, "dissipated_power": pd,
    }
    return a, rec


def record_row(t, q, v, a, rec) -> np.ndarray:
    """One recorded row in the kernel's layout (layout.record_width columns)."""
    return np.concatenate([[t], q, v, a, rec["f_sun"], rec["f_sun_back"], rec["f_ring"], rec["f_ring_back"],
                           rec["delta_sun"], rec["delta_sun_b"], rec["delta_ring"], rec["delta_ring_b"],
                           rec["bearing_radial"], rec["bearing_tangential"],
                           rec["shaft"], [rec["kinetic_energy"], rec["potential_energy"], rec["external_power"],
                                          rec["dissipated_power"]]])


def track_maxima(aux, q, rec, P):
    """gm_kernel.c track_maxima in numpy (same layout, same rules)."""
    n = rec["f_sun"].shape[0]
    n2 = 2 * n
    cyc = math.floor(P[L.P_ZS] * (q[8] - q[2]) / TWO_PI)
    if cyc != aux[0]:
        if not math.isnan(aux[0]):
            aux[1 + n2:1 + 2 * n2] = aux[1:1 + n2]
            aux[1 + 3 * n2] = 1.0
        aux[1:1 + n2] = 0.0
        aux[0] = cyc
    b = P[L.P_LOADED_B] > 0.0
    f = np.concatenate([rec["f_sun_back"] if b else rec["f_sun"], rec["f_ring_back"] if b else rec["f_ring"]])
    aux[1:1 + n2] = np.maximum(aux[1:1 + n2], f)
    aux[1 + 2 * n2:1 + 3 * n2] = np.maximum(aux[1 + 2 * n2:1 + 3 * n2], f)


# --- switching instants of stepped waves (gm_kernel.c jump_extremes; docs/dynamics.md) ----------

def loaded_flank(data, q, v, k, mesh):
    """Planet k's loaded flank on the sun (mesh 0) or ring (mesh 1) mesh at q, v -- single states
    or rows (states along the first axis), evaluate()'s formulas: (compression [m], the part of
    it linear in q -- no runout, static TE or offset -- whose time derivative is exactly the rate,
    the rate [m/s] (the damper's), the clock of its stiffness table [cycles])."""
    P, C, PL, ET = data.P, data.C, data.PL, data.ET
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    Lk = PL[k]
    i0 = L.planet_dof(k)
    loaded_b = P[L.P_LOADED_B] > 0.0
    j = L.SUN if mesh == 0 else L.RING
    phi_j = q[..., 3 * j + 2] - q[..., 2]
    phv_j = v[..., 3 * j + 2] - v[..., 2]
    ang = phi_j + C[j, L.C_RUN_PH]
    xm = q[..., 3 * j] + C[j, L.C_RUN] * np.cos(ang)
    ym = q[..., 3 * j + 1] + C[j, L.C_RUN] * np.sin(ang)
    zeta, eta, phi = q[..., i0], q[..., i0 + 1], q[..., i0 + 2]
    zv, ev, phv = v[..., i0], v[..., i0 + 1], v[..., i0 + 2]
    angp = phi + Lk[L.L_RUN_PH]
    rz = zeta + Lk[L.L_RUN] * np.cos(angp)
    re = eta + Lk[L.L_RUN] * np.sin(angp)
    rbp = P[L.P_RBP]
    has_te = P[L.P_HAS_TE] > 0.0
    if mesh == 0:
        sa, ca = P[L.P_SA_S], P[L.P_CA_S]
        tau = P[L.P_ZS] * phi_j / TWO_PI
        rot, rotv = P[L.P_RBS] * phi_j + rbp * phi, P[L.P_RBS] * phv_j + rbp * phv
        te = _lookup(ET[L.E_SUN], tau - Lk[L.L_GS], _cubic(P, L.E_SUN, te=True)) if has_te else 0.0
        vx, vy = v[..., 6], v[..., 7]
        if not loaded_b:
            comp = Lk[L.L_ES_X] * xm + Lk[L.L_ES_Y] * ym - rz * sa - re * ca + rot - te - P[L.P_BA_S]
            lin = Lk[L.L_ES_X] * q[..., 6] + Lk[L.L_ES_Y] * q[..., 7] - zeta * sa - eta * ca + rot
            rate = Lk[L.L_ES_X] * vx + Lk[L.L_ES_Y] * vy - zv * sa - ev * ca + rotv
            return comp, lin, rate, tau - Lk[L.L_GS]
        comp = -(Lk[L.L_ESB_X] * xm + Lk[L.L_ESB_Y] * ym + rz * sa - re * ca + rot - te + P[L.P_B_S])
        lin = -(Lk[L.L_ESB_X] * q[..., 6] + Lk[L.L_ESB_Y] * q[..., 7] + zeta * sa - eta * ca + rot)
        rate = -(Lk[L.L_ESB_X] * vx + Lk[L.L_ESB_Y] * vy + zv * sa - ev * ca + rotv)
        return comp, lin, rate, tau - Lk[L.L_GSB]
    sa, ca = P[L.P_SA_R], P[L.P_CA_R]
    tau = -P[L.P_ZR] * phi_j / TWO_PI
    rot, rotv = P[L.P_RBR] * phi_j - rbp * phi, P[L.P_RBR] * phv_j - rbp * phv
    te = _lookup(ET[L.E_RING], tau - Lk[L.L_GR], _cubic(P, L.E_RING, te=True)) if has_te else 0.0
    vx, vy = v[..., 3], v[..., 4]
    if not loaded_b:
        comp = Lk[L.L_ER_X] * xm + Lk[L.L_ER_Y] * ym + rz * sa - re * ca + rot - te - P[L.P_BA_R]
        lin = Lk[L.L_ER_X] * q[..., 3] + Lk[L.L_ER_Y] * q[..., 4] + zeta * sa - eta * ca + rot
        rate = Lk[L.L_ER_X] * vx + Lk[L.L_ER_Y] * vy + zv * sa - ev * ca + rotv
        return comp, lin, rate, tau - Lk[L.L_GR]
    comp = -(Lk[L.L_ERB_X] * xm + Lk[L.L_ERB_Y] * ym - rz * sa - re * ca + rot - te + P[L.P_B_R])
    lin = -(Lk[L.L_ERB_X] * q[..., 3] + Lk[L.L_ERB_Y] * q[..., 4] - zeta * sa - eta * ca + rot)
    rate = -(Lk[L.L_ERB_X] * vx + Lk[L.L_ERB_Y] * vy - zv * sa - ev * ca + rotv)
    return comp, lin, rate, tau - Lk[L.L_GRB]


def _contact_force(c, r, k, damping):
    """A flank's force at compression c and rate r: k c + damping r where the teeth touch, never
    pulling."""
    return np.where(c > 0.0, np.maximum(k * c + damping * r, 0.0), 0.0)


def jump_extremes(data, q0, v0, q1, v1, h, with_fraction=False):
    """The loaded flanks' forces at every switching instant of a stepped stiffness wave that a step
    crossed.

    A rectangular wave's largest force of a mesh cycle sits on its up-jump and falls steeply
    after it, so samples on the step grid read it up to one step late (docs/dynamics.md).  For
    each instant (``data.jumps``: the two ends of each jump's ramp in the table, found before the
    step average) that the flank's clock crossed between the step's ends (q0, v0) and (q1, v1),
    h apart, at the fraction th of the step given by the clock: the compression at the linearly
    interpolated coordinates with its linear part replaced by the cubic Hermite interpolant on the
    ends' values and rates (C1 across a jump, its rate exact; runout and static TE are smooth in
    the angles), the rate from the same interpolant, and the force with the table's stiffness at
    the instant.  One step or rows (states along the first axis, h per row).  Returns flat arrays
    (row, mesh index: sun-planet 1..N then ring-planet 1..N, force, sun-clock position of the
    instant [cycles]) in the kernel's order (mesh, planet, instant, row); ``with_fraction``: and
    the fraction of the step at each instant."""
    P = data.P
    jumps = getattr(data, "jumps", None)
    q0, v0, q1, v1 = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q0, v0, q1, v1))
    h = np.broadcast_to(np.asarray(h, dtype=float), (q0.shape[0],))
    n = data.PL.shape[0]
    out = [[], [], [], [], []]
    loaded_b = P[L.P_LOADED_B] > 0.0
    for mesh in ((0, 1) if jumps else ()):
        table = (L.K_SUN_BACK if loaded_b else L.K_SUN) if mesh == 0 else (L.K_RING_BACK if loaded_b else L.K_RING)
        if not len(jumps[table]):
            continue
        offset = (P[L.P_B_S] if loaded_b else P[L.P_BA_S]) if mesh == 0 else (P[L.P_B_R] if loaded_b else P[L.P_BA_R])
        if offset < 0.0:
            continue
        scale = P[L.P_KB_S if mesh == 0 else L.P_KB_R] if loaded_b else 1.0
        damping = P[L.P_CM_S if mesh == 0 else L.P_CM_R]
        for k in range(n):
            _, lin0, rate0, a0 = loaded_flank(data, q0, v0, k, mesh)
            _, lin1, rate1, a1 = loaded_flank(data, q1, v1, k, mesh)
            # the clock's place in its cycle and its advance over the step; the way to an instant
            # forward is in (0, 1], back in [0, 1) (gm_kernel.c: one floor per flank and step)
            f0 = a0 - np.floor(a0)
            da = a1 - a0
            for tau_j, k_j in jumps[table]:
                fwd = tau_j - f0
                fwd = np.where(fwd <= 0.0, fwd + 1.0, fwd)
                back = f0 - tau_j
                back = np.where(back < 0.0, back + 1.0, back)
                crossed = np.where(da > 0.0, fwd <= da, back < -da)
                hit = np.flatnonzero(crossed)
                if not len(hit):
                    continue
                th = np.where(da[hit] > 0.0, fwd[hit] / da[hit], back[hit] / -da[hit])
                qt = q0[hit] + th[:, None] * (q1[hit] - q0[hit])
                comp_t, lin_t, _, _ = loaded_flank(data, qt, v0[hit], k, mesh)
                hh = h[hit]
                t2, t3 = th * th, th * th * th
                hermite = ((2 * t3 - 3 * t2 + 1) * lin0[hit] + (t3 - 2 * t2 + th) * hh * rate0[hit]
                           + (-2 * t3 + 3 * t2) * lin1[hit] + (t3 - t2) * hh * rate1[hit])
                c = comp_t + (hermite - lin_t)
                r = ((6 * t2 - 6 * th) * lin0[hit] + (3 * t2 - 4 * th + 1) * hh * rate0[hit]
                     + (-6 * t2 + 6 * th) * lin1[hit] + (3 * t2 - 2 * th) * hh * rate1[hit]) / hh
                out[0].append(hit)
                out[1].append(np.full(len(hit), mesh * n + k))
                out[2].append(_contact_force(c, r, scale * k_j, damping))
                out[3].append(P[L.P_ZS] * (qt[:, 8] - qt[:, 2]) / TWO_PI)
                out[4].append(th)
    if not out[0]:
        empty = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0))
        return empty if with_fraction else empty[:4]
    res = tuple(np.concatenate(x) for x in out)
    return res if with_fraction else res[:4]


def loaded_forces_at(data, q, v, vp, rec, ks=None):
    """gm_kernel.c loaded_forces_at: rec's loaded-flank forces, evaluated at the predicted
    velocities vp (Verlet's end-of-step evaluation), moved to the velocities v, for the
    statistics of a stepped wave (whose acceleration jumps make vp first-order wrong there).
    Returns a copy of rec with "f_sun"/"f_ring" (or the back keys when flank B is loaded)
    replaced."""
    P, PL = data.P, data.PL
    loaded_b = P[L.P_LOADED_B] > 0.0
    out = dict(rec)
    for mesh in (0, 1):
        offset = (P[L.P_B_S] if loaded_b else P[L.P_BA_S]) if mesh == 0 else (P[L.P_B_R] if loaded_b else P[L.P_BA_R])
        if offset < 0.0:
            continue
        c = P[L.P_CM_S if mesh == 0 else L.P_CM_R]
        table = (L.K_SUN_BACK if loaded_b else L.K_SUN) if mesh == 0 else (L.K_RING_BACK if loaded_b else L.K_RING)
        gcol = (L.L_GSB if loaded_b else L.L_GS) if mesh == 0 else (L.L_GRB if loaded_b else L.L_GR)
        scale = (P[L.P_KB_S if mesh == 0 else L.P_KB_R]) if loaded_b else 1.0
        clock = P[L.P_ZS] * (q[8] - q[2]) / TWO_PI if mesh == 0 else -P[L.P_ZR] * (q[5] - q[2]) / TWO_PI
        fkey = ("f_sun" if mesh == 0 else "f_ring") + ("_back" if loaded_b else "")
        dkey = ("delta_sun" if mesh == 0 else "delta_ring") + ("_b" if loaded_b else "")
        comp = -(rec[dkey] + offset) if loaded_b else rec[dkey] - offset
        f = np.array(rec[fkey], dtype=float)
        for k in range(PL.shape[0]):
            if not comp[k] > 0.0:
                continue
            r = _loaded_rate(P, PL[k], v, k, mesh, loaded_b)
            if f[k] > 0.0:
                g = f[k] + c * (r - _loaded_rate(P, PL[k], vp, k, mesh, loaded_b))
                f[k] = g if g > 0.0 else 0.0
            else:
                if ks is not None and not math.isnan(ks[mesh * PL.shape[0] + k]):
                    k_t = scale * float(ks[mesh * PL.shape[0] + k])
                else:
                    k_t = scale * float(_lookup(data.KT[table], clock - PL[k, gcol], _cubic(data.P, table)))
                f[k] = float(_contact_force(comp[k], r, k_t, c))
        out[fkey] = f
    return out


def _box_moments(jt, c, w):
    """gm_kernel.c box_moments: the mean over [c - w/2, c + w/2] [cycles] of a flat stepped wave
    (levels between the middles of its jump ramps, ``jt`` its instants) and its first moment
    about c."""
    nm = len(jt) // 2
    mids = [0.5 * (jt[2 * j][0] + jt[2 * j + 1][0]) for j in range(nm)]
    a = c - 0.5 * w
    base = math.floor(a)
    f = a - base
    j, lo = nm - 1, base + mids[nm - 1] - 1.0
    for jj in range(nm):
        if mids[jj] <= f:
            j, lo = jj, base + mids[jj]
    u, s0, s1, level = -0.5 * w, 0.0, 0.0, jt[2 * j + 1][1]
    for _ in range(2 * nm + 2):
        jn = 0 if j + 1 == nm else j + 1
        gap = mids[jn] - mids[j]
        if gap <= 0.0:
            gap += 1.0
        nxt = lo + gap - c
        end = nxt if nxt < 0.5 * w else 0.5 * w
        s0 += level * (end - u)
        s1 += level * 0.5 * (end * end - u * u)
        if not nxt < 0.5 * w:
            break
        u, lo, j = nxt, lo + gap, jn
        level = jt[2 * j + 1][1]
    return s0 / w, s1 / w


def sample_forces(data, q, v, rec, h):
    """gm_kernel.c gm_sample_forces: a stepped wave's loaded-flank forces as Verlet's step samples
    record them, their average over one step around the sample (data.box_cycles of the mesh
    clock): kbar delta + (m1 / clock rate + c) rate, kbar and m1 the mean and first moment of the
    wave's exact levels over the window.  A sample of the exact force delays each jump to the next
    grid point by a different amount for each planet, which breaks the cancellation of the
    planets' lines in the samples.  Returns a copy of rec with the stepped loaded keys replaced."""
    P, PL = data.P, data.PL
    loaded_b = P[L.P_LOADED_B] > 0.0
    always = P[L.P_ALWAYS] > 0.0
    out = dict(rec)
    if not h > 0.0:
        return out
    for mesh in (0, 1):
        offset = (P[L.P_B_S] if loaded_b else P[L.P_BA_S]) if mesh == 0 else (P[L.P_B_R] if loaded_b else P[L.P_BA_R])
        table = (L.K_SUN_BACK if loaded_b else L.K_SUN) if mesh == 0 else (L.K_RING_BACK if loaded_b else L.K_RING)
        if offset < 0.0 or not data.jumps[table]:
            continue
        c = P[L.P_CM_S if mesh == 0 else L.P_CM_R]
        gcol = (L.L_GSB if loaded_b else L.L_GS) if mesh == 0 else (L.L_GRB if loaded_b else L.L_GR)
        scale = (P[L.P_KB_S if mesh == 0 else L.P_KB_R]) if loaded_b else 1.0
        zc, jc = (P[L.P_ZS], 8) if mesh == 0 else (-P[L.P_ZR], 5)
        clock = zc * (q[jc] - q[2]) * _SubSteps.INV_TWO_PI
        clock_rate = zc * (v[jc] - v[2]) * _SubSteps.INV_TWO_PI
        w = abs(clock_rate) * h
        if not (0.0 < w < 1.0):
            continue
        fkey = ("f_sun" if mesh == 0 else "f_ring") + ("_back" if loaded_b else "")
        dkey = ("delta_sun" if mesh == 0 else "delta_ring") + ("_b" if loaded_b else "")
        comp = -(rec[dkey] + offset) if loaded_b else rec[dkey] - offset
        f = np.zeros(PL.shape[0])
        for k in range(PL.shape[0]):
            if not (comp[k] > 0.0 or always):
                continue
            kbar, m1 = _box_moments(data.jumps[table], clock - PL[k, gcol], w)
            r = _loaded_rate(P, PL[k], v, k, mesh, loaded_b)
            moment = m1 / clock_rate if clock_rate != 0.0 else 0.0
            g = scale * (kbar * comp[k] + moment * r) + c * r
            f[k] = 0.0 if (g < 0.0 and not always) else g
        out[fkey] = f
    return out


def evaluate_sampled(q, v, tref, U, data, h):
    """gm_kernel.c gm_evaluate_sampled: evaluate() at (q, v) for a row of a stepped wave, each
    stepped flank's stiffness the one giving its step-averaged force (sample_forces), so the row's
    accelerations are those of the step-averaged forces too (a sample of the exact accelerations
    aliases the jumps as the forces' would)."""
    P, n = data.P, data.PL.shape[0]
    loaded_b = P[L.P_LOADED_B] > 0.0
    ks = np.full(2 * n, math.nan)
    for mesh in ((0, 1) if h > 0.0 else ()):
        offset = (P[L.P_B_S] if loaded_b else P[L.P_BA_S]) if mesh == 0 else (P[L.P_B_R] if loaded_b else P[L.P_BA_R])
        table = (L.K_SUN_BACK if loaded_b else L.K_SUN) if mesh == 0 else (L.K_RING_BACK if loaded_b else L.K_RING)
        if offset < 0.0 or not data.jumps[table]:
            continue
        zc, jc = (P[L.P_ZS], 8) if mesh == 0 else (-P[L.P_ZR], 5)
        clock_rate = zc * (v[jc] - v[2]) * _SubSteps.INV_TWO_PI
        w = abs(clock_rate) * h
        if not (0.0 < w < 1.0):
            continue
        for k in range(n):
            comp, _, rate, clock = (float(x) for x in loaded_flank(data, q, v, k, mesh))
            kbar, m1 = _box_moments(data.jumps[table], clock, w)
            ks[mesh * n + k] = kbar + (m1 / clock_rate) * rate / comp if comp != 0.0 else kbar
    return evaluate(q, v, tref, U, data, ks)


def _loaded_rate(P, Lk, v, k, mesh, loaded_b):
    """gm_kernel.c loaded_rate: the loaded flank's rate of planet k at velocities v."""
    i0 = L.planet_dof(k)
    zv, ev, phv = v[i0], v[i0 + 1], v[i0 + 2]
    if mesh == 0:
        rotv = P[L.P_RBS] * (v[8] - v[2]) + P[L.P_RBP] * phv
        if loaded_b:
            return -(Lk[L.L_ESB_X] * v[6] + Lk[L.L_ESB_Y] * v[7] + zv * P[L.P_SA_S] - ev * P[L.P_CA_S] + rotv)
        return Lk[L.L_ES_X] * v[6] + Lk[L.L_ES_Y] * v[7] - zv * P[L.P_SA_S] - ev * P[L.P_CA_S] + rotv
    rotv = P[L.P_RBR] * (v[5] - v[2]) - P[L.P_RBP] * phv
    if loaded_b:
        return -(Lk[L.L_ERB_X] * v[3] + Lk[L.L_ERB_Y] * v[4] - zv * P[L.P_SA_R] - ev * P[L.P_CA_R] + rotv)
    return Lk[L.L_ER_X] * v[3] + Lk[L.L_ER_Y] * v[4] + zv * P[L.P_SA_R] - ev * P[L.P_CA_R] + rotv


def _fold_jumps(aux, n, hits, mode):
    """gm_kernel.c fold_jumps on the twin's aux (maxima only: the twin keeps no interval
    statistics).  hits: list of [mesh index or -1 once folded, force, cycle]."""
    n2 = 2 * n
    for hit in hits:
        e, f, cyc = hit
        if e < 0 or (mode == 1 and cyc != aux[0]):
            continue
        if mode != 2:
            aux[1 + e] = max(aux[1 + e], f)
        aux[1 + 2 * n2 + e] = max(aux[1 + 2 * n2 + e], f)
        hit[0] = -1


def _step_jumps(data, q0, v0, q1, v1, h):
    _, mesh, force, clock = jump_extremes(data, q0, v0, q1, v1, h)
    return [[int(e), float(f), float(math.floor(c))] for e, f, c in zip(mesh, force, clock)]


def integrate(state, t0, h, n_steps, U, data, record_every=1, method="verlet", aux=None, instants=None):
    """n_steps of h seconds from state (q, v, tref): returns (new state, records).
    ``method`` "verlet" or "rk4", exactly as gm_kernel.c's gm_integrate_verlet / gm_integrate_rk4.
    ``instants``: a list that receives the forces at a stepped wave's switching instants, (time,
    sun mesh clock, flank, force) each (gm_model.c gm_set_instant_log)."""
    if aux is None:
        aux = np.full(L.aux_width(data.PL.shape[0]), 0.0)
        aux[0] = math.nan
    if method == "verlet":
        return _integrate_verlet(state, t0, h, n_steps, U, data, record_every, aux, instants)
    nq = data.n_q
    q, v, tref = state[:nq].copy(), state[nq:2 * nq].copy(), state[2 * nq:2 * nq + 3].copy()
    speed = U[L.U_SPEED:L.U_SPEED + 3]
    rows = []
    n = data.PL.shape[0]
    hits = []
    if len(aux) > L.aux_resume_offset(n):
        aux[L.aux_resume_offset(n)] = 0.0      # RK4 restarts from the true velocities
    for k in range(n_steps):
        t = t0 + k * h
        a1, rec = evaluate(q, v, tref, U, data)
        track_maxima(aux, q, rec, data.P)
        _fold_jumps(aux, n, hits, 0)           # the last step's, of a new cycle
        q_start, v_start = q, v
        if k % record_every == 0:
            rows.append(record_row(t, q, v, a1, rec))
        q2, v2 = q + 0.5 * h * v, v + 0.5 * h * a1
        a2, _ = evaluate(q2, v2, tref + 0.5 * h * speed, U, data)
        q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * a2
        a3, _ = evaluate(q3, v3, tref + 0.5 * h * speed, U, data)
        q4, v4 = q + h * v3, v + h * a3
        a4, _ = evaluate(q4, v4, tref + h * speed, U, data)
        q = q + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
        v = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        tref = tref + h * speed
        hits = _step_jumps(data, q_start, v_start, q, v, h)
        if instants is not None and hits:
            _, mesh, force, clock, th = jump_extremes(data, q_start, v_start, q, v, h, with_fraction=True)
            instants.extend((t + float(f) * h, float(c), int(e), float(x)) for e, x, c, f in zip(mesh, force, clock, th))
        _fold_jumps(aux, n, hits, 1)
    _fold_jumps(aux, n, hits, 2)                 # the call's end sample is the next call's first
    out = np.concatenate([q, v, tref])
    return out, (np.array(rows) if rows else np.zeros((0, 0)))


class _SubSteps:
    """gm_kernel.c substep_t: the loaded flanks of a stepped wave, the bracket of switching
    instants (the middles of the table's jump ramps, absolute clocks) around each flank's clock and
    the level inside it, which Verlet holds over the sub-steps between instants."""

    INV_TWO_PI = 1.0 / TWO_PI

    def __init__(self, data, q):
        P, n = data.P, data.PL.shape[0]
        loaded_b = P[L.P_LOADED_B] > 0.0
        self.n = n
        self.ks = np.full(2 * n, math.nan)
        self.flanks = []      # [slot, table, zc, off, jcol]
        self.jlo, self.lo, self.hi = [], [], []
        self.mids, self.levels = {}, {}
        for mesh in (0, 1):
            table = (L.K_SUN_BACK if loaded_b else L.K_SUN) if mesh == 0 else (L.K_RING_BACK if loaded_b else L.K_RING)
            jt = data.jumps[table] if data.jumps else []
            nm = len(jt) // 2
            if nm == 0:
                continue
            offset = (P[L.P_B_S] if loaded_b else P[L.P_BA_S]) if mesh == 0 else (P[L.P_B_R] if loaded_b else P[L.P_BA_R])
            if offset < 0.0:
                continue
            self.mids[table] = [0.5 * (jt[2 * j][0] + jt[2 * j + 1][0]) for j in range(nm)]
            self.levels[table] = [(jt[2 * j][1], jt[2 * j + 1][1]) for j in range(nm)]
            gcol = (L.L_GSB if loaded_b else L.L_GS) if mesh == 0 else (L.L_GRB if loaded_b else L.L_GR)
            for k in range(n):
                fl = [mesh * n + k, table, P[L.P_ZS] if mesh == 0 else -P[L.P_ZR], data.PL[k, gcol], 8 if mesh == 0 else 5]
                self.flanks.append(fl)
                c = self.clock(len(self.flanks) - 1, q)
                base = math.floor(c)
                f = c - base
                mids = self.mids[table]
                j, lo = nm - 1, base + mids[nm - 1] - 1.0
                for jj in range(nm):
                    if mids[jj] <= f:
                        j, lo = jj, base + mids[jj]
                jn = 0 if j + 1 == nm else j + 1
                gap = mids[jn] - mids[j]
                if gap <= 0.0:
                    gap += 1.0
                self.jlo.append(j)
                self.lo.append(lo)
                self.hi.append(lo + gap)
                self.ks[fl[0]] = self.levels[table][j][1]

    def clock(self, i, q):
        _, _, zc, off, j = self.flanks[i]
        return zc * (q[j] - q[2]) * self.INV_TWO_PI - off

    def next_instant(self, q, v, a, r):
        """gm_kernel.c next_instant: (s, [(flank, direction)]) of the first instant before r."""
        s_min, s_of = r, []
        for i, (_, _, zc, _, j) in enumerate(self.flanks):
            c = self.clock(i, q)
            w = zc * (v[j] - v[2]) * self.INV_TWO_PI
            al = zc * (a[j] - a[2]) * self.INV_TWO_PI
            s, d = math.inf, 0
            if w > 0.0:
                D = self.hi[i] - c
                disc = w * w + 2.0 * al * D
                if disc >= 0.0:
                    s = 0.0 if D <= 0.0 else 2.0 * D / (w + math.sqrt(disc))
                d = 1
            elif w < 0.0:
                D = self.lo[i] - c
                disc = w * w + 2.0 * al * D
                if disc >= 0.0:
                    s = 0.0 if D >= 0.0 else 2.0 * D / (w - math.sqrt(disc))
                d = -1
            s_of.append((s, d))
            s_min = min(s_min, s)
        if not s_min < r:
            return r, []
        tol = s_min + 1e-9 * r
        return s_min, [(i, d) for i, (s, d) in enumerate(s_of) if s <= tol and s < r]

    def cross(self, i, d):
        table = self.flanks[i][1]
        mids, levels = self.mids[table], self.levels[table]
        nm, j = len(mids), self.jlo[i]
        if d > 0:
            j = 0 if j + 1 == nm else j + 1
            jn = 0 if j + 1 == nm else j + 1
            gap = mids[jn] - mids[j]
            if gap <= 0.0:
                gap += 1.0
            self.lo[i] = self.hi[i]
            self.hi[i] = self.lo[i] + gap
            self.ks[self.flanks[i][0]] = levels[j][1]
        else:
            jp = nm - 1 if j == 0 else j - 1
            gap = mids[j] - mids[jp]
            if gap <= 0.0:
                gap += 1.0
            self.hi[i] = self.lo[i]
            self.lo[i] = self.hi[i] - gap
            self.ks[self.flanks[i][0]] = levels[j][0]
            j = jp
        self.jlo[i] = j


def _tail_mark(q, v) -> float:
    """A number in [1, 2) drawn from the bits of (q, v): Verlet's tail is used only by the call that
    starts from the state it was written with (gm_kernel.c tail_mark, there an FNV-1a hash; any
    hash of the bits does: a state set from outside between calls restarts from the true
    velocities)."""
    digest = hashlib.blake2b(np.ascontiguousarray(q, float).tobytes() + np.ascontiguousarray(v, float).tobytes(),
                             digest_size=8).digest()
    return 1.0 + (int.from_bytes(digest, "little") >> 12) * 2.0 ** -52


def _integrate_verlet(state, t0, h, n_steps, U, data, record_every, aux, instants=None):
    nq = data.n_q
    q, v, tref = state[:nq].copy(), state[nq:2 * nq].copy(), state[2 * nq:2 * nq + 3].copy()
    speed = U[L.U_SPEED:L.U_SPEED + 3]
    rows = []
    n = data.PL.shape[0]
    jumps = bool(getattr(data, "jumps", None))
    st = _SubSteps(data, q) if jumps else None
    ks = st.ks if jumps else None
    fcol = "f_sun_back" if data.P[L.P_LOADED_B] > 0.0 else "f_sun"
    fkeys = (fcol, fcol.replace("sun", "ring"))
    # a call continues the last call's step sequence from the velocities its last step evaluated
    # at, smooth and stepped waves alike (gm_kernel.c: the run does not depend on where the calls
    # cut it), when its state is the one the last call closed with (_tail_mark)
    tail = L.aux_resume_offset(n)
    resume = len(aux) > tail + nq and aux[tail] > 0.0 and aux[tail] == _tail_mark(q, v)
    if resume:
        v_last = aux[tail + 1:tail + 1 + nq].copy()
        a, rec = evaluate(q, v_last, tref, U, data, ks)
    else:
        a, rec = evaluate(q, v, tref, U, data, ks)
    if jumps:
        rec = sample_forces(data, q, v, rec, h)
    track_maxima(aux, q, rec, data.P)
    v_pred = v
    for k in range(n_steps):
        if k % record_every == 0:
            if jumps:   # a stepped wave's row: step samples, forces and accelerations alike
                a_row, rec = evaluate_sampled(q, v, tref, U, data, h)
                rows.append(record_row(t0 + k * h, q, v, a_row, rec))
            else:
                if k > 0 or resume:    # a row reads the true velocities (a resumed call opened at others)
                    _, rec = evaluate(q, v, tref, U, data)
                rows.append(record_row(t0 + k * h, q, v, a, rec))
        hits = []
        if not jumps:
            v_half = v + 0.5 * h * a
            v_pred = v + h * a
            q = q + h * v_half
            tref = tref + h * speed
            a, rec_end = evaluate(q, v_pred, tref, U, data)
            v = v_half + 0.5 * h * a
        else:
            # sub-steps ending on each switching instant inside the step (gm_kernel.c)
            r = h
            boundaries = 0
            while True:
                s, which = st.next_instant(q, v, a, r) if boundaries < 8 * n else (r, [])
                hs = s if which else r
                v_half = v + 0.5 * hs * a
                v_pred = v + hs * a
                q = q + hs * v_half
                tref = tref + hs * speed
                a, rec_end = evaluate(q, v_pred, tref, U, data, ks)
                v = v_half + 0.5 * hs * a
                if not which:
                    break
                clock = data.P[L.P_ZS] * (q[8] - q[2]) * _SubSteps.INV_TWO_PI
                tb = t0 + k * h + (h - r + hs)
                rec_end = loaded_forces_at(data, q, v, v_pred, rec_end, ks)
                for side in (0, 1):
                    if side == 1:
                        for i, d in which:
                            st.cross(i, d)
                        a, rec_end = evaluate(q, v, tref, U, data, ks)
                    for i, _ in which:
                        slot = st.flanks[i][0]
                        f = float(rec_end[fkeys[slot // n]][slot % n])
                        hits.append([slot, f, float(math.floor(clock))])
                        if instants is not None:
                            instants.append((tb, clock, slot, f))
                r -= hs
                boundaries += 1
        # the statistics read the step's end as its row would (sample_forces)
        if jumps:
            rec_end = sample_forces(data, q, v, rec_end, h)
        _fold_jumps(aux, n, hits, 1)
        track_maxima(aux, q, rec_end, data.P)
        _fold_jumps(aux, n, hits, 0)
    if len(aux) > tail + nq and n_steps > 0:
        aux[tail] = _tail_mark(q, v)
        aux[tail + 1:tail + 1 + nq] = v_pred
    out = np.concatenate([q, v, tref])
    return out, (np.array(rows) if rows else np.zeros((0, 0)))


def static_equilibrium(data, omega: dict, reference_angles, U) -> tuple[np.ndarray, float]:
    """The readable twin of the C model's start (gm_model.c static_equilibrium): the rigid-body
    speeds of the operating point ``omega`` (member -> rad/s, planet included) and the static
    deflections of the mean linear model (``linear_start``); on rolling-element planet bearings
    (``[planet] rollers``) that start is then solved again with the rollers' own law
    (``roller_start``; where they hold no equilibrium the linear start stays).  Returns (q, v, tref)
    and the highest natural frequency [rad/s] of the linear model's linearisation, sqrt(max |eig|)."""
    nq = data.n_q
    v = np.zeros(nq)
    v[2], v[5], v[8] = omega["carrier"], omega["ring"], omega["sun"]
    v[11::3] = omega["planet"] - omega["carrier"]
    tref = np.asarray(reference_angles, dtype=float)
    q, jac, scale = linear_start(data, v, tref, U)
    if data.P[L.P_NROLL] > 0.0:
        settled = roller_start(data, q, v, tref, U, scale, np.abs(np.diag(jac)))
        if settled is not None:
            q = settled
    return np.concatenate([q, v, tref]), float(np.sqrt(np.max(np.abs(np.linalg.eigvals(jac)))))


def linear_start(data, v, tref, U):
    """The static deflections of the mean linear model (``data.mean_linear()``: mean stiffness,
    loaded flanks engaged, no clearances, the linear planet bearing) at velocities v, by chord
    iterations on one central-difference Jacobian at q = 0.  Returns (q, that Jacobian, the steps
    it was taken with: 1e-6 m, rotations 1e-6 m at the member's radius)."""
    nq = data.n_q
    lin = data.mean_linear()
    q = np.zeros(nq)

    def residual(x):
        return evaluate(x, v, tref, U, lin)[0]

    scale = np.ones(nq) * 1e-6
    for j, r in ((0, lin.P[L.P_RC]), (1, lin.P[L.P_RBR]), (2, lin.P[L.P_RBS])):
        scale[3 * j + 2] = 1e-6 / r     # rotations: 1e-6 m at the member's radius
    scale[11::3] = 1e-6 / lin.P[L.P_RBP]
    jac = _jacobian(residual, q, scale)
    for _ in range(8):
        step, *_ = np.linalg.lstsq(jac, -residual(q), rcond=1e-12)
        q = q + step
        if np.max(np.abs(step / scale)) < 1e-9:
            break
    return q, jac, scale


def _jacobian(residual, q, steps):
    """d residual / d q by central differences of ``steps`` (one per coordinate)."""
    jac = np.empty((len(q), len(q)))
    for i, h in enumerate(steps):
        dq = np.zeros(len(q))
        dq[i] = h
        jac[:, i] = (residual(q + dq) - residual(q - dq)) / (2.0 * h)
    return jac


def roller_start_model(data):
    """The model whose equilibrium is the start on rolling-element planet bearings: the linear
    start's (``data.mean_linear()``) with the rollers and the bearing clearance of ``data``."""
    roll = data.mean_linear()
    roll.P[L.P_NROLL] = data.P[L.P_NROLL]
    roll.P[L.P_GAP_P] = data.P[L.P_GAP_P]
    return roll


def roller_start(data, q_linear, v, tref, U, scale, stiffness, max_steps=40):
    """The static start on the rolling-element planet bearings (the twin of gm_model.c
    nonlinear_start, planar roller law): the equilibrium of the linear start's model (mean stiffness,
    loaded flank engaged, no backlash) with the bearings' rollers -- each a unilateral spring
    K <delta . e_i - gap>^e at its cage angle, behind the bearing clearance -- in place of the linear
    bearing, by Newton from the linear start ``q_linear``.

    The roller forces are smooth while the set of loaded rollers stays the same and kink where one
    lifts off, so each Newton step takes the current loaded set's Jacobian (central differences of
    1e-3 of the start's ``scale``, small enough that only a roller within a nanometre of lift-off sees
    both sides) and is halved until the residual, measured as displacements (each acceleration over
    its coordinate's diagonal linear stiffness ``stiffness`` [1/s^2], in units of ``scale``), falls;
    that keeps it from cycling between loaded sets.  Returns q, or None when it does not settle
    (rollers that cannot hold a planet alone: the start then stays the linear bearing's, as the C
    model's)."""
    roll = roller_start_model(data)

    def residual(x):
        return evaluate(x, v, tref, U, roll)[0]

    floor = 1e-12 * np.max(stiffness)
    weight = 1.0 / (scale * np.where(stiffness > floor, stiffness, np.max(stiffness)))

    def misfit(r):
        return float(np.sum((r * weight) ** 2))

    q = np.array(q_linear, dtype=float)
    res = residual(q)
    merit = misfit(res)
    for _ in range(max_steps):
        step, *_ = np.linalg.lstsq(_jacobian(residual, q, 1e-3 * scale), -res, rcond=1e-12)
        alpha = 1.0
        for _ in range(40):
            trial = q + alpha * step
            res_trial = residual(trial)
            got = misfit(res_trial)
            if got <= (1.0 - 1e-4 * alpha) * merit:
                break
            alpha *= 0.5
        if not (math.isfinite(got) and got <= merit):
            break   # no descent left: round-off reached, or no equilibrium on the rollers
        q, res, merit = trial, res_trial, got
        if alpha == 1.0 and np.max(np.abs(step / scale)) < 1e-9:
            return q
    return q if math.sqrt(merit) < 1e-9 else None
