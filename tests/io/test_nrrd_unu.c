/* NRRD files written by Teem's unu, in every type, encoding (raw, gzip, ascii), byte order
 * and header kind,
 * must load to exactly the values written. Usage: test_nrrd_unu UNU WORKDIR */
#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <sys/stat.h>
#include "io_test.h"
#include "vl_error.h"

#define NX 5
#define NY 4
#define NZ 3
#define NVOX (NX * NY * NZ)

static const char *unu;
static const char *work;

/* unu's name for each type, and a tag for file names. */
static const struct {
    const char *unu_name, *tag;
    vl_sample_type type;
} types[] = {
    {"uchar", "uchar", VL_U8},  {"signed char", "char", VL_S8}, {"ushort", "ushort", VL_U16},
    {"short", "short", VL_S16}, {"uint", "uint", VL_U32},       {"int", "int", VL_S32},
    {"float", "float", VL_F32}, {"double", "double", VL_F64},
};

static const char *host_endian(void)
{
    const uint16_t probe = 1;
    return *(const uint8_t *)&probe ? "little" : "big";
}

/* unu's progress chatter goes to a log next to the files; a failure points at it. */
static int run(const char *cmd)
{
    char full[4096];
    snprintf(full, sizeof full, "(%s) >> '%s/unu.log' 2>&1", cmd, work);
    int rc = system(full);
    if (rc != 0) {
        fprintf(stderr, "command failed (%d, see %s/unu.log): %s\n", rc, work, cmd);
        io_failures++;
    }
    return rc;
}

/* Values spread over the whole range of the type, extremes included, in host order. */
static void fill(vl_sample_type t, void *buf)
{
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (int i = 0; i < NVOX; i++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        uint64_t r = x >> 11;
        int edge = i < 2;
        switch (t) {
        case VL_U8:
            ((uint8_t *)buf)[i] = edge ? (uint8_t)(i ? 255 : 0) : (uint8_t)r;
            break;
        case VL_S8:
            ((int8_t *)buf)[i] = edge ? (int8_t)(i ? 127 : -128) : (int8_t)(uint8_t)r;
            break;
        case VL_U16:
            ((uint16_t *)buf)[i] = edge ? (uint16_t)(i ? 65535 : 0) : (uint16_t)r;
            break;
        case VL_S16:
            ((int16_t *)buf)[i] = edge ? (int16_t)(i ? 32767 : -32768) : (int16_t)(uint16_t)r;
            break;
        case VL_U32:
            ((uint32_t *)buf)[i] = edge ? (i ? UINT32_MAX : 0) : (uint32_t)r;
            break;
        case VL_S32:
            ((int32_t *)buf)[i] = edge ? (i ? INT32_MAX : INT32_MIN) : (int32_t)(uint32_t)r;
            break;
        case VL_F32:
            ((float *)buf)[i] = edge ? (i ? 3.0e38f : -1.5e-38f)
                                     : (float)ldexp((double)(r & 0xffffff) - 8388608.0,
                                                    (int)(r % 40) - 20);
            break;
        case VL_F64:
            ((double *)buf)[i] = edge ? (i ? 1.0e300 : -4.9e-324)
                                      : ldexp((double)(r & 0xfffffffffffffull) - 2251799813685248.0,
                                              (int)(r % 200) - 100);
            break;
        default:
            break;
        }
    }
}

static void check_range(const vl_raw_volume *v, size_t n, const char *what)
{
    double lo = vl_raw_volume_value(v, 0), hi = lo;
    for (size_t i = 1; i < n; i++) {
        double x = vl_raw_volume_value(v, i);
        lo = x < lo ? x : lo;
        hi = x > hi ? x : hi;
    }
    if (v->data_min != lo || v->data_max != hi) {
        fprintf(stderr, "%s: range %g..%g, expected %g..%g\n", what, v->data_min, v->data_max, lo,
                hi);
        io_failures++;
    }
}

/* Same values within a relative tolerance: unu prints ascii floats with 8 digits, one short
 * of what a float needs to round-trip, so those files cannot be compared bit for bit. */
static int close_values(const vl_raw_volume *v, const float *ref, size_t n, double rel)
{
    for (size_t i = 0; i < n; i++)
        if (fabs(vl_raw_volume_value(v, i) - ref[i]) > rel * fabs(ref[i]))
            return 0;
    return 1;
}

