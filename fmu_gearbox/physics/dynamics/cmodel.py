"""ctypes binding of the C gear model (csrc/model/gm_model.h): the one implementation the
Python :class:`~.simulator.Simulator` and the PlanetaryGearbox FMU run.

:class:`CModel` owns one ``gm_model``: built from the resolved gear set (cdata.gearset_text) and
the run options, it advances, records rows, and gets/sets its complete state.  Plain arrays in
and out; the checked public path is the Simulator.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np

from ...errors import ParameterError, SimulationError
from .. import clib
from . import layout as L
from .options import SimulationOptions

_D = ctypes.c_double
_P = ctypes.POINTER(ctypes.c_double)
MAX_RING_SUPPORTS = 360   # gm_model.h GMR_MAX_SUPPORTS: the most bolts a ring has
_MEMBER = {"carrier": 0, "ring": 1, "sun": 2}
_KIND = {"held": 0, "speed": 1, "torque": 2, "free": 3}
_INTEGRATOR = {"verlet": 0, "rk4": 1}


class Options(ctypes.Structure):
    """gm_options (gm_model.h), field for field."""

    _fields_ = [("input_member", ctypes.c_int), ("speed_rpm", _D), ("output_torque_Nm", _D),
                ("fixed_member", ctypes.c_int), ("steps_per_mesh", ctypes.c_int), ("integrator", ctypes.c_int),
                ("gravity_m_s2", _D * 3), ("frame_speed_rpm", _D), ("reference_angle_rad", _D * 3),
                ("boundary_kind", ctypes.c_int * 3), ("boundary_stiffness_Nm_per_rad", _D * 3),
                ("boundary_damping_ratio", _D * 3), ("boundary_damping_Nms_per_rad", _D * 3),
                ("max_omega_h", _D)]


class _Lib:
    """The library's functions, declared once."""

    def __init__(self):
        f = clib.function
        vp, i, sz, cp = ctypes.c_void_p, ctypes.c_int, ctypes.c_size_t, ctypes.c_char_p
        self.sizeof_gearset = f("gm_sizeof_gearset", sz)
        self.sizeof_options = f("gm_sizeof_options", sz)
        self.parse = f("gm_gearset_parse", i, cp, vp, cp, sz)
        self.options_default = f("gm_options_default", None, ctypes.POINTER(Options))
        self.new = f("gm_model_new_from", vp, vp, ctypes.POINTER(Options), _P, cp, sz)
        self.free = f("gm_model_free", None, vp)
        for name in ("planets", "nq", "state_size", "aux_size", "row_width", "loaded_flank_b", "integrator",
                     "table_samples"):
            setattr(self, name, f(f"gm_{name}", i, vp))
        for name in ("mesh_period_s", "max_step_s", "highest_natural_frequency_rad_s", "time"):
            setattr(self, name, f(f"gm_{name}", _D, vp))
        self.aux_stats_offset = f("gm_aux_stats_offset", i, vp, i)
        # the 3-D model's out-of-plane coordinates (0: planar; absent before the 3-D kernel)
        self.out_of_plane = f("gm_out_of_plane", i, vp) if hasattr(clib.library(), "gm_out_of_plane") else None
        # the elastic ring's modal coordinates (0: the rigid ring; absent before the elastic-ring kernel)
        self.ring_modes = f("gm_ring_modes", i, vp) if hasattr(clib.library(), "gm_ring_modes") else None
        self.default_inputs = f("gm_default_inputs", None, vp, _P)
        self.kinematics = f("gm_kinematics", None, vp, _P, _P)
        self.arrays = f("gm_arrays", None, vp, _P, _P, _P, _P, _P, ctypes.POINTER(ctypes.c_int))
        self.info = f("gm_info", ctypes.c_char_p, vp)
        # arrays pass as their data addresses (ints): a ctypes pointer object costs a microsecond a call
        self.advance = f("gm_advance", i, vp, _D, vp, vp, i, i, cp, sz)
        self.step = f("gm_step", i, vp, _D)
        self.input_buffer = f("gm_input_buffer", _P, vp)
        self.error = f("gm_error", ctypes.c_char_p, vp)
        self.steps_for = f("gm_steps_for", i, vp, _D)
        self.row_now = f("gm_row_now", None, vp, _P, _P)
        self.get_state = f("gm_get_state", None, vp, _P)
        self.set_state = f("gm_set_state", i, vp, _P, cp, sz)
        self.reset = f("gm_reset", None, vp)
        self.aux = f("gm_aux", _P, vp)
        # a library from before the switching instants (benchmarks/bench_stepped.py's "before"
        # side) has none: its stepped waves are sampled on the step grid only
        self.jumps = f("gm_jumps", i, vp, i, _P) if hasattr(clib.library(), "gm_jumps") else None
        # the forces at the switching instants each advance call meets (absent before sub-stepping)
        if hasattr(clib.library(), "gm_set_instant_log"):
            self.set_instant_log = f("gm_set_instant_log", None, vp, _P, i)
            self.instant_count = f("gm_instant_count", i, vp)
        else:
            self.set_instant_log = self.instant_count = None
        self.advance_maneuver = f("gm_advance_maneuver", i, vp, vp, _D, i, vp, ctypes.POINTER(i), cp, sz)
        self.summary_start = f("gm_summary_start", i, vp, _D)
        self.summary_width = f("gm_summary_width", i, vp)
        self.summary = f("gm_summary", _P, vp)
        # per-bolt seats: each bolt's housing end and whole force (spring and damper) at given coordinates
        # and rates (absent before them)
        self.ring_bolt_ends = f("gm_ring_bolt_ends", i, vp, _P, _P, _P, _P) if hasattr(clib.library(),
                                                                            "gm_ring_bolt_ends") else None
        # 3-D bolts under the ring's out-of-plane modes: each bolt's axial deflection and twist and its whole
        # axial force and tilting moment (spring and damper) at given coordinates and rates (absent before them)
        self.ring_bolt_out_of_plane = (f("gm_ring_bolt_out_of_plane", i, vp, _P, _P, _P, _P)
                                       if hasattr(clib.library(), "gm_ring_bolt_out_of_plane") else None)
        if ctypes.sizeof(Options) != self.sizeof_options():
            raise SimulationError("fmu_gearbox/_gearcore: gm_options layout differs from cmodel.Options "
                                  "(rebuild with `make native`)")


