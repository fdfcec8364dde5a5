"""Seats of six directions (x, y, θ, z, tilt_x, tilt_y) under the 3-D model (docs/housing.md
"Seats of six directions") against independent truths.

Truths: the two-mass axial system in closed form (a spur sun on its axial bearing on a seat mass on
a spring: nothing else moves the sun's z); rigid-body kinematics (the whole stage and all its seats
moved by one rigid motion stretch no spring, so the coupled stiffness times it is zero: this holds
the signs of the seat's tilt at the stations, tilt x z_s); the rigid-housing 3-D model as the limit
of a stiff housing, the difference falling like 1/stiffness; a (k, 3) file and its (k, 6) form with
-1 in the last columns give the same matrices bit for bit; clear refusals naming the array.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics import model3d as m3
from fmu_gearbox.physics.housing3d import build_housing_model3d, housing_modes3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.superelement import (SuperElement, build_housing_model, housing_report,
                                              load_superelement, save_superelement)

from .dynamics_helpers import balance_residual_J, housing_disturbed_run
from .gearsets import doc


def _frequencies_hz(M, K):
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


def _offset_doc():
    """The test stage with its mass centres off the mesh mid-plane and unequal station shares, so
    that every term of the seat's rigid motion (tilt x station, tilt x mass centre) is nonzero."""
    d = doc(3)
    d["three_d"] = {"sun": {"centre_of_mass_mm": 7.0}, "ring": {"centre_of_mass_mm": -4.0},
                    "carrier": {"centre_of_mass_mm": 12.0}}
    return d


# -- 1. the two-mass axial system ------------------------------------------------------------------------

def test_a_spur_sun_on_an_axial_seat_is_the_two_mass_system():
    """Spur: the sun's z meets only its axial bearing k_a, now on a seat of mass m_h on a spring k_h.
    The two frequencies are the roots of m_s m_h w^4 - (k_a (m_s + m_h) + k_h m_s) w^2 + k_a k_h = 0,
    and the sun's rigid-seat axial frequency sqrt(k_a / m_s) leaves the spectrum.  Tolerance: the
    eigen-solution of a ~100-coordinate model relative to its largest frequency (~1e-13); 1e-9."""
    gs = load_gearset(doc(3))
    k_a = m3.stage3d(gs).bodies["sun"].axial_stiffness_N_per_m
    m_s = doc(3)["sun"]["mass_kg"]
    m_h, k_h = 1.7, 3.0e8
    housing = SuperElement(np.array([[m_h]]), np.array([[k_h]]), {"sun": (-1, -1, -1)}, "axial-seat",
                           seats_out_of_plane={"sun": (0, -1, -1)})
    model = build_housing_model3d(gs, housing)
    f = _frequencies_hz(model.mass, model.stiffness)
    a, b, c = m_s * m_h, -(k_a * (m_s + m_h) + k_h * m_s), k_a * k_h
    roots = np.sqrt(np.array([(-b - s * np.sqrt(b * b - 4 * a * c)) / (2 * a) for s in (1, -1)])) / (2 * np.pi)
    for want in roots:
        assert np.min(np.abs(f - want)) < 1e-9 * want, (want, f)
    rigid = np.sqrt(k_a / m_s) / (2 * np.pi)
    assert np.min(np.abs(f - rigid)) > 1e-3 * rigid
    # the seat's z coordinate holds the housing's share of one of the two modes
    shares = [m.housing_share for m in housing_modes3d(model)]
    assert max(shares) > 0.1


# -- 2. rigid-body kinematics ----------------------------------------------------------------------------

