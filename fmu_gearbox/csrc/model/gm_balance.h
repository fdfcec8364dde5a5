/* gm_balance.h -- the harmonic balance's time-domain samples (physics/steady/): the model's own
 * accelerations and their finite-difference Jacobians at K states of a periodic trial solution,
 * in one call (no array of perturbed states is built on the Python side). */
#ifndef GM_BALANCE_H
#define GM_BALANCE_H

#include "gm_api.h"

/* At each sample k (time t[k] [s], vibration x, v: rows of K x nq, nq = 3 (n + 3)) the state is
 *     q = (q0 + vn t) + x,   v = vn + v_k,   tref_j = tref0_j + U[U_SPEED + j] t
 * (physics/steady/gear.py, GearSystem).  F (K x nq): the accelerations gm_evaluate gives there.
 * When JX and JV are not NULL (K x nq x nq each, JX[k][i][j] = d a_i / d x_j): central finite
 * differences with the steps hx, hv (nq each, coordinate units and per second) when central is
 * not 0 -- across a contact kink inside the step that is the mean of the two slopes
 * (physics/steady/system.py), what Newton's method needs -- else forward differences (half the
 * evaluations: the Floquet analysis's Jacobians, away from the kinks' samples by construction). */
GM_API void gm_balance_samples(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                               const double *ET, const int *MODE, int K, const double *t, const double *x,
                               const double *v, const double *q0, const double *vn, const double *tref0,
                               const double *U, const double *hx, const double *hv, int central, double *F,
                               double *JX, double *JV);

/* A solution's loaded-flank and back-side mesh forces at K states (as gm_balance_samples; force,
 * back: K x 2 n, sun-planet 1..n then ring-planet 1..n; loaded_b: the loaded flank is B) and their
 * statistics over the K values of each column (stats: 7 x 2 n): mean, RMS, alternating RMS
 * (standard deviation), max, min and the fraction of loaded forces <= 0 (out of contact), then
 * the fraction of back-side forces > 0 (in contact) -- one call for a record's dense series. */
GM_API void gm_balance_dense(int n, int m, const double *P, const double *C, const double *PL, const double *KT,
                             const double *ET, const int *MODE, int K, const double *t, const double *x,
                             const double *v, const double *q0, const double *vn, const double *tref0,
                             const double *U, int loaded_b, double *force, double *back, double *stats);

/* The harmonic balance's Jacobian from the discrete Fourier sums of the sampled Jacobians
 * (physics/steady/balance.py): for the basis of nb functions (type[a] 0: cos 2 pi k[a] tau, 1:
 * sin; the mean is cos with k = 0) sampled at tau_m = m / N, projected with weights w[a], and
 * the time-domain Jacobians g = da/dx, h = da/dv at the N samples given by their sums
 * CG[r][ij] = sum_m g_ij(m) cos(2 pi f m / N) and SG (sin), CH, SH (nn = n n values a row) at the
 * frequencies f whose row r = row[f] (f = 0 .. N - 1; every (k_a +- k_b) mod N has one), J
 * (nb x n x nb x n) receives
 *     J[a][i][b][j] = -w[a] sum_m ( g_ij(m) phi_a(m) phi_b(m) + h_ij(m) phi_a(m) phi_b'(m) / T )
 * (phi' the tau-derivative): each product of two trigonometric functions is a sum of two at
 * k_a +- k_b, so each entry takes four table values instead of a sum over the samples. */
GM_API void gm_balance_jacobian(int nb, int n, int N, const int *type, const int *k, const double *w, const int *row,
                                const double *CG, const double *SG, const double *CH, const double *SH, double T,
                                double *J);

