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
from pathlib import Path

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


FMU_SCRIPT = r"""
import sys
from fmpy.fmi1 import FMICallException
from tests.fmu.driver import Instance

inst = Instance(sys.argv[1], params={"nominal.speed_rpm": 4000.0, "nominal.output_torque_Nm": 2800.0,
                                     "sun.torque_in": 680.0, "carrier.torque_in": -2800.0})
inst.set("sun.torque_in", 1e308)   # the free sun's acceleration overflows at the step's first evaluation
try:
    inst.step(1e-3)
except FMICallException as e:
    print("status", e.status)
else:
    print("no error")
"""


def test_the_fmu_fails_the_step_with_a_message_not_a_crash(fmu_store):
    """The same in the gearbox FMU (the same lookup): fmi2Error with the non-finite state's message in the
    log, where the tree before the fix died inside fmi2DoStep (exit -11, measured with sun.torque_in 1e308)."""
    fmu = fmu_store.gearbox("peng2022-loop")   # the suite's build (tests/fmu_store.py), shared
    out = subprocess.run([sys.executable, "-c", FMU_SCRIPT, str(fmu)], capture_output=True, text=True, timeout=300,
                         cwd=str(Path(__file__).resolve().parents[2]))
    assert out.returncode == 0, f"exit {out.returncode}\n{out.stderr[-2000:]}"
    assert "status 3" in out.stdout, out.stdout[-2000:]   # fmi2Error
    assert "non-finite" in out.stdout + out.stderr
