/* The renderer: per-frame preparation, per-pixel ray setup, tiles and their accumulators. */
#include <math.h>
#include <stdatomic.h>
#include <string.h>
#include "render.h"
#include "backend.h"
#include "camera.h"
#include "cover.h"
#include "raycast.h"
#include "render_internal.h"
#include "setup.h"
#include "tf.h"
#include "vl_alloc.h"
#include "vl_error.h"
#include "vl_fixed.h"
#include "vl_math.h"

#define COVER VL_COVER_BLOCK

/* Blocks per row of the cover for an image width: whole groups of four, which the AVX2
 * cover reads and writes at once. */
static uint32_t cover_stride(uint32_t width)
{
    return ((width + COVER - 1) / COVER + 3) & ~3u;
}

struct vl_renderer {
    const vl_volume *vol;
    uint32_t max_width, max_height;
    vl_accum *accum;            /* per-tile blocks: tile t's pixels are contiguous */
    vl_tf_table *tf;
    int tf_valid;               /* tf holds the table for tf_source at tf->step_vox */
    vl_scene_transfer tf_source;
    vl_value_map tf_map;        /* stored values to data units, as the tables were built */
    vl_tf_step_entry *preint;   /* VL_PREINT_SIZE^2 */
    vl_preint_scratch *preint_scratch;
    int preint_valid;           /* preint holds the table for tf_source at preint_step */
    double preint_step;
    uint8_t *brick_empty;       /* 1 where the brick is invisible under the current table */
    uint8_t *brick_empty_prev;  /* the marks brick_skip was computed from */
    uint8_t *brick_skip;        /* 0: visible; d > 0: every brick within d - 1 is invisible */
    uint8_t *brick_scratch;
    int brick_skip_valid;
    /* Orthographic views of sparse volumes: per block of COVER x COVER pixels, the depths
     * between which the rays there can meet a visible brick (none where t0 > t1: every
     * ray there sees only invisible bricks, so the pixel is the background) */
    vl_cover_block *cover;
    uint32_t cover_w;           /* blocks from one row to the next (a multiple of 4) */
    int cover_on;
    /* The cover's blocks are filled band by band (a band: a row of tiles) by the threads
     * that render the tiles (see compute_cover): the visible bricks' footprints found by
     * vl_renderer_prepare, and per band the ones that reach it. */
    int cover_by_band;
    struct cover_frame_s {
        double k_r[3], k_u[3], h_f[3], reach, slack, block;
        double di[3], dj[3];     /* g_a's change from block to block along a row, a column */
    } cover_frame;
    struct cover_item_s {
        double sx, sy, depth;    /* the brick's centre on the screen and in depth */
        uint32_t i0, i1, j0, j1; /* the blocks its footprint touches */
    } *cover_items;              /* one per brick at most */
    uint32_t *cover_pairs;       /* the items band by band */
    uint32_t *cover_first;       /* per band, its first pair; one more for the end */
    atomic_int *cover_band;      /* per band: 0 to fill, 1 being filled, 2 filled */
    size_t cover_pairs_cap, cover_bands_cap;
    uint32_t *visible_prefix;   /* running count of visible table entries */
    vl_ray_fx *rays;            /* shells: every pixel's ray, laid out like accum */
    vl_shell_pixel *shell_state;

    vl_scene_render rs;
    uint32_t tile, tiles_x, tiles_y;
    vl_setup_frame setup;       /* the camera and what every ray's set-up shares */
    const vl_backend *backend;  /* chosen per frame from render.simd and the CPU */
    vl_loop_ctx ctx;
    vl_ray_loop loop;
    vl_ray_group_loop group_loop; /* front to back: VL_GROUP rays at a time */
    vl_shell_loop shells;       /* non-NULL when the scene asks for shells */
};

