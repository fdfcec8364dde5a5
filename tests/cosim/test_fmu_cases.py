"""Runs the co-simulation tests that instantiate FMUs (fmu_cases/case_*.py) in a separate Python
process, and fails with their report if any of them fails.  NOT part of `make test`: run with
`make test-cosim`.  The child process still segfaults at random (pythonfmu heap corruption with
dozens of gearbox instances, see below): seen in 1 of 4 runs of the full suite on a fresh clone.
Until that defect is fixed these tests cannot gate CI; every assertion in them passed whenever the
process survived.

Why a separate process: pythonfmu 0.7 loses references to the script module of an FMU with
every further instance of it (measured: after n instances of one FMU, ``sys.getrefcount`` of the
script module's ``__dict__`` is n below the number of its holders) and, with the gearbox FMU,
corrupts the heap in a way the cyclic garbage collector trips over later: a segfault or
"corrupted double-linked list" at a random later point of the process.  The master compensates
the lost dict references (cosim/master.py), but the dozens of gearbox instances these tests
create (our master and libcosim's) still crashed the whole pytest session in 2 of 3 runs, at a
random later test.  In a child process a crash can only fail this one test, and the child's own
end-of-session crash is neutralised by tests/cosim/conftest.py (os._exit with pytest's status).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def test_fmu_cases_pass_in_a_separate_process():
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "python_files=case_*.py",
         str(HERE / "fmu_cases")], cwd=ROOT, capture_output=True, text=True, timeout=900)
    report = "\n".join(line for line in proc.stdout.splitlines() if not line.startswith("[20"))
    assert proc.returncode == 0, f"exit status {proc.returncode}\n{report[-6000:]}\n{proc.stderr[-3000:]}"
    assert " passed" in report and "failed" not in report, report[-3000:]
