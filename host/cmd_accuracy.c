/* voxlum accuracy: what accuracy costs in time — a sweep of render settings, each timed
 * and compared with the double-precision reference, with its Pareto front. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "accuracy_pareto.h"
#include "accuracy_plot.h"
#include "accuracy_sweep.h"
#include "cli.h"
#include "reference.h"
#include "vl_error.h"

#define MAX_SETS 256
#define FAIL_PREFIX "voxlum accuracy: "

typedef struct {
    const char *scene_path, *csv_path, *plot_path;
    long frames;  /* timed frames per setting */
    long threads; /* -1: the scene's */
    int quick;
    char *sets[MAX_SETS];
    int n_sets;
} options;

typedef struct {
    vl_acc_setting set;
    vl_scene scene;  /* the scene with this setting's render section */
    vl_renderer *r;  /* kept from setup to the last timing round */
    double *ms;      /* the timed frames */
    double first_ms; /* the setup frame (untimed in the results) */
    int ok;
    double median_ms, min_ms, msamples_per_s;
    uint64_t samples;
    vl_image_diff diff;
    unsigned char front;
} row;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: voxlum accuracy SCENE [--csv FILE] [--plot FILE.svg|FILE.png] [--frames N]\n"
            "                       [--threads T] [--quick] [--set section.key=value ...]\n"
            "  Renders SCENE's double-precision reference once, then sweeps render settings\n"
            "  (step x precision, one factor at a time, a few combinations; see docs/accuracy.md)\n"
            "  and for each one reports the median and minimum time per frame (prepare +\n"
            "  render, as `voxlum bench` times them) over N rounds that visit every setting\n"
            "  once, each timed frame right after an untimed warm-up frame; samples/s; and the\n"
            "  error against the reference: RMSE, PSNR, maximum absolute error (x255) and the\n"
            "  share of pixels off by more than 1/255.\n"
            "  '*' marks the Pareto front by RMSE: no other setting is at least as fast and at\n"
            "  least as accurate and better in one of the two.\n"
            "  --csv FILE      one row per setting\n"
            "  --plot FILE     time (log) against RMSE (log); .svg, or .png\n"
            "  --frames N      timed frames per setting (default 7; 3 with --quick)\n"
            "  --threads T     0 = one per core (default: the scene's render.threads)\n"
            "  --quick         a small sweep (for tests)\n"
            "  progress goes to stderr, the table to stdout.\n");
}

static int fail(const char *fmt, const char *arg)
{
    fprintf(stderr, FAIL_PREFIX);
    fprintf(stderr, fmt, arg);
    fputc('\n', stderr);
    return 1;
}

static int parse_long(const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || *end || v < lo || v > hi) {
        fprintf(stderr, FAIL_PREFIX "%s: '%s' is not %ld..%ld\n", opt, s, lo, hi);
        return 1;
    }
    *out = v;
    return 0;
}

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && !strcmp(s + n - k, tail);
}

