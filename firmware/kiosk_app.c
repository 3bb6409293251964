/* The kiosk program: one event loop over file descriptors (signalfd, timerfd, an eventfd
 * the source thread rings, the knob devices), on the monotonic clock or, for the desktop
 * simulation, on a virtual one that advances by each frame's real render time. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/timerfd.h>
#include <unistd.h>
#include "board.h"
#include "kiosk.h"
#include "kiosk_app.h"
#include "kiosk_events.h"
#include "knobs_dev.h"
#include "v4l2_util.h"
#include "watchdog.h"
#include "vl_error.h"
#include "vl_ini.h"
#include "vl_io.h"

#define MAX_SETS 64
#define MAX_KNOB_LINES 64
#define MAX_FILE_BYTES (64u << 20)
#define STALL_US 2000000 /* a live device without a slice this long is "stalled" */
#define BACKOFF_MIN_MS 100
#define BACKOFF_MAX_MS 2000
#define NONE UINT64_MAX
#define FILE_INBOX_BYTES (4u << 20) /* a file source's inbox: 64 slices of 256 x 256 bytes */

static const char *prog = "voxlum-kiosk";

#define die_line(...)                                                                              \
    (fprintf(stderr, "%s: ", prog), fprintf(stderr, __VA_ARGS__), fputc('\n', stderr))

static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: %s SCENE [--board FILE] [--display "
        "drm[:/dev/dri/cardN]|fbdev:/dev/fbN|sdl|file:PATTERN]\n"
        "       [--source file:PATH[@RATE]|v4l2:/dev/videoN[,OPT=VALUE]...] [--loop]\n"
        "       [--knobs FILE]\n"
        "       [--knob KEY=VALUE]... [--events FILE] [--frames N] [--seconds S]\n"
        "       [--budget MS] [--idle MS] [--log FILE.csv] [--clock real|virtual]\n"
        "       [--threads T] [--overlay on|off] [--set section.key=value]...\n"
        "  --board    a board file (docs/kiosk.md): display, render, kiosk, source and knobs;\n"
        "             the command line overrides it\n"
        "  --display  where frames go (default fbdev:/dev/fb0); file:out/f-%%04d.png every\n"
        "             frame, file:last.png only the last\n"
        "  --source   file:PATH@RATE replays a volume file at RATE slices/s (no @RATE: all\n"
        "             at once; --loop: again and again); v4l2:/dev/videoN captures slices\n"
        "             the size of the scene's volume, with the board's [source] options\n"
        "             input=NAME|N, format=GREY|Y10|Y12|Y16, marker=on|off, ctrl=NAME=VALUE\n"
        "             (repeatable), e.g. v4l2:/dev/video0,input=1,marker=on.\n"
        "             Default: the scene's volume at once.\n"
        "  --knobs    a knobs file's [knobs] section (docs/knobs.md); --knob adds one line\n"
        "  --events   timed knob events, one a line: 'T_MS KNOB DELTA' or\n"
        "             'T_MS button KNOB[.B] press|release' (a regular file)\n"
        "  --frames N stop after N frames; --seconds S: after S seconds of the clock\n"
        "  --budget   frame budget, ms (default 100): coarse frames while input is active\n"
        "             fit in it; --idle MS (default 250): idle input before the full frame\n"
        "  --log      one CSV row per flushed frame: frame,t_ms,kind,render_ms,tiles,latency_ms\n"
        "  --overlay  on (default) draws the knob, source and rate lines over the picture;\n"
        "             off: the screen shows the frame exactly as `voxlum render` gives it\n"
        "  --clock    virtual (the default with --events): the clock jumps to the next\n"
        "             event and advances by each frame's render time; the run ends when\n"
        "             nothing more can happen. real (default otherwise): the monotonic clock\n",
        prog);
}

/* ---- files ---- */

/* A whole regular file, NUL-terminated. A FIFO, a device or a directory is refused:
 * a replay must be a file that can be read to its end at once. */
static int read_regular(const char *what, const char *path, char **out, size_t *len)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        die_line("%s %s: %s", what, path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) || !S_ISREG(st.st_mode)) {
        die_line("%s %s: not a regular file (a FIFO or device cannot be replayed)", what, path);
        close(fd);
        return -1;
    }
    if ((uint64_t)st.st_size > MAX_FILE_BYTES) {
        die_line("%s %s: larger than %u MiB", what, path, MAX_FILE_BYTES >> 20);
        close(fd);
        return -1;
    }
    char *buf = malloc((size_t)st.st_size + 1);
    if (!buf) {
        die_line("%s %s: out of memory for %llu bytes", what, path,
                 (unsigned long long)st.st_size + 1);
        close(fd);
        return -1;
    }
    size_t n = 0;
    while (n < (size_t)st.st_size) {
        ssize_t r = read(fd, buf + n, (size_t)st.st_size - n);
        if (r <= 0)
            break;
        n += (size_t)r;
    }
    close(fd);
    if (n != (size_t)st.st_size) {
        die_line("%s %s: cannot read", what, path);
        free(buf);
        return -1;
    }
    buf[n] = 0;
    *out = buf;
    *len = n;
    return 0;
}

/* ---- options ---- */

