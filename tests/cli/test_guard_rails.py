"""The guard rails of issue 21 (docs/guard-rails.md), in one table: each case is a command line, the
exit code it must give and fragments its stderr (or stdout) must hold -- a step that breaks the
coupling-step rule, shafts that start at different speeds, an --out that is not ours or is
locked, a resumed sweep with another spec, scenario events out of order, estimates above the
bounds, and the messages (disk full, a byte-order mark, /dev/null, a window past a log's end, a
missing FMU, several spec errors).  Adding a case is one line.

Cases that run FMUs run as a subprocess in the lab (tests/conftest.py: the FMUs built once per
session next to a copy of systems/); the others call ``main(argv)`` in-process.  Placeholders:
{tmp} a scratch folder (per case), {log} a small run log, {spec} {spec2} {spec3} sweep specs,
{scenario:NAME} a scenario of SCENARIOS, {bom} a gear-set file with a UTF-8 byte-order mark,
{custom} a system whose rotor FMU is not one the project builds, {sweep_out} a sweep folder made
with {spec}.  Every run is short (a few ms simulated) or refused before it starts.
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fmu_gearbox.cli.main import main

ROOT = Path(__file__).resolve().parents[2]

SCENARIOS = {
    "same_time": '[[event]]\ntime_s = 0.001\nset = "rotor.collective"\nvalue = 0.1\n'
                 '[[event]]\ntime_s = 0.001\nset = "rotor.collective"\nvalue = 0.2\n',
    "out_of_order": '[[event]]\ntime_s = 0.002\nset = "motor.speed_command"\nvalue = 400.0\n'
                    '[[event]]\ntime_s = 0.001\nset = "rotor.collective"\nvalue = 0.1\n'
                    '[[event]]\ntime_s = 0.001\nset = "motor.speed_command"\nvalue = 410.0\n',
    # events of different variables in any order are fine (sorted by time)
    "mixed_ok": '[experiment]\nstop_time_s = 0.003\n'
                '[[event]]\ntime_s = 0.002\nset = "motor.speed_command"\nvalue = 419.0\n'
                '[[event]]\ntime_s = 0.001\nset = "rotor.collective"\nvalue = 0.01\n',
}

# (id, command line, where (lab: a subprocess in the lab; here: in-process), exit code,
#  fragments of stderr (each a string; "out:..." is looked for in stdout))
CASES = [
    # 1. the coupling-step rule before the run, and the blow-up's likely cause
    ("coupling-step-refused", "run helicopter_loop --stop-time 0.05 --step 0.005 --no-log", "lab", 2,
     ["--step: the communication step H = 0.005 s breaks the coupling-step rule", "ω_c·H <= 0.5", "at motor.shaft",
      "from gearbox.sun", "at gearbox.carrier", "from rotor.shaft", "--force", "numbers"]),
    ("coupling-step-just-above", "run helicopter_loop --stop-time 0.002 --step 0.0002 --no-log", "lab", 2,
     ["H = 0.0002 s breaks the coupling-step rule", "at motor.shaft", "numbers"]),
    ("coupling-step-default-keeps-it", "run helicopter_loop --stop-time 0.002 --no-log --quiet", "lab", 0, []),
    ("coupling-step-forced-blow-up-names-the-step", "run helicopter_loop --stop-time 0.5 --step 0.005 --no-log "
     "--force --quiet", "lab", 1,
     [re.compile(r"^fmu-gearbox run: error: likely cause: the communication step H = 0\.005 s is too long for "
                 r"the shaft coupling at motor\.shaft \(ω_c = [\d.]+ rad/s, ω_c·H = [\d.]+, the rule is ω_c·H <= 0\.5: "
                 r"a step of at most [\d.e-]+ s\); gearbox: fmi2DoStep")]),
    ("coupling-step-from-a-scenario", "run helicopter_loop --scenario {scenario:long_step} --no-log", "lab", 2,
     ["long_step.toml: experiment.step_s: the communication step H = 0.001 s breaks the coupling-step rule"]),
    ("coupling-step-of-a-step-multiple", "run helicopter_loop --scenario {scenario:motor_multiple} --no-log", "lab", 2,
     ["the communication step H = 0.0004 s (4 x 0.0001 s: a step multiple of gearbox, motor) breaks the "
      "coupling-step rule", "at motor.shaft"]),
    # 2. operating points of connected shafts
    ("operating-point-refused", "run helicopter_loop --stop-time 0.002 --no-log --set gearbox.nominal.speed_rpm=2000",
     "lab", 2, ["operating point: motor.shaft and gearbox.sun are one shaft but start at different speeds: 4000 rpm "
                "(motor.initial_speed_rad_s) against 2000 rpm", "gearbox.carrier and rotor.shaft", "--force"]),
    ("operating-point-forced", "run helicopter_loop --stop-time 0.002 --no-log --quiet --force "
     "--set gearbox.nominal.speed_rpm=2000", "lab", 0, []),
    ("operating-point-motor-alone", "run helicopter_loop --stop-time 0.002 --no-log "
     "--set motor.initial_speed_rad_s=300", "lab", 2,
     ["2864.79 rpm (motor.initial_speed_rad_s) against 4000 rpm (gearbox.nominal.speed_rpm = 4000 rpm"]),
    # 3. --out: ours only, one run at a time
    ("out-wrong-suffix", "run helicopter_loop --stop-time 0.002 --out {tmp}/notes.txt", "lab", 2,
     ["--out {tmp}/notes.txt: the file name must end in .mcap"]),
    ("out-existing-file-not-mcap", "run helicopter_loop --stop-time 0.002 --out {tmp}/notes.mcap", "lab", 2,
     ["--out {tmp}/notes.mcap: the file exists and is not an MCAP run log; the run would overwrite it"]),
    ("simulate-out-existing-archive-not-ours", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 100 "
     "--duration 0.002 --out {tmp}/mine.npz", "here", 2,
     ["--out {tmp}/mine.npz: the file exists and is not an archive of `fmu-gearbox simulate`"]),
    ("out-locked-by-another-run", "run helicopter_loop --stop-time 0.002 --out {tmp}/locked.mcap", "lab", 2,
     ["--out {tmp}/locked.mcap: another run is writing this log now (the lock {tmp}/locked.mcap.lock is held by "
      "process"]),
    ("out-an-earlier-log-is-overwritten", "run helicopter_loop --stop-time 0.002 --quiet --out {log}", "lab", 0,
     ["out:log: {log}"]),
    # 4. sweep --resume with another spec
    ("resume-changed-spec", "sweep {spec2} --resume --out {sweep_out}", "here", 2,
     ["--resume {sweep_out}: {spec2} is not the spec the results there were made with",
      "stop_time_s: 0.002 there, 0.004 here", "metrics: ['run.steps'] there, ['run.steps', 'run.wall_time_s'] here",
      "--overwrite"]),
    ("resume-other-points", "sweep {spec3} --resume --out {sweep_out}", "here", 2,
     ["--resume {sweep_out}: 1 of the 2 points already there are not points of this sweep"]),
    # 5. scenario events
    ("scenario-two-events-at-one-time", "run helicopter_loop --scenario {scenario:same_time}", "here", 2,
     ["same_time.toml: events 1 and 2 both set rotor.collective at time_s 0.001 s"]),
    ("scenario-events-out-of-order", "run helicopter_loop --scenario {scenario:out_of_order}", "here", 2,
     ["out_of_order.toml: events 1 and 3 on motor.speed_command are out of time order: event 3 (time_s 0.001 s) "
      "comes after event 1 (time_s 0.002 s)"]),
    ("scenario-other-variables-in-any-order", "run helicopter_loop --scenario {scenario:mixed_ok} --no-log --quiet",
     "lab", 0, []),
    # 6. progress (a moving bar on stderr) and validate's count and time left
    ("run-progress-moves", "run helicopter_loop --stop-time 20 --no-log", "lab", 0,
     [re.compile(r"helicopter_loop:\s+[1-9]\d?%\|"), "100%|", "RTF"]),
    ("simulate-progress-moves", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 2800 --duration 30 "
     "--loop-rate-rad-s 3 --loop-radius-m 10", "here", 0,
     [re.compile(r"peng2022-loop:\s+[1-9]\d?%\|"), "100%|", "RTF"]),
    ("validate-counts-and-time-left", "validate --seed 001 --reduced --no-convergence --no-plots --out {tmp}/v.md",
     "here", 0, [re.compile(r"^validate: \[1/\d+\] seed 001: \w+ \(\d+ s so far\)$"),
                 re.compile(r"^validate: \[(\d+)/\1\] seed 001: \w+ \(\d+ s so far, about \d+ s left\)$")]),
    # 7. messages
    ("disk-full-names-the-file-exit-1", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 100 "
     "--duration 0.002 --out {tmp}/full.npz", "here-disk-full", 1,
     ["fmu-gearbox simulate: error: disk full (No space left on device) writing {tmp}/full.npz"]),
    ("gear-set-with-a-byte-order-mark", "params {bom}", "here", 0, ["out:peng2022"]),
    ("review-info-dev-null", "review info /dev/null", "here", 2,
     ["/dev/null: not an MCAP file (a character device, not a run log file)"]),
    ("review-window-past-the-log", "review summary {log} --from 5", "here", 2,
     [re.compile(r"0 samples in the window \[5, end \(0\.00\d+\)\] s")]),
    ("ssp-missing-fmu-before-any-build", "run {custom} --stop-time 0.002", "here-empty", 2,
     [("component 'rotor': FMU file", "MyRotor.fmu' not found", "nothing was built or run")]),
    ("sweep-points-checked-before-any-run", "sweep {spec_speeds}", "lab", 2,
     [("spec_speeds.toml: point(s) 0 of 2", "operating point: motor.shaft and gearbox.sun are one shaft",
       "2000 rpm", "[run] force = true")]),
    ("sweep-spec-reports-every-problem", "sweep {spec_bad}", "lab", 2,
     ["rotr.collective: no component named 'rotr'", "metric 'lsc.overal'",
      "stop_time_s: the stop time 0.0025 s is not a whole number of communication steps of 0.001 s"]),
    # 8. estimates and bounds
    ("estimate-run-too-many-steps", "run helicopter_loop --stop-time 1000 --step 1e-6 --no-log", "lab", 2,
     ["1e+09 steps is more than 1e+08", "estimate: 1,000,000,000 steps for 1000 s simulated", "--yes"]),
    ("estimate-run-log-too-large", "run helicopter_loop --stop-time 7200", "lab", 2,
     [re.compile(r"a \d+(\.\d+)? GB log is more than 8 GB \(estimate: 72,000,000 steps for 7200 s simulated"),
      "MB memory", "--yes"]),
    ("estimate-run-confirmed", "run helicopter_loop --stop-time 0.002 --no-log --quiet --yes", "lab", 0, []),
    # a load far beyond the gear set's: refused from the static deflection, with the numbers,
    # instead of a blow-up at t = 0 blamed on "stiffness, masses and steps_per_mesh"
    ("simulate-load-beyond-the-model", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 1e7 "
     "--duration 0.01", "here", 2, [("static equilibrium: the load deflects the sun-planet mesh by",
                                     "base pitches", "output torque 1e+07 N m")]),
    ("estimate-simulate-refused", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 2800 --duration 1e5",
     "here", 2, ["--duration 100000:", "steps is more than 1e+09", "--yes"]),
    ("estimate-simulate-out-too-large", "simulate peng2022-loop --speed-rpm 4000 --output-torque-Nm 2800 "
     "--duration 500 --out {tmp}/big.npz", "here", 2, ["--duration 500:", "--out file is more than 20 GB", "--yes"]),
    # just over the bound (317 x 317 points): every point is checked before the bound is (sweep/runner.py), so the
    # size of the grid is the time this case takes
    ("estimate-sweep-refused", "sweep {spec_huge}", "lab", 2, ["100,489 points is more than 100,000", "--yes"]),
]

SPEC = ('system = "helicopter_loop"\nstop_time_s = {stop}\nmetrics = {metrics}\n'
        '[grid]\n"maneuver.rate_rad_s" = {rates}\n')


def _write(path: Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def places(tmp_path_factory, lab):
    from fmu_gearbox.sweep import load_spec
    from fmu_gearbox.sweep.table import ResultTable

    from ..review.test_runlog import _run as write_log

    root = tmp_path_factory.mktemp("guard_rails")
    log, _, _ = write_log(root, name="run.mcap", n_steps=30)
    p = {"root": root, "log": str(log), "lab": lab}
    for name, text in dict(SCENARIOS, long_step='[experiment]\nstop_time_s = 0.01\nstep_s = 1e-3\n',
                           motor_multiple='[experiment]\nstop_time_s = 0.0024\n[experiment.step_multiples]\n'
                                          'motor = 4\n').items():
        p[f"scenario:{name}"] = _write(root / f"{name}.toml", text)
    # a sweep folder made with spec.toml (as run_sweep leaves it: the spec, the points, a table)
    p["spec"] = _write(root / "spec.toml", SPEC.format(stop=0.002, metrics='["run.steps"]', rates="[1.0, 2.0]"))
    p["spec2"] = _write(root / "spec2.toml", SPEC.format(stop=0.004, metrics='["run.steps", "run.wall_time_s"]',
                                                         rates="[1.0, 2.0]"))
    p["spec3"] = _write(root / "spec3.toml", SPEC.format(stop=0.002, metrics='["run.steps"]', rates="[1.0, 3.0]"))
    out = root / "sweep_out"
    out.mkdir()
    spec = load_spec(p["spec"])
    points = spec.points()
    shutil.copyfile(p["spec"], out / "spec.toml")
    (out / "points.json").write_text(json.dumps([{"index": q.index, "run_id": q.run_id, "values": q.values,
                                                  "sets": q.sets} for q in points]))
    table = ResultTable(out, spec.table)
    table.append({"run_id": points[0].run_id, "index": 0, "maneuver.rate_rad_s": 1.0, "status": "ok", "error": "",
                  "attempts": 1, "task_s": 0.1, "worker": "w", "sets": "{}", "run.steps": 2})
    table.close()
    p["sweep_out"] = str(out)
    # several problems in one spec: a set name, a metric, a stop time (and every one reported)
    p["spec_bad"] = _write(lab / "specs" / "bad.toml", 'system = "helicopter_loop"\nstop_time_s = 0.0025\n'
                           'step_s = 0.001\nmetrics = ["lsc.overal"]\n[grid]\n"rotr.collective" = [0.0, 0.1]\n')
    p["spec_speeds"] = _write(lab / "specs" / "spec_speeds.toml", 'system = "helicopter_loop"\nstop_time_s = 0.002\n'
                              'metrics = ["run.steps"]\n[grid]\n"gearbox.nominal.speed_rpm" = [2000.0, 4000.0]\n')
    p["spec_huge"] = _write(lab / "specs" / "huge.toml", 'system = "helicopter_loop"\nstop_time_s = 0.002\n'
                            'metrics = ["run.steps"]\n[grid]\n"maneuver.rate_rad_s" = { start = 0.0, stop = 316.0, '
                            'step = 1.0 }\n"maneuver.radius_m" = { start = 1.0, stop = 317.0, step = 1.0 }\n')
    # a gear-set file as a Windows editor may save it
    text = (ROOT / "fmu_gearbox" / "physics" / "presets" / "peng2022-loop.toml").read_text()
    (root / "bom.toml").write_bytes(b"\xef\xbb\xbf" + text.encode())
    p["bom"] = str(root / "bom.toml")
    # a system with a rotor FMU the project does not build, beside FMUs it does (none built yet)
    from fmu_gearbox.cosim import ssp
    from fmu_gearbox.systems.shipped import helicopter_loop

    desc = helicopter_loop()
    comps = [c if c.name != "rotor" else ssp.Component(c.name, "../../exports/MyRotor.fmu", c.parameters)
             for c in desc.components]
    import dataclasses
    custom = root / "empty" / "systems" / "custom"
    ssp.write_ssd(dataclasses.replace(desc, name="custom", components=comps), custom)
    p["custom"] = str(custom)
    return p


def _fill(text: str, p: dict, tmp: Path) -> str:
    for key, value in p.items():
        text = text.replace("{" + key + "}", str(value))
    return text.replace("{tmp}", str(tmp))


COUPLING = re.compile(r"H = ([\d.e-]+) s breaks the coupling-step rule ω_c·H <= 0\.5: ω_c·H = ([\d.e+-]+) at \S+, "
                      r"where ω_c = √\(k/J\) = ([\d.e+-]+) rad/s with J = ([\d.e+-]+) kg m² and k = ([\d.e+-]+) N m/rad "
                      r"from .*?; the largest step that satisfies it is ([\d.e+-]+) s")


def _check_coupling_numbers(err: str) -> None:
    """Each refusal's numbers agree with each other: ω_c = √(k/J), ω_c·H, the largest step 0.5/ω_c."""
    found = COUPLING.findall(err)
    assert found, err
    for h, wh, w, j, k, largest in ([float(x) for x in row] for row in found):
        assert w == pytest.approx((k / j) ** 0.5, rel=2e-3)
        assert wh == pytest.approx(w * h, rel=5e-3) and wh > 0.5
        assert largest == pytest.approx(0.5 / w, rel=5e-3) and largest < h


