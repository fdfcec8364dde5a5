"""The 3-D kernel's nonlinear remainder (docs/three-d-dynamics.md, issue 22 point 3): double-helical
meshes, axial bearing clearance, rolling-element planet bearings, a lead (helix slope) error and
the face-load factor it gives -- each against an independent truth: body equilibrium, closed forms
of a dead-zone oscillator and of ISO 6336-1's linear load distribution, the planar kernel, the
linear 3-D modal model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator
from fmu_gearbox.physics.modal3d import modes3d
from fmu_gearbox.physics.model3d import base_helix_angle_rad, build_model3d
from fmu_gearbox.physics.params import load_gearset

from .test_dynamics3d import start_from_planar, three_d_doc, undamped
from .test_dynamics3d_modal import _spectrum_peaks, resolvable_tilting_lines

G = 9.80665


def _double(d: dict) -> dict:
    d["gearset"]["double_helical"] = True
    return d


def _oop(sim, body: int) -> slice:
    """The kernel state's z, theta_1, theta_2 of body (carrier 0, ring 1, sun 2, planet k 3 + k)."""
    start = 1 + sim.model.n_q // 2 + 3 * body
    return slice(start, start + 3)


# -- double helical ------------------------------------------------------------------------------------

def test_symmetric_double_helix_carries_no_net_thrust():
    """A loaded double-helical stage: the two helices of opposite hand carry equal shares of each
    mesh force, so their axial parts cancel on every body: no axial bearing force (sun, ring,
    planets, carrier) and no axial mesh force on a planet, while the same set single-helical takes
    the sun's thrust T_s tan(beta_b) / r_bs (control, body equilibrium)."""
    opts = SimulationOptions(speed_rpm=1.0, output_torque_Nm=300.0, three_d=True)
    single = load_gearset(three_d_doc(helix_deg=20.0))
    s1 = Simulator(single, opts)
    t_sun = abs(s1.model.kinematics()[1][2])
    thrust = t_sun * math.tan(base_helix_angle_rad(single)) / single.geometry.base_radius_m["sun"]
    assert abs(s1.outputs()["axial_support_force_N"][2]) == pytest.approx(thrust, rel=1e-6)
    out = Simulator(load_gearset(_double(three_d_doc(helix_deg=20.0))), opts).outputs()
    assert np.max(np.abs(out["axial_support_force_N"])) < 1e-9 * thrust
    for mesh in ("sun_planet", "ring_planet"):
        assert np.max(np.abs(out[f"axial_force_{mesh}_N"])) < 1e-9 * thrust
    # each planet's pin carries the two transverse mesh forces, 2 F cos(alpha), shared equally by its
    # stations (no couple: the halves' axial forces cancel on it); a single helix's couple does not
    f_mesh = t_sun / (3 * single.geometry.base_radius_m["sun"])
    fa, fb = out["support_force_a_N"][3:], out["support_force_b_N"][3:]
    np.testing.assert_allclose(fa + fb, 2 * f_mesh * math.cos(single.alpha_s_rad), rtol=1e-6)
    np.testing.assert_allclose(fa, fb, rtol=1e-9)


def test_double_helix_free_vibration_at_the_modal_frequencies():
    """The two helices in full contact are the linear model3d's two springs (each k / 2 over half
    the face, at +-b/4, opposite hands) exactly: the out-of-plane free vibration of a double-helical
    stage peaks at modes3d's translational-tilting frequencies.  A single helix of the same angle
    has other lines (control: the halves' difference spring matters)."""
    d = _double(undamped(three_d_doc(helix_deg=25.0, planet={"tilting_stiffness_Nm_per_rad": 2e5})))
    d["gearset"]["fixed_member"] = "carrier"
    gs = load_gearset(d)
    keep = resolvable_tilting_lines(gs)
    assert len(keep) >= 4
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.01, output_torque_Nm=100.0, fixed_member="carrier",
                                          three_d=True, integrator="rk4", max_omega_h=0.5))
    found, df = _spectrum_peaks(sim, 0.2, keep)
    np.testing.assert_allclose(found, keep, rtol=5e-4, atol=0.1 * df)
    d1 = dict(d, gearset={**d["gearset"], "double_helical": False})
    single = {round(m.frequency_hz, 6) for m in modes3d(build_model3d(load_gearset(d1)), 0.0)}
    assert any(min(abs(f - g) for g in single) > 0.01 * f for f in keep)


