"""PlanetaryGearbox FMU: one planetary stage.  A native FMU: the variables declared here, the
model class ``GEARBOX_MODEL`` in ``csrc/fmus/gearbox_fmu.c`` over the C gear model
(``csrc/model/gm_*.c``, the one the Python Simulator runs too).

One FMU per gear set (the number of planets fixes the variable set), resolved by the package's
one loader, ``physics.params.load_gearset`` (a preset, a file, a mapping or a GearSet, with dotted
overrides), as ``simulate`` and the Simulator resolve it.  The resolved set travels inside the FMU
twice: as ``resources/gearset.txt``, what the C model reads (physics/dynamics/cdata.py: geometry,
masses, derived phases, every key), and as ``resources/gearset.toml``, the document it was checked
from, for people and for the run logs (the file's own text when nothing was overridden).  Ports ``sun``, ``ring``, ``carrier``
follow the convention of variables.py; exactly one port is ``fixed`` (it sets the kinematics of the
initial state) unless ``nominal.fixed_member`` names the member a differential stage is referred to.
Tunable physics options are parameters named by their gear-set key
(``mesh.sun_planet.backlash_um``) and applied over the file at initialization; ``-1`` (or ``''``)
means "as in the file".  Every output is computed from the state at the end of a step; a speed
port's torque and a torque port's echo are the only ones that follow the inputs.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Mapping

from ..errors import ParameterError
from ..physics import params as gearset_params
from .spec import FmuSpec
from .variables import BOOLEAN, INPUT, INTEGER, OUTPUT, PARAMETER, PORT_CAUSALITIES, STRING, Var, port_variables, real

MODEL_CLASS = "GEARBOX_MODEL"
DESCRIPTION = ("Planetary gear stage (fmu-gearbox): phased mesh stiffness, backlash, clearances, gravity, "
               "base motion")
PORTS = ("carrier", "ring", "sun")  # the gear model's member order
SOURCES = ("fmus/gearbox_fmu.c", "model/gm_data.c", "model/gm_text.c", "model/gm_tables.c", "model/gm_model.c", "model/gm_kernel.c", "model/gm_summary.c",
           "model/gm_linalg.c")

# (gear-set key, unit, description): applied over the file when not -1
TUNABLES = [
    ("mesh.sun_planet.backlash_um", "um", "sun-planet backlash (-1: as in the file, none = no back-side contact)"),
    ("mesh.ring_planet.backlash_um", "um", "ring-planet backlash (-1: as in the file)"),
    ("mesh.sun_planet.damping_ratio", "1", "sun-planet mesh damping ratio (-1: as in the file)"),
    ("mesh.ring_planet.damping_ratio", "1", "ring-planet mesh damping ratio (-1: as in the file)"),
    ("carrier.bearing_clearance_um", "um", "carrier bearing radial clearance (-1: as in the file)"),
    ("planet.bearing_clearance_um", "um", "planet bearing radial clearance (-1: as in the file)"),
    ("sun.bearing_clearance_um", "um", "sun bearing radial clearance (-1: as in the file)"),
    ("ring.bearing_clearance_um", "um", "ring bearing radial clearance (-1: as in the file)"),
    ("carrier.bearing_damping_ratio", "1", "carrier bearing damping ratio (-1: as in the file)"),
    ("planet.bearing_damping_ratio", "1", "planet bearing damping ratio (-1: as in the file)"),
    ("errors.eccentricity.sun_um", "um", "sun runout (-1: as in the file)"),
    ("errors.eccentricity.carrier_um", "um", "carrier pin-circle runout (-1: as in the file)"),
    ("errors.unbalance.sun_um", "um", "sun mass-centre offset (-1: as in the file)"),
]
STRING_TUNABLES = [
    ("mesh.sun_planet.model", "sun-planet stiffness model: constant, rectangular, trapezoidal, fourier, table "
                              "('' = as in the file)"),
    ("mesh.ring_planet.model", "ring-planet stiffness model ('' = as in the file)"),
]
PER_PLANET = [
    ("errors.planet_pin.tangential_um", "um", "pin position error along the carrier rotation"),
    ("errors.planet_pin.radial_um", "um", "pin position error outward"),
]
BASE_MOTION = [("gravity", "m/s2", "gravity vector"), ("angular_velocity", "rad/s", "housing angular velocity"),
               ("angular_acceleration", "rad/s2", "housing angular acceleration"),
               ("linear_acceleration", "m/s2", "linear acceleration of the housing origin")]
MESHES = ("sun_planet", "ring_planet")
# Statistics over the last communication step (trapezoidal time averages over the internal
# steps, end points included; C aux blocks, gm_model.h): honest envelopes at any output rate.
# Also per planet ``bearing_force_max_step`` and ``te_sun_to_carrier_min_step`` / ``_max_step``:
# the extremes over the internal steps' samples and the step's end (without the switching
# instants of a stepped wave, which only the loaded-flank force extremes include).
STEP_STATISTICS = [
    ("force_min_step", "N", "smallest loaded-flank force within the last communication step"),
    ("force_mean_step", "N", "time-mean loaded-flank force over the last communication step"),
    ("force_rms_step", "N", "RMS loaded-flank force over the last communication step"),
    ("te_min_step", "m", "smallest transmission error within the last communication step"),
    ("te_max_step", "m", "largest transmission error within the last communication step"),
    ("te_mean_step", "m", "time-mean transmission error over the last communication step"),
    ("te_rms_step", "m", "RMS transmission error over the last communication step"),
    ("back_force_max_step", "N", "largest other-flank force within the last communication step"),
    ("back_force_min_step", "N", "smallest other-flank force within the last communication step"),
]


# Internal-rate signals without changing the co-simulation step: with the parameter ``oversample``
# each mesh's loaded-flank force at OVERSAMPLE evenly spaced times of the last communication step
# (the last at its end), interpolated between the internal steps (gm_set_oversampling).
OVERSAMPLE = 8


def _maximum(key: str) -> float | None:
    """The gear-set schema's upper bound of a tunable key (the FMU parameter gets the same)."""
    section, name = key.rsplit(".", 1)
    if section.startswith("mesh."):
        table = gearset_params.MESH_SECTIONS.get(section.split(".", 1)[1])
    else:
        table = gearset_params.MEMBER_SECTIONS.get(section)
    if table is None:   # errors.*: no upper bound
        return None
    field = table.field_map().get(name)
    return None if field is None else field.maximum


