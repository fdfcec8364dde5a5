"""Gear-set parameter files (TOML): the schema, typed records and the loader.

A file describes one planetary stage.  Every key is declared once below with unit, bounds and
description; :func:`load_gearset` checks a file against these declarations (collecting every
problem), fills defaults, then hands the typed record to :mod:`fmu_gearbox.physics.gearset`
which checks the geometry (:mod:`fmu_gearbox.physics.gearset_checks`: assembly, tip circles, one
centre distance, contact ratio >= 1, interference, clearance) and derives what was left out
(masses, inertias, mesh stiffness).

Anything accepted where a file is accepted may also be the name of a shipped preset
(``fmu-gearbox presets``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

from ..errors import ParameterError, closest, type_name
from .schema import (BOOL, FLOAT, FLOAT_LIST, FLOAT_OR_PAIR, INT, MEMBER_TABLE, STR, Field, Section,
                     ELASTIC_RING_OUT_OF_PLANE_FIELDS, check_section, did_you_mean, with_defaults)
from .gearset import GearSet
from .records import CENTRAL_MEMBERS, MEMBERS, MESHES, GearSetParams, MemberParams, MeshParams

# GearSet and the records are re-exported: the loader's callers import them from here

PRESET_DIR = Path(__file__).with_name("presets")
# Palmgren's steel line contact, delta [mm] = 3.84e-5 Q^0.9 / L^0.8 at one raceway, both raceways of a roller
# in series: Q = c_L L^(8/9) delta^(10/9) with c_L = (2 x 3.84e-5)^(-10/9) [N/mm^2] (L, delta in mm)
PALMGREN_LINE_CONSTANT_N_PER_MM2 = (2.0 * 3.84e-5) ** (-10.0 / 9.0)

# ---------------------------------------------------------------------------------------------
# The schema.  Bounds are physical limits or the limits of the model's validity, not taste.
# ---------------------------------------------------------------------------------------------

TOP = Section("top level", (
    Field("name", STR, "-", "Name of the gear set", required=True),
    Field("source", STR, "-", "Where the values come from (paper, drawing, assumption)", default=""),
    Field("notes", STR, "-", "Main assumptions, shown by `fmu-gearbox presets`", default=""),
))

GEARSET = Section("gearset", (
    Field("planets", INT, "-", "Number of planets N", required=True, minimum=1, maximum=32),
    Field("sun_teeth", INT, "-", "Sun tooth number Z_s", required=True, minimum=6),
    Field("planet_teeth", INT, "-", "Planet tooth number Z_p", required=True, minimum=6),
    Field("ring_teeth", INT, "-", "Ring tooth number Z_r", required=True, minimum=18),
    Field("module_mm", FLOAT, "mm", "Normal module m_n", required=True, minimum=0.0, exclusive_minimum=True,
          maximum=100.0),
    Field("pressure_angle_deg", FLOAT, "deg", "Normal pressure angle of the basic rack alpha_n", required=True,
          minimum=5.0, maximum=45.0),
    Field("helix_angle_deg", FLOAT, "deg", "Helix angle beta (0 = spur)", default=0.0, minimum=0.0,
          maximum=45.0, exclusive_maximum=True),
    Field("double_helical", BOOL, "-", "Double-helical (herringbone) gears: axial forces cancel", default=False),
    Field("profile_shift", MEMBER_TABLE, "-",
          "Profile shift coefficients x; internal mesh uses (x_ring - x_planet), a positive ring shift "
          "moves the ring teeth outward", default=None, minimum=-1.5, maximum=1.5),
    Field("face_width_mm", MEMBER_TABLE, "mm", "Face widths b (default 10 module)", default=None,
          minimum=0.0, exclusive_minimum=True),
    Field("addendum_coefficient", FLOAT, "-", "Addendum coefficient h_a*", default=1.0, minimum=0.5, maximum=1.5),
    Field("dedendum_coefficient", FLOAT, "-", "Dedendum coefficient h_f* = h_a* + c*", default=1.25,
          minimum=0.8, maximum=2.0),
    Field("operating_pressure_angle_deg", FLOAT, "deg",
          "Operating transverse pressure angle of the sun-planet mesh as stated for the set, a check: the "
          "set is refused unless the profile shifts give it (involute function) to 0.01 module of centre "
          "distance; the model always uses the shifts' angles", default=None, minimum=5.0, maximum=45.0),
    Field("planet_angles_deg", FLOAT_LIST, "deg",
          "Planet position angles psi_n in the carrier frame (default equally spaced)", default=None,
          minimum=0.0, maximum=360.0, exclusive_maximum=True),
    Field("fixed_member", STR, "-", "Member held to the housing, for kinematics", default="ring",
          choices=("ring", "carrier", "sun")),
))

MATERIAL = Section("material", (
    Field("density_kg_per_m3", FLOAT, "kg/m^3", "Density used for derived masses (steel)", default=7850.0,
          minimum=0.0, exclusive_minimum=True),
))


def _member_section(member: str) -> Section:
    fields = [
        Field("mass_kg", FLOAT, "kg", f"Mass of the {member} (default: derived from geometry)", default=None,
              minimum=0.0, exclusive_minimum=True),
        Field("inertia_over_r2_kg", FLOAT, "kg",
              "Equivalent mass I/r^2 (r = base radius; carrier: planet-centre radius)", default=None,
              minimum=0.0, exclusive_minimum=True),
        Field("inertia_kgm2", FLOAT, "kg m^2", "Polar moment of inertia I", default=None, minimum=0.0,
              exclusive_minimum=True),
        Field("bearing_stiffness_N_per_m", FLOAT_OR_PAIR, "N/m",
              "Translational support stiffness, isotropic or [kx, ky]" if member != "planet" else
              "Carrier-planet bearing stiffness, isotropic or [radial, tangential]",
              required=True, minimum=0.0, exclusive_minimum=True),
    ]
    fields += [
        Field("bearing_clearance_um", FLOAT, "um",
              "Radial clearance (dead zone) of the bearing" + (" between planet and carrier pin"
                                                                if member == "planet" else " to the housing"),
              default=0.0, minimum=0.0, maximum=5000.0),
        Field("bearing_damping_ratio", FLOAT, "-",
              "Viscous damping of the bearing as a ratio of critical, c = 2 zeta sqrt(k m)",
              default=0.02, minimum=0.0, maximum=2.0),
    ]
    if member == "planet":
        fields += [
            Field("rollers", INT, "-", "Rolling elements of the planet bearing (seed 003); 0 = the linear "
                  "bearing_stiffness_N_per_m", default=0, minimum=0, maximum=100),
            Field("roller_contact_stiffness", FLOAT, "N/m^n", "Hertz contact stiffness K of one rolling element, "
                  "F = K delta^n (required with rollers)", default=None, minimum=0.0, exclusive_minimum=True),
            Field("roller_exponent", FLOAT, "-", "Hertz exponent n: 10/9 rollers (line contact), 3/2 balls",
                  default=10.0 / 9.0, minimum=1.0, maximum=2.0),
            Field("cage_ratio", FLOAT, "-", "Cage rotation per planet rotation relative to the carrier "
                  "(outer ring in the planet bore: about (1 + D/d_m)/2)", default=0.5, minimum=0.0, maximum=1.0),
        ]
    if member == "carrier":
        fields.append(Field("bearing_to", STR, "-", "What the carrier bearing connects the carrier to: "
                            "'housing', or 'ring' (seed 000's clearance bearing between carrier and ring, "
                            "the ring itself on its own bearing to the housing)", default="housing",
                            choices=("housing", "ring")))
    exclusive = [("inertia_over_r2_kg", "inertia_kgm2")]
    if member != "planet":
        fields += [
            Field("torsional_stiffness_N_per_m", FLOAT, "N/m",
                  "Torsional support in u = r*theta coordinates (k_theta / r^2)", default=None, minimum=0.0),
            Field("torsional_stiffness_Nm_per_rad", FLOAT, "N m/rad", "Torsional support k_theta",
                  default=None, minimum=0.0),
            Field("torsional_damping_ratio", FLOAT, "-",
                  "Damping of the torsional support / shaft coupling as a ratio of critical "
                  "(with the member's own inertia)", default=0.05, minimum=0.0, maximum=2.0),
        ]
        exclusive.append(("torsional_stiffness_N_per_m", "torsional_stiffness_Nm_per_rad"))
    if member == "ring":
        fields.append(Field("outer_diameter_mm", FLOAT, "mm", "Rim outer diameter, for the derived mass",
                            default=None, minimum=0.0, exclusive_minimum=True))
        fields.append(Field("model", STR, "-", "The ring as a rigid body, or as a thin elastic ring whose rim "
                            "bends and stretches between its supports ([elastic_ring], docs/elastic-ring.md; "
                            "read by `fmu-gearbox modal` and the planar time-domain model, Simulator and `simulate`; the 3-D model "
                            "and the FMUs refuse it)", default="rigid", choices=("rigid", "elastic")))
    else:
        fields.append(Field("bore_diameter_mm", FLOAT, "mm", "Bore diameter, for the derived mass",
                            default=0.0, minimum=0.0))
    return Section(member, tuple(fields), exclusive=tuple(exclusive))


MEMBER_SECTIONS = {m: _member_section(m) for m in MEMBERS}


# the elastic ring's expansion: beyond this the coupled model's eigenproblem takes minutes and the
# modes are far above any mesh harmonic (the gear-set key and `modal --ring-modes` share it)
MAX_RING_NODAL_DIAMETERS = 400

STIFFNESS_MODELS = ("constant", "rectangular", "trapezoidal", "fourier", "table")


def _mesh_section(mesh: str) -> Section:
    fields = [
        Field("stiffness_N_per_m", FLOAT, "N/m",
              "Mean mesh stiffness (default: ISO 6336-1 estimate from face width and contact ratio)",
              default=None, minimum=0.0, exclusive_minimum=True),
        Field("contact_ratio", FLOAT, "-", "Transverse contact ratio (default: computed from geometry)",
              default=None, minimum=1.0, maximum=10.0),
        Field("model", STR, "-", "Time-varying stiffness over a mesh cycle", default="constant",
              choices=STIFFNESS_MODELS),
        Field("min_N_per_m", FLOAT, "N/m", "rectangular/trapezoidal: stiffness with floor(eps) pairs "
              "(default: mean/eps per pair)", default=None, minimum=0.0),
        Field("max_N_per_m", FLOAT, "N/m", "rectangular/trapezoidal: stiffness with floor(eps)+1 pairs",
              default=None, minimum=0.0, exclusive_minimum=True),
        Field("transition_fraction", FLOAT, "-", "trapezoidal: ramp width as a fraction of the mesh cycle",
              default=0.1, minimum=0.0, exclusive_minimum=True, maximum=0.5),
        Field("fourier_cos", FLOAT_LIST, "-", "fourier: cosine coefficients a_h relative to the mean, h = 1, 2, ...",
              default=None),
        Field("fourier_sin", FLOAT_LIST, "-", "fourier: sine coefficients b_h relative to the mean", default=None),
        Field("table_N_per_m", FLOAT_LIST, "N/m", "table: stiffness over one mesh cycle, uniformly spaced "
              "from the pitch-point passage, periodic", default=None, minimum=0.0),
        Field("backlash_um", FLOAT, "um", "Backlash along the line of action; enables back-side contact "
              "(default: none, the teeth may separate but the back flanks never touch)", default=None,
              minimum=0.0, maximum=5000.0),
        Field("back_side_stiffness_N_per_m", FLOAT, "N/m", "Mean back-side stiffness (default: as the drive side, "
              "same waveform)", default=None, minimum=0.0, exclusive_minimum=True),
        Field("back_side_phase_cycles", FLOAT, "cycles", "Phase of the back-side stiffness relative to the "
              "drive side (default: derived from the tooth thickness)", default=None, minimum=0.0,
              exclusive_maximum=True, maximum=1.0),
        Field("damping_ratio", FLOAT, "-", "Mesh damping ratio, c = 2 zeta sqrt(k m_eq) with the "
              "equivalent mass of the pair", default=0.05, minimum=0.0, maximum=2.0),
        Field("profile_error_um", FLOAT_LIST, "um", "Static transmission error amplitudes A_h of mesh "
              "harmonics h = 1, 2, ... (tooth profile errors; a millimetre is beyond any tooth, and far "
              "beyond it the forces overflow)", default=None, minimum=-1000.0, maximum=1000.0),
        Field("profile_error_phase_deg", FLOAT_LIST, "deg", "Phases of the profile-error harmonics",
              default=None),
        Field("tip_relief_um", FLOAT, "um", "Tip relief amount (seed 003)", default=0.0, minimum=0.0,
              maximum=500.0),
        Field("tip_relief_length_mm", FLOAT, "mm", "Tip relief length along the line of action", default=0.0,
              minimum=0.0),
    ]
    if mesh == "ring_planet":
        fields.append(Field("sun_ring_phase_cycles", FLOAT, "cycles",
                            "Phase of each ring-planet mesh relative to the sun-planet mesh of the same "
                            "planet (default: derived from the planet tooth thickness)", default=None,
                            minimum=0.0, maximum=1.0, exclusive_maximum=True))
    return Section(f"mesh.{mesh}", tuple(fields))


MESH_SECTIONS = {m: _mesh_section(m) for m in MESHES}

ERROR_SECTIONS = {
    "planet_pin": Section("errors.planet_pin", (
        Field("tangential_um", FLOAT_LIST, "um", "Pin position error along the carrier's rotation sense, "
              "one value per planet (seed 004)", default=None, minimum=-5000.0, maximum=5000.0),
        Field("radial_um", FLOAT_LIST, "um", "Pin position error outward, one value per planet",
              default=None, minimum=-5000.0, maximum=5000.0),
    ), "Planet pin position errors: the pin (and with it the planet bearing) sits off its nominal place."),
    **{kind: Section(f"errors.{kind}", tuple(
        f for member in ("sun", "ring", "carrier", "planet") for f in (
            Field(f"{member}_um", FLOAT_LIST if member == "planet" else FLOAT, "um",
                  (f"{what} of the {member}" + (", one value per planet" if member == "planet" else "")),
                  default=None if member == "planet" else 0.0, minimum=0.0, maximum=5000.0),
            Field(f"{member}_phase_deg", FLOAT_LIST if member == "planet" else FLOAT, "deg",
                  f"Angle of that offset in the {member}'s own body frame at t = 0",
                  default=None if member == "planet" else 0.0, minimum=-360.0, maximum=360.0),
        )), doc)
      for kind, what, doc in (
          ("eccentricity", "Runout: offset of the toothing (or the carrier pin circle) from the bearing axis",
           "Geometric eccentricity (runout, seed 004 Eq. 19-24): enters the mesh deflections."),
          ("unbalance", "Mass-centre offset from the rotation axis",
           "Mass unbalance: a force m e omega^2 rotating with the member."))},
}
# The 3-D model's data (physics/model3d.py, docs/three-d.md): optional tables that planar runs never
# read, so a file without them gives the planar results unchanged.  Axial positions are measured
# along the gearbox axis from the mid-plane of the meshes (the face centres).
THREE_D_SECTION = Section("three_d", (
    Field("helix_hand", STR, "-", "Hand of the sun's helix (the planets have the other hand, the ring the "
          "planets'); a double-helical set's first helix (at -b/4)", default="right", choices=("right", "left")),
    Field("face_slices", INT, "-", "Face-sliced meshes in the time domain: 0 each flank is one line spring with a "
          "tilting spring (linear along the face); n >= 2 each flank (each helix of a double helix) is n "
          "springs along the face, each losing contact on its own, so partial face contact changes the force "
          "and conserves energy (docs/three-d-dynamics.md); not with a given tilting_stiffness_Nm_per_rad",
          default=0, minimum=0, maximum=64),
), "3-D model only (`fmu-gearbox modal --3d`, `simulate --3d`, the 3-D gearbox FMU): the planar model "
   "(planar modal analysis, simulation and FMUs) never reads it, so a file with it gives the planar results "
   "unchanged.")


def _three_d_body_section(member: str) -> Section:
    on = "on the carrier pin" if member == "planet" else "to the housing" if member != "carrier" else \
        "to the housing (or the ring, with carrier.bearing_to = 'ring')"
    return Section(f"three_d.{member}", (
        Field("diametral_inertia_kgm2", FLOAT, "kg m^2", "Moment of inertia about a diameter through the mass "
              "centre (default: disk, I_p / 2 + m L^2 / 12 with L the face width)", default=None, minimum=0.0,
              exclusive_minimum=True),
        Field("centre_of_mass_mm", FLOAT, "mm", "Axial position of the mass centre", default=0.0,
              minimum=-10000.0, maximum=10000.0),
        Field("bearing_a_mm", FLOAT, "mm", f"Axial position of bearing station A {on} (default: "
              f"{'a quarter face width' if member == 'planet' else 'one face width'} before the mid-plane)",
              default=None, minimum=-10000.0, maximum=10000.0),
        Field("bearing_b_mm", FLOAT, "mm", "Axial position of bearing station B (default: "
              f"{'a quarter face width' if member == 'planet' else 'one face width'} past the mid-plane)",
              default=None, minimum=-10000.0, maximum=10000.0),
        Field("bearing_a_share", FLOAT, "-", "Fraction of the radial bearing stiffness "
              f"({'bearing_stiffness_N_per_m' if member != 'planet' else 'radial and tangential'}) carried at "
              "station A; B carries the rest", default=0.5, minimum=0.0, maximum=1.0),
        Field("axial_stiffness_N_per_m", FLOAT, "N/m", "Axial bearing stiffness (both stations together; "
              "default: the mean radial bearing stiffness)", default=None, minimum=0.0),
        Field("tilting_stiffness_Nm_per_rad", FLOAT, "N m/rad", "Moment (tilting) stiffness of each bearing "
              "station about each diameter (0: a bearing that takes no moment)", default=0.0, minimum=0.0),
        Field("axial_clearance_um", FLOAT, "um", "Axial clearance (dead zone) of the axial bearing: the body "
              "moves freely within +/- this along the axis before the bearing takes load (the end play is "
              "twice it); time domain only, the modal model is linear", default=0.0, minimum=0.0,
              maximum=100000.0),
        Field("station_clearance_um", FLOAT_OR_PAIR, "um", "Radial clearance (dead zone) of the bearing at its "
              "stations A and B (one value: both; [A, B]); given, the radial bearing acts at the two stations, "
              "each with its share of the stiffness, its own dead zone and damping, instead of at the mass "
              "centre with bearing_clearance_um; time domain only (isotropic: the mean radial stiffness)",
              default=None, minimum=0.0, maximum=100000.0),
        *((Field("axial_runout_urad", FLOAT, "urad", "Axial runout (wobble) of the toothing: its axis tilted by "
                 "this angle from the rotation axis, the tilt turning with the gear (ISO 1328's face runout over "
                 "the face width b is b times it); time domain only", default=0.0, minimum=0.0, maximum=100000.0),
           Field("axial_runout_phase_deg", FLOAT, "deg", "Angle of the runout's tilt axis at zero rotation "
                 "(from the carrier frame's x axis, a planet's radial axis)", default=0.0, minimum=-360.0,
                 maximum=360.0))
          if member != "carrier" else ()),
        *((Field("pin_tilt_radial_urad", FLOAT, "urad", "Tilt misalignment of every planet pin in the carrier "
                 "about the planet's radial axis (a fixed angle of the bearing's axis, about the planet's mass "
                 "centre); time domain only", default=0.0, minimum=-100000.0, maximum=100000.0),
           Field("pin_tilt_tangential_urad", FLOAT, "urad", "Tilt misalignment of every planet pin about the "
                 "planet's tangential axis; time domain only", default=0.0, minimum=-100000.0, maximum=100000.0),
           Field("roller_slices", INT, "-", "Laminae (slices) along each roller of a rolling-element planet "
                 "bearing ([planet] rollers): n >= 1 makes it a 3-D roller bearing, each station a row of rollers "
                 "whose line contacts are split into n laminae along the pin, so that the load varies along the "
                 "roller and a tilt changes the contacts; 0 = the planar roller law at the mass centre, the "
                 "stations' tilting stiffness linear (docs/three-d-dynamics.md); time domain only", default=0,
                 minimum=0, maximum=100),
           Field("roller_length_mm", FLOAT, "mm", "Effective (contact) length of one roller of each station's row "
                 "(with roller_slices >= 1; default: half the planet's face width, two rows filling the bore "
                 "across the face, as the default stations at the quarter points); time domain only",
                 default=None, minimum=0.0, exclusive_minimum=True, maximum=10000.0),
           Field("roller_law", STR, "-", "The laminae's load-deflection law (with roller_slices >= 1): 'planar' = "
                 "the planar law's K ([planet] roller_contact_stiffness) and exponent split over the rows by "
                 "bearing_a_share and over the n laminae as K / n; 'line_contact' = each station a whole row of "
                 "[planet] rollers, each roller a line contact of roller_length_mm L at both raceways with "
                 "Q = c_L L^(8/9) delta^(10/9) (Palmgren's length law), each lamina c_L L^(8/9) / n of it, its "
                 "deflection less the crown's drop (bearing_a_share 0.5: two rows, 1 or 0: one row at A or B); "
                 "time domain only (docs/three-d-dynamics.md)", default="planar", choices=("planar", "line_contact")),
           Field("roller_line_constant_N_per_mm2", FLOAT, "N/mm^2", "c_L of the line-contact law (roller_law = "
                 "'line_contact'): one roller's load Q [N] = c_L L^(8/9) delta^(10/9) with L and the roller's "
                 "deflection between its raceways delta in mm; default: Palmgren's steel line contact, "
                 "delta = 3.84e-5 Q^0.9 / L^0.8 at each of the two raceways in series, c_L = (7.68e-5)^(-10/9)",
                 default=PALMGREN_LINE_CONSTANT_N_PER_MM2, minimum=0.0, exclusive_minimum=True, maximum=1.0e7),
           Field("roller_crown", STR, "-", "Crown profile of the rollers (roller_law = 'line_contact'), u = 2 z / L "
                 "along the roller from its centre: 'none'; 'circular' = the drop D u^2 (a circular arc in its "
                 "small-drop form), D the drop at the roller's ends; 'logarithmic' = Lundberg's profile "
                 "A ln(1 / (1 - u^2)) with scale A (the drop A at u = 0.795; unbounded at the ends, so each lamina "
                 "takes it at its centre; Lundberg sized A in proportion to the design load per unit length)",
                 default="none",
                 choices=("none", "circular", "logarithmic")),
           Field("roller_crown_drop_um", FLOAT, "um", "The crown's size (roller_crown): the circular crown's drop "
                 "D at the roller's ends, the logarithmic profile's scale A", default=0.0, minimum=0.0,
                 maximum=1000.0))
          if member == "planet" else ()),
        *(_bore_fields(member) if member != "planet" else ()),
    ), f"3-D model only: the {member}'s axial and tilting data.")


def _bore_fields(member: str) -> tuple:
    """A central member's bearing bore misaligned in the housing (docs/three-d-dynamics.md): fixed in
    the housing, so in the kernel's carrier frame it turns at minus the carrier speed."""
    where = "in the housing" + (" (not with carrier.bearing_to = 'ring')" if member == "carrier" else "")
    tilt = ("Misalignment of the {m}'s bearing bore {w}: the bore axis tilted about the housing's {a} axis "
            "through the mesh mid-plane, so that station A and B sit off the nominal axis by the tilt times "
            "their axial position; fixed in the housing (a housing error within ISO 6336-1's f_ma); time domain "
            "only (the modal model, linear and error-free, ignores it)")
    offset = ("Offset of the {m}'s bearing bore axis {w} along the housing's {a} axis, at the mesh "
              "mid-plane; fixed in the housing; time domain only")
    return tuple(Field(f"bore_{kind}_{a}_{unit}", FLOAT, unit, text.format(m=member, w=where, a=a), default=0.0,
                       minimum=-bound, maximum=bound)
                 for kind, unit, text, bound in (("tilt", "urad", tilt, 100000.0), ("offset", "um", offset, 5000.0))
                 for a in ("x", "y"))