typedef struct {
    const char *scene_path, *board_path, *display, *source, *events, *knobs_path, *log_path;
    long frames;
    double seconds, budget_ms, idle_ms;
    int loop, clock; /* clock: -1 default, 0 real, 1 virtual */
    int overlay;     /* -1 default (the board's, else on), 0 off, 1 on */
    long threads;
    const char *knob_lines[MAX_KNOB_LINES];
    int n_knob_lines;
    char *sets[MAX_SETS];
    int n_sets;
} app_opts;

static int number_arg(const char *opt, const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!*s || *end || errno || !(v >= lo && v <= hi)) {
        die_line("%s: '%s' is not a number in %g..%g", opt, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_args(int argc, char **argv, app_opts *o)
{
    o->clock = -1;
    o->overlay = -1;
    o->threads = -1;
    o->budget_ms = o->idle_ms = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        double d;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(a, "--loop")) {
            o->loop = 1;
        } else if (!strncmp(a, "--set=", 6)) {
            if (o->n_sets == MAX_SETS) {
                die_line("--set: at most %d", MAX_SETS);
                return -1;
            }
            o->sets[o->n_sets++] = argv[i] + 6;
        } else if (a[0] != '-') {
            if (o->scene_path) {
                die_line("unexpected argument '%s'", a);
                return -1;
            }
            o->scene_path = a;
        } else if (!v) {
            die_line("%s needs a value (%s --help)", a, prog);
            return -1;
        } else {
            i++;
            if (!strcmp(a, "--set")) {
                if (o->n_sets == MAX_SETS) {
                    die_line("--set: at most %d", MAX_SETS);
                    return -1;
                }
                o->sets[o->n_sets++] = argv[i];
            } else if (!strcmp(a, "--board")) {
                o->board_path = v;
            } else if (!strcmp(a, "--display")) {
                o->display = v;
            } else if (!strcmp(a, "--source")) {
                o->source = v;
            } else if (!strcmp(a, "--events")) {
                o->events = v;
            } else if (!strcmp(a, "--knobs")) {
                o->knobs_path = v;
            } else if (!strcmp(a, "--log")) {
                o->log_path = v;
            } else if (!strcmp(a, "--knob")) {
                if (o->n_knob_lines == MAX_KNOB_LINES) {
                    die_line("--knob: at most %d", MAX_KNOB_LINES);
                    return -1;
                }
                o->knob_lines[o->n_knob_lines++] = v;
            } else if (!strcmp(a, "--frames")) {
                if (number_arg(a, v, 1, 1e9, &d) || d != (long)d)
                    return -1;
                o->frames = (long)d;
            } else if (!strcmp(a, "--seconds")) {
                if (number_arg(a, v, 0.001, 1e7, &o->seconds))
                    return -1;
            } else if (!strcmp(a, "--budget")) {
                if (number_arg(a, v, 1, 60000, &o->budget_ms))
                    return -1;
            } else if (!strcmp(a, "--idle")) {
                if (number_arg(a, v, 0, 600000, &o->idle_ms))
                    return -1;
            } else if (!strcmp(a, "--threads")) {
                if (number_arg(a, v, 0, 256, &d) || d != (long)d)
                    return -1;
                o->threads = (long)d;
            } else if (!strcmp(a, "--overlay")) {
                if (!v || (strcmp(v, "on") && strcmp(v, "off"))) {
                    die_line("--overlay: expected on or off, got '%s'", v ? v : "");
                    return -1;
                }
                o->overlay = !strcmp(v, "on");
            } else if (!strcmp(a, "--clock")) {
                if (strcmp(v, "real") && strcmp(v, "virtual")) {
                    die_line("--clock: expected real or virtual, got '%s'", v);
                    return -1;
                }
                o->clock = !strcmp(v, "virtual");
            } else {
                die_line("unexpected argument '%s'", a);
                return -1;
            }
        }
    }
    if (!o->scene_path) {
        usage(stderr);
        return -1;
    }
    return 0;
}

/* ---- the run ---- */

typedef struct {
    app_opts o;
    vl_board board;
    vl_knob_config knobs;
    vl_scene scene;
    vl_file_source *fs;
    vl_v4l2_source *v4l2;
    vl_v4l2_config vc;
    vl_slice_inbox *inbox;
    vl_volume *volume;
    vl_display *display;
    vl_kiosk *kiosk;
    vl_event_script events;
    size_t next_event;
    FILE *csv;
    uint64_t start_us;
    int virtual_clock;
    /* the source thread (real clock) */
    pthread_t source_thread;
    int source_thread_running;
    int wake_fd; /* eventfd: the source thread offered slices */
    int stop_fd; /* eventfd: the source thread is to stop */
    atomic_uint_fast64_t first_arrival_us, last_slice_us;
    atomic_int source_done, device_open;
    char dir[VL_PATH_MAX];
    char v4l2_device[VL_PATH_MAX]; /* the v4l2: spec's path, its options cut off */
    uint64_t update_now;           /* the clock at the update under way */
    int sig_fd;
} app;

static void scene_dir(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, len, ".");
    else
        snprintf(dir, len, "%.*s", slash == path ? 1 : (int)(slash - path), path);
}