def declare_three_d(n_planets: int) -> list[Var]:
    """The 3-D model's outputs (docs/three-d-dynamics.md), appended to a gearbox FMU built with
    ``three_d``: per planet and mesh the axial mesh force, tilting moment and face-load factor, per
    body (carrier, ring, sun ports, planets) its bearing stations' and axial bearing's forces and
    its out-of-plane coordinates.  gearbox_fmu.c binds them when they are there."""
    out: list[Var] = []
    for i in range(1, n_planets + 1):
        for mesh in MESHES:
            out += [real(f"{mesh}[{i}].axial_force", OUTPUT, f"{mesh} mesh {i}: axial mesh force on the planet", "N"),
                    real(f"{mesh}[{i}].tilting_moment", OUTPUT, f"{mesh} mesh {i}: tilting mesh moment", "N.m"),
                    real(f"{mesh}[{i}].face_load_factor", OUTPUT,
                         f"{mesh} mesh {i}: face-load factor K_Hbeta of the loaded flank (0: out of contact)", "1")]
    bodies = list(PORTS) + [f"planet[{i}]" for i in range(1, n_planets + 1)]
    for body in bodies:
        out += [real(f"{body}.bearing_a_force", OUTPUT, f"{body}: support force at bearing station A", "N"),
                real(f"{body}.bearing_b_force", OUTPUT, f"{body}: support force at bearing station B", "N"),
                real(f"{body}.axial_bearing_force", OUTPUT, f"{body}: axial support force on the body", "N"),
                real(f"{body}.z", OUTPUT, f"{body}: axial displacement of the mass centre", "m"),
                real(f"{body}.tilt_1", OUTPUT, f"{body}: tilt about its first transverse axis (x; a planet's radial)",
                     "rad"),
                real(f"{body}.tilt_2", OUTPUT, f"{body}: tilt about its second transverse axis (y; a planet's "
                     f"tangential)", "rad")]
    return out


ELASTIC_RING_SUFFIX = "_elastic_ring"
# ... and with the ring's out-of-plane modes (3-D, [elastic_ring] out_of_plane = true): more
# variables, so another identifier (the two FMUs of one set can sit in one folder)
RING_OUT_OF_PLANE_SUFFIX = "_out_of_plane"
# The elastic ring's tunable numerics (docs/elastic-ring.md "The gearbox FMU"): the Simulator's
# SimulationOptions.ring_damping_ratio and ring_cutoff_hz, applied by gearbox_fmu.c over the modes
# built into resources/gearset.txt at initialization (the modes themselves -- nodal diameters, rim,
# supports -- fix the variable set and the state size's upper bound, so they stay build-time data).
RING_DAMPING = "ring.modal_damping_ratio"
RING_CUTOFF = "ring.mode_cutoff_hz"


RING_MODE_PREFIX = "ring.modal_coordinate."


def ring_mode_labels(nodal_diameters: int) -> list[str]:
    """``n<n>_<branch>_<cos|sin>`` of the free-ring modes up to ``nodal_diameters``, in
    physics.elastic_ring.free_ring_modes' order (the gear-set text's, which gearbox_fmu.c names
    the same way): n = 0 breathing, n = 1 an extensional pair, n >= 2 a bending pair then an
    extensional pair -- simulate --out's q_ring_modes columns."""
    out = ["n0_breathing_cos"]
    for n in range(1, nodal_diameters + 1):
        for branch in (("extensional",) if n == 1 else ("bending", "extensional")):
            out += [f"n{n}_{branch}_cos", f"n{n}_{branch}_sin"]
    return out


def declare_elastic_ring(n_planets: int, mode_labels: list[str] | None = None) -> list[Var]:
    """The elastic ring's outputs (docs/elastic-ring.md), appended to a gearbox FMU of a gear set
    with [ring] model = "elastic": per planet the ring's elastic radial (outward) and tangential
    deflection at that planet's ring-mesh point, the ring's rigid-body motion excluded (the
    Simulator's ``ring_radial_deflection_m``, ``ring_tangential_deflection_m``); before them the
    parameters RING_DAMPING and RING_CUTOFF; after them one modal coordinate per free-ring mode
    built in (``mode_labels``, ring_mode_labels; None: those up to n = 2, as docs/fmus.md shows
    them), the Simulator's ``q_ring_modes``.  Their unit m.kg^0.5 has no FMI 2 base-unit form
    (integer exponents), so it is in the description.  gearbox_fmu.c binds them when they are there."""
    from ..physics.dynamics.elastic_ring_data import DEFAULT_DAMPING_RATIO

    out: list[Var] = [
        real(RING_DAMPING, PARAMETER, "elastic ring: modal damping ratio of every free-ring mode (fraction of "
             "critical; bolted and welded steel structures: 0.01-0.03)", "1", DEFAULT_DAMPING_RATIO, min=0.0,
             max=0.999),
        real(RING_CUTOFF, PARAMETER, "elastic ring: leave out the free-ring modes above this frequency (modal "
             "truncation: the stiff extensional modes go first and the step grows; 0 = every mode built in)",
             "Hz", 0.0, min=0.0)]
    for i in range(1, n_planets + 1):
        out += [real(f"ring.radial_deflection[{i}]", OUTPUT,
                     f"elastic ring: radial (outward) elastic deflection at planet {i}'s mesh point", "m"),
                real(f"ring.tangential_deflection[{i}]", OUTPUT,
                     f"elastic ring: tangential elastic deflection at planet {i}'s mesh point (along the "
                     f"planet angle)", "m")]
    for label in ring_mode_labels(2) if mode_labels is None else mode_labels:
        out.append(real(RING_MODE_PREFIX + label, OUTPUT,
                        f"elastic ring: modal coordinate of free-ring mode {label} [m.kg^0.5] (unit modal mass; "
                        f"W, V of the mode times it is its deflection; 0 when ring.mode_cutoff_hz leaves it out)",
                        None))
    return out


