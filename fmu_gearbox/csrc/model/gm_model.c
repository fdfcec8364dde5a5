/* gm_model.c -- from a resolved gear set and run options to a model that steps: the operating
 * point (Willis kinematics), the arrays of gm_layout.h (damping from ratios, shaft boundaries,
 * phases, errors), the static-equilibrium start, the step size and the band-limited tables;
 * then advancing, recording and the complete state.
 *
 * The C twin of physics/dynamics/assemble.py, kinematics.py and the initial-state part of
 * simulator.py (their docstrings say why each choice is made); the tests compare the arrays, the
 * start state and the step with the Python versions.
 */
#include "gm_internal.h"
#include "gm_ring_build.h"
#include "gm_housing_build.h"
#include "gm_three_d_build.h"
#include "gm_housing.h"   /* gmh_ring_bolt_ends */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define UM 1e-6
#define RPM (2.0 * PI / 60.0)
/* A fixed member without a torsional support is held this many times stiffer than its meshes
 * (gearset.py FIXED_MEMBER_STIFFNESS_FACTOR); the same factor makes a stiff default shaft. */
#define STIFF_SHAFT_FACTOR 10.0
/* The largest static loaded-flank compression a run may start from, in base pitches (the
 * rated loads of the seeds' gear sets give 0.001 to 0.01). */
#define STATIC_DEFLECTION_LIMIT 0.1

struct gm_model {
    gm_arrays_t d;              /* the kernel's arrays (band-limited tables) */
    gm3_arrays_t x3;            /* the 3-D model's (d.x3 points here when it is on) */
    gm_three_d x3g;             /* its coefficients, copied from the gear set */
    gmr_arrays_t xr;            /* the elastic ring's (d.xr points here when it is on) */
    gmh_arrays_t xh;            /* the flexible housing's (d.xh points here when it is on) */
    int aux_width;              /* GM_AUX_WIDTH(N), and the 3-D velocities of the Verlet tail */
    int integrator, steps_per_mesh;
    double mesh_period_s, max_step_s, omega_max;
    double omega[4], torque[3]; /* carrier, ring, sun, planet; carrier, ring, sun */
    int loaded_b;
    double U0[GM_NU];           /* default inputs */
    /* state */
    double t;
    double *q, *v, tref[3], *aux;
    double *q0;                 /* the initial (q, v, tref) */
    /* scratch */
    double *work, *tq, *tv, *taux;
    double U_in[GM_NU];         /* the input buffer of gm_step */
    gm_oversample os;           /* M = 0: off */
    gm_instants ilog;           /* buf NULL: off (gm_set_instant_log) */
    double *summary, *tsummary; /* the run summary and its copy during a call (NULL: off) */
    double last_h;              /* the last advance call's step [s] (gm_row_now's sample window) */
    int fresh;                  /* 1 at the start (gm_reset, or its state set back) until an advance call */
    char err[GM_ERRLEN];        /* gm_step's last message */
    char info[8192];
};

void gm_put(char *err, size_t errlen, const char *fmt, ...) {
    if (!err || errlen < 2) return;
    size_t used = strlen(err);
    if (used + 2 >= errlen) return;
    if (used) { err[used++] = '\n'; err[used] = 0; }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err + used, errlen - used, fmt, ap);
    va_end(ap);
}

double gm_frac(double x) {
    double f = x - floor(x);
    return (fabs(f - 1.0) < 1e-12 || fabs(f) < 1e-12) ? 0.0 : f;
}

static void info_add(gm_model *m, const char *fmt, ...) {
    size_t used = strlen(m->info);
    if (used + 2 >= sizeof(m->info)) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m->info + used, sizeof(m->info) - used, fmt, ap);
    va_end(ap);
    used = strlen(m->info);
    if (used + 1 < sizeof(m->info)) { m->info[used] = '\n'; m->info[used + 1] = 0; }
}

GM_API void gm_options_default(gm_options *o) {
    memset(o, 0, sizeof(*o));
    o->input_member = GM_SUN;
    o->speed_rpm = 1000.0;
    o->output_torque_Nm = 0.0;
    o->fixed_member = -1;
    o->steps_per_mesh = 64;
    o->integrator = GM_VERLET;
    /* omega_max h <= 1: well inside the stability limits (2 for Verlet, 2.8 for RK4) */
    o->max_omega_h = 1.0;
    for (int j = 0; j < 3; j++) {
        o->boundary_kind[j] = GM_BOUNDARY_DEFAULT;
        o->boundary_stiffness_Nm_per_rad[j] = NAN;
        o->boundary_damping_ratio[j] = NAN;
        o->boundary_damping_Nms_per_rad[j] = NAN;
    }
}

GM_API size_t gm_sizeof_options(void) { return sizeof(gm_options); }

/* -- checks ------------------------------------------------------------------------------------ */

static int check_options(const gm_options *o, char *err, size_t errlen) {
    int bad = 0;
#define BAD(...) do { gm_put(err, errlen, __VA_ARGS__); bad = 1; } while (0)
    if (o->input_member < 0 || o->input_member > 2) BAD("input_member: must be one of carrier, ring, sun");
    if (o->fixed_member < -1 || o->fixed_member > 2) BAD("fixed_member: must be one of carrier, ring, sun");
    if (!(isfinite(o->speed_rpm) && o->speed_rpm != 0.0))
        BAD("speed_rpm: must be a finite non-zero number (it sets the mesh period), got %g", o->speed_rpm);
    if (!(isfinite(o->output_torque_Nm) && o->output_torque_Nm >= 0.0))
        BAD("output_torque_Nm: must be a finite number >= 0 (a load magnitude), got %g", o->output_torque_Nm);
    if (!isfinite(o->frame_speed_rpm)) BAD("frame_speed_rpm: must be a finite number, got %g", o->frame_speed_rpm);
    if (o->steps_per_mesh < 8 || o->steps_per_mesh > 100000)
        BAD("steps_per_mesh: must be an integer between 8 and 100000, got %d", o->steps_per_mesh);
    if (o->integrator != GM_VERLET && o->integrator != GM_RK4) BAD("integrator: must be one of verlet, rk4");
    if (!(isfinite(o->max_omega_h) && o->max_omega_h > 0.0 && o->max_omega_h <= 1.0))
        BAD("max_omega_h: must be a number in (0, 1] (omega_max h: 1 is the stability bound used by default), got %g",
            o->max_omega_h);
    for (int i = 0; i < 3; i++) {
        if (!isfinite(o->gravity_m_s2[i])) BAD("gravity: a vector must have 3 finite components (housing axes, m/s^2)");
        if (!isfinite(o->reference_angle_rad[i]))
            BAD("reference_angles_rad.%s: must be a finite angle, got %g", gm_member_name(i), o->reference_angle_rad[i]);
        if (o->boundary_kind[i] < GM_BOUNDARY_DEFAULT || o->boundary_kind[i] > GM_FREE)
            BAD("boundary.%s.kind: must be one of held, speed, torque, free", gm_member_name(i));
        double k = o->boundary_stiffness_Nm_per_rad[i], z = o->boundary_damping_ratio[i], c = o->boundary_damping_Nms_per_rad[i];
        if (!isnan(k) && !(isfinite(k) && k >= 0.0))
            BAD("boundary.%s.stiffness_Nm_per_rad: must be a finite number >= 0, got %g", gm_member_name(i), k);
        if (!isnan(z) && !(isfinite(z) && z >= 0.0))
            BAD("boundary.%s.damping_ratio: must be a finite number >= 0, got %g", gm_member_name(i), z);
        if (!isnan(c) && !(isfinite(c) && c >= 0.0))
            BAD("boundary.%s.damping_Nms_per_rad: must be a finite number >= 0, got %g", gm_member_name(i), c);
    }
#undef BAD
    return bad;
}

/* The values an FMU parameter or a file key can change after Python checked the file. */
static int check_tunables(const gm_gearset *gs, char *err, size_t errlen) {
    int bad = 0;
    static const char *MEMBERS[4] = {"carrier", "ring", "sun", "planet"};
    static const char *MESHES[2] = {"sun_planet", "ring_planet"};
#define NONNEG(value, ...) do { double v_ = (value); if (!(isfinite(v_) && v_ >= 0.0)) { \
        gm_put(err, errlen, __VA_ARGS__); gm_put(err, errlen, "  (got %g)", v_); bad = 1; } } while (0)
    for (int i = 0; i < 4; i++) {
        NONNEG(gs->member[i].bearing_clearance_um, "%s.bearing_clearance_um: must be a finite number >= 0", MEMBERS[i]);
        NONNEG(gs->member[i].bearing_damping_ratio, "%s.bearing_damping_ratio: must be a finite number >= 0", MEMBERS[i]);
    }
    for (int i = 0; i < 2; i++)
        NONNEG(gs->xr.support_damping_N_s_per_m[i], "elastic_ring.support_%s_damping_N_s_per_m: must be a finite "
               "number >= 0", i ? "tangential" : "radial");
    for (int i = 0; i < 2; i++) {
        const gm_mesh *g = &gs->mesh[i];
        if (!isnan(g->backlash_um))
            NONNEG(g->backlash_um, "mesh.%s.backlash_um: must be a finite number >= 0", MESHES[i]);
        NONNEG(g->damping_ratio, "mesh.%s.damping_ratio: must be a finite number >= 0", MESHES[i]);
    }
    for (int j = 0; j < 3; j++) {
        NONNEG(gs->runout_um[j], "errors.eccentricity.%s_um: must be a finite number >= 0", MEMBERS[j]);
        NONNEG(gs->unbalance_um[j], "errors.unbalance.%s_um: must be a finite number >= 0", MEMBERS[j]);
    }
    for (int k = 0; k < gs->planets; k++) {
        if (!isfinite(gs->pin_tangential_um[k]) || !isfinite(gs->pin_radial_um[k])) {
            gm_put(err, errlen, "errors.planet_pin: planet %d: pin errors must be finite numbers", k + 1);
            bad = 1;
        }
    }
    if (gs->teeth_sun < 1 || gs->teeth_planet < 1 || gs->teeth_ring < 1) {
        gm_put(err, errlen, "%s: [gearset] teeth: must be positive", gs->origin);
        bad = 1;
    }
#undef NONNEG
    return bad;
}

/* -- kinematics (kinematics.py solve_kinematics, plus the turning frame of assemble.py) ------- */

