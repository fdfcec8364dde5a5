"""The harmonic balance on the 3-D model and on the flexible housing (docs/steady-state.md, "On the
3-D model and the flexible housing"): their coordinates as more coordinates of the kernel's own
residual (gm_balance.c gm_balance_model_*).

Truths: the planar balance in the planar limit (a spur set: the out-of-plane motion decouples
exactly); long time integrations of the Simulator with the 3-D model and with the housing
(another method: the Verlet stepper, from the static equilibrium); the axial mesh force of a
helical mesh as tan(beta_b) times its transverse force (the flank's normal, a closed form); the
decay of a time-domain perturbation about the orbit against the largest Floquet multiplier; and
the rigid housing's balance as the control that misses the housing's time domain.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fmu_gearbox.cli.main import main
from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.model3d import base_helix_angle_rad
from fmu_gearbox.physics.steady import SteadyOptions, perturbation_growth, steady_state, time_domain_response
from fmu_gearbox.physics.superelement import SuperElement, save_superelement

from ..physics.gearsets import doc
from ..physics.test_dynamics3d import three_d_doc
from ..physics.test_housing_dynamics import coupled_housing

TORQUE_NM = 300.0
# a fluctuating mesh stiffness (30 % first harmonic): no contact loss, a parametric response
WAVE = {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
        for k, v in (("model", "fourier"), ("fourier_cos", [0.3]))}
HELIX_DEG = 15.0


def _steady(d, rpm, fixed="ring", **kw):
    opts = SteadyOptions(harmonics=kw.pop("harmonics", 4))
    return steady_state(d, rpm, TORQUE_NM, fixed_member=fixed, overrides=WAVE, options=opts, **kw)


@pytest.mark.parametrize("rpm", [4000.0, 13000.0])
def test_spur_set_on_the_3d_model_is_the_planar_balance(rpm):
    """Spur teeth: the mesh rows have no out-of-plane part and the supports no in-plane coupling,
    so the 3-D equations are the planar ones plus decoupled out-of-plane ones.  The mesh-force
    statistics agree to 1e-8 (Newton's tolerance 1e-9 on the scaled unknowns, the same samples),
    the out-of-plane harmonics vanish, and every planar Floquet multiplier is one of the 3-D
    model's (the in-plane block of the same monodromy: to 1e-7, the forward differences' round-off)
    -- the 3-D model's further ones belong to the out-of-plane modes."""
    d = three_d_doc(3, 0.0)
    planar, three = _steady(d, rpm), _steady(d, rpm, three_d=True)
    assert planar.converged and three.converged
    nqp = planar.coefficients.shape[1]
    assert three.coefficients.shape[1] == 2 * nqp
    for name in ("mean_N", "alternating_rms_N", "peak_N", "min_N"):
        a, b = getattr(planar, name), getattr(three, name)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-8 * np.abs(a).max(), err_msg=name)
    assert np.abs(three.coefficients[:, nqp:]).max() < 1e-15
    mp, m3 = planar.stability.multipliers, three.stability.multipliers
    assert len(m3) == 2 * len(mp)
    assert np.abs(mp[:, None] - m3[None, :]).min(axis=1).max() < 1e-7
    assert three.stable == (three.stability.max_modulus < 1.0)


@pytest.mark.parametrize("rpm", [2000.0, 5000.0, 13000.0])
def test_helical_set_against_a_long_3d_time_integration(rpm):
    """A 15 deg single-helical set (ring held, sun input) at 462, 1154 and 3000 Hz mesh frequency:
    the balance (H = 4) against 1000 mesh periods of the 3-D Simulator at 128 steps a mesh, from the
    static equilibrium (the largest multiplier is 0.995 a period at 13000 rpm: 300 periods leave
    the transient at 20 %) -- alternating RMS and peak of every mesh force within 2 %.  Control: the
    planar balance misses the 3-D time domain by more than 10 % at these speeds (the helix couples
    the axial and tilting motion into the meshes).  The axial mesh force on each planet is
    tan(beta_b) times the transverse force at every sample (the flank's normal), so its mean is
    tan(beta_b) times the mean loaded force."""
    d = three_d_doc(3, HELIX_DEG)
    s = _steady(d, rpm, three_d=True)
    assert s.converged and s.stable
    td = time_domain_response(d, rpm, TORQUE_NM, fixed_member="ring", overrides=WAVE, three_d=True,
                              transient_periods=1000, steps_per_mesh=128, periods=s.periods)
    assert td.periodic
    np.testing.assert_allclose(s.alternating_rms_N, td.alternating_rms_N, rtol=0.02)
    np.testing.assert_allclose(s.peak_N, td.peak_N, rtol=0.02)
    planar = _steady(d, rpm)
    miss = np.abs(planar.alternating_rms_N / td.alternating_rms_N - 1.0)
    assert miss.max() > 0.1, miss
    # the axial mesh forces from the balance's own record
    g = s._system
    series = s.time_series(64)
    rec = g.recorded(series["t"], series["x"], series["v"], s.speed_rpm)
    axial, loaded = g.axial_mesh_forces(rec), g.loaded_forces(rec)
    tan_b = math.tan(base_helix_angle_rad(g.sim.gearset))
    np.testing.assert_allclose(np.abs(axial.mean(axis=0)), tan_b * loaded.mean(axis=0), rtol=1e-6)
    np.testing.assert_allclose(np.abs(axial), tan_b * np.abs(loaded), rtol=1e-6, atol=1e-9 * loaded.max())