int vl_renderer_create(vl_renderer **out, const vl_volume *vol, uint32_t max_width,
                       uint32_t max_height)
{
    if (!vol || !max_width || !max_height || max_width > 16384 || max_height > 16384)
        return VL_ERR_ARG;
    /* every member starts NULL, so a partly built renderer is destroyed like a whole one */
    vl_renderer *r = vl_calloc(1, sizeof *r);
    if (!r)
        return VL_ERR_NOMEM;
    size_t pixels = (size_t)max_width * max_height;
    vl_bricks b = vl_volume_bricks(vol);
    r->accum = vl_calloc(pixels, sizeof *r->accum);
    r->tf = vl_calloc(1, sizeof *r->tf);
    r->preint = vl_calloc((size_t)VL_PREINT_SIZE * VL_PREINT_SIZE, sizeof *r->preint);
    r->preint_scratch = vl_calloc(1, sizeof *r->preint_scratch);
    size_t bricks = (size_t)b.n[0] * b.n[1] * b.n[2];
    r->brick_empty = vl_calloc(bricks, 1);
    r->brick_empty_prev = vl_calloc(bricks, 1);
    r->brick_skip = vl_calloc(bricks, 1);
    r->brick_scratch = vl_calloc(bricks, 1);
    r->cover = vl_calloc((size_t)cover_stride(max_width) * ((max_height + COVER - 1) / COVER),
                         sizeof *r->cover);
    r->cover_items = vl_calloc(bricks, sizeof *r->cover_items);
    /* a footprint spans two bands at most when it is no taller than a tile; more falls
     * back to filling the cover at once */
    r->cover_pairs_cap = 2 * bricks;
    r->cover_pairs = vl_calloc(r->cover_pairs_cap, sizeof *r->cover_pairs);
    /* bands are whole blocks when the cover is filled by band, so one per block row at most */
    r->cover_bands_cap = (max_height + COVER - 1) / COVER;
    r->cover_first = vl_calloc(r->cover_bands_cap + 1, sizeof *r->cover_first);
    r->cover_band = vl_calloc(r->cover_bands_cap, sizeof *r->cover_band);
    r->visible_prefix = vl_calloc(VL_TF_ENTRIES + 1, sizeof *r->visible_prefix);
    r->rays = vl_calloc(pixels, sizeof *r->rays);
    r->shell_state = vl_calloc(pixels, sizeof *r->shell_state);
    if (!r->accum || !r->tf || !r->preint || !r->preint_scratch || !r->brick_empty ||
        !r->brick_empty_prev || !r->brick_skip || !r->brick_scratch || !r->cover ||
        !r->cover_items || !r->cover_pairs || !r->cover_first || !r->cover_band ||
        !r->visible_prefix || !r->rays || !r->shell_state) {
        vl_renderer_destroy(r);
        return VL_ERR_NOMEM;
    }
    r->vol = vol;
    r->max_width = max_width;
    r->max_height = max_height;
    *out = r;
    return VL_OK;
}

void vl_renderer_destroy(vl_renderer *r)
{
    if (!r)
        return;
    vl_free(r->shell_state);
    vl_free(r->rays);
    vl_free(r->visible_prefix);
    vl_free(r->cover);
    vl_free(r->cover_items);
    vl_free(r->cover_pairs);
    vl_free(r->cover_first);
    vl_free(r->cover_band);
    vl_free(r->brick_scratch);
    vl_free(r->brick_skip);
    vl_free(r->brick_empty_prev);
    vl_free(r->brick_empty);
    vl_free(r->preint_scratch);
    vl_free(r->preint);
    vl_free(r->tf);
    vl_free(r->accum);
    vl_free(r);
}

static int same_transfer(const vl_scene_transfer *a, const vl_scene_transfer *b)
{
    return a->unit_vox == b->unit_vox && a->n_points == b->n_points &&
           !memcmp(a->points, b->points, (size_t)a->n_points * sizeof a->points[0]);
}

static uint32_t unit_to_q30(double x)
{
    x = x < 0 ? 0 : x > 1 ? 1 : x;
    return (uint32_t)(x * VL_ONE_Q30 + 0.5);
}

/* Whether a table entry can change a pixel: any opacity or colour at all. */
static int visible_entry(const vl_tf_table *t, uint32_t i, vl_compositor m)
{
    if (m == VL_COMPOSITE_Q15_FAST) {
        const vl_tf_step16_entry *e = &t->fast16[i];
        return e->alpha_q15 != 0;
    }
    if (m == VL_COMPOSITE_Q15) {
        const vl_tf_step16_entry *e = &t->step16[i];
        return e->alpha_q15 != 0;
    }
    const vl_tf_step_entry *e = &t->step[i];
    return e->alpha_q30 || e->ca_q30[0] || e->ca_q30[1] || e->ca_q30[2];
}

/*
 * One pass of the Chebyshev distance transform along axis `axis`:
 * out(x) = min over x' of max(|x - x'|, in(x')), capped at 255. Run on the 0/255 marks
 * along x, then along y and z, it gives each brick's distance in bricks to the nearest
 * visible one, exactly (the metric is a maximum over axes, so it separates).
 */
