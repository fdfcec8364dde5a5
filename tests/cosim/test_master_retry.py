"""Step rejection and retry, and first-order input extrapolation, of the master on stand-in
FMUs (no shared libraries): an FMU that discards steps longer than its limit makes the master
restore every FMU's state and redo the step as halves (the result equals a run at the halved
step); an integrator fed by a clock integrates exactly with extrapolation."""

from __future__ import annotations

import collections
from types import SimpleNamespace as NS

import pytest

from fmu_gearbox.cosim import master as master_mod
from fmu_gearbox.cosim.master import Master, TimeSeriesObserver
from fmu_gearbox.cosim.ssp import Component, Connection, SystemDescription
from fmu_gearbox.errors import SimulationError


class _Discard(Exception):
    status = 2


class _Slave:
    """'clock': y = t.  'integrator': y' = u, refuses steps longer than h_max (fmi2Discard)."""

    def __init__(self, kind, h_max):
        self.kind, self.h_max, self.t, self.y, self.u = kind, h_max, 0.0, 0.0, 0.0
        self.states = 0

    def setupExperiment(self, *_):
        pass

    def enterInitializationMode(self):
        pass

    def exitInitializationMode(self):
        pass

    def terminate(self):
        pass

    def doStep(self, t, h):
        if h > self.h_max:
            raise _Discard("step too large")
        self.t = t + h
        self.y = self.t if self.kind == "clock" else self.y + self.u * h

    def getFMUstate(self):
        self.states += 1
        return (self.t, self.y, self.u)

    def setFMUstate(self, state):
        self.t, self.y, self.u = state

    def freeFMUstate(self, _state):
        self.states -= 1


class _FakeInstance:
    LIMITS = {}

    def __init__(self, comp, path, multiple):
        self.name, self.path, self.multiple, self.parameters = comp.name, path, multiple, comp.parameters
        var = lambda n, c: NS(name=n, causality=c, variability="continuous", type="Real", start="0", valueReference=0)
        self.variables = {"u": var("u", "input"), "y": var("y", "output")}
        self.md = NS(modelVariables=list(self.variables.values()), outputs=[NS(variable=self.variables["y"], dependencies=[])],
                     coSimulation=NS(canGetAndSetFMUstate=True))
        self.log, self.pending_log = collections.deque(maxlen=10), []
        self.last_inputs, self.values, self.wanted = {}, {}, set()
        self.slave, self.initialized, self.fatal, self.may_roll_back = None, False, False, False
        self.real_position = {}          # the real master serves these from its read buffer

    def want(self, name, linked=False):
        self.wanted.add(name)

    def instantiate(self):
        self.slave = _Slave("clock" if self.name == "clock" else "integrator", self.LIMITS.get(self.name, 1.0))

    def set(self, name, value):
        self.slave.u = float(value)
        self.last_inputs[name] = value

    def set_many(self, names, values):
        for n, v in zip(names, values):
            self.set(n, v)

    def read_outputs(self):
        self.values["y"] = self.slave.y

    def do_step(self, t, h):
        self.slave.doStep(t, h)

    def free(self):
        pass

    def unload(self):
        pass


@pytest.fixture()
def fakes(monkeypatch):
    monkeypatch.setattr(master_mod, "_Instance", _FakeInstance)
    monkeypatch.setattr(master_mod.ssp, "check", lambda *a, **k: [])
    monkeypatch.setattr(master_mod.ssp, "fmu_path", lambda comp, *a: comp.source)
    _FakeInstance.LIMITS = {"integrator": 0.6e-3}
    return SystemDescription("s", [Component("clock", "c.fmu"), Component("integrator", "i.fmu")],
                             [Connection("clock", "y", "integrator", "u")])


def _final(desc, step_ns, stop_ns, **kw):
    m = Master(desc, ".", step_ns, **kw)
    obs = TimeSeriesObserver([("integrator", "y")])
    m.add_observer(obs)
    m.run(stop_ns)
    return m, obs.values[-1][0]


def test_a_discarded_step_is_retried_as_halves_and_equals_the_halved_step(fakes):
    retried, y_retry = _final(fakes, 1_000_000, 10_000_000, max_retries=2)
    _, y_half = _final(fakes, 500_000, 10_000_000)
    assert retried.rejected_steps == 10          # every 1 ms step once
    assert y_retry == y_half                     # same arithmetic, bit for bit
    # every saved state was freed again
    assert all(i.slave.states == 0 for i in retried.instances.values())


def test_without_retries_a_discard_is_the_run_error(fakes):
    with pytest.raises(SimulationError, match=r"integrator: fmi2DoStep\(t = 0.0 s, h = 0.001 s\) failed"):
        _final(fakes, 1_000_000, 2_000_000)


def test_retries_run_out_with_the_same_error(fakes):
    _FakeInstance.LIMITS = {"integrator": 0.2e-3}    # needs 3 halvings of 1 ms
    with pytest.raises(SimulationError, match="integrator: fmi2DoStep"):
        _final(fakes, 1_000_000, 2_000_000, max_retries=2)
    m, _ = _final(fakes, 1_000_000, 2_000_000, max_retries=3)
    assert m.rejected_steps == 2 * (1 + 2 + 4)


def test_first_order_extrapolation_integrates_a_linear_input_exactly(fakes):
    """integrator' = clock = t.  Zero-order hold lags by t h / 2 (first order); extrapolating to
    the middle of each coming step leaves only the first step's h^2 / 2 (no line yet)."""
    _FakeInstance.LIMITS = {}
    h, n = 1.0e-3, 40
    for extrapolation, expected in ((False, lambda t: t * t / 2 - t * h / 2), (True, lambda t: t * t / 2 - h * h / 2)):
        m = Master(fakes, ".", round(h * 1e9), extrapolation=extrapolation)
        obs = TimeSeriesObserver([("integrator", "y")])
        m.add_observer(obs)
        m.run(n * round(h * 1e9))
        for k, (t_ns, (y,)) in enumerate(zip(obs.times_ns, obs.values)):
            if k >= 1:
                assert y == pytest.approx(expected(t_ns / 1e9), rel=1e-12, abs=1e-15), (extrapolation, k)


def test_extrapolation_is_refused_where_it_has_no_meaning(fakes):
    from fmu_gearbox.errors import ParameterError

    with pytest.raises(ParameterError, match="extrapolation: first-order input extrapolation is available with the jacobi"):
        Master(fakes, ".", 1_000_000, algorithm="gauss_seidel", extrapolation=True)
    with pytest.raises(ParameterError, match="extrapolation: not together with max_retries"):
        Master(fakes, ".", 1_000_000, max_retries=1, extrapolation=True)
