"""Truncated Fourier series of a periodic response over one period T, sampled for the
alternating frequency-time (AFT) method.

Time is normalised, tau = t / T in [0, 1).  A response with harmonic indices ``k`` (integers
>= 0, k = 0 the mean) is

    x(tau) = c_0 + sum_{k > 0} (a_k cos 2 pi k tau + b_k sin 2 pi k tau)

and is held as a matrix X (n_basis x n_dof): one row per basis function (the mean, then a
cos/sin pair per index), one column per coordinate.  ``Basis`` gives the N sample values of the
basis functions and their tau-derivatives (``x(tau_m) = phi @ X``, ``dx/dtau = dphi @ X``) and
the projection back (``X = project @ x(tau_m)``: exact for a series whose highest index is below
N / 2, the discrete Galerkin projection of the harmonic balance otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError


def harmonic_set(harmonics: int, periods: int = 1, sidebands: int = 0, subharmonic: int = 1) -> np.ndarray:
    """The harmonic indices of the common period T = ``periods`` base periods (a mesh period):
    every multiple i * periods (i = 0..harmonics) of the base frequency with ``sidebands``
    neighbours k = i * periods +- j (j <= sidebands) on each side -- the extended harmonic balance
    of Guo, Keller & Parker (2014): mesh harmonics with carrier-rate sidebands.  ``periods`` = 1
    gives every index 0..harmonics.

    ``subharmonic`` = k > 1: the indices of the period k T (multiples of 1 / (k T)): every index m of
    the set above becomes k m, and its k - 1 neighbours on each side join it (k m + r, |r| < k), up
    to k times the highest -- for one mesh period every index 0..k H, the same highest frequency.
    A T-periodic response is the subset k m, so a solution of the period T is one of the period k T
    (the subharmonic orbit a period doubling creates has its energy at the odd indices, k = 2)."""
    if not (isinstance(harmonics, (int, np.integer)) and harmonics >= 1):
        raise ParameterError(f"harmonics: must be an integer >= 1, got {harmonics!r}")
    if not (isinstance(periods, (int, np.integer)) and periods >= 1):
        raise ParameterError(f"periods: must be an integer >= 1 (base periods in the common period), got {periods!r}")
    if not (isinstance(sidebands, (int, np.integer)) and sidebands >= 0):
        raise ParameterError(f"sidebands: must be an integer >= 0, got {sidebands!r}")
    if not (isinstance(subharmonic, (int, np.integer)) and not isinstance(subharmonic, bool) and subharmonic >= 1):
        raise ParameterError(f"subharmonic: must be an integer >= 1 (common periods in the solution's period), "
                             f"got {subharmonic!r}")
    if periods == 1:
        base = np.arange(harmonics + 1)
    else:
        ks = {i * periods + j for i in range(harmonics + 1) for j in range(-sidebands, sidebands + 1)}
        base = np.array(sorted(k for k in ks if k >= 0))
    if subharmonic == 1:
        return base
    k = int(subharmonic)
    top = k * int(base[-1])
    ks = {k * int(m) + r for m in base for r in range(-(k - 1), k)}
    return np.array(sorted(i for i in ks if 0 <= i <= top))


@dataclass(frozen=True)
class Basis:
    """Sampled basis functions of a harmonic set (see the module docstring).

    ``k``: harmonic indices (k[0] == 0); ``samples``: N; ``tau`` (N,): the sample times / T;
    ``phi``, ``dphi``, ``ddphi`` (N x n_basis): the basis functions and their first and second
    tau-derivatives at the samples; ``project`` (n_basis x N): samples -> coefficients.
    """

    k: np.ndarray
    samples: int
    tau: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    project: np.ndarray

    @property
    def size(self) -> int:
        return self.phi.shape[1]

    @classmethod
    def make(cls, k, samples: int) -> Basis:
        k = np.asarray(k, dtype=int)
        if k.ndim != 1 or k.size == 0 or k[0] != 0 or np.any(np.diff(k) <= 0):
            raise ParameterError("harmonics: the index set must start at 0 (the mean) and increase")
        if not (isinstance(samples, (int, np.integer)) and samples > 2 * int(k[-1])):
            raise ParameterError(f"samples: must be an integer > 2 x the highest harmonic index "
                                 f"({2 * int(k[-1])}) so that the projection is exact, got {samples!r}")
        tau = np.arange(samples) / samples
        w = 2.0 * np.pi * k[1:]
        arg = np.outer(tau, w)
        c, s = np.cos(arg), np.sin(arg)
        n_b = 1 + 2 * (k.size - 1)
        phi = np.empty((samples, n_b))
        dphi = np.zeros((samples, n_b))
        ddphi = np.zeros((samples, n_b))
        phi[:, 0] = 1.0
        phi[:, 1::2], phi[:, 2::2] = c, s
        dphi[:, 1::2], dphi[:, 2::2] = -s * w, c * w
        ddphi[:, 1::2], ddphi[:, 2::2] = -c * w ** 2, -s * w ** 2
        project = phi.T * (2.0 / samples)
        project[0] /= 2.0
        return cls(k, samples, tau, phi, dphi, ddphi, project)

    def evaluate(self, X: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """x at arbitrary normalised times (len(tau) x n_dof): for dense plots and peaks."""
        tau = np.asarray(tau, dtype=float)
        w = 2.0 * np.pi * self.k[1:]
        arg = np.outer(tau, w)
        return X[0] + np.cos(arg) @ X[1::2] + np.sin(arg) @ X[2::2]

    def amplitudes(self, X: np.ndarray) -> np.ndarray:
        """|x_k| per harmonic index and coordinate (len(k) x n_dof): the mean, then sqrt(a^2 + b^2)."""
        return np.vstack([np.abs(X[:1]), np.hypot(X[1::2], X[2::2])])