static int kinematics(const gm_gearset *gs, const gm_options *o, gm_model *m, int *output, char *err, size_t errlen) {
    int in = o->input_member, fix = o->fixed_member < 0 ? gs->fixed_member : o->fixed_member;
    if (in == fix) {
        gm_put(err, errlen, "input member and fixed member are both '%s': choose two different members", gm_member_name(in));
        return 1;
    }
    int out = 3 - in - fix;
    double zs = gs->teeth_sun, zr = gs->teeth_ring, zp = gs->teeth_planet;
    double coeff[3];
    coeff[GM_SUN] = zs;
    coeff[GM_RING] = zr;
    coeff[GM_CARRIER] = -(zs + zr);
    double speed = o->speed_rpm * RPM;
    double *w = m->omega;
    w[fix] = 0.0;
    w[in] = speed;
    w[out] = -(coeff[in] * speed) / coeff[out];
    w[3] = w[GM_CARRIER] - zs * (w[GM_SUN] - w[GM_CARRIER]) / zp;
    for (int j = 0; j < 3; j++) m->torque[j] = 0.0;
    if (o->output_torque_Nm > 0.0) {
        if (w[out] == 0.0) {
            gm_put(err, errlen, "output member does not turn at this operating point; the load torque is undefined");
            return 1;
        }
        double t_out = -o->output_torque_Nm * copysign(1.0, w[out]);
        double scale = t_out / coeff[out];
        for (int j = 0; j < 3; j++) m->torque[j] = scale * coeff[j];
    }
    if (o->frame_speed_rpm != 0.0) {
        /* a turning frame adds the same speed to every member (Willis: relative speeds, torques
         * and the mesh frequency do not change); the load opposes the output's absolute rotation */
        double w_f = o->frame_speed_rpm * 2.0 * PI / 60.0;
        if ((w[out] + w_f) * w[out] < 0.0)
            for (int j = 0; j < 3; j++) m->torque[j] = -m->torque[j];
        for (int j = 0; j < 4; j++) w[j] = w[j] + w_f;
    }
    double f_mesh = zs * fabs(w[GM_SUN] - w[GM_CARRIER]) / (2.0 * PI);
    if (!(f_mesh > 0.0) || !isfinite(f_mesh)) {
        gm_put(err, errlen, "speed_rpm: the operating point has no mesh frequency (sun and carrier turn together)");
        return 1;
    }
    m->mesh_period_s = 1.0 / f_mesh;
    *output = out;
    m->loaded_b = !(m->torque[GM_SUN] >= 0.0);
    (void)fix;
    return 0;
}

/* -- arrays (assemble.py assemble) ------------------------------------------------------------ */

static double shaft_stiffness(const gm_gearset *gs, int j, const char **how) {
    const gm_member *d = &gs->member[j];
    if (d->torsional_stiffness_N_per_m > 0.0) {
        *how = "the file's / the fixed member's torsional support";
        return d->torsional_stiffness_N_per_m * d->radius_m * d->radius_m;
    }
    double k_u, n = gs->planets;
    if (j == GM_CARRIER) {
        double kb = fmax(gs->member[3].bearing_stiffness_N_per_m[0], gs->member[3].bearing_stiffness_N_per_m[1]);
        k_u = STIFF_SHAFT_FACTOR * n * kb;
    } else {
        k_u = STIFF_SHAFT_FACTOR * n * gs->mesh[j == GM_SUN ? GM_SUN_PLANET : GM_RING_PLANET].mean_stiffness_N_per_m;
    }
    *how = j == GM_CARRIER ? "10 x its planet bearings (stiff shaft)" : "10 x its meshes (stiff shaft)";
    return k_u * d->radius_m * d->radius_m;
}

static int assemble(const gm_gearset *gs, const gm_options *o, gm_model *m, char *err, size_t errlen) {
    gm_arrays_t *d = &m->d;
    int n = gs->planets, out;
    if (kinematics(gs, o, m, &out, err, errlen)) return 1;
    int fix = o->fixed_member < 0 ? gs->fixed_member : o->fixed_member;
    int turning = o->frame_speed_rpm != 0.0;
    double *P = d->P;
    memset(P, 0, sizeof(d->P));
    const gm_member *pl = &gs->member[3];
    P[P_RBS] = gs->base_radius_sun_m;
    P[P_RBR] = gs->base_radius_ring_m;
    P[P_RBP] = gs->base_radius_planet_m;
    P[P_RC] = gs->carrier_radius_m;
    P[P_SA_S] = sin(gs->alpha_s_rad);
    P[P_CA_S] = cos(gs->alpha_s_rad);
    P[P_SA_R] = sin(gs->alpha_r_rad);
    P[P_CA_R] = cos(gs->alpha_r_rad);
    P[P_ZS] = gs->teeth_sun;
    P[P_ZR] = gs->teeth_ring;
    P[P_MP] = pl->mass_kg;
    P[P_IP] = pl->inertia_kgm2;
    double kpr = pl->bearing_stiffness_N_per_m[0], kpt = pl->bearing_stiffness_N_per_m[1];
    P[P_KPR] = kpr;
    P[P_KPT] = kpt;
    P[P_CPR] = 2 * pl->bearing_damping_ratio * sqrt(kpr * pl->mass_kg);
    P[P_CPT] = 2 * pl->bearing_damping_ratio * sqrt(kpt * pl->mass_kg);
    P[P_GAP_P] = pl->bearing_clearance_um * UM;
    P[P_NROLL] = pl->rollers;
    P[P_KROLL] = isnan(pl->roller_contact_stiffness) ? 0.0 : pl->roller_contact_stiffness;
    P[P_NEXP] = pl->roller_exponent;
    P[P_CAGE] = pl->cage_ratio;
    P[P_LOADED_B] = m->loaded_b ? 1.0 : 0.0;
    P[P_CB_RING] = gs->carrier_bearing_to_ring ? 1.0 : 0.0;
    if (pl->rollers > 0 && !(P[P_KROLL] > 0.0)) {
        gm_put(err, errlen, "%s: [planet] roller_contact_stiffness: a rolling-element bearing (rollers = %d) needs a contact "
               "stiffness > 0", gs->origin, pl->rollers);
        return 1;
    }

    double back_phase[2];
    int mm = d->m;
    for (int mesh = 0; mesh < 2; mesh++) {
        const gm_mesh *g = &gs->mesh[mesh];
        int central = mesh == GM_SUN_PLANET ? GM_SUN : GM_RING;
        double rb = mesh == GM_SUN_PLANET ? gs->base_radius_sun_m : gs->base_radius_ring_m;
        double rbp = gs->base_radius_planet_m;
        double m_eq = 1.0 / (rb * rb / gs->member[central].inertia_kgm2 + rbp * rbp / pl->inertia_kgm2);
        double c = 2 * g->damping_ratio * sqrt(g->mean_stiffness_N_per_m * m_eq);
        P[mesh == GM_SUN_PLANET ? P_CM_S : P_CM_R] = c;
        double b = isnan(g->backlash_um) ? -1.0 : g->backlash_um * UM;
        int ia = mesh == GM_SUN_PLANET ? P_BA_S : P_BA_R, ib = mesh == GM_SUN_PLANET ? P_B_S : P_B_R;
        P[ia] = m->loaded_b ? b : 0.0;
        P[ib] = m->loaded_b ? 0.0 : b;
        P[mesh == GM_SUN_PLANET ? P_KB_S : P_KB_R] = 1.0;
        int kd = mesh == GM_SUN_PLANET ? K_SUN : K_RING, kb = mesh == GM_SUN_PLANET ? K_SUN_BACK : K_RING_BACK;
        if (gm_mesh_tables(gs, mesh, mm, d->KT + (size_t)kd * mm, d->KT + (size_t)kb * mm,
                           d->ET + (size_t)(mesh == GM_SUN_PLANET ? E_SUN : E_RING) * mm, &back_phase[mesh], err, errlen))
            return 1;
        info_add(m, "mesh.%s.damping_Ns_per_m %.17g", mesh == GM_SUN_PLANET ? "sun_planet" : "ring_planet", c);
    }
    P[P_HAS_TE] = 0.0;
    for (int i = 0; i < GM_NE * mm; i++)
        if (d->ET[i] != 0.0) { P[P_HAS_TE] = 1.0; break; }
    /* the tables sampled from a trigonometric series are read by the cubic (gm_internal.h gm_table):
     * a Fourier wave's (both flanks), a profile error's without tip relief (assemble.py cubic_tables) */
    int cubic = 0;
    for (int mesh = 0; mesh < 2; mesh++) {
        const gm_mesh *g = &gs->mesh[mesh];
        if (g->model == GM_MODEL_FOURIER)
            cubic |= mesh == GM_SUN_PLANET ? (1 << K_SUN) | (1 << K_SUN_BACK) : (1 << K_RING) | (1 << K_RING_BACK);
        if (g->n_profile_error > 0 && !(g->tip_relief_um > 0.0 && g->tip_relief_length_mm > 0.0))
            cubic |= 1 << GM_CUBIC_E(mesh == GM_SUN_PLANET ? E_SUN : E_RING);
    }
    P[P_CUBIC] = (double)cubic;

    /* shaft boundaries: input at speed through a shaft, output loaded by a torque, fixed member
     * held (driven at the frame speed through a shaft when the operating point turns) */
    int kind[3];
    kind[o->input_member] = GM_SPEED;
    kind[out] = GM_TORQUE;
    kind[fix] = turning ? GM_SPEED : GM_HELD;
    for (int j = 0; j < 3; j++)
        if (o->boundary_kind[j] != GM_BOUNDARY_DEFAULT) kind[j] = o->boundary_kind[j];
    if (turning && kind[fix] == GM_HELD) {
        gm_put(err, errlen, "boundary.%s: the member turns at frame_speed_rpm = %g; it cannot be held (give it a speed "
               "boundary)", gm_member_name(fix), o->frame_speed_rpm);
        return 1;
    }
    static const char *KINDS[4] = {"held", "speed", "torque", "free"};
    for (int j = 0; j < 3; j++) {
        const gm_member *g = &gs->member[j];
        double *Cj = d->C[j];
        memset(Cj, 0, sizeof(d->C[j]));
        Cj[C_M] = g->mass_kg;
        Cj[C_I] = g->inertia_kgm2;
        double kx = g->bearing_stiffness_N_per_m[0], ky = g->bearing_stiffness_N_per_m[1], zb = g->bearing_damping_ratio;
        Cj[C_KX] = kx;
        Cj[C_KY] = ky;
        Cj[C_CX] = 2 * zb * sqrt(kx * g->mass_kg);
        Cj[C_CY] = 2 * zb * sqrt(ky * g->mass_kg);
        /* an elastic ring's bolt dampers: their rigid-ring part on the lumped support (the kernel adds
         * the parts that involve the modes, gm_ring.h gmr_supports) */
        const double *cb = gs->xr.support_damping_N_s_per_m;
        const int bolt_dampers = j == GM_RING && gs->xr.on && gs->xr.n_support && (cb[0] != 0.0 || cb[1] != 0.0);
        if (bolt_dampers) {
            Cj[C_CX] += 0.5 * gs->xr.n_support * (cb[0] + cb[1]);
            Cj[C_CY] += 0.5 * gs->xr.n_support * (cb[0] + cb[1]);
        }
        Cj[C_GAP] = g->bearing_clearance_um * UM;
        Cj[C_RUN] = j != GM_CARRIER ? gs->runout_um[j] * UM : 0.0;
        Cj[C_RUN_PH] = gs->runout_phase_deg[j] * (PI / 180.0);
        Cj[C_UNB] = gs->unbalance_um[j] * UM;
        Cj[C_UNB_PH] = gs->unbalance_phase_deg[j] * (PI / 180.0);
        if (kind[j] == GM_HELD || kind[j] == GM_SPEED) {
            const char *how;
            double k_t = shaft_stiffness(gs, j, &how);
            if (!isnan(o->boundary_stiffness_Nm_per_rad[j])) { k_t = o->boundary_stiffness_Nm_per_rad[j]; how = "given"; }
            double zt = !isnan(o->boundary_damping_ratio[j]) ? o->boundary_damping_ratio[j] : g->torsional_damping_ratio;
            Cj[C_KT] = k_t;
            Cj[C_CT] = 2 * zt * sqrt(k_t * g->inertia_kgm2);
            if (!isnan(o->boundary_damping_Nms_per_rad[j])) Cj[C_CT] = o->boundary_damping_Nms_per_rad[j];
            if (bolt_dampers) Cj[C_CT] += gs->xr.n_support * cb[1] * gs->xr.neutral_radius_m * gs->xr.neutral_radius_m;
            d->MODE[j] = MODE_COUPLED;
            info_add(m, "boundary.%s %s %.17g %.17g %s", gm_member_name(j), KINDS[kind[j]], k_t, Cj[C_CT], how);
        } else {
            d->MODE[j] = kind[j] == GM_TORQUE ? MODE_TORQUE : MODE_FREE;
            info_add(m, "boundary.%s %s", gm_member_name(j), KINDS[kind[j]]);
        }
        /* default inputs: the operating point's torques, the speeds of speed boundaries */
        m->U0[U_TORQUE + j] = m->torque[j];
        m->U0[U_SPEED + j] = kind[j] == GM_SPEED ? m->omega[j] : 0.0;
        m->U0[U_GRAVITY + j] = o->gravity_m_s2[j];
    }

    /* planets: angles, lines of action, phases, pin errors, runout, unbalance */
    double a_s = gs->alpha_s_rad, a_r = gs->alpha_r_rad, g_rs = gs->sun_ring_phase_cycles;
    double e_c = gs->runout_um[GM_CARRIER] * UM, b_c = gs->runout_phase_deg[GM_CARRIER] * (PI / 180.0);
    char ph_s[2048], ph_r[2048];   /* the phases, for gm_info */
    size_t used[2] = {0, 0};
    ph_s[0] = ph_r[0] = 0;
    for (int k = 0; k < n; k++) {
        double *L = d->PL + (size_t)k * GM_NL;
        double psi = gs->planet_angles_rad[k];
        L[L_PSI] = psi;
        L[L_COS] = cos(psi);
        L[L_SIN] = sin(psi);
        L[L_ES_X] = -sin(psi - a_s);
        L[L_ES_Y] = cos(psi - a_s);
        L[L_ESB_X] = -sin(psi + a_s);
        L[L_ESB_Y] = cos(psi + a_s);
        L[L_ER_X] = -sin(psi + a_r);
        L[L_ER_Y] = cos(psi + a_r);
        L[L_ERB_X] = -sin(psi - a_r);
        L[L_ERB_Y] = cos(psi - a_r);
        double g_s = gm_frac(gs->teeth_sun * psi / (2.0 * PI));
        double g_r = gm_frac(-gs->teeth_ring * psi / (2.0 * PI));
        L[L_GS] = g_s;
        L[L_GSB] = g_s + back_phase[GM_SUN_PLANET];
        L[L_GR] = g_r + g_rs;
        L[L_GRB] = g_r + g_rs + back_phase[GM_RING_PLANET];
        double pin_t = gs->pin_tangential_um[k] * UM, pin_r = gs->pin_radial_um[k] * UM;
        pin_r = pin_r + e_c * cos(b_c - psi);
        pin_t = pin_t + e_c * sin(b_c - psi);
        L[L_PIN_R] = pin_r;
        L[L_PIN_T] = pin_t;
        L[L_RUN] = gs->planet_runout_um[k] * UM;
        L[L_RUN_PH] = gs->planet_runout_phase_deg[k] * (PI / 180.0);
        L[L_UNB] = gs->planet_unbalance_um[k] * UM;
        L[L_UNB_PH] = gs->planet_unbalance_phase_deg[k] * (PI / 180.0);
        used[0] += snprintf(ph_s + used[0], sizeof(ph_s) - used[0], " %.17g", g_s);
        used[1] += snprintf(ph_r + used[1], sizeof(ph_r) - used[1], " %.17g", g_r);
    }
    info_add(m, "loaded_flank %s", m->loaded_b ? "B" : "A");
    info_add(m, "phases.sun_planet%s", ph_s);
    info_add(m, "phases.ring_planet%s", ph_r);
    info_add(m, "phases.sun_ring %.17g", g_rs);
    info_add(m, "phases.back_side.sun_planet %.17g", back_phase[GM_SUN_PLANET]);
    info_add(m, "phases.back_side.ring_planet %.17g", back_phase[GM_RING_PLANET]);
    return 0;
}

