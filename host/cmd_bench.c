/* voxlum bench: frame times of a scene, median, min and max, and samples per second. */
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define MAX_SETS 256

static void usage(FILE *f)
{
    fprintf(f, "usage: voxlum bench SCENE [--frames N] [--threads T] [--json] [--set "
               "section.key=value ...]\n"
               "  one untimed warm-up frame, then N timed frames (default 15)\n");
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int parse_count(const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (*end || end == s || v < lo || v > hi) {
        fprintf(stderr, "voxlum bench: %s: '%s' is not %ld..%ld\n", opt, s, lo, hi);
        return 1;
    }
    *out = v;
    return 0;
}

int vl_cmd_bench(int argc, char **argv)
{
    const char *scene_path = NULL;
    long frames = 15, threads = -1;
    int json = 0;
    char *sets[MAX_SETS];
    int n_sets = vl_cli_collect_sets(argc, argv, sets, MAX_SETS);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            if (parse_count("--frames", argv[++i], 1, 100000, &frames))
                return 1;
        } else if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            if (parse_count("--threads", argv[++i], 0, 256, &threads))
                return 1;
        } else if (!strcmp(argv[i], "--json")) {
            json = 1;
        } else if (!strcmp(argv[i], "--set")) {
            i++;
        } else if (!strncmp(argv[i], "--set=", 6)) {
        } else if (argv[i][0] == '-' || scene_path) {
            fprintf(stderr, "voxlum bench: unexpected argument '%s'\n", argv[i]);
            return 1;
        } else {
            scene_path = argv[i];
        }
    }
    if (!scene_path) {
        usage(stderr);
        return 1;
    }
    vl_cli_scene cs;
    if (vl_cli_scene_open(&cs, scene_path, sets, n_sets))
        return 1;
    int rc = 1;
    vl_renderer *r = NULL;
    double *ms = malloc((size_t)frames * sizeof *ms);
    const vl_scene *s = &cs.scene;
    uint32_t t = threads >= 0 ? (uint32_t)threads : s->render.threads;
    if (!t)
        t = vl_cli_cpu_count();
    if (!ms) {
        fprintf(stderr, "voxlum bench: out of memory for %ld frame times\n", frames);
        goto done;
    }
    if (vl_cli_renderer_open(&r, &cs, "bench"))
        goto done;
    uint64_t samples = vl_cli_render_frame(r, t); /* warm-up */
    for (long f = 0; f < frames; f++) {
        double t0 = vl_cli_now_ms();
        vl_renderer_prepare(r, s);
        samples = vl_cli_render_frame(r, t);
        ms[f] = vl_cli_now_ms() - t0;
    }
    uint64_t nominal = vl_renderer_nominal_samples(r);
    double med = median(ms, (int)frames);
    double lo = ms[0], hi = ms[frames - 1];
    if (json)
        printf(
            "{\"scene\": \"%s\", \"width\": %u, \"height\": %u, \"threads\": %u, \"frames\": %ld, "
            "\"median_ms\": %.3f, \"min_ms\": %.3f, \"max_ms\": %.3f, \"samples\": %llu, "
            "\"nominal_samples\": %llu, \"samples_per_s\": %.0f, \"nominal_samples_per_s\": "
            "%.0f, \"volume_bytes\": %zu, \"resident_bytes_per_voxel\": %.4f, "
            "\"renderer_bytes\": %zu}\n",
            scene_path, s->render.width, s->render.height, t, frames, med, lo, hi,
            (unsigned long long)samples, (unsigned long long)nominal, samples / (med * 1e-3),
            nominal / (med * 1e-3), vl_volume_resident_bytes(cs.volume),
            vl_volume_bytes_per_voxel(cs.volume), vl_renderer_working_bytes(r));
    else
        printf("scene %s  %ux%u  threads %u  frames %ld\n"
               "frame_ms median %.3f min %.3f max %.3f\n"
               "samples %llu per frame (%.1f M/s); nominal %llu (%.1f M/s)\n"
               "memory: volume %.1f MB (%.3f bytes per voxel), renderer %.1f MB\n",
               scene_path, s->render.width, s->render.height, t, frames, med, lo, hi,
               (unsigned long long)samples, samples / (med * 1e3), (unsigned long long)nominal,
               nominal / (med * 1e3), vl_volume_resident_bytes(cs.volume) / 1e6,
               vl_volume_bytes_per_voxel(cs.volume), vl_renderer_working_bytes(r) / 1e6);
    rc = 0;
done:
    free(ms);
    vl_renderer_destroy(r);
    vl_cli_scene_close(&cs);
    return rc;
}