def test_floquet_multiplier_against_the_decay_of_a_time_domain_perturbation():
    """At 2000 rpm (stable): the Simulator started on the balance's orbit and on the orbit with a
    small random displacement; their difference after each period shrinks at the leading multipliers'
    rate (fitted over periods 20-80), within 0.3 % of the band their moduli span.  That band belongs to
    out-of-plane modes: the planar model's largest is far below.

    Changed with the line spring's partial face contact (docs/three-d-dynamics.md): the set is in
    partial face contact and its four leading pairs of multipliers lie within 0.6 % of each other
    (0.9524, 0.9476, 0.9464, 0.9463), so 60 periods do not separate the slowest mode ((0.9476 /
    0.9524)^60 = 0.74): the measured rate (0.9472) is a blend of the band, not the top modulus alone
    (under the old law it was, within 0.5 %)."""
    d = three_d_doc(3, HELIX_DEG)
    s = _steady(d, 2000.0, three_d=True)
    assert s.stable and s.periods == 1
    rate, gap = perturbation_growth(s, eps=1e-3, periods=80, steps_per_mesh=256, fit=(20, None), seed=1)
    assert len(gap) == 80
    moduli = np.sort(np.abs(s.stability.multipliers))[::-1]
    assert moduli[0] == pytest.approx(s.stability.max_modulus, rel=1e-12)
    band = moduli[moduli > moduli[0] * (1.0 - 0.01)]                 # the leading moduli, within 1 %
    assert band[-1] * (1.0 - 3e-3) < rate < band[0] * (1.0 + 3e-3), (rate, band)
    assert _steady(d, 2000.0).stability.max_modulus < band[-1] - 0.02


def _soft_housing():
    """tests/physics coupled_housing at 1/100 of its stiffness, the sun's seat with its rotation:
    the held ring's torsional support and the sun's drive react on the housing."""
    h = coupled_housing()
    return SuperElement(h.mass, 0.01 * h.stiffness, {"ring": (0, 1, 2), "sun": (3, 4, 5)})


@pytest.mark.parametrize("rpm", [3000.0, 13000.0])
def test_flexible_housing_against_the_time_domain(rpm):
    """The planar set on a soft coupled housing (ring held by it, sun input, carrier turning): the
    housing's modes live in housing axes, so seen from the carrier frame they are an excitation at
    the carrier rate and the common period is the ring's pass period (60 mesh periods here).
    Balance (H = 4, two sidebands) against the Simulator over that period after 300 mesh periods
    at 128 steps a mesh: alternating RMS and peak within 2 %; control: the rigid housing's balance
    misses the time domain by more than 10 %."""
    d = doc(3)
    h = _soft_housing()
    s = _steady(d, rpm, housing=h)
    assert s.converged and s.stable
    # the carrier turns at f_m / z_ring (ring held): the common period is z_ring mesh periods
    assert s.periods == d["gearset"]["ring_teeth"]
    assert any("housing" in name for name, _ in s._system.rates)
    td = time_domain_response(d, rpm, TORQUE_NM, fixed_member="ring", overrides=WAVE, housing=h,
                              transient_periods=300, steps_per_mesh=128, periods=s.periods)
    assert td.periodic
    np.testing.assert_allclose(s.alternating_rms_N, td.alternating_rms_N, rtol=0.02)
    np.testing.assert_allclose(s.peak_N, td.peak_N, rtol=0.02)
    rigid = _steady(d, rpm)
    assert np.abs(rigid.alternating_rms_N / td.alternating_rms_N - 1.0).max() > 0.1


