"""The elastic ring on a flexible housing under the 3-D model (time domain and modal at rest;
docs/elastic-ring.md "On a flexible housing") against independent truths.

Truths: the planar elastic ring on the same housing (a spur stage with the ring's supports in its
mesh mid-plane has no in-plane/out-of-plane coupling, so the 3-D run's in-plane motion, ring modes
and housing modes are the planar run's); the 3-D elastic ring on rigid ground as the limit of a
stiff housing (the difference falling like 1/stiffness); the energy balance with every part struck
(its residual falling like h^2); the free vibration of the kernel at the frequencies of
physics/ring_housing3d.py (its own matrices, another code path than the kernel's modal one); and
refusals naming the key.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.model3d import index3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.superelement import SuperElement, save_superelement

from ..cli.test_cli import to_toml as toml_of
from .cli_helpers import run as run_cli
from .dynamics_helpers import balance_residual_J, disturbance_residual, housing_disturbed_run
from .test_elastic_ring_3d_bolts import bolted_doc
from .test_elastic_ring_bolt_seats import flange_housing
from .test_elastic_ring_housing import ring_doc, scaled, smooth_waves
from .test_housing_dynamics import coupled_housing, undamped


def ring3d_doc(supports: int, helix_deg: float = 0.0, **elastic) -> dict:
    d = ring_doc(supports, **elastic)
    d["gearset"]["helix_angle_deg"] = helix_deg
    d["three_d"] = {}
    return d


HOUSINGS = {"held": (0, coupled_housing), "one_seat": (6, coupled_housing),
            "per_bolt": (6, lambda: flange_housing(6, k_flange=1e6, k_frame=1e8))}


# -- 1. the planar limit ----------------------------------------------------------------------------

@pytest.mark.parametrize("case", list(HOUSINGS))
def test_a_spur_stage_is_the_planar_elastic_ring_on_the_housing(case):
    """Spur, the ring's supports in the mid-plane: the 3-D run on the housing has the planar run's
    in-plane coordinates, ring modes, housing modes and mesh forces, for a ring held as a whole, on
    6 bolts on its seat and on 6 per-bolt seats; the out-of-plane coordinates stay at rest.
    Tolerance: the two instances sum the same terms in other orders (the seat's load, carrier or
    housing axes), ~1e-16 per step, grown by the run's steps and the stage's conditioning (measured
    below 1e-11); 1e-9 of each quantity's range."""
    supports, housing = HOUSINGS[case]
    d = smooth_waves(ring3d_doc(supports))
    opts = dict(speed_rpm=1000.0, output_torque_Nm=300.0, housing=housing(), integrator="rk4", max_omega_h=0.5,
                steps_per_mesh=2000)
    planar = Simulator(load_gearset(d), SimulationOptions(**opts))
    spatial = Simulator(load_gearset(d), SimulationOptions(three_d=True, **opts))
    # (the step bound, omega_max, is the two models' to round-off)
    assert planar.max_step_s == pytest.approx(spatial.max_step_s, rel=1e-12)
    for sim in (planar, spatial):
        sim.run(1.0 * sim.mesh_period_s)
    a, b = planar.rows(), spatial.rows()
    w = spatial.highest_natural_frequency_rad_s
    nq = 3 * (planar.gearset.planets + 3)

    def parts(sim, rows):
        """(q, v, a) of the planar coordinates, the ring's and the housing's modes."""
        cr, ch = sim.ring_columns, sim.housing_columns
        out = []
        for k, key in enumerate(("q", "v", "a")):
            nr, nh = cr["v"] - cr["q"], ch["v"] - ch["q"]
            out.append(np.hstack([rows[:, 1 + k * nq:1 + (k + 1) * nq], rows[:, cr[key]:cr[key] + nr],
                                  rows[:, ch[key]:ch[key] + nh]]))
        return out

    pa, pb = parts(planar, a), parts(spatial, b)
    size = np.abs(pa[0]).max(axis=0)
    kind = np.zeros(len(size), dtype=int)   # translations, rotations, ring modes, housing modes
    kind[2:nq:3] = 1
    nr = planar.ring_columns["v"] - planar.ring_columns["q"]
    kind[nq:nq + nr] = 2
    kind[nq + nr:] = 3
    size = np.array([size[kind == g].max() for g in kind])
    for k, (x, y) in enumerate(zip(pa, pb)):
        assert np.max(np.abs(x - y) / (size * w ** k)) < 1e-9, k
    rec = slice(1 + 3 * nq, 1 + 3 * nq + 4 * planar.gearset.planets)   # the mesh forces
    x, y = a[:, rec], b[:, rec]
    loaded = np.abs(x).max(axis=0) > 0.0                                # (the back flanks carry none)
    assert loaded.sum() == 2 * planar.gearset.planets
    assert np.max(np.abs(x - y)[:, loaded] / np.abs(x).max(axis=0)[loaded]) < 1e-9
    ring_out = lambda sim, rows: rows[:, sim.ring_columns["outputs"]:sim.ring_columns["outputs"] + 6]  # noqa: E731
    x, y = ring_out(planar, a), ring_out(spatial, b)
    assert np.abs(x).max() > 0.0 and np.max(np.abs(x - y)) < 1e-9 * np.abs(x).max()
    oop = b[:, spatial.three_d_columns["q"]:spatial.three_d_columns["v"]]
    assert np.abs(oop).max() < 1e-12 * np.abs(b[:, 1:10]).max()


