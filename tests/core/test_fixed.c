/* Unit tests of the fixed-point arithmetic and of opacity correction. */
#include <stdint.h>
#include "vl_test.h"
#include "vl_fixed.h"
#include "tf.h"
#include "volume.h"

static double q30(uint32_t v)
{
    return (double)v / VL_ONE_Q30;
}

static void test_mul_lerp(void)
{
    CHECK(vl_mul_q30(VL_ONE_Q30, VL_ONE_Q30) == VL_ONE_Q30);
    CHECK(vl_mul_q30(VL_ONE_Q30, 12345) == 12345);
    CHECK(vl_mul_q30(0, VL_ONE_Q30) == 0);
    /* 1/2 * 1 LSB rounds to nearest (up at exactly half) */
    CHECK(vl_mul_q30(VL_ONE_Q30 / 2, 1) == 1);
    CHECK(vl_mul_q30(VL_ONE_Q30 / 2 - 1, 1) == 0);
    /* largest operands the compositor can see do not overflow */
    CHECK(vl_mul_q30(4u * VL_ONE_Q30 - 1, 4u * VL_ONE_Q30 - 1) > 15u * VL_ONE_Q30 / 4);
    CHECK(vl_lerp_q15(0, 65535, 0) == 0);
    CHECK(vl_lerp_q15(0, 65535, 32767) == 65533);
    CHECK(vl_lerp_q15(65535, 0, 16384) == 32768);
    CHECK(vl_lerp_q15(100, 200, 16384) == 150);
}

/* Integer 1 - exp(-x) against double precision over the whole range, including the
 * series/exponent switch at 0.5 and the opaque cut-off at 22. Tolerance: 4 Q30 LSB
 * (3.7e-9), far below the 2e-6 that a 1/255 image error budget spread over 1000
 * segments would allow. */
static void test_one_minus_exp(void)
{
    double worst = 0;
    for (double x = 1e-9; x < 30; x *= 1.01) {
        uint64_t x_q30 = (uint64_t)(x * VL_ONE_Q30 + 0.5);
        double xq = (double)x_q30 / VL_ONE_Q30;
        double got = q30(vl_one_minus_exp_q30(x_q30));
        double want = -expm1(-xq);
        double err = fabs(got - want);
        if (err > worst)
            worst = err;
    }
    CHECK(worst < 4.0 / VL_ONE_Q30);
    CHECK(vl_one_minus_exp_q30(0) == 0);
    CHECK(vl_one_minus_exp_q30((uint64_t)40 << 30) == VL_ONE_Q30);
    printf("1-exp(-x): worst error %.3g (%.2f LSB)\n", worst, worst * VL_ONE_Q30);
}

static void test_segment_alpha(void)
{
    /* opaque extinction: any positive length is opaque, zero length is nothing */
    CHECK(vl_segment_alpha_q30(VL_RHO_OPAQUE_Q40, 1) == VL_ONE_Q30);
    CHECK(vl_segment_alpha_q30(VL_RHO_OPAQUE_Q40, 0) == 0);
    /* alpha 0.5 per voxel over 2 voxels: 0.75 */
    double rho = -log(0.5);
    uint64_t rho_q40 = (uint64_t)(rho * 1099511627776.0 + 0.5);
    CHECK_NEAR(q30(vl_segment_alpha_q30(rho_q40, 2u << 16)), 0.75, 1e-8);
    /* a tiny extinction over a short partial segment keeps its relative precision */
    uint64_t tiny = (uint64_t)(1e-5 * 1099511627776.0 + 0.5);
    CHECK_NEAR(q30(vl_segment_alpha_q30(tiny, 10u << 16)), -expm1(-1e-4), 2e-9);
}

/* The step table applies the exact correction a' = 1 - (1 - a)^(step/unit) for every
 * step from 1/64 to 16 voxels, for a = 0, 1e-5, 0.3, 0.999 and 1. Tolerance: one Q30
 * rounding (0.5 LSB) plus the double evaluation, 1e-9. */
static void test_opacity_correction(void)
{
    static vl_tf_table table;
    const double alphas[] = {0, 1e-5, 0.3, 0.999, 1};
    const double units[] = {1, 0.5, 4};
    const double steps[] = {1.0 / 64, 0.25, 1, 3.7, 16};
    vl_value_map map = vl_value_map_for_type(VL_U8);
    for (size_t a = 0; a < sizeof alphas / sizeof *alphas; a++)
        for (size_t u = 0; u < sizeof units / sizeof *units; u++)
            for (size_t s = 0; s < sizeof steps / sizeof *steps; s++) {
                vl_scene_transfer tf = {units[u], 1, {{0, 1, 0.5, 0.25, alphas[a]}}};
                vl_tf_table_build(&table, &tf, map, steps[s], VL_TF_STEP30);
                double want = 1 - pow(1 - alphas[a], steps[s] / units[u]);
                const vl_tf_step_entry *e = &table.step[100];
                CHECK_NEAR(q30(e->alpha_q30), want, 1e-9);
                CHECK_NEAR(q30(e->ca_q30[1]), 0.5 * want, 1e-9);
                if (alphas[a] == 1)
                    CHECK(e->alpha_q30 == VL_ONE_Q30 &&
                          table.rho[100].rho_q40 == VL_RHO_OPAQUE_Q40);
                if (alphas[a] > 0)
                    CHECK(e->alpha_q30 > 0); /* a faint tissue never rounds to nothing */
            }
}

static void test_value_map(void)
{
    vl_value_map m = vl_value_map_for_range(VL_U8, 0, 255);
    CHECK(m.shift == 8 && m.offset == 0);
    m = vl_value_map_for_range(VL_U16, 0, 3926);
    CHECK(m.shift == 4);
    m = vl_value_map_for_range(VL_U16, 0, 65535);
    CHECK(m.shift == 0);
    m = vl_value_map_for_range(VL_S16, -1024, 3071);
    CHECK(m.shift == 4 && m.offset == -1024);
    m = vl_value_map_for_range(VL_F32, -1, 1);
    CHECK(m.shift == -1 && fabs(m.scale - 2.0 / 65535) < 1e-15);
}

int main(void)
{
    test_mul_lerp();
    test_one_minus_exp();
    test_segment_alpha();
    test_opacity_correction();
    test_value_map();
    TEST_DONE();
}
