"""The line spring's partial face contact (docs/three-d-dynamics.md "Partial face contact") in the static
start and in the run summary's energy bookkeeping.

Truths: the closed form of one tilted flank in partial face contact (the triangular load along the face:
the distributed law is exactly that triangle); the conservation of energy (the run summary's balance,
which with a stiffness wave holds the parametric work and with a profile error the error's work, falls
with the step as the integrator's truncation error, h^2 here, only when both are the law's own)."""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator
from fmu_gearbox.physics.params import load_gearset

from .test_dynamics3d import three_d_doc
from .test_dynamics3d_slices import FACE, K_MESH, _doc
from .test_static_start_slices import _centre_compression


def _info_text(sim) -> str:
    """The C model's info lines (the start's notes among them)."""
    return sim.model._lib.info(sim.model._m).decode()


@pytest.mark.parametrize("torque", [100.0, 300.0])
def test_the_line_springs_start_carries_the_flank_force_as_a_triangle(torque):
    """A 30 um lead error over the 20 mm face, the bodies' tilts held (1e13 N m/rad): the flank is in
    partial face contact (F / k below the reach g b / 2), and the start's centre compression is the
    triangle's c(F) for the flank force the torque sets, sun and ring flank alike -- the distributed law
    is that triangle exactly, so to the Newton's round-off (1e-7 of the reach: the held tilts' own
    compliance is 1e-9 of it); the linear start sat at F / k."""
    slope = 30e-6 / FACE
    reach = slope * FACE / 2
    sim = Simulator(load_gearset(_doc(0, lead_um=30.0, stiff_Nm_per_rad=1e13)),
                    SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True))
    assert "static_start.line_face_newton_steps" in _info_text(sim)
    row, out = sim.last_row(), sim.outputs()
    for col, force in ((0, out["f_sun"][0]), (3, out["f_ring"][0])):   # planet 1's sun, ring flank A
        c = row[sim._offsets["deflections"] + col]
        assert force / K_MESH < reach                                       # partial contact
        assert abs(c - _centre_compression(force, slope)) < 1e-7 * reach
        assert abs(force / K_MESH - c) > 0.3 * reach                        # not the linear start's


def test_an_unloaded_misaligned_start_falls_back_to_the_linear_start_with_a_note():
    """No torque and a lead error on the derived supports: the flanks open and close on the load's
    round-off, so the distributed law's Newton does not settle; the start stays the linear law's
    (the run settles the rest) with the note, instead of refusing the run."""
    sim = Simulator(load_gearset(_doc(0, helix_deg=20.0, lead_um=30.0, stiff=False)),
                    SimulationOptions(speed_rpm=1.0, output_torque_Nm=0.0, three_d=True))
    text = _info_text(sim)
    assert "static_start.line_face_unsettled" in text and "line_face_newton_steps" not in text
    assert np.all(np.isfinite(sim.get_state()[1:1 + 2 * sim.model.n_q]))   # q and v


def test_energy_balance_in_partial_contact_with_a_stiffness_wave_and_a_profile_error():
    """The 15 deg set at 300 N m (in partial face contact: K_Hbeta about 4), a trapezoidal stiffness
    wave and a profile error, RK4, 3 mesh periods: the run summary's balance (shaft work + parametric
    work + the error's work = dissipation + change of stored energy) falls like h^2 (measured 2.9e-5,
    8.4e-6, 2.1e-6 J at omega h = 1/2, 1/4, 1/8).  Its parametric work is the distributed law's,
    1/2 (k1 - k0)(E/k)_mean (E/k = u^2 (1 + xi)^3 / 12 in partial contact): the flank law's 1/2 dk c^2
    left 0.0108 J of 0.0153 J out, a residual that did not fall."""
    d = three_d_doc(3, 15.0)
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m].update(model="trapezoidal", transition_fraction=0.1, profile_error_um=[1.0, 0.3])
    gs = load_gearset(d)
    residuals, twins = [], []
    for moh in (0.5, 0.25):
        sim = Simulator(gs, SimulationOptions(speed_rpm=3000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, max_omega_h=moh))
        sim.start_summary(0.0)
        sim.run(3 * sim.mesh_period_s)
        s = sim.summary()
        assert max(s["three_d"]["face_load_factor_sun_planet"]["max"]) > 2.0   # partial face contact
        p = s["power"]
        assert p["parametric_work_J"] > 0.5 * p["dissipated_J"]              # the wave does work
        residuals.append(abs(p["power_balance_residual_J"]))
        # the rows' balance (results.py, its numpy twin reference_3d.line_flank_energies): the same work
        twin = sim.result(discard_s=0.0).power_balance()
        assert twin["parametric_work_J"] == pytest.approx(p["parametric_work_J"], rel=1e-9)
        twins.append(abs(twin["power_balance_residual_J"]))
    assert residuals[1] < 1e-3 * p["parametric_work_J"] and residuals[0] / residuals[1] > 3.0, residuals
    assert twins[1] < 1e-3 * p["parametric_work_J"] and twins[0] / twins[1] > 3.0, twins


def test_the_twins_face_springs_are_line_faces():
    """reference_3d._face_springs (the rows' vectorised E and F_k) against line_face at random faces:
    open, partial and full contact, either tilt."""
    from fmu_gearbox.physics.dynamics import reference_3d as R3
    rng = np.random.default_rng(5)
    a, k = 0.01, 0.5
    c, th = rng.normal(0.0, 2e-6, 200), rng.normal(0.0, 2e-4, 200)
    e, f = R3._face_springs(c, th, a, k)
    for i in range(len(c)):
        o = R3.line_face(c[i], th[i], 0.0, 0.0, a, k, 0.0)
        assert e[i] == pytest.approx(o["E"], rel=1e-12, abs=1e-30) and f[i] == pytest.approx(o["Fk"], rel=1e-12, abs=1e-24)
    assert np.any(e == 0.0) and np.any(np.abs(c) < np.abs(th) * a) and np.any(c > np.abs(th) * a)
