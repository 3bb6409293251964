/* Scene files: the INI-like text format of docs/scene-format.md, read, overridden, written. */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_ini.h"
#include "vl_io.h"

#define SCENE_LINE_MAX VL_INI_LINE_MAX
/* Scene files are hand-sized; anything larger is not a scene file. */
#define SCENE_FILE_MAX (1u << 20)
/* The range messages below spell these limits out. */
_Static_assert(VL_MAX_DIM == 16384, "[volume] dims range text");
_Static_assert(VL_TF_MAX_POINTS == 256, "documented point limit");
/* How much of an offending value an error message echoes. */
#define ECHO "%.64s"

enum { SEC_NONE = -1, SEC_VOLUME, SEC_TRANSFER, SEC_CAMERA, SEC_RENDER, SEC_EFFECTS, SEC_COUNT };

static const char *const section_names[SEC_COUNT] = {"volume", "transfer", "camera", "render",
                                                     "effects"};

/* Where a value came from, for the "NAME:LINE: [section] key: " prefix of errors. */
struct where {
    const char *name;
    unsigned line; /* 0: an override, no line */
    int section;
    const char *key; /* NULL before the key is known */
    vl_err *err;
};

static int fail(const struct where *w, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int fail(const struct where *w, int code, const char *fmt, ...)
{
    vl_ini_where iw = {w->name, w->line, w->section != SEC_NONE ? section_names[w->section] : NULL,
                       w->section != SEC_NONE ? w->key : NULL};
    va_list ap;
    va_start(ap, fmt);
    int rc = vl_ini_vfail(w->err, code, &iw, fmt, ap);
    va_end(ap);
    return rc;
}

/* ---- lexical helpers: ASCII only, independent of the C locale's ctype tables ---- */

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Cuts v into whitespace-separated tokens; fills at most max, returns how many there are. */
static int split_ws(char *v, char **tok, int max)
{
    int n = 0;
    for (int i = 0; i < max; i++)
        tok[i] = NULL;
    for (;;) {
        while (is_space(*v))
            v++;
        if (!*v)
            return n;
        if (n < max)
            tok[n] = v;
        n++;
        while (*v && !is_space(*v))
            v++;
        if (*v)
            *v++ = '\0';
    }
}

/* Plain decimal notation only: no hex floats, no "nan"/"inf", nothing trailing. */
static int is_decimal(const char *s)
{
    int digits = 0;
    if (*s == '+' || *s == '-')
        s++;
    while (is_digit(*s))
        s++, digits++;
    if (*s == '.') {
        s++;
        while (is_digit(*s))
            s++, digits++;
    }
    if (!digits)
        return 0;
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!is_digit(*s))
            return 0;
        while (is_digit(*s))
            s++;
    }
    return *s == '\0';
}

static int names_non_finite(const char *s)
{
    char low[4] = {0};
    if (*s == '+' || *s == '-')
        s++;
    for (int i = 0; i < 3 && s[i]; i++)
        low[i] = (char)(s[i] | 0x20);
    return strcmp(low, "nan") == 0 || strcmp(low, "inf") == 0;
}

/* label: what the token is within a multi-value key ("R ", "opacity "), or "". */
static int get_double(const struct where *w, const char *label, const char *tok, double *out)
{
    if (!is_decimal(tok)) {
        if (names_non_finite(tok))
            return fail(w, VL_ERR_FORMAT, "%s'" ECHO "' is not a finite number", label, tok);
        return fail(w, VL_ERR_FORMAT, "%s'" ECHO "' is not a number", label, tok);
    }
    double v = strtod(tok, NULL);
    if (!isfinite(v))
        return fail(w, VL_ERR_RANGE, "%s'" ECHO "' is not a finite number", label, tok);
    *out = v;
    return 0;
}

/* A range on doubles; `text` completes "'x' is not ...". */
typedef struct {
    double lo, hi;
    int lo_open, hi_open; /* 1: the bound itself is excluded */
    const char *text;
} drange;

static const drange R_UNIT = {0, 1, 0, 0, "in 0..1"};
static const drange R_DISTANCE = {0, HUGE_VAL, 0, 0, ">= 0 physical units (or 'fit')"};
static const drange R_PIXEL = {VL_PIXEL_VOX_MIN, VL_PIXEL_VOX_MAX, 0, 0,
                               "in 1e-6..1e6 voxels per pixel (or 'fit')"};
static const drange R_FOV = {VL_FOV_MIN_DEG, 180, 0, 1, "in 0.001..180 degrees, 180 excluded"};
static const drange R_STEP = {1.0 / 1024, 1024, 0, 0, "in 1/1024..1024 voxels"};
static const drange R_TERMINATION = {0, 1, 0, 1, "in 0..1, 1 excluded"};
/* The limits of src/vl_limits.h, in which everything these values feed stays finite. */
static const drange R_SPACING = {VL_SPACING_MIN, VL_SPACING_MAX, 0, 0,
                                 "in 1e-9..1e9 physical units per voxel"};