def declare_elastic_ring_out_of_plane(n_planets: int, mode_labels: list[str] | None = None) -> list[Var]:
    """The elastic ring's out-of-plane outputs (docs/elastic-ring.md "In the 3-D model"), appended
    after declare_elastic_ring's to a 3-D gearbox FMU of a gear set with [elastic_ring] out_of_plane
    = true: per planet the ring's elastic axial deflection and the twist of its section at that
    planet's ring-mesh point (the Simulator's ``ring_axial_deflection_m``, ``ring_twist_rad``), then
    one modal coordinate per out-of-plane mode built in (``mode_labels``:
    elastic_ring_oop.mode_labels; None: those up to n = 2, as docs/fmus.md shows them), after the
    in-plane ones in the Simulator's ``q_ring_modes``.  ring.modal_damping_ratio and
    ring.mode_cutoff_hz apply to these modes too.  gearbox_fmu.c binds them when they are there."""
    out: list[Var] = []
    for i in range(1, n_planets + 1):
        out += [real(f"ring.axial_deflection[{i}]", OUTPUT,
                     f"elastic ring: axial elastic deflection (along the gearbox axis, +z) at planet {i}'s mesh point, "
                     f"from its out-of-plane modes", "m"),
                real(f"ring.twist[{i}]", OUTPUT,
                     f"elastic ring: twist of the rim section about the ring's tangent at planet {i}'s mesh point, "
                     f"from its out-of-plane modes", "rad")]
    if mode_labels is None:
        mode_labels = ["n0_out_of_plane_twist_cos", "n1_out_of_plane_twist_cos", "n1_out_of_plane_twist_sin"] + [
            f"n2_out_of_plane_{b}_{o}" for b in ("bending", "twist") for o in ("cos", "sin")]
    for label in mode_labels:
        out.append(real(RING_MODE_PREFIX + label, OUTPUT,
                        f"elastic ring: modal coordinate of free-ring out-of-plane mode {label} [m.kg^0.5] (unit modal "
                        f"mass; W, PHI of the mode times it is its axial deflection and twist; 0 when "
                        f"ring.mode_cutoff_hz leaves it out)", None))
    return out


RING_BOLT_PREFIX = "ring.bolt"   # [b].axial_deflection / .twist / .axial_force / .tilting_moment, b from 1
# (name, unit, what) of each 3-D bolt's out-of-plane outputs (the Simulator's ring_bolt_oop.OUTPUT_KEYS' order)
RING_BOLT_OOP_OUTPUTS = (
    ("axial_deflection", "m", "axial deflection (along the gearbox axis, +z) its axial spring sees: the ring's rigid "
                              "axial motion and tilt at the bolt plus its out-of-plane modes"),
    ("twist", "rad", "twist about the ring's tangent its tilting spring sees: the ring's rigid tilt at the bolt plus "
                     "its out-of-plane modes"),
    ("axial_force", "N", "axial force it carries, spring and damper (k_ax w + c_ax dw/dt; > 0: the ring displaced along +z "
                             "there, the bolt pulling it back)"),
    ("tilting_moment", "N.m", "tilting moment it carries about the ring's tangent, spring and damper "
                              "(k_tilt phi + c_tilt dphi/dt)"))


def declare_ring_bolts_out_of_plane(n_bolts: int) -> list[Var]:
    """Each 3-D bolt's out-of-plane deflection and load (docs/elastic-ring.md "On bolts"), appended last
    to a 3-D gearbox FMU of a set on S = ``n_bolts`` bolts with [elastic_ring] out_of_plane = true (so the
    variables before keep their value references): per bolt b = 1 .. S ``ring.bolt[b].axial_deflection``
    [m], ``.twist`` [rad], ``.axial_force`` [N], ``.tilting_moment`` [N m] (the Simulator's
    ``ring_bolt_axial_deflection_m[b - 1]`` and the rest; gearbox_fmu.c: the kernel's
    gm_ring_bolt_out_of_plane at the published row's q and v).  None without the out-of-plane modes:
    the text then has no k_ax, k_tilt of its own (the bolts' rigid equivalent is in the 3-D supports)."""
    return [real(f"{RING_BOLT_PREFIX}[{b}].{name}", OUTPUT, f"elastic ring on bolts: bolt {b}'s {what}", unit)
            for b in range(1, n_bolts + 1) for name, unit, what in RING_BOLT_OOP_OUTPUTS]


def _ring_bolts_out_of_plane(gs, ring_oop: bool) -> int:
    """S, the bolts of a 3-D elastic ring with its out-of-plane modes (0 without either)."""
    if not ring_oop:
        return 0
    from ..physics.elastic_ring import elastic_ring_data

    return elastic_ring_data(gs).supports


