"""The compiled 3-D evaluation (gm_kernel.c evaluate_3d) against its numpy twin (reference_3d.py, written
from docs/three-d-dynamics.md) at random states of several gear sets: accelerations and recorded values.

Two implementations of the same equations differ by round-off only; a wrong or missing term gives
differences of the size of the term.  States are random about the static start, displaced by a few
times the mesh deflection (flanks open, back flanks and clearances engage) and moving at about 1 kHz,
so that every term is of the order of the others.  Each compared quantity is held to 1e-10 of the
largest value of its kind over the states (conditioning: the accelerations are sums of terms of about
their own size, each exact to a few ulps; measured 1e-15 to 1e-13)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import layout as L
from fmu_gearbox.physics.dynamics import reference_3d as R3
from fmu_gearbox.physics.dynamics.cdata import gearset_text
from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator

from .dynamics_helpers import gearset

TOL = 1e-10
BASE_MOTION = {L.U_GRAVITY: (1.5, -9.81, 4.0), L.U_OMEGA: (2.0, -1.2, 0.7), L.U_OMEGA_DOT: (30.0, -20.0, 15.0),
               L.U_ACCEL: (3.0, -2.0, 5.0)}


def _scales(sim, d3, delta):
    """Random displacement [m, rad] and velocity [m/s, rad/s] scales per coordinate: delta [m] at the
    mesh (rotations over their radii, tilts over the face width) and 1 kHz."""
    P, n = sim.data.P, d3.n
    dq = np.full(6 * (n + 3), delta)
    for j, r in ((L.CARRIER, P[L.P_RC]), (L.RING, P[L.P_RBR]), (L.SUN, P[L.P_RBS])):
        dq[3 * j + 2] = delta / r
    for k in range(n):
        dq[L.planet_dof(k) + 2] = delta / P[L.P_RBP]
    for b in range(n + 3):
        dq[d3.oop(b) + 1:d3.oop(b) + 3] = delta / np.max(d3.face_width)
    return dq, 2.0 * math.pi * 1e3 * dq


class _Case:
    """A 3-D Simulator (RK4: its rows are plain evaluations) and the twin's data of the same gear set."""

    def __init__(self, gs, **options):
        opts = dict(speed_rpm=1000.0, output_torque_Nm=500.0, three_d=True, integrator="rk4")
        opts.update(options)
        self.sim = Simulator(gs, SimulationOptions(**opts))
        self.d3 = R3.three_d_data(gearset_text(gs, three_d=True))
        self.model = self.sim.model
        self.nq = self.model.n_q
        self.start = self.model.get_state()

    def both(self, q, v, U):
        """(compiled, twin): each (accelerations, record vector) at q, v and the start's reference angles."""
        s = self.start.copy()
        s[1:1 + self.nq], s[1 + self.nq:1 + 2 * self.nq] = q, v
        self.model.set_state(s)
        row = self.model.row_now(U)
        a_c, rec_c = row[1 + 2 * self.nq:1 + 3 * self.nq], row[1 + 3 * self.nq:]
        tref = s[1 + 2 * self.nq:1 + 2 * self.nq + 3]
        a_t, rec = R3.evaluate_3d(q, v, tref, U, self.sim.data, self.d3)
        return (a_c, rec_c), (a_t, np.concatenate([R3.record_planar(rec), R3.record_3d(rec)])), rec

    def random_states(self, count, delta, base_motion, seed=0):
        """count states about the start, displaced by about delta [m] at the meshes (_scales)."""
        rng = np.random.default_rng(seed)
        q0, v0 = self.start[1:1 + self.nq], self.start[1 + self.nq:1 + 2 * self.nq]
        U = self.sim.default_inputs.copy()
        if base_motion:
            for at, values in BASE_MOTION.items():
                U[at:at + 3] = values
        dq, dv = _scales(self.sim, self.d3, delta)
        return [(q0 + dq * rng.standard_normal(self.nq), v0 + dv * rng.standard_normal(self.nq), U)
                for _ in range(count)]


