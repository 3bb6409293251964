/* Bad NRRD input: each case must fail with a negative code and one line naming the file
 * and the problem. Usage: test_nrrd_bad WORKDIR */
#include <math.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include "io_test.h"
#include "vl_error.h"
#include "vl_volume.h"

static const char *work;

#define HEAD_U8 "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"

/* Header text, then `dlen` data bytes, parsed from memory as "case.nrrd". */
static int mem_case(const char *what, const char *header, const void *data, size_t dlen,
                    const char *problem)
{
    size_t hlen = strlen(header);
    uint8_t *buf = malloc(hlen + dlen + 1);
    memcpy(buf, header, hlen);
    if (dlen)
        memcpy(buf + hlen, data, dlen);
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = vl_nrrd_parse_buffer(buf, hlen + dlen, "case.nrrd", &v, &err);
    io_expect_error(what, rc, &err, "case.nrrd", problem);
    CHECK(v.data == NULL);
    if (rc >= 0)
        vl_raw_volume_free(&v);
    free(buf);
    return rc;
}

static int header_case(const char *what, const char *header, const char *problem)
{
    static const uint8_t zeros[64];
    return mem_case(what, header, zeros, sizeof zeros, problem);
}

/* Gzip-wrapped deflate of len bytes; returns the compressed size. */
static size_t gzip_bytes(const uint8_t *in, size_t len, uint8_t *out, size_t cap)
{
    z_stream zs = {0};
    deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    zs.next_in = (Bytef *)in;
    zs.avail_in = (uInt)len;
    zs.next_out = out;
    zs.avail_out = (uInt)cap;
    deflate(&zs, Z_FINISH);
    size_t n = cap - zs.avail_out;
    deflateEnd(&zs);
    return n;
}

static void test_data(void)
{
    uint8_t data[200], gz[400];
    for (int i = 0; i < 200; i++)
        data[i] = (uint8_t)(i * 7);
    mem_case("truncated raw", HEAD_U8 "\n", data, 10,
             "truncated: expected 64 bytes of data, found 10");
    mem_case("long raw", HEAD_U8 "\n", data, 70, "expected 64 bytes of data, found 70");
    mem_case("no data", HEAD_U8, NULL, 0, "truncated");
    size_t n = gzip_bytes(data, 64, gz, sizeof gz);
    const char *gzh = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n\n";
    CHECK(mem_case("truncated gzip", gzh, gz, n / 2, "truncated") == VL_ERR_FORMAT);
    mem_case("gzip without trailer", gzh, gz, n - 4, "truncated");
    n = gzip_bytes(data, 200, gz, sizeof gz);
    mem_case("gzip too long", gzh, gz, n, "longer than the 64 bytes");
    mem_case("gzip corrupt", gzh, "this is not gzip data at all, not at all", 40, "corrupt");
    uint8_t big[4096] = {0};
    n = gzip_bytes(big, sizeof big, gz, sizeof gz);
    mem_case("gzip bomb", gzh, gz, n, "longer than the 64 bytes");
    /* Headers claiming 2 GiB over a few bytes of data: refused before any large allocation
     * (raw: from the size; gzip: output memory grows only as data decompresses). */
    const char *huge_raw = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1024 1024 256\n"
                           "encoding: raw\n\n";
    mem_case("huge raw claim", huge_raw, data, 64, "expected 268435456 bytes of data, found 64");
    const char *huge_gz = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1024 1024 256\n"
                          "encoding: gzip\n\n";
    n = gzip_bytes(data, 200, gz, sizeof gz);
    mem_case("huge gzip claim", huge_gz, gz, n, "truncated: gzip data ends after 200 of 268435456");
    /* 2^31 voxels: within the voxel count, but not once the core pads them; refused on the
     * header, before any data is read, naming both sizes */
    const char *padded = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16384 16384 8\n"
                         "encoding: raw\n\n";
    mem_case("padded claim", padded, data, 64,
             "need 2685030440 with the renderer's padding, "
             "more than the 2147483648");
    float nan_data[8] = {1, 2, 3, NAN, 5, 6, 7, 8};
    mem_case("nan",
             "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\n"
             "encoding: raw\n\n",
             nan_data, sizeof nan_data, "voxel (1,1,0) is NaN");
    float inf_data[8] = {1, 2, 3, 4, 5, 6, 7, INFINITY};
    mem_case("inf",
             "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\n"
             "encoding: raw\n\n",
             inf_data, sizeof inf_data, "infinite");
    mem_case("line skip past end",
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\n"
             "encoding: raw\nline skip: 3\n\n",
             "one line\n", 9, "line skip 3");
    mem_case("byte skip past end",
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\n"
             "encoding: raw\nbyte skip: 100\n\n",
             data, 64, "byte skip 100 is past the end");
}

