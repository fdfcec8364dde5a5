"""docs/fmus.md: every FMU's variables, generated from the same declarations that generate each
FMU's modelDescription.xml and C variable table (`make docs`; a test fails when the file is out of
date)."""

from __future__ import annotations

import importlib
import re

from .build import FIXED_FMUS
from .variables import __doc__ as PORT_CONVENTION

EXAMPLE_GEARSET = "peng2022-loop"


def _declared(module: str):
    """The variables of the FMU a module declares (its ``fmu_spec()``)."""
    return importlib.import_module(module).fmu_spec().variables


def table(declared) -> str:
    rows = ["| variable | causality | type | unit | start | bounds | description |", "|---|---|---|---|---|---|---|"]
    seen = set()
    for v in declared:
        name = re.sub(r"\[\d+\]", "[n]", v.name)
        if name in seen:
            continue
        seen.add(name)
        bounds = " ".join(x for x in (f">= {v.min:g}" if v.min is not None else "",
                                      f"<= {v.max:g}" if v.max is not None else "") if x)
        start = "" if v.causality == "output" else repr(v.start) if isinstance(v.start, str) else f"{v.start:g}"
        desc = re.sub(r"(planet|mesh|mode) \d+", r"\1 n", v.description).replace("|", "\\|")
        rows.append(f"| `{name}` | {v.causality} | {v.kind} | {v.unit or ''} | {start} | {bounds} | {desc} |")
    return "\n".join(rows) + "\n"


