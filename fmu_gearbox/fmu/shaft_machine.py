"""The common wrapper of the one-shaft FMUs (Motor, Rotor): declarations from the physics
schema, inputs in, outputs out, state.  No physics here: :mod:`fmu_gearbox.physics.machines`
holds the models; this maps FMU variables to them.

Variables
---------
* the shaft port ``shaft`` of :func:`~fmu_gearbox.fmu.variables.port_variables` (causalities
  ``torque`` and ``speed``).  ``shaft.coupling_stiffness`` / ``shaft.coupling_damping`` = 0 mean
  the model's defaults (1e5 N m/rad and 10 N m s/rad).  ``shaft.torque`` is, as in every FMU of
  the project, the coupling's torque on the connected body (speed causality) or the applied
  ``shaft.torque_in`` echoed (torque causality);
* every other parameter of the physics record under its physics name (``inertia_kgm2``,
  ``rated_torque_Nm``, ...), with the unit, bounds and description declared there;
* the model's inputs and outputs under their physics names without the unit suffix
  (``speed_command``, ``electrical_power``, ...), units in the model description.

Outputs are computed from the state at the end of a step (no direct feedthrough within a
communication point), so they declare no dependencies.  Problems with parameters are reported
under the FMU variable names.
"""

from __future__ import annotations

import re
from typing import Any, ClassVar

from ..errors import ParameterError
from ..physics.schema import BOOL, FLOAT, INT, STR, Field, Section
from .slave import SafeSlave
from .variables import BOOLEAN, INPUT, INTEGER, OUTPUT, PARAMETER, REAL, STRING, Var, port_variables

PORT = "shaft"
CAUSALITIES = ("torque", "speed")

# Physics unit text -> FMU unit name (variables.UNITS).
FMU_UNITS = {
    "kg m^2": "kg.m2", "N m": "N.m", "N m/rad": "N.m/rad", "N m s/rad": "N.m.s/rad", "W": "W",
    "rad": "rad", "rad/s": "rad/s", "rad/s^2": "rad/s2", "s": "s", "m": "m", "m/s": "m/s",
    "m/s^2": "m/s2", "kg/m^3": "kg/m3", "deg": "deg", "-": "1",
    "J": "J", "N m s^2/rad^2": "N.m.s2/rad2", "N m s^2/rad^4": "N.m.s2/rad4",
}
_KINDS = {FLOAT: REAL, INT: INTEGER, STR: STRING, BOOL: BOOLEAN}
_SUFFIX = re.compile(r"_(Nm|rad_s|rad|W|J|m_s|s)$")
# physics port parameters -> FMU port variables
_PORT_PARAMETERS = {"port": f"{PORT}.causality",
                    "coupling_stiffness_Nm_per_rad": f"{PORT}.coupling_stiffness",
                    "coupling_damping_Nms_per_rad": f"{PORT}.coupling_damping"}
# physics port signals -> FMU port variables
_PORT_INPUTS = {"shaft_torque_Nm": f"{PORT}.torque_in", "shaft_angle_rad": f"{PORT}.angle_in",
                "shaft_speed_rad_s": f"{PORT}.speed_in"}
_PORT_OUTPUTS = {"angle_rad": f"{PORT}.angle", "speed_rad_s": f"{PORT}.speed"}


def fmu_signal_name(key: str) -> str:
    """``electrical_power_W`` -> ``electrical_power``: the unit lives in the model description."""
    return _SUFFIX.sub("", key)


def fmu_var(f: Field, causality: str, name: str | None = None) -> Var:
    """An FMU variable from a physics declaration (unit, bounds, description, start)."""
    kind = _KINDS[f.kind]
    description = f.description + (f" ({f.bounds_text()})" if f.choices else "")
    unit = FMU_UNITS[f.unit] if kind == REAL else None
    start = f.default
    if causality == OUTPUT:
        start = None
    elif kind == REAL:
        start = float(start)
    return Var(name or f.key, kind, causality, description, unit, start,
               f.minimum if kind in (REAL, INTEGER) else None, f.maximum if kind in (REAL, INTEGER) else None)


