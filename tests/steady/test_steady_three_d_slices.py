"""Face-sliced meshes in the harmonic balance's stability analysis (docs/steady-state.md, "Face-sliced
meshes"): each slice a nonsmooth element of its own (saltation.gear_slice_contacts,
gear_saltations, gear_margins).

Truths: the line spring where the slices are the line spring (an untilted spur set: every slice of
a flank opens and closes at the same instant, and the equations are the line spring's and its
tilting spring's), and the time domain (two Simulator runs from the orbit, one displaced:
perturbation_growth) where the slices lift off one by one while the mesh still carries load.
"""

from __future__ import annotations

import numpy as np
import pytest

from fmu_gearbox.physics.steady import SteadyOptions, perturbation_growth, steady_state
from fmu_gearbox.physics.steady import saltation as S

from ..physics.test_dynamics3d import three_d_doc


def _doc(slices, helix_deg=0.0, lead_um=0.0):
    d = three_d_doc(3, helix_deg, sun_planet={"lead_slope_error_um": lead_um},
                    ring_planet={"lead_slope_error_um": lead_um})
    d["three_d"]["face_slices"] = slices
    return d


def _wave(amplitude):
    return {f"mesh.{m}.{k}": v for m in ("sun_planet", "ring_planet")
            for k, v in (("model", "fourier"), ("fourier_cos", [amplitude]))}


def _jumps_of(monkeypatch):
    """Record the saltations gear_saltations makes (their L summed per sample interval)."""
    seen = []
    real = S.jumps

    def spy(*args, **kw):
        out = real(*args, **kw)
        seen.append(out)
        return out

    monkeypatch.setattr(S, "jumps", spy)
    return seen


def test_untilted_slices_cross_together_and_give_the_line_springs_saltations(monkeypatch):
    """A spur set without lead error at 14000 rpm, 100 N m, 45 % stiffness wave: the sun flanks lose
    contact for 8 % of the period, the faces do not tilt, so all 4 slices of a flank open and close
    at the same instant -- one surface (saltation.merge_face_slices), whose saltation is the line
    spring's.  Per interval the summed saltation matrices agree with the line spring's to 1e-6 of
    the largest (measured 2.3e-9), and the six largest multipliers to 1e-5 (the line spring groups
    samples the sliced analysis takes alone: measured 2.3e-6).  Each slice saltated
    separately instead (no merge) the monodromy is wrong by orders of magnitude (|mu| ~ 1e31):
    the states beside a crossing straddle the other three slices' surfaces."""
    wave = _wave(0.45)
    opts = SteadyOptions(harmonics=6)
    seen = _jumps_of(monkeypatch)
    line = steady_state(_doc(0), 14000.0, 100.0, fixed_member="ring", overrides=wave, options=opts, three_d=True)
    line_jumps = [j for j in seen[-1] if j.L is not None]
    sliced = steady_state(_doc(4), 14000.0, 100.0, fixed_member="ring", overrides=wave, options=opts,
                          three_d=True)
    slice_jumps = [j for j in seen[-1] if j.L is not None]
    assert line.converged and sliced.converged and sliced.loss_fraction.max() > 0.05
    assert len(slice_jumps) == len(line_jumps) > 0

    def per_interval(js):
        out = {}
        for j in js:
            out[j.k] = out.get(j.k, 0.0) + j.L
        return out

    a, b = per_interval(line_jumps), per_interval(slice_jumps)
    assert sorted(a) == sorted(b)
    # the re-entries' (a damper's jump c_m w: |L| ~ 3e5 /s); the losses' are nil (through the
    # clamp, a continuous force: |L| ~ 1e-4, the extrapolations' round-off)
    scale = max(np.linalg.norm(L) for L in a.values())
    assert scale > 1e3
    for k in a:
        assert np.linalg.norm(b[k] - a[k]) <= 1e-6 * scale
    mu_line = np.sort(np.abs(line.stability.multipliers))[::-1][:6]
    mu_sliced = np.sort(np.abs(sliced.stability.multipliers))[::-1][:6]
    np.testing.assert_allclose(mu_sliced, mu_line, rtol=0, atol=1e-5)
    assert sliced.stable == line.stable


# measured (benchmarks/floquet_face_slices.py): sampled |mu| / without the slices' saltations /
# time domain: 3000 rpm 0.9830 / 0.9922 / 0.9782, 5000 rpm 0.9789 / 0.9789 / 0.9785,
# 8000 rpm 1.0212 / 1.0142 / 1.0212, 12000 rpm 1.0366 / 1.0362 / 1.0346
@pytest.mark.parametrize("rpm", [3000.0, 5000.0, 8000.0, 12000.0])
def test_slices_lifting_one_by_one_against_the_time_domain(rpm):
    """A 15 deg helical set with a 20 um lead slope error at 300 N m and a 30 % stiffness wave: part
    of the face is out of contact (K_Hbeta > 1, partial contact), and over the period single
    slices lift off and re-enter while every flank carries load (no mesh-force loss: the flanks'
    contact state never changes; only the slices' does).  The largest Floquet multiplier against
    the separation rate of two Simulator runs from the orbit (512 Verlet steps a mesh, periods
    40-160 fitted): the same verdict and within 6e-3 (measured 1e-4 to 4.8e-3; without the
    slices' saltations 1.4e-2 off at 3000 rpm and 7e-3 at 8000 rpm)."""
    s = steady_state(_doc(4, 15.0, 20.0), rpm, 300.0, fixed_member="ring", overrides=_wave(0.3),
                     options=SteadyOptions(harmonics=4), three_d=True)
    assert s.converged and s.loss_fraction.max() == 0.0
    g = s._system
    T = g.period(s.speed_rpm)
    t = np.arange(256) * (T / 256)
    x, v = S.fourier_orbit(s.harmonic_indices, s.coefficients, T)(t)
    d, _ = S.gear_slice_compressions(g, t, x, v, s.speed_rpm)
    assert np.any(np.any(d > 0.0, axis=0) & np.any(d <= 0.0, axis=0))     # some slice changes contact
    assert not s.stability.grazing
    rate, _ = perturbation_growth(s, eps=1e-3, periods=160, steps_per_mesh=512, fit=(40, None), seed=1)
    mu = s.stability.max_modulus
    assert (mu < 1.0) == (rate < 1.0)
    assert mu == pytest.approx(rate, abs=6e-3)
