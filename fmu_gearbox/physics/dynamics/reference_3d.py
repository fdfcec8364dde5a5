r"""Readable numpy twin of the compiled 3-D evaluation (issue 22; docs/three-d-dynamics.md).

The planar twin (:mod:`.reference`) holds the planar kernel to its equations; this module does the same
for the 3-D model, written from the derivation in docs/three-d-dynamics.md ("Equations", "The nonlinear
remainder", "Inertia and rotor terms", "Energy", "The work of a moving housing") on the data the C model
reads: the planar arrays (``KernelData``: P, C, PL, KT, ET, MODE) and the ``three_d.*`` lines of the
gear-set text (:func:`three_d_data`).  Loops over planets, flanks and bodies: it is meant to be read, not
to be fast.

Coordinates (6 (N + 3)): the planar 3 (N + 3) first (layout.py), then z, theta_1, theta_2 of every body
(carrier, ring, sun, planet 1 .. N), body b's at ``nqp + 3 b``.  Central members tilt about the
carrier-frame x, y axes, planets about their radial and tangential axes.

What is in it:

* every flank (sun and ring mesh, flank A and the back flank B) compresses by the planar compression plus
  the out-of-plane row, c = delta_planar + s . q_oop (+ the runout's tilt), and carries the planar flank
  law (backlash, contact loss, the stiffness tables, damping, a contact never pulls); its force F loads
  the out-of-plane coordinates with -F s;
* a flank is a line spring along its face (each half of a double helix along its own half face,
  k(t) / 2 each): k(t) / (2 a) per unit length over s in [-a, a], a = sqrt(3 k_tilt / k_mean), compressed
  by c + theta_w s (theta_w = w . (theta_gear - theta_planet) + a lead slope + the runout; the halves'
  centres c +/- d . q), with the damper c_m / (2 a) per unit length, its load per length clamped at 0
  (docs/three-d-dynamics.md "Partial face contact": :func:`line_face`).  Pushing along the whole face it
  is the flank law, the tilting spring k_tilt k(t) / k_mean with its damper c_m k_tilt / k_mean and a
  double helix's half-difference spring k(t) (d . q) exactly; the centre of stiffness is in the rows; or,
  with ``face_slices`` = n, each flank (each helix) is n unilateral springs along the face in their place;
* the supports: the planar radial bearing at the mass centre (housing axes, clearance), or, with
  ``station_clearance_um``, the radial bearing at the two stations with their own dead zones; the
  linear remainder K_b3d - K_b(planar) (axial, tilting, station coupling) with its damping; the axial
  springs with play; tilted pins' preload; misaligned bores of the central members (the supports' zero
  fixed in the housing, turning at -w_c in the carrier frame); the planar law of rolling-element planet
  bearings, or their sliced form (rows of rollers at the stations, each roller in laminae along the pin,
  the planar law's or the line-contact law with its crown);
* axial and tilt equations in the carrier frame: the full rigid-frame fictitious acceleration
  a0 + w' x r + w x (w x r) + 2 w x v at r = (x, y, z_G + z), and the rotor equations with the
  gyroscopic, centripetal-softening, spin-acceleration and housing-rate terms;
* the records: flank forces and deflections, planet bearing forces, shaft torques, the energies and
  powers (with the 3-D terms), and the 3-D outputs (axial mesh forces, tilting moments, face-load
  factors, station forces, axial support forces).

What is not (refused by :func:`three_d_data`, naming the line): the elastic ring, the flexible housing.
Nor the static start, the integrators, or Verlet's step-sampled rows of stepped waves
(gm_evaluate_sampled): this evaluates at the tables (an RK4 row, or any smooth wave).

The kernel's departures from the derivation that this twin's power balance found (a carrier bearing in the
ring in the carrier's equation; the station bearings' work missing from the external power) are fixed in
the kernel, which this twin now equals in the derivation's form (docs/three-d-dynamics.md "The numpy twin
of the 3-D evaluation").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from . import layout as L
from .reference import TWO_PI, _clearance, _cubic, _lookup, _lookup_slope, _radial_bearing, has_base_motion

MESHES = ("sun", "ring")
FLANKS = ("A", "B")

# lines of the gear-set text the twin does not take (key -> why)
_REFUSED = {
    "elastic_ring.on": "the elastic ring",
    "housing.on": "the flexible housing",
}


@dataclass
class ThreeDData:
    """The 3-D model's coefficients as the C model reads them (gm_model.h gm_three_d), as arrays."""

    n: int                    # planets
    mesh_rows: np.ndarray     # (N, 2 meshes, 2 flanks, 6): compression per gear z, th1, th2, planet z, th1, th2
    tilt_rows: np.ndarray     # (N, 2, 2, 6): face tilt theta_w per the same coordinates
    dh_rows: np.ndarray       # (N, 2, 2, 6): a double helix's half-difference row (zeros: one helix)
    tilt_stiffness: np.ndarray   # (2,) k_tilt at the mean mesh stiffness [N m/rad], sun and ring mesh
    face_tilt_stiffness: np.ndarray   # (2,) the whole face's, for K_H-beta [N m/rad]
    face_width: np.ndarray    # (2,) [m]
    k_mean: np.ndarray        # (2,) mean mesh stiffness [N/m] (mesh.*.stiffness_N_per_m)
    bodies: np.ndarray        # (N + 3, 4): axial mass [kg], diametral and polar inertia [kg m^2], z_G [m]
    K: np.ndarray             # (nq, nq) the supports' linear remainder [N/m ...], symmetric
    C: np.ndarray             # (nq, nq) its damping
    stations: np.ndarray      # (N + 3, 7): share of A, radial k x, y, c x, y, axial k, c
    station_rows: np.ndarray  # (N + 3, 5, 4, 2): (q index, coefficient) pairs of A x, A y, B x, B y, axial
    tilt_offset: np.ndarray   # (N, 2, 2) constant face slope [rad] (lead error)
    axial_gap: np.ndarray     # (N + 3,) axial play [m] (0: the spring is in the remainder)
    wobble: np.ndarray        # (N + 3, 2) axial runout: angle [rad], phase [rad]
    station_gap: np.ndarray   # (N + 3, 2) radial clearance at A, B [m]; < 0: the bearing at the mass centre
    preload: np.ndarray       # (nq,) tilted pins' constant support load [N, N m]
    station_offset: np.ndarray   # (N + 3, 4) tilted pins' station offsets [m]
    face_slices: int          # 0: the line spring and tilting spring; n >= 2: n slices per flank and helix
    helices: int              # 2: a double helix (its halves' difference row), 1: one helix
    roller_slices: int        # laminae per roller of a sliced rolling-element bearing (0: the planar law)
    roller_rows: np.ndarray   # (N, 20): a0_r, a0_t, a1_r, a1_t on (planet th1, th2, carrier th1, th2), a tilted
    #                           pin's offsets of the four; the deflection at z along the pin is (a0 + z a1) . tilts
    roller_stations: np.ndarray   # z_A, z_B [m], station A's share, the roller length [m]
    roller_contact: np.ndarray | None   # the line-contact law: K_L [N/m^(10/9)], crown (0 none, 1 circular,
    #                                     2 logarithmic), its drop or scale [m]; None: the planar law
    bore: np.ndarray          # (3, 16) misaligned bores, housing axes: q0_h (x, y, th1, th2), K q0_h, C q0_h,
    #                           the station rows' offsets (A x, A y, B x, B y); zeros: none

    @property
    def nqp(self) -> int:
        return 3 * (self.n + 3)

    def oop(self, b: int) -> int:
        """Index of body b's z in q (theta_1, theta_2 follow)."""
        return self.nqp + 3 * b


