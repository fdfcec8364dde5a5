"""`review summary`: the statistics of `fmu-gearbox simulate --json` (physics/dynamics/results.py),
computed from a run log's PlanetaryGearbox outputs, streamed block by block (runlog blocks of a
few thousand samples: memory bounded whatever the length of the log, time linear in it).

**The same figures whatever the logging mode.**  Every max, min, peak-to-peak and load-sharing
figure comes from the gearbox's per-step envelopes and per-cycle values -- ``force_max_step``,
``force_min_step``, ``te_max_step``, ``te_min_step``, ``back_force_max_step``,
``back_force_min_step``, ``planet[i].bearing_force_max_step``, ``te_sun_to_carrier_min_step`` /
``_max_step`` and the per-cycle shares ``<mesh>[i].lsc_cycle`` -- read from the plot-rate interval channel, which carries them reduced over each interval by the
rules min / max / extreme (runlog/intervals.py: exact, the envelope of the internal-rate signal at
any rate).  That channel is written in every logging mode (the default log and
``--log-every-step``, which adds the every-step batches), so these figures do not depend on it
(``sampling.envelopes`` says where they came from; logs of layout 1, which have no interval rules,
take them from the every-step batches).

Where the gearbox has no per-step envelope (the log of an FMU built before these outputs) -- the
planet bearing forces, the back-side (other flank) forces, the compound TE ``te_sun_to_carrier``
-- there is no max the log could give at
every rate: from every-step data the figure is the extreme of the values at the communication
points (``sampling.no_envelope`` says so); from the default log's low-passed channel it is *not*
given as a max (null, with the reason under ``unavailable``) and the extreme of the low-passed
signal is under ``lowpass_*``, named as such.

Keys (same as RunResult.summary() where the FMU outputs allow):

* ``lsc`` -- physics.md section 7 per mesh cycle k and planet i, as the FMU computes it at its
  internal rate: ``<mesh>[i].lsc_cycle`` is the share of the last complete mesh cycle, so the LSC
  is 1 + max |share - 1| over the samples inside complete mesh cycles of the window; mesh cycles
  are counted on the sun mesh clock Z_s (theta_s - theta_c) / 2 pi from the logged angles (exact
  at the interval ends), the first and last (incomplete) cycle of the window left out.
  ``fmu_lsc_cycle_max`` is the largest of the FMU's own ``lsc_cycle`` output.
* ``mesh_force_N`` -- per planet: max of ``force_max_step``, peak-to-peak = that max minus the
  min of ``force_min_step``, mean of ``force_mean_step`` (from the highest-rate data logged).
  Without the per-step statistics (an older FMU) the figures are those of ``force`` at the samples.
* ``back_side_force_N`` -- mean of ``back_force``; max of ``back_force_max_step``, peak-to-peak =
  that max minus the min of ``back_force_min_step`` (without them: of ``back_force``, above).
* ``contact`` -- fractions of (sample, mesh) pairs with contact code 0 (separation), 2 (back side
  only), 3 (wedged), read from ``<mesh>[i].contact`` of the highest-rate data.
* ``transmission_error_m`` -- peak-to-peak of ``<mesh>[i].te`` (``te_max_step`` - ``te_min_step``)
  and of ``te_sun_to_carrier`` (``te_sun_to_carrier_max_step`` - ``_min_step``; without them:
  above).
* ``bearing_force_max_N`` -- ``planet``: largest |(bearing_radial, bearing_tangential)| per planet,
  the max of ``planet[i].bearing_force_max_step`` (without it: above; the central members'
  bearing forces are not FMU outputs).
* ``rms_acceleration`` -- per member: angular [rad/s^2] from the speed outputs' differences,
  translational [m/s^2] from second differences of the carrier-frame displacements (x, y;
  planets zeta, eta); an FMU has no acceleration outputs.  From the default log these are the
  RMS of the low-passed signals (below the channel's alias-free band): ``sampling`` says which.
* ``power`` / ``power_balance_error`` -- shaft work per member from the port torques and member
  speeds (torque port: the applied torque ``<m>.torque``; speed/fixed port: minus the coupling's
  torque on the connected body), integrated by the trapezoidal rule.  The gearbox FMU does not
  output its dissipated and stored energy, so ``power_balance_error`` here is the shaft-work
  imbalance (W_in - |W_out|) / W_in = losses + change of stored energy + error.
* ``housing`` (a housing gearbox FMU, docs/housing.md) -- per seated member each seat direction's
  mean, largest magnitude and peak-to-peak (``x_m``, ``y_m``, ``theta_rad``: housing axes) and the
  largest radial seat displacement ``radial_max_m``; the largest |modal coordinate| per housing
  mode; per-bolt seats (``ring_bolts``): each bolt's housing end (``radial_m``, ``tangential_m``,
  ``deflection_max_m``) and, when logged, its force, spring and damper (``radial_force_N``,
  ``tangential_force_N``: mean, max_abs, peak_to_peak; ``force_max_N`` the largest resultant); from
  the highest-rate data logged (summarize_housing).
* ``elastic_ring`` (an elastic-ring gearbox FMU) -- per planet the ring's radial and tangential
  deflection at its mesh point and, the 3-D ring with its out-of-plane modes, its axial deflection
  ``axial_deflection_m`` and twist ``twist_rad``; on bolts, when logged, per bolt ``bolts_out_of_plane``:
  its axial deflection, twist, axial force and tilting moment (spring and damper; mean, max_abs,
  peak_to_peak: ``ring.bolt[b].*``) (summarize_elastic_ring).
* ``sampling`` -- ``tier`` ("step" or "interval": the data of the means, RMS, contact and power),
  ``rate_hz``, ``envelopes`` and ``no_envelope`` (above).
* ``transient_discarded_s`` -- with no ``t_from``: 20 nominal mesh periods (at most half the
  window), as `simulate`; with ``t_from`` given: 0 (the window is what the user chose).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import GearboxError, ParameterError, number_argument
from .reader import RunLog, window_ns, window_text

MESHES = ("sun_planet", "ring_planet")
MEMBERS = ("carrier", "ring", "sun")
BLOCK_SAMPLES = 2048    # samples per block read: memory is a few blocks, whatever the log's length
_DIFFERENCED = (".speed", ".x", ".y", ".torque", ".zeta", ".eta")    # differenced / integrated across blocks


def mesh_cycles(theta_s: np.ndarray, theta_c: np.ndarray, z_s: int) -> tuple[np.ndarray, np.ndarray]:
    """(cycle index per sample, mask of samples in complete cycles) from the sun mesh clock
    (the whole-array form of :class:`CycleExtremes`' rule)."""
    clock = z_s * (theta_s - theta_c) / (2 * math.pi)
    direction = np.sign(clock[-1] - clock[0]) if len(clock) > 1 else 1.0
    cyc = np.floor(clock * (direction or 1.0)).astype(np.int64)
    complete = (cyc > cyc.min()) & (cyc < cyc.max()) if len(cyc) else np.zeros(0, dtype=bool)
    return cyc, complete


class CycleExtremes:
    """Streaming max over the samples inside complete mesh cycles: the samples of cycle indices
    strictly between the smallest and the largest index of the whole stream.  Only the (at most
    two) boundary cycles are held apart; a held cycle joins the interior as soon as a lower or
    higher index turns up.  O(1) memory, exact whatever the order of the cycles."""

    def __init__(self, shape):
        self.shape = shape
        self.interior = np.full(shape, -np.inf)
        self.held: dict[int, np.ndarray] = {}
        self.lo = self.hi = None
        self.first = self.last = None         # smallest / largest interior cycle index

    def _join(self, c: int, value) -> None:
        self.interior = np.maximum(self.interior, value)
        self.first = c if self.first is None else min(self.first, c)
        self.last = c if self.last is None else max(self.last, c)

    def update(self, cyc: np.ndarray, value: np.ndarray) -> None:
        if not len(cyc):
            return
        cmin, cmax = int(cyc.min()), int(cyc.max())
        lo = cmin if self.lo is None else min(self.lo, cmin)
        hi = cmax if self.hi is None else max(self.hi, cmax)
        for c in [c for c in self.held if c not in (lo, hi)]:
            self._join(c, self.held.pop(c))
        self.lo, self.hi = lo, hi
        at_lo, at_hi = cyc == lo, cyc == hi
        mid = ~(at_lo | at_hi)
        if np.any(mid):
            inner = cyc[mid]
            self._join(int(inner.min()), value[mid].max(axis=0))
            self._join(int(inner.max()), self.interior)
        for c, mask in ((lo, at_lo), (hi, at_hi)):
            if np.any(mask):
                v = value[mask].max(axis=0)
                self.held[c] = np.maximum(self.held[c], v) if c in self.held else v

    def result(self):
        """(max over the interior or None, the number of complete cycles: the indices strictly
        between the smallest and the largest, sampled or not -- an interval of the plot-rate
        channel may be longer than a mesh cycle, its extremes cover every step of it)."""
        if self.first is None:
            return None, 0
        return self.interior, self.hi - self.lo - 1


class _Carry:
    """The last samples of the previous block, for differences across block boundaries."""

    def __init__(self, keep: int):
        self.keep, self.t, self.v = keep, None, None

    def extend(self, t: np.ndarray, v: dict) -> tuple[np.ndarray, dict]:
        if self.t is None:
            et, ev = t, v
        else:
            et = np.concatenate([self.t, t])
            ev = {k: np.concatenate([self.v[k], a]) for k, a in v.items()}
        self.t = et[-self.keep:]
        self.v = {k: a[-self.keep:] for k, a in ev.items()}
        return et, ev


def _d2(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Second derivative by central differences on a (possibly non-uniform) grid."""
    if len(x) < 3:
        return np.zeros(0)
    h1, h2 = t[1:-1] - t[:-2], t[2:] - t[1:-1]
    return 2.0 * (h1 * x[2:] - (h1 + h2) * x[1:-1] + h2 * x[:-2]) / (h1 * h2 * (h1 + h2))


class _Window:
    """The analysed window of a stream of blocks: from the first sample + the transient discarded.
    The discard (20 mesh periods, at most half the window) needs the window's length only when
    it is shorter than 40 mesh periods, so the blocks are held back only until 40 mesh periods
    have been read."""

    def __init__(self, t_from_given: bool, f_m):
        self.t0 = self.t_last = None
        self.full = (20.0 / f_m) if (f_m and not t_from_given) else 0.0
        self.discard = None if self.full > 0 else 0.0
        self.pending: list = []

    def cut_ns(self) -> int:
        return self.t0 + int(round(self.discard * 1e9)) - 1      # 1 ns: t >= t0 + discard - 1e-12 s

    def feed(self, blocks):
        for t, v in blocks:
            if self.t0 is None:
                self.t0 = int(t[0])
            self.t_last = int(t[-1])
            if self.discard is None:
                self.pending.append((t, v))
                if (self.t_last - self.t0) / 1e9 >= 2.0 * self.full:
                    self.discard = self.full
                    yield from self._release()
                continue
            yield from self._kept(t, v)
        if self.discard is None:
            duration = (self.t_last - self.t0) / 1e9 if self.t0 is not None else 0.0
            self.discard = min(self.full, 0.5 * duration)
        yield from self._release()

    def _release(self):
        pending, self.pending = self.pending, []
        for t, v in pending:
            yield from self._kept(t, v)

    def _kept(self, t, v):
        cut = self.cut_ns()
        if t[0] >= cut:
            yield t, v
        elif t[-1] >= cut:
            keep = t >= cut
            yield t[keep], {k: a[keep] for k, a in v.items()}


def _names(n: int, fmts) -> list[str]:
    return [f.format(i) for f in fmts for i in range(1, n + 1)]


def _stack(v: dict, mesh_fmt: str, n: int) -> np.ndarray:
    """(samples, 2 meshes, n planets) of ``<mesh>[i]<suffix>``."""
    return np.stack([np.stack([v[f"{m}[{i}]{mesh_fmt}"] for i in range(1, n + 1)], axis=1) for m in MESHES], axis=1)


def summarize_gearbox(log: RunLog, instance: str, info: dict, t_from_ns=None, t_to_ns=None) -> dict:
    n = int(info["planets"])
    z_s = int(info.get("teeth", {}).get("sun", 0))
    if not z_s:
        raise GearboxError(f"{log.path}: {instance}: the tooth counts are not stored (no gearset.toml in the FMU); "
                           f"mesh cycles cannot be counted")
    tier = log.default_tier(instance)
    rules = log.rules(instance)
    env_tier = "interval" if rules else tier
    fields = {f.variable for f in log.fields(instance, tier)}
    env_fields = {f.variable for f in log.fields(instance, env_tier)}

    def has(names, where):
        return all(x in where for x in names)

    f_m = info.get("kinematics", {}).get("frequencies_hz", {}).get("mesh")
    causality = info.get("causality", {})

    # -- what the highest-rate data gives: means, RMS, contact, power, no-envelope extremes -----------
    mean_src = ".force_mean_step" if has(_names(n, [m + "[{}].force_mean_step" for m in MESHES]), fields) else ".force"
    env_force = has(_names(n, [m + "[{}].force_max_step" for m in MESHES] + [m + "[{}].force_min_step" for m in MESHES]),
                    env_fields)
    env_te = has(_names(n, [m + "[{}].te_max_step" for m in MESHES] + [m + "[{}].te_min_step" for m in MESHES]),
                 env_fields)
    env_names = {   # the envelopes of the quantities an older gearbox FMU has none of
        "bearing": _names(n, ["planet[{}].bearing_force_max_step"]),
        "back": _names(n, [m + "[{}].back_force_max_step" for m in MESHES] + [m + "[{}].back_force_min_step" for m in MESHES]),
        "tsc": ["te_sun_to_carrier_min_step", "te_sun_to_carrier_max_step"]}
    env_more = {k: has(names, env_fields) for k, names in env_names.items()}
    want = set(_names(n, [m + "[{}]" + mean_src for m in MESHES] + [m + "[{}].back_force" for m in MESHES]
                      + [m + "[{}].contact" for m in MESHES]
                      + ["planet[{}].bearing_radial", "planet[{}].bearing_tangential",
                         "planet[{}].zeta", "planet[{}].eta"]))
    want |= {"te_sun_to_carrier"}
    if not env_force:
        want |= set(_names(n, [m + "[{}].force" for m in MESHES]))
    if not env_te:
        want |= set(_names(n, [m + "[{}].te" for m in MESHES]))
    for m in MEMBERS:
        want |= {x for x in (f"{m}.speed", f"{m}.x", f"{m}.y", f"{m}.torque") if x in fields}
    missing = sorted(x for x in want if x not in fields)
    if missing:
        raise ParameterError(f"{log.path}: {instance}: the log has no {', '.join(missing[:6])}"
                             f"{' ...' if len(missing) > 6 else ''}: not a PlanetaryGearbox's outputs")
    window = _Window(t_from_ns is not None, f_m)
    st = _StepStats(n, causality, fields)
    blocks = log.iter_instance(instance, t_from_ns, t_to_ns, sorted(want), tier, block_samples=BLOCK_SAMPLES)
    for t, v in window.feed(blocks):
        st.update(t, v, mean_src)
    if st.samples < 3:
        raise ParameterError(f"{log.path}: {instance}: {st.samples} samples in the window "
                             f"{window_text(t_from_ns, t_to_ns, getattr(log, 'time_span_ns', None))}; "
                             f"a summary needs at least 3")
    discard = window.discard

    # -- the envelopes and the per-cycle shares (the interval channel: the same in every mode) ------
    env_want = {"sun.angle", "carrier.angle"} | set(_names(n, [m + "[{}].lsc_cycle" for m in MESHES]))
    if "lsc_cycle" in env_fields:
        env_want.add("lsc_cycle")
    if env_force:
        env_want |= set(_names(n, [m + "[{}].force_max_step" for m in MESHES] + [m + "[{}].force_min_step" for m in MESHES]))
    if env_te:
        env_want |= set(_names(n, [m + "[{}].te_max_step" for m in MESHES] + [m + "[{}].te_min_step" for m in MESHES]))
    for k, names in env_names.items():
        if env_more[k]:
            env_want |= set(names)
    missing = sorted(x for x in env_want if x not in env_fields)
    if missing:
        raise ParameterError(f"{log.path}: {instance}: the log has no {', '.join(missing[:6])}"
                             f"{' ...' if len(missing) > 6 else ''}: not a PlanetaryGearbox's outputs")
    env = _Envelopes(n, z_s)
    cut = window.cut_ns()
    for t, v in log.iter_instance(instance, t_from_ns, t_to_ns, sorted(env_want), env_tier, block_samples=BLOCK_SAMPLES):
        if t[-1] < cut:
            continue
        if t[0] < cut:
            keep = t >= cut
            t, v = t[keep], {k: a[keep] for k, a in v.items()}
        env.update(t, v, env_force, env_te, env_more)
    if env.samples == 0:
        raise ParameterError(f"{log.path}: {instance}: the window "
                             f"{window_text(t_from_ns, t_to_ns, getattr(log, 'time_span_ns', None))} holds no interval "
                             f"end of the {log.rate_hz(instance, env_tier):g} Hz interval channel, which the maxima, "
                             f"minima and LSC come from; give a longer window")

    lsc_doc = env.lsc(n)
    if "unavailable" in lsc_doc:
        period = 1.0 / f_m if f_m else float("nan")
        if lsc_doc["unavailable"] == "no complete cycle":
            lsc_doc["unavailable"] = (
                f"no complete mesh cycle in the {st.duration:.3g} s analysed after the {discard:.3g} s "
                f"transient discarded (mesh period {period:.3g} s): run longer, or give --from earlier")
    if env_force:
        forces = {m: {"mean": st.mean_force[j].tolist(), "max": env.f_max[j].tolist(),
                      "peak_to_peak": (env.f_max[j] - env.f_min[j]).tolist()} for j, m in enumerate(MESHES)}
    else:
        forces = {m: {"mean": st.mean_force[j].tolist(), "max": st.f_hi[j].tolist(),
                      "peak_to_peak": (st.f_hi[j] - st.f_lo[j]).tolist()} for j, m in enumerate(MESHES)}
    te_pp = (env.te_max - env.te_min) if env_te else (st.te_hi - st.te_lo)
    rate = log.rate_hz(instance, tier) if hasattr(log, "rate_hz") else None
    lowpassed = tier == "interval" and bool(rules)
    why = (f"the gearbox FMU has no per-step envelope of it and this log has it only low-passed at "
           f"{rate:g} Hz (the default log): the max of a filtered signal is not its max; "
           f"`run --log-every-step` logs its values at every communication step") if lowpassed else None

    def no_envelope(values, lowpass_key: str, envelope=None):
        """A figure: from the per-step envelope when the FMU has one; without it, as is from
        every-step data, else null + why."""
        if envelope is not None:
            return envelope, {}
        if not lowpassed:
            return values, {}
        nan = [math.nan] * len(values) if isinstance(values, list) else math.nan
        return nan, {"unavailable": why, lowpass_key: values}

    back = {}
    for j, m in enumerate(MESHES):
        hi, lo = st.b_hi[j].tolist(), (st.b_hi[j] - st.b_lo[j]).tolist()
        mx, extra1 = no_envelope(hi, "lowpass_max", env.b_max[j].tolist() if env_more["back"] else None)
        pp, extra2 = no_envelope(lo, "lowpass_peak_to_peak",
                                 (env.b_max[j] - env.b_min[j]).tolist() if env_more["back"] else None)
        back[m] = {"mean": st.b_mean[j].tolist(), "max": mx, "peak_to_peak": pp, **extra1, **extra2}
    bearing, extra_b = no_envelope(st.bearing.tolist(), "lowpass_planet",
                                   env.bearing.tolist() if env_more["bearing"] else None)
    te_sc, extra_te = no_envelope(float(st.tsc_hi - st.tsc_lo), "lowpass_sun_to_carrier_peak_to_peak",
                                  float(env.tsc_max - env.tsc_min) if env_more["tsc"] else None)
    te_doc = {"sun_planet_peak_to_peak": te_pp[0].tolist(), "ring_planet_peak_to_peak": te_pp[1].tolist(),
              "sun_to_carrier_peak_to_peak": te_sc, **extra_te}
    power = st.power()
    env_text = (f"max, min, peak-to-peak and LSC from the gearbox's per-step envelopes and per-cycle shares "
                f"({'the interval channel, reduced by min / max / extreme over each interval' if env_tier == 'interval' else 'every step'}"
                f"{'' if env_force else '; no force_min_step / force_max_step outputs: mesh force extremes at the samples'})")
    without = [what for key, what in (("bearing", "the planet bearing forces"), ("back", "the back-side forces"),
                                      ("tsc", "te_sun_to_carrier")) if not env_more[key]]
    no_env_text = ("none: the bearing forces, the back-side forces and te_sun_to_carrier from their per-step "
                   "envelopes too" if not without else
                   f"{', '.join(without)} {'has' if len(without) == 1 else 'have'} no per-step envelope in the "
                   f"gearbox FMU" + (": null here, the extremes of the low-passed signals under lowpass_*"
                                     if lowpassed else
                                     ": their extremes here are those of the values at the communication points"))
    out = {
        "lsc": lsc_doc,
        "mesh_force_N": forces,
        "back_side_force_N": back,
        "contact": st.contact(),
        "power_balance_error": power["power_balance_error"],
        "bearing_force_max_N": {"planet": bearing, **extra_b},
        "transmission_error_m": te_doc,
        "rms_acceleration": st.accelerations(),
        "power": power,
        "transient_discarded_s": discard,
        "duration_analysed_s": st.duration,
        "window_s": [st.t_first / 1e9, st.t_last / 1e9],
        "samples": st.samples,
        "sampling": {"tier": tier, "rate_hz": rate, "envelopes": env_text,
                     "no_envelope": no_env_text},
    }
    three_d = summarize_three_d(log, instance, n, env_fields, env_tier, t_from_ns, t_to_ns, cut)
    if three_d is not None:
        out["three_d"] = three_d
    ring = summarize_elastic_ring(log, instance, n, env_fields, env_tier, t_from_ns, t_to_ns, cut)
    if ring is not None:
        out["elastic_ring"] = ring
    housing = summarize_housing(log, instance, fields, tier, t_from_ns, t_to_ns, cut)
    if housing is not None:
        out["housing"] = housing
    return out


RING_OUTPUTS = (("radial_deflection", "radial_deflection_m"), ("tangential_deflection", "tangential_deflection_m"))
# the 3-D ring with its out-of-plane modes (fmu/gearbox.py declare_elastic_ring_out_of_plane): reported when logged
RING_OUT_OF_PLANE_OUTPUTS = (("axial_deflection", "axial_deflection_m"), ("twist", "twist_rad"))
# ... on bolts, each bolt's out-of-plane deflection and load (fmu/gearbox.py declare_ring_bolts_out_of_plane):
# ring.bolt[b].<variable>, b from 1, reported when every bolt's four are logged
RING_BOLT = "ring.bolt["
RING_BOLT_OUTPUTS = (("axial_deflection", "axial_deflection_m"), ("twist", "twist_rad"),
                     ("axial_force", "axial_force_N"), ("tilting_moment", "tilting_moment_Nm"))


def _sum_max_abs(log, instance: str, want: list, tier: str, t_from_ns, t_to_ns, cut_ns: int,
                 pairs: tuple = ()) -> dict:
    """{name: [sum, max |x|, count, min, max]} of the named signals after cut_ns, in one streamed
    pass (the 3-D, elastic-ring and housing sections' statistics); for each (x, y) of ``pairs``
    (names among ``want``) also {(x, y): largest sqrt(x^2 + y^2)} of the samples."""
    acc = {x: [0.0, -math.inf, 0, math.inf, -math.inf] for x in want}
    acc.update({pair: -math.inf for pair in pairs})
    for t, v in log.iter_instance(instance, t_from_ns, t_to_ns, want, tier, block_samples=BLOCK_SAMPLES):
        keep = t >= cut_ns
        if not np.any(keep):
            continue
        for x in want:
            a = v[x][keep]
            acc[x][0] += float(np.sum(a))
            acc[x][1] = max(acc[x][1], float(np.max(np.abs(a))))
            acc[x][2] += len(a)
            acc[x][3], acc[x][4] = min(acc[x][3], float(np.min(a))), max(acc[x][4], float(np.max(a)))
        for pair in pairs:
            a, b = v[pair[0]][keep], v[pair[1]][keep]
            acc[pair] = max(acc[pair], float(np.sqrt(np.max(a * a + b * b))))   # no hypot: as gearbox_fmu.c
    return acc


HOUSING_SEAT = "housing.seat."             # fmu/gearbox.py declare_housing: housing.seat.<member>.x/.y/.theta
HOUSING_MODES = "housing.modal_coordinate["
HOUSING_BOLT = "housing.ring_bolt["          # per-bolt seats: housing.ring_bolt[b].radial / .tangential, b from 1
SEAT_OUTPUTS = (("x", "x_m"), ("y", "y_m"), ("theta", "theta_rad"))
BOLT_FORCES = ("radial_force", "tangential_force")   # housing.ring_bolt[b].radial_force / .tangential_force [N]


def summarize_housing(log, instance: str, fields: set, tier: str, t_from_ns, t_to_ns, cut_ns: int) -> dict | None:
    """A housing gearbox FMU's outputs over the analysed window (None without them: the rigid
    housing, or a housing FMU built before its seat outputs): per seated member (``housing.seat.
    <member>.x``, ``.y`` [m], ``.theta`` [rad], housing axes) each direction's mean, largest
    magnitude and peak-to-peak, and the largest radial displacement sqrt(x^2 + y^2) of the seat;
    the largest magnitude of each modal coordinate ``housing.modal_coordinate[k]`` [m.kg^0.5].
    From the highest-rate data logged (``tier``): the every-step channel when logged, else the
    interval channel, whose low-pass (runlog/intervals.py) keeps no vibration above its pass band
    -- a housing's modes are usually there, so its peaks are those of the seats' slow motion."""
    seats = [m for m in MEMBERS if all(f"{HOUSING_SEAT}{m}.{d}" in fields for d, _key in SEAT_OUTPUTS)]
    modes = sorted((v for v in fields if v.startswith(HOUSING_MODES)), key=lambda v: int(v[len(HOUSING_MODES):-1]))
    if not seats and not modes:
        return None
    # per-bolt seats (the elastic ring's bolts each on a housing point of its own): b = 1, 2, .. while logged
    bolts = []
    while all(f"{HOUSING_BOLT}{len(bolts) + 1}].{d}" in fields for d in ("radial", "tangential")):
        bolts.append(tuple(f"{HOUSING_BOLT}{len(bolts) + 1}].{d}" for d in ("radial", "tangential")))
    # ... and each bolt's force, spring and damper (radial_force, tangential_force [N]), reported when every bolt's is logged
    forces = [tuple(f"{HOUSING_BOLT}{b}].{d}" for d in BOLT_FORCES) for b in range(1, len(bolts) + 1)]
    if not all(x in fields for pair in forces for x in pair):
        forces = []
    seat_names = [f"{HOUSING_SEAT}{m}.{d}" for m in seats for d, _key in SEAT_OUTPUTS]
    pairs = tuple((f"{HOUSING_SEAT}{m}.x", f"{HOUSING_SEAT}{m}.y") for m in seats) + tuple(bolts) + tuple(forces)
    want = seat_names + modes + [x for pair in bolts + forces for x in pair]
    acc = _sum_max_abs(log, instance, want, tier, t_from_ns, t_to_ns, cut_ns, pairs)
    count = acc[want[0]][2]
    if not count:
        return None

    def stats(x):
        return {"mean": acc[x][0] / count, "max_abs": acc[x][1], "peak_to_peak": acc[x][4] - acc[x][3]}

    out = {m: {**{key: stats(f"{HOUSING_SEAT}{m}.{d}") for d, key in SEAT_OUTPUTS},
               "radial_max_m": acc[(f"{HOUSING_SEAT}{m}.x", f"{HOUSING_SEAT}{m}.y")]} for m in seats}
    doc = {"seats": out, "modal_coordinate_max_abs": [acc[x][1] for x in modes], "samples": count, "tier": tier}
    if bolts:   # each bolt's housing end: radial, tangential at its angle [m], and sqrt(r^2 + t^2)
        doc["ring_bolts"] = [{"radial_m": stats(r), "tangential_m": stats(t), "deflection_max_m": acc[(r, t)]}
                             for r, t in bolts]
        for entry, (fr, ft) in zip(doc["ring_bolts"], forces):   # its force (spring and damper) [N]: > 0 stretched
            entry.update({"radial_force_N": stats(fr), "tangential_force_N": stats(ft), "force_max_N": acc[(fr, ft)]})
    return doc


def housing_lines(doc: dict) -> list[str]:
    """The summary's flexible-housing section as text lines; [] without one."""
    d = doc.get("housing")
    if not d:
        return []

    def um(x):
        return format(1e6 * x, ".4f")

    out = [f"  flexible housing ({d['samples']} samples of the {d['tier']} channel; seats in housing axes):"]
    for m, s in d["seats"].items():
        out.append(f"    {m} seat: max |x| {um(s['x_m']['max_abs'])} um, |y| {um(s['y_m']['max_abs'])} um, "
                   f"radial {um(s['radial_max_m'])} um, |theta| {um(s['theta_rad']['max_abs'])} urad; "
                   f"peak-to-peak x {um(s['x_m']['peak_to_peak'])} um, y {um(s['y_m']['peak_to_peak'])} um, "
                   f"theta {um(s['theta_rad']['peak_to_peak'])} urad")
    for b, s in enumerate(d.get("ring_bolts", ())):
        out.append(f"    ring_bolt_{b} housing end: max |radial| {um(s['radial_m']['max_abs'])} um, |tangential| "
                   f"{um(s['tangential_m']['max_abs'])} um, deflection {um(s['deflection_max_m'])} um"
                   + (f"; force mean radial {s['radial_force_N']['mean']:.1f} N, tangential "
                      f"{s['tangential_force_N']['mean']:.1f} N, max |radial| {s['radial_force_N']['max_abs']:.1f} N, "
                      f"|tangential| {s['tangential_force_N']['max_abs']:.1f} N, resultant {s['force_max_N']:.1f} N"
                      if "force_max_N" in s else ""))
    if d["modal_coordinate_max_abs"]:
        out.append("    modal coordinates max |q_k| [m.kg^0.5]: "
                   + ", ".join(format(q, ".4g") for q in d["modal_coordinate_max_abs"]))
    return out


def summarize_elastic_ring(log, instance: str, n: int, fields: set, tier: str, t_from_ns, t_to_ns,
                           cut_ns: int) -> dict | None:
    """The elastic ring's outputs of a gearbox FMU built with [ring] model = "elastic" over the
    analysed window (None for a rigid ring): per planet the mean, the largest magnitude and the
    peak-to-peak (max - min) of the ring's radial and tangential elastic deflection at the planet's
    mesh point [m]
    (``ring.radial_deflection[i]``, ``ring.tangential_deflection[i]``); the 3-D ring with its
    out-of-plane modes also its axial deflection [m] and twist [rad] there (``axial_deflection_m``,
    ``twist_rad`` from ``ring.axial_deflection[i]``, ``ring.twist[i]``) when the log has them.  The maxima are those of
    the logged samples (low-passed in the default log, runlog/intervals.py: the interval channel
    does not keep a deflection's peaks above its pass band)."""
    names = {key: [f"ring.{var}[{i}]" for i in range(1, n + 1)] for var, key in RING_OUTPUTS}
    want = [x for v in names.values() for x in v]
    if not all(x in fields for x in want):
        return None
    out_of_plane = {key: [f"ring.{var}[{i}]" for i in range(1, n + 1)] for var, key in RING_OUT_OF_PLANE_OUTPUTS}
    if all(x in fields for v in out_of_plane.values() for x in v):
        names.update(out_of_plane)
        want += [x for v in out_of_plane.values() for x in v]
    bolts = []   # per bolt {key: variable}, b = 1, 2, .. while all four are logged
    while all(f"{RING_BOLT}{len(bolts) + 1}].{var}" in fields for var, _key in RING_BOLT_OUTPUTS):
        bolts.append({key: f"{RING_BOLT}{len(bolts) + 1}].{var}" for var, key in RING_BOLT_OUTPUTS})
    want += [x for b in bolts for x in b.values()]
    acc = _sum_max_abs(log, instance, want, tier, t_from_ns, t_to_ns, cut_ns)
    if not acc[want[0]][2]:
        return None
    out = {key: {"mean": [acc[x][0] / acc[x][2] for x in xs], "max_abs": [acc[x][1] for x in xs],
                 "peak_to_peak": [acc[x][4] - acc[x][3] for x in xs]}
           for key, xs in names.items()}
    if bolts:   # each bolt's axial deflection [m], twist [rad], axial force [N], tilting moment [N m] (spring and damper)
        out["bolts_out_of_plane"] = [{key: {"mean": acc[x][0] / acc[x][2], "max_abs": acc[x][1],
                                            "peak_to_peak": acc[x][4] - acc[x][3]} for key, x in b.items()}
                                     for b in bolts]
    return {**out, "samples": acc[want[0]][2], "tier": tier}


def elastic_ring_lines(doc: dict) -> list[str]:
    """The summary's elastic-ring section as text lines; [] without one."""
    d = doc.get("elastic_ring")
    if not d:
        return []

    def f(values):
        return "[" + ", ".join(format(1e6 * v, ".4f") for v in values) + "]"

    rows = [(what, key, "um") for what, key in (("radial deflection", "radial_deflection_m"),
                                                  ("tangential deflection", "tangential_deflection_m"),
                                                  ("axial deflection", "axial_deflection_m")) if key in d]
    if "twist_rad" in d:
        rows.append(("twist", "twist_rad", "urad"))
    out = [f"  elastic ring ({d['samples']} samples of the {d['tier']} channel; per planet, at its mesh point):",
           *(f"    {what} [{unit}]: mean {f(d[key]['mean'])}  max |.| {f(d[key]['max_abs'])}  "
             f"peak-to-peak {f(d[key]['peak_to_peak'])}" for what, key, unit in rows)]
    bolts = d.get("bolts_out_of_plane")
    if bolts:
        def g(key):
            return "[" + ", ".join(format(b[key]["max_abs"], ".4g") for b in bolts) + "]"
        out.append(f"    per bolt out of plane (spring and damper): max |axial force| [N] {g('axial_force_N')}  "
                   f"max |tilting moment| [N m] {g('tilting_moment_Nm')}")
    return out


THREE_D_BODIES = ("carrier", "ring", "sun")


def summarize_three_d(log, instance: str, n: int, fields: set, tier: str, t_from_ns, t_to_ns, cut_ns: int) -> dict | None:
    """The 3-D gearbox FMU's outputs over the analysed window (None for a planar gearbox): per
    mesh and planet the mean axial mesh force, the mean tilting moment and the largest face-load
    factor K_Hbeta (the interval channel keeps each interval's maximum, runlog/intervals.py); per
    body (carrier, ring, sun, planet 1..N) the mean and the largest axial support force, the
    largest station A and B forces and the mean axial displacement.  The maxima other than K_Hbeta
    are those of the logged samples (low-passed in the default log)."""
    bodies = list(THREE_D_BODIES) + [f"planet[{i}]" for i in range(1, n + 1)]
    mesh_names = {w: _names(n, [m + "[{}]." + w for m in MESHES]) for w in ("axial_force", "tilting_moment",
                                                                           "face_load_factor")}
    body_names = {w: [f"{b}.{w}" for b in bodies] for w in ("axial_bearing_force", "bearing_a_force",
                                                             "bearing_b_force", "z")}
    want = [x for v in (*mesh_names.values(), *body_names.values()) for x in v]
    if not all(x in fields for x in want):
        return None
    acc = _sum_max_abs(log, instance, want, tier, t_from_ns, t_to_ns, cut_ns)
    if not acc[want[0]][2]:
        return None

    def mean(x):
        return acc[x][0] / acc[x][2]

    def per_mesh(what, f):
        names = mesh_names[what]
        return {m: [f(x) for x in names[j * n:(j + 1) * n]] for j, m in enumerate(MESHES)}

    return {
        "axial_mesh_force_mean_N": per_mesh("axial_force", mean),
        "tilting_moment_mean_Nm": per_mesh("tilting_moment", mean),
        "face_load_factor_max": per_mesh("face_load_factor", lambda x: acc[x][1]),
        "bodies": bodies,
        "axial_support_force_mean_N": [mean(x) for x in body_names["axial_bearing_force"]],
        "axial_support_force_max_N": [acc[x][1] for x in body_names["axial_bearing_force"]],
        "station_a_force_max_N": [acc[x][1] for x in body_names["bearing_a_force"]],
        "station_b_force_max_N": [acc[x][1] for x in body_names["bearing_b_force"]],
        "axial_displacement_mean_m": [mean(x) for x in body_names["z"]],
        "samples": acc[want[0]][2], "tier": tier,
    }


def model_section_lines(doc: dict) -> list[str]:
    """The sections of the gearbox's own model as text lines (`review summary`, `run`): the 3-D
    model's, the elastic ring's (elastic_ring_lines: planar, or 3-D with or without its out-of-plane
    modes), then a flexible housing's (housing_lines); [] for the planar rigid-ring model on the
    rigid housing."""
    d = doc.get("three_d")
    if not d:
        return elastic_ring_lines(doc) + housing_lines(doc)
    return three_d_lines(d) + elastic_ring_lines(doc) + housing_lines(doc)


def three_d_lines(d: dict) -> list[str]:
    """The summary's 3-D section (summarize_three_d) as text lines."""

    def f(values, spec):
        return "[" + ", ".join(format(v, spec) for v in values) + "]"

    bodies = ", ".join(d["bodies"])
    return [f"  3-D ({d['samples']} samples of the {d['tier']} channel; bodies {bodies}):",
            f"    axial support force [N]: mean {f(d['axial_support_force_mean_N'], '.1f')}  "
            f"max {f(d['axial_support_force_max_N'], '.1f')}",
            f"    station A / B force max [N]: {f(d['station_a_force_max_N'], '.1f')} / {f(d['station_b_force_max_N'], '.1f')}",
            f"    axial displacement mean [mm]: {f([1e3 * z for z in d['axial_displacement_mean_m']], '.4f')}",
            *(f"    {m}: axial force mean [N] {f(d['axial_mesh_force_mean_N'][m], '.1f')}  tilting moment mean [N.m] "
              f"{f(d['tilting_moment_mean_Nm'][m], '.2f')}  K_Hbeta max {f(d['face_load_factor_max'][m], '.4f')}"
              for m in MESHES)]


class _StepStats:
    """Streaming statistics of the highest-rate data: means, extremes without envelope, contact
    fractions, RMS accelerations, shaft work."""

    def __init__(self, n: int, causality: dict, fields: set):
        self.n, self.causality, self.fields = n, causality, fields
        z = np.zeros((2, n))
        self.samples, self.t_first, self.t_last = 0, None, None
        self.sum_force, self.sum_back = z.copy(), z.copy()
        self.f_hi, self.f_lo, self.b_hi, self.b_lo = z - np.inf, z + np.inf, z - np.inf, z + np.inf
        self.te_hi, self.te_lo = z - np.inf, z + np.inf
        self.tsc_hi, self.tsc_lo = -np.inf, np.inf
        self.bearing = np.full(n, -np.inf)
        self.codes = np.zeros(4, dtype=np.int64)
        self.carry = _Carry(2)
        self.acc_sq: dict = {}       # (member, kind) -> [sum of squares, count]
        self.work: dict = {}

    def update(self, t: np.ndarray, v: dict, mean_src: str) -> None:
        n = self.n
        if self.t_first is None:
            self.t_first = int(t[0])
        self.t_last = int(t[-1])
        self.samples += len(t)
        self.sum_force += _stack(v, mean_src, n).sum(axis=0)
        back = _stack(v, ".back_force", n)
        self.sum_back += back.sum(axis=0)
        self.b_hi, self.b_lo = np.maximum(self.b_hi, back.max(axis=0)), np.minimum(self.b_lo, back.min(axis=0))
        if "sun_planet[1].force" in v:
            f = _stack(v, ".force", n)
            self.f_hi, self.f_lo = np.maximum(self.f_hi, f.max(axis=0)), np.minimum(self.f_lo, f.min(axis=0))
        if "sun_planet[1].te" in v:
            te = _stack(v, ".te", n)
            self.te_hi, self.te_lo = np.maximum(self.te_hi, te.max(axis=0)), np.minimum(self.te_lo, te.min(axis=0))
        tsc = v["te_sun_to_carrier"]
        self.tsc_hi, self.tsc_lo = max(self.tsc_hi, float(tsc.max())), min(self.tsc_lo, float(tsc.min()))
        br = np.stack([np.hypot(v[f"planet[{i}].bearing_radial"], v[f"planet[{i}].bearing_tangential"])
                       for i in range(1, n + 1)], axis=1)
        self.bearing = np.maximum(self.bearing, br.max(axis=0))
        codes = _stack(v, ".contact", n).astype(np.int64)
        self.codes += np.bincount(np.clip(codes, 0, 3).ravel(), minlength=4)[:4]
        # differences and integrals across the block boundary: the carried samples first
        et, ev = self.carry.extend(t, {k: a for k, a in v.items() if k.endswith(_DIFFERENCED)})
        ts = et / 1e9
        new1 = slice(max(0, len(et) - len(t) - 1), None)       # one sample before the block
        t1 = ts[new1]
        dt = np.diff(t1)
        for m in MEMBERS:
            if f"{m}.speed" in ev and len(dt):
                self._acc(m, "angular_rad_s2", np.diff(ev[f"{m}.speed"][new1]) / dt)
            if f"{m}.x" in ev:
                self._acc(m, "translational_m_s2", np.hypot(_d2(ev[f"{m}.x"], ts), _d2(ev[f"{m}.y"], ts)))
            if f"{m}.torque" in ev and f"{m}.speed" in ev and len(dt):
                torque = ev[f"{m}.torque"][new1] if self.causality.get(m) == "torque" else -ev[f"{m}.torque"][new1]
                p = torque * ev[f"{m}.speed"][new1]
                self.work[m] = self.work.get(m, 0.0) + float(np.sum(0.5 * (p[1:] + p[:-1]) * dt))
        for i in range(1, n + 1):
            self._acc(f"planet{i}", "translational_m_s2",
                      np.hypot(_d2(ev[f"planet[{i}].zeta"], ts), _d2(ev[f"planet[{i}].eta"], ts)))

    def _acc(self, member, kind, x) -> None:
        acc = self.acc_sq.setdefault((member, kind), [0.0, 0])
        acc[0] += float(np.sum(np.square(x)))
        acc[1] += len(x)

    def _rms(self, member, kind) -> float:
        s, c = self.acc_sq.get((member, kind), (0.0, 0))
        return math.sqrt(s / c) if c else float("nan")

    @property
    def duration(self) -> float:
        return (self.t_last - self.t_first) / 1e9

    @property
    def mean_force(self) -> np.ndarray:
        return self.sum_force / self.samples

    @property
    def b_mean(self) -> np.ndarray:
        return self.sum_back / self.samples

    def contact(self) -> dict:
        total = int(self.codes.sum())
        return {"separation_fraction": float(self.codes[0] / total), "back_side_fraction": float(self.codes[2] / total),
                "wedging_fraction": float(self.codes[3] / total), "samples": total}

    def accelerations(self) -> dict:
        acc = {}
        for m in MEMBERS:
            entry = {}
            if f"{m}.speed" in self.fields and self.samples > 1:
                entry["angular_rad_s2"] = self._rms(m, "angular_rad_s2")
            if f"{m}.x" in self.fields and self.samples > 2:
                entry["translational_m_s2"] = self._rms(m, "translational_m_s2")
            acc[m] = entry
        acc["planet"] = {"translational_m_s2": [self._rms(f"planet{i}", "translational_m_s2")
                                                for i in range(1, self.n + 1)]}
        return acc

    def power(self) -> dict:
        work = dict(self.work)
        w_in = sum(w for w in work.values() if w > 0)
        w_out = sum(w for w in work.values() if w < 0)
        err = (w_in + w_out) / w_in if w_in > 0 else float("nan")
        duration = self.duration
        out = {"input_work_J": w_in, "output_work_J": w_out, "member_work_J": work,
               "mean_input_power_W": w_in / duration if duration > 0 else float("nan"),
               "power_balance_error": err,
               "note": "shaft work only: the FMU does not output its dissipated or stored energy"}
        if w_in <= 0:
            out["unavailable"] = "no shaft work into the gearbox in the window: no power balance"
        return out


class _Envelopes:
    """Streaming extremes of the per-step envelopes and the LSC from the FMU's per-cycle shares."""

    def __init__(self, n: int, z_s: int):
        z = np.zeros((2, n))
        self.z_s = z_s
        self.f_max, self.f_min, self.te_max, self.te_min = z - np.inf, z + np.inf, z - np.inf, z + np.inf
        self.b_max, self.b_min = z - np.inf, z + np.inf
        self.bearing = np.full(n, -np.inf)
        self.tsc_min, self.tsc_max = np.inf, -np.inf
        self.fmu_max = -np.inf
        self.has_fmu_max = False
        # the cycle index floor(+-clock): the direction of the mesh clock is known at the end
        self.cycles = {+1: CycleExtremes((2, n)), -1: CycleExtremes((2, n))}
        self.clock0 = self.clock1 = None
        self.samples = 0

    def update(self, t, v, env_force: bool, env_te: bool, more: dict | None = None) -> None:
        n = self.f_max.shape[1]
        more = more or {}
        if more.get("back"):
            self.b_max = np.maximum(self.b_max, _stack(v, ".back_force_max_step", n).max(axis=0))
            self.b_min = np.minimum(self.b_min, _stack(v, ".back_force_min_step", n).min(axis=0))
        if more.get("bearing"):
            self.bearing = np.maximum(self.bearing, np.stack(
                [v[f"planet[{i}].bearing_force_max_step"] for i in range(1, n + 1)], axis=1).max(axis=0))
        if more.get("tsc"):
            self.tsc_min = min(self.tsc_min, float(v["te_sun_to_carrier_min_step"].min()))
            self.tsc_max = max(self.tsc_max, float(v["te_sun_to_carrier_max_step"].max()))
        self.samples += len(t)
        if env_force:
            self.f_max = np.maximum(self.f_max, _stack(v, ".force_max_step", n).max(axis=0))
            self.f_min = np.minimum(self.f_min, _stack(v, ".force_min_step", n).min(axis=0))
        if env_te:
            self.te_max = np.maximum(self.te_max, _stack(v, ".te_max_step", n).max(axis=0))
            self.te_min = np.minimum(self.te_min, _stack(v, ".te_min_step", n).min(axis=0))
        if "lsc_cycle" in v:
            self.has_fmu_max = True
            self.fmu_max = max(self.fmu_max, float(np.max(v["lsc_cycle"])))
        clock = self.z_s * (v["sun.angle"] - v["carrier.angle"]) / (2 * math.pi)
        if self.clock0 is None:
            self.clock0 = float(clock[0])
        self.clock1 = float(clock[-1])
        dev = np.abs(_stack(v, ".lsc_cycle", n) - 1.0)
        for sign, acc in self.cycles.items():
            acc.update(np.floor(clock * sign).astype(np.int64), dev)

    def lsc(self, n: int) -> dict:
        direction = -1 if (self.clock1 is not None and self.clock1 < self.clock0) else +1
        worst, cycles = self.cycles[direction].result()
        doc = {"method": "the FMU's per-cycle shares <mesh>[i].lsc_cycle (at its internal rate), the largest "
                         "deviation from 1 inside complete mesh cycles",
               "fmu_lsc_cycle_max": self.fmu_max if self.has_fmu_max else None}
        if worst is None or not np.all(np.isfinite(worst)):
            # the overall LSC needs both meshes; a share of one mesh alone is not reported
            doc.update({"sun_planet": [math.nan] * n, "ring_planet": [math.nan] * n, "overall": math.nan,
                        "mesh_cycles": cycles, "unavailable": "no complete cycle"})
            return doc
        per = worst + 1.0
        doc.update({"sun_planet": per[0].tolist(), "ring_planet": per[1].tolist(), "overall": float(per.max()),
                    "mesh_cycles": cycles})
        return {k: doc[k] for k in ("sun_planet", "ring_planet", "overall", "mesh_cycles", "fmu_lsc_cycle_max",
                                    "method")}


def summarize(log: RunLog, t_from: float | None = None, t_to: float | None = None) -> dict:
    """Summary of every gearbox instance of a run log over [t_from, t_to] s (None: whole run).

    Top-level keys: the first gearbox's summary; with several gearboxes each is under
    ``instances``; ``run`` says which file, system and window; ``note`` is set for a truncated file."""
    boxes = log.gearboxes()
    if not boxes:
        seen = ", ".join(log.instances()) or "none"
        if log.note:   # a torn file: the gearbox's channel may simply lie past the cut
            raise GearboxError(f"{log.path}: not a finished MCAP file, cut off before any PlanetaryGearbox "
                               f"data (instances before the cut: {seen}); nothing of the gearbox to summarize")
        raise GearboxError(f"{log.path}: no PlanetaryGearbox instance in this log (instances: {seen})")
    a, b = window_ns(t_from, t_to)
    per = {name: summarize_gearbox(log, name, info, a, b) for name, info in boxes.items()}
    first = next(iter(per))
    out = dict(per[first])
    out["gearbox"] = first
    if len(per) > 1:
        out["instances"] = per
    system = log.metadata.get("system", {})
    out["run"] = {"file": str(log.path), "system": system.get("name"), "step_ns": _int(system.get("step_ns")),
                  "sample_period_ns": _int(system.get("sample_period_ns"))}
    if log.truncated:
        out["note"] = log.note
    if log.damage:
        out["damage"] = list(log.damage)
    return out


def _int(s):
    try:
        return int(s)
    except (TypeError, ValueError):
        return None


def summarize_file(path: str | Path, t_from: float | None = None, t_to: float | None = None) -> dict:
    """:func:`summarize` of the run log at ``path`` (seconds; None = from the start / to the end)."""
    # the window's types before the file is opened (window_ns checks the values, naming --from/--to)
    t_from = None if t_from is None else number_argument(t_from, "t_from")
    t_to = None if t_to is None else number_argument(t_to, "t_to")
    with RunLog(path) as log:
        return summarize(log, t_from, t_to)


class _ShapeLog:
    """A stand-in run log of synthetic samples (every-step data, no interval rules): what
    :func:`summary_shape` summarizes."""

    def __init__(self, variables: dict[str, list[str]], samples: int = 400, step_s: float = 1e-4):
        self.path = Path("<shape>")
        self.variables, self.samples, self.step_s = variables, samples, step_s
        self.time_span_ns = (0, int(round((samples - 1) * step_s * 1e9)))

    def default_tier(self, instance):
        return "step"

    def rules(self, instance):
        return {}

    def rate_hz(self, instance, tier=None):
        return 1.0 / self.step_s

    def fields(self, instance, tier=None):
        from types import SimpleNamespace
        return [SimpleNamespace(variable=v) for v in self.variables[instance]]

    def iter_instance(self, instance, t_from_ns=None, t_to_ns=None, variables=None, tier=None, block_samples=0):
        t = np.arange(self.samples) * self.step_s
        names = self.variables[instance] if variables is None else variables
        out = {name: np.ones(self.samples) for name in names}
        out["sun.angle"] = 2 * math.pi * 66.0 * t     # a few dozen complete mesh cycles at Z_s = 34
        out["carrier.angle"] = 2 * math.pi * 16.0 * t
        yield np.round(t * 1e9).astype(np.int64), {k: out[k] for k in names}


def summary_shape(gearboxes: dict[str, tuple[int, list[str]]]) -> dict:
    """The key structure (values meaningless) of :func:`summarize` for a log of these gearbox
    instances, ``{name: (planets, output names)}`` in log order: computed by the summary code
    itself on synthetic samples, so it has exactly the keys and list lengths a run's summary
    will have.  A sweep checks its metric paths against it before anything runs."""
    log = _ShapeLog({name: names for name, (_n, names) in gearboxes.items()})
    per = {name: summarize_gearbox(log, name, {"planets": n, "teeth": {"sun": 34},
                                               "kinematics": {"frequencies_hz": {"mesh": 1700.0}}})
           for name, (n, _names) in gearboxes.items()}
    if not per:
        return {}
    first = next(iter(per))
    out = dict(per[first])
    out["gearbox"] = first
    if len(per) > 1:
        out["instances"] = per
    out["run"] = {"file": None, "system": None, "step_ns": None, "sample_period_ns": None}
    return _without_reasons(out)


def _without_reasons(doc):
    """``doc`` without the "unavailable" reasons: they come with a missing figure, not always."""
    if isinstance(doc, dict):
        return {k: _without_reasons(v) for k, v in doc.items() if k != "unavailable"}
    return doc
