"""A run function without FMUs for the sweep machinery's tests (injected as run_fn).

The job's sets steer it: ``x.value`` gives the metrics (lsc.overall = 1 + value / 1000,
lsc.sun_planet = [1 + value / 1000, 1, 1]); ``x.mode`` = "raise" (RuntimeError), "user"
(ParameterError), "crash" (RunFailure crashed), "flaky" (fails on the first attempt only).  Every
call is appended to the file ``x.calls`` (a path) when set, so a test can count the runs."""

from __future__ import annotations

from pathlib import Path

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.sweep.child import RunFailure


def fake_run(job: dict) -> dict:
    sets = job["sets"]
    value = float(sets.get("x.value", 0.0))
    calls = sets.get("x.calls")
    n_before = 0
    if calls:
        path = Path(calls)
        n_before = sum(1 for line in path.read_text().splitlines() if line == job["run_id"]) if path.exists() else 0
        with open(path, "a") as f:
            f.write(job["run_id"] + "\n")
    mode = sets.get("x.mode", "ok")
    if mode == "raise":
        raise RuntimeError(f"fake failure at value {value}")
    if mode == "user":
        raise ParameterError(f"x.value: fake user error at {value}")
    if mode == "crash":
        raise RunFailure("crashed", "native crash: the run's process died of SIGSEGV (signal 11)")
    if mode == "flaky" and n_before == 0:
        raise RuntimeError("flaky: first attempt fails")
    return {"lsc": {"overall": 1.0 + value / 1000.0, "sun_planet": [1.0 + value / 1000.0, 1.0, 1.0]},
            "run": {"wall_time_s": 0.001, "steps": 10, "stop_time_s": job.get("stop_time_s")}}
