"""Floquet stability of a periodic solution: the monodromy matrix from the variational equations
with the Jacobians sampled by the harmonic balance.

The perturbation y = (dx, dv) of a periodic solution obeys y' = A(t) y with
A = [[0, I], [df/dx, df/dv]] along the solution.  The harmonic balance has A at its N equally
spaced samples already (the Newton Jacobian's time-domain Jacobians), so the monodromy matrix is
the product of the exact propagators of A held at each sample over its interval T / N,

    M = exp(A_{N-1} dt) ... exp(A_1 dt) exp(A_0 dt)     (dt = T / N, samples at the middle of
                                                          their interval up to a shift of dt / 2,
                                                          which does not change the multipliers)

-- second order in dt, unconditionally stable for the stiff mesh and bearing modes (the
exponential of each interval is exact for its frozen A), and consistent with the solution it
judges: a solution the harmonic balance finds is judged on the equations it solved.  Integrating
2 n + 1 perturbed states with the compiled time stepper (the alternative) would cost 2 n + 1
runs of a period and differentiate through the integrator's own step error.

Where a contact's force jumps (a flank re-entering with its damper pushing) frozen Jacobians miss
the jump's saltation matrix: saltation.py finds the crossings and gives ``monodromy`` and
``floquet`` the matrices (``saltations``) and the spans that put them at the crossings.

Multipliers mu with |mu| > 1 + tol make the solution unstable.  How a branch loses stability
says which bifurcation it passes: a real multiplier through +1 (a fold, or a symmetry-breaking
branch point), through -1 (period doubling), a complex pair through the unit circle
(Neimark-Sacker, a torus).
"""

from __future__ import annotations

from dataclasses import dataclass

import math
import threading

import numpy as np
from scipy.linalg import expm
from scipy.linalg.lapack import dgeev as _geev

STABILITY_TOL = 1e-3     # |mu| above 1 + this is unstable (the sampled monodromy's own error is far below)

# SteadyOptions.floquet_accuracy = 'verdict': a coarse monodromy first (api.Problem._coarse_floquet:
# balanced groups of up to COARSE_GROUP samples, 4 exponentials and Jacobians at H = 12 instead of
# today's 12), kept where its largest modulus is below 1 - COARSE_MARGIN; else (and wherever a
# contact changes) today's groups.  The coarse error is far inside the margin wherever it was
# measured (benchmarks/floquet_variants.py; docs/steady-state.md "Speed", the fifth round), so
# such a point is stable by either analysis: the verdict is the full analysis's.
COARSE_GROUP = 27          # samples a coarse group holds at its middle one (odd, groups balanced), ...
COARSE_SPAN = 0.27         # ... or fewer, to span at most this share of a mesh period
COARSE_MARGIN = 1e-2       # the coarse monodromy is kept where its largest modulus is below 1 - this
COARSE_MIN_SAMPLES = 56    # ... tried with at least this many samples a mesh period (H >= 6 by default), and
                           # on the planar rigid-ring model only: elsewhere its error was not measured small
# The stated accuracy of a coarse analysis: its multipliers (the six largest, as complex numbers)
# within this of the all-samples monodromy's -- measured at most 1.2e-4 in modulus (the largest
# counted modulus too) and 3.1e-4 as complex numbers over bench_steady.py's two 200-speed sweeps,
# floquet_variants.py's 73 speeds and the 624 points of tests/steady where it was tried (today's
# groups of 9: 6.6e-5 / 3e-5 on the same) -- 80 times inside the margin.
COARSE_ERROR = 5e-4


