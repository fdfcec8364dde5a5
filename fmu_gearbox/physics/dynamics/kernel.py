"""Compiled kernel: the equations of :mod:`.reference`, written as scalar loops for numba.

Nothing here checks its input: the public path (:mod:`.simulator`) builds and validates every
array.  ``cache=True`` stores the machine code next to this file (``__pycache__``), so a second
process loads it instead of compiling again.  Keep this file and reference.py in step: the test
suite compares them to 1e-10 over nonlinear runs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import layout as L

TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI

# Module-level ints are compile-time constants for numba.
CARRIER, RING, SUN = L.CARRIER, L.RING, L.SUN


@njit(cache=True, inline="always")
def _lookup(table, tau):
    m = table.shape[0]
    x = (tau - math.floor(tau)) * m
    i = int(math.floor(x))
    w = x - i
    if i >= m:
        i = m - 1
    j = i + 1
    if j >= m:
        j = 0
    return table[i] + w * (table[j] - table[i])


@njit(cache=True, inline="always")
def _flank(comp, rate, k, c, always):
    """One flank in contact: compression ``comp`` [m] and its rate ``rate`` [m/s] (a back flank
    passes its penetration and minus its deflection rate) -> (force [N], spring energy [J],
    damper power [W]).  A contact cannot pull: when the damper would, the force is zero."""
    f = k * comp + c * rate
    if f < 0.0 and not always:
        f = 0.0
    return f, 0.5 * k * comp * comp, (f - k * comp) * rate


@njit(cache=True, inline="always")
def _dead_zone(x, y, gap):
    """Penetration (px, py) of a radial dead zone of width gap and whether it is in contact."""
    if gap <= 0.0:
        return x, y, True
    rr = math.sqrt(x * x + y * y)
    if rr > gap:
        sc = 1.0 - gap / rr
        return x * sc, y * sc, True
    return 0.0, 0.0, False


@njit(cache=True, error_model="numpy")
def evaluate(q, v, tref, U, P, C, PL, KT, ET, MODE, a, rec, want_rec, scratch):
    """Accelerations into ``a``; when ``want_rec`` the recorded values into ``rec``
    (the part of a record row after t, q, v, a)."""
    n = PL.shape[0]
    th_c = q[2]
    w_c = v[2]
    cs = math.cos(th_c)
    sn = math.sin(th_c)
    gx = cs * U[L.U_GRAVITY] + sn * U[L.U_GRAVITY + 1]
    gy = -sn * U[L.U_GRAVITY] + cs * U[L.U_GRAVITY + 1]
    wx = cs * U[L.U_OMEGA] + sn * U[L.U_OMEGA + 1]
    wy = -sn * U[L.U_OMEGA] + cs * U[L.U_OMEGA + 1]
    om_z = U[L.U_OMEGA + 2]
    om_dot_z = U[L.U_OMEGA_DOT + 2]
    a0x = cs * U[L.U_ACCEL] + sn * U[L.U_ACCEL + 1]
    a0y = -sn * U[L.U_ACCEL] + cs * U[L.U_ACCEL + 1]
    w_z = om_z + w_c
    w2 = wx * wx + wy * wy + w_z * w_z

    rbs = P[L.P_RBS]
    rbr = P[L.P_RBR]
    rbp = P[L.P_RBP]
    rc = P[L.P_RC]
    sa_s = P[L.P_SA_S]
    ca_s = P[L.P_CA_S]
    sa_r = P[L.P_SA_R]
    ca_r = P[L.P_CA_R]
    c_s = P[L.P_CM_S]
    c_r = P[L.P_CM_R]
    b_s = P[L.P_B_S]
    b_r = P[L.P_B_R]
    ba_s = P[L.P_BA_S]
    ba_r = P[L.P_BA_R]
    kpr = P[L.P_KPR]
    kpt = P[L.P_KPT]
    cpr = P[L.P_CPR]
    cpt = P[L.P_CPT]
    gap_p = P[L.P_GAP_P]
    always = P[L.P_ALWAYS] > 0.0
    has_te = P[L.P_HAS_TE] > 0.0
    n_roll = int(P[L.P_NROLL])
    k_roll = P[L.P_KROLL]
    n_exp = P[L.P_NEXP]
    cage = P[L.P_CAGE]
    c_step = 1.0
    s_step = 0.0
    if n_roll > 0:
        c_step = math.cos(TWO_PI / n_roll)
        s_step = math.sin(TWO_PI / n_roll)

    phi_s = q[8] - th_c
    phi_r = q[5] - th_c
    phv_s = v[8] - w_c
    phv_r = v[5] - w_c
    # Trigonometry only where an error is given: it is most of the cost of a call otherwise.
    xs_m = q[6]
    ys_m = q[7]
    if C[SUN, L.C_RUN] != 0.0:
        ang = phi_s + C[SUN, L.C_RUN_PH]
        xs_m += C[SUN, L.C_RUN] * math.cos(ang)
        ys_m += C[SUN, L.C_RUN] * math.sin(ang)
    xr_m = q[3]
    yr_m = q[4]
    if C[RING, L.C_RUN] != 0.0:
        ang = phi_r + C[RING, L.C_RUN_PH]
        xr_m += C[RING, L.C_RUN] * math.cos(ang)
        yr_m += C[RING, L.C_RUN] * math.sin(ang)
    tau_s = P[L.P_ZS] * phi_s * INV_TWO_PI
    tau_r = -P[L.P_ZR] * phi_r * INV_TWO_PI
    xc = q[0]
    yc = q[1]
    xcv = v[0]
    ycv = v[1]

    fsx = 0.0
    fsy = 0.0
    frx = 0.0
    fry = 0.0
    fcx = 0.0
    fcy = 0.0
    q_sun = 0.0
    q_ring = 0.0
    q_pl_sum = 0.0
    m_pl = 0.0
    pe = 0.0
    pd = 0.0
    mp = P[L.P_MP]
    ip = P[L.P_IP]

    # Planet loop, part 1: internal forces; the planet accelerations need acc_c, so forces are
    # kept in a[] slots temporarily (zeta -> f_r, eta -> f_t, phi -> Q).
    for k in range(n):
        i0 = L.N_CENTRAL_DOF + 3 * k
        zeta = q[i0]
        eta = q[i0 + 1]
        phi = q[i0 + 2]
        zv = v[i0]
        ev = v[i0 + 1]
        phv = v[i0 + 2]
        cp = PL[k, L.L_COS]
        sp = PL[k, L.L_SIN]
        rz = zeta
        re = eta
        if PL[k, L.L_RUN] != 0.0:
            angp = phi + PL[k, L.L_RUN_PH]
            rz += PL[k, L.L_RUN] * math.cos(angp)
            re += PL[k, L.L_RUN] * math.sin(angp)
        rot_s = rbs * phi_s + rbp * phi
        rot_r = rbr * phi_r - rbp * phi
        rotv_s = rbs * phv_s + rbp * phv
        rotv_r = rbr * phv_r - rbp * phv
        ts = tau_s - PL[k, L.L_GS]
        tr = tau_r - PL[k, L.L_GR]
        te_s = 0.0
        te_r = 0.0
        if has_te:
            te_s = _lookup(ET[L.E_SUN], ts)
            te_r = _lookup(ET[L.E_RING], tr)
        esx = PL[k, L.L_ES_X]
        esy = PL[k, L.L_ES_Y]
        erx = PL[k, L.L_ER_X]
        ery = PL[k, L.L_ER_Y]

        del_s = esx * xs_m + esy * ys_m - rz * sa_s - re * ca_s + rot_s - te_s
        del_r = erx * xr_m + ery * yr_m + rz * sa_r - re * ca_r + rot_r - te_r
        vel_s = esx * v[6] + esy * v[7] - zv * sa_s - ev * ca_s + rotv_s
        vel_r = erx * v[3] + ery * v[4] + zv * sa_r - ev * ca_r + rotv_r
        f_sd = 0.0
        if ba_s >= 0.0:
            da = del_s - ba_s
            if da > 0.0 or always:
                f_sd, e, p = _flank(da, vel_s, _lookup(KT[L.K_SUN], ts), c_s, always)
                pe += e
                pd += p
        f_rd = 0.0
        if ba_r >= 0.0:
            da = del_r - ba_r
            if da > 0.0 or always:
                f_rd, e, p = _flank(da, vel_r, _lookup(KT[L.K_RING], tr), c_r, always)
                pe += e
                pd += p
        f_sb = 0.0
        esbx = PL[k, L.L_ESB_X]
        esby = PL[k, L.L_ESB_Y]
        del_sb = esbx * xs_m + esby * ys_m + rz * sa_s - re * ca_s + rot_s - te_s
        if b_s >= 0.0:
            pen = -(del_sb + b_s)
            if pen > 0.0 or always:
                vel_sb = esbx * v[6] + esby * v[7] + zv * sa_s - ev * ca_s + rotv_s
                kb = P[L.P_KB_S] * _lookup(KT[L.K_SUN_BACK], tau_s - PL[k, L.L_GSB])
                f_sb, e, p = _flank(pen, -vel_sb, kb, c_s, always)
                pe += e
                pd += p
        f_rb = 0.0
        erbx = PL[k, L.L_ERB_X]
        erby = PL[k, L.L_ERB_Y]
        del_rb = erbx * xr_m + erby * yr_m - rz * sa_r - re * ca_r + rot_r - te_r
        if b_r >= 0.0:
            pen = -(del_rb + b_r)
            if pen > 0.0 or always:
                vel_rb = erbx * v[3] + erby * v[4] - zv * sa_r - ev * ca_r + rotv_r
                kb = P[L.P_KB_R] * _lookup(KT[L.K_RING_BACK], tau_r - PL[k, L.L_GRB])
                f_rb, e, p = _flank(pen, -vel_rb, kb, c_r, always)
                pe += e
                pd += p

        fsx += -f_sd * esx + f_sb * esbx
        fsy += -f_sd * esy + f_sb * esby
        frx += -f_rd * erx + f_rb * erbx
        fry += -f_rd * ery + f_rb * erby
        q_sun += rbs * (f_sb - f_sd)
        q_ring += rbr * (f_rb - f_rd)
        fz = sa_s * (f_sd + f_sb) - sa_r * (f_rd + f_rb)
        fe = ca_s * (f_sd - f_sb) + ca_r * (f_rd - f_rb)
        qp = rbp * (f_sb - f_sd) + rbp * (f_rd - f_rb)

        # planet bearing
        rel_r = zeta - (xc * cp + yc * sp) - PL[k, L.L_PIN_R]
        rel_t = eta - (-xc * sp + yc * cp) - PL[k, L.L_PIN_T]
        relv_r = zv - (xcv * cp + ycv * sp)
        relv_t = ev - (-xcv * sp + ycv * cp)
        fb_r = 0.0
        fb_t = 0.0
        if n_roll > 0:
            # rolling elements at cage angle + 2 pi i / Z from the radial axis
            ang0 = cage * phi
            ca = math.cos(ang0)
            sa = math.sin(ang0)
            hit = False
            for _ in range(n_roll):
                comp = rel_r * ca + rel_t * sa - gap_p
                if comp > 0.0:
                    fk = k_roll * comp ** n_exp
                    fb_r -= fk * ca
                    fb_t -= fk * sa
                    pe += k_roll * comp ** (n_exp + 1.0) / (n_exp + 1.0)
                    hit = True
                c_new = ca * c_step - sa * s_step
                sa = sa * c_step + ca * s_step
                ca = c_new
            if hit:
                fb_r -= cpr * relv_r
                fb_t -= cpt * relv_t
                pd += cpr * relv_r * relv_r + cpt * relv_t * relv_t
        else:
            pen_r, pen_t, on_b = _dead_zone(rel_r, rel_t, gap_p)
            if on_b:
                fb_r = -(kpr * pen_r + cpr * relv_r)
                fb_t = -(kpt * pen_t + cpt * relv_t)
                pe += 0.5 * (kpr * pen_r * pen_r + kpt * pen_t * pen_t)
                pd += cpr * relv_r * relv_r + cpt * relv_t * relv_t
        fz += fb_r
        fe += fb_t
        fcx -= fb_r * cp - fb_t * sp
        fcy -= fb_r * sp + fb_t * cp

        q_pl_sum += qp
        m_pl += (rc + zeta) * fe - eta * fz
        a[i0] = fz
        a[i0 + 1] = fe
        a[i0 + 2] = qp
        # the forces always (the cycle maxima use them), the rest only when recording
        rec[k] = f_sd
        rec[n + k] = f_sb
        rec[2 * n + k] = f_rd
        rec[3 * n + k] = f_rb
        if want_rec:
            rec[4 * n + k] = del_s
            rec[5 * n + k] = del_sb
            rec[6 * n + k] = del_r
            rec[7 * n + k] = del_rb
            rec[8 * n + k] = -fb_r
            rec[9 * n + k] = -fb_t

    m_int = -(q_sun + q_ring + q_pl_sum + (q[6] * fsy - q[7] * fsx) + (q[3] * fry - q[4] * frx)
              + (xc * fcy - yc * fcx) + m_pl)

    # Central members: housing bearings, shafts, gravity, unbalance.
    p_ext = 0.0
    sh0 = 0.0
    sh1 = 0.0
    sh2 = 0.0
    fx_tot = scratch[0]
    fy_tot = scratch[1]
    for j in range(3):
        dx = q[3 * j]
        dy = q[3 * j + 1]
        vx = v[3 * j] - w_c * dy
        vy = v[3 * j + 1] + w_c * dx
        hx = cs * dx - sn * dy
        hy = sn * dx + cs * dy
        hvx = cs * vx - sn * vy
        hvy = sn * vx + cs * vy
        px, py, on = _dead_zone(hx, hy, C[j, L.C_GAP])
        fhx = -C[j, L.C_KX] * px
        fhy = -C[j, L.C_KY] * py
        if on:
            fhx -= C[j, L.C_CX] * hvx
            fhy -= C[j, L.C_CY] * hvy
            pd += C[j, L.C_CX] * hvx * hvx + C[j, L.C_CY] * hvy * hvy
        pe += 0.5 * (C[j, L.C_KX] * px * px + C[j, L.C_KY] * py * py)
        fbx = cs * fhx + sn * fhy
        fby = -sn * fhx + cs * fhy
        ux = 0.0
        uy = 0.0
        if C[j, L.C_UNB] != 0.0:
            w_abs = v[3 * j + 2] + om_z
            angu = q[3 * j + 2] - th_c + C[j, L.C_UNB_PH]
            unb = C[j, L.C_M] * C[j, L.C_UNB] * w_abs * w_abs
            ux = unb * math.cos(angu)
            uy = unb * math.sin(angu)
        if j == SUN:
            fix = fsx
            fiy = fsy
        elif j == RING:
            fix = frx
            fiy = fry
        else:
            fix = fcx
            fiy = fcy
        fx_tot[j] = fix + fbx + C[j, L.C_M] * gx + ux
        fy_tot[j] = fiy + fby + C[j, L.C_M] * gy + uy
        sh = 0.0
        if MODE[j] == L.MODE_COUPLED:
            twist = tref[j] - q[3 * j + 2]
            slip = U[L.U_SPEED + j] - v[3 * j + 2]
            sh = C[j, L.C_KT] * twist + C[j, L.C_CT] * slip
            pe += 0.5 * C[j, L.C_KT] * twist * twist
            pd += C[j, L.C_CT] * slip * slip
            p_ext += sh * U[L.U_SPEED + j]
        elif MODE[j] == L.MODE_TORQUE:
            sh = U[L.U_TORQUE + j]
            p_ext += sh * v[3 * j + 2]
        if j == CARRIER:
            sh0 = sh
        elif j == RING:
            sh1 = sh
        else:
            sh2 = sh

    acc_c = (sh0 + m_int) / C[CARRIER, L.C_I] - om_dot_z
    a[2] = acc_c
    a[5] = (q_ring + sh1) / C[RING, L.C_I] - om_dot_z
    a[8] = (q_sun + sh2) / C[SUN, L.C_I] - om_dot_z
    dw_z = om_dot_z + acc_c

    for j in range(3):
        px = q[3 * j]
        py = q[3 * j + 1]
        pvx = v[3 * j]
        pvy = v[3 * j + 1]
        dot = wx * px + wy * py
        m = C[j, L.C_M]
        a[3 * j] = fx_tot[j] / m - (a0x - dw_z * py + wx * dot - w2 * px - 2.0 * w_z * pvy)
        a[3 * j + 1] = fy_tot[j] / m - (a0y + dw_z * px + wy * dot - w2 * py + 2.0 * w_z * pvx)

    ke = 0.0
    for k in range(n):
        i0 = L.N_CENTRAL_DOF + 3 * k
        cp = PL[k, L.L_COS]
        sp = PL[k, L.L_SIN]
        g_r = gx * cp + gy * sp
        g_t = -gx * sp + gy * cp
        a0_r = a0x * cp + a0y * sp
        a0_t = -a0x * sp + a0y * cp
        wl_r = wx * cp + wy * sp
        wl_t = -wx * sp + wy * cp
        pr = rc + q[i0]
        pt = q[i0 + 1]
        zv = v[i0]
        ev = v[i0 + 1]
        phv = v[i0 + 2]
        dot = wl_r * pr + wl_t * pt
        fr = a[i0] + mp * g_r
        ft = a[i0 + 1] + mp * g_t
        if PL[k, L.L_UNB] != 0.0:
            w_abs = w_c + om_z + phv
            angu = q[i0 + 2] + PL[k, L.L_UNB_PH]
            unb = mp * PL[k, L.L_UNB] * w_abs * w_abs
            fr += unb * math.cos(angu)
            ft += unb * math.sin(angu)
        a[i0] = fr / mp - (a0_r - dw_z * pt + wl_r * dot - w2 * pr - 2.0 * w_z * ev)
        a[i0 + 1] = ft / mp - (a0_t + dw_z * pr + wl_t * dot - w2 * pt + 2.0 * w_z * zv)
        a[i0 + 2] = a[i0 + 2] / ip - acc_c - om_dot_z
        if want_rec:
            ke += 0.5 * ip * (w_c + phv) * (w_c + phv)
            ke += 0.5 * mp * ((zv - w_c * pt) ** 2 + (ev + w_c * pr) ** 2)

    if want_rec:
        ke += 0.5 * (C[CARRIER, L.C_I] * w_c * w_c + C[RING, L.C_I] * v[5] * v[5] + C[SUN, L.C_I] * v[8] * v[8])
        for j in range(3):
            vx = v[3 * j] - w_c * q[3 * j + 1]
            vy = v[3 * j + 1] + w_c * q[3 * j]
            ke += 0.5 * C[j, L.C_M] * (vx * vx + vy * vy)
        b = L.R_PER_PLANET * n
        rec[b] = sh0
        rec[b + 1] = sh1
        rec[b + 2] = sh2
        rec[b + 3] = ke
        rec[b + 4] = pe
        rec[b + 5] = p_ext
        rec[b + 6] = pd


@njit(cache=True, inline="always")
def _write_row(r, t, q, v, a, rec):
    """One recorded row: t, q, v, a, then the recorded values."""
    nq = q.shape[0]
    r[0] = t
    for i in range(nq):
        r[1 + i] = q[i]
        r[1 + nq + i] = v[i]
        r[1 + 2 * nq + i] = a[i]
    base = 1 + 3 * nq
    for i in range(rec.shape[0]):
        r[base + i] = rec[i]


@njit(cache=True, inline="always")
def _store(state, q, v, tref):
    nq = q.shape[0]
    state[:nq] = q
    state[nq:2 * nq] = v
    state[2 * nq:] = tref


@njit(cache=True)
def track_maxima(aux, q, rec, P):
    """Mesh-cycle bookkeeping for load sharing from coarse communication steps.

    aux = [cycle, current-cycle max (sun N, ring N), last complete cycle max (2N), max since the
    call started (2N), 1 if a complete cycle exists]; forces of the loaded flank from rec.
    The cycle is the integer part of the sun mesh clock Z_s (theta_s - theta_c) / 2 pi.
    """
    n2 = (aux.shape[0] - 2) // 3
    n = n2 // 2
    cyc = math.floor(P[L.P_ZS] * (q[8] - q[2]) * INV_TWO_PI)
    if cyc != aux[0]:
        if not math.isnan(aux[0]):
            for i in range(n2):
                aux[1 + n2 + i] = aux[1 + i]
            aux[1 + 3 * n2] = 1.0
        for i in range(n2):
            aux[1 + i] = 0.0
        aux[0] = cyc
    off = n if P[L.P_LOADED_B] > 0.0 else 0   # flank B loaded: its forces follow flank A's in rec
    for k in range(n):
        fs = rec[off + k]
        fr = rec[2 * n + off + k]
        if fs > aux[1 + k]:
            aux[1 + k] = fs
        if fr > aux[1 + n + k]:
            aux[1 + n + k] = fr
        if fs > aux[1 + 2 * n2 + k]:
            aux[1 + 2 * n2 + k] = fs
        if fr > aux[1 + 2 * n2 + n + k]:
            aux[1 + 2 * n2 + n + k] = fr


@njit(cache=True, error_model="numpy")
def integrate(state, t0, h, n_steps, U, P, C, PL, KT, ET, MODE, out, record_every, aux):
    """RK4 over ``n_steps`` steps of ``h`` seconds, in place on ``state`` = (q, v, tref).

    Every ``record_every``-th step (from the first) writes a row into ``out``; returns the
    number of rows written.  A non-finite state stops the loop and returns -(step + 1).
    """
    nq = (state.shape[0] - 3) // 2
    q = state[:nq].copy()
    v = state[nq:2 * nq].copy()
    tref = state[2 * nq:].copy()
    a1 = np.empty(nq)
    a2 = np.empty(nq)
    a3 = np.empty(nq)
    a4 = np.empty(nq)
    qs = np.empty(nq)
    vs = np.empty(nq)
    ts = np.empty(3)
    n = PL.shape[0]
    rec = np.empty(L.R_PER_PLANET * n + L.N_R_SCALARS)
    scratch = np.empty((2, 3))
    v23 = np.empty(nq)
    rows = 0
    for step in range(n_steps):
        want = (step % record_every) == 0
        evaluate(q, v, tref, U, P, C, PL, KT, ET, MODE, a1, rec, want, scratch)
        track_maxima(aux, q, rec, P)
        if want:
            _write_row(out[rows], t0 + step * h, q, v, a1, rec)
            rows += 1
        hh = 0.5 * h
        for i in range(nq):
            qs[i] = q[i] + hh * v[i]
            vs[i] = v[i] + hh * a1[i]
        for j in range(3):
            ts[j] = tref[j] + hh * U[L.U_SPEED + j]
        evaluate(qs, vs, ts, U, P, C, PL, KT, ET, MODE, a2, rec, False, scratch)
        for i in range(nq):
            q2 = vs[i]
            qs[i] = q[i] + hh * q2
            vs[i] = v[i] + hh * a2[i]
            a4[i] = q2  # keep v2 (reused below)
        evaluate(qs, vs, ts, U, P, C, PL, KT, ET, MODE, a3, rec, False, scratch)
        # a4 holds v2; build stage 4 into qs/vs
        for i in range(nq):
            v3 = vs[i]
            q4 = q[i] + h * v3
            v4 = v[i] + h * a3[i]
            # accumulate the position update's v2 + v3 part now (v4 is known too)
            qs[i] = q4
            vs[i] = v4
            a4[i] = a4[i] + v3  # v2 + v3
        for j in range(3):
            ts[j] = tref[j] + h * U[L.U_SPEED + j]
        for i in range(nq):
            v23[i] = a4[i]
        evaluate(qs, vs, ts, U, P, C, PL, KT, ET, MODE, a4, rec, False, scratch)
        ok = True
        for i in range(nq):
            q[i] = q[i] + (h / 6.0) * (v[i] + 2.0 * v23[i] + vs[i])
            v[i] = v[i] + (h / 6.0) * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
            if not (math.isfinite(q[i]) and math.isfinite(v[i])):
                ok = False
        for j in range(3):
            tref[j] = tref[j] + h * U[L.U_SPEED + j]
        if not ok:
            _store(state, q, v, tref)
            return -(step + 1)
    _store(state, q, v, tref)
    return rows


@njit(cache=True, error_model="numpy")
def integrate_verlet(state, t0, h, n_steps, U, P, C, PL, KT, ET, MODE, out, record_every, aux):
    """Velocity Verlet (kick-drift-kick), one evaluation per step: same contract as integrate().

    Velocity-dependent forces (damping, Coriolis) in the closing kick are evaluated with the
    Euler-predicted velocity v + h a, which keeps the method second order.  The first
    acceleration of each call is evaluated afresh from (q, v), so a call depends only on the
    state and its inputs.
    """
    nq = (state.shape[0] - 3) // 2
    q = state[:nq].copy()
    v = state[nq:2 * nq].copy()
    tref = state[2 * nq:].copy()
    a = np.empty(nq)
    vp = np.empty(nq)
    n = PL.shape[0]
    rec = np.empty(L.R_PER_PLANET * n + L.N_R_SCALARS)
    scratch = np.empty((2, 3))
    rows = 0
    evaluate(q, v, tref, U, P, C, PL, KT, ET, MODE, a, rec, record_every <= n_steps, scratch)
    track_maxima(aux, q, rec, P)
    hh = 0.5 * h
    for step in range(n_steps):
        if (step % record_every) == 0:
            if step > 0:  # the row needs the recorded values at (q, v) itself
                evaluate(q, v, tref, U, P, C, PL, KT, ET, MODE, vp, rec, True, scratch)
            _write_row(out[rows], t0 + step * h, q, v, a, rec)
            rows += 1
        for i in range(nq):
            vh = v[i] + hh * a[i]
            vp[i] = v[i] + h * a[i]
            v[i] = vh
            q[i] = q[i] + h * vh
        for j in range(3):
            tref[j] = tref[j] + h * U[L.U_SPEED + j]
        evaluate(q, vp, tref, U, P, C, PL, KT, ET, MODE, a, rec, False, scratch)
        track_maxima(aux, q, rec, P)
        ok = True
        for i in range(nq):
            v[i] = v[i] + hh * a[i]
            if not (math.isfinite(q[i]) and math.isfinite(v[i])):
                ok = False
        if not ok:
            _store(state, q, v, tref)
            return -(step + 1)
    _store(state, q, v, tref)
    return rows
