/* NIfTI-1 and NIfTI-2 through nifti_clib: files written by the library's own writer in
 * every layout, sform and qform, each sample type, scl_slope/scl_inter, .nii.gz and
 * .hdr/.img, the refusals, and one real file. Usage: test_nifti WORKDIR FUEL.nii.gz */
#include <sys/stat.h>
#include <zlib.h>
#include <nifti2_io.h>
#include "formats_nifti.h"

static int ft_load(const char *name, vl_raw_volume *v, vl_err *err)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", work, name);
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    return vl_volume_file_load(&sv, NULL, v, err);
}

/* Every layout, by sform (NIfTI-1, float32 matrix) and by qform alone (NIfTI-2). */
static void test_layouts(void)
{
    for (size_t l = 0; l < sizeof ft_layouts / sizeof ft_layouts[0]; l++) {
        static ft_stored s;
        ft_store(ft_layouts[l], &s);
        const struct {
            const char *ext;
            int sform, qform, type;
            double tol;
        } forms[] = {
            {"sform.nii", 1, 0, NIFTI_FTYPE_NIFTI1_1, 1e-6},
            {"qform.nii.gz", 0, 1, NIFTI_FTYPE_NIFTI1_1, 1e-6},
            {"both.hdr", 1, 1, NIFTI_FTYPE_NIFTI1_2, 1e-6},
            /* NIfTI-2 keeps doubles: the frame comes back to rounding of the quaternion. */
            {"n2.nii", 0, 1, NIFTI_FTYPE_NIFTI2_1, 1e-12},
        };
        for (size_t f = 0; f < sizeof forms / sizeof forms[0]; f++) {
            char name[64], what[128];
            snprintf(name, sizeof name, "%s-%s", ft_layouts[l], forms[f].ext);
            nifti_image *nim = ft_nifti(&s, DT_INT16, forms[f].sform, forms[f].qform);
            ft_fill_s16(nim, &s);
            ft_write(nim, name, forms[f].type);
            nifti_image_free(nim);
            vl_raw_volume v;
            vl_err err = {{0}};
            int rc = ft_load(name, &v, &err);
            snprintf(what, sizeof what, "%s", name);
            if (rc < 0) {
                fprintf(stderr, "%s: %s\n", what, err.msg);
                io_failures++;
                continue;
            }
            CHECK(v.type == VL_S16);
            ft_check_lsa(what, &v, ft_layouts[l], forms[f].tol);
            CHECK(!strcmp(v.orient.source, forms[f].sform ? "NIfTI sform" : "NIfTI qform"));
            vl_raw_volume_free(&v);
        }
    }
}

/* No qform, no sform: the axes as stored, pixdim as the spacing. Every sample type. */
static void test_types(void)
{
    static const struct {
        int dt;
        vl_sample_type t;
        double lo, hi;
    } types[] = {{DT_UINT8, VL_U8, 0, 255},
                 {DT_INT8, VL_S8, -128, 127},
                 {DT_UINT16, VL_U16, 0, 65535},
                 {DT_INT16, VL_S16, -32768, 32767},
                 {DT_UINT32, VL_U32, 0, 4294967295.0},
                 {DT_INT32, VL_S32, -2147483648.0, 2147483647.0},
                 {DT_FLOAT32, VL_F32, -1e30, 3e38},
                 {DT_FLOAT64, VL_F64, -1e300, 1e300}};
    for (size_t t = 0; t < sizeof types / sizeof types[0]; t++) {
        int64_t dims[8] = {3, 3, 2, 2, 1, 1, 1, 1};
        nifti_image *nim = nifti_make_new_nim(dims, types[t].dt, 1);
        nim->pixdim[1] = nim->dx = 0.75;
        nim->pixdim[2] = nim->dy = 1.5;
        nim->pixdim[3] = nim->dz = 3;
        vl_raw_volume want = {.dims = {3, 2, 2}, .type = types[t].t, .data = nim->data};
        /* The ends of the type's range and values between them. */
        for (size_t i = 0; i < 12; i++) {
            double x = i == 0 ? types[t].lo : i == 11 ? types[t].hi : (double)(i * 7) - 20;
            if (types[t].lo == 0 && x < 0)
                x = -x;
            switch (types[t].t) {
            case VL_U8:
                ((uint8_t *)nim->data)[i] = (uint8_t)x;
                break;
            case VL_S8:
                ((int8_t *)nim->data)[i] = (int8_t)x;
                break;
            case VL_U16:
                ((uint16_t *)nim->data)[i] = (uint16_t)x;
                break;
            case VL_S16:
                ((int16_t *)nim->data)[i] = (int16_t)x;
                break;
            case VL_U32:
                ((uint32_t *)nim->data)[i] = (uint32_t)x;
                break;
            case VL_S32:
                ((int32_t *)nim->data)[i] = (int32_t)x;
                break;
            case VL_F32:
                ((float *)nim->data)[i] = (float)x;
                break;
            default:
                ((double *)nim->data)[i] = x;
                break;
            }
        }
        char name[64];
        snprintf(name, sizeof name, "type%zu.nii", t);
        ft_write(nim, name, NIFTI_FTYPE_NIFTI1_1);
        vl_raw_volume v;
        vl_err err = {{0}};
        int rc = ft_load(name, &v, &err);
        if (rc < 0) {
            fprintf(stderr, "%s: %s\n", name, err.msg);
            io_failures++;
        } else {
            CHECK(v.type == types[t].t && !v.orient.known);
            CHECK(v.dims[0] == 3 && v.dims[1] == 2 && v.dims[2] == 2);
            CHECK(v.spacing[0] == 0.75 && v.spacing[1] == 1.5 && v.spacing[2] == 3);
            for (size_t i = 0; i < 12; i++)
                if (vl_raw_volume_value(&v, i) != vl_raw_volume_value(&want, i)) {
                    fprintf(stderr, "%s: sample %zu is %g, expected %g\n", name, i,
                            vl_raw_volume_value(&v, i), vl_raw_volume_value(&want, i));
                    io_failures++;
                    break;
                }
            vl_raw_volume_free(&v);
        }
        nifti_image_free(nim);
    }
}

