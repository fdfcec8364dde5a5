"""The gear model as a PeriodicSystem: the C kernel's own accelerations about the rigid motion at
the operating point.

The coordinates q of the time-domain model hold absolute shaft angles that grow.  Here

    q(t) = q_0 + v_nom t + x(t),      v = v_nom + x'(t),      tref_j(t) = tref_j(0) + omega_ref_j t

with (q_0, tref(0)) the simulator's start (the static equilibrium) and v_nom its velocities (the
operating point's speeds: carrier, ring and sun absolute, each planet's spin relative to the
carrier), so x is the periodic vibration about the static solution.  x'' = a(q, v, tref, U) with
a from ``gm_kernel_evaluate_batch`` (csrc/model/gm_kernel.c): the same equations the Simulator
and the FMU step (the nominal motion has no acceleration).

The parameter p is the input member's speed [rpm]: a speed changes only the speeds (v_nom, the
reference speeds in U, the period), not the model's arrays (the static equilibrium's
centrifugal part is absorbed by x), so a continuation in speed needs no rebuild.

**The common period** (``excitations``): every excitation of the model and its rate --
the mesh stiffness and static TE at f_m (always), gravity, housing motion and anisotropic
housing bearings at the carrier rate (they are fixed in housing axes, the model works in
carrier axes), runout and unbalance of sun or ring at their rate relative to the carrier, planet
runout, unbalance and rolling-element bearings at the planet spin rate.  Pin errors and carrier
unbalance are fixed in the carrier frame (constant).  The period T is the shortest whole number
M of mesh periods in which every rate completes whole cycles (each rate's ratio to f_m as a
fraction with a denominator up to ``MAX_PERIODS``); a set whose rates have no common period
within ``MAX_PERIODS`` mesh periods is refused with a message naming the excitation (a
quasi-periodic response is not a periodic steady state; the time domain is the tool for it).
"""

from __future__ import annotations

import ctypes
import math
from fractions import Fraction

import numpy as np

from ...errors import ParameterError, SimulationError
from .. import clib
from ..dynamics import layout as L
from .system import PeriodicSystem

MAX_PERIODS = 400            # mesh periods in the longest common period accepted
_P = ctypes.POINTER(ctypes.c_double)
_BATCH = None


def _batch():
    global _BATCH
    if _BATCH is None:
        # arrays as addresses (c_void_p: ndarray.ctypes.data), as _samples_fn: a typed pointer
        # costs microseconds to make, a tenth of a millisecond for a record's eleven
        a = ctypes.c_void_p
        _BATCH = clib.function("gm_kernel_evaluate_batch", None, ctypes.c_int, ctypes.c_int, a, a, a, a, a, a,
                               ctypes.c_int, a, a, a, a, ctypes.c_int, a, a)
    return _BATCH


_SAMPLES = None


def _samples_fn():
    """gm_balance_samples (csrc/model/gm_balance.c): accelerations and their finite-difference
    Jacobians at the balance's samples, the perturbed states formed in C."""
    global _SAMPLES
    if _SAMPLES is None:
        # arrays as addresses (c_void_p: ndarray.ctypes.data, an int): a few hundred calls a
        # speed, and a typed pointer costs microseconds to make
        a = ctypes.c_void_p
        _SAMPLES = clib.function("gm_balance_samples", None, ctypes.c_int, ctypes.c_int, a, a, a, a, a, a,
                                 ctypes.c_int, a, a, a, a, a, a, a, a, a, ctypes.c_int, a, a, a)
    return _SAMPLES


_DENSE = None


def _dense_fn():
    """gm_balance_dense (csrc/model/gm_balance.c): the loaded and back-side mesh forces at K states
    and their statistics, the states formed in C."""
    global _DENSE
    if _DENSE is None:
        a = ctypes.c_void_p
        _DENSE = clib.function("gm_balance_dense", None, ctypes.c_int, ctypes.c_int, a, a, a, a, a, a, ctypes.c_int,
                               a, a, a, a, a, a, a, ctypes.c_int, a, a, a)
    return _DENSE


# the rows of GearSystem.dense's statistics
DENSE_STATISTICS = ("mean_N", "rms_N", "alternating_rms_N", "peak_N", "min_N", "loss_fraction", "back_fraction")


