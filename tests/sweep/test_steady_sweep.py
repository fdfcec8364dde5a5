"""Sweeps of periodic steady states ([run] kind = "steady", sweep/steady.py): each point a
harmonic-balance solve in a worker's run process, on a LocalCluster.

* the table's metrics are those of a direct ``steady_state`` call at the same point, to 1e-9,
  and two different points give different numbers;
* a bad spec is refused before any solve, each problem naming the file, table and key (the CLI
  exits 2).
"""

from __future__ import annotations

import pytest

from fmu_gearbox.cli.main import main
from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.steady import SteadyOptions, steady_state
from fmu_gearbox.sweep import load_spec, run_sweep

# seed 000's PG-B stage in its published topology, a smooth stiffness wave (docs/steady-state.md)
FIXED = {"carrier.bearing_to": "housing", "mesh.sun_planet.model": "fourier", "mesh.ring_planet.model": "fourier",
         "mesh.sun_planet.fourier_cos": [0.3], "mesh.ring_planet.fourier_cos": [0.3]}


def _toml(v) -> str:
    return f'"{v}"' if isinstance(v, str) else repr(v)


def spec_text(grid: str, metrics: str = '["steady.alternating_rms_N.ring_planet", "steady.peak_N.sun_planet[1]", '
                                         '"steady.stable", "steady.max_multiplier", "steady.mesh_frequency_Hz"]',
              steady: str = 'gearset = "guo2014-pg-b"\ninput_member = "carrier"\noutput_torque_Nm = 5000.0\n'
                            'speed_rpm = 300.0\nharmonics = 6\n', extra: str = "") -> str:
    fixed = "".join(f'"{k}" = {_toml(v)}\n' for k, v in FIXED.items())
    return (f'name = "steady"\nmetrics = {metrics}\n{extra}[run]\nkind = "steady"\n'
            f'[steady]\n{steady}[fixed]\n{fixed}[grid]\n{grid}')


def test_a_steady_sweep_gives_the_direct_solves_at_its_points(write_spec, tmp_path):
    spec = load_spec(write_spec(spec_text('"steady.speed_rpm" = [290.0, 310.0]\n'
                                          '"mesh.ring_planet.backlash_um" = [100.0, 200.0]\nmode = "zip"\n')))
    res = run_sweep(spec, tmp_path / "out", workers=1, progress=False, plot=False)
    assert [r["status"] for r in res.rows] == ["ok", "ok"], [r["error"] for r in res.rows]
    for point, row in zip(res.points, res.rows):
        speed, backlash = point.values["steady.speed_rpm"], point.values["mesh.ring_planet.backlash_um"]
        s = steady_state("guo2014-pg-b", speed, 5000.0, input_member="carrier",
                         overrides={**FIXED, "mesh.ring_planet.backlash_um": backlash},
                         options=SteadyOptions(harmonics=6))
        for i in range(3):
            assert row[f"steady.alternating_rms_N.ring_planet[{i + 1}]"] == pytest.approx(
                s.alternating_rms_N[1, i], rel=1e-9, abs=0.0)
        assert row["steady.peak_N.sun_planet[1]"] == pytest.approx(s.peak_N[0, 0], rel=1e-9, abs=0.0)
        assert row["steady.max_multiplier"] == pytest.approx(s.stability.max_modulus, rel=1e-9, abs=0.0)
        assert row["steady.stable"] == s.stable
        # the mesh frequency of the point's own speed: Z_r (n_c - n_r) / 60 with the ring held
        assert row["steady.mesh_frequency_Hz"] == pytest.approx(68 * speed / 60, rel=1e-12)
    a, b = res.rows
    assert abs(a["steady.alternating_rms_N.ring_planet[1]"] / b["steady.alternating_rms_N.ring_planet[1]"] - 1) > 1e-3


@pytest.mark.parametrize("grid,metrics,steady,extra,fragments", [
    ('"steady.speed_rpm" = [290.0]\n', None, 'gearset = "guo2014-pg-b"\noutput_torque_Nm = 5000.0\nharmonic = 6\n', "",
     ["[steady]: unknown key 'harmonic' (did you mean 'harmonics'?)"]),
    ('"steady.speed_rpm" = [290.0]\n', None, 'gearset = "guo2014-pg-b"\n', "",
     ["[steady] output_torque_Nm is required"]),
    ('"steady.speed_rpm" = [290.0]\n', None, None, 'system = "helicopter_loop"\nstop_time_s = 0.1\n',
     ["'system' belongs to a co-simulation sweep", "'stop_time_s' belongs to a co-simulation sweep"]),
    ('"steady.speed_rpm" = [290.0]\n', None, 'gearset = "guo2014-pg-b"\noutput_torque_Nm = 5000.0\nharmonics = 0\n',
     "", ["[steady]: harmonics: must be an integer between 1 and 400, got 0"]),    ('"steady.speed_rpm" = [290.0]\n', None, 'gearset = "guo2014-pg-b"\noutput_torque_Nm = 5000.0\nthree_d = "yes"\n'
     'housing = "casing.npz"\n', "", ["[steady]: three_d must be true or false, got 'yes'",
                                       "[steady]: housing: no such file"]),
])
def test_bad_steady_specs_are_refused_when_read(write_spec, grid, metrics, steady, extra, fragments):
    kwargs = {k: v for k, v in (("metrics", metrics), ("steady", steady), ("extra", extra)) if v is not None}
    path = write_spec(spec_text(grid, **kwargs))
    with pytest.raises(ParameterError) as err:
        load_spec(path)
    assert len(err.value.problems) == len(fragments), err.value.problems
    for problem, fragment in zip(err.value.problems, fragments):
        assert problem.startswith(str(path)) and fragment in problem, problem


