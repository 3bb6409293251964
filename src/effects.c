/* The effects' per-frame constants: light and half vector in the volume frame, the
 * specular and gradient-opacity tables, the Henyey-Greenstein phase. */
#include <math.h>
#include "effects.h"
#include "vl_fixed.h"

static double clamp(double x, double lo, double hi)
{
    return !(x > lo) ? lo : x > hi ? hi : x;
}

static uint32_t to_q30(double x)
{
    return (uint32_t)(clamp(x, 0, 3.99) * VL_ONE_Q30 + 0.5);
}

static double normalise(double v[3])
{
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int a = 0; a < 3; a++)
        v[a] = len > 0 ? v[a] / len : 0;
    return len;
}

void vl_effects_light_dir(const vl_scene_effects *e, const double right[3], const double up[3],
                          const double forward[3], double dir[3])
{
    /* camera frame: x right, y up, z from the scene towards the eye (-forward) */
    const double *l = e->light_direction;
    for (int a = 0; a < 3; a++)
        dir[a] = l[0] * right[a] + l[1] * up[a] - l[2] * forward[a];
    normalise(dir);
}

/* A unit vector scaled so that its dot product with a Q7 normal is a cosine in Q20. */
static void to_q20(const double u[3], int32_t out[3])
{
    for (int a = 0; a < 3; a++)
        out[a] = (int32_t)floor(u[a] * (double)(1 << 20) / 127 + 0.5);
}

/* x^y for 0 <= x <= 1, y > 0, from basic arithmetic only (exp(y ln x) by series), so
 * that every architecture builds the same table: a library's pow may differ by an ulp
 * between them (x86-64's glibc picks an FMA variant at run time). Relative error below
 * 1e-15. */
static double power01(double x, double y)
{
    if (!(x > 0))
        return 0;
    int e;
    double m = frexp(x, &e); /* x = m 2^e, 0.5 <= m < 1: exact */
    double z = (m - 1) / (m + 1), z2 = z * z, term = z, ln_m = 0;
    for (int k = 1; k < 60; k += 2) {
        ln_m += term / k;
        term *= z2;
    }
    double t = y * (e * 0.69314718055994530942 + 2 * ln_m); /* y ln x <= 0 */
    if (t < -745)
        return 0;
    /* exp(t) = 2^n exp(r), r = t - n ln 2 in [0, ln 2) */
    int n = (int)floor(t / 0.69314718055994530942);
    double r = t - n * 0.69314718055994530942, sum = 1, f = 1;
    for (int k = 1; k < 30; k++) {
        f *= r / k;
        sum += f;
    }
    return ldexp(sum, n);
}

void vl_effects_shade_setup(vl_effects_frame *f, const vl_scene_effects *e, const double right[3],
                            const double up[3], const double forward[3])
{
    double dir[3], l[3], h[3];
    vl_effects_light_dir(e, right, up, forward, dir);
    for (int a = 0; a < 3; a++) {
        l[a] = -dir[a];           /* towards the light */
        h[a] = l[a] - forward[a]; /* plus towards the eye */
    }
    if (normalise(h) < 1e-9) /* light straight at the eye: no half vector, no highlight */
        h[0] = h[1] = h[2] = 0;
    to_q20(l, f->l_q20);
    to_q20(h, f->h_q20);
    /* c' = c (ambient + diffuse n.l) + specular (n.h)^shininess, capped so that a lit
     * colour stays below 3 (Q30 holds 3.99; scattering adds below 1 more) */
    double ka = clamp(e->ambient, 0, 1.99), kd = clamp(e->diffuse, 0, 1.99 - ka);
    f->ambient_q30 = to_q30(ka);
    f->diffuse_q30 = to_q30(kd);
    double ks = clamp(e->specular, 0, 1);
    for (uint32_t i = 0; i < VL_SHADE_ENTRIES; i++)
        f->specular_q30[i] = to_q30(ks * power01((double)i / (VL_SHADE_ENTRIES - 1), e->shininess));
    for (uint32_t m = 0; m < 256; m++)
        f->gop_q30[m] = e->gradient_opacity ? to_q30(m / 255.0) : VL_ONE_Q30;
    for (uint32_t i = 0; i < VL_RENORM_ENTRIES; i++)
        f->renorm[i] = (uint32_t)ceil(2147483648.0 * (127 * 256) / sqrt((i + 256.0) * (1u << 22)));
}

double vl_phase_hg(double g, double cos_theta)
{
    double d = 1 + g * g - 2 * g * cos_theta;
    return (1 - g * g) / (4 * 3.14159265358979323846 * d * sqrt(d));
}
