"""Our harmonic balance and continuation against an independent harmonic-balance package on the
backlash oscillator (Kahraman & Singh's gear pair, oscillators.BacklashOscillator) across the
softening fold of its primary resonance.

The package is ``harmonicbalance`` 0.2.0 from PyPI (M. Rother, MIT, numpy and scipy only): the
alternating frequency-time method with any time-domain nonlinearity (``Fourier.nonlinearity``)
and its own continuation (a secant predictor and a hypersphere corrector, every solve by scipy's
``root`` with central-difference Jacobians).  It shares nothing with ours -- transforms,
Jacobians (ours are assembled from the sampled force Jacobians), Newton's method, the
pseudo-arclength bordering and the step control -- and it is the one harmonic-balance package of
the registries that takes a dead zone (``algebraic-hbm`` takes polynomial nonlinearities only).

Both evaluate the dead zone at the same instants (the package samples 4H + 1 points a period;
our basis takes that count), so both solve the same algebraic equations: each one's solutions
must satisfy the other's equations, and the two continuations must turn at the same folds.
Whether that truncation is the true orbit is the other test's question
(test_balance.py: H = 40 against scipy's DOP853).

The package's first-derivative operator is minus d/dt for its series a cos + b sin (checked
below); with a cosine forcing its solution is then the time reverse of the orbit, x(-t): its
sine coefficients are ours negated.
"""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest
from harmonicbalance.fourier import Fourier       # the test extra: pip install -e '.[test]'
from harmonicbalance.predictorcorrector import PredictorCorrectorSolver
from harmonicbalance.solvers import fouriersolve, fouriersolve_arclength

from fmu_gearbox.physics.steady.balance import HarmonicBalance
from fmu_gearbox.physics.steady.continuation import continue_branch
from fmu_gearbox.physics.steady.floquet import floquet
from fmu_gearbox.physics.steady.harmonics import Basis, harmonic_set
from fmu_gearbox.physics.steady.oscillators import BacklashOscillator

H = 16
ZETA, F_MEAN, F_ALT, B = 0.05, 0.1, 0.015, 1.0   # the teeth separate near resonance: a softening fold pair
OMEGA_HIGH, OMEGA_LOW = 1.4, 0.5
DS = 0.01                                        # the package's step (its parameters' Euclidean norm)


def _ours():
    osc = BacklashOscillator(zeta=ZETA, mean_force=F_MEAN, alternating_force=F_ALT, backlash=B)
    return osc, HarmonicBalance(osc, Basis.make(harmonic_set(H), 4 * H + 1))


def _dead_zone(x):
    return np.where(x > B, x - B, np.where(x < -B, x + B, 0.0))


def _residual(X):
    """The package's residual of x'' + 2 zeta x' + g(x) = f_m + f_a cos(omega t)."""
    forcing = Fourier(omega=X.omega, n=H)
    forcing[1] = 1.0
    return X.dt().dt() + 2.0 * ZETA * X.dt() + X.nonlinearity(_dead_zone) - F_MEAN - F_ALT * forcing


def _to_package(a, omega):
    """Our coefficients [mean, cos 1, sin 1, cos 2, ...] -> the package's series of the time reverse."""
    return Fourier.from_coeffs(np.r_[a[0], a[1::2], -a[2::2]], omega)


def _from_package(X):
    c = X.coeffs()
    a = np.empty_like(c)
    a[0], a[1::2], a[2::2] = c[0], c[1:H + 1], -c[H + 1:]
    return a


def _package_curve(max_points=400):
    """The package's continuation from the static contact at OMEGA_HIGH down past OMEGA_LOW: its
    own first solve, first arclength step and secant predictor; the loop is ours only to bound the
    number of points (its ``solve`` loops until the frequency leaves the range)."""
    X0 = Fourier(omega=OMEGA_HIGH, n=H)
    X0.coeff_dc = B + F_MEAN
    pc = PredictorCorrectorSolver(_residual, X0, OMEGA_HIGH, OMEGA_LOW, DS, method="hybr")
    with contextlib.redirect_stdout(io.StringIO()):        # its solvers print their run times
        X, sol = fouriersolve(_residual, X0, method="hybr")
        assert sol.success
        pc.solutions.append(X.copy())
        X, sol = fouriersolve_arclength(_residual, Fourier.from_coeffs(X.coeffs(), OMEGA_HIGH - 0.5 * DS),
                                        pc.solutions[-1], DS, method="hybr")
        assert sol.success
        pc.solutions.append(X.copy())
        while len(pc.solutions) < max_points and OMEGA_LOW <= X.omega <= OMEGA_HIGH:
            X, sol = fouriersolve_arclength(_residual, pc.predictor_secant_hypersphere(), pc.solutions[-1], DS,
                                            method="hybr")
            assert sol.success, f"the package's corrector failed near omega = {X.omega:.4f}"
            pc.solutions.append(X.copy())
    assert not OMEGA_LOW <= X.omega <= OMEGA_HIGH, "the package's curve did not leave the range"
    return pc.solutions


