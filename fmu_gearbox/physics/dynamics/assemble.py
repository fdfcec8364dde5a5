"""From a resolved gear set and run options to the plain arrays the kernel takes: the readable
numpy twin of csrc/model/gm_model.c's assembly (the tests compare the two; the Simulator runs the C
one).

Every physical choice of the time-domain model that is not an equation lives here: damping
coefficients from ratios, the default shaft boundaries, mesh phases, error offsets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..gearset import FIXED_MEMBER_STIFFNESS_FACTOR, GearSet
from ..kinematics import StageKinematics, operating_point
from ..phasing import ring_phases, sun_phases
from . import layout as L
from .options import ShaftBoundary, SimulationOptions

TABLE_SAMPLES = 1024
UM = 1e-6


@dataclass
class KernelData:
    """The model as arrays (layouts in layout.py).  ``n_q`` = 3 (N + 3)."""

    P: np.ndarray
    C: np.ndarray
    PL: np.ndarray
    KT: np.ndarray
    ET: np.ndarray
    MODE: np.ndarray
    n_q: int
    info: dict  # derived values worth reporting (damping coefficients, phases, boundaries)
    # per stiffness table (layout.K_*): the switching instants of a stepped wave, (position
    # [cycles], stiffness there [N/m]) each, found before the step average (band_limited,
    # table_jumps).  None: no table has any (the kernel samples on the step grid)
    jumps: list | None = None

    def arrays(self):
        return self.P, self.C, self.PL, self.KT, self.ET, self.MODE

    def band_limited(self, step_cycles: float) -> "KernelData":
        """The model with every stepped table (a jump between neighbouring samples of more than a
        quarter of its range, e.g. a rectangular wave) averaged over one time step.

        Why: a fixed-step integrator sees a jump at whichever step it falls in, so two planets
        whose waves are offset by a fraction of a step get visibly different responses (an O(1)
        error in the impulse of each jump; at 64 steps per mesh period it broke the phasing
        cancellation of seed 004's 34/106 set by 2 % of a planet's line).  The step average turns
        each jump into a ramp one step long, the same for every planet wherever the grid falls,
        and makes each step's force impulse across a jump exact to first order; it changes the
        wave's harmonics below f_step / 4 by less than 1 %.  The average is the exact mean of the
        table's interpolant over the window of one step centred on each sample (a window of
        whole samples would shift the wave by half a sample whenever it is even: 1/2048 of a
        cycle at 64 steps per mesh period, a bias of 0.2 % on the force peaks at the jumps).
        The switching instants are kept from the tables before the average (``jumps``)."""
        m = self.KT.shape[1]
        width = max(1, int(round(step_cycles * m)))
        jumps = [table_jumps(row) for row in self.KT]
        KT, ET = self.KT.copy(), self.ET.copy()
        for tables in (KT, ET):
            for row in tables:
                span = row.max() - row.min()
                if span > 0 and np.max(np.abs(np.diff(np.append(row, row[0])))) > 0.25 * span and width > 1:
                    row[:] = step_average(row, step_cycles * m)
        return KernelData(self.P.copy(), self.C.copy(), self.PL.copy(), KT, ET, self.MODE.copy(), self.n_q,
                          dict(self.info, band_limited_samples=width), jumps if any(jumps) else None)

    def mean_linear(self) -> "KernelData":
        """The same model with mean stiffness, no static TE, no backlash and no clearances:
        the linear model whose static equilibrium starts a run."""
        P, C = self.P.copy(), self.C.copy()
        # keep only the loaded flank, always engaged, at offset 0
        for a_, b_ in ((L.P_BA_S, L.P_B_S), (L.P_BA_R, L.P_B_R)):
            if self.info["loaded_flank"] == "A":
                P[a_], P[b_] = 0.0, -1.0
            else:
                P[a_], P[b_] = -1.0, 0.0
        P[L.P_GAP_P] = 0.0
        P[L.P_NROLL] = 0.0  # statics with the linear bearing stiffness
        P[L.P_ALWAYS] = 1.0
        P[L.P_HAS_TE] = 0.0
        C[:, L.C_GAP] = 0.0
        KT = np.repeat(self.KT.mean(axis=1, keepdims=True), self.KT.shape[1], axis=1)
        return KernelData(P, C, self.PL.copy(), KT, np.zeros_like(self.ET), self.MODE.copy(), self.n_q, self.info)


MAX_INSTANTS = L.MAX_INSTANTS   # gm_layout.h GM_MAX_INSTANTS


def step_average(row: np.ndarray, width: float) -> np.ndarray:
    """The mean of a periodic table's piecewise-linear interpolant over a window of ``width``
    samples centred on each sample, in closed form from the interpolant's running integral
    (gm_tables.c gm_band_limit, the same operations)."""
    m = len(row)
    nxt = np.roll(row, -1)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (row + nxt))])

    def integral(x):
        turns = np.floor(x / m)
        y = x - turns * m
        j = np.minimum(np.floor(y).astype(np.int64), m - 1)
        u = y - j
        a, b = row[j], nxt[j]
        return turns * cum[m] + cum[j] + a * u + 0.5 * (b - a) * u * u

    i = np.arange(m, dtype=float)
    hw = 0.5 * width
    return (integral(i + hw) - integral(i - hw)) / width


def table_jumps(row: np.ndarray) -> list:
    """The switching instants of a stepped table (band_limited's criterion: a step between
    neighbouring samples of more than a quarter of the range).  The table's interpolant ramps
    from one sample to the next, so each jump gives two instants, the ramp's ends, each as
    (position [cycles], stiffness there [N/m]): the largest and the smallest force around a jump
    sit on them.  Empty for a table that is not stepped or has more than MAX_INSTANTS / 2 jumps
    (it stays sampled on the step grid).  gm_tables.c gm_table_jumps."""
    m = len(row)
    span = row.max() - row.min()
    if not span > 0:
        return []
    nxt = np.roll(row, -1)
    idx = np.flatnonzero(np.abs(nxt - row) > 0.25 * span)
    if 2 * len(idx) > MAX_INSTANTS:
        return []
    out = []
    for i in idx:
        out += [(i / m, float(row[i])), ((i + 1) / m, float(nxt[i]))]
    # Verlet steps onto the instants and holds each level between them (reference.py, gm_kernel.c),
    # exact only for a wave flat between its jumps (the rectangular one); others stay on the grid
    for c in range(0, len(out), 2):
        i = int(round(out[c + 1][0] * m)) % m
        end = int(round(out[(c + 2) % len(out)][0] * m))
        if end <= i:
            end += m
        if np.any(np.abs(row[np.arange(i, end + 1) % m] - out[c + 1][1]) > 1e-9 * span):
            return []
    return out


def _mesh_tables(gs: GearSet, mesh: str, label: str):
    """(drive stiffness table, back-side table, static TE table, back-side phase) of one mesh type.

    The spec is checked whatever the model (a key of another model, a bad relief, is a mistake in
    the file even where a constant wave does not use it); the C model (gm_tables.c) does the same."""
    from ...errors import ParameterError
    from . import stiffness as st  # geometry-based waveforms

    s = gs.params.meshes[mesh].settings
    mean = gs.mesh_stiffness_N_per_m[mesh]
    back_mean = s["back_side_stiffness_N_per_m"] or mean
    amps = s["profile_error_um"] or []
    needs_module = s["model"] != "constant" or amps or s["tip_relief_um"] > 0.0
    back_phase = s["back_side_phase_cycles"]
    path = st.contact_path(gs, mesh)
    spec = st.MeshStiffnessSpec(
        model=s["model"], mean_N_per_m=mean,
        contact_ratio=gs.params.meshes[mesh].contact_ratio,
        min_N_per_m=s["min_N_per_m"], max_N_per_m=s["max_N_per_m"],
        transition_fraction=s["transition_fraction"],
        fourier_cos=tuple(s["fourier_cos"] or ()), fourier_sin=tuple(s["fourier_sin"] or ()),
        table_N_per_m=tuple(s["table_N_per_m"] or ()),
        tip_relief_um=s["tip_relief_um"], tip_relief_length_mm=s["tip_relief_length_mm"])
    where = f"{label}: [mesh.{mesh}]"
    # The coast flanks run the same path of contact with approach and recess swapped.
    back_spec = spec if back_mean == mean else replace(spec, mean_N_per_m=back_mean)
    problems = spec.validate(where, path) or back_spec.validate(where, path.back_side())
    if problems:
        raise ParameterError(problems)
    if not needs_module:
        if back_phase is None:
            back_phase = 0.5  # a constant wave has no phase; any value gives the same table
        return (np.full(TABLE_SAMPLES, mean), np.full(TABLE_SAMPLES, back_mean), np.zeros(TABLE_SAMPLES),
                float(back_phase))
    drive = st.stiffness_table(spec, path, TABLE_SAMPLES, label=where)
    back = st.stiffness_table(back_spec, path.back_side(), TABLE_SAMPLES, label=where)
    if back_spec.min_N_per_m is not None and back_mean != mean:
        back = back * (back_mean / mean)
    te = st.static_te_table(amps, s["profile_error_phase_deg"] or [0.0] * len(amps),
                            s["tip_relief_um"], s["tip_relief_length_mm"], path, TABLE_SAMPLES)
    if back_phase is None:
        back_phase = st.default_back_side_phase(gs, mesh)
    return drive, back, te, float(back_phase)


def cubic_tables(gs: GearSet) -> int:
    """P_CUBIC's bits: the tables sampled from a trigonometric series, read by the cubic through
    their four nearest samples rather than linearly (reference.table_at; gm_internal.h gm_table):
    both flanks' waves of a mesh with model = 'fourier' (KT rows K_SUN, K_SUN_BACK or K_RING,
    K_RING_BACK), and a profile error without tip relief (ET rows E_SUN, E_RING: bits 4, 5).  A
    table with kinks or steps of its own (rectangular, trapezoidal, tip relief, a user's table)
    stays linear: there the interpolant is the model's law."""
    bits = 0
    for mesh, (drive, back, te) in (("sun_planet", (L.K_SUN, L.K_SUN_BACK, L.E_SUN)),
                                    ("ring_planet", (L.K_RING, L.K_RING_BACK, L.E_RING))):
        s = gs.params.meshes[mesh].settings
        if s["model"] == "fourier":
            bits |= (1 << drive) | (1 << back)
        relief = (s["tip_relief_um"] or 0.0) > 0.0 and (s["tip_relief_length_mm"] or 0.0) > 0.0
        if s["profile_error_um"] and not relief:
            bits |= 1 << (L.N_K + te)
    return bits


def _sun_ring_phase(gs: GearSet) -> float:
    given = gs.params.meshes["ring_planet"].settings["sun_ring_phase_cycles"]
    if given is not None:
        return float(given)
    from . import stiffness as st
    return float(st.default_sun_ring_phase(gs))


def default_boundaries(gs: GearSet, kin: StageKinematics, turning_frame: bool = False) -> dict[str, ShaftBoundary]:
    """Input at speed through a shaft, output loaded by a torque, fixed member held (driven at
    the frame speed through a shaft when the operating point turns with a frame)."""
    return {kin.input_member: ShaftBoundary("speed"), kin.output_member: ShaftBoundary("torque"),
            kin.fixed_member: ShaftBoundary("speed" if turning_frame else "held")}


def _shaft_stiffness_Nm_per_rad(gs: GearSet, member: str) -> tuple[float, str]:
    d = gs.members[member]
    if d.torsional_stiffness_N_per_m > 0.0:
        return d.torsional_stiffness_N_per_m * d.radius_m ** 2, "the file's / the fixed member's torsional support"
    n = gs.planets
    if member == "carrier":
        k_u = FIXED_MEMBER_STIFFNESS_FACTOR * n * max(gs.members["planet"].bearing_stiffness_N_per_m)
    else:
        k_u = FIXED_MEMBER_STIFFNESS_FACTOR * n * gs.mesh_stiffness_N_per_m["sun_planet" if member == "sun" else "ring_planet"]
    return k_u * d.radius_m ** 2, f"{FIXED_MEMBER_STIFFNESS_FACTOR:g} x its {n} meshes (stiff shaft)"


def assemble(gs: GearSet, options: SimulationOptions) -> tuple[KernelData, StageKinematics]:
    options.check()
    kin = operating_point(gs, options.input_member, options.speed_rpm, options.fixed_member,
                          options.output_torque_Nm)
    turning = options.frame_speed_rpm != 0.0
    if turning:
        # a turning frame adds the same speed to every member (Willis: the relative speeds, the
        # torques and the mesh frequency do not change)
        w_f = options.frame_speed_rpm * 2 * math.pi / 60
        out = kin.output_member
        torque = kin.torque_Nm
        if (kin.omega[out] + w_f) * kin.omega[out] < 0.0:
            # the load opposes the output's absolute rotation, which the frame has reversed
            torque = {m: -t for m, t in torque.items()}
        kin = replace(kin, omega={m: w + w_f for m, w in kin.omega.items()}, torque_Nm=torque)
    label = gs.params.origin
    n = gs.planets
    geo = gs.geometry
    rb = geo.base_radius_m
    a_s, a_r = gs.alpha_s_rad, gs.alpha_r_rad
    info: dict = {}

    m = {k: gs.members[k].mass_kg for k in ("carrier", "ring", "sun", "planet")}
    inertia = {k: gs.members[k].inertia_kgm2 for k in ("carrier", "ring", "sun", "planet")}

    P = np.zeros(L.N_P)
    P[L.P_RBS], P[L.P_RBR], P[L.P_RBP], P[L.P_RC] = rb["sun"], rb["ring"], rb["planet"], gs.carrier_radius_m
    P[L.P_SA_S], P[L.P_CA_S] = math.sin(a_s), math.cos(a_s)
    P[L.P_SA_R], P[L.P_CA_R] = math.sin(a_r), math.cos(a_r)
    P[L.P_ZS], P[L.P_ZR] = gs.teeth["sun"], gs.teeth["ring"]
    P[L.P_MP], P[L.P_IP] = m["planet"], inertia["planet"]

    pl = gs.params.members["planet"].settings
    kpr, kpt = gs.members["planet"].bearing_stiffness_N_per_m
    zeta_b = pl["bearing_damping_ratio"]
    P[L.P_KPR], P[L.P_KPT] = kpr, kpt
    P[L.P_CPR] = 2 * zeta_b * math.sqrt(kpr * m["planet"])
    P[L.P_CPT] = 2 * zeta_b * math.sqrt(kpt * m["planet"])
    P[L.P_GAP_P] = pl["bearing_clearance_um"] * UM
    # Rolling-element planet bearing (seed 003): F = sum_i K <zeta_i>^n over the elements.
    P[L.P_NROLL] = pl["rollers"]
    P[L.P_KROLL] = pl["roller_contact_stiffness"] or 0.0
    P[L.P_NEXP] = pl["roller_exponent"]
    P[L.P_CAGE] = pl["cage_ratio"]
    P[L.P_CB_RING] = 1.0 if gs.params.members["carrier"].settings["bearing_to"] == "ring" else 0.0

    # The flank the operating point loads (see layout.py): A for a positive sun torque.
    loaded = "A" if kin.torque_Nm["sun"] >= 0.0 else "B"
    info["loaded_flank"] = loaded
    P[L.P_LOADED_B] = 1.0 if loaded == "B" else 0.0
    tables = {}
    for mesh, central in (("sun_planet", "sun"), ("ring_planet", "ring")):
        s = gs.params.meshes[mesh].settings
        k_mean = gs.mesh_stiffness_N_per_m[mesh]
        # Equivalent mass of the pair along the line of action (torsional): 1/(r_b^2/I + r_bp^2/I_p).
        m_eq = 1.0 / (rb[central] ** 2 / inertia[central] + rb["planet"] ** 2 / inertia["planet"])
        c = 2 * s["damping_ratio"] * math.sqrt(k_mean * m_eq)
        P[L.P_CM_S if central == "sun" else L.P_CM_R] = c
        b = -1.0 if s["backlash_um"] is None else s["backlash_um"] * UM
        ia, ib = (L.P_BA_S, L.P_B_S) if central == "sun" else (L.P_BA_R, L.P_B_R)
        P[ia], P[ib] = (0.0, b) if loaded == "A" else (b, 0.0)
        P[L.P_KB_S if central == "sun" else L.P_KB_R] = 1.0
        tables[mesh] = _mesh_tables(gs, mesh, label)
        info[f"mesh.{mesh}.damping_Ns_per_m"] = c
    KT = np.array([tables["sun_planet"][0], tables["sun_planet"][1],
                   tables["ring_planet"][0], tables["ring_planet"][1]])
    ET = np.array([tables["sun_planet"][2], tables["ring_planet"][2]])
    P[L.P_HAS_TE] = 1.0 if np.any(ET != 0.0) else 0.0
    P[L.P_CUBIC] = float(cubic_tables(gs))

    # Shaft boundaries.
    bounds = default_boundaries(gs, kin, turning)
    bounds.update(options.boundaries)
    if turning and bounds[kin.fixed_member].kind == "held":
        from ...errors import ParameterError
        raise ParameterError(f"boundary.{kin.fixed_member}: the member turns at frame_speed_rpm = "
                             f"{options.frame_speed_rpm:g}; it cannot be held (give it a speed boundary)")
    C = np.zeros((3, L.N_C))
    MODE = np.zeros(3, dtype=np.int64)
    for j, member in enumerate(L.CENTRAL):
        d = gs.members[member]
        ms = gs.params.members[member].settings
        C[j, L.C_M], C[j, L.C_I] = d.mass_kg, d.inertia_kgm2
        kx, ky = d.bearing_stiffness_N_per_m
        zb = ms["bearing_damping_ratio"]
        C[j, L.C_KX], C[j, L.C_KY] = kx, ky
        C[j, L.C_CX], C[j, L.C_CY] = 2 * zb * math.sqrt(kx * d.mass_kg), 2 * zb * math.sqrt(ky * d.mass_kg)
        C[j, L.C_GAP] = ms["bearing_clearance_um"] * UM
        err_e, err_u = gs.params.errors["eccentricity"], gs.params.errors["unbalance"]
        C[j, L.C_RUN] = err_e[f"{member}_um"] * UM if member != "carrier" else 0.0
        C[j, L.C_RUN_PH] = math.radians(err_e[f"{member}_phase_deg"])
        C[j, L.C_UNB] = err_u[f"{member}_um"] * UM
        C[j, L.C_UNB_PH] = math.radians(err_u[f"{member}_phase_deg"])
        bnd = bounds[member]
        if bnd.kind in ("held", "speed"):
            k_t, how = _shaft_stiffness_Nm_per_rad(gs, member)
            if bnd.stiffness_Nm_per_rad is not None:
                k_t, how = bnd.stiffness_Nm_per_rad, "given"
            zt = bnd.damping_ratio if bnd.damping_ratio is not None else ms["torsional_damping_ratio"]
            C[j, L.C_KT], C[j, L.C_CT] = k_t, 2 * zt * math.sqrt(k_t * d.inertia_kgm2)
            MODE[j] = L.MODE_COUPLED
            info[f"boundary.{member}"] = {"kind": bnd.kind, "stiffness_Nm_per_rad": k_t, "from": how,
                                          "damping_Nms_per_rad": C[j, L.C_CT]}
        else:
            MODE[j] = L.MODE_TORQUE if bnd.kind == "torque" else L.MODE_FREE
            info[f"boundary.{member}"] = {"kind": bnd.kind}

    # Planets: angles, lines of action, phases, pin errors, runout, unbalance.
    psi = np.array(gs.planet_angles_rad)
    PL = np.zeros((n, L.N_L))
    PL[:, L.L_PSI], PL[:, L.L_COS], PL[:, L.L_SIN] = psi, np.cos(psi), np.sin(psi)
    for (cx, cy), ang in (((L.L_ES_X, L.L_ES_Y), psi - a_s), ((L.L_ESB_X, L.L_ESB_Y), psi + a_s),
                          ((L.L_ER_X, L.L_ER_Y), psi + a_r), ((L.L_ERB_X, L.L_ERB_Y), psi - a_r)):
        PL[:, cx], PL[:, cy] = -np.sin(ang), np.cos(ang)
    g_s = np.array(sun_phases(gs.teeth["sun"], psi))
    g_r = np.array(ring_phases(gs.teeth["ring"], psi))
    g_rs = _sun_ring_phase(gs)
    PL[:, L.L_GS] = g_s
    PL[:, L.L_GSB] = g_s + tables["sun_planet"][3]
    PL[:, L.L_GR] = g_r + g_rs
    PL[:, L.L_GRB] = g_r + g_rs + tables["ring_planet"][3]
    info["phases"] = {"sun_planet": g_s.tolist(), "ring_planet": g_r.tolist(), "sun_ring": g_rs,
                      "back_side": {"sun_planet": tables["sun_planet"][3], "ring_planet": tables["ring_planet"][3]}}

    errs = gs.params.errors
    pin_t = np.array(errs["planet_pin"]["tangential_um"] or [0.0] * n) * UM
    pin_r = np.array(errs["planet_pin"]["radial_um"] or [0.0] * n) * UM
    # Carrier runout moves the pin circle: a pin error common to all planets.
    e_c = errs["eccentricity"]["carrier_um"] * UM
    b_c = math.radians(errs["eccentricity"]["carrier_phase_deg"])
    pin_r = pin_r + e_c * np.cos(b_c - psi)
    pin_t = pin_t + e_c * np.sin(b_c - psi)
    PL[:, L.L_PIN_R], PL[:, L.L_PIN_T] = pin_r, pin_t
    for col_e, col_p, table in ((L.L_RUN, L.L_RUN_PH, errs["eccentricity"]), (L.L_UNB, L.L_UNB_PH, errs["unbalance"])):
        e = table["planet_um"] or [0.0] * n
        ph = table["planet_phase_deg"] or [0.0] * n
        PL[:, col_e] = np.array(e, dtype=float) * UM
        PL[:, col_p] = np.radians(np.array(ph, dtype=float))

    n_q = 3 * (n + 3)
    return KernelData(P, C, PL, KT, ET, MODE, n_q, info), kin
