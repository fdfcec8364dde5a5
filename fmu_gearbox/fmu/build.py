"""Build the project's FMUs: C code behind the generic FMI layer (package.py; FMI 2.0 by
default, FMI 3.0 with ``fmi_version=3`` from the same sources and declarations), no Python
inside the archive: sources/ with the C code, linux64 (and, where mingw-w64 and wine are
present, win64) binaries, the resources a model reads.

An FMU module provides ``fmu_spec(...) -> FmuSpec``: no argument for a fixed FMU, the gear set
for the gearbox (``fmu_spec(source, overrides)``: what ``physics.params.load_gearset`` takes).
Every build is validated with fmpy; a problem fails it.  (pythonfmu stays for users' own Python components, which they build with
its own command: examples/python_component/.)

Registry: ``FIXED_FMUS`` maps an FMU name to its module for the FMUs without a gear set (Motor,
Rotor, ManeuverKinematics, ShaftJunction); a gearbox FMU is built per gear set by
``build_gearbox``.
"""

from __future__ import annotations

import importlib
import re
import shutil
from pathlib import Path

from ..errors import ParameterError, path_argument

FIXED_FMUS = {
    "Motor": "fmu_gearbox.fmu.motor",
    "Rotor": "fmu_gearbox.fmu.rotor",
    "ManeuverKinematics": "fmu_gearbox.fmu.maneuver",
    "ShaftJunction": "fmu_gearbox.fmu.junction",
}
GEARBOX_MODULE = "fmu_gearbox.fmu.gearbox"
# How this process's builds made their binaries (wrapper_note).
_NATIVE_BUILT: list = []
# What systems/ needs (fmu-gearbox build --all).
SYSTEM_GEARSETS = ("peng2022-loop", "hdbt450", "guo2014-pg-b", "guo2014-pg-a", "romax-f-stage1", "romax-f-stage2",
                   "romax-nf-stage1", "romax-nf-stage2", "eecs-row1", "eecs-row2")
# ... and on the 3-D model (PlanetaryGearbox_<name>_3d: systems/helicopter_loop_3d)
SYSTEM_GEARSETS_3D = ("peng2022-loop",)
THREE_D_SUFFIX = "_3d"
# ... and with the elastic ring (PlanetaryGearbox_<name>_elastic_ring: systems/nuclear_pump_elastic_ring),
# built with these gear-set overrides: seed 002's rim and mode count as its validation runs them
# (validation/published/seed002.py elastic_ring_rim, elastic_ring_nodal_diameters; a test holds the
# two equal), the ring held as a whole (the verdict's set-up).  An FMU of that name built otherwise
# (`build --preset hdbt450 --set ring.model=elastic` keeps the preset's derived rim and 32 nodal
# diameters) is out of date for the system, and `fmu-gearbox run` rebuilds it.
SYSTEM_GEARSETS_ELASTIC_RING = {
    "hdbt450": {"ring.model": "elastic", "ring.outer_diameter_mm": 1420.0, "elastic_ring.face_width_mm": 460.0,
                "elastic_ring.youngs_modulus_Pa": 206e9, "elastic_ring.nodal_diameters": 16},
}


def identifier(prefix: str, name: str) -> str:
    """A valid, unique model identifier: PlanetaryGearbox_peng2022_loop."""
    return prefix + "_" + re.sub(r"[^0-9A-Za-z_]", "_", name) if name else prefix


def wrapper_note() -> str:
    """How the FMUs of this process were built (for `fmu-gearbox build`)."""
    return _native_summary() if _NATIVE_BUILT else "no FMU built"


def failed_win64_checks() -> list[str]:
    """The notes of this process's builds whose win64 binary was built but failed its run under
    wine (so left out): a sign of a miscompilation or a platform difference, not of a missing tool."""
    return sorted({b.win64_failed for b in _NATIVE_BUILT if b.win64_failed})


def _native_summary() -> str:
    """'native FMUs (C, no Python inside): linux64 needs glibc >= 2.3; win64 in 14 of 14 (each ran
    under wine first)', with the reason where win64 was left out."""
    n = len(_NATIVE_BUILT)
    versions = [b.glibc for b in _NATIVE_BUILT if b.glibc]
    glibc = max(versions, key=lambda v: tuple(int(x) for x in v.split("."))) if versions else None
    with_win64 = sum(b.win64 for b in _NATIVE_BUILT)
    reasons = sorted({note for b in _NATIVE_BUILT for note in b.notes if note.startswith("win64 left out")})
    text = "native FMUs (C, no Python inside): linux64" + (f" needs glibc >= {glibc}" if glibc else "")
    text += f"; win64 in {with_win64} of {n}" + (" (each ran under wine first)" if with_win64 else "")
    return text + "".join(f"; {r}" for r in reasons)


def build_native(spec, out_dir: Path, fmi_version: int = 2, validate: bool = True) -> Path:
    """A native FMU (FMI 2.0 or 3.0 co-simulation) from its FmuSpec (package.py), validated by
    fmpy unless ``validate`` is false."""
    from . import package

    built = package.build(spec, Path(out_dir), fmi_version, validate=validate)
    _NATIVE_BUILT.append(built)
    return built.path