/* 0 = parsed, 1 = error (reported), 2 = --help shown. */
static int parse_args(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    o->frames = -1;
    o->threads = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 2;
        } else if (!strcmp(a, "--quick")) {
            o->quick = 1;
        } else if (!strcmp(a, "--csv") || !strcmp(a, "--plot") || !strcmp(a, "--frames") ||
                   !strcmp(a, "--threads") || !strcmp(a, "--set")) {
            if (i + 1 >= argc)
                return fail("%s needs a value", a);
            const char *v = argv[++i];
            if (!strcmp(a, "--csv"))
                o->csv_path = v;
            else if (!strcmp(a, "--plot"))
                o->plot_path = v;
            else if (!strcmp(a, "--frames") && parse_long(a, v, 1, 10000, &o->frames))
                return 1;
            else if (!strcmp(a, "--threads") && parse_long(a, v, 0, 256, &o->threads))
                return 1;
            else if (!strcmp(a, "--set")) {
                if (o->n_sets == MAX_SETS)
                    return fail("too many --set options%s", "");
                o->sets[o->n_sets++] = argv[i];
            }
        } else if (!strncmp(a, "--set=", 6)) {
            if (o->n_sets == MAX_SETS)
                return fail("too many --set options%s", "");
            o->sets[o->n_sets++] = argv[i] + 6;
        } else if (a[0] == '-' && a[1]) {
            return fail("unknown option '%s' (voxlum accuracy --help lists them)", a);
        } else if (o->scene_path) {
            return fail("unexpected argument '%s': one scene only", a);
        } else {
            o->scene_path = a;
        }
    }
    if (!o->scene_path)
        return fail("no scene given (usage: voxlum accuracy SCENE ...; --help for more)%s", "");
    if (o->plot_path && !ends_with(o->plot_path, ".svg") && !ends_with(o->plot_path, ".png"))
        return fail("--plot: '%s' must end in .svg or .png", o->plot_path);
    if (o->frames < 0)
        o->frames = o->quick ? 3 : 7;
    return 0;
}

