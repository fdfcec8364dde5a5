"""A small, declarative schema for parameter tables: every key with type, unit, bounds, description.

The same ``Field`` records drive validation (here), the README's parameter table and, later, the
FMU variable registration, so a parameter is described exactly once.

Validation follows FMPy's habit: checkers *return* a list of problems and the caller decides to
raise, so a user sees every mistake in a file at once.  Each problem names the file, the section
and the key, e.g. ``peng.toml: [sun] mass_kg: must be > 0, got -1.0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from ..errors import closest, did_you_mean  # noqa: F401 - did_you_mean re-exported: schema.did_you_mean is imported by others

# Value kinds a Field can take.
INT = "int"
FLOAT = "float"
BOOL = "bool"
STR = "str"
FLOAT_OR_PAIR = "float_or_pair"  # a number, or a [a, b] pair of numbers
FLOAT_LIST = "float_list"  # a list of numbers
MEMBER_TABLE = "member_table"  # an inline table {sun = .., planet = .., ring = ..} of numbers


@dataclass(frozen=True)
class Field:
    """One key of a parameter table.

    ``minimum``/``maximum`` are inclusive bounds unless ``exclusive_minimum`` /
    ``exclusive_maximum`` say otherwise; they apply to every number inside pairs, lists and
    member tables too.
    """

    key: str
    kind: str
    unit: str
    description: str
    default: Any = None
    required: bool = False
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: tuple[str, ...] = ()
    members: tuple[str, ...] = ("sun", "planet", "ring")  # keys of a MEMBER_TABLE

    def bounds_text(self) -> str:
        parts = []
        if self.minimum is not None:
            parts.append(("> " if self.exclusive_minimum else ">= ") + f"{self.minimum:g}")
        if self.maximum is not None:
            parts.append(("< " if self.exclusive_maximum else "<= ") + f"{self.maximum:g}")
        if self.choices:
            parts.append("one of " + ", ".join(repr(c) for c in self.choices))
        return " and ".join(parts)


@dataclass(frozen=True)
class Section:
    """A TOML table: its name as written in the file (``sun``, ``mesh.sun_planet``) and its keys."""

    name: str
    fields: tuple[Field, ...]
    description: str = ""
    # Pairs of keys of which at most one may be given (e.g. inertia_over_r2_kg / inertia_kgm2).
    exclusive: tuple[tuple[str, str], ...] = field(default=())

    def field_map(self) -> dict[str, Field]:
        return {f.key: f for f in self.fields}


def _is_number(value: Any) -> bool:
    # bool is an int subclass in Python; `true` is never a valid number in a gear-set file.
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_number(value: Any, f: Field, where: str, integer: bool = False) -> list[str]:
    if not _is_number(value):
        expected = "an integer" if integer else "a number"
        return [f"{where}: must be {expected}, got {type(value).__name__} {value!r}"]
    if integer and not isinstance(value, int):
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            pass  # 30.0 is accepted as 30, it is unambiguous
        else:
            return [f"{where}: must be an integer, got {value!r}"]
    if isinstance(value, float) and not math.isfinite(value):
        return [f"{where}: must be finite, got {value!r}"]
    problems = []
    if f.minimum is not None:
        if value < f.minimum or (f.exclusive_minimum and value == f.minimum):
            op = ">" if f.exclusive_minimum else ">="
            problems.append(f"{where}: must be {op} {f.minimum:g}, got {value!r}")
    if f.maximum is not None:
        if value > f.maximum or (f.exclusive_maximum and value == f.maximum):
            op = "<" if f.exclusive_maximum else "<="
            problems.append(f"{where}: must be {op} {f.maximum:g}, got {value!r}")
    return problems


def check_value(value: Any, f: Field, where: str) -> list[str]:
    """Problems with one value against its field (empty list: the value is valid)."""
    if f.kind == INT:
        return _check_number(value, f, where, integer=True)
    if f.kind == FLOAT:
        return _check_number(value, f, where)
    if f.kind == BOOL:
        return [] if isinstance(value, bool) else [f"{where}: must be true or false, got {value!r}"]
    if f.kind == STR:
        if not isinstance(value, str):
            return [f"{where}: must be a string, got {type(value).__name__} {value!r}"]
        if f.choices and value not in f.choices:
            return [f"{where}: must be {f.bounds_text()}, got {value!r}{did_you_mean(value, f.choices)}"]
        return []
    if f.kind == FLOAT_OR_PAIR:
        if isinstance(value, list):
            if len(value) != 2:
                return [f"{where}: a list must have exactly 2 numbers [x, y], got {len(value)}"]
            return [p for i, v in enumerate(value) for p in _check_number(v, f, f"{where}[{i}]")]
        return _check_number(value, f, where)
    if f.kind == FLOAT_LIST:
        if not isinstance(value, list):
            return [f"{where}: must be a list of numbers, got {type(value).__name__} {value!r}"]
        return [p for i, v in enumerate(value) for p in _check_number(v, f, f"{where}[{i}]")]
    if f.kind == MEMBER_TABLE:
        if not isinstance(value, Mapping):
            return [f"{where}: must be a table like {{ sun = .., planet = .., ring = .. }}, got {value!r}"]
        problems = []
        for k, v in value.items():
            if k not in f.members:
                problems.append(f"{where}: unknown member '{k}'{did_you_mean(k, f.members)}; "
                                f"expected {', '.join(f.members)}")
            else:
                problems.extend(_check_number(v, f, f"{where}.{k}"))
        return problems
    raise AssertionError(f"unknown field kind {f.kind}")  # a schema bug, not a user error


def check_section(table: Any, section: Section, source: str) -> list[str]:
    """Problems of one TOML table: unknown keys, wrong types, bounds, missing required keys."""
    label = f"{source}: [{section.name}]"
    if not isinstance(table, Mapping):
        return [f"{label}: must be a table, got {type(table).__name__} {table!r}"]
    fields = section.field_map()
    problems = []
    misspelt = set()    # required keys an unknown key is the likely spelling of: one line, not two
    for key, value in table.items():
        if key not in fields:
            close = closest(key, list(fields))
            if close is not None and fields[close].required and close not in table:
                misspelt.add(close)
                problems.append(f"{label} {key}: unknown key (did you mean '{close}'? it is required and missing)")
            else:
                problems.append(f"{label} {key}: unknown key{did_you_mean(key, list(fields))}")
            continue
        problems.extend(check_value(value, fields[key], f"{label} {key}"))
    for f in section.fields:
        if f.required and f.key not in table and f.key not in misspelt:
            problems.append(f"{label} {f.key}: required key is missing ({f.description}, {f.unit})")
    for a, b in section.exclusive:
        if a in table and b in table:
            problems.append(f"{label} {a}, {b}: give one of the two, not both")
    return problems


def with_defaults(table: Mapping[str, Any], section: Section) -> dict[str, Any]:
    """The table completed with the fields' defaults (after it has been checked)."""
    out = {f.key: f.default for f in section.fields}
    out.update(table)
    return out


