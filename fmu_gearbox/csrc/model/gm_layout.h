/* gm_layout.h -- array layouts of the gear model (the C twin of physics/dynamics/layout.py, whose
 * docstring states the frames, coordinates and sign conventions once for both).
 *
 * q (3 (N + 3) values): carrier, ring, sun: x, y [m] (carrier axes), theta [rad] (absolute);
 * planet n: zeta, eta [m], phi [rad] (spin relative to the carrier).  v = dq/dt.
 * A test (tests/physics/test_cmodel.py) checks every number here against layout.py.
 */
#ifndef GM_LAYOUT_H
#define GM_LAYOUT_H

enum { GM_CARRIER = 0, GM_RING = 1, GM_SUN = 2 };
#define GM_N_CENTRAL_DOF 9
#define GM_MAX_PLANETS 32

/* Scalars P[...] */
enum {
    P_RBS, P_RBR, P_RBP, P_RC,          /* base radii sun, ring, planet; carrier radius [m] */
    P_SA_S, P_CA_S, P_SA_R, P_CA_R,     /* sin/cos of the operating pressure angles */
    P_ZS, P_ZR,                         /* tooth numbers */
    P_MP, P_IP,                         /* planet mass [kg], polar inertia [kg m^2] */
    P_KPR, P_KPT, P_CPR, P_CPT, P_GAP_P,/* planet bearing k, c (radial, tangential), clearance [m] */
    P_CM_S, P_CM_R,                     /* mesh damping [N s/m] */
    P_B_S, P_B_R,                       /* flank-B offset [m] (< 0: absent) */
    P_KB_S, P_KB_R,                     /* back-side stiffness scale */
    P_ALWAYS,                           /* 1: drive sides always engaged (linear statics) */
    P_HAS_TE,                           /* 1: some static TE table is non-zero */
    P_BA_S, P_BA_R,                     /* flank-A offset [m] (< 0: absent) */
    P_NROLL, P_KROLL, P_NEXP, P_CAGE,   /* rolling-element planet bearing */
    P_LOADED_B,                         /* 1: the operating point loads flank B */
    P_CB_RING,                          /* 1: the carrier bearing sits between carrier and ring */
    P_CUBIC,                            /* bits: the tables read by the cubic (gm_table): KT 0-3, ET 4-5 */
    GM_NP
};

/* Central members C[j][...] */
enum {
    C_M, C_I,                           /* mass [kg], polar inertia [kg m^2] */
    C_KX, C_KY, C_CX, C_CY, C_GAP,      /* bearing (housing axes), clearance [m] */
    C_KT, C_CT,                         /* torsional coupling [N m/rad, N m s/rad] */
    C_RUN, C_RUN_PH, C_UNB, C_UNB_PH,   /* runout [m], its angle, unbalance [m], its angle */
    GM_NC
};

enum { MODE_COUPLED = 0, MODE_TORQUE = 1, MODE_FREE = 2 };

/* Planets PL[n][...] */
enum {
    L_PSI, L_COS, L_SIN,
    L_ES_X, L_ES_Y, L_ESB_X, L_ESB_Y,
    L_ER_X, L_ER_Y, L_ERB_X, L_ERB_Y,
    L_GS, L_GSB, L_GR, L_GRB,
    L_PIN_R, L_PIN_T,
    L_RUN, L_RUN_PH, L_UNB, L_UNB_PH,
    GM_NL
};

/* Tables KT[k][m] (stiffness [N/m]) and ET[k][m] (static TE [m]) over one mesh cycle */
enum { K_SUN, K_SUN_BACK, K_RING, K_RING_BACK, GM_NK };
enum { E_SUN, E_RING, GM_NE };
#define GM_TABLE_SAMPLES 1024
#define GM_MAX_INSTANTS 16   /* switching instants (two per jump) per stiffness table and mesh cycle */

/* Inputs U[...] */
enum {
    U_TORQUE = 0,       /* 0..2 applied torque on carrier, ring, sun [N m] */
    U_SPEED = 3,        /* 3..5 reference speed of the couplings [rad/s] */
    U_GRAVITY = 6,      /* 6..8 gravity, housing axes [m/s^2] */
    U_OMEGA = 9,        /* 9..11 housing angular velocity [rad/s] */
    U_OMEGA_DOT = 12,   /* 12..14 housing angular acceleration [rad/s^2] */
    U_ACCEL = 15,       /* 15..17 linear acceleration of the housing origin [m/s^2] */
    GM_NU = 18
};

/* Recorded values (rec) after t, q, v, a of a row: per-planet blocks of N
 * (forces flank A sun, flank B sun, flank A ring, flank B ring; deflections delta_s, delta_sb,
 * delta_r, delta_rb; planet bearing force on the pin radial, tangential), then the scalars. */
#define GM_R_PER_PLANET 10
enum { R_SHAFT_C, R_SHAFT_R, R_SHAFT_S, R_KE, R_PE, R_PEXT, R_PDISS, GM_N_R_SCALARS };

#endif
