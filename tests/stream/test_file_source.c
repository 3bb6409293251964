/* The file source: series and replay, pacing, looping, bad files counted, NRRD round trip. */
#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "capture_out.h"
#include "file_source.h"
#include "stream_test.h"
#include "vl_error.h"

enum { W = 24, H = 10, D = 5 };
static char dir[512];

static uint16_t value(uint32_t x, uint32_t y, uint32_t z)
{
    return (uint16_t)(x * 977u + y * 131u + z * 4099u);
}

/* Writes slices first..first+D-1 as big-endian uint16 files dir/s%03d.raw. */
static void write_series(int first)
{
    for (uint32_t z = 0; z < D; z++) {
        char path[600];
        snprintf(path, sizeof path, "%s/s%03d.raw", dir, first + (int)z);
        FILE *f = fopen(path, "wb");
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                uint16_t v = value(x, y, z);
                fputc(v >> 8, f);
                fputc(v & 0xff, f);
            }
        fclose(f);
    }
}

static vl_file_source *open_series(double rate, int loop)
{
    char pattern[600];
    snprintf(pattern, sizeof pattern, "%s/s%%03d.raw", dir);
    vl_file_source_config cfg = {rate, loop};
    uint32_t xy[2] = {W, H};
    vl_file_source *fs = NULL;
    vl_err err;
    int rc = vl_file_source_open_series(&fs, pattern, 1, D, xy, VL_U16, VL_ENDIAN_BIG, NULL, &cfg,
                                        &err);
    CHECK(rc == 0, "open series: %s", err.msg);
    return fs;
}

static void setup(vl_volume **v, vl_slice_inbox **ib)
{
    uint32_t dims[3] = {W, H, D};
    double sp[3] = {1, 1, 1};
    vl_slice_inbox_config c = {W, H, D, VL_U16, 0};
    CHECK(vl_volume_create(v, dims, sp, vl_value_map_for_type(VL_U16)) == 0, "volume");
    CHECK(vl_slice_inbox_create(ib, &c) == 0, "inbox");
}

static void test_series_whole(void)
{
    vl_volume *v;
    vl_slice_inbox *ib;
    setup(&v, &ib);
    vl_file_source *fs = open_series(0, 0);
    CHECK(vl_file_source_pump(fs, ib, 1000) == D, "rate 0: every slice on the first pump");
    CHECK(vl_file_source_pump(fs, ib, 2000) == VL_ERR_NO_DATA, "then done");
    CHECK(vl_slice_inbox_commit(ib, v) == D, "all committed");
    static uint16_t out[W * H * D];
    vl_capture_read_back(v, VL_U16, out);
    int bad = 0;
    for (uint32_t z = 0; z < D; z++)
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++)
                bad += out[(z * H + y) * W + x] != value(x, y, z);
    CHECK(bad == 0, "%d samples differ from the files (byte order?)", bad);

    /* the NRRD the capture command writes reads back as the same volume */
    char nhdr[600];
    snprintf(nhdr, sizeof nhdr, "%s/out.nhdr", dir);
    uint32_t dims[3] = {W, H, D};
    double sp[3] = {1, 2, 3};
    vl_err err;
    CHECK(vl_capture_write_nrrd(nhdr, dims, sp, VL_U16, out, &err) == 0, "write: %s", err.msg);
    vl_raw_volume rv;
    CHECK(vl_nrrd_load(nhdr, &rv, &err) == 0, "load back: %s", err.msg);
    CHECK(rv.type == VL_U16 && rv.dims[0] == W && rv.dims[1] == H && rv.dims[2] == D, "header");
    CHECK(rv.spacing[2] == 3, "spacing %g", rv.spacing[2]);
    CHECK(rv.data && memcmp(rv.data, out, sizeof out) == 0, "samples round trip");
    vl_raw_volume_free(&rv);
    vl_file_source_close(fs);
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

