"""Periodic steady state over a speed range by harmonic balance: the frequency-response curve of
the loaded mesh forces, with the stability of every periodic solution (Floquet multipliers) and
where it changes (fold, period doubling, Neimark-Sacker).  The equations are the time-domain
model's own (the compiled kernel); docs/steady-state.md has the method and its checks.

--speed-rpm A:B[:N]: the input member's speed range [rpm].  --method arclength (default) follows
the curve from A to B by pseudo-arclength continuation, through folds, with about N points
(default 100; more where the curve turns); --method sweep solves at N equally spaced speeds from
A to B in that order (a slow speed ramp: past a fold it jumps); --method updown does a sweep up
and one down (hysteresis: the two differ between the folds).

--harmonics H: mesh harmonics kept (accuracy; default 8), --samples N: time samples per period
(default 8 H + 8), --sidebands J: carrier-rate neighbours of each mesh harmonic when gravity makes
the common period the carrier period (default 2); with [ring] model = "elastic" at least the ring
modes' largest nodal diameter (set it with --set elastic_ring.nodal_diameters=J; docs/steady-state.md
"The elastic ring").  --set KEY=VALUE changes a gear-set key as in `simulate`; --3d (the 3-D model)
and --housing FILE.npz (a flexible housing) as in `simulate` (docs/steady-state.md, "On the 3-D
model and the flexible housing"; --floquet integrator is planar only).  --check-time-domain K
integrates K speeds with the time-domain simulator (from the static equilibrium, as a run-up
would) and draws them beside the curve.  --subharmonic K: solutions of K common periods (K = 2:
period-doubled orbits; harmonics at multiples of 1 / (K T)).  --follow-period-doubling: at each
period doubling of the curve the period-2T branch is switched to and followed by arclength (until
it leaves the range or rejoins a T orbit), listed and drawn as a curve of its own ("<curve>,
period-doubled from <value>", its mesh_periods doubled, other colours); where no 2T orbit is found
the table says so.  --follow-branch-points: at each branch point of the curve (a multiplier
through +1 where the curve goes on: a symmetry-breaking pitchfork, planets answering unequally, or
a transcritical bifurcation; told from a fold, where the curve turns, on an arclength curve only)
the bifurcating branch of the same period is switched to and followed on both sides, listed and
drawn as a curve of its own ("<curve>, branch from the branch point at <value>").

Output: a table per point (speed, mesh frequency, alternating RMS and peak of the loaded mesh
forces of planet 1 [N], dynamic factor, contact loss, stability), the bifurcations; --json the
whole record; --png FILE the curve (stable solid, unstable dotted, time-integration points).
A sweep's speed where Newton's method found no solution (after subdividing the step and a run-up:
docs/steady-state.md) is listed with the reason (--json: "not_converged") and is a gap in the
picture; the sweep goes on past it.  A first speed without a solution is such a gap too: the
curve starts at the first speed that converges, the speeds before it swept backwards from there
(--json: "swept_back").  Where the arclength method stops (its corrector does not converge at the
smallest step) it resumes a step ahead (a fresh point as the sweep solves one): the stretch
between is a gap ("not_converged", with "resumes_at"), and "stopped" says only that it could not
reach the end.  No speed converging at all is an error (exit 1).
Progress on stderr (--progress).
"""

from __future__ import annotations

import math
import sys

from ..errors import ParameterError
from .common import (
    add_gearset_argument,
    nonnegative_float,
    nonnegative_int,
    positive_int,
    print_json,
    print_table,
)

METRICS = {"rms": ("alternating RMS of the loaded mesh force, planet 1", "N"),
           "peak": ("peak loaded mesh force, planet 1", "N"),
           "dynamic-factor": ("dynamic factor (peak / nominal mesh force)", "-")}