static const drange R_UNIT_VOX = {VL_UNIT_VOX_MIN, VL_UNIT_VOX_MAX, 0, 0, "in 1/1024..1e6 voxels"};
static const drange R_DATA = {-VL_DATA_ABS_MAX, VL_DATA_ABS_MAX, 0, 0, "in -1e38..1e38 data units"};
static const drange R_SLOPE = {VL_SLOPE_MIN, VL_SLOPE_MAX, 0, 0, "in 1e-30..1e30"};
static const drange R_ANGLE = {-VL_ANGLE_MAX_DEG, VL_ANGLE_MAX_DEG, 0, 0, "in -1e6..1e6 degrees"};
/* [effects]; the reasons for each limit are in docs/scene-format.md. */
_Static_assert((int)VL_EFFECT_SHININESS_MAX == 256 && (int)VL_EFFECT_LIGHT_MAX == 16 &&
                   (long)VL_EFFECT_DIRECTION_MAX == 1000000 && VL_EFFECT_GRADIENT_BITS_MIN == 2 &&
                   VL_EFFECT_GRADIENT_BITS_MAX == 8,
               "[effects] range texts");
static const drange R_WEIGHT = {0, VL_EFFECT_WEIGHT_MAX, 0, 0, "in 0..1"};
static const drange R_SHININESS = {VL_EFFECT_SHININESS_MIN, VL_EFFECT_SHININESS_MAX, 0, 0,
                                   "in 1..256"};
static const drange R_ANISOTROPY = {-1, 1, 1, 1, "in -1..1, both excluded"};
static const drange R_DIRECTION = {-VL_EFFECT_DIRECTION_MAX, VL_EFFECT_DIRECTION_MAX, 0, 0,
                                   "in -1e6..1e6"};
static const drange R_LIGHT = {0, VL_EFFECT_LIGHT_MAX, 0, 0, "in 0..16"};

static int get_double_in(const struct where *w, const char *label, const char *tok, const drange *r,
                         double *out)
{
    double v = 0;
    int rc = get_double(w, label, tok, &v);
    if (rc)
        return rc;
    if (v < r->lo || v > r->hi || (r->lo_open && v == r->lo) || (r->hi_open && v == r->hi))
        return fail(w, VL_ERR_RANGE, "%s'" ECHO "' is not %s", label, tok, r->text);
    *out = v;
    return 0;
}

/* Unsigned decimal integer in lo..hi; `text` completes "'x' is not ...". */
static int get_uint(const struct where *w, const char *label, const char *tok, uint64_t lo,
                    uint64_t hi, const char *text, uint64_t *out)
{
    const char *p = tok;
    uint64_t v = 0;
    int overflow = 0;

    if (*p == '-' && is_digit(p[1]))
        return fail(w, VL_ERR_RANGE, "%s'" ECHO "' is not %s", label, tok, text);
    if (!*p)
        return fail(w, VL_ERR_FORMAT, "%s'' is not an integer", label);
    for (; *p; p++) {
        if (!is_digit(*p))
            return fail(w, VL_ERR_FORMAT, "%s'" ECHO "' is not an integer", label, tok);
        unsigned d = (unsigned)(*p - '0');
        if (v > (UINT64_MAX - d) / 10)
            overflow = 1;
        else
            v = v * 10 + d;
    }
    if (overflow || v < lo || v > hi)
        return fail(w, VL_ERR_RANGE, "%s'" ECHO "' is not %s", label, tok, text);
    *out = v;
    return 0;
}

static int get_u32(const struct where *w, const char *tok, uint32_t lo, uint32_t hi,
                   const char *text, uint32_t *out)
{
    uint64_t v = 0;
    int rc = get_uint(w, "", tok, lo, hi, text, &v);
    if (rc == 0)
        *out = (uint32_t)v;
    return rc;
}

/* Exactly n whitespace-separated values, or an error naming how many there were. */
static int get_tokens(const struct where *w, char *value, char **tok, int n)
{
    int got = split_ws(value, tok, n);
    if (got != n)
        return fail(w, VL_ERR_FORMAT, "expected %d value%s, got %d", n, n == 1 ? "" : "s", got);
    return 0;
}

static int get_enum(const struct where *w, char *value, const char *const *names, int n, int *out)
{
    char *tok = NULL;
    int rc = get_tokens(w, value, &tok, 1);
    if (rc)
        return rc;
    for (int i = 0; i < n; i++)
        if (strcmp(tok, names[i]) == 0) {
            *out = i;
            return 0;
        }
    char list[160] = "";
    for (int i = 0; i < n; i++) {
        strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
        strncat(list, names[i], sizeof list - strlen(list) - 1);
    }
    return fail(w, VL_ERR_FORMAT, "'" ECHO "' is not one of %s", tok, list);
}

static int get_one_double(const struct where *w, char *value, const drange *r, double *out)
{
    char *tok = NULL;
    int rc = get_tokens(w, value, &tok, 1);
    return rc ? rc : get_double_in(w, "", tok, r, out);
}

static int get_one_u32(const struct where *w, char *value, uint32_t lo, uint32_t hi,
                       const char *text, uint32_t *out)
{
    char *tok = NULL;
    int rc = get_tokens(w, value, &tok, 1);
    return rc ? rc : get_u32(w, tok, lo, hi, text, out);
}

/* Three doubles, each checked against r; written only when all three are good. */
static int get_triple(const struct where *w, char *value, const drange *r, double out[3])
{
    char *tok[3] = {NULL, NULL, NULL};
    double v[3] = {0, 0, 0};
    int rc = get_tokens(w, value, tok, 3);
    for (int i = 0; i < 3 && rc == 0; i++)
        rc = get_double_in(w, "", tok[i], r, &v[i]);
    if (rc == 0)
        memcpy(out, v, sizeof v);
    return rc;
}

