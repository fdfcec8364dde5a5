r"""Array layout shared by the compiled kernel and its numpy reference twin, and the sign
conventions of the time-domain model (written once, here).

Frames
------
* Housing frame: z = gearbox axis.  Inputs (gravity, housing angular velocity and acceleration,
  linear acceleration of the housing origin) are given in housing axes.
* Carrier frame: rotates with the *actual* carrier angle ``theta_c`` about z (large rotation,
  not a nominal speed).  Translations of every member are displacements of its centre from the
  nominal position, in carrier axes; planet n's are resolved on its radial/tangential axes
  (zeta, eta) at angle ``psi_n``.

Generalised coordinates ``q`` (length 3 (N + 3)), velocities ``v = dq/dt``:
    central member j in (carrier, ring, sun) = (0, 1, 2):  x_j, y_j [m], theta_j [rad]
        theta_j is the absolute angle relative to the housing (theta_c is the frame angle);
    planet n:  zeta_n, eta_n [m], phi_n [rad], phi_n = spin *relative to the carrier*.
All angles positive in the same sense about z (the kinematics sign convention).

Mesh deflections (positive = compression of the drive-side spring), Lin & Parker (1999) with the
carrier rotation absorbed by the frame, u_s = r_bs (theta_s - theta_c), u_r = r_br (theta_r - theta_c),
u_n = r_bp phi_n:

    delta_sn = e_sn . (d_s + rho_s) - zeta_n sin(a_s) - eta_n cos(a_s) + u_s + u_n - e_s(tau_sn)
    delta_rn = e_rn . (d_r + rho_r) + zeta_n sin(a_r) - eta_n cos(a_r) + u_r - u_n - e_r(tau_rn)

with e_sn = (-sin psi_sn, cos psi_sn), psi_sn = psi_n - a_s, e_rn likewise with psi_rn = psi_n + a_r,
rho the runout of the toothing (rotating with the member) added to the centre displacement (the
planet's own runout enters through its zeta/eta), and e(tau) the static transmission error
(profile errors, tip relief).  Back sides use psi^b_sn = psi_n + a_s, psi^b_rn = psi_n - a_r and
the mirrored planet terms (physics.md section 3).  Flank A (delta) is the flank a positive sun torque
loads, flank B (delta^b) the other; contact on A when delta > b_A, on B when delta^b < -b_B.  The
flank the operating point loads gets offset 0, the other the backlash (or is absent when the file
gives no backlash), so "drive side" in the results always means the loaded flank: with the power
flowing into the sun (wind turbine: carrier in, sun out) that is flank B.

Mesh clocks: tau_sn = Z_s (theta_s - theta_c) / 2 pi - gamma_sn and
tau_rn = -Z_r (theta_r - theta_c) / 2 pi - gamma_rn - gamma_rs: both advance by one per tooth
passage in normal operation (Parker & Lin 2004 phasing, k_sn(t) = k_s(t - gamma_sn T_m)).
"""

# Members -------------------------------------------------------------------------------------
CARRIER, RING, SUN = 0, 1, 2
CENTRAL = ("carrier", "ring", "sun")
N_CENTRAL_DOF = 9


def planet_dof(n: int) -> int:
    """Index of planet n's zeta in q (eta and phi follow)."""
    return N_CENTRAL_DOF + 3 * n


# Scalars: P[...] --------------------------------------------------------------------------------
P_RBS, P_RBR, P_RBP, P_RC = 0, 1, 2, 3            # base radii sun, ring, planet; carrier radius [m]
P_SA_S, P_CA_S, P_SA_R, P_CA_R = 4, 5, 6, 7       # sin/cos of the operating pressure angles
P_ZS, P_ZR = 8, 9                                 # tooth numbers (as floats)
P_MP, P_IP = 10, 11                               # planet mass [kg], polar inertia [kg m^2]
P_KPR, P_KPT, P_CPR, P_CPT, P_GAP_P = 12, 13, 14, 15, 16   # planet bearing k, c (radial, tangential), clearance
P_CM_S, P_CM_R = 17, 18                           # mesh damping [N s/m]
P_B_S, P_B_R = 19, 20                             # flank-B offset [m] (contact when delta_b < -offset); < 0: absent
P_KB_S, P_KB_R = 21, 22                           # back-side stiffness scale (mean back / mean drive)
P_ALWAYS = 23                                     # 1: drive sides always engaged (linear model for statics)
P_HAS_TE = 24                                     # 1: some static TE table is non-zero (else skipped)
P_BA_S, P_BA_R = 25, 26                           # flank-A offset [m] (contact when delta > offset); < 0: absent
P_NROLL, P_KROLL, P_NEXP, P_CAGE = 27, 28, 29, 30  # planet rolling bearing: count (0 = linear), K, n, cage ratio
P_LOADED_B = 31                                   # 1: the operating point loads flank B (see above)
P_CB_RING = 32                                    # 1: the carrier bearing sits between carrier and ring (seed 000)
P_CUBIC = 33                                      # bits: tables read by the cubic (KT rows 0-3, ET rows 4-5; reference.table_at)
N_P = 34

