"""Build of the compiled physics library (everything else is in pyproject.toml).

The C sources in fmu_gearbox/csrc/model/ (the gear model, machines, maneuvers: C99, libm only),
csrc/cosim/ (the master's compiled Jacobi step) and csrc/runlog/ (the logger's anti-alias
decimation) are compiled once, at install, into fmu_gearbox/_gearcore*.so, which
fmu_gearbox.physics.clib loads with ctypes.  The model sources go, with the FMI layer, into every
FMU binary (fmu_gearbox/fmu/compile.py).  After editing them: `make native` (or pip install -e . again).
"""

import sys
from pathlib import Path

from setuptools import Extension, setup

HERE = Path(__file__).parent
CSRC = HERE / "fmu_gearbox" / "csrc"
# the physics (model/) and the co-simulation stepper (cosim/): what Python calls through ctypes
SOURCES = sorted(str(p.relative_to(HERE)) for folder in ("model", "cosim", "runlog") for p in (CSRC / folder).glob("*.c"))

if sys.platform == "win32":
    ARGS = ["/O2", "/fp:precise"]
    LINK = []
else:
    # -ffp-contract=off: no fused multiply-adds, so results do not depend on whether the compiler
    # contracts a*b+c (the FMU binaries are built with the same flag: same inputs, same bits)
    ARGS = ["-O2", "-std=c99", "-ffp-contract=off", "-fvisibility=hidden", "-Wall", "-Wextra"]
    LINK = ["-lm"]

setup(ext_modules=[Extension("fmu_gearbox._gearcore", SOURCES, include_dirs=[str(CSRC / "model")],
                             define_macros=[("GM_BUILD_PYLIB", "1")], extra_compile_args=ARGS,
                             extra_link_args=LINK)])
