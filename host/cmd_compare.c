/* voxlum compare: how far apart two images are, and optionally whether that is too far. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

/* Exit codes: 0 compared (and within any limits), 1 error, 3 over a --max-abs/--min-psnr limit. */
enum { CMP_OK = 0, CMP_ERROR = 1, CMP_OVER_LIMIT = 3 };

typedef struct {
    const char *path[2];
    int json;
    int has_max_abs, has_min_psnr;
    double max_abs, min_psnr_db;
} cmp_args;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: voxlum compare A B [--json] [--max-abs X] [--min-psnr DB]\n"
            "\n"
            "Compares two images (PNG, PGM, PPM or PFM) of the same size on 0..1 values over\n"
            "all channels; a grey image against an RGB one counts as grey in all three channels.\n"
            "Prints rmse, psnr_db (inf when identical; null in --json), max_abs, max_abs_255\n"
            "(max_abs in 8-bit steps) and share_over_1_255 (share of pixels with a channel off\n"
            "by more than one 8-bit step).\n"
            "\n"
            "  --json          one JSON object instead of one value per line\n"
            "  --max-abs X     exit 3 if max_abs > X\n"
            "  --min-psnr DB   exit 3 if psnr_db < DB\n"
            "\n"
            "exit: 0 compared, 1 error, 3 over a limit\n");
}

/* One line on stderr; returns CMP_ERROR so callers can `return fail(...)`. */
static int fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "voxlum compare: ");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return CMP_ERROR;
}

static int parse_number(const char *flag, const char *text, double *out)
{
    char *end;
    *out = strtod(text, &end);
    if (end == text || *end != '\0' || isnan(*out))
        return fail("%s: '%s' is not a number", flag, text);
    return 0;
}

/* "--flag X" or "--flag=X"; returns 1 when argv[*i] is this flag, -1 on a bad value. */
static int flag_value(int argc, char **argv, int *i, const char *flag, double *out)
{
    size_t n = strlen(flag);
    if (strncmp(argv[*i], flag, n) != 0)
        return 0;
    const char *text;
    if (argv[*i][n] == '=')
        text = argv[*i] + n + 1;
    else if (argv[*i][n] == '\0' && *i + 1 < argc)
        text = argv[++*i];
    else if (argv[*i][n] == '\0')
        return fail("%s needs a value", flag), -1;
    else
        return 0;
    return parse_number(flag, text, out) ? -1 : 1;
}

/* Returns -1 to exit 0 (help), 0 to go on, or CMP_ERROR. */
static int parse_args(int argc, char **argv, cmp_args *a)
{
    int n_paths = 0;
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        int r;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            usage(stdout);
            return -1;
        } else if (!strcmp(s, "--json")) {
            a->json = 1;
        } else if ((r = flag_value(argc, argv, &i, "--max-abs", &a->max_abs)) != 0) {
            if (r < 0)
                return CMP_ERROR;
            a->has_max_abs = 1;
        } else if ((r = flag_value(argc, argv, &i, "--min-psnr", &a->min_psnr_db)) != 0) {
            if (r < 0)
                return CMP_ERROR;
            a->has_min_psnr = 1;
        } else if (s[0] == '-' && s[1] != '\0') {
            return fail("unknown option '%s' (voxlum compare --help)", s);
        } else if (n_paths < 2) {
            a->path[n_paths++] = s;
        } else {
            return fail("one image too many: '%s'", s);
        }
    }
    if (n_paths != 2)
        return fail("need two images (usage: voxlum compare A B [--json] [--max-abs X] "
                    "[--min-psnr DB])");
    return 0;
}

static void print_diff(const vl_image_diff *d, int json)
{
    /* Six digits: enough to tell results apart, few enough to read. */
    if (json) {
        printf("{\"rmse\": %.6g, \"psnr_db\": ", d->rmse);
        if (isinf(d->psnr_db))
            printf("null");
        else
            printf("%.6g", d->psnr_db);
        printf(", \"max_abs\": %.6g, \"max_abs_255\": %.6g, \"share_over_1_255\": %.6g}\n",
               d->max_abs, d->max_abs * 255.0, d->share_over_1_255);
        return;
    }
    printf("rmse %.6g\n", d->rmse);
    if (isinf(d->psnr_db))
        printf("psnr_db inf\n");
    else
        printf("psnr_db %.6g\n", d->psnr_db);
    printf("max_abs %.6g\nmax_abs_255 %.6g\nshare_over_1_255 %.6g\n", d->max_abs,
           d->max_abs * 255.0, d->share_over_1_255);
}

/* Reports every limit exceeded on stderr; returns CMP_OVER_LIMIT if any was. */
static int check_limits(const cmp_args *a, const vl_image_diff *d)
{
    int rc = CMP_OK;
    if (a->has_max_abs && d->max_abs > a->max_abs) {
        fprintf(stderr, "voxlum compare: max_abs %.6g exceeds %g\n", d->max_abs, a->max_abs);
        rc = CMP_OVER_LIMIT;
    }
    if (a->has_min_psnr && d->psnr_db < a->min_psnr_db) {
        fprintf(stderr, "voxlum compare: psnr_db %.6g is below %g\n", d->psnr_db, a->min_psnr_db);
        rc = CMP_OVER_LIMIT;
    }
    return rc;
}

int vl_cmd_compare(int argc, char **argv)
{
    cmp_args a = {{NULL, NULL}, 0, 0, 0, 0, 0};
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc < 0 ? CMP_OK : rc;

    vl_image img[2] = {{0, 0, 0, NULL}, {0, 0, 0, NULL}};
    vl_image_diff d;
    vl_err err = {{0}};
    for (int k = 0; k < 2; k++)
        if (vl_image_load(a.path[k], &img[k], &err)) {
            rc = fail("%s", err.msg);
            goto out_free;
        }
    if (img[0].width != img[1].width || img[0].height != img[1].height) {
        fprintf(stderr, "voxlum compare: size mismatch: %s is %ux%u, %s is %ux%u\n", a.path[0],
                img[0].width, img[0].height, a.path[1], img[1].width, img[1].height);
        rc = CMP_ERROR;
        goto out_free;
    }
    if (vl_image_compare(&img[0], &img[1], &d, &err)) {
        rc = fail("%s", err.msg);
        goto out_free;
    }
    print_diff(&d, a.json);
    rc = check_limits(&a, &d);
out_free:
    vl_image_free(&img[1]);
    vl_image_free(&img[0]);
    return rc;
}
