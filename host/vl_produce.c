/* voxlum-produce: writes a volume slice by slice into a V4L2 output device (vivid's loopback). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include "slice_marker.h"
#include "slice_ring.h"
#include "v4l2_util.h"
#include "vl_io.h"

/*
 * Every output frame is the slice plus a marker row on top (slice_marker.h): the
 * "sources that carry the slice index" mode of the capture side. The capture and output
 * sides of a loopback run on independent clocks, so a captured frame may repeat or skip
 * an output frame; the marker lets the capture side tell which slice it got, and each
 * slice stays on the output for 1/rate seconds (several output frames) so that the
 * capture side sees it at least once.
 */

#define MAX_BUFS 16

typedef struct {
    const char *device, *output, *volume;
    uint32_t fourcc;
    double rate_hz;
    unsigned loops; /* 0 = until stopped */
    unsigned n_buffers;
    int has_raw;
    uint32_t raw_dims[3];
    vl_sample_type raw_type;
} produce_opts;

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: voxlum-produce --device /dev/videoN [options] VOLUME\n"
        "Writes VOLUME (NRRD, or raw with --raw) slice by slice to a V4L2 output device,\n"
        "each frame X x (Y+1): a marker row with z and seq, then the slice.\n"
        "  --format F      GREY (8-bit volumes), Y10, Y12, Y16 (16-bit volumes); default by type\n"
        "  --rate R        slices per second (default 20)\n"
        "  --loops N       send the volume N times (default 1; 0 = until SIGINT/SIGTERM)\n"
        "  --output NAME   select the output first (name prefix or index)\n"
        "  --buffers N     mmap buffers (default 8: rides out a late wake-up of 8 frames)\n"
        "  --raw X,Y,Z,T   VOLUME is headerless raw, T = uint8|uint16, little-endian\n");
}

static int parse(int argc, char **argv, produce_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rate_hz = 20;
    o->loops = 1;
    o->n_buffers = 8;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            exit(0);
        }
        if (a[0] != '-') {
            o->volume = a;
            continue;
        }
        if (!v) {
            fprintf(stderr, "voxlum-produce: %s needs a value\n", a);
            return -1;
        }
        i++;
        if (!strcmp(a, "--device")) {
            o->device = v;
        } else if (!strcmp(a, "--format")) {
            o->fourcc = vl_fourcc_parse(v);
            if (!vl_v4l2_usable_bpp(o->fourcc)) {
                fprintf(stderr, "voxlum-produce: --format %s: GREY, Y10, Y12 or Y16\n", v);
                return -1;
            }
        } else if (!strcmp(a, "--rate")) {
            o->rate_hz = atof(v);
            if (!(o->rate_hz > 0 && o->rate_hz <= 1000)) {
                fprintf(stderr, "voxlum-produce: --rate %s: 0 < R <= 1000\n", v);
                return -1;
            }
        } else if (!strcmp(a, "--loops")) {
            o->loops = (unsigned)atoi(v);
        } else if (!strcmp(a, "--output")) {
            o->output = v;
        } else if (!strcmp(a, "--buffers")) {
            o->n_buffers = (unsigned)atoi(v);
        } else if (!strcmp(a, "--raw")) {
            char t[16];
            if (sscanf(v, "%u,%u,%u,%15s", &o->raw_dims[0], &o->raw_dims[1], &o->raw_dims[2], t) !=
                    4 ||
                vl_type_parse(t, &o->raw_type)) {
                fprintf(stderr, "voxlum-produce: --raw %s: expected X,Y,Z,uint8|uint16\n", v);
                return -1;
            }
            o->has_raw = 1;
        } else {
            fprintf(stderr, "voxlum-produce: unknown option %s\n", a);
            return -1;
        }
    }
    if (!o->device || !o->volume) {
        usage(stderr);
        return -1;
    }
    if (o->n_buffers < 2 || o->n_buffers > MAX_BUFS)
        o->n_buffers = 8;
    return 0;
}

static int load(const produce_opts *o, vl_raw_volume *vol)
{
    vl_scene_volume sv;
    vl_err err;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", o->volume);
    sv.has_spacing = 0;
    if (o->has_raw) {
        sv.has_dims = sv.has_type = 1;
        memcpy(sv.dims, o->raw_dims, sizeof sv.dims);
        sv.type = o->raw_type;
        sv.endian = VL_ENDIAN_LITTLE;
    }
    if (vl_volume_file_load(&sv, NULL, vol, &err)) {
        fprintf(stderr, "voxlum-produce: %s\n", err.msg);
        return -1;
    }
    if (vol->type != VL_U8 && vol->type != VL_U16) {
        fprintf(stderr, "voxlum-produce: %s: %s samples; the producer sends uint8 or uint16\n",
                o->volume, vl_type_name(vol->type));
        return -1;
    }
    return 0;
}

