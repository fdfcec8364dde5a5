/* iv_reduce.c -- see iv_reduce.h. */
#include "iv_reduce.h"

#include <math.h>

#define LANES 8           /* columns summed side by side in registers (two AVX2 or four SSE2 vectors) */
#define COLUMN_BLOCK 32   /* columns per pass: a filter window of them stays in the L1 cache */

/* o[c] = sum over k of taps[k] * x[k][c] (square: of taps[k] * x[k][c]^2) for c < w, x[k] being
 * row + k * ldx.  Each sum starts at 0 and adds its taps in order k = 0, 1, ... -- vectorized
 * across columns or not, and in the AVX2 version the loader picks where the processor has it,
 * every column's arithmetic is the same (-ffp-contract=off keeps FMA out): the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
__attribute__((optimize("O3"), target_clones("avx2", "default")))
#elif defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("O3")))
#endif
static void fir_columns(const double *restrict row, long ldx, long w, const double *restrict taps, long ntaps,
                        int square, double *restrict o) {
    long c = 0;
    for (; c + LANES <= w; c += LANES) {
        double acc[LANES] = {0.0};
        for (long k = 0; k < ntaps; k++) {
            const double *r = row + k * ldx + c;
            const double t = taps[k];
            if (square)
                for (int l = 0; l < LANES; l++) acc[l] += t * (r[l] * r[l]);
            else
                for (int l = 0; l < LANES; l++) acc[l] += t * r[l];
        }
        for (int l = 0; l < LANES; l++) o[c + l] = acc[l];
    }
    for (; c < w; c++) {
        double acc = 0.0;
        for (long k = 0; k < ntaps; k++) {
            const double v = row[k * ldx + c];
            acc += taps[k] * (square ? v * v : v);
        }
        o[c] = acc;
    }
}

GM_API void iv_fir_decimate(const double *x, long ldx, long nc, long m, long d, const double *taps, long ntaps,
                            int square, double *out, long ldo) {
    /* column blocks outermost: successive outputs share all but d of their ntaps input rows,
     * which a block's width keeps in the first-level cache (the whole rows do not fit) */
    for (long c0 = 0; c0 < nc; c0 += COLUMN_BLOCK) {
        long w = nc - c0 < COLUMN_BLOCK ? nc - c0 : COLUMN_BLOCK;
        for (long i = 0; i < m; i++) {
            double *o = out + i * ldo + c0;
            fir_columns(x + i * d * ldx + c0, ldx, w, taps, ntaps, square, o);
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