static void test_sizes(void)
{
    CHECK(header_case("size 0",
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 0 4\n"
                      "encoding: raw\n\n",
                      "case.nrrd:4: sizes: 0 is not a valid size") == VL_ERR_FORMAT);
    header_case("negative size",
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 -3 4\n"
                "encoding: raw\n\n",
                "sizes: -3 is not a valid size");
    CHECK(header_case("huge size",
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 100000 4 4\n"
                      "encoding: raw\n\n",
                      "sizes: 100000 exceeds") == VL_ERR_RANGE);
    header_case("overflowing size",
                "NRRD0004\ntype: uchar\ndimension: 3\n"
                "sizes: 4 184467440737095516170 4\nencoding: raw\n\n",
                "exceeds");
    CHECK(header_case("overflowing product",
                      "NRRD0004\ntype: double\ndimension: 3\n"
                      "sizes: 16384 16384 16384\nendian: little\nencoding: raw\n\n",
                      "4398046511104 voxels, more than") == VL_ERR_RANGE);
    header_case("size count", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4\nencoding: raw\n\n",
                "sizes: expected 3 values, found 2");
    header_case("size text",
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 four 4\n"
                "encoding: raw\n\n",
                "'four' is not a number");
    header_case("sizes before dimension",
                "NRRD0004\ntype: uchar\nsizes: 4 4 4\ndimension: 3\n"
                "encoding: raw\n\n",
                "sizes: must come after dimension");
}

static void test_fields(void)
{
    header_case("bad magic", "NRRX0004\ntype: uchar\n\n", "not a NRRD file");
    CHECK(header_case("new version", "NRRD0009\ntype: uchar\n\n", "unsupported NRRD version") ==
          VL_ERR_UNSUPPORTED);
    CHECK(mem_case("empty", "", NULL, 0, "empty") < 0);
    header_case("no colon", "NRRD0004\ntype: uchar\ndimension: 3\nsizes 4 4 4\n\n",
                "case.nrrd:4: expected 'field: value'");
    header_case("no value", "NRRD0004\ntype: uchar\ndimension:\n\n",
                "case.nrrd:3: dimension: no value");
    header_case("unknown field", "NRRD0004\ncolour: red\n\n",
                "case.nrrd:2: unknown field 'colour'");
    header_case("unknown type", "NRRD0004\ntype: quaternion\n\n",
                "type: unknown type 'quaternion'");
    CHECK(header_case("64-bit type", "NRRD0004\ntype: int64\n\n", "not supported") ==
          VL_ERR_UNSUPPORTED);
    CHECK(header_case("dimension 4", "NRRD0004\ntype: uchar\ndimension: 4\n\n",
                      "dimension: 4 is not supported") == VL_ERR_UNSUPPORTED);
    header_case("dimension 1", "NRRD0004\ntype: uchar\ndimension: 1\n\n",
                "dimension: 1 is not supported");
    header_case("dimension 0", "NRRD0004\ntype: uchar\ndimension: 0\n\n", "not a positive integer");
    header_case("no endian",
                "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 4 2\nencoding: raw\n\n",
                "missing field 'endian'");
    header_case("no type", "NRRD0004\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n",
                "missing required field 'type'");
    header_case("no encoding", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\n\n",
                "missing required field 'encoding'");
    CHECK(header_case("hex", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: hex\n\n",
                      "unsupported encoding 'hex'") == VL_ERR_UNSUPPORTED);
    const char *ascii = "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 1\nencoding: ascii\n\n";
    mem_case("ascii short", ascii, "1 2 3", 5, "truncated: expected 4 ascii values, found 3");
    mem_case("ascii long", ascii, "1 2 3 4 5\n", 10, "more than the 4 ascii values");
    mem_case("ascii range", ascii, "1 2 40000 4", 11, "ascii value 2 '40000' is not a int16");
    mem_case("ascii text", ascii, "1 2 x 4", 7, "ascii value 2 'x'");
    header_case("bzip2", "NRRD0004\ntype: uchar\nencoding: bzip2\n\n",
                "unsupported encoding 'bzip2'");
    header_case("bad encoding", "NRRD0004\ntype: uchar\nencoding: zip\n\n",
                "unknown encoding 'zip'");
    header_case("bad endian", "NRRD0004\nendian: middle\n\n", "endian: 'middle'");
    header_case("twice", "NRRD0004\ntype: uchar\ntype: uchar\n\n",
                "case.nrrd:3: type: given twice");
    header_case("data file from memory",
                "NRRD0004\ntype: uchar\ndimension: 3\ndata file: x.raw\n\n",
                "data file: not allowed");
    header_case("byte skip -1 gzip",
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\n"
                "encoding: gzip\nbyte skip: -1\n\n",
                "-1 is only valid with raw");
    header_case("byte skip -2", "NRRD0004\nbyte skip: -2\n\n", "byte skip: '-2'");
    header_case("spacing 0", "NRRD0004\ndimension: 3\nspacings: 1 0 1\n\n",
                "spacings: 0 on axis 1");
    header_case("spacing nan", "NRRD0004\ndimension: 3\nspacings: 1 1 nan\n\n", "spacings: nan");
}

