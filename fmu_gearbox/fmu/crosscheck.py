"""A win64 binary goes into an FMU only after it ran: the build drives it under wine with a small C
host (``csrc/host/fl_check_host.c``), drives the linux64 binary with the same host compiled
natively, and compares the two.

The run: instantiate (resources given as a ``file:///Z:/...`` URI, so the Windows path decoding is
exercised), initialize with every Real input set to ``start + 0.25 (k + 1)`` (k = its position;
clipped into its bounds, so that the inputs are not all zero), ``STEPS`` steps of the FMU's default
step, read every Real output.  The call statuses must be identical and each output must agree to
``RELATIVE_TOLERANCE`` of the largest |value| among the outputs of its unit (``_unit_scales``):
the same C code with the same flags, but another C library (glibc against the mingw/msvcrt
runtime), whose transcendental functions may differ in the last bit, and the dynamics carry such
differences on.  (Against each output's own size, an output at round-off of zero failed a correct
binary: hdbt450's 3-D elastic-ring FMU on a housing, an output of -9.5e-11 with its last digits
2e-9 of itself apart.)  Measured: ShaftJunction 0, PlanetaryGearbox_peng2022_loop
7.3e-12 at most over its 134 outputs; 1e-9 leaves a margin of 100 and still catches a real
miscompilation or ABI mistake (a wrong value, not a last-bit one).

Wine keeps one prefix (its fake Windows folder) under the user's cache folder, made on first use
(about 7 s); later runs take a fraction of a second.
"""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from .compile import compile_host
from .spec import FmuSpec
from .variables import INPUT, OUTPUT, REAL

HOST_SOURCE = Path(__file__).resolve().parent.parent / "csrc" / "host" / "fl_check_host.c"
# the same host for FMI 3.0 FMUs (fmi3* calls; the resources as a native path, not a URI)
HOST_SOURCES = {2: HOST_SOURCE, 3: HOST_SOURCE.with_name("fl_check_host3.c")}
STEPS = 10
RELATIVE_TOLERANCE = 1e-9
WINE_TIMEOUT_S = 300


@dataclass(frozen=True)
class Check:
    ok: bool
    note: str
    ran: bool = True     # False: nothing to run it with (no wine), so no verdict on the binary


@dataclass(frozen=True)
class HostRun:
    returncode: int
    statuses: list[str]
    outputs: dict[int, float]
    strings: dict[int, str]
    text: str


def wine() -> str | None:
    """The wine launcher able to run a win64 program (Debian's wine64 package puts it outside PATH)."""
    for name in ("wine64", "wine"):
        if shutil.which(name):
            return shutil.which(name)
    return "/usr/lib/wine/wine64" if Path("/usr/lib/wine/wine64").is_file() else None


