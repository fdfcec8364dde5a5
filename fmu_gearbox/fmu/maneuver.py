"""ManeuverKinematics FMU: base-motion signals of the gearbox housing, a thin wrapper around
:mod:`fmu_gearbox.physics.maneuver` (``make_maneuver``, ``base_motion``, ``attitude``).

Parameters select the maneuver ``kind`` (static, hover, loop, pullup, turn, platform) and its
parameters under their physics names (``rate_rad_s``, ``radius_m``, ...); seed 004's offset of
the housing from the CG is ``offset.l1``, ``offset.l2``, ``offset.l3`` (body axes); a platform
takes up to three ``oscillation[i]`` (axis roll/pitch/yaw, '' = unused).  Parameters of other
kinds are ignored.  ``mounting``: '' = the kind's default, a name (vertical, vertical_up,
vertical_down, longitudinal, lateral) or ``custom`` with ``mounting.axis_*`` (and optionally
``mounting.y_reference_*``, all 0 = automatic).

Outputs at the FMU's time, in housing axes: ``gravity_*``, ``angular_velocity_*``,
``angular_acceleration_*``, ``linear_acceleration_*`` (the names of the gearbox FMU's base-motion
inputs, so they connect one to one), ``specific_force_*`` (an accelerometer at the housing
origin), and the body attitude as ZYX Euler angles ``roll``, ``pitch``, ``yaw`` (earth NED; the
Euler angles are singular at pitch = +-90 deg, e.g. twice per loop: use them for display).
The outputs are pure functions of time; the state is the time.
"""

from __future__ import annotations

import math
from dataclasses import fields

from ..physics import maneuver as mv
from .slave import SafeSlave
from .variables import OUTPUT, PARAMETER, STRING, Var, real

CLASSES = {cls.kind: cls for cls in (mv.StaticManeuver, mv.HoverManeuver, mv.LoopManeuver, mv.PullUpManeuver,
                                     mv.TurnManeuver, mv.PlatformManeuver)}
KINDS = tuple(CLASSES)
OSCILLATIONS = 3
SIGNALS = (("gravity", "m/s2", "gravitational acceleration"), ("angular_velocity", "rad/s", "angular velocity"),
           ("angular_acceleration", "rad/s2", "angular acceleration"),
           ("linear_acceleration", "m/s2", "inertial acceleration of the housing origin"),
           ("specific_force", "m/s2", "specific force at the housing origin (linear acceleration - gravity)"))

# (name, unit, description, start, min): parameters that map one to one onto maneuver fields
SCALARS = [
    ("gravity_m_s2", "m/s2", "magnitude of gravity", mv.STANDARD_GRAVITY_M_S2, 0.0),
    ("tilt_deg", "deg", "static, platform: rotor shaft tilt, nose up", 5.0, -90.0),
    ("forward_acceleration_m_s2", "m/s2", "hover: constant forward acceleration", 0.0, None),
    ("rate_rad_s", "rad/s", "loop: pitch rate of the loop (seed 004 LAV)", 3.0, 0.0),
    ("rate_dot_rad_s2", "rad/s2", "loop: loop angular acceleration after the start", 0.0, None),
    ("radius_m", "m", "loop: loop radius (seed 004 LR)", 10.0, 0.0),
    ("start_s", "s", "loop, pullup: time the pitch rate starts to ramp in", 0.0, None),
    ("entry_s", "s", "loop, pullup: duration of the smooth entry (0 = abrupt)", 1.0, 0.0),
    ("load_factor", "1", "pullup: load factor at the level-flight point", 3.0, 1.0),
    ("speed_m_s", "m/s", "pullup, turn: airspeed", 100.0, 0.0),
    ("bank_deg", "deg", "turn: bank angle, positive right", 30.0, -90.0),
    ("height_m", "m", "platform: height of the housing origin above the rotation centre", 0.0, None),
]


