/* Numerical hard cases of data: 16-bit samples over the full 0..65535 range with a narrow
 * transfer-function feature near 65000, and signed CT data (int16, -1024..3071 HU) with a
 * transfer function in HU. Every preset. */
#include "num_util.h"

/*
 * Layers along z of a 3 x 3 x 9 volume, one value per layer, seen along z (nearest: the
 * steps 1 and 1/3 end exactly on the layer boundaries, so the same-sample sum is the
 * exact integral) and along x (every ray inside one layer; trilinear at voxel centres,
 * pixel_size 1 and odd image sides). The value map must keep the full range: shift 0,
 * nothing clamped, 65535 distinct from 65000.
 * Tolerance (compare): rounding budget plus the length quantisation; the sample values
 * of the layers all sit on transfer-table entries or on flat parts of the transfer
 * function at every preset's table spacing (16, or 64 for fast: 65000 rounds to the
 * entry 65008 or 65024, both on the plateau 64960..65040), so nearest adds no value
 * error; trilinear adds num_dv.
 */
static void run_layers(num_case *c, const uint32_t dims[3], const double sp[3], const void *data,
                       vl_sample_type type, vl_value_map map, const double *values,
                       const vl_scene_transfer *tf)
{
    vl_volume *v = num_volume(dims, sp, map, data, type);
    CHECK(v != NULL);
    CHECK(vl_volume_get_counters(v).samples_clamped == 0);
    setup u;
    setup_init(&u, v, values, tf, map.scale);
    const double views[][2] = {{0, 0}, {180, 0}, {90, 0}, {270, 0}};
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int vi = 0; vi < 4; vi++)
            for (int k = 0; k < 4; k++) {
                vl_scene s;
                num_scene(&s, 11, 5, p);
                s.camera.pixel_size_fit = 0;
                s.camera.pixel_size_vox = 1;
                s.camera.azimuth_deg = views[vi][0];
                s.render.step_vox = k & 1 ? 1.0 / 3 : 1;
                s.render.interpolation = vi >= 2 && (k & 2) ? VL_TRILINEAR : VL_NEAREST;
                s.render.order = k & 2 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                s.render.background[0] = 0.05;
                s.render.background[1] = 0.1;
                s.render.background[2] = 0.2;
                s.transfer = *tf;
                compare(c, p, &u, &s, 1, "layers");
            }
    vl_volume_destroy(v);
}

static void test_u16_full_range(void)
{
    num_case c;
    num_case_begin(&c, "uint16 full range");
    const uint32_t dims[3] = {3, 3, 9};
    const double sp[3] = {1, 1, 1};
    const uint16_t layer[9] = {0, 65535, 65000, 64800, 32768, 65008, 64992, 100, 65535};
    uint16_t data[81];
    double values[81];
    for (int i = 0; i < 81; i++)
        values[i] = data[i] = layer[i / 9];
    vl_value_map map = vl_value_map_for_type(VL_U16);
    CHECK(map.shift == 0 && map.offset == 0 && map.scale == 1);
    vl_scene_transfer tf = {1,
                            6,
                            {{0, 0.1, 0.1, 0.1, 0.02},
                             {64900, 0.1, 0.1, 0.1, 0.02},
                             {64960, 1, 0.5, 0, 0.6},
                             {65040, 1, 0.5, 0, 0.6},
                             {65100, 0.1, 0.1, 0.1, 0.02},
                             {65535, 1, 1, 1, 0.9}}};
    run_layers(&c, dims, sp, data, VL_U16, map, values, &tf);
    num_case_end(&c);
}

/*
 * CT: int16 -1024..3071 with the file's range map (shift 4: every HU an exact q16
 * multiple of 16; fast's table spacing 64 is 4 HU, and the layers are multiples of 4 HU
 * from -1024), spacing 0.7 0.7 1.25 (the voxel unit is 0.7; no sample at steps 1 and
 * 1/3 lands on a layer boundary). A transfer function in HU: air, fat, soft tissue, bone.
 */
static void test_ct(void)
{
    num_case c;
    num_case_begin(&c, "int16 CT in HU");
    const uint32_t dims[3] = {3, 3, 9};
    const double sp[3] = {0.7, 0.7, 1.25};
    const int16_t layer[9] = {-1024, -1000, -100, 40, 300, 1000, 3071, 40, -1024};
    int16_t data[81];
    double values[81];
    for (int i = 0; i < 81; i++)
        values[i] = data[i] = layer[i / 9];
    vl_value_map map = vl_value_map_for_range(VL_S16, -1024, 3071);
    CHECK(map.shift == 4 && map.offset == -1024);
    vl_scene_transfer tf = {1,
                            5,
                            {{-1000, 0, 0, 0, 0},
                             {-100, 0.9, 0.7, 0.4, 0.05},
                             {40, 0.8, 0.2, 0.2, 0.2},
                             {300, 1, 0.9, 0.8, 0.5},
                             {3071, 1, 1, 1, 0.9}}};
    run_layers(&c, dims, sp, data, VL_S16, map, values, &tf);
    num_case_end(&c);
}

int main(void)
{
    test_u16_full_range();
    test_ct();
    TEST_DONE();
}
