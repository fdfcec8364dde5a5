/* gm_model.h -- the time-domain model of one planetary stage, in C: the one implementation behind
 * the Python Simulator (fmu_gearbox/physics/dynamics/simulator.py, through ctypes) and the
 * PlanetaryGearbox FMU (csrc/fmus/gearbox_fmu.c).  docs/dynamics.md states the equations;
 * physics/dynamics/reference.py is their readable numpy twin, which the tests hold this code to.
 *
 * Life of a model:
 *   gm_gearset gs;  gm_gearset_parse(text, &gs, err, n)    the resolved gear set, as Python wrote it
 *   (change tunable fields of gs here: an FMU's parameters)
 *   gm_options opt; gm_options_default(&opt); ...           operating point, boundaries, numerics
 *   gm_model *m = gm_model_new(&gs, &opt, err, n)           arrays, tables, static equilibrium, step
 *   gm_advance(m, dt, U, rows, cap, every, err, n)          dt [s] with the inputs U held
 *   gm_get_state / gm_set_state / gm_reset                  bit-exact
 *   gm_model_free(m)
 */
#ifndef GM_MODEL_H
#define GM_MODEL_H

#include "gm_api.h"
#include "gm_layout.h"

#define GM_MAX_SERIES 64   /* Fourier harmonics, profile-error harmonics */
#define GM_MAX_TABLE 4096  /* samples of a user stiffness table */

enum { GM_MODEL_CONSTANT, GM_MODEL_RECTANGULAR, GM_MODEL_TRAPEZOIDAL, GM_MODEL_FOURIER, GM_MODEL_TABLE,
       GM_N_MODELS };
enum { GM_SUN_PLANET = 0, GM_RING_PLANET = 1 };
enum { GM_VERLET = 0, GM_RK4 = 1 };
enum { GM_BOUNDARY_DEFAULT = -1, GM_HELD = 0, GM_SPEED = 1, GM_TORQUE = 2, GM_FREE = 3 };

/* One mesh type (sun-planet or ring-planet) as the gear-set file gives it, resolved.
 * NAN marks "not given" where the file may leave a key out. */
typedef struct {
    double mean_stiffness_N_per_m;   /* the file's or the ISO 6336 estimate */
    int model;                       /* GM_MODEL_* */
    double contact_ratio;            /* given by the file (NAN: the geometric path is used) */
    double min_N_per_m, max_N_per_m; /* NAN: levels from mean / eps */
    double transition_fraction;
    int n_fourier_cos, n_fourier_sin;
    double fourier_cos[GM_MAX_SERIES], fourier_sin[GM_MAX_SERIES];
    int n_table;
    double table_N_per_m[GM_MAX_TABLE];
    double tip_relief_um, tip_relief_length_mm;
    int n_profile_error, n_profile_phase;
    double profile_error_um[GM_MAX_SERIES], profile_error_phase_deg[GM_MAX_SERIES];
    double damping_ratio;
    double backlash_um;              /* NAN: no backlash given (the other flank is absent) */
    double back_side_stiffness_N_per_m;  /* NAN: the mean */
    double back_side_phase_cycles;   /* NAN: derived */
    double derived_back_side_phase_cycles;  /* from the tooth thickness (NAN: not derivable) */
    double base_pitch_m, approach_m, recess_m;   /* the transverse path of contact */
} gm_mesh;

/* A central member (carrier, ring, sun) or the planets (index 3). */
typedef struct {
    double mass_kg, inertia_kgm2;
    double radius_m;                 /* for u = r theta: base radius; carrier r_c */
    double bearing_stiffness_N_per_m[2];
    double torsional_stiffness_N_per_m;  /* k_u, 0 = none */
    double bearing_clearance_um, bearing_damping_ratio, torsional_damping_ratio;
    /* planets only: rolling-element bearing */
    int rollers;
    double roller_contact_stiffness, roller_exponent, cage_ratio;
} gm_member;

/* The 3-D model's constant coefficients (docs/three-d-dynamics.md), derived in Python from the
 * rigid-body kinematics of physics/model3d.py (physics/dynamics/three_d.py writes them).  The
 * out-of-plane coordinates of body b (carrier 0, ring 1, sun 2, planet k 3 + k) are z, theta_1,
 * theta_2 at q[3 (N + 3) + 3 b + 0..2]; on = 0: the planar model (nothing here is read). */
