"""Build FMUs (FMI 2.0 or 3.0 co-simulation, native C) into a folder, default exports/.

`--fmi-version 2` (the default) builds FMI 2.0 FMUs, which every importer here runs (fmpy,
libcosim, the FMU Compliance Checker, the systems/ of this project); `--fmi-version 3` builds
FMI 3.0 FMUs from the same C sources and declarations (one layer per FMI version over the same
model classes) into exports/fmi3/ unless --out is given; `both` builds both, the FMI 3.0 ones in
OUT/fmi3/ (the file names are the model identifiers, the same in both versions).

`--preset NAME` / `--params FILE` build the PlanetaryGearbox FMU of a gear set (one FMU per file:
the number of planets fixes its variables), through the loader `simulate` uses: `--set KEY=VALUE`
changes a gear-set key before the check (as in `simulate`; every gear set built gets it), and
`--name NAME` names the FMU PlanetaryGearbox_NAME (default: the preset's or file's name -- give one
when an overridden set is built beside the set it came from); `--fmu Motor|Rotor|ManeuverKinematics|ShaftJunction` builds one of
the fixed FMUs; `--all` builds everything systems/ needs.  `--3d` builds each --preset/--params
gear set's gearbox on the 3-D model instead (PlanetaryGearbox_NAME_3d: the planar FMU's variables
plus the axial, tilting, face-load and bearing-station outputs; docs/three-d-dynamics.md).  A gear set
with `[ring] model = "elastic"` (in its file or `--set ring.model=elastic`) builds
PlanetaryGearbox_NAME_elastic_ring: the planar FMU's variables plus the ring's radial and tangential
deflection at each planet (docs/elastic-ring.md); with `--3d`, PlanetaryGearbox_NAME_3d_elastic_ring:
the 3-D FMU's variables, then the ring's (held as a whole or on bolts, `[elastic_ring] supports` > 0;
with `elastic_ring.out_of_plane=true` the ring's out-of-plane modes as well, on the bolts' axial and
twist springs too).  `--housing
FILE.npz` puts each --preset/--params gear set's central bearings on a flexible housing (a
super-element file, docs/housing.md): PlanetaryGearbox_NAME_housing, the planar FMU's variables plus
the parameter housing.modal_damping_ratio, the housing's coupled modes in its gear-set text and the
file named in its description; a missing or malformed file, `--3d` or an elastic ring: exit 2.  Each FMU is the project's C model behind
one FMI 2.0 layer, with no Python inside: a complete modelDescription.xml (units, bounds,
descriptions, model structure, source files), a linux64 binary compiled here with the machine's C
compiler, a win64 binary when mingw-w64 and wine are installed (`make win64`; it goes in only
after it ran under wine and matched the linux64 binary), and the C sources, so that an importer
can compile it for its own platform.  Every FMU is validated with fmpy after the build; a
validation problem fails the command (exit 1).

`--ssp SYSTEM` (a folder with SystemStructure.ssd, an .ssd, or a system's name under systems/)
builds the FMUs the system uses that are ours to build and missing or out of date (next to where
the .ssd points, as `fmu-gearbox run` does), checks the system, and writes one self-contained
`<system>.ssp` into --out: the .ssd with its components' sources pointing inside the archive,
the FMUs under resources/, the parameter sets, the default experiment, and the folder's other
files under extra/ (cosim/ssp_archive.py).  `fmu-gearbox run X.ssp` runs it; libcosim opens it.
"""

from __future__ import annotations

import sys

from pathlib import Path

from ..errors import ParameterError
from ..outputs import output_folder


def add_arguments(p) -> None:
    p.add_argument("--preset", action="append", default=[], metavar="NAME", help="gear-set preset (repeatable)")
    p.add_argument("--params", action="append", default=[], metavar="FILE", help="gear-set TOML file (repeatable)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a gear-set key of every --preset/--params before the build, e.g. "
                        "mesh.sun_planet.backlash_um=50 (repeatable; as in simulate)")
    p.add_argument("--name", default=None, metavar="NAME",
                   help="the gearbox FMU's name suffix: PlanetaryGearbox_NAME (one --preset/--params only)")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="build the --preset/--params gearboxes on the 3-D model: PlanetaryGearbox_NAME_3d, the planar "
                        "FMU's variables plus axial, tilting, face-load and bearing-station outputs")
    p.add_argument("--housing", default=None, metavar="FILE.npz",
                   help="put the --preset/--params gearboxes' central bearings on a flexible housing (a super-element "
                        "file: mass, stiffness, seats; docs/housing.md): PlanetaryGearbox_NAME_housing")
    p.add_argument("--fmu", action="append", default=[], metavar="NAME",
                   help="a fixed FMU: Motor, Rotor, ManeuverKinematics or ShaftJunction (repeatable)")
    p.add_argument("--all", action="store_true", help="everything systems/ needs")
    p.add_argument("--ssp", action="append", default=[], metavar="SYSTEM",
                   help="one self-contained SYSTEM.ssp (its FMUs under resources/, parameter sets, default "
                        "experiment) into --out (repeatable)")
    p.add_argument("--fmi-version", default="2", choices=("2", "3", "both"),
                   help="FMI version of the FMUs: 2 (default: what libcosim and the systems/ use), 3, or both "
                        "(FMI 3.0 ones then go into OUT/fmi3/)")
    p.add_argument("--out", default=None,
                   help="output folder (created if missing; default exports/, exports/fmi3/ for --fmi-version 3)")
    p.add_argument("--no-validate", action="store_true",
                   help="skip fmpy's validation of the built FMUs (about 2 s a gearbox FMU)")


