"""Saltation matrices for the sampled monodromy (floquet.py): where a contact's force jumps as the
orbit crosses the contact's surface.

A flank's force is F = k c + c_m w while its compression c > 0 (clamped at 0: a contact cannot
pull), 0 otherwise -- csrc/model/gm_kernel.c, ``flank``: w is the flank's *geometric* rate (the
line-of-action velocities; the static transmission error's rate is not in it).  Where c crosses
0 the force jumps by c_m max(w, 0) -- at a re-entry with w > 0 and, as w is not c', also at a
loss where c falls (through a falling error) while the bodies still close (w > 0).  A loss
through the clamp (k c + c_m w reaching 0 while c > 0) and a re-entry through it are
continuous.  A vector field y' = f(t, y) with a jump f- -> f+ on the surface h(t, y) = 0 maps a
perturbation across it by the saltation matrix

    S = I + (f+ - f-) grad_y(h)^T / (dh/dt),      dh/dt = grad_y(h) . f- + dh/dt|_y  (= c' on the orbit)

(Aizerman & Gantmacher 1958; Leine & Nijmeijer 2004, "Dynamics and bifurcations of non-smooth
mechanical systems", ch. 3).  With y = (x, v), h = c(t, x) and the jump only in the acceleration,
S = [[I, 0], [L, I]], L = (a+ - a-) grad_x(c)^T / c'.  Where w = c' (no moving error) L is the
flank's damper row, -c_m M^-1 r r^T: the jump of df/dv, independent of c'.

Frozen Jacobians do not hold S: the sampled monodromy misjudges orbits whose flanks hit.  Here
each crossing between two samples is located on the orbit itself (the balance's Fourier series is
the state at any time), and the model is asked for each piece of S: the acceleration on both
sides of the surface (the model's own force law, whatever its clamp), the compression's gradient
(forward differences: c is linear in x but for the error's dependence on the mesh clock) and its
rate along the orbit.  Nothing here knows the mass matrix or the flank's row.

The 3-D line spring (docs/three-d-dynamics.md "Partial face contact") is a flank law of the same kind
along the face: the load per unit length <k w + c_m r>_+ / (2 a) where the compression w(s) = c + th s
of the face is positive.  A tilted flank (th != 0) touches at one end of its face, where c = -|th| a,
with its contact length, force, moment and their Jacobians all rising continuously from 0: no force
jumps there, and its change of contact state -- with c of one sign -- is located as a clamp change
(``clamp_changes``: no saltation).  Only an untilted flank (th = 0) keeps the flank law's step of the
damper c_m max(w, 0) at c = 0, the surface ``jumps`` saltates.  The moment no longer switches inside a
clamped stretch (it did while the tilting spring acted for c > 0 alone), so the flanks need no second
contact state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..dynamics import layout as L

_ROOT_ITERATIONS = 40         # Illinois steps at most (each one batched model call)
_SIDE = 1e-3                  # the states beside a crossing: this fraction of the sample interval away


@dataclass(frozen=True)
class Jump:
    """A crossing between samples ``k`` and ``k + 1`` (cyclic) at the fraction ``theta`` of that
    interval, of element ``element`` (a column of the contact state), with S = [[I, 0], [L, I]]."""

    k: int
    theta: float
    element: int
    L: np.ndarray
    rate: float = float("nan")          # the compression's rate along the orbit there [m/s] (a surface's)


def crossings(state: np.ndarray, compression: np.ndarray,
              surfaces: np.ndarray | None = None) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """(surface, clamp): the (k, element) of each interval (k, k + 1 cyclic) where an element's
    contact state changes -- with its compression changing sign (``surface``: the force may jump
    there) or of one sign (``clamp``: the force is continuous, only the Jacobian jumps).

    ``surfaces`` (m,) int, None: every column its own surface.  Columns with the same number
    share one compression (two states of one contact): a sign change seen by both in one interval is one crossing --
    one saltation, whose acceleration jump holds all that changes there -- kept once, at the
    first such column."""
    N = state.shape[0]
    nxt = np.roll(np.arange(N), -1)
    changed = state != state[nxt]
    sign_change = (compression > 0.0) != (compression[nxt] > 0.0)
    k, j = np.nonzero(changed & sign_change)
    kc, jc = np.nonzero(changed & ~sign_change)
    surface = list(zip(k.tolist(), j.tolist()))
    if surfaces is not None:
        seen, kept = set(), []
        for kk, jj in surface:                       # row-major: the first column of a surface first
            key = (kk, int(surfaces[jj]))
            if key not in seen:
                seen.add(key)
                kept.append((kk, jj))
        surface = kept
    return surface, list(zip(kc.tolist(), jc.tolist()))


_BISECTIONS = 12              # a clamp change located to 2^-12 of its interval


def clamp_changes(orbit: Callable, state: Callable, t_samples: np.ndarray, period_s: float,
                  found: list[tuple[int, int]]) -> list[Jump]:
    """Where each clamp change of ``found`` (``crossings``) happens inside its interval: by
    bisection of the contact state ``state(t, x, v)`` (K x m bool) on the orbit, all together
    (one model call a step).  The force is continuous there; the Jacobian jumps, and the frozen
    propagators' boundary in the middle of the interval would be an error first order in it."""
    if not found:
        return []
    N = t_samples.size
    dt = period_s / N
    ks = np.array([k for k, _ in found])
    js = np.array([j for _, j in found])
    sel = np.arange(ks.size)
    x0, v0 = orbit(t_samples[ks])
    s0 = state(t_samples[ks], x0, v0)[sel, js]
    lo, hi = np.zeros(ks.size), np.ones(ks.size)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        t = t_samples[ks] + mid * dt
        x, v = orbit(t)
        same = state(t, x, v)[sel, js] == s0
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    theta = 0.5 * (lo + hi)
    return [Jump(int(ks[i]), float(theta[i]), int(js[i]), None) for i in range(ks.size)]


