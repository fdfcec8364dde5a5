"""MCAP logging benchmarks (issues 6, 15) -> benchmarks/results/logging.json.

1. Overhead at the default rates: the same native helicopter_loop run (2 s simulated, 0.1 ms
   steps, the compiled Jacobi master in blocks) without a logger, with the McapLogger at its
   defaults (1 kHz interval channels and /tf, zstd level 1, its writer thread, 1 s flush timer),
   with the same logger unthreaded, and with only the master reading what the logger selects.
   Each run in a fresh process, the modes interleaved, best of REPEATS (and the median); the
   time is master.run() alone.  The same pair (no logger, default logger) at 10 s simulated
   separates what a run pays once (the file's head and tail, the set-up) from what each step
   costs.  What every process pays once -- importing the logging libraries and the physics the
   logger reads the gear set with, the package versions -- is measured apart (``import_s``).
   The overhead is the ratio of two runs of this one benchmark invocation.
2. What a step costs the logger (profiled inside the "on" runs): the master thread's time in
   on_start / on_block / on_stop per macro step, and the writer thread's CPU time per step
   (planning, taking the columns out, reducing into intervals, encoding, compressing, writing)
   -- the part the thread overlaps.
3. Writer throughput: the same logger driven by a minimal fake master in blocks (150 Real
   signals, 50 000 steps): logged values per second through reduce/encode/compress/write.
4. `review summary` of a 10 s run log of the peng2022-loop gearbox's real variable set (synthetic
   values through the logger; a 10 s co-simulation is not needed to time the reader).
"""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
REPEATS = 9       # fresh processes per mode: this machine's noise is +-2 %, the effects measured are a few %
SIMULATED_NS = 2_000_000_000
RUN = r"""
import json, sys, threading, time
t_import = time.perf_counter()
# once per process, before the clock: the logging libraries, the physics the logger reads the
# gear set with, the package versions it records
import mcap.writer, foxglove.messages, google.protobuf.descriptor_pb2, zstandard
import fmu_gearbox.physics.params, fmu_gearbox.physics.kinematics, fmu_gearbox.physics.gearset
from fmu_gearbox.runlog import McapLogger
from fmu_gearbox.runlog.logger import versions
versions()
from fmu_gearbox.cosim.master import Master
t_import = time.perf_counter() - t_import
mode, heli, out, stop_ns = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
m = Master.from_ssd(heli)
prof = {"main_s": 0.0, "writer_cpu_s": 0.0}
if mode in ("on", "unthreaded"):
    lg = McapLogger(out, run_info={"bench": "overhead"}, threaded=(mode == "on"))
    for name in ("on_start", "on_block", "on_step", "on_stop"):
        f = getattr(lg, name)
        def timed(*a, _f=f, **k):
            t0 = time.perf_counter(); r = _f(*a, **k); prof["main_s"] += time.perf_counter() - t0; return r
        setattr(lg, name, timed)
    handle = lg._handle
    def handle_timed(item):
        c0 = time.thread_time(); handle(item); prof["writer_cpu_s"] += time.thread_time() - c0
    lg._handle = handle_timed
    m.add_observer(lg)
if mode == "reads":   # the master reads what the logger selects, nothing is written
    class Reads:
        def select(self, master):
            return McapLogger(out, run_info={}).select(master)
        def on_start(self, master): pass
        def on_step(self, master, t_ns): pass
        def on_block(self, master, times_ns, rows): pass
        def on_stop(self, master): pass
    m.add_observer(Reads())
c0 = time.process_time(); t0 = time.perf_counter()
m.run(stop_ns)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({"import_s": t_import, "run_s": wall, "cpu_s": cpu, "steps": m.step_count, **prof}))
import os; sys.stdout.flush(); os._exit(0)
"""


def _runs(tmp: Path, modes, simulated_ns: int) -> dict:
    heli = ROOT / "systems" / "helicopter_loop"
    runs = {m: [] for m in modes}
    for k in range(REPEATS):
        for mode in modes:
            # a new file each time, as a run writes it (not the truncation of the last one)
            out = subprocess.run([sys.executable, "-c", RUN, mode, str(heli), str(tmp / f"{mode}-{simulated_ns}-{k}.mcap"),
                                  str(simulated_ns)], cwd=ROOT, capture_output=True, text=True, check=True)
            runs[mode].append(json.loads(out.stdout.strip().splitlines()[-1]))
    return runs