# -- 2. the rigid limit -------------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["held", "one_seat"])
def test_a_stiff_housing_is_the_3d_elastic_ring_on_rigid_ground_to_one_over_its_stiffness(case):
    """15 deg helix, the six-coordinate housing 1e2, 1e4, 1e6 times stiffer: the mesh forces and the
    ring's deflections at the mesh points approach the 3-D elastic ring on rigid ground, the error
    times the stiffness factor constant (first order in the housing's compliance).  Every run at one
    step (80000 per mesh period: below the stiffest housing's omega h = 1)."""
    supports, housing = HOUSINGS[case]
    gs = load_gearset(smooth_waves(ring3d_doc(supports, helix_deg=15.0)))

    def response(h):
        sim = Simulator(gs, SimulationOptions(speed_rpm=2000.0, output_torque_Nm=300.0, housing=h, three_d=True,
                                              steps_per_mesh=80000), record=False)
        out = []
        for _ in range(4):
            sim.advance(0.05 * sim.mesh_period_s)
            o = sim.outputs()
            out.append(np.concatenate([o["f_sun"], o["f_ring"], 1e9 * o["ring_radial_deflection_m"],
                                       1e9 * o["ring_tangential_deflection_m"]]))
        return np.array(out), sim.max_step_s

    rigid, h0 = response(None)
    errors = []
    for factor in (1e2, 1e4, 1e6):
        got, h = response(scaled(housing(), factor))
        assert h == h0
        errors.append(factor * np.abs(got - rigid).max() / np.abs(rigid).max())
    assert errors[0] > 1e-3                                   # the housing matters
    assert errors[1] == pytest.approx(errors[2], rel=0.03), errors
    assert errors[0] == pytest.approx(errors[2], rel=0.1), errors


