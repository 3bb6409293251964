/* NRRD volumes: attached or detached header, raw or gzip data, one, LIST or numbered data files. */
/*
 * What is read: NRRD0001..NRRD0005; dimension 3, or 2 as one slice (z = 1); the eight sample
 * types in every NRRD spelling (64-bit integers and "block" are refused); encodings raw and
 * gzip/gz and ascii (hex and bzip2 are refused by name); endian, required for multi-byte types;
 * spacings or axis-aligned space directions (the vector length becomes the spacing; a tilted
 * axis is refused); byte skip (-1 for raw: data at the end), line skip; data attached after
 * the blank line, or `data file:` as one file, LIST, or "fmt min max step [subdim]".
 * In RAS, LAS and LPS spaces the space directions (and space origin) are the patient frame
 * that io/orient.c maps to the volume's axes.
 * space, space dimension, space origin, kinds, centers, units, labels and the other
 * descriptive fields, comments and key:=value pairs are read and ignored. Unknown fields
 * and repeated fields are errors: they usually mean the file is not what it seems.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <zlib.h>
#include "vl_error.h"
#include "vl_volume.h"

/* Bounds on the header itself, so a file without newlines cannot make us read it all. */
#define NRRD_LINE_MAX 65536
#define NRRD_HEADER_MAX ((size_t)16 << 20)
/* Growth step for gzip output: memory follows the data actually decompressed. */
#define NRRD_GZIP_GROW ((size_t)1 << 20)
#define NRRD_IO_CHUNK 65536

typedef enum { NRRD_RAW, NRRD_GZIP, NRRD_ASCII } nrrd_encoding;
typedef enum { NRRD_ATTACHED, NRRD_SINGLE, NRRD_LIST, NRRD_PATTERN } nrrd_data_mode;

typedef struct {
    const char *name; /* the header's path as given, for messages */
    vl_err *err;
    int line;              /* header line being read, for messages */
    int allow_files;       /* 0 when reading from memory */
    int data_anywhere;     /* 1: data files may be absolute or outside dir */
    char dir[VL_PATH_MAX]; /* where relative data file names start */
    unsigned seen;         /* one bit per field of nrrd_fields, to catch repeats */
    unsigned dim;          /* 0 until the dimension field */
    int have_type, have_sizes, have_endian, have_encoding;
    vl_sample_type type;
    uint32_t sizes[3];
    double spacing[3];
    vl_endian endian;
    nrrd_encoding encoding;
    unsigned space_dim; /* 0 until space or space dimension */
    double to_lps[3];   /* anatomical spaces: signs taking them to LPS; else 0 */
    int have_directions, have_origin;
    double directions[3][3], origin[3]; /* for io/orient.c */
    long long byte_skip;                /* -1: raw data is at the end of each data file */
    long long line_skip;
    nrrd_data_mode mode;
    char data_file[VL_PATH_MAX]; /* the single file, or the pattern's format */
    long pat_min, pat_max, pat_step;
    unsigned subdim; /* dimensions of the data in each file */
    char **list;
    size_t n_list, list_cap;
} nrrd_header;

/* "name:line: message" and the code, for problems in a header line. */
static int nrrd_fail(nrrd_header *h, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int nrrd_fail(nrrd_header *h, int code, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (h->line > 0)
        return vl_fail(h->err, code, "%s:%d: %s", h->name, h->line, msg);
    return vl_fail(h->err, code, "%s: %s", h->name, msg);
}

/* ---- small parsers ---------------------------------------------------------------- */

static char *nrrd_trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* Next whitespace-separated token of *cursor, NUL-terminated in place; NULL at the end. */
static char *nrrd_token(char **cursor)
{
    char *s = *cursor;
    while (*s == ' ' || *s == '\t')
        s++;
    if (!*s)
        return NULL;
    char *start = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (*s)
        *s++ = '\0';
    *cursor = s;
    return start;
}

static int nrrd_count_tokens(const char *s)
{
    int n = 0;
    while (*s) {
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s)
            n++;
        while (*s && *s != ' ' && *s != '\t')
            s++;
    }
    return n;
}

static int nrrd_parse_ll(const char *tok, long long *out)
{
    char *end;
    errno = 0;
    long long v = strtoll(tok, &end, 10);
    if (end == tok || *end || errno)
        return -1;
    *out = v;
    return 0;
}

/* A size: digits only; saturates instead of overflowing so huge values report as huge. */
static int nrrd_parse_size(nrrd_header *h, const char *tok, uint32_t *out)
{
    const char *p = tok;
    int negative = (*p == '-');
    if (*p == '-' || *p == '+')
        p++;
    if (!*p)
        return nrrd_fail(h, VL_ERR_FORMAT, "sizes: '%.64s' is not a number", tok);
    uint64_t v = 0;
    for (; *p; p++) {
        if (!isdigit((unsigned char)*p))
            return nrrd_fail(h, VL_ERR_FORMAT, "sizes: '%.64s' is not a number", tok);
        v = v * 10 + (uint64_t)(*p - '0');
        if (v > VL_MAX_DIM)
            v = (uint64_t)VL_MAX_DIM + 1;
    }
    if (negative || v == 0)
        return nrrd_fail(h, VL_ERR_FORMAT, "sizes: %s is not a valid size", tok);
    if (v > VL_MAX_DIM)
        return nrrd_fail(h, VL_ERR_RANGE, "sizes: %s exceeds the largest size voxlum accepts (%u)",
                         tok, VL_MAX_DIM);
    *out = (uint32_t)v;
    return VL_OK;
}

/* Teem writes and reads enum values (type, encoding, endian) without regard to case. */
static void nrrd_lower(char *s)
{
    for (; *s; s++)
        *s = (char)tolower((unsigned char)*s);
}

/* ---- fields ----------------------------------------------------------------------- */

static int f_type(nrrd_header *h, char *value)
{
    static const char *const wide[] = {
        "long long", "longlong", "long long int",      "signed long long", "signed long long int",
        "int64",     "int64_t",  "unsigned long long", "ulonglong",        "unsigned long long int",
        "uint64",    "uint64_t"};
    nrrd_lower(value);
    if (vl_type_parse(value, &h->type) == 0) {
        h->have_type = 1;
        return VL_OK;
    }
    for (size_t i = 0; i < sizeof wide / sizeof wide[0]; i++)
        if (!strcmp(value, wide[i]))
            return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                             "type: 64-bit integer type '%.64s' is not "
                             "supported",
                             value);
    if (!strcmp(value, "block"))
        return nrrd_fail(h, VL_ERR_UNSUPPORTED, "type: 'block' is not supported");
    static const char *const names[] = {
        "uchar",    "unsigned char", "signed char",  "char",   "ushort",   "unsigned short",
        "short",    "uint",          "unsigned int", "int",    "float",    "double",
        "uint8",    "int8",          "uint16",       "int16",  "uint32",   "int32",
        "float32",  "float64",       "uint8_t",      "int8_t", "uint16_t", "int16_t",
        "uint32_t", "int32_t"};
    const char *near = vl_hint_nearest(value, names, sizeof names / sizeof names[0]);
    if (near)
        return nrrd_fail(h, VL_ERR_FORMAT, "type: unknown type '%.64s' (did you mean '%s'?)", value,
                         near);
    return nrrd_fail(h, VL_ERR_FORMAT,
                     "type: unknown type '%.64s' (uchar, char, ushort, short, uint, int, float "
                     "or double)",
                     value);
}