def _ring_out_of_plane(gs, three_d: bool) -> bool:
    """A 3-D elastic-ring FMU runs the ring's out-of-plane modes when the set's [elastic_ring]
    out_of_plane says so (the Simulator reads the same key: elastic_ring_oop.wanted)."""
    from ..physics.dynamics.elastic_ring_oop import wanted

    return wanted(gs, three_d)


def _built_ring_modes(gs) -> list[str]:
    """The labels of the modes gearset_text builds into an elastic-ring FMU (every mode up to the
    set's [elastic_ring] nodal_diameters: the cutoff is the ring.mode_cutoff_hz parameter's)."""
    from ..physics.elastic_ring import elastic_ring_data

    return ring_mode_labels(elastic_ring_data(gs).nodal_diameters)


HOUSING_SUFFIX = "_housing"
# The flexible housing's tunable numerics (docs/housing.md "The gearbox FMU"): the Simulator's
# SimulationOptions.housing_damping_ratio, applied by gearbox_fmu.c over the modes built into
# resources/gearset.txt at initialization (the modes -- the file's matrices and seats, the state
# size -- are build-time data).
HOUSING_DAMPING = "housing.modal_damping_ratio"


HOUSING_SEAT_PREFIX = "housing.seat."
HOUSING_MODES = "housing.modal_coordinate"   # [k], k from 1: an array in FMI's structured naming
HOUSING_BOLT_PREFIX = "housing.ring_bolt"     # [b].radial / .tangential, b from 1 (per-bolt seats)
# a seat's directions, as the Simulator's housing_seat_motion has them (x [m], y [m], θ [rad]) and
# the file's seat_dofs columns order them; gearbox_fmu.c names them the same way
SEAT_DIRECTIONS = (("x", "m", "displacement along the housing's x axis"),
                   ("y", "m", "displacement along the housing's y axis"),
                   ("theta", "rad", "rotation about the housing's z axis"))


def declare_housing(seats: Mapping[str, tuple] | None = None, frequencies_hz=(), ring_bolts: int = 0) -> list[Var]:
    """The flexible housing's variables, appended to a gearbox FMU built with a housing
    super-element (fmu_spec ``housing``): the parameter HOUSING_DAMPING; then per seated member
    (``seats``: the file's {member: (x, y, θ coordinate or -1)}, in the kernel's member order
    carrier, ring, sun) its seat's motion ``housing.seat.<member>.x`` [m], ``.y`` [m], ``.theta``
    [rad] in housing axes (the Simulator's ``housing_seat_motion``; a direction the file keeps
    rigid outputs 0); then per coupled free mode built in (``frequencies_hz``, ascending: the
    modes of housing_data.time_modes, the order of the gear-set text's ``housing.modes``; None
    leaves the frequency out of the description) its modal coordinate
    ``housing.modal_coordinate[k]``, k from 1 (the Simulator's ``housing_modal_q[k - 1]``; an
    array, since a structured name's part cannot be a number).  The modal coordinate's unit
    m.kg^0.5 (unit modal mass) has no FMI 2 base-unit form, so it is in the description, as the
    elastic ring's.  ``ring_bolts`` (S, a file with per-bolt seats instead of a ring seat: docs/housing.md
    "Per-bolt seats") adds, after the modal coordinates, ``housing.seat.ring.x``, ``.y``, ``.theta``: the
    bolts' stiffness-weighted rigid equivalent of their housing ends, the seat the ring's lumped support
    acts against (the Simulator's ``housing_seat_motion["ring"]``; the text's ring seat rows, which
    gearbox_fmu.c publishes as a seat's), then per bolt b = 1 .. S its housing end
    ``housing.ring_bolt[b].radial``, ``.tangential`` [m] at the bolt's angle (the Simulator's
    ``housing_ring_bolt_motion[b - 1]``; gearbox_fmu.c: the text's housing.ring_bolts rows times the
    modal coordinates), then per bolt the whole force it carries (spring and damper)
    ``housing.ring_bolt[b].radial_force``,
    ``.tangential_force`` [N] (the Simulator's ``housing_ring_bolt_force_N[b - 1]``; gearbox_fmu.c: the
    kernel's gm_ring_bolt_ends, as the run summary folds it).  Without ``seats`` and ``frequencies_hz`` only the parameter
    (what start_outputs needs).  gearbox_fmu.c binds the outputs when they are there."""
    from ..physics.dynamics.housing_data import DEFAULT_DAMPING_RATIO, SEAT_ORDER

    out = [real(HOUSING_DAMPING, PARAMETER, "flexible housing: modal damping ratio of every housing mode (fraction "
                "of critical; bolted and welded steel structures: 0.01-0.03)", "1", DEFAULT_DAMPING_RATIO, min=0.0,
                max=0.999)]
    seats = seats or {}
    for member in (m for m in SEAT_ORDER if m in seats):
        for (direction, unit, what), dof in zip(SEAT_DIRECTIONS, seats[member]):
            rigid = " (0: the housing file keeps this direction rigid)" if dof == -1 else ""
            out.append(real(f"{HOUSING_SEAT_PREFIX}{member}.{direction}", OUTPUT,
                            f"flexible housing: {member}'s seat (the bore of its bearing), {what}{rigid}", unit))
    for k, f in enumerate(frequencies_hz, start=1):
        at = "" if f is None else f" ({float(f):.6g} Hz)"    # None: docs/fmus.md's example, no file
        out.append(real(f"{HOUSING_MODES}[{k}]", OUTPUT,
                        f"flexible housing: modal coordinate of coupled free mode {k}{at} [m.kg^0.5] "
                        f"(unit modal mass: the mode's seat motion per unit coordinate times it is the mode's part of "
                        f"the seats' motion)", None))
    if ring_bolts and "ring" not in seats:   # appended: the variables before keep their value references
        for direction, unit, what in SEAT_DIRECTIONS:
            out.append(real(f"{HOUSING_SEAT_PREFIX}ring.{direction}", OUTPUT,
                            f"flexible housing: the ring's seat on its {ring_bolts} per-bolt seats, {what}: the "
                            f"stiffness-weighted least-squares rigid motion of the bolts' housing ends (what the "
                            f"ring's lumped support acts against)", unit))
        for b in range(ring_bolts):   # then each bolt's housing end (the Simulator's housing_ring_bolt_motion)
            for direction in ("radial", "tangential"):
                out.append(real(f"{HOUSING_BOLT_PREFIX}[{b + 1}].{direction}", OUTPUT,
                                f"flexible housing: the housing end of the ring's bolt ring_bolt_{b} (its per-bolt "
                                f"seat), {direction} displacement at the bolt's angle", "m"))
        for b in range(ring_bolts):   # then each bolt's force, spring and damper (appended after: the
            for direction in ("radial", "tangential"):   # Simulator's housing_ring_bolt_force_N)
                stretched = " (> 0: the bolt stretched outward, the ring pulled in)" if direction == "radial" else ""
                out.append(real(f"{HOUSING_BOLT_PREFIX}[{b + 1}].{direction}_force", OUTPUT,
                                f"flexible housing: the force of the ring's bolt ring_bolt_{b} (spring and "
                                f"damper), {direction} at the bolt's angle{stretched}", "N"))
    return out


