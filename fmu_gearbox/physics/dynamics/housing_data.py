"""The flexible housing's data for the C kernel (docs/housing.md, "Time domain").

A housing super-element (``physics/superelement.py``: its own mass and stiffness matrices and the
seats of the central members' bearings) is linear, so the kernel takes it in its own free modes
(mass-normalised eigenvectors of K φ = ω² M φ: one coordinate of unit modal mass per mode, after
the planar 3 (N + 3) and an elastic ring's modes; docs/elastic-ring.md "On a flexible housing").  Per mode the ``housing.modes`` line of the gear-set text carries

    omega [rad/s], 2 zeta omega [1/s], then the seat rows x, y, θ of the carrier, the ring, the sun

(the mode's seat motion per unit coordinate, housing axes; 0 where a member has no seat in that
direction, whose bearing then keeps the rigid housing).  The kernel never sees the file.

Seats of six directions (``seat_dofs`` (k, 6), docs/housing.md "Seats of six directions") under the
3-D model add ``housing.modes_3d`` (per mode the seat rows z, tilt_x, tilt_y of the carrier, the ring,
the sun, in ``housing.modes``' order) and ``housing.support_3d`` (per member its housing supports'
block of the 3-D remainder over z, theta_1, theta_2: K then C, 3 x 3 each; :func:`seat_supports_3d`),
which the kernel applies relative to the seat (the elastic ring's on bolts: the bolts' rigid-ring
equivalent, whose cross terms with the out-of-plane modes gm_housing.h gmh_ring_bolts_seat3 adds).
A mode that moves only a seat's z or tilts is kept
(the planar run then carries it uncoupled, exactly: its text has no ``housing.modes_3d``).

Per-bolt seats (``SuperElement.ring_bolts``: each of an elastic ring's S bolts on a housing point of
its own, docs/elastic-ring.md "On a flexible housing") add ``housing.ring_bolts``: per mode, per bolt
its housing end's radial and tangential motion per unit coordinate (h_r, h_t [m], at the bolt's
angle).  The ring's seat rows in ``housing.modes`` are then the bolts' rigid equivalent
s̄ = A⁻¹ Σ_b T_bᵀ k h_b (A = Σ_b T_bᵀ k T_b, T_b the rigid seat's map to bolt b: the least-squares
rigid motion of the bolts' housing ends, weighted by the bolts' stiffness k = diag(k_r, k_t)),
against which the ring's lumped support (the bolts' rigid equivalent) and its dampers act; the
kernel adds the rest of the bolts' energy (gm_housing.h gmh_ring_bolt_seats).

* A housing with a rigid-body mode (K singular: nothing holds it to its frame) is refused: the seats
  would drift with the bearings' loads.  Clamp its edge or add its mounts' stiffness.
* A mode that does not move any seat never couples to the gear set: left out (exact).
* ``cutoff_hz`` leaves out the modes above it (modal truncation: their static compliance at the
  seats is lost; None keeps every mode, the default).

Modal damping: one ratio for every housing mode, ``SimulationOptions.housing_damping_ratio``
(default 0.02: bolted and welded steel structures are quoted at 1-3 % of critical).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from ...errors import ParameterError
from ..gearset import GearSet
from .text_lines import float_line as _line

DEFAULT_DAMPING_RATIO = 0.02
MAX_MODES = 256                  # gm_model.h GMH_MAX_MODES
SEAT_ORDER = ("carrier", "ring", "sun")   # the kernel's member order (GM_CARRIER, GM_RING, GM_SUN)
RIGID_BODY_TOLERANCE = 1e-9      # an eigenvalue below this share of the largest is a rigid-body mode
UNCOUPLED_TOLERANCE = 1e-12      # a mode whose seat rows are below this share of the largest is left out
MAX_BOLT_VALUES = 32768          # gm_model.h GMH_MAX_BOLT_VALUES: modes x 2 x bolts in housing.ring_bolts


@dataclass(frozen=True)
class HousingTimeModes:
    """The housing's modes the kernel integrates: omega [rad/s] (k,), seat rows (k, 9) [m, m, rad
    per unit coordinate: x, y, θ of carrier, ring, sun, housing axes], their indices in the full
    eigen-solution (ascending frequency) and how many modes were left out for moving no seat."""

    omega_rad_s: np.ndarray
    seat_rows: np.ndarray
    kept: np.ndarray
    uncoupled: int
    # (k, 9): z [m], tilt_x, tilt_y [rad] per unit coordinate of carrier, ring, sun (seats of six
    # directions); None for seats of three
    seat_rows_out_of_plane: np.ndarray | None = None
    # (k, S, 2): per-bolt seats' x [m], y [m] per unit coordinate (housing axes); None without them
    bolt_rows: np.ndarray | None = None
    # (k, S, 2): each bolt's housing end radial, tangential [m] per unit coordinate at its angle, set
    # with the ring's seat rows' rigid equivalent by with_ring_bolts (the run's modes: run_modes)
    bolt_rows_rt: np.ndarray | None = None

    @property
    def n_modes(self) -> int:
        return len(self.omega_rad_s)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2.0 * math.pi)

    def seat_motion(self, eta: np.ndarray) -> dict:
        """Each member's seat motion (..., 3: x [m], y [m], θ [rad], housing axes) from the modal
        coordinates (..., k)."""
        s = np.asarray(eta) @ self.seat_rows
        return {m: s[..., 3 * b:3 * b + 3] for b, m in enumerate(SEAT_ORDER)}

    @property
    def n_ring_bolts(self) -> int:
        """S of the per-bolt seats (0: none)."""
        return 0 if self.bolt_rows is None else self.bolt_rows.shape[1]

    def with_ring_bolts(self, bolts: "RingBolts") -> "HousingTimeModes":
        """The modes as the kernel runs them on per-bolt seats: the ring's seat rows (zero in the file:
        it has no ring seat) replaced by the bolts' rigid equivalent s̄ (RingBolts.rigid_equivalent,
        what the ring's lumped support and dampers act against), and each bolt's radial and
        tangential rows (bolt_rows_rt).  Unchanged without per-bolt seats."""
        if self.bolt_rows is None:
            return self
        ht = bolts.radial_tangential(self.bolt_rows)
        rows = self.seat_rows.copy()
        rows[:, 3:6] = bolts.rigid_equivalent(ht)
        return replace(self, seat_rows=rows, bolt_rows_rt=ht)

    def bolt_motion(self, eta: np.ndarray) -> np.ndarray:
        """Each bolt's housing end (..., S, 2: radial, tangential [m] at the bolt's angle) from the modal
        coordinates (..., k); the modes must be with_ring_bolts'."""
        if self.bolt_rows_rt is None:
            raise ValueError("bolt_motion: no per-bolt seats' rows (HousingTimeModes.with_ring_bolts)")
        eta = np.asarray(eta)
        k, s = self.bolt_rows_rt.shape[:2]
        return (eta @ self.bolt_rows_rt.reshape(k, 2 * s)).reshape(eta.shape[:-1] + (s, 2))