def _default_text(f: Field) -> str:
    if f.required:
        return "**required**"
    if f.default is None:
        return "derived / off"
    if isinstance(f.default, bool):
        return "true" if f.default else "false"
    if isinstance(f.default, str):
        return f'"{f.default}"' if f.default else '""'
    return f"{f.default:g}" if isinstance(f.default, (int, float)) else repr(f.default)


def markdown_reference(sections: Sequence[Section]) -> str:
    """The parameter reference as Markdown tables, one per section (docs/parameters.md)."""
    out = []
    for s in sections:
        title = s.name if s.name == "top level" else f"[{s.name}]"
        out.append(f"### {title}\n")
        if s.description:
            out.append(s.description + "\n")
        out.append("| key | type | unit | default | bounds | description |")
        out.append("|---|---|---|---|---|---|")
        for f in s.fields:
            desc = f.description.replace("|", "\\|")
            out.append(f"| `{f.key}` | {f.kind} | {f.unit} | {_default_text(f)} | "
                       f"{f.bounds_text()} | {desc} |")
        for a, b in s.exclusive:
            out.append(f"\n`{a}` and `{b}` are alternatives: give at most one.")
        out.append("")
    return "\n".join(out)


# The elastic ring's out-of-plane keys (physics/ring_out_of_plane.py, docs/elastic-ring.md "Out of plane
# and in the 3-D modal model"): the section and support keys are read from [elastic_ring] by the 3-D
# modal model, and by the 3-D time-domain model (Simulator, `simulate --3d`, `build --3d`) when
# `out_of_plane` puts the ring's out-of-plane modes in it (physics/params.py's ELASTIC_RING_SECTION
# appends them).  Off by default: a 3-D elastic-ring run of a file without the key is the run it was
# (docs/elastic-ring.md "In the 3-D model" says why).
ELASTIC_RING_OUT_OF_PLANE_FIELDS = (
    Field("out_of_plane", BOOL, "-", "3-D time domain (Simulator with three_d, `simulate --3d`, `build --3d`): "
          "the ring's free out-of-plane modes (bending with twist) after its in-plane ones, loaded by the helical "
          "meshes' axial forces and tilting moments, with the ring's axial deflection and twist at each planet's "
          "mesh point as outputs; one helix, no face slices; ignored by the planar model (a SimulationOptions "
          "ring_out_of_plane of True or False overrides it)", default=False),
    Field("poissons_ratio", FLOAT, "-", "Poisson's ratio of the rim: its shear modulus G = E / (2 (1 + nu)) "
          "sets the torsional stiffness GJ of the out-of-plane modes (3-D modal model; 3-D time domain with out_of_plane)", default=0.3,
          minimum=0.0, maximum=0.5, exclusive_maximum=True),
    Field("support_axial_stiffness_N_per_m", FLOAT, "N/m", "Axial stiffness of one support on the rim's neutral "
          "axis (the 3-D modal model and time domain: on the rigid ring S k_ax axially and S k_ax R^2 / 2 in tilt, "
          "and on the out-of-plane modes at each bolt; default: the [three_d.ring] "
          "axial stiffness shared out, K_ax / S)",
          default=None, minimum=0.0),
    Field("support_tilting_stiffness_Nm_per_rad", FLOAT, "N m/rad", "Stiffness of one support against the "
          "rim section's twist about the ring's tangent, the flange rolling under the bolt (the 3-D modal model; "
          "the 3-D time domain: S k_tilt / 2 in the rigid ring's tilt beside the axial springs' S k_ax R^2 / 2, "
          "and on the out-of-plane modes' twist at each bolt; default: the tilting stiffness of the [three_d.ring] two stations shared out, "
          "2 k_t / S)",
          default=None, minimum=0.0),
    Field("support_axial_damping_N_s_per_m", FLOAT, "N s/m", "Axial viscous damper of one support, on the rate "
          "of its axial spring's deflection (the joint's damping out of the plane; the 3-D modal model's damping "
          "matrix and damped modes; on the rigid ring S c_ax axially and S c_ax R^2 / 2 in tilt; the 3-D time "
          "domain and the 3-D gearbox FMU, with or without the out-of-plane modes, from the gear-set text)",
          default=0.0, minimum=0.0),
    Field("support_tilting_damping_Nm_s_per_rad", FLOAT, "N m s/rad", "Viscous damper of one support on the "
          "rate of the rim section's twist about the ring's tangent, beside its tilting spring (the 3-D modal "
          "model's damping matrix and damped modes; on the rigid ring S c_tilt / 2 in tilt; the 3-D time domain "
          "and the 3-D gearbox FMU, from the gear-set text)", default=0.0, minimum=0.0),
)
