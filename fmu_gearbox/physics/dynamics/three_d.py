"""The 3-D model's constant coefficients for the C kernel (docs/three-d-dynamics.md).

``physics/model3d.py`` derives every 3-D row from rigid-body kinematics (and its tests hold them to
closed forms and body equilibrium); here those rows become the ``three_d.*`` lines of the gear-set
text the C model reads (gm_model.h gm_three_d), in the kernel's coordinates: the planar
3 (N + 3) first, unchanged, then z, theta_1, theta_2 of every body (carrier, ring, sun, planet
1 .. N).  The same text would drive a 3-D FMU.

* Mesh rows: a flank's compression in transverse units, ``n . (d_gear(P) - d_planet(P)) / cos
  beta_b`` with n the flank's tooth normal; its in-plane part is the kernel's own planar
  compression (checked here against the kernel's sign conventions, layout.py), its out-of-plane
  part the six coefficients written.  The back flank (B) has the mirrored transverse line t_B and
  the axial part of the opposite sign (the same helix on the other side of the tooth).
* Tilt rows: w . (theta_gear - theta_planet), w = z x t the flank's face direction.
* Supports: the planar kernel keeps its radial bearing (clearance dead zone) at the mass centre;
  the remainder K_b3d - K_b(planar) and its damping are written as sparse entries.  The rows drop
  the rotation u about the axis: the kernel's frame turns with the actual carrier, so a carrier
  rotation does not deflect a pin there.  Anisotropic supports enter the remainder at their mean.
* Sliced rolling-element planet bearings (``[three_d.planet] roller_slices`` >= 1): the kernel's
  rows of rollers at the stations carry the planet's radial station springs, which the remainder
  then leaves out (their dampers stay); ``roller_rows`` gives the rigid-body rows of the planet's
  deflection relative to its pin along the pin; with ``roller_law = 'line_contact'`` the line
  ``three_d.roller_contact`` carries the whole roller's K_L = c_L L^(8/9) and the crown.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ParameterError
from ..gearset import GearSet
from .text_lines import float_line as _line
from ..model import CENTRAL, build_model
from .. import model3d as m3

REC_PER_PLANET = ("axial_force_sun_planet_N", "axial_force_ring_planet_N", "tilting_moment_sun_planet_Nm",
                  "tilting_moment_ring_planet_Nm", "face_load_factor_sun_planet", "face_load_factor_ring_planet")
REC_PER_BODY = ("support_force_a_N", "support_force_b_N", "axial_support_force_N")
MAX_PLANETS = 12      # gm_model.h GM3_MAX_PLANETS
MAX_TERMS = 4096      # GM3_MAX_TERMS


def rec3_width(n_planets: int) -> int:
    return len(REC_PER_PLANET) * n_planets + len(REC_PER_BODY) * (n_planets + 3)


def body_names(n_planets: int) -> list[str]:
    return list(CENTRAL) + [f"planet_{k + 1}" for k in range(n_planets)]


def out_of_plane_labels(n_planets: int) -> list[str]:
    return [f"{b}.{d}" for b in body_names(n_planets) for d in ("z", "theta_1", "theta_2")]


def rec3_labels(n_planets: int) -> list[str]:
    out = [f"{name}.planet_{k + 1}" for name in REC_PER_PLANET for k in range(n_planets)]
    return out + [f"{name}.{b}" for name in REC_PER_BODY for b in body_names(n_planets)]


def unpack_rec3(values, n_planets: int) -> dict:
    """Named arrays of one 3-D output block (per planet N values, per body N + 3)."""
    n, nb = n_planets, n_planets + 3
    out = {name: values[..., i * n:(i + 1) * n] for i, name in enumerate(REC_PER_PLANET)}
    base = len(REC_PER_PLANET) * n
    out.update({name: values[..., base + i * nb:base + (i + 1) * nb] for i, name in enumerate(REC_PER_BODY)})
    return out


def refuse(gs: GearSet) -> None:
    """ParameterError for what the 3-D kernel cannot do (each names the key).  Rolling-element planet
    bearings and double-helical sets are taken (docs/three-d-dynamics.md)."""
    p = gs.params
    problems = []
    stage = m3.stage3d(gs)
    if stage.bodies["planet"].station_clearance_m is not None and p.members["planet"].settings.get("rollers"):
        problems.append(f"{p.origin}: [three_d.planet] station_clearance_um with [planet] rollers: a rolling-element "
                        f"bearing has its own clearance (bearing_clearance_um); give one of them")
    if stage.bodies["carrier"].station_clearance_m is not None and \
            p.members["carrier"].settings["bearing_to"] == "ring":
        problems.append(f"{p.origin}: [three_d.carrier] station_clearance_um: not with carrier.bearing_to = 'ring' "
                        f"(the carrier's bearing in the ring stays at its mass centre)")
    if any(stage.bodies["carrier"].bore_misalignment) and p.members["carrier"].settings["bearing_to"] == "ring":
        problems.append(f"{p.origin}: [three_d.carrier] bore_tilt_x_urad, bore_tilt_y_urad, bore_offset_x_um, "
                        f"bore_offset_y_um: not with carrier.bearing_to = 'ring' (the carrier's bearing then sits in "
                        f"the ring, not in the housing)")
    if stage.face_slices == 1:
        problems.append(f"{p.origin}: [three_d] face_slices = 1: 0 (the line spring) or at least 2 slices (one "
                        f"slice has no tilting stiffness)")
    if stage.face_slices:
        for mesh in ("sun_planet", "ring_planet"):
            if (p.raw.get("three_d", {}) or {}).get(mesh, {}).get("tilting_stiffness_Nm_per_rad") is not None:
                problems.append(f"{p.origin}: [three_d.{mesh}] tilting_stiffness_Nm_per_rad: not with [three_d] "
                                f"face_slices (the slices along the face are the tilting stiffness, k b^2 / 12)")
    if stage.bodies["planet"].roller_slices > 0 and not p.members["planet"].settings.get("rollers"):
        problems.append(f"{p.origin}: [three_d.planet] roller_slices = {stage.bodies['planet'].roller_slices}: slices "
                        f"of rolling elements need [planet] rollers >= 1 (and roller_contact_stiffness)")
    problems += _roller_law_problems(p, stage)
    if gs.planets > MAX_PLANETS:
        problems.append(f"{p.origin}: [gearset] planets = {gs.planets}: the 3-D time-domain model takes at most "
                        f"{MAX_PLANETS}")
    if problems:
        raise ParameterError(problems)


LINE_CONTACT_KEYS = ("roller_line_constant_N_per_mm2", "roller_crown", "roller_crown_drop_um")


def _roller_law_problems(p, stage) -> list[str]:
    """The line-contact roller law's refusals: it needs laminae, its rows are whole rows of rollers
    (station A's share 0.5: two rows, 1 or 0: one), and its keys mean nothing to the planar law."""
    given = (p.raw.get("three_d", {}) or {}).get("planet", {}) or {}
    where, body = f"{p.origin}: [three_d.planet]", stage.bodies["planet"]
    if given.get("roller_law", "planar") != "line_contact":
        return [f"{where} {key}: only with roller_law = 'line_contact' (the planar law takes [planet] "
                f"roller_contact_stiffness, uncrowned)" for key in LINE_CONTACT_KEYS if key in given]
    if body.roller_slices < 1:
        return [f"{where} roller_law = 'line_contact': needs roller_slices >= 1 (the laminae carry the law)"]
    if float(given.get("roller_crown_drop_um", 0.0) or 0.0) != 0.0 and given.get("roller_crown", "none") == "none":
        return [f"{where} roller_crown_drop_um = {given['roller_crown_drop_um']!r}: the size of a crown, but "
                f"roller_crown is 'none' (set roller_crown = 'circular' or 'logarithmic')"]
    if body.share_a not in (0.0, 0.5, 1.0):
        return [f"{where} roller_law = 'line_contact': bearing_a_share = {body.share_a:g}: each station is a whole "
                f"row of rollers of roller_length_mm, so 0.5 (two rows) or 1 or 0 (one row, at A or at B)"]
    return []


class _Coordinates:
    """model3d coordinates -> the kernel's q indices (u dropped: see the module docstring)."""

    def __init__(self, n_planets: int):
        self.n_bodies = n_planets + 3
        self.nqp = 3 * self.n_bodies
        self.nq = 6 * self.n_bodies

    def kernel(self, i3: int) -> int | None:
        b, d = divmod(i3, m3.DOF_PER_BODY)
        if d < 2:
            return 3 * b + d
        if d == 2:
            return None
        return self.nqp + 3 * b + (d - 3)

    def oop(self, body: int) -> tuple[int, int, int]:
        """model3d indices of body's z, theta_1, theta_2."""
        return tuple(m3.index3d(body, d) for d in m3.OUT_OF_PLANE)


def _mesh_rows(gs: GearSet, stage, kin, angles):
    """(mesh rows, tilt rows, double-helix rows): per planet, mesh (sun, ring), flank (A, B) six
    coefficients each.  A double helix (two helices h, stiffness shares w_h, rows s_h) in full contact
    stores sum_h w_h k (c + s_h q)^2 / 2 = k (c + s q)^2 / 2 + k (d q)^2 / 2 exactly, with the mean row
    s = sum w_h s_h and, for two equal halves, d = (s_1 - s_2) / 2: one flank law on the mean row and
    a rank-one spring on d that acts with the flank (as the tilting stiffness).  A single helix has
    d = 0."""
    beta_b = stage.base_helix_angle_rad
    cb, sb = math.cos(beta_b), math.sin(beta_b)
    rb = gs.geometry.base_radius_m
    z_hat = np.array([0.0, 0.0, 1.0])
    # (gear body, angle of flank A's line from the planet angle, of flank B's, axial sign, pitch radius)
    lines = {"sun_planet": (m3.body_of("sun"), -gs.alpha_s_rad, gs.alpha_s_rad, -1.0,
                            rb["sun"] / math.cos(gs.alpha_s_rad)),
             "ring_planet": (m3.body_of("ring"), gs.alpha_r_rad, -gs.alpha_r_rad, 1.0,
                             rb["ring"] / math.cos(gs.alpha_r_rad))}
    mesh_rows, tilt_rows, dh_rows = [], [], []
    for p, psi in enumerate(angles):
        me = m3.body_of("planet", p)
        for mesh, (gear, off_a, off_b, axial_sign, r_pitch) in lines.items():
            helices = stage.meshes[mesh]
            if len(helices) > 2 or (len(helices) == 2 and helices[0].stiffness_N_per_m != helices[1].stiffness_N_per_m):
                raise AssertionError("the kernel takes one helix or two equal halves")
            k_total = sum(h.stiffness_N_per_m for h in helices)
            for flank, (off, t_sign, ax) in enumerate(((off_a, 1.0, axial_sign), (off_b, -1.0, -axial_sign))):
                line = psi + off
                t = t_sign * np.array([-math.sin(line), math.cos(line), 0.0])   # compression sense
                rows = []
                for helix in helices:
                    point = r_pitch * np.array([math.cos(psi), math.sin(psi), 0.0]) + helix.centre_m * z_hat
                    normal = cb * t + ax * helix.hand * sb * z_hat
                    rows.append(normal @ (kin.displacement(gear, point) - kin.displacement(me, point)) / cb)
                    _check_planar_part(gs, rows[-1], gear, me, psi, mesh, flank)
                row = sum(h.stiffness_N_per_m / k_total * r for h, r in zip(helices, rows))
                diff = rows[0] - row
                tilt = np.cross(z_hat, t) @ (kin.rotation_of(gear) - kin.rotation_of(me))
                idx = list(_coords_of(gear)) + list(_coords_of(me))
                mesh_rows += [row[i] for i in idx]
                tilt_rows += [tilt[i] for i in idx]
                dh_rows += [diff[i] for i in idx]
                rest = np.delete(np.arange(row.size), idx + _in_plane(gear) + _in_plane(me))
                if any(np.any(np.abs(r[rest]) > 1e-12) for r in rows) or np.any(np.abs(tilt[rest]) > 1e-12):
                    raise AssertionError("a mesh row reaches a third body")
                if np.any(np.abs(diff[_in_plane(gear) + _in_plane(me)]) > 1e-12):
                    raise AssertionError("the helices of a mesh differ in plane")
    return mesh_rows, tilt_rows, dh_rows


def face_tilting_stiffness(stage, mesh: str) -> float:
    """The whole face's tilting stiffness [N m/rad] (transverse units): each helix's own plus its
    stiffness at its offset from the mesh's centre (k b^2 / 12 for a double helix of the defaults);
    the face-load factor reads the face slope from it."""
    helices = stage.meshes[mesh]
    k = sum(h.stiffness_N_per_m for h in helices)
    centre = sum(h.stiffness_N_per_m * h.centre_m for h in helices) / k
    return sum(h.tilting_stiffness_Nm_per_rad + h.stiffness_N_per_m * (h.centre_m - centre) ** 2 for h in helices)


def _coords_of(body: int):
    return [m3.index3d(body, d) for d in m3.OUT_OF_PLANE]


def _in_plane(body: int):
    return [m3.index3d(body, d) for d in m3.IN_PLANE]


def _check_planar_part(gs, row, gear, planet, psi, mesh, flank):
    """The row's in-plane part must be the kernel's planar compression (layout.py): a sign slip in
    the flank geometry would otherwise pass unseen in every spur test."""
    a = gs.alpha_s_rad if mesh == "sun_planet" else gs.alpha_r_rad
    sa, ca = math.sin(a), math.cos(a)
    # the kernel's coefficients of zeta, eta and of the gear's u = r_b theta (layout.py)
    expect = {("sun_planet", 0): (-sa, -ca, 1.0), ("sun_planet", 1): (-sa, ca, -1.0),
              ("ring_planet", 0): (sa, -ca, 1.0), ("ring_planet", 1): (sa, ca, -1.0)}[(mesh, flank)]
    got = (row[m3.index3d(planet, 0)], row[m3.index3d(planet, 1)], row[m3.index3d(gear, 2)])
    if not np.allclose(got, expect, atol=1e-12):
        raise AssertionError(f"3-D mesh row of {mesh} flank {'AB'[flank]}: in-plane part {got} is not the "
                             f"kernel's {expect}")


def three_d_lines(gs: GearSet, ring_bolts: bool = False) -> list[str]:
    """The ``three_d.*`` lines of the gear-set text of a 3-D run (gm_model.h gm_three_d).
    ``ring_bolts``: an elastic ring on S >= 3 bolts, whose rigid-ring equivalent replaces the ring's
    supports to the housing (elastic_ring_data.bolt_support_springs_3d)."""
    refuse(gs)
    planar = build_model(gs)
    angles = tuple(planar.planet_angles_rad)
    n = len(angles)
    stage = m3.stage3d(gs)
    kin = m3._Kinematics(gs, stage, angles)
    co = _Coordinates(n)
    mesh_rows, tilt_rows, dh_rows = _mesh_rows(gs, stage, kin, angles)

    # supports: the remainder over the planar radial bearing, in the kernel's coordinates
    n3 = kin.n_dof
    K = np.zeros((n3, n3))
    C = np.zeros((n3, n3))
    members = {m3.body_of(m): m for m in CENTRAL}
    Kh = np.zeros((n3, n3))   # the housing supports' part of the remainder (bore misalignment)
    Ch = np.zeros((n3, n3))
    stations = np.zeros((n + 3, 7))
    station_rows = np.full((n + 3, 5, 4, 2), 0.0)
    station_rows[..., 0] = -1.0
    springs = m3.support_springs(gs, stage, kin, isotropic_supports=True)
    bolt_c_trans = 0.0   # the bolts' dampers' rigid-ring equivalent on translation (the C model's, gm_model.c)
    if ring_bolts:
        from ..elastic_ring import elastic_ring_data
        from .elastic_ring_data import bolt_support_springs_3d
        springs = bolt_support_springs_3d(gs, springs, kin)
        bolt_c_trans = elastic_ring_data(gs).rigid_equivalent_dampers()[0]
    for s in springs:
        member = members.get(s.body, "planet")
        d = gs.members[member]
        zeta = gs.params.members[member].settings["bearing_damping_ratio"]
        mass = d.mass_kg
        if s.kind.startswith("radial"):
            k_total = s.k / s.share if s.share > 0.0 else 0.0
            # the kernel's planar damper, 2 zeta sqrt(k m) per axis, shared like the stiffness
            c = s.share * 2.0 * zeta * math.sqrt(k_total * mass) if k_total > 0.0 else 0.0
            if bolt_c_trans and member == "ring" and s.other is None:
                c += s.share * bolt_c_trans   # in the bolts' plane, as their springs (the in-plane block is the kernel's)
        elif s.kind.startswith("tilt"):
            c = 2.0 * zeta * math.sqrt(s.k * stage.bodies[member].diametral_inertia_kgm2) if s.k > 0.0 else 0.0
        else:
            c = 2.0 * zeta * math.sqrt(s.k * mass) if s.k > 0.0 else 0.0
        row = s.row.copy()
        row[[m3.index3d(b, 2) for b in range(n + 3)]] = 0.0   # u: the kernel's frame turns with the carrier
        at_stations = stage.bodies[member].station_clearance_m is not None and s.kind.startswith("radial")
        axial_play = s.kind == "axial" and stage.bodies[member].axial_clearance_m > 0.0
        # sliced rollers (x3_roller_bearing) carry the rows' radial stiffness, and with it their tilting
        # stiffness and the translation-tilt coupling; the rows' dampers stay linear here (the planar
        # roller law keeps the linear bearing's damper too)
        sliced = member == "planet" and stage.bodies[member].roller_slices > 0 and s.kind.startswith("radial")
        if sliced:
            C += c * np.outer(row, row)
        elif not (axial_play or at_stations):   # the kernel's own: an axial spring with play, station bearings
            K += s.k * np.outer(row, row)
            C += c * np.outer(row, row)
            if s.other is None:
                Kh += s.k * np.outer(row, row)
                Ch += c * np.outer(row, row)
        # outputs: station shares and stiffnesses, the station rows' out-of-plane part
        st = stations[s.body]
        sign = 1.0 if s.other is None or member != "planet" else -1.0   # body minus support
        if s.kind == "axial":
            st[5], st[6] = s.k, c
            _put_row(station_rows[s.body, 4], sign * row, co)
        elif s.kind.startswith("radial"):
            comp = int(s.kind[-1]) - 1
            if s.station == 0:
                st[0] = s.share
            k_total = s.k / s.share if s.share > 0.0 else 0.0
            st[1 + comp] = k_total
            st[3 + comp] = c / s.share if s.share > 0.0 else 0.0
            _put_row(station_rows[s.body, 2 * s.station + comp], sign * row, co)
    # a tilted pin (a fixed angle of the planet bearing's axis in the carrier): each planet support
    # spring deflects by row . (q - q0), q0 the pin's tilt in the planet's tilt coordinates, so the
    # supports add the constant load K q0 (and the stations read their deflection from q - q0)
    q0 = np.zeros(n3)
    for p in range(n):
        me = m3.body_of("planet", p)
        q0[m3.index3d(me, 4)], q0[m3.index3d(me, 5)] = stage.bodies["planet"].pin_tilt_rad
    preload = K @ q0
    station_offset = np.zeros((n + 3, 4))
    for b in range(n + 3):
        for r in range(4):
            station_offset[b, r] = sum(c * q0[_model3d_index(int(i), co)] for i, c in station_rows[b, r] if i >= 0)
    preload_kernel = np.zeros(co.nq)
    for i3 in np.nonzero(preload)[0]:
        i = co.kernel(i3)
        if i is None:
            raise AssertionError("a pin tilt loads a rotation about the axis")
        preload_kernel[i] = preload[i3]
    # the in-plane block is the planar bearing, which the kernel has
    ip = m3.planar_dofs(n)
    K[np.ix_(ip, ip)] = 0.0
    C[np.ix_(ip, ip)] = 0.0
    bore = _bore_misalignment(gs, stage, kin, co, Kh, Ch, ip, station_rows)
    index, kv, cv = [], [], []
    for i3, j3 in zip(*np.nonzero((K != 0.0) | (C != 0.0))):
        i, j = co.kernel(i3), co.kernel(j3)
        if i is None or j is None:
            raise AssertionError("a support remainder reaches a rotation about the axis")
        if i > j:
            continue   # symmetric: the kernel applies each off-diagonal entry both ways
        index.append(i * co.nq + j)
        kv.append(K[i3, j3])
        cv.append(C[i3, j3])
    if len(index) > MAX_TERMS:
        raise ParameterError(f"{gs.params.origin}: the 3-D supports have {len(index)} coupling terms, the kernel "
                             f"takes {MAX_TERMS}")
    bodies = []
    for b in range(n + 3):
        member = members.get(b, "planet")
        d, s3 = gs.members[member], stage.bodies[member]
        bodies += [d.mass_kg, s3.diametral_inertia_kgm2, d.inertia_kgm2, s3.centre_of_mass_m]
    face = [min(m3._face_width_m(gs, m) for m in ("sun", "planet")),
            min(m3._face_width_m(gs, m) for m in ("ring", "planet"))]
    meshes = ("sun_planet", "ring_planet")
    tilt = [sum(h.tilting_stiffness_Nm_per_rad for h in stage.meshes[m]) for m in meshes]
    face_tilt = [face_tilting_stiffness(stage, m) for m in meshes]
    double = int(any(len(stage.meshes[m]) > 1 for m in meshes))
    # a constant face slope per flank: the mesh's lead error, the same for every planet and flank
    tilt_offset = [stage.lead_slope_rad[m] for _ in range(n) for m in meshes for _flank in range(2)]
    gaps = [stage.bodies[members.get(b, "planet")].axial_clearance_m for b in range(n + 3)]
    # the radial bearing at the stations (A, B clearance; -1: at the mass centre, the planar bearing)
    station_gaps = [g for b in range(n + 3) for g in (stage.bodies[members.get(b, "planet")].station_clearance_m
                                                      or (-1.0, -1.0))]
    extra = [_line("three_d.face_tilt_stiffness_Nm_per_rad", face_tilt)]
    if any(tilt_offset):
        extra += [_line("three_d.tilt_offset_rad", tilt_offset)]
    if any(gaps):   # the axial springs with play are the kernel's (x3_axial), the others in the remainder
        extra += [_line("three_d.axial_gap_m", gaps)]
    if double:
        extra += ["three_d.double_helical 1", _line("three_d.dh_rows", dh_rows)]
    wobble = [x for b in range(n + 3) for x in stage.bodies[members.get(b, "planet")].axial_runout]
    if any(wobble[0::2]):
        extra += [_line("three_d.axial_runout", wobble)]
    if any(g >= 0.0 for g in station_gaps):
        extra += [_line("three_d.station_gap_m", station_gaps)]
    if stage.face_slices:   # the slices replace each flank's line spring and tilting spring (gm_kernel.c x3_slices)
        extra += [f"three_d.face_slices {stage.face_slices}"]
    if np.any(q0 != 0.0):
        extra += [_line("three_d.preload_N", preload_kernel), _line("three_d.station_offset_m", station_offset.ravel())]
    if bore is not None:
        extra += [_line("three_d.bore_misalignment", bore)]
    if stage.bodies["planet"].roller_slices > 0:
        extra += roller_lines(gs, stage, kin, angles, q0)
    return ["three_d.on 1", _line("three_d.mesh_rows", mesh_rows), _line("three_d.tilt_rows", tilt_rows),
            _line("three_d.tilt_stiffness_Nm_per_rad", tilt), _line("three_d.face_width_m", face),
            _line("three_d.bodies", bodies), _line("three_d.support_index", index),
            _line("three_d.support_stiffness", kv), _line("three_d.support_damping", cv),
            _line("three_d.stations", stations.ravel()), _line("three_d.station_rows", station_rows.ravel())] + extra


ROLLER_ROW_VALUES = 20   # per planet: gm_model.h gm_three_d roller_row


def roller_rows(gs: GearSet, kin, angles, q0=None) -> np.ndarray:
    """Per planet (N x ROLLER_ROW_VALUES) the out-of-plane part of the planet's transverse deflection
    relative to its pin at the axial position z: radial (r) and tangential (t) components of
    d_planet(P) - d_carrier(P) at P = pin + z z_hat are the kernel's planar relative deflection plus
    (a0 + z a1) . (theta_1, theta_2 of the planet, theta_1, theta_2 of the carrier); values a0_r,
    a0_t, a1_r, a1_t (four each), then their offsets (a0_r, a0_t, a1_r, a1_t) . q0 for a tilted pin
    (q0 in model3d coordinates; None: no tilt).  The in-plane part is checked against the kernel's
    relative deflection (zeta - carrier's x, y projected on the planet's axes)."""
    z_hat = np.array([0.0, 0.0, 1.0])
    carrier = m3.body_of("carrier")
    out = np.zeros((len(angles), ROLLER_ROW_VALUES))
    for p, psi in enumerate(angles):
        me = m3.body_of("planet", p)
        pin = kin.r_c * np.array([math.cos(psi), math.sin(psi), 0.0])
        tilts = [m3.index3d(me, 4), m3.index3d(me, 5), m3.index3d(carrier, 4), m3.index3d(carrier, 5)]
        rows = {}
        for c, axis in enumerate(kin.axes[me]):
            at = [axis @ (kin.displacement(me, pin + z * z_hat) - kin.displacement(carrier, pin + z * z_hat))
                  for z in (0.0, 1.0)]
            a0, a1 = at[0], at[1] - at[0]
            expect = np.zeros(kin.n_dof)   # the kernel's rel_r, rel_t (u dropped: the frame turns with the carrier)
            expect[m3.index3d(me, c)] = 1.0
            expect[m3.index3d(carrier, 0)] = -axis[0]
            expect[m3.index3d(carrier, 1)] = -axis[1]
            rest = np.setdiff1d(np.arange(kin.n_dof), tilts + [m3.index3d(b, 2) for b in range(len(angles) + 3)])
            if not np.allclose(a0[rest], expect[rest], atol=1e-12) or np.any(np.abs(a1[rest]) > 1e-12):
                raise AssertionError("a roller row's in-plane part is not the kernel's relative deflection")
            rows[c] = (a0[tilts], a1[tilts], a0, a1)
        out[p, :16] = np.concatenate([rows[0][0], rows[1][0], rows[0][1], rows[1][1]])
        if q0 is not None:
            out[p, 16:] = [rows[0][2] @ q0, rows[1][2] @ q0, rows[0][3] @ q0, rows[1][3] @ q0]
    return out


def roller_lines(gs: GearSet, stage, kin, angles, q0) -> list[str]:
    """The sliced rolling-element planet bearing's lines (gm_kernel.c x3_roller_bearing): laminae per
    roller, the roller rows, and the stations' axial centres [m], station A's share, the roller length
    [m]; with the line-contact law its K_L [N/m^(10/9)], crown (ROLLER_CROWNS index) and drop [m]."""
    sp = stage.bodies["planet"]
    za, zb = sp.stations_m
    lines = [f"three_d.roller_slices {sp.roller_slices}",
             _line("three_d.roller_rows", roller_rows(gs, kin, angles, q0).ravel()),
             _line("three_d.roller_stations", [za, zb, sp.share_a, sp.roller_length_m])]
    if sp.roller_contact_N_per_m109 > 0.0:   # the line-contact law (absent: the planar law, its text unchanged)
        crown, drop = sp.roller_crown
        lines.append(_line("three_d.roller_contact", [sp.roller_contact_N_per_m109, ROLLER_CROWNS.index(crown), drop]))
    return lines


ROLLER_CROWNS = ("none", "circular", "logarithmic")   # gm_model.h GM3_CROWN_*


BORE_VALUES = 16   # per central member: gm_model.h gm_three_d bore


def _bore_misalignment(gs, stage, kin, co, Kh, Ch, ip, station_rows):
    """The ``three_d.bore_misalignment`` values (carrier, ring, sun; BORE_VALUES each), or None when
    no bore is misaligned.  A bore fixed in the housing puts the support's zero at q0_h: the tilt
    (theta_x, theta_y) of the bore axis and its offset at the mass centre, e + theta x z_G z_hat
    (the tilt is about the mesh mid-plane, z = 0), in housing axes.  The kernel's frame turns with
    the carrier (angle phi_c from the housing), so there the zero is q0(t) = R(-phi_c) q0_h: every
    support spring deflects by row . (q - q0(t)).  Since the remainder's housing supports are
    isotropic about the axis, their constant-load term K q0(t) is R(-phi_c) (K q0_h), and the
    damper's C q0'(t) is the derivative of R(-phi_c) (C q0_h): the kernel needs K q0_h and C q0_h
    (the in-plane block is the planar bearing's, which reads q - q0 itself).  Per member: q0_h at
    x, y, theta_1, theta_2; K q0_h there; C q0_h there; the station rows' offsets row . q0_h
    (A x, A y, B x, B y), all in housing axes."""
    members = {m3.body_of(m): m for m in CENTRAL}
    if not any(any(stage.bodies[m].bore_misalignment) for m in CENTRAL):
        return None
    q0 = np.zeros(kin.n_dof)
    for b, m in members.items():
        tx, ty, ex, ey = stage.bodies[m].bore_misalignment
        z_g = stage.bodies[m].centre_of_mass_m
        # the bore axis's point at the mass centre's plane: e + theta x (z_G z_hat)
        q0[m3.index3d(b, 0)], q0[m3.index3d(b, 1)] = ex + ty * z_g, ey - tx * z_g
        q0[m3.index3d(b, 4)], q0[m3.index3d(b, 5)] = tx, ty
    Kh, Ch = Kh.copy(), Ch.copy()
    Kh[np.ix_(ip, ip)] = 0.0
    Ch[np.ix_(ip, ip)] = 0.0
    fk, fc = Kh @ q0, Ch @ q0
    own = {b: [m3.index3d(b, d) for d in (0, 1, 4, 5)] for b in range(3)}
    rest = np.setdiff1d(np.arange(kin.n_dof), sum(own.values(), []))
    for f in (fk, fc):
        if np.any(np.abs(f[rest]) > 1e-9 * np.max(np.abs(f))):
            raise AssertionError("a housing support's misalignment loads a planet, an axial or an axis rotation")
    out = []
    for b in range(3):
        offsets = [sum(c * q0[_model3d_index(int(i), co)] for i, c in station_rows[b, r] if i >= 0) for r in range(4)]
        out += list(q0[own[b]]) + list(fk[own[b]]) + list(fc[own[b]]) + offsets
    return out


def _model3d_index(i: int, co: _Coordinates) -> int:
    """The model3d index of the kernel's out-of-plane coordinate i (z, theta_1, theta_2)."""
    b, d = divmod(i - co.nqp, 3)
    return m3.index3d(b, 3 + d)


def _put_row(target, row, co: _Coordinates) -> None:
    """The out-of-plane entries of a station row as (kernel index, coefficient) pairs."""
    pairs = [(co.kernel(i), row[i]) for i in np.nonzero(row)[0] if i % m3.DOF_PER_BODY >= 3]
    if len(pairs) > target.shape[0]:
        raise AssertionError("a station row with more than four out-of-plane terms")
    for slot, (i, c) in enumerate(pairs):
        target[slot] = (i, c)


# -- the 3-D arrays of a recorded run (`simulate --3d --out`) -------------------------------------------

_REC_MEANING = {
    "axial_force_sun_planet_N": ("planet", "N", "axial force of the sun-planet mesh on the planet"),
    "axial_force_ring_planet_N": ("planet", "N", "axial force of the ring-planet mesh on the planet"),
    "tilting_moment_sun_planet_Nm": ("planet", "N m", "tilting mesh moment of the sun-planet mesh (both flanks)"),
    "tilting_moment_ring_planet_Nm": ("planet", "N m", "tilting mesh moment of the ring-planet mesh (both flanks)"),
    "face_load_factor_sun_planet": ("planet", "1", "face-load factor K_H-beta of the loaded sun-planet flank "
                                    "(peak over mean load per unit face width; 0: out of contact)"),
    "face_load_factor_ring_planet": ("planet", "1", "face-load factor K_H-beta of the loaded ring-planet flank"),
    "support_force_a_N": ("body", "N", "radial support force at bearing station A (carrier, ring, sun, planets)"),
    "support_force_b_N": ("body", "N", "radial support force at bearing station B"),
    "axial_support_force_N": ("body", "N", "axial bearing force on the body (its clearance dead zone included)"),
}
_OOP_UNITS = (("m", "rad", "rad"), ("m/s", "rad/s", "rad/s"), ("m/s^2", "rad/s^2", "rad/s^2"))


def three_d_arrays(rows, columns: dict, n_planets: int) -> dict:
    """The 3-D block of Simulator rows (``columns``: Simulator.three_d_columns) as named arrays:
    ``q_out_of_plane``, ``v_out_of_plane``, ``a_out_of_plane`` (z, theta_1, theta_2 of every body)
    and the 3-D outputs (REC_PER_PLANET, REC_PER_BODY)."""
    out = {f"{x}_out_of_plane": rows[:, columns[x]:columns[x] + 3 * (n_planets + 3)] for x in ("q", "v", "a")}
    out.update(unpack_rec3(rows[:, columns["outputs"]:columns["outputs"] + rec3_width(n_planets)], n_planets))
    return out


def three_d_column_table(n_planets: int, keys) -> dict:
    """The archive meta's entries (as results.column_table) for the 3-D arrays among ``keys``."""
    out = {}
    labels = out_of_plane_labels(n_planets)
    for key in keys:
        if key.endswith("_out_of_plane"):
            order = "qva".index(key[0])
            out[key] = {"columns": labels, "unit": [_OOP_UNITS[order][i % 3] for i in range(len(labels))],
                        "meaning": ("out-of-plane coordinates: z (axial, of the mass centre), theta_1, theta_2 "
                                    "(tilts; central members about the carrier-frame x, y, planets about their "
                                    "radial, tangential axes) of carrier, ring, sun, planets",
                                    "their time derivatives", "their second time derivatives")[order]}
        elif key in _REC_MEANING:
            per, unit, meaning = _REC_MEANING[key]
            names = [f"planet_{k + 1}" for k in range(n_planets)] if per == "planet" else body_names(n_planets)
            out[key] = {"columns": names, "unit": unit, "meaning": meaning}
    return out
