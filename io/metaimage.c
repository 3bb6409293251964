/* MetaImage volumes (ITK's MetaIO): .mha with the data inline, .mhd with a data file. */
/*
 * What is read: "Key = Value" lines up to ElementDataFile, which must come last. ObjectType
 * Image; NDims 2 (one slice) or 3; DimSize; ElementSpacing (default 1); ElementType
 * MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, MET_INT, MET_FLOAT, MET_DOUBLE;
 * ElementNumberOfChannels 1; ElementByteOrderMSB or BinaryDataByteOrderMSB; BinaryData
 * True; CompressedData (zlib) with or without CompressedDataSize; HeaderSize (bytes
 * before the data in a data file, -1: the data end the file); ElementDataFile LOCAL or one
 * file beside the header. TransformMatrix (or its synonyms Rotation, Orientation: the
 * direction of each axis in turn, LPS) and Offset (Position, Origin) give the patient
 * frame; without a TransformMatrix the axes are kept as stored. Other keys, which ITK and
 * users add freely, are ignored; LIST and numbered data files are refused by name.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zlib.h>
#include "vl_error.h"
#include "vl_volume.h"

#define MHA_LINE_MAX 65536
#define MHA_HEADER_MAX ((size_t)1 << 20)

typedef struct {
    const char *name; /* for messages */
    vl_err *err;
    int line;
    int ndims;
    uint32_t dims[3];
    double spacing[3];
    int have_type, have_dims, have_matrix, have_offset, msb, compressed, binary;
    vl_sample_type type;
    double matrix[3][3];
    double offset[3];
    long long header_size;     /* HeaderSize; 0 by default */
    long long compressed_size; /* CompressedDataSize; -1 when not given */
    char data_file[VL_PATH_MAX];
} mha_header;

static int mha_fail(mha_header *h, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int mha_fail(mha_header *h, int code, const char *fmt, ...)
{
    char msg[384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (h->line > 0)
        return vl_fail(h->err, code, "%s:%d: %s", h->name, h->line, msg);
    return vl_fail(h->err, code, "%s: %s", h->name, msg);
}

/* n numbers separated by blanks, nothing after them. */
static int mha_numbers(mha_header *h, const char *key, const char *s, int n, double *out)
{
    char *end;
    for (int i = 0; i < n; i++) {
        errno = 0;
        out[i] = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(out[i]))
            return mha_fail(h, VL_ERR_FORMAT, "%s: expected %d numbers (NDims = %d)", key, n,
                            h->ndims);
        s = end;
    }
    while (isspace((unsigned char)*s))
        s++;
    if (*s)
        return mha_fail(h, VL_ERR_FORMAT, "%s: expected %d numbers, found more (NDims = %d)", key,
                        n, h->ndims);
    return VL_OK;
}

static int mha_bool(mha_header *h, const char *key, const char *v, int *out)
{
    if (!strcasecmp(v, "True") || !strcmp(v, "1"))
        *out = 1;
    else if (!strcasecmp(v, "False") || !strcmp(v, "0"))
        *out = 0;
    else if (!strcmp(key, "CompressedData"))
        return mha_fail(h, VL_ERR_FORMAT,
                        "%s: '%s' is not True or False (CompressedData = True for zlib or gzip "
                        "data, False for raw samples)",
                        key, v);
    else
        return mha_fail(h, VL_ERR_FORMAT, "%s: '%s' is not True or False", key, v);
    return VL_OK;
}

static int mha_need_ndims(mha_header *h, const char *key)
{
    if (!h->ndims)
        return mha_fail(h, VL_ERR_FORMAT, "%s: must come after NDims", key);
    return VL_OK;
}

static int mha_element_type(mha_header *h, const char *v)
{
    static const struct {
        const char *name;
        vl_sample_type t;
    } types[] = {{"MET_UCHAR", VL_U8},  {"MET_CHAR", VL_S8},   {"MET_USHORT", VL_U16},
                 {"MET_SHORT", VL_S16}, {"MET_UINT", VL_U32},  {"MET_INT", VL_S32},
                 {"MET_FLOAT", VL_F32}, {"MET_DOUBLE", VL_F64}};
    const char *names[sizeof types / sizeof types[0]];
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        if (!strcmp(v, types[i].name)) {
            h->type = types[i].t;
            h->have_type = 1;
            return VL_OK;
        }
        names[i] = types[i].name;
    }
    const char *near = vl_hint_nearest(v, names, sizeof names / sizeof names[0]);
    if (near)
        return mha_fail(h, VL_ERR_FORMAT, "ElementType: unknown type '%s' (did you mean %s?)", v,
                        near);
    return mha_fail(h, VL_ERR_UNSUPPORTED,
                    "ElementType: '%s' is not one voxlum renders "
                    "(MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, MET_INT, "
                    "MET_FLOAT, MET_DOUBLE)",
                    v);
}