# -- axial clearance -----------------------------------------------------------------------------------

def test_bodies_rest_against_their_axial_play_under_axial_gravity():
    """Spur, stations symmetric: the axial motions meet no mesh.  Gravity along the axis then
    sets each body against one side of its axial play: the sun and the ring at -(e + m g / k), the
    carrier (carrying the planets) at -(e_c + (m_c + N m_p) g / k_c), each planet on its pin
    -(e_p + m_p g / k_p) from the carrier; with no clearance the play terms vanish (control)."""
    gaps = {"sun": 40e-6, "ring": 15e-6, "carrier": 25e-6, "planet": 10e-6}
    kz = {"sun": 2e7, "ring": 5e7, "carrier": 3e7, "planet": 1e7}
    for with_gap in (True, False):
        d = three_d_doc(**{m: {"axial_stiffness_N_per_m": kz[m],
                               "axial_clearance_um": 1e6 * gaps[m] if with_gap else 0.0} for m in gaps})
        for member in gaps:
            d[member]["bearing_damping_ratio"] = 0.1   # settles the axial ringing within the run
        gs = load_gearset(d)
        sim = Simulator(gs, SimulationOptions(speed_rpm=100.0, output_torque_Nm=100.0, gravity_m_s2=(0.0, 0.0, -G),
                                              three_d=True, integrator="rk4", max_omega_h=0.25))
        m = {k: gs.members[k].mass_kg for k in gaps}
        e = gaps if with_gap else dict.fromkeys(gaps, 0.0)
        # the static start ignores the play (z = 0): start each body at rest on its lower seat, so
        # that it sinks into the bearing and never leaves it (falling through the play it would
        # bounce for long), and let the bearing dampers settle it
        if with_gap:
            state = sim.get_state()
            for body, name in ((0, "carrier"), (1, "ring"), (2, "sun")):
                state[_oop(sim, body).start] = -e[name]
            for k in range(3):
                state[_oop(sim, 3 + k).start] = -e["carrier"] - e["planet"]
            sim.set_state(state)
        sim.run(0.1, chunk_s=0.01)
        state = sim.get_state()
        expect = {"sun": -(e["sun"] + m["sun"] * G / kz["sun"]), "ring": -(e["ring"] + m["ring"] * G / kz["ring"]),
                  "carrier": -(e["carrier"] + (m["carrier"] + 3 * m["planet"]) * G / kz["carrier"])}
        for body, name in ((2, "sun"), (1, "ring"), (0, "carrier")):
            assert state[_oop(sim, body)][0] == pytest.approx(expect[name], rel=1e-6)
        z_c = state[_oop(sim, 0)][0]
        for k in range(3):
            rel = state[_oop(sim, 3 + k)][0] - z_c
            assert rel == pytest.approx(-(e["planet"] + m["planet"] * G / kz["planet"]), rel=1e-5)
        axial = sim.outputs()["axial_support_force_N"]
        assert axial[2] == pytest.approx(m["sun"] * G, rel=1e-6)   # the bearing carries the weight


