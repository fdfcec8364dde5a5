"""Face-sliced meshes of the 3-D kernel ([three_d] face_slices = n, docs/three-d-dynamics.md "Face-
sliced meshes"): each flank n unilateral springs along the face.  Each test against an independent
truth: the line-spring law it reduces to in full contact, the closed forms of a linear load along the
face (ISO 6336-1's face-load factor, the triangular load of partial contact), body equilibrium,
the energy balance, mirror symmetry and the single-helix thrust of a double helix's loaded half."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator
from fmu_gearbox.physics.model3d import base_helix_angle_rad
from fmu_gearbox.physics.params import load_gearset

from .test_dynamics3d import three_d_doc

STIFF = {"tilting_stiffness_Nm_per_rad": 1e8}    # bearing stations that hold the bodies' tilts
K_MESH, FACE = 5e8, 20e-3                        # the test set's mesh stiffness [N/m], face width [m]


def _doc(slices, helix_deg=0.0, lead_um=0.0, stiff=True, hand="right", double=False, stiff_Nm_per_rad=None):
    body = ({"tilting_stiffness_Nm_per_rad": stiff_Nm_per_rad} if stiff_Nm_per_rad else STIFF) if stiff else {}
    d = three_d_doc(helix_deg=helix_deg, sun=body, ring=body, carrier=body, planet=body,
                    sun_planet={"lead_slope_error_um": lead_um}, ring_planet={"lead_slope_error_um": lead_um})
    d["three_d"].update(face_slices=slices, helix_hand=hand)
    if double:
        d["gearset"]["double_helical"] = True
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m]["model"] = "constant"
    return d


def _sim(d, torque=300.0, **options):
    return Simulator(load_gearset(d), SimulationOptions(speed_rpm=1.0, output_torque_Nm=torque, three_d=True,
                                                        **options))


# -- 1. full contact: the line spring and its tilting spring ----------------------------------------

def test_in_full_contact_the_slices_are_the_line_and_tilting_springs():
    """While every slice touches, n slices give the line spring's force and the tilting spring's
    moment: the slice offsets are the face's midpoints stretched by (1 - 1/n^2)^(-1/2) so that
    sum k_i s_i^2 = k b^2 / 12 (unstretched, 1/n^2 low: 25 % at n = 2), equal to round-off at every n,
    statically (a lead error, full contact) and along a helical run.  The face-load factor is the
    peak slice's: the end slice at the stretched offset (b/2)(1 - 1/n)(1 - 1/n^2)^(-1/2), so
    K_n - 1 = (K - 1) sqrt((n - 1) / (n + 1)) with ISO 6336-1's K - 1 = F_beta_y c_gamma / (2 F_m / b):
    converging as 1/n to the continuous law."""
    held = 1e13   # N m/rad: no tilt of the bodies (a static test: the start only)
    ref = _sim(_doc(0, lead_um=2.0, stiff_Nm_per_rad=held)).outputs()
    f_m = ref["f_sun"][0]
    x = 2e-6 * (K_MESH / FACE) / (f_m / FACE)   # F_beta_y c_gamma / (F_m / b)
    assert x < 2.0                               # full contact
    for n in (2, 3, 8):
        out = _sim(_doc(n, lead_um=2.0, stiff_Nm_per_rad=held)).outputs()
        for key in ("f_sun", "f_ring", "tilting_moment_sun_planet_Nm", "tilting_moment_ring_planet_Nm"):
            np.testing.assert_allclose(out[key], ref[key], rtol=1e-9)
        np.testing.assert_allclose(out["face_load_factor_sun_planet"] - 1.0,
                                   0.5 * x * math.sqrt((n - 1) / (n + 1)), rtol=1e-6)
    # a helical run in full contact (stiff tilting supports, 20 deg, 1000 N m), rectangular waves
    # (Verlet's sub-steps at the switching instants, the rows' step-averaged forces): the same
    # trajectory and the same recorded flank forces
    rows = {}
    for n in (0, 8):
        d = _doc(n, helix_deg=20.0)
        for m in ("sun_planet", "ring_planet"):
            d["mesh"][m]["model"] = "rectangular"
        sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=1000.0, three_d=True))
        sim.run(2 * sim.mesh_period_s)
        r, o, c = sim.rows(), sim._offsets, sim.three_d_columns
        rows[n] = (r[:, c["q"]:c["v"]], r[:, o["forces"]:o["deflections"]], r[:, o["q"] + 3:o["v"]])
        assert np.max(sim.outputs()["face_load_factor_sun_planet"]) < 2.0   # every slice in contact
    for part in range(3):   # out-of-plane q, flank forces, planar q after the carrier's
        ref = rows[0][part]
        np.testing.assert_allclose(rows[8][part], ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))


# -- 2. partial contact: the triangular load ------------------------------------------------------

def test_partial_face_contact_carries_the_triangular_load():
    """A face slope g = F_beta_y / b (a lead error; the bodies' tilts held) beyond lift-off, the
    flanks' centre compression c set by turning the sun: the loaded length L = b/2 + c/g carries the
    flank force as a triangle, F = (k / b) g L^2 / 2 -- no longer the line spring's k c (the slices'
    force is positive with the centre out of contact) -- and the peak over the mean load is
    K_Hbeta = (k / b) g L / (F / b) = sqrt(2 F_beta_y c_gamma / (F / b)), ISO 6336-1's partial-contact
    case (c_gamma = k / b).  The slices' discretisation: F to O(1/n^2) (midpoint sums of a kinked
    load), K_Hbeta to O(1/n) (the peak slice sits half a slice in from the face's edge, its load
    short of the edge's by b / (2 n L) of it)."""
    f_beta = 30e-6
    g = f_beta / FACE
    errors = []
    for n in (8, 16, 64):
        sim = _sim(_doc(n, lead_um=f_beta * 1e6, stiff_Nm_per_rad=1e13))
        start = sim.get_state()
        r_s = sim.gearset.geometry.base_radius_m["sun"]
        c0 = sim.last_row()[sim._offsets["deflections"]]          # sun flank A of planet 1 (no backlash)
        worst = 0.0
        for c in (-0.3 * g * FACE / 2, 0.0, 0.4 * g * FACE / 2):
            state = start.copy()
            state[1 + 8] += (c - c0) / r_s                         # the sun's angle: every sun flank by c - c0
            sim.set_state(state)
            row = sim.last_row()
            assert row[sim._offsets["deflections"]] == pytest.approx(c, abs=1e-6 * g * FACE)
            out = sim.outputs()
            force = out["f_sun"][0]
            length = FACE / 2 + c / g
            assert force == pytest.approx(K_MESH / FACE * g * length ** 2 / 2, rel=3.0 / n ** 2)
            assert abs(force - K_MESH * c) > 0.1 * force                            # not the line spring
            expect = math.sqrt(2.0 * f_beta * (K_MESH / FACE) / (force / FACE))
            khb = out["face_load_factor_sun_planet"][0]
            assert khb > 2.0
            # the peak slice half a slice (b / 2n) in from the edge: short of the peak by b / (2 n L)
            assert abs(khb / expect - 1.0) < 1.5 * FACE / (2 * n * length)
            worst = max(worst, abs(khb / expect - 1.0))
        errors.append(worst)
    assert errors[2] < errors[0] / 4                                                 # converging with n


# -- 3. energy ------------------------------------------------------------------------------------

def _cumtrapz(y, t):
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])