/* ---- [volume] ---- */

static int set_volume_file(vl_scene *s, char *value, const struct where *w)
{
    size_t n = strlen(value);
    if (n >= VL_PATH_MAX)
        return fail(w, VL_ERR_RANGE, "path longer than %d bytes", VL_PATH_MAX - 1);
    memset(s->volume.file, 0, sizeof s->volume.file);
    memcpy(s->volume.file, value, n);
    return 0;
}

static int set_volume_dims(vl_scene *s, char *value, const struct where *w)
{
    char *tok[3] = {NULL, NULL, NULL};
    uint32_t d[3] = {0, 0, 0};
    int rc = get_tokens(w, value, tok, 3);
    for (int i = 0; i < 3 && rc == 0; i++)
        rc = get_u32(w, tok[i], 1, VL_MAX_DIM, "in 1..16384", &d[i]);
    if (rc)
        return rc;
    memcpy(s->volume.dims, d, sizeof d);
    s->volume.has_dims = 1;
    return 0;
}

static int set_volume_type(vl_scene *s, char *value, const struct where *w)
{
    /* NRRD spellings have several words ("unsigned short"): rejoin with single spaces. */
    char *tok[4] = {NULL, NULL, NULL, NULL}, joined[64] = "";
    int n = split_ws(value, tok, 4);
    vl_sample_type t = VL_U8;
    for (int i = 0; i < n && i < 4; i++) {
        strncat(joined, i ? " " : "", sizeof joined - strlen(joined) - 1);
        strncat(joined, tok[i], sizeof joined - strlen(joined) - 1);
    }
    if (n > 4 || vl_type_parse(joined, &t) != 0)
        return fail(w, VL_ERR_FORMAT,
                    "'" ECHO "' is not a sample type (uint8 int8 uint16 int16 uint32 int32 "
                    "float32 float64)",
                    joined);
    s->volume.type = t;
    s->volume.has_type = 1;
    return 0;
}

static int set_volume_endian(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"little", "big"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->volume.endian = i ? VL_ENDIAN_BIG : VL_ENDIAN_LITTLE;
    return rc;
}

static int set_volume_spacing(vl_scene *s, char *value, const struct where *w)
{
    int rc = get_triple(w, value, &R_SPACING, s->volume.spacing);
    if (rc == 0)
        s->volume.has_spacing = 1;
    return rc;
}

static int set_volume_byte_skip(vl_scene *s, char *value, const struct where *w)
{
    char *tok = NULL;
    uint64_t v = 0;
    int rc = get_tokens(w, value, &tok, 1);
    if (rc == 0)
        rc = get_uint(w, "", tok, 0, UINT64_MAX, "a non-negative 64-bit integer", &v);
    if (rc == 0)
        s->volume.byte_skip = v;
    return rc;
}

/* ---- [transfer] ---- */

static int set_transfer_unit(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_UNIT_VOX, &s->transfer.unit_vox);
}

/* "VALUE R G B OPACITY"; prefix names the point within a list ("point 3: ") or is "". */
static int parse_point(const struct where *w, char *text, const char *prefix, vl_tf_point *pt)
{
    static const char *const labels[4] = {"R ", "G ", "B ", "opacity "};
    char *tok[5] = {NULL, NULL, NULL, NULL, NULL}, label[48];
    double v[5] = {0, 0, 0, 0, 0};
    int got = split_ws(text, tok, 5);
    if (got != 5)
        return fail(w, VL_ERR_FORMAT, "%sexpected 5 values (VALUE R G B OPACITY), got %d", prefix,
                    got);
    snprintf(label, sizeof label, "%svalue ", prefix);
    int rc = get_double_in(w, label, tok[0], &R_DATA, &v[0]);
    for (int i = 1; i < 5 && rc == 0; i++) {
        snprintf(label, sizeof label, "%s%s", prefix, labels[i - 1]);
        rc = get_double_in(w, label, tok[i], &R_UNIT, &v[i]);
    }
    if (rc)
        return rc;
    pt->value = v[0];
    pt->r = v[1];
    pt->g = v[2];
    pt->b = v[3];
    pt->opacity = v[4];
    return 0;
}

/* Appends pt to tf after the count and order checks. */
static int append_point(vl_scene_transfer *tf, const vl_tf_point *pt, const char *prefix,
                        const struct where *w)
{
    if (tf->n_points >= VL_TF_MAX_POINTS)
        return fail(w, VL_ERR_RANGE, "%smore than %d points", prefix, VL_TF_MAX_POINTS);
    if (tf->n_points > 0 && pt->value < tf->points[tf->n_points - 1].value)
        return fail(w, VL_ERR_FORMAT,
                    "%svalue %.17g is below the previous point's %.17g "
                    "(values must not decrease)",
                    prefix, pt->value, tf->points[tf->n_points - 1].value);
    tf->points[tf->n_points++] = *pt;
    return 0;
}

static int set_transfer_point(vl_scene *s, char *value, const struct where *w)
{
    vl_tf_point pt = {0, 0, 0, 0, 0};
    int rc = parse_point(w, value, "", &pt);
    return rc ? rc : append_point(&s->transfer, &pt, "", w);
}