static int mha_ndims(mha_header *h, const char *v)
{
    if (strcmp(v, "2") && strcmp(v, "3"))
        return mha_fail(h, VL_ERR_UNSUPPORTED, "NDims: %s; voxlum reads 2-D and 3-D images", v);
    h->ndims = v[0] - '0';
    return VL_OK;
}

static int mha_dim_size(mha_header *h, const char *v)
{
    double d[3];
    int rc = mha_need_ndims(h, "DimSize");
    if (rc >= 0)
        rc = mha_numbers(h, "DimSize", v, h->ndims, d);
    for (int a = 0; rc >= 0 && a < h->ndims; a++) {
        if (d[a] != floor(d[a]) || d[a] < 1 || d[a] > VL_MAX_DIM)
            return mha_fail(h, VL_ERR_RANGE,
                            "DimSize: %g on axis %d is not a whole number in "
                            "1..%u",
                            d[a], a, VL_MAX_DIM);
        h->dims[a] = (uint32_t)d[a];
    }
    h->have_dims = rc >= 0;
    return rc;
}

static int mha_spacing(mha_header *h, const char *v)
{
    double d[3];
    int rc = mha_need_ndims(h, "ElementSpacing");
    if (rc >= 0)
        rc = mha_numbers(h, "ElementSpacing", v, h->ndims, d);
    for (int a = 0; rc >= 0 && a < h->ndims; a++) {
        if (!(d[a] > 0) || d[a] > 1e300)
            return mha_fail(h, VL_ERR_FORMAT, "ElementSpacing: %g on axis %d must be positive",
                            d[a], a);
        h->spacing[a] = d[a];
    }
    return rc;
}

/* A 2-D image's 2 x 2 matrix and 2-vector are embedded in the 3-D frame (z along +S). */
static int mha_matrix(mha_header *h, const char *key, const char *v)
{
    double d[9];
    int n = h->ndims, rc = mha_need_ndims(h, key);
    if (rc >= 0)
        rc = mha_numbers(h, key, v, n * n, d);
    if (rc < 0)
        return rc;
    memset(h->matrix, 0, sizeof h->matrix);
    h->matrix[2][2] = 1;
    for (int a = 0; a < n; a++)
        for (int c = 0; c < n; c++)
            h->matrix[a][c] = d[a * n + c];
    h->have_matrix = 1;
    return VL_OK;
}

static int mha_offset(mha_header *h, const char *key, const char *v)
{
    int rc = mha_need_ndims(h, key);
    h->offset[2] = 0;
    if (rc >= 0)
        rc = mha_numbers(h, key, v, h->ndims, h->offset);
    h->have_offset = rc >= 0;
    return rc;
}

static int mha_long(mha_header *h, const char *key, const char *v, long long min, long long *out)
{
    char *end;
    errno = 0;
    long long x = strtoll(v, &end, 10);
    if (end == v || *end || errno || x < min)
        return mha_fail(h, VL_ERR_FORMAT, "%s: '%s' is not a whole number >= %lld", key, v, min);
    *out = x;
    return VL_OK;
}

