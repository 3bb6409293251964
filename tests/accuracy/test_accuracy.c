/* Tests of `voxlum accuracy`: the Pareto front, the sweep, the plot writers and the CLI's output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "accuracy_pareto.h"
#include "accuracy_plot.h"
#include "accuracy_sweep.h"
#include "vl_io.h"

static int failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

/* ---- Pareto front on hand-made points -------------------------------------------- */

static void expect_front(const double *t, const double *e, size_t n, const char *want)
{
    unsigned char f[32];
    size_t count = vl_acc_pareto(t, e, n, f), want_count = 0;
    for (size_t i = 0; i < n; i++) {
        want_count += want[i] == '1';
        if (f[i] != (want[i] == '1')) {
            fprintf(stderr, "point %zu (time %g, error %g): on_front %d, expected %c\n", i, t[i],
                    e[i], f[i], want[i]);
            failures++;
        }
    }
    CHECK(count == want_count);
}

static int test_pareto(void)
{
    /* A staircase with points behind it: (1, 10) (2, 5) (4, 1) are the front; (3, 6) is
     * beaten by (2, 5); (5, 1) is as accurate as (4, 1) but slower. */
    double t1[] = {3, 1, 4, 2, 5}, e1[] = {6, 10, 1, 5, 1};
    expect_front(t1, e1, 5, "01110");
    /* Equal time, different error: only the more accurate one. */
    double t2[] = {2, 2, 1}, e2[] = {3, 4, 9};
    expect_front(t2, e2, 3, "101");
    /* Exact duplicates both stay; a lone point is on the front. */
    double t3[] = {1, 1}, e3[] = {2, 2};
    expect_front(t3, e3, 2, "11");
    expect_front(t3, e3, 1, "1");
    /* Non-finite points are never on the front and hide nothing: the NaN-time point
     * would otherwise "dominate" (2, 2) under a careless comparison. */
    double t4[] = {NAN, 2, INFINITY, 3}, e4[] = {0, 2, 0, 1};
    expect_front(t4, e4, 4, "0101");
    double t5[] = {1, 2}, e5[] = {NAN, 5};
    expect_front(t5, e5, 2, "01");
    /* Strictly increasing time and error: only the fastest. */
    double t6[] = {4, 3, 2, 1}, e6[] = {4, 3, 2, 1};
    expect_front(t6, e6, 4, "0001");
    /* Trade-off everywhere: all on the front. */
    double t7[] = {1, 2, 3, 4}, e7[] = {4, 3, 2, 1};
    expect_front(t7, e7, 4, "1111");
    expect_front(t7, e7, 0, "");
    return failures;
}

/* ---- the sweep -------------------------------------------------------------------- */

static int find(const vl_acc_setting *s, int n, double step, vl_precision p,
                const vl_scene_render *base)
{
    for (int i = 0; i < n; i++) {
        vl_scene_render r = *base;
        r.step_vox = step;
        r.precision = p;
        if (vl_acc_same_setting(&s[i].render, &r))
            return i;
    }
    return -1;
}