def _groups(n):
    """Index groups of the accelerations by kind (translations, spins, axial, tilts) and of the record
    (flank forces, deflections, bearing forces, shaft torques, energies, powers, axial mesh forces,
    tilting moments, face-load factors, station forces, axial support forces)."""
    nqp, nb = 3 * (n + 3), n + 3
    a = {"translation": [i for i in range(nqp) if i % 3 != 2], "spin": list(range(2, nqp, 3)),
         "axial": list(range(nqp, 2 * nqp, 3)), "tilt": [i for i in range(nqp, 2 * nqp) if (i - nqp) % 3 != 0]}
    r = {"flank_force": range(0, 4 * n), "deflection": range(4 * n, 8 * n), "bearing": range(8 * n, 10 * n),
         "shaft": range(10 * n, 10 * n + 3), "energy": range(10 * n + 3, 10 * n + 5),
         "power": range(10 * n + 5, 10 * n + 7)}
    o = 10 * n + 7
    r.update({"axial_mesh": range(o, o + 2 * n), "tilting_moment": range(o + 2 * n, o + 4 * n),
              "face_load_factor": range(o + 4 * n, o + 6 * n), "station": range(o + 6 * n, o + 6 * n + 2 * nb),
              "axial_support": range(o + 6 * n + 2 * nb, o + 6 * n + 3 * nb)})
    return a, r


def _agreement(case, states):
    """The largest difference per group over the states, relative to the group's largest value."""
    compiled, twin, recs = [], [], []
    for q, v, U in states:
        c, t, rec = case.both(q, v, U)
        compiled.append(np.concatenate(c))
        twin.append(np.concatenate(t))
        recs.append(rec)
    compiled, twin = np.array(compiled), np.array(twin)
    ga, gr = _groups(case.d3.n)
    out = {}
    for groups, at in ((ga, 0), (gr, case.nq)):
        for name, idx in groups.items():
            cols = [at + i for i in idx]
            scale = np.max(np.abs(compiled[:, cols]))
            out[name] = np.max(np.abs(compiled[:, cols] - twin[:, cols])) / scale if scale > 0.0 else \
                np.max(np.abs(twin[:, cols]))
    return out, recs


def _assert_agree(case, states):
    err, recs = _agreement(case, states)
    bad = {k: e for k, e in err.items() if not e <= TOL}
    assert not bad, f"twin and kernel differ (relative to each group's largest value): {bad}"
    return recs


def _coverage(recs):
    """How many flanks were open, back flanks loaded (the nonlinear branches the states reached)."""
    drive = np.concatenate([np.concatenate([r["f_sun"], r["f_ring"]]) for r in recs])
    back = np.concatenate([np.concatenate([r["f_sun_back"], r["f_ring_back"]]) for r in recs])
    return np.mean(drive == 0.0), np.mean(back > 0.0)


# --- the cases -----------------------------------------------------------------------------------------

def test_helical_seed_preset_with_contact_loss_and_back_sides():
    """guo2014-pg-a (7.5 deg helix) with the 3-D defaults, backlash so that back flanks can load; random
    states with and without every base-motion input."""
    case = _Case(gearset("guo2014-pg-a", mesh__sun_planet__backlash_um=4.0, mesh__ring_planet__backlash_um=4.0,
                         mesh__sun_planet__model="trapezoidal", mesh__ring_planet__model="trapezoidal"))
    recs = []
    for base_motion in (False, True):
        recs += _assert_agree(case, case.random_states(6, 3e-6, base_motion, seed=int(base_motion)))
    open_fraction, back_fraction = _coverage(recs)
    assert open_fraction > 0.1 and back_fraction > 0.05   # contact loss and back sides were reached
    # the 3-D outputs are non-trivial here: helical thrust, tilting moments, face-load factors
    assert np.max(np.abs(np.concatenate([r["axial_mesh_force"] for r in recs]))) > 0.0
    assert np.max(np.concatenate([r["face_load_factor"] for r in recs])) > 1.0