def _rigid_motion(lm, kin, t, phi):
    """The 3-D model's coordinates of every body moved by translation t and small rotation phi
    about the origin (mesh mid-plane on the axis): a point P moves by t + phi x P."""
    q = np.zeros(lm.n_dof)
    for b in range(lm.n_dof // m3.DOF_PER_BODY):
        e1, e2 = kin.axes[b]
        disp = t + np.cross(phi, kin.centre[b])
        q[m3.index3d(b, 0)], q[m3.index3d(b, 1)], q[m3.index3d(b, 3)] = e1 @ disp, e2 @ disp, disp[2]
        q[m3.index3d(b, 2)] = kin.radius[b] * phi[2]
        q[m3.index3d(b, 4)], q[m3.index3d(b, 5)] = e1 @ phi, e2 @ phi
    return q


@pytest.mark.parametrize("motion", ["axial", "tilt_x", "tilt_y", "all"])
def test_the_stage_and_its_seats_moved_rigidly_stretch_no_spring(motion):
    """The whole stage and its three seats (six directions each, on a housing of no stiffness) moved
    by one rigid motion: every mesh, pin and bearing spring keeps its length, so K q = 0.  A wrong
    sign or arm of the seat's tilt at a station (x + tilt_y z_s, y - tilt_x z_s) or a spring left on
    ground leaves a force ~ k |q|; the same motion with (k, 3) seats does (the axial and tilting
    springs then stretch against ground).  Tolerance: round-off of K q, ~1e-16 of max|K| |q| per
    term over ~100 terms; 1e-12."""
    gs = load_gearset(_offset_doc())
    lm = m3.build_model3d(gs)
    kin = m3.kinematics3d(gs, lm)
    t, phi = {"axial": ((0, 0, 1e-5), (0, 0, 0)), "tilt_x": ((0, 0, 0), (2e-4, 0, 0)),
              "tilt_y": ((0, 0, 0), (0, -3e-4, 0)), "all": ((3e-6, -2e-6, 1e-5), (2e-4, -3e-4, 1e-4))}[motion]
    t, phi = np.array(t, float), np.array(phi, float)
    members = ("carrier", "ring", "sun")
    seats = {m: (6 * i, 6 * i + 1, 6 * i + 2) for i, m in enumerate(members)}
    oop = {m: (6 * i + 3, 6 * i + 4, 6 * i + 5) for i, m in enumerate(members)}
    seat_motion = np.concatenate([[t[0], t[1], phi[2], t[2], phi[0], phi[1]] for _ in members])
    q = np.concatenate([_rigid_motion(lm, kin, t, phi), seat_motion])
    six = SuperElement(np.eye(18), np.zeros((18, 18)), seats, "free", seats_out_of_plane=oop)
    K = build_housing_model3d(gs, six).stiffness
    scale = np.abs(K).max() * np.abs(q).max()
    assert np.abs(K @ q).max() < 1e-12 * scale
    three = SuperElement(np.eye(18), np.zeros((18, 18)), seats, "free3")
    assert np.abs(build_housing_model3d(gs, three).stiffness @ q).max() > 1e-6 * scale


# -- 3. the rigid limit ----------------------------------------------------------------------------------

def test_a_stiff_six_direction_housing_tends_to_the_rigid_housing_like_one_over_stiffness():
    """Seats of six directions for the ring and the sun on a diagonal housing 1e6 and 1e7 times the
    bearings' stiffness: the gear set's frequencies tend to the rigid-housing 3-D model's, the
    difference falling ~10x per decade (a compliance in series: first order in 1/k_h; measured 1.3e-4
    and 1.3e-5)."""
    gs = load_gearset(_offset_doc())
    lm = m3.build_model3d(gs)
    rigid = _frequencies_hz(lm.mass, lm.stiffness)
    seats = {"ring": (0, 1, 2), "sun": (6, 7, 8)}
    oop = {"ring": (3, 4, 5), "sun": (9, 10, 11)}
    mass = np.diag([8.0, 8.0, 0.05, 8.0, 0.05, 0.05] * 2)
    errors = []
    for factor in (1e6, 1e7):
        k = factor * 1e8
        stiffness = np.diag([k, k, k * 1e-4, k, k * 1e-4, k * 1e-4] * 2)   # N/m, N m/rad
        model = build_housing_model3d(gs, SuperElement(mass, stiffness, seats, "stiff", seats_out_of_plane=oop))
        f = _frequencies_hz(model.mass, model.stiffness)[:lm.n_dof]
        elastic = rigid > 1.0           # the stage's free rotation (no torsional support on sun and carrier)
        # (its zero as round-off of the stiff housing's eigenvalues: sqrt(eps) of the largest)
        assert np.all(f[~elastic] < 1e-3 * rigid[elastic].min())
        errors.append(np.max(np.abs(f - rigid)[elastic] / rigid[elastic]))
    assert errors[0] < 1e-3
    assert 5.0 < errors[0] / errors[1] < 20.0, errors


# -- 4. the (k, 3) file as today -------------------------------------------------------------------------

def test_k3_and_its_k6_form_with_rigid_out_of_plane_columns_are_the_same_model(tmp_path):
    """A (k, 3) file reads as before (no out-of-plane seats); its (k, 6) form with -1 in z, tilt_x,
    tilt_y gives bit for bit the same 3-D and planar matrices; save/load keeps each form."""
    rng = np.random.default_rng(4)
    B = rng.normal(size=(6, 6))
    K = (B @ B.T + 6 * np.eye(6)) * 1e8
    M = np.diag([8.0, 8.0, 0.05, 3.0, 3.0, 1.0])
    three = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (3, 4, -1)}, "three")
    six = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (3, 4, -1)}, "six",
                       seats_out_of_plane={"ring": (-1, -1, -1), "sun": (-1, -1, -1)})
    gs = load_gearset(_offset_doc())
    np.testing.assert_array_equal(build_housing_model3d(gs, three).stiffness, build_housing_model3d(gs, six).stiffness)
    save_superelement(tmp_path / "three.npz", three)
    assert np.load(tmp_path / "three.npz")["seat_dofs"].shape == (2, 3)
    back = load_superelement(tmp_path / "three.npz")
    assert back.seats == three.seats and back.seats_out_of_plane == {} and not back.six_directions
    real = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (-1, -1, -1)}, "real",
                        seats_out_of_plane={"sun": (3, 4, 5)})
    save_superelement(tmp_path / "six.npz", real)
    assert np.load(tmp_path / "six.npz")["seat_dofs"].tolist() == [[0, 1, 2, -1, -1, -1], [-1, -1, -1, 3, 4, 5]]
    back = load_superelement(tmp_path / "six.npz")
    assert back.seat6("sun") == (-1, -1, -1, 3, 4, 5) and back.seat6("ring") == (0, 1, 2, -1, -1, -1)