/* Overrides only: "V R G B A; V R G B A; ..." replaces every point; empty clears them. */
static int set_transfer_points(vl_scene *s, char *value, const struct where *w)
{
    vl_scene_transfer tf;
    char prefix[32];
    char *item = value;
    int index = 1;

    memset(&tf, 0, sizeof tf);
    tf.unit_vox = s->transfer.unit_vox;
    while (*value) {
        char *semi = strchr(item, ';');
        if (semi)
            *semi = '\0';
        snprintf(prefix, sizeof prefix, "point %d: ", index++);
        vl_tf_point pt = {0, 0, 0, 0, 0};
        int rc = parse_point(w, item, prefix, &pt);
        if (rc == 0)
            rc = append_point(&tf, &pt, prefix, w);
        if (rc)
            return rc;
        if (!semi)
            break;
        item = semi + 1;
    }
    s->transfer = tf;
    return 0;
}

/* ---- [camera] ---- */

static int set_camera_projection(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"orthographic", "perspective"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->camera.projection = i ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
    return rc;
}

static int set_camera_azimuth(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_ANGLE, &s->camera.azimuth_deg);
}

static int set_camera_elevation(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_ANGLE, &s->camera.elevation_deg);
}

/* A number in r, or "fit": fit sets *fit and zeroes the number so that the struct a
 * file describes is one struct, whatever was there before. */
static int get_fit_or(const struct where *w, char *value, const drange *r, int *fit, double *out)
{
    char *tok = NULL;
    double v = 0;
    int rc = get_tokens(w, value, &tok, 1);
    if (rc)
        return rc;
    if (strcmp(tok, "fit") == 0) {
        *fit = 1;
        *out = 0;
        return 0;
    }
    rc = get_double_in(w, "", tok, r, &v);
    if (rc == 0) {
        *fit = 0;
        *out = v;
    }
    return rc;
}

static int set_camera_distance(vl_scene *s, char *value, const struct where *w)
{
    return get_fit_or(w, value, &R_DISTANCE, &s->camera.distance_fit, &s->camera.distance);
}

static int set_camera_fov(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_FOV, &s->camera.fov_deg);
}

static int set_camera_pixel_size(vl_scene *s, char *value, const struct where *w)
{
    return get_fit_or(w, value, &R_PIXEL, &s->camera.pixel_size_fit, &s->camera.pixel_size_vox);
}

/* ---- [render] ---- */

static int set_render_width(vl_scene *s, char *value, const struct where *w)
{
    return get_one_u32(w, value, 1, 16384, "in 1..16384 pixels", &s->render.width);
}

static int set_render_height(vl_scene *s, char *value, const struct where *w)
{
    return get_one_u32(w, value, 1, 16384, "in 1..16384 pixels", &s->render.height);
}

static int set_render_step(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_STEP, &s->render.step_vox);
}

static int set_render_interpolation(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"trilinear", "nearest"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->render.interpolation = i ? VL_NEAREST : VL_TRILINEAR;
    return rc;
}

static int set_render_order(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"front-to-back", "back-to-front"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->render.order = i ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
    return rc;
}

static int set_render_termination(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_TERMINATION, &s->render.termination);
}

static int set_render_tile(vl_scene *s, char *value, const struct where *w)
{
    return get_one_u32(w, value, 1, 4096, "in 1..4096 pixels", &s->render.tile);
}

static int set_render_threads(vl_scene *s, char *value, const struct where *w)
{
    return get_one_u32(w, value, 0, 256, "in 0..256", &s->render.threads);
}

static int set_render_format(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"grey8", "rgb888", "rgb565", "xrgb8888"};
    static const vl_format formats[] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    int i = 0, rc = get_enum(w, value, names, 4, &i);
    if (rc == 0)
        s->render.format = formats[i];
    return rc;
}

static int set_render_dither(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"0", "1", "off", "on", "false", "true", "no", "yes"};
    int i = 0, rc = get_enum(w, value, names, 8, &i);
    if (rc == 0)
        s->render.dither = i & 1;
    return rc;
}

static int set_render_algorithm(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"raycast", "shells"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->render.algorithm = i ? VL_SHELLS : VL_RAYCAST;
    return rc;
}

static int set_render_precision(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"fast", "balanced", "high"};
    static const vl_precision presets[] = {VL_PRECISION_FAST, VL_PRECISION_BALANCED,
                                           VL_PRECISION_HIGH};
    int i = 0, rc = get_enum(w, value, names, 3, &i);
    if (rc == 0)
        s->render.precision = presets[i];
    return rc;
}

static int get_switch(const struct where *w, char *value, int *out)
{
    static const char *const names[] = {"0", "1", "off", "on", "false", "true", "no", "yes"};
    int i = 0, rc = get_enum(w, value, names, 8, &i);
    if (rc == 0)
        *out = i & 1;
    return rc;
}

static int set_render_jitter(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->render.jitter);
}

static int set_render_preintegrated(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->render.preintegrated);
}

static int set_render_skip(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->render.skip_empty);
}

static int set_render_simd(vl_scene *s, char *value, const struct where *w)
{
    /* a switch, or avx2: the 8-lane path even where the 16-lane one could run */
    static const char *const names[] = {"0",    "1",  "off", "on",  "false",
                                        "true", "no", "yes", "avx2"};
    int i = 0, rc = get_enum(w, value, names, 9, &i);
    if (rc == 0)
        s->render.simd = i == 8 ? VL_SIMD_AVX2 : i & 1;
    return rc;
}

