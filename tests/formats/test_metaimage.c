/* MetaImage files of our own making for what ITK's writer does not produce by default:
 * big-endian and zlib data, HeaderSize, 2-D, no TransformMatrix, and every refusal.
 * Usage: test_metaimage WORKDIR */
#include <sys/stat.h>
#include <zlib.h>
#include "formats_test.h"

static const char *work;

/* header text + data bytes as one file in WORKDIR; returns its path in a static buffer. */
static const char *ft_put(const char *name, const char *header, const void *data, size_t len)
{
    static char path[1024];
    size_t hl = strlen(header);
    uint8_t *buf = malloc(hl + len + 1);
    memcpy(buf, header, hl);
    if (len)
        memcpy(buf + hl, data, len);
    snprintf(path, sizeof path, "%s/%s", work, name);
    io_write_file(path, buf, hl + len);
    free(buf);
    return path;
}

static int ft_load(const char *path, vl_raw_volume *v, vl_err *err)
{
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    return vl_volume_file_load(&sv, NULL, v, err);
}

static const char *ft_head_frame(const ft_stored *s, const char *extra, char *buf, size_t len)
{
    snprintf(
        buf, len,
        "ObjectType = Image\nNDims = 3\nDimSize = %u %u %u\nElementSpacing = %.17g %.17g %.17g\n"
        "TransformMatrix = %g %g %g %g %g %g %g %g %g\nOffset = %.17g %.17g %.17g\n"
        "ElementType = MET_SHORT\n%sElementDataFile = LOCAL\n",
        s->dims[0], s->dims[1], s->dims[2], s->spacing[0], s->spacing[1], s->spacing[2],
        s->step_lps[0][0] / s->spacing[0], s->step_lps[0][1] / s->spacing[0],
        s->step_lps[0][2] / s->spacing[0], s->step_lps[1][0] / s->spacing[1],
        s->step_lps[1][1] / s->spacing[1], s->step_lps[1][2] / s->spacing[1],
        s->step_lps[2][0] / s->spacing[2], s->step_lps[2][1] / s->spacing[2],
        s->step_lps[2][2] / s->spacing[2], s->origin_lps[0], s->origin_lps[1], s->origin_lps[2],
        extra);
    return buf;
}

static void ft_expect_lsa(const char *path, const char *layout)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    if (ft_load(path, &v, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        return;
    }
    /* The header holds %.17g: the frame comes back to double rounding. */
    ft_check_lsa(path, &v, layout, 1e-12);
    vl_raw_volume_free(&v);
}

/* Inline data: little-endian, big-endian, zlib with and without CompressedDataSize. */
static void test_inline(void)
{
    for (size_t l = 0; l < sizeof ft_layouts / sizeof ft_layouts[0]; l++) {
        static ft_stored s;
        char head[2048], name[64];
        ft_store(ft_layouts[l], &s);
        snprintf(name, sizeof name, "%s.mha", ft_layouts[l]);
        ft_expect_lsa(
            ft_put(name, ft_head_frame(&s, "BinaryDataByteOrderMSB = False\n", head, sizeof head),
                   s.data, sizeof s.data),
            ft_layouts[l]);
        uint8_t big[sizeof s.data];
        for (size_t i = 0; i < FT_NVOX; i++) {
            big[2 * i] = (uint8_t)((uint16_t)s.data[i] >> 8);
            big[2 * i + 1] = (uint8_t)s.data[i];
        }
        snprintf(name, sizeof name, "%s-msb.mha", ft_layouts[l]);
        ft_expect_lsa(ft_put(name,
                             ft_head_frame(&s, "ElementByteOrderMSB = True\n", head, sizeof head),
                             big, sizeof big),
                      ft_layouts[l]);
        uint8_t z[1024];
        uLongf zlen = sizeof z;
        compress2(z, &zlen, (const Bytef *)s.data, sizeof s.data, 9);
        char extra[128];
        snprintf(extra, sizeof extra, "CompressedData = True\nCompressedDataSize = %lu\n", zlen);
        snprintf(name, sizeof name, "%s-z.mha", ft_layouts[l]);
        ft_expect_lsa(ft_put(name, ft_head_frame(&s, extra, head, sizeof head), z, zlen),
                      ft_layouts[l]);
        snprintf(name, sizeof name, "%s-z2.mha", ft_layouts[l]);
        ft_expect_lsa(
            ft_put(name, ft_head_frame(&s, "CompressedData = True\n", head, sizeof head), z, zlen),
            ft_layouts[l]);
    }
}