def _check(fragments, err: str, out: str) -> None:
    for fragment in fragments:
        if fragment == "numbers":
            _check_coupling_numbers(err)
        elif isinstance(fragment, re.Pattern):
            assert any(fragment.search(line) for line in (err + out).replace("\r", "\n").splitlines()), (
                fragment.pattern, err)
        elif isinstance(fragment, tuple):
            assert any(all(f in line for f in fragment) for line in err.splitlines()), (fragment, err)
        elif fragment.startswith("out:"):
            assert fragment[4:] in out, (fragment, out)
        else:
            assert fragment in err, (fragment, err)


@pytest.mark.parametrize("argv,where,code,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_guard_rail(places, tmp_path, capsys, monkeypatch, argv, where, code, fragments):
    fragments = [_fill(f, places, tmp_path) if isinstance(f, str) else
                 tuple(_fill(x, places, tmp_path) for x in f) if isinstance(f, tuple) else f for f in fragments]
    argv = [_fill(a, places, tmp_path) for a in argv.split()]
    # files the cases find in their scratch folder
    (tmp_path / "notes.txt").write_text("my notes\n")
    (tmp_path / "notes.mcap").write_text("my notes\n")
    import numpy as np
    np.savez(tmp_path / "mine.npz", mine=np.arange(3.0))     # a user's own archive
    mine = (tmp_path / "mine.npz").read_bytes()
    lock = None
    if "locked.mcap" in " ".join(argv):
        from fmu_gearbox.systems.run import OutLock
        lock = OutLock(tmp_path / "locked.mcap")
    try:
        if where == "lab":
            proc = subprocess.run([sys.executable, "-m", "fmu_gearbox.cli.main", *argv], cwd=places["lab"],
                                  capture_output=True, text=True, timeout=300,
                                  env=dict(os.environ, PYTHONPATH=str(ROOT)))
            got, out, err = proc.returncode, proc.stdout, proc.stderr
        else:
            monkeypatch.chdir(places["root"] / "empty" if where == "here-empty" else places["lab"])
            if where == "here-disk-full":
                from fmu_gearbox.cli import npz_stream

                def full(*_a, **_k):      # the disk fills while the archive is written
                    raise OSError(errno.ENOSPC, "No space left on device")
                monkeypatch.setattr(npz_stream.shutil, "copyfileobj", full)
            try:
                got = main(argv)
            except SystemExit as exc:
                got = exc.code
            captured = capsys.readouterr()
            out, err = captured.out, captured.err
    finally:
        if lock is not None:
            lock.release()
    assert got == code, err + out
    assert "Traceback" not in err, err
    _check(fragments, err, out)
    if "mine.npz" in " ".join(argv):
        assert (tmp_path / "mine.npz").read_bytes() == mine
    if argv[0] == "run" and "notes" in " ".join(argv):
        assert (tmp_path / "notes.txt").read_text() == "my notes\n"
        assert (tmp_path / "notes.mcap").read_text() == "my notes\n"
    if where == "here-empty":        # the missing FMU was found before anything was built
        assert not (places["root"] / "empty" / "exports").exists()


HAMMERING = ["simulate", "peng2022-loop", "--speed-rpm", "3000", "--output-torque-Nm", "200", "--duration", "0.01",
             "--set", "mesh.sun_planet.profile_error_um=[1000]", "--set", "mesh.ring_planet.profile_error_um=[1000]",
             "--set", "mesh.sun_planet.backlash_um=5", "--set", "mesh.ring_planet.backlash_um=5",
             "--set", "mesh.sun_planet.model=rectangular", "--json"]


def test_a_run_its_steps_do_not_resolve_is_warned_about_and_a_finer_one_is_not(capsys):
    """The warning follows the power balance (cli/simulate.py POWER_BALANCE_WARNING): back-side
    impacts at 64 steps per mesh miss it by tens of per cent, at 1024 by a fraction of one."""
    assert main(HAMMERING) == 0
    captured = capsys.readouterr()
    err = json.loads(captured.out)["power_balance_error"]
    assert abs(err) > 0.05
    assert "warning: the power balance misses by" in captured.err and "--steps-per-mesh (now 64)" in captured.err
    assert main(HAMMERING + ["--steps-per-mesh", "1024"]) == 0
    captured = capsys.readouterr()
    assert abs(json.loads(captured.out)["power_balance_error"]) < 0.02
    assert "warning" not in captured.err