typedef struct {
    int fd;
    void *p[MAX_BUFS];
    size_t len[MAX_BUFS];
    unsigned n;
    uint32_t bpl, sizeimage;
} out_dev;

static int open_output(const produce_opts *o, uint32_t fourcc, uint32_t w, uint32_t h, out_dev *d)
{
    char err[512], a[16], b[16];
    d->fd = open(o->device, O_RDWR | O_CLOEXEC);
    if (d->fd < 0) {
        fprintf(stderr, "voxlum-produce: %s: %s\n", o->device, strerror(errno));
        return -1;
    }
    if (o->output && vl_v4l2_select_io(d->fd, 1, o->output, err, sizeof err)) {
        fprintf(stderr, "voxlum-produce: %s: %s\n", o->device, err);
        return -1;
    }
    struct v4l2_format f = {.type = V4L2_BUF_TYPE_VIDEO_OUTPUT};
    f.fmt.pix.width = w;
    f.fmt.pix.height = h;
    f.fmt.pix.pixelformat = fourcc;
    f.fmt.pix.field = V4L2_FIELD_NONE;
    if (vl_v4l2_ioctl(d->fd, VIDIOC_S_FMT, &f) || f.fmt.pix.pixelformat != fourcc ||
        f.fmt.pix.width != w || f.fmt.pix.height != h) {
        char offers[4096] = "";
        vl_v4l2_describe_formats(d->fd, V4L2_BUF_TYPE_VIDEO_OUTPUT, offers, sizeof offers);
        fprintf(stderr, "voxlum-produce: %s: cannot take %s %ux%u (got %s %ux%u); it offers:\n%s",
                o->device, vl_fourcc_str(fourcc, a), w, h, vl_fourcc_str(f.fmt.pix.pixelformat, b),
                f.fmt.pix.width, f.fmt.pix.height, offers);
        return -1;
    }
    d->bpl = f.fmt.pix.bytesperline;
    d->sizeimage = f.fmt.pix.sizeimage;
    struct v4l2_requestbuffers rb = {
        .count = o->n_buffers, .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP};
    if (vl_v4l2_ioctl(d->fd, VIDIOC_REQBUFS, &rb) || rb.count < 2) {
        fprintf(stderr, "voxlum-produce: %s: REQBUFS: %s\n", o->device, strerror(errno));
        return -1;
    }
    d->n = rb.count > MAX_BUFS ? MAX_BUFS : rb.count;
    for (unsigned i = 0; i < d->n; i++) {
        struct v4l2_buffer vb = {
            .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP, .index = i};
        if (vl_v4l2_ioctl(d->fd, VIDIOC_QUERYBUF, &vb)) {
            fprintf(stderr, "voxlum-produce: QUERYBUF: %s\n", strerror(errno));
            return -1;
        }
        d->len[i] = vb.length;
        d->p[i] = mmap(NULL, vb.length, PROT_READ | PROT_WRITE, MAP_SHARED, d->fd, vb.m.offset);
        if (d->p[i] == MAP_FAILED) {
            fprintf(stderr, "voxlum-produce: mmap: %s\n", strerror(errno));
            return -1;
        }
    }
    return 0;
}

/* Frame = marker row + slice z, rows bytesperline apart. */
static void fill(const out_dev *d, unsigned idx, const vl_raw_volume *vol, unsigned bpp, uint64_t k)
{
    uint32_t w = vol->dims[0], h = vol->dims[1], depth = vol->dims[2];
    uint32_t z = (uint32_t)(k % depth);
    size_t row = (size_t)w * bpp, slice = row * h;
    const uint8_t *src = (const uint8_t *)vol->data + slice * z;
    uint8_t *dst = d->p[idx];
    memset(dst, 0, d->sizeimage);
    for (uint32_t y = 0; y < h; y++)
        memcpy(dst + (size_t)(y + 1) * d->bpl, src + y * row, row);
    vl_slice_marker m = {z, (uint32_t)k, depth};
    vl_marker_write(dst, w, bpp, &m, vl_fnv1a32(src, slice));
}

static int queue(const out_dev *d, unsigned idx)
{
    struct v4l2_buffer vb = {.type = V4L2_BUF_TYPE_VIDEO_OUTPUT,
                             .memory = V4L2_MEMORY_MMAP,
                             .index = idx,
                             .bytesused = d->sizeimage,
                             .field = V4L2_FIELD_NONE};
    return vl_v4l2_ioctl(d->fd, VIDIOC_QBUF, &vb);
}