/* -- static equilibrium (simulator.py _static_equilibrium) ------------------------------------ */

/* The linear model whose static equilibrium starts a run: mean stiffness, no static TE, no
 * backlash, no clearances, the loaded flank always engaged (assemble.py KernelData.mean_linear). */
static void mean_linear(const gm_arrays_t *d, gm_arrays_t *lin, double *KT, double *ET, gm3_arrays_t *x3) {
    *lin = *d;
    if (d->x3) {   /* 3-D: its axial and station clearances off too */
        *x3 = *d->x3;
        x3->no_clearance = 1;
        lin->x3 = x3;
    }
    lin->KT = KT;   /* tables of its own: d's are not touched */
    memset(lin->NJ, 0, sizeof(lin->NJ));
    lin->ET = ET;
    double *P = lin->P;
    if (!(P[P_LOADED_B] > 0.0)) {
        P[P_BA_S] = 0.0; P[P_B_S] = -1.0; P[P_BA_R] = 0.0; P[P_B_R] = -1.0;
    } else {
        P[P_BA_S] = -1.0; P[P_B_S] = 0.0; P[P_BA_R] = -1.0; P[P_B_R] = 0.0;
    }
    P[P_GAP_P] = 0.0;
    P[P_NROLL] = 0.0;
    P[P_ALWAYS] = 1.0;
    P[P_HAS_TE] = 0.0;
    for (int j = 0; j < 3; j++) lin->C[j][C_GAP] = 0.0;
    for (int k = 0; k < GM_NK; k++) {
        double s = 0.0;
        for (int i = 0; i < d->m; i++) s += d->KT[(size_t)k * d->m + i];
        double mean = s / d->m;
        for (int i = 0; i < d->m; i++) lin->KT[(size_t)k * d->m + i] = mean;
    }
    memset(lin->ET, 0, sizeof(double) * GM_NE * d->m);
}

/* The finite-difference steps of the equilibrium Jacobians: 1 µm in a translation, 1 µm at the
 * member's radius in a rotation (static_equilibrium and the 3-D start's re-solve). */
static void equilibrium_scales(const gm_arrays_t *lin, int n, int nq, double *scale) {
    for (int i = 0; i < nq; i++) scale[i] = 1e-6;
    scale[2] = 1e-6 / lin->P[P_RC];
    scale[5] = 1e-6 / lin->P[P_RBR];
    scale[8] = 1e-6 / lin->P[P_RBS];
    for (int k = 0; k < n; k++) scale[11 + 3 * k] = 1e-6 / lin->P[P_RBP];
}

/* The Jacobian of the accelerations in q at (q, v) by central differences of the scales' steps,
 * row-major nq x nq into jac (rp, rm: nq each; rec: a record's room), q restored. */
static void equilibrium_jacobian(const gm_arrays_t *lin, double *q, const double *v, const double *tref,
                                 const double *U, const double *scale, int nq, double *jac, double *rp, double *rm,
                                 double *rec) {
    for (int i = 0; i < nq; i++) {
        double qi = q[i];
        q[i] = qi + scale[i];
        gm_evaluate(lin, q, v, tref, U, rp, rec, 0);
        q[i] = qi - scale[i];
        gm_evaluate(lin, q, v, tref, U, rm, rec, 0);
        q[i] = qi;
        for (int r = 0; r < nq; r++) jac[(size_t)r * nq + i] = (rp[r] - rm[r]) / (2 * scale[i]);
    }
}

/* -- a direction of (almost) no stiffness (issue 22) ------------------------------------------ */

/* Coordinate i's body and motion, for a message ("the sun's axial position z"), into buf, and the
 * gear-set key whose support would stiffen it into key (returns 0 when there is none: a planet's spin
 * on its pin, a housing mode).  Layout: gm_layout.h (planar: carrier, ring, sun x, y, theta, then each
 * planet's zeta, eta, phi), gm_internal.h (3-D: each body's z, theta_1, theta_2 after them; then the
 * elastic ring's and the housing's modal coordinates).  No static buffer: models live in threads. */
static int coordinate_name(const gm_arrays_t *d, int i, char *buf, size_t len, char *key, size_t keylen) {
    static const char *BODY[3] = {"carrier", "ring", "sun"};
    static const char *PLANAR[3] = {"x", "y", "angle"}, *PLANET[3] = {"radial zeta", "tangential eta", "spin phi"};
    static const char *OOP[3] = {"axial position z", "tilt theta_1", "tilt theta_2"};
    const int nqp = 3 * (d->n + 3);
    key[0] = 0;
    if (i < 9) {
        snprintf(buf, len, "the %s's %s", BODY[i / 3], PLANAR[i % 3]);
        snprintf(key, keylen, "[%s] %s", BODY[i / 3], i % 3 == 2 ? "torsional_stiffness_N_per_m"
                                                                 : "bearing_stiffness_N_per_m");
    } else if (i < nqp) {
        snprintf(buf, len, "planet %d's %s", (i - 9) / 3 + 1, PLANET[(i - 9) % 3]);
        if ((i - 9) % 3 != 2) snprintf(key, keylen, "[planet] bearing_stiffness_N_per_m");
    } else if (d->x3 && i < 2 * nqp) {
        int b = (i - nqp) / 3, c = (i - nqp) % 3;
        const char *who = b < 3 ? BODY[b] : "planet";
        if (b < 3) snprintf(buf, len, "the %s's %s", who, OOP[c]);
        else snprintf(buf, len, "planet %d's %s", b - 2, OOP[c]);
        snprintf(key, keylen, "[three_d.%s] %s", who, c == 0 ? "axial_stiffness_N_per_m" : "tilting_stiffness_Nm_per_rad");
    } else if (d->xr && i >= d->xr->nqp && i < d->xr->nqp + d->xr->ne) {
        snprintf(buf, len, "the elastic ring's mode %d", i - d->xr->nqp + 1);
        snprintf(key, keylen, "[elastic_ring] rim_thickness_mm");
    } else {
        snprintf(buf, len, "the housing's mode %d", d->xh ? i - d->xh->nqp + 1 : i + 1);
    }
    return key[0] != 0;
}

/* The start's linear model along its directions of least stiffness: the singular value
 * decomposition of its Jacobian in the start's steps (S^-1 J S, S the steps: 1 um at the radius, so
 * that translations and rotations weigh alike), the right singular vectors whose singular value is
 * below 1e-6 of the largest.  Two kinds:
 *  - no stiffness: at or below the solve's rcond (1e-12 of the largest), which gm_lstsq drops.  The
 *    threshold is round-off's: a support of exactly zero reads 1e-20 to 1e-19 of the largest (the
 *    central differences' rounding, eps |a| / h over a row's few dozen terms, bounds it by ~1e-14),
 *    seven orders under rcond, and the softest real support met, guo2014-pg-a's floating sun on its
 *    100 N/m, reads 3e-12.  Where the load has a component along such a direction (the left vector's
 *    share of what the start leaves unbalanced above 1e-6 of the load's, which rounding, ~1e-14 of it,
 *    does not reach) the least-squares start is no equilibrium but an acceleration: refused (1).
 *  - soft: above rcond, solved, but the load drives the start along it beyond small deflections (a
 *    tenth of the smaller base pitch, the meshes' own limit) -- the floating sun under a helix's
 *    thrust sits 0.65 m down the axis (guo2014-pg-a).  The linear model's equilibrium all the same
 *    (an axial shift enters nothing nonlinear; the forces are the statically determined ones), so
 *    the start stands and the note goes to note (2): the start's refusals for other reasons then
 *    name it first, since it is the likely cause (issue 22: not the rim).
 * Neither: the rigid rotation of the gear set (a vector all in the bodies' angles to 1e-6) -- two
 * torque ports leave it free, the operating point's torques balance along it (their power is zero)
 * and a run turns it as its inputs say; and a direction with a tenth or more of its weight in the
 * elastic ring's or the housing's modes (a soft rim: the rim's own deflection check and message; a soft
 * rim's near-null vectors mix its modes with the bodies' axial motions).  q may be non-finite (the solve
 * failed): every direction below 1e-6 is then the likely cause (2).  Returns 0, 1 or 2 (the message in
 * note), -1 out of memory. */
