/* voxlum capture: list V4L2 devices, or capture a volume slice by slice and write it as NRRD. */
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "capture_out.h"
#include "cli.h"
#include "slice_ring.h"
#include "v4l2_source.h"
#include "v4l2_util.h"
#include "vl_error.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: voxlum capture --list [--device PATH]\n"
            "       voxlum capture --device /dev/videoN --dims X,Y,Z [options] -o OUT.nhdr\n"
            "\n"
            "Captures slices from a V4L2 device into a volume (each frame a slice) and writes\n"
            "the assembled volume as NRRD (OUT.nhdr + OUT.raw), then prints the counters.\n"
            "  --format F        GREY, Y10, Y12 or Y16 (default: the first of GREY, Y16, Y12, Y10\n"
            "                    the device offers at the slice size)\n"
            "  --index MODE      sequence (default): frame k fills z = k mod Z;\n"
            "                    marker: each frame's first row carries z and seq (frames are\n"
            "                    X x (Y+1)), as voxlum-produce writes them\n"
            "  --input NAME|N    select the device input first (name prefix or index)\n"
            "  --ctrl NAME=VAL   set a control on every open (repeatable, at most %d)\n"
            "  --buffers N       mmap buffers (default 4)\n"
            "  --spacing X,Y,Z   voxel spacing written to the header (default 1,1,1)\n"
            "  --fps F           frames per second of the commit loop (default 60)\n"
            "stop when (default --complete):\n"
            "  --frames N        N slices are in the volume\n"
            "  --complete        every slice has been written at least once\n"
            "  --complete-after-reopen   the device was lost and reopened, and every slice\n"
            "                    has been written again since\n"
            "  --timeout-s S     give up after S seconds (default 60): exit status 3\n"
            "SIGINT or SIGTERM stops early (exit status 4); both write what there is.\n"
            "The last line is machine-readable: VL-CAPTURE key=value ...\n",
            VL_V4L2_MAX_CTRLS);
}

static int parse_u32_list(const char *s, uint32_t *out, int n)
{
    for (int i = 0; i < n; i++) {
        char *end;
        unsigned long v = strtoul(s, &end, 10);
        if (end == s || v == 0 || v > 65535 || (i < n - 1 ? *end != ',' : *end != 0))
            return -1;
        out[i] = (uint32_t)v;
        s = end + 1;
    }
    return 0;
}

static int parse_d_list(const char *s, double *out, int n)
{
    for (int i = 0; i < n; i++) {
        char *end;
        out[i] = strtod(s, &end);
        if (end == s || !(out[i] > 0) || (i < n - 1 ? *end != ',' : *end != 0))
            return -1;
        s = end + 1;
    }
    return 0;
}

static int node_order(const void *a, const void *b)
{
    const char *x = *(const char *const *)a, *y = *(const char *const *)b;
    size_t px = strcspn(x, "0123456789"), py = strcspn(y, "0123456789");
    int c = strncmp(x, y, px < py ? px : py);
    if (c || px != py)
        return c ? c : (px < py ? -1 : 1);
    return atoi(x + px) - atoi(y + py);
}

static int list_devices(const char *only)
{
    static char text[65536];
    if (only) {
        text[0] = 0;
        int r = vl_v4l2_describe_device(only, text, sizeof text);
        fputs(text, stdout);
        return r ? 1 : 0;
    }
    DIR *d = opendir("/dev");
    if (!d) {
        fprintf(stderr, "voxlum capture: /dev: %s\n", strerror(errno));
        return 1;
    }
    char *names[256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 256)
        if (!strncmp(e->d_name, "video", 5) || !strncmp(e->d_name, "v4l-touch", 9))
            names[n++] = strdup(e->d_name);
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], node_order);
    if (!n)
        printf("no V4L2 devices (/dev/video*, /dev/v4l-touch*)\n");
    for (int i = 0; i < n; i++) {
        char path[300];
        snprintf(path, sizeof path, "/dev/%s", names[i]);
        text[0] = 0;
        vl_v4l2_describe_device(path, text, sizeof text);
        fputs(text, stdout);
        free(names[i]);
    }
    return 0;
}

/* The source runs on its own thread so that a slow device never holds up a frame. */
typedef struct {
    vl_v4l2_source *src;
    volatile sig_atomic_t stop;
    pthread_mutex_t lock;
    vl_v4l2_stats stats; /* a copy, under lock, for the render loop */
} source_thread;

