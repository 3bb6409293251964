/* The V4L2 capture source: negotiation, mmap streaming, frame-to-slice mapping, reopen. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include "slice_marker.h"
#include "v4l2_source.h"
#include "v4l2_util.h"
#include "vl_error.h"

#define MAX_BUFFERS 16

typedef struct {
    void *p;
    size_t len;
} mapped_buf;

struct vl_v4l2_source {
    vl_v4l2_config cfg;
    char device[256];
    char input[64];
    char ctrls[VL_V4L2_MAX_CTRLS][96];
    vl_slice_inbox *inbox;

    int fd;
    uint32_t fourcc, bpp, bytesperline, frame_h;
    mapped_buf bufs[MAX_BUFFERS];
    uint32_t n_bufs;
    uint8_t *slice; /* one slice without row padding */

    /* sequence-mode numbering */
    int have_dseq;
    uint32_t first_dseq, last_dseq;
    uint64_t k_base, last_k;
    int have_k;
    /* marker-mode numbering: stream seq = marker seq + seq_base, monotonic */
    int have_mseq;
    uint32_t last_mseq;
    int64_t seq_base;
    uint64_t last_stream_seq;

    /* loss and reopen */
    uint64_t lost_at_us, next_try_us;
    uint32_t backoff_ms;
    uint64_t attempts_this_loss;
    vl_v4l2_stats st;
};

static void default_log(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "%s\n", line);
}

