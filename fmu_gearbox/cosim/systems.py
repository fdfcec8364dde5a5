"""The runnable systems of ``systems/``, built here as data (one source of truth).

``systems/<name>/`` holds the SSP files written from these descriptions (``write_ssd``); a test
checks that the files on disk still read back equal to them.  FMU sources are
``../../exports/<model>.fmu``, i.e. what ``make fmus`` builds.

helicopter_loop (seed 004).  Causality pairing, one coupling per shaft connection:

* motor ``shaft`` in *torque* causality -> gearbox ``sun`` in *speed* causality: the gearbox takes
  the motor's angle and speed, its sun-port coupling acts between the motor and the sun, and
  ``gearbox.sun.torque`` (the coupling's torque on the motor) is the motor's ``shaft.torque_in``;
* gearbox ``carrier`` in *torque* causality -> rotor ``shaft`` in *speed* causality: the rotor
  takes the carrier's angle and speed, its shaft coupling acts between the carrier and the rotor
  and ``rotor.shaft.torque`` (on the carrier) is ``gearbox.carrier.torque_in``;
* ring fixed (held to the housing by its coupling);
* the ManeuverKinematics outputs (a loop at 3 rad/s entered smoothly over 0.1 s, radius 10 m,
  vertical helicopter mounting)
  drive the gearbox's twelve base-motion inputs one to one.

Operating point: motor speed control at 4000 rpm on the sun; the helicopter rotor's profile
coefficient k0 = 2800 N m / omega_c^2 at the carrier speed 971.43 rpm gives Q = 2800 N m
(collective 0); the motor's envelope (1000 N m, 500 kW) covers the ~680 N m it must deliver.
Motor and rotor start at their steady speeds; the gearbox starts in its static equilibrium at
the nominal operating point (nominal.*).  The parameter sets also give the start values of the
shaft inputs (the connected body's speed, the steady torques) and pre-stretch the rotor's
coupling (initial_angle_rad = -2800 N m / k): a pythonfmu FMU computes its outputs at t = 0 in
exitInitializationMode from the inputs it has then, and the speed ports' coupling torques depend
on them, so without these start values the first communication step would carry a torque jolt.
The motor's PI integrator starts at the operating torque (``initial_torque_Nm``), so the drive
needs no build-up.
"""

from __future__ import annotations

import math

from .ssp import Component, Connection, SystemDescription

RPM = 2 * math.pi / 60
MOTOR_SPEED_RPM = 4000.0
CARRIER_SPEED_RPM = 971.43
ROTOR_TORQUE_NM = 2800.0
SUN_TORQUE_NM = ROTOR_TORQUE_NM * CARRIER_SPEED_RPM / MOTOR_SPEED_RPM   # lossless, for the start values
ROTOR_COUPLING_NM_PER_RAD = 1.0e5        # the Rotor FMU's default shaft coupling stiffness
MOTOR_KP, MOTOR_KI = 50.0, 2000.0        # speed controller: ~2 ms time constant on ~0.1 kg m^2
# Gauss-Seidel order: a component that takes an angle and speed (a speed port) must step before
# the component that produces them, so that it receives their values at the start of the step.
GAUSS_SEIDEL_ORDER = {"helicopter_loop": ["maneuver", "rotor", "gearbox", "motor"]}
BASE_MOTION = ("gravity", "angular_velocity", "angular_acceleration", "linear_acceleration")


# The presets of seeds 001 and 004 give one mesh stiffness value (printed or the ISO estimate);
# the seeds' claims are about the mesh-order excitation, so those systems run with the
# rectangular (contact-ratio) waveform, as `fmu-gearbox demo` and the benchmarks do.
MESH_ORDER_EXCITATION = {"mesh.sun_planet.model": "rectangular", "mesh.ring_planet.model": "rectangular"}


def exported(model: str) -> str:
    return f"../../exports/{model}.fmu"