/* A data file beside the header: HeaderSize bytes skipped, or -1 for "the data end it". */
static void test_detached(void)
{
    static ft_stored s;
    ft_store("LSA", &s);
    static const char *const skips[] = {"HeaderSize = 7\n", "HeaderSize = -1\n"};
    for (int k = 0; k < 2; k++) {
        char head[1024], raw[64], name[64];
        snprintf(raw, sizeof raw, "data%d.bin", k);
        ft_put(raw, "0123456", s.data, sizeof s.data);
        snprintf(head, sizeof head,
                 "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\n"
                 "%sElementDataFile = %s\n",
                 skips[k], raw);
        snprintf(name, sizeof name, "detached%d.mhd", k);
        vl_raw_volume v;
        vl_err err = {{0}};
        if (ft_load(ft_put(name, head, NULL, 0), &v, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            io_failures++;
            continue;
        }
        /* No TransformMatrix: the axes as stored, unit spacing. */
        CHECK(!v.orient.known && v.spacing[0] == 1 && v.spacing[2] == 1);
        CHECK(v.dims[0] == 5 && v.dims[1] == 4 && v.dims[2] == 3);
        CHECK(!memcmp(v.data, s.data, sizeof s.data));
        vl_raw_volume_free(&v);
    }
    /* 2-D: one slice, its 2 x 2 matrix embedded with z along S. */
    const uint8_t px[6] = {1, 2, 3, 4, 5, 6};
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = ft_load(ft_put("slice.mha",
                            "NDims = 2\nDimSize = 3 2\nElementSpacing = 0.5 0.25\n"
                            "TransformMatrix = 1 0 0 1\nElementType = MET_UCHAR\n"
                            "ElementDataFile = LOCAL\n",
                            px, sizeof px),
                     &v, &err);
    CHECK(rc == 0);
    if (rc == 0) {
        /* Axes L, P and (the one slice) S: y takes the slice axis, z the rows reversed
         * (posterior to anterior), so z = 0 holds the second row. */
        CHECK(v.dims[0] == 3 && v.dims[1] == 1 && v.dims[2] == 2);
        CHECK(!strcmp(v.orient.stored, "LPS"));
        CHECK(((uint8_t *)v.data)[0] == 4 && ((uint8_t *)v.data)[3] == 1);
        vl_raw_volume_free(&v);
    }
}

static void ft_refuse(const char *name, const char *text, size_t len, const char *problem)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    const char *path = ft_put(name, text, NULL, 0);
    (void)len;
    int rc = ft_load(path, &v, &err);
    io_expect_error(name, rc, &err, name, problem);
    if (rc >= 0)
        vl_raw_volume_free(&v);
}

static void test_refusals(void)
{
    static const struct {
        const char *name, *text, *problem;
    } cases[] = {
        {"nodims.mha", "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
         "missing required key 'DimSize'"},
        {"type.mha",
         "NDims = 3\nDimSize = 1 1 1\nElementType = MET_LONG_LONG\n"
         "ElementDataFile = LOCAL\n",
         "ElementType: 'MET_LONG_LONG' is not one voxlum renders"},
        {"rgb.mha", "NDims = 3\nDimSize = 1 1 1\nElementNumberOfChannels = 3\n",
         "renders one channel"},
        {"four.mha", "NDims = 4\n", "NDims: 4"},
        {"order.mha", "DimSize = 1 1 1\n", ":1: DimSize: must come after NDims"},
        {"short.mha",
         "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
         "ElementDataFile = LOCAL\n123",
         "truncated: expected 8 bytes of data, found 3"},
        {"long.mha",
         "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\n"
         "ElementDataFile = LOCAL\n123",
         "expected 1 bytes of data, found 3"},
        {"list.mhd",
         "NDims = 3\nDimSize = 1 1 2\nElementType = MET_UCHAR\n"
         "ElementDataFile = LIST\na.raw\nb.raw\n",
         "lists and numbered data files are not read"},
        {"nodata.mha", "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\n",
         "no ElementDataFile line before the end"},
        {"zbad.mha",
         "NDims = 3\nDimSize = 4 1 1\nElementType = MET_UCHAR\nCompressedData = True\n"
         "ElementDataFile = LOCAL\nnot zlib",
         "corrupt compressed data"},
        {"oblique.mha",
         "NDims = 3\nDimSize = 1 1 1\nTransformMatrix = 1 0 0 0 0.9 0.1 0 0 1\n"
         "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n1",
         "oblique volume: axis 1"},
        {"spacing.mha", "NDims = 3\nElementSpacing = 1 0 1\n", "ElementSpacing: 0 on axis 1"},
        {"huge.mha",
         "NDims = 3\nDimSize = 16384 16384 16384\nElementType = MET_UCHAR\n"
         "ElementDataFile = LOCAL\n",
         "more than the"},
        {"missing.mhd",
         "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\n"
         "ElementDataFile = nowhere.raw\n",
         "nowhere.raw: cannot open"},
        {"text.mha", "NDims = 3\nDimSize = 1 1 1\nBinaryData = False\n", "text samples"},
        {"bool.mha", "NDims = 3\nCompressedData = Maybe\n", "'Maybe' is not True or False"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++)
        ft_refuse(cases[c].name, cases[c].text, strlen(cases[c].text), cases[c].problem);
    /* From memory, a data file is refused rather than opened. */
    vl_raw_volume v;
    vl_err err = {{0}};
    const char *text =
        "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nElementDataFile = x.raw\n";
    int rc = vl_metaimage_parse_buffer(text, strlen(text), "mem.mha", &v, &err);
    io_expect_error("memory", rc, &err, "mem.mha", "only LOCAL data are read from memory");
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_metaimage WORKDIR\n");
        return 2;
    }
    work = argv[1];
    mkdir(work, 0755);
    test_inline();
    test_detached();
    test_refusals();
    if (io_failures) {
        fprintf(stderr, "test_metaimage: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_metaimage: all checks passed\n");
    return 0;
}
