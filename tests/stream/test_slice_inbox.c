/* The slice inbox: snapshot rule, drop counters, latency, and no torn slices under threads. */
#define _DEFAULT_SOURCE
#include <pthread.h>
#include <string.h>
#include <unistd.h>
#include "capture_out.h"
#include "slice_ring.h"
#include "stream_test.h"
#include "vl_error.h"

enum { W = 16, H = 8, D = 6 };

static vl_volume *make_volume(vl_sample_type t)
{
    uint32_t dims[3] = {W, H, D};
    double sp[3] = {1, 1, 1};
    vl_volume *v = NULL;
    CHECK(vl_volume_create(&v, dims, sp, vl_value_map_for_type(t)) == 0, "volume");
    return v;
}

static vl_slice_inbox *make_inbox(vl_sample_type t, uint32_t capacity)
{
    vl_slice_inbox_config c = {W, H, D, t, capacity};
    vl_slice_inbox *ib = NULL;
    CHECK(vl_slice_inbox_create(&ib, &c) == 0, "inbox");
    return ib;
}

/* Each frame sees the slices complete at its start, and nothing that came after. */
static void test_snapshot_rule(void)
{
    vl_volume *v = make_volume(VL_U8);
    vl_slice_inbox *ib = make_inbox(VL_U8, 0);
    uint8_t px[W * H];
    memset(px, 7, sizeof px);
    CHECK(vl_slice_inbox_put(ib, 2, 0, px, sizeof px, 100) == 0, "put");
    CHECK_EQ_U64(vl_volume_slice_generation(v, 2), 0, "not in the volume before a frame");
    CHECK(vl_slice_inbox_commit(ib, v) == 1, "one slice at frame start");
    CHECK_EQ_U64(vl_volume_slice_generation(v, 2), 1, "generation after the commit");
    /* arrives during the frame: waits for the next one */
    memset(px, 9, sizeof px);
    vl_slice_inbox_put(ib, 2, 1, px, sizeof px, 200);
    CHECK_EQ_U64(vl_volume_slice_generation(v, 2), 1, "unchanged during the frame");
    vl_slice_inbox_frame_shown(ib, 1100);
    CHECK(vl_slice_inbox_commit(ib, v) == 1, "next frame takes it");
    CHECK_EQ_U64(vl_volume_slice_generation(v, 2), 2, "generation bumped again");
    vl_slice_inbox_frame_shown(ib, 700);
    uint8_t out[W * H * D];
    vl_capture_read_back(v, VL_U8, out);
    CHECK(out[2 * W * H] == 9 && out[2 * W * H + W * H - 1] == 9, "newest slice stored");
    CHECK(out[0] == 0, "untouched slice still 0");

    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.latency_count, 2, "latencies measured");
    CHECK_EQ_U64(c.latency_min_us, 500, "latency of the second slice (700 - 200)");
    CHECK_EQ_U64(c.latency_max_us, 1000, "latency of the first slice (1100 - 100)");
    CHECK_EQ_U64(c.frames, 2, "frames that committed");
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

