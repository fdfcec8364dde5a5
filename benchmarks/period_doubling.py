"""The period-2T branch of seed 000's PG-B stage in its ring-planet backlash band (docs/steady-state.md,
"Subharmonic orbits"): the T curve over the backlash 7.5 -> 3.5 um at 341 Hz (17 values, a sweep)
with every period doubling switched to its 2T branch (follow_period_doubling), its cost (process
and wall time, one run), and the 2T orbits against the Simulator from the static equilibrium
(2000 mesh periods at 256 steps a mesh period, then two windows of 2T): whether the run repeats
every 2T and not every T, its subharmonic content (the RMS of F(t) - F(t + T), over 2, of
ring-planet mesh 1's loaded force) against the balance's, and the RMS and peak.  A time-domain scan
of that content over the backlash locates the time domain's own period doubling.

    .venv/bin/python benchmarks/period_doubling.py          # H = 8 and 12, ~2.5 min on 2 cores
    .venv/bin/python benchmarks/period_doubling.py 8        # H = 8 only, ~20 s
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # the tree's tests: the set-up is theirs

import fmu_gearbox as fg  # noqa: E402
from tests.steady.test_subharmonic import BACKLASH as KEY, GEAR  # noqa: E402  (one set-up for both)
SPEED, TORQUE = 300.88, 5000.0
VALUES = list(np.linspace(7.5, 3.5, 17))
CHECK_AT = (6.2, 6.0, 5.0, 4.5, 4.0)          # backlash [um]: the 2T point nearest each, per branch
SCAN = list(np.round(np.arange(6.70, 5.95, -0.05), 3))
RING_1 = 3                                     # loaded-force column of ring-planet mesh 1 (3 planets)


def time_domain(backlash, start=None):
    return fg.time_domain_response("guo2014-pg-b", SPEED, TORQUE, input_member="carrier",
                                   overrides={**GEAR, KEY: float(backlash)}, transient_periods=2000,
                                   steps_per_mesh=256, periods=2, start=start)


def odd_rms(F):
    """The RMS of (F(t) - F(t + T)) / 2 over a 2T window (samples x columns): a T orbit's is 0."""
    h = F.shape[0] // 2
    return np.sqrt(np.mean(((F[:h] - F[h:]) / 2.0) ** 2, axis=0))


def compare(point):
    td = time_domain(point.parameter)
    W = td.windows_N
    scale = float(np.max(np.abs(W[1])))
    F = point.time_series(512)["force_N"]
    return {"backlash_um": point.parameter, "stable": bool(point.stable), "max_multiplier": point.stability.max_modulus,
            "grazing": bool(point.grazing), "kink": bool(point.kink), "residual": float(point.residual),
            "td_repeat_2T": float(np.max(np.abs(W[1] - W[0])) / scale),
            "td_halves_differ": float(np.max(np.abs(W[1, :W.shape[1] // 2] - W[1, W.shape[1] // 2:])) / scale),
            "odd_rms_ring1_hb": float(odd_rms(F)[RING_1]), "odd_rms_ring1_td": float(odd_rms(W[1])[RING_1]),
            "rms_rel_error": float(np.max(np.abs(td.alternating_rms_N - point.alternating_rms_N) / point.alternating_rms_N)),
            "peak_rel_error": float(np.max(np.abs(td.peak_N - point.peak_N) / point.peak_N))}


def run(harmonics):
    t0, w0 = time.process_time(), time.perf_counter()
    fr = fg.parameter_response("guo2014-pg-b", KEY, VALUES, SPEED, TORQUE, input_member="carrier", overrides=GEAR,
                               options=fg.SteadyOptions(harmonics=harmonics), method="sweep")
    t1, w1 = time.process_time(), time.perf_counter()
    from fmu_gearbox.physics.steady.switching import follow_period_doublings

    follow_period_doublings(fr)
    t2, w2 = time.process_time(), time.perf_counter()
    out = {"harmonics": harmonics, "bifurcations": fr.bifurcations, "notes": fr.branch_notes,
           "t_curve_cpu_s": t1 - t0, "t_curve_wall_s": w1 - w0, "t_branches_cpu_s": t2 - t1,
           "t_branches_wall_s": w2 - w1, "branches": []}
    print(f"H = {harmonics}: T curve {t1 - t0:.2f} s CPU ({w1 - w0:.2f} s wall), {len(fr.points)} points; "
          f"bifurcations {[(round(b['parameter'], 4), b['kind']) for b in fr.bifurcations]}")
    print(f"  branches {t2 - t1:.2f} s CPU ({w2 - w1:.2f} s wall); notes: {fr.branch_notes}")
    for br in fr.branches:
        info = br.settings["branch"]
        pts = br.points
        rows = []
        for b in CHECK_AT:
            p = min(pts, key=lambda q: abs(q.parameter - b))
            # stable 2T points only: the time domain from the static start cannot settle on an unstable one
            if p.stable and abs(p.parameter - b) < 0.15 and all(r["backlash_um"] != p.parameter for r in rows):
                rows.append(compare(p))
        out["branches"].append({**info, "points": len(pts), "range": [min(p.parameter for p in pts),
                                                                       max(p.parameter for p in pts)],
                                "stable_points": int(sum(p.stable for p in pts)),
                                "kink_points": int(sum(p.kink for p in pts)), "checks": rows})
        print(f"  2T branch from {info['from_parameter']}: multiplier {info['multiplier']:.4f}, {info['start']} at "
              f"{info['start_parameter']:.4g}; {len(pts)} points over {out['branches'][-1]['range']}, "
              f"{out['branches'][-1]['stable_points']} stable, {out['branches'][-1]['kink_points']} accepted on a "
              f"contact kink; {info['ended']}")
        for r in rows:
            print("    b = {backlash_um:.4f} um: |mu| {max_multiplier:.4f}{g}, TD repeats every 2T to {td_repeat_2T:.1e}, "
                  "halves differ {td_halves_differ:.3f}; odd RMS ring 1 HB {odd_rms_ring1_hb:.0f} N / TD "
                  "{odd_rms_ring1_td:.0f} N; RMS {rms_rel_error:.2%}, peak {peak_rel_error:.2%}".format(
                      g=(" grazing" if r["grazing"] else "") + (f" kink (residual {r['residual']:.1g})" if r["kink"] else ""),
                      **r))
    return out


def scan():
    rows = []
    for b in SCAN:
        W = time_domain(b).windows_N
        rows.append({"backlash_um": float(b), "odd_rms_ring1_td": float(odd_rms(W[1])[RING_1]),
                     "repeat_2T": float(np.max(np.abs(W[1] - W[0])) / np.max(np.abs(W[1])))})
    print("time domain from the static equilibrium, subharmonic content of ring-planet mesh 1 [N]:")
    print("  " + ", ".join(f"{r['backlash_um']:.2f}: {r['odd_rms_ring1_td']:.0f}" for r in rows))
    return rows


def main():
    which = [int(a) for a in sys.argv[1:]] or [8, 12]
    result = {"machine": {"platform": platform.platform(), "python": platform.python_version(),
                          "processor": platform.processor()},
              "runs": [run(h) for h in which], "time_domain_scan": scan()}
    path = Path(__file__).resolve().parent / "results" / "period_doubling.json"
    path.write_text(json.dumps(result, indent=1, default=float))
    print(f"written {path}")


if __name__ == "__main__":
    main()