def helicopter_loop() -> SystemDescription:
    w_motor = MOTOR_SPEED_RPM * RPM
    w_carrier = CARRIER_SPEED_RPM * RPM
    gearbox = {"sun.causality": "speed", "ring.causality": "fixed", "carrier.causality": "torque",
               "nominal.input_member": "sun", "nominal.speed_rpm": MOTOR_SPEED_RPM,
               "nominal.output_torque_Nm": ROTOR_TORQUE_NM, **MESH_ORDER_EXCITATION,
               "sun.speed_in": w_motor, "carrier.torque_in": -ROTOR_TORQUE_NM}
    carrier0 = gearbox_start_angles("peng2022-loop", gearbox)["carrier"]
    components = [
        Component("motor", exported("Motor"), {
            "shaft.causality": "torque", "control": "speed",
            "rated_torque_Nm": 1000.0, "rated_power_W": 500.0e3,
            "kp_Nms_per_rad": MOTOR_KP, "ki_Nm_per_rad": MOTOR_KI,
            "initial_speed_rad_s": w_motor, "speed_command": w_motor, "initial_torque_Nm": SUN_TORQUE_NM,
            "shaft.torque_in": -SUN_TORQUE_NM}),
        Component("gearbox", exported("PlanetaryGearbox_peng2022_loop"), gearbox),
        Component("rotor", exported("Rotor"), {
            "shaft.causality": "speed", "kind": "helicopter",
            "profile_coefficient_Nms2_per_rad2": ROTOR_TORQUE_NM / w_carrier ** 2,
            "initial_speed_rad_s": w_carrier,
            "initial_angle_rad": carrier0 - ROTOR_TORQUE_NM / ROTOR_COUPLING_NM_PER_RAD,
            "shaft.angle_in": carrier0, "shaft.speed_in": w_carrier}),
        Component("maneuver", exported("ManeuverKinematics"), {
            "kind": "loop", "rate_rad_s": 3.0, "radius_m": 10.0, "entry_s": 0.1, "mounting": "vertical"}),
    ]
    connections = [
        Connection("motor", "shaft.angle", "gearbox", "sun.angle_in"),
        Connection("motor", "shaft.speed", "gearbox", "sun.speed_in"),
        Connection("gearbox", "sun.torque", "motor", "shaft.torque_in"),
        Connection("gearbox", "carrier.angle", "rotor", "shaft.angle_in"),
        Connection("gearbox", "carrier.speed", "rotor", "shaft.speed_in"),
        Connection("rotor", "shaft.torque", "gearbox", "carrier.torque_in"),
    ]
    connections += [Connection("maneuver", f"{q}_{c}", "gearbox", f"{q}_{c}") for q in BASE_MOTION for c in "xyz"]
    return SystemDescription("helicopter_loop", components, connections, step_size_ns=100_000,
                             stop_time_ns=50_000_000)


# Coupling stiffness against the communication step H (docs/fmus.md, verified in
# tests/fmu/test_gearbox_fmu.py): the body on the torque side of a coupling sees the coupling
# torque held over a step, which is stable for omega_c H <= 0.5 with omega_c = sqrt(k / J) of that
# body.  The systems use a quarter of that bound, k = (0.125 / H)^2 J: couplings in series
# interact (measured: the two-stage helicopter_compound diverged within 6 ms at 0.25, and runs
# at 0.125 with a 0.7 % power balance over its second 25 ms).
COUPLING_OMEGA_H = 0.125


def member_inertia_kgm2(preset: str, member: str) -> float:
    """Rotational inertia of a gear-set member as a rigid body about the central axis: the
    carrier with its planets' masses at the carrier radius (their spin inertia left out)."""
    from ..physics.params import load_gearset

    gs = load_gearset(preset)
    m = gs.members[member]
    if member != "carrier":
        return m.inertia_kgm2
    return m.inertia_kgm2 + gs.planets * gs.members["planet"].mass_kg * gs.carrier_radius_m ** 2


def coupling_stiffness(torque_side_inertia_kgm2: float, step_s: float) -> float:
    """The stiffness [N m/rad] of a shaft coupling stable with the given step (see above)."""
    return (COUPLING_OMEGA_H / step_s) ** 2 * torque_side_inertia_kgm2


def _base_motion(source: str, target: str = "gearbox") -> list[Connection]:
    return [Connection(source, f"{q}_{c}", target, f"{q}_{c}") for q in BASE_MOTION for c in "xyz"]


