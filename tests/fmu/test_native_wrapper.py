"""The project's own FMI wrapper (fmu/native): what pythonfmu's prebuilt one could not do."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description, simulate_fmu

from fmu_gearbox.fmu import native
from fmu_gearbox.fmu.build import build_fixed, build_gearbox

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("native")
    return {"maneuver": build_fixed("ManeuverKinematics", out), "gearbox": build_gearbox("peng2022-loop", out)}


def test_every_fmu_carries_the_compiled_wrapper(fmus):
    library, note = native.bridge_library()
    assert library is not None, note
    for fmu in fmus.values():
        with zipfile.ZipFile(fmu) as z:
            assert z.read(f"binaries/{native.platform_folder()}/{fmu.stem}.so") == library


def test_many_instances_with_failed_initializations_live_in_one_process(fmus):
    # pythonfmu 0.7's wrapper crashed 5 of 5 such processes (README, "Runs in processes of their own")
    script = textwrap.dedent(f"""
        import gc
        from fmpy import extract, read_model_description
        from fmpy.fmi1 import FMICallException
        from fmpy.fmi2 import FMU2Slave
        f = {str(fmus["gearbox"])!r}
        md = read_model_description(f); d = extract(f)
        vr = {{v.name: v.valueReference for v in md.modelVariables}}
        failed = 0
        for k in range(24):
            s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=f"g{{k}}")
            s.instantiate(); s.setupExperiment(startTime=0.0); s.enterInitializationMode()
            if k % 3 == 0:
                s.setString([vr["sun.causality"]], ["glued"])
            try:
                s.exitInitializationMode()
                for i in range(3):
                    s.doStep(i * 1e-4, 1e-4)
                s.terminate()
            except FMICallException as exc:
                failed += exc.status == 3
            s.freeInstance()
            gc.collect()
        print("alive", failed)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split()[-2:] == ["alive", "8"]


def test_a_host_without_python_runs_the_fmu_and_gets_fmpys_numbers(fmus, tmp_path):
    import fmpy

    host = tmp_path / "host"
    subprocess.run(["cc", "-I", str(Path(fmpy.__file__).parent / "c-code"), str(HERE / "c_host" / "host.c"),
                    "-o", str(host), "-ldl"], check=True)
    fmu = fmus["maneuver"]
    unzipped = Path(extract(str(fmu), unzipdir=str(tmp_path / "fmu")))
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lib = unzipped / "binaries" / native.platform_folder() / f"{fmu.stem}.so"
    # no Python in the environment: the wrapper starts its own interpreter
    proc = subprocess.run([str(host), str(lib), (unzipped / "resources").as_uri(), str(vr["gravity_y"]),
                           str(vr["gravity_z"])], capture_output=True, text=True, timeout=300,
                          env={"PATH": os.defpath})
    assert proc.returncode == 0, proc.stdout + proc.stderr
    got = [float(x) for x in proc.stdout.split("after 0.1 s:")[1].split()]
    ref = simulate_fmu(str(fmu), stop_time=0.1, step_size=1e-3, output=["gravity_y", "gravity_z"])
    assert got == pytest.approx([ref["gravity_y"][-1], ref["gravity_z"][-1]], rel=1e-9, abs=1e-12)
    assert any(abs(g) > 1.0 for g in got)   # gravity is there, not an untouched zero


def test_pythonfmus_wrapper_as_fallback_gives_the_same_numbers(fmus, tmp_path, monkeypatch):
    # the same slave behind the other wrapper (a build without a C compiler gets it): the
    # outputs of a loaded run must agree bit for bit, which checks the arrays' bookkeeping
    # (inputs in, outputs out, integers) against pythonfmu's per-value getters and setters
    monkeypatch.setenv("FMU_GEARBOX_WRAPPER", "pythonfmu")
    monkeypatch.setattr(native, "_CACHE", {})
    fallback = build_gearbox("peng2022-loop", tmp_path)
    monkeypatch.setattr(native, "_CACHE", {})
    with zipfile.ZipFile(fallback) as z:
        assert "resources/bridge_paths.txt" not in z.namelist()
    outputs = ["sun.speed", "carrier.angle", "ring.torque", "sun_planet[1].force", "ring_planet[3].te",
               "sun_planet[2].contact", "lsc_cycle", "planet[1].bearing_radial"]
    start = {"nominal.speed_rpm": 4000.0, "nominal.output_torque_Nm": 2800.0, "sun.torque_in": 680.0,
             "carrier.torque_in": -2800.0, "gravity_y": -9.81, "angular_velocity_z": 3.0}
    runs = [simulate_fmu(str(f), stop_time=0.01, step_size=1e-4, start_values=start, output=outputs)
            for f in (fmus["gearbox"], fallback)]
    for name in outputs:
        assert runs[0][name].tolist() == runs[1][name].tolist(), name
    assert abs(runs[0]["sun_planet[1].force"]).max() > 100.0     # a loaded run