def add_arguments(p) -> None:
    add_gearset_argument(p)
    p.add_argument("--speed-rpm", required=True, metavar="A:B[:N]",
                   help="input speed range [rpm] from A to B, N points (arclength: about N; default 100, "
                        "sweep: exactly N; default 50); with --vary one speed S")
    p.add_argument("--vary", default=None, metavar="KEY=A:B[:N]",
                   help="continue in output_torque_Nm or a numeric gear-set key (e.g. "
                        "mesh.ring_planet.backlash_um=10:0.5) at the one --speed-rpm, instead of the speed")
    p.add_argument("--output-torque-Nm", type=nonnegative_float, required=True, metavar="T",
                   help="load torque magnitude on the output member [N m]")
    p.add_argument("--input", choices=("sun", "ring", "carrier"), default="sun", help="driven member (speed boundary)")
    p.add_argument("--fixed", choices=("ring", "carrier", "sun"), default=None,
                   help="member held to the housing [default: fixed_member of the file]")
    p.add_argument("--gravity", choices=("none", "horizontal", "vertical"), default="none",
                   help="gravity, 9.80665 m/s^2 (horizontal: turns at the carrier rate in the carrier frame, "
                        "the common period becomes the carrier period)")
    p.add_argument("--method", choices=("arclength", "sweep", "updown"), default="arclength",
                   help="pseudo-arclength through folds | a sweep A -> B | a sweep up and one down")
    p.add_argument("--harmonics", type=positive_int, default=8, metavar="H", help="mesh harmonics kept [-]")
    p.add_argument("--samples", type=positive_int, default=None, metavar="N",
                   help="time samples per common period [-] [default: 8 x the highest harmonic + 8]")
    p.add_argument("--sidebands", type=nonnegative_int, default=2, metavar="J",
                   help="carrier-rate sidebands of each mesh harmonic when the common period is longer than a "
                        "mesh period [-]")
    p.add_argument("--subharmonic", default="1", metavar="K",
                   help="solutions of K common periods (harmonics at multiples of 1 / (K T); K = 2: the period-doubled "
                        "orbits) [-] [default: 1]")
    p.add_argument("--follow-period-doubling", action="store_true",
                   help="at each period doubling of the curve switch to the period-2T branch and follow it "
                        "(docs/steady-state.md, \"Subharmonic orbits\")")
    p.add_argument("--follow-branch-points", action="store_true",
                   help="at each branch point of the curve (a multiplier through +1 where the curve does not turn) "
                        "switch to the bifurcating branch and follow it (docs/steady-state.md, \"Branch points\")")
    p.add_argument("--floquet", choices=("sampled", "integrator"), default="sampled",
                   help="monodromy from the sampled Jacobians (fast) or from the compiled stepper (4 n_q RK4 runs a "
                        "point: right where teeth re-enter contact with speed; docs/steady-state.md)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a gear-set key before loading (repeatable), as in `simulate`")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="the nonlinear 3-D model (axial and tilting motion, helical meshes; docs/three-d-dynamics.md), "
                        "as in `simulate`: the balance on its out-of-plane coordinates too (docs/steady-state.md)")
    p.add_argument("--housing", default=None, metavar="FILE.npz",
                   help="a flexible housing: a super-element file (docs/housing.md), as in `simulate`: the balance on "
                        "its modal coordinates too")
    p.add_argument("--metric", choices=tuple(METRICS), default="rms", help="what the picture shows")
    p.add_argument("--check-time-domain", type=nonnegative_int, default=0, metavar="K",
                   help="integrate K speeds of the range in the time domain and show them beside the curve")
    p.add_argument("--transient-periods", type=positive_int, default=200, metavar="M",
                   help="mesh periods integrated before a time-domain point is read [-]")
    p.add_argument("--check-steps-per-mesh", type=positive_int, default=256, metavar="S",
                   help="steps per mesh period of the time-domain points [-] (the simulator's 64 shifts a "
                        "resonance by its frequency error: 5 %% off on a steep flank in docs/steady-state.md)")
    p.add_argument("--png", default=None, metavar="FILE.png", help="write the frequency-response picture")
    p.add_argument("--json", action="store_true", help="machine-readable record of every point")
    p.add_argument("--progress", action="store_true", help="progress bar on stderr")