_LIB: _Lib | None = None


def lib() -> _Lib:
    global _LIB
    if _LIB is None:
        _LIB = _Lib()
    return _LIB


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_P)


def c_options(options: SimulationOptions) -> Options:
    """gm_options from checked SimulationOptions."""
    o = Options()
    lib().options_default(ctypes.byref(o))
    o.input_member = _MEMBER[options.input_member]
    o.speed_rpm = float(options.speed_rpm)
    o.output_torque_Nm = float(options.output_torque_Nm)
    o.fixed_member = -1 if options.fixed_member is None else _MEMBER[options.fixed_member]
    o.steps_per_mesh = int(options.steps_per_mesh)
    o.integrator = _INTEGRATOR[options.integrator]
    o.gravity_m_s2[:] = [float(g) for g in options.gravity_vector()]
    o.frame_speed_rpm = float(options.frame_speed_rpm)
    o.max_omega_h = float(options.max_omega_h)
    for member, angle in options.reference_angles_rad.items():
        o.reference_angle_rad[_MEMBER[member]] = float(angle)
    for member, b in options.boundaries.items():
        j = _MEMBER[member]
        o.boundary_kind[j] = _KIND[b.kind]
        if b.stiffness_Nm_per_rad is not None:
            o.boundary_stiffness_Nm_per_rad[j] = float(b.stiffness_Nm_per_rad)
        if b.damping_ratio is not None:
            o.boundary_damping_ratio[j] = float(b.damping_ratio)
    return o


def parse_info(text: str) -> dict:
    """gm_info's lines as the dict assemble.py's KernelData.info used to hold."""
    info: dict = {"phases": {"back_side": {}}}
    for line in text.splitlines():
        key, _, rest = line.partition(" ")
        words = rest.split()
        if key.startswith("mesh.") and key.endswith(".damping_Ns_per_m"):
            info[key] = float(words[0])
        elif key.startswith("boundary."):
            if len(words) == 1:
                info[key] = {"kind": words[0]}
            else:
                info[key] = {"kind": words[0], "stiffness_Nm_per_rad": float(words[1]),
                             "damping_Nms_per_rad": float(words[2]), "from": " ".join(words[3:])}
        elif key == "loaded_flank":
            info[key] = words[0]
        elif key in ("phases.sun_planet", "phases.ring_planet"):
            info["phases"][key.split(".")[1]] = [float(w) for w in words]
        elif key == "phases.sun_ring":
            info["phases"]["sun_ring"] = float(words[0])
        elif key.startswith("phases.back_side."):
            info["phases"]["back_side"][key.rsplit(".", 1)[1]] = float(words[0])
        elif key in ("band_limited_samples", "static_start.face_slices_newton_steps",
                     # the start on rolling-element planet bearings (gm_model.c nonlinear_start): the Newton
                     # steps that settled it, or, where the rollers hold no equilibrium and the start stays
                     # the linear bearing's, the steps taken before giving up
                     "static_start.rollers_newton_steps", "static_start.rollers_unsettled",
                     # ... and on the 3-D line springs' partial face contact (the same two kinds)
                     "static_start.line_face_newton_steps", "static_start.line_face_unsettled"):
            info[key] = int(words[0])
        elif key == "static_start.soft_direction":   # a soft direction the load drives far (gm_model.c)
            info[key] = rest
    return info


