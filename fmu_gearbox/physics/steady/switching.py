"""The period-2T branch of a frequency-response (or parameter-response) curve at its period
doublings, and the bifurcating branch (same period) at its branch points, as records:
``switch_branch(curve, index)`` for one, ``follow_period_doublings(curve)`` /
``follow_branch_points(curve)`` for all (frequency_response(follow_period_doubling=True,
follow_branch_points=True)).  The numerics are branching.py's; this module makes the records
(api.Problem on the doubled period: statistics, Floquet multipliers and ``periods`` over 2T; at a
branch point the curve's own problem) and says in words where no other orbit was found."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np

from ...errors import ParameterError, SimulationError
from .blas_threads import single_blas_thread
from .branching import (branch_point_direction, departure_from, doubling_direction, embed, follow,
                        follow_bifurcating, odd_fraction, start_branch_point, start_subharmonic)
from .branching import AMPLITUDES
from .resume import ARC_STEP

MAX_BRANCH_POINTS = 20      # x the curve's points: the 2T branch's budget


def _grazing_words(stable, unstable) -> str:
    """The clause a failed branch start adds where either point beside the bifurcation grazes."""
    return ("; the point is grazing (its multipliers are not to be trusted)"
            if unstable.grazing or stable.grazing else "")


def _bracket(curve, index, branch_points: bool = False):
    """(the point on the unstable side, the one on the stable side) of the stability change whose
    first point on the new side is points[index]; ParameterError unless it is a period doubling
    (``branch_points``: or a branch point, curve.bifurcations' 'branch-point')."""
    pts = curve.points
    if not (isinstance(index, (int, np.integer)) and not isinstance(index, bool) and 1 <= index < len(pts)):
        raise ParameterError(f"index: must be an integer between 1 and {len(pts) - 1} (the first point after a "
                             f"stability change: curve.bifurcations[i]['index']), got {index!r}")
    a, b = pts[index - 1], pts[index]
    if a.stable == b.stable:
        raise ParameterError(f"index {index}: the stability does not change between points {index - 1} and {index}")
    unstable, stable = (b, a) if a.stable else (a, b)
    if branch_points and unstable.stability.kind != "period-doubling":
        kind = next((f["kind"] for f in curve.bifurcations if f["index"] == index), None)
        if kind == "branch-point":
            return unstable, stable
        if kind == "fold":
            why = ("a sweep cannot tell it from a branch point: an arclength curve can" if curve.method == "sweep"
                   else "the curve turns there: no other branch meets it")
        elif kind == "restabilisation":
            why = (f"stability regained through {unstable.stability.kind}"
                   + (" where the curve turns" if unstable.stability.kind == "fold" else ""))
        else:
            why = ("a complex pair through the unit circle: a torus, no orbit of one period"
                   if unstable.stability.kind == "neimark-sacker" else str(unstable.stability.kind))
        raise ParameterError(f"index {index}: the stability change at {unstable.parameter:.6g} is a {kind} ({why}), "
                             f"not a period doubling (a multiplier through -1) or a branch point (through +1 where "
                             f"the curve goes on)")
    if unstable.stability.kind != "period-doubling":
        raise ParameterError(f"index {index}: the stability change at {unstable.parameter:.6g} is a "
                             f"{unstable.stability.kind}, not a period doubling (a multiplier through -1)")
    return unstable, stable


def switch_branch(curve, index: int, max_points: int | None = None):
    """At a branch point (curve.bifurcations' kind 'branch-point': a multiplier through +1 where the
    curve goes on): the bifurcating branch of the same period (_switch_branch_point: both sides
    from the orbit plus and minus a multiple of the bordered Jacobian's second null direction,
    followed by arclength until they leave the range or rejoin the curve; one FrequencyResponse,
    the minus side reversed and then the plus side, through the branch point;
    ``settings["branch"]["sides"]``).  At a period doubling:
    the period-2T branch born at the period doubling between points index - 1 and index of
    ``curve`` (a FrequencyResponse of frequency_response or parameter_response; ``index`` as in
    curve.bifurcations): the T orbit of the point on the unstable side re-expressed on the 2T basis
    plus a multiple of the Floquet eigenvector of the multiplier near -1, solved by Newton's method
    there (both signs, growing multiples) or by the arclength corrector with the parameter free, then
    followed by arclength until it leaves the curve's range or rejoins a T orbit
    (docs/steady-state.md, "Subharmonic orbits").  A FrequencyResponse of 2T points (``periods``
    doubled, multipliers over 2T); ``settings["branch"]``: where it was born, the multiplier, how
    its first point was found, how it ended; ``max_points``: its budget (default 20 x the curve's
    points).  SimulationError, in words, where no 2T orbit distinct from the T one is found."""
    with single_blas_thread():
        return _switch_branch(curve, index, max_points)


class KnownBranch(SimulationError):
    """The 2T orbit found at a period doubling lies on a branch already followed."""


SAME_ORBIT = 5e-3    # amplitude spectra within this (of the largest) of an earlier branch's, interpolated: its orbit


def _spectrum(rec, scale) -> np.ndarray:
    """Each coordinate's amplitude at each harmonic index, in the unknowns' scale: unchanged by a
    shift of the orbit in time (a 2T orbit and its twin a T later have the same)."""
    X = rec.coefficients / scale
    return np.vstack([np.abs(X[:1]), np.hypot(X[1::2], X[2::2])])


def _on_branch(rec, branch) -> float | None:
    """The parameter at which ``rec`` is an orbit of ``branch`` (a FrequencyResponse of 2T points
    on the same basis) -- its amplitude spectrum within SAME_ORBIT of the largest amplitude of the
    spectrum interpolated between two neighbouring points of the branch whose parameters bracket
    rec's -- or None."""
    scale = branch._problem.hb.scale
    mine = _spectrum(rec, scale)
    size = max(float(np.max(mine[1:])), 1e-30)
    for a, b in zip(branch.points, branch.points[1:]):
        lo, hi = sorted((a.parameter, b.parameter))
        if not lo <= rec.parameter <= hi or a.coefficients.shape != rec.coefficients.shape:
            continue
        f = 0.0 if hi == lo else (rec.parameter - a.parameter) / (b.parameter - a.parameter)
        there = (1.0 - f) * _spectrum(a, scale) + f * _spectrum(b, scale)
        if float(np.max(np.abs(there - mine))) <= SAME_ORBIT * size:
            return float(rec.parameter)
    return None


def _problem_of(curve):
    prob = getattr(curve, "_problem", None)
    if prob is None:
        raise ParameterError("curve: must be a FrequencyResponse made by frequency_response or parameter_response "
                             "in this session (it keeps its problem)")
    return prob


def _switch_branch(curve, index, max_points, known=()):
    prob = _problem_of(curve)
    unstable, stable = _bracket(curve, index, branch_points=True)
    if unstable.stability.kind != "period-doubling":
        return _switch_branch_point(curve, index, unstable, stable, max_points, known)
    name = curve.settings.get("parameter", "speed_rpm")
    unit = " rpm" if name == "speed_rpm" else ""
    p = float(unstable.parameter)
    lo, hi = curve._range
    doubled = prob.multiple(2)
    z1 = prob.hb.rescale(unstable.coefficients)
    z_T = doubled.hb.rescale(embed(unstable.coefficients, prob.basis, doubled.basis))
    w, mu = doubling_direction(prob.hb, z1, p, doubled.hb)
    start, tried = start_subharmonic(doubled.hb, z_T, p, w, p_scale=abs(hi - lo), tol=prob.options.tol,
                                     max_iter=prob.options.max_iter)
    where = (f"the period doubling between {name} = {stable.parameter:.6g} and {unstable.parameter:.6g}{unit} "
             f"(multiplier {mu.real:.4g} at {p:.6g}{unit})")
    if start is None:
        outcomes = sorted({o for _, _, o in tried})
        raise SimulationError(f"no period-2T orbit distinct from the T orbit was found at {where}: Newton's method "
                              f"at {p:.6g}{unit} and the arclength corrector from the T orbit plus +- "
                              f"{len(tried) // 4} multiples of the Floquet eigenvector "
                              f"({', '.join(outcomes)}) -- the T orbit itself, or no convergence"
                              + _grazing_words(stable, unstable))
    first = doubled.record(start.z, start.lin, start.p, 0, True)
    for other in known:
        if _on_branch(first, other) is not None:
            a, b = other.settings["branch"]["from_parameter"]
            raise KnownBranch(f"at {where} the 2T orbit found ({start.how}, at {start.p:.6g}{unit}) is that of the "
                              f"2T branch born between {a:.6g} and {b:.6g}{unit}, already followed: not followed "
                              f"again")
    direction = 1.0 if unstable.parameter > stable.parameter else -1.0
    points = curve._points
    if max_points is None:
        max_points = MAX_BRANCH_POINTS * points
    if not (isinstance(max_points, (int, np.integer)) and not isinstance(max_points, bool) and max_points >= 1):
        raise ParameterError(f"max_points: must be an integer >= 1, got {max_points!r}")
    br = follow(doubled.hb, start, lo, hi, direction, points=points, max_points=int(max_points),
                ds_max=ARC_STEP, tol=prob.options.tol)
    records = [first]
    records += [doubled.record(pt.z, pt.lin, pt.p, pt.iterations, True) for pt in br.points[1:]]
    settings = copy.deepcopy(curve.settings)
    settings.update({"harmonic_indices": doubled.basis.k.tolist(), "samples": doubled.basis.samples,
                     "mesh_periods_per_period": doubled.system.periods, "subharmonic": doubled.subharmonic})
    ended = br.ended or br.stopped or "reached the end of the range"
    settings["branch"] = {"from_index": int(index), "from_parameter": [float(stable.parameter), p],
                          "multiplier": mu.real, "start": start.how, "start_parameter": start.p,
                          "odd_fraction_at_start": odd_fraction(start.z, doubled.hb), "ended": ended}
    # the curve's own record type (api.FrequencyResponse: api imports this module, not back)
    out = type(curve)(records, "arclength", br.stopped, settings)
    out._problem, out._range, out._points = doubled, (lo, hi), points
    return out


def follow_period_doublings(curve) -> None:
    """Every period doubling of ``curve`` switched to its 2T branch (switch_branch), in place:
    ``curve.branches`` and, where none was found or the doubling lies on a branch already
    followed (a band's other end, where the 2T branch rejoined), ``curve.branch_notes``."""
    grid = abs(curve._range[1] - curve._range[0]) / max(curve._points, 1)
    joined = []
    for bif in curve.bifurcations:
        i = bif["index"]
        a, b = curve.points[i - 1], curve.points[i]
        unstable = b if a.stable else a
        if unstable.stability.kind != "period-doubling":
            continue
        lo, hi = sorted((a.parameter, b.parameter))
        if any(lo - 2 * grid <= q <= hi + 2 * grid for q in joined):
            curve.branch_notes.append(f"the period doubling at {bif['parameter']:.6g} is where the 2T branch of an "
                                      f"earlier one rejoined: not followed again")
            continue
        try:
            with single_blas_thread():
                br = _switch_branch(curve, i, None, curve.branches)
        except SimulationError as exc:
            curve.branch_notes.append(str(exc))
            continue
        curve.branches.append(br)
        ended = br.settings["branch"]["ended"]
        if ended.startswith("rejoins a T orbit at "):
            joined.append(float(ended.split(" at ")[1]))


def _budget(curve, max_points):
    if max_points is None:
        max_points = MAX_BRANCH_POINTS * curve._points
    if not (isinstance(max_points, (int, np.integer)) and not isinstance(max_points, bool) and max_points >= 1):
        raise ParameterError(f"max_points: must be an integer >= 1, got {max_points!r}")
    return int(max_points)


def _leading_plus(stability) -> float:
    """The real multiplier beyond +1 of an unstable point (the largest; nan where none)."""
    mu = np.asarray(stability.multipliers, complex)
    real = mu.real[(np.abs(mu.imag) <= 1e-6 * np.maximum(np.abs(mu), 1e-300)) & (mu.real > 0.0)]
    return float(np.max(real)) if real.size else float("nan")


def _switch_branch_point(curve, index, unstable, stable, max_points, known=()):
    """The bifurcating branch at the branch point between points index - 1 and index (switch_branch)."""
    prob = _problem_of(curve)
    hb = prob.hb
    max_points = _budget(curve, max_points)
    name = curve.settings.get("parameter", "speed_rpm")
    unit = " rpm" if name == "speed_rpm" else ""
    lo, hi = curve._range
    p_scale = abs(hi - lo)
    mu = _leading_plus(unstable.stability)
    where = (f"the branch point between {name} = {stable.parameter:.6g} and {unstable.parameter:.6g}{unit} "
             f"(multiplier {mu:.4g} at {unstable.parameter:.6g}{unit})")
    a, b = curve.points[index - 1], curve.points[index]
    v, info = branch_point_direction(hb, [(hb.rescale(a.coefficients), float(a.parameter)),
                                          (hb.rescale(b.coefficients), float(b.parameter))], p_scale)
    near = (a, b)[info["point"]]
    original = [(hb.rescale(pt.coefficients), float(pt.parameter)) for pt in curve.points]
    departure = departure_from(original)

    def light(z, q):
        # what _on_branch reads of a record, without the record's statistics and Floquet analysis
        return SimpleNamespace(coefficients=hb.unscale(z).reshape(hb.basis.size, hb.n), parameter=float(q))

    def distinct(z, q):
        return _on_branch(light(z, q), curve) is None

    found, tried = start_branch_point(hb, hb.rescale(near.coefficients), float(near.parameter), v, p_scale=p_scale,
                                      distinct=distinct, tol=prob.options.tol, max_iter=prob.options.max_iter)
    if not found:
        outcomes = sorted({o for _, o in tried})
        raise SimulationError(f"no orbit off the curve was found at {where}: the arclength corrector from the orbit "
                              f"at {near.parameter:.6g}{unit} plus +- {len(AMPLITUDES)} multiples of the bordered "
                              f"Jacobian's second null direction ({', '.join(outcomes)}) -- the curve's own orbit, "
                              f"or no convergence"
                              + _grazing_words(stable, unstable))
    sides, records, first_plus = [], [], 0
    for sign in (-1, 1):
        start = found.get(sign)
        if start is None:
            sides.append({"sign": sign, "start": None, "ended": "no orbit found on this side", "points": 0})
            continue
        first = prob.record(start.z, start.lin, start.p, 0, True)
        other = next((o for o in known if _on_branch(first, o) is not None), None)
        if other is not None:
            sides.append({"sign": sign, "start": start.how, "start_parameter": start.p, "points": 0,
                          "ended": "the orbit found lies on a branch already followed: not followed again"})
            continue
        br = follow_bifurcating(hb, start, sign * v, lo, hi, departure, points=curve._points, max_points=max_points,
                                ds_max=ARC_STEP, tol=prob.options.tol)
        side = [first] + [prob.record(pt.z, pt.lin, pt.p, pt.iterations, True) for pt in br.points[1:]]
        if sign < 0:
            records = side[::-1]
            first_plus = len(records)
        else:
            records += side
        sides.append({"sign": sign, "start": start.how, "start_parameter": start.p, "points": len(side),
                      "ended": br.ended or br.stopped or "reached the end of the range"})
    if not records:
        raise KnownBranch(f"at {where} the orbits found on both sides lie on branches already followed: not "
                          f"followed again")
    main = next(s for s in sides[::-1] if s["points"])
    settings = copy.deepcopy(curve.settings)
    settings["branch"] = {"kind": "branch-point", "from_index": int(index),
                          "from_parameter": [float(stable.parameter), float(unstable.parameter)], "multiplier": mu,
                          "start": main["start"], "start_parameter": main["start_parameter"],
                          "ended": "; ".join(f"{'+' if s['sign'] > 0 else '-'} side: {s['ended']}" for s in sides),
                          "sides": sides, "first_of_plus_side": first_plus,
                          "direction_at": info["parameter"], "singular_ratio": info["singular_ratio"]}
    stopped = "; ".join(s["ended"] for s in sides if s["ended"].startswith(("the corrector", "the point budget")))
    out = type(curve)(records, "arclength", stopped, settings)
    out._problem, out._range, out._points = prob, (lo, hi), curve._points
    return out


def follow_branch_points(curve) -> None:
    """Every branch point of ``curve`` (curve.bifurcations' 'branch-point') switched to its
    bifurcating branch (switch_branch), in place: ``curve.branches`` and, where none was found or
    the branch point is where a branch already followed rejoined the curve, ``curve.branch_notes``."""
    grid = abs(curve._range[1] - curve._range[0]) / max(curve._points, 1)
    joined = []
    for bif in curve.bifurcations:
        if bif["kind"] != "branch-point":
            continue
        i = bif["index"]
        a, b = curve.points[i - 1], curve.points[i]
        lo, hi = sorted((a.parameter, b.parameter))
        if any(lo - 2 * grid <= q <= hi + 2 * grid for q in joined):
            curve.branch_notes.append(f"the branch point at {bif['parameter']:.6g} is where the branch of an earlier "
                                      f"one rejoined the curve: not followed again")
            continue
        unstable, stable = (b, a) if a.stable else (a, b)
        try:
            with single_blas_thread():
                br = _switch_branch_point(curve, i, unstable, stable, None, curve.branches)
        except SimulationError as exc:
            curve.branch_notes.append(str(exc))
            continue
        curve.branches.append(br)
        for side in br.settings["branch"]["sides"]:
            if side["ended"].startswith("rejoins the original branch at "):
                joined.append(float(side["ended"].split(" at ")[1]))