def test_spur_set_with_axial_and_station_clearances_under_base_motion():
    """peng2022-loop (spur, seed 004's printed axial data) with axial play on every body and radial station
    clearances on the sun and the planets: dead zones open and closed."""
    gs = gearset("peng2022-loop", three_d__sun__axial_clearance_um=3.0, three_d__carrier__axial_clearance_um=5.0,
                 three_d__planet__axial_clearance_um=2.0, three_d__ring__axial_clearance_um=1.0,
                 three_d__sun__station_clearance_um=[2.0, 4.0], three_d__planet__station_clearance_um=1.0,
                 three_d__planet__bearing_a_share=0.7)
    # the sun's station bearings: their frame moment in the external power (the power balance below)
    case = _Case(gs, input_member="sun", speed_rpm=4000.0, output_torque_Nm=2800.0)
    recs = _assert_agree(case, case.random_states(8, 3e-6, True, seed=2))
    axial = np.concatenate([r["axial_support_force"] for r in recs])
    assert np.mean(axial == 0.0) > 0.05 and np.mean(axial != 0.0) > 0.05   # inside and outside the play
    stations = np.concatenate([r["station_force"][2:].ravel() for r in recs])
    assert np.mean(stations == 0.0) > 0.02 and np.mean(stations > 0.0) > 0.3


def test_double_helical_set_with_lead_errors_runout_and_tilted_pins():
    """hdbt450 (25 deg double helix, 4 planets) with lead slope errors, axial runout of sun and planets and
    tilted pins, under base motion."""
    gs = gearset("hdbt450", three_d__sun_planet__lead_slope_error_um=8.0, three_d__ring_planet__lead_slope_error_um=-5.0,
                 three_d__sun__axial_runout_urad=200.0, three_d__sun__axial_runout_phase_deg=30.0,
                 three_d__planet__axial_runout_urad=100.0, three_d__planet__pin_tilt_radial_urad=150.0,
                 three_d__planet__pin_tilt_tangential_urad=-80.0)
    case = _Case(gs, speed_rpm=300.0, output_torque_Nm=2e5)
    assert np.any(case.d3.dh_rows != 0.0) and np.any(case.d3.preload != 0.0) and np.any(case.d3.wobble != 0.0)
    _assert_agree(case, case.random_states(6, 3e-6, True, seed=3))


def test_star_arrangement_with_rolling_element_planet_bearings():
    """eecs-row1 (carrier held: a star stage, 5 planets) with a 15 deg helix and its rolling-element planet
    bearings (the planar law at the mass centre plus the 3-D remainder)."""
    gs = gearset("eecs-row1", gearset__helix_angle_deg=15.0, three_d__helix_hand="left", planet__rollers=15,
                 planet__roller_contact_stiffness=8.6e8, planet__bearing_clearance_um=2.0)
    case = _Case(gs, speed_rpm=1500.0, output_torque_Nm=200.0)
    assert case.sim.data.P[L.P_NROLL] > 0
    _assert_agree(case, case.random_states(5, 3e-6, True, seed=4))


ROLLERS = dict(gearset__helix_angle_deg=15.0, three_d__helix_hand="left", planet__rollers=15,
               planet__roller_contact_stiffness=8.6e8, planet__bearing_clearance_um=2.0)


@pytest.mark.parametrize("law", [
    dict(three_d__planet__roller_slices=4, planet__roller_exponent=10.0 / 9.0),
    dict(three_d__planet__roller_slices=3, three_d__planet__bearing_a_share=0.7),
    dict(three_d__planet__roller_slices=6, three_d__planet__roller_law="line_contact",
         three_d__planet__roller_crown="circular", three_d__planet__roller_crown_drop_um=3.0),
    dict(three_d__planet__roller_slices=6, three_d__planet__roller_law="line_contact",
         three_d__planet__roller_crown="logarithmic", three_d__planet__roller_crown_drop_um=1.0),
], ids=["planar law", "unequal rows", "line law, circular crown", "line law, logarithmic crown"])
def test_sliced_rolling_element_bearings(law):
    """Sliced rolling-element planet bearings (gm_kernel.c x3_roller_bearing) on the star stage: the planar
    law in laminae, unequal rows, the line-contact law with either crown."""
    case = _Case(gearset("eecs-row1", **ROLLERS, **law), speed_rpm=1500.0, output_torque_Nm=200.0)
    assert case.d3.roller_slices > 0
    _assert_agree(case, case.random_states(3, 3e-6, True, seed=13))