def housing_superelement(housing):
    """A housing argument as a superelement.SuperElement: one already, or the path of its .npz file
    (read and checked by load_superelement: a missing or malformed file is a ParameterError
    naming it)."""
    from ..physics.superelement import SuperElement, load_superelement

    if housing is None or isinstance(housing, SuperElement):
        return housing
    if isinstance(housing, (str, os.PathLike)):
        return load_superelement(housing)
    raise ParameterError(f"housing: a SuperElement or the path of its .npz file, got {type(housing).__name__}")


def _housing_description(housing, modes) -> str:
    """What the model description says of the housing an FMU carries: its file, its own
    description, its size and the modes built in."""
    what = f"; {housing.description}" if housing.description else ""
    freqs = modes.frequencies_hz
    seats = list(housing.seats) + ([f"ring on {housing.n_ring_bolts} bolts"] if housing.n_ring_bolts else [])
    return (f" on a flexible housing ({Path(housing.source).name}{what}: {housing.n_dof} coordinates, seats "
            f"{', '.join(seats)}; {modes.n_modes} coupled modes {freqs[0]:.4g}-{freqs[-1]:.4g} Hz)")


def declare(n_planets: int) -> list[Var]:
    n = n_planets
    out: list[Var] = []
    defaults = {"carrier": "torque", "ring": "fixed", "sun": "torque"}  # free-wheeling at nominal speed
    for port in PORTS:
        out += port_variables(port, port, PORT_CAUSALITIES, defaults[port])
    out += [
        Var("nominal.input_member", STRING, PARAMETER,
            "member driven at nominal.speed_rpm for the initial state (sun, ring or carrier)", start="sun"),
        real("nominal.speed_rpm", PARAMETER, "speed of the input member for the initial state and the "
             "step size (mesh period)", "rpm", 1000.0),
        real("nominal.output_torque_Nm", PARAMETER, "load torque magnitude for the initial static "
             "equilibrium", "N.m", 0.0, min=0.0),
        Var("nominal.fixed_member", STRING, PARAMETER,
            "a differential stage (no port fixed): the member the operating point is referred to "
            "('' = the fixed port)", start=""),
        real("nominal.frame_speed_rpm", PARAMETER, "a differential stage: speed of nominal.fixed_member "
             "(nominal.speed_rpm is then the input's speed relative to it)", "rpm", 0.0),
        Var("steps_per_mesh", INTEGER, PARAMETER, "internal steps per mesh period (at least)", start=64,
            min=8, max=100000),
        Var("integrator", STRING, PARAMETER, "verlet or rk4", start="verlet"),
        real("max_omega_h", PARAMETER, "step bound omega_max h <= this (omega_max: highest natural frequency "
             "at the start; 1 = the stability bound; 1/4 keeps force statistics within 2 %, 1/16 load sharing "
             "of rectangular stiffness waves: docs/validation.md)", "1", 1.0, min=1e-3, max=1.0),
        Var("oversample", BOOLEAN, PARAMETER,
            f"also output each mesh's loaded-flank force at {OVERSAMPLE} times per communication step "
            f"(<mesh>[i].force_at[1..{OVERSAMPLE}]): spectra beyond the communication rate's Nyquist "
            f"frequency without a shorter step", start=False),
    ]
    out += [real(key, PARAMETER, desc, unit, -1.0, min=-1.0, max=_maximum(key)) for key, unit, desc in TUNABLES]
    out += [Var(key, STRING, PARAMETER, desc, start="") for key, desc in STRING_TUNABLES]
    for key, unit, desc in PER_PLANET:
        out += [real(f"{key}[{i + 1}]", PARAMETER, f"{desc}, planet {i + 1}", unit, 0.0) for i in range(n)]
    for name, unit, desc in BASE_MOTION:
        out += [real(f"{name}_{c}", INPUT, f"{desc}, housing {c}", unit) for c in "xyz"]
    for m in PORTS:
        out += [real(f"{m}.x", OUTPUT, f"{m} centre displacement, carrier-frame x", "m"),
                real(f"{m}.y", OUTPUT, f"{m} centre displacement, carrier-frame y", "m")]
    for i in range(1, n + 1):
        out += [real(f"planet[{i}].spin_angle", OUTPUT, f"planet {i} rotation relative to the carrier", "rad"),
                real(f"planet[{i}].zeta", OUTPUT, f"planet {i} radial displacement", "m"),
                real(f"planet[{i}].eta", OUTPUT, f"planet {i} tangential displacement", "m"),
                real(f"planet[{i}].bearing_radial", OUTPUT, f"planet {i} bearing force on the pin, radial", "N"),
                real(f"planet[{i}].bearing_tangential", OUTPUT, f"planet {i} bearing force on the pin, tangential", "N"),
                real(f"planet[{i}].bearing_force_max_step", OUTPUT,
                     f"planet {i}: largest bearing force magnitude |(radial, tangential)| within the last "
                     f"communication step", "N")]
        for mesh in MESHES:
            out += [real(f"{mesh}[{i}].force", OUTPUT, f"{mesh} mesh {i}: loaded-flank force", "N"),
                    real(f"{mesh}[{i}].back_force", OUTPUT, f"{mesh} mesh {i}: other-flank force", "N"),
                    real(f"{mesh}[{i}].force_max_step", OUTPUT,
                         f"{mesh} mesh {i}: largest loaded-flank force within the last communication step", "N"),
                    real(f"{mesh}[{i}].lsc_cycle", OUTPUT,
                         f"{mesh} mesh {i}: load sharing coefficient of the last complete mesh cycle", "1"),
                    real(f"{mesh}[{i}].te", OUTPUT, f"{mesh} mesh {i}: transmission error (loaded-flank compression)", "m"),
                    Var(f"{mesh}[{i}].contact", INTEGER, OUTPUT,
                        f"{mesh} mesh {i}: 0 separated, 1 loaded flank, 2 other flank, 3 both (wedged)", start=1)]
            out += [real(f"{mesh}[{i}].{stat}", OUTPUT, f"{mesh} mesh {i}: {desc}", unit)
                    for stat, unit, desc in STEP_STATISTICS]
            out += [real(f"{mesh}[{i}].force_at[{k}]", OUTPUT,
                         f"{mesh} mesh {i}: loaded-flank force at {k}/{OVERSAMPLE} of the last communication step "
                         f"(parameter oversample; otherwise the force at its end)", "N")
                    for k in range(1, OVERSAMPLE + 1)]
    out += [real("lsc_cycle", OUTPUT, "largest load sharing coefficient of the last complete mesh cycle", "1", 1.0),
            real("te_sun_to_carrier", OUTPUT, "compound sun-to-carrier transmission error r_bs (theta_s - i theta_c)", "m"),
            real("te_sun_to_carrier_min_step", OUTPUT,
                 "smallest te_sun_to_carrier within the last communication step", "m"),
            real("te_sun_to_carrier_max_step", OUTPUT,
                 "largest te_sun_to_carrier within the last communication step", "m"),
            real("mesh_frequency", OUTPUT, "mesh frequency at the nominal operating point", "Hz")]
    return out