def parse_range(text: str, default_points: int) -> tuple[float, float, int]:
    """``A:B[:N]`` -> (A, B, N); ParameterError naming --speed-rpm."""
    parts = text.split(":")
    where = f"--speed-rpm {text!r}"
    if len(parts) not in (2, 3):
        raise ParameterError(f"{where}: expected A:B or A:B:N (start and end speed [rpm], points)")
    try:
        a, b = float(parts[0]), float(parts[1])
    except ValueError:
        raise ParameterError(f"{where}: A and B must be numbers [rpm]") from None
    if not (math.isfinite(a) and math.isfinite(b)) or a == 0 or b == 0 or a == b or (a > 0) != (b > 0):
        raise ParameterError(f"{where}: A and B must be finite, different, non-zero and of one sign (the "
                             f"period is infinite at 0 rpm)")
    n = default_points
    if len(parts) == 3:
        try:
            n = int(parts[2])
        except ValueError:
            raise ParameterError(f"{where}: N must be an integer (points)") from None
        if not 2 <= n <= 20000:
            raise ParameterError(f"{where}: N must be between 2 and 20000, got {n}")
    return a, b, n


def parse_vary(text: str, default_points: int) -> tuple[str, float, float, int]:
    """``KEY=A:B[:N]`` -> (key, A, B, N); ParameterError naming --vary."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ParameterError(f"--vary {text!r}: expected KEY=A:B[:N], e.g. output_torque_Nm=1000:8000 or "
                             f"mesh.ring_planet.backlash_um=10:0.5")
    parts = rest.split(":")
    try:
        a, b = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else default_points
    except (ValueError, IndexError):
        raise ParameterError(f"--vary {text!r}: A and B must be numbers, N an integer") from None
    if len(parts) > 3 or not (math.isfinite(a) and math.isfinite(b)) or a == b or not 2 <= n <= 20000:
        raise ParameterError(f"--vary {text!r}: A and B finite and different, N between 2 and 20000")
    return key, a, b, n


def parse_subharmonic(text: str) -> int:
    """--subharmonic K -> K (an integer >= 1); ParameterError naming the option."""
    from ..physics.steady.api import MAX_SUBHARMONIC

    try:
        k = int(str(text).strip())
    except ValueError:
        raise ParameterError(f"--subharmonic {text!r}: must be an integer between 1 and {MAX_SUBHARMONIC} "
                             f"(common periods in the solution's period)") from None
    if not 1 <= k <= MAX_SUBHARMONIC:
        raise ParameterError(f"--subharmonic {text!r}: must be an integer between 1 and {MAX_SUBHARMONIC} "
                             f"(common periods in the solution's period)")
    return k


def run(args) -> int:
    import numpy as np

    from ..physics.steady import SteadyOptions, frequency_response, time_domain_response
    from .simulate import load_with_overrides

    if args.vary is not None:
        return _run_vary(args)
    a, b, n = parse_range(args.speed_rpm, 100 if args.method == "arclength" else 50)
    options = SteadyOptions(harmonics=args.harmonics, samples=args.samples, sidebands=args.sidebands,
                            floquet=args.floquet, subharmonic=parse_subharmonic(args.subharmonic))
    _check_options(options)
    if args.png:
        from ..outputs import output_file
        output_file(args.png, "--png", (".png",))   # before the work: a bad path fails now
    gs, applied = load_with_overrides(args.gearset, args.overrides)
    common = dict(input_member=args.input, fixed_member=args.fixed, gravity=args.gravity, **_model_options(args))
    bar = _bar(args, a, b)
    curves = []
    follow = bool(args.follow_period_doubling)
    bps = bool(args.follow_branch_points)
    try:
        if args.method == "arclength":
            curves.append(("arclength", frequency_response(gs, (a, b), args.output_torque_Nm, options=options,
                                                           method="arclength", points=n, progress=bar,
                                                           follow_period_doubling=follow, follow_branch_points=bps,
                                                          **common)))
        else:
            speeds = list(np.linspace(a, b, n))
            curves.append(("up" if args.method == "updown" else "sweep",
                           frequency_response(gs, speeds, args.output_torque_Nm, options=options, method="sweep",
                                              progress=bar, follow_period_doubling=follow, follow_branch_points=bps,
                                              **common)))
            if args.method == "updown":
                curves.append(("down", frequency_response(gs, speeds[::-1], args.output_torque_Nm, options=options,
                                                          method="sweep", progress=bar,
                                                          follow_period_doubling=follow, follow_branch_points=bps,
                                                          **common)))
        curves = with_branches(curves)
        checks = []
        for speed in (np.linspace(a, b, args.check_time_domain) if args.check_time_domain else []):
            checks.append(time_domain_response(gs, float(speed), args.output_torque_Nm,
                                               transient_periods=args.transient_periods,
                                               steps_per_mesh=args.check_steps_per_mesh,
                                               periods=curves[0][1].settings["mesh_periods_per_period"], **common))
            if bar is not None:
                bar(None)
    finally:
        if bar is not None:
            bar.close()
    if args.png:
        frequency_response_figure(curves, checks, args.metric, args.png,
                                  title=_title(gs, args, applied, f"{args.output_torque_Nm:g} N m"))
    if args.json:
        print_json({"gearset": gs.name, "origin": gs.params.origin, "overrides": applied,
                    "curves": {label: fr.to_dict(branches=False) for label, fr in curves},
                    "time_domain": [_td_dict(c) for c in checks], "png": args.png})
        return 0
    for note in curves[0][1].settings.get("notes", []):
        print(f"note: {note}", file=sys.stderr)
    for label, fr in curves:
        _print_curve(label, fr)
    _print_branch_notes(curves)
    if checks:
        print("\ntime domain (from the static equilibrium):")
        print_table([(f"{c.speed_rpm:.6g}", float(c.alternating_rms_N[0, 0]), float(c.alternating_rms_N[1, 0]),
                      float(c.peak_N[0, 0]), "yes" if c.periodic else "no") for c in checks],
                    ("speed [rpm]", "rms sun-planet [N]", "rms ring-planet [N]", "peak sun-planet [N]", "periodic"))
    if args.png:
        print(f"\npicture: {args.png}")
    return 0


def _title(gs, args, applied, operating_point: str) -> str:
    """The picture's title: the gear set, the model asked for (a 3-D or housing picture must not
    pass for a planar one), whether --set changed the file, and the operating point."""
    model = [w for w, on in (("3-D", getattr(args, "three_d", False)),
                             ("on a flexible housing", getattr(args, "housing", None))) if on]
    sets = f", {len(applied)} key{'s' * (len(applied) != 1)} set" if applied else ""
    return f"{gs.name}{' (' + ', '.join(model) + ')' if model else ''}{sets}: {operating_point}"


def _axis_label(key: str) -> str:
    """A --vary key as an axis label with its unit from the schema (``backlash_um`` -> ``[um]``)."""
    from ..physics.params import gearset_keys

    if key == "output_torque_Nm":
        return "output torque [N m]"
    field = gearset_keys().get(key)
    return f"{key} [{field.unit}]" if field is not None and field.unit not in ("", "-") else key


def _model_options(args) -> dict:
    """--3d and --housing as the API's three_d and housing (the housing file read now: a bad file
    fails before any solve, naming it)."""
    from .simulate import _housing

    return {"three_d": bool(getattr(args, "three_d", False)), "housing": _housing(args)}


def _check_options(options) -> None:
    """SteadyOptions.check, its messages naming the command's options (--samples, not samples)."""
    try:
        options.check()
    except ParameterError as exc:
        lines = [line for part in exc.args for line in (part if isinstance(part, list) else [str(part)])]
        fields = ("harmonics", "samples", "sidebands", "floquet", "subharmonic")
        raise ParameterError([f"--{line}" if line.split(":", 1)[0] in fields else line for line in lines]) from None