def overhead(tmp: Path) -> dict:
    modes = ("off", "reads", "on", "unthreaded")
    runs = _runs(tmp, modes, SIMULATED_NS)
    long_runs = _runs(tmp, ("off", "on"), 5 * SIMULATED_NS)
    best = {m: min(runs[m], key=lambda r: r["run_s"]) for m in modes}
    off, on = best["off"]["run_s"], best["on"]["run_s"]
    median = {m: statistics.median(r["run_s"] for r in runs[m]) for m in modes}
    long_off = min(r["run_s"] for r in long_runs["off"])
    long_on = min(r["run_s"] for r in long_runs["on"])
    # per step and once per run, from the two run lengths (the extra time is a + b n)
    n_short, n_long = best["on"]["steps"], long_runs["on"][0]["steps"]
    per_step = ((long_on - long_off) - (on - off)) / (n_long - n_short)
    once = (on - off) - per_step * n_short
    steps = best["on"]["steps"]
    size = (tmp / f"on-{SIMULATED_NS}-0.mcap").stat().st_size
    return {"simulated_s": SIMULATED_NS / 1e9, "steps": steps, "off_s": off, "on_s": on,
            "overhead": on / off - 1.0, "overhead_median": median["on"] / median["off"] - 1.0,
            "long_simulated_s": 5 * SIMULATED_NS / 1e9, "long_off_s": long_off, "long_on_s": long_on,
            "long_overhead": long_on / long_off - 1.0,
            "logger_us_per_step": 1e6 * per_step, "logger_ms_once_per_run": 1e3 * once,
            "long_all_runs_s": {m: [r["run_s"] for r in long_runs[m]] for m in ("off", "on")},
            "unthreaded_s": best["unthreaded"]["run_s"], "overhead_unthreaded": best["unthreaded"]["run_s"] / off - 1.0,
            "reads_only_s": best["reads"]["run_s"], "overhead_of_fmu_reads": best["reads"]["run_s"] / off - 1.0,
            "cpu_off_s": best["off"]["cpu_s"], "cpu_on_s": best["on"]["cpu_s"],
            "logger_main_thread_us_per_step": 1e6 * best["on"]["main_s"] / steps,
            "logger_writer_thread_cpu_us_per_step": 1e6 * best["on"]["writer_cpu_s"] / steps,
            "unthreaded_logger_us_per_step": 1e6 * best["unthreaded"]["main_s"] / steps,
            "run_us_per_step_without_logger": 1e6 * off / steps,
            "all_runs_s": {m: [r["run_s"] for r in runs[m]] for m in modes},
            "file_bytes": size, "file_bytes_per_simulated_s": size / (SIMULATED_NS / 1e9),
            "target": "<= 0.10", "import_s": min(r["import_s"] for r in runs["on"])}


class _Fake:
    """A master with one instance whose values come from a function, stepping in blocks."""

    def __init__(self, fmu_path, md, step_ns, names):
        from fmu_gearbox.cosim.ssp import Component, SystemDescription
        self.system = SystemDescription("bench", [Component("gearbox", str(fmu_path), {})], [])
        self.instances = {"gearbox": SimpleNamespace(md=md, path=fmu_path, values={})}
        self.step_ns, self.base_dir, self.algorithm = step_ns, Path(tempfile.gettempdir()), "jacobi"
        self.multiples, self.time_ns, self.step_count, self.interrupted = {"gearbox": 1}, 0, 0, False
        self.names = names
        self.get = lambda i, v: self.instances[i].values[v]

    def record_columns(self, variables):
        index = {("gearbox", n): j for j, n in enumerate(self.names)}
        return np.array([index[v] for v in variables], dtype=np.intp)

    def drive(self, logger, n, rows_of, block=512):
        logger.variables = logger.select(self)
        self.instances["gearbox"].values.update(zip(self.names, rows_of(np.array([0]))[0].tolist()))
        logger.on_start(self)
        k = 1
        while k <= n:
            m = min(block, n - k + 1)
            steps = np.arange(k, k + m)
            logger.on_block(self, steps * self.step_ns, rows_of(steps))
            k += m
            self.step_count, self.time_ns = k - 1, (k - 1) * self.step_ns
        logger.on_stop(self)


def throughput(tmp: Path) -> dict:
    from fmu_gearbox.runlog import McapLogger
    n_vars, n = 150, 50_000
    names = [f"s{j}" for j in range(n_vars)]
    md = SimpleNamespace(modelVariables=[SimpleNamespace(name=s, type="Real", causality="output", unit="")
                                         for s in names])
    table = np.random.default_rng(0).standard_normal((1024, n_vars))
    fake = _Fake(tmp / "none.fmu", md, 100_000, names)
    logger = McapLogger(tmp / "t.mcap", run_info={}, flush_interval_s=1.0)
    t0 = time.perf_counter()
    fake.drive(logger, n, lambda steps: table[steps % 1024])
    took = time.perf_counter() - t0
    samples = n_vars * (n + 1)
    return {"signals": n_vars, "steps": n, "samples": samples, "seconds": took, "samples_per_s": samples / took,
            "file_bytes": (tmp / "t.mcap").stat().st_size, "target": ">= 1e6"}


