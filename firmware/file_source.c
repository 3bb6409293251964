/* The file source: replays a volume file or reads a slice series, paced by a clock. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "file_source.h"
#include "vl_io.h"
#include "vl_volume.h"
#include "vl_error.h"

typedef enum { SRC_REPLAY, SRC_SERIES, SRC_STREAM } src_kind;

struct vl_file_source {
    src_kind kind;
    vl_file_source_config cfg;
    vl_file_source_info info;
    size_t slice_bytes;

    vl_raw_volume raw; /* replay */
    FILE *file;        /* stream: a headerless raw file read a slice at a time */
    uint64_t byte_skip;

    char pattern[VL_PATH_MAX]; /* series */
    int first;
    vl_endian endian;
    uint8_t *buf; /* one slice, series and stream */

    int started;
    uint64_t t0_us;
    uint64_t sent; /* slices offered so far, over all loops */
    vl_err last;
};

void vl_file_source_config_defaults(vl_file_source_config *c)
{
    c->rate_hz = 0;
    c->loop = 0;
}

static int check_config(const vl_file_source_config *cfg, vl_err *err)
{
    if (!(cfg->rate_hz >= 0) || cfg->rate_hz > 1e6)
        return vl_fail(err, VL_ERR_ARG, "file source: rate %g slices/s is out of range",
                       cfg->rate_hz);
    if (cfg->loop && cfg->rate_hz == 0)
        return vl_fail(err, VL_ERR_ARG, "file source: looping needs a rate above 0");
    return VL_OK;
}

static int host_is_big_endian(void);
static int read_stream_slice(vl_file_source *fs, uint32_t z);

/* Whether a volume file can be streamed: headerless raw integer data of 16 bits at most,
 * whose every value a slice read gives as it is (no reorientation, no rescale). */
static int streamable(const vl_scene_volume *sv)
{
    vl_file_format format;
    vl_err e = {{0}};
    if (!sv->has_dims || !sv->has_type || vl_volume_file_format(sv->file, &format, &e) < 0)
        return 0;
    return format == VL_FILE_RAW &&
           (sv->type == VL_U8 || sv->type == VL_S8 || sv->type == VL_U16 || sv->type == VL_S16);
}

/* The stream's set-up: the size checked as vl_volume_file_load checks it, and one pass
 * a slice at a time for the range (the value map `voxlum render` takes needs it). */
static int open_stream(vl_file_source *fs, const vl_scene_volume *sv, vl_err *err)
{
    static const double unit[3] = {1, 1, 1};
    const double *spacing = sv->has_spacing ? sv->spacing : unit;
    uint64_t bytes;
    int rc = vl_volume_check_dims(sv->file, sv->dims, sv->type, &bytes, err);
    if (rc >= 0)
        rc = vl_volume_check_spacing(sv->file, spacing, err);
    if (rc >= 0)
        rc = vl_io_open_regular(sv->file, "raw volume", &fs->file, NULL, err);
    if (rc < 0)
        return rc;
    off_t end = fseeko(fs->file, 0, SEEK_END) == 0 ? ftello(fs->file) : -1;
    if (end < 0 || (uint64_t)end != sv->byte_skip + bytes)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: expected %llu bytes of data after a skip of %llu, the file has %lld "
                       "(check dims, type and byte skip)",
                       sv->file, (unsigned long long)bytes, (unsigned long long)sv->byte_skip,
                       (long long)end);
    memcpy(fs->info.dims, sv->dims, sizeof fs->info.dims);
    memcpy(fs->info.spacing, spacing, sizeof fs->info.spacing);
    fs->info.type = sv->type;
    fs->endian = sv->endian;
    fs->byte_skip = sv->byte_skip;
    fs->slice_bytes = (size_t)sv->dims[0] * sv->dims[1] * vl_type_size(sv->type);
    fs->buf = malloc(fs->slice_bytes);
    if (!fs->buf)
        return vl_fail(err, VL_ERR_NOMEM, "file source: out of memory");
    vl_raw_volume slice = {.dims = {sv->dims[0], sv->dims[1], 1}, .type = sv->type};
    slice.data = fs->buf;
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t z = 0; z < sv->dims[2]; z++) {
        if (read_stream_slice(fs, z))
            return vl_fail(err, VL_ERR_IO, "%s: read failed", sv->file);
        for (size_t i = 0; i < (size_t)sv->dims[0] * sv->dims[1]; i++) {
            double x = vl_raw_volume_value(&slice, i);
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
    }
    fs->info.data_min = lo;
    fs->info.data_max = hi;
    return VL_OK;
}

