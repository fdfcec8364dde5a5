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

# -- a ring seat in z and tilts (issue 25; docs/elastic-ring.md "The ring's seat in z and tilts") -------------

# the same bolts with their axial and tilting dampers (the recorded axial support force takes the seat's rate)
ELASTIC_DAMPED = {**ELASTIC, "elastic_ring.support_axial_damping_N_s_per_m": 2e3,
                  "elastic_ring.support_tilting_damping_Nm_s_per_rad": 2.0}


def seat3_housing():
    """hand_housing with three coordinates more, the ring seat's z, tilt_x, tilt_y (6 kg, 0.2 kg m^2 on
    2e9 N/m, 5e8 N m/rad), coupled to the seat's x, y, x by 0.1 of their springs' geometric mean, so that
    the spur set's in-plane load moves them and through the bolts the ring's z and tilts."""
    from fmu_gearbox.physics.superelement import SuperElement

    se = hand_housing()
    n = se.mass.shape[0]
    M, K = np.zeros((n + 3, n + 3)), np.zeros((n + 3, n + 3))
    M[:n, :n], K[:n, :n] = se.mass, se.stiffness
    M[n:, n:] = np.diag([6.0, 0.2, 0.2])
    K[n:, n:] = np.diag([2e9, 5e8, 5e8])
    for extra, seat in ((n, 0), (n + 1, 1), (n + 2, 0)):
        K[extra, seat] = K[seat, extra] = 0.1 * np.sqrt(K[seat, seat] * K[extra, extra])
    assert np.linalg.eigvalsh(K).min() > 0.0
    return SuperElement(M, K, se.seats, seats_out_of_plane={"ring": (n, n + 1, n + 2)},
                        description="hand-made housing, the ring's seat in z and tilts too")


@pytest.fixture(scope="module")
def seat3_fmu(fmu_store, tmp_path_factory):
    path = tmp_path_factory.mktemp("ring_seat3") / "seat3_housing.npz"
    save_superelement(path, seat3_housing())
    return fmu_store.get(fmu_spec(PRESET, ELASTIC_DAMPED, three_d=True, housing=path))


def _seat3_outputs(n, modes):
    return {"mesh": [f"{m}[{i}].force" for m in ("sun_planet", "ring_planet") for i in range(1, n + 1)],
            "ring z": ["ring.z"], "ring tilts": ["ring.tilt_1", "ring.tilt_2"],
            "ring axial": ["ring.axial_bearing_force"],
            "modal": [f"housing.modal_coordinate[{k}]" for k in range(1, modes + 1)]}


def _seat3_simulator_series(housing):
    sim, inputs = held_ring_simulator(load_gearset(PRESET, ELASTIC_DAMPED), _start_values(), housing=housing)
    rows = {k: [] for k in ("mesh", "ring z", "ring tilts", "ring axial", "modal")}
    for k in range(round(STOP_S / STEP_S) + 1):
        out = sim.outputs() if k == 0 else sim.advance(STEP_S, inputs)
        rows["mesh"].append(np.r_[out["f_sun"], out["f_ring"]])
        oop = out["out_of_plane_q"]
        rows["ring z"].append(oop[3:4])
        rows["ring tilts"].append(oop[4:6])
        rows["ring axial"].append(out["axial_support_force_N"][1:2])
        if housing is not None:
            rows["modal"].append(np.asarray(out["housing_modal_q"]))
    return {k: np.array(r) for k, r in rows.items() if r}, sim


def test_the_fmu_alone_matches_the_simulator_on_a_ring_seat_in_z_and_tilts(seat3_fmu, tmp_path):
    """The housing's ring seat in z and tilts (its three more coordinates coupled to the seat's x, y), the
    bolts damped in and out of the plane: the FMU's mesh forces, the ring's z, tilts and recorded axial
    support force and every housing modal coordinate equal the Simulator's at each communication point
    (1e-9 of each group's largest value, the tolerance of the test above); on the five-coordinate housing
    (seat without z, tilts) the ring's z, tilts and axial force differ from it far beyond that."""
    ours, sim = _seat3_simulator_series(seat3_housing())
    names = _seat3_outputs(load_gearset(PRESET).planets, sim.housing_modes.n_modes)
    res = simulate_isolated(seat3_fmu, tmp_path, stop_time=STOP_S, output_interval=STEP_S,
                            start_values=_start_values(), output=[x for group in names.values() for x in group])
    flat, _ = _seat3_simulator_series(hand_housing())
    # another housing: its modes are not these; the mesh forces move by only 1.6e-5 of theirs on the spur
    # set (a margin of 1.6 over the control's 1e-5), so the control is the ring's z, tilts and axial force
    # (the seat alone moves them: on the flat housing they stay at round-off)
    for group in ("modal", "mesh"):
        flat.pop(group)
    assert_series_match(res, names, ours, flat, tolerance=lambda g: 1e-9)