def three_d_data(text: str) -> ThreeDData:
    """The 3-D coefficients of a gear-set text (cdata.gearset_text(gs, three_d=True)): the lines the C
    model parses (gm_data.c), read here independently.  Refuses (ParameterError naming the line) what the
    twin does not take."""
    lines = {}
    for raw in text.splitlines():
        words = raw.split()
        if words and not words[0].startswith("#"):
            lines[words[0]] = words[1:]
    refused = [f"reference_3d: `{key}`: {why} is not in the numpy twin" for key, why in _REFUSED.items()
               if key in lines and any(w not in ("0", "0.0") for w in lines[key])]
    if "three_d.on" not in lines:
        refused.append("reference_3d: the gear-set text has no `three_d.on` line (a planar model: use reference.py)")
    if refused:
        raise ParameterError(refused)

    def values(key, default=None):
        if key not in lines:
            return None if default is None else np.asarray(default, dtype=float)
        return np.array([float(w) for w in lines[key]])

    n = int(values("planets")[0])
    nb, nq = n + 3, 6 * (n + 3)
    K, C = np.zeros((nq, nq)), np.zeros((nq, nq))
    for idx, k, c in zip(values("three_d.support_index", []), values("three_d.support_stiffness", []),
                         values("three_d.support_damping", [])):
        i, j = divmod(int(idx), nq)
        K[i, j] = K[j, i] = k     # the text holds the upper triangle
        C[i, j] = C[j, i] = c
    tilt = values("three_d.tilt_stiffness_Nm_per_rad")
    double = "three_d.double_helical" in lines and lines["three_d.double_helical"][0] != "0"
    dh = values("three_d.dh_rows") if double else np.zeros(n * 24)
    wob = values("three_d.axial_runout", np.zeros(2 * nb))
    return ThreeDData(
        n=n,
        mesh_rows=values("three_d.mesh_rows").reshape(n, 2, 2, 6),
        tilt_rows=values("three_d.tilt_rows").reshape(n, 2, 2, 6),
        dh_rows=dh.reshape(n, 2, 2, 6),
        tilt_stiffness=tilt,
        face_tilt_stiffness=values("three_d.face_tilt_stiffness_Nm_per_rad", tilt),
        face_width=values("three_d.face_width_m"),
        k_mean=np.array([values("mesh.sun_planet.stiffness_N_per_m")[0], values("mesh.ring_planet.stiffness_N_per_m")[0]]),
        bodies=values("three_d.bodies").reshape(nb, 4),
        K=K, C=C,
        stations=values("three_d.stations").reshape(nb, 7),
        station_rows=values("three_d.station_rows").reshape(nb, 5, 4, 2),
        tilt_offset=values("three_d.tilt_offset_rad", np.zeros(4 * n)).reshape(n, 2, 2),
        axial_gap=values("three_d.axial_gap_m", np.zeros(nb)),
        wobble=wob.reshape(nb, 2),
        station_gap=values("three_d.station_gap_m", -np.ones(2 * nb)).reshape(nb, 2),
        preload=values("three_d.preload_N", np.zeros(nq)),
        station_offset=values("three_d.station_offset_m", np.zeros(4 * nb)).reshape(nb, 4),
        face_slices=int(values("three_d.face_slices", [0])[0]),
        roller_slices=int(values("three_d.roller_slices", [0])[0]),
        roller_rows=values("three_d.roller_rows", np.zeros(20 * n)).reshape(n, 20),
        roller_stations=values("three_d.roller_stations", np.zeros(4)),
        roller_contact=values("three_d.roller_contact"),
        helices=2 if double else 1,
        bore=values("three_d.bore_misalignment", np.zeros(48)).reshape(3, 16),
    )


def _row_dot(pairs, x):
    """A station row ((index, coefficient) pairs, index < 0: none) applied to x."""
    return sum(c * x[int(i)] for i, c in pairs if i >= 0)


def _row_add(pairs, force, f):
    for i, c in pairs:
        if i >= 0:
            f[int(i)] += force * c


def _frame_acceleration(r, u, a0, om, om_dot):
    """a0 + om' x r + om x (om x r) + 2 om x u: what a point at r moving at u in a frame of angular
    velocity om (acceleration om_dot) has of inertial acceleration besides its own, frame axes."""
    return a0 + np.cross(om_dot, r) + np.cross(om, np.cross(om, r)) + 2.0 * np.cross(om, u)


def _face_load_factor(c, th, kt, k, b):
    """K_H-beta of a flank at compression c [m] and face tilt th [rad]: the load along the face is
    (k / b) max(0, c + g s), s in [-b/2, b/2], with g = 12 kt th / (k b^2) (the slope whose linear load has
    the tilting moment kt th).  Full contact: peak / mean = 1 + |g| b / (2 c); partial contact: the flank's
    force k c as a triangle of slope k |g| / b, peak / mean = sqrt(2 |g| b / c).  0: open."""
    if not (c > 0.0 and b > 0.0 and k > 0.0):
        return 0.0
    g = abs(12.0 * kt * th / (k * b * b))
    if g * b / 2.0 <= c:
        return 1.0 + g * b / (2.0 * c)
    return math.sqrt(2.0 * g * b / c)


def line_face(c, th, r, thr, a, k, cm) -> dict:
    """One face (a double helix's half face) of the line spring in partial or full contact
    (docs/three-d-dynamics.md "Partial face contact"): stiffness k / (2 a) [N/m per m] and damping
    cm / (2 a) per unit length over s in [-a, a] [m], compression w(s) = c + th s [m] at the rate
    r(s) = r + thr s, the load per length <k w + cm r>_+ / (2 a) where w > 0.  Returns F [N], its
    moment M about the centre [N m], the springs' part Fk [N] (unclamped), the potential E =
    (k / 4 a) Int <w>_+^2 ds [J], the damper power P = Int (load - k w / 2 a) r ds [W] and khb, the
    springs' peak over mean load per length (0: open).  With u = |th| a, xi = c / u: partial contact
    (|c| < u) Fk = k u (1 + xi)^2 / 4, E = k u^2 (1 + xi)^3 / 12, khb = 4 / (1 + xi); full (c >= u)
    Fk = k c, E = k c^2 / 2 + k a^2 th^2 / 6, khb = 1 + u / c."""
    out = dict(F=0.0, M=0.0, Fk=0.0, E=0.0, P=0.0, khb=0.0)
    u = abs(th) * a
    if not c + u > 0.0:
        return out
    if not a > 0.0:   # no tilting stiffness: a point contact (the flank law)
        f = max(k * c + cm * r, 0.0)
        return dict(F=f, M=0.0, Fk=k * c, E=0.5 * k * c * c, P=(f - k * c) * r, khb=1.0)
    lo, hi = -a, a     # the contact: where c + th s > 0
    if u > c:
        xi = c / u
        if th > 0.0:
            lo = -c / th
        else:
            hi = -c / th
        out.update(Fk=k * u * (1 + xi) ** 2 / 4.0, E=k * u * u * (1 + xi) ** 3 / 12.0, khb=4.0 / (1 + xi))
    else:
        out.update(Fk=k * c, E=0.5 * k * c * c + k * a * a * th * th / 6.0, khb=1.0 + u / c)

    # the load per length (A + B s) / 2 a is a straight line: it pushes on the part of the contact on
    # one side of -A / B
    A, B = k * c + cm * r, k * th + cm * thr
    if B > 0.0:
        push = (min(max(-A / B, lo), hi), hi)
    elif B < 0.0:
        push = (lo, max(min(-A / B, hi), lo))
    else:
        push = (lo, hi) if A > 0.0 else (lo, lo)

    def integral(poly, span):   # Int over span of a polynomial in s (coefficients, lowest first)
        x0, x1 = span
        return sum(cf * (x1 ** (i + 1) - x0 ** (i + 1)) / (i + 1) for i, cf in enumerate(poly))

    load, w_, rate_ = np.array([A, B]), np.array([c, th]), np.array([r, thr])
    out["F"] = integral(load, push) / (2 * a)
    out["M"] = integral(np.convolve(load, [0.0, 1.0]), push) / (2 * a)
    # the damper's power: cm r^2 where it pushes, -k w r where the clamp holds it at 0
    clamped = (lo, push[0]) if push[0] > lo else (push[1], hi)
    out["P"] = (cm * integral(np.convolve(rate_, rate_), push)
                - k * integral(np.convolve(w_, rate_), clamped)) / (2 * a)
    return out


