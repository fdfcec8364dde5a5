"""The elastic ring's seat in z and tilts on a flexible housing under the 3-D model (issue 25;
docs/elastic-ring.md "The ring's seat in z and tilts") against independent truths.

Truths: a two-mass, two-spring closed form (the ring on its axial spring to a seat of one housing
mass on its own spring; the tilting pair with the ring's diametral inertia), both in the modal model
at rest and as the exact free vibration of the time domain; the 3-D elastic ring on rigid ground as
the limit of a stiff housing (modal frequencies; the run's state to first order in the compliance);
the energy balance with the seat moving (its residual falling like h^2); and refusals naming the file.
"""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics.three_d import rec3_labels
from fmu_gearbox.physics.model3d import index3d, stage3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.superelement import SuperElement

from .dynamics_helpers import disturbance_residual, housing_disturbed_run
from .test_elastic_ring_3d_bolts import K_AX, bolted_doc
from .test_elastic_ring_bolt_seats import flange_housing
from .test_elastic_ring_housing import smooth_waves
from .test_elastic_ring_housing3d import ring3d_doc
from .test_housing_dynamics import coupled_housing, undamped


def housing9(seed: int = 2, factor: float = 1.0) -> SuperElement:
    """test_housing_dynamics' six-coordinate housing (the ring's seat x, y, θ, the sun's x, y) with three
    coordinates more, the ring seat's z, tilt_x, tilt_y, coupled to its x by a spring (so the seat's z
    moves with the in-plane load too); ``factor`` scales the whole stiffness."""
    se = coupled_housing(seed)
    n = se.mass.shape[0]
    M, K = np.zeros((n + 3, n + 3)), np.zeros((n + 3, n + 3))
    M[:n, :n], K[:n, :n] = se.mass, se.stiffness
    M[n:, n:] = np.diag([6.0, 0.2, 0.2])
    K[n:, n:] = np.diag([2e9, 5e8, 5e8])
    K[n, 0] = K[0, n] = 0.1 * np.sqrt(K[0, 0] * K[n, n])
    return SuperElement(M, K * factor, se.seats, seats_out_of_plane={"ring": (n, n + 1, n + 2)})


def rigid_ring_doc(supports: int) -> dict:
    """A spur doc(3) with the elastic ring (held as a whole, or on 6 bolts), its axial and tilting motion
    decoupled from everything but its support: the ring's bearing stations at its mass centre (no
    moment from the radial springs) and no tilting mesh stiffness.  Its supports: the [three_d.ring]
    axial K_A and each station's tilting K_T (held: the tilt 2 K_T), or each bolt's k_ax, k_tilt."""
    d = undamped(ring3d_doc(supports))
    d["three_d"] = {"ring": {"axial_stiffness_N_per_m": K_A, "tilting_stiffness_Nm_per_rad": K_T,
                             "bearing_a_mm": 0.0, "bearing_b_mm": 0.0},
                    "ring_planet": {"tilting_stiffness_Nm_per_rad": 0.0}}
    if supports:
        d["elastic_ring"].update(support_axial_stiffness_N_per_m=K_A / supports,
                                 support_tilting_stiffness_Nm_per_rad=K_TILT_BOLT)
    return d


K_A, K_T, K_TILT_BOLT = 5e8, 1e6, 2e5
M_H, J_H, K_H, K_HT = 1.5, 2e-3, 8e8, 1e6    # the housing: its mass, tilting inertia, springs


def one_mass_housing() -> SuperElement:
    """The ring's seat in z, tilt_x, tilt_y only, each one housing coordinate on its own spring."""
    return SuperElement(np.diag([M_H, J_H, J_H]), np.diag([K_H, K_HT, K_HT]), {"ring": (-1, -1, -1)},
                        seats_out_of_plane={"ring": (0, 1, 2)})


def two_mass_pair(m1, m2, k1, k2):
    """Angular frequencies [rad/s] and mass-normalised shapes (columns) of m1 on k1 to m2 on k2 to ground."""
    import scipy.linalg

    M, K = np.diag([m1, m2]), np.array([[k1, -k1], [-k1, k1 + k2]])
    w2, shapes = scipy.linalg.eigh(K, M)
    return np.sqrt(w2), shapes