@dataclass(frozen=True)
class Floquet:
    """Floquet multipliers of one periodic solution (all 2 n, the rigid-body ones left out of
    the verdict), the largest modulus that counts, the verdict, and -- for an unstable one -- how
    the leading multiplier left the unit circle: 'fold' (real, > 1), 'period-doubling' (real,
    < -1) or 'neimark-sacker' (complex pair).  ``grazing``: the orbit has a contact change
    shallower than the harmonic balance resolves (saltation.grazing): multipliers and verdict
    are not to be trusted there.  ``coarse``: the multipliers are the coarse monodromy's
    (SteadyOptions.floquet_accuracy='verdict' at a point whose largest modulus is below
    1 - COARSE_MARGIN, no contact changing): within COARSE_ERROR of the all-samples monodromy's,
    the verdict the fine analysis's; else today's groups' (within ~1e-5)."""

    multipliers: np.ndarray
    max_modulus: float
    stable: bool
    kind: str | None
    grazing: bool = False      # a contact change too shallow for the verdict (saltation.grazing)
    coarse: bool = False       # the coarse monodromy's multipliers (within COARSE_ERROR)

    def to_dict(self) -> dict:
        return {"max_modulus": self.max_modulus, "stable": self.stable, "kind": self.kind, "grazing": self.grazing,
                "coarse": self.coarse,
                "multipliers_re": self.multipliers.real.tolist(), "multipliers_im": self.multipliers.imag.tolist()}


def monodromy(Jx: np.ndarray, Jv: np.ndarray, period_s: float, spans: np.ndarray | None = None,
              saltations=None) -> np.ndarray:
    """The monodromy matrix (2n x 2n) from the sampled Jacobians Jx, Jv (N x n x n), each held
    over an equal share of the period -- or over ``spans`` (N,) shares (``groups``: a sample
    standing for a group of samples around it).  ``saltations``: [(position, L)], the saltation
    matrix S = [[I, 0], [L, I]] (L n x n) of a force jump applied just before the product's entry
    ``position`` (saltation.py: a contact's force jumping as the orbit crosses its surface)."""
    Ms, w = _scaled_monodromy(Jx, Jv, period_s, spans, saltations)
    n = Jx.shape[1]
    return _unscale(Ms, np.r_[np.ones(n), np.full(n, w)])


def _scaled_monodromy(Jx, Jv, period_s, spans, saltations=None):
    """(Ms, w): the monodromy of y_s = (x, v / w), a similarity transform of the monodromy's."""
    N, n, _ = Jx.shape
    dt = np.full(N, period_s / N) if spans is None else (period_s / float(np.sum(spans))) * np.asarray(spans, float)
    # velocities in units of the stiffest frequency: the same multipliers (a similarity
    # transform), a norm of A dt near omega_max dt instead of omega_max^2 dt, so the scaling
    # and squaring of expm needs a few squarings, not twenty
    w = max(float(np.sqrt(np.max(np.abs(Jx)))), 1e-6 / float(np.min(dt)))
    # A dt = [[0, w dt I], [Jx / w dt, Jv dt]], its blocks written in place
    work = _workspace(N, 2 * n)
    A = work[0]
    A[:, :n, :] = 0.0
    diag = np.arange(n)
    A[:, diag, n + diag] = (w * dt)[:, None]
    np.divide(Jx, w, out=A[:, n:, :n])
    A[:, n:, n:] = Jv
    A[:, n:, :] *= dt[:, None, None]
    E = expm_batch(A, first_order=True, work=work[1:])
    if saltations:
        # E_p S with S = [[I, 0], [L, I]] of y, D^-1 S D = [[I, 0], [L / w, I]] of y_s = D^-1 y:
        # the entry's first n columns gain its last n times L / w
        for p, Lm in saltations:
            E[p, :, :n] += E[p, :, n:] @ (np.asarray(Lm, float) / w)
    # (the product's levels are new arrays; a single exponential is the workspace's: copied)
    return (ordered_product(E) if N > 1 else E[0].copy()), w


_WORK = threading.local()


def _workspace(K: int, m: int) -> np.ndarray:
    """A (8 x K x m x m) scratch array kept per thread for the monodromy's matrices and
    expm_batch's powers and polynomial terms.  Fresh temporaries of this size (1 MB for a dozen
    36 x 36 matrices) come from mmap and are paged in anew at every call: ~180 page faults, a
    third of the exponentials' time in a tight loop; kept, they are touched once.  One a shape (a
    few): floquet_accuracy='verdict' alternates the coarse and today's group counts."""
    kept = getattr(_WORK, "arrays", None)
    if kept is None:
        kept = _WORK.arrays = {}
    work = kept.get((K, m))
    if work is None:
        if len(kept) >= 4:
            kept.clear()
        work = kept[(K, m)] = np.empty((8, K, m, m))
    return work