#define GM3_MAX_PLANETS 12
#define GM3_MAX_BODIES (GM3_MAX_PLANETS + 3)
#define GM3_MAX_TERMS 4096
#define GM3_ROW 6            /* gear z, theta_1, theta_2, planet z, theta_1, theta_2 */
#define GM3_STATION_ROWS 5   /* station A (2 components), station B (2), the axial spring */
#define GM3_ROW_PAIRS 4      /* (q index, coefficient) pairs of one station row */
#define GM3_MAX_ROLLERS 100  /* rolling elements per row of a sliced planet bearing ([planet] rollers maximum) */
#define GM3_ROLLER_ROW 20    /* values per planet of three_d.roller_rows (three_d.py ROLLER_ROW_VALUES) */
/* the rollers' crown profile of three_d.roller_contact (three_d.py ROLLER_CROWNS), u = 2 (z - z_s) / L:
 * none; circular (its small-drop form D u^2, D the drop at the ends); logarithmic (Lundberg's A ln(1 / (1 - u^2))) */
#define GM3_CROWN_NONE 0
#define GM3_CROWN_CIRCULAR 1
#define GM3_CROWN_LOGARITHMIC 2
#define GM3_BORE 16          /* values per central member of three_d.bore_misalignment (three_d.py BORE_VALUES) */
typedef struct {
    int on;
    /* per planet, mesh (sun 0, ring 1), flank (A 0, B 1): the flank's transverse compression per
     * out-of-plane coordinate (mesh_row) and its face tilt theta_w per out-of-plane coordinate
     * (tilt_row) */
    int n_mesh_row, n_tilt_row;
    double mesh_row[GM3_MAX_PLANETS * 4 * GM3_ROW];
    double tilt_row[GM3_MAX_PLANETS * 4 * GM3_ROW];
    double tilt_stiffness_Nm_per_rad[2];   /* k_tilt at the mean mesh stiffness, sun and ring mesh */
    double face_width_m[2];
    /* per body: axial mass [kg], diametral inertia [kg m^2], polar inertia [kg m^2], axial
     * position of the mass centre [m] */
    int n_body;
    double body[GM3_MAX_BODIES * 4];
    /* the linear remainder of the supports (K_b3d - K_b planar, C likewise): entries (i, j) as
     * i * nq + j of the full q (nq = 6 (N + 3)) */
    int n_terms, n_term_k, n_term_c;
    double term_index[GM3_MAX_TERMS], term_k[GM3_MAX_TERMS], term_c[GM3_MAX_TERMS];
    /* outputs: per body its support's station share of A, radial stiffness and damping per
     * component (2 + 2), axial stiffness and damping; the deviation rows of stations A, B from the
     * mass centre and the axial spring's deflection row ((index, coefficient) pairs, index < 0: none) */
    int n_station, n_station_row;
    double station[GM3_MAX_BODIES * 7];
    double station_row[GM3_MAX_BODIES * GM3_STATION_ROWS * GM3_ROW_PAIRS * 2];
    /* the nonlinear remainder (docs/three-d-dynamics.md; each list empty: none) -- the whole face's
     * tilting stiffness for K_H-beta (sun, ring mesh); per planet, mesh, flank a constant face slope
     * [rad] (lead error); per body the axial bearing's clearance [m] (dead zone +/- it); a double
     * helix (double_helical 1): per flank the half-difference row of its two helices (dh_row) */
    int n_face_tilt, n_tilt_offset, n_axial_gap, double_helical, n_dh_row;
    double face_tilt_stiffness_Nm_per_rad[2];
    double tilt_offset[GM3_MAX_PLANETS * 4];
    double axial_gap_m[GM3_MAX_BODIES];
    double dh_row[GM3_MAX_PLANETS * 4 * GM3_ROW];
    /* tilted planet pins: the supports' constant load K q0 on every coordinate [N, N m] and each
     * station row's offset row . q0 [m] (station forces read row . (q - q0)); empty: none */
    int n_preload, n_station_offset;
    double preload[6 * GM3_MAX_BODIES];
    double station_offset[GM3_MAX_BODIES * 4];
    /* per body the radial clearance at stations A, B [m] (< 0: the planar bearing at the mass centre;
     * >= 0: the radial bearing at the two stations, x3_station_bearing); empty: none */
    int n_station_gap;
    double station_gap_m[GM3_MAX_BODIES * 2];
    /* per body the toothing's axial runout: wobble angle [rad] and phase [rad] (x3_wobble); empty: none */
    int n_wobble;
    double wobble[GM3_MAX_BODIES * 2];
    /* the central members' bearing bores misaligned in the housing (carrier, ring, sun; GM3_BORE each,
     * housing axes): the support's zero q0_h at x, y, theta_1, theta_2; the remainder's K q0_h and
     * C q0_h there; the station rows' offsets (A x, A y, B x, B y).  The kernel turns them into its
     * carrier frame (R(-phi_c)); empty: none */
    int n_bore;
    double bore[3 * GM3_BORE];
    /* face-sliced meshes (docs/three-d-dynamics.md "Face-sliced meshes"): 0 the line spring and
     * tilting spring of each flank; n >= 2: each flank (each helix) is n unilateral springs along
     * the face (x3_slices in gm_kernel.c) */
    int face_slices;
    /* a sliced rolling-element planet bearing (three_d.roller_slices >= 1 laminae per roller; 0: the
     * planar roller law; docs/three-d-dynamics.md): per planet GM3_ROLLER_ROW values -- the tilts' part
     * of the planet's transverse deflection relative to its pin at axial position z, (a0 + z a1) . (planet
     * theta_1, theta_2, carrier theta_1, theta_2), as a0_r[4], a0_t[4], a1_r[4], a1_t[4], then a tilted
     * pin's offsets of a0_r, a0_t, a1_r, a1_t; the stations' axial centres z_A, z_B [m], station A's
     * share of the roller stiffness and the rows' roller length [m] */
    int roller_slices, n_roller_row, n_roller_station;
    double roller_row[GM3_MAX_PLANETS * GM3_ROLLER_ROW];
    double roller_station[4];
    /* the laminae's line-contact law (three_d.roller_contact; empty: the planar law split K w_s / n):
     * each row's roller is a line contact of the rows' length with Q = K_L delta^(10/9) (K_L [N/m^(10/9)],
     * Palmgren's l^(8/9) in it), each lamina K_L / n of it, its deflection less the crown's drop at its
     * centre; values K_L, the crown (GM3_CROWN_*), its drop or scale [m] */
    int n_roller_contact;
    double roller_contact[3];
} gm_three_d;