static int f_dimension(nrrd_header *h, char *value)
{
    long long d;
    if (nrrd_parse_ll(value, &d) != 0 || d < 1)
        return nrrd_fail(h, VL_ERR_FORMAT, "dimension: '%.64s' is not a positive integer", value);
    if (d != 2 && d != 3)
        return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                         "dimension: %lld is not supported (voxlum reads 3D volumes and 2D slices)",
                         d);
    h->dim = (unsigned)d;
    return VL_OK;
}

static int f_sizes(nrrd_header *h, char *value)
{
    int n = nrrd_count_tokens(value);
    if (n != (int)h->dim)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "sizes: expected %u values, found %d (one size per axis: with "
                         "dimension: %u, sizes needs %u numbers; or dimension: %d if the data "
                         "have %d axes)",
                         h->dim, n, h->dim, h->dim, n, n);
    for (unsigned a = 0; a < h->dim; a++) {
        int rc = nrrd_parse_size(h, nrrd_token(&value), &h->sizes[a]);
        if (rc < 0)
            return rc;
    }
    uint64_t voxels = (uint64_t)h->sizes[0] * h->sizes[1] * h->sizes[2];
    if (voxels > VL_MAX_VOXELS)
        return nrrd_fail(h, VL_ERR_RANGE, "sizes: %llu voxels, more than the %llu voxlum accepts",
                         (unsigned long long)voxels, (unsigned long long)VL_MAX_VOXELS);
    h->have_sizes = 1;
    return VL_OK;
}

/* Spacing magnitudes: a negative spacing only says which way the axis points. */
static int f_spacings(nrrd_header *h, char *value)
{
    if (h->seen & (1u << 3))
        return nrrd_fail(h, VL_ERR_FORMAT, "spacings: cannot be combined with space directions");
    int n = nrrd_count_tokens(value);
    if (n != (int)h->dim)
        return nrrd_fail(h, VL_ERR_FORMAT, "spacings: expected %u values, found %d", h->dim, n);
    for (unsigned a = 0; a < h->dim; a++) {
        char *tok = nrrd_token(&value), *end;
        double s = strtod(tok, &end);
        if (end == tok || *end)
            return nrrd_fail(h, VL_ERR_FORMAT, "spacings: '%.64s' is not a number", tok);
        if (!isfinite(s) || s == 0)
            return nrrd_fail(h, VL_ERR_FORMAT,
                             "spacings: %s on axis %u is not a usable spacing (voxlum needs a "
                             "finite, non-zero spacing on every axis)",
                             tok, a);
        h->spacing[a] = fabs(s);
    }
    return VL_OK;
}

/* One "(c0,c1,...)" vector of space_dim components; *p moves past it. */
static int nrrd_parse_vector(nrrd_header *h, char **p, unsigned axis, double *v)
{
    char *s = *p;
    while (*s == ' ' || *s == '\t')
        s++;
    if (!strncmp(s, "none", 4))
        return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                         "space directions: axis %u is 'none'; voxlum "
                         "needs every axis to be spatial",
                         axis);
    if (*s++ != '(')
        return nrrd_fail(h, VL_ERR_FORMAT, "space directions: axis %u: expected '('", axis);
    for (unsigned c = 0; c < h->space_dim; c++) {
        char *end;
        v[c] = strtod(s, &end);
        if (end == s || !isfinite(v[c]))
            return nrrd_fail(h, VL_ERR_FORMAT,
                             "space directions: axis %u: component %u is not "
                             "a finite number",
                             axis, c);
        s = end;
        while (*s == ' ' || *s == '\t')
            s++;
        char want = c + 1 < h->space_dim ? ',' : ')';
        if (*s++ != want)
            return nrrd_fail(h, VL_ERR_FORMAT,
                             "space directions: axis %u: expected %u "
                             "components in (...)",
                             axis, h->space_dim);
    }
    *p = s;
    return VL_OK;
}

/* The renderer works on an axis-aligned grid, so only the vector's length survives. */
static int nrrd_direction_spacing(nrrd_header *h, unsigned axis, const double *v, double *out)
{
    double len2 = 0;
    unsigned main_c = 0;
    for (unsigned c = 0; c < h->space_dim; c++) {
        len2 += v[c] * v[c];
        if (fabs(v[c]) > fabs(v[main_c]))
            main_c = c;
    }
    double len = sqrt(len2);
    if (!(len > 0) || !isfinite(len))
        return nrrd_fail(h, VL_ERR_FORMAT, "space directions: axis %u has zero length", axis);
    /* Off-axis parts below 1e-6 of the length are rounding from conversions, not a tilt. */
    int off_axis = 0;
    for (unsigned c = 0; c < h->space_dim; c++)
        if (c != main_c && fabs(v[c]) > 1e-6 * len)
            off_axis = 1;
    if (off_axis)
        return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                         "space directions: axis %u is not axis-aligned; "
                         "voxlum reads axis-aligned volumes only (resample first)",
                         axis);
    *out = len;
    return VL_OK;
}

static int f_space_directions(nrrd_header *h, char *value)
{
    if (!h->space_dim)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "space directions needs a space or space dimension line before it "
                         "(add 'space dimension: %u' above this line, as Teem requires)",
                         h->dim ? h->dim : 3);
    if (h->seen & (1u << 2))
        return nrrd_fail(h, VL_ERR_FORMAT, "space directions: cannot be combined with spacings");
    char *p = value;
    for (unsigned a = 0; a < h->dim; a++) {
        double v[8];
        int rc = nrrd_parse_vector(h, &p, a, v);
        if (rc < 0)
            return rc;
        rc = nrrd_direction_spacing(h, a, v, &h->spacing[a]);
        if (rc < 0)
            return rc;
        for (unsigned c = 0; c < 3 && a < 3; c++)
            h->directions[a][c] = c < h->space_dim ? v[c] : 0;
    }
    h->have_directions = 1;
    if (*nrrd_trim(p))
        return nrrd_fail(h, VL_ERR_FORMAT, "space directions: expected %u vectors", h->dim);
    return VL_OK;
}