def time_modes(housing, cutoff_hz: float | None = None) -> HousingTimeModes:
    """The free modes of ``housing`` (a superelement.SuperElement) the kernel needs (see module)."""
    from ..superelement import SuperElement

    if not isinstance(housing, SuperElement):
        raise ParameterError(f"housing: must be a SuperElement (fg.load_superelement(path) reads one), got "
                             f"{type(housing).__name__}")
    K = 0.5 * (housing.stiffness + housing.stiffness.T)
    M = 0.5 * (housing.mass + housing.mass.T)
    w2, phi = scipy.linalg.eigh(K, M)
    top = max(float(np.max(np.abs(w2))), 1e-300)
    if w2[0] <= RIGID_BODY_TOLERANCE * top:
        free = int(np.sum(w2 <= RIGID_BODY_TOLERANCE * top))
        raise ParameterError(f"{housing.source}: stiffness: the housing has {free} rigid-body mode(s) (nothing holds "
                             f"it to its frame: smallest eigenvalue {w2[0]:.3e} against {top:.3e}); the time-domain "
                             f"model needs a housing held to its frame (clamp its outer edge or add its mounts' "
                             f"stiffness in the file)")
    rows = np.zeros((len(w2), 9))
    for member, dofs in housing.seats.items():
        b = SEAT_ORDER.index(member)
        for axis, i in enumerate(dofs):
            if i != -1:
                rows[:, 3 * b + axis] = phi[i, :]
    rows3 = None
    if housing.seats_out_of_plane:
        rows3 = np.zeros((len(w2), 9))
        for member, dofs in housing.seats_out_of_plane.items():
            b = SEAT_ORDER.index(member)
            for axis, i in enumerate(dofs):
                if i != -1:
                    rows3[:, 3 * b + axis] = phi[i, :]
    bolts = None
    if housing.ring_bolts is not None:   # (S, 2, n) @ (n, k) -> (k, S, 2)
        bolts = np.einsum("bdi,ik->kbd", housing.ring_bolts, phi)
    omega = np.sqrt(w2)
    # a mode that moves no seat is never excited by the gear set (nor excites it): exact to drop
    every = [rows] + ([] if rows3 is None else [rows3]) + ([] if bolts is None else [bolts.reshape(len(w2), -1)])
    size = np.max(np.abs(np.hstack(every)), axis=1)
    coupled = size > UNCOUPLED_TOLERANCE * max(float(size.max()), 1e-300)
    keep = coupled if cutoff_hz is None else coupled & (omega <= 2.0 * math.pi * cutoff_hz)
    if not keep.any():
        raise ParameterError(f"housing_cutoff_hz: {cutoff_hz!r} Hz leaves no housing mode (the lowest coupled one is "
                             f"{omega[coupled][0] / (2 * math.pi):.4g} Hz)")
    if keep.sum() > MAX_MODES:
        raise ParameterError(f"{housing.source}: {int(keep.sum())} housing modes; the time-domain kernel takes "
                             f"{MAX_MODES} (reduce the super-element, or set housing_cutoff_hz)")
    idx = np.flatnonzero(keep)
    return HousingTimeModes(omega[idx], rows[idx], idx, int(np.sum(~coupled)),
                            None if rows3 is None else rows3[idx], None if bolts is None else bolts[idx])