def _balance_model(sim):
    """The balance model's arrays (ring.py: the 3-D model, the elastic ring, the flexible housing,
    as the Simulator runs them) when the Simulator's model has any of them, else None (the plain
    planar arrays' fast path)."""
    model = sim.model
    if not (getattr(model, "n_out_of_plane", 0) or getattr(model, "n_ring_modes", 0)
            or getattr(sim, "housing_modes", None) is not None):
        return None
    from .ring import BalanceModel, simulator_text

    h = BalanceModel(simulator_text(sim), sim.gearset.planets, sim.data.MODE)
    if (h.n_q, h.n_out_of_plane, h.n_modes) != (sim.n_q, model.n_out_of_plane, model.n_ring_modes):
        raise SimulationError(f"steady state: the balance model has {h.n_q} coordinates ({h.n_out_of_plane} "
                              f"out-of-plane, {h.n_modes} ring modes), the Simulator's {sim.n_q} "
                              f"({model.n_out_of_plane}, {model.n_ring_modes})")
    # face-sliced meshes (three_d.face_slices): each slice is a nonsmooth element of the stability
    # analysis of its own (saltation.gear_slice_compressions, gear_contact, gear_saltations)
    return h


def _rotations(n_planets: int, nq: int) -> np.ndarray:
    """True at the coordinates that turn in the nominal motion: the central members' and the
    planets' angles (layout.py); the translations, the out-of-plane coordinates and the modal
    ones stay at their static values."""
    turn = np.zeros(nq, bool)
    turn[[3 * j + 2 for j in range(3)] + [L.planet_dof(k) + 2 for k in range(n_planets)]] = True
    return turn


def _ptr(a):
    return a.ctypes.data_as(_P)


