"""The cost of the line spring's partial face contact (docs/three-d-dynamics.md "Partial face contact"):
CPU and wall time of a 3-D Simulator run on two trees (before and after a kernel change), interleaved,
best of N each: a full-contact run (guo2014-pg-b, spur: the old law's code path plus the faces' tilts
computed for every flank) and a partial-contact one (the 15 deg test set at 300 N m), each without and
with the run summary (which takes the line springs' flank energies at every step: gm3_line_flank_energy).

    python benchmarks/bench_partial_face.py OLD_TREE NEW_TREE [ROUNDS]

Each tree runs in its own interpreter (both are packages named fmu_gearbox); prints JSON.
"""

import json
import subprocess
import sys

CHILD = r"""
import sys, time, json
sys.path.insert(0, sys.argv[1])
import fmu_gearbox
assert fmu_gearbox.__file__.startswith(sys.argv[1])
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator
from fmu_gearbox.physics.params import load_gearset
from tests.physics.gearsets import doc
d3 = doc(3, helix_angle_deg=15.0)
cases = {"full_contact_guo2014_pg_b": load_gearset("guo2014-pg-b"), "partial_contact_15deg": load_gearset(d3)}
out = {}
for name, gs in cases.items():
    for summary in (False, True):   # the run summary samples every step (its parametric work: gm_summary.c)
        sim = Simulator(gs, SimulationOptions(speed_rpm=1000.0, output_torque_Nm=300.0, three_d=True), record=False)
        if summary:
            sim.start_summary(0.0)
        dur = 400 * sim.mesh_period_s
        c0, w0 = time.process_time(), time.perf_counter()
        sim.run(dur)
        out[name + ("_summary" if summary else "")] = {"cpu_s": time.process_time() - c0,
                                                        "wall_s": time.perf_counter() - w0}
print(json.dumps(out))
"""


def main():
    old, new = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    best = {}
    for _ in range(rounds):
        for label, tree in (("old", old), ("new", new)):
            res = json.loads(subprocess.run([sys.executable, "-c", CHILD, tree], capture_output=True, text=True,
                                            check=True, cwd=tree).stdout)
            for case, t in res.items():
                b = best.setdefault(case, {}).setdefault(label, {"cpu_s": 1e9, "wall_s": 1e9})
                b["cpu_s"], b["wall_s"] = min(b["cpu_s"], t["cpu_s"]), min(b["wall_s"], t["wall_s"])
    for case, b in best.items():
        b["new_over_old_cpu"] = b["new"]["cpu_s"] / b["old"]["cpu_s"]
        b["new_over_old_wall"] = b["new"]["wall_s"] / b["old"]["wall_s"]
    print(json.dumps(best, indent=1))


if __name__ == "__main__":
    main()
