"""Time-domain simulation of one operating point with the compiled simulator: load sharing
coefficient (LSC, per planet and overall), mesh forces [N], contact states (fractions of
samples), power balance; optionally the whole time series to a file.

The input member turns at --speed-rpm [rpm] through a stiff shaft, the output member carries
--output-torque-Nm [N m] against its rotation, the fixed member is held.  Time advances in fixed
steps of T_mesh / --steps-per-mesh; --duration and --discard are in seconds [s] (the statistics
leave out the first --discard s, default 20 mesh periods, at most half the run).

--set KEY=VALUE changes one key of the gear-set file before it is loaded (repeatable); KEY is
the dotted path `table.key` or `table.subtable.key`, VALUE is TOML (number, list, quoted string)
or a bare word taken as a string, e.g.
    --set mesh.sun_planet.backlash_um=50  --set errors.planet_pin.tangential_um=[20,0,0,0]
    --set mesh.ring_planet.model=rectangular  --set carrier.bearing_clearance_um=30

--loop-rate-rad-s W [rad/s] with --loop-radius-m R [m]: the seed-004 loop maneuver, helicopter
mounting (gearbox axis vertical); gravity and base motion then come from the maneuver (--gravity
is ignored) and the inputs are updated once per mesh period; the run starts from the static
equilibrium under the loop's base motion at t = 0.  W = 0: no loop.

--out FILE.npz (interim time-series format, until MCAP logging lands): a NumPy .npz archive,
one row per recorded step (every step, the transient included), read with numpy.load(FILE):
  t [s] (n,)                        time of the row, increasing
  q, v, a (n, 3(N+3))               coordinates [m | rad], velocities [m/s | rad/s], accelerations;
                                    columns x, y, theta of carrier, ring, sun (housing-fixed
                                    angles), then zeta, eta, phi of each planet (phi relative to
                                    the carrier); translations in carrier axes (layout.py)
  f_sun, f_ring (n, N)              drive-side (loaded flank) mesh force sun-planet, ring-planet,
                                    per planet [N]
  f_sun_back, f_ring_back (n, N)    back-side mesh force (backlash contact) [N]
  delta_sun, delta_ring (n, N)      drive-side mesh deflection along the line of action [m]
                                    (> 0 compressed)
  delta_a_sun, delta_b_sun, delta_a_ring, delta_b_ring (n, N)  geometric deflections of flank A
                                    (the flank a positive sun torque loads) and flank B [m]
  bearing_radial, bearing_tangential (n, N)  planet bearing force in planet axes (outward,
                                    along the carrier rotation) that the planet puts on its pin [N]
  shaft_torque (n, 3)               shaft torque on carrier, ring, sun [N m]
  kinetic_energy, potential_energy (n,) [J]; external_power, dissipated_power (n,) [W]
  with --3d also (docs/three-d-dynamics.md):
  q_out_of_plane, v_out_of_plane, a_out_of_plane (n, 3(N+3))  z [m], theta_1, theta_2 [rad] of
                                    carrier, ring, sun, planets, their rates and accelerations
  axial_force_{sun,ring}_planet_N, tilting_moment_{sun,ring}_planet_Nm,
  face_load_factor_{sun,ring}_planet (n, N)  per planet and mesh [N | N m | 1]
  support_force_a_N, support_force_b_N, axial_support_force_N (n, N+3)  per body [N]
  with an elastic ring ([ring] model = "elastic", docs/elastic-ring.md) also:
  q_ring_modes, v_ring_modes, a_ring_modes (n, M)  the ring's M free elastic modes' coordinates
                                    (unit modal mass), rates, accelerations; columns n<n>_<branch>_<cos|sin>
  ring_radial_deflection_m, ring_tangential_deflection_m (n, N)  the ring's elastic deflection at
                                    each planet's mesh point [m] (outward; along the planet angle)
  with --3d and --set elastic_ring.out_of_plane=true (the ring's out-of-plane modes) also:
  ring_axial_deflection_m, ring_twist_rad (n, N)  its axial deflection [m] and section twist [rad]
                                    there; the modes' columns then end in n<n>_out_of_plane_<branch>_<cos|sin>
  meta ()                           a JSON string: format and version, every array's column names
                                    and units, gear-set name and origin, the --set overrides, the
                                    simulation options, loop parameters, step size, summary
                                    settings.  json.loads(str(archive["meta"]))
"""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import re
import sys
import time
from typing import Any

from ..errors import ParameterError, SimulationError
from ..outputs import output_file
from .npz_stream import NPZ_FORMAT, NPZ_VERSION, ROWS_PER_BLOCK
from .common import (add_gearset_argument, finite_float, fmt, json_safe, nonnegative_float, nonnegative_seconds,
                     positive_float, positive_int, positive_seconds, print_json, print_table)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

CONSTANT_INPUT_CHUNK_MESH_PERIODS = 100
_BARE_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+-]*$")
_KEY_PART = re.compile(r"^[A-Za-z0-9_-]+$")


