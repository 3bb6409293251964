/* Volume files as a scene names them: NRRD, NIfTI, MetaImage, DICOM or headerless raw, plus
 * what the readers share. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>
#include "vl_error.h"
#include "vl_volume.h"

/* The samples as read, then the renderer's 16-bit copy and, for 8-bit data on SIMD CPUs,
 * its z-pairs: 4 bytes a padded voxel. Compared with the address-space limit (ulimit -v)
 * and the machine's memory before anything is read, so a volume that cannot fit is refused
 * in a moment rather than after gigabytes of reading. */
int vl_volume_check_memory(const char *name, uint64_t sample_bytes, uint64_t padded_voxels,
                           vl_err *err)
{
    uint64_t need = sample_bytes + 4 * padded_voxels;
    uint64_t limit = UINT64_MAX;
    const char *which = NULL;
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
        limit = (uint64_t)rl.rlim_cur;
        which = "the address-space limit (ulimit -v)";
    }
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0 && (uint64_t)pages * (uint64_t)page < limit) {
        limit = (uint64_t)pages * (uint64_t)page;
        which = "this machine's memory";
    }
    if (which && need > limit)
        return vl_fail(err, VL_ERR_NOMEM,
                       "%s: the volume needs about %llu MiB (%llu MiB of samples, %llu MiB for "
                       "the renderer), more than the %llu MiB of %s",
                       name, (unsigned long long)(need >> 20),
                       (unsigned long long)(sample_bytes >> 20),
                       (unsigned long long)((4 * padded_voxels) >> 20),
                       (unsigned long long)(limit >> 20), which);
    return VL_OK;
}

int vl_volume_check_dims(const char *name, const uint32_t dims[3], vl_sample_type type,
                         uint64_t *bytes, vl_err *err)
{
    size_t tsize = vl_type_size(type);
    if (tsize == 0)
        return vl_fail(err, VL_ERR_ARG, "%s: invalid sample type %d", name, (int)type);
    for (int a = 0; a < 3; a++)
        if (dims[a] == 0 || dims[a] > VL_MAX_DIM)
            return vl_fail(err, VL_ERR_RANGE, "%s: size %u on axis %d is outside 1..%u", name,
                           dims[a], a, VL_MAX_DIM);
    /* Each factor is at most 2^14, so the product fits in 64 bits. */
    uint64_t voxels = (uint64_t)dims[0] * dims[1] * dims[2];
    if (voxels > VL_MAX_VOXELS)
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: %u x %u x %u is %llu voxels, more than the %llu voxlum accepts", name,
                       dims[0], dims[1], dims[2], (unsigned long long)voxels,
                       (unsigned long long)VL_MAX_VOXELS);
    uint64_t padded = vl_limits_padded_voxels(dims);
    if (padded > VL_MAX_PADDED_VOXELS)
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: %u x %u x %u voxels need %llu with the renderer's padding, more "
                       "than the %llu voxlum can hold (a 1280 x 1280 x 1280 volume fits)",
                       name, dims[0], dims[1], dims[2], (unsigned long long)padded,
                       (unsigned long long)VL_MAX_PADDED_VOXELS);
    if (voxels > SIZE_MAX / tsize)
        return vl_fail(err, VL_ERR_RANGE, "%s: %llu voxels do not fit in memory here", name,
                       (unsigned long long)voxels);
    *bytes = voxels * tsize;
    return vl_volume_check_memory(name, *bytes, padded, err);
}

static int vl_host_is_big_endian(void)
{
    const uint16_t probe = 1;
    return *(const uint8_t *)&probe == 0;
}

static void vl_swap_bytes(uint8_t *p, size_t count, size_t tsize)
{
    for (size_t i = 0; i < count; i++, p += tsize)
        for (size_t a = 0, b = tsize - 1; a < b; a++, b--) {
            uint8_t t = p[a];
            p[a] = p[b];
            p[b] = t;
        }
}

double vl_raw_volume_value(const vl_raw_volume *v, size_t i)
{
    switch (v->type) {
    case VL_U8:
        return ((const uint8_t *)v->data)[i];
    case VL_S8:
        return ((const int8_t *)v->data)[i];
    case VL_U16:
        return ((const uint16_t *)v->data)[i];
    case VL_S16:
        return ((const int16_t *)v->data)[i];
    case VL_U32:
        return ((const uint32_t *)v->data)[i];
    case VL_S32:
        return ((const int32_t *)v->data)[i];
    case VL_F32:
        return ((const float *)v->data)[i];
    case VL_F64:
        return ((const double *)v->data)[i];
    default:
        return NAN;
    }
}

