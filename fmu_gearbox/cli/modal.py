"""Natural frequencies [Hz] and mode types of the translational-rotational lumped model
(Lin & Parker 1999).  Repeated modes are grouped (multiplicity).  A rigid-body mode is listed at
0 Hz whenever the torsional supports leave the stage free to turn as a mechanism: a planetary
stage has two rotational degrees of freedom beyond its meshes, so holding one member (the
derived default holds the fixed_member, e.g. the ring of peng2022-loop) still leaves one -- the
sun, planets and carrier turning together at the gear ratio -- and the 0 Hz mode disappears only
when a second member has a torsional support (torsional_stiffness_* in the file).  With
--carrier-speed-rpm the gyroscopic and centripetal terms are included (quadratic eigenproblem)
and anisotropic central supports are averaged.

A speed range, ``--carrier-speed-rpm 0:1200``, gives the Campbell diagram: the natural
frequencies at ``--points`` carrier speeds, the mesh-order lines l f_m for l = 1 .. ``--orders``
and every crossing, each labelled with the mode kind and whether the phasing rules say that order
excites it (seeds 001/002: in-phase -> rotational, sequential -> translational, counter-phase ->
planet modes); ``--png`` draws it.

  fmu-gearbox modal peng2022-loop --carrier-speed-rpm 0:1200 --png campbell.png

``--3d`` analyses the three-dimensional model instead (six degrees of freedom per body: axial
motion and tilting, helical meshes, two bearing stations per body; physics/model3d.py,
docs/three-d.md): its modes with Eritenel & Parker's kinds (rotational-axial,
translational-tilting, planet, mixed) and each mode's kinetic-energy share out of the transverse
plane.  At rest, at one carrier speed, or over a range (the Campbell diagram: an order that
excites rotational modes excites the rotational-axial ones, translational the
translational-tilting ones).

  fmu-gearbox modal guo2014-pg-a --3d
  fmu-gearbox modal peng2022-loop --3d --carrier-speed-rpm 0:1200 --png campbell3d.png

``--elastic-ring`` makes the ring a thin elastic ring (in-plane bending and extension, supported at
its bolts; physics/elastic_ring.py, docs/elastic-ring.md), as does ``[ring] model = "elastic"`` in
the file: the coupled modes with Wu & Parker's kinds (rotational, translational, planet, ring),
each mode's share of kinetic energy in the ring's deformation and its ring family (n-nodal-diameter
bending ...).  ``--ring-modes N``: the highest nodal diameter of the ring's modal expansion.  With ``--3d`` the
ring bends and stretches in its plane and bends and twists out of it (physics/elastic_ring3d.py) in
the 3-D model: each mode's 3-D kind, out-of-plane share and the ring's in-plane and out-of-plane
deformation shares (at rest, at one carrier speed, with ``--ring-speed-rpm`` a turning ring in and
out of its plane: physics/ring_turning3d.py).  A speed range with the elastic ring, planar or
``--3d``, gives its Campbell diagram (physics/ring_campbell.py): the modal model at the frozen planet
positions at each speed, the ring's speed from the kinematics (held in a ring-fixed stage, turning
in a sun-fixed one), branches followed per mode kind and ring family.

  fmu-gearbox modal guo2014-pg-b --elastic-ring --ring-modes 24
  fmu-gearbox modal guo2014-pg-a --3d --elastic-ring --ring-modes 12
  fmu-gearbox modal peng2022-loop --elastic-ring --ring-modes 8 --carrier-speed-rpm 0:1500 --png ring.png

``--housing FILE.npz`` puts the central members' bearings on a flexible housing: a reduced
(Craig–Bampton) super-element of the user's own FE model, with the seats of its bearings
(physics/superelement.py, docs/housing.md; examples/housing_superelement builds one with
scikit-fem).  At rest only: the coupled modes, each with its share of kinetic energy in the housing;
with ``--elastic-ring`` (or a gear set whose ring is elastic) the elastic ring on the housing, each
mode with its housing and ring-deformation shares; with ``--3d`` the 3-D model on it (the seats'
x, y, theta move both bearing stations; the axial and tilting supports act against a seat's z
and tilts where it has them, else on ground).

  fmu-gearbox modal hdbt450 --housing housing.npz
"""

from __future__ import annotations

import argparse
import math