static int f_space(nrrd_header *h, char *value)
{
    static const char *const names[] = {"right-anterior-superior",
                                        "RAS",
                                        "left-anterior-superior",
                                        "LAS",
                                        "left-posterior-superior",
                                        "LPS",
                                        "scanner-xyz",
                                        "3D-right-handed",
                                        "3D-left-handed",
                                        "right-anterior-superior-time",
                                        "RAST",
                                        "left-anterior-superior-time",
                                        "LAST",
                                        "left-posterior-superior-time",
                                        "LPST",
                                        "scanner-xyz-time",
                                        "3D-right-handed-time",
                                        "3D-left-handed-time"};
    if (h->space_dim)
        return nrrd_fail(h, VL_ERR_FORMAT, "space: cannot be combined with space dimension");
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (!strcasecmp(value, names[i])) {
            h->space_dim = strstr(names[i], "time") || names[i][3] == 'T' ? 4 : 3;
            /* RAS, LAS, LPS and their -time forms: the patient frame io/orient.c maps */
            if (i < 6 || (i >= 9 && i < 15)) {
                const char *code = i < 6 ? names[i | 1] : names[9 + ((i - 9) | 1)];
                h->to_lps[0] = code[0] == 'L' ? 1 : -1;
                h->to_lps[1] = code[1] == 'P' ? 1 : -1;
                h->to_lps[2] = 1;
            }
            return VL_OK;
        }
    return nrrd_fail(h, VL_ERR_FORMAT, "space: unknown space '%.64s'", value);
}

static int f_space_origin(nrrd_header *h, char *value)
{
    int end = 0;
    double *o = h->origin;
    if (h->space_dim == 3 &&
        sscanf(value, " ( %lf , %lf , %lf ) %n", &o[0], &o[1], &o[2], &end) == 3 &&
        value[end] == '\0' && isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2]))
        h->have_origin = 1;
    return VL_OK; /* descriptive only: a form voxlum does not use is ignored, as before */
}

static int f_space_dimension(nrrd_header *h, char *value)
{
    long long d;
    if (h->space_dim)
        return nrrd_fail(h, VL_ERR_FORMAT, "space dimension: cannot be combined with space");
    if (nrrd_parse_ll(value, &d) != 0 || d < 1 || d > 8)
        return nrrd_fail(h, VL_ERR_FORMAT, "space dimension: '%.64s' is not in 1..8", value);
    h->space_dim = (unsigned)d;
    return VL_OK;
}

static int f_endian(nrrd_header *h, char *value)
{
    nrrd_lower(value);
    if (!strcmp(value, "little"))
        h->endian = VL_ENDIAN_LITTLE;
    else if (!strcmp(value, "big"))
        h->endian = VL_ENDIAN_BIG;
    else
        return nrrd_fail(h, VL_ERR_FORMAT, "endian: '%.64s' is neither little nor big", value);
    h->have_endian = 1;
    return VL_OK;
}

static int f_encoding(nrrd_header *h, char *value)
{
    static const char *const known[] = {"hex", "bzip2", "bz2"};
    nrrd_lower(value);
    if (!strcmp(value, "raw")) {
        h->encoding = NRRD_RAW;
    } else if (!strcmp(value, "gzip") || !strcmp(value, "gz")) {
        h->encoding = NRRD_GZIP;
    } else if (!strcmp(value, "ascii") || !strcmp(value, "text") || !strcmp(value, "txt")) {
        h->encoding = NRRD_ASCII;
    } else {
        for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
            if (!strcmp(value, known[i]))
                return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                                 "encoding: unsupported encoding '%.64s' "
                                 "(voxlum reads raw, gzip and ascii; convert with unu save -e raw)",
                                 value);
        static const char *const names[] = {"raw", "gzip", "gz", "ascii", "text", "txt"};
        static const char *const deflate[] = {"zlib", "zip", "deflate", "compressed", "gzipped"};
        const char *near = vl_hint_nearest(value, names, sizeof names / sizeof names[0]);
        for (size_t i = 0; !near && i < sizeof deflate / sizeof deflate[0]; i++)
            if (!strcmp(value, deflate[i]))
                near = "gzip";
        if (near)
            return nrrd_fail(h, VL_ERR_FORMAT,
                             "encoding: unknown encoding '%.64s' (did you mean '%s'?)", value,
                             near);
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "encoding: unknown encoding '%.64s' (voxlum reads raw, gzip and ascii)",
                         value);
    }
    h->have_encoding = 1;
    return VL_OK;
}

static int f_byte_skip(nrrd_header *h, char *value)
{
    if (nrrd_parse_ll(value, &h->byte_skip) != 0 || h->byte_skip < -1)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "byte skip: '%.64s' is not -1 or a byte count (the bytes to skip before "
                         "the data, or -1 for raw data at the end of the file)",
                         value);
    return VL_OK;
}

static int f_line_skip(nrrd_header *h, char *value)
{
    if (nrrd_parse_ll(value, &h->line_skip) != 0 || h->line_skip < 0)
        return nrrd_fail(h, VL_ERR_FORMAT, "line skip: '%.64s' is not a line count", value);
    return VL_OK;
}

static int nrrd_parse_subdim(nrrd_header *h, const char *tok)
{
    long long d;
    if (!tok) {
        h->subdim = h->dim - 1;
        return VL_OK;
    }
    if (nrrd_parse_ll(tok, &d) != 0 || d < 1 || d > (long long)h->dim)
        return nrrd_fail(h, VL_ERR_FORMAT, "data file: subdimension '%.64s' is not in 1..%u", tok,
                         h->dim);
    h->subdim = (unsigned)d;
    return VL_OK;
}

static int nrrd_parse_pattern(nrrd_header *h, char *value)
{
    char *fmt = nrrd_token(&value);
    long long v[3];
    for (int i = 0; i < 3; i++)
        if (nrrd_parse_ll(nrrd_token(&value), &v[i]) != 0 || v[i] < INT_MIN || v[i] > INT_MAX)
            return nrrd_fail(h, VL_ERR_FORMAT, "data file: expected 'format min max step'");
    if (vl_int_pattern_count(fmt) != 1) /* it goes to snprintf */
        return nrrd_fail(h, VL_ERR_FORMAT, "data file: format '%.64s' must hold one %%d", fmt);
    if (v[2] == 0 || (v[1] - v[0]) / v[2] < 0)
        return nrrd_fail(h, VL_ERR_FORMAT, "data file: step %lld does not lead from %lld to %lld",
                         v[2], v[0], v[1]);
    snprintf(h->data_file, sizeof h->data_file, "%s", fmt);
    h->pat_min = (long)v[0];
    h->pat_max = (long)v[1];
    h->pat_step = (long)v[2];
    h->mode = NRRD_PATTERN;
    return nrrd_parse_subdim(h, nrrd_token(&value));
}

/* Whether "fmt min max step [subdim]" rather than a file name that may contain spaces. */
static int nrrd_looks_like_pattern(const char *value)
{
    int n = nrrd_count_tokens(value);
    return (n == 4 || n == 5) && strchr(value, '%');
}

