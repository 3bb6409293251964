/* The cover of an orthographic view of sparse data: per block of pixels, the depths where
 * its rays can meet a visible brick, so that set-up cuts the rest of each ray. */
#include <math.h>
#include <string.h>
#include "cover.h"
#include "vl_alloc.h"
#include "vl_math.h"

#define COVER VL_COVER_BLOCK

/* Blocks per row of the cover for an image width: whole groups of four, which the AVX2
 * cover reads and writes at once. */
static uint32_t cover_stride(uint32_t width)
{
    return ((width + COVER - 1) / COVER + 3) & ~3u;
}

int vl_cover_init(vl_cover *c, size_t bricks, uint32_t max_width, uint32_t max_height)
{
    memset(c, 0, sizeof *c);
    c->blocks = vl_calloc((size_t)cover_stride(max_width) * ((max_height + COVER - 1) / COVER),
                          sizeof *c->blocks);
    c->items = vl_calloc(bricks, sizeof *c->items);
    /* a footprint spans two bands at most when it is no taller than a tile; more falls
     * back to filling the cover at once */
    c->pairs_cap = 2 * bricks;
    c->pairs = vl_calloc(c->pairs_cap, sizeof *c->pairs);
    /* bands are whole blocks when the cover is filled by band, so one per block row at most */
    c->bands_cap = (max_height + COVER - 1) / COVER;
    c->first = vl_calloc(c->bands_cap + 1, sizeof *c->first);
    c->band = vl_calloc(c->bands_cap, sizeof *c->band);
    c->bytes = (size_t)cover_stride(max_width) * ((max_height + COVER - 1) / COVER) *
                   sizeof *c->blocks +
               bricks * sizeof *c->items + c->pairs_cap * sizeof *c->pairs +
               (c->bands_cap + 1) * sizeof *c->first + c->bands_cap * sizeof *c->band;
    return c->blocks && c->items && c->pairs && c->first && c->band ? 0 : -1;
}

void vl_cover_free(vl_cover *c)
{
    vl_free(c->blocks);
    vl_free(c->items);
    vl_free(c->pairs);
    vl_free(c->first);
    vl_free(c->band);
    memset(c, 0, sizeof *c);
}

size_t vl_cover_bytes(const vl_cover *c)
{
    return c->bytes;
}

/* Item it's brick taken in by the blocks i0 .. i1, j0 .. j1 (within its footprint). */
static void cover_apply(vl_cover *c, const struct vl_cover_item *it, uint32_t i0, uint32_t i1,
                        uint32_t j0, uint32_t j1)
{
    const struct vl_cover_frame *f = &c->frame;
    /* the screen offsets of block (i0, j0)'s centre from the brick's */
    double du = ((i0 * COVER + 0.5 * (COVER - 1)) + 0.5 - 0.5 * c->width) * c->cam->pixel - it->sx;
    double dv = (0.5 * c->height - (j0 * COVER + 0.5 * (COVER - 1)) - 0.5) * c->cam->pixel - it->sy;
    vl_cover_brick cb = {{0}, f->di, f->dj, f->h_f, f->reach, it->depth, f->slack, i0, i1, j0, j1};
    for (int a = 0; a < 3; a++)
        cb.g00[a] = -(du * f->k_r[a] + dv * f->k_u[a]);
    c->brick_fn(c->blocks, c->stride, &cb);
}

/* Block rows j0 .. j1 emptied, then taking in the items list[0 .. n - 1] (all of them,
 * in order, without a list). */
static void cover_rows(vl_cover *c, const uint32_t *list, size_t n, uint32_t j0, uint32_t j1)
{
    for (size_t i = (size_t)j0 * c->stride; i < (size_t)(j1 + 1) * c->stride; i++) {
        c->blocks[i].t0 = HUGE_VALF;
        c->blocks[i].t1 = -HUGE_VALF;
    }
    for (size_t k = 0; k < n; k++) {
        const struct vl_cover_item *it = &c->items[list ? list[k] : k];
        uint32_t b0 = it->j0 > j0 ? it->j0 : j0, b1 = it->j1 < j1 ? it->j1 : j1;
        if (b0 <= b1)
            cover_apply(c, it, it->i0, it->i1, b0, b1);
    }
}

/* Fills the band of tile row ty if no thread has taken it yet; 0 if one had. */
static int cover_claim(vl_cover *c, uint32_t ty)
{
    int expected = 0;
    if (!atomic_compare_exchange_strong_explicit(&c->band[ty], &expected, 1, memory_order_acquire,
                                                 memory_order_relaxed))
        return 0;
    uint32_t per = c->tile / COVER, rows = (c->height + COVER - 1) / COVER;
    uint32_t j0 = ty * per, j1 = j0 + per - 1 < rows ? j0 + per - 1 : rows - 1;
    cover_rows(c, c->pairs + c->first[ty], c->first[ty + 1] - c->first[ty], j0, j1);
    atomic_store_explicit(&c->band[ty], 2, memory_order_release);
    return 1;
}

