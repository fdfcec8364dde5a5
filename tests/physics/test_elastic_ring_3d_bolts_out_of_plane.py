"""The elastic ring's out-of-plane modes on S >= 3 bolts in the 3-D time-domain model (SimulationOptions
ring_out_of_plane with [elastic_ring] supports; docs/elastic-ring.md "In the 3-D model";
csrc/model/gm_ring_oop.h gmo_bolts): each bolt's axial and tilting spring on the ring's rigid z and
tilts and on the modes' axial deflection and twist at the bolt.  Independent truths: the modal
model's own bolts and meshes (physics/elastic_ring3d.py: kinematics3d at the bolts, elastic_operators,
model3d.mesh_springs) for the static balance of each mode and of the ring's axial force; the coupled
3-D modal model on the same bolts for the spectrum; the in-plane-only run on the same bolts as the
stiff-rim limit (1/E); the energy balance (h^2, the turning frame's power included); a spur set,
where nothing loads the modes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics import model3d as m3
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.elastic_ring import elastic_ring_data
from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, elastic_operators, elastic_ring_modes3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.ring_out_of_plane import free_out_of_plane_modes, out_of_plane_ring_data

from .dynamics_helpers import energy_record
from .peaks import assert_rings_at
from .test_dynamics3d import undamped
from .test_elastic_ring_3d_bolts import K_AX, K_TILT, bolted_doc
from .test_elastic_ring_3d_out_of_plane import _turn

Z_HAT = np.array([0.0, 0.0, 1.0])


def _oop_modes(gs):
    data = elastic_ring_data(gs)
    return data, free_out_of_plane_modes(out_of_plane_ring_data(gs, data).section, data.nodal_diameters)


def _sim(gs, **opts):
    base = dict(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True, ring_out_of_plane=True)
    return Simulator(gs, SimulationOptions(**{**base, **opts}))


# -- 1. static start: each mode's and the ring's axial balance with the modal model's bolts ---------------

@pytest.mark.parametrize("supports", [3, 6])
def test_static_start_balances_the_modes_and_the_axial_load_on_the_modal_models_bolts(supports):
    """At the static start of a 15 deg helix on S bolts, per out-of-plane mode j
        omega_j^2 q_j + sum_b [k_ax w_b (z . d_j(P_b)) + k_tilt phi_b (e_t . rot_j(P_b))] = mesh load_j
    (w_b, phi_b: the bolt's axial deflection and twist from the modal model's kinematics3d of the
    ring body and elastic_operators at the bolt P_b = R e_r(phi_b); the mesh load as the held-ring
    test projects the recorded flank forces and tilting moments), and the bolts' axial forces sum to
    the ring meshes' axial force.  On 3 bolts the n = 3 modes move every bolt alike, so their axial
    deflection enters the ring's axial balance (the cross term on z)."""
    gs = load_gearset(bolted_doc(15.0, supports=supports))
    sim = _sim(gs)
    out = sim.outputs()
    q = sim.get_state()[1:1 + sim.n_q]
    data, modes = _oop_modes(gs)
    no = len(modes)
    qo = out["ring_modal_q"][-no:]
    assert np.abs(qo).max() > 1e-9
    stage = m3.stage3d(gs)
    lumped = m3.build_model3d(gs)
    kin = m3.kinematics3d(gs, lumped)
    cb = math.cos(stage.base_helix_angle_rad)
    R = data.section.radius_m
    # the ring's rigid z and tilts in the modal model's (housing) axes: the kernel's are the carrier frame's
    nqp = sim.n_q - sim.model.n_out_of_plane - sim.model.n_ring_modes
    z, t1, t2 = q[nqp + 3:nqp + 6]
    Q = np.zeros(lumped.n_dof)
    ring = m3.body_of("ring")
    Q[m3.index3d(ring, 3)] = z
    Q[m3.index3d(ring, 4):m3.index3d(ring, 5) + 1] = _turn([t1, t2, 0.0], q[2])[:2]
    bolt_load, axial = np.zeros(no), 0.0
    for phi in data.support_angles_rad:
        e_r, e_t = np.array([math.cos(phi), math.sin(phi), 0.0]), np.array([-math.sin(phi), math.cos(phi), 0.0])
        d, rot = elastic_operators([], modes, R, phi, R, 0.0)
        w_b = Z_HAT @ kin.displacement(ring, R * e_r) @ Q + Z_HAT @ d @ qo
        phi_b = e_t @ kin.rotation_of(ring) @ Q + e_t @ rot @ qo
        bolt_load += K_AX * w_b * (Z_HAT @ d) + K_TILT * phi_b * (e_t @ rot)
        axial += K_AX * w_b
    shift = -(q[5] - q[2])
    mesh_load = np.zeros(no)
    for s in m3.mesh_springs(gs, stage, kin, "ring_planet"):
        psi = lumped.planet_angles_rad[s.planet]
        d, rot = elastic_operators([], modes, R, psi + shift, float(np.hypot(*s.point[:2])), float(s.point[2]))
        d = np.array([_turn(col, -shift) for col in d.T]).T
        rot = np.array([_turn(col, -shift) for col in rot.T]).T
        if s.kind == "normal":
            mesh_load -= out["f_ring"][s.planet] * (s.direction @ d) / cb
        else:
            mesh_load -= out["tilting_moment_ring_planet_Nm"][s.planet] * (s.direction @ rot)
    w2 = np.array([m.omega_rad_s ** 2 for m in modes])
    scale = np.abs(w2 * qo).max()
    assert np.abs(bolt_load).max() > 1e-3 * scale          # the bolts do load the modes
    np.testing.assert_allclose(w2 * qo + bolt_load, mesh_load, rtol=0, atol=1e-6 * scale)
    f_ax = out["axial_force_ring_planet_N"].sum()
    assert abs(abs(axial) - abs(f_ax)) < 1e-6 * abs(f_ax), (axial, f_ax)