def test_the_planar_model_ignores_the_out_of_plane_columns_and_says_so():
    """Under the planar model a (k, 6) file's z and tilts carry no bearing: the model is the (k, 3)
    one's bit for bit (those housing coordinates free) and the report carries a note."""
    M, K = np.diag([8.0, 8.0, 0.05, 3.0]), np.diag([4e8, 5e8, 3e7, 2e8])
    three = SuperElement(M, K, {"ring": (0, 1, 2)}, "three")
    six = SuperElement(M, K, {"ring": (0, 1, 2)}, "six", seats_out_of_plane={"ring": (3, -1, -1)})
    gs = load_gearset(doc(3))
    np.testing.assert_array_equal(build_housing_model(gs, three).stiffness, build_housing_model(gs, six).stiffness)
    assert "note" not in housing_report(gs, three)
    assert "z, tilt_x, tilt_y" in housing_report(gs, six)["note"]
    # ... while the 3-D model couples the ring's z to coordinate 3
    K3, K6 = build_housing_model3d(gs, three).stiffness, build_housing_model3d(gs, six).stiffness
    n3 = m3.build_model3d(gs).n_dof
    assert K3[m3.index3d(m3.body_of("ring"), 3), n3 + 3] == 0.0
    assert K6[m3.index3d(m3.body_of("ring"), 3), n3 + 3] < 0.0


# -- 5. refusals -----------------------------------------------------------------------------------------

def test_bad_six_direction_files_are_refused_naming_the_array(tmp_path):
    M, K = np.eye(4), np.eye(4) * 1e8
    path = tmp_path / "bad.npz"
    np.savez(path, mass=M, stiffness=K, seat_names=np.array(["ring"]), seat_dofs=np.array([[0, 1, 2, 3]]))
    with pytest.raises(ParameterError, match=r"bad.npz: seat_dofs: shape must be \(1, 3\).*or \(1, 6\)"):
        load_superelement(path)
    np.savez(path, mass=M, stiffness=K, seat_names=np.array(["ring"]), seat_dofs=np.array([[0, 1, 2, 3, 2, -1]]))
    with pytest.raises(ParameterError, match=r"coordinate 2 is both ring θ and ring tilt_x"):
        load_superelement(path)
    np.savez(path, mass=M, stiffness=K, seat_names=np.array(["ring"]), seat_dofs=np.array([[0, 1, 2, 3, 9, -1]]))
    with pytest.raises(ParameterError, match=r"seat_dofs of ring \(tilt_x\): index 9 outside 0 .. 3"):
        load_superelement(path)
    np.savez(path, mass=M, stiffness=K, seat_names=np.array(["ring"]), seat_dofs=np.array([[-1] * 6]))
    with pytest.raises(ParameterError, match=r"all -1"):
        load_superelement(path)
    with pytest.raises(ParameterError, match=r"seats_out_of_plane: 'sun' has no seat in seats"):
        SuperElement(M, K, {"ring": (0, 1, 2)}, "x", seats_out_of_plane={"sun": (3, -1, -1)})