def fmu_spec(source, overrides: Mapping[str, Any] | None = None, *, name: str | None = None,
             label: str | None = None, where=None, three_d: bool = False, housing=None) -> FmuSpec:
    """The PlanetaryGearbox FMU of one gear set, resolved by the package's one loader
    (``physics.params.load_gearset``: parse -> override -> check -> build), so an FMU and the
    Simulator cannot see different gear sets, and a bad set is refused here, not inside a host,
    with the loader's messages.

    ``source``: a preset name, a gear-set file, a parsed mapping or a ``GearSet``; ``overrides``:
    dotted gear-set keys and values applied before the check (``{"mesh.sun_planet.backlash_um":
    50}``).  ``name``: the model identifier's suffix (``PlanetaryGearbox_<name>``; default the
    file's or preset's stem, else the gear set's ``name``): give one when an overridden set is
    built beside the set it came from.  Both resources come from the resolved gear set:
    ``gearset.txt`` (what the C model reads) and ``gearset.toml`` (the document it was checked
    from: the file's own text when that is the document, else the document written out).
    ``label``, ``where``: how the loader's messages name the result and each override (the CLI's
    ``--set 'KEY=VALUE': ``; physics.params.load_gearset).  ``three_d``: the 3-D model
    (docs/three-d-dynamics.md): the gear-set text carries its coefficients, the FMU has the planar
    FMU's variables plus declare_three_d's outputs, and its identifier ends in ``_3d``.

    A gear set with [ring] model = "elastic" (docs/elastic-ring.md) gets the elastic ring: the
    gear-set text carries its modes (the set's [elastic_ring] data, modal damping
    elastic_ring_data.DEFAULT_DAMPING_RATIO), the FMU has the planar FMU's variables plus
    declare_elastic_ring's outputs, and its identifier ends in ``_elastic_ring``.  With
    ``three_d`` both: the 3-D outputs, then the ring's (``PlanetaryGearbox_NAME_3d_elastic_ring``;
    the Simulator's ``SimulationOptions(three_d=True)`` text, docs/elastic-ring.md "In the 3-D
    model"), on bolts too ([elastic_ring] supports >= 3: in plane the planar FMU's bolts, out of
    plane their rigid-ring equivalent in place of the ring's [three_d.ring] supports, the Simulator's text).
    With ``three_d`` and the set's ``[elastic_ring] out_of_plane = true`` also the ring's
    out-of-plane modes (the text the Simulator makes from the same key), declare_elastic_ring_out_of_plane's
    outputs after the ring's, and the identifier ``..._3d_elastic_ring_out_of_plane``; refused for a
    double helix, face slices or bolts, naming the key.

    ``housing``: a flexible housing (docs/housing.md), a superelement.SuperElement or the path of
    its .npz file: the gear-set text carries its coupled free modes (the Simulator's
    ``SimulationOptions(housing=...)`` text, modal damping housing_data.DEFAULT_DAMPING_RATIO, the
    parameter HOUSING_DAMPING over it), the FMU has declare_housing's variables after the others
    (the parameter, each seat's motion, each mode's coordinate), the description names the file,
    and the identifier ends in ``_housing``; with the elastic ring both (``..._elastic_ring_housing``: the ring's outputs
    and parameters, then the housing's; docs/elastic-ring.md "On a flexible housing").  Refused
    (ParameterError) for a missing or malformed file, as the Simulator refuses them.  With
    ``three_d`` too (``PlanetaryGearbox_NAME_3d_housing``): the 3-D FMU's variables, then the
    housing's; its modes follow the out-of-plane coordinates in the state, as in the Simulator
    (docs/housing.md "Under the 3-D model").  All three (``..._3d_elastic_ring_housing``): the 3-D
    elastic-ring FMU's variables, then the housing's, the housing's modes after the ring's in the
    state (docs/elastic-ring.md "On a flexible housing"; a ring seat in z and tilts too: "The ring's
    seat in z and tilts")."""
    from ..physics.dynamics import housing_data
    from ..physics.dynamics.cdata import gearset_text
    from ..physics.dynamics.elastic_ring_data import is_elastic
    from ..physics.params import load_gearset

    housing = housing_superelement(housing)
    gs = load_gearset(source, overrides, label=label, where=where)
    elastic = is_elastic(gs)
    # first: the text refuses what the elastic-ring kernel cannot run (bolts on a turning ring) and
    # what the housing kernel cannot (a carrier seat on a carrier whose bearing goes to the ring, an
    # elastic ring's seat of six directions).  The 3-D FMU runs the ring's modes after the out-of-plane
    # coordinates and a housing's after them, as the Simulator does (gearbox_fmu.c publish reads each block)
    text = gearset_text(gs, three_d=three_d, elastic_ring=elastic, housing=housing)
    # 3-D with [elastic_ring] out_of_plane: the ring's out-of-plane modes after its in-plane ones, the
    # Simulator's text (elastic_ring_oop.with_out_of_plane, every mode: the cutoff is a parameter)
    ring_oop = elastic and _ring_out_of_plane(gs, three_d)
    if ring_oop:
        from ..physics.dynamics.elastic_ring_data import DEFAULT_DAMPING_RATIO
        from ..physics.dynamics.elastic_ring_oop import mode_labels as oop_labels, with_out_of_plane
        text = with_out_of_plane(text, gs, DEFAULT_DAMPING_RATIO, via_key=True)
    if name is None:
        name = _source_stem(source) or gs.params.name
    identifier = ("PlanetaryGearbox_" + re.sub(r"[^0-9A-Za-z_]", "_", name) + ("_3d" if three_d else "")
                  + (ELASTIC_RING_SUFFIX if elastic else "") + (RING_OUT_OF_PLANE_SUFFIX if ring_oop else "")
                  + (HOUSING_SUFFIX if housing is not None else ""))
    # the modes gearset_text built in (every coupled mode: the FMU has no cutoff parameter)
    modes = housing_data.time_modes(housing) if housing is not None else None
    variables = (declare(gs.planets) + (declare_three_d(gs.planets) if three_d else [])
                 + (declare_elastic_ring(gs.planets, _built_ring_modes(gs)) if elastic else [])
                 + (declare_elastic_ring_out_of_plane(gs.planets, oop_labels(gs)) if ring_oop else [])
                 + (declare_housing(housing.seats, modes.frequencies_hz, housing.n_ring_bolts)
                    if housing is not None else [])
                 + declare_ring_bolts_out_of_plane(_ring_bolts_out_of_plane(gs, ring_oop)))
    model = {(True, True): " (3-D model, elastic ring)", (True, False): " (3-D model)",
             (False, True): " (elastic ring)"}.get((three_d, elastic), "")
    if ring_oop:
        model = " (3-D model, elastic ring with its out-of-plane modes)"
    if housing is not None:   # the planar elastic ring runs on it too (its modes before the housing's), and the 3-D model
        model = (model if elastic or three_d else "") + _housing_description(housing, modes)
    return FmuSpec(model_identifier=identifier,
                   description=f"{DESCRIPTION}{model}; gear set {gs.params.origin}",
                   variables=tuple(variables), model_class=MODEL_CLASS, sources=SOURCES,
                   resources={"gearset.txt": text,
                              "gearset.toml": gearset_document_text(gs)},
                   default_step_s=1e-4, default_stop_s=0.1)