static int f_data_file(nrrd_header *h, char *value)
{
    if (!h->allow_files)
        return nrrd_fail(h, VL_ERR_UNSUPPORTED, "data file: not allowed when reading from memory");
    if (!h->dim)
        return nrrd_fail(h, VL_ERR_FORMAT, "data file: must come after dimension");
    if (!strncmp(value, "LIST", 4) && (value[4] == '\0' || value[4] == ' ')) {
        char *rest = value + 4;
        h->mode = NRRD_LIST;
        return nrrd_parse_subdim(h, nrrd_token(&rest));
    }
    if (nrrd_looks_like_pattern(value))
        return nrrd_parse_pattern(h, value);
    if (strlen(value) >= sizeof h->data_file)
        return nrrd_fail(h, VL_ERR_RANGE, "data file: name too long");
    strcpy(h->data_file, value);
    h->mode = NRRD_SINGLE;
    h->subdim = h->dim;
    return VL_OK;
}

static int f_ignored(nrrd_header *h, char *value)
{
    (void)h;
    (void)value;
    return VL_OK;
}

/* kinds, centers, thicknesses, axis mins and maxs: not used, but one value per axis as for
 * sizes (their values are single words); a wrong count means the header describes other
 * data than it says. */
static int nrrd_check_count(nrrd_header *h, const char *field, const char *example, char *value)
{
    int n = nrrd_count_tokens(value);
    if (n == (int)h->dim)
        return VL_OK;
    return nrrd_fail(h, VL_ERR_FORMAT,
                     "%s: expected %u values, found %d (one per axis, e.g. '%s:%s%s%s', or "
                     "remove the line: voxlum does not use it)",
                     field, h->dim, n, field, example, example, h->dim == 3 ? example : "");
}

static int f_kinds(nrrd_header *h, char *value)
{
    return nrrd_check_count(h, "kinds", " domain", value);
}

static int f_centers(nrrd_header *h, char *value)
{
    return nrrd_check_count(h, "centers", " cell", value);
}

static int f_thicknesses(nrrd_header *h, char *value)
{
    return nrrd_check_count(h, "thicknesses", " nan", value);
}

static int f_axis_mins(nrrd_header *h, char *value)
{
    return nrrd_check_count(h, "axis mins", " 0", value);
}

static int f_axis_maxs(nrrd_header *h, char *value)
{
    return nrrd_check_count(h, "axis maxs", " 1", value);
}

typedef int (*nrrd_field_fn)(nrrd_header *h, char *value);

/* Index order matters for the `seen` bits tested in f_spacings/f_space_directions. */
static const struct {
    const char *name;
    nrrd_field_fn fn;
    int per_axis; /* needs the dimension first */
} nrrd_fields[] = {
    {"type", f_type, 0},
    {"dimension", f_dimension, 0},
    {"spacings", f_spacings, 1},
    {"space directions", f_space_directions, 1},
    {"sizes", f_sizes, 1},
    {"space", f_space, 0},
    {"space dimension", f_space_dimension, 0},
    {"endian", f_endian, 0},
    {"encoding", f_encoding, 0},
    {"byte skip", f_byte_skip, 0},
    {"line skip", f_line_skip, 0},
    {"data file", f_data_file, 0},
    {"space origin", f_space_origin, 0},
    {"kinds", f_kinds, 1},
    {"centers", f_centers, 1},
    {"units", f_ignored, 1},
    {"labels", f_ignored, 1},
    {"thicknesses", f_thicknesses, 1},
    {"axis mins", f_axis_mins, 1},
    {"axis maxs", f_axis_maxs, 1},
    {"space units", f_ignored, 0},
    {"measurement frame", f_ignored, 0},
    {"content", f_ignored, 0},
    {"sample units", f_ignored, 0},
    {"old min", f_ignored, 0},
    {"old max", f_ignored, 0},
    {"min", f_ignored, 0},
    {"max", f_ignored, 0},
    {"number", f_ignored, 0},
    {"block size", f_ignored, 0},
};

/* Older NRRD versions also spell some fields without the space. */
static const char *nrrd_canonical(const char *field)
{
    static const char *const alias[][2] = {
        {"byteskip", "byte skip"},  {"lineskip", "line skip"}, {"datafile", "data file"},
        {"centerings", "centers"},  {"axismins", "axis mins"}, {"axismaxs", "axis maxs"},
        {"oldmin", "old min"},      {"oldmax", "old max"},     {"sampleunits", "sample units"},
        {"blocksize", "block size"}};
    for (size_t i = 0; i < sizeof alias / sizeof alias[0]; i++)
        if (!strcmp(field, alias[i][0]))
            return alias[i][1];
    return field;
}

static int nrrd_field(nrrd_header *h, char *field, char *value)
{
    const char *name = nrrd_canonical(field);
    for (size_t i = 0; i < sizeof nrrd_fields / sizeof nrrd_fields[0]; i++) {
        if (strcmp(name, nrrd_fields[i].name) != 0)
            continue;
        if (h->seen & (1u << i))
            return nrrd_fail(h, VL_ERR_FORMAT, "%s: given twice", name);
        if (nrrd_fields[i].per_axis && !h->dim)
            return nrrd_fail(h, VL_ERR_FORMAT, "%s: must come after dimension", name);
        int rc = nrrd_fields[i].fn(h, value);
        h->seen |= 1u << i;
        return rc;
    }
    return nrrd_fail(h, VL_ERR_FORMAT, "unknown field '%.64s'", field);
}

/* ---- header lines ----------------------------------------------------------------- */

/* One line without its newline into buf; 1 if a line was read, 0 at the end of the file. */
static int nrrd_read_line(nrrd_header *h, FILE *f, char *buf, size_t *header_bytes)
{
    size_t n = 0;
    int c;
    while ((c = getc(f)) != EOF && c != '\n') {
        if (c == '\0')
            return nrrd_fail(h, VL_ERR_FORMAT, "NUL byte in the header");
        if (n + 1 >= NRRD_LINE_MAX)
            return nrrd_fail(h, VL_ERR_FORMAT, "header line longer than %d bytes", NRRD_LINE_MAX);
        buf[n++] = (char)c;
    }
    if (ferror(f))
        return nrrd_fail(h, VL_ERR_IO, "read failed");
    *header_bytes += n + 1;
    if (*header_bytes > NRRD_HEADER_MAX)
        return nrrd_fail(h, VL_ERR_FORMAT, "header longer than %zu bytes", NRRD_HEADER_MAX);
    if (n > 0 && buf[n - 1] == '\r')
        n--;
    buf[n] = '\0';
    return c != EOF || n > 0;
}

static int nrrd_check_magic(nrrd_header *h, const char *line)
{
    if (strncmp(line, "NRRD", 4) != 0)
        return nrrd_fail(h, VL_ERR_FORMAT, "not a NRRD file (no NRRD000x magic)");
    if (strlen(line) != 8 || strncmp(line + 4, "000", 3) != 0 || line[7] < '1' || line[7] > '5')
        return nrrd_fail(h, VL_ERR_UNSUPPORTED,
                         "unsupported NRRD version '%.16s' (voxlum "
                         "reads NRRD0001 to NRRD0005)",
                         line);
    return VL_OK;
}

