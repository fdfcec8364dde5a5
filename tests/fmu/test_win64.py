"""The win64 binaries (run by `make win64`: they need x86_64-w64-mingw32-gcc and wine).

The build itself already ran each DLL under wine against the linux64 binary before putting it
into the FMU (fmu/crosscheck.py); these tests check that it did, and what a Windows host sees
that a Linux one cannot show: the resource location decoded with a drive letter.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from urllib.parse import quote

import pytest
from fmpy import extract, read_model_description

from fmu_gearbox.fmu import crosscheck, package
from fmu_gearbox.fmu.build import build_fixed

from . import probe

pytestmark = pytest.mark.win64


def require_toolchain():
    import shutil

    from fmu_gearbox.fmu.compile import MINGW

    missing = [name for name, found in ((MINGW, shutil.which(MINGW)), ("wine", crosscheck.wine())) if not found]
    if missing:
        pytest.fail(f"{', '.join(missing)} missing: `make win64` installs them (gcc-mingw-w64-x86-64, wine64)")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    require_toolchain()
    out = tmp_path_factory.mktemp("win64")
    return {"junction": build_fixed("ShaftJunction", out), "probe": package.build(probe.fmu_spec(), out).path}


@pytest.mark.parametrize("name", ["junction", "probe"])
def test_every_native_fmu_carries_a_win64_binary_that_ran(built, name):
    fmu = built[name]
    md = read_model_description(str(fmu))
    names = zipfile.ZipFile(fmu).namelist()
    assert f"binaries/win64/{md.coSimulation.modelIdentifier}.dll" in names


def _run_probe(built, tmp_path, uri_of, steps=5):
    fmu = built["probe"]
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = Path(extract(str(fmu), unzipdir=str(tmp_path / "probe")))
    runs = {}
    for windows in (False, True):
        host = crosscheck._host(windows)
        command = [crosscheck.wine(), str(host)] if windows else [str(host)]
        library = folder / "binaries" / ("win64/LayerProbe.dll" if windows else "linux64/LayerProbe.so")
        runs[windows] = crosscheck.run_host(command, library, md.guid, uri_of(folder / "resources", windows), 1e-3,
                                            {vr["u"]: 0.3}, [vr["x"], vr["y"], f"s{vr['resources']}"],
                                            env=crosscheck.wine_environment() if windows else None, steps=steps)
    return vr, runs


def test_windows_reads_a_drive_letter_uri_with_escapes(built, tmp_path):
    def uri(folder, windows):
        path = str(folder.resolve())
        return ("file:///Z:" + quote(path) + "/") if windows else folder.resolve().as_uri()

    vr, runs = _run_probe(built, tmp_path, uri)
    assert runs[True].returncode == 0, runs[True].text
    assert runs[True].strings[vr["resources"]] == "Z:" + str((tmp_path / "probe" / "resources").resolve()) + "/"
    # the same numbers as linux64: x = 5 steps of 0.3 * 1e-3, y = 0.3
    assert runs[True].outputs == runs[False].outputs
    x = 0.0
    for _ in range(5):
        x += 1.0 * 0.3 * 1e-3
    assert runs[True].outputs[vr["x"]] == x and runs[True].outputs[vr["y"]] == 0.3


def test_windows_folder_with_a_space_is_decoded(built, tmp_path):
    spaced = tmp_path / "a folder"
    spaced.mkdir()

    def uri(folder, windows):
        return "file:///C:/Program%20Files/x/" if windows else spaced.as_uri()

    vr, runs = _run_probe(built, tmp_path, uri, steps=1)
    assert runs[True].strings[vr["resources"]] == "C:/Program Files/x/"
    assert runs[False].strings[vr["resources"]] == str(spaced) + "/"


def test_without_wine_the_build_leaves_win64_out_and_says_so(monkeypatch, tmp_path):
    require_toolchain()
    monkeypatch.setattr(crosscheck, "wine", lambda: None)
    built = package.build(probe.fmu_spec(), tmp_path)
    assert not [n for n in zipfile.ZipFile(built.path).namelist() if n.startswith("binaries/win64")]
    assert built.notes[1] == "win64 left out: no wine to run it (Debian: wine64; `make win64` installs it)"
    assert built.win64_failed is None             # no wine: nothing ran, nothing to warn about


def test_a_win64_binary_that_ran_and_failed_is_named_for_the_warning(monkeypatch, tmp_path):
    require_toolchain()
    monkeypatch.setattr(crosscheck, "win64_against_linux64",
                        lambda *a, **k: crosscheck.Check(False, "output x: win64 1.0 vs linux64 2.0"))
    built = package.build(probe.fmu_spec(), tmp_path)
    assert built.win64_failed == "win64 left out: it failed its check: output x: win64 1.0 vs linux64 2.0"
    assert built.notes[1] == built.win64_failed


# -- FMI 3.0: the same DLL check, with the FMI 3.0 host ---------------------------------------------

@pytest.fixture(scope="module")
def built3(tmp_path_factory):
    require_toolchain()
    out = tmp_path_factory.mktemp("win64_fmi3")
    return {"junction": package.build(__import__("fmu_gearbox.fmu.junction", fromlist=["fmu_spec"]).fmu_spec(), out, 3),
            "probe": package.build(probe.fmu_spec(), out, 3)}


@pytest.mark.parametrize("name", ["junction", "probe"])
def test_every_fmi3_fmu_carries_a_win64_binary_that_ran(built3, name):
    b = built3[name]
    md = read_model_description(str(b.path))
    assert f"binaries/x86_64-windows/{md.coSimulation.modelIdentifier}.dll" in zipfile.ZipFile(b.path).namelist()
    assert "ran under wine" in b.notes[1]


def test_an_fmi3_dll_takes_a_native_windows_resource_path(built3, tmp_path):
    fmu = built3["probe"].path
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = Path(extract(str(fmu), unzipdir=str(tmp_path / "probe")))
    runs = {}
    for windows in (False, True):
        host = crosscheck._host(windows, 3)
        binary = folder / "binaries" / ("x86_64-windows/LayerProbe.dll" if windows else "x86_64-linux/LayerProbe.so")
        path = ("Z:" + str((folder / "resources").resolve()) + "/") if windows else str(folder / "resources") + "/"
        runs[windows] = crosscheck.run_host([crosscheck.wine(), str(host)] if windows else [str(host)], binary,
                                            md.guid, path, 1e-3, {vr["u"]: 0.3},
                                            [vr["x"], vr["y"], f"s{vr['resources']}"],
                                            env=crosscheck.wine_environment() if windows else None, steps=5)
    assert runs[True].returncode == 0, runs[True].text
    assert runs[True].strings[vr["resources"]] == "Z:" + str((folder / "resources").resolve()) + "/"
    assert runs[True].outputs == runs[False].outputs and runs[True].outputs[vr["y"]] == 0.3
