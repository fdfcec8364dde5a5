"""FmuSpec -> .fmu: a native FMI 2.0 co-simulation FMU, with no Python inside.

The archive (FMI 2.0 section 2.3)::

    modelDescription.xml        generated completely from the spec's Var list
    sources/                    every .c and .h the binary is built from, flat, with the
                                generated fmu_config.c (the C variable table and FL_CONFIG)
                                and buildDescription.xml (files, C99, -ffp-contract=off)
    binaries/linux64/<id>.so    compiled here (compile.py)
    binaries/win64/<id>.dll     when a mingw-w64 compiler is present and the DLL ran under wine
                                (crosscheck.py); otherwise left out, and the note says why
    resources/                  the spec's files

modelDescription.xml and fmu_config.c are both written from ``spec.variables`` (value reference =
index), so the XML a host reads and the table the binary checks against cannot drift.  The GUID
is derived from everything the binary is built from (sources, variable table, description,
resources): the same inputs give the same GUID, and any change gives a new one.  The zip is
written deterministically (sorted entries, fixed time stamps).

Sources are listed in FmuSpec relative to ``fmu_gearbox/csrc``; the headers they include with
``#include "name.h"`` are found in csrc's folders and copied too.  Includes must be flat (no
folder in the name): in the FMU everything sits in ``sources/``.  Every shipped .c file starts
with ``#include "fl_fpmode.h"`` and a ``#line 1`` (fp_preamble): a host compiling sources/ with its
own flags (``-O3 -march=native``, GCC's default GNU mode) gets the same floating-point results as
the shipped binary, since nothing may contract a*b+c into a fused multiply-add.

modelDescription.xml carries ``version`` (the package version) and ``generationDateAndTime``
(SOURCE_DATE_EPOCH if set, else the version's date: never the wall clock, so a rebuild of the
same sources gives the same bytes).
"""

from __future__ import annotations

import datetime
import hashlib
import math
import os
import re
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

from .. import __version__
from ..errors import ModelError
from .spec import FmuSpec
from .variables import BOOLEAN, INPUT, INTEGER, OUTPUT, PARAMETER, REAL, STRING, UNITS, Var

CSRC = Path(__file__).resolve().parent.parent / "csrc"
CONFIG_NAME = "fmu_config.c"
FPMODE_HEADER = "fl_fpmode.h"   # included first by every shipped .c file (fp_preamble)
BUILD_DESCRIPTION = "buildDescription.xml"
# How sources/ is compiled (what compile.py does, for a host that compiles it itself): the language
# and the one flag results depend on; the rest of compile.py's flags are about visibility and
# warnings.  fl_fpmode.h pins the same contraction mode for a build that leaves the flag out.
SOURCE_LANGUAGE = "C99"
SOURCE_COMPILER_OPTIONS = "-std=c99 -ffp-contract=off"
# The date written as generationDateAndTime when SOURCE_DATE_EPOCH is not set: the date of this
# package version, so that a build is reproducible (the same sources give the same bytes); set
# SOURCE_DATE_EPOCH (seconds since 1970, the reproducible-builds convention) to write another.
VERSION_DATE = "2026-12-24T00:00:00Z"
# Headers a host supplies when it compiles the sources (FMI 2.0): never shipped.
HOST_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h",
                "fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
