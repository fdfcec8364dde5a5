"""Shared helpers for the time-domain tests: presets with overrides, short runs."""

from __future__ import annotations

import copy

import numpy as np

from fmu_gearbox.physics.params import load_gearset, read_toml, resolve_source, set_key
from fmu_gearbox.physics.dynamics import SimulationOptions, Simulator


def preset_doc(name: str) -> dict:
    path, label = resolve_source(name)
    return read_toml(path, label)


def with_overrides(doc: dict, overrides: dict) -> dict:
    """Nested copy of doc with 'section.sub.key' -> value overrides applied."""
    out = copy.deepcopy(doc)
    for dotted, value in overrides.items():
        set_key(out, dotted.split("."), value)
    return out


def gearset(name: str = "peng2022-loop", **overrides):
    """A preset with overrides given as keyword 'section__key' (double underscore = dot)."""
    return load_gearset(with_overrides(preset_doc(name), {k.replace("__", "."): v for k, v in overrides.items()}))


def undamped(name: str = "peng2022-loop", **overrides):
    zero = {f"{m}__bearing_damping_ratio": 0.0 for m in ("sun", "ring", "carrier", "planet")}
    zero.update({f"{m}__torsional_damping_ratio": 0.0 for m in ("sun", "ring", "carrier")})
    zero.update({f"mesh__{m}__damping_ratio": 0.0 for m in ("sun_planet", "ring_planet")})
    zero.update(overrides)
    return gearset(name, **zero)


def run(gs, duration_mesh_periods: float = 60, record_every: int = 1, **options) -> Simulator:
    opts = dict(input_member="sun", speed_rpm=4000.0, output_torque_Nm=2800.0)
    opts.update(options)
    sim = Simulator(gs, SimulationOptions(**opts), record_every=record_every)
    sim.run(duration_mesh_periods * sim.mesh_period_s)
    return sim


def line_amplitude(t: np.ndarray, x: np.ndarray, f_hz: float) -> float:
    """Amplitude of the component of x(t) at f_hz (single-frequency DFT over whole periods)."""
    period = 1.0 / f_hz
    n_per = int((t[-1] - t[0]) / period)
    keep = t < t[0] + n_per * period
    tt, xx = t[keep], x[keep] - x[keep].mean()
    return float(2 * abs(np.mean(xx * np.exp(-2j * np.pi * f_hz * tt))))


def energy_record(rows: np.ndarray, scalars: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, E, W_ext, W_diss) of recorded rows: the time [s], the recorded energy E = kinetic +
    potential [J] and the trapezoidal integrals from the first row of the external and the dissipated
    power [J] (the record's scalars from column ``scalars``: KE, PE, P_EXT, P_DISS at +3 .. +6), so
    that E - E[0] - (W_ext - W_diss) is the balance's residual."""
    t = rows[:, 0]
    ke, pe, p_ext, p_diss = (rows[:, scalars + k] for k in (3, 4, 5, 6))
    integral = lambda p: np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])  # noqa: E731
    return t, ke + pe, integral(p_ext), integral(p_diss)


def balance_residual_J(power: dict) -> float:
    """The run summary's energy balance, unnormalised [J]: shaft (external) work + parametric
    work - dissipation - change of stored energy (its power_balance_error times its basis: the input
    work, or the largest flow where the input work is below 1e-3 of it; the summary's
    power_balance_residual_J)."""
    return (power["external_work_J"] + power["parametric_work_J"] - power["dissipated_J"]
            - power["stored_energy_change_J"])


def disturbance_residual(power: dict, disturbance_J: float, damped: bool) -> float:
    """The balance's residual as a share of the disturbance's energy, after checking that the run
    really moved that energy: dissipated a third of it when damped, else stored or released a third
    (a residual of a run that did nothing would prove nothing)."""
    if damped:
        assert power["dissipated_J"] > 0.3 * disturbance_J
    else:
        assert abs(power["stored_energy_change_J"]) > 0.3 * disturbance_J
    return abs(balance_residual_J(power)) / disturbance_J


def housing_disturbed_run(sim, periods: int = 3, nudge=None, seed: int = 1, scale: float = 2e-6):
    """(the run summary's power, the disturbance's energy [J]) of ``sim`` run ``periods`` mesh
    periods from its static start with its housing's modal coordinates displaced by a seeded normal
    draw of ``scale`` (``nudge(state)``: a further change of the state vector): the energy-balance
    tests of the flexible housing.  The disturbance's energy is the modes' strain energy,
    sum (omega_j delta_j)^2 / 2 (unit modal masses)."""
    ne, nq = sim.housing_modes.n_modes, sim.n_q
    delta = np.random.default_rng(seed).normal(size=ne) * scale
    state = sim.get_state()
    state[1 + nq - ne:1 + nq] += delta
    if nudge is not None:
        nudge(state)
    sim.set_state(state)
    sim.start_summary(0.0)
    sim.run(periods * sim.mesh_period_s)
    return sim.summary()["power"], 0.5 * float(np.sum((sim.housing_modes.omega_rad_s * delta) ** 2))


