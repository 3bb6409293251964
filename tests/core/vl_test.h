/* Minimal test helpers: checks that print where they failed and count failures. */
#ifndef VL_TEST_H
#define VL_TEST_H

#include <math.h>
#include <stdio.h>

static int vl_test_failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            vl_test_failures++;                                                                    \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(got, want, tol)                                                                 \
    do {                                                                                           \
        double g_ = (got), w_ = (want);                                                            \
        if (!(fabs(g_ - w_) <= (tol))) {                                                           \
            fprintf(stderr, "%s:%d: %s = %.9g, expected %.9g within %.3g\n", __FILE__, __LINE__,   \
                    #got, g_, w_, (double)(tol));                                                  \
            vl_test_failures++;                                                                    \
        }                                                                                          \
    } while (0)

#define TEST_DONE()                                                                                \
    do {                                                                                           \
        if (vl_test_failures)                                                                      \
            fprintf(stderr, "%d check(s) failed\n", vl_test_failures);                             \
        return vl_test_failures ? 1 : 0;                                                           \
    } while (0)

#endif