def test_what_the_time_domain_does_not_take_is_refused_naming_the_key():
    """A tilting seat under a bearing at its stations (the stations would move by tilt x z_s, which
    the kernel's station bearing does not take) and an axial seat under an axial bearing with play:
    ParameterError naming seat_dofs and the key; the planar run takes the file, its z free (a mode
    that moves only the z is kept, uncoupled there)."""
    from fmu_gearbox.physics.dynamics import housing_data as hd
    six = SuperElement(np.eye(4), np.eye(4) * 1e8, {"ring": (0, 1, 2)}, "six.npz",
                       seats_out_of_plane={"ring": (-1, 3, -1)})
    d = doc(3)
    d["three_d"] = {"ring": {"station_clearance_um": 0.0}}
    with pytest.raises(ParameterError, match=r"six.npz: seat_dofs of ring: a tilting seat.*station_clearance_um"):
        hd.refuse(load_gearset(d), six, three_d=True)
    axial = SuperElement(np.eye(4), np.eye(4) * 1e8, {"ring": (0, 1, 2)}, "ax.npz",
                         seats_out_of_plane={"ring": (3, -1, -1)})
    d = doc(3)
    d["three_d"] = {"ring": {"axial_clearance_um": 5.0}}
    with pytest.raises(ParameterError, match=r"ax.npz: seat_dofs of ring: an axial seat.*play"):
        hd.refuse(load_gearset(d), axial, three_d=True)
    gs = load_gearset(doc(3))
    hd.refuse(gs, axial, three_d=True)
    hd.refuse(gs, axial, three_d=False)
    modes = hd.time_modes(axial)
    assert modes.n_modes == 4 and modes.uncoupled == 0
    assert modes.seat_rows_out_of_plane.shape == (4, 9)


# -- 6. the time domain (gm_kernel.c evaluate_3d_housing, gm_housing.h gmh_support_at_seat) -----------------

def _six_housing(seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Twelve coordinates, fully coupled (random SPD stiffness: held to its frame): the ring's and
    the sun's x, y, θ, z, tilt_x, tilt_y, the rotations lighter and softer."""
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(12, 12))
    K = (B @ B.T + 12 * np.eye(12)) * 1e8
    rot = [2, 4, 5, 8, 10, 11]
    K[rot, :] *= 0.1
    K[:, rot] *= 0.1
    M = np.diag([8.0, 8.0, 0.05, 8.0, 0.05, 0.05, 3.0, 3.0, 0.02, 3.0, 0.02, 0.02])
    return M, K


# The linear modal model (physics/housing3d.py) linearises the full-contact mesh law; at 15 deg the helix's
# moments lift part of the face at rest (the line spring's partial face contact, docs/three-d-dynamics.md),
# at 3 deg the stage is in full face contact, where the free vibration is the modal model's.
HELIX_FULL_DEG = 3.0


def _helical_doc(helix_deg=15.0):
    from .test_housing_dynamics import undamped
    d = undamped(doc(3, helix_angle_deg=helix_deg))   # a helix: the plane couples to the axial and tilting motion
    d["sun"]["torsional_stiffness_N_per_m"] = 2e9
    # mass centres off the mesh mid-plane (a seat's tilt moves the bearing's zero there by tilt x z_G),
    # the stations centred on them (a lumped bearing off its stiffness centre is refused)
    d["three_d"] = {"planet": {"tilting_stiffness_Nm_per_rad": 2e5},
                    "ring": {"centre_of_mass_mm": 6.0, "bearing_a_mm": -14.0, "bearing_b_mm": 26.0},
                    "sun": {"centre_of_mass_mm": -5.0, "bearing_a_mm": -25.0, "bearing_b_mm": 15.0}}
    return d