/* --set section.key=value: [knobs] keys go to the knob mapping, the board's own sections
 * ([board], [display], [kiosk], [source]) to the board, the rest to the scene, each
 * through its reader's key table. */
static int apply_set(vl_scene *scene, vl_board *board, vl_knob_config *knobs,
                     const char *assignment, vl_err *e)
{
    char buf[VL_INI_LINE_MAX], *section, *key, *value;
    if (strlen(assignment) >= sizeof buf)
        return vl_scene_override(scene, assignment, e); /* its message for these */
    strcpy(buf, assignment);
    if (vl_ini_split_override(buf, &section, &key, &value, e))
        return -1;
    if (!strcmp(section, "knobs")) {
        vl_ini_item it = {VL_INI_KEY, 0, "knobs", key, value};
        vl_ini_where w = {"--set", 0, "knobs", NULL};
        int rc = vl_knob_config_key(knobs, &it, &w, e);
        return rc ? rc : vl_knob_config_check(knobs, "--set", e);
    }
    if (strcmp(section, "render") && vl_board_has_section(section)) {
        int rc = vl_board_set(board, section, key, value, e);
        /* the render size the board file gives has been applied already */
        if (rc == 0 && board->render_width)
            scene->render.width = board->render_width;
        if (rc == 0 && board->render_height)
            scene->render.height = board->render_height;
        return rc;
    }
    return vl_scene_override(scene, assignment, e);
}

/* The scene file (read once: scene keys and its [knobs]), then the board file over it,
 * then --knobs, --knob and --set over both. */
static int load_config(app *a, vl_scene *scene, vl_board *board, vl_knob_config *knobs)
{
    const app_opts *o = &a->o;
    char *text, err[600];
    size_t len;
    vl_err e = {{0}};
    vl_board_defaults(board);
    vl_knob_config_defaults(knobs);
    if (read_regular("scene", o->scene_path, &text, &len))
        return -1;
    vl_ini_section_reader knob_reader = {"knobs", vl_knob_config_key, knobs};
    int rc = vl_scene_parse_with(text, len, o->scene_path, scene, &knob_reader, &e);
    if (rc == 0)
        rc = vl_knob_config_check(knobs, o->scene_path, &e);
    if (rc)
        die_line("%s", e.msg);
    free(text);
    if (rc)
        return -1;
    if (o->board_path) {
        if (read_regular("board file", o->board_path, &text, &len))
            return -1;
        rc = vl_board_parse(board, knobs, text, len, o->board_path, err, sizeof err);
        free(text);
        if (rc) {
            die_line("%s", err);
            return -1;
        }
        if (board->render_width)
            scene->render.width = board->render_width;
        if (board->render_height)
            scene->render.height = board->render_height;
        if (board->has_tile)
            scene->render.tile = board->tile;
        if (board->has_threads)
            scene->render.threads = board->threads;
        if (board->has_format)
            scene->render.format = board->format;
    }
    if (o->knobs_path) {
        if (read_regular("knobs file", o->knobs_path, &text, &len))
            return -1;
        rc = vl_knob_config_parse(knobs, text, len, o->knobs_path, err, sizeof err);
        free(text);
        if (rc) {
            die_line("%s", err);
            return -1;
        }
    }
    for (int i = 0; i < o->n_knob_lines; i++)
        if (vl_knob_config_set(knobs, o->knob_lines[i], err, sizeof err)) {
            die_line("--knob: %s", err);
            return -1;
        }
    for (int i = 0; i < o->n_sets; i++)
        if (apply_set(scene, board, knobs, o->sets[i], &e)) {
            die_line("%s", e.msg);
            return -1;
        }
    return 0;
}

/* file:PATH[@RATE], or the scene's volume when spec is NULL. */
static int open_file_source(app *a, const char *spec)
{
    vl_scene_volume sv = a->scene.volume;
    vl_file_source_config fc;
    vl_file_source_config_defaults(&fc);
    fc.loop = a->o.loop;
    if (spec) {
        const char *at = strrchr(spec, '@');
        size_t n = at ? (size_t)(at - spec) : strlen(spec);
        if (n == 0 || n >= sizeof sv.file) {
            die_line("--source file:%s: expected file:PATH[@RATE]", spec);
            return -1;
        }
        memset(&sv, 0, sizeof sv);
        sv.slope = 1;
        memcpy(sv.file, spec, n);
        sv.file[n] = 0;
        if (at && number_arg("--source rate", at + 1, 0, 1e6, &fc.rate_hz))
            return -1;
    } else if (sv.file[0] != '/') {
        if (strlen(a->dir) + 1 + strlen(a->scene.volume.file) >= sizeof sv.file) {
            die_line("%s: volume path too long", a->o.scene_path);
            return -1;
        }
        size_t dl = strlen(a->dir);
        memcpy(sv.file, a->dir, dl);
        sv.file[dl] = '/';
        memcpy(sv.file + dl + 1, a->scene.volume.file, strlen(a->scene.volume.file) + 1);
    }
    vl_err err = {{0}};
    if (vl_file_source_open_volume(&a->fs, &sv, &fc, &err)) {
        die_line("source: %s", err.msg);
        return -1;
    }
    vl_file_source_info info = vl_file_source_get_info(a->fs);
    /* a file source waits for room (vl_file_source_pump): a few slices are enough */
    size_t slice_bytes = (size_t)info.dims[0] * info.dims[1] * vl_type_size(info.type);
    uint32_t slots = (uint32_t)(FILE_INBOX_BYTES / slice_bytes);
    vl_slice_inbox_config ic = {info.dims[0], info.dims[1], info.dims[2], info.type,
                                slots < 4                  ? 4
                                : slots > info.dims[2] + 8 ? 0
                                                           : slots};
    /* the value map `voxlum render` takes for the same file, so the pixels agree */
    vl_value_map map = vl_value_map_for_range(info.type, info.data_min, info.data_max);
    int rc = vl_slice_inbox_create(&a->inbox, &ic);
    if (rc == VL_OK)
        rc = vl_volume_create(&a->volume, info.dims, info.spacing, map);
    if (rc != VL_OK) {
        die_line("cannot hold a %ux%ux%u volume: %s", info.dims[0], info.dims[1], info.dims[2],
                 vl_strerror(rc));
        return -1;
    }
    return 0;
}