@dataclass(frozen=True)
class RingBolts:
    """What the per-bolt seats' text needs of the elastic ring: the bolts' angles [rad] (housing axes),
    radial and tangential stiffness [N/m] and the neutral radius R [m] (elastic_ring.ElasticRingData)."""

    angles_rad: tuple
    k_radial_N_per_m: float
    k_tangential_N_per_m: float
    radius_m: float

    @classmethod
    def of(cls, gs: GearSet) -> "RingBolts":
        from ..elastic_ring import elastic_ring_data

        data = elastic_ring_data(gs)
        return cls(tuple(data.support_angles_rad), data.support_radial_N_per_m, data.support_tangential_N_per_m,
                   data.section.radius_m)

    def radial_tangential(self, bolt_rows: np.ndarray) -> np.ndarray:
        """(k, S, 2) x, y rows (housing axes) -> each bolt's radial, tangential rows at its angle."""
        c, s = np.cos(self.angles_rad), np.sin(self.angles_rad)
        x, y = bolt_rows[..., 0], bolt_rows[..., 1]
        return np.stack([c * x + s * y, -s * x + c * y], axis=-1)

    def rigid_equivalent(self, ht: np.ndarray) -> np.ndarray:
        """(k, 3): the seat motion s̄ (x, y, θ) of least k-weighted squares to the bolts' housing ends
        (k, S, 2 radial, tangential): A s̄ = Σ_b T_bᵀ k h_b, T_b = [[c, s, 0], [-s, c, R]]."""
        c, s, R = np.cos(self.angles_rad), np.sin(self.angles_rad), self.radius_m
        kr, kt = self.k_radial_N_per_m, self.k_tangential_N_per_m
        T = np.zeros((len(c), 2, 3))
        T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1], T[:, 1, 2] = c, s, -s, c, R
        k = np.diag([kr, kt])
        A = np.einsum("bri,rs,bsj->ij", T, k, T)
        rhs = np.einsum("bri,rs,kbs->ki", T, k, ht)
        return np.linalg.solve(A, rhs.T).T


def run_modes(gs: GearSet, housing, cutoff_hz: float | None = None) -> HousingTimeModes:
    """The housing's modes a run of ``gs`` integrates (time_modes), on per-bolt seats with the ring's
    seat rows the bolts' rigid equivalent and each bolt's rows (HousingTimeModes.with_ring_bolts):
    what the gear-set text's ``housing.*`` lines hold, for the Simulator's and the FMU's outputs."""
    modes = time_modes(housing, cutoff_hz)
    return modes.with_ring_bolts(RingBolts.of(gs)) if modes.bolt_rows is not None else modes


