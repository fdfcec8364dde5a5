"""The win64 cross-check's comparison (fmu/crosscheck.compare) on hand-made runs, without wine:
an output at round-off of zero is measured against its unit's scale, a real difference still
fails and the message names the output."""

from fmu_gearbox.fmu.crosscheck import RELATIVE_TOLERANCE, HostRun, compare
from fmu_gearbox.fmu.variables import Var


def _run(outputs: dict[int, float]) -> HostRun:
    return HostRun(0, ["ok"], outputs, {}, "")


VARIABLES = [Var("sun.x", "Real", "output", "", unit="m"), Var("planet[1].tilt_x", "Real", "output", "", unit="m"),
             Var("count", "Real", "output", "")]


def test_an_output_at_round_off_of_zero_is_measured_against_its_units_scale():
    # the hdbt450 case: -9.5e-11 m whose last digits differ by 2e-9 of itself, beside 1e-5 m
    linux = _run({0: 1.0e-5, 1: -9.549618701450157e-11, 2: 3.0})
    windows = _run({0: 1.0e-5, 1: -9.549618680668235e-11, 2: 3.0})
    ok, note = compare(linux, windows, VARIABLES)
    assert ok, note
    # against its own size (no variables: every output its own scale) it fails, as before
    ok, note = compare(linux, windows)
    assert not ok and "output 1" in note


def test_a_real_difference_fails_and_names_the_output():
    linux = _run({0: 1.0e-5, 1: 2.0e-6, 2: 3.0})
    windows = _run({0: 1.0e-5, 1: 2.0e-6 * (1 + 1e3 * RELATIVE_TOLERANCE), 2: 3.0})
    ok, note = compare(linux, windows, VARIABLES)
    assert not ok
    assert "planet[1].tilt_x (value reference 1)" in note


def test_an_output_without_a_unit_is_its_own_scale():
    linux, windows = _run({0: 1.0, 2: 3.0}), _run({0: 1.0, 2: 3.0 * (1 + 10 * RELATIVE_TOLERANCE)})
    ok, note = compare(linux, windows, VARIABLES)
    assert not ok and "count" in note