@pytest.mark.parametrize("grid,metrics,fragment", [
    ('"mesh.ring_planet.backlash" = [100.0]\n', None, "backlash"),                 # a gear-set key that is none
    ('"steady.speed_rpm" = [290.0, 0.0]\n', None, "point(s) 1 of 2"),                 # no period at 0 rpm
    ('"steady.speed_rpm" = [290.0]\n', '["steady.peak_N.sun_planet[4]"]', "index [4] out of range (1..3"),
    ('"steady.speed_rpm" = [290.0]\n', '["steady.alternating_rms"]', "has no 'alternating_rms' there"),
])
def test_bad_keys_points_and_metrics_are_refused_before_any_solve(write_spec, tmp_path, capsys, grid, metrics,
                                                                 fragment):
    path = write_spec(spec_text(grid, **({"metrics": metrics} if metrics else {})))
    with pytest.raises(ParameterError) as err:
        run_sweep(load_spec(path), tmp_path / "out", workers=1, progress=False, plot=False)
    assert any(p.startswith(str(path)) and fragment in p for p in err.value.problems), err.value.problems
    assert not (tmp_path / "out" / "results.parquet").exists()
    # the command: exit 2, the message on stderr, no traceback
    assert main(["sweep", str(path), "--out", str(tmp_path / "cli"), "--quiet", "--no-plots"]) == 2
    captured = capsys.readouterr().err
    assert fragment in captured and "Traceback" not in captured


def test_a_bool_metric_comes_back_from_a_csv_table_as_a_bool(tmp_path):
    from fmu_gearbox.sweep.table import ResultTable
    table = ResultTable(tmp_path, "csv")
    table.append({"run_id": "a", "index": 0, "status": "ok", "steady.stable": True, "steady.max_multiplier": 0.98})
    table.append({"run_id": "b", "index": 1, "status": "ok", "steady.stable": False, "steady.max_multiplier": 2.05})
    table.close()
    rows = ResultTable(tmp_path, "csv").latest()
    assert rows["a"]["steady.stable"] is True and rows["b"]["steady.stable"] is False
    assert rows["b"]["steady.max_multiplier"] == 2.05


def test_a_3d_steady_sweep_solves_the_3d_model(write_spec, tmp_path):
    """[steady] three_d = true: the point is the direct 3-D solve's, and the summary's coordinates
    are the 3-D model's 6 (N + 3) -- vibration_rms[36] exists for three planets, which the planar
    model's 18 coordinates do not have (refused before any solve there)."""
    steady = ('gearset = "guo2014-pg-b"\ninput_member = "carrier"\noutput_torque_Nm = 5000.0\nharmonics = 6\n'
              'three_d = true\n')
    metrics = ('["steady.alternating_rms_N.ring_planet[1]", "steady.max_multiplier", "steady.vibration_rms[36]", '
               '"steady.grazing", "steady.kink", "steady.residual"]')
    spec = load_spec(write_spec(spec_text('"steady.speed_rpm" = [300.0]\n', metrics=metrics, steady=steady)))
    res = run_sweep(spec, tmp_path / "out", workers=1, progress=False, plot=False)
    assert [r["status"] for r in res.rows] == ["ok"], [r["error"] for r in res.rows]
    s3 = steady_state("guo2014-pg-b", 300.0, 5000.0, input_member="carrier", overrides=FIXED,
                      options=SteadyOptions(harmonics=6), three_d=True)
    row = res.rows[0]
    assert row["steady.alternating_rms_N.ring_planet[1]"] == pytest.approx(s3.alternating_rms_N[1, 0], rel=1e-9, abs=0.0)
    assert row["steady.max_multiplier"] == pytest.approx(s3.stability.max_modulus, rel=1e-9, abs=0.0)
    assert row["steady.vibration_rms[36]"] == pytest.approx(s3.vibration_rms[35], rel=1e-9, abs=0.0)
    assert row["steady.grazing"] is s3.grazing is False    # no contact change at this point
    assert row["steady.kink"] is s3.kink is False          # a root: its residual far below the kink's
    # the residual at Newton's last iterate: round-off sized, not reproducible to digits
    assert 0.0 <= row["steady.residual"] < 1e-6 and 0.0 <= s3.residual < 1e-6
    planar = write_spec(spec_text('"steady.speed_rpm" = [300.0]\n', metrics=metrics,
                                  steady=steady.replace("three_d = true\n", "")))
    with pytest.raises(ParameterError) as err:
        run_sweep(load_spec(planar), tmp_path / "out2", workers=1, progress=False, plot=False)
    assert any("vibration_rms[36]" in p for p in err.value.problems), err.value.problems
