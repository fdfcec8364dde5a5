"""The elastic ring on S >= 3 bolts in the 3-D time-domain model (docs/elastic-ring.md, "In the
3-D model"): in plane the planar kernel's bolts (gm_ring.h), out of plane the bolts' axial and
tilting springs on the ring's rigid z and tilts in place of its [three_d.ring] supports (the
in-plane modes have no axial or twist motion on the neutral axis).  Independent truths: the bolts'
axial springs carry the helical meshes' axial load (statics), the coupled 3-D modal model with
bolts (physics/elastic_ring3d.py, its in-plane modes) for the spectrum, the rigid ring on the
bolts' lumped equivalent as the stiff-rim limit (1/E), the energy balance (h^2), the planar elastic
ring on the same bolts for a spur set.
"""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics import layout as L
from fmu_gearbox.physics.elastic_ring import elastic_ring_data, free_ring_modes
from fmu_gearbox.physics.elastic_ring3d import assemble_elastic_ring3d, elastic_ring_modes3d
from fmu_gearbox.physics.model3d import build_model3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.ring_out_of_plane import out_of_plane_ring_data

from .dynamics_helpers import energy_record
from .peaks import assert_rings_at
from .test_dynamics3d import undamped
from .test_elastic_ring_3d import ring3d_doc, start_from_planar

K_AX, K_TILT = 4e7, 2e4    # per bolt [N/m, N m/rad]: not the [three_d.ring] supports' share (those would give 1e8 / 6)


def bolted_doc(helix_deg=15.0, supports=6, **ring) -> dict:
    d = ring3d_doc(helix_deg, supports=supports, support_radial_stiffness_N_per_m=3e7,
                   support_tangential_stiffness_N_per_m=2e7,
                   support_axial_stiffness_N_per_m=K_AX, support_tilting_stiffness_Nm_per_rad=K_TILT, **ring)
    d["three_d"] = {"ring": {"axial_stiffness_N_per_m": 5e9, "tilting_stiffness_Nm_per_rad": 1e9}}
    return d


def _ring_oop(sim):
    """The ring's z, theta_1, theta_2 (kernel order: planar, then z, theta_1, theta_2 per body, the ring second)."""
    nqp = sim.n_q - sim.model.n_out_of_plane - sim.model.n_ring_modes
    q = sim.get_state()[1:1 + sim.n_q]
    return q[nqp + 3:nqp + 6]


def test_the_bolts_carry_the_axial_mesh_load_not_the_ring_bearing():
    """Static start of a 15 deg helix: the ring's axial displacement is the ring meshes' axial force
    over the bolts' S k_ax (the [three_d.ring] axial spring, 125 x stiffer, is replaced)."""
    gs = load_gearset(bolted_doc())
    sim = Simulator(gs, SimulationOptions(speed_rpm=100.0, output_torque_Nm=300.0, three_d=True))
    f_ax = sim.outputs()["axial_force_ring_planet_N"].sum()
    z = _ring_oop(sim)[0]
    assert abs(f_ax) > 10.0
    assert abs(abs(z) * 6 * K_AX - abs(f_ax)) < 1e-6 * abs(f_ax), (z * 6 * K_AX, f_ax)
    # the ring's recorded axial support force is the bolts' (their equivalent spring's): the load
    assert sim.outputs()["axial_support_force_N"][1] == pytest.approx(f_ax, rel=1e-9)


def test_free_vibration_holds_the_modal_models_frequencies_on_bolts():
    """A 3 deg helix at a crawl, every damper off, the ring struck in tilt: its tilt coordinate rings
    at the frequencies of the coupled 3-D modal model on the same bolts (its in-plane ring modes, the
    kernel's) whose ring tilt carries > 10 % of the kinetic energy, each
    a peak of the zero-padded, windowed spectrum within a quarter of the run's resolution 1 / T.
    (The ring's axial mode mixes with the members' rotations, which the run holds at its speed and
    the modal model leaves free: held as a whole too it is 0.25 % off, so it is not compared.)
    Changed with the line spring's partial face contact: the modal model is the full-contact law's
    linearisation, and at 15 deg the helix's moments lift half the face at rest (K_Hbeta about 4, as the
    face slices confirm); at 3 deg the set is in full face contact (15 deg before: 1666, 1824 Hz)."""
    gs = load_gearset(undamped(bolted_doc(helix_deg=3.0)))
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True,
                                          ring_damping_ratio=0.0))
    data = elastic_ring_data(gs)
    lumped = build_model3d(gs)
    model = assemble_elastic_ring3d(gs, lumped, data, out_of_plane_ring_data(gs, data),
                                    free_ring_modes(data.section, data.nodal_diameters), [])
    tilts = (6 * 1 + 4, 6 * 1 + 5)    # model3d: the ring (body 1), its theta_1, theta_2
    mass = model.mass

    def ring_tilt_share(m):   # the ring's tilt's share of the mode's kinetic energy
        return max(sum(mass[i, i] * s[i] ** 2 for i in tilts) / (s @ mass @ s) for s in m.shapes.T)

    targets = [m.frequency_hz for m in elastic_ring_modes3d(model) if m.frequency_hz > 1.0 and ring_tilt_share(m) > 0.1]
    assert len(targets) >= 2
    state = sim.get_state()
    nqp = sim.n_q - sim.model.n_out_of_plane - sim.model.n_ring_modes
    state[1 + nqp + 4] += 1e-6    # the ring's theta_1
    sim.set_state(state)
    duration = 0.05
    sim.run(duration, chunk_s=duration / 5)
    rows = sim.rows()
    x = rows[:, sim.three_d_columns["q"] + 4]
    assert_rings_at(rows[:, 0], x, targets, min_share=0.02)


