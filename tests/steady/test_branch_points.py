"""Branch points -- a real Floquet multiplier through +1 where the curve does not turn -- told apart
from folds, and their bifurcating branches followed (branching.py, switching.py; docs/steady-state.md
"Branch points").

The independent system: two identical forced Duffing oscillators joined by a weak spring
(oscillators.CoupledDuffingOscillators).  The in-phase orbit x1 = x2 is the single Duffing
oscillator's, whose curve has two folds; the antisymmetric perturbation u = x1 - x2 obeys a Hill
equation along it, whose multiplier through +1 is a symmetry-breaking pitchfork.  Checked:

- the labels: the jump-down fold is 'fold', the pitchfork on the lower branch 'branch-point', and a
  sweep cannot tell (reported 'fold', ``turns`` None);
- the pitchfork's location against the exact one (the Hill equation's monodromy along the in-phase
  orbit, both by DOP853 shooting) and against the first-harmonic closed form;
- the bordered Jacobian's second null direction at the pitchfork is antisymmetric;
- switch_branch: both sides asymmetric (x1 != x2), a mirror pair (x1 <-> x2), not the original
  branch, the branch rejoining the curve at the other pitchfork (exact location again);
- the asymmetric orbits against DOP853 integration started on them: periodic to 1e-6, and their
  stability as the integration's perturbation growth says.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import fmu_gearbox as fg
from fmu_gearbox.physics.steady import branching as B
from fmu_gearbox.physics.steady.api import FrequencyResponse
from fmu_gearbox.physics.steady.balance import HarmonicBalance
from fmu_gearbox.physics.steady.continuation import continue_branch
from fmu_gearbox.physics.steady.floquet import Floquet, floquet
from fmu_gearbox.physics.steady.harmonics import Basis, harmonic_set
from fmu_gearbox.physics.steady.oscillators import CoupledDuffingOscillators

H, N = 7, 48           # harmonics and samples per period
LO, HI = 0.8, 1.5      # forcing frequency range [rad/s]
POINTS = 35            # the curve's nominal points (steps of at most (HI - LO) / POINTS in Omega)
OSC = CoupledDuffingOscillators(zeta=0.02, alpha=0.1, force=0.1, coupling=0.03)


# -- the exact truths: the equations written out (the class docstring), by DOP853 ---------------------

def _duffing(t, y, om):
    return [y[1], OSC.force * np.cos(om * t) - 2 * OSC.zeta * y[1] - y[0] - OSC.alpha * y[0] ** 3]


def _pair(t, y, om):
    x1, x2, v1, v2 = y
    f = OSC.force * np.cos(om * t)
    k = OSC.kappa
    return [v1, v2, f - 2 * OSC.zeta * v1 - x1 - OSC.alpha * x1 ** 3 - k * (x1 - x2),
            f - 2 * OSC.zeta * v2 - x2 - OSC.alpha * x2 ** 3 - k * (x2 - x1)]


def _flow(rhs, y0, om, periods=1.0, dense=False):
    T = 2 * np.pi / om
    return solve_ivp(rhs, (0.0, periods * T), y0, method="DOP853", rtol=1e-11, atol=1e-13, args=(om,),
                     dense_output=dense)


def _in_phase_orbit(y0, om):
    """The single Duffing oscillator's periodic orbit through Newton on the period map from y0."""
    y = np.array(y0, float)
    for _ in range(8):
        e = _flow(_duffing, y, om).y[:, -1]
        M = np.column_stack([(_flow(_duffing, y + h, om).y[:, -1] - _flow(_duffing, y - h, om).y[:, -1]) / 2e-6
                             for h in np.eye(2) * 1e-6])
        step = np.linalg.solve(M - np.eye(2), e - y)
        y = y - step
        if np.max(np.abs(step)) < 1e-12:
            break
    return y


def _antisymmetric_multiplier(y0, om):
    """The real multiplier of u'' + 2 zeta u' + (1 + 2 kappa + 3 alpha X^2) u = 0 over T along the
    in-phase orbit X through y0 nearest +1 (the monodromy of the Hill equation)."""
    def rhs(t, y):
        x, v, u1, w1, u2, w2 = y
        k = 1 + 2 * OSC.kappa + 3 * OSC.alpha * x ** 2
        return [*_duffing(t, [x, v], om), w1, -2 * OSC.zeta * w1 - k * u1, w2, -2 * OSC.zeta * w2 - k * u2]

    end = solve_ivp(rhs, (0.0, 2 * np.pi / om), [*y0, 1, 0, 0, 1], method="DOP853", rtol=1e-11, atol=1e-13).y[:, -1]
    mu = np.linalg.eigvals(np.array([[end[2], end[4]], [end[3], end[5]]]))
    real = mu[np.abs(mu.imag) < 1e-12].real
    return float(real[np.argmin(np.abs(real - 1.0))]) if real.size else float("nan")