def refuse(gs: GearSet, housing, three_d: bool, elastic_ring: bool = False) -> None:
    """ParameterError for what the housing kernel does not do (each names the option or key).  The
    elastic ring runs on it (``elastic_ring``, docs/elastic-ring.md "On a flexible housing": its
    modes before the housing's, its support -- held as a whole or bolts -- against the ring's seat),
    and so does the 3-D model (``three_d``: docs/housing.md "Under the 3-D model"), and the two
    together (a ring seat with z or tilts carries the ring's axial and tilting supports and its
    bolts' out-of-plane springs; on per-bolt seats it moves in x, y, θ only); a seated member under
    the 3-D model needs its radial bearing either at its stations (``[three_d.<member>]
    station_clearance_um``) or its stations' stiffness centred on its mass centre (see
    _lumped_station_coupling)."""
    p = gs.params
    problems = []
    if three_d and elastic_ring and getattr(housing, "six_directions", False) and getattr(housing, "n_ring_bolts", 0):
        iz, itx, ity = housing.seats_out_of_plane.get("ring", (-1, -1, -1))
        if iz != -1 or itx != -1 or ity != -1:
            problems.append(f"{housing.source}: seat_dofs of ring: on per-bolt seats (seat_names ring_bolt_0 ..) the "
                            f"elastic ring's seat moves in x, y, θ only (each bolt's seat has x, y); leave the ring's "
                            f"z, tilt_x, tilt_y at -1")
    if "carrier" in housing.seats and p.members["carrier"].settings["bearing_to"] == "ring":
        problems.append(f"{housing.source}: seat 'carrier': {gs.name}'s carrier bearing goes to the ring ([carrier] "
                        f"bearing_to = \"ring\"), not to the housing; leave the carrier out of seat_names")
    if getattr(housing, "n_ring_bolts", 0):
        problems += _ring_bolt_limits(gs, housing, three_d, elastic_ring)
    if three_d and getattr(housing, "six_directions", False):
        problems += _six_direction_limits(gs, housing)
    if three_d and not problems:
        problems += _lumped_station_coupling(gs, housing, elastic_ring)
    if problems:
        raise ParameterError(problems)


def _ring_bolt_limits(gs: GearSet, housing, three_d: bool, elastic_ring: bool) -> list[str]:
    """Per-bolt seats carry the elastic ring's bolts (planar or 3-D: their x, y), as many as the file has."""
    from ..elastic_ring import elastic_ring_data
    from ..superelement import RING_BOLT_PREFIX, ring_bolts_problem

    if not elastic_ring:
        return [f"{housing.source}: seat_names {RING_BOLT_PREFIX}0 ..: per-bolt seats carry the elastic ring's "
                f"bolts ([ring] model = \"elastic\", [elastic_ring] supports = {housing.n_ring_bolts}); this run "
                f"has the rigid ring"]
    problem = ring_bolts_problem(gs, housing, elastic_ring_data(gs).supports)
    return [problem] if problem else []


