/* Shared pieces of the subcommands: scene and volume loading, threaded frames, timing. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "vl_pool.h"
#include "vl_error.h"

static void dirname_of(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, len, ".");
    else if (slash == path)
        snprintf(dir, len, "/");
    else
        snprintf(dir, len, "%.*s", (int)(slash - path), path);
}

int vl_cli_scene_open(vl_cli_scene *cs, const char *path, char **sets, int n_sets)
{
    vl_err err = {{0}};
    memset(cs, 0, sizeof *cs);
    snprintf(cs->path, sizeof cs->path, "%s", path);
    dirname_of(path, cs->dir, sizeof cs->dir);
    if (vl_scene_load(path, &cs->scene, &err))
        goto fail;
    for (int i = 0; i < n_sets; i++)
        if (vl_scene_override(&cs->scene, sets[i], &err))
            goto fail;
    if (vl_volume_file_load(&cs->scene.volume, cs->dir, &cs->raw, &err))
        goto fail;
    if (vl_scene_check_volume(&cs->scene, &cs->raw, path, &err))
        goto fail_raw;
    vl_value_map map = vl_value_map_for_range(cs->raw.type, cs->raw.data_min, cs->raw.data_max);
    int rc = vl_volume_create(&cs->volume, cs->raw.dims, cs->raw.spacing, map);
    if (rc) {
        snprintf(err.msg, sizeof err.msg, "%s: cannot hold a %ux%ux%u volume: %s", path,
                 cs->raw.dims[0], cs->raw.dims[1], cs->raw.dims[2], vl_strerror(rc));
        goto fail_raw;
    }
    vl_volume_put_all(cs->volume, cs->raw.data, cs->raw.type);
    return 0;

fail_raw:
    vl_raw_volume_free(&cs->raw);
fail:
    fprintf(stderr, "voxlum: %s\n", err.msg);
    return 1;
}

int vl_cli_renderer_open(vl_renderer **r, const vl_cli_scene *cs, const char *cmd)
{
    const vl_scene_render *rs = &cs->scene.render;
    *r = NULL;
    int rc = vl_renderer_create(r, cs->volume, rs->width, rs->height);
    if (rc == VL_ERR_NOMEM) {
        fprintf(stderr,
                "voxlum %s: %s: out of memory for the frame buffers of a %u x %u image "
                "([render] width, height; make the image smaller)\n",
                cmd, cs->path, rs->width, rs->height);
        return 1;
    }
    if (rc == VL_OK)
        rc = vl_renderer_prepare_changed(*r, &cs->scene, VL_CHANGED_ALL); /* a new scene */
    if (rc == VL_OK)
        return 0;
    const char *why = vl_renderer_refusal(&cs->scene);
    if (why) {
        fprintf(stderr, "voxlum %s: %s: %s\n", cmd, cs->path, why);
        vl_renderer_destroy(*r);
        *r = NULL;
        return 1;
    }
    /* vl_scene_check_volume has refused what it knows the core refuses; what is left is
     * said with the core's code, so the line still names a reason. */
    fprintf(stderr,
            "voxlum %s: %s: the renderer refuses the scene: %s (voxlum info shows "
            "the volume; docs/scene-format.md lists every key's limits)\n",
            cmd, cs->path, vl_strerror(rc));
    vl_renderer_destroy(*r);
    *r = NULL;
    return 1;
}

void vl_cli_warn_if_empty(const char *cmd, const vl_cli_scene *cs, const float *rgb, size_t n)
{
    const double *bg = cs->scene.render.background;
    /* 1/4096: below the 8-bit output's resolution, above the fixed-point rounding */
    for (size_t i = 0; i < n * 3; i++)
        if (fabs(rgb[i] - bg[i % 3]) > 1.0 / 4096)
            return;
    const vl_scene_transfer *t = &cs->scene.transfer;
    double lo = cs->scene.volume.slope * cs->raw.data_min + cs->scene.volume.intercept;
    double hi = cs->scene.volume.slope * cs->raw.data_max + cs->scene.volume.intercept;
    if (t->n_points == 0)
        fprintf(stderr,
                "voxlum %s: warning: %s: every pixel is the background: [transfer] has "
                "no points, so everything is transparent\n",
                cmd, cs->path);
    else
        fprintf(stderr,
                "voxlum %s: warning: %s: every pixel is the background: nothing in view "
                "is visible (the data span %g..%g data units, the transfer points %g..%g; check "
                "their opacities and the camera)\n",
                cmd, cs->path, lo, hi, t->points[0].value, t->points[t->n_points - 1].value);
}

void vl_cli_scene_close(vl_cli_scene *cs)
{
    vl_volume_destroy(cs->volume);
    vl_raw_volume_free(&cs->raw);
    cs->volume = NULL;
}

int vl_cli_collect_sets(int argc, char **argv, char **sets, int max_sets)
{
    int n = 0;
    for (int i = 1; i < argc && n < max_sets; i++) {
        if (!strcmp(argv[i], "--set") && i + 1 < argc)
            sets[n++] = argv[++i];
        else if (!strncmp(argv[i], "--set=", 6))
            sets[n++] = argv[i] + 6;
    }
    return n;
}

uint32_t vl_cli_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 256 ? 256 : (uint32_t)n;
}

double vl_cli_now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

typedef struct {
    vl_renderer *r;
    atomic_uint_fast64_t samples;
} frame_job;

static void render_one_tile(void *ctx, uint32_t tile, uint32_t worker)
{
    frame_job *job = ctx;
    (void)worker;
    atomic_fetch_add(&job->samples, vl_renderer_render_tile(job->r, tile));
}

uint64_t vl_cli_render_frame(vl_renderer *r, uint32_t threads)
{
    frame_job job;
    job.r = r;
    atomic_init(&job.samples, 0);
    uint32_t tiles = vl_renderer_tile_count(r);
    vl_pool *pool = vl_pool_shared(threads);
    if (pool) {
        vl_pool_run(pool, tiles, render_one_tile, &job, threads);
    } else {
        for (uint32_t t = 0; t < tiles; t++)
            render_one_tile(&job, t, 0);
    }
    return atomic_load(&job.samples);
}

/* The whole file, NUL-terminated (len excludes the NUL), up to 32 MiB. 0 or -1. A FIFO
 * or a device is refused before it can block (errno EINVAL). */
int vl_cli_read_file(const char *path, char **out, size_t *len)
{
    vl_err err;
    int rc = vl_cli_load_text(path, "file", out, len, &err);
    if (rc == VL_ERR_IO && errno == 0)
        errno = EINVAL;
    return rc ? -1 : 0;
}

int vl_cli_load_text(const char *path, const char *what, char **out, size_t *len, vl_err *err)
{
    errno = 0;
    return vl_io_read_all(path, what, (size_t)32 << 20, out, len, err);
}
