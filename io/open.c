/* Opening what the user names, so that a FIFO, a device or a folder given by mistake is
 * refused at once instead of blocking the program or reading something nobody meant. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "vl_error.h"
#include "vl_io.h"

const char *vl_io_file_kind(unsigned mode)
{
    switch (mode & S_IFMT) {
    case S_IFREG:
        return "a regular file";
    case S_IFDIR:
        return "a directory";
    case S_IFIFO:
        return "a FIFO (named pipe)";
    case S_IFCHR:
        return "a character device";
    case S_IFBLK:
        return "a block device";
    case S_IFSOCK:
        return "a socket";
    default:
        return "not a regular file";
    }
}

/* O_NONBLOCK: opening a FIFO without a writer (or a tty, or some devices) would otherwise
 * wait for ever before fstat could tell what it is. For a regular file the flag changes
 * nothing, but it is cleared all the same so that later reads behave as usual. */
int vl_io_open_regular(const char *path, const char *what, FILE **out, uint64_t *size, vl_err *err)
{
    struct stat st;
    *out = NULL;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0)
        return vl_fail(err, VL_ERR_IO, "%s: cannot open the %s: %s", path, what, strerror(errno));
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return vl_fail(err, VL_ERR_IO, "%s: cannot stat the %s: %s", path, what, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return vl_fail(err, VL_ERR_IO, "%s: the %s is %s; it must be a regular file", path, what,
                       vl_io_file_kind((unsigned)st.st_mode));
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) {
        int e = errno;
        close(fd);
        return vl_fail(err, VL_ERR_IO, "%s: cannot set up the %s: %s", path, what, strerror(e));
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        close(fd);
        return vl_fail(err, VL_ERR_NOMEM, "%s: cannot open the %s: out of memory", path, what);
    }
    if (size)
        *size = (uint64_t)st.st_size;
    *out = f;
    return VL_OK;
}

int vl_io_open_char_device(const char *path, const char *what, int flags, int *out, vl_err *err)
{
    struct stat st;
    *out = -1;
    int fd = open(path, flags | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0)
        return vl_fail(err, VL_ERR_NO_DEVICE, "%s: cannot open the %s: %s", path, what,
                       strerror(errno));
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return vl_fail(err, VL_ERR_IO, "%s: cannot stat the %s: %s", path, what, strerror(e));
    }
    if (!S_ISCHR(st.st_mode)) {
        close(fd);
        return vl_fail(err, VL_ERR_NO_DEVICE, "%s: the %s is %s; it must be a character device",
                       path, what, vl_io_file_kind((unsigned)st.st_mode));
    }
    *out = fd;
    return VL_OK;
}

/* Reads to the end with a bound, so a file that grows while it is read cannot exhaust memory. */
int vl_io_read_all(const char *path, const char *what, size_t max_bytes, char **out, size_t *len,
                   vl_err *err)
{
    FILE *f;
    uint64_t size;
    *out = NULL;
    *len = 0;
    int rc = vl_io_open_regular(path, what, &f, &size, err);
    if (rc < 0)
        return rc;
    if (size > max_bytes) {
        fclose(f);
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: the %s is %llu bytes, more than the %zu voxlum "
                       "reads",
                       path, what, (unsigned long long)size, max_bytes);
    }
    size_t cap = (size_t)size + 1;
    char *buf = malloc(cap + 1);
    if (!buf) {
        fclose(f);
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory for the %s", path, what);
    }
    size_t n = vl_io_fread(buf, 1, cap, f);
    int bad = ferror(f);
    fclose(f);
    if (bad || n == cap) {
        free(buf);
        return bad ? vl_fail(err, VL_ERR_IO, "%s: cannot read the %s", path, what)
                   : vl_fail(err, VL_ERR_IO, "%s: the %s grew while being read", path, what);
    }
    buf[n] = '\0';
    *out = buf;
    *len = n;
    return VL_OK;
}

/* stdio gives up on the first EINTR (error flag set, short count); a signal arriving in
 * the middle of a large read must not turn into "read failed". */
size_t vl_io_fread(void *dst, size_t size, size_t count, FILE *f)
{
    if (!size || !count)
        return 0;
    size_t want = size * count, got = 0;
    int retries = 0;
    while (got < want) {
        size_t n = fread((char *)dst + got, 1, want - got, f);
        got += n;
        if (got == want || feof(f))
            break;
        if (ferror(f)) {
            if (errno != EINTR || ++retries > 1000)
                break;
            clearerr(f);
        }
    }
    return got / size;
}