def ring_support(gs, supports: int) -> tuple[float, float]:
    """The ring's axial and tilting support stiffness from the gear set's keys (independent of the code):
    held, K_A and two stations' 2 K_T; on S equally spaced bolts at the neutral radius R, S k_ax and
    sum_b (k_ax R^2 sin^2 + k_tilt sin^2) = S (k_ax R^2 + k_tilt) / 2."""
    if not supports:
        return K_A, 2.0 * K_T
    from fmu_gearbox.physics.elastic_ring import elastic_ring_data

    R = elastic_ring_data(gs).section.radius_m
    return K_A, supports * ((K_A / supports) * R * R + K_TILT_BOLT) / 2.0


# -- 1. the two-mass closed form: modal model and free vibration ----------------------------------------

@pytest.mark.parametrize("supports", [0, 6])
def test_the_axial_and_tilting_pairs_are_the_two_mass_closed_form(supports):
    """The ring (rigid out of plane: its out-of-plane modes left out) on its axial spring to the seat's
    z, one housing mass on its own spring: the modal model at rest has the 2-DOF pair's frequencies,
    and the tilting pair (the ring's diametral inertia, the housing's tilting inertia), held as a whole
    and on 6 bolts.  Nothing else couples to them (spur, stations at the mass centre, no tilting mesh
    stiffness), so the match is to the eigen-solution's round-off (1e-9)."""
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d

    gs = load_gearset(rigid_ring_doc(supports))
    k_a, k_t = ring_support(gs, supports)
    m_r, i_d = gs.members["ring"].mass_kg, stage3d(gs).bodies["ring"].diametral_inertia_kgm2
    want = np.concatenate([two_mass_pair(m_r, M_H, k_a, K_H)[0], two_mass_pair(i_d, J_H, k_t, K_HT)[0]]) / (2 * np.pi)
    model = build_ring_housing_model3d(gs, one_mass_housing(), out_of_plane=False)
    got = np.array([m.frequency_hz for m in ring_housing_modes3d(model)])
    for f in want:
        assert np.min(np.abs(got - f)) < 1e-9 * f, (f, want)
    # on rigid ground the ring alone would ring at sqrt(k / m): far from both of each pair
    for k, m in ((k_a, m_r), (k_t, i_d)):
        alone = np.sqrt(k / m) / (2 * np.pi)
        assert np.min(np.abs(want - alone)) > 0.05 * alone


@pytest.mark.parametrize("supports", [0, 6])
def test_the_free_vibration_is_the_two_mass_solution(supports):
    """The same set at a crawl, the ring's z and theta_1 struck: the time domain's ring z and theta_1
    follow the closed form's free vibration, sum_i s_i (s_i^T M x_0) cos(omega_i t), over 6 ms (10 to 30
    periods of the four frequencies: modal model and time domain agree in frequency, amplitude and
    phase).  Tolerance: Verlet's phase error omega t (omega h)^2 / 24 (measured below 1e-4 of the
    stroke) and the carrier frame's turn at the crawl (0.3 µrad over the run); 2e-3 of the stroke."""
    gs = load_gearset(rigid_ring_doc(supports))
    k_a, k_t = ring_support(gs, supports)
    m_r, i_d = gs.members["ring"].mass_kg, stage3d(gs).bodies["ring"].diametral_inertia_kgm2
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True,
                                          housing=one_mass_housing(), housing_damping_ratio=0.0,
                                          ring_damping_ratio=0.0))
    nqp = 3 * (gs.planets + 3)
    state = sim.get_state()
    z0, t0 = 1e-6, 2e-5
    base = state[1 + nqp + 3:1 + nqp + 6].copy()
    state[1 + nqp + 3] += z0           # the ring (body 1): z, theta_1
    state[1 + nqp + 4] += t0
    sim.set_state(state)
    duration = 6e-3
    sim.run(duration, chunk_s=duration / 2)
    rows = sim.rows()
    t = rows[:, 0] - rows[0, 0]
    h = sim.max_step_s
    assert np.allclose(np.diff(t), h, rtol=1e-9)   # one row a step, at the fixed step
    c = sim.three_d_columns["q"]
    for k, (m, kk, mh, kh, x0) in enumerate(((m_r, k_a, M_H, K_H, z0), (i_d, k_t, J_H, K_HT, t0))):
        w, s = two_mass_pair(m, mh, kk, kh)
        w = np.arccos(1.0 - 0.5 * (w * h) ** 2) / h   # Verlet's own frequency at the step h, exactly
        amp = s[0] * (s[0] * m * x0)          # s_i^T M x_0 with x_0 = (x0, 0)
        exact = base[k] + np.cos(np.outer(t, w)) @ amp
        got = rows[:, c + 3 + k]
        assert np.max(np.abs(got - exact)) < 2e-3 * x0, (k, np.max(np.abs(got - exact)) / x0)
        assert np.min(w) * duration > 2 * np.pi * 10


