"""The elastic ring's bolts damped out of their plane: [elastic_ring] support_axial_damping_N_s_per_m and
support_tilting_damping_Nm_s_per_rad (docs/elastic-ring.md "Bolt dampers", "Out of plane and in the 3-D
modal model").  In the 3-D modal model (physics/elastic_ring3d.py) each bolt's axial damper acts on the
rate of the axial deflection its spring sees and its tilting damper on the rate of the section's twist:
the model's damping matrix, and damped_modes3d's complex eigenvalues.  Independent truths: the
perturbation of a lightly damped mode (Rayleigh, zeta = phi^T C phi / (2 omega phi^T M phi)) with
phi^T C phi summed in the test from the undamped mode's axial deflection and twist at each bolt (the
ring body's rigid motion there and the free out-of-plane modes' own axial and twist functions, not the
model's matrix); the rigid ring's equivalent in closed form (sum of sin^2 over S equal spacings = S / 2);
zero dampers are the undamped model.

In the 3-D time domain (csrc/model/gm_ring_oop.h gmo_bolt_dampers, with and without the out-of-plane
modes): the energy record balances with their dissipation (its residual falling as h^2), a dominant
out-of-plane mode decays at the rate of damped_modes3d's eigenvalue (the other model), each bolt's
damper share is c times the finite-difference rate of its recorded deflection (kinematics), the
ring's recorded axial support force carries the rigid share -S c_ax z', and zero dampers leave the
text and the run as they were, to the bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from fmu_gearbox.errors import ParameterError, SimulationError
from fmu_gearbox.physics import model3d as m3
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, damped_modes3d, elastic_ring_modes3d
from fmu_gearbox.physics.params import load_gearset

from .dynamics_helpers import energy_record
from .test_dynamics3d import undamped
from .test_elastic_ring_3d_bolts import bolted_doc

Z_HAT = np.array([0.0, 0.0, 1.0])
C_AX, C_TILT = 0.02, 1e-5   # per bolt [N s/m, N m s/rad]: light (zeta up to ~1e-5), so first order holds to 1e-6


def _model(helix_deg=15.0, supports=6, **ring):
    return build_elastic_ring_model3d(load_gearset(bolted_doc(helix_deg, supports=supports, **ring)))


def _undamped(model):
    """(omega [rad/s], mass-normalised shapes as columns) of the elastic modes, 0 Hz left out."""
    w2, vecs = scipy.linalg.eigh(model.stiffness, model.mass)
    keep = w2 > 1e-10 * w2.max()
    return np.sqrt(w2[keep]), vecs[:, keep]


def _bolt_rates_squared(model, shape, c_ax, c_tilt):
    """sum_b c_ax w_b^2 + c_tilt phi_b^2 of one shape: w_b the axial deflection of the neutral axis at
    bolt b (the ring body's rigid motion at R e_r(phi_b), the mid-plane, plus each free out-of-plane
    mode's own axial(phi_b)), phi_b the twist about e_t (the rigid tilt's e_t component plus twist(phi_b))."""
    gs = model.lumped.gearset
    kin = m3.kinematics3d(gs, model.lumped)
    ring = m3.body_of("ring")
    R = model.ring.section.radius_m
    lumped, oop = shape[:model.n_lumped], shape[model.out_of_plane_slice]
    total = 0.0
    for phi in model.ring.support_angles_rad:
        e_r = np.array([math.cos(phi), math.sin(phi), 0.0])
        e_t = np.array([-math.sin(phi), math.cos(phi), 0.0])
        w = Z_HAT @ kin.displacement(ring, R * e_r) @ lumped
        w += sum(float(m.axial(phi)) * x for m, x in zip(model.out_of_plane_modes, oop))
        tw = e_t @ kin.rotation_of(ring) @ lumped
        tw += sum(float(m.twist(phi)) * x for m, x in zip(model.out_of_plane_modes, oop))
        total += c_ax * w * w + c_tilt * tw * tw
    return total


def _groups(omega, rel=1e-7):
    out = [[0]]
    for i in range(1, len(omega)):
        (out[-1].append(i) if omega[i] - omega[out[-1][0]] <= rel * omega[i] else out.append([i]))
    return out


# -- 1. zero dampers: the undamped model --------------------------------------------------------------------

def test_zero_dampers_are_the_undamped_model():
    """Keys given as 0 build the same matrices (bit for bit) as keys absent, no damping matrix, and the
    damped eigenproblem's frequencies are elastic_ring_modes3d's (1e-9) with zero damping (1e-9)."""
    plain = _model()
    zero = _model(support_axial_damping_N_s_per_m=0.0, support_tilting_damping_Nm_s_per_rad=0.0)
    assert zero.damping is None and plain.damping is None
    assert np.array_equal(zero.stiffness, plain.stiffness) and np.array_equal(zero.mass, plain.mass)
    modes = damped_modes3d(zero)
    ref = np.array([m.frequency_hz for m in elastic_ring_modes3d(plain) for _ in range(m.multiplicity)
                    if m.frequency_hz > 0.0])
    got = np.array([m.frequency_hz for m in modes])
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=1e-9)
    assert max(abs(m.damping_ratio) for m in modes) < 1e-9


# -- 2. the rigid ring's equivalent -------------------------------------------------------------------------

@pytest.mark.parametrize("supports", [3, 6, 8])
def test_the_rigid_rings_share_is_s_c_ax_axially_and_half_s_c_ax_r2_plus_c_tilt_in_tilt(supports):
    """On the ring body's own z and tilts the bolts' dampers sum to S c_ax and S (c_ax R^2 + c_tilt) / 2
    (sum of sin^2 phi_b over S equal spacings = S / 2, the cross sums 0): the rigid-ring equivalent
    OutOfPlaneRingData.rigid_equivalent_dampers states, and nothing in the plane."""
    model = _model(supports=supports, support_axial_damping_N_s_per_m=C_AX,
                   support_tilting_damping_Nm_s_per_rad=C_TILT)
    R = model.ring.section.radius_m
    ring = m3.body_of("ring")
    iz, i1, i2 = (m3.index3d(ring, d) for d in (3, 4, 5))
    C = model.damping
    c_tilt = supports * (C_AX * R * R + C_TILT) / 2.0
    assert C[iz, iz] == pytest.approx(supports * C_AX, rel=1e-12)
    assert C[i1, i1] == pytest.approx(c_tilt, rel=1e-12) and C[i2, i2] == pytest.approx(c_tilt, rel=1e-12)
    assert abs(C[i1, i2]) < 1e-12 * c_tilt and abs(C[iz, i1]) < 1e-12 * c_tilt
    assert model.out_of_plane.rigid_equivalent_dampers(supports) == pytest.approx((C[iz, iz], C[i1, i1]), rel=1e-12)
    in_plane = [m3.index3d(ring, d) for d in (0, 1, 2)]
    assert not C[np.ix_(in_plane, in_plane)].any()   # the in-plane dampers are 0 here


# -- 3. a lightly damped mode: the perturbation closed form ------------------------------------------------

@pytest.mark.parametrize("helix_deg", [15.0, 0.0])
def test_each_modes_damping_is_the_bolts_rayleigh_quotient(helix_deg):
    """Per undamped mode (mass-normalised) zeta = sum_b (c_ax w_b^2 + c_tilt phi_b^2) / (2 omega), w_b and
    phi_b its axial deflection and twist at bolt b summed in the test; a repeated mode's zetas are those
    of the 2 x 2 form over its pair.  Against damped_modes3d's complex eigenvalues (zeta = -Re/|lambda|):
    1e-6 of each zeta (the second-order error is of relative order (c / (omega_j - omega_k))^2) plus
    1e-6 of the largest.  A spur set: the out-of-plane modes are the only ones the dampers touch
    (the in-plane modes get zeta = 0), a 15 deg helix mixes the planes."""
    model = _model(helix_deg, support_axial_damping_N_s_per_m=C_AX, support_tilting_damping_Nm_s_per_rad=C_TILT)
    omega, shapes = _undamped(model)
    expected = np.empty(len(omega))
    for g in _groups(omega):
        w = float(np.mean(omega[g]))
        if len(g) == 1:
            expected[g[0]] = _bolt_rates_squared(model, shapes[:, g[0]], C_AX, C_TILT) / (2.0 * w)
            continue
        # the repeated mode's form phi_i^T C phi_j by polarisation of the test's quadratic sum
        q = lambda x: _bolt_rates_squared(model, x, C_AX, C_TILT)   # noqa: E731
        B = np.array([[(q(shapes[:, i] + shapes[:, j]) - q(shapes[:, i] - shapes[:, j])) / 4.0 for j in g] for i in g])
        expected[g] = np.sort(np.linalg.eigvalsh(B)) / (2.0 * w)
    damped = damped_modes3d(model)
    assert len(damped) == len(omega)
    got_w = np.array([abs(m.eigenvalue) for m in damped])
    np.testing.assert_allclose(got_w, omega, rtol=1e-8)
    got = np.array([m.damping_ratio for m in damped])
    scale = expected.max()
    assert 1e-7 < scale < 1e-4   # light, and not nothing
    for g in _groups(omega):
        np.testing.assert_allclose(np.sort(got[g]), np.sort(expected[g]), rtol=1e-6, atol=1e-6 * scale)
    out_dofs = list(model.lumped.out_of_plane_dofs) + list(range(model.n_dof)[model.out_of_plane_slice])
    oop = np.array([np.sum(shapes[out_dofs, i] ** 2) for i in range(len(omega))])
    if helix_deg == 0.0:   # spur: the planes decouple; the in-plane modes are not damped by these dampers
        assert np.all(np.abs(got[oop < 1e-20]) < 1e-6 * scale)
        assert (oop < 1e-20).any() and (oop > 1e-6).any()
    # a control: the model's own matrix gives the same quadratic form (not the test's truth: a cross-check)
    i = int(np.argmax(expected))
    assert shapes[:, i] @ model.damping @ shapes[:, i] == pytest.approx(2 * omega[i] * expected[i], rel=1e-9)


def test_twice_the_dampers_twice_the_damping_and_the_tilting_damper_counts():
    """Linear in c to first order: doubling both dampers doubles every zeta (1e-5); the tilting damper
    alone damps the modes that twist the section at the bolts (the control that c_tilt is used)."""
    base = _model(support_axial_damping_N_s_per_m=C_AX, support_tilting_damping_Nm_s_per_rad=C_TILT)
    double = _model(support_axial_damping_N_s_per_m=2 * C_AX, support_tilting_damping_Nm_s_per_rad=2 * C_TILT)
    z1 = np.array([m.damping_ratio for m in damped_modes3d(base)])
    z2 = np.array([m.damping_ratio for m in damped_modes3d(double)])
    np.testing.assert_allclose(z2, 2 * z1, rtol=1e-5, atol=1e-6 * z1.max())
    tilt_only = _model(support_tilting_damping_Nm_s_per_rad=C_TILT)
    zt = np.array([m.damping_ratio for m in damped_modes3d(tilt_only)])
    assert zt.max() > 1e-7 and zt.max() < z1.max()


# -- 4. bad input ----------------------------------------------------------------------

@pytest.mark.parametrize("key", ["support_axial_damping_N_s_per_m", "support_tilting_damping_Nm_s_per_rad"])
@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_negative_or_nan_dampers_are_refused_naming_the_key(key, value):
    with pytest.raises(ParameterError, match=key):
        load_gearset(bolted_doc(15.0, **{key: value}))


# -- 5. the 3-D time domain ----------------------------------------------------------------------------------

TD_C_AX, TD_C_TILT = 2e3, 2.0   # per bolt [N s/m, N m s/rad]: they take ~2/3 of a struck disturbance in 2 ms


def _td_doc(helix_deg=15.0, supports=6, c_ax=TD_C_AX, c_tilt=TD_C_TILT, held_members=False):
    d = undamped(bolted_doc(helix_deg, supports=supports, support_axial_damping_N_s_per_m=c_ax,
                            support_tilting_damping_Nm_s_per_rad=c_tilt))
    if held_members:   # no damper but the bolts' (the modal model's damping matrix has only them)
        for m in ("sun", "ring", "carrier"):
            d[m]["torsional_damping_ratio"] = 0.0
    return d


def _td_sim(gs, out_of_plane=True, **opts):
    base = dict(speed_rpm=1000.0, output_torque_Nm=200.0, three_d=True, ring_out_of_plane=out_of_plane,
                ring_damping_ratio=0.0)
    return Simulator(gs, SimulationOptions(**{**base, **opts}))


def _strike(sim, seed=5):
    """The ring's z, tilts and (with them) its out-of-plane modes displaced from the static start."""
    ne, n3, nq = sim.model.n_ring_modes, sim.model.n_out_of_plane, sim.n_q
    nqp = nq - n3 - ne
    state = sim.get_state()
    rng = np.random.default_rng(seed)
    state[1 + nqp + 3:1 + nqp + 6] += rng.normal(size=3) * [2e-7, 1e-5, 1e-5]
    no = ne - _in_plane_modes(sim)
    if no:
        state[1 + nq - no:1 + nq] += rng.normal(size=no) * 3e-8
    sim.set_state(state)