def _face_springs(c, th, a, k):
    """line_face's potential E and springs' force Fk (no damper) for arrays of c and th."""
    c, th = np.asarray(c, dtype=float), np.asarray(th, dtype=float)
    if not a > 0.0:   # a point contact: the flank law
        on = c > 0.0
        return np.where(on, 0.5 * k * c * c, 0.0), np.where(on, k * c, 0.0)
    u = np.abs(th) * a
    touching, partial = c + u > 0.0, u > c
    xi = np.where(partial & touching, c / np.where(u > 0.0, u, 1.0), 0.0)
    e = np.where(partial, k * u * u * (1 + xi) ** 3 / 12.0, 0.5 * k * c * c + k * a * a * th * th / 6.0)
    f = np.where(partial, k * u * (1 + xi) ** 2 / 4.0, k * c)
    return np.where(touching, e, 0.0), np.where(touching, f, 0.0)


def line_flank_energies(d3: ThreeDData, q: np.ndarray, comps: dict) -> dict:
    """The line springs' flank energy and spring force per unit stiffness over recorded states (the
    twin of gm_kernel.c gm3_line_flank_energy, for results.py's parametric work and the profile error's
    step form): ``q`` (T, 6 (N + 3)) the states (planar, then out of the plane), ``comps`` per (mesh
    index, flank index) the centre compressions (T, N) [m] or None.  Returns per the same key (eps, fkk):
    E / k [m^2] and F_k / k [m], each (T, N) -- the flank law, the tilting spring and a double helix's
    difference spring in full face contact, the distributed law in partial (line_face; both geometric,
    the damper's clamping does not enter them).  Not for the elastic ring's out-of-plane modes (their
    tilt of the ring flanks is the kernel's alone)."""
    P = np.asarray(q, dtype=float)
    th_c = P[:, 2]
    halves = (1.0, -1.0) if d3.helices == 2 else (1.0,)
    gear_of = {0: L.SUN, 1: L.RING}

    def wobble(b):
        gamma, phase = d3.wobble[b]
        if gamma == 0.0:
            return np.zeros((len(P), 2))
        ang = (P[:, 3 * b + 2] - th_c) if b < 3 else P[:, L.planet_dof(b - 3) + 2]
        return gamma * np.stack([np.cos(ang + phase), np.sin(ang + phase)], axis=1)

    out = {}
    for (mi, fi), comp in comps.items():
        if comp is None:
            continue
        j = gear_of[mi]
        a = math.sqrt(3.0 * d3.tilt_stiffness[mi] / d3.k_mean[mi])
        eps, fkk = np.zeros_like(comp), np.zeros_like(comp)
        for k in range(d3.n):
            gat, pat = d3.oop(j), d3.oop(3 + k)
            x = np.concatenate([P[:, gat:gat + 3], P[:, pat:pat + 3]], axis=1)
            wob = np.concatenate([np.zeros((len(P), 1)), wobble(j), np.zeros((len(P), 1)), wobble(3 + k)], axis=1)
            th = (x + wob) @ d3.tilt_rows[k, mi, fi] + d3.tilt_offset[k, mi, fi]
            dq = x @ d3.dh_rows[k, mi, fi]
            for sg in halves:   # line_face's closed forms (E, Fk) at unit stiffness, over the rows at once
                e, f = _face_springs(comp[:, k] + sg * dq, th, a, 1.0 / len(halves))
                eps[:, k] += e
                fkk[:, k] += f
        out[(mi, fi)] = (eps, fkk)
    return out


def _pushes_everywhere(c, r, th, thv, dq, dv, a, k, cm, halves) -> bool:
    """Every half touches along its whole face (c +/- dq >= |th| a) and its load per length pushes at
    both ends: there the distributed law is the flank law with the tilting and difference springs."""
    if not (c > 0.0 and c >= abs(th) * a + abs(dq)):
        return False
    edge = abs(k * th + cm * thv) * a
    return all(k * (c + sg * dq) + cm * (r + sg * dv) >= edge for sg in halves)