# -- 2. a stiff housing is rigid ground ---------------------------------------------------------------------

@pytest.mark.parametrize("case", ["held", "bolts"])
def test_a_stiff_ring_seat_gives_the_rigid_ground_frequencies(case):
    """The nine-coordinate housing (the ring's seat in six directions) 1e4 and 1e6 times stiffer: the
    coupled modal model's frequencies below the housing's own are the 3-D elastic ring's on rigid
    ground (elastic_ring3d.py, another construction) to 1e-6 at 1e6, the error first order in the
    compliance (its product with the factor the same at both; beyond 1e7 the eigen-solution's round-off
    on the stiffness ratio takes over).  At the housing's own stiffness its z and tilts move them."""
    from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, elastic_ring_modes3d
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d

    supports = 0 if case == "held" else 6
    oop = True   # both planes' ring modes, as elastic_ring3d.py has them
    d = bolted_doc() if supports else ring3d_doc(0, helix_deg=15.0)
    if supports:
        d["elastic_ring"]["nodal_diameters"] = 7   # modes that alias to the bolts' axial and tilt patterns
    gs = load_gearset(d)

    def spread(modes):
        return np.array([m.frequency_hz for m in modes for _ in range(m.multiplicity)])

    rigid = np.sort(spread(elastic_ring_modes3d(build_elastic_ring_model3d(gs))))
    errors = []
    for factor in (1e4, 1e6):
        stiff = np.sort(spread(ring_housing_modes3d(build_ring_housing_model3d(gs, housing9(factor=factor),
                                                                               out_of_plane=oop))))
        assert stiff[len(rigid)] > (1.0 if factor < 1e6 else 10.0) * rigid[-1]   # the housing's own above
        errors.append(np.max(np.abs(stiff[:len(rigid)] - rigid) / np.maximum(rigid, 1.0)))
    # measured 2.1e-7 (held), 4.7e-8 (bolts) at 1e6; times the factor constant (first order) to 25 %
    assert errors[1] < 1e-6, errors
    assert 1e4 * errors[0] == pytest.approx(1e6 * errors[1], rel=0.25), errors
    # at the housing's own stiffness the ring seat's z and tilts move the frequencies (the test can fail)
    soft = np.sort(spread(ring_housing_modes3d(build_ring_housing_model3d(gs, housing9(), out_of_plane=oop))))
    six_free = SuperElement(housing9().mass, housing9().stiffness, coupled_housing().seats)
    three = np.sort(spread(ring_housing_modes3d(build_ring_housing_model3d(gs, six_free, out_of_plane=oop))))
    assert np.max(np.abs(soft - three) / np.maximum(three, 1.0)) > 1e-3


