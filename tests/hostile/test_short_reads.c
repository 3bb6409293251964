/* Reads that return short counts or fail with EINTR, at every point: vl_io_fread (what the
 * NRRD, gzip, raw, scene and image readers read through) still delivers every byte, in
 * order, and stops at the true end. The stream is a stdio cookie whose read function
 * misbehaves on a schedule. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_io.h"

typedef struct {
    const unsigned char *data;
    size_t len, pos;
    unsigned call, eintr_every, short_max;
} flaky;

static ssize_t flaky_read(void *cookie, char *buf, size_t n)
{
    flaky *f = cookie;
    f->call++;
    if (f->eintr_every && f->call % f->eintr_every == 0) {
        errno = EINTR;
        return -1;
    }
    size_t give = f->len - f->pos;
    if (give > n)
        give = n;
    if (f->short_max && give > f->short_max)
        give = 1 + f->call % f->short_max; /* 1..short_max bytes */
    memcpy(buf, f->data + f->pos, give);
    f->pos += give;
    return (ssize_t)give;
}

int main(void)
{
    enum { LEN = 70000 };
    static unsigned char data[LEN], got[LEN + 16];
    for (size_t i = 0; i < LEN; i++)
        data[i] = (unsigned char)(i * 131 + i / 256);
    int failures = 0, runs = 0;
    for (unsigned eintr = 0; eintr <= 7; eintr++)
        for (unsigned short_max = 0; short_max <= 9; short_max += 3)
            for (size_t chunk = 1; chunk <= LEN; chunk = chunk * 7 + 3) {
                flaky f = {data, LEN, 0, 0, eintr == 1 ? 2 : eintr, short_max};
                cookie_io_functions_t io = {flaky_read, NULL, NULL, NULL};
                FILE *s = fopencookie(&f, "r", io);
                if (!s)
                    return 2;
                size_t total = 0, n;
                /* chunked reads as the readers make them, then one past the end */
                while ((n = vl_io_fread(got + total, 1, chunk, s)) > 0 && total + n <= LEN)
                    total += n;
                if (total != LEN || memcmp(got, data, LEN) != 0 || ferror(s)) {
                    fprintf(stderr,
                            "EINTR every %u, reads of at most %u, chunks of %zu: got "
                            "%zu of %d bytes%s\n",
                            eintr, short_max, chunk, total, LEN,
                            ferror(s) ? ", error flag set" : "");
                    failures++;
                }
                fclose(s);
                runs++;
            }
    printf("%d flaky streams, %d failure(s)\n", runs, failures);
    return failures ? 1 : 0;
}
