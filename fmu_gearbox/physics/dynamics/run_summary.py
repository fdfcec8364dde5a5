"""The `fmu-gearbox simulate` summary from the C model's run summary (csrc/model/gm_summary.c):
the same document as :meth:`.results.RunResult.summary`, in memory that does not grow with the run.

    sim = Simulator(gs, options, record=False)
    sim.start_summary(discard_s)          # samples at t >= discard_s enter
    sim.run(duration_s)
    doc = streaming_summary(sim)          # dict, as RunResult(sim, rows).summary()

RunResult reduces the recorded rows after the run and is the readable twin the tests hold this to
(tests/physics/test_run_summary.py).  The two differ by what they sample, not by what they
compute: the run summary folds in the integrators' own samples (each step's end, where a smooth
wave's damping forces are evaluated at Verlet's predicted velocity; the end of the run included)
where the rows hold each step's start at the true velocity; the mean is a plain sample mean in
both.  A stage whose mesh clock reverses counts a revisited cycle again (RunResult merges it).
"""

from __future__ import annotations

import math

import numpy as np

from . import housing_data
from . import layout as L
from .results import balance_error, balance_note


def _peak_share(values: dict, mesh: str) -> list[float]:
    return (values[f"lsc_dev_{mesh}"] + 1.0).tolist()


def _flank_stats(values: dict, group: str, samples: float) -> dict:
    lo, hi = values[f"f_min_{group}"], values[f"f_max_{group}"]
    return {"mean": (values[f"f_sum_{group}"] / samples).tolist(), "max": hi.tolist(),
            "peak_to_peak": (hi - lo).tolist()}


def streaming_summary(sim) -> dict:
    """The summary document of a Simulator whose run summary was started (Simulator.start_summary)."""
    from ...errors import SimulationError

    raw = sim.model.summary()
    if raw is None:
        raise SimulationError("no run summary: call Simulator.start_summary before advancing")
    n = sim.gearset.planets
    v = L.unpack_summary(raw, n)
    samples = v["samples"]
    if samples < 2:
        raise SimulationError(f"the run summary holds {samples:.0f} samples: advance the simulator past "
                              f"t = {v['from']:.6g} s (the transient left out) first")
    cycles_sun, cycles_ring = int(v["cycles_sun"]), int(v["cycles_ring"])
    analysed = v["t_last"] - v["t_first"]
    discard = v["from"]
    lsc_doc = {"sun_planet": _peak_share(v, "sun_planet") if cycles_sun else [math.nan] * n,
               "ring_planet": _peak_share(v, "ring_planet") if cycles_ring else [math.nan] * n}
    lsc_doc["overall"] = max(lsc_doc["sun_planet"] + lsc_doc["ring_planet"])
    lsc_doc["mesh_cycles"] = cycles_sun
    why = _lsc_unavailable(sim, v, cycles_sun, cycles_ring, analysed, discard)
    if why:
        lsc_doc.update({"sun_planet": [math.nan] * n, "ring_planet": [math.nan] * n, "overall": math.nan,
                        "unavailable": why})

    # power balance: shaft work + parametric work = dissipation + change of stored energy
    end_row = sim.last_row()
    o = L.row_offsets(n)
    energy_end = float(end_row[o["scalars"] + 3] + end_row[o["scalars"] + 4])   # kinetic + potential
    w_member = [v["w_member_carrier"], v["w_member_ring"], v["w_member_sun"]]
    w_in = float(sum(w for w in w_member if w > 0))
    d_e = energy_end - v["e_first"]
    power = {"input_work_J": w_in, "external_work_J": v["w_ext"], "dissipated_J": v["w_diss"],
             "parametric_work_J": v["w_param"], "stored_energy_change_J": d_e,
             **balance_error(w_in, float(v["w_ext"]), float(v["w_param"]), float(v["w_diss"]), float(d_e)),
             "member_work_J": dict(zip(L.CENTRAL, w_member))}
    err = power["power_balance_error"]
    note = balance_note(power)
    if note:   # the same rule and words as the rows' summary (results.RunResult.summary)
        power["unavailable" if power["power_balance_basis"] is None else "note"] = note

    bearing = {m: math.sqrt(max(v[f"bearing_sq_{m}"], 0.0)) for m in L.CENTRAL}
    bearing["planet"] = np.sqrt(np.maximum(v["bearing_sq_planet"], 0.0)).tolist()
    meshes = 2 * n * samples
    extra = {"three_d": _three_d_summary(raw[L.summary_width(n):], n, samples)} if sim.three_d_columns else {}
    if getattr(sim, "ring_columns", None):
        # in 3-D the ring's block follows the 3-D one (gm_internal.h gmr_summary_at)
        # (and the bolts' blocks, if any, follow it: gm_internal.h gmh_bolt_summary_at, gmo_bolt_summary_at)
        at = L.summary_width(n) + (3 * _rec3_width(n) if sim.three_d_columns else 0)
        extra["elastic_ring"] = _ring_summary(raw[at:at + 3 * sim.model.ring_outputs_per_planet * n], n, samples)
    if getattr(sim, "housing_columns", None):
        extra["housing"] = _housing_summary(sim, raw, v["samples"])
    if getattr(sim, "n_ring_bolts_out_of_plane", 0):
        extra["ring_bolts_out_of_plane"] = _ring_bolts_out_of_plane(sim, raw, v["samples"])
    return {**extra, "lsc": lsc_doc,
            "mesh_force_N": {m: _flank_stats(v, m, samples) for m in ("sun_planet", "ring_planet")},
            "back_side_force_N": {m: _flank_stats(v, f"{m}_back", samples) for m in ("sun_planet", "ring_planet")},
            "contact": {"separation_fraction": v["separation"] / meshes, "back_side_fraction": v["back_only"] / meshes,
                        "wedging_fraction": v["wedging"] / meshes, "samples": int(meshes)},
            "power_balance_error": err,
            "bearing_force_max_N": bearing,
            "transmission_error_m": {
                "sun_planet_peak_to_peak": (v["te_max_sun_planet"] - v["te_min_sun_planet"]).tolist(),
                "ring_planet_peak_to_peak": (v["te_max_ring_planet"] - v["te_min_ring_planet"]).tolist(),
                "sun_to_carrier_peak_to_peak": v["te_sc_max"] - v["te_sc_min"]},
            "power": power,
            "transient_discarded_s": discard,
            "duration_analysed_s": analysed}