int vl_file_source_open_volume(vl_file_source **out, const vl_scene_volume *sv,
                               const vl_file_source_config *cfg, vl_err *err)
{
    *out = NULL;
    int rc = check_config(cfg, err);
    if (rc)
        return rc;
    if (streamable(sv)) {
        /* a slice in memory rather than the whole file beside the volume */
        vl_file_source *fs = calloc(1, sizeof *fs);
        if (!fs)
            return vl_fail(err, VL_ERR_NOMEM, "file source: out of memory");
        fs->kind = SRC_STREAM;
        fs->cfg = *cfg;
        rc = open_stream(fs, sv, err);
        if (rc < 0) {
            vl_file_source_close(fs);
            return rc;
        }
        *out = fs;
        return VL_OK;
    }
    vl_file_source *fs = calloc(1, sizeof *fs);
    if (!fs)
        return vl_fail(err, VL_ERR_NOMEM, "file source: out of memory");
    rc = vl_volume_file_load(sv, NULL, &fs->raw, err);
    if (rc) {
        free(fs);
        return rc;
    }
    fs->kind = SRC_REPLAY;
    fs->cfg = *cfg;
    memcpy(fs->info.dims, fs->raw.dims, sizeof fs->info.dims);
    memcpy(fs->info.spacing, fs->raw.spacing, sizeof fs->info.spacing);
    fs->info.type = fs->raw.type;
    fs->info.data_min = fs->raw.data_min;
    fs->info.data_max = fs->raw.data_max;
    fs->slice_bytes = (size_t)fs->raw.dims[0] * fs->raw.dims[1] * vl_type_size(fs->raw.type);
    *out = fs;
    return VL_OK;
}

/* The pattern must hold exactly one integer conversion and nothing else printf reads. */
static int check_pattern(const char *pattern, vl_err *err)
{
    int conversions = vl_int_pattern_count(pattern);
    if (conversions < 0)
        return vl_fail(err, VL_ERR_ARG, "%s: a series pattern takes one %%d (or %%0Nd)", pattern);
    if (conversions != 1)
        return vl_fail(err, VL_ERR_ARG, "%s: a series pattern takes exactly one %%d", pattern);
    return VL_OK;
}

int vl_file_source_open_series(vl_file_source **out, const char *pattern, int first, uint32_t count,
                               const uint32_t dims_xy[2], vl_sample_type type, vl_endian endian,
                               const double spacing[3], const vl_file_source_config *cfg,
                               vl_err *err)
{
    *out = NULL;
    int rc = check_config(cfg, err);
    if (rc)
        return rc;
    if ((rc = check_pattern(pattern, err)))
        return rc;
    if (strlen(pattern) >= VL_PATH_MAX - 16)
        return vl_fail(err, VL_ERR_RANGE, "%s: path too long", pattern);
    uint32_t dims[3] = {dims_xy[0], dims_xy[1], count};
    uint64_t bytes;
    if ((rc = vl_volume_check_dims(pattern, dims, type, &bytes, err)))
        return rc;
    vl_file_source *fs = calloc(1, sizeof *fs);
    if (!fs)
        return vl_fail(err, VL_ERR_NOMEM, "file source: out of memory");
    fs->kind = SRC_SERIES;
    fs->cfg = *cfg;
    snprintf(fs->pattern, sizeof fs->pattern, "%s", pattern);
    fs->first = first;
    fs->endian = endian;
    memcpy(fs->info.dims, dims, sizeof dims);
    for (int i = 0; i < 3; i++)
        fs->info.spacing[i] = spacing ? spacing[i] : 1.0;
    fs->info.type = type;
    vl_value_map m = vl_value_map_for_type(type);
    fs->info.data_min = m.offset;
    fs->info.data_max = m.offset + m.scale * 65535.0;
    fs->slice_bytes = (size_t)dims[0] * dims[1] * vl_type_size(type);
    fs->buf = malloc(fs->slice_bytes);
    if (!fs->buf) {
        free(fs);
        return vl_fail(err, VL_ERR_NOMEM, "file source: out of memory");
    }
    *out = fs;
    return VL_OK;
}

void vl_file_source_close(vl_file_source *fs)
{
    if (!fs)
        return;
    vl_raw_volume_free(&fs->raw);
    if (fs->file)
        fclose(fs->file);
    free(fs->buf);
    free(fs);
}

vl_file_source_info vl_file_source_get_info(const vl_file_source *fs)
{
    return fs->info;
}
const char *vl_file_source_last_error(const vl_file_source *fs)
{
    return fs->last.msg;
}

static int host_is_big_endian(void)
{
    const uint16_t probe = 1;
    return *(const uint8_t *)&probe == 0;
}

/* Reads series file z into fs->buf; returns the byte count to offer (0 on failure, so
 * the inbox counts the slice as the wrong size). */