static void test_directions(void)
{
    const char *head = "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nspace: RAS\n";
    char buf[512];
    snprintf(buf, sizeof buf, "%sspace directions: (1,1,0) (0,1,0) (0,0,1)\nencoding: raw\n\n",
             head);
    CHECK(header_case("oblique", buf, "space directions: axis 0 is not axis-aligned") ==
          VL_ERR_UNSUPPORTED);
    snprintf(buf, sizeof buf, "%sspace directions: (1,0,0) (0,0.9,0.1) (0,0,1)\nencoding: raw\n\n",
             head);
    header_case("oblique 1", buf, "axis 1 is not axis-aligned");
    snprintf(buf, sizeof buf, "%sspace directions: (1,0,0) (0,1) (0,0,1)\nencoding: raw\n\n", head);
    header_case("short vector", buf, "expected 3 components");
    snprintf(buf, sizeof buf, "%sspace directions: (1,0,0) none (0,0,1)\nencoding: raw\n\n", head);
    header_case("none axis", buf, "axis 1 is 'none'");
    snprintf(buf, sizeof buf, "%sspace directions: (1,0,0) (0,0,0) (0,0,1)\nencoding: raw\n\n",
             head);
    header_case("zero vector", buf, "axis 1 has zero length");
    snprintf(buf, sizeof buf, "%sspacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n\n",
             head);
    header_case("both", buf, "cannot be combined");
    header_case("directions first",
                "NRRD0004\ndimension: 3\nspace directions: (1,0,0) (0,1,0) "
                "(0,0,1)\n\n",
                "needs a space or space dimension line before it");
    header_case("unknown space", "NRRD0004\nspace: sideways\n\n", "unknown space 'sideways'");
    /* Rounding noise from a conversion is not a tilt. RAS axes towards L, A, S: reordered to
     * L, S, A (io/orient.c), so the spacings come out 0.5 3 2. */
    static const uint8_t data[64];
    vl_raw_volume v;
    vl_err err = {{0}};
    snprintf(buf, sizeof buf,
             "%sspace directions: (-0.5,1e-12,0) (0,2,0) (0,0,3)\nencoding: raw\n\n", head);
    size_t hl = strlen(buf);
    memcpy(buf + hl, data, sizeof data);
    int rc = vl_nrrd_parse_buffer(buf, hl + sizeof data, "ok.nrrd", &v, &err);
    CHECK(rc == 0 && fabs(v.spacing[0] - 0.5) < 1e-9 && v.spacing[1] == 3 && v.spacing[2] == 2);
    if (rc == 0)
        vl_raw_volume_free(&v);
}

/* Detached headers: the problem is in a data file, and the message says which. */
static int file_case(const char *what, const char *name, const char *header, const char *problem)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", work, name);
    io_write_file(path, header, strlen(header));
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = vl_nrrd_load(path, &v, &err);
    io_expect_error(what, rc, &err, name, problem);
    if (rc >= 0)
        vl_raw_volume_free(&v);
    return rc;
}