static int set_render_ray_density(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"auto", "full", "2", "4"};
    static const uint32_t strides[] = {VL_RAYS_AUTO, 1, 2, 4};
    int i = 0, rc = get_enum(w, value, names, 4, &i);
    if (rc == 0)
        s->render.ray_stride = strides[i];
    return rc;
}

static int set_camera_roll(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_ANGLE, &s->camera.roll_deg);
}

static int set_volume_slope(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_SLOPE, &s->volume.slope);
}

static int set_volume_intercept(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_DATA, &s->volume.intercept);
}

static int set_volume_data_files(vl_scene *s, char *value, const struct where *w)
{
    static const char *const names[] = {"beside", "anywhere"};
    int i = 0, rc = get_enum(w, value, names, 2, &i);
    if (rc == 0)
        s->volume.data_anywhere = i;
    return rc;
}

static int set_render_background(vl_scene *s, char *value, const struct where *w)
{
    return get_triple(w, value, &R_UNIT, s->render.background);
}

/* ---- [effects] ---- */

static int set_effects_shading(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->effects.shading);
}

static int set_effects_ambient(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_WEIGHT, &s->effects.ambient);
}

static int set_effects_diffuse(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_WEIGHT, &s->effects.diffuse);
}

static int set_effects_specular(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_WEIGHT, &s->effects.specular);
}

static int set_effects_shininess(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_SHININESS, &s->effects.shininess);
}

static int set_effects_gradient_opacity(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->effects.gradient_opacity);
}

static int set_effects_scattering(vl_scene *s, char *value, const struct where *w)
{
    return get_switch(w, value, &s->effects.scattering);
}

static int set_effects_albedo(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_UNIT, &s->effects.albedo);
}

static int set_effects_anisotropy(vl_scene *s, char *value, const struct where *w)
{
    return get_one_double(w, value, &R_ANISOTROPY, &s->effects.anisotropy);
}

static int set_effects_light_direction(vl_scene *s, char *value, const struct where *w)
{
    double d[3] = {0, 0, 0};
    int rc = get_triple(w, value, &R_DIRECTION, d);
    if (rc)
        return rc;
    /* each component is at most 1e6, so the squares cannot overflow */
    if (!(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) >= VL_EFFECT_DIRECTION_MIN_LEN))
        return fail(w, VL_ERR_RANGE,
                    "%.17g %.17g %.17g is shorter than 1e-6 (a direction needs a non-zero "
                    "vector)",
                    d[0], d[1], d[2]);
    memcpy(s->effects.light_direction, d, sizeof d);
    return 0;
}

static int set_effects_light_color(vl_scene *s, char *value, const struct where *w)
{
    return get_triple(w, value, &R_LIGHT, s->effects.light_color);
}

static int set_effects_gradient_bits(vl_scene *s, char *value, const struct where *w)
{
    return get_one_u32(w, value, VL_EFFECT_GRADIENT_BITS_MIN, VL_EFFECT_GRADIENT_BITS_MAX,
                       "in 2..8 bits", &s->effects.gradient_bits);
}

static int set_effects_light_grid(vl_scene *s, char *value, const struct where *w)
{
    uint32_t g = 0;
    int rc = get_one_u32(w, value, 1, 4, "1, 2 or 4 voxels per cell", &g);
    if (rc == 0 && g == 3)
        return fail(w, VL_ERR_RANGE, "'3' is not 1, 2 or 4 voxels per cell");
    if (rc == 0)
        s->effects.light_grid = g;
    return rc;
}

/* ---- the key table ---- */

typedef int (*key_setter)(vl_scene *s, char *value, const struct where *w);

enum { KEY_REPEATABLE = 1, KEY_OVERRIDE_ONLY = 2, KEY_EMPTY_OK = 4 };