def wine_environment() -> dict[str, str]:
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fmu-gearbox" / "wine-prefix"
    cache.parent.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}   # console program: no window system
    env.update(WINEPREFIX=str(cache), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    return env


def check_inputs(spec: FmuSpec) -> dict[int, float]:
    """Value reference -> the value each Real input gets in the cross-check run."""
    values = {}
    for k, (vr, v) in enumerate((vr, v) for vr, v in enumerate(spec.variables) if v.causality == INPUT and v.kind == REAL):
        x = float(v.start or 0.0) + 0.25 * (k + 1)
        if v.max is not None:
            x = min(x, v.max)
        if v.min is not None:
            x = max(x, v.min)
        values[vr] = x
    return values


def _parse(returncode: int, stdout: str, stderr: str) -> HostRun:
    statuses, outputs, strings = [], {}, {}
    for line in stdout.splitlines():
        parts = line.split(" ", 2)
        if parts[0] == "status":
            statuses.append(" ".join(parts[1:]))
        elif parts[0] == "output" and len(parts) == 3 and parts[1].startswith("s"):
            strings[int(parts[1][1:])] = parts[2]
        elif parts[0] == "output" and len(parts) == 3:
            outputs[int(parts[1])] = float(parts[2])
    return HostRun(returncode, statuses, outputs, strings, (stdout + stderr).strip())


def run_host(command: list[str], library: Path, guid: str, resource_uri: str, step_s: float,
             inputs: dict[int, float], outputs: list[int | str], env: dict[str, str] | None = None,
             steps: int = STEPS) -> HostRun:
    """One run of the check host; `outputs`: Real value references, or "s<vr>" for a String."""
    args = [str(library), guid, resource_uri, repr(step_s), str(steps),
            ",".join(f"{vr}={x!r}" for vr, x in inputs.items()) or "-", ",".join(map(str, outputs)) or "-"]
    # Output into files, not pipes: wine's wineserver inherits the host's stdout and lingers for
    # seconds after the program ends, which would hold a pipe (and this call) open that long.
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.run([*command, *args], stdout=out, stderr=err, stdin=subprocess.DEVNULL, env=env,
                              timeout=WINE_TIMEOUT_S)
        out.seek(0)
        err.seek(0)
        return _parse(proc.returncode, out.read(), err.read())


def _unit_scales(linux: HostRun, variables) -> dict[int, float]:
    """Each output's scale: the largest |value| linux64 gave among the outputs of its unit.  An
    output that sits at round-off of zero (a tilt of a planar load, a balanced force) differs
    between the C libraries in its leading digits; measured against its own size it would fail
    a correct binary, against the size of its kind (every output in metres, in newtons) it shows
    a real difference only.  Outputs without a unit are their own scale."""
    if variables is None:
        return {}
    largest: dict[str, float] = {}
    for vr, a in linux.outputs.items():
        unit = variables[vr].unit
        if unit:
            largest[unit] = max(largest.get(unit, 0.0), abs(a))
    return {vr: largest[variables[vr].unit] for vr in linux.outputs if variables[vr].unit}


def compare(linux: HostRun, windows: HostRun, variables=None) -> tuple[bool, str]:
    """Whether the two runs agree (the same call statuses, every output to RELATIVE_TOLERANCE of
    its scale: _unit_scales), and a note.  ``variables``: the FMU's variables by value reference,
    to name outputs and take their units (None: by value reference, each output its own scale)."""
    if windows.statuses != linux.statuses or windows.returncode != linux.returncode:
        return False, (f"the win64 binary's calls differ from linux64's under wine: win64 {windows.statuses} "
                       f"(exit {windows.returncode}), linux64 {linux.statuses} (exit {linux.returncode}); "
                       f"win64 output:\n{windows.text[-1500:]}")
    scales = _unit_scales(linux, variables)

    def name(vr: int) -> str:
        return f"output {variables[vr].name} (value reference {vr})" if variables is not None else f"output {vr}"

    worst = 0.0
    for vr, a in linux.outputs.items():
        b = windows.outputs.get(vr)
        if b is None:
            return False, f"the win64 binary gave no value for {name(vr)}"
        scale = max(abs(a), abs(b), scales.get(vr, 0.0))
        rel = abs(a - b) / scale if scale else 0.0
        if not rel <= RELATIVE_TOLERANCE:
            return False, (f"{name(vr)}: win64 {b!r} vs linux64 {a!r} (difference {rel:.2e} of the largest "
                           f"|value| of its unit)")
        worst = max(worst, rel)
    n = len(linux.outputs)
    return True, (f"ran under wine: {STEPS} steps, {n} output{'s' * (n != 1)} equal to linux64's "
                  f"(largest difference {worst:.1e} of its unit's largest |value|)")


_HOSTS: dict[tuple[bool, int], Path] = {}


def _host(win64: bool, fmi_version: int = 2) -> Path:
    """The check host for linux64 or win64 and an FMI version, compiled once per process (it does
    not depend on the FMU)."""
    key = (win64, fmi_version)
    if key not in _HOSTS:
        folder = Path(tempfile.mkdtemp(prefix="fmu_gearbox_check_host_"))
        atexit.register(shutil.rmtree, folder, True)
        source = HOST_SOURCES[fmi_version]
        _HOSTS[key] = compile_host(source, folder / (source.stem + (".exe" if win64 else "")), win64)
    return _HOSTS[key]


def win64_against_linux64(spec: FmuSpec, guid: str, linux_so: Path, win_dll: Path, resources: Path,
                          fmi_version: int = 2) -> Check:
    launcher = wine()
    if launcher is None:
        return Check(False, "no wine to run it (Debian: wine64; `make win64` installs it)", ran=False)
    inputs = check_inputs(spec)
    outputs = [vr for vr, v in enumerate(spec.variables) if v.causality == OUTPUT and v.kind == REAL]
    host, host_exe = _host(False, fmi_version), _host(True, fmi_version)
    # FMI 2.0 hands over a file URI, FMI 3.0 a native path
    linux_location = resources.resolve().as_uri() + "/" if fmi_version == 2 else str(resources.resolve()) + "/"
    linux = run_host([str(host)], linux_so, guid, linux_location, spec.default_step_s, inputs, outputs)
    if linux.returncode != 0:
        return Check(False, f"the linux64 binary failed the cross-check run itself:\n{linux.text[-1500:]}")
    windows_path = "Z:" + str(resources.resolve()).replace(os.sep, "/") + "/"
    windows_uri = "file:///Z:" + quote(windows_path[2:]) if fmi_version == 2 else windows_path
    try:
        windows = run_host([launcher, str(host_exe)], win_dll, guid, windows_uri, spec.default_step_s, inputs,
                           outputs, env=wine_environment())
    except subprocess.TimeoutExpired:
        return Check(False, f"wine did not finish the cross-check run in {WINE_TIMEOUT_S} s")
    ok, note = compare(linux, windows, spec.variables)
    return Check(ok, note)
