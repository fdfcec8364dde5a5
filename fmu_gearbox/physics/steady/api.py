"""Periodic steady states of a gear set: one speed (``steady_state``) or a frequency-response
curve (``frequency_response``), with Floquet stability, and the time-domain check of the same
operating point (``time_domain_response``).  Typed records, SI units (speeds in rpm where the
name says so, forces in N).

    fr = frequency_response("guo2014-pg-b", (300.0, 900.0), 30000.0, input_member="carrier")
    fr.speed_rpm, fr.peak_N[:, 0, 0], fr.stable         # sun-planet 1's peak force per point

The statistics are over one common period of the loaded flank's mesh force, per mesh type
(0: sun-planet, 1: ring-planet) and planet: mean, RMS, the RMS of the alternating part (std),
peak (max), min; the fractions of the period with the loaded flank out of contact and with the
back side in contact; the dynamic factor is the largest peak over the static (rigid-motion) force
of its mesh.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ...errors import ParameterError, SimulationError, type_name
from .balance import KINK_RESIDUAL, HarmonicBalance
from .blas_threads import single_blas_thread
from .extremes import refine_extremes
from .floquet import COARSE_GROUP, COARSE_MARGIN, COARSE_MIN_SAMPLES, COARSE_SPAN, Floquet, floquet, groups
from .gear import DENSE_STATISTICS, GearSystem
from .harmonics import Basis, harmonic_set
from .resume import arclength_curve
from .saltation import gear_contact, gear_margins, gear_saltations, grazing
from .sweep import sweep_values

MESHES = ("sun_planet", "ring_planet")
_PEAK, _MIN = DENSE_STATISTICS.index("peak_N"), DENSE_STATISTICS.index("min_N")   # GearSystem.dense's rows
DEFAULT_HARMONICS = 8
SAMPLES_PER_HARMONIC = 8      # N = 8 x the highest index: the nonsmooth contact forces need more than 4
FLOQUET_GROUP = 9             # samples of constant contact state the monodromy holds at their middle one,
FLOQUET_MESH_SAMPLES = 11     # ... or fewer, to keep 11 a mesh period (Problem._sampled_floquet)
MAX_SUBHARMONIC = 16          # SteadyOptions.subharmonic: the basis and samples grow k-fold


@dataclass(frozen=True)
class SteadyOptions:
    """Accuracy options.  ``harmonics``: mesh harmonics H (the response holds k f_m, k <= H);
    ``sidebands``: neighbours k f_m +- j f_T (j <= sidebands) of each, when the common period is
    longer than a mesh period (gravity at the carrier rate: Guo et al.'s extended balance);
    ``samples``: time samples N per common period (None: 8 x the highest harmonic index + 8, or 4 x
    when the common period is several mesh periods);
    ``tol``: Newton's scaled step tolerance.  ``floquet``: 'sampled' (the monodromy from the
    Jacobians at the samples, with the saltation matrices of the force jumps where a flank's
    compression crosses 0 on the orbit: saltation.py) or 'integrator' (central finite differences
    of ``floquet_steps`` RK4 steps of the compiled stepper per period, 4 n_q runs: a second opinion
    on smooth orbits; at contact changes its perturbation shifts the crossing by less than one of
    its steps, so there it misjudges the jump unless the steps are many more --
    docs/steady-state.md "Where the sampled monodromy is not enough").  ``subharmonic``: k >= 1,
    the solution's period as a multiple of the common period T (harmonics at multiples of
    1 / (k T), harmonics.harmonic_set; the samples, given or by default, k times those of T, at the
    same instants): k = 2 is the period-doubled orbit a multiplier through -1 creates (its
    statistics and Floquet multipliers are over k T; a T-periodic orbit's are the k-th powers of
    its own, docs/steady-state.md "Subharmonic orbits").  ``floquet_accuracy`` (with 'sampled'):
    'full' -- every point's monodromy from groups of up to 9 samples (the six largest multipliers
    within 1e-4 of the all-samples monodromy's); 'verdict' -- first a coarse one from balanced
    groups of up to 27 samples, at most 0.27 of a mesh period each (a third of the exponentials
    and Jacobians at H = 12), kept where its largest modulus is below 1 - 1e-2 and no contact
    changes over the period, on the planar rigid-ring model with at least 56 samples a mesh
    period (then ``stability.coarse``: the multipliers within floquet.COARSE_ERROR = 5e-4 of the
    all-samples monodromy's, the verdict the same), else 'full''s analysis; the solution and
    statistics are 'full''s to the bit either way (docs/steady-state.md "Speed")."""

    harmonics: int = DEFAULT_HARMONICS
    sidebands: int = 2
    samples: int | None = None
    tol: float = 1e-9
    max_iter: int = 40
    floquet: str = "sampled"
    floquet_steps: int = 2048
    subharmonic: int = 1
    floquet_accuracy: str = "verdict"

    def check(self) -> None:
        problems = []
        v = self.subharmonic
        if not (isinstance(v, (int, np.integer)) and not isinstance(v, bool) and 1 <= v <= MAX_SUBHARMONIC):
            problems.append(f"subharmonic: must be an integer between 1 and {MAX_SUBHARMONIC} (common periods in "
                            f"the solution's period), got {v!r}")
        for name, low in (("harmonics", 1), ("sidebands", 0)):
            v = getattr(self, name)
            if not (isinstance(v, (int, np.integer)) and not isinstance(v, bool) and low <= v <= 400):
                problems.append(f"{name}: must be an integer between {low} and 400, got {v!r}")
        if self.floquet not in ("sampled", "integrator"):
            problems.append(f"floquet: must be 'sampled' or 'integrator', got {self.floquet!r}")
        if self.floquet_accuracy not in ("verdict", "full"):
            problems.append(f"floquet_accuracy: must be 'verdict' or 'full', got {self.floquet_accuracy!r}")
        if not (isinstance(self.floquet_steps, (int, np.integer)) and 64 <= self.floquet_steps <= 10 ** 6):
            problems.append(f"floquet_steps: must be an integer between 64 and 1e6, got {self.floquet_steps!r}")
        if self.samples is not None and not (isinstance(self.samples, (int, np.integer)) and not
                                             isinstance(self.samples, bool) and 8 <= self.samples <= 200000):
            problems.append(f"samples: must be an integer between 8 and 200000 or None, got {self.samples!r}")
        if not (isinstance(self.tol, float) and 0.0 < self.tol < 1e-2):
            problems.append(f"tol: must be a number in (0, 0.01), got {self.tol!r}")
        if problems:
            raise ParameterError(problems)


@dataclass
class SteadyState:
    """One periodic solution.

    ``speed_rpm``: input speed; ``mesh_frequency_Hz``; ``period_s`` = ``periods`` mesh periods
    (the common period); ``harmonic_indices`` (multiples of 1 / period_s); ``coefficients``
    (n_basis x n_q): x = mean + sum a_k cos + b_k sin, [m | rad] per coordinate (layout.py);
    ``stability`` (Floquet); ``converged``, ``iterations``; statistics per (mesh type, planet)
    [N] (module docstring): ``mean_N``, ``rms_N``, ``alternating_rms_N``, ``peak_N``, ``min_N``
    (2 x N each), ``loss_fraction``, ``back_fraction`` (2 x N), ``static_N`` (2 x N: the
    nominal force, output torque over N base radii), ``dynamic_factor`` (the largest peak over
    its static_N); ``vibration_rms`` (n_q): the RMS of each coordinate about its mean [m | rad]
    (seed 000's 'RMS, mean removed' responses; layout.py's order: x, y, theta of carrier, ring,
    sun, then zeta, eta, phi per planet); ``parameter``: the continuation parameter's value (the
    speed [rpm], or the varied key's value: parameter_response); ``residual``: the largest entry
    of the balance's scaled residual (static mesh deflections) at Newton's last evaluated
    iterate -- at most ~1e-7 for an orbit converged to ``tol``, larger for one accepted
    on a contact kink (``kink``).
    """

    speed_rpm: float
    mesh_frequency_Hz: float
    period_s: float
    periods: int
    harmonic_indices: np.ndarray
    coefficients: np.ndarray
    stability: Floquet
    converged: bool
    iterations: int
    mean_N: np.ndarray
    rms_N: np.ndarray
    alternating_rms_N: np.ndarray
    peak_N: np.ndarray
    min_N: np.ndarray
    loss_fraction: np.ndarray
    back_fraction: np.ndarray
    static_N: np.ndarray
    dynamic_factor: float
    vibration_rms: np.ndarray
    parameter: float = math.nan
    _system: GearSystem | None = field(default=None, repr=False)
    residual: float = math.nan

    @property
    def stable(self) -> bool:
        return self.stability.stable

    @property
    def kink(self) -> bool:
        """Accepted on a contact kink: Newton's method cycled across a sample's contact change
        (a flank opening at one iterate and closing at the next) with steps below the kink
        tolerance, and the best iterate was taken -- its ``residual`` is not ~0, so its
        statistics are those of a nearby orbit, not of a solution to ``tol``."""
        return bool(self.residual > KINK_RESIDUAL)

    @property
    def grazing(self) -> bool:
        """A contact change too shallow for the sampled Floquet verdict (saltation.grazing):
        stable / unstable and the multipliers of this point are not to be trusted."""
        return self.stability.grazing

    def time_series(self, samples: int = 512) -> dict:
        """One common period sampled: ``t`` [s], ``x``, ``v`` (vibration about the static
        solution, [m | rad], [m/s | rad/s]) and the loaded-flank mesh forces ``force_N``
        (samples x 2N: sun-planet 1..N, ring-planet 1..N)."""
        g = self._system
        basis = Basis.make(self.harmonic_indices, max(samples, 2 * int(self.harmonic_indices[-1]) + 1))
        return _series(g, basis, self.coefficients, self.speed_rpm, np.arange(samples) / samples)

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "speed_rpm": self.speed_rpm, "mesh_frequency_Hz": self.mesh_frequency_Hz, "period_s": self.period_s,
                "mesh_periods": self.periods, "converged": self.converged, "iterations": self.iterations,
                "stable": self.stable, "max_multiplier": self.stability.max_modulus, "instability": self.stability.kind,
                "grazing": self.grazing, "residual": self.residual, "kink": self.kink,
                "dynamic_factor": self.dynamic_factor, "vibration_rms": self.vibration_rms.tolist(),
                **{f"{name}_{mesh}": getattr(self, name)[i].tolist() for name in _STATS for i, mesh in enumerate(MESHES)}}