static void test_pacing_and_loop(void)
{
    vl_volume *v;
    vl_slice_inbox *ib;
    setup(&v, &ib);
    vl_file_source *fs = open_series(10, 0); /* one slice every 100 ms */
    uint64_t t0 = 5000000;
    CHECK(vl_file_source_pump(fs, ib, t0) == 1, "first slice at once");
    CHECK_EQ_U64(vl_file_source_wait_us(fs, t0), 100000, "next due in 100 ms");
    CHECK(vl_file_source_pump(fs, ib, t0 + 99999) == 0, "not before it is due");
    CHECK(vl_file_source_pump(fs, ib, t0 + 100000) == 1, "second at 100 ms");
    CHECK(vl_file_source_pump(fs, ib, t0 + 10000000) == D - 2, "the rest, late, at once");
    CHECK(vl_file_source_pump(fs, ib, t0 + 20000000) == VL_ERR_NO_DATA, "once: done");
    CHECK_EQ_U64(vl_file_source_wait_us(fs, t0), UINT64_MAX, "nothing more to wait for");
    vl_file_source_close(fs);

    fs = open_series(10, 1);
    CHECK(vl_file_source_pump(fs, ib, t0) == 1, "loop: first");
    vl_slice_inbox_commit(ib, v);
    CHECK(vl_file_source_pump(fs, ib, t0 + 1000000) == 10, "loop: ten more in a second");
    vl_slice_inbox_commit(ib, v);
    CHECK_EQ_U64(vl_volume_slice_generation(v, 0), 4, "z 0: once, then loop seq 0, 5, 10");
    CHECK_EQ_U64(vl_volume_slice_generation(v, 1), 3, "z 1: once, then loop seq 1, 6");
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.dropped, 0, "no drops across loops (seq runs on)");
    CHECK_EQ_U64(c.committed, D + 11, "committed");
    vl_file_source_close(fs);
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

static void test_bad_files_counted(void)
{
    vl_volume *v;
    vl_slice_inbox *ib;
    setup(&v, &ib);
    char path[600];
    snprintf(path, sizeof path, "%s/s003.raw", dir);
    unlink(path);
    snprintf(path, sizeof path, "%s/s004.raw", dir);
    FILE *f = fopen(path, "wb");
    fputs("short", f);
    fclose(f);
    vl_file_source *fs = open_series(0, 0);
    CHECK(vl_file_source_pump(fs, ib, 0) == D, "every slice offered");
    CHECK(strstr(vl_file_source_last_error(fs), "s004.raw: shorter") != NULL, "message: %s",
          vl_file_source_last_error(fs));
    vl_slice_inbox_commit(ib, v);
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.dropped_by[VL_DROP_SIZE], 2, "missing and short file dropped as wrong size");
    CHECK_EQ_U64(c.committed, D - 2, "the others committed");
    CHECK_EQ_U64(vl_volume_slice_generation(v, 2), 0, "z 2 (s003) never written");
    vl_file_source_close(fs);

    vl_err err;
    vl_file_source_config loop0 = {0, 1};
    uint32_t xy[2] = {W, H};
    CHECK(vl_file_source_open_series(&fs, "x%d", 0, D, xy, VL_U8, VL_ENDIAN_LITTLE, NULL, &loop0,
                                     &err) == VL_ERR_ARG,
          "looping needs a rate");
    vl_file_source_config once = {0, 0};
    CHECK(vl_file_source_open_series(&fs, "x%s", 0, D, xy, VL_U8, VL_ENDIAN_LITTLE, NULL, &once,
                                     &err) == VL_ERR_ARG,
          "pattern with %%s refused");
    CHECK(vl_file_source_open_series(&fs, "x%d%d", 0, D, xy, VL_U8, VL_ENDIAN_LITTLE, NULL, &once,
                                     &err) == VL_ERR_ARG,
          "two conversions refused");
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

int main(void)
{
    const char *tmp = getenv("VL_TEST_TMP") ? getenv("VL_TEST_TMP") : "/tmp";
    snprintf(dir, sizeof dir, "%s/file-source-%d", tmp, (int)getpid());
    mkdir(tmp, 0755);
    if (mkdir(dir, 0755) && errno != EEXIST) {
        fprintf(stderr, "cannot make %s\n", dir);
        return 1;
    }
    write_series(1);
    test_series_whole();
    test_pacing_and_loop();
    test_bad_files_counted();
    return vl_test_finish("test_file_source");
}