class GearSystem(PeriodicSystem):
    """The periodic vibration of one Simulator's gear set at its operating point (module
    docstring); ``p`` = the input member's speed [rpm] (the simulator's own at ``p_ref``)."""

    fd_relative_step = 1e-4

    def __init__(self, sim):
        self.sim = sim
        d = sim.data
        self.n_planets = sim.gearset.planets
        self.n_dof = sim.n_q
        # the 3-D model's out-of-plane coordinates, the elastic ring's and the housing's modes:
        # more coordinates of the same residual (ring.py); None: the plain planar arrays
        self.model = _balance_model(sim)
        self.ring = self.model if self.model is not None and self.model.n_modes else None
        self.n_ring_modes = 0 if self.ring is None else self.ring.n_modes
        self.n_out_of_plane = 0 if self.model is None else self.model.n_out_of_plane
        self.n_housing_modes = 0 if self.model is None else self.model.n_housing_modes
        self.arrays = [np.ascontiguousarray(a, dtype=float) for a in (d.P, d.C, d.PL, d.KT, d.ET)]
        self.mode = np.ascontiguousarray(d.MODE, dtype=np.int32)
        self.m = int(self.arrays[3].shape[1])
        st = sim.state
        nq = self.n_dof
        self.q0, self.v0, self.tref0 = st[:nq].copy(), st[nq:2 * nq].copy(), st[2 * nq:2 * nq + 3].copy()
        if self.model is not None:
            # the nominal motion: only the rotations turn (the static start's other rates are 0
            # but for the round-off of its solve; the planar path keeps the start's as they are)
            self.v0[~_rotations(self.n_planets, nq)] = 0.0
        self.U0 = np.ascontiguousarray(sim.default_inputs, dtype=float)
        self.p_ref = float(sim.options.speed_rpm)
        self.mesh_period_ref = float(sim.mesh_period_s)
        self.loaded_b = d.info.get("loaded_flank") == "B"
        # the recorded values per evaluation: the C model's (planar first, then 3-D and the ring's)
        self.n_rec = L.R_PER_PLANET * self.n_planets + L.N_R_SCALARS if self.model is None else self.model.n_rec
        P = self.arrays[0]
        # the nominal (static, equal-sharing) mesh forces from the operating point's torques:
        # sun torque / (N r_bs), ring torque / (N r_br) [N] -- the dynamic factor's reference
        tq = sim.kinematics.torque_Nm
        self.nominal_mesh_force_N = (abs(tq["sun"]) / (self.n_planets * P[L.P_RBS]),
                                     abs(tq["ring"]) / (self.n_planets * P[L.P_RBR]))
        # the scale of the unknowns: the static mesh deflection (1e-7 m unloaded); angles as the
        # arc at their base (carrier: pin) radius
        k_mean = float(np.mean(self.arrays[3][[L.K_SUN, L.K_RING]]))
        d_ref = max(float(np.mean(self.nominal_mesh_force_N)) / k_mean if k_mean > 0 else 0.0, 1e-7)
        radius = {0: P[L.P_RC], 1: P[L.P_RBR], 2: P[L.P_RBS]}
        scale = np.full(nq, d_ref)
        for j in range(3):
            scale[3 * j + 2] = d_ref / radius[j]
        for k in range(self.n_planets):
            scale[L.planet_dof(k) + 2] = d_ref / P[L.P_RBP]
        if self.model is not None:
            self._extended_scale(scale, d_ref, P)
        self.scale = scale
        self.deflection_scale_m = d_ref
        # rigid-body rotation: no member held to a reference angle
        self.zero_modes = 0 if np.any(self.mode == L.MODE_COUPLED) else 1
        self.periods, self.rates = common_period(self)
        # the common period in mesh periods; ``periods`` is the solution's (k of them: set_subharmonic)
        self.common_periods, self.subharmonic = self.periods, 1
        self._fixed_args = None

    def set_subharmonic(self, k: int) -> None:
        """Solutions of k common periods (a period-doubled orbit: k = 2): ``period`` and
        ``periods`` are then k times the common ones; the excitations are unchanged."""
        self.subharmonic = int(k)
        self.periods = self.common_periods * self.subharmonic
        self._at_speed = None

    def _extended_scale(self, scale: np.ndarray, d_ref: float, P: np.ndarray) -> None:
        """The unknowns' scale of the balance model's coordinates, in place (after the planar
        ones): an axial displacement as the deflection d_ref, a tilt as d_ref over the face width
        (the tilt that moves the face's ends by d_ref / 2; the ring's mesh for the ring, the
        sun's for the sun, the wider for the carrier and the planets), a ring mode as d_ref over
        its largest amplitude, a housing mode as d_ref over its largest seat motion (a seat's
        rotation times its member's radius, a tilt times the face width)."""
        h, nqp = self.model, 3 * (self.n_planets + 3)
        at = nqp
        if h.n_out_of_plane:
            b_sun, b_ring = (float(w) if w > 0.0 else 1.0 for w in h.face_width_m)
            width = [max(b_sun, b_ring), b_ring, b_sun] + [max(b_sun, b_ring)] * self.n_planets
            for b, w in enumerate(width):
                scale[at + 3 * b] = d_ref
                scale[at + 3 * b + 1:at + 3 * b + 3] = d_ref / w
            at += h.n_out_of_plane
        if h.n_modes:
            amp = h.amplitude_m
            scale[at:at + h.n_modes] = d_ref / np.where(amp > 0.0, amp, 1.0)
            at += h.n_modes
        if h.n_housing_modes:
            radius = np.array([P[L.P_RC], P[L.P_RBR], P[L.P_RBS]])
            lengths = np.tile(np.c_[np.ones(3), np.ones(3), radius].ravel(), 1)            # x, y, theta r
            b = max(float(np.max(h.face_width_m)), 0.0) or 1.0
            lengths3 = np.tile([1.0, b, b], 3)                                              # z, tilts b
            amp = np.maximum(np.max(np.abs(h.housing_seat) * lengths, axis=1),
                             np.max(np.abs(h.housing_seat3) * lengths3, axis=1))
            scale[at:at + h.n_housing_modes] = d_ref / np.where(amp > 0.0, amp, 1.0)

    def model_name(self) -> str:
        """The model's parts in words (messages)."""
        h = self.model
        if h is None:
            return "the planar model"
        parts = (["the 3-D model (options.three_d)"] if h.n_out_of_plane else []) + \
            (["the elastic ring ([ring] model = \"elastic\")"] if h.n_modes else []) + \
            (["the flexible housing (options.housing)"] if h.n_housing_modes else [])
        return " and ".join(parts)

    def linear_contacts(self, on: bool) -> None:
        """Switch the tooth contacts to the linear model (drive sides always engaged, no back
        side: the kernel's statics model, P_ALWAYS) or back.  Newton's method starts from the
        linear model's periodic solution: from the rigid motion a static TE of several static
        deflections opens every mesh at once and the first Jacobians see no stiffness."""
        P = self.arrays[0]
        # the unloaded flank is taken out (an offset < 0: absent), the loaded one always engaged
        keys = (L.P_ALWAYS, L.P_BA_S, L.P_BA_R) if self.loaded_b else (L.P_ALWAYS, L.P_B_S, L.P_B_R)
        if on:
            self._contacts = tuple(P[k] for k in keys)
            P[list(keys)] = (1.0, -1.0, -1.0)
        elif getattr(self, "_contacts", None) is not None:
            P[list(keys)] = self._contacts
            self._contacts = None

    @property
    def has_clearances(self) -> bool:
        """Whether a bearing has a clearance or rolling elements, or a mesh face slices: contacts
        that open and close without showing in the mesh forces (``contact_state`` does not see
        them; a slice lifts off while its flank still carries load)."""
        P, C = self.arrays[0], self.arrays[1]
        h = self.model
        # 3-D: axial clearances, station bearings (radial clearances at two stations) and sliced
        # rolling elements are contacts of the same kind
        three_d = h is not None and bool(h.axial_clearances or h.station_bearings or h.roller_slices
                                         or h.face_slices)
        return bool(P[L.P_GAP_P] > 0.0 or P[L.P_NROLL] > 0 or np.any(C[:, L.C_GAP] > 0.0) or three_d)

    def contact_state(self, t, x, v, p) -> np.ndarray:
        """At K states (as ``forces``): whether each loaded flank is in contact and each back
        side touched (K x 4N, bool) -- where the equations' Jacobian jumps when it changes."""
        rec = self.recorded(t, x, v, p)
        return np.hstack([self.loaded_forces(rec) > 0.0, self.back_forces(rec) > 0.0])

    # -- the operating point at p ---------------------------------------------------------------------
    def at(self, p: float) -> GearSystem:
        """The system at parameter p: this one (p is the speed; keyed.KeyedGearSystem rebuilds)."""
        return self

    def speed_of(self, p: float) -> float:
        return float(p)

    def ratio(self, p: float) -> float:
        return float(p) / self.p_ref

    def mesh_period(self, p: float) -> float:
        return self.mesh_period_ref / abs(self.ratio(p))

    def period(self, p: float) -> float:
        return self.periods * self.mesh_period(p)

    def inputs(self, p: float) -> np.ndarray:
        U = self.U0.copy()
        U[L.U_SPEED:L.U_SPEED + 3] *= self.ratio(p)
        return U

    def _states(self, t, x, v, p):
        s = self.ratio(p)
        vn = self.v0 * s
        U = self.inputs(p)
        Q = np.ascontiguousarray(self.q0 + np.outer(t, vn) + x)
        V = np.ascontiguousarray(vn + v)
        TREF = np.ascontiguousarray(self.tref0 + np.outer(t, U[L.U_SPEED:L.U_SPEED + 3]))
        return Q, V, TREF, U

    def forces(self, t, x, v, p):
        return self._samples(t, x, v, p, False)[0]

    def _speed_args(self, p):
        """The arrays of the speed p the compiled calls take -- the nominal velocities, the
        inputs, the finite-difference steps -- and their addresses, kept for the last p (a
        Newton iteration calls the model several times at one speed)."""
        cached = getattr(self, "_at_speed", None)
        if cached is None or cached[0] != p:
            vn = self.v0 * self.ratio(p)
            U = self.inputs(p)
            hx = self.fd_relative_step * self.scale
            # the velocity step from the common period (not a subharmonic solution's): the same
            # Jacobians at the same states whatever the solution's period
            hv = hx * (2.0 * np.pi * self.subharmonic / self.period(p))
            arrays = (vn, U, hx, hv)
            cached = (p, arrays, tuple(a.ctypes.data for a in arrays))
            self._at_speed = cached
        return cached[1], cached[2]

    def _samples(self, t, x, v, p, jacobian, central=True):
        K, n = x.shape
        t = np.ascontiguousarray(t, dtype=float)
        x = np.ascontiguousarray(x, dtype=float)
        v = np.ascontiguousarray(v, dtype=float)
        _, (vn, U, hx, hv) = self._speed_args(p)
        F = np.empty((K, n))
        if self._fixed_args is None:
            # the model's arrays are updated in place (linear_contacts), never replaced
            self._fixed_args = [a.ctypes.data for a in self.arrays] + [self.mode.ctypes.data]
            self._state_args = (self.q0.ctypes.data, self.tref0.ctypes.data)
        JX = JV = None
        jac_args = (None, None)
        if jacobian:
            JX, JV = np.empty((K, n, n)), np.empty((K, n, n))
            jac_args = (hx, hv)
        q0, tref0 = self._state_args
        fn = _samples_fn() if self.model is None else self.model.samples
        fn(self.n_planets, self.m, *self._fixed_args, K, t.ctypes.data, x.ctypes.data, v.ctypes.data, q0,
                      vn, tref0, U, *jac_args, int(central), F.ctypes.data,
                      None if JX is None else JX.ctypes.data, None if JV is None else JV.ctypes.data)
        return F, JX, JV

    def jacobians(self, t, x, v, p, central: bool = True):
        """(f, df/dx, df/dv) at K states: the central differences of PeriodicSystem.jacobians,
        the perturbed states formed and evaluated in C (gm_balance_samples); ``central=False``:
        forward differences, half the model evaluations (the Floquet analysis's: the forces are
        piecewise linear in the vibration, so away from a contact kink both are exact to the
        round-off and the geometric nonlinearity: 1e-8 of the largest entry on seed 000's set-up,
        at 40 Hz and at 341 Hz with 13 % contact loss)."""
        return self._samples(t, x, v, p, True, central)

    def recorded(self, t, x, v, p) -> np.ndarray:
        """The kernel's recorded values (layout.py: mesh forces, deflections, bearing forces,
        scalars) at K states (K x (10 N + 7))."""
        Q, V, TREF, U = self._states(np.asarray(t, float), x, v, p)
        K = Q.shape[0]
        A = np.empty((K, self.n_dof))
        REC = np.empty((K, self.n_rec))
        if self._fixed_args is None:
            self._samples(t[:1], x[:1], v[:1], p, False)       # sets the fixed arguments
        U = np.ascontiguousarray(U, dtype=float)
        if self.model is not None:
            self.model.evaluate(self.n_planets, self.m, *self._fixed_args, K, Q.ctypes.data, V.ctypes.data,
                                TREF.ctypes.data, U.ctypes.data, A.ctypes.data, REC.ctypes.data)
            return REC
        _batch()(self.n_planets, self.m, *self._fixed_args, K, Q.ctypes.data, V.ctypes.data, TREF.ctypes.data,
                 U.ctypes.data, 0, A.ctypes.data, REC.ctypes.data)
        return REC

    def dense(self, t, x, v, p):
        """(loaded forces, back-side forces, statistics) at K states (as ``forces``): the forces
        K x 2N (as ``loaded_forces``), the statistics 7 x 2N over the K values of each column,
        rows DENSE_STATISTICS: mean, RMS, alternating RMS (standard deviation), peak, min, the
        fraction out of contact (loaded force <= 0) and with the back side in contact (> 0) --
        one compiled call (gm_balance_dense, or the balance model's gm_balance_model_dense)."""
        K = x.shape[0]
        t = np.ascontiguousarray(t, dtype=float)
        x = np.ascontiguousarray(x, dtype=float)
        v = np.ascontiguousarray(v, dtype=float)
        _, (vn, U, _, _) = self._speed_args(p)
        if self._fixed_args is None:
            self._samples(t[:1], x[:1], v[:1], p, False)       # sets the fixed arguments
        n2 = 2 * self.n_planets
        F, B, stats = np.empty((K, n2)), np.empty((K, n2)), np.empty((len(DENSE_STATISTICS), n2))
        q0, tref0 = self._state_args
        fn = _dense_fn() if self.model is None else self.model.dense
        fn(self.n_planets, self.m, *self._fixed_args, K, t.ctypes.data, x.ctypes.data, v.ctypes.data, q0,
           vn, tref0, U, int(self.loaded_b), F.ctypes.data, B.ctypes.data, stats.ctypes.data)
        return F, B, stats

    def axial_mesh_forces(self, rec: np.ndarray) -> np.ndarray:
        """The 3-D model's axial mesh forces on the planets (K x 2N: sun-planet 1..N, ring-planet
        1..N) [N] of recorded rows: the first block of the 3-D record, after the planar one
        (gm_internal.h GM3_REC, three_d.REC_PER_PLANET)."""
        if not self.n_out_of_plane:
            raise ParameterError("axial mesh forces: only the 3-D model (options.three_d) has them")
        at = L.R_PER_PLANET * self.n_planets + L.N_R_SCALARS
        return rec[:, at:at + 2 * self.n_planets]

    def loaded_forces(self, rec: np.ndarray) -> np.ndarray:
        """Loaded-flank mesh forces (K x 2N: sun-planet 1..N, ring-planet 1..N) [N] of recorded rows."""
        n = self.n_planets
        a = 1 if self.loaded_b else 0
        return np.hstack([rec[:, a * n:(a + 1) * n], rec[:, (2 + a) * n:(3 + a) * n]])

    def back_forces(self, rec: np.ndarray) -> np.ndarray:
        n = self.n_planets
        b = 0 if self.loaded_b else 1
        return np.hstack([rec[:, b * n:(b + 1) * n], rec[:, (2 + b) * n:(3 + b) * n]])


