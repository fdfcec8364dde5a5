"""A central member's bearing bore misaligned in the housing (docs/three-d-dynamics.md, "Manufacturing
errors"): the support's zero is fixed in the housing, so in the kernel's carrier frame it turns at
minus the carrier speed.  Against independent truths: rigid-body alignment with the bore (a member
on its bearings alone), ISO 6336-1's linear face-load law and the lead-slope error (another path
through the kernel), the rotation between the housing and the carrier frame, the unchanged
linearisation (modal model and step bound), and the runs without it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import simulator as simulator_module
from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator
from fmu_gearbox.physics.dynamics.three_d import BORE_VALUES
from fmu_gearbox.physics.modal3d import modes3d
from fmu_gearbox.physics.model3d import build_model3d
from fmu_gearbox.physics.params import load_gearset

from .dynamics_helpers import preset_doc
from .test_dynamics3d import three_d_doc

BODY = {"carrier": 0, "ring": 1, "sun": 2}
STIFF = {"tilting_stiffness_Nm_per_rad": 1e13}


def _oop(sim, body: int) -> slice:
    """The state's z, theta_1, theta_2 of body (carrier 0, ring 1, sun 2, planet k 3 + k)."""
    start = 1 + sim.model.n_q // 2 + 3 * body
    return slice(start, start + 3)


def _to_carrier(hx, hy, phi):
    """Housing-axes components -> the carrier frame's, the carrier at phi from the housing."""
    return np.cos(phi) * hx + np.sin(phi) * hy, -np.sin(phi) * hx + np.cos(phi) * hy


def _iso_k_h_beta(slope, b, k, f_mesh):
    """ISO 6336-1's linear face-load factor for the face slope |slope| over the face width b."""
    x = b * np.abs(slope) * (k / b) / (f_mesh / b)      # F_beta_y c_gamma / (F_m / b)
    return np.where(x <= 2.0, 1.0 + 0.5 * x, np.sqrt(2.0 * np.maximum(x, 0.0)))


# -- 1. no misalignment: the results of before ----------------------------------------------------------

def test_zero_misalignment_changes_nothing(monkeypatch):
    """On a preset (guo2014-pg-a, 3-D): the keys at 0 write no data and give the rows of the file
    without them, and even the kernel's bore terms run with zeros (a forced all-zero line) leave
    every recorded value bit for bit."""
    opts = SimulationOptions(speed_rpm=1000.0, output_torque_Nm=500.0, three_d=True)
    base = preset_doc("guo2014-pg-a")
    assert "three_d" not in base    # (so the tables below are the only 3-D data)
    zeros = dict(base, three_d={m: {"bore_tilt_x_urad": 0.0, "bore_tilt_y_urad": 0.0, "bore_offset_x_um": 0.0,
                                    "bore_offset_y_um": 0.0} for m in BODY})
    rows = []
    for doc, forced in ((base, False), (zeros, False), (base, True)):
        if forced:
            text = simulator_module.gearset_text
            line = "three_d.bore_misalignment " + " ".join(["0.0"] * (3 * BORE_VALUES))
            monkeypatch.setattr(simulator_module, "gearset_text",
                                lambda *a, **k: text(*a, **k).rstrip("\n") + "\n" + line + "\n")
        sim = Simulator(load_gearset(doc), opts)
        sim.run(2 * sim.mesh_period_s)
        rows.append(sim.rows())
    assert np.array_equal(rows[0], rows[1]) and np.array_equal(rows[0], rows[2])
    monkeypatch.undo()
    # a control: a misaligned sun bore does change them
    tilted = dict(base, three_d={"sun": {"bore_tilt_x_urad": 50.0}})
    sim = Simulator(load_gearset(tilted), opts)
    sim.run(2 * sim.mesh_period_s)
    assert not np.array_equal(sim.rows(), rows[0])


# -- 2. a member on its bearings alone follows its bore ------------------------------------------------

