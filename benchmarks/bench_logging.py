"""MCAP logging benchmarks (issue 6) -> benchmarks/results/logging.json.

1. Overhead: the same helicopter_loop run (0.3 s simulated, 0.1 ms steps) with and without the
   McapLogger at its defaults (every step, 1 kHz plot channels and /tf, 1 s flush timer); each run
   in a fresh process (pythonfmu: one system run per process), alternating, best of REPEATS; the
   time is master.run() alone.
2. Writer throughput: McapLogger driven by a minimal fake master (150 Real signals, 50 000 steps),
   samples = values per second through select/get/encode/compress/write.
3. `review summary` of a 10 s run: a 10 s log of the peng2022-loop gearbox's real variable set
   (from its FMU's modelDescription.xml) at 0.1 ms written by the logger from synthetic values
   (a 10 s co-simulation takes ~5 min here), then summarize_file timed.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
REPEATS = 3
RUN = r"""
import sys, time
from fmu_gearbox.cosim.master import Master
t_import = time.perf_counter()
# the logging libraries are loaded in every mode before the clock starts: their import is a
# once-per-process cost (measured and reported apart, "import_s"), not a cost of the run
import mcap.writer, foxglove.messages, google.protobuf.descriptor_pb2
from fmu_gearbox.runlog import McapLogger
t_import = time.perf_counter() - t_import
m = Master.from_ssd(sys.argv[1])
if sys.argv[2] == "on":
    m.add_observer(McapLogger(sys.argv[3], run_info={"bench": "overhead"}))
if sys.argv[2] == "reads":   # the master reads what the logger selects, nothing is written
    class Reads:
        def select(self, master):
            return McapLogger(sys.argv[3], run_info={}).select(master)
        def on_start(self, master): pass
        def on_step(self, master, t_ns): pass
        def on_stop(self, master): pass
    m.add_observer(Reads())
