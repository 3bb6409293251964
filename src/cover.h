/* Internal: the cover of an orthographic view, the depths per block of pixels where its
 * rays can meet a visible brick. */
#ifndef VL_COVER_H
#define VL_COVER_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include "camera.h"
#include "volume.h"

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
    uint32_t stride; /* blocks from one row to the next (a multiple of 4) */
    int on;          /* 0: no cover this frame, every ray is cast whole */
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

/* Takes in one brick's depths: a backend's operation (backend.h). */
typedef void vl_cover_brick_fn(vl_cover_block *cover, uint32_t stride, const vl_cover_brick *b);

/* What a frame's cover is built from. */
typedef struct {
    const vl_camera *cam;
    uint32_t width, height; /* the image */
    uint32_t tile, tiles_y; /* tile side in pixels, rows of tiles */
    vl_bricks bricks;
    const uint8_t *brick_skip; /* 0 where a brick is visible (skip.h) */
    const double *spacing;
    vl_cover_brick_fn *brick_fn;
} vl_cover_input;

/* The cover and its working memory (sized once, for the largest image). */
typedef struct {
    vl_cover_block *blocks;
    uint32_t stride; /* blocks from one row to the next (a multiple of 4) */
    int on;
    /* The blocks are filled band by band (a band: a row of tiles) by the threads that
     * render the tiles: the visible bricks' footprints found by vl_cover_prepare, and per
     * band the ones that reach it. */
    int by_band;
    struct vl_cover_frame {
        double k_r[3], k_u[3], h_f[3], reach, slack, block;
        double di[3], dj[3]; /* g_a's change from block to block along a row, a column */
    } frame;
    struct vl_cover_item {
        double sx, sy, depth;    /* the brick's centre on the screen and in depth */
        uint32_t i0, i1, j0, j1; /* the blocks its footprint touches */
    } * items;                   /* one per brick at most */
    uint32_t *pairs;             /* the items band by band */
    uint32_t *first;             /* per band, its first pair; one more for the end */
    atomic_int *band;            /* per band: 0 to fill, 1 being filled, 2 filled */
    size_t pairs_cap, bands_cap;
    size_t bytes; /* what vl_cover_init allocated */
    /* this frame's input (see vl_cover_input) */
    const vl_camera *cam;
    uint32_t width, height, tile, tiles_y;
    vl_bricks bricks;
    const uint8_t *brick_skip;
    const double *spacing;
    vl_cover_brick_fn *brick_fn;
} vl_cover;

/* The memory for a volume of `bricks` bricks and images up to max_width x max_height:
 * 0, or -1 without memory (then vl_cover_free it all the same). */
int vl_cover_init(vl_cover *c, size_t bricks, uint32_t max_width, uint32_t max_height);
void vl_cover_free(vl_cover *c);
/* The bytes vl_cover_init allocated. */
size_t vl_cover_bytes(const vl_cover *c);
/* The frame's cover, on only for orthographic views where at most half the bricks are
 * visible; its blocks are filled here or band by band by vl_cover_bands. */
void vl_cover_prepare(vl_cover *c, const vl_cover_input *in);
/* Before a tile of tile row ty is rendered: its band's blocks filled (see vl_cover). */
void vl_cover_bands(vl_cover *c, uint32_t ty);
/* What set-up reads of it. */
vl_cover_view vl_cover_get_view(const vl_cover *c);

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