static int nrrd_list_add(nrrd_header *h, const char *name)
{
    if (h->n_list >= VL_MAX_VOXELS / 2 || h->n_list >= (size_t)VL_MAX_DIM * VL_MAX_DIM)
        return nrrd_fail(h, VL_ERR_RANGE, "data file: LIST is too long");
    if (h->n_list == h->list_cap) {
        size_t cap = h->list_cap ? 2 * h->list_cap : 64;
        char **grown = realloc(h->list, cap * sizeof *grown);
        if (!grown)
            return nrrd_fail(h, VL_ERR_NOMEM, "out of memory");
        h->list = grown;
        h->list_cap = cap;
    }
    h->list[h->n_list] = strdup(name);
    if (!h->list[h->n_list])
        return nrrd_fail(h, VL_ERR_NOMEM, "out of memory");
    h->n_list++;
    return VL_OK;
}

static int nrrd_header_line(nrrd_header *h, char *line)
{
    if (line[0] == '#')
        return VL_OK;
    char *field_end = strstr(line, ": ");
    char *kv = strstr(line, ":=");
    if (kv && (!field_end || kv < field_end))
        return VL_OK; /* key/value pairs carry nothing the renderer uses */
    if (!field_end) {
        size_t n = strlen(line);
        if (n > 0 && line[n - 1] == ':')
            return nrrd_fail(h, VL_ERR_FORMAT, "%.*s: no value", n - 1 < 64 ? (int)(n - 1) : 64,
                             line);
        return nrrd_fail(h, VL_ERR_FORMAT, "expected 'field: value', found '%.40s'", line);
    }
    *field_end = '\0';
    return nrrd_field(h, line, nrrd_trim(field_end + 2));
}

/* Reads the header up to the blank line (or the end of a detached header); for LIST,
 * the lines after `data file: LIST` are file names. */
static int nrrd_read_header(nrrd_header *h, FILE *f)
{
    size_t header_bytes = 0;
    int rc;
    char *line = malloc(NRRD_LINE_MAX);
    if (!line)
        return nrrd_fail(h, VL_ERR_NOMEM, "out of memory");
    h->line = 1;
    rc = nrrd_read_line(h, f, line, &header_bytes);
    if (rc <= 0) {
        rc = rc < 0 ? rc : nrrd_fail(h, VL_ERR_FORMAT, "empty file, not a NRRD file");
        goto free_line;
    }
    rc = nrrd_check_magic(h, line);
    while (rc >= 0) {
        h->line++;
        rc = nrrd_read_line(h, f, line, &header_bytes);
        if (rc <= 0 || line[0] == '\0')
            break;
        if (h->mode == NRRD_LIST)
            rc = nrrd_list_add(h, nrrd_trim(line));
        else
            rc = nrrd_header_line(h, line);
    }
free_line:
    free(line);
    return rc < 0 ? rc : VL_OK;
}

/* ---- header checks ---------------------------------------------------------------- */

static int nrrd_check_required(nrrd_header *h)
{
    h->line = 0;
    const char *missing = !h->have_type       ? "type"
                          : !h->dim           ? "dimension"
                          : !h->have_sizes    ? "sizes"
                          : !h->have_encoding ? "encoding"
                                              : NULL;
    if (missing)
        return nrrd_fail(h, VL_ERR_FORMAT, "missing required field '%s'", missing);
    if (vl_type_size(h->type) > 1 && !h->have_endian && h->encoding != NRRD_ASCII)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "missing field 'endian' (required for %zu-byte type %s: add "
                         "'endian: little', what x86 and ARM machines write, or 'endian: big')",
                         vl_type_size(h->type), vl_type_name(h->type));
    if (h->byte_skip == -1 && h->encoding != NRRD_RAW)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "byte skip: -1 is only valid with raw encoding (%s: give that "
                         "count, or remove the line)",
                         h->encoding == NRRD_GZIP
                             ? "with gzip data, byte skip counts bytes of the decompressed data"
                             : "with ascii data, byte skip counts bytes before the text");
    return VL_OK;
}

static long nrrd_pattern_count(const nrrd_header *h)
{
    return (h->pat_max - h->pat_min) / h->pat_step + 1;
}

/* The number of data files must match the subdimension: one file per block of subdim axes,
 * or (subdim == dim) a whole number of slabs along the slowest axis per file. */
static int nrrd_check_files(nrrd_header *h, size_t *n_files)
{
    uint64_t want = 1;
    *n_files = 1;
    if (h->mode != NRRD_LIST && h->mode != NRRD_PATTERN)
        return VL_OK;
    size_t n = h->mode == NRRD_LIST ? h->n_list : (size_t)nrrd_pattern_count(h);
    for (unsigned a = h->subdim; a < h->dim; a++)
        want *= h->sizes[a];
    int ok = h->subdim < h->dim ? n == want : n > 0 && h->sizes[h->dim - 1] % n == 0;
    if (!ok)
        return nrrd_fail(h, VL_ERR_FORMAT,
                         "data file: %zu files, but sizes and subdimension %u "
                         "need %llu",
                         n, h->subdim, (unsigned long long)want);
    *n_files = n;
    return VL_OK;
}

/* ---- data ------------------------------------------------------------------------- */

/* Where data goes: grows as data arrives, never past `total`. */
typedef struct {
    uint8_t *buf;
    size_t len, cap, total;
} nrrd_sink;

static int nrrd_sink_reserve(nrrd_sink *s, size_t more)
{
    if (s->cap - s->len >= more)
        return VL_OK;
    size_t cap = s->cap * 2 > s->len + more ? s->cap * 2 : s->len + more;
    if (cap > s->total)
        cap = s->total;
    uint8_t *grown = realloc(s->buf, cap);
    if (!grown)
        return VL_ERR_NOMEM;
    s->buf = grown;
    s->cap = cap;
    return VL_OK;
}

typedef struct {
    FILE *f;
    const char *name; /* for messages */
    uint64_t size;    /* bytes in the file or buffer */
} nrrd_source;

static int nrrd_skip_lines(nrrd_header *h, const nrrd_source *src)
{
    for (long long i = 0; i < h->line_skip; i++) {
        int c;
        while ((c = getc(src->f)) != EOF && c != '\n')
            ;
        if (c == EOF)
            return vl_fail(h->err, VL_ERR_FORMAT,
                           "%s: truncated: line skip %lld but the data "
                           "has only %lld lines",
                           src->name, h->line_skip, i);
    }
    return VL_OK;
}

/* Which header line a raw data size that does not match most likely gets wrong; `want`
 * is this file's share of the volume (one of several data files holds a block of it). */
static void nrrd_size_hint(const nrrd_header *h, uint64_t found, size_t want, char *out, size_t cap)
{
    static const vl_hint_words words = {
        {"uchar or char", "short or ushort", "float or int", "double"},
        "type",
        "sizes",
        "byte skip"};
    size_t ts = vl_type_size(h->type);
    uint64_t voxels = want / ts, plane = (uint64_t)h->sizes[0] * h->sizes[1];
    uint32_t dims[3] = {h->sizes[0], h->sizes[1], 1};
    if (h->dim == 3 && voxels % plane == 0)
        dims[2] = (uint32_t)(voxels / plane);
    else if (voxels != plane)
        dims[0] = (uint32_t)voxels, dims[1] = 1;
    vl_hint_data_size(out, cap, found, dims, ts, &words);
}