def _exact_pitchfork(hb, z, om_a, om_b):
    """Omega in [om_a, om_b] where the antisymmetric multiplier is +1 (brentq on the exact one),
    the in-phase orbit followed from the harmonic balance's at z."""
    X = hb.unscale(z)
    tau0 = np.array([0.0])
    y_start = [float(hb.basis.evaluate(X, tau0)[0, 0]), 0.0]
    # the orbit's velocity at t = 0 from the series' derivative: a finite difference of the series
    dt = 1e-6
    y_start[1] = float((hb.basis.evaluate(X, np.array([dt]))[0, 0] - hb.basis.evaluate(X, np.array([-dt]))[0, 0])
                       / (2 * dt * 2 * np.pi / om_a))
    cache = {}

    def g(om):
        y0 = _in_phase_orbit(cache.get("y", y_start), om)
        cache["y"] = y0
        return _antisymmetric_multiplier(y0, om) - 1.0

    return brentq(g, om_a, om_b, xtol=1e-10)


def _first_harmonic_pitchfork(om_guess):
    """The first-harmonic closed form: the in-phase amplitude A of the Duffing response,
    A^2 [(1 + 3 alpha A^2 / 4 - W^2)^2 + (2 zeta W)^2] = f^2, and the antisymmetric mode's Hill
    determinant truncated to the first harmonic, (c0 - W^2)^2 + (2 zeta W)^2 = c2^2 / 4 with
    c0 = 1 + 2 kappa + 3 alpha A^2 / 2, c2 = 3 alpha A^2 / 2; solved for (A, W) by Newton."""
    a, z, f, k = OSC.alpha, OSC.zeta, OSC.force, OSC.kappa

    def F(v):
        A, W = v
        r1 = A ** 2 * ((1 + 0.75 * a * A ** 2 - W ** 2) ** 2 + (2 * z * W) ** 2) - f ** 2
        r2 = (1 + 2 * k + 1.5 * a * A ** 2 - W ** 2) ** 2 + (2 * z * W) ** 2 - (0.75 * a * A ** 2) ** 2
        return np.array([r1, r2])

    best = None
    for A0 in np.linspace(0.2, 3.0, 57):
        v = np.array([A0, om_guess])
        for _ in range(50):
            Jm = np.column_stack([(F(v + h) - F(v - h)) / 2e-7 for h in np.eye(2) * 1e-7])
            try:
                v = v - np.linalg.solve(Jm, F(v))
            except np.linalg.LinAlgError:
                break
        if np.all(np.abs(F(v)) < 1e-12) and v[0] > 0 and (best is None or abs(v[1] - om_guess) < abs(best - om_guess)):
            best = float(v[1])
    return best


# -- the harmonic balance's curve, as FrequencyResponse records (the switching's input) --------------

@dataclass
class _Record:
    """What FrequencyResponse.bifurcations and switching read of a SteadyState."""

    parameter: float
    coefficients: np.ndarray
    stability: Floquet
    grazing: bool = False

    @property
    def stable(self):
        return self.stability.stable

    @property
    def speed_rpm(self):
        return self.parameter

    @property
    def mesh_frequency_Hz(self):
        return self.parameter / (2 * np.pi)

    def to_dict(self):
        return {"parameter": self.parameter, "stability": self.stability.to_dict()}


@dataclass
class _Options:
    tol: float = 1e-9
    max_iter: int = 40


class _OscillatorProblem:
    """api.Problem's part that switching uses, on the oscillator's balance."""

    def __init__(self, hb):
        self.hb, self.basis, self.options = hb, hb.basis, _Options()

    def record(self, z, lin, p, iterations, converged):
        lin = self.hb.evaluate(z, p, jacobian="samples")
        return _Record(float(p), self.hb.unscale(z).copy(), floquet(lin.Jx, lin.Jv, OSC.period(p)))


def _curve(hb, prob, pts, method):
    fr = FrequencyResponse([prob.record(pt.z, None, pt.p, 0, True) for pt in pts], method, "", {"parameter": "omega"})
    fr._problem, fr._range, fr._points = prob, (LO, HI), POINTS
    return fr


