"""The stiffness and TE tables' interpolation (gm_internal.h gm_table; its twin reference._lookup): a
table sampled from a trigonometric series -- a Fourier wave, a profile error without tip relief -- is
read by the cubic through its four nearest samples, every other table linearly (docs/dynamics.md
"Tables")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator, reference
from fmu_gearbox.physics.dynamics import layout as L

from .dynamics_helpers import gearset

M = 1024     # GM_TABLE_SAMPLES


def _series(h, phase=0.3):
    i = np.arange(M)
    return np.cos(2 * math.pi * h * i / M + phase), lambda tau: np.cos(2 * math.pi * h * tau + phase)


@pytest.mark.parametrize("h", [1, 5, 40])
def test_the_cubic_reads_a_sampled_harmonic_within_its_error_bound(h):
    # Hermite with central-difference slopes: each slope is off by (2 pi h / m)^3 / 6 (per sample
    # spacing, unit amplitude) and weighs at most w (1 - w) <= 1/4 between them; the Hermite
    # interpolant's own error is at most (2 pi h / m)^4 / 384.  The linear one's is (2 pi h / m)^2 / 8.
    table, exact = _series(h)
    tau = np.random.default_rng(h).uniform(-2.0, 3.0, 20000)
    x = 2 * math.pi * h / M
    cubic = np.max(np.abs(reference._lookup(table, tau, cubic=True) - exact(tau)))
    linear = np.max(np.abs(reference._lookup(table, tau) - exact(tau)))
    assert cubic <= 1.02 * (x ** 3 / 24 + x ** 4 / 384)
    assert linear >= 0.9 * x ** 2 / 8                    # the roughness the cubic removes
    # on the samples both are the table
    np.testing.assert_allclose(reference._lookup(table, np.arange(M) / M, cubic=True), table, atol=1e-15)


@pytest.mark.parametrize("cubic", [False, True])
def test_the_slope_is_the_interpolants_derivative(cubic):
    table, _ = _series(3)
    tau = np.random.default_rng(0).uniform(0.0, 1.0, 500)
    eps = 1e-7
    fd = (reference._lookup(table, tau + eps, cubic) - reference._lookup(table, tau - eps, cubic)) / (2 * eps)
    np.testing.assert_allclose(reference._lookup_slope(table, tau, cubic), fd, rtol=0, atol=2e-6 * 2 * math.pi * 3)


def test_the_cubic_has_no_kink_at_the_samples_the_linear_one_has():
    # across a sample the linear interpolant's slope jumps by about f'' / m; the cubic's is continuous
    table, _ = _series(1)
    nodes = np.arange(1, M, 37) / M
    eps = 1e-12
    jump = {c: np.max(np.abs(reference._lookup_slope(table, nodes + eps, c)
                             - reference._lookup_slope(table, nodes - eps, c))) for c in (False, True)}
    assert jump[False] >= 0.5 * (2 * math.pi) ** 2 / M * 0.5
    assert jump[True] <= 1e-6 * jump[False]


def _bits(**overrides):
    sim = Simulator(gearset("peng2022-loop", **overrides), SimulationOptions(speed_rpm=3000.0, output_torque_Nm=200.0))
    return int(sim.data.P[L.P_CUBIC])


def test_only_tables_sampled_from_a_series_are_read_by_the_cubic():
    sun = (1 << L.K_SUN) | (1 << L.K_SUN_BACK)
    ring = (1 << L.K_RING) | (1 << L.K_RING_BACK)
    e_sun, e_ring = 1 << (L.N_K + L.E_SUN), 1 << (L.N_K + L.E_RING)
    assert _bits() == 0                                   # the preset's stepped waves, no profile error
    assert _bits(mesh__sun_planet__model="fourier", mesh__sun_planet__fourier_cos=[0.2]) == sun
    assert _bits(mesh__ring_planet__model="fourier", mesh__ring_planet__fourier_sin=[0.1]) == ring
    assert _bits(mesh__sun_planet__profile_error_um=[2.0]) == e_sun
    # tip relief's kinks are the model's: that table stays linear
    assert _bits(mesh__ring_planet__profile_error_um=[2.0], mesh__ring_planet__tip_relief_um=5.0,
                 mesh__ring_planet__tip_relief_length_mm=1.0) == 0
    assert _bits(mesh__sun_planet__model="trapezoidal", mesh__ring_planet__profile_error_um=[1.0]) == e_ring


def test_the_kernel_reads_the_tables_as_the_twin_does(monkeypatch):
    gs = gearset("peng2022-loop", mesh__sun_planet__model="fourier", mesh__sun_planet__fourier_cos=[0.3, 0.05],
                 mesh__ring_planet__model="fourier", mesh__ring_planet__fourier_sin=[0.2],
                 mesh__sun_planet__profile_error_um=[5.0, 1.0], mesh__ring_planet__profile_error_um=[3.0])
    sim = Simulator(gs, SimulationOptions(speed_rpm=3000.0, output_torque_Nm=200.0, integrator="rk4"))
    model, nq = sim.model, sim.n_q
    start = model.get_state()
    rng = np.random.default_rng(4)
    U = sim.default_inputs
    worst, worst_linear = 0.0, 0.0
    for _ in range(6):
        s = start.copy()
        # spins moved by a fraction of a table sample: the clocks fall between samples
        s[1:1 + nq] += 1e-6 * rng.standard_normal(nq)
        s[1 + 2:1 + nq:3] += rng.uniform(-0.05, 0.05, nq // 3)
        model.set_state(s)
        a_c = model.row_now(U)[1 + 2 * nq:1 + 3 * nq]
        q, v, tref = s[1:1 + nq], s[1 + nq:1 + 2 * nq], s[1 + 2 * nq:1 + 2 * nq + 3]
        a_t, _ = reference.evaluate(q, v, tref, U, sim.data)
        with monkeypatch.context() as mp:
            mp.setattr(reference, "_cubic", lambda P, row, te=False: False)
            a_lin, _ = reference.evaluate(q, v, tref, U, sim.data)
        scale = np.max(np.abs(a_t))
        worst = max(worst, float(np.max(np.abs(a_c - a_t)) / scale))
        worst_linear = max(worst_linear, float(np.max(np.abs(a_c - a_lin)) / scale))
    assert worst < 1e-11
    assert worst_linear > 1e3 * max(worst, 1e-16)       # the kernel does read the cubic
