/* Opening the inputs of the NIfTI, MetaImage and DICOM readers: regular files only. */
#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "vl_error.h"
#include "vl_volume.h"

/* A FIFO or a device would block or never end, so anything but a regular file is
 * refused before the first read; O_NONBLOCK keeps the open itself from waiting on a FIFO. */
FILE *vl_formats_open(const char *path, vl_err *err, int *rc)
{
    struct stat st;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        *rc = vl_fail(err, VL_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        *rc = vl_fail(err, VL_ERR_IO, "%s: not a regular file", path);
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        close(fd);
        *rc = vl_fail(err, VL_ERR_NOMEM, "%s: cannot open a stream", path);
        return NULL;
    }
    *rc = VL_OK;
    return f;
}