from ..errors import ParameterError
from ..physics.kinematics import RPM
from ..physics.modal import modes, modes_json
from ..physics.model import build_model
from ..physics.params import MAX_RING_NODAL_DIAMETERS
from .common import add_gearset_argument, finite_float, positive_int, print_json, print_table

MAX_POINTS = 2001


def speed_or_range(text: str):
    """A carrier speed [rpm] or a range ``A:B`` of them (A < B)."""
    if ":" not in text:
        return finite_float(text)
    a, _, b = text.partition(":")
    try:
        lo, hi = float(a), float(b)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a finite number of rpm or a range A:B of them, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        raise argparse.ArgumentTypeError(f"a range A:B needs finite A < B [rpm], got {text!r}")
    return (lo, hi)


speed_or_range.__name__ = "must be a finite number of rpm or a range A:B"


def add_arguments(p) -> None:
    add_gearset_argument(p)
    p.add_argument("--carrier-speed-rpm", type=speed_or_range, default=0.0, metavar="S|A:B",
                   help="carrier speed [rpm], or a range A:B for the Campbell diagram")
    p.add_argument("--points", type=positive_int, default=49,
                   help=f"Campbell diagram: carrier speeds over the range (2 .. {MAX_POINTS})")
    p.add_argument("--orders", type=positive_int, default=4, help="Campbell diagram: mesh orders drawn (1 .. 16)")
    p.add_argument("--png", default=None, metavar="FILE", help="Campbell diagram: save the picture")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="the 3-D model (axial and tilting motion, helical meshes; docs/three-d.md)")
    p.add_argument("--elastic-ring", dest="elastic_ring", action="store_true",
                   help="the ring as a thin elastic ring on its supports (docs/elastic-ring.md)")
    p.add_argument("--ring-modes", dest="ring_modes", type=positive_int, default=None, metavar="N",
                   help="elastic ring: highest nodal diameter of the ring's modes kept (default: "
                        "[elastic_ring] nodal_diameters, 32)")
    p.add_argument("--ring-speed-rpm", dest="ring_speed_rpm", type=finite_float, default=None, metavar="S",
                   help="elastic ring: the ring's own speed [rpm] (a turning ring: Coriolis, centripetal and "
                        "hoop-stress terms on its modes; frequencies in the ring's frame; default 0, a fixed ring)")
    p.add_argument("--housing", default=None, metavar="FILE.npz",
                   help="a flexible housing: a super-element file (mass, stiffness, seats; docs/housing.md)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a gear-set key before loading, e.g. gearset.helix_angle_deg=15 or "
                        "ring.model=elastic (repeatable; VALUE is TOML, bare words are strings; as simulate's)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def modal_report(gs, carrier_speed_rpm: float) -> dict:
    model = build_model(gs, isotropic_supports=carrier_speed_rpm != 0.0)
    return modes_json(modes(model, carrier_speed_rpm * RPM))


def modal_report3d(gs, carrier_speed_rpm: float) -> dict:
    """The 3-D model's modes (anisotropic central supports averaged at speed, as the planar report)."""
    from ..physics.modal3d import modes3d, modes3d_json
    from ..physics.model3d import build_model3d

    model = build_model3d(gs, isotropic_supports=carrier_speed_rpm != 0.0)
    derived = [{"key": d.key, "value": d.value, "unit": d.unit, "how": d.how} for d in model.stage.derived]
    return {**modes3d_json(modes3d(model, carrier_speed_rpm * RPM)), "derived": derived}


def _gearset(args):
    """The gear set with the ``--set`` overrides applied (loaded once: the elastic-ring test and the
    analysis read the same set; simulate.load_with_overrides)."""
    if getattr(args, "_gearset", None) is None:
        from .simulate import load_with_overrides
        args._gearset, args._overrides = load_with_overrides(args.gearset, getattr(args, "overrides", None) or [])
    return args._gearset


def _with_overrides(doc, args):
    """A --json document with the ``--set`` overrides applied to its gear set listed (as simulate's)."""
    applied = getattr(args, "_overrides", None)
    return {**doc, "overrides": applied} if applied and isinstance(doc, dict) else doc


def run(args) -> int:
    speed = args.carrier_speed_rpm
    if getattr(args, "housing", None) is not None:
        return _run_housing(args, speed)
    if _elastic_ring_wanted(args):
        return _run_elastic_ring(args, speed)
    if getattr(args, "ring_speed_rpm", None) is not None:
        raise ParameterError("--ring-speed-rpm: the turning ring's terms act on its elastic modes; give --elastic-ring "
                             "(or a gear set with [ring] model = \"elastic\")")
    if getattr(args, "three_d", False):
        return _run3d(args, speed)
    if isinstance(speed, tuple):
        return _campbell(args, speed)
    if args.png:
        raise ParameterError("--png: the picture is the Campbell diagram; give --carrier-speed-rpm a range A:B")
    gs = _gearset(args)
    rep = modal_report(gs, speed)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    print(f"{gs.name}: {3 * (gs.planets + 3)} DOF, carrier speed {speed:g} rpm")
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"]) for m in rep["modes"]],
                ("frequency Hz", "kind", "multiplicity"))
    return 0