# -- 3. energy ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("case, damping", [("held", 0.0), ("one_seat", 0.0), ("per_bolt", 0.0), ("held", 0.05)])
def test_energy_balance_with_ring_housing_and_3d_coordinates_struck(case, damping):
    """RK4, 15 deg helix: the housing's modes displaced, the ring's modes and the ring's tilt nudged:
    shaft work + parametric work = dissipation + change of stored energy, the residual (truncation
    error) falling at least like h^2 from omega h = 1/8 to 1/16 (RK4's own error on the stiff
    undamped modes falls faster there, as in the planar ring's test); a seat coupling that is not
    conservative, or a term missing from the record, would leave a residual that does not fall.
    Changed with the line spring's partial face contact (docs/three-d-dynamics.md; this set is in
    partial contact at rest, as the face slices confirm): with the dampers on, the distributed law's
    residual at 1/8 (5.6e-7 of the disturbance, 1.5e-9 J) already sits at the round-off of the 63 J the
    shafts move through the run (2e-11 of it) and stops falling, so the damped run takes 1/4 to 1/8,
    where it falls 16-fold (the face slices' n = 8, the law's discrete twin: 5.2-fold).  Three periods
    (two before): from the distributed law's start the one-seat run stores only 15 % of the disturbance
    in two, below the third the helper asks of a run that really moves its energy.
    Every damper off, and (held as a whole) with 5 % bearing, torsional, ring-modal and
    housing-modal damping: the held ring's torsional damper against its turning seat."""
    supports, housing = HOUSINGS[case]
    d = undamped(smooth_waves(ring3d_doc(supports, helix_deg=15.0)))
    if damping:
        for m in ("sun", "ring", "carrier", "planet"):
            d[m]["bearing_damping_ratio"] = damping
        d["ring"]["torsional_damping_ratio"] = damping
    gs = load_gearset(d)
    residuals = []
    for moh in ((0.25, 0.125) if damping else (0.125, 0.0625)):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, max_omega_h=moh, housing=housing(),
                                              housing_damping_ratio=damping, ring_damping_ratio=damping),
                        record=False)
        nqp, cr = 3 * (gs.planets + 3), sim.model.n_ring_modes

        def strike(state):
            state[1 + nqp + 3 * 1 + 1] += 1e-5                       # the ring's theta_1
            ring_q = 1 + 2 * nqp + np.arange(cr)                        # after the planar and out-of-plane
            state[ring_q] += np.random.default_rng(3).normal(size=cr) * 1e-7

        p, disturbance = housing_disturbed_run(sim, periods=3, nudge=strike)
        residuals.append(disturbance_residual(p, disturbance, damping))
    assert residuals[1] < 1e-4 and residuals[0] / residuals[1] > 3.0, residuals


# -- 4. free vibration at the coupled modal model's frequencies --------------------------------------------

TOLERANCE = 1e-3    # measured within 3e-4 (in full face contact at rest; the 15 deg set's 1.3e-3 had the crawl's sidebands)

@pytest.mark.parametrize("case", ["one_seat", "per_bolt"])
def test_free_vibration_rings_at_the_coupled_3d_modal_frequencies(case):
    """A 3 deg helix at a crawl on 6 bolts (test_elastic_ring_3d_bolts' set, in full face contact at
    rest: the linear modal model's state -- at its 15 deg the helix's moments lift half the face),
    every damper off, the ring struck in tilt: its tilt rings at the frequencies of
    physics/ring_housing3d.py's coupled model (in-plane ring modes only, as the kernel without
    out_of_plane; its own matrices) whose ring tilt carries > 10 % of the kinetic energy, a peak of
    the zero-padded, windowed spectrum within 0.1 % of one mode of each cluster of them (0.4 s: a
    resolution of 5 Hz; the housing splits each tilt pair by up to 4.5 Hz, one peak to this
    spectrum, and moves them by more than 0.2 %).
    (As on rigid ground, the modes led by the members' rotations, which the run holds at its speed
    and the modal model leaves free, are not compared.)"""
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d

    se = coupled_housing() if case == "one_seat" else flange_housing(6, k_flange=1e8, k_frame=3e8)
    gs = load_gearset(undamped(bolted_doc(helix_deg=3.0)))
    tilts = (index3d(1, 4), index3d(1, 5))    # the ring (body 1): theta_1, theta_2

    def targets_of(housing):
        model = build_ring_housing_model3d(gs, housing, out_of_plane=False, isotropic_supports=True)

        def ring_tilt_share(m):
            return max(sum(model.mass[i, i] * s[i] ** 2 for i in tilts) / (s @ model.mass @ s) for s in m.shapes.T)

        return [m.frequency_hz for m in ring_housing_modes3d(model) if m.frequency_hz > 1.0 and ring_tilt_share(m) > 0.1]

    duration = 0.4
    targets = targets_of(se)
    assert len(targets) >= 2
    # the housing moves them by more than the test's tolerance (the rigid-ground frequencies would fail)
    rigid = np.array(targets_of(scaled(se, 1e6)))
    assert max(np.min(np.abs(rigid - f)) / f for f in targets) > 2.0 * TOLERANCE
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True, housing=se,
                                          housing_damping_ratio=0.0, ring_damping_ratio=0.0))
    state = sim.get_state()
    nqp = 3 * (gs.planets + 3)
    state[1 + nqp + 4] += 1e-6    # the ring's theta_1
    sim.set_state(state)
    sim.run(duration, chunk_s=duration / 5)
    rows = sim.rows()
    t, x = rows[:, 0], rows[:, sim.three_d_columns["q"] + 4]
    x = (x - x.mean()) * np.hanning(x.size)
    spec = np.abs(np.fft.rfft(x, 16 * x.size))
    f = np.fft.rfftfreq(16 * x.size, float(np.mean(np.diff(t))))
    # modes closer than the resolution are one peak here: clusters of them
    clusters = [[targets[0]]]
    for target in targets[1:]:
        if target - clusters[-1][-1] < 2.0 / duration:
            clusters[-1].append(target)
        else:
            clusters.append([target])
    for cluster in clusters:
        near = np.abs(f - np.mean(cluster)) < 2.0 / duration
        assert spec[near].max() > 0.02 * spec.max(), (cluster, targets)    # a peak of the response
        peak = f[near][np.argmax(spec[near])]
        target = min(cluster, key=lambda m: abs(m - peak))
        assert abs(peak - target) < TOLERANCE * target, (peak, target, targets)