def add_arguments(p) -> None:
    add_gearset_argument(p)
    p.add_argument("--input", choices=("sun", "ring", "carrier"), default="sun",
                   help="driven member (speed boundary)")
    p.add_argument("--speed-rpm", type=finite_float, required=True, metavar="S", help="input member speed [rpm]")
    p.add_argument("--output-torque-Nm", type=nonnegative_float, required=True, metavar="T",
                   help="load torque magnitude on the output member [N m] (0: no load; the load sharing is "
                        "then undefined and reported as n/a)")
    p.add_argument("--duration", type=positive_seconds, required=True, metavar="D", help="simulated time [s]")
    p.add_argument("--fixed", choices=("ring", "carrier", "sun"), default=None,
                   help="member held to the housing [default: fixed_member of the file]")
    p.add_argument("--gravity", choices=("none", "horizontal", "vertical"), default="none",
                   help="gravity, 9.80665 m/s^2: horizontal = gearbox axis horizontal (housing -y), "
                        "vertical = along the axis (housing -z); ignored with a loop")
    p.add_argument("--loop-rate-rad-s", type=nonnegative_float, default=None, metavar="W",
                   help="loop maneuver pitch rate W [rad/s] (needs --loop-radius-m; 0 = no loop)")
    p.add_argument("--loop-radius-m", type=positive_float, default=None, metavar="R", help="loop radius R [m]")
    p.add_argument("--loop-entry-s", type=nonnegative_seconds, default=0.0, metavar="S",
                   help="smooth (C2) ramp-in time of the loop rate [s]; 0 = the loop runs at W from t = 0")
    p.add_argument("--loop-offset-m", type=finite_float, nargs=3, default=None, metavar=("L1", "L2", "L3"),
                   help="gearbox position relative to the aircraft CG [m], seed 004's axes: L1 along the pitch "
                        "axis, L2 forward, L3 up [default: seed 004's 1 1 1]")
    p.add_argument("--steps-per-mesh", type=positive_int, default=64, metavar="N", help="integration steps per mesh period [-]")
    p.add_argument("--max-omega-h", type=positive_float, default=1.0, metavar="X",
                   help="also bound the step by omega_max h <= X (omega_max: the highest natural frequency at "
                        "the start) [-]: 1 = the stability bound; 0.25 keeps force and acceleration statistics "
                        "within 2 %%, 0.0625 the load sharing of rectangular stiffness waves (docs/validation.md)")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="the nonlinear 3-D model (axial and tilting motion, helical meshes, two bearing stations; "
                        "docs/three-d-dynamics.md): adds axial mesh forces, tilting moments, face-load factors and "
                        "station bearing forces to the summary")
    p.add_argument("--housing", default=None, metavar="FILE.npz",
                   help="a flexible housing: a super-element file (mass, stiffness, seats; docs/housing.md) whose "
                        "seats carry the central members' bearings, in its own modes (planar model, rigid ring)")
    p.add_argument("--integrator", choices=("verlet", "rk4"), default="verlet",
                   help="velocity Verlet (1 evaluation per step) or classical RK4 (4)")
    p.add_argument("--discard", type=nonnegative_seconds, default=None, metavar="S",
                   help="initial transient left out of the statistics [s] [default: 20 mesh periods, "
                        "at most half the run]")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a gear-set key before loading, e.g. mesh.sun_planet.backlash_um=50 "
                        "(repeatable; VALUE is TOML, bare words are strings)")
    p.add_argument("--out", default=None, metavar="FILE.npz",
                   help="write the time series as a NumPy .npz archive (format in the description; the name "
                        "must end in .npz, missing folders are created)")
    p.add_argument("--json", action="store_true", help="machine-readable summary (RunResult.summary() "
                                                       "plus the run settings)")
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar (shown on stderr for runs estimated at a second or more)")
    p.add_argument("--yes", action="store_true",
                   help="run even if the estimate is above the bounds (1e8 steps or 8 GB of memory; "
                        "docs/guard-rails.md)")


# -- gear set with overrides -------------------------------------------------------------------