def _three_d_mesh_section(mesh: str) -> Section:
    return Section(f"three_d.{mesh}", (
        Field("tilting_stiffness_Nm_per_rad", FLOAT, "N m/rad", "Tilting mesh stiffness about the axis normal "
              "to the line of action in the transverse plane, per helix (default: k b^2 / 12, the contact "
              "spread evenly over the face width b)", default=None, minimum=0.0),
        Field("centre_of_stiffness_mm", FLOAT, "mm", "Axial position of the mesh's centre of stiffness "
              "(double-helical: of the pair of helices)", default=0.0, minimum=-10000.0, maximum=10000.0),
        Field("lead_slope_error_um", FLOAT, "um", "Lead (helix slope) error of every planet's mesh, as the "
              "misalignment f_H-beta across the face width (ISO 6336-1): a constant face slope f / b added to "
              "each flank's tilt, in the sense of the flank's face direction z x t; time domain only",
              default=0.0, minimum=-10000.0, maximum=10000.0),
    ), f"3-D model only: the {mesh.replace('_', '-')} meshes out of the transverse plane.")


# The elastic ring's data (physics/elastic_ring.py, docs/elastic-ring.md): an optional table that the
# rigid-ring model never reads, so a file without it gives every planar result unchanged.
ELASTIC_RING_SECTION = Section("elastic_ring", (
    Field("rim_thickness_mm", FLOAT, "mm", "Radial thickness of the rim under the teeth (default: outer radius "
          "minus the ring's root radius)", default=None, minimum=0.0, exclusive_minimum=True),
    Field("face_width_mm", FLOAT, "mm", "Axial width of the rim (default: the ring's face width)", default=None,
          minimum=0.0, exclusive_minimum=True),
    Field("youngs_modulus_Pa", FLOAT, "Pa", "Young's modulus E of the rim (steel)", default=206e9,
          minimum=1e9, maximum=1e15),
    Field("density_kg_per_m3", FLOAT, "kg/m^3", "Density of the rim and teeth (default: [material] density)",
          default=None, minimum=0.0, exclusive_minimum=True),
    Field("supports", INT, "-", "Bolts or spline teeth holding the rim, equally spaced (0: the ring held as a "
          "whole by its [ring] bearing and torsional stiffness, as in the rigid model; else at least 3)",
          default=0, minimum=0, maximum=360),
    Field("support_radial_stiffness_N_per_m", FLOAT, "N/m", "Radial stiffness of one support (default: the "
          "[ring] supports shared out, docs/elastic-ring.md)", default=None, minimum=0.0),
    Field("support_tangential_stiffness_N_per_m", FLOAT, "N/m", "Tangential stiffness of one support (default: "
          "the [ring] torsional support shared out)", default=None, minimum=0.0),
    Field("support_radial_damping_N_s_per_m", FLOAT, "N s/m", "Radial viscous damper of one support, on the rate "
          "of its radial spring's deflection (the joint's damping; its rigid-ring share S (c_r + c_t) / 2 joins the "
          "ring's lumped bearing damper)", default=0.0, minimum=0.0),
    Field("support_tangential_damping_N_s_per_m", FLOAT, "N s/m", "Tangential viscous damper of one support, on "
          "the rate of its tangential spring's deflection (its rigid-ring share S c_t R^2 joins the ring's torsional "
          "damper)", default=0.0, minimum=0.0),
    Field("support_angle_deg", FLOAT, "deg", "Position of the first support in the carrier frame (default: "
          "half a support pitch after the first planet)", default=None, minimum=-360.0, maximum=360.0),
    Field("nodal_diameters", INT, "-", "Highest nodal diameter n of the ring's free modes kept in the modal "
          "expansion (the convergence option)", default=32, minimum=2, maximum=MAX_RING_NODAL_DIAMETERS),
    *ELASTIC_RING_OUT_OF_PLANE_FIELDS,
), "Elastic ring only (`[ring] model = \"elastic\"`): read by `fmu-gearbox modal --elastic-ring` and the "
   "planar time-domain model (Simulator, `simulate`; modal damping and mode cut-off are SimulationOptions); "
   "ignored by the rigid-ring model; the gearbox FMU runs it when built with `--set ring.model=elastic`; the "
   "out-of-plane keys are read by `modal --3d --elastic-ring`, and by the 3-D time domain with `out_of_plane = true`.")