def _energy_closure(slices, max_omega_h):
    """A 20 deg single helix at 200 N m started with 1e-4 rad tilts (docs: today's law misses the
    balance by 65-120 % of the dissipated work here: its tilting springs are dropped with their
    energy as flanks open): max |E - E_0 - (W_ext - W_diss)| over 4 ms, and W_diss, on the record
    alone (its external power counts the rotor equations' circulatory work e_b (theta_1 theta_2' -
    theta_2 theta_1'), e_b = I_p W' - I_d w', which has no potential: docs "Energy").  Mesh dampers
    off: a slice closing with a damper force jumps (the line spring's flank does too), which would
    cut the integrator's order to one."""
    d = three_d_doc(helix_deg=20.0)
    d["three_d"]["face_slices"] = slices
    for m in ("sun_planet", "ring_planet"):
        d["mesh"][m].update(model="constant", damping_ratio=0.0)
    gs = load_gearset(d)
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.05, output_torque_Nm=200.0, three_d=True, integrator="rk4",
                                          max_omega_h=max_omega_h))
    state = sim.get_state()
    nq = sim.model.n_q
    rng = np.random.default_rng(11)
    state[1 + nq // 2:1 + nq] += rng.normal(size=nq // 2) * np.tile([1e-6, 1e-4, 1e-4], nq // 6)
    sim.set_state(state)
    sim.run(0.004, chunk_s=0.004)
    r = sim.rows()
    t, o, s = r[:, 0], sim._offsets, sim._offsets["scalars"]
    ke, pe, p_ext, p_diss = r[:, s + 3], r[:, s + 4], r[:, s + 5], r[:, s + 6]
    w_diss = _cumtrapz(p_diss, t)
    closure = ke + pe - ke[0] - pe[0] - (_cumtrapz(p_ext, t) - w_diss)
    flanks = r[:, o["forces"]:o["forces"] + 12]
    return np.max(np.abs(closure)), w_diss[-1], flanks


def test_the_sliced_energy_balance_closes_through_contact_loss():
    """The slices' balance closes to the integrator's order: the closure falls about as h^2 (kinks at
    each slice's lift-off), and is below 2e-4 of the dissipated work at the coarser step (8e-5
    measured).  Changed with the line spring's partial face contact (docs/three-d-dynamics.md): the
    line spring was the control that missed (0.83 of the dissipated work: its contact-gated tilting
    spring dropped its energy as flanks opened); its distributed law, the slices' n -> infinity limit,
    now closes as well (8.4e-5 measured), below the same bound."""
    line, w_line, _ = _energy_closure(0, 0.5)
    assert w_line > 1e-3 and line < 2e-4 * w_line
    coarse, w_diss, flanks = _energy_closure(8, 0.5)
    fine, _, _ = _energy_closure(8, 0.25)
    assert w_diss > 1e-3                                 # J: the disturbance is worked off (a real test)
    assert coarse < 2e-4 * w_diss                        # 8e-5 measured
    assert coarse / fine > 3.0                           # ~h^2 (4 for exactly second order)
    # partial contact did happen: some slices opened (the face-load factor says it below; here the
    # flank forces swing by most of their mean) while no flank opened whole
    assert np.min(flanks[:, :3]) > 0.0 and np.ptp(flanks[:, 0]) > 0.3 * np.mean(flanks[:, 0])


# -- 4. mirror symmetry ---------------------------------------------------------------------------

def test_a_mirrored_helix_gives_mirrored_axial_forces_and_moments():
    """The set mirrored through its mid-plane (the other hand; the lead error, a tilt about an
    in-plane axis, changes sign with it): axial mesh forces and tilting moments change sign, mesh
    forces and face-load factors stay -- in partial contact, along a run."""
    outs = {}
    for hand, lead in (("right", 20.0), ("left", -20.0)):
        sim = Simulator(load_gearset(_doc(8, helix_deg=20.0, lead_um=lead, stiff=False, hand=hand)),
                        SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True))
        sim.run(3 * sim.mesh_period_s)
        outs[hand] = sim.outputs()
    a, b = outs["right"], outs["left"]
    assert np.max(a["face_load_factor_sun_planet"]) > 2.0                        # partial contact
    scale = np.max(np.abs(a["axial_force_sun_planet_N"]))
    for key in ("axial_force_sun_planet_N", "axial_force_ring_planet_N"):
        np.testing.assert_allclose(b[key], -a[key], rtol=0, atol=1e-9 * scale)
    m_scale = np.max(np.abs(a["tilting_moment_sun_planet_Nm"]))
    for key in ("tilting_moment_sun_planet_Nm", "tilting_moment_ring_planet_Nm"):
        np.testing.assert_allclose(b[key], -a[key], rtol=0, atol=1e-9 * m_scale)
    for key in ("f_sun", "f_ring", "face_load_factor_sun_planet", "face_load_factor_ring_planet"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-9)


