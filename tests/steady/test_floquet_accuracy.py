"""SteadyOptions.floquet_accuracy: 'verdict' (a coarse monodromy first, kept where its largest
modulus is below 1 - floquet.COARSE_MARGIN and no contact changes) against 'full' (today's groups
everywhere) -- the same verdicts, the same solutions, and where the point is refined the same
multipliers (docs/steady-state.md "Speed", the fifth round)."""

import numpy as np
import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.steady import SteadyOptions, frequency_response
from fmu_gearbox.physics.steady import api
from fmu_gearbox.physics.steady.floquet import COARSE_MARGIN

# seed 000's PG-B as in benchmarks/bench_steady.py: a 45 % stiffness wave, 10 um profile error,
# a third of the nominal backlash -- the ring-planet meshes lose contact near 340 Hz
OV = {"carrier.bearing_to": "housing", "carrier.bearing_stiffness_N_per_m": 1.8947e9}
for _m in ("sun_planet", "ring_planet"):
    OV.update({f"mesh.{_m}.model": "fourier", f"mesh.{_m}.fourier_cos": [0.45],
               f"mesh.{_m}.profile_error_um": [10.0], f"mesh.{_m}.backlash_um": 400.0 / 3.0})
# mesh frequencies [Hz]: seed 000's range, and across the onset of the contact loss
MESH_HZ = [40.0, 90.0, 300.0, 338.0, 342.0, 346.0]


def _curve(accuracy: str, speeds_hz=MESH_HZ):
    return frequency_response("guo2014-pg-b", [f * 60.0 / 68.0 for f in speeds_hz], 5000.0,
                              options=SteadyOptions(harmonics=8, floquet_accuracy=accuracy), method="sweep",
                              input_member="carrier", overrides=OV)


@pytest.fixture(scope="module")
def both():
    return _curve("full"), _curve("verdict")


def test_verdict_mode_judges_as_the_full_analysis(both):
    full, verdict = both
    assert len(full.points) == len(verdict.points) == len(MESH_HZ)
    coarse = np.array([p.stability.coarse for p in verdict.points])
    loss = np.array([p.loss_fraction.max() > 0 for p in verdict.points])
    # the set-up has both kinds of point: smooth ones judged coarsely, contact-loss ones refined
    assert coarse.any() and loss.any()
    assert not np.any(coarse & loss)
    assert not any(p.stability.coarse for p in full.points)
    np.testing.assert_array_equal(verdict.stable, full.stable)
    # the solutions are the same to the bit (the coarse analysis hands Newton's method the same
    # fresh Jacobians), and so are the multipliers wherever the point was refined
    for a, b, c in zip(full.points, verdict.points, coarse):
        np.testing.assert_array_equal(a.coefficients, b.coefficients)
        np.testing.assert_array_equal(a.alternating_rms_N, b.alternating_rms_N)
        if not c:
            np.testing.assert_array_equal(a.stability.multipliers, b.stability.multipliers)
    # where accepted: the coarse modulus far inside the margin it was accepted by (the design's
    # safety factor of at least 10 on the coarse discretisation's error), and below 1 - margin
    d = np.abs(verdict.max_multiplier - full.max_multiplier)[coarse]
    assert d.max() < COARSE_MARGIN / 10.0
    assert np.all(verdict.max_multiplier[coarse] < 1.0 - COARSE_MARGIN)


def test_a_point_near_the_unit_circle_is_refined(monkeypatch):
    """With the margin widened past a smooth point's largest modulus the same point counts as near
    |mu| = 1: the coarse analysis is not kept, today's groups judge it -- the full path's numbers."""
    full = _curve("full", MESH_HZ[:2])
    lead = full.max_multiplier                      # 40 and 90 Hz: no contact loss
    assert np.all(lead < 1.0 - COARSE_MARGIN) and lead[1] > lead[0] + 2e-3
    monkeypatch.setattr(api, "COARSE_MARGIN", 1.0 - lead[1] + 1e-3)
    again = _curve("verdict", MESH_HZ[:2])
    assert again.points[0].stability.coarse          # 40 Hz: still below 1 - margin
    refined = again.points[1].stability
    assert not refined.coarse
    np.testing.assert_array_equal(refined.multipliers, full.points[1].stability.multipliers)


def test_the_option_is_checked_by_name():
    with pytest.raises(ParameterError, match="floquet_accuracy"):
        SteadyOptions(floquet_accuracy="fast").check()
