"""``fmu-gearbox`` entry point: parses the command line and dispatches to one verb module.

Exit codes: 0 success, 1 a check or run failed, 2 bad input (file, key, value or arguments).
A GearboxError is printed as one message (no traceback unless ``--debug``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from ..errors import GearboxError

# verb -> (module under fmu_gearbox.cli, one-line help)
COMMANDS = {
    "presets": ("presets", "list the shipped gear-set presets with their source and assumptions"),
    "params": ("params", "show a gear set as resolved: geometry, masses, stiffnesses, derived values"),
    "kinematics": ("kinematics", "speeds, frequencies, ideal torques and mesh phasing of an operating point"),
    "modal": ("modal", "natural frequencies and mode types of the lumped model"),
    "simulate": ("simulate", "time-domain run of an operating point: load sharing, mesh forces, contact, time series"),
    "build": ("build", "build FMUs (gearbox per gear set, motor, rotor, maneuver kinematics) into exports/"),
    "run": ("run", "run a co-simulation system (SSP) with the project's master, logged to MCAP"),
    "systems": ("systems", "list the shipped co-simulation systems"),
    "sweep": ("sweep", "parameter sweeps and Monte-Carlo studies of a system on Dask, local or on a cluster"),
    "demo": ("demo", "the main job on embedded defaults (what `make demo` runs)"),
    "review": ("review", "review an MCAP run log: info, summary, spectrum, plot, report, export, recover"),
}


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    pass


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fmu-gearbox",
        description="Planetary gear-set dynamics: parameter files, kinematics, modal analysis "
                    "(and, as they land: simulation, FMUs, co-simulation, logging, sweeps).",
        formatter_class=HelpFormatter)
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for verb, (module, help_text) in COMMANDS.items():
        mod = importlib.import_module(f"{__package__}.{module}")
        p = sub.add_parser(verb, help=help_text, description=(mod.__doc__ or help_text).strip(),
                           formatter_class=HelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        status = int(args.run(args) or 0)
        if argv is None and getattr(args, "hard_exit", False):
            # Workaround (pythonfmu 0.7 heap corruption, tests/cosim/test_fmu_cases.py): a process
            # that ran gearbox FMU instances can abort in the interpreter's final garbage
            # collection after everything is done (seen: 1 of 4 wind-turbine runs).  A command
            # that instantiated FMUs has written and closed all its files by now; it leaves
            # without that final collection so its exit status is its own.
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(status)
        return status
    except GearboxError as exc:
        if args.debug:
            raise
        print(f"fmu-gearbox {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `fmu-gearbox ... | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