def integrate(system: GearSystem, x0: np.ndarray, v0: np.ndarray, p: float, t0: float, duration: float,
              steps: int, integrator: str = "rk4") -> tuple[np.ndarray, np.ndarray]:
    """(x, v) at t0 + duration from (x0, v0) at t0: the compiled stepper (``gm_kernel_integrate``,
    csrc/model/gm_kernel.c) on the same arrays, ``steps`` fixed steps."""
    if system.model is not None:
        # the compiled stepper runs on the plain (planar, rigid-ring, rigid-housing) arrays
        raise ParameterError(f"steady state with {system.model_name()}: floquet='integrator' runs the compiled "
                             f"planar stepper (rigid ring, rigid housing), not this model's coordinates; use the "
                             f"sampled Floquet analysis (the default)")
    f = clib.function("gm_kernel_integrate", ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int, _P, _P, _P, _P,
                      _P, ctypes.POINTER(ctypes.c_int), _P, ctypes.c_double, ctypes.c_double, ctypes.c_int, _P, _P,
                      ctypes.c_int, ctypes.c_int, _P, _P)
    work_size = clib.function("gm_kernel_work_size", ctypes.c_int, ctypes.c_int)(system.n_planets)
    nq = system.n_dof
    Q, V, TREF, U = system._states(np.array([t0]), np.asarray(x0, float)[None, :], np.asarray(v0, float)[None, :], p)
    state = np.ascontiguousarray(np.concatenate([Q[0], V[0], TREF[0]]))
    aux = np.zeros(L.c_aux_width(system.n_planets))
    work = np.zeros(work_size)
    P, C, PL, KT, ET = system.arrays
    got = f({"verlet": 0, "rk4": 1}[integrator], system.n_planets, system.m, _ptr(P), _ptr(C), _ptr(PL), _ptr(KT),
            _ptr(ET), system.mode.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), _ptr(state), t0, duration / steps,
            steps, _ptr(U), None, 0, 1, _ptr(aux), _ptr(work))
    if got < 0:
        raise SimulationError(f"integrate: the state became non-finite at step {-got}")
    vn = system.v0 * system.ratio(p)
    t1 = t0 + duration
    return state[:nq] - system.q0 - vn * t1, state[nq:2 * nq] - vn