static void chebyshev_pass(uint8_t *out, const uint8_t *in, const uint32_t n[3], int axis)
{
    size_t stride[3] = {1, n[0], (size_t)n[0] * n[1]};
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    uint32_t len = n[axis];
    for (uint32_t j = 0; j < n[v]; j++)
        for (uint32_t i = 0; i < n[u]; i++) {
            const uint8_t *li = in + i * stride[u] + j * stride[v];
            uint8_t *lo = out + i * stride[u] + j * stride[v];
            for (uint32_t x = 0; x < len; x++) {
                uint32_t best = li[x * stride[axis]];
                /* a neighbour at distance rho can only do better while rho < best */
                for (uint32_t rho = 1; rho < best && (x >= rho || x + rho < len); rho++) {
                    uint32_t m = 255;
                    if (x >= rho)
                        m = li[(x - rho) * stride[axis]];
                    if (x + rho < len && li[(x + rho) * stride[axis]] < m)
                        m = li[(x + rho) * stride[axis]];
                    uint32_t c = m > rho ? m : rho;
                    if (c < best)
                        best = c;
                }
                lo[x * stride[axis]] = (uint8_t)best;
            }
        }
}

/* brick_skip from brick_empty: 0 for a visible brick, else 1 + the number of bricks
 * around it (in every direction) that are invisible too, at most 255. */
static void skip_distances(vl_renderer *r, const uint32_t n[3])
{
    size_t count = (size_t)n[0] * n[1] * n[2];
    for (size_t i = 0; i < count; i++)
        r->brick_skip[i] = r->brick_empty[i] ? 255 : 0;
    chebyshev_pass(r->brick_scratch, r->brick_skip, n, 0);
    chebyshev_pass(r->brick_skip, r->brick_scratch, n, 1);
    chebyshev_pass(r->brick_scratch, r->brick_skip, n, 2);
    memcpy(r->brick_skip, r->brick_scratch, count);
}

/*
 * A brick is empty when every table entry its value range can reach is invisible: then
 * skipping its samples gives exactly the pixels that sampling them would (an invisible
 * sample changes neither colour nor transmittance, in every compositor). The marks are
 * recomputed every frame (a few thousand bricks), so slices written since the last frame
 * are covered; the distances only when a mark changed. Pre-integrated segments span two
 * samples, so they never skip.
 */
static void mark_empty_bricks(vl_renderer *r, vl_compositor m, int enabled)
{
    vl_bricks b = vl_volume_bricks(r->vol);
    size_t n = (size_t)b.n[0] * b.n[1] * b.n[2];
    r->ctx.brick_skip = r->brick_skip;
    r->ctx.brick_stride_y = b.n[0];
    r->ctx.brick_stride_z = (size_t)b.n[0] * b.n[1];
    r->ctx.invisible_below_q16 = 0;
    if (!enabled || m == VL_COMPOSITE_PREINT) {
        memset(r->brick_empty, 0, n);
    } else {
        uint32_t entries = m == VL_COMPOSITE_Q15_FAST ? VL_FAST_TF_ENTRIES : VL_TF_ENTRIES;
        uint32_t shift = m == VL_COMPOSITE_Q15_FAST ? VL_FAST_TF_SHIFT : VL_TF_SHIFT;
        r->visible_prefix[0] = 0;
        for (uint32_t i = 0; i < entries; i++)
            r->visible_prefix[i + 1] =
                r->visible_prefix[i] + (uint32_t)visible_entry(r->tf, i, m);
        uint32_t round = 1u << (shift - 1), first = 0;
        while (first < entries && r->visible_prefix[first + 1] == 0)
            first++;
        /* q16 looks up entry (q16 + round) >> shift: below the first visible entry's range
         * every value is invisible */
        r->ctx.invisible_below_q16 = first == entries ? 65536u : first ? (first << shift) - round : 0;
        for (size_t i = 0; i < n; i++) {
            uint32_t lo = (b.min_q16[i] + round) >> shift, hi = (b.max_q16[i] + round) >> shift;
            r->brick_empty[i] = r->visible_prefix[hi + 1] == r->visible_prefix[lo];
        }
    }
    if (r->brick_skip_valid && !memcmp(r->brick_empty, r->brick_empty_prev, n))
        return;
    skip_distances(r, b.n);
    memcpy(r->brick_empty_prev, r->brick_empty, n);
    r->brick_skip_valid = 1;
}

/* Item it's brick taken in by the blocks i0 .. i1, j0 .. j1 (within its footprint). */
static void cover_apply(vl_renderer *r, const struct cover_item_s *it, uint32_t i0, uint32_t i1,
                        uint32_t j0, uint32_t j1)
{
    const struct cover_frame_s *f = &r->cover_frame;
    /* the screen offsets of block (i0, j0)'s centre from the brick's */
    double du = ((i0 * COVER + 0.5 * (COVER - 1)) + 0.5 - 0.5 * r->rs.width) * r->setup.cam.pixel - it->sx;
    double dv = (0.5 * r->rs.height - (j0 * COVER + 0.5 * (COVER - 1)) - 0.5) * r->setup.cam.pixel - it->sy;
    vl_cover_brick cb = {{0}, f->di, f->dj, f->h_f, f->reach, it->depth, f->slack, i0, i1, j0, j1};
    for (int a = 0; a < 3; a++)
        cb.g00[a] = -(du * f->k_r[a] + dv * f->k_u[a]);
    r->backend->cover_brick(r->cover, r->cover_w, &cb);
}