@pytest.mark.parametrize("member", ["sun", "ring", "carrier"])
@pytest.mark.parametrize("stations", [False, True])
def test_a_member_on_its_bearings_alone_lines_up_with_its_bore(member, stations):
    """The meshes made soft (1e2 N/m against 1e8 N/m bearings) and unloaded, every member sits on its
    own bearings: a bore tilted by (gamma_x, gamma_y) about the mesh mid-plane and offset by e there
    holds its member tilted by gamma and with its mass centre (at z_G) on the bore axis,
    e + gamma x z_G z_hat, whatever the stations' positions and shares (unequal here, so the
    remainder's station coupling of translation and tilt is at work).  Aligned with its bore, the
    member loads neither station.  The other members stay on the nominal axis.  With the radial
    bearing at the stations (station_clearance_um = 0) the same holds through x3_station_bearing."""
    gx, gy, ex, ey, z_g = 300e-6, -120e-6, 4e-6, -2.5e-6, 6e-3
    data = {"bore_tilt_x_urad": 1e6 * gx, "bore_tilt_y_urad": 1e6 * gy, "bore_offset_x_um": 1e6 * ex,
            "bore_offset_y_um": 1e6 * ey, "bearing_a_mm": -10.0, "bearing_b_mm": 40.0, "bearing_a_share": 0.7,
            "centre_of_mass_mm": 1e3 * z_g, "tilting_stiffness_Nm_per_rad": 3e4}
    if stations:
        data["station_clearance_um"] = 0.0
    d = three_d_doc(**{member: data})
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["stiffness_N_per_m"] = 1e2
        d["mesh"][m]["model"] = "constant"
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1.0, output_torque_Nm=0.0, three_d=True))
    sim.run(20 * sim.max_step_s)
    state = sim.get_state()
    phi = state[1 + 2]
    b = BODY[member]
    x, y = _to_carrier(ex + gy * z_g, ey - gx * z_g, phi)
    t1, t2 = _to_carrier(gx, gy, phi)
    # the soft meshes (1e2 N/m) pull with 1e-6 of the bearings' stiffness
    np.testing.assert_allclose(state[1 + 3 * b:3 + 3 * b], [x, y], rtol=1e-5)
    np.testing.assert_allclose(state[_oop(sim, b)][1:], [t1, t2], rtol=1e-5)
    for other in set(BODY.values()) - {b}:
        assert np.max(np.abs(state[_oop(sim, other)][1:])) < 1e-5 * gx
        assert np.max(np.abs(state[1 + 3 * other:3 + 3 * other])) < 1e-5 * ex
    out = sim.outputs()
    k_station = 0.7e8 * gx * 10e-3   # the force a station would carry were the member left on the axis
    assert out["support_force_a_N"][b] < 1e-5 * k_station and out["support_force_b_N"][b] < 1e-5 * k_station