static void *source_main(void *arg)
{
    source_thread *t = arg;
    while (!t->stop) {
        vl_v4l2_source_poll(t->src, 20);
        vl_v4l2_stats st = vl_v4l2_source_get_stats(t->src);
        pthread_mutex_lock(&t->lock);
        t->stats = st;
        pthread_mutex_unlock(&t->lock);
    }
    return NULL;
}

static void log_line(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "voxlum %s\n", line);
    fflush(stderr);
}

typedef enum { STOP_COMPLETE, STOP_FRAMES, STOP_AFTER_REOPEN } stop_rule;

/* SIGINT/SIGTERM end the capture early: the counters and the volume so far are kept. */
static volatile sig_atomic_t interrupted;
static void on_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

typedef struct {
    vl_v4l2_config vc;
    uint32_t dims[3];
    double spacing[3];
    double fps, timeout_s;
    uint64_t frames;
    stop_rule stop;
    const char *out;
} capture_opts;

static int parse_args(int argc, char **argv, capture_opts *o, int *list)
{
    vl_v4l2_config_defaults(&o->vc);
    o->vc.device = NULL;
    o->spacing[0] = o->spacing[1] = o->spacing[2] = 1;
    o->fps = 60;
    o->timeout_s = 60;
    o->stop = STOP_COMPLETE;
    int have_dims = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int takes = 1;
        if (!strcmp(a, "--list")) {
            *list = 1;
            takes = 0;
        } else if (!strcmp(a, "--complete")) {
            o->stop = STOP_COMPLETE;
            takes = 0;
        } else if (!strcmp(a, "--complete-after-reopen")) {
            o->stop = STOP_AFTER_REOPEN;
            takes = 0;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            exit(0);
        } else if (!v) {
            fprintf(stderr, "voxlum capture: %s: missing value or unknown option\n", a);
            return -1;
        } else if (!strcmp(a, "--device")) {
            o->vc.device = v;
        } else if (!strcmp(a, "--dims")) {
            if (parse_u32_list(v, o->dims, 3))
                goto bad;
            have_dims = 1;
        } else if (!strcmp(a, "--spacing")) {
            if (parse_d_list(v, o->spacing, 3))
                goto bad;
        } else if (!strcmp(a, "--format")) {
            o->vc.fourcc = vl_fourcc_parse(v);
            if (!vl_v4l2_usable_bpp(o->vc.fourcc)) {
                fprintf(stderr, "voxlum capture: --format %s: voxlum takes GREY, Y10, Y12 or Y16\n",
                        v);
                return -1;
            }
        } else if (!strcmp(a, "--index")) {
            if (!strcmp(v, "sequence"))
                o->vc.index_mode = VL_V4L2_INDEX_SEQUENCE;
            else if (!strcmp(v, "marker"))
                o->vc.index_mode = VL_V4L2_INDEX_MARKER;
            else
                goto bad;
        } else if (!strcmp(a, "--input")) {
            o->vc.input = v;
        } else if (!strcmp(a, "--ctrl")) {
            if (o->vc.n_ctrls >= VL_V4L2_MAX_CTRLS)
                goto bad;
            o->vc.ctrls[o->vc.n_ctrls++] = v;
        } else if (!strcmp(a, "--buffers")) {
            o->vc.n_buffers = (uint32_t)atoi(v);
        } else if (!strcmp(a, "--fps")) {
            o->fps = atof(v);
            if (!(o->fps > 0 && o->fps <= 1000))
                goto bad;
        } else if (!strcmp(a, "--timeout-s")) {
            o->timeout_s = atof(v);
            if (!(o->timeout_s > 0))
                goto bad;
        } else if (!strcmp(a, "--frames")) {
            o->frames = strtoull(v, NULL, 10);
            o->stop = STOP_FRAMES;
            if (!o->frames)
                goto bad;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            o->out = v;
        } else {
            fprintf(stderr, "voxlum capture: unknown option %s (--help lists them)\n", a);
            return -1;
        }
        i += takes;
        continue;
    bad:
        fprintf(stderr, "voxlum capture: %s %s: bad value\n", a, v);
        return -1;
    }
    if (*list)
        return 0;
    if (!o->vc.device || !have_dims || !o->out) {
        fprintf(stderr, "voxlum capture: needs --device, --dims and -o (or --list)\n");
        return -1;
    }
    o->vc.width = o->dims[0];
    o->vc.height = o->dims[1];
    o->vc.depth = o->dims[2];
    o->vc.log = log_line;
    return 0;
}

