"""Face-sliced meshes in the sampled Floquet analysis (docs/steady-state.md, "Face-sliced meshes")
against the time domain, and the fingerprint that shows the line spring's results unchanged.

    .venv/bin/python benchmarks/floquet_face_slices.py validate [rpm,rpm,...]   # ~1.5 s a speed
    .venv/bin/python benchmarks/floquet_face_slices.py resolved RPM H STEPS:REL[,STEPS:REL]  # ~15 s each at 32768
    .venv/bin/python benchmarks/floquet_face_slices.py fingerprint TREE > fp.json

``validate``: tests/steady/test_steady_three_d_slices.py's partial-contact set (3 planets, 15 deg
helix, 20 um lead slope error, 300 N m, 30 % stiffness wave, 4 slices, H = 4): per speed the
largest multiplier of the sampled analysis with the slices' saltations, without them (saltation.jumps
emptied: the contact changes still located), the separation rate of two Simulator runs (512 Verlet
steps a mesh, 160 periods, fit 40-160, seeds 1 and 2) and the largest multiplier of a central
finite-difference monodromy of the Simulator over one period (RK4, 1024 steps a mesh, steps 1e-5
and 1e-3 of the unknowns' scales: at the smaller the crossings' shifts are below a step).

``resolved``: the same set's sampled largest multiplier at H harmonics against the finite-difference
monodromy from its orbit with STEPS RK4 steps a mesh and steps REL of the scales (32768 steps: the
crossings' shifts by the 1e-4 and 1e-3 steps span integration steps).

``fingerprint TREE``: SHA-256 of the coefficients, statistics and multipliers of 3-D line-spring
balances (face_slices = 0) -- the 3-D contact-loss set and the spur set at 14000 rpm (H = 6), the
helical partial-contact set at 5000 and 8000 rpm and the spur set at 4000 rpm (H = 4) -- with TREE's
package first on sys.path: run on the tree before and after and compare.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import sys
import time
from pathlib import Path


def _docs(tree):
    sys.path.insert(0, str(tree))
    from tests.physics.test_dynamics3d import three_d_doc

    def doc(slices, helix_deg=0.0, lead_um=0.0):
        d = three_d_doc(3, helix_deg, sun_planet={"lead_slope_error_um": lead_um},
                        ring_planet={"lead_slope_error_um": lead_um})
        d["three_d"]["face_slices"] = slices
        return d

    return doc


def _wave(a):
    return {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
            for k, v in (("model", "fourier"), ("fourier_cos", [a]))}


def fingerprint(tree):
    doc = _docs(tree)
    import numpy as np

    from fmu_gearbox.physics.steady import SteadyOptions, steady_state

    cases = {"contact-loss 14000 rpm": (doc(0, 15.0), 14000.0, 100.0, _wave(0.45), 6),
             "spur 14000 rpm": (doc(0), 14000.0, 100.0, _wave(0.45), 6),
             "partial-contact 5000 rpm": (doc(0, 15.0, 20.0), 5000.0, 300.0, _wave(0.3), 4),
             "partial-contact 8000 rpm": (doc(0, 15.0, 20.0), 8000.0, 300.0, _wave(0.3), 4),
             "spur 4000 rpm": (doc(0), 4000.0, 300.0, _wave(0.3), 4)}
    out = {}
    for name, (d, rpm, tq, wave, H) in cases.items():
        s = steady_state(d, rpm, tq, fixed_member="ring", overrides=wave, options=SteadyOptions(harmonics=H),
                         three_d=True)
        h = hashlib.sha256()
        for a in (s.coefficients, s.mean_N, s.alternating_rms_N, s.peak_N, s.min_N, s.loss_fraction,
                  s.stability.multipliers):
            h.update(np.ascontiguousarray(a).tobytes())
        out[name] = {"sha256": h.hexdigest(), "max_modulus": float(s.stability.max_modulus),
                     "grazing": bool(s.stability.grazing)}
    print(json.dumps(out, indent=1))


def _monodromy(s, steps_per_mesh, rel):
    import numpy as np

    from fmu_gearbox.physics.dynamics.simulator import Simulator

    g = s._system
    nq, T = g.n_dof, float(s.period_s)
    start = s.time_series(8)
    opts = dataclasses.replace(g.sim.options, steps_per_mesh=steps_per_mesh, integrator="rk4")
    sim = Simulator(g.sim.gearset, opts, record=False)
    base = sim.get_state().copy()
    base[1:1 + nq] += start["x"][0]
    base[1 + nq:1 + 2 * nq] += start["v"][0]
    units = np.concatenate([g.scale, g.scale * 2.0 * np.pi / T])

    def one(dz):
        st = base.copy()
        st[1:1 + 2 * nq] += dz * units
        sim.set_state(st)
        sim.run(T)
        return sim.get_state()[1:1 + 2 * nq] / units

    M = np.empty((2 * nq, 2 * nq))
    for i in range(2 * nq):
        e = np.zeros(2 * nq)
        e[i] = rel
        M[:, i] = (one(e) - one(-e)) / (2.0 * rel)
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def validate(rpms):
    doc = _docs(Path(__file__).resolve().parents[1])
    from fmu_gearbox.physics.steady import SteadyOptions, perturbation_growth, steady_state
    from fmu_gearbox.physics.steady import saltation as S

    real = S.jumps

    def solve(rpm, salt):
        S.jumps = real if salt else (lambda *a, **k: [])
        try:
            return steady_state(doc(4, 15.0, 20.0), rpm, 300.0, fixed_member="ring", overrides=_wave(0.3),
                                options=SteadyOptions(harmonics=4), three_d=True)
        finally:
            S.jumps = real

    print("rpm     sampled  no-salt  td(s1)   td(s2)   fd(1e-5) fd(1e-3) grazing  cpu[s] wall[s]")
    for rpm in rpms:
        c0, w0 = time.process_time(), time.perf_counter()
        s = solve(rpm, True)
        c1, w1 = time.process_time() - c0, time.perf_counter() - w0
        s0 = solve(rpm, False)
        td = [perturbation_growth(s, eps=1e-3, periods=160, steps_per_mesh=512, fit=(40, None), seed=k)[0]
              for k in (1, 2)]
        fd = [_monodromy(s, 1024, rel) for rel in (1e-5, 1e-3)]
        print(f"{rpm:7.0f} {s.stability.max_modulus:.5f}  {s0.stability.max_modulus:.5f}  {td[0]:.5f}  "
              f"{td[1]:.5f}  {fd[0]:.5f}  {fd[1]:.5f}  {s.stability.grazing!s:7}  {c1:.2f}   {w1:.2f}", flush=True)


def resolved(rpm, H, runs):
    doc = _docs(Path(__file__).resolve().parents[1])
    from fmu_gearbox.physics.steady import SteadyOptions, steady_state

    s = steady_state(doc(4, 15.0, 20.0), rpm, 300.0, fixed_member="ring", overrides=_wave(0.3),
                     options=SteadyOptions(harmonics=H), three_d=True)
    print(f"{rpm:.0f} rpm, H = {H}: sampled {s.stability.max_modulus:.5f}", flush=True)
    for steps, rel in runs:
        c0 = time.process_time()
        print(f"  fd monodromy {steps} steps a mesh, step {rel:g}: {_monodromy(s, steps, rel):.5f} "
              f"({time.process_time() - c0:.1f} s CPU)", flush=True)


if __name__ == "__main__":
    if sys.argv[1] == "resolved":
        resolved(float(sys.argv[2]), int(sys.argv[3]),
                 [(int(a.split(":")[0]), float(a.split(":")[1])) for a in sys.argv[4].split(",")])
    elif sys.argv[1] == "fingerprint":
        fingerprint(Path(sys.argv[2]).resolve())
    else:
        speeds = sys.argv[2] if len(sys.argv) > 2 else "3000,5000,6000,7000,8000,9000,10000,11000,12000"
        validate([float(r) for r in speeds.split(",")])