def _rigid_equivalent_doc(d):
    """The rigid ring on the bolts' lumped equivalent (S = 6 equally spaced on the neutral radius R)."""
    gs = load_gearset(d)
    data = elastic_ring_data(gs)
    k_trans, k_u = data.rigid_equivalent_supports(gs.geometry.base_radius_m["ring"])
    k_ax, k_tilt = out_of_plane_ring_data(gs, data).rigid_equivalent_supports(data.supports)
    r = ring3d_doc(15.0, elastic=False)
    r["ring"]["bearing_stiffness_N_per_m"] = k_trans
    r["ring"]["torsional_stiffness_N_per_m"] = k_u
    r["three_d"] = {"ring": {"axial_stiffness_N_per_m": k_ax, "tilting_stiffness_Nm_per_rad": 0.5 * k_tilt,
                             "bearing_a_mm": 0.0, "bearing_b_mm": 0.0}}
    return r


def _forces(d):
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True))
    out = sim.outputs()
    return np.concatenate([out["f_ring"], out["axial_force_ring_planet_N"], _ring_oop(sim) * [1e8, 1e6, 1e6]])


def test_stiff_rim_on_bolts_tends_to_the_rigid_ring_on_their_lumped_equivalent():
    """The rim 10, 100, 1000 x stiffer: the static start's ring-mesh forces, axial forces and the
    ring's z and tilts (scaled to newtons by the bolts' order of stiffness) approach the rigid ring's
    on the bolts' rigid equivalent (S (k_r + k_t) / 2, S k_ax, S (k_ax R^2 + k_tilt) / 2 at the
    mid-plane), the error falling by the stiffness ratio (from 100 x on: the first decade is not yet
    first order in 1/E on these soft bolts)."""
    reference = _forces(_rigid_equivalent_doc(bolted_doc()))
    scale = np.abs(reference[:3]).max()
    factors = (10.0, 100.0, 1000.0, 4000.0)
    errors = [np.abs(_forces(bolted_doc(youngs_modulus_Pa=206e9 * f)) - reference).max() / scale for f in factors]
    ratios = [a / b / (g / f) for a, b, f, g in zip(errors, errors[1:], factors, factors[1:])]
    assert errors[0] > 1e-3 and errors[-1] < 3e-5
    # the bolts (3e7 N/m) are soft against the rim between them: 1/E from 100 x on (10 -> 100: 0.46)
    assert all(0.8 < r < 1.25 for r in ratios[1:]), (errors, ratios)
    assert all(r > 0.4 for r in ratios), (errors, ratios)