/* Loads path and compares with the reference samples (exactly when rel is 0), dims, spacing. */
static void check_load_tol(const char *path, vl_sample_type t, const void *ref,
                           const uint32_t dims[3], const double sp[3], double rel)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = vl_nrrd_load(path, &v, &err);
    if (rc < 0) {
        fprintf(stderr, "%s: load failed: %s\n", path, err.msg);
        io_failures++;
        return;
    }
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    int ok = v.type == t && !memcmp(v.dims, dims, sizeof v.dims);
    if (rel > 0)
        ok = ok && t == VL_F32 && close_values(&v, ref, n, rel);
    else
        ok = ok && !memcmp(v.data, ref, n * vl_type_size(t));
    for (int a = 0; a < 3; a++)
        ok = ok && fabs(v.spacing[a] - sp[a]) < 1e-12;
    if (!ok) {
        fprintf(stderr, "%s: loaded %ux%ux%u %s spacing %g %g %g differs from what was written\n",
                path, v.dims[0], v.dims[1], v.dims[2], vl_type_name(v.type), v.spacing[0],
                v.spacing[1], v.spacing[2]);
        io_failures++;
    }
    check_range(&v, n, path);
    vl_raw_volume_free(&v);
}

static void check_load(const char *path, vl_sample_type t, const void *ref, const uint32_t dims[3],
                       const double sp[3])
{
    check_load_tol(path, t, ref, dims, sp, 0);
}

/* The header must really be what the case claims, or the test proves nothing. */
static void check_header(const char *path, const char *enc, const char *endian, int detached,
                         size_t tsize)
{
    size_t len;
    char *text = io_read_file(path, &len), want[64];
    if (!text)
        return;
    text[len - 1] = '\0';
    for (size_t i = 0; i < len; i++) /* unu writes some values in capitals */
        text[i] = (char)tolower((unsigned char)text[i]);
    snprintf(want, sizeof want, "encoding: %s", enc);
    CHECK(strstr(text, want) != NULL);
    snprintf(want, sizeof want, "endian: %s", endian);
    CHECK(tsize == 1 || !strcmp(enc, "ascii") || strstr(text, want) != NULL);
    CHECK(!detached == !strstr(text, "data file:"));
    free(text);
}

static int test_type(int ti)
{
    static const double sp[3] = {0.5, 1.25, 2};
    static const uint32_t dims[3] = {NX, NY, NZ};
    char cmd[2048], path[1024];
    double ref[NVOX];
    const char *tn = types[ti].tag;
    fill(types[ti].type, ref);
    snprintf(path, sizeof path, "%s/%s.raw", work, tn);
    io_write_file(path, ref, NVOX * vl_type_size(types[ti].type));
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' make -i %s.raw -t '%s' -s %d %d %d -sp 0.5 1.25 2 "
             "-en %s -o %s_base.nrrd",
             work, unu, tn, types[ti].unu_name, NX, NY, NZ, host_endian(), tn);
    if (run(cmd))
        return -1;
    static const char *encs[] = {"raw", "gzip", "ascii"}, *ends[] = {"little", "big"},
                      *exts[] = {"nrrd", "nhdr"};
    int cases = 0;
    for (int e = 0; e < 3; e++)
        for (int b = 0; b < 2; b++)
            for (int d = 0; d < 2; d++) {
                /* unu swaps the samples before printing ascii "big-endian" data, so such
                 * files hold other values; ascii has no byte order anyway. */
                int ascii = e == 2;
                if (ascii && b == 1)
                    continue;
                snprintf(cmd, sizeof cmd,
                         "cd '%s' && '%s' save -f nrrd -e %s -en %s -i %s_base.nrrd "
                         "-o %s_%s_%s.%s",
                         work, unu, encs[e], ends[b], tn, tn, encs[e], ends[b], exts[d]);
                if (run(cmd))
                    continue;
                snprintf(path, sizeof path, "%s/%s_%s_%s.%s", work, tn, encs[e], ends[b], exts[d]);
                check_header(path, encs[e], ends[b], d, vl_type_size(types[ti].type));
                double rel = ascii && types[ti].type == VL_F32 ? 2e-7 : 0;
                check_load_tol(path, types[ti].type, ref, dims, sp, rel);
                cases++;
            }
    return cases;
}

static int16_t be16(int16_t v)
{
    uint16_t u = (uint16_t)v;
    return (int16_t)(uint16_t)((u >> 8) | (u << 8));
}

static int test_2d(void)
{
    char cmd[2048], path[1024];
    uint16_t ref[6 * 5];
    for (int i = 0; i < 30; i++)
        ref[i] = (uint16_t)(i * 2000 + 7);
    snprintf(path, sizeof path, "%s/slice2d.raw", work);
    io_write_file(path, ref, sizeof ref);
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' make -i slice2d.raw -t ushort -s 6 5 -sp 0.5 0.25 "
             "-en %s -o slice2d.nrrd",
             work, unu, host_endian());
    if (run(cmd))
        return 0;
    snprintf(path, sizeof path, "%s/slice2d.nrrd", work);
    check_load(path, VL_U16, ref, (const uint32_t[3]){6, 5, 1}, (const double[3]){0.5, 0.25, 1});
    return 1;
}

