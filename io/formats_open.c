/* Opening the inputs of the NIfTI, MetaImage and DICOM readers: regular files only, the
 * same check as every other input (vl_io_open_regular). */
#include "vl_error.h"
#include "vl_volume.h"

FILE *vl_formats_open(const char *path, vl_err *err, int *rc)
{
    FILE *f;
    *rc = vl_io_open_regular(path, "volume", &f, NULL, err);
    return *rc < 0 ? NULL : f;
}
