"""The project's own FMI 2.0 wrapper (fmi2_bridge.c), compiled at build time.

``bridge_library()`` compiles fmi2_bridge.c once per process against the running Python (its
headers, and its shared libpython where it has one, so that a host without Python can load the
FMU too) and the FMI 2.0 headers fmpy ships.  Without a C compiler it returns None with the
reason, and the build keeps pythonfmu's prebuilt wrapper (``fmu-gearbox build`` says so).

Only Linux and macOS binaries are built (the running platform's); a Windows FMU keeps
pythonfmu's DLL.
"""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

SOURCE = Path(__file__).with_name("fmi2_bridge.c")
_CACHE: dict[str, tuple[bytes | None, str]] = {}


def platform_folder() -> str | None:
    """The FMI binaries folder of this platform (linux64, darwin64), None where we do not build."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    return {"Linux": "linux" + bits, "Darwin": "darwin" + bits}.get(platform.system())


def _compile_command(cc: str, out: Path) -> list[str]:
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    cmd = [cc, "-shared", "-fPIC", "-O2", "-Wall", "-I", sysconfig.get_paths()["include"],
           "-I", str(headers), str(SOURCE), "-o", str(out)]
    if sysconfig.get_config_var("Py_ENABLE_SHARED"):
        libdir = sysconfig.get_config_var("LIBDIR")
        version = sysconfig.get_config_var("LDVERSION") or sysconfig.get_python_version()
        cmd += [f"-L{libdir}", f"-lpython{version}", f"-Wl,-rpath,{libdir}"]
        soname = sysconfig.get_config_var("INSTSONAME")
        if soname:
            cmd.insert(1, f'-DBRIDGE_LIBPYTHON="{soname}"')
    if platform.system() == "Linux":
        cmd.append("-ldl")
    elif platform.system() == "Darwin":
        cmd += ["-undefined", "dynamic_lookup"]
    return cmd


def bridge_library() -> tuple[bytes | None, str]:
    """(shared-library bytes or None, a note: how it was built or why not)."""
    if "bridge" in _CACHE:
        return _CACHE["bridge"]
    if os.environ.get("FMU_GEARBOX_WRAPPER", "native") == "pythonfmu":
        result = (None, "FMU_GEARBOX_WRAPPER=pythonfmu: pythonfmu's prebuilt wrapper")
    elif platform_folder() is None:
        result = (None, f"no native wrapper for {platform.system()}: pythonfmu's prebuilt wrapper")
    else:
        cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
        if cc is None:
            result = (None, "no C compiler (cc, gcc, clang or $CC) found: pythonfmu's prebuilt wrapper, "
                            "which reports failures as fmi2Fatal/fmi2Discard instead of fmi2Error")
        else:
            with tempfile.TemporaryDirectory(prefix="fmu_gearbox_bridge_") as folder:
                out = Path(folder) / "fmi2_bridge.so"
                cmd = _compile_command(cc, out)
                proc = subprocess.run(cmd, capture_output=True, text=True)
                if proc.returncode != 0:
                    result = (None, f"compiling {SOURCE.name} failed ({' '.join(cmd)}):\n{proc.stderr.strip()}\n"
                                    "using pythonfmu's prebuilt wrapper")
                else:
                    result = (out.read_bytes(), f"native wrapper compiled with {Path(cc).name}")
    _CACHE["bridge"] = result
    return result


def python_paths() -> str:
    """sys.path entries a host without Python needs to import fmu_gearbox and its dependencies
    (written to resources/bridge_paths.txt; a Python host ignores them)."""
    paths = {sysconfig.get_paths()[k] for k in ("purelib", "platlib")}
    import fmu_gearbox

    paths.add(str(Path(fmu_gearbox.__file__).resolve().parent.parent))
    return "\n".join(sorted(paths)) + "\n"
