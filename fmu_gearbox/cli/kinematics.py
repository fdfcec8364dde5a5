"""Speeds [rpm], frequencies [Hz], ideal torques [N m], power [W] and mesh phasing of one
operating point.  Torques are the external torques applied to each member (positive along the
positive speed direction), so the input member's torque times its speed is the power in.
The mesh phases gamma are fractions of a mesh cycle; each mesh harmonic up to order 2N is
classified as in-phase (rotational modes), sequential (translational) or counter-phase (planet).
"""

from __future__ import annotations

import math

from ..errors import ParameterError
from ..physics.kinematics import kinematics_report
from ..physics.params import load_gearset
from .common import add_gearset_argument, finite_float, nonnegative_float, print_json, print_table


def add_arguments(p) -> None:
    add_gearset_argument(p)
    p.add_argument("--input", choices=("sun", "ring", "carrier"), default="sun", help="driven member")
    p.add_argument("--speed-rpm", type=finite_float, required=True, help="input member speed [rpm]")
    p.add_argument("--fixed", choices=("ring", "carrier", "sun"), default=None,
                   help="member held to the housing [default: fixed_member of the file]")
    p.add_argument("--output-torque-Nm", type=nonnegative_float, default=0.0,
                   help="load torque magnitude on the output member [N m]")
    p.add_argument("--json", action="store_true", help="machine-readable output (exact documented keys)")


def _non_finite(value, path: str):
    """The first key path under ``value`` whose number is not finite (an overflow), or None."""
    if isinstance(value, dict):
        return next((p for k, v in value.items() if (p := _non_finite(v, f"{path}.{k}" if path else str(k)))), None)
    if isinstance(value, (list, tuple)):
        return next((p for i, v in enumerate(value) if (p := _non_finite(v, f"{path}[{i}]"))), None)
    if isinstance(value, float) and not math.isfinite(value):
        return path
    return None


def _refuse_overflow(rep: dict, args) -> None:
    """Finite inputs whose products overflow (1e300 rpm times 1e300 N m) are refused, not printed
    as inf kW or written as JSON null."""
    where = _non_finite(rep, "")
    if where is not None:
        raise ParameterError(f"--speed-rpm {args.speed_rpm:g} with --output-torque-Nm {args.output_torque_Nm:g}: "
                             f"{where} overflows (not a finite number): check the speed and the torque")


def run(args) -> int:
    gs = load_gearset(args.gearset)
    rep = kinematics_report(gs, args.input, args.speed_rpm, args.fixed, args.output_torque_Nm)
    _refuse_overflow(rep, args)
    if args.json:
        print_json(rep)
        return 0
    print(f"{gs.name}: input {args.input} at {args.speed_rpm:g} rpm, ratio {rep['ratio']:.6g}, "
          f"power {rep['power_W'] / 1e3:.6g} kW")
    print()
    print_table([(k, v) for k, v in rep["speeds_rpm"].items()], ("speed", "rpm"))
    print()
    print_table([(k, v) for k, v in rep["frequencies_hz"].items()], ("frequency", "Hz"))
    print()
    print_table([(k, v) for k, v in rep["torques_Nm"].items()], ("torque", "N m"))
    ph = rep["phasing"]
    print()
    print(f"phasing: {'factorising' if ph['factorising'] else 'non-factorising'}; "
          f"gamma_sn = {', '.join(f'{g:.4g}' for g in ph['sun_planet'])}; "
          f"gamma_rn = {', '.join(f'{g:.4g}' for g in ph['ring_planet'])}")
    print_table([(h["order"], h["class"], ", ".join(h["excites"])) for h in ph["harmonics"]],
                ("mesh order", "class", "excites"))
    return 0