/* The elastic ring gear in the time domain (docs/elastic-ring.md), derived in Python from the
 * free-ring modes of physics/elastic_ring.py (physics/dynamics/elastic_ring_data.py writes them).
 * Its modal coordinates (unit modal mass) follow the planar ones: q[3 (N + 3) + j].  Per mode
 * GMR_MODE values: nodal diameter n, orientation (0: w = W cos n theta, u_t = B sin n theta;
 * 1: w = W sin n theta, u_t = -B cos n theta), W (radial, neutral axis), V (tangential, neutral
 * axis), B (tangential at the tooth contact, offset z from the neutral axis: V (1 + z/R) + z n W / R)
 * [m per unit coordinate], omega [rad/s], modal damping coefficient 2 zeta omega [1/s]; modes in
 * nondecreasing n.  on = 0: the rigid ring (nothing here is read). */
#define GMR_MAX_MODES 512
#define GMR_MODE 7
#define GMR_MAX_SUPPORTS 360
#define GMR_OOP_MODE 14
#define GMR_OOP_TURN 11
typedef struct {
    int on;
    int n_mode;                       /* values in mode[] (GMR_MODE per mode) */
    double mode[GMR_MAX_MODES * GMR_MODE];
    /* bolts (n_support = 0: the ring held as a whole by its lumped supports): one radial and one
     * tangential spring each [N/m] at fixed ring angles [rad] on the neutral axis; the rigid-ring
     * part of their stiffness is in the [ring] bearing and torsional support (Python wrote the
     * bolts' rigid equivalent there), so the kernel adds only the parts that involve the modes */
    double support_stiffness_N_per_m[2];
    /* each bolt's radial and tangential viscous damper [N s/m] on the rate of its spring's
     * deflection (0 0: none; docs/elastic-ring.md "Supports"); their rigid-ring part, S (c_r + c_t) / 2
     * on translation and S c_t R^2 on rotation, is added to the ring's lumped dampers here (gm_model.c),
     * the kernel adds only the parts that involve the modes (gm_ring.h gmr_supports; against a housing's
 * seat gm_housing.h gmh_ring_bolts, gmh_ring_bolt_seat_dampers) */
    double support_damping_N_s_per_m[2];
    int n_support;
    double support_angle_rad[GMR_MAX_SUPPORTS];
    double neutral_radius_m;          /* R */
    /* 3-D: the ring's out-of-plane modes after its in-plane ones (n_oop_mode = 0: none;
     * gm_ring_oop.h): per mode GMR_OOP_MODE values: nodal diameter n, orientation (0 cos, 1 sin),
     * omega [rad/s], 2 zeta omega [1/s], then gm_ring_oop.h's GMO_COEF coefficients (the ring
     * flanks' row and tilt coefficients, W [m], PHI [rad]); modes in nondecreasing n */
    int n_oop_mode;                   /* values in oop_mode[] */
    double oop_mode[GMR_MAX_MODES * GMR_OOP_MODE];
    /* 3-D, a turning ring: the out-of-plane modes' Coriolis and hoop-stress terms (docs/elastic-ring.md
     * "A turning ring out of its plane"; physics/ring_turning3d.py, the 3-D modal model's G and C on
     * these modes; gm_ring_build.h gmo_build_turning), per mode GMR_OOP_TURN values: its nodal
     * diameter n, orientation and omega [rad/s] (exactly the modes line's: they name the mode), G with
     * the (at most two) modes of its n in the other orientation, g0 g1 [1] and their entries, C with those
     * in its own (itself included), c0 c1 [1] and their entries, an entry counted in this line from 0
     * (an unused slot: 0 and the mode's own entry).  An FMU's cutoff leaves modes out of the modes line
     * but not of this one: a mode left out takes its couplings with it.  n_oop_turning = 0 (no line):
     * no turning terms on these modes */
    int n_oop_turning;                /* values in oop_turning[] */
    double oop_turning[GMR_MAX_MODES * GMR_OOP_TURN];
    /* 3-D, bolts with out-of-plane modes: each bolt's axial [N/m] and tilting (about the ring's
     * tangent) [N m/rad] spring; their rigid-ring part is the 3-D supports' equivalent (Python wrote
     * S k_ax, S (k_ax R^2 + k_tilt) / 2 there), so the kernel adds only what involves the modes
     * (gm_ring_oop.h gmo_bolts).  n_support_oop: values given (0: none; 2 needed with bolts) */
    int n_support_oop;
    double support_oop_stiffness[2];
    /* 3-D, bolts: each bolt's axial [N s/m] and tilting [N m s/rad] viscous damper on the rates of the
     * deflections its axial and tilting springs see (0 0, or no line: none; docs/elastic-ring.md "Bolt
     * dampers").  The kernel takes the whole damper force, its rigid-ring part too (the 3-D supports'
     * dampers do not carry it): gm_ring_oop.h gmo_bolt_dampers, with or without the out-of-plane modes */
    double support_oop_damping[2];
} gm_elastic_ring;

