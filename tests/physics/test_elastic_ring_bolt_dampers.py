"""The elastic ring's bolt dampers ([elastic_ring] support_radial_damping_N_s_per_m,
support_tangential_damping_N_s_per_m; docs/elastic-ring.md "Supports") against independent truths.

Truths: first-order perturbation of a lightly damped mode (its damping ratio from the mass-normalised
coupled mode shape of the linear modal model, physics/elastic_ring.py, at the bolts: not the kernel's
code); the energy balance (the dissipation record must carry the bolts' dampers); the rigid ring with
the dampers' rigid-ring equivalent as the limit of a stiff rim; refusals naming the key.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.elastic_ring import build_elastic_ring_model, elastic_ring_data, elastic_ring_modes
from fmu_gearbox.physics.model import central_index
from fmu_gearbox.physics.params import load_gearset

from .dynamics_helpers import balance_residual_J, ring_housing_disturbed_run
from .gearsets import doc
from .test_dynamics3d import undamped

BOLTS = dict(supports=6, support_radial_stiffness_N_per_m=3e7, support_tangential_stiffness_N_per_m=2e7)


def bolted_doc(c_rad=0.0, c_tan=0.0, nodal_diameters=8, **elastic):
    """The tests' gear set on 6 bolts with every damper but the bolts' off (meshes constant)."""
    d = undamped(doc(3))
    for m in ("sun", "ring", "carrier"):
        d[m]["torsional_damping_ratio"] = 0.0
    d["ring"]["model"] = "elastic"
    d["elastic_ring"] = {"nodal_diameters": nodal_diameters, **BOLTS, "support_radial_damping_N_s_per_m": c_rad,
                         "support_tangential_damping_N_s_per_m": c_tan, **elastic}
    return d


def _bolt_rows(model, phi):
    """The radial and tangential deflection rows of a bolt at angle phi in the modal model's
    coordinates (the ring's rigid x, y, u = r_br theta and its free modes)."""
    data, nl, n = model.ring, model.n_lumped, model.n_dof
    R, r_br = data.section.radius_m, model.lumped.gearset.geometry.base_radius_m["ring"]
    xr, yr, ur = (central_index("ring", k) for k in range(3))
    radial, tangential = np.zeros(n), np.zeros(n)
    radial[[xr, yr]] = [math.cos(phi), math.sin(phi)]
    tangential[[xr, yr, ur]] = [-math.sin(phi), math.cos(phi), R / r_br]
    radial[nl:] = [float(m.radial(phi)) for m in model.ring_modes]
    tangential[nl:] = [float(m.tangential(phi)) for m in model.ring_modes]
    return radial, tangential


def _decay_ratio(t, y, f_hz):
    """The damping ratio of y's component at f_hz: a Gaussian band-pass (3 % of f: a symmetric
    kernel in time keeps an exponential's rate), the analytic signal's envelope, the slope of its
    logarithm over the middle half (clear of the filter's ends)."""
    dt = (t[-1] - t[0]) / (len(t) - 1)
    Y = np.fft.fft(y - y.mean())
    f = np.fft.fftfreq(len(y), dt)
    Y = np.where(f > 0, 2.0 * Y * np.exp(-0.5 * ((f - f_hz) / (0.03 * f_hz)) ** 2), 0.0)
    env = np.abs(np.fft.ifft(Y))
    mid = slice(len(t) // 4, 3 * len(t) // 4)
    return -np.polyfit(t[mid], np.log(env[mid]), 1)[0] / (2.0 * math.pi * f_hz)


def _free_decay(c_rad, c_tan):
    """{frequency: (measured, closed-form) damping ratio} of the ring's breathing and 3-nodal-diameter
    extensional modes on the bolts, both struck at once (their elastic parts added to the static start)."""
    gs = load_gearset(bolted_doc(c_rad, c_tan))
    model = build_elastic_ring_model(gs)
    data = elastic_ring_data(gs)
    modes = elastic_ring_modes(model)
    targets = [m for m in modes if m.multiplicity == 1 and m.ring_share > 0.99
               and m.ring_family in ("breathing", "3-nodal-diameter extensional")][:2]
    assert len(targets) == 2
    rows = [_bolt_rows(model, phi) for phi in data.support_angles_rad]
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.01, output_torque_Nm=100.0, integrator="rk4",
                                          max_omega_h=0.5, ring_damping_ratio=0.0))
    c = sim.ring_columns
    ne, nq, nl = c["v"] - c["q"], sim.n_q, model.n_lumped
    state = sim.get_state()
    shapes = []
    for m in targets:
        phi = m.shapes[:, 0] / math.sqrt(m.shapes[:, 0] @ model.mass @ m.shapes[:, 0])   # unit modal mass
        shapes.append(phi)
        state[1 + nq - ne:1 + nq] += 1e-6 * phi[nl:]
    sim.set_state(state)
    sim.run(0.006)
    out = sim.rows()
    t, qe = out[:, 0], out[:, c["q"]:c["v"]]
    result = {}
    for m, phi in zip(targets, shapes):
        omega = 2.0 * math.pi * m.frequency_hz
        # first-order perturbation: zeta = phi^T C phi / (2 omega), C = sum_b c_r r_b r_b^T + c_t t_b t_b^T
        closed = sum(c_rad * (r @ phi) ** 2 + c_tan * (tt @ phi) ** 2 for r, tt in rows) / (2.0 * omega)
        pe = phi[nl:]
        result[m.frequency_hz] = (_decay_ratio(t, qe @ pe / (pe @ pe), m.frequency_hz), closed)
    return result


