"""The power balance's reference (results.balance_error): the residual W_ext + W_param - W_diss - dE over
the largest energy flow of the window, which is the input work when the stage is loaded.

The case that prompted it: guo2014-pg-a in 3-D with misaligned bores and no load torque.  Its sun takes
~1e-13 J of shaft work while the bores' motion dissipates and stores joules, so the balance relative to
the input work read -5.55 or -1.7e9 on a run whose energy closes to 1e-4 of its flows.  Below
VANISHING_INPUT_SHARE of the largest other flow the input work gives way to that flow.  The bookkeeping
holds every term (the twins' balance, tests/physics/test_reference_3d.py); only the ratio was wrong.
"""

from __future__ import annotations

import json
import math

import pytest

from fmu_gearbox.cli.main import main
from fmu_gearbox.physics.dynamics.results import VANISHING_INPUT_SHARE, balance_error, balance_note

BORES = ["--set", "three_d.sun.bore_tilt_x_urad=300", "--set", "three_d.ring.bore_offset_y_um=20",
         "--set", "three_d.ring.bore_tilt_y_urad=250", "--set", "three_d.carrier.bore_tilt_y_urad=-400",
         "--set", "three_d.carrier.bore_offset_x_um=10"]


@pytest.mark.parametrize("terms", [
    (100.0, 0.4, 0.0, 99.0, 0.5),                     # loaded: 100 J in, 99 J dissipated
    (66.0, 5636.0, 217.0, 5953.0, -64.0),             # the hammering run: 1 % of the flow in, still the basis
    (1.0, 0.0, 0.0, 1.0 / VANISHING_INPUT_SHARE, 0.0),   # at the threshold
])
def test_a_balance_with_shaft_work_to_speak_of_is_relative_to_the_input_work(terms):
    out = balance_error(*terms)
    w_in, w_ext, w_param, w_diss, d_e = terms
    assert out["power_balance_basis"] == "input work"
    assert out["power_balance_error"] == pytest.approx((w_ext + w_param - w_diss - d_e) / w_in, rel=1e-14)
    assert balance_note({**out, "input_work_J": w_in}) is None


@pytest.mark.parametrize("terms, basis, scale", [
    ((1e-13, 7e-4, 0.0, 4.355, -4.354), "dissipated work", 4.355),
    ((1e-3, 2.0, 0.0, 0.5, 1.5), "external work", 2.0),
    ((0.99, 0.0, 0.0, 1.0 / VANISHING_INPUT_SHARE, 0.0), "dissipated work", 1.0 / VANISHING_INPUT_SHARE),
    ((1e-3, 0.0, 0.0, 0.1, -3.0), "stored energy change", 3.0),
    ((1e-3, 0.0, 5.0, 1.0, 4.0), "stiffness-variation work", 5.0),
])
def test_little_input_work_measures_the_balance_against_the_largest_flow(terms, basis, scale):
    w_in, w_ext, w_param, w_diss, d_e = terms
    out = balance_error(*terms)
    assert out["power_balance_basis"] == basis
    residual = w_ext + w_param - w_diss - d_e
    assert out["power_balance_residual_J"] == pytest.approx(residual, rel=1e-14)
    assert out["power_balance_error"] == pytest.approx(residual / scale, rel=1e-14)
    # never larger than the ratio over the input work, and bounded by the terms it sums: |r| <= 4 scale
    assert abs(out["power_balance_error"]) <= min(abs(residual / w_in), 4.0)
    note = balance_note({**out, "input_work_J": w_in})
    assert basis in note and f"{scale:.3g} J" in note


def test_no_shaft_work_is_no_balance():
    out = balance_error(0.0, -0.034, 0.0, 0.022, -0.056)
    assert math.isnan(out["power_balance_error"]) and out["power_balance_basis"] is None
    assert "no shaft work" in balance_note(out)


def _simulate(capsys, *args):
    code = main(["simulate", "guo2014-pg-a", "--3d", "--output-torque-Nm", "0", "--json", *args])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out), captured.err


def test_an_unloaded_misaligned_run_gets_a_sane_balance_and_no_warning(capsys):
    """Misaligned bores on an unloaded stage at 20 rpm: the shafts do next to no work (under the line
    spring's partial face contact, whose start is the distributed law's equilibrium, the members' works
    are -2e-13 J and less, so the input work, their positive part, is 0: no balance, said so; under the
    old law's linear start 2e-13 J in, judged against the largest flow).  Either way the energy closes
    against the joules that move (measured 1.8e-5 of the dissipated work) and nothing is warned about."""
    doc, err = _simulate(capsys, "--speed-rpm", "20", "--duration", "0.05", *BORES)
    power = doc["power"]
    assert 0.0 <= power["input_work_J"] < 1e-9 * power["dissipated_J"]    # the vanishing denominator
    if power["input_work_J"] > 0.0:
        assert power["power_balance_basis"] != "input work" and "little shaft work" in power["note"]
        assert abs(doc["power_balance_error"]) < 1e-3
        assert doc["power_balance_error"] == power["power_balance_error"]
    else:
        assert power["power_balance_basis"] is None and "no shaft work" in power["unavailable"]
    assert abs(power["power_balance_residual_J"]) < 1e-3 * power["dissipated_J"]
    assert "warning" not in err


def test_the_unloaded_run_the_contact_gated_tilting_spring_left_unresolved_now_closes(capsys):
    """The carrier's tilted bore rattles an unloaded stage at 1000 rpm.  Under the old law the
    contact-gated tilting mesh spring's energy jumped by hundreds of J at each touch (558 J in, the
    balance missed by 3.7 kJ, and the warning named --max-omega-h); the line spring's partial face
    contact (docs/three-d-dynamics.md) is continuous in its energy, so the same run closes (measured
    6.2e-5 of its basis) and is not warned about (docs/guard-rails.md)."""
    doc, err = _simulate(capsys, "--speed-rpm", "1000", "--duration", "0.01",
                         "--set", "three_d.carrier.bore_tilt_y_urad=-400")
    assert doc["power"]["power_balance_basis"] is not None
    assert abs(doc["power_balance_error"]) < 1e-3
    assert "power balance" not in err.lower()