def jumps(orbit: Callable, accel: Callable, compression: Callable, steps: np.ndarray, t_samples: np.ndarray,
          period_s: float, found: list[tuple[int, int]], comp_samples: np.ndarray) -> list[Jump]:
    """The saltation of each crossing in ``found`` (``crossings``), from the model:

    ``orbit(t)`` -> (x, v) (K x n each) on the periodic solution at times t (K,) [s];
    ``accel(t, x, v)`` -> K x n accelerations; ``compression(t, x, v)`` -> K x m compressions of
    the contact elements [m] (> 0: touching); ``steps`` (n,): forward-difference steps of the
    coordinates; ``t_samples`` (N,) the sample times, ``comp_samples`` (N x m) the compressions
    there.  All crossings are handled together: one model call per root-finding step, and one
    each for the accelerations and the gradients."""
    if not found:
        return []
    N = t_samples.size
    dt = period_s / N
    ks = np.array([k for k, _ in found])
    js = np.array([j for _, j in found])
    sel = np.arange(ks.size)
    # bracket [0, 1] of the interval; regula falsi with the Illinois halving (c is smooth along
    # the orbit between samples; c of one sign at each end)
    lo, hi = np.zeros(ks.size), np.ones(ks.size)
    c_lo, c_hi = comp_samples[ks, js].astype(float), comp_samples[(ks + 1) % N, js].astype(float)
    side = 0 * ks
    theta = lo.copy()
    scale = np.maximum(np.abs(c_lo), np.abs(c_hi))
    for _ in range(_ROOT_ITERATIONS):
        theta = (lo * c_hi - hi * c_lo) / (c_hi - c_lo)
        t = t_samples[ks] + theta * dt
        x, v = orbit(t)
        c = compression(t, x, v)[sel, js]
        done = np.abs(c) <= 1e-12 * scale
        if np.all(done) or np.all(hi - lo < 1e-10):
            break
        left = (c > 0.0) == (c_lo > 0.0)           # the root is right of theta
        # Illinois: halve the value at the end kept twice in a row
        c_hi = np.where(left & (side == 1), 0.5 * c_hi, c_hi)
        c_lo = np.where(~left & (side == -1), 0.5 * c_lo, c_lo)
        lo, c_lo = np.where(left, theta, lo), np.where(left, c, c_lo)
        hi, c_hi = np.where(left, hi, theta), np.where(left, c_hi, c)
        side = np.where(left, 1, -1)
    t_star = t_samples[ks] + theta * dt
    # the states beside the crossing at -2e, -e, +e, +2e: each side's acceleration extrapolated
    # linearly to the crossing (its smooth change over e removed to second order); the rate of
    # the compression from +-e (central: second order)
    e = _SIDE * dt
    offsets = np.array([-2.0, -1.0, 1.0, 2.0]) * e
    tt = (t_star[:, None] + offsets[None, :]).ravel()
    xs, vs = orbit(tt)
    A = accel(tt, xs, vs).reshape(ks.size, 4, -1)
    a_before, a_after = 2.0 * A[:, 1] - A[:, 0], 2.0 * A[:, 2] - A[:, 3]
    C = compression(tt, xs, vs).reshape(ks.size, 4, -1)[sel, :, js]
    rate = (C[:, 2] - C[:, 1]) / (2.0 * e)
    # the gradient of the compression in x at the crossing (forward differences, one batch)
    x0, v0 = orbit(t_star)
    n = x0.shape[1]
    Xp = np.repeat(x0[:, None, :], n + 1, axis=1)
    Xp[:, 1 + np.arange(n), np.arange(n)] += steps
    Vp = np.repeat(v0[:, None, :], n + 1, axis=1)
    Cg = compression(np.repeat(t_star, n + 1), Xp.reshape(-1, n), Vp.reshape(-1, n)).reshape(ks.size, n + 1, -1)
    Cg = Cg[sel, :, js]
    grad = (Cg[:, 1:] - Cg[:, :1]) / steps[None, :]
    _separate_simultaneous(accel, ks, t_star, x0, v0, grad, rate, e, a_before, a_after)
    out = []
    for i in range(ks.size):
        if not (np.isfinite(rate[i]) and rate[i] != 0.0):
            continue          # a tangency, not a crossing: no saltation (S is singular there)
        Lm = np.outer(a_after[i] - a_before[i], grad[i]) / rate[i]
        out.append(Jump(int(ks[i]), float(theta[i]), int(js[i]), Lm, float(rate[i])))
    return out


