"""A flexible housing as a reduced (Craig–Bampton) super-element under the planar lumped model.

The lumped model (``physics/model.py``) puts the central members' bearings on a rigid housing:
each bearing is a spring between the member and ground.  A super-element replaces ground by the
housing's own coordinates: a user brings the mass and stiffness matrices of a condensed FE model
of their casing and says which of its coordinates are the *seats* -- the rigid-body motion
(x [m], y [m], θ [rad], housing axes) of the bore that carries a member's bearing.  Each seated
member's bearing (its ``bearing_stiffness_N_per_m`` in x and y and its torsional support on
u = r θ) then acts on the member's motion *relative to its seat*; members without a seat keep
their rigid housing.

File (``.npz``, SI, one coordinate per row/column):

==================  ====================================================================
``mass``            (n, n) symmetric positive definite [kg, kg m, kg m²]
``stiffness``       (n, n) symmetric positive semi-definite [N/m, N, N m/rad]
``seat_names``      (k,) of ``"sun"``, ``"ring"``, ``"carrier"``
``seat_dofs``       (k, 3) int: the coordinates of each seat's x, y, θ (-1: that direction is
                    not on the super-element and stays rigid); or (k, 6): x, y, θ, z, tilt_x,
                    tilt_y (the bore's axial motion [m] and its tilts [rad] about the housing's
                    x, y axes through the mesh mid-plane), which only the 3-D model couples
``description``     optional text
==================  ====================================================================

Per-bolt seats of an elastic ring on S bolts (docs/housing.md "Per-bolt seats"): seat names
``ring_bolt_0`` .. ``ring_bolt_{S-1}`` in ``seat_names``, each ``seat_dofs`` row the coordinates of
that bolt's flange node's x, y (housing axes; -1 keeps a direction rigid) and -1 for θ (a point
bolt carries no moment; in the (k, 6) form -1 for z, tilts too).  Bolt b sits at the
``[elastic_ring]`` angle φ_b = support_angle + 2π b / S.  Or, the one alternative, an array
``ring_bolt_rows`` (S, 2, n): bolt b's housing end x, y as a linear combination of the housing's
coordinates (an interpolated point between nodes, a rigid spider on a bore).  Either replaces the
ring's whole seat (not together with a ``ring`` seat).

Under the planar model a (k, 6) file is accepted and its z, tilt_x, tilt_y are ignored: the planar
model has no axial or tilting bearing for them to carry, so those housing coordinates are free
(the report says so: ``housing_report``'s ``note``).  Under the 3-D model (``physics/housing3d.py``)
the seated member's axial spring acts relative to the seat's z, its stations' tilting springs
relative to the seat's tilts, and its radial station springs relative to the seat's displacement at
the station (x + tilt_y z_s, y - tilt_x z_s: the rigid bore turned about the mesh mid-plane).

The coordinates other than the seats are free: a Craig–Bampton model's fixed-interface modal
coordinates, or physical FE coordinates if the user did not reduce.  :func:`craig_bampton`
reduces a full FE model; ``examples/housing_superelement/`` builds one with scikit-fem.

Scope: modal analysis at zero carrier speed (the housing is fixed, the lumped coordinates turn
with the carrier: at speed the coupling would be time periodic).  The time domain takes the same
super-element in its own free modes (``physics/dynamics/housing_data.py``,
``SimulationOptions.housing``, docs/housing.md "Time domain"), and so do the gearbox FMUs built with it.
"""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import ModelError, ParameterError
from .gearset import GearSet
from .model import CENTRAL, LumpedModel, build_model, central_index, dof_labels
from .modal import eigen_frequencies, shape_kind, group_degenerate, normalised_shapes

SEATS = CENTRAL                 # the members whose bearings can sit in the housing
SYMMETRY_TOLERANCE = 1e-9       # relative asymmetry of M and K accepted (round-off of a reduction)
DEGENERATE_CUT = 1e-6           # eigenvalues this close (relative) are one repeated mode in craig_bampton
HOUSING_KIND_SHARE = 0.99       # a mode with this share of its kinetic energy in the housing is a housing mode
SEAT_DIRECTIONS = ("x", "y", "θ")                      # seat_dofs' first three columns (both models)
SEAT_DIRECTIONS_3D = ("z", "tilt_x", "tilt_y")         # its optional last three (the 3-D model only)
RIGID = (-1, -1, -1)
RING_BOLT_PREFIX = "ring_bolt_"                       # seat_names of the per-bolt seats: ring_bolt_0 ..