_STATS = ("mean_N", "rms_N", "alternating_rms_N", "peak_N", "min_N", "loss_fraction", "back_fraction", "static_N")


@dataclass
class FrequencyResponse:
    """A curve of periodic solutions over the input speed, in the order the continuation met
    them (an arclength curve turns back at folds).  Arrays over the points: ``speed_rpm``,
    ``mesh_frequency_Hz``, ``stable`` (bool), ``max_multiplier``, ``peak_N``,
    ``alternating_rms_N``, ``rms_N``, ``mean_N`` (points x 2 x N, [N]), ``dynamic_factor``;
    ``bifurcations``: where stability changes (index of the first point on the new side, speed
    [rpm], kind: 'fold', 'period-doubling', 'neimark-sacker', or 'restabilisation');
    ``method``: 'arclength' or 'sweep'; ``stopped``: why it ended early ('' when it did not);
    ``points``: the SteadyState records; ``settings``: what was solved (JSON-able);
    ``not_converged``: a sweep's requested values without a solution (sweep.Failure: value,
    speed, reason), gaps in the curve -- an arclength curve's stretches between a stop and its
    restart (``resumes_at``: where it resumed; resume.py); ``subdivided``: the requested values a
    sweep reached over a subdivided step ({"parameter", "intermediate": the values solved on the
    way, not points}); ``swept_back``: where the sweep's first value did not converge, the values
    before the first one that did, reached by sweeping backwards from it (sweep.sweep_values: a
    down-sweep there, within an up-sweep); ``branches``: the period-2T branches switched to at its
    period doublings (FrequencyResponse each, its points' ``periods`` doubled, ``settings["branch"]``
    where it was born, how it was found and where it ended: switch_branch), ``branch_notes``: the
    period doublings where no 2T orbit distinct from the T one was found, in words."""

    points: list
    method: str
    stopped: str
    settings: dict
    not_converged: list = field(default_factory=list)
    subdivided: list = field(default_factory=list)
    swept_back: list = field(default_factory=list)
    # the period-doubled branches switched to at its period doublings (switch_branch;
    # frequency_response(follow_period_doubling=True)), and what was not found, in words
    branches: list = field(default_factory=list)
    branch_notes: list = field(default_factory=list)
    _problem: object = field(default=None, repr=False)
    _range: tuple = field(default=(), repr=False)
    _points: int = field(default=100, repr=False)

    def gaps(self) -> list[int]:
        """For each of ``not_converged``, the index of the first point after it (len(points) at
        the end): where the curve has a gap (the picture breaks its lines there)."""
        return [f.index for f in self.not_converged]

    def _stack(self, name):
        return np.array([getattr(p, name) for p in self.points])

    @property
    def speed_rpm(self):
        return self._stack("speed_rpm")

    @property
    def parameter(self):
        """The continuation parameter per point: the speed [rpm], or the varied key's value."""
        return self._stack("parameter")

    @property
    def mesh_frequency_Hz(self):
        return self._stack("mesh_frequency_Hz")

    @property
    def stable(self):
        return np.array([p.stable for p in self.points], bool)

    @property
    def max_multiplier(self):
        return np.array([p.stability.max_modulus for p in self.points])

    @property
    def kink(self):
        """Per point: accepted on a contact kink (SteadyState.kink)."""
        return np.array([p.kink for p in self.points], bool)

    @property
    def peak_N(self):
        return self._stack("peak_N")

    @property
    def alternating_rms_N(self):
        return self._stack("alternating_rms_N")

    @property
    def rms_N(self):
        return self._stack("rms_N")

    @property
    def mean_N(self):
        return self._stack("mean_N")

    @property
    def dynamic_factor(self):
        return self._stack("dynamic_factor")

    @property
    def vibration_rms(self):
        """points x n_q: each coordinate's RMS about its mean [m | rad]."""
        return self._stack("vibration_rms")

    @property
    def bifurcations(self) -> list[dict]:
        """Where stability changes between neighbouring points: ``index`` (the first point on the
        new side), the midpoint's ``parameter``, ``speed_rpm``, ``mesh_frequency_Hz`` and ``kind``:
        the unstable side's leading multiplier's ('period-doubling', 'neimark-sacker'; 'restabilisation'
        where the curve regains stability that way) except at a real multiplier through +1: 'fold'
        where the parameter turns about the two points, 'branch-point' where the curve goes on
        through it (a symmetry-breaking pitchfork or a transcritical bifurcation; losing or regaining
        stability alike: ``to_stable`` says which), and ``turns`` (True / False; None where it
        cannot be told: a sweep, whose points are the requested values in order and which jumps over
        a fold rather than crossing it, and a bracket at an end of the curve -- reported 'fold',
        the +1 crossing's label; branching.plus_one_kind)."""
        from .branching import plus_one_kind

        out = []
        params = [p.parameter for p in self.points]
        mus = [p.stability.multipliers for p in self.points]
        zero_modes = int(getattr(getattr(self._problem, "system", None), "zero_modes", 0) or 0)
        for i in range(1, len(self.points)):
            a, b = self.points[i - 1], self.points[i]
            if a.stable != b.stable:
                unstable = b if a.stable else a
                kind = b.stability.kind if a.stable else "restabilisation"
                extra = {}
                if unstable.stability.kind == "fold":
                    plus, turns = plus_one_kind(params, mus, i, self.method, zero_modes)
                    extra = {"turns": turns}
                    if plus == "branch-point":
                        kind = plus
                        extra["to_stable"] = bool(b.stable)
                out.append({"index": i, "parameter": 0.5 * (a.parameter + b.parameter),
                            "speed_rpm": 0.5 * (a.speed_rpm + b.speed_rpm),
                            "mesh_frequency_Hz": 0.5 * (a.mesh_frequency_Hz + b.mesh_frequency_Hz), "kind": kind,
                            **extra})
        return out

    def to_dict(self, branches: bool = True) -> dict:
        """JSON-able; ``branches``: the period-2T branches nested (the command lists them as curves
        of their own instead: only the notes then)."""
        nested = {"period_doubling_branches": [b.to_dict() for b in self.branches]} if branches else {}
        return {"settings": self.settings, "method": self.method, "stopped": self.stopped,
                "not_converged": [f.to_dict() for f in self.not_converged], "subdivided": self.subdivided,
                "swept_back": self.swept_back,
                "bifurcations": self.bifurcations, "points": [p.to_dict() for p in self.points],
                **({**nested, "period_doubling_notes": list(self.branch_notes)}
                   if self.branches or self.branch_notes else {})}


