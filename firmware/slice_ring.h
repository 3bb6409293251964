/* The slice inbox: where a source thread leaves slices for the render loop to commit. */
#ifndef VL_SLICE_RING_H
#define VL_SLICE_RING_H

#include <stddef.h>
#include <stdint.h>
#include "vl_types.h"
#include "volume.h"

/*
 * The snapshot rule: each frame renders against the slices complete at its start.
 *
 * A source (file replay, V4L2 capture; usually on its own thread) copies every slice it
 * receives into a free slot of the inbox and publishes the slot only once the copy is
 * whole. The render loop calls vl_slice_inbox_commit() at the start of a frame: it
 * stores every published slot into the vl_volume (vl_volume_put_slice, which bumps the
 * slice's generation) and then renders. The volume is written only by the render loop
 * and only between frames, so a frame never sees a half-written slice, and a slice that
 * is still being copied when a frame starts waits for the next frame.
 *
 * Nothing is lost silently: every slice offered to the inbox is either committed or
 * counted in one of the drop counters below.
 *
 * Latency: a slice's arrival time is taken when the source offers it; when the frame
 * that first shows it has been shown (vl_slice_inbox_frame_shown), the latency is that
 * moment minus the arrival time.
 */

typedef struct {
    uint32_t width, height, depth; /* slice size and number of slices of the volume */
    vl_sample_type type;           /* sample type of the slices the source delivers */
    uint32_t capacity;             /* slots; 0 = default (depth + 8) */
} vl_slice_inbox_config;

/* Why a slice did not reach the volume. */
typedef enum {
    VL_DROP_GAP,      /* sequence numbers skipped: slices the source never delivered */
    VL_DROP_SIZE,     /* wrong number of bytes */
    VL_DROP_Z,        /* z index outside the volume */
    VL_DROP_OVERFLOW, /* every slot full: the render loop fell behind */
    VL_DROP_CORRUPT,  /* the source found the frame damaged (bad marker, bad checksum) */
    VL_DROP_REASONS
} vl_drop_reason;

typedef struct {
    uint64_t received;  /* slices offered by the source (including dropped) */
    uint64_t committed; /* stored into the volume */
    uint64_t dropped;   /* sum of dropped_by[] */
    uint64_t dropped_by[VL_DROP_REASONS];
    uint64_t resyncs;       /* sequence went backwards: the source restarted */
    uint64_t frames;        /* frames that committed at least one slice */
    uint64_t latency_count; /* slices whose latency was measured */
    uint64_t latency_min_us, latency_max_us, latency_sum_us;
} vl_slice_inbox_counters;

typedef struct vl_slice_inbox vl_slice_inbox;

int vl_slice_inbox_create(vl_slice_inbox **out, const vl_slice_inbox_config *cfg);
void vl_slice_inbox_destroy(vl_slice_inbox *ib);

/* Source side (any one thread). Offers slice z with sequence number seq, arrived at
 * arrival_us (vl_fw_now_us clock). Copies the pixels. Returns 0, or a negative code if
 * the slice was dropped (and counted): VL_ERR_RANGE (size, z), VL_ERR_NO_DATA (full).
 * A seq more than one past the last one counts the skipped numbers as VL_DROP_GAP. */
int vl_slice_inbox_put(vl_slice_inbox *ib, uint32_t z, uint64_t seq, const void *pixels,
                       size_t bytes, uint64_t arrival_us);
/* Counts n slices the source dropped before offering them (e.g. VL_DROP_CORRUPT). */
void vl_slice_inbox_note_drop(vl_slice_inbox *ib, vl_drop_reason why, uint64_t n);
/* The source restarts its numbering (after a device reopen): the next seq is not
 * compared with the last one. */
void vl_slice_inbox_resync(vl_slice_inbox *ib);

/* Render side (the one thread that owns the volume), at the start of a frame: stores
 * every complete slice into v in arrival order. Returns how many, or a negative code
 * from vl_volume_put_slice (the slice is then counted as VL_DROP_SIZE). */
int vl_slice_inbox_commit(vl_slice_inbox *ib, vl_volume *v);
/* Free slots: how many slices a put takes now before it drops for overflow. */
uint32_t vl_slice_inbox_room(vl_slice_inbox *ib);
/* The frame that started with the last commit is now shown: records the latencies. */
void vl_slice_inbox_frame_shown(vl_slice_inbox *ib, uint64_t shown_us);

vl_slice_inbox_counters vl_slice_inbox_get_counters(vl_slice_inbox *ib);
/* "received 93, committed 93, dropped 0 (gap 0, size 0, z 0, overflow 0, corrupt 0),
 *  latency min/mean/max 1.2/3.4/9.9 ms" */
void vl_slice_inbox_format_counters(const vl_slice_inbox_counters *c, char *buf, size_t len);

/* Monotonic clock in microseconds (CLOCK_MONOTONIC), the inbox's time base. */
uint64_t vl_fw_now_us(void);

#endif