def test_free_decay_of_a_ring_mode_on_bolts_has_the_closed_form_damping_ratio():
    """Every other damper off, the ring's breathing mode (radial at the bolts only) and its
    3-nodal-diameter extensional mode (radial and tangential there) decay at
    zeta = sum_b (c_r W_r(b)^2 + c_t W_t(b)^2) / (2 omega) of the coupled mode at the bolts (unit modal
    mass, rigid and elastic parts).  Without the dampers the fit reads |zeta| < 1e-4 (its resolution:
    the band-pass's leakage from the neighbouring modes); measured 0.006082 / 0.006077 and
    0.0009314 / 0.0009305 at 30 and 20 N s/m."""
    undamped_fit = _free_decay(0.0, 0.0)
    assert all(abs(z) < 1e-4 and closed == 0.0 for z, closed in undamped_fit.values()), undamped_fit
    for c_rad, c_tan in ((30.0, 20.0), (10.0, 60.0)):
        fit = _free_decay(c_rad, c_tan)
        for f, (z, closed) in fit.items():
            assert closed > 5e-4, fit   # the bolts do damp this mode
            assert abs(z - closed) < 0.02 * closed + 1e-4, (f, z, closed)


def _disturbed_balance(max_omega_h, c_rad=40.0, c_tan=30.0):
    d = bolted_doc(c_rad, c_tan, nodal_diameters=4)
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                          max_omega_h=max_omega_h, ring_damping_ratio=0.0))
    c = sim.ring_columns
    ne, nq = c["v"] - c["q"], sim.n_q
    state = sim.get_state()
    delta = np.random.default_rng(3).normal(size=ne) * 2e-6
    state[1 + nq - ne:1 + nq] += delta
    sim.set_state(state)
    sim.start_summary(0.0)
    sim.run(3 * sim.mesh_period_s)
    p = sim.summary()["power"]
    model = build_elastic_ring_model(gs)
    omega = np.array([m.omega_rad_s for m in model.ring_modes])
    return p, balance_residual_J(p), 0.5 * float(np.sum((omega * delta) ** 2))


def test_energy_balance_counts_the_bolt_dampers():
    """Only the bolts' dampers on, the ring's modes displaced, RK4: the dissipation record carries
    them (most of the disturbance is dissipated in three mesh periods, by them alone), and the balance
    shaft + parametric work = dissipation + change of stored energy closes, its residual falling with
    the step (at least 8x for half the step: RK4's error, not a missing term)."""
    p1, r1, disturbance = _disturbed_balance(0.25)
    p2, r2, _ = _disturbed_balance(0.125)
    assert p1["dissipated_J"] > 0.3 * disturbance, (p1, disturbance)
    # measured: 2.4e-3 and 1.4e-4 of the disturbance (16.6x: RK4's h^4)
    assert abs(r1) < 5e-3 * disturbance and abs(r2) < 5e-4 * disturbance, (r1, r2, disturbance)
    assert abs(r2) < abs(r1) / 8.0, (r1, r2)


def _ring_response(d, t_grid):
    """The ring's x and rotation after a push of its rigid x and rotation rates at the static start,
    on t_grid by linear interpolation of the rows (the steps differ with the rim): the planar layout
    starts every row, elastic ring or not (layout.row_offsets)."""
    sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1.0, output_torque_Nm=300.0, integrator="rk4",
                                                       max_omega_h=0.15, ring_damping_ratio=0.0))
    nq = sim.n_q
    state = sim.get_state()
    state[1 + nq + 3] += 0.01    # the ring's x rate [m/s]
    state[1 + nq + 5] += 0.1     # its rotation rate [rad/s]
    sim.set_state(state)
    sim.run(t_grid[-1] + 2e-5)
    rows = sim.rows()
    return np.array([np.interp(t_grid, rows[:, 0], rows[:, 1 + k]) for k in (3, 5)])