# -- 5. refusals -------------------------------------------------------------------------------------------

def test_a_ring_seat_of_six_directions_is_taken():
    """The ring's axial and tilting supports act against its seat's z and tilts (docs/elastic-ring.md
    "The ring's seat in z and tilts"; physics in tests/physics/test_ring_seat_3d.py): the Simulator
    and the modal model both take a ring seat with a tilt coordinate, and the run stays finite."""
    se = coupled_housing()
    six = SuperElement(se.mass, se.stiffness, se.seats, seats_out_of_plane={"ring": (-1, 5, -1)})
    gs = load_gearset(smooth_waves(ring3d_doc(6)))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True, housing=six))
    sim.advance(2 * sim.mesh_period_s)
    assert np.all(np.isfinite(sim.state))
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d
    assert build_ring_housing_model3d(gs, six) is not None


def test_per_bolt_seats_still_need_the_elastic_ring():
    d = copy.deepcopy(ring3d_doc(6))
    d["ring"]["model"] = "rigid"
    with pytest.raises(ParameterError, match="ring_bolt_0"):
        Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True,
                                                     housing=flange_housing(6)))


def test_the_ring_seat_of_six_directions_runs_from_the_command_line(capsys, tmp_path):
    """`simulate --3d` and `modal --3d --elastic-ring` on a housing file whose ring seat has a tilt:
    exit 0; a wrong option there still exits 2 naming it, without a traceback."""
    se = coupled_housing()
    path = tmp_path / "six.npz"
    save_superelement(path, SuperElement(se.mass, se.stiffness, se.seats, seats_out_of_plane={"ring": (-1, 5, -1)}))
    gs_file = tmp_path / "ring.toml"
    gs_file.write_text(toml_of(smooth_waves(ring3d_doc(6))))
    for argv in (("modal", str(gs_file), "--3d", "--housing", str(path), "--elastic-ring"),
                 ("simulate", str(gs_file), "--3d", "--housing", str(path), "--duration", "0.001", "--speed-rpm",
                  "1000", "--output-torque-Nm", "300")):
        code, _, err = run_cli(capsys, *argv)
        assert code == 0 and "Traceback" not in err, (argv, err)
    code, _, err = run_cli(capsys, "modal", str(gs_file), "--3d", "--housing", str(path), "--elastic-ring",
                           "--ring-modes", "1")
    assert code == 2 and "--ring-modes" in err and "Traceback" not in err


# -- 6. the modal model in its limits, and on the command line -----------------------------------------------

