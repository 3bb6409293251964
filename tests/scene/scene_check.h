/* Assertions shared by the scene file tests: report the failing line and keep going. */
#ifndef SCENE_CHECK_H
#define SCENE_CHECK_H

#include <stdio.h>
#include <string.h>
#include "vl_io.h"
#include "vl_error.h"

static int check_failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            check_failures++;                                                                      \
        }                                                                                          \
    } while (0)

#define CHECK_EQ_DBL(a, b)                                                                         \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(a_ == b_)) {                                                                         \
            fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g\n", __FILE__, __LINE__, #a, a_,     \
                    b_);                                                                           \
            check_failures++;                                                                      \
        }                                                                                          \
    } while (0)

/* Parses a NUL-terminated scene under the name "t.scene". */
static inline int parse_str(const char *text, vl_scene *s, vl_err *err)
{
    err->msg[0] = '\0';
    return vl_scene_parse(text, strlen(text), "t.scene", s, err);
}

static inline int check_done(const char *name)
{
    if (check_failures) {
        fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures);
        return 1;
    }
    printf("%s: ok\n", name);
    return 0;
}

#endif