def markdown() -> str:
    from .gearbox import (declare_elastic_ring, declare_elastic_ring_out_of_plane, declare_housing,
                          declare_ring_bolts_out_of_plane, declare_three_d, fmu_spec as gearbox_spec)

    out = ["# FMU variables\n",
           "Generated from the FMUs' own declarations (`fmu_gearbox/fmu/*.py`, the source of each FMU's "
           "modelDescription.xml and C variable table) by `make docs`; a test fails "
           "when this file is out of date. `[n]` stands for planet 1..N. The types are FMI 2.0's; an FMI 3.0 "
           "build (`fmu-gearbox build --fmi-version 3`) has the same variables and value references with Real as "
           "Float64 and Integer as Int32, plus the independent variable `time` [s].\n",
           "## Shaft ports\n", "\n".join(line[4:] if line.startswith("    ") else line
                                          for line in PORT_CONVENTION.strip().splitlines()[3:]).replace("``", "`") + "\n",
           f"## PlanetaryGearbox (example: {EXAMPLE_GEARSET}, N = 4)\n",
           table(gearbox_spec(EXAMPLE_GEARSET).variables),
           f"## PlanetaryGearbox on the 3-D model (`fmu-gearbox build --3d`; example: {EXAMPLE_GEARSET}, N = 4)\n",
           "PlanetaryGearbox_NAME_3d has every variable of the planar gearbox above, with the same names and "
           "value references, and these outputs after them (the 3-D model's axial and tilting motion, "
           "docs/three-d-dynamics.md). Bodies are `carrier`, `ring`, `sun` and `planet[n]`; a central member's tilts "
           "are about the carrier-frame x and y axes, a planet's about its radial and tangential axes.\n",
           table(declare_three_d(4)),
           f"## PlanetaryGearbox with the elastic ring (`fmu-gearbox build "
           f"--preset NAME --set ring.model=elastic`; example: {EXAMPLE_GEARSET}, N = 4)\n",
           "PlanetaryGearbox_NAME_elastic_ring has every variable of the planar gearbox above, with the same names "
           "and value references, and after them two parameters and these outputs: the ring's elastic deflection "
           "at each planet's ring-mesh point, its rigid-body motion (`ring.x`, `ring.y`, `ring.angle`) excluded "
           "(docs/elastic-ring.md). The ring's modes, their number (`[elastic_ring] nodal_diameters`) and supports "
           "are the gear set's, fixed at build time; the parameters set the modal damping ratio of every mode "
           "(the Simulator's `ring_damping_ratio`) and leave out the modes above a frequency (its "
           "`ring_cutoff_hz`). With `--3d` it is PlanetaryGearbox_NAME_3d_elastic_ring: the 3-D FMU's variables "
           "(names and value references as there), then these (the ring's in-plane modes in the 3-D model, "
           "docs/elastic-ring.md \"In the 3-D model\"; on bolts, `[elastic_ring] supports` > 0, the planar "
           "bolts in plane and their rigid-ring equivalent out of plane).\n",
           table(declare_elastic_ring(4)),
           "With `--3d` and `--set elastic_ring.out_of_plane=true` (the gear set's `[elastic_ring] out_of_plane`: "
           "the ring's out-of-plane modes, bending with twist, loaded by the helical meshes' axial forces and "
           "tilting moments; one helix, no face slices; held as a whole or on bolts, whose axial and twist "
           "springs then act on these modes too) it is PlanetaryGearbox_NAME_3d_elastic_ring_out_of_plane: "
           "the variables above, then these outputs (the Simulator's `ring_axial_deflection_m`, `ring_twist_rad` "
           "and the out-of-plane modes' coordinates after the in-plane ones in its `ring_modal_q`; shown: the "
           "modes up to n = 2). The two parameters above apply to these modes too.\n",
           table(declare_elastic_ring_out_of_plane(4)),
           "On S bolts (`[elastic_ring] supports` = S >= 3) the same FMU then has, after every other variable "
           "(a housing's too, so theirs keep their value references), per bolt b = 1..S its out-of-plane "
           "deflection and the whole load it carries, spring and damper (the Simulator's "
           "`ring_bolt_axial_deflection_m`, `ring_bolt_twist_rad`, `ring_bolt_axial_force_N`, "
           "`ring_bolt_tilting_moment_Nm`; the kernel's `gm_ring_bolt_out_of_plane` at the published row). "
           "Without the out-of-plane modes there are none: the bolts' axial and tilting springs are then only "
           "their rigid-ring equivalent in the 3-D supports (docs/elastic-ring.md \"On bolts\"). Shown: one "
           "bolt of S.\n",
           table(declare_ring_bolts_out_of_plane(1)),
           "## PlanetaryGearbox on a flexible housing (`fmu-gearbox build --preset NAME --housing FILE.npz`)\n",
           "PlanetaryGearbox_NAME_housing has every variable of the planar gearbox above, with the same names and "
           "value references, and after them one parameter and the housing's outputs: the central members' "
           "bearings sit on the housing super-element of FILE.npz (docs/housing.md), whose coupled free modes are "
           "built into the FMU's gear-set text (the model description names the file, its description and the "
           "modes); the parameter sets the modal damping ratio of every housing mode (the Simulator's "
           "`housing_damping_ratio`). Then per seated member (carrier, ring, sun order; the file's `seat_names`) "
           "its seat's motion in housing axes (the Simulator's `housing_seat_motion`), and per coupled mode k = 1..K "
           "(ascending frequency; each description gives its frequency) its modal coordinate (the Simulator's "
           "`housing_modal_q[k - 1]`). Shown: a housing seating the ring. With the elastic ring "
           "(`--set ring.model=elastic`) it is PlanetaryGearbox_NAME_elastic_ring_housing: the elastic-ring FMU's "
           "variables, then these. With `--3d` it is PlanetaryGearbox_NAME_3d_housing (the 3-D FMU's variables, "
           "then these) or, with the elastic ring, PlanetaryGearbox_NAME_3d_elastic_ring_housing (the 3-D "
           "elastic-ring FMU's, then these; docs/elastic-ring.md).\n",
           table(declare_housing({"ring": (0, 1, 2)}, [None, None])),
           "With a housing file whose ring bolts sit each on a seat of its own (docs/housing.md \"Per-bolt "
           "seats\"; the elastic ring on S bolts), the ring's seat is the bolts' stiffness-weighted rigid "
           "equivalent and each bolt's housing end and force (spring and damper) follow the modal coordinates. "
           "Shown: a "
           "file seating the sun, two modes, three bolts.\n",
           table(declare_housing({"sun": (0, 1, 2)}, [None, None], ring_bolts=3))]
    for name, module in FIXED_FMUS.items():
        out += [f"## {name}\n", table(_declared(module))]
    return "\n".join(out)


if __name__ == "__main__":  # python -m fmu_gearbox.fmu.docs > docs/fmus.md
    print(markdown(), end="")