/* Block rows j0 .. j1 emptied, then taking in the items list[0 .. n - 1] (all of them,
 * in order, without a list). */
static void cover_rows(vl_renderer *r, const uint32_t *list, size_t n, uint32_t j0, uint32_t j1)
{
    for (size_t i = (size_t)j0 * r->cover_w; i < (size_t)(j1 + 1) * r->cover_w; i++) {
        r->cover[i].t0 = HUGE_VALF;
        r->cover[i].t1 = -HUGE_VALF;
    }
    for (size_t k = 0; k < n; k++) {
        const struct cover_item_s *it = &r->cover_items[list ? list[k] : k];
        uint32_t b0 = it->j0 > j0 ? it->j0 : j0, b1 = it->j1 < j1 ? it->j1 : j1;
        if (b0 <= b1)
            cover_apply(r, it, it->i0, it->i1, b0, b1);
    }
}

/* Fills the band of tile row ty if no thread has taken it yet; 0 if one had. */
static int cover_claim(vl_renderer *r, uint32_t ty)
{
    int expected = 0;
    if (!atomic_compare_exchange_strong_explicit(&r->cover_band[ty], &expected, 1,
                                                 memory_order_acquire, memory_order_relaxed))
        return 0;
    uint32_t per = r->tile / COVER, rows = (r->rs.height + COVER - 1) / COVER;
    uint32_t j0 = ty * per, j1 = j0 + per - 1 < rows ? j0 + per - 1 : rows - 1;
    cover_rows(r, r->cover_pairs + r->cover_first[ty], r->cover_first[ty + 1] - r->cover_first[ty],
               j0, j1);
    atomic_store_explicit(&r->cover_band[ty], 2, memory_order_release);
    return 1;
}

/* Before a tile of tile row ty: its band filled (by this thread, or waited for), then the
 * next band, if nobody has taken it, while the other threads render this one. */
