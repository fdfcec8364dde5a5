"""A fake master for logger tests (no FMUs): the observer seam of cosim/master.py with values
from a Python function, and a fake PlanetaryGearbox FMU file holding a real gear-set file."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from fmu_gearbox.cosim.ssp import Component, Connection, SystemDescription

PRESETS = Path(__file__).resolve().parents[2] / "fmu_gearbox" / "physics" / "presets"


def var(name, type_="Real", causality="output", unit=""):
    return SimpleNamespace(name=name, type=type_, causality=causality, unit=unit, declaredType=None,
                           start=None, valueReference=0)


def gearbox_variables(n: int) -> list:
    out = [var("sun.causality", "String", "parameter"), var("nominal.speed_rpm", "Real", "parameter"),
           var("sun.speed_in", "Real", "input", "rad/s"), var("gravity_y", "Real", "input", "m/s2")]
    for m in ("carrier", "ring", "sun"):
        out += [var(f"{m}.angle", unit="rad"), var(f"{m}.speed", unit="rad/s"), var(f"{m}.torque", unit="N.m"),
                var(f"{m}.x", unit="m"), var(f"{m}.y", unit="m")]
    for i in range(1, n + 1):
        out += [var(f"planet[{i}].{k}", unit=u) for k, u in (("spin_angle", "rad"), ("zeta", "m"), ("eta", "m"),
                                                              ("bearing_radial", "N"), ("bearing_tangential", "N"))]
        for mesh in ("sun_planet", "ring_planet"):
            out += [var(f"{mesh}[{i}].force", unit="N"), var(f"{mesh}[{i}].back_force", unit="N"),
                    var(f"{mesh}[{i}].force_max_step", unit="N"), var(f"{mesh}[{i}].lsc_cycle", unit="1"),
                    var(f"{mesh}[{i}].te", unit="m"), var(f"{mesh}[{i}].contact", "Integer")]
    out += [var("lsc_cycle", unit="1"), var("te_sun_to_carrier", unit="m"), var("mesh_frequency", unit="Hz")]
    return out


def fake_gearbox_fmu(path: Path, preset: str = "peng2022-loop") -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
        z.writestr("resources/gearset.toml", (PRESETS / f"{preset}.toml").read_text())
    return path


class FakeMaster:
    """Drives observers like Master.run: select, on_start, on_step per step, on_stop."""

    def __init__(self, tmp: Path, instances: dict, step_ns: int, parameters: dict | None = None,
                 connections=()):
        comps = []
        self.instances = {}
        for name, (variables, fmu) in instances.items():
            comps.append(Component(name, str(fmu), dict((parameters or {}).get(name, {}))))
            self.instances[name] = SimpleNamespace(md=SimpleNamespace(modelVariables=variables), path=fmu,
                                                   values={})
        self.system = SystemDescription("fake", comps, [Connection(*c) for c in connections])
        self.step_ns, self.base_dir, self.algorithm = step_ns, tmp, "jacobi"
        self.multiples = {n: 1 for n in instances}
        self.time_ns = self.step_count = 0
        self.interrupted = False
        self.rejected_steps = 0

    def get(self, instance, variable):
        return self.instances[instance].values[variable]

    def set_values(self, values: dict) -> None:
        for (inst, v), x in values.items():
            self.instances[inst].values[v] = x

    def run(self, observers, n_steps: int, values_at, logs=()):
        """values_at(k, t_ns) -> {(instance, variable): value}; logs: {step: [(inst, status, msg)]}."""
        logs = dict(logs)
        for o in observers:
            o.variables = o.select(self)
        self.set_values(values_at(0, 0))
        for o in observers:
            o.on_start(self)
        try:
            for k in range(1, n_steps + 1):
                self.step_count, self.time_ns = k, k * self.step_ns
                self.set_values(values_at(k, self.time_ns))
                for inst, status, msg in logs.get(k, []):
                    for o in observers:
                        o.on_log(self, inst, status, msg)
                for o in observers:
                    o.on_step(self, self.time_ns)
        finally:
            for o in observers:
                o.on_stop(self)


def gearbox_values(n: int, f_sun_hz: float, f_carrier_hz: float, z_s: int, force_fn=None, extra=None):
    """values_at for a synthetic gearbox 'gb' turning at constant speeds; forces from force_fn(t, i, mesh)."""
    rng = np.random.default_rng(1)
    names = [v.name for v in gearbox_variables(n) if v.causality in ("output",)]

    def values_at(k, t_ns):
        t = t_ns / 1e9
        out = {("gb", name): 0.0 for name in names}
        out.update({("gb", "sun.angle"): 2 * math.pi * f_sun_hz * t, ("gb", "carrier.angle"): 2 * math.pi * f_carrier_hz * t,
                    ("gb", "sun.speed"): 2 * math.pi * f_sun_hz, ("gb", "carrier.speed"): 2 * math.pi * f_carrier_hz,
                    ("gb", "ring.speed"): 0.0, ("gb", "sun.speed_in"): 2 * math.pi * f_sun_hz, ("gb", "gravity_y"): -9.81})
        for i in range(1, n + 1):
            for mesh in ("sun_planet", "ring_planet"):
                f = force_fn(t, i, mesh) if force_fn else 1000.0
                out[("gb", f"{mesh}[{i}].force")] = f
                out[("gb", f"{mesh}[{i}].force_max_step")] = f + 1.0
                out[("gb", f"{mesh}[{i}].contact")] = int(rng.integers(0, 4))
                out[("gb", f"{mesh}[{i}].te")] = 1e-6 * math.sin(2 * math.pi * 100 * t + i)
        if extra:
            out.update(extra(k, t))
        return out
    return values_at