@pytest.mark.parametrize("case", ["held", "bolts_oop"])
def test_a_stiff_ring_seat_runs_as_rigid_ground_to_one_over_its_stiffness(case):
    """15 deg helix, the nine-coordinate housing 1e3 and 1e5 times stiffer: the mesh forces, the ring's
    z and tilts approach the 3-D elastic ring on rigid ground, the difference times the stiffness factor
    constant (first order in the compliance; 3 %), every run at one step (60000 per mesh period)."""
    supports = 0 if case == "held" else 6
    oop = case == "bolts_oop"
    gs = load_gearset(smooth_waves(bolted_doc() if supports else ring3d_doc(0, helix_deg=15.0)))
    nqp = 3 * (gs.planets + 3)

    def response(h):
        sim = Simulator(gs, SimulationOptions(speed_rpm=2000.0, output_torque_Nm=300.0, housing=h, three_d=True,
                                              ring_out_of_plane=oop, steps_per_mesh=60000), record=False)
        out = []
        for _ in range(3):
            sim.advance(0.05 * sim.mesh_period_s)
            o = sim.outputs()
            q = sim.get_state()[1 + nqp + 3:1 + nqp + 6]
            out.append(np.concatenate([o["f_ring"], o["f_sun"], 1e3 * q * np.array([1e3, 1e2, 1e2])]))
        return np.array(out), sim.max_step_s

    rigid, h0 = response(None)
    errors = []
    for factor in (1e3, 1e5):
        got, h = response(housing9(factor=factor))
        assert h == h0
        errors.append(factor * np.abs(got - rigid).max() / np.abs(rigid).max())
    assert errors[0] > 1e-4, errors                      # the housing matters
    assert errors[0] == pytest.approx(errors[1], rel=0.03), errors


# -- 3. energy with the seat moving -----------------------------------------------------------------------

@pytest.mark.parametrize("case, damping", [("held", 0.0), ("bolts", 0.0), ("bolts_oop", 0.0), ("bolts_oop", 0.05)])
def test_energy_balance_with_the_ring_seat_moving_in_z_and_tilt(case, damping):
    """RK4, 15 deg helix, the nine-coordinate housing (the ring's seat z, tilts coupled to its x): the
    housing's modes displaced, the ring's modes and its tilt struck, three mesh periods: shaft work +
    parametric work = dissipation + change of stored energy, the residual falling at least like h^2
    from omega h = 1/8 to 1/16 (a seat term that is not the exact gradient of the energy counted, or a
    reaction missing from the housing, leaves a residual that does not fall).  Undamped, and with 5 %
    damping everywhere plus the bolts' axial and tilting dampers (their seat's share).  Three periods
    (two before the line spring's partial face contact): from the distributed law's start the undamped
    out-of-plane run stored less than the third of the disturbance in two that the helper asks of a
    run that really moves its energy."""
    supports = 0 if case == "held" else 6
    oop = case == "bolts_oop"
    d = undamped(smooth_waves(bolted_doc() if supports else ring3d_doc(0, helix_deg=15.0)))
    if oop:
        # 7 nodal diameters on 6 bolts: the 5-, 6- and 7-diameter modes alias to the bolts' tilt and axial
        # patterns (sum_b cos(n phi_b) != 0 only for n = 0 mod 6), so they load the seat's z and tilts
        # through the bolts' cross terms (with 4 diameters those terms vanish on the seat)
        d["elastic_ring"]["nodal_diameters"] = 7
    if damping:
        for m in ("sun", "ring", "carrier", "planet"):
            d[m]["bearing_damping_ratio"] = damping
        d["elastic_ring"].update(support_axial_damping_N_s_per_m=60.0, support_tilting_damping_Nm_s_per_rad=0.15)
    gs = load_gearset(d)
    omega_o = np.array([])
    if oop:
        from fmu_gearbox.physics.elastic_ring import elastic_ring_data
        from fmu_gearbox.physics.ring_out_of_plane import free_out_of_plane_modes, out_of_plane_ring_data

        data = elastic_ring_data(gs)
        omega_o = np.array([m.omega_rad_s for m in free_out_of_plane_modes(out_of_plane_ring_data(gs, data).section,
                                                                           data.nodal_diameters)])
    residuals = []
    for moh in (0.125, 0.0625):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, ring_out_of_plane=oop, max_omega_h=moh,
                                              housing=housing9(), housing_damping_ratio=damping,
                                              ring_damping_ratio=damping), record=False)
        nqp, cr = 3 * (gs.planets + 3), sim.model.n_ring_modes

        # the out-of-plane modes (the kernel's last ring coordinates) struck as hard as the housing's, so
        # that the bolts' cross terms with the seat carry a share of the energy; their strain energy counted
        delta_o = np.random.default_rng(5).normal(size=len(omega_o)) * 2e-7

        def strike(state):
            state[1 + nqp + 3 * 1 + 1] += 1e-5                       # the ring's theta_1
            state[1 + nqp + 3 * 1] += 1e-6                           # and its z
            state[1 + 2 * nqp + np.arange(cr)] += np.random.default_rng(3).normal(size=cr) * 1e-7
            if len(omega_o):
                state[1 + 2 * nqp + cr - len(omega_o) + np.arange(len(omega_o))] += delta_o

        p, disturbance = housing_disturbed_run(sim, periods=3, nudge=strike)
        disturbance += 0.5 * float(np.sum((omega_o * delta_o) ** 2))
        residuals.append(disturbance_residual(p, disturbance, damping))
    assert residuals[1] < 1e-4 and residuals[0] / residuals[1] > 3.0, residuals