static void check_sweep(const vl_scene_render *base, int quick)
{
    vl_acc_setting s[VL_ACC_MAX_SETTINGS];
    int n = vl_acc_sweep(base, quick, s, VL_ACC_MAX_SETTINGS);
    CHECK(n > 3 && n < VL_ACC_MAX_SETTINGS);
    CHECK(s[0].kind == VL_ACC_BASE && !strcmp(s[0].label, "base"));
    CHECK(vl_acc_same_setting(&s[0].render, base));
    for (int i = 0; i < n; i++) {
        CHECK(s[i].label[0]);
        CHECK(s[i].render.width == base->width && s[i].render.background[0] == base->background[0]);
        for (int j = 0; j < i; j++)
            CHECK(!vl_acc_same_setting(&s[i].render, &s[j].render));
    }
    static const double full[] = {2, 1, 0.5, 0.25, 0.125}, small[] = {2, 0.5, 0.125};
    const double *steps = quick ? small : full;
    for (int k = 0; k < (quick ? 3 : 5); k++)
        for (int p = quick ? VL_PRECISION_HIGH : VL_PRECISION_FAST; p <= VL_PRECISION_HIGH; p++)
            CHECK(find(s, n, steps[k], (vl_precision)p, base) >= 0);
    /* every factor is varied on its own somewhere */
    int nearest = 0, jitter = 0, pre = 0, shells = 0, term = 0;
    for (int i = 0; i < n; i++) {
        const vl_scene_render *r = &s[i].render;
        nearest |= r->interpolation != base->interpolation;
        jitter |= !r->jitter != !base->jitter;
        pre |= !r->preintegrated != !base->preintegrated;
        shells |= r->algorithm != base->algorithm;
        term |= r->termination != base->termination;
    }
    CHECK(nearest && jitter && pre && shells && term);
    /* a one-factor label names its factor */
    for (int i = 0; i < n; i++)
        if (s[i].render.interpolation != base->interpolation && s[i].kind == VL_ACC_ONE)
            CHECK(!strcmp(s[i].label, base->interpolation == VL_NEAREST ? "interpolation=trilinear"
                                                                        : "interpolation=nearest"));
}

static int test_sweep(void)
{
    vl_scene sc;
    vl_scene_defaults(&sc);
    check_sweep(&sc.render, 0);
    check_sweep(&sc.render, 1);
    /* a base off the grid and with every switch on is still first and still swept */
    sc.render.step_vox = 0.3;
    sc.render.jitter = sc.render.preintegrated = 1;
    sc.render.interpolation = VL_NEAREST;
    sc.render.precision = VL_PRECISION_FAST;
    check_sweep(&sc.render, 0);
    check_sweep(&sc.render, 1);
    vl_acc_setting few[3];
    CHECK(vl_acc_sweep(&sc.render, 0, few, 3) == 3);
    return failures;
}

/* ---- plot files --------------------------------------------------------------------- */

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    if (buf)
        buf[n] = 0;
    fclose(f);
    return buf;
}

static int count_of(const char *s, const char *what)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, what)); p += strlen(what))
        n++;
    return n;
}

/* Starts with <svg, ends with </svg>, one <circle per drawn setting, tags balanced. */
static void check_svg(const char *path, int circles)
{
    char *s = slurp(path);
    CHECK(s != NULL);
    if (!s)
        return;
    CHECK(!strncmp(s, "<svg ", 5));
    size_t n = strlen(s);
    while (n && (s[n - 1] == '\n' || s[n - 1] == ' '))
        n--;
    CHECK(n >= 6 && !strncmp(s + n - 6, "</svg>", 6));
    CHECK(count_of(s, "<svg") == 1 && count_of(s, "</svg>") == 1);
    int c = count_of(s, "<circle ");
    if (c != circles)
        fprintf(stderr, "%s: %d circles, expected %d\n", path, c, circles);
    CHECK(c == circles);
    CHECK(count_of(s, "</circle>") == circles);
    CHECK(count_of(s, "<text") == count_of(s, "</text>"));
    CHECK(count_of(s, "<g") == count_of(s, "</g>"));
    CHECK(count_of(s, "<polyline") == 1);
    CHECK(strstr(s, "log scale") && strstr(s, "(ms") && strstr(s, "RMSE"));
    CHECK(!strstr(s, "nan") && !strstr(s, "inf"));
    free(s);
}

