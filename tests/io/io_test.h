/* Small helpers shared by the io tests: checks that count failures, files, error messages. */
#ifndef VL_IO_TEST_H
#define VL_IO_TEST_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_io.h"

static int io_failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            io_failures++;                                                                         \
        }                                                                                          \
    } while (0)

static inline int io_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", path);
        io_failures++;
        return -1;
    }
    size_t n = fwrite(data, 1, len, f);
    fclose(f);
    return n == len ? 0 : -1;
}

/* Reads a whole file; NULL (and a failure) if it cannot. */
static inline void *io_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot read %s\n", path);
        io_failures++;
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *buf = malloc(n > 0 ? (size_t)n : 1);
    *len = buf ? fread(buf, 1, (size_t)n, f) : 0;
    fclose(f);
    return buf;
}

/* A failing load must return a negative code and one line naming the file and problem. */
static inline void io_expect_error(const char *what, int rc, const vl_err *err, const char *file,
                                   const char *problem)
{
    int ok = rc < 0 && strstr(err->msg, file) && strstr(err->msg, problem) &&
             !strchr(err->msg, '\n');
    if (!ok) {
        fprintf(stderr, "%s: expected an error naming '%s' and '%s'; got rc %d, \"%s\"\n", what,
                file, problem, rc, err->msg);
        io_failures++;
    }
}

static inline int io_report(const char *name)
{
    if (io_failures)
        fprintf(stderr, "%s: %d failure(s)\n", name, io_failures);
    else
        printf("%s: ok\n", name);
    return io_failures ? 1 : 0;
}

#endif