class ShaftMachineSlave(SafeSlave):
    """Base of MotorSlave and RotorSlave; a subclass names the physics model and its schema."""

    model_class: ClassVar[type]
    parameters_class: ClassVar[type]
    section: ClassVar[Section]
    input_fields: ClassVar[tuple[Field, ...]]
    output_fields: ClassVar[tuple[Field, ...]]
    port_default: ClassVar[str]
    what: ClassVar[str]
    default_step_s = 1e-3

    # -- declarations -----------------------------------------------------------------------------
    def declare(self) -> list[Var]:
        out = port_variables(PORT, self.what, CAUSALITIES, self.port_default)
        self._parameters = [f.key for f in self.section.fields if f.key not in _PORT_PARAMETERS]
        out += [fmu_var(f, PARAMETER) for f in self.section.fields if f.key not in _PORT_PARAMETERS]
        self._inputs = [(f.key, fmu_signal_name(f.key)) for f in self.input_fields if f.key not in _PORT_INPUTS]
        out += [fmu_var(f, INPUT, name) for f, (_, name) in
                zip([f for f in self.input_fields if f.key not in _PORT_INPUTS], self._inputs)]
        skip = set(_PORT_OUTPUTS) | {"time_s", "shaft_torque_Nm"}
        self._outputs = [(f.key, fmu_signal_name(f.key)) for f in self.output_fields if f.key not in skip]
        out += [fmu_var(f, OUTPUT, name) for f, (_, name) in
                zip([f for f in self.output_fields if f.key not in skip], self._outputs)]
        return out

    # -- initialization ---------------------------------------------------------------------------
    def _fmu_name(self, key: str) -> str:
        return _PORT_PARAMETERS.get(key, key)

    def setup(self) -> None:
        v = self.values
        causality = v[f"{PORT}.causality"]
        if causality not in CAUSALITIES:
            raise ParameterError(f"{PORT}.causality: must be one of {', '.join(CAUSALITIES)}, got {causality!r}")
        params: dict[str, Any] = {key: v[key] for key in self._parameters}
        params["port"] = causality
        for key in ("coupling_stiffness_Nm_per_rad", "coupling_damping_Nms_per_rad"):
            value = v[_PORT_PARAMETERS[key]]
            if value != 0.0:                     # 0: the model's default
                params[key] = value
        try:
            record = self.parameters_class(**params)
        except ParameterError as err:
            prefix = self.section.name + "."
            renamed = []
            for problem in err.problems:
                if problem.startswith(prefix):
                    key, rest = problem[len(prefix):].split(":", 1)
                    problem = f"{self._fmu_name(key)}:{rest}"
                renamed.append(problem)
            raise ParameterError(renamed) from None
        self.model = self.model_class(record)
        self.causality = causality
        # what publish writes: the port's angle and speed, the other outputs, the port torque
        self._keys = list(_PORT_OUTPUTS) + [key for key, _ in self._outputs]
        self._write_outputs = self.output_writer(list(_PORT_OUTPUTS.values()) + [name for _, name in self._outputs]
                                                 + [f"{PORT}.torque"])
        if causality == "torque":
            self._port_inputs = [("shaft_torque_Nm", f"{PORT}.torque_in")]
        else:
            self._port_inputs = [("shaft_angle_rad", f"{PORT}.angle_in"), ("shaft_speed_rad_s", f"{PORT}.speed_in")]
        # The outputs at t = 0 are those of the inputs set before initialization (start values of
        # a parameter set), not of zero inputs: otherwise a pre-stretched coupling whose damper
        # sees speed_in = 0 hands its neighbour a torque jolt in the first step (measured: 13x the
        # operating torque on the nuclear pump shaft).
        inputs = {key: v[name] for key, name in self._inputs}
        inputs.update({key: v[name] for key, name in self._port_inputs})
        self.model.set_inputs(inputs)
        self.publish()

    # -- stepping ---------------------------------------------------------------------------------
    def step(self, t: float, h: float) -> None:
        v = self.values
        inputs = {key: v[name] for key, name in self._inputs}
        inputs.update({key: v[name] for key, name in self._port_inputs})
        self.model.advance(h, inputs, outputs=False)

    def publish(self) -> None:
        out = self.model.outputs()
        # the port torque: the applied torque echoed (torque causality) or the coupling's torque
        # on the connected body (speed causality)
        torque = self.model.inputs["shaft_torque_Nm"] if self.causality == "torque" else out["shaft_torque_Nm"]
        self._write_outputs([out[k] for k in self._keys] + [torque])

    # -- state ------------------------------------------------------------------------------------
    def model_state(self):
        if not hasattr(self, "model"):
            return None
        return {"state": self.model.get_state().tolist()}

    def restore_model_state(self, state) -> None:
        if state is None:
            return
        self.model.set_state(state["state"])