# Central members: C[j, ...] --------------------------------------------------------------------
C_M, C_I = 0, 1                                   # mass [kg], polar inertia [kg m^2]
C_KX, C_KY, C_CX, C_CY, C_GAP = 2, 3, 4, 5, 6     # housing bearing (housing axes), clearance [m]
C_KT, C_CT = 7, 8                                 # torsional coupling / support [N m/rad, N m s/rad]
C_RUN, C_RUN_PH, C_UNB, C_UNB_PH = 9, 10, 11, 12  # runout [m] and its body angle, unbalance [m], angle
N_C = 13

# Central member boundary modes: MODE[j]
MODE_COUPLED = 0   # torsional spring/damper to a reference angle (held: reference speed 0)
MODE_TORQUE = 1    # a given torque, no spring
MODE_FREE = 2      # neither (only meshes and bearings act)

# Planets: PL[n, ...] -------------------------------------------------------------------------
L_PSI, L_COS, L_SIN = 0, 1, 2                      # planet angle and its cos/sin
L_ES_X, L_ES_Y, L_ESB_X, L_ESB_Y = 3, 4, 5, 6      # sun-mesh line of action, drive and back
L_ER_X, L_ER_Y, L_ERB_X, L_ERB_Y = 7, 8, 9, 10     # ring-mesh line of action, drive and back
L_GS, L_GSB, L_GR, L_GRB = 11, 12, 13, 14          # clock offsets [cycles] of the four stiffness waves
L_PIN_R, L_PIN_T = 15, 16                          # pin position error [m]
L_RUN, L_RUN_PH, L_UNB, L_UNB_PH = 17, 18, 19, 20  # planet runout / unbalance [m] and body angles
N_L = 21

# Tables: KT[k, :] stiffness [N/m] over one mesh cycle; ET[k, :] static TE [m] --------------------
K_SUN, K_SUN_BACK, K_RING, K_RING_BACK = 0, 1, 2, 3
E_SUN, E_RING = 0, 1
N_K, N_E = 4, 2                                    # KT and ET rows (P_CUBIC: KT row k is bit k, ET row e bit N_K + e)
MAX_INSTANTS = 16   # switching instants (two per jump) per stepped stiffness table (assemble.table_jumps)

# Inputs U[...] (held constant over one advance() call) -----------------------------------------
U_TORQUE = 0        # 0..2: applied torque on carrier, ring, sun [N m] (MODE_TORQUE members)
U_SPEED = 3         # 3..5: reference speed of carrier, ring, sun couplings [rad/s]
U_GRAVITY = 6       # 6..8: gravity vector, housing axes [m/s^2]
U_OMEGA = 9         # 9..11: housing angular velocity, housing axes [rad/s]
U_OMEGA_DOT = 12    # 12..14: housing angular acceleration [rad/s^2]
U_ACCEL = 15        # 15..17: linear acceleration of the housing origin [m/s^2]
N_U = 18

# Recorded row, per planet blocks of N values -----------------------------------------------------
# forces on flank A and B of the sun mesh, then of the ring mesh (4N); the geometric deflections
# delta_s, delta^b_s, delta_r, delta^b_r (4N); planet bearing force on the pin, radial and
# tangential (2N); then scalars:
R_PER_PLANET = 10
R_SCALARS = ("shaft_torque_carrier", "shaft_torque_ring", "shaft_torque_sun",
             "kinetic_energy", "potential_energy", "external_power", "dissipated_power")
N_R_SCALARS = len(R_SCALARS)


def row_offsets(n_planets: int) -> dict[str, int]:
    """Where each block of a recorded row starts (the one definition every reader uses):
    t, q, v, a, forces (4N), deflections (4N), planet bearing forces (2N), scalars."""
    n_q = N_CENTRAL_DOF + 3 * n_planets
    n = n_planets
    forces = 1 + 3 * n_q
    return {"t": 0, "q": 1, "v": 1 + n_q, "a": 1 + 2 * n_q, "forces": forces, "deflections": forces + 4 * n,
            "bearings": forces + 8 * n, "scalars": forces + R_PER_PLANET * n}