def _picture_and_json(doc: dict, png, args) -> bool:
    """A Campbell diagram's picture (--png) and, with --json, its record on stdout: True when the
    record was printed (the text table is not wanted then)."""
    if png is not None:
        from ..review.nvhplots import plot_campbell
        plot_campbell(doc, png)
    if args.json:
        print_json(_with_overrides(doc, args))
        return True
    return False


def _campbell(args, speed_range, three_d: bool = False) -> int:
    import numpy as np

    from ..outputs import output_file
    from ..physics.modal import campbell
    from ..physics.modal3d import campbell3d

    _check_campbell_options(args)
    png = output_file(args.png, "--png", (".png",)) if args.png else None
    gs = _gearset(args)
    speeds = np.linspace(speed_range[0], speed_range[1], args.points)
    doc = campbell3d(gs, speeds, args.orders) if three_d else campbell(gs, speeds, args.orders)
    if _picture_and_json(doc, png, args):
        return 0
    lo, hi = speed_range
    print(f"{gs.name}: {'3-D model, ' if three_d else ''}Campbell diagram, carrier {lo:g} .. {hi:g} rpm in "
          f"{len(doc['carrier_speeds_rpm'])} speeds; "
          f"f_m = {doc['mesh_hz_per_carrier_rpm']:.5g} Hz per carrier rpm")
    for o in doc["orders"]:
        print(f"  {o['order']}·f_m: {o['class']}, excites {', '.join(o['excites'])} modes")
    if "unstable_from_rpm" in doc:
        why = "an eigenvalue with a positive real part" if three_d else "centripetal softening"
        print(f"  the model is unstable from {doc['unstable_from_rpm']:g} rpm on ({why}): the diagram stops there")
    excited = [c for c in doc["crossings"] if c["excited"]]
    print(f"crossings: {len(doc['crossings'])}, of which {len(excited)} excited by the phasing rules "
          f"(resonances to expect):")
    print_table([(c["carrier_speed_rpm"], f"{c['order']}·f_m", c["kind"], c["frequency_hz"],
                  "yes" if c["excited"] else "no (phasing)") for c in doc["crossings"]],
                ("carrier rpm", "order", "mode kind", "frequency Hz", "excited"))
    if png is not None:
        print(f"wrote {png}")
    return 0


def _run3d(args, speed) -> int:
    if isinstance(speed, tuple):
        return _campbell(args, speed, three_d=True)
    if args.png:
        raise ParameterError("--png: the picture is the Campbell diagram; give --carrier-speed-rpm a range A:B")
    gs = _gearset(args)
    rep = modal_report3d(gs, speed)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    print(f"{gs.name}: 3-D model, {6 * (gs.planets + 3)} DOF, carrier speed {speed:g} rpm "
          f"(out of plane = kinetic-energy share of axial and tilting motion)")
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['out_of_plane_share']:.1f} %")
                 for m in rep["modes"]], ("frequency Hz", "kind", "multiplicity", "out of plane"))
    if rep["derived"]:
        print(f"{len(rep['derived'])} 3-D values were not in the file and are derived ([three_d] tables; "
              f"--json lists them with how)")
    return 0


