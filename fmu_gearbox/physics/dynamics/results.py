"""What a run means: load sharing, mesh-force statistics, contact states, transmission error,
power balance, spectra.  Pure functions of the recorded rows (layout.record_width columns).

Load sharing coefficient (physics.md section 7, seed 004 Eq. 15-17 = seed 002 Eq. 1-2), per mesh
cycle k and planet i:
    LSC_i,k = N max_t F_i(t) / sum_j max_t F_j(t)        (t within cycle k)
    LSC_i   = max_k |LSC_i,k - 1| + 1
    LSC     = max over planets and over the sun-planet and ring-planet meshes.
Mesh cycles are counted on the sun mesh clock Z_s (theta_s - theta_c) / 2 pi; only complete
cycles after the discarded transient enter.

The recorded arrays by name, with units: ``COLUMNS`` (the one table of their names, shapes, units
and meanings; ``column_table`` is the form the ``simulate --out`` archive's meta document
carries), ``RunResult.arrays()`` and ``RunResult.to_arrow()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import layout as L


# the terms a power balance may be measured against, in the order a tie is settled
_BALANCE_BASES = ("external work", "stiffness-variation work", "dissipated work", "stored energy change")
# the input work is the balance's reference unless it is below this share of the largest other flow: a
# resolved run closes to 1e-5 of its flows or better (docs/dynamics.md), which then reads at most 1 %
# of the input work, under the 5 % warning (cli/simulate.py POWER_BALANCE_WARNING); a run with more
# input work than that keeps the familiar figure (a hammering run's 66 J in against 6 kJ dissipated
# is still judged on its 66 J: tests/cli/test_guard_rails.py)
VANISHING_INPUT_SHARE = 1e-3


def balance_error(w_in: float, w_ext: float, w_param: float, w_diss: float, d_e: float) -> dict:
    """The power balance's residual W_ext + W_param - W_diss - dE [J] relative to the input work W_in, or,
    when W_in is below VANISHING_INPUT_SHARE of the largest of |W_ext|, |W_param|, W_diss, |dE|, relative
    to that largest flow.  Relative to the input work alone it read -5.55 (or -1.7e9) on runs with almost
    no shaft work whose energy still moves (misaligned bores rattling an unloaded stage: 2e-13 J in
    against 4 J dissipated and stored), a ratio over a vanishing denominator, not a measure of the
    steps.  No shaft work at all (W_in = 0): no balance (nan), as before.  Returns the error, its basis
    (the term it is relative to), that term's size [J] and the residual [J]."""
    residual = w_ext + w_param - w_diss - d_e
    if not w_in > 0.0:
        return {"power_balance_error": math.nan, "power_balance_basis": None, "power_balance_reference_J": 0.0,
                "power_balance_residual_J": residual}
    others = (abs(w_ext), abs(w_param), w_diss, abs(d_e))
    at = max(range(len(others)), key=lambda i: (others[i], -i))
    if w_in >= VANISHING_INPUT_SHARE * others[at]:
        basis, reference = "input work", w_in
    else:
        basis, reference = _BALANCE_BASES[at], others[at]
    return {"power_balance_error": residual / reference, "power_balance_basis": basis,
            "power_balance_reference_J": reference, "power_balance_residual_J": residual}


def balance_note(power: dict) -> str | None:
    """Why the balance is not relative to the input work (None when it is): the summary says so."""
    basis = power.get("power_balance_basis")
    if basis is None:
        return "no shaft work into the stage over the window (no load torque?): no power balance"
    if basis == "input work":
        return None
    return (f"little shaft work into the stage ({power['input_work_J']:.3g} J) against the {basis} "
            f"({power['power_balance_reference_J']:.3g} J): the power balance "
            f"error is relative to the {basis}")


FORCE_KEYS = ("f_sun", "f_sun_back", "f_ring", "f_ring_back")


# -- the recorded arrays: names, shapes, units ------------------------------------------------------

@dataclass(frozen=True)
class Column:
    """One named array of a recorded run (``unpack_rows``), n rows long.

    ``per`` gives its shape and sub-columns: ``"row"`` (n,), one value per row; ``"planet"``
    (n, N), planet1 .. planetN; ``"member"`` (n, 3), carrier, ring, sun; ``"coordinate"``
    (n, 3(N + 3)), the generalised coordinates (layout.py: x, y, theta of carrier, ring, sun, then
    zeta, eta, phi of each planet).  ``unit`` is the unit of every value; a coordinate array's
    unit is its coordinates' (m or rad) over s^``order`` (q, v, a: order 0, 1, 2)."""

    meaning: str
    per: str
    unit: str = ""
    order: int = 0

    def parts(self, n_planets: int) -> list[str] | None:
        """The sub-columns' names (None: one value per row)."""
        if self.per == "row":
            return None
        if self.per == "member":
            return list(L.CENTRAL)
        if self.per == "planet":
            return [f"planet{i}" for i in range(1, n_planets + 1)]
        names = [f"{axis}_{member}" for member in L.CENTRAL for axis in ("x", "y", "theta")]
        return names + [f"{axis}_planet{i}" for i in range(1, n_planets + 1) for axis in ("zeta", "eta", "phi")]

    def units(self, n_planets: int) -> list[str]:
        """One unit per sub-column (one for a row value)."""
        if self.per != "coordinate":
            return [self.unit] * len(self.parts(n_planets) or [None])
        rate = ("", "/s", "/s^2")[self.order]
        return [("rad" if name.startswith(("theta", "phi")) else "m") + rate for name in self.parts(n_planets)]