def _run_vary(args) -> int:
    """--vary KEY=A:B[:N] at one --speed-rpm: the continuation in that key (physics.steady.api.
    parameter_response), the model rebuilt for each value."""
    import numpy as np

    from ..physics.steady import SteadyOptions
    from ..physics.steady.api import parameter_response
    from .simulate import load_with_overrides

    key, a, b, n = parse_vary(args.vary, 50 if args.method == "arclength" else 20)
    try:
        speed = float(args.speed_rpm)
    except ValueError:
        raise ParameterError(f"--speed-rpm {args.speed_rpm!r}: with --vary give one speed S [rpm]") from None
    if not math.isfinite(speed) or speed == 0:
        raise ParameterError(f"--speed-rpm {args.speed_rpm!r}: must be a finite non-zero speed [rpm]")
    if args.check_time_domain:
        raise ParameterError("--check-time-domain: not with --vary (time-domain points are per speed)")
    options = SteadyOptions(harmonics=args.harmonics, samples=args.samples, sidebands=args.sidebands,
                            floquet=args.floquet, subharmonic=parse_subharmonic(args.subharmonic))
    _check_options(options)
    if args.png:
        from ..outputs import output_file
        output_file(args.png, "--png", (".png",))
    gs, applied = load_with_overrides(args.gearset, args.overrides)
    if key != "output_torque_Nm":
        # the key and both ends checked now, in the loader's words naming --vary, before any solve
        from ..physics.params import load_gearset
        for value in (a, b):
            load_gearset(gs, {key: value}, label="{source} with --vary", where=lambda _k: f"--vary {args.vary!r}: ")
    common = dict(input_member=args.input, fixed_member=args.fixed, gravity=args.gravity, **_model_options(args))
    curves = []
    common["follow_period_doubling"] = bool(args.follow_period_doubling)
    common["follow_branch_points"] = bool(args.follow_branch_points)
    if args.method == "arclength":
        curves.append(("arclength", parameter_response(gs, key, (a, b), speed, args.output_torque_Nm, options=options,
                                                       points=n, **common)))
    else:
        values = list(np.linspace(a, b, n))
        curves.append(("up" if args.method == "updown" else "sweep",
                       parameter_response(gs, key, values, speed, args.output_torque_Nm, options=options,
                                          method="sweep", **common)))
        if args.method == "updown":
            curves.append(("down", parameter_response(gs, key, values[::-1], speed, args.output_torque_Nm,
                                                      options=options, method="sweep", **common)))
    curves = with_branches(curves)
    if args.png:
        frequency_response_figure(curves, [], args.metric, args.png, title=_title(gs, args, applied, f"{speed:g} rpm"),
                                  x_key=key)
    if args.json:
        print_json({"gearset": gs.name, "origin": gs.params.origin, "overrides": applied, "parameter": key,
                    "curves": {label: fr.to_dict(branches=False) for label, fr in curves}, "png": args.png})
        return 0
    for label, fr in curves:
        _print_curve(label, fr, key)
    _print_branch_notes(curves)
    if args.png:
        print(f"\npicture: {args.png}")
    return 0


