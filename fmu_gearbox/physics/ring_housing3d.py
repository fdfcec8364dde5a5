"""The elastic ring on a flexible housing under the 3-D model: the coupled modal model at rest
(``modal --3d --housing FILE --elastic-ring``; docs/elastic-ring.md "On a flexible housing").

Coordinates: physics/elastic_ring3d.py's (the 3-D lumped model's 6 (N + 3), the ring's in-plane
modes, its out-of-plane modes unless left out), then the housing's own (``superelement.SuperElement``).
The seated supports move from ground to their seats as the two models this joins move them:

* a seated member other than a bolted ring (the sun, the carrier, a ring held as a whole): each of
  its support springs to ground acts relative to the seat's motion at the spring's point
  (physics/housing3d.py: a rigid bore), its torsional spring on r (theta - theta_seat);
* a ring on S bolts, on its one seat: each bolt's radial and tangential spring loses the seat's
  motion at the bolt, cos φ s_x + sin φ s_y and -sin φ s_x + cos φ s_y + R s_θ
  (physics/ring_housing.py), on per-bolt seats each bolt's own housing point's.

A ring seat with z or tilts (``seats_out_of_plane["ring"]``) carries the ring's out-of-plane supports
as the time-domain kernel does (csrc/model gm_kernel.c evaluate_3d_housing_ring; docs/elastic-ring.md
"The ring's seat in z and tilts"): held as a whole, its axial and tilting springs act relative to the
seat (housing3d.py's rigid bore); on bolts, each bolt's axial spring on w_ring(φ_b) - (z_s - R τ_s) and
its tilting spring on the twist less τ_s = t_s · e_t.  Without them those springs stay on ground.
Per-bolt seats carry x, y only (a ring seat in z or tilts with them is refused).  The other members'
seats may have six directions (housing3d.py).  At rest only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .elastic_ring import elastic_ring_data, free_ring_modes
from .elastic_ring3d import Z_HAT, ElasticRingModel3D, _frame, assemble_elastic_ring3d, elastic_operators
from .gearset import require_gearset
from .housing3d import _seat_operators, _seat_row
from .modal import eigen_frequencies, group_degenerate, normalised_shapes
from .modal3d import shape_kind3d
from .model3d import body_of, build_model3d, index3d, kinematics3d, support_springs
from .ring_housing import _bolt_seat_rows, _whole_seat_rows
from .ring_out_of_plane import free_out_of_plane_modes, out_of_plane_ring_data
from .superelement import HOUSING_KIND_SHARE, SuperElement, check_seats, coupled_blocks, housing_json


@dataclass(frozen=True)
class RingHousingModel3D:
    """The 3-D elastic-ring model's coordinates followed by the housing's, at zero carrier speed."""

    ring_model: ElasticRingModel3D
    housing: SuperElement
    mass: np.ndarray          # kg, kg m^2, unit modal mass on the ring's modal coordinates
    stiffness: np.ndarray     # N/m, N m/rad

    @property
    def n_ring_model(self) -> int:
        return self.ring_model.n_dof

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]


@dataclass(frozen=True)
class RingHousingMode3D:
    frequency_hz: float
    kind: str                 # "housing" (HOUSING_KIND_SHARE), "ring" (the lumped bodies at rest), else modal3d's
    multiplicity: int
    housing_share: float      # kinetic energy in the housing's coordinates
    ring_share: float         # in the ring's elastic coordinates (both planes)
    out_of_plane_share: float  # in the lumped axial and tilting coordinates and the ring's out-of-plane modes
    shapes: np.ndarray

    def to_json(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "kind": self.kind, "multiplicity": self.multiplicity,
                "housing_share": self.housing_share, "ring_share": self.ring_share,
                "out_of_plane_share": self.out_of_plane_share}


def build_ring_housing_model3d(gs, housing: SuperElement, nodal_diameters: int | None = None,
                               out_of_plane: bool = True, isotropic_supports: bool = False) -> RingHousingModel3D:
    """The 3-D elastic-ring model with the seated members' supports on the housing (module
    docstring); ``out_of_plane`` False leaves the ring's out-of-plane modes out (the time-domain
    kernel without ``[elastic_ring] out_of_plane``); ``isotropic_supports`` as model3d's."""
    gs = require_gearset(gs, "gs")
    data = elastic_ring_data(gs, nodal_diameters)
    check_seats(gs, housing, data.supports)
    ring_oop_seat = "ring" in housing.seats and any(i != -1 for i in housing.seat6("ring")[3:])
    if ring_oop_seat and housing.ring_bolts is not None:
        raise ParameterError(f"{housing.source}: seat_dofs of ring: on per-bolt seats the elastic ring's seat moves "
                             f"in x, y, θ only (each bolt's seat has x, y); leave its z, tilt_x, tilt_y at -1")
    lumped = build_model3d(gs, isotropic_supports=isotropic_supports)
    oop = out_of_plane_ring_data(gs, data)
    ip_modes = free_ring_modes(data.section, data.nodal_diameters)
    op_modes = free_out_of_plane_modes(oop.section, data.nodal_diameters) if out_of_plane else ()
    rm = assemble_elastic_ring3d(gs, lumped, data, oop, ip_modes, op_modes, isotropic_supports)
    M, K = coupled_blocks(housing, rm.mass, rm.stiffness)
    n0, nh = rm.n_dof, housing.n_dof
    kin = kinematics3d(gs, lumped)
    ring_body = body_of("ring")
    bolted = data.supports > 0
    # members whose springs to ground move to their seats (a bolted ring's bolts: below)
    operators = {body_of(m): _seat_operators(housing, m) for m in housing.seats if not (m == "ring" and bolted)}
    for s in support_springs(gs, lumped.stage, kin, isotropic_supports):
        ops = operators.get(s.body)
        if ops is None or s.other is not None:
            continue
        seat_row = _seat_row(s, kin, *ops)
        if not seat_row.any():
            continue
        ground = np.concatenate([s.row, np.zeros(n0 - lumped.n_dof + nh)])
        seat = ground.copy()
        seat[n0:] = -seat_row
        K += s.k * (np.outer(seat, seat) - np.outer(ground, ground))
    for member, (_, _, it) in housing.seats.items():
        if it == -1 or (member == "ring" and bolted):
            continue
        d = gs.members[member]
        i, j = index3d(body_of(member), 2), n0 + it
        k, r = d.torsional_stiffness_N_per_m, d.radius_m
        K[i, j] -= k * r
        K[j, i] -= k * r
        K[j, j] += k * r * r
    if bolted and (housing.ring_bolts is not None or "ring" in housing.seats):
        # the ring's seat rows: x, y, θ (its z and tilts, if any, below)
        seat_rows = (_bolt_seat_rows(housing.ring_bolts, data.support_angles_rad) if housing.ring_bolts is not None
                     else _whole_seat_rows(nh, housing.seats["ring"], data))
        R = data.section.radius_m
        for b, phi in enumerate(data.support_angles_rad):
            e_r, e_t = _frame(phi)
            d_el, rot_el = elastic_operators(ip_modes, op_modes, R, phi, R, 0.0)
            d_rigid = kin.displacement(ring_body, R * e_r)
            for axis, (k, direction) in enumerate(((data.support_radial_N_per_m, e_r),
                                                   (data.support_tangential_N_per_m, e_t))):
                row = np.concatenate([direction @ d_rigid, direction @ d_el, np.zeros(nh)])
                moved = row.copy()
                moved[n0:] -= seat_rows[b, axis]
                K += k * (np.outer(moved, moved) - np.outer(row, row))
            if ring_oop_seat:
                # the axial spring on w_ring(φ_b) - (z_s + (t_s × R e_r)·z) = w_ring - (z_s - R τ_s), the
                # tilting spring on the twist less τ_s = t_s · e_t (docs/elastic-ring.md "The ring's seat
                # in z and tilts")
                T, Rs = _seat_operators(housing, "ring")
                p = R * e_r
                seat_axial = T[2] + p[1] * Rs[0] - p[0] * Rs[1]
                seat_twist = e_t @ Rs
                oop = rm.out_of_plane
                twist_rigid, twist_el = e_t @ kin.rotation_of(ring_body), e_t @ rot_el
                for k, rigid, el, seat_row in ((oop.support_axial_N_per_m, Z_HAT @ d_rigid, Z_HAT @ d_el, seat_axial),
                                               (oop.support_tilting_Nm_per_rad, twist_rigid, twist_el, seat_twist)):
                    if not k:
                        continue
                    row = np.concatenate([rigid, el, np.zeros(nh)])
                    moved = row.copy()
                    moved[n0:] -= seat_row
                    K += k * (np.outer(moved, moved) - np.outer(row, row))
    return RingHousingModel3D(rm, housing, M, 0.5 * (K + K.T))


