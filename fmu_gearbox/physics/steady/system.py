"""What a periodic-steady-state solver needs of a model: the equations of motion of the
deviation from a nominal motion, x'' = f(t, x, x'; p), with f periodic in t of period T(p).

``PeriodicSystem`` is the interface the harmonic balance, the continuation and the Floquet
analysis use; ``GearSystem`` (gear.py) is the gear model's, the small oscillators
(oscillators.py) are the tests' and the documentation's.  Everything is batched: one call
evaluates f at many (t, x, v) at once, because the model's own evaluation (the C kernel's
``gm_kernel_evaluate_batch``) is cheapest that way.
"""

from __future__ import annotations

import numpy as np


class PeriodicSystem:
    """Base class.  Subclasses set ``n_dof``, ``scale`` (n_dof,) -- a typical magnitude of each
    coordinate, in its own unit (m or rad): the solver's norms and finite-difference steps are
    relative to it -- ``zero_modes`` (rigid-body coordinates whose Floquet multipliers are 1 by
    construction; excluded from the stability verdict) and implement ``period`` and ``forces``.
    """

    n_dof: int
    scale: np.ndarray
    zero_modes: int = 0
    fd_relative_step: float = 1e-6   # finite-difference step of the Jacobians, in units of `scale`

    def period(self, p: float) -> float:
        """The period T [s] of the excitation at parameter value p."""
        raise NotImplementedError

    def forces(self, t: np.ndarray, x: np.ndarray, v: np.ndarray, p: float) -> np.ndarray:
        """f(t, x, v; p) at K states: t (K,) [s], x and v (K x n_dof); returns K x n_dof
        accelerations (coordinate units per s^2)."""
        raise NotImplementedError

    def jacobians(self, t: np.ndarray, x: np.ndarray, v: np.ndarray, p: float, central: bool = True):
        """(f, df/dx, df/dv) at K states (K x n, K x n x n, K x n x n): central finite differences
        of ``forces`` in one batched call of K (4 n + 1) states (``central``: whether the caller
        needs them central -- these generic ones always are; gear.GearSystem's compiled ones
        can be forward differences).  Across a contact kink inside
        the step that is the mean of the two sides' slopes -- a generalised derivative, with
        which Newton's method settles on a solution where a sample sits at the contact's edge
        (one-sided slopes make it cycle between the two sides)."""
        K, n = x.shape
        T = self.period(p)
        hx = self.fd_relative_step * self.scale
        hv = hx * (2.0 * np.pi / T)
        m = 4 * n + 1
        X = np.repeat(x[:, None, :], m, axis=1)
        V = np.repeat(v[:, None, :], m, axis=1)
        idx = np.arange(n)
        X[:, 1 + idx, idx] += hx
        X[:, 1 + n + idx, idx] -= hx
        V[:, 1 + 2 * n + idx, idx] += hv
        V[:, 1 + 3 * n + idx, idx] -= hv
        tt = np.repeat(t, m)
        F = self.forces(tt, X.reshape(-1, n), V.reshape(-1, n), p).reshape(K, m, n)
        f0 = F[:, 0]
        # J[k, i, j] = d f_i / d x_j
        Jx = np.transpose((F[:, 1:1 + n] - F[:, 1 + n:1 + 2 * n]) / (2.0 * hx)[None, :, None], (0, 2, 1))
        Jv = np.transpose((F[:, 1 + 2 * n:1 + 3 * n] - F[:, 1 + 3 * n:]) / (2.0 * hv)[None, :, None], (0, 2, 1))
        return f0, Jx, Jv


class Subharmonic(PeriodicSystem):
    """A system's solutions of k of its periods (a period-doubled orbit: k = 2): ``period`` is k
    times the system's, everything else is the system's own (its forces, and its Jacobians with
    the finite-difference steps of its own period).  For the small systems of oscillators.py; the
    gear model sets it on itself (gear.GearSystem.set_subharmonic, SteadyOptions.subharmonic)."""

    def __init__(self, system: PeriodicSystem, k: int):
        if not (isinstance(k, (int, np.integer)) and not isinstance(k, bool) and k >= 1):
            raise ValueError(f"subharmonic: must be an integer >= 1, got {k!r}")
        self.inner, self.subharmonic = system, int(k)
        self.n_dof, self.scale, self.zero_modes = system.n_dof, system.scale, system.zero_modes
        self.fd_relative_step = system.fd_relative_step

    def __getattr__(self, name):
        # the rest (contact_state, compressions, ...) is the system's
        return getattr(self.__dict__["inner"], name)

    def period(self, p: float) -> float:
        return self.subharmonic * self.inner.period(p)

    def forces(self, t, x, v, p):
        return self.inner.forces(t, x, v, p)

    def jacobians(self, t, x, v, p, central: bool = True):
        return self.inner.jacobians(t, x, v, p, central)