# -- 4. the recorded axial support force against the seat ------------------------------------------------

C_AX_BOLT = 2e3    # each bolt's axial damper [N s/m]: 2.6 % of the recorded force below from the seat's rate


@pytest.mark.parametrize("supports", [0, 6])
def test_the_recorded_axial_support_force_acts_against_the_moving_seat(supports):
    """The ring's recorded axial support force (axial_support_force_N) is its supports' force on the ring
    against the seat, from the row's own state: held, -K_A (z - z_s) (the [three_d.ring] spring, no
    damper: undamped); on S = 6 bolts with their dampers, the bolts' axial springs and dampers summed,
    -sum_b [k_ax (w_b) + c_ax (w_b')] = -S k_ax (z - z_s) - S c_ax (z' - z_s') (sum_b R tau_b and
    R tau_sb vanish on equal spacings; the 4-diameter out-of-plane modes load no bolt sum).  z_s, z_s'
    from the housing's modal coordinates and the seat's out-of-plane rows.  Against ground the record
    misses by 15 % of its size (before issue 25's fix), without the seat's rate in the dampers by 2.6 %."""
    d = undamped(smooth_waves(bolted_doc())) if supports else rigid_ring_doc(0)
    if supports:
        d["elastic_ring"].update(support_axial_damping_N_s_per_m=C_AX_BOLT, support_tilting_damping_Nm_s_per_rad=2.0)
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=500.0, output_torque_Nm=300.0, three_d=True,
                                          ring_out_of_plane=bool(supports), housing=housing9(),
                                          housing_damping_ratio=0.0, ring_damping_ratio=0.0), record=True)
    nqp = 3 * (gs.planets + 3)
    state = sim.get_state()
    state[1 + nqp + 3] += 1e-6                                   # the ring's z and theta_1 struck
    state[1 + nqp + 4] += 1e-5
    sim.set_state(state)
    sim.run(3e-4)
    rows = sim.rows()
    c3, ch = sim.three_d_columns, sim.housing_columns
    record = rows[:, c3["outputs"] + rec3_labels(gs.planets).index("axial_support_force_N.ring")]
    z, zv = rows[:, c3["q"] + 3], rows[:, c3["v"] + 3]           # the ring's z (body 1) and its rate
    seat_z = sim.housing_modes.seat_rows_out_of_plane[:, 3]      # the ring seat's z per modal coordinate
    zs, zsv = rows[:, ch["q"]:ch["v"]] @ seat_z, rows[:, ch["v"]:ch["a"]] @ seat_z
    if supports:
        k, c = supports * K_AX, supports * C_AX_BOLT
    else:
        k, c = K_A, 0.0
    want = -(k * (z - zs) + c * (zv - zsv))
    scale = np.abs(want).max()
    assert scale > 1.0
    np.testing.assert_allclose(record, want, rtol=0.0, atol=1e-12 * scale)
    # the seat matters: against ground (and, with dampers, without the seat's rate) the record differs
    assert np.abs(-(k * z + c * zv) - want).max() > 1e-2 * scale
    if supports:
        assert np.abs(-(k * (z - zs) + c * zv) - want).max() > 1e-2 * scale