static void test_drop_counters(void)
{
    vl_volume *v = make_volume(VL_U16);
    vl_slice_inbox *ib = make_inbox(VL_U16, 3);
    uint16_t px[W * H] = {0};
    CHECK(vl_slice_inbox_put(ib, 0, 10, px, sizeof px, 0) == 0, "first");
    CHECK(vl_slice_inbox_put(ib, 1, 11, px, sizeof px, 0) == 0, "next");
    CHECK(vl_slice_inbox_put(ib, 4, 14, px, sizeof px, 0) == 0, "after a gap of 2");
    CHECK(vl_slice_inbox_put(ib, 5, 15, px, sizeof px, 0) == VL_ERR_NO_DATA, "inbox full");
    CHECK(vl_slice_inbox_put(ib, 1, 16, px, sizeof px - 2, 0) == VL_ERR_RANGE, "short slice");
    CHECK(vl_slice_inbox_put(ib, D, 17, px, sizeof px, 0) == VL_ERR_RANGE, "z past the end");
    vl_slice_inbox_note_drop(ib, VL_DROP_CORRUPT, 1);
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.dropped_by[VL_DROP_GAP], 2, "gap drops");
    CHECK_EQ_U64(c.dropped_by[VL_DROP_OVERFLOW], 1, "overflow drops");
    CHECK_EQ_U64(c.dropped_by[VL_DROP_SIZE], 1, "size drops");
    CHECK_EQ_U64(c.dropped_by[VL_DROP_Z], 1, "z drops");
    CHECK_EQ_U64(c.dropped_by[VL_DROP_CORRUPT], 1, "corrupt drops");
    CHECK_EQ_U64(c.dropped, 6, "total drops");
    CHECK_EQ_U64(c.received, 7, "received counts dropped ones too");
    CHECK(vl_slice_inbox_commit(ib, v) == 3, "three stored");
    c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.committed + c.dropped, c.received + 2, "nothing lost: received + gaps");
    /* after a resync, a lower seq is not a gap and not counted */
    vl_slice_inbox_resync(ib);
    CHECK(vl_slice_inbox_put(ib, 0, 0, px, sizeof px, 0) == 0, "restart at 0");
    c = vl_slice_inbox_get_counters(ib);
    CHECK_EQ_U64(c.dropped_by[VL_DROP_GAP], 2, "no new gap after resync");
    char line[512];
    vl_slice_inbox_format_counters(&c, line, sizeof line);
    CHECK(strstr(line, "dropped 6 (gap 2, size 1, z 1, overflow 1, corrupt 1)") != NULL, "%s",
          line);
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

/* A source thread writes slices whose every sample is the same value; the render thread
 * commits as fast as it can and checks each slice is uniform: a torn copy would mix two
 * values in one slice. */
typedef struct {
    vl_slice_inbox *ib;
    int n;
    volatile int done;
} feeder;

static void *feed(void *arg)
{
    feeder *f = arg;
    uint16_t px[W * H];
    for (int i = 0; i < f->n; i++) {
        for (int j = 0; j < W * H; j++)
            px[j] = (uint16_t)(i * 7 + 1);
        /* a full inbox drops (and counts) the slice: the render loop fell behind */
        vl_slice_inbox_put(f->ib, (uint32_t)(i % D), (uint64_t)i, px, sizeof px, vl_fw_now_us());
        if (i % 4 == 0)
            usleep(10); /* mostly keep up, so copies and commits overlap */
    }
    __atomic_store_n(&f->done, 1, __ATOMIC_RELEASE);
    return NULL;
}

static void test_threads_no_torn_slice(void)
{
    vl_volume *v = make_volume(VL_U16);
    vl_slice_inbox *ib = make_inbox(VL_U16, 64);
    feeder f = {ib, 8000, 0};
    pthread_t th;
    pthread_create(&th, NULL, feed, &f);
    static uint16_t out[W * H * D];
    int torn = 0, frames = 0;
    while (!__atomic_load_n(&f.done, __ATOMIC_ACQUIRE) || frames < 2) {
        vl_slice_inbox_commit(ib, v);
        vl_slice_inbox_frame_shown(ib, vl_fw_now_us());
        frames++;
        vl_capture_read_back(v, VL_U16, out);
        for (int z = 0; z < D; z++)
            for (int j = 1; j < W * H; j++)
                torn += out[z * W * H + j] != out[z * W * H];
    }
    pthread_join(th, NULL);
    vl_slice_inbox_commit(ib, v);
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    CHECK(torn == 0, "%d torn samples seen over %d frames", torn, frames);
    CHECK_EQ_U64(c.committed + c.dropped_by[VL_DROP_OVERFLOW], c.received,
                 "every slice committed or counted");
    printf("threads: %llu slices over %d frames, %llu overflow drops\n",
           (unsigned long long)c.committed, frames,
           (unsigned long long)c.dropped_by[VL_DROP_OVERFLOW]);
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
}

int main(void)
{
    test_snapshot_rule();
    test_drop_counters();
    test_threads_no_torn_slice();
    return vl_test_finish("test_slice_inbox");
}