def ring_housing_disturbed_run(sim, ring_omega_rad_s, periods: int = 3, seed: int = 1, scale: float = 2e-6):
    """(the run summary's power, the disturbance's energy [J]) of ``sim`` -- the elastic ring on a
    flexible housing -- run ``periods`` mesh periods from its static start with the ring's and then
    the housing's modal coordinates displaced by one seeded normal draw of ``scale`` each (the C
    model's order: planar, ring, housing); the energy is both sets of modes' strain energy,
    sum (omega_j delta_j)^2 / 2, ``ring_omega_rad_s`` the ring's modes' (unit modal masses)."""
    cr, ch, nq = sim.ring_columns, sim.housing_columns, sim.n_q
    nr, nh = cr["v"] - cr["q"], ch["v"] - ch["q"]
    rng = np.random.default_rng(seed)
    d_ring, d_housing = rng.normal(size=nr) * scale, rng.normal(size=nh) * scale
    state = sim.get_state()
    state[1 + nq - nh - nr:1 + nq - nh] += d_ring
    state[1 + nq - nh:1 + nq] += d_housing
    sim.set_state(state)
    sim.start_summary(0.0)
    sim.run(periods * sim.mesh_period_s)
    disturbance = 0.5 * float(np.sum((np.asarray(ring_omega_rad_s) * d_ring) ** 2)
                              + np.sum((sim.housing_modes.omega_rad_s * d_housing) ** 2))
    return sim.summary()["power"], disturbance


def assert_ring_housing_free_vibration(gs, housing, min_modes: int) -> None:
    """Constant meshes, no damping, the sun at a crawl, a small random start of the housing's and the
    ring's modes and the gear set: the spectrum of the housing's, the ring's modal and the central
    members' coordinates peaks at physics/ring_housing.py's coupled frequencies (its own matrices:
    another code path than the kernel's), for the modes 3 % clear of every other below 8 kHz that
    the housing or the ring takes part in; at least ``min_modes`` of them."""
    from fmu_gearbox.physics.ring_housing import build_ring_housing_model, ring_housing_modes
    from .peaks import peak_frequencies

    modes = ring_housing_modes(build_ring_housing_model(gs, housing))
    every = sorted(m.frequency_hz for m in modes if m.frequency_hz > 1.0)
    shared = {round(m.frequency_hz, 6) for m in modes if m.housing_share > 0.02 or m.ring_share > 0.02}
    keep = [f for f in every if f < 8000.0 and round(f, 6) in shared
            and all(abs(f - g) > 0.03 * f for g in every if g != f)]
    assert len(keep) >= min_modes
    sim = Simulator(gs, SimulationOptions(speed_rpm=0.01, output_torque_Nm=100.0, integrator="rk4",
                                          max_omega_h=0.5, housing=housing, housing_damping_ratio=0.0,
                                          ring_damping_ratio=0.0))
    cr, ch, nq = sim.ring_columns, sim.housing_columns, sim.n_q
    rng = np.random.default_rng(5)
    state = sim.get_state()
    n_extra = (cr["v"] - cr["q"]) + (ch["v"] - ch["q"])
    # small: the flanks must stay in contact (the static mesh deflection is ~1 µm; 1e-6 on the ring's
    # modal coordinates separated them and moved the peaks by 1 %)
    state[1 + nq - n_extra:1 + nq] += rng.normal(size=n_extra) * 1e-7
    state[1:1 + nq - n_extra] += rng.normal(size=nq - n_extra) * 1e-8
    sim.set_state(state)
    duration = 0.2
    sim.run(duration, chunk_s=duration / 50)
    rows = sim.rows()
    t = rows[:, 0]
    x = np.concatenate([rows[:, ch["q"]:ch["v"]], rows[:, cr["q"]:cr["v"]], rows[:, 1:10]], axis=1)
    x = (x - x.mean(axis=0)) / np.maximum(x.std(axis=0), 1e-30)
    power = (np.abs(np.fft.rfft(x * np.hanning(len(t))[:, None], axis=0)) ** 2).sum(axis=1)
    df = 1.0 / ((t[-1] - t[0]) / (len(t) - 1)) / len(t)
    found = peak_frequencies(power, df, keep)
    # a peak's place is good to a fraction of a bin; measured within 1e-4, but 6.6 kHz on bolts at
    # -2.9e-4, as the ring on fixed bolts without the housing has it against elastic_ring_modes
    # (-3.2e-4: test_elastic_ring_dynamics allows 5e-4)
    np.testing.assert_allclose(found, keep, rtol=5e-4, atol=0.1 * df)