static const struct key_def {
    int section;
    const char *name;
    key_setter set;
    int flags;
} keys[] = {
    {SEC_VOLUME, "file", set_volume_file, 0},
    {SEC_VOLUME, "dims", set_volume_dims, 0},
    {SEC_VOLUME, "type", set_volume_type, 0},
    {SEC_VOLUME, "endian", set_volume_endian, 0},
    {SEC_VOLUME, "spacing", set_volume_spacing, 0},
    {SEC_VOLUME, "byte_skip", set_volume_byte_skip, 0},
    {SEC_VOLUME, "slope", set_volume_slope, 0},
    {SEC_VOLUME, "intercept", set_volume_intercept, 0},
    {SEC_VOLUME, "data_files", set_volume_data_files, 0},
    {SEC_TRANSFER, "unit", set_transfer_unit, 0},
    {SEC_TRANSFER, "point", set_transfer_point, KEY_REPEATABLE},
    {SEC_TRANSFER, "points", set_transfer_points, KEY_OVERRIDE_ONLY | KEY_EMPTY_OK},
    {SEC_CAMERA, "projection", set_camera_projection, 0},
    {SEC_CAMERA, "azimuth", set_camera_azimuth, 0},
    {SEC_CAMERA, "elevation", set_camera_elevation, 0},
    {SEC_CAMERA, "distance", set_camera_distance, 0},
    {SEC_CAMERA, "fov", set_camera_fov, 0},
    {SEC_CAMERA, "pixel_size", set_camera_pixel_size, 0},
    {SEC_CAMERA, "roll", set_camera_roll, 0},
    {SEC_RENDER, "width", set_render_width, 0},
    {SEC_RENDER, "height", set_render_height, 0},
    {SEC_RENDER, "step", set_render_step, 0},
    {SEC_RENDER, "interpolation", set_render_interpolation, 0},
    {SEC_RENDER, "order", set_render_order, 0},
    {SEC_RENDER, "termination", set_render_termination, 0},
    {SEC_RENDER, "tile", set_render_tile, 0},
    {SEC_RENDER, "threads", set_render_threads, 0},
    {SEC_RENDER, "format", set_render_format, 0},
    {SEC_RENDER, "dither", set_render_dither, 0},
    {SEC_RENDER, "background", set_render_background, 0},
    {SEC_RENDER, "algorithm", set_render_algorithm, 0},
    {SEC_RENDER, "precision", set_render_precision, 0},
    {SEC_RENDER, "jitter", set_render_jitter, 0},
    {SEC_RENDER, "preintegrated", set_render_preintegrated, 0},
    {SEC_RENDER, "skip", set_render_skip, 0},
    {SEC_RENDER, "simd", set_render_simd, 0},
    {SEC_EFFECTS, "shading", set_effects_shading, 0},
    {SEC_EFFECTS, "ambient", set_effects_ambient, 0},
    {SEC_EFFECTS, "diffuse", set_effects_diffuse, 0},
    {SEC_EFFECTS, "specular", set_effects_specular, 0},
    {SEC_EFFECTS, "shininess", set_effects_shininess, 0},
    {SEC_EFFECTS, "gradient_opacity", set_effects_gradient_opacity, 0},
    {SEC_EFFECTS, "scattering", set_effects_scattering, 0},
    {SEC_EFFECTS, "albedo", set_effects_albedo, 0},
    {SEC_EFFECTS, "anisotropy", set_effects_anisotropy, 0},
    {SEC_EFFECTS, "light_direction", set_effects_light_direction, 0},
    {SEC_EFFECTS, "light_color", set_effects_light_color, 0},
    {SEC_EFFECTS, "gradient_bits", set_effects_gradient_bits, 0},
    {SEC_EFFECTS, "light_grid", set_effects_light_grid, 0},
    {SEC_RENDER, "ray_density", set_render_ray_density, 0},
};
#define N_KEYS ((int)(sizeof keys / sizeof keys[0]))

static int find_section(const char *name)
{
    for (int i = 0; i < SEC_COUNT; i++)
        if (strcmp(name, section_names[i]) == 0)
            return i;
    return SEC_NONE;
}

/* Index into keys[], or -1. */
static int find_key(int section, const char *name, int override)
{
    for (int i = 0; i < N_KEYS; i++)
        if (keys[i].section == section && strcmp(keys[i].name, name) == 0 &&
            (override || !(keys[i].flags & KEY_OVERRIDE_ONLY)))
            return i;
    return -1;
}

/* The one code path behind files and overrides: look the key up, then set it. w->section
 * is known; w->key is the key as written. seen_line is NULL for overrides. */
static int assign(vl_scene *s, char *value, struct where *w, unsigned *seen_line)
{
    const char *key = w->key;
    int k = find_key(w->section, key, seen_line == NULL);
    if (k < 0) {
        w->key = NULL;
        return fail(w, VL_ERR_FORMAT, "unknown key '" ECHO "'", key);
    }
    if (!*value && !(keys[k].flags & KEY_EMPTY_OK))
        return fail(w, VL_ERR_FORMAT, "missing value");
    if (seen_line && !(keys[k].flags & KEY_REPEATABLE)) {
        if (seen_line[k])
            return fail(w, VL_ERR_FORMAT, "duplicate key (first set on line %u)", seen_line[k]);
        seen_line[k] = w->line;
    }
    return keys[k].set(s, value, w);
}

/* ---- files ---- */

struct parser {
    vl_scene *scene;
    struct where w;
    unsigned seen_line[N_KEYS];
    const vl_ini_section_reader *other; /* the reader of the section in_other names */
    int in_other;
};

static int parse_header(struct parser *p, const vl_ini_item *it)
{
    p->w.section = find_section(it->section);
    p->in_other = 0;
    if (p->w.section != SEC_NONE)
        return 0;
    /* [knobs] belongs to the knob mapping (firmware/knob_map.c, docs/knobs.md): it is
     * handed to the caller's reader, or passed over when there is none */
    if (p->other && strcmp(it->section, p->other->section) == 0) {
        p->in_other = 1;
        return 0;
    }
    if (strcmp(it->section, "knobs") == 0) {
        p->in_other = 2;
        return 0;
    }
    return fail(&p->w, VL_ERR_FORMAT, "unknown section [" ECHO "]", it->section);
}

static int parse_key(struct parser *p, const vl_ini_lexer *lx, const vl_ini_item *it)
{
    if (p->in_other == 1) {
        vl_ini_where w = vl_ini_where_of(lx, it);
        return p->other->key(p->other->ctx, it, &w, p->w.err);
    }
    if (p->in_other)
        return 0;
    if (p->w.section == SEC_NONE)
        return fail(&p->w, VL_ERR_FORMAT, "key '" ECHO "' outside a section", it->key);
    p->w.key = it->key;
    return assign(p->scene, it->value, &p->w, p->seen_line);
}