def integrate_period(system: GearSystem, x0: np.ndarray, v0: np.ndarray, p: float, steps: int = 4096,
                     integrator: str = "rk4") -> tuple[np.ndarray, np.ndarray]:
    """(x, v) one common period after (x0, v0) at t = 0 (``integrate``)."""
    return integrate(system, x0, v0, p, 0.0, system.period(p), steps, integrator)


def time_domain_samples(system: GearSystem, p: float, samples: int, transient_periods: int = 100,
                        steps_per_mesh: int = 256) -> np.ndarray:
    """x at ``samples`` equally spaced times of one common period after ``transient_periods`` mesh
    periods from the static solution (samples x n_q): a start for Newton's method where the
    linear-contact one is too far off (a run-up lands on a stable orbit).  The step is also
    bounded by the simulator's stability bound omega_max h <= 1 (``Simulator.max_step_s``): at
    low mesh frequency 256 steps a mesh period are longer than that -- with a carrier-bearing
    clearance and gravity at 30 Hz on PG-B the run-up diverged (Verlet is unstable beyond it)."""
    if system.model is not None:
        return _run_up_by_simulator(system, p, samples, transient_periods, steps_per_mesh)
    T = system.period(p)
    n = system.n_dof
    steps = max(1, int(round(steps_per_mesh * system.periods / samples)))
    h_max = float(getattr(system.sim, "max_step_s", 0.0) or 0.0)
    if h_max > 0.0:
        steps = max(steps, int(np.ceil(T / samples / h_max)))
    whole = int(np.ceil(transient_periods / system.periods))
    x, v = integrate(system, np.zeros(n), np.zeros(n), p, 0.0, whole * T, whole * steps * samples, "verlet")
    out = np.empty((samples, n))
    t = whole * T
    for k in range(samples):
        out[k] = x
        x, v = integrate(system, x, v, p, t, T / samples, steps, "verlet")
        t += T / samples
    return out



