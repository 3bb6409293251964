/* The capture command's output: volume read-back and a small NRRD writer (raw encoding). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "capture_out.h"
#include "vl_error.h"

int vl_capture_read_back(const vl_volume *v, vl_sample_type type, void *out)
{
    if (type != VL_U8 && type != VL_U16)
        return VL_ERR_UNSUPPORTED;
    vl_voxels vx = vl_volume_voxels(v);
    vl_value_map m = vl_volume_map(v);
    double hi = type == VL_U8 ? 255 : 65535;
    size_t i = 0;
    for (uint32_t z = 0; z < vx.dims[2]; z++)
        for (uint32_t y = 0; y < vx.dims[1]; y++) {
            /* the padded array's corner is index 0: voxel (0, 0, 0) is one in on each axis */
            size_t row = (z + 1) * vx.stride_z + (y + 1) * vx.stride_y + 1;
            for (uint32_t x = 0; x < vx.dims[0]; x++, i++) {
                double val = floor(m.offset + m.scale * vl_voxels_q16(&vx, row + x) + 0.5);
                val = val < 0 ? 0 : val > hi ? hi : val;
                if (type == VL_U8)
                    ((uint8_t *)out)[i] = (uint8_t)val;
                else
                    ((uint16_t *)out)[i] = (uint16_t)val;
            }
        }
    return VL_OK;
}

static int host_is_big_endian(void)
{
    const uint16_t probe = 1;
    return *(const uint8_t *)&probe == 0;
}

int vl_capture_write_nrrd(const char *nhdr_path, const uint32_t dims[3], const double spacing[3],
                          vl_sample_type type, const void *data, vl_err *err)
{
    char raw_path[VL_PATH_MAX];
    size_t n = strlen(nhdr_path);
    const char *dot = strrchr(nhdr_path, '.');
    const char *slash = strrchr(nhdr_path, '/');
    size_t stem = (dot && (!slash || dot > slash)) ? (size_t)(dot - nhdr_path) : n;
    if (stem + 5 >= sizeof raw_path)
        return vl_fail(err, VL_ERR_RANGE, "%s: path too long", nhdr_path);
    memcpy(raw_path, nhdr_path, stem);
    strcpy(raw_path + stem, ".raw");
    const char *raw_name = strrchr(raw_path, '/') ? strrchr(raw_path, '/') + 1 : raw_path;

    FILE *h = fopen(nhdr_path, "w");
    if (!h)
        return vl_fail(err, VL_ERR_IO, "%s: cannot create: %s", nhdr_path, strerror(errno));
    fprintf(h,
            "NRRD0004\n# assembled by voxlum capture\ntype: %s\ndimension: 3\n"
            "sizes: %u %u %u\nspacings: %.17g %.17g %.17g\nendian: %s\nencoding: raw\n"
            "data file: %s\n",
            type == VL_U8 ? "uint8" : "uint16", dims[0], dims[1], dims[2], spacing[0], spacing[1],
            spacing[2], host_is_big_endian() ? "big" : "little", raw_name);
    if (fclose(h))
        return vl_fail(err, VL_ERR_IO, "%s: write failed", nhdr_path);

    FILE *r = fopen(raw_path, "wb");
    if (!r)
        return vl_fail(err, VL_ERR_IO, "%s: cannot create: %s", raw_path, strerror(errno));
    size_t count = (size_t)dims[0] * dims[1] * dims[2];
    size_t wrote = fwrite(data, vl_type_size(type), count, r);
    if (fclose(r) || wrote != count)
        return vl_fail(err, VL_ERR_IO, "%s: write failed", raw_path);
    return VL_OK;
}
