"""The line spring's partial face contact (docs/three-d-dynamics.md "Partial face contact"): the distributed
law k / (2 a) <c + th s>_+ over s in [-a, a] with its damper c_m / (2 a), clamped per unit length.

Truths: numerical quadrature of the distributed law itself (scipy.integrate.quad, the kinks given as
break points); the potential's gradient (central differences: the forces are its derivatives); the face
slices (reference_3d._sliced_flank, the kernel's slices' twin) as n grows; the power balance of the
rattling run the old, contact-gated tilting spring broke (it must fall with the step); the kernel
against its twin at random states in partial contact (test_reference_3d.py's comparison)."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad

from fmu_gearbox.cli.main import main
from fmu_gearbox.physics.dynamics import reference_3d as R3
from fmu_gearbox.physics.params import load_gearset

from .test_dynamics3d import three_d_doc
from .test_reference_3d import _assert_agree, _Case

A_HALF, K, CM = 0.01, 3.0e8, 2.0e3        # half face [m], mesh stiffness [N/m], mesh damping [N s/m]
TH = 2.0e-4                               # face tilt [rad]: u = |th| a = 2 um
U = TH * A_HALF
XI = [-1.5, -1.0, -0.999, -0.7, -0.2, 0.0, 0.3, 0.99, 1.0, 1.01, 2.5]   # c / u: open, partial, full


def _quadrature(c, th, r, thr, a=A_HALF, k=K, cm=CM):
    """F, M, E and the damper power of the distributed law by quadrature, the kinks as break points."""
    def w(s):
        return c + th * s

    def load(s):   # per unit length: k w + cm r where w > 0, clamped at 0
        return max(k * w(s) + cm * (r + thr * s), 0.0) / (2 * a) if w(s) > 0.0 else 0.0

    pts = [p for p in (-c / th if th else None, -(k * c + cm * r) / (k * th + cm * thr) if k * th + cm * thr else None)
           if p is not None and -a < p < a]
    opts = dict(points=pts or None, epsabs=0.0, epsrel=1e-12, limit=200)
    F = quad(load, -a, a, **opts)[0]
    M = quad(lambda s: load(s) * s, -a, a, **opts)[0]
    E = quad(lambda s: k / (4 * a) * max(w(s), 0.0) ** 2, -a, a, **opts)[0]
    P = quad(lambda s: (load(s) - k * max(w(s), 0.0) / (2 * a)) * (r + thr * s) if w(s) > 0.0 else 0.0,
             -a, a, **opts)[0]
    return F, M, E, P


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_closed_forms_against_quadrature_in_full_partial_and_no_contact(sign):
    """Springs alone (no rate) and with the damper (rates that make the load per length pull at one
    end: the clamp inside the contact), the tilt either way."""
    th = sign * TH
    rng = np.random.default_rng(3)
    for xi in XI:
        c = xi * U
        for r, thr in [(0.0, 0.0), (0.3, -50.0), (-0.2, 80.0), tuple(rng.normal(0.0, [0.5, 100.0]))]:
            got = R3.line_face(c, th, r, thr, A_HALF, K, CM)
            F, M, E, P = _quadrature(c, th, r, thr)
            scale_f, scale_e = K * (abs(c) + U), K * (abs(c) + U) ** 2
            assert got["F"] == pytest.approx(F, abs=1e-10 * scale_f)
            assert got["M"] == pytest.approx(M, abs=1e-10 * scale_f * A_HALF)
            assert got["E"] == pytest.approx(E, abs=1e-10 * scale_e)
            assert got["P"] == pytest.approx(P, abs=1e-10 * (scale_f * (abs(r) + abs(thr) * A_HALF) + 1.0))
            if r == 0.0 and thr == 0.0:
                assert got["Fk"] == pytest.approx(F, abs=1e-10 * scale_f)
    # full contact is the flank law and the tilting spring exactly: k c, k_t th, k c^2/2 + k_t th^2/2
    kt = K * A_HALF ** 2 / 3.0
    full = R3.line_face(2.5 * U, th, 0.0, 0.0, A_HALF, K, 0.0)
    assert full["F"] == pytest.approx(K * 2.5 * U, rel=1e-14)
    assert full["M"] == pytest.approx(kt * th, rel=1e-13)
    assert full["E"] == pytest.approx(0.5 * K * (2.5 * U) ** 2 + 0.5 * kt * th ** 2, rel=1e-14)


def _spring(c, th):
    o = R3.line_face(c, th, 0.0, 0.0, A_HALF, K, 0.0)
    return o["F"], o["M"], o["E"]


@pytest.mark.parametrize("xi", [-0.9, -0.4, 0.0, 0.5, 0.95, 1.05, 2.0])
def test_the_loads_are_the_potentials_gradient(xi):
    """F = dE/dc, M = dE/dth (central differences of E, a cubic: exact but for round-off)."""
    c, th = xi * U, TH
    hc, ht = 1e-6 * U, 1e-6 * TH
    F, M, _ = _spring(c, th)
    dE_dc = (_spring(c + hc, th)[2] - _spring(c - hc, th)[2]) / (2 * hc)
    dE_dth = (_spring(c, th + ht)[2] - _spring(c, th - ht)[2]) / (2 * ht)
    assert dE_dc == pytest.approx(F, rel=1e-7)
    assert dE_dth == pytest.approx(M, rel=1e-7)


def test_continuity_across_touch_and_the_full_partial_boundary():
    """F, M, E and their Jacobian (in c and th) continuous at c = u (full / partial) and at c = -u
    (touch: all of them 0 on both sides)."""
    def jac(c, th):
        hc, ht = 1e-7 * U, 1e-7 * TH
        a, b = np.array(_spring(c + hc, th)), np.array(_spring(c - hc, th))
        d, e = np.array(_spring(c, th + ht)), np.array(_spring(c, th - ht))
        return np.r_[(a - b) / (2 * hc), (d - e) / (2 * ht)]

    eps = 1e-6
    for xi in (1.0, -1.0):
        lo, hi = np.array(_spring((xi - eps) * U, TH)), np.array(_spring((xi + eps) * U, TH))
        scale = np.array([K * U, K * U * A_HALF, K * U * U])
        assert np.all(np.abs(hi - lo) <= 10 * eps * scale)
        jl, jh = jac((xi - 10 * eps) * U, TH), jac((xi + 10 * eps) * U, TH)
        jscale = np.r_[K, K * A_HALF, K * U, K * A_HALF, K * A_HALF ** 2, K * U * A_HALF]
        assert np.all(np.abs(jh - jl) <= 1e-4 * jscale)
    assert _spring(-U, TH) == (0.0, 0.0, 0.0)
    # the damper's share falls with the contact length: a closing rate at touch gives no step
    near = R3.line_face(-(1 - 1e-6) * U, TH, 1.0, 0.0, A_HALF, K, CM)
    assert near["F"] < 1e-5 * CM * 1.0


def _slices(n, c, th, r=0.0, thr=0.0, cm=0.0):
    d3 = SimpleNamespace(face_slices=n, helices=1, tilt_stiffness=np.array([K * A_HALF ** 2 / 3.0] * 2),
                         k_mean=np.array([K, K]))
    F, M, _, _, e, p, _ = R3._sliced_flank(d3, 0, c, r, th, thr, 0.0, 0.0, K, cm, False)
    return np.array([F, M, e, p])


@pytest.mark.parametrize("xi, rates, order", [(-0.3, (0.0, 0.0, 0.0), 2), (0.4, (0.0, 0.0, 0.0), 2),
                                             (0.4, (0.5, -80.0, CM), 1), (-0.3, (0.5, -80.0, CM), 1)])
def test_face_slices_converge_to_the_partial_law(xi, rates, order):
    """The slices (midpoints stretched to the mesh's tilting stiffness) are a midpoint rule of the
    distributed law.  The springs' load per length has a kink at the contact's edge: F, M, E err as
    1/n^2 (fitted slopes -1.9 .. -2.5 over n = 8 .. 256).  The damper's load per length c_m r / 2 a jumps
    there (a slice half in contact carries all or none of its share): with a rate F, M and the damper
    power err as 1/n (slopes -0.84 .. -1.1, odd and even n alternating), E still as 1/n^2."""
    r, thr, cm = rates
    exact = R3.line_face(xi * U, TH, r, thr, A_HALF, K, cm)
    ref = np.array([exact["F"], exact["M"], exact["E"], exact["P"]])
    scale = np.array([K * U, K * U * A_HALF, K * U * U, K * U * (abs(r) + abs(thr) * A_HALF) + 1.0])
    ns = np.array([8, 16, 32, 64, 128, 256])
    err = np.array([np.abs(_slices(n, xi * U, TH, r, thr, cm) - ref) / scale for n in ns])
    slopes = [np.polyfit(np.log(ns), np.log(err[:, j]), 1)[0] for j in range(4 if cm else 3)]
    assert -2.7 < slopes[2] < -1.7                     # the potential: 1/n^2 either way
    for j in (0, 1) + ((3,) if cm else ()):
        assert -order - 0.7 < slopes[j] < -order + 0.4, (j, slopes, err)
    assert np.all(err[-1] < (3e-3 if cm else 2e-6))


@pytest.mark.parametrize("double", [False, True])
def test_kernel_and_twin_agree_in_partial_face_contact(double):
    """A 20 deg helical set (and its double helix, each half over its own half face) with a 30 um lead
    slope error over its face: at random states about the start a share of the flanks is in partial face
    contact (the twin counts them); kernel and twin agree to 1e-10 (test_reference_3d.py's measure)."""
    d = three_d_doc(3, 20.0, sun_planet={"lead_slope_error_um": 30.0}, ring_planet={"lead_slope_error_um": 30.0})
    if double:
        d["gearset"]["double_helical"] = True
    case = _Case(load_gearset(d), output_torque_Nm=300.0)
    states = case.random_states(8, 2e-6, base_motion=False, seed=4)
    recs = _assert_agree(case, states)
    partial = np.mean([r["partial_face_contact"].mean() for r in recs])
    assert partial > 0.1, partial


BORE = ["--set", "three_d.carrier.bore_tilt_y_urad=-400"]


def _residual(capsys, max_omega_h):
    code = main(["simulate", "guo2014-pg-a", "--3d", "--output-torque-Nm", "0", "--json", "--speed-rpm", "1000",
                 "--duration", "0.005", "--max-omega-h", str(max_omega_h), *BORE])
    out = capsys.readouterr()
    assert code == 0, out.err
    power = json.loads(out.out)["power"]
    return power["power_balance_residual_J"], power["dissipated_J"]


def test_the_rattling_run_with_a_tilted_carrier_bore_closes_its_balance_as_h_squared(capsys):
    """docs/guard-rails.md's case: unloaded, 1000 rpm, the carrier's bore tilted -400 urad.  With the
    contact-gated tilting spring each touch jumped the potential by hundreds of J and the balance did not
    fall with the step (-6.7, -1.2, -25 of the input work at max-omega-h 1, 0.5, 0.25); the distributed
    law is conservative through touch and lift-off, so the residual is the integrator's: measured
    4.0 times smaller per halving of the step (h^2), 6e-5 of the dissipated work at max-omega-h 1."""
    res = [_residual(capsys, h) for h in (1.0, 0.5, 0.25)]
    r = [abs(x) for x, _ in res]
    assert r[0] < 2e-4 * res[0][1]
    assert 3.0 < r[0] / r[1] < 5.0 and 3.0 < r[1] / r[2] < 5.0


LEAD_UM = 100.0


def test_a_steady_point_in_partial_face_contact_has_the_time_domains_floquet_verdict():
    """A spur 3-D set with a 100 um lead slope error at 2000 rpm, 300 N m: the balance's orbit is in partial face
    contact throughout (face-load factor > 2: the springs' triangle, 4 / (1 + c / u)); its Floquet
    analysis (no saltation: the law is continuous with its Jacobian) is stable, and a time-domain
    perturbation about the orbit (perturbation_growth: Verlet, another method) decays at a rate within
    the cluster of its largest multipliers (six moduli within 0.3 %, lightly damped out-of-plane modes:
    the seed picks the mix; measured 0.9394 and 0.9383 against 0.9443 .. 0.9374, K_Hbeta 2.34 .. 2.69)."""
    from fmu_gearbox.physics.steady import SteadyOptions, perturbation_growth, steady_state

    wave = {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
            for k, v in (("model", "fourier"), ("fourier_cos", [0.3]))}
    d = three_d_doc(3, 0.0, sun_planet={"lead_slope_error_um": LEAD_UM}, ring_planet={"lead_slope_error_um": LEAD_UM})
    s = steady_state(d, 2000.0, 300.0, fixed_member="ring", overrides=wave, options=SteadyOptions(harmonics=4),
                     three_d=True)
    assert s.converged and s.stable
    g, p = s._system, s.speed_rpm
    T = g.period(p)
    t = np.arange(32) * (T / 32)
    x, v = __import__("fmu_gearbox.physics.steady.saltation", fromlist=["x"]).fourier_orbit(
        s.harmonic_indices, s.coefficients, T)(t)
    rec = g.recorded(t, x, v, p)
    n = g.n_planets
    khb = rec[:, 10 * n + 7 + 4 * n:10 * n + 7 + 6 * n]
    assert np.all(khb > 2.0)
    mod = np.sort(np.abs(np.asarray(s.stability.multipliers)))[::-1]
    assert mod[0] == pytest.approx(s.stability.max_modulus) and mod[0] < 1.0
    for seed in (1, 2):
        rate, _ = perturbation_growth(s, eps=1e-3, periods=60, steps_per_mesh=128, fit=(20, None), seed=seed)
        assert mod[5] * (1 - 3e-3) < rate < mod[0] * (1 + 2e-3), (seed, rate, mod[:6])
