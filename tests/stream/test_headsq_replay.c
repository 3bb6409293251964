/* headsq three ways: the 93 slice files as a series, the same data as one NRRD volume
 * replayed slice by slice, and that NRRD loaded at once must give the same volume, sample
 * for sample. (The NRRD is made here by concatenating the slice files, as the shared
 * headsq_64x64x93_uint16le.raw was made.) */
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "capture_out.h"
#include "file_source.h"
#include "stream_test.h"
#include "vl_error.h"

enum { W = 64, H = 64, D = 93 };
static uint16_t series_out[W * H * D], replay_out[W * H * D];

/* Pumps fs at a rate through the inbox, committing once per simulated 1/60 s frame. */
static void stream(vl_file_source *fs, uint16_t *out, const char *what)
{
    uint32_t dims[3] = {W, H, D};
    double sp[3] = {3.2, 3.2, 1.5};
    vl_volume *v = NULL;
    vl_slice_inbox *ib = NULL;
    vl_slice_inbox_config c = {W, H, D, VL_U16, 0};
    CHECK(vl_volume_create(&v, dims, sp, vl_value_map_for_type(VL_U16)) == 0, "volume");
    CHECK(vl_slice_inbox_create(&ib, &c) == 0, "inbox");
    uint64_t t = 0;
    int frames = 0;
    while (vl_file_source_pump(fs, ib, t) != VL_ERR_NO_DATA) {
        vl_slice_inbox_commit(ib, v);
        vl_slice_inbox_frame_shown(ib, t + 16667);
        t += 16667;
        frames++;
    }
    vl_slice_inbox_commit(ib, v);
    vl_slice_inbox_counters k = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(k.committed, D, what);
    CHECK_EQ_U64(k.dropped, 0, what);
    CHECK(k.latency_max_us <= 16667, "%s: a slice waited %llu us, more than one frame", what,
          (unsigned long long)k.latency_max_us);
    printf("%s: %d frames at 60 Hz for %d slices at 120 slices/s\n", what, frames, D);
    vl_capture_read_back(v, VL_U16, out);
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

/* Concatenates quarter.1..93 into dir/headsq.raw with a detached header dir/headsq.nhdr. */
static int make_whole(const char *slices, const char *dir, char *nhdr, size_t len)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/headsq.raw", dir);
    FILE *out = fopen(path, "wb");
    if (!out)
        return -1;
    static uint8_t buf[W * H * 2];
    for (int z = 1; z <= D; z++) {
        char in[1200];
        snprintf(in, sizeof in, "%s/quarter.%d", slices, z);
        FILE *f = fopen(in, "rb");
        size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
        if (f)
            fclose(f);
        if (n != sizeof buf || fwrite(buf, 1, n, out) != n) {
            fclose(out);
            return -1;
        }
    }
    fclose(out);
    snprintf(nhdr, len, "%s/headsq.nhdr", dir);
    FILE *h = fopen(nhdr, "w");
    if (!h)
        return -1;
    fprintf(h, "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 64 64 93\n"
               "spacings: 3.2 3.2 1.5\nendian: little\nencoding: raw\ndata file: headsq.raw\n");
    return fclose(h);
}

int main(void)
{
    const char *slices = getenv("VL_HEADSQ_SLICES_DIR");
    const char *tmp = getenv("VL_TEST_TMP") ? getenv("VL_TEST_TMP") : "/tmp";
    char pattern[700], first[700], nhdr[VL_PATH_MAX], dir[600];
    if (slices && strlen(slices) > 500)
        slices = NULL;
    snprintf(pattern, sizeof pattern, "%s/quarter.%%d", slices ? slices : "");
    snprintf(first, sizeof first, "%s/quarter.1", slices ? slices : "");
    struct stat st;
    if (!slices || stat(first, &st)) {
        fprintf(stderr, "test_headsq_replay: SKIPPED: no %s (VL_HEADSQ_SLICES_DIR)\n", first);
        return 77;
    }
    snprintf(dir, sizeof dir, "%.500s/headsq-%d", tmp, (int)getpid());
    mkdir(tmp, 0755);
    mkdir(dir, 0755);
    if (make_whole(slices, dir, nhdr, sizeof nhdr)) {
        fprintf(stderr, "test_headsq_replay: cannot make the whole volume in %s\n", dir);
        return 1;
    }
    vl_file_source_config cfg = {120, 0};
    uint32_t xy[2] = {W, H};
    double sp[3] = {3.2, 3.2, 1.5};
    vl_err err;
    vl_file_source *fs = NULL;
    CHECK(vl_file_source_open_series(&fs, pattern, 1, D, xy, VL_U16, VL_ENDIAN_LITTLE, sp, &cfg,
                                     &err) == 0,
          "series: %s", err.msg);
    if (fs) {
        stream(fs, series_out, "series quarter.1..93");
        vl_file_source_close(fs);
    }
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", nhdr);
    CHECK(vl_file_source_open_volume(&fs, &sv, &cfg, &err) == 0, "replay: %s", err.msg);
    if (fs) {
        vl_file_source_info info = vl_file_source_get_info(fs);
        CHECK(info.dims[2] == D && info.type == VL_U16, "replay dims/type");
        stream(fs, replay_out, "replay of the NRRD");
        vl_file_source_close(fs);
    }
    vl_raw_volume whole;
    CHECK(vl_nrrd_load(nhdr, &whole, &err) == 0, "whole: %s", err.msg);
    CHECK(memcmp(series_out, replay_out, sizeof series_out) == 0, "series == replay");
    CHECK(whole.data && memcmp(series_out, whole.data, sizeof series_out) == 0,
          "series == whole volume loaded at once");
    vl_raw_volume_free(&whole);
    return vl_test_finish("test_headsq_replay");
}