def _run_up_by_simulator(system: GearSystem, p: float, samples: int, transient_periods: int,
                         steps_per_mesh: int) -> np.ndarray:
    """time_domain_samples with the balance model (3-D, elastic ring, flexible housing): the
    compiled stepper of ``integrate`` runs the plain arrays, so the run-up is a Simulator's at the speed of p (the same gear set
    and options; its own step, its Verlet flow of the ring's modes), x measured from this
    system's rigid motion at each sample's time (the static solution at p_ref: the difference
    is a constant in x)."""
    import dataclasses

    from ..dynamics.simulator import Simulator

    opts = dataclasses.replace(system.sim.options, speed_rpm=float(system.speed_of(p)),
                               steps_per_mesh=int(steps_per_mesh))
    sim = Simulator(system.sim.gearset, opts, record=False)
    T = system.period(p)
    nq = system.n_dof
    vn = system.v0 * system.ratio(p)
    sim.run(int(np.ceil(transient_periods / system.periods)) * T)
    out = np.empty((samples, nq))
    for k in range(samples):
        st = sim.get_state()
        out[k] = st[1:1 + nq] - system.q0 - vn * st[0]
        sim.run(T / samples)
    return out


def monodromy_by_integration(system: GearSystem, x0: np.ndarray, v0: np.ndarray, p: float, steps: int = 4096,
                             relative_step: float = 1e-4) -> np.ndarray:
    """The monodromy matrix by central finite differences of the compiled stepper over one
    period (2 x 2 n_q integrations): the independent check of floquet.monodromy's sampled
    variational equations."""
    n = system.n_dof
    M = np.zeros((2 * n, 2 * n))
    T = system.period(p)
    for i in range(2 * n):
        h = relative_step * system.scale[i % n] * (1.0 if i < n else 2.0 * np.pi / T)
        cols = []
        for sign in (1.0, -1.0):
            dx, dv = np.zeros(n), np.zeros(n)
            (dx if i < n else dv)[i % n] = sign * h
            x1, v1 = integrate_period(system, x0 + dx, v0 + dv, p, steps)
            cols.append(np.concatenate([x1, v1]))
        M[:, i] = (cols[0] - cols[1]) / (2.0 * h)
    return M