def _turns(omega, amplitude):
    """Where a curve turns back: (indices of the interior extrema of omega along it, the
    frequency at each -- the vertex of the parabola through the three points about it, omega
    against the distance along the curve in (omega, amplitude): between the points, not at one)."""
    s = np.r_[0.0, np.cumsum(np.hypot(np.diff(omega), np.diff(amplitude)))]
    idx = np.nonzero(np.diff(np.sign(np.diff(omega))))[0] + 1
    at = []
    for i in idx:
        c2, c1, c0 = np.polyfit(s[i - 1:i + 2] - s[i], omega[i - 1:i + 2], 2)
        at.append(c0 - c1 * c1 / (4.0 * c2))
    return idx, np.array(at)


@pytest.fixture(scope="module")
def curves():
    osc, hb = _ours()
    z0 = np.zeros(hb.size)
    z0[0] = (B + F_MEAN) / osc.scale[0]
    z, _, rep = hb.solve(z0, OMEGA_HIGH, max_iter=80)
    assert rep.converged
    branch = continue_branch(hb, z, OMEGA_HIGH, OMEGA_LOW, ds=0.02, ds_max=0.1)
    assert branch.stopped == ""
    return osc, hb, branch, _package_curve()


def test_the_packages_derivative_is_minus_d_dt():
    """The premise of the comparison (the sign of its sine coefficients): for x = sin(w t) the
    package's X.dt() evaluates to -w cos(w t)."""
    X = Fourier(omega=2.0, n=3)
    X[3 + 1] = 1.0                       # the first sine coefficient
    t = np.linspace(0.0, np.pi, 7)
    assert np.allclose(X(t), np.sin(2.0 * t), atol=1e-14)
    assert np.allclose(X.dt()(t), -2.0 * np.cos(2.0 * t), atol=1e-14)


def test_each_solution_satisfies_the_others_equations(curves):
    """A wrong orbit leaves a residual of the forcing's order; both solvers' tolerances are far
    below 10^-5 of it."""
    osc, hb, branch, package = curves
    ours_in_theirs = max(float(np.max(np.abs(_residual(_to_package(hb.unscale(pt.z)[:, 0], pt.p)).coeffs())))
                         for pt in branch.points)
    assert ours_in_theirs < 1e-5 * F_ALT
    theirs_in_ours = 0.0
    for X in package:
        R = hb.evaluate(hb.rescale(_from_package(X)[:, None]), X.omega, jacobian=False).R
        # ours is scaled (by scale x omega^2 per coordinate): back to the equation's own units
        R_physical = R.reshape(hb.basis.size, hb.n) * hb.residual_scale(X.omega)
        theirs_in_ours = max(theirs_in_ours, float(np.max(np.abs(R_physical))))
    assert theirs_in_ours < 1e-5 * F_ALT


def test_both_continuations_turn_at_the_same_folds(curves):
    """Down from 1.4 both curves climb the resonance, turn back at its tip (the lower fold), run
    back along the middle branch and turn again at the upper fold.  In these truncated equations
    the tip is a cluster of three turns within 0.9032-0.9041 (a dense continuation shows it; each
    curve's steps resolve it differently), so the folds compared are the lowest and the highest
    turning frequency of each curve, within 10^-3 (measured 2e-4; the fold band is 0.038 wide)."""
    osc, hb, branch, package = curves
    p = np.array([pt.p for pt in branch.points])
    amp = np.array([np.hypot(*hb.unscale(pt.z)[1:3, 0]) for pt in branch.points])
    q = np.array([X.omega for X in package])
    qa = np.array([np.hypot(X.coeffs_cos[0], X.coeffs_sin[0]) for X in package])
    idx, ours = _turns(p, amp)
    _, theirs = _turns(q, qa)
    assert len(ours) >= 2 and len(theirs) >= 2                  # the resonance bends over
    folds_ours = np.array([ours.min(), ours.max()])
    folds_theirs = np.array([theirs.min(), theirs.max()])
    assert folds_ours[1] - folds_ours[0] > 0.02                 # a band, not a wiggle
    assert np.all(np.abs(folds_ours - folds_theirs) < 1e-3), (folds_ours, folds_theirs)
    # the resonance's tip: the largest amplitude on each curve, within its sampling (0.5 %)
    assert abs(amp.max() - qa.max()) < 5e-3 * amp.max()
    # along the middle branch (from the tip's last turn to the upper fold) the orbit is unstable,
    # by a real multiplier through +1; before the tip and after the upper fold it is stable
    mid = 0.5 * (folds_ours[0] + folds_ours[1])
    i_tip = idx[ours < mid][-1]
    i_up = idx[-1]
    verdicts = [floquet(pt.lin.Jx, pt.lin.Jv, osc.period(pt.p)) for pt in branch.points]
    middle = verdicts[i_tip + 2:i_up - 1]
    assert middle and not any(v.stable for v in middle) and {v.kind for v in middle} == {"fold"}
    assert all(v.stable for v in verdicts[:idx[0] - 1]) and all(v.stable for v in verdicts[i_up + 2:])