static int soft_direction(const gm_arrays_t *lin, const gm_gearset *gs, const gm_options *o, const double *jac,
                          const double *q, const double *v, const double *tref, const double *U, const double *scale,
                          char *note, size_t notelen) {
    const int nq = lin->nq, n = lin->n;
    double *buf = malloc(sizeof(double) * ((size_t)nq * nq * 2 + (size_t)nq * 5 + gm_rec_size(lin) + 16));
    if (!buf) return -1;
    double *A = buf, *V = A + (size_t)nq * nq, *sv = V + (size_t)nq * nq, *res = sv + nq, *load = res + nq;
    double *zero = load + nq, *rec = zero + nq + nq;
    int finite = 1;
    for (int i = 0; i < nq; i++) finite = finite && isfinite(q[i]);
    for (int r = 0; r < nq; r++)
        for (int c = 0; c < nq; c++) A[(size_t)r * nq + c] = jac[(size_t)r * nq + c] * scale[c] / scale[r];
    gm_svd(nq, A, V, sv);
    double smax = 0.0;
    for (int j = 0; j < nq; j++) smax = fmax(smax, sv[j]);
    for (int i = 0; i < nq; i++) zero[i] = 0.0;
    if (finite) gm_evaluate(lin, q, v, tref, U, res, rec, 0);   /* what the start leaves unbalanced */
    gm_evaluate(lin, zero, v, tref, U, load, rec, 0);            /* the load: the accelerations at q = 0 */
    double load_norm = 0.0;
    for (int i = 0; i < nq; i++) load_norm += (load[i] / scale[i]) * (load[i] / scale[i]);
    load_norm = sqrt(load_norm);
    double pitch = fmin(gs->mesh[0].base_pitch_m, gs->mesh[1].base_pitch_m);
    int worst = -1, kind = 0;
    double worst_moved = 0.0, worst_unbalanced = 0.0;
    for (int j = 0; j < nq; j++) {
        if (!(sv[j] < 1e-6 * smax)) continue;
        double w_rot = 0.0, w_modes = 0.0, along = 0.0, unbalanced = 0.0;
        for (int i = 0; i < nq; i++) {
            double vi = V[(size_t)i * nq + j];
            if (i < 9 ? i % 3 == 2 : i < 3 * (n + 3) ? (i - 9) % 3 == 2 : 0) w_rot += vi * vi;
            if ((lin->xr && i >= lin->xr->nqp && i < lin->xr->nqp + lin->xr->ne) ||
                (lin->xh && i >= lin->xh->nqp && i < lin->xh->nqp + lin->xh->ne))
                w_modes += vi * vi;
            if (finite) along += vi * q[i] / scale[i];   /* in steps (1 um) */
        }
        if (w_rot > 1.0 - 1e-6 || w_modes > 0.1) continue;
        if (finite && sv[j] <= 1e-12 * smax && sv[j] > 0.0) {   /* dropped by the solve: its load is left over */
            for (int i = 0; i < nq; i++) unbalanced += A[(size_t)i * nq + j] * res[i] / scale[i];
            unbalanced = fabs(unbalanced) / sv[j];
        }
        double moved = fabs(along) * 1e-6;
        int k = unbalanced > 1e-6 * load_norm ? 1
              : !finite || (pitch > 0.0 && moved > STATIC_DEFLECTION_LIMIT * pitch) ? 2 : 0;
        if (k && (worst < 0 || k < kind || (k == kind && sv[j] < sv[worst]))) {
            worst = j;
            kind = k;
            worst_moved = moved;
            worst_unbalanced = unbalanced;
        }
    }
    if (worst >= 0) {
        char what[1200] = "", name[96], key[96] = "";
        double vmax = 0.0;
        for (int i = 0; i < nq; i++) vmax = fmax(vmax, fabs(V[(size_t)i * nq + worst]));
        /* the coordinates that move along it (a tenth of the largest or more), largest first */
        unsigned char listed[4096] = {0};
        for (int shown = 0; shown < 8; shown++) {
            int best = -1;
            for (int i = 0; i < nq && i < 4096; i++)
                if (!listed[i] && fabs(V[(size_t)i * nq + worst]) >= 0.1 * vmax &&
                    (best < 0 || fabs(V[(size_t)i * nq + worst]) > fabs(V[(size_t)best * nq + worst])))
                    best = i;
            if (best < 0) break;
            listed[best] = 1;
            char its_key[96];
            if (coordinate_name(lin, best, name, sizeof name, its_key, sizeof its_key) && !key[0])
                snprintf(key, sizeof key, "%s", its_key);   /* the largest supportable motion's */
            snprintf(what + strlen(what), sizeof what - strlen(what), "%s%s (%.2g)", shown ? ", " : "", name,
                     V[(size_t)best * nq + worst] / vmax);
        }
        char cause[300];
        if (kind == 1)
            snprintf(cause, sizeof cause, "the load (output torque %.6g N m) has a component along it that no "
                     "deflection balances (%.3g of the load's): the start would be an acceleration, not an "
                     "equilibrium", o->output_torque_Nm, load_norm > 0.0 ? worst_unbalanced / load_norm : 0.0);
        else if (finite)
            snprintf(cause, sizeof cause, "the load (output torque %.6g N m) drives the start %.3g m along it, far "
                     "beyond small deflections (limit: %g of the smaller base pitch, %.3g mm)", o->output_torque_Nm,
                     worst_moved, STATIC_DEFLECTION_LIMIT, 1e3 * STATIC_DEFLECTION_LIMIT * pitch);
        else
            snprintf(cause, sizeof cause, "the likely cause of the start's non-finite solution");
        snprintf(note, notelen, "static equilibrium: the linearised start has a direction of %s stiffness (singular "
                 "value %.3g of the largest) along which %s move (relative amplitudes); %s. %s: support it: %s",
                 kind == 1 ? "no" : "almost no", sv[worst] / smax, what, cause, gs->origin,
                 key[0] ? key : "a support of the coordinates above");
    }
    free(buf);
    return kind;
}

/* The start with the model's own contact laws where the linear start replaces them (issue 22): face
 * slices ([three_d] face_slices >= 2: each slice a unilateral spring, open or closed, instead of the
 * linear law's every slice engaged, the line spring) and rolling-element planet bearings ([planet]
 * rollers: the planar roller law, or [three_d.planet] roller_slices with either roller law: each roller,
 * or lamina, a unilateral Hertzian spring at the cage angle behind the bearing's clearance, instead of
 * the linear bearing).  Everything else stays the linear start's (mean stiffness, the loaded flank, no
 * backlash, no axial or station clearance).  The slices' equations are piecewise linear in q (plus the
 * small-angle terms), the rollers' piecewise smooth (delta^e), so Newton with the active set of the
 * current iterate (its Jacobian by central differences of 1e-3 of the start's steps: a contact within a
 * nanometre of its kink is the only one that can see both sides, where either side's Jacobian serves)
 * lands on the equilibrium once the open / closed pattern is right; a backtracking line search on the
 * residual measured in displacements (each acceleration over its diagonal linear stiffness, in the
 * start's steps) keeps it from cycling between patterns.  From q (the linear law's solution) in place.
 * lin: the linear law (P_ALWAYS set); d: the model (its rollers, their count and clearance); with_rollers:
 * 0 solves the slices alone; jac_lin: the linear law's Jacobian (the merit's scales).  Returns 0 (q the equilibrium, or untouched where the
 * laws give the linear law's accelerations to the bit: every slice touching, no rollers), 1 when Newton
 * does not settle, -1 out of memory; *iterations the Newton steps taken (0: untouched). */
static int nonlinear_start(const gm_arrays_t *lin, const gm_arrays_t *d, int with_rollers, double *q,
                           const double *v, const double *tref, const double *U, const double *scale,
                           const double *jac_lin, int *iterations) {
    const int nq = lin->nq;
    *iterations = 0;
    gm_arrays_t sl = *lin;
    gm3_arrays_t sl3;
    if (lin->x3)   /* the flanks' own law: each slice, or each point of the line spring's face, acts only
                    * while it is compressed (the line spring: k/(2a) <c + th s>_+ in partial face contact) */
        sl.P[P_ALWAYS] = 0.0;
    if (with_rollers && d->P[P_NROLL] > 0.0) {   /* the rollers' law, behind the bearing's clearance */
        sl.P[P_NROLL] = d->P[P_NROLL];
        sl.P[P_GAP_P] = d->P[P_GAP_P];
        if (lin->x3 && lin->x3->g->roller_slices > 0) {   /* the sliced bearing's laminae (gm_kernel.c) */
            sl3 = *lin->x3;
            sl3.no_clearance = 2;
            sl.x3 = &sl3;
        }
    }
    double *buf = malloc(sizeof(double) * ((size_t)nq * nq * 3 + (size_t)nq * 10 + gm_rec_size(lin) + 16));
    if (!buf) return -1;
    double *jac = buf, *A = jac + (size_t)nq * nq, *work = A + (size_t)nq * nq;   /* work: nq*nq + nq */
    double *res = work + (size_t)nq * nq + nq, *res_lin = res + nq, *rp = res_lin + nq, *rm = rp + nq;
    double *fd = rm + nq, *stepv = fd + nq, *trial = stepv + nq, *wt = trial + nq, *rec = wt + nq;
    int rc = 1;
    gm_evaluate(&sl, q, v, tref, U, res, rec, 0);
    gm_evaluate(lin, q, v, tref, U, res_lin, rec, 0);
    if (!memcmp(res, res_lin, sizeof(double) * nq)) { rc = 0; goto done; }   /* full face contact, no rollers */
    /* the merit's weights: an acceleration over its coordinate's diagonal linear stiffness (per unit
     * mass) is a displacement, in the start's steps (1 um at the radius) */
    double diag_max = 0.0;
    for (int i = 0; i < nq; i++) diag_max = fmax(diag_max, fabs(jac_lin[(size_t)i * nq + i]));
    for (int i = 0; i < nq; i++) {
        double k = fabs(jac_lin[(size_t)i * nq + i]);
        wt[i] = 1.0 / (scale[i] * (k > 1e-12 * diag_max ? k : diag_max));
    }
    double merit = 0.0;
    for (int i = 0; i < nq; i++) merit += (res[i] * wt[i]) * (res[i] * wt[i]);
    for (int i = 0; i < nq; i++) fd[i] = 1e-3 * scale[i];
    for (int it = 0; it < 40; it++) {
        equilibrium_jacobian(&sl, q, v, tref, U, fd, nq, jac, rp, rm, rec);
        for (int r = 0; r < nq; r++) rp[r] = -res[r];
        memcpy(A, jac, sizeof(double) * (size_t)nq * nq);
        gm_lstsq(nq, A, rp, stepv, 1e-12, work);
        double alpha = 1.0, got = INFINITY;
        for (int halving = 0; halving < 40; halving++, alpha *= 0.5) {
            for (int i = 0; i < nq; i++) trial[i] = q[i] + alpha * stepv[i];
            gm_evaluate(&sl, trial, v, tref, U, rm, rec, 0);
            got = 0.0;
            for (int i = 0; i < nq; i++) got += (rm[i] * wt[i]) * (rm[i] * wt[i]);
            if (got <= (1.0 - 1e-4 * alpha) * merit) break;
        }
        if (!(got <= merit) || !isfinite(got)) break;   /* no descent: round-off reached, or no equilibrium */
        double worst = 0.0;
        for (int i = 0; i < nq; i++) worst = fmax(worst, fabs(alpha * stepv[i] / scale[i]));
        memcpy(q, trial, sizeof(double) * nq);
        memcpy(res, rm, sizeof(double) * nq);
        merit = got;
        *iterations = it + 1;
        /* the chord iterations' tolerance: a step of 1e-9 of the start's steps (1e-15 m) */
        if (worst < 1e-9 && alpha == 1.0) { rc = 0; break; }
    }
    /* converged to round-off: the residual in displacements is 1e-9 of a step's (the same test as
     * the linear law's, on the residual's own scale since the last step may have stalled there) */
    if (rc && sqrt(merit) < 1e-9) rc = 0;
done:
    free(buf);
    return rc;
}