/* Before a tile of tile row ty: its band filled (by this thread, or waited for), then the
 * next band, if nobody has taken it, while the other threads render this one. */
static void cover_bands(vl_cover *c, uint32_t ty)
{
    if (!c->by_band)
        return;
    if (atomic_load_explicit(&c->band[ty], memory_order_acquire) != 2 && !cover_claim(c, ty))
        while (atomic_load_explicit(&c->band[ty], memory_order_acquire) != 2)
            ; /* another thread is filling it: a sixteenth of a frame's cover, or so */
    if (ty + 1 < c->tiles_y && atomic_load_explicit(&c->band[ty + 1], memory_order_relaxed) == 0)
        cover_claim(c, ty + 1);
}

/* The frame's terms of every brick's footprint (see vl_cover_prepare): its extents ex, ey
 * on the screen in pixels, and what c->frame holds. */
static void cover_frame_terms(vl_cover *c, double *ex_px, double *ey_px)
{
    const double *sp = c->spacing;
    struct vl_cover_frame *f = &c->frame;
    double half = 0.5 * (double)(1u << VL_BRICK_SHIFT), ex = 0, ey = 0;
    f->reach = 0;
    for (int a = 0; a < 3; a++) {
        ex += half * sp[a] * fabs(c->cam->right[a]);
        ey += half * sp[a] * fabs(c->cam->up[a]);
        f->reach += half * sp[a] * fabs(c->cam->forward[a]);
    }
    *ex_px = ex / c->cam->pixel + 1.0;
    *ey_px = ey / c->cam->pixel + 1.0;
    /* g_a per unit of du and dv, and h_a / |f_a| with the spread over a block */
    double span = 0.5 * (COVER - 1) * c->cam->pixel;
    for (int a = 0; a < 3; a++) {
        double fa = c->cam->forward[a];
        int across = fabs(fa) < 1e-6;
        f->k_r[a] = across ? 0 : c->cam->right[a] / fa;
        f->k_u[a] = across ? 0 : c->cam->up[a] / fa;
        f->h_f[a] = across ? HUGE_VAL
                           : half * sp[a] / fabs(fa) + (fabs(f->k_r[a]) + fabs(f->k_u[a])) * span;
    }
    f->slack = c->cam->vox_len;
    f->block = COVER * c->cam->pixel;
    for (int a = 0; a < 3; a++) {
        f->di[a] = -f->block * f->k_r[a];
        f->dj[a] = f->block * f->k_u[a]; /* rows run down, up runs up */
    }
}

/* The visible bricks whose footprints (ex, ey pixels around their centres) touch the cw x
 * ch blocks, into c->items; returns how many. */
static size_t cover_find_items(vl_cover *c, double ex, double ey, uint32_t cw, uint32_t ch)
{
    const vl_bricks b = c->bricks;
    const double *sp = c->spacing;
    double half = 0.5 * (double)(1u << VL_BRICK_SHIFT);
    /* A brick's centre is padded index 8i + 4 on each axis, physical (u - 0.5) * spacing:
     * its place on the screen and in depth is brick 0's plus i times a step per axis. */
    double base[3] = {0, 0, 0}, step[3][3];
    for (int a = 0; a < 3; a++) {
        double rel = (half - 0.5) * sp[a] - c->cam->eye[a],
               d = (double)(1u << VL_BRICK_SHIFT) * sp[a];
        base[0] += rel * c->cam->right[a];
        base[1] += rel * c->cam->up[a];
        base[2] += rel * c->cam->forward[a];
        step[a][0] = d * c->cam->right[a];
        step[a][1] = d * c->cam->up[a];
        step[a][2] = d * c->cam->forward[a];
    }
    double inv_pixel = 1.0 / c->cam->pixel;
    size_t items = 0;
    for (uint32_t z = 0; z < b.n[2]; z++)
        for (uint32_t y = 0; y < b.n[1]; y++)
            for (uint32_t x = 0; x < b.n[0]; x++) {
                if (c->brick_skip[x + (size_t)b.n[0] * (y + (size_t)b.n[1] * z)])
                    continue;
                double sx = base[0] + x * step[0][0] + y * step[1][0] + z * step[2][0];
                double sy = base[1] + x * step[0][1] + y * step[1][1] + z * step[2][1];
                double depth = base[2] + x * step[0][2] + y * step[1][2] + z * step[2][2];
                double px = sx * inv_pixel - 0.5 + 0.5 * c->width;
                double py = 0.5 * c->height - 0.5 - sy * inv_pixel;
                double x0 = vl_floor_fast((px - ex) / COVER), x1 = vl_floor_fast((px + ex) / COVER);
                double y0 = vl_floor_fast((py - ey) / COVER), y1 = vl_floor_fast((py + ey) / COVER);
                if (x1 < 0 || y1 < 0 || x0 >= cw || y0 >= ch)
                    continue;
                struct vl_cover_item *it = &c->items[items++];
                it->sx = sx, it->sy = sy, it->depth = depth;
                it->i0 = x0 < 0 ? 0 : (uint32_t)x0, it->j0 = y0 < 0 ? 0 : (uint32_t)y0;
                it->i1 = x1 >= cw ? cw - 1 : (uint32_t)x1,
                it->j1 = y1 >= ch ? ch - 1 : (uint32_t)y1;
            }
    return items;
}