def with_branches(curves) -> list:
    """The curves and after each the branches switched to at its period doublings and branch points
    (FrequencyResponse.branches), labelled '<curve>, period-doubled from <value>' or '<curve>, branch
    from the branch point at <value>': in the table, the JSON's "curves" and the picture as curves
    of their own."""
    out = []
    for label, fr in curves:
        out.append((label, fr))
        for br in fr.branches:
            a, b = br.settings["branch"]["from_parameter"]
            if br.settings["branch"].get("kind") == "branch-point":
                out.append((f"{label}, branch from the branch point at {0.5 * (a + b):.6g}", br))
            else:
                out.append((f"{label}, period-doubled (2 T) from {0.5 * (a + b):.6g}", br))
    return out


def _print_branch_notes(curves) -> None:
    notes = [note for _, fr in curves for note in fr.branch_notes]
    if notes:
        print("period doubling / branch point, branch switching:")
        for note in notes:
            print(f"  {note}")
        print()


def _td_dict(c) -> dict:
    return {"speed_rpm": c.speed_rpm, "periodic": c.periodic, "steps": c.steps,
            **{f"{name}_{mesh}": getattr(c, name)[i].tolist() for name in ("mean_N", "rms_N", "alternating_rms_N",
                                                                         "peak_N", "min_N")
               for i, mesh in enumerate(("sun_planet", "ring_planet"))}}