def parse_override(text: str) -> tuple[list[str], Any]:
    """``section.key=value`` -> (key path, value); ParameterError naming the --set on any problem."""
    where = f"--set {text!r}"
    if "=" not in text:
        raise ParameterError(f"{where}: expected KEY=VALUE with a dotted KEY such as mesh.sun_planet.backlash_um")
    key, raw = text.split("=", 1)
    key, raw = key.strip(), raw.strip()
    path = key.split(".")
    if not key or not all(_KEY_PART.match(part) for part in path):
        raise ParameterError(f"{where}: the key {key!r} is not a dotted path of table and key names "
                             f"(e.g. mesh.sun_planet.backlash_um)")
    if not raw:
        raise ParameterError(f"{where}: no value given for {key}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError as exc:
        if not _BARE_WORD.match(raw):
            raise ParameterError(f"{where}: the value of {key} is not a TOML value ({exc}); quote strings, "
                                 f"write lists as [1, 2]") from None
        value = raw  # a bare word: a string
    if isinstance(value, dict):
        raise ParameterError(f"{where}: the value of {key} must be a number, string or list, not a table; "
                             f"set its keys one by one")
    return path, value


def _parsed_overrides(overrides: list[str]) -> tuple[dict, dict, list[dict]]:
    """``--set`` texts -> (dotted key -> value, dotted key -> message prefix, what was set)."""
    sets, where, applied = {}, {}, []
    for text in overrides:
        path, value = parse_override(text)
        key = ".".join(path)
        sets.pop(key, None)                    # a later --set of the same key wins
        sets[key], where[key] = value, f"--set {text!r}: "
        applied.append({"key": key, "value": value})
    return sets, where, applied


def apply_overrides(doc: dict, overrides: list[str]) -> list[dict]:
    """Apply ``--set`` texts to a parsed gear-set document in place (physics.params.apply_overrides,
    with messages naming the --set); returns what was set, for the reports."""
    from ..physics import params

    sets, where, applied = _parsed_overrides(overrides)
    params.apply_overrides(doc, sets, where.__getitem__)
    return applied


def load_with_overrides(source: str, overrides: list[str]):
    """(GearSet, applied overrides) for a file or preset with ``--set`` overrides applied: the
    physics loader (load_gearset: parse -> override -> check -> build), labelled "<file> with
    --set" in messages."""
    from ..physics.params import load_gearset

    if not overrides:
        return load_gearset(source), []
    sets, where, applied = _parsed_overrides(overrides)
    return load_gearset(source, sets, label="{source} with --set", where=where.__getitem__), applied


# -- running -------------------------------------------------------------------------------------

def _check_numbers(args) -> None:
    problems = []
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        problems.append(f"--duration: must be a finite number of seconds > 0, got {args.duration!r}")
    if args.discard is not None and not (math.isfinite(args.discard) and 0.0 <= args.discard
                                         and (not math.isfinite(args.duration) or args.discard < args.duration)):
        problems.append(f"--discard: must be >= 0 s and less than --duration ({args.duration:g} s), "
                        f"got {args.discard!r}")
    w, r = args.loop_rate_rad_s, args.loop_radius_m
    if (w is None) != (r is None):
        problems.append("--loop-rate-rad-s and --loop-radius-m: give both or neither")
    elif w is not None:
        if not (math.isfinite(w) and w >= 0.0):
            problems.append(f"--loop-rate-rad-s: must be a finite number >= 0 rad/s, got {w!r}")
        if not (math.isfinite(r) and r > 0.0):
            problems.append(f"--loop-radius-m: must be a finite number > 0 m, got {r!r}")
    if not (math.isfinite(args.loop_entry_s) and args.loop_entry_s >= 0.0):
        problems.append(f"--loop-entry-s: must be a finite number >= 0 s, got {args.loop_entry_s!r}")
    if problems:
        raise ParameterError(problems)


def make_loop(rate_rad_s: float, radius_m: float, entry_s: float = 0.0, offset_l_m=None):
    """The seed-004 loop with the helicopter mounting (gearbox axis vertical), the gearbox at
    ``offset_l_m`` = (l1, l2, l3) from the CG in the paper's axes (default: the paper's 1 m each,
    fmu_gearbox/validation/published/); LoopManeuver takes it as the body vector (l2, l1, -l3)."""
    from ..physics.maneuver import LoopManeuver
    from ..validation.published import SEED004
    l1, l2, l3 = SEED004.offset_l_m.value if offset_l_m is None else offset_l_m
    return LoopManeuver(rate_rad_s=rate_rad_s, radius_m=radius_m, mounting="vertical", entry_s=entry_s,
                        offset_m=(l2, l1, -l3))


def _options_dict(options) -> dict:
    # a flexible housing's matrices are not settings: its file names it
    d = dataclasses.asdict(dataclasses.replace(options, housing=None))
    d["housing"] = None if options.housing is None else options.housing.source
    g = d["gravity_m_s2"]
    d["gravity_m_s2"] = g if isinstance(g, str) else list(g)
    return d


# The estimate before a run (docs/guard-rails.md).  The statistics are the C model's run summary
# (bounded memory), and --out streams the rows to disk in blocks, so memory does not grow with
# the run; the steps and the --out file do.
SIM_STEP_COST_S = 0.5e-6        # wall time per step end to end (kernel and run summary), measured: 0.38 us
SIM_OUT_STEP_COST_S = 3.0e-6    # ... with --out (rows recorded, unpacked, written twice), measured: 2.2 us
SIM_BASE_MEMORY_BYTES = 1.5e8   # interpreter, numpy, the model (measured 110 MB) with room
# Runs whose step costs more than the generic one, as multiples of SIM_STEP_COST_S: simulate's measured
# us/step of the kind over the planar rigid-ring run's, same run (benchmarks/bench_simulate_cost_factors.py,
# results/bench_simulate_cost_factors.json: planar 0.53, 3-D elastic ring 2.04, with its out-of-plane modes
# 3.50, ring on 6 per-bolt seats 1.62 us/step wall; factors 3.83, 6.58, 3.04 -- an earlier run of the same
# benchmark 3.70, 6.37, 3.23), with about 5 % room for the spread between runs.  The 3-D ring with its
# out-of-plane modes on bolts (each bolt's out-of-plane loads folded in the C run summary) has its own: 4.26
# us/step against 3.32 without bolts in the same run (factor 8.17 against 6.36; the other three 3.76, 6.36,
# 3.00 there).  The first that applies is taken: the 3-D elastic ring (on bolts out of plane, with / without
# its out-of-plane modes), per-bolt seats.
SIM_STEP_COST_FACTORS = {"ring_bolts": 3.4, "three_d_ring_bolts_out_of_plane": 8.6, "three_d_ring_out_of_plane": 6.9,
                         "three_d_elastic_ring": 4.0}
SIM_BOUNDS = {"steps": 1e9, "memory_bytes": 8e9, "out_bytes": 2e10}


def step_cost_kind(sim) -> str | None:
    """The SIM_STEP_COST_FACTORS key of a run's model, None for the generic step cost."""
    options = getattr(sim, "options", None)
    # (the 3-D elastic ring first: on per-bolt seats too, its step is the 3-D ring's and more, not the planar bolts')
    if getattr(options, "three_d", False) and getattr(getattr(sim, "model", None), "n_ring_modes", 0):
        if getattr(sim, "n_ring_bolts_out_of_plane", 0):
            return "three_d_ring_bolts_out_of_plane"
        return "three_d_ring_out_of_plane" if getattr(options, "ring_out_of_plane", False) else "three_d_elastic_ring"
    if getattr(sim, "ring_bolt_seats", None) is not None:
        return "ring_bolts"
    return None


def estimate(sim, duration_s: float, out: bool = False) -> dict:
    steps = int(math.ceil(duration_s / sim.max_step_s))
    width = int(getattr(sim, "_width", 0) or getattr(sim.model, "row_width", 0))
    memory = SIM_BASE_MEMORY_BYTES + (ROWS_PER_BLOCK * width * 8 * 3 if out else 0)
    # per-bolt seats' extremes are the C run summary's too (gm_summary.c): no rows without --out
    kind = step_cost_kind(sim)
    extra = (SIM_STEP_COST_FACTORS[kind] - 1.0) * SIM_STEP_COST_S if kind else 0.0   # the kernel's own surplus
    return {"steps": steps, "step_s": sim.max_step_s,
            "wall_s": steps * ((SIM_OUT_STEP_COST_S if out else SIM_STEP_COST_S) + extra), "memory_bytes": memory,
            "out_bytes": steps * width * 8 if out else 0, "step_cost": kind or "generic"}


PROGRESS_FROM_S = 1.0     # estimated wall time from which simulate shows a progress bar


class _Bar:
    """A tqdm bar of simulated time with the real-time factor (run's ProgressObserver, for the
    Simulator's progress hook)."""

    def __init__(self, bar):
        self.bar, self.t0 = bar, time.perf_counter()

    def update_to(self, t_s: float) -> None:
        wall = time.perf_counter() - self.t0
        self.bar.n = t_s
        self.bar.set_postfix_str(f"RTF {t_s / wall:.3g}" if wall > 0 else "", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def _progress_bar(duration_s: float, label: str) -> _Bar:
    from tqdm import tqdm

    return _Bar(tqdm(total=duration_s, unit="s sim", desc=label, file=sys.stderr,
                     bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]"))


def _check_estimate(sim, args) -> dict:
    """The estimate (printed when large, refused above SIM_BOUNDS without --yes), for the caller."""
    from ..systems.run import _duration, _size

    est = estimate(sim, args.duration, bool(args.out))
    text = (f"estimate: {est['steps']:,} steps of {est['step_s']:.3g} s for {args.duration:g} s simulated, about "
            f"{_duration(est['wall_s'])} wall, {_size(est['memory_bytes'])} memory"
            + (f", a {_size(est['out_bytes'])} --out file" if args.out else ""))
    over = []
    if est["steps"] > SIM_BOUNDS["steps"]:
        over.append(f"{est['steps']:.3g} steps is more than {SIM_BOUNDS['steps']:.0e}")
    if est["memory_bytes"] > SIM_BOUNDS["memory_bytes"]:
        over.append(f"{_size(est['memory_bytes'])} memory is more than {_size(SIM_BOUNDS['memory_bytes'])}")
    if est["out_bytes"] > SIM_BOUNDS["out_bytes"]:
        over.append(f"a {_size(est['out_bytes'])} --out file is more than {_size(SIM_BOUNDS['out_bytes'])} "
                    f"(every step is written)")
    if over and not getattr(args, "yes", False):
        raise ParameterError(f"--duration {args.duration:g}: {'; '.join(over)} ({text}): give --yes to run it "
                             f"anyway, or a shorter --duration")
    if est["wall_s"] >= 10.0 or est["memory_bytes"] >= 1e9 or est["out_bytes"] >= 1e9:
        print(text, file=sys.stderr, flush=True)
    return est


def _housing(args):
    """The --housing file's super-element (ParameterError naming the file), None without the flag."""
    path = getattr(args, "housing", None)
    if path is None:
        return None
    from ..physics.superelement import load_superelement
    return load_superelement(path)


def _housing_step_note(gs, options, sim) -> list[str]:
    """A note when the housing shortens the step by more than a quarter (its stiff or light seats:
    docs/housing.md "Time domain", the step), with the rigid housing's step for comparison."""
    from dataclasses import replace

    from ..physics.dynamics import Simulator
    rigid = Simulator(gs, replace(options, housing=None), record=False).max_step_s
    if sim.max_step_s >= 0.75 * rigid:
        return []
    return [f"the flexible housing shortens the step from {rigid:.3g} s (rigid housing) to {sim.max_step_s:.3g} s: "
            f"its stiff or light seats bound it (highest natural frequency or damping rate "
            f"{sim.highest_natural_frequency_rad_s / (2 * math.pi):.4g} Hz; docs/housing.md, \"The step\")"]


def _model_name(options, sim) -> str:
    ring = "elastic ring" + (" with its out-of-plane modes" if sim.options.ring_out_of_plane else "")
    parts = ["3d" if options.three_d else "planar"] + ([ring] if sim.ring_columns else []) + \
        (["flexible housing"] if sim.housing_columns else [])
    return ", ".join(parts)


def simulate(args) -> dict:
    """Run the simulation the arguments describe; returns the pieces the outputs are made of."""
    from ..physics.dynamics import SimulationOptions, Simulator, maneuver_inputs

    _check_numbers(args)
    if args.out:
        from .npz_stream import check_archive_path
        check_archive_path(output_file(args.out, "--out", (".npz",)))
    notes = []
    gs, applied = load_with_overrides(args.gearset, args.overrides)
    loop = None
    if args.loop_rate_rad_s:  # None or 0: no loop
        loop = make_loop(args.loop_rate_rad_s, args.loop_radius_m, args.loop_entry_s, args.loop_offset_m)
        if args.gravity != "none":
            notes.append(f"--gravity {args.gravity} is ignored: gravity and base motion come from the loop maneuver")
    elif args.loop_rate_rad_s == 0.0:
        notes.append("--loop-rate-rad-s 0: no loop maneuver")
    inputs_at = None if loop is None else maneuver_inputs(loop)
    if loop is not None:
        from ..physics.maneuver import base_motion
        gravity = tuple(float(g) for g in base_motion(loop, 0.0).gravity)
    else:
        gravity = args.gravity
    options = SimulationOptions(input_member=args.input, speed_rpm=args.speed_rpm,
                                output_torque_Nm=args.output_torque_Nm, fixed_member=args.fixed,
                                steps_per_mesh=args.steps_per_mesh, integrator=args.integrator,
                                max_omega_h=args.max_omega_h,
                                gravity_m_s2=gravity, three_d=bool(getattr(args, "three_d", False)),
                                housing=_housing(args))
    t0 = time.perf_counter()
    # static equilibrium of the start under the loop's base motion at t = 0; rows only for --out
    # (streamed to disk in blocks): the statistics are the C model's run summary either way
    writer = None
    sim = Simulator(gs, options, record=bool(args.out),
                    inputs=None if inputs_at is None else inputs_at(0.0))
    setup_s = time.perf_counter() - t0
    if options.housing is not None:
        notes += _housing_step_note(gs, options, sim)
    if args.duration < 2 * sim.max_step_s:
        raise ParameterError(f"--duration: {args.duration:g} s is shorter than two steps "
                             f"({2 * sim.max_step_s:.3g} s)")
    # RunResult's default: 20 mesh periods, at most half the run
    discard = args.discard if args.discard is not None else min(20 * sim.mesh_period_s, 0.5 * args.duration)
    if args.duration - discard < 2 * sim.max_step_s:
        what = "--discard" if args.discard is not None else "--duration (with the default transient, half the run)"
        raise ParameterError(f"{what}: discarding {discard:g} s leaves fewer than two steps of the "
                             f"{args.duration:g} s run (step {sim.max_step_s:.3g} s)")
    est = _check_estimate(sim, args)
    # A loop changes the inputs: update them once per mesh period.  Constant inputs: long calls,
    # since every advance() call costs a fixed overhead (the outputs at its end).
    chunk = sim.mesh_period_s * (1 if loop is not None else CONSTANT_INPUT_CHUNK_MESH_PERIODS)
    sim.start_summary(discard)
    if args.out:
        from .npz_stream import NpzStream
        n = sim.gearset.planets
        per_planet = sim.model.ring_outputs_per_planet
        writer = NpzStream(args.out, sim, extra_arrays=(lambda rows: ring_arrays(rows, sim.ring_columns, n, per_planet))
                           if sim.ring_columns else None)
        sim.row_sink = writer.add
    bar = None
    if not getattr(args, "quiet", False) and est["wall_s"] >= PROGRESS_FROM_S:
        bar = _progress_bar(args.duration, gs.name)
    t0 = time.perf_counter()
    try:
        sim.run(args.duration, inputs_at=inputs_at, chunk_s=chunk, progress=None if bar is None else bar.update_to)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    finally:
        if bar is not None:
            bar.close()
    wall_s = time.perf_counter() - t0
    summary = sim.summary()
    step_s = chunk / sim.steps_for(chunk)
    run = {
        "gearset": gs.name, "origin": gs.params.origin, "overrides": applied,
        "input_member": sim.kinematics.input_member, "output_member": sim.kinematics.output_member,
        "fixed_member": sim.kinematics.fixed_member, "speed_rpm": args.speed_rpm,
        "output_torque_Nm": args.output_torque_Nm, "duration_s": sim.time_s,
        "mesh_frequency_hz": sim.kinematics.mesh_frequency_hz, "mesh_period_s": sim.mesh_period_s,
        "steps_per_mesh": options.steps_per_mesh, "max_omega_h": options.max_omega_h, "step_s": step_s,
        "steps_per_mesh_period": sim.mesh_period_s / step_s, "steps": sim.steps_taken,
        "advance_chunk_s": chunk,
        "integrator": options.integrator, "model": _model_name(options, sim),
        "gravity_m_s2": list(options.gravity_vector()) if loop is None else None,
        "gravity": args.gravity if loop is None else "loop",
        "loop": None if loop is None else {"rate_rad_s": loop.rate_rad_s, "radius_m": loop.radius_m,
                                           "entry_s": loop.entry_s, "mounting": "vertical"},
        "setup_s": setup_s, "wall_time_s": wall_s,
        "wall_time_per_simulated_s": wall_s / sim.time_s,
    }
    # sim.options: the run's own, ring_out_of_plane resolved from the gear set's [elastic_ring] out_of_plane
    return {"sim": sim, "summary": summary, "run": run, "notes": notes, "options": sim.options, "writer": writer,
            "static_start": static_start_info(sim)}


# -- outputs ---------------------------------------------------------------------------------------

def ring_mode_labels(sim) -> list[str]:
    """One name per ring modal coordinate of an elastic-ring run, in the kernel's order
    (physics.elastic_ring.free_ring_modes up to the run's nodal diameters, less the modes above
    ring_cutoff_hz, as elastic_ring_data.elastic_ring_lines keeps them): ``n<n>_<branch>_<cos|sin>``;
    in 3-D with the ring's out-of-plane modes (sim.options.ring_out_of_plane, resolved from
    [elastic_ring] out_of_plane) then theirs, ``n<n>_out_of_plane_<bending|twist>_<cos|sin>``."""
    from ..physics.dynamics.elastic_ring_oop import mode_labels as out_of_plane_labels
    from ..physics.elastic_ring import elastic_ring_data, free_ring_modes

    o = sim.options
    data = elastic_ring_data(sim.gearset, o.ring_nodal_diameters)
    labels = [f"n{m.n}_{m.branch}_{m.orientation}" for m in free_ring_modes(data.section, data.nodal_diameters)
              if o.ring_cutoff_hz is None or m.omega_rad_s <= 2.0 * math.pi * o.ring_cutoff_hz]
    if o.ring_out_of_plane:
        labels += out_of_plane_labels(sim.gearset, o.ring_nodal_diameters, o.ring_cutoff_hz)
    return labels


def ring_arrays(rows, columns: dict, n_planets: int, per_planet: int = 2) -> dict:
    """The elastic ring's block of Simulator rows (``columns``: Simulator.ring_columns) as named
    arrays: its modal coordinates, their rates and accelerations, and its deflections at the planets
    (``per_planet``: CModel.ring_outputs_per_planet, 2 values per planet, 4 with the out-of-plane
    modes: then also its axial deflection and twist)."""
    from ..physics.dynamics.elastic_ring_data import unpack

    m = columns["v"] - columns["q"]
    out = {f"{x}_ring_modes": rows[:, columns[x]:columns[x] + m] for x in ("q", "v", "a")}
    out.update(unpack(rows[:, columns["outputs"]:columns["outputs"] + per_planet * n_planets], n_planets))
    return out


def ring_column_table(sim, keys) -> dict:
    """The archive meta's entries (as results.column_table) for the elastic ring's arrays among ``keys``."""
    n = sim.gearset.planets
    labels, planets = ring_mode_labels(sim), [f"planet{k + 1}" for k in range(n)]
    table = {
        "q_ring_modes": (labels, "m.kg^0.5", "the ring's free elastic modes' coordinates (unit modal mass: a "
                                             "mode's W, V [m per unit coordinate] times q is its deflection)"),
        "v_ring_modes": (labels, "m.kg^0.5/s", "their time derivatives"),
        "a_ring_modes": (labels, "m.kg^0.5/s2", "their second time derivatives"),
        "ring_radial_deflection_m": (planets, "m", "the ring's elastic radial deflection (outward) at each planet's "
                                                    "mesh point, its rigid-body motion excluded"),
        "ring_tangential_deflection_m": (planets, "m", "the ring's elastic tangential deflection at each planet's "
                                                        "mesh point (along the planet angle)"),
        "ring_axial_deflection_m": (planets, "m", "the ring's elastic axial deflection (along +z) at each planet's "
                                                  "mesh point, from its out-of-plane modes (3-D)"),
        "ring_twist_rad": (planets, "rad", "the twist of the ring's section about its tangent at each planet's "
                                           "mesh point, from its out-of-plane modes (3-D)"),
    }
    return {k: {"columns": table[k][0], "unit": table[k][1], "meaning": table[k][2]} for k in keys if k in table}


def npz_meta(out: dict, keys) -> dict:
    """The archive's ``meta`` document: format, run settings, every array's columns and units
    (physics.dynamics.results.COLUMNS, the one table of the recorded arrays)."""
    from ..physics.dynamics.results import COLUMNS, column_table
    from ..physics.dynamics.three_d import three_d_column_table

    sim = out["sim"]
    n = sim.gearset.planets
    columns = {**column_table(n, [k for k in keys if k in COLUMNS]),
               **three_d_column_table(n, [k for k in keys if k not in COLUMNS]),
               **(ring_column_table(sim, [k for k in keys if k not in COLUMNS]) if sim.ring_columns else {})}
    return {"format": NPZ_FORMAT, "version": NPZ_VERSION, "gearset": sim.gearset.name,
            "origin": sim.gearset.params.origin, "planets": sim.gearset.planets,
            "overrides": out["run"]["overrides"], "options": _options_dict(out["options"]),
            "run": {k: v for k, v in out["run"].items() if k not in ("overrides",)},
            "transient_discarded_s": out["summary"]["transient_discarded_s"],
            "loaded_flank": sim.data.info.get("loaded_flank"),
            "columns": {k: columns[k] for k in keys}}


def write_npz(path: str, out: dict) -> None:
    """Close the streamed archive of the run (npz_stream.py) with its meta document."""
    writer = out["writer"]
    try:
        writer.flush()
        writer.finish(json.dumps(json_safe(npz_meta(out, writer.keys)), allow_nan=False))
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):      # not bad input: cli/main.py exits 1 naming the file
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise ParameterError(f"--out {path}: cannot write file: {exc.strerror}") from None


def print_summary(out: dict) -> None:
    s, run = out["summary"], out["run"]
    sim = out["sim"]
    n = sim.gearset.planets
    print(f"{run['gearset']} ({run['origin']}): {run['input_member']} {run['speed_rpm']:g} rpm, "
          f"{run['output_member']} {run['output_torque_Nm']:g} N m, {run['fixed_member']} held; "
          f"mesh {run['mesh_frequency_hz']:.2f} Hz")
    for o in run["overrides"]:
        print(f"  --set {o['key']} = {o['value']!r}")
    grav = (f"loop {run['loop']['rate_rad_s']:g} rad/s, R {run['loop']['radius_m']:g} m"
            if run["loop"] else f"gravity {run['gravity']}")
    print(f"  {run['duration_s']:.6g} s simulated, {run['steps']} steps of {run['step_s']:.4g} s "
          f"({run['steps_per_mesh_period']:.4g} per mesh period), {run['integrator']}, {grav}; wall {run['wall_time_s']:.3g} s "
          f"(setup {run['setup_s']:.3g} s)")
    print(f"  statistics after {s['transient_discarded_s']:.4g} s transient, {s['lsc']['mesh_cycles']} mesh cycles "
          f"({s['duration_analysed_s']:.4g} s)")
    print()
    mf, bf = s["mesh_force_N"], s["back_side_force_N"]
    rows = []
    for i in range(n):
        rows.append((f"planet {i + 1}", s["lsc"]["sun_planet"][i], s["lsc"]["ring_planet"][i],
                     mf["sun_planet"]["mean"][i], mf["sun_planet"]["max"][i], mf["sun_planet"]["peak_to_peak"][i],
                     mf["ring_planet"]["mean"][i], mf["ring_planet"]["max"][i],
                     mf["ring_planet"]["peak_to_peak"][i]))
    print_table(rows, ("", "LSC sun", "LSC ring", "F_sun mean N", "max N", "p-p N",
                       "F_ring mean N", "max N", "p-p N"))
    print()
    if "unavailable" in s["lsc"]:
        print(f"LSC: n/a ({s['lsc']['unavailable']})")
    else:
        print(f"LSC overall {fmt(s['lsc']['overall'])}")
    if any(v > 0 for mesh in bf.values() for v in mesh["max"]):
        print("back-side force max N: sun-planet " + ", ".join(f"{v:.4g}" for v in bf["sun_planet"]["max"])
              + "; ring-planet " + ", ".join(f"{v:.4g}" for v in bf["ring_planet"]["max"]))
    c = s["contact"]
    print(f"contact: separation {c['separation_fraction']:.4g}, back side only {c['back_side_fraction']:.4g}, "
          f"wedging {c['wedging_fraction']:.4g} (fractions of {c['samples']} mesh samples)")
    if "unavailable" in s["power"]:
        print(f"power balance: n/a ({s['power']['unavailable']})")
    else:
        p = s["power"]
        basis = p.get("power_balance_basis") or "input work"
        reference = p.get("power_balance_reference_J", p["input_work_J"])
        print(f"power balance error {fmt(s['power_balance_error'])} (of the {basis} {fmt(reference)} J"
              + (f"; input work {fmt(p['input_work_J'])} J" if basis != "input work" else "") + ")")
    if "three_d" in s:
        _print_three_d(s["three_d"], n)
    if "elastic_ring" in s:
        r = s["elastic_ring"]
        print("elastic ring deflection at the mesh points, mean um: radial "
              + ", ".join(f"{1e6 * v:.4g}" for v in r["radial_deflection_m"]["mean"]) + "; tangential "
              + ", ".join(f"{1e6 * v:.4g}" for v in r["tangential_deflection_m"]["mean"]))
        if "axial_deflection_m" in r:     # the ring's out-of-plane modes ([elastic_ring] out_of_plane, 3-D)
            print("elastic ring out of plane at the mesh points, mean: axial um "
                  + ", ".join(f"{1e6 * v:.4g}" for v in r["axial_deflection_m"]["mean"]) + "; twist urad "
                  + ", ".join(f"{1e6 * v:.4g}" for v in r["twist_rad"]["mean"]))
    if "ring_bolts_out_of_plane" in s:
        _print_ring_bolts_out_of_plane(s["ring_bolts_out_of_plane"])
    if "housing" in s:
        h = s["housing"]
        print(f"flexible housing {h['source']}: {h['modes']} modes "
              f"{h['frequencies_hz'][0]:.5g} .. {h['frequencies_hz'][-1]:.5g} Hz, damping ratio {h['damping_ratio']:g}; "
              "seat motion at the end: " + "; ".join(
                  f"{m} x {1e6 * v['x_m']:.4g} um, y {1e6 * v['y_m']:.4g} um, theta {1e6 * v['theta_rad']:.4g} urad"
                  for m, v in h["seat_motion_end"].items()))
        if "ring_bolts" in h:
            _print_ring_bolts(h["ring_bolts"])
    start = out.get("static_start") or {}
    if "rollers_unsettled" in start:
        print(f"static start: the rolling-element planet bearings held no equilibrium (gave up after "
              f"{start['rollers_unsettled']} Newton steps); the run starts from the linear bearing's")
    for note in out["notes"]:
        print(f"note: {note}")


def _print_ring_bolts(b: dict) -> None:
    """The per-bolt seats: each bolt's housing end (radial, tangential at its angle) and its spring's
    force, their largest values over the statistics' window and where they ended."""
    print(f"ring on {b['bolts']} per-bolt seats (the ring's seat above: {b['ring_seat']}); each bolt's housing "
          f"end (radial, tangential at its angle) and its force (spring and damper):")
    have = "deflection_max_m" in b
    rows = [(f"ring_bolt_{i}", b["angles_deg"][i],
             *((1e6 * b["radial_max_abs_m"][i], 1e6 * b["tangential_max_abs_m"][i], 1e6 * b["deflection_max_m"][i],
                b["force_max_N"][i]) if have else ()),
             1e6 * b["radial_end_m"][i], 1e6 * b["tangential_end_m"][i], b["radial_force_end_N"][i],
             b["tangential_force_end_N"][i]) for i in range(b["bolts"])]
    print_table(rows, ("bolt", "angle deg")
                + (("max |radial| um", "max |tangential| um", "max um", "force max N") if have else ())
                + ("end radial um", "end tangential um", "end F_r N", "end F_t N"))


def _print_ring_bolts_out_of_plane(b: dict) -> None:
    """The 3-D bolts under the ring's out-of-plane modes: each bolt's largest |axial deflection|, |twist|,
    |axial force| and |tilting moment| (spring and damper) over the statistics' window and where they ended."""
    print(f"ring's {b['bolts']} bolts out of plane (axial, tilting; spring and damper):")
    rows = [(f"ring_bolt_{i}", 1e6 * b["axial_deflection_max_abs_m"][i], 1e6 * b["twist_max_abs_rad"][i],
             b["axial_force_max_abs_N"][i], b["tilting_moment_max_abs_Nm"][i],
             b["end_axial_force_N"][i], b["end_tilting_moment_Nm"][i]) for i in range(b["bolts"])]
    print_table(rows, ("bolt", "max |axial| um", "max |twist| urad", "max |F_ax| N", "max |M_tilt| N m",
                       "end F_ax N", "end M_tilt N m"))


def static_start_info(sim) -> dict:
    """The C model's notes on the static start (gm_model.c info_add ``static_start.*``, CModel.info): the
    Newton steps of the face slices' and the rollers' solves, a rollers' start that fell back to the linear
    bearing (``rollers_unsettled``: the steps taken before giving up), a soft direction the load drives far.
    Empty when the start needed none of them (a linear solve)."""
    info = getattr(getattr(sim, "model", None), "info", None) or {}
    return {k.removeprefix("static_start."): v for k, v in info.items() if k.startswith("static_start.")}


def _print_three_d(t: dict, n: int) -> None:
    """The 3-D model's outputs: per planet the meshes' axial forces, tilting moments and face-load
    factors; per body its station and axial bearing forces."""
    print()
    rows = [(f"planet {i + 1}", t["axial_force_sun_planet_N"]["mean"][i], t["axial_force_ring_planet_N"]["mean"][i],
             t["tilting_moment_sun_planet_Nm"]["mean"][i], t["tilting_moment_ring_planet_Nm"]["mean"][i],
             t["face_load_factor_sun_planet"]["max"][i], t["face_load_factor_ring_planet"]["max"][i])
            for i in range(n)]
    print_table(rows, ("3-D", "F_ax sun mean N", "F_ax ring mean N", "M_tilt sun mean N m", "M_tilt ring mean N m",
                       "K_Hbeta sun max", "K_Hbeta ring max"))
    print()
    names = t["bodies"]
    rows = [(b, t["support_force_a_N"]["max"][i], t["support_force_b_N"]["max"][i],
             t["axial_support_force_N"]["mean"][i], t["axial_support_force_N"]["max"][i])
            for i, b in enumerate(names)]
    print_table(rows, ("bearings", "station A max N", "station B max N", "axial mean N", "axial max N"))


# |power balance error| above this share of the balance's reference (the input work; the largest other
# energy flow when the input work vanishes against it: results.balance_error): the steps do not resolve
# the run (its impacts, its contact changes) and its statistics are not to be trusted; resolved runs of
# the presets stay below 1e-3 (docs/dynamics.md)
POWER_BALANCE_WARNING = 0.05


def _finer_steps_advice(args, run_doc: dict | None) -> str:
    """The option that refines this run's step: the --max-omega-h bound when it, not the steps per mesh,
    set the step (a stiff support: then more steps per mesh change nothing)."""
    if run_doc and run_doc.get("steps_per_mesh_period", 0.0) > 1.01 * args.steps_per_mesh:
        return (f"a smaller --max-omega-h (now {args.max_omega_h:g}; it sets the step here, "
                f"{run_doc['steps_per_mesh_period']:.4g} steps per mesh)")
    return f"a larger --steps-per-mesh (now {args.steps_per_mesh})"


def _warn_unresolved(summary: dict, args, run_doc: dict | None = None) -> None:
    err = summary.get("power_balance_error")
    if err is None or not abs(err) > POWER_BALANCE_WARNING:
        return
    contact = summary.get("contact", {})
    parts = [f"{words} {100 * contact[key]:.3g} %" for key, words in
             (("separation_fraction", "the teeth separate"), ("back_side_fraction", "touch on their back sides"))
             if contact.get(key)]
    why = f" ({' and '.join(parts)} of the time)" if parts else ""
    basis = summary.get("power", {}).get("power_balance_basis") or "input work"
    print(f"warning: the power balance misses by {100 * abs(err):.3g} % of the {basis}{why}: the steps do "
          f"not resolve this run; rerun with {_finer_steps_advice(args, run_doc)} or check the "
          f"input", file=sys.stderr)


def run(args) -> int:
    try:
        out = simulate(args)
    except SimulationError as exc:  # the run failed (exit 1), not the input
        if getattr(args, "debug", False):
            raise
        print(f"fmu-gearbox simulate: error: {exc}", file=sys.stderr)
        return 1
    if args.out:
        write_npz(args.out, out)
    _warn_unresolved(out["summary"], args, out["run"])
    if args.json:
        doc = dict(out["summary"])
        doc["run"] = out["run"]
        doc["notes"] = out["notes"]
        doc["static_start"] = out["static_start"]
        if args.out:
            doc["run"]["out"] = args.out
        print_json(json_safe(doc))
        return 0
    print_summary(out)
    if args.out:
        print(f"wrote {args.out}")
    return 0
