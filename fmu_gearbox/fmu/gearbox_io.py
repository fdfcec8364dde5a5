"""The gearbox FMU's per-step data movement, compiled: inputs from the value array into the
simulator's input vector, and every output from the simulator's last row into the value arrays.

Why compiled: both run once per communication step, and as numpy expressions they cost about
60 us per refresh on this machine (a dozen small array operations at 2-5 us each), more than the
physics of a mesh period's step.  One call of each kernel below costs about 1-2 us.  The plans
(index arrays) are built once per initialization by ``GearboxSlave._prepare_outputs``; the
readable definitions of the outputs are there too, and a test compares the kernel with them
(tests/fmu/test_gearbox_io.py).

Plan layouts:
* ``pub`` (k, 2) int64: (value reference, row index) of outputs copied from the row, times
  ``pub_sign`` (k,);
* ``echo`` (e, 2) int64: (output vr, input vr) of the applied torque echoed by a torque port;
* ``mesh`` (3, 2n) int64: the vrs of force_max_step, lsc_cycle and contact per mesh, sun meshes
  first (the order of aux);
* ``cfg`` float64: n, loaded flank is B (0/1), vr of lsc_cycle, vr of te_sun_to_carrier, r_bs,
  te ratio, then per mesh (sun, ring): row index of flank A and B compressions, offsets of A, B.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def load_inputs(reals, u_vrs, n_u, U, u_index, state, angle_index):
    """Copy the inputs into U (and the speed ports' far-end angles into the state); False if any
    input is not finite (nothing is copied then)."""
    for k in range(u_vrs.shape[0]):
        if not np.isfinite(reals[u_vrs[k]]):
            return False
    for k in range(n_u):
        U[u_index[k]] = reals[u_vrs[k]]
    for k in range(angle_index.shape[0]):
        state[angle_index[k]] = reals[u_vrs[n_u + k]]
    return True


@njit(cache=True)
def publish(reals, integers, row, aux, pub, pub_sign, echo, mesh, cfg):
    for k in range(pub.shape[0]):
        reals[pub[k, 0]] = row[pub[k, 1]] * pub_sign[k]
    for k in range(echo.shape[0]):
        reals[echo[k, 0]] = reals[echo[k, 1]]
    n = int(cfg[0])
    loaded_b = cfg[1] > 0.0
    complete = aux[1 + 6 * n] > 0.0
    worst = 0.0
    for m in range(2):
        total = 0.0
        for i in range(n):
            total += aux[1 + 2 * n + m * n + i]
        ia, ib, oa, ob = int(cfg[6 + 4 * m]), int(cfg[7 + 4 * m]), cfg[8 + 4 * m], cfg[9 + 4 * m]
        for i in range(n):
            j = m * n + i
            reals[mesh[0, j]] = aux[1 + 4 * n + j]
            lsc = n * aux[1 + 2 * n + j] / total if complete and total > 0.0 else 1.0
            reals[mesh[1, j]] = lsc
            worst = max(worst, abs(lsc - 1.0))
            on_a = 1 if (oa >= 0.0 and row[ia + i] - oa > 0.0) else 0
            on_b = 1 if (ob >= 0.0 and -(row[ib + i] + ob) > 0.0) else 0
            integers[mesh[2, j]] = on_b + 2 * on_a if loaded_b else on_a + 2 * on_b
    reals[int(cfg[2])] = worst + 1.0
    reals[int(cfg[3])] = cfg[4] * (row[1 + 8] - cfg[5] * row[1 + 2])
