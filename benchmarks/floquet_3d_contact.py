"""The sampled Floquet analysis of the 3-D model at contact loss against the time domain
(docs/steady-state.md, "On the 3-D model and the flexible housing": the 3-D contact-loss set).

The set: tests/steady/test_steady_three_d.py's helical 3-D set (3 planets, 15 deg helix, ring held,
sun input) at 100 N m with a 45 % first harmonic of mesh stiffness.  At each speed:

- ``diagnose``: the largest multiplier of the balance at H = 6 (default samples), the same orbit's
  monodromy from
  Jacobians at 2x / 4x / 8x the samples (the orbit unchanged: the monodromy's sampling alone), the
  balance at 4x the samples (orbit and monodromy), and at H = 12;
- ``timedomain``: two Simulator runs from the orbit (512 steps a mesh), one displaced by 1e-3 of
  the coordinates' scale; their separation's rate per period (log-linear fit over periods 30-K,
  and over the second half), and the separation at the end (in the coordinates' scales).

    .venv/bin/python benchmarks/floquet_3d_contact.py diagnose 14000 [more rpm]
    .venv/bin/python benchmarks/floquet_3d_contact.py timedomain 14000 [more rpm]
    .venv/bin/python benchmarks/floquet_3d_contact.py validate 14000 [more rpm]   # ~15 s a speed
    .venv/bin/python benchmarks/floquet_3d_contact.py planar 14000     # the planar model, the same way

``validate``: the default analysis, its monodromy from 4 x the samples and H = 12 against the
resolved time domain (TD_STEPS steps a mesh, TD_EPS displacement): at 512 steps a mesh the
crossings' shift by the displacement is below a step and the separation rate misses the
saltations (14000 rpm: 1.0028 / 1.0024 at 512 / 1024 steps, 1.0152-1.0164 at 4096 / 16384).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmu_gearbox.physics.steady import SteadyOptions, perturbation_growth, steady_state  # noqa: E402
from fmu_gearbox.physics.steady.checks import separation_rate  # noqa: E402
from fmu_gearbox.physics.steady import api, saltation  # noqa: E402
from fmu_gearbox.physics.steady.api import Problem  # noqa: E402
from tests.physics.test_dynamics3d import three_d_doc  # noqa: E402

TORQUE_NM = 100.0
WAVE = {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
        for k, v in (("model", "fourier"), ("fourier_cos", [0.45]))}


def solve(rpm, harmonics=6, samples=None, three_d=True):
    return steady_state(three_d_doc(3, 15.0), rpm, TORQUE_NM, fixed_member="ring", overrides=WAVE,
                        options=SteadyOptions(harmonics=harmonics, samples=samples), three_d=three_d)


def refined(s, factor):
    """The largest multiplier of s's orbit (its coefficients) with the monodromy's Jacobians at
    factor x its samples: a Problem of that many samples judging the same Fourier series."""
    g = s._system
    N = factor * (8 * int(s.harmonic_indices[-1]) + 8)
    prob = Problem.__new__(Problem)
    prob.options = SteadyOptions(harmonics=int(s.harmonic_indices[-1]), samples=N)
    prob.system = g
    from fmu_gearbox.physics.steady.harmonics import Basis
    prob.basis = Basis.make(s.harmonic_indices, N)

    class _HB:
        fresh_jacobians = None
    prob.hb = _HB()
    return prob._sampled_floquet(g, s.coefficients, None, s.speed_rpm).max_modulus




def diagnose(rpm):
    t0 = time.process_time()
    s = solve(rpm)
    loss = float(np.max(s.loss_fraction))
    row = {"rpm": rpm, "loss": loss, "grazing": s.grazing, "H6": s.stability.max_modulus}
    for f in (2, 4, 8):
        row[f"H6_mono{f}x"] = refined(s, f)
    row["H6_N4x"] = solve(rpm, samples=4 * (8 * 6 + 8)).stability.max_modulus
    s12 = solve(rpm, harmonics=12)
    row["H12"] = s12.stability.max_modulus
    row["H12_mono4x"] = refined(s12, 4)
    row["planar_H6"] = solve(rpm, three_d=False).stability.max_modulus
    row["cpu_s"] = time.process_time() - t0
    print(row, flush=True)


def timedomain(rpm, periods=400, steps=512, eps=1e-3, quiet=False, three_d=True):
    s = solve(rpm, harmonics=12, three_d=three_d)
    t0, w0 = time.process_time(), time.perf_counter()
    rate, gap = perturbation_growth(s, eps=eps, periods=periods, steps_per_mesh=steps, fit=(30, None), seed=1)
    late = separation_rate(gap, (periods // 2, None))
    if quiet:
        return rate, late, float(gap[-1]), time.process_time() - t0
    print({"rpm": rpm, "td_rate": rate, "td_rate_late": late, "gap_end": float(gap[-1]), "H12": s.stability.max_modulus,
           "loss": float(np.max(s.loss_fraction)), "cpu_s": time.process_time() - t0,
           "wall_s": time.perf_counter() - w0}, flush=True)


TD_STEPS = 16384         # a mesh period: the crossings' shift by the displacement (~1e-7 s) is many steps
TD_EPS = 1e-3           # of the coordinates' scale: the separation stays within ~0.1 of it over TD_PERIODS
TD_PERIODS = 250


def validate(rpm):
    """The default analysis (H = 6, 56 samples), its monodromy from 4 x the samples, H = 12, and
    the resolved time domain (TD_STEPS a mesh, fitted over periods 50-TD_PERIODS and the second
    half), with the process time of each analysis."""
    c0 = time.process_time()
    s = solve(rpm)
    c_default = time.process_time() - c0
    row = {"rpm": rpm, "f_m_Hz": round(s.mesh_frequency_Hz, 1), "loss": round(float(np.max(s.loss_fraction)), 4),
           "grazing": s.grazing, "default": round(s.stability.max_modulus, 5), "default_cpu_s": round(c_default, 3)}
    c0 = time.process_time()
    row["mono4x"] = round(refined(s, 4), 5)
    row["mono4x_cpu_s"] = round(time.process_time() - c0, 3)
    row["H12"] = round(solve(rpm, harmonics=12).stability.max_modulus, 5)
    rate, late, gap, cpu = timedomain(rpm, periods=TD_PERIODS, steps=TD_STEPS, eps=TD_EPS, quiet=True)
    row.update({"td_rate": round(rate, 5), "td_rate_late": round(late, 5), "td_gap_end": round(gap, 6),
                "td_cpu_s": round(cpu, 1)})
    print(row, flush=True)


def planar(rpm):
    """The planar model at the same point: the default analysis against the resolved time domain."""
    s = solve(rpm, three_d=False)
    rate, late, gap, cpu = timedomain(rpm, periods=TD_PERIODS, steps=TD_STEPS, eps=TD_EPS, quiet=True, three_d=False)
    print({"rpm": rpm, "planar_default": round(s.stability.max_modulus, 5), "loss": round(float(np.max(s.loss_fraction)), 4),
           "td_rate": round(rate, 5), "td_rate_late": round(late, 5), "td_cpu_s": round(cpu, 1)}, flush=True)


if __name__ == "__main__":
    what, rpms = sys.argv[1], [float(a) for a in sys.argv[2:]]
    for r in rpms:
        {"diagnose": diagnose, "timedomain": timedomain, "validate": validate, "planar": planar}[what](r)