def test_a_body_in_its_axial_play_bounces_with_the_dead_zone_period():
    """Undamped, spur, no gravity: the sun started in the middle of its play at v0 crosses the play
    (2 e) at v0 each way and spends half a period pi sqrt(m / k) on each side's spring, so its axial
    motion repeats with T = 4 e / v0 + 2 pi sqrt(m / k) and keeps its speed v0 in the play; with no
    play (control) it is the linear oscillator's 2 pi sqrt(m / k)."""
    k_ax, gap, v0 = 2e7, 20e-6, 0.05
    d = undamped(three_d_doc(sun={"axial_stiffness_N_per_m": k_ax, "axial_clearance_um": 1e6 * gap}))
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=100.0, output_torque_Nm=100.0, three_d=True,
                                          integrator="rk4", max_omega_h=0.1))
    m = gs.members["sun"].mass_kg
    period = 4 * gap / v0 + 2 * math.pi * math.sqrt(m / k_ax)
    state = sim.get_state()
    state[1 + sim.model.n_q + sim.model.n_q // 2 + 3 * 2] = v0   # the sun's axial velocity
    sim.set_state(state)
    sim.run(10.5 * period, chunk_s=period / 4)
    rows = sim.rows()
    c = sim.three_d_columns
    t, z, vz = rows[:, 0], rows[:, c["q"] + 6], rows[:, c["v"] + 6]
    # upward crossings of z = 0: one per period
    up = np.nonzero((z[:-1] < 0) & (z[1:] >= 0))[0]
    tc = t[up] - z[up] * (t[up + 1] - t[up]) / (z[up + 1] - z[up])
    assert len(tc) >= 9
    assert np.mean(np.diff(tc)) == pytest.approx(period, rel=2e-4)
    inside = np.abs(z) < 0.9 * gap
    np.testing.assert_allclose(np.abs(vz[inside]), v0, rtol=1e-6)
    assert np.max(np.abs(z)) == pytest.approx(gap + v0 * math.sqrt(m / k_ax), rel=1e-3)   # energy


# -- rolling-element planet bearings ---------------------------------------------------------------

def test_rolling_element_planet_bearings_in_the_planar_limit():
    """Rolling-element planet bearings (the planar law in the transverse plane, the 3-D station
    remainder linear): a spur set with symmetric stations, 3-D on, follows the planar kernel's
    trajectory with the same bearings (time-varying stiffness, gravity, load), and stays in the
    plane; a helix (control) moves the planets out of it."""
    d = three_d_doc()
    d["planet"].update(rollers=11, roller_contact_stiffness=5e9, bearing_clearance_um=5.0)
    gs = load_gearset(d)
    opts = dict(speed_rpm=1500.0, output_torque_Nm=200.0, gravity_m_s2="horizontal", integrator="rk4")
    s2 = Simulator(gs, SimulationOptions(**opts))
    s3 = Simulator(gs, SimulationOptions(three_d=True, **opts))
    start_from_planar(s2, s3)
    for sim in (s2, s3):
        sim.run(6 * sim.mesh_period_s)
    r2, r3 = s2.rows(), s3.rows()
    scale = np.maximum(np.abs(r2).max(axis=0), 1e-30)
    assert np.max(np.abs(r3[:, :r2.shape[1]] - r2) / scale) < 1e-8
    c = s3.three_d_columns
    assert np.max(np.abs(r3[:, c["q"]:c["a"]])) < 1e-15
    # the bearing force is the rollers' (a planar kernel's rigid-pin run would differ): control
    d_lin = three_d_doc()
    d_lin["planet"].update(bearing_clearance_um=5.0)
    s_lin = Simulator(load_gearset(d_lin), SimulationOptions(**opts))
    s_lin.run(6 * s_lin.mesh_period_s)
    assert np.max(np.abs(s_lin.rows() - r2) / scale) > 1e-6
    s4 = Simulator(load_gearset(dict(d, gearset={**d["gearset"], "helix_angle_deg": 10.0})),
                   SimulationOptions(three_d=True, **opts))
    s4.run(3 * s4.mesh_period_s)
    assert np.max(np.abs(s4.rows()[:, c["q"]:c["v"]])) > 1e-9


# -- lead error, face-load factor ------------------------------------------------------------------------

def test_lead_error_gives_the_iso_6336_linear_face_load_factor():
    """A mesh misalignment F_beta_y (the lead slope error across the face, the bodies' tilts held
    by stiff supports) loads the face linearly: ISO 6336-1's linear case with c_gamma = k / b and
    the mean load F_m / b, derived from a load k / b max(0, c + g s) on s in [-b/2, b/2] that
    carries F_m = k c:  K_Hbeta = 1 + F_beta_y c_gamma / (2 F_m / b) while the whole face carries
    (F_beta_y c_gamma <= 2 F_m / b), else sqrt(2 F_beta_y c_gamma / (F_m / b)).  No error: 1."""
    stiff = {"tilting_stiffness_Nm_per_rad": 1e13}
    torque = 300.0
    results = {}
    for f_um in (0.0, 2.0, 30.0):
        d = three_d_doc(sun=stiff, ring=stiff, carrier=stiff, planet=stiff,
                        sun_planet={"lead_slope_error_um": f_um}, ring_planet={"lead_slope_error_um": f_um})
        for m in ("sun_planet", "ring_planet"):
            d["mesh"][m]["model"] = "constant"
        gs = load_gearset(d)
        sim = Simulator(gs, SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True))
        out = sim.outputs()
        t_sun = abs(sim.model.kinematics()[1][2])
        f_mesh = t_sun / (3 * gs.geometry.base_radius_m["sun"])     # spur, three equal planets
        k, b = gs.mesh_stiffness_N_per_m["sun_planet"], 20e-3
        x = 1e-6 * f_um * (k / b) / (f_mesh / b)                     # F_beta_y c_gamma / (F_m / b)
        expect = 1.0 + 0.5 * x if x <= 2.0 else math.sqrt(2.0 * x)
        np.testing.assert_allclose(out["face_load_factor_sun_planet"], expect, rtol=1e-5)
        results[f_um] = (x, out["tilting_moment_sun_planet_Nm"])
    assert results[2.0][0] < 2.0 < results[30.0][0]        # both branches are tested
    np.testing.assert_allclose(results[0.0][1], 0.0, atol=1e-9)
    # the misalignment's moment on the tilting mesh stiffness k b^2 / 12: k b^2 / 12 * f / b
    np.testing.assert_allclose(np.abs(results[2.0][1]), 5e8 * 20e-3 ** 2 / 12 * 2e-6 / 20e-3, rtol=1e-5)