@pytest.mark.parametrize("member", ["sun", "ring", "carrier"])
@pytest.mark.parametrize("stations", [False, True])
def test_a_member_alone_stays_on_its_bore_while_the_carrier_turns(member, stations):
    """As above, with the carrier turning (sun at 3000 rpm, ring held; 1000 rpm for the carrier
    itself) for half a revolution, RK4: in the kernel's frame the bore's zero turns at -Omega_c,
    and the member, alone on its bearings, stays on it -- turned back into housing axes its mass
    centre stands at e + gamma x z_G z_hat and its tilt at gamma (1e-5, past the start's ringing;
    its dampers at zeta = 0.4, the planets' too).  This holds only if the dampers read the
    deflection's rate v - q0' (the housing-frame rate of a bore that does not move in the
    housing): damping v alone put the sun's mass centre 1 % off e at 12000 rpm, the tilt's
    remainder damper left out 1.6 % off gamma (both scale with the speed)."""
    gx, gy, ex, ey, z_g = 300e-6, -120e-6, 4e-6, -2.5e-6, 6e-3
    data = {"bore_tilt_x_urad": 1e6 * gx, "bore_tilt_y_urad": 1e6 * gy, "bore_offset_x_um": 1e6 * ex,
            "bore_offset_y_um": 1e6 * ey, "bearing_a_mm": -10.0, "bearing_b_mm": 40.0, "bearing_a_share": 0.7,
            "centre_of_mass_mm": 1e3 * z_g, "tilting_stiffness_Nm_per_rad": 3e4}
    if stations:
        data["station_clearance_um"] = 0.0
    d = three_d_doc(**{member: data})
    for m in {member, "planet"}:
        d[m]["bearing_damping_ratio"] = 0.4   # settles the start's ringing (it starts at rest, the zero moving)
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["stiffness_N_per_m"] = 1e2
        d["mesh"][m]["model"] = "constant"
    # the carrier slower: its tilted pins carry the planets' centrifugal load, a second-order term the
    # model leaves out (model3d), which moves it by 7e-5 at 3000 rpm, 1.2e-3 at 12000 (as Omega^2)
    speed, tol = (1000.0, 2e-5) if member == "carrier" else (3000.0, 1e-5)
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=speed, output_torque_Nm=0.0, three_d=True,
                                                       integrator="rk4"), record_every=4)
    w_c = sim.model.kinematics()[0][0]
    sim.run(0.5 * 2 * math.pi / abs(w_c))
    rows = sim.rows()
    rows = rows[len(rows) // 2:]                                  # past the start's ringing
    phi = rows[:, 1 + 2]
    assert np.ptp(phi) > 0.5                                      # rad: the frame does turn
    b = BODY[member]
    c = sim.three_d_columns
    hx, hy = _to_carrier(rows[:, 1 + 3 * b], rows[:, 2 + 3 * b], -phi)
    tx, ty = _to_carrier(rows[:, c["q"] + 3 * b + 1], rows[:, c["q"] + 3 * b + 2], -phi)
    np.testing.assert_allclose(hx, ex + gy * z_g, rtol=tol)
    np.testing.assert_allclose(hy, ey - gx * z_g, rtol=tol)
    np.testing.assert_allclose(tx, gx, rtol=tol)
    np.testing.assert_allclose(ty, gy, rtol=tol)


# -- 3. the face-load factor: as a lead error, by the linear law -----------------------------------------

def _stiff_doc(**three_d):
    """Every body's tilt held by stiff station springs, constant mesh stiffness: each flank's face
    slope is then the misalignment's alone."""
    bodies = {m: {**STIFF, **three_d.get(m, {})} for m in ("sun", "ring", "carrier", "planet")}
    d = three_d_doc(**{**three_d, **bodies})
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    return d


def test_sun_bore_tilt_loads_the_face_as_the_equivalent_lead_error():
    """The sun's bore tilted by gamma (housing axes, turned into the carrier frame by the carrier's
    angle at the start: its elastic wind-up under load), the bodies' tilts held: planet k's sun mesh sees the face slope w_k . gamma, w_k = z x t_k its
    face direction (t_k at psi_k - alpha_s + 90 deg), and the ring meshes none.  Its K_Hbeta is ISO
    6336-1's linear case with F_beta_y = b |w_k . gamma| -- both branches, two tilts -- and equals,
    with the tilting moment, the run with no bore tilt and the lead slope error f = b w_k . gamma of
    the same planet's mesh (a constant face slope the kernel adds on another path).  Changed with the
    line spring's partial face contact (docs/three-d-dynamics.md): the meshes in partial contact are
    softer, so the planets' loads part (5e-4) and each factor is ISO's at its mesh's own load."""
    torque, b = 300.0, 20e-3
    psi = np.radians([0.0, 120.0, 240.0])
    for gx, gy in ((40e-6, 15e-6), (-400e-6, 250e-6)):
        sim = Simulator(load_gearset(_stiff_doc(sun={"bore_tilt_x_urad": 1e6 * gx, "bore_tilt_y_urad": 1e6 * gy})),
                        SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True))
        gs = sim.gearset
        out = sim.outputs()
        k = gs.mesh_stiffness_N_per_m["sun_planet"]
        f_mesh = abs(sim.model.kinematics()[1][2]) / (3 * gs.geometry.base_radius_m["sun"])
        line = psi - gs.alpha_s_rad
        t1, t2 = _to_carrier(gx, gy, sim.get_state()[1 + 2])       # the carrier's (elastic) angle at the start
        slope = -t1 * np.cos(line) - t2 * np.sin(line)               # w_k . gamma
        # each mesh's own load (the partial-contact mesh is the softer, dF/dc = k (1 + c/u) / 2, so the
        # loads part from the mean by 5e-4 under the line spring's partial face contact; ISO's F_m is the mesh's)
        assert np.allclose(out["f_sun"], f_mesh, rtol=2e-3)
        np.testing.assert_allclose(out["face_load_factor_sun_planet"], _iso_k_h_beta(slope, b, k, out["f_sun"]),
                                   rtol=1e-6)
        np.testing.assert_allclose(out["face_load_factor_ring_planet"], 1.0, atol=1e-6)
        # the same planet's mesh with the equivalent lead error instead (the lead error is every planet's)
        lead = Simulator(load_gearset(_stiff_doc(sun_planet={"lead_slope_error_um": 1e6 * b * slope[0]})),
                         SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True)).outputs()
        # the equivalence holds at the mesh's own load: under the line spring's partial face contact the
        # loads share by the meshes' (slope-dependent) stiffness, so the lead error on every planet
        # leaves planet 1 another load than the bore tilt does (4.7e-4 apart); both are ISO's factor and
        # the triangle's moment at their loads (F (b/2 - L/3), L = sqrt(2 F b / (k |slope|)), partial;
        # k b^2/12 |slope| full)
        for run in (out, lead):
            f1 = run["f_sun"][0]
            assert run["face_load_factor_sun_planet"][0] == pytest.approx(
                float(_iso_k_h_beta(slope[0], b, k, f1)), rel=1e-6)
            if _iso_k_h_beta(slope[0], b, k, f1) > 2.0:
                moment = f1 * (b / 2 - math.sqrt(2.0 * f1 * b / (k * abs(slope[0]))) / 3)
            else:
                moment = k * b ** 2 / 12 * abs(slope[0])
            assert abs(run["tilting_moment_sun_planet_Nm"][0]) == pytest.approx(moment, rel=1e-6)
        assert np.sign(out["tilting_moment_sun_planet_Nm"][0]) == np.sign(lead["tilting_moment_sun_planet_Nm"][0])
        assert abs(out["tilting_moment_sun_planet_Nm"][0]) > 1e-3 * k * b ** 2 / 12 * abs(slope[0])   # not nil
    x = b * np.abs(slope) * (k / b) / (f_mesh / b)
    assert np.max(x) > 2.0   # the partial-contact branch too (the first tilt stays in full contact)


