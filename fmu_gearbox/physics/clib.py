"""The compiled physics library (fmu_gearbox/csrc/model/*.c, built at install into
``fmu_gearbox/_gearcore*.so``), loaded once per process with ctypes.

The Python simulator, the machine and maneuver models' compiled paths and the FMU binaries all
run the same C sources; this module only finds and loads the library and declares nothing
itself: each binding module (``dynamics/cmodel.py``, ``cmachines.py``, ``cmaneuver.py``)
declares the functions it calls with :func:`function`.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
from pathlib import Path

from ..errors import ModelError

PACKAGE = Path(__file__).resolve().parent.parent
SOURCES = (PACKAGE / "csrc" / "model", PACKAGE / "csrc" / "cosim", PACKAGE / "csrc" / "runlog")
ERRLEN = 4096          # GM_ERRLEN in gm_api.h
_LIB: ctypes.CDLL | None = None


def library_path() -> Path:
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = PACKAGE / f"_gearcore{suffix}"
        if path.exists():
            return path
    raise ModelError("the compiled gear model (fmu_gearbox/_gearcore*.so) is missing: install the package "
                     "with a C compiler available (pip install ., or `make native` in a checkout)")


def _stale(path: Path) -> list[str]:
    """Sources newer than the library (a checkout edited since the last build)."""
    built = path.stat().st_mtime
    return [p.name for folder in SOURCES for p in sorted(folder.glob("*.[ch]")) if p.stat().st_mtime > built]


def library() -> ctypes.CDLL:
    """The loaded library (loaded on first use)."""
    global _LIB
    if _LIB is None:
        path = library_path()
        newer = _stale(path)
        if newer:
            raise ModelError(f"the compiled gear model {path.name} is older than its sources "
                             f"({', '.join(newer[:3])}{' ...' if len(newer) > 3 else ''}): run `make native`")
        _LIB = ctypes.CDLL(str(path))
    return _LIB


def function(name: str, restype, *argtypes):
    """A library function with its ctypes signature."""
    f = getattr(library(), name)
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


def error_buffer() -> ctypes.Array:
    return ctypes.create_string_buffer(ERRLEN)


def message(buffer: ctypes.Array) -> str:
    return buffer.value.decode("utf-8", "replace")