def ring_housing_modes3d(model: RingHousingModel3D) -> list[RingHousingMode3D]:
    """Coupled modes at zero carrier speed, repeated modes grouped, with the housing's, the ring's and
    the out-of-plane shares of each mode's kinetic energy."""
    if not isinstance(model, RingHousingModel3D):
        raise ParameterError(f"model: must be a RingHousingModel3D (build_ring_housing_model3d(gearset, housing)), "
                             f"got {type(model).__name__}")
    zero = np.zeros_like(model.mass)
    freqs, vecs = eigen_frequencies(model.mass, model.stiffness, zero, zero, 0.0,
                                    what="the coupled 3-D gear-set, elastic-ring and housing stiffness")
    rm = model.ring_model
    nr, nl = model.n_ring_model, rm.n_lumped
    oop = list(rm.lumped.out_of_plane_dofs) + list(range(rm.out_of_plane_slice.start, nr))
    out = []
    for g in group_degenerate(freqs):
        shapes = normalised_shapes(vecs[:, g])

        def ke(idx):
            return float(np.einsum("ij,ik,kj->", shapes[idx], model.mass[np.ix_(idx, idx)], shapes[idx]))

        total = ke(np.arange(model.n_dof))
        share_h = ke(np.arange(nr, model.n_dof)) / total
        share_r = ke(np.arange(nl, nr)) / total
        weighted = np.sqrt(np.diag(model.mass))[:, None] * np.abs(shapes)
        if share_h >= HOUSING_KIND_SHARE:
            kind = "housing"
        elif weighted[:nl].max() <= 1e-9 * weighted.max():
            kind = "ring"
        else:
            kind = shape_kind3d(rm.lumped, shapes[:nl])
        out.append(RingHousingMode3D(float(np.mean(freqs[g])), kind, len(g), share_h, share_r,
                                     ke(np.array(oop, dtype=int)) / total, shapes))
    return out


def ring_housing_report3d(gs, housing: SuperElement, nodal_diameters: int | None = None) -> dict:
    """The coupled modes as JSON (``modal --3d --housing FILE --elastic-ring --json``)."""
    model = build_ring_housing_model3d(gs, housing, nodal_diameters)
    data = model.ring_model.ring
    return {"model": "3d, elastic ring",
            "housing": housing_json(housing, six_directions=True),
            "ring": {"supports": data.supports, "nodal_diameters": data.nodal_diameters,
                     "dof": model.ring_model.n_dof},
            "dof": model.n_dof,
            "modes": [m.to_json() for m in ring_housing_modes3d(model)]}