int vl_scene_parse_with(const char *text, size_t len, const char *name, vl_scene *out,
                        const vl_ini_section_reader *other, vl_err *err)
{
    vl_ini_lexer *lx;
    vl_ini_item it;
    struct parser p;
    vl_scene *s;
    int rc = 0;

    if (!name)
        name = "<scene>";
    if (!out || (!text && len))
        return vl_fail(err, VL_ERR_ARG, "%s: no scene to parse", name);
    /* Parse into a copy so that *out is untouched on error. */
    s = malloc(sizeof *s);
    lx = malloc(sizeof *lx);
    if (!s || !lx) {
        free(s);
        free(lx);
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", name);
    }
    vl_scene_defaults(s);
    memset(&p, 0, sizeof p);
    p.scene = s;
    p.w.name = name;
    p.w.section = SEC_NONE;
    p.w.err = err;
    p.other = other;

    vl_ini_init(lx, text, len, name);
    while (rc == 0 && (rc = vl_ini_next(lx, &it, err)) == 1) {
        p.w.line = it.line;
        p.w.key = NULL;
        rc = it.kind == VL_INI_SECTION ? parse_header(&p, &it) : parse_key(&p, lx, &it);
    }
    if (rc == 0)
        memcpy(out, s, sizeof *s);
    free(lx);
    free(s);
    return rc;
}

int vl_scene_parse(const char *text, size_t len, const char *name, vl_scene *out, vl_err *err)
{
    return vl_scene_parse_with(text, len, name, out, NULL, err);
}

int vl_scene_load(const char *path, vl_scene *out, vl_err *err)
{
    FILE *f;
    char *text = NULL;
    size_t len = 0;
    int rc;

    if (!path || !out)
        return vl_fail(err, VL_ERR_ARG, "no scene file given");
    rc = vl_io_open_regular(path, "scene", &f, NULL, err);
    if (rc < 0)
        return rc;
    text = malloc(SCENE_FILE_MAX + 1);
    if (!text) {
        rc = vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", path);
        goto close_file;
    }
    len = vl_io_fread(text, 1, SCENE_FILE_MAX + 1, f);
    if (ferror(f)) {
        rc = vl_fail(err, VL_ERR_IO, "%s: read error", path);
        goto free_text;
    }
    if (len > SCENE_FILE_MAX) {
        rc = vl_fail(err, VL_ERR_RANGE, "%s: larger than %u bytes, not a scene file", path,
                     SCENE_FILE_MAX);
        goto free_text;
    }
    rc = vl_scene_parse(text, len, path, out, err);
free_text:
    free(text);
close_file:
    fclose(f);
    return rc;
}

/* ---- overrides ---- */

int vl_scene_override(vl_scene *s, const char *assignment, vl_err *err)
{
    char buf[SCENE_LINE_MAX];
    struct where w = {"--set", 0, SEC_NONE, NULL, err};

    if (!s || !assignment)
        return vl_fail(err, VL_ERR_ARG, "--set: nothing to set");
    if (strlen(assignment) >= sizeof buf)
        return fail(&w, VL_ERR_RANGE, "longer than %d bytes", SCENE_LINE_MAX - 1);
    strcpy(buf, assignment);
    char *section, *key, *value;
    int split = vl_ini_split_override(buf, &section, &key, &value, err);
    if (split)
        return split;
    w.section = find_section(section);
    if (w.section == SEC_NONE)
        return fail(&w, VL_ERR_FORMAT, "unknown section [" ECHO "]", section);
    /* Validate into a copy: a failed override leaves the scene as it was. */
    vl_scene *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return fail(&w, VL_ERR_NOMEM, "out of memory");
    memcpy(tmp, s, sizeof *tmp);
    w.key = key;
    int rc = assign(tmp, value, &w, NULL);
    if (rc == 0)
        memcpy(s, tmp, sizeof *s);
    free(tmp);
    return rc;
}

/* ---- writing ---- */

struct writer {
    char *buf;
    size_t len, pos; /* pos counts every byte, also those past len */
};

static void put(struct writer *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(struct writer *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = o->pos < o->len ? vsnprintf(o->buf + o->pos, o->len - o->pos, fmt, ap)
                            : vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n > 0)
        o->pos += (size_t)n;
}

static const char *enum_name(int v, const char *const *names, int n)
{
    return v >= 0 && v < n ? names[v] : "?";
}

/* A path the parser reads back unchanged: no line breaks, no edge spaces, no " #". */
static int path_writable(const char *p)
{
    size_t n = strnlen(p, VL_PATH_MAX);
    if (n == VL_PATH_MAX || (n && (is_space(p[0]) || is_space(p[n - 1]))))
        return 0;
    for (size_t i = 0; i < n; i++)
        if (p[i] == '\n' || (p[i] == '#' && (i == 0 || is_space(p[i - 1]))))
            return 0;
    return 1;
}

static void format_volume(struct writer *o, const vl_scene_volume *v)
{
    static const char *const endians[] = {"little", "big"};
    put(o, "[volume]\n");
    if (v->file[0])
        put(o, "file = %s\n", v->file);
    else
        put(o, "# file: none\n");
    if (v->has_dims)
        put(o, "dims = %" PRIu32 " %" PRIu32 " %" PRIu32 "\n", v->dims[0], v->dims[1], v->dims[2]);
    if (v->has_type)
        put(o, "type = %s\n", vl_type_name(v->type) ? vl_type_name(v->type) : "?");
    put(o, "endian = %s\n", enum_name((int)v->endian, endians, 2));
    if (v->has_spacing)
        put(o, "spacing = %.17g %.17g %.17g\n", v->spacing[0], v->spacing[1], v->spacing[2]);
    put(o, "byte_skip = %" PRIu64 "\n", v->byte_skip);
    put(o, "slope = %.17g\nintercept = %.17g\n", v->slope, v->intercept);
    if (v->data_anywhere)
        put(o, "data_files = anywhere\n");
}