def test_a_tilted_pin_misaligns_both_meshes_of_its_planet():
    """Every planet pin tilted by theta_0 about the planet's radial axis, the bodies' tilts held by
    stiff supports: the planet follows its pin, and each mesh sees the face slope theta_0 |w . e_r|
    with w = z x t its face direction, |w . e_r| = cos(alpha) (t inclined by the pressure angle
    from the tangent): the face-load factor is ISO 6336-1's linear case with F_beta_y = b theta_0
    cos(alpha) -- for the sun and for the ring mesh.  The support stations carry the pin's moment as
    a force pair (A and B equal, the station forces read from q - q0).  No tilt: K_Hbeta = 1."""
    stiff = {"tilting_stiffness_Nm_per_rad": 1e13}
    torque, theta0, b = 300.0, 200e-6, 20e-3
    for tilt in (0.0, theta0):
        d = three_d_doc(sun=stiff, ring=stiff, carrier=stiff, planet={**stiff, "pin_tilt_radial_urad": 1e6 * tilt})
        for m in ("sun_planet", "ring_planet"):
            d["mesh"][m]["model"] = "constant"
        gs = load_gearset(d)
        sim = Simulator(gs, SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True))
        out = sim.outputs()
        state = sim.get_state()
        for k in range(3):
            assert state[_oop(sim, 3 + k)][1] == pytest.approx(tilt, rel=1e-6, abs=1e-15)   # theta_zeta
        t_sun = abs(sim.model.kinematics()[1][2])
        f_mesh = t_sun / (3 * gs.geometry.base_radius_m["sun"])
        for mesh, alpha in (("sun_planet", gs.alpha_s_rad), ("ring_planet", gs.alpha_r_rad)):
            k = gs.mesh_stiffness_N_per_m[mesh]
            x = b * tilt * math.cos(alpha) * (k / b) / (f_mesh / b)
            expect = 1.0 + 0.5 * x if x <= 2.0 else math.sqrt(2.0 * x)
            np.testing.assert_allclose(out[f"face_load_factor_{mesh}"], expect, rtol=1e-5)
        np.testing.assert_allclose(out["support_force_a_N"][3:], out["support_force_b_N"][3:], rtol=1e-6)