def _in_plane_modes(sim):
    from fmu_gearbox.physics.elastic_ring import elastic_ring_data, free_ring_modes

    return len(free_ring_modes(elastic_ring_data(sim.gearset).section, elastic_ring_data(sim.gearset).nodal_diameters))


def _energy(max_omega_h, out_of_plane, c_ax=TD_C_AX, c_tilt=TD_C_TILT):
    """(the record's largest residual, the work dissipated), each over the struck disturbance."""
    gs = load_gearset(_td_doc(12.0, supports=3, c_ax=c_ax, c_tilt=c_tilt))
    sim = _td_sim(gs, out_of_plane, max_omega_h=max_omega_h)
    o = sim._offsets["scalars"]
    e_static = sim.last_row()[o + 3:o + 5].sum()
    _strike(sim)
    sim.run(0.002, chunk_s=0.001)
    rows = sim.rows()
    t, energy, w_ext, w_diss = energy_record(rows, o)
    closure = energy - energy[0] - (w_ext - w_diss)
    scale = energy[0] - e_static
    return np.max(np.abs(closure)) / scale, w_diss[-1] / scale


@pytest.mark.parametrize("out_of_plane", [True, False])
def test_the_energy_record_balances_with_the_bolts_out_of_plane_dampers(out_of_plane):
    """12 deg helix on 3 bolts at 1000 rpm, every other damper off but the members' torsional ones, the
    ring's z, tilts (and its out-of-plane modes) struck: the work the bolts' dampers dissipate (about
    2/3 of the disturbance in 2 ms; the rest of the record's dissipation, without them, is < 10 %: 5.6 %
    measured without the modes from the line spring's partial-contact start, under 5 % before)
    equals the stored energy lost less the shaft work to the integrator's order: the residual falls as
    h^2 (ratio 4 within 25 % per halving of the step) and is < 1e-2 of the disturbance (measured at
omega h = 0.5: 6.2e-4 with the modes, whose dampers shorten the step 6 times, 3.3e-3 without).  With the
    out-of-plane modes the tilts' rates are the housing frame's while their kinetic energy is the
    carrier frame's: the dampers' turning share is external power (gmo_bolt_dampers)."""
    coarse, dissipated = _energy(0.5, out_of_plane)
    fine, _ = _energy(0.25, out_of_plane)
    _, undamped_dissipation = _energy(0.5, out_of_plane, 0.0, 0.0)
    assert dissipated > 0.5 and undamped_dissipation < 0.1, (dissipated, undamped_dissipation)
    assert coarse < 1e-2, coarse
    assert 3.0 < coarse / fine < 5.0, (coarse, fine)


