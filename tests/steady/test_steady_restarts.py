"""Curves that do not give up: a sweep whose first speed does not converge starts at the first
one that does (the speeds before it swept backwards from there, or reported as gaps), and the
arclength method resumes past a stop (a fresh point a step ahead, the stretch between a reported
gap).  The cases fail today's way for real -- Newton's method from every start at a speed of the
contact-loss resonance of seed 000's PG-B set-up (docs/steady-state.md) with 30 um of profile
error, the arclength corrector at the end of that contact loss -- and the points the curves have
past them are checked against the time-domain simulator (2 %, as test_gear.py's validation)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fmu_gearbox.cli.main import main
from fmu_gearbox.physics.steady import SteadyOptions, frequency_response, time_domain_response

PRESET = "guo2014-pg-b"
TORQUE_NM = 5000.0


def _overrides(profile_error_um=30.0, backlash_um=400.0 / 3.0):
    # bench_steady.py's set-up with 30 um instead of 10 um of profile error: the ring-planet
    # meshes lose up to a fifth of the mesh period around the 340 Hz resonance
    ov = {"carrier.bearing_to": "housing", "carrier.bearing_stiffness_N_per_m": 1.8947e9}
    for m in ("sun_planet", "ring_planet"):
        ov.update({f"mesh.{m}.model": "fourier", f"mesh.{m}.fourier_cos": [0.45],
                   f"mesh.{m}.profile_error_um": [profile_error_um], f"mesh.{m}.backlash_um": backlash_um})
    return ov


def _rpm(mesh_hz):
    return mesh_hz * 60.0 / 68.0      # ring held, carrier input: f_m = Z_r f_c


def _against_time_domain(points, overrides, peak_rtol=0.02):
    """Each point's alternating RMS and peak of the loaded mesh forces within 2 % of the
    simulator's (test_gear.py's validation: 512 steps a mesh period, 150 mesh periods from the
    static equilibrium -- a run-up, independent of every start the balance tried).  At H = 8 the
    balance's peak is truncated by up to 2.2 % here (0.6 % at H = 12): ``peak_rtol``."""
    for p in points:
        td = time_domain_response(PRESET, p.speed_rpm, TORQUE_NM, input_member="carrier", overrides=overrides,
                                  transient_periods=150, steps_per_mesh=512)
        assert td.periodic, p.mesh_frequency_Hz
        np.testing.assert_allclose(p.alternating_rms_N, td.alternating_rms_N, rtol=0.02)
        np.testing.assert_allclose(p.peak_N, td.peak_N, rtol=peak_rtol)


def _sweep(hz):
    speeds = [_rpm(f) for f in hz]
    return speeds, frequency_response(PRESET, speeds, TORQUE_NM, input_member="carrier", overrides=_overrides(),
                                      options=SteadyOptions(harmonics=8), method="sweep")


def test_a_first_speed_without_a_solution_is_reached_by_sweeping_back():
    """A down-sweep from 359.4 Hz (H = 8): Newton's method converges there from neither the
    linear-contact start nor a run-up (nor at 359.3 Hz), which made the sweep an error.  It starts
    at 359.2 Hz, the first speed that converges, and sweeps back up from there: both speeds are
    reached that way (in 4-5 iterations each), and every point is the simulator's orbit.
    (``swept_back`` lists only speeds whose starts from scratch failed: the old error's cause.  Until
    the Fourier tables were read by the cubic the same happened at 358 and 358.5 Hz on an up-sweep;
    there the balance at H = 8 now ends below 358.6 Hz, at the edge of the contact loss.)"""
    speeds, fr = _sweep([359.4, 359.3, 359.2])
    assert fr.not_converged == [] and fr.stopped == ""
    np.testing.assert_allclose(fr.speed_rpm, speeds, rtol=1e-15)       # the requested order
    np.testing.assert_allclose(fr.swept_back, [speeds[1], speeds[0]], rtol=1e-15)
    assert min(p.loss_fraction.max() for p in fr.points) > 0.01      # all in the contact loss
    _against_time_domain(fr.points, _overrides(), peak_rtol=0.03)
    doc = json.loads(json.dumps(fr.to_dict()))
    assert doc["swept_back"] == pytest.approx([speeds[1], speeds[0]])


def _captured_figure(monkeypatch):
    """The steady command's figure, kept when it is saved (the picture's lines are checked, not
    its pixels)."""
    from fmu_gearbox.review import figures

    kept = []
    original = figures.save

    def save(fig, png, *args, **kwargs):
        kept.append(fig)
        return original(fig, png, *args, **kwargs)

    monkeypatch.setattr(figures, "save", save)
    return kept


def _curve_lines(fig):
    """The x data of the curve's lines (the grey marks of the gaps excluded)."""
    return [np.asarray(line.get_xdata(), float) for line in fig.axes[0].lines if line.get_color() != "0.5"]