int main(int argc, char **argv)
{
    produce_opts o;
    if (parse(argc, argv, &o))
        return 2;
    vl_raw_volume vol;
    if (load(&o, &vol))
        return 1;
    uint32_t fourcc = o.fourcc            ? o.fourcc
                      : vol.type == VL_U8 ? V4L2_PIX_FMT_GREY
                                          : V4L2_PIX_FMT_Y16;
    unsigned bpp = vl_v4l2_usable_bpp(fourcc);
    if (bpp != vl_type_size(vol.type)) {
        char s[16];
        fprintf(stderr, "voxlum-produce: %s is %s, %s carries %u-byte pixels\n", o.volume,
                vl_type_name(vol.type), vl_fourcc_str(fourcc, s), bpp);
        return 2;
    }
    if (vol.dims[0] < VL_MARKER_BYTES) {
        fprintf(stderr, "voxlum-produce: slices narrower than %u pixels cannot carry the marker\n",
                VL_MARKER_BYTES);
        return 2;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);

    out_dev d;
    memset(&d, 0, sizeof d);
    if (open_output(&o, fourcc, vol.dims[0], vol.dims[1] + 1, &d))
        return 1;
    uint64_t total = o.loops ? (uint64_t)o.loops * vol.dims[2] : UINT64_MAX;
    uint64_t k = 0, frames = 0, dwell_us = (uint64_t)(1e6 / o.rate_hz);
    uint64_t t0 = 0, k_since = 0;
    for (unsigned i = 0; i < d.n; i++) {
        fill(&d, i, &vol, bpp, k);
        if (queue(&d, i)) {
            fprintf(stderr, "voxlum-produce: QBUF: %s\n", strerror(errno));
            return 1;
        }
    }
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (vl_v4l2_ioctl(d.fd, VIDIOC_STREAMON, &type)) {
        fprintf(stderr, "voxlum-produce: STREAMON: %s\n", strerror(errno));
        return 1;
    }
    t0 = k_since = vl_fw_now_us();
    char s[16];
    fprintf(stderr,
            "voxlum-produce: streaming %s %ux%u to %s at %.1f slices/s, %u slices x %u loops\n",
            vl_fourcc_str(fourcc, s), vol.dims[0], vol.dims[1] + 1, o.device, o.rate_hz,
            vol.dims[2], o.loops);
    int status = 0;
    while (!stop_flag) {
        struct pollfd p = {.fd = d.fd, .events = POLLOUT};
        int r = poll(&p, 1, 2000);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0 || (p.revents & (POLLERR | POLLHUP | POLLNVAL) && !(p.revents & POLLOUT))) {
            fprintf(stderr, "voxlum-produce: %s: %s\n", o.device,
                    r == 0 ? "output stalled" : "device gone");
            status = 1;
            break;
        }
        struct v4l2_buffer vb = {.type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP};
        if (vl_v4l2_ioctl(d.fd, VIDIOC_DQBUF, &vb)) {
            if (errno == EAGAIN)
                continue;
            fprintf(stderr, "voxlum-produce: %s: DQBUF: %s\n", o.device, strerror(errno));
            status = 1;
            break;
        }
        frames++;
        uint64_t now = vl_fw_now_us();
        /* Slice k is due at t0 + k/rate; at most one step per output frame, so a rate
         * above the output's frame rate is capped rather than skipping slices. */
        if (k < total && now - t0 >= (k + 1) * dwell_us) {
            k++;
            k_since = now;
        }
        /* After the last slice, keep showing it until the queued frames are out. */
        if (k >= total && now - k_since >= dwell_us + 200000u)
            break;
        fill(&d, vb.index, &vol, bpp, k < total ? k : total - 1);
        if (queue(&d, vb.index)) {
            fprintf(stderr, "voxlum-produce: %s: QBUF: %s\n", o.device, strerror(errno));
            status = 1;
            break;
        }
    }
    double secs = (double)(vl_fw_now_us() - t0) / 1e6;
    fprintf(stderr,
            "voxlum-produce: sent %llu slices in %.1f s (%.1f slices/s), %llu output frames\n",
            (unsigned long long)k, secs, secs > 0 ? k / secs : 0, (unsigned long long)frames);
    vl_v4l2_ioctl(d.fd, VIDIOC_STREAMOFF, &type);
    close(d.fd);
    vl_raw_volume_free(&vol);
    return status;
}
