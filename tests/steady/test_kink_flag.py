"""Orbits accepted on a contact kink are marked (SteadyState.kink, ``residual``): Newton's method
that cycles across a sample's contact change with steps below the kink tolerance takes its best
iterate, which is not a root of the balance -- the mark says so in the API, the JSON, the table
and the picture.  The check is behavioural: a marked orbit, given to Newton's method again, does
not converge to the tolerance; an unmarked one is a root already."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fmu_gearbox as fg
from fmu_gearbox.cli.main import main
from fmu_gearbox.physics.steady.balance import KINK_RESIDUAL

from .test_subharmonic import BACKLASH as KEY, GEAR

# seed 000's PG-B at 341 Hz with the ring-planet backlash closing from 4.5 to 3.5 um (the set-up of
# the period-doubling tests): the back flanks come into contact, and at H = 8 the sweep accepts
# two orbits on a kink (4.0 and 3.75 um)
VALUES = [4.5, 4.25, 4.0, 3.75, 3.5]


@pytest.fixture(scope="module")
def band():
    return fg.parameter_response("guo2014-pg-b", KEY, VALUES, 300.88, 5000.0, input_member="carrier", overrides=GEAR,
                                 options=fg.SteadyOptions(harmonics=8), method="sweep")


def test_marked_orbits_are_not_roots_and_unmarked_ones_are(band):
    hb = band._problem.hb
    assert band.kink.any() and not band.kink.all()
    for pt in band.points:
        z = hb.rescale(pt.coefficients)
        _, _, rep = hb.solve(z, pt.parameter, max_iter=40)
        if pt.kink:
            assert pt.residual > KINK_RESIDUAL
            # Newton's method from it cycles on the kink again (or fails): not a root to tol
            assert rep.kink or not rep.converged, pt.parameter
        else:
            assert pt.residual < 0.1 * KINK_RESIDUAL
            assert rep.converged and not rep.kink and rep.iterations <= 3, pt.parameter


def test_an_independent_solver_finds_no_root_at_a_marked_orbit(band):
    """Not a root Newton's method missed: MINPACK's Levenberg-Marquardt (scipy) from a marked orbit
    stalls at the same residual -- a local minimum of the residual's norm, not a zero."""
    from scipy.optimize import root

    hb = band._problem.hb
    marked = [pt for pt in band.points if pt.kink]
    for pt in marked:
        def residual(z, p=pt.parameter):
            return hb.evaluate(z, p, jacobian=False).R

        def jacobian(z, p=pt.parameter):
            return hb.evaluate(z, p).J

        sol = root(residual, hb.rescale(pt.coefficients), jac=jacobian, method="lm",
                   options={"xtol": 1e-12, "ftol": 1e-14})
        assert float(np.max(np.abs(residual(sol.x)))) > 0.5 * pt.residual


def test_a_curve_without_contact_changes_has_no_marked_orbit():
    ov = {k: v for k, v in GEAR.items() if "profile_error" not in k}
    fr = fg.frequency_response("guo2014-pg-b", (40.0, 60.0), 5000.0, input_member="carrier", overrides=ov,
                               options=fg.SteadyOptions(harmonics=8), points=6, method="sweep")
    assert not fr.kink.any()
    assert max(p.residual for p in fr.points) < 0.1 * KINK_RESIDUAL


def test_the_mark_in_the_json_and_the_table(capsys):
    args = ["steady", "guo2014-pg-b", "--input", "carrier", "--output-torque-Nm", "5000", "--speed-rpm", "300.88",
            "--harmonics", "8", "--method", "sweep", "--vary", f"{KEY}={VALUES[0]}:{VALUES[-1]}:{len(VALUES)}"]
    for key, value in GEAR.items():
        args += ["--set", f"{key}={json.dumps(value) if isinstance(value, list) else value}"]
    assert main(args + ["--json"]) == 0
    points = json.loads(capsys.readouterr().out)["curves"]["sweep"]["points"]
    assert any(p["kink"] for p in points) and all((p["residual"] > KINK_RESIDUAL) == p["kink"] for p in points)
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "kink^" in out and "orbits accepted on a contact kink" in out