def test_stiff_rim_on_damped_bolts_tends_to_the_rigid_ring_with_their_equivalent():
    """A stiffer and stiffer rim on 6 damped bolts: the ring's shaken response (1 ms) approaches the
    rigid ring's on the bolts' rigid-ring equivalent, stiffness S (k_r + k_t) / 2, S k_t R^2 / r_br^2
    and dampers S (c_r + c_t) / 2 [N s/m], S c_t R^2 [N m s/rad] (given here as the [ring] damping
    ratios they make); the rigid ring without the dampers' equivalent is far off (the dampers make
    1.15 of the x response's scale, 1.4 % of the rotation's).  The rotation's error falls like 1/E
    (400x -> 4000x steel: 1.38e-4 -> 1.39e-5); the translation's reaches 1/E only past 400x
    (5.6e-2 -> 7.4e-3; the same without any damper, 6.8e-2 -> 9.0e-3: the undamped gear modes' phase
    drift with the rim, not the dampers), so only its last value is held."""
    c_rad, c_tan = 500.0, 6000.0
    base = bolted_doc(c_rad, c_tan, nodal_diameters=4)
    gs = load_gearset(base)
    data = elastic_ring_data(gs)
    r_br = gs.geometry.base_radius_m["ring"]
    k_t, k_u = data.rigid_equivalent_supports(r_br)
    c_t, c_u = data.rigid_equivalent_dampers()
    assert c_t == pytest.approx(0.5 * 6 * (c_rad + c_tan))
    assert c_u == pytest.approx(6 * c_tan * data.section.radius_m ** 2)
    ring = gs.members["ring"]
    rigid = copy.deepcopy(base)
    rigid["ring"]["model"] = "rigid"
    rigid["ring"].update(bearing_stiffness_N_per_m=k_t, torsional_stiffness_N_per_m=k_u)
    plain = copy.deepcopy(rigid)
    rigid["ring"]["bearing_damping_ratio"] = c_t / (2.0 * math.sqrt(k_t * ring.mass_kg))
    rigid["ring"]["torsional_damping_ratio"] = c_u / (2.0 * math.sqrt(k_u * r_br ** 2 * ring.inertia_kgm2))
    t = np.linspace(0.0, 1e-3, 401)
    ref = _ring_response(rigid, t)
    scale = np.abs(ref).max(axis=1)
    off = np.abs(_ring_response(plain, t) - ref).max(axis=1) / scale
    factors = (400.0, 4000.0)
    errors = []
    for factor in factors:
        d = copy.deepcopy(base)
        d["elastic_ring"]["youngs_modulus_Pa"] = 206e9 * factor
        errors.append(np.abs(_ring_response(d, t) - ref).max(axis=1) / scale)
    errors = np.array(errors)
    assert np.all(off > 0.01), off                          # the dampers matter
    assert np.all(errors[-1] < 0.01 * off), (errors, off)   # and the stiff rim has them
    ratio = errors[0, 1] / errors[1, 1] / (factors[1] / factors[0])
    assert 0.75 < ratio < 1.3, (errors, ratio)


@pytest.mark.parametrize("value", [-1.0, float("nan")])
@pytest.mark.parametrize("key", ["support_radial_damping_N_s_per_m", "support_tangential_damping_N_s_per_m"])
def test_bad_bolt_dampers_are_refused_naming_the_key(value, key):
    d = bolted_doc()
    d["elastic_ring"][key] = value
    with pytest.raises(ParameterError, match=key):
        load_gearset(d)


def _housing_balance(max_omega_h, soft=1.0):
    """(the run's power, its balance residual, the disturbance's energy): the bolts' dampers only (no
    housing, ring-modal or any other damper), 6 bolts on the six-coordinate housing's ring seat, the
    ring's and the housing's modes displaced, RK4, three mesh periods."""
    from .test_elastic_ring_housing import scaled
    from .test_housing_dynamics import coupled_housing
    return _struck_on_a_housing(scaled(coupled_housing(), soft), max_omega_h)


def _struck_on_a_housing(housing, max_omega_h):
    """(power record, its balance residual, the disturbance's energy [J]) of 6 damped bolts on
    ``housing`` with only the bolts' dampers, the ring's and the housing's modes displaced by 2 um
    (seeded), RK4, three mesh periods."""
    gs = load_gearset(bolted_doc(2000.0, 1500.0, nodal_diameters=4))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                          max_omega_h=max_omega_h, housing=housing,
                                          housing_damping_ratio=0.0, ring_damping_ratio=0.0), record=False)
    p, disturbance = ring_housing_disturbed_run(sim, [m.omega_rad_s for m in build_elastic_ring_model(gs).ring_modes])
    return p, balance_residual_J(p), disturbance