static int mha_data_file(mha_header *h, const char *v)
{
    if (!strncmp(v, "LIST", 4) || strchr(v, '%'))
        return mha_fail(h, VL_ERR_UNSUPPORTED,
                        "ElementDataFile: '%s': lists and numbered "
                        "data files are not read; use LOCAL or one file",
                        v);
    if (!*v || strlen(v) >= sizeof h->data_file)
        return mha_fail(h, VL_ERR_FORMAT, "ElementDataFile: missing or too long");
    strcpy(h->data_file, v);
    return VL_OK;
}

static int mha_key(mha_header *h, const char *key, const char *v)
{
    long long x = 0;
    int rc;
    if (!strcmp(key, "ObjectType"))
        return strcmp(v, "Image") ? mha_fail(h, VL_ERR_UNSUPPORTED,
                                             "ObjectType: '%s'; voxlum "
                                             "reads images only",
                                             v)
                                  : VL_OK;
    if (!strcmp(key, "NDims"))
        return mha_ndims(h, v);
    if (!strcmp(key, "DimSize"))
        return mha_dim_size(h, v);
    if (!strcmp(key, "ElementSpacing"))
        return mha_spacing(h, v);
    if (!strcmp(key, "ElementType"))
        return mha_element_type(h, v);
    if (!strcmp(key, "TransformMatrix") || !strcmp(key, "Rotation") || !strcmp(key, "Orientation"))
        return mha_matrix(h, key, v);
    if (!strcmp(key, "Offset") || !strcmp(key, "Position") || !strcmp(key, "Origin"))
        return mha_offset(h, key, v);
    if (!strcmp(key, "ElementByteOrderMSB") || !strcmp(key, "BinaryDataByteOrderMSB"))
        return mha_bool(h, key, v, &h->msb);
    if (!strcmp(key, "CompressedData"))
        return mha_bool(h, key, v, &h->compressed);
    if (!strcmp(key, "BinaryData")) {
        rc = mha_bool(h, key, v, &h->binary);
        if (rc >= 0 && !h->binary)
            rc = mha_fail(h, VL_ERR_UNSUPPORTED, "BinaryData: False (text samples) is not read");
        return rc;
    }
    if (!strcmp(key, "ElementNumberOfChannels")) {
        rc = mha_long(h, key, v, 1, &x);
        if (rc >= 0 && x != 1)
            rc = mha_fail(h, VL_ERR_UNSUPPORTED,
                          "ElementNumberOfChannels: %lld; voxlum renders "
                          "one channel",
                          x);
        return rc;
    }
    if (!strcmp(key, "HeaderSize"))
        return mha_long(h, key, v, -1, &h->header_size);
    if (!strcmp(key, "CompressedDataSize"))
        return mha_long(h, key, v, 0, &h->compressed_size);
    if (!strcmp(key, "ElementDataFile"))
        return mha_data_file(h, v);
    return VL_OK;
}

static char *mha_trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* One "Key = Value" line; 1 when it was ElementDataFile (the data follow). */
static int mha_line(mha_header *h, char *line)
{
    char *eq = strchr(line, '=');
    if (!eq)
        return mha_fail(h, VL_ERR_FORMAT, "expected 'Key = Value'%s",
                        h->line == 1 ? " (not a MetaImage file)" : "");
    *eq = '\0';
    char *key = mha_trim(line), *value = mha_trim(eq + 1);
    int rc = mha_key(h, key, value);
    if (rc < 0)
        return rc;
    return !strcmp(key, "ElementDataFile");
}

/* One line without its newline; 0 at the end of the file, 1 for a line. NUL bytes are
 * refused: a header is text, and binary data before ElementDataFile means another format. */