def _print_curve(label, fr, key: str | None = None) -> None:
    s = fr.settings
    sub = s.get("subharmonic", 1)
    br = s.get("branch")
    print(f"{label}: {len(fr.points)} periodic solutions"
          + (f" of period {sub} T ({s['mesh_periods_per_period']} mesh periods)" if sub > 1 else "")
          + (f", found by {br['start']} at {br['start_parameter']:.6g}, {br['ended']}" if br else "")
          + f", {s['harmonics']} mesh harmonics "
          f"({len(s['harmonic_indices'])} indices, {s['samples']} samples per period of "
          f"{s['mesh_periods_per_period']} mesh period{'s' if s['mesh_periods_per_period'] > 1 else ''})"
          + (f"; stopped: {fr.stopped}" if fr.stopped else "")
          + (f"; {len(fr.not_converged)} requested point{'s' if len(fr.not_converged) > 1 else ''} not converged "
             f"(gaps, below)" if fr.not_converged and fr.method == "sweep" else "")
          + (f"; {len(fr.not_converged)} gap{'s' if len(fr.not_converged) > 1 else ''} where the continuation did not "
             f"converge (below)" if fr.not_converged and fr.method != "sweep" else ""))
    rows = []
    for p in fr.points:
        rows.append((f"{p.parameter:.6g}" if key else f"{p.speed_rpm:.6g}", f"{p.mesh_frequency_Hz:.5g}", float(p.alternating_rms_N[0, 0]),
                     float(p.alternating_rms_N[1, 0]), float(p.peak_N[0, 0]), float(p.peak_N[1, 0]),
                     f"{p.dynamic_factor:.4f}", f"{p.loss_fraction.max():.3f}",
                     ("stable" if p.stable else f"unstable ({p.stability.kind})")
                     + (" grazing*" if getattr(p, "grazing", False) else "")
                     + (" kink^" if getattr(p, "kink", False) else ""), f"{p.stability.max_modulus:.4f}"))
    print_table(rows, (key or "speed [rpm]", "f_m [Hz]", "rms sun [N]", "rms ring [N]", "peak sun [N]", "peak ring [N]",
                       "DF", "loss", "stability", "|mu|max"))
    if any(getattr(p, "grazing", False) for p in fr.points):
        print("* grazing: a contact change shallower than the balance's own error of its compression; the "
              "multipliers there are not to be trusted (check in the time domain; docs/steady-state.md, Saltation)")
    kinks = [p for p in fr.points if getattr(p, "kink", False)]
    if kinks:
        print(f"^ kink: {len(kinks)} of {len(fr.points)} orbits accepted on a contact kink (Newton's method cycled "
              f"across a sample's contact change; residual up to {max(p.residual for p in kinks):.2g} static "
              "deflections, a converged orbit's at most ~1e-7): their statistics are approximate -- check them in the time "
              "domain, --check-time-domain (docs/steady-state.md, Orbits accepted on a contact kink)")
    if fr.not_converged:
        print("not converged (gaps in the curve; each reason says how the curve went on):")
        for f in fr.not_converged:
            where = f"{key} = {f.parameter:.6g}" if key else f"{f.speed_rpm:.6g} rpm (f_m {f.mesh_frequency_Hz:.5g} Hz)"
            if f.resumes_at is not None:
                where += f" to {f.resumes_at:.6g}" if key else \
                    f" to {fr.points[f.index].speed_rpm:.6g} rpm (f_m {fr.points[f.index].mesh_frequency_Hz:.5g} Hz)"
            print(f"  {where}: {f.reason}")
    if fr.swept_back:
        values = ", ".join(f"{v:.6g}" for v in fr.swept_back)
        print(f"reached by sweeping backwards from the first {key or 'speed'} that converged (the ones before it "
              f"did not from scratch): {values}")
    if fr.subdivided:
        values = ", ".join(f"{d['parameter']:.6g}" for d in fr.subdivided)
        print(f"reached over a subdivided step (intermediate values solved, not listed): {values}")
    if fr.bifurcations:
        print("stability changes:")
        for bif in fr.bifurcations:
            where = f"{key} = {bif['parameter']:.6g}" if key else \
                f"{bif['speed_rpm']:.6g} rpm (f_m {bif['mesh_frequency_Hz']:.5g} Hz)"
            note = ""
            if bif["kind"] == "fold" and bif.get("turns") is None:
                note = (" (a multiplier through +1; a sweep cannot tell a fold from a branch point)"
                        if fr.method == "sweep" else " (a multiplier through +1 at the curve's end: fold or branch point)")
            elif bif["kind"] == "branch-point":
                note = (" (a multiplier through +1, the curve goes on: "
                        + ("stable again)" if bif.get("to_stable") else "a pitchfork or transcritical)"))
            print(f"  {bif['kind']} at {where}{note}")
    print()