def evaluate_3d(q, v, tref, U, data, d3: ThreeDData):
    """Accelerations and recorded values of the 3-D model at one state (q, v: 6 (N + 3) each, tref: the
    three reference angles, U: the inputs, layout.U_*).  ``data``: the planar arrays (KernelData);
    ``d3``: :func:`three_d_data` of the same model's gear-set text.

    Returns ``(a, rec)``: ``a`` like q; ``rec`` a dict with the planar twin's keys (flank forces and
    deflections, planet bearing forces, shaft torques, energies and powers) and the 3-D outputs
    ``axial_mesh_force`` (N, 2: on the planet, sun and ring mesh [N]), ``tilting_moment`` (N, 2 [N m]),
    ``face_load_factor`` (N, 2), ``station_force`` (N + 3, 2: A, B [N]), ``axial_support_force`` (N + 3).

    A carrier bearing in the ring (seed 000's topology) loads the two members but not the carrier's
    equation (its law lives in housing axes: its potential's d/d theta_c and its damper's d/d theta_c'
    cancel the moment (q_c - q_r) x F); the external power counts the central members' station bearings'
    work from outside the record (their spring force's frame moment, a misaligned bore's moving zero) and
    the profile error's (docs/three-d-dynamics.md "The numpy twin of the 3-D evaluation")."""
    P, Cm, PL, KT, ET, MODE = data.P, data.C, data.PL, data.KT, data.ET, data.MODE
    n, nb = d3.n, d3.n + 3
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    a = np.zeros_like(q)
    f3 = np.zeros_like(q)     # the 3-D terms' generalised forces on every coordinate
    pe = pd = p_ext = 0.0

    # --- the frame: carrier axes, turning at om = Omega_housing + w_c z --------------------------------
    th_c, w_c = q[2], v[2]
    cs, sn = math.cos(th_c), math.sin(th_c)

    def to_carrier(vec):
        return np.array([cs * vec[0] + sn * vec[1], -sn * vec[0] + cs * vec[1], vec[2]])

    g = to_carrier(U[L.U_GRAVITY:L.U_GRAVITY + 3])
    a0 = to_carrier(U[L.U_ACCEL:L.U_ACCEL + 3])
    Om = to_carrier(U[L.U_OMEGA:L.U_OMEGA + 3])              # the housing's rate, carrier axes
    Om_dot = to_carrier(U[L.U_OMEGA_DOT:L.U_OMEGA_DOT + 3])  # its rate of change (housing axes turned)
    om = Om + np.array([0.0, 0.0, w_c])

    def om_dot_of(acc_c):
        """The frame's angular acceleration in carrier axes: Omega' + w_c' z + w_c Omega x z (the
        transverse components seen turning back at w_c)."""
        return Om_dot + np.array([0.0, 0.0, acc_c]) + w_c * np.cross(Om, [0.0, 0.0, 1.0])

    def planet_axes(vec, k):
        c, s = PL[k, L.L_COS], PL[k, L.L_SIN]
        return np.array([c * vec[0] + s * vec[1], -s * vec[0] + c * vec[1], vec[2]])

    # --- the supports' linear remainder, axial play, tilted pins' preload ------------------------------
    f3 -= d3.K @ q + d3.C @ v
    pe += 0.5 * q @ d3.K @ q
    pd += v @ d3.C @ v
    axial_force = np.zeros(nb)
    for b in range(nb):
        gap = d3.axial_gap[b]
        if gap <= 0.0:
            continue   # no play: the axial spring is in the remainder
        rows = d3.station_rows[b, 4]
        dz, dzv = _row_dot(rows, q), _row_dot(rows, v)
        pen = dz - gap if dz > gap else (dz + gap if dz < -gap else 0.0)
        fa = 0.0
        if pen != 0.0:
            k_ax, c_ax = d3.stations[b, 5], d3.stations[b, 6]
            fa = -(k_ax * pen + c_ax * dzv)
            pe += 0.5 * k_ax * pen * pen
            pd += c_ax * dzv * dzv
            _row_add(rows, fa, f3)
        axial_force[b] = fa
    f3 += d3.preload
    pe -= d3.preload @ q
    # misaligned bores: each central member's support zero q0_h stands in the housing, so in the carrier
    # frame it is q0 = R(-theta_c) q0_h (each pair x, y and theta_1, theta_2), turning at q0' = w_c (q0_y,
    # -q0_x); every support spring deflects by row . (q - q0): the remainder (isotropic about the axis) adds
    # K q0 + C q0', its energy -q . K q0 (+ a constant), its damper's power (v - q0') C (v - q0') in place
    # of v C v, and the moving zero's work -q . K q0' - (v - q0') . C q0' is external (docs "Misaligned bores")
    zero = np.zeros((3, 2, 2))          # per member the zero of x, y and its carrier-frame rate
    station_zero = np.zeros((3, 2, 4))  # per member the station rows' offsets (A x, A y, B x, B y) and rates
    for j in range(3):
        h = d3.bore[j]
        if not np.any(h):
            continue

        def turned(pair):
            x = to_carrier([pair[0], pair[1], 0.0])[:2]
            return x, w_c * np.array([x[1], -x[0]])

        at = [3 * j, 3 * j + 1, d3.oop(j) + 1, d3.oop(j) + 2]
        q0, q0v, kq0, kq0v, cq0, cq0v = (np.zeros(4) for _ in range(6))
        for pair in (0, 1):
            sl = slice(2 * pair, 2 * pair + 2)
            q0[sl], q0v[sl] = turned(h[2 * pair:2 * pair + 2])
            kq0[sl], kq0v[sl] = turned(h[4 + 2 * pair:6 + 2 * pair])
            cq0[sl], cq0v[sl] = turned(h[8 + 2 * pair:10 + 2 * pair])
            station_zero[j, 0, sl], station_zero[j, 1, sl] = turned(h[12 + 2 * pair:14 + 2 * pair])
        qj, vj = q[at], v[at]
        f3[at] += kq0 + cq0v
        pe -= kq0 @ qj
        pd += q0v @ cq0v - 2.0 * vj @ cq0v
        p_ext -= qj @ kq0v + (vj - q0v) @ cq0v
        zero[j] = q0[:2], q0v[:2]
    # the frame's moment (docs "Energy"): the central members' remainder, preload and bore loads in the
    # plane do work f . (w_c z x r) on the housing-frame kinetic energy that the carrier's equation does
    # not take
    for j in range(3):
        p_ext += w_c * (f3[3 * j + 1] * q[3 * j] - f3[3 * j] * q[3 * j + 1])

    # --- meshes ------------------------------------------------------------------------------------------
    phi_rel = q[2:9:3] - th_c         # carrier, ring, sun angles from the carrier
    phiv_rel = v[2:9:3] - w_c
    rbs, rbr, rbp, rc = P[L.P_RBS], P[L.P_RBR], P[L.P_RBP], P[L.P_RC]
    sa = {"sun": P[L.P_SA_S], "ring": P[L.P_SA_R]}
    ca = {"sun": P[L.P_CA_S], "ring": P[L.P_CA_R]}
    gear_of = {"sun": L.SUN, "ring": L.RING}
    r_base = {"sun": rbs, "ring": rbr}
    clock = {"sun": P[L.P_ZS] * phi_rel[L.SUN] / TWO_PI, "ring": -P[L.P_ZR] * phi_rel[L.RING] / TWO_PI}
    clock_rate = {"sun": P[L.P_ZS] * phiv_rel[L.SUN] / TWO_PI, "ring": -P[L.P_ZR] * phiv_rel[L.RING] / TWO_PI}
    offsets = {("sun", "A"): P[L.P_BA_S], ("sun", "B"): P[L.P_B_S], ("ring", "A"): P[L.P_BA_R], ("ring", "B"): P[L.P_B_R]}
    damping = {"sun": P[L.P_CM_S], "ring": P[L.P_CM_R]}
    always = P[L.P_ALWAYS] > 0.0
    loaded = "B" if P[L.P_LOADED_B] > 0.0 else "A"

    def runout(j):
        """The toothing's runout offset of central member j, carrier axes."""
        if j == L.CARRIER:
            return np.zeros(2)
        ang = phi_rel[j] + Cm[j, L.C_RUN_PH]
        return Cm[j, L.C_RUN] * np.array([math.cos(ang), math.sin(ang)])

    def wobble_tilt(b):
        """Axial runout: the toothing's tilt (theta_1, theta_2) about an axis turning with body b."""
        gamma, phase = d3.wobble[b]
        if gamma == 0.0:
            return np.zeros(2)
        ang = (q[3 * b + 2] - th_c) if b < 3 else q[L.planet_dof(b - 3) + 2]
        return gamma * np.array([math.cos(ang + phase), math.sin(ang + phase)])

    f_gear = {L.SUN: np.zeros(2), L.RING: np.zeros(2)}    # internal in-plane forces on sun, ring (carrier axes)
    q_gear = {L.SUN: 0.0, L.RING: 0.0}                    # their torques
    keys = {("sun", "A"): "f_sun", ("sun", "B"): "f_sun_back", ("ring", "A"): "f_ring", ("ring", "B"): "f_ring_back"}
    dkeys = {("sun", "A"): "delta_sun", ("sun", "B"): "delta_sun_b", ("ring", "A"): "delta_ring",
             ("ring", "B"): "delta_ring_b"}
    rec = {key: np.zeros(n) for key in list(keys.values()) + list(dkeys.values())}
    axial_mesh, tilt_moment, khb = np.zeros((n, 2)), np.zeros((n, 2)), np.zeros((n, 2))
    partial = np.zeros((n, 2, 2), dtype=bool)   # the line springs' flanks in partial face contact
    planet_force = np.zeros((n, 3))   # the planets' in-plane internal loads: f_r, f_t, spin torque

    def put_flank_load(F, M, D, k, mi, j, key, grad, row, trow, drow, gat, pat):
        """A flank's force F (line of action), tilting moment M and double-helix difference D on its
        members: planet k's mesh mi with central gear j (the sliced and the partial-contact laws')."""
        rec[key][k] = F
        f_gear[j] -= F * grad[:2]
        q_gear[j] -= F * grad[2]
        planet_force[k] -= F * grad[3:]
        f_oop = -F * row - M * trow - D * drow
        tilt_moment[k, mi] += M
        axial_mesh[k, mi] += -F * row[3] - D * drow[3]
        f3[gat:gat + 3] += f_oop[:3]
        f3[pat:pat + 3] += f_oop[3:]

    for k in range(n):
        i0 = L.planet_dof(k)
        zeta, eta, phi = q[i0:i0 + 3]
        zv, ev, phv = v[i0:i0 + 3]
        ang_p = phi + PL[k, L.L_RUN_PH]
        rz, re = zeta + PL[k, L.L_RUN] * math.cos(ang_p), eta + PL[k, L.L_RUN] * math.sin(ang_p)
        for mi, mesh in enumerate(MESHES):
            j = gear_of[mesh]
            s_, c_ = sa[mesh], ca[mesh]
            sign_r = 1.0 if mesh == "sun" else -1.0      # sun: +r_bp phi, ring: -r_bp phi (layout.py)
            sign_z = -1.0 if mesh == "sun" else 1.0      # flank A's zeta coefficient is -/+ sin(alpha)
            xy = runout(j) + q[3 * j:3 * j + 2]
            xyv = v[3 * j:3 * j + 2]
            # the static TE on the drive flank's clock (both flanks: the same tooth pair's error)
            e_row = L.E_SUN if mesh == "sun" else L.E_RING
            te = _lookup(ET[e_row], clock[mesh] - PL[k, L.L_GS if mesh == "sun" else L.L_GR], _cubic(P, e_row, te=True))
            # its rate: the flanks' potentials depend on the clock through e(tau), which the law takes as
            # prescribed, so e' does work from outside the equations, dV/de e' = te_sign F_k e' (F_k the
            # flank's spring force): into the external power (gm_kernel.c, the profile error's power)
            te_rate = _lookup_slope(ET[e_row], clock[mesh] - PL[k, L.L_GS if mesh == "sun" else L.L_GR],
                                    _cubic(P, e_row, te=True)) * clock_rate[mesh]
            gat, pat = d3.oop(j), d3.oop(3 + k)
            x_oop = np.concatenate([q[gat:gat + 3], q[pat:pat + 3]])
            v_oop = np.concatenate([v[gat:gat + 3], v[pat:pat + 3]])
            wob = np.array([0.0, *wobble_tilt(j), 0.0, *wobble_tilt(3 + k)])
            for fi, fl in enumerate(FLANKS):
                if fl == "A":
                    # compression gradient: gear x, y; gear rotation (from the carrier); zeta, eta, phi
                    line = PL[k, [L.L_ES_X, L.L_ES_Y]] if mesh == "sun" else PL[k, [L.L_ER_X, L.L_ER_Y]]
                    grad = np.array([line[0], line[1], r_base[mesh], sign_z * s_, -c_, sign_r * rbp])
                    table = L.K_SUN if mesh == "sun" else L.K_RING
                    gcol, scale, te_sign = (L.L_GS if mesh == "sun" else L.L_GR), 1.0, -1.0
                else:   # the back flank: its compression is -(delta_B + b), delta_B the mirrored line's
                    line = PL[k, [L.L_ESB_X, L.L_ESB_Y]] if mesh == "sun" else PL[k, [L.L_ERB_X, L.L_ERB_Y]]
                    grad = -np.array([line[0], line[1], r_base[mesh], -sign_z * s_, -c_, sign_r * rbp])
                    table = L.K_SUN_BACK if mesh == "sun" else L.K_RING_BACK
                    gcol = L.L_GSB if mesh == "sun" else L.L_GRB
                    scale = P[L.P_KB_S] if mesh == "sun" else P[L.P_KB_R]
                    te_sign = 1.0
                off = offsets[(mesh, fl)]
                row, trow, drow = d3.mesh_rows[k, mi, fi], d3.tilt_rows[k, mi, fi], d3.dh_rows[k, mi, fi]
                coords = np.array([xy[0], xy[1], phi_rel[j], rz, re, phi])
                rates = np.array([xyv[0], xyv[1], phiv_rel[j], zv, ev, phv])
                comp = grad @ coords + te_sign * te - off + row @ (x_oop + wob)
                rate = grad @ rates + row @ v_oop
                rec[dkeys[(mesh, fl)]][k] = comp + off if fl == "A" else -(comp + off)
                th = trow @ (x_oop + wob) + d3.tilt_offset[k, mi, fi]   # the face tilt (lead slope, runout)
                thv = trow @ v_oop
                kf = scale * _lookup(KT[table], clock[mesh] - PL[k, gcol], _cubic(P, table))
                cm = damping[mesh]
                if d3.face_slices:
                    if off < 0.0:
                        continue
                    F, M, D, flank_khb, e, p, spring = _sliced_flank(d3, mi, comp, rate, th, thv, drow @ x_oop,
                                                                     drow @ v_oop, kf, cm, always)
                    pe += e
                    pd += p
                    p_ext += te_sign * spring * te_rate
                    if fl == loaded:
                        khb[k, mi] = flank_khb
                    put_flank_load(F, M, D, k, mi, j, keys[(mesh, fl)], grad, row, trow, drow, gat, pat)
                    continue
                dq, dv = drow @ x_oop, drow @ v_oop
                a_half = math.sqrt(3.0 * d3.tilt_stiffness[mi] / d3.k_mean[mi])
                halves = (1.0, -1.0) if d3.helices == 2 else (1.0,)
                reach = abs(th) * a_half + abs(dq)
                full = always or _pushes_everywhere(comp, rate, th, thv, dq, dv, a_half, kf / len(halves),
                                                    cm / len(halves), halves)
                if fl == loaded:
                    khb[k, mi] = (_face_load_factor(comp, th, d3.face_tilt_stiffness[mi], d3.k_mean[mi],
                                                    d3.face_width[mi]) if full or off < 0.0 or not comp + reach > 0.0 else
                                  max(line_face(comp + sg * dq, th, 0.0, 0.0, a_half, 1.0, 0.0)["khb"]
                                      for sg in halves))
                if off < 0.0 or not (comp + reach > 0.0 or always):
                    continue   # no such flank, or open
                if not full:
                    # partial face contact: each half over its own half face
                    partial[k, mi, fi] = True
                    F = M = D = spring = 0.0
                    for sg in halves:
                        o = line_face(comp + sg * dq, th, rate + sg * dv, thv, a_half, kf / len(halves),
                                      cm / len(halves))
                        F, M, D, spring = F + o["F"], M + o["M"], D + sg * o["F"], spring + o["Fk"]
                        pe += o["E"]
                        pd += o["P"]
                    p_ext += te_sign * spring * te_rate
                    put_flank_load(F, M, D if d3.helices == 2 else 0.0, k, mi, j, keys[(mesh, fl)], grad, row, trow,
                                   drow, gat, pat)
                    continue
                F = kf * comp + cm * rate
                if F < 0.0 and not always:
                    F = 0.0    # a contact cannot pull
                pe += 0.5 * kf * comp * comp
                pd += (F - kf * comp) * rate
                p_ext += te_sign * kf * comp * te_rate
                rec[keys[(mesh, fl)]][k] = F
                # the planar loads -F grad: gear translation and torque, planet f_r, f_t, spin torque
                f_gear[j] -= F * grad[:2]
                q_gear[j] -= F * grad[2]
                planet_force[k] -= F * grad[3:]
                # out of the plane: -F s, the axial mesh force on the planet among them
                f_oop = -F * row
                # pushing along the whole face: the tilting spring and damper (following the stiffness wave)
                kt = d3.tilt_stiffness[mi] * kf / d3.k_mean[mi]
                ct = cm * d3.tilt_stiffness[mi] / d3.k_mean[mi]
                M = kt * th + ct * thv
                f_oop -= M * trow
                pe += 0.5 * kt * th * th
                pd += ct * thv * thv
                tilt_moment[k, mi] += M
                # a double helix: the halves' half-difference spring with the flank's stiffness and damper
                fd = kf * dq + cm * dv
                f_oop -= fd * drow
                pe += 0.5 * kf * dq * dq
                pd += cm * dv * dv
                axial_mesh[k, mi] += -F * row[3] - fd * drow[3]   # on the planet's z
                f3[gat:gat + 3] += f_oop[:3]
                f3[pat:pat + 3] += f_oop[3:]

    # --- planet bearings (carrier pin <-> planet, planet axes) -----------------------------------------
    station_force = np.zeros((nb, 2))
    x_c, v_c = q[0:2], v[0:2]
    f_carrier = np.zeros(2)
    bearing = np.zeros((n, 2))   # the bearing's force on the planet (radial, tangential)
    for k in range(n):
        i0 = L.planet_dof(k)
        cp, sp = PL[k, L.L_COS], PL[k, L.L_SIN]
        rel = np.array([q[i0] - (x_c[0] * cp + x_c[1] * sp) - PL[k, L.L_PIN_R],
                        q[i0 + 1] - (-x_c[0] * sp + x_c[1] * cp) - PL[k, L.L_PIN_T]])
        relv = np.array([v[i0] - (v_c[0] * cp + v_c[1] * sp), v[i0 + 1] - (-v_c[0] * sp + v_c[1] * cp)])
        if d3.station_gap[3 + k, 0] >= 0.0:   # at the stations (refused with rollers: three_d.py)
            fb, e, p, _ = _station_bearing(d3, 3 + k, rel, relv, q, v, f3, station_force)
        elif d3.roller_slices:
            fb, e, p, station_force[3 + k] = _sliced_rollers(P, d3, k, rel, relv, q, v, f3)
        else:   # at the mass centre: the rollers' or the linear law, the stations' outputs from its force
            if P[L.P_NROLL] > 0:
                fb, e, p = _rollers(P, rel, relv, q[i0 + 2])
            else:
                pen_r, pen_t, on = _clearance(rel[0], rel[1], P[L.P_GAP_P])
                fb = -np.array([P[L.P_KPR] * pen_r + P[L.P_CPR] * relv[0],
                                P[L.P_KPT] * pen_t + P[L.P_CPT] * relv[1]]) if on else np.zeros(2)
                e = 0.5 * (P[L.P_KPR] * pen_r ** 2 + P[L.P_KPT] * pen_t ** 2)
                p = P[L.P_CPR] * relv[0] ** 2 + P[L.P_CPT] * relv[1] ** 2 if on else 0.0
            station_force[3 + k] = _station_outputs(d3, 3 + k, fb, q, v)
        pe += e
        pd += p
        bearing[k] = fb
        planet_force[k, :2] += fb + f3[i0:i0 + 2]   # with the pin's remainder (the tilts' station coupling)
        f_carrier -= np.array([fb[0] * cp - fb[1] * sp, fb[0] * sp + fb[1] * cp])

    # --- seed 000's topology: the carrier bearing between carrier and ring ------------------------------
    # Its law is in housing axes (stiffness, clearance, the damper on the housing-frame relative rate), so
    # its potential depends on theta_c and its damper on theta_c': in the Lagrange equation of theta_c
    # those derivatives cancel the moment p x f it would take as an internal force (as a housing bearing's
    # do), so it loads the two members and not the carrier's equation (the kernel's form since this twin
    # found the difference).
    cb_ring = P[L.P_CB_RING] > 0.0
    f_cb = np.zeros(2)
    if cb_ring:
        fb, e, p = _radial_bearing(Cm[L.CARRIER], q[0:2] - q[3:5], v[0:2] - v[3:5], cs, sn, w_c)
        pe += e
        pd += p
        station_force[L.CARRIER] = _station_outputs(d3, L.CARRIER, fb, q, v)
        f_cb = fb

    # --- the carrier's equation takes the internal loads' moment (reference.py, docs/dynamics.md) -------
    def cross(p_, f_):
        return p_[0] * f_[1] - p_[1] * f_[0]

    m_int = -(q_gear[L.SUN] + q_gear[L.RING] + np.sum(planet_force[:, 2])
              + cross(q[6:8], f_gear[L.SUN]) + cross(q[3:5], f_gear[L.RING]) + cross(q[0:2], f_carrier)
              + sum((rc + q[L.planet_dof(k)]) * planet_force[k, 1] - q[L.planet_dof(k) + 1] * planet_force[k, 0]
                    for k in range(n)))

    # --- central members: housing bearings, shafts, gravity, unbalance ----------------------------------
    f_int = {L.CARRIER: f_carrier + f_cb, L.RING: f_gear[L.RING] - f_cb, L.SUN: f_gear[L.SUN]}
    shaft = np.zeros(3)
    f_tot = {}
    for j in range(3):
        # the bearing deflects from its zero (a misaligned bore's, else 0) at the housing-frame rate
        centre, centre_rate = q[3 * j:3 * j + 2] - zero[j, 0], v[3 * j:3 * j + 2] - zero[j, 1]
        bore = station_zero[j] if np.any(d3.bore[j]) else None
        if cb_ring and j == L.CARRIER:
            fb = np.zeros(2)
        elif d3.station_gap[j, 0] >= 0.0:
            # at the stations; the in-plane rates the housing frame's (as the planar bearing's)
            rate = np.array([v[3 * j] - w_c * q[3 * j + 1], v[3 * j + 1] + w_c * q[3 * j]])
            slip = w_c * np.array([-q[3 * j + 1], q[3 * j]]) + zero[j, 1]
            fb, e, p, work = _station_bearing(d3, j, centre, rate, q, v, f3, station_force, bore, slip)
            pe += e
            pd += p
            p_ext += work   # the frame's moment and the moving zero's work (x3_station_bearing's slip)
        else:
            fb, e, p = _radial_bearing(Cm[j], centre, centre_rate, cs, sn, w_c)
            pe += e
            pd += p
            station_force[j] = _station_outputs(d3, j, fb, q, v, bore)
        w_abs = v[3 * j + 2] + Om[2]
        ang = phi_rel[j] + Cm[j, L.C_UNB_PH]
        f_unb = Cm[j, L.C_M] * Cm[j, L.C_UNB] * w_abs ** 2 * np.array([math.cos(ang), math.sin(ang)])
        f_tot[j] = f_int[j] + fb + Cm[j, L.C_M] * g[:2] + f_unb + f3[3 * j:3 * j + 2]
        if MODE[j] == L.MODE_COUPLED:
            twist, slip = tref[j] - q[3 * j + 2], U[L.U_SPEED + j] - v[3 * j + 2]
            shaft[j] = Cm[j, L.C_KT] * twist + Cm[j, L.C_CT] * slip
            pe += 0.5 * Cm[j, L.C_KT] * twist ** 2
            pd += Cm[j, L.C_CT] * slip ** 2
            p_ext += shaft[j] * U[L.U_SPEED + j]
        elif MODE[j] == L.MODE_TORQUE:
            shaft[j] = U[L.U_TORQUE + j]
            p_ext += shaft[j] * v[3 * j + 2]
    # the axial support forces of springs without play (with play: above)
    for b in range(nb):
        if d3.axial_gap[b] <= 0.0:
            rows = d3.station_rows[b, 4]
            axial_force[b] = -(d3.stations[b, 5] * _row_dot(rows, q) + d3.stations[b, 6] * _row_dot(rows, v))

    # --- spins ---------------------------------------------------------------------------------------------
    acc_c = (shaft[L.CARRIER] + m_int) / Cm[L.CARRIER, L.C_I] - Om_dot[2]
    a[2] = acc_c
    a[5] = (q_gear[L.RING] + shaft[L.RING]) / Cm[L.RING, L.C_I] - Om_dot[2]
    a[8] = (q_gear[L.SUN] + shaft[L.SUN]) / Cm[L.SUN, L.C_I] - Om_dot[2]
    for k in range(n):
        a[L.planet_dof(k) + 2] = planet_force[k, 2] / P[L.P_IP] - acc_c - Om_dot[2]
    om_dot = om_dot_of(acc_c)

    # --- translations and tilts of every body, in its axes --------------------------------------------------
    ke = 0.0
    for b in range(nb):
        m_z, i_d, i_p, z_g = d3.bodies[b]
        iz = d3.oop(b)
        if b < 3:
            ix, m_xy = 3 * b, Cm[b, L.C_M]
            r = np.array([q[ix], q[ix + 1], z_g + q[iz]])
            om_b, om_dot_b, a0_b, grav = om, om_dot, a0, g
            f_xy = f_tot[b]
            spin, spin_acc = Om[2] + v[ix + 2], Om_dot[2] + a[ix + 2]   # the body's absolute spin
        else:
            k = b - 3
            ix, m_xy = L.planet_dof(k), P[L.P_MP]
            r = np.array([rc + q[ix], q[ix + 1], z_g + q[iz]])
            om_b, om_dot_b = planet_axes(om, k), planet_axes(om_dot, k)
            a0_b, grav = planet_axes(a0, k), planet_axes(g, k)
            ang = q[ix + 2] + PL[k, L.L_UNB_PH]
            unb = P[L.P_MP] * PL[k, L.L_UNB] * (w_c + Om[2] + v[ix + 2]) ** 2
            f_xy = planet_force[k, :2] + P[L.P_MP] * grav[:2] + unb * np.array([math.cos(ang), math.sin(ang)])
            spin, spin_acc = om[2] + v[ix + 2], om_dot[2] + a[ix + 2]
        u = np.array([v[ix], v[ix + 1], v[iz]])
        fict = _frame_acceleration(r, u, a0_b, om_b, om_dot_b)
        a[ix:ix + 2] = f_xy / m_xy - fict[:2]
        a[iz] = f3[iz] / m_z + grav[2] - fict[2]
        # the rotor equations (docs "Inertia and rotor terms") in the frame (p, q, w): g_b (gyro), s_b, e_b, h_b
        p_, q_, w = om_b
        pd_, qd_, wd = om_dot_b
        t1, t2 = q[iz + 1], q[iz + 2]
        t1v, t2v = v[iz + 1], v[iz + 2]
        h_b = i_p * spin - i_d * w
        gyro = i_p * spin - 2.0 * i_d * w
        s_b = w * h_b
        e_b = i_p * spin_acc - i_d * wd
        a[iz + 1] = (f3[iz + 1] - gyro * t2v - s_b * t1 - e_b * t2 - i_d * pd_ - q_ * h_b) / i_d
        a[iz + 2] = (f3[iz + 2] + gyro * t1v - s_b * t2 + e_b * t1 - i_d * qd_ + p_ * h_b) / i_d
        # the Jacobi potential, the circulatory and speed-change works, the housing rates' moments
        r2 = t1 * t1 + t2 * t2
        pe += 0.5 * s_b * r2
        s_b_rate = wd * h_b + w * e_b
        p_ext += e_b * (t1 * t2v - t2 * t1v) + 0.5 * s_b_rate * r2
        p_ext += (-i_d * pd_ - q_ * h_b) * t1v + (-i_d * qd_ + p_ * h_b) * t2v
        ke += 0.5 * (m_z * v[iz] ** 2 + i_d * (t1v ** 2 + t2v ** 2))

    # --- the planar kinetic energy (housing frame) and a moving housing's work --------------------------------
    ke += 0.5 * (Cm[L.CARRIER, L.C_I] * w_c ** 2 + Cm[L.RING, L.C_I] * v[5] ** 2 + Cm[L.SUN, L.C_I] * v[8] ** 2)
    for j in range(3):
        ke += 0.5 * Cm[j, L.C_M] * ((v[3 * j] - w_c * q[3 * j + 1]) ** 2 + (v[3 * j + 1] + w_c * q[3 * j]) ** 2)
    for k in range(n):
        i0 = L.planet_dof(k)
        ke += 0.5 * P[L.P_IP] * (w_c + v[i0 + 2]) ** 2
        ke += 0.5 * P[L.P_MP] * ((v[i0] - w_c * q[i0 + 1]) ** 2 + (v[i0 + 1] + w_c * (rc + q[i0])) ** 2)
    if has_base_motion(U):
        for b in range(nb):
            iz, z_g, m_z = d3.oop(b), d3.bodies[b, 3], d3.bodies[b, 0]
            if b < 3:
                ix, m_xy, to = 3 * b, Cm[b, L.C_M], (lambda x: x)
                r = np.array([q[ix], q[ix + 1], z_g + q[iz]])
            else:
                ix, m_xy, to = L.planet_dof(b - 3), P[L.P_MP], (lambda x, k=b - 3: planet_axes(x, k))
                r = np.array([rc + q[ix], q[ix + 1], z_g + q[iz]])
            u = np.array([v[ix] - w_c * r[1], v[ix + 1] + w_c * r[0], v[iz]])   # relative to the housing
            p_ext += _housing_power(m_xy, m_z, r, u, to(g), to(a0), to(Om), to(Om_dot))
        spins = (Cm[L.CARRIER, L.C_I] * w_c + Cm[L.RING, L.C_I] * v[5] + Cm[L.SUN, L.C_I] * v[8]
                 + P[L.P_IP] * sum(w_c + v[L.planet_dof(k) + 2] for k in range(n)))
        p_ext -= Om_dot[2] * spins

    rec.update({
        "bearing_radial": -bearing[:, 0], "bearing_tangential": -bearing[:, 1], "shaft": shaft,
        "kinetic_energy": ke, "potential_energy": pe, "external_power": p_ext, "dissipated_power": pd,
        "axial_mesh_force": axial_mesh, "tilting_moment": tilt_moment, "face_load_factor": khb,
        "partial_face_contact": partial,
        "station_force": station_force, "axial_support_force": axial_force,
    })
    return a, rec


