"""Pseudo-arclength continuation of the harmonic-balance solutions in one parameter.

The unknowns y = (z, s) are the scaled coefficients z and the parameter p = p_0 + s p_scale.
From a converged point, the tangent t (unit, the null vector of [dR/dz, dR/ds], oriented along
the previous one) predicts y + ds t; the corrector is Newton's method on the bordered system

    R(y) = 0,    t . (y - y_pred) = 0

so it moves perpendicular to the tangent and passes folds, where dR/dz alone is singular and a
sweep in p jumps.  The corrector first iterates on the last point's Jacobians (``_correct_kept``:
the sweep's Newton-Krylov iteration of balance.py on the bordered system, preconditioned by the
factorisation the tangent was solved with), and with fresh Jacobians at each iteration
(``_correct``) where that is slow; each point's own Jacobian is then formed once, for its
tangent, the next preconditioner and its Floquet analysis.  The step ds grows by 1.5 when the
corrector needed few iterations (FAST_CORRECTOR) and halves when it failed or needed many
(SLOW_CORRECTOR), and while the tangent turns by more than MIN_TANGENT_COS allows over the step
-- unless the turn persists as the step shrinks where a contact switches (the Jacobian of the
forces jumps at a sample, and is not the mean of the two ends' at the step's midpoint): a
corner of the branch, taken.  It stops when p leaves
[p_start, p_end] or the point budget is spent.  A branch point or a very sharp turn can still
stop it (ds below its floor): reported, with the points up to there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...errors import SimulationError
from .balance import (
    KINK_CYCLES,
    KINK_TOL,
    KRYLOV_DIM,
    KRYLOV_ITER,
    KRYLOV_RATE,
    KRYLOV_TOL,
    Factor,
    HarmonicBalance,
    Linearisation,
    _gmres,
    _solve,
)

FAST_CORRECTOR = 4     # corrector iterations after which the step grows (x 1.5)
SLOW_CORRECTOR = 8     # ... beyond which it is halved
MIN_TANGENT_COS = 0.8  # consecutive unit tangents at least this close (cos), else the step is halved
# ... unless the turn does not shrink with the step: a corner of the branch (below)
CORNER_TURN = 0.75
# ... and only where the forces' Jacobian at some sample jumps between the two points by more
# than this fraction of its largest entry (jacobian_jump): a contact switching there (measured:
# 0.98-1.0 at the contact loss of seed 000's set-up, 0.41 and 0.69 where the back sides touch
# in its ring-planet backlash continued from 10 to 0.5 um at 341 Hz; at most 5e-5 along its
# 20-120 Hz curve).  A
# sharp resonance peak turns the tangent as fast while the step is longer than the peak, but
# its Jacobians are continuous: its turn is resolved by shorter steps.  The same bound holds the
# jump's departure from smoothness (jacobian_kink: a contact switch's about 1, 0.67-0.99 and more
# where the back sides touch in that backlash continuation; a ring-planet mesh stiffness stepped
# by 35-90 % at 101 Hz, which moves the Jacobians by 0.37-0.5 smoothly, 1e-4 to 3e-4)
JACOBIAN_JUMP = 0.1


@dataclass
class Point:
    """One converged point: scaled unknowns, parameter, its linearisation, corrector iterations."""

    z: np.ndarray
    p: float
    lin: Linearisation
    iterations: int


@dataclass
class Branch:
    points: list = field(default_factory=list)
    stopped: str = ""            # why the continuation ended before p_end ("" when it got there)
    ended: str = ""              # why the caller's ``stop`` ended it ("" when it did not)


def jacobian_jump(hb: HarmonicBalance, lin_a: Linearisation, lin_b: Linearisation) -> float:
    """The largest change of a sample's time-domain Jacobian df/dx between two points, scaled
    (entries in the unknowns' units, as the Newton matrix has them) and relative to the largest
    entry at the first point: where a sample's contact switches (or a sample comes to sit on the
    contact's edge, where the central differences average the two sides' slopes) a mesh
    stiffness comes or goes, about 1; along a smooth stretch of the branch the Jacobians change
    with the step (at a speed only by the carrier-frame terms, ~1e-5).  inf where a point has no
    time-domain Jacobians."""
    if lin_a.Jx is None or lin_b.Jx is None:
        return float("inf")
    w = hb.scale[None, None, :] / hb.scale[None, :, None]
    Ja = lin_a.Jx * w
    return float(np.max(np.abs(lin_b.Jx * w - Ja)) / max(float(np.max(np.abs(Ja))), 1e-300))


def jacobian_kink(hb: HarmonicBalance, a: Point, z_b: np.ndarray, p_b: float, lin_b: Linearisation) -> float:
    """How far the samples' time-domain Jacobian df/dx at the midpoint of the step from point a
    to (z_b, p_b) lies from the mean of the two ends', twice that, scaled as jacobian_jump: where
    a sample's contact switches between the points the midpoint's Jacobian is one end's there
    (a step: the measure is that sample's jump), where the Jacobians change smoothly it is the
    mean to second order in the step (a stiffness key enters them linearly: about zero).  One
    evaluation of the Jacobians at the samples; inf where a point has none."""
    if a.lin.Jx is None or lin_b.Jx is None:
        return float("inf")
    try:
        mid = hb.evaluate(0.5 * (a.z + z_b), 0.5 * (a.p + p_b), jacobian="samples")
    except SimulationError:
        return float("inf")
    w = hb.scale[None, None, :] / hb.scale[None, :, None]
    Ja = a.lin.Jx * w
    dev = mid.Jx * w - 0.5 * (Ja + lin_b.Jx * w)
    return float(2.0 * np.max(np.abs(dev)) / max(float(np.max(np.abs(Ja))), 1e-300))


def _bordered_jacobian(hb: HarmonicBalance, z, p, lin, p_scale, dp):
    dRds = hb.dR_dp(z, p, lin.R, dp) * p_scale
    return np.hstack([lin.J, dRds[:, None]])


def _tangent(Jy: np.ndarray, previous: np.ndarray | None) -> tuple[np.ndarray, Factor | None]:
    """Unit null vector of the n x (n+1) matrix Jy, oriented like ``previous``, and the
    factorisation of the bordered matrix [Jy; previous] it was solved with (None where singular:
    least squares) -- the next corrector's preconditioner (``_correct_kept``)."""
    n1 = Jy.shape[1]
    guess = previous if previous is not None else np.eye(n1)[-1]
    A = np.vstack([Jy, guess[None, :]])
    rhs = np.zeros(n1)
    rhs[-1] = 1.0
    factor = Factor.make(A)
    t = factor.solve(rhs) if factor is not None else _solve(A, rhs)
    if not np.all(np.isfinite(t)):
        factor, t = None, _solve(A, rhs)
    t /= np.linalg.norm(t)
    if previous is not None and t @ previous < 0:
        t = -t
    return t, factor


def continue_branch(hb: HarmonicBalance, z0: np.ndarray, p0: float, p_end: float, *, ds: float,
                    ds_max: float, ds_min: float | None = None, max_dp: float | None = None,
                    max_points: int = 2000, tol: float = 1e-9, max_corrector: int = 12,
                    progress: Callable[[float], None] | None = None, p_scale: float | None = None,
                    stop: Callable[[Point, Point], str] | None = None, orient: np.ndarray | None = None) -> Branch:
    """Follow the solution branch through (z0, p0) (converged) towards p_end.  ds: first step in
    the scaled unknowns (z, and s = (p - p0) / p_scale, p_scale by default |p_end - p0|: the
    parameter range is 1 -- a branch resumed inside the range keeps the whole range's, so its
    steps are those of the rest of the curve); ds_max bounds it; ``max_dp`` bounds the
    parameter's share of a step (as a fraction of p_scale), so a flat curve still gets its
    points.  ``stop(previous point, new point)``: a reason to end the branch there ('' to go on;
    ``ended``), the new point dropped; ``orient``: the first tangent points along it (in (z, s))
    instead of towards p_end (branching.py: away from the orbit a branch was switched from)."""
    p_scale = abs(p_end - p0) if p_scale is None else float(p_scale)
    if p_scale == 0.0 or p_end == p0:
        raise SimulationError("continuation: the parameter range is empty")
    direction = 1.0 if p_end > p0 else -1.0
    dp = 1e-6 * p_scale
    ds_min = ds_min if ds_min is not None else ds_max * 1e-4
    lin = hb.evaluate(z0, p0)
    branch = Branch([Point(z0, p0, lin, 0)])
    y = np.append(z0, 0.0)
    Jy = _bordered_jacobian(hb, z0, p0, lin, p_scale, dp)
    t, factor = _tangent(Jy, None)
    if (t[-1] * direction if orient is None else float(t @ orient)) < 0:
        t = -t
    kept = (factor, lin.Jx, lin.Jv) if factor is not None and lin.Jx is not None else None
    rejected_turn = None      # (angle, ds) of the last step retried for its tangent's turn
    while len(branch.points) < max_points:
        done = False
        while True:
            if max_dp is not None and abs(t[-1]) * ds > max_dp:
                ds = max(max_dp / abs(t[-1]), ds_min)
            ds_taken = ds
            y_pred = y + ds * t
            got = _correct_kept(hb, y_pred, t, p0, p_scale, dp, tol, kept) if kept is not None else None
            if got is not None:
                # the tangent, the next preconditioner and the Floquet analysis want the
                # Jacobian at the point itself
                y_new, its, ok = got[0], got[1], True
                try:
                    lin_new = hb.evaluate(y_new[:-1], p0 + y_new[-1] * p_scale)
                except SimulationError:
                    got = None
            if got is None:
                y_new, lin_new, its, ok = _correct(hb, y_pred, t, p0, p_scale, dp, tol, max_corrector)
            if ok:
                p_try = p0 + y_new[-1] * p_scale
                Jy = _bordered_jacobian(hb, y_new[:-1], p_try, lin_new, p_scale, dp)
                t_new, factor = _tangent(Jy, t)
                cos = float(t_new @ t)
                if cos < MIN_TANGENT_COS and ds > ds_min:
                    # the tangent turned by more than ~37 degrees over the step: at a sharp
                    # resonance peak the z part of the tangent reverses within one step while p
                    # goes on, and a tangent oriented like the last one would then run the branch
                    # backwards (seed 000's curve went 20 -> 86 -> 0.15 -> 120 Hz so): the step is
                    # retried shorter, until the turn is resolved.  A turn that does not shrink
                    # with the step is a corner of the branch -- where a mesh begins to lose
                    # contact the solution's derivative in p jumps -- which no step resolves:
                    # halving only closed in on it (seed 000's curve across the contact loss at
                    # 200 points: steps of 10^-4 rpm at 298.4245, turns of 39-69 degrees at
                    # every one, the smallest step, and a stop after 77 points at a third of
                    # the range).  It is taken where the step has been retried shorter since a
                    # turn at least CORNER_TURN as large, p goes on the same way, and the
                    # forces' Jacobian jumps at some sample between the two points: a sharp
                    # resonance peak narrower than the step keeps the turn over a halving or
                    # two as well (seed 000's 3H-R peak near 101 Hz, crossed in 4 points when it
                    # was taken as a corner), but is smooth -- shorter steps resolve it.
                    # ... and where that jump is one: a contact switching between the points
                    # changes a sample's Jacobian as a step, while a continuation in a stiffness
                    # key changes it smoothly, in proportion to the step (a ring-planet mesh
                    # stiffness: 0.55-0.77 x its relative change, so steps of more than 13-18 %
                    # passed JACOBIAN_JUMP, and seed 000's set-up at 101 Hz took the turns of a
                    # peak in that key for corners): the Jacobian at the step's midpoint lies
                    # halfway between the two ends' only where it changes smoothly
                    angle = float(np.arccos(min(1.0, cos)))
                    corner = (rejected_turn is not None and ds < rejected_turn[1]
                              and angle >= CORNER_TURN * rejected_turn[0] and t_new[-1] * t[-1] > 0.0
                              and jacobian_jump(hb, branch.points[-1].lin, lin_new) > JACOBIAN_JUMP
                              and jacobian_kink(hb, branch.points[-1], y_new[:-1], p_try, lin_new) > JACOBIAN_JUMP)
                    if not corner:
                        rejected_turn = (angle, ds)
                        ok = False
            if ok and its <= SLOW_CORRECTOR:
                break
            if ok:           # converged but slowly: accept, take a smaller step next
                ds = max(ds * 0.5, ds_min)
                break
            ds *= 0.5
            if ds < ds_min:
                branch.stopped = (f"the corrector did not converge with the smallest step near "
                                  f"p = {p0 + y[-1] * p_scale:.6g} (a branch point or a very sharp turn)")
                return branch
        if rejected_turn is not None and ds_taken >= rejected_turn[1]:
            rejected_turn = None     # past the turn at the step it was met with
        p_new = p0 + y_new[-1] * p_scale
        t = t_new
        kept = (factor, lin_new.Jx, lin_new.Jv) if factor is not None and lin_new.Jx is not None else None
        y = y_new
        branch.points.append(Point(y[:-1].copy(), p_new, lin_new, its))
        if stop is not None:
            why = stop(branch.points[-2], branch.points[-1])
            if why:
                branch.points.pop()
                branch.ended = why
                break
        if progress is not None:
            progress(p_new)
        if (p_new - p_end) * direction >= 0.0:
            done = True
            _land_on_the_end(hb, branch, p_end, direction, tol, max_corrector)
        if done:
            break
        if its <= FAST_CORRECTOR:
            ds = min(ds * 1.5, ds_max)
    else:
        branch.stopped = f"the point budget ({max_points}) was spent before p reached {p_end:.6g}"
    return branch


def _land_on_the_end(hb: HarmonicBalance, branch: Branch, p_end: float, direction: float, tol: float,
                     max_iter: int) -> None:
    """The last step passed the range's end (an arclength step is not a parameter step): the
    point there is replaced by the solution at p_end itself, Newton's method at fixed p from the
    interpolation between the last two points -- a curve asked for A:B ends at B, not a part of a
    step beyond it.  Where that does not converge the point past the end stays (it is a solution)."""
    last, prev = branch.points[-1], branch.points[-2] if len(branch.points) > 1 else None
    if prev is None or (last.p - p_end) * direction <= 0.0 or (prev.p - p_end) * direction >= 0.0:
        return
    f = (p_end - prev.p) / (last.p - prev.p)
    try:
        z, lin, rep = hb.solve(prev.z + f * (last.z - prev.z), p_end, tol=tol, max_iter=max_iter)
    except SimulationError:
        return
    if rep.converged and np.all(np.isfinite(z)):
        branch.points[-1] = Point(z, p_end, lin, rep.iterations)


def _correct_kept(hb: HarmonicBalance, y_pred, t, p0, p_scale, dp, tol, kept):
    """The corrector on the last point's Jacobians (HarmonicBalance.newton_krylov's iteration on
    the bordered system): the Jacobian's action from the kept time-domain Jacobians at each
    iterate's parameter, dR/ds by one residual evaluation, GMRES preconditioned by the last
    tangent's bordered factorisation.  (y, iterations) when converged, None when it is slow or
    diverges (then ``_correct``, with fresh Jacobians, from the prediction)."""
    factor, Jx, Jv = kept
    y = y_pred.copy()

    def residual(y_):
        return hb.evaluate(y_[:-1], p0 + y_[-1] * p_scale, jacobian=False)

    try:
        lin = residual(y)
    except SimulationError:
        return None
    best = float(np.linalg.norm(lin.R))
    prev = None
    for it in range(1, KRYLOV_ITER + 1):
        p = p0 + y[-1] * p_scale
        dRds = hb.dR_dp(y[:-1], p, lin.R, dp) * p_scale
        times = hb.jacobian_times(Jx, Jv, p)

        def bordered(w, times=times, dRds=dRds):
            return np.append(times(w[:-1]) + dRds * w[-1], t @ w)

        lim = KRYLOV_TOL * tol * max(1.0, float(np.max(np.abs(y))))
        rhs = -np.append(lin.R, t @ (y - y_pred))
        dy, reached = _gmres(bordered, factor.solve, rhs, 0.1 * lim, KRYLOV_DIM)
        step = float(np.max(np.abs(dy)))
        rate = step / prev if prev else 0.0
        if not (reached <= KRYLOV_RATE and np.isfinite(step) and rate <= KRYLOV_RATE):
            return None
        if prev is not None and step * (1.0 + rate / (1.0 - rate)) / (1.0 - min(reached, 0.5)) <= lim:
            return y + dy, it
        y = y + dy
        try:
            lin = residual(y)
        except SimulationError:
            return None
        norm = float(np.linalg.norm(lin.R))
        if norm > 10.0 * best:
            return None         # diverging
        best = min(best, norm)
        prev = step
    return None


def _correct(hb: HarmonicBalance, y_pred, t, p0, p_scale, dp, tol, max_iter):
    """Newton on the bordered system from the prediction: (y, linearisation, iterations, ok).
    Each step backtracks until the residual norm falls: where a contact opens or closes
    between two samples the residual has a kink, and full Newton steps can cycle across it."""
    y = y_pred.copy()

    def lin_at(y_, jac=True):
        return hb.evaluate(y_[:-1], p0 + y_[-1] * p_scale, jacobian=jac)

    def merit(y_, lin):
        return float(np.hypot(np.linalg.norm(lin.R), t @ (y_ - y_pred)))

    try:
        lin = lin_at(y)
    except SimulationError:
        return y, None, 1, False
    m0 = merit(y, lin)
    best, small = None, 0   # (merit, y, lin): the best iterate, for a solution on a contact kink
    for it in range(1, max_iter + 1):
        Jy = _bordered_jacobian(hb, y[:-1], p0 + y[-1] * p_scale, lin, p_scale, dp)
        A = np.vstack([Jy, t[None, :]])
        rhs = -np.append(lin.R, t @ (y - y_pred))
        dy = _solve(A, rhs)
        if not np.all(np.isfinite(dy)):
            return y, None, it, False
        if np.max(np.abs(dy)) <= tol * max(1.0, float(np.max(np.abs(y)))):
            return y + dy, lin, it, True
        lam = 1.0
        while True:
            trial = y + lam * dy
            try:
                lin_t = lin_at(trial, jac=lam == 1.0)
                if merit(trial, lin_t) < (1.0 - 0.25 * lam) * m0 or lam < 1.0 / 64:
                    break
            except SimulationError:
                if lam < 1.0 / 64:
                    return y, None, it, False
            lam *= 0.5
        y = trial
        lin = lin_t if lin_t.J is not None else lin_at(y)
        m0 = merit(y, lin)
        if np.max(np.abs(dy)) <= KINK_TOL:
            small += 1
            if best is None or m0 < best[0]:
                best = (m0, y.copy(), lin)
            if small >= KINK_CYCLES:
                break
        else:
            small = 0
    if best is not None:
        # Newton cycles across a kink (a sample's contact opening between iterates) with steps
        # below KINK_TOL static deflections: the best iterate is the solution to that accuracy
        return best[1], best[2], it, True
    return y, None, max_iter, False