def test_a_first_speed_that_stays_without_a_solution_is_a_gap_in_the_json_and_the_picture(tmp_path, capsys,
                                                                                          monkeypatch):
    """A down-sweep from 359.5 Hz: the sweep back from 359 Hz (the first speed that converges)
    does not reach it either; it is a gap before the first point -- in the table, the JSON and
    the picture (a grey mark there, the lines from the first converged point on) -- and the
    points after it are the simulator's."""
    speeds, fr = _sweep([359.5, 359.0, 358.75])
    np.testing.assert_allclose(fr.speed_rpm, speeds[1:], rtol=1e-15)
    (miss,) = fr.not_converged
    assert miss.speed_rpm == speeds[0] and miss.index == 0 and fr.gaps() == [0] and miss.resumes_at is None
    for word in ("linear-contact start", "run-up", "swept back from", "the step subdivided"):
        assert word in miss.reason
    assert fr.swept_back == []
    doc = json.loads(json.dumps(fr.to_dict()))
    assert doc["not_converged"][0]["mesh_frequency_Hz"] == pytest.approx(359.5)
    assert doc["not_converged"][0]["index"] == 0 and doc["not_converged"][0]["resumes_at"] is None
    _against_time_domain(fr.points, _overrides(), peak_rtol=0.03)
    from fmu_gearbox.cli.steady import _print_curve, frequency_response_figure

    kept = _captured_figure(monkeypatch)
    frequency_response_figure([("sweep", fr)], [], "rms", tmp_path / "fr.png")
    marks = [line for line in kept[0].axes[0].lines if line.get_color() == "0.5"]
    assert len(marks) == 1 and np.allclose(marks[0].get_xdata(), 359.5)
    assert all(np.max(x) <= 359.0 + 1e-9 for x in _curve_lines(kept[0]))
    _print_curve("sweep", fr)
    out = capsys.readouterr().out
    assert "1 requested point not converged" in out and f"{speeds[0]:.6g} rpm (f_m 359.5 Hz)" in out


def _span(patch):
    """The x extent of an axvspan (a Rectangle in data x)."""
    x, w = patch.get_x(), patch.get_width()
    return min(x, x + w), max(x, x + w)


@pytest.mark.parametrize("hz, points", [((350.0, 370.0), 4), ((370.0, 340.0), 6)], ids=["up", "down"])
def test_arclength_resumes_past_a_stop_and_reaches_the_end(hz, points, tmp_path, monkeypatch, capsys):
    """Arclength at H = 8 over 350-370 Hz in 4 points (and 370-340 Hz in 6): the corrector does not
    converge at the smallest step near 358-360 Hz, where the contact loss ends, and the curve
    ended there (its `stopped`).  It now resumes a step ahead, reports the stretch between as a
    gap (JSON, the picture's lines broken and the stretch shaded) and reaches the end; the points
    past the gap are the simulator's orbits."""
    ov = _overrides()
    a, b = _rpm(hz[0]), _rpm(hz[1])
    fr = frequency_response(PRESET, (a, b), TORQUE_NM, input_member="carrier", overrides=ov,
                            options=SteadyOptions(harmonics=8), points=points)
    assert fr.stopped == ""
    assert (fr.speed_rpm[-1] - b) * np.sign(b - a) >= 0.0             # the end reached
    (gap,) = fr.not_converged
    # the stop today's curve ended at, reported rather than skipped
    assert "the corrector did not converge with the smallest step" in gap.reason
    assert 357.0 < gap.mesh_frequency_Hz < 361.0
    i = gap.index
    assert fr.points[i - 1].parameter == gap.parameter and fr.points[i].parameter == gap.resumes_at
    # one step ahead at most (1 / points of the range), the way the curve goes
    assert 0.0 < (gap.resumes_at - gap.parameter) * np.sign(b - a) <= abs(b - a) / points * (1 + 1e-9)
    doc = json.loads(json.dumps(fr.to_dict()))
    assert doc["not_converged"][0]["resumes_at"] == pytest.approx(gap.resumes_at)
    # the fresh point is the simulator's orbit, and the curve from it the solutions a sweep finds
    # at its speeds (to the few 1e-3 where both are accepted on a contact kink, docs/steady-state.md;
    # further into the contact loss of the down-sweep the simulator does not settle)
    after = fr.points[i:]
    _against_time_domain(after[:1], ov)
    sw = frequency_response(PRESET, [p.speed_rpm for p in after], TORQUE_NM, input_member="carrier", overrides=ov,
                            options=SteadyOptions(harmonics=8), method="sweep")
    assert len(sw.points) == len(after)
    for p, q in zip(after, sw.points):
        assert np.max(np.abs(q.alternating_rms_N - p.alternating_rms_N)) < 5e-3 * np.max(p.alternating_rms_N)
    # the picture: no line joins the stop and the fresh point, the stretch between is shaded
    from fmu_gearbox.cli.steady import frequency_response_figure

    kept = _captured_figure(monkeypatch)
    frequency_response_figure([("arclength", fr)], [], "rms", tmp_path / "arc.png")
    f_stop, f_resume = fr.points[i - 1].mesh_frequency_Hz, fr.points[i].mesh_frequency_Hz
    lo, hi = min(f_stop, f_resume), max(f_stop, f_resume)
    for x in _curve_lines(kept[0]):
        assert not (np.min(x) <= lo + 1e-9 and np.max(x) >= hi - 1e-9)
    assert any(np.allclose(_span(p), (lo, hi)) for p in kept[0].axes[0].patches)
    # the table: the gap from the stop to the fresh point, with its reason
    from fmu_gearbox.cli.steady import _print_curve

    _print_curve("arclength", fr)
    out = capsys.readouterr().out
    assert "1 gap where the continuation did not converge" in out and "stopped:" not in out
    assert f"{gap.speed_rpm:.6g} rpm (f_m {f_stop:.5g} Hz) to {fr.points[i].speed_rpm:.6g} rpm" in out


