"""Subharmonic orbits (SteadyOptions.subharmonic) and branch switching at a period doubling
(branching.py, switching.py; docs/steady-state.md "Subharmonic orbits").

- the k-th power rule: a T-periodic orbit is a k T-periodic one, its statistics the same and its
  multipliers over k T the k-th powers of those over T (the oscillator exactly, the gear through
  the API);
- a parametrically excited Duffing oscillator (a stiffness wave at Omega, the damped Mathieu
  equation's first tongue near Omega = 2): the 2T branch starts where the T branch's multiplier
  crosses -1 (found by bisection on the T orbit's own multipliers) and agrees with a tight DOP853
  integration, which repeats every 2T and not every T;
- the gear's period-doubling band in the ring-planet backlash (docs: 6.4-4.3 um at 341 Hz): the
  2T orbit against the Simulator from the static equilibrium, which settles on an orbit that
  repeats every 2T and not every T;
- the CLI's --subharmonic refusals (one line naming the option, exit 2).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fmu_gearbox as fg
from fmu_gearbox.cli.main import main
from fmu_gearbox.physics.steady import branching as B
from fmu_gearbox.physics.steady.balance import HarmonicBalance
from fmu_gearbox.physics.steady.continuation import continue_branch
from fmu_gearbox.physics.steady.floquet import floquet
from fmu_gearbox.physics.steady.harmonics import Basis, harmonic_set
from fmu_gearbox.physics.steady.oscillators import ParametricDuffingOscillator
from fmu_gearbox.physics.steady.system import Subharmonic

H, N = 8, 72          # the oscillator's harmonics and samples per T
LO, HI = 1.6, 2.6     # its forcing frequency range [rad/s]
STEP = 0.02           # the T branch's largest continuation step in Omega


def _pair(k=2):
    osc = ParametricDuffingOscillator()
    hb1 = HarmonicBalance(osc, Basis.make(harmonic_set(H), N))
    hbk = HarmonicBalance(Subharmonic(osc, k), Basis.make(harmonic_set(H, subharmonic=k), k * N))
    return osc, hb1, hbk


def _multipliers(hb, z, p, period):
    lin = hb.evaluate(z, p, jacobian="samples")
    return floquet(lin.Jx, lin.Jv, period)


def test_the_subharmonic_basis_holds_the_T_basis_at_k_times_its_indices():
    assert list(harmonic_set(3, subharmonic=2)) == list(range(7))
    base = harmonic_set(2, periods=5, sidebands=1)
    k3 = harmonic_set(2, periods=5, sidebands=1, subharmonic=3)
    assert set(3 * base) <= set(k3) and k3[-1] == 3 * base[-1]
    # each index's neighbours at 1 / (3 T) join it, nothing beyond
    assert set(k3) == {3 * m + r for m in base for r in (-2, -1, 0, 1, 2) if 0 <= 3 * m + r <= 3 * base[-1]}
    with pytest.raises(fg.ParameterError, match="subharmonic"):
        harmonic_set(3, subharmonic=0)
    with pytest.raises(fg.ParameterError, match="subharmonic"):
        fg.SteadyOptions(subharmonic=2.0).check()


@pytest.mark.parametrize("k", [2, 3])
def test_a_T_orbit_solves_the_kT_balance_with_its_multipliers_to_the_kth_power(k):
    osc, hb1, hbk = _pair(k)
    p = 2.4                                   # outside the tongue: the T orbit is stable
    z1, _, rep = hb1.solve(np.zeros(hb1.size), p)
    assert rep.converged
    zk0 = hbk.rescale(B.embed(hb1.unscale(z1), hb1.basis, hbk.basis, k))
    # the embedded orbit is a solution as it stands (its residual at the same instants is T's)
    assert np.max(np.abs(hbk.evaluate(zk0, p, jacobian=False).R)) < 1e-10
    zk, _, rep = hbk.solve(zk0 + 1e-3 * np.random.default_rng(0).normal(size=zk0.size), p)
    assert rep.converged and B.odd_fraction(zk, hbk, k) < 1e-9
    x1 = hb1.basis.evaluate(hb1.unscale(z1), np.arange(64) / 64)
    xk = hbk.basis.evaluate(hbk.unscale(zk), np.arange(64 * k) / (64 * k))
    assert np.max(np.abs(np.tile(x1, (k, 1)) - xk)) < 1e-10 * np.max(np.abs(x1))
    m1 = _multipliers(hb1, z1, p, osc.period(p)).multipliers
    mk = _multipliers(hbk, zk, p, k * osc.period(p)).multipliers
    assert np.allclose(np.sort_complex(mk), np.sort_complex(m1 ** k), atol=1e-9)


def test_the_gear_kT_orbit_has_the_T_statistics_and_the_squared_multipliers():
    ov = {"carrier.bearing_to": "housing", "mesh.sun_planet.model": "fourier", "mesh.ring_planet.model": "fourier",
          "mesh.sun_planet.fourier_cos": [0.3], "mesh.ring_planet.fourier_cos": [0.3]}
    args = ("guo2014-pg-b", 200.0, 5000.0)
    a = fg.steady_state(*args, input_member="carrier", overrides=ov, options=fg.SteadyOptions(harmonics=4))
    b = fg.steady_state(*args, input_member="carrier", overrides=ov,
                        options=fg.SteadyOptions(harmonics=4, subharmonic=2))
    assert (b.periods, b.period_s) == (2 * a.periods, pytest.approx(2 * a.period_s, rel=1e-15))
    assert b.to_dict()["mesh_periods"] == 2 and b.time_series(64)["t"][-1] > a.period_s
    for name in ("mean_N", "alternating_rms_N", "peak_N", "min_N"):
        ref = getattr(a, name)
        assert np.max(np.abs(getattr(b, name) - ref)) <= 1e-9 * np.max(np.abs(ref)), name
    # the monodromy over 2T from groups of samples (floquet.groups): the squares to the grouping's
    # accuracy (docs: 6e-6 of the largest against the integrator), the largest to 1e-6
    assert b.stability.max_modulus == pytest.approx(a.stability.max_modulus ** 2, rel=1e-6)
    sq = a.stability.multipliers ** 2
    assert max(np.min(np.abs(sq - m)) for m in b.stability.multipliers) < 1e-3


@pytest.fixture(scope="module")
def oscillator_branches():
    osc, hb1, hb2 = _pair(2)
    z, _, _ = hb1.solve(np.zeros(hb1.size), LO)
    branch = continue_branch(hb1, z, LO, HI, ds=STEP, ds_max=0.5, max_dp=STEP, p_scale=HI - LO)
    stable = [_multipliers(hb1, pt.z, pt.p, osc.period(pt.p)).stable for pt in branch.points]
    i = next(j for j in range(1, len(stable)) if stable[j - 1] and not stable[j])
    return osc, hb1, hb2, branch, i


def _most_negative(hb, z, p, period):
    mu = _multipliers(hb, z, p, period).multipliers
    return float(np.min(mu.real[np.abs(mu.imag) < 1e-9]))


def test_the_oscillator_2T_branch_is_born_where_the_multiplier_crosses_minus_one(oscillator_branches):
    osc, hb1, hb2, branch, i = oscillator_branches
    before, after = branch.points[i - 1], branch.points[i]
    assert _multipliers(hb1, after.z, after.p, osc.period(after.p)).kind == "period-doubling"
    # where the T orbit's multiplier is -1: bisection on the T orbits between the two points
    a, b, za = before.p, after.p, before.z
    for _ in range(30):
        m = 0.5 * (a + b)
        zm, _, _ = hb1.solve(za, m)
        if _most_negative(hb1, zm, m, osc.period(m)) > -1.0:
            a, za = m, zm
        else:
            b = m
    crossing = 0.5 * (a + b)
    z_T = hb2.rescale(B.embed(hb1.unscale(after.z), hb1.basis, hb2.basis))
    w, mu = B.doubling_direction(hb1, after.z, after.p, hb2)
    assert mu.real < -1.0 and abs(mu.imag) == 0.0
    start, tried = B.start_subharmonic(hb2, z_T, after.p, w, p_scale=HI - LO)
    assert start is not None and B.odd_fraction(start.z, hb2) > 0.5
    assert tried[0][2].startswith("odd share")    # the smallest displacements fell back onto the T orbit
    got = B.follow(hb2, start, LO, HI, 1.0, points=50, max_points=40, ds_max=0.5)
    pts = [(start.p, start.z)] + [(pt.p, pt.z) for pt in got.points[1:]]
    amp = [float(np.linalg.norm(B.odd_part(z, hb2))) for _, z in pts]
    assert np.all(np.diff(amp) > 0) and np.all(np.diff([p for p, _ in pts]) > 0)   # growing past the doubling
    # where its squared amplitude (linear in Omega at a period doubling) extrapolates to 0: the crossing,
    # within a tenth of the T branch's step (it is 1e-3 of it)
    (p1, a1), (p2, a2) = (pts[2][0], amp[2]), (pts[3][0], amp[3])
    assert abs(p2 - a2 ** 2 * (p2 - p1) / (a2 ** 2 - a1 ** 2) - crossing) < 0.1 * STEP
    assert after.p - STEP <= crossing <= after.p
    # followed back from a point further on, the branch rejoins the T orbit at the crossing
    pt = got.points[12]
    back = B.follow(hb2, B.Start(pt.z, pt.p, pt.lin, "a branch point"), LO, HI, -1.0, points=50, max_points=200,
                    ds_max=0.5, away=False)
    assert back.ended.startswith("rejoins a T orbit at ")
    assert abs(float(back.ended.split(" at ")[1]) - crossing) < 0.1 * STEP


def test_the_oscillator_2T_orbit_against_tight_integration(oscillator_branches):
    osc, hb1, hb2, branch, i = oscillator_branches
    after = branch.points[i]
    z_T = hb2.rescale(B.embed(hb1.unscale(after.z), hb1.basis, hb2.basis))
    w, _ = B.doubling_direction(hb1, after.z, after.p, hb2)
    start, _ = B.start_subharmonic(hb2, z_T, after.p, w, p_scale=HI - LO)
    got = B.follow(hb2, start, LO, HI, 1.0, points=50, max_points=60, ds_max=0.5)
    pt = min(got.points[1:], key=lambda q: abs(q.p - 2.0))
    p, X, T = pt.p, hb2.unscale(pt.z), osc.period(pt.p)
    assert _multipliers(hb2, pt.z, p, 2 * T).stable
    # from the (unstable) T orbit at p, displaced: the integration leaves it for the 2T orbit
    zT1, _, _ = hb1.solve(after.z, p)
    x0 = float(hb1.basis.evaluate(hb1.unscale(zT1), np.array([0.0]))[0, 0])

    def rhs(t, y):      # the oscillator's equation written out (its class docstring), not its forces()
        c = np.cos(p * t)
        return [y[1], osc.force * c - 2 * osc.zeta * y[1] - (1 + osc.eps * c) * y[0] - osc.alpha * y[0] ** 3]

    periods = 150
    sol = solve_ivp(rhs, (0.0, periods * 2 * T), [x0 + 1e-3, 0.0], method="DOP853", rtol=1e-11, atol=1e-13,
                    dense_output=True)
    t = (periods - 1) * 2 * T + np.arange(512) / 512 * 2 * T
    x = sol.sol(t)[0]
    xh = hb2.basis.evaluate(X, np.arange(512) / 512)[:, 0]
    assert np.max(np.abs(x - sol.sol(t - 2 * T)[0])) < 1e-6 * np.max(np.abs(x))      # repeats every 2T
    assert np.max(np.abs(x - sol.sol(t - T)[0])) > 0.5 * np.max(np.abs(x))           # not every T
    # the tolerance from the truncation: the top harmonic's amplitude (1e-14 here) and the
    # integration's 1e-11, far below the orbit's 0.7
    amp = hb2.basis.amplitudes(X)[:, 0]
    tol = 10.0 * float(np.max(amp[-2:])) + 1e-7 * float(np.max(np.abs(xh)))
    assert abs(np.std(x) - np.std(xh)) < tol and abs(x.max() - xh.max()) < tol and abs(x.min() - xh.min()) < tol


GEAR = {"carrier.bearing_to": "housing", "carrier.bearing_stiffness_N_per_m": 1.8947e9,
        "mesh.sun_planet.model": "fourier", "mesh.ring_planet.model": "fourier",
        "mesh.sun_planet.fourier_cos": [0.45], "mesh.ring_planet.fourier_cos": [0.45],
        "mesh.sun_planet.profile_error_um": [10], "mesh.ring_planet.profile_error_um": [10],
        "mesh.sun_planet.backlash_um": 133.3}
BACKLASH = "mesh.ring_planet.backlash_um"


@pytest.fixture(scope="module")
def gear_curve():
    # seed 000's PG-B at 341 Hz, the ring-planet backlash closed from 6.75 to 6.0 um: the T orbit
    # loses stability by period doubling (H = 8: at 6.625 um; docs)
    return fg.parameter_response("guo2014-pg-b", BACKLASH, [6.75, 6.5, 6.0], 300.88, 5000.0, input_member="carrier",
                                 overrides=GEAR, options=fg.SteadyOptions(harmonics=8), method="sweep")


def test_where_no_2T_orbit_is_found_it_is_said(gear_curve, monkeypatch):
    from fmu_gearbox.physics.steady import switching

    fr = gear_curve
    with pytest.raises(fg.ParameterError, match="not a period doubling|does not change"):
        fg.switch_branch(fr, 2)
    monkeypatch.setattr(switching, "start_subharmonic", lambda *a, **k: (None, [("newton", 0.03, "odd share 1e-15")]))
    with pytest.raises(fg.SimulationError, match="no period-2T orbit distinct from the T orbit was found at the "
                                                 "period doubling between"):
        fg.switch_branch(fr, 1)
    switching.follow_period_doublings(fr)
    assert fr.branches == [] and len(fr.branch_notes) == 1 and "no period-2T orbit" in fr.branch_notes[0]
    assert fr.to_dict()["period_doubling_notes"] == fr.branch_notes
    fr.branch_notes.clear()


def test_the_gear_2T_orbit_in_the_backlash_band_against_the_simulator(gear_curve):
    fr = gear_curve
    assert [b["kind"] for b in fr.bifurcations] == ["period-doubling"]
    br = fg.switch_branch(fr, fr.bifurcations[0]["index"], max_points=3)
    info = br.settings["branch"]
    assert info["multiplier"] < -1.0 and br.settings["subharmonic"] == 2
    assert all(p.periods == 2 and p.period_s == pytest.approx(2 * fr.points[0].period_s) for p in br.points)
    s = br.points[-1]
    assert 6.0 < s.parameter < 6.4 and s.stable
    td = fg.time_domain_response("guo2014-pg-b", 300.88, 5000.0, input_member="carrier",
                                 overrides={**GEAR, BACKLASH: s.parameter}, transient_periods=2000,
                                 steps_per_mesh=256, periods=2)
    W = td.windows_N
    scale = np.max(np.abs(W[1]))
    half = W.shape[1] // 2
    repeat = np.max(np.abs(W[1] - W[0])) / scale
    halves = np.max(np.abs(W[1, :half] - W[1, half:])) / scale
    assert repeat < 1e-5 and halves > 1e3 * repeat          # settled on a 2T orbit, not a T one
    # the harmonic balance's two halves differ as well (a T orbit's would not)
    F = s.time_series(512)["force_N"]
    assert np.max(np.abs(F[:256] - F[256:])) / np.max(np.abs(F)) > 0.01
    # RMS and peak: the truncation at H = 8 with contact loss is 0.3-0.9 % (docs, Accuracy: harmonics)
    assert np.max(np.abs(td.alternating_rms_N - s.alternating_rms_N) / s.alternating_rms_N) < 0.015
    assert np.max(np.abs(td.peak_N - s.peak_N) / s.peak_N) < 0.015
    # the known-branch test (follow_period_doublings): the orbit's twin a T later is the same orbit,
    # one with half its subharmonic part is not
    from fmu_gearbox.physics.steady.switching import _on_branch

    odd = np.r_[False, np.repeat(np.asarray(s.harmonic_indices[1:]) % 2 == 1, 2)]
    twin, half = s.coefficients.copy(), s.coefficients.copy()
    twin[odd] *= -1.0
    half[odd] *= 0.5
    assert _on_branch(dataclasses.replace(s, coefficients=twin), br) == s.parameter
    assert _on_branch(dataclasses.replace(s, coefficients=half), br) is None


@pytest.mark.parametrize("value", ["0", "x", "2.5"])
def test_cli_subharmonic_refuses_a_bad_count_in_one_line(value, capsys):
    assert main(["steady", "guo2014-pg-b", "--output-torque-Nm", "5000", "--speed-rpm", "290:300:3",
                 "--subharmonic", value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--subharmonic" in err[0]


def test_cli_subharmonic_json_doubles_the_period(capsys):
    assert main(["steady", "guo2014-pg-b", "--input", "carrier", "--output-torque-Nm", "5000", "--speed-rpm",
                 "200:210:2", "--method", "sweep", "--harmonics", "3", "--subharmonic", "2", "--set",
                 "carrier.bearing_to=housing", "--set", "mesh.sun_planet.model=fourier", "--set",
                 "mesh.ring_planet.model=fourier", "--set", "mesh.sun_planet.fourier_cos=[0.3]", "--set",
                 "mesh.ring_planet.fourier_cos=[0.3]", "--follow-period-doubling", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (curve,) = doc["curves"].values()            # no period doubling here: no branch curve
    assert curve["settings"]["subharmonic"] == 2 and curve["settings"]["mesh_periods_per_period"] == 2
    p = curve["points"][0]
    assert p["mesh_periods"] == 2 and p["period_s"] == pytest.approx(2 / p["mesh_frequency_Hz"])