def _euler_zyx(r) -> tuple[float, float, float]:
    """(roll, pitch, yaw) [rad] of a body-to-earth matrix R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


class ManeuverSlave(SafeSlave):
    description = "Maneuver kinematics (fmu-gearbox): gravity and housing motion of a maneuver, housing axes"
    default_step_s = 1e-3

    def declare(self) -> list[Var]:
        out = [Var("kind", STRING, PARAMETER, f"maneuver kind, one of {', '.join(KINDS)}", start="hover"),
               Var("mounting", STRING, PARAMETER,
                   "gearbox axis in the body: '' = the kind's default, vertical, vertical_up, vertical_down, "
                   "longitudinal, lateral, or custom (mounting.axis_*)", start="")]
        out += [real(f"mounting.axis_{c}", PARAMETER, f"custom mounting: gearbox axis in body axes, {c}", "1", s)
                for c, s in zip("xyz", (0.0, 0.0, -1.0))]
        out += [real(f"mounting.y_reference_{c}", PARAMETER,
                     f"custom mounting: direction that fixes housing y, body axes, {c} (all 0 = automatic)", "1")
                for c in "xyz"]
        out += [real(name, PARAMETER, desc, unit, start, min=lo) for name, unit, desc, start, lo in SCALARS]
        out += [real(f"offset.l{i}", PARAMETER, f"loop, pullup, turn: housing origin relative to the CG, body "
                     f"{'xyz'[i - 1]} (seed 004 l{i})", "m") for i in (1, 2, 3)]
        for i in range(1, OSCILLATIONS + 1):
            out += [Var(f"oscillation[{i}].axis", STRING, PARAMETER,
                        f"platform: oscillation {i} axis, roll, pitch or yaw ('' = unused)", start=""),
                    real(f"oscillation[{i}].amplitude_deg", PARAMETER, f"platform: oscillation {i} amplitude",
                         "deg", 0.0, min=0.0),
                    real(f"oscillation[{i}].period_s", PARAMETER, f"platform: oscillation {i} period", "s", 10.0,
                         min=0.0),
                    real(f"oscillation[{i}].phase_deg", PARAMETER, f"platform: oscillation {i} phase", "deg", 0.0)]
        for name, unit, desc in SIGNALS:
            out += [real(f"{name}_{c}", OUTPUT, f"{desc}, housing {c}", unit) for c in "xyz"]
        out += [real(name, OUTPUT, f"body attitude, ZYX Euler {name} (earth NED)", "rad")
                for name in ("roll", "pitch", "yaw")]
        return out

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.time = float(start_time)

    # -- initialization ---------------------------------------------------------------------------
    def _parameters(self, kind: str) -> dict:
        v = self.values
        cls = CLASSES[kind]
        params = {}
        for f in fields(cls):
            if not f.init:
                continue
            if f.name == "offset_m":
                params[f.name] = tuple(float(v[f"offset.l{i}"]) for i in (1, 2, 3))
            elif f.name == "oscillations":
                params[f.name] = tuple(
                    {"axis": v[f"oscillation[{i}].axis"], "amplitude_deg": v[f"oscillation[{i}].amplitude_deg"],
                     "period_s": v[f"oscillation[{i}].period_s"], "phase_deg": v[f"oscillation[{i}].phase_deg"]}
                    for i in range(1, OSCILLATIONS + 1) if v[f"oscillation[{i}].axis"])
            elif f.name == "mounting":
                spec = v["mounting"]
                if spec == "custom":
                    ref = tuple(float(v[f"mounting.y_reference_{c}"]) for c in "xyz")
                    params[f.name] = mv.Mounting(tuple(float(v[f"mounting.axis_{c}"]) for c in "xyz"),
                                                 ref if any(ref) else None)
                elif spec:
                    params[f.name] = spec
            else:
                params[f.name] = v[f.name]
        return params

    def setup(self) -> None:
        kind = self.values["kind"]
        if kind not in CLASSES:
            mv.make_maneuver(kind)          # raises: unknown kind, with the expected ones
        self.maneuver = mv.make_maneuver(kind, **self._parameters(kind))
        self._write_outputs = self.output_writer([f"{name}_{c}" for name, _u, _d in SIGNALS for c in "xyz"]
                                                 + ["roll", "pitch", "yaw"])
        if not hasattr(self, "time"):
            self.time = 0.0
        self.publish()

    # -- stepping ---------------------------------------------------------------------------------
    def step(self, t: float, h: float) -> None:
        self.time = t + h

    def publish(self) -> None:
        bm = mv.base_motion(self.maneuver, self.time)
        values = [float(x) for name, _u, _d in SIGNALS for x in getattr(bm, name)]
        self._write_outputs(values + list(_euler_zyx(mv.attitude(self.maneuver, self.time))))

    # -- state ------------------------------------------------------------------------------------
    def model_state(self):
        return {"time": self.time} if hasattr(self, "maneuver") else None

    def restore_model_state(self, state) -> None:
        if state is not None:
            self.time = float(state["time"])