def _separate_simultaneous(accel, ks, t_star, x0, v0, grad, rate, e, a_before, a_after) -> None:
    """Each element's own acceleration jump where several cross their surfaces at once (in place).

    The states beside a crossing (``jumps``: +-e, +-2e along the orbit) straddle every surface the
    orbit crosses within 2 e of it -- on a set whose planets mesh in phase all N planets' flanks
    cross together -- so each such crossing's a+ - a- would be the sum of all their jumps and the
    saltations' sum sum_i (sum_j da_j) grad(c_i)^T / c_i' (rank one) instead of
    sum_i da_i grad(c_i)^T / c_i'.  For a group of crossings within 2 e of each other in one
    interval each element's jump is taken instead across its own surface alone: at its crossing
    state, displaced by s d_i (s = -2, -1, 1, 2) with d_i the least-norm displacement that moves
    c_i by c_i' e and leaves the other members' compressions as they are (G d_i = c_i' e e_i, G
    the members' gradients), the others held 3 e before their own crossings; each side's
    acceleration extrapolated to the surface as in ``jumps``.
    Crossings apart (every crossing of a set whose planets are phased apart) are not touched."""
    order = np.lexsort((t_star, ks))
    groups_, cur = [], [order[0]] if order.size else []
    for a, b in zip(order[:-1], order[1:]):
        if ks[b] == ks[a] and t_star[b] - t_star[a] < 2.0 * e:
            cur.append(b)
        else:
            groups_.append(cur)
            cur = [b]
    if cur:
        groups_.append(cur)
    for grp in groups_:
        if len(grp) < 2:
            continue
        G = grad[grp]                                    # members x n
        pinv = np.linalg.pinv(G)
        for m_, i in enumerate(grp):
            if not (np.isfinite(rate[i]) and rate[i] != 0.0):
                continue
            target = np.zeros(len(grp))
            target[m_] = rate[i] * e                     # c_i moves as along the orbit over e
            d = pinv @ target
            # the other members' compressions are ~1e-19 m at this state, their sign round-off:
            # all four states put them 3 e on their side before the crossing (their forces' smooth
            # change from there is the same on both sides of c_i = 0 and cancels in the jump)
            fix = -3.0 * e * np.where(np.isfinite(rate[grp]), rate[grp], 0.0)
            fix[m_] = 0.0
            s_ = np.array([-2.0, -1.0, 1.0, 2.0])       # s > 0: c_i on its side after the crossing
            X = (x0[i] + pinv @ fix)[None, :] + s_[:, None] * d[None, :]
            A = accel(np.full(4, t_star[i]), X, np.repeat(v0[i][None, :], 4, axis=0))
            a_before[i], a_after[i] = 2.0 * A[1] - A[0], 2.0 * A[2] - A[3]


