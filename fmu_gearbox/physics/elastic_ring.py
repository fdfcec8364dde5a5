"""The ring gear as a thin elastic ring coupled to the planar lumped model (modal analysis).

Formulation (after Wu & Parker 2008, "Modal properties of planetary gears with an elastic
continuum ring gear", J. Appl. Mech. 75, 031014, and Parker & Wu 2010, "Vibration modes of
planetary gears with unequally spaced planets and an elastic ring gear", J. Sound Vib. 329,
2265-2275; derived again here, docs/elastic-ring.md):

Ring.  A thin circular ring of neutral-axis radius R (Euler-Bernoulli curved beam, in-plane).  At
angle theta (carrier frame, the angle of the planet positions psi_n) the neutral axis moves
radially outward by w(theta) and tangentially (in the sense of increasing theta) by v(theta).
Membrane strain and change of curvature (Love's thin-ring kinematics):

    eps = (v' + w) / R        kappa = (v' - w'') / R^2          (' = d/dtheta)
    V = 1/2 int (EA eps^2 + EI kappa^2) R dtheta,     T = 1/2 int mu (w_t^2 + v_t^2) R dtheta

with mu the mass per unit length.  A harmonic n (w = W cos n theta, v = V sin n theta, or the
sin/-cos pair turned by a quarter wave) decouples exactly; per unit of the common factor pi R:

    K_n = EA/R^2 [[1, n], [n, n^2]] + EI/R^4 [[n^4, n^3], [n^3, n^2]],     M_n = mu I

so each n >= 2 has a bending branch and an extensional branch (each a degenerate cos/sin pair);
n = 1 has a rigid translation and an extensional pair; n = 0 a rigid rotation and the breathing
mode omega^2 = EA / (mu R^2) = E / (rho R^2).  The bending branch tends, for a thin ring
(EA R^2 / EI -> infinity: the inextensional limit nV = -W), to

    omega_n^2 = EI / (mu R^4) * n^2 (n^2 - 1)^2 / (n^2 + 1)

These are the exact free modes of the thin-ring equations, not an approximation of them: the
modal expansion below is in these modes, truncated at the highest nodal diameter ``n_max``
(the convergence option).  A radial point load's bending compliance converges like n_max^-3;
the coupled frequencies like 1/n_max, as a point spring also strains the rim (extensional
modes, stiffness ~ EA n^2) and the tooth sits off the neutral axis (u_t holds z w').

Coupling.  The ring's rigid-body motion stays the lumped model's x_r, y_r, u_r (physics/model.py:
u_r = r_br theta_r), with the lumped ring's mass and inertia; the elastic deformation adds one
coordinate q_k per free elastic mode (unit modal mass, modal stiffness omega_k^2).  The free
elastic modes of a uniform ring are orthogonal to its rigid-body motions in mass and stiffness,
so the two parts couple only through the meshes and the supports.  A tooth's contact point sits
on the operating pitch circle r_w = r_br / cos(alpha_r), a radial offset z = r_w - R from the
neutral axis; plane sections give its displacement

    radial w,   tangential u_t = v (1 + z/R) - z w' / R

(a rigid rotation gives u_t = r_w theta exactly).  The ring's share of the ring-planet mesh
deflection at planet n is the displacement along the line of action,

    drive side   u_t(psi_n) cos(alpha_r) - w(psi_n) sin(alpha_r)
    back side    u_t(psi_n) cos(alpha_r) + w(psi_n) sin(alpha_r)

which for a rigid ring is the lumped model's -x_r sin psi_rn + y_r cos psi_rn + u_r.  Supports:
``supports`` = S >= 3 equally spaced bolts on the neutral axis with a radial and a tangential
spring each replace the ring's lumped bearing and torsional support; S = 0 keeps the lumped
support on the ring's rigid-body motion (a ring held as a whole, e.g. by a soft spline that does
not resist ovalling).  As E grows the elastic coordinates stiffen out of the low modes and the
model becomes the rigid-ring model (exactly the same matrices for the rigid part).

Assumptions and limits: in-plane only; thin ring (shear and rotary inertia of the rim neglected,
h/R small); teeth add mass (the annulus from the pitch circle to the outer radius, spread on the
neutral axis) but no stiffness; supports on the neutral axis.  At carrier speed the planets move
along the ring: a constant-matrix modal model holds them at their frozen positions, with the
lumped model's gyroscopic and centripetal terms.

A turning ring (``ring_speed_rad_s``: a star or differential arrangement, the ring an input or
output member).  In the ring's own frame turning at Omega, a material point's velocity is
(w_t - Omega v, v_t + Omega (R + w)); its kinetic energy adds the Coriolis (gyroscopic) term
Omega mu (v_t w - w_t v) and the centripetal term Omega^2 mu ((R + w)^2 + v^2) / 2, and the
steady hoop tension N0 = mu Omega^2 R^2 of the spinning rim adds the geometric stiffness
N0 psi^2 / 2 of the section's rotation psi = (w' - v) / R.  Per harmonic n (per unit pi R mu, in
the amplitudes (W, V) of either orientation) the stiffness gains Omega^2 [[n^2 - 1, n], [n, 0]]
(softening -Omega^2 I plus stiffening [[n^2, n], [n, 1]]), the cos and sin orientations couple
through 2 Omega [[0, 1], [1, 0]] (skew between them), and the breathing mode carries the
centrifugal load Omega^2 R (its static expansion).  In the inextensional limit these give the
forward and backward waves of Bryan (1890) and Endo et al. (1984, J. Sound Vib. 92):

    omega_fwd,bwd = sqrt(omega_n^2 + Omega^2 n^2 (n^2 - 1)^2 / (n^2 + 1)^2) -+ 2 n Omega / (n^2 + 1)

in the ring's frame (the wave travelling with the rotation the lower), omega +- n Omega in the
housing's.  ``turning_ring_terms`` gives G, C, f in the modal coordinates; ``turning_ring_waves``
the free turning ring's waves; ``elastic_ring_modes(..., ring_speed_rad_s=...)`` the coupled
model's.  The ring's speed is taken as given: the deformation's feedback on the ring's own
rotation (its angular momentum and inertia change, relative order w/R) is left out.  docs/elastic-ring.md
derives all of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, number_argument
from .gearset import require_gearset
from .modal import eigen_frequencies, group_degenerate
from .params import MAX_RING_NODAL_DIAMETERS
from .model import CENTRAL, LumpedModel, build_model, central_index, planet_index

# A mode-shape component below this fraction of the largest one counts as zero.
SHAPE_TOLERANCE = 1e-6
# (repeated and rigid-body modes: physics/modal.py's tolerances, shared by every modal model)
# A mode names its ring family (n-nodal-diameter bending ...) when at least this share of its
# kinetic energy is in the ring's deformation: below it the ring only follows the gears.
RING_FAMILY_SHARE = 0.01


# -- the free ring ------------------------------------------------------------------------------

@dataclass(frozen=True)
class RingSection:
    """The thin ring's own data, SI units."""

    radius_m: float                  # R, neutral axis (centroid of the rim section)
    youngs_modulus_Pa: float         # E
    area_m2: float                   # A of the rim section (extension)
    second_moment_m4: float          # I of the rim section about its axial axis (in-plane bending)
    mass_per_length_kg_per_m: float  # mu (rim and teeth)

    def __post_init__(self):
        for name in ("radius_m", "youngs_modulus_Pa", "area_m2", "second_moment_m4", "mass_per_length_kg_per_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(f"RingSection {name}: must be a finite number > 0, got {value!r}")

    @classmethod
    def rectangular(cls, radius_m: float, thickness_m: float, width_m: float, youngs_modulus_Pa: float,
                    density_kg_per_m3: float) -> "RingSection":
        """A rim of rectangular section h x b: A = b h, I = b h^3 / 12, mu = rho A."""
        area = thickness_m * width_m
        return cls(radius_m, youngs_modulus_Pa, area, width_m * thickness_m ** 3 / 12.0, density_kg_per_m3 * area)


@dataclass(frozen=True)
class RingMode:
    """One free elastic mode of the ring: w = W c(n theta), v = V s(n theta), unit modal mass.

    orientation "cos": w = W cos n theta, v = V sin n theta;  "sin": w = W sin n theta,
    v = -V cos n theta (the same mode turned by a quarter wave).  n = 0: w = W, v = 0."""

    n: int
    branch: str          # "bending" | "extensional" (n = 0: "breathing")
    orientation: str     # "cos" | "sin"
    omega_rad_s: float
    W: float             # m per unit modal coordinate (m sqrt(kg))
    V: float

    def radial(self, theta) -> np.ndarray:
        c, s = np.cos(self.n * np.asarray(theta)), np.sin(self.n * np.asarray(theta))
        return self.W * (c if self.orientation == "cos" else s)

    def tangential(self, theta) -> np.ndarray:
        c, s = np.cos(self.n * np.asarray(theta)), np.sin(self.n * np.asarray(theta))
        return self.V * (s if self.orientation == "cos" else -c)

    def radial_slope(self, theta) -> np.ndarray:
        """dw/dtheta."""
        c, s = np.cos(self.n * np.asarray(theta)), np.sin(self.n * np.asarray(theta))
        return self.n * self.W * (-s if self.orientation == "cos" else c)


def harmonic_matrices(ring: RingSection, n: int) -> tuple[np.ndarray, float]:
    """(K_n per unit length [N/m^2], mu [kg/m]) of harmonic n in the amplitudes (W, V)."""
    R, E = ring.radius_m, ring.youngs_modulus_Pa
    ea, ei = E * ring.area_m2 / R ** 2, E * ring.second_moment_m4 / R ** 4
    k = ea * np.array([[1.0, n], [n, n * n]]) + ei * np.array([[n ** 4, n ** 3], [n ** 3, n * n]])
    return k, ring.mass_per_length_kg_per_m


def free_ring_modes(ring: RingSection, max_nodal_diameter: int) -> list[RingMode]:
    """The free ring's elastic modes with n = 0 .. max_nodal_diameter (rigid-body motions left
    out), each with unit modal mass: 1 breathing, 2 extensional (n = 1), 4 per n >= 2."""
    if not (isinstance(max_nodal_diameter, int) and not isinstance(max_nodal_diameter, bool)
            and max_nodal_diameter >= 1):
        raise ParameterError(f"max_nodal_diameter: must be an integer >= 1, got {max_nodal_diameter!r}")
    R, mu = ring.radius_m, ring.mass_per_length_kg_per_m
    out = [RingMode(0, "breathing", "cos", math.sqrt(ring.youngs_modulus_Pa * ring.area_m2 / (mu * R * R)),
                    1.0 / math.sqrt(2 * math.pi * R * mu), 0.0)]
    for n in range(1, max_nodal_diameter + 1):
        k, _ = harmonic_matrices(ring, n)
        w2, vec = np.linalg.eigh(k / mu)     # unit vectors, ascending: bending first
        branches = (("extensional", 1),) if n == 1 else (("bending", 0), ("extensional", 1))
        for branch, j in branches:
            W, V = vec[:, j] / math.sqrt(math.pi * R * mu)  # modal mass pi R mu (W^2 + V^2) = 1
            if W < 0:
                W, V = -W, -V
            for orientation in ("cos", "sin"):
                out.append(RingMode(n, branch, orientation, math.sqrt(max(w2[j], 0.0)), float(W), float(V)))
    return out


def inextensional_bending_frequency_rad_s(ring: RingSection, n: int) -> float:
    """The classic thin-ring bending frequency sqrt(EI/(mu R^4)) n (n^2-1) / sqrt(n^2+1)."""
    return (math.sqrt(ring.youngs_modulus_Pa * ring.second_moment_m4 / (ring.mass_per_length_kg_per_m
                                                                        * ring.radius_m ** 4))
            * n * (n * n - 1) / math.sqrt(n * n + 1))


# -- the turning ring ------------------------------------------------------------------------------

def _speed_argument(value, argument: str) -> float:
    """A ring speed [rad/s]: a finite number (a NaN would turn every frequency into NaN silently)."""
    x = number_argument(value, argument)
    if not math.isfinite(x):
        raise ParameterError(f"{argument}: must be a finite speed [rad/s], got {x!r}")
    return x


def turning_ring_terms(ring: RingSection, modes_) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(G, C, f) of the ring turning at Omega about its axis, in its own frame, in the modal
    coordinates of ``modes_`` (free_ring_modes' modes, any subset, any order):

        q'' + Omega G q' + (diag omega^2 + Omega^2 C) q = Omega^2 f + (mesh and support forces)

    G (skew, 1): the Coriolis coupling of the cos and sin orientations of one nodal diameter;
    C (symmetric, 1): the hoop tension's stiffening minus the centripetal softening, coupling the
    bending and extensional branches of one orientation; f [m sqrt(kg), per unit Omega^2]: the
    centrifugal load, on the breathing mode only.  Module docstring and
    docs/elastic-ring.md ("A turning ring") derive them."""
    R, mu = ring.radius_m, ring.mass_per_length_kg_per_m
    k = len(modes_)
    G, C, f = np.zeros((k, k)), np.zeros((k, k)), np.zeros(k)
    for a, ma in enumerate(modes_):
        if ma.n == 0:
            # w = W uniform: the integrals over the circle are 2 pi, the section does not rotate
            f[a] = 2.0 * math.pi * mu * R * R * ma.W
        for b, mb in enumerate(modes_):
            if mb.n != ma.n:
                continue
            n = ma.n
            if n == 0:
                C[a, b] = -2.0 * math.pi * R * mu * ma.W * mb.W
                continue
            pa, pb = np.array([ma.W, ma.V]), np.array([mb.W, mb.V])
            if ma.orientation == mb.orientation:
                C[a, b] = math.pi * R * mu * pa @ np.array([[n * n - 1.0, n], [n, 0.0]]) @ pb
            else:
                g = 2.0 * math.pi * R * mu * (pa[0] * pb[1] + pa[1] * pb[0])
                G[a, b] = g if ma.orientation == "cos" else -g
    return G, C, f


@dataclass(frozen=True)
class RingWave:
    """One travelling wave of the free ring turning at Omega: its nodal diameter, branch, the
    direction it travels in the ring's frame ("forward": with the rotation, "backward": against
    it, "standing" for n = 0 or at rest) and its frequency in the ring's frame and the housing's."""

    n: int
    branch: str
    direction: str
    ring_frame_hz: float
    housing_frame_hz: float


def turning_ring_waves(ring: RingSection, n: int, ring_speed_rad_s: float) -> list[RingWave]:
    """The free thin ring's waves of nodal diameter n when it turns at ``ring_speed_rad_s``
    (turning_ring_terms on harmonic n's free modes; exact for the thin-ring equations, the
    extension included), lowest first."""
    if not (isinstance(n, int) and not isinstance(n, bool) and n >= 0):
        raise ParameterError(f"n: must be an integer >= 0, got {n!r}")
    om = _speed_argument(ring_speed_rad_s, "ring_speed_rad_s")
    modes_ = [m for m in free_ring_modes(ring, max(n, 1)) if m.n == n]
    G, C, _ = turning_ring_terms(ring, modes_)
    k = len(modes_)
    K = np.diag([m.omega_rad_s ** 2 for m in modes_]) + om * om * C
    A = np.block([[np.zeros((k, k)), np.eye(k)], [-K, -om * G]])
    lam, vec = np.linalg.eig(A)
    keep = np.argsort(-lam.imag)[:k]   # e^(i w t), w > 0: one of each pair
    out = []
    for i in keep:
        w, x = float(lam[i].imag), vec[:k, i]
        # radial amplitudes of the cos n theta and sin n theta parts: a forward wave
        # cos(n theta - w t) has a_sin = -i a_cos
        a_c = sum(x[j] * m.W for j, m in enumerate(modes_) if m.orientation == "cos")
        a_s = sum(x[j] * m.W for j, m in enumerate(modes_) if m.orientation == "sin")
        spin = float(np.imag(np.conj(a_c) * a_s))
        scale = abs(a_c) ** 2 + abs(a_s) ** 2
        if n == 0 or om == 0.0 or abs(spin) <= 1e-9 * scale:
            direction, housing = "standing", abs(w)
        elif spin < 0:
            direction, housing = "forward", abs(w + n * om)
        else:
            direction, housing = "backward", abs(w - n * om)
        share = {}
        for j, m in enumerate(modes_):
            share[m.branch] = share.get(m.branch, 0.0) + abs(x[j]) ** 2
        branch = max(share, key=share.get)
        out.append(RingWave(n, branch, direction, w / (2 * math.pi), housing / (2 * math.pi)))
    return sorted(out, key=lambda r: r.ring_frame_hz)


def bryan_wave_frequencies_rad_s(ring: RingSection, n: int, ring_speed_rad_s: float) -> tuple[float, float]:
    """(forward, backward) ring-frame frequencies of the inextensional thin ring's n-node bending
    waves turning at Omega (Bryan 1890; Endo et al. 1984, J. Sound Vib. 92):
    sqrt(omega_n^2 + Omega^2 n^2 (n^2-1)^2 / (n^2+1)^2) -+ 2 n Omega / (n^2 + 1)."""
    om = _speed_argument(ring_speed_rad_s, "ring_speed_rad_s")
    w0 = inextensional_bending_frequency_rad_s(ring, n)
    root = math.sqrt(w0 * w0 + (om * n * (n * n - 1) / (n * n + 1)) ** 2)
    split = 2.0 * n * om / (n * n + 1)
    return root - split, root + split


# -- the ring of a gear set -----------------------------------------------------------------------

@dataclass(frozen=True)
class ElasticRingData:
    """What the elastic ring of a gear set is made of, resolved from [elastic_ring] and defaults."""

    section: RingSection
    pitch_radius_m: float            # r_w, where the mesh acts (operating pitch circle)
    supports: int                    # 0 (lumped support on the rigid-body motion) or S >= 3 bolts
    support_radial_N_per_m: float
    support_tangential_N_per_m: float
    support_angles_rad: tuple
    nodal_diameters: int
    derived: tuple                   # (key, value, unit, how) of every value not in the file
    support_radial_damping_N_s_per_m: float = 0.0       # each bolt's dampers (0 with supports = 0)
    support_tangential_damping_N_s_per_m: float = 0.0

    def rigid_equivalent_supports(self, ring_base_radius_m: float) -> tuple[float, float]:
        """(translational N/m, torsional in u_r = r_br theta N/m) of the bolts on a rigid ring:
        S (k_rad + k_tan) / 2 and S k_tan R^2 / r_br^2 (for S >= 3 equally spaced)."""
        s, R = self.supports, self.section.radius_m
        return (0.5 * s * (self.support_radial_N_per_m + self.support_tangential_N_per_m),
                s * self.support_tangential_N_per_m * R * R / ring_base_radius_m ** 2)

    def rigid_equivalent_dampers(self) -> tuple[float, float]:
        """(translational N s/m, torsional N m s/rad) of the bolts' dampers on a rigid ring:
        S (c_r + c_t) / 2 and S c_t R^2 (for S >= 3 equally spaced), what the C model adds to the
        ring's lumped dampers (gm_model.c)."""
        s, R = self.supports, self.section.radius_m
        c_r, c_t = self.support_radial_damping_N_s_per_m, self.support_tangential_damping_N_s_per_m
        return 0.5 * s * (c_r + c_t), s * c_t * R * R


# A rim derived from [ring] outer_diameter_mm thinner than this share of the teeth's whole depth
# (2.25 normal modules) is refused: below it the teeth stand more than twice as tall as the rim
# they ride on, where the thin-ring model (teeth as mass on the rim's neutral axis, no stiffness
# of their own, no local bending at the roots) is no longer the ring the file means -- the
# backup ratio of the gear-rating standards' rim-thickness factors.  It is reached by accident:
# a helix set on a preset whose outer diameter is a fixed number enlarges the transverse module
# and raises the root circle to it (peng2022-loop: 9.4 mm spur, 3.37 mm at 17 deg, 0.92 mm at
# 20 deg).  A rim given as [elastic_ring] rim_thickness_mm is taken as given.
MIN_DERIVED_BACKUP_RATIO = 0.5


def _refuse_a_rim_thinner_than_half_its_teeth(p, rim_m: float, r_out_m: float, r_root_m: float) -> None:
    """ParameterError naming both keys when the derived rim's backup ratio is below the bound."""
    depth_m = 2.25e-3 * p.module_mm
    if rim_m >= MIN_DERIVED_BACKUP_RATIO * depth_m:
        return
    beta = math.radians(p.helix_angle_deg)
    raise ParameterError(
        f"{p.origin}: [ring] outer_diameter_mm: leaves a rim of {rim_m * 1e3:.3g} mm under the teeth "
        f"(outer radius {r_out_m * 1e3:.5g} mm, root radius {r_root_m * 1e3:.5g} mm at the transverse "
        f"module {p.module_mm / math.cos(beta):.4g} mm of the {p.helix_angle_deg:g} deg helix), less than "
        f"{MIN_DERIVED_BACKUP_RATIO:g} of the teeth's whole depth {depth_m * 1e3:.3g} mm (2.25 m_n), "
        f"too thin for the thin-ring model's teeth riding on the rim.  Give the rim you mean as "
        f"[elastic_ring] rim_thickness_mm, or a larger [ring] outer_diameter_mm")


def elastic_ring_data(gs, nodal_diameters: int | None = None) -> ElasticRingData:
    """The elastic ring of a gear set: [elastic_ring] keys, with defaults from the geometry."""
    from .params import ELASTIC_RING_SECTION
    from .schema import with_defaults

    gs = require_gearset(gs, "gs")
    p = gs.params
    t = with_defaults(p.raw.get("elastic_ring", {}) or {}, ELASTIC_RING_SECTION)
    geo = gs.geometry
    derived = []
    r_root = geo.root_radius_m["ring"]
    ring_params = p.members["ring"]
    r_out = (0.5e-3 * ring_params.outer_diameter_mm if ring_params.outer_diameter_mm is not None
             else r_root + 3.0 * p.module_mm * 1e-3)
    if t["rim_thickness_mm"] is None:
        h = r_out - r_root
        if h <= 0:
            raise ParameterError(f"{p.origin}: [ring] outer_diameter_mm: leaves no rim under the teeth (outer "
                                 f"radius {r_out * 1e3:.4g} mm <= root radius {r_root * 1e3:.4g} mm); give "
                                 f"[elastic_ring] rim_thickness_mm")
        _refuse_a_rim_thinner_than_half_its_teeth(p, h, r_out, r_root)
        derived.append(("elastic_ring.rim_thickness_mm", h * 1e3, "mm", "outer radius - ring root radius"))
    else:
        h = 1e-3 * t["rim_thickness_mm"]
        r_out = r_root + h
    if t["face_width_mm"] is None:
        b = (p.face_width_mm or {}).get("ring", 10.0 * p.module_mm) * 1e-3
        derived.append(("elastic_ring.face_width_mm", b * 1e3, "mm", "the ring's face width"))
    else:
        b = 1e-3 * t["face_width_mm"]
    rho = t["density_kg_per_m3"]
    if rho is None:
        rho = p.density_kg_per_m3
        derived.append(("elastic_ring.density_kg_per_m3", rho, "kg/m^3", "[material] density"))
    E = float(t["youngs_modulus_Pa"])
    R = r_root + 0.5 * h
    r_pitch = geo.pitch_radius_m["ring"]
    # the teeth ride on the rim: their mass (annulus pitch .. root, as the derived ring mass counts
    # it) moves with the neutral axis; they add no bending or extensional stiffness
    mu = rho * b * (r_out ** 2 - r_pitch ** 2) / (2.0 * R)
    section = RingSection(R, E, b * h, b * h ** 3 / 12.0, mu)
    r_w = gs.geometry.base_radius_m["ring"] / math.cos(gs.alpha_r_rad)

    s = int(t["supports"])
    if s in (1, 2):
        raise ParameterError(f"{p.origin}: [elastic_ring] supports: must be 0 (the ring held as a whole) or at "
                             f"least 3 equally spaced supports, got {s}")
    ring = gs.members["ring"]
    k_b = 0.5 * sum(ring.bearing_stiffness_N_per_m)
    k_u = ring.torsional_stiffness_N_per_m
    r_br = gs.geometry.base_radius_m["ring"]
    k_rad = k_tan = 0.0
    angles: tuple = ()
    if s:
        k_tan = t["support_tangential_stiffness_N_per_m"]
        if k_tan is None:
            # the tangential springs carry the ring's torsional support: S k_tan R^2 = k_u r_br^2
            k_tan = k_u * r_br ** 2 / (s * R * R)
            derived.append(("elastic_ring.support_tangential_stiffness_N_per_m", k_tan, "N/m",
                            "[ring] torsional support shared out: k_u r_br^2 / (S R^2)"))
        k_rad = t["support_radial_stiffness_N_per_m"]
        if k_rad is None:
            # ... and the radial ones the rest of its bearing: S (k_rad + k_tan) / 2 = k_b, where
            # that leaves a positive share; else as stiff as the tangential ones
            k_rad = 2.0 * k_b / s - k_tan
            how = "[ring] bearing shared out: 2 k_b / S - k_tan"
            if k_rad <= 0:
                k_rad = k_tan
                how = ("as the tangential ones (the torsional support alone is stiffer than the [ring] "
                       "bearing: the rigid-ring equivalent then differs from the [ring] supports)")
            derived.append(("elastic_ring.support_radial_stiffness_N_per_m", k_rad, "N/m", how))
        if k_rad + k_tan <= 0:
            raise ParameterError(f"{p.origin}: [elastic_ring] support_radial_stiffness_N_per_m, "
                                 f"support_tangential_stiffness_N_per_m: the supports hold nothing (both 0)")
        a0 = t["support_angle_deg"]
        if a0 is None:
            first = gs.planet_angles_rad[0] + math.pi / s
            derived.append(("elastic_ring.support_angle_deg", math.degrees(first), "deg",
                            "half a support pitch after the first planet"))
        else:
            first = math.radians(a0)
        angles = tuple(first + 2 * math.pi * j / s for j in range(s))
    n_max = int(t["nodal_diameters"]) if nodal_diameters is None else nodal_diameters
    if not (isinstance(n_max, int) and not isinstance(n_max, bool) and 2 <= n_max <= MAX_RING_NODAL_DIAMETERS):
        raise ParameterError(f"nodal_diameters: must be an integer from 2 to {MAX_RING_NODAL_DIAMETERS}, "
                             f"got {n_max!r}")
    c_rad = float(t["support_radial_damping_N_s_per_m"]) if s else 0.0
    c_tan = float(t["support_tangential_damping_N_s_per_m"]) if s else 0.0
    return ElasticRingData(section, r_w, s, float(k_rad), float(k_tan), angles, n_max, tuple(derived), c_rad, c_tan)


# -- the coupled model ----------------------------------------------------------------------------

@dataclass(frozen=True)
class ElasticRingModel:
    """Matrices of the lumped model with the ring's elastic coordinates appended.

    DOF order: the lumped model's 3 (N + 3) (physics/model.py), then one modal coordinate per
    free elastic ring mode (``ring_modes``), unit modal mass [sqrt(kg) m]."""

    lumped: LumpedModel
    ring: ElasticRingData
    ring_modes: tuple
    mass: np.ndarray
    stiffness: np.ndarray
    gyroscopic: np.ndarray
    centripetal: np.ndarray
    ring_planet: np.ndarray        # drive-side mesh rows (N, n_dof), ring's elastic part included
    ring_planet_back: np.ndarray
    # the turning ring's terms (turning_ring_terms) on the elastic coordinates, (n_dof, n_dof):
    # Coriolis per unit ring speed, hoop stiffening minus centripetal softening per unit speed^2
    ring_gyroscopic: np.ndarray | None = None
    ring_spin_stiffness: np.ndarray | None = None

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def n_lumped(self) -> int:
        return self.lumped.n_dof

    @property
    def n_planets(self) -> int:
        return self.lumped.n_planets

    def labels(self) -> list[str]:
        return self.lumped.labels() + [f"ring.q{m.n}{m.branch[0]}{m.orientation[0]}" for m in self.ring_modes]

    def ring_displacement(self, q: np.ndarray, theta) -> tuple[np.ndarray, np.ndarray]:
        """(w, v) [m] of the ring's neutral axis at angles theta for a state q (rigid + elastic)."""
        theta = np.asarray(theta, dtype=float)
        xr, yr, ur = (q[central_index("ring", d)] for d in range(3))
        r_br = self.lumped.gearset.geometry.base_radius_m["ring"]
        R = self.ring.section.radius_m
        w = xr * np.cos(theta) + yr * np.sin(theta)
        v = -xr * np.sin(theta) + yr * np.cos(theta) + R * ur / r_br
        for k, m in enumerate(self.ring_modes):
            w = w + q[self.n_lumped + k] * m.radial(theta)
            v = v + q[self.n_lumped + k] * m.tangential(theta)
        return w, v


def _mesh_columns(modes_: list[RingMode], R: float, r_w: float, psi: float, alpha: float, side: float) -> np.ndarray:
    """The elastic coordinates' part of a ring-planet mesh deflection at planet angle psi
    (side +1 drive, -1 back): u_t cos alpha -+ w sin alpha at the contact point r_w."""
    z = r_w - R
    out = np.empty(len(modes_))
    for k, m in enumerate(modes_):
        w, v, dw = float(m.radial(psi)), float(m.tangential(psi)), float(m.radial_slope(psi))
        u_t = v * (1.0 + z / R) - z * dw / R
        out[k] = u_t * math.cos(alpha) - side * w * math.sin(alpha)
    return out


def build_elastic_ring_model(gs, nodal_diameters: int | None = None, planet_angles_rad=None,
                             isotropic_supports: bool = False, ring: ElasticRingData | None = None
                             ) -> ElasticRingModel:
    """The planar lumped model (physics/model.build_model) with the ring made elastic.
    ``ring`` replaces the ring data the gear set gives (elastic_ring_data), e.g. a stiffer rim."""
    gs = require_gearset(gs, "gs")
    lumped = build_model(gs, planet_angles_rad=planet_angles_rad, isotropic_supports=isotropic_supports)
    if ring is not None and not isinstance(ring, ElasticRingData):
        raise ParameterError(f"ring: must be an ElasticRingData (elastic_ring_data(gearset) makes one), got "
                             f"{type(ring).__name__}")
    data = elastic_ring_data(gs, nodal_diameters) if ring is None else ring
    rmodes = free_ring_modes(data.section, data.nodal_diameters)
    nl, ne = lumped.n_dof, len(rmodes)
    n = nl + ne
    R, r_w = data.section.radius_m, data.pitch_radius_m
    r_br = gs.geometry.base_radius_m["ring"]

    def pad(a):
        out = np.zeros((n, n))
        out[:nl, :nl] = a
        return out

    mass = pad(lumped.mass)
    mass[nl:, nl:] = np.eye(ne)
    kb = pad(lumped.bearing_stiffness)
    xr, yr, ur = (central_index("ring", d) for d in range(3))
    if data.supports:
        # the bolts replace the ring's lumped support: take out exactly what build_model put in
        kx, ky = gs.members["ring"].bearing_stiffness_N_per_m
        if isotropic_supports:
            kx = ky = 0.5 * (kx + ky)
        kb[xr, xr] -= kx
        kb[yr, yr] -= ky
        kb[ur, ur] -= gs.members["ring"].torsional_stiffness_N_per_m
        for phi in data.support_angles_rad:
            radial, tangential = np.zeros(n), np.zeros(n)
            radial[[xr, yr]] = [math.cos(phi), math.sin(phi)]
            tangential[[xr, yr, ur]] = [-math.sin(phi), math.cos(phi), R / r_br]
            radial[nl:] = [float(m.radial(phi)) for m in rmodes]
            tangential[nl:] = [float(m.tangential(phi)) for m in rmodes]
            kb += data.support_radial_N_per_m * np.outer(radial, radial)
            kb += data.support_tangential_N_per_m * np.outer(tangential, tangential)
    kb[nl:, nl:] += np.diag([m.omega_rad_s ** 2 for m in rmodes])
    proj = lumped.projections
    rp, rpb = np.zeros((lumped.n_planets, n)), np.zeros((lumped.n_planets, n))
    rp[:, :nl], rpb[:, :nl] = proj.ring_planet, proj.ring_planet_back
    for p, psi in enumerate(lumped.planet_angles_rad):
        rp[p, nl:] = _mesh_columns(rmodes, R, r_w, psi, gs.alpha_r_rad, +1.0)
        rpb[p, nl:] = _mesh_columns(rmodes, R, r_w, psi, gs.alpha_r_rad, -1.0)
    k_sp = gs.mesh_stiffness_N_per_m["sun_planet"]
    k_rp = gs.mesh_stiffness_N_per_m["ring_planet"]
    sp = np.zeros((lumped.n_planets, n))
    sp[:, :nl] = proj.sun_planet
    km = k_sp * sp.T @ sp + k_rp * rp.T @ rp
    g_ring, c_ring, _ = turning_ring_terms(data.section, rmodes)
    gyro_ring, spin_ring = np.zeros((n, n)), np.zeros((n, n))
    gyro_ring[nl:, nl:], spin_ring[nl:, nl:] = g_ring, c_ring
    return ElasticRingModel(lumped, data, tuple(rmodes), mass, kb + km, pad(lumped.gyroscopic),
                            pad(lumped.centripetal), rp, rpb, gyro_ring, spin_ring)


# -- modes and their classes ----------------------------------------------------------------------

@dataclass(frozen=True)
class ElasticRingMode:
    frequency_hz: float
    kind: str                 # rotational | translational | planet | ring | mixed
    multiplicity: int
    shapes: np.ndarray        # (n_dof, multiplicity); elastic coordinates in modal units
    ring_share: float         # share of the kinetic energy in the ring's elastic deformation
    nodal_diameters: dict     # n -> share of the ring's kinetic energy (rigid n = 0, 1 included)
    ring_family: str          # e.g. "3-nodal-diameter bending" ("" when the ring hardly deforms)

    def to_json(self) -> dict:
        top = sorted(self.nodal_diameters.items(), key=lambda kv: -kv[1])[:3]
        return {"frequency_hz": self.frequency_hz, "kind": self.kind, "multiplicity": self.multiplicity,
                "ring_share": self.ring_share, "ring_family": self.ring_family,
                "nodal_diameters": {str(n): s for n, s in top}}


def _physical_scale(model: ElasticRingModel) -> np.ndarray:
    """Per DOF, metres of displacement per unit coordinate (1 for the lumped DOFs, the peak
    displacement of the mode shape for the ring's modal coordinates): shapes compared on one scale."""
    scale = np.ones(model.n_dof)
    scale[model.n_lumped:] = [max(abs(m.W), abs(m.V)) for m in model.ring_modes]
    return scale


def _kind(model: ElasticRingModel, shapes: np.ndarray) -> str:
    """Lin & Parker's types on the lumped part, and "ring" when only the ring deforms (Wu & Parker)."""
    a = np.abs(shapes) * _physical_scale(model)[:, None]
    tol = SHAPE_TOLERANCE * a.max()
    nl = model.n_lumped
    trans_idx = [central_index(m, d) for m in CENTRAL for d in (0, 1)]
    rot_idx = [central_index(m, 2) for m in CENTRAL]
    translates, rotates = a[trans_idx].max() > tol, a[rot_idx].max() > tol
    if a[:nl].max() <= tol:
        return "ring"
    if not translates and not rotates:
        return "planet"
    if not rotates:
        return "translational"
    if not translates:
        first = shapes[[planet_index(0, d) for d in range(3)]]
        if all(np.abs(shapes[[planet_index(n, d) for d in range(3)]] - first).max() <= tol
               for n in range(1, model.n_planets)):
            return "rotational"
    return "mixed"


def _ring_content(model: ElasticRingModel, shapes: np.ndarray) -> tuple[float, dict, str]:
    """(elastic ring share of the kinetic energy, nodal-diameter shares of the ring's own kinetic
    energy, the classic family) of a mode space.  Kinetic energies are those of the mode shapes
    with unit amplitude (M-weighted squares), the ring's rigid motion counted as n = 0 (rotation)
    and n = 1 (translation) of a uniform ring of the same mass per length."""
    nl = model.n_lumped
    mu, R = model.ring.section.mass_per_length_kg_per_m, model.ring.section.radius_m
    r_br = model.lumped.gearset.geometry.base_radius_m["ring"]
    diag = np.diag(model.mass)
    total = float(np.sum(diag[:, None] * np.abs(shapes) ** 2))
    el = np.abs(shapes[nl:]) ** 2
    elastic = float(el.sum())
    per_n: dict = {}
    for k, m in enumerate(model.ring_modes):
        per_n[m.n] = per_n.get(m.n, 0.0) + float(el[k].sum())
    xr, yr, ur = (central_index("ring", d) for d in range(3))
    m_ring = 2 * math.pi * R * mu
    per_n[1] = per_n.get(1, 0.0) + m_ring * float((np.abs(shapes[[xr, yr]]) ** 2).sum())
    per_n[0] = per_n.get(0, 0.0) + m_ring * (R / r_br) ** 2 * float((np.abs(shapes[ur]) ** 2).sum())
    # components below the shape tolerance of the whole mode are round-off (a mode in which the
    # ring stands still has only those): they name no nodal diameter
    per_n = {n: s for n, s in per_n.items() if s > SHAPE_TOLERANCE ** 2 * total}
    ring_total = sum(per_n.values())
    shares = {n: s / ring_total for n, s in sorted(per_n.items())}
    share = elastic / total if total > 0 else 0.0
    family = ""
    if share > RING_FAMILY_SHARE:
        # the family is the elastic ring mode that carries most of the deformation
        by_mode: dict = {}
        for k, m in enumerate(model.ring_modes):
            key = (m.n, m.branch)
            by_mode[key] = by_mode.get(key, 0.0) + float(el[k].sum())
        (n, branch), e = max(by_mode.items(), key=lambda kv: kv[1])
        if e > 0.5 * elastic:
            family = "breathing" if branch == "breathing" else f"{n}-nodal-diameter {branch}"
    return share, shares, family


def elastic_ring_modes(model: ElasticRingModel, carrier_speed_rad_s: float = 0.0,
                       ring_speed_rad_s: float = 0.0) -> list[ElasticRingMode]:
    """Modes of the coupled model sorted by frequency, repeated modes grouped, rigid-body modes at 0 Hz.
    At a carrier speed: the frozen planet positions (module docstring).  ``ring_speed_rad_s``: the
    ring's own speed (absolute, 0 for a fixed ring), which puts the turning ring's Coriolis,
    centripetal and hoop-stress terms on its elastic coordinates (their frequencies are in the
    ring's frame; a degenerate pair splits into a forward and a backward wave)."""
    if not isinstance(model, ElasticRingModel):
        raise ParameterError(f"model: must be an ElasticRingModel (build_elastic_ring_model(gearset) makes one), "
                             f"got {type(model).__name__}")
    W = number_argument(carrier_speed_rad_s, "carrier_speed_rad_s")
    Wr = _speed_argument(ring_speed_rad_s, "ring_speed_rad_s")
    if Wr == 0.0:
        freqs, vecs = eigen_frequencies(model.mass, model.stiffness, model.gyroscopic, model.centripetal, W)
    else:
        # one speed scale for eigen_frequencies (M q'' + S G q' + (K - S^2 Kc) q = 0): the carrier's,
        # or the ring's when the carrier stands; the ring's terms in proportion
        scale = W if W != 0.0 else Wr
        gyro = (W / scale) * model.gyroscopic + (Wr / scale) * model.ring_gyroscopic
        cent = (W / scale) ** 2 * model.centripetal - (Wr / scale) ** 2 * model.ring_spin_stiffness
        freqs, vecs = eigen_frequencies(model.mass, model.stiffness, gyro, cent, scale)
    out = []
    for g in group_degenerate(freqs):
        shapes = vecs[:, g]
        share, content, family = _ring_content(model, shapes)
        out.append(ElasticRingMode(float(np.mean(freqs[g])), _kind(model, shapes), len(g), shapes, share,
                                   content, family))
    return out


def elastic_ring_report(gs, carrier_speed_rad_s: float = 0.0, nodal_diameters: int | None = None,
                        ring_speed_rad_s: float = 0.0) -> dict:
    """The coupled modes as JSON, with the free ring's own frequencies and the derived ring data
    (``ring_speed_rad_s``: a turning ring, elastic_ring_modes)."""
    model = build_elastic_ring_model(gs, nodal_diameters, isotropic_supports=carrier_speed_rad_s != 0.0)
    data = model.ring
    sec = data.section
    free = sorted({(m.n, m.branch, m.omega_rad_s / (2 * math.pi)) for m in model.ring_modes})
    return {
        "modes": [m.to_json() for m in elastic_ring_modes(model, carrier_speed_rad_s, ring_speed_rad_s)],
        "ring": {"radius_m": sec.radius_m, "area_m2": sec.area_m2, "second_moment_m4": sec.second_moment_m4,
                 "youngs_modulus_Pa": sec.youngs_modulus_Pa, "mass_per_length_kg_per_m": sec.mass_per_length_kg_per_m,
                 "supports": data.supports, "support_radial_N_per_m": data.support_radial_N_per_m,
                 "support_tangential_N_per_m": data.support_tangential_N_per_m,
                 "nodal_diameters": data.nodal_diameters, "dof": model.n_dof,
                 "ring_speed_rad_s": ring_speed_rad_s,
                 "free_ring_hz": [{"n": n, "branch": b, "frequency_hz": f} for n, b, f in free],
                 # the free ring's waves at the ring's speed (turning_ring_waves): ring and housing frame
                 "turning_waves": [] if ring_speed_rad_s == 0.0 else [
                     {"n": w.n, "branch": w.branch, "direction": w.direction, "ring_frame_hz": w.ring_frame_hz,
                      "housing_frame_hz": w.housing_frame_hz}
                     for n in range(data.nodal_diameters + 1) for w in turning_ring_waves(sec, n, ring_speed_rad_s)]},
        "derived": [{"key": k, "value": v, "unit": u, "how": h} for k, v, u, h in data.derived],
    }
