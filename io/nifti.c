/* NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz, .hdr/.img) through nifti_clib, the format's
 * reference library: its header decoding, byte swapping and gzip. */
/*
 * What is read: 3-D images (2-D as one slice; 4-D and more only when every extra axis has
 * size 1) of the eight sample types voxlum takes; scl_slope/scl_inter applied on loading
 * (io/rescale.c); the sform when sform_code > 0, else the qform when qform_code > 0, as the
 * patient frame (NIfTI's RAS+, turned into LPS for io/orient.c); neither: pixdim as the
 * spacing and the axes as stored. Colour, complex and 64-bit integer types are refused.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <nifti2_io.h>
#include "vl_error.h"
#include "vl_volume.h"

static int vl_nifti_type(const char *path, int datatype, vl_sample_type *out, vl_err *err)
{
    static const struct {
        int dt;
        vl_sample_type t;
    } map[] = {{DT_UINT8, VL_U8},   {DT_INT8, VL_S8},   {DT_UINT16, VL_U16},  {DT_INT16, VL_S16},
               {DT_UINT32, VL_U32}, {DT_INT32, VL_S32}, {DT_FLOAT32, VL_F32}, {DT_FLOAT64, VL_F64}};
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (map[i].dt == datatype) {
            *out = map[i].t;
            return VL_OK;
        }
    return vl_fail(err, VL_ERR_UNSUPPORTED,
                   "%s: NIfTI datatype %d (%s) is not one voxlum "
                   "renders (8, 16 and 32-bit integers, float32, float64)",
                   path, datatype, nifti_datatype_string(datatype));
}

static int vl_nifti_dims(const char *path, const nifti_image *nim, uint32_t dims[3], vl_err *err)
{
    for (int a = 4; a <= 7; a++)
        if (a <= nim->ndim && nim->dim[a] > 1)
            return vl_fail(err, VL_ERR_UNSUPPORTED,
                           "%s: %lld-D image (dim[%d] = %lld); voxlum "
                           "renders one 3-D volume (extract it first, e.g. nifti_tool -cbl)",
                           path, (long long)nim->ndim, a, (long long)nim->dim[a]);
    int64_t n[3] = {nim->nx, nim->ny, nim->nz};
    for (int a = 0; a < 3; a++) {
        if (a >= nim->ndim)
            n[a] = 1;
        if (n[a] < 1 || n[a] > (int64_t)VL_MAX_DIM)
            return vl_fail(err, VL_ERR_RANGE, "%s: size %lld on axis %d is outside 1..%u", path,
                           (long long)n[a], a, VL_MAX_DIM);
        dims[a] = (uint32_t)n[a];
    }
    return VL_OK;
}

/* The voxel-to-RAS matrix the file prefers, turned into LPS steps; 0 when it has none. */
static int vl_nifti_frame(const nifti_image *nim, double axis[3][3], double origin[3],
                          const char **source)
{
    const nifti_dmat44 *m;
    if (nim->sform_code > 0) {
        m = &nim->sto_xyz;
        *source = "NIfTI sform";
    } else if (nim->qform_code > 0) {
        m = &nim->qto_xyz;
        *source = "NIfTI qform";
    } else {
        return 0;
    }
    static const double ras_to_lps[3] = {-1, -1, 1};
    for (int r = 0; r < 3; r++) {
        for (int a = 0; a < 3; a++)
            axis[a][r] = ras_to_lps[r] * m->m[r][a];
        origin[r] = ras_to_lps[r] * m->m[r][3];
    }
    return 1;
}

static int vl_nifti_spacing(const char *path, const nifti_image *nim, double spacing[3],
                            vl_err *err)
{
    for (int a = 0; a < 3; a++) {
        double d = a < nim->ndim ? fabs(nim->pixdim[a + 1]) : 1;
        if (d == 0)
            d = 1; /* Analyze files often leave pixdim unset: unit voxels, as NRRD without spacings */
        if (!isfinite(d) || d > 1e300)
            return vl_fail(err, VL_ERR_FORMAT, "%s: pixdim[%d] is %g; voxel sizes must be finite",
                           path, a + 1, nim->pixdim[a + 1]);
        spacing[a] = d;
    }
    return VL_OK;
}