def ordered_product(E: np.ndarray) -> np.ndarray:
    """E[K-1] ... E[1] E[0] of a stack (K x m x m), by pairs: each level one batched product
    (log2 K calls instead of K)."""
    while E.shape[0] > 1:
        K = E.shape[0]
        P = E[1:K - K % 2:2] @ E[0:K - K % 2:2]        # E[2i+1] E[2i]
        E = P if K % 2 == 0 else np.concatenate([P, E[K - 1:]])
    return E[0]


# The exponential of each interval by its Taylor polynomial of degree 12 after scaling to a norm
# bound THETA, then squaring.  The remainder sum_{k > 12} X^k / k! is below THETA^13 / 13! = 2e-16
# of the identity's norm for ||X|| <= THETA (bounded through alpha below): the unit round-off.
_TAYLOR_DEGREE = 12
_THETA = 0.35
_INV_FACTORIAL = np.array([1.0 / math.factorial(k) for k in range(_TAYLOR_DEGREE + 1)])


def _times_first_order(X: np.ndarray, Y: np.ndarray, out: np.ndarray) -> np.ndarray:
    """X Y into out for a stack of first-order matrices X = [[0, a I], [L, R]] (m = 2 n): the
    upper half of the product is a times Y's lower half, the lower half [L, R] Y -- half the
    arithmetic of a full product."""
    n = X.shape[-1] // 2
    np.multiply(X[:, :1, n:n + 1], Y[:, n:, :], out=out[:, :n, :])       # X[:, 0, n] = a
    np.matmul(X[:, n:, :], Y, out=out[:, n:, :])
    return out