def _sliced_flank(d3, mi, comp, rate, th, thv, dq, dv, kf, cm, always):
    """A face-sliced flank (docs "Face-sliced meshes"): each helix h (sigma_h = +1, -1 for a double helix)
    is n springs kf / (n H) with dampers cm / (n H) at offsets s_i along the face from its centre, the
    midpoints ((i + 1/2) / n - 1/2) stretched so that their tilting stiffness is the mesh's,
    sum k_i s_i^2 = k_tilt k / k_mean (s_i = u_i sqrt(12 k_tilt / k_mean / (1 - 1/n^2))).  Slice i
    compresses by d_i = comp + sigma_h dq + th s_i and acts only while d_i > 0 (a contact cannot pull).
    Returns the flank force F = sum f_i, the moment M = sum f_i s_i, the halves' difference
    D = sum sigma_h f_i, K_H-beta (the larger helix's peak over mean slice load; 0: open), the potential,
    the damper power and the springs' force sum k_i d_i."""
    n, helices = d3.face_slices, d3.helices
    u = (np.arange(n) + 0.5) / n - 0.5
    offsets = u * math.sqrt(12.0 * d3.tilt_stiffness[mi] / d3.k_mean[mi] / (1.0 - 1.0 / n ** 2))
    k_i, c_i = kf / (n * helices), cm / (n * helices)
    F = M = D = e = p = spring = 0.0
    khb = 0.0
    for sigma in ((1.0, -1.0) if helices == 2 else (1.0,)):
        loads = np.zeros(n)
        for i, s_i in enumerate(offsets):
            d_i = comp + sigma * dq + th * s_i
            if not (d_i > 0.0 or always):
                continue
            r_i = rate + sigma * dv + thv * s_i
            f_i = k_i * d_i + c_i * r_i
            if f_i < 0.0 and not always:
                f_i = 0.0
            loads[i] = f_i
            spring += k_i * d_i
            e += 0.5 * k_i * d_i * d_i
            p += (f_i - k_i * d_i) * r_i
        F += loads.sum()
        M += loads @ offsets
        D += sigma * loads.sum()
        if loads.sum() > 0.0:
            khb = max(khb, loads.max() / loads.mean())
    return F, M, D, khb, e, p, spring