# -- radial clearance per station ------------------------------------------------------------------------

def test_equal_station_clearances_are_the_planar_clearance_bearing():
    """Stations symmetric about the mass centre, spur, the same clearance e at both: each station
    deflects as the mass centre and carries half of the stiffness, so the bearings at the stations
    are the planar bearing with clearance e at the mass centre -- the planar kernel's trajectory
    (gravity through the play, time-varying stiffness, load), out-of-plane motion nil."""
    e_um = {"sun": 8.0, "ring": 5.0, "carrier": 6.0, "planet": 4.0}
    d_planar = three_d_doc()
    for m, e in e_um.items():
        d_planar[m]["bearing_clearance_um"] = e
    d_st = three_d_doc(**{m: {"station_clearance_um": e} for m, e in e_um.items()})
    opts = dict(speed_rpm=1500.0, output_torque_Nm=200.0, gravity_m_s2="horizontal", integrator="rk4")
    s2 = Simulator(load_gearset(d_planar), SimulationOptions(**opts))
    s3 = Simulator(load_gearset(d_st), SimulationOptions(three_d=True, **opts))
    p2, p3 = s2.get_state(), s3.get_state()
    nqp = s2.model.n_q
    np.testing.assert_allclose(p3[1:1 + nqp], p2[1:1 + nqp], rtol=0, atol=1e-12 * np.max(np.abs(p2[1:1 + nqp])))
    start_from_planar(s2, s3)
    for sim in (s2, s3):
        sim.run(8 * sim.mesh_period_s)
    r2, r3 = s2.rows(), s3.rows()
    scale = np.maximum(np.abs(r2).max(axis=0), 1e-30)
    err = np.abs(r3[:, :r2.shape[1]] - r2) / scale
    # the angular accelerations are small differences of large torques: their round-off is larger
    off = s2._offsets
    rot_acc = [off["a"] + i for i in range(nqp) if i % 3 == 2]
    rest = np.setdiff1d(np.arange(r2.shape[1]), rot_acc)
    assert np.max(err[:, rest]) < 1e-9 and np.max(err[:, rot_acc]) < 1e-7
    c = s3.three_d_columns
    assert np.max(np.abs(r3[:, c["q"]:c["a"]])) < 1e-15
    # the planar run does go through the play (control: no clearance is another run)
    s0 = Simulator(load_gearset(three_d_doc()), SimulationOptions(**opts))
    s0.run(8 * s0.mesh_period_s)
    assert np.max(np.abs(s0.rows() - r2) / scale) > 1e-3


def test_unequal_station_clearances_tilt_the_body_by_their_difference():
    """The sun on stations +-L with clearances e_A < e_B, its mesh taking no moment (tilting mesh
    stiffness 0, spur, centre of stiffness in the mass centre's plane): the stations alone balance
    the sun's tilt, so they carry equal forces, and both in contact their deflections differ by
    e_B - e_A along the load: the sun tilts by (e_B - e_A) / (2 L) whatever the load."""
    # the meshes centre the sun: its own weight moves it some 5 nm, so the clearances are smaller
    e_a, e_b, half_span = 1e-9, 3e-9, 20e-3   # the default stations: one face width either side
    d = three_d_doc(sun={"station_clearance_um": [1e6 * e_a, 1e6 * e_b]},
                    sun_planet={"tilting_stiffness_Nm_per_rad": 0.0})
    d["sun"]["bearing_damping_ratio"] = 0.2
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=10.0, output_torque_Nm=100.0, gravity_m_s2="horizontal",
                                          three_d=True, integrator="rk4", max_omega_h=0.25))
    sim.run(0.1, chunk_s=0.01)
    state = sim.get_state()
    tilt = state[_oop(sim, 2)][1:]
    assert math.hypot(*tilt) == pytest.approx((e_b - e_a) / (2 * half_span), rel=1e-4)
    out = sim.outputs()
    assert out["support_force_a_N"][2] == pytest.approx(out["support_force_b_N"][2], rel=1e-4)
    assert out["support_force_a_N"][2] > 0.01 * gs.members["sun"].mass_kg * G   # both stations in contact