_COORDINATES = ("central members x, y (carrier axes), theta (absolute, relative to the housing); planets "
                "zeta (radial), eta (tangential), phi (spin relative to the carrier)")
COLUMNS: dict[str, Column] = {
    "t": Column("time of the row (start of the recorded step)", "row", "s"),
    "q": Column("generalised coordinates: " + _COORDINATES, "coordinate", order=0),
    "v": Column("time derivatives of q", "coordinate", order=1),
    "a": Column("second time derivatives of q", "coordinate", order=2),
    "f_sun": Column("sun-planet drive-side (loaded flank) mesh force", "planet", "N"),
    "f_sun_back": Column("sun-planet back-side mesh force (the other flank: backlash contact)", "planet", "N"),
    "f_ring": Column("ring-planet drive-side (loaded flank) mesh force", "planet", "N"),
    "f_ring_back": Column("ring-planet back-side mesh force (the other flank: backlash contact)", "planet", "N"),
    "delta_sun": Column("sun-planet drive-side mesh deflection along the line of action, > 0 compressed", "planet", "m"),
    "delta_ring": Column("ring-planet drive-side mesh deflection along the line of action, > 0 compressed",
                         "planet", "m"),
    "delta_a_sun": Column("sun-planet geometric deflection of flank A (the flank a positive sun torque loads), "
                          "in contact above its offset", "planet", "m"),
    "delta_b_sun": Column("sun-planet geometric deflection of flank B, in contact below minus its offset",
                          "planet", "m"),
    "delta_a_ring": Column("ring-planet geometric deflection of flank A, in contact above its offset", "planet", "m"),
    "delta_b_ring": Column("ring-planet geometric deflection of flank B, in contact below minus its offset",
                           "planet", "m"),
    "bearing_radial": Column("planet bearing force the planet puts on its pin, radial (outward)", "planet", "N"),
    "bearing_tangential": Column("planet bearing force the planet puts on its pin, tangential (along positive "
                                 "rotation)", "planet", "N"),
    "shaft_torque": Column("external shaft torque on the member (coupling spring and damper, or the applied "
                           "torque)", "member", "N m"),
    "kinetic_energy": Column("kinetic energy relative to the housing", "row", "J"),
    "potential_energy": Column("elastic energy of meshes, bearings and shafts", "row", "J"),
    "external_power": Column("power into the stage from outside the recorded energies: the shaft boundaries' "
                             "and, under base motion, the moving housing's loads and gravity", "row", "W"),
    "dissipated_power": Column("power dissipated by the dampers", "row", "W"),
}


def column_table(n_planets: int, keys=None) -> dict:
    """``{name: {"columns": sub-column names or None, "unit": one unit or one per sub-column,
    "meaning": text}}`` for ``keys`` (default: every array of COLUMNS): the description the
    ``simulate --out`` archive's meta document carries.  ParameterError for a name not in COLUMNS."""
    out = {}
    for key in (COLUMNS if keys is None else keys):
        col = COLUMNS.get(key)
        if col is None:
            from ...errors import ParameterError, did_you_mean
            raise ParameterError(f"column {key!r}: not a recorded array{did_you_mean(key, COLUMNS)}; "
                                 f"the arrays: {', '.join(COLUMNS)}")
        units = col.units(n_planets)
        out[key] = {"columns": col.parts(n_planets), "unit": units if col.per == "coordinate" else col.unit,
                    "meaning": col.meaning}
    return out


_trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 renamed trapz


