/* Internal: floor, ceil, min and max of doubles without library calls, for the
 * double-precision set-up (the same bits on every target: no fused multiply-add). */
#ifndef VL_MATH_H
#define VL_MATH_H

#include <stdint.h>

/* floor() and ceil() without a library call (exact: below 2^52 the conversion is exact,
 * and beyond it every double is an integer already). */
static inline double vl_floor_fast(double x)
{
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0))
        return x;
    double t = (double)(int64_t)x;
    return t > x ? t - 1 : t;
}

/* The larger and smaller of two numbers, neither NaN (one instruction each). */
static inline double vl_fmax_fast(double a, double b)
{
    return a > b ? a : b;
}

static inline double vl_fmin_fast(double a, double b)
{
    return a < b ? a : b;
}

static inline double vl_ceil_fast(double x)
{
    return -vl_floor_fast(-x);
}

#endif