@dataclass(frozen=True)
class SuperElement:
    """A housing's reduced matrices and its seats (see the module docstring)."""

    mass: np.ndarray
    stiffness: np.ndarray
    seats: dict            # member -> (i_x, i_y, i_theta), -1 where the direction stays rigid
    source: str = "<array>"
    description: str = ""
    # member -> (i_z, i_tilt_x, i_tilt_y), -1 where rigid; the 3-D model's only (a (k, 6) file's last
    # columns); every member here is in ``seats`` too (with (-1, -1, -1) if only its z or tilts move)
    seats_out_of_plane: dict = field(default_factory=dict)
    # per-bolt seats of an elastic ring on S bolts (module docstring): (S, 2, n), bolt b's housing end
    # x [m], y [m] (housing axes) per unit housing coordinate; None: the ring (if seated) on its whole seat
    ring_bolts: np.ndarray | None = None

    def __post_init__(self):
        check_superelement(self.mass, self.stiffness, self.seats, self.source, self.seats_out_of_plane,
                           self.ring_bolts)

    @property
    def n_ring_bolts(self) -> int:
        """S of the per-bolt seats (0: none)."""
        return 0 if self.ring_bolts is None else self.ring_bolts.shape[0]

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def six_directions(self) -> bool:
        """Whether any seat moves in z or tilts (a (k, 6) file with a coordinate in those columns)."""
        return any(i != -1 for dofs in self.seats_out_of_plane.values() for i in dofs)

    def seat6(self, member: str) -> tuple:
        """(i_x, i_y, i_theta, i_z, i_tilt_x, i_tilt_y) of ``member``'s seat, -1 where rigid."""
        return tuple(self.seats.get(member, RIGID)) + tuple(self.seats_out_of_plane.get(member, RIGID))


def check_superelement(mass, stiffness, seats, source: str, seats_out_of_plane=None, ring_bolts=None) -> None:
    """ParameterError naming ``source`` and the array at the first thing that is wrong."""
    for key, a in (("mass", mass), ("stiffness", stiffness)):
        if not isinstance(a, np.ndarray) or a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            shape = getattr(a, "shape", type(a).__name__)
            raise ParameterError(f"{source}: {key}: must be a square matrix, got shape {shape}")
        if not np.issubdtype(a.dtype, np.number) or not np.isfinite(a).all():
            raise ParameterError(f"{source}: {key}: must hold finite numbers")
        scale = max(float(np.abs(a).max()), 1e-300)
        asym = float(np.abs(a - a.T).max())
        if asym > SYMMETRY_TOLERANCE * scale:
            raise ParameterError(f"{source}: {key}: must be symmetric (largest |A - Aᵀ| is "
                                 f"{asym / scale:.2e} of its largest entry)")
    if mass.shape != stiffness.shape:
        raise ParameterError(f"{source}: mass is {mass.shape[0]} x {mass.shape[0]} but stiffness is "
                             f"{stiffness.shape[0]} x {stiffness.shape[0]}")
    n = mass.shape[0]
    try:
        np.linalg.cholesky(0.5 * (mass + mass.T))
    except np.linalg.LinAlgError:
        raise ParameterError(f"{source}: mass: must be positive definite (every coordinate needs mass; "
                             f"condense massless coordinates statically first)") from None
    w_k = np.linalg.eigvalsh(0.5 * (stiffness + stiffness.T))
    if w_k.min() < -1e-9 * max(float(w_k.max()), 1e-300):
        raise ParameterError(f"{source}: stiffness: must be positive semi-definite (smallest eigenvalue "
                             f"{w_k.min():.3e} N/m)")
    if not seats and ring_bolts is None:
        raise ParameterError(f"{source}: seat_names: no seat; name at least one of {', '.join(SEATS)} "
                             f"(or the per-bolt seats {RING_BOLT_PREFIX}0 ..)")
    out_of_plane = seats_out_of_plane or {}
    if not isinstance(out_of_plane, dict):
        raise ParameterError(f"{source}: seats_out_of_plane: must be a dict of member -> (i_z, i_tilt_x, i_tilt_y), "
                             f"got {type(out_of_plane).__name__}")
    for member in out_of_plane:
        if member not in seats:
            raise ParameterError(f"{source}: seats_out_of_plane: {member!r} has no seat in seats (give it "
                                 f"{member!r}: (-1, -1, -1) there if only its z or tilts move)")
    used: dict[int, str] = {}
    for member, dofs in seats.items():
        if member not in SEATS:
            raise ParameterError(f"{source}: seat_names: {member!r} is not a seat; the seats are {', '.join(SEATS)}")
        if len(dofs) != 3:
            raise ParameterError(f"{source}: seat_dofs of {member}: three indices (x, y, θ), got {len(dofs)}")
        oop = out_of_plane.get(member, RIGID)
        if len(oop) != 3:
            raise ParameterError(f"{source}: seat_dofs of {member}: three out-of-plane indices (z, tilt_x, tilt_y), "
                                 f"got {len(oop)}")
        if all(i == -1 for i in (*dofs, *oop)):
            raise ParameterError(f"{source}: seat_dofs of {member}: all -1, the seat has no coordinate")
        for axis, i in zip(SEAT_DIRECTIONS + SEAT_DIRECTIONS_3D, (*dofs, *oop)):
            if i == -1:
                continue
            if not 0 <= i < n:
                raise ParameterError(f"{source}: seat_dofs of {member} ({axis}): index {i} outside 0 .. {n - 1}")
            if i in used:
                raise ParameterError(f"{source}: seat_dofs: coordinate {i} is both {used[i]} and {member} {axis}")
            used[i] = f"{member} {axis}"
    if ring_bolts is not None:
        _check_ring_bolts(ring_bolts, n, seats, used, source)