def _housing_power(m_xy, m_z, r, u, g, a0, om, om_dot):
    """A moving housing's loads' power on one body [W] (docs "The work of a moving housing"): in the housing
    frame it feels m (g - a0 - om' x r - om x (om x r)) besides its real loads and the Coriolis force, which
    does no work on its housing-relative velocity u; m_xy the in-plane mass, m_z the axial one."""
    load = g - a0 - np.cross(om_dot, r) - np.cross(om, np.cross(om, r))
    return m_xy * (load[0] * u[0] + load[1] * u[1]) + m_z * load[2] * u[2]


def _rollers(P, rel, relv, phi):
    """The planar rolling-element law on the planet's relative deflection rel (radial, tangential): Z rollers
    at the cage angle, each K <rel . e_i - gap>_+^e, and the bearing damper while any touches.  Returns
    (force on the planet, potential, damper power)."""
    z = int(P[L.P_NROLL])
    force, e, hit = np.zeros(2), 0.0, False
    for i in range(z):
        alpha = P[L.P_CAGE] * phi + TWO_PI * i / z
        direction = np.array([math.cos(alpha), math.sin(alpha)])
        comp = rel @ direction - P[L.P_GAP_P]
        if comp > 0.0:
            force -= P[L.P_KROLL] * comp ** P[L.P_NEXP] * direction
            e += P[L.P_KROLL] * comp ** (P[L.P_NEXP] + 1.0) / (P[L.P_NEXP] + 1.0)
            hit = True
    p = 0.0
    if hit:
        damper = np.array([P[L.P_CPR], P[L.P_CPT]])
        force -= damper * relv
        p = float(damper @ relv ** 2)
    return force, e, p