/* The load a refused static start names: the output torque, and the speed too when its centripetal loads
 * take a part in the deflection -- a planet's m_p r_c w_c^2 (w_c the carrier's speed) above 1 % of the
 * torque's tangential share of a planet, T_out / (N r_c) (at 1e12 rpm the speed deflects the meshes,
 * not the 200 N m). */
static void load_text(const gm_arrays_t *d, const gm_model *m, const gm_options *o, char *out, size_t len) {
    const double *P = d->P;
    double w_c = m->omega[GM_CARRIER], rc = P[P_RC];
    double centripetal = P[P_MP] * rc * w_c * w_c, share = rc > 0.0 ? o->output_torque_Nm / (d->n * rc) : 0.0;
    if (centripetal > 0.01 * share)
        snprintf(out, len, "output torque %.6g N m at %.6g rpm", o->output_torque_Nm, o->speed_rpm);
    else
        snprintf(out, len, "output torque %.6g N m", o->output_torque_Nm);
}

static int static_equilibrium(gm_model *m, const gm_options *o, const gm_gearset *gs, char *err, size_t errlen) {
    const gm_arrays_t *d = &m->d;
    int nq = d->nq, n = d->n, rc = 1;
    gm_arrays_t lin;
    gm3_arrays_t lin3;
    double *KT = malloc(sizeof(double) * GM_NK * d->m), *ET = malloc(sizeof(double) * GM_NE * d->m);
    double *buf = malloc(sizeof(double) * ((size_t)nq * nq * 3 + (size_t)nq * 12 + gm_rec_size(d) + 16));
    if (!KT || !ET || !buf) { gm_put(err, errlen, "static equilibrium: out of memory"); goto done; }
    mean_linear(d, &lin, KT, ET, &lin3);
    double *jac = buf, *A = jac + (size_t)nq * nq, *work = A + (size_t)nq * nq;   /* work: nq*nq + nq */
    double *q = work + (size_t)nq * nq + nq, *v = q + nq, *res = v + nq, *rp = res + nq, *rm = rp + nq;
    double *scale = rm + nq, *x = scale + nq, *stepv = x + nq, *rec = stepv + nq;
    for (int i = 0; i < nq; i++) { q[i] = 0.0; v[i] = 0.0; }
    equilibrium_scales(&lin, n, nq, scale);
    v[2] = m->omega[GM_CARRIER];
    v[5] = m->omega[GM_RING];
    v[8] = m->omega[GM_SUN];
    for (int k = 0; k < n; k++) v[11 + 3 * k] = m->omega[3] - m->omega[GM_CARRIER];
    double tref[3];
    for (int j = 0; j < 3; j++) tref[j] = o->reference_angle_rad[j];
    /* the Jacobian (central differences) once, at q = 0: the mean linear model is linear in q up to
     * the small-angle terms, so chord iterations land within rounding in one step */
    equilibrium_jacobian(&lin, q, v, tref, m->U0, scale, nq, jac, rp, rm, rec);
    double worst = INFINITY;
    for (int it = 0; it < 8 && !(worst < 1e-9); it++) {
        gm_evaluate(&lin, q, v, tref, m->U0, res, rec, 0);
        for (int r = 0; r < nq; r++) res[r] = -res[r];
        memcpy(A, jac, sizeof(double) * (size_t)nq * nq);
        gm_lstsq(nq, A, res, stepv, 1e-12, work);
        worst = 0.0;
        for (int i = 0; i < nq; i++) {
            q[i] = q[i] + stepv[i];
            worst = fmax(worst, fabs(stepv[i] / scale[i]));
        }
    }
    /* An elastic ring: its rows sit at the planets' material angles, so the carrier's static
     * wind-up turns them, and with a soft rim (a thin one: issue 22) the Jacobian at q = 0 is no
     * longer a chord that converges.  Only then, Newton from q = 0 with the Jacobian at each iterate
     * (every start that settled above is untouched); the highest frequency below is then the
     * last iterate's, near the start, not q = 0's. */
    int settled = worst < 1e-6;
    for (int i = 0; i < nq; i++) settled = settled && isfinite(q[i]);
    if (!settled && d->xr) {
        for (int i = 0; i < nq; i++) q[i] = 0.0;
        worst = INFINITY;
        for (int it = 0; it < 30 && !(worst < 1e-9); it++) {
            equilibrium_jacobian(&lin, q, v, tref, m->U0, scale, nq, jac, rp, rm, rec);
            gm_evaluate(&lin, q, v, tref, m->U0, res, rec, 0);
            for (int r = 0; r < nq; r++) res[r] = -res[r];
            memcpy(A, jac, sizeof(double) * (size_t)nq * nq);   /* jac then bounds the step (below) */
            gm_lstsq(nq, A, res, stepv, 1e-12, work);
            worst = 0.0;
            for (int i = 0; i < nq; i++) {
                q[i] = q[i] + stepv[i];
                worst = fmax(worst, fabs(stepv[i] / scale[i]));
            }
            if (!isfinite(worst)) break;
        }
    }
    /* a direction of (almost) no stiffness: refused when the load is left unbalanced along it; a soft
     * one the load drives far is noted, and named first by any refusal below (its likely cause) */
    char soft[2048] = "";
    int soft_kind = soft_direction(&lin, gs, o, jac, q, v, tref, m->U0, scale, soft, sizeof soft);
    if (soft_kind < 0) { gm_put(err, errlen, "static equilibrium: out of memory"); goto done; }
    if (soft_kind == 1) { gm_put(err, errlen, "%s", soft); goto done; }
    if (soft_kind == 2) info_add(m, "static_start.soft_direction %s", soft);
#define SOFT_FIRST() do { if (soft_kind == 2) gm_put(err, errlen, "%s", soft); } while (0)
    for (int i = 0; i < nq; i++)
        if (!isfinite(q[i])) {
            SOFT_FIRST();
            gm_put(err, errlen, "static equilibrium: no finite solution (is any member held or driven?)");
            goto done;
        }
    /* face slices and rolling-element planet bearings: the start with their own laws, from the linear
     * law's (docs/three-d-dynamics.md "Static start", "Sliced rolling-element planet bearings"); the
     * step below stays the linear law's (its jac) */
    const int slices = d->x3 && d->x3->slices, line = d->x3 && !slices, rollers = d->P[P_NROLL] > 0.0;
    if (slices || line || rollers) {
        /* the rollers may leave no equilibrium of their own (too few rollers to hold the planet in every
         * direction: a single roller per row, say): the start then stays the linear bearing's, as before,
         * noted in the info text; the slices alone are solved, refused as before when they do not settle.
         * The line spring's partial face contact (3-D without slices) is solved the same way; where its
         * Newton does not settle (an unloaded misaligned set, whose flanks open and close on the load's
         * round-off) the start stays the linear law's, noted (static_start.line_face_unsettled): the line
         * spring is the lumped law, the run settles the rest dynamically, as before the partial law */
        for (int i = 0; i < nq; i++) x[i] = q[i];
        int iterations, got = nonlinear_start(&lin, d, 1, q, v, tref, m->U0, scale, jac, &iterations);
        if (got < 0) { gm_put(err, errlen, "static equilibrium: out of memory"); goto done; }
        if (got && rollers) {
            info_add(m, "static_start.rollers_unsettled %d", iterations);
            for (int i = 0; i < nq; i++) q[i] = x[i];
            got = slices || line ? nonlinear_start(&lin, d, 0, q, v, tref, m->U0, scale, jac, &iterations) : 0;
            if (got < 0) { gm_put(err, errlen, "static equilibrium: out of memory"); goto done; }
        } else if (iterations && rollers) {
            info_add(m, "static_start.rollers_newton_steps %d", iterations);
        }
        if (got && line) {
            info_add(m, "static_start.line_face_unsettled %d", iterations);
            for (int i = 0; i < nq; i++) q[i] = x[i];
            got = 0;
            iterations = 0;
        }
        if (got) {
            SOFT_FIRST();
            gm_put(err, errlen, "static equilibrium: the face-sliced start ([three_d] face_slices = %d, each slice a "
                   "unilateral spring) did not settle in %d Newton steps from the line spring's: the load or the "
                   "misalignment leaves no equilibrium in partial face contact (check the lead and bore errors, "
                   "the tilting supports and the load, output torque %.6g N m)", d->x3->slices, iterations,
                   o->output_torque_Nm);
            goto done;
        }
        if (iterations && slices) info_add(m, "static_start.face_slices_newton_steps %d", iterations);
        if (iterations && line && !rollers) info_add(m, "static_start.line_face_newton_steps %d", iterations);
    }
    /* The chord iterations are exact for a linear model; they fail to settle only when the load
     * turns the mesh clocks through a good part of a cycle (the stiffness then depends on the
     * deflection itself).  Either way, a loaded-flank compression of a tenth of a base pitch is
     * far outside a lumped mesh model of small deflections: say so with the numbers, rather than
     * start a run from a meaningless state. */
    gm_evaluate(&lin, q, v, tref, m->U0, res, rec, 1);
    for (int mesh = 0; mesh < 2; mesh++) {
        double pitch = gs->mesh[mesh].base_pitch_m, deepest = 0.0;
        for (int k = 0; k < n; k++) {
            double c = m->loaded_b ? -rec[(5 + 2 * mesh) * n + k] : rec[(4 + 2 * mesh) * n + k];
            deepest = fmax(deepest, fabs(c));
        }
        if (!(worst < 1e-6) || (pitch > 0.0 && deepest > STATIC_DEFLECTION_LIMIT * pitch)) {
            SOFT_FIRST();
            char load[128];
            load_text(d, m, o, load, sizeof load);
            gm_put(err, errlen, "static equilibrium: the load deflects the %s mesh by %.3g mm, %.3g base pitches "
                   "(base pitch %.3g mm)%s: a lumped mesh model holds for deflections far below a base pitch "
                   "(limit %g); check the load (%s) and the mesh stiffness",
                   mesh == 0 ? "sun-planet" : "ring-planet", 1e3 * deepest, pitch > 0.0 ? deepest / pitch : NAN,
                   1e3 * pitch, worst < 1e-6 ? "" : " and the static solution does not settle",
                   STATIC_DEFLECTION_LIMIT, load);
            goto done;
        }
    }
    /* 3-D: a gear the load moves along the axis against its planet by more than a tenth of their
     * face width leaves its face, which the meshes' rows (the full face in contact, small shifts)
     * do not hold -- guo2014-pg-a's floating sun on a 100 N/m axial support went 0.65 m, three face
     * widths (issue 22): refused naming both bodies' axial keys.  z of body b at q[nqp + 3 b]
     * (carrier 0, ring 1, sun 2, planet k 3 + k), all in the one axial frame. */
    if (d->x3) {
        const int nqp = d->x3->nqp;
        static const char *gear_name[2] = {"sun", "ring"};
        for (int mesh = 0; mesh < 2; mesh++) {
            double width = gs->x3.face_width_m[mesh], z_gear = q[nqp + 3 * (mesh == 0 ? GM_SUN : GM_RING)];
            for (int k = 0; k < n; k++) {
                double shift = z_gear - q[nqp + 3 * (3 + k)];
                if (width > 0.0 && fabs(shift) > STATIC_DEFLECTION_LIMIT * width) {
                    SOFT_FIRST();
                    gm_put(err, errlen, "static equilibrium: the load moves the %s %.3g mm along the axis against "
                           "planet %d (their face width %.3g mm; limit %g of it): the %s-planet mesh would leave "
                           "its face, which a lumped mesh model of the full face in contact does not hold. %s: "
                           "support them along the axis: [three_d.%s] axial_stiffness_N_per_m, [three_d.planet] "
                           "axial_stiffness_N_per_m (check the load, output torque %.6g N m)",
                           gear_name[mesh], 1e3 * fabs(shift), k + 1, 1e3 * width, STATIC_DEFLECTION_LIMIT,
                           gear_name[mesh], gs->origin, gear_name[mesh], o->output_torque_Nm);
                    goto done;
                }
            }
        }
    }
    /* The elastic ring's own static deflection at the mesh points: its modes and the rows at the
     * planets' rest angles are linear in it, so the bound is the meshes' (a soft rim's start,
     * issue 22: 0.1-0.2 m on a 0.9 mm rim, found by the Newton fallback above, is no start) */
    if (d->xr) {
        const double *rr = rec + gmr_rec_at(d);
        double pitch = gs->mesh[1].base_pitch_m, largest = 0.0;
        /* sqrt, not hypot: the FMU binaries link nothing newer than glibc 2.3 (hypot is versioned 2.35) */
        for (int k = 0; k < n; k++) largest = fmax(largest, sqrt(rr[k] * rr[k] + rr[n + k] * rr[n + k]));
        if (pitch > 0.0 && !(largest <= STATIC_DEFLECTION_LIMIT * pitch)) {
            /* no soft-direction note here: a soft rim's near-null vectors mix its modes with the bodies'
             * axial motions, and the rim is the cause named (its key: simulator.py) */
            gm_put(err, errlen, "static equilibrium: the load deflects the elastic ring's rim by %.3g mm at the "
                   "planets' mesh points, %.3g ring-planet base pitches (base pitch %.3g mm): the ring's modes "
                   "and its mesh rows hold for deflections far below a base pitch (limit %g); check the rim "
                   "and the load (output torque %.6g N m)", 1e3 * largest, largest / pitch, 1e3 * pitch,
                   STATIC_DEFLECTION_LIMIT, o->output_torque_Nm);
            goto done;
        }
    }
#ifdef GM_DEBUG
    {
        FILE *fj = fopen("/tmp/jac_c.txt", "w");
        for (int r = 0; r < nq; r++) {
            for (int c = 0; c < nq; c++) fprintf(fj, "%.17g ", jac[(size_t)r * nq + c]);
            fprintf(fj, "\n");
        }
        fclose(fj);
    }
#endif
#undef SOFT_FIRST
    double radius = gm_spectral_radius(nq, jac, work);
    if (!(radius > 0.0) || !isfinite(radius)) {
        gm_put(err, errlen, "static equilibrium: the linearised model has no finite highest natural frequency "
               "(check masses and stiffnesses)");
        goto done;
    }
    m->omega_max = sqrt(radius);
    /* elastic ring, Verlet: the modes' own oscillators are exact (gm_ring.h); they bound the step
     * only through their coupling and the splitting's resonance */
    if (d->xr && m->integrator == GM_VERLET) m->omega_max = gmr_verlet_omega(d->xr, nq, jac, work);
    /* flexible housing: the dampers on its seats bound the step too (gm_housing_build.h) */
    /* ... and so do an elastic ring's bolt dampers (a rate c W^2 on a mode, c / m on the ring) */
    if (d->xh || (d->xr && (d->xr->c_rad != 0.0 || d->xr->c_tan != 0.0 || gmo_damped(d->xr))))
        m->omega_max = gmh_step_omega(&lin, m->omega_max, q, v, tref, m->U0, A, work, rp, rm, rec);
    memcpy(m->q0, q, sizeof(double) * nq);
    memcpy(m->q0 + nq, v, sizeof(double) * nq);
    memcpy(m->q0 + 2 * nq, tref, sizeof(double) * 3);
    rc = 0;
done:
    free(KT);
    free(ET);
    free(buf);
    return rc;
}

