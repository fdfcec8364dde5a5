"""How far cheaper discretisations of the sampled monodromy move the multipliers (issue 24, point 6;
docs/steady-state.md, "Speed"): the measurement behind the candidates that were not taken.

Set-up and speeds as bench_steady.py's (seed 000's PG-B stage, 5 kN m, carrier input): a sweep
of 73 speeds at 20-380 Hz mesh frequency (it stops at 340 Hz, where the contact loss begins: 64
converged solutions, 20-335 Hz; the attempts that did not converge are left out).  At each
solution the fresh forward-difference Jacobians at all N = 104 samples; the reference is the
all-samples monodromy (every sample held over its own interval).  For each variant the largest deviation over the speeds of

  - the six largest moduli (sorted), and
  - the six largest multipliers themselves (each to the nearest of the variant's: complex, so
    the arguments count),

split into the speeds without a contact change over the period and those with one, and whether
every verdict (classify) agrees with the reference's.  Variants:

  - the sweep's own analysis as it runs (Problem._sampled_floquet: groups of 9 with fresh
    df/dx and df/dv from the kept Jacobians where the contact state is the same),
  - groups of L samples held at their middle one (floquet.groups; today's L = 9, 12
    exponentials a period), every Jacobian fresh,
  - a reduced basis: the r slowest modes of the period-mean first-order matrix (by decay rate),
    the monodromy of the oblique projection on them (Galerkin), and with the discarded modes
    eliminated quasi-statically (A_ss - A_sf A_ff^-1 A_fs), every sample,
  - coarse-then-refine (SteadyOptions.floquet_accuracy='verdict', the fifth round): groups of
    up to floquet.COARSE_GROUP samples (balanced, at most COARSE_SPAN of a mesh period) first, kept where the largest counted modulus is below
    1 - floquet.COARSE_MARGIN and no contact changes; else today's groups of 9 -- the coarse
    error at the accepted points, the refined points' as today's, and the distance of the
    accepted points' modulus to 1 against that error (``coarse_then_refine``, also over the two
    ranges of bench_steady.py at 200 speeds each, and the sweep's own as it runs in that mode),
  - fourth-order steps over G sample-to-sample intervals of the period (speeds without a contact
    change; with one, today's groups of 9): the three-point Magnus step (one exponential and one
    commutator an interval) and the commutator-free step (two exponentials), ``fourth_order``;
    their order is checked first on the damped Mathieu equation against tight integration.

    .venv/bin/python benchmarks/floquet_variants.py        # ~3-4 min on 2 cores
    .venv/bin/python benchmarks/floquet_variants.py --coarse-only    # the coarse-then-refine rows
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from bench_steady import HB_HARMONICS, PRESET, TORQUE_NM, overrides, rpm
from fmu_gearbox.physics.steady import SteadyOptions, frequency_response
from fmu_gearbox.physics.steady.api import Problem
from fmu_gearbox.physics.steady.api import FLOQUET_GROUP, FLOQUET_MESH_SAMPLES
from fmu_gearbox.physics.steady.floquet import (COARSE_GROUP, COARSE_MARGIN, COARSE_SPAN, classify,
                                                expm_batch, floquet, groups, monodromy, ordered_product)

GROUPS = (9, 11, 13, 15, 17, 21)
REDUCED = (24, 28, 30)
FOURTH_ORDER = (("magnus", 6), ("magnus", 12), ("commutator-free", 3), ("commutator-free", 4),
                ("commutator-free", 6), ("commutator-free", 12))


def collect(lo_hz=20.0, hi_hz=380.0, speeds=73, accuracy="full") -> list[dict]:
    """The all-samples Jacobians and contact state of each solution of a sweep (its own analysis
    with SteadyOptions.floquet_accuracy = ``accuracy``: "sweep", "sweep_coarse")."""
    out = []
    original = Problem._sampled_floquet

    def capture(self, g, X, lin, speed, contact=None, coarse=False):
        b, T = self.basis, g.period(speed)
        t, x, v = b.tau * T, b.phi @ X, (b.dphi @ X) / T
        _, Jx, Jv = g.jacobians(t, x, v, speed, central=False)
        state = g.contact_state(t, x, v, speed) if contact is None else contact
        stab = original(self, g, X, lin, speed, contact, coarse)
        out.append({"mesh_hz": speed * 68.0 / 60.0, "Jx": Jx, "Jv": Jv, "T": T, "contact": state,
                    "sweep": stab.multipliers, "sweep_coarse": stab.coarse, "zero_modes": g.zero_modes,
                    "samples": b.samples, "periods": g.periods})
        return stab

    record = Problem.record

    def converged_only(self, z, lin, p, iterations, converged, *args, **kwargs):
        # a Newton attempt that did not converge is recorded too (and then tried again or the
        # sweep stops): its analysis judges no solution
        n = len(out)
        rec = record(self, z, lin, p, iterations, converged, *args, **kwargs)
        if not converged:
            del out[n:]
        return rec

    Problem._sampled_floquet, Problem.record = capture, converged_only
    try:
        fr = frequency_response(PRESET, [rpm(f) for f in np.linspace(lo_hz, hi_hz, speeds)], TORQUE_NM,
                                options=SteadyOptions(harmonics=HB_HARMONICS, floquet_accuracy=accuracy),
                                method="sweep",
                                input_member="carrier", overrides=overrides())
    finally:
        Problem._sampled_floquet, Problem.record = original, record
    if fr.stopped:
        print(f"(the sweep stopped: {fr.stopped})")
    return out


def deviations(mu: np.ndarray, ref: np.ndarray, k: int = 6) -> tuple[float, float]:
    """(largest difference of the k largest moduli, largest distance of each of ref's k largest
    multipliers to the nearest of mu)."""
    moduli = float(np.max(np.abs(np.sort(np.abs(mu))[-k:] - np.sort(np.abs(ref))[-k:])))
    top = ref[np.argsort(-np.abs(ref))[:k]]
    return moduli, float(max(np.min(np.abs(mu - r)) for r in top))


def reduced(Jx, Jv, T, r: int, quasi_static: bool) -> np.ndarray:
    """Multipliers of the monodromy on the r slowest modes of the period-mean first-order matrix."""
    N, n, _ = Jx.shape
    A = np.zeros((N, 2 * n, 2 * n))
    A[:, np.arange(n), n + np.arange(n)] = 1.0
    A[:, n:, :n], A[:, n:, n:] = Jx, Jv
    lam, V = np.linalg.eig(A.mean(axis=0))
    order = np.argsort(-lam.real)
    W = np.linalg.inv(V)
    S, F = order[:r], order[r:]
    M = np.eye(r, dtype=complex)
    for k in range(N):
        a = W[S] @ A[k] @ V[:, S]
        if quasi_static:
            a = a - (W[S] @ A[k] @ V[:, F]) @ np.linalg.solve(W[F] @ A[k] @ V[:, F], W[F] @ A[k] @ V[:, S])
        M = expm(a * (T / N)) @ M
    return np.linalg.eigvals(M)


def fourth_order(Jx, Jv, T, G: int, form: str) -> np.ndarray:
    """Multipliers of a fourth-order step over G intervals from sample to sample (an even number
    2 m of sample spacings each, together the period; m differs by at most one between them), the
    Jacobian at each interval's two ends (shared with the neighbours) and its middle sample:
    A_0, A_1/2, A_1 over the span h.  The Magnus step's exponent is the three-point (Simpson)
    integral of A plus the commutator term of the expansion's second order,

        Omega = h / 6 (A_0 + 4 A_1/2 + A_1) + h^2 / 12 [A_1, A_0]

    (the expansion to fourth order is Omega = a1 - [a1, a2] / 12 with a1 = h A(c) and
    a2 = h^2 A'(c) at the middle c; A_1 - A_0 = h A'(c) + O(h^3) gives [A_1, A_0] = -h [A(c), A'(c)]
    + O(h^3)).  The commutator-free step is exp(X_2) exp(X_1), X_1,2 = a1 / 2 -+ a2 / 6 -- by
    Baker-Campbell-Hausdorff the same exponent to fourth order, each a combination of the three
    Jacobians: X_1 = h (A_0 / 4 + A_1/2 / 3 - A_1 / 12), X_2 = h (-A_0 / 12 + A_1/2 / 3 + A_1 / 4).
    A monodromy that overflows gives infinite multipliers."""
    N, n, _ = Jx.shape
    if N % 2:
        raise ValueError("fourth_order: the intervals from sample to sample need an even sample count")
    m = np.full(G, (N // 2) // G)
    m[:N // 2 - int(m.sum())] += 1
    first = np.r_[0, np.cumsum(2 * m)[:-1]]
    sel = np.r_[first, first + m]           # the fresh Jacobians: each interval's start and middle
    h = (2 * m * T / N)[:, None, None]
    # the first-order matrices in floquet's scaled variables (velocities over the stiffest frequency)
    w = float(np.sqrt(np.max(np.abs(Jx[sel]))))
    A = np.zeros((2 * G, 2 * n, 2 * n))
    A[:, np.arange(n), n + np.arange(n)] = w
    A[:, n:, :n], A[:, n:, n:] = Jx[sel] / w, Jv[sel]
    A0, Ah = A[:G], A[G:]
    A1 = np.roll(A0, -1, axis=0)            # an interval ends where the next begins (cyclic)
    with np.errstate(all="ignore"):
        if form == "magnus":
            E = expm_batch(h / 6.0 * (A0 + 4.0 * Ah + A1) + h * h / 12.0 * (A1 @ A0 - A0 @ A1))
        else:
            X = np.empty((2 * G, 2 * n, 2 * n))
            X[0::2] = h * (A0 / 4.0 + Ah / 3.0 - A1 / 12.0)           # the earlier factor first
            X[1::2] = h * (-A0 / 12.0 + Ah / 3.0 + A1 / 4.0)
            E = expm_batch(X, first_order=True)
        M = ordered_product(E)
    if not np.all(np.isfinite(M)):
        return np.full(2 * n, np.inf, complex)
    return np.linalg.eigvals(M)


def mathieu_order() -> None:
    """The fourth-order steps' error on the damped Mathieu equation x'' + 2 zeta x' + (delta +
    eps cos 2 pi t) x = 0 (period 1, 480 samples) against the monodromy of DOP853 at rtol 1e-13,
    as the intervals halve: the error should fall ~16 times a halving."""
    zeta, eps, N = 0.05, 8.0, 480
    for delta in (0.25 * (2 * np.pi) ** 2, 2.0 * (2 * np.pi) ** 2):      # in the first tongue; beside
        def f(t, y):
            return (np.array([[0.0, 1.0], [-(delta + eps * np.cos(2 * np.pi * t)), -2.0 * zeta]])
                    @ y.reshape(2, 2)).ravel()
        exact = np.sort_complex(np.linalg.eigvals(
            solve_ivp(f, (0.0, 1.0), np.eye(2).ravel(), method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1].reshape(2, 2)))
        Jx = -(delta + eps * np.cos(2 * np.pi * np.arange(N) / N))[:, None, None]
        Jv = np.full((N, 1, 1), -2.0 * zeta)
        for form in ("magnus", "commutator-free"):
            err = [float(np.max(np.abs(np.sort_complex(fourth_order(Jx, Jv, 1.0, G, form)) - exact)))
                   for G in (6, 12, 24, 48)]
            print(f"Mathieu delta = {delta:5.1f}, {form:15s} G = 6, 12, 24, 48: multipliers off "
                  + ", ".join(f"{e:.1e}" for e in err) + "; ratios " + ", ".join(f"{a / b:.1f}" for a, b in zip(err, err[1:])))


def timing(d: dict, rounds: int = 9, calls: int = 100) -> None:
    """Processor time of a point's analysis from its sampled Jacobians (best of ``rounds`` of
    ``calls``, the cases interleaved round by round: the machine is shared): today's groups of 9
    (floquet.floquet) against the fourth-order steps' exponentials, product and eigenvalues (their
    Jacobians taken at hand, as today's: the same count of fresh ones at G = 6)."""
    Jx, Jv, T = d["Jx"], d["Jv"], d["T"]
    idx, spans = groups(d["contact"], 9)
    cases = {"groups of 9 (today)": lambda: floquet(Jx[idx], Jv[idx], T, spans=spans)}
    for form, G in (("magnus", 6), ("commutator-free", 4), ("commutator-free", 6)):
        cases[f"{form} G={G}"] = lambda form=form, G=G: fourth_order(Jx, Jv, T, G, form)
    best = dict.fromkeys(cases, np.inf)
    for _ in range(rounds):
        for name, call in cases.items():
            c0 = time.process_time()
            for _ in range(calls):
                call()
            best[name] = min(best[name], (time.process_time() - c0) / calls)
    print(f"at {d['mesh_hz']:.0f} Hz (processor time a point, best of {rounds} x {calls}): "
          + ", ".join(f"{name} {1e3 * t:.3f} ms" for name, t in best.items()))