FMI_VERSIONS = (2, 3)
# The generic FMI layer of each version (fl_layer3.c includes fl_layer.c: one engine, two surfaces;
# fl_state.c, FMU state, knows no FMI type and is compiled alike for both).
LAYER_OF = {2: ("fmi/fl_layer.c", "fmi/fl_state.c"), 3: ("fmi/fl_layer3.c", "fmi/fl_state.c")}
# Where a platform's binary goes (FMI 2.0: section 2.3; FMI 3.0: platform tuples, section 2.5.1.1).
BINARY_DIR = {2: {"linux64": "linux64", "win64": "win64"}, 3: {"linux64": "x86_64-linux", "win64": "x86_64-windows"}}
LOG_CATEGORIES = (
    ("logEvents", "what the model reports as it runs (debug logging)"),
    ("logCalls", "every FMI call with its arguments (debug logging)"),
    ("logStatusWarning", "warnings (always logged)"),
    ("logStatusDiscard", "the model ended the run (always logged)"),
    ("logStatusError", "errors, naming the variable, value or call (always logged)"),
    ("logStatusFatal", "the instance cannot be used any more (always logged)"),
)
GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"
_C_TYPE = {REAL: "FL_REAL", INTEGER: "FL_INTEGER", BOOLEAN: "FL_BOOLEAN", STRING: "FL_STRING"}
_C_CAUSALITY = {PARAMETER: "FL_PARAMETER", INPUT: "FL_INPUT", OUTPUT: "FL_OUTPUT"}
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)
_INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.MULTILINE)


@dataclass(frozen=True)
class Built:
    """A packaged FMU and how its binaries were made (one line per platform in `notes`)."""

    path: Path
    guid: str
    notes: tuple[str, ...]
    glibc: str | None      # the oldest glibc the linux64 binary runs with (None: unknown)
    win64: bool            # the FMU carries a win64 binary
    win64_failed: str | None = None   # its note when a win64 binary was built, ran and failed its check


# -- checks -----------------------------------------------------------------------------------

def check_spec(spec: FmuSpec) -> list[str]:
    """Every problem of the declarations, each naming the FMU and the variable."""
    where = f"FMU {spec.model_identifier}"
    problems = []
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", spec.model_identifier):
        problems.append(f"{where}: model identifier must be a C identifier")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", spec.model_class):
        problems.append(f"{where}: model_class {spec.model_class!r} must be the C symbol of an fl_model_class")
    names = [v.name for v in spec.variables]
    seen = set()
    for v in spec.variables:
        at = f"{where}: variable {v.name!r}"
        if v.name in seen:
            problems.append(f"{at}: declared twice")
        seen.add(v.name)
        if v.kind not in _C_TYPE:
            problems.append(f"{at}: type {v.kind!r}, expected one of {', '.join(_C_TYPE)}")
            continue
        if v.causality not in _C_CAUSALITY:
            problems.append(f"{at}: causality {v.causality!r}, expected one of {', '.join(_C_CAUSALITY)}")
        if v.unit is not None and v.unit not in UNITS:
            problems.append(f"{at}: unit {v.unit!r} has no definition in fmu/variables.py UNITS")
        if v.tunable and v.causality != PARAMETER:
            problems.append(f"{at}: only parameters can be tunable")
        if (v.min is not None or v.max is not None) and v.kind not in (REAL, INTEGER):
            problems.append(f"{at}: bounds are for Real and Integer variables only")
        if v.kind == STRING:
            if v.start is not None and not isinstance(v.start, str):
                problems.append(f"{at}: a String start value must be a str, got {v.start!r}")
        elif v.start is not None:
            start = float(v.start)
            if not math.isfinite(start):
                problems.append(f"{at}: start value {v.start!r} is not finite")
            elif v.kind == INTEGER and start != int(start):
                problems.append(f"{at}: Integer start value {v.start!r} is not an integer")
            elif (v.min is not None and start < v.min) or (v.max is not None and start > v.max):
                problems.append(f"{at}: start value {v.start!r} outside its bounds [{v.min}, {v.max}]")
        for d in v.depends_on:
            if d not in names:
                problems.append(f"{at}: depends_on names {d!r}, which is not a variable")
            elif spec.variable(d).causality != INPUT:
                problems.append(f"{at}: depends_on names {d!r}, which is not an input")
        if v.depends_on and v.causality != OUTPUT:
            problems.append(f"{at}: only outputs declare depends_on")
    return problems


# -- sources -----------------------------------------------------------------------------------