# -- building the problem ---------------------------------------------------------------------------

def _simulator(gearset, speed_rpm, output_torque_Nm, input_member, fixed_member, gravity, overrides,
               three_d=False, housing=None):
    from ..dynamics.options import SimulationOptions
    from ..dynamics.simulator import Simulator
    from ..params import load_gearset

    gs = load_gearset(gearset, overrides or None, argument="gearset")
    opts = SimulationOptions(input_member=input_member, speed_rpm=float(speed_rpm),
                             output_torque_Nm=float(output_torque_Nm), fixed_member=fixed_member,
                             gravity_m_s2=gravity, three_d=_flag("three_d", three_d), housing=housing)
    return Simulator(gs, opts, record=False)


def _flag(name, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name}: must be True or False, got {type_name(value)}")
    return bool(value)


class Problem:
    """The gear system, its basis and harmonic balance at one set-up (everything but the speed)."""

    def __init__(self, sim, options: SteadyOptions):
        """``sim``: a Simulator (the parameter is its speed) or a keyed.KeyedGearSystem."""
        options.check()
        self.options = options
        self.source = sim
        self.system = sim if hasattr(sim, "at") and not hasattr(sim, "gearset") else GearSystem(sim)
        ref = getattr(self.system, "ref", self.system)
        if options.floquet == "integrator" and getattr(ref, "model", None) is not None:
            raise ParameterError(f"floquet: 'integrator' runs the compiled planar stepper (rigid ring, rigid housing), "
                                 f"not the coordinates of {ref.model_name()}; use 'sampled' (the default)")
        ring = getattr(getattr(self.system, "ref", self.system), "ring", None)
        # on a flexible housing one more: its modes (housing axes) turn at the carrier rate in the
        # model's frame, which shifts the ring's response by one more sideband (3.7 % off the time
        # domain's alternating force with 2 for n = 2, 5e-4 with 3: docs/steady-state.md)
        needed = 0 if ring is None else ring.max_nodal_diameter + (1 if ring.n_housing_modes else 0)
        if ring is not None and options.sidebands < needed:
            # a mode of n nodal diameters, passed by the planets at the carrier's rate relative to
            # the ring, responds at k f_m +- n of that rate: fewer sidebands truncate it silently
            # (docs/steady-state.md, "The elastic ring": 4x the alternating force off with 1 of 2)
            housing = " and the flexible housing's turning coupling (one more)" if ring.n_housing_modes else ""
            raise ParameterError(f"sidebands: the elastic ring's modes reach {ring.max_nodal_diameter} nodal "
                                 f"diameters{housing}, which need at least {needed} sidebands of the ring's "
                                 f"pass rate, got {options.sidebands} (raise --sidebands, or lower "
                                 f"elastic_ring.nodal_diameters: each sideband adds 2 (2 H + 1) basis functions)")
        sub = int(options.subharmonic)
        common = self.system.periods
        k = harmonic_set(options.harmonics, common, options.sidebands)
        # 8 samples per highest harmonic for one mesh period; 4 for a long common period, whose
        # sidebands are smooth (gravity) while the Jacobian's cost grows with N x n_basis^2
        per = SAMPLES_PER_HARMONIC if common == 1 else SAMPLES_PER_HARMONIC // 2
        samples = options.samples or per * int(k[-1]) + 8
        if samples <= 2 * int(k[-1]):
            raise ParameterError(f"samples: must be more than twice the highest harmonic index {int(k[-1])} "
                                 f"(the common period is {self.system.periods} mesh periods), got {samples}")
        if sub > 1:
            # the period k T: indices at multiples of 1 / (k T), and k times the samples -- the
            # same instants as T's repeated k times, so that a T-periodic orbit solves the k T
            # balance exactly (its residual and Jacobians at the samples are T's)
            k = harmonic_set(options.harmonics, common, options.sidebands, sub)
            samples *= sub
            self.system.set_subharmonic(sub)
        self.subharmonic = sub
        self.basis = Basis.make(k, samples)
        self.hb = HarmonicBalance(self.system, self.basis)

    def multiple(self, factor: int = 2) -> Problem:
        """The same set-up for solutions of ``factor`` times this one's period (the period-doubled
        orbit's problem: SteadyOptions.subharmonic x factor), on a model of its own."""
        opts = dataclasses.replace(self.options, subharmonic=self.subharmonic * int(factor))
        src = self.source
        if hasattr(src, "build"):
            from .keyed import KeyedGearSystem

            src = KeyedGearSystem(src.build, self.p0, src.name)
        out = Problem(src, opts)
        if hasattr(self, "p0"):
            out.p0 = self.p0
        return out

    def record(self, z, lin, p, iterations, converged) -> SteadyState:
        g, speed = self.system.at(p), self.system.speed_of(p)
        X = self.hb.unscale(z)
        T = g.period(speed)
        dense = max(4 * self.basis.samples, 64 * g.periods)
        if getattr(self, "_dense", (None,))[0] != dense:
            tau = np.arange(dense) / dense
            self._dense = (dense, _dense_tables(self.basis, tau), tau)
        (phi, dphi), tau = self._dense[1], self._dense[2]
        # the statistics over the dense series in one compiled call (GearSystem.dense): the numpy
        # reductions of the forces cost as much as the model's evaluations at the 4 N points
        x = phi @ X
        F, B, stats = g.dense(tau * T, x, (dphi @ X) / T, speed)

        def forces_at(t_s):
            ph, dph = _dense_tables(self.basis, t_s / T)
            return g.dense(t_s, ph @ X, (dph @ X) / T, speed)[0]

        # the peaks and minima on the orbit, not on the grid (extremes.py: the grid's were off by up
        # to 8e-4 of the dynamic force on seed 000's set-up, more than the series' error from H = 12)
        stats[_PEAK], stats[_MIN] = refine_extremes(forces_at, tau * T, F, T)
        if self.options.floquet == "integrator":
            from .floquet import classify
            from .gear import monodromy_by_integration

            v0 = (dphi[:1] @ X)[0] / T
            M = monodromy_by_integration(g, x[0], v0, speed, steps=self.options.floquet_steps)
            stab = classify(np.linalg.eigvals(M), g.zero_modes)
        else:
            # the contact state at the balance's samples: every dense // N-th of the series
            step = dense // self.basis.samples
            contact = (np.hstack([F[::step] > 0.0, B[::step] > 0.0]) if step * self.basis.samples == dense
                       else None)
            changes = bool(np.any(F <= 0.0) or np.any(B > 0.0) or g.has_clearances)
            stab = self._sampled_floquet(g, X, lin, speed, contact, coarse=not changes)
            if changes:
                # a contact changes somewhere on the dense series: is a change too shallow for the
                # verdict? (saltation.grazing: a stretch no deeper than the compression's error)
                shallow = grazing(gear_margins(g, tau * T, x, (dphi @ X) / T, speed, int(self.basis.k[-1])))
                stab = dataclasses.replace(stab, grazing=shallow)
        n = g.n_planets
        # per (mesh type, planet): row i of the statistics as 2 x N (sun-planet, ring-planet)
        mean, rms, alt, peak, low, loss, back = stats.reshape(len(stats), 2, n)
        static = np.repeat(np.array(g.nominal_mesh_force_N)[:, None], n, axis=1)
        dyn = float(np.max(peak[static > 0] / static[static > 0])) if np.any(static > 0) else math.nan
        # RMS of each coordinate's vibration about its mean: sqrt(sum_k (a_k^2 + b_k^2) / 2)
        vib = np.sqrt(0.5 * np.sum(X[1:] ** 2, axis=0))
        return SteadyState(float(speed), 1.0 / g.mesh_period(speed), T, g.periods, self.basis.k.copy(), X, stab,
                           bool(converged), int(iterations), mean, rms, alt, peak, low, loss, back, static, dyn,
                           vib, float(p), g, residual=float(np.max(np.abs(lin.R))))

    def _sampled_floquet(self, g, X, lin, speed, contact=None, coarse: bool = False) -> Floquet:
        """The sampled monodromy (floquet.py) from the Jacobians at the balance's samples --
        where the contact state does not change from one sample to the next, from one sample a
        group of up to FLOQUET_GROUP (floquet.groups; fewer where that would leave less than
        FLOQUET_MESH_SAMPLES a mesh period).  The Jacobians are then smooth in time and the
        product of frozen propagators converges as the square of the span: on seed 000's set-up
        (H = 12, 104 samples) the six largest multipliers from groups of 9 (12 exponentials) are
        within 6e-6 of the compiled stepper's finite-difference monodromy at 20-380 Hz without
        contact loss (all 104 samples: within 4e-7); with 4-13 % contact loss at 341-350 Hz
        (28-32 exponentials) within 1e-4 of all 104 samples' (both 1e-3 from the integrator's:
        the damping force's jump, docs/steady-state.md) -- against the verdict's 1e-3.  The
        expensive part, a matrix exponential a sample, falls by about the group size.  The
        samples beside a contact opening or closing stand for themselves (the Jacobian jumps
        there, and the error is first order in their span), and with a bearing clearance or
        rolling elements (contacts the mesh forces do not show) every sample does -- their
        contact state (each bearing's damper acting, saltation.gear_contact) joins the flanks'.  The
        Jacobians are the linearisation's when it has them (a Newton step's), else computed at
        the samples used (forward differences: half the model evaluations, equal to Newton's
        central ones to 1e-8 away from a contact kink): fresh, not the kept ones Newton's method
        ran on -- corrected for the
        speed by their mean change (condensed.speed_shift) those moved the largest multiplier by
        up to 1.4e-3 at 20-120 Hz (a change of 1e-6 of the stiffness in Jx, the mesh phase,
        accumulates over the long period); fresh ones agree with all-fresh Newton to 1e-10.
        Where a contact opens or closes between two samples, saltation.gear_saltations places
        the change on the orbit, adds the saltation matrix of a force jump (a flank crossing
        c = 0 with its damper pushing, a bearing's deflection crossing its clearance) and takes
        the two neighbouring Jacobians again at the middle of their stretches; a period without
        a change does not enter it.  (``record`` then sets the verdict's grazing flag.)
        ``contact``: the contact state at the samples when the caller has it.  ``coarse``: no
        contact changes on the dense series -- with SteadyOptions.floquet_accuracy='verdict' the
        coarse monodromy first (_coarse_floquet)."""
        b = self.basis
        T = g.period(speed)
        if g.has_clearances:
            idx, spans = np.arange(b.samples), None
            # the bearings' contacts too (each damper acting: saltation.gear_contact), so that
            # their openings and closings are located and their force jumps saltated as a flank's
            contact = gear_contact(g, b.tau * T, b.phi @ X, (b.dphi @ X) / T, speed, mesh=contact)
        else:
            largest = max(1, min(FLOQUET_GROUP, b.samples // (FLOQUET_MESH_SAMPLES * g.periods)))
            if contact is None:
                contact = g.contact_state(b.tau * T, b.phi @ X, (b.dphi @ X) / T, speed)
            # a sweep meets the same contact pattern at speed after speed: its groups kept
            key = (contact.shape, largest, np.packbits(contact).tobytes())
            cache = self.__dict__.setdefault("_groups", {})
            if key not in cache:
                if len(cache) > 64:
                    cache.clear()
                cache[key] = groups(contact, largest)
            idx, spans = cache[key]
            if coarse and self.options.floquet_accuracy == "verdict" and not np.any(contact != contact[0]):
                stab = self._coarse_floquet(g, X, lin, speed, contact, largest, T, idx)
                if stab is not None:
                    return stab
        if lin is not None and lin.Jx is not None:
            Jx, Jv = lin.Jx[idx], lin.Jv[idx]
        else:
            # the states at the samples used only
            _, Jx, Jv = g.jacobians(b.tau[idx] * T, b.phi[idx] @ X, (b.dphi[idx] @ X) / T, speed, central=False)
        if g is self.system and len(idx) > 1:
            # two of them serve the next speed's Newton matrix (condensed.speed_shift) in a
            # sweep in speed: spread over the period, as its own two samples are
            m = np.array([0, len(idx) // 2])
            self.hb.fresh_jacobians = (idx[m], Jx[m], Jv[m])
        salt = None
        if np.any(contact != contact[np.r_[1:len(contact), 0]]):
            # a contact opens or closes: each change placed on the orbit, and the saltation of a
            # force jump where a compression crosses 0 (saltation.py)
            spans, salt = gear_saltations(g, X, b.k, speed, T, contact, idx, spans, Jx, Jv)
        return floquet(Jx, Jv, T, g.zero_modes, spans=spans, saltations=salt)

    def _coarse_floquet(self, g, X, lin, speed, contact, largest, T, today) -> Floquet | None:
        """The coarse monodromy of a period without a contact change (balanced groups of up to
        floquet.COARSE_GROUP samples spanning at most COARSE_SPAN of a mesh period), its
        analysis if its largest modulus is below 1 - COARSE_MARGIN (``coarse`` set), else None:
        then today's groups judge the point (the coarse work spent, ~0.3 ms).  ``today``: the
        samples today's groups would use -- two of them serve the next speed's Newton matrix, as
        there, so that Newton's path and every statistic are 'full''s to the bit."""
        b = self.basis
        size = max(1, min(COARSE_GROUP, int(COARSE_SPAN * b.samples / g.periods)))
        if (size <= largest or b.samples < COARSE_MIN_SAMPLES * g.periods
                or getattr(getattr(g, "ref", g), "model", None) is not None):
            # too few samples a mesh period, or the elastic ring / 3-D / housing model: there a
            # coarse error up to 3e-3 was measured (tests/steady's elastic ring at 40 samples)
            return None
        key = (contact.shape, size, "balanced", np.packbits(contact).tobytes())
        cache = self.__dict__.setdefault("_groups", {})
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = groups(contact, size, balanced=True)
        idx, spans = cache[key]
        # the next speed's Newton matrix (condensed.speed_shift) takes fresh Jacobians at two
        # samples: those _sampled_floquet hands on, evaluated with the coarse ones in one call
        m = today[np.array([0, len(today) // 2])] if g is self.system and len(today) > 1 else today[:0]
        sel = np.r_[idx, m]
        if lin is not None and lin.Jx is not None:
            Jx, Jv = lin.Jx[sel], lin.Jv[sel]
        else:
            _, Jx, Jv = g.jacobians(b.tau[sel] * T, b.phi[sel] @ X, (b.dphi[sel] @ X) / T, speed, central=False)
        k = len(idx)
        stab = floquet(Jx[:k], Jv[:k], T, g.zero_modes, spans=spans)
        if not stab.max_modulus < 1.0 - COARSE_MARGIN:
            return None
        if len(m):
            self.hb.fresh_jacobians = (m, Jx[k:], Jv[k:])
        return dataclasses.replace(stab, coarse=True)

    def solve(self, p, z0=None, start: str = "auto", reuse: bool = False) -> tuple[np.ndarray, object, SteadyState]:
        """Newton at speed p from z0 (None: from the linear-contact model's solution, GearSystem.
        linear_contacts, and if that fails from a run-up's last period; start='time-domain': from
        the run-up at once -- the stable orbit a run-up settles on).  ``reuse``: Newton's method on
        the Jacobians kept from the last fresh Newton iteration first (a sweep's neighbour;
        HarmonicBalance.solve)."""
        if start == "time-domain":
            from .gear import time_domain_samples

            x = time_domain_samples(self.system.at(p), self.system.speed_of(p), self.basis.samples)
            z, lin, rep = self.hb.solve(self.hb.rescale(self.basis.project @ x), p, tol=self.options.tol,
                                        max_iter=self.options.max_iter, matrix=False)
            return z, lin, self.record(z, lin, p, rep.iterations, rep.converged)
        start_from_time_domain = z0 is None
        if z0 is None:
            g = self.system.at(p)
            g.linear_contacts(True)
            # the linear-contact model has no contact kink (every loaded flank engaged, no back
            # side): without a bearing clearance its forces are linear in the vibration but for
            # the geometric nonlinearity, and forward differences give its Jacobians to 1e-8 of
            # the largest entry for half the model evaluations (a sweep's first speed: 15 % of
            # its start)
            self.hb.central = g.has_clearances
            try:
                z0, _, _ = self.hb.solve(np.zeros(self.hb.size), p, tol=1e-6, max_iter=self.options.max_iter,
                                         matrix=False)
            finally:
                g.linear_contacts(False)
                self.hb.central = True
        # (the linearisation serves the Floquet analysis's Jacobians: no assembled matrix)
        z, lin, rep = self.hb.solve(z0, p, tol=self.options.tol, max_iter=self.options.max_iter,
                                    reuse=reuse and not start_from_time_domain, matrix=False)
        if not rep.converged and start_from_time_domain:
            # the linear-contact start too far off (deep contact loss): start from a run-up's last
            # period instead, projected on the basis
            from .gear import time_domain_samples

            x = time_domain_samples(self.system.at(p), self.system.speed_of(p), self.basis.samples)
            z1 = self.hb.rescale(self.basis.project @ x)
            z, lin, rep = self.hb.solve(z1, p, tol=self.options.tol, max_iter=self.options.max_iter, matrix=False)
        return z, lin, self.record(z, lin, p, rep.iterations, rep.converged)


def _series(g: GearSystem, basis: Basis, X, p, tau, tables=None) -> dict:
    """The solution and its mesh forces at normalised times tau; ``tables``: (phi, dphi) of the
    basis at tau (a sweep's records use the same dense times at every speed)."""
    T = g.period(p)
    if tables is None:
        tables = _dense_tables(basis, tau)
    phi, dphi = tables
    x = phi @ X
    v = (dphi @ X) / T
    rec = g.recorded(tau * T, x, v, p)
    return {"t": tau * T, "x": x, "v": v, "force_N": g.loaded_forces(rec), "back_force_N": g.back_forces(rec)}


def _dense_tables(basis: Basis, tau) -> tuple[np.ndarray, np.ndarray]:
    """The basis functions and their tau-derivatives at tau (len(tau) x n_basis)."""
    w = 2.0 * np.pi * basis.k[1:]
    arg = np.outer(tau, w)
    c, s = np.cos(arg), np.sin(arg)
    phi = np.empty((len(tau), basis.size))
    dphi = np.zeros((len(tau), basis.size))
    phi[:, 0] = 1.0
    phi[:, 1::2], phi[:, 2::2] = c, s
    dphi[:, 1::2], dphi[:, 2::2] = -s * w, c * w
    return phi, dphi


def _speed(name, value) -> float:
    if not (isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
            and math.isfinite(value) and value != 0):
        raise ParameterError(f"{name}: must be a finite non-zero speed [rpm], got {value!r}")
    return float(value)


def steady_state(gearset, speed_rpm: float, output_torque_Nm: float, *, input_member: str = "sun",
                 fixed_member: str | None = None, gravity="none", overrides: Mapping | None = None,
                 options: SteadyOptions | None = None, three_d: bool = False, housing=None) -> SteadyState:
    """The periodic steady state at one input speed [rpm] and output torque [N m] (module
    docstring), from the static solution by Newton's method.  ``three_d``: the 3-D model
    (SimulationOptions.three_d), ``housing``: a flexible housing (a super-element,
    fg.load_superelement; SimulationOptions.housing) -- docs/steady-state.md, "On the 3-D model
    and the flexible housing".  ParameterError names the argument."""
    with single_blas_thread():
        return _steady_state(gearset, speed_rpm, output_torque_Nm, input_member, fixed_member, gravity, overrides,
                             options, three_d, housing)


def _steady_state(gearset, speed_rpm, output_torque_Nm, input_member, fixed_member, gravity, overrides, options,
                  three_d=False, housing=None):
    speed = _speed("speed_rpm", speed_rpm)
    options = _options(options)
    prob = Problem(_simulator(gearset, speed, output_torque_Nm, input_member, fixed_member, gravity, overrides,
                              three_d, housing), options)
    z, lin, rec = prob.solve(speed)
    if not rec.converged:
        raise SimulationError(f"steady state at {speed:g} rpm: Newton's method did not converge in "
                              f"{options.max_iter} iterations (try more --harmonics or --samples, or a "
                              f"frequency_response towards this speed)")
    return rec


def _options(options):
    if options is None:
        return SteadyOptions()
    if not isinstance(options, SteadyOptions):
        raise ParameterError(f"options: must be a SteadyOptions record or None, got {type_name(options)}")
    return options


def frequency_response(gearset, speeds_rpm: Sequence[float], output_torque_Nm: float, *,
                       input_member: str = "sun", fixed_member: str | None = None, gravity="none",
                       overrides: Mapping | None = None, options: SteadyOptions | None = None,
                       method: str = "arclength", points: int = 100, max_points: int | None = None,
                       progress: Callable[[float], None] | None = None, three_d: bool = False,
                       housing=None, follow_period_doubling: bool = False,
                       follow_branch_points: bool = False) -> FrequencyResponse:
    """The periodic solutions over the input speed (``three_d``, ``housing``: as steady_state's).

    ``method='arclength'``: ``speeds_rpm`` = (start, end); pseudo-arclength continuation from
    start to end, through folds (both stable branches and the unstable one between), about
    ``points`` points on a smooth curve and more where it turns (at most ``max_points``, default
    20 x points).  ``method='sweep'``: ``speeds_rpm`` = the speeds, in the order given (an
    increasing list is an up-sweep, a decreasing one a down-sweep): Newton at each from the
    previous solution (a secant predictor), as a slow speed ramp in a test rig -- past a fold it
    jumps to the other branch, so an up- and a down-sweep show the hysteresis.  Neither gives up
    where Newton's method does not converge: a sweep's speed without a solution is a gap
    (``not_converged``; a first one too: the curve starts at the first speed that converges, the
    speeds before it swept backwards from there, ``swept_back``), and the arclength curve resumes a
    step ahead of a stop, the stretch between a gap (resume.py); SimulationError only where no
    speed converges.  ``progress(speed_rpm)`` is called after each point.
    ``follow_period_doubling``: at each period doubling of the curve the 2T branch is switched to
    and followed (switch_branch; ``branches``, and ``branch_notes`` where none was found).
    ``follow_branch_points``: at each branch point (bifurcations' 'branch-point': a multiplier
    through +1 where the curve goes on) the bifurcating branch of the same period is switched to
    and followed on both sides (switch_branch; ``branches`` after the 2T ones, ``branch_notes``)."""
    # the flags checked before the work (a bad one is the caller's error, named now)
    doubling, bps = _flag("follow_period_doubling", follow_period_doubling), _flag("follow_branch_points",
                                                                                   follow_branch_points)
    with single_blas_thread():
        fr = _frequency_response(gearset, speeds_rpm, output_torque_Nm, input_member, fixed_member, gravity,
                                 overrides, options, method, points, max_points, progress, three_d, housing)
        if doubling:
            from .switching import follow_period_doublings

            follow_period_doublings(fr)
        if bps:
            from .switching import follow_branch_points as follow_bps

            follow_bps(fr)
        return fr


def _frequency_response(gearset, speeds_rpm, output_torque_Nm, input_member, fixed_member, gravity, overrides,
                        options, method, points, max_points, progress, three_d=False, housing=None):
    options = _options(options)
    if method not in ("arclength", "sweep"):
        raise ParameterError(f"method: must be 'arclength' or 'sweep', got {method!r}")
    try:
        speeds = [float(s) for s in speeds_rpm]
    except (TypeError, ValueError):
        raise ParameterError(f"speeds_rpm: must be numbers [rpm], got {speeds_rpm!r}") from None
    for i, s in enumerate(speeds):
        _speed(f"speeds_rpm[{i}]", s)
    if method == "arclength" and (len(speeds) != 2 or speeds[0] == speeds[1]):
        raise ParameterError(f"speeds_rpm: the arclength method takes (start, end), two different speeds, "
                             f"got {speeds_rpm!r}")
    if method == "sweep" and len(speeds) < 1:
        raise ParameterError("speeds_rpm: the sweep needs at least one speed")
    if len({math.copysign(1.0, s) for s in speeds}) > 1:
        raise ParameterError(f"speeds_rpm: all speeds must have one sign (a curve through 0 rpm has no "
                             f"period there), got {speeds_rpm!r}")
    if not (isinstance(points, int) and 2 <= points <= 100000):
        raise ParameterError(f"points: must be an integer between 2 and 100000, got {points!r}")
    prob = Problem(_simulator(gearset, speeds[0], output_torque_Nm, input_member, fixed_member, gravity, overrides,
                              three_d, housing), options)
    settings = _settings(prob, input_member, fixed_member, output_torque_Nm, gravity, overrides, options)
    settings["parameter"] = "speed_rpm"
    return _curve(prob, speeds, method, points, max_points, progress, settings, "rpm")


def _settings(prob, input_member, fixed_member, output_torque_Nm, gravity, overrides, options) -> dict:
    g = prob.system.at(prob.p0) if hasattr(prob, "p0") else prob.system
    o = g.sim.options
    return {"gearset": g.sim.gearset.params.origin, "input_member": input_member,
            "three_d": bool(o.three_d), "housing": None if o.housing is None else getattr(o.housing, "source", None),
            "fixed_member": fixed_member, "output_torque_Nm": float(output_torque_Nm),
            "gravity": gravity if isinstance(gravity, str) else list(gravity),
            "overrides": dict(overrides or {}), "harmonics": options.harmonics, "sidebands": options.sidebands,
            "harmonic_indices": prob.basis.k.tolist(), "samples": prob.basis.samples,
            "mesh_periods_per_period": prob.system.periods, "subharmonic": prob.subharmonic,
            "excitations": [{"name": n, "rate_per_mesh_frequency": r} for n, r in prob.system.rates],
            "notes": (["a stepped (rectangular) mesh-stiffness wave: its harmonic series converges slowly (Gibbs); "
                       "a Fourier or trapezoidal wave, or the time domain, for its peaks (docs/steady-state.md)"]
                      if g.sim.data.jumps else [])}


def _curve(prob, values, method, points, max_points, progress, settings, unit) -> FrequencyResponse:
    """The continuation from values[0]: a sweep over the values, or arclength to values[1]."""
    if method == "sweep":
        fr = _sweep(prob, values, progress, settings, unit)
    else:
        got = arclength_curve(prob, values[0], values[1], points=points, max_points=max_points or 20 * points,
                              progress=progress, name=settings["parameter"], unit=unit)
        fr = FrequencyResponse(got.points, "arclength", got.stopped, settings, got.failures)
    fr._problem, fr._range = prob, (min(values), max(values))
    fr._points = points if method == "arclength" else max(len(values) - 1, 2)
    return fr


def parameter_response(gearset, key: str, values: Sequence[float], speed_rpm: float, output_torque_Nm: float,
                       *, input_member: str = "sun", fixed_member: str | None = None, gravity="none",
                       overrides: Mapping | None = None, options: SteadyOptions | None = None,
                       method: str = "arclength", points: int = 50, max_points: int | None = None,
                       progress: Callable[[float], None] | None = None, three_d: bool = False,
                       housing=None, follow_period_doubling: bool = False,
                       follow_branch_points: bool = False) -> FrequencyResponse:
    """The periodic solutions at one speed over a parameter (``three_d``, ``housing``: as
    steady_state's): ``key`` = 'output_torque_Nm' or a
    numeric gear-set key ('mesh.sun_planet.backlash_um', 'carrier.bearing_clearance_um', ...);
    ``values`` as frequency_response's speeds (arclength: (start, end); sweep: the values in
    order).  The model is rebuilt for each value (keyed.py); each point's ``parameter`` is its
    value.  ``follow_period_doubling``, ``follow_branch_points``: as frequency_response's."""
    doubling, bps = _flag("follow_period_doubling", follow_period_doubling), _flag("follow_branch_points",
                                                                                   follow_branch_points)
    with single_blas_thread():
        options = _options(options)
        if method not in ("arclength", "sweep"):
            raise ParameterError(f"method: must be 'arclength' or 'sweep', got {method!r}")
        if not isinstance(key, str) or not key:
            raise ParameterError(f"key: must be 'output_torque_Nm' or a dotted gear-set key, got {key!r}")
        try:
            vals = [float(v) for v in values]
        except (TypeError, ValueError):
            raise ParameterError(f"values: must be numbers (of {key}), got {values!r}") from None
        if not vals or not all(math.isfinite(v) for v in vals) or (method == "arclength" and
                                                                   (len(vals) != 2 or vals[0] == vals[1])):
            raise ParameterError(f"values: the arclength method takes (start, end), two different finite values of "
                                 f"{key}; the sweep one or more, got {values!r}")
        speed = _speed("speed_rpm", speed_rpm)
        base = dict(overrides or {})

        def build(p):
            if key == "output_torque_Nm":
                return _simulator(gearset, speed, p, input_member, fixed_member, gravity, base, three_d, housing)
            return _simulator(gearset, speed, output_torque_Nm, input_member, fixed_member, gravity, {**base, key: p},
                              three_d, housing)

        from .keyed import KeyedGearSystem

        if key != "output_torque_Nm":
            # the values' extremes checked as the gear set's key before any work (a key's bounds
            # are an interval): a value out of them is the caller's error, named now (exit 2);
            # along the curve a trial value out of them is a step too long (keyed.py)
            from ..params import load_gearset

            for v in sorted({min(vals), max(vals)} - {vals[0]}):
                load_gearset(gearset, {**base, key: v}, argument="gearset")
        prob = Problem(KeyedGearSystem(build, vals[0], key), options)
        prob.p0 = vals[0]
        settings = _settings(prob, input_member, fixed_member, output_torque_Nm, gravity, overrides, options)
        settings.update({"parameter": key, "speed_rpm": speed})
        fr = _curve(prob, vals, method, points, max_points, progress, settings, "")
        if doubling:
            from .switching import follow_period_doublings

            follow_period_doublings(fr)
        if bps:
            from .switching import follow_branch_points as follow_bps

            follow_bps(fr)
        return fr


def _sweep(prob: Problem, values, progress, settings, unit) -> FrequencyResponse:
    """Natural-parameter continuation as a slow ramp (sweep.py): Newton at each value from the
    prediction of the last solutions on a neighbour's Jacobians, else from the last solution,
    else over the step subdivided (the intermediate solutions continuation points only), else
    from a run-up (past a fold: the orbit a test rig jumps to); a value where nothing converges is
    a reported gap (``not_converged``) and the sweep goes on.  A first value that does not
    converge is a gap too: the curve starts at the first one that does, the values before it
    swept backwards from there (``swept_back``).  (Newton may also land on an unstable branch;
    the point says so in its stability.)"""
    got = sweep_values(prob, values, progress, settings["parameter"], unit)
    return FrequencyResponse(got.points, "sweep", "", settings, got.failures, got.subdivided, got.swept_back)


# -- the time-domain check ----------------------------------------------------------------------------

@dataclass(frozen=True)
class TimeDomainResponse:
    """Statistics of a Simulator run at one speed over its last common period, after
    ``transient_periods`` mesh periods (the same statistics as SteadyState, 2 x N arrays [N]);
    ``periodic``: the last two common periods' peaks agree to ``periodic_tol`` (relative) --
    the run has settled on a periodic orbit of that period; ``windows_N`` (2 x steps x 2N): the
    loaded mesh forces over those two windows, sun-planet 1..N then ring-planet 1..N [N] (a
    period-doubled orbit's check: with ``periods`` = 2 M the windows agree, their halves do not)."""

    speed_rpm: float
    mean_N: np.ndarray
    rms_N: np.ndarray
    alternating_rms_N: np.ndarray
    peak_N: np.ndarray
    min_N: np.ndarray
    periodic: bool
    steps: int
    windows_N: np.ndarray | None = field(default=None, repr=False)


def time_domain_response(gearset, speed_rpm: float, output_torque_Nm: float, *, input_member: str = "sun",
                         fixed_member: str | None = None, gravity="none", overrides: Mapping | None = None,
                         transient_periods: int = 200, steps_per_mesh: int = 64, periods: int = 1,
                         periodic_tol: float = 1e-3, start=None, three_d: bool = False,
                         housing=None) -> TimeDomainResponse:
    """Integrate the Simulator (the compiled Verlet stepper) at ``speed_rpm`` from the static
    equilibrium -- or from ``start`` (a SteadyState: its state at t = 0, to land on one of
    coexisting orbits) -- for ``transient_periods`` mesh periods, then over two common periods of
    ``periods`` mesh periods; the statistics of the last one.  ``three_d``, ``housing``: as
    steady_state's (the Simulator's options)."""
    from ..dynamics import layout as L
    from ..dynamics.options import SimulationOptions
    from ..dynamics.simulator import Simulator
    from ..params import load_gearset

    gs = load_gearset(gearset, overrides or None, argument="gearset")
    sim = Simulator(gs, SimulationOptions(input_member=input_member, speed_rpm=float(speed_rpm),
                                          output_torque_Nm=float(output_torque_Nm), fixed_member=fixed_member,
                                          gravity_m_s2=gravity, steps_per_mesh=steps_per_mesh,
                                          three_d=_flag("three_d", three_d), housing=housing), record=False)
    if start is not None:
        s = start.time_series(8)
        full = sim.get_state()
        nq = sim.n_q
        full[1:1 + nq] += s["x"][0]
        full[1 + nq:1 + 2 * nq] += s["v"][0]
        sim.set_state(full)
    Tm = sim.mesh_period_s
    sim.run(transient_periods * Tm)
    sim.record = True     # rows of the two last periods only
    n = gs.planets
    off = L.row_offsets(n)
    a = 1 if sim.data.info.get("loaded_flank") == "B" else 0
    cols = np.r_[off["forces"] + a * n + np.arange(n), off["forces"] + (2 + a) * n + np.arange(n)]
    stats = []
    for _ in range(2):
        n0 = len(sim.rows())
        sim.run(periods * Tm)
        F = sim.rows()[n0:, cols]
        stats.append(F)
    F0, F = stats

    def per_mesh(v):
        return np.vstack([v[:n], v[n:]])

    peak0, peak = F0.max(axis=0), F.max(axis=0)
    scale = max(float(np.max(np.abs(peak))), 1e-30)
    periodic = bool(np.max(np.abs(peak - peak0)) <= periodic_tol * scale)
    return TimeDomainResponse(float(speed_rpm), per_mesh(F.mean(axis=0)), per_mesh(np.sqrt(np.mean(F ** 2, axis=0))),
                              per_mesh(F.std(axis=0)), per_mesh(peak), per_mesh(F.min(axis=0)), periodic,
                              sim.steps_taken, np.array([F0, F]) if len(F0) == len(F) else None)