/* Each band's list of the items (counted, then filled), for the rendering threads to
 * fill the blocks band by band; or, where the tiles are not whole blocks or the lists
 * would not fit, all the ch block rows filled now. */
static void cover_list_bands(vl_cover *c, size_t items, uint32_t ch)
{
    uint32_t per = c->tile / COVER, bands = c->tiles_y;
    int by_band = c->tile % COVER == 0 && bands <= c->bands_cap;
    if (by_band) {
        memset(c->first, 0, (bands + 1) * sizeof *c->first);
        for (size_t k = 0; k < items; k++)
            for (uint32_t t = c->items[k].j0 / per; t <= c->items[k].j1 / per; t++)
                c->first[t + 1]++;
        for (uint32_t t = 0; t < bands; t++)
            c->first[t + 1] += c->first[t];
    }
    if (!by_band || c->first[bands] > c->pairs_cap) {
        cover_rows(c, NULL, items, 0, ch - 1);
        return;
    }
    for (size_t k = 0; k < items; k++) {
        const struct vl_cover_item *it = &c->items[k];
        for (uint32_t t = it->j0 / per; t <= it->j1 / per; t++)
            c->pairs[c->first[t]++] = (uint32_t)k;
    }
    /* the fill moved each band's start to the next one's: back by one band */
    for (uint32_t t = bands; t > 0; t--)
        c->first[t] = c->first[t - 1];
    c->first[0] = 0;
    for (uint32_t t = 0; t < bands; t++)
        atomic_store_explicit(&c->band[t], 0, memory_order_relaxed);
    c->by_band = 1;
}

static void compute_cover(vl_cover *c)
{
    uint32_t cw = (c->width + COVER - 1) / COVER, ch = (c->height + COVER - 1) / COVER;
    const vl_bricks b = c->bricks;
    size_t n = (size_t)b.n[0] * b.n[1] * b.n[2], visible = 0;
    c->stride = cover_stride(c->width);
    c->on = 0;
    c->by_band = 0;
    if (c->cam->projection != VL_ORTHOGRAPHIC)
        return;
    for (size_t i = 0; i < n; i++)
        visible += c->brick_skip[i] == 0;
    if (visible * 2 > n)
        return;
    double ex, ey;
    cover_frame_terms(c, &ex, &ey);
    size_t items = cover_find_items(c, ex, ey, cw, ch);
    c->on = 1;
    cover_list_bands(c, items, ch);
}

/*
 * The cover of an orthographic view: a ray has a sample in brick B only if its pixel
 * centre lies in B's projection. A point of B lies within h_a |u_a| summed over the axes
 * a of B's centre along any unit direction u (h_a: half the brick's side on axis a), so
 * the projection lies in the rectangle of those extents along right and up: the blocks
 * that the rectangle (a pixel wider, for rounding) touches are B's footprint. Along the
 * ray, a point of B is within h_a / |f_a| of where the ray crosses B's mid-plane on axis
 * a, which is g_a = -(du R_a + dv U_a) / f_a from the centre's depth, (du, dv) the ray's
 * place on the screen against the centre's (R, U, f: right, up, forward); over a block's
 * pixel centres g_a lies within g_a(block centre) +- a spread. Each block of the
 * footprint takes in the depths where its rays can meet B (a voxel wider, for the
 * rounding of fixed-point positions, far smaller), if they can at all. Axes the rays
 * (nearly) run across are left out. Not worth it when most bricks are visible: then all
 * are.
 *
 * Here the footprints are found and listed per band of tiles; the bands' blocks are
 * filled by the threads that render the tiles (cover_bands), a band ahead, so that most
 * of the work runs in parallel. Where the tiles are not whole blocks, or the lists would
 * not fit, they are filled here.
 */
void vl_cover_prepare(vl_cover *c, const vl_cover_input *in)
{
    c->cam = in->cam;
    c->width = in->width;
    c->height = in->height;
    c->tile = in->tile;
    c->tiles_y = in->tiles_y;
    c->bricks = in->bricks;
    c->brick_skip = in->brick_skip;
    c->spacing = in->spacing;
    c->brick_fn = in->brick_fn;
    compute_cover(c);
}

void vl_cover_bands(vl_cover *c, uint32_t ty)
{
    cover_bands(c, ty);
}

vl_cover_view vl_cover_get_view(const vl_cover *c)
{
    vl_cover_view v = {c->blocks, c->stride, c->on};
    return v;
}