@pytest.fixture(scope="module")
def curve():
    hb = HarmonicBalance(OSC, Basis.make(harmonic_set(H), N))
    z, _, rep = hb.solve(np.zeros(hb.size), LO)
    assert rep.converged
    br = continue_branch(hb, z, LO, HI, ds=1.0 / POINTS, ds_max=0.5, max_dp=1.0 / POINTS, p_scale=HI - LO)
    assert br.stopped == "" and abs(br.points[-1].p - HI) < 1e-12
    prob = _OscillatorProblem(hb)
    return hb, _curve(hb, prob, br.points, "arclength")


def plus_side_bifurcations(br, k):
    """The bifurcations of the switched branch's plus side alone (its points from k on)."""
    side = FrequencyResponse(br.points[k:], "arclength", "", {})
    side._problem = br._problem
    return side.bifurcations


def _asymmetry(X):
    return float(np.max(np.abs(X[:, 0] - X[:, 1])))


def test_the_fold_is_a_fold_and_the_pitchfork_a_branch_point(curve):
    hb, fr = curve
    p = fr.parameter
    kinds = [(b["kind"], b["turns"]) for b in fr.bifurcations]
    # up the curve: the jump-down fold (the curve turns; stable -> unstable), then the lower branch
    # regaining stability through the antisymmetric multiplier a few points past the jump-up fold
    assert kinds == [("fold", True), ("branch-point", False)]
    fold, bp = fr.bifurcations
    assert bp["to_stable"] is True
    # the independent check of the turn: the curve's parameter has a local maximum within two points
    # of the fold's bracket (the sampled monodromy's verdict lags the balance's turn by a point or
    # two here: branching.FOLD_WINDOW), and the points about the branch point go one way
    i, j = fold["index"], bp["index"]
    assert 0 < int(np.argmax(p[i - 3:i + 3])) < 5
    assert np.all(np.diff(p[j - 3:j + 3]) > 0)
    # on the in-phase orbit the whole curve is symmetric (x1 = x2), to the corrector's tolerance (1e-9
    # scaled) amplified near the pitchfork, where the antisymmetric mode is all but singular
    assert max(_asymmetry(r.coefficients) for r in fr.points) < 1e-6 * np.max(np.abs(fr.points[0].coefficients))


def test_a_sweep_cannot_tell_and_says_so(curve):
    hb, fr = curve
    bp = next(b for b in fr.bifurcations if b["kind"] == "branch-point")
    # a down-sweep over the points about the branch point: stable, then unstable through +1
    pts = fr.points[bp["index"] - 3:bp["index"] + 3][::-1]
    sweep = FrequencyResponse(pts, "sweep", "", {"parameter": "omega"})
    sweep._problem, sweep._range, sweep._points = fr._problem, (LO, HI), POINTS
    (b,) = sweep.bifurcations
    assert (b["kind"], b["turns"]) == ("fold", None)
    with pytest.raises(fg.ParameterError, match="a sweep cannot tell it from a branch point"):
        fg.switch_branch(sweep, b["index"])


def test_the_branch_point_where_the_exact_hill_multiplier_is_one(curve):
    hb, fr = curve
    bp = next(b for b in fr.bifurcations if b["kind"] == "branch-point")
    a, b = fr.points[bp["index"] - 1], fr.points[bp["index"]]
    exact = _exact_pitchfork(hb, hb.rescale(a.coefficients), a.parameter, b.parameter)
    # the exact pitchfork lies inside the harmonic balance's bracket (brentq found the sign change
    # between the two points' parameters).  The balance's own branch point, where its Jacobian dR/dz
    # is singular (det through 0, by bisection on the in-phase orbits), agrees with it to the
    # truncation at H = 7 (the top harmonic ~1e-11 of the orbit); the sampled monodromy's multiplier
    # crosses +1 within its own error (N = 48 frozen samples: ~1e-5 here); the first-harmonic
    # closed form to its truncation (the cubic's third harmonic: ~5e-5)
    def crossing(sign_of):
        lo, hi, z = a.parameter, b.parameter, hb.rescale(a.coefficients)
        s_lo = sign_of(z, lo)
        for _ in range(40):
            m = 0.5 * (lo + hi)
            zm, _, rep = hb.solve(z, m)
            assert rep.converged
            if sign_of(zm, m) == s_lo:
                lo, z = m, zm
            else:
                hi = m
        return 0.5 * (lo + hi)

    def det_sign(z, m):
        return np.linalg.slogdet(hb.evaluate(z, m).J)[0]

    def above_one(z, m):
        lin = hb.evaluate(z, m, jacobian="samples")
        mu = floquet(lin.Jx, lin.Jv, OSC.period(m)).multipliers
        return bool(np.max(mu.real[np.abs(mu.imag) < 1e-9]) > 1.0)

    assert abs(crossing(det_sign) - exact) < 1e-8 * exact
    assert abs(crossing(above_one) - exact) < 1e-4 * exact
    assert abs(_first_harmonic_pitchfork(exact) - exact) < 3e-4 * exact
    # the bordered Jacobian's second null direction there is the antisymmetric mode
    v, info = B.branch_point_direction(hb, [(hb.rescale(a.coefficients), a.parameter),
                                            (hb.rescale(b.coefficients), b.parameter)], HI - LO)
    V = v[:-1].reshape(hb.basis.size, 2)
    assert np.max(np.abs(V[:, 0] + V[:, 1])) < 1e-5 * np.max(np.abs(V)) and abs(v[-1]) < 1e-6
    assert info["singular_ratio"] < 1e-3


