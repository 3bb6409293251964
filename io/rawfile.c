/* Headerless raw volume files: the caller says what is in them, we check the size agrees. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_volume.h"

/* The file must hold exactly byte_skip + bytes: a size mismatch almost always means wrong
 * dims or type, which would otherwise give a plausible-looking but wrong picture. */
static int vl_rawfile_check_size(const char *path, FILE *f, uint64_t byte_skip, uint64_t bytes,
                                 const uint32_t dims[3], vl_sample_type type, vl_err *err)
{
    static const vl_hint_words words = {
        {"uint8 or int8", "int16 or uint16", "float32 or int32", "float64"},
        "[volume] type",
        "[volume] dims",
        "[volume] byte_skip"};
    char hint[200];
    off_t end = fseeko(f, 0, SEEK_END) == 0 ? ftello(f) : -1;
    if (end < 0)
        return vl_fail(err, VL_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
    uint64_t size = (uint64_t)end;
    if (size < byte_skip)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: truncated: byte skip %llu is past the end of the file (%llu bytes)",
                       path, (unsigned long long)byte_skip, (unsigned long long)size);
    uint64_t found = size - byte_skip;
    if (found != bytes)
        vl_hint_data_size(hint, sizeof hint, found, dims, vl_type_size(type), &words);
    if (found < bytes)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: truncated: expected %llu bytes of data, found %llu%s", path,
                       (unsigned long long)bytes, (unsigned long long)found, hint);
    if (found > bytes)
        return vl_fail(err, VL_ERR_FORMAT, "%s: expected %llu bytes of data, found %llu%s", path,
                       (unsigned long long)bytes, (unsigned long long)found, hint);
    return VL_OK;
}

static int vl_rawfile_read(const char *path, FILE *f, uint64_t byte_skip, vl_raw_volume *out,
                           size_t bytes, vl_err *err)
{
    if (fseeko(f, (off_t)byte_skip, SEEK_SET) != 0)
        return vl_fail(err, VL_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
    out->data = malloc(bytes);
    if (!out->data)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory for %zu bytes", path, bytes);
    if (vl_io_fread(out->data, 1, bytes, f) != bytes)
        return vl_fail(err, VL_ERR_IO, "%s: read failed", path);
    return VL_OK;
}

int vl_rawfile_load(const char *path, const uint32_t dims[3], vl_sample_type type, vl_endian endian,
                    uint64_t byte_skip, const double spacing[3], vl_raw_volume *out, vl_err *err)
{
    uint64_t bytes;
    memset(out, 0, sizeof *out);
    int rc = vl_volume_check_dims(path, dims, type, &bytes, err);
    if (rc < 0)
        return rc;
    rc = vl_volume_check_spacing(path, spacing, err);
    if (rc < 0)
        return rc;
    FILE *f;
    rc = vl_io_open_regular(path, "raw volume", &f, NULL, err);
    if (rc < 0)
        return rc;
    rc = vl_rawfile_check_size(path, f, byte_skip, bytes, dims, type, err);
    if (rc < 0)
        goto close_file;
    memcpy(out->dims, dims, sizeof out->dims);
    memcpy(out->spacing, spacing, sizeof out->spacing);
    out->type = type;
    rc = vl_rawfile_read(path, f, byte_skip, out, (size_t)bytes, err);
    if (rc < 0)
        goto free_data;
    rc = vl_volume_finish(path, out, endian, err);
    if (rc < 0)
        goto free_data;
    fclose(f);
    return VL_OK;
free_data:
    vl_raw_volume_free(out);
close_file:
    fclose(f);
    return rc;
}