# -- 5. what is still refused ---------------------------------------------------------------------------------

def test_per_bolt_seats_with_a_ring_seat_in_z_or_tilt_are_refused_naming_the_file():
    """Per-bolt seats carry each bolt's x, y and replace the ring's whole seat, so a ring seat in z (or
    tilts) beside them is refused when the housing is read, naming the file and seat_names."""
    fl = flange_housing(6, k_flange=1e6, k_frame=1e8)
    n = fl.mass.shape[0]
    M, K = np.eye(n + 1), np.eye(n + 1) * 1e8          # one coordinate more: the ring seat's z
    M[:n, :n], K[:n, :n] = fl.mass, fl.stiffness
    rows = np.concatenate([fl.ring_bolts, np.zeros(fl.ring_bolts.shape[:2] + (1,))], axis=2)
    with pytest.raises(ParameterError, match=r"flange\.npz: seat_names: 'ring' and per-bolt seats"):
        SuperElement(M, K, {**fl.seats, "ring": (-1, -1, -1)}, source="flange.npz",
                     seats_out_of_plane={"ring": (n, -1, -1)}, ring_bolts=rows)


def test_a_tilting_ring_seat_under_station_bearings_is_refused_naming_the_file():
    """The ring held as a whole with its bearing at its stations ([three_d.ring] station_clearance_um):
    the stations would have to move with the seat's tilt (not built), so the Simulator refuses,
    naming the file and seat_dofs of ring; its z alone runs."""
    se = housing9()
    n = coupled_housing().mass.shape[0]
    tilt_only = SuperElement(se.mass, se.stiffness, se.seats, source="tilted.npz",
                             seats_out_of_plane={"ring": (-1, n + 1, n + 2)})
    z_only = SuperElement(se.mass, se.stiffness, se.seats, source="axial.npz",
                          seats_out_of_plane={"ring": (n, -1, -1)})
    d = smooth_waves(ring3d_doc(0, helix_deg=15.0))
    d["three_d"] = {"ring": {"station_clearance_um": 0.0}}
    gs = load_gearset(d)
    opts = dict(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True)
    with pytest.raises(ParameterError, match=r"tilted\.npz: seat_dofs of ring: a tilting seat"):
        Simulator(gs, SimulationOptions(housing=tilt_only, **opts))
    sim = Simulator(gs, SimulationOptions(housing=z_only, **opts))
    sim.run(0.1 * sim.mesh_period_s)
    assert np.isfinite(sim.get_state()).all()


def test_the_command_line_runs_a_ring_seat_in_z_and_tilt(capsys, tmp_path):
    """`modal --3d --housing FILE --elastic-ring --json` and `simulate --3d --housing FILE` on a file whose
    ring seat has z and tilts (once refused): exit 0; modal gives ring_housing_modes3d's frequencies,
    simulate's power balance closes."""
    import json

    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d
    from fmu_gearbox.physics.superelement import save_superelement

    from ..cli.test_cli import to_toml
    from .cli_helpers import run as run_cli

    path = tmp_path / "six.npz"
    save_superelement(path, housing9())
    d = smooth_waves(ring3d_doc(6, helix_deg=15.0))
    gs_file = tmp_path / "ring.toml"
    gs_file.write_text(to_toml(d))
    code, out, err = run_cli(capsys, "modal", str(gs_file), "--3d", "--housing", str(path), "--elastic-ring", "--json")
    assert code == 0, err
    want = ring_housing_modes3d(build_ring_housing_model3d(load_gearset(d), housing9()))
    np.testing.assert_allclose([m["frequency_hz"] for m in json.loads(out)["modes"]], [m.frequency_hz for m in want],
                               rtol=1e-9, atol=1e-6)
    code, out, err = run_cli(capsys, "simulate", str(gs_file), "--3d", "--housing", str(path), "--duration", "0.001",
                             "--speed-rpm", "1000", "--output-torque-Nm", "300", "--json")
    assert (code, err) == (0, ""), err
    s = json.loads(out)
    s = s.get("summary", s)
    assert abs(s["power_balance_error"]) < 1e-4