def _shaft(driver: str, driver_port: str, driven: str, driven_port: str) -> list[Connection]:
    """``driver`` in torque causality feeds its angle and speed to ``driven``'s speed port, which
    returns its coupling torque: one coupling per shaft (the FMU port convention)."""
    return [Connection(driver, f"{driver_port}.angle", driven, f"{driven_port}.angle_in"),
            Connection(driver, f"{driver_port}.speed", driven, f"{driven_port}.speed_in"),
            Connection(driven, f"{driven_port}.torque", driver, f"{driver_port}.torque_in")]


def _speed_motor(speed: float, torque: float, inertia: float, bandwidth: float, rated_torque: float,
                 rated_power: float, **extra) -> Component:
    """A speed-controlled motor in torque causality; PI gains from a closed-loop bandwidth [rad/s]
    (kp = J w_b, ki = kp w_b / 4: two real poles near w_b / 2)."""
    kp = inertia * bandwidth
    return Component("motor", exported("Motor"), {
        "shaft.causality": "torque", "control": "speed", "inertia_kgm2": inertia,
        "rated_torque_Nm": rated_torque, "rated_power_W": rated_power,
        "kp_Nms_per_rad": kp, "ki_Nm_per_rad": kp * bandwidth / 4.0,
        "initial_speed_rad_s": speed, "speed_command": speed, "initial_torque_Nm": torque,
        "shaft.torque_in": -torque, **extra})


def _gearbox(input_port: str, output_port: str, speed_in: float, output_torque: float, **extra) -> dict:
    """Parameters of a gearbox driven at ``input_port`` (speed causality, at ``speed_in`` rad/s)
    with ``output_torque`` [N m] on ``output_port`` (torque causality); the ring is fixed unless
    it is one of them."""
    ports = {"sun": "fixed", "ring": "fixed", "carrier": "fixed"}
    ports.update({input_port: "speed", output_port: "torque"})
    return {**extra, **{f"{p}.causality": c for p, c in ports.items()},
            "nominal.input_member": input_port, "nominal.speed_rpm": speed_in / RPM,
            "nominal.output_torque_Nm": output_torque,
            f"{input_port}.speed_in": speed_in, f"{output_port}.torque_in": -output_torque}


def _load(kind: str, speed: float, torque: float, inertia: float, stiffness: float, start_angle: float,
          **extra) -> dict:
    """A driven Rotor (speed causality) turning at ``speed`` against ``torque``: its coupling
    (damping ratio 0.1) pre-stretched against the driving member's start angle."""
    coefficient = {"pump": "pump_coefficient_Nms2_per_rad2", "helicopter": "profile_coefficient_Nms2_per_rad2"}[kind]
    return {"shaft.causality": "speed", "kind": kind, "inertia_kgm2": inertia, coefficient: torque / speed ** 2,
            "shaft.coupling_stiffness": stiffness,
            "shaft.coupling_damping": 0.1 * 2 * math.sqrt(stiffness * inertia), **extra,
            "initial_speed_rad_s": speed, "initial_angle_rad": start_angle - torque / stiffness,
            "shaft.angle_in": start_angle, "shaft.speed_in": speed}


def nuclear_pump() -> SystemDescription:
    """seed 002 (HDBT450): vertical motor -> sun at 746 rpm (Table 2: 4476 deg/s); carrier ->
    pump impeller at 181.3 rpm; the pump's Q = k w^2 is set to the seed's carrier torque
    373,926 N m (7.1 MW); ring fixed, gearbox axis vertical (gravity along the axis)."""
    w_sun = 4476.0 / 360.0 * 2 * math.pi
    ratio = 1 + 109 / 35
    w_car, t_car = w_sun / ratio, 373_925.73
    t_sun = t_car / ratio
    k_pump, j_pump = 1.0e9, 2000.0           # pump shaft coupling [N m/rad], impeller + shaft [kg m^2]
    gearbox = _gearbox("sun", "carrier", w_sun, t_car)
    carrier0 = gearbox_start_angles("hdbt450", gearbox)["carrier"]
    components = [
        _speed_motor(w_sun, t_sun, inertia=500.0, bandwidth=60.0, rated_torque=1.5 * t_sun,
                     rated_power=10.0e6),
        Component("gearbox", exported("PlanetaryGearbox_hdbt450"), gearbox),
        Component("pump", exported("Rotor"), _load("pump", w_car, t_car, j_pump, k_pump, carrier0)),
        Component("maneuver", exported("ManeuverKinematics"), {"kind": "static", "tilt_deg": 0.0,
                                                               "mounting": "vertical"}),
    ]
    connections = (_shaft("motor", "shaft", "gearbox", "sun") + _shaft("gearbox", "carrier", "pump", "shaft")
                   + _base_motion("maneuver"))
    return SystemDescription("nuclear_pump", components, connections, step_size_ns=100_000, stop_time_ns=100_000_000)