# -- 5. double helix ------------------------------------------------------------------------------

def test_a_double_helix_with_one_half_lifted_carries_the_load_on_the_other():
    """A double helix whose sun is pushed along the axis by 3 c / tan(beta_b) (c the flanks'
    compression at the start): one helix's compression rises to 4 c, the other's falls to -2 c.  The
    slices lift the second off: the flank carries (k/2) 4 c = 2 k c on the first helix alone, with
    that single helix's thrust F tan(beta_b) on the planet (and per helix a uniform load: K_Hbeta 1).
    Changed with the line spring's partial face contact (docs/three-d-dynamics.md): the line spring
    (face_slices = 0) used to keep the flank at k c, the lifted half pulling; each half is now a
    distributed law over its own half face, so it lifts the second half off as the slices do and
    carries the same 2 k c (a uniform load per helix: the slices are then exact)."""
    got = {}
    for n in (0, 8):
        sim = _sim(_doc(n, helix_deg=20.0, double=True))
        tan_b = math.tan(base_helix_angle_rad(sim.gearset))
        c = sim.outputs()["f_sun"][0] / K_MESH          # the start: full contact, the linear law
        state = sim.get_state()
        sun_z = 1 + sim.model.n_q // 2 + 3 * 2
        state[sun_z] += 3.0 * c / tan_b
        sim.set_state(state)
        got[n] = sim.outputs(), c, tan_b
    out, c, tan_b = got[8]
    np.testing.assert_allclose(out["f_sun"], 2.0 * K_MESH * c, rtol=1e-6)
    np.testing.assert_allclose(np.abs(out["axial_force_sun_planet_N"]), 2.0 * K_MESH * c * tan_b, rtol=1e-6)
    np.testing.assert_allclose(out["face_load_factor_sun_planet"], 1.0, rtol=1e-6)
    np.testing.assert_allclose(out["f_ring"], got[0][0]["f_ring"], rtol=1e-9)   # the ring meshes see no sun shift
    line = got[0][0]
    np.testing.assert_allclose(line["f_sun"], 2.0 * K_MESH * c, rtol=1e-6)
    np.testing.assert_allclose(np.abs(line["axial_force_sun_planet_N"]), 2.0 * K_MESH * c * tan_b, rtol=1e-6)


