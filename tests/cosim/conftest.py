"""Shared fixtures: the FMUs built once into a temporary exports/ folder next to a copy of
systems/, so the systems' ``../../exports/<name>.fmu`` sources resolve as in the repository."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def build_lab(root: Path) -> Path:
    """Build the FMUs into root/exports and copy systems/ next to them; returns root."""
    from fmu_gearbox.fmu.build import build_all

    build_all(root / "exports")
    shutil.copytree(ROOT / "systems", root / "systems", ignore=shutil.ignore_patterns("*.md"))
    return root


@pytest.fixture(scope="session")
def lab(tmp_path_factory):
    # test_fmu_cases.py builds one lab and hands it to every case's process through this variable
    shared = os.environ.get("FMU_GEARBOX_LAB")
    if shared:
        return Path(shared)
    return build_lab(tmp_path_factory.mktemp("lab"))


@pytest.fixture(scope="session")
def heli_dir(lab):
    return lab / "systems" / "helicopter_loop"


@pytest.fixture(scope="session")
def exports(lab):
    return lab / "exports"


# -- process exit ------------------------------------------------------------------------------------
# Workaround, not a fix (reported upstream in this project): a process that has initialized
# PlanetaryGearbox FMU instances may crash in the cyclic garbage collector at the end of the
# pytest session -- after every test has passed and the summary is printed -- with SIGSEGV or
# "corrupted double-linked list" (exit status 139/134).  Measured here: roughly 2 to 6 runs in 8
# of this folder, depending on which tests ran; it vanishes under gdb and moves with unrelated
# code changes (heap corruption).  It reproduces with plain fmpy and no fmu_gearbox.cosim code:
# import fmu_gearbox.fmu.gearbox; extract; FMU2Slave.instantiate; enter/exitInitializationMode;
# terminate; freeInstance -> abort at exit in 6 of 16 runs (the Motor FMU: 0 of 8).  Suspect:
# pythonfmu 0.7's reference handling of the slave and its script module (fmu/slave.py,
# _MODULE_REFERENCES).  Until it is fixed, a session that ran these tests ends with
# os._exit(<pytest's exit status>) at the start of pytest_unconfigure (the crash is in
# pytest's own final gc there), after the run has been fully reported, so the exit status is
# the tests' verdict.  FMU_GEARBOX_CLEAN_EXIT=1 turns this off (to reproduce the crash).
_EXIT = {}


def pytest_sessionfinish(session, exitstatus):
    _EXIT["status"] = int(exitstatus)


@pytest.hookimpl(tryfirst=True)
def pytest_unconfigure(config):
    import os
    import sys

    if os.environ.get("FMU_GEARBOX_CLEAN_EXIT") == "1" or "status" not in _EXIT:
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_EXIT["status"])