def _elastic_ring_wanted(args) -> bool:
    """--elastic-ring, or a gear set that says [ring] model = "elastic"."""
    if getattr(args, "elastic_ring", False):
        return True
    try:
        elastic = _gearset(args).params.members["ring"].settings.get("model") == "elastic"
    except ParameterError:
        return False        # the ordinary path loads the set again and reports the problem
    if not elastic and getattr(args, "ring_modes", None) is not None:
        raise ParameterError("--ring-modes: sets the elastic ring's expansion; it goes with --elastic-ring "
                             "(or a gear set with [ring] model = \"elastic\", or --set ring.model=elastic)")
    return elastic


def _run_elastic_ring(args, speed) -> int:
    from ..physics.elastic_ring import elastic_ring_report

    if isinstance(speed, tuple):
        return _campbell_elastic_ring(args, speed)
    if getattr(args, "three_d", False):
        return _run_elastic_ring3d(args, speed)
    if args.png:
        raise ParameterError("--png: the picture is the Campbell diagram; give --carrier-speed-rpm a range A:B")
    _check_ring_modes(args)
    gs = _gearset(args)
    ring_rpm = args.ring_speed_rpm or 0.0
    rep = elastic_ring_report(gs, speed * RPM, args.ring_modes, ring_speed_rad_s=ring_rpm * RPM)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    ring = rep["ring"]
    held = (f"{ring['supports']} supports" if ring["supports"] else "held as a whole by its [ring] supports")
    print(f"{gs.name}: elastic ring (R = {1e3 * ring['radius_m']:.4g} mm, nodal diameters up to "
          f"{ring['nodal_diameters']}, {held}), {ring['dof']} DOF, carrier speed {speed:g} rpm"
          + (" (frozen planet positions)" if speed else "")
          + (f", ring turning at {ring_rpm:g} rpm (frequencies in the ring's frame)" if ring_rpm else ""))
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['ring_share']:.1f} %",
                  m["ring_family"] or "-") for m in rep["modes"]],
                ("frequency Hz", "kind", "multiplicity", "ring deformation", "ring family"))
    if rep["derived"]:
        print(f"{len(rep['derived'])} ring values were not in the file and are derived ([elastic_ring]; --json "
              f"lists them with how)")
    return 0


def _run_elastic_ring3d(args, speed) -> int:
    """The elastic ring, in and out of its plane, in the 3-D model (physics/elastic_ring3d.py)."""
    from ..physics.elastic_ring3d import elastic_ring_report3d

    if args.png:
        raise ParameterError("--png: the picture is the Campbell diagram; give --carrier-speed-rpm a range A:B")
    _check_ring_modes(args)
    gs = _gearset(args)
    ring_rpm = args.ring_speed_rpm or 0.0
    rep = elastic_ring_report3d(gs, speed * RPM, args.ring_modes, ring_speed_rad_s=ring_rpm * RPM)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    ring = rep["ring"]
    held = f"{ring['supports']} supports" if ring["supports"] else "held as a whole by its [ring] supports"
    print(f"{gs.name}: 3-D model with the elastic ring in and out of its plane (R = {1e3 * ring['radius_m']:.4g} mm, "
          f"nodal diameters up to {ring['nodal_diameters']}, {held}), {ring['dof']} DOF, carrier speed {speed:g} rpm"
          + (" (frozen planet positions)" if speed else "")
          + (f", ring turning at {ring_rpm:g} rpm (frequencies in the ring's frame)" if ring_rpm else ""))
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['out_of_plane_share']:.1f} %",
                  f"{100.0 * m['ring_in_plane_share']:.1f} %", f"{100.0 * m['ring_out_of_plane_share']:.1f} %",
                  m["ring_family"] or "-") for m in rep["modes"]],
                ("frequency Hz", "kind", "multiplicity", "out of plane", "ring in-plane", "ring out-of-plane",
                 "ring family"))
    if rep["derived"]:
        print(f"{len(rep['derived'])} values were not in the file and are derived ([three_d] tables, [elastic_ring]; "
              f"--json lists them with how)")
    return 0


def _check_campbell_options(args) -> None:
    problems = []
    if not 2 <= args.points <= MAX_POINTS:
        problems.append(f"--points: must be 2 .. {MAX_POINTS} speeds, got {args.points}")
    if not 1 <= args.orders <= 16:
        problems.append(f"--orders: must be 1 .. 16 mesh orders, got {args.orders}")
    if problems:
        raise ParameterError(problems)


