/* Shared pieces of the subcommands: scene and volume loading, threaded frames, timing. */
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

/* The whole file, NUL-terminated (len excludes the NUL), up to 32 MiB. 0 or -1. */
int vl_cli_read_file(const char *path, char **out, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        char *nb = cap < (1u << 24) ? realloc(buf, cap * 2 + 1) : NULL;
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    int bad = ferror(f) || !buf;
    fclose(f);
    if (bad) {
        free(buf);
        return -1;
    }
    buf[n] = 0;
    *out = buf;
    *len = n;
    return 0;
}
