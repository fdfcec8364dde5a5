"""The base of every FMU of the project: variables from declarations, one error path, complete
state save/restore.  Physics lives elsewhere; a subclass only maps variables to a model.

Error path (what a host sees).  With the project's own FMI wrapper (native/fmi2_bridge.c, built
into every FMU where a C compiler is available):

* invalid parameters or files: ``exit_initialization_mode`` logs the problem (naming the
  parameter) at error level and raises; the host gets fmi2Error and the message in its log;
* NaN/inf inputs or a numerical blow-up during a step: logged at error level, the instance is
  marked failed and ``do_step`` returns False, which the wrapper reports as fmi2Error; every
  later step is refused the same way, since the instance cannot continue;
* any other exception inside a call becomes fmi2Error with its type and message logged.
(With pythonfmu 0.7's prebuilt wrapper, the fallback, the same failures reach the host as
fmi2Fatal and fmi2Discard: it has no fmi2Error path.)
Nothing is ever written outside the FMU's own resources folder (nothing is written at all).

Bridge protocol (what native/fmi2_bridge.c relies on):

* ``bridge_reals`` (float64), ``bridge_integers`` and ``bridge_booleans`` (C int) hold the
  value of every Real, Integer and Boolean variable at its value reference; they are allocated
  once and only written in place (the wrapper keeps pointers to them).  ``bridge_real_kinds``,
  ``bridge_integer_kinds``, ``bridge_boolean_kinds`` are bytes, one per value reference: 0 not
  of that type, 1 settable (parameter or input), 2 output.  Strings go through get_string /
  set_string.  The wrapper's setters write the arrays directly; its getters read them.
* ``bridge_refresh()`` writes every output into the arrays; the wrapper calls it before it
  reads an output after anything that can change outputs (a setter, a step, a state restore).
* ``do_step`` returns False for a refused step (after logging why); ``log_queue`` holds the
  messages the wrapper passes on after each call; ``_get_fmu_state`` / ``_set_fmu_state`` /
  ``_fmu_state_to_bytes`` / ``_fmu_state_from_bytes`` as in pythonfmu.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import MutableMapping
from typing import Any

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from .variables import BOOLEAN, INPUT, INTEGER, OUTPUT, PARAMETER, REAL, STRING, Var

# pythonfmu 0.7's loader corrupts the FMU script module's namespace when the script's class
# inherits from a class defined in another module (measured: right after instantiation the
# module's __dict__ holds the constructor's keyword arguments, later other objects).  The next
# instance of the same FMU in the process then fails ("module has no attribute <class>").  Every
# instance therefore keeps a reference to that namespace for the life of the process and puts
# its class back into it.  (Only the fallback wrapper needs this; the project's own imports the
# module normally.)
_MODULE_REFERENCES: list = []

_KIND = {REAL: Real, INTEGER: Integer, BOOLEAN: Boolean, STRING: String}
_CAUSALITY = {PARAMETER: Fmi2Causality.parameter, INPUT: Fmi2Causality.input, OUTPUT: Fmi2Causality.output}
_VARIABILITY = {"fixed": Fmi2Variability.fixed, "continuous": Fmi2Variability.continuous,
                "discrete": Fmi2Variability.discrete}
KIND_NONE, KIND_SETTABLE, KIND_OUTPUT = 0, 1, 2


class LoggedError(RuntimeError):
    """A failure the slave has already logged (the wrapper does not log it a second time)."""

    already_logged = True


class Values(MutableMapping):
    """The variables' values by name.  Real, Integer and Boolean values live in the bridge
    arrays (so the compiled wrapper and Python see the same numbers); String values in a dict."""

    def __init__(self, reals: np.ndarray, integers: np.ndarray, booleans: np.ndarray, real_slot: dict,
                 integer_slot: dict, boolean_slot: dict):
        self._reals, self._integers, self._booleans = reals, integers, booleans
        self._real_slot, self._integer_slot, self._boolean_slot = real_slot, integer_slot, boolean_slot
        self._other: dict[str, Any] = {}

    def __getitem__(self, name: str):
        i = self._real_slot.get(name)
        if i is not None:
            return float(self._reals[i])
        i = self._integer_slot.get(name)
        if i is not None:
            return int(self._integers[i])
        i = self._boolean_slot.get(name)
        if i is not None:
            return bool(self._booleans[i])
        return self._other[name]

    def __setitem__(self, name: str, value) -> None:
        i = self._real_slot.get(name)
        if i is not None:
            self._reals[i] = value
            return
        i = self._integer_slot.get(name)
        if i is not None:
            self._integers[i] = value
            return
        i = self._boolean_slot.get(name)
        if i is not None:
            self._booleans[i] = bool(value)
            return
        self._other[name] = value

    def __delitem__(self, name: str) -> None:
        raise TypeError(f"variable {name!r} cannot be removed")

    def __iter__(self):
        yield from self._real_slot
        yield from self._integer_slot
        yield from self._boolean_slot
        yield from self._other

    def __len__(self) -> int:
        return len(self._real_slot) + len(self._integer_slot) + len(self._boolean_slot) + len(self._other)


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
        self.failed: str | None = None
        self.ready = False          # setup() succeeded: the model exists
        self.stale = False          # outputs need bridge_refresh() (the pythonfmu path's flag)
        self.declared = self.declare()
        for var in self.declared:
            self.register_variable(self._pythonfmu_variable(var), nested=False)
        self._make_bridge()
        for var in self.declared:
            self.values[var.name] = var.start if var.start is not None else self._zero(var)
        self.inputs = [v.name for v in self.declared if v.causality == INPUT and v.kind == REAL]
        self._input_vrs = np.array([self.vr[n] for n in self.inputs], dtype=np.intp)
        self._setting_names = [v.name for v in self.declared if v.causality != OUTPUT]
        self._built_from = None     # the parameters and inputs the model was last built from

    def _make_bridge(self) -> None:
        """The value arrays and kinds of the bridge protocol (module docstring)."""
        n = max(self.vars) + 1 if self.vars else 0
        self.vr = {var.name: vr for vr, var in self.vars.items()}
        self._kind_of = {var.name: var.kind for var in self.declared}
        self.bridge_reals = np.zeros(n, dtype=np.float64)
        self.bridge_integers = np.zeros(n, dtype=np.intc)
        self.bridge_booleans = np.zeros(n, dtype=np.intc)
        real_kinds, integer_kinds, boolean_kinds = bytearray(n), bytearray(n), bytearray(n)
        real_slot, integer_slot, boolean_slot = {}, {}, {}
        for var in self.declared:
            vr = self.vr[var.name]
            kind = KIND_OUTPUT if var.causality == OUTPUT else KIND_SETTABLE
            if var.kind == REAL:
                real_kinds[vr], real_slot[var.name] = kind, vr
            elif var.kind == INTEGER:
                integer_kinds[vr], integer_slot[var.name] = kind, vr
            elif var.kind == BOOLEAN:
                boolean_kinds[vr], boolean_slot[var.name] = kind, vr
        self.bridge_real_kinds, self.bridge_integer_kinds = bytes(real_kinds), bytes(integer_kinds)
        self.bridge_boolean_kinds = bytes(boolean_kinds)
        self._is_real = np.frombuffer(self.bridge_real_kinds, dtype=np.uint8) != KIND_NONE
        self.values = Values(self.bridge_reals, self.bridge_integers, self.bridge_booleans, real_slot,
                             integer_slot, boolean_slot)

    def output_writer(self, names: list[str]):
        """A function writing values (a sequence, in the order of ``names``) into the value
        arrays: one gather per type instead of a Values lookup per name (a publish runs after
        every step)."""
        groups = []
        for kind, array in ((REAL, self.bridge_reals), (INTEGER, self.bridge_integers), (BOOLEAN, self.bridge_booleans)):
            pos = [i for i, n in enumerate(names) if self._kind_of[n] == kind]
            if pos:
                groups.append((array, np.array([self.vr[names[i]] for i in pos], dtype=np.intp), pos,
                               pos == list(range(len(names)))))
        others = [n for n in names if self._kind_of[n] not in (REAL, INTEGER, BOOLEAN)]
        if others:
            raise ValueError(f"output_writer: {others[0]!r} is a String (write it through values)")

        def write(values) -> None:
            for array, vrs, pos, whole in groups:
                array[vrs] = values if whole else [values[i] for i in pos]
        return write

    def bridge_refresh(self) -> None:
        self.stale = False
        if self.ready:          # before initialization the outputs hold their start values
            self.publish()

    def get_real(self, vrs):
        # the pythonfmu wrapper's read path: one gather instead of a getter per value
        if self.stale:
            self.bridge_refresh()
        idx = np.asarray(vrs, dtype=np.intp)
        if idx.size and (idx.min() < 0 or idx.max() >= self._is_real.size or not self._is_real[idx].all()):
            bad = [vr for vr in vrs if not (0 <= vr < self._is_real.size and self._is_real[vr])]
            raise TypeError(f"Variable with valueReference={bad[0]} is not of type Real!")
        return self.bridge_reals[idx].tolist()

    # -- declaration -> pythonfmu ---------------------------------------------------------------
    @staticmethod
    def _zero(var: Var):
        return {REAL: 0.0, INTEGER: 0, BOOLEAN: False, STRING: ""}[var.kind]

    def _pythonfmu_variable(self, var: Var):
        name = var.name
        if var.causality == OUTPUT:
            def getter():
                if self.stale:
                    self.bridge_refresh()
                return self.values[name]
        else:
            def getter():
                return self.values[name]

        def setter(value):
            self.values[name] = value
            self.stale = True       # a feedthrough output may follow this input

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
        # one sum is finite exactly when every input is (barring overflow, then checked one by one)
        if math.isfinite(sum(self.bridge_reals[self._input_vrs].tolist())):
            return []
        return [n for n in self.inputs if not math.isfinite(self.values[n])]

    def publish(self) -> None:
        """Write every output's value (self.values[name] = ..., or into bridge_reals directly)."""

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
            self.ready = True
        except Exception:  # noqa: BLE001 - reported by exit_initialization_mode if it persists
            self._built_from = None
            self.ready = False

    def _settings(self) -> list:
        return [self.values[n] for n in self._setting_names]

    def exit_initialization_mode(self):
        try:
            if self._built_from is None or self._built_from != self._settings():
                self.ready = False
                self.setup()
            self.ready = True
        except Exception as exc:  # noqa: BLE001 - every problem is reported, none escapes unlogged
            message = f"{self.instance_name}: initialization failed: {exc}"
            self.failed = message
            self.error(message)
            raise LoggedError(message) from None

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