/* scl_slope/scl_inter: applied on loading, exact integers where they can be. */
static void test_rescale(void)
{
    static const struct {
        int dt;
        double slope, inter;
        vl_sample_type want;
        double stored, value;
    } cases[] = {
        {DT_INT16, 1, -1024, VL_S16, 3071, 2047},  /* CT: stored 0..4095 */
        {DT_UINT8, 2, 0, VL_U16, 255, 510},        /* past uint8: the next type up */
        {DT_UINT16, 0.5, 0, VL_F32, 4095, 2047.5}, /* fractions: float */
        {DT_INT16, -1, 0, VL_U16, -300, 300},      /* negative slope: 0..300, uint16 */
        {DT_INT16, 0, 7, VL_S16, 123, 123},        /* slope 0: no scaling (NIfTI) */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        int64_t dims[8] = {3, 2, 1, 1, 1, 1, 1, 1};
        nifti_image *nim = nifti_make_new_nim(dims, cases[c].dt, 1);
        nim->scl_slope = cases[c].slope;
        nim->scl_inter = cases[c].inter;
        if (cases[c].dt == DT_UINT8)
            ((uint8_t *)nim->data)[1] = (uint8_t)cases[c].stored;
        else if (cases[c].dt == DT_UINT16)
            ((uint16_t *)nim->data)[1] = (uint16_t)cases[c].stored;
        else
            ((int16_t *)nim->data)[1] = (int16_t)cases[c].stored;
        char name[64];
        snprintf(name, sizeof name, "scl%zu.nii", c);
        ft_write(nim, name, NIFTI_FTYPE_NIFTI1_1);
        nifti_image_free(nim);
        vl_raw_volume v;
        vl_err err = {{0}};
        if (ft_load(name, &v, &err) < 0) {
            fprintf(stderr, "%s: %s\n", name, err.msg);
            io_failures++;
            continue;
        }
        double zero = cases[c].slope != 0 ? cases[c].inter : 0;
        int ok = v.type == cases[c].want && vl_raw_volume_value(&v, 1) == cases[c].value &&
                 vl_raw_volume_value(&v, 0) == zero &&
                 v.data_min == (zero < cases[c].value ? zero : cases[c].value) &&
                 v.data_max == (zero < cases[c].value ? cases[c].value : zero);
        if (!ok) {
            fprintf(stderr, "%s: type %s, values %g %g, range %g..%g\n", name, vl_type_name(v.type),
                    vl_raw_volume_value(&v, 0), vl_raw_volume_value(&v, 1), v.data_min, v.data_max);
            io_failures++;
        }
        vl_raw_volume_free(&v);
    }
}

static void expect_refusal(const char *name, const char *problem)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", work, name);
    int rc = ft_load(name, &v, &err);
    io_expect_error(name, rc, &err, name, problem);
    if (rc >= 0)
        vl_raw_volume_free(&v);
}

