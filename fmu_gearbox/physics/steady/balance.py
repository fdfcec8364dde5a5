"""Harmonic balance by alternating frequency-time evaluation (AFT) and a damped Newton method.

For x(tau) = phi(tau) X (harmonics.Basis) with t = tau T, the residual of x'' = f(t, x, x') is
projected on the basis:

    R(X) = project @ [ ddphi X / T^2 - f(tau_m T, phi X, dphi X / T) ]        (n_basis x n_dof)

f is evaluated in the time domain at the N samples (the model's own nonsmooth forces as they
are, no series of them), the result taken back to the coefficients.  The Jacobian of R comes the
same way from the time-domain Jacobians of f at the samples (PeriodicSystem.jacobians):

    dR/dX = project @ [ ddphi / T^2 (x) I - Jx(tau_m) phi - Jv(tau_m) dphi / T ]

-- no finite differences of the whole residual.  Unknowns and residual are scaled per coordinate
(``system.scale`` and scale (2 pi / T)^2) so that one tolerance serves metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import ctypes
import warnings

import numpy as np
from scipy.linalg import LinAlgWarning, lu_factor
from scipy.linalg.lapack import dgetrs as _getrs

from ...errors import ParameterError, SimulationError
from .. import clib
from .condensed import Condensed, speed_shift
from .harmonics import Basis
from .system import PeriodicSystem

_JACOBIAN = None


def _jacobian_fn():
    global _JACOBIAN
    if _JACOBIAN is None:
        a = ctypes.c_void_p     # arrays as addresses (ndarray.ctypes.data)
        _JACOBIAN = clib.function("gm_balance_jacobian", None, ctypes.c_int, ctypes.c_int, ctypes.c_int, a, a, a, a,
                                  a, a, a, a, ctypes.c_double, a)
    return _JACOBIAN


KINK_TOL = 3e-3   # scaled units (static mesh deflections): the accuracy accepted on a contact kink
KINK_CYCLES = 4   # Newton steps in a row below KINK_TOL without converging: cycling on a kink
# An orbit accepted on a kink leaves a residual (scaled, largest entry) of 8e-4 to 0.13 on seed
# 000's set-ups, a converged one at most 1.2e-7 (measured over the README curve and the backlash
# band's T and 2T curves at H = 8 and 12): between them, the mark of one accepted on a kink
# (SteadyState.kink)
KINK_RESIDUAL = 1e-5
# Reusing a neighbour's Jacobian (``solve(..., reuse=True)``, a sweep): Newton's method with the
# Jacobian's action computed from the time-domain Jacobians df/dx, df/dv kept from the last
# Newton iteration at the new period (``jacobian_times``: small products with the basis and
# the Jacobians a vector, no model call), each linear system solved by GMRES preconditioned by that iteration's LU
# factorisation.  Where the contacts do not change (df/dx, df/dv at a sample depend on the
# speed only through the carrier-frame terms, 1e-5 of the stiffness here) that is Newton's
# method itself at the cost of N model calls and a few back-substitutions an iteration (0.3 ms
# against 5 ms for a fresh Jacobian, its assembly and factorisation, with 450 unknowns).  Where
# the kept Jacobians no longer fit (the step shrinks by less than KRYLOV_RATE an iteration, or
# GMRES with KRYLOV_DIM vectors leaves more than that of the residual) they are refreshed where
# the iteration stands.
KRYLOV_RATE = 0.3
KRYLOV_ITER = 12           # Newton iterations on kept Jacobians before the damped Newton method takes over
KRYLOV_DIM = 12            # GMRES vectors
KRYLOV_FORCING = 1e-3      # GMRES's smallest relative residual (_gmres)
KRYLOV_REFRESH = 2
# The model's residual carries round-off (the absolute shaft angles, the static load against the
# mesh forces) that Newton's steps meet near 1e-9 static deflections close to a resonance; the
# iteration on kept Jacobians is stopped at this multiple of ``tol`` (at most 1e-8 by default:
# a hundred-millionth of the static load in the forces).
KRYLOV_TOL = 10.0
# Newton's method on kept Jacobians solves with their Newton matrix at the new period by the
# Woodbury identity on their low-rank time variation (condensed.py) where that rank is small,
# else by GMRES preconditioned by the kept factorisation
CONDENSE = True
# the relative residual to which an exact Newton direction is solved by GMRES on the condensed
# preconditioner (HarmonicBalance._direction): about what an LU factorisation of the assembled
# matrix (conditioned ~1e5) leaves
EXACT_FORCING = 1e-10


@dataclass
class Linearisation:
    """The residual, its Jacobian and the time-domain data of one evaluation: ``R`` (flattened,
    scaled), ``J`` (dR/dXs, scaled), ``t`` (N,) [s], ``x``, ``v`` (N x n), ``Jx``, ``Jv``
    (N x n x n: df/dx, df/dv at the samples, unscaled; the Floquet analysis reuses them)."""

    R: np.ndarray
    J: np.ndarray | None
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    Jx: np.ndarray | None = None
    Jv: np.ndarray | None = None


@dataclass
class NewtonReport:
    converged: bool
    iterations: int
    residual: float          # scaled residual norm (max) at the end
    step: float              # last scaled step (max)
    history: list = field(default_factory=list)
    kink: bool = False       # converged to KINK_TOL only: Newton cycled across a contact kink
    reused: bool = False     # converged on a neighbour's kept Jacobians (newton_krylov)


class Factor:
    """The LU factorisation of a (scaled) Jacobian with its rows equilibrated, for solves with
    it now and as the preconditioner of later ones (newton_krylov).  ``None`` from ``make`` where
    J is singular."""

    def __init__(self, lu, r):
        self.lu, self.r = lu, r
        self.Jx = self.Jv = None    # the time-domain Jacobians J was assembled from (``keep``)
        self.p = None
        self._condensed = False     # not built yet (None: built, not worth it)

    def condensed(self, hb):
        """The kept Jacobians' Newton matrix in its condensed (Woodbury) form (condensed.py),
        built once; None where their time variation is not of low rank."""
        if self._condensed is False:
            self._condensed = None if self.Jx is None else Condensed.make(hb, self.Jx, self.Jv, self.p)
        return self._condensed

    @classmethod
    def deferred(cls, hb, lin, p) -> Factor:
        """The factorisation of the Newton matrix of ``lin``'s time-domain Jacobians at p, made
        when first needed (``ready``, ``solve``): a sweep on the condensed form never needs it."""
        f = cls(None, None).keep(lin, p)
        f._hb = hb
        return f

    def ready(self) -> bool:
        """Whether the factorisation exists (made now if deferred); False where J is singular."""
        if self.lu is None and getattr(self, "_hb", None) is not None:
            made = Factor.make(self._hb.assemble(self.Jx, self.Jv, self.p))
            self._hb = None
            if made is not None:
                self.lu, self.r = made.lu, made.r
        return self.lu is not None

    def keep(self, lin, p) -> Factor:
        """Keep the time-domain Jacobians of the linearisation this is the factorisation of."""
        self.Jx, self.Jv, self.p = lin.Jx, lin.Jv, p
        return self

    @classmethod
    def make(cls, J: np.ndarray):
        r = np.max(np.abs(J), axis=1)
        r[r == 0.0] = 1.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LinAlgWarning)
            try:
                lu = lu_factor(J / r[:, None], check_finite=False)
            except (ValueError, np.linalg.LinAlgError):
                return None
        d = np.abs(np.diag(lu[0]))
        if not np.all(np.isfinite(d)) or d.min() <= 1e-14 * d.max():
            return None     # singular (a rigid-body mode): least squares, nothing kept
        return cls(lu, r)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if not self.ready():
            raise SimulationError("harmonic balance: the Newton matrix is singular")
        x, info = _getrs(self.lu[0], self.lu[1], b / self.r)
        return x


class HarmonicBalance:
    """The harmonic-balance equations of one PeriodicSystem on one Basis."""

    def __init__(self, system: PeriodicSystem, basis: Basis):
        self.system = system
        self.basis = basis
        self.n = system.n_dof
        self.scale = np.asarray(system.scale, dtype=float)
        if self.scale.shape != (self.n,) or not np.all(self.scale > 0):
            raise ParameterError(f"system.scale: must be {self.n} positive numbers, got {self.scale!r}")
        self.factor: Factor | None = None     # the last Newton Jacobian's, for newton_krylov
        # the time-domain Jacobians by central differences (across a contact kink the mean of
        # the two slopes, what Newton's method needs), or forward ones (half the model
        # evaluations) where the caller knows the forces have no kink (Problem.solve's
        # linear-contact start)
        self.central = True
        self._basis_codes = None
        self._stacked = None
        # (m, Jx, Jv): fresh Jacobians at two samples m of the last solution, when the caller has
        # them (a sweep's Floquet analysis), for the next speed's shift (condensed.speed_shift)
        self.fresh_jacobians = None

    @property
    def size(self) -> int:
        return self.basis.size * self.n

    # -- scaled <-> physical -----------------------------------------------------------------------
    def unscale(self, z: np.ndarray) -> np.ndarray:
        """Scaled flat unknowns -> coefficient matrix X (n_basis x n)."""
        return z.reshape(self.basis.size, self.n) * self.scale

    def rescale(self, X: np.ndarray) -> np.ndarray:
        return (X / self.scale).ravel()

    def residual_scale(self, p: float) -> np.ndarray:
        cached = getattr(self, "_residual_scale", None)
        if cached is None or cached[0] != p:
            w = 2.0 * np.pi / self.system.period(p)
            cached = (p, self.scale * w * w)
            self._residual_scale = cached
        return cached[1]

    # -- the equations -----------------------------------------------------------------------------
    def samples(self, X: np.ndarray, p: float):
        """(T, t, x, v, acc) at the N samples of the solution X at p: x, v and acc are row blocks
        of one product with phi, dphi / T and ddphi / T^2 stacked (kept for the last p: a
        Newton iteration's residuals are at one speed) -- one array operation a residual
        instead of five."""
        if self._stacked is None or self._stacked[0] != p:
            T = self.system.period(p)
            b = self.basis
            self._stacked = (p, T, b.tau * T, np.vstack([b.phi, b.dphi / T, b.ddphi / (T * T)]))
        _, T, t, B = self._stacked
        N = self.basis.samples
        Y = B @ X
        return T, t, Y[:N], Y[N:2 * N], Y[2 * N:]

    def evaluate(self, z: np.ndarray, p: float, jacobian: bool | str = True) -> Linearisation:
        """Scaled residual (and Jacobian w.r.t. the scaled unknowns) at scaled unknowns z;
        ``jacobian='samples'``: the time-domain Jacobians only, the matrix not assembled
        (``assemble`` makes it)."""
        X = self.unscale(z)
        T, t, x, v, acc = self.samples(X, p)
        b, n, nb = self.basis, self.n, self.basis.size
        if jacobian:
            f, Jx, Jv = self.system.jacobians(t, x, v, p, central=self.central)
        else:
            f, Jx, Jv = self.system.forces(t, x, v, p), None, None
        if not np.all(np.isfinite(f)):
            raise SimulationError("harmonic balance: the model's accelerations are not finite at the trial "
                                  "solution (a diverged Newton step)")
        rs = self.residual_scale(p)
        acc -= f                              # (a block of samples' own product: free to reuse)
        R = b.project @ acc
        R /= rs
        R = R.ravel()
        if not jacobian:
            return Linearisation(R, None, t, x, v)
        if jacobian == "samples":
            return Linearisation(R, None, t, x, v, Jx, Jv)
        return Linearisation(R, self.assemble(Jx, Jv, p), t, x, v, Jx, Jv)

    def assemble(self, Jx: np.ndarray, Jv: np.ndarray, p: float) -> np.ndarray:
        """The scaled Newton matrix dR/dz from the time-domain Jacobians at the samples."""
        b, n, nb = self.basis, self.n, self.basis.size
        T = self.system.period(p)
        rs = self.residual_scale(p)
        J = self._galerkin_jacobian(Jx, Jv, T)
        J[:, np.arange(n), :, np.arange(n)] += (b.project @ b.ddphi / (T * T))[None, :, :]
        # scaled: rows by the residual scale, columns by the coordinate scale
        J *= self.scale[None, None, None, :]
        J /= rs[None, :, None, None]
        return J.reshape(nb * n, nb * n)

    def _galerkin_jacobian(self, Jx: np.ndarray, Jv: np.ndarray, T: float) -> np.ndarray:
        """-project [Jx phi + Jv phi' / T] (nb x n x nb x n, unscaled), from the discrete Fourier
        sums of Jx and Jv over the samples at the frequencies k_a +- k_b (one matrix product for
        all), each entry then four table values (gm_balance_jacobian, csrc/model/gm_balance.c)
        instead of a sum over the N samples: 0.6 ms instead of 2.3 ms in numpy for 450 unknowns."""
        return self.galerkin(Jx, Jv, T)

    def galerkin(self, Jx: np.ndarray, Jv: np.ndarray, T: float) -> np.ndarray:
        """-project [Jx phi + Jv phi' / T] for sampled matrices Jx, Jv of any size N x n x n
        (``_galerkin_jacobian``'s; condensed.py uses it on the variation's r x r factors)."""
        b, nb, N = self.basis, self.basis.size, self.basis.samples
        n = Jx.shape[1]
        if self._basis_codes is None:
            kk = np.r_[0, np.repeat(b.k[1:], 2)].astype(np.int32)
            kind = np.r_[0, np.tile([0, 1], b.k.size - 1)].astype(np.int32)
            w = np.r_[1.0 / N, np.full(nb - 1, 2.0 / N)]
            f = np.unique(np.r_[np.add.outer(b.k, b.k).ravel(), np.subtract.outer(b.k, b.k).ravel()] % N)
            row = np.full(N, -1, dtype=np.int32)
            row[f] = np.arange(f.size, dtype=np.int32)
            arg = 2.0 * np.pi * np.outer(f, np.arange(N)) / N
            self._basis_codes = (kind, kk, w, row, np.vstack([np.cos(arg), np.sin(arg)]), f.size)
        kind, kk, w, row, trig, F = self._basis_codes
        sums = trig @ np.hstack([Jx.reshape(N, n * n), Jv.reshape(N, n * n)])
        nn = n * n
        tables = [np.ascontiguousarray(a) for a in (sums[:F, :nn], sums[F:, :nn], sums[:F, nn:], sums[F:, nn:])]
        J = np.empty((nb, n, nb, n))
        _jacobian_fn()(nb, n, N, kind.ctypes.data, kk.ctypes.data, w.ctypes.data, row.ctypes.data,
                       *(a.ctypes.data for a in tables), float(T), J.ctypes.data)
        return J

    def dR_dp(self, z: np.ndarray, p: float, R0: np.ndarray, dp: float) -> np.ndarray:
        """Finite difference of the scaled residual in the parameter (one evaluation of f)."""
        R1 = self.evaluate(z, p + dp, jacobian=False).R
        # the residual scale depends on p through T: compare like with like
        rs0, rs1 = self.residual_scale(p), self.residual_scale(p + dp)
        R1 = (R1.reshape(-1, self.n) * (rs1 / rs0)).ravel()
        return (R1 - R0) / dp

    def jacobian_times(self, Jx: np.ndarray, Jv: np.ndarray, p: float):
        """The function w -> dR/dz (scaled) w at parameter p, from time-domain Jacobians Jx, Jv
        (N x n x n) at the samples: the Galerkin projection of w'' - Jx w - Jv w' (``evaluate``'s
        Jacobian applied to one vector without forming it; two products with the basis and one
        batched with the Jacobians)."""
        b, n = self.basis, self.n
        T = self.system.period(p)
        N = b.samples
        B = np.vstack([b.phi, b.dphi / T, b.ddphi / (T * T)])
        JJ = np.concatenate([Jx, Jv], axis=2)
        P = b.project
        inv_rs = 1.0 / self.residual_scale(p)
        scale = self.scale

        def times(w):
            S = B @ (w.reshape(-1, n) * scale)
            y = S[2 * N:] - np.matmul(JJ, np.concatenate([S[:N], S[N:2 * N]], axis=1)[:, :, None])[:, :, 0]
            return ((P @ y) * inv_rs).ravel()

        return times

    def newton_krylov(self, z0: np.ndarray, p: float, tol: float = 1e-9):
        """Newton's method on the kept Jacobians (module constants): (z, the linearisation --
        residual only -- of the last iterate before z, report), or (None, the best iterate,
        None) when it diverges or does not converge in KRYLOV_ITER iterations.  Converged when
        the step, continued as a geometric series at its measured rate, is below KRYLOV_TOL x
        ``tol`` (relative to max(1, |z|))."""
        z = np.array(z0, dtype=float)
        lin = self.evaluate(z, p, jacobian=False)
        best = (float(np.linalg.norm(lin.R)), z)
        prev, refreshed = None, 0
        times = kept = None
        for it in range(1, KRYLOV_ITER + 1):
            f = self.factor
            # each linear system solved only as far as the Newton iteration needs: to KRYLOV_FORCING
            # while the step is large, roughly once it is within ten times the tolerance (the
            # last solve only shows that the step has become negligible)
            lim = KRYLOV_TOL * tol * max(1.0, float(np.max(np.abs(z))))
            cond = f.condensed(self) if CONDENSE else None
            if cond is not None:
                # the kept Jacobians' own Newton matrix at this period, inverted through their
                # low-rank time variation (condensed.py): no Krylov iteration
                if cond._at[0] != p:
                    shift = (speed_shift(self.system, f.Jx, f.Jv, lin.t, lin.x, lin.v, p, self.fresh_jacobians)
                             if f.p != p else None)
                    self.fresh_jacobians = None
                    cond.at(p, shift)
                dz, reached = cond.at(p).solve(-lin.R), 0.0
            else:
                if times is None or f is not kept:
                    times, kept = self.jacobian_times(f.Jx, f.Jv, p), f
                dz, reached = _gmres(times, f.solve, -lin.R, 0.1 * lim, KRYLOV_DIM)
            step = float(np.max(np.abs(dz)))
            rate = step / prev if prev else 0.0
            # an inexact Newton step (GMRES short of its forcing) still contracts, by about the
            # residual it reached: taken if that is below KRYLOV_RATE as well
            if not (reached <= KRYLOV_RATE and np.isfinite(step) and rate <= KRYLOV_RATE):
                if refreshed >= KRYLOV_REFRESH:
                    break       # fresh Jacobians did not help (a contact kink): the damped Newton method
                # the kept Jacobians no longer fit: fresh ones where the iteration stands
                # (the Newton matrix assembled and factorised only where the condensed form
                # does not serve: Factor.deferred)
                lin = self.evaluate(z, p, jacobian="samples")
                factor = Factor.deferred(self, lin, p)
                cond = factor.condensed(self) if CONDENSE else None
                if cond is None and not factor.ready():
                    break
                self.factor = factor
                refreshed += 1
                dz = cond.at(p).solve(-lin.R) if cond is not None else factor.solve(-lin.R)
                step, rate, reached = float(np.max(np.abs(dz))), 0.0, 0.0
            if step * (1.0 + rate / (1.0 - rate)) / (1.0 - min(reached, 0.5)) <= lim:
                if prev is not None or refreshed:
                    return z + dz, lin, NewtonReport(True, it, float(np.max(np.abs(lin.R))), step, reused=True)
            z = z + dz
            try:
                lin = self.evaluate(z, p, jacobian=False)
            except SimulationError:
                break
            norm = float(np.linalg.norm(lin.R))
            if norm < best[0]:
                best = (norm, z)
            elif norm > 10.0 * best[0]:
                break       # diverging
            prev = step
        return None, best[1], None

    def solve(self, z0: np.ndarray, p: float, tol: float = 1e-9, max_iter: int = 40,
              reuse: bool = False, matrix: bool = True) -> tuple[np.ndarray, Linearisation, NewtonReport]:
        """Damped Newton from z0 at a fixed parameter value: (z, linearisation at z, report).
        Converged when the scaled step is below ``tol`` (relative to max(1, |z|)).  ``reuse``:
        first Newton's method on the Jacobians kept from the last Newton iteration (a
        neighbouring solution's; ``newton_krylov``), the damped Newton method from its best
        iterate if that fails.  ``matrix``: whether the returned linearisation has its assembled
        Newton matrix (``J``; its time-domain Jacobians it has in any case)."""
        z = np.array(z0, dtype=float)
        if reuse and self.factor is not None and self.factor.Jx is not None:
            zc, got, rep = self.newton_krylov(z, p, tol)
            if zc is not None:
                return zc, got, rep
            z = got                 # the best iterate: the damped Newton method from there
        # the Jacobians at the samples only: the Newton matrix is inverted in condensed form
        # where that serves (``_direction``), assembled only where it does not
        mode = "samples" if CONDENSE else True
        lin = self.evaluate(z, p, jacobian=mode)
        rep = NewtonReport(False, 0, float(np.max(np.abs(lin.R))), np.inf)
        start = max(float(np.linalg.norm(lin.R)), 1e-300)
        best_kink, small_steps = None, 0
        exact = not CONDENSE
        for it in range(1, max_iter + 1):
            dz, condensed = self._direction(lin, p, exact=exact)
            rep.iterations = it
            if float(np.max(np.abs(dz))) <= tol * max(1.0, float(np.max(np.abs(z)))):
                # converged: the last correction is taken; the linearisation 1e-9 away stays (its
                # Jacobian serves the Floquet analysis and the next continuation step)
                z = z + dz
                rep.step, rep.converged = float(np.max(np.abs(dz))), True
                break
            merit = np.linalg.norm(lin.R)
            accepted, trial, lam, best = self._line_search(z, dz, p, merit, mode)
            if not accepted and condensed:
                # no step along the condensed inverse's direction lowers the residual enough (a
                # contact kink in the way): the exact Newton direction, from here on
                exact = True
                dz, condensed = self._direction(lin, p, exact=True)
                accepted, trial, lam, best = self._line_search(z, dz, p, merit, mode)
            if not accepted:
                if best[1] is not None:
                    _, trial, lam = best
                else:
                    # no step lowers the residual (a kink of the nonsmooth residual in the way):
                    # a short step anyway -- it moves off the kink -- unless the residual has
                    # grown far beyond where Newton began (a divergence: not converged)
                    if trial is None or np.linalg.norm(trial.R) > 1e3 * start:
                        break
            z = z + lam * dz
            lin = trial if trial.Jx is not None else self.evaluate(z, p, jacobian=mode)
            rep.step, rep.residual = float(np.max(np.abs(lam * dz))), float(np.max(np.abs(lin.R)))
            rep.history.append((rep.step, rep.residual, lam))
            if float(np.max(np.abs(dz))) <= KINK_TOL:
                small_steps += 1
                if best_kink is None or np.linalg.norm(lin.R) < best_kink[0]:
                    best_kink = (float(np.linalg.norm(lin.R)), z.copy(), lin)
                if small_steps >= KINK_CYCLES:
                    break      # cycling on a kink: take the best iterate (below)
            else:
                small_steps = 0
        if not rep.converged and best_kink is not None:
            # Newton cycles across a kink of the nonsmooth residual (a sample's contact opening
            # and closing between iterates) with Newton steps below KINK_TOL static deflections:
            # the best iterate is the solution to that accuracy
            _, z, lin = best_kink
            rep.converged = rep.kink = True
        if matrix and lin.J is None and lin.Jx is not None:
            lin.J = self.assemble(lin.Jx, lin.Jv, p)      # the returned linearisation has its matrix
        return z, lin, rep

    def _line_search(self, z, dz, p, merit, mode):
        """Backtracking on the residual norm (Armijo-like) along dz from z: a full step through a
        contact switch can overshoot far.  The full step is tried with its Jacobians (it is
        usually taken, and then needed).  (accepted, trial linearisation, step length, the
        lowest residual met as (norm, linearisation, step length))."""
        lam, trial = 1.0, None
        best = (merit, None, 0.0)
        while lam > 1e-3:
            try:
                trial = self.evaluate(z + lam * dz, p, jacobian=mode if lam == 1.0 else False)
                norm = np.linalg.norm(trial.R)
                if norm <= (1.0 - 0.25 * lam) * merit:
                    return True, trial, lam, best
                if norm < best[0]:
                    best = (norm, trial, lam)
            except SimulationError:
                trial = None
            lam *= 0.5
        return False, trial, lam, best

    def _direction(self, lin: Linearisation, p: float, exact: bool) -> tuple[np.ndarray, bool]:
        """The Newton step -J^-1 R at ``lin`` (its time-domain Jacobians), kept as ``factor`` for
        newton_krylov: (step, whether by the condensed inverse).  The condensed (Woodbury)
        inverse of condensed.py where the Jacobians' time variation is of low rank and
        ``exact`` is false -- exact to its truncation (1e-3 of the variation), a quarter of the
        assembly and LU factorisation of the full matrix (nb n = 450 unknowns: 1 and 2.5 ms);
        where ``exact``, GMRES preconditioned by it to EXACT_FORCING -- else the LU
        factorisation of the assembled matrix (least squares where it is singular).
        ``solve`` takes the exact direction from the first iteration on in which no step along
        the condensed one lowers the residual enough (a contact kink)."""
        factor = Factor.deferred(self, lin, p)
        self.factor = factor
        if CONDENSE:
            cond = factor.condensed(self)
            if cond is not None:
                try:
                    inverse = cond.at(p).solve
                    dz = inverse(-lin.R)
                except np.linalg.LinAlgError:
                    dz = None
                if dz is not None and np.all(np.isfinite(dz)):
                    if not exact:
                        return dz, True
                    # the exact direction without the assembled matrix: GMRES on its action,
                    # preconditioned by the condensed inverse (its error, 1e-3, leaves a few
                    # vectors to EXACT_FORCING: 0.5 ms against 3.8 for the assembly and LU)
                    x, reached = _gmres(self.jacobian_times(lin.Jx, lin.Jv, p), inverse, -lin.R, 0.0, KRYLOV_DIM,
                                        floor=EXACT_FORCING)
                    if reached <= 10.0 * EXACT_FORCING and np.all(np.isfinite(x)):
                        return x, False
        if lin.J is None:
            lin.J = self.assemble(lin.Jx, lin.Jv, p)
        if factor.lu is None:
            made = Factor.make(lin.J)
            if made is None:
                self.factor = None
                return _solve(lin.J, -lin.R), False
            factor.lu, factor.r, factor._hb = made.lu, made.r, None
        return factor.solve(-lin.R), False


def _solve(J: np.ndarray, b: np.ndarray) -> np.ndarray:
    """J x = b with row equilibration; least squares where J is singular (a rigid-body mode)."""
    r = np.max(np.abs(J), axis=1)
    r[r == 0.0] = 1.0
    try:
        x = np.linalg.solve(J / r[:, None], b / r)
        if np.all(np.isfinite(x)):
            return x
    except np.linalg.LinAlgError:
        pass
    return np.linalg.lstsq(J / r[:, None], b / r, rcond=None)[0]


def _gmres(apply, precondition, b: np.ndarray, target: float, dim: int,
           floor: float = KRYLOV_FORCING) -> tuple[np.ndarray, float]:
    """x with precondition(apply(x)) = precondition(b), by GMRES from x = 0 with at most ``dim``
    vectors (Givens rotations for the small least-squares problem), to the relative residual
    that makes the error about ``target`` (the preconditioned right-hand side -- the step the
    preconditioner alone would give -- times the residual), within ``floor`` and 0.3:
    (x, the relative preconditioned residual reached; inf on a breakdown)."""
    r0 = precondition(b)
    beta = float(np.linalg.norm(r0))
    if beta == 0.0 or not np.isfinite(beta):
        return r0, 0.0 if beta == 0.0 else np.inf
    forcing = min(max(target / float(np.max(np.abs(r0))), floor), 0.3)
    Q = np.empty((dim + 1, b.size))
    H = np.zeros((dim + 1, dim))
    cs, sn = np.zeros(dim), np.zeros(dim)
    g = np.zeros(dim + 1)
    g[0] = beta
    Q[0] = r0 / beta
    k_used = dim
    for k in range(dim):
        w = precondition(apply(Q[k]))
        h = Q[:k + 1] @ w                 # classical Gram-Schmidt, twice (as stable as modified)
        w -= h @ Q[:k + 1]
        h2 = Q[:k + 1] @ w
        w -= h2 @ Q[:k + 1]
        H[:k + 1, k] = h + h2
        H[k + 1, k] = float(np.linalg.norm(w))
        for j in range(k):                # the earlier rotations on the new column
            a, c = H[j, k], H[j + 1, k]
            H[j, k], H[j + 1, k] = cs[j] * a + sn[j] * c, -sn[j] * a + cs[j] * c
        rr = float(np.hypot(H[k, k], H[k + 1, k]))
        if rr == 0.0 or not np.isfinite(rr):
            k_used = k
            break
        cs[k], sn[k] = H[k, k] / rr, H[k + 1, k] / rr
        H[k, k], H[k + 1, k] = rr, 0.0
        g[k + 1], g[k] = -sn[k] * g[k], cs[k] * g[k]
        if abs(g[k + 1]) <= forcing * beta:
            k_used = k + 1
            break
        nw = float(np.linalg.norm(w))
        if nw <= 1e-14 * beta:          # an invariant subspace: the solution is in it
            k_used = k + 1
            break
        Q[k + 1] = w / nw
    if k_used == 0:
        return np.zeros_like(b), np.inf
    y = np.linalg.solve(np.triu(H[:k_used, :k_used]), g[:k_used])
    return Q[:k_used].T @ y, abs(float(g[k_used])) / beta
