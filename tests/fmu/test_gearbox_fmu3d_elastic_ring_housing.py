"""The 3-D gearbox FMU with the elastic ring on a flexible housing (`build --3d --housing FILE --set
ring.model=elastic`, PlanetaryGearbox_NAME_3d_elastic_ring_housing; docs/elastic-ring.md "On a
flexible housing"), through fmpy from the .fmu alone.

Truths: the Python Simulator with ``SimulationOptions(three_d=True, housing=...)`` on the same C model
and the same gear-set text (the two agree to round-off at every communication point: mesh forces, the
ring's deflections from the record's ring block, the out-of-plane coordinates, the seats' motion and
the housing's modal coordinates from the state's last coordinates, after the ring's modes -- a wrong
offset reads another quantity, not a near miss); the variable table is the 3-D elastic-ring FMU's and
the housing FMU's together; the 3-D elastic ring on rigid ground differs from it by far more than the
tolerance (the comparison can fail).  One build, cached by tests/fmu_store.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description

from fmu_gearbox.fmu.gearbox import HOUSING_DAMPING, fmu_spec
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.superelement import save_superelement

from .held_ring import held_ring_simulator, held_ring_start_values
from .isolated import simulate_isolated
from .series_match import assert_series_match
from .test_gearbox_fmu_housing import hand_housing

PRESET = "guo2014-pg-b"
# on 6 bolts (their housing ends on the ring's seat), 4 nodal diameters: a small state
ELASTIC = {"ring.model": "elastic", "elastic_ring.nodal_diameters": 4, "elastic_ring.supports": 6}
T_CARRIER = 300.0
SPEED_RPM = 500.0
STEP_S = 2e-4
STOP_S = 2e-3


@pytest.fixture(scope="module")
def housing_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("ring_housing3d") / "hand_housing.npz"
    save_superelement(path, hand_housing())
    return path


@pytest.fixture(scope="module")
def fmu(fmu_store, housing_file):
    return fmu_store.get(fmu_spec(PRESET, ELASTIC, three_d=True, housing=housing_file))


def _start_values():
    return held_ring_start_values(PRESET, SPEED_RPM, T_CARRIER)


def _outputs(n):
    return {"mesh": [f"{m}[{i}].force" for m in ("sun_planet", "ring_planet") for i in range(1, n + 1)],
            "ring": [f"ring.{w}_deflection[{i}]" for w in ("radial", "tangential") for i in range(1, n + 1)],
            "3-D": ["sun.tilt_2", "planet[1].z"],
            "seats": [f"housing.seat.{m}.{a}" for m in ("ring", "sun") for a in ("x", "y", "theta")][:-1],
            "modal": [f"housing.modal_coordinate[{k}]" for k in range(1, 6)]}


def _simulator_series(housing):
    sim, inputs = held_ring_simulator(load_gearset(PRESET, ELASTIC), _start_values(), housing=housing)
    rows = {k: [] for k in _outputs(3)}
    for k in range(round(STOP_S / STEP_S) + 1):
        out = sim.outputs() if k == 0 else sim.advance(STEP_S, inputs)
        rows["mesh"].append(np.r_[out["f_sun"], out["f_ring"]])
        rows["ring"].append(np.r_[out["ring_radial_deflection_m"], out["ring_tangential_deflection_m"]])
        oop = out["out_of_plane_q"]
        rows["3-D"].append(np.r_[oop[3 * 2 + 2], oop[3 * 3]])
        if housing is not None:
            s = out["housing_seat_motion"]
            rows["seats"].append(np.r_[s["ring"], s["sun"][:2]])
            rows["modal"].append(np.asarray(out["housing_modal_q"]))
    return {k: np.array(r) for k, r in rows.items() if r}


def test_the_variables_are_the_3d_elastic_ring_fmus_and_the_housing_fmus(fmu, housing_file):
    assert fmu.name == "PlanetaryGearbox_guo2014_pg_b_3d_elastic_ring_housing.fmu"
    md = read_model_description(str(fmu))
    assert "(3-D model, elastic ring) on a flexible housing (hand_housing.npz" in md.description
    both = {v.name: v for v in md.modelVariables}
    ring3d = fmu_spec(PRESET, ELASTIC, three_d=True).variables
    housing = fmu_spec(PRESET, housing=housing_file).variables
    assert set(both) == {v.name for v in ring3d} | {v.name for v in housing}
    for vr, v in enumerate(ring3d):    # the 3-D elastic ring's variables first, at their references
        assert (both[v.name].valueReference, both[v.name].causality) == (vr, v.causality), v.name
    assert {HOUSING_DAMPING, "ring.modal_damping_ratio", "housing.seat.ring.theta"} <= set(both)


def test_the_fmu_alone_matches_the_3d_simulator_with_the_elastic_ring_on_the_housing(fmu, tmp_path):
    names = _outputs(load_gearset(PRESET).planets)
    res = simulate_isolated(fmu, tmp_path, stop_time=STOP_S, output_interval=STEP_S, start_values=_start_values(),
                            output=[x for group in names.values() for x in group])
    ours = _simulator_series(hand_housing())
    ground = _simulator_series(None)
    # the FMU and the Simulator differ by ~1e-10 of the mesh forces (their starts); the two out-of-plane
    # values (no helix: sun tilt ~1e-28 rad, planet z ~1e-37 m) are round-off the planar motion drives,
    # so they differ by more of their own size: 2.2e-10 when each call restarted at the true
    # velocities, 2.6e-9 since calls resume the step sequence (gm_kernel.c tail_mark) -- held to 1e-8;
    # the housing is not ground (far beyond the tolerance)
    assert_series_match(res, names, ours, ground, tolerance=lambda g: 1e-8 if g == "3-D" else 1e-9)