def _check_ring_bolts(rows, n: int, seats: dict, used: dict, source: str) -> None:
    """The per-bolt seats (S, 2, n): at least 3 bolts, finite, each bolt on some coordinate, none on a
    central member's seat coordinate, and not with the ring's whole seat."""
    if not isinstance(rows, np.ndarray) or rows.ndim != 3 or rows.shape[1:] != (2, n) or rows.shape[0] < 3:
        shape = getattr(rows, "shape", type(rows).__name__)
        raise ParameterError(f"{source}: ring_bolt_rows / seat_names {RING_BOLT_PREFIX}*: per-bolt seats must be "
                             f"(S, 2, {n}) with S >= 3 bolts (x, y of each bolt's housing end per housing "
                             f"coordinate), got shape {shape}")
    if not np.issubdtype(rows.dtype, np.floating) or not np.isfinite(rows).all():
        raise ParameterError(f"{source}: ring_bolt_rows: must hold finite numbers")
    if "ring" in seats:
        raise ParameterError(f"{source}: seat_names: 'ring' and per-bolt seats ({RING_BOLT_PREFIX}0 ..) together; "
                             f"the bolts' seats replace the ring's whole seat: give one or the other")
    for b in range(rows.shape[0]):
        if not np.any(rows[b]):
            raise ParameterError(f"{source}: seat_dofs of {RING_BOLT_PREFIX}{b}: all -1, the bolt's seat has no "
                                 f"coordinate")
    on_seat = [i for i in np.flatnonzero(np.any(rows != 0.0, axis=(0, 1))) if int(i) in used]
    if on_seat:
        i = int(on_seat[0])
        raise ParameterError(f"{source}: seat_dofs: coordinate {i} is both {used[i]} and a ring bolt's seat")


