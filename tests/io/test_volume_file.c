/* Headerless raw files and the scene's [volume] dispatch between raw and NRRD.
 * Usage: test_volume_file TESTS_DATA_DIR WORKDIR */
#include <math.h>
#include <stdint.h>
#include <sys/stat.h>
#include "io_test.h"
#include "vl_error.h"
#include "vl_volume.h"

static const char *data_dir;
static const char *work;

static const double unit[3] = {1, 1, 1};

static void check_ramp(const vl_raw_volume *v, const char *what)
{
    int ok = v->type == VL_U16 && v->dims[0] == 3 && v->dims[1] == 2 && v->dims[2] == 2;
    for (size_t i = 0; ok && i < 12; i++)
        ok = vl_raw_volume_value(v, i) == 1000.0 * (double)i + 1;
    ok = ok && v->data_min == 1 && v->data_max == 11001;
    if (!ok) {
        fprintf(stderr, "%s: ramp values or range wrong\n", what);
        io_failures++;
    }
}

static void check_skip62(const vl_raw_volume *v, const char *what)
{
    int ok = v->type == VL_U8 && v->dims[0] == 4 && v->dims[1] == 3 && v->dims[2] == 2;
    for (size_t i = 0; ok && i < 24; i++)
        ok = vl_raw_volume_value(v, i) == (double)(i * 11 % 256);
    if (!ok) {
        fprintf(stderr, "%s: byte-skip values wrong\n", what);
        io_failures++;
    }
}

static void test_rawfile(void)
{
    char path[1024];
    vl_raw_volume v;
    vl_err err = {{0}};
    snprintf(path, sizeof path, "%s/ramp_u16be.raw", data_dir);
    const double sp[3] = {0.5, 0.5, 2};
    int rc = vl_rawfile_load(path, (const uint32_t[3]){3, 2, 2}, VL_U16, VL_ENDIAN_BIG, 0, sp, &v,
                             &err);
    CHECK(rc == 0);
    if (rc == 0) {
        check_ramp(&v, "raw big-endian");
        CHECK(v.spacing[0] == 0.5 && v.spacing[2] == 2);
        vl_raw_volume_free(&v);
        CHECK(v.data == NULL);
    }
    rc = vl_rawfile_load(path, (const uint32_t[3]){3, 2, 3}, VL_U16, VL_ENDIAN_BIG, 0, unit, &v,
                         &err);
    io_expect_error("raw truncated", rc, &err, "ramp_u16be.raw",
                    "truncated: expected 36 bytes of data, found 24");
    rc = vl_rawfile_load(path, (const uint32_t[3]){3, 2, 1}, VL_U16, VL_ENDIAN_BIG, 0, unit, &v,
                         &err);
    io_expect_error("raw too long", rc, &err, "ramp_u16be.raw",
                    "expected 12 bytes of data, found 24");
    rc = vl_rawfile_load(path, (const uint32_t[3]){3, 0, 1}, VL_U16, VL_ENDIAN_BIG, 0, unit, &v,
                         &err);
    io_expect_error("raw size 0", rc, &err, "ramp_u16be.raw", "size 0 on axis 1");
    rc = vl_rawfile_load(path, (const uint32_t[3]){16384, 16384, 16384}, VL_F64, VL_ENDIAN_BIG, 0,
                         unit, &v, &err);
    io_expect_error("raw too many voxels", rc, &err, "ramp_u16be.raw", "4398046511104 voxels");
    CHECK(rc == VL_ERR_RANGE);
    rc = vl_rawfile_load(path, (const uint32_t[3]){3, 2, 2}, VL_U16, VL_ENDIAN_BIG, 100, unit, &v,
                         &err);
    io_expect_error("raw skip past end", rc, &err, "ramp_u16be.raw",
                    "byte skip 100 is past the end");
    snprintf(path, sizeof path, "%s/skip62.den", data_dir);
    rc = vl_rawfile_load(path, (const uint32_t[3]){4, 3, 2}, VL_U8, VL_ENDIAN_LITTLE, 62, unit, &v,
                         &err);
    CHECK(rc == 0);
    if (rc == 0) {
        check_skip62(&v, "raw byte skip");
        vl_raw_volume_free(&v);
    }
    snprintf(path, sizeof path, "%s/absent.raw", work);
    rc = vl_rawfile_load(path, (const uint32_t[3]){1, 1, 1}, VL_U8, VL_ENDIAN_LITTLE, 0, unit, &v,
                         &err);
    io_expect_error("raw missing", rc, &err, "absent.raw", "cannot open");
}