static void format_transfer(struct writer *o, const vl_scene_transfer *t)
{
    put(o, "\n[transfer]\nunit = %.17g\n", t->unit_vox);
    for (int i = 0; i < t->n_points && i < VL_TF_MAX_POINTS; i++) {
        const vl_tf_point *p = &t->points[i];
        put(o, "point = %.17g %.17g %.17g %.17g %.17g\n", p->value, p->r, p->g, p->b, p->opacity);
    }
}

static void format_camera(struct writer *o, const vl_scene_camera *c)
{
    static const char *const projections[] = {"orthographic", "perspective"};
    put(o, "\n[camera]\nprojection = %s\n", enum_name((int)c->projection, projections, 2));
    put(o, "azimuth = %.17g\nelevation = %.17g\n", c->azimuth_deg, c->elevation_deg);
    if (c->distance_fit)
        put(o, "distance = fit\n");
    else
        put(o, "distance = %.17g\n", c->distance);
    put(o, "fov = %.17g\n", c->fov_deg);
    if (c->pixel_size_fit)
        put(o, "pixel_size = fit\n");
    else
        put(o, "pixel_size = %.17g\n", c->pixel_size_vox);
    put(o, "roll = %.17g\n", c->roll_deg);
}

static void format_render(struct writer *o, const vl_scene_render *r)
{
    static const char *const interps[] = {"trilinear", "nearest"};
    static const char *const orders[] = {"front-to-back", "back-to-front"};
    put(o, "\n[render]\nwidth = %" PRIu32 "\nheight = %" PRIu32 "\n", r->width, r->height);
    put(o, "step = %.17g\n", r->step_vox);
    put(o, "interpolation = %s\n", enum_name((int)r->interpolation, interps, 2));
    put(o, "order = %s\n", enum_name((int)r->order, orders, 2));
    put(o, "termination = %.17g\n", r->termination);
    put(o, "tile = %" PRIu32 "\nthreads = %" PRIu32 "\n", r->tile, r->threads);
    put(o, "format = %s\n", vl_format_name(r->format));
    put(o, "dither = %s\n", r->dither ? "on" : "off");
    put(o, "background = %.17g %.17g %.17g\n", r->background[0], r->background[1],
        r->background[2]);
    static const char *const algorithms[] = {"raycast", "shells"};
    static const char *const precisions[] = {"fast", "balanced", "high"};
    put(o, "algorithm = %s\n", enum_name((int)r->algorithm, algorithms, 2));
    put(o, "precision = %s\n", enum_name((int)r->precision, precisions, 3));
    const char *simd = r->simd == VL_SIMD_AVX2 ? "avx2" : r->simd ? "on" : "off";
    put(o, "jitter = %s\npreintegrated = %s\nskip = %s\nsimd = %s\n", r->jitter ? "on" : "off",
        r->preintegrated ? "on" : "off", r->skip_empty ? "on" : "off", simd);
    static const char *const densities[] = {"auto", "full", "2", "", "4"};
    put(o, "ray_density = %s\n", densities[r->ray_stride <= 4 ? r->ray_stride : 0]);
}

static void format_effects(struct writer *o, const vl_scene_effects *e)
{
    put(o, "\n[effects]\nshading = %s\n", e->shading ? "on" : "off");
    put(o, "ambient = %.17g\ndiffuse = %.17g\nspecular = %.17g\nshininess = %.17g\n", e->ambient,
        e->diffuse, e->specular, e->shininess);
    put(o, "gradient_opacity = %s\n", e->gradient_opacity ? "on" : "off");
    put(o, "scattering = %s\nalbedo = %.17g\nanisotropy = %.17g\n", e->scattering ? "on" : "off",
        e->albedo, e->anisotropy);
    put(o, "light_direction = %.17g %.17g %.17g\n", e->light_direction[0], e->light_direction[1],
        e->light_direction[2]);
    put(o, "light_color = %.17g %.17g %.17g\n", e->light_color[0], e->light_color[1],
        e->light_color[2]);
    put(o, "gradient_bits = %" PRIu32 "\nlight_grid = %" PRIu32 "\n", e->gradient_bits,
        e->light_grid);
}

int vl_scene_format(const vl_scene *s, char *buf, size_t len)
{
    struct writer o = {buf, buf ? len : 0, 0};

    if (!s)
        return VL_ERR_ARG;
    if (!path_writable(s->volume.file))
        return VL_ERR_UNSUPPORTED;
    put(&o, "# voxlum scene\n");
    format_volume(&o, &s->volume);
    format_transfer(&o, &s->transfer);
    format_camera(&o, &s->camera);
    format_render(&o, &s->render);
    format_effects(&o, &s->effects);
    if (o.pos > INT32_MAX)
        return VL_ERR_RANGE;
    if (!buf && len == 0)
        return (int)o.pos; /* a size query: the length without the NUL */
    if (o.pos >= o.len)
        return VL_ERR_RANGE;
    return (int)o.pos;
}