static void v4l2_log(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "%s: source: %s\n", prog, line);
}

/* v4l2:/dev/videoN: slices the size of the scene's volume (which gives the spacing). A
 * device absent at start is waited for (the loop retries with back-off); the slice type
 * is the board's pixel_format's, else 8-bit until the device says otherwise. */
_Static_assert(VL_BOARD_MAX_CTRLS == VL_V4L2_MAX_CTRLS,
               "the board's controls all reach the source");

static int open_v4l2_source(app *a, const char *device)
{
    vl_err e = {{0}};
    vl_raw_volume raw;
    if (vl_volume_file_load(&a->scene.volume, a->dir, &raw, &e)) {
        die_line("the scene's volume gives the slice size: %s", e.msg);
        return -1;
    }
    uint32_t dims[3] = {raw.dims[0], raw.dims[1], raw.dims[2]};
    double spacing[3] = {raw.spacing[0], raw.spacing[1], raw.spacing[2]};
    vl_raw_volume_free(&raw);
    vl_v4l2_config_defaults(&a->vc);
    a->vc.device = device;
    for (uint32_t i = 0; i < a->board.n_ctrls && i < VL_V4L2_MAX_CTRLS; i++)
        a->vc.ctrls[a->vc.n_ctrls++] = a->board.ctrls[i];
    a->vc.width = dims[0];
    a->vc.height = dims[1];
    a->vc.depth = dims[2];
    a->vc.fourcc = a->board.pixel_fourcc;
    a->vc.index_mode = a->board.marker ? VL_V4L2_INDEX_MARKER : VL_V4L2_INDEX_SEQUENCE;
    a->vc.input = a->board.input[0] ? a->board.input : NULL;
    a->vc.log = v4l2_log;
    vl_sample_type type = a->vc.fourcc && vl_v4l2_usable_bpp(a->vc.fourcc) == 2 ? VL_U16 : VL_U8;
    char err[8192];
    for (int attempt = 0; attempt < 2; attempt++) {
        vl_slice_inbox_config ic = {dims[0], dims[1], dims[2], type, 0};
        if (vl_slice_inbox_create(&a->inbox, &ic)) {
            die_line("out of memory");
            return -1;
        }
        int rc = vl_v4l2_source_create(&a->v4l2, &a->vc, a->inbox, err, sizeof err);
        if (rc == VL_ERR_NO_DEVICE) {
            fprintf(stderr, "%s: source: %s; waiting for it\n", prog, err);
            a->v4l2 = NULL;
            break;
        }
        if (rc) {
            die_line("source: %s", err);
            return -1;
        }
        uint32_t got = vl_v4l2_source_fourcc(a->v4l2);
        vl_sample_type need = vl_v4l2_usable_bpp(got) == 2 ? VL_U16 : VL_U8;
        if (need == type)
            break;
        /* the format is known only after negotiation: remake the inbox for it */
        vl_v4l2_source_destroy(a->v4l2);
        vl_slice_inbox_destroy(a->inbox);
        a->v4l2 = NULL;
        a->inbox = NULL;
        a->vc.fourcc = got;
        type = need;
    }
    if (vl_volume_create(&a->volume, dims, spacing, vl_value_map_for_type(type))) {
        die_line("cannot hold a %ux%ux%u volume", dims[0], dims[1], dims[2]);
        return -1;
    }
    return 0;
}

static int open_source(app *a)
{
    const char *s = a->o.source                 ? a->o.source
                    : a->board.source_device[0] ? a->board.source_device
                                                : NULL;
    if (!s)
        return open_file_source(a, NULL);
    if (!strncmp(s, "file:", 5) && s[5])
        return open_file_source(a, s + 5);
    if (!strncmp(s, "v4l2:", 5) && s[5]) {
        vl_err e = {{0}};
        if (vl_board_source_options(&a->board, s + 5, a->v4l2_device, sizeof a->v4l2_device, &e)) {
            die_line("%s", e.msg);
            return -1;
        }
        return open_v4l2_source(a, a->v4l2_device);
    }
    die_line("source '%s': expected file:PATH[@RATE] or v4l2:/dev/videoN", s);
    return -1;
}