/* The balance model (docs/steady-state.md, "On the 3-D model and the flexible housing"): the 3-D
 * model's, the elastic ring's and the flexible housing's arrays, built from the gear-set text the
 * time-domain model was built from (cdata.gearset_text as the Simulator writes it) with the
 * builders gm_model.c runs, for a model of n planets whose boundary modes are MODE (3: which
 * housing seats turn a torsional spring); NULL with a message in err when the text has none of the
 * three or a block is bad.  The coordinates are the time domain's: nq = 3 (n + 3) planar, then
 * 3 (n + 3) out-of-plane (3-D), the ring's modes, the housing's modes.  The calls below are
 * gm_balance_samples, gm_balance_dense and gm_kernel_evaluate_batch (one row of U; REC K x
 * n_rec: the time domain's record, parts[5]) on those arrays. */
typedef struct gm_balance_model gm_balance_model;
GM_API gm_balance_model *gm_balance_model_new(const char *text, int n, const int *MODE, char *err, size_t errlen);
GM_API void gm_balance_model_free(gm_balance_model *h);
/* parts (GM_BALANCE_PARTS ints): nq, out-of-plane coordinates, ring modes, the ring's out-of-plane
 * modes among them, housing modes, recorded values per evaluation; 3-D only: face slices, roller
 * slices, bodies with an axial clearance > 0, bodies on station bearings, double helix, the bodies
 * with axial runout (bit b: body b), 1 if a bore is misaligned.  Returns nq. */
#define GM_BALANCE_PARTS 13
GM_API int gm_balance_model_parts(const gm_balance_model *h, int *parts);
GM_API void gm_balance_model_face_widths(const gm_balance_model *h, double *w);
GM_API int gm_balance_model_ring_modes(const gm_balance_model *h, double *amplitude);
GM_API int gm_balance_model_nodal_diameters(const gm_balance_model *h, int *nd, int *supports);
GM_API int gm_balance_model_housing_modes(const gm_balance_model *h, double *seat, double *seat3);
GM_API void gm_balance_model_samples(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                     const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                     const double *t, const double *x, const double *v, const double *q0,
                                     const double *vn, const double *tref0, const double *U, const double *hx,
                                     const double *hv, int central, double *F, double *JX, double *JV);
GM_API void gm_balance_model_evaluate(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                      const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                      const double *Q, const double *V, const double *TREF, const double *U,
                                      double *A, double *REC);
GM_API void gm_balance_model_dense(const gm_balance_model *h, int n, int m, const double *P, const double *C,
                                   const double *PL, const double *KT, const double *ET, const int *MODE, int K,
                                   const double *t, const double *x, const double *v, const double *q0,
                                   const double *vn, const double *tref0, const double *U, int loaded_b,
                                   double *force, double *back, double *stats);

/* Face-sliced meshes (three_d.face_slices = ns >= 2): returns ns (0: none).  offsets (when not
 * NULL, 2 ns): each slice's place along the face from its helix's centre s_i [m], sun mesh then
 * ring mesh; terms (when not NULL, K x 4 n x 4) at the K states Q, V (K x nq each, as
 * gm_balance_model_evaluate's; P, PL, KT, ET the plain arrays, m the tables' length): per flank
 * 4 k + 2 mesh + fl (planet k; mesh 0 sun, 1 ring; fl 0 flank A, 1 B) its face tilt theta_w
 * [rad] (lead slope and runout included), a double helix's half difference dh_row . q [m] (0 for
 * a single helix), the flank's stiffness at its mesh clock [N/m] (the tables' value; not a
 * stepped wave's step average) and the term r_e [m/s] by which its damper's rate differs from its
 * compression's rate (the static TE's rate: the damper takes the geometric rate, w = c' + r_e) --
 * so that slice i of helix h (sigma_h = +1, -1) compresses by c + sigma_h dq + theta_w s_i, c the
 * flank's centre compression the record carries (gm_kernel.c x3_slices). */
GM_API int gm_balance_model_slices(const gm_balance_model *h, int m, const double *P, const double *PL,
                                   const double *KT, const double *ET, int K, const double *Q, const double *V,
                                   double *terms, double *offsets);

#endif