def excitations(system: GearSystem) -> list[tuple[str, float]]:
    """(name, rate as a multiple of the mesh frequency) of every periodic excitation present
    (module docstring), the mesh first."""
    P, C, PL, KT, ET = system.arrays
    U = system.U0
    v0 = system.v0
    w_c = v0[2]
    w_mesh = 2.0 * math.pi / system.mesh_period_ref
    out = [("mesh stiffness and transmission error (f_m)", 1.0)]
    if w_c != 0.0:
        turning = []
        if np.any(U[L.U_GRAVITY:L.U_GRAVITY + 2] != 0.0):
            turning.append("gravity")
        if np.any(U[L.U_OMEGA:L.U_OMEGA + 2] != 0.0) or np.any(U[L.U_ACCEL:L.U_ACCEL + 2] != 0.0):
            turning.append("housing motion")
        if np.any(C[:, L.C_KX] != C[:, L.C_KY]) or np.any(C[:, L.C_CX] != C[:, L.C_CY]):
            turning.append("anisotropic housing bearings")
        if turning:
            out.append((" and ".join(turning) + " (housing axes, at the carrier rate)", abs(w_c) / w_mesh))
    for j, name in ((L.SUN, "sun"), (L.RING, "ring")):
        if C[j, L.C_RUN] != 0.0 or C[j, L.C_UNB] != 0.0:
            out.append((f"{name} runout or unbalance (at the {name}'s rate relative to the carrier)",
                        abs(v0[3 * j + 2] - w_c) / w_mesh))
    w_p = abs(v0[L.planet_dof(0) + 2]) if system.n_planets else 0.0
    if np.any(PL[:, L.L_RUN] != 0.0) or np.any(PL[:, L.L_UNB] != 0.0):
        out.append(("planet runout or unbalance (at the planet spin rate)", w_p / w_mesh))
    if P[L.P_NROLL] > 0:
        out.append(("planet rolling elements (cage rate x rollers)", abs(P[L.P_CAGE]) * P[L.P_NROLL] * w_p / w_mesh))
    if system.ring is not None and v0[5] != w_c:
        # the planets move through the ring's mode shapes at the carrier's rate relative to the
        # ring (the modes live in the ring's material frame): 1 / z_ring of the mesh frequency
        out.append(("elastic ring's mode shapes passing the planets (carrier rate relative to the ring)",
                    abs(v0[5] - w_c) / w_mesh))
    h = system.model
    if h is not None and w_c != 0.0:
        # fixed in housing axes, seen from the carrier frame the model works in
        fixed = (["flexible housing's modes"] if h.n_housing_modes else []) + \
            (["misaligned bearing bores"] if h.bore_misaligned else [])
        if fixed:
            out.append((" and ".join(fixed) + " (housing axes, at the carrier rate)", abs(w_c) / w_mesh))
    if h is not None and h.axial_runout_bodies:
        # a toothing's axial runout turns with its body: at the body's rate relative to the carrier
        names = ["carrier", "ring", "sun"] + [f"planet {k + 1}" for k in range(system.n_planets)]
        for b, name in enumerate(names):
            if not h.axial_runout_bodies >> b & 1 or b == 0:
                continue
            rate = abs(v0[3 * b + 2] - w_c) if b < 3 else abs(v0[L.planet_dof(b - 3) + 2])
            out.append((f"{name}'s axial runout (at its rate relative to the carrier)", rate / w_mesh))
    return out


def common_period(system: GearSystem) -> tuple[int, list[tuple[str, float]]]:
    """(M, excitations): the common period is M mesh periods (module docstring)."""
    rates = excitations(system)
    M = 1
    for name, r in rates[1:]:
        if r == 0.0:
            continue
        frac = Fraction(r).limit_denominator(MAX_PERIODS)
        if abs(float(frac) - r) > 1e-9 * max(r, 1.0):
            raise ParameterError(f"steady state: the excitation by the {name} has {r:.9g} x the mesh frequency, "
                                 f"not commensurate with it within {MAX_PERIODS} mesh periods: there is no common "
                                 f"period (the response is quasi-periodic; use the time domain, `fmu-gearbox "
                                 f"simulate`)")
        M = M * frac.denominator // math.gcd(M, frac.denominator)
        if M > MAX_PERIODS:
            raise ParameterError(f"steady state: with the {name} the common period is more than {MAX_PERIODS} "
                                 f"mesh periods: refused (use the time domain, `fmu-gearbox simulate`)")
    return M, [(name, float(r)) for name, r in rates]