def run(args) -> int:
    from ..fmu import build

    if not (args.preset or args.params or args.fmu or args.all or args.ssp):
        raise ParameterError("build: nothing to build; give --preset, --params, --fmu, --all or --ssp")
    gearsets = args.preset + args.params
    if (args.overrides or args.name) and not gearsets:
        raise ParameterError(f"build: {'--set' if args.overrides else '--name'} applies to a gear set; give "
                             f"--preset or --params")
    if getattr(args, "three_d", False) and not gearsets:
        raise ParameterError("build: --3d applies to a gear set's gearbox; give --preset or --params")
    housing = getattr(args, "housing", None)
    if housing is not None:
        if not gearsets:
            raise ParameterError("build: --housing applies to a gear set's gearbox; give --preset or --params")
        from ..physics.superelement import load_superelement
        housing = load_superelement(housing)     # once: a missing or malformed file named before any build
    if args.name and len(gearsets) > 1:
        raise ParameterError(f"--name {args.name}: one name for {len(gearsets)} gear sets; build them one at a time")
    sets, where = {}, None
    if args.overrides:
        from .simulate import _parsed_overrides
        sets, prefixes, _ = _parsed_overrides(args.overrides)
        where = prefixes.__getitem__
    versions = (2, 3) if args.fmi_version == "both" else (int(args.fmi_version),)
    base = Path(args.out) if args.out is not None else Path("exports")
    folders = {2: base, 3: base / "fmi3" if args.out is None or len(versions) == 2 else base}
    built = []
    for version in versions:
        out = output_folder(folders[version], "--out")
        check = not args.no_validate       # fmpy's validation, once, inside the build
        if args.all:
            built += build.build_all(out, version, validate=check)
        for source in gearsets:
            built.append(build.build_gearbox(source, out, version, overrides=sets or None, name=args.name,
                                             label="{source} with --set" if sets else None, where=where,
                                             three_d=getattr(args, "three_d", False), housing=housing,
                                             validate=check))
        for name in args.fmu:
            built.append(build.build_fixed(name, out, version, validate=check))
    # an .ssp holds the FMUs its system names (FMI 2.0 in systems/: libcosim runs FMI 2.0 only)
    archives = [_ssp(system, output_folder(base, "--out")) for system in args.ssp]
    print(f"binaries: {build.wrapper_note()}")
    for note in build.failed_win64_checks():
        print(f"warning: {note} (the FMU holds linux64 only)", file=sys.stderr)
    for fmu in built:
        # a build that fmpy's validation faults is removed and raises (package.build): what is
        # listed here passed it
        print(f"{fmu}  {'not validated (--no-validate)' if args.no_validate else 'valid'}")
    for archive, fmus in archives:
        print(f"{archive}  {len(fmus)} FMU(s) inside: {', '.join(Path(f).name for f in fmus)}")
    return 0


def _ssp(system: str, out: Path) -> tuple[Path, list[str]]:
    """Build what the system needs, check it, and pack it into out/<system>.ssp."""
    from ..cosim import ssp, ssp_archive
    from ..systems.run import build_missing, resolve_system, unbuildable_fmus

    path = resolve_system(system)
    if path.suffix == ".ssp":
        raise ParameterError(f"--ssp {system}: is an archive already; give the system's folder or .ssd")
    desc = ssp.read_ssd(path)
    base_dir = path if path.is_dir() else path.parent
    missing = unbuildable_fmus(desc, base_dir)
    if missing:
        raise ParameterError(missing)
    build_missing(desc, base_dir, quiet=False)
    problems = ssp.check(desc, base_dir)
    if problems:
        raise ParameterError([f"--ssp {system}: {p}" for p in problems])
    archive = ssp_archive.pack(path, out)
    return archive, ssp_archive.fmu_members(archive)


