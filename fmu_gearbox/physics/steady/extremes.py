"""The peaks and minima of a periodic solution's forces, found on the orbit rather than read off a
grid.

A steady state's statistics come from a dense series of the forces (Problem.record: 4 N equally
spaced samples of the common period).  The mean and the RMS of a smooth periodic series over
equally spaced samples are exact to the truncation of the series (the trapezoidal rule), but its
largest and smallest values are not: the grid misses the extremum by up to half a spacing h, and
the value by about 1/2 |f''| (h/2)^2.  On seed 000's set-up that was up to 1.4e-4 of the dynamic
force without contact loss and 8e-4 with it (H = 8-16), more than the harmonic series' own error
from H = 12 on (docs/steady-state.md "Peaks on the orbit").

``refine_extremes`` therefore moves each column's grid maxima (and minima) onto the orbit by
successive parabolic interpolation: the parabola through the extremal sample and its two
neighbours, its vertex evaluated on the orbit (the model's forces at the solution's state there),
and the bracket narrowed to the highest point and its neighbours.  Near a smooth extremum the
first vertex is off by O(h^2) in time, so its value by O(h^4); each step improves on that, and two
leave 8e-7 of the dynamic force on seed 000's set-up (against eight).  The result is the largest
(smallest) value the orbit was evaluated at -- never below the grid's maximum (above its
minimum): at a kink (a contact opening at the minimum, a clamped force) or a plateau the parabola
has nothing to improve and the grid's value stands.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ITERATIONS = 2      # parabolic steps: after two, seed 000's peaks are within 8e-7 of the dynamic force of eight steps'


def _candidates(G: np.ndarray, most: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(column, sample, sign) of each column's grid extrema worth refining, maxima (sign +1) then
    minima (-1): its local maxima (cyclic) within one second difference of the column's largest
    sample -- a grid misses a smooth extremum by less than a quarter of |f''| h^2, so a lower local
    maximum cannot hide the true one -- at most ``most`` a column, the highest first; the minima
    alike.  Two humps of nearly one height (a force whose second mesh harmonic is as large as its
    first) are both refined: the grid's higher one need not be the orbit's."""
    C = G.shape[1]
    up, down = np.roll(G, 1, axis=0), np.roll(G, -1, axis=0)
    reach = np.max(np.abs(up - 2.0 * G + down), axis=0)
    near_max = (G >= up) & (G >= down) & (G >= G.max(axis=0) - reach)
    near_min = (G <= up) & (G <= down) & (G <= G.min(axis=0) + reach)
    near = np.concatenate([near_max, near_min], axis=1)          # K x 2C: maxima, then minima
    if int(near.sum(axis=0).max()) > most:
        # more than ``most`` in a column: its highest (lowest) ``most`` (the others ranked out)
        H = np.concatenate([G, -G], axis=1)
        ranked = np.where(near, H, -np.inf)
        top = np.argsort(-ranked, axis=0, kind="stable")[:most]
        near = np.zeros_like(near)
        np.put_along_axis(near, top, np.take_along_axis(np.isfinite(ranked), top, 0), 0)
    rows, cols = np.nonzero(near)
    return cols % C, rows, np.where(cols < C, 1.0, -1.0)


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
    # the searches stacked (minima as maxima of -F); each a bracket of three times a < b < c
    # around its extremal sample b (unwrapped: b's neighbours at -h, +h) and their values
    col, i, sign = _candidates(F, CANDIDATES)
    S = col.size
    at = np.arange(S)
    T3 = t_s[i][:, None] + np.array([-h, 0.0, h])
    F3 = sign[:, None] * F[(i[:, None] + np.arange(-1, 2)) % K, col[:, None]]
    for _ in range(iterations):
        ta, tb, tc = T3.T
        fa, fb, fc = F3.T
        # the vertex of the parabola through the three; b itself where it is flat or not finite
        p, q = (tb - ta) * (fb - fc), (tb - tc) * (fb - fa)
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = tb - 0.5 * ((tb - ta) * p - (tb - tc) * q) / (p - q)
        tv = np.where(np.isfinite(tv), tv, tb)
        tv = np.clip(tv, ta + 1e-3 * (tb - ta), tc - 1e-3 * (tc - tb))     # strictly inside
        fv = sign * evaluate(np.mod(tv, period_s))[at, col]
        fv = np.where(np.isfinite(fv), fv, -np.inf)
        # the new bracket: of the four points in time order, the highest and its two neighbours
        T4, F4 = np.column_stack([T3, tv]), np.column_stack([F3, fv])
        order = np.argsort(T4, axis=1, kind="stable")
        T4, F4 = np.take_along_axis(T4, order, 1), np.take_along_axis(F4, order, 1)
        pick = np.clip(np.argmax(F4, axis=1), 1, 2)[:, None] + np.arange(-1, 2)
        T3, F3 = np.take_along_axis(T4, pick, 1), np.take_along_axis(F4, pick, 1)
    best = F3.max(axis=1)       # the highest point evaluated stays in its bracket
    # each column's best over its searches
    peak = np.full(C, -np.inf)
    low = np.full(C, -np.inf)
    m = sign > 0
    np.maximum.at(peak, col[m], best[m])
    np.maximum.at(low, col[~m], best[~m])
    return peak, -low