def _header_index() -> dict[str, Path]:
    """Includable file name -> path, over csrc's folders: the headers, and the .c files (the FMI 3.0
    layer includes the FMI 2.0 one).  Names must be unique: sources/ is flat."""
    index: dict[str, Path] = {}
    for path in sorted([*CSRC.glob("*/*.h"), *CSRC.glob("*/*.c")]):
        if path.name in index:
            raise ModelError(f"C header {path.name} exists twice ({index[path.name]} and {path}): an FMU's "
                             "sources/ folder is flat, so header names must be unique under fmu_gearbox/csrc")
        index[path.name] = path
    return index


def fp_preamble(name: str) -> bytes:
    """The first lines of every shipped .c file: the floating-point mode (fl_fpmode.h: no a*b+c
    contraction, whatever flags compile it), then a #line directive so that compiler messages
    give the line numbers of the file as it is in the repository."""
    return f'#include "{FPMODE_HEADER}"   /* added by fmu-gearbox\'s packager */\n#line 1 "{name}"\n'.encode()


def collect_sources(spec: FmuSpec, fmi_version: int = 2) -> dict[str, bytes]:
    """File name -> content of every source and header the binary needs (not fmu_config.c)."""
    headers = _header_index()
    files: dict[str, bytes] = {}
    origin: dict[str, Path] = {}
    pending = [CSRC / rel for rel in (*LAYER_OF[fmi_version], *spec.sources)]
    for rel in spec.sources:
        if not rel.endswith(".c"):
            raise ModelError(f"FMU {spec.model_identifier}: source {rel!r} is not a .c file (headers are found "
                             "from the #include lines)")
    while pending:
        path = pending.pop(0)
        if not path.is_file():
            raise ModelError(f"FMU {spec.model_identifier}: source file {path} does not exist")
        if path.name in files:
            if origin[path.name] != path:
                raise ModelError(f"FMU {spec.model_identifier}: two files named {path.name} ({origin[path.name]}, "
                                 f"{path}): sources/ is flat")
            continue
        text = path.read_bytes()
        if path.suffix == ".c":
            text = fp_preamble(path.name) + text
        files[path.name], origin[path.name] = text, path
        for name in _INCLUDE.findall(text.decode("utf-8", "replace")):
            if name in HOST_HEADERS:
                continue
            if "/" in name or "\\" in name:
                raise ModelError(f"{path}: #include \"{name}\": includes must be flat (\"{Path(name).name}\"), "
                                 "since an FMU's sources/ folder has no sub-folders")
            if name not in headers:
                raise ModelError(f"{path}: #include \"{name}\": no such header under {CSRC}")
            if name == "fl_fmi2_internal.h" and fmi_version == 2:
                continue   # the FMI 3.0 build's own header (fl_layer.c includes it only there)
            pending.append(headers[name])
    return files


# -- FMI 3.0 array views ---------------------------------------------------------------------

_ONE_INDEX = re.compile(r"^([^\[\]]*)\[(\d+)\]([^\[\]]*)$")


@dataclass(frozen=True)
class ArrayView:
    """An FMI 3.0 array variable over scalar outputs ``prefix[1..n]suffix`` (per-planet
    quantities): the scalars stay (the same names and value references as in FMI 2.0), the array
    is a second way to read them (fl_layer3.c expands its value reference into theirs)."""

    name: str
    kind: str
    unit: str | None
    description: str
    elements: tuple[int, ...]          # the scalars' value references, element 1 first
    depends_on: tuple[str, ...]


