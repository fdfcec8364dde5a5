"""Continuation in a gear-set key or the output torque: the gear model rebuilt at each value.

A speed changes only the speeds (gear.GearSystem); any other parameter -- a backlash, a
clearance, a stiffness, the torque -- changes the model's arrays and its static equilibrium, so
each value gets its own GearSystem (a Simulator built through physics.params.load_gearset, as
every run is), kept in a small cache: a corrector iteration evaluates at p and p + dp.  The
unknowns stay the vibration about each value's own static solution, which moves smoothly with p.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable

from ...errors import ParameterError, SimulationError
from .gear import GearSystem
from .system import PeriodicSystem

CACHE = 8


class KeyedGearSystem(PeriodicSystem):
    """The gear model with ``build(p)`` -> Simulator for each value p of the varied parameter, at
    one speed; ``name`` names the parameter in messages."""

    fd_relative_step = GearSystem.fd_relative_step

    def __init__(self, build: Callable[[float], object], p0: float, name: str):
        self.build, self.name = build, name
        self._cache: OrderedDict = OrderedDict()
        self.subharmonic = 1
        ref = self.at(p0)
        self.ref = ref
        self.n_dof, self.scale, self.zero_modes, self.periods = ref.n_dof, ref.scale, ref.zero_modes, ref.periods
        self.n_planets, self.rates = ref.n_planets, ref.rates

    def at(self, p: float) -> GearSystem:
        key = float(p)
        g = self._cache.get(key)
        if g is None:
            try:
                g = GearSystem(self.build(key))
            except ParameterError as e:
                if not self._cache:
                    raise           # the first value: the user's, named as every bad input is
                # a trial value of the continuation (an arclength predictor past the range's end,
                # a backlash below 0): not the user's error but a step too long -- the corrector
                # takes it as one that did not converge and shortens it
                raise SimulationError(f"{self.name} = {key:g} is not a valid value ({e})") from None
            if self.subharmonic != 1:
                g.set_subharmonic(self.subharmonic)
            if self._cache and g.periods != next(iter(self._cache.values())).periods:
                raise ParameterError(f"{self.name} = {key:g}: the common period changes along the continuation "
                                     f"({g.periods} mesh periods instead of "
                                     f"{next(iter(self._cache.values())).periods})")
            self._cache[key] = g
            while len(self._cache) > CACHE:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return g

    def set_subharmonic(self, k: int) -> None:
        """Solutions of k common periods at every value (GearSystem.set_subharmonic)."""
        self.subharmonic = int(k)
        for g in self._cache.values():
            g.set_subharmonic(k)
        self.periods = self.ref.periods

    def speed_of(self, p: float) -> float:
        return self.at(p).p_ref

    def period(self, p: float) -> float:
        g = self.at(p)
        return g.period(g.p_ref)

    def forces(self, t, x, v, p):
        g = self.at(p)
        return g.forces(t, x, v, g.p_ref)

    def linear_contacts(self, on: bool, p: float | None = None) -> None:
        for g in self._cache.values():
            g.linear_contacts(on)
