/* Shared by the format tests: a volume with a known value at every patient position, and
 * how it looks when stored with its axes towards other anatomical directions. */
#ifndef VL_FORMATS_TEST_H
#define VL_FORMATS_TEST_H

#include <math.h>
#include <string.h>
#include "../io/io_test.h"
#include "vl_volume.h"

/* The volume as the renderer must see it: +x left, +y superior, +z anterior (LSA). */
#define FT_NX 5
#define FT_NY 4
#define FT_NZ 3
#define FT_NVOX (FT_NX * FT_NY * FT_NZ)
static const uint32_t ft_dims[3] = {FT_NX, FT_NY, FT_NZ};
static const double ft_spacing[3] = {0.5, 2.0, 1.25};
/* Centre of the LSA voxel (0,0,0), in LPS millimetres. */
static const double ft_origin_lps[3] = {10.0, -20.0, 30.0};

/* Distinct at every voxel, so any misplaced sample is seen. */
static inline int16_t ft_value(const uint32_t c[3])
{
    return (int16_t)(1 + c[0] + 7 * c[1] + 50 * c[2]);
}

/* How one stored axis relates to the LSA axes, from its anatomical letter. */
typedef struct {
    int to;        /* LSA axis it becomes */
    int flip;      /* runs the other way */
    double lps[3]; /* unit direction in LPS */
} ft_axis;

static inline int ft_axis_of(char letter, ft_axis *out)
{
    static const struct {
        char l;
        int to, flip;
        double lps[3];
    } t[] = {{'L', 0, 0, {1, 0, 0}},  {'R', 0, 1, {-1, 0, 0}}, {'S', 1, 0, {0, 0, 1}},
             {'I', 1, 1, {0, 0, -1}}, {'A', 2, 0, {0, -1, 0}}, {'P', 2, 1, {0, 1, 0}}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (t[i].l == letter) {
            out->to = t[i].to;
            out->flip = t[i].flip;
            memcpy(out->lps, t[i].lps, sizeof out->lps);
            return 0;
        }
    return -1;
}

/* A stored layout: dims, spacing, samples, the LPS step per stored axis and the LPS
 * centre of stored voxel (0,0,0), for axes pointing towards letters[0..2]. */
typedef struct {
    uint32_t dims[3];
    double spacing[3];
    double step_lps[3][3];
    double origin_lps[3];
    int16_t data[FT_NVOX];
} ft_stored;

static inline void ft_store(const char *letters, ft_stored *s)
{
    ft_axis ax[3];
    memset(ax, 0, sizeof ax);
    for (int a = 0; a < 3; a++)
        if (ft_axis_of(letters[a], &ax[a]) < 0)
            abort(); /* a layout letter outside LRSIAP is a mistake in the test itself */
    for (int a = 0; a < 3; a++) {
        s->dims[a] = ft_dims[ax[a].to];
        s->spacing[a] = ft_spacing[ax[a].to];
        for (int c = 0; c < 3; c++)
            s->step_lps[a][c] = ax[a].lps[c] * s->spacing[a];
    }
    /* Stored voxel (0,0,0) is the LSA voxel at the far end of every flipped axis. */
    static const double lsa_step_lps[3][3] = {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}};
    for (int c = 0; c < 3; c++) {
        s->origin_lps[c] = ft_origin_lps[c];
        for (int a = 0; a < 3; a++)
            if (ax[a].flip)
                s->origin_lps[c] += (ft_dims[ax[a].to] - 1) * ft_spacing[ax[a].to] *
                                    lsa_step_lps[ax[a].to][c];
    }
    size_t n = 0;
    for (uint32_t k = 0; k < s->dims[2]; k++)
        for (uint32_t j = 0; j < s->dims[1]; j++)
            for (uint32_t i = 0; i < s->dims[0]; i++) {
                uint32_t idx[3] = {i, j, k}, c[3];
                for (int a = 0; a < 3; a++)
                    c[ax[a].to] = ax[a].flip ? s->dims[a] - 1 - idx[a] : idx[a];
                s->data[n++] = ft_value(c);
            }
}

/* The loaded volume must be the LSA volume: dims, every value, spacing and origin within
 * rel_tol (float32 headers: 1e-6), and the stored letters reported. */
static inline int ft_check_lsa(const char *what, const vl_raw_volume *v, const char *letters,
                               double rel_tol)
{
    int bad = 0;
    if (memcmp(v->dims, ft_dims, sizeof ft_dims)) {
        fprintf(stderr, "%s: dims %u %u %u, expected %u %u %u\n", what, v->dims[0], v->dims[1],
                v->dims[2], ft_dims[0], ft_dims[1], ft_dims[2]);
        io_failures++;
        return 1;
    }
    size_t n = 0;
    for (uint32_t z = 0; z < FT_NZ; z++)
        for (uint32_t y = 0; y < FT_NY; y++)
            for (uint32_t x = 0; x < FT_NX; x++, n++) {
                uint32_t c[3] = {x, y, z};
                if (vl_raw_volume_value(v, n) != ft_value(c) && !bad++)
                    fprintf(stderr, "%s: voxel %u %u %u is %g, expected %d\n", what, x, y, z,
                            vl_raw_volume_value(v, n), ft_value(c));
            }
    for (int a = 0; a < 3; a++)
        if (fabs(v->spacing[a] - ft_spacing[a]) > rel_tol * ft_spacing[a] && !bad++)
            fprintf(stderr, "%s: spacing %d is %.9g, expected %g\n", what, a, v->spacing[a],
                    ft_spacing[a]);
    if (!v->orient.known || strcmp(v->orient.stored, letters)) {
        fprintf(stderr, "%s: orientation %s, expected stored %s\n", what,
                v->orient.known ? v->orient.stored : "(none)", letters);
        bad++;
    }
    /* 100 mm at most from zero: rel_tol of that bounds the header's rounding. */
    for (int c = 0; c < 3 && v->orient.has_origin; c++)
        if (fabs(v->orient.origin_lps_mm[c] - ft_origin_lps[c]) > rel_tol * 100 && !bad++)
            fprintf(stderr, "%s: origin %d is %.9g, expected %g\n", what, c,
                    v->orient.origin_lps_mm[c], ft_origin_lps[c]);
    if (!v->orient.has_origin) {
        fprintf(stderr, "%s: no origin\n", what);
        bad++;
    }
    io_failures += bad != 0;
    return bad;
}

/* Layouts every reader is tried with: as rendered, NIfTI's usual, DICOM's usual, and
 * permuted and flipped ones (a sagittal and a coronal acquisition). */
static const char *const ft_layouts[] = {"LSA", "RAS", "LPS", "PIR", "ASL", "SRP", "ILA"};

#endif
