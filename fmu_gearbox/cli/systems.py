"""List the systems shipped in systems/ (one line each); run one with `fmu-gearbox run NAME`."""

from __future__ import annotations


def add_arguments(p) -> None:
    pass


def run(args) -> int:
    from ..cosim.run import shipped_systems, systems_dir

    systems = shipped_systems()
    width = max((len(n) for n, _ in systems), default=0)
    for name, line in systems:
        print(f"{name:<{width}}  {line}")
    print(f"({len(systems)} systems in {systems_dir()}; run one with `fmu-gearbox run NAME`)")
    return 0