/* A flexible housing (a super-element, docs/housing.md "Time domain"), derived in Python from the
 * housing's own free modes (physics/superelement.py housing_time_modes; its outer edge held, so no
 * rigid-body mode).  Its modal coordinates (unit modal mass) follow the planar ones: q[3 (N + 3) + j].
 * Per mode GMH_MODE values: omega [rad/s], modal damping coefficient 2 zeta omega [1/s], then the
 * mode's seat motion (x [m], y [m], theta [rad] per unit coordinate, housing axes) at the carrier's,
 * the ring's and the sun's seat (0 where a member has no seat in that direction: its bearing keeps
 * the rigid housing).  on = 0: the rigid housing (nothing here is read). */
#define GMH_MAX_MODES 256
#define GMH_MODE 11
/* Seats of six directions under the 3-D model (docs/housing.md "Seats of six directions"; only in
 * the text of a 3-D run whose seats have z or tilts): per mode GMH_MODE3 values, the seat's z [m],
 * tilt_x, tilt_y [rad] per unit coordinate (housing axes, tilts about the mesh mid-plane) at the
 * carrier's, ring's, sun's seat, in mode[]'s order; and per member (carrier, ring, sun)
 * GMH_SUPPORT3_MEMBER values, its housing supports' block of the 3-D remainder over (z, theta_1,
 * theta_2): K (3 x 3, row-major) [N/m, N/rad, N m/rad], then C likewise, isotropic about the axis. */
#define GMH_MODE3 9
#define GMH_SUPPORT3_MEMBER 18
/* gm_internal.h gmh_arrays_t seated[b] bits: the member's x or y rows are nonzero; its z or tilt
 * rows are (gm_housing_build.h) */
#define GMH_SEATED_XY 1
#define GMH_SEATED_3D 2
/* Per-bolt seats of the planar elastic ring on S bolts (docs/elastic-ring.md "On a flexible housing"):
 * per mode, per bolt its housing end's radial and tangential motion per unit coordinate [m] at the
 * bolt's angle (2 S values per mode, modes in mode[]'s order); the ring's seat rows in mode[] are then
 * the bolts' rigid equivalent (physics/dynamics/housing_data.py).  seated[GM_RING] gains
 * GMH_SEATED_BOLTS (gm_housing_build.h). */
