"""ShaftJunction FMU: one shaft feeding several ports needs the ports' torques summed.

A body in torque causality (a motor, say) drives the speed ports of two FMUs (both suns of seed
003's double-row stage); each port returns its coupling torque on the body, and the body takes
one torque input.  This FMU adds them: ``torque = torque_in[1] + torque_in[2] + torque_in[3]``
[N m] (unused inputs stay 0).  The output is recomputed from the inputs after every change (direct
feedthrough, declared in the model structure), so a master that propagates feedthrough after
setting inputs -- this project's does -- hands the sum on within the same communication point:
the junction adds no delay.  No state; it steps in no time.  (libcosim's Sum function does the
same inside the master; an FMU keeps the SSP files standard.)
"""

from __future__ import annotations

from .slave import SafeSlave
from .variables import INPUT, OUTPUT, Var, real

INPUTS = 3


class JunctionSlave(SafeSlave):
    description = "Shaft junction (fmu-gearbox): the sum of the torques of the ports one shaft feeds"

    def declare(self) -> list[Var]:
        ins = [real(f"torque_in[{i}]", INPUT, f"torque of port {i} on the shaft (0 if unused)", "N.m")
               for i in range(1, INPUTS + 1)]
        total = Var("torque", "Real", OUTPUT, "sum of torque_in[1..3]: the torque on the shaft", "N.m", 0.0,
                    depends_on=tuple(v.name for v in ins))
        return ins + [total]

    def setup(self) -> None:
        self.publish()

    def publish(self) -> None:
        # refreshed after every input change, so the sum is that of the inputs as they are now
        v = self.values
        v["torque"] = v["torque_in[1]"] + v["torque_in[2]"] + v["torque_in[3]"]

    def step(self, t: float, h: float) -> None:
        pass