static void cover_bands(vl_renderer *r, uint32_t ty)
{
    if (!r->cover_by_band)
        return;
    if (atomic_load_explicit(&r->cover_band[ty], memory_order_acquire) != 2 && !cover_claim(r, ty))
        while (atomic_load_explicit(&r->cover_band[ty], memory_order_acquire) != 2)
            ; /* another thread is filling it: a sixteenth of a frame's cover, or so */
    if (ty + 1 < r->tiles_y &&
        atomic_load_explicit(&r->cover_band[ty + 1], memory_order_relaxed) == 0)
        cover_claim(r, ty + 1);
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
static void compute_cover(vl_renderer *r)
{
    uint32_t cw = (r->rs.width + COVER - 1) / COVER, ch = (r->rs.height + COVER - 1) / COVER;
    vl_bricks b = vl_volume_bricks(r->vol);
    size_t n = (size_t)b.n[0] * b.n[1] * b.n[2], visible = 0;
    r->cover_w = cover_stride(r->rs.width);
    r->cover_on = 0;
    r->cover_by_band = 0;
    if (r->setup.cam.projection != VL_ORTHOGRAPHIC)
        return;
    for (size_t i = 0; i < n; i++)
        visible += r->brick_skip[i] == 0;
    if (visible * 2 > n)
        return;
    const double *sp = vl_volume_spacing(r->vol);
    struct cover_frame_s *f = &r->cover_frame;
    double half = 0.5 * (double)(1u << VL_BRICK_SHIFT), ex = 0, ey = 0;
    f->reach = 0;
    for (int a = 0; a < 3; a++) {
        ex += half * sp[a] * fabs(r->setup.cam.right[a]);
        ey += half * sp[a] * fabs(r->setup.cam.up[a]);
        f->reach += half * sp[a] * fabs(r->setup.cam.forward[a]);
    }
    ex = ex / r->setup.cam.pixel + 1.0;
    ey = ey / r->setup.cam.pixel + 1.0;
    /* g_a per unit of du and dv, and h_a / |f_a| with the spread over a block */
    double span = 0.5 * (COVER - 1) * r->setup.cam.pixel;
    for (int a = 0; a < 3; a++) {
        double fa = r->setup.cam.forward[a];
        int across = fabs(fa) < 1e-6;
        f->k_r[a] = across ? 0 : r->setup.cam.right[a] / fa;
        f->k_u[a] = across ? 0 : r->setup.cam.up[a] / fa;
        f->h_f[a] = across ? HUGE_VAL
                           : half * sp[a] / fabs(fa) + (fabs(f->k_r[a]) + fabs(f->k_u[a])) * span;
    }
    f->slack = r->setup.cam.vox_len;
    f->block = COVER * r->setup.cam.pixel;
    for (int a = 0; a < 3; a++) {
        f->di[a] = -f->block * f->k_r[a];
        f->dj[a] = f->block * f->k_u[a]; /* rows run down, up runs up */
    }
    /* A brick's centre is padded index 8i + 4 on each axis, physical (u - 0.5) * spacing:
     * its place on the screen and in depth is brick 0's plus i times a step per axis. */
    double base[3] = {0, 0, 0}, step[3][3];
    for (int a = 0; a < 3; a++) {
        double rel = (half - 0.5) * sp[a] - r->setup.cam.eye[a], d = (double)(1u << VL_BRICK_SHIFT) * sp[a];
        base[0] += rel * r->setup.cam.right[a];
        base[1] += rel * r->setup.cam.up[a];
        base[2] += rel * r->setup.cam.forward[a];
        step[a][0] = d * r->setup.cam.right[a];
        step[a][1] = d * r->setup.cam.up[a];
        step[a][2] = d * r->setup.cam.forward[a];
    }
    double inv_pixel = 1.0 / r->setup.cam.pixel;
    size_t items = 0;
    for (uint32_t z = 0; z < b.n[2]; z++)
        for (uint32_t y = 0; y < b.n[1]; y++)
            for (uint32_t x = 0; x < b.n[0]; x++) {
                if (r->brick_skip[x + (size_t)b.n[0] * (y + (size_t)b.n[1] * z)])
                    continue;
                double sx = base[0] + x * step[0][0] + y * step[1][0] + z * step[2][0];
                double sy = base[1] + x * step[0][1] + y * step[1][1] + z * step[2][1];
                double depth = base[2] + x * step[0][2] + y * step[1][2] + z * step[2][2];
                double px = sx * inv_pixel - 0.5 + 0.5 * r->rs.width;
                double py = 0.5 * r->rs.height - 0.5 - sy * inv_pixel;
                double x0 = vl_floor_fast((px - ex) / COVER), x1 = vl_floor_fast((px + ex) / COVER);
                double y0 = vl_floor_fast((py - ey) / COVER), y1 = vl_floor_fast((py + ey) / COVER);
                if (x1 < 0 || y1 < 0 || x0 >= cw || y0 >= ch)
                    continue;
                struct cover_item_s *it = &r->cover_items[items++];
                it->sx = sx, it->sy = sy, it->depth = depth;
                it->i0 = x0 < 0 ? 0 : (uint32_t)x0, it->j0 = y0 < 0 ? 0 : (uint32_t)y0;
                it->i1 = x1 >= cw ? cw - 1 : (uint32_t)x1, it->j1 = y1 >= ch ? ch - 1 : (uint32_t)y1;
            }
    r->cover_on = 1;
    /* each band's list: counted, then filled */
    uint32_t per = r->tile / COVER, bands = r->tiles_y;
    int by_band = r->tile % COVER == 0 && bands <= r->cover_bands_cap;
    if (by_band) {
        memset(r->cover_first, 0, (bands + 1) * sizeof *r->cover_first);
        for (size_t k = 0; k < items; k++)
            for (uint32_t t = r->cover_items[k].j0 / per; t <= r->cover_items[k].j1 / per; t++)
                r->cover_first[t + 1]++;
        for (uint32_t t = 0; t < bands; t++)
            r->cover_first[t + 1] += r->cover_first[t];
    }
    if (!by_band || r->cover_first[bands] > r->cover_pairs_cap) {
        cover_rows(r, NULL, items, 0, ch - 1);
        return;
    }
    for (size_t k = 0; k < items; k++) {
        const struct cover_item_s *it = &r->cover_items[k];
        for (uint32_t t = it->j0 / per; t <= it->j1 / per; t++)
            r->cover_pairs[r->cover_first[t]++] = (uint32_t)k;
    }
    /* the fill moved each band's start to the next one's: back by one band */
    for (uint32_t t = bands; t > 0; t--)
        r->cover_first[t] = r->cover_first[t - 1];
    r->cover_first[0] = 0;
    for (uint32_t t = 0; t < bands; t++)
        atomic_store_explicit(&r->cover_band[t], 0, memory_order_relaxed);
    r->cover_by_band = 1;
}

/* Whether pixel (x, y)'s ray may see anything at all. */
static int covered(const vl_renderer *r, uint32_t x, uint32_t y)
{
    return vl_cover_covers(&r->setup.cover, x, y);
}

/* The kind of loop for render settings rs: the sampler and compositor from the preset,
 * chunks where the backend has a sampler for them and grey where the table is, except
 * where the kind cannot use them (pre-integrated segments, back to front). */
static vl_loop_kind loop_kind(const vl_scene_render *rs, const vl_backend *b, int grey_table)
{
    vl_loop_kind k;
    k.order = rs->order;
    k.sampler = rs->interpolation == VL_NEAREST ? VL_SAMPLE_NEAREST
                : rs->precision == VL_PRECISION_FAST ? VL_SAMPLE_TRILINEAR_Q8
                                                      : VL_SAMPLE_TRILINEAR;
    k.compositor = rs->preintegrated ? VL_COMPOSITE_PREINT
                   : rs->precision == VL_PRECISION_FAST ? VL_COMPOSITE_Q15_FAST
                   : rs->precision == VL_PRECISION_BALANCED ? VL_COMPOSITE_Q15
                                                            : VL_COMPOSITE_Q30;
    int plain = k.compositor == VL_COMPOSITE_PREINT || k.order == VL_BACK_TO_FRONT;
    k.chunked = !plain && b->chunk[k.sampler][0] != NULL;
    k.grey = !plain && grey_table;
    return k;
}

int vl_renderer_prepare(vl_renderer *r, const vl_scene *s)
{
    const vl_scene_render *rs = &s->render;
    if (rs->width > r->max_width || rs->height > r->max_height || !rs->tile ||
        !(s->volume.slope > 0) || !isfinite(s->volume.intercept) ||
        !(rs->step_vox > 0) || !(s->transfer.unit_vox > 0) ||
        !(rs->termination >= 0 && rs->termination < 1))
        return VL_ERR_ARG;
    const uint32_t *dims = vl_volume_dims(r->vol);
    const double *sp = vl_volume_spacing(r->vol);
    vl_camera cam;
    int rc = vl_camera_setup(&cam, &s->camera, dims, sp, rs->width, rs->height);
    if (rc)
        return rc;
    r->rs = *rs;
    r->tile = rs->tile;
    r->tiles_x = (rs->width + rs->tile - 1) / rs->tile;
    r->tiles_y = (rs->height + rs->tile - 1) / rs->tile;
    r->ctx.vox = vl_volume_voxels(r->vol);
    vl_setup_frame_init(&r->setup, &cam, r->ctx.vox.dims, sp, rs->step_vox, rs->jitter);
    r->ctx.steps.valid = 0;
    if (cam.projection == VL_ORTHOGRAPHIC)
        vl_chunk_steps_set(&r->ctx.steps, r->setup.dir_step_q32, r->ctx.vox.stride_y,
                           r->ctx.vox.stride_z);

    /* the transfer function speaks data units: slope * stored + intercept */
    vl_value_map map = vl_volume_map(r->vol);
    map.offset = s->volume.slope * map.offset + s->volume.intercept;
    map.scale *= s->volume.slope;
    int tf_changed = !r->tf_valid || !same_transfer(&r->tf_source, &s->transfer) ||
                     map.offset != r->tf_map.offset || map.scale != r->tf_map.scale;
    if (tf_changed || r->tf->step_vox != rs->step_vox) {
        vl_tf_table_build(r->tf, &s->transfer, map, rs->step_vox);
        r->tf_source = s->transfer;
        r->tf_map = map;
        r->tf_valid = 1;
        if (tf_changed)
            r->preint_valid = 0;
    }
    if (rs->preintegrated && (!r->preint_valid || r->preint_step != rs->step_vox)) {
        vl_tf_preint_build(r->preint, r->preint_scratch, &s->transfer, map, rs->step_vox);
        r->preint_step = rs->step_vox;
        r->preint_valid = 1;
    }

    r->backend = vl_backend_choose(rs->simd);
    vl_loop_kind kind = loop_kind(rs, r->backend, r->tf->grey);
    const vl_loops *loops = vl_loops_find(kind);
    if (!loops || (rs->algorithm == VL_SHELLS && !loops->shells))
        return VL_ERR_UNSUPPORTED; /* shells composite front to back only */
    r->loop = loops->ray;
    r->group_loop = loops->group;
    r->shells = rs->algorithm == VL_SHELLS ? loops->shells : NULL;
    r->ctx.chunk[0] = r->backend->chunk[kind.sampler][0];
    r->ctx.chunk[1] = r->backend->chunk[kind.sampler][1];
    r->ctx.tf = r->tf;
    r->ctx.preint = r->preint;
    r->ctx.t_stop_q30 = (uint32_t)(rs->termination * VL_ONE_Q30);
    for (int c = 0; c < 3; c++)
        r->ctx.background_q30[c] = unit_to_q30(rs->background[c]);
    mark_empty_bricks(r, kind.compositor, rs->skip_empty);
    compute_cover(r);
    r->setup.cover.blocks = r->cover;
    r->setup.cover.stride = r->cover_w;
    r->setup.cover.on = r->cover_on;
    return VL_OK;
}

uint32_t vl_renderer_tile_count(const vl_renderer *r)
{
    return r->tiles_x * r->tiles_y;
}

vl_area vl_renderer_tile_area(const vl_renderer *r, uint32_t tile)
{
    vl_area a;
    a.x = (tile % r->tiles_x) * r->tile;
    a.y = (tile / r->tiles_x) * r->tile;
    a.width = r->rs.width - a.x < r->tile ? r->rs.width - a.x : r->tile;
    a.height = r->rs.height - a.y < r->tile ? r->rs.height - a.y : r->tile;
    return a;
}

/* Tiles are stored band by band: the bands above, then the tiles to the left in this band. */
static vl_accum *tile_accum(const vl_renderer *r, const vl_area *a)
{
    return r->accum + (size_t)a->y * r->rs.width + (size_t)a->x * a->height;
}

static void background_pixel(const vl_renderer *r, vl_accum *acc)
{
    for (int c = 0; c < 3; c++)
        acc->c_q30[c] = r->ctx.background_q30[c];
    acc->t_q30 = VL_ONE_Q30;
}

/* Above every mask of VL_SETUP_LANES_MAX lanes' hits (16 is one: lane 4 alone). */
#define NO_LANES (1u << VL_SETUP_LANES_MAX)

/* Pixels x .. x + lanes - 1 of row y in tile a set up at once where the backend can (the
 * widest of its set-ups that fits in the row): a bit per pixel that casts a ray
 * (covered, and hitting the box), *lanes of them; or NO_LANES where they are to be set
 * up one by one. ray has room for VL_SETUP_LANES_MAX. */
static unsigned lanes_setup(const vl_renderer *r, const vl_area *a, uint32_t x, uint32_t y,
                            vl_ray_fx *const ray[VL_SETUP_LANES_MAX], unsigned *lanes)
{
    if (!r->setup.lanes_ok)
        return NO_LANES;
    const vl_setup_lanes *sl = r->backend->setup_lanes;
    int w = 0;
    while (w < 2 && sl[w].lanes && x + sl[w].lanes > a->width)
        w++;
    if (w == 2 || !sl[w].lanes)
        return NO_LANES;
    *lanes = sl[w].lanes;
    unsigned cover = 0;
    if ((a->x + x) % COVER == 0 && *lanes % COVER == 0) { /* a block at a time */
        for (unsigned l = 0; l < *lanes; l += COVER)
            cover |= (covered(r, a->x + x + l, a->y + y) ? (1u << COVER) - 1 : 0u) << l;
    } else {
        for (unsigned l = 0; l < *lanes; l++)
            cover |= (unsigned)covered(r, a->x + x + l, a->y + y) << l;
    }
    if (!cover)
        return 0;
    return cover & sl[w].fn(&r->setup, a->x + x, a->y + y, ray);
}

/* Every ray of a tile, laid out like its accumulators; a miss has no samples. */
static vl_ray_fx *tile_rays(vl_renderer *r, const vl_area *a, const vl_accum *acc)
{
    vl_ray_fx *rays = r->rays + (acc - r->accum);
    for (uint32_t y = 0, i = 0; y < a->height; y++)
        for (uint32_t x = 0; x < a->width;) {
            vl_ray_fx *run[8]; /* (those past the tile's end are never written) */
            for (uint32_t l = 0; l < 8; l++)
                run[l] = &rays[i + (x + l < a->width ? l : 0)];
            unsigned lanes, hits = lanes_setup(r, a, x, y, run, &lanes);
            if (hits != NO_LANES) {
                for (unsigned l = 0; l < lanes; l++)
                    if (!(hits >> l & 1))
                        vl_ray_none(&rays[i + l]);
                x += lanes, i += lanes;
                continue;
            }
            if (!covered(r, a->x + x, a->y + y) || !r->backend->setup_ray(&r->setup, a->x + x, a->y + y, &rays[i]))
                vl_ray_none(&rays[i]);
            x++, i++;
        }
    return rays;
}

static uint64_t render_tile_shells(vl_renderer *r, const vl_area *a)
{
    vl_accum *acc = tile_accum(r, a);
    size_t offset = (size_t)(acc - r->accum), n = (size_t)a->width * a->height;
    vl_ray_fx *rays = tile_rays(r, a, acc);
    return r->shells(&r->ctx, rays, (uint32_t)n, r->shell_state + offset, acc);
}

uint64_t vl_renderer_render_tile(vl_renderer *r, uint32_t tile)
{
    vl_area a = vl_renderer_tile_area(r, tile);
    cover_bands(r, tile / r->tiles_x);
    if (r->shells)
        return render_tile_shells(r, &a);
    vl_accum *acc = tile_accum(r, &a), *held_acc[VL_GROUP];
    uint64_t taken = 0;
    /* rays waiting for a full group, in slots the next pixels' set-up leaves alone */
    vl_ray_fx slot[VL_GROUP + 7];
    const vl_ray_fx *held_ray[VL_GROUP];
    int held = 0;
    for (uint32_t y = 0; y < a.height; y++)
        for (uint32_t x = 0; x < a.width;) {
            vl_ray_fx *free_slot[8];
            for (int i = 0, n = 0; n < 8; i++) {
                int busy = 0;
                for (int k = 0; k < held; k++)
                    busy |= held_ray[k] == &slot[i];
                if (!busy)
                    free_slot[n++] = &slot[i];
            }
            unsigned lanes, hits = lanes_setup(r, &a, x, y, free_slot, &lanes);
            if (hits == NO_LANES) {
                hits = covered(r, a.x + x, a.y + y) && r->backend->setup_ray(&r->setup, a.x + x, a.y + y, free_slot[0]);
                lanes = 1;
            }
            for (unsigned l = 0; l < lanes; l++, x++, acc++) {
                if (!(hits >> l & 1)) {
                    background_pixel(r, acc);
                } else if (!r->group_loop) {
                    taken += r->loop(&r->ctx, free_slot[l], acc);
                } else {
                    held_ray[held] = free_slot[l];
                    held_acc[held++] = acc;
                    if (held == VL_GROUP) {
                        taken += r->group_loop(&r->ctx, held_ray, held_acc);
                        held = 0;
                    }
                }
            }
        }
    for (int k = 0; k < held; k++)
        taken += r->loop(&r->ctx, held_ray[k], held_acc[k]);
    return taken;
}

int vl_renderer_setup_plain(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray)
{
    return vl_setup_ray_plain(&r->setup, x, y, ray, 1);
}

int vl_renderer_setup_whole(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray)
{
    return vl_setup_ray_plain(&r->setup, x, y, ray, 0);
}

int vl_renderer_covered(const vl_renderer *r, uint32_t x, uint32_t y)
{
    return covered(r, x, y);
}

void vl_renderer_cover_tiles(vl_renderer *r)
{
    for (uint32_t ty = 0; ty < r->tiles_y; ty++)
        cover_bands(r, ty);
}

int vl_renderer_brick_visible(const vl_renderer *r, const int64_t p_q32[3])
{
    size_t b = (size_t)(p_q32[0] >> (32 + VL_BRICK_SHIFT)) +
               (size_t)(p_q32[1] >> (32 + VL_BRICK_SHIFT)) * r->ctx.brick_stride_y +
               (size_t)(p_q32[2] >> (32 + VL_BRICK_SHIFT)) * r->ctx.brick_stride_z;
    return r->ctx.brick_skip[b] == 0;
}

/* The backend's set-up of `lanes` pixels at once, where it has one and the frame allows. */
static int setup_lanes_hook(const vl_renderer *r, unsigned lanes, uint32_t x, uint32_t y,
                            vl_ray_fx *const ray[])
{
    for (int w = 0; w < 2 && r->setup.lanes_ok; w++)
        if (r->backend->setup_lanes[w].lanes == lanes)
            return (int)r->backend->setup_lanes[w].fn(&r->setup, x, y, ray);
    return -1;
}

int vl_renderer_setup_quad(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[4])
{
    return setup_lanes_hook(r, 4, x, y, ray);
}

int vl_renderer_setup_eight(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[8])
{
    return setup_lanes_hook(r, 8, x, y, ray);
}

uint64_t vl_renderer_nominal_samples(const vl_renderer *r)
{
    uint64_t n = 0;
    vl_ray_fx ray;
    for (uint32_t y = 0; y < r->rs.height; y++)
        for (uint32_t x = 0; x < r->rs.width; x++)
            if (vl_setup_ray_plain(&r->setup, x, y, &ray, 0))
                n += ray.n + (ray.end_len_q16[0] != 0) + (ray.end_len_q16[1] != 0);
    return n;
}

const vl_accum *vl_renderer_pixel(const vl_renderer *r, uint32_t x, uint32_t y)
{
    vl_area a = vl_renderer_tile_area(r, (y / r->tile) * r->tiles_x + x / r->tile);
    return tile_accum(r, &a) + (size_t)(y - a.y) * a.width + (x - a.x);
}

void vl_renderer_read_float(const vl_renderer *r, float *rgb)
{
    for (uint32_t y = 0; y < r->rs.height; y++)
        for (uint32_t x = 0; x < r->rs.width; x++) {
            const vl_accum *p = vl_renderer_pixel(r, x, y);
            for (int c = 0; c < 3; c++)
                *rgb++ = (float)((double)p->c_q30[c] / VL_ONE_Q30);
        }
}

int vl_renderer_dither(const vl_renderer *r)
{
    return r->rs.dither;
}
