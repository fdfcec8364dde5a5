"""Every command's bad inputs, in one table: each case is a command line that must exit with
code 2 and print one line per problem on stderr -- each line starting with the command and
naming the argument, file, table or key -- and no traceback.  Adding a case is one line.

The cases run in-process (``main(argv)``): an exception escaping main fails the test, which is
the "no traceback" check; argparse's usage errors arrive as SystemExit(2).  Placeholders in the
command lines: {sys} a copy of systems/helicopter_loop (no FMUs: every case is refused before
anything is built), {bogus_sys} a system whose FMU is a text file, {log} a small MCAP run log, {empty} {text} {random} files that are not MCAP,
{damaged_toml} a binary file, {text_ssp} an .ssp that is not a zip archive, {file} an existing plain file, {dir} an existing folder ({npz_dir}
one named out.npz), {tmp} a scratch folder.  Scenario and spec files are written from SCENARIOS and SPECS."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from fmu_gearbox.cli.main import main

ROOT = Path(__file__).resolve().parents[2]

SCENARIOS = {
    "late": '[experiment]\nstop_time_s = 0.01\n[[event]]\ntime_s = 0.01\nset = "rotor.collective"\nvalue = 0.1\n',
    "nan_value": '[[event]]\ntime_s = 0.001\nset = "rotor.collective"\nvalue = nan\n',
    "inf_time": '[[event]]\ntime_s = inf\nset = "rotor.collective"\nvalue = 0.1\n',
    "bool_time": '[[event]]\ntime_s = true\nset = "rotor.collective"\nvalue = 0.1\n',
    "zero_stop": '[experiment]\nstop_time_s = 0.0\n',
    "multiple": '[experiment]\nstop_time_s = 0.0015\nstep_s = 1e-4\n[experiment.step_multiples]\nmaneuver = 10\n',
}
SPECS = {
    "nan_timeout": 'system = "helicopter_loop"\nmetrics = ["run.steps"]\n[grid]\n"maneuver.rate_rad_s" = [1.0]\n'
                   '[run]\ntimeout_s = nan\n',
    "nan_reduced": 'system = "helicopter_loop"\nmetrics = ["run.steps"]\n[grid]\n"maneuver.rate_rad_s" = [1.0]\n'
                   '[reduced]\nstop_time_s = nan\n',
}

# (id, command line, the expected stderr lines in order: each a fragment, or a tuple of fragments, of that line)
CASES = [
    # top level and listings
    ("unknown-command", "simulate-everything", ["invalid choice"]),
    ("presets-extra-argument", "presets extra", ["unrecognized arguments: extra"]),
    ("systems-extra-option", "systems --bogus", ["unrecognized arguments: --bogus"]),
    # gear-set commands
    ("params-binary-file", "params {damaged_toml}", [("not a text (UTF-8) file", "damaged.toml")]),
    ("kinematics-nan-speed", "kinematics peng2022-loop --speed-rpm nan", [("argument --speed-rpm", "'nan'")]),
    ("kinematics-word-speed", "kinematics peng2022-loop --speed-rpm fast", [("argument --speed-rpm", "'fast'")]),
    ("params-folder", "params {dir}", [("{dir}: is a folder", "gear-set file")]),
    ("params-empty-file", "params {empty}", [("{empty}: the file is empty",)]),
    ("kinematics-overflowing-power", "kinematics peng2022-loop --speed-rpm 1e300 --output-torque-Nm 1e300",
     [("power_W overflows", "--speed-rpm 1e+300")]),
    ("kinematics-negative-torque", "kinematics peng2022-loop --speed-rpm 100 --output-torque-Nm -5",
     ["argument --output-torque-Nm: must be a finite number >= 0"]),
    ("modal-inf-speed", "modal peng2022-loop --carrier-speed-rpm inf", [("argument --carrier-speed-rpm", "'inf'")]),
    ("modal-nan-speed", "modal peng2022-loop --carrier-speed-rpm nan", [("argument --carrier-speed-rpm", "'nan'")]),
    ("modal-inverted-range", "modal peng2022-loop --carrier-speed-rpm 900:100",
     [("argument --carrier-speed-rpm", "A < B", "'900:100'")]),
    ("modal-word-range", "modal peng2022-loop --carrier-speed-rpm 0:fast", [("argument --carrier-speed-rpm", "'0:fast'")]),
    ("modal-one-point", "modal peng2022-loop --carrier-speed-rpm 0:1000 --points 1", ["--points: must be 2 .. 2001"]),
    ("modal-png-without-range", "modal peng2022-loop --png {tmp}/c.png", ["--png: the picture is the Campbell diagram"]),
    ("modal-png-suffix", "modal peng2022-loop --carrier-speed-rpm 0:1000 --png {tmp}/c.jpg",
     ["--png {tmp}/c.jpg: the file name must end in .png"]),
    # simulate (every number typed; the output named and suffixed)
    ("simulate-no-torque", "simulate peng2022-loop --speed-rpm 4000 --duration 0.01",
     ["the following arguments are required: --output-torque-Nm"]),
    ("simulate-nan-duration", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 2800 --duration nan",
     ["argument --duration: must be a finite number of seconds > 0"]),
    ("simulate-inf-speed", "simulate peng2022-loop --speed-rpm inf --output-torque-Nm 2800 --duration 0.01",
     ["argument --speed-rpm"]),
    ("simulate-nan-torque", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm nan --duration 0.01",
     ["argument --output-torque-Nm"]),
    ("simulate-zero-steps", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--steps-per-mesh 0", ["argument --steps-per-mesh: must be an integer > 0"]),
    ("simulate-discard-leaves-too-little", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--discard 0.00999", ["--discard: discarding 0.00999 s leaves fewer than two steps of the 0.01 s run"]),
    ("simulate-too-short-for-its-transient", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 "
     "--duration 2.5e-5", ["--duration (with the default transient, half the run): discarding"]),
    ("simulate-shorter-than-two-steps", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 "
     "--duration 1e-5", ["--duration: 1e-05 s is shorter than two steps"]),
    ("simulate-nan-discard", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--discard nan", ["argument --discard"]),
    ("simulate-zero-omega-h", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--max-omega-h 0", ["argument --max-omega-h: must be a finite number > 0"]),
    ("simulate-nan-omega-h", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--max-omega-h nan", [("argument --max-omega-h", "'nan'")]),
    ("simulate-unstable-omega-h", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--max-omega-h 2", [("max_omega_h: must be a number in (0, 1]", "got 2.0")]),
    ("simulate-csv-out", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 --out {tmp}/x.csv",
     ["--out {tmp}/x.csv: the file name must end in .npz"]),
    ("simulate-out-is-folder", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--out {npz_dir}", ["--out {npz_dir}: is a folder; give a file name"]),
    ("simulate-out-through-file", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--out {file}/x.npz", ["{file} is a file, not a folder"]),
    # steady
    ("steady-one-speed", "steady guo2014-pg-b --speed-rpm 1000 --output-torque-Nm 100",
     ["--speed-rpm '1000': expected A:B or A:B:N"]),
    ("steady-speed-not-a-number", "steady guo2014-pg-b --speed-rpm 100:x --output-torque-Nm 100",
     ["--speed-rpm '100:x': A and B must be numbers [rpm]"]),
    ("steady-negative-torque", "steady guo2014-pg-b --speed-rpm 100:200 --output-torque-Nm -5",
     ["argument --output-torque-Nm: must be a finite number >= 0"]),
    ("steady-zero-harmonics", "steady guo2014-pg-b --speed-rpm 100:200 --output-torque-Nm 100 --harmonics 0",
     ["argument --harmonics: must be an integer > 0"]),
    ("steady-too-few-samples", "steady guo2014-pg-b --speed-rpm 100:200 --output-torque-Nm 100 --samples 3",
     ["--samples: must be an integer between 8 and 200000"]),
    ("steady-unknown-gear-set", "steady nope --speed-rpm 100:200 --output-torque-Nm 100",
     ["nope: no such file, and no preset of that name"]),
    ("steady-set-typo", "steady guo2014-pg-b --speed-rpm 100:200 --output-torque-Nm 100 --set mesh.sun_planet.backlsh_um=5",
     ["backlsh_um: unknown key (did you mean 'backlash_um'?)"]),
    ("steady-vary-typo", "steady guo2014-pg-b --vary mesh.sun_planet.backlsh_um=1:2 --speed-rpm 100 --output-torque-Nm 100",
     [("with --vary", "backlsh_um: unknown key (did you mean 'backlash_um'?)")]),
    ("steady-png-suffix", "steady guo2014-pg-b --speed-rpm 100:200 --output-torque-Nm 100 --png {tmp}/x.txt",
     ["the file name must end in .png"]),
    # build
    ("build-nothing", "build", ["nothing to build"]),
    ("build-unknown-fmu", "build --fmu Nope --out {tmp}/b", ["FMU 'Nope'"]),
    ("build-out-is-file", "build --fmu Motor --out {file}", ["--out {file}: is a file, not a folder"]),
    # the elastic ring runs in the time domain (Simulator, simulate, simulate --3d, the planar and the
    # 3-D gearbox FMU); bolts in 3-D run with or without the out-of-plane modes, not with the ring's axial play
    ("simulate-elastic-ring-3d-bolts", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1 --duration 0.01 "
     "--set ring.model=elastic --set elastic_ring.supports=6 --set elastic_ring.out_of_plane=true --3d "
     "--set three_d.ring.axial_clearance_um=20", ["axial_clearance_um"]),
    ("build-elastic-ring-3d-bolts", "build --preset peng2022-loop --set ring.model=elastic --set elastic_ring.supports=6 "
     "--set elastic_ring.out_of_plane=true --set three_d.ring.axial_clearance_um=20 --3d --out {tmp}/b",
     ["axial_clearance_um"]),
    ("build-elastic-ring-bolts-turning-ring", "build --preset peng2022-loop --set ring.model=elastic "
     "--set elastic_ring.supports=6 --set gearset.fixed_member=carrier --out {tmp}/b",
     [("[elastic_ring] supports = 6", "the ring must be the fixed member")]),
    # a gear set's --set is checked as simulate checks it, with the same words, before anything builds
    ("build-set-unknown-key", "build --preset peng2022-loop --set mesh.sun_planet.backlash=50 --out {tmp}/b",
     ["preset:peng2022-loop with --set: [mesh.sun_planet] backlash: unknown key (did you mean 'backlash_um'?)"]),
    ("build-set-bad-value", "build --preset peng2022-loop --set mesh.sun_planet.backlash_um=-5 --out {tmp}/b",
     ["[mesh.sun_planet] backlash_um: must be >= 0, got -5"]),
    ("build-set-without-gear-set", "build --fmu Motor --set a=1 --out {tmp}/b", ["--set applies to a gear set"]),
    ("build-name-for-two-gear-sets", "build --preset peng2022-loop --preset guo2014-pg-b --name x --out {tmp}/b",
     ["--name x: one name for 2 gear sets"]),
    # run: experiment, outputs, settings -- all refused before any FMU is built
    ("run-nan-stop", "run {sys} --stop-time nan", ["argument --stop-time: must be a finite number of seconds > 0"]),
    ("run-inf-stop", "run {sys} --stop-time inf", [("argument --stop-time", "'inf'")]),
    ("run-zero-stop", "run {sys} --stop-time 0", [("argument --stop-time", "'0'")]),
    ("run-nan-step", "run {sys} --step nan", ["argument --step"]),
    ("run-every-step-without-log", "run {sys} --no-log --log-every-step", ["--log-every-step: there is no log to add it to (--no-log)"]),
    ("run-step-longer-than-stop", "run {sys} --stop-time 0.01 --step 0.1",
     ["--step: the communication step 0.1 s is longer than the stop time 0.01 s (--stop-time)"]),
    ("run-stop-not-whole-steps", "run {sys} --stop-time 0.0105 --step 0.001",
     ["--stop-time: the stop time 0.0105 s is not a whole number of communication steps of 0.001 s",
      ]),
    ("run-stop-not-whole-steps-of-the-system", "run {sys} --stop-time 0.00015",
     ["--stop-time: the stop time 0.00015 s is not a whole number of communication steps of 0.0001 s"]),
    ("run-negative-retries", "run {sys} --max-retries -1", ["argument --max-retries: must be an integer >= 0"]),
    ("run-bad-algorithm", "run {sys} --algorithm euler", ["argument --algorithm: invalid choice"]),
    ("run-out-is-folder", "run {sys} --stop-time 0.001 --out {dir}", ["--out {dir}: is a folder"]),
    ("run-out-through-file", "run {sys} --stop-time 0.001 --out {file}/x.mcap", ["{file} is a file, not a folder"]),
    ("run-bad-set", "run {sys} --set rotor.collective", ["--set 'rotor.collective': expected INSTANCE.NAME=VALUE"]),
    ("run-unknown-system", "run helicopter_lop", ["did you mean 'helicopter_loop'"]),
    ("run-missing-scenario", "run {sys} --scenario {tmp}/nope.toml", ["scenario {tmp}/nope.toml: file not found"]),
    ("run-binary-scenario", "run {sys} --scenario {damaged_toml}", ["not a text (UTF-8) file"]),
    ("run-event-at-stop", "run {sys} --scenario {scenario:late}",
     ["event 1 (rotor.collective): time_s 0.01 s is not before the stop time 0.01 s; it would never act"]),
    ("run-event-after-given-stop", "run {sys} --scenario {scenario:nan_value} --stop-time 0.001",
     ["event 1: value: must be a finite number, got nan"]),
    ("run-inf-event-time", "run {sys} --scenario {scenario:inf_time}", ["event 1: time_s: must be a finite number"]),
    ("run-bool-event-time", "run {sys} --scenario {scenario:bool_time}", ["event 1: time_s: not a number of seconds"]),
    ("run-zero-scenario-stop", "run {sys} --scenario {scenario:zero_stop}", ["experiment.stop_time_s: must be > 0"]),
    ("run-ssp-not-a-zip", "run {text_ssp}", ["not an SSP archive (a zip archive with SystemStructure.ssd at its root)"]),
    ("run-not-an-fmu", "run {bogus_sys}", [("component 'x': FMU", "bogus.fmu: not an FMU (not a zip archive)")]),
    ("run-stop-not-whole-steps-of-a-multiple", "run {sys} --scenario {scenario:multiple}",
     ["experiment.stop_time_s: the stop time 0.0015 s is not a whole number of maneuver's steps "
      "(experiment.step_multiples.maneuver = 10 in"]),
    # review: not MCAP, bad numbers, bad outputs
    ("review-info-empty", "review info {empty}", ["the file is empty (0 bytes), not an MCAP run log"]),
    ("review-info-text", "review info {text}", ["not an MCAP file (it starts with 'hello wo'"]),
    ("review-summary-random", "review summary {random}", ["not an MCAP file"]),
    ("review-recover-text", "review recover {text} {tmp}/fixed.mcap", ["not an MCAP file"]),
    ("review-info-folder", "review info {dir}", ["is a folder, not an MCAP run log"]),
    ("review-info-missing", "review info {tmp}/missing.mcap", ["missing.mcap: no such file"]),
    ("review-summary-nan-from", "review summary {log} --from nan", ["argument --from: must be a finite number"]),
    ("review-summary-window", "review summary {log} --from 0.02 --to 0.01", ["the window must end after it starts"]),
    ("review-summary-window-after-the-run", "review summary {log} --from 5",
     [("0 samples in the window [5, end (", ")] s; a summary needs at least 3")]),
    ("review-export-inverted-window", "review export {log} gb.sun.speed --format csv --out {tmp}/w.csv --from 0.02 "
     "--to 0.01", ["--from 0.02 / --to 0.01: the window must end after it starts"]),
    ("review-plot-window-after-the-run", "review plot {log} gb.sun.speed --png {tmp}/w.png --from 5",
     [("no samples of gb.sun.speed in the window [5, end (", ")] s")]),
    ("review-export-window-after-the-run", "review export {log} gb.sun.speed --format csv --out {tmp}/x.csv --from 5",
     [("no samples of gb.sun.speed in the window [5, end (", ")] s")]),
    ("review-spectrum-window-after-the-run", "review spectrum {log} gb.sun.speed --from 5",
     [("0 samples in the window [5, end (", ")] s; a spectrum needs at least 16")]),
    ("review-summary-foreign-mcap", "review summary {foreign}",
     [("an MCAP file, but not a fmu-gearbox run log", "'other-tool 2.1'", "/pose [geometry_msgs/Pose, json, 3 messages]")]),
    ("review-spectrum-foreign-mcap", "review spectrum {foreign} gb.x", [("not a fmu-gearbox run log", "2 channels: /pose")]),
    ("review-plot-foreign-mcap", "review plot {foreign} gb.x --png {tmp}/f.png", ["not a fmu-gearbox run log"]),
    ("review-export-foreign-mcap", "review export {foreign} gb.x --format csv --out {tmp}/f.csv",
     ["not a fmu-gearbox run log"]),
    ("review-report-foreign-mcap", "review report {foreign} --html {tmp}/f.html", ["not a fmu-gearbox run log"]),
    ("review-runup-foreign-mcap", "review runup {foreign}", [("not a fmu-gearbox run log", "/imu")]),
    ("review-spectrum-inverted-window", "review spectrum {log} gb.sun.speed --from 0.02 --to 0.01",
     ["the window must end after it starts"]),
    ("review-spectrum-negative-peaks", "review spectrum {log} gb.sun.speed --peaks -3",
     ["argument --peaks: must be an integer > 0, got '-3'"]),
    ("review-spectrum-unknown-signal", "review spectrum {log} gb.sun.sped", ["did you mean gb.sun.speed"]),
    ("review-spectrum-unknown-tier", "review spectrum {log} gb.sun.speed --tier fast", ["argument --tier: invalid choice"]),
    ("review-spectrum-tier-not-logged", "review spectrum {log} gb.sun.speed --tier internal",
     [("--tier internal", "has no internal data", "oversample=true")]),
    ("review-runup-word-orders", "review runup {log} --orders one,two", ["--orders: give mesh orders as integers"]),
    ("review-runup-zero-order", "review runup {log} --orders 0,1", ["--orders: each order must be 1 .. 32"]),
    ("review-runup-order-above-nyquist", "review runup {log} --orders 9", [("order 9 reaches", "above the Nyquist frequency")]),
    ("review-runup-png-suffix", "review runup {log} --png {tmp}/o.svg", ["--png {tmp}/o.svg: the file name must end in .png"]),
    ("review-runup-waterfall-onto-the-log", "review runup {log} --waterfall-png {log}",
     [("--waterfall-png", "is the run log being read")]),
    ("review-plot-pdf", "review plot {log} gb.sun.speed --png {tmp}/p.pdf", ["--png {tmp}/p.pdf: the file name must end in .png"]),
    ("review-plot-into-file", "review plot {log} gb.sun.speed --png {file}/p.png", ["{file} is a file, not a folder"]),
    ("review-report-txt", "review report {log} --html {tmp}/r.txt", ["--html {tmp}/r.txt: the file name must end in .html"]),
    ("review-export-wrong-suffix", "review export {log} gb.sun.speed --format npz --out {tmp}/e",
     ["--out {tmp}/e: the file name must end in .npz"]),
    ("review-export-onto-the-log", "review export {log} gb.sun.speed --format csv --out {log}",
     ["--out {log}: is the run log being read"]),
    ("review-recover-onto-itself", "review recover {log} {log}", ["is the run log being read"]),
    ("review-export-no-format", "review export {log} gb.sun.speed --out {tmp}/e.csv",
     ["the following arguments are required: --format"]),
    # sweep
    ("sweep-missing-spec", "sweep {tmp}/nope.toml", ["no such sweep spec file"]),
    ("sweep-binary-spec", "sweep {damaged_toml}", ["not a text (UTF-8) file"]),
    ("sweep-zero-workers", "sweep {spec:nan_timeout} --workers 0", ["argument --workers: must be an integer > 0"]),
    ("sweep-nan-timeout", "sweep {spec:nan_timeout}", ["[run] timeout_s must be a finite number > 0, got nan"]),
    ("sweep-nan-reduced-stop", "sweep {spec:nan_reduced}", ["[reduced] stop_time_s must be a finite number > 0"]),
    ("sweep-resume-and-overwrite", "sweep {spec:nan_timeout} --resume --overwrite", ["exclude each other"]),
    # validate (refused before any claim runs)
    ("validate-unknown-seed", "validate --seed 005", ["argument --seed: invalid choice: '005'"]),
    ("validate-out-suffix", "validate --out {tmp}/report.txt", ["--out {tmp}/report.txt: the file name must end in .md"]),
    ("validate-out-through-file", "validate --out {file}/v.md", ["{file} is a file, not a folder"]),
    # guard rails a stranger's review found (2026-12-25)
    ("simulate-profile-error-beyond-any-tooth", "simulate peng2022-loop --speed-rpm 3000 --output-torque-Nm 100 --duration 0.001 --set mesh.sun_planet.profile_error_um=[1e9]",
     [("profile_error_um[0]", "must be <= 1000")]),
    ("simulate-housing-folder", "simulate peng2022-loop --speed-rpm 3000 --output-torque-Nm 100 --duration 0.001 --housing {dir}", [("{dir}: is a folder", ".npz")]),
    ("simulate-crown-drop-without-crown", "simulate eecs-row1 --3d --speed-rpm 3000 --output-torque-Nm 100 --duration 0.001 --set three_d.planet.roller_slices=4 "
     "--set planet.rollers=12 --set planet.roller_contact_stiffness=2e9 --set three_d.planet.roller_law=line_contact "
     "--set three_d.planet.roller_crown_drop_um=5",
     [("roller_crown_drop_um = 5", "roller_crown is 'none'")]),
    ("modal-ring-modes-beyond-bound", "modal peng2022-loop --elastic-ring --ring-modes 100000",
     [("--ring-modes", "at most 400")]),
    ("review-summary-torn-before-any-channel", "review summary {torn}", [("{torn}: a run log of fmu-gearbox cut off "
                                                                          "before its first FMU channel",)]),
    # demo
    ("demo-nan-stop", "demo --stop-time nan", ["argument --stop-time"]),
    ("demo-out-is-file", "demo --out {file} --no-cosim", ["--out {file}: is a file, not a folder"]),
    ("demo-log-suffix", "demo --out {tmp}/d --log {tmp}/run.txt", ["--log {tmp}/run.txt: the file name must end in .mcap"]),
]


@pytest.fixture(scope="module")
def places(tmp_path_factory):
    from ..review.test_runlog import _run as write_log

    root = tmp_path_factory.mktemp("bad_inputs")
    shutil.copytree(ROOT / "systems" / "helicopter_loop", root / "systems" / "helicopter_loop")
    log, _, _ = write_log(root, name="run.mcap", n_steps=300)
    (root / "empty.mcap").write_bytes(b"")
    (root / "torn.mcap").write_bytes(Path(log).read_bytes()[:120])   # a run killed before its gearbox's channel
    _foreign_mcap(root / "foreign.mcap")
    (root / "text.mcap").write_text("hello world\n" * 10)
    (root / "random.mcap").write_bytes(bytes(range(256)) * 4)
    (root / "damaged.toml").write_bytes(b"\xff\xfe\x00binary")
    (root / "plain.txt").write_text("a plain file")
    (root / "text.ssp").write_text("not a zip archive")
    (root / "folder").mkdir()
    (root / "out.npz").mkdir()
    from fmu_gearbox.cosim.ssp import Component, SystemDescription, write_ssd
    bogus = root / "systems" / "bogus"
    write_ssd(SystemDescription("bogus", [Component("x", "bogus.fmu")], [], step_size_ns=100_000_000,
                                stop_time_ns=1_000_000_000), bogus)
    (bogus / "bogus.fmu").write_text("not a zip archive")
    for name, text in SCENARIOS.items():
        (root / f"scenario_{name}.toml").write_text(text)
    for name, text in SPECS.items():
        (root / f"spec_{name}.toml").write_text(text)
    return {"sys": str(root / "systems" / "helicopter_loop"), "bogus_sys": str(bogus), "log": str(log), "empty": str(root / "empty.mcap"),
            "torn": str(root / "torn.mcap"),
            "foreign": str(root / "foreign.mcap"),
            "text": str(root / "text.mcap"), "random": str(root / "random.mcap"),
            "damaged_toml": str(root / "damaged.toml"), "text_ssp": str(root / "text.ssp"), "file": str(root / "plain.txt"), "dir": str(root / "folder"),
            "npz_dir": str(root / "out.npz"),
            "tmp": str(root / "scratch"), "root": root}


def _foreign_mcap(path) -> None:
    """An MCAP file another tool wrote: JSON messages on two channels, no FMU channels."""
    from mcap.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="other-tool 2.1")
        sid = w.register_schema("geometry_msgs/Pose", "jsonschema", b"{}")
        pose, imu = w.register_channel("/pose", "json", sid), w.register_channel("/imu", "json", sid)
        for k in range(3):
            w.add_message(pose, k * 1000, b'{"x": 1}', k * 1000)
            w.add_message(imu, k * 1000, b'{"a": 2}', k * 1000)
        w.finish()


def _fill(text: str, places: dict) -> str:
    for name in SCENARIOS:
        text = text.replace(f"{{scenario:{name}}}", str(places["root"] / f"scenario_{name}.toml"))
    for name in SPECS:
        text = text.replace(f"{{spec:{name}}}", str(places["root"] / f"spec_{name}.toml"))
    return text.format(**places)


@pytest.mark.parametrize("argv,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_exits_2_with_one_line_per_problem_naming_it(places, capsys, monkeypatch, argv, fragments):
    monkeypatch.chdir(places["root"])           # systems/ and runs/ of the scratch folder, not the repository's
    argv = [_fill(a, places) for a in argv.split()]
    try:
        code = main(argv)
    except SystemExit as exc:                   # argparse usage errors
        code = exc.code
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 2, out.err + out.out
    assert "Traceback" not in out.err
    assert len(lines) == len(fragments), out.err
    from fmu_gearbox.cli.main import COMMANDS
    # errors of the top-level parser (no such command, arguments no command takes) name no command
    top_level = argv[0] not in COMMANDS or "unrecognized arguments" in out.err
    command = "fmu-gearbox" if top_level else f"fmu-gearbox {argv[0]}"
    for line, expected in zip(lines, fragments):
        assert line.startswith(command), line
        for fragment in (expected,) if isinstance(expected, str) else expected:
            assert _fill(fragment, places) in line, line
    # nothing was built or run: no FMU appeared next to the copied system
    assert not (places["root"] / "exports").exists()


def test_ctrl_c_while_a_run_starts_up_is_exit_130_without_a_traceback(places, capsys, monkeypatch):
    import fmu_gearbox.systems.run as run_mod

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt            # as a Ctrl-C during the FMU build or loading would
    monkeypatch.setattr(run_mod, "build_missing", interrupted)
    monkeypatch.chdir(places["root"])
    code = main(["run", places["sys"], "--stop-time", "0.001", "--no-log"])
    err = capsys.readouterr().err
    assert code == 130 and err.strip() == "fmu-gearbox: interrupted"


def test_every_command_has_bad_input_cases():
    from fmu_gearbox.cli.main import COMMANDS

    covered = {c[1].split()[0] for c in CASES}
    assert set(COMMANDS) <= covered, set(COMMANDS) - covered


@pytest.mark.parametrize("verb", ["run", "sweep", "systems", "demo"])
def test_help_examples_name_files_that_ship(capsys, verb):
    import re

    with pytest.raises(SystemExit):
        main([verb, "--help"])
    text = capsys.readouterr().out
    named = set(re.findall(r"systems/[\w./-]+\.(?:toml|ssd)", text))
    for path in named:
        assert (ROOT / path).is_file(), f"{verb} --help names {path}, which does not ship"


def test_top_level_help_describes_what_is_there_and_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "as they land" not in text
    assert "Exit codes: 0 ok, 1 a run or check failed, 2 bad input" in text


@pytest.mark.parametrize("argv,made", [
    ("review plot {log} gb.sun.speed --png {new}/a/p.png", "a/p.png"),
    ("review spectrum {log} gb.sun_planet[1].force --png {new}/b/s.png", "b/s.png"),
    ("review report {log} --html {new}/c/r.html", "c/r.html"),
    ("review export {log} gb.sun.speed --format npz --out {new}/d/e.npz", "d/e.npz"),
    ("review recover {log} {new}/e/fixed.mcap", "e/fixed.mcap"),
], ids=["plot", "spectrum", "report", "export", "recover"])
def test_an_output_folder_that_does_not_exist_is_created(places, capsys, tmp_path, argv, made):
    # the one rule of every command (fmu_gearbox/outputs.py): missing folders on the way are made
    argv = [_fill(a, dict(places, new=str(tmp_path / "new"))) for a in argv.split()]
    assert main(argv) == 0, capsys.readouterr().err
    assert (tmp_path / "new" / made).stat().st_size > 0
