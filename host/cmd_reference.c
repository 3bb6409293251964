/* voxlum reference: the double-precision ground-truth image of a scene, as PFM. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "reference.h"
#include "vl_error.h"

#define MAX_SETS 256

static void usage(FILE *f)
{
    fprintf(f,
            "usage: voxlum reference SCENE -o FILE.pfm [--set section.key=value ...]\n"
            "                        [--substep V] [--threads T]\n"
            "  renders SCENE in double precision (the ground truth of `voxlum accuracy`)\n"
            "  -o FILE.pfm    linear float RGB (PFM stores rows bottom to top)\n"
            "  --substep V    largest integration substep in voxels (default %g)\n"
            "  --threads T    0 = one per core (default: the scene's render.threads)\n"
            "  render.step_vox and render.termination do not apply: the reference\n"
            "  integrates exactly between voxel-centre planes and never stops early.\n",
            VL_REFERENCE_SUBSTEP_VOX);
}

/* A one-line progress on a terminal: rows, elapsed, an estimate of what is left. */
typedef struct {
    double t0_ms, last_ms;
    int shown;
} progress_line;

#define PROGRESS_PERIOD_MS 250.0 /* at most four refreshes a second */

static void show_progress(void *ctx, uint32_t done, uint32_t rows)
{
    progress_line *p = ctx;
    double now = vl_cli_now_ms();
    if (done < rows && now - p->last_ms < PROGRESS_PERIOD_MS)
        return;
    p->last_ms = now;
    double elapsed = (now - p->t0_ms) / 1000, left = done ? elapsed * (rows - done) / done : 0;
    fprintf(stderr, "\rvoxlum reference: rows %u/%u, %.0f s elapsed, about %.0f s left\033[K", done,
            rows, elapsed, left);
    fflush(stderr);
    p->shown = 1;
}

static int fail(const char *msg, const char *arg)
{
    fprintf(stderr, "voxlum reference: %s%s%s\n", msg, arg ? " " : "", arg ? arg : "");
    return 1;
}

int vl_cmd_reference(int argc, char **argv)
{
    const char *scene_path = NULL, *out_path = NULL;
    vl_reference_opts opts;
    vl_reference_opts_defaults(&opts);
    int threads_given = 0;
    char *sets[MAX_SETS];
    int n_sets = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--substep") || !strcmp(a, "--threads") ||
                   !strcmp(a, "--set")) {
            if (i + 1 >= argc)
                return fail(a, "needs a value");
            const char *v = argv[++i];
            char *end;
            if (!strcmp(a, "-o")) {
                out_path = v;
            } else if (!strcmp(a, "--substep")) {
                opts.substep_vox = strtod(v, &end);
                if (end == v || *end || !(opts.substep_vox > 0) || opts.substep_vox > 64)
                    return fail("--substep: not a number of voxels in (0, 64]:", v);
            } else if (!strcmp(a, "--threads")) {
                long t = strtol(v, &end, 10);
                if (end == v || *end || t < 0 || t > 256)
                    return fail("--threads: not 0..256:", v);
                opts.threads = (uint32_t)t;
                threads_given = 1;
            } else {
                if (n_sets == MAX_SETS)
                    return fail("too many --set options", NULL);
                sets[n_sets++] = argv[i];
            }
        } else if (!strncmp(a, "--set=", 6)) {
            if (n_sets == MAX_SETS)
                return fail("too many --set options", NULL);
            sets[n_sets++] = argv[i] + 6;
        } else if (a[0] == '-' || scene_path) {
            fprintf(stderr, "voxlum reference: unexpected argument '%s'\n", a);
            usage(stderr);
            return 1;
        } else {
            scene_path = a;
        }
    }
    if (!scene_path || !out_path) {
        fprintf(stderr, "voxlum reference: %s\n",
                !scene_path ? "no scene given" : "no -o FILE.pfm given");
        usage(stderr);
        return 1;
    }
    const char *dot = strrchr(out_path, '.');
    if (!dot || strcmp(dot, ".pfm"))
        return fail("the output is a float image: name it FILE.pfm, not", out_path);

    vl_cli_scene cs;
    if (vl_cli_scene_open(&cs, scene_path, sets, n_sets))
        return 1;
    const vl_scene *s = &cs.scene;
    if (!threads_given)
        opts.threads = s->render.threads;
    int rc = 1;
    vl_image img = {s->render.width, s->render.height, 3, NULL};
    img.pixels = malloc((size_t)img.width * img.height * 3 * sizeof(float));
    if (!img.pixels) {
        fprintf(stderr, "voxlum reference: out of memory for a %ux%u image\n", img.width,
                img.height);
        goto close;
    }
    double t0 = vl_cli_now_ms();
    progress_line line = {t0, t0, 0};
    if (isatty(STDERR_FILENO)) {
        opts.progress = show_progress;
        opts.progress_ctx = &line;
    }
    vl_reference_stats st;
    int err = vl_reference_render_stats(s, &cs.raw, &opts, img.pixels, &st);
    if (line.shown)
        fprintf(stderr, "\r\033[K");
    if (err) {
        fprintf(stderr, "voxlum reference: %s: cannot render: %s\n", scene_path, vl_strerror(err));
        goto free_image;
    }
    double ms = vl_cli_now_ms() - t0;
    vl_cli_warn_if_empty("reference", &cs, img.pixels, (size_t)img.width * img.height);
    vl_err e = {{0}};
    if (vl_image_save_pfm(out_path, &img, &e)) {
        fprintf(stderr, "voxlum reference: %s\n", e.msg);
        goto free_image;
    }
    printf("%s: %ux%u, substep %g voxel, %.0f ms, %llu pieces (%llu empty), %llu substeps\n",
           out_path, img.width, img.height, opts.substep_vox, ms, (unsigned long long)st.pieces,
           (unsigned long long)st.skipped, (unsigned long long)st.substeps);
    rc = 0;
free_image:
    free(img.pixels);
close:
    vl_cli_scene_close(&cs);
    return rc;
}
