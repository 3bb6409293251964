/* A few assertion helpers for the streaming tests (slice inbox, file source, marker). */
#ifndef VL_STREAM_TEST_H
#define VL_STREAM_TEST_H

#include <stdio.h>
#include <stdlib.h>

static int vl_test_failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: FAILED: %s: ", __FILE__, __LINE__, #cond);                     \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            vl_test_failures++;                                                                    \
        }                                                                                          \
    } while (0)

#define CHECK_EQ_U64(a, b, what)                                                                   \
    do {                                                                                           \
        unsigned long long va_ = (unsigned long long)(a), vb_ = (unsigned long long)(b);           \
        CHECK(va_ == vb_, "%s: %llu, expected %llu", what, va_, vb_);                              \
    } while (0)

static inline int vl_test_finish(const char *name)
{
    if (vl_test_failures) {
        fprintf(stderr, "%s: %d checks failed\n", name, vl_test_failures);
        return 1;
    }
    printf("%s: all checks passed\n", name);
    return 0;
}

#endif
