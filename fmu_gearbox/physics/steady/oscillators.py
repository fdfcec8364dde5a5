"""Small periodic systems with known answers, for the tests and the documentation: a linear
multi-degree-of-freedom oscillator under harmonic forcing (closed form), a Duffing oscillator
(a fold with an unstable middle branch) and a single-degree-of-freedom backlash (dead-zone)
oscillator, the one-mesh caricature of a gear pair with backlash (Kahraman & Singh 1990), and
that oscillator with the gear kernel's contact law (a damper only in contact, clamped: the
saltation matrices' test case), and a parametrically excited Duffing oscillator (a period
doubling and its 2T branch: branch switching's test case), and two identical Duffing oscillators
under the same forcing with a weak spring between them (a symmetry-breaking pitchfork: branch
switching at a branch point).  The
parameter p of each is the forcing frequency Omega [rad/s]; the period is 2 pi / Omega."""

from __future__ import annotations

import numpy as np

from .system import PeriodicSystem


class LinearOscillator(PeriodicSystem):
    """M x'' + C x' + K x = F_c cos(Omega t) + F_s sin(Omega t) (SI units, n DOFs)."""

    def __init__(self, M, C, K, F_cos, F_sin=None):
        self.M, self.C, self.K = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (M, C, K))
        self.n_dof = self.M.shape[0]
        self.F_cos = np.asarray(F_cos, dtype=float)
        self.F_sin = np.zeros(self.n_dof) if F_sin is None else np.asarray(F_sin, dtype=float)
        self.Minv = np.linalg.inv(self.M)
        self.scale = np.full(self.n_dof, max(np.max(np.abs(np.linalg.solve(self.K, self.F_cos + self.F_sin))), 1e-12))

    def period(self, p):
        return 2.0 * np.pi / p

    def forces(self, t, x, v, p):
        F = np.outer(np.cos(p * t), self.F_cos) + np.outer(np.sin(p * t), self.F_sin)
        return (F - x @ self.K.T - v @ self.C.T) @ self.Minv.T

    def closed_form(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """(a, b): x = a cos + b sin, from (K - Omega^2 M + i Omega C) X = F_c - i F_s."""
        Z = self.K - omega ** 2 * self.M + 1j * omega * self.C
        X = np.linalg.solve(Z, self.F_cos - 1j * self.F_sin)
        return X.real, -X.imag


class DuffingOscillator(PeriodicSystem):
    """x'' + 2 zeta w0 x' + w0^2 x + alpha x^3 = f cos(Omega t)."""

    n_dof = 1

    def __init__(self, w0=1.0, zeta=0.02, alpha=0.1, force=0.1):
        self.w0, self.zeta, self.alpha, self.force = w0, zeta, alpha, force
        self.scale = np.array([max(force / w0 ** 2, 1e-12)])

    def period(self, p):
        return 2.0 * np.pi / p

    def forces(self, t, x, v, p):
        return (self.force * np.cos(p * t))[:, None] - 2 * self.zeta * self.w0 * v - self.w0 ** 2 * x - self.alpha * x ** 3


class BacklashOscillator(PeriodicSystem):
    """x'' + 2 zeta x' + g(x) = f_m + f_a cos(Omega t), g the dead zone of half-width b
    (g = x - b above b, x + b below -b, 0 between): the non-dimensional gear pair with backlash,
    mean load f_m and a harmonic transmission-error excitation f_a."""

    n_dof = 1

    def __init__(self, zeta=0.05, mean_force=0.1, alternating_force=0.05, backlash=1.0):
        self.zeta, self.fm, self.fa, self.b = zeta, mean_force, alternating_force, backlash
        self.scale = np.array([max(mean_force, 1e-3)])

    def period(self, p):
        return 2.0 * np.pi / p

    def restoring(self, x):
        return np.where(x > self.b, x - self.b, np.where(x < -self.b, x + self.b, 0.0))

    def forces(self, t, x, v, p):
        return (self.fm + self.fa * np.cos(p * t))[:, None] - 2 * self.zeta * v - self.restoring(x)


class ContactDamperOscillator(BacklashOscillator):
    """The backlash oscillator with the gear kernel's contact law (csrc/model/gm_kernel.c,
    ``flank``): on each side a spring and a damper that act only in contact and cannot pull,

        x'' + 2 zeta x' + F = f_m + f_a cos(Omega t),
        F = max(0, c_1 + 2 zeta_c x')  while c_1 = x - e(t) - b > 0,
            min(0, -c_2 - 2 zeta_c x') while c_2 = -(x - e(t) + b) > 0,   else 0,

    e(t) = e_a sin(Omega t) a moving error (a transmission error: the damper acts on the
    bodies' rate x' only, not on the compression's rate, as the kernel's).  The force jumps by
    2 zeta_c x' where a compression crosses 0 with the damper pushing: the case the sampled
    monodromy needs saltation matrices for (saltation.py)."""

    def __init__(self, zeta=0.02, mean_force=0.1, alternating_force=0.2, backlash=1.0, contact_damping=0.1,
                 error_amplitude=0.0):
        super().__init__(zeta, mean_force, alternating_force, backlash)
        self.zc, self.ea = contact_damping, error_amplitude

    def error(self, t, p):
        return self.ea * np.sin(p * np.asarray(t, float))

    def compressions(self, t, x, v, p):
        """(K x 2): the compression of each side (> 0: touching)."""
        s = x[:, 0] - self.error(t, p)
        return np.stack([s - self.b, -(s + self.b)], axis=1)

    def contact_force(self, t, x, v, p):
        c = self.compressions(t, x, v, p)
        r = 2.0 * self.zc * v[:, 0]
        front = np.where(c[:, 0] > 0.0, np.maximum(0.0, c[:, 0] + r), 0.0)
        back = np.where(c[:, 1] > 0.0, np.maximum(0.0, c[:, 1] - r), 0.0)
        return front, back

    def contact_state(self, t, x, v, p):
        front, back = self.contact_force(t, x, v, p)
        return np.stack([front > 0.0, back > 0.0], axis=1)

    def forces(self, t, x, v, p):
        front, back = self.contact_force(t, x, v, p)
        return (self.fm + self.fa * np.cos(p * np.asarray(t, float)) - front + back)[:, None] - 2 * self.zeta * v


class ParametricDuffingOscillator(PeriodicSystem):
    """x'' + 2 zeta x' + (1 + eps cos(Omega t)) x + alpha x^3 = f cos(Omega t): a stiffness wave
    at Omega (the mesh stiffness's caricature), a hardening cubic and a small forcing at the same
    rate.  Near Omega = 2 (twice the natural frequency) the T-periodic response loses stability
    by period doubling (the damped Mathieu equation's first tongue) and a 2T-periodic orbit
    grows, bounded by the cubic: the test case of branch switching (branching.py)."""

    n_dof = 1

    def __init__(self, zeta=0.02, eps=0.4, alpha=0.5, force=0.02):
        self.zeta, self.eps, self.alpha, self.force = zeta, eps, alpha, force
        self.scale = np.array([max(abs(force), 1e-3)])

    def period(self, p):
        return 2.0 * np.pi / p

    def forces(self, t, x, v, p):
        c = np.cos(p * np.asarray(t, float))[:, None]
        return self.force * c - 2.0 * self.zeta * v - (1.0 + self.eps * c) * x - self.alpha * x ** 3


class CoupledDuffingOscillators(PeriodicSystem):
    """Two identical forced Duffing oscillators joined by a weak spring kappa,

        x_i'' + 2 zeta x_i' + x_i + alpha x_i^3 + kappa (x_i - x_j) = f cos(Omega t),  i, j = 1, 2,

    the caricature of identical planets under the same mesh excitation.  The in-phase orbit
    x_1 = x_2 = X(t) is the single Duffing oscillator's (the spring is not stretched); the
    antisymmetric perturbation u = x_1 - x_2 obeys the Hill equation

        u'' + 2 zeta u' + (1 + 2 kappa + 3 alpha X(t)^2) u = 0,

    whose stiffness wave at 2 Omega makes a multiplier (over T = 2 pi / Omega) pass +1 with an
    antisymmetric eigenvector where the in-phase curve does not turn: a symmetry-breaking pitchfork,
    the asymmetric orbits in mirror pairs (x_1 <-> x_2).  With kappa > 0 the antisymmetric mode is
    the stiffer, so its instability interval lies a detuning 2 kappa beyond the in-phase one's
    (docs/steady-state.md, "Branch points"): its edges are on the lower branch just above the
    jump-up fold and on the middle branch just past the jump-down fold."""

    n_dof = 2

    def __init__(self, zeta=0.02, alpha=0.1, force=0.1, coupling=0.01):
        self.zeta, self.alpha, self.force, self.kappa = zeta, alpha, force, coupling
        self.scale = np.full(2, max(abs(force), 1e-12))

    def period(self, p):
        return 2.0 * np.pi / p

    def forces(self, t, x, v, p):
        c = self.force * np.cos(p * np.asarray(t, float))[:, None]
        spring = self.kappa * (x - x[:, ::-1])
        return c - 2.0 * self.zeta * v - x - self.alpha * x ** 3 - spring