def _bar(args, a, b):
    if not args.progress:
        return None
    from tqdm import tqdm

    total = abs(b - a)
    bar = tqdm(total=total * (2 if args.method == "updown" else 1) + args.check_time_domain, unit="rpm",
               desc="steady", file=sys.stderr, mininterval=0.2, bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                                                                         "[{elapsed}<{remaining}{postfix}]")
    state = {"last": a, "done": 0.0}

    def update(speed):
        # a speed: the continuation's progress along the range (it may turn back at a fold); None:
        # one time-domain point done
        if speed is None:
            bar.update(1)
            return
        moved = abs(speed - state["last"])
        state["last"] = speed
        bar.update(min(moved, max(bar.total - bar.n, 0.0)))
        bar.set_postfix_str(f"{speed:.5g} rpm")

    update.close = bar.close
    return update


# -- the picture ----------------------------------------------------------------------------------

_COLOURS = {"sun_planet": "#0072B2", "ring_planet": "#D55E00"}
# a subharmonic (period-doubled) curve's colours: its own, beside the T curve's
_SUB_COLOURS = {"sun_planet": "#009E73", "ring_planet": "#CC79A7"}
_STYLE = {"arclength": "-", "sweep": "-", "up": "-", "down": "--"}
_BIFURCATION_MARKERS = {"fold": ("s", "fold"), "period-doubling": ("^", "period doubling"),
                        "neimark-sacker": ("v", "Neimark-Sacker"), "restabilisation": ("P", "restabilisation"),
                        "branch-point": ("h", "branch point")}


def _metric(p_or_c, metric: str, mesh: int) -> float:
    if metric == "rms":
        return float(p_or_c.alternating_rms_N[mesh, 0])
    if metric == "peak":
        return float(p_or_c.peak_N[mesh, 0])
    return float(p_or_c.dynamic_factor) if mesh == 0 else math.nan


def _stretches(stable, gaps) -> list[tuple[int, int, bool]]:
    """The curve's lines as (first, last point index, stable): segment i joins points i and i + 1,
    solid when both ends are stable, runs of one style one line; no segment crosses a gap (``gaps``:
    the index of the first point after each, FrequencyResponse.gaps).  A point alone between gaps is
    (i, i, its stability)."""
    import numpy as np

    stable = np.asarray(stable, bool)
    cuts = sorted({g for g in gaps if 0 < g < len(stable)})
    out = []
    for a, b in zip([0] + cuts, cuts + [len(stable)]):
        if b - a == 1:
            out.append((a, a, bool(stable[a])))
            continue
        solid = stable[a:b - 1] & stable[a + 1:b]
        j = 0
        while j < len(solid):
            k = j
            while k + 1 < len(solid) and solid[k + 1] == solid[j]:
                k += 1
            out.append((a + j, a + k + 1, bool(solid[j])))
            j = k + 1
    return out