def _energy_residual(max_omega_h, speed_rpm=1000.0, integrator="verlet"):
    gs = load_gearset(undamped(bolted_doc(12.0)))
    sim = Simulator(gs, SimulationOptions(speed_rpm=speed_rpm, output_torque_Nm=200.0, three_d=True,
                                          max_omega_h=max_omega_h, ring_damping_ratio=0.0, integrator=integrator))
    o = sim._offsets["scalars"]
    e_static = sim.last_row()[o + 3:o + 5].sum()
    ne, n3, nq = sim.model.n_ring_modes, sim.model.n_out_of_plane, sim.n_q
    nqp = nq - n3 - ne
    state = sim.get_state()
    rng = np.random.default_rng(5)
    state[1 + nqp:1 + nqp + n3] += rng.normal(size=n3) * np.tile([2e-7, 1e-5, 1e-5], n3 // 3)
    state[1 + nqp + n3:1 + nq] += rng.normal(size=ne) * 1e-8
    sim.set_state(state)
    sim.run(0.002)
    rows = sim.rows()
    t, energy, w_ext, w_diss = energy_record(rows, o)
    closure = energy - energy[0] - (w_ext - w_diss)
    return np.max(np.abs(closure)) / (energy[0] - e_static)


def test_energy_balance_on_bolts_closes_as_h_squared():
    """A 12 deg helix on bolts, constant meshes, every damper off, tilts, axial motion and the ring's
    modes struck: shaft work - change of stored energy (the bolts' springs included) falls as h^2
    under Verlet at 1000 rpm (ratio 3-5 per halving; held as a whole the same run's residual is
    larger, 2.1e-2 at omega h = 0.25) and closes to round-off of RK4 at omega h = 0.1 at a crawl."""
    coarse, fine = _energy_residual(0.5), _energy_residual(0.25)
    assert fine < 2.5e-2
    assert 3.0 < coarse / fine < 5.0, (coarse, fine)
    assert _energy_residual(0.1, 0.05, "rk4") < 2e-5


@pytest.mark.parametrize("integrator", ["verlet", "rk4"])
def test_spur_on_bolts_planar_columns_equal_the_planar_elastic_ring_on_the_same_bolts(integrator):
    """Spur, stations symmetric, 6 bolts: from the same start the 3-D run's planar columns and ring
    block equal the planar elastic ring's on the same bolts (1e-10 of each column's scale) and the
    out-of-plane coordinates stay 0."""
    d = bolted_doc(0.0)
    gs = load_gearset(d)
    opts = dict(speed_rpm=1500.0, output_torque_Nm=200.0, integrator=integrator)
    s2 = Simulator(gs, SimulationOptions(**opts))
    s3 = Simulator(gs, SimulationOptions(three_d=True, **opts))
    ne = s2.model.n_ring_modes
    assert ne == s3.model.n_ring_modes
    start_from_planar(s2, s3, ne)
    for sim in (s2, s3):
        sim.run(4 * sim.mesh_period_s)
    r2, r3 = s2.rows(), s3.rows()
    c2, c3, c3d = s2.ring_columns, s3.ring_columns, s3.three_d_columns
    for a, b in ((r2[:, :c2["q"]], r3[:, :c3d["q"]]), (r2[:, c2["q"]:], r3[:, c3["q"]:])):
        assert a.shape == b.shape
        scale = np.maximum(np.abs(a).max(axis=0), 1e-30)
        assert np.max(np.abs(b - a) / scale) < 1e-10
    assert np.max(np.abs(r3[:, c3d["q"]:c3d["a"]])) < 1e-15
    assert np.max(np.abs(r2[:, c2["q"]:c2["q"] + ne])) > 1e-9


def test_bolts_in_three_d_refuse_what_they_do_not_take():
    d = bolted_doc()
    d["three_d"]["ring"]["axial_clearance_um"] = 20.0
    with pytest.raises(ParameterError, match=r"axial_clearance_um"):
        Simulator(load_gearset(d), SimulationOptions(speed_rpm=100.0, three_d=True))


def test_first_call_gravity_settles_the_start_on_bolts_as_a_start_solved_with_it():
    """The 3-D start settled under its first call's gravity (gm_model.c settle_start: an FMU's first
    inputs) is the start solved with that gravity from the beginning (peng2022-loop's stiff bolts,
    n_max = 8: the carrier's angle once drifted there, the settle went non-finite): after one short
    call both states agree to 1e-6 of their scale (measured 1e-7: two steps from starts of the mean
    linear model, the second one's nonlinear meshes)."""
    from fmu_gearbox.physics.dynamics import ShaftBoundary
    from fmu_gearbox.physics.params import read_toml, resolve_source

    doc = read_toml(*resolve_source("peng2022-loop"))
    doc["ring"]["model"] = "elastic"
    doc["elastic_ring"] = {"nodal_diameters": 8, "supports": 6}
    gs = load_gearset(doc)
    opts = dict(input_member="sun", speed_rpm=4000.0, output_torque_Nm=2800.0, fixed_member="ring", three_d=True,
                boundaries={"sun": ShaftBoundary("torque"), "carrier": ShaftBoundary("torque"),
                            "ring": ShaftBoundary("held")})
    late = Simulator(gs, SimulationOptions(**opts))
    early = Simulator(gs, SimulationOptions(gravity_m_s2=(0.0, -9.81, 0.0), **opts))
    U = late.model.default_inputs()
    U[L.U_GRAVITY + 1] = -9.81
    assert np.array_equal(early.model.default_inputs(), U)
    dt = 2 * late.max_step_s
    for sim in (late, early):
        sim.model.advance(dt, U)
    a, b = late.model.get_state()[1:1 + late.n_q], early.model.get_state()[1:1 + early.n_q]
    assert np.all(np.isfinite(a))
    rot = np.zeros(late.n_q, bool)
    rot[[2, 5, 8] + [11 + 3 * k for k in range(gs.planets)]] = True
    scale = np.abs(b[~rot]).max()
    assert np.abs(a - b)[~rot].max() < 1e-6 * scale and np.abs(a - b)[rot].max() < 1e-9