def helicopter_compound(variant: str = "factorising") -> SystemDescription:
    """seed 001 (Romax): input bevel -> stage-1 sun (4 planets), stage-1 carrier -> stage-2 sun
    (8 planets), stage-2 carrier -> main rotor; rings fixed.  729 kW at the stage-1 sun speed
    41.25 Hz reconstructed from the seed's mesh frequencies (presets romax-*-stage*).
    ``variant``: 'factorising' (56/20/96) or 'non_factorising' (55/21/97)."""
    tag = {"factorising": "f", "non_factorising": "nf"}[variant]
    teeth = {"f": (56, 96), "nf": (55, 97)}[tag]
    ratio = 1 + teeth[1] / teeth[0]
    power = 729.0e3
    w1 = 41.249 * 2 * math.pi
    w2, w3 = w1 / ratio, w1 / ratio ** 2
    t1, t2, t3 = power / w1, power / w2, power / w3
    step = 50.0e-6
    j_motor, j_rotor = 0.5, 50.0
    preset = f"romax-{tag}-stage"
    k_rotor = coupling_stiffness(member_inertia_kgm2(preset + "2", "carrier"), step)
    stage1 = _gearbox("sun", "carrier", w1, t2, **MESH_ORDER_EXCITATION,
                      **{"sun.coupling_stiffness": coupling_stiffness(j_motor, step)})
    stage2 = _gearbox("sun", "carrier", w2, t3, **MESH_ORDER_EXCITATION, **{
        "sun.coupling_stiffness": coupling_stiffness(member_inertia_kgm2(preset + "1", "carrier"), step)})
    carrier0 = gearbox_start_angles(preset + "2", stage2)["carrier"]
    components = [
        _speed_motor(w1, t1, inertia=j_motor, bandwidth=300.0, rated_torque=2.0 * t1, rated_power=1.5e6),
        Component("stage1", exported(f"PlanetaryGearbox_romax_{tag}_stage1"), stage1),
        Component("stage2", exported(f"PlanetaryGearbox_romax_{tag}_stage2"), stage2),
        Component("rotor", exported("Rotor"), _load("helicopter", w3, t3, j_rotor, k_rotor, carrier0)),
    ]
    connections = (_shaft("motor", "shaft", "stage1", "sun") + _shaft("stage1", "carrier", "stage2", "sun")
                   + _shaft("stage2", "carrier", "rotor", "shaft"))
    return SystemDescription(f"helicopter_compound_{variant}", components, connections, step_size_ns=round(step * 1e9),
                             stop_time_ns=50_000_000)