def test_a_dominant_out_of_plane_mode_decays_at_the_damped_modal_models_rate():
    """3 deg helix at a crawl on 6 bolts (in full face contact at rest, the modal model's state: at 15 deg
    the helix's moments lift half the face), only the bolts' dampers (c_ax 100 N s/m, c_tilt 0.1 N m s/rad
    per bolt), the 2-nodal-diameter out-of-plane bending mode struck: its coordinate is fitted over the
    20 ms run (about 80 periods) as a sum of damped sinusoids, one per peak of its spectrum (decay rates
    and frequencies free, starting at 0 decay: the fit does not see the modal model).  The dominant
    component (4002.8 Hz; the model's 4002.0) decays at -Re(lambda) of damped_modes3d's eigenvalue
    nearest it (386.1 1/s; measured 396.1, +2.6 %: the run holds the members at their speed where the
    modal model leaves them free, as for the frequencies in test_elastic_ring_3d_bolts; a 10 ms run
    does not part it from its 2 kHz neighbour, +9 %) within 5 %; without the dampers the same fit gives
    < 1 1/s (0.05)."""
    from scipy.optimize import least_squares
    from scipy.signal import find_peaks

    from fmu_gearbox.physics.elastic_ring import elastic_ring_data
    from fmu_gearbox.physics.ring_out_of_plane import free_out_of_plane_modes, out_of_plane_ring_data

    def decay(c_ax, c_tilt):
        gs = load_gearset(_td_doc(3.0, c_ax=c_ax, c_tilt=c_tilt, held_members=True))
        sim = _td_sim(gs, speed_rpm=0.05)
        data = elastic_ring_data(gs)
        modes = free_out_of_plane_modes(out_of_plane_ring_data(gs, data).section, data.nodal_diameters)
        j = next(i for i, m in enumerate(modes) if (m.n, m.branch, m.orientation) == (2, "bending", "cos"))
        state = sim.get_state()
        state[1 + sim.n_q - len(modes) + j] += 1e-7
        sim.set_state(state)
        duration = 0.02
        sim.run(duration, chunk_s=duration / 4)
        rows = sim.rows()[::4]   # every 4th step: 19 us, 5 samples per period at 10 kHz
        t = rows[:, 0] - rows[0, 0]
        x = rows[:, sim.ring_columns["q"] + sim.model.n_ring_modes - len(modes) + j]
        x = (x - x[-len(x) // 4:].mean()) / np.abs(x).max()
        spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x)), 16 * len(x)))
        freq = np.fft.rfftfreq(16 * len(x), t[1] - t[0])
        peaks = freq[find_peaks(spectrum, height=0.05 * spectrum.max())[0]]

        def basis(p):
            cols = [np.ones_like(t)]
            for s, w in zip(p[::2], p[1::2]):
                cols += [np.exp(-s * t) * np.cos(w * t), np.exp(-s * t) * np.sin(w * t)]
            return np.array(cols).T

        def residual(p):
            A = basis(p)
            return A @ np.linalg.lstsq(A, x, rcond=None)[0] - x

        p0 = np.ravel([[0.0, 2.0 * np.pi * f] for f in peaks])
        fit = least_squares(residual, p0, x_scale=100.0, diff_step=1e-6)
        assert np.sqrt(np.mean(fit.fun ** 2)) < 0.1   # the sum of damped sinusoids holds the run
        k = int(np.argmin(np.abs(fit.x[1::2] - 2.0 * np.pi * 4002.0)))
        return gs, fit.x[2 * k], fit.x[2 * k + 1]

    gs, sigma, omega = decay(100.0, 0.1)
    lam = min((m.eigenvalue for m in damped_modes3d(_model_of(gs))), key=lambda z: abs(z.imag - omega))
    assert abs(lam.imag - omega) < 1e-3 * omega   # the same mode
    assert -lam.real > 100.0                      # damped, and by the bolts: zeta ~ 0.011
    assert sigma == pytest.approx(-lam.real, rel=0.05), (sigma, -lam.real)
    _, sigma0, _ = decay(0.0, 0.0)
    assert abs(sigma0) < 1.0, sigma0