static int nrrd_read_raw(nrrd_header *h, const nrrd_source *src, size_t want, nrrd_sink *s)
{
    char hint[200];
    off_t pos = ftello(src->f);
    if (pos < 0 || (uint64_t)pos > src->size)
        return vl_fail(h->err, VL_ERR_IO, "%s: cannot tell the read position", src->name);
    uint64_t avail = src->size - (uint64_t)pos;
    uint64_t skip = h->byte_skip >= 0 ? (uint64_t)h->byte_skip : avail >= want ? avail - want : 0;
    if (skip > avail)
        return vl_fail(h->err, VL_ERR_FORMAT,
                       "%s: truncated: byte skip %llu is past the end of "
                       "the data",
                       src->name, (unsigned long long)skip);
    if (avail - skip != want)
        nrrd_size_hint(h, avail - skip, want, hint, sizeof hint);
    if (avail - skip < want && h->byte_skip == -1)
        return vl_fail(h->err, VL_ERR_FORMAT,
                       "%s: truncated: byte skip -1 takes the last %zu bytes as the data, but "
                       "the file holds only %llu%s",
                       src->name, want, (unsigned long long)avail, hint);
    if (avail - skip < want)
        return vl_fail(h->err, VL_ERR_FORMAT,
                       "%s: truncated: expected %zu bytes of data, found %llu%s", src->name, want,
                       (unsigned long long)(avail - skip), hint);
    if (avail - skip > want)
        return vl_fail(h->err, VL_ERR_FORMAT, "%s: expected %zu bytes of data, found %llu%s",
                       src->name, want, (unsigned long long)(avail - skip), hint);
    if (fseeko(src->f, pos + (off_t)skip, SEEK_SET) != 0)
        return vl_fail(h->err, VL_ERR_IO, "%s: cannot seek: %s", src->name, strerror(errno));
    if (nrrd_sink_reserve(s, want) < 0)
        return vl_fail(h->err, VL_ERR_NOMEM, "%s: out of memory for %zu bytes", src->name, want);
    if (vl_io_fread(s->buf + s->len, 1, want, src->f) != want)
        return vl_fail(h->err, VL_ERR_IO, "%s: read failed", src->name);
    s->len += want;
    return VL_OK;
}

/* Decompression state for one gzip stream: skip bytes go to scratch, then `want` bytes to
 * the sink, and anything after that is an error. Output never exceeds what the header
 * implies, so a small file cannot make us allocate more than its sizes say. */
typedef struct {
    z_stream zs;
    uint8_t in[NRRD_IO_CHUNK];
    uint8_t scratch[4096];
    int in_eof;
    uint64_t skip;
    size_t want, got;
} nrrd_gunzip;

static int nrrd_gz_fill(nrrd_gunzip *g, const nrrd_source *src, vl_err *err)
{
    if (g->zs.avail_in > 0 || g->in_eof)
        return VL_OK;
    size_t n = vl_io_fread(g->in, 1, sizeof g->in, src->f);
    if (n == 0 && ferror(src->f))
        return vl_fail(err, VL_ERR_IO, "%s: read failed", src->name);
    g->in_eof = (n == 0);
    g->zs.next_in = g->in;
    g->zs.avail_in = (uInt)n;
    return VL_OK;
}

/* One inflate call into wherever the next bytes belong; zlib's result goes to *zrc. */
static int nrrd_gz_step(nrrd_gunzip *g, nrrd_sink *s, const nrrd_source *src, vl_err *err, int *zrc)
{
    uint8_t *dst = g->scratch;
    size_t room = sizeof g->scratch;
    int into_sink = 0;
    if (g->skip > 0) {
        room = g->skip < room ? (size_t)g->skip : room;
    } else if (g->got < g->want) {
        size_t step = g->want - g->got < NRRD_GZIP_GROW ? g->want - g->got : NRRD_GZIP_GROW;
        if (nrrd_sink_reserve(s, step) < 0)
            return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", src->name);
        dst = s->buf + s->len;
        room = step;
        into_sink = 1;
    }
    g->zs.next_out = dst;
    g->zs.avail_out = (uInt)room;
    *zrc = inflate(&g->zs, Z_NO_FLUSH);
    size_t made = room - g->zs.avail_out;
    if (into_sink) {
        s->len += made;
        g->got += made;
    } else if (g->skip > 0) {
        g->skip -= made;
    } else if (made > 0) {
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: gzip data is longer than the %zu bytes the "
                       "header implies (check sizes and type)",
                       src->name, g->want);
    }
    return VL_OK;
}

static int nrrd_gz_loop(nrrd_gunzip *g, nrrd_sink *s, const nrrd_source *src, vl_err *err)
{
    for (;;) {
        int rc = nrrd_gz_fill(g, src, err);
        if (rc < 0)
            return rc;
        int zrc = Z_OK;
        if ((rc = nrrd_gz_step(g, s, src, err, &zrc)) < 0)
            return rc;
        if (zrc == Z_STREAM_END) {
            if ((rc = nrrd_gz_fill(g, src, err)) < 0)
                return rc;
            if (g->zs.avail_in == 0 && g->in_eof)
                break;
            inflateReset(&g->zs); /* another gzip member follows */
        } else if (zrc == Z_BUF_ERROR ||
                   (zrc == Z_OK && g->in_eof && g->zs.avail_in == 0 && g->zs.avail_out > 0)) {
            if (g->in_eof && g->zs.avail_in == 0)
                return vl_fail(err, VL_ERR_FORMAT,
                               "%s: truncated: gzip data ends after %zu of "
                               "%zu bytes",
                               src->name, g->got, g->want);
        } else if (zrc != Z_OK) {
            return vl_fail(err, VL_ERR_FORMAT, "%s: gzip data is corrupt (%s)", src->name,
                           g->zs.msg ? g->zs.msg : "zlib error");
        }
    }
    return VL_OK; /* a clean end before `want` is judged by the caller, which knows the header */
}

static int nrrd_read_gzip(nrrd_header *h, const nrrd_source *src, size_t want, nrrd_sink *s)
{
    nrrd_gunzip *g = calloc(1, sizeof *g);
    if (!g)
        return vl_fail(h->err, VL_ERR_NOMEM, "%s: out of memory", src->name);
    g->skip = (uint64_t)h->byte_skip;
    g->want = want;
    int rc = VL_OK;
    if (inflateInit2(&g->zs, 15 + 32) != Z_OK) { /* +32: gzip or zlib header */
        rc = vl_fail(h->err, VL_ERR_NOMEM, "%s: cannot start zlib", src->name);
        goto free_state;
    }
    rc = nrrd_gz_loop(g, s, src, h->err);
    if (rc >= 0 && (g->skip > 0 || g->got < g->want)) {
        char hint[200] = "";
        if (g->skip == 0) /* the whole stream decoded, so its length is known */
            nrrd_size_hint(h, g->got, want, hint, sizeof hint);
        rc = vl_fail(h->err, VL_ERR_FORMAT,
                     "%s: truncated: gzip data ends after %zu of %zu bytes%s", src->name, g->got,
                     g->want, hint);
    }
    inflateEnd(&g->zs);
free_state:
    free(g);
    return rc;
}

