"""A turning elastic ring out of its plane in the 3-D time domain (issue 25; docs/elastic-ring.md "A
turning ring out of its plane"): the out-of-plane modes' Coriolis and hoop-stress terms, computed in
Python from physics/ring_turning3d.py (the 3-D modal model's own, elastic_ring3d.turning_ring_matrices3d)
and carried by the gear-set text's elastic_ring.out_of_plane_turning line.

Truths: the coupled 3-D modal model at the ring's speed (the free vibration's forward and backward
waves of the 2-nodal-diameter out-of-plane bending pair); the modal model's matrices G, C themselves
(the kernel's modal accelerations at a turning ring differ from those at rest by exactly
-Omega^2 C q - Omega G q'); the energy balance -- the record, like the planar turning ring's, counts
the modes' energy in the ring's frame and leaves the turning terms unbooked, so its residual gains
exactly their work; a held ring, whose evaluation takes no turning term at all.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics import elastic_ring_oop as eo
from fmu_gearbox.physics.dynamics.cmodel import CModel
from fmu_gearbox.physics.elastic_ring3d import build_elastic_ring_model3d, elastic_ring_modes3d
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.ring_turning3d import turning_out_of_plane_terms

from .dynamics_helpers import energy_record
from .test_dynamics3d import undamped
from .test_elastic_ring_3d import ring3d_doc

RING_SPEED = 800.0   # rad/s: Omega^2 C / omega^2 = 3 % on the 2-nodal-diameter out-of-plane bending pair


def _star_doc(ring_planet_N_per_m: float = 1e6) -> dict:
    """Spur (its stations symmetric: the planes decouple), every damper off, constant meshes, a star
    arrangement (carrier fixed, the ring the output)."""
    d = undamped(ring3d_doc(0.0))
    d["errors"] = {}
    d["mesh"]["ring_planet"]["stiffness_N_per_m"] = ring_planet_N_per_m
    d["gearset"]["fixed_member"] = "carrier"
    return d


def _star(d: dict, ring_speed_rad_s: float, torque_Nm: float = 0.1, **options):
    gs = load_gearset(d)
    rpm = -ring_speed_rad_s * gs.teeth["ring"] / gs.teeth["sun"] * 60.0 / (2 * math.pi)   # the sun drives
    return gs, Simulator(gs, SimulationOptions(input_member="sun", speed_rpm=rpm, output_torque_Nm=torque_Nm,
                                               fixed_member="carrier", three_d=True, ring_out_of_plane=True,
                                               ring_damping_ratio=0.0, **options))


def _labels(modes):
    return [f"{m.n}{m.branch[0]}{m.orientation[0]}" for m in modes]


def _ring_speed(sim, rows):
    return rows[:, 1 + 3 * (sim.gearset.planets + 3) + 5]   # the planar v block's ring speed


def _python_terms(gs):
    """(modes, G, C) from ring_turning3d directly, with the in-plane section's mu I / A as the rotary
    inertia about the axial axis (the 3-D modal model's choice, written out here)."""
    data, oop, modes = eo.kept_modes(gs)
    sec = data.section
    j_rad = min(sec.mass_per_length_kg_per_m * sec.second_moment_m4 / sec.area_m2, oop.section.rotary_inertia_kg_m)
    G, C = turning_out_of_plane_terms(oop.section, modes, j_rad)
    return modes, G, C


# -- 1. the text -----------------------------------------------------------------------------------------

def test_the_text_carries_the_modal_models_out_of_plane_turning_terms():
    """elastic_ring.out_of_plane_turning unpacks to ring_turning3d's G and C on the kernel's modes
    (exactly), G skew and only between the orientations of one n, C symmetric within one."""
    gs = load_gearset(_star_doc())
    modes, G, C = _python_terms(gs)
    assert np.abs(G).max() > 0 and np.abs(C).max() > 0
    line = next(x for x in eo.out_of_plane_lines(gs, 0.0) if x.startswith(eo.TURNING_KEY + " "))
    v = np.array([float(x) for x in line.split()[1:]]).reshape(len(modes), eo.TURN)
    g, c = np.zeros_like(G), np.zeros_like(C)
    for a, row in enumerate(v):
        m = modes[a]
        assert (row[0], row[1], row[2]) == (m.n, float(m.orientation == "sin"), m.omega_rad_s)
        for coef, b in zip(row[3:5], row[5:7]):
            g[a, int(b)] += coef
        for coef, b in zip(row[7:9], row[9:11]):
            c[a, int(b)] += coef
    np.testing.assert_array_equal(g, G)
    np.testing.assert_array_equal(c, C)
    np.testing.assert_allclose(G, -G.T, atol=1e-15 * np.abs(G).max())
    np.testing.assert_allclose(C, C.T, atol=1e-15 * np.abs(C).max())
    same_n = np.equal.outer([m.n for m in modes], [m.n for m in modes])
    same_or = np.equal.outer([m.orientation for m in modes], [m.orientation for m in modes])
    assert not G[~same_n | same_or].any() and not C[~same_n | ~same_or].any()


def _without_turning_line(monkeypatch):
    original = eo.out_of_plane_lines
    monkeypatch.setattr(eo, "out_of_plane_lines",
                        lambda *a, **k: [x for x in original(*a, **k) if not x.startswith(eo.TURNING_KEY + " ")])


def _with_turning_values(monkeypatch, change):
    original = eo.out_of_plane_lines

    def lines(*a, **k):
        out = []
        for x in original(*a, **k):
            if x.startswith(eo.TURNING_KEY + " "):
                x = " ".join(change(x.split()))
            out.append(x)
        return out
    monkeypatch.setattr(eo, "out_of_plane_lines", lines)


@pytest.mark.parametrize("change, message", [
    # mode 3 (2-nodal-diameter bending, cos)'s first G partner made entry 0 (the n = 0 twist)
    (lambda v: v[:1 + eo.TURN * 3 + 5] + ["0.0"] + v[1 + eo.TURN * 3 + 6:],
     "out_of_plane_turning: entry 3 couples to entry 0, which is not a mode of its nodal diameter"),
    (lambda v: v[:1 + eo.TURN * 3] + v[1 + eo.TURN * 4:], r"out-of-plane mode 3 \(n = 2.* has no entry"),
    (lambda v: v[:-1], "out_of_plane_turning: needs 11 values per out-of-plane mode"),
    (lambda v: v[:-1] + ["nan"], "out_of_plane_turning: entry 14 has a non-finite value")])
def test_the_c_model_refuses_a_turning_line_that_is_not_the_modes(monkeypatch, change, message):
    _with_turning_values(monkeypatch, change)
    with pytest.raises(ParameterError, match=message):
        _star(_star_doc(), RING_SPEED)


def test_a_mode_left_out_of_the_modes_line_takes_its_couplings_with_it(monkeypatch):
    """An FMU's ring.mode_cutoff_hz leaves modes out of the modes line but not of the turning line
    (gearbox_fmu.c): the kernel then runs G and C restricted to the kept modes, which is what the
    Simulator writes for the same cutoff -- here the same rows, bit for bit, at a turning ring."""
    cutoff = 5000.0
    gs = load_gearset(_star_doc())
    kept = eo.mode_labels(gs, cutoff_hz=cutoff)
    assert 0 < len(kept) < len(eo.mode_labels(gs))
    _, cut = _star(_star_doc(), RING_SPEED, ring_cutoff_hz=cutoff)
    cut.run(0.0005)
    original = eo.turning_values

    def all_modes(data, oop, modes):   # the FMU's text: every mode's entry, the modes line cut
        return original(data, oop, eo.kept_modes(gs)[2])
    monkeypatch.setattr(eo, "turning_values", all_modes)
    _, fmu_like = _star(_star_doc(), RING_SPEED, ring_cutoff_hz=cutoff)
    fmu_like.run(0.0005)
    assert np.array_equal(cut.rows(), fmu_like.rows())


# -- 2. a held ring --------------------------------------------------------------------------------------

def test_a_held_ring_runs_as_without_the_turning_line(monkeypatch):
    """The ring the fixed member: its modal accelerations at a ring velocity of 800 rad/s equal those at
    rest bit for bit, and its rows are those of the text without the turning line, bit for bit."""
    d = _star_doc(5e8)
    d["gearset"]["fixed_member"] = "ring"
    d["errors"] = {"planet_pin": {"tangential_um": [15.0, 0.0, 0.0]}}
    gs = load_gearset(d)
    opts = SimulationOptions(input_member="sun", speed_rpm=1000.0, output_torque_Nm=50.0, three_d=True,
                             ring_out_of_plane=True, ring_damping_ratio=0.0)
    sim = Simulator(gs, opts)
    nq = sim.n_q
    state = sim.get_state()
    rng = np.random.default_rng(4)
    nr = sim.model.n_ring_modes
    state[1 + nq - nr:1 + nq] += rng.normal(size=nr) * 1e-8
    state[1 + 2 * nq - nr:1 + 2 * nq] += rng.normal(size=nr) * 1e-5
    cc = sim.ring_columns

    def accelerations(ring_speed):
        s = state.copy()
        s[1 + nq + 5] = ring_speed
        sim.set_state(s)
        return np.array(sim.last_row()[cc["a"]:cc["a"] + nr])

    assert np.array_equal(accelerations(0.0), accelerations(RING_SPEED))
    sim.set_state(state)
    sim.run(0.001)
    with_line = sim.rows()
    _without_turning_line(monkeypatch)
    plain = Simulator(gs, opts)
    plain.set_state(state)
    plain.run(0.001)
    assert np.array_equal(with_line, plain.rows())


# -- 3. the kernel at a turning ring ---------------------------------------------------------------------

def test_the_kernels_out_of_plane_turning_terms_are_the_python_ones():
    """At a random modal state the out-of-plane modes' accelerations at Omega = 800 rad/s less those at
    rest are -Omega^2 C q - Omega G q' of ring_turning3d (1e-12 of their largest): no damper, constant
    meshes, so nothing else in their equations depends on the ring's speed."""
    gs, sim = _star(_star_doc(5e8), RING_SPEED)
    modes, G, C = _python_terms(gs)
    no, nq, nr = len(modes), sim.n_q, sim.model.n_ring_modes
    rng = np.random.default_rng(3)
    qo, vo = rng.normal(size=no) * 1e-7, rng.normal(size=no) * 1e-4
    state = sim.get_state()
    state[1 + nq - no:1 + nq] = qo
    state[1 + 2 * nq - no:1 + 2 * nq] = vo
    cc = sim.ring_columns

    def accelerations(ring_speed):
        s = state.copy()
        s[1 + nq + 5] = ring_speed
        sim.set_state(s)
        return np.array(sim.last_row()[cc["a"] + nr - no:cc["a"] + nr])

    got = accelerations(RING_SPEED) - accelerations(0.0)
    expected = -RING_SPEED ** 2 * C @ qo - RING_SPEED * G @ vo
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_free_vibration_of_the_turning_ring_out_of_its_plane_is_the_modal_models(sign):
    """The 2-nodal-diameter out-of-plane bending pair struck, undamped, the ring turning at +-800 rad/s
    (soft ring meshes: the ring nearly free), 0.1 s: the spectrum of q_cos + i q_sin separates the wave
    travelling towards +theta (positive frequencies) from the other; each peak is the coupled 3-D modal
    model's at the ring's recorded speed (elastic_ring_modes3d, ring family "2-nodal-diameter
    out-of-plane bending") within a quarter of the run's resolution 1 / T (2.5 Hz), the one travelling
    with the rotation the lower.  The terms move the pair by 9 and 32 Hz from rest, so a kernel without
    them, or with a sign slip in G, fails."""
    gs, sim = _star(_star_doc(), sign * RING_SPEED)
    modes, _, _ = _python_terms(gs)
    labels = _labels(modes)
    ic, is_ = labels.index("2bc"), labels.index("2bs")
    no, nq, nr = len(modes), sim.n_q, sim.model.n_ring_modes
    state = sim.get_state()
    state[1 + nq - no + ic] += 1e-7
    state[1 + nq - no + is_] += 0.3e-7
    sim.set_state(state)
    duration = 0.1
    sim.run(duration, chunk_s=duration / 10)
    rows = sim.rows()
    omega = float(np.mean(_ring_speed(sim, rows)))
    assert omega == pytest.approx(sign * RING_SPEED, rel=1e-5)
    col = sim.ring_columns["q"] + nr - no
    t = rows[:, 0]
    z = rows[:, col + ic] + 1j * rows[:, col + is_]
    z = (z - z.mean()) * np.hanning(len(z))
    spec = np.abs(np.fft.fft(z, 16 * len(z)))
    freq = np.fft.fftfreq(16 * len(z), float(np.mean(np.diff(t))))
    resolution = 1.0 / (t[-1] - t[0])

    def peak(direction):
        k = int(np.argmax(np.where((np.sign(freq) == direction) & (np.abs(freq) > 100.0), spec, 0.0)))
        return abs(freq[k])

    model = build_elastic_ring_model3d(gs)
    family = "2-nodal-diameter out-of-plane bending"
    low, high = sorted(m.frequency_hz for m in elastic_ring_modes3d(model, 0.0, omega) if m.ring_family == family)
    rest = [m.frequency_hz for m in elastic_ring_modes3d(model) if m.ring_family == family]
    assert len(rest) == 1 and min(low - rest[0], high - rest[0]) > 3 * resolution / 4   # the terms matter
    plus, minus = peak(1.0), peak(-1.0)
    with_rotation, against = (plus, minus) if omega > 0 else (minus, plus)
    assert abs(with_rotation - low) < 0.25 * resolution, (with_rotation, low)
    assert abs(against - high) < 0.25 * resolution, (against, high)


def test_the_energy_record_leaves_exactly_the_turning_terms_work_unbooked(monkeypatch):
    """As for the planar turning ring, the record counts the modes' energy in the ring's frame and
    books no turning term: spur (the planes decouple), the ring at 800 rad/s, the out-of-plane bending
    pair struck, RK4 at omega h = 0.1, 2 ms.  The record's residual less that of the same run from the
    text without the turning line (the in-plane ring's own unbooked terms are the same in both) is the
    work of -Omega^2 C q - Omega G q' on the recorded out-of-plane rates (trapezoid over the rows) to
    2 % of its largest (measured 0.4 %); that work is 2.7 % of the disturbance's energy.
    Changed with the line spring's partial face contact (docs/three-d-dynamics.md): at 0.1 N m (0.6 N
    a flank) the ring's out-of-plane tilts put the flanks in partial face contact, where the flank force
    depends on the face tilt, so the planes no longer decouple and the two runs' in-plane terms part
    (by 3e-5 J, 2000 times the turning work); at 10 N m (59 N a flank, in full face contact
    throughout) they decouple again, as the test needs."""

    def run():
        gs, sim = _star(_star_doc(5e8), RING_SPEED, torque_Nm=10.0, integrator="rk4", max_omega_h=0.1)
        modes, G, C = _python_terms(gs)
        no, nq, nr = len(modes), sim.n_q, sim.model.n_ring_modes
        labels = _labels(modes)
        kick = np.zeros(no)
        kick[labels.index("2bc")], kick[labels.index("2bs")] = 1e-7, 0.6e-7
        state = sim.get_state()
        state[1 + nq - no:1 + nq] += kick
        sim.set_state(state)
        sim.run(0.002, chunk_s=0.001)
        rows = sim.rows()
        t, energy, w_ext, w_diss = energy_record(rows, sim._offsets["scalars"])
        c = sim.ring_columns
        q, v = rows[:, c["q"] + nr - no:c["q"] + nr], rows[:, c["v"] + nr - no:c["v"] + nr]
        om = _ring_speed(sim, rows)[:, None]
        power = np.einsum("ij,ij->i", v, -om ** 2 * (q @ C.T) - om * (v @ G.T))
        work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
        disturbance = 0.5 * np.sum((np.array([m.omega_rad_s for m in modes]) * kick) ** 2)
        return energy - energy[0] - (w_ext - w_diss), work, disturbance

    turning, work, disturbance = run()
    _without_turning_line(monkeypatch)
    plain, _, _ = run()
    assert np.abs(work).max() > 0.01 * disturbance
    np.testing.assert_allclose(turning - plain, work, rtol=0, atol=0.02 * np.abs(work).max())
