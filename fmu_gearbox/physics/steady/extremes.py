"""The peaks and minima of a periodic solution's forces, found on the orbit rather than read off a
grid.

A steady state's statistics come from a dense series of the forces (Problem.record: 4 N equally
spaced samples of the common period).  The mean and the RMS of a smooth periodic series over
equally spaced samples are exact to the truncation of the series (the trapezoidal rule), but its
largest and smallest values are not: the grid misses the extremum by up to half a spacing h, and
the value by about 1/2 |f''| (h/2)^2 -- for the 12th harmonic of the period over 416 samples
(pi 12 / 416)^2 / 2 = 4e-3 of that harmonic's amplitude.  On seed 000's set-up (H = 12) that was
4e-4 of the dynamic force, a hundred times the harmonic series' own error (1e-6 on the RMS), and
it did not fall with H.

``refine_extremes`` therefore moves each column's grid maximum (and minimum) onto the orbit by
successive parabolic interpolation: the parabola through the extremal sample and its two
neighbours, its vertex evaluated on the orbit (the model's forces at the solution's state there),
and the bracket narrowed to the best three points.  Near a smooth extremum each iteration raises
the order of the error (the first vertex is off by O(h^2) in time, O(h^4) in value), so a few
iterations reach the round-off of the series.  The result is the largest (smallest) value the
orbit was evaluated at -- never below the grid's maximum (above its minimum): at a kink (a contact
opening at the minimum, a clamped force) or a plateau the parabola has nothing to improve and the
grid's value stands.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ITERATIONS = 3      # parabolic steps: after three, seed 000's peaks are within 6e-8 of the dynamic force of six steps'


def _candidates(G: np.ndarray, most: int) -> tuple[np.ndarray, np.ndarray]:
    """(column, sample) of each column's grid maxima worth refining: its local maxima (cyclic)
    within one second difference of the column's largest sample -- a grid misses a smooth
    extremum by less than a quarter of |f''| h^2, so a lower local maximum cannot hide the true
    one -- at most ``most`` a column, the highest first.  Two humps of nearly one height (a force
    whose second mesh harmonic is as large as its first) are both refined: the grid's higher one
    need not be the orbit's."""
    K, C = G.shape
    up, down = np.roll(G, 1, axis=0), np.roll(G, -1, axis=0)
    local = (G >= up) & (G >= down)
    reach = np.max(np.abs(up - 2.0 * G + down), axis=0)
    top = G.max(axis=0)
    near = local & (G >= top - reach)
    cols, rows = [], []
    for j in range(C):
        idx = np.nonzero(near[:, j])[0]
        if idx.size > most:
            idx = idx[np.argsort(G[idx, j])[::-1][:most]]
        cols.append(np.full(idx.size, j))
        rows.append(idx)
    return np.concatenate(cols), np.concatenate(rows)


CANDIDATES = 4      # local maxima refined per column and extremum (_candidates)


def refine_extremes(evaluate: Callable[[np.ndarray], np.ndarray], t_s: np.ndarray, F: np.ndarray, period_s: float,
                    iterations: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(peak, minimum) of each column of the periodic series F (K x C) sampled at the equally
    spaced times t_s (K, one period ``period_s`` [s]): each column's largest and smallest value on
    the orbit near its grid extrema (module docstring, _candidates).  ``evaluate(times)`` gives the
    series' values at arbitrary times (M, [s]) as an M x C array; the search at row m of ``times``
    reads its own column from row m (one call an iteration for every column and both extrema)."""
    K, C = F.shape
    h = period_s / K
    iterations = ITERATIONS if iterations is None else iterations
    # the searches stacked: maxima, then minima as maxima of -F
    cmax, imax = _candidates(F, CANDIDATES)
    cmin, imin = _candidates(-F, CANDIDATES)
    col = np.r_[cmax, cmin]
    i = np.r_[imax, imin]
    sign = np.r_[np.ones(cmax.size), -np.ones(cmin.size)]
    S = col.size
    # the bracket: times a < b < c around the extremal sample b (unwrapped: b's neighbours at -h, +h)
    tb = t_s[i]
    ta, tc = tb - h, tb + h
    fb = sign * F[i, col]
    fa = sign * F[(i - 1) % K, col]
    fc = sign * F[(i + 1) % K, col]
    best = fb.copy()
    for _ in range(iterations):
        # the vertex of the parabola through (a, fa), (b, fb), (c, fc); none where it is flat
        p, q = (tb - ta) * (fb - fc), (tb - tc) * (fb - fa)
        den = p - q
        num = (tb - ta) * p - (tb - tc) * q
        ok = (den != 0.0) & np.isfinite(fa + fb + fc)
        if not np.any(ok):
            break
        tv = np.where(ok, tb - 0.5 * np.divide(num, den, out=np.zeros_like(num), where=ok), tb)
        # strictly inside the bracket (a vertex on b itself: nothing to learn, the search ends)
        tv = np.clip(tv, ta + 1e-3 * (tb - ta), tc - 1e-3 * (tc - tb))
        ok &= tv != tb
        if not np.any(ok):
            break
        rows = evaluate(np.mod(tv, period_s))
        fv = sign * rows[np.arange(S), col]
        fv = np.where(ok & np.isfinite(fv), fv, -np.inf)
        best = np.maximum(best, fv)
        # the new bracket: the vertex replaces b if it is higher (b then the outer point on its
        # side), else it replaces the outer point on its own side
        higher = fv > fb
        left = tv < tb
        na = np.where(higher, np.where(left, ta, tb), np.where(left, tv, ta))
        nfa = np.where(higher, np.where(left, fa, fb), np.where(left, fv, fa))
        nc = np.where(higher, np.where(left, tb, tc), np.where(left, tc, tv))
        nfc = np.where(higher, np.where(left, fb, fc), np.where(left, fc, fv))
        nb = np.where(higher, tv, tb)
        nfb = np.where(higher, fv, fb)
        keep = ~ok
        ta, fa = np.where(keep, ta, na), np.where(keep, fa, nfa)
        tc, fc = np.where(keep, tc, nc), np.where(keep, fc, nfc)
        tb, fb = np.where(keep, tb, nb), np.where(keep, fb, nfb)
    # each column's best over its searches
    peak = np.full(C, -np.inf)
    low = np.full(C, -np.inf)
    m = sign > 0
    np.maximum.at(peak, col[m], best[m])
    np.maximum.at(low, col[~m], best[~m])
    return peak, -low