def placed(jumps_: list[Jump], idx: np.ndarray, spans: np.ndarray | None, N: int):
    """(spans, saltations, refresh): the product's spans with each boundary between the entries of
    samples k and k + 1 moved from the middle of their interval (t_k + dt / 2, where the product
    of frozen propagators puts it) to the change, each saltation's place in the product
    [(position, L)]: applied just before the entry at ``position``), and ``refresh`` =
    (positions, offsets): the entries beside a change whose Jacobian is to be taken again at
    t_k + offset dt, the middle of the stretch they now stand for.  Why again: the stretch is
    no longer centred on the sample (the exponential midpoint rule wants its middle), and a
    sample can sit on the contact's surface itself -- the balance's Newton method settles on
    solutions with a sample at a contact's edge (system.PeriodicSystem.jacobians) -- where the
    finite differences of its Jacobian step across the force's jump (c_m w / h: a spurious
    stiffness of 10^12 N/m; the multipliers of 5-160 the sampled analysis found past the contact
    loss of docs/steady-state.md came from there).  Samples beside a contact change stand for
    themselves in ``floquet.groups``, so both are their own entries; several changes in one
    interval share its boundary at their mean place (their S's commute: lower-left blocks)."""
    idx = np.asarray(idx)
    spans = np.ones(idx.size) if spans is None else np.array(spans, dtype=float)
    alone = spans == 1.0
    pos = {int(s): i for i, s in enumerate(idx)}
    by_interval: dict[int, list[Jump]] = {}
    for jp in jumps_:
        by_interval.setdefault(jp.k, []).append(jp)
    left, right = {}, {}                  # an entry's stretch, in dt from its sample
    where = []
    for k, js in by_interval.items():
        before, after = pos.get(k), pos.get((k + 1) % N)
        if before is None or after is None or not (alone[before] and alone[after]):
            raise ValueError("saltation: a sample beside a crossing stands for a group")   # groups() guarantees it
        theta = float(np.mean([jp.theta for jp in js]))
        right[before] = theta
        left[after] = theta - 1.0
        Ls = [jp.L for jp in js if jp.L is not None]
        if Ls:
            where.append((after, sum(Ls)))
    touched = np.array(sorted(set(left) | set(right)), dtype=int)
    lo = np.array([left.get(i, -0.5) for i in touched])
    hi = np.array([right.get(i, 0.5) for i in touched])
    spans[touched] = hi - lo
    return spans, where, (touched, 0.5 * (lo + hi))


def gear_compressions(g, t, x, v, p) -> np.ndarray:
    """The compression of each contact element of a GearSystem [m] (K x 4N, the columns of
    ``contact_state``: the loaded flanks of the sun and ring meshes, then their back sides) from
    the kernel's recorded geometric deflections (csrc/model/gm_kernel.c: flank A's compression is
    delta - offset_A, flank B's -(delta_b + offset_B)).  An absent flank (offset < 0) is -1."""
    rec = g.recorded(t, x, v, p)
    n = g.n_planets
    P = g.arrays[0]
    d = 4 * n                                   # the deflections' block: delta_s, delta_sb, delta_r, delta_rb
    cols = []
    for loaded in (True, False):
        b_side = g.loaded_b == loaded          # this column group is flank B
        for mesh in (0, 1):
            base = d + (2 * mesh + (1 if b_side else 0)) * n
            if b_side:
                off = P[L.P_B_S if mesh == 0 else L.P_B_R]
                c = -(rec[:, base:base + n] + off)
            else:
                off = P[L.P_BA_S if mesh == 0 else L.P_BA_R]
                c = rec[:, base:base + n] - off
            cols.append(c if off >= 0.0 else np.full_like(c, -1.0))
    return np.hstack(cols)


def fourier_orbit(k: np.ndarray, X: np.ndarray, period_s: float) -> Callable:
    """orbit(t) -> (x, v) of the balance's solution X (harmonics.Basis's layout: the mean, then
    cos / sin pairs of the indices k[1:]) at any times t [s]: the state between the samples."""
    w = 2.0 * np.pi * np.asarray(k[1:], float)

    def orbit(t):
        arg = np.outer(np.asarray(t, float) / period_s, w)
        c, s = np.cos(arg), np.sin(arg)
        x = X[0] + c @ X[1::2] + s @ X[2::2]
        v = ((c * w) @ X[2::2] - (s * w) @ X[1::2]) / period_s
        return x, v

    return orbit


def saltations(orbit: Callable, accel: Callable, compression: Callable, state: Callable, jacobians: Callable,
               steps: np.ndarray, period_s: float, contact: np.ndarray, idx: np.ndarray, spans, Jx, Jv,
               surfaces: np.ndarray | None = None, merge: Callable | None = None):
    """(spans, saltations) for floquet.floquet: every contact change between two of the N samples
    located on the orbit (``clamp_changes``, ``jumps``), and where a compression crosses 0 the
    saltation of the force's jump, placed in the product (``placed``); the Jacobians Jx, Jv (of
    the samples idx) of the entries beside a change replaced in place by ``jacobians(t, x, v)``'s
    at the middle of their stretch.  ``contact`` (N x m): the contact state at the samples
    (t_k = k T / N); ``idx``, ``spans``: floquet.groups'; the callables as ``jumps``';
    ``surfaces``: as ``crossings``'; ``merge(surface, comp)`` (None: none) -> the surface crossings
    [(k, column)] to saltate, from ``crossings``' and the compressions at the samples: where
    several elements' crossings are one (``merge_face_slices``), a column of ``compression`` beyond
    the contact state's may stand for them."""
    N = contact.shape[0]
    t = np.arange(N) * (period_s / N)
    x, v = orbit(t)
    comp = compression(t, x, v)
    surface, clamp = crossings(contact, comp[:, :contact.shape[1]], surfaces)
    if merge is not None:
        surface = merge(surface, comp)
    found = clamp_changes(orbit, state, t, period_s, clamp)
    found += jumps(orbit, accel, compression, steps, t, period_s, surface, comp)
    spans, where, (touched, offset) = placed(found, idx, spans, N)
    if touched.size:
        tt = (np.asarray(idx)[touched] + offset) * (period_s / N)
        xx, vv = orbit(tt)
        Jx[touched], Jv[touched] = jacobians(tt, xx, vv)
    return spans, where