THREE_D_BODY_SECTIONS = {m: _three_d_body_section(m) for m in ("carrier", "ring", "sun", "planet")}
THREE_D_MESH_SECTIONS = {m: _three_d_mesh_section(m) for m in MESHES}
THREE_D_TABLES = {"three_d": THREE_D_SECTION,
                  **{f"three_d.{m}": sec for m, sec in THREE_D_BODY_SECTIONS.items()},
                  **{f"three_d.{m}": sec for m, sec in THREE_D_MESH_SECTIONS.items()}}

ALL_SECTIONS = (TOP, GEARSET, MATERIAL, *MEMBER_SECTIONS.values(), *MESH_SECTIONS.values(),
                *ERROR_SECTIONS.values(),
                *THREE_D_TABLES.values(), ELASTIC_RING_SECTION)


# ---------------------------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------------------------

def preset_names() -> list[str]:
    """Names of the shipped presets, sorted."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def resolve_source(source: str | os.PathLike) -> tuple[Path, str]:
    """(path, label) for a file path or a preset name; ParameterError when neither exists."""
    path = Path(source)
    if path.is_file():
        return path, str(source)
    if path.is_dir():
        raise ParameterError(f"{source}: is a folder; give a gear-set file (TOML) or a preset name")
    name = str(source)
    preset = PRESET_DIR / f"{name}.toml"
    if preset.is_file():
        return preset, f"preset:{name}"
    names = preset_names()
    raise ParameterError(f"{name}: no such file, and no preset of that name{did_you_mean(name, names)}; "
                         f"presets: {', '.join(names)}")


def read_toml(path: Path, label: str) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            # "utf-8-sig": a UTF-8 byte-order mark (some Windows editors write one) is not TOML
            text = fh.read().decode("utf-8-sig")
        if not text.strip():
            # one line for the cause, not one per required key the empty table lacks
            raise ParameterError(f"{label}: the file is empty (a gear-set file is TOML text: "
                                 f"see docs/gearsets.md)")
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{label}: not a text (UTF-8) file: byte {exc.start} cannot be read (a gear-set "
                             f"file is TOML text)") from None
    except OSError as exc:
        raise ParameterError(f"{label}: cannot read file: {exc.strerror}") from None


def read_toml_text(text: str, label: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text[1:] if text.startswith("\ufeff") else text)   # a byte-order mark
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not valid TOML: {exc}") from None


def set_key(doc: dict[str, Any], path: Sequence[str], value: Any, where: str = "") -> None:
    """Set ``value`` at a key path (``["mesh", "sun_planet", "backlash_um"]``) of a parsed gear-set
    document in place, creating tables as needed.  The one override mechanism of the project
    (``--set``, FMU parameters, tests); ``where`` prefixes its messages."""
    table = doc
    for depth, part in enumerate(path[:-1]):
        nxt = table.setdefault(part, {})
        if not isinstance(nxt, dict):
            raise ParameterError(f"{where}{'.'.join(path[:depth + 1])} is a value, not a table")
        table = nxt
    if isinstance(table.get(path[-1]), dict):
        raise ParameterError(f"{where}{'.'.join(path)} is a table; set one of its keys")
    table[path[-1]] = value


def _pair(value: float | list[float]) -> tuple[float, float]:
    if isinstance(value, list):
        return float(value[0]), float(value[1])
    return float(value), float(value)


def _opt_float(value: Any) -> float | None:
    return None if value is None else float(value)


def check_structure(doc: Mapping[str, Any], label: str) -> list[str]:
    """Every schema problem of a parsed file (empty list: the file is well formed)."""
    top_keys = {f.key for f in TOP.fields} | {"gearset", "material", "mesh", "errors", "three_d", "elastic_ring", *MEMBERS}
    problems = []
    top_table = {k: v for k, v in doc.items() if k in {f.key for f in TOP.fields}}
    problems += check_section(top_table, TOP, label)
    for key in doc:
        if key not in top_keys:
            problems.append(f"{label}: unknown top-level key or table '{key}'{did_you_mean(key, sorted(top_keys))}")
    if "gearset" not in doc:
        problems.append(f"{label}: [gearset] table is missing (planets, tooth numbers, module, pressure angle)")
    else:
        problems += check_section(doc["gearset"], GEARSET, label)
    problems += check_section(doc.get("material", {}), MATERIAL, label)
    for member in MEMBERS:
        if member not in doc:
            problems.append(f"{label}: [{member}] table is missing (at least bearing_stiffness_N_per_m)")
        else:
            problems += check_section(doc[member], MEMBER_SECTIONS[member], label)
    mesh = doc.get("mesh", {})
    if not isinstance(mesh, Mapping):
        problems.append(f"{label}: [mesh] must be a table with [mesh.sun_planet] and [mesh.ring_planet]")
    else:
        for key, table in mesh.items():
            if key not in MESH_SECTIONS:
                problems.append(f"{label}: unknown table [mesh.{key}]{did_you_mean(key, MESHES)}")
            else:
                problems += check_section(table, MESH_SECTIONS[key], label)
    errors = doc.get("errors", {})
    if not isinstance(errors, Mapping):
        problems.append(f"{label}: [errors] must be a table with [errors.planet_pin], [errors.eccentricity], "
                        f"[errors.unbalance]")
    else:
        for key, table in errors.items():
            if key not in ERROR_SECTIONS:
                problems.append(f"{label}: unknown table [errors.{key}]{did_you_mean(key, list(ERROR_SECTIONS))}")
            else:
                problems += check_section(table, ERROR_SECTIONS[key], label)
    problems += _check_three_d(doc.get("three_d", {}), label)
    problems += check_section(doc.get("elastic_ring", {}), ELASTIC_RING_SECTION, label)
    if not problems:
        problems += _check_cross_keys(doc, label)
    return problems


def _check_three_d(three_d: Any, label: str) -> list[str]:
    """Problems of the optional [three_d] table and its sub-tables (3-D model only)."""
    if not isinstance(three_d, Mapping):
        return [f"{label}: [three_d] must be a table (3-D model data, docs/three-d.md)"]
    subs = {**THREE_D_BODY_SECTIONS, **THREE_D_MESH_SECTIONS}
    keys = [f.key for f in THREE_D_SECTION.fields]
    problems = []
    for key, value in three_d.items():
        if key in subs:
            problems += (check_section(value, subs[key], label) if isinstance(value, Mapping) else
                         [f"{label}: [three_d] {key}: must be a table [three_d.{key}], got {value!r}"])
        elif key not in keys:
            problems.append(f"{label}: [three_d] {key}: unknown key or table"
                            f"{did_you_mean(key, keys + list(subs))}; tables: {', '.join(subs)}")
    problems += check_section({k: v for k, v in three_d.items() if k in keys}, THREE_D_SECTION, label)
    return problems


def _check_cross_keys(doc: Mapping[str, Any], label: str) -> list[str]:
    """Checks that involve several keys but no geometry (geometry checks live in gearset.py)."""
    gs = doc["gearset"]
    problems = []
    angles = gs.get("planet_angles_deg")
    if angles is not None:
        if len(angles) != gs["planets"]:
            problems.append(f"{label}: [gearset] planet_angles_deg: needs one angle per planet "
                            f"({gs['planets']}), got {len(angles)}")
        elif any(b <= a for a, b in zip(angles, angles[1:])):
            problems.append(f"{label}: [gearset] planet_angles_deg: angles must be strictly increasing, "
                            f"got {angles}")
    pl = doc.get("planet", {})
    if pl.get("rollers", 0) > 0 and "roller_contact_stiffness" not in pl:
        problems.append(f"{label}: [planet] roller_contact_stiffness: required when rollers > 0 "
                        f"(Hertz stiffness of one rolling element, N/m^n)")
    n = gs["planets"]
    for kind, table in doc.get("errors", {}).items():
        for key, value in table.items():
            if isinstance(value, list) and len(value) != n:
                problems.append(f"{label}: [errors.{kind}] {key}: needs one value per planet ({n}), got {len(value)}")
    for mesh, table in doc.get("mesh", {}).items():
        where = f"{label}: [mesh.{mesh}]"
        model = table.get("model", "constant")
        needs = {"fourier": ("fourier_cos", "fourier_sin"), "table": ("table_N_per_m",)}.get(model, ())
        if needs and not any(table.get(k) for k in needs):
            problems.append(f"{where} model: '{model}' needs {' or '.join(needs)}")
        if model == "table" and table.get("table_N_per_m") is not None and len(table["table_N_per_m"]) < 2:
            problems.append(f"{where} table_N_per_m: needs at least 2 samples, got {len(table['table_N_per_m'])}")
        if ("min_N_per_m" in table) != ("max_N_per_m" in table):
            problems.append(f"{where} min_N_per_m, max_N_per_m: give both or neither")
        elif "min_N_per_m" in table and table["min_N_per_m"] >= table["max_N_per_m"]:
            problems.append(f"{where} min_N_per_m: must be < max_N_per_m ({table['max_N_per_m']}), "
                            f"got {table['min_N_per_m']}")
        amp, ph = table.get("profile_error_um"), table.get("profile_error_phase_deg")
        if ph is not None and (amp is None or len(ph) != len(amp)):
            problems.append(f"{where} profile_error_phase_deg: needs one phase per profile_error_um harmonic")
    if gs["ring_teeth"] <= gs["sun_teeth"] + gs["planet_teeth"]:
        problems.append(f"{label}: [gearset] ring_teeth: must exceed sun_teeth + planet_teeth "
                        f"({gs['sun_teeth']} + {gs['planet_teeth']}), got {gs['ring_teeth']}")
    return problems


def parse_gearset(doc: Mapping[str, Any], label: str = "<parameters>") -> GearSetParams:
    """Check a parsed gear-set document and return its typed record (ParameterError on problems)."""
    problems = check_structure(doc, label)
    if problems:
        raise ParameterError(problems)
    top = with_defaults({k: v for k, v in doc.items() if k in {f.key for f in TOP.fields}}, TOP)
    gs = with_defaults(doc["gearset"], GEARSET)
    material = with_defaults(doc.get("material", {}), MATERIAL)
    members = {}
    for m in MEMBERS:
        t = with_defaults(doc[m], MEMBER_SECTIONS[m])
        members[m] = MemberParams(
            member=m,
            mass_kg=_opt_float(t["mass_kg"]),
            inertia_over_r2_kg=_opt_float(t["inertia_over_r2_kg"]),
            inertia_kgm2=_opt_float(t["inertia_kgm2"]),
            bearing_stiffness_N_per_m=_pair(t["bearing_stiffness_N_per_m"]),
            torsional_stiffness_N_per_m=_opt_float(t.get("torsional_stiffness_N_per_m")),
            torsional_stiffness_Nm_per_rad=_opt_float(t.get("torsional_stiffness_Nm_per_rad")),
            bore_diameter_mm=_opt_float(t.get("bore_diameter_mm")),
            outer_diameter_mm=_opt_float(t.get("outer_diameter_mm")),
            settings=t,
        )
    meshes = {}
    for m in MESHES:
        t = with_defaults(doc.get("mesh", {}).get(m, {}), MESH_SECTIONS[m])
        meshes[m] = MeshParams(m, _opt_float(t["stiffness_N_per_m"]), _opt_float(t["contact_ratio"]), t)
    errors = {k: with_defaults(doc.get("errors", {}).get(k, {}), sec) for k, sec in ERROR_SECTIONS.items()}
    shift = {"sun": 0.0, "planet": 0.0, "ring": 0.0}
    shift.update({k: float(v) for k, v in (gs["profile_shift"] or {}).items()})
    width = gs["face_width_mm"]
    if width is not None:
        missing = [k for k in ("sun", "planet", "ring") if k not in width]
        if missing:
            raise ParameterError(f"{label}: [gearset] face_width_mm: give all of sun, planet, ring "
                                 f"(missing {', '.join(missing)})")
        width = {k: float(v) for k, v in width.items()}
    angles = gs["planet_angles_deg"]
    return GearSetParams(
        name=top["name"], source=top["source"], notes=top["notes"], origin=label,
        planets=int(gs["planets"]), sun_teeth=int(gs["sun_teeth"]), planet_teeth=int(gs["planet_teeth"]),
        ring_teeth=int(gs["ring_teeth"]), module_mm=float(gs["module_mm"]),
        pressure_angle_deg=float(gs["pressure_angle_deg"]), helix_angle_deg=float(gs["helix_angle_deg"]),
        double_helical=bool(gs["double_helical"]), profile_shift=shift, face_width_mm=width,
        addendum_coefficient=float(gs["addendum_coefficient"]),
        dedendum_coefficient=float(gs["dedendum_coefficient"]),
        operating_pressure_angle_deg=_opt_float(gs["operating_pressure_angle_deg"]),
        planet_angles_deg=None if angles is None else tuple(float(a) for a in angles),
        fixed_member=gs["fixed_member"], density_kg_per_m3=float(material["density_kg_per_m3"]),
        members=members, meshes=meshes, errors=errors, raw=doc,
    )


def load_params(source: str | os.PathLike) -> GearSetParams:
    """Read and check a gear-set file or preset; nothing derived yet."""
    path, label = resolve_source(source)
    return parse_gearset(read_toml(path, label), label)


def gearset_keys() -> dict[str, Field]:
    """Every key a gear-set document can have, dotted (``mesh.sun_planet.backlash_um``), with
    its field: what overrides are checked against."""
    keys = {f.key: f for f in TOP.fields}
    tables = {"gearset": GEARSET, "material": MATERIAL, **MEMBER_SECTIONS,
              **{f"mesh.{m}": sec for m, sec in MESH_SECTIONS.items()},
              **{f"errors.{e}": sec for e, sec in ERROR_SECTIONS.items()}, **THREE_D_TABLES,
              "elastic_ring": ELASTIC_RING_SECTION}
    for table, section in tables.items():
        keys.update({f"{table}.{f.key}": f for f in section.fields})
    return keys


def _key_suggestion(key: str, known: Mapping[str, Field]) -> str:
    """Did-you-mean for an unknown dotted key: the closest whole key, else the keys whose last
    part is closest to the last part given (``gearbox.backlash_um`` -> the two meshes' keys)."""
    hint = did_you_mean(key, known, cutoff=0.85)      # a typo in a table name: mesh.sun_plant.backlash_um
    if hint:
        return hint
    last = key.rsplit(".", 1)[-1]
    by_last: dict[str, list[str]] = {}
    for k in known:
        by_last.setdefault(k.rsplit(".", 1)[-1], []).append(k)
    if last not in by_last:
        last = closest(last, by_last)
        if last is None:
            return ""
    return f" (did you mean {' or '.join(repr(k) for k in sorted(by_last[last]))}?)"


def _override_problem(key: Any, known: Mapping[str, Field]) -> str:
    """Why a dotted override key names no gear-set key ("" when it does)."""
    if not isinstance(key, str) or not key or "" in key.split("."):
        return f"must be a dotted gear-set key such as mesh.sun_planet.backlash_um, got {type_name(key)}"
    if key in known:
        return ""
    parts = key.split(".")
    for depth in range(1, len(parts)):
        prefix = ".".join(parts[:depth])
        if prefix in known and known[prefix].kind != MEMBER_TABLE:
            return f"{prefix} is a value, not a table"
    table, _, last = key.rpartition(".")
    f = known.get(table)
    if f is not None and f.kind == MEMBER_TABLE:       # gearset.profile_shift.sun
        return "" if last in f.members else (f"{table} has no member {last!r}{did_you_mean(last, f.members)}; "
                                             f"members: {', '.join(f.members)}")
    if any(k.startswith(key + ".") for k in known):
        return f"{key} is a table; set one of its keys"
    if any(k.startswith(table + ".") for k in known):
        return ""          # a known table: the schema check names the unknown key with its did-you-mean
    return f"unknown gear-set key{_key_suggestion(key, known)}"


def apply_overrides(doc: dict[str, Any], overrides: Mapping[str, Any], where=None) -> None:
    """Write ``{"mesh.sun_planet.backlash_um": 50}`` into a parsed gear-set document in place (a
    value of None removes the key).  A key outside every table of the schema is refused first,
    with a did-you-mean on the whole key or on its last part (``gearbox.backlash_um``: the two
    meshes' ``backlash_um``); an unknown key of a known table is left to the schema check, which
    names it with the file.  ``where(key)`` prefixes each message (default ``overrides['KEY']: ``).
    ParameterError listing every problem."""
    if not isinstance(overrides, Mapping):
        raise ParameterError(f"overrides: must be a mapping of dotted gear-set keys to values, got "
                             f"{type_name(overrides)}")
    where = where or (lambda key: f"overrides[{key!r}]: ")
    known = gearset_keys()
    problems = []
    for key in overrides:
        why = _override_problem(key, known)
        if why:
            problems.append(f"{where(key)}{why}")
    if problems:
        raise ParameterError(problems)
    for key, value in overrides.items():
        path = key.split(".")
        if value is None:
            table = doc
            for part in path[:-1]:
                table = table.get(part, {}) if isinstance(table, Mapping) else {}
            if isinstance(table, dict):
                table.pop(path[-1], None)
            continue
        set_key(doc, path, value, where(key))


def load_gearset(source: str | os.PathLike | Mapping[str, Any] | GearSet,
                 overrides: Mapping[str, Any] | None = None, *, label: str | None = None,
                 where=None, argument: str = "source") -> GearSet:
    """The one way in of a gear set: parse -> override -> check -> build.

    ``source``: a preset name, a TOML file, an already-parsed mapping or a ``GearSet`` (whose
    document is taken again).  ``overrides``: dotted keys and values applied to the document
    before it is checked (``{"mesh.sun_planet.backlash_um": 50}``; None removes a key).
    ``label``: how messages and ``params.origin`` name the result; ``{source}`` in it stands for
    the source's own label (default ``"{source} with overrides"`` when there are overrides).
    ``where(key)``: the prefix of an override's messages (the CLI's ``--set 'KEY=VALUE': ``).
    ``argument``: how a wrong type of ``source`` is named (a caller's own parameter name).

    Raises ParameterError naming the argument, file, section and key for anything invalid,
    before any computation is done with the values.
    """
    import copy

    if isinstance(source, GearSet):
        if not overrides and label is None:
            return source
        doc, src_label = source.params.raw, source.params.origin
    elif isinstance(source, Mapping):
        doc, src_label = source, "<parameters>"
    elif isinstance(source, (str, os.PathLike)):
        path, src_label = resolve_source(source)
        doc = read_toml(path, src_label)
    else:
        raise ParameterError(f"{argument}: must be a preset name, a gear-set file, a mapping or a GearSet, got "
                             f"{type_name(source)}")
    if overrides:
        doc = copy.deepcopy(dict(doc))          # the caller's mapping (or GearSet) stays as it was
        apply_overrides(doc, overrides, where)
    text = label if label is not None else ("{source} with overrides" if overrides else "{source}")
    return GearSet(parse_gearset(doc, text.replace("{source}", src_label)))


def reference_markdown() -> str:
    """docs/parameters.md: every key of the file format, generated from the schema above."""
    from .schema import markdown_reference
    head = ("# Gear-set parameter files: key reference\n\n"
            "Generated from the schema in `fmu_gearbox/physics/params.py` by `make docs`; "
            "a test fails when this file is out of date.  Units are SI except where the key name "
            "says otherwise (`_mm`, `_deg`, `_um`).  Omitted optional keys are derived from the "
            "geometry where the description says so (`fmu-gearbox params FILE` lists what was "
            "derived and how).\n\n")
    return head + markdown_reference(ALL_SECTIONS)


if __name__ == "__main__":  # `python -m fmu_gearbox.physics.params` prints the reference
    print(reference_markdown(), end="")