def _model_of(gs):
    return build_elastic_ring_model3d(gs)


def _row_coordinates(sim, row):
    """The C model's q and v (planar, out-of-plane, ring modes) from one of the Simulator's rows."""
    o, c3, cr = sim._offsets, sim.three_d_columns, sim.ring_columns
    n3, ne = sim.model.n_out_of_plane, sim.model.n_ring_modes
    nqp = sim.n_q - n3 - ne
    q = np.r_[row[o["q"]:o["q"] + nqp], row[c3["q"]:c3["q"] + n3], row[cr["q"]:cr["q"] + ne]]
    v = np.r_[row[o["v"]:o["v"] + nqp], row[c3["v"]:c3["v"] + n3], row[cr["v"]:cr["v"] + ne]]
    return q, v


@pytest.mark.parametrize("out_of_plane", [True, False])
def test_the_damper_force_is_c_times_the_rate_of_the_recorded_deflection(out_of_plane):
    """15 deg helix on 6 bolts at 500 rpm (the carrier frame turning), the ring struck: with the
    out-of-plane modes each bolt's recorded load (cmodel.CModel.ring_bolt_out_of_plane: the kernel's
    gmo_bolt_ends) minus its spring part (the same without rates; = k times the recorded deflection,
    exactly) is c_ax, c_tilt times the central difference of the recorded axial deflection and twist
    over the rows (to 1e-2 of the share; measured 5.5e-4, 7.6e-4; the share is 4 % and 32 % of the load
    here).  And the ring's recorded axial support force (the bolts' rigid equivalent) carries the
    dampers' rigid share: plus S k_ax z it is -S c_ax times the central difference of z (1e-2; measured
    8e-8 with the modes, 1.4e-5 without; the share is 0.3 % of the force)."""
    from fmu_gearbox.physics.dynamics.three_d import rec3_labels

    from .test_elastic_ring_3d_bolts import K_AX, K_TILT

    gs = load_gearset(_td_doc(15.0))   # the ring's bearing_damping_ratio 0: no station damper on the equivalent
    sim = _td_sim(gs, out_of_plane, speed_rpm=500.0, output_torque_Nm=300.0)
    _strike(sim, seed=2)
    sim.run(5e-4, chunk_s=2.5e-4)
    rows = sim.rows()
    t = rows[:, 0]
    dt = (t[2:] - t[:-2])
    qv = [_row_coordinates(sim, r) for r in rows]
    if out_of_plane:
        ends = [sim.model.ring_bolt_out_of_plane(q, v) for q, v in qv]
        W = np.array([w for w, _ in ends])
        F = np.array([f for _, f in ends])
        springs = np.array([sim.model.ring_bolt_out_of_plane(q)[1] for q, _ in qv])
        np.testing.assert_array_equal(springs, W * [K_AX, K_TILT])
        share, rate = (F - springs)[1:-1], (W[2:] - W[:-2]) / dt[:, None, None]
        for k, c in ((0, TD_C_AX), (1, TD_C_TILT)):
            scale = np.abs(share[..., k]).max()
            assert scale > 1e-2 * np.abs(F[..., k]).max()
            assert np.abs(share[..., k] - c * rate[..., k]).max() < 1e-2 * scale, k
    else:
        with pytest.raises(SimulationError, match="out-of-plane modes"):
            sim.model.ring_bolt_out_of_plane(*qv[0])
    # the ring's recorded axial support force: the equivalent spring's and the dampers' rigid share
    n3, nqp = sim.model.n_out_of_plane, sim.n_q - sim.model.n_out_of_plane - sim.model.n_ring_modes
    z = np.array([q[nqp + 3] for q, _ in qv])
    record = rows[:, sim.three_d_columns["outputs"] + rec3_labels(gs.planets).index("axial_support_force_N.ring")]
    damper = (record + 6 * K_AX * z)[1:-1]
    want = -6 * TD_C_AX * (z[2:] - z[:-2]) / dt
    assert np.abs(want).max() > 1e-3 * np.abs(record).max()
    assert np.abs(damper - want).max() < 1e-2 * np.abs(want).max()