static int test_plot(const char *dir)
{
    static const char *const groups[] = {"base", "grid & <more>"};
    vl_acc_point pts[] = {
        {10, 0.01, 1, 0, "base"},         {40, 0.002, 1, 1, "step=0.125 \"high\""},
        {20, 0.02, 0, 1, "slow and bad"}, {5, 0.05, 1, 1, "step=2"},
        {NAN, 0.01, 0, 1, "failed"},      {8, 0, 1, 1, "exact"},
        {7, INFINITY, 0, 0, "infinite"},
    };
    vl_acc_plot p = {"voxlum accuracy: test & <scene>", "subtitle", groups, 2, pts, 7};
    char path[1024];
    snprintf(path, sizeof path, "%s/plot-unit.svg", dir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f)
        return failures;
    CHECK(vl_acc_plot_svg(f, &p) == 0);
    fclose(f);
    check_svg(path, 5); /* the NaN-time and infinite-error points are not drawn */
    char *s = slurp(path);
    CHECK(s && strstr(s, "test &amp; &lt;scene&gt;") && strstr(s, "&quot;high&quot;"));
    free(s);

    snprintf(path, sizeof path, "%s/plot-unit.png", dir);
    vl_err err = {{0}};
    CHECK(vl_acc_plot_png(path, &p, &err) == 0);
    vl_image img = {0};
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.width == VL_ACC_PLOT_WIDTH && img.height == VL_ACC_PLOT_HEIGHT && img.channels == 3);
    if (img.pixels) {
        /* not blank: some dark (text, frame) and some red (the front) pixels */
        size_t dark = 0, red = 0, n = (size_t)img.width * img.height;
        for (size_t i = 0; i < n; i++) {
            const float *q = img.pixels + 3 * i;
            dark += q[0] < 0.2f && q[1] < 0.2f && q[2] < 0.2f;
            red += q[0] > 0.7f && q[1] < 0.3f && q[2] < 0.3f;
        }
        CHECK(dark > 1000 && red > 200);
    }
    vl_image_free(&img);
    return failures;
}

/* ---- the CLI's CSV and SVG ------------------------------------------------------------ */

#define MAX_FIELDS 32

/* Splits one CSV line in place (quotes allowed around fields without commas). */
static int split(char *line, char **field)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line; n < MAX_FIELDS;) {
        field[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma)
            break;
        *comma = 0;
        p = comma + 1;
    }
    for (int i = 0; i < n; i++) {
        size_t k = strlen(field[i]);
        if (k >= 2 && field[i][0] == '"' && field[i][k - 1] == '"') {
            field[i][k - 1] = 0;
            field[i]++;
        }
    }
    return n;
}

static const char *csv_header =
    "index,kind,label,step_vox,precision,interpolation,termination,jitter,preintegrated,"
    "algorithm,skip_empty,median_ms,min_ms,samples,msamples_per_s,rmse,psnr_db,max_abs_255,"
    "share_over_1_255,pareto";

enum {
    C_KIND = 1,
    C_STEP = 3,
    C_PREC,
    C_INTERP,
    C_TERM,
    C_JIT,
    C_PRE,
    C_ALGO,
    C_SKIP,
    C_MEDIAN,
    C_MIN,
    C_SAMPLES,
    C_MSPS,
    C_RMSE,
    C_PSNR,
    C_MAX,
    C_SHARE,
    C_PARETO,
    N_COLS
};

typedef struct {
    char text[1024];
    char *f[MAX_FIELDS];
    int n;
} csv_row;

static double num(const csv_row *r, int c)
{
    char *end;
    double v = strtod(r->f[c], &end);
    return *end ? NAN : v;
}

/* Same settings as the base row except step and precision. */
static int like_base(const csv_row *r, const csv_row *base)
{
    static const int cols[] = {C_INTERP, C_TERM, C_JIT, C_PRE, C_ALGO, C_SKIP};
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++)
        if (strcmp(r->f[cols[i]], base->f[cols[i]]))
            return 0;
    return 1;
}