def load_superelement(path: str | os.PathLike) -> SuperElement:
    """Read a super-element file (module docstring); ParameterError naming the file and the array."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ParameterError(f"{path}: is a folder; give a super-element file (.npz)")
    if not os.path.isfile(path):
        raise ParameterError(f"{path}: no such super-element file")
    # an .npz is a zip archive; anything else (a text file, a lone .npy array) would get numpy's
    # words about pickles or an array where the arrays' archive belongs
    if not zipfile.is_zipfile(path):
        raise ParameterError(f"{path}: not a .npz super-element file (not a zip archive of arrays as "
                             f"numpy.savez writes; docs/housing.md 'The file')")
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{path}: not a .npz super-element file ({exc})") from None
    with data:
        missing = [k for k in ("mass", "stiffness", "seat_names", "seat_dofs") if k not in data.files]
        if missing:
            raise ParameterError(f"{path}: missing array(s) {', '.join(missing)} (has {', '.join(data.files) or 'none'})")
        names = [str(s) for s in np.atleast_1d(data["seat_names"])]
        dofs = np.atleast_2d(data["seat_dofs"])
        if not np.issubdtype(dofs.dtype, np.integer):
            raise ParameterError(f"{path}: seat_dofs: must be integers, got {dofs.dtype}")
        if dofs.ndim != 2 or dofs.shape[0] != len(names) or dofs.shape[1] not in (3, 6):
            raise ParameterError(f"{path}: seat_dofs: shape must be ({len(names)}, 3) (x, y, θ) or ({len(names)}, 6) "
                                 f"(x, y, θ, z, tilt_x, tilt_y) for {len(names)} seat_names, got {dofs.shape}")
        if len(set(names)) != len(names):
            raise ParameterError(f"{path}: seat_names: a seat is named twice ({', '.join(names)})")
        desc = str(data["description"]) if "description" in data.files else ""
        rows = {m: tuple(int(i) for i in row) for m, row in zip(names, dofs)}
        mass, stiffness = np.array(data["mass"], dtype=float), np.array(data["stiffness"], dtype=float)
        bolt_names = [m for m in names if m.startswith(RING_BOLT_PREFIX)]
        bolts = _bolt_seats(path, {m: rows.pop(m) for m in bolt_names}, mass.shape[0]) if bolt_names else None
        if "ring_bolt_rows" in data.files:
            if bolts is not None:
                raise ParameterError(f"{path}: ring_bolt_rows and seat_names {bolt_names[0]} ..: per-bolt seats "
                                     f"given twice; give one of them")
            bolts = np.array(data["ring_bolt_rows"])
            if not np.issubdtype(bolts.dtype, np.number):
                raise ParameterError(f"{path}: ring_bolt_rows: must hold numbers, got {bolts.dtype}")
            bolts = bolts.astype(float)
        return SuperElement(mass, stiffness, {m: r[:3] for m, r in rows.items()}, path, desc,
                            {m: r[3:] for m, r in rows.items()} if dofs.shape[1] == 6 else {}, bolts)


def _bolt_seats(path: str, named: dict, n: int) -> np.ndarray:
    """The (S, 2, n) rows of the index form: seat_names ring_bolt_0 .. ring_bolt_{S-1}, each seat_dofs
    row (i_x, i_y, -1[, -1, -1, -1]); ParameterError naming the file and the array."""
    count = len(named)
    want = {f"{RING_BOLT_PREFIX}{b}" for b in range(count)}
    if set(named) != want:
        odd = sorted(set(named) - want)
        raise ParameterError(f"{path}: seat_names: {count} per-bolt seats must be {RING_BOLT_PREFIX}0 .. "
                             f"{RING_BOLT_PREFIX}{count - 1} (bolt b at the [elastic_ring] angle support_angle + "
                             f"2 pi b / S), got {', '.join(odd)}")
    rows = np.zeros((count, 2, n))
    used: dict[int, str] = {}
    for b in range(count):
        name = f"{RING_BOLT_PREFIX}{b}"
        dofs = named[name]
        if any(i != -1 for i in dofs[2:]):
            raise ParameterError(f"{path}: seat_dofs of {name}: a bolt's seat is a point, x and y only (theta"
                                 f"{' and z, tilts' if len(dofs) == 6 else ''} must be -1), got {list(dofs)}")
        for axis, i in enumerate(dofs[:2]):
            if i == -1:
                continue
            if not 0 <= i < n:
                raise ParameterError(f"{path}: seat_dofs of {name} ({'xy'[axis]}): index {i} outside 0 .. {n - 1}")
            if i in used:
                raise ParameterError(f"{path}: seat_dofs: coordinate {i} is both {used[i]} and {name} {'xy'[axis]}")
            used[i] = f"{name} {'xy'[axis]}"
            rows[b, axis, i] = 1.0
    return rows


def save_superelement(path: str | os.PathLike, se: SuperElement) -> None:
    """Write ``se`` as a super-element file: seat_dofs (k, 6) if it has out-of-plane seats, else (k, 3);
    per-bolt seats as seat_names ring_bolt_<b> when each bolt's x and y is one coordinate (or rigid),
    else as the array ring_bolt_rows."""
    names = list(se.seats)
    rows = [se.seat6(m) if se.seats_out_of_plane else tuple(se.seats[m]) for m in names]
    extra = {}
    if se.ring_bolts is not None:
        index_form = _bolt_indices(se.ring_bolts)
        if index_form is None:
            extra["ring_bolt_rows"] = se.ring_bolts
        else:
            pad = (-1,) * (4 if se.seats_out_of_plane else 1)
            names += [f"{RING_BOLT_PREFIX}{b}" for b in range(len(index_form))]
            rows += [tuple(ij) + pad for ij in index_form]
    np.savez(path, mass=se.mass, stiffness=se.stiffness, seat_names=np.array(names),
             seat_dofs=np.array(rows, dtype=np.int64).reshape(len(rows), -1), description=np.array(se.description),
             **extra)


def _bolt_indices(rows: np.ndarray) -> list | None:
    """[(i_x, i_y)] per bolt when every row is a unit vector (or zero: -1) on a coordinate of its own;
    else None."""
    out, seen = [], set()
    for bolt in rows:
        ij = []
        for row in bolt:
            nz = np.flatnonzero(row)
            if len(nz) == 0:
                ij.append(-1)
            elif len(nz) == 1 and row[nz[0]] == 1.0 and int(nz[0]) not in seen:
                seen.add(int(nz[0]))
                ij.append(int(nz[0]))
            else:
                return None
        out.append(tuple(ij))
    return out


def craig_bampton(mass: np.ndarray, stiffness: np.ndarray, boundary, n_modes: int):
    """(M_r, K_r, T): the Craig–Bampton reduction of a full model onto its ``boundary``
    coordinates (kept physical, first, in the given order) and the ``n_modes`` lowest
    fixed-interface modes (mass-normalised, after them); q_full = T q_reduced.  A repeated mode
    at the cut is kept whole (so ``n_modes`` may grow by its multiplicity less one).

    The static constraint modes make the reduced model exact in statics at the boundary (Guyan);
    the fixed-interface modes make it exact in dynamics as ``n_modes`` reaches the interior
    count, and every reduced frequency is an upper bound of the full one (Rayleigh–Ritz)."""
    n = mass.shape[0]
    b = np.asarray(boundary, dtype=int)
    if b.ndim != 1 or len(set(b.tolist())) != len(b) or (b < 0).any() or (b >= n).any():
        raise ParameterError(f"boundary: distinct coordinate indices in 0 .. {n - 1}")
    interior = np.setdiff1d(np.arange(n), b)
    if not 0 <= n_modes <= len(interior):
        raise ParameterError(f"n_modes: 0 .. {len(interior)} (the interior coordinates), got {n_modes}")
    K_ii = stiffness[np.ix_(interior, interior)]
    K_ib = stiffness[np.ix_(interior, b)]
    M_ii = mass[np.ix_(interior, interior)]
    try:
        psi = -scipy.linalg.solve(K_ii, K_ib, assume_a="sym")
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgError):
        raise ModelError("the interior is not held by the boundary (K_ii singular): choose boundary "
                         "coordinates that fix the rigid-body motion") from None
    if n_modes:
        # a repeated mode cut in half would make a symmetric housing anisotropic: keep its group whole
        extra = min(len(interior), n_modes + 8)
        w2, phi = scipy.linalg.eigh(K_ii, M_ii, subset_by_index=[0, extra - 1])
        while n_modes < extra and abs(w2[n_modes] - w2[n_modes - 1]) <= DEGENERATE_CUT * abs(w2[n_modes - 1]):
            n_modes += 1
        phi = phi[:, :n_modes]
    else:
        phi = np.zeros((len(interior), 0))
    T = np.zeros((n, len(b) + n_modes))
    T[b, np.arange(len(b))] = 1.0
    T[np.ix_(interior, np.arange(len(b)))] = psi
    T[np.ix_(interior, len(b) + np.arange(n_modes))] = phi
    Mr, Kr = T.T @ mass @ T, T.T @ stiffness @ T
    return 0.5 * (Mr + Mr.T), 0.5 * (Kr + Kr.T), T


@dataclass(frozen=True)
class HousingModel:
    """The lumped model's coordinates followed by the super-element's, at zero carrier speed."""

    lumped: LumpedModel
    housing: SuperElement
    mass: np.ndarray          # kg
    stiffness: np.ndarray     # N/m

    @property
    def n_lumped(self) -> int:
        return self.lumped.n_dof

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    def labels(self) -> list[str]:
        return dof_labels(self.lumped.n_planets) + [f"housing_{i}" for i in range(self.housing.n_dof)]


def _spring(K: np.ndarray, i: int, j: int, k: float, scale: float = 1.0) -> None:
    """k (q_i - scale q_j)² / 2 into K."""
    K[i, i] += k
    K[i, j] -= k * scale
    K[j, i] -= k * scale
    K[j, j] += k * scale * scale


def coupled_blocks(housing: SuperElement, mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M, K) of a gear-set model (``mass``, ``stiffness``) with the housing's coordinates after its
    own, uncoupled: the caller moves the seated supports onto the seats (having called check_seats
    before building its model)."""
    nl, nh = mass.shape[0], housing.n_dof
    K = np.zeros((nl + nh, nl + nh))
    K[:nl, :nl] = stiffness
    K[nl:, nl:] = housing.stiffness
    M = np.zeros_like(K)
    M[:nl, :nl] = mass
    M[nl:, nl:] = housing.mass
    return M, K