def test_the_free_vibration_with_out_of_plane_modes_is_the_modal_models():
    """6 bolts with the ring's out-of-plane modes (7 nodal diameters: the 5-, 6- and 7-diameter modes load
    the bolts' tilt and axial patterns), the decoupled set of the closed-form tests on a seat of one
    housing mass whose z and tilt_x are coupled (a non-diagonal housing), at a crawl, the ring's z and
    θ_1 struck: the time domain's ring z and θ_1 follow the coupled modal model's free vibration,
    sum_i s_i (s_i^T M x_0) cos ω_i t with ring_housing3d's matrices (isotropic supports, as the kernel),
    over 4 ms; RK4 at ω_max h = 1/4 (measured 3.2e-7 and 2.6e-5 of the stroke; on the diagonal seat
    they fall with the step, 2.3e-7 -> 1.4e-8 and 2.6e-5 -> 1.6e-6 at 1/8: RK4's own error); allowed 2e-3.  The modal model's bolt rows against the seat and the
    kernel's cross terms are two constructions; the ring on rigid ground (elastic_ring3d.py's
    matrices) responds otherwise by far more.  (A seat whose z also moves with its x brings in the
    members' rotations, which the run holds and the modal model leaves free: not this test.)"""
    import scipy.linalg

    from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d

    d = rigid_ring_doc(6)
    d["elastic_ring"]["nodal_diameters"] = 7
    gs = load_gearset(d)
    K = np.diag([K_H, K_HT, K_HT])
    K[0, 1] = K[1, 0] = 0.3 * np.sqrt(K_H * K_HT)
    se = SuperElement(np.diag([M_H, J_H, J_H]), K, {"ring": (-1, -1, -1)}, seats_out_of_plane={"ring": (0, 1, 2)})
    iz, it = index3d(1, 3), index3d(1, 4)
    z0, t0 = 1e-6, 2e-5

    def free_vibration(M, K, t):
        w2, shapes = scipy.linalg.eigh(K, M)
        x0 = np.zeros(M.shape[0])
        x0[iz], x0[it] = z0, t0
        amp = shapes.T @ (M @ x0)
        return np.cos(np.outer(t, np.sqrt(np.clip(w2, 0.0, None)))) @ (amp[:, None] * shapes[[iz, it]].T)

    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True,
                                          ring_out_of_plane=True, housing=se, housing_damping_ratio=0.0,
                                          ring_damping_ratio=0.0, integrator="rk4", max_omega_h=0.25))
    nqp = 3 * (gs.planets + 3)
    state = sim.get_state()
    base = state[1 + nqp + 3:1 + nqp + 5].copy()
    state[1 + nqp + 3] += z0
    state[1 + nqp + 4] += t0
    sim.set_state(state)
    sim.run(4e-3, chunk_s=2e-3)
    rows = sim.rows()
    c = sim.three_d_columns["q"]
    t, got = rows[:, 0] - rows[0, 0], rows[:, c + 3:c + 5] - base
    model = build_ring_housing_model3d(gs, se, out_of_plane=True, isotropic_supports=True)
    exact = free_vibration(model.mass, model.stiffness, t)
    for k, x0k in enumerate((z0, t0)):
        assert np.max(np.abs(got[:, k] - exact[:, k])) < 2e-3 * x0k, (k, np.max(np.abs(got[:, k] - exact[:, k])) / x0k)
    ground = build_elastic_ring_model3d(gs, isotropic_supports=True)
    on_ground = free_vibration(ground.mass, ground.stiffness, t)
    assert np.max(np.abs(on_ground[:, 0] - got[:, 0])) > 0.1 * z0