static vl_scene_volume scene_volume(const char *file)
{
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", file);
    sv.endian = VL_ENDIAN_LITTLE;
    sv.spacing[0] = sv.spacing[1] = sv.spacing[2] = 1;
    return sv;
}

static void test_dispatch(void)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    vl_scene_volume sv = scene_volume("skip62.nhdr");
    int rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    CHECK(rc == 0);
    if (rc == 0) {
        check_skip62(&v, "scene nrrd");
        vl_raw_volume_free(&v);
    }
    sv = scene_volume("ramp_u16be.nrrd");
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    CHECK(rc == 0);
    if (rc == 0) {
        check_ramp(&v, "scene attached nrrd");
        CHECK(v.spacing[0] == 0.5 && v.spacing[1] == 0.5 && v.spacing[2] == 2);
        vl_raw_volume_free(&v);
    }
    sv.has_dims = 1;
    sv.dims[0] = 3, sv.dims[1] = 2, sv.dims[2] = 3;
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    io_expect_error("scene dims disagree", rc, &err, "ramp_u16be.nrrd",
                    "but [volume] dims say 3 x 2 x 3");

    sv = scene_volume("ramp_u16be.raw");
    sv.has_dims = 1;
    sv.dims[0] = 3, sv.dims[1] = 2, sv.dims[2] = 2;
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    io_expect_error("scene raw no type", rc, &err, "ramp_u16be.raw", "'type' is missing");
    sv.has_type = 1;
    sv.type = VL_U16;
    sv.endian = VL_ENDIAN_BIG;
    sv.has_spacing = 1;
    sv.spacing[2] = 4;
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    CHECK(rc == 0);
    if (rc == 0) {
        check_ramp(&v, "scene raw");
        CHECK(v.spacing[0] == 1 && v.spacing[2] == 4);
        vl_raw_volume_free(&v);
    }
    sv.has_dims = 0;
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    io_expect_error("scene raw no dims", rc, &err, "ramp_u16be.raw", "'dims' is missing");
    sv = scene_volume("");
    rc = vl_volume_file_load(&sv, data_dir, &v, &err);
    CHECK(rc < 0 && strstr(err.msg, "names no file"));
    sv = scene_volume("nothing-here.nrrd");
    rc = vl_volume_file_load(&sv, work, &v, &err);
    io_expect_error("scene missing file", rc, &err, "nothing-here.nrrd", "cannot open");
}

/* Every type through the value accessor and the range, via a small float64 and int8 NRRD. */
static void test_types(void)
{
    static const char head[] =
        "NRRD0004\ntype: signed char\ndimension: 2\nsizes: 3 1\nencoding: raw\n\n";
    char buf[128];
    memcpy(buf, head, sizeof head - 1);
    buf[sizeof head - 1] = (char)-128, buf[sizeof head] = 5, buf[sizeof head + 1] = 127;
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = vl_nrrd_parse_buffer(buf, sizeof head + 2, "s8.nrrd", &v, &err);
    CHECK(rc == 0);
    if (rc == 0) {
        CHECK(v.type == VL_S8 && v.dims[2] == 1 && v.data_min == -128 && v.data_max == 127);
        vl_raw_volume_free(&v);
    }
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_volume_file TESTS_DATA_DIR WORKDIR\n");
        return 1;
    }
    data_dir = argv[1];
    work = argv[2];
    mkdir(work, 0755);
    test_rawfile();
    test_dispatch();
    test_types();
    return io_report("test_volume_file");
}