def summary_10s(tmp: Path) -> dict:
    from fmpy import read_model_description

    from fmu_gearbox.review.summary import summarize_file
    from fmu_gearbox.runlog import McapLogger
    fmu = ROOT / "exports" / "PlanetaryGearbox_peng2022_loop.fmu"
    md = read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    step_ns, n = 100_000, 100_000
    f_s, f_c = 4000 / 60, 971.43 / 60
    col = {name: j for j, name in enumerate(names)}

    def rows_of(steps):
        t = steps * step_ns / 1e9
        out = np.zeros((len(steps), len(names)))
        out[:, col["sun.angle"]], out[:, col["carrier.angle"]] = 2 * math.pi * f_s * t, 2 * math.pi * f_c * t
        out[:, col["sun.speed"]], out[:, col["carrier.speed"]] = 2 * math.pi * f_s, 2 * math.pi * f_c
        for i in range(1, 5):
            for mesh in ("sun_planet", "ring_planet"):
                f = 4400 + 300 * np.sin(2 * math.pi * 1716.19 * t + i)
                for stat in ("force", "force_max_step", "force_min_step", "force_mean_step"):
                    out[:, col[f"{mesh}[{i}].{stat}"]] = f
                out[:, col[f"{mesh}[{i}].lsc_cycle"]] = 1.0 + 0.01 * np.sin(t + i)
                out[:, col[f"{mesh}[{i}].contact"]] = 1
        return out
    fake = _Fake(fmu, md, step_ns, names)
    logger = McapLogger(tmp / "ten.mcap", run_info={"bench": "10 s"})
    t0 = time.perf_counter()
    fake.drive(logger, n, rows_of)
    write_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    s = summarize_file(tmp / "ten.mcap")
    took = time.perf_counter() - t0
    return {"simulated_s": 10.0, "steps": n, "signals": len(logger.variables), "write_s": write_s,
            "file_bytes": (tmp / "ten.mcap").stat().st_size, "summary_s": took, "mesh_cycles": s["lsc"]["mesh_cycles"],
            "target": "<= 5 s"}


def main() -> dict:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        res = {"overhead": overhead(tmp), "throughput": throughput(tmp), "summary_10s": summary_10s(tmp),
               "machine": "see benchmarks/README.md", "date": time.strftime("%Y-%m-%d")}
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "logging.json").write_text(json.dumps(res, indent=1) + "\n")
    o, t, s = res["overhead"], res["throughput"], res["summary_10s"]
    print(f"once per process (not timed in the runs): imports and versions {o['import_s']:.3f} s")
    print(f"helicopter_loop {o['simulated_s']:g} s, {o['steps']} steps: {o['off_s']:.3f} s without a logger "
          f"({o['run_us_per_step_without_logger']:.1f} us/step) -> {o['on_s']:.3f} s with it: "
          f"overhead {100 * o['overhead']:.1f} % (median of the runs {100 * o['overhead_median']:.1f} %; "
          f"unthreaded {100 * o['overhead_unthreaded']:.1f} %, "
          f"the master's extra reads alone {100 * o['overhead_of_fmu_reads']:.1f} %)")
    print(f"helicopter_loop {o['long_simulated_s']:g} s: {o['long_off_s']:.3f} s -> {o['long_on_s']:.3f} s: "
          f"overhead {100 * o['long_overhead']:.1f} %; the logger costs {o['logger_us_per_step']:.2f} us per step "
          f"and {o['logger_ms_once_per_run']:.1f} ms once per run")
    print(f"  per step: {o['logger_main_thread_us_per_step']:.2f} us in the master's thread, "
          f"{o['logger_writer_thread_cpu_us_per_step']:.2f} us CPU in the writer thread "
          f"(unthreaded: {o['unthreaded_logger_us_per_step']:.2f} us); CPU {o['cpu_off_s']:.3f} -> {o['cpu_on_s']:.3f} s; "
          f"file {o['file_bytes_per_simulated_s'] / 1e6:.2f} MB per simulated s")
    print(f"writer throughput: {t['samples_per_s'] / 1e6:.2f} M values/s ({t['signals']} signals x {t['steps']} steps)")
    print(f"review summary of a 10 s log ({s['file_bytes'] / 1e6:.1f} MB): {s['summary_s']:.2f} s")
    return res


if __name__ == "__main__":
    main()
