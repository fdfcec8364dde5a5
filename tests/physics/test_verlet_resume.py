"""Verlet continues the previous call's step sequence -- stepped and smooth mesh-stiffness waves,
planar, 3-D, elastic ring, flexible housing -- and a call whose held inputs and state are those the
previous call closed with reuses its closing evaluation instead of repeating it (gm_kernel.c
verlet_cache): a run cut into many short calls is then the same run as one long call, bit for bit
(the reused values are the ones an evaluation gives: docs/three-d-dynamics.md, "Speed"; the clock of
a cut run, t + n h per call, may differ in its last bit, and the run summary's time integrals with
it).  The tail is used only from the state it was written with (gm_kernel.c tail_mark): a state set
from outside is a fresh run from that state.  The resumed and the restarted integrations differ at
third order in the step, as the dampers' share of the first half-kick says (docs/dynamics.md
"Velocities")."""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics import layout as L
from fmu_gearbox.physics.params import load_gearset, read_toml, resolve_source

from .gearsets import doc
from .test_elastic_ring_housing import ring_doc, smooth_waves
from .test_housing_dynamics import coupled_housing


def _stepped(wave: str):
    doc = read_toml(*resolve_source("peng2022-loop"))
    for m in ("sun_planet", "ring_planet"):
        doc["mesh"][m]["model"] = wave
    return load_gearset(doc)


def _one_call_and_32(long_run, short_run) -> float:
    """128 steps of max_step: one call on long_run, 32 calls of 4 on short_run; returns the step [s]."""
    h = long_run.max_step_s
    long_run.advance(128 * h, outputs=False)
    for _ in range(32):
        short_run.advance(4 * h, outputs=False)
    return h


@pytest.mark.parametrize("three_d", [False, True])
@pytest.mark.parametrize("summary", [False, True])
def test_many_short_calls_are_one_long_call_bit_for_bit(three_d, summary):
    # peng2022-loop: rectangular (stepped) waves, so the calls resume; steps of exactly max_step
    opts = SimulationOptions(speed_rpm=4000.0, output_torque_Nm=2800.0, three_d=three_d)
    gs = _stepped("rectangular")
    long_run, short_run = Simulator(gs, opts, record=False), Simulator(gs, opts, record=False)
    assert long_run.model.jumps(), "the case needs a stepped wave"
    if summary:   # the 3-D run summary samples every output: the reused record must carry them too
        for sim in (long_run, short_run):
            sim.model.start_summary(0.0)
    h = _one_call_and_32(long_run, short_run)
    nq = long_run.model.n_q
    a, b = long_run.get_state(), short_run.get_state()
    assert np.array_equal(a[1:1 + 2 * nq], b[1:1 + 2 * nq])     # q and v, every bit
    assert not np.array_equal(a[1:1 + 2 * nq], Simulator(gs, opts).get_state()[1:1 + 2 * nq])


# -- smooth waves: every Verlet run resumes (gm_kernel.c tail_mark) ---------------------------------------

# the run summary's entries that integrate over the time grid (trapezoidal work: dt = t - t_prev) or
# hold a time: the clock of a run cut into calls is t0 + n h per call, whose last bit may differ from
# one call's k h, so these agree to round-off of the time, not bit for bit
_CLOCK_ENTRIES = [L.SUMMARY_SCALARS.index(k) for k in ("t_last", "w_ext", "w_diss", "w_member_carrier",
                                                      "w_member_ring", "w_member_sun", "prev_t")]


def _smooth_case(case: str):
    base = dict(speed_rpm=1000.0, output_torque_Nm=300.0)
    if case in ("planar", "three_d"):   # the preset's own (smooth) waves
        return load_gearset("peng2022-loop"), SimulationOptions(**base, three_d=case == "three_d")
    ring = load_gearset(smooth_waves(ring_doc(6)))
    return ring, SimulationOptions(**base, housing=coupled_housing() if case == "ring_housing" else None)