#define GMH_MAX_BOLT_VALUES 32768
#define GMH_SEATED_BOLTS 4
typedef struct {
    int on;
    int n_mode;                       /* values in mode[] (GMH_MODE per mode) */
    double mode[GMH_MAX_MODES * GMH_MODE];
    int n_mode3;                      /* values in mode3[] (GMH_MODE3 per mode; 0: seats of three directions) */
    double mode3[GMH_MAX_MODES * GMH_MODE3];
    int n_support3;                   /* values in support3[] (3 GMH_SUPPORT3_MEMBER with mode3) */
    double support3[3 * GMH_SUPPORT3_MEMBER];
    int n_bolt;                       /* values in bolt[] (2 S per mode; 0: the ring's bolts on its whole seat) */
    double bolt[GMH_MAX_BOLT_VALUES];
} gm_housing;

/* The resolved gear set (everything derived in Python: geometry, masses, default phases). */
typedef struct {
    char origin[512];                /* file or preset, for messages */
    int planets;
    int teeth_sun, teeth_planet, teeth_ring;
    double planet_angles_rad[GM_MAX_PLANETS];
    int fixed_member;                /* GM_CARRIER, GM_RING, GM_SUN */
    double base_radius_sun_m, base_radius_planet_m, base_radius_ring_m, carrier_radius_m;
    double alpha_s_rad, alpha_r_rad;
    gm_member member[4];             /* carrier, ring, sun, planet */
    int carrier_bearing_to_ring;     /* 1: the carrier bearing sits between carrier and ring */
    gm_mesh mesh[2];                 /* sun_planet, ring_planet */
    double sun_ring_phase_cycles;    /* given or derived */
    /* errors [um, deg] */
    int has_pin_tangential, has_pin_radial;
    double pin_tangential_um[GM_MAX_PLANETS], pin_radial_um[GM_MAX_PLANETS];
    double runout_um[3], runout_phase_deg[3];        /* carrier (pin circle), ring, sun */
    double planet_runout_um[GM_MAX_PLANETS], planet_runout_phase_deg[GM_MAX_PLANETS];
    double unbalance_um[3], unbalance_phase_deg[3];
    double planet_unbalance_um[GM_MAX_PLANETS], planet_unbalance_phase_deg[GM_MAX_PLANETS];
    gm_three_d x3;                   /* the 3-D model's coefficients (x3.on = 0: planar) */
    gm_elastic_ring xr;              /* the elastic ring's modes (xr.on = 0: the rigid ring) */
    gm_housing xh;                   /* the flexible housing's modes (xh.on = 0: the rigid housing) */
} gm_gearset;

/* Operating point, boundaries and numerics of a run (the Python SimulationOptions). */
typedef struct {
    int input_member;                /* GM_CARRIER, GM_RING, GM_SUN */
    double speed_rpm;                /* of the input member (relative to the fixed member when the frame turns) */
    double output_torque_Nm;         /* load magnitude >= 0 */
    int fixed_member;                /* -1: the gear set's */
    int steps_per_mesh;
    int integrator;                  /* GM_VERLET, GM_RK4 */
    double gravity_m_s2[3];          /* default gravity input, housing axes */
    double frame_speed_rpm;          /* a differential: speed of the fixed member */
    double reference_angle_rad[3];   /* start angles of speed-boundary references */
    int boundary_kind[3];            /* GM_BOUNDARY_DEFAULT or GM_HELD .. GM_FREE */
    double boundary_stiffness_Nm_per_rad[3];  /* NAN: default */
    double boundary_damping_ratio[3];         /* NAN: the file's torsional damping ratio */
    double boundary_damping_Nms_per_rad[3];   /* NAN: from the ratio; else used as given */
    double max_omega_h;              /* step bound omega_max h <= this (default 1; accuracy, docs/dynamics.md) */
} gm_options;

typedef struct gm_model gm_model;

/* -- building -------------------------------------------------------------------------------- */
GM_API int gm_gearset_parse(const char *text, gm_gearset *gs, char *err, size_t errlen);
GM_API void gm_options_default(gm_options *opt);
GM_API gm_model *gm_model_new(const gm_gearset *gs, const gm_options *opt, char *err, size_t errlen);
/* The same, with the inputs the start (static equilibrium) sees (GM_NU values; NULL = nominal:
 * the operating point's torques and speeds, the options' gravity, no housing motion). */
GM_API gm_model *gm_model_new_from(const gm_gearset *gs, const gm_options *opt, const double *U_start, char *err,
                                   size_t errlen);