static int mha_getline(mha_header *h, FILE *f, char *line, size_t *total)
{
    size_t n = 0;
    int c;
    while ((c = getc(f)) != EOF && c != '\n') {
        if (c == '\0')
            return mha_fail(h, VL_ERR_FORMAT, "NUL byte in the header (not a MetaImage file)");
        if (n + 1 >= MHA_LINE_MAX)
            return mha_fail(h, VL_ERR_FORMAT, "line longer than %d bytes", MHA_LINE_MAX - 1);
        line[n++] = (char)c;
    }
    line[n] = '\0';
    *total += n + 1;
    if (*total > MHA_HEADER_MAX)
        return mha_fail(h, VL_ERR_FORMAT, "header longer than %zu bytes", MHA_HEADER_MAX);
    if (c == EOF && ferror(f))
        return mha_fail(h, VL_ERR_IO, "read failed");
    return c == EOF && n == 0 ? 0 : 1;
}

static int mha_read_header(mha_header *h, FILE *f)
{
    char *line = malloc(MHA_LINE_MAX);
    size_t total = 0;
    int rc = 0;
    if (!line)
        return mha_fail(h, VL_ERR_NOMEM, "out of memory");
    while (rc == 0) {
        h->line++;
        rc = mha_getline(h, f, line, &total);
        if (rc == 0)
            rc = mha_fail(h, VL_ERR_FORMAT, "no ElementDataFile line before the end");
        else if (rc > 0)
            rc = *mha_trim(line) ? mha_line(h, line) : 0;
    }
    free(line);
    return rc < 0 ? rc : VL_OK;
}

static int mha_check(mha_header *h)
{
    h->line = 0;
    const char *missing = !h->ndims       ? "NDims"
                          : !h->have_dims ? "DimSize"
                          : !h->have_type ? "ElementType"
                                          : NULL;
    if (missing)
        return mha_fail(h, VL_ERR_FORMAT, "missing required key '%s'", missing);
    if (h->compressed && h->header_size != 0)
        return mha_fail(h, VL_ERR_UNSUPPORTED, "HeaderSize with CompressedData is not read");
    return VL_OK;
}

/* Which key a data size that does not match most likely gets wrong. */
static void mha_size_hint(const mha_header *h, uint64_t found, char *out, size_t cap)
{
    static const vl_hint_words local = {
        {"MET_UCHAR or MET_CHAR", "MET_SHORT or MET_USHORT", "MET_FLOAT or MET_INT", "MET_DOUBLE"},
        "ElementType",
        "DimSize",
        NULL};
    vl_hint_words words = local;
    if (strcmp(h->data_file, "LOCAL") != 0 && !h->compressed)
        words.skip_key = "HeaderSize";
    vl_hint_data_size(out, cap, found, h->dims, vl_type_size(h->type), &words);
}

/* Exactly `bytes` of raw samples from the current position; `avail` bytes remain. */
static int mha_read_raw(mha_header *h, FILE *f, uint64_t avail, void *buf, size_t bytes)
{
    char hint[200];
    if (avail != bytes)
        mha_size_hint(h, avail, hint, sizeof hint);
    if (avail < bytes && h->header_size == -1 && strcmp(h->data_file, "LOCAL") != 0)
        return mha_fail(h, VL_ERR_FORMAT,
                        "truncated: HeaderSize = -1 takes the last %zu bytes as the data, but "
                        "the file holds only %llu%s",
                        bytes, (unsigned long long)avail, hint);
    if (avail < bytes)
        return mha_fail(h, VL_ERR_FORMAT, "truncated: expected %zu bytes of data, found %llu%s",
                        bytes, (unsigned long long)avail, hint);
    if (avail > bytes)
        return mha_fail(h, VL_ERR_FORMAT, "expected %zu bytes of data, found %llu%s", bytes,
                        (unsigned long long)avail, hint);
    if (vl_io_fread(buf, 1, bytes, f) != bytes)
        return mha_fail(h, VL_ERR_IO, "read failed");
    return VL_OK;
}