def expm_batch(A: np.ndarray, first_order: bool = False, work: np.ndarray | None = None) -> np.ndarray:
    """exp of each matrix of a stack (K x m x m): scaling and squaring with the Taylor polynomial
    of degree 12, one scaling for the stack, every matrix of the stack at once.

    Why not the [13/13] Pade approximant of scipy.linalg.expm: its linear solve (for a dozen
    36 x 36 matrices, one batched LAPACK call) costs seven matrix products here; the Taylor
    polynomial needs five products (Paterson-Stockmeyer: X^2, X^3, X^4, then two in X^4) and
    about four more squarings, as its bound THETA is smaller -- a quarter less in all.

    The scaling 2^-s is chosen from alpha = max(||X^4||^(1/4), ||X^5||^(1/5)) rather than ||X||
    (Al-Mohy & Higham 2009, "A new scaling and squaring algorithm for the matrix exponential":
    a power series' remainder from degree 13 on is bounded through alpha, p (p - 1) <= 13), with
    ||X^5|| bounded by ||X^4|| ||X||: for the monodromy's nearly skew first-order matrices alpha
    is about the spectral radius, half the 1-norm or less -- a squaring fewer.  The powers are
    formed after a first scaling by the 1-norm (no overflow); the power of two by which alpha
    allows to undo it goes into the polynomial's coefficients, whose three combinations of the
    powers are one matrix product (an elementwise operation on the stack costs a fifth of a
    product here).

    ``first_order``: each matrix is [[0, a I], [L, R]] (n x n blocks, a a scalar per matrix: the
    monodromy's first-order form of a second-order system).  Then X^2, X^3 and X^4 are each
    X times the previous power, whose upper half is a times the lower half of the other factor
    and whose lower half [L, R] times it (_times_first_order): a quarter (X^2 = X X, half of
    whose factor is zero or a I) and two halves of a full product instead of three products --
    the same numbers to round-off.

    ``work``: a (7 x K x m x m) scratch array for the powers and the polynomial's terms (the
    result is then a view of it, valid until the next call with it); None: fresh arrays."""
    K, m, _ = A.shape
    norm = float(np.max(np.sum(np.abs(A), axis=-2)))
    s = max(0, int(np.ceil(np.log2(norm / _THETA)))) if norm > 0.0 else 0
    if work is None:
        work = np.empty((7, K, m, m))
    P, B = work[:4], work[4:7]
    np.multiply(A, 2.0 ** -s, out=P[0])
    if first_order:
        X = P[0]
        h = m // 2
        a = X[:, :1, h:h + 1]                              # the scalar a of each matrix
        X2 = P[1]
        # X^2 = [[a L, a R], [R L, a L + R R]]
        np.multiply(a, X[:, h:, :], out=X2[:, :h, :])
        np.matmul(X[:, h:, h:], X[:, h:, :], out=X2[:, h:, :])
        X2[:, h:, h:] += X2[:, :h, :h]
        _times_first_order(X, X2, P[2])
        _times_first_order(X, P[2], P[3])
    else:
        np.matmul(P[0], P[0], out=P[1])
        np.matmul(P[1], P[0], out=P[2])
        np.matmul(P[1], P[1], out=P[3])
    X, X4 = P[0], P[3]
    n4 = float(np.max(np.sum(np.abs(X4), axis=-2)))
    alpha = max(n4 ** 0.25, (n4 * min(norm * 2.0 ** -s, _THETA)) ** 0.2)
    j = min(s, int(np.floor(np.log2(_THETA / alpha)))) if alpha > 0.0 else 0
    s -= j
    c = 2.0 ** j            # the polynomial of c X: its coefficients f_k = c^k / k! of X^k
    f = _INV_FACTORIAL * c ** np.arange(_TAYLOR_DEGREE + 1)
    # sum_k f_k X^k = B0 + X^4 (B1 + X^4 B2), B_i = f_4i I + f_4i+1 X + f_4i+2 X^2 + f_4i+3 X^3 (+ f_12 X^4 in B2)
    coef = np.array([[f[1], f[2], f[3], 0.0],
                     [f[5], f[6], f[7], 0.0],
                     [f[9], f[10], f[11], f[12]]])
    np.matmul(coef, P.reshape(4, -1), out=B.reshape(3, -1))
    # the identity's terms on the diagonals (a strided view of each matrix's m * m values)
    B.reshape(3, K, m * m)[:, :, ::m + 1] += f[[0, 4, 8]][:, None, None]
    B0, B1, B2 = B
    work = P[1]                          # the powers are no longer needed: buffers
    B1 += np.matmul(X4, B2, out=work)
    E = np.matmul(X4, B1, out=B2)
    E += B0
    other = P[2]
    for _ in range(s):
        np.matmul(E, E, out=other)
        E, other = other, E
    return E