def _lumped_station_coupling(gs: GearSet, housing, elastic_ring: bool = False) -> list[str]:
    """The 3-D model's seated members whose radial bearing is lumped (no station clearance: the
    planar bearing at the mass centre plus the linear remainder, three_d.py) while its stations'
    stiffness centre is off the mass centre: the remainder then couples the member's x, y to its
    tilts against rigid ground, a term the seat's motion would have to enter too (not built: the
    kernel moves only the planar bearing's zero and the station bearings' with the seat).  An
    elastic ring on bolts has their rigid equivalent for its supports (in the bolts' plane, z = 0:
    elastic_ring_data.bolt_support_springs_3d), which the kernel runs."""
    from .. import model3d as m3
    from ..model import build_model

    seated = {m for m, dofs in housing.seats.items() if dofs[0] != -1 or dofs[1] != -1}
    if getattr(housing, "n_ring_bolts", 0):
        seated.add("ring")   # per-bolt seats: the ring's lumped support acts against their rigid equivalent
    if not seated:
        return []
    stage = m3.stage3d(gs)
    kin = m3._Kinematics(gs, stage, tuple(build_model(gs).planet_angles_rad))
    members = {m3.body_of(m): m for m in seated}
    out = []
    K = {}
    springs = m3.support_springs(gs, stage, kin, isotropic_supports=True)
    if elastic_ring:
        from ..elastic_ring import elastic_ring_data
        from .elastic_ring_data import bolt_support_springs_3d

        if elastic_ring_data(gs).supports:
            springs = bolt_support_springs_3d(gs, springs, kin)
    for s in springs:
        member = members.get(s.body)
        if member is None or s.other is not None or not s.kind.startswith("radial"):
            continue
        if stage.bodies[member].station_clearance_m is not None:   # station bearings: the kernel's own, exact
            continue
        K[member] = K.get(member, 0.0) + s.k * np.outer(s.row, s.row)
    for member, Km in K.items():
        b = m3.body_of(member)
        xy = [m3.index3d(b, 0), m3.index3d(b, 1)]
        rest = np.setdiff1d(np.arange(Km.shape[0]), xy)
        cross = np.max(np.abs(Km[np.ix_(xy, rest)]))
        # relative to k times the body's axial extent: a moment arm of 1e-9 of it is round-off
        size = np.max(np.abs(Km[np.ix_(xy, xy)])) * max(1.0, *(abs(z) for z in stage.bodies[member].stations_m))
        if cross > 1e-9 * size:
            out.append(f"housing ({housing.source}): seat '{member}' under the 3-D model: {gs.name}'s {member} bearing "
                       f"stations' stiffness centre is off its mass centre (a lumped bearing coupling x, y to the "
                       f"tilts, which the seat would have to enter): give the {member} a station clearance "
                       f"([three_d.{member}] station_clearance_um = 0: the bearing at its stations, which ride on "
                       f"the seat) or stations centred on its mass centre")
    return out


def _six_direction_limits(gs: GearSet, housing) -> list[str]:
    """What the kernel's seats of six directions do not take: a seat's tilts under a member whose
    radial bearing is at its stations (the stations would have to move by tilt x z_s, which
    x3_station_bearing does not take), a seat's z under an axial bearing with play (x3_axial's dead
    zone is against ground)."""
    from .. import model3d as m3

    stage = m3.stage3d(gs)
    out = []
    for member, (iz, itx, ity) in housing.seats_out_of_plane.items():
        body = stage.bodies[member]
        if (itx != -1 or ity != -1) and body.station_clearance_m is not None:
            out.append(f"{housing.source}: seat_dofs of {member}: a tilting seat under a bearing at its stations "
                       f"([three_d.{member}] station_clearance_um) is not built in the time domain (the stations "
                       f"would move with the tilt); leave tilt_x, tilt_y at -1 or the bearing lumped")
        if iz != -1 and body.axial_clearance_m > 0.0:
            out.append(f"{housing.source}: seat_dofs of {member}: an axial seat under an axial bearing with play "
                       f"([three_d.{member}] axial clearance) is not built in the time domain; leave z at -1 or "
                       f"the clearance 0")
    return out


SUPPORT_3D_TOLERANCE = 1e-9   # relative: a support block must be isotropic about the axis to this