@pytest.mark.parametrize("case", list(HOUSINGS))
def test_the_coupled_3d_modal_model_in_its_limits(case):
    """physics/ring_housing3d.py against the models it joins: the housing 1e6 times stiffer gives the
    3-D elastic ring on rigid ground (elastic_ring3d.py, both planes' ring modes; the error of order
    1e-6, first order in the compliance: 1e-5 relative); a spur stage (its plane decoupled from the
    axial and tilting motion) has the planar elastic ring on the housing's frequencies
    (ring_housing.py, another construction) among its own, to round-off of the eigen-solution (1e-8)."""
    from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, elastic_ring_modes3d
    from fmu_gearbox.physics.ring_housing import build_ring_housing_model, ring_housing_modes
    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d

    def spread(modes):
        return np.array([m.frequency_hz for m in modes for _ in range(m.multiplicity)])

    supports, housing = HOUSINGS[case]
    gs = load_gearset(ring3d_doc(supports, helix_deg=15.0))
    stiff = np.sort(spread(ring_housing_modes3d(build_ring_housing_model3d(gs, scaled(housing(), 1e6)))))
    rigid = np.sort(spread(elastic_ring_modes3d(build_elastic_ring_model3d(gs))))
    assert np.max(np.abs(stiff[:len(rigid)] - rigid) / np.maximum(rigid, 1.0)) < 1e-5
    assert stiff[len(rigid)] > 10.0 * rigid[-1]                     # the housing's own, far above (stiffened)
    spur = load_gearset(ring3d_doc(supports))
    f3 = spread(ring_housing_modes3d(build_ring_housing_model3d(spur, housing(), out_of_plane=False)))
    f2 = spread(ring_housing_modes(build_ring_housing_model(spur, housing())))
    assert len(f2) < len(f3)
    for f in f2[f2 > 1.0]:
        assert np.min(np.abs(f3 - f)) < 1e-8 * f, f


def test_modal_cli_gives_the_coupled_3d_model(capsys, tmp_path):
    """`modal GS --3d --housing FILE --elastic-ring --json` reports ring_housing_modes3d's modes."""
    import json

    from fmu_gearbox.physics.ring_housing3d import build_ring_housing_model3d, ring_housing_modes3d

    path = tmp_path / "housing.npz"
    save_superelement(path, coupled_housing())
    gs_file = tmp_path / "ring.toml"
    d = ring3d_doc(6, helix_deg=15.0)
    gs_file.write_text(toml_of(d))
    code, out, err = run_cli(capsys, "modal", str(gs_file), "--3d", "--housing", str(path), "--elastic-ring", "--json")
    assert code == 0, err
    rep = json.loads(out)
    want = ring_housing_modes3d(build_ring_housing_model3d(load_gearset(d), coupled_housing()))
    np.testing.assert_allclose([m["frequency_hz"] for m in rep["modes"]], [m.frequency_hz for m in want],
                               rtol=1e-9, atol=1e-6)
    assert rep["ring"]["supports"] == 6 and rep["dof"] == want[0].shapes.shape[0]
    assert any(m["housing_share"] > 0.5 for m in rep["modes"]) and any(m["ring_share"] > 0.5 for m in rep["modes"])
    code, out, err = run_cli(capsys, "modal", str(gs_file), "--3d", "--housing", str(path), "--elastic-ring")
    assert code == 0 and "on a flexible housing" in out and "ring deformation" in out, err


def test_simulate_runs_the_3d_elastic_ring_on_a_housing(tmp_path, capsys):
    """`simulate hdbt450 --3d --housing FILE --set ring.model=elastic` on 7 bolts (8 nodal diameters, a
    2 ms run): exit 0, the JSON names the model and carries the ring's and the housing's sections, the
    power balance closes (Verlet, the defaults), the seat turns under the ring's reaction torque."""
    import json

    heavy = tmp_path / "heavy.npz"
    save_superelement(heavy, SuperElement(np.diag([200.0, 200.0, 20.0]), np.diag([5e9, 5e9, 5e9]), {"ring": (0, 1, 2)}))
    code, out, err = run_cli(capsys, "simulate", "hdbt450", "--3d", "--speed-rpm", "746", "--output-torque-Nm",
                             "373926", "--duration", "0.002", "--housing", str(heavy), "--set", "ring.model=elastic",
                             "--set", "elastic_ring.supports=7", "--set", "elastic_ring.nodal_diameters=8", "--json")
    assert (code, err) == (0, "")
    doc_ = json.loads(out)
    s = doc_.get("summary", doc_)
    assert doc_["run"]["model"] == "3d, elastic ring, flexible housing"
    assert s["housing"]["modes"] == 3 and "elastic_ring" in s
    assert s["housing"]["seat_motion_end"]["ring"]["theta_rad"] < 0.0
    assert abs(s["power_balance_error"]) < 1e-6