t0 = time.perf_counter(); m.run(300_000_000); print(t_import, time.perf_counter() - t0)
import os; sys.stdout.flush(); os._exit(0)   # pythonfmu may abort in the final gc (tests/cosim/conftest.py)
"""


def overhead(tmp: Path) -> dict:
    heli = ROOT / "systems" / "helicopter_loop"
    times = {"off": [], "reads": [], "on": []}
    imports = []
    for _ in range(REPEATS):
        for mode in ("off", "reads", "on"):
            out = subprocess.run([sys.executable, "-c", RUN, str(heli), mode, str(tmp / "o.mcap")], cwd=ROOT,
                                 capture_output=True, text=True, check=True)
            t_import, t_run = out.stdout.strip().splitlines()[-1].split()
            times[mode].append(float(t_run))
            imports.append(float(t_import))
    off, on, reads = min(times["off"]), min(times["on"]), min(times["reads"])
    size = (tmp / "o.mcap").stat().st_size
    return {"simulated_s": 0.3, "steps": 3000, "off_s": off, "on_s": on, "overhead": on / off - 1.0,
            "reads_only_s": reads, "overhead_of_fmu_reads": reads / off - 1.0,
            "overhead_of_writer": (on - reads) / off,
            "all_runs_s": times, "file_bytes": size, "target": "<= 0.10",
            "import_s": min(imports)}


class _Fake:
    def __init__(self, names, fmu_path, md, step_ns, values_of):
        from fmu_gearbox.cosim.ssp import Component, SystemDescription
        self.system = SystemDescription("bench", [Component("gearbox", str(fmu_path), {})], [])
        self.instances = {"gearbox": SimpleNamespace(md=md, path=fmu_path, values={})}
        self.step_ns, self.base_dir, self.algorithm = step_ns, Path(tempfile.gettempdir()), "jacobi"
        self.multiples, self.time_ns, self.step_count, self.interrupted = {"gearbox": 1}, 0, 0, False
        self.values_of = values_of
        self.get = lambda i, v: self.instances[i].values[v]

    def drive(self, logger, n):
        logger.variables = logger.select(self)
        vals = self.instances["gearbox"].values
        vals.update(self.values_of(0))
        logger.on_start(self)
        for k in range(1, n + 1):
            self.step_count, self.time_ns = k, k * self.step_ns
            vals.update(self.values_of(k))
            logger.on_step(self, self.time_ns)
        logger.on_stop(self)


def throughput(tmp: Path) -> dict:
    from fmu_gearbox.runlog import McapLogger
    n_vars, n = 150, 50_000
    md = SimpleNamespace(modelVariables=[SimpleNamespace(name=f"s{j}", type="Real", causality="output", unit="")
                                         for j in range(n_vars)])
    rng = np.random.default_rng(0)
    table = rng.standard_normal((64, n_vars))
    rows = [dict(zip([f"s{j}" for j in range(n_vars)], r.tolist())) for r in table]
    fake = _Fake(None, tmp / "none.fmu", md, 100_000, lambda k: rows[k % 64])
    # the fake master's own cost (updating its value dict), to subtract
    t0 = time.perf_counter()
    vals = {}
    for k in range(n + 1):
        vals.update(rows[k % 64])
    own = time.perf_counter() - t0
    logger = McapLogger(tmp / "t.mcap", run_info={}, flush_interval_s=1.0)
    t0 = time.perf_counter()
    fake.drive(logger, n)
    total = time.perf_counter() - t0
    samples = n_vars * (n + 1)
    return {"signals": n_vars, "steps": n, "samples": samples, "seconds": total - own,
            "samples_per_s": samples / (total - own), "file_bytes": (tmp / "t.mcap").stat().st_size,
            "target": ">= 1e6"}


def summary_10s(tmp: Path) -> dict:
    from fmpy import read_model_description

    from fmu_gearbox.review.summary import summarize_file
    from fmu_gearbox.runlog import McapLogger
    fmu = ROOT / "exports" / "PlanetaryGearbox_peng2022_loop.fmu"
    md = read_model_description(str(fmu))
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    step_ns, n = 100_000, 100_000
    f_s, f_c = 4000 / 60, 971.43 / 60

    def values_of(k):
        t = k * step_ns / 1e9
        d = {name: 0.0 for name in outs}
        d.update({"sun.angle": 2 * math.pi * f_s * t, "carrier.angle": 2 * math.pi * f_c * t,
                  "sun.speed": 2 * math.pi * f_s, "carrier.speed": 2 * math.pi * f_c})
        for i in range(1, 5):
            for mesh in ("sun_planet", "ring_planet"):
                f = 4400 + 300 * math.sin(2 * math.pi * 1716.19 * t + i)
                d[f"{mesh}[{i}].force"] = d[f"{mesh}[{i}].force_max_step"] = f
                d[f"{mesh}[{i}].contact"] = 1
        return d
    fake = _Fake(None, fmu, md, step_ns, values_of)
    logger = McapLogger(tmp / "ten.mcap", run_info={"bench": "10 s"})
    t0 = time.perf_counter()
    fake.drive(logger, n)
    write_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    s = summarize_file(tmp / "ten.mcap")
    took = time.perf_counter() - t0
    return {"simulated_s": 10.0, "samples": n + 1, "signals": len(logger.variables), "write_s": write_s,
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
    print(f"logging libraries' import, once per process (not timed in the runs): {o['import_s']:.3f} s")
    print(f"logging overhead on helicopter_loop: {o['off_s']:.3f} s -> {o['on_s']:.3f} s ({100 * o['overhead']:.1f} %; "
          f"reading the extra outputs from the FMUs {100 * o['overhead_of_fmu_reads']:.1f} %, "
          f"the writer {100 * o['overhead_of_writer']:.1f} %)")
    print(f"writer throughput: {t['samples_per_s'] / 1e6:.2f} M samples/s ({t['signals']} signals x {t['steps']} steps)")
    print(f"review summary of a 10 s log ({s['file_bytes'] / 1e6:.1f} MB): {s['summary_s']:.2f} s")
    return res


if __name__ == "__main__":
    main()