@pytest.mark.parametrize("name, overrides, options", [
    ("guo2014-pg-a", dict(three_d__face_slices=8, three_d__sun_planet__lead_slope_error_um=30.0,
                          mesh__sun_planet__backlash_um=4.0, mesh__ring_planet__backlash_um=4.0), {}),
    ("hdbt450", dict(three_d__face_slices=5), dict(speed_rpm=300.0, output_torque_Nm=2e5)),
])
def test_face_sliced_meshes(name, overrides, options):
    """Face slices (gm_kernel.c x3_slices): a helical set with a 30 um lead error (partial face contact)
    and back flanks, a double helix; the slices' K_H-beta among the records."""
    case = _Case(gearset(name, **overrides), **options)
    recs = _assert_agree(case, case.random_states(6, 3e-6, True, seed=12))
    khb = np.concatenate([r["face_load_factor"].ravel() for r in recs])
    assert np.any(khb > 2.0) and np.any((khb > 0.0) & (khb < 2.0))   # partial and full face contact


@pytest.mark.parametrize("slices", [0, 5])
def test_profile_errors_power(slices):
    """Profile errors (static TE) on both meshes, back flanks loading: the external power holds the error's
    power, e' times the flanks' spring forces (per slice when sliced), in the kernel as in the twin; it is
    not small here (a test that the power is the same in both, not that both leave it out)."""
    gs = gearset("guo2014-pg-a", three_d__face_slices=slices, mesh__sun_planet__profile_error_um=[3.0, 1.0],
                 mesh__ring_planet__profile_error_um=[2.0], mesh__sun_planet__backlash_um=4.0,
                 mesh__ring_planet__backlash_um=4.0)
    case = _Case(gs, speed_rpm=3000.0)
    states = case.random_states(4, 3e-6, False, seed=21)
    recs = _assert_agree(case, states)
    # the error's share of the external power: the twin's record without it (its rate zeroed)
    table = case.sim.data.ET
    case.sim.data.ET = np.zeros_like(table)
    try:
        without = [R3.evaluate_3d(*_twin_args(case, state))[1]["external_power"] for state in states]
    finally:
        case.sim.data.ET = table
    share = max(abs(r["external_power"] - w) / abs(r["external_power"]) for r, w in zip(recs, without))
    assert share > 1e-4, share


def _twin_args(case, state):
    q, v, U = state
    return q, v, case.start[1 + 2 * case.nq:1 + 2 * case.nq + 3], U, case.sim.data, case.d3


def test_misaligned_bores_on_a_turning_carrier():
    """guo2014-pg-a with every central member's bore tilted and offset (the supports' zero turning at -w_c
    in the carrier frame), the ring on station bearings with unequal clearances, under base motion."""
    bores = {f"three_d__{m}__{key}": value for m, sign in (("sun", 1.0), ("ring", -1.0), ("carrier", 0.5))
             for key, value in (("bore_tilt_x_urad", 300.0 * sign), ("bore_tilt_y_urad", -200.0 * sign),
                                ("bore_offset_x_um", 20.0 * sign), ("bore_offset_y_um", -10.0 * sign))}
    gs = gearset("guo2014-pg-a", three_d__ring__station_clearance_um=[1.0, 3.0], three_d__ring__bearing_a_mm=-80.0,
                 three_d__ring__bearing_b_mm=150.0, three_d__ring__bearing_a_share=0.6, **bores)
    case = _Case(gs, speed_rpm=3000.0)   # the ring's station bearings' work in the record
    assert np.all(np.any(case.d3.bore != 0.0, axis=1))
    _assert_agree(case, case.random_states(5, 3e-6, True, seed=8))


def test_carrier_bearing_in_the_ring():
    """Seed 000's topology (carrier.bearing_to = 'ring': an internal bearing) on a 10 deg helical PG-B."""
    gs = gearset("guo2014-pg-b", carrier__bearing_to="ring", carrier__bearing_clearance_um=5.0,
                 gearset__helix_angle_deg=10.0)
    case = _Case(gs, speed_rpm=500.0, output_torque_Nm=300.0)   # its moment out of the carrier's equation
    _assert_agree(case, case.random_states(5, 3e-6, True, seed=5))


# --- the twin's record against the power balance ------------------------------------------------------

CONSTANT = {"mesh__sun_planet__model": "constant", "mesh__ring_planet__model": "constant"}
BORES = {"three_d__sun__bore_tilt_x_urad": 300.0, "three_d__ring__bore_offset_y_um": 20.0,
         "three_d__ring__bore_tilt_y_urad": 250.0, "three_d__carrier__bore_tilt_y_urad": -400.0,
         "three_d__carrier__bore_offset_x_um": 10.0}