/* The start of a 3-D run again under the base motion of its first call (an FMU builds its model,
 * and so its start, before the first inputs arrive: axial gravity or an axial base acceleration
 * then found the axial bearings unloaded and rang them, the carrier's at ~25 Hz in
 * helicopter_loop_3d).  The mean linear model's equilibrium as static_equilibrium's, from the
 * start it found and at its velocities, with the start's torques and speeds (so the static mesh
 * forces, their helical thrust and tilting moments, stay those of the operating point) and the
 * call's gravity and housing motion: K q = f(U).  A spur set's planar coordinates do not see
 * the axial load; a helical one's do (an axial shift of a gear turns its mesh), so every
 * coordinate is solved.  Returns 0, or 1 with m->q untouched when it does not settle. */
static int settle_start(gm_model *m, const double *U_call) {
    const gm_arrays_t *d = &m->d;
    int nq = d->nq, n = d->n, rc = 1;
    gm_arrays_t lin;
    gm3_arrays_t lin3;
    double U[GM_NU];
    memcpy(U, m->U0, sizeof U);
    memcpy(U + U_GRAVITY, U_call + U_GRAVITY, sizeof(double) * (GM_NU - U_GRAVITY));
    double *KT = malloc(sizeof(double) * GM_NK * d->m), *ET = malloc(sizeof(double) * GM_NE * d->m);
    double *buf = malloc(sizeof(double) * ((size_t)nq * nq * 3 + (size_t)nq * 8 + gm_rec_size(d) + 16));
    if (!KT || !ET || !buf) goto done;
    mean_linear(d, &lin, KT, ET, &lin3);
    double *jac = buf, *A = jac + (size_t)nq * nq, *work = A + (size_t)nq * nq;   /* work: nq*nq + nq */
    double *q = work + (size_t)nq * nq + nq, *res = q + nq, *rp = res + nq, *rm = rp + nq;
    double *scale = rm + nq, *stepv = scale + nq, *rec = stepv + nq;
    const double *v = m->v;
    memcpy(q, m->q, sizeof(double) * nq);
    equilibrium_scales(&lin, n, nq, scale);   /* static_equilibrium's */
    for (int i = 0; i < nq; i++) {
        double qi = q[i];
        q[i] = qi + scale[i];
        gm_evaluate(&lin, q, v, m->tref, U, rp, rec, 0);
        q[i] = qi - scale[i];
        gm_evaluate(&lin, q, v, m->tref, U, rm, rec, 0);
        q[i] = qi;
        for (int r = 0; r < nq; r++) jac[(size_t)r * nq + i] = (rp[r] - rm[r]) / (2 * scale[i]);
    }
    /* an elastic ring on bolts (3-D): the carrier's angle turns the frame against the bolts fixed in
     * the housing, so away from q = 0 the bolts' terms give its column a faint slope that a solve
     * for the deflections would follow with a huge turn of the frame; the start's angle is given,
     * not sought (static_equilibrium's column is zero there, at q = 0) */
    if (d->xr && d->xr->ns)
        for (int r = 0; r < nq; r++) jac[(size_t)r * nq + 2] = 0.0;
    double worst = INFINITY;
    for (int it = 0; it < 8 && !(worst < 1e-9); it++) {
        gm_evaluate(&lin, q, v, m->tref, U, res, rec, 0);
        for (int r = 0; r < nq; r++) res[r] = -res[r];
        memcpy(A, jac, sizeof(double) * (size_t)nq * nq);
        gm_lstsq(nq, A, res, stepv, 1e-12, work);
        worst = 0.0;
        for (int i = 0; i < nq; i++) {
            q[i] += stepv[i];
            worst = fmax(worst, fabs(stepv[i] / scale[i]));
        }
    }
    for (int i = 0; i < nq; i++)
        if (!isfinite(q[i])) goto done;
    /* face slices, the line spring's face and rollers: their own laws again, from the linear law's
     * solution (static_equilibrium's, its fallbacks too: the line spring's unsettled start stays linear) */
    if (d->x3 || d->P[P_NROLL] > 0.0) {
        int iterations, slices = d->x3 && d->x3->slices;
        memcpy(rp, q, sizeof(double) * nq);
        if (nonlinear_start(&lin, d, 1, q, v, m->tref, U, scale, jac, &iterations)) {
            /* no equilibrium on the rollers (static_equilibrium's fallback): the linear bearing's, slices solved */
            memcpy(q, rp, sizeof(double) * nq);
            if (!(d->P[P_NROLL] > 0.0 && d->x3 && !nonlinear_start(&lin, d, 0, q, v, m->tref, U, scale, jac, &iterations))) {
                memcpy(q, rp, sizeof(double) * nq);   /* the linear law's (line spring, rollers) */
                if (slices) goto done;   /* the slices refuse, as static_equilibrium does */
            }
        }
    }
    memcpy(m->q, q, sizeof(double) * nq);
    rc = 0;
done:
    free(KT);
    free(ET);
    free(buf);
    return rc;
}

/* -- life ---------------------------------------------------------------------------------------- */

GM_API void gm_model_free(gm_model *m) {
    if (!m) return;
    free(m->d.PL);
    free(m->x3.sr_i);
    free(m->x3.sr_j);
    free(m->x3.sr_k);
    free(m->x3.sr_c);
    gmr_free(&m->xr);
    gmh_free(&m->xh);
    free(m->d.KT);
    free(m->d.ET);
    free(m->q);
    free(m->q0);
    free(m->aux);
    free(m->work);
    free(m->tq);
    free(m->taux);
    free(m->os.out);
    free(m->os.prev);
    free(m->summary);
    free(m->tsummary);
    free(m);
}

