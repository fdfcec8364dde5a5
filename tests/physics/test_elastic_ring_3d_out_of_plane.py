"""The elastic ring's out-of-plane modes in the 3-D time-domain model (SimulationOptions
ring_out_of_plane; docs/elastic-ring.md "In the 3-D model"), against independent truths: the
free-ring out-of-plane modes (physics/ring_out_of_plane.py) under the recorded ring-mesh forces and
tilting moments, projected here through the modal model's own springs (model3d.mesh_springs,
elastic_ring3d.elastic_operators), not the kernel's coefficients; the coupled 3-D modal model's
out-of-plane ring frequency in a free vibration; the in-plane-only run as the stiff-rim limit (error
falling like 1/E); a spur set, where nothing loads the modes; the energy balance with every damper off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics import model3d as m3
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.elastic_ring import elastic_ring_data
from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, elastic_operators, elastic_ring_modes3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.ring_out_of_plane import free_out_of_plane_modes, out_of_plane_ring_data

from .dynamics_helpers import energy_record
from .peaks import assert_rings_at
from .test_dynamics3d import undamped
from .test_elastic_ring_3d import ring3d_doc


def _oop_modes(gs):
    data = elastic_ring_data(gs)
    return data, free_out_of_plane_modes(out_of_plane_ring_data(gs, data).section, data.nodal_diameters)


def _turn(vec, angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vec[0] - s * vec[1], s * vec[0] + c * vec[1], vec[2]])


# -- 1. static start: the free ring under the recorded mesh loads ----------------------------------------

@pytest.mark.parametrize("helix_deg", [0.0, 20.0])
def test_static_out_of_plane_deflection_is_the_free_ring_under_the_axial_forces_and_moments(helix_deg):
    """At the static start (ring held as a whole) each out-of-plane modal coordinate is
    q_j = -sum_k (F_k n_k . d_j(P_k) / cos beta_b + M_k a_k . rot_j(theta_k)) / omega_j^2: F_k, M_k
    the recorded loaded ring-flank force and tilting moment of planet k, n_k, a_k the modal model's
    normal and tilt axis of that mesh (model3d.mesh_springs), d_j, rot_j the free mode's displacement
    at the pitch point and its section's rotation at the material angle theta_k.  Spur: the moments
    alone, which vanish: the pin error tilts nothing."""
    gs = load_gearset(ring3d_doc(helix_deg))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True,
                                          ring_out_of_plane=True))
    assert sim.data.info["loaded_flank"] == "A"
    out = sim.outputs()
    q = sim.get_state()[1:1 + sim.n_q]
    data, modes = _oop_modes(gs)
    assert np.all(out["f_ring_back"] == 0.0)          # the back flanks are open: flank A's loads only
    stage = m3.stage3d(gs)
    lumped = m3.build_model3d(gs)
    kin = m3.kinematics3d(gs, lumped)
    cb = math.cos(stage.base_helix_angle_rad)
    R = data.section.radius_m
    shift = -(q[5] - q[2])                            # material angle = planet angle + shift
    load = np.zeros(len(modes))
    for s in m3.mesh_springs(gs, stage, kin, "ring_planet"):
        k = s.planet
        psi = lumped.planet_angles_rad[k]
        d, rot = elastic_operators([], modes, R, psi + shift, float(np.hypot(*s.point[:2])), float(s.point[2]))
        d = np.array([_turn(col, -shift) for col in d.T]).T       # the mode's frame back to the planet's
        rot = np.array([_turn(col, -shift) for col in rot.T]).T
        if s.kind == "normal":
            load -= out["f_ring"][k] * (s.direction @ d) / cb
        else:
            load -= out["tilting_moment_ring_planet_Nm"][k] * (s.direction @ rot)
    expected = load / np.array([m.omega_rad_s ** 2 for m in modes])
    got = out["ring_modal_q"][-len(modes):]
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max())
    # a real load when helical; spur (stations symmetric): nothing tilts, the modes stay at round-off
    assert np.abs(expected).max() > 1e-9 if helix_deg else np.abs(got).max() < 1e-20
    # the recorded axial deflection and twist at the mesh points are the modes' sums there
    theta = np.asarray(lumped.planet_angles_rad) + shift
    np.testing.assert_allclose(out["ring_axial_deflection_m"], [sum(m.axial(t) * x for m, x in zip(modes, got))
                                                                for t in theta], rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(out["ring_twist_rad"], [sum(m.twist(t) * x for m, x in zip(modes, got))
                                                       for t in theta], rtol=1e-9, atol=1e-15)


# -- 2. the coupled modal model's out-of-plane ring frequency -------------------------------------------

# The linear modal models (full face contact: the flank law and the tilting spring) hold for a set in full
# face contact at rest.  At 15 deg on the derived supports the helix's overturning moments tilt the
# bodies until half the face lifts (K_Hbeta 4.1: the line spring's partial face contact, which the face
# slices confirm, 3.9 / 4.05 at n = 16 / 32), so those small oscillations are not the modal model's;
# at 3 deg K_Hbeta is 1.5 (|th| a = c / 2: full contact with margin).
HELIX_FULL_DEG = 3.0

def test_free_vibration_holds_the_coupled_out_of_plane_ring_frequencies():
    """A helical set at a crawl, constant mesh stiffness, every damper off: the 2-nodal-diameter
    out-of-plane bending mode struck, its coordinate rings at the three frequencies the coupled 3-D
    modal model (elastic_ring_modes3d) gives that ring family (mixed with the carrier's and planets'
    tilts: 880, 1483, 2492 Hz for this set), each a peak of the zero-padded, windowed spectrum
    within a quarter of the run's frequency resolution 1 / T.  Changed with the line spring's partial
    face contact: a 3 deg helix (HELIX_FULL_DEG: full face contact at rest), 15 deg before."""
    gs = load_gearset(undamped(ring3d_doc(HELIX_FULL_DEG)))
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True,
                                          ring_out_of_plane=True, ring_damping_ratio=0.0))
    _, modes = _oop_modes(gs)
    j = next(i for i, m in enumerate(modes) if (m.n, m.branch, m.orientation) == (2, "bending", "cos"))
    targets = [m.frequency_hz for m in elastic_ring_modes3d(build_elastic_ring_model3d(gs))
               if m.ring_family == "2-nodal-diameter out-of-plane bending"]
    assert len(targets) >= 3
    state = sim.get_state()
    state[1 + sim.n_q - len(modes) + j] += 1e-7
    sim.set_state(state)
    duration = 0.05
    sim.run(duration, chunk_s=duration / 10)
    rows = sim.rows()
    x = rows[:, sim.ring_columns["q"] + sim.model.n_ring_modes - len(modes) + j]
    assert_rings_at(rows[:, 0], x, targets, min_share=0.05)


# -- 3. the stiff rim: the in-plane-only run ------------------------------------------------------------

def _static_loads(gs, out_of_plane):
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True,
                                          ring_out_of_plane=out_of_plane))
    o = sim.outputs()
    return np.concatenate([o["f_ring"], o["axial_force_ring_planet_N"], o["tilting_moment_ring_planet_Nm"] / 0.05])


def test_stiff_rim_out_of_plane_modes_vanish_like_one_over_E():
    """A helical set (15 deg) with a pin error: the ring-mesh forces, axial forces and tilting
    moments at the static start with the out-of-plane modes approach the in-plane-only run's as the
    rim stiffens 10, 100, 1000 times, the difference falling by the stiffness ratio."""
    factors = (10.0, 100.0, 1000.0)
    errors = []
    for factor in factors:
        gs = load_gearset(ring3d_doc(15.0, youngs_modulus_Pa=206e9 * factor))
        with_oop, without = _static_loads(gs, True), _static_loads(gs, False)
        errors.append(np.abs(with_oop - without).max() / np.abs(without).max())
    ratios = [a / b / (g / f) for a, b, f, g in zip(errors, errors[1:], factors, factors[1:])]
    assert errors[0] > 1e-6, errors
    assert all(0.8 < r < 1.25 for r in ratios), (errors, ratios)


# -- 4. spur, stations symmetric: nothing loads the modes ------------------------------------------------

@pytest.mark.parametrize("integrator", ["verlet", "rk4"])
def test_spur_out_of_plane_modes_stay_zero_and_the_rest_is_the_in_plane_run(integrator):
    """Spur with the stations symmetric about the mesh plane: nothing tilts, so the out-of-plane
    modes stay at the static solve's round-off and every other column of the rows is the
    in-plane-only run's (both stepped with the same step: the out-of-plane modes change the step
    bound) to 1e-10 of its largest value; the columns that are round-off in both (the 3-D model's
    out-of-plane coordinates, tilting moments, axial forces: 1e-17 and less) stay below 1e-12."""
    gs = load_gearset(ring3d_doc())
    opts = dict(speed_rpm=1500.0, output_torque_Nm=200.0, three_d=True, integrator=integrator)
    sims = [Simulator(gs, SimulationOptions(ring_out_of_plane=flag, **opts)) for flag in (False, True)]
    h = 0.9 * min(s.max_step_s for s in sims)
    for s in sims:
        s.run(300 * h, chunk_s=h)
    r0, r1 = (s.rows() for s in sims)
    n, ne, no = 3, sims[0].model.n_ring_modes, sims[1].model.n_ring_modes - sims[0].model.n_ring_modes
    c1 = sims[1].ring_columns
    oop = np.r_[[c1[x] + ne + i for x in ("q", "v", "a") for i in range(no)], c1["outputs"] + 2 * n + np.arange(2 * n)]
    assert no == 1 + 2 + 4 * 3 and np.abs(r1[:, oop]).max() < 1e-15
    rest = np.setdiff1d(np.arange(r1.shape[1]), oop)
    assert r0.shape == (r1.shape[0], rest.size)
    scale = np.abs(r0).max(axis=0)
    real = scale > 1e-12
    assert real.sum() > 0.6 * real.size
    assert np.max(np.abs(r1[:, rest][:, real] - r0[:, real]) / scale[real]) < 1e-10
    assert max(np.abs(r1[:, rest][:, ~real]).max(), np.abs(r0[:, ~real]).max()) < 1e-12
    assert np.max(np.abs(r0[:, c1["q"]:c1["q"] + ne])) > 1e-9      # the in-plane modes do move


# -- 5. energy --------------------------------------------------------------------------------------------

def _energy_closure(max_omega_h):
    gs = load_gearset(undamped(ring3d_doc(12.0)))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=200.0, three_d=True,
                                          ring_out_of_plane=True, max_omega_h=max_omega_h, ring_damping_ratio=0.0))
    o = sim._offsets["scalars"]
    e_static = sim.last_row()[o + 3:o + 5].sum()
    _, modes = _oop_modes(gs)
    state = sim.get_state()
    rng = np.random.default_rng(5)
    kick = rng.normal(size=len(modes)) * 3e-8
    state[1 + sim.n_q - len(modes):1 + sim.n_q] += kick
    sim.set_state(state)
    sim.run(0.002, chunk_s=0.001)
    rows = sim.rows()
    t, energy, w_ext, w_diss = energy_record(rows, o)
    disturbance = energy[0] - e_static
    struck = 0.5 * np.sum((np.array([m.omega_rad_s for m in modes]) * kick) ** 2)
    assert 0.5 * disturbance < struck <= 1.0001 * disturbance     # the modes carry the disturbance
    closure = energy - energy[0] - (w_ext - w_diss)
    return np.max(np.abs(closure)) / disturbance


def test_energy_closes_as_h_squared_with_the_out_of_plane_modes_struck():
    """Every damper off, the out-of-plane modes struck, the planets turning through the ring's shape
    (1000 rpm): shaft work = change of kinetic and strain energy (the modes', their mesh springs' and
    tilting springs' included), the residual of Verlet's step falling as h^2 (half the step: a
    quarter; the ratio 4 within 25 %).  Without the rows' torque on the ring's and carrier's rotation
    (d row / d theta) the residual would not fall so (measured: ratio 1.8)."""
    coarse, fine = _energy_closure(0.5), _energy_closure(0.25)
    assert coarse < 2e-2, coarse
    assert 3.0 < coarse / fine < 5.0, (coarse, fine)


# -- 6. what is refused -------------------------------------------------------------------------------------

def test_out_of_plane_modes_need_the_three_d_elastic_ring_with_one_helix():
    with pytest.raises(ParameterError, match=r"ring_out_of_plane: .*three_d=True"):
        SimulationOptions(ring_out_of_plane=True)
    with pytest.raises(ParameterError, match=r"ring_out_of_plane: needs the elastic ring"):
        Simulator(load_gearset(ring3d_doc(elastic=False)), SimulationOptions(three_d=True, ring_out_of_plane=True))
    d = ring3d_doc(15.0)
    d["three_d"]["face_slices"] = 4
    with pytest.raises(ParameterError, match=r"face_slices with ring_out_of_plane"):
        Simulator(load_gearset(d), SimulationOptions(three_d=True, ring_out_of_plane=True))
    with pytest.raises(ParameterError, match=r"leaves no out-of-plane ring mode"):
        Simulator(load_gearset(ring3d_doc(15.0)), SimulationOptions(three_d=True, ring_out_of_plane=True,
                                                                     ring_cutoff_hz=1000.0))


def test_the_gear_set_key_asks_for_the_modes_and_the_option_overrides_it():
    """[elastic_ring] out_of_plane = true runs the run SimulationOptions(ring_out_of_plane=True) runs,
    bit for bit; the option's False wins over the key (the in-plane run, bit for bit); the planar
    model and the rigid ring ignore the key; a face-sliced set is refused naming the key."""
    def run(doc, **options):
        sim = Simulator(load_gearset(doc), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, **options))
        return sim, sim.advance(2e-4)
    on, off = ring3d_doc(20.0, nodal_diameters=3, out_of_plane=True), ring3d_doc(20.0, nodal_diameters=3)
    sim_key, by_key = run(on, three_d=True)
    sim_opt, by_option = run(off, three_d=True, ring_out_of_plane=True)
    assert sim_key.options.ring_out_of_plane is True and sim_key.model.n_ring_modes == 22   # 11 + 11 (n <= 3)
    np.testing.assert_array_equal(by_key["ring_modal_q"], by_option["ring_modal_q"])
    np.testing.assert_array_equal(by_key["ring_twist_rad"], by_option["ring_twist_rad"])
    assert np.abs(by_key["ring_twist_rad"]).max() > 0.0
    sim_over, overridden = run(on, three_d=True, ring_out_of_plane=False)
    _, in_plane = run(off, three_d=True)
    assert sim_over.model.n_ring_modes == 11 and "ring_twist_rad" not in overridden
    np.testing.assert_array_equal(overridden["ring_modal_q"], in_plane["ring_modal_q"])
    planar, _ = run(on)
    assert planar.options.ring_out_of_plane is False and planar.model.n_ring_modes == 11
    rigid, _ = run(ring3d_doc(20.0, elastic=False) | {"elastic_ring": {"out_of_plane": True}}, three_d=True)
    assert rigid.options.ring_out_of_plane is False and rigid.model.n_ring_modes == 0
    on["three_d"]["face_slices"] = 4
    with pytest.raises(ParameterError, match=r"face_slices with \[elastic_ring\] out_of_plane = true"):
        run(on, three_d=True)


# -- 7. the run summary ---------------------------------------------------------------------------------------

def test_run_summary_folds_the_axial_deflection_and_twist_as_the_rows_record_them():
    """The run summary's elastic_ring block gains the axial deflection and the twist per planet; its
    extremes are the recorded rows' (every step is a sample), its means theirs to the sampling."""
    sim = Simulator(load_gearset(ring3d_doc(20.0)), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0,
                                                                      three_d=True, ring_out_of_plane=True))
    sim.start_summary(0.0)
    sim.run(3 * sim.mesh_period_s)
    block = sim.summary()["elastic_ring"]
    rows, at = sim.rows(), sim.ring_columns["outputs"]
    for i, name in enumerate(("radial_deflection_m", "tangential_deflection_m", "axial_deflection_m", "twist_rad")):
        values = rows[:, at + 3 * i:at + 3 * i + 3]
        span = np.ptp(values, axis=0).max()
        assert span > 0.0
        np.testing.assert_allclose(block[name]["max"], values.max(axis=0), rtol=1e-12)
        np.testing.assert_allclose(block[name]["min"], values.min(axis=0), rtol=1e-12)
        np.testing.assert_allclose(block[name]["mean"], values.mean(axis=0), atol=1e-2 * span)