def check_seats(gs: GearSet, housing, ring_supports: int | None = None) -> None:
    """ParameterError unless ``housing`` is a SuperElement whose seats ``gs`` can sit on (no carrier
    seat when the carrier's bearing sits in the ring; per-bolt seats only under an elastic ring on
    as many bolts: ``ring_supports``, None for the rigid ring's models)."""
    if not isinstance(housing, SuperElement):
        raise ParameterError(f"housing: must be a SuperElement (load_superelement(path) reads one), got "
                             f"{type(housing).__name__}")
    problem = ring_bolts_problem(gs, housing, ring_supports)
    if problem:
        raise ParameterError(problem)
    if "carrier" in housing.seats and gs.params.members["carrier"].settings["bearing_to"] == "ring":
        raise ParameterError(f"{housing.source}: seat 'carrier': {gs.name}'s carrier bearing goes to the ring "
                             f"([carrier] bearing_to = \"ring\"), not to the housing; leave the carrier out of "
                             f"seat_names")


def ring_bolts_problem(gs: GearSet, housing: SuperElement, ring_supports: int | None) -> str | None:
    """Why ``housing``'s per-bolt seats cannot carry ``gs``'s ring (None: they can, or there are none):
    they need the elastic ring on exactly as many bolts (``ring_supports``; None: a rigid-ring model)."""
    s = housing.n_ring_bolts
    if not s or s == ring_supports:
        return None
    if ring_supports is None:
        return (f"{housing.source}: seat_names {RING_BOLT_PREFIX}0 ..: per-bolt seats carry the elastic ring's "
                f"bolts ([ring] model = \"elastic\", [elastic_ring] supports = {s}; modal: --elastic-ring); this "
                f"model has the rigid ring")
    return (f"{housing.source}: seat_names {RING_BOLT_PREFIX}0 ..: {s} per-bolt seats, but {gs.name}'s "
            f"[elastic_ring] supports is {ring_supports}; the count must equal supports")