/* As vl_cli_scene_open, but with this command's error prefix. */
static int open_scene(vl_cli_scene *cs, const options *o)
{
    vl_err err = {{0}};
    memset(cs, 0, sizeof *cs);
    snprintf(cs->path, sizeof cs->path, "%s", o->scene_path);
    const char *slash = strrchr(o->scene_path, '/');
    if (!slash)
        snprintf(cs->dir, sizeof cs->dir, ".");
    else
        snprintf(cs->dir, sizeof cs->dir, "%.*s",
                 slash == o->scene_path ? 1 : (int)(slash - o->scene_path), o->scene_path);
    if (vl_scene_load(o->scene_path, &cs->scene, &err))
        return fail("%s", err.msg);
    for (int i = 0; i < o->n_sets; i++)
        if (vl_scene_override(&cs->scene, o->sets[i], &err))
            return fail("%s", err.msg);
    if (vl_volume_file_load(&cs->scene.volume, cs->dir, &cs->raw, &err))
        return fail("%s", err.msg);
    if (vl_scene_check_volume(&cs->scene, &cs->raw, o->scene_path, &err)) {
        vl_raw_volume_free(&cs->raw);
        return fail("%s", err.msg);
    }
    vl_value_map map = vl_value_map_for_range(cs->raw.type, cs->raw.data_min, cs->raw.data_max);
    int rc = vl_volume_create(&cs->volume, cs->raw.dims, cs->raw.spacing, map);
    if (rc) {
        fprintf(stderr, FAIL_PREFIX "%s: cannot hold a %ux%ux%u volume: %s\n", o->scene_path,
                cs->raw.dims[0], cs->raw.dims[1], cs->raw.dims[2], vl_strerror(rc));
        vl_raw_volume_free(&cs->raw);
        return 1;
    }
    vl_volume_put_all(cs->volume, cs->raw.data, cs->raw.type);
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Creates the setting's renderer, renders one frame and compares it with the reference.
 * 0, or a VL_ERR_ code. */
static int setup(const vl_cli_scene *cs, const vl_image *ref, uint32_t threads, float *rgb, row *rw,
                 vl_err *why)
{
    rw->scene = cs->scene;
    rw->scene.render = rw->set.render;
    rw->scene.effects = rw->set.effects;
    const vl_scene *s = &rw->scene;
    /* a setting the effects are not defined for is refused, and the table says so */
    int rc = vl_scene_check_effects(s, "setting", why);
    if (rc)
        return rc;
    rc = vl_renderer_create(&rw->r, cs->volume, s->render.width, s->render.height);
    if (!rc)
        rc = vl_renderer_prepare(rw->r, s);
    if (rc)
        return rc;
    double t0 = vl_cli_now_ms();
    rw->samples = vl_cli_render_frame(rw->r, threads);
    rw->first_ms = vl_cli_now_ms() - t0;
    vl_renderer_read_float(rw->r, rgb);
    vl_image img = {ref->width, ref->height, 3, rgb};
    vl_err err = {{0}};
    if (vl_image_compare(ref, &img, &rw->diff, &err))
        return VL_ERR_ARG;
    rw->ok = 1;
    return 0;
}

/* One timing round: every setting once, starting at a different one each round so that
 * no setting always follows the same neighbour. Each gets an untimed warm-up frame
 * right before its timed frame (prepare + render, as `voxlum bench` times them). */
static void timing_round(row *rows, int n, int round, uint32_t threads)
{
    for (int k = 0; k < n; k++) {
        row *w = &rows[(k + round) % n];
        if (!w->ok)
            continue;
        vl_renderer_prepare(w->r, &w->scene);
        vl_cli_render_frame(w->r, threads);
        double t0 = vl_cli_now_ms();
        vl_renderer_prepare(w->r, &w->scene);
        w->samples = vl_cli_render_frame(w->r, threads);
        w->ms[round] = vl_cli_now_ms() - t0;
    }
}

static void summarise(row *w, long frames)
{
    qsort(w->ms, (size_t)frames, sizeof *w->ms, cmp_double);
    w->min_ms = w->ms[0];
    w->median_ms = frames % 2 ? w->ms[frames / 2]
                              : 0.5 * (w->ms[frames / 2 - 1] + w->ms[frames / 2]);
    w->msamples_per_s = w->samples / (w->median_ms * 1e3);
}

static const char *term_str(double t, char *buf, size_t len)
{
    snprintf(buf, len, "%g", t);
    return buf;
}

static void print_table(FILE *f, const row *rows, int n)
{
    fprintf(f,
            "%3s  %-5s %6s %-9s %-9s %7s %-4s %-4s %-8s %-4s %10s %9s %8s %10s %8s %8s %7s  %s\n",
            "#", "kind", "step", "precision", "interp", "term", "jit", "pre", "algo", "skip",
            "median_ms", "min_ms", "Msamp/s", "rmse", "psnr_db", "max*255", ">1/255", "front");
    for (int i = 0; i < n; i++) {
        const row *w = &rows[i];
        const vl_scene_render *r = &w->set.render;
        char tb[32];
        fprintf(f, "%3d  %-5s %6g %-9s %-9s %7s %-4s %-4s %-8s %-4s ", i + 1,
                vl_acc_kind_name(w->set.kind), r->step_vox, vl_acc_precision_name(r->precision),
                vl_acc_interpolation_name(r->interpolation),
                term_str(r->termination, tb, sizeof tb), vl_acc_switch_name(r->jitter),
                vl_acc_switch_name(r->preintegrated), vl_acc_algorithm_name(r->algorithm),
                vl_acc_switch_name(r->skip_empty));
        if (!w->ok) {
            fprintf(f, "%10s  (could not be rendered)  %s\n", "-", w->set.label);
            continue;
        }
        fprintf(f, "%10.2f %9.2f %8.1f %10.6f %8.2f %8.2f %6.2f%%  %-5s %s\n", w->median_ms,
                w->min_ms, w->msamples_per_s, w->diff.rmse, w->diff.psnr_db, w->diff.max_abs * 255,
                100 * w->diff.share_over_1_255, w->front ? "*" : "",
                w->set.kind == VL_ACC_EFFECTS ? w->set.label : "");
    }
}

static int write_csv(const char *path, const row *rows, int n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return fail("--csv: cannot write '%s'", path);
    fprintf(f, "index,kind,label,step_vox,precision,interpolation,termination,jitter,"
               "preintegrated,algorithm,skip_empty,median_ms,min_ms,samples,msamples_per_s,rmse,"
               "psnr_db,max_abs_255,share_over_1_255,pareto\n");
    for (int i = 0; i < n; i++) {
        const row *w = &rows[i];
        const vl_scene_render *r = &w->set.render;
        fprintf(f, "%d,%s,\"%s\",%.17g,%s,%s,%.17g,%d,%d,%s,%d,", i + 1,
                vl_acc_kind_name(w->set.kind), w->set.label, r->step_vox,
                vl_acc_precision_name(r->precision), vl_acc_interpolation_name(r->interpolation),
                r->termination, !!r->jitter, !!r->preintegrated,
                vl_acc_algorithm_name(r->algorithm), !!r->skip_empty);
        if (w->ok)
            fprintf(f, "%.4f,%.4f,%llu,%.3f,%.9g,%.6f,%.6f,%.9g,%d\n", w->median_ms, w->min_ms,
                    (unsigned long long)w->samples, w->msamples_per_s, w->diff.rmse,
                    w->diff.psnr_db, w->diff.max_abs * 255, w->diff.share_over_1_255, w->front);
        else
            fprintf(f, "nan,nan,0,nan,nan,nan,nan,nan,0\n");
    }
    int bad = ferror(f);
    if (fclose(f) || bad)
        return fail("--csv: error writing '%s'", path);
    return 0;
}

static int write_plot(const char *path, const char *scene_path, const vl_scene *s, uint32_t threads,
                      long frames, const row *rows, int n)
{
    static const char *const groups[] = {"base (the scene's own settings)", "step x precision grid",
                                         "one factor changed", "combination", "effects' settings"};
    vl_acc_point pts[VL_ACC_MAX_SETTINGS];
    for (int i = 0; i < n; i++) {
        pts[i].time_ms = rows[i].ok ? rows[i].median_ms : NAN;
        pts[i].rmse = rows[i].ok ? rows[i].diff.rmse : NAN;
        pts[i].on_front = rows[i].front;
        pts[i].group = (int)rows[i].set.kind;
        pts[i].label = rows[i].set.label;
    }
    const char *name = strrchr(scene_path, '/');
    char title[VL_PATH_MAX + 64], subtitle[160];
    snprintf(title, sizeof title, "voxlum accuracy: %s", name ? name + 1 : scene_path);
    snprintf(subtitle, sizeof subtitle,
             "%ux%u pixels, %u threads, median of %ld frames; "
             "error against the double-precision reference",
             s->render.width, s->render.height, threads, frames);
    vl_acc_plot p = {title, subtitle, groups, 5, pts, (size_t)n};
    if (ends_with(path, ".png")) {
        vl_err err = {{0}};
        if (vl_acc_plot_png(path, &p, &err))
            return fail("--plot: %s", err.msg);
        return 0;
    }
    FILE *f = fopen(path, "w");
    if (!f)
        return fail("--plot: cannot write '%s'", path);
    int bad = vl_acc_plot_svg(f, &p);
    if (fclose(f) || bad)
        return fail("--plot: error writing '%s'", path);
    return 0;
}

int vl_cmd_accuracy(int argc, char **argv)
{
    options o;
    int prc = parse_args(argc, argv, &o);
    if (prc)
        return prc == 2 ? 0 : 1;
    vl_cli_scene cs;
    if (open_scene(&cs, &o))
        return 1;
    const vl_scene *s = &cs.scene;
    uint32_t threads = o.threads >= 0 ? (uint32_t)o.threads : s->render.threads;
    if (!threads)
        threads = vl_cli_cpu_count();
    int rc = 1, n = 0;
    size_t px = (size_t)s->render.width * s->render.height * 3;
    vl_image ref = {s->render.width, s->render.height, 3, malloc(px * sizeof(float))};
    float *rgb = malloc(px * sizeof(float));
    double *ms = malloc((size_t)VL_ACC_MAX_SETTINGS * (size_t)o.frames * sizeof *ms);
    row *rows = calloc(VL_ACC_MAX_SETTINGS, sizeof *rows);
    vl_acc_setting *sets = calloc(VL_ACC_MAX_SETTINGS, sizeof *sets);
    if (!ref.pixels || !rgb || !ms || !rows || !sets) {
        fail("out of memory for %s", o.scene_path);
        goto done;
    }

    vl_reference_opts ropts;
    vl_reference_opts_defaults(&ropts);
    ropts.threads = threads;
    fprintf(stderr, "[reference] %ux%u, double precision ... ", ref.width, ref.height);
    double t0 = vl_cli_now_ms();
    int err = vl_reference_render(s, &cs.raw, &ropts, ref.pixels);
    double ref_ms = vl_cli_now_ms() - t0;
    if (err) {
        fputc('\n', stderr);
        fprintf(stderr, FAIL_PREFIX "%s: the reference cannot render the scene: %s\n", o.scene_path,
                vl_strerror(err));
        goto done;
    }
    fprintf(stderr, "%.0f ms\n", ref_ms);

    n = vl_acc_sweep_scene(s, o.quick, sets, VL_ACC_MAX_SETTINGS);
    int failed = 0;
    for (int i = 0; i < n; i++) {
        rows[i].set = sets[i];
        rows[i].ms = ms + (size_t)i * (size_t)o.frames;
        fprintf(stderr, "[%d/%d] %s ... ", i + 1, n, rows[i].set.label);
        vl_err why = {{0}};
        int e = setup(&cs, &ref, threads, rgb, &rows[i], &why);
        if (e) {
            fprintf(stderr, "cannot be rendered: %s\n", why.msg[0] ? why.msg : vl_strerror(e));
            failed++;
        } else {
            fprintf(stderr, "first frame %.1f ms, rmse %.3g\n", rows[i].first_ms,
                    rows[i].diff.rmse);
        }
    }
    for (long f = 0; f < o.frames; f++) {
        double t0 = vl_cli_now_ms();
        timing_round(rows, n, (int)f, threads);
        fprintf(stderr, "[timing %ld/%ld] every setting once: %.0f ms\n", f + 1, o.frames,
                vl_cli_now_ms() - t0);
    }
    for (int i = 0; i < n; i++)
        if (rows[i].ok)
            summarise(&rows[i], o.frames);
    for (int i = 0; i < n; i++)
        fprintf(stderr, "[%d/%d] %s ... %s%.1f ms\n", i + 1, n, rows[i].set.label,
                rows[i].ok ? "" : "not rendered ", rows[i].ok ? rows[i].median_ms : 0.0);

    double time_ms[VL_ACC_MAX_SETTINGS], rmse[VL_ACC_MAX_SETTINGS];
    unsigned char front[VL_ACC_MAX_SETTINGS];
    for (int i = 0; i < n; i++) {
        time_ms[i] = rows[i].ok ? rows[i].median_ms : NAN;
        rmse[i] = rows[i].ok ? rows[i].diff.rmse : NAN;
    }
    size_t n_front = vl_acc_pareto(time_ms, rmse, (size_t)n, front);
    for (int i = 0; i < n; i++)
        rows[i].front = front[i];

    printf("scene %s  %ux%u  threads %u  frames %ld (median and min over interleaved "
           "rounds, each frame after a warm-up frame)\n",
           o.scene_path, s->render.width, s->render.height, threads, o.frames);
    printf("reference: double precision, substep %g voxel, %.0f ms\n", ropts.substep_vox, ref_ms);
    print_table(stdout, rows, n);
    printf("* = Pareto front by RMSE (%zu of %d settings): no other setting is at least as fast "
           "and at least as accurate, and better in one.\n",
           n_front, n);
    if (failed)
        printf("%d setting(s) could not be rendered\n", failed);
    fflush(stdout);
    if (o.csv_path && write_csv(o.csv_path, rows, n))
        goto done;
    if (o.plot_path && write_plot(o.plot_path, o.scene_path, s, threads, o.frames, rows, n))
        goto done;
    rc = 0;
done:
    for (int i = 0; rows && i < n; i++)
        vl_renderer_destroy(rows[i].r);
    free(sets);
    free(rows);
    free(ms);
    free(rgb);
    free(ref.pixels);
    vl_cli_scene_close(&cs);
    return rc;
}
