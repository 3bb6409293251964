/* A headerless raw file replayed a slice at a time: the same volume, range and map as the
 * whole file read at once, through an inbox far smaller than the volume, with no slice
 * lost to it; a file of the wrong size refused. */
#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "file_source.h"
#include "stream_test.h"
#include "vl_error.h"
#include "volume.h"

enum { W = 24, H = 10, D = 37, SKIP = 7, SLOTS = 4 };
static char dir[512];

/* Writes a raw file of type t (U8 or U16, big-endian) after SKIP bytes; extra bytes at the
 * end make it the wrong size. */
static void write_raw(const char *path, vl_sample_type t, int extra)
{
    FILE *f = fopen(path, "wb");
    for (int i = 0; i < SKIP + extra; i++)
        fputc(0x5a, f);
    for (uint32_t z = 0; z < D; z++)
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                /* a range that is not the type's whole, so the map depends on it */
                uint32_t v = 300 + x * 977u + y * 131u + z * 409u;
                if (t == VL_U8) {
                    fputc((int)(20 + v % 200), f);
                } else {
                    fputc((int)((v >> 8) & 0xff), f);
                    fputc((int)(v & 0xff), f);
                }
            }
    fclose(f);
}

static vl_scene_volume raw_volume(const char *path, vl_sample_type t)
{
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    sv.has_dims = sv.has_type = 1;
    sv.dims[0] = W;
    sv.dims[1] = H;
    sv.dims[2] = D;
    sv.type = t;
    sv.endian = VL_ENDIAN_BIG;
    sv.byte_skip = SKIP;
    return sv;
}

static void test_stream_equals_whole(vl_sample_type t)
{
    char path[600];
    snprintf(path, sizeof path, "%s/v%d.raw", dir, (int)t);
    write_raw(path, t, 0);
    vl_scene_volume sv = raw_volume(path, t);
    const double spacing[3] = {1, 1, 1};

    vl_err err = {{0}};
    vl_raw_volume raw;
    CHECK(vl_volume_file_load(&sv, NULL, &raw, &err) == 0, "whole load: %s", err.msg);
    vl_volume *whole = NULL;
    CHECK(vl_volume_create(&whole, raw.dims, spacing,
                           vl_value_map_for_range(t, raw.data_min, raw.data_max)) == 0,
          "volume");
    vl_volume_put_all(whole, raw.data, t);

    vl_file_source_config cfg;
    vl_file_source_config_defaults(&cfg); /* rate 0: every slice due at once */
    vl_file_source *fs = NULL;
    CHECK(vl_file_source_open_volume(&fs, &sv, &cfg, &err) == 0, "stream open: %s", err.msg);
    vl_file_source_info info = vl_file_source_get_info(fs);
    CHECK(info.data_min == raw.data_min && info.data_max == raw.data_max,
          "range %g..%g, whole %g..%g", info.data_min, info.data_max, raw.data_min, raw.data_max);
    CHECK(info.type == t && info.dims[2] == D, "info");

    vl_slice_inbox_config ic = {W, H, D, t, SLOTS};
    vl_slice_inbox *ib = NULL;
    CHECK(vl_slice_inbox_create(&ib, &ic) == 0, "inbox");
    vl_volume *streamed = NULL;
    CHECK(vl_volume_create(&streamed, info.dims, info.spacing,
                           vl_value_map_for_range(t, info.data_min, info.data_max)) == 0,
          "volume");
    int pumps = 0, n;
    while ((n = vl_file_source_pump(fs, ib, 1000u * (uint64_t)pumps)) != VL_ERR_NO_DATA &&
           pumps < 10 * D) {
        /* never more than the inbox has room for: the rest wait */
        CHECK(n >= 0 && n <= SLOTS, "pump %d offered %d", pumps, n);
        vl_slice_inbox_commit(ib, streamed);
        pumps++;
    }
    CHECK(n == VL_ERR_NO_DATA, "the source did not finish in %d pumps", pumps);
    CHECK(pumps >= D / SLOTS, "%d pumps for %d slices through %d slots", pumps, D, SLOTS);
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.dropped, 0, "dropped");
    CHECK_EQ_U64(c.committed, D, "committed");

    /* every padded voxel, through the one accessor for both widths */
    vl_voxels a = vl_volume_voxels(whole), b = vl_volume_voxels(streamed);
    CHECK((a.u8 != NULL) == (t == VL_U8) && (b.u8 != NULL) == (t == VL_U8), "width");
    size_t padded = a.stride_z * (D + 2), differ = 0;
    for (size_t i = 0; i < padded; i++)
        differ += vl_voxels_q16(&a, i) != vl_voxels_q16(&b, i);
    CHECK(differ == 0, "%zu voxels differ", differ);

    vl_slice_inbox_destroy(ib);
    vl_file_source_close(fs);
    vl_volume_destroy(streamed);
    vl_volume_destroy(whole);
    vl_raw_volume_free(&raw);
}

static void test_wrong_size(void)
{
    char path[600];
    snprintf(path, sizeof path, "%s/long.raw", dir);
    write_raw(path, VL_U16, 3);
    vl_scene_volume sv = raw_volume(path, VL_U16);
    vl_file_source_config cfg;
    vl_file_source_config_defaults(&cfg);
    vl_file_source *fs = NULL;
    vl_err err = {{0}};
    CHECK(vl_file_source_open_volume(&fs, &sv, &cfg, &err) == VL_ERR_FORMAT && !fs,
          "a file 3 bytes too long was taken");
    CHECK(strstr(err.msg, "long.raw") && strstr(err.msg, "bytes"), "message: %s", err.msg);
}

int main(void)
{
    const char *tmp = getenv("VL_TEST_TMP") ? getenv("VL_TEST_TMP") : "/tmp";
    snprintf(dir, sizeof dir, "%s/file-stream-%d", tmp, (int)getpid());
    mkdir(tmp, 0755);
    if (mkdir(dir, 0755) && errno != EEXIST) {
        fprintf(stderr, "cannot make %s\n", dir);
        return 1;
    }
    test_stream_equals_whole(VL_U16);
    test_stream_equals_whole(VL_U8);
    test_wrong_size();
    return vl_test_finish("test_file_stream");
}