def build_housing_model(gs: GearSet, housing: SuperElement) -> HousingModel:
    """The lumped model with the seated members' bearings moved from ground to their seats."""
    check_seats(gs, housing)
    lumped = build_model(gs)
    M, K = coupled_blocks(housing, lumped.mass, lumped.stiffness)
    nl = lumped.n_dof
    for member, (ix, iy, it) in housing.seats.items():
        d = gs.members[member]
        kx, ky = d.bearing_stiffness_N_per_m
        for axis, (i_seat, k, scale) in enumerate(((ix, kx, 1.0), (iy, ky, 1.0),
                                                   (it, d.torsional_stiffness_N_per_m, d.radius_m))):
            if i_seat == -1:
                continue
            i = central_index(member, axis)
            K[i, i] -= k           # the spring to ground ...
            _spring(K, i, nl + i_seat, k, scale)   # ... now to the seat (u = r θ: the seat's θ scaled by r)
    return HousingModel(lumped, housing, M, 0.5 * (K + K.T))


@dataclass(frozen=True)
class HousingMode:
    frequency_hz: float
    kind: str                 # "housing" (HOUSING_KIND_SHARE), else the gear set's kind (physics/modal.py)
    multiplicity: int
    housing_share: float      # share of the kinetic energy in the housing coordinates
    shapes: np.ndarray

    def to_json(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "kind": self.kind, "multiplicity": self.multiplicity,
                "housing_share": self.housing_share}