/* Lines of further "key value" entries applied over a parsed gear set (an FMU's parameters). */
GM_API int gm_gearset_apply(const char *text, gm_gearset *gs, char *err, size_t errlen);
/* Each bolt's housing end h (2 S: radial, tangential [m]) and the whole force it carries f (2 S [N]: its
 * spring's plus its damper's) at the coordinates q and rates v (gm_nq values each; v NULL: the springs'
 * share alone) and the model's reference angles (gm_housing.h gmh_ring_bolt_ends); returns S, 0 (h, f
 * untouched) without per-bolt seats.  The gearbox FMU publishes them (housing.ring_bolt[b]). */
GM_API int gm_ring_bolt_ends(const gm_model *m, const double *q, const double *v, double *h, double *f);
/* The out-of-plane twin for bolts under the 3-D ring's out-of-plane modes: each bolt's axial
 * deflection and twist w (2 S) and its whole axial force and tilting moment f (2 S: spring plus damper;
 * v NULL: the springs' share alone); returns S, 0 (w, f untouched) without such bolts
 * (physics/dynamics/cmodel.py CModel.ring_bolt_out_of_plane). */
GM_API int gm_ring_bolt_out_of_plane(const gm_model *m, const double *q, const double *v, double *w, double *f);
GM_API void gm_model_free(gm_model *m);
GM_API size_t gm_sizeof_gearset(void);
GM_API size_t gm_sizeof_options(void);

/* -- sizes and derived values ---------------------------------------------------------------- */
GM_API int gm_planets(const gm_model *m);
GM_API int gm_nq(const gm_model *m);
GM_API int gm_state_size(const gm_model *m);     /* 1 + 2 nq + 3 + aux */
GM_API int gm_aux_size(const gm_model *m);
/* 1 + 3 nq + 10 N + 7, then gm_internal.h GM3_REC(N) in 3-D, then GMR_REC(N) with the elastic ring */
GM_API int gm_row_width(const gm_model *m);
/* 3-D: the out-of-plane coordinates, 3 (N + 3), after the planar 3 (N + 3) in q (nq = 6 (N + 3));
 * 0 for the planar model. */
GM_API int gm_out_of_plane(const gm_model *m);
/* Elastic ring: its modal coordinates in q after the planar 3 (N + 3) and, in 3-D, after the
 * out-of-plane 3 (N + 3) too; 0 for the rigid ring. */
GM_API int gm_ring_modes(const gm_model *m);
GM_API double gm_mesh_period_s(const gm_model *m);
GM_API double gm_max_step_s(const gm_model *m);
GM_API double gm_highest_natural_frequency_rad_s(const gm_model *m);
GM_API int gm_loaded_flank_b(const gm_model *m);
GM_API int gm_integrator(const gm_model *m);
GM_API void gm_default_inputs(const gm_model *m, double *U);       /* GM_NU values */
GM_API void gm_kinematics(const gm_model *m, double *omega4, double *torque3);  /* carrier, ring, sun, planet; c, r, s */
/* The arrays the kernel runs on (band-limited tables), for the numpy twin and the tests. */
GM_API void gm_arrays(const gm_model *m, double *P, double *C, double *PL, double *KT, double *ET, int *MODE);
GM_API int gm_table_samples(const gm_model *m);
/* The switching instants of stiffness table `table` (K_SUN ..), gm_layout.h GM_MAX_INSTANTS at
 * most: returns their count and, when out is not NULL, writes (position [cycles], stiffness
 * there [N/m]) for each. */
GM_API int gm_jumps(const gm_model *m, int table, double *out);
/* The loaded flanks' forces at the switching instants each advance call meets (gm_internal.h
 * gm_instants: time, sun mesh clock, flank, force); buf NULL: off. */
GM_API void gm_set_instant_log(gm_model *m, double *buf, int cap);
GM_API int gm_instant_count(const gm_model *m);
/* Derived values worth reporting, as "key value" lines (damping coefficients, phases, boundaries). */
GM_API const char *gm_info(const gm_model *m);

/* -- stepping -------------------------------------------------------------------------------- */
/* Advance by dt [s] in ceil(dt / max_step) equal steps, inputs U held.  When rows != NULL, every
 * `every`-th step (from the first) writes a row (gm_row_width values) until `cap` rows; returns the
 * number of rows written, or -1 with a message (non-finite state: the model keeps the state it had
 * before the call).  The number of steps: gm_steps_for(m, dt). */
GM_API int gm_advance(gm_model *m, double dt, const double *U, double *rows, int cap, int every,
                      char *err, size_t errlen);