@pytest.mark.parametrize("method", ["sweep", "arclength"])
def test_no_speed_converging_exits_1_with_the_message(method, capsys):
    """1 kN m, 30 um of profile error and a 10 um backlash: the meshes lose contact over most of
    the period at every speed of 300-310 Hz and Newton's method converges from no start (H = 4):
    an error naming the range and what was tried, exit 1 (a method failure, not bad input)."""
    ov = _overrides(backlash_um=10.0)
    args = ["steady", PRESET, "--input", "carrier", "--output-torque-Nm", "1000", "--harmonics", "4",
            *[a for k, v in ov.items() for a in ("--set", f"{k}={v}")],
            "--speed-rpm", f"{_rpm(300.0)}:{_rpm(310.0)}:2", "--method", method]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "Newton's method converged" in err and "linear-contact start and a run-up" in err
    assert f"{_rpm(300.0):g}" in err and f"{_rpm(310.0):g}" in err
    assert "Traceback" not in err


def test_an_arclength_start_without_a_solution_is_found_ahead_and_traced_back():
    """Arclength from 358 Hz down to 350 Hz (H = 8): Newton's method converges at 358 Hz from no
    start (the curve's start: an error until now).  A step ahead (356 Hz) it does; the curve is
    traced back from there towards 358 Hz, up to where its corrector stops (the corner at
    357.94 Hz, as above), and on to the end.  What it did not reach is a gap before the first
    point; the fresh point is the simulator's orbit."""
    a, b = _rpm(358.0), _rpm(350.0)
    fr = frequency_response(PRESET, (a, b), TORQUE_NM, input_member="carrier", overrides=_overrides(),
                            options=SteadyOptions(harmonics=8), points=4)
    assert fr.stopped == "" and fr.speed_rpm[-1] <= b
    (gap,) = fr.not_converged
    assert gap.index == 0 and gap.parameter == a and gap.resumes_at == fr.points[0].parameter
    assert "at the curve's start" in gap.reason and "traced back" in gap.reason
    assert 357.0 < fr.points[0].mesh_frequency_Hz < 358.0           # traced back most of the way
    (fresh,) = [p for p in fr.points if abs(p.parameter - _rpm(356.0)) < 1e-9 * b]
    _against_time_domain([fresh], _overrides())


def test_arclength_in_a_stiffness_key_does_not_take_a_peak_for_a_corner():
    """Continuation in the ring-planet mesh stiffness from 2e9 to 1.5e10 N/m in 3 points at
    101 Hz (seed 000's steady set-up, no contact loss: the forces are smooth everywhere).  A step
    of a third of the range changes that stiffness by 35-90 %, which moves the forces' Jacobian
    by 0.37-0.5 of its largest entry -- past JACOBIAN_JUMP without any contact switching -- and
    the turns across the response's peak near 7.2e9 N/m were taken for corners: 6 points, the
    curve drawn through them up to 11 % off a sweep of the key and 3.6 % within 10 % of the peak.
    The Jacobian at a step's midpoint is the mean of its ends' here (a stiffness enters it
    linearly), so these are no corners now: 31 points, the curve drawn through them within 0.4 %
    of the sweep wherever the sweep is within 10 % of its peak (the test holds 1 %)."""
    from fmu_gearbox.physics.steady.api import parameter_response
    from fmu_gearbox.validation.claims.seed000_steady import Setup

    setup = Setup()
    key = "mesh.ring_planet.stiffness_N_per_m"
    args = dict(input_member="carrier", overrides=setup.overrides, options=SteadyOptions(harmonics=8))
    fr = parameter_response(PRESET, key, (2e9, 1.5e10), setup.rpm(101.0), setup.torque_Nm, points=3, **args)
    assert fr.stopped == "" and fr.not_converged == []
    assert max(p.loss_fraction.max() for p in fr.points) == 0.0
    values = list(np.linspace(4e9, 1.1e10, 29))
    sw = parameter_response(PRESET, key, values, setup.rpm(101.0), setup.torque_Nm, method="sweep", **args)
    truth = sw.alternating_rms_N[:, 1, 0]
    near = truth >= 0.9 * truth.max()
    assert not near[0] and not near[-1]                      # the peak inside the sweep
    drawn = np.interp(np.array(values)[near], fr.parameter, fr.alternating_rms_N[:, 1, 0])
    assert np.max(np.abs(drawn / truth[near] - 1.0)) < 0.01