int vl_volume_finish(const char *name, vl_raw_volume *v, vl_endian file_endian, vl_err *err)
{
    size_t tsize = vl_type_size(v->type);
    size_t count = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    int host_big = vl_host_is_big_endian();
    if (tsize > 1 && host_big != (file_endian == VL_ENDIAN_BIG))
        vl_swap_bytes(v->data, count, tsize);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < count; i++) {
        double x = vl_raw_volume_value(v, i);
        if (!isfinite(x)) {
            size_t nxy = (size_t)v->dims[0] * v->dims[1];
            return vl_fail(
                err, VL_ERR_FORMAT, "%s: voxel (%zu,%zu,%zu) is %s; float data must be finite",
                name, i % v->dims[0], i % nxy / v->dims[0], i / nxy, isnan(x) ? "NaN" : "infinite");
        }
        if (x < lo)
            lo = x;
        if (x > hi)
            hi = x;
    }
    v->data_min = lo;
    v->data_max = hi;
    return VL_OK;
}

void vl_raw_volume_free(vl_raw_volume *v)
{
    if (!v)
        return;
    free(v->data);
    memset(v, 0, sizeof *v);
}

int vl_volume_file_is_nrrd(const char *path, vl_err *err)
{
    FILE *f;
    int rc = vl_io_open_regular(path, "volume", &f, NULL, err);
    if (rc < 0)
        return rc;
    char magic[4];
    size_t n = vl_io_fread(magic, 1, sizeof magic, f);
    int bad = ferror(f);
    fclose(f);
    if (bad)
        return vl_fail(err, VL_ERR_IO, "%s: read failed", path);
    return n == sizeof magic && memcmp(magic, "NRRD", 4) == 0;
}

static int vl_resolve(const char *file, const char *dir, char *out, size_t len, vl_err *err)
{
    int n;
    if (file[0] == '/' || !dir || !dir[0])
        n = snprintf(out, len, "%s", file);
    else
        n = snprintf(out, len, "%s/%s", dir, file);
    if (n < 0 || (size_t)n >= len)
        return vl_fail(err, VL_ERR_RANGE, "%s: path too long", file);
    return VL_OK;
}

/* A raw file has nothing but the scene to describe it, so dims and type must be given. */
static int vl_volume_raw_load(const vl_scene_volume *sv, const char *path, vl_raw_volume *out,
                              vl_err *err)
{
    static const double unit[3] = {1, 1, 1};
    const char *missing = !sv->has_dims ? "dims" : !sv->has_type ? "type" : NULL;
    if (missing)
        return vl_fail(err, VL_ERR_ARG,
                       "%s: not a NRRD file, and the raw volume key '%s' is missing "
                       "(a raw file needs dims and type)",
                       path, missing);
    return vl_rawfile_load(path, sv->dims, sv->type, sv->endian, sv->byte_skip,
                           sv->has_spacing ? sv->spacing : unit, out, err);
}

/* A file that describes itself says its own dims; a scene that also gives dims must agree
 * with them (after reorientation: the dims the renderer sees). */
static int vl_volume_described_load(const vl_scene_volume *sv, const char *path, vl_raw_volume *out,
                                    vl_err *err, vl_file_format format)
{
    int rc = format == VL_FILE_NIFTI       ? vl_nifti_load(path, out, err)
             : format == VL_FILE_METAIMAGE ? vl_metaimage_load(path, out, err)
             : format == VL_FILE_DICOM     ? vl_dicom_load(path, out, err)
                                           : vl_nrrd_load_from(path, sv->data_anywhere, out, err);
    if (rc < 0 || !sv->has_dims)
        return rc;
    if (memcmp(sv->dims, out->dims, sizeof out->dims) != 0) {
        rc = vl_fail(err, VL_ERR_FORMAT,
                     "%s: the header says %u x %u x %u but [volume] dims say %u x %u x %u", path,
                     out->dims[0], out->dims[1], out->dims[2], sv->dims[0], sv->dims[1],
                     sv->dims[2]);
        vl_raw_volume_free(out);
    }
    return rc;
}

int vl_volume_file_load(const vl_scene_volume *sv, const char *scene_dir, vl_raw_volume *out,
                        vl_err *err)
{
    char path[VL_PATH_MAX];
    memset(out, 0, sizeof *out);
    if (!sv->file[0])
        return vl_fail(err, VL_ERR_ARG, "[volume] section names no file");
    int rc = vl_resolve(sv->file, scene_dir, path, sizeof path, err);
    if (rc < 0)
        return rc;
    vl_file_format format;
    rc = vl_volume_file_format(path, &format, err);
    if (rc < 0)
        return rc;
    return format != VL_FILE_RAW ? vl_volume_described_load(sv, path, out, err, format)
                                 : vl_volume_raw_load(sv, path, out, err);
}