/* Space directions and the fields that go with them; detached header, relative data file.
 * The directions are already left, superior, anterior, so the axes stay as stored
 * (reordering is tested in tests/formats). */
static int test_space_directions(void)
{
    char cmd[2048], path[1024];
    int16_t ref[NVOX];
    for (int i = 0; i < NVOX; i++)
        ref[i] = (int16_t)(i * 1000 - 30000);
    snprintf(path, sizeof path, "%s/dirs.raw", work);
    io_write_file(path, ref, sizeof ref);
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' make -h -i dirs.raw -t short -s %d %d %d -spc LPS "
             "-dirs '(0.5,0,0) (0,0,1.25) (0,-2,0)' -orig '(1,2,3)' -k space space space "
             "-cn cell cell cell -l x y z -kv 'origin:=scanner' -en %s -o dirs.nhdr",
             work, unu, NX, NY, NZ, host_endian());
    if (run(cmd))
        return 0;
    snprintf(path, sizeof path, "%s/dirs.nhdr", work);
    check_load(path, VL_S16, ref, (const uint32_t[3]){NX, NY, NZ}, (const double[3]){0.5, 1.25, 2});
    return 1;
}

/* Byte skip, byte skip -1 and line skip, on big-endian data in a file of our own. */
static int test_skips(void)
{
    static const struct {
        const char *opts, *prefix;
        size_t prefix_len;
    } cases[] = {
        {"-bs 17", "seventeen bytes!!", 17},
        {"-bs -1", "any binary header of unknown length", 35},
        {"-ls 2 -bs 3", "line one\nline two\nabc", 21},
    };
    int16_t ref[NVOX], big[NVOX];
    for (int i = 0; i < NVOX; i++) {
        ref[i] = (int16_t)(i * 777 - 20000);
        big[i] = be16(ref[i]);
    }
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char cmd[2048], path[1024];
        snprintf(path, sizeof path, "%s/skip%zu.bin", work, c);
        FILE *f = fopen(path, "wb");
        if (!f)
            return -1;
        fwrite(cases[c].prefix, 1, cases[c].prefix_len, f);
        fwrite(big, 1, sizeof big, f);
        fclose(f);
        snprintf(cmd, sizeof cmd,
                 "cd '%s' && '%s' make -h -i skip%zu.bin -t short -s %d %d %d "
                 "%s -en big -o skip%zu.nhdr",
                 work, unu, c, NX, NY, NZ, cases[c].opts, c);
        if (run(cmd))
            continue;
        snprintf(path, sizeof path, "%s/skip%zu.nhdr", work, c);
        check_load(path, VL_S16, ref, (const uint32_t[3]){NX, NY, NZ}, (const double[3]){1, 1, 1});
    }
    return 3;
}

/* One slice per file: LIST and the printf pattern. */
static int test_multi_file(void)
{
    int16_t ref[NVOX];
    char cmd[2048], path[1024];
    for (int i = 0; i < NVOX; i++)
        ref[i] = (int16_t)(i * 321 - 9000);
    for (int z = 0; z < NZ; z++) {
        snprintf(path, sizeof path, "%s/part.%03d", work, z + 1);
        io_write_file(path, ref + z * NX * NY, NX * NY * sizeof ref[0]);
    }
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' make -h -i part.%%03d 1 %d 1 -t short -s %d %d %d "
             "-en %s -o pattern.nhdr && '%s' make -h -i part.001 part.002 part.003 -t short "
             "-s %d %d %d -en %s -o list.nhdr",
             work, unu, NZ, NX, NY, NZ, host_endian(), unu, NX, NY, NZ, host_endian());
    if (run(cmd))
        return 0;
    snprintf(path, sizeof path, "%s/pattern.nhdr", work);
    check_load(path, VL_S16, ref, (const uint32_t[3]){NX, NY, NZ}, (const double[3]){1, 1, 1});
    snprintf(path, sizeof path, "%s/list.nhdr", work);
    check_load(path, VL_S16, ref, (const uint32_t[3]){NX, NY, NZ}, (const double[3]){1, 1, 1});
    return 2;
}

int main(int argc, char **argv)
{
    if (argc != 3 || !argv[1][0]) {
        fprintf(stderr, "usage: test_nrrd_unu UNU WORKDIR (Teem's unu is required: install "
                        "teem-apps)\n");
        return 1;
    }
    unu = argv[1];
    work = argv[2];
    mkdir(work, 0755);
    int cases = 0;
    for (int t = 0; t < (int)(sizeof types / sizeof types[0]); t++)
        cases += test_type(t);
    cases += test_2d() + test_space_directions() + test_skips() + test_multi_file();
    printf("%d unu-written files checked\n", cases);
    CHECK(cases == 8 * (8 + 2) + 1 + 1 + 3 + 2);
    return io_report("test_nrrd_unu");
}