def frequency_response_figure(curves, checks, metric: str, png, title: str = "", x_key: str | None = None):
    """The curves over the mesh frequency: stable stretches solid, unstable dotted (each stretch
    drawn to the midpoint of the step where stability changes), grazing points as open diamonds
    (saltation.grazing: their verdict is not reliable), orbits accepted on a contact kink as crosses
    (SteadyState.kink: approximate), time-domain points as circles,
    one colour per mesh type; the lines broken at a sweep's requested point without a solution,
    a grey dashed line there."""
    import numpy as np

    from ..review.figures import legend_outside, pyplot, save

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    meshes = (0,) if metric == "dynamic-factor" else (0, 1)
    names = ("sun_planet", "ring_planet")
    missing_labelled = False
    grazing_drawn = kink_drawn = False     # the point marks, named once after the curves
    bifurcations_labelled: set[str] = set()
    for label, fr in curves:
        f = fr.parameter if x_key else fr.mesh_frequency_Hz
        stable = fr.stable
        graze = np.array([bool(getattr(p, "grazing", False)) for p in fr.points])
        sub = fr.settings.get("subharmonic", 1)
        for m in meshes:
            y = np.array([_metric(p, metric, m) for p in fr.points])
            colour = (_SUB_COLOURS if sub > 1 else _COLOURS)[names[m]]
            name = "dynamic factor" if metric == "dynamic-factor" else names[m].replace("_", "-")
            if len(curves) > 1:
                name = f"{name}, {label}"
            if sub > 1 and "period-doubled" not in label:
                name = f"{name} (period {sub} T)"
            labelled = set()
            # the lines before the points alone between gaps: the legend shows a line where there is one
            for j, k, st in sorted(_stretches(stable, fr.gaps()), key=lambda r: r[0] == r[1]):
                lab = None if st in labelled else (name if st else f"{name}, unstable")
                labelled.add(st)
                # a sweep's points are its only solutions: marked, so that a few do not pass for a
                # resolved curve (an arclength curve's lines are)
                dots = j == k or fr.method == "sweep"
                ax.plot(f[j:k + 1], y[j:k + 1], color=colour, lw=1.4 if st else 1.2,
                        ls=_STYLE.get(label, "-") if st else ":", label=lab, marker="." if dots else None,
                        ms=4 if dots else None)
            # where stability changes, the kind of bifurcation (between the two points)
            for bif in fr.bifurcations:
                i = bif["index"]
                marker, words = _BIFURCATION_MARKERS.get(bif["kind"], ("x", bif["kind"]))
                at = bif["parameter"] if x_key else bif["mesh_frequency_Hz"]
                ax.plot([at], [0.5 * (y[i - 1] + y[i])], marker, color="k", mfc="none", ms=6, lw=0,
                        label=None if words in bifurcations_labelled else words)
                bifurcations_labelled.add(words)
            # grazing points (a contact change shallower than the balance resolves: the verdict
            # there is not reliable) as open diamonds on the curve
            if graze.any():
                ax.plot(f[graze], y[graze], "D", mfc="none", color=colour, ms=5, lw=0)
                grazing_drawn = True
            # orbits accepted on a contact kink (approximate: their residual is not ~0) as crosses
            kinked = np.array([bool(getattr(p, "kink", False)) for p in fr.points])
            if kinked.any():
                ax.plot(f[kinked], y[kinked], "x", color=colour, ms=7, mew=1.3, lw=0)
                kink_drawn = True
        for miss in fr.not_converged:
            # a requested point without a solution: a gap in the lines, marked where it lies; an
            # arclength curve's stretch from its stop to where it resumed: shaded
            at = miss.parameter if x_key else miss.mesh_frequency_Hz
            label = None if missing_labelled else "not converged"
            if miss.resumes_at is None:
                ax.axvline(at, color="0.5", lw=0.8, ls=(0, (2, 2)), label=label)
            else:
                to = fr.points[miss.index].parameter if x_key else fr.points[miss.index].mesh_frequency_Hz
                ax.axvspan(min(at, to), max(at, to), color="0.85", lw=0, label=label)
            missing_labelled = True
    # the point marks drawn in each curve's colours, named once in black (legend-only handles, not
    # lines on the axes; not inside a mesh's entries)
    from matplotlib.lines import Line2D

    marks = ([Line2D([], [], marker="D", mfc="none", color="k", ms=5, ls="none", label="grazing (verdict unreliable)")]
             if grazing_drawn else [])
    marks += ([Line2D([], [], marker="x", color="k", ms=7, mew=1.3, ls="none",
                      label="accepted on a contact kink (approximate)")] if kink_drawn else [])
    p0 = curves[0][1].points[0]
    for c_i, c in enumerate(checks):
        # the mesh frequency of the check's speed (f_m is proportional to the speed)
        from_hz = p0.mesh_frequency_Hz * c.speed_rpm / p0.speed_rpm
        for m in meshes:
            y = _metric(c, metric, m) if metric != "dynamic-factor" else float(np.max(c.peak_N / p0.static_N))
            ax.plot([from_hz], [y], "o", mfc="none", color=_COLOURS[names[m]], ms=5,
                    label="time integration" if c_i == 0 and m == meshes[0] else None)
    what, unit = METRICS[metric]
    ax.set_xlabel(_axis_label(x_key) if x_key else "mesh frequency [Hz]")
    ax.set_ylabel(f"{what} [{unit}]" if unit != "-" else what)
    if title:
        ax.set_title(title)
    legend_outside(ax, extra=marks)
    return save(fig, png)