def _campbell_elastic_ring(args, speed_range) -> int:
    """The Campbell diagram with the elastic ring, planar or --3d (physics/ring_campbell.py)."""
    import numpy as np

    from ..outputs import output_file
    from ..physics.ring_campbell import elastic_ring_campbell

    three_d = getattr(args, "three_d", False)
    if getattr(args, "ring_speed_rpm", None) is not None:
        raise ParameterError("--ring-speed-rpm: over a speed range the ring's speed follows the kinematics at each "
                             "carrier speed (held in a ring-fixed stage, turning in a sun-fixed one: --set "
                             "gearset.fixed_member=sun); give one --carrier-speed-rpm for a ring speed of your own")
    _check_campbell_options(args)
    _check_ring_modes(args)
    png = output_file(args.png, "--png", (".png",)) if args.png else None
    gs = _gearset(args)
    speeds = np.linspace(speed_range[0], speed_range[1], args.points)
    doc = elastic_ring_campbell(gs, speeds, args.orders, args.ring_modes, three_d=three_d)
    if _picture_and_json(doc, png, args):
        return 0
    lo, hi = speed_range
    ring = doc["ring"]
    print(f"{gs.name}: {'3-D model, ' if three_d else ''}elastic ring (nodal diameters up to {ring['nodal_diameters']}, "
          f"{ring['dof']} DOF), Campbell diagram, carrier {lo:g} .. {hi:g} rpm in {len(doc['carrier_speeds_rpm'])} "
          f"speeds; f_m = {doc['mesh_hz_per_carrier_rpm']:.5g} Hz per carrier rpm")
    print(f"  {doc['note']}" + (f" at {doc['ring_speed_per_carrier_speed']:.5g} × the carrier speed"
                                 if doc["ring_speed_per_carrier_speed"] else ""))
    for o in doc["orders"]:
        print(f"  {o['order']}·f_m: {o['class']}, excites {', '.join(o['excites'])} modes "
              f"(and the ring modes of the nodal diameters of that class)")
    if "unstable_from_rpm" in doc:
        print(f"  the model is unstable from {doc['unstable_from_rpm']:g} rpm on: the diagram stops there")
    excited = [c for c in doc["crossings"] if c["excited"]]
    print(f"crossings: {len(doc['crossings'])}, of which {len(excited)} excited by the phasing rules "
          f"(resonances to expect):")
    print_table([(c["carrier_speed_rpm"], f"{c['order']}·f_m", c["kind"], c["ring_family"] or "-", c["frequency_hz"],
                  "yes" if c["excited"] else "no (phasing)") for c in doc["crossings"]],
                ("carrier rpm", "order", "mode kind", "ring family", "frequency Hz", "excited"))
    if png is not None:
        print(f"wrote {png}")
    return 0


def _run_housing(args, speed) -> int:
    from ..physics.superelement import housing_report, load_superelement

    if isinstance(speed, tuple) or speed != 0.0:
        raise ParameterError("--housing: the flexible housing is fixed while the model's coordinates turn with "
                             "the carrier, so its modes are at rest only; leave --carrier-speed-rpm at 0")
    if args.png:
        raise ParameterError("--png: the picture is the planar Campbell diagram; it does not go with --housing")
    if getattr(args, "ring_speed_rpm", None) is not None:
        raise ParameterError("--ring-speed-rpm: the housing's modes are at rest only; it does not go with --housing")
    housing = load_superelement(args.housing)
    if getattr(args, "three_d", False) and _elastic_ring_wanted(args):
        return _run_ring_housing3d(args, housing)
    if getattr(args, "three_d", False):
        return _run_housing3d(args, housing)
    if _elastic_ring_wanted(args):
        return _run_ring_housing(args, housing)
    gs = _gearset(args)
    rep = housing_report(gs, housing)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    h = rep["housing"]
    print(f"{gs.name} on a flexible housing ({h['source']}: {h['dof']} coordinates, seats "
          f"{', '.join(h['seats'])}), {rep['dof']} DOF, at rest")
    if h["description"]:
        print(f"  {h['description']}")
    if rep.get("note"):
        print(f"  note: {rep['note']}")
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['housing_share']:.1f} %")
                 for m in rep["modes"]], ("frequency Hz", "kind", "multiplicity", "housing"))
    return 0