/* A zlib stream (gzip is accepted too) that must inflate to exactly `bytes`. */
static int mha_read_zlib(mha_header *h, FILE *f, uint64_t avail, uint8_t *buf, size_t bytes)
{
    uint8_t in[65536];
    z_stream z;
    memset(&z, 0, sizeof z);
    if (h->compressed_size >= 0 && (uint64_t)h->compressed_size > avail)
        return mha_fail(h, VL_ERR_FORMAT, "truncated: CompressedDataSize %lld, found %llu bytes",
                        h->compressed_size, (unsigned long long)avail);
    if (h->compressed_size >= 0)
        avail = (uint64_t)h->compressed_size;
    if (inflateInit2(&z, 15 + 32) != Z_OK)
        return mha_fail(h, VL_ERR_NOMEM, "cannot start zlib");
    int rc = VL_OK, zrc = Z_OK;
    size_t done = 0;
    while (zrc != Z_STREAM_END) {
        if (z.avail_in == 0) {
            size_t want = avail < sizeof in ? (size_t)avail : sizeof in;
            size_t got = want ? fread(in, 1, want, f) : 0;
            if (got == 0) {
                rc = mha_fail(h, VL_ERR_FORMAT, "truncated compressed data (%zu of %zu bytes)",
                              done, bytes);
                break;
            }
            avail -= got;
            z.next_in = in;
            z.avail_in = (uInt)got;
        }
        size_t room = bytes - done;
        uint8_t spare;
        z.next_out = room ? buf + done : &spare;
        z.avail_out = room ? (room > (1u << 30) ? (1u << 30) : (uInt)room) : 1;
        uInt before = z.avail_out;
        zrc = inflate(&z, Z_NO_FLUSH);
        if (!room && z.avail_out != before) {
            rc = mha_fail(h, VL_ERR_FORMAT, "compressed data hold more than %zu bytes", bytes);
            break;
        }
        done += before - z.avail_out;
        if (zrc != Z_OK && zrc != Z_STREAM_END && zrc != Z_BUF_ERROR) {
            rc = mha_fail(h, VL_ERR_FORMAT, "corrupt compressed data (%s)",
                          z.msg ? z.msg : "zlib error");
            break;
        }
    }
    if (rc >= 0 && done != bytes) {
        char hint[200];
        mha_size_hint(h, done, hint, sizeof hint);
        rc = mha_fail(h, VL_ERR_FORMAT, "compressed data hold %zu bytes, expected %zu%s", done,
                      bytes, hint);
    }
    inflateEnd(&z);
    return rc;
}

static int mha_read_data(mha_header *h, FILE *f, uint64_t avail, vl_raw_volume *out, size_t bytes)
{
    out->data = malloc(bytes);
    if (!out->data)
        return mha_fail(h, VL_ERR_NOMEM, "out of memory for %zu bytes", bytes);
    return h->compressed ? mha_read_zlib(h, f, avail, out->data, bytes)
                         : mha_read_raw(h, f, avail, out->data, bytes);
}

/* The data file beside the header; HeaderSize bytes skipped, -1: the data end the file. */
static int mha_read_detached(mha_header *h, const char *header_path, vl_raw_volume *out,
                             size_t bytes)
{
    char path[VL_PATH_MAX];
    const char *slash = strrchr(header_path, '/');
    int n = h->data_file[0] == '/' || !slash
                ? snprintf(path, sizeof path, "%s", h->data_file)
                : snprintf(path, sizeof path, "%.*s/%s", (int)(slash - header_path), header_path,
                           h->data_file);
    if (n < 0 || (size_t)n >= sizeof path)
        return mha_fail(h, VL_ERR_RANGE, "ElementDataFile: path too long");
    int rc;
    FILE *f = vl_formats_open(path, h->err, &rc);
    if (!f) {
        char why[sizeof h->err->msg];
        snprintf(why, sizeof why, "%s", h->err->msg);
        return mha_fail(h, rc, "ElementDataFile: %s", why);
    }
    uint64_t size = 0, skip = (uint64_t)h->header_size;
    if (fseeko(f, 0, SEEK_END) == 0)
        size = (uint64_t)ftello(f);
    if (h->header_size == -1)
        skip = size >= bytes ? size - bytes : 0;
    if (skip > size)
        rc = mha_fail(h, VL_ERR_FORMAT, "%s: HeaderSize %llu is past the end of the file", path,
                      (unsigned long long)skip);
    else if (fseeko(f, (off_t)skip, SEEK_SET) != 0)
        rc = mha_fail(h, VL_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
    else
        rc = mha_read_data(h, f, size - skip, out, bytes);
    fclose(f);
    return rc;
}

/* The file's frame (LPS, like ITK) for io/orient.c, when it gives a TransformMatrix. */
static int mha_finish(mha_header *h, vl_raw_volume *out)
{
    memcpy(out->dims, h->dims, sizeof out->dims);
    memcpy(out->spacing, h->spacing, sizeof out->spacing);
    out->type = h->type;
    int rc = vl_volume_finish(h->name, out, h->msb ? VL_ENDIAN_BIG : VL_ENDIAN_LITTLE, h->err);
    if (rc < 0 || !h->have_matrix)
        return rc;
    double axis[3][3];
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++)
            axis[a][c] = h->matrix[a][c] * h->spacing[a];
    return vl_volume_orient(h->name, out, axis, h->have_offset ? h->offset : NULL,
                            "MetaImage TransformMatrix", h->err);
}