@pytest.mark.parametrize("case", ["3-D on the housing", "elastic ring on the housing"])
def test_combinations_against_the_time_domain(case):
    """The parts together, at 5000 rpm against 600 mesh periods of the Simulator at 128 steps a
    mesh (H = 4; 3 with the ring, whose common period is 60 mesh periods): the helical 3-D set on the soft housing (carrier held: a common period of one mesh
    period), and the elastic ring (modes to 2 nodal diameters) on it with the ring held -- which
    needs three sidebands, one more than the ring alone (the housing's coupling turns at the
    carrier rate): two are refused.  Alternating RMS and peak within 2 %."""
    from ..physics.test_elastic_ring_dynamics import elastic_doc

    h = _soft_housing()
    if case.startswith("3-D"):
        d, fixed, kw, sidebands, H = three_d_doc(3, HELIX_DEG), "carrier", {"three_d": True}, 2, 4
    else:
        d, fixed, kw, sidebands, H = elastic_doc(3, 2), "ring", {}, 3, 3
        with pytest.raises(ParameterError, match="at least 3 sidebands"):
            steady_state(d, 5000.0, TORQUE_NM, fixed_member=fixed, overrides=WAVE, housing=h,
                         options=SteadyOptions(harmonics=4, sidebands=2))
    s = steady_state(d, 5000.0, TORQUE_NM, fixed_member=fixed, overrides=WAVE, housing=h,
                     options=SteadyOptions(harmonics=H, sidebands=sidebands), **kw)
    assert s.converged and s.stable
    td = time_domain_response(d, 5000.0, TORQUE_NM, fixed_member=fixed, overrides=WAVE, housing=h,
                              transient_periods=600, steps_per_mesh=128, periods=s.periods, **kw)
    assert td.periodic
    np.testing.assert_allclose(s.alternating_rms_N, td.alternating_rms_N, rtol=0.02)
    np.testing.assert_allclose(s.peak_N, td.peak_N, rtol=0.02)


def test_integrator_floquet_is_refused_on_the_3d_model_and_the_housing():
    for kw in ({"three_d": True}, {"housing": _soft_housing()}):
        with pytest.raises(ParameterError, match="floquet.*integrator.*(3-D|housing)"):
            steady_state(three_d_doc(3, HELIX_DEG), 2000.0, TORQUE_NM, fixed_member="ring",
                         options=SteadyOptions(harmonics=2, floquet="integrator"), **kw)
    with pytest.raises(ParameterError, match="three_d: must be True or False"):
        steady_state(doc(3), 2000.0, TORQUE_NM, three_d="yes")


CLI = ["guo2014-pg-a", "--input", "carrier", "--output-torque-Nm", "50000", "--speed-rpm", "15:16:2",
       "--method", "sweep", "--harmonics", "2", "--json"]


def test_cli_steady_3d_has_the_planar_keys(capsys):
    """`steady --3d` on seed 000's helical PG-A: the same JSON keys as the planar run, the
    vibration of 2 x as many coordinates."""
    assert main(["steady", *CLI]) == 0
    planar = json.loads(capsys.readouterr().out)
    assert main(["steady", *CLI, "--3d"]) == 0
    three = json.loads(capsys.readouterr().out)
    p, t = planar["curves"]["sweep"]["points"][0], three["curves"]["sweep"]["points"][0]
    assert set(p) == set(t)
    assert len(t["vibration_rms"]) == 2 * len(p["vibration_rms"])
    assert three["curves"]["sweep"]["settings"]["three_d"] is True


@pytest.mark.parametrize("extra, words", [
    (["--3d", "--floquet", "integrator"], "floquet: 'integrator'"),
    (["--housing", "no_such_housing.npz"], "no_such_housing.npz"),
])
def test_cli_bad_combinations_exit_2_with_one_line(extra, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["steady", *CLI, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1


def test_cli_steady_with_a_housing_file(tmp_path, capsys):
    path = tmp_path / "housing.npz"
    save_superelement(path, SuperElement(np.diag([200.0, 200.0, 20.0]), np.diag([5e9, 5e9, 5e9]),
                                         {"ring": (0, 1, 2)}))
    assert main(["steady", *CLI, "--housing", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["curves"]["sweep"]["settings"]["housing"]