# -- 4. the frame: fixed in the housing, turning in the carrier frame ---------------------------------------

def _held_sun_doc(gx, gy):
    """The sun's bore tilted by (gx, gy), its stations stiff in tilting (2e6 N m/rad each, against the
    meshes' k b^2 / 12 = 1.7e4): the sun sits close to its bore's tilt, the rest as the defaults."""
    d = three_d_doc(sun={"bore_tilt_x_urad": 1e6 * gx, "bore_tilt_y_urad": 1e6 * gy, "tilting_stiffness_Nm_per_rad": 2e6})
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    return d


def _crossings(t, x):
    """Times where x changes sign (linear between samples)."""
    s = np.signbit(x)
    i = np.nonzero(s[1:] != s[:-1])[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


def test_bore_tilt_turns_at_minus_the_carrier_speed_in_the_kernel_frame():
    """Ring held, carrier turning (one revolution and a tenth): the sun's bore tilt gamma is fixed in
    the housing, so the sun's tilt in the kernel's carrier frame is R(-phi_c) gamma, turning at
    -Omega_c: its theta_1 crosses zero twice per carrier revolution, and turned back into housing
    axes the tilt stands still along gamma (a rotor held tilted in the housing does not precess),
    a little below gamma (the meshes' tilting springs hold it back: 1.5 k_t against the station
    springs, at most 0.6 %).  Planet k's sun mesh sees the face slope w_k . R(-phi_c) gamma: its
    tilting moment swings once per carrier revolution, planet k's as planet 1's at phi_c + psi_k
    (the sense of the turn), and K_Hbeta - 1 follows |slope| (twice per revolution)."""
    gx, gy = 150e-6, -60e-6
    sim = Simulator(load_gearset(_held_sun_doc(gx, gy)),
                    SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True), record_every=4)
    gs = sim.gearset
    w_c = sim.model.kinematics()[0][0]                       # rad/s, the carrier's
    sim.run(1.1 * 2 * math.pi / abs(w_c))
    rows = sim.rows()
    t, phi = rows[:, 0], rows[:, 1 + 2]
    assert abs(phi[-1] - phi[0]) > 2 * math.pi                   # a whole revolution
    c = sim.three_d_columns
    th = rows[:, c["q"] + 3 * 2 + 1:c["q"] + 3 * 2 + 3]
    hx, hy = _to_carrier(th[:, 0], th[:, 1], -phi)               # back to housing axes
    gamma = math.hypot(gx, gy)
    scale = np.hypot(hx, hy) / gamma
    assert 0.99 < scale.min() and scale.max() <= 1.0
    assert np.ptp(scale) < 2e-3                                  # standing still in the housing ...
    np.testing.assert_allclose(np.arctan2(hy, hx), math.atan2(gy, gx), atol=2e-3)   # ... along gamma
    # theta_1 = (gx cos(phi) + gy sin(phi)) * scale: zero twice per revolution of the carrier
    tc = _crossings(t, th[:, 0])
    assert len(tc) >= 2
    assert (len(tc) - 1) / (2 * (tc[-1] - tc[0])) == pytest.approx(abs(w_c) / (2 * math.pi), rel=2e-3)
    out, n = c["outputs"], 3
    moment = rows[:, out + 2 * n:out + 3 * n]
    khb = rows[:, out + 4 * n:out + 5 * n]
    psi = np.radians([0.0, 120.0, 240.0])
    t1, t2 = _to_carrier(gx, gy, phi[:, None])
    slope = -t1 * np.cos(psi - gs.alpha_s_rad) - t2 * np.sin(psi - gs.alpha_s_rad)
    settled = t > 0.1 * t[-1]                                    # past the start's ringing
    for k in range(n):
        tk = _crossings(t, moment[:, k])
        assert (len(tk) - 1) / (2 * (tk[-1] - tk[0])) == pytest.approx(abs(w_c) / (2 * math.pi), rel=2e-2)
        # planet k's moment is planet 1's a planet angle further on (unwrapped phi increases with t)
        later = np.interp(phi[settled] + psi[k], phi, moment[:, 0])
        inside = phi[settled] + psi[k] < phi[-1]
        np.testing.assert_allclose(moment[settled, k][inside], later[inside], rtol=0,
                                   atol=0.02 * np.max(np.abs(moment[:, 0])))
        assert np.corrcoef(khb[settled, k] - 1.0, np.abs(slope[settled, k]))[0, 1] > 0.99
    assert np.max(khb) - 1.0 > 0.02                              # a real modulation


