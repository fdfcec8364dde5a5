"""A 200-speed frequency-response curve by harmonic balance against time integration of the same
speeds to the same accuracy, both measured in one run (issue 24; docs/steady-state.md).

Set-up: seed 000's PG-B stage in its published topology (validation/published SEED000: carrier
input, ring held, the carrier bearing to the housing), 5 kN m on the sun, a fluctuating mesh
stiffness (45 % first harmonic), 10 um of profile error and one third of the 400 um nominal
backlash: the ring-planet meshes lose contact around the 340 Hz resonance.  Speeds: 200 between
mesh frequencies 300 and 420 Hz.

Two ranges: 300-420 Hz (the resonance with contact loss) and 20-120 Hz (seed 000's range, no
contact loss at this load).  For each:

1. The reference at 4-5 check speeds: time integration at 8192 steps per mesh after 250 mesh
   periods (at the middle speed checked against twice as fine and long, and against the balance
   at H = 24 with 1024 samples).  The error of a result: the largest difference of the
   alternating RMS and peak of the loaded mesh forces from the reference's, relative to the
   dynamic force (the alternating RMS, at least 1 % of the mean load: ``error``), over the check
   speeds.  (Until 2026-12-25 the reference was the balance at H = 24 with its default 200
   samples, which aliased the linear tables' roughness onto its top harmonics: 3e-4 off.)
2. The harmonic balance's error at H = 12, and the time integration's settings for it: the
   cheapest (steps per mesh, transient mesh periods) of a ladder whose error is at most the
   harmonic balance's (or the finest of the ladder, which is then said).
3. Both over the 200 speeds: wall time (the best of three runs each), the ratio, and the largest
   difference between them; the harmonic balance with its default floquet_accuracy ('verdict':
   the coarse monodromy where it decides the verdict) and, alternating with it in each round,
   with 'full' (today's analysis at every point): its ratio, and how far their results are.
4. The ratio at other accuracies (``work_precision``): the balance at H = 8, 10 and 16, each
   against the cheapest rung with at most its error, both timed over the 200 speeds.

    .venv/bin/python benchmarks/bench_steady.py            # ~15-20 min on 2 cores
    .venv/bin/python benchmarks/bench_steady.py --quick    # 20 speeds
    .venv/bin/python benchmarks/bench_steady.py --baseline DIR   # and an older version, alternating

``--baseline DIR``: DIR holds an older ``fmu_gearbox`` package with its compiled library (e.g.
``git archive <commit> fmu_gearbox | tar -x -C DIR``, the .so copied and touched); its harmonic-
balance sweep is timed in a subprocess (PYTHONPATH=DIR) alternating with this version's, each
side's best of the rounds, processor and wall time -- the speed-up measured side by side, under
the same load.  This version's sweep is timed the same way in each round (a subprocess on this
tree): a fresh process's first sweep pays its first calls (~10 % here), which the in-process
sweeps of the comparison with time integration do not, so only like is compared with like.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from fmu_gearbox.physics.steady import (
    SteadyOptions,
    frequency_response,
    steady_state,
    time_domain_response,
)
from fmu_gearbox.physics.steady.api import Problem

PRESET = "guo2014-pg-b"
TORQUE_NM = 5000.0
HB_HARMONICS = 12
REPEATS = 3            # the curve's timings: the best of three runs of each side
REFERENCE_HARMONICS = 24
REFERENCE_SAMPLES = 1024      # the harmonic-balance check of the reference: samples far beyond 8 H
REFERENCE_STEPS, REFERENCE_PERIODS = 8192, 250    # the reference: time integration (steps per mesh, transient periods)
WORK_PRECISION_HARMONICS = (8, 10, 16)            # besides HB_HARMONICS: the ratio at other accuracies
# the two ranges: the resonance with contact loss, and seed 000's range of Figs. 7-10 below it
# (no contact loss at this load; there the simulator's step is bounded by omega_max h <= 1)
# The time domain's ladder of (steps per mesh period, transient mesh periods), tried in the order
# of their cost (steps x periods): the cheapest with at most the harmonic balance's error is taken.
# A coarse ladder overstates the time domain's cost -- the rungs (2048, 200) of the first version
# of this benchmark and (1280, 80) give the same error at 20-120 Hz at a quarter of the cost --
# so it is dense where the errors meet.
CASES = {
    "contact-loss 300-420 Hz": dict(range_hz=(300.0, 420.0), check_hz=(300.0, 335.0, 341.0, 350.0, 420.0),
                                    ladder=[(64, 100), (128, 60), (128, 100), (192, 60), (192, 100), (256, 60),
                                            (256, 100), (256, 200), (512, 150), (1024, 150), (2048, 150)]),
    "linear 20-120 Hz": dict(range_hz=(20.0, 120.0), check_hz=(20.0, 40.0, 70.0, 120.0),
                             ladder=[(64, 100), (256, 60), (512, 100), (1024, 60), (1024, 80), (1280, 60),
                                     (1024, 100), (1280, 80), (1536, 80), (1280, 100), (2048, 80), (1024, 150),
                                     (1536, 100), (2048, 100), (1536, 150), (2048, 150), (2560, 150), (2048, 200),
                                     (3072, 200), (4096, 200), (4096, 250)]),
}
# the first version's rung at 20-120 Hz, timed as well for comparison with its published ratio
FIRST_VERSION_RUNG = {"linear 20-120 Hz": (2048, 200)}


def overrides() -> dict:
    ov = {"carrier.bearing_to": "housing", "carrier.bearing_stiffness_N_per_m": 1.8947e9}
    for m in ("sun_planet", "ring_planet"):
        ov.update({f"mesh.{m}.model": "fourier", f"mesh.{m}.fourier_cos": [0.45],
                   f"mesh.{m}.profile_error_um": [10.0], f"mesh.{m}.backlash_um": 400.0 / 3.0})
    return ov


@contextmanager
def _timed(cls, method: str):
    """Wall time spent in cls.method within the block: a one-element list, filled on exit."""
    total = [0.0]
    original = getattr(cls, method)

    def wrapped(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            total[0] += time.perf_counter() - t0

    setattr(cls, method, wrapped)
    try:
        yield total
    finally:
        setattr(cls, method, original)


def rpm(mesh_hz):
    return mesh_hz * 60.0 / 68.0


def error(a, b) -> float:
    """Largest difference of the alternating RMS and of the peak of the six loaded mesh forces,
    relative to b's dynamic force scale: its alternating RMS, at least 1 % of its mean force (where
    the dynamic part is a millionth of the load, a relative error of it is noise, not accuracy)."""
    scale = np.maximum(np.ravel(b.alternating_rms_N), 1e-2 * np.ravel(b.mean_N))
    d_rms = np.abs(np.ravel(a.alternating_rms_N) - np.ravel(b.alternating_rms_N)) / scale
    d_peak = np.abs(np.ravel(a.peak_N) - np.ravel(b.peak_N)) / scale
    return float(max(d_rms.max(), d_peak.max()))


def time_sweep(lo: float, hi: float, n_speeds: int, common: dict, accuracy: str | None = None,
               harmonics: int = HB_HARMONICS) -> dict:
    """One harmonic-balance sweep of n_speeds over mesh frequencies lo..hi [Hz]: wall and processor
    time, the Floquet analysis's share (wall), the largest multipliers and alternating RMS.
    ``accuracy``: SteadyOptions.floquet_accuracy (None: the default -- also of a baseline without
    the option)."""
    speeds = [rpm(f) for f in np.linspace(lo, hi, n_speeds)]
    opts = (SteadyOptions(harmonics=harmonics) if accuracy is None
            else SteadyOptions(harmonics=harmonics, floquet_accuracy=accuracy))
    t0, c0 = time.perf_counter(), time.process_time()
    with _timed(Problem, "_sampled_floquet") as floquet_s:
        fr = frequency_response(PRESET, speeds, TORQUE_NM, options=opts, method="sweep", **common)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return {"wall_s": wall, "cpu_s": cpu, "floquet_s": floquet_s[0], "fr": fr}


HERE_TREE = str(Path(__file__).resolve().parents[1])


def baseline_sweep(baseline: str, lo: float, hi: float, n_speeds: int) -> dict:
    """time_sweep of the fmu_gearbox package in ``baseline`` (a subprocess with PYTHONPATH on it;
    HERE_TREE: this version's, timed the same way)."""
    env = dict(os.environ, PYTHONPATH=baseline)
    out = subprocess.run([sys.executable, __file__, "--time-sweep", str(lo), str(hi), str(n_speeds)], env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def td_curve(speeds, steps_per_mesh: int, transient_periods: int, common: dict, repeats: int = 1):
    """Time integration of every speed at one rung: (the best wall time [s], the best processor time
    [s] of ``repeats`` runs, the last run's responses)."""
    wall = cpu = np.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        tds = [time_domain_response(PRESET, s, TORQUE_NM, transient_periods=transient_periods,
                                    steps_per_mesh=steps_per_mesh, **common) for s in speeds]
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu, tds


def run_case(name: str, case: dict, n_speeds: int, common: dict, baseline: str | None = None) -> dict:
    hb_opt = SteadyOptions(harmonics=HB_HARMONICS)
    check = case["check_hz"]
    lo, hi = case["range_hz"]
    speeds = [rpm(f) for f in np.linspace(lo, hi, n_speeds)]
    # 1. the reference at each check speed: time integration far finer and longer than any rung
    # of the ladder (independent of the harmonic balance); at the middle speed it is checked
    # against one twice as fine and twice as long, and against the harmonic balance at
    # REFERENCE_HARMONICS with ample samples (two converged answers by two methods)
    refs = {f: time_domain_response(PRESET, rpm(f), TORQUE_NM, transient_periods=REFERENCE_PERIODS,
                                    steps_per_mesh=REFERENCE_STEPS, **common) for f in check}
    mid = check[len(check) // 2]
    finer = time_domain_response(PRESET, rpm(mid), TORQUE_NM, transient_periods=2 * REFERENCE_PERIODS,
                                 steps_per_mesh=2 * REFERENCE_STEPS, **common)
    ref_vs_finer = error(refs[mid], finer)
    hb_ref = steady_state(PRESET, rpm(mid), TORQUE_NM, options=SteadyOptions(harmonics=REFERENCE_HARMONICS,
                                                                             samples=REFERENCE_SAMPLES), **common)
    hb_ref_vs_ref = error(hb_ref, refs[mid])

    def hb_error(harmonics: int) -> float:
        opt = SteadyOptions(harmonics=harmonics)
        return max(error(steady_state(PRESET, rpm(f), TORQUE_NM, options=opt, **common), refs[f]) for f in refs)

    hb_err = hb_error(HB_HARMONICS)
    # 2. the time integration's ladder, every rung's error at the check speeds (the reference's own
    # rung excluded); the headline takes the cheapest rung with at most the harmonic balance's error
    ladder = []
    for spm, transient in sorted(case["ladder"], key=lambda r: r[0] * r[1]):
        if (spm, transient) == (REFERENCE_STEPS, REFERENCE_PERIODS):
            continue
        e = max(error(time_domain_response(PRESET, rpm(f), TORQUE_NM, transient_periods=transient,
                                           steps_per_mesh=spm, **common), refs[f]) for f in refs)
        ladder.append({"steps_per_mesh": spm, "transient_periods": transient, "error": e})

    def cheapest(err: float):
        """The cheapest rung with at most ``err`` (None: the ladder does not reach it)."""
        return next((r for r in ladder if r["error"] <= err), None)

    chosen = cheapest(hb_err)
    met = chosen is not None
    if chosen is None:
        chosen = ladder[-1]
    # 3. the curve both ways
    # each side the best of REPEATS runs: the machine is shared, and a run can lose a third of
    # its speed to others' processes
    # its processor time too (both sides run on one thread: what the work costs, whatever the
    # others' load)
    hb_s = hb_cpu = base_s = base_cpu = own_s = own_cpu = full_s = full_cpu = np.inf
    base = None
    for _ in range(REPEATS):
        run = time_sweep(lo, hi, n_speeds, common)
        fr = run["fr"]
        hb_cpu = min(hb_cpu, run["cpu_s"])
        if run["wall_s"] < hb_s:
            hb_s, hb_floquet_s = run["wall_s"], run["floquet_s"]
        # floquet_accuracy='full' (every point's analysis from today's groups) right after it
        full = time_sweep(lo, hi, n_speeds, common, accuracy="full")
        full_cpu = min(full_cpu, full["cpu_s"])
        if full["wall_s"] < full_s:
            full_s, full_floquet_s = full["wall_s"], full["floquet_s"]
        if baseline:
            # the older version's sweep right after this one's: the same load on both
            base = baseline_sweep(baseline, lo, hi, n_speeds)
            base_s, base_cpu = min(base_s, base["wall_s"]), min(base_cpu, base["cpu_s"])
            # and this version in a subprocess as well: like against like
            own = baseline_sweep(HERE_TREE, lo, hi, n_speeds)
            own_s, own_cpu = min(own_s, own["wall_s"]), min(own_cpu, own["cpu_s"])
    td_s, td_cpu, tds = td_curve(speeds, chosen["steps_per_mesh"], chosen["transient_periods"], common, REPEATS)
    td_default_s, _, tds_default = td_curve(speeds, 64, 100, common)
    diff = max(error(p, t) for p, t in zip(fr.points, tds))
    diff_default = max(error(p, t) for p, t in zip(fr.points, tds_default))
    first = FIRST_VERSION_RUNG.get(name)
    td_first_s = None
    if first is not None and first != (chosen["steps_per_mesh"], chosen["transient_periods"]):
        td_first_s = td_curve(speeds, first[0], first[1], common)[0]

    # 4. the ratio at other accuracies: the harmonic balance at other harmonic counts, each against
    # the cheapest rung of the ladder with at most its error, both over the 200 speeds, each side
    # the best of REPEATS runs as the headline's (a rung timed once for every count it serves)
    td_times = {(chosen["steps_per_mesh"], chosen["transient_periods"]): td_s}
    work = []
    for harmonics in WORK_PRECISION_HARMONICS:
        e = hb_error(harmonics)
        sweep_s = min(time_sweep(lo, hi, n_speeds, common, harmonics=harmonics)["wall_s"] for _ in range(REPEATS))
        rung = cheapest(e)
        row = {"harmonics": harmonics, "hb_error": e, "hb_sweep_s": sweep_s,
               "td_rung": None if rung is None else [rung["steps_per_mesh"], rung["transient_periods"]],
               "td_error": None if rung is None else rung["error"], "td_s": None, "ratio": None}
        if rung is not None:
            key = (rung["steps_per_mesh"], rung["transient_periods"])
            if key not in td_times:
                td_times[key] = td_curve(speeds, key[0], key[1], common, REPEATS)[0]
            row.update(td_s=td_times[key], ratio=td_times[key] / sweep_s)
        work.append(row)

    t0 = time.perf_counter()
    fr_arc = frequency_response(PRESET, (speeds[0], speeds[-1]), TORQUE_NM, options=hb_opt, points=n_speeds, **common)
    arc_s = time.perf_counter() - t0
    out = {"speeds": n_speeds, "range_hz": [lo, hi], "harmonics": HB_HARMONICS, "hb_error": hb_err,
           "reference": {"steps_per_mesh": REFERENCE_STEPS, "transient_periods": REFERENCE_PERIODS},
           "reference_vs_finer": ref_vs_finer, "hb_reference_harmonics": REFERENCE_HARMONICS,
           "hb_reference_samples": REFERENCE_SAMPLES, "hb_reference_vs_reference": hb_ref_vs_ref, "td_ladder": ladder, "td_chosen": chosen, "td_met_accuracy": met,
           "hb_sweep_s": hb_s, "td_s": td_s, "ratio": td_s / hb_s,
           "hb_sweep_cpu_s": hb_cpu, "td_cpu_s": td_cpu, "ratio_cpu": td_cpu / hb_cpu, "hb_vs_td_max_difference": diff,
           "td_default_s": td_default_s, "ratio_default": td_default_s / hb_s,
           "hb_vs_td_default_max_difference": diff_default,
           "td_first_version_rung": first, "td_first_version_rung_s": td_first_s,
           "ratio_first_version_rung": None if td_first_s is None else td_first_s / hb_s,
           "hb_sweep_floquet_s": hb_floquet_s, "work_precision": work,
           "coarse_points": int(sum(p.stability.coarse for p in fr.points)),
           "full_sweep_s": full_s, "full_sweep_cpu_s": full_cpu, "full_sweep_floquet_s": full_floquet_s,
           "ratio_full": td_s / full_s, "ratio_full_cpu": td_cpu / full_cpu,
           "full_verdicts_same": bool(np.array_equal(full["fr"].stable, fr.stable)),
           "full_max_multiplier_difference": float(np.max(np.abs(full["fr"].max_multiplier - fr.max_multiplier))),
           "full_alternating_rms_difference": float(np.max(np.abs(full["fr"].alternating_rms_N
                                                                  - fr.alternating_rms_N))),
           "hb_arclength_s": arc_s, "hb_arclength_points": len(fr_arc.points), "arclength_stopped": fr_arc.stopped,
           "unstable_points": int(np.sum(~fr.stable)), "points_with_contact_loss":
               int(sum(p.loss_fraction.max() > 0 for p in fr.points))}
    if base is not None:
        # the same curve by the older version: its times, its ratio, and how far its results are
        mu_new, alt_new = fr.max_multiplier, fr.alternating_rms_N
        out.update({"baseline": baseline, "baseline_sweep_s": base_s, "baseline_sweep_cpu_s": base_cpu,
                    "baseline_ratio": td_s / base_s, "baseline_ratio_cpu": td_cpu / base_cpu,
                    "sweep_subprocess_s": own_s, "sweep_subprocess_cpu_s": own_cpu,
                    "speedup_vs_baseline": base_s / own_s, "speedup_vs_baseline_cpu": base_cpu / own_cpu,
                    "baseline_max_multiplier_difference": float(np.max(np.abs(np.array(base["max_multiplier"])
                                                                                - mu_new))),
                    "baseline_alternating_rms_difference": float(np.max(np.abs(np.array(base["alternating_rms_N"])
                                                                                  - alt_new)) / np.max(alt_new))})
    print(f"== {name}")
    print(f"reference: time integration at {REFERENCE_STEPS} steps/mesh after {REFERENCE_PERIODS} mesh periods; at "
          f"{mid:g} Hz {ref_vs_finer:.2e} off twice as fine and long, {hb_ref_vs_ref:.2e} off the harmonic balance at "
          f"H={REFERENCE_HARMONICS} ({REFERENCE_SAMPLES} samples)")
    print(f"harmonic balance H={HB_HARMONICS}: error {hb_err:.2e}")
    for row in ladder:
        print(f"  time integration {row['steps_per_mesh']:5d} steps/mesh, {row['transient_periods']:4d} transient "
              f"periods: error {row['error']:.2e}")
    print(f"{n_speeds} speeds: harmonic balance sweep {hb_s:.2f} s (with Floquet stability), time integration at "
          f"{chosen['steps_per_mesh']} steps/mesh {td_s:.2f} s{'' if met else ' (the ladder did not reach the accuracy)'}"
          f" -> ratio {td_s / hb_s:.1f}x; largest difference {diff:.2e}")
    print(f"  processor time: harmonic balance {hb_cpu:.2f} s, time integration {td_cpu:.2f} s -> ratio "
          f"{td_cpu / hb_cpu:.1f}x")
    print(f"  time integration at the simulator's default (64 steps/mesh, 100 transient periods): {td_default_s:.2f} s "
          f"-> ratio {td_default_s / hb_s:.1f}x, largest difference {diff_default:.2e}")
    if td_first_s is not None:
        print(f"  time integration at the first version's rung {first}: {td_first_s:.2f} s -> ratio "
              f"{td_first_s / hb_s:.1f}x")
    for row in work:
        td = ("the ladder does not reach it" if row["td_rung"] is None else
              f"time integration {row['td_rung'][0]} steps/mesh, {row['td_rung'][1]} periods (error "
              f"{row['td_error']:.2e}) {row['td_s']:.2f} s -> ratio {row['ratio']:.1f}x")
        print(f"  H={row['harmonics']}: error {row['hb_error']:.2e}, sweep {row['hb_sweep_s']:.2f} s; {td}")
    print(f"  of the harmonic balance sweep, the Floquet analysis: {hb_floquet_s:.2f} s "
          f"({out['coarse_points']} of {len(fr.points)} points judged by the coarse monodromy)")
    print(f"  floquet_accuracy='full' in the same run: {full_s:.2f} s wall (Floquet {full_floquet_s:.2f} s) / "
          f"{full_cpu:.2f} s processor -> ratio {td_s / full_s:.1f}x / {td_cpu / full_cpu:.1f}x; verdicts the same: "
          f"{out['full_verdicts_same']}, largest multiplier {out['full_max_multiplier_difference']:.1e} and "
          f"alternating RMS {out['full_alternating_rms_difference']:.1e} N apart")
    print(f"  arclength curve over the range: {arc_s:.2f} s, {len(fr_arc.points)} points {fr_arc.stopped}")
    if base is not None:
        print(f"  baseline {baseline}: sweep {base_s:.2f} s wall / {base_cpu:.2f} s processor -> ratio "
              f"{td_s / base_s:.1f}x / {td_cpu / base_cpu:.1f}x; this version in a subprocess as well "
              f"{own_s:.2f} s / {own_cpu:.2f} s: {base_s / own_s:.2f}x / "
              f"{base_cpu / own_cpu:.2f}x faster; largest multiplier {out['baseline_max_multiplier_difference']:.1e} "
              f"and alternating RMS {out['baseline_alternating_rms_difference']:.1e} (of the largest) apart")
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="20 speeds instead of 200")
    ap.add_argument("--baseline", metavar="DIR", help="time an older fmu_gearbox package in DIR alongside")
    ap.add_argument("--time-sweep", nargs=3, metavar=("LO_HZ", "HI_HZ", "SPEEDS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    common = dict(input_member="carrier", overrides=overrides())
    if args.time_sweep:
        # the baseline's side (baseline_sweep): one sweep, its numbers as a JSON line
        lo, hi, n = float(args.time_sweep[0]), float(args.time_sweep[1]), int(args.time_sweep[2])
        from fmu_gearbox.physics.steady.blas_threads import single_blas_thread

        with single_blas_thread():
            r = time_sweep(lo, hi, n, common)
        fr = r.pop("fr")
        print(json.dumps({**r, "max_multiplier": fr.max_multiplier.tolist(),
                          "alternating_rms_N": fr.alternating_rms_N.tolist()}))
        return
    if args.baseline:
        args.baseline = str(Path(args.baseline).resolve())
    n_speeds = 20 if args.quick else 200
    out = {"machine": f"{platform.processor() or platform.machine()}, {platform.system()}, Python "
                      f"{platform.python_version()}", "cases": {}}
    for name, case in CASES.items():
        out["cases"][name] = run_case(name, case, n_speeds, common, args.baseline)
    if args.quick:
        return         # a smoke test: the measured numbers are the full run's
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "bench_steady.json").write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
