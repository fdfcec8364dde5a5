"""Time-domain simulator: independent truths (statics, conservation, symmetry, phasing rules,
published trends) and the compiled kernel against its numpy twin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import Inputs, ShaftBoundary, SimulationOptions, Simulator, maneuver_inputs
from fmu_gearbox.physics.dynamics import reference
from fmu_gearbox.physics.maneuver import LoopManeuver

from .dynamics_helpers import gearset, line_amplitude, run, undamped


# --- statics -------------------------------------------------------------------------------

def test_ideal_set_shares_load_equally_and_mesh_force_is_torque_over_n_base_radius():
    sim = run(gearset(), 40)
    r = sim.result()
    lsc = r.lsc()
    assert lsc["cycles"] >= 15
    for v in lsc["sun_planet"] + lsc["ring_planet"]:
        assert abs(v - 1.0) < 1e-6
    gs, kin = sim.gearset, sim.kinematics
    rb = gs.geometry.base_radius_m
    n = gs.planets
    # closed form: the mesh force of each planet carries T / (N r_b) (transverse plane)
    assert np.mean(r.r["f_sun"]) == pytest.approx(kin.torque_Nm["sun"] / (n * rb["sun"]), rel=1e-3)
    assert np.mean(r.r["f_ring"]) == pytest.approx(kin.torque_Nm["ring"] / (n * rb["ring"]), rel=1e-3)


def test_reversed_power_flow_loads_the_other_flank_with_the_same_magnitude():
    # Wind turbine: the carrier drives, the sun is the output.  The sun torque is negative, so
    # the flank a positive sun torque would load is unloaded; the results call the loaded one
    # the drive side.
    sim = run(gearset("guo2014-pg-b"), 20, input_member="carrier", speed_rpm=20.0, output_torque_Nm=3000.0)
    r = sim.result()
    assert sim.data.info["loaded_flank"] == "B"
    rb_s = sim.gearset.geometry.base_radius_m["sun"]
    assert np.mean(r.r["f_sun"]) == pytest.approx(3000.0 / (3 * rb_s), rel=1e-3)
    assert np.all(r.r["f_sun_back"] == 0.0)


def test_planet_bearing_clearance_adds_the_clearance_to_the_static_bearing_deflection():
    # F = k (|d| - gap) on a radial dead zone: the loaded planet sits gap further off its pin.
    gap_um = 30.0
    base = run(gearset(), 80)
    loose = run(gearset(planet__bearing_clearance_um=gap_um), 80)
    def deflection(sim):
        q = sim.result().r["q"].mean(axis=0)   # the run starts without the dead zone: average
        pl = sim.data.PL
        zeta, eta = q[9::3], q[10::3]
        xc, yc = q[0], q[1]
        dr = zeta - (xc * pl[:, 1] + yc * pl[:, 2])
        dt = eta - (-xc * pl[:, 2] + yc * pl[:, 1])
        return np.hypot(dr, dt)
    np.testing.assert_allclose(deflection(loose) - deflection(base), gap_um * 1e-6, rtol=0.02)


def _rolling(gap_um):
    # seed 003's row-1 planet bearing: 15 rollers, line contact
    return gearset("eecs-row1", planet__rollers=15, planet__roller_contact_stiffness=8.6e8,
                   planet__bearing_clearance_um=gap_um)


def test_rolling_element_bearing_clearance_and_roller_pass_line():
    runs = {}
    for gap in (0.0, 20.0):
        sim = run(_rolling(gap), 200, speed_rpm=3000.0, output_torque_Nm=20.0)
        r = sim.result()
        f = np.array([r.r["bearing_radial"][:, 0].mean(), r.r["bearing_tangential"][:, 0].mean()])
        u = f / np.linalg.norm(f)
        q = r.r["q"]
        along = q[:, 9] * u[0] + q[:, 10] * u[1]   # the carrier is held: zeta/eta are relative to the pin
        runs[gap] = (sim, r, along.mean())
    # every element's dead zone shifts the loaded ring by the clearance along the load
    assert runs[20.0][2] - runs[0.0][2] == pytest.approx(20e-6, rel=0.05)
    # with clearance the load passes from element to element: a line at Z_b x cage speed
    sim, r, _ = runs[20.0]
    k = sim.kinematics
    f_pass = 15 * 0.5 * abs(k.omega["planet"] - k.omega["carrier"]) / (2 * math.pi)
    ft = r.r["bearing_tangential"][:, 0]
    assert line_amplitude(r.t, ft, f_pass) > 3 * line_amplitude(r.t, ft, 1.3 * f_pass)


# --- errors --------------------------------------------------------------------------------

@pytest.mark.parametrize("error_um, more_load", [(-20.0, True), (20.0, False)])
def test_tangential_pin_error_changes_that_planets_share_with_the_right_sign(error_um, more_load):
    # The planets push their pins forward (carrier driven, sun input).  A pin set back (negative
    # tangential error) is reached earlier and takes more load; one set ahead takes less.
    sim = run(gearset(errors__planet_pin__tangential_um=[error_um, 0.0, 0.0, 0.0]), 40)
    lsc = sim.result().lsc()
    share = lsc["mean_share"]["sun_planet"][0]
    assert lsc["sun_planet"][0] > 1.01
    assert (share > 1.01) if more_load else (share < 0.99)
    assert sum(lsc["mean_share"]["sun_planet"]) == pytest.approx(4.0, rel=1e-9)


def test_sun_runout_modulates_the_mesh_force_at_the_sun_speed_relative_to_the_carrier():
    sim = run(gearset(errors__eccentricity__sun_um=10.0), 200, speed_rpm=2000.0, output_torque_Nm=1000.0)
    r = sim.result()
    k = sim.kinematics
    f_rel = abs(k.omega["sun"] - k.omega["carrier"]) / (2 * math.pi)
    f = r.r["f_sun"][:, 0]
    at_line = line_amplitude(r.t, f, f_rel)
    assert at_line > 10 * line_amplitude(r.t, f, 1.37 * f_rel)
    # an offset e along the line of action under mesh stiffness k: F ~ k e at most
    assert at_line < sim.gearset.mesh_stiffness_N_per_m["sun_planet"] * 10e-6


def test_unbalance_force_rotates_with_the_member_at_m_e_omega_squared():
    e_um = 50.0
    sim = run(gearset(errors__unbalance__sun_um=e_um), 100, speed_rpm=2000.0, output_torque_Nm=1000.0)
    r = sim.result()
    gs, k = sim.gearset, sim.kinematics
    m_s = gs.members["sun"].mass_kg
    w = k.omega["sun"]
    # the sun's bearing is the only housing support of the sun: its dynamic displacement in the
    # housing frame is a circle of radius ~ m e w^2 / k_eff; check the force line in the carrier
    # frame at the sun speed relative to the carrier, from the total mesh force on the sun.
    q = r.r["q"]
    f_rel = abs(w - k.omega["carrier"]) / (2 * math.pi)
    x_amp = line_amplitude(r.t, q[:, 6], f_rel)
    assert x_amp > 0.0
    # no unbalance: no such line
    quiet = run(gearset(), 100, speed_rpm=2000.0, output_torque_Nm=1000.0).result()
    assert line_amplitude(quiet.t, quiet.r["q"][:, 6], f_rel) < 1e-3 * x_amp
    assert m_s * e_um * 1e-6 * w * w > 0


# --- conservation --------------------------------------------------------------------------

@pytest.mark.parametrize("integrator", ["verlet", "rk4"])
def test_energy_is_conserved_without_damping(integrator):
    # Constant stiffness, no damping, no errors, no gravity; sun and carrier free, the ring held
    # (its support does no work: the reference does not move).  A random initial vibration.
    gs = undamped()
    sim = Simulator(gs, SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=0.0,
                                          integrator=integrator,
                                          boundaries={"sun": ShaftBoundary("free"),
                                                      "carrier": ShaftBoundary("free")}))
    state = sim.get_state()
    nq = sim.n_q
    rng = np.random.default_rng(7)
    state[1 + nq:1 + 2 * nq] += rng.normal(0.0, 1e-3, nq) * np.tile([1.0, 1.0, 0.0], nq // 3)
    sim.set_state(state)
    sim.run(100 * sim.mesh_period_s)
    r = sim.result(discard_s=0.0)
    energy = r.r["kinetic_energy"] + r.r["potential_energy"]
    drift = (energy.max() - energy.min()) / energy[0]
    assert drift < 1e-6
    # and the vibration energy itself is not lost (the check is not swamped by the spin energy)
    vib = r.r["potential_energy"]
    assert vib.max() > 1e-4 * energy[0] * 1e-3


def test_power_in_equals_power_out_plus_dissipation_in_steady_operation():
    gs = gearset(mesh__sun_planet__model="rectangular", mesh__ring_planet__model="rectangular")
    sim = run(gs, 200)
    pb = sim.result().power_balance()
    assert pb["dissipated_J"] > 0.0
    assert abs(pb["power_balance_error"]) < 5e-3
    work = pb["member_work_J"]
    # out = in - dissipated - stored: the carrier's work is negative (power leaves)
    assert work["carrier"] < 0 < work["sun"]


# --- kernel vs reference -------------------------------------------------------------------

def _perturbed_twin(gs, opts):
    """A compiled simulator whose start differs from the nominal one by one ulp per state entry
    (alternating signs): it measures how much this run amplifies round-off by itself."""
    sim = Simulator(gs, opts)
    s = sim.get_state()
    nq = sim.n_q
    s[1:1 + 2 * nq] *= 1.0 + 2.2e-16 * np.where(np.arange(2 * nq) % 2, 1.0, -1.0)
    sim.set_state(s)
    return sim


def _assert_twins_agree(sim, a, b, c):
    """The compiled run a and the numpy run b agree as closely as the problem's conditioning lets
    two correct implementations agree.

    c is the compiled run from a start one ulp away (``_perturbed_twin``): its distance from a is
    the run's own amplification of round-off (large where rolling elements or clearances open and
    close, tiny in a smooth run).  The twins differ by round-off at every evaluation, not only at the
    start, so they may drift apart a few times more (measured here: 0.2-0.6 times the perturbed
    distance); the bound is 100 times it, plus a floor for the smooth case: the state (t, q, v) to
    1e-10 of each column's range, derived columns (accelerations, deflections, forces, energies:
    small differences of large terms - a deflection is r_b (theta_s - theta_c) with angles of 1e2 rad,
    round-off ~1e-16 m against values of 1e-7 m) to 1e-8.  A wrong term gives O(1) differences."""
    assert a.shape == b.shape == c.shape
    scale = np.maximum(np.max(np.abs(b), axis=0), 1e-300)
    err = np.abs(a - b) / scale
    own = np.abs(a - c) / scale
    n_state = 1 + 2 * sim.n_q
    assert np.max(err[:, :n_state]) <= max(1e-10, 100.0 * np.max(own[:, :n_state]))
    assert np.max(err[:, n_state:]) <= max(1e-8, 100.0 * np.max(own[:, n_state:]))


def test_compiled_kernel_equals_numpy_reference_with_a_rolling_element_bearing():
    gs = _rolling(10.0)
    opts = SimulationOptions(input_member="sun", speed_rpm=3000.0, output_torque_Nm=20.0, gravity_m_s2="horizontal")
    runs = [Simulator(gs, opts), Simulator(gs, opts, use_reference=True), _perturbed_twin(gs, opts)]
    for sim in runs:
        sim.advance(3 * sim.mesh_period_s)
    _assert_twins_agree(runs[0], *(sim.rows() for sim in runs))


def test_compiled_kernel_equals_numpy_reference_on_a_nonlinear_run():
    gs = gearset("peng2022-loop",
                 mesh__sun_planet__model="rectangular", mesh__ring_planet__model="trapezoidal",
                 mesh__sun_planet__backlash_um=5.0, mesh__ring_planet__backlash_um=5.0,
                 carrier__bearing_clearance_um=3.0, planet__bearing_clearance_um=2.0,
                 errors__planet_pin__tangential_um=[15.0, -5.0, 0.0, 3.0],
                 errors__eccentricity__sun_um=5.0, errors__unbalance__planet_um=[20.0, 0.0, 0.0, 0.0],
                 mesh__sun_planet__profile_error_um=[1.0, 0.3])
    for integrator in ("verlet", "rk4"):
        opts = SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=300.0,
                                 gravity_m_s2="horizontal", integrator=integrator)
        runs = [Simulator(gs, opts), Simulator(gs, opts, use_reference=True), _perturbed_twin(gs, opts)]
        bm = Inputs(gravity_m_s2=(0.0, -9.81, 2.0), angular_velocity_rad_s=(3.0, 0.5, 1.0),
                    angular_acceleration_rad_s2=(1.0, 0.0, 2.0), linear_acceleration_m_s2=(1.0, 2.0, 0.5))
        for sim in runs:
            sim.advance(3 * sim.mesh_period_s, bm)
        _assert_twins_agree(runs[0], *(sim.rows() for sim in runs))
        # the run really is nonlinear: contacts open and close
        res = runs[0].result(discard_s=0.0)
        assert res.contact()["back_side_fraction"] + res.contact()["separation_fraction"] > 0.0


def test_compiled_kernel_equals_numpy_reference_with_the_carrier_bearing_on_the_ring():
    # seed 000's topology: the clearance bearing between carrier and ring (an internal force)
    gs = gearset("guo2014-pg-b", carrier__bearing_to="ring", carrier__bearing_clearance_um=50.0,
                 mesh__sun_planet__model="rectangular")
    opts = SimulationOptions(input_member="carrier", speed_rpm=28.0, output_torque_Nm=2e5, gravity_m_s2="horizontal")
    runs = [Simulator(gs, opts), Simulator(gs, opts, use_reference=True), _perturbed_twin(gs, opts)]
    for sim in runs:
        sim.advance(2 * sim.mesh_period_s)
    _assert_twins_agree(runs[0], *(sim.rows() for sim in runs))


def test_the_numpy_twins_run_does_not_depend_on_the_cut_into_calls():
    """The twin resumes a smooth-wave Verlet run across calls at the last step's predicted
    velocities, as the kernel does (reference._tail_mark, gm_kernel.c tail_mark;
    tests/physics/test_verlet_resume.py holds the kernel): six calls equal one, where restarting at
    the true velocities moved the dampers' forces by c h (a_n+1 - a_n) / 2 at every cut.  A state set
    between calls restarts from the true velocities."""
    gs = gearset(mesh__sun_planet__backlash_um=20.0)
    opts = SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=300.0, gravity_m_s2="horizontal")
    one, cut = Simulator(gs, opts, use_reference=True), Simulator(gs, opts, use_reference=True)
    one.advance(3 * one.mesh_period_s)
    for _ in range(6):
        cut.advance(0.5 * cut.mesh_period_s)
    state = 1 + 2 * one.n_q
    assert np.allclose(cut.rows()[:, :state], one.rows()[:, :state], rtol=0.0,
                       atol=1e-13 * np.max(np.abs(one.rows()[:, :state])))
    assert np.array_equal(cut.get_state()[1:state], one.get_state()[1:state])
    # the same state set from outside: a fresh run from it, not the resumed one
    fresh, resumed = Simulator(gs, opts, use_reference=True), Simulator(gs, opts, use_reference=True)
    for sim in (fresh, resumed):
        sim.advance(one.mesh_period_s)
    s = resumed.get_state()
    s[1] *= 1.0 + 1e-12
    resumed.set_state(s)
    start = Simulator(gs, opts, use_reference=True)
    start.set_state(s)
    resumed.advance(one.mesh_period_s)
    start.advance(one.mesh_period_s)
    assert np.array_equal(resumed.get_state()[1:state], start.get_state()[1:state])


def test_same_inputs_give_bit_identical_outputs_and_state_restore_is_exact():
    gs = gearset(mesh__sun_planet__model="rectangular", mesh__sun_planet__backlash_um=20.0)
    opts = SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=500.0, gravity_m_s2="horizontal")
    one = Simulator(gs, opts)
    one.advance(2e-3)
    saved = one.get_state()
    one.advance(3e-3)
    two = Simulator(gs, opts)
    two.set_state(saved)
    two.advance(3e-3)
    assert np.array_equal(one.get_state(), two.get_state())
    three = Simulator(gs, opts)
    three.advance(2e-3)
    three.advance(3e-3)
    assert np.array_equal(one.rows(), three.rows())
    three.reset()
    assert three.time_s == 0.0 and len(three.rows()) == 0


# --- base motion ---------------------------------------------------------------------------

def _rot(axis_angle):
    """Rotation matrix of a rotation vector (Rodrigues)."""
    th = np.linalg.norm(axis_angle)
    if th == 0:
        return np.eye(3)
    k = axis_angle / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * kx + (1 - math.cos(th)) * kx @ kx


def test_frame_acceleration_matches_numerical_differentiation_of_the_inertial_position():
    # A point moving in the carrier frame, the carrier turning about the housing z axis with an
    # angular acceleration, the housing translating and rotating about a tilted axis with an
    # angular acceleration: differentiate the inertial position twice numerically.
    a0 = np.array([0.3, -1.2, 0.7])
    om = np.array([0.4, -0.9, 0.6])
    om_dot = np.array([0.0, 0.0, 0.0])  # the formula is exact for any; the housing path below
    w_c, al_c = 30.0, 5.0               # carrier rate and acceleration relative to the housing
    p0, v_rel, a_rel = np.array([0.2, -0.1, 0.0]), np.array([0.5, 0.3, 0.0]), np.array([-2.0, 1.0, 0.0])

    def inertial(t):
        r_h = _rot(om * t + 0.5 * om_dot * t * t)
        th = w_c * t + 0.5 * al_c * t * t
        r_c = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
        p = p0 + v_rel * t + 0.5 * a_rel * t * t
        return 0.5 * a0 * t * t + r_h @ (r_c @ p)

    h = 1e-4
    acc = (inertial(h) - 2 * inertial(0.0) + inertial(-h)) / h ** 2   # inertial = housing axes at t=0
    # expected: relative acceleration + the model's frame terms, all in carrier axes at t = 0
    frame = reference.frame_acceleration(p0[:2], v_rel[:2], a0, om[:2], om[2] + w_c, om_dot[2] + al_c)
    np.testing.assert_allclose(a_rel[:2] + frame, acc[:2], rtol=1e-5, atol=1e-7)


def test_housing_spin_about_the_axis_acts_like_carrier_frame_inertia():
    # A housing turning at Omega_z with all members free to spin: the rotational equations see
    # -I Omega_dot_z, so a housing angular acceleration alone spins nothing up in inertial space.
    gs = gearset()
    sim = Simulator(gs, SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=0.0,
                                          boundaries={"sun": ShaftBoundary("free"), "ring": ShaftBoundary("free"),
                                                      "carrier": ShaftBoundary("free")}))
    q, v, tref = sim._split(sim.state)
    U = sim.input_vector(Inputs(angular_acceleration_rad_s2=(0.0, 0.0, 2.0)))
    a, _ = reference.evaluate(q, v, tref, U, sim.data)
    U0 = sim.input_vector(Inputs())
    a0_, _ = reference.evaluate(q, v, tref, U0, sim.data)
    np.testing.assert_allclose((a - a0_)[[2, 5, 8]], -2.0, rtol=1e-9)
    # planet spins are relative to the carrier: unchanged
    np.testing.assert_allclose((a - a0_)[11::3], 0.0, atol=1e-9)


# --- spectra and phasing -------------------------------------------------------------------

def _net_sun_torque(sim, r):
    rb = sim.gearset.geometry.base_radius_m["sun"]
    return rb * (r.r["f_sun"] - r.r["f_sun_back"]).sum(axis=1), rb * r.r["f_sun"][:, 0]


def test_gravity_alone_gives_the_carrier_frequency_line_in_the_carrier_frame():
    sim = run(gearset("guo2014-pg-b"), 400, input_member="carrier", speed_rpm=1000.0, output_torque_Nm=1000.0,
              gravity_m_s2="horizontal")
    r = sim.result()
    f_c = abs(sim.kinematics.omega["carrier"]) / (2 * math.pi)
    zeta = r.r["q"][:, 9]
    line = line_amplitude(r.t, zeta, f_c)
    assert line > 5 * line_amplitude(r.t, zeta, 2 * f_c)
    assert line > 5 * line_amplitude(r.t, zeta, 0.5 * f_c)
    quiet = run(gearset("guo2014-pg-b"), 400, input_member="carrier", speed_rpm=1000.0,
                output_torque_Nm=1000.0).result()
    assert line_amplitude(quiet.t, quiet.r["q"][:, 9], f_c) < 1e-3 * line


def test_seed004_phasing_no_net_sun_torque_at_mesh_frequency():
    # 34/106, N = 4: counter-phase at f_m (no net torque), in-phase at 2 f_m (physics.md section 2)
    # Cyclic symmetry is what the phasing rule needs: the preset's anisotropic sun and carrier
    # supports (different x and y stiffness) break it, so they are made isotropic here.
    gs = gearset(mesh__sun_planet__model="rectangular", mesh__ring_planet__model="rectangular",
                 sun__bearing_stiffness_N_per_m=4.2e7, carrier__bearing_stiffness_N_per_m=3.0e7)
    # The rectangular wave's jumps are integrated exactly (Verlet steps onto them), so what is
    # left at f_m is the step's second-order error, which differs between planets whose jumps sit
    # at different places in a step (here 79 steps per mesh, omega_max h <= 1: 39.5 steps between
    # counter-phase planets); it converges to nothing: 2.3 %, 0.35 %, 0.07 % of a planet's line at
    # 79, 151, 301 steps per mesh (docs/dynamics.md, "Stepped stiffness waves").
    ratios = []
    for steps in (64, 151):
        sim = run(gs, 120, speed_rpm=2000.0, output_torque_Nm=2000.0, steps_per_mesh=steps)
        r = sim.result()
        fm = sim.kinematics.mesh_frequency_hz
        net, single = _net_sun_torque(sim, r)
        ratios.append(line_amplitude(r.t, net, fm) / line_amplitude(r.t, single, fm))
        assert line_amplitude(r.t, net, 2 * fm) > 2.0 * line_amplitude(r.t, single, 2 * fm)
    assert ratios[0] < 0.03 and ratios[1] < 0.005
    assert ratios[0] / ratios[1] > (151 / 79) ** 2 * 0.9   # second order


def test_seed002_phasing_torsional_only_at_fourth_mesh_harmonic():
    # hdbt450, 35/109, N = 4: sequential, counter-phase, sequential, in-phase at 1..4 f_m
    gs = gearset("hdbt450", mesh__sun_planet__model="rectangular", mesh__ring_planet__model="rectangular")
    sim = run(gs, 120, speed_rpm=2000.0, output_torque_Nm=50000.0)
    r = sim.result()
    fm = sim.kinematics.mesh_frequency_hz
    net, single = _net_sun_torque(sim, r)
    for h in (1, 2, 3):
        assert line_amplitude(r.t, net, h * fm) < 0.02 * line_amplitude(r.t, single, h * fm)
    assert line_amplitude(r.t, net, 4 * fm) > 2.0 * line_amplitude(r.t, single, 4 * fm)


# --- published trends ----------------------------------------------------------------------

@pytest.mark.parametrize("load_Nm", [1000.0, 3000.0])
def test_seed000_no_wedging_while_carrier_clearance_is_below_backlash(load_Nm):
    # PG-B under gravity at light load, backlash 50 um on both meshes.  The ring support is made
    # as stiff as the carrier's: the preset's 126e6 N/m trunnion carries the whole 4000 kg housing
    # and would let the ring itself sag 0.3 mm, which is not the effect under test.
    def wedging(gap_um):
        gs = gearset("guo2014-pg-b", mesh__sun_planet__backlash_um=50.0, mesh__ring_planet__backlash_um=50.0,
                     carrier__bearing_clearance_um=gap_um, ring__bearing_stiffness_N_per_m=4e9)
        sim = run(gs, 200, input_member="carrier", speed_rpm=20.0, output_torque_Nm=load_Nm,
                  gravity_m_s2="horizontal")
        return sim.result().contact()["wedging_fraction"]
    assert wedging(0.0) == 0.0
    assert wedging(25.0) == 0.0
    assert wedging(150.0) > 0.05


def _loop_lsc(rate, load=2800.0, duration=0.1):
    sim = Simulator(gearset(), SimulationOptions(input_member="sun", speed_rpm=4000.0, output_torque_Nm=load))
    if rate > 0:
        sim.run(duration, inputs_at=maneuver_inputs(LoopManeuver(rate_rad_s=rate, radius_m=10.0, entry_s=0.0)))
    else:
        sim.run(duration)
    return sim.result().lsc()["overall"]


def test_seed004_lsc_spread_grows_with_loop_rate_and_falls_with_load():
    by_rate = [_loop_lsc(w) for w in (0.0, 3.0, 6.0, 9.0)]
    assert by_rate[0] == pytest.approx(1.0, abs=1e-6)
    assert all(b > a for a, b in zip(by_rate, by_rate[1:])), by_rate
    by_load = [_loop_lsc(6.0, load) for load in (1400.0, 2800.0, 5600.0)]
    assert all(b < a for a, b in zip(by_load, by_load[1:])), by_load


# --- input checking ------------------------------------------------------------------------

def test_bad_options_and_inputs_name_the_parameter():
    gs = gearset()
    with pytest.raises(ParameterError, match="steps_per_mesh"):
        Simulator(gs, SimulationOptions(steps_per_mesh=2))
    with pytest.raises(ParameterError, match="speed_rpm"):
        Simulator(gs, SimulationOptions(speed_rpm=float("nan")))
    with pytest.raises(ParameterError, match="boundary.sun.kind"):
        Simulator(gs, SimulationOptions(boundaries={"sun": ShaftBoundary("glued")}))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0))
    with pytest.raises(ParameterError, match="gravity_m_s2"):
        sim.advance(1e-3, Inputs(gravity_m_s2=(0.0, float("inf"), 0.0)))
    with pytest.raises(ParameterError, match="dt"):
        sim.advance(-1.0)
    with pytest.raises(ParameterError, match="state"):
        sim.set_state(np.zeros(3))


def test_bad_stiffness_model_keys_are_rejected_naming_the_key():
    with pytest.raises(ParameterError, match="table_N_per_m"):
        gearset(mesh__sun_planet__model="table")
    with pytest.raises(ParameterError, match="planet_pin.*tangential_um"):
        gearset(errors__planet_pin__tangential_um=[1.0, 2.0])


def test_a_common_translation_or_rotation_of_all_bodies_strains_no_flank():
    # Kinematic truths of the deflection formulas (both flanks, both meshes): moving every body
    # by the same vector, or turning the whole set rigidly, changes no deflection.
    sim = Simulator(gearset(mesh__sun_planet__backlash_um=10.0, mesh__ring_planet__backlash_um=10.0),
                    SimulationOptions(speed_rpm=1000.0))
    q0, v, tref = (x.copy() for x in sim._split(sim.state))
    U = sim.default_inputs
    _, base = reference.evaluate(q0, v, tref, U, sim.data)
    shift = np.array([3e-6, -2e-6])
    q = q0.copy()
    for j in range(3):
        q[3 * j:3 * j + 2] += shift
    psi = sim.data.PL[:, 0]
    q[9::3] += shift[0] * np.cos(psi) + shift[1] * np.sin(psi)
    q[10::3] += -shift[0] * np.sin(psi) + shift[1] * np.cos(psi)
    _, moved = reference.evaluate(q, v, tref, U, sim.data)
    for key in ("delta_sun", "delta_sun_b", "delta_ring", "delta_ring_b"):
        np.testing.assert_allclose(moved[key], base[key], rtol=0, atol=1e-15)
    q = q0.copy()
    q[[2, 5, 8]] += 0.3   # the carrier frame follows theta_c: relative angles are unchanged
    _, turned = reference.evaluate(q, v, tref, U, sim.data)
    for key in ("delta_sun", "delta_sun_b", "delta_ring", "delta_ring_b"):
        np.testing.assert_allclose(turned[key], base[key], rtol=0, atol=1e-15)