# -- 2. the coupled modal model on the same bolts --------------------------------------------------------

def test_free_vibration_on_bolts_holds_the_coupled_out_of_plane_ring_frequencies():
    """A 3 deg helix at a crawl on 6 bolts, every damper off, the 2-nodal-diameter out-of-plane
    bending mode struck: its coordinate rings at the frequencies of the coupled 3-D modal model on the
    same bolts (elastic_ring_modes3d, both its ring expansions) in that ring family, each a peak of the
    zero-padded, windowed spectrum within a quarter of the run's resolution 1 / T.  Changed with the
    line spring's partial face contact: the modal model linearises the full-contact law, and at 15 deg
    (before) the helix's moments lift half the face at rest (K_Hbeta about 4, as the face slices
    confirm); at 3 deg the set is in full face contact."""
    gs = load_gearset(undamped(bolted_doc(3.0)))
    sim = _sim(gs, speed_rpm=0.05, output_torque_Nm=200.0, ring_damping_ratio=0.0)
    _, modes = _oop_modes(gs)
    j = next(i for i, m in enumerate(modes) if (m.n, m.branch, m.orientation) == (2, "bending", "cos"))
    targets = [m.frequency_hz for m in elastic_ring_modes3d(build_elastic_ring_model3d(gs))
               if m.ring_family == "2-nodal-diameter out-of-plane bending"]
    assert len(targets) >= 2
    state = sim.get_state()
    state[1 + sim.n_q - len(modes) + j] += 1e-7
    sim.set_state(state)
    duration = 0.05
    sim.run(duration, chunk_s=duration / 10)
    rows = sim.rows()
    x = rows[:, sim.ring_columns["q"] + sim.model.n_ring_modes - len(modes) + j]
    assert_rings_at(rows[:, 0], x, targets, min_share=0.02)


# -- 3. the stiff rim: the in-plane-only run on the same bolts ------------------------------------------

def _static(gs, out_of_plane):
    sim = _sim(gs, ring_out_of_plane=out_of_plane)
    o = sim.outputs()
    return np.concatenate([o["f_ring"], o["axial_force_ring_planet_N"], o["tilting_moment_ring_planet_Nm"] / 0.05])


def test_stiff_rim_on_bolts_out_of_plane_modes_vanish_like_one_over_E():
    """15 deg helix, 6 bolts: the static start's ring-mesh forces, axial forces and tilting moments
    with the out-of-plane modes approach the in-plane-only run's on the same bolts as the rim
    stiffens 10, 100, 1000 times, the difference falling by the stiffness ratio."""
    factors = (10.0, 100.0, 1000.0)
    errors = []
    for factor in factors:
        gs = load_gearset(bolted_doc(15.0, youngs_modulus_Pa=206e9 * factor))
        with_oop, without = _static(gs, True), _static(gs, False)
        errors.append(np.abs(with_oop - without).max() / np.abs(without).max())
    ratios = [a / b / (g / f) for a, b, f, g in zip(errors, errors[1:], factors, factors[1:])]
    assert errors[0] > 1e-6, errors
    assert all(0.8 < r < 1.25 for r in ratios), (errors, ratios)


# -- 4. energy ---------------------------------------------------------------------------------------------