def test_energy_balance_with_bolt_dampers_on_the_housings_ring_seat():
    """On a flexible housing each bolt's damper acts on g' + e' - h' (h' the ring seat's rate at the
    bolt): the dissipation record has it whole (the lumped dampers against the seat, gmr_supports'
    and gmh_ring_bolts' cross terms), so with only the bolts' dampers the balance closes, RK4 at
    omega_max h = 1/8 and 1/16, the housing 10x softer than the tests' (its seat moves more), and
    most of the disturbance is dissipated.  Measured: 3.3e-6 -> 5.9e-7 of the disturbance; with
    gmh_ring_bolts' dissipation -2 c h' e' left out (tried by hand) 9.2e-6 -> 5.4e-6."""
    p1, r1, disturbance = _housing_balance(0.125, 0.1)
    p2, r2, _ = _housing_balance(0.0625, 0.1)
    assert p1["dissipated_J"] > 0.3 * disturbance, (p1, disturbance)
    assert abs(r2) < 2e-6 * disturbance and abs(r2) < abs(r1) / 2.0, (r1, r2, disturbance)


def test_energy_balance_with_bolt_dampers_on_per_bolt_seats():
    """Each bolt on its own seat (a 6-node flange, soft between its bolts: k_flange 1e6, k_frame 1e8
    N/m): the damper acts on g' + e' - h_b', h_b' the bolt's own housing end's rate, while the lumped
    dampers act against the ring's seat, the bolts' stiffness-weighted fit (gm_housing.h
    gmh_ring_bolt_seat_dampers writes the rest).  Only the bolts' dampers, the ring's and the flange's
    modes displaced, RK4 at omega_max h = 1/8 and 1/16: residual 4.6e-6, -3.9e-6 of the disturbance
    (undamped 9.4e-4 -> 4.5e-5: RK4 on the stiff undamped modes), most of it dissipated; leaving out
    one term by hand (the seat's rate in the housing's force, or -2 e' c h' of the dissipation) gives
    3.0e-4 and 9.8e-3."""
    from .test_elastic_ring_bolt_seats import flange_housing
    for moh in (0.125, 0.0625):
        p, residual, disturbance = _struck_on_a_housing(flange_housing(6, k_flange=1e6, k_frame=1e8), moh)
        assert p["dissipated_J"] > 0.3 * disturbance, (p, disturbance)
        assert abs(residual) < 3e-5 * disturbance, (moh, residual, disturbance)


def test_stiff_bolt_dampers_shorten_the_step_to_the_damping_rate_bound():
    """Dampers of 1e5 and 5e4 N s/m per bolt: the step is the damping-rate bound 0.7 / rho(M^-1 C)
    (gm_housing_build.h gmh_step_omega's, which the bolts' dampers now also call), C assembled here from
    the bolts' rows in the modal model's coordinates (rho = 2.23e6 1/s: 0.31 us; 4.9 us without them),
    and the run stays finite."""
    c = 1e5
    gs = load_gearset(bolted_doc(c, 0.5 * c, nodal_diameters=4))
    model = build_elastic_ring_model(gs)
    C = np.zeros_like(model.mass)
    for phi in model.ring.support_angles_rad:
        r, t = _bolt_rows(model, phi)
        C += c * np.outer(r, r) + 0.5 * c * np.outer(t, t)
    rate = max(abs(np.linalg.eigvals(np.linalg.solve(model.mass, C))))
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, ring_damping_ratio=0.0))
    plain = Simulator(load_gearset(bolted_doc(nodal_diameters=4)),
                      SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, ring_damping_ratio=0.0))
    assert plain.max_step_s > 5.0 * 0.7 / rate   # control: without them the step is far longer
    assert 0.98 * 0.7 / rate < sim.max_step_s <= 1.0001 * 0.7 / rate, (sim.max_step_s, 0.7 / rate)
    sim.run(0.5 * sim.mesh_period_s)
    assert np.isfinite(sim.rows()).all()