GM_API int gm_set_oversampling(gm_model *m, int M) {
    free(m->os.out);
    free(m->os.prev);
    m->os.out = m->os.prev = NULL;
    m->os.M = 0;
    if (M <= 0) return 0;
    int n2 = 2 * m->d.n;
    m->os.out = calloc((size_t)n2 * M, sizeof(double));
    m->os.prev = calloc((size_t)2 * n2, sizeof(double));   /* prev and the current sample */
    if (!m->os.out || !m->os.prev) return -1;
    m->os.M = M;
    return 0;
}

GM_API double *gm_oversampled(gm_model *m) { return m->os.out; }

/* The 3-D model's arrays from the gear set's three_d block (checked: Python wrote it, an FMU may
 * carry it from another version) -- gm_three_d_build.h, the builder the harmonic balance's handle
 * uses too. */
static int three_d_arrays(const gm_gearset *gs, gm_model *m, char *err, size_t errlen) {
    if (gm3_build(gs, &m->x3, &m->x3g, err, errlen)) return 1;
    m->d.x3 = &m->x3;
    return 0;
}

GM_API gm_model *gm_model_new_from(const gm_gearset *gs, const gm_options *o, const double *U_start, char *err,
                                   size_t errlen) {
    if (errlen) err[0] = 0;
    if (check_options(o, err, errlen) | check_tunables(gs, err, errlen)) return NULL;
    gm_model *m = calloc(1, sizeof(gm_model));
    if (!m) { gm_put(err, errlen, "gear model: out of memory"); return NULL; }
    int n = gs->planets, nq = 3 * (n + 3), mm = GM_TABLE_SAMPLES;
    m->d.n = n;
    m->d.m = mm;
    m->aux_width = GM_AUX_WIDTH(n);
    if (gs->x3.on) {
        if (three_d_arrays(gs, m, err, errlen)) { gm_model_free(m); return NULL; }
        nq = 6 * (n + 3);
        m->aux_width += 3 * (n + 3);
    }
    if (gs->xr.on) {   /* the elastic ring's modal coordinates after the planar (3-D: and out-of-plane) ones */
        if (gmr_build(gs, &m->xr, nq, err, errlen)) { gm_model_free(m); return NULL; }
        if (gmo_on(&m->xr) && (!m->d.x3 || m->x3.slices || gs->x3.double_helical)) {   /* gm_ring_oop.h: the line spring's rows */
            gm_put(err, errlen, "gear-set data: elastic_ring.out_of_plane_modes: only in the 3-D model, with one helix "
                   "and without face slices (three_d.face_slices, three_d.double_helical)");
            gm_model_free(m);
            return NULL;
        }
        m->d.xr = &m->xr;
        nq += m->xr.ne;
        m->aux_width += m->xr.ne;   /* their Verlet-tail velocities */
    }
    if (gs->xh.on) {   /* the flexible housing's modal coordinates after the planar ones */
        if (gmh_build(gs, &m->xh, nq, err, errlen)) { gm_model_free(m); return NULL; }
        m->d.xh = &m->xh;
        nq += m->xh.ne;
        m->aux_width += m->xh.ne;   /* their Verlet-tail velocities */
    }
    m->d.nq = nq;
    m->d.PL = calloc((size_t)n * GM_NL, sizeof(double));
    m->d.KT = calloc((size_t)GM_NK * mm, sizeof(double));
    m->d.ET = calloc((size_t)GM_NE * mm, sizeof(double));
    m->q = calloc((size_t)2 * nq, sizeof(double));
    m->q0 = calloc((size_t)2 * nq + 3, sizeof(double));
    m->aux = calloc(m->aux_width, sizeof(double));
    m->work = calloc(gm_work_size(&m->d), sizeof(double));
    m->tq = calloc((size_t)2 * nq + 3, sizeof(double));
    m->taux = calloc(m->aux_width, sizeof(double));
    if (!m->d.PL || !m->d.KT || !m->d.ET || !m->q || !m->q0 || !m->aux || !m->work || !m->tq || !m->taux) {
        gm_put(err, errlen, "gear model: out of memory");
        gm_model_free(m);
        return NULL;
    }
    m->v = m->q + nq;
    m->tv = m->tq + nq;
    m->integrator = o->integrator;
    m->steps_per_mesh = o->steps_per_mesh;
    if (assemble(gs, o, m, err, errlen)) { gm_model_free(m); return NULL; }
    if (m->d.xh) gmh_finish(&m->xh, m->d.MODE);
    if (U_start) memcpy(m->U0, U_start, sizeof(m->U0));
    if (static_equilibrium(m, o, gs, err, errlen)) { gm_model_free(m); return NULL; }
    m->max_step_s = fmin(m->mesh_period_s / o->steps_per_mesh, o->max_omega_h / m->omega_max);
    /* band-limit every stepped table over one time step (assemble.py KernelData.band_limited) */
    double step_cycles = m->max_step_s / m->mesh_period_s;
    int width = (int)nearbyint(step_cycles * mm);
    if (width < 1) width = 1;
    double *scratch = malloc(sizeof(double) * (2 * (size_t)mm + 1));
    if (!scratch) { gm_put(err, errlen, "gear model: out of memory"); gm_model_free(m); return NULL; }
    /* the switching instants of the stepped waves, from the tables before the step average */
    for (int k = 0; k < GM_NK; k++) m->d.NJ[k] = gm_table_jumps(m->d.KT + (size_t)k * mm, mm, m->d.JT[k], GM_MAX_INSTANTS);
    for (int k = 0; k < GM_NK; k++) gm_band_limit(m->d.KT + (size_t)k * mm, mm, step_cycles * mm, scratch);
    for (int k = 0; k < GM_NE; k++) gm_band_limit(m->d.ET + (size_t)k * mm, mm, step_cycles * mm, scratch);
    free(scratch);
    info_add(m, "band_limited_samples %d", width);
    gm_reset(m);
    return m;
}

GM_API gm_model *gm_model_new(const gm_gearset *gs, const gm_options *o, char *err, size_t errlen) {
    return gm_model_new_from(gs, o, NULL, err, errlen);
}

GM_API void gm_reset(gm_model *m) {
    int nq = m->d.nq, n = m->d.n;
    m->t = 0.0;
    m->last_h = 0.0;
    memcpy(m->q, m->q0, sizeof(double) * 2 * nq);
    memcpy(m->tref, m->q0 + 2 * nq, sizeof(double) * 3);
    memset(m->aux, 0, sizeof(double) * m->aux_width);
    m->aux[0] = NAN;
    m->fresh = 1;
    if (m->summary) {
        gm_summary_clear(m->summary, n, m->summary[GS_FROM]);
        if (m->d.x3) gm_summary_clear3(m->summary, n);
        if (m->d.xr) gm_summary_clear_ring(m->summary + gmr_summary_at(&m->d), n, gmr_rec_width(&m->d));
        if (gmh_bolt_count(&m->d))
            gm_summary_clear_bolts(m->summary + GM_SUMMARY_WIDTH(n) + gmh_bolt_summary_at(&m->d), gmh_bolt_count(&m->d));
        if (gmo_bolt_count(&m->d))
            gm_summary_clear_bolts_oop(m->summary + GM_SUMMARY_WIDTH(n) + gmo_bolt_summary_at(&m->d),
                                       gmo_bolt_count(&m->d));
    }
}

GM_API int gm_summary_start(gm_model *m, double from_s) {
    int w = gm_summary_width(m);
    if (!m->summary) {
        m->summary = malloc(sizeof(double) * w);
        m->tsummary = malloc(sizeof(double) * w);
        if (!m->summary || !m->tsummary) {
            free(m->summary);
            free(m->tsummary);
            m->summary = m->tsummary = NULL;
            return -1;
        }
    }
    gm_summary_clear(m->summary, m->d.n, from_s);
    if (m->d.x3) gm_summary_clear3(m->summary, m->d.n);
    if (m->d.xr) gm_summary_clear_ring(m->summary + gmr_summary_at(&m->d), m->d.n, gmr_rec_width(&m->d));
    if (gmh_bolt_count(&m->d))
        gm_summary_clear_bolts(m->summary + GM_SUMMARY_WIDTH(m->d.n) + gmh_bolt_summary_at(&m->d),
                               gmh_bolt_count(&m->d));
    if (gmo_bolt_count(&m->d))
        gm_summary_clear_bolts_oop(m->summary + GM_SUMMARY_WIDTH(m->d.n) + gmo_bolt_summary_at(&m->d),
                                   gmo_bolt_count(&m->d));
    return 0;
}

/* 3-D: three blocks of GM3_REC(N) (minimum, maximum, sum over the samples) after the planar summary; then
 * the elastic ring's, the per-bolt seats' and the out-of-plane bolts' blocks (gm_internal.h) */
GM_API int gm_summary_width(const gm_model *m) {
    return GM_SUMMARY_WIDTH(m->d.n) + (m->d.x3 ? 3 * GM3_REC(m->d.n) : 0) + 3 * gmr_rec_width(&m->d) +
           GMH_BOLT_STATS * gmh_bolt_count(&m->d) + GMO_BOLT_STATS * gmo_bolt_count(&m->d);
}

GM_API int gm_ring_bolt_ends(const gm_model *m, const double *q, const double *v, double *h, double *f) {
    const int nb = gmh_bolt_count(&m->d);
    if (nb) gmh_ring_bolt_ends(m->d.xr, m->d.xh, q, v, m->tref[GM_RING], h, f);
    return nb;
}
/* Each 3-D bolt's out-of-plane deflection w (2 S: axial [m], twist [rad]) and the whole load it carries f
 * (2 S: axial force [N], tilting moment [N m]: spring plus damper, v NULL: the springs' alone) at the
 * coordinates q and rates v (gm_nq values each; gm_ring_oop.h gmo_bolt_ends); returns S, 0 (w, f
 * untouched) without bolts under the out-of-plane modes (their springs' values are in the text there
 * only). */
GM_API int gm_ring_bolt_out_of_plane(const gm_model *m, const double *q, const double *v, double *w, double *f) {
    const gmr_arrays_t *xr = m->d.xr;
    const gm3_arrays_t *x3 = m->d.x3;
    if (!xr || !x3 || !xr->ns || !gmo_on(xr)) return 0;
    const double *q3r = q + x3->nqp + 3 * GM_RING, *v3r = v ? v + x3->nqp + 3 * GM_RING : NULL;
    gmo_bolt_ends(xr, q3r, v3r, q + xr->nqp + xr->nip, v ? v + xr->nqp + xr->nip : NULL, cos(q[2]), sin(q[2]),
                  v ? v[2] : 0.0, w, f);
    return xr->ns;
}
GM_API const double *gm_summary(const gm_model *m) { return m->summary; }

/* -- queries ------------------------------------------------------------------------------------ */

GM_API int gm_planets(const gm_model *m) { return m->d.n; }
GM_API int gm_nq(const gm_model *m) { return m->d.nq; }
GM_API int gm_aux_size(const gm_model *m) { return m->aux_width; }
GM_API int gm_state_size(const gm_model *m) { return 1 + 2 * m->d.nq + 3 + m->aux_width; }
GM_API int gm_row_width(const gm_model *m) { return 1 + 3 * m->d.nq + gm_rec_size(&m->d); }
GM_API int gm_out_of_plane(const gm_model *m) { return m->d.x3 ? m->x3.n3 : 0; }
GM_API int gm_ring_modes(const gm_model *m) { return m->d.xr ? m->xr.ne : 0; }
GM_API double gm_mesh_period_s(const gm_model *m) { return m->mesh_period_s; }
GM_API double gm_max_step_s(const gm_model *m) { return m->max_step_s; }
GM_API double gm_highest_natural_frequency_rad_s(const gm_model *m) { return m->omega_max; }
GM_API int gm_loaded_flank_b(const gm_model *m) { return m->loaded_b; }
GM_API int gm_integrator(const gm_model *m) { return m->integrator; }
GM_API double gm_time(const gm_model *m) { return m->t; }
GM_API const char *gm_info(const gm_model *m) { return m->info; }
GM_API const double *gm_aux(const gm_model *m) { return m->aux; }
GM_API int gm_table_samples(const gm_model *m) { return m->d.m; }
GM_API int gm_aux_stats_offset(const gm_model *m, int block) { return 3 + 6 * m->d.n + block * 2 * m->d.n; }