class CModel:
    """One C gear model (gm_model) built from gear-set text and options."""

    def __init__(self, gearset_text: str, options: SimulationOptions, start_inputs: np.ndarray | None = None):
        L_ = lib()
        self._lib = L_
        self._gs = ctypes.create_string_buffer(L_.sizeof_gearset())
        err = clib.error_buffer()
        if L_.parse(gearset_text.encode("utf-8"), self._gs, err, len(err)):
            raise ParameterError(clib.message(err).splitlines())
        opts = c_options(options)
        U = None if start_inputs is None else np.ascontiguousarray(start_inputs, dtype=float)
        handle = L_.new(self._gs, ctypes.byref(opts), None if U is None else _ptr(U), err, len(err))
        if not handle:
            raise ParameterError(clib.message(err).splitlines())
        self._m = ctypes.c_void_p(handle)
        self.n_planets = L_.planets(self._m)
        self.n_q = L_.nq(self._m)
        self.n_out_of_plane = L_.out_of_plane(self._m) if L_.out_of_plane is not None else 0
        self.n_ring_modes = L_.ring_modes(self._m) if L_.ring_modes is not None else 0
        # the ring's recorded values per planet: radial, tangential (and, with its out-of-plane modes,
        # axial and twist: gm_internal.h GMR_REC_OOP)
        self.ring_outputs_per_planet = (4 if options.ring_out_of_plane else 2) if self.n_ring_modes else 0
        # per-bolt seats (housing.ring_bolts): S bolts, each with its block in the run summary
        housing = getattr(options, "housing", None)
        self.n_ring_bolts = housing.n_ring_bolts if housing is not None and self.n_ring_modes else 0
        # 3-D bolts with the ring's out-of-plane modes (their text's k_ax, k_tilt): S, else 0 (the C API's
        # gm_ring_bolt_out_of_plane returns S at any coordinates; asked once here at zero)
        self.n_ring_bolts_out_of_plane = 0
        if L_.ring_bolt_out_of_plane is not None and self.n_out_of_plane and self.n_ring_modes:
            zero, w = np.zeros(self.n_q), np.empty(2 * MAX_RING_SUPPORTS)
            self.n_ring_bolts_out_of_plane = L_.ring_bolt_out_of_plane(self._m, _ptr(zero), None, _ptr(w), _ptr(w))
        self.row_width = L_.row_width(self._m)
        self.state_size = L_.state_size(self._m)
        self.aux_size = L_.aux_size(self._m)
        self.mesh_period_s = L_.mesh_period_s(self._m)
        self.max_step_s = L_.max_step_s(self._m)
        self.highest_natural_frequency_rad_s = L_.highest_natural_frequency_rad_s(self._m)
        self.loaded_flank = "B" if L_.loaded_flank_b(self._m) else "A"
        self.info = parse_info(L_.info(self._m).decode())
        self._err = clib.error_buffer()
        self._errlen = len(self._err)
        self._advance = L_.advance
        self._step = L_.step
        self._handle = handle    # the plain int: the cheapest argument for the hot path
        self._inputs = np.ctypeslib.as_array(L_.input_buffer(self._m), shape=(L.N_U,))
        self._aux_view = np.ctypeslib.as_array(L_.aux(self._m), shape=(self.aux_size,))

    def __del__(self):
        m = getattr(self, "_m", None)
        if m is not None and m.value:
            self._lib.free(m)
            self._m = None

    # -- derived values -------------------------------------------------------------------------
    def default_inputs(self) -> np.ndarray:
        U = np.zeros(L.N_U)
        self._lib.default_inputs(self._m, _ptr(U))
        return U

    def kinematics(self) -> tuple[np.ndarray, np.ndarray]:
        """(speeds carrier, ring, sun, planet [rad/s], ideal torques carrier, ring, sun [N m])."""
        w, t = np.zeros(4), np.zeros(3)
        self._lib.kinematics(self._m, _ptr(w), _ptr(t))
        return w, t

    def arrays(self):
        """(P, C, PL, KT, ET, MODE): copies of the arrays the kernel runs on."""
        n, m = self.n_planets, self._lib.table_samples(self._m)
        P, C, PL = np.zeros(L.N_P), np.zeros((3, L.N_C)), np.zeros((n, L.N_L))
        KT, ET, MODE = np.zeros((4, m)), np.zeros((2, m)), np.zeros(3, dtype=np.intc)
        self._lib.arrays(self._m, _ptr(P), _ptr(C), _ptr(PL), _ptr(KT), _ptr(ET),
                         MODE.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return P, C, PL, KT, ET, MODE.astype(np.int64)

    def jumps(self) -> list | None:
        """The switching instants of each stiffness table (assemble.KernelData.jumps), or None."""
        if self._lib.jumps is None:
            return None
        out = []
        for table in range(4):
            count = self._lib.jumps(self._m, table, None)
            buf = np.zeros(2 * max(count, 1))
            self._lib.jumps(self._m, table, _ptr(buf))
            out.append([(float(buf[2 * j]), float(buf[2 * j + 1])) for j in range(count)])
        return out if any(out) else None

    def aux_stats_offset(self, block: int) -> int:
        return self._lib.aux_stats_offset(self._m, block)

    # -- stepping -------------------------------------------------------------------------------
    def steps_for(self, dt: float) -> int:
        return self._lib.steps_for(self._m, dt)

    @property
    def logs_instants(self) -> bool:
        """Whether the library reports the forces at a stepped wave's switching instants."""
        return self._lib.set_instant_log is not None

    def advance(self, dt: float, U: np.ndarray, rows: np.ndarray | None = None, every: int = 1,
                instants: np.ndarray | None = None) -> int:
        """dt [s] with U held; rows (n_rows x row_width, C-contiguous) receive every `every`-th step.
        ``instants`` (cap x 4, C-contiguous): receives the forces at a stepped wave's switching
        instants (gm_set_instant_log), their count in ``self.instant_count``."""
        if instants is not None and self.logs_instants:
            self._lib.set_instant_log(self._m, _ptr(instants), instants.shape[0])
            try:
                return self.advance(dt, U, rows, every)
            finally:
                self.instant_count = self._lib.instant_count(self._m)
                self._lib.set_instant_log(self._m, None, 0)
        if rows is None:
            self._inputs[:] = U
            if self._step(self._handle, dt) == 0:
                return 0
            self._fail(self._lib.error(self._m).decode("utf-8", "replace"))
        else:
            got = self._advance(self._m, dt, U.ctypes.data, rows.ctypes.data, rows.shape[0], every, self._err,
                                self._errlen)
        if got < 0:
            self._fail(clib.message(self._err))
        return got

    def advance_maneuver(self, maneuver, dt: float, n_calls: int, U: np.ndarray) -> None:
        """``n_calls`` advance calls of ``dt`` [s], each with U's shaft inputs and the base motion
        of ``maneuver`` (a physics.cmaneuver.CManeuver) at its start (csrc/model/gm_drive.c)."""
        U = np.ascontiguousarray(U, dtype=float)
        # (the calls done before a failure are not needed: the model keeps its state of then)
        if self._lib.advance_maneuver(self._m, maneuver.address, dt, n_calls, U.ctypes.data, None,
                                      self._err, self._errlen) < 0:
            self._fail(clib.message(self._err))

    @staticmethod
    def _fail(text: str):
        if text.startswith("dt:") or text.startswith("inputs:"):
            raise ParameterError(text)
        raise SimulationError(text)

    def row_now(self, U: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        row = np.empty(self.row_width) if out is None else out
        self._lib.row_now(self._m, _ptr(U), _ptr(row))
        return row

    @property
    def time_s(self) -> float:
        return self._lib.time(self._m)

    @property
    def aux(self) -> np.ndarray:
        """A view of the model's mesh-cycle bookkeeping and interval statistics (gm_model.h)."""
        return self._aux_view

    # -- the run summary (gm_summary.c) -----------------------------------------------------------
    def start_summary(self, from_s: float) -> None:
        """Clear the run summary; the samples at t >= from_s [s] of the following calls enter it."""
        if self._lib.summary_start(self._m, from_s):
            raise SimulationError("the run summary: out of memory")
        width = self._lib.summary_width(self._m)
        expected = L.summary_width(self.n_planets)
        if self.n_out_of_plane:
            from .three_d import rec3_width
            expected += 3 * rec3_width(self.n_planets)   # the 3-D outputs' minima, maxima, sums
        if self.n_ring_modes:
            expected += 3 * self.ring_outputs_per_planet * self.n_planets   # the ring's deflections' minima, maxima, sums
        if self.n_ring_bolts:   # per-bolt seats: their largest ends and forces
            from .ring_bolt_seats import SUMMARY_KEYS
            expected += len(SUMMARY_KEYS) * self.n_ring_bolts
        if self.n_ring_bolts_out_of_plane:   # 3-D bolts out of the plane: their largest loads, the last block
            from .ring_bolt_oop import SUMMARY_KEYS as OOP_KEYS
            expected += len(OOP_KEYS) * self.n_ring_bolts_out_of_plane
        if width != expected:
            raise SimulationError(f"fmu_gearbox/_gearcore: the run summary has {width} values, layout.py says "
                                  f"{expected} (rebuild with `make native`)")
        self._summary_view = np.ctypeslib.as_array(self._lib.summary(self._m), shape=(width,))

    def ring_bolt_ends(self, q: np.ndarray, v: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per-bolt seats: each bolt's housing end (S, 2: radial, tangential [m]) and the whole force it carries
        (S, 2 [N]: its spring's on the deflection plus its damper's on the deflection's rate) at the coordinates
        q and rates v (n_q each; v None: the springs' share alone) and the model's reference angles, computed
        in C (gm_housing.h gmh_ring_bolt_ends: what the run summary folds and the gearbox FMU publishes)."""
        if not self.n_ring_bolts or self._lib.ring_bolt_ends is None:
            raise SimulationError("ring_bolt_ends: the model has no per-bolt seats")
        q = np.ascontiguousarray(q, dtype=float)
        if q.shape != (self.n_q,):
            raise ValueError(f"ring_bolt_ends: q needs {self.n_q} values, got shape {q.shape}")
        if v is not None:
            v = np.ascontiguousarray(v, dtype=float)
            if v.shape != (self.n_q,):
                raise ValueError(f"ring_bolt_ends: v needs {self.n_q} values, got shape {v.shape}")
        h, f = np.empty((self.n_ring_bolts, 2)), np.empty((self.n_ring_bolts, 2))
        self._lib.ring_bolt_ends(self._m, _ptr(q), None if v is None else _ptr(v), _ptr(h), _ptr(f))
        return h, f

    def ring_bolt_out_of_plane(self, q: np.ndarray, v: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """3-D bolts under the ring's out-of-plane modes: each bolt's deflection (S, 2: axial [m], twist [rad],
        the ones its axial and tilting springs see) and the whole load it carries (S, 2: axial force [N],
        tilting moment [N m]; spring plus damper, v None: the springs' share alone) at the coordinates q and
        rates v (n_q each), computed in C (gm_ring_oop.h gmo_bolt_ends: what the gearbox FMU publishes).
        The out-of-plane twin of ring_bolt_ends; without such bolts (none, or no out-of-plane modes: the
        text then has no k_ax, k_tilt of its own) a SimulationError."""
        if not self.n_ring_bolts_out_of_plane:
            raise SimulationError("ring_bolt_out_of_plane: the model has no 3-D bolts with the ring's out-of-plane "
                                  "modes")
        q = np.ascontiguousarray(q, dtype=float)
        if q.shape != (self.n_q,):
            raise ValueError(f"ring_bolt_out_of_plane: q needs {self.n_q} values, got shape {q.shape}")
        if v is not None:
            v = np.ascontiguousarray(v, dtype=float)
            if v.shape != (self.n_q,):
                raise ValueError(f"ring_bolt_out_of_plane: v needs {self.n_q} values, got shape {v.shape}")
        s = self.n_ring_bolts_out_of_plane
        w, f = np.empty((s, 2)), np.empty((s, 2))
        self._lib.ring_bolt_out_of_plane(self._m, _ptr(q), None if v is None else _ptr(v), _ptr(w), _ptr(f))
        return w, f

    def summary(self) -> np.ndarray | None:
        """A copy of the run summary (layout.SUMMARY_*), None before start_summary."""
        view = getattr(self, "_summary_view", None)
        return None if view is None else view.copy()

    # -- state ----------------------------------------------------------------------------------
    def get_state(self) -> np.ndarray:
        s = np.empty(self.state_size)
        self._lib.get_state(self._m, _ptr(s))
        return s

    def set_state(self, state: np.ndarray) -> None:
        s = np.ascontiguousarray(state, dtype=float)
        if s.shape != (self.state_size,):
            raise ParameterError(f"state: expected {self.state_size} values, got shape {s.shape}")
        if self._lib.set_state(self._m, _ptr(s), self._err, len(self._err)):
            raise ParameterError(clib.message(self._err))

    def reset(self) -> None:
        self._lib.reset(self._m)


def finite_or_none(x: float):
    return x if math.isfinite(x) else None