@pytest.mark.parametrize("out_of_plane", [True, False])
def test_zero_dampers_leave_the_text_and_the_run_bit_for_bit(out_of_plane):
    """Keys given as 0: the 3-D text is the text without them (no damper line; a damped one has it)
    and 200 steps' rows equal the keyless run's to the bit (benchmarks/fingerprint_runs_3d.py holds
    the runs against the library before the dampers)."""
    from fmu_gearbox.physics.dynamics.cdata import gearset_text
    from fmu_gearbox.physics.dynamics.elastic_ring_data import OOP_DAMPING_KEY

    plain = load_gearset(bolted_doc(15.0))
    zero = load_gearset(bolted_doc(15.0, support_axial_damping_N_s_per_m=0.0, support_tilting_damping_Nm_s_per_rad=0.0))
    damped = load_gearset(bolted_doc(15.0, support_tilting_damping_Nm_s_per_rad=TD_C_TILT))
    texts = [gearset_text(g, three_d=True, elastic_ring=True) for g in (plain, zero, damped)]
    assert texts[0] == texts[1] and OOP_DAMPING_KEY not in texts[0]
    assert f"{OOP_DAMPING_KEY} 0.0 {TD_C_TILT!r}\n" in texts[2]
    runs = []
    for g in (plain, zero):
        sim = _td_sim(g, out_of_plane, ring_damping_ratio=0.02)
        sim.run(200 * sim.max_step_s, chunk_s=100 * sim.max_step_s)
        runs.append(sim.rows())
    assert np.array_equal(runs[0], runs[1])


def test_the_c_model_refuses_a_negative_damper_in_the_text():
    """A text (an FMU may carry one from elsewhere) with a negative or non-finite bolt damper out of the
    plane: the C model's error names its line; the Simulator's own text is accepted."""
    from fmu_gearbox.physics.dynamics.cdata import gearset_text
    from fmu_gearbox.physics.dynamics.cmodel import CModel
    from fmu_gearbox.physics.dynamics.elastic_ring_data import OOP_DAMPING_KEY

    gs = load_gearset(bolted_doc(15.0))
    opts = SimulationOptions(speed_rpm=100.0, output_torque_Nm=300.0, three_d=True)
    text = gearset_text(gs, three_d=True, elastic_ring=True)
    CModel(text + f"{OOP_DAMPING_KEY} 5.0 0.01\n", opts)
    for bad in ("-1.0 0.0", "0.0 nan"):
        with pytest.raises(ParameterError, match=OOP_DAMPING_KEY):
            CModel(text + f"{OOP_DAMPING_KEY} {bad}\n", opts)