static void logf_(vl_v4l2_source *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logf_(vl_v4l2_source *s, const char *fmt, ...)
{
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    s->cfg.log(s->cfg.log_user, line);
}

static void errf(char *err, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void errf(char *err, size_t len, const char *fmt, ...)
{
    if (!err || !len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
}

void vl_v4l2_config_defaults(vl_v4l2_config *c)
{
    memset(c, 0, sizeof *c);
    c->device = "/dev/video0";
    c->n_buffers = 4;
    c->index_mode = VL_V4L2_INDEX_SEQUENCE;
    c->backoff_min_ms = 100;
    c->backoff_max_ms = 2000;
    c->log = default_log;
}

static void close_device(vl_v4l2_source *s)
{
    if (s->fd < 0)
        return;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    vl_v4l2_ioctl(s->fd, VIDIOC_STREAMOFF, &type);
    for (uint32_t i = 0; i < s->n_bufs; i++)
        munmap(s->bufs[i].p, s->bufs[i].len);
    s->n_bufs = 0;
    struct v4l2_requestbuffers rb = {.count = 0, .type = type, .memory = V4L2_MEMORY_MMAP};
    vl_v4l2_ioctl(s->fd, VIDIOC_REQBUFS, &rb);
    close(s->fd);
    s->fd = -1;
}

static int offered(int fd, uint32_t fourcc)
{
    struct v4l2_fmtdesc d = {.type = V4L2_BUF_TYPE_VIDEO_CAPTURE};
    for (d.index = 0; !vl_v4l2_ioctl(fd, VIDIOC_ENUM_FMT, &d); d.index++)
        if (d.pixelformat == fourcc)
            return 1;
    return 0;
}

/* Sets the first candidate format the device takes at exactly width x frame_h. */
static int negotiate(vl_v4l2_source *s, char *err, size_t errlen)
{
    static const uint32_t auto_list[] = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_Y12,
                                         V4L2_PIX_FMT_Y10};
    const uint32_t *cand = s->cfg.fourcc ? &s->cfg.fourcc : auto_list;
    size_t n_cand = s->cfg.fourcc ? 1 : sizeof auto_list / sizeof auto_list[0];
    char tried[512] = "", a[16], b[16];
    for (size_t i = 0; i < n_cand; i++) {
        if (!vl_v4l2_usable_bpp(cand[i]) || !offered(s->fd, cand[i]))
            continue;
        struct v4l2_format f = {.type = V4L2_BUF_TYPE_VIDEO_CAPTURE};
        f.fmt.pix.width = s->cfg.width;
        f.fmt.pix.height = s->frame_h;
        f.fmt.pix.pixelformat = cand[i];
        f.fmt.pix.field = V4L2_FIELD_NONE;
        int r = vl_v4l2_ioctl(s->fd, VIDIOC_S_FMT, &f);
        size_t l = strlen(tried);
        if (r) {
            snprintf(tried + l, sizeof tried - l, "; %s: S_FMT failed (%s)",
                     vl_fourcc_str(cand[i], a), strerror(errno));
            continue;
        }
        uint32_t bpp = vl_v4l2_usable_bpp(cand[i]);
        if (f.fmt.pix.pixelformat == cand[i] && f.fmt.pix.width == s->cfg.width &&
            f.fmt.pix.height == s->frame_h && f.fmt.pix.bytesperline >= s->cfg.width * bpp &&
            f.fmt.pix.sizeimage >= f.fmt.pix.bytesperline * s->frame_h) {
            s->fourcc = cand[i];
            s->bpp = bpp;
            s->bytesperline = f.fmt.pix.bytesperline;
            return VL_OK;
        }
        snprintf(tried + l, sizeof tried - l, "; asked %s %ux%u, got %s %ux%u",
                 vl_fourcc_str(cand[i], a), s->cfg.width, s->frame_h,
                 vl_fourcc_str(f.fmt.pix.pixelformat, b), f.fmt.pix.width, f.fmt.pix.height);
    }
    char offers[4096] = "";
    vl_v4l2_summarise_formats(s->fd, V4L2_BUF_TYPE_VIDEO_CAPTURE, offers, sizeof offers);
    errf(err, errlen, "%s: cannot deliver %s at %ux%u%s%s; it offers:\n%s", s->device,
         s->cfg.fourcc ? vl_fourcc_str(s->cfg.fourcc, a) : "GREY, Y10, Y12 or Y16", s->cfg.width,
         s->frame_h,
         s->cfg.index_mode == VL_V4L2_INDEX_MARKER ? " (slice height + 1 marker row)" : "",
         tried[0] ? tried : "; none of them is offered", offers);
    return VL_ERR_UNSUPPORTED;
}

static int start_streaming(vl_v4l2_source *s, char *err, size_t errlen)
{
    uint32_t type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    struct v4l2_requestbuffers rb = {
        .count = s->cfg.n_buffers, .type = type, .memory = V4L2_MEMORY_MMAP};
    if (vl_v4l2_ioctl(s->fd, VIDIOC_REQBUFS, &rb) || rb.count < 2) {
        errf(err, errlen, "%s: cannot get %u mmap buffers: %s", s->device, s->cfg.n_buffers,
             rb.count < 2 ? "too few" : strerror(errno));
        return VL_ERR_IO;
    }
    if (rb.count > MAX_BUFFERS)
        rb.count = MAX_BUFFERS;
    for (uint32_t i = 0; i < rb.count; i++) {
        struct v4l2_buffer vb = {.type = type, .memory = V4L2_MEMORY_MMAP, .index = i};
        if (vl_v4l2_ioctl(s->fd, VIDIOC_QUERYBUF, &vb)) {
            errf(err, errlen, "%s: QUERYBUF %u: %s", s->device, i, strerror(errno));
            return VL_ERR_IO;
        }
        void *p = mmap(NULL, vb.length, PROT_READ | PROT_WRITE, MAP_SHARED, s->fd, vb.m.offset);
        if (p == MAP_FAILED) {
            errf(err, errlen, "%s: mmap buffer %u: %s", s->device, i, strerror(errno));
            return VL_ERR_IO;
        }
        s->bufs[s->n_bufs++] = (mapped_buf){p, vb.length};
        if (vl_v4l2_ioctl(s->fd, VIDIOC_QBUF, &vb)) {
            errf(err, errlen, "%s: QBUF %u: %s", s->device, i, strerror(errno));
            return VL_ERR_IO;
        }
    }
    if (vl_v4l2_ioctl(s->fd, VIDIOC_STREAMON, &type)) {
        errf(err, errlen, "%s: STREAMON: %s", s->device, strerror(errno));
        return VL_ERR_IO;
    }
    return VL_OK;
}

/* The whole negotiation, on first open and on every reopen. */
static int open_device(vl_v4l2_source *s, char *err, size_t errlen)
{
    s->fd = open(s->device, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (s->fd < 0) {
        errf(err, errlen, "%s: cannot open: %s", s->device, strerror(errno));
        return VL_ERR_NO_DEVICE;
    }
    int rc = VL_ERR_UNSUPPORTED;
    struct v4l2_capability cap;
    memset(&cap, 0, sizeof cap);
    if (vl_v4l2_ioctl(s->fd, VIDIOC_QUERYCAP, &cap)) {
        errf(err, errlen, "%s: not a V4L2 device: %s", s->device, strerror(errno));
        goto fail_close;
    }
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
        char offers[2048] = "";
        vl_v4l2_summarise_formats(s->fd, 0, offers, sizeof offers);
        errf(err, errlen,
             "%s (%s): not a single-planar streaming video capture device (caps 0x%08x); "
             "it offers:\n%s",
             s->device, (const char *)cap.card, caps, offers);
        goto fail_close;
    }
    if (s->input[0] && vl_v4l2_select_io(s->fd, 0, s->input, err, errlen)) {
        rc = VL_ERR_ARG;
        goto fail_close;
    }
    for (uint32_t i = 0; i < s->cfg.n_ctrls; i++)
        if (vl_v4l2_set_ctrl_str(s->fd, s->ctrls[i], err, errlen)) {
            rc = VL_ERR_ARG;
            goto fail_close;
        }
    if ((rc = negotiate(s, err, errlen)))
        goto fail_close;
    if ((rc = start_streaming(s, err, errlen)))
        goto fail_close;
    s->have_dseq = 0;
    s->have_mseq = 0;
    s->st.slices_since_reopen = 0;
    return VL_OK;

fail_close:
    close_device(s);
    return rc;
}

int vl_v4l2_source_create(vl_v4l2_source **out, const vl_v4l2_config *cfg, vl_slice_inbox *inbox,
                          char *err, size_t errlen)
{
    *out = NULL;
    if (!cfg->width || !cfg->height || !cfg->depth || !cfg->device || !inbox ||
        cfg->n_ctrls > VL_V4L2_MAX_CTRLS || cfg->n_buffers < 2 || cfg->n_buffers > MAX_BUFFERS) {
        errf(err, errlen, "capture: bad configuration (slice size, depth, device, buffers 2..%d)",
             MAX_BUFFERS);
        return VL_ERR_ARG;
    }
    if (cfg->index_mode == VL_V4L2_INDEX_MARKER && cfg->width < VL_MARKER_BYTES) {
        errf(err, errlen, "capture: marker mode needs slices at least %u pixels wide",
             VL_MARKER_BYTES);
        return VL_ERR_ARG;
    }
    vl_v4l2_source *s = calloc(1, sizeof *s);
    if (!s) {
        errf(err, errlen, "capture: out of memory");
        return VL_ERR_NOMEM;
    }
    s->cfg = *cfg;
    if (!s->cfg.log)
        s->cfg.log = default_log;
    if (!s->cfg.backoff_min_ms)
        s->cfg.backoff_min_ms = 100;
    if (s->cfg.backoff_max_ms < s->cfg.backoff_min_ms)
        s->cfg.backoff_max_ms = s->cfg.backoff_min_ms;
    /* Keep copies: the caller's strings need not outlive this call. */
    snprintf(s->device, sizeof s->device, "%s", cfg->device);
    snprintf(s->input, sizeof s->input, "%s", cfg->input ? cfg->input : "");
    for (uint32_t i = 0; i < cfg->n_ctrls; i++)
        snprintf(s->ctrls[i], sizeof s->ctrls[i], "%s", cfg->ctrls[i]);
    s->cfg.device = s->device;
    s->inbox = inbox;
    s->fd = -1;
    s->frame_h = cfg->height + (cfg->index_mode == VL_V4L2_INDEX_MARKER ? 1 : 0);
    s->slice = malloc((size_t)cfg->width * cfg->height * 2);
    if (!s->slice) {
        free(s);
        errf(err, errlen, "capture: out of memory");
        return VL_ERR_NOMEM;
    }
    int rc = open_device(s, err, errlen);
    if (rc) {
        free(s->slice);
        free(s);
        return rc;
    }
    *out = s;
    return VL_OK;
}

void vl_v4l2_source_destroy(vl_v4l2_source *s)
{
    if (!s)
        return;
    close_device(s);
    free(s->slice);
    free(s);
}

int vl_v4l2_source_fd(const vl_v4l2_source *s)
{
    return s->fd;
}
int vl_v4l2_source_is_open(const vl_v4l2_source *s)
{
    return s->fd >= 0;
}
uint32_t vl_v4l2_source_fourcc(const vl_v4l2_source *s)
{
    return s->fourcc;
}
vl_v4l2_stats vl_v4l2_source_get_stats(const vl_v4l2_source *s)
{
    return s->st;
}

static void device_lost(vl_v4l2_source *s, const char *why)
{
    close_device(s);
    s->st.losses++;
    s->lost_at_us = vl_fw_now_us();
    s->backoff_ms = s->cfg.backoff_min_ms;
    s->next_try_us = s->lost_at_us + (uint64_t)s->backoff_ms * 1000u;
    s->attempts_this_loss = 0;
    /* Logged once per loss; the attempts that follow are counted, not logged. */
    logf_(s,
          "capture: %s lost (%s); keeping the volume as it is, reopening with back-off "
          "%u..%u ms",
          s->device, why, s->cfg.backoff_min_ms, s->cfg.backoff_max_ms);
}

static void try_reopen(vl_v4l2_source *s, uint64_t now_us)
{
    char err[1024];
    s->st.open_attempts++;
    s->attempts_this_loss++;
    if (open_device(s, err, sizeof err) == VL_OK) {
        char f[16];
        s->st.reopens++;
        logf_(s,
              "capture: %s reopened after %.1f s (%llu attempts), streaming %s %ux%u; "
              "capturing again",
              s->device, (double)(now_us - s->lost_at_us) / 1e6,
              (unsigned long long)s->attempts_this_loss, vl_fourcc_str(s->fourcc, f), s->cfg.width,
              s->frame_h);
        vl_slice_inbox_resync(s->inbox);
        return;
    }
    s->backoff_ms = s->backoff_ms * 2 > s->cfg.backoff_max_ms ? s->cfg.backoff_max_ms
                                                              : s->backoff_ms * 2;
    s->next_try_us = now_us + (uint64_t)s->backoff_ms * 1000u;
}

/* Copies rows first_row .. first_row + height - 1 of the frame into s->slice. */
static void compact(vl_v4l2_source *s, const uint8_t *frame, uint32_t first_row)
{
    size_t row = (size_t)s->cfg.width * s->bpp;
    for (uint32_t y = 0; y < s->cfg.height; y++)
        memcpy(s->slice + y * row, frame + (size_t)(y + first_row) * s->bytesperline, row);
}

static int handle_sequence_frame(vl_v4l2_source *s, const uint8_t *frame, uint32_t dseq, int first,
                                 uint64_t now_us)
{
    if (first) {
        s->first_dseq = dseq;
        s->k_base = s->have_k ? s->last_k + 1 : 0;
    }
    uint64_t k = s->k_base + (uint32_t)(dseq - s->first_dseq);
    s->last_k = k;
    s->have_k = 1;
    compact(s, frame, 0);
    size_t bytes = (size_t)s->cfg.width * s->cfg.height * s->bpp;
    vl_slice_inbox_put(s->inbox, (uint32_t)(k % s->cfg.depth), k, s->slice, bytes, now_us);
    return 1;
}

static int handle_marker_frame(vl_v4l2_source *s, const uint8_t *frame, uint64_t now_us)
{
    compact(s, frame, 1);
    size_t bytes = (size_t)s->cfg.width * s->cfg.height * s->bpp;
    vl_slice_marker m;
    int r = vl_marker_read(frame, s->cfg.width, s->bpp, vl_fnv1a32(s->slice, bytes), &m);
    if (r == VL_MARKER_NONE) {
        s->st.unmarked++;
        return 0;
    }
    if (r) {
        vl_slice_inbox_note_drop(s->inbox, VL_DROP_CORRUPT, 1);
        return 0;
    }
    if (s->have_mseq && m.seq == s->last_mseq) {
        s->st.repeats++;
        return 0;
    }
    if (!s->have_mseq || m.seq < s->last_mseq) {
        /* first frame after (re)open, or the producer started again: keep the stream's
         * numbering monotonic and do not count the jump as drops */
        uint64_t next = s->have_mseq || s->last_stream_seq ? s->last_stream_seq + 1 : 0;
        s->seq_base = (int64_t)next - (int64_t)m.seq;
        if (s->have_mseq)
            vl_slice_inbox_resync(s->inbox);
    }
    s->have_mseq = 1;
    s->last_mseq = m.seq;
    s->last_stream_seq = (uint64_t)((int64_t)m.seq + s->seq_base);
    uint32_t z = m.depth == s->cfg.depth ? m.z : UINT32_MAX; /* wrong depth: a z drop */
    vl_slice_inbox_put(s->inbox, z, s->last_stream_seq, s->slice, bytes, now_us);
    return 1;
}

/* One dequeued buffer: validate, map to a slice, hand over. Returns slices offered. */
static int handle_frame(vl_v4l2_source *s, const struct v4l2_buffer *vb, uint64_t now_us)
{
    s->st.frames++;
    if (s->have_dseq && vb->sequence > s->last_dseq + 1)
        s->st.seq_gaps += vb->sequence - s->last_dseq - 1;
    int first = !s->have_dseq;
    s->have_dseq = 1;
    s->last_dseq = vb->sequence;
    size_t need = (size_t)s->bytesperline * (s->frame_h - 1) + (size_t)s->cfg.width * s->bpp;
    if (vb->bytesused < need || vb->index >= s->n_bufs || (vb->flags & V4L2_BUF_FLAG_ERROR)) {
        s->st.bad_size++;
        vl_slice_inbox_note_drop(
            s->inbox, (vb->flags & V4L2_BUF_FLAG_ERROR) ? VL_DROP_CORRUPT : VL_DROP_SIZE, 1);
        return 0;
    }
    const uint8_t *frame = s->bufs[vb->index].p;
    int n;
    if (s->cfg.index_mode == VL_V4L2_INDEX_MARKER) {
        n = handle_marker_frame(s, frame, now_us);
    } else {
        n = handle_sequence_frame(s, frame, vb->sequence, first, now_us);
    }
    s->st.slices_since_reopen += (uint64_t)n;
    return n;
}

static int drain(vl_v4l2_source *s)
{
    int total = 0;
    for (;;) {
        struct v4l2_buffer vb = {.type = V4L2_BUF_TYPE_VIDEO_CAPTURE, .memory = V4L2_MEMORY_MMAP};
        if (vl_v4l2_ioctl(s->fd, VIDIOC_DQBUF, &vb)) {
            if (errno == EAGAIN)
                return total;
            device_lost(s, strerror(errno));
            return total;
        }
        total += handle_frame(s, &vb, vl_fw_now_us());
        if (vl_v4l2_ioctl(s->fd, VIDIOC_QBUF, &vb)) {
            device_lost(s, strerror(errno));
            return total;
        }
    }
}

int vl_v4l2_source_poll(vl_v4l2_source *s, int timeout_ms)
{
    if (!s || !s->inbox)
        return VL_ERR_ARG;
    uint64_t now = vl_fw_now_us();
    if (s->fd < 0) {
        if (now >= s->next_try_us) {
            try_reopen(s, now);
            return 0;
        }
        uint64_t wait_ms = (s->next_try_us - now + 999) / 1000;
        if (timeout_ms > 0)
            poll(NULL, 0, (int)(wait_ms < (uint64_t)timeout_ms ? wait_ms : (uint64_t)timeout_ms));
        return 0;
    }
    struct pollfd p = {.fd = s->fd, .events = POLLIN};
    int r = poll(&p, 1, timeout_ms);
    if (r <= 0)
        return 0;
    if (p.revents & POLLIN)
        return drain(s);
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
        /* vb2 also says POLLERR when no buffer is queued; DQBUF tells the two apart */
        int n = drain(s);
        if (s->fd >= 0)
            device_lost(s, "poll reported an error");
        return n;
    }
    return 0;
}