def _check_ring_modes(args) -> None:
    if args.ring_modes is not None and args.ring_modes < 2:
        raise ParameterError(f"--ring-modes: the expansion needs nodal diameters up to at least 2 (the first "
                             f"bending modes), got {args.ring_modes}")
    if args.ring_modes is not None and args.ring_modes > MAX_RING_NODAL_DIAMETERS:
        raise ParameterError(f"--ring-modes: at most {MAX_RING_NODAL_DIAMETERS} nodal diameters (the gear-set "
                             f"key nodal_diameters' bound), got {args.ring_modes}")


def _ring_on_housing(rep: dict):
    """(housing, ring, how the ring is held, the seats' names) of a ring-on-housing report; a file
    with per-bolt seats may have no central seat: its bolts' seats are named instead."""
    h, ring = rep["housing"], rep["ring"]
    held = f"{ring['supports']} bolts" if ring["supports"] else "held as a whole"
    seats = list(h["seats"]) + ([f"{h['ring_bolts']} ring bolts"] if h.get("ring_bolts") else [])
    return h, ring, held, seats


def _run_ring_housing(args, housing) -> int:
    """The elastic ring on the flexible housing at rest (physics/ring_housing.py)."""
    from ..physics.ring_housing import ring_housing_report

    _check_ring_modes(args)
    gs = _gearset(args)
    rep = ring_housing_report(gs, housing, args.ring_modes)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    h, ring, held, seats = _ring_on_housing(rep)
    print(f"{gs.name}: elastic ring (nodal diameters up to {ring['nodal_diameters']}, {held}) on a flexible housing "
          f"({h['source']}: {h['dof']} coordinates, seats {', '.join(seats)}), {rep['dof']} DOF, at rest")
    print_table([(m["frequency_hz"], m["multiplicity"], f"{100.0 * m['housing_share']:.1f} %",
                  f"{100.0 * m['ring_share']:.1f} %") for m in rep["modes"]],
                ("frequency Hz", "multiplicity", "housing", "ring deformation"))
    return 0


def _run_ring_housing3d(args, housing) -> int:
    """The elastic ring on the flexible housing under the 3-D model at rest (physics/ring_housing3d.py)."""
    from ..physics.ring_housing3d import ring_housing_report3d

    _check_ring_modes(args)
    gs = _gearset(args)
    rep = ring_housing_report3d(gs, housing, args.ring_modes)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    h, ring, held, seats = _ring_on_housing(rep)
    print(f"{gs.name}: 3-D model with the elastic ring in and out of its plane (nodal diameters up to "
          f"{ring['nodal_diameters']}, {held}) on a flexible housing ({h['source']}: {h['dof']} coordinates, seats "
          f"{', '.join(seats)}; {_seat_directions(h['seats'])}), {rep['dof']} DOF, at rest")
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['housing_share']:.1f} %",
                  f"{100.0 * m['ring_share']:.1f} %", f"{100.0 * m['out_of_plane_share']:.1f} %")
                 for m in rep["modes"]],
                ("frequency Hz", "kind", "multiplicity", "housing", "ring deformation", "out of plane"))
    return 0


def _run_housing3d(args, housing) -> int:
    """The 3-D model on the flexible housing at rest (physics/housing3d.py)."""
    from ..physics.housing3d import housing_report3d

    gs = _gearset(args)
    rep = housing_report3d(gs, housing)
    if args.json:
        print_json(_with_overrides(rep, args))
        return 0
    h = rep["housing"]
    print(f"{gs.name}: 3-D model on a flexible housing ({h['source']}: {h['dof']} coordinates, seats "
          f"{', '.join(h['seats'])}; {_seat_directions(h['seats'])}), {rep['dof']} DOF, at rest")
    print_table([(m["frequency_hz"], m["kind"], m["multiplicity"], f"{100.0 * m['housing_share']:.1f} %",
                  f"{100.0 * m['out_of_plane_share']:.1f} %") for m in rep["modes"]],
                ("frequency Hz", "kind", "multiplicity", "housing", "out of plane"))
    return 0


def _seat_directions(seats: dict) -> str:
    """Which directions the seats move in (a (k, 6) file's z and tilts under the 3-D model)."""
    six = any(len(v) == 6 and any(i != -1 for i in v[3:]) for v in seats.values())
    return "the seats' x, y, theta, z and tilts" if six else "the seats' x, y, theta"
