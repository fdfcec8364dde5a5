"""Algebraic loops of a system, from the FMUs' model structure (direct feedthrough).

An FMU output that depends directly on an input (``ModelStructure/Outputs/Unknown@dependencies``
names it) passes that input through within one communication point.  A cycle through such
feed-through edges and the system's connections is an algebraic loop: a fixed-step master can
only solve it with a one-step lag (Jacobi) or by iteration.  The master reports every loop it
finds instead of lagging it silently.

FMI 2.0 rule used here: an output Unknown *without* a ``dependencies`` attribute depends on
every input (unknown structure is the safe assumption); an empty attribute means none.
"""

from __future__ import annotations

from typing import Mapping

from .ssp import SystemDescription


def feedthrough(md) -> dict[str, set[str]]:
    """Output name -> the names of the inputs it depends on directly (fmpy model description)."""
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    result: dict[str, set[str]] = {}
    for unknown in md.outputs:
        deps = unknown.dependencies
        if deps is None:
            result[unknown.variable.name] = set(inputs)
        else:
            result[unknown.variable.name] = {d.name for d in deps if d.causality == "input"}
    return result


def algebraic_loops(system: SystemDescription, descriptions: Mapping[str, object]) -> list[list[str]]:
    """Every elementary cycle of 'instance.variable' nodes through feed-through and connections,
    each as the list of its nodes starting at its smallest; [] when there is none.
    ``descriptions``: instance name -> fmpy model description."""
    edges: dict[str, set[str]] = {}
    for name, md in descriptions.items():
        for out, ins in feedthrough(md).items():
            for i in ins:
                edges.setdefault(f"{name}.{i}", set()).add(f"{name}.{out}")
    for c in system.connections:
        edges.setdefault(f"{c.start_element}.{c.start_connector}", set()).add(
            f"{c.end_element}.{c.end_connector}")
    loops: list[list[str]] = []
    seen: set[tuple[str, ...]] = set()
    # depth-first search from every node; a cycle is kept once (rotated to its smallest node).
    # Systems have tens of connections, so the exponential worst case does not matter here.
    for start in sorted(edges):
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for nxt in sorted(edges.get(node, ())):
                if nxt == start:
                    k = path.index(min(path))
                    key = tuple(path[k:] + path[:k])
                    if key not in seen:
                        seen.add(key)
                        loops.append(list(key))
                elif nxt not in path and nxt > start:
                    stack.append((nxt, path + [nxt]))
    return loops