static int test_output(const char *csv, const char *svg, const char *png, const char *scene,
                       int n_sets, char **sets)
{
    vl_scene sc;
    vl_err err = {{0}};
    if (vl_scene_load(scene, &sc, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    for (int i = 0; i < n_sets; i++)
        CHECK(vl_scene_override(&sc, sets[i], &err) == 0);
    vl_acc_setting st[VL_ACC_MAX_SETTINGS];
    int want = vl_acc_sweep(&sc.render, 1, st, VL_ACC_MAX_SETTINGS);

    FILE *f = fopen(csv, "r");
    CHECK(f != NULL);
    if (!f)
        return failures;
    static csv_row rows[VL_ACC_MAX_SETTINGS + 1];
    char header[1024];
    CHECK(fgets(header, sizeof header, f) != NULL);
    header[strcspn(header, "\r\n")] = 0;
    CHECK(!strcmp(header, csv_header));
    int n = 0;
    while (n <= VL_ACC_MAX_SETTINGS && fgets(rows[n].text, sizeof rows[n].text, f)) {
        rows[n].n = split(rows[n].text, rows[n].f);
        n++;
    }
    fclose(f);
    if (n != want)
        fprintf(stderr, "%s: %d rows, the quick sweep has %d settings\n", csv, n, want);
    CHECK(n == want);
    int fronts = 0, fine = -1, coarse = -1;
    double fine_step = INFINITY, coarse_step = 0;
    for (int i = 0; i < n; i++) {
        csv_row *r = &rows[i];
        CHECK(r->n == N_COLS);
        if (r->n != N_COLS)
            return failures;
        CHECK(atoi(r->f[0]) == i + 1);
        CHECK(!strcmp(r->f[C_KIND], vl_acc_kind_name(st[i].kind)));
        CHECK(num(r, C_STEP) == st[i].render.step_vox);
        for (int c = C_STEP; c < N_COLS; c++)
            if (c == C_STEP || c == C_TERM || c >= C_MEDIAN) {
                if (!isfinite(num(r, c)))
                    fprintf(stderr, "row %d column %d: '%s' is not a finite number\n", i + 1, c,
                            r->f[c]);
                CHECK(isfinite(num(r, c)));
            }
        CHECK(num(r, C_MEDIAN) > 0 && num(r, C_MIN) > 0 && num(r, C_MIN) <= num(r, C_MEDIAN));
        CHECK(num(r, C_RMSE) > 0 && num(r, C_RMSE) < 1);
        CHECK(num(r, C_SHARE) >= 0 && num(r, C_SHARE) <= 1);
        CHECK(num(r, C_SAMPLES) > 0);
        fronts += atoi(r->f[C_PARETO]);
        if (!strcmp(r->f[C_PREC], "high") && like_base(r, &rows[0])) {
            double s = num(r, C_STEP);
            if (s < fine_step)
                fine_step = s, fine = i;
            if (s > coarse_step)
                coarse_step = s, coarse = i;
        }
    }
    CHECK(fronts >= 1);
    /* the fastest setting is always on the front */
    int fastest = 0;
    for (int i = 1; i < n; i++)
        if (num(&rows[i], C_MEDIAN) < num(&rows[fastest], C_MEDIAN))
            fastest = i;
    CHECK(atoi(rows[fastest].f[C_PARETO]) == 1);
    /* finer steps converge to the reference: catches a broken step or opacity correction */
    CHECK(fine >= 0 && coarse >= 0 && fine_step == 0.125 && coarse_step == 2);
    if (fine >= 0 && coarse >= 0) {
        fprintf(stderr, "step %g: rmse %s; step %g: rmse %s\n", fine_step, rows[fine].f[C_RMSE],
                coarse_step, rows[coarse].f[C_RMSE]);
        CHECK(num(&rows[fine], C_RMSE) < num(&rows[coarse], C_RMSE));
    }
    check_svg(svg, n);
    vl_image img = {0};
    CHECK(vl_image_load(png, &img, &err) == 0);
    CHECK(img.width == VL_ACC_PLOT_WIDTH && img.height == VL_ACC_PLOT_HEIGHT);
    vl_image_free(&img);
    return failures;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "pareto"))
        return test_pareto() ? 1 : 0;
    if (argc >= 2 && !strcmp(argv[1], "sweep"))
        return test_sweep() ? 1 : 0;
    if (argc >= 3 && !strcmp(argv[1], "plot"))
        return test_plot(argv[2]) ? 1 : 0;
    if (argc >= 6 && !strcmp(argv[1], "output"))
        return test_output(argv[2], argv[3], argv[4], argv[5], argc - 6, argv + 6) ? 1 : 0;
    fprintf(stderr,
            "usage: test_accuracy pareto | sweep | plot DIR | output CSV SVG PNG SCENE [SET...]\n");
    return 2;
}