def unpack_rows(rows: np.ndarray, n_planets: int, loaded_flank: str = "A") -> dict:
    """Named views of recorded rows.  ``f_sun``/``f_ring`` are the loaded (drive) flank's forces,
    ``*_back`` the other flank's (the kernel records flank A then flank B, layout.py)."""
    nq = 3 * (n_planets + 3)
    n = n_planets
    o = L.row_offsets(n)
    out = {"t": rows[:, o["t"]], "q": rows[:, o["q"]:o["q"] + nq], "v": rows[:, o["v"]:o["v"] + nq],
           "a": rows[:, o["a"]:o["a"] + nq]}
    b = o["forces"]
    for i, key in enumerate(FORCE_KEYS + ("delta_a_sun", "delta_b_sun", "delta_a_ring", "delta_b_ring",
                                          "bearing_radial", "bearing_tangential")):
        out[key] = rows[:, b + i * n:b + (i + 1) * n]
    # drive = the loaded flank; its deflection as a compression (positive under load)
    if loaded_flank == "B":
        for key in ("f_sun", "f_ring"):
            out[key], out[key + "_back"] = out[key + "_back"], out[key]
        out["delta_sun"], out["delta_ring"] = -out["delta_b_sun"], -out["delta_b_ring"]
    else:
        out["delta_sun"], out["delta_ring"] = out["delta_a_sun"], out["delta_a_ring"]
    b = o["scalars"]
    out["shaft_torque"] = rows[:, b:b + 3]
    for i, key in enumerate(L.R_SCALARS[3:]):
        out[key] = rows[:, b + 3 + i]
    return out


def cycle_peaks(force: np.ndarray, cycle: np.ndarray, extra=None) -> np.ndarray:
    """cycle_peaks_sampled, with ``extra`` (cycle index, planet, force) values folded in: a
    stepped wave's forces at its switching instants (values of cycles without rows are dropped)."""
    peak = cycle_peaks_sampled(force, cycle)
    if extra is not None and len(extra[0]) and len(cycle):
        ids = np.unique(cycle)
        c, p, f = (np.asarray(x) for x in extra)
        pos = np.searchsorted(ids, c)
        keep = (pos < len(ids)) & (ids[np.minimum(pos, len(ids) - 1)] == c)
        np.maximum.at(peak, (pos[keep], p[keep].astype(np.intp)), f[keep])
    return peak


def cycle_peaks_sampled(force: np.ndarray, cycle: np.ndarray) -> np.ndarray:
    """The largest force of each mesh cycle and planet: (cycles x planets), one row per distinct
    cycle index in ascending order.  O(n) in the rows: a run's cycle indices are contiguous
    blocks (the mesh clock is monotonic), reduced at their boundaries; indices in any order (a
    stage that reverses) take a scatter-maximum over their range, still one pass, or -- for a
    range much wider than the rows, which only garbage angles give -- over their ranks."""
    force = np.asarray(force, dtype=float)
    cycle = np.asarray(cycle)
    n = force.shape[1]
    if len(cycle) == 0:
        return np.zeros((0, n))
    step = np.diff(cycle)
    if np.all(step >= 0):
        starts = np.flatnonzero(np.r_[True, step != 0])
        return np.maximum.reduceat(force, starts, axis=0)
    low, high = int(cycle.min()), int(cycle.max())
    if high - low <= 2 * len(cycle):
        offset = (cycle - low).astype(np.intp)
    else:
        _ids, offset = np.unique(cycle, return_inverse=True)
    peak = np.full((int(offset.max()) + 1, n), -np.inf)
    np.maximum.at(peak, offset, force)
    return peak[np.bincount(offset) > 0]


def load_sharing(force: np.ndarray, cycle: np.ndarray, extra=None) -> dict:
    """LSC of one mesh type from forces (rows x planets) and the mesh-cycle index of each row.
    A cycle in which no planet carries load (all peaks 0) has no share and is left out.
    ``extra``: further force values (cycle index, planet, force) that enter the cycles' peaks --
    a stepped wave's forces at its switching instants (RunResult.jump_forces)."""
    n = force.shape[1]
    peak = cycle_peaks(force, cycle, extra)
    total = peak.sum(axis=1)
    loaded = total > 0.0
    if not np.any(loaded):
        return {"per_planet": [float("nan")] * n, "per_cycle": np.zeros((0, n)), "cycles": 0}
    per_cycle = n * peak[loaded] / total[loaded, None]
    lsc = np.max(np.abs(per_cycle - 1.0), axis=0) + 1.0
    return {"per_planet": lsc.tolist(), "per_cycle": per_cycle, "cycles": len(per_cycle),
            "mean_share": per_cycle.mean(axis=0).tolist()}


def _stats(f: np.ndarray, extra=None) -> dict:
    """Mean, maximum, peak-to-peak per planet of forces (rows x planets); ``extra`` (planet, force)
    values join the extremes, not the mean (a time average of the rows)."""
    lo, hi = f.min(axis=0), f.max(axis=0)
    if extra is not None and len(extra[0]):
        np.minimum.at(lo, extra[0], extra[1])
        np.maximum.at(hi, extra[0], extra[1])
    return {"mean": f.mean(axis=0).tolist(), "max": hi.tolist(), "peak_to_peak": (hi - lo).tolist()}