def _source_stem(source) -> str | None:
    """The stem of a file or preset source (None for a mapping or a GearSet)."""
    from ..physics.params import resolve_source

    if isinstance(source, (str, os.PathLike)):
        return resolve_source(source)[0].stem
    return None


def _origin_file(origin: str) -> Path | None:
    """The file a gear set's ``params.origin`` names (a path or ``preset:<name>``), if it exists."""
    from ..physics.params import PRESET_DIR

    path = PRESET_DIR / f"{origin[len('preset:'):]}.toml" if origin.startswith("preset:") else Path(origin)
    try:
        return path if path.is_file() else None
    except OSError:          # a label that is no path (too long, invalid characters)
        return None


def gearset_document_text(gs) -> str:
    """``resources/gearset.toml``: the document ``gs`` was checked from, as TOML text.  The file's
    own text (comments kept) when the gear set is that file unchanged; otherwise (overrides, a
    mapping) the document written out, so that what reads it again (run logs, ``review``) gets
    the gear set the FMU runs."""
    from ..physics.gearset_toml import document_toml
    from ..physics.params import read_toml

    origin = gs.params.origin
    path = _origin_file(origin)
    if path is not None and read_toml(path, origin) == gs.params.raw:
        return path.read_text(encoding="utf-8-sig")
    return document_toml(gs.params.raw, f"gear set {origin}, as the gearbox FMU resolved it (fmu-gearbox)")


