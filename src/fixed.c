/* Integer 1 - exp(-x): opacity of the partial segments at the ends of a ray. */
#include "vl_fixed.h"

#define LOG2E_Q30 1549082005ull /* log2(e) * 2^30 */
#define LN2_Q30 744261118ll     /* ln(2) * 2^30 */
#define X_OPAQUE_Q24 ((uint64_t)22 << 24) /* exp(-22) < 2^-31: below one Q30 LSB */

/* sum_{k>=0} (-z)^k / k! in Q30 for 0 <= z <= 0.7 (Q30). 14 terms leave < 1e-15. */
static int64_t exp_neg_series_q30(int64_t z_q30)
{
    int64_t term = VL_ONE_Q30, sum = VL_ONE_Q30;
    for (int k = 1; k <= 14 && term != 0; k++) {
        term = -((term * z_q30 + (int64_t)VL_ROUND_NEAREST_Q30) >> 30) / k;
        sum += term;
    }
    return sum;
}

/* x - x^2/2 + x^3/6 - ... in Q30 for 0 <= x < 0.5: no cancellation for tiny x. */
static uint32_t expm1_neg_series_q30(int64_t x_q30)
{
    int64_t term = x_q30, sum = x_q30;
    for (int k = 2; k <= 16 && term != 0; k++) {
        term = -((term * x_q30 + (int64_t)VL_ROUND_NEAREST_Q30) >> 30) / k;
        sum += term;
    }
    return sum < 0 ? 0 : (uint32_t)sum;
}

uint32_t vl_one_minus_exp_q30(uint64_t x_q24)
{
    if (x_q24 >= X_OPAQUE_Q24)
        return VL_ONE_Q30;
    if (x_q24 < ((uint64_t)1 << 23))
        return expm1_neg_series_q30((int64_t)(x_q24 << 6));
    /* exp(-x) = 2^-(n + f) = 2^-n * exp(-f ln 2), with 0 <= f < 1 */
    uint64_t y_q24 = (x_q24 * LOG2E_Q30 + ((uint64_t)1 << 29)) >> 30;
    uint32_t n = (uint32_t)(y_q24 >> 24);
    int64_t f_q30 = (int64_t)(y_q24 & 0xffffff) << 6;
    int64_t z_q30 = (f_q30 * LN2_Q30 + (int64_t)VL_ROUND_NEAREST_Q30) >> 30;
    int64_t e_q30 = exp_neg_series_q30(z_q30);
    e_q30 = (e_q30 + ((int64_t)1 << n >> 1)) >> n;
    return VL_ONE_Q30 - (uint32_t)e_q30;
}

uint32_t vl_segment_alpha_q30(uint32_t rho_q20, uint32_t len_q16)
{
    if (rho_q20 == VL_RHO_OPAQUE_Q20)
        return len_q16 ? VL_ONE_Q30 : 0;
    /* Q20 * Q16 = Q36; to Q24 */
    uint64_t x_q24 = ((uint64_t)rho_q20 * len_q16 + ((uint64_t)1 << 11)) >> 12;
    return vl_one_minus_exp_q30(x_q24);
}
