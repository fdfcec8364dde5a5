"""A differential stage: the kinematically fixed member turning at a frame speed (seed 003's
row P2, whose ring turns with row P1's ring)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.dynamics import ShaftBoundary, SimulationOptions, Simulator

RPM = 2 * math.pi / 60


def _run(frame_rpm):
    sim = Simulator("eecs-row2", SimulationOptions(input_member="sun", speed_rpm=1325.3, output_torque_Nm=600.0,
                                                   frame_speed_rpm=frame_rpm))
    sim.run(20 * sim.mesh_period_s)
    return sim, sim.result(discard_s=5 * sim.mesh_period_s)


def test_a_turning_frame_adds_its_speed_to_every_member_and_keeps_the_loads():
    still, r0 = _run(0.0)
    turning, r1 = _run(-325.3)
    for member in ("sun", "ring", "carrier", "planet"):
        assert turning.kinematics.omega[member] == pytest.approx(still.kinematics.omega[member] - 325.3 * RPM)
    # Willis: sun 1000 rpm, ring -325.3 rpm -> carrier (27 * 1000 + 133 * (-325.3)) / 160
    assert turning.kinematics.omega["carrier"] / RPM == pytest.approx((27 * 1000 - 133 * 325.3) / 160)
    assert turning.mesh_period_s == still.mesh_period_s
    # the speeds hold (the ring's speed boundary turns at the frame speed)
    w = turning.outputs()
    assert w["ring.speed_rad_s"] == pytest.approx(-325.3 * RPM, rel=1e-6)
    assert w["carrier.speed_rad_s"] == pytest.approx(turning.kinematics.omega["carrier"], rel=1e-6)
    # the mesh loads are the fixed-frame ones: the torque ratio does not see the frame
    f0 = np.array(r0.summary()["mesh_force_N"]["sun_planet"]["mean"])
    f1 = np.array(r1.summary()["mesh_force_N"]["sun_planet"]["mean"])
    assert np.allclose(f1, f0, rtol=1e-6)
    assert f0 == pytest.approx([600.0 * 27 / 160 / turning.gearset.geometry.base_radius_m["sun"] / 4] * 4, rel=0.01)


def test_a_turning_frame_member_cannot_be_held():
    with pytest.raises(ParameterError, match="boundary.ring: the member turns at frame_speed_rpm = -300; it cannot be held"):
        Simulator("eecs-row2", SimulationOptions(input_member="sun", speed_rpm=1000.0, output_torque_Nm=600.0,
                                                 frame_speed_rpm=-300.0, boundaries={"ring": ShaftBoundary("held")}))
