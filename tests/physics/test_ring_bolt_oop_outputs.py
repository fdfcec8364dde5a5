"""Each 3-D bolt's out-of-plane deflection and load as the Simulator's outputs and in its run summary
(docs/elastic-ring.md "On bolts"; physics/dynamics/ring_bolt_oop.py): 15 deg helix on 6 damped bolts
with the ring's out-of-plane modes, the ring struck, 500 rpm (the carrier frame turning).

* The outputs at every recorded row equal cmodel.CModel.ring_bolt_out_of_plane at that row's q, v
  (1e-12), the current outputs() those at the model's own state (not through the row's columns).
* Newton's third law on the ring's axial support: the bolts' axial forces (spring and damper) sum to
  minus the ring's recorded axial support force (its bolts' rigid equivalent, S k_ax z + S c_ax z'),
  since sum_b (-R tau_b) = 0 on S >= 3 equally spaced bolts and no mode built in (n <= 3 < S) moves
  every bolt alike.
* The run summary's per-bolt extremes (folded in C at its samples: gm_summary.c) are the largest |value|
  over the rows after the transient and the run's end, and a run without rows gives the same block; the
  run and its summary do not depend on recording, nor (RK4, an exact step) on the cut into calls.
* Without the out-of-plane modes the bolts have no such outputs: the text has no k_ax, k_tilt of its
  own (their rigid-ring equivalent is in the 3-D supports), neither has the 3-D FMU's declaration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import SimulationError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics.ring_bolt_oop import OUTPUT_KEYS, SUMMARY_KEYS
from fmu_gearbox.physics.dynamics.three_d import rec3_labels
from fmu_gearbox.physics.params import load_gearset

from .test_ring_oop_bolt_dampers import _row_coordinates, _strike, _td_doc

S = 6
DISCARD_S = 2e-4


def _sim(out_of_plane=True, record=True, integrator="verlet"):
    gs = load_gearset(_td_doc(15.0, supports=S))
    sim = Simulator(gs, SimulationOptions(speed_rpm=500.0, output_torque_Nm=300.0, three_d=True,
                                          ring_out_of_plane=out_of_plane, ring_damping_ratio=0.0,
                                          integrator=integrator), record=record)
    _strike(sim, seed=3)
    return sim


@pytest.fixture(scope="module")
def recorded():
    sim = _sim()
    sim.start_summary(DISCARD_S)
    sim.run(6e-4, chunk_s=2e-4)
    return sim


def test_outputs_are_the_kernels_bolt_loads_at_each_row_and_sum_to_the_axial_support_force(recorded):
    sim = recorded
    rows = sim.rows()
    assert len(rows) > 50
    got = [sim.ring_bolt_out_of_plane(r) for r in rows]
    want = [sim.model.ring_bolt_out_of_plane(*_row_coordinates(sim, r)) for r in rows]
    for key, (a, c) in OUTPUT_KEYS.items():
        g, w = np.array([x[key] for x in got]), np.array([x[a][:, c] for x in want])
        assert g.shape == (len(rows), S)
        scale = np.abs(w).max()
        assert scale > 0.0, key
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12 * scale, err_msg=key)
    # now: outputs() against the model's own state (q, v), not the row's columns
    nq = sim.n_q
    state = sim.state
    w, f = sim.model.ring_bolt_out_of_plane(state[:nq], state[nq:2 * nq])
    out = sim.outputs()
    np.testing.assert_allclose(out["ring_bolt_axial_force_N"], f[:, 0], rtol=1e-12, atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(out["ring_bolt_twist_rad"], w[:, 1], rtol=1e-12, atol=1e-12 * np.abs(w[:, 1]).max())
    # the bolts' axial forces against the ring's recorded axial support force (Newton's third law)
    axial = np.array([x["ring_bolt_axial_force_N"] for x in got]).sum(axis=1)
    record = rows[:, sim.three_d_columns["outputs"] + rec3_labels(sim.gearset.planets).index("axial_support_force_N.ring")]
    scale = np.abs(axial).max()
    assert scale > 1.0
    assert np.abs(axial + record).max() < 1e-9 * scale
    # the dampers' share is in it (a spring-only sum misses by far more than that)
    springs = np.array([sim.model.ring_bolt_out_of_plane(_row_coordinates(sim, r)[0])[1][:, 0].sum() for r in rows])
    assert np.abs(springs + record).max() > 1e-4 * scale


def test_the_run_summary_holds_each_bolts_largest_loads_over_the_rows(recorded):
    sim = recorded
    doc = sim.summary()["ring_bolts_out_of_plane"]
    assert doc["bolts"] == S
    rows = sim.rows()
    kept = rows[rows[:, 0] >= DISCARD_S]
    assert 0 < len(kept) < len(rows)
    assert doc["samples"] == len(kept) + 1                        # each step's start, and the end
    each = [sim.ring_bolt_out_of_plane(r) for r in kept] + [sim.outputs()]
    for key, out_key in zip(SUMMARY_KEYS, OUTPUT_KEYS):
        want = np.abs([x[out_key] for x in each]).max(axis=0)
        np.testing.assert_allclose(doc[key], want, rtol=1e-12, err_msg=key)
    end = sim.outputs()
    for out_key in OUTPUT_KEYS:
        assert doc["end_" + out_key.removeprefix("ring_bolt_")] == end[out_key].tolist()
    # the ring's own block before the bolts' (read by its width, not as the summary's tail): its largest
    # deflections at the mesh points over the same samples (the rows kept and the end)
    n, c = sim.gearset.planets, sim.ring_columns["outputs"]
    ring = np.vstack([kept, sim.last_row()])[:, c:c + 4 * n]
    for i, name in enumerate(("radial_deflection_m", "tangential_deflection_m", "axial_deflection_m", "twist_rad")):
        want = ring[:, i * n:(i + 1) * n].max(axis=0)
        got = sim.summary()["elastic_ring"][name]["max"]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(ring).max(), err_msg=name)
    # without rows: the same samples, folded in C as the kernel steps
    bare = _sim(record=False)
    bare.start_summary(DISCARD_S)
    bare.run(6e-4, chunk_s=2e-4)
    again = bare.summary()["ring_bolts_out_of_plane"]
    for key in SUMMARY_KEYS:
        assert again[key] == doc[key], key


def test_without_the_out_of_plane_modes_the_bolts_have_no_such_outputs():
    from fmu_gearbox.fmu.gearbox import fmu_spec

    sim = _sim(out_of_plane=False, record=False)
    assert sim.n_ring_bolts_out_of_plane == 0
    sim.start_summary(0.0)
    sim.run(1e-4)
    assert not set(OUTPUT_KEYS) & set(sim.outputs())
    assert "ring_bolts_out_of_plane" not in sim.summary()
    with pytest.raises(SimulationError, match="out-of-plane modes"):
        sim.ring_bolt_out_of_plane()
    doc = _td_doc(15.0, supports=S)

    def bolt_names(spec):
        return [v.name for v in spec.variables if v.name.startswith("ring.bolt[")]

    assert bolt_names(fmu_spec(doc, three_d=True)) == []   # the key off: no out-of-plane modes
    doc["elastic_ring"]["out_of_plane"] = True
    names = bolt_names(fmu_spec(doc, three_d=True))
    assert len(names) == 4 * S and names[-1] == f"ring.bolt[{S}].tilting_moment"


def _exact_step(sim) -> float:
    """The longest step <= the model's step bound with 30 significant bits: its multiples up to 2**23 are
    exact, so one call of 224 of them and 7 calls of 32 take the same step (the C model's dt / steps) and
    reach the same times to the bit."""
    mantissa, exponent = math.frexp(sim.max_step_s)
    return math.ldexp(math.floor(math.ldexp(mantissa, 30)), exponent - 30)


def _cut_run(calls: int, record: bool, integrator: str):
    sim = _sim(record=record, integrator=integrator)
    h = _exact_step(sim)
    sim.start_summary(112 * h)                      # the second half of the run
    sim.run(224 * h, chunk_s=224 * h / calls)
    assert sim.steps_taken == 224 and sim.time_s == 224 * h
    return sim


def test_the_summary_neither_depends_on_the_cut_into_calls_nor_on_recording():
    """The extremes are folded in C at the run summary's samples, so the Simulator takes the calls it is
    asked for: RK4 (which restarts from the state, so its run does not depend on where calls cut it) in
    one call and in 7 gives the same rows, state and whole run summary to the bit, with rows and without;
    Verlet too (each call resumes the previous call's step sequence: gm_kernel.c tail_mark).  The block is
    the largest |value| of the rows at t >= the window's start and the end, exactly (the same C function
    at the same q, v)."""
    for integrator in ("verlet", "rk4"):
        runs = {(calls, record): _cut_run(calls, record, integrator) for calls in (1, 7) for record in (True, False)}
        one = runs[1, True]
        for sim in runs.values():
            assert np.array_equal(sim.state, one.state), integrator
            assert np.array_equal(sim.model.summary(), one.model.summary()), integrator
        assert np.array_equal(runs[7, True].rows(), one.rows()), integrator
    doc = one.summary()["ring_bolts_out_of_plane"]     # (RK4's run, the last one)
    rows = one.rows()
    kept = rows[rows[:, 0] >= 112 * _exact_step(one)]
    assert len(kept) == 112 and doc["samples"] == 113
    each = [one.ring_bolt_out_of_plane(r) for r in kept] + [one.outputs()]
    for key, out_key in zip(SUMMARY_KEYS, OUTPUT_KEYS):
        assert doc[key] == np.abs([x[out_key] for x in each]).max(axis=0).tolist(), key