static void mha_init(mha_header *h, const char *name, vl_err *err)
{
    memset(h, 0, sizeof *h);
    h->name = name;
    h->err = err;
    h->binary = 1;
    h->compressed_size = -1;
    for (int a = 0; a < 3; a++) {
        h->dims[a] = 1;
        h->spacing[a] = 1;
    }
}

/* header_path NULL: from memory, inline data only. */
static int mha_load_stream(const char *name, const char *header_path, FILE *f, uint64_t size,
                           vl_raw_volume *out, vl_err *err)
{
    mha_header h;
    uint64_t bytes;
    mha_init(&h, name, err);
    memset(out, 0, sizeof *out);
    int rc = mha_read_header(&h, f);
    if (rc >= 0)
        rc = mha_check(&h);
    if (rc >= 0)
        rc = vl_volume_check_dims(name, h.dims, h.type, &bytes, err);
    if (rc < 0)
        return rc;
    if (!strcmp(h.data_file, "LOCAL")) {
        off_t pos = ftello(f);
        uint64_t avail = pos >= 0 && (uint64_t)pos <= size ? size - (uint64_t)pos : 0;
        rc = mha_read_data(&h, f, avail, out, (size_t)bytes);
    } else if (!header_path) {
        rc = mha_fail(&h, VL_ERR_UNSUPPORTED,
                      "ElementDataFile: '%s': only LOCAL data are read "
                      "from memory",
                      h.data_file);
    } else {
        rc = mha_read_detached(&h, header_path, out, (size_t)bytes);
    }
    if (rc >= 0)
        rc = mha_finish(&h, out);
    if (rc < 0)
        vl_raw_volume_free(out);
    return rc;
}

int vl_metaimage_load(const char *path, vl_raw_volume *out, vl_err *err)
{
    int rc;
    memset(out, 0, sizeof *out);
    FILE *f = vl_formats_open(path, err, &rc);
    if (!f)
        return rc;
    uint64_t size = 0;
    if (fseeko(f, 0, SEEK_END) == 0)
        size = (uint64_t)ftello(f);
    if (fseeko(f, 0, SEEK_SET) != 0)
        rc = vl_fail(err, VL_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
    else
        rc = mha_load_stream(path, path, f, size, out, err);
    fclose(f);
    return rc;
}

int vl_metaimage_parse_buffer(const void *buf, size_t len, const char *name, vl_raw_volume *out,
                              vl_err *err)
{
    memset(out, 0, sizeof *out);
    if (len == 0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: empty file, not a MetaImage file", name);
    /* Read-only stream: fmemopen does not write to the buffer in "r" mode. */
    FILE *f = fmemopen((void *)(uintptr_t)buf, len, "r");
    if (!f)
        return vl_fail(err, VL_ERR_NOMEM, "%s: cannot open a memory stream", name);
    int rc = mha_load_stream(name, NULL, f, len, out, err);
    fclose(f);
    return rc;
}