@pytest.fixture(scope="module")
def switched(curve):
    hb, fr = curve
    bp = next(b for b in fr.bifurcations if b["kind"] == "branch-point")
    return fg.switch_branch(fr, bp["index"])


def test_switching_at_the_branch_point_finds_the_mirror_pair(curve, switched):
    from fmu_gearbox.physics.steady.switching import _on_branch

    hb, fr = curve
    br = switched
    info = br.settings["branch"]
    assert info["kind"] == "branch-point" and info["multiplier"] > 1.0
    k = info["first_of_plus_side"]
    minus, plus = br.points[:k][::-1], br.points[k:]
    assert len(minus) > 3 and len(plus) > 3
    size = np.max(np.abs(fr.points[0].coefficients))
    for rec in br.points[1:-1]:
        # asymmetric (x1 != x2), and not an orbit of the original curve (the two ends are the last
        # points before the branch rejoins it: as close as a step)
        assert _asymmetry(rec.coefficients) > 1e-2 * size
        assert _on_branch(rec, fr) is None
    assert max(_asymmetry(r.coefficients) for r in br.points) > 0.3 * size
    # the mirror pair: each plus-side orbit with x1 and x2 exchanged is an orbit of the minus side
    # (the distance from the plus side's polygon of (coefficients, parameter), against the polygon's
    # steps: the chord's own deviation from the curve is a small share of a step)
    def vec(X, q):
        return np.r_[(X / fr._problem.hb.scale).ravel(), (q - LO) / (HI - LO)]

    poly = [vec(r.coefficients, r.parameter) for r in plus]
    steps = max(float(np.linalg.norm(b - a)) for a, b in zip(poly, poly[1:]))

    def gap(x):
        out = np.inf
        for a, b in zip(poly, poly[1:]):
            d = b - a
            t = float(np.clip((x - a) @ d / (d @ d), 0.0, 1.0))
            out = min(out, float(np.linalg.norm(x - a - t * d)))
        return out

    gaps = [gap(vec(r.coefficients[:, ::-1], r.parameter)) for r in minus]
    assert max(gaps) < 0.05 * steps
    # ... and not each side itself: unmirrored, the minus side is far from the plus side
    assert np.median([gap(vec(r.coefficients, r.parameter)) for r in minus[2:-2]]) > steps
    # the switched branch is a curve as any: its own turn (the asymmetric orbits' fold, where they
    # regain stability) is labelled a fold, and it turns there (the parameter's maximum of the side)
    own = [b for b in plus_side_bifurcations(br, k) if b.get("turns") is not None]
    assert own and all(b["kind"] in ("fold", "restabilisation") and b["turns"] for b in own)
    top = max(r.parameter for r in plus)
    assert all(abs(b["parameter"] - top) < 1e-3 for b in own)
    # both sides rejoin the curve at the other pitchfork (on the middle branch, the antisymmetric
    # multiplier through +1 again): where the exact Hill multiplier is 1
    for side in info["sides"]:
        assert side["ended"].startswith("rejoins the original branch at ")
    q = float(info["sides"][1]["ended"].split(" at ")[1])
    assert float(info["sides"][0]["ended"].split(" at ")[1]) == pytest.approx(q, rel=1e-6)
    # the curve's orbit bracketing q on the middle branch (the unstable stretch between the fold and the branch point)
    fold, bp = fr.bifurcations
    j = next(j for j in range(fold["index"], bp["index"]) if (fr.points[j].parameter - q) *
             (fr.points[j + 1].parameter - q) <= 0)
    a, b = sorted((fr.points[j].parameter, fr.points[j + 1].parameter))
    exact = _exact_pitchfork(hb, hb.rescale(fr.points[j].coefficients), a - 0.002, b + 0.002)
    # the rejoining value is interpolated linearly in the departure over one step of the branch
    # (measured 7e-6 of it)
    assert abs(q - exact) < 1e-4 * exact


