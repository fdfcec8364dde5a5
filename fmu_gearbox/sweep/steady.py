"""Sweeps of periodic steady states: each point one harmonic-balance solve of a gear set
(``physics.steady.steady_state``) instead of a co-simulation run (docs/sweeps.md, "Steady-state
sweeps").

A spec with ``[run] kind = "steady"`` names a gear set and the operating point in ``[steady]``;
its swept and fixed names are gear-set keys (``mesh.ring_planet.backlash_um``) and the two
operating-point names ``steady.speed_rpm`` and ``steady.output_torque_Nm``.  Each point's summary
is ``{"steady": {...}, "run": {"wall_time_s"}}`` (:func:`steady_summary`), whose metric paths
(``steady.alternating_rms_N.ring_planet[1]``, ``steady.stable``, ``steady.max_multiplier``) are
checked before any solve against :func:`summary_shape` -- the same function on zeros of the gear
set's sizes, so the keys and list lengths are a real solve's.

Here: the ``[steady]`` table's record and parser, the job a point becomes, the check before any
solve, and the solve itself (run in the worker's run process, sweep/child.py).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

from ..errors import ParameterError

KIND = "steady"
STEADY_KEYS = ("gearset", "input_member", "fixed_member", "speed_rpm", "output_torque_Nm", "gravity",
               "harmonics", "sidebands", "samples", "floquet", "three_d", "housing")
OPTION_KEYS = ("harmonics", "sidebands", "samples", "floquet")
# swept or fixed names that set the operating point rather than a gear-set key
OPERATING_POINT = {"steady.speed_rpm": "speed_rpm", "steady.output_torque_Nm": "output_torque_Nm"}
MESHES = ("sun_planet", "ring_planet")
# the per-(mesh, planet) statistics of a SteadyState, each a table {sun_planet: [N], ring_planet: [N]}
STATS = ("alternating_rms_N", "peak_N", "rms_N", "mean_N", "min_N", "loss_fraction", "back_fraction", "static_N")
# the top-level keys of a spec that belong to a co-simulation run and mean nothing here
SYSTEM_ONLY = ("system", "scenario", "stop_time_s", "step_s", "algorithm", "signals")


@dataclass(frozen=True)
class SteadySetup:
    """The ``[steady]`` table: the gear set (as written, and what load_gearset is given: a
    resolved path or a preset name), the operating point every point starts from, the members,
    gravity and the accuracy options (SteadyOptions' fields)."""

    gearset: str
    source: str
    input_member: str = "sun"
    fixed_member: str | None = None
    speed_rpm: float | None = None
    output_torque_Nm: float | None = None
    gravity: str = "none"
    options: dict = field(default_factory=dict)
    # the 3-D model, and a flexible housing's super-element file (resolved against the spec's
    # folder): `fmu-gearbox steady --3d --housing FILE.npz`
    three_d: bool = False
    housing: str | None = None

    def experiment(self) -> dict:
        """What defines every run besides the values set (enters the run ids)."""
        return {"kind": KIND, "gearset": self.gearset, "input_member": self.input_member,
                "fixed_member": self.fixed_member, "speed_rpm": self.speed_rpm,
                "output_torque_Nm": self.output_torque_Nm, "gravity": self.gravity, "options": self.options,
                **({"three_d": True} if self.three_d else {}), **({"housing": self.housing} if self.housing else {})}


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def parse_steady(table, source: str, base_dir: Path, problems: list) -> SteadySetup | None:
    """The ``[steady]`` table of a steady sweep; problems name the file, the table and the key."""
    where = f"{source}: [steady]"
    if not isinstance(table, dict):
        problems.append(f"{where} must be a table")
        return None
    for k in table:
        if k not in STEADY_KEYS:
            from ..errors import did_you_mean
            problems.append(f"{where}: unknown key {k!r}{did_you_mean(k, STEADY_KEYS)}; allowed: {', '.join(STEADY_KEYS)}")
    gearset = table.get("gearset")
    if not isinstance(gearset, str) or not gearset:
        problems.append(f"{where}: 'gearset' is required (a preset name or a gear-set TOML file relative to the spec)")
        return None
    local = base_dir / gearset
    src = str(local.resolve()) if local.is_file() else gearset
    out = {"gearset": gearset, "source": src}
    for key in ("input_member", "fixed_member", "gravity"):
        if key in table:
            if not isinstance(table[key], str):
                problems.append(f"{where}: {key} must be a string, got {table[key]!r}")
            else:
                out[key] = table[key]
    for key in ("speed_rpm", "output_torque_Nm"):
        if key in table:
            if not _finite(table[key]) or (key == "speed_rpm" and table[key] == 0):
                problems.append(f"{where}: {key} must be a finite number" + (" other than 0" if key == "speed_rpm" else "")
                                + f", got {table[key]!r}")
            else:
                out[key] = float(table[key])
    if "three_d" in table:
        if not isinstance(table["three_d"], bool):
            problems.append(f"{where}: three_d must be true or false, got {table['three_d']!r}")
        else:
            out["three_d"] = table["three_d"]
    if "housing" in table:
        h = table["housing"]
        if not isinstance(h, str) or not h:
            problems.append(f"{where}: housing must be a super-element file (.npz) relative to the spec, got {h!r}")
        elif not (base_dir / h).is_file():
            problems.append(f"{where}: housing: no such file {str(base_dir / h)!r}")
        else:
            out["housing"] = str((base_dir / h).resolve())
    options = {k: table[k] for k in OPTION_KEYS if k in table}
    if options:
        from ..physics.steady import SteadyOptions
        try:
            SteadyOptions(**options).check()
        except ParameterError as exc:
            problems.extend(f"{where}: {p}" for p in exc.problems)
    out["options"] = options
    return SteadySetup(**out)


def system_only_problems(doc: dict, source: str) -> list[str]:
    """The keys of a co-simulation sweep that a steady sweep does not take."""
    return [f"{source}: {k!r} belongs to a co-simulation sweep; a [run] kind = 'steady' sweep solves the gear set "
            f"of [steady] (remove {k!r})" for k in SYSTEM_ONLY if k in doc]


def missing_operating_point(setup: SteadySetup, swept: list[str], fixed: dict, source: str) -> list[str]:
    """Speed and torque: each given in [steady], [fixed] or swept."""
    out = []
    for name, key in OPERATING_POINT.items():
        if getattr(setup, key) is None and name not in swept and name not in fixed:
            out.append(f"{source}: [steady] {key} is required (or sweep {name!r} in [grid] / [random], or set it "
                       f"in [fixed])")
    return out


# -- a point as a job, and its solve ------------------------------------------------------------------
def make_steady_job(setup: SteadySetup, sets: dict, timeout_s: float | None) -> dict:
    """The job of one point: the operating point (its own values, else [steady]'s) and the
    gear-set overrides (every other value set)."""
    overrides = {k: v for k, v in sets.items() if k not in OPERATING_POINT}
    point = {key: sets.get(name, getattr(setup, key)) for name, key in OPERATING_POINT.items()}
    return {"kind": KIND, "gearset": setup.source, "input_member": setup.input_member,
            "fixed_member": setup.fixed_member, "gravity": setup.gravity, "options": dict(setup.options),
            "three_d": setup.three_d, "housing": setup.housing,
            "overrides": overrides, "sets": sets, "timeout_s": timeout_s, **point}


def solve(job: dict):
    """The SteadyState of a job (physics.steady.steady_state)."""
    from ..physics.steady import SteadyOptions, steady_state

    return steady_state(job["gearset"], job["speed_rpm"], job["output_torque_Nm"], input_member=job["input_member"],
                        fixed_member=job["fixed_member"], gravity=job["gravity"], overrides=job["overrides"] or None,
                        options=SteadyOptions(**job["options"]), three_d=bool(job.get("three_d")),
                        housing=_housing(job.get("housing")))


def _housing(path):
    """The super-element of a job's housing file (ParameterError naming it), None without one."""
    if not path:
        return None
    from ..physics.superelement import load_superelement
    return load_superelement(path)


def steady_summary(s, wall_time_s: float) -> dict:
    """A SteadyState (or anything with its fields) as the summary a sweep's metrics look into."""
    out = {"speed_rpm": float(s.speed_rpm), "mesh_frequency_Hz": float(s.mesh_frequency_Hz),
           "period_s": float(s.period_s), "converged": bool(s.converged), "iterations": int(s.iterations),
           "stable": bool(s.stability.stable), "max_multiplier": float(s.stability.max_modulus),
           "grazing": bool(getattr(s.stability, "grazing", False)),
           "kink": bool(getattr(s, "kink", False)), "residual": float(getattr(s, "residual", 0.0)),
           "instability": s.stability.kind or "", "dynamic_factor": float(s.dynamic_factor),
           "vibration_rms": [float(v) for v in s.vibration_rms]}
    for name in STATS:
        a = getattr(s, name)
        out[name] = {mesh: [float(v) for v in a[i]] for i, mesh in enumerate(MESHES)}
    return {"steady": out, "run": {"wall_time_s": float(wall_time_s)}}


def summary_shape(n_planets: int, n_q: int) -> dict:
    """The key structure of every point's summary (values meaningless): steady_summary on zeros."""
    import numpy as np

    zeros = np.zeros((2, n_planets))
    fake = SimpleNamespace(speed_rpm=0.0, mesh_frequency_Hz=0.0, period_s=0.0, converged=True, iterations=0,
                           stability=SimpleNamespace(stable=True, max_modulus=0.0, kind=""), dynamic_factor=0.0,
                           vibration_rms=np.zeros(n_q), **{name: zeros for name in STATS})
    return steady_summary(fake, 0.0)


def run_steady_job(job: dict) -> dict:
    """One point's solve and its summary (in the run process, child.run_job: a SimulationError
    -- Newton's method not converging -- is the same on a retry, and is not retried)."""
    t0 = time.perf_counter()
    s = solve(job)
    return steady_summary(s, time.perf_counter() - t0)


# -- before any solve ------------------------------------------------------------------------------
POINTS_CHECKED = 5000


def _member_problems(gs, job: dict, where: str) -> tuple[list[str], int | None]:
    """The members, gravity, model and housing of a job as the simulator takes them (its own
    messages), and the model's number of coordinates (None when it does not build)."""
    from ..physics.dynamics import SimulationOptions, Simulator

    speed, torque = job["speed_rpm"], job["output_torque_Nm"]
    try:
        sim = Simulator(gs, SimulationOptions(input_member=job["input_member"], fixed_member=job["fixed_member"],
                                              speed_rpm=float(speed) if _finite(speed) and speed else 1.0,
                                              output_torque_Nm=float(torque) if _finite(torque) else 0.0,
                                              gravity_m_s2=job["gravity"], three_d=bool(job.get("three_d")),
                                              housing=_housing(job.get("housing"))), record=False)
    except (ParameterError, TypeError, ValueError) as exc:
        return [f"{where}: [steady]: {p}" for p in getattr(exc, "problems", [str(exc)])], None
    return [], int(sim.n_q)


def check_steady(spec, points: list, where: str) -> None:
    """Every point's gear set built with its overrides (the keys named, did-you-mean), the first
    point's members and gravity as the simulator takes them, and every metric path against the
    summary's key structure.  Raises ParameterError naming the spec, every problem at once."""
    from ..physics.dynamics.layout import N_CENTRAL_DOF
    from ..physics.params import load_gearset
    from .metrics import MetricError, lookup

    setup = spec.steady
    problems, seen, gs0, n_q = [], {}, None, None
    for point in points[:POINTS_CHECKED]:
        job = make_steady_job(setup, point.sets, spec.timeout_s)
        for key in OPERATING_POINT.values():
            v = job[key]
            if not _finite(v) or (key == "speed_rpm" and v == 0):
                seen.setdefault(f"{key} must be a finite number" + (" other than 0" if key == "speed_rpm" else "")
                                + f", got {v!r}", []).append(point)
        try:
            gs = load_gearset(job["gearset"], job["overrides"] or None, argument="[steady] gearset")
        except ParameterError as exc:
            for p in exc.problems:
                seen.setdefault(p, []).append(point)
            continue
        if gs0 is None:
            gs0 = gs
            found, n_q = _member_problems(gs, job, where)
            problems += found
    if gs0 is None:
        # no point's gear set builds: the members and metrics are still checked on the gear set as
        # [steady] names it, so that every problem is reported at once
        try:
            gs0 = load_gearset(setup.source, None, argument="[steady] gearset")
        except ParameterError:
            pass                           # the points' messages above name it
        else:
            found, n_q = _member_problems(gs0, make_steady_job(setup, points[0].sets if points else {}, None), where)
            problems += found
    for message, pts in seen.items():
        shown = ", ".join(str(p.index) for p in pts[:8]) + (f" and {len(pts) - 8} more" if len(pts) > 8 else "")
        problems.append(f"{where}: point(s) {shown} of {len(points)} (the first: {pts[0].values}): {message}")
    if gs0 is not None:
        # the model's own coordinates (3-D, elastic ring, housing modes); the planar count when
        # the model did not build (its problems are listed)
        shape = summary_shape(gs0.planets, n_q if n_q is not None else N_CENTRAL_DOF + 3 * gs0.planets)
        for path in spec.metrics:
            try:
                lookup(shape, path)
            except MetricError as exc:
                problems.append(f"{where}: metrics: {exc}")
    if problems:
        raise ParameterError(problems)
