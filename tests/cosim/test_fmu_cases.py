"""Runs the co-simulation tests that instantiate FMUs (fmu_cases/case_*.py), each test in a
process of its own, and fails with their reports if any of them fails.  Part of `make test`.

Why one process per test: pythonfmu 0.7 corrupts the heap when many instances of the gearbox
FMU live and die in one process (measured before this layout: the whole case suite in one
process crashed at a random later test in 2 of 3 runs; see cosim/master.py and fmu/slave.py for
the two reference bugs that are compensated).  One system run per process -- what
`fmu-gearbox run` and every sweep task do -- ended cleanly in 10 of 10 runs measured here.  The
FMUs are built once (the session's ``lab`` fixture) and handed to every child through FMU_GEARBOX_LAB; two
children run at a time (the machine has 2 cores).  A child that dies of a signal is reported
with its signal, so a crash is never a silent pass.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PYTEST = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "python_files=case_*.py"]


def _collect() -> list[str]:
    proc = subprocess.run(PYTEST + ["--collect-only", str(HERE / "fmu_cases")], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    ids = [line for line in proc.stdout.splitlines() if "::" in line]
    assert ids, f"no FMU cases collected:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return ids


def _run(node: str, env: dict) -> tuple[str, int, str]:
    # a temporary folder of its own per child: libcosim unpacks FMUs under TMPDIR, and two
    # children unpacking the same FMU at once made one fail ("Unable to create execution")
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(PYTEST + [node], cwd=ROOT, capture_output=True, text=True, timeout=900,
                              env=dict(env, TMPDIR=tmp))
    return node, proc.returncode, proc.stdout[-4000:] + proc.stderr[-2000:]


def test_fmu_cases_pass_each_in_a_process_of_its_own(lab):
    env = dict(os.environ, FMU_GEARBOX_LAB=str(lab))
    nodes = _collect()
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda n: _run(n, env), nodes))
    failed = []
    for node, status, report in results:
        if status != 0:
            cause = f"killed by signal {-status}" if status < 0 else f"exit status {status}"
            failed.append(f"{node}: {cause}\n{report}")
    assert not failed, f"{len(failed)} of {len(nodes)} FMU cases failed:\n\n" + "\n\n".join(failed)