/* Data files live beside their header or below it, unless the caller allows anywhere. */
static void test_data_place(const uint8_t slice[16])
{
    char path[1024], header[2048], target[1024];
    snprintf(path, sizeof path, "%s/inner", work);
    mkdir(path, 0755);
    snprintf(path, sizeof path, "%s/inner/deeper", work);
    mkdir(path, 0755);
    snprintf(path, sizeof path, "%s/inner/deeper/below.raw", work);
    io_write_file(path, slice, 16);
    file_case("data below", "inner/below.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\n"
              "sizes: 4 4 1\nencoding: raw\ndata file: deeper/missing.raw\n",
              "missing.raw");
    CHECK(file_case("dot-dot", "inner/up.nhdr",
                    "NRRD0004\ntype: uchar\ndimension: 3\n"
                    "sizes: 4 4 1\nencoding: raw\ndata file: ../part.1\n",
                    "leaves the header's folder") == VL_ERR_ARG);
    snprintf(target, sizeof target, "%s/part.1", work);
    snprintf(header, sizeof header,
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 1\n"
             "encoding: raw\ndata file: %s\n",
             target);
    CHECK(file_case("absolute", "inner/abs.nhdr", header, "is an absolute path") == VL_ERR_ARG);
    snprintf(path, sizeof path, "%s/inner/link.raw", work);
    unlink(path);
    CHECK(symlink(target, path) == 0);
    CHECK(file_case("link out", "inner/link.nhdr",
                    "NRRD0004\ntype: uchar\ndimension: 3\n"
                    "sizes: 4 4 1\nencoding: raw\ndata file: link.raw\n",
                    "leaves the header's folder") == VL_ERR_ARG);
    /* allowed explicitly, the same absolute header reads */
    vl_raw_volume v;
    vl_err err = {{0}};
    snprintf(path, sizeof path, "%s/inner/abs.nhdr", work);
    CHECK(vl_nrrd_load_from(path, 1, &v, &err) == 0);
    vl_raw_volume_free(&v);
    /* a FIFO named as the data file is refused at once (the test would hang otherwise) */
    snprintf(path, sizeof path, "%s/inner/deeper/fifo.raw", work);
    unlink(path);
    CHECK(mkfifo(path, 0600) == 0);
    CHECK(file_case("fifo data", "inner/fifo.nhdr",
                    "NRRD0004\ntype: uchar\ndimension: 3\n"
                    "sizes: 4 4 1\nencoding: raw\ndata file: deeper/fifo.raw\n",
                    "is a FIFO (named pipe)") == VL_ERR_IO);
    const char *ok = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 1\nencoding: raw\n"
                     "data file: deeper/../deeper/below.raw\n";
    snprintf(path, sizeof path, "%s/inner/ok.nhdr", work);
    io_write_file(path, ok, strlen(ok));
    CHECK(vl_nrrd_load(path, &v, &err) == 0);
    vl_raw_volume_free(&v);
}

static void test_files(void)
{
    char path[1024];
    uint8_t slice[16] = {0};
    for (int z = 1; z <= 3; z += 2) {
        snprintf(path, sizeof path, "%s/part.%d", work, z);
        io_write_file(path, slice, sizeof slice);
    }
    snprintf(path, sizeof path, "%s/short.raw", work);
    io_write_file(path, slice, 10);
    CHECK(file_case("missing data file", "missing.nhdr",
                    "NRRD0004\ntype: uchar\ndimension: 3\n"
                    "sizes: 4 4 1\nencoding: raw\ndata file: nothere.raw\n",
                    "nothere.raw") == VL_ERR_IO);
    file_case("missing slice", "gap.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"
              "encoding: raw\ndata file: part.%d 1 3 1\n",
              "part.2");
    file_case("truncated data file", "short.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\n"
              "sizes: 4 4 1\nencoding: raw\ndata file: short.raw\n",
              "short.raw: truncated: expected 16 bytes of data, found 10");
    file_case("pattern count", "count.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"
              "encoding: raw\ndata file: part.%d 1 2 1\n",
              "2 files");
    file_case("list count", "list.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"
              "encoding: raw\ndata file: LIST\npart.1\npart.3\n",
              "2 files");
    file_case("pattern format", "fmt.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"
              "encoding: raw\ndata file: part.%s 1 3 1\n",
              "must hold one %d");
    file_case("pattern step", "step.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"
              "encoding: raw\ndata file: part.%d 1 3 -1\n",
              "step -1");
    test_data_place(slice);
    vl_raw_volume v;
    vl_err err = {{0}};
    snprintf(path, sizeof path, "%s/no-such-header.nhdr", work);
    io_expect_error("missing header", vl_nrrd_load(path, &v, &err), &err, "no-such-header.nhdr",
                    "cannot open");
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_nrrd_bad WORKDIR\n");
        return 1;
    }
    work = argv[1];
    mkdir(work, 0755);
    test_data();
    test_sizes();
    test_fields();
    test_directions();
    test_files();
    return io_report("test_nrrd_bad");
}