# -- energy ---------------------------------------------------------------------------------------

def test_energy_balance_with_the_nonlinear_three_d_terms():
    """Power in = dissipation + dE/dt with every new term at work at once: a double helix (the
    halves' difference spring), axial play on the sun, station clearances on the ring, tilted pins
    and lead errors (constant loads and offsets: the energy counts them as potentials), a constant
    mesh stiffness (no parametric work), the bodies started displaced out of the plane (and the
    static start, linear, off the clearances' equilibrium).  Loaded so that no flank opens: an open
    flank drops its tilting spring with whatever it stored (the model's contact law, not a
    conservative one), which no balance closes."""
    d = _double(three_d_doc(helix_deg=20.0, sun={"axial_clearance_um": 0.5}, ring={"station_clearance_um": [0.2, 0.6]},
                            planet={"pin_tilt_radial_urad": 50.0, "pin_tilt_tangential_urad": -30.0},
                            sun_planet={"lead_slope_error_um": 4.0}, ring_planet={"lead_slope_error_um": -3.0}))
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=0.05, output_torque_Nm=1000.0, three_d=True,
                                                       integrator="rk4", max_omega_h=0.25))
    o = sim._offsets["scalars"]
    state = sim.get_state()
    nq = sim.model.n_q
    rng = np.random.default_rng(11)
    state[1 + nq // 2:1 + nq] += rng.normal(size=nq // 2) * np.tile([1e-6, 3e-5, 3e-5], nq // 6)
    sim.set_state(state)
    sim.run(0.02, chunk_s=0.001)
    rows = sim.rows()
    t = rows[:, 0]
    ke, pe, p_ext, p_diss = rows[:, o + 3], rows[:, o + 4], rows[:, o + 5], rows[:, o + 6]
    energy = ke + pe
    w_ext = np.concatenate([[0.0], np.cumsum(0.5 * (p_ext[1:] + p_ext[:-1]) * np.diff(t))])
    w_diss = np.concatenate([[0.0], np.cumsum(0.5 * (p_diss[1:] + p_diss[:-1]) * np.diff(t))])
    assert np.min(rows[:, sim._offsets["forces"]:sim._offsets["forces"] + 3]) > 0.0   # sun meshes loaded throughout
    assert w_diss[-1] > 1e-4                           # J: the disturbance is worked off (a real test)
    closure = energy - energy[0] - (w_ext - w_diss)
    assert np.max(np.abs(closure)) < 1e-3 * w_diss[-1]
    # not trivially small: the stored energy itself changes by far more than the closure
    assert abs(energy[0] - energy[-1]) > 10 * np.max(np.abs(closure))


def test_axial_runout_tilts_each_mesh_with_the_gear_angle():
    """The sun's toothing wobbling by gamma about an axis at phi_s + phi_0 (phi_s its angle in the
    carrier frame): with every body's own tilt at 0, planet k's sun mesh (flank A, face direction
    w_k = z x t_k, t_k at psi_k - alpha_s + 90 deg) sees the face slope w_k . gamma (cos, sin)(phi_s
    + phi_0) = -gamma cos(phi_s + phi_0 - psi_k + alpha_s), and carries the moment k_tilt times it
    (k b^2 / 12) in full face contact; its K_Hbeta is ISO's linear case with F_beta_y = b |slope|.  The
    ring mesh sees no sun runout (control), and no runout gives no moment.  Changed with the line
    spring's partial face contact (docs/three-d-dynamics.md): where ISO's x > 2 the face is partly off
    and the moment is the triangular load's, F (b/2 - L/3), both at the mesh's own load F."""
    gamma, phase = 300e-6, 0.4
    d = three_d_doc(sun={"axial_runout_urad": 1e6 * gamma, "axial_runout_phase_deg": math.degrees(phase)})
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=1.0, output_torque_Nm=300.0, three_d=True))
    k, b = gs.mesh_stiffness_N_per_m["sun_planet"], 20e-3
    psi = np.radians([0.0, 120.0, 240.0])                          # equally spaced, the first at 0
    rb = gs.geometry.base_radius_m
    base = sim.get_state()
    f_mesh = abs(sim.model.kinematics()[1][2]) / (3 * rb["sun"])    # the sun's torque on three planets
    for phi_s in (0.0, 1.0, 2.5):
        # turn the sun to phi_s from the carrier and the planets and ring with it (rolling: every
        # mesh compression as it was), the bodies' own tilts and z at 0
        state = base.copy()
        state[1 + sim.model.n_q // 2:1 + sim.model.n_q] = 0.0
        turn = phi_s - (base[1 + 8] - base[1 + 2])
        state[1 + 8] += turn
        for j in range(3):
            state[1 + 9 + 3 * j + 2] -= rb["sun"] * turn / rb["planet"]
        state[1 + 5] -= rb["sun"] * turn / rb["ring"]
        sim.set_state(state)
        out = sim.outputs()
        slope = -gamma * np.cos(phi_s + phase - psi + gs.alpha_s_rad)
        f = out["f_sun"]                                              # each mesh's own load
        assert np.allclose(f, f_mesh, rtol=0.1)
        x = b * np.abs(slope) * (k / b) / (f / b)
        # full contact (x <= 2): the tilting spring k b^2/12 slope; partial: the triangle's moment
        # F (b/2 - L/3), L = sqrt(2 F b / (k |slope|)), the sign of the slope
        full = k * b ** 2 / 12 * slope
        partial = np.sign(slope) * f * (b / 2 - np.sqrt(2.0 * f * b / (k * np.maximum(np.abs(slope), 1e-30))) / 3)
        np.testing.assert_allclose(out["tilting_moment_sun_planet_Nm"], np.where(x <= 2.0, full, partial), rtol=1e-9,
                                   atol=1e-9 * k * b ** 2 / 12 * gamma)
        assert np.max(np.abs(out["tilting_moment_ring_planet_Nm"])) < 1e-9 * k * b ** 2 / 12 * gamma
        np.testing.assert_allclose(out["face_load_factor_sun_planet"],
                                   np.where(x <= 2.0, 1.0 + 0.5 * x, np.sqrt(2.0 * x)), rtol=1e-6)
    sim0 = Simulator(load_gearset(three_d_doc()), SimulationOptions(speed_rpm=1.0, output_torque_Nm=300.0,
                                                                    three_d=True))
    assert np.max(np.abs(sim0.outputs()["tilting_moment_sun_planet_Nm"])) < 1e-6


# -- bad input -------------------------------------------------------------------------------------

def test_bad_nonlinear_three_d_data_is_refused_naming_the_key():
    from fmu_gearbox.errors import ParameterError

    d = three_d_doc(planet={"station_clearance_um": 5.0})
    d["planet"].update(rollers=12, roller_contact_stiffness=1e9)
    with pytest.raises(ParameterError, match=r"\[three_d.planet\] station_clearance_um.*rollers"):
        Simulator(load_gearset(d), SimulationOptions(three_d=True))
    d = three_d_doc(carrier={"station_clearance_um": 5.0})
    d["carrier"]["bearing_to"] = "ring"
    with pytest.raises(ParameterError, match=r"\[three_d.carrier\] station_clearance_um"):
        Simulator(load_gearset(d), SimulationOptions(three_d=True))
    for table, key, value, what in (("sun", "axial_clearance_um", -1.0, ">= 0"),
                                    ("ring", "station_clearance_um", [1.0, -2.0], ">= 0"),
                                    ("sun_planet", "lead_slope_error_um", float("nan"), "finite"),
                                    ("carrier", "axial_runout_urad", 10.0, "unknown key")):
        with pytest.raises(ParameterError, match=rf"\[three_d.{table}\] {key}.*{what}"):
            load_gearset(three_d_doc(**{table: {key: value}}))
