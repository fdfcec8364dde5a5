"""The static start's refusal names the speed when the centripetal loads take part in the deflection
(gm_model.c load_text): a planet's m_p r_c w_c^2 above 1 % of the torque's tangential share of a planet,
T_out / (N r_c).  At 1e12 rpm the speed, not the 200 N m, deflects the meshes; at the rated speed a load
of 1e7 N m is the torque's alone (peng2022-loop: 3.5 kN centripetal on a planet at 4000 rpm input against
some 3e7 N of the torque's share)."""

from __future__ import annotations

import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.params import load_gearset


def _refusal(speed_rpm, torque_Nm):
    with pytest.raises(ParameterError) as info:
        Simulator(load_gearset("peng2022-loop"), SimulationOptions(speed_rpm=speed_rpm, output_torque_Nm=torque_Nm),
                  record=False)
    return str(info.value)


def test_an_absurd_speed_is_named_with_the_torque():
    assert "check the load (output torque 200 N m at 1e+12 rpm) and the mesh stiffness" in _refusal(1e12, 200.0)


def test_a_torque_alone_is_named_alone():
    text = _refusal(4000.0, 1e7)
    assert "check the load (output torque 1e+07 N m) and the mesh stiffness" in text and "rpm)" not in text