/* ---- ascii ------------------------------------------------------------------------ */

/* Next value of ascii data (separated by whitespace or commas); 0 at the end, -1 if too long. */
static int nrrd_ascii_token(FILE *f, char *tok, size_t cap)
{
    int c;
    size_t n = 0;
    while ((c = getc(f)) != EOF && (isspace(c) || c == ','))
        ;
    while (c != EOF && !isspace(c) && c != ',') {
        if (n + 1 >= cap)
            return -1;
        tok[n++] = (char)c;
        c = getc(f);
    }
    tok[n] = '\0';
    return n > 0;
}

/* One value into dst as the header's type, in host order; -1 if it is not a number of that
 * type (an integer out of range is not silently wrapped). */
static int nrrd_ascii_store(vl_sample_type t, const char *tok, uint8_t *dst)
{
    static const long long lo[] = {0, INT8_MIN, 0, INT16_MIN, 0, INT32_MIN};
    static const long long hi[] = {UINT8_MAX, INT8_MAX,   UINT16_MAX,
                                   INT16_MAX, UINT32_MAX, INT32_MAX};
    char *end;
    if (t == VL_F32 || t == VL_F64) {
        double d = t == VL_F32 ? (double)strtof(tok, &end) : strtod(tok, &end);
        if (end == tok || *end)
            return -1;
        if (t == VL_F32) {
            float fv = (float)d;
            memcpy(dst, &fv, sizeof fv);
        } else {
            memcpy(dst, &d, sizeof d);
        }
        return 0;
    }
    long long v;
    if (nrrd_parse_ll(tok, &v) != 0 || v < lo[t] || v > hi[t])
        return -1;
    uint8_t u8 = (uint8_t)v;
    uint16_t u16 = (uint16_t)v;
    uint32_t u32 = (uint32_t)v;
    size_t size = vl_type_size(t);
    memcpy(dst, size == 1 ? (void *)&u8 : size == 2 ? (void *)&u16 : (void *)&u32, size);
    return 0;
}

static int nrrd_read_ascii(nrrd_header *h, const nrrd_source *src, size_t want, nrrd_sink *s)
{
    char tok[128];
    size_t tsize = vl_type_size(h->type), count = want / tsize;
    if (h->byte_skip > 0 && fseeko(src->f, (off_t)h->byte_skip, SEEK_CUR) != 0)
        return vl_fail(h->err, VL_ERR_IO, "%s: cannot seek: %s", src->name, strerror(errno));
    for (size_t i = 0; i <= count; i++) {
        int got = nrrd_ascii_token(src->f, tok, sizeof tok);
        if (got < 0)
            return vl_fail(h->err, VL_ERR_FORMAT, "%s: ascii value %zu is too long", src->name, i);
        if (!got && i < count)
            return vl_fail(h->err, VL_ERR_FORMAT,
                           "%s: truncated: expected %zu ascii values, "
                           "found %zu",
                           src->name, count, i);
        if (got && i == count)
            return vl_fail(h->err, VL_ERR_FORMAT,
                           "%s: more than the %zu ascii values the sizes "
                           "imply",
                           src->name, count);
        if (!got)
            break;
        if (nrrd_sink_reserve(s, tsize) < 0)
            return vl_fail(h->err, VL_ERR_NOMEM, "%s: out of memory", src->name);
        if (nrrd_ascii_store(h->type, tok, s->buf + s->len) != 0)
            return vl_fail(h->err, VL_ERR_FORMAT, "%s: ascii value %zu '%.40s' is not a %s",
                           src->name, i, tok, vl_type_name(h->type));
        s->len += tsize;
    }
    return VL_OK;
}

static int nrrd_read_source(nrrd_header *h, const nrrd_source *src, size_t want, nrrd_sink *s)
{
    int rc = nrrd_skip_lines(h, src);
    if (rc < 0)
        return rc;
    switch (h->encoding) {
    case NRRD_RAW:
        return nrrd_read_raw(h, src, want, s);
    case NRRD_GZIP:
        return nrrd_read_gzip(h, src, want, s);
    default:
        return nrrd_read_ascii(h, src, want, s);
    }
}

#define NRRD_ALLOW_HINT                                                                            \
    "(allow it with [volume] data_files = anywhere in the scene, "                                 \
    "--set volume.data_files=anywhere, or voxlum info --data-files anywhere)"

/* Whether a relative path climbs above its start by its ".." components alone (so it
 * leaves the folder whether or not what it names exists). */
static int nrrd_path_climbs_out(const char *p)
{
    int depth = 0;
    while (*p) {
        const char *end = strchr(p, '/');
        size_t n = end ? (size_t)(end - p) : strlen(p);
        if (n == 2 && p[0] == '.' && p[1] == '.') {
            if (--depth < 0)
                return 1;
        } else if (n && !(n == 1 && p[0] == '.')) {
            depth++;
        }
        p += n;
        if (*p == '/')
            p++;
    }
    return 0;
}

/* A header is often a file from elsewhere: `data file: /etc/shadow` or ../../ must not make
 * us read (and show the size of) a file the user never named. Resolved with realpath, so a
 * symbolic link out of the folder counts as leaving it; ".." past the folder is refused
 * before that, even when what it names does not exist. Any other missing file is left to
 * the open, which says so. */
static int nrrd_check_data_place(nrrd_header *h, const char *as_written, const char *path)
{
    if (as_written[0] == '/')
        return vl_fail(h->err, VL_ERR_ARG,
                       "%s: data file %s is an absolute path; voxlum reads "
                       "data files only in the header's folder or below it " NRRD_ALLOW_HINT,
                       h->name, as_written);
    if (nrrd_path_climbs_out(as_written))
        return vl_fail(h->err, VL_ERR_ARG,
                       "%s: data file %s leaves the header's folder; "
                       "voxlum reads data files only there or below it " NRRD_ALLOW_HINT,
                       h->name, as_written);
    char *dir = realpath(h->dir[0] ? h->dir : ".", NULL);
    char *file = realpath(path, NULL);
    int rc = VL_OK;
    if (dir && file) {
        size_t n = strlen(dir);
        int inside = !strncmp(file, dir, n) && (file[n] == '/' || (n == 1 && dir[0] == '/'));
        if (!inside)
            rc = vl_fail(h->err, VL_ERR_ARG,
                         "%s: data file %s leaves the header's folder; "
                         "voxlum reads data files only there or below it " NRRD_ALLOW_HINT,
                         h->name, as_written);
    }
    free(dir);
    free(file);
    return rc;
}

