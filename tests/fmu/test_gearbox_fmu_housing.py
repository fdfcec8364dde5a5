"""The PlanetaryGearbox FMU on a flexible housing (`build --housing FILE.npz`, docs/housing.md):
the housing's coupled modes in the FMU's gear-set text, through fmpy from the .fmu alone.

Truths: the Python Simulator with ``SimulationOptions(housing=...)`` on the same C model and the
same gear-set text (so the two agree to round-off at every communication point, the same internal
step); the rigid-housing FMU, which must differ from it by far more than that (the housing is
soft enough to matter: the test can fail); the housing's modal damping parameter against the
Simulator's ``housing_damping_ratio``; and the refusals the Simulator makes (3-D with the elastic
ring, a missing or malformed file: exit 2 naming it; the 3-D FMU on the housing is
tests/fmu/test_gearbox_fmu3d_housing.py; the elastic ring on the housing is built and tested in
tests/physics/test_elastic_ring_housing_fmu.py)."""

from __future__ import annotations

import numpy as np
import pytest

from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.fmu.gearbox import HOUSING_DAMPING, fmu_spec, start_outputs
from fmu_gearbox.physics.dynamics import ShaftBoundary, SimulationOptions, Simulator
from fmu_gearbox.physics.dynamics.housing_data import time_modes
from fmu_gearbox.physics.dynamics.simulator import Inputs
from fmu_gearbox.physics.params import load_gearset
from fmu_gearbox.physics.superelement import SuperElement, save_superelement

from ..physics.cli_helpers import run as run_cli
from .isolated import run_isolated

PRESET = "guo2014-pg-b"
T_CARRIER = 300.0
SPEED_RPM = 500.0
STEP_S = 2e-4
STOP_S = 4e-3
DAMPING = 0.15          # the FMU parameter's second value (default 0.02)


def hand_housing() -> SuperElement:
    """Five coordinates, fully coupled (a random SPD stiffness: held to its frame), carrying the
    ring's seat (x, y, θ) and the sun's (x, y); 340-1830 Hz, soft against guo2014-pg-b's ring
    bearing (2.7e8 N/m)."""
    rng = np.random.default_rng(2)
    B = rng.normal(size=(5, 5))
    K = (B @ B.T + 5 * np.eye(5)) * 3e7
    K[2, :] *= 0.1
    K[:, 2] *= 0.1                      # the θ coordinate: N m/rad on a smaller inertia
    return SuperElement(np.diag([6.0, 6.0, 0.4, 2.0, 2.0]), K, {"ring": (0, 1, 2), "sun": (3, 4, -1)},
                        description="hand-made five-coordinate housing")


@pytest.fixture(scope="module")
def housing_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("housing") / "hand_housing.npz"
    save_superelement(path, hand_housing())
    return path


@pytest.fixture(scope="module")
def fmus(fmu_store, housing_file):
    # one build, what build_gearbox(PRESET, out, housing=...) makes, compiled once per run
    # (tests/fmu_store.py; test_gearbox_fmu_housing_outputs.py uses it too): the rigid-housing FMU
    # is the rigid Simulator to round-off (tests/fmu/test_gearbox_fmu.py), and its variables are fmu_spec's
    return {"housing": fmu_store.get(fmu_spec(PRESET, housing=housing_file))}


def _n():
    return load_gearset(PRESET).planets


def _names(n):
    return [f"{mesh}[{i}].force" for mesh in ("sun_planet", "ring_planet") for i in range(1, n + 1)]


def _start_values():
    z = load_gearset(PRESET).teeth
    t_sun = T_CARRIER * z["sun"] / (z["sun"] + z["ring"])   # ring held
    return {"nominal.speed_rpm": SPEED_RPM, "nominal.output_torque_Nm": T_CARRIER, "sun.torque_in": t_sun,
            "carrier.torque_in": -T_CARRIER}


def _simulator_series(housing, damping=None):
    """The Simulator's mesh forces at the FMU's communication points (t = 0 included)."""
    extra = {} if housing is None else {"housing": housing,
                                        **({} if damping is None else {"housing_damping_ratio": damping})}
    sim = Simulator(load_gearset(PRESET), SimulationOptions(
        input_member="sun", speed_rpm=SPEED_RPM, output_torque_Nm=T_CARRIER, fixed_member="ring",
        boundaries={"sun": ShaftBoundary("torque"), "carrier": ShaftBoundary("torque"),
                    "ring": ShaftBoundary("held")}, **extra), record=False)
    v = _start_values()
    inputs = Inputs(torque_Nm={"sun": v["sun.torque_in"], "carrier": v["carrier.torque_in"]})
    rows = []
    for k in range(round(STOP_S / STEP_S) + 1):
        out = sim.outputs() if k == 0 else sim.advance(STEP_S, inputs)
        rows.append(np.r_[out["f_sun"], out["f_ring"]])
    return np.array(rows)


# two runs of the lone .fmu in one isolated child: the default damping, then the parameter set
RUNS = """
from fmpy import simulate_fmu
result = []
for extra in job["runs"]:
    kwargs = dict(job["simulate"])
    kwargs["start_values"] = {**kwargs["start_values"], **extra}
    res = simulate_fmu(fmu, **kwargs)
    result.append({name: res[name].tolist() for name in res.dtype.names})
"""


