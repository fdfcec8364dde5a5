"""Sweep throughput (`make bench`): 1 vs 2 LocalCluster workers, and the overhead per run.

1. Speedup: the same 20-run sweep of systems/helicopter_loop (loop rate 0.5 ... 10 rad/s,
   0.02 s simulated, each worker's runs in its run process) with 1 worker and with 2 workers; wall
   time of ``run_sweep`` from submit to the last row written (cluster start included).
   Target: >= 1.8 x on 2 cores.
2. Scheduling overhead per run: 200 runs of a trivial run function (returns a fixed summary at
   once) through the whole machinery -- job, Dask task on a 1-worker LocalCluster, metric
   lookup, row appended to the Parquet table -- wall time / runs.  Target: < 50 ms.
3. Process cost: starting a run process (``python -m fmu_gearbox.sweep.child --serve``) with a
   job that fails at once (test hook "raise"), paid once per worker; and such a job in a warm
   run process, paid by every run.
4. The machine's own ceiling: a pure-Python CPU loop in 1 and in 2 processes at once (on a
   shared or SMT host 2 "cores" are not 2 x one core).

Writes benchmarks/results/sweep.json.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "sweep.json"
RUNS = 20
TRIVIAL_RUNS = 200


def trivial_run(job: dict) -> dict:
    return {"lsc": {"overall": 1.0}, "run": {"steps": 1}}


def _spec(grid: dict, tmp: Path, name: str, stop: float = 0.02):
    from fmu_gearbox.sweep.spec import parse_spec
    doc = {"name": name, "system": str(ROOT / "systems" / "helicopter_loop"), "stop_time_s": stop,
           "metrics": ["run.steps"], "fixed": {"maneuver.entry_s": 0.0}, "grid": grid,
           "signals": {"lsc": {"variable": "gearbox.lsc_cycle", "stat": "max", "after_s": 0.0}},
           "run": {"retries": 0}}
    return parse_spec(doc, name, tmp)


def speedup(tmp: Path) -> dict:
    from fmu_gearbox.sweep.runner import run_sweep

    spec = _spec({"maneuver.rate_rad_s": [0.5 * (i + 1) for i in range(RUNS)]}, tmp, "bench")
    out = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        res = run_sweep(spec, tmp / f"w{workers}", workers=workers, progress=False, plot=False, overwrite=True)
        wall = time.perf_counter() - t0
        assert not res.failed, [r["error"] for r in res.failed]
        out[workers] = {"wall_s": wall, "per_run_s": wall / RUNS,
                        "mean_task_s": sum(r["task_s"] for r in res.rows) / RUNS}
        print(f"  {RUNS} runs, {workers} worker(s): {wall:.1f} s ({wall / RUNS:.2f} s per run, "
              f"task {out[workers]['mean_task_s']:.2f} s)", flush=True)
    return {"runs": RUNS, "stop_time_s": 0.02, "workers_1": out[1], "workers_2": out[2],
            "speedup": out[1]["wall_s"] / out[2]["wall_s"]}


def overhead(tmp: Path) -> dict:
    from fmu_gearbox.sweep.runner import run_sweep
    from fmu_gearbox.sweep.spec import parse_spec

    spec = parse_spec({"name": "trivial", "system": ".", "metrics": ["lsc.overall"],
                       "grid": {"x.value": [float(i) for i in range(TRIVIAL_RUNS)]}}, "trivial", tmp)
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.submit(trivial_run, {}).result()           # a warm worker: cluster start is not per run
        t0 = time.perf_counter()
        res = run_sweep(spec, tmp / "trivial", run_fn=trivial_run, client=client, progress=False, plot=False)
        wall = time.perf_counter() - t0
    assert len(res.rows) == TRIVIAL_RUNS and not res.failed
    print(f"  {TRIVIAL_RUNS} trivial runs, 1 worker: {wall:.2f} s, {1e3 * wall / TRIVIAL_RUNS:.1f} ms per run", flush=True)
    return {"runs": TRIVIAL_RUNS, "wall_s": wall, "per_run_ms": 1e3 * wall / TRIVIAL_RUNS}


def child_start(tmp: Path, n: int = 5) -> dict:
    """A job that fails at once (test hook "raise") in a new run process, and in a warm one."""
    from fmu_gearbox.sweep.child import TEST_HOOK_ENV, RunProcess

    os.environ[TEST_HOOK_ENV] = json.dumps({"match": {"x.never": 1}, "how": "raise"})
    cold, warm = [], []
    try:
        for _ in range(n):
            t0 = time.perf_counter()
            proc = RunProcess()
            proc.run({"system": str(ROOT / "systems" / "helicopter_loop"), "sets": {"x.never": 1}})
            cold.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            proc.run({"system": str(ROOT / "systems" / "helicopter_loop"), "sets": {"x.never": 1}})
            warm.append(time.perf_counter() - t0)
            proc.close()
    finally:
        del os.environ[TEST_HOOK_ENV]
    print(f"  run process: start + first job {1e3 * min(cold):.0f} ms, a job in a warm one {1e3 * min(warm):.1f} ms "
          f"(best of {n})", flush=True)
    return {"best_ms": 1e3 * min(cold), "all_ms": [1e3 * t for t in cold], "warm_job_ms": 1e3 * min(warm)}


BURN = "import time\nt=time.perf_counter()\nx=0\nfor i in range(20_000_000): x+=i\nprint(time.perf_counter()-t)"


def machine_ceiling() -> dict:
    one = float(subprocess.run([sys.executable, "-c", BURN], capture_output=True, text=True).stdout)
    procs = [subprocess.Popen([sys.executable, "-c", BURN], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    t0 = time.perf_counter()
    both = [float(p.communicate()[0]) for p in procs]
    wall = time.perf_counter() - t0
    ceiling = 2 * one / max(both)
    print(f"  CPU loop: 1 process {one:.2f} s; 2 at once {max(both):.2f} s each -> ceiling {ceiling:.2f} x", flush=True)
    return {"one_process_s": one, "two_processes_s": both, "two_wall_s": wall, "ceiling_speedup": ceiling}


def main() -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        tmp = Path(tmp)
        result = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                              "processor": platform.processor() or platform.machine()},
                  "date": time.strftime("%Y-%m-%d")}
        result["ceiling_before"] = machine_ceiling()
        result["overhead"] = overhead(tmp)
        result["child_start"] = child_start(tmp)
        result["speedup"] = speedup(tmp)
        result["ceiling_after"] = machine_ceiling()
    s = result["speedup"]["speedup"]
    print(f"  speedup 2 vs 1 workers: {s:.2f} x (target >= 1.8; machine ceiling "
          f"{result['ceiling_before']['ceiling_speedup']:.2f} / {result['ceiling_after']['ceiling_speedup']:.2f} x); "
          f"overhead {result['overhead']['per_run_ms']:.1f} ms per run (target < 50)")
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    main()