static int nrrd_data_path(nrrd_header *h, size_t index, char *out, size_t len)
{
    char name[VL_PATH_MAX];
    const char *file = h->data_file;
    if (h->mode == NRRD_LIST) {
        file = h->list[index];
    } else if (h->mode == NRRD_PATTERN) {
        long number = h->pat_min + (long)index * h->pat_step;
        snprintf(name, sizeof name, h->data_file, (int)number);
        file = name;
    }
    int n = file[0] == '/' || !h->dir[0] ? snprintf(out, len, "%s", file)
                                         : snprintf(out, len, "%s/%s", h->dir, file);
    if (n < 0 || (size_t)n >= len)
        return vl_fail(h->err, VL_ERR_RANGE, "%s: data file path too long", h->name);
    return h->data_anywhere ? VL_OK : nrrd_check_data_place(h, file, out);
}

static int nrrd_read_file(nrrd_header *h, const char *path, size_t want, nrrd_sink *s)
{
    FILE *f;
    uint64_t size;
    vl_err why;
    int rc = vl_io_open_regular(path, "data file", &f, &size, &why);
    if (rc < 0)
        return vl_fail(h->err, rc, "%s: %s", h->name, why.msg);
    nrrd_source src = {f, path, size};
    rc = nrrd_read_source(h, &src, want, s);
    if (rc < 0) { /* the data file's problem, said on behalf of the header that names it */
        char msg[sizeof h->err->msg];
        memcpy(msg, h->err->msg, sizeof msg);
        vl_fail(h->err, rc, "%s: %.*s", h->name, (int)(sizeof msg - strlen(h->name) - 3), msg);
    }
    fclose(f);
    return rc;
}

static int nrrd_read_detached(nrrd_header *h, size_t n_files, nrrd_sink *s)
{
    char path[VL_PATH_MAX];
    size_t per_file = s->total / n_files;
    for (size_t i = 0; i < n_files; i++) {
        int rc = nrrd_data_path(h, i, path, sizeof path);
        if (rc < 0)
            return rc;
        rc = nrrd_read_file(h, path, per_file, s);
        if (rc < 0)
            return rc;
    }
    return VL_OK;
}

static vl_endian nrrd_host_endian(void)
{
    const uint16_t probe = 1;
    return *(const uint8_t *)&probe ? VL_ENDIAN_LITTLE : VL_ENDIAN_BIG;
}

/* ---- the whole file --------------------------------------------------------------- */

static void nrrd_header_free(nrrd_header *h)
{
    for (size_t i = 0; i < h->n_list; i++)
        free(h->list[i]);
    free(h->list);
}

static void nrrd_header_init(nrrd_header *h, const char *name, vl_err *err, int allow_files)
{
    memset(h, 0, sizeof *h);
    h->name = name;
    h->err = err;
    h->allow_files = allow_files;
    h->sizes[2] = 1;
    for (int a = 0; a < 3; a++)
        h->spacing[a] = 1;
    const char *slash = strrchr(name, '/');
    if (slash && (size_t)(slash - name) < sizeof h->dir)
        memcpy(h->dir, name, (size_t)(slash - name) + (slash == name));
}

/* Header, checks, then the data; `size` is the byte count of the stream behind f. */
static int nrrd_read_stream(nrrd_header *h, FILE *f, uint64_t size, vl_raw_volume *out)
{
    uint64_t bytes;
    size_t n_files = 1;
    int rc = nrrd_read_header(h, f);
    if (rc >= 0)
        rc = nrrd_check_required(h);
    if (rc >= 0)
        rc = nrrd_check_files(h, &n_files);
    if (rc >= 0)
        rc = vl_volume_check_dims(h->name, h->sizes, h->type, &bytes, h->err);
    if (rc >= 0)
        rc = vl_volume_check_spacing(h->name, h->spacing, h->err);
    if (rc < 0)
        return rc;
    nrrd_sink sink = {NULL, 0, 0, (size_t)bytes};
    if (h->mode == NRRD_ATTACHED) {
        nrrd_source src = {f, h->name, size};
        rc = nrrd_read_source(h, &src, sink.total, &sink);
    } else {
        rc = nrrd_read_detached(h, n_files, &sink);
    }
    if (rc < 0)
        goto free_data;
    memcpy(out->dims, h->sizes, sizeof out->dims);
    memcpy(out->spacing, h->spacing, sizeof out->spacing);
    out->type = h->type;
    out->data = sink.buf;
    if (h->encoding == NRRD_ASCII)
        h->endian = nrrd_host_endian();
    rc = vl_volume_finish(h->name, out, h->endian, h->err);
    if (rc < 0 || h->to_lps[0] == 0 || !h->have_directions || h->dim != 3)
        return rc;
    double axis[3][3], origin[3];
    for (unsigned a = 0; a < 3; a++)
        for (unsigned c = 0; c < 3; c++) {
            axis[a][c] = h->to_lps[c] * h->directions[a][c];
            origin[c] = h->to_lps[c] * h->origin[c];
        }
    return vl_volume_orient(h->name, out, axis, h->have_origin ? origin : NULL,
                            "NRRD space directions", h->err);
free_data:
    free(sink.buf);
    return rc;
}

static int nrrd_load_stream(const char *name, FILE *f, uint64_t size, int allow_files,
                            int data_anywhere, vl_raw_volume *out, vl_err *err)
{
    nrrd_header h;
    nrrd_header_init(&h, name, err, allow_files);
    h.data_anywhere = data_anywhere;
    int rc = nrrd_read_stream(&h, f, size, out);
    nrrd_header_free(&h);
    if (rc < 0)
        vl_raw_volume_free(out);
    return rc;
}

int vl_nrrd_load(const char *path, vl_raw_volume *out, vl_err *err)
{
    return vl_nrrd_load_from(path, 0, out, err);
}

int vl_nrrd_load_from(const char *path, int data_anywhere, vl_raw_volume *out, vl_err *err)
{
    FILE *f;
    uint64_t size;
    memset(out, 0, sizeof *out);
    int rc = vl_io_open_regular(path, "NRRD file", &f, &size, err);
    if (rc < 0)
        return rc;
    rc = nrrd_load_stream(path, f, size, 1, data_anywhere, out, err);
    fclose(f);
    return rc;
}

int vl_nrrd_parse_buffer(const void *buf, size_t len, const char *name, vl_raw_volume *out,
                         vl_err *err)
{
    memset(out, 0, sizeof *out);
    if (len == 0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: empty file, not a NRRD file", name);
    /* Read-only stream: fmemopen does not write to the buffer in "r" mode. */
    FILE *f = fmemopen((void *)(uintptr_t)buf, len, "r");
    if (!f)
        return vl_fail(err, VL_ERR_NOMEM, "%s: cannot open a memory stream", name);
    int rc = nrrd_load_stream(name, f, len, 0, 0, out, err);
    fclose(f);
    return rc;
}