def array_views(spec: FmuSpec) -> list[ArrayView]:
    """The outputs named ``prefix[i]suffix`` with i = 1..n (n >= 2, one index, one type and unit)
    as arrays ``prefix suffix`` ("sun_planet[3].force" -> "sun_planet.force"), unless that name is
    taken.  Outputs only: an array of parameters would need array start values, and the master
    and the parameter sets address scalars."""
    groups: dict[tuple[str, str], list[tuple[int, int, Var]]] = {}
    for vr, v in enumerate(spec.variables):
        m = _ONE_INDEX.match(v.name)
        if m and v.causality == OUTPUT and v.kind in (REAL, INTEGER, BOOLEAN):
            groups.setdefault((m.group(1), m.group(3)), []).append((int(m.group(2)), vr, v))
    taken = {v.name for v in spec.variables}
    views = []
    for (prefix, suffix), members in groups.items():
        members.sort(key=lambda e: e[0])
        first = members[0][2]
        if ([e[0] for e in members] != list(range(1, len(members) + 1)) or len(members) < 2
                or any(e[2].kind != first.kind or e[2].unit != first.unit for e in members)
                or prefix + suffix in taken):
            continue
        what = re.sub(r"\b(planet|mesh) 1\b", r"\1 i", first.description)
        views.append(ArrayView(prefix + suffix, first.kind, first.unit,
                               f"{what} (element i = {prefix}[i]{suffix})", tuple(e[1] for e in members),
                               tuple(dict.fromkeys(d for e in members for d in e[2].depends_on))))
        taken.add(prefix + suffix)
    return views


# -- generated text --------------------------------------------------------------------------

def _c_string(text: str) -> str:
    """A C99 string literal of `text` (UTF-8; octal escapes, '?' escaped against trigraphs)."""
    out = []
    for b in text.encode("utf-8"):
        c = chr(b)
        if c in '\\"?':
            out.append("\\" + c)
        elif 32 <= b < 127:
            out.append(c)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def _c_double(x: float | None) -> str:
    """A C99 hexadecimal floating literal: exactly the value of x (NAN for None)."""
    return "NAN" if x is None else float(x).hex()


def _start(v: Var):
    if v.start is not None:
        return v.start
    return {REAL: 0.0, INTEGER: 0, BOOLEAN: False, STRING: ""}[v.kind]


def _array_tables(spec: FmuSpec) -> str:
    """The FMI 3.0 array views in C (fl_layer3.c reads them): FL3_ARRAYS[k] is the view with value
    reference n_variables + 1 + k, its elements FL3_ELEMENTS[first .. first + count - 1]."""
    views = array_views(spec)
    rows, elements = [], []
    for view in views:
        rows.append(f"    {{{len(elements)}u, {len(view.elements)}u}},   /* {view.name} */")
        elements.extend(view.elements)
    return ("\n/* FMI 3.0: the array views of per-planet outputs (value reference n_variables + 1 + k). */\n"
            f"const int FL3_N_ARRAYS = {len(views)};\n"
            "const fl_array_view FL3_ARRAYS[] = {\n" + ("\n".join(rows) or "    {0u, 0u}") + "\n};\n"
            "const unsigned int FL3_ELEMENTS[] = {" + (", ".join(f"{e}u" for e in elements) or "0u") + "};\n")


def fmu_config_c(spec: FmuSpec, guid: str, fmi_version: int = 2) -> str:
    """sources/fmu_config.c: the variable table (index = value reference) and FL_CONFIG (FMI 3.0:
    and the array views)."""
    rows = []
    for vr, v in enumerate(spec.variables):
        start = _start(v)
        number = 0.0 if v.kind == STRING else float(start)
        text = start if v.kind == STRING else ""
        rows.append(f"    /* {vr} */ {{{_c_string(v.name)}, {_C_TYPE[v.kind]}, {_C_CAUSALITY[v.causality]}, "
                    f"{int(v.tunable)}, {_c_double(number)}, {_c_string(text)}, {_c_double(v.min)}, "
                    f"{_c_double(v.max)}}},")
    return (fp_preamble(CONFIG_NAME).decode() + f"/* fmu_config.c -- generated by fmu-gearbox {__version__} from the variable declarations of "
            f"{spec.model_identifier}\n * (the same declarations as modelDescription.xml).  Do not edit. */\n"
            "#include <math.h>\n\n#include \"fl_layer.h\"\n\n"
            f"extern const fl_model_class {spec.model_class};\n\n"
            "static const fl_variable VARIABLES[] = {\n" + "\n".join(rows) + "\n};\n\n"
            f"const fl_config FL_CONFIG = {{{_c_string(spec.model_identifier)}, {_c_string(guid)}, "
            f"{len(spec.variables)}, VARIABLES, &{spec.model_class}}};\n"
            + (_array_tables(spec) if fmi_version == 3 else ""))