static int all_newer(const vl_volume *v, const uint64_t *gen, uint32_t depth)
{
    for (uint32_t z = 0; z < depth; z++)
        if (vl_volume_slice_generation(v, z) <= (gen ? gen[z] : 0))
            return 0;
    return 1;
}

/* The render loop stand-in: commit at each frame start, then "show" the frame. */
static int run_loop(const capture_opts *o, vl_slice_inbox *ib, vl_volume *vol, source_thread *t,
                    int *timed_out)
{
    uint64_t t0 = vl_fw_now_us(), period = (uint64_t)(1e6 / o->fps);
    uint64_t seen_reopens = 0, *gen = calloc(o->dims[2], sizeof *gen);
    if (!gen)
        return VL_ERR_NOMEM;
    for (;;) {
        uint64_t start = vl_fw_now_us();
        vl_slice_inbox_commit(ib, vol);
        vl_slice_inbox_frame_shown(ib, vl_fw_now_us());
        pthread_mutex_lock(&t->lock);
        uint64_t reopens = t->stats.reopens;
        pthread_mutex_unlock(&t->lock);
        if (reopens > seen_reopens) {
            seen_reopens = reopens;
            for (uint32_t z = 0; z < o->dims[2]; z++)
                gen[z] = vl_volume_slice_generation(vol, z);
        }
        vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
        if ((o->stop == STOP_FRAMES && c.committed >= o->frames) ||
            (o->stop == STOP_COMPLETE && all_newer(vol, NULL, o->dims[2])) ||
            (o->stop == STOP_AFTER_REOPEN && seen_reopens && all_newer(vol, gen, o->dims[2])))
            break;
        if ((double)(start - t0) / 1e6 > o->timeout_s || interrupted) {
            *timed_out = 1;
            break;
        }
        uint64_t spent = vl_fw_now_us() - start;
        if (spent < period)
            usleep((useconds_t)(period - spent));
    }
    free(gen);
    return VL_OK;
}

static void report(const capture_opts *o, vl_slice_inbox *ib, const vl_volume *vol,
                   const vl_v4l2_stats *st, uint32_t fourcc, double secs, int timed_out)
{
    vl_slice_inbox_counters c = vl_slice_inbox_get_counters(ib);
    char line[512], f[16];
    uint32_t filled = 0;
    for (uint32_t z = 0; z < o->dims[2]; z++)
        filled += vl_volume_slice_generation(vol, z) > 0;
    vl_slice_inbox_format_counters(&c, line, sizeof line);
    printf("capture: slices %s\n", line);
    printf("capture: frames %llu, repeats %llu, unmarked %llu, sequence gaps %llu, bad size %llu, "
           "losses %llu, reopens %llu, %.1f s\n",
           (unsigned long long)st->frames, (unsigned long long)st->repeats,
           (unsigned long long)st->unmarked, (unsigned long long)st->seq_gaps,
           (unsigned long long)st->bad_size, (unsigned long long)st->losses,
           (unsigned long long)st->reopens, secs);
    double mean = c.latency_count ? (double)c.latency_sum_us / c.latency_count / 1000.0 : 0;
    printf(
        "VL-CAPTURE format=%s received=%llu committed=%llu dropped=%llu gap=%llu size=%llu "
        "z=%llu overflow=%llu corrupt=%llu frames=%llu repeats=%llu unmarked=%llu "
        "seq_gaps=%llu losses=%llu reopens=%llu since_reopen=%llu filled=%u/%u "
        "latency_mean_ms=%.2f latency_max_ms=%.2f seconds=%.1f timed_out=%d\n",
        vl_fourcc_str(fourcc, f), (unsigned long long)c.received, (unsigned long long)c.committed,
        (unsigned long long)c.dropped, (unsigned long long)c.dropped_by[VL_DROP_GAP],
        (unsigned long long)c.dropped_by[VL_DROP_SIZE], (unsigned long long)c.dropped_by[VL_DROP_Z],
        (unsigned long long)c.dropped_by[VL_DROP_OVERFLOW],
        (unsigned long long)c.dropped_by[VL_DROP_CORRUPT], (unsigned long long)st->frames,
        (unsigned long long)st->repeats, (unsigned long long)st->unmarked,
        (unsigned long long)st->seq_gaps, (unsigned long long)st->losses,
        (unsigned long long)st->reopens, (unsigned long long)st->slices_since_reopen, filled,
        o->dims[2], mean, c.latency_max_us / 1000.0, secs, timed_out);
    fflush(stdout);
}