def test_spur_3d_on_damped_bolts_planar_columns_equal_the_planar_run():
    """In 3-D the in-plane bolts (and their dampers) are the planar kernel's: a spur set, stations
    symmetric, 6 bolts with dampers, from the same start the 3-D run's planar columns and ring block
    equal the planar run's (1e-10 of each column's scale), and the dampers change the run (control)."""
    from .test_elastic_ring_3d import start_from_planar
    from .test_elastic_ring_3d_bolts import bolted_doc as bolted3d_doc
    runs = {}
    for c in (0.0, 400.0):
        d = bolted3d_doc(0.0, support_radial_damping_N_s_per_m=c, support_tangential_damping_N_s_per_m=0.5 * c)
        gs = load_gearset(d)
        opts = dict(speed_rpm=1500.0, output_torque_Nm=200.0, integrator="verlet")
        s2 = Simulator(gs, SimulationOptions(**opts))
        s3 = Simulator(gs, SimulationOptions(three_d=True, **opts))
        start_from_planar(s2, s3, s2.model.n_ring_modes)
        state = s2.get_state()   # strike the ring's modes in both (the planar start's layout first)
        ne, nq = s2.model.n_ring_modes, s2.n_q
        kick = np.random.default_rng(4).normal(size=ne) * 1e-7
        state[1 + nq - ne:1 + nq] += kick
        s2.set_state(state)
        start_from_planar(s2, s3, ne)
        for sim in (s2, s3):
            sim.run(2 * sim.mesh_period_s)
        r2, r3 = s2.rows(), s3.rows()
        c2, c3, c3d = s2.ring_columns, s3.ring_columns, s3.three_d_columns
        for a, b in ((r2[:, :c2["q"]], r3[:, :c3d["q"]]), (r2[:, c2["q"]:], r3[:, c3["q"]:])):
            assert a.shape == b.shape
            scale = np.maximum(np.abs(a).max(axis=0), 1e-30)
            assert np.max(np.abs(b - a) / scale) < 1e-10
        runs[c] = r2[:, c2["q"]:c2["v"]]
    assert np.abs(runs[400.0] - runs[0.0]).max() > 1e-3 * np.abs(runs[0.0]).max()


@pytest.mark.parametrize("seats", ["one", "per_bolt"])
def test_energy_balance_with_bolt_dampers_under_the_3d_model_on_the_housing(seats):
    """The 3-D model (15 deg helix) on the housing's ring seat (the six-coordinate housing 10x softer
    than the tests') or on per-bolt seats (test_elastic_ring_housing3d's flange), its modes displaced,
    the ring's tilt and modes struck, only the bolts' dampers: the balance's residual falls like h^2
    from omega h = 1/4 to 1/8 (one seat 5.6e-5 -> 2.9e-6 of the disturbance, per-bolt 8.4e-5 ->
    1.5e-5), while they dissipate more than a third of the disturbance (17 and 5.6 times it, measured
    under the old law).  Changed with the line spring's partial face contact (docs/three-d-dynamics.md;
    the set is in partial contact at rest): the steps were 1/8 and 1/16 (old law: one seat 3.3e-4 ->
    7.8e-5); the distributed law's residual is 100 times smaller at 1/8 and from there sits at a floor
    of a few 1e-6 of the disturbance (1e-10 of the 63 J the shafts move: 5.0e-6 at 1/16, 1.5e-6 at
    1/32), so the pair moved up an octave."""
    from .dynamics_helpers import housing_disturbed_run
    from .test_elastic_ring_housing import scaled, smooth_waves
    from .test_elastic_ring_housing3d import HOUSINGS, ring3d_doc
    from .test_housing_dynamics import coupled_housing
    housing = (lambda: scaled(coupled_housing(), 0.1)) if seats == "one" else HOUSINGS["per_bolt"][1]
    d = undamped(smooth_waves(ring3d_doc(6, helix_deg=15.0, support_radial_damping_N_s_per_m=2000.0,
                                         support_tangential_damping_N_s_per_m=1500.0)))
    gs = load_gearset(d)
    residuals = []
    for moh in (0.25, 0.125):
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, integrator="rk4",
                                              three_d=True, max_omega_h=moh, housing=housing(),
                                              housing_damping_ratio=0.0, ring_damping_ratio=0.0), record=False)
        nqp, cr = 3 * (gs.planets + 3), sim.model.n_ring_modes

        def strike(state):
            state[1 + nqp + 3 * 1 + 1] += 1e-5                                   # the ring's theta_1
            state[1 + 2 * nqp + np.arange(cr)] += np.random.default_rng(3).normal(size=cr) * 1e-7

        p, disturbance = housing_disturbed_run(sim, periods=2, nudge=strike)
        assert p["dissipated_J"] > 0.3 * disturbance, (p, disturbance)
        residuals.append(abs(balance_residual_J(p)) / disturbance)
    assert residuals[1] < 2e-4 and residuals[0] / residuals[1] > 3.0, residuals