def _xml_number(kind: str, x) -> str:
    if kind == INTEGER:
        return str(int(x))
    if kind == BOOLEAN:
        return "true" if x else "false"
    return repr(float(x))


def generation_date() -> str:
    """generationDateAndTime: from SOURCE_DATE_EPOCH when set, else the package version's date
    (never the wall clock: the same sources must give the same FMU)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if not epoch:
        return VERSION_DATE
    try:
        when = datetime.datetime.fromtimestamp(int(epoch), tz=datetime.timezone.utc)
    except (ValueError, OverflowError, OSError) as exc:
        raise ModelError(f"SOURCE_DATE_EPOCH={epoch!r}: expected whole seconds since 1970-01-01 UTC") from exc
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


def model_description(spec: FmuSpec, guid: str, source_files: list[str], dated: bool = True,
                      fmi_version: int = 2) -> bytes:
    """modelDescription.xml (FMI 2.0 or 3.0 co-simulation), every element from the spec.  `dated`:
    write generationDateAndTime (left out where the GUID is derived: the date is not part of what
    the binary is built from)."""
    if fmi_version == 3:
        return model_description3(spec, guid, dated)
    attrs = {"fmiVersion": "2.0", "modelName": spec.model_identifier, "guid": guid, "description": spec.description,
             "version": __version__, "generationTool": f"fmu-gearbox {__version__}"}
    if dated:
        attrs["generationDateAndTime"] = generation_date()
    attrs.update({"variableNamingConvention": "structured", "numberOfEventIndicators": "0"})
    root = ET.Element("fmiModelDescription", attrs)
    cosim = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": spec.model_identifier,
        "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true",   # the layer takes any h > 0
        "canInterpolateInputs": "false",                    # inputs are held over a step
        "maxOutputDerivativeOrder": "0",
        "canRunAsynchronuously": "false",                   # (sic: FMI 2.0's spelling)
        "canBeInstantiatedOnlyOncePerProcess": "false",     # no global state
        "canNotUseMemoryManagementFunctions": "false",      # the host's allocator is used
        "canGetAndSetFMUstate": "true",
        "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false"})
    files = ET.SubElement(cosim, "SourceFiles")
    for name in source_files:
        ET.SubElement(files, "File", name=name)
    _units(root, spec)
    _log_categories(root)
    _default_experiment(root, spec)
    variables = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(spec.variables):
        sv = ET.SubElement(variables, "ScalarVariable", _variable_attributes(vr, v))
        typ = ET.SubElement(sv, v.kind)
        if v.causality != OUTPUT:
            start = _start(v)
            typ.set("start", start if v.kind == STRING else _xml_number(v.kind, start))
        if v.kind == REAL and v.unit:
            typ.set("unit", v.unit)
        for attr, bound in (("min", v.min), ("max", v.max)):
            if bound is not None:
                typ.set(attr, _xml_number(v.kind, bound))
    structure = ET.SubElement(root, "ModelStructure")
    index = {v.name: i for i, v in enumerate(spec.variables, start=1)}
    outputs = [(i, v) for i, v in enumerate(spec.variables, start=1) if v.causality == OUTPUT]
    if outputs:
        out_el = ET.SubElement(structure, "Outputs")
        for i, v in outputs:
            ET.SubElement(out_el, "Unknown", index=str(i), dependencies=" ".join(str(index[d]) for d in v.depends_on))
        # In initialization an output may depend on any parameter or input (the model is built
        # from them): no dependencies attribute = depends on all knowns (FMI 2.0, 2.2.8).
        init_el = ET.SubElement(structure, "InitialUnknowns")
        for i, _v in outputs:
            ET.SubElement(init_el, "Unknown", index=str(i))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


_FMI3_TYPE = {REAL: "Float64", INTEGER: "Int32", BOOLEAN: "Boolean", STRING: "String"}


def model_description3(spec: FmuSpec, token: str, dated: bool = True) -> bytes:
    """modelDescription.xml for FMI 3.0 co-simulation from the same declarations as FMI 2.0: the
    same value references (index in spec.variables), Real -> Float64, Integer -> Int32, the same
    scalar names (a system can swap versions without renaming), and per-planet outputs also as
    arrays (array_views: "sun_planet.force" with Dimension n, value references after ``time``).
    FMI 3.0 asks for one independent variable: ``time`` [s], value reference len(spec.variables)
    (fl_layer3.c answers it).  The source files are in sources/buildDescription.xml (FMI 3.0 has
    no SourceFiles element)."""
    attrs = {"fmiVersion": "3.0", "modelName": spec.model_identifier, "instantiationToken": token,
             "description": spec.description, "version": __version__, "generationTool": f"fmu-gearbox {__version__}"}
    if dated:
        attrs["generationDateAndTime"] = generation_date()
    attrs["variableNamingConvention"] = "structured"
    root = ET.Element("fmiModelDescription", attrs)
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": spec.model_identifier,
        "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",   # no global state
        "canGetAndSetFMUState": "true",
        "canSerializeFMUState": "true",
        "providesDirectionalDerivative": "false",
        "providesAdjointDerivatives": "false",
        "providesPerElementDependencies": "false",
        "canHandleVariableCommunicationStepSize": "true",   # the layer takes any h > 0
        "maxOutputDerivativeOrder": "0",
        "providesIntermediateUpdate": "false",
        "mightReturnEarlyFromDoStep": "false",              # every step completes
        "canReturnEarlyAfterIntermediateUpdate": "false",
        "hasEventMode": "false",
        "providesEvaluateDiscreteStates": "false"})
    _units(root, spec)
    _log_categories(root)
    _default_experiment(root, spec)
    variables = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(spec.variables):
        el = ET.SubElement(variables, _FMI3_TYPE[v.kind], _variable_attributes(vr, v))
        if v.causality != OUTPUT:
            start = _start(v)
            if v.kind == STRING:
                ET.SubElement(el, "Start", value=start)
            else:
                el.set("start", _xml_number(v.kind, start))
        if v.kind == REAL and v.unit:
            el.set("unit", v.unit)
        for attr, bound in (("min", v.min), ("max", v.max)):
            if bound is not None:
                el.set(attr, _xml_number(v.kind, bound))
    ET.SubElement(variables, "Float64", name="time", valueReference=str(len(spec.variables)),
                  description="simulation time (the current communication point)", causality="independent",
                  variability="continuous", unit="s")
    views = array_views(spec)
    for k, view in enumerate(views):
        el = ET.SubElement(variables, _FMI3_TYPE[view.kind], {
            "name": view.name, "valueReference": str(len(spec.variables) + 1 + k), "description": view.description,
            "causality": OUTPUT, "variability": "continuous" if view.kind == REAL else "discrete",
            "initial": "calculated"})
        if view.unit:
            el.set("unit", view.unit)
        ET.SubElement(el, "Dimension", start=str(len(view.elements)))
    structure = ET.SubElement(root, "ModelStructure")
    vr_of = {v.name: i for i, v in enumerate(spec.variables)}
    outputs = [(i, v.depends_on) for i, v in enumerate(spec.variables) if v.causality == OUTPUT]
    outputs += [(len(spec.variables) + 1 + k, view.depends_on) for k, view in enumerate(views)]
    for i, depends_on in outputs:
        ET.SubElement(structure, "Output", valueReference=str(i),
                      dependencies=" ".join(str(vr_of[d]) for d in depends_on))
    for i, _d in outputs:   # no dependencies attribute: may depend on every known (as in FMI 2.0)
        ET.SubElement(structure, "InitialUnknown", valueReference=str(i))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _variable_attributes(vr: int, v) -> dict:
    """The attributes a variable has in both FMI versions' model descriptions (the same value
    references in both)."""
    attrs = {"name": v.name, "valueReference": str(vr), "description": v.description,
             "causality": v.causality, "variability": v.variability}
    if v.causality == PARAMETER:
        attrs["initial"] = "exact"
    elif v.causality == OUTPUT:
        attrs["initial"] = "calculated"   # computed by the model: no start value
    return attrs


def _units(root: ET.Element, spec: FmuSpec) -> None:
    used_units = sorted({v.unit for v in spec.variables if v.kind == REAL and v.unit}
                        | ({"s"} if root.get("fmiVersion") == "3.0" else set()))
    if used_units:
        units = ET.SubElement(root, "UnitDefinitions")
        for name in used_units:
            exps = dict(UNITS[name])
            factor = exps.pop("factor", None)
            base = ET.SubElement(ET.SubElement(units, "Unit", name=name), "BaseUnit",
                                 {k: str(e) for k, e in exps.items()})
            if factor is not None:
                base.set("factor", repr(factor))


def _log_categories(root: ET.Element) -> None:
    cats = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", name=name, description=text)


def _default_experiment(root: ET.Element, spec: FmuSpec) -> None:
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=repr(float(spec.default_stop_s)),
                  stepSize=repr(float(spec.default_step_s)))


def build_description(spec: FmuSpec, c_files: list[str], fmi_version: str = "3.0") -> bytes:
    """sources/buildDescription.xml (FMI 3.0, section 2.4.7): the C files to compile, the
    language and the flags results depend on, libm.  FMI 3.0 importers read it; in an FMI 2.0
    FMU (whose modelDescription lists the files in SourceFiles) it is there for a person or a
    build script to read: FMI 2.0 has no place for compiler flags."""
    root = ET.Element("fmiBuildDescription", fmiVersion=fmi_version)
    config = ET.SubElement(root, "BuildConfiguration", modelIdentifier=spec.model_identifier,
                           description="the C99 sources of this FMU; compiled here with "
                                       "-O2 -std=c99 -ffp-contract=off -fvisibility=hidden")
    files = ET.SubElement(config, "SourceFileSet", language=SOURCE_LANGUAGE, compilerOptions=SOURCE_COMPILER_OPTIONS)
    for name in c_files:
        ET.SubElement(files, "SourceFile", name=name)
    ET.SubElement(config, "Library", name="m", description="libm (C99 <math.h>); part of the C library on Windows")
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def derive_guid(spec: FmuSpec, sources: dict[str, bytes], resources: dict[str, bytes], fmi_version: int = 2) -> str:
    """A GUID (FMI 3.0: the instantiation token) determined by what the FMU is built from (the same
    content, the same GUID; the FMI 2.0 and 3.0 FMUs of one spec differ in their description and
    layer, so in their GUIDs too)."""
    h = hashlib.sha256()
    parts = {"modelDescription.xml": model_description(spec, GUID_PLACEHOLDER, sorted(sources), dated=False,
                                                       fmi_version=fmi_version),
             CONFIG_NAME: fmu_config_c(spec, GUID_PLACEHOLDER, fmi_version).encode(),
             **{f"sources/{k}": v for k, v in sources.items()}, **{f"resources/{k}": v for k, v in resources.items()}}
    for name in sorted(parts):
        h.update(name.encode() + b"\0" + len(parts[name]).to_bytes(8, "little") + parts[name])
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "fmu-gearbox:" + h.hexdigest())) + "}"


def expected_guid(spec: FmuSpec, fmi_version: int = 2) -> str:
    """The GUID a build of this spec gets now, without building (a built FMU whose GUID differs is
    out of date: its sources, declarations or resources changed since)."""
    return derive_guid(spec, collect_sources(spec, fmi_version), _resource_bytes(spec), fmi_version)


# -- the archive -----------------------------------------------------------------------------

def _resource_bytes(spec: FmuSpec) -> dict[str, bytes]:
    out = {}
    for name, content in spec.resources.items():
        if Path(name).is_absolute() or ".." in Path(name).parts:
            raise ModelError(f"FMU {spec.model_identifier}: resource name {name!r} must be a relative path inside resources/")
        out[name] = content.encode("utf-8") if isinstance(content, str) else bytes(content)
    return out


def _write_zip(path: Path, entries: dict[str, bytes]) -> None:
    tmp = path.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, entries[name])
    tmp.replace(path)


def validate_with_fmpy(path: Path) -> list[str]:
    """fmpy's validation of a built FMU (XML schema, names, structure, start values, units)."""
    from fmpy.validation import validate_fmu

    return list(validate_fmu(str(path)))