static int capture(const capture_opts *o)
{
    int status = 1;
    char err[8192];
    vl_sample_type type = (o->vc.fourcc == 0 || vl_v4l2_usable_bpp(o->vc.fourcc) == 1) ? VL_U8
                                                                                       : VL_U16;
    /* An automatic format is only known after negotiation; the inbox is made for U8 and
     * remade below if the device settled on a 16-bit format. */
    vl_slice_inbox_config ic = {o->dims[0], o->dims[1], o->dims[2], type, 0};
    vl_slice_inbox *ib = NULL;
    vl_v4l2_source *src = NULL;
    vl_volume *vol = NULL;
    void *data = NULL;
    if (vl_slice_inbox_create(&ib, &ic)) {
        fprintf(stderr, "voxlum capture: cannot make a %ux%ux%u slice inbox\n", o->dims[0],
                o->dims[1], o->dims[2]);
        return 1;
    }
    int rc = vl_v4l2_source_create(&src, &o->vc, ib, err, sizeof err);
    if (rc) {
        fprintf(stderr, "voxlum capture: %s\n", err);
        goto out_inbox;
    }
    uint32_t fourcc = vl_v4l2_source_fourcc(src);
    if (vl_v4l2_usable_bpp(fourcc) == 2 && type == VL_U8) {
        vl_v4l2_source_destroy(src);
        vl_slice_inbox_destroy(ib);
        src = NULL;
        ic.type = type = VL_U16;
        capture_opts o2 = *o;
        o2.vc.fourcc = fourcc;
        if (vl_slice_inbox_create(&ib, &ic) ||
            vl_v4l2_source_create(&src, &o2.vc, ib, err, sizeof err)) {
            fprintf(stderr, "voxlum capture: %s\n", err);
            goto out_inbox;
        }
    }
    if (vl_volume_create(&vol, o->dims, o->spacing, vl_value_map_for_type(type))) {
        fprintf(stderr, "voxlum capture: cannot make a %ux%ux%u volume\n", o->dims[0], o->dims[1],
                o->dims[2]);
        goto out_source;
    }
    char f[16];
    fprintf(stderr, "voxlum capture: streaming %s %ux%u from %s, %s index, %u slices\n",
            vl_fourcc_str(fourcc, f), o->dims[0],
            o->dims[1] + (o->vc.index_mode == VL_V4L2_INDEX_MARKER), o->vc.device,
            o->vc.index_mode == VL_V4L2_INDEX_MARKER ? "marker" : "sequence", o->dims[2]);
    fflush(stderr);

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    source_thread t = {.src = src, .stop = 0};
    pthread_mutex_init(&t.lock, NULL);
    pthread_t th;
    if (pthread_create(&th, NULL, source_main, &t)) {
        fprintf(stderr, "voxlum capture: cannot start the source thread\n");
        goto out_volume;
    }
    int timed_out = 0;
    uint64_t t0 = vl_fw_now_us();
    rc = run_loop(o, ib, vol, &t, &timed_out);
    t.stop = 1;
    pthread_join(th, NULL);
    vl_slice_inbox_commit(ib, vol); /* what arrived while stopping */
    vl_slice_inbox_frame_shown(ib, vl_fw_now_us());
    vl_v4l2_stats st = vl_v4l2_source_get_stats(src);
    report(o, ib, vol, &st, fourcc, (double)(vl_fw_now_us() - t0) / 1e6, timed_out);

    size_t n = (size_t)o->dims[0] * o->dims[1] * o->dims[2];
    data = malloc(n * vl_type_size(type));
    vl_err e;
    if (!data || vl_capture_read_back(vol, type, data) ||
        vl_capture_write_nrrd(o->out, o->dims, o->spacing, type, data, &e)) {
        fprintf(stderr, "voxlum capture: %s\n", data ? e.msg : "out of memory");
    } else {
        status = interrupted ? 4 : timed_out ? 3 : rc ? 1 : 0;
        if (timed_out)
            fprintf(stderr, "voxlum capture: %s; wrote what there is to %s\n",
                    interrupted ? "stopped by a signal" : "timed out", o->out);
    }
    free(data);
    pthread_mutex_destroy(&t.lock);
out_volume:
    vl_volume_destroy(vol);
out_source:
    vl_v4l2_source_destroy(src);
out_inbox:
    vl_slice_inbox_destroy(ib);
    return status;
}

int vl_cmd_capture(int argc, char **argv)
{
    capture_opts o;
    memset(&o, 0, sizeof o);
    int list = 0;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (parse_args(argc, argv, &o, &list))
        return 2;
    if (list)
        return list_devices(o.vc.device);
    return capture(&o);
}