def test_a_held_carrier_keeps_the_bore_offset_still_in_the_kernel_frame():
    """Carrier held (a star stage, the sun spinning at 1000 rpm): the kernel's frame is the
    housing's (the carrier at its elastic wind-up angle), so the sun's misaligned bore is a constant
    offset there: the sun's tilt stays R(-phi_c) gamma (times the meshes' 0.6 % at most) for the
    whole run."""
    gx, gy = 150e-6, -60e-6
    d = _held_sun_doc(gx, gy)
    d["gearset"]["fixed_member"] = "carrier"
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0,
                                                       fixed_member="carrier", three_d=True), record_every=4)
    sim.run(40 * sim.mesh_period_s)
    rows = sim.rows()
    c = sim.three_d_columns
    phi = rows[:, 1 + 2]
    assert np.ptp(phi) < 1e-6 * np.max(np.abs(phi))             # held: its wind-up angle only
    th = rows[:, c["q"] + 3 * 2 + 1:c["q"] + 3 * 2 + 3]
    t1, t2 = _to_carrier(gx, gy, phi[0])
    ratio = th / np.array([t1, t2])
    assert 0.99 < ratio.min() and ratio.max() <= 1.0
    assert np.ptp(th[:, 0]) < 1e-6 * gx and np.ptp(th[:, 1]) < 1e-6 * gx


