"""PlanetaryGearbox FMU: a thin wrapper around physics.dynamics.Simulator.

One FMU per gear-set file (the number of planets fixes the variable set); the file travels inside
the FMU as ``resources/gearset.toml``.  Ports ``sun``, ``ring``, ``carrier`` follow the convention
of variables.py; exactly one port is ``fixed`` (it sets the kinematics of the initial state).
Tunable physics options are parameters named by their gear-set key (``mesh.sun_planet.backlash_um``)
and applied over the file at initialization; ``-1`` means "as in the file".
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from . import gearbox_io
from .slave import SafeSlave
from .variables import INPUT, INTEGER, OUTPUT, PARAMETER, PORT_CAUSALITIES, STRING, Var, port_variables, real

PORTS = ("carrier", "ring", "sun")  # the simulator's member order

# (gear-set key, unit, description, lower bound): applied over the file when not -1
TUNABLES = [
    ("mesh.sun_planet.backlash_um", "um", "sun-planet backlash (-1: as in the file, none = no back-side contact)", -1.0),
    ("mesh.ring_planet.backlash_um", "um", "ring-planet backlash (-1: as in the file)", -1.0),
    ("mesh.sun_planet.damping_ratio", "1", "sun-planet mesh damping ratio (-1: as in the file)", -1.0),
    ("mesh.ring_planet.damping_ratio", "1", "ring-planet mesh damping ratio (-1: as in the file)", -1.0),
    ("carrier.bearing_clearance_um", "um", "carrier bearing radial clearance (-1: as in the file)", -1.0),
    ("planet.bearing_clearance_um", "um", "planet bearing radial clearance (-1: as in the file)", -1.0),
    ("sun.bearing_clearance_um", "um", "sun bearing radial clearance (-1: as in the file)", -1.0),
    ("ring.bearing_clearance_um", "um", "ring bearing radial clearance (-1: as in the file)", -1.0),
    ("carrier.bearing_damping_ratio", "1", "carrier bearing damping ratio (-1: as in the file)", -1.0),
    ("planet.bearing_damping_ratio", "1", "planet bearing damping ratio (-1: as in the file)", -1.0),
    ("errors.eccentricity.sun_um", "um", "sun runout (-1: as in the file)", -1.0),
    ("errors.eccentricity.carrier_um", "um", "carrier pin-circle runout (-1: as in the file)", -1.0),
    ("errors.unbalance.sun_um", "um", "sun mass-centre offset (-1: as in the file)", -1.0),
]
STRING_TUNABLES = [
    ("mesh.sun_planet.model", "sun-planet stiffness model: constant, rectangular, trapezoidal, fourier, table ('' = as in the file)"),
    ("mesh.ring_planet.model", "ring-planet stiffness model ('' = as in the file)"),
]
PER_PLANET = [
    ("errors.planet_pin.tangential_um", "um", "pin position error along the carrier rotation"),
    ("errors.planet_pin.radial_um", "um", "pin position error outward"),
]
BASE_MOTION = [("gravity", "m/s2", "gravity vector"), ("angular_velocity", "rad/s", "housing angular velocity"),
               ("angular_acceleration", "rad/s2", "housing angular acceleration"),
               ("linear_acceleration", "m/s2", "linear acceleration of the housing origin")]


def gearset_text(resources: str | None) -> str:
    path = Path(resources or ".") / "gearset.toml"
    return path.read_text()


def planets_in(text: str) -> int:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    return int(tomllib.loads(text)["gearset"]["planets"])


class GearboxSlave(SafeSlave):
    description = "Planetary gear stage (fmu-gearbox): phased mesh stiffness, backlash, clearances, gravity, base motion"

    def declare(self) -> list[Var]:
        self.gearset_toml = gearset_text(self.resources)
        n = self.n_planets = planets_in(self.gearset_toml)
        out: list[Var] = []
        defaults = {"carrier": "torque", "ring": "fixed", "sun": "torque"}  # free-wheeling at nominal speed
        for port in PORTS:
            out += port_variables(port, port, PORT_CAUSALITIES, defaults[port])
        out += [
            Var("nominal.input_member", STRING, PARAMETER,
                "member driven at nominal.speed_rpm for the initial state (sun, ring or carrier)", start="sun"),
            real("nominal.speed_rpm", PARAMETER, "speed of the input member for the initial state and the "
                 "step size (mesh period)", "rpm", 1000.0),
            real("nominal.output_torque_Nm", PARAMETER, "load torque magnitude for the initial static "
                 "equilibrium", "N.m", 0.0, min=0.0),
            Var("nominal.fixed_member", STRING, PARAMETER,
                "a differential stage (no port fixed): the member the operating point is referred to "
                "('' = the fixed port)", start=""),
            real("nominal.frame_speed_rpm", PARAMETER, "a differential stage: speed of nominal.fixed_member "
                 "(nominal.speed_rpm is then the input's speed relative to it)", "rpm", 0.0),
            Var("steps_per_mesh", INTEGER, PARAMETER, "internal steps per mesh period (at least)", start=64,
                min=8, max=100000),
            Var("integrator", STRING, PARAMETER, "verlet or rk4", start="verlet"),
        ]
        out += [real(key, PARAMETER, desc, unit, -1.0, min=lo) for key, unit, desc, lo in TUNABLES]
        out += [Var(key, STRING, PARAMETER, desc, start="") for key, desc in STRING_TUNABLES]
        for key, unit, desc in PER_PLANET:
            out += [real(f"{key}[{i + 1}]", PARAMETER, f"{desc}, planet {i + 1}", unit, 0.0) for i in range(n)]
        for name, unit, desc in BASE_MOTION:
            out += [real(f"{name}_{c}", INPUT, f"{desc}, housing {c}", unit) for c in "xyz"]
        for m in PORTS:
            out += [real(f"{m}.x", OUTPUT, f"{m} centre displacement, carrier-frame x", "m"),
                    real(f"{m}.y", OUTPUT, f"{m} centre displacement, carrier-frame y", "m")]
        for i in range(1, n + 1):
            out += [real(f"planet[{i}].spin_angle", OUTPUT, f"planet {i} rotation relative to the carrier", "rad"),
                    real(f"planet[{i}].zeta", OUTPUT, f"planet {i} radial displacement", "m"),
                    real(f"planet[{i}].eta", OUTPUT, f"planet {i} tangential displacement", "m"),
                    real(f"planet[{i}].bearing_radial", OUTPUT, f"planet {i} bearing force on the pin, radial", "N"),
                    real(f"planet[{i}].bearing_tangential", OUTPUT, f"planet {i} bearing force on the pin, tangential", "N")]
            for mesh in ("sun_planet", "ring_planet"):
                out += [real(f"{mesh}[{i}].force", OUTPUT, f"{mesh} mesh {i}: loaded-flank force", "N"),
                        real(f"{mesh}[{i}].back_force", OUTPUT, f"{mesh} mesh {i}: other-flank force", "N"),
                        real(f"{mesh}[{i}].force_max_step", OUTPUT,
                             f"{mesh} mesh {i}: largest loaded-flank force within the last communication step", "N"),
                        real(f"{mesh}[{i}].lsc_cycle", OUTPUT,
                             f"{mesh} mesh {i}: load sharing coefficient of the last complete mesh cycle", "1"),
                        real(f"{mesh}[{i}].te", OUTPUT, f"{mesh} mesh {i}: transmission error (loaded-flank compression)", "m"),
                        Var(f"{mesh}[{i}].contact", INTEGER, OUTPUT,
                            f"{mesh} mesh {i}: 0 separated, 1 loaded flank, 2 other flank, 3 both (wedged)", start=1)]
        out += [real("lsc_cycle", OUTPUT, "largest load sharing coefficient of the last complete mesh cycle", "1", 1.0),
                real("te_sun_to_carrier", OUTPUT, "compound sun-to-carrier transmission error r_bs (theta_s - i theta_c)", "m"),
                real("mesh_frequency", OUTPUT, "mesh frequency at the nominal operating point", "Hz")]
        return out

    # -- initialization ---------------------------------------------------------------------------
    def _document(self) -> dict:
        from ..physics.params import read_toml_text, set_key
        doc = read_toml_text(self.gearset_toml, "resources/gearset.toml")
        for key, _unit, _desc, _lo in TUNABLES:
            value = self.values[key]
            if value != -1.0:
                set_key(doc, key.split("."), float(value), f"{key}: ")
        for key, _desc in STRING_TUNABLES:
            if self.values[key]:
                set_key(doc, key.split("."), self.values[key], f"{key}: ")
        for key, _unit, _desc in PER_PLANET:
            vals = [float(self.values[f"{key}[{i + 1}]"]) for i in range(self.n_planets)]
            if any(vals):
                set_key(doc, key.split("."), vals, f"{key}: ")
        return doc

    def setup(self) -> None:
        from ..physics.dynamics import ShaftBoundary, SimulationOptions, Simulator
        from ..physics.params import load_gearset

        problems = []
        kinds = {}
        for port in PORTS:
            c = self.values[f"{port}.causality"]
            if c not in PORT_CAUSALITIES:
                problems.append(f"{port}.causality: must be one of {', '.join(PORT_CAUSALITIES)}, got {c!r}")
            kinds[port] = c
        fixed = [p for p, c in kinds.items() if c == "fixed"]
        frame_member = self.values["nominal.fixed_member"]
        if frame_member:
            # a differential: no port is held; the operating point turns with frame_member
            if frame_member not in PORTS:
                problems.append(f"nominal.fixed_member: must be one of {', '.join(PORTS)} or '', got {frame_member!r}")
            elif fixed:
                problems.append(f"nominal.fixed_member: a differential stage has no fixed port, got "
                                f"{', '.join(p + '.causality' for p in fixed)} = 'fixed'")
            elif kinds[frame_member] != "speed":
                problems.append(f"{frame_member}.causality: the member the differential is referred to "
                                f"(nominal.fixed_member) must be in speed causality, got {kinds[frame_member]!r}")
            fixed = [frame_member]
        elif not problems and len(fixed) != 1:
            problems.append(f"sun.causality, ring.causality, carrier.causality: exactly one port must be 'fixed' "
                            f"(the member held by the housing), got {len(fixed)} (a differential stage: give "
                            f"nominal.fixed_member)")
        if problems:
            raise ParameterError(problems)
        gs = load_gearset(self._document())
        bounds = {}
        for port, c in kinds.items():
            k = self.values[f"{port}.coupling_stiffness"] or None
            # damping ratio from a given damping: leave to the derived ratio when 0
            kind = {"torque": "torque", "speed": "speed", "fixed": "held"}[c]
            bounds[port] = ShaftBoundary(kind, stiffness_Nm_per_rad=k)
        self.kinds = kinds
        options = SimulationOptions(input_member=self.values["nominal.input_member"],
                                    speed_rpm=float(self.values["nominal.speed_rpm"]),
                                    output_torque_Nm=float(self.values["nominal.output_torque_Nm"]),
                                    fixed_member=fixed[0], steps_per_mesh=int(self.values["steps_per_mesh"]),
                                    integrator=self.values["integrator"], boundaries=bounds,
                                    frame_speed_rpm=float(self.values["nominal.frame_speed_rpm"]) if frame_member else 0.0,
                                    reference_angles_rad={p: float(self.values[f"{p}.angle_in"])
                                                          for p, c in kinds.items() if c == "speed"})
        self.sim = Simulator(gs, options, record=False)
        for j, port in enumerate(PORTS):
            damping = self.values[f"{port}.coupling_damping"]
            if damping:
                from ..physics.dynamics import layout as L
                self.sim.data.C[j, L.C_CT] = float(damping)
        self.values["mesh_frequency"] = 1.0 / self.sim.mesh_period_s
        self._prepare_inputs()
        self._prepare_outputs()
        self.publish()

    # -- stepping ---------------------------------------------------------------------------------
    def _prepare_inputs(self) -> None:
        """(value name, index in U) of every input the kernel reads, and the speed ports' angles."""
        from ..physics.dynamics import layout as L
        pairs, angle_ports = [], []
        for j, port in enumerate(PORTS):
            kind = self.kinds[port]
            if kind == "torque":
                pairs.append((f"{port}.torque_in", L.U_TORQUE + j))
            elif kind == "speed":
                pairs.append((f"{port}.speed_in", L.U_SPEED + j))
                angle_ports.append((f"{port}.angle_in", 2 * self.sim.n_q + j))
        for name, base in (("gravity", L.U_GRAVITY), ("angular_velocity", L.U_OMEGA),
                           ("angular_acceleration", L.U_OMEGA_DOT), ("linear_acceleration", L.U_ACCEL)):
            pairs += [(f"{name}_{c}", base + i) for i, c in enumerate("xyz")]
        self._u_vrs = np.array([self.vr[name] for name, _ in pairs + angle_ports], dtype=np.int64)
        self._u_index = np.array([i for _, i in pairs], dtype=np.int64)
        self._angle_index = np.array([i for _, i in angle_ports], dtype=np.int64)
        self._n_u = len(pairs)
        self._U = self.sim.default_inputs.copy()
        for j, port in enumerate(PORTS):
            if self.kinds[port] == "fixed":
                self._U[L.U_SPEED + j] = 0.0

    def load_inputs(self) -> list[str]:
        if gearbox_io.load_inputs(self.bridge_reals, self._u_vrs, self._n_u, self._U, self._u_index,
                                  self.sim.state, self._angle_index):
            return []
        return [n for n in self.inputs if not math.isfinite(self.values[n])]

    def step(self, t: float, h: float) -> None:
        self.sim.advance(h, self._U, outputs=False)

    def _prepare_outputs(self) -> None:
        """Where every output comes from in the simulator's row: (names, indices, signs), so that
        publishing is one gather (the FMU's outputs are read after every step)."""
        from ..physics.dynamics import layout as L
        n = self.n_planets
        o = L.row_offsets(n)
        b_f, b_d, b_b, b_sh = o["forces"], o["deflections"], o["bearings"], o["scalars"]
        loaded_b = self.sim.data.info["loaded_flank"] == "B"
        names, idx, sgn = [], [], []

        def add(name, i, sign=1.0):
            names.append(name)
            idx.append(i)
            sgn.append(sign)

        for j, port in enumerate(PORTS):
            add(f"{port}.angle", o["q"] + 3 * j + 2)
            add(f"{port}.speed", o["v"] + 3 * j + 2)
            add(f"{port}.x", o["q"] + 3 * j)
            add(f"{port}.y", o["q"] + 3 * j + 1)
            if self.kinds[port] != "torque":
                add(f"{port}.torque", b_sh + j, -1.0)   # the coupling's torque on the connected body
        for i in range(n):
            k = o["q"] + L.planet_dof(i)
            add(f"planet[{i + 1}].zeta", k)
            add(f"planet[{i + 1}].eta", k + 1)
            add(f"planet[{i + 1}].spin_angle", k + 2)
            add(f"planet[{i + 1}].bearing_radial", b_b + i)
            add(f"planet[{i + 1}].bearing_tangential", b_b + n + i)
            for m, mesh in enumerate(("sun_planet", "ring_planet")):
                a, b = b_f + 2 * m * n + i, b_f + (2 * m + 1) * n + i
                add(f"{mesh}[{i + 1}].force", b if loaded_b else a)
                add(f"{mesh}[{i + 1}].back_force", a if loaded_b else b)
                da, db = b_d + 2 * m * n + i, b_d + (2 * m + 1) * n + i
                add(f"{mesh}[{i + 1}].te", db if loaded_b else da, -1.0 if loaded_b else 1.0)
        vr = self.vr
        self._pub_vrs, self._pub_idx = np.array([vr[k] for k in names]), np.array(idx)
        self._pub_sgn = np.array(sgn)
        torque_ports = [p for p in PORTS if self.kinds[p] == "torque"]
        self._echo_out = np.array([vr[p + ".torque"] for p in torque_ports], dtype=np.intp)   # applied torque, echoed
        self._echo_in = np.array([vr[p + ".torque_in"] for p in torque_ports], dtype=np.intp)
        meshes = [(mesh, i) for mesh in ("sun_planet", "ring_planet") for i in range(1, n + 1)]   # aux's order
        self._max_vrs = np.array([vr[f"{m}[{i}].force_max_step"] for m, i in meshes])
        self._lsc_vrs = np.array([vr[f"{m}[{i}].lsc_cycle"] for m, i in meshes])
        self._contact_vrs = np.array([vr[f"{m}[{i}].contact"] for m, i in meshes])
        self._lsc_all_vr, self._te_vr = vr["lsc_cycle"], vr["te_sun_to_carrier"]
        self._loaded_b = loaded_b
        P = self.sim.data.P
        # contact: compression of each flank > 0 (offsets < 0: the flank is absent)
        self._flank = []
        for m, (ia, ib) in enumerate(((L.P_BA_S, L.P_B_S), (L.P_BA_R, L.P_B_R))):
            self._flank.append((b_d + 2 * m * n, b_d + (2 * m + 1) * n, P[ia], P[ib]))
        z = self.sim.gearset.teeth
        self._te_ratio = 1.0 + z["ring"] / z["sun"]
        self._r_bs = self.sim.gearset.geometry.base_radius_m["sun"]
        # the same, as plain arrays for the compiled publish (gearbox_io's plan layouts)
        self._plan = (np.stack([self._pub_vrs, self._pub_idx], axis=1).astype(np.int64), self._pub_sgn.astype(float),
                      np.stack([self._echo_out, self._echo_in], axis=1).reshape(-1, 2).astype(np.int64),
                      np.stack([self._max_vrs, self._lsc_vrs, self._contact_vrs]).astype(np.int64),
                      np.array([n, float(loaded_b), self._lsc_all_vr, self._te_vr, self._r_bs, self._te_ratio]
                               + [float(x) for flank in self._flank for x in flank]))

    def publish(self) -> None:
        gearbox_io.publish(self.bridge_reals, self.bridge_integers, self.sim.last_row(), self.sim.aux, *self._plan)

    def publish_reference(self) -> None:
        """What publish computes, written out with numpy (the readable twin the compiled kernel
        is tested against): every output from the simulator's last row and its mesh-cycle
        bookkeeping (aux)."""
        row, a, n, R = self.sim.last_row(), self.sim.aux, self.n_planets, self.bridge_reals
        R[self._pub_vrs] = row[self._pub_idx] * self._pub_sgn
        R[self._echo_out] = R[self._echo_in]
        R[self._max_vrs] = a[1 + 4 * n:1 + 6 * n]
        # LSC of the last complete mesh cycle per mesh (physics.md 7); 1 until a cycle completed
        last = a[1 + 2 * n:1 + 4 * n].reshape(2, n)
        total = last.sum(axis=1, keepdims=True)
        lsc = np.ones((2, n))
        if a[1 + 6 * n] > 0.0:
            np.divide(n * last, total, out=lsc, where=total > 0.0)
        R[self._lsc_vrs] = lsc.ravel()
        R[self._lsc_all_vr] = np.abs(lsc - 1.0).max() + 1.0
        R[self._te_vr] = self._r_bs * (row[1 + 8] - self._te_ratio * row[1 + 2])
        contact = []
        for ia, ib, oa, ob in self._flank:
            on_a = (row[ia:ia + n] - oa > 0.0) & (oa >= 0)
            on_b = (-(row[ib:ib + n] + ob) > 0.0) & (ob >= 0)
            contact.append(on_b + 2 * on_a if self._loaded_b else on_a + 2 * on_b)
        self.bridge_integers[self._contact_vrs] = np.concatenate(contact)

    # -- state ------------------------------------------------------------------------------------
    def model_state(self):
        if not hasattr(self, "sim"):
            return None
        return {"state": self.sim.get_state().tolist(), "kinds": self.kinds}

    def restore_model_state(self, state) -> None:
        if state is None:
            return
        self.kinds = state["kinds"]
        self.sim.set_state(np.array(state["state"], dtype=float))
        self._prepare_inputs()
        self._prepare_outputs()