def _spectrum(sim, duration, columns):
    sim.run(duration, chunk_s=duration / 50)
    rows = sim.rows()
    t = rows[:, 0]
    x = rows[:, columns]
    x = (x - x.mean(axis=0)) / np.maximum(x.std(axis=0), 1e-30)
    power = (np.abs(np.fft.rfft(x * np.hanning(len(t))[:, None], axis=0)) ** 2).sum(axis=1)
    return power, 1.0 / ((t[-1] - t[0]) / (len(t) - 1)) / len(t)


def _free_run(gs, housing, seed=5):
    from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.01, output_torque_Nm=100.0, integrator="rk4", three_d=True,
                                          max_omega_h=0.5, housing=housing, housing_damping_ratio=0.0))
    nq, ne = sim.n_q, sim.housing_modes.n_modes
    rng = np.random.default_rng(seed)
    state = sim.get_state()
    state[1 + nq - ne:1 + nq] += rng.normal(size=ne) * 1e-6
    state[1:1 + nq - ne] += rng.normal(size=nq - ne) * 1e-8
    sim.set_state(state)
    return sim


def test_the_two_mass_axial_system_in_the_time_domain():
    """Spur, undamped, a one-coordinate housing under the sun's axial bearing: the sun's z and the
    housing's modal coordinate ring at the two-mass system's frequencies (closed form, as in the
    modal test above).  A 0.2 s record resolves 5 Hz; tolerance 2e-4 and a tenth of a bin, as the
    other free-vibration tests (measured ~1e-4)."""
    from .peaks import peak_frequencies
    from .test_housing_dynamics import undamped
    d = undamped(doc(3))
    d["sun"]["torsional_stiffness_N_per_m"] = 2e9
    gs = load_gearset(d)
    k_a = m3.stage3d(gs).bodies["sun"].axial_stiffness_N_per_m
    m_s, m_h, k_h = d["sun"]["mass_kg"], 1.7, 3.0e8
    housing = SuperElement(np.array([[m_h]]), np.array([[k_h]]), {"sun": (-1, -1, -1)}, "axial-seat",
                           seats_out_of_plane={"sun": (0, -1, -1)})
    a, b, c = m_s * m_h, -(k_a * (m_s + m_h) + k_h * m_s), k_a * k_h
    want = np.sort(np.sqrt([(-b - s * np.sqrt(b * b - 4 * a * c)) / (2 * a) for s in (1, -1)]) / (2 * np.pi))
    sim = _free_run(gs, housing)
    c3, ch = sim.three_d_columns, sim.housing_columns
    power, df = _spectrum(sim, 0.2, [c3["q"] + 3 * 2, ch["q"]])     # the sun's z (body 2), the housing's mode
    found = peak_frequencies(power, df, want)
    np.testing.assert_allclose(found, want, rtol=2e-4, atol=0.1 * df)
    # control: on the rigid seat the sun's axial line is sqrt(k_a / m_s), outside both bands
    rigid = np.sqrt(k_a / m_s) / (2 * np.pi)
    assert np.min(np.abs(want - rigid)) > 0.05 * rigid