def record_width(n_planets: int, n_q: int) -> int:
    """Columns of one recorded row: t, q, v, a, 10N mesh/bearing values, scalars."""
    return 1 + 3 * n_q + R_PER_PLANET * n_planets + N_R_SCALARS


def aux_width(n_planets: int) -> int:
    """Mesh-cycle bookkeeping carried with the state (kernel.track_maxima): cycle index, maxima of
    the current cycle, of the last complete cycle and since the call started (2N each), flag."""
    return 2 + 6 * n_planets


def c_aux_width(n_planets: int) -> int:
    """The C model's aux: aux_width's entries, then the statistics of the last advance call: its
    length [s] and 2N each of AUX_STATS (gm_model.h); then a mark and the n_q velocities the
    last Verlet step evaluated its end at (aux_resume_offset); then the
    envelopes of the last advance call (gm_model.h GM_AUX_ENV: N squared bearing-force maxima,
    2N other-flank maxima, 2N minima, the compound TE's minimum and maximum)."""
    return aux_resume_offset(n_planets) + 1 + N_CENTRAL_DOF + 3 * n_planets + 5 * n_planets + 2


def aux_resume_offset(n_planets: int) -> int:
    """Where the mark of the Verlet continuation starts in the C model's aux (gm_model.h
    GM_AUX_VP): a number in [1, 2) drawn from the (q, v) the last Verlet call closed with when the
    next n_q values are its last step's predicted velocities (gm_kernel.c tail_mark), else 0."""
    return 3 + 20 * n_planets


# Statistics of the last advance() call, per mesh (sun-planet 1..N, ring-planet 1..N), loaded
# flank: trapezoidal time averages over the call's internal grid, end points included.
AUX_STATS = ("force_min", "force_mean", "force_mean_square", "te_min", "te_max", "te_mean", "te_mean_square")


def aux_stats_offset(n_planets: int, name: str) -> int:
    """Where the 2N values of one statistic start in aux."""
    return 3 + 6 * n_planets + AUX_STATS.index(name) * 2 * n_planets


# The run summary of the C model (gm_model.h GS_*, gm_summary.c): scalars, then blocks of N.
SUMMARY_SCALARS = ("from", "samples", "t_first", "t_last", "cycle_first", "cycles_sun", "cycles_ring",
                   "w_ext", "w_diss", "w_param", "w_member_carrier", "w_member_ring", "w_member_sun",
                   "e_first", "te_sc_min", "te_sc_max",
                   "bearing_sq_carrier", "bearing_sq_ring", "bearing_sq_sun",
                   "separation", "back_only", "wedging",
                   "prev_t", "prev_pext", "prev_pdiss", "prev_pmember_carrier", "prev_pmember_ring",
                   "prev_pmember_sun")
# flank groups of the force blocks: the loaded and the other flank of each mesh type
SUMMARY_FLANKS = ("sun_planet", "sun_planet_back", "ring_planet", "ring_planet_back")
SUMMARY_BLOCKS = (tuple(f"f_min_{g}" for g in SUMMARY_FLANKS) + tuple(f"f_max_{g}" for g in SUMMARY_FLANKS)
                  + tuple(f"f_sum_{g}" for g in SUMMARY_FLANKS)
                  + ("te_min_sun_planet", "te_min_ring_planet", "te_max_sun_planet", "te_max_ring_planet",
                     "bearing_sq_planet", "lsc_dev_sun_planet", "lsc_dev_ring_planet",
                     "share_sum_sun_planet", "share_sum_ring_planet")
                  + tuple(f"prev_k_{i}" for i in range(4)) + tuple(f"prev_c2_{i}" for i in range(4))
                  + tuple(f"prev_e_{i}" for i in range(4)))


def summary_width(n_planets: int) -> int:
    return len(SUMMARY_SCALARS) + len(SUMMARY_BLOCKS) * n_planets


def unpack_summary(values, n_planets: int) -> dict:
    """Named values of the C run summary: floats for the scalars, arrays of N for the blocks."""
    out = {name: float(values[i]) for i, name in enumerate(SUMMARY_SCALARS)}
    base = len(SUMMARY_SCALARS)
    for b, name in enumerate(SUMMARY_BLOCKS):
        out[name] = values[base + b * n_planets:base + (b + 1) * n_planets].copy()
    return out
