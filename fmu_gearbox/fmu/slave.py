"""The base of every FMU of the project: variables from declarations, one error path, complete
state save/restore.  Physics lives elsewhere; a subclass only maps variables to a model.

Error path (what a host sees).  pythonfmu 0.7's C++ wrapper turns a Python exception into
fmi2Fatal and a ``False`` from ``do_step`` into fmi2Discard; it has no fmi2Error path.  So:

* invalid parameters or files: ``exit_initialization_mode`` logs the problem (naming the
  parameter) at error level and raises; the host gets fmi2Fatal for that call and the message in
  its log, and the process lives on;
* NaN/inf inputs or a numerical blow-up during a step: logged at error level, the instance is
  marked failed and ``do_step`` returns False (fmi2Discard); every later step is refused the
  same way, since the instance cannot continue;
* any other exception inside a call is logged with its message and handled the same way.
Nothing is ever written outside the FMU's own resources folder (nothing is written at all).
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from .variables import BOOLEAN, INPUT, INTEGER, OUTPUT, PARAMETER, REAL, STRING, Var

# pythonfmu 0.7's loader corrupts the FMU script module's namespace when the script's class
# inherits from a class defined in another module (measured: right after instantiation the
# module's __dict__ holds the constructor's keyword arguments, later other objects).  The next
# instance of the same FMU in the process then fails ("module has no attribute <class>").  Every
# instance therefore keeps a reference to that namespace for the life of the process and puts
# its class back into it.  (An instance that is never freed may then abort the process at exit:
# free every instance, as fmpy's simulate_fmu and libcosim do.)
_MODULE_REFERENCES: list = []

_KIND = {REAL: Real, INTEGER: Integer, BOOLEAN: Boolean, STRING: String}
_CAUSALITY = {PARAMETER: Fmi2Causality.parameter, INPUT: Fmi2Causality.input, OUTPUT: Fmi2Causality.output}
_VARIABILITY = {"fixed": Fmi2Variability.fixed, "continuous": Fmi2Variability.continuous,
                "discrete": Fmi2Variability.discrete}


class SafeSlave(Fmi2Slave):
    """Subclasses define ``declare()`` (the Var list), ``setup()`` (called at the end of
    initialization, raises GearboxError/ValueError for bad parameters), ``step(t, h)`` and
    optionally ``model_state()`` / ``restore_model_state()`` for what is not a variable."""

    description = "fmu-gearbox FMU"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        module = sys.modules.get(type(self).__module__)
        if module is not None:
            _MODULE_REFERENCES.append(module.__dict__)
            module.__dict__.setdefault(type(self).__name__, type(self))
            module.__dict__.setdefault("__name__", type(self).__module__)
        self.values: dict[str, Any] = {}
        self.failed: str | None = None
        self.stale = False
        self.declared = self.declare()
        for var in self.declared:
            self.values[var.name] = var.start if var.start is not None else self._zero(var)
            self.register_variable(self._pythonfmu_variable(var), nested=False)
        self.inputs = [v.name for v in self.declared if v.causality == INPUT and v.kind == REAL]
        self._setting_names = [v.name for v in self.declared if v.causality != OUTPUT]
        self._built_from = None     # the parameters and inputs the model was last built from
        self._real_getters = {vr: var.getter for vr, var in self.vars.items() if isinstance(var, Real)}

    def get_real(self, vrs):
        # pythonfmu's loop checks every variable's type on every call; this is the hot read path
        # of a co-simulation, so look the getters up once (a non-Real reference still fails)
        if self.stale:
            self.stale = False
            self.publish()
        getters = self._real_getters
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc.args[0]} is not of type Real!") from None

    # -- declaration -> pythonfmu ---------------------------------------------------------------
    @staticmethod
    def _zero(var: Var):
        return {REAL: 0.0, INTEGER: 0, BOOLEAN: False, STRING: ""}[var.kind]

    def _pythonfmu_variable(self, var: Var):
        name = var.name
        if var.causality == OUTPUT:
            def getter():
                return self.read_output(name)
        else:
            getter = lambda: self.values[name]  # noqa: E731

        def setter(value):
            self.values[name] = value

        return _KIND[var.kind](name, causality=_CAUSALITY[var.causality],
                               variability=_VARIABILITY[var.variability], getter=getter,
                               setter=None if var.causality == OUTPUT else setter,
                               description=var.description)

    # -- to be provided by a subclass ---------------------------------------------------------------
    def declare(self) -> list[Var]:
        raise NotImplementedError

    def setup(self) -> None:
        raise NotImplementedError

    def step(self, t: float, h: float) -> None:
        raise NotImplementedError

    def load_inputs(self) -> list[str]:
        """Hand the inputs to the model for the coming step; return the names of non-finite ones
        (the step is then refused).  Subclasses with a faster path override this."""
        values = self.values
        # one sum is finite exactly when every input is (barring overflow, then checked one by one)
        if math.isfinite(sum([values[n] for n in self.inputs])):
            return []
        return [n for n in self.inputs if not math.isfinite(values[n])]

    def publish(self) -> None:
        """Compute the output values from the model (called lazily, see read_output)."""

    def read_output(self, name: str):
        """An output's value; outputs are computed when first asked for after a step."""
        if self.stale:
            self.stale = False
            self.publish()
        return self.values[name]

    def model_state(self) -> Any:
        return None

    def restore_model_state(self, state: Any) -> None:
        pass

    # -- the error path -------------------------------------------------------------------------
    def error(self, message: str) -> None:
        self.log(message, status=Fmi2Status.error)

    def enter_initialization_mode(self):
        # Outputs are valid in initialization mode too: a master may read them there and hand
        # them to its neighbours' inputs before exitInitializationMode (libcosim does; measured:
        # with start values instead the helicopter_loop started with a 13 N m sun-torque jolt in
        # libcosim only, 0.25 relative difference to this project's master).  So the model is
        # built now from the parameters and inputs set so far, and again at the exit if any of
        # them changed meanwhile; a problem now is not reported yet (a later setter may fix it).
        try:
            self.setup()
            self._built_from = self._settings()
        except Exception:  # noqa: BLE001 - reported by exit_initialization_mode if it persists
            self._built_from = None

    def _settings(self) -> list:
        return [self.values[n] for n in self._setting_names]

    def exit_initialization_mode(self):
        try:
            if self._built_from is None or self._built_from != self._settings():
                self.setup()
        except Exception as exc:  # noqa: BLE001 - every problem is reported, none escapes unlogged
            message = f"{self.instance_name}: initialization failed: {exc}"
            self.failed = message
            self.error(message)
            raise RuntimeError(message) from None

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self.failed:
            self.error(f"{self.instance_name}: step refused, the instance failed earlier: {self.failed}")
            return False
        bad = self.load_inputs()
        if bad:
            self.failed = f"non-finite input {', '.join(f'{n} = {self.values[n]!r}' for n in bad)} at t = {current_time:g} s"
            self.error(f"{self.instance_name}: {self.failed}")
            return False
        if not (math.isfinite(step_size) and step_size > 0.0):
            self.error(f"{self.instance_name}: communication step must be > 0 s, got {step_size!r}")
            return False
        try:
            self.step(current_time, step_size)
            self.stale = True
        except Exception as exc:  # noqa: BLE001
            self.failed = f"step at t = {current_time:g} s failed: {exc}"
            self.error(f"{self.instance_name}: {self.failed}")
            return False
        return True

    # -- state ------------------------------------------------------------------------------------
    def _get_fmu_state(self) -> dict:
        inputs_and_parameters = {v.name: self.values[v.name] for v in self.declared if v.causality != OUTPUT}
        return {"values": inputs_and_parameters, "failed": self.failed, "model": self.model_state()}

    def _set_fmu_state(self, state: dict):
        self.values.update(state["values"])
        self.failed = state["failed"]
        self.restore_model_state(state["model"])
        self.stale = True   # outputs follow from the restored model state

    @staticmethod
    def _fmu_state_to_bytes(state: dict) -> bytes:
        # floats as their exact repr: a deserialised state continues bit-exactly
        return json.dumps(state, allow_nan=True).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> dict:
        return json.loads(data.decode("utf-8"))
