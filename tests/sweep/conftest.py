"""Fixtures of the sweep tests: a lab (FMUs built once into a temporary exports/ next to a copy
of systems/) for the tests that run real FMUs, and a spec writer."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def sweep_lab(tmp_path_factory) -> Path:
    shared = os.environ.get("FMU_GEARBOX_LAB")
    if shared:
        return Path(shared)
    from tests.cosim.conftest import build_lab
    return build_lab(tmp_path_factory.mktemp("sweep_lab"))


@pytest.fixture
def write_spec(tmp_path):
    def write(text: str, name: str = "spec.toml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path
    return write
