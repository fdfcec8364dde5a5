"""Scenario files (parsing, every error named) and algebraic-loop detection (no FMU instances)."""

from __future__ import annotations

from types import SimpleNamespace as NS

import pytest

from fmu_gearbox.cosim.loops import algebraic_loops, feedthrough
from fmu_gearbox.cosim.scenario import ScenarioManipulator, loads
from fmu_gearbox.cosim.ssp import Component, Connection, SystemDescription
from fmu_gearbox.errors import ParameterError


def test_a_scenario_reads_experiment_and_events_in_time_order():
    scen = loads('[experiment]\nstop_time_s = 0.5\nstep_s = 1e-4\nalgorithm = "gauss_seidel"\n'
                 '[experiment.step_multiples]\nmaneuver = 10\n'
                 '[[event]]\ntime_s = 0.3\nset = "motor.speed_command"\nvalue = 400.0\nramp_s = 0.05\n'
                 '[[event]]\ntime_s = 0.2\nset = "rotor.collective"\nvalue = 0.1\n')
    assert (scen.stop_time_ns, scen.step_ns, scen.algorithm) == (500_000_000, 100_000, "gauss_seidel")
    assert scen.step_multiples == {"maneuver": 10}
    assert [(e.time_ns, e.target, e.ramp_ns) for e in scen.events] == [
        (200_000_000, "rotor.collective", 0), (300_000_000, "motor.speed_command", 50_000_000)]


def test_every_scenario_problem_is_reported_with_its_key():
    with pytest.raises(ParameterError) as err:
        loads('[experiment]\nstop_time = 1\nalgorithm = "euler"\nstep_s = 1e-10\n'
              '[[event]]\ntime_s = 0.1\nset = "collective"\nvalue = 1\n[[event]]\nset = "a.b"\n', "s.toml")
    text = str(err.value)
    assert "s.toml: experiment.stop_time: unknown key" in text
    assert "s.toml: experiment.algorithm: must be one of jacobi, gauss_seidel, got 'euler'" in text
    assert "s.toml: experiment.step_s: 1e-10 s is not a non-negative whole number of nanoseconds" in text
    assert "s.toml: event 1: set: must be 'instance.variable', got 'collective'" in text
    assert "s.toml: event 2: missing time_s, value" in text


class _FakeMaster:
    def __init__(self):
        self.overrides, self.inputs = {}, {"motor.speed_command": 100.0}

    def override(self, instance, variable, value):
        self.overrides[f"{instance}.{variable}"] = value

    def current_input(self, instance, variable):
        return self.inputs[f"{instance}.{variable}"]


def test_events_act_at_the_first_step_at_or_after_their_time_and_ramps_are_linear():
    scen = loads('[[event]]\ntime_s = 0.002\nset = "motor.speed_command"\nvalue = 200.0\nramp_s = 0.004\n'
                 '[[event]]\ntime_s = 0.0015\nset = "rotor.collective"\nvalue = 0.1\n')
    m, manip = _FakeMaster(), ScenarioManipulator(scen)
    seen = []
    for k in range(8):                      # 1 ms steps
        manip.before_step(m, k * 1_000_000)
        seen.append(dict(m.overrides))
    assert "rotor.collective" not in seen[1] and seen[2]["rotor.collective"] == 0.1   # 1.5 ms -> step at 2 ms
    assert [seen[k]["motor.speed_command"] for k in (2, 3, 4, 5, 6, 7)] == [100.0, 125.0, 150.0, 175.0, 200.0, 200.0]


def _md(inputs, outputs):
    """A stand-in for fmpy's model description: outputs = {name: [input names] or None}."""
    variables = {n: NS(name=n, causality="input") for n in inputs}
    unknowns = [NS(variable=NS(name=o), dependencies=None if deps is None else [variables[d] for d in deps])
                for o, deps in outputs.items()]
    return NS(modelVariables=list(variables.values()), outputs=unknowns)


def test_feedthrough_follows_fmi_dependencies_and_missing_means_all_inputs():
    md = _md(["u", "v"], {"y": ["u"], "z": [], "w": None})
    assert feedthrough(md) == {"y": {"u"}, "z": set(), "w": {"u", "v"}}


def test_an_algebraic_loop_through_feedthrough_is_found_and_a_lagged_one_is_not():
    mds = {"a": _md(["u"], {"y": ["u"]}), "b": _md(["u"], {"y": ["u"]}), "c": _md(["u"], {"y": []})}
    comps = [Component(n, f"{n}.fmu") for n in "abc"]
    loop = SystemDescription("s", comps, [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u")])
    assert algebraic_loops(loop, mds) == [["a.u", "a.y", "b.u", "b.y"]]
    lagged = SystemDescription("s", comps, [Connection("a", "y", "c", "u"), Connection("c", "y", "a", "u")])
    assert algebraic_loops(lagged, mds) == []


def test_the_shipped_fmus_declare_the_torque_echo_as_their_only_feedthrough(exports):
    from fmpy import read_model_description

    md = read_model_description(str(exports / "Motor.fmu"))
    assert {o: d for o, d in feedthrough(md).items() if d} == {"shaft.torque": {"shaft.torque_in"}}