/* An uncompressed data file shorter than the header implies, said with what is likely
 * wrong before the library's read fails without a reason. Longer files are what the
 * library accepts (the samples end before the file does). */
static int vl_nifti_check_size(const char *path, const nifti_image *nim, uint64_t bytes,
                               vl_err *err)
{
    static const vl_hint_words words = {
        {"DT_UINT8 or DT_INT8", "DT_INT16 or DT_UINT16", "DT_FLOAT32 or DT_INT32", "DT_FLOAT64"},
        "datatype",
        "dim",
        "vox_offset"};
    struct stat st;
    size_t n = nim->iname ? strlen(nim->iname) : 0;
    if (n == 0 || (n > 3 && !strcmp(nim->iname + n - 3, ".gz")) || stat(nim->iname, &st) != 0 ||
        !S_ISREG(st.st_mode) || nim->iname_offset < 0)
        return VL_OK; /* the library's read says what it finds */
    uint64_t size = (uint64_t)st.st_size, offset = (uint64_t)nim->iname_offset;
    uint64_t found = size > offset ? size - offset : 0;
    if (found >= bytes)
        return VL_OK;
    char hint[200];
    vl_hint_data_size(hint, sizeof hint, found,
                      (const uint32_t[3]){(uint32_t)nim->nx, nim->ndim > 1 ? (uint32_t)nim->ny : 1,
                                          nim->ndim > 2 ? (uint32_t)nim->nz : 1},
                      (size_t)nim->nbyper, &words);
    return vl_fail(err, VL_ERR_FORMAT,
                   "%s: cannot read the NIfTI data: %s holds %llu bytes after vox_offset %llu, "
                   "the header's dim and datatype need %llu%s",
                   path, nim->iname, (unsigned long long)found, (unsigned long long)offset,
                   (unsigned long long)bytes, hint);
}

/* Header checks, then the data; the samples are taken over from the library (plain malloc). */
static int vl_nifti_read(const char *path, nifti_image *nim, vl_raw_volume *out, vl_err *err)
{
    uint64_t bytes;
    int rc = vl_nifti_type(path, nim->datatype, &out->type, err);
    if (rc >= 0)
        rc = vl_nifti_dims(path, nim, out->dims, err);
    if (rc >= 0)
        rc = vl_volume_check_dims(path, out->dims, out->type, &bytes, err);
    if (rc >= 0)
        rc = vl_nifti_spacing(path, nim, out->spacing, err);
    if (rc >= 0)
        rc = vl_nifti_check_size(path, nim, bytes, err);
    if (rc < 0)
        return rc;
    if (nifti_image_load(nim) != 0 || !nim->data)
        return vl_fail(err, VL_ERR_IO,
                       "%s: cannot read the NIfTI data (%s missing or shorter "
                       "than %llu bytes)",
                       path, nim->iname ? nim->iname : "data file", (unsigned long long)bytes);
    out->data = nim->data;
    nim->data = NULL;
    /* nifti_clib has swapped the samples to host order already. */
    const uint16_t probe = 1;
    vl_endian host = *(const uint8_t *)&probe ? VL_ENDIAN_LITTLE : VL_ENDIAN_BIG;
    rc = vl_volume_finish(path, out, host, err);
    if (rc >= 0 && nim->scl_slope != 0 && isfinite(nim->scl_slope))
        rc = vl_volume_rescale(path, out, nim->scl_slope, nim->scl_inter, err);
    double axis[3][3], origin[3];
    const char *source;
    if (rc >= 0 && vl_nifti_frame(nim, axis, origin, &source))
        rc = vl_volume_orient(path, out, axis, origin, source, err);
    return rc;
}

int vl_nifti_load(const char *path, vl_raw_volume *out, vl_err *err)
{
    int rc;
    memset(out, 0, sizeof *out);
    FILE *f = vl_formats_open(path, err, &rc);
    if (!f)
        return rc;
    fclose(f);
    nifti_set_debug_level(0); /* the library's own messages go to stderr; ours say it in one line */
    nifti_image *nim = nifti_image_read(path, 0);
    if (!nim)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: not a readable NIfTI-1 or NIfTI-2 header (or "
                       "its .hdr/.img partner is missing)",
                       path);
    rc = vl_nifti_read(path, nim, out, err);
    nifti_image_free(nim);
    if (rc < 0)
        vl_raw_volume_free(out);
    return rc;
}
