"""A state driven non-finite ends in the kernel's ordinary error, not a crash (gm_internal.h gm_lookup).

A reference speed of 1e308 rad/s on the sun's coupled shaft overflows its shaft torque at the first
evaluation; the step's next evaluation then sees an infinite angle, whose mesh clock tau - floor(tau) is
NaN.  The stiffness lookup converted that to an int index (undefined: INT_MIN on x86, a read 16 GiB before
the table) and the process died of a segfault before the integrator's non-finite check could report
(measured on the tree before the fix: exit -11 for Verlet, RK4 and 3-D alike).  The lookup now clamps the
index, the NaN reaches the check, and the Simulator raises SimulationError.  Run in a subprocess, since a
crash would take pytest down with it."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = r"""
from fmu_gearbox.errors import SimulationError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics.simulator import Inputs
from fmu_gearbox.physics.params import load_gearset

gs = load_gearset("peng2022-loop")
for three_d, integrator in ((False, "verlet"), (False, "rk4"), (True, "verlet")):
    sim = Simulator(gs, SimulationOptions(speed_rpm=3000.0, output_torque_Nm=200.0, three_d=three_d,
                                          integrator=integrator))
    try:
        sim.run(2e-4, inputs_at=lambda t: Inputs(speed_rad_s={"sun": 1e308}))
    except SimulationError as e:
        assert "non-finite" in str(e), str(e)
        print("raised", three_d, integrator)
    else:
        print("no error", three_d, integrator)
"""


def test_an_overflowing_input_raises_simulation_error_not_a_crash():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, f"exit {out.returncode} (a negative code is a signal: -11 a segfault)\n{out.stderr[-2000:]}"
    assert out.stdout.split("\n")[:3] == ["raised False verlet", "raised False rk4", "raised True verlet"], out.stdout