def wind_turbine_gravity(variant: str = "pg_b") -> SystemDescription:
    """seed 000 (Guo, Keller, Parker): wind rotor -> carrier, sun -> generator (speed control:
    the converter holds the generator speed), ring fixed; horizontal gearbox axis (mounting
    'longitudinal', 5 deg shaft tilt), so gravity turns in the carrier frame at the carrier
    frequency.  ``variant``: 'pg_b' (16/26/68, 550 kW) or 'pg_a' (GRC 21/39/99, 750 kW).  Rated
    rotor speeds are not in the seed: 28 rpm (PG-B) and 22.1 rpm (GRC) are assumed."""
    preset, zs, zr, rpm, power, radius = {
        "pg_b": ("guo2014_pg_b", 16, 68, 28.0, 550.0e3, 30.0),
        "pg_a": ("guo2014_pg_a", 21, 99, 22.1, 750.0e3, 38.0)}[variant]
    ratio = 1 + zr / zs
    w_car = rpm * RPM
    w_sun = w_car * ratio
    t_car = power / w_car
    t_sun = t_car / ratio
    # wind speed for the rated power at Cp ~ 0.45 (the Cp curve: physics.machines.power_coefficient)
    wind = (power / (0.5 * 1.225 * math.pi * radius ** 2 * 0.45)) ** (1 / 3)
    step = 200.0e-6
    j_gen = 20.0
    k_gen = coupling_stiffness(member_inertia_kgm2(preset.replace("_", "-"), "sun"), step)
    gearbox = _gearbox("carrier", "sun", w_car, t_sun)
    sun0 = gearbox_start_angles(preset.replace("_", "-"), gearbox)["sun"]
    components = [
        Component("rotor", exported("Rotor"), {
            "shaft.causality": "torque", "kind": "wind_turbine", "inertia_kgm2": 5.0e5, "radius_m": radius,
            "initial_speed_rad_s": w_car, "wind_speed": wind, "shaft.torque_in": -t_car}),
        Component("gearbox", exported(f"PlanetaryGearbox_{preset}"), gearbox),
        Component("generator", exported("Motor"), {
            "shaft.causality": "speed", "control": "speed", "inertia_kgm2": j_gen,
            "rated_torque_Nm": 2.0 * t_sun, "rated_power_W": 2.0 * power,
            "kp_Nms_per_rad": j_gen * 100.0, "ki_Nm_per_rad": j_gen * 100.0 * 25.0,
            "shaft.coupling_stiffness": k_gen, "shaft.coupling_damping": 0.2 * 2 * math.sqrt(k_gen * j_gen),
            "initial_speed_rad_s": w_sun, "speed_command": w_sun, "initial_angle_rad": sun0 - t_sun / k_gen,
            "shaft.angle_in": sun0,
            "initial_torque_Nm": -t_sun,
            "shaft.speed_in": w_sun}),
        Component("maneuver", exported("ManeuverKinematics"), {"kind": "static", "tilt_deg": 5.0,
                                                               "mounting": "longitudinal"}),
    ]
    connections = (_shaft("rotor", "shaft", "gearbox", "carrier") + _shaft("gearbox", "sun", "generator", "shaft")
                   + _base_motion("maneuver"))
    return SystemDescription(f"wind_turbine_gravity_{variant}", components, connections, step_size_ns=round(step * 1e9),
                             stop_time_ns=1_000_000_000)


SYSTEMS = {
    "helicopter_loop": helicopter_loop,
    "nuclear_pump": nuclear_pump,
    "helicopter_compound_factorising": lambda: helicopter_compound("factorising"),
    "helicopter_compound_non_factorising": lambda: helicopter_compound("non_factorising"),
    "wind_turbine_gravity_pg_b": lambda: wind_turbine_gravity("pg_b"),
    "wind_turbine_gravity_pg_a": lambda: wind_turbine_gravity("pg_a"),
}


def gearbox_start_angles(preset: str, parameters: dict) -> dict[str, float]:
    """The port angles [rad] the PlanetaryGearbox FMU of ``preset`` reports at t = 0 with these
    parameters (its static equilibrium at the nominal operating point), computed by the FMU's
    own class in this process (no FMI call).  A neighbour's coupling is pre-stretched against
    these angles, so the run starts without a torque jolt."""
    import tempfile
    from pathlib import Path

    from ..fmu.gearbox import GearboxSlave
    from ..physics.params import resolve_source

    path, _label = resolve_source(preset)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "gearset.toml").write_text(path.read_text())
        slave = GearboxSlave(instance_name="start-angles", resources=tmp)
        for key, value in parameters.items():
            if key in slave.values:
                slave.values[key] = value
        slave.setup()
        by_name = {var.name: vr for vr, var in slave.vars.items()}
        return {port: float(slave.get_real([by_name[f"{port}.angle"]])[0]) for port in ("sun", "ring", "carrier")}


def write_all(root: str = "systems") -> None:
    """Write every system's SSP folder under ``root`` (the files a test compares with SYSTEMS)."""
    from .ssp import write_ssd

    for name, make in SYSTEMS.items():
        write_ssd(make(), f"{root}/{name}")


if __name__ == "__main__":
    write_all()
