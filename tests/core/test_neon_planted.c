/* Planted floating point for the integer-only check's own test (never linked): two
 * functions it must reject and one it must pass. */
#include <stdint.h>

float vl_planted_scale(float x, float y);
int32_t vl_planted_convert(int32_t x);
int32_t vl_planted_int(int32_t a, int32_t b);

float vl_planted_scale(float x, float y)
{
    return x * y;
}

int32_t vl_planted_convert(int32_t x)
{
    return (int32_t)(x * 0.37);
}

int32_t vl_planted_int(int32_t a, int32_t b)
{
    return a * b + (a >> 3);
}
