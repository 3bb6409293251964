/* `voxlum info --plan SCENE`: the stages a scene's frames run (gradient pass, light
 * pass, sample loop and backend) and what each costs, measured here on this machine. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "info_plan.h"
#include "vl_error.h"

#define PLAN_RUNS 5

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *t, int n)
{
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    return t[n / 2];
}

/* One thread's frame after a prepare: its time (ms, median of PLAN_RUNS) and samples. */
static double frame_ms(vl_renderer *r, const vl_scene *s, uint64_t *samples)
{
    double t[PLAN_RUNS];
    for (int k = 0; k < PLAN_RUNS; k++) {
        vl_renderer_prepare(r, s);
        double t0 = vl_cli_now_ms();
        *samples = vl_cli_render_frame(r, 1);
        t[k] = vl_cli_now_ms() - t0;
    }
    return median(t, PLAN_RUNS);
}

/* The time of a prepare that redoes a stage: from a fresh renderer (the gradient pass:
 * the whole volume), or after turning the camera a little (the light pass, when the
 * light turns with the camera). Median of PLAN_RUNS, ms. */
static double stage_ms(const vl_cli_scene *cs, const vl_scene *s, int fresh)
{
    double t[PLAN_RUNS];
    vl_scene turned = *s;
    for (int k = 0; k < PLAN_RUNS; k++) {
        vl_renderer *r = NULL;
        if (vl_renderer_create(&r, cs->volume, s->render.width, s->render.height))
            return -1;
        if (!fresh)
            vl_renderer_prepare(r, s);
        turned.camera.azimuth_deg = s->camera.azimuth_deg + (fresh ? 0 : 0.5);
        double t0 = vl_cli_now_ms();
        vl_renderer_prepare(r, &turned);
        t[k] = vl_cli_now_ms() - t0;
        vl_renderer_destroy(r);
    }
    return median(t, PLAN_RUNS);
}

static void print_stages(const vl_cli_scene *cs, vl_renderer *r)
{
    const vl_scene *s = &cs->scene;
    const vl_scene_effects *e = &s->effects;
    vl_scene ea = *s;
    ea.effects.shading = ea.effects.scattering = ea.effects.gradient_opacity = 0;
    const uint32_t *d = vl_volume_dims(cs->volume);
    double voxels = (double)d[0] * d[1] * d[2];
    double prep_ea = stage_ms(cs, &ea, 1);
    if (e->shading) {
        vl_scene only = *s;
        only.effects.scattering = 0;
        double ms = stage_ms(cs, &only, 1) - prep_ea;
        printf("gradient pass: %.1f ms for the whole volume (%.1f ns per voxel), once; then "
               "only the slab around each slice written (%.3f ms per slice)\n",
               ms, ms * 1e6 / voxels, ms / d[2]);
    } else {
        printf("gradient pass: none (effects.shading = off)\n");
    }
    if (e->scattering) {
        vl_renderer_plan p = vl_renderer_get_plan(r);
        vl_scene only = *s;
        only.effects.shading = 0;
        double ms = stage_ms(cs, &only, 0) - stage_ms(cs, &ea, 0);
        double cells = (double)p.light_cells[0] * p.light_cells[1] * p.light_cells[2];
        printf("light pass: %u x %u x %u cells (light_grid %u): %.1f ms (%.1f ns per cell) "
               "whenever the transfer function or the light in the volume frame changes (every "
               "frame while a camera light turns with the camera), else only downstream of "
               "written slices\n",
               p.light_cells[0], p.light_cells[1], p.light_cells[2], e->light_grid, ms,
               ms * 1e6 / cells);
    } else {
        printf("light pass: none (effects.scattering = off)\n");
    }
}

static void print_loops(const vl_cli_scene *cs, vl_renderer *r)
{
    vl_scene ea = cs->scene;
    ea.effects.shading = ea.effects.scattering = ea.effects.gradient_opacity = 0;
    uint64_t n_ea, n;
    double ms_ea = frame_ms(r, &ea, &n_ea);
    const char *loop_ea = vl_renderer_get_plan(r).loop;
    double ms = frame_ms(r, &cs->scene, &n);
    vl_renderer_plan p = vl_renderer_get_plan(r);
    printf("sample loop: %s on backend %s: %.1f ms per frame on one thread, %llu samples, "
           "%.2f ns per sample\n",
           p.loop, p.backend, ms, (unsigned long long)n, n ? ms * 1e6 / (double)n : 0.0);
    if (strcmp(p.loop, loop_ea))
        printf("  emission-absorption alone: %s, %.1f ms, %.2f ns per sample: the effects "
               "cost %.2fx per sample\n",
               loop_ea, ms_ea, n_ea ? ms_ea * 1e6 / (double)n_ea : 0.0,
               n && n_ea && ms_ea > 0 ? (ms / (double)n) / (ms_ea / (double)n_ea) : 0.0);
}

int vl_info_plan(int argc, char **argv)
{
    char *sets[64];
    int n_sets = vl_cli_collect_sets(argc, argv, sets, 64);
    if (argc < 1 || argv[0][0] == '-') {
        fprintf(stderr, "usage: voxlum info --plan SCENE [--set section.key=value ...]\n");
        return 1;
    }
    vl_cli_scene cs;
    if (vl_cli_scene_open(&cs, argv[0], sets, n_sets))
        return 1;
    vl_renderer *r = NULL;
    if (vl_cli_renderer_open(&r, &cs, "info")) {
        vl_cli_scene_close(&cs);
        return 1;
    }
    const vl_scene_render *rs = &cs.scene.render;
    const uint32_t *d = vl_volume_dims(cs.volume);
    printf("plan of %s: %u x %u image of a %u x %u x %u volume (times: medians of %d, this "
           "machine)\n",
           cs.path, rs->width, rs->height, d[0], d[1], d[2], PLAN_RUNS);
    print_stages(&cs, r);
    print_loops(&cs, r);
    vl_renderer_destroy(r);
    vl_cli_scene_close(&cs);
    return 0;
}