# -- 7. the ring's out-of-plane modes: on rigid ground beside the seat -----------------------------------------

def test_out_of_plane_ring_modes_on_the_housing_balance_energy():
    """[elastic_ring] out_of_plane with the housing (its seat x, y, θ; the out-of-plane modes' bolts on
    ground): every damper off, RK4, the housing's and every ring mode struck: the energy balance's
    residual falls with the step (at least like h^2), so the seat and the out-of-plane modes exchange
    no work outside the record."""
    gs = load_gearset(undamped(bolted_doc()))
    residuals = []
    for moh in (0.125, 0.0625):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, ring_out_of_plane=True, max_omega_h=moh,
                                              housing=coupled_housing(), housing_damping_ratio=0.0,
                                              ring_damping_ratio=0.0), record=False)
        nqp, cr = 3 * (gs.planets + 3), sim.model.n_ring_modes
        assert sim.ring_columns is not None and cr > 15       # the out-of-plane modes after the in-plane ones

        def strike(state):
            state[1 + 2 * nqp + np.arange(cr)] += np.random.default_rng(4).normal(size=cr) * 1e-7

        p, disturbance = housing_disturbed_run(sim, periods=2, nudge=strike)
        residuals.append(abs(balance_residual_J(p)) / disturbance)
        assert abs(p["stored_energy_change_J"]) > 0.3 * disturbance
    assert residuals[1] < 1e-4 and residuals[0] / residuals[1] > 3.0, residuals


@pytest.mark.parametrize("out_of_plane", [False, True])
def test_the_bolts_on_per_bolt_seats_are_ring_bolt_seats_from_the_rows(out_of_plane):
    """Under the 3-D model on per-bolt seats (15 deg helix, test_elastic_ring_3d_bolts' set on a soft
    flange), with and without the out-of-plane ring modes: gm_ring_bolt_ends (what the run summary folds
    and the FMU publishes) at recorded rows' coordinates equals ring_bolt_seats.py's housing ends and
    spring forces from the same rows (numpy: the file's rows, the in-plane modes -- the out-of-plane
    ones have no radial or tangential motion at the neutral axis -- and the bolts' stiffness), to 1e-9 of
    the largest; the bolts carry differently."""
    gs = load_gearset(bolted_doc())
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True,
                                          ring_out_of_plane=out_of_plane,
                                          housing=flange_housing(6, k_flange=1e6, k_frame=1e8)))
    sim.run(0.5 * sim.mesh_period_s)
    rows = sim.rows()[::10]
    from fmu_gearbox.physics.dynamics import layout as L
    at, n_planar = L.row_offsets(gs.planets)["q"], 3 * (gs.planets + 3)
    c3, cr, ch = sim.three_d_columns, sim.ring_columns, sim.housing_columns
    # the kernel's coordinates: planar, out-of-plane, the ring's modes, the housing's (gm_model.c)
    q = np.hstack([rows[:, at:at + n_planar], rows[:, c3["q"]:c3["v"]], rows[:, cr["q"]:cr["v"]],
                   rows[:, ch["q"]:ch["v"]]])
    assert q.shape[1] == sim.n_q and (cr["v"] - cr["q"] > 15) == out_of_plane
    h_c, f_c = (np.array(a) for a in zip(*(sim.model.ring_bolt_ends(x) for x in q)))
    h_py = sim.ring_bolt_seats.motion(rows)
    f_py = sim.ring_bolt_seats.forces(rows, h_py)
    assert h_c.shape == f_c.shape == (len(rows), 6, 2) and len(rows) > 10
    np.testing.assert_allclose(h_c, h_py, rtol=0, atol=1e-9 * np.abs(h_py).max())
    np.testing.assert_allclose(f_c, f_py, rtol=0, atol=1e-9 * np.abs(f_py).max())
    assert np.ptp(f_py[-1, :, 1]) > 1e-2 * np.abs(f_py).max()