GM_API void gm_default_inputs(const gm_model *m, double *U) { memcpy(U, m->U0, sizeof(m->U0)); }

GM_API void gm_kinematics(const gm_model *m, double *omega4, double *torque3) {
    memcpy(omega4, m->omega, sizeof(m->omega));
    memcpy(torque3, m->torque, sizeof(m->torque));
}

GM_API void gm_arrays(const gm_model *m, double *P, double *C, double *PL, double *KT, double *ET, int *MODE) {
    const gm_arrays_t *d = &m->d;
    if (P) memcpy(P, d->P, sizeof(d->P));
    if (C) memcpy(C, d->C, sizeof(d->C));
    if (PL) memcpy(PL, d->PL, sizeof(double) * (size_t)d->n * GM_NL);
    if (KT) memcpy(KT, d->KT, sizeof(double) * GM_NK * (size_t)d->m);
    if (ET) memcpy(ET, d->ET, sizeof(double) * GM_NE * (size_t)d->m);
    if (MODE) memcpy(MODE, d->MODE, sizeof(d->MODE));
}

GM_API int gm_jumps(const gm_model *m, int table, double *out) {
    if (table < 0 || table >= GM_NK) return 0;
    int n = m->d.NJ[table];
    if (out)
        for (int j = 0; j < n; j++)
            for (int c = 0; c < 2; c++) out[2 * j + c] = m->d.JT[table][j][c];
    return n;
}

/* -- stepping ------------------------------------------------------------------------------------ */

GM_API int gm_steps_for(const gm_model *m, double dt) {
    double n = ceil(dt / m->max_step_s - 1e-9);
    return n < 1.0 ? 1 : (n > 2e9 ? 2000000000 : (int)n);
}

/* Sun and ring both on supports softer than mass x (carrier speed)^2: the meshes leave that pair
 * one translation (sun by X, ring by X mirrored about each planet's radial line, the planets
 * rolling), and in the turning carrier's frame its centripetal term outweighs the supports: a
 * divergence at about half the carrier speed (tests/physics/test_floating_pair.py).  Used only to
 * explain a failed step. */
static int floating_pair(const gm_model *m) {
    double w_c = m->v[2];
    for (int j = GM_RING; j <= GM_SUN; j++) {
        const double *C = m->d.C[j];
        double k = C[C_KX] < C[C_KY] ? C[C_KX] : C[C_KY];
        if (!(k < C[C_M] * w_c * w_c)) return 0;
    }
    return 1;
}

GM_API int gm_advance(gm_model *m, double dt, const double *U, double *rows, int cap, int every, char *err, size_t errlen) {
    if (errlen) err[0] = 0;
    if (!(isfinite(dt) && dt > 0.0)) {
        gm_put(err, errlen, "dt: must be a finite number > 0 s, got %g", dt);
        return -1;
    }
    for (int i = 0; i < GM_NU; i++)
        if (!isfinite(U[i])) {
            gm_put(err, errlen, "inputs: input %d is not finite (%g)", i, U[i]);
            return -1;
        }
    int nq = m->d.nq, n = m->d.n, steps = gm_steps_for(m, dt);
    double h = dt / steps;
    /* 3-D: the first call after the start settles the start under its base motion when that
     * differs from the one the start was solved for (an FMU's first inputs, settle_start); equal
     * inputs (the Simulator's start, which is solved under its first inputs) and the planar model
     * leave the start untouched */
    if (m->fresh && m->d.x3 && memcmp(U + U_GRAVITY, m->U0 + U_GRAVITY, sizeof(double) * (GM_NU - U_GRAVITY)))
        if (settle_start(m, U)) {
            gm_put(err, errlen, "3-D start: the static equilibrium under the first call's base motion did not settle "
                   "(non-finite or out of memory)");
            return -1;
        }
    m->fresh = 0;
    memcpy(m->tq, m->q, sizeof(double) * 2 * nq);
    double tref[3] = {m->tref[0], m->tref[1], m->tref[2]};
    memcpy(m->taux, m->aux, sizeof(double) * m->aux_width);
    m->x3.outputs_always = m->summary != NULL;   /* 3-D: the run summary samples every output */
    for (int i = 0; i < 2 * n; i++) m->taux[1 + 4 * n + i] = 0.0;   /* the per-call maxima start afresh */
    if (every < 1) every = 1;
    m->ilog.count = 0;
    if (m->summary) memcpy(m->tsummary, m->summary, sizeof(double) * gm_summary_width(m));
    double *summary = m->summary ? m->tsummary : NULL;
    int got = m->integrator == GM_VERLET
                  ? gm_integrate_verlet(&m->d, m->tq, m->tv, tref, m->t, h, steps, U, rows, cap, every, m->taux, m->work,
                                        m->os.M ? &m->os : NULL, m->ilog.buf ? &m->ilog : NULL, summary)
                  : gm_integrate_rk4(&m->d, m->tq, m->tv, tref, m->t, h, steps, U, rows, cap, every, m->taux, m->work,
                                     m->os.M ? &m->os : NULL, m->ilog.buf ? &m->ilog : NULL, summary);
    if (got < 0) {
        /* name the likely cause from the numbers: the step against the stability bound of the
         * linearised model (omega_max h < 2 for Verlet, 2.8 for RK4), else the inputs */
        double wh = m->omega_max * h;
        char cause[400];
        if (wh > 1.0)
            snprintf(cause, sizeof cause, "the step is too long for the stiffest mode (omega_max h = %.3g, stable "
                     "below 2): raise steps_per_mesh", wh);
        else {
            char torques[160] = "";
            for (int j = 0; j < 3; j++)
                if (m->d.MODE[j] == MODE_TORQUE)
                    snprintf(torques + strlen(torques), sizeof torques - strlen(torques), "%s%s %.4g N m",
                             torques[0] ? ", " : "", gm_member_name(j), U[U_TORQUE + j]);
            snprintf(cause, sizeof cause, "the step is within the stability bound (omega_max h = %.3g), so the inputs "
                     "are the likely cause: torque inputs %s, housing angular velocity (%.3g, %.3g, %.3g) rad/s - a "
                     "load or a base motion far beyond the gear set's", wh, torques[0] ? torques : "none",
                     U[U_OMEGA], U[U_OMEGA + 1], U[U_OMEGA + 2]);
        }
        gm_put(err, errlen, "the state became non-finite during advance at t = %.6g s (step %.3g s): %s%s", m->t, h, cause,
               floating_pair(m) ? "; the sun and the ring both float (their bearings are softer than mass x carrier "
               "speed^2): the meshes leave the pair a translation the turning carrier drives unstable - give one of "
               "them a radial support" : "");
        return -1;
    }
    memcpy(m->q, m->tq, sizeof(double) * 2 * nq);
    memcpy(m->tref, tref, sizeof(tref));
    memcpy(m->aux, m->taux, sizeof(double) * m->aux_width);
    if (m->summary) memcpy(m->summary, m->tsummary, sizeof(double) * gm_summary_width(m));
    /* t0 + n h, not a running sum of h, so the end time is exact and reproducible */
    m->t = m->t + steps * h;
    m->last_h = h;
    return got;
}

GM_API double *gm_input_buffer(gm_model *m) { return m->U_in; }

/* The forces at a stepped wave's switching instants met by each following advance call go to buf
 * (cap entries of 4 doubles, gm_instants); NULL: none.  gm_instant_count: the last call's count
 * (more than cap: the surplus was dropped). */
GM_API void gm_set_instant_log(gm_model *m, double *buf, int cap) {
    m->ilog.buf = buf;
    m->ilog.cap = buf ? cap : 0;
    m->ilog.count = 0;
}

GM_API int gm_instant_count(const gm_model *m) { return m->ilog.count; }
GM_API const char *gm_error(const gm_model *m) { return m->err; }
GM_API int gm_step(gm_model *m, double dt) {
    return gm_advance(m, dt, m->U_in, NULL, 0, 1, m->err, sizeof(m->err)) < 0 ? -1 : 0;
}

GM_API int gm_advance_repeat(gm_model *m, double dt, const double *U, int n, char *err, size_t errlen) {
    for (int i = 0; i < n; i++)
        if (gm_advance(m, dt, U, NULL, 0, 1, err, errlen) < 0) return -1;
    return 0;
}

GM_API void gm_set_reference_angle(gm_model *m, int j, double angle_rad) {
    if (j >= 0 && j < 3) m->tref[j] = angle_rad;
}

GM_API void gm_row_now(gm_model *m, const double *U, double *row) {
    int nq = m->d.nq;
    row[0] = m->t;
    memcpy(row + 1, m->q, sizeof(double) * 2 * nq);
    /* Verlet records a stepped wave's forces and accelerations as step samples (gm_evaluate_sampled) */
    if (m->integrator == GM_VERLET && gm_has_jumps(&m->d))
        gm_evaluate_sampled(&m->d, m->q, m->v, m->tref, U, row + 1 + 2 * nq, row + 1 + 3 * nq,
                            m->last_h > 0.0 ? m->last_h : m->max_step_s);
    else
        gm_evaluate(&m->d, m->q, m->v, m->tref, U, row + 1 + 2 * nq, row + 1 + 3 * nq, 1);
}

/* -- state --------------------------------------------------------------------------------------- */

GM_API void gm_get_state(const gm_model *m, double *s) {
    int nq = m->d.nq;
    s[0] = m->t;
    memcpy(s + 1, m->q, sizeof(double) * 2 * nq);
    memcpy(s + 1 + 2 * nq, m->tref, sizeof(double) * 3);
    memcpy(s + 4 + 2 * nq, m->aux, sizeof(double) * m->aux_width);
}

GM_API int gm_set_state(gm_model *m, const double *s, char *err, size_t errlen) {
    if (errlen) err[0] = 0;
    int nq = m->d.nq;
    for (int i = 0; i < 4 + 2 * nq; i++)
        if (!isfinite(s[i])) {
            gm_put(err, errlen, "state: contains NaN or infinite values");
            return 1;
        }
    m->t = s[0];
    memcpy(m->q, s + 1, sizeof(double) * 2 * nq);
    memcpy(m->tref, s + 1 + 2 * nq, sizeof(double) * 3);
    /* the start given back (an FMU state saved before the first step and restored: a master
     * repeating its first step) is the start, settled again by the next call; any other state
     * is run from as given */
    m->fresh = m->t == 0.0 && !memcmp(m->q, m->q0, sizeof(double) * 2 * nq) && !memcmp(m->tref, m->q0 + 2 * nq, sizeof(double) * 3);
    memcpy(m->aux, s + 4 + 2 * nq, sizeof(double) * m->aux_width);
    return 0;
}
