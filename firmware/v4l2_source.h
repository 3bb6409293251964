/* The V4L2 capture source: mmap streaming from /dev/videoN into the slice inbox. */
#ifndef VL_V4L2_SOURCE_H
#define VL_V4L2_SOURCE_H

#include <stddef.h>
#include <stdint.h>
#include "slice_ring.h"

/*
 * Frame to slice:
 *   VL_V4L2_INDEX_SEQUENCE (default): frame k of the stream fills z = k mod depth, where
 *     k counts from the first frame after STREAMON by the driver's sequence numbers, so a
 *     skipped sequence number is a dropped slice (and its z stays as it was). After a
 *     reopen, k goes on from the last frame seen: what the device produced while it was
 *     gone is unknown and not counted.
 *   VL_V4L2_INDEX_MARKER: the frame carries its slice index in its first row (see
 *     slice_marker.h); the frame is width x (height + 1). A repeated frame (same marker
 *     seq) is ignored; a skipped marker seq is a drop; a frame without a valid marker
 *     (a test pattern, a torn frame) is counted and ignored.
 *
 * Not blocking: vl_v4l2_source_poll() waits at most timeout_ms (0: not at all), so the
 * render loop can call it between frames, or a thread can call it in a loop.
 *
 * The device disappearing (ENODEV, POLLERR, a failed DQBUF) is not an error for the
 * caller: the source logs it once, closes the device and reopens it with back-off
 * (backoff_min_ms doubling to backoff_max_ms), while the volume keeps what it has. The
 * reopen repeats the whole negotiation (input, controls, format).
 */
typedef enum { VL_V4L2_INDEX_SEQUENCE, VL_V4L2_INDEX_MARKER } vl_v4l2_index_mode;

#define VL_V4L2_MAX_CTRLS 8

typedef void (*vl_log_fn)(void *user, const char *line);

typedef struct {
    const char *device;            /* default "/dev/video0" */
    uint32_t width, height, depth; /* the slice size and the volume depth */
    uint32_t fourcc;               /* 0 (default): the first of GREY, Y16, Y12, Y10 offered */
    uint32_t n_buffers;            /* default 4 */
    vl_v4l2_index_mode index_mode; /* default sequence */
    const char *input;             /* NULL (default): keep the device's input */
    const char *ctrls[VL_V4L2_MAX_CTRLS]; /* "NAME=VALUE", set on every open */
    uint32_t n_ctrls;
    uint32_t backoff_min_ms; /* default 100 */
    uint32_t backoff_max_ms; /* default 2000 */
    vl_log_fn log;           /* default: lines to stderr */
    void *log_user;
} vl_v4l2_config;

typedef struct {
    uint64_t frames;              /* dequeued */
    uint64_t repeats;             /* marker mode: same seq again */
    uint64_t unmarked;            /* marker mode: no valid marker */
    uint64_t seq_gaps;            /* driver sequence numbers skipped */
    uint64_t bad_size;            /* bytesused not the negotiated frame size */
    uint64_t losses;              /* times the device went away */
    uint64_t reopens;             /* successful reopens after a loss */
    uint64_t open_attempts;       /* reopen attempts, successful or not */
    uint64_t slices_since_reopen; /* slices offered since the last (re)open */
} vl_v4l2_stats;

typedef struct vl_v4l2_source vl_v4l2_source;

void vl_v4l2_config_defaults(vl_v4l2_config *c);

/* Opens and starts streaming. Errors: VL_ERR_NO_DEVICE (cannot open),
 * VL_ERR_UNSUPPORTED (no usable format at the slice size: err lists what the device
 * offers), VL_ERR_IO (a streaming ioctl failed). The inbox is the caller's and must
 * outlive the source; its slice size is the config's. */
int vl_v4l2_source_create(vl_v4l2_source **out, const vl_v4l2_config *cfg, vl_slice_inbox *inbox,
                          char *err, size_t errlen);
void vl_v4l2_source_destroy(vl_v4l2_source *s);

/* Dequeues what is ready and offers it to the inbox, or tries a due reopen. Returns the
 * number of slices offered (>= 0); negative only for misuse. */
int vl_v4l2_source_poll(vl_v4l2_source *s, int timeout_ms);
/* The fd to poll for POLLIN (-1 while the device is gone). */
int vl_v4l2_source_fd(const vl_v4l2_source *s);
/* 1 while streaming, 0 while waiting to reopen. */
int vl_v4l2_source_is_open(const vl_v4l2_source *s);
uint32_t vl_v4l2_source_fourcc(const vl_v4l2_source *s);
vl_v4l2_stats vl_v4l2_source_get_stats(const vl_v4l2_source *s);

#endif
