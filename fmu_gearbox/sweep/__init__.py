"""Parameter sweeps and Monte-Carlo studies of co-simulation systems on dask.distributed.

``load_spec`` reads a sweep spec (TOML, format in :mod:`.spec` and docs/sweeps.md);
``run_sweep`` runs it on a LocalCluster or an existing scheduler, one child process per run,
appending each run's row to a CSV or Parquet table and finishing with a summary and plots.
Nothing here imports Dask or an FMU library until a sweep runs.
"""

from .spec import Point, SweepSpec, load_spec, parse_spec

__all__ = ["Point", "SweepSpec", "load_spec", "parse_spec", "run_sweep"]


def run_sweep(*args, **kwargs):
    from .runner import run_sweep as _run
    return _run(*args, **kwargs)


run_sweep.__doc__ = "See fmu_gearbox.sweep.runner.run_sweep."