def build(spec: FmuSpec, out_dir: Path, fmi_version: int = 2, validate: bool = True) -> Built:
    """Build, package and validate one native FMU (FMI 2.0 or 3.0 co-simulation) into
    out_dir/<model identifier>.fmu (``validate=False``: without fmpy's validation, which parses
    every variable name and takes about 2 s of a gearbox build)."""
    from . import compile as cc
    from . import crosscheck

    if fmi_version not in FMI_VERSIONS:
        raise ModelError(f"FMI version {fmi_version!r}: expected one of {', '.join(map(str, FMI_VERSIONS))}")
    problems = check_spec(spec)
    if problems:
        raise ModelError(problems[0] if len(problems) == 1 else "\n".join(problems))
    sources = collect_sources(spec, fmi_version)
    resources = _resource_bytes(spec)
    guid = derive_guid(spec, sources, resources, fmi_version)
    sources[CONFIG_NAME] = fmu_config_c(spec, guid, fmi_version).encode()
    c_files = [n for n in (Path(p).name for p in (*LAYER_OF[fmi_version], *spec.sources))] + [CONFIG_NAME]
    entries = {"modelDescription.xml": model_description(spec, guid, c_files, fmi_version=fmi_version)}
    entries.update({f"sources/{k}": v for k, v in sources.items()})
    entries[f"sources/{BUILD_DESCRIPTION}"] = build_description(spec, c_files)
    entries.update({f"resources/{k}": v for k, v in resources.items()})
    notes, glibc, has_win64, win64_failed = [], None, False, None
    with tempfile.TemporaryDirectory(prefix="fmu_gearbox_native_") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        for name, data in sources.items():
            (src / name).write_bytes(data)
        c_paths = [src / n for n in c_files]
        linux = cc.compile_linux64(c_paths, src, Path(tmp) / f"{spec.model_identifier}.so", fresh=(CONFIG_NAME,))
        entries[f"binaries/{BINARY_DIR[fmi_version]['linux64']}/{spec.model_identifier}.so"] = linux.path.read_bytes()
        notes.append(linux.note)
        glibc = cc.glibc_requirement(linux.path)
        win = cc.compile_win64(c_paths, src, Path(tmp) / f"{spec.model_identifier}.dll", fresh=(CONFIG_NAME,))
        if win.path is None:
            notes.append(win.note)
        else:
            res_dir = Path(tmp) / "resources"
            res_dir.mkdir()
            for name, data in resources.items():
                (res_dir / name).parent.mkdir(parents=True, exist_ok=True)
                (res_dir / name).write_bytes(data)
            check = crosscheck.win64_against_linux64(spec, guid, linux.path, win.path, res_dir, fmi_version)
            if check.ok:
                entries[f"binaries/{BINARY_DIR[fmi_version]['win64']}/{spec.model_identifier}.dll"] = win.path.read_bytes()
                notes.append(f"{win.note}; {check.note}")
                has_win64 = True
            else:
                notes.append(f"win64 left out: {'it failed its check: ' if check.ran else ''}{check.note}")
                if check.ran:
                    win64_failed = notes[-1]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{spec.model_identifier}.fmu"
    _write_zip(path, entries)
    problems = validate_with_fmpy(path) if validate else []
    if problems:
        path.unlink()   # an invalid FMU must not be picked up as built
        raise ModelError(f"{path}: fmpy validation found {len(problems)} problem(s):\n" + "\n".join(problems))
    return Built(path, guid, tuple(notes), glibc, has_win64, win64_failed)