# -- 5. the linearisation: no change ----------------------------------------------------------------

def test_a_misalignment_changes_no_natural_frequency():
    """A misalignment is a shift of the supports' zero, not of their stiffness: the modal model
    (linear, error-free) does not read it, and the time-domain model's linearisation about its
    start has the same highest natural frequency (the step bound) with and without it."""
    tilt = {"bore_tilt_x_urad": 500.0, "bore_offset_y_um": 20.0}
    plain, tilted = three_d_doc(helix_deg=15.0), three_d_doc(helix_deg=15.0, sun=tilt, ring=tilt, carrier=tilt)
    f0 = [m.frequency_hz for m in modes3d(build_model3d(load_gearset(plain)), 0.0)]
    f1 = [m.frequency_hz for m in modes3d(build_model3d(load_gearset(tilted)), 0.0)]
    assert f0 == f1
    opts = SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True)
    s0, s1 = Simulator(load_gearset(plain), opts), Simulator(load_gearset(tilted), opts)
    assert s1.max_step_s == pytest.approx(s0.max_step_s, rel=1e-9)
    assert not np.allclose(s1.get_state(), s0.get_state())       # while the start does move


# -- bad input ------------------------------------------------------------------------------------------

def test_bad_bore_data_is_refused_naming_the_key():
    for table, key, value, what in (("sun", "bore_tilt_x_urad", float("nan"), "finite"),
                                    ("ring", "bore_tilt_y_urad", 2e5, "<= 100000"),
                                    ("carrier", "bore_offset_x_um", float("inf"), "finite"),
                                    ("sun", "bore_offset_y_um", -6000.0, ">= -5000"),
                                    ("planet", "bore_tilt_x_urad", 10.0, "unknown key")):
        with pytest.raises(ParameterError, match=rf"\[three_d.{table}\] {key}.*{what}"):
            load_gearset(three_d_doc(**{table: {key: value}}))
    d = three_d_doc(carrier={"bore_tilt_y_urad": 10.0})
    d["carrier"]["bearing_to"] = "ring"
    with pytest.raises(ParameterError, match=r"\[three_d.carrier\] bore_tilt_x_urad.*bearing_to = 'ring'"):
        Simulator(load_gearset(d), SimulationOptions(three_d=True))


# -- energy -----------------------------------------------------------------------------------------------