def _sliced_rollers(P, d3, k, rel, relv, q, v, f3):
    """Planet k's sliced rolling-element bearing (docs "Sliced rolling-element planet bearings", "The
    line-contact law"): each station s (z_s) is a row of the Z rollers at the cage angle (cage ratio x the
    planet's spin from the carrier) + 2 pi i / Z, each roller n laminae at z_j = z_s - L/2 + (j + 1/2) L / n.
    Lamina j of roller i deflects along e_i by the planet's deflection from its pin there, rel + (a0 + z_j
    a1) . tilts (a tilted pin's offsets taken off), less the clearance (and the line law's crown drop at
    u_j = (2 j + 1) / n - 1), and carries Q = k_l <delta>_+^e: the planar law k_l = w_s K / n with its
    exponent (w_A the station's share), the line law K_L / n with 10/9 (whole rows).  -Q e_i acts on the
    planet at z_j (its tilts and the carrier's take the generalised parts, into f3) and on the pin
    opposite; the planar damper on the mass centre's rate while any lamina touches.  Returns (the in-plane
    resultant on the planet, potential, damper power, each row's force with its share of the damper)."""
    i0 = L.planet_dof(k)
    rows = d3.roller_rows[k]
    at = [d3.oop(3 + k) + 1, d3.oop(3 + k) + 2, d3.oop(L.CARRIER) + 1, d3.oop(L.CARRIER) + 2]
    a0 = np.array([rows[0:4] @ q[at] - rows[16], rows[4:8] @ q[at] - rows[17]])     # radial, tangential
    a1 = np.array([rows[8:12] @ q[at] - rows[18], rows[12:16] @ q[at] - rows[19]])
    z_stations, share_a, length = d3.roller_stations[:2], d3.roller_stations[2], d3.roller_stations[3]
    n, z_rollers = d3.roller_slices, int(P[L.P_NROLL])
    line = d3.roller_contact is not None
    u = (2.0 * np.arange(n) + 1.0) / n - 1.0
    if line:
        k_roller, exponent, (kind, drop) = d3.roller_contact[0], 10.0 / 9.0, d3.roller_contact[1:]
        crown = drop * u * u if kind == 1 else (-drop * np.log1p(-u * u) if kind == 2 else np.zeros(n))
    else:
        k_roller, exponent, crown = P[L.P_KROLL], P[L.P_NEXP], np.zeros(n)
    row_force, e, touching = np.zeros((2, 2)), 0.0, False
    for s, share in enumerate((share_a, 1.0 - share_a)):
        if not share > 0.0:
            continue
        k_l = (k_roller if line else share * k_roller) / n
        for j in range(n):
            z = z_stations[s] - 0.5 * length + (j + 0.5) * length / n
            deflection = rel + a0 + z * a1     # the planet's from its pin at z (radial, tangential)
            for i in range(z_rollers):
                alpha = P[L.P_CAGE] * q[i0 + 2] + TWO_PI * i / z_rollers
                direction = np.array([math.cos(alpha), math.sin(alpha)])
                delta = deflection @ direction - P[L.P_GAP_P] - crown[j]
                if not delta > 0.0:
                    continue
                load = k_l * delta ** exponent
                force = -load * direction
                row_force[s] += force
                e += load * delta / (exponent + 1.0)
                touching = True
                for c, target in enumerate(at):   # the tilts' generalised parts at z
                    f3[target] += force[0] * (rows[c] + z * rows[8 + c]) + force[1] * (rows[4 + c] + z * rows[12 + c])
    damper = -np.array([P[L.P_CPR], P[L.P_CPT]]) * relv if touching else np.zeros(2)
    p = -float(damper @ relv)
    stations = [math.hypot(*(row_force[s] + share * damper)) for s, share in enumerate((share_a, 1.0 - share_a))]
    return row_force.sum(axis=0) + damper, e, p, np.array(stations)