def _energy_closure(max_omega_h, supports=3):
    gs = load_gearset(undamped(bolted_doc(12.0, supports=supports)))
    sim = _sim(gs, output_torque_Nm=200.0, max_omega_h=max_omega_h, ring_damping_ratio=0.0)
    o = sim._offsets["scalars"]
    e_static = sim.last_row()[o + 3:o + 5].sum()
    ne, n3, nq = sim.model.n_ring_modes, sim.model.n_out_of_plane, sim.n_q
    nqp = nq - n3 - ne
    _, modes = _oop_modes(gs)
    state = sim.get_state()
    rng = np.random.default_rng(5)
    state[1 + nqp + 3:1 + nqp + 6] += rng.normal(size=3) * [2e-7, 1e-5, 1e-5]   # the ring's z, tilts
    state[1 + nq - len(modes):1 + nq] += rng.normal(size=len(modes)) * 3e-8
    sim.set_state(state)
    sim.run(0.002, chunk_s=0.001)
    rows = sim.rows()
    t, energy, w_ext, w_diss = energy_record(rows, o)
    closure = energy - energy[0] - (w_ext - w_diss)
    return np.max(np.abs(closure)) / (energy[0] - e_static)


def test_energy_closes_as_h_squared_on_bolts_with_the_out_of_plane_modes_struck():
    """12 deg helix on 3 bolts at 1000 rpm, every damper off, the ring's z, tilts and out-of-plane
    modes struck: shaft work = change of stored energy (the bolts' cross terms included), the
    residual of Verlet's step falling as h^2 (ratio 4 within 25 % per halving).  The tilts being the
    carrier frame's, the bolts' energy depends on the carrier angle: without that power in the
    record the residual would not fall so."""
    coarse, fine = _energy_closure(0.5), _energy_closure(0.25)
    assert coarse < 2e-2, coarse
    assert 3.0 < coarse / fine < 5.0, (coarse, fine)


# -- 5. spur, stations symmetric: nothing loads the modes --------------------------------------------------

@pytest.mark.parametrize("integrator", ["verlet", "rk4"])
def test_spur_on_bolts_out_of_plane_modes_stay_zero_and_the_rest_is_the_in_plane_run(integrator):
    """Spur on 6 bolts, stations symmetric: the out-of-plane modes stay at round-off and every other
    column is the in-plane-only run's on the same bolts (same step) to 1e-10 of its scale."""
    gs = load_gearset(bolted_doc(0.0))
    sims = [_sim(gs, speed_rpm=1500.0, output_torque_Nm=200.0, integrator=integrator, ring_out_of_plane=flag)
            for flag in (False, True)]
    h = 0.9 * min(s.max_step_s for s in sims)
    for s in sims:
        s.run(200 * h, chunk_s=h)
    r0, r1 = (s.rows() for s in sims)
    n, ne, no = 3, sims[0].model.n_ring_modes, sims[1].model.n_ring_modes - sims[0].model.n_ring_modes
    c1 = sims[1].ring_columns
    oop = np.r_[[c1[x] + ne + i for x in ("q", "v", "a") for i in range(no)], c1["outputs"] + 2 * n + np.arange(2 * n)]
    assert no == 15 and np.abs(r1[:, oop]).max() < 1e-15
    rest = np.setdiff1d(np.arange(r1.shape[1]), oop)
    assert r0.shape == (r1.shape[0], rest.size)
    scale = np.abs(r0).max(axis=0)
    real = scale > 1e-12
    assert real.sum() > 0.6 * real.size
    assert np.max(np.abs(r1[:, rest][:, real] - r0[:, real]) / scale[real]) < 1e-10
    assert max(np.abs(r1[:, rest][:, ~real]).max(), np.abs(r0[:, ~real]).max()) < 1e-12


# -- 6. a saved state resumes the run -----------------------------------------------------------------------

def test_a_saved_state_on_bolts_resumes_the_run_bit_for_bit():
    """15 deg helix on 6 bolts with the out-of-plane modes (their state: coordinates, velocities and
    the Verlet tail's predicted velocities): a run continued from a state saved halfway, in a new
    Simulator, ends in the state of the run that went through, to the bit."""
    gs = load_gearset(bolted_doc(15.0))
    through, resumed = _sim(gs, speed_rpm=500.0), _sim(gs, speed_rpm=500.0)
    h = through.max_step_s
    U = through.model.default_inputs()
    through.model.advance(40 * h, U)
    half = through.model.get_state()
    through.model.advance(40 * h, U)
    resumed.model.set_state(half)
    resumed.model.advance(40 * h, U)
    end = through.model.get_state()
    no = len(_oop_modes(gs)[1])
    assert np.abs(end[1 + through.n_q - no:1 + through.n_q]).max() > 1e-9     # the modes do move
    assert np.array_equal(resumed.model.get_state(), end)
