"""Saltation on the 3-D model at contact loss and at crossings of several planets at once
(docs/steady-state.md, "On the 3-D model and the flexible housing").

Set-up: tests/steady/test_steady_three_d.py's 3-planet set (planets meshing in phase) at 100 N m
with a 45 % first harmonic of mesh stiffness, 14000 rpm (3230 Hz): the sun flanks lose contact
for 15 % of the period -- through the clamp (force k c + c_m w reaching 0 with c > 0), then,
inside the clamped stretch, the compression c crosses 0, where the 3-D tilting moment switches
off (it acts while c > 0) -- and all three planets' flanks cross together.  (That switch was the
old line spring's; under its partial face contact the 3-D law has none: the last test.)

Truths: the compiled planar stepper's and a fine RK4 integration's finite-difference transition
over one sample interval (central differences, steps far below the crossing's shift by the
perturbation) -- neither sees the saltation code.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from fmu_gearbox.physics.steady import SteadyOptions, steady_state
from fmu_gearbox.physics.steady import saltation as S

from ..physics.test_dynamics3d import three_d_doc
from .test_saltation_gear import _stepper_transition

RPM, TORQUE_NM = 14000.0, 100.0
WAVE = {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
        for k, v in (("model", "fourier"), ("fourier_cos", [0.45]))}


def _solve(harmonics, three_d):
    s = steady_state(three_d_doc(3, 15.0), RPM, TORQUE_NM, fixed_member="ring", overrides=WAVE,
                     options=SteadyOptions(harmonics=harmonics), three_d=three_d)
    assert s.converged and s.loss_fraction.max() > 0.05
    return s


def _setup(s):
    g, X, p = s._system, s.coefficients, s.speed_rpm
    T = g.period(p)
    N = 8 * int(s.harmonic_indices[-1]) + 8
    orbit = S.fourier_orbit(s.harmonic_indices, X, T)
    t = np.arange(N) * (T / N)
    x, v = orbit(t)
    D = np.r_[g.scale, g.scale * 2.0 * np.pi / T]
    return g, p, T, N, orbit, t, x, v, D


def _propagator(g, p, orbit, t, k, dt, found):
    """Frozen Jacobians at the middle of each side of the crossing (at the group's mean place),
    with and without the group's saltations between."""
    n = g.n_dof
    th = float(np.mean([j.theta for j in found]))
    mids = np.array([t[k] + 0.5 * th * dt, t[k] + 0.5 * (1.0 + th) * dt])
    xm, vm = orbit(mids)
    _, Jx, Jv = g.jacobians(mids, xm, vm, p, central=False)
    A = [np.block([[np.zeros((n, n)), np.eye(n)], [Jx[i], Jv[i]]]) for i in range(2)]
    Sm = np.eye(2 * n)
    Sm[n:, :n] = sum(j.L for j in found)
    before, after = expm(A[0] * th * dt), expm(A[1] * (1.0 - th) * dt)
    return after @ Sm @ before, after @ before


def _rel(M, Phi, D):
    scaled = lambda A: (A * D[None, :]) / D[:, None]           # noqa: E731
    return np.linalg.norm(scaled(M) - scaled(Phi)) / np.linalg.norm(scaled(Phi))


def test_in_phase_planets_crossing_together_each_get_their_own_jump():
    """Planar model: the three planets' sun flanks re-enter at the same instant.  The states
    beside a crossing straddle all three surfaces, so each crossing's acceleration jump taken
    along the orbit is the sum of the three; each element's own jump (its surface crossed alone,
    saltation._separate_simultaneous) gives the saltations sum_i da_i grad(c_i)^T / c_i'.
    Against the compiled stepper over the sample interval holding the re-entry: measured 0.6 %
    off, the summed jumps 11 %, no saltation 7.6 %."""
    s = _solve(6, three_d=False)
    g, p, T, N, orbit, t, x, v, D = _setup(s)
    dt = T / N
    C = S.gear_compressions(g, t, x, v, p)
    surface, _ = S.crossings(g.contact_state(t, x, v, p), C)
    comp = lambda tt, xx, vv: S.gear_compressions(g, tt, xx, vv, p)          # noqa: E731
    acc = lambda tt, xx, vv: g.forces(tt, xx, vv, p)                         # noqa: E731
    # a re-entry (c rising through 0) of all three planets' flanks in one interval
    k = next(kk for kk, j in surface if C[kk, j] < 0.0)
    group = [(kk, j) for kk, j in surface if kk == k]
    assert len(group) == g.n_planets
    found = S.jumps(orbit, acc, comp, g.fd_relative_step * g.scale, t, T, group, C)
    thetas = [jp.theta for jp in found]
    assert np.ptp(thetas) < 1e-6 and 0.05 < thetas[0] < 0.999
    # each element's L has rank one, the group's sum rank N (the summed jumps: rank one)
    assert np.linalg.matrix_rank(sum(jp.L for jp in found), tol=1e-6 * np.abs(found[0].L).max()) == g.n_planets
    Phi = _stepper_transition(g, x[k], v[k], p, t[k], dt, D, rel=1e-4, steps=5000)
    with_s, without = _propagator(g, p, orbit, t, k, dt, found)
    err_with, err_without = _rel(with_s, Phi, D), _rel(without, Phi, D)
    assert err_with < 0.02, (err_with, err_without)
    assert err_without > 4.0 * err_with, (err_with, err_without)


def _rk4_transition(g, p, x0, v0, t0, dur, D, rel=1e-4, steps=4000):
    """Central differences of a fixed-step RK4 integration of the model's accelerations
    (GearSystem.forces, all 4 n perturbed states in one batch): the 3-D model has no compiled
    stepper here."""
    n = g.n_dof
    X = np.repeat(x0[None, :], 4 * n, axis=0)
    V = np.repeat(v0[None, :], 4 * n, axis=0)
    for i in range(2 * n):
        for r, sign in enumerate((1.0, -1.0)):
            (X if i < n else V)[2 * i + r, i % n] += sign * rel * D[i]
    h, tt = dur / steps, t0

    def f(tq, xq, vq):
        return vq, g.forces(np.full(len(xq), tq), xq, vq, p)

    for _ in range(steps):
        k1 = f(tt, X, V)
        k2 = f(tt + h / 2, X + h / 2 * k1[0], V + h / 2 * k1[1])
        k3 = f(tt + h / 2, X + h / 2 * k2[0], V + h / 2 * k2[1])
        k4 = f(tt + h, X + h * k3[0], V + h * k3[1])
        X = X + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        V = V + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        tt += h
    Y = np.hstack([X, V])
    return (Y[0::2] - Y[1::2]).T / (2.0 * rel * D[None, :])


def test_no_tilting_moment_switch_under_the_distributed_face_law():
    """3-D model (H = 12).  Under the old line spring the tilting moment acted while the centre
    compression c > 0, so it switched off where c crossed 0 inside a clamped stretch, and the flanks
    carried compression-sign columns with their saltations (this test measured them: the propagator
    4.2 % off with them, 61 % without).  Changed with the line spring's partial face contact
    (docs/three-d-dynamics.md "Partial face contact"): the law k/(2a) <c + th s>_+ is continuous with
    its Jacobian as c crosses 0 (and +-|th| a), so there is no switch to locate: the flanks carry
    only the force columns, and at this set-up the sun flanks no longer lose
    contact (the distributed law holds the tilted face on at its leading end)."""
    s = steady_state(three_d_doc(3, 15.0), RPM, TORQUE_NM, fixed_member="ring", overrides=WAVE,
                     options=SteadyOptions(harmonics=12), three_d=True)
    assert s.converged
    g, p, T, N, orbit, t, x, v, D = _setup(s)
    state = S.gear_contact(g, t, x, v, p)
    assert state.shape[1] == 4 * g.n_planets                 # no compression-sign columns
    assert s.loss_fraction.max() == 0.0
