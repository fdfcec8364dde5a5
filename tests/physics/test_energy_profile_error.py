"""The profile error's work in the power balance (docs/dynamics.md "Energy"; gm_kernel.c, the profile
error's power; gm_summary.c and results.py profile_error_step_correction).  A flank's potential
1/2 k (delta - e - b)^2 depends on the mesh clock through the static TE e(tau) as well as through k(tau);
the law takes e as prescribed (no reaction on the spins), so its rate does work from outside the
equations, -F_k e' on flank A, +F_k e' on flank B (F_k the flank's spring force), which the external power
now holds; the balance integrates it by the step's exact form -/+ 1/2 (F_k0 + F_k1) (e1 - e0) (the
sampled slope of the piecewise-linear table aliases into a trapezoid).  Before, the balance missed it at
every step (peng2022-loop at 3000 rpm, 200 N m: -1.6e-4 at 64 and -2.0e-4 at 512 steps per mesh with
10 um, -4.7 % with 100 um).  Checked on 0.01 s runs: with profile errors and no contact loss the balance
falls as h^2 with the step (measured 3.5e-7, 1.0e-7, 3.0e-8 at 120, 240, 480 steps per mesh: 3.4, 3.5
per halving; `fmu-gearbox simulate` over 0.05 s: 4.0, 4.0); with contact loss (62 % separation) it falls
too (1.5e-4 at 60, 6.5e-7 at 480); the control takes the error's work out again (computed here from the
rows alone) and finds the old miss (5e-4, 5e-3), which does not fall."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics import layout as L
from fmu_gearbox.physics.dynamics.reference import _cubic, _lookup
from fmu_gearbox.physics.params import load_gearset


def _run(amplitude_um, steps_per_mesh, duration_s=0.01):
    gs = load_gearset("peng2022-loop", overrides={"mesh.sun_planet.profile_error_um": [amplitude_um, 0.3 * amplitude_um],
                                                  "mesh.ring_planet.profile_error_um": [0.5 * amplitude_um]})
    sim = Simulator(gs, SimulationOptions(speed_rpm=3000.0, output_torque_Nm=200.0, steps_per_mesh=steps_per_mesh))
    sim.run(duration_s)
    return sim.result()


def _profile_error_work(res):
    """The error's work over the kept rows [J] by the per-step form, from the rows alone (planar flanks:
    F_k = k c for c > 0)."""
    d = res.sim.data
    P, PL, KT, ET = d.P, d.PL, d.KT, d.ET
    q = res.r["q"]
    clocks = (P[L.P_ZS] * (q[:, 8] - q[:, 2]) / (2 * math.pi), -P[L.P_ZR] * (q[:, 5] - q[:, 2]) / (2 * math.pi))
    total = 0.0
    for tau, flanks, e_row, e_col in zip(clocks, res.compressions(), (L.E_SUN, L.E_RING), (L.L_GS, L.L_GR)):
        e = _lookup(ET[e_row], tau[:, None] - PL[None, :, e_col], _cubic(P, e_row, te=True))   # both flanks: the drive flank's clock
        for (comp, k_row, k_col), sign in zip(flanks, (-1.0, 1.0)):
            if comp is None:
                continue
            force = _lookup(KT[k_row], tau[:, None] - PL[None, :, k_col], _cubic(P, k_row)) * np.maximum(comp, 0.0)
            if k_row in (L.K_SUN_BACK, L.K_RING_BACK):
                force = force * P[L.P_KB_S if k_row == L.K_SUN_BACK else L.P_KB_R]
            total += sign * np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(e, axis=0))
    return total


def test_without_contact_loss_the_balance_falls_as_h2():
    errors = []
    for steps in (120, 240, 480):   # below about 100 the stability bound sets the step
        res = _run(3.0, steps)
        assert res.contact()["separation_fraction"] == 0.0
        errors.append(abs(res.power_balance()["power_balance_error"]))
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(2.8 < r < 6.0 for r in ratios), (errors, ratios)   # h^2: 4 per halving (measured 3.4, 3.5)


def test_with_contact_loss_the_balance_falls_too():
    coarse, fine = _run(10.0, 60), _run(10.0, 480)
    assert fine.contact()["separation_fraction"] > 0.3
    e_coarse, e_fine = (abs(r.power_balance()["power_balance_error"]) for r in (coarse, fine))
    assert e_fine < e_coarse / 30.0, (e_coarse, e_fine)   # measured 1.5e-4 -> 6.5e-7 (h^2: 64x)


@pytest.mark.parametrize("steps", [60, 240])
def test_without_the_errors_work_the_balance_misses_it(steps):
    """Control: the balance as it was (the error's work, computed from the rows, taken out again) misses
    by far more than the balance with it, and does not fall with the step."""
    res = _run(3.0, steps)
    pb = res.power_balance()
    without = pb["power_balance_error"] - _profile_error_work(res) / pb["input_work_J"]
    assert abs(without) > 30.0 * abs(pb["power_balance_error"]), (without, pb["power_balance_error"])
    assert abs(without) > 1e-4, without   # the miss of the record before (measured 5.1e-4 here)