def groups(state: np.ndarray, largest: int, balanced: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Which samples the monodromy needs: (indices, spans), the product in that order.

    ``state`` (N x m, bool): the contact state of each nonsmooth element at each of the N equally
    spaced samples of the period (a loaded flank in contact, a back side touched).  Where it does
    not change from one sample to the next the Jacobians are smooth in time, and a run of samples
    can be held at its middle sample over the run's span (the exponential midpoint rule, second
    order in the span, as each frozen sample is in its own): the samples inside a run of constant
    state go in groups of ``largest`` (odd: the middle is a sample) or fewer, each standing for
    its group; the first and last sample of a run -- beside a contact opening or closing, where
    the Jacobian jumps -- stand for themselves.  A period without a change is one cyclic run.
    The product starts where a run does (a cyclic shift: the same multipliers).

    ``balanced``: a run's interior in the fewest odd groups of at most ``largest`` whose sizes
    differ by at most 2 (104 samples in groups of up to 27: 25, 27, 25, 27), not ``largest``
    after ``largest`` and a remainder (27, 27, 27, 23): the coarse analysis's groups, where the
    longest span sets the error and a short remainder group is an exponential for nothing."""
    N = state.shape[0]
    largest = max(1, int(largest) - (1 - int(largest) % 2))      # odd
    change = np.nonzero(np.any(state != np.roll(state, 1, axis=0), axis=1))[0]   # a run starts here
    if change.size == 0:
        runs, interior = [(0, N)], True
    else:
        starts = list(change)
        runs = [(a, (starts[(i + 1) % len(starts)] - a) % N or N) for i, a in enumerate(starts)]
        interior = False
    idx, spans = [], []

    def put(first, count):           # samples first .. first + count - 1 (cyclic) in odd groups
        k = first
        if balanced and count > 0:
            c = -(-count // largest)
            c += (c - count) % 2                 # c odd sizes sum to count: c and count of one parity
            o = count // c - (1 - (count // c) % 2)          # the largest odd size <= count / c
            more = (count - c * o) // 2                      # groups of o + 2
            for i in range(c):
                g = o + 2 if (i * more) // c != ((i + 1) * more) // c else o
                idx.append((k + g // 2) % N)
                spans.append(g)
                k += g
            return
        while count > 0:
            g = min(largest, count)
            if g % 2 == 0:
                g -= 1
            idx.append((k + g // 2) % N)
            spans.append(g)
            k, count = k + g, count - g

    for a, length in runs:
        if interior:
            put(a, length)
        elif length <= 2:
            for j in range(length):
                put((a + j) % N, 1)
        else:
            put(a, 1)
            put((a + 1) % N, length - 2)
            put((a + length - 1) % N, 1)
    return np.array(idx, dtype=int), np.array(spans, dtype=float)


def _unscale(Ms: np.ndarray, D: np.ndarray) -> np.ndarray:
    """M of the original variables from Ms of y_s = diag(1/D) y: M = D Ms D^-1."""
    return (D[:, None] * Ms) / D[None, :]


def classify(multipliers: np.ndarray, zero_modes: int = 0, tol: float = STABILITY_TOL) -> Floquet:
    """The verdict on a set of multipliers: the ``zero_modes`` closest to +1 are the rigid-body
    motions' (each free coordinate gives a pair at 1 -- position and speed -- so 2 per mode)."""
    mu = np.asarray(multipliers, dtype=complex)
    keep = np.ones(mu.size, bool)
    if zero_modes:
        drop = np.argsort(np.abs(mu - 1.0))[:2 * zero_modes]
        keep[drop] = False
    counted = mu[keep]
    if counted.size == 0:
        return Floquet(mu, 0.0, True, None)
    lead = counted[np.argmax(np.abs(counted))]
    modulus = float(abs(lead))
    stable = modulus <= 1.0 + tol
    kind = None
    if not stable:
        if abs(lead.imag) > 1e-6 * modulus:
            kind = "neimark-sacker"
        else:
            kind = "fold" if lead.real > 0 else "period-doubling"
    return Floquet(mu, modulus, stable, kind)


def floquet(Jx: np.ndarray, Jv: np.ndarray, period_s: float, zero_modes: int = 0,
            tol: float = STABILITY_TOL, spans: np.ndarray | None = None, saltations=None) -> Floquet:
    """Multipliers and verdict of the periodic solution whose sampled Jacobians these are
    (``spans``, ``saltations``: as ``monodromy``)."""
    # the eigenvalues of the scaled monodromy: a similarity transform of the monodromy's
    return classify(eigenvalues(_scaled_monodromy(Jx, Jv, period_s, spans, saltations)[0]), zero_modes, tol)


def eigenvalues(M: np.ndarray) -> np.ndarray:
    """The eigenvalues of a real square matrix (complex), by LAPACK's dgeev called directly:
    numpy's eigvals is the same routine behind a few checks and conversions (the same numbers,
    4-7 us less on the monodromy's 36 x 36).  M is overwritten."""
    if not np.all(np.isfinite(M)):
        raise np.linalg.LinAlgError("Floquet: the monodromy matrix is not finite")
    wr, wi, _, _, info = _geev(M, compute_vl=0, compute_vr=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"Floquet: the eigenvalues did not converge (dgeev info {info})")
    return wr + 1j * wi

