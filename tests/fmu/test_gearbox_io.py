"""The gearbox FMU's compiled output gather (fmu/gearbox_io.py) against its numpy twin
(GearboxSlave.publish_reference), on the slave class itself (no FMU, no host)."""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.fmu.gearbox import GearboxSlave
from fmu_gearbox.physics.params import resolve_source


def _slave(tmp_path, preset, params):
    path, _ = resolve_source(preset)
    (tmp_path / "gearset.toml").write_text(path.read_text())
    slave = GearboxSlave(instance_name="io", resources=str(tmp_path))
    for key, value in params.items():
        slave.values[key] = value
    slave.setup()
    slave.ready = True
    return slave


def _both(slave):
    slave.publish()
    fast = slave.bridge_reals.copy(), slave.bridge_integers.copy()
    slave.bridge_reals[:] = np.nan   # every output must be written again, not left over
    slave.bridge_integers[:] = -7
    constant = slave.vr["mesh_frequency"]   # written once by setup()
    for vr, kind in enumerate(slave.bridge_real_kinds):
        if kind != 2 or vr == constant:
            slave.bridge_reals[vr] = fast[0][vr]
    for vr, kind in enumerate(slave.bridge_integer_kinds):
        if kind != 2:
            slave.bridge_integers[vr] = fast[1][vr]
    slave.publish_reference()
    return fast, (slave.bridge_reals.copy(), slave.bridge_integers.copy())


@pytest.mark.parametrize("preset, params", [
    # loaded, torque ports (the applied torque is echoed), gravity
    ("peng2022-loop", {"nominal.speed_rpm": 4000.0, "nominal.output_torque_Nm": 2800.0, "sun.torque_in": 680.0,
                       "carrier.torque_in": -2800.0, "gravity_y": -9.81}),
    # unloaded: flanks separate in the backlash (contact states 0), a speed port
    ("guo2014-pg-b", {"nominal.speed_rpm": 200.0, "sun.causality": "speed", "sun.speed_in": 20.0,
                      "gravity_y": -9.81}),
])
def test_compiled_publish_equals_the_numpy_twin_bit_for_bit(tmp_path, preset, params):
    slave = _slave(tmp_path, preset, params)
    contacts_seen = set()
    for k in range(40):           # across several mesh cycles, so the cycle LSC is defined
        assert slave.load_inputs() == []
        slave.step(0.0, slave.sim.mesh_period_s / 3)
        (r1, i1), (r2, i2) = _both(slave)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(i1, i2)
        contacts_seen.update(i1[slave._contact_vrs].tolist())
    assert np.all(np.isfinite(r1[slave._lsc_vrs]))
    assert slave.values["lsc_cycle"] >= 1.0
    assert contacts_seen <= {0, 1, 2, 3}


def test_a_non_finite_input_is_named_and_nothing_is_loaded(tmp_path):
    slave = _slave(tmp_path, "peng2022-loop", {"sun.torque_in": 680.0})
    before = slave._U.copy()
    slave.values["gravity_z"] = float("inf")
    slave.values["sun.torque_in"] = 1.0
    assert slave.load_inputs() == ["gravity_z"]
    np.testing.assert_array_equal(slave._U, before)