def _energy_closure(bore: dict, speed_rpm=0.05, max_omega_h=0.25, duration_s=0.01):
    """(closure of power in = dissipation + dE/dt over the run, dissipated work, change of the stored
    energy) [J] of a loaded helical stage started displaced out of the plane (as
    test_dynamics3d_nonlinear's balance: constant mesh stiffness, no flank opens)."""
    bore = dict(bore, bearing_a_mm=-15.0, bearing_a_share=0.6)   # unequal stations: the remainder's coupling
    d = three_d_doc(helix_deg=15.0, sun=bore, ring=bore, carrier=bore)
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=speed_rpm, output_torque_Nm=1000.0, three_d=True,
                                                       integrator="rk4", max_omega_h=max_omega_h))
    o = sim._offsets["scalars"]
    state = sim.get_state()
    nq = sim.model.n_q
    state[1 + nq // 2:1 + nq] += np.random.default_rng(5).normal(size=nq // 2) * np.tile([1e-6, 3e-5, 3e-5], nq // 6)
    sim.set_state(state)
    sim.run(duration_s, chunk_s=0.001)
    rows = sim.rows()
    t = rows[:, 0]
    ke, pe, p_ext, p_diss = rows[:, o + 3], rows[:, o + 4], rows[:, o + 5], rows[:, o + 6]
    energy = ke + pe
    w_ext = np.concatenate([[0.0], np.cumsum(0.5 * (p_ext[1:] + p_ext[:-1]) * np.diff(t))])
    w_diss = np.concatenate([[0.0], np.cumsum(0.5 * (p_diss[1:] + p_diss[:-1]) * np.diff(t))])
    return energy - energy[0] - (w_ext - w_diss), w_diss[-1], abs(energy[-1] - energy[0])


def test_energy_balance_with_misaligned_bores():
    """All three bores tilted and offset: the supports' energy 0.5 (q - q0) . K (q - q0) is a
    potential while q0 stands still in the kernel frame (the record keeps -q . K q0 of the
    remainder's, the planar bearing its (q - q0) part).  The carrier turns at 0.05 rpm here, so the
    offset's turn adds below 1e-8 J in 10 ms (against 1e-3 J dissipated).  The balance closes as
    without misalignment (whose closure, 3.2e-5 of the dissipated work, is the integration's; 8e-4
    while the record left out the rotor equations' circulatory work), and the bores change the
    closure by less than 1e-4 of the dissipated work (3e-6 measured) -- a missing or misplaced
    energy term would change it by the supports' K q0 . dq, some 1e-4 J."""
    bore = {"bore_tilt_x_urad": 80.0, "bore_tilt_y_urad": -50.0, "bore_offset_x_um": 3.0, "bore_offset_y_um": -2.0}
    plain, w_diss, stored = _energy_closure({})
    tilted, w_diss_t, _ = _energy_closure(bore)
    assert w_diss > 1e-4 and stored > 10 * np.max(np.abs(plain))   # a real test: energy moves and is worked off
    assert np.max(np.abs(tilted)) < 2e-4 * w_diss_t                # 3.2e-5 measured
    assert np.max(np.abs(tilted - plain)) < 1e-4 * w_diss


def test_energy_balance_with_misaligned_bores_on_a_turning_carrier():
    """As above with the carrier turning at 72 rad/s (sun 3000 rpm) and the bores misaligned ten
    times as much: in the kernel frame each support's zero turns at -Omega_c and does work on its
    member, and the supports' in-plane loads a moment Omega_c (q x f) on the frame, both counted in
    the record's external power (docs "Energy").  The closure falls as h^2 with and without the
    bores (1.3e-5, 3.2e-6, 8.0e-7 J at omega h = 0.25, 0.125, 0.0625 against 1.1e-3 J dissipated),
    and so does their difference, the bores' own share (9.3e-9, 2.3e-9, 5.8e-10 J; without these
    terms 1.06e-4 J at every step, 9 % of the dissipated work; with the zero's work but not the
    frame's moment 5e-6 J): nothing independent of the step is left out."""
    bore = {"bore_tilt_x_urad": 800.0, "bore_tilt_y_urad": -500.0, "bore_offset_x_um": 30.0, "bore_offset_y_um": -20.0}
    closures = {}
    for h in (0.25, 0.125):
        plain, w_diss, _ = _energy_closure({}, 3000.0, h, 0.005)
        tilted, w_diss_t, stored = _energy_closure(bore, 3000.0, h, 0.005)
        closures[h] = np.max(np.abs(tilted)), np.max(np.abs(tilted - plain))
    assert w_diss_t > 1e-4 and stored > 10 * closures[0.25][0]   # a real test: energy moves and is worked off
    assert closures[0.25][0] < 2e-2 * w_diss_t                    # the integration's, at 3000 rpm
    assert closures[0.25][0] / closures[0.125][0] > 3.5           # h^2
    assert closures[0.25][1] / closures[0.125][1] > 3.5           # the bores' share too: h^2
    assert closures[0.125][1] < 1e-5 * w_diss_t