def test_the_asymmetric_orbits_against_time_integration(curve, switched):
    hb, fr = curve
    br = switched
    plus = br.points[br.settings["branch"]["first_of_plus_side"]:]
    stable = [r for r in plus if r.stable]
    unstable = [r for r in plus if not r.stable]
    assert stable and unstable          # the asymmetric branch turns at a fold and is stable past it
    picked = [plus[1], min(stable, key=lambda r: r.stability.max_modulus),
              max(unstable, key=lambda r: r.stability.max_modulus)]
    for rec in picked:
        om, X = rec.parameter, rec.coefficients
        T = 2 * np.pi / om
        dtau = 1e-6
        x0 = hb.basis.evaluate(X, np.array([0.0]))[0]
        v0 = (hb.basis.evaluate(X, np.array([dtau]))[0] - hb.basis.evaluate(X, np.array([-dtau]))[0]) / (2 * dtau * T)
        sol = _flow(_pair, np.r_[x0, v0], om, periods=1.0, dense=True)
        tau = np.arange(256) / 256
        x = sol.sol(tau * T)[:2].T
        xh = hb.basis.evaluate(X, tau)
        # a periodic orbit: one period of the integration started on it is the series (the truncation
        # at H = 7 and the velocity's finite difference far below 1e-6)
        scale = float(np.max(np.abs(xh)))
        assert np.max(np.abs(x - xh)) < 1e-6 * scale
        assert np.max(np.abs(sol.y[:, -1] - np.r_[x0, v0])) < 1e-6 * scale
        rms, rms_h = np.sqrt(np.mean(x ** 2, axis=0)), np.sqrt(np.mean(xh ** 2, axis=0))
        assert np.max(np.abs(rms - rms_h)) < 1e-6 * scale and abs(np.max(x) - np.max(xh)) < 1e-6 * scale
        assert abs(rms[0] - rms[1]) > 1e-3 * scale                      # x1 != x2 in the integration too
        if rec is picked[0]:
            continue
        # stability: a perturbation of 1e-7 over 40 periods grows or decays at the rate of the largest
        # multiplier's modulus per period (the transient of the other modes: well inside 0.03 of its log)
        mu = float(rec.stability.max_modulus)
        periods = 40
        y0 = np.r_[x0, v0]
        kick = 1e-7 * np.array([1.0, -1.0, 0.5, 0.3])
        pert = _flow(_pair, y0 + kick, om, periods=periods).y[:, -1]
        base = _flow(_pair, y0, om, periods=periods).y[:, -1]
        growth = np.linalg.norm(pert - base) / np.linalg.norm(kick)
        assert (growth > 1.0) == (not rec.stable)
        assert abs(np.log(growth) / periods - np.log(mu)) < 0.03, (om, mu, growth)


def test_follow_branch_points_and_the_refusals(curve, switched):
    from fmu_gearbox.physics.steady import switching

    hb, fr = curve
    fold, bp = fr.bifurcations
    with pytest.raises(fg.ParameterError, match="is a fold .the curve turns there: no other branch meets it"):
        fg.switch_branch(fr, fold["index"])
    try:
        switching.follow_branch_points(fr)
        assert len(fr.branches) == 1 and fr.branch_notes == []
        got = fr.branches[0]
        assert got.settings["branch"]["kind"] == "branch-point" and len(got.points) == len(switched.points)
        # the same branch again: its orbit is a known branch's, noted, not followed twice
        switching.follow_branch_points(fr)
        assert len(fr.branches) == 1 and len(fr.branch_notes) == 1 and "already followed" in fr.branch_notes[0]
        doc = fr.to_dict()
        assert doc["period_doubling_notes"] == fr.branch_notes
        assert doc["bifurcations"][1]["kind"] == "branch-point" and doc["bifurcations"][1]["turns"] is False
    finally:
        fr.branches.clear()
        fr.branch_notes.clear()
    with pytest.raises(fg.ParameterError, match="follow_branch_points: must be True or False"):
        fg.frequency_response("guo2014-pg-b", (290.0, 300.0), 5000.0, follow_branch_points="yes")


def test_cli_follow_branch_points(capsys):
    import json

    from fmu_gearbox.cli.main import main

    assert main(["steady", "guo2014-pg-b", "--input", "carrier", "--output-torque-Nm", "5000", "--speed-rpm",
                 "200:210:2", "--method", "sweep", "--harmonics", "3", "--set", "carrier.bearing_to=housing",
                 "--follow-branch-points", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (c,) = doc["curves"].values()          # no +1 crossing here: no branch curve, no notes
    assert c["bifurcations"] == [] and "period_doubling_notes" not in c
