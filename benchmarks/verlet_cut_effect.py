"""What resuming Verlet's step sequence across calls changes (gm_kernel.c tail_mark): fingerprints to
compare between trees, and the size of the change within one tree.

    python benchmarks/verlet_cut_effect.py TREE > cut.json

TREE: a checkout with its library built in place (its package is put first on sys.path).  For the
tests' 3-planet set on trapezoidal waves with a rigid ring (a run that vibrates), planar and 3-D, and each run of
fingerprint_runs.py and fingerprint_runs_3d.py (1.5 mesh periods, the summary from 0.3 of one)
it fingerprints (SHA-256 of q, v, rows and the run summary) three ways of running it:

* ``single``: one advance call -- must be the same in every tree (the first call of a run has no
  tail, so it is the former run);
* ``cut``: 24 calls of T / 16 (T the mesh period) -- resumed calls now, restarted ones before;
* ``restarted``: the same calls with the tail cleared between them (aux GM_AUX_VP = 0 via set_state),
  which is the former integrator: in a tree with the change it must equal ``cut`` of a tree without.

and, within the tree, how far ``cut`` is from ``restarted`` (state: the largest |difference| of the planar q and
of v [m, rad, m/s, rad/s], the largest peak-to-peak of a coordinate's vibration over the run, less its
rigid-body rotation, and their ratio -- a run that hardly vibrates, guo2014-pg-b at these settings,
shows round-off there, not the effect; summary: the largest relative difference of the force, TE and
bearing statistics) at the default step and at a half and a quarter of it (steps_per_mesh and
max_omega_h both scaled): each call boundary moves the dampers' forces by c h (a_n+1 - a_n) / 2 =
O(c h^2 a') over one half-kick, so the velocity by O(c h^3 a' / m) -- a ratio of about 8 per halving
of the step.
"""

import hashlib
import json
import sys

tree = sys.argv[1]
sys.path.insert(0, tree)

import numpy as np  # noqa: E402

import fmu_gearbox  # noqa: E402

assert fmu_gearbox.__file__.startswith(tree), fmu_gearbox.__file__
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator  # noqa: E402
from fmu_gearbox.physics.dynamics import layout as L  # noqa: E402
from fmu_gearbox.physics.params import load_gearset  # noqa: E402
from tests.physics.gearsets import doc  # noqa: E402
from tests.physics.test_elastic_ring_3d_bolts import bolted_doc  # noqa: E402
from tests.physics.test_elastic_ring_bolt_seats import flange_housing  # noqa: E402
from tests.physics.test_elastic_ring_housing import ring_doc, smooth_waves  # noqa: E402
from tests.physics.test_housing_dynamics import coupled_housing  # noqa: E402


def sha(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=float).tobytes()).hexdigest()[:16]


def run(gs, opts, calls, clear_tail):
    sim = Simulator(gs, opts)
    T = sim.mesh_period_s
    sim.start_summary(0.3 * T)
    start = sim.get_state()
    k = 4 + 2 * sim.model.n_q + L.aux_resume_offset(gs.planets)
    for _ in range(calls):
        sim.advance(1.5 * T / calls, outputs=False)
        if clear_tail:
            full = sim.get_state()
            full[k] = 0.0
            sim.set_state(full)
    return sim, start


def fingerprint(sim):
    nq = sim.model.n_q
    s = sim.get_state()
    return {"qv": sha(s[1:1 + 2 * nq]), "rows": sha(sim.rows()), "summary": sha(sim.model.summary())}


def stat_entries(n):
    """The summary's force, TE and bearing statistics (not the clocks, counters and running sums)."""
    names = [f"{p}_{g}" for p in ("f_min", "f_max") for g in L.SUMMARY_FLANKS] + ["te_min", "te_max"]
    base = len(L.SUMMARY_SCALARS)
    idx = [base + L.SUMMARY_BLOCKS.index(b) * n + i for b in names if b in L.SUMMARY_BLOCKS for i in range(n)]
    return idx + [L.SUMMARY_SCALARS.index(k) for k in ("te_sc_min", "te_sc_max")]


def vibration_range(rows, lo, nq):
    """The largest peak-to-peak over the run of a block of coordinates less its straight line in time
    (the rigid-body rotation): the scale of the run's own motion."""
    t, x = rows[:, 0], rows[:, lo:lo + nq]
    fit = np.polynomial.polynomial.polyfit(t - t[0], x, 1)
    rest = x - fit[0] - np.outer(t - t[0], fit[1])
    return float(np.max(np.ptp(rest, axis=0)))


def difference(gs, opts):
    a, _ = run(gs, opts, 24, False)
    b, _ = run(gs, opts, 24, True)
    nq, npl = a.model.n_q, L.N_CENTRAL_DOF + 3 * gs.planets
    sa, sb, rows = a.get_state(), b.get_state(), b.rows()
    out = {"h_s": a.max_step_s}
    # the planar coordinates (the first of q and of v in the state; rows put them first too)
    for name, lo, col in (("q", 1, 1), ("v", 1 + nq, 1 + npl)):
        out[f"d{name}_max"] = float(np.max(np.abs(sa[lo:lo + npl] - sb[lo:lo + npl])))
        out[f"{name}_vibration"] = vibration_range(rows, col, npl)
        out[f"rel_{name}"] = out[f"d{name}_max"] / out[f"{name}_vibration"]
    idx = stat_entries(gs.planets)
    ma, mb = a.model.summary()[idx], b.model.summary()[idx]
    out["rel_summary_stats"] = float(np.max(np.abs(ma - mb) / np.maximum(np.abs(mb), 1e-300)))
    return out


ring6 = load_gearset(smooth_waves(ring_doc(6)))
d3 = doc(3, helix_angle_deg=15.0)
d3["three_d"] = {"sun": {"station_clearance_um": 0.0}}
base = dict(speed_rpm=1000.0, output_torque_Nm=300.0)
rigid3 = load_gearset(smooth_waves(doc(3)))
cases = [("planar_rigid_ring", rigid3, base),
         ("three_d_rigid_ring", rigid3, {**base, "three_d": True}),
         ("planar_preset", load_gearset("guo2014-pg-b"), base),
         ("three_d_preset", load_gearset("guo2014-pg-b"), {**base, "three_d": True}),
         ("ring_rigid_housing", ring6, base),
         ("ring_one_seat", ring6, {**base, "housing": coupled_housing()}),
         ("ring_bolts", ring6, {**base, "housing": flange_housing(6, k_flange=1e6, k_frame=1e8)}),
         ("three_d_housing", load_gearset(d3), {**base, "three_d": True, "housing": coupled_housing()}),
         ("three_d_ring_bolts", load_gearset(bolted_doc()), {**base, "three_d": True})]
out = {}
for name, gs, o in cases:
    opts = SimulationOptions(**o)
    entry = {way: fingerprint(run(gs, opts, calls, clear)[0])
             for way, calls, clear in (("single", 1, False), ("cut", 24, False), ("restarted", 24, True))}
    spm, wh = opts.steps_per_mesh, opts.max_omega_h
    entry["cut_vs_restarted"] = {f"step_over_{f}": difference(gs, SimulationOptions(**o, steps_per_mesh=f * spm,
                                                                                     max_omega_h=wh / f))
                                 for f in (1, 2, 4)}
    out[name] = entry
print(json.dumps(out, indent=1))
