"""A continuation in a gear-set key near the key's bound: a value out of bounds that the caller gave is
a bad input (ParameterError, exit 2) before any work; a trial value the continuation's predictor puts
out of bounds is a step too long, not an error (keyed.py)."""

from __future__ import annotations

import pytest

from fmu_gearbox.cli.main import main
from fmu_gearbox.errors import ParameterError, SimulationError
from fmu_gearbox.physics.dynamics.options import SimulationOptions
from fmu_gearbox.physics.dynamics.simulator import Simulator
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.steady.api import parameter_response
from fmu_gearbox.physics.steady.keyed import KeyedGearSystem

KEY = "mesh.ring_planet.backlash_um"


def _build(p):
    gs = load_gearset("guo2014-pg-b", {KEY: p}, argument="gearset")
    return Simulator(gs, SimulationOptions(input_member="carrier", speed_rpm=300.0, output_torque_Nm=5000.0),
                     record=False)


def test_a_trial_value_out_of_the_keys_bounds_is_a_failed_step_not_an_error():
    keyed = KeyedGearSystem(_build, 10.0, KEY)
    with pytest.raises(SimulationError, match=r"backlash_um = -0\.04 is not a valid value .*must be >= 0"):
        keyed.at(-0.04)
    keyed.at(5.0)       # and the system goes on


def test_a_first_value_out_of_bounds_is_the_callers_error():
    with pytest.raises(ParameterError, match="backlash_um: must be >= 0"):
        KeyedGearSystem(_build, -1.0, KEY)


@pytest.mark.parametrize("values", [(10.0, -1.0), [10.0, 5.0, -1.0]])
def test_values_out_of_bounds_are_refused_before_any_work(values):
    method = "arclength" if isinstance(values, tuple) else "sweep"
    with pytest.raises(ParameterError, match="backlash_um: must be >= 0, got -1"):
        parameter_response("guo2014-pg-b", KEY, values, 300.0, 5000.0, input_member="carrier", method=method)


def test_the_command_names_the_value_and_exits_2(capsys):
    code = main(["steady", "guo2014-pg-b", "--input", "carrier", "--output-torque-Nm", "5000", "--speed-rpm", "300",
                 "--vary", f"{KEY}=10:-1:5"])
    err = capsys.readouterr().err
    assert code == 2
    assert "backlash_um: must be >= 0, got -1" in err and "Traceback" not in err