def bearing_clearances(g) -> bool:
    """Whether a radial bearing of the GearSystem g has a contact that opens and closes: a
    clearance (a central member's C_GAP, the planets' P_GAP_P) or rolling elements (P_NROLL)."""
    P, C = g.arrays[0], g.arrays[1]
    return bool(P[L.P_GAP_P] > 0.0 or P[L.P_NROLL] > 0 or np.any(C[:, L.C_GAP] > 0.0))


def gear_bearing_compressions(g, t, x, v, p) -> np.ndarray:
    """h(t, x) of each radial bearing of a GearSystem [m] (K x (3 + N): carrier, ring, sun, then
    the planets): > 0 while its damper acts -- csrc/model/gm_kernel.c.  A central member's
    (``radial_bearing``, ``dead_zone``): |deflection| - C_GAP, the deflection the member's x, y
    (carrier axes; its length is the housing axes' too), or with the carrier bearing on the ring
    (P_CB_RING) the carrier's relative to the ring's.  A planet's on its pin: |rel| - P_GAP_P,
    rel the planet's radial and tangential position on the pin (less the pin's error); with
    rolling elements (P_NROLL = Z) the largest roller compression rel . e_i - P_GAP_P, e_i at the
    cage angle cage phi + 2 pi i / Z: the damper acts while one roller touches.  A bearing
    without a clearance (gap 0, no rollers) is always in contact: +1."""
    P, C, PL = g.arrays[0], g.arrays[1], g.arrays[2]
    Q = g._states(np.asarray(t, float), x, v, p)[0]
    K, n = Q.shape[0], g.n_planets
    h = np.ones((K, 3 + n))
    cb_ring = P[L.P_CB_RING] > 0.0
    for j in range(3):
        gap = C[j, L.C_GAP]
        if gap <= 0.0:
            continue
        dx, dy = Q[:, 3 * j], Q[:, 3 * j + 1]
        if cb_ring and j == L.CARRIER:
            dx, dy = dx - Q[:, 3 * L.RING], dy - Q[:, 3 * L.RING + 1]
        h[:, j] = np.hypot(dx, dy) - gap
    gap_p, n_roll = P[L.P_GAP_P], int(P[L.P_NROLL])
    if gap_p > 0.0 or n_roll > 0:
        xc, yc = Q[:, 0], Q[:, 1]
        for k in range(n):
            i0 = L.planet_dof(k)
            cp, sp = PL[k, L.L_COS], PL[k, L.L_SIN]
            rel_r = Q[:, i0] - (xc * cp + yc * sp) - PL[k, L.L_PIN_R]
            rel_t = Q[:, i0 + 1] - (-xc * sp + yc * cp) - PL[k, L.L_PIN_T]
            if n_roll > 0:
                ang = P[L.P_CAGE] * Q[:, i0 + 2][:, None] + 2.0 * np.pi * np.arange(n_roll)[None, :] / n_roll
                h[:, 3 + k] = np.max(rel_r[:, None] * np.cos(ang) + rel_t[:, None] * np.sin(ang), axis=1) - gap_p
            else:
                h[:, 3 + k] = np.hypot(rel_r, rel_t) - gap_p
    return h


def face_slices(g) -> int:
    """The face slices per flank and helix of a GearSystem's 3-D meshes (``[three_d] face_slices``;
    0: each flank is the line spring)."""
    h = getattr(g, "model", None)
    return int(h.face_slices) if h is not None and getattr(h, "n_out_of_plane", 0) else 0