# -- input ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("change, words", [
    ({"face_slices": 1}, "[three_d] face_slices = 1"),
    ({"face_slices": 65}, "face_slices"),
    ({"face_slices": 8, "sun_planet": {"tilting_stiffness_Nm_per_rad": 1e4}},
     "[three_d.sun_planet] tilting_stiffness_Nm_per_rad: not with [three_d] face_slices"),
])
def test_bad_face_slices_are_refused_naming_the_key(change, words):
    d = three_d_doc()
    d["three_d"].update(change)
    with pytest.raises(ParameterError) as e:
        Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True))
    assert words in str(e.value)


def test_the_elastic_ring_instance_takes_the_slices_too():
    """The 3-D model with the elastic ring (its own kernel instance, slices tested at run time): in
    full contact 8 slices follow the line-spring run to round-off; with the bodies free to tilt (the
    helical meshes then in partial face contact) they do not."""
    from .test_elastic_ring_3d import ring3d_doc

    rows = {}
    for n in (0, 8):
        for held in (True, False):
            d = ring3d_doc(15.0)
            if held:
                for b in ("sun", "ring", "carrier", "planet"):
                    d["three_d"].setdefault(b, {}).update(STIFF)
            d["three_d"]["face_slices"] = n
            sim = Simulator(load_gearset(d), SimulationOptions(speed_rpm=1000.0, output_torque_Nm=500.0,
                                                               three_d=True))
            sim.run(2 * sim.mesh_period_s)
            r, o, c = sim.rows(), sim._offsets, sim.three_d_columns
            rows[n, held] = (r[:, o["q"]:o["v"]], r[:, c["q"]:c["v"]])   # planar and out-of-plane q
            if n == 8:
                assert (np.max(sim.outputs()["face_load_factor_ring_planet"]) < 2.0) == held
    for part in (0, 1):
        ref = rows[0, True][part]
        np.testing.assert_allclose(rows[8, True][part], ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))
    free = rows[0, False][1]
    assert np.max(np.abs(rows[8, False][1] - free)) > 1e-3 * np.max(np.abs(free))
