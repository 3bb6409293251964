/* Writing a volume as NRRD (attached raw data), what Teem and 3D Slicer read. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include "vl_error.h"
#include "vl_volume.h"

static const char *vl_nrrd_type_name(vl_sample_type t)
{
    static const char *const names[VL_TYPE_COUNT] = {"uchar", "signed char", "ushort", "short",
                                                     "uint",  "int",         "float",  "double"};
    return (unsigned)t < VL_TYPE_COUNT ? names[t] : NULL;
}

/* Oriented volumes are in LSA (io/orient.c): +x is +L, +y is +S and +z is -P in LPS. */
static void vl_nrrd_put_frame(FILE *f, const vl_raw_volume *v)
{
    const double *s = v->spacing;
    if (!v->orient.known) {
        fprintf(f, "spacings: %.17g %.17g %.17g\n", s[0], s[1], s[2]);
        return;
    }
    fprintf(f, "space: left-posterior-superior\n");
    fprintf(f, "space directions: (%.17g,0,0) (0,0,%.17g) (0,%.17g,0)\n", s[0], s[1], -s[2]);
    if (v->orient.has_origin)
        fprintf(f, "space origin: (%.17g,%.17g,%.17g)\n", v->orient.origin_lps_mm[0],
                v->orient.origin_lps_mm[1], v->orient.origin_lps_mm[2]);
}

static int vl_nrrd_put(FILE *f, const vl_raw_volume *v)
{
    const uint16_t probe = 1;
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    fprintf(f, "NRRD0004\n# values in data units (any rescale of the source applied)\n");
    fprintf(f, "type: %s\ndimension: 3\n", vl_nrrd_type_name(v->type));
    fprintf(f, "sizes: %u %u %u\n", v->dims[0], v->dims[1], v->dims[2]);
    vl_nrrd_put_frame(f, v);
    fprintf(f, "kinds: domain domain domain\n");
    if (vl_type_size(v->type) > 1)
        fprintf(f, "endian: %s\n", *(const uint8_t *)&probe ? "little" : "big");
    fprintf(f, "encoding: raw\n\n");
    return fwrite(v->data, vl_type_size(v->type), n, f) == n ? VL_OK : VL_ERR_IO;
}

int vl_nrrd_save(const char *path, const vl_raw_volume *v, vl_err *err)
{
    if (!vl_nrrd_type_name(v->type) || !v->data)
        return vl_fail(err, VL_ERR_ARG, "%s: nothing to write", path);
    FILE *f = fopen(path, "wb");
    if (!f)
        return vl_fail(err, VL_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
    int rc = vl_nrrd_put(f, v);
    if (fclose(f) != 0 || rc < 0) {
        remove(path);
        return vl_fail(err, VL_ERR_IO, "%s: write failed", path);
    }
    return VL_OK;
}