POWER_TOL = 2e-10


def _power_residual(case, q, v, U, steps=(2e-7, 5e-8, 1.25e-8)):
    """dE/dt + P_diss - P_ext at (q, v) [relative to the largest of the three]: E = kinetic + potential
    energy of the twin's record, differentiated along the motion (q + s v + s^2 a / 2, v + s a, the
    references turning at their speeds, the housing's rate changing at its given rate: the rotors' Jacobi
    potential depends on it) by central differences of s = h and 2 h, Richardson-extrapolated (error
    ~ (w h)^4 at w ~ 1e4 rad/s: 1e-13), the smallest over three steps h: a contact's kink within 2 h of
    the state spoils the larger ones only (hundreds of roller laminae put one within 1e-7 s), a missing
    work spoils all alike.  Zero for a model whose record
    holds every work: the energy argument the twin's record (and, through the comparison above, the
    kernel's) is held to."""
    tref = case.start[1 + 2 * case.nq:1 + 2 * case.nq + 3]
    speed = U[L.U_SPEED:L.U_SPEED + 3]
    a, rec = R3.evaluate_3d(q, v, tref, U, case.sim.data, case.d3)

    def energy(s_):
        U_s = U.copy()
        U_s[L.U_OMEGA:L.U_OMEGA + 3] += s_ * U[L.U_OMEGA_DOT:L.U_OMEGA_DOT + 3]
        _, r = R3.evaluate_3d(q + s_ * v + 0.5 * s_ * s_ * a, v + s_ * a, tref + s_ * speed, U_s, case.sim.data,
                              case.d3)
        return r["kinetic_energy"] + r["potential_energy"]

    def rate(step):
        return (energy(step) - energy(-step)) / (2.0 * step)

    residuals = []
    for h in steps:
        de = (4.0 * rate(h) - rate(2.0 * h)) / 3.0
        powers = (de, rec["dissipated_power"], rec["external_power"])
        residuals.append((de + rec["dissipated_power"] - rec["external_power"]) / max(abs(x) for x in powers))
    return min(residuals, key=abs)


