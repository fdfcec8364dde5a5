"""Run a co-simulation system (an SSP folder: systems/NAME or a path) with the project's master.

The experiment comes from the system's DefaultExperiment, then the scenario file (TOML: the
experiment and timed events, format in fmu_gearbox/cosim/scenario.py), then these options.
Missing FMUs of exports/ that the project can build are built first.  The run is logged to an
MCAP file (default runs/<system>.mcap; review it with `fmu-gearbox review`) and a summary is
printed: load sharing, mesh forces, contact, power (--json: the keys of `fmu-gearbox simulate
--json` plus a "run" section).  Ctrl-C or SIGTERM stops the run cleanly with a valid log
(exit status 130).

    fmu-gearbox run systems/helicopter_loop --stop-time 0.5
    fmu-gearbox run helicopter_loop --scenario systems/helicopter_loop/load_step.toml \\
        --set rotor.collective=0.05 --out loop.mcap --json
"""

from __future__ import annotations

from ..errors import ParameterError
from .common import print_json


def add_arguments(p) -> None:
    p.add_argument("system", metavar="SYSTEM", help="systems/NAME folder, a name under systems/, or an .ssd file")
    p.add_argument("--scenario", metavar="FILE", help="scenario TOML: experiment and timed events")
    p.add_argument("--stop-time", type=float, metavar="T", help="simulated time [s]")
    p.add_argument("--step", type=float, metavar="H", help="communication step [s]")
    p.add_argument("--algorithm", choices=("jacobi", "gauss_seidel"), help="co-simulation algorithm [default: jacobi]")
    p.add_argument("--max-retries", type=int, metavar="N",
                   help="halve a step an FMU discards up to N times (jacobi, FMU state) [default: 0]")
    p.add_argument("--extrapolate", action="store_true", default=None,
                   help="first-order input extrapolation (jacobi; speed ports' angles excepted)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="INSTANCE.NAME=VALUE",
                   help="parameter or start value of an input of one component (repeatable)")
    p.add_argument("--out", metavar="FILE.mcap", help="the run's MCAP log [default: runs/<system>.mcap]")
    p.add_argument("--no-log", action="store_true", help="write no log (the summary is then the run section only)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def parse_sets(items) -> dict[str, str]:
    sets = {}
    for item in items:
        if "=" not in item:
            raise ParameterError(f"--set {item!r}: expected INSTANCE.NAME=VALUE, e.g. rotor.collective=0.05")
        key, value = item.split("=", 1)
        sets[key.strip()] = value.strip()
    return sets


def run(args) -> int:
    from ..cosim.run import run_system

    args.hard_exit = True   # see cli/main.py

    # Ctrl-C and SIGTERM: the master notes them and stops between two steps (Master.run)
    outcome = run_system(args.system, scenario=args.scenario, stop_time_s=args.stop_time, step_s=args.step,
                             sets=parse_sets(args.sets), out=args.out, quiet=args.quiet or args.json,
                             algorithm=args.algorithm, max_retries=args.max_retries, log=not args.no_log,
                             extrapolation=args.extrapolate)
    if args.json:
        print_json(outcome.summary)
    else:
        print_summary(outcome.summary)
    return 130 if outcome.interrupted else 0


def print_summary(summary: dict) -> None:
    run = summary["run"]
    rtf = run["real_time_factor"]
    print(f"{run['system']}: {run['stop_time_s']:.6g} s simulated in {run['steps']} steps of "
          f"{run['step_s'] * 1e3:.6g} ms ({run['algorithm']}), {run['wall_time_s']:.3g} s wall"
          + (f", real-time factor {rtf:.3g}" if rtf else ""))
    if run["interrupted"]:
        print("interrupted: the log ends at the last complete step")
    if "summary_unavailable" in summary:
        print(f"no summary: {summary['summary_unavailable']}")
    for loop in run["algebraic_loops"]:
        print(f"algebraic loop (lagged one step): {loop}")
    if run["rejected_steps"]:
        print(f"rejected and retried steps: {run['rejected_steps']}")
    if run["log"]:
        print(f"log: {run['log']}  (fmu-gearbox review info {run['log']})")
    lsc = summary.get("lsc")
    if lsc:
        print(f"LSC sun-planet   {' '.join(f'{v:.4f}' for v in lsc['sun_planet'])}")
        print(f"LSC ring-planet  {' '.join(f'{v:.4f}' for v in lsc['ring_planet'])}")
        print(f"LSC overall      {lsc['overall']:.4f}")
    for name, sub in summary.get("instances", {}).items():
        if "lsc" in sub and name != summary.get("instance"):
            print(f"{name}: LSC overall {sub['lsc']['overall']:.4f}")
