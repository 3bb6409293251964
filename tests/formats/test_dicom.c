/* DICOM series through DCMTK: series made with DCMTK's own tools (dcmodify from the real
 * CT slice, dump2dcm from the bundled head's slices), checked against DCMTK's dcmdump
 * (pixel data written out with +W, Pixel Spacing printed with +P), and every refusal.
 * Usage: test_dicom DCMTK_BIN_DIR CT_SMALL.dcm HEADSQ_DIR WORKDIR */
#include <stdarg.h>
#include <sys/stat.h>
#include <unistd.h>
#include "formats_test.h"

static const char *bin, *ct_small, *headsq, *work;

static int run(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int run(const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int rc = system(cmd);
    if (rc != 0) {
        fprintf(stderr, "command failed (%d): %s\n", rc, cmd);
        io_failures++;
    }
    return rc;
}

static int load(const char *path, vl_raw_volume *v, vl_err *err)
{
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    return vl_volume_file_load(&sv, NULL, v, err);
}

#define CT_N 128
#define CT_SLICES 5
static const double ct_step_mm = 2.5; /* Slice Thickness says 5: the positions rule */

/* Series folder `name` of CT_SLICES copies of CT_small, at z0 + ct_step_mm * k, file names
 * in another order than the positions. */
static void make_ct_series(const char *name)
{
    run("rm -rf '%s/%s' && mkdir -p '%s/%s'", work, name, work, name);
    static const int order[CT_SLICES] = {3, 0, 4, 1, 2};
    for (int f = 0; f < CT_SLICES; f++) {
        int k = order[f];
        run("cp '%s' '%s/%s/f%d.dcm' && '%s/dcmodify' -q -nb -gin "
            "-m '(0020,0032)=-158.135803\\-179.035797\\%.6f' -m '(0020,0013)=%d' '%s/%s/f%d.dcm'",
            ct_small, work, name, f, bin, -75.699997 + ct_step_mm * k, k + 1, work, name, f);
    }
}

/* Stored pixels as dcmdump writes them (+W), and Pixel Spacing as it prints it (+P). */
static int ct_reference(int16_t *px, double spacing[2])
{
    char dir[1024], path[1200], line[512];
    snprintf(dir, sizeof dir, "%s/dump", work);
    mkdir(dir, 0755);
    if (run("'%s/dcmdump' -q +W '%s' '%s' >/dev/null", bin, dir, ct_small))
        return -1;
    snprintf(path, sizeof path, "%s/%s.0.raw", dir, strrchr(ct_small, '/') + 1);
    size_t len;
    void *raw = io_read_file(path, &len);
    if (!raw || len != CT_N * CT_N * 2) {
        free(raw);
        return -1;
    }
    memcpy(px, raw, len); /* little endian, as the test hosts are */
    free(raw);
    snprintf(path, sizeof path, "'%s/dcmdump' -q +P PixelSpacing '%s'", bin, ct_small);
    FILE *p = popen(path, "r");
    int ok = p && fgets(line, sizeof line, p) &&
             sscanf(strchr(line, '[') ? strchr(line, '[') : line, "[%lf\\%lf]", &spacing[0],
                    &spacing[1]) == 2;
    if (p)
        pclose(p);
    return ok ? 0 : -1;
}

/* Axial slices: +i left, +j posterior, stacked superior. In LSA, y is the stack, z the rows
 * reversed, so voxel (x, y, z) is stored pixel (row 127 - z, column x) of any slice. */
static void test_ct_series(void)
{
    static int16_t px[CT_N * CT_N];
    double spacing[2];
    if (ct_reference(px, spacing) < 0) {
        fprintf(stderr, "dcmdump did not give the reference pixels and spacing\n");
        io_failures++;
        return;
    }
    make_ct_series("ct");
    char dir[1024], file[1100];
    snprintf(dir, sizeof dir, "%s/ct", work);
    snprintf(file, sizeof file, "%s/ct/f2.dcm", work);
    const char *inputs[2] = {dir, file};
    for (int in = 0; in < 2; in++) {
        vl_raw_volume v;
        vl_err err = {{0}};
        if (load(inputs[in], &v, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            io_failures++;
            continue;
        }
        CHECK(v.dims[0] == CT_N && v.dims[1] == CT_SLICES && v.dims[2] == CT_N);
        CHECK(v.type == VL_S16 && v.orient.known && !strcmp(v.orient.stored, "LPS"));
        CHECK(v.spacing[0] == spacing[1] && v.spacing[2] == spacing[0]);
        /* Positions are written with 6 decimals: the step to a micrometre. */
        CHECK(fabs(v.spacing[1] - ct_step_mm) < 1e-6);
        int bad = 0;
        for (uint32_t z = 0; z < CT_N && v.dims[0] == CT_N; z++)
            for (uint32_t y = 0; y < CT_SLICES; y++)
                for (uint32_t x = 0; x < CT_N; x++) {
                    double want = px[(CT_N - 1 - z) * CT_N + x] - 1024.0; /* Rescale Intercept */
                    size_t i = ((size_t)z * CT_SLICES + y) * CT_N + x;
                    bad += vl_raw_volume_value(&v, i) != want;
                }
        if (bad) {
            fprintf(stderr, "%s: %d voxels differ from dcmdump's pixels\n", inputs[in], bad);
            io_failures++;
        }
        /* The lowest slice (z = -75.7) is voxel y = 0: its corner is the origin. */
        CHECK(fabs(v.orient.origin_lps_mm[2] + 75.699997) < 1e-6);
        vl_raw_volume_free(&v);
    }
}

/* The same series with one slice in each other transfer syntax DCMTK's tools write
 * (RLE Lossless, Explicit VR Big Endian, Implicit VR Little Endian): the same volume. */
static void test_transfer_syntaxes(void)
{
    make_ct_series("mixed-syntax"); /* "ct" is test_ct_series's */
    char a[1024], b[1024];
    snprintf(a, sizeof a, "%s/ct", work);
    snprintf(b, sizeof b, "%s/mixed-syntax", work);
    static const char *const tools[][2] = {{"dcmcrle", ""}, {"dcmconv", "+tb"}, {"dcmconv", "+ti"}};
    for (int i = 0; i < 3; i++)
        run("'%s/%s' %s '%s/f%d.dcm' '%s/t.dcm' && mv '%s/t.dcm' '%s/f%d.dcm'", bin, tools[i][0],
            tools[i][1], b, i, b, b, b, i);
    vl_raw_volume va, vb;
    vl_err err = {{0}};
    if (load(a, &va, &err) < 0 || load(b, &vb, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        return;
    }
    CHECK(!memcmp(va.dims, vb.dims, sizeof va.dims) && va.type == vb.type);
    CHECK(!memcmp(va.data, vb.data, (size_t)va.dims[0] * va.dims[1] * va.dims[2] * 2));
    vl_raw_volume_free(&va);
    vl_raw_volume_free(&vb);
}

/* The bundled head as 93 DICOM slices written by dump2dcm, the top of the head first:
 * Image Position z = -1.5 k for quarter.(k+1), 12 bits stored, unsigned. */
static void test_head_series(void)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/head", work);
    run("rm -rf '%s' && mkdir -p '%s'", dir, dir);
    static uint16_t head[64 * 64 * 93];
    for (int k = 0; k < 93; k++) {
        char path[1200], slice[1200];
        snprintf(slice, sizeof slice, "%s/quarter.%d", headsq, k + 1);
        size_t len;
        void *raw = io_read_file(slice, &len);
        if (!raw || len != 8192) {
            free(raw);
            return;
        }
        memcpy(head + (size_t)k * 4096, raw, len);
        free(raw);
        snprintf(path, sizeof path, "%s/h%02d.dump", dir, k);
        FILE *f = fopen(path, "w");
        if (!f)
            return;
        fprintf(f,
                "(0002,0001) OB 00\\01\n(0002,0002) UI =CTImageStorage\n"
                "(0002,0003) UI [1.2.826.0.1.3680043.2.1143.7.%d]\n"
                "(0002,0010) UI =LittleEndianExplicit\n(0008,0016) UI =CTImageStorage\n"
                "(0008,0018) UI [1.2.826.0.1.3680043.2.1143.7.%d]\n(0008,0060) CS [CT]\n"
                "(0018,0050) DS [9]\n(0020,000d) UI [1.2.826.0.1.3680043.2.1143.7]\n"
                "(0020,000e) UI [1.2.826.0.1.3680043.2.1143.7.1]\n(0020,0013) IS [%d]\n"
                "(0020,0032) DS [0\\0\\%.1f]\n(0020,0037) DS [1\\0\\0\\0\\1\\0]\n"
                "(0028,0002) US 1\n(0028,0004) CS [MONOCHROME2]\n(0028,0010) US 64\n"
                "(0028,0011) US 64\n(0028,0030) DS [3.2\\3.2]\n(0028,0100) US 16\n"
                "(0028,0101) US 12\n(0028,0102) US 11\n(0028,0103) US 0\n"
                "(7fe0,0010) OW =%s\n",
                100 + k, 100 + k, k + 1, -1.5 * k, slice);
        fclose(f);
        if (run("'%s/dump2dcm' -q '%s' '%s/h%02d.dcm' && rm '%s'", bin, path, dir, k, path))
            return;
    }
    vl_raw_volume v;
    vl_err err = {{0}};
    if (load(dir, &v, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        return;
    }
    CHECK(v.dims[0] == 64 && v.dims[1] == 93 && v.dims[2] == 64 && v.type == VL_U16);
    CHECK(v.spacing[0] == 3.2 && v.spacing[2] == 3.2 && fabs(v.spacing[1] - 1.5) < 1e-9);
    CHECK(v.data_min == 0 && v.data_max == 3926);
    /* y runs up from the chin (the last file) to the top (the first); z from the back. */
    int bad = 0;
    for (uint32_t z = 0; z < 64 && v.dims[1] == 93; z++)
        for (uint32_t y = 0; y < 93; y++)
            for (uint32_t x = 0; x < 64; x++)
                bad += vl_raw_volume_value(&v, ((size_t)z * 93 + y) * 64 + x) !=
                       head[(size_t)(92 - y) * 4096 + (63 - z) * 64 + x];
    if (bad) {
        fprintf(stderr, "head: %d voxels differ from quarter.1..93\n", bad);
        io_failures++;
    }
    vl_raw_volume_free(&v);
}

static void expect_refusal(const char *what, const char *path, const char *problem)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = load(path, &v, &err);
    io_expect_error(what, rc, &err, path, problem);
    if (rc >= 0)
        vl_raw_volume_free(&v);
}

static void test_refusals(void)
{
    char dir[1024], file[1200];
    snprintf(dir, sizeof dir, "%s/bad", work);

    make_ct_series("bad");
    run("rm '%s/f4.dcm'", dir); /* position k = 1: a gap between 0 and 2 */
    expect_refusal("gap", dir, "gap in the series: 5 mm between");

    make_ct_series("bad");
    run("cp '%s/f0.dcm' '%s/other.dcm' && '%s/dcmodify' -q -nb -gin -gse '%s/other.dcm'", dir, dir,
        bin, dir);
    expect_refusal("mixed", dir, "mixed series: 2 series in");
    /* One file names its series: the other series is left out. */
    snprintf(file, sizeof file, "%s/f1.dcm", dir);
    vl_raw_volume v;
    vl_err err = {{0}};
    CHECK(load(file, &v, &err) == 0 && v.dims[1] == CT_SLICES);
    vl_raw_volume_free(&v);

    make_ct_series("bad");
    run("cp '%s/f0.dcm' '%s/twin.dcm' && '%s/dcmodify' -q -nb -gin '%s/twin.dcm'", dir, dir, bin,
        dir);
    expect_refusal("duplicate", dir, "two slices at one position");

    make_ct_series("bad");
    run("for f in '%s'/*.dcm; do '%s/dcmodify' -q -nb "
        "-m '(0020,0037)=0.984808\\0.173648\\0\\-0.173648\\0.984808\\0' \"$f\"; done",
        dir, bin);
    expect_refusal("oblique", dir, "oblique volume");

    make_ct_series("bad");
    run("'%s/dcmodify' -q -nb -m '(0020,0032)=-150\\-179.035797\\-75.699997' '%s/f1.dcm'", bin,
        dir);
    expect_refusal("shear", dir, "not along the slice normal");

    /* Per-slice rescale: float32, each slice by its own intercept. */
    make_ct_series("bad");
    run("'%s/dcmodify' -q -nb -m '(0028,1052)=-1000' '%s/f1.dcm'", bin, dir); /* k = 0 */
    err.msg[0] = '\0';
    if (load(dir, &v, &err) == 0) {
        CHECK(v.type == VL_F32);
        /* voxel (0, 0, z) is in slice k = 0, (0, 1, z) in k = 1: 24 HU apart */
        CHECK(vl_raw_volume_value(&v, 0) - vl_raw_volume_value(&v, CT_N) == 24);
        vl_raw_volume_free(&v);
    } else {
        fprintf(stderr, "per-slice rescale: %s\n", err.msg);
        io_failures++;
    }

    /* JPEG is refused by name; a single slice file names it as the input. */
    make_ct_series("bad");
    run("'%s/dcmcjpeg' '%s/f3.dcm' '%s/j.dcm' && mv '%s/j.dcm' '%s/f3.dcm'", bin, dir, dir, dir,
        dir);
    expect_refusal("jpeg", dir, "is compressed; voxlum reads uncompressed and RLE");

    run("rm -rf '%s' && mkdir -p '%s' && echo text > '%s/readme.txt'", dir, dir, dir);
    expect_refusal("empty", dir, "no DICOM image files");
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: test_dicom DCMTK_BIN_DIR CT_SMALL.dcm HEADSQ_DIR WORKDIR\n");
        return 2;
    }
    bin = argv[1], ct_small = argv[2], headsq = argv[3], work = argv[4];
    mkdir(work, 0755);
    test_ct_series();
    test_transfer_syntaxes();
    test_head_series();
    test_refusals();
    if (io_failures) {
        fprintf(stderr, "test_dicom: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_dicom: all checks passed\n");
    return 0;
}