static void test_refusals(void)
{
    static ft_stored s;
    ft_store("RAS", &s);
    /* A 10 degree turn about S: oblique. */
    nifti_image *nim = ft_nifti(&s, DT_INT16, 1, 0);
    double c = cos(10 * 3.14159265358979 / 180), sn = sin(10 * 3.14159265358979 / 180);
    nifti_dmat44 m = nim->sto_xyz;
    for (int a = 0; a < 2; a++) {
        double x = m.m[0][a], y = m.m[1][a];
        nim->sto_xyz.m[0][a] = c * x - sn * y;
        nim->sto_xyz.m[1][a] = sn * x + c * y;
    }
    ft_write(nim, "oblique.nii", NIFTI_FTYPE_NIFTI1_1);
    nifti_image_free(nim);
    expect_refusal("oblique.nii", "oblique volume: axis 0");

    int64_t d4[8] = {4, 2, 2, 2, 3, 1, 1, 1};
    nim = nifti_make_new_nim(d4, DT_UINT8, 1);
    ft_write(nim, "four.nii", NIFTI_FTYPE_NIFTI1_1);
    nifti_image_free(nim);
    expect_refusal("four.nii", "4-D image (dim[4] = 3)");

    int64_t d3[8] = {3, 2, 2, 2, 1, 1, 1, 1};
    nim = nifti_make_new_nim(d3, DT_COMPLEX64, 1);
    ft_write(nim, "complex.nii", NIFTI_FTYPE_NIFTI1_1);
    nifti_image_free(nim);
    expect_refusal("complex.nii", "datatype 32 (COMPLEX64)");

    nim = nifti_make_new_nim(d3, DT_INT16, 1);
    ft_write(nim, "lonely.hdr", NIFTI_FTYPE_NIFTI1_2);
    nifti_image_free(nim);
    char path[1024];
    snprintf(path, sizeof path, "%s/lonely.img", work);
    remove(path);
    expect_refusal("lonely.hdr", "lonely");

    /* A .nii cut short inside its data. */
    nim = nifti_make_new_nim(d3, DT_INT16, 1);
    ft_write(nim, "short.nii", NIFTI_FTYPE_NIFTI1_1);
    nifti_image_free(nim);
    snprintf(path, sizeof path, "%s/short.nii", work);
    size_t len;
    void *bytes = io_read_file(path, &len);
    if (bytes) {
        io_write_file(path, bytes, len - 3);
        free(bytes);
    }
    expect_refusal("short.nii", "cannot read the NIfTI data");
}

/* A NIfTI file from a public collection (fuel, 64 x 33 x 32, RAS sform): the voxels after
 * the 352-byte header, unzipped here with zlib alone, must be where the convention puts
 * them: stored +i right, +j anterior, +k superior, so LSA (x, y, z) is stored
 * (63 - x, z, y). */
static void test_real_file(const char *path)
{
    static uint8_t raw[352 + 64 * 33 * 32];
    gzFile g = gzopen(path, "rb");
    int n = g ? gzread(g, raw, sizeof raw) : -1;
    if (g)
        gzclose(g);
    if (n != (int)sizeof raw) {
        fprintf(stderr, "%s: cannot unzip\n", path);
        io_failures++;
        return;
    }
    vl_raw_volume v;
    vl_err err = {{0}};
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    if (vl_volume_file_load(&sv, NULL, &v, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        return;
    }
    CHECK(v.dims[0] == 64 && v.dims[1] == 32 && v.dims[2] == 33 && v.type == VL_U8);
    CHECK(!strcmp(v.orient.stored, "RAS") && !strcmp(v.orient.source, "NIfTI sform"));
    /* srow: x = i - 31, y = j - 16, z = k - 16 (RAS): voxel (63, 0, 0) stored is LSA (0,0,0). */
    CHECK(v.orient.origin_lps_mm[0] == -32 && v.orient.origin_lps_mm[1] == 16 &&
          v.orient.origin_lps_mm[2] == -16);
    int bad = 0;
    for (uint32_t z = 0; z < 33 && v.dims[2] == 33; z++)
        for (uint32_t y = 0; y < 32; y++)
            for (uint32_t x = 0; x < 64; x++)
                bad += ((uint8_t *)v.data)[(z * 32 + y) * 64 + x] !=
                       raw[352 + (63 - x) + 64 * (z + 33 * y)];
    if (bad) {
        fprintf(stderr, "%s: %d voxels out of place\n", path, bad);
        io_failures++;
    }
    vl_raw_volume_free(&v);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_nifti WORKDIR FUEL.nii.gz\n");
        return 2;
    }
    work = argv[1];
    mkdir(work, 0755);
    test_layouts();
    test_types();
    test_rescale();
    test_refusals();
    test_real_file(argv[2]);
    if (io_failures) {
        fprintf(stderr, "test_nifti: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_nifti: all checks passed\n");
    return 0;
}
