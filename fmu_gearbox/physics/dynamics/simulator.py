"""The stepping simulator the FMU wraps: create, advance, get/set state, reset.  No FMI here.

    sim = Simulator("peng2022-loop", SimulationOptions(input_member="sun", speed_rpm=4000,
                                                       output_torque_Nm=2800))
    sim.advance(0.01)                   # 10 ms at the default inputs, recorded
    result = sim.result()               # arrays + LSC, mesh forces, TE, ... (results.py)

Time advances in fixed internal steps of at most ``T_mesh / steps_per_mesh``; a call to
``advance(dt)`` takes ``ceil(dt / h_max)`` equal steps so it ends exactly at ``t + dt``.  Inputs
are held constant over one call (zero-order hold, as an FMU's inputs are between communication
points).  The same inputs from the same state give bit-identical outputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

import numpy as np

from ...errors import ParameterError, SimulationError
from ..gearset import GearSet
from ..params import load_gearset
from . import kernel
from . import layout as L
from . import reference
from .assemble import KernelData, assemble
from .options import SimulationOptions


@dataclass(frozen=True)
class Inputs:
    """Inputs of one advance() call, SI units, vectors in housing axes.

    ``torque_Nm``: applied torque on members with a torque boundary; ``speed_rad_s``: reference
    speed of members with a speed boundary (held members have 0); base motion as in maneuver.py.
    Anything left out (None, or a member not named) keeps the simulator's default: the
    operating point's torques and speeds, the options' gravity, no housing motion.
    """

    torque_Nm: Mapping[str, float] = field(default_factory=dict)
    speed_rad_s: Mapping[str, float] = field(default_factory=dict)
    gravity_m_s2: Sequence[float] | None = None
    angular_velocity_rad_s: Sequence[float] | None = None
    angular_acceleration_rad_s2: Sequence[float] | None = None
    linear_acceleration_m_s2: Sequence[float] | None = None


def _vector(name, value, n=3):
    try:
        out = [float(x) for x in value]
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: must be {n} numbers, got {value!r}") from None
    if len(out) != n:
        raise ParameterError(f"{name}: must have {n} components, got {value!r}")
    if not all(math.isfinite(x) for x in out):
        raise ParameterError(f"{name}: must be finite, got {value!r}")
    return out


STABILITY_FACTOR = 1.0


class Simulator:
    """Time-domain simulation of one planetary stage (see module docstring)."""

    def __init__(self, gearset: GearSet | str | Mapping, options: SimulationOptions | None = None,
                 *, use_reference: bool = False, record: bool = True, record_every: int = 1,
                 inputs: Inputs | None = None):
        self.gearset = gearset if isinstance(gearset, GearSet) else load_gearset(gearset)
        self.options = options or SimulationOptions()
        self.data, self.kinematics = assemble(self.gearset, self.options)
        self.use_reference = use_reference
        self.record = record
        if not (isinstance(record_every, int) and record_every >= 1):
            raise ParameterError(f"record_every: must be an integer >= 1, got {record_every!r}")
        self.record_every = record_every
        self.mesh_period_s = 1.0 / self.kinematics.mesh_frequency_hz
        self.n_q = self.data.n_q
        self._no_rows = np.empty((1, L.record_width(self.gearset.planets, self.n_q)))
        self._offsets = L.row_offsets(self.gearset.planets)
        self._scratch = np.empty((2, 3))
        self._output_keys = [(f"{m}.angle_rad", f"{m}.speed_rad_s", f"{m}.shaft_torque_Nm") for m in L.CENTRAL]
        self.default_inputs = self._nominal_inputs()
        if inputs is not None:
            # the inputs the run starts from (and the static equilibrium sees): a maneuver at t=0
            self.default_inputs = self.input_vector(inputs)
        self._initial_state = self._static_equilibrium()
        # Step: the mesh-period rule, and never coarser than 1/omega_max of the stiffest mode
        # (omega h <= 1: well inside the stability limits, 2 for Verlet and 2.8 for RK4, and a
        # phase error of a few percent on that fastest mode only).
        self.max_step_s = min(self.mesh_period_s / self.options.steps_per_mesh,
                              STABILITY_FACTOR / self.highest_natural_frequency_rad_s)
        self.data = self.data.band_limited(self.max_step_s / self.mesh_period_s)
        self.reset()

    # -- state ----------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to t = 0 and the initial (static-equilibrium) state; recorded rows are dropped."""
        self.time_s = 0.0
        self.state = self._initial_state.copy()
        self.aux = np.zeros(L.aux_width(self.gearset.planets))
        self.aux[0] = math.nan
        self._rows: list[np.ndarray] = []
        self._last_U = self.default_inputs
        self._last_row = None

    def get_state(self) -> np.ndarray:
        """The complete state: time, (q, v, reference angles), the mesh-cycle bookkeeping.
        Restoring it with set_state continues bit-exactly."""
        return np.concatenate([[self.time_s], self.state, self.aux])

    def set_state(self, full: np.ndarray) -> None:
        full = np.asarray(full, dtype=float)
        n_s = self.state.shape[0]
        if full.shape != (1 + n_s + self.aux.shape[0],):
            raise ParameterError(f"state: expected {1 + n_s + self.aux.shape[0]} values, got shape {full.shape}")
        if not np.all(np.isfinite(full[:1 + n_s])):
            raise ParameterError("state: contains NaN or infinite values")
        self.time_s = float(full[0])
        self.state = full[1:1 + n_s].copy()
        self.aux = full[1 + n_s:].copy()
        self._last_row = None

    # -- inputs ---------------------------------------------------------------------------------
    def _nominal_inputs(self) -> np.ndarray:
        U = np.zeros(L.N_U)
        k = self.kinematics
        for j, member in enumerate(L.CENTRAL):
            U[L.U_TORQUE + j] = k.torque_Nm[member]
            U[L.U_SPEED + j] = k.omega[member] if self.data.info[f"boundary.{member}"]["kind"] == "speed" else 0.0
        U[L.U_GRAVITY:L.U_GRAVITY + 3] = self.options.gravity_vector()
        return U

    def input_vector(self, inputs: Inputs | None) -> np.ndarray:
        """The kernel's input vector from an Inputs record (members not named keep their defaults)."""
        U = self.default_inputs.copy()
        if inputs is None:
            return U
        for name, table, base in (("torque_Nm", inputs.torque_Nm, L.U_TORQUE),
                                  ("speed_rad_s", inputs.speed_rad_s, L.U_SPEED)):
            for member, value in table.items():
                if member not in L.CENTRAL:
                    raise ParameterError(f"inputs.{name}: unknown member {member!r}; expected carrier, ring, sun")
                if not math.isfinite(value):
                    raise ParameterError(f"inputs.{name}.{member}: must be finite, got {value!r}")
                U[base + L.CENTRAL.index(member)] = value
        for name, base in (("gravity_m_s2", L.U_GRAVITY), ("angular_velocity_rad_s", L.U_OMEGA),
                           ("angular_acceleration_rad_s2", L.U_OMEGA_DOT),
                           ("linear_acceleration_m_s2", L.U_ACCEL)):
            value = getattr(inputs, name)
            if value is not None:
                U[base:base + 3] = _vector(f"inputs.{name}", value)
        return U

    # -- stepping -------------------------------------------------------------------------------
    def steps_for(self, dt: float) -> int:
        return max(1, math.ceil(dt / self.max_step_s - 1e-9))

    def advance(self, dt: float, inputs: Inputs | np.ndarray | None = None, *, outputs: bool = True) -> dict | None:
        """Advance by ``dt`` seconds with inputs held; returns the outputs at the new time
        (``outputs=False``: nothing, they are computed when asked for with ``outputs()``)."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ParameterError(f"dt: must be a finite number > 0 s, got {dt!r}")
        U = inputs if isinstance(inputs, np.ndarray) else self.input_vector(inputs)
        n = self.steps_for(dt)
        h = dt / n
        width = L.record_width(self.gearset.planets, self.n_q)
        n_rows = (n + self.record_every - 1) // self.record_every if self.record else 0
        if self.use_reference:
            aux = self._call_aux()
            state, rows = reference.integrate(self.state, self.time_s, h, n, U, self.data,
                                              self.record_every if self.record else n + 1,
                                              self.options.integrator, aux)
            bad = not np.all(np.isfinite(state))
            if not self.record:
                rows = np.zeros((0, width))
        else:
            state = self.state.copy()
            out = np.empty((n_rows, width)) if n_rows else self._no_rows
            step = kernel.integrate_verlet if self.options.integrator == "verlet" else kernel.integrate
            aux = self._call_aux()
            got = step(state, self.time_s, h, n, U, *self.data.arrays(), out,
                       self.record_every if self.record else n + 1, aux)
            bad = got < 0
            rows = out[:n_rows] if self.record else np.zeros((0, width))
        if bad:
            raise SimulationError(f"the state became non-finite during advance at t = {self.time_s:.6g} s "
                                  f"(step {h:.3g} s): the model is unstable at these settings - check stiffness, "
                                  f"masses and steps_per_mesh")
        if self.record and len(rows):
            self._rows.append(rows.copy())
        self.state = state
        self.aux = aux
        # t0 + n*h, not a running sum, so the end time is exact and reproducible
        self.time_s = self.time_s + n * h
        self._last_U = U
        self._last_row = None
        return self.outputs() if outputs else None

    def _call_aux(self) -> np.ndarray:
        aux = self.aux.copy()
        n2 = 2 * self.gearset.planets
        aux[1 + 2 * n2:1 + 3 * n2] = 0.0   # the per-call maxima start afresh
        return aux

    def mesh_maxima(self) -> dict:
        """Loaded-flank mesh force maxima [N] per planet: within the last advance() call and
        within the last complete mesh cycle (None before the first cycle is complete), with the
        load sharing coefficients of that cycle (physics.md section 7)."""
        n = self.gearset.planets
        a = self.aux
        last = a[1 + 2 * n:1 + 4 * n]
        out = {"step_sun_planet": a[1 + 4 * n:1 + 5 * n].copy(), "step_ring_planet": a[1 + 5 * n:1 + 6 * n].copy(),
               "cycle_complete": bool(a[1 + 6 * n] > 0.0)}
        if out["cycle_complete"]:
            s, r = last[:n], last[n:]
            out["cycle_sun_planet"], out["cycle_ring_planet"] = s.copy(), r.copy()
            out["lsc_sun_planet"] = n * s / s.sum() if s.sum() > 0 else np.full(n, math.nan)
            out["lsc_ring_planet"] = n * r / r.sum() if r.sum() > 0 else np.full(n, math.nan)
        return out

    def _row_now(self, U) -> np.ndarray:
        """The recorded quantities at the current state (outputs of an FMU step)."""
        q, v, tref = self._split(self.state)
        if self.use_reference:
            a, rec = reference.evaluate(q, v, tref, U, self.data)
            return reference.record_row(self.time_s, q, v, a, rec)
        nq = self.n_q
        row = np.empty(self._no_rows.shape[1])
        row[0] = self.time_s
        row[1:1 + 2 * nq] = self.state[:2 * nq]
        # the kernel writes a and the recorded values straight into the row
        kernel.evaluate(q, v, tref, U, *self.data.arrays(), row[1 + 2 * nq:1 + 3 * nq], row[1 + 3 * nq:],
                        True, self._scratch)
        return row

    def _split(self, state):
        nq = self.n_q
        return state[:nq], state[nq:2 * nq], state[2 * nq:]

    def last_row(self) -> np.ndarray:
        """The recorded quantities at the current time (one row, layout.record_width)."""
        if self._last_row is None:
            self._last_row = self._row_now(self._last_U)
        return self._last_row

    def outputs(self) -> dict:
        """Current values: shaft angles [rad], speeds [rad/s] and shaft torques [N m] per member,
        mesh forces per planet [N] of the loaded (drive) and the other (back) flank."""
        row = self.last_row()
        n, o = self.gearset.planets, self._offsets
        out = {"time_s": self.time_s}
        for j, (k_angle, k_speed, k_torque) in enumerate(self._output_keys):
            out[k_angle] = float(row[o["q"] + 3 * j + 2])
            out[k_speed] = float(row[o["v"] + 3 * j + 2])
            out[k_torque] = float(row[o["scalars"] + j])
        f = row[o["forces"]:o["deflections"]]   # views of the row: the row is rebuilt each step
        a, b = (0, 1) if self.data.info["loaded_flank"] == "A" else (1, 0)
        out["f_sun"], out["f_sun_back"] = f[a * n:(a + 1) * n], f[b * n:(b + 1) * n]
        out["f_ring"], out["f_ring_back"] = f[(2 + a) * n:(3 + a) * n], f[(2 + b) * n:(3 + b) * n]
        return out

    # -- records --------------------------------------------------------------------------------
    def rows(self) -> np.ndarray:
        width = L.record_width(self.gearset.planets, self.n_q)
        return np.concatenate(self._rows) if self._rows else np.zeros((0, width))

    def result(self, discard_s: float | None = None):
        """Analysis of everything recorded since the last reset (results.RunResult)."""
        from .results import RunResult
        return RunResult(self, self.rows(), discard_s)

    # -- initial state --------------------------------------------------------------------------
    def _static_equilibrium(self) -> np.ndarray:
        """Rigid-body speeds of the operating point plus the static deflections of the mean linear
        model (mean stiffness, drive flanks engaged, no clearances) at t = 0."""
        k = self.kinematics
        nq = self.n_q
        v = np.zeros(nq)
        v[2], v[5], v[8] = k.omega["carrier"], k.omega["ring"], k.omega["sun"]
        v[11::3] = k.omega["planet"] - k.omega["carrier"]
        tref = np.array([float(self.options.reference_angles_rad.get(m, 0.0)) for m in L.CENTRAL])
        data = self.data.mean_linear()
        U = self.default_inputs
        q = np.zeros(nq)

        def residual(x):
            return reference.evaluate(x, v, tref, U, data)[0]

        scale = np.ones(nq) * 1e-6
        # rotations: 1e-6 m at the member's radius
        for j, r in ((0, data.P[L.P_RC]), (1, data.P[L.P_RBR]), (2, data.P[L.P_RBS])):
            scale[3 * j + 2] = 1e-6 / r
        scale[11::3] = 1e-6 / data.P[L.P_RBP]
        # Chord iterations: the Jacobian (central differences, 2 nq residuals) is built once, at
        # q = 0, and reused.  The mean linear model is linear in q up to the small-angle terms,
        # so the first step lands within rounding and the second confirms it; rebuilding the
        # Jacobian every iteration (as first written) cost 3 x (1 + 2 nq) reference residuals,
        # 0.14 s per initialization and most of a short sweep run's time.
        jac = np.empty((nq, nq))
        for i in range(nq):
            dq = np.zeros(nq)
            dq[i] = scale[i]
            jac[:, i] = (residual(q + dq) - residual(q - dq)) / (2 * scale[i])
        for _ in range(8):
            step, *_ = np.linalg.lstsq(jac, -residual(q), rcond=1e-12)
            q = q + step
            if np.max(np.abs(step / scale)) < 1e-9:
                break
        if not np.all(np.isfinite(q)):
            raise SimulationError("static equilibrium: no finite solution (is any member held or driven?)")
        # The stiffness part of the linearisation gives the highest natural frequency.
        self.highest_natural_frequency_rad_s = float(np.sqrt(np.max(np.abs(np.linalg.eigvals(jac)))))
        return np.concatenate([q, v, tref])

    # -- conveniences ---------------------------------------------------------------------------
    def run(self, duration_s: float, inputs_at=None, chunk_s: float | None = None) -> None:
        """Advance ``duration_s`` in chunks (default one mesh period); ``inputs_at(t)`` gives the
        Inputs of each chunk (base motion of a maneuver, say); None keeps the defaults.
        To start from equilibrium under the maneuver, pass ``inputs=inputs_at(0.0)`` when
        creating the simulator."""
        chunk = chunk_s or self.mesh_period_s
        n = max(1, math.ceil(duration_s / chunk - 1e-9))
        t_end = self.time_s + duration_s
        for i in range(n):
            dt = min(chunk, t_end - self.time_s) if i == n - 1 else chunk
            if dt <= 0:
                break
            self.advance(dt, None if inputs_at is None else inputs_at(self.time_s), outputs=False)

    def with_options(self, **changes) -> "Simulator":
        return Simulator(self.gearset, replace(self.options, **changes), use_reference=self.use_reference,
                         record=self.record, record_every=self.record_every)


def maneuver_inputs(maneuver, torque_Nm: Mapping[str, float] | None = None,
                    speed_rad_s: Mapping[str, float] | None = None):
    """``inputs_at(t)`` for Simulator.run: the base motion of a maneuver (maneuver.py) at t,
    shaft inputs held at the given values (members not named keep the operating point's)."""
    from ..maneuver import base_motion

    def inputs_at(t: float) -> Inputs:
        bm = base_motion(maneuver, t)
        return Inputs(torque_Nm=dict(torque_Nm or {}), speed_rad_s=dict(speed_rad_s or {}),
                      gravity_m_s2=bm.gravity, angular_velocity_rad_s=bm.angular_velocity,
                      angular_acceleration_rad_s2=bm.angular_acceleration,
                      linear_acceleration_m_s2=bm.linear_acceleration)
    return inputs_at