def _parameter_overrides(values: Mapping[str, Any], n_planets: int) -> dict[str, Any]:
    """The FMU's tunable parameters that differ from "as in the file", as gear-set overrides
    (what gearbox_fmu.c applies over the resolved set at initialization)."""
    out: dict[str, Any] = {}
    for key, _unit, _desc in TUNABLES:
        if values[key] != -1.0:
            out[key] = float(values[key])
    for key, _desc in STRING_TUNABLES:
        if values[key]:
            out[key] = values[key]
    for key, _unit, _desc in PER_PLANET:
        pins = [float(values[f"{key}[{i + 1}]"]) for i in range(n_planets)]
        if any(pins):
            out[key] = pins
    return out


def ring_options(values: Mapping[str, Any]) -> dict:
    """The SimulationOptions an elastic-ring gearbox FMU's parameters stand for (what
    gearbox_fmu.c's apply_ring_parameters does to the built-in modes): its modal damping ratio and
    its mode cutoff (0: every mode)."""
    cutoff = float(values[RING_CUTOFF])
    return {"ring_damping_ratio": float(values[RING_DAMPING]), "ring_cutoff_hz": cutoff if cutoff > 0.0 else None}


def start_outputs(source, parameters: dict, names, overrides: Mapping[str, Any] | None = None,
                  housing=None, three_d: bool = False) -> dict[str, float]:
    """Port outputs (``<port>.angle``, ``.speed``, ``.torque``) the FMU of ``source`` (and
    ``overrides``, as :func:`fmu_spec` takes them) reports at t = 0 with these parameters and
    inputs, computed with the Python Simulator instead of an FMU instance: the systems module
    pre-stretches neighbours' couplings with them, without building an FMU.  It mirrors
    gearbox_fmu.c's setup (the parameters over the resolved set, the ports' boundaries, the nominal
    operating point); tests/fmu/test_gearbox_fmu.py holds the two together.  ``housing``: as
    :func:`fmu_spec` takes it (its FMU's parameter HOUSING_DAMPING is then one of ``parameters``);
    ``three_d``: the 3-D gearbox FMU's (``build --3d``), whose static start is the 3-D model's."""
    from ..physics.dynamics import ShaftBoundary, SimulationOptions, Simulator
    from ..physics.dynamics.elastic_ring_data import is_elastic
    from ..physics.params import load_gearset

    base = load_gearset(source, overrides)
    n = base.planets
    elastic = is_elastic(base)
    housing = housing_superelement(housing)
    values = {v.name: v.start for v in declare(n) + (declare_elastic_ring(n) if elastic else [])
              + (declare_housing() if housing is not None else [])}
    unknown = [k for k in parameters if k not in values]
    if unknown:
        raise KeyError(f"{base.params.origin}: no gearbox FMU variable {unknown[0]!r}")
    values.update(parameters)
    tuned = _parameter_overrides(values, n)
    gs = load_gearset(base, tuned, label="{source} with FMU parameters", where=lambda key: f"{key}: ") if tuned else base
    kinds = {port: values[f"{port}.causality"] for port in PORTS}
    frame = values["nominal.fixed_member"]
    fixed = frame or next(p for p, c in kinds.items() if c == "fixed")
    boundaries = {port: ShaftBoundary({"torque": "torque", "speed": "speed", "fixed": "held"}[c],
                                      stiffness_Nm_per_rad=values[f"{port}.coupling_stiffness"] or None)
                  for port, c in kinds.items()}
    options = SimulationOptions(
        input_member=values["nominal.input_member"], speed_rpm=float(values["nominal.speed_rpm"]),
        output_torque_Nm=float(values["nominal.output_torque_Nm"]), fixed_member=fixed,
        steps_per_mesh=int(values["steps_per_mesh"]), integrator=values["integrator"], boundaries=boundaries,
        max_omega_h=float(values["max_omega_h"]),
        frame_speed_rpm=float(values["nominal.frame_speed_rpm"]) if frame else 0.0,
        reference_angles_rad={p: float(values[f"{p}.angle_in"]) for p, c in kinds.items() if c == "speed"},
        **(ring_options(values) if elastic else {}),
        **({"housing": housing, "housing_damping_ratio": float(values[HOUSING_DAMPING])} if housing is not None else {}),
        three_d=bool(three_d))
    sim = Simulator(gs, options, record=False)
    out = sim.outputs()
    result = {}
    for name in names:
        port, what = name.split(".", 1)
        if port not in PORTS or what not in ("angle", "speed", "torque"):
            raise KeyError(f"start_outputs: {name!r} is not a port output")
        if what == "torque":
            # the coupling's torque on the connected body, or the applied torque echoed
            result[name] = (float(values[f"{port}.torque_in"]) if kinds[port] == "torque"
                            else -out[f"{port}.shaft_torque_Nm"])
        else:
            result[name] = out[f"{port}.{what}_rad" if what == "angle" else f"{port}.speed_rad_s"]
    return result
