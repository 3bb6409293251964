/* Integer 1 - exp(-x): opacity of the partial segments at the ends of a ray. */
#include "vl_fixed.h"

#define LOG2E_Q28 387270501ull /* log2(e) * 2^28: x (< 22 in Q30) times this fits 64 bits */
#define LN2_Q30 744261118ll    /* ln(2) * 2^30 */
#define X_OPAQUE_Q30 ((uint64_t)22 << 30) /* exp(-22) < 2^-31: below one Q30 LSB */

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

uint32_t vl_one_minus_exp_q30(uint64_t x_q30)
{
    if (x_q30 >= X_OPAQUE_Q30)
        return VL_ONE_Q30;
    if (x_q30 < ((uint64_t)1 << 29))
        return expm1_neg_series_q30((int64_t)x_q30);
    /* exp(-x) = 2^-(n + f) = 2^-n * exp(-f ln 2), with 0 <= f < 1 */
    uint64_t y_q30 = (x_q30 * LOG2E_Q28 + ((uint64_t)1 << 27)) >> 28;
    uint32_t n = (uint32_t)(y_q30 >> 30);
    int64_t f_q30 = (int64_t)(y_q30 & (VL_ONE_Q30 - 1));
    int64_t z_q30 = (f_q30 * LN2_Q30 + (int64_t)VL_ROUND_NEAREST_Q30) >> 30;
    int64_t e_q30 = exp_neg_series_q30(z_q30);
    e_q30 = (e_q30 + ((int64_t)1 << n >> 1)) >> n;
    return VL_ONE_Q30 - (uint32_t)e_q30;
}

uint32_t vl_segment_alpha_q30(uint64_t rho_q40, uint32_t len_q16)
{
    if (rho_q40 == VL_RHO_OPAQUE_Q40)
        return len_q16 ? VL_ONE_Q30 : 0;
    /* Q40 * Q16 = Q56, taken to Q30 in two halves so that no product exceeds 64 bits */
    uint64_t hi = (rho_q40 >> 32) * len_q16, lo = (rho_q40 & 0xffffffffu) * len_q16;
    uint64_t x_q30 = (hi << 6) + ((lo + ((uint64_t)1 << 25)) >> 26);
    return vl_one_minus_exp_q30(x_q30);
}