def _housing_summary(sim, raw: np.ndarray, samples: float) -> dict:
    """The flexible housing's modes and its seats' motion at the end of the run (the run summary's
    bearing maxima of seated members are already against their seats: gm_summary.c).  Per-bolt
    seats: the ring's seat is the bolts' rigid equivalent (housing_data.HousingTimeModes.with_ring_bolts),
    each bolt's housing end and force at the end, and their extremes over the run: the C run summary's
    last block (gm_summary.c, folded as the kernel steps; ring_bolt_seats.SUMMARY_KEYS)."""
    modes = sim.housing_modes
    housing = sim.options.housing
    out = sim.outputs()
    seat = out["housing_seat_motion"]
    members = [m for m in housing_data.SEAT_ORDER if m in housing.seats or (m == "ring" and modes.n_ring_bolts)]
    doc = {"source": housing.source, "modes": modes.n_modes, "modes_left_out_no_seat_motion": modes.uncoupled,
           "frequencies_hz": modes.frequencies_hz.tolist(), "damping_ratio": sim.options.housing_damping_ratio,
           "seats": {m: list(v) for m, v in housing.seats.items()},
           "seat_motion_end": {m: {"x_m": float(seat[m][0]), "y_m": float(seat[m][1]), "theta_rad": float(seat[m][2])}
                               for m in members}}
    if modes.n_ring_bolts:
        h, f = out["housing_ring_bolt_motion"], out["housing_ring_bolt_force_N"]
        doc["ring_bolts"] = {
            "bolts": modes.n_ring_bolts, "ring_seat": "the bolts' stiffness-weighted rigid equivalent",
            "angles_deg": np.degrees(sim.ring_bolt_seats.angles_rad).tolist(),
            "radial_end_m": h[:, 0].tolist(), "tangential_end_m": h[:, 1].tolist(),
            "radial_force_end_N": f[:, 0].tolist(), "tangential_force_end_N": f[:, 1].tolist(),
            **_ring_bolt_extremes(raw, modes.n_ring_bolts, _oop_block_width(sim)),
            "samples": int(samples)}
    return doc


