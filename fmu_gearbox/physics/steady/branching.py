"""Branch switching at a period doubling: the period-2T orbit born where a Floquet multiplier of a
T-periodic branch passes through -1, found and followed (docs/steady-state.md, "Subharmonic
orbits").

On the 2T basis (harmonics.harmonic_set with subharmonic = 2: the indices 2 m are the T-periodic
ones, the odd indices what only a 2T orbit has) the T orbit is a solution too (``embed``), and at
the period doubling the 2T balance's Jacobian there is singular along the odd indices: the
Floquet eigenvector of the multiplier -1 is 2T-periodic (y(t + T) = -y(t)).  ``doubling_direction``
takes that eigenvector from the sampled monodromy of the T orbit at the point on the unstable side,
propagates it over 2T through the samples' propagators and projects it on the 2T basis;
``start_subharmonic`` solves the 2T balance from the T orbit displaced along it by growing
amounts, both signs: first by Newton's method at that parameter value (just inside the unstable
side), then -- where that falls back onto the T orbit or does not converge -- by the
pseudo-arclength corrector with the parameter free and the displacement along the eigenvector
held (continuation._correct on the hyperplane w . (y - y_pred) = 0, which holds no point of
the T orbit: a subcritical branch, which lies on the stable side, is found so).  A solution is
distinct from the T orbit when its odd indices carry at least ``DISTINCT`` of its vibration
(``odd_fraction``).  ``follow`` continues the 2T branch by arclength (continuation.
continue_branch) until it leaves the parameter range or rejoins a T orbit: its odd part passes
through zero between two points (reverses against the last point's, or falls below
``REJOIN`` of its largest on the branch) -- the period doubling where the branch ends.

At a branch point -- a real multiplier through +1 where the curve does not turn (``plus_one_kind``;
a symmetry-breaking pitchfork or a transcritical bifurcation) -- the bifurcating branch has the
same period.  There the bordered Jacobian [dR/dz, dR/ds] of the balance (the matrix whose null
vector is the continuation's tangent) loses a rank: its kernel is two-dimensional, spanned by the
curve's own tangent and the direction of the other branch.  ``branch_point_direction`` takes that
direction as the right singular vector of the second-smallest singular value of the bordered
Jacobian at the bracketing point nearer the branch point (the smallest is the tangent, zero on
the branch).  Why this and not the Floquet eigenvector of the multiplier near +1: it is the
kernel of the very equations the corrector solves (the truncated balance, not the sampled
monodromy's approximation of the flow), it is orthogonal to the curve's tangent by construction
(so a displacement along it leaves the curve, for a transcritical bifurcation -- whose other
branch crosses at an angle with a parameter component -- as for a pitchfork), and it needs no
propagation of a state and projection onto the basis; one SVD of the bordered matrix
(n (2 H + 1) square) is cheap beside a curve.  ``start_branch_point`` solves the balance from
the orbit displaced along it by growing amounts, each sign, by the arclength corrector with the
parameter free on the hyperplane that holds the displacement (the original branch crosses it
only far away, so the corrector cannot fall back onto it); ``follow_bifurcating`` continues each
side by arclength until it leaves the range or rejoins the original branch (its departure from
the original branch at the same parameter reverses or falls below REJOIN of its largest).

Everything here works on a HarmonicBalance of any PeriodicSystem (the oscillators of the tests
as the gear); api.py makes records of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import SimulationError
from .balance import HarmonicBalance
from .continuation import Branch, Point, _bordered_jacobian, _correct, continue_branch
from .floquet import expm_batch

DISTINCT = 1e-3          # odd-index share of the vibration (RMS) above which a 2T solution is not the T orbit
REJOIN = 1e-2            # ... below this of its largest on the branch the 2T branch has rejoined a T orbit
AMPLITUDES = (0.03, 0.1, 0.3, 1.0, 3.0, 10.0)   # displacements along the eigenvector tried, x the orbit's vibration


def embed(X: np.ndarray, basis_from, basis_to, k: int = 2) -> np.ndarray:
    """The coefficients X (basis_from, period T) on basis_to (period k T): index m -> k m."""
    pos = {int(m): i for i, m in enumerate(basis_to.k)}
    out = np.zeros((basis_to.size, X.shape[1]))
    out[0] = X[0]
    for i, m in enumerate(basis_from.k[1:]):
        j = pos.get(k * int(m))
        if j is None:
            raise SimulationError(f"branch switching: index {int(m)} of the period T has no place {k * int(m)} "
                                  f"on the period {k} T's basis")
        out[2 * j - 1:2 * j + 1] = X[2 * i + 1:2 * i + 3]
    return out


def _odd_rows(basis, k: int) -> np.ndarray:
    """The coefficient rows of basis's indices that are not multiples of k (a kT orbit's own)."""
    rows = np.zeros(basis.size, bool)
    for i, m in enumerate(basis.k[1:]):
        if int(m) % k:
            rows[2 * i + 1:2 * i + 3] = True
    return rows


def odd_part(z: np.ndarray, hb: HarmonicBalance, k: int = 2) -> np.ndarray:
    """The scaled unknowns z with only the indices that are not multiples of k kept."""
    Z = z.reshape(hb.basis.size, hb.n).copy()
    Z[~_odd_rows(hb.basis, k)] = 0.0
    return Z.ravel()


def odd_fraction(z: np.ndarray, hb: HarmonicBalance, k: int = 2) -> float:
    """The share of the vibration (RMS over the coordinates in their scaled units) at indices
    that are not multiples of k: 0 for a T-periodic orbit, order 1 for a well-developed 2T one."""
    Z = z.reshape(hb.basis.size, hb.n)
    rows = _odd_rows(hb.basis, k)
    total = float(np.sum(Z[1:] ** 2))
    return float(np.sqrt(np.sum(Z[rows] ** 2) / total)) if total > 0.0 else 0.0


def doubling_direction(hb1: HarmonicBalance, z1: np.ndarray, p: float, hb2: HarmonicBalance,
                       k: int = 2) -> tuple[np.ndarray, complex]:
    """(w, mu): the Floquet eigenvector of the T orbit z1 (hb1) at p for the real multiplier mu
    nearest -1, as 2T-periodic scaled unknowns on hb2's basis (the odd indices only; largest
    entry 1).  The monodromy is the product of the frozen propagators at all of hb1's samples
    (floquet.py's, without groups: a start, not a verdict); the eigenvector's state is propagated
    through them over two periods, its displacements at hb2's samples (the same instants)
    projected on hb2's basis."""
    b1, b2 = hb1.basis, hb2.basis
    N, n = b1.samples, hb1.n
    if b2.samples != k * N:
        raise SimulationError(f"branch switching: the period {k} T needs {k} x the samples of T ({k * N}), "
                              f"got {b2.samples}")
    lin = hb1.evaluate(z1, p, jacobian="samples")
    T = hb1.system.period(p)
    dt = T / N
    # velocities in units of the stiffest frequency (floquet._scaled_monodromy's similarity)
    w = max(float(np.sqrt(np.max(np.abs(lin.Jx)))), 1e-6 / dt)
    A = np.zeros((N, 2 * n, 2 * n))
    A[:, np.arange(n), n + np.arange(n)] = w * dt
    A[:, n:, :n] = lin.Jx * (dt / w)
    A[:, n:, n:] = lin.Jv * dt
    E = np.array(expm_batch(A, first_order=True))
    M = np.eye(2 * n)
    for j in range(N):
        M = E[j] @ M
    mu, vec = np.linalg.eig(M)
    real = np.abs(mu.imag) <= 1e-6 * np.maximum(np.abs(mu), 1e-300)
    if not np.any(real & (mu.real < 0.0)):
        raise SimulationError("branch switching: the T orbit has no real negative Floquet multiplier "
                              "(no period doubling here)")
    cand = np.nonzero(real & (mu.real < 0.0))[0]
    i = cand[np.argmin(np.abs(mu[cand] + 1.0))]
    y = np.real(vec[:, i])
    xs = np.empty((k * N, n))
    for j in range(k * N):
        xs[j] = y[:n]
        y = E[j % N] @ y
    Z = (b2.project @ xs) / hb2.scale
    Z[~_odd_rows(b2, k)] = 0.0
    top = float(np.max(np.abs(Z)))
    if top == 0.0:
        raise SimulationError("branch switching: the eigenvector has no 2T-periodic part on the basis")
    return (Z / top).ravel(), complex(mu[i])


@dataclass
class Start:
    """A first point of the 2T branch: scaled unknowns, parameter, its linearisation, how found."""

    z: np.ndarray
    p: float
    lin: object
    how: str
    tried: list = field(default_factory=list)


def start_subharmonic(hb2: HarmonicBalance, z_T: np.ndarray, p: float, w: np.ndarray, *, p_scale: float,
                      tol: float = 1e-9, max_iter: int = 40, amplitudes=AMPLITUDES) -> tuple[Start | None, list]:
    """The first 2T solution distinct from the T orbit z_T (on hb2's basis) near p, from z_T + a w
    (module docstring): Newton's method at p for each amplitude a (x the orbit's vibration, at
    least one scaled unit) and sign, then the arclength corrector with p free; None if none is
    found; and the attempts made, (how, signed amplitude, outcome) each."""
    vib = float(np.sqrt(np.sum(z_T.reshape(hb2.basis.size, hb2.n)[1:] ** 2) / max(hb2.n, 1)))
    unit = max(vib, 1.0)
    tried = []
    for how in ("newton", "arclength"):
        for a in amplitudes:
            for sign in (1.0, -1.0):
                z0 = z_T + sign * a * unit * w
                try:
                    if how == "newton":
                        z, lin, rep = hb2.solve(z0, p, tol=tol, max_iter=max_iter, matrix=False)
                        ok, q = rep.converged, p
                    else:
                        t = np.append(sign * w, 0.0)
                        t /= np.linalg.norm(t)
                        y, lin, _, ok = _correct(hb2, np.append(z0, 0.0), t, p, p_scale, 1e-6 * p_scale, tol,
                                                 max_iter)
                        z, q = y[:-1], p + y[-1] * p_scale
                        if ok and lin is None:
                            lin = hb2.evaluate(z, q, jacobian="samples")
                except (SimulationError, np.linalg.LinAlgError, FloatingPointError):
                    tried.append((how, sign * a, "failed"))
                    continue
                frac = odd_fraction(z, hb2) if ok else 0.0
                tried.append((how, sign * a, f"odd share {frac:.2g}" if ok else "not converged"))
                if ok and frac >= DISTINCT:
                    who = "Newton's method" if how == "newton" else "the arclength corrector"
                    return Start(z, float(q), lin, f"{who} from the T orbit {'+' if sign > 0 else '-'} {a:g} x "
                                                   f"its vibration along the Floquet eigenvector", tried), tried
    return None, tried


def follow(hb2: HarmonicBalance, start: Start, p_lo: float, p_hi: float, direction: float, *, points: int,
           max_points: int, ds_max: float, tol: float = 1e-9, away: bool = True) -> Branch:
    """The 2T branch from ``start`` by arclength, its first step away from the T orbit (its odd
    part growing; ``away=False``: shrinking, towards the period doubling it was born at), until p
    leaves [p_lo, p_hi] or the branch rejoins a T orbit (module docstring: ``ended`` says which,
    with the rejoining value interpolated where the odd part vanishes).  ``direction`` (+1:
    increasing p) picks the end of the range the continuation aims at."""
    rng = p_hi - p_lo
    p_end = p_hi if direction > 0 else p_lo
    if abs(p_end - start.p) <= 1e-9 * abs(rng):
        # found at the end of the range (the unstable side's point is the curve's last): the
        # branch can only lie towards the other end (continue_branch needs a range to go)
        p_end = p_lo if direction > 0 else p_hi
    first = odd_part(start.z, hb2)
    state = {"largest": odd_fraction(start.z, hb2), "last": first,
             "history": [(start.p, float(np.linalg.norm(first)))]}

    def stop(prev: Point, pt: Point) -> str:
        frac = odd_fraction(pt.z, hb2)
        odd = odd_part(pt.z, hb2)
        last = state["last"]
        history = state["history"]
        state["largest"] = max(state["largest"], frac)
        state["last"] = odd
        if not p_lo - 1e-9 * rng <= pt.p <= p_hi + 1e-9 * rng:
            return "left the range"
        a, b = float(np.linalg.norm(last)), float(np.linalg.norm(odd))
        vanished = frac < REJOIN * state["largest"]
        reversed_ = float(odd @ last) < 0.0
        if reversed_ or vanished:
            if reversed_ and not vanished:
                # the odd part through zero between the two points: its signed amplitude is
                # linear along the arc through the branch point
                q = prev.p + (pt.p - prev.p) * (a / (a + b))
            elif len(history) >= 2 and history[-1][1] < history[-2][1]:
                # it has all but vanished (the corrector may have slid along the T orbit past
                # the branch point): where the squared amplitude of the last two points, linear
                # in the parameter near a period doubling, reaches 0
                (p1, a1), (p2, a2) = history[-2], history[-1]
                q = p2 - a2 ** 2 * (p2 - p1) / (a2 ** 2 - a1 ** 2)
            else:
                q = prev.p
            return f"rejoins a T orbit at {q:.6g}"
        history.append((pt.p, b))
        return ""

    return continue_branch(hb2, start.z, start.p, p_end, ds=1.0 / points, ds_max=ds_max, max_dp=1.0 / points,
                           max_points=max_points, tol=tol, p_scale=abs(rng), stop=stop,
                           orient=np.append(odd_part(start.z, hb2), 0.0) * (1.0 if away else -1.0))


# -- branch points: a multiplier through +1 where the curve does not turn --------------------------

FOLD_WINDOW = 0.03   # a +1 crossing's multiplier within this of 1: where the sampled monodromy may put it


def _real_counted(mu, zero_modes: int) -> np.ndarray:
    """The real multipliers of one point without the 2 zero_modes closest to +1 (the rigid-body
    motions', as floquet.classify leaves them out)."""
    mu = np.asarray(mu, complex)
    keep = np.ones(mu.size, bool)
    if zero_modes:
        keep[np.argsort(np.abs(mu - 1.0))[:2 * zero_modes]] = False
    mu = mu[keep]
    return mu.real[np.abs(mu.imag) <= 1e-6 * np.maximum(np.abs(mu), 1e-300)]


def plus_one_kind(parameters, multipliers, i: int, method: str, zero_modes: int = 0) -> tuple[str, bool | None]:
    """(kind, turns) of the real multiplier through +1 between points i - 1 and i of a curve whose
    points have these ``parameters`` and ``multipliers`` (all of each point's), in the order the
    continuation met them: 'fold' where the parameter turns about the crossing, 'branch-point'
    where it goes on (at a fold the tangent's parameter component changes sign just where the
    multiplier is 1).  "About the crossing": the multiplier that crosses (the unstable side's
    largest real one) is tracked from point to point (the real one nearest its last value) on
    both sides as long as it lies within FOLD_WINDOW of 1 -- the sampled monodromy's multipliers
    are a little off the balance's own singularity (a coarse one by 1e-2 near a sharp fold: its
    verdict there changes a point or two past the turn), so the turn is looked for over the
    points where the crossing may truly be, and the step on either side of them.  A branch point
    so close to a fold that its multiplier is within FOLD_WINDOW of 1 at the turn is reported a
    fold (the label a +1 crossing always had).  ``method`` 'sweep' (no arclength: the points are
    the requested values in order, the curve cannot turn and a fold is jumped over, not crossed)
    and a crossing at an end of the curve (no step on one side) cannot tell: ('fold', None)."""
    p = [float(v) for v in parameters]
    n = len(p)
    if method != "arclength" or not 1 <= i < n:
        return "fold", None
    reals = [_real_counted(m, zero_modes) for m in multipliers]
    a, b = reals[i - 1], reals[i]
    up = a if (a.size and (not b.size or np.max(a) > np.max(b))) else b
    if not up.size:
        return "fold", None
    lead = float(np.max(up))
    window = {i - 1, i}
    for step in (-1, 1):
        j = i - 1 if step < 0 else i
        # from the bracket's own point on this side
        here = reals[j]
        m = float(here[np.argmin(np.abs(here - lead))]) if here.size else lead
        while 0 <= j + step < n:
            nxt = reals[j + step]
            if not nxt.size:
                break
            m = float(nxt[np.argmin(np.abs(nxt - m))])
            if abs(m - 1.0) > FOLD_WINDOW:
                break
            j += step
            window.add(j)
    lo, hi = min(window), max(window)
    if lo < 1 or hi + 1 >= n:
        steps = [p[k] - p[k - 1] for k in range(max(lo, 1), min(hi + 1, n - 1) + 1)]
        if len({np.sign(d) for d in steps if d != 0.0}) > 1:
            return "fold", True
        return "fold", None
    steps = [p[k] - p[k - 1] for k in range(lo, hi + 2)]
    if len({np.sign(d) for d in steps if d != 0.0}) > 1:
        return "fold", True
    return "branch-point", False


def branch_point_direction(hb: HarmonicBalance, candidates, p_scale: float) -> tuple[np.ndarray, dict]:
    """(v, info): the bifurcating branch's direction at a branch point, in the continuation's
    scaled unknowns (z, s = p / p_scale), unit 2-norm: the right singular vector of the bordered
    Jacobian's second-smallest singular value (module docstring), at whichever of ``candidates``
    ((z, p) each: the bracketing points) has the smaller ratio of that value to the largest (the
    nearer the branch point).  ``info``: the point chosen (its index in candidates, its parameter)
    and that ratio."""
    best = None
    for j, (z, p) in enumerate(candidates):
        lin = hb.evaluate(z, p)
        Jy = _bordered_jacobian(hb, z, p, lin, p_scale, 1e-6 * p_scale)
        _, sv, Vt = np.linalg.svd(Jy)
        # Jy is n x (n + 1): n singular values, the kernel's (the tangent) the (n+1)-th, zero
        ratio = float(sv[-1] / sv[0])
        if best is None or ratio < best[0]:
            best = (ratio, j, float(p), Vt[-2].copy())
    ratio, j, p, v = best
    return v / np.linalg.norm(v), {"point": j, "parameter": p, "singular_ratio": ratio}


def start_branch_point(hb: HarmonicBalance, z: np.ndarray, p: float, v: np.ndarray, *, p_scale: float,
                       distinct, tol: float = 1e-9, max_iter: int = 40,
                       amplitudes=AMPLITUDES) -> tuple[dict, list]:
    """The first solution on each side of the bifurcating branch ({+1: Start, -1: Start}, a side
    missing where none was found) from the orbit (z, p) displaced by +- a times the orbit's
    vibration (at least one scaled unit) along v (branch_point_direction: scaled to its largest
    z entry 1), a growing, by the arclength corrector on the hyperplane that holds the
    displacement; ``distinct(z, p)``: whether a solution is not the original branch's orbit.  And
    the attempts, (signed amplitude, outcome) each."""
    vib = float(np.sqrt(np.sum(z.reshape(hb.basis.size, hb.n)[1:] ** 2) / max(hb.n, 1)))
    unit = max(vib, 1.0)
    top = float(np.max(np.abs(v[:-1])))
    if top == 0.0:
        raise SimulationError("branch switching: the branch point's direction has no part in the orbit")
    w = v / top
    found, tried = {}, []
    for sign in (1.0, -1.0):
        for a in amplitudes:
            y0 = np.append(z, 0.0) + sign * a * unit * w
            t = sign * v
            try:
                y, lin, _, ok = _correct(hb, y0, t, p, p_scale, 1e-6 * p_scale, tol, max_iter)
                zz, q = y[:-1], p + y[-1] * p_scale
                if ok and lin is None:
                    lin = hb.evaluate(zz, q)
            except (SimulationError, np.linalg.LinAlgError, FloatingPointError):
                tried.append((sign * a, "failed"))
                continue
            if not ok:
                tried.append((sign * a, "not converged"))
                continue
            if not distinct(zz, q):
                tried.append((sign * a, "the original branch's orbit"))
                continue
            tried.append((sign * a, f"found at {q:.6g}"))
            found[int(sign)] = Start(zz, float(q), lin, f"the arclength corrector from the orbit at {p:.6g} "
                                                         f"{'+' if sign > 0 else '-'} {a:g} x its vibration along "
                                                         f"the bordered Jacobian's second null direction", tried)
            break
    return found, tried


def follow_bifurcating(hb: HarmonicBalance, start: Start, v: np.ndarray, p_lo: float, p_hi: float, departure, *,
                       points: int, max_points: int, ds_max: float, tol: float = 1e-9) -> Branch:
    """One side of the bifurcating branch from ``start`` by arclength, its first step along
    ``v`` (the side's signed direction: away from the original branch), until p leaves
    [p_lo, p_hi] or the branch rejoins the original one: ``departure(z, p)`` (the orbit minus the
    original branch's at the same parameter, scaled unknowns; None where the original branch has
    no orbit there) reverses against the last point's or falls below REJOIN of its largest
    (``ended``: 'rejoins the original branch at <p>', interpolated where the departure vanishes)."""
    rng = p_hi - p_lo
    # the end farther from the start: the branch's own way in p is set by ``orient`` and the stop
    p_end = p_hi if abs(p_hi - start.p) >= abs(start.p - p_lo) else p_lo
    d0 = departure(start.z, start.p)
    state = {"last": d0, "largest": float(np.linalg.norm(d0)) if d0 is not None else 0.0}

    def stop(prev: Point, pt: Point) -> str:
        if not p_lo - 1e-9 * rng <= pt.p <= p_hi + 1e-9 * rng:
            return "left the range"
        d, last = departure(pt.z, pt.p), state["last"]
        state["last"] = d
        if d is None or last is None:
            return ""
        a, b = float(np.linalg.norm(last)), float(np.linalg.norm(d))
        state["largest"] = max(state["largest"], b)
        if float(d @ last) < 0.0:
            # through the original branch between the two points: the departure is linear along
            # the arc through a branch point
            return f"rejoins the original branch at {prev.p + (pt.p - prev.p) * (a / (a + b)):.6g}"
        if b < REJOIN * state["largest"]:
            return f"rejoins the original branch at {pt.p:.6g}"
        return ""

    return continue_branch(hb, start.z, start.p, p_end, ds=1.0 / points, ds_max=ds_max, max_dp=1.0 / points,
                           max_points=max_points, tol=tol, p_scale=abs(rng), stop=stop, orient=v)


def departure_from(points) -> callable:
    """departure(z, p) for follow_bifurcating from the original branch's points ((z, p) each, in
    the continuation's order): z minus the original orbit at p, linearly interpolated between
    each pair of neighbouring points whose parameters bracket p, the nearest of those (a curve
    through folds holds several orbits at one p); None where no pair brackets p."""
    zs = [np.asarray(z, float) for z, _ in points]
    ps = [float(p) for _, p in points]

    def departure(z, p):
        best = None
        for j in range(1, len(ps)):
            lo, hi = sorted((ps[j - 1], ps[j]))
            if not lo <= p <= hi:
                continue
            f = 0.0 if hi == lo else (p - ps[j - 1]) / (ps[j] - ps[j - 1])
            d = z - ((1.0 - f) * zs[j - 1] + f * zs[j])
            if best is None or float(d @ d) < float(best @ best):
                best = d
        return best

    return departure
