"""The per-call cost of short smooth-wave Verlet calls, to compare a tree that resumes the step
sequence across calls (gm_kernel.c tail_mark, verlet_cache) with one that does not.

    python benchmarks/bench_verlet_resume_cost.py TREE      # prints one JSON line

TREE: a checkout with its library built in place (its package is put first on sys.path).  Run it
alternately on the two trees a few times (the machine is shared) and compare the best figures.
Case: the tests' 3-planet set on trapezoidal waves (rigid ring), 1000 rpm, 300 N m, planar and 3-D,
calls of 2 internal steps:

* ``held``: 100000 calls with held inputs in one C loop (gm_advance_repeat): a resumed call's opening
  evaluation is the previous call's closing one and is read from the cache;
* ``changing``: 20000 calls from Python whose input torque changes every call (a co-simulation's
  case): the opening evaluation is a new one, as before the change.

Per call in microseconds, best of 7, wall (perf_counter) and this process's CPU time (process_time).
"""

import ctypes
import json
import sys
import time

tree = sys.argv[1]
sys.path.insert(0, tree)

import numpy as np  # noqa: E402

import fmu_gearbox  # noqa: E402

assert fmu_gearbox.__file__.startswith(tree), fmu_gearbox.__file__
from fmu_gearbox.physics import clib  # noqa: E402
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator  # noqa: E402
from fmu_gearbox.physics.dynamics import layout as L  # noqa: E402
from fmu_gearbox.physics.params import load_gearset  # noqa: E402
from tests.physics.gearsets import doc  # noqa: E402
from tests.physics.test_elastic_ring_housing import smooth_waves  # noqa: E402

repeat = clib.function("gm_advance_repeat", ctypes.c_int, ctypes.c_void_p, ctypes.c_double,
                       ctypes.POINTER(ctypes.c_double), ctypes.c_int, ctypes.c_char_p, ctypes.c_size_t)
err = clib.error_buffer()
gs = load_gearset(smooth_waves(doc(3)))


def best(f, n, rounds=7):
    wall, cpu = [], []
    for _ in range(rounds):
        w0, c0 = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return 1e6 * min(wall) / n, 1e6 * min(cpu) / n


out = {}
for three_d in (False, True):
    sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=three_d), record=False)
    dt = 2 * sim.max_step_s
    U = np.ascontiguousarray(sim.default_inputs.copy())
    Up = U.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    n_held, n_changing = 100000, 20000
    held = best(lambda: repeat(sim.model._m, dt, Up, n_held, err, len(err)), n_held)
    U1, U2 = U.copy(), U.copy()
    j = next(j for j in range(3) if U[L.U_TORQUE + j] != 0.0)
    U2[L.U_TORQUE + j] *= 1.0 + 1e-9

    def changing():
        for k in range(n_changing // 2):
            sim.model.advance(dt, U1)
            sim.model.advance(dt, U2)
    changed = best(changing, n_changing)
    out["three_d" if three_d else "planar"] = {"held_wall_us": held[0], "held_cpu_us": held[1],
                                               "changing_wall_us": changed[0], "changing_cpu_us": changed[1]}
print(json.dumps(out))
