"""fmu-gearbox: planetary gear-set dynamics, packaged as FMI 2.0 (and 3.0) co-simulation units.

The public Python API is this flat namespace (``docs/api.md`` has a runnable example per task and
says which unit each entry point takes: seconds throughout, except the master's own protocol):

    import fmu_gearbox as fg
    gs = fg.load_gearset("peng2022-loop")             # a preset name, a TOML file or a dict
    op = fg.operating_point(gs, "sun", 4000.0, output_torque_Nm=2800.0)
    sim = fg.Simulator(gs, fg.SimulationOptions(input_member="sun", speed_rpm=4000, output_torque_Nm=2800))
    sim.advance(0.02)                                 # seconds
    table = sim.result().to_arrow()                   # the recorded arrays, units in the metadata

Every name is imported on first use, so ``import fmu_gearbox`` stays cheap and the physics layer
never pulls in FMI, co-simulation or logging libraries.

The packages are layers; each imports only the layers below it, "|" separates siblings that do
not import each other (tests/test_layering.py holds this; docs/architecture.md says what each is):

    cli                   one module per command
    sweep | validation    Dask sweeps over runs | the seeds' claims over the Simulator
    systems               the shipped systems as data, one run of a system
    review                read-only analysis of run logs
    runlog                the MCAP logger, an observer of the master
    fmu | cosim           building our FMUs | running any FMUs as black boxes
    physics               gear sets, kinematics, modal analysis, the Simulator (numpy, scipy, the C model)
    outputs               output paths, checked before anything runs
    errors | interrupts   the error taxonomy and its message helpers | Ctrl-C and SIGTERM

``validation.published`` (the seeds' set-ups as data) is a leaf that imports nothing of the package.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# public name -> (module, attribute): the one list the namespace, __all__ and docs/api.md share
_PUBLIC = {
    # errors
    "GearboxError": ("fmu_gearbox.errors", "GearboxError"),
    "ParameterError": ("fmu_gearbox.errors", "ParameterError"),
    "ModelError": ("fmu_gearbox.errors", "ModelError"),
    "SimulationError": ("fmu_gearbox.errors", "SimulationError"),
    # gear sets, kinematics, modal analysis
    "load_gearset": ("fmu_gearbox.physics.params", "load_gearset"),
    "preset_names": ("fmu_gearbox.physics.params", "preset_names"),
    "GearSet": ("fmu_gearbox.physics.gearset", "GearSet"),
    "operating_point": ("fmu_gearbox.physics.kinematics", "operating_point"),
    "build_model": ("fmu_gearbox.physics.model", "build_model"),
    "modes": ("fmu_gearbox.physics.modal", "modes"),
    "campbell": ("fmu_gearbox.physics.modal", "campbell"),
    "campbell3d": ("fmu_gearbox.physics.modal3d", "campbell3d"),
    # a flexible housing under the lumped model: a Craig–Bampton super-element (docs/housing.md)
    "SuperElement": ("fmu_gearbox.physics.superelement", "SuperElement"),
    "load_superelement": ("fmu_gearbox.physics.superelement", "load_superelement"),
    "craig_bampton": ("fmu_gearbox.physics.superelement", "craig_bampton"),
    "build_housing_model": ("fmu_gearbox.physics.superelement", "build_housing_model"),
    "housing_modes": ("fmu_gearbox.physics.superelement", "housing_modes"),
    # the time-domain model without any FMI
    "Simulator": ("fmu_gearbox.physics.dynamics", "Simulator"),
    "SimulationOptions": ("fmu_gearbox.physics.dynamics", "SimulationOptions"),
    "ShaftBoundary": ("fmu_gearbox.physics.dynamics", "ShaftBoundary"),
    "Inputs": ("fmu_gearbox.physics.dynamics", "Inputs"),
    "RunResult": ("fmu_gearbox.physics.dynamics.results", "RunResult"),
    "maneuver_inputs": ("fmu_gearbox.physics.dynamics", "maneuver_inputs"),
    "LoopManeuver": ("fmu_gearbox.physics.maneuver", "LoopManeuver"),
    # periodic steady state: harmonic balance, continuation, Floquet stability
    "steady_state": ("fmu_gearbox.physics.steady", "steady_state"),
    "frequency_response": ("fmu_gearbox.physics.steady", "frequency_response"),
    "parameter_response": ("fmu_gearbox.physics.steady", "parameter_response"),
    "time_domain_response": ("fmu_gearbox.physics.steady", "time_domain_response"),
    "perturbation_growth": ("fmu_gearbox.physics.steady", "perturbation_growth"),
    "switch_branch": ("fmu_gearbox.physics.steady", "switch_branch"),
    "SteadyOptions": ("fmu_gearbox.physics.steady", "SteadyOptions"),
    "SteadyState": ("fmu_gearbox.physics.steady", "SteadyState"),
    "FrequencyResponse": ("fmu_gearbox.physics.steady", "FrequencyResponse"),
    # FMUs
    "build_gearbox": ("fmu_gearbox.fmu.build", "build_gearbox"),
    # co-simulation
    "run_system": ("fmu_gearbox.systems.run", "run_system"),
    "Master": ("fmu_gearbox.cosim.master", "Master"),
    "TimeSeriesObserver": ("fmu_gearbox.cosim.master", "TimeSeriesObserver"),
    "read_ssd": ("fmu_gearbox.cosim.ssp", "read_ssd"),
    # run logs
    "RunLog": ("fmu_gearbox.review.reader", "RunLog"),
    "summarize_file": ("fmu_gearbox.review.summary", "summarize_file"),
    # sweeps
    "load_spec": ("fmu_gearbox.sweep.spec", "load_spec"),
    "parse_spec": ("fmu_gearbox.sweep.spec", "parse_spec"),
    "run_sweep": ("fmu_gearbox.sweep.runner", "run_sweep"),
}

__all__ = sorted(_PUBLIC) + ["__version__"]


def __getattr__(name: str):
    try:
        module, attribute = _PUBLIC[name]
    except KeyError:
        raise AttributeError(f"module 'fmu_gearbox' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value          # the next lookup is a plain attribute
    return value


def __dir__():
    return __all__