def coarse_then_refine(data: list[dict], label: str, margin: float = COARSE_MARGIN) -> dict:
    """The coarse-then-refine analysis at each solution, as Problem._sampled_floquet does it with
    floquet_accuracy='verdict' (from the all-samples Jacobians: the same samples' values), against
    the all-samples monodromy: accepted (the coarse groups' analysis kept) or refined (today's)."""
    acc, ref_rows, gaps = [], [], []
    for d in data:
        Jx, Jv, T, state, zm = d["Jx"], d["Jv"], d["T"], d["contact"], d["zero_modes"]
        ref = np.linalg.eigvals(monodromy(Jx, Jv, T))
        largest = max(1, min(FLOQUET_GROUP, d["samples"] // (FLOQUET_MESH_SAMPLES * d["periods"])))
        size = max(1, min(COARSE_GROUP, int(COARSE_SPAN * d["samples"] / d["periods"])))
        if size > largest and not np.any(state != state[0]):
            idx, spans = groups(state, size, balanced=True)
            mu = np.linalg.eigvals(monodromy(Jx[idx], Jv[idx], T, spans))
            lead = classify(mu, zm).max_modulus
            if lead < 1.0 - margin:
                err = abs(lead - classify(ref, zm).max_modulus)
                acc.append((*deviations(mu, ref), err, 1.0 - lead, len(idx),
                            classify(mu, zm).stable == classify(ref, zm).stable))
                gaps.append((d["mesh_hz"], lead))
                continue
        idx, spans = groups(state, largest)
        mu = np.linalg.eigvals(monodromy(Jx[idx], Jv[idx], T, spans))
        ref_rows.append((*deviations(mu, ref), classify(mu, zm).stable == classify(ref, zm).stable, len(idx)))
    out = {"label": label, "points": len(data), "accepted": len(acc), "refined": len(ref_rows)}
    text = f"coarse-then-refine, {label}: {len(data)} solutions, {len(acc)} accepted"
    if acc:
        a = np.array(acc, dtype=float)
        out.update({"accepted_moduli": a[:, 0].max(), "accepted_multipliers": a[:, 1].max(),
                    "accepted_lead": a[:, 2].max(), "accepted_closest_to_1": a[:, 3].min(),
                    "accepted_exponentials": int(a[:, 4].max()), "accepted_verdicts_agree": int(a[:, 5].sum())})
        text += (f" (exponentials {int(a[:, 4].min())}-{int(a[:, 4].max())}; six largest moduli {a[:, 0].max():.1e}, "
                 f"multipliers {a[:, 1].max():.1e}, the largest counted modulus {a[:, 2].max():.1e} off the "
                 f"all-samples monodromy's; closest to 1: 1 - {a[:, 3].min():.2e}, {a[:, 3].min() / max(a[:, 2].max(), 1e-300):.0f}"
                 f" times the largest error; verdicts agree {int(a[:, 5].sum())}/{len(a)})")
    if ref_rows:
        r = np.array(ref_rows, dtype=float)
        out.update({"refined_moduli": r[:, 0].max(), "refined_multipliers": r[:, 1].max(),
                    "refined_verdicts_agree": int(r[:, 2].sum())})
        text += (f"; {len(r)} refined (today's groups, exponentials {int(r[:, 3].min())}-{int(r[:, 3].max())}: "
                 f"moduli {r[:, 0].max():.1e}, multipliers {r[:, 1].max():.1e}, verdicts agree {int(r[:, 2].sum())}/{len(r)})")
    print(text)
    return out


def sweep_modes(lo_hz: float, hi_hz: float, speeds: int) -> None:
    """The sweep's own analyses with floquet_accuracy='verdict' and 'full' over the same speeds:
    how many points the coarse analysis judged, and how far the two modes' results are apart."""
    runs = {}
    for accuracy in ("full", "verdict"):
        runs[accuracy] = frequency_response(PRESET, [rpm(f) for f in np.linspace(lo_hz, hi_hz, speeds)], TORQUE_NM,
                                            options=SteadyOptions(harmonics=HB_HARMONICS, floquet_accuracy=accuracy),
                                            method="sweep", input_member="carrier", overrides=overrides())
    full, verdict = runs["full"], runs["verdict"]
    coarse = np.array([p.stability.coarse for p in verdict.points])
    same = [np.array_equal(a.stability.multipliers, b.stability.multipliers)
            for a, b, c in zip(full.points, verdict.points, coarse) if not c]
    print(f"the sweep's own, {lo_hz:g}-{hi_hz:g} Hz, {speeds} speeds: {int(coarse.sum())} judged by the coarse "
          f"analysis; verdicts the same {int(np.sum(full.stable == verdict.stable))}/{len(full.points)}; "
          f"largest modulus {np.max(np.abs(full.max_multiplier - verdict.max_multiplier)):.1e} apart, "
          f"{np.max(np.abs(full.max_multiplier - verdict.max_multiplier)[~coarse], initial=0.0):.1e} at the refined; "
          f"refined multipliers identical at {sum(same)}/{len(same)}; alternating RMS "
          f"{np.max(np.abs(full.alternating_rms_N - verdict.alternating_rms_N)) / np.max(full.alternating_rms_N):.1e}"
          f" (of the largest) apart")


def coarse_rows() -> None:
    for lo, hi in ((20.0, 120.0), (300.0, 420.0)):
        coarse_then_refine(collect(lo, hi, 200), f"bench_steady's {lo:g}-{hi:g} Hz, 200 speeds")
        sweep_modes(lo, hi, 200)


def main() -> None:
    if "--coarse-only" in sys.argv:
        coarse_then_refine(collect(), "20-380 Hz, 73 speeds")
        coarse_rows()
        return
    mathieu_order()
    data = collect()
    # the sweep's own analysis as it runs (Problem._sampled_floquet: groups of 9, df/dx fresh,
    # df/dv the kept Jacobians' plus their mean change where the contact state is the same)
    variants = [("the sweep's own", ("sweep",))]
    variants += [(f"groups of {L}", ("groups", L)) for L in GROUPS]
    variants += [(f"reduced r={r} {'quasi-static' if qs else 'Galerkin'}", ("reduced", r, qs))
                 for r in REDUCED for qs in (False, True)]
    variants += [(f"{form} G={G}", ("fourth", form, G)) for form, G in FOURTH_ORDER]
    rows = {name: [] for name, _ in variants}
    for d in data:
        Jx, Jv, T, state = d["Jx"], d["Jv"], d["T"], d["contact"]
        change = bool(np.any(state != state[0]))
        ref = np.linalg.eigvals(monodromy(Jx, Jv, T))
        for name, spec in variants:
            if spec[0] == "sweep":
                mu, count = d["sweep"], len(groups(state, 9)[0])
            elif spec[0] == "groups":
                idx, spans = groups(state, spec[1])
                mu, count = np.linalg.eigvals(monodromy(Jx[idx], Jv[idx], T, spans)), len(idx)
            elif spec[0] == "fourth" and not change:
                mu = fourth_order(Jx, Jv, T, spec[2], spec[1])
                count = spec[2] * (1 if spec[1] == "magnus" else 2)
            elif spec[0] == "fourth":                  # a contact change: today's groups
                idx, spans = groups(state, 9)
                mu, count = np.linalg.eigvals(monodromy(Jx[idx], Jv[idx], T, spans)), len(idx)
            else:
                mu, count = reduced(Jx, Jv, T, spec[1], spec[2]), Jx.shape[0]
            rows[name].append((change, *deviations(mu, ref), classify(mu).stable == classify(ref).stable, count))
    print(f"{len(data)} solutions at 20-380 Hz, {sum(bool(np.any(d['contact'] != d['contact'][0])) for d in data)} "
          f"with a contact change; against the all-samples monodromy (the six largest multipliers)")
    for name, _ in variants:
        a = np.array(rows[name], dtype=float)
        smooth, loss = a[a[:, 0] == 0], a[a[:, 0] == 1]
        text = (f"{name:32s} exponentials {int(a[:, 4].min())}-{int(a[:, 4].max())}: no contact change: moduli "
                f"{smooth[:, 1].max():.1e}, multipliers {smooth[:, 2].max():.1e}")
        if len(loss):
            text += f"; with one: {loss[:, 1].max():.1e}, {loss[:, 2].max():.1e}"
        # without a contact change: where a step's monodromy overflows or is off by more than
        # 1e-2 (the Magnus step's divergence), and the deviations at the other speeds
        off = (a[:, 0] == 0) & ~(a[:, 1] <= 1e-2)
        if np.any(off):
            hz = np.array([d["mesh_hz"] for d in data])[off]
            rest = a[(a[:, 0] == 0) & ~off]
            text += (f"; {int(off.sum())} speeds overflow or off by more than 1e-2, at {hz.min():.0f}-{hz.max():.0f} Hz"
                     + (f" (the others: {rest[:, 1].max():.1e}, {rest[:, 2].max():.1e})" if len(rest) else ""))
        print(text + f"; verdicts agree {int(a[:, 3].sum())}/{len(a)}")
    coarse_then_refine(data, "20-380 Hz, 73 speeds")
    coarse_rows()
    for hz in (70.0, 150.0):
        timing(min(data, key=lambda d: abs(d["mesh_hz"] - hz)))


if __name__ == "__main__":
    main()
