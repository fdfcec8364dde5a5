"""Axis labels with units for sweep plots: a swept name (``maneuver.rate_rad_s``, a target such as
``carrier_rpm``), a summary metric (``lsc.overall``, ``mesh_force_N.sun_planet.max[2]``) or a
signal statistic (the spec's ``[signals]`` names) becomes "what [unit]".

Units come from the name itself -- this project spells SI units into names (``_rad_s``, ``_um``,
``_N``, ``mesh_force_N``) -- and, for a signal statistic, from the FMU variable it is computed
from (its name's kind: ``.force`` N, ``.speed`` rad/s, ``lsc_cycle`` dimensionless, ...).  What no
rule knows is labelled without a unit rather than with a wrong one."""

from __future__ import annotations

import re

# unit suffixes of names, longest first
SUFFIX_UNITS = [("_rad_s2", "rad/s²"), ("_m_s2", "m/s²"), ("_rad_s", "rad/s"), ("_Nm_per_rad", "N·m/rad"),
                ("_N_per_m", "N/m"), ("_Nm", "N·m"), ("_rpm", "rpm"), ("_um", "µm"), ("_mm", "mm"),
                ("_deg", "°"), ("_kW", "kW"), ("_W", "W"), ("_J", "J"), ("_Hz", "Hz"), ("_hz", "Hz"),
                ("_kg", "kg"), ("_N", "N"), ("_m", "m"), ("_s", "s")]
# summary sections (review/summary.py keys) and their units
SUMMARY_UNITS = {"lsc": "–", "mesh_force_N": "N", "back_side_force_N": "N", "bearing_force_max_N": "N",
                 "transmission_error_m": "m", "contact": "–", "power_balance_error": "–"}
# the kind of an FMU variable -> its unit (the project's FMU declarations, fmu/*.py)
VARIABLE_UNITS = [(r"lsc_cycle$", "–"), (r"\.force(_\w+_step)?$|\.back_force$|bearing_\w+$", "N"),
                  (r"\.te(_\w+_step)?$|te_sun_to_carrier$|\.(x|y|zeta|eta)$", "m"), (r"speed(_in)?$", "rad/s"),
                  (r"torque(_in)?$|_torque$", "N·m"), (r"angle(_in)?$", "rad"), (r"power$", "W"),
                  (r"energy$|work$", "J")]
STEADY_UNITLESS = ("loss_fraction", "back_fraction", "max_multiplier", "dynamic_factor", "stable", "converged",
                   "iterations", "kink", "grazing")
PRETTY = {"lsc": "LSC", "lsc_mean": "LSC mean", "rms": "RMS", "p5": "5th percentile", "p95": "95th percentile"}


def unit_of(name: str, signals=()) -> str | None:
    """The unit of a sweep column or swept variable, or None when no rule knows it."""
    for s in signals:
        if getattr(s, "name", None) == name:
            stat = getattr(s, "stat", "")
            for pattern, unit in VARIABLE_UNITS:
                if re.search(pattern, s.variable):
                    return unit
            return None if stat != "count" else "–"
    base = re.sub(r"\[\d+\]$", "", name)
    head = base.split(".", 1)[0]
    if head == "steady" and "." in base:
        # a steady sweep's summary (sweep/steady.py): the statistic's own name carries the unit
        stat = base.split(".")[1]
        if stat in STEADY_UNITLESS:
            return "–"
        if stat == "vibration_rms":
            return None                  # metres or radians, by coordinate
        for suffix, unit in SUFFIX_UNITS:
            if stat.endswith(suffix):
                return unit
        return None
    if head in SUMMARY_UNITS:
        if head == "lsc" and base.endswith("mesh_cycles"):
            return "–"
        return SUMMARY_UNITS[head]
    if base.startswith("run.") and base.endswith("_s"):
        return "s"
    if base in ("run.real_time_factor", "run.steps", "run.rejected_steps"):
        return "–"
    if base.startswith("power.") and base.endswith("_W"):
        return "W"
    leaf = base.rsplit(".", 1)[-1]
    for suffix, unit in SUFFIX_UNITS:
        if leaf.endswith(suffix):
            return unit
    if leaf.startswith("rms_acceleration") or "angular_rad_s2" in base:
        return "rad/s²"
    return None


def _words(part: str, last: bool) -> str:
    """One dotted part in words: its index kept, a unit suffix dropped from the last part (the
    unit goes into the brackets), a summary section's unit dropped (mesh_force_N -> mesh force)."""
    m = re.match(r"^(.*?)((?:\[\d+\])*)$", part)
    word, index = m.group(1), m.group(2)
    if word in SUMMARY_UNITS:
        word = re.sub(r"_(N|m)$", "", word)
    elif last:
        for suffix, _unit in SUFFIX_UNITS:
            if word.endswith(suffix) and len(word) > len(suffix):
                word = word[: -len(suffix)]
                break
    return PRETTY.get(word, word.replace("_", " ")) + index


def axis_label(name: str, signals=()) -> str:
    """``maneuver.rate_rad_s`` -> "maneuver rate [rad/s]"; ``lsc.overall`` -> "LSC overall [–]"."""
    unit = unit_of(name, signals)
    parts = name.split(".")
    text = " ".join(_words(p, k == len(parts) - 1) for k, p in enumerate(parts))
    return f"{text} [{unit}]" if unit else text