def test_free_vibration_spectrum_peaks_at_the_six_direction_modal_model():
    """A 3 deg helical stage (the plane coupled to the axial and tilting motion), mass centres off
    the mesh mid-plane, constant mesh stiffness, undamped, the sun at a crawl, on a housing carrying
    the ring's seat in all six directions and the sun's x, y, θ, z, started displaced: the spectrum
    of the housing's, in-plane and central out-of-plane coordinates peaks at physics/housing3d.py's
    modes 3 % clear of every other below 12 kHz to 2e-4 and a tenth of a 2.5 Hz bin (a 0.4 s record;
    measured within 2.7e-4 of 864 Hz, 0.23 Hz).  Control: with the same seats in three directions at
    least two of these lines move by more than twice the tolerance, so the kernel followed the z and
    tilt coupling.  Changed with the line spring's partial face contact: 15 deg before, where the stage
    is in partial face contact at rest (HELIX_FULL_DEG); the measured figures are the 15 deg run's."""
    from .peaks import peak_frequencies
    from .test_housing_dynamics3d import _separated, coupled_frequencies_hz
    gs = load_gearset(_helical_doc(HELIX_FULL_DEG))
    M, K = _six_housing()
    six = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (6, 7, 8)}, "six",
                       seats_out_of_plane={"ring": (3, 4, 5), "sun": (9, -1, -1)})
    three = SuperElement(M, K, six.seats, "three")
    keep = _separated(coupled_frequencies_hz(gs, six))
    assert len(keep) >= 8
    other = coupled_frequencies_hz(gs, three)
    assert sum(min(abs(f - g) for g in other) > 2 * (2e-4 * f + 0.25) for f in keep) >= 2
    sim = _free_run(gs, six)
    c3, ch = sim.three_d_columns, sim.housing_columns
    columns = list(range(ch["q"], ch["v"])) + list(range(1, 10)) + list(range(c3["q"], c3["q"] + 9))
    power, df = _spectrum(sim, 0.4, columns)
    found = peak_frequencies(power, df, keep)
    np.testing.assert_allclose(found, keep, rtol=2e-4, atol=0.1 * df)


@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_energy_balance_with_six_direction_seats(damping):
    """Both seats in all six directions on the helical stage, RK4, the housing's modes started
    displaced: shaft work + parametric work = dissipation + change of stored energy.  The residual
    is the run summary's trapezoidal quadrature, falling like h^2 (measured 6.9e-4 -> 1.8e-4 of the
    disturbance's energy undamped, 4.0e-4 -> 1.2e-4 damped: 3.9x, 3.5x per halving); a
    non-conservative seat coupling (a reaction missing or its rows wrong) leaves a residual that
    does not fall.  With damping the supports' dampers act on the rates relative to the seats
    (their power (v - q_s')C(v - q_s'))."""
    from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
    d = _helical_doc()
    if damping:
        for m in ("sun", "ring", "carrier", "planet"):
            d[m]["bearing_damping_ratio"] = damping
    gs = load_gearset(d)
    M, K = _six_housing()
    housing = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (6, 7, 8)}, "six",
                           seats_out_of_plane={"ring": (3, 4, 5), "sun": (9, 10, 11)})
    residuals = []
    for moh in (0.25, 0.125):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, max_omega_h=moh, housing=housing,
                                              housing_damping_ratio=damping), record=False)
        p, disturbance = housing_disturbed_run(sim)
        residual = balance_residual_J(p)
        residuals.append(abs(residual) / disturbance)
        assert abs(p["stored_energy_change_J"]) > 0.3 * disturbance
        if damping:
            assert p["dissipated_J"] > 0.3 * disturbance
    assert residuals[1] < 5e-4 and 3.0 < residuals[0] / residuals[1] < 5.0, residuals


def test_k3_seats_write_the_text_and_run_they_did():
    """A (k, 3) housing and its (k, 6) form with -1 in the last columns: the same gear-set text (no
    housing.modes_3d line: the kernel's six-direction terms are off) and the same rows bit for bit."""
    from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
    from fmu_gearbox.physics.dynamics.cdata import gearset_text
    gs = load_gearset(_helical_doc())
    M, K = _six_housing()
    three = SuperElement(M, K, {"ring": (0, 1, 2), "sun": (6, 7, 8)}, "h")
    six = SuperElement(M, K, three.seats, "h", seats_out_of_plane={"ring": (-1, -1, -1), "sun": (-1, -1, -1)})
    texts = [gearset_text(gs, three_d=True, housing=h) for h in (three, six)]
    assert texts[0] == texts[1] and "housing.modes_3d" not in texts[0] and "housing.modes " in texts[0]
    real = SuperElement(M, K, three.seats, "h", seats_out_of_plane={"ring": (3, 4, 5)})
    assert "housing.modes_3d" in gearset_text(gs, three_d=True, housing=real)
    assert "housing.modes_3d" not in gearset_text(gs, three_d=False, housing=real)
    rows = []
    for h in (three, six):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True, housing=h))
        sim.run(sim.mesh_period_s)
        rows.append(sim.rows())
    np.testing.assert_array_equal(rows[0], rows[1])