GM_API int gm_steps_for(const gm_model *m, double dt);
/* The hot path for callers that step often (the Python simulator): the inputs live in the model's
 * own buffer (gm_input_buffer, GM_NU values, write them before each call); gm_step is gm_advance
 * without rows and with the message kept for gm_error.  Returns 0 or -1. */
GM_API double *gm_input_buffer(gm_model *m);
GM_API int gm_step(gm_model *m, double dt);
GM_API const char *gm_error(const gm_model *m);
/* n calls of gm_advance(m, dt, U) without rows, in one C loop: the bare kernel's cost, for the
 * benchmarks (benchmarks/bench_fmu.py).  Returns 0, or -1 as gm_advance. */
GM_API int gm_advance_repeat(gm_model *m, double dt, const double *U, int n, char *err, size_t errlen);
/* Oversampling (0 = off): after each advance call, gm_oversampled holds M samples per mesh of the
 * loaded-flank force [N] at the call's times k T / M, k = 1 .. M (2 N x M values, mesh-major:
 * sun-planet 1..N, ring-planet 1..N), linearly interpolated between the internal steps' samples:
 * the internal rate's signal at M times the communication rate, without changing the step. */
GM_API int gm_set_oversampling(gm_model *m, int M);
GM_API double *gm_oversampled(gm_model *m);
/* Set the reference angle [rad] of member j's speed-boundary coupling (an FMU's speed port: the
 * connected body's angle at the start of a step; during the step it turns at the speed input). */
GM_API void gm_set_reference_angle(gm_model *m, int j, double angle_rad);
/* The recorded values at the current state with inputs U (one row). */
GM_API void gm_row_now(gm_model *m, const double *U, double *row);
GM_API double gm_time(const gm_model *m);

/* -- state ----------------------------------------------------------------------------------- */
GM_API void gm_get_state(const gm_model *m, double *state);      /* gm_state_size values */
GM_API int gm_set_state(gm_model *m, const double *state, char *err, size_t errlen);
GM_API void gm_reset(gm_model *m);
GM_API const double *gm_aux(const gm_model *m);

/* aux layout (all per mesh in the order sun-planet 1..N, ring-planet 1..N, loaded flank):
 *   [0] mesh cycle index (sun clock), [1 .. 2N] maxima of the current cycle, [1+2N ..] of the last
 *   complete cycle, [1+4N ..] maxima within the last advance call, [1+6N] 1 if a cycle completed;
 *   then the statistics of the last advance call (trapezoidal time averages over its internal
 *   grid, end points included): [2+6N] interval length [s], then 2N each of force minimum, force
 *   mean, force mean square, TE minimum, TE maximum, TE mean, TE mean square (TE = the loaded
 *   flank's compression [m]); then [3+20N] a mark in [1, 2) of the (q, v) the last Verlet call
 *   closed with when the next nq values (3-D, elastic ring, housing: the planar ones; the rest
 *   after GM_AUX_WIDTH) are the predicted velocities at which its last step evaluated its end (the
 *   next call from that same state starts from them, so that a step sequence does not depend on how
 *   it is cut into calls; gm_kernel.c tail_mark), else 0. */
#define GM_AUX_VP(n) (3 + 20 * (n))
/* then the envelopes of the last advance call over its internal grid, end points included (no
 * sub-step instants): at GM_AUX_ENV(n) N largest squared planet bearing forces
 * (radial^2 + tangential^2), 2N largest and 2N smallest other-flank forces, then the smallest and
 * the largest compound sun-to-carrier TE r_bs (theta_s - (1 + Z_r / Z_s) theta_c) [m]. */
#define GM_AUX_ENV(n) (GM_AUX_VP(n) + 1 + 3 * ((n) + 3))
#define GM_AUX_WIDTH(n) (GM_AUX_ENV(n) + 5 * (n) + 2)
enum { GM_AUX_STATS_BLOCKS = 7 };
enum { AUX_F_MIN, AUX_F_MEAN, AUX_F_MS, AUX_TE_MIN, AUX_TE_MAX, AUX_TE_MEAN, AUX_TE_MS };
GM_API int gm_aux_stats_offset(const gm_model *m, int block);

/* -- the run summary (gm_summary.c) --------------------------------------------------------------
 * Statistics of every sample of the integrators' grid at t >= from_s since gm_summary_start, in
 * memory that does not grow with the run: what `fmu-gearbox simulate` reports (load sharing,
 * force, TE and bearing extremes, contact fractions, power balance) without keeping the steps.
 * Not part of the model state (gm_get_state / gm_set_state leave it alone); gm_reset clears it
 * (keeping from_s); a failed advance call leaves it as it was before the call. */
