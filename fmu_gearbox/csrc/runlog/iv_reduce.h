/* iv_reduce.h -- the MCAP logger's anti-alias decimation in C (fmu_gearbox/runlog/intervals.py).
 *
 * Why: the logger's writer thread reduces every communication step of every logged signal into
 * plot-rate intervals while the master steps.  The low-pass part is a FIR filter evaluated once
 * per interval over a window of about 9 intervals: in numpy that is a matrix product over strided
 * windows that holds Python's interpreter lock for most of the writer's time, and the master's
 * thread waits for that lock between two compiled blocks.  Here it is a plain loop, called
 * through ctypes (which releases the lock), over the reducer's row buffer as it is.
 *
 * The gather below is the other half of the writer's work on a block.
 *
 * The sum runs over the taps in order (k = 0 .. ntaps - 1) for every output, whatever the
 * chunking, so the result does not depend on how the rows were pushed; the numpy twin in
 * intervals.py (_fir_reference) is what the tests hold it to.
 */
#ifndef IV_REDUCE_H
#define IV_REDUCE_H

#include "gm_api.h"

/* out[i * ldo + c] = sum_k taps[k] * x[(i * d + k) * ldx + c]   for i < m, c < nc
 * (square != 0: the sum of taps[k] * x^2, then sqrt(max(sum, 0)) -- the RMS rule).
 * x and out are row-major blocks with leading dimensions ldx and ldo (values per row). */
GM_API void iv_fir_decimate(const double *x, long ldx, long nc, long m, long d, const double *taps, long ntaps,
                            int square, double *out, long ldo);

/* out[i * ldo + j] = x[i * ldx + cols[j]]   for i < n, j < nc: the logged columns of a block of
 * the master's record rows, straight into the reducer's buffer (numpy's take along axis 1
 * costs several times this). */
GM_API void iv_gather(const double *x, long ldx, long n, const long long *cols, long nc, double *out, long ldo);

#endif