def _station_deflection(d3, b, s, centre, centre_rate, q, v, bore=None):
    """Station s (0: A, 1: B) of body b: the mass centre's in-plane deflection (body minus support, its
    axes) plus the station row's tilt part (less a tilted pin's offset, and a misaligned bore's: ``bore``,
    the offsets and their rates, None: none), and its rate."""
    rows = d3.station_rows[b]
    offset, offset_rate = (np.zeros(4), np.zeros(4)) if bore is None else bore
    dq = np.array([centre[c] + _row_dot(rows[2 * s + c], q) - d3.station_offset[b, 2 * s + c] - offset[2 * s + c]
                   for c in (0, 1)])
    dv = np.array([centre_rate[c] + _row_dot(rows[2 * s + c], v) - offset_rate[2 * s + c] for c in (0, 1)])
    return dq, dv


def _station_bearing(d3, b, centre, centre_rate, q, v, f3, station_force, bore=None, slip=None):
    """Body b's radial bearing at its two stations (station_clearance_um): each station its share of the
    stiffness and damping and its own circular dead zone; the tilts (and a planet's carrier) take the
    station forces' generalised parts (into f3).  Returns (the in-plane resultant on the body, potential,
    damper power, the work its loads do outside the record); the station forces into station_force.

    ``slip`` (a central member; None: a planet, whose pin turns with the frame): the rate at which the
    housing-frame motion of the mass centre and the moving zero leave the carrier-frame potential behind,
    w_c z x q + q0' (q0' the bore zero's carrier-frame rate).  The record's kinetic energy is the housing
    frame's and the bearing's potential the carrier frame's, so its loads put F_k . (slip + bo') (spring)
    and F_d . bo' (damper, which acts on the housing-frame rate) into the record from outside, bo' the
    rate of a misaligned bore's station offsets (docs "Energy", "Misaligned bores")."""
    st = d3.stations[b]
    k, c = st[1:3], st[3:5]
    offset_rate = np.zeros(4) if bore is None else bore[1]
    total, e, p, work = np.zeros(2), 0.0, 0.0, 0.0
    for s, share in enumerate((st[0], 1.0 - st[0])):
        dq, dv = _station_deflection(d3, b, s, centre, centre_rate, q, v, bore)
        px, py, on = _clearance(dq[0], dq[1], d3.station_gap[b, s])
        force = np.zeros(2)
        if share > 0.0 and on:
            pen = np.array([float(px), float(py)])
            spring, damper = -share * k * pen, -share * c * dv
            force = spring + damper
            if slip is not None:
                bo_rate = offset_rate[2 * s:2 * s + 2]
                work += spring @ (slip + bo_rate) + damper @ bo_rate
            e += 0.5 * share * float(k @ pen ** 2)
            p += share * float(c @ dv ** 2)
            for comp in (0, 1):
                _row_add(d3.station_rows[b, 2 * s + comp], force[comp], f3)
        total += force
        station_force[b, s] = math.hypot(*force)
    return total, e, p, work


def _station_outputs(d3, b, fb, q, v, bore=None):
    """The support forces at stations A and B [N] of a body whose radial bearing acts at its mass centre
    (fb: that bearing's force on the body, its axes): each station its share of fb plus its linear springs
    and dampers on the station row's tilt deflection."""
    st = d3.stations[b]
    out = np.zeros(2)
    for s, share in enumerate((st[0], 1.0 - st[0])):
        dq, dv = _station_deflection(d3, b, s, np.zeros(2), np.zeros(2), q, v, bore)
        out[s] = math.hypot(*(share * (fb - st[1:3] * dq - st[3:5] * dv)))
    return out


def record_3d(rec) -> np.ndarray:
    """The 3-D outputs of ``rec`` in the kernel's order (gm_internal.h GM3_REC; three_d.rec3_labels): per
    planet blocks of N (axial mesh force sun, ring; tilting moment sun, ring; face-load factor sun, ring),
    then per body blocks of N + 3 (station A, station B, axial support force)."""
    per_planet = [rec["axial_mesh_force"][:, 0], rec["axial_mesh_force"][:, 1], rec["tilting_moment"][:, 0],
                  rec["tilting_moment"][:, 1], rec["face_load_factor"][:, 0], rec["face_load_factor"][:, 1]]
    per_body = [rec["station_force"][:, 0], rec["station_force"][:, 1], rec["axial_support_force"]]
    return np.concatenate(per_planet + per_body)


def record_planar(rec) -> np.ndarray:
    """The planar part of the record in the kernel's order (reference.record_row's after t, q, v, a)."""
    return np.concatenate([rec["f_sun"], rec["f_sun_back"], rec["f_ring"], rec["f_ring_back"], rec["delta_sun"],
                           rec["delta_sun_b"], rec["delta_ring"], rec["delta_ring_b"], rec["bearing_radial"],
                           rec["bearing_tangential"], rec["shaft"],
                           [rec["kinetic_energy"], rec["potential_energy"], rec["external_power"],
                            rec["dissipated_power"]]])
