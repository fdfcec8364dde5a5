"""`fmu-gearbox steady`: the curve as a table, JSON and a picture; bad input exits 2 naming the
argument, as every command."""

from __future__ import annotations

import json

import pytest

from fmu_gearbox.cli.main import main

SETUP = ["guo2014-pg-b", "--input", "carrier", "--output-torque-Nm", "5000",
         "--set", "carrier.bearing_to=housing", "--set", "carrier.bearing_stiffness_N_per_m=1.8947e9",
         "--set", "mesh.sun_planet.model=fourier", "--set", "mesh.ring_planet.model=fourier",
         "--set", "mesh.sun_planet.fourier_cos=[0.45]", "--set", "mesh.ring_planet.fourier_cos=[0.45]",
         "--harmonics", "6"]


def test_json_curve_with_time_domain_points_and_picture(tmp_path, capsys):
    png = tmp_path / "fr.png"
    code = main(["steady", *SETUP, "--speed-rpm", "280:320:8", "--method", "updown", "--check-time-domain", "2",
                 "--transient-periods", "60", "--png", str(png), "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    up, down = doc["curves"]["up"], doc["curves"]["down"]
    assert len(up["points"]) == 8 and len(down["points"]) == 8
    assert up["points"][0]["speed_rpm"] == pytest.approx(280.0) and down["points"][0]["speed_rpm"] == pytest.approx(320.0)
    # no fold here: the up- and the down-sweep meet the same solutions
    assert up["points"][3]["alternating_rms_N_sun_planet"] == pytest.approx(
        down["points"][4]["alternating_rms_N_sun_planet"], rel=1e-6)
    assert all(p["stable"] for p in up["points"])
    assert len(doc["time_domain"]) == 2 and doc["time_domain"][0]["speed_rpm"] == pytest.approx(280.0)
    assert {o["key"] for o in doc["overrides"]} >= {"mesh.sun_planet.model", "carrier.bearing_to"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table(capsys):
    assert main(["steady", *SETUP, "--speed-rpm", "290:300:5"]) == 0
    out = capsys.readouterr().out
    assert "arclength:" in out and "f_m [Hz]" in out and "stable" in out


@pytest.mark.parametrize("args, message", [
    (["--speed-rpm", "300"], "--speed-rpm '300': expected A:B"),
    (["--speed-rpm=-10:10"], "of one sign"),
    (["--speed-rpm", "10:20:x"], "N must be an integer"),
    (["--speed-rpm", "10:20", "--set", "mesh.sun_planet.no_such_key=1"], "no_such_key"),
    (["--speed-rpm", "10:20", "--png", "picture.jpg"], "--png"),
])
def test_bad_input_exits_2_naming_the_argument(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["steady", *SETUP, *args]) == 2
    assert message in capsys.readouterr().err


def test_bad_number_is_refused_by_the_parser(capsys):
    with pytest.raises(SystemExit) as e:
        main(["steady", *SETUP, "--speed-rpm", "10:20", "--harmonics", "0"])
    assert e.value.code == 2
    assert "--harmonics" in capsys.readouterr().err


def test_vary_a_gear_set_key_at_one_speed(capsys):
    code = main(["steady", *SETUP, "--speed-rpm", "290", "--vary", "output_torque_Nm=3000:6000:4",
                 "--method", "sweep", "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    pts = doc["curves"]["sweep"]["points"]
    assert doc["parameter"] == "output_torque_Nm" and [p["parameter"] for p in pts] == [3000.0, 4000.0, 5000.0, 6000.0]
    assert all(p["speed_rpm"] == pytest.approx(290.0) for p in pts)


def test_vary_refuses_a_speed_range(capsys):
    assert main(["steady", *SETUP, "--speed-rpm", "280:300", "--vary", "output_torque_Nm=1000:2000"]) == 2
    assert "with --vary give one speed" in capsys.readouterr().err


def test_the_pictures_words_say_the_model_the_overrides_and_the_keys_unit():
    from types import SimpleNamespace

    from fmu_gearbox.cli.steady import _axis_label, _title
    from fmu_gearbox.physics.params import load_gearset

    gs = load_gearset("guo2014-pg-b")
    three_d = SimpleNamespace(three_d=True, housing="h.npz")
    assert _title(gs, three_d, [("a", 1), ("b", 2)], "300 rpm") == \
        f"{gs.name} (3-D, on a flexible housing), 2 keys set: 300 rpm"
    assert _title(gs, SimpleNamespace(three_d=False, housing=None), [], "5 N m") == f"{gs.name}: 5 N m"
    assert _axis_label("mesh.ring_planet.backlash_um") == "mesh.ring_planet.backlash_um [um]"
    assert _axis_label("output_torque_Nm") == "output torque [N m]"