PORT_OUTPUTS = ["sun.angle", "ring.torque"]


@pytest.fixture(scope="module")
def fmu_runs(fmus, tmp_path_factory):
    """The lone housing FMU's mesh forces at every communication point, default damping and
    DAMPING, and its port outputs (the default run's)."""
    names = _names(_n())
    simulate = {"stop_time": STOP_S, "output_interval": STEP_S, "start_values": _start_values(),
                "output": names + PORT_OUTPUTS}
    results = run_isolated(fmus["housing"], tmp_path_factory.mktemp("runs"), RUNS, simulate=simulate,
                           runs=[{}, {HOUSING_DAMPING: DAMPING}])
    forces = [np.array([res[name] for name in names]).T for res in results]
    return {"default": forces[0], "damped": forces[1], "ports": {k: results[0][k] for k in PORT_OUTPUTS}}


def test_the_fmu_names_its_housing_and_adds_the_damping_parameter(fmus, housing_file):
    assert fmus["housing"].name == "PlanetaryGearbox_guo2014_pg_b_housing.fmu"
    assert list(validate_fmu(str(fmus["housing"]))) == []
    md = read_model_description(str(fmus["housing"]))
    modes = time_modes(hand_housing())
    assert "hand_housing.npz" in md.description and "hand-made five-coordinate housing" in md.description
    assert f"{modes.n_modes} coupled modes" in md.description and modes.n_modes == 5
    ours = {v.name: v for v in md.modelVariables}
    planar = fmu_spec(PRESET).variables
    for k, v in enumerate(planar):   # every planar variable as it was (value references in declaration order)
        e = ours[v.name]
        assert (e.valueReference, e.causality, e.unit or None) == (k, v.causality, v.unit or None), v.name
    # then the housing's: its parameter, its seats' motion and modal coordinates
    # (test_gearbox_fmu_housing_outputs.py holds those)
    added = set(ours) - {v.name for v in planar}
    assert HOUSING_DAMPING in added and all(a.startswith("housing.") for a in added)
    assert float(ours[HOUSING_DAMPING].start) == 0.02


def test_the_fmu_alone_matches_the_simulator_on_the_housing_and_not_the_rigid_one(fmu_runs):
    default, damped = fmu_runs["default"], fmu_runs["damped"]
    ours = _simulator_series(hand_housing())
    ours_damped = _simulator_series(hand_housing(), DAMPING)
    rigid = _simulator_series(None)
    scale = np.max(np.abs(ours))
    assert default.shape == ours.shape and scale > 100.0           # N: the meshes carry the load
    # the same text, the same step: round-off (measured 5e-8 N of 181 N)
    np.testing.assert_allclose(default, ours, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(damped, ours_damped, rtol=0, atol=1e-9 * scale)
    # the housing is not the rigid one, nor is its damping ignored (each far beyond the tolerance)
    assert np.max(np.abs(rigid - default)) > 1e5 * 1e-9 * scale
    assert np.max(np.abs(damped - default)) > 1e3 * 1e-9 * scale


def test_start_outputs_take_the_housing(fmu_runs, housing_file):
    """The systems' pre-stretch (start_outputs: the Simulator standing in for an FMU instance) of a
    housing FMU is what the FMU reports at t = 0; the rigid housing's start is another (the ring's
    seat turns under its reaction torque, and the sun's static wind-up with it)."""
    fmu = {k: v[0] for k, v in fmu_runs["ports"].items()}
    ours = start_outputs(PRESET, {**_start_values(), HOUSING_DAMPING: DAMPING}, PORT_OUTPUTS, housing=housing_file)
    rigid = start_outputs(PRESET, _start_values(), PORT_OUTPUTS)
    for k in PORT_OUTPUTS:
        assert ours[k] == pytest.approx(fmu[k], rel=1e-9, abs=1e-15), k
    assert abs(rigid["sun.angle"] - fmu["sun.angle"]) > 1e-3 * abs(fmu["sun.angle"])


def test_the_refusals_name_the_file_or_the_option(tmp_path, capsys, housing_file):
    base = ["build", "--preset", PRESET, "--out", str(tmp_path), "--no-validate"]
    code, out, err = run_cli(capsys, *base, "--housing", str(tmp_path / "missing.npz"))
    assert code == 2 and "missing.npz" in err and "Traceback" not in err
    bad = tmp_path / "bad.npz"
    np.savez(bad, mass=np.eye(3), stiffness=np.eye(2), seat_names=np.array(["ring"]), seat_dofs=np.array([[0, 1, 2]]))
    code, out, err = run_cli(capsys, *base, "--housing", str(bad))
    assert code == 2 and "bad.npz" in err and "stiffness" in err
    # (--3d with the housing builds: tests/fmu/test_gearbox_fmu3d_housing.py; with the elastic ring too,
    # tests/fmu/test_gearbox_fmu3d_elastic_ring_housing.py, also on a ring seat that tilts: the
    # Simulator's tests/physics/test_ring_seat_3d.py)
    code, out, err = run_cli(capsys, "build", "--fmu", "Motor", "--housing", str(housing_file))
    assert code == 2 and "--housing applies to a gear set" in err
    assert not list(tmp_path.glob("*.fmu"))
    with pytest.raises(ParameterError, match="housing: a SuperElement or the path"):
        fmu_spec(PRESET, housing=3)