/* ---- the source thread (real clock): capture keeps up whatever the render time ---- */

static void ring(int fd)
{
    uint64_t one = 1;
    ssize_t r = write(fd, &one, sizeof one);
    (void)r; /* a full counter already wakes the loop */
}

static void note_arrival(app *a, uint64_t t)
{
    uint_fast64_t none = NONE;
    atomic_compare_exchange_strong(&a->first_arrival_us, &none, t);
    atomic_store(&a->last_slice_us, t);
    ring(a->wake_fd);
}

static void *source_main(void *arg)
{
    app *a = arg;
    uint32_t backoff_ms = BACKOFF_MIN_MS;
    uint64_t next_try = 0;
    for (;;) {
        struct pollfd p = {a->stop_fd, POLLIN, 0};
        int timeout_ms = 100;
        if (a->fs) {
            uint64_t now = vl_fw_now_us();
            int n = vl_file_source_pump(a->fs, a->inbox, now);
            if (n > 0)
                note_arrival(a, now);
            if (n == VL_ERR_NO_DATA) {
                atomic_store(&a->source_done, 1);
                ring(a->wake_fd);
                timeout_ms = -1;
            } else {
                /* all sent: pump once more at once, which reports the end; due slices
                 * that found the inbox full: again once the loop has taken some */
                uint64_t w = vl_file_source_wait_us(a->fs, vl_fw_now_us());
                timeout_ms = w == UINT64_MAX ? 0 : (int)((w + 999) / 1000);
                if (w == 0 && n == 0)
                    timeout_ms = 1;
            }
        } else if (!a->v4l2) {
            /* the device was absent at start: try again with back-off */
            uint64_t now = vl_fw_now_us();
            if (now >= next_try) {
                char err[8192];
                if (vl_v4l2_source_create(&a->v4l2, &a->vc, a->inbox, err, sizeof err) == 0) {
                    atomic_store(&a->device_open, 1);
                    ring(a->wake_fd);
                    continue;
                }
                a->v4l2 = NULL;
                next_try = now + (uint64_t)backoff_ms * 1000;
                backoff_ms = backoff_ms * 2 > BACKOFF_MAX_MS ? BACKOFF_MAX_MS : backoff_ms * 2;
            }
            timeout_ms = (int)((next_try - now + 999) / 1000);
        } else {
            /* the source waits on its device; it reopens a lost one by itself */
            int n = vl_v4l2_source_poll(a->v4l2, 100);
            atomic_store(&a->device_open, vl_v4l2_source_is_open(a->v4l2));
            if (n > 0)
                note_arrival(a, vl_fw_now_us());
            timeout_ms = 0;
        }
        if (poll(&p, 1, timeout_ms) > 0)
            break;
    }
    return NULL;
}

/* ---- the CSV log ---- */

static void on_frame(void *user, const vl_kiosk_frame *f)
{
    app *a = user;
    if (!a->csv)
        return;
    fprintf(a->csv, "%llu,%.3f,%s,%.3f,%u,", (unsigned long long)f->frame,
            (double)(f->end_us - a->start_us) / 1e3,
            f->kind == VL_FRAME_COARSE ? "coarse" : "refined", f->render_ms, f->tiles);
    if (f->has_latency)
        fprintf(a->csv, "%.3f", f->latency_ms);
    fputc('\n', a->csv);
}

static void kiosk_log(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "%s: %s\n", prog, line);
}

/* ---- the loop ---- */

static void source_state(app *a, uint64_t now)
{
    vl_source_state s = VL_SOURCE_LIVE;
    uint64_t since = 0;
    if (!a->inbox) {
        s = VL_SOURCE_NONE;
    } else if (atomic_load(&a->source_done)) {
        s = VL_SOURCE_DONE;
    } else if (!a->fs && !atomic_load(&a->device_open)) {
        s = a->v4l2 ? VL_SOURCE_LOST : VL_SOURCE_WAITING;
    } else if (!a->fs) {
        uint64_t last = atomic_load(&a->last_slice_us);
        if (last != NONE && now > last + STALL_US) {
            s = VL_SOURCE_STALLED;
            since = last - a->start_us;
        }
    }
    vl_kiosk_set_source_state(a->kiosk, s, since);
}

/* Events of the script due by now go to the kiosk, stamped on the loop's clock. */
static void feed_script(app *a, uint64_t now)
{
    while (a->next_event < a->events.n &&
           a->start_us + a->events.ev[a->next_event].time_us <= now) {
        vl_knob_event e = a->events.ev[a->next_event++];
        e.time_us += a->start_us;
        vl_kiosk_inject(a->kiosk, &e, 1);
    }
}

static uint64_t next_script_us(const app *a)
{
    return a->next_event < a->events.n ? a->start_us + a->events.ev[a->next_event].time_us : NONE;
}

/* Whether knob input waits (a full frame then gives way): on the virtual clock, a script
 * event due by the update's time plus what the frame has taken; on the real clock, a
 * script event due, a knob device readable, or a signal. */