def _flank_columns(g):
    """(flank, mesh, absent) of each column of ``gear_compressions`` (4N each): the kernel's flank
    index 4 k + 2 mesh + fl (fl 0: flank A, 1: B), the mesh (0 sun, 1 ring) and whether the flank
    is absent (its offset < 0)."""
    n, P = g.n_planets, g.arrays[0]
    flank, mesh_of, absent = [], [], []
    for loaded in (True, False):
        b_side = g.loaded_b == loaded
        for mesh in (0, 1):
            off = P[(L.P_B_S if mesh == 0 else L.P_B_R) if b_side else (L.P_BA_S if mesh == 0 else L.P_BA_R)]
            flank += [4 * k + 2 * mesh + (1 if b_side else 0) for k in range(n)]
            mesh_of += [mesh] * n
            absent += [off < 0.0] * n
    return np.array(flank), np.array(mesh_of), np.array(absent)


def _slice_parts(g, t, x, v, p, centre=None):
    """(d, helix, terms, absent) of ``gear_slice_compressions`` unflattened: d K x 4N x H x ns,
    helix K x 4N x H, the flanks' terms (ring.BalanceModel.slice_terms) K x 4N x 4 in the columns'
    order, absent (4N,)."""
    h = g.model
    t = np.asarray(t, float)
    if centre is None:
        centre = gear_compressions(g, t, x, v, p)
    Q, V = g._states(t, x, v, p)[:2]
    flank, mesh_of, absent = _flank_columns(g)
    terms = h.slice_terms(g.arrays, Q, V)[:, flank]            # K x 4N x 4
    th, dq = terms[:, :, 0], terms[:, :, 1]
    sigma = np.array([1.0, -1.0])[:h.helices]
    helix = centre[:, :, None] + sigma[None, None, :] * dq[:, :, None]                     # K x 4N x H
    s = h.slice_offsets_m[mesh_of]                                                         # 4N x ns
    d = helix[:, :, :, None] + th[:, :, None, None] * s[None, :, None, :]                  # K x 4N x H x ns
    return d, helix, terms, absent


def gear_slice_compressions(g, t, x, v, p, centre: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(slices, helices): the compression of each face slice of a GearSystem's flanks [m] (K x 4N H
    ns: the flanks in ``gear_compressions``' order, within each its helices (H: 2 for a double
    helix, else 1), within each its ns slices along the face) and of each helix's centre (K x 4N H).
    Slice i of helix h compresses by d_i = c + sigma_h dq + theta_w s_i (csrc/model/gm_kernel.c
    ``x3_slices``; docs/three-d-dynamics.md "Face-sliced meshes"): c the flank's centre compression
    (``gear_compressions``, or ``centre`` when the caller has it), theta_w its face tilt, dq a
    double helix's half difference (gm_balance_model_slices) and s_i the slice's place along the
    face; the helix's centre is c + sigma_h dq (the mean of its slices': the s_i are symmetric).
    An absent flank's are -1."""
    d, helix, _, absent = _slice_parts(g, t, x, v, p, centre)
    d[:, absent] = -1.0
    helix[:, absent] = -1.0
    K = d.shape[0]
    return d.reshape(K, -1), helix.reshape(K, -1)


def gear_slice_contacts(g, t, x, v, p) -> tuple[np.ndarray, np.ndarray]:
    """(slices, helices) as ``gear_slice_compressions``, each value phi = min(d, f / k) [m]: > 0
    exactly while the slice pushes -- its compression d > 0 and its force f = k d + c_m w > 0 (per
    slice k / (n H) and c_m / (n H); gm_kernel.c clamps f at 0) -- so phi crosses 0 where the
    slice's contact changes, whichever way: at d = 0 where it enters with w > 0 (its force jumps
    by its damper term, the saltation's), at f = 0 where it leaves through the clamp (continuous;
    only the Jacobian changes, and the change is located there, not at d = 0, which follows up to
    c_m |w| / k later -- a fixed time, not a fraction of the sample interval).  w, the damper's
    (geometric) rate: the compression's rate along the orbit (central differences over 1e-3 of a
    mesh period) plus the static TE's part (gm_balance_model_slices); a runout's rate, which the
    kernel's damper does not take, is in it (a location error of the clamp of order c_m / k times
    the runout's rate)."""
    t = np.asarray(t, float)
    hs = 1e-3 * g.mesh_period(p)
    d, helix, terms, absent = _slice_parts(g, t, x, v, p)
    dp, hp, _, _ = _slice_parts(g, t + hs, x + hs * v, v, p)
    dm, hm, _, _ = _slice_parts(g, t - hs, x - hs * v, v, p)
    P = g.arrays[0]
    _, mesh_of, _ = _flank_columns(g)
    cm = np.where(mesh_of == 0, P[L.P_CM_S], P[L.P_CM_R])                                  # 4N
    k = terms[:, :, 2]
    ratio = np.where(k > 0.0, cm[None, :] / np.where(k > 0.0, k, 1.0), np.inf)             # c_m / k [s]
    r_e = terms[:, :, 3]
    w_d = (dp - dm) / (2.0 * hs) + r_e[:, :, None, None]
    w_h = (hp - hm) / (2.0 * hs) + r_e[:, :, None]
    with np.errstate(invalid="ignore"):
        phi = np.minimum(d, np.where(np.isfinite(ratio)[:, :, None, None], d + ratio[:, :, None, None] * w_d, -1.0))
        phi_h = np.minimum(helix, np.where(np.isfinite(ratio)[:, :, None], helix + ratio[:, :, None] * w_h, -1.0))
    phi[:, absent] = -1.0
    phi_h[:, absent] = -1.0
    K = d.shape[0]
    return phi.reshape(K, -1), phi_h.reshape(K, -1)


