/* Internal: the cover of an orthographic view, the depths per block of pixels where its
 * rays can meet a visible brick. */
#ifndef VL_COVER_H
#define VL_COVER_H

#include <stddef.h>
#include <stdint.h>

/* Pixels per side of a cover block. */
#define VL_COVER_BLOCK 4

/* The depths t0 .. t1 between which a block's rays can meet a visible brick (none where
 * t0 > t1: every ray there sees only invisible bricks, so its pixels are the background). */
typedef struct {
    float t0, t1;
} vl_cover_block;

/* What a frame's set-up reads of the cover. */
typedef struct {
    const vl_cover_block *blocks;
    uint32_t stride;            /* blocks from one row to the next (a multiple of 4) */
    int on;                     /* 0: no cover this frame, every ray is cast whole */
} vl_cover_view;

/* What the blocks of the cover need of one brick: g_a (see cover.c) at block (i0, j0) and
 * its change from block to block along a row (di) and a column (dj), the half depths
 * h_a (with the spread), the brick's reach and depth, and the blocks i0 .. i1, j0 .. j1
 * its footprint touches. */
typedef struct {
    double g00[3];
    const double *di, *dj, *h_f;
    double reach, depth, slack;
    uint32_t i0, i1, j0, j1;
} vl_cover_brick;

/* The block of pixel (x, y). */
static inline const vl_cover_block *vl_cover_at(const vl_cover_view *c, uint32_t x, uint32_t y)
{
    return &c->blocks[(size_t)(y / VL_COVER_BLOCK) * c->stride + x / VL_COVER_BLOCK];
}

/* Whether pixel (x, y)'s ray may see anything at all. */
static inline int vl_cover_covers(const vl_cover_view *c, uint32_t x, uint32_t y)
{
    if (!c->on)
        return 1;
    const vl_cover_block *b = vl_cover_at(c, x, y);
    return b->t0 <= b->t1;
}

#endif