def housing_modes(model: HousingModel) -> list[HousingMode]:
    """Coupled modes at zero carrier speed, repeated modes grouped."""
    zero = np.zeros_like(model.mass)
    freqs, vecs = eigen_frequencies(model.mass, model.stiffness, zero, zero, 0.0,
                                    what="the coupled gear-set and housing stiffness")
    nl = model.n_lumped
    out = []
    for g in group_degenerate(freqs):
        shapes = normalised_shapes(vecs[:, g])
        ke = np.einsum("ij,ik,kj->j", shapes, model.mass, shapes)
        ke_h = np.einsum("ij,ik,kj->j", shapes[nl:], model.mass[nl:, nl:], shapes[nl:])
        share = float(np.sum(ke_h) / np.sum(ke))
        kind = "housing" if share >= HOUSING_KIND_SHARE else shape_kind(model.lumped, shapes[:nl])
        out.append(HousingMode(float(np.mean(freqs[g])), kind, len(g), share, shapes))
    return out


PLANAR_SIX_DIRECTION_NOTE = ("the seats' z, tilt_x, tilt_y are not coupled by the planar model (it has no axial or "
                             "tilting bearing): those housing coordinates are free here; --3d couples them")


def housing_json(housing: SuperElement, six_directions: bool = False) -> dict:
    """The housing's part of a modal report: its file, description, size and seats (each seat's
    coordinate indices; ``six_directions``: all six, z and tilts too, when the file has them)."""
    six = six_directions and housing.seats_out_of_plane
    out = {"source": housing.source, "description": housing.description, "dof": housing.n_dof,
           "seats": {m: list(housing.seat6(m)) if six else list(v) for m, v in housing.seats.items()}}
    if housing.n_ring_bolts:
        out["ring_bolts"] = housing.n_ring_bolts
    return out


def housing_report(gs: GearSet, housing: SuperElement) -> dict:
    model = build_housing_model(gs, housing)
    out = {"housing": housing_json(housing),
           "dof": model.n_dof,
           "modes": [m.to_json() for m in housing_modes(model)]}
    if housing.six_directions:
        out["note"] = PLANAR_SIX_DIRECTION_NOTE
    return out


def torsional_stiffness_annulus_Nm_per_rad(shear_modulus_Pa: float, thickness_m: float,
                                           inner_radius_m: float, outer_radius_m: float) -> float:
    """Exact plane-stress torsional stiffness of an annulus, outer edge fixed, a rigid inner bore
    turned by θ: u_θ = A r + B / r with u_θ(b) = 0 and u_θ(a) = a θ gives the shear stress
    τ = 2 G B / r² = M / (2π r² t), so M / θ = 4π G t / (1/a² − 1/b²).  The FE example's check."""
    a, b = inner_radius_m, outer_radius_m
    return 4.0 * math.pi * shear_modulus_Pa * thickness_m / (1.0 / a ** 2 - 1.0 / b ** 2)
