/* iv_reduce.c -- see iv_reduce.h. */
#include "iv_reduce.h"

#include <math.h>

/* o[c] += w * r[c] (square: w * r[c]^2) for c < n: independent elementwise sums (each o[c] adds
 * its taps in order, so vectorized or not the bits are the same). */
#if defined(__GNUC__) && !defined(__clang__)
/* vectorized here though the package builds at -O2 (no FMA either way: -ffp-contract=off) */
__attribute__((optimize("O3")))
#endif
static void axpy_row(double *restrict o, const double *restrict r, double w, long n, int square) {
    if (square)
        for (long c = 0; c < n; c++) o[c] += w * (r[c] * r[c]);
    else
        for (long c = 0; c < n; c++) o[c] += w * r[c];
}

#define COLUMN_BLOCK 32   /* columns per pass: a filter window of them stays in the L1 cache */

GM_API void iv_fir_decimate(const double *x, long ldx, long nc, long m, long d, const double *taps, long ntaps,
                            int square, double *out, long ldo) {
    /* column blocks outermost: successive outputs share all but d of their ntaps input rows,
     * which a block's width keeps in the first-level cache (the whole rows do not fit) */
    for (long c0 = 0; c0 < nc; c0 += COLUMN_BLOCK) {
        long w = nc - c0 < COLUMN_BLOCK ? nc - c0 : COLUMN_BLOCK;
        for (long i = 0; i < m; i++) {
            double *o = out + i * ldo + c0;
            const double *row = x + i * d * ldx + c0;
            for (long c = 0; c < w; c++) o[c] = 0.0;
            for (long k = 0; k < ntaps; k++) axpy_row(o, row + k * ldx, taps[k], w, square);
            if (square)
                for (long c = 0; c < w; c++) o[c] = sqrt(o[c] < 0.0 ? 0.0 : o[c]);   /* NaN stays NaN */
        }
    }
}

GM_API void iv_gather(const double *x, long ldx, long n, const long long *cols, long nc, double *out, long ldo) {
    for (long i = 0; i < n; i++) {
        const double *row = x + i * ldx;
        double *o = out + i * ldo;
        for (long j = 0; j < nc; j++) o[j] = row[cols[j]];
    }
}