# Conservative laws only (face slices are: their potential is the record's): constant mesh stiffness (a stiffness wave's parametric work is not in the
# record), no runout (a prescribed displacement), isotropic bearings behind clearances (an anisotropic
# law on a circular dead zone is no gradient), rolling elements only with the cage held (it turns with the
# planet without a reaction on its spin) and of exponent 1 (the 10/9 law's curvature at contact defeats the
# differences).
POWER_CASES = {
    "helical, contact loss, back flanks, base motion": (
        "guo2014-pg-a", dict(speed_rpm=20000.0), True,
        dict(CONSTANT, mesh__sun_planet__backlash_um=4.0, mesh__ring_planet__backlash_um=4.0)),
    "double helix, lead errors, tilted pins, axial and station play, base motion": (
        "hdbt450", dict(speed_rpm=1000.0, output_torque_Nm=2e4), True,
        dict(CONSTANT, three_d__sun_planet__lead_slope_error_um=8.0, three_d__planet__pin_tilt_radial_urad=150.0,
             three_d__sun__axial_clearance_um=3.0, three_d__planet__axial_clearance_um=2.0,
             three_d__carrier__axial_clearance_um=4.0, three_d__planet__station_clearance_um=[1.0, 2.0],
             three_d__planet__bearing_a_share=0.7, three_d__ring__bearing_a_mm=-100.0,
             three_d__ring__bearing_b_mm=400.0)),
    "face slices in partial contact, double helix": (
        "guo2014-pg-a", dict(speed_rpm=20000.0), True,
        dict(CONSTANT, gearset__double_helical=True, three_d__face_slices=6,
             three_d__sun_planet__lead_slope_error_um=30.0, mesh__sun_planet__backlash_um=4.0)),
    "sliced rollers, unequal rows": (   # the cage held (cage_ratio 0): its turning would do work
        "eecs-row1", dict(speed_rpm=1500.0, output_torque_Nm=200.0), True,
        dict(CONSTANT, gearset__helix_angle_deg=15.0, three_d__helix_hand="left", planet__rollers=15,
             planet__roller_contact_stiffness=8.6e8, planet__roller_exponent=1.0, planet__bearing_clearance_um=2.0,
             planet__cage_ratio=0.0, three_d__planet__roller_slices=4, three_d__planet__bearing_a_share=0.7)),
    "misaligned bores, fast carrier": (
        "guo2014-pg-a", dict(speed_rpm=20000.0), True, dict(CONSTANT, **BORES)),
    # the profile error's power (e' times the flanks' spring forces) in the external power
    "profile errors, contact loss, back flanks": (
        "peng2022-loop", dict(speed_rpm=3000.0, output_torque_Nm=200.0), False,
        dict(CONSTANT, mesh__sun_planet__profile_error_um=[3.0, 1.0], mesh__ring_planet__profile_error_um=[2.0],
             mesh__sun_planet__backlash_um=2.0)),
    "profile errors on face slices, helical": (
        "guo2014-pg-a", dict(speed_rpm=20000.0), True,
        dict(CONSTANT, three_d__face_slices=5, three_d__sun_planet__lead_slope_error_um=30.0,
             mesh__sun_planet__profile_error_um=[3.0], mesh__ring_planet__profile_error_um=[2.0, 1.0])),
}
# where the kernel departed from the derivation until this twin's balance found it (docs/three-d-dynamics.md
# "The numpy twin of the 3-D evaluation"): a carrier bearing in the ring (its damper's moment was in the
# carrier's equation), station bearings of a central member (the frame's moment and a misaligned bore's
# moving zero: their work was unrecorded).  The kernel now equals the twin on them (the tests above).
DEPARTURES = {
    "carrier bearing in the ring": (
        "guo2014-pg-b", dict(speed_rpm=500.0, output_torque_Nm=300.0), False,
        dict(CONSTANT, carrier__bearing_to="ring", carrier__bearing_damping_ratio=0.1, gearset__helix_angle_deg=10.0)),
    "sun on station bearings": (
        "peng2022-loop", dict(input_member="sun", speed_rpm=12000.0, output_torque_Nm=2800.0), True,
        dict(CONSTANT, three_d__sun__station_clearance_um=[2.0, 4.0])),
    "ring on station bearings in a misaligned bore": (
        "guo2014-pg-a", dict(speed_rpm=20000.0), True,
        dict(CONSTANT, three_d__ring__station_clearance_um=[1.0, 3.0], three_d__ring__bearing_a_mm=-80.0,
             three_d__ring__bearing_b_mm=150.0, **BORES)),
}


def _power_case(spec):
    name, options, base_motion, overrides = spec
    case = _Case(gearset(name, **overrides), **options)
    return case, case.random_states(3, 3e-6, base_motion, seed=9)


@pytest.mark.parametrize("label", list(POWER_CASES) + list(DEPARTURES))
def test_the_twins_record_closes_the_power_balance(label):
    case, states = _power_case({**POWER_CASES, **DEPARTURES}[label])
    residual = [_power_residual(case, *state) for state in states]
    # a profile error's table is piecewise linear in the clock: its slope jumps at each of its samples, so
    # the differences straddle a kink more often (measured up to 2.6e-10; without its power 1e-5 to 1.5e-3)
    tol = 10.0 * POWER_TOL if label.startswith("profile errors") else POWER_TOL
    assert max(abs(r) for r in residual) < tol, residual


def test_a_wrong_term_is_seen():
    """Control: the comparison sees a change of one term of the size of a real one (the tilting mesh
    stiffness 1 % off)."""
    case = _Case(gearset("guo2014-pg-a"))
    states = case.random_states(3, 1e-6, False, seed=6)
    case.d3.tilt_stiffness = case.d3.tilt_stiffness * 1.01
    err, _ = _agreement(case, states)
    assert err["tilt"] > 1e3 * TOL


@pytest.mark.parametrize("line", ["elastic_ring.on 1", "housing.on 1"])
def test_what_the_twin_does_not_take_is_refused(line):
    text = gearset_text(gearset("guo2014-pg-a"), three_d=True) + line + "\n"
    with pytest.raises(ParameterError, match=line.split()[0].replace(".", r"\.")):
        R3.three_d_data(text)


def test_a_planar_text_is_refused():
    with pytest.raises(ParameterError, match="three_d.on"):
        R3.three_d_data(gearset_text(gearset("guo2014-pg-a")))