def seat_supports_3d(gs: GearSet) -> list[float]:
    """The ``housing.support_3d`` values: per member (carrier, ring, sun) the part of the 3-D
    supports' remainder (physics/dynamics/three_d.py three_d_lines: the springs to ground that are
    neither the kernel's station bearings nor an axial spring with play, isotropic, their dampers
    2 zeta sqrt(k m) or sqrt(k I_d)) over its z, theta_1, theta_2: K then C (3 x 3, row-major).  The
    kernel applies it in the carrier frame, so each block must be isotropic about the axis."""
    from .. import model3d as m3
    from ..model import build_model

    stage = m3.stage3d(gs)
    kin = m3._Kinematics(gs, stage, tuple(build_model(gs).planet_angles_rad))
    blocks = {m: (np.zeros((3, 3)), np.zeros((3, 3))) for m in SEAT_ORDER}
    members = {m3.body_of(m): m for m in SEAT_ORDER}
    springs = m3.support_springs(gs, stage, kin, isotropic_supports=True)
    bolt_c_trans = 0.0
    if _ring_on_bolts(gs):
        # the elastic ring on bolts: the kernel's ring supports are the bolts' rigid-ring equivalent
        # (three_d.py three_d_lines with ring_bolts), so is the block its seat carries
        from ..elastic_ring import elastic_ring_data
        from .elastic_ring_data import bolt_support_springs_3d

        springs = bolt_support_springs_3d(gs, springs, kin)
        bolt_c_trans = elastic_ring_data(gs).rigid_equivalent_dampers()[0]
    for s in springs:
        member = members.get(s.body)
        if member is None or s.other is not None:
            continue
        body, settings = stage.bodies[member], gs.params.members[member].settings
        if (s.kind.startswith("radial") and body.station_clearance_m is not None) or \
                (s.kind == "axial" and body.axial_clearance_m > 0.0):
            continue
        zeta, d = settings["bearing_damping_ratio"], gs.members[member]
        if s.kind.startswith("radial"):
            k_total = s.k / s.share if s.share > 0.0 else 0.0
            c = s.share * 2.0 * zeta * math.sqrt(k_total * d.mass_kg) if k_total > 0.0 else 0.0
            if bolt_c_trans and member == "ring":
                c += s.share * bolt_c_trans
        elif s.kind.startswith("tilt"):
            c = 2.0 * zeta * math.sqrt(s.k * body.diametral_inertia_kgm2) if s.k > 0.0 else 0.0
        else:
            c = 2.0 * zeta * math.sqrt(s.k * d.mass_kg) if s.k > 0.0 else 0.0
        idx = [m3.index3d(s.body, i) for i in (3, 4, 5)]
        r = s.row[idx]
        K, C = blocks[member]
        K += s.k * np.outer(r, r)
        C += c * np.outer(r, r)
    out = []
    for member in SEAT_ORDER:
        for name, B in zip(("stiffness", "damping"), blocks[member]):
            scale = max(float(np.abs(B).max()), 1e-300)
            off = max(abs(B[0, 1]), abs(B[0, 2]), abs(B[1, 2]), abs(B[1, 1] - B[2, 2]))
            if off > SUPPORT_3D_TOLERANCE * scale:
                raise ParameterError(f"{gs.name}: the {member}'s axial and tilting support {name} is not isotropic "
                                     f"about its axis (a seat of six directions needs it so)")
            out += list(B.ravel())
    return out


def _ring_on_bolts(gs: GearSet) -> bool:
    """The elastic ring on S >= 3 bolts (cdata.py gives three_d_lines ring_bolts then)."""
    from . import elastic_ring_data as erd

    if not erd.is_elastic(gs):
        return False
    from ..elastic_ring import elastic_ring_data

    return elastic_ring_data(gs).supports > 0


def housing_lines(modes: HousingTimeModes, damping_ratio: float = DEFAULT_DAMPING_RATIO,
                  support_3d: list | None = None, bolts: RingBolts | None = None) -> list[str]:
    """The ``housing.*`` lines of the gear-set text (see the module docstring); ``support_3d``
    (seat_supports_3d) with seats of six directions under the 3-D model adds their lines; ``bolts``
    (the elastic ring's, with per-bolt seats: modes.bolt_rows) the ring's rigid-equivalent seat rows
    and the ``housing.ring_bolts`` line."""
    if not (isinstance(damping_ratio, (int, float)) and not isinstance(damping_ratio, bool)
            and math.isfinite(damping_ratio) and 0.0 <= damping_ratio < 1.0):
        raise ParameterError(f"housing_damping_ratio: must be a number in [0, 1), got {damping_ratio!r}")
    extra = []
    if modes.bolt_rows is not None:
        if modes.bolt_rows_rt is None:   # the ring's seat: the bolts' rigid equivalent
            if bolts is None:
                raise ParameterError("housing: per-bolt seats need the elastic ring's bolts (housing_lines(bolts=...))")
            modes = modes.with_ring_bolts(bolts)
        ht = modes.bolt_rows_rt
        if ht.size > MAX_BOLT_VALUES:
            raise ParameterError(f"housing: {modes.n_modes} modes x {ht.shape[1]} per-bolt seats x 2 = {ht.size} "
                                 f"values; the kernel takes {MAX_BOLT_VALUES} (set housing_cutoff_hz or reduce)")
        extra = [_line("housing.ring_bolts", ht.ravel())]
    values = []
    for w, row in zip(modes.omega_rad_s, modes.seat_rows):
        values += [w, 2.0 * damping_ratio * w, *row]
    out = ["housing.on 1", _line("housing.modes", values)] + extra
    if support_3d is not None and modes.seat_rows_out_of_plane is not None:
        out += [_line("housing.modes_3d", modes.seat_rows_out_of_plane.ravel()),
                _line("housing.support_3d", support_3d)]
    return out
