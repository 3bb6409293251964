/* Which reader a volume path is for: its first bytes, then its name. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include "vl_error.h"
#include "vl_volume.h"

const char *vl_file_format_name(vl_file_format f)
{
    switch (f) {
    case VL_FILE_NRRD:
        return "nrrd";
    case VL_FILE_NIFTI:
        return "nifti";
    case VL_FILE_METAIMAGE:
        return "metaimage";
    case VL_FILE_DICOM:
        return "dicom";
    default:
        return "raw";
    }
}

static int vl_ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), m = strlen(tail);
    return n >= m && strcasecmp(s + n - m, tail) == 0;
}

static uint32_t vl_le32(const uint8_t *p)
{
    return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* sizeof_hdr (348 or 540, in either byte order) and the magic string that goes with it. */
static int vl_is_nifti_magic(const uint8_t *b, size_t n)
{
    if (n < 4)
        return 0;
    uint32_t le = vl_le32(b), be = (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | b[2] << 8 | b[3];
    if ((le == 348 || be == 348) && n >= 348)
        return !memcmp(b + 344, "n+1", 4) || !memcmp(b + 344, "ni1", 4);
    if ((le == 540 || be == 540) && n >= 12)
        return !memcmp(b + 4, "n+2", 4) || !memcmp(b + 4, "ni2", 4);
    return 0;
}

/* A MetaImage header opens with one of its keys: ObjectType, NDims, or a comment. */
static int vl_is_metaimage_text(const uint8_t *b, size_t n)
{
    static const char *const keys[] = {"ObjectType", "NDims", "Comment", "ObjectSubType"};
    size_t i = 0;
    while (i < n && (b[i] == ' ' || b[i] == '\t' || b[i] == '\r' || b[i] == '\n'))
        i++;
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        size_t m = strlen(keys[k]);
        if (n - i > m && !memcmp(b + i, keys[k], m) && (b[i + m] == ' ' || b[i + m] == '='))
            return 1;
    }
    return 0;
}

/* .img is Analyze/NIfTI only with its .hdr beside it; alone it may well be raw. */
static int vl_has_hdr_partner(const char *path)
{
    char hdr[VL_PATH_MAX];
    size_t n = strlen(path);
    struct stat st;
    if (n < 4 || n >= sizeof hdr)
        return 0;
    memcpy(hdr, path, n - 3);
    memcpy(hdr + n - 3, path[n - 3] == 'I' ? "HDR" : "hdr", 4);
    return stat(hdr, &st) == 0 && S_ISREG(st.st_mode);
}

static vl_file_format vl_format_of(const char *path, const uint8_t *b, size_t n)
{
    if (n >= 4 && !memcmp(b, "NRRD", 4))
        return VL_FILE_NRRD;
    if (vl_is_nifti_magic(b, n))
        return VL_FILE_NIFTI;
    if (n >= 132 && !memcmp(b + 128, "DICM", 4))
        return VL_FILE_DICOM;
    if (vl_is_metaimage_text(b, n) || vl_ends_with(path, ".mha") || vl_ends_with(path, ".mhd"))
        return VL_FILE_METAIMAGE;
    if (vl_ends_with(path, ".nii") || vl_ends_with(path, ".nii.gz") || vl_ends_with(path, ".hdr") ||
        vl_ends_with(path, ".hdr.gz") || (vl_ends_with(path, ".img") && vl_has_hdr_partner(path)))
        return VL_FILE_NIFTI;
    return VL_FILE_RAW;
}

int vl_volume_file_format(const char *path, vl_file_format *out, vl_err *err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return vl_fail(err, VL_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode)) {
        *out = VL_FILE_DICOM;
        return VL_OK;
    }
    int rc;
    FILE *f = vl_formats_open(path, err, &rc);
    if (!f)
        return rc;
    uint8_t b[544];
    size_t n = fread(b, 1, sizeof b, f);
    int bad = ferror(f);
    fclose(f);
    if (bad)
        return vl_fail(err, VL_ERR_IO, "%s: read failed", path);
    *out = vl_format_of(path, b, n);
    return VL_OK;
}

#ifndef VL_HAVE_DICOM
/* Built without the DICOM reader (-DVL_DICOM=OFF, as for the boards): say so. */
int vl_dicom_load(const char *path, vl_raw_volume *out, vl_err *err)
{
    memset(out, 0, sizeof *out);
    return vl_fail(
        err, VL_ERR_UNSUPPORTED,
        "%s: DICOM (a series directory or slice file): this voxlum was built without the "
        "DICOM reader (cmake -DVL_DICOM=ON); convert the series on a desktop with "
        "voxlum convert",
        path);
}
#endif