static int input_pending(void *user, uint64_t elapsed_us)
{
    app *a = user;
    uint64_t next = next_script_us(a);
    if (a->virtual_clock)
        return next <= a->update_now + elapsed_us;
    if (next <= vl_fw_now_us())
        return 1;
    struct pollfd p[33];
    int kf[32];
    int n = vl_kiosk_knob_fds(a->kiosk, kf, 32);
    for (int i = 0; i < n; i++)
        p[i] = (struct pollfd){kf[i], POLLIN, 0};
    p[n++] = (struct pollfd){a->sig_fd, POLLIN, 0};
    return poll(p, (nfds_t)n, 0) > 0;
}

static int reload(app *a)
{
    vl_scene scene;
    vl_board board;
    static vl_knob_config knobs;
    char err[400];
    if (load_config(a, &scene, &board, &knobs))
        return -1;
    if (vl_kiosk_reload(a->kiosk, &scene, &knobs, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return -1;
    }
    a->scene = scene;
    a->board = board;
    fprintf(stderr, "%s: reloaded %s%s%s; the volume is kept\n", prog, a->o.scene_path,
            a->o.board_path ? " and " : "", a->o.board_path ? a->o.board_path : "");
    return 0;
}

static int done_frames(const app *a)
{
    return a->o.frames > 0 && vl_kiosk_get_counters(a->kiosk).frames >= (uint64_t)a->o.frames;
}

/* Both clocks' loops say once that a file source has ended (tests wait for the line). */
static void say_source_ended(void)
{
    fprintf(stderr, "%s: source: the file has sent its last slice; showing what arrived\n", prog);
}

/* The simulation: the clock jumps to what happens next; a frame takes its real time. */
static void run_virtual(app *a)
{
    uint64_t now = a->start_us;
    uint64_t limit = a->o.seconds > 0 ? a->start_us + (uint64_t)(a->o.seconds * 1e6) : NONE;
    int source_done = a->fs == NULL;
    while (!done_frames(a) && now < limit) {
        if (a->fs && !source_done) {
            int n = vl_file_source_pump(a->fs, a->inbox, now);
            if (n > 0)
                vl_kiosk_note_slices(a->kiosk, now);
            if (n == VL_ERR_NO_DATA) {
                source_done = 1;
                atomic_store(&a->source_done, 1);
                say_source_ended();
            }
        }
        feed_script(a, now);
        source_state(a, now);
        uint64_t took;
        a->update_now = now;
        int shown = vl_kiosk_update(a->kiosk, now, &took);
        now += took;
        if (shown || took)
            continue;
        uint64_t next = next_script_us(a), d = vl_kiosk_deadline(a->kiosk);
        next = d < next ? d : next;
        if (a->fs && !source_done && vl_slice_inbox_room(a->inbox)) {
            /* (a full inbox waits for the kiosk's next commit) */
            uint64_t w = vl_file_source_wait_us(a->fs, now);
            if (w != UINT64_MAX && now + w < next)
                next = now + w;
        }
        if (next == NONE)
            break; /* nothing more can happen */
        now = next > now ? next : now;
    }
}

/* The signals the loop takes through its signalfd. */
static void loop_signals(sigset_t *set)
{
    sigemptyset(set);
    sigaddset(set, SIGTERM);
    sigaddset(set, SIGINT);
    sigaddset(set, SIGHUP);
}

static int make_fds(app *a, int *sig_fd, int *timer_fd)
{
    sigset_t set;
    loop_signals(&set);
    *sig_fd = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    *timer_fd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    (void)a;
    return *sig_fd < 0 || *timer_fd < 0 ? -1 : 0;
}

static void arm_timer(int fd, uint64_t at_us)
{
    struct itimerspec its;
    memset(&its, 0, sizeof its);
    if (at_us != NONE) {
        if (at_us == 0)
            at_us = 1; /* 0 would disarm it */
        its.it_value.tv_sec = (time_t)(at_us / 1000000);
        its.it_value.tv_nsec = (long)(at_us % 1000000) * 1000;
    }
    timerfd_settime(fd, TFD_TIMER_ABSTIME, &its, NULL);
}

static void drain(int fd)
{
    uint64_t v;
    while (read(fd, &v, sizeof v) > 0)
        ;
}

/* The device loop: poll on the signals, the timer, the source thread's eventfd and the
 * knob devices; no period of its own. */
static int run_real(app *a)
{
    int sig_fd = -1, timer_fd = -1;
    if (make_fds(a, &sig_fd, &timer_fd)) {
        a->sig_fd = -1;
        die_line("cannot set up the event loop: %s", strerror(errno));
        return -1;
    }
    a->sig_fd = sig_fd;
    if (a->inbox) {
        if (pthread_create(&a->source_thread, NULL, source_main, a)) {
            die_line("cannot start the source thread");
            close(sig_fd);
            close(timer_fd);
            return -1;
        }
        a->source_thread_running = 1;
    }
    uint64_t limit = a->o.seconds > 0 ? a->start_us + (uint64_t)(a->o.seconds * 1e6) : NONE;
    int said_done = 0;
    /* under systemd's watchdog the loop itself pings, so a hung loop is restarted */
    uint64_t wd_us = vl_watchdog_ready(), wd_next = wd_us ? vl_fw_now_us() : NONE;
    for (;;) {
        uint64_t now = vl_fw_now_us();
        if (now >= limit || done_frames(a))
            break;
        if (now >= wd_next) {
            vl_watchdog_ping();
            wd_next = now + wd_us;
        }
        uint64_t first = atomic_exchange(&a->first_arrival_us, NONE);
        if (first != NONE)
            vl_kiosk_note_slices(a->kiosk, first);
        if (atomic_load(&a->source_done) && !said_done) {
            said_done = 1;
            say_source_ended();
        }
        feed_script(a, now);
        source_state(a, now);
        uint64_t took;
        a->update_now = now;
        if (vl_kiosk_update(a->kiosk, now, &took) || took)
            continue; /* input may have come during the frame: look again at once */
        uint64_t next = next_script_us(a), d = vl_kiosk_deadline(a->kiosk);
        next = d < next ? d : next;
        next = limit < next ? limit : next;
        next = wd_next < next ? wd_next : next;
        /* a live device's stall shows on the overlay when it starts */
        uint64_t last = atomic_load(&a->last_slice_us);
        if (a->v4l2 && last != NONE && last + STALL_US > now && last + STALL_US < next)
            next = last + STALL_US + 1;
        arm_timer(timer_fd, next);
        struct pollfd p[4 + 32];
        int n = 0;
        p[n++] = (struct pollfd){sig_fd, POLLIN, 0};
        p[n++] = (struct pollfd){timer_fd, POLLIN, 0};
        p[n++] = (struct pollfd){a->wake_fd, POLLIN, 0};
        int kf[32];
        int nk = vl_kiosk_knob_fds(a->kiosk, kf, 32);
        for (int i = 0; i < nk; i++)
            p[n++] = (struct pollfd){kf[i], POLLIN, 0};
        if (poll(p, (nfds_t)n, -1) < 0 && errno != EINTR)
            break;
        drain(timer_fd);
        drain(a->wake_fd);
        if (p[0].revents & POLLIN) {
            struct signalfd_siginfo si;
            int stop = 0;
            while (read(sig_fd, &si, sizeof si) == (ssize_t)sizeof si) {
                if (si.ssi_signo == SIGHUP)
                    reload(a);
                else
                    stop = 1;
            }
            if (stop)
                break;
        }
    }
    vl_watchdog_stopping();
    if (a->source_thread_running) {
        ring(a->stop_fd);
        pthread_join(a->source_thread, NULL);
        a->source_thread_running = 0;
    }
    close(sig_fd);
    close(timer_fd);
    return 0;
}

static void report(const app *a, double seconds)
{
    vl_kiosk_counters c = vl_kiosk_get_counters(a->kiosk);
    const vl_knob_params *p = vl_kiosk_params(a->kiosk);
    printf("kiosk frames=%llu coarse=%llu refined=%llu partial=%llu aborted=%llu tiles=%llu "
           "late=%llu seconds=%.3f render_ms_mean=%.2f render_ms_max=%.2f\n",
           (unsigned long long)c.frames, (unsigned long long)c.coarse_frames,
           (unsigned long long)c.refined_frames, (unsigned long long)c.partial_frames,
           (unsigned long long)c.aborted_frames, (unsigned long long)c.tiles_flushed,
           (unsigned long long)c.late_frames, seconds,
           c.frames ? (double)c.render_us_sum / (double)c.frames / 1e3 : 0,
           (double)c.render_us_max / 1e3);
    if (a->inbox) {
        vl_slice_inbox_counters ic = vl_slice_inbox_get_counters(a->inbox);
        printf("kiosk slices_shown=%llu received=%llu committed=%llu dropped=%llu\n",
               (unsigned long long)c.slices_shown, (unsigned long long)ic.received,
               (unsigned long long)ic.committed, (unsigned long long)ic.dropped);
    }
    printf("kiosk knob_events=%llu param_changes=%llu display_errors=%llu\n",
           (unsigned long long)c.knob_events, (unsigned long long)c.param_changes,
           (unsigned long long)c.display_errors);
    printf("kiosk params opacity_scale=%.17g window_centre=%.17g window_width=%.17g "
           "threshold=%.17g preset=%d azimuth_deg=%.17g elevation_deg=%.17g\n",
           p->opacity_scale, p->window_centre, p->window_width, p->threshold, p->preset,
           p->azimuth_deg, p->elevation_deg);
}

static void close_app(app *a)
{
    vl_kiosk_destroy(a->kiosk);
    vl_display_close(a->display);
    vl_v4l2_source_destroy(a->v4l2);
    vl_file_source_close(a->fs);
    vl_slice_inbox_destroy(a->inbox);
    vl_volume_destroy(a->volume);
    vl_event_script_free(&a->events);
    if (a->csv && fclose(a->csv))
        fprintf(stderr, "%s: %s: cannot write the log\n", prog, a->o.log_path);
    if (a->wake_fd >= 0)
        close(a->wake_fd);
    if (a->stop_fd >= 0)
        close(a->stop_fd);
}

static int load_events(app *a)
{
    char *text, err[400];
    size_t len;
    if (!a->o.events)
        return 0;
    if (read_regular("events file", a->o.events, &text, &len))
        return -1;
    int rc = vl_event_script_parse(&a->events, text, len, a->o.events, err, sizeof err);
    free(text);
    if (rc)
        die_line("%s", err);
    return rc ? -1 : 0;
}

static int start(app *a)
{
    if (load_config(a, &a->scene, &a->board, &a->knobs) || load_events(a))
        return -1;
    scene_dir(a->o.scene_path, a->dir, sizeof a->dir);
    if (a->o.log_path) {
        a->csv = fopen(a->o.log_path, "w");
        if (!a->csv) {
            die_line("--log %s: %s", a->o.log_path, strerror(errno));
            return -1;
        }
        fprintf(a->csv, "frame,t_ms,kind,render_ms,tiles,latency_ms\n");
    }
    const char *spec = a->o.display                 ? a->o.display
                       : a->board.display_device[0] ? a->board.display_device
                                                    : "fbdev:/dev/fb0";
    char err[512];
    if (vl_display_open(&a->display, spec, a->scene.render.width, a->scene.render.height,
                        a->scene.render.format, err, sizeof err)) {
        die_line("%s", err);
        return -1;
    }
    if (open_source(a))
        return -1;
    a->wake_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    a->stop_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (a->wake_fd < 0 || a->stop_fd < 0) {
        die_line("eventfd: %s", strerror(errno));
        return -1;
    }
    atomic_store(&a->device_open, a->v4l2 != NULL);
    vl_kiosk_config cfg;
    vl_kiosk_config_defaults(&cfg);
    cfg.log = kiosk_log;
    cfg.on_frame = on_frame;
    cfg.frame_user = a;
    cfg.input_pending = input_pending;
    cfg.input_user = a;
    if (a->board.has_frame_budget)
        cfg.frame_budget_ms = a->board.frame_budget_ms;
    if (a->board.has_idle)
        cfg.idle_ms = a->board.idle_ms;
    if (a->board.has_overlay)
        cfg.overlay = a->board.overlay;
    if (a->board.has_overlay_seconds)
        cfg.overlay_seconds = a->board.overlay_seconds;
    if (a->o.overlay >= 0)
        cfg.overlay = a->o.overlay;
    if (a->o.budget_ms > 0)
        cfg.frame_budget_ms = a->o.budget_ms;
    if (a->o.idle_ms >= 0)
        cfg.idle_ms = a->o.idle_ms;
    if (a->o.threads >= 0)
        cfg.threads = (uint32_t)a->o.threads;
    a->virtual_clock = a->o.clock >= 0 ? a->o.clock : a->o.events != NULL;
    cfg.virtual_clock = a->virtual_clock;
    /* memory before speed: an 8-bit volume one byte a voxel, without the z-pairs that
     * would add two (a few per cent of sampling time, on x86-64 only) */
    vl_volume_set_zpairs(a->volume, 0);
    vl_kiosk_parts parts = {&a->scene, a->volume, a->inbox, a->display, &a->knobs};
    if (vl_kiosk_create(&a->kiosk, &cfg, &parts, err, sizeof err)) {
        die_line("%s", err);
        return -1;
    }
    if (a->board.memory_mb) {
        /* the frame buffers and the volume; the renderer's working memory is on top */
        double mb = ((double)vl_volume_resident_bytes(a->volume) +
                     (double)a->scene.render.width * a->scene.render.height * 12) /
                    1048576.0;
        if (mb > a->board.memory_mb)
            fprintf(stderr, "%s: warning: about %.0f MB needed, the board has %u MB\n", prog, mb,
                    a->board.memory_mb);
    }
    return 0;
}

int vl_kiosk_main(int argc, char **argv, const char *name)
{
    static app a; /* large (the knob and board configurations); one per process */
    memset(&a, 0, sizeof a);
    prog = name;
    a.wake_fd = a.stop_fd = a.sig_fd = -1;
    atomic_init(&a.first_arrival_us, NONE);
    atomic_init(&a.last_slice_us, NONE);
    atomic_init(&a.source_done, 0);
    atomic_init(&a.device_open, 0);
    int rc = parse_args(argc, argv, &a.o);
    if (rc)
        return rc > 0 ? 0 : 2;
    rc = 1;
    /* On the real clock the signals are blocked before any thread starts (the render
     * pool, the source thread inherit the mask), so that they reach only the signalfd. */
    if (!(a.o.clock >= 0 ? a.o.clock : a.o.events != NULL)) {
        sigset_t set;
        loop_signals(&set);
        /* an ignored signal is discarded even while blocked: a parent (a test runner, a
         * shell's background job) may have left them ignored */
        signal(SIGTERM, SIG_DFL);
        signal(SIGINT, SIG_DFL);
        signal(SIGHUP, SIG_DFL);
        if (pthread_sigmask(SIG_BLOCK, &set, NULL)) {
            die_line("cannot block the loop's signals");
            goto done;
        }
    }
    if (start(&a))
        goto done;
    a.start_us = vl_fw_now_us();
    if (a.virtual_clock)
        run_virtual(&a);
    else if (run_real(&a))
        goto done;
    report(&a, (double)(vl_fw_now_us() - a.start_us) / 1e6);
    rc = 0;
done:
    close_app(&a);
    return rc;
}