GM_API int gm_summary_start(gm_model *m, double from_s);   /* 0, or -1: out of memory */
GM_API int gm_summary_width(const gm_model *m);            /* GM_SUMMARY_WIDTH(N) and the blocks below */
GM_API const double *gm_summary(const gm_model *m);        /* NULL before gm_summary_start */
/* Layout: scalars, then blocks of N values (planets 1..N) at GS_BLOCK(N, block).
 *   GS_FROM start time [s]; GS_SAMPLES samples taken; GS_T_FIRST, GS_T_LAST their first and last
 *   time [s]; GS_CYCLE_FIRST the first sample's mesh cycle (sun clock, floor); GS_CYCLES_SUN,
 *   GS_CYCLES_RING complete loaded cycles counted; GS_W_EXT, GS_W_DISS work of the shaft
 *   boundaries and of the dampers [J]; GS_W_PARAM the parametric work of the stiffness variation
 *   [J] (results.py parametric_work); GS_W_MEMBER (3) work of the carrier, ring, sun shafts [J];
 *   GS_E_FIRST kinetic + elastic energy at the first sample [J]; GS_TE_SC_MIN/MAX the compound
 *   sun-to-carrier TE [m]; GS_BEARING_SQ (3) largest squared housing-bearing force of carrier,
 *   ring, sun [N^2]; GS_SEPARATION, GS_BACK_ONLY, GS_WEDGING (sample, mesh) counts; GS_PREV_*:
 *   the last sample, for the trapezoidal rule.
 *   Blocks: GS_F_MIN, GS_F_MAX, GS_F_SUM (4 each: sun loaded flank, sun other flank, ring loaded,
 *   ring other) [N]; GS_TE_MIN, GS_TE_MAX (2: sun, ring loaded-flank compression) [m];
 *   GS_BEARING_PLANET_SQ [N^2]; GS_LSC_DEV (2: sun, ring) largest |share - 1| over the complete
 *   cycles; GS_SHARE_SUM (2) the shares summed; GS_PREV_K, GS_PREV_C2 (4: sun A, sun B, ring A,
 *   ring B) the last sample's stiffness [N/m] and squared compression [m^2] (with a profile error:
 *   the clocks and their rates, and max(c, 0) or, 3-D line springs, F_k / k [m]); GS_PREV_E (4) the 3-D
 *   line springs' last E / k [m^2] (gm3_line_flank_energy: the parametric work in partial face contact).
 *   After GM_SUMMARY_WIDTH(N), in this order, each only when the model has it (gm_internal.h): the 3-D
 *   outputs' minima, maxima, sums; the elastic ring's deflections' minima, maxima, sums; the per-bolt
 *   seats' largest housing ends and forces; the out-of-plane bolts' largest |axial deflection|, |twist|,
 *   |axial force|, |tilting moment| (GMO_BOLT_STATS blocks of S, the spring and damper's whole load: what
 *   gm_ring_bolt_out_of_plane gives at each sample's q and v). */
enum { GS_FROM, GS_SAMPLES, GS_T_FIRST, GS_T_LAST, GS_CYCLE_FIRST, GS_CYCLES_SUN, GS_CYCLES_RING,
       GS_W_EXT, GS_W_DISS, GS_W_PARAM, GS_W_MEMBER, GS_E_FIRST = GS_W_MEMBER + 3, GS_TE_SC_MIN, GS_TE_SC_MAX,
       GS_BEARING_SQ, GS_SEPARATION = GS_BEARING_SQ + 3, GS_BACK_ONLY, GS_WEDGING,
       GS_PREV_T, GS_PREV_PEXT, GS_PREV_PDISS, GS_PREV_PMEMBER, GS_N_SCALARS = GS_PREV_PMEMBER + 3 };
enum { GS_F_MIN = 0, GS_F_MAX = 4, GS_F_SUM = 8, GS_TE_MIN = 12, GS_TE_MAX = 14, GS_BEARING_PLANET_SQ = 16,
       GS_LSC_DEV = 17, GS_SHARE_SUM = 19, GS_PREV_K = 21, GS_PREV_C2 = 25, GS_PREV_E = 29,
       GS_N_BLOCKS = 33 };
#define GS_BLOCK(n, b) (GS_N_SCALARS + (b) * (n))
#define GM_SUMMARY_WIDTH(n) (GS_N_SCALARS + GS_N_BLOCKS * (n))

#endif