@pytest.mark.parametrize("case", ["planar", "three_d", "ring", "ring_housing"])
def test_smooth_waves_many_short_calls_are_one_long_call_bit_for_bit(case):
    gs, opts = _smooth_case(case)
    long_run, short_run = Simulator(gs, opts), Simulator(gs, opts)
    assert not long_run.model.jumps(), "the case needs smooth waves"
    for sim in (long_run, short_run):
        sim.start_summary(0.0)
    h = _one_call_and_32(long_run, short_run)
    nq = long_run.model.n_q
    a, b = long_run.get_state(), short_run.get_state()
    assert np.array_equal(a[1:4 + 2 * nq], b[1:4 + 2 * nq])     # q, v and the reference angles, every bit
    ra, rb = long_run.rows(), short_run.rows()
    assert ra.shape == rb.shape == (128, ra.shape[1])
    assert np.array_equal(ra[:, 1:], rb[:, 1:])                   # every recorded value of every row
    np.testing.assert_allclose(rb[:, 0], ra[:, 0], rtol=0.0, atol=4 * np.spacing(128 * h))   # the clocks
    sa, sb = long_run.model.summary(), short_run.model.summary()
    rest = np.ones(len(sa), bool)
    rest[_CLOCK_ENTRIES] = False
    assert np.array_equal(sa[rest], sb[rest])
    np.testing.assert_allclose(sb[_CLOCK_ENTRIES], sa[_CLOCK_ENTRIES], rtol=1e-13)
    # the run moved off its start (the comparison is not of two idle states)
    assert not np.array_equal(a[1:1 + 2 * nq], Simulator(gs, opts).get_state()[1:1 + 2 * nq])


def _restarted(gs, opts, full):
    """A fresh Simulator set to full's time and (q, v, reference angles), with its own aux: no tail."""
    sim = Simulator(gs, opts, record=False)
    mine = sim.get_state()
    k = 4 + 2 * sim.model.n_q
    mine[:k] = full[:k]
    sim.set_state(mine)
    return sim


@pytest.mark.parametrize("three_d", [False, True])
def test_a_restored_state_resumes_and_a_state_set_from_outside_restarts(three_d):
    gs, opts = _smooth_case("three_d" if three_d else "planar")
    run = Simulator(gs, opts, record=False)
    h, nq = run.max_step_s, run.model.n_q
    for _ in range(4):
        run.advance(4 * h, outputs=False)
    saved = run.get_state()
    run.advance(4 * h, outputs=False)
    through = run.get_state()[1:1 + 2 * nq]
    # get_state / set_state with the aux (fmi2SetFMUstate's way): the step sequence goes on
    run.set_state(saved)
    run.advance(4 * h, outputs=False)
    assert np.array_equal(run.get_state()[1:1 + 2 * nq], through)
    # ... which is not the run restarted from the true velocities (the tail matters at these bits)
    fresh = _restarted(gs, opts, saved)
    fresh.advance(4 * h, outputs=False)
    assert not np.array_equal(fresh.get_state()[1:1 + 2 * nq], through)
    # a state set from outside (here: the sun's speed, then a carrier position, nudged) under the
    # old aux: its tail no longer belongs to the state, and the call is a fresh run from that state
    for i in (nq + 8, 0):
        changed = saved.copy()
        changed[1 + i] += 1e-6 * max(abs(changed[1 + i]), 1.0)
        run.set_state(changed)
        run.advance(4 * h, outputs=False)
        fresh = _restarted(gs, opts, changed)
        fresh.advance(4 * h, outputs=False)
        assert np.array_equal(run.get_state()[1:1 + 2 * nq], fresh.get_state()[1:1 + 2 * nq])


def _cut_difference(gs, step_over: int) -> float:
    """max |v resumed - v restarted| after 24 calls over 1.5 mesh periods at 1 / step_over of the
    default step (restarted: the tail cleared after every call, each call opening at the true
    velocities as the integrator did before it resumed)."""
    opts = SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, steps_per_mesh=64 * step_over,
                             max_omega_h=1.0 / step_over)
    runs = []
    for clear in (False, True):
        sim = Simulator(gs, opts, record=False)
        tail = 4 + 2 * sim.model.n_q + L.aux_resume_offset(gs.planets)
        for _ in range(24):
            sim.advance(1.5 * sim.mesh_period_s / 24, outputs=False)
            if clear:
                full = sim.get_state()
                full[tail] = 0.0
                sim.set_state(full)
        runs.append(sim.get_state()[1 + sim.model.n_q:1 + 2 * sim.model.n_q])
    return float(np.max(np.abs(runs[0] - runs[1])))


def test_resuming_moves_a_smooth_wave_run_by_the_third_order_of_the_step():
    # Restarting a call at the true velocities moves the first half-kick's damper forces by
    # c (v_pred - v) = c h (a_n - a_n+1) / 2 = O(c h^2 a'), so the velocity by O(c h^3 a' / m) per call
    # boundary: the two integrations differ by a factor of about 8 per halving of the step (the same
    # 24 boundaries), measured 8.2 and 7.8; a call opening at other velocities than the last step's
    # predicted ones would not close on the restarted run at this order
    gs = load_gearset(smooth_waves(doc(3)))
    d = [_cut_difference(gs, f) for f in (1, 2, 4)]
    assert d[0] > 0.0
    for coarse, fine in zip(d, d[1:]):
        assert 5.5 < coarse / fine < 11.0, d