static size_t read_series_slice(vl_file_source *fs, uint32_t z)
{
    char path[VL_PATH_MAX + 32];
    snprintf(path, sizeof path, fs->pattern, fs->first + (int)z);
    FILE *f;
    if (vl_io_open_regular(path, "slice file", &f, NULL, &fs->last) < 0)
        return 0;
    size_t n = vl_io_fread(fs->buf, 1, fs->slice_bytes, f);
    int extra = fgetc(f) != EOF;
    fclose(f);
    if (n != fs->slice_bytes || extra) {
        vl_fail(&fs->last, VL_ERR_FORMAT, "%s: %s than one %u x %u slice (%zu bytes)", path,
                extra ? "longer" : "shorter", fs->info.dims[0], fs->info.dims[1], fs->slice_bytes);
        return extra ? n + 1 : n;
    }
    size_t ts = vl_type_size(fs->info.type);
    if (ts > 1 && (fs->endian == VL_ENDIAN_BIG) != host_is_big_endian())
        for (size_t i = 0; i < n; i += ts)
            for (size_t a = 0, b = ts - 1; a < b; a++, b--) {
                uint8_t t = fs->buf[i + a];
                fs->buf[i + a] = fs->buf[i + b];
                fs->buf[i + b] = t;
            }
    return n;
}

/* Slice z of the stream into buf, in host byte order: 0, or -1 if it cannot be read. */
static int read_stream_slice(vl_file_source *fs, uint32_t z)
{
    off_t at = (off_t)(fs->byte_skip + (uint64_t)z * fs->slice_bytes);
    if (fseeko(fs->file, at, SEEK_SET) != 0 ||
        vl_io_fread(fs->buf, 1, fs->slice_bytes, fs->file) != fs->slice_bytes)
        return -1;
    size_t ts = vl_type_size(fs->info.type);
    if (ts > 1 && (fs->endian == VL_ENDIAN_BIG) != host_is_big_endian())
        for (size_t i = 0; i < fs->slice_bytes; i += ts) {
            uint8_t t = fs->buf[i];
            fs->buf[i] = fs->buf[i + 1];
            fs->buf[i + 1] = t;
        }
    return 0;
}

/* Slices due by now_us, counted from the first pump. */
static uint64_t due_by(const vl_file_source *fs, uint64_t now_us)
{
    uint64_t depth = fs->info.dims[2];
    if (fs->cfg.rate_hz == 0)
        return depth;
    uint64_t due = (uint64_t)floor((double)(now_us - fs->t0_us) * fs->cfg.rate_hz / 1e6) + 1;
    return fs->cfg.loop ? due : (due < depth ? due : depth);
}

int vl_file_source_pump(vl_file_source *fs, vl_slice_inbox *ib, uint64_t now_us)
{
    uint32_t depth = fs->info.dims[2];
    if (!fs->started) {
        fs->started = 1;
        fs->t0_us = now_us;
    }
    if (!fs->cfg.loop && fs->sent >= depth)
        return VL_ERR_NO_DATA;
    uint64_t due = due_by(fs, now_us);
    int offered = 0;
    /* a file waits for room in the inbox rather than lose slices to it: the inbox holds
     * a few slices, not a second copy of the volume */
    while (fs->sent < due && vl_slice_inbox_room(ib)) {
        uint32_t z = (uint32_t)(fs->sent % depth);
        const void *px;
        size_t bytes;
        if (fs->kind == SRC_REPLAY) {
            px = (const uint8_t *)fs->raw.data + (size_t)z * fs->slice_bytes;
            bytes = fs->slice_bytes;
        } else if (fs->kind == SRC_STREAM) {
            /* a read that fails now is offered short, which the inbox counts as dropped */
            bytes = read_stream_slice(fs, z) ? 0 : fs->slice_bytes;
            if (!bytes)
                vl_fail(&fs->last, VL_ERR_IO, "slice %u: read failed", z);
            px = fs->buf;
        } else {
            bytes = read_series_slice(fs, z);
            px = fs->buf;
        }
        vl_slice_inbox_put(ib, z, fs->sent, px, bytes, now_us);
        fs->sent++;
        offered++;
    }
    return offered;
}

uint64_t vl_file_source_wait_us(const vl_file_source *fs, uint64_t now_us)
{
    if (!fs->cfg.loop && fs->sent >= fs->info.dims[2])
        return UINT64_MAX;
    if (!fs->started || fs->cfg.rate_hz == 0)
        return 0;
    double next_us = (double)fs->sent / fs->cfg.rate_hz * 1e6 + (double)fs->t0_us;
    return next_us <= (double)now_us ? 0 : (uint64_t)ceil(next_us - (double)now_us);
}