class RunResult:
    """Analysis of a recorded run; ``discard_s`` (default: 20 mesh periods, at most half the run)
    of initial transient is left out of every statistic.

    The recorded arrays: ``arrays()`` (named numpy arrays, SI units, described by ``COLUMNS`` and
    ``columns()``) and ``to_arrow()`` (a pyarrow Table, one row per recorded step, the units in
    each field's metadata).  ``all`` and ``r`` are the same dictionaries, with and without the
    transient."""

    def __init__(self, sim, rows: np.ndarray, discard_s: float | None = None):
        self.sim = sim
        self.n_planets = sim.gearset.planets
        self.all = unpack_rows(rows, self.n_planets, sim.data.info["loaded_flank"])
        t = self.all["t"]
        if len(t) < 2:
            from ...errors import SimulationError
            raise SimulationError("no recorded steps: advance the simulator with record=True first")
        duration = t[-1] - t[0]
        if discard_s is None:
            discard_s = min(20 * sim.mesh_period_s, 0.5 * duration)
        else:
            from ...errors import number_argument
            discard_s = number_argument(discard_s, "discard_s")
        if not (math.isfinite(discard_s) and 0.0 <= discard_s < duration):
            from ...errors import ParameterError
            raise ParameterError(f"discard_s: must be >= 0 s and shorter than the recorded run "
                                 f"({duration:.6g} s), got {discard_s!r}")
        self.discard_s = float(discard_s)
        # the rows are in time order, so the kept ones are a suffix: views, not copies (a boolean
        # mask copied every column of a long run once more)
        start = int(np.searchsorted(t, t[0] + discard_s, side="left"))
        self.r = {k: (v[start:] if isinstance(v, np.ndarray) and v.shape[:1] == t.shape else v)
                  for k, v in self.all.items()}
        q = self.r["q"]
        z_s = sim.gearset.teeth["sun"]
        clock = z_s * (q[:, 8] - q[:, 2]) / (2 * math.pi)
        cyc = np.floor(clock * np.sign(clock[-1] - clock[0] or 1.0)).astype(np.int64)
        complete = (cyc > cyc.min()) & (cyc < cyc.max())
        self.cycle = np.where(complete, cyc, -(2 ** 62))
        self._complete = complete
        self._jumps = None   # jump_forces, computed once
        self._rows, self._start = rows, start   # the columns beyond the planar layout (a flexible housing's)

    @property
    def t(self):
        """Times [s] of the kept rows (after the discarded transient)."""
        return self.r["t"]

    def arrays(self, transient: bool = False) -> dict[str, np.ndarray]:
        """The recorded arrays by name (COLUMNS: shape, sub-columns, unit, meaning), one row per
        recorded step: the rows after the discarded transient, or every row with
        ``transient=True``.  Views of the recorded rows, not copies."""
        return dict(self.all if transient else self.r)

    def columns(self) -> dict:
        """Every array's sub-columns, units and meaning for this run's planets (column_table)."""
        return column_table(self.n_planets, self.all)

    def to_arrow(self, transient: bool = False):
        """The recorded arrays as a pyarrow Table, one row per recorded step (``transient``: with
        the discarded transient).  A one-value array is one float64 field named as the array
        (``t``, ``kinetic_energy``); a wider one is one field per sub-column, named
        ``array.sub-column`` (``f_sun.planet1``, ``q.theta_sun``, ``shaft_torque.carrier``).  Each
        field's metadata holds ``unit``, ``meaning``, ``array`` and ``index`` (the sub-column's
        position in the array); the schema's holds the gear set, its origin, the planets, the
        loaded flank and the seconds of transient left out (0 with ``transient``).
        ``table.to_pandas()`` makes a DataFrame where pandas is installed (it is not required)."""
        import pyarrow as pa

        arrays = self.arrays(transient)
        fields, data = [], []
        for key, values in arrays.items():
            col = COLUMNS[key]
            parts, units = col.parts(self.n_planets), col.units(self.n_planets)
            columns = [values] if parts is None else [values[:, i] for i in range(len(parts))]
            for i, column in enumerate(columns):
                meta = {"unit": units[i], "meaning": col.meaning, "array": key, "index": str(i)}
                fields.append(pa.field(key if parts is None else f"{key}.{parts[i]}", pa.float64(), nullable=False,
                                       metadata=meta))
                data.append(pa.array(np.ascontiguousarray(column, dtype=np.float64)))
        gs = self.sim.gearset
        meta = {"gearset": gs.name, "origin": gs.params.origin, "planets": str(self.n_planets),
                "loaded_flank": self.sim.data.info["loaded_flank"],
                "transient_discarded_s": repr(0.0 if transient else self.discard_s)}
        return pa.Table.from_arrays(data, schema=pa.schema(fields, metadata=meta))

    def jump_forces(self, complete_cycles: bool = True) -> dict:
        """The loaded flanks' forces at the switching instants of stepped stiffness waves that
        fall between the first and the last kept row, per mesh type: (cycle index, planet, force)
        arrays, the cycle counted like the rows'.  They are the kernel's own (Simulator.instants:
        Verlet's at the sub-steps' boundaries, RK4's interpolated), the values it folds into its
        cycle maxima and interval minima; a library without the log has them interpolated from
        the rows (reference.jump_extremes).  ``complete_cycles``: only the
        instants inside the complete cycles the load sharing uses.  Empty without stepped waves."""
        empty = {m: (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)) for m in ("sun_planet", "ring_planet")}
        if not getattr(self.sim.data, "jumps", None) or len(self.t) < 2:
            return empty
        if self._jumps is None:
            q, v, t = self.r["q"], self.r["v"], self.r["t"]
            z_s = self.sim.gearset.teeth["sun"]
            c_all = z_s * (q[:, 8] - q[:, 2]) / (2 * math.pi)
            sign = np.sign(c_all[-1] - c_all[0]) or 1.0
            log = self.sim.instants() if hasattr(self.sim, "instants") else None
            if log is not None:
                # the kernel's own values (Verlet: exact, at its sub-steps' boundaries), those
                # between the first and the last kept row
                keep = (log[:, 0] >= t[0]) & (log[:, 0] <= t[-1])
                clock, mesh, force = log[keep, 1], log[keep, 2].astype(np.int64), log[keep, 3]
            else:
                from .reference import jump_extremes
                _, mesh, force, clock = jump_extremes(self.sim.data, q[:-1], v[:-1], q[1:], v[1:], np.diff(t))
            self._jumps = (np.floor(clock * sign).astype(np.int64), mesh, force)
        cyc, mesh, force = self._jumps
        ok = np.isin(cyc, self.cycle[self._complete]) if complete_cycles else np.ones(len(cyc), dtype=bool)
        n = self.n_planets
        out = {}
        for i, m in enumerate(("sun_planet", "ring_planet")):
            sel = ok & (mesh // n == i)
            out[m] = (cyc[sel], mesh[sel] % n, force[sel])
        return out

    def lsc(self) -> dict:
        sel = self._complete
        out = {}
        jumps = self.jump_forces()
        for key, mesh in (("f_sun", "sun_planet"), ("f_ring", "ring_planet")):
            out[mesh] = load_sharing(self.r[key][sel], self.cycle[sel], jumps[mesh])
        overall = max(out["sun_planet"]["per_planet"] + out["ring_planet"]["per_planet"])
        return {"sun_planet": out["sun_planet"]["per_planet"], "ring_planet": out["ring_planet"]["per_planet"],
                "overall": overall, "cycles": out["sun_planet"]["cycles"],
                "mean_share": {"sun_planet": out["sun_planet"].get("mean_share"),
                               "ring_planet": out["ring_planet"].get("mean_share")}}

    def lsc_unavailable(self, lsc: dict) -> str | None:
        """Why the LSC is not a number (None when it is): too short a run, or no load on a mesh."""
        if all(math.isfinite(x) for x in lsc["sun_planet"] + lsc["ring_planet"]):
            return None
        period = self.sim.mesh_period_s
        analysed = float(self.t[-1] - self.t[0])
        if not np.any(self._complete):
            return (f"no complete mesh cycle in the {analysed:.3g} s analysed after the {self.discard_s:.3g} s "
                    f"transient discarded (mesh period {period:.3g} s): run at least {self.discard_s + 3 * period:.3g} s")
        return "no planet carries a mesh force in any complete mesh cycle (no load torque?)"

    def mesh_force(self) -> dict:
        """Mean, maximum and peak-to-peak per planet of each flank's force over the kept rows; the
        loaded flanks' maximum and minimum include the forces at a stepped wave's switching
        instants (jump_forces: a sample on the step grid misses the jump's top and bottom)."""
        jumps = self.jump_forces(complete_cycles=False)
        out = {}
        for key, mesh in (("f_sun", "sun_planet"), ("f_ring", "ring_planet")):
            _, p, f = jumps[mesh]
            out[mesh] = _stats(self.r[key], (p, f))
        out["sun_planet_back"] = _stats(self.r["f_sun_back"])
        out["ring_planet_back"] = _stats(self.r["f_ring_back"])
        return out

    def force_range(self, mesh: str = "sun_planet") -> tuple[np.ndarray, np.ndarray]:
        """(minimum, maximum) per planet of the loaded flank's force over the kept rows and the
        switching instants between them (mesh_force's extremes)."""
        key = "f_sun" if mesh == "sun_planet" else "f_ring"
        _, p, f = self.jump_forces(complete_cycles=False)[mesh]
        lo, hi = self.r[key].min(axis=0), self.r[key].max(axis=0)
        if len(p):
            np.minimum.at(lo, p, f)
            np.maximum.at(hi, p, f)
        return lo, hi

    def compressions(self) -> list[tuple]:
        """Per mesh type (sun, ring): the compression of flank A and of flank B [m] over the kept
        samples (positive = in contact; None where the flank is absent), with the flanks'
        stiffness table rows and phase columns.  Flank A is in contact when delta > b_A, flank B
        when delta_b < -b_B (layout.py)."""
        P, out = self.sim.data.P, []
        for da, db, ia, ib, rows, cols in (
                ("delta_a_sun", "delta_b_sun", L.P_BA_S, L.P_B_S, (L.K_SUN, L.K_SUN_BACK), (L.L_GS, L.L_GSB)),
                ("delta_a_ring", "delta_b_ring", L.P_BA_R, L.P_B_R, (L.K_RING, L.K_RING_BACK), (L.L_GR, L.L_GRB))):
            comp_a = None if P[ia] < 0 else self.r[da] - P[ia]
            comp_b = None if P[ib] < 0 else -(self.r[db] + P[ib])
            out.append(((comp_a, rows[0], cols[0]), (comp_b, rows[1], cols[1])))
        return out

    def contact(self) -> dict:
        """Fractions of (time step, mesh) samples: neither flank compressed (separation), only
        the other flank (back side), both flanks of one mesh at once (wedging).  Contact is read
        from the compressions, not from the forces (a damped contact may carry zero force)."""
        drive, back = [], []
        shape = self.r["delta_a_sun"].shape
        for (comp_a, _, _), (comp_b, _, _) in self.compressions():
            on_a = comp_a > 0.0 if comp_a is not None else np.zeros(shape, dtype=bool)
            on_b = comp_b > 0.0 if comp_b is not None else np.zeros(shape, dtype=bool)
            if self.sim.data.info["loaded_flank"] == "B":
                on_a, on_b = on_b, on_a
            drive.append(on_a)
            back.append(on_b)
        drive, back = np.concatenate(drive, axis=1), np.concatenate(back, axis=1)
        total = drive.size
        return {"separation_fraction": float(np.sum(~drive & ~back) / total),
                "back_side_fraction": float(np.sum(back & ~drive) / total),
                "wedging_fraction": float(np.sum(back & drive) / total),
                "samples": int(total)}

    def parametric_work(self) -> np.ndarray:
        """Cumulative work done on the meshes by the variation of their stiffness [J] per kept
        sample: sum over meshes and flanks of 1/2 (k(tau_{i+1}) - k(tau_i)) c^2, c the compression.
        The model takes the stiffness as a function of the mesh clock, i.e. of the shaft angles,
        but applies it as a prescribed variation (no reaction torque), so this energy enters
        from outside the equations; the balance counts it explicitly (exact across the jumps of a
        rectangular wave, which a sampled k' would miss).  3-D line springs (docs/three-d-dynamics.md
        "Partial face contact"): the flank's potential is k eps in full and in partial face contact, so the
        work is 1/2 (k1 - k0)(eps1 + eps0) with the distributed law's eps = E / k (gm_summary.c does the
        same; _line_energies)."""
        d = self.sim.data
        P, PL, KT = d.P, d.PL, d.KT
        q = self.r["q"]
        tau_s = P[L.P_ZS] * (q[:, 8] - q[:, 2]) / (2 * math.pi)
        tau_r = -P[L.P_ZR] * (q[:, 5] - q[:, 2]) / (2 * math.pi)
        from .reference import _cubic, _lookup
        line = self._line_energies()
        total = np.zeros(len(q))
        for mi, (tau, flanks) in enumerate(zip((tau_s, tau_r), self.compressions())):
            for fi, (comp, row, gcol) in enumerate(flanks):
                if comp is None:
                    continue
                k = _lookup(KT[row], tau[:, None] - PL[None, :, gcol], _cubic(P, row))
                if fi == 1 and line is not None:   # the back flank's stiffness scale (the kernel's and the summary's)
                    k = k * P[L.P_KB_S if mi == 0 else L.P_KB_R]
                c2 = 2.0 * line[(mi, fi)][0] if line is not None else np.maximum(comp, 0.0) ** 2
                dw = 0.5 * (k[1:] - k[:-1]) * 0.5 * (c2[1:] + c2[:-1])
                total[1:] += np.cumsum(dw.sum(axis=1))
        return total

    def _line_energies(self) -> dict | None:
        """3-D line springs without the elastic ring's out-of-plane modes: per (mesh, flank) index the
        kept rows' E / k and F_k / k (reference_3d.line_flank_energies); None otherwise (planar, face
        slices; with the ring's out-of-plane modes, whose tilt of the ring flanks the twin does not
        have, the flank law's c^2 / 2 and c stay: only the run summary, gm_summary.c, has the
        distributed law's there)."""
        sim = self.sim
        if sim.three_d_columns is None or self._face_sliced() or getattr(sim.options, "ring_out_of_plane", False):
            return None
        if getattr(self, "_line_cache", None) is None:
            from . import reference_3d as R3
            from .cdata import gearset_text
            d3 = R3.three_d_data(gearset_text(sim.gearset, three_d=True))
            c3 = sim.three_d_columns
            oop = self._rows[self._start:, c3["q"]:c3["q"] + 3 * (self.n_planets + 3)]
            q = np.concatenate([self.r["q"], oop], axis=1)
            comps = {(mi, fi): comp for mi, flanks in enumerate(self.compressions())
                     for fi, (comp, _, _) in enumerate(flanks)}
            self._line_cache = R3.line_flank_energies(d3, q, comps)
        return self._line_cache

    def profile_error_step_correction(self) -> float:
        """[J] to add to the trapezoid of the external power: with a profile error (static TE) the external
        power holds the error's power -/+ F_k e' of each flank (flank A -, B +; F_k its spring force,
        gm_kernel.c), whose trapezoid on the rows is replaced by the step's exact form
        -/+ 1/2 (F_k0 + F_k1) (e1 - e0): e(tau) is piecewise linear in the clock, its sampled slope aliases
        into the trapezoid where the difference of e does not (gm_summary.c does the same).  The line law
        (F_k = k c; 3-D line springs F_k = k fkk, the distributed law's: _line_energies); face slices keep
        the trapezoid (their spring force is not k c).  0 without an error."""
        d = self.sim.data
        P, PL, KT, ET = d.P, d.PL, d.KT, d.ET
        if not P[L.P_HAS_TE] > 0.0 or self._face_sliced():
            return 0.0
        from .reference import _cubic, _lookup, _lookup_slope
        q, v, t = self.r["q"], self.r["v"], self.r["t"]
        clocks = (P[L.P_ZS] * (q[:, 8] - q[:, 2]) / (2 * math.pi), -P[L.P_ZR] * (q[:, 5] - q[:, 2]) / (2 * math.pi))
        rates = (P[L.P_ZS] * (v[:, 8] - v[:, 2]) / (2 * math.pi), -P[L.P_ZR] * (v[:, 5] - v[:, 2]) / (2 * math.pi))
        total = 0.0
        line = self._line_energies()
        for mi, (tau, tauv, flanks, e_row, e_col) in enumerate(zip(clocks, rates, self.compressions(),
                                                                   (L.E_SUN, L.E_RING), (L.L_GS, L.L_GR))):
            arg = tau[:, None] - PL[None, :, e_col]   # both flanks: the drive flank's clock (gm_kernel.c)
            e = _lookup(ET[e_row], arg, _cubic(P, e_row, te=True))
            e_rate = _lookup_slope(ET[e_row], arg, _cubic(P, e_row, te=True)) * tauv[:, None]
            for fi, ((comp, k_row, k_col), sign, scale) in enumerate(zip(flanks, (-1.0, 1.0), (1.0, P[L.P_KB_S] if e_row == L.E_SUN
                                                                                              else P[L.P_KB_R]))):
                if comp is None:
                    continue
                spring = line[(mi, fi)][1] if line is not None else np.maximum(comp, 0.0)
                force = scale * _lookup(KT[k_row], tau[:, None] - PL[None, :, k_col], _cubic(P, k_row)) * spring
                step = 0.5 * (force[1:] + force[:-1]) * np.diff(e, axis=0)
                trapezoid = 0.5 * (force[1:] * e_rate[1:] + force[:-1] * e_rate[:-1]) * np.diff(t)[:, None]
                total += sign * float(np.sum(step - trapezoid))
        return total

    def _face_sliced(self) -> bool:
        if self.sim.three_d_columns is None:
            return False
        from .. import model3d as m3
        return bool(m3.stage3d(self.sim.gearset).face_slices)

    def power_balance(self) -> dict:
        """Energy bookkeeping over the kept window: external work (the shafts', under base motion the
        moving housing's loads' and gravity's, and a profile error's: profile_error_step_correction) vs
        dissipation and the change of stored energy.  The parametric work of time-varying stiffness is
        counted apart (parametric_work); unbalance is not counted and shows up in the error."""
        t = self.r["t"]
        p_ext, p_d = self.r["external_power"], self.r["dissipated_power"]
        w_ext = _trapz(p_ext, t) + self.profile_error_step_correction()
        w_d = _trapz(p_d, t)
        e = self.r["kinetic_energy"] + self.r["potential_energy"]
        d_e = e[-1] - e[0]
        w_param = float(self.parametric_work()[-1])
        shaft = self.r["shaft_torque"]
        speed = self.r["v"][:, [2, 5, 8]]
        # shaft power per member: coupled members at the reference speed, torque members at theirs
        p_member = shaft * speed
        w_member = _trapz(p_member, t, axis=0)
        w_in = float(np.sum(w_member[w_member > 0]))
        return {"input_work_J": w_in, "external_work_J": float(w_ext), "dissipated_J": float(w_d),
                "parametric_work_J": w_param, "stored_energy_change_J": float(d_e),
                **balance_error(w_in, float(w_ext), w_param, float(w_d), float(d_e)),
                "member_work_J": dict(zip(L.CENTRAL, w_member.tolist()))}

    def bearing_forces(self) -> dict:
        """Bearing forces [N] over the kept samples: each central member's housing bearing in
        housing axes (x, y; spring part, with its clearance), and each planet bearing on its pin
        in the planet's radial/tangential axes (from the kernel)."""
        d = self.sim.data
        q = self.r["q"]
        th_c = q[:, 2]
        cs, sn = np.cos(th_c), np.sin(th_c)
        out = {}
        # a flexible housing: a seated member's bearing acts against its seat (Simulator.housing_modes)
        seats = None
        if getattr(self.sim, "housing_columns", None):
            c = self.sim.housing_columns
            seats = self.sim.housing_modes.seat_motion(self._rows[self._start:, c["q"]:c["v"]])
        for j, member in enumerate(L.CENTRAL):
            dx, dy = q[:, 3 * j], q[:, 3 * j + 1]
            hx, hy = cs * dx - sn * dy, sn * dx + cs * dy
            if seats is not None:
                hx, hy = hx - seats[member][:, 0], hy - seats[member][:, 1]
            gap = d.C[j, L.C_GAP]
            if gap > 0.0:
                r = np.hypot(hx, hy)
                scale = np.where(r > gap, 1.0 - gap / np.where(r > 0, r, 1.0), 0.0)
                hx, hy = hx * scale, hy * scale
            out[member] = np.stack([-d.C[j, L.C_KX] * hx, -d.C[j, L.C_KY] * hy], axis=1)
        out["planet_radial"] = self.r["bearing_radial"]
        out["planet_tangential"] = self.r["bearing_tangential"]
        return out

    def transmission_error(self) -> dict:
        """Mesh TE = dynamic deflection along each line of action [m]; compound sun-to-carrier TE
        (seed 001) = r_bs (theta_s - i theta_c) about its mean, i the kinematic ratio with the
        ring held, in metres at the sun base circle."""
        q = self.r["q"]
        gs = self.sim.gearset
        z = gs.teeth
        ratio = 1.0 + z["ring"] / z["sun"]
        r_bs = gs.geometry.base_radius_m["sun"]
        te = r_bs * (q[:, 8] - ratio * q[:, 2])
        te = te - te.mean()
        return {"sun_planet": self.r["delta_sun"], "ring_planet": self.r["delta_ring"], "sun_to_carrier_m": te}

    def summary(self) -> dict:
        """The `fmu-gearbox simulate --json` document."""
        lsc = self.lsc()
        pb = self.power_balance()
        bf = self.bearing_forces()
        bearing = {m: float(np.max(np.hypot(bf[m][:, 0], bf[m][:, 1]))) for m in L.CENTRAL}
        bearing["planet"] = np.max(np.hypot(bf["planet_radial"], bf["planet_tangential"]), axis=0).tolist()
        te = self.transmission_error()
        lsc_doc = {"sun_planet": lsc["sun_planet"], "ring_planet": lsc["ring_planet"],
                   "overall": lsc["overall"], "mesh_cycles": lsc["cycles"]}
        why = self.lsc_unavailable(lsc)
        if why:
            # the overall LSC needs both meshes; one mesh's share of round-off forces means nothing
            n = self.n_planets
            lsc_doc.update({"sun_planet": [math.nan] * n, "ring_planet": [math.nan] * n, "overall": math.nan,
                            "unavailable": why})
        note = balance_note(pb)
        if note:
            pb["unavailable" if pb["power_balance_basis"] is None else "note"] = note
        forces = self.mesh_force()
        return {"lsc": lsc_doc,
                "mesh_force_N": {k: v for k, v in forces.items() if not k.endswith("back")},
                "back_side_force_N": {k[:-5]: v for k, v in forces.items() if k.endswith("back")},
                "contact": self.contact(), "power_balance_error": pb["power_balance_error"],
                "bearing_force_max_N": bearing,
                "transmission_error_m": {
                    "sun_planet_peak_to_peak": np.ptp(te["sun_planet"], axis=0).tolist(),
                    "ring_planet_peak_to_peak": np.ptp(te["ring_planet"], axis=0).tolist(),
                    "sun_to_carrier_peak_to_peak": float(np.ptp(te["sun_to_carrier_m"]))},
                "power": pb,
                "transient_discarded_s": self.discard_s,
                "duration_analysed_s": float(self.t[-1] - self.t[0])}
