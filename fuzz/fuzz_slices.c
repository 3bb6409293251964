/* libFuzzer target: capture frames through the slice path, as the V4L2 source takes them
 * in marker mode (firmware/slice_marker.c, slice_ring.c): a frame is width x (height + 1)
 * pixels, row 0 the marker; a frame shorter than that is dropped as a wrong size, a bad
 * marker as corrupt, a frame without one is passed over, the rest offered to the inbox and committed into a volume.
 * Input: width, height (1..64 each), bytes per pixel (1 or 2), depth (1..32), then frames:
 * a flags byte, a 16-bit little-endian length and that many bytes. Flag bit 0 stamps a
 * valid marker over row 0 (z, seq and depth from the next bytes), bit 1 offers the frame
 * with a wrong byte count, bit 2 commits after it. Whatever they hold: a stamped marker
 * reads back as written, a frame of bytes reads as no marker, a bad one or a valid one
 * (never anything else), and every slice offered is committed or counted as dropped;
 * otherwise abort. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "slice_marker.h"
#include "slice_ring.h"
#include "volume.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

typedef struct {
    uint32_t width, height, bpp, depth;
    vl_slice_inbox *inbox;
    vl_volume *volume;
    uint64_t offered, last_seq;
    int have_seq;
} run;

static void check_counters(const run *r, int all_committed)
{
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(r->inbox);
    uint64_t sum = 0;
    for (int i = 0; i < VL_DROP_REASONS; i++)
        sum += c.dropped_by[i];
    if (sum != c.dropped || c.received != r->offered)
        abort();
    /* gap drops count slices never received; every received one is committed, dropped
     * or still waiting for the next commit */
    uint64_t accounted = c.committed + c.dropped - c.dropped_by[VL_DROP_GAP];
    if (accounted > c.received || (all_committed && accounted != c.received))
        abort();
}

/* One frame of len bytes: what handle_marker_frame does with a dequeued buffer. */
static void take_frame(run *r, uint8_t *frame, size_t len, int wrong_size)
{
    size_t row = (size_t)r->width * r->bpp, slice = row * r->height;
    if (len < row + slice) {
        r->offered++;
        vl_slice_inbox_note_drop(r->inbox, VL_DROP_SIZE, 1);
        return;
    }
    vl_slice_marker m;
    int rc = vl_marker_read(frame, r->width, r->bpp, vl_fnv1a32(frame + row, slice), &m);
    if (rc == VL_MARKER_NONE)
        return; /* not one of ours: counted by the source, not offered */
    r->offered++;
    if (rc == VL_MARKER_BAD) {
        vl_slice_inbox_note_drop(r->inbox, VL_DROP_CORRUPT, 1);
        return;
    }
    if (rc != 0)
        abort();
    if (r->have_seq && m.seq <= r->last_seq)
        vl_slice_inbox_resync(r->inbox);
    r->have_seq = 1;
    r->last_seq = m.seq;
    uint32_t z = m.depth == r->depth ? m.z : UINT32_MAX;
    size_t bytes = wrong_size ? len - row : slice;
    int put = vl_slice_inbox_put(r->inbox, z, m.seq, frame + row, bytes, 1);
    if (put == 0 && (z >= r->depth || bytes != slice))
        abort(); /* the inbox took a slice that does not fit the volume */
}

static void stamp(const run *r, uint8_t *frame, const uint8_t *fields)
{
    size_t row = (size_t)r->width * r->bpp, slice = row * r->height;
    vl_slice_marker m = {le32(fields) % (r->depth + 2), le32(fields + 4),
                         fields[8] & 1 ? r->depth : le32(fields + 8)};
    memset(frame, 0, row);
    vl_marker_write(frame, r->width, r->bpp, &m, vl_fnv1a32(frame + row, slice));
    vl_slice_marker back;
    if (vl_marker_read(frame, r->width, r->bpp, vl_fnv1a32(frame + row, slice), &back) != 0 ||
        back.z != m.z || back.seq != m.seq || back.depth != m.depth)
        abort();
}

static void frames(run *r, const uint8_t *p, const uint8_t *end)
{
    size_t row = (size_t)r->width * r->bpp, slice = row * r->height;
    while (end - p >= 3) {
        uint8_t flags = p[0];
        size_t len = (size_t)(p[1] | p[2] << 8);
        p += 3;
        /* a stamped frame is whole; its marker fields come from the input */
        int stamped = (flags & 1) && end - p >= 12 && r->width >= VL_MARKER_BYTES;
        size_t need = stamped ? row + slice : len;
        uint8_t *frame = calloc(need ? need : 1, 1);
        if (!frame)
            return;
        const uint8_t *fields = p;
        if (stamped)
            p += 12;
        size_t n = need < (size_t)(end - p) ? need : (size_t)(end - p);
        memcpy(frame, p, n);
        p += n;
        if (stamped)
            stamp(r, frame, fields);
        take_frame(r, frame, need, (flags & 2) != 0);
        free(frame);
        if (flags & 4) {
            vl_slice_inbox_commit(r->inbox, r->volume);
            check_counters(r, 1);
        } else {
            check_counters(r, 0);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 4)
        return 0;
    run r = {.width = data[0] % 64 + 1,
             .height = data[1] % 64 + 1,
             .bpp = data[2] & 1 ? 2 : 1,
             .depth = data[3] % 32 + 1};
    vl_slice_inbox_config cfg = {r.width, r.height, r.depth, r.bpp == 2 ? VL_U16 : VL_U8, 0};
    const uint32_t dims[3] = {r.width, r.height, r.depth};
    const double spacing[3] = {1, 1, 1};
    if (vl_slice_inbox_create(&r.inbox, &cfg) != 0)
        abort();
    if (vl_volume_create(&r.volume, dims, spacing, vl_value_map_for_type(cfg.type)) != 0)
        abort();
    frames(&r, data + 4, data + size);
    vl_slice_inbox_commit(r.inbox, r.volume);
    check_counters(&r, 1);
    vl_volume_destroy(r.volume);
    vl_slice_inbox_destroy(r.inbox);
    return 0;
}
