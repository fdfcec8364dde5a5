"""The steady state's peaks and minima found on the orbit, not on the grid (physics/steady/extremes.py):
against closed forms, and against long time integration on bench_steady.py's set-up."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics.steady import SteadyOptions, steady_state, time_domain_response
from fmu_gearbox.physics.steady.extremes import refine_extremes

from .test_steady_restarts import _overrides

T = 0.02      # [s]


def _grid(f, K=64):
    t = np.arange(K) * (T / K)
    return t, f(t)


def test_a_smooth_extremum_is_found_far_below_the_grids_error():
    # two columns: a shifted harmonic pair whose maximum falls between samples, and its negative
    def f(t):
        w = 2 * math.pi / T
        a = np.cos(w * t - 0.37) + 0.2 * np.sin(2 * w * t + 0.1)
        return np.column_stack([a, -a])

    t, F = _grid(f)
    fine = f(np.linspace(0.0, T, 2_000_001))
    exact_max, exact_min = fine.max(axis=0), fine.min(axis=0)
    assert np.all(F.max(axis=0) < exact_max - 1e-4)           # the grid misses it
    # from 32 samples a period of the highest harmonic (a steady state's dense series has at least
    # as many: 4 x 8 per harmonic): the default two parabolic steps leave 1.2e-7 of the amplitude,
    # three 2e-10 (the grid's error is 5e-4)
    for iterations, bound in ((None, 5e-7), (3, 1e-9)):
        peak, low = refine_extremes(f, t, F, T, iterations)
        np.testing.assert_allclose(peak, exact_max, rtol=0, atol=bound)
        np.testing.assert_allclose(low, exact_min, rtol=0, atol=bound)


def test_of_two_humps_of_nearly_one_height_the_higher_on_the_orbit_wins():
    # the grid's higher hump is not the function's: both are refined
    w = 2 * math.pi / T

    def f(t):
        return np.column_stack([np.exp(-((np.mod(t, T) - 0.25 * T) / (0.02 * T)) ** 2)
                                + 1.004 * np.exp(-((np.mod(t, T) - (0.75 * T + 0.5 * T / 64)) / (0.02 * T)) ** 2)])

    t, F = _grid(f)
    assert np.argmax(F[:, 0]) == 16                            # the grid sees the first hump higher
    peak, _ = refine_extremes(f, t, F, T)
    assert peak[0] == pytest.approx(1.004, abs=1e-9)
    assert w > 0


def test_a_plateau_or_a_kink_keeps_the_grids_value_and_never_loses_ground():
    # a clamped force (out of contact: 0) and a triangle wave with its kink between samples
    def f(t):
        s = np.sin(2 * math.pi * t / T)
        tri = 1.0 - np.abs(np.mod(t / T - 0.3, 1.0) * 2.0 - 1.0)
        return np.column_stack([np.maximum(s, 0.0), tri])

    t, F = _grid(f)
    peak, low = refine_extremes(f, t, F, T)
    assert low[0] == 0.0
    assert np.all(peak >= F.max(axis=0))
    assert np.all(low <= F.min(axis=0))
    assert peak[1] <= 1.0 + 1e-15


# bench_steady.py's set-up (test_steady_restarts._overrides with its 10 um of profile error): seed
# 000's PG-B, carrier input, a 45 % first-harmonic stiffness wave, a third of the backlash, 5 kN m: no
# contact loss at 40 and 120 Hz mesh frequency


def _error(a, b):
    """Largest difference of alternating RMS and peak, relative to b's dynamic force (at least 1 % of
    its mean): bench_steady.error."""
    scale = np.maximum(np.ravel(b.alternating_rms_N), 1e-2 * np.ravel(b.mean_N))
    return float(max(np.max(np.abs(np.ravel(a.alternating_rms_N) - np.ravel(b.alternating_rms_N)) / scale),
                     np.max(np.abs(np.ravel(a.peak_N) - np.ravel(b.peak_N)) / scale)))


@pytest.mark.parametrize("mesh_hz", [40.0, 120.0])
def test_the_harmonic_balance_matches_long_time_integration_to_its_truncation(mesh_hz):
    # With the Fourier tables read by the cubic and the peaks taken on the orbit, H = 12 and time
    # integration at 4096 steps a mesh after 200 periods (its own error ~5e-6 here: bench_steady.py)
    # agree to 3e-5 of the dynamic force; before, the grid's peaks and the tables' linear kinks left
    # 1e-4 to 5e-4 between them, and more harmonics did not help.
    common = dict(input_member="carrier", overrides=_overrides(profile_error_um=10.0))
    rpm = mesh_hz * 60.0 / 68.0
    td = time_domain_response("guo2014-pg-b", rpm, 5000.0, transient_periods=200, steps_per_mesh=4096, **common)
    hb = steady_state("guo2014-pg-b", rpm, 5000.0, options=SteadyOptions(harmonics=12), **common)
    assert _error(hb, td) < 3e-5
    # the planets are alike (sequential phasing, no carrier-rate excitation): their peaks too
    assert np.ptp(hb.peak_N, axis=1).max() < 1e-5 * hb.mean_N.max()