def _ring_bolts_out_of_plane(sim, raw: np.ndarray, samples: float) -> dict:
    """3-D bolts under the ring's out-of-plane modes: per bolt its axial deflection [m], twist [rad], axial
    force [N] and tilting moment [N m] (spring and damper) at the end, and their largest |value| over the
    samples at t >= the transient left out: the C run summary's last block (gm_summary.c, folded at each
    of its samples as the kernel steps -- the rest of the summary's samples, the run's end included;
    ring_bolt_oop.SUMMARY_KEYS)."""
    from .ring_bolt_oop import SUMMARY_KEYS, unpack_summary

    s = sim.n_ring_bolts_out_of_plane
    end = sim.ring_bolt_out_of_plane()
    block = unpack_summary(raw[len(raw) - len(SUMMARY_KEYS) * s:], s)
    return {"bolts": s, **{"end_" + k.removeprefix("ring_bolt_"): v.tolist() for k, v in end.items()},
            **{k: block[k].tolist() for k in SUMMARY_KEYS}, "samples": int(samples)}


def _oop_block_width(sim) -> int:
    """The out-of-plane bolts' block's values in the run summary (its last; 0 without them)."""
    from .ring_bolt_oop import SUMMARY_KEYS
    return len(SUMMARY_KEYS) * getattr(sim, "n_ring_bolts_out_of_plane", 0)


def _ring_bolt_extremes(raw: np.ndarray, n_bolts: int, after: int = 0) -> dict:
    """Each per-bolt seat's largest housing-end |radial|, |tangential|, total [m] and force (spring and
    damper) [N] over the samples: the C run summary's block of them (gm_internal.h GMH_BOLT_STATS blocks
    of S), the last but the ``after`` values of any out-of-plane bolts' block."""
    from .ring_bolt_seats import SUMMARY_KEYS, unpack_summary

    end = len(raw) - after
    block = unpack_summary(raw[end - len(SUMMARY_KEYS) * n_bolts:end], n_bolts)
    return {k: block[k].tolist() for k in SUMMARY_KEYS}


def _rec3_width(n: int) -> int:
    from .three_d import rec3_width
    return rec3_width(n)


def _three_d_summary(block, n: int, samples: float) -> dict:
    """The 3-D outputs' minimum, maximum and mean over the samples (gm_summary.c's 3-D block),
    each as a list per planet (mesh quantities) or per body (carrier, ring, sun, planets)."""
    from .three_d import body_names, rec3_width, unpack_rec3

    w = rec3_width(n)
    lo, hi, total = (unpack_rec3(block[i * w:(i + 1) * w], n) for i in range(3))
    out = {name: {"min": lo[name].tolist(), "max": hi[name].tolist(), "mean": (total[name] / samples).tolist()}
           for name in lo}
    out["bodies"] = body_names(n)
    return out


def _ring_summary(block, n: int, samples: float) -> dict:
    """The elastic ring's deflections at the planets' mesh points (gm_summary.c's ring block):
    minimum, maximum and mean over the samples, a list per planet [m]."""
    from .elastic_ring_data import unpack

    w = len(block) // 3   # 2 N, or 4 N with the out-of-plane modes
    lo, hi, total = (unpack(block[i * w:(i + 1) * w], n) for i in range(3))
    return {name.removeprefix("ring_"): {"min": lo[name].tolist(), "max": hi[name].tolist(),
                                         "mean": (total[name] / samples).tolist()} for name in lo}


def _lsc_unavailable(sim, v: dict, cycles_sun: int, cycles_ring: int, analysed: float, discard: float) -> str | None:
    """Why the LSC is not a number (RunResult.lsc_unavailable's messages), None when it is."""
    if cycles_sun and cycles_ring:
        return None
    period = sim.mesh_period_s
    clock = sim.gearset.teeth["sun"] * (sim.state[8] - sim.state[2]) / (2 * math.pi)
    if abs(math.floor(clock) - v["cycle_first"]) < 2:   # only the first and the running cycle
        return (f"no complete mesh cycle in the {analysed:.3g} s analysed after the {discard:.3g} s "
                f"transient discarded (mesh period {period:.3g} s): run at least {discard + 3 * period:.3g} s")
    return "no planet carries a mesh force in any complete mesh cycle (no load torque?)"
