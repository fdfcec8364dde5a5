"""The static start of face-sliced meshes ([three_d] face_slices, docs/three-d-dynamics.md "Static
start"; issue 22): the start solves the slices' own law (each slice a unilateral spring), not the line
spring's.  Checked against the closed form of one tilted mesh in partial face contact (the triangular
load along the face), against the dynamics (the start is a fixed point of the run; the line spring's
start under the slices falls into it), and against the line spring in full face contact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Inputs, Simulator
from fmu_gearbox.physics.params import load_gearset

from .test_dynamics3d_slices import FACE, K_MESH, _doc

NEWTON = "static_start.face_slices_newton_steps"


def _start(d, torque, speed_rpm=1.0):
    return Simulator(load_gearset(d), SimulationOptions(speed_rpm=speed_rpm, output_torque_Nm=torque, three_d=True))


def _centre_compression(flank_force, slope):
    """One flank in partial face contact under a face slope g (the bodies' tilts held): the loaded
    length L = b/2 + c/g carries F = (k / b) g L^2 / 2, so the centre compression is
    c = g (sqrt(2 F b / (k g)) - b/2); in full contact (F / k >= g b / 2) the line spring's F / k."""
    if flank_force / K_MESH >= slope * FACE / 2:
        return flank_force / K_MESH
    return slope * (math.sqrt(2.0 * flank_force * FACE / (K_MESH * slope)) - FACE / 2)


@pytest.mark.parametrize("n", [8, 64])
def test_partial_contact_start_carries_the_flank_force_as_a_triangle(n):
    """A 30 um lead error over the 20 mm face (the bodies' tilts held by 1e13 N m/rad): below
    F = k g b / 2 the flank is in partial face contact, and the start's centre compression is the
    triangle's c(F) for the flank force the torque sets (the same with either law: body equilibrium),
    sun and ring flanks alike; the line spring's start would sit at F / k, 0.3 to 0.6 of the face's
    reach g b / 2 away.  The slices' discretisation: F(c) to ~3/n^2 of itself (midpoint sums of a
    kinked load), so c to 3/n^2 of g b / 2."""
    slope = 30e-6 / FACE
    reach = slope * FACE / 2
    for torque in (100.0, 300.0):
        sim = _start(_doc(n, lead_um=30.0, stiff_Nm_per_rad=1e13), torque)
        assert sim.model.info[NEWTON] >= 1
        row, out = sim.last_row(), sim.outputs()
        for col, force in ((0, out["f_sun"][0]), (3, out["f_ring"][0])):   # planet 1's sun, ring flank A
            c = row[sim._offsets["deflections"] + col]
            expect = _centre_compression(force, slope)
            assert force / K_MESH < reach                                     # partial contact
            assert abs(c - expect) < 3.0 / n ** 2 * reach
            assert abs(force / K_MESH - expect) > 0.3 * reach                # not the line spring's


def _oop(sim, state):
    nq = sim.model.n_q
    return state[1 + nq // 2:1 + nq]   # the out-of-plane q (each body's z, theta_1, theta_2)


def test_partial_contact_start_is_a_fixed_point_and_the_line_springs_is_its_limit():
    """The doc's partial-contact set (20 deg single helix, 300 N m, the derived supports: the bodies
    tilt under the slices' moments): the sliced start's accelerations vanish against its elastic terms
    (omega_max^2 |q|), and over 10 mesh periods (constant mesh stiffness, so an equilibrium of the law
    is one of the run) the run stays at the start: a fixed point of the step, to round-off.

    Changed with the line spring's partial face contact (docs/three-d-dynamics.md "Partial face
    contact"): the line spring's start used to be the linear law's, no equilibrium here, and the run
    started from it fell into the sliced start.  The line spring's start now solves the distributed law,
    the slices' n -> infinity limit, so the two starts differ by the slices' discretisation alone: the
    gap falls about as 1/n^2 (midpoint sums of a kinked load) from n = 8 to n = 16."""
    opts = SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True)
    sim = Simulator(load_gearset(_doc(8, helix_deg=20.0, stiff=False)), opts)
    line = Simulator(load_gearset(_doc(0, helix_deg=20.0, stiff=False)), opts)
    finer = Simulator(load_gearset(_doc(16, helix_deg=20.0, stiff=False)), opts)
    assert sim.model.info[NEWTON] >= 1
    sliced, linear = sim.get_state().copy(), line.get_state().copy()
    gaps = [np.max(np.abs(_oop(sim, s.get_state()) - _oop(sim, linear))) for s in (sim, finer)]
    oop = _oop(sim, linear)
    tilt = max(np.max(np.abs(oop[1::3])), np.max(np.abs(oop[2::3])))   # the bodies' tilts [rad]
    assert gaps[0] < 0.05 * tilt and gaps[0] / gaps[1] > 3.0, (gaps, tilt)
    # the accelerations at the start: the planar and out-of-plane blocks of the row
    row, o, c3 = sim.last_row(), sim._offsets, sim.three_d_columns
    q = np.concatenate([row[o["q"]:o["v"]], row[c3["q"]:c3["v"]]])
    a = np.concatenate([row[o["a"]:o["forces"]], row[c3["a"]:c3["outputs"]]])
    scale = sim.highest_natural_frequency_rad_s ** 2 * np.max(np.abs(q))
    assert np.max(np.abs(a)) < 1e-9 * scale
    period = sim.mesh_period_s
    sim.set_state(sliced)
    path = []
    for _ in range(40):
        sim.advance(period / 4)
        path.append(_oop(sim, sim.get_state()).copy())
    assert np.max(np.abs(np.array(path) - _oop(sim, sliced))) < 1e-6 * gaps[0]


def test_first_call_settles_the_sliced_start_under_axial_gravity():
    """A model built before its inputs are known (an FMU's) re-solves its start at the first call
    under that call's base motion (docs "Static start"); with slices it re-solves with the slices' law:
    after a first call under g_z = -G the run stays put (10 mesh periods: a fixed point to 1e-6 of
    what gravity moved), where the line spring's re-solve restarts it from the line spring's
    equilibrium (checked by hand: with the line spring's re-solve the run then leaves the settled state by
    3.7e-3 rad, more than the 2.2e-3 rad between the two laws' tilts)."""
    opts = SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True, gravity_m_s2=(0.0, 0.0, 0.0))
    sim = Simulator(load_gearset(_doc(8, helix_deg=20.0, stiff=False)), opts)
    before = _oop(sim, sim.get_state()).copy()
    u = Inputs(gravity_m_s2=(0.0, 0.0, -9.80665))
    h = sim.max_step_s
    sim.advance(h, u)
    settled = _oop(sim, sim.get_state()).copy()
    moved = np.max(np.abs(settled - before))
    assert moved > 1e-7   # m: the bodies sink on their axial bearings (0.8 um measured)
    path = []
    for _ in range(40):
        sim.advance(sim.mesh_period_s / 4, u)
        path.append(_oop(sim, sim.get_state()).copy())
    assert np.max(np.abs(np.array(path) - settled)) < 1e-6 * moved


def test_full_contact_start_is_the_line_springs():
    """In full face contact (a 2 um lead error, tilts held) every slice touches at the line spring's
    start, where the two laws are the same equations: the sliced start is the line spring's (the
    slices sum to its force and moment to round-off), with no Newton step taken."""
    ref = _start(_doc(0, lead_um=2.0, stiff_Nm_per_rad=1e13), 300.0)
    q_ref = ref.get_state()[1:1 + ref.model.n_q]
    for n in (2, 3, 8):
        sim = _start(_doc(n, lead_um=2.0, stiff_Nm_per_rad=1e13), 300.0)
        assert NEWTON not in sim.model.info
        q = sim.get_state()[1:1 + sim.model.n_q]
        np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-12 * np.max(np.abs(q_ref)))