def fmu_variables(name: str, source: str | None = None):
    """The variable declarations of a native FMU without building it: a fixed FMU by name, or the
    gearbox of gear set `source` (name "PlanetaryGearbox"); for docs and checks."""
    if name == "PlanetaryGearbox":
        return importlib.import_module(GEARBOX_MODULE).fmu_spec(source).variables
    if name not in FIXED_FMUS:
        raise ParameterError(f"FMU {name!r}: unknown; expected PlanetaryGearbox or one of {', '.join(FIXED_FMUS)}")
    return importlib.import_module(FIXED_FMUS[name]).fmu_spec().variables


def build_gearbox(source, out_dir: Path, fmi_version: int = 2, *, overrides=None, name: str | None = None,
                  label: str | None = None, where=None, three_d: bool = False, housing=None,
                  validate: bool = True) -> Path:
    """The PlanetaryGearbox FMU of one gear set: a preset name, a file, a mapping or a GearSet, with
    optional dotted ``overrides``, resolved by ``physics.params.load_gearset`` as the Simulator
    resolves it (checked before building: a bad set is refused here, with the loader's messages,
    not inside a host).  ``name``: the model identifier's suffix; ``label``, ``where``: how messages
    name the result and each override (fmu/gearbox.py ``fmu_spec``); ``three_d``: the 3-D model
    (docs/three-d-dynamics.md); ``housing``: a flexible housing, a super-element or its .npz file
    (PlanetaryGearbox_<name>_housing; docs/housing.md); ``validate``: fmpy's validation (on by
    default; an FMU it faults is removed and the build fails)."""
    out_dir = path_argument(out_dir, "out_dir", "the folder the FMU is written to")
    spec = importlib.import_module(GEARBOX_MODULE).fmu_spec(source, overrides, name=name, label=label, where=where,
                                                             three_d=three_d, housing=housing)
    return build_native(spec, out_dir, fmi_version, validate)


def build_fixed(name: str, out_dir: Path, fmi_version: int = 2, validate: bool = True) -> Path:
    if name not in FIXED_FMUS:
        raise ParameterError(f"FMU {name!r}: unknown; expected one of {', '.join(FIXED_FMUS)}")
    out_dir = path_argument(out_dir, "out_dir", "the folder the FMU is written to")
    return build_native(importlib.import_module(FIXED_FMUS[name]).fmu_spec(), out_dir, fmi_version, validate)


def spec_of(name: str, source: str | None = None, three_d: bool = False, overrides=None):
    """The FmuSpec of a fixed FMU by name, or of the gearbox of gear set ``source`` (``three_d``:
    on the 3-D model; ``overrides``: dotted gear-set keys, as build_gearbox takes them)."""
    if name == "PlanetaryGearbox":
        return importlib.import_module(GEARBOX_MODULE).fmu_spec(source, overrides, three_d=three_d)
    if name not in FIXED_FMUS:
        raise ParameterError(f"FMU {name!r}: unknown; expected PlanetaryGearbox or one of {', '.join(FIXED_FMUS)}")
    return importlib.import_module(FIXED_FMUS[name]).fmu_spec()


def fmi_version_of(fmu: Path) -> int:
    """The FMI version (2 or 3) of a built FMU, from its modelDescription.xml (2 if unreadable):
    what a rebuild of an out-of-date FMU must keep."""
    from fmpy import read_model_description

    try:
        return 3 if str(read_model_description(str(fmu)).fmiVersion).startswith("3") else 2
    except Exception:  # noqa: BLE001 - an unreadable file is rebuilt as the default version
        return 2


def is_current(fmu: Path, name: str, source: str | None = None, three_d: bool = False, overrides=None) -> bool:
    """Whether a built FMU is what a build would make now (its GUID is derived from the content)."""
    from fmpy import read_model_description

    from .package import expected_guid

    try:
        md = read_model_description(str(fmu))
    except Exception:  # noqa: BLE001 - an unreadable file is not current
        return False
    version = 3 if md.fmiVersion.startswith("3") else 2
    return md.guid == expected_guid(spec_of(name, source, three_d, overrides), version)


def build_all(out_dir: Path, fmi_version: int = 2, validate: bool = True) -> list[Path]:
    v = validate
    return ([build_gearbox(g, out_dir, fmi_version, validate=v) for g in SYSTEM_GEARSETS]
            + [build_gearbox(g, out_dir, fmi_version, three_d=True, validate=v) for g in SYSTEM_GEARSETS_3D]
            + [build_gearbox(g, out_dir, fmi_version, overrides=o, validate=v)
               for g, o in SYSTEM_GEARSETS_ELASTIC_RING.items()]
            + [build_fixed(n, out_dir, fmi_version, v) for n in FIXED_FMUS])


def clean(out_dir: Path) -> None:
    for pattern in ("*.fmu", "*.fmu.tmp"):
        for f in Path(out_dir).glob(pattern):
            f.unlink()
    shutil.rmtree(Path(out_dir) / "__pycache__", ignore_errors=True)