def merge_face_slices(first: int, n_slices: int, n_helices: int, helix_first: int) -> Callable:
    """``saltations``' merge for face slices: the slices of one helix cross together where its face
    does not tilt (theta_w = 0: an untilted spur-like flank; all n of them cross inside the
    interval and their compressions differ by less than 2 x ``_SIDE`` (n - 1) of its change, so
    neighbours' crossings are closer than the states beside a crossing -- ``jumps`` -- are
    apart).  Their surfaces are then one: the helix's centre compression (column helix_first +
    the helix) crosses 0 there, and its acceleration jump holds all n slices' (the line spring's
    saltation).  Separately, each would see its neighbours' jumps and their gradients
    (c + s_i theta_w: rank 2) could not part them (``_separate_simultaneous``).  The slice
    columns: ``first`` + helix n + i, for the ``n_helices`` helices of all flanks."""

    def merge(surface, comp):
        N = comp.shape[0]
        out, helices = [], {}
        for k, j in surface:
            if first <= j < first + n_helices * n_slices:
                helices.setdefault((k, (j - first) // n_slices), []).append((k, j))
            else:
                out.append((k, j))
        for (k, hx), members in helices.items():
            if len(members) == n_slices:
                cols = first + hx * n_slices + np.arange(n_slices)
                a, b = comp[k, cols], comp[(k + 1) % N, cols]
                spread = max(float(np.ptp(a)), float(np.ptp(b)))
                if spread <= 2.0 * _SIDE * (n_slices - 1) * abs(float(np.mean(b) - np.mean(a))):
                    out.append((k, helix_first + hx))
                    continue
            out.extend(members)
        return out

    return merge


def gear_contact(g, t, x, v, p, mesh: np.ndarray | None = None) -> np.ndarray:
    """The contact state of a GearSystem's nonsmooth elements at K states: the flanks'
    (``GearSystem.contact_state``, or ``mesh`` when the caller has it); and, with a bearing
    clearance (``bearing_clearances``),
    each bearing's damper acting (h > 0), 3 + N columns more.  With face slices (``face_slices``)
    each slice pushing (``gear_slice_contacts`` > 0: 4N H ns columns) in place of the flanks'
    compressions.  The planar rigid model without clearances: ``mesh`` itself."""
    if mesh is None:
        mesh = g.contact_state(t, x, v, p)
    cols = [mesh]
    if face_slices(g):
        # sliced: each slice pushing (its force, its share of the moment and its damper acting) in
        # place of the centre's compression, which no force switches at
        cols.append(gear_slice_contacts(g, t, x, v, p)[0] > 0.0)
    if bearing_clearances(g):
        cols.append(gear_bearing_compressions(g, t, x, v, p) > 0.0)
    return mesh if len(cols) == 1 else np.hstack(cols)


def gear_saltations(g, X, k, p, period_s: float, contact: np.ndarray, idx: np.ndarray, spans, Jx, Jv):
    """``saltations`` for a GearSystem's solution X (harmonic indices k) at speed p: the orbit
    from the Fourier series, the compressions from the kernel's deflections (and, where
    ``contact`` holds the bearings' columns too -- ``gear_contact`` -- each bearing's h of
    ``gear_bearing_compressions``), the Jacobians forward differences (as the Floquet analysis's
    elsewhere)."""
    def jac(t, x, v):
        return g.jacobians(t, x, v, p, central=False)[1:]

    m = 4 * g.n_planets
    ns = face_slices(g)
    if ns:
        return _sliced_saltations(g, X, k, p, period_s, contact, idx, spans, Jx, Jv, jac, ns)
    bearings = contact.shape[1] > m
    if bearings:

        def comp(t, x, v):
            return np.hstack([gear_compressions(g, t, x, v, p), gear_bearing_compressions(g, t, x, v, p)])

        def state(t, x, v):
            return gear_contact(g, t, x, v, p)
    else:
        def comp(t, x, v):
            return gear_compressions(g, t, x, v, p)

        def state(t, x, v):
            return g.contact_state(t, x, v, p)

    return saltations(fourier_orbit(k, X, period_s), lambda t, x, v: g.forces(t, x, v, p), comp, state,
                      jac, g.fd_relative_step * g.scale, period_s, contact, idx, spans, Jx, Jv)


def _sliced_saltations(g, X, k, p, period_s, contact, idx, spans, Jx, Jv, jac, ns):
    """``gear_saltations`` with face slices: each slice its own nonsmooth element (its force
    k_i d_i + c_i w_i jumps by its damper term c_i max(w_i, 0) where d_i crosses 0, as a line's),
    each change located on the orbit where its ``gear_slice_contacts`` value crosses 0 (a re-entry
    at d_i = 0 with the saltation of its jump; a loss through the clamp where f_i = 0, whose jump
    is nil).  The flanks' force
    columns of the contact state change only where the last slice leaves or the first enters (a
    slice's surface, saltated there) or through the clamp: they are given a compression of one
    sign, so their changes are located (``clamp_changes``) but not saltated twice.  Slices of an
    untilted helix crossing together are one surface (``merge_face_slices``)."""
    m = 4 * g.n_planets
    ms = m * g.model.helices * ns
    bearings = contact.shape[1] > m + ms

    def comp(t, x, v):
        d, helix = gear_slice_contacts(g, t, x, v, p)
        ones = np.ones((d.shape[0], m))
        parts = [ones, d] + ([gear_bearing_compressions(g, t, x, v, p)] if bearings else []) + [helix]
        return np.hstack(parts)

    def state(t, x, v):
        return gear_contact(g, t, x, v, p)

    helix_first = contact.shape[1]
    return saltations(fourier_orbit(k, X, period_s), lambda t, x, v: g.forces(t, x, v, p), comp, state,
                      jac, g.fd_relative_step * g.scale, period_s, contact, idx, spans, Jx, Jv, None,
                      merge_face_slices(m, ns, ms // ns, helix_first))


def margins(C: np.ndarray, top_harmonic: int) -> list[tuple[int, float, float, float, float]]:
    """The stretches of each contact element's compression c (the columns of C: K equally spaced
    times of the period, K > 2 ``top_harmonic``) between its sign changes, cyclic: (element,
    start, duration, depth, error) -- start and duration in fractions of the period (to the
    times' spacing), depth the largest |c| inside [m], error the amplitude of c's harmonic
    ``top_harmonic`` of the period [m]: the last term the balance keeps, about the uncertainty
    of a series truncated there.  An element of one sign throughout has no stretch."""
    K = C.shape[0]
    out = []
    for j in range(C.shape[1]):
        c = C[:, j]
        pos = c > 0.0
        starts = np.nonzero(pos != np.roll(pos, 1))[0]          # a stretch starts at these times
        if starts.size == 0:
            continue
        err = 2.0 * abs(np.fft.rfft(c)[top_harmonic]) / K
        for a, b in zip(starts, np.r_[starts[1:], starts[0] + K]):
            depth = float(np.max(np.abs(c[np.arange(a, b) % K])))
            out.append((j, a / K, (b - a) / K, depth, float(err)))
    return out


GRAZING_DEPTH = 1.0           # a stretch no deeper than this many times its compression's error: grazing


def grazing(stretches) -> bool:
    """The grazing rule on ``margins``' stretches: some stretch between two sign changes of one
    contact's compression (out of contact or in it) is no deeper than GRAZING_DEPTH times the
    balance's own error of that compression (its top harmonic's amplitude).  There the balance
    does not resolve whether the contact changes at all, the crossing's rate |c'| ~ depth /
    duration is as uncertain, and the saltation (L ~ 1 / c') with it -- and a change between two
    samples is not seen by the sampled monodromy at all."""
    return any(depth <= GRAZING_DEPTH * err for _, _, _, depth, err in stretches)


def gear_margins(g, t, x, v, p, top_harmonic: int):
    """``margins`` of a GearSystem's orbit at K equally spaced times t of its period (states x, v):
    the flanks' compressions (``gear_compressions``; with face slices each slice's instead,
    ``gear_slice_compressions``) and, with a bearing clearance, the bearings' h
    (``gear_bearing_compressions``)."""
    C = gear_compressions(g, t, x, v, p)
    if face_slices(g):
        # sliced: the slices' compressions are the contacts (a centre crossing 0 switches nothing)
        C = gear_slice_compressions(g, t, x, v, p, C)[0]
    if bearing_clearances(g):
        C = np.hstack([C, gear_bearing_compressions(g, t, x, v, p)])
    return margins(C, top_harmonic)
