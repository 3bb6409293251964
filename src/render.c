/* The renderer: per-frame preparation, per-pixel ray setup, tiles and their accumulators. */
#include <math.h>
#include <stdatomic.h>
#include <string.h>
#include "render.h"
#include "camera.h"
#include "raycast.h"
#include "render_internal.h"
#include "tf.h"
#include "vl_alloc.h"
#include "vl_error.h"
#include "vl_fixed.h"

#if defined(__x86_64__) && !defined(VL_NO_AVX2)
#include <immintrin.h>
#define VL_SETUP_AVX2 1
#define SETUP_AVX2 __attribute__((target("avx2"), always_inline)) static inline
#endif

#define COVER 4

/* Blocks per row of the cover for an image width: whole groups of four, which the AVX2
 * cover reads and writes at once. */
static uint32_t cover_stride(uint32_t width)
{
    return ((width + COVER - 1) / COVER + 3) & ~3u;
}

typedef struct {
    float t0, t1;
} vl_cover_block;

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

    vl_camera cam;
    vl_scene_render rs;
    uint32_t tile, tiles_x, tiles_y;
    double step_phys;
    /* per-frame constants of the ray setup: reciprocals, and an orthographic camera's
     * direction, whose step and clipping terms every ray shares */
    double inv_spacing[3], inv_step, inv_vox_len;
    double inv_dir[3];
    int64_t dir_step_q32[3];
    uint32_t dir_run_r[3];
    vl_loop_ctx ctx;
    vl_ray_loop loop;
    vl_ray_group_loop group_loop; /* front to back: VL_GROUP rays at a time */
    int setup_avx2;             /* rays set up with AVX2 (the same bits) */
    int setup4;                 /* and four at once (orthographic, no zero direction component) */
    int setup8;                 /* and eight at once (the same, on CPUs with AVX-512) */
    double index_hi[4], index_inv[4]; /* per axis (a fourth lane idle): the padded box's
                                       * upper index dims + 0.5, and 1 / spacing */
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

/* floor() and ceil() without a library call (exact: below 2^52 the conversion is exact,
 * and beyond it every double is an integer already). */
static double floor_fast(double x)
{
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0))
        return x;
    double t = (double)(int64_t)x;
    return t > x ? t - 1 : t;
}

/* The larger and smaller of two numbers, neither NaN (one instruction each). */
static inline double fmax_fast(double a, double b)
{
    return a > b ? a : b;
}

static inline double fmin_fast(double a, double b)
{
    return a < b ? a : b;
}

static double ceil_fast(double x)
{
    return -floor_fast(-x);
}

static void direction_terms(const vl_renderer *r, const double d[3], int64_t step_q32[3],
                            uint32_t run_r[3], double inv_d[3]);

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

/* What the blocks of the cover need of one brick: g_a (see compute_cover) at block (i0,
 * j0) and its change from block to block along a row (di) and a column (dj), the half
 * depths h_a (with the spread), the brick's reach and depth, and the blocks i0 .. i1,
 * j0 .. j1 its footprint touches. */
typedef struct {
    double g00[3];
    const double *di, *dj, *h_f;
    double reach, depth, slack;
    uint32_t i0, i1, j0, j1;
} cover_brick;

/* Those blocks take in the brick's depths where their rays can meet it. */
static void cover_brick_plain(vl_cover_block *cover, uint32_t stride, const cover_brick *b)
{
    for (uint32_t j = b->j0; j <= b->j1; j++) {
        vl_cover_block *c = cover + (size_t)j * stride;
        double kj = (double)(j - b->j0), g0[3];
        for (int a = 0; a < 3; a++)
            g0[a] = b->g00[a] + kj * b->dj[a];
        for (uint32_t i = b->i0; i <= b->i1; i++) {
            double ki = (double)(i - b->i0), lo = -b->reach, hi = b->reach;
            for (int a = 0; a < 3; a++) {
                double g = g0[a] + ki * b->di[a];
                lo = fmax_fast(lo, g - b->h_f[a]);
                hi = fmin_fast(hi, g + b->h_f[a]);
            }
            /* none where no ray of the block meets the brick; float rounding is far
             * inside the voxel of slack */
            int meets = lo <= hi;
            float t0 = meets ? (float)(b->depth + lo - b->slack) : HUGE_VALF;
            float t1 = meets ? (float)(b->depth + hi + b->slack) : -HUGE_VALF;
            c[i].t0 = t0 < c[i].t0 ? t0 : c[i].t0;
            c[i].t1 = t1 > c[i].t1 ? t1 : c[i].t1;
        }
    }
}

#if VL_SETUP_AVX2
/* The same four blocks at a time, the same operations lane by lane (so the same cover),
 * on aligned groups of four (lanes outside i0 .. i1 change nothing). A sparse view's
 * cover takes in some 170 K brick-block pairs a frame. */
__attribute__((target("avx2"))) static void cover_brick_avx2(vl_cover_block *cover,
                                                           uint32_t stride, const cover_brick *b)
{
    const __m256d reach = _mm256_set1_pd(b->reach), depth = _mm256_set1_pd(b->depth);
    const __m256d slack = _mm256_set1_pd(b->slack), inf = _mm256_set1_pd(HUGE_VAL);
    const __m256d lane = _mm256_setr_pd(0, 1, 2, 3), last = _mm256_set1_pd((double)(b->i1 - b->i0));
    __m256d di[3], h[3];
    for (int a = 0; a < 3; a++) {
        di[a] = _mm256_set1_pd(b->di[a]);
        h[a] = _mm256_set1_pd(b->h_f[a]);
    }
    for (uint32_t j = b->j0; j <= b->j1; j++) {
        vl_cover_block *c = cover + (size_t)j * stride;
        double kj = (double)(j - b->j0);
        __m256d g0[3];
        for (int a = 0; a < 3; a++)
            g0[a] = _mm256_set1_pd(b->g00[a] + kj * b->dj[a]);
        for (uint32_t i = b->i0 & ~3u; i <= b->i1; i += 4) {
            __m256d ki = _mm256_add_pd(_mm256_set1_pd((double)i - (double)b->i0), lane);
            __m256d lo = _mm256_sub_pd(_mm256_setzero_pd(), reach), hi = reach;
            for (int a = 0; a < 3; a++) {
                __m256d g = _mm256_add_pd(g0[a], _mm256_mul_pd(ki, di[a]));
                lo = _mm256_max_pd(lo, _mm256_sub_pd(g, h[a]));
                hi = _mm256_min_pd(hi, _mm256_add_pd(g, h[a]));
            }
            __m256d in_row = _mm256_and_pd(_mm256_cmp_pd(ki, _mm256_setzero_pd(), _CMP_GE_OQ),
                                           _mm256_cmp_pd(ki, last, _CMP_LE_OQ));
            __m256d meets = _mm256_and_pd(in_row, _mm256_cmp_pd(lo, hi, _CMP_LE_OQ));
            __m128 t0 = _mm256_cvtpd_ps(_mm256_blendv_pd(inf, _mm256_sub_pd(_mm256_add_pd(depth, lo), slack), meets));
            __m128 t1 = _mm256_cvtpd_ps(_mm256_blendv_pd(_mm256_sub_pd(_mm256_setzero_pd(), inf),
                                                         _mm256_add_pd(_mm256_add_pd(depth, hi), slack), meets));
            /* blocks i .. i + 3 as t0 t1 pairs (rows have whole groups of four) */
            __m256 v = _mm256_set_m128(_mm_unpackhi_ps(t0, t1), _mm_unpacklo_ps(t0, t1));
            float *at = &c[i].t0;
            __m256 old = _mm256_loadu_ps(at);
            _mm256_storeu_ps(at, _mm256_blend_ps(_mm256_min_ps(v, old), _mm256_max_ps(v, old), 0xaa));
        }
    }
}
#endif

/* Item it's brick taken in by the blocks i0 .. i1, j0 .. j1 (within its footprint). */
static void cover_apply(vl_renderer *r, const struct cover_item_s *it, uint32_t i0, uint32_t i1,
                        uint32_t j0, uint32_t j1)
{
    const struct cover_frame_s *f = &r->cover_frame;
    /* the screen offsets of block (i0, j0)'s centre from the brick's */
    double du = ((i0 * COVER + 0.5 * (COVER - 1)) + 0.5 - 0.5 * r->rs.width) * r->cam.pixel - it->sx;
    double dv = (0.5 * r->rs.height - (j0 * COVER + 0.5 * (COVER - 1)) - 0.5) * r->cam.pixel - it->sy;
    cover_brick cb = {{0}, f->di, f->dj, f->h_f, f->reach, it->depth, f->slack, i0, i1, j0, j1};
    for (int a = 0; a < 3; a++)
        cb.g00[a] = -(du * f->k_r[a] + dv * f->k_u[a]);
#if VL_SETUP_AVX2
    if (r->setup_avx2) {
        cover_brick_avx2(r->cover, r->cover_w, &cb);
        return;
    }
#endif
    cover_brick_plain(r->cover, r->cover_w, &cb);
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
    if (r->cam.projection != VL_ORTHOGRAPHIC)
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
        ex += half * sp[a] * fabs(r->cam.right[a]);
        ey += half * sp[a] * fabs(r->cam.up[a]);
        f->reach += half * sp[a] * fabs(r->cam.forward[a]);
    }
    ex = ex / r->cam.pixel + 1.0;
    ey = ey / r->cam.pixel + 1.0;
    /* g_a per unit of du and dv, and h_a / |f_a| with the spread over a block */
    double span = 0.5 * (COVER - 1) * r->cam.pixel;
    for (int a = 0; a < 3; a++) {
        double fa = r->cam.forward[a];
        int across = fabs(fa) < 1e-6;
        f->k_r[a] = across ? 0 : r->cam.right[a] / fa;
        f->k_u[a] = across ? 0 : r->cam.up[a] / fa;
        f->h_f[a] = across ? HUGE_VAL
                           : half * sp[a] / fabs(fa) + (fabs(f->k_r[a]) + fabs(f->k_u[a])) * span;
    }
    f->slack = r->cam.vox_len;
    f->block = COVER * r->cam.pixel;
    for (int a = 0; a < 3; a++) {
        f->di[a] = -f->block * f->k_r[a];
        f->dj[a] = f->block * f->k_u[a]; /* rows run down, up runs up */
    }
    /* A brick's centre is padded index 8i + 4 on each axis, physical (u - 0.5) * spacing:
     * its place on the screen and in depth is brick 0's plus i times a step per axis. */
    double base[3] = {0, 0, 0}, step[3][3];
    for (int a = 0; a < 3; a++) {
        double rel = (half - 0.5) * sp[a] - r->cam.eye[a], d = (double)(1u << VL_BRICK_SHIFT) * sp[a];
        base[0] += rel * r->cam.right[a];
        base[1] += rel * r->cam.up[a];
        base[2] += rel * r->cam.forward[a];
        step[a][0] = d * r->cam.right[a];
        step[a][1] = d * r->cam.up[a];
        step[a][2] = d * r->cam.forward[a];
    }
    double inv_pixel = 1.0 / r->cam.pixel;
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
                double x0 = floor_fast((px - ex) / COVER), x1 = floor_fast((px + ex) / COVER);
                double y0 = floor_fast((py - ey) / COVER), y1 = floor_fast((py + ey) / COVER);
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
    if (!r->cover_on)
        return 1;
    const vl_cover_block *c = &r->cover[(size_t)(y / COVER) * r->cover_w + x / COVER];
    return c->t0 <= c->t1;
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
    int rc = vl_camera_setup(&r->cam, &s->camera, dims, vl_volume_spacing(r->vol), rs->width,
                             rs->height);
    if (rc)
        return rc;
    r->rs = *rs;
    r->tile = rs->tile;
    r->tiles_x = (rs->width + rs->tile - 1) / rs->tile;
    r->tiles_y = (rs->height + rs->tile - 1) / rs->tile;
    r->step_phys = rs->step_vox * r->cam.vox_len;
    const double *sp = vl_volume_spacing(r->vol);
    for (int a = 0; a < 3; a++)
        r->inv_spacing[a] = 1.0 / sp[a];
    r->inv_step = 1.0 / r->step_phys;
    r->inv_vox_len = 1.0 / r->cam.vox_len;
    r->ctx.steps.valid = 0;
    if (r->cam.projection == VL_ORTHOGRAPHIC) {
        direction_terms(r, r->cam.forward, r->dir_step_q32, r->dir_run_r, r->inv_dir);
        vl_voxels vox = vl_volume_voxels(r->vol);
        vl_chunk_steps_set(&r->ctx.steps, r->dir_step_q32, vox.stride_y, vox.stride_z);
    }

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

    vl_loop_kind kind;
    kind.back_to_front = rs->order == VL_BACK_TO_FRONT;
    kind.simd = rs->simd;
    kind.grey = r->tf->grey;
    kind.sampler = rs->interpolation == VL_NEAREST ? VL_SAMPLE_NEAREST
                   : rs->precision == VL_PRECISION_FAST ? VL_SAMPLE_TRILINEAR_Q8
                                                         : VL_SAMPLE_TRILINEAR;
    kind.compositor = rs->preintegrated ? VL_COMPOSITE_PREINT
                      : rs->precision == VL_PRECISION_FAST ? VL_COMPOSITE_Q15_FAST
                      : rs->precision == VL_PRECISION_BALANCED ? VL_COMPOSITE_Q15
                                                               : VL_COMPOSITE_Q30;
    r->loop = vl_raycast_loop(kind);
    r->group_loop = vl_raycast_group_loop(kind);
    r->shells = rs->algorithm == VL_SHELLS ? vl_shells_loop(kind) : NULL;
    if (!r->loop || (rs->algorithm == VL_SHELLS && !r->shells))
        return VL_ERR_UNSUPPORTED; /* shells composite front to back only */

    r->ctx.vox = vl_volume_voxels(r->vol);
    r->ctx.wide = rs->simd == 1 && vl_simd_wide_available();
    r->setup_avx2 = rs->simd && vl_simd_available();
    r->setup4 = r->setup_avx2 && r->cam.projection == VL_ORTHOGRAPHIC && r->cam.forward[0] != 0 &&
                r->cam.forward[1] != 0 && r->cam.forward[2] != 0;
    r->setup8 = r->setup4 && rs->simd == 1 && vl_simd_wide_available();
    for (int a = 0; a < 4; a++) {
        r->index_hi[a] = a < 3 ? r->ctx.vox.dims[a] + 0.5 : 0.5;
        r->index_inv[a] = a < 3 ? r->inv_spacing[a] : 0;
    }
    r->ctx.tf = r->tf;
    r->ctx.preint = r->preint;
    r->ctx.t_stop_q30 = (uint32_t)(rs->termination * VL_ONE_Q30);
    for (int c = 0; c < 3; c++)
        r->ctx.background_q30[c] = unit_to_q30(rs->background[c]);
    mark_empty_bricks(r, kind.compositor, rs->skip_empty);
    compute_cover(r);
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

static int64_t to_q32(double x)
{
    return (int64_t)floor_fast(x * 4294967296.0 + 0.5);
}

/* Padded voxel-index coordinate of a physical point: voxel i's centre is at i + 1. (Inlined:
 * three per ray, a fifth of a sparse view's time went into ray setup.) */
static inline __attribute__((always_inline)) void
to_index_q32(const vl_renderer *r, const double o[3], const double d[3], double t, int64_t out[3])
{
    const uint32_t *dims = r->ctx.vox.dims;
    for (int a = 0; a < 3; a++) {
        double u = (o[a] + t * d[a]) * r->inv_spacing[a] + 0.5;
        /* the box spans [0.5, dims + 0.5]: rounding must not leave the padding */
        double hi = dims[a] + 0.5;
        u = u < 0.5 ? 0.5 : u > hi ? hi : u;
        out[a] = to_q32(u);
    }
}

#if VL_SETUP_AVX2
/* to_index_q32 on the three axes at once (a fourth lane idle): the same IEEE operations
 * lane by lane, a product and sums, the clamp and the floor, so the same bits. After
 * the clamp, u 2^32 + 0.5 lies in [2^31, 2^47), where adding 2^52 to its floor leaves
 * the integer in the double's low bits. */
SETUP_AVX2 void to_index_q32_avx2(const vl_renderer *r, const double op[3], const double dp[3],
                                  double t, int64_t out[3])
{
    __m256d o = _mm256_setr_pd(op[0], op[1], op[2], 0), d = _mm256_setr_pd(dp[0], dp[1], dp[2], 0);
    const __m256d half = _mm256_set1_pd(0.5), magic = _mm256_set1_pd(4503599627370496.0);
    __m256d at = _mm256_add_pd(o, _mm256_mul_pd(_mm256_set1_pd(t), d));
    __m256d u = _mm256_add_pd(_mm256_mul_pd(at, _mm256_loadu_pd(r->index_inv)), half);
    u = _mm256_min_pd(_mm256_max_pd(u, half), _mm256_loadu_pd(r->index_hi));
    __m256d f = _mm256_floor_pd(_mm256_add_pd(_mm256_mul_pd(u, _mm256_set1_pd(4294967296.0)), half));
    __m256i q = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(f, magic)),
                                 _mm256_castpd_si256(magic));
    int64_t lanes[4];
    _mm256_storeu_si256((__m256i *)(void *)lanes, q);
    memcpy(out, lanes, 3 * sizeof *out);
}
#endif

static uint32_t len_to_q16(double len_phys, double inv_vox_len)
{
    double q = len_phys * inv_vox_len * 65536.0 + 0.5;
    return q < 1 ? 0 : q > 4294967295.0 ? 0xffffffffu : (uint32_t)q;
}

/* Interleaved sampling: a fixed 4x4 pattern of offsets (in steps) against wood grain. */
static double jitter_offset(uint32_t px, uint32_t py)
{
    static const uint8_t order[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
    return (order[py & 3][px & 3] + 0.5) / 16.0;
}

/* What a ray needs of its direction: the step in Q32 with its run reciprocals (see
 * vl_ray_fx), and 1 / d for clipping. */
static void direction_terms(const vl_renderer *r, const double d[3], int64_t step_q32[3],
                            uint32_t run_r[3], double inv_d[3])
{
    for (int a = 0; a < 3; a++) {
        step_q32[a] = to_q32(r->step_phys * d[a] * r->inv_spacing[a]);
        /* rounded down, and one less for the division's own rounding */
        double ad = fabs((double)step_q32[a]), q = ad ? 281474976710656.0 / ad : 0;
        run_r[a] = !ad || q >= 4294967296.0 ? 0xffffffffu : (uint32_t)q - (q >= 1);
        inv_d[a] = d[a] != 0 ? 1.0 / d[a] : 0;
    }
}

/* A miss: no samples, no partial segments, so the pixel is the background. (What the
 * shells loop reads of a ray; the rest is never read when n is 0.) */
static void no_ray(vl_ray_fx *ray)
{
    ray->n = 0;
    ray->k0 = 0;
    ray->end_len_q16[0] = ray->end_len_q16[1] = 0;
    for (int a = 0; a < 3; a++) {
        ray->pos_q32[a] = ray->step_q32[a] = 0;
        ray->run_r[a] = 0;
    }
}

typedef void index_fn(const vl_renderer *r, const double o[3], const double d[3], double t,
                      int64_t out[3]);

/* The range of shells [kf, kl] that pixel (px, py)'s cover block can see (with a cover):
 * sample k sits at depth (k + j) h, so kf is the first at or beyond the block's t0, kl
 * the last at or before its t1. */
static inline __attribute__((always_inline)) void
cover_shells(const vl_renderer *r, uint32_t px, uint32_t py, double j, double *kf, double *kl)
{
    const vl_cover_block *c = &r->cover[(size_t)(py / COVER) * r->cover_w + px / COVER];
    *kf = ceil_fast((double)c->t0 * r->inv_step - j);
    *kl = floor_fast((double)c->t1 * r->inv_step - j);
}

/*
 * A ray's interior samples ka .. kb (kb >= ka), the first at pos (on axis a, pos[a *
 * stride]), less those outside the cover's shells [kf, kl]: they lie in no visible
 * brick, so they are invisible and leaving them out gives the same bits. The samples
 * left are the same ones, from pos moved on in fixed point as the loops would move it.
 * (The partial segments stay: they are sampled only where visible anyway.)
 */
static inline __attribute__((always_inline)) void
set_interior(const vl_renderer *r, vl_ray_fx *ray, double ka, double kb, double kf, double kl,
             const int64_t *pos, size_t stride)
{
    double lo = kf > ka ? kf : ka, hi = kl < kb ? kl : kb;
    int64_t k = 0;
    if (hi >= lo) {
        ray->n = (uint32_t)(hi - lo + 1);
        k = (int64_t)(lo - ka);
    } else {
        ray->n = 0;
    }
    ray->k0 = (int64_t)ka + k;
    for (int a = 0; a < 3; a++) {
        ray->pos_q32[a] = pos[a * stride] + k * r->dir_step_q32[a];
        ray->step_q32[a] = r->dir_step_q32[a];
        ray->run_r[a] = r->dir_run_r[a];
    }
}

/* Splits pixel (px, py)'s ray into partial and interior segments. 0 if it misses. The
 * voxel indices come from to_index (either kind: the same bits). */
static inline __attribute__((always_inline)) int
setup_ray_with(const vl_renderer *r, uint32_t px, uint32_t py, vl_ray_fx *ray, index_fn *to_index,
               int cut)
{
    double o[3], d[3], t_in, t_out, inv_d[3];
    int64_t step_q32[3];
    uint32_t run_r[3];
    vl_camera_ray(&r->cam, px, py, o, d);
    if (r->cam.projection == VL_ORTHOGRAPHIC) {
        memcpy(step_q32, r->dir_step_q32, sizeof step_q32);
        memcpy(run_r, r->dir_run_r, sizeof run_r);
        memcpy(inv_d, r->inv_dir, sizeof inv_d);
    } else {
        direction_terms(r, d, step_q32, run_r, inv_d);
    }
    if (!vl_box_clip_inv(r->cam.box, o, d, inv_d, r->cam.t_min, &t_in, &t_out))
        return 0;
    double h = r->step_phys, j = r->rs.jitter ? jitter_offset(px, py) : 0.0;
    /* interior samples k sit at (k + j) h and own [(k + j - 1/2) h, (k + j + 1/2) h],
     * entirely inside [t_in, t_out] */
    double ka = ceil_fast(t_in * r->inv_step - j + 0.5);
    double kb = floor_fast(t_out * r->inv_step - j - 0.5);
    double front_end, back_start;
    if (kb >= ka) {
        front_end = (ka + j - 0.5) * h;
        back_start = (kb + j + 0.5) * h;
        int64_t pos[3];
        to_index(r, o, d, (ka + j) * h, pos);
        if (cut && r->cover_on) {
            double kf, kl;
            cover_shells(r, px, py, j, &kf, &kl);
            set_interior(r, ray, ka, kb, kf, kl, pos, 1);
        } else {
            ray->n = (uint32_t)(kb - ka + 1);
            ray->k0 = (int64_t)ka;
            memcpy(ray->pos_q32, pos, sizeof pos);
            memcpy(ray->step_q32, step_q32, sizeof step_q32);
            memcpy(ray->run_r, run_r, sizeof run_r);
        }
    } else {
        /* no interior sample: one cell boundary inside, or the whole ray within a cell */
        front_end = back_start = kb == ka - 1 ? (ka + j - 0.5) * h : t_out;
        no_ray(ray);
    }
    if (front_end > t_out)
        front_end = t_out;
    if (back_start < t_in)
        back_start = t_in;
    ray->end_len_q16[0] = len_to_q16(front_end - t_in, r->inv_vox_len);
    ray->end_len_q16[1] = len_to_q16(t_out - back_start, r->inv_vox_len);
    to_index(r, o, d, 0.5 * (t_in + front_end), ray->end_pos_q32[0]);
    to_index(r, o, d, 0.5 * (back_start + t_out), ray->end_pos_q32[1]);
    return 1;
}

#if VL_SETUP_AVX2
__attribute__((target("avx2"))) static int setup_ray_avx2(const vl_renderer *r, uint32_t px,
                                                        uint32_t py, vl_ray_fx *ray)
{
    return setup_ray_with(r, px, py, ray, to_index_q32_avx2, 1);
}

/* floor_fast and ceil_fast lane by lane: IEEE floor, except that floor_fast gives +0 for
 * -0 (its conversion through an integer does), which adding +0 makes so here too. */
SETUP_AVX2 __m256d floor_fast4(__m256d x)
{
    return _mm256_add_pd(_mm256_round_pd(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
                         _mm256_setzero_pd());
}

SETUP_AVX2 __m256d ceil_fast4(__m256d x)
{
    const __m256d sign = _mm256_set1_pd(-0.0);
    return _mm256_xor_pd(floor_fast4(_mm256_xor_pd(x, sign)), sign);
}

/* c ? b : a, lane by lane */
SETUP_AVX2 __m256d pick(__m256d c, __m256d a, __m256d b)
{
    return _mm256_blendv_pd(a, b, c);
}

/* to_index_q32 for four rays (lanes), on the three axes, at o + t d; o per lane, d shared. */
SETUP_AVX2 void to_index4(const vl_renderer *r, const __m256d o[3], const double d[3], __m256d t,
                          int64_t out[3][4])
{
    const __m256d half = _mm256_set1_pd(0.5), magic = _mm256_set1_pd(4503599627370496.0);
    for (int a = 0; a < 3; a++) {
        __m256d at = _mm256_add_pd(o[a], _mm256_mul_pd(t, _mm256_set1_pd(d[a])));
        __m256d u = _mm256_add_pd(_mm256_mul_pd(at, _mm256_set1_pd(r->inv_spacing[a])), half);
        __m256d hi = _mm256_set1_pd(r->index_hi[a]);
        u = pick(_mm256_cmp_pd(u, half, _CMP_LT_OQ), pick(_mm256_cmp_pd(u, hi, _CMP_GT_OQ), u, hi),
                 half);
        __m256d f = floor_fast4(_mm256_add_pd(_mm256_mul_pd(u, _mm256_set1_pd(4294967296.0)), half));
        __m256i q = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(f, magic)),
                                     _mm256_castpd_si256(magic));
        _mm256_storeu_si256((__m256i *)(void *)out[a], q);
    }
}

/* What the lanes of a many-at-once set-up leave for their rays: per lane (l), the
 * shells ka .. kb, the cover's kf .. kl, the partial segments' lengths, and on axis a
 * the positions at [a * lanes + l]. */
typedef struct {
    double ka[8], kb[8], kf[8], kl[8], lin[8], lout[8];
    const int64_t *pos, *front, *back;
} lane_terms;

/* The cover blocks' depths t0, t1 for pixels px .. px + lanes - 1 of row py. */
static inline void cover_lanes(const vl_renderer *r, uint32_t px, uint32_t py, int lanes, float *t0,
                               float *t1)
{
    for (int l = 0; l < lanes; l++) {
        const vl_cover_block *c = &r->cover[(size_t)(py / COVER) * r->cover_w + (px + (uint32_t)l) / COVER];
        t0[l] = c->t0;
        t1[l] = c->t1;
    }
}

/* The rays of the lanes that hit, as setup_ray_with stores them. */
static inline __attribute__((always_inline)) void
store_lanes(const vl_renderer *r, vl_ray_fx *const *ray, unsigned hits, int lanes,
            const lane_terms *lt)
{
    for (int l = 0; l < lanes; l++) {
        if (!(hits >> l & 1))
            continue;
        vl_ray_fx *ray_l = ray[l];
        if (lt->kb[l] >= lt->ka[l]) {
            if (r->cover_on) {
                set_interior(r, ray_l, lt->ka[l], lt->kb[l], lt->kf[l], lt->kl[l], lt->pos + l,
                             (size_t)lanes);
            } else {
                ray_l->n = (uint32_t)(lt->kb[l] - lt->ka[l] + 1);
                ray_l->k0 = (int64_t)lt->ka[l];
                for (int a = 0; a < 3; a++) {
                    ray_l->pos_q32[a] = lt->pos[a * lanes + l];
                    ray_l->step_q32[a] = r->dir_step_q32[a];
                    ray_l->run_r[a] = r->dir_run_r[a];
                }
            }
        } else {
            no_ray(ray_l);
        }
        ray_l->end_len_q16[0] = len_to_q16(lt->lin[l], r->inv_vox_len);
        ray_l->end_len_q16[1] = len_to_q16(lt->lout[l], r->inv_vox_len);
        for (int a = 0; a < 3; a++) {
            ray_l->end_pos_q32[0][a] = lt->front[a * lanes + l];
            ray_l->end_pos_q32[1][a] = lt->back[a * lanes + l];
        }
    }
}

/*
 * setup_ray_with for the four pixels px .. px + 3 of row py of an orthographic view whose
 * direction has no zero component (r->setup4): one pixel per lane, the same IEEE
 * operations in the same order, so the same bits (the compare-and-select steps are
 * the scalar code's conditionals, NaN included). Returns a bit per pixel whose ray hits.
 */
__attribute__((target("avx2"))) static unsigned setup4_avx2(const vl_renderer *r, uint32_t px,
                                                           uint32_t py, vl_ray_fx *const ray[4])
{
    const vl_camera *cam = &r->cam;
    const double *d = cam->forward;
    __m256d pxd = _mm256_add_pd(_mm256_set1_pd((double)px), _mm256_setr_pd(0, 1, 2, 3));
    __m256d sx = _mm256_mul_pd(_mm256_sub_pd(_mm256_add_pd(pxd, _mm256_set1_pd(0.5)),
                                             _mm256_set1_pd(0.5 * cam->width)),
                               _mm256_set1_pd(cam->pixel));
    double sy = (0.5 * cam->height - (double)py - 0.5) * cam->pixel;
    __m256d o[3], lo = _mm256_set1_pd(cam->t_min), hi = _mm256_set1_pd(HUGE_VAL);
    for (int i = 0; i < 3; i++) {
        o[i] = _mm256_add_pd(_mm256_add_pd(_mm256_set1_pd(cam->eye[i]),
                                           _mm256_mul_pd(sx, _mm256_set1_pd(cam->right[i]))),
                             _mm256_set1_pd(sy * cam->up[i]));
        __m256d inv = _mm256_set1_pd(r->inv_dir[i]);
        __m256d a = _mm256_mul_pd(_mm256_sub_pd(_mm256_setzero_pd(), o[i]), inv);
        __m256d b = _mm256_mul_pd(_mm256_sub_pd(_mm256_set1_pd(cam->box[i]), o[i]), inv);
        __m256d swap = _mm256_cmp_pd(a, b, _CMP_GT_OQ), a2 = pick(swap, a, b), b2 = pick(swap, b, a);
        lo = pick(_mm256_cmp_pd(a2, lo, _CMP_GT_OQ), lo, a2);
        hi = pick(_mm256_cmp_pd(b2, hi, _CMP_LT_OQ), hi, b2);
    }
    unsigned hits = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (!hits)
        return 0;
    __m256d t_in = lo, t_out = hi, h = _mm256_set1_pd(r->step_phys), j = _mm256_setzero_pd();
    const __m256d half = _mm256_set1_pd(0.5), inv_step = _mm256_set1_pd(r->inv_step);
    if (r->rs.jitter)
        j = _mm256_setr_pd(jitter_offset(px, py), jitter_offset(px + 1, py),
                           jitter_offset(px + 2, py), jitter_offset(px + 3, py));
    __m256d ka = ceil_fast4(_mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(t_in, inv_step), j), half));
    __m256d kb = floor_fast4(_mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(t_out, inv_step), j), half));
    __m256d inside = _mm256_cmp_pd(kb, ka, _CMP_GE_OQ);
    __m256d ka_front = _mm256_mul_pd(_mm256_sub_pd(_mm256_add_pd(ka, j), half), h);
    __m256d kb_back = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(kb, j), half), h);
    __m256d one_cell = _mm256_cmp_pd(kb, _mm256_sub_pd(ka, _mm256_set1_pd(1.0)), _CMP_EQ_OQ);
    __m256d none = pick(one_cell, t_out, ka_front);
    __m256d front_end = pick(inside, none, ka_front), back_start = pick(inside, none, kb_back);
    front_end = pick(_mm256_cmp_pd(front_end, t_out, _CMP_GT_OQ), front_end, t_out);
    back_start = pick(_mm256_cmp_pd(back_start, t_in, _CMP_LT_OQ), back_start, t_in);
    int64_t pos[3][4], front[3][4], back[3][4];
    to_index4(r, o, d, _mm256_mul_pd(_mm256_add_pd(ka, j), h), pos);
    to_index4(r, o, d, _mm256_mul_pd(half, _mm256_add_pd(t_in, front_end)), front);
    to_index4(r, o, d, _mm256_mul_pd(half, _mm256_add_pd(back_start, t_out)), back);
    lane_terms lt;
    _mm256_storeu_pd(lt.lin, _mm256_sub_pd(front_end, t_in));
    _mm256_storeu_pd(lt.lout, _mm256_sub_pd(t_out, back_start));
    _mm256_storeu_pd(lt.ka, ka);
    _mm256_storeu_pd(lt.kb, kb);
    if (r->cover_on) {
        /* cover_shells lane by lane */
        float t0[4], t1[4];
        cover_lanes(r, px, py, 4, t0, t1);
        __m256d f0 = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(t0)), inv_step), j);
        __m256d f1 = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(t1)), inv_step), j);
        _mm256_storeu_pd(lt.kf, ceil_fast4(f0));
        _mm256_storeu_pd(lt.kl, floor_fast4(f1));
    }
    lt.pos = pos[0], lt.front = front[0], lt.back = back[0];
    store_lanes(r, ray, hits, 4, &lt);
    return hits;
}

/* The same for eight pixels px .. px + 7 on CPUs with AVX-512 (r->setup8): the same
 * operations lane by lane (compare masks for the blends; the floor by roundscale, +0
 * added for floor_fast's -0), so the same bits. */
#define SETUP_AVX512 __attribute__((target("avx512f,avx512dq"), always_inline)) static inline

SETUP_AVX512 __m512d floor_fast8(__m512d x)
{
    return _mm512_add_pd(_mm512_roundscale_pd(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
                         _mm512_setzero_pd());
}

SETUP_AVX512 __m512d ceil_fast8(__m512d x)
{
    const __m512d sign = _mm512_set1_pd(-0.0);
    return _mm512_xor_pd(floor_fast8(_mm512_xor_pd(x, sign)), sign);
}

SETUP_AVX512 void to_index8(const vl_renderer *r, const __m512d o[3], const double d[3], __m512d t,
                            int64_t out[3][8])
{
    const __m512d half = _mm512_set1_pd(0.5), magic = _mm512_set1_pd(4503599627370496.0);
    for (int a = 0; a < 3; a++) {
        __m512d at = _mm512_add_pd(o[a], _mm512_mul_pd(t, _mm512_set1_pd(d[a])));
        __m512d u = _mm512_add_pd(_mm512_mul_pd(at, _mm512_set1_pd(r->inv_spacing[a])), half);
        __m512d hi = _mm512_set1_pd(r->index_hi[a]);
        __mmask8 below = _mm512_cmp_pd_mask(u, half, _CMP_LT_OQ), above = _mm512_cmp_pd_mask(u, hi, _CMP_GT_OQ);
        u = _mm512_mask_blend_pd(below, _mm512_mask_blend_pd(above, u, hi), half);
        __m512d f = floor_fast8(_mm512_add_pd(_mm512_mul_pd(u, _mm512_set1_pd(4294967296.0)), half));
        __m512i q = _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(f, magic)),
                                     _mm512_castpd_si512(magic));
        _mm512_storeu_si512((void *)out[a], q);
    }
}

__attribute__((target("avx512f,avx512dq"))) static unsigned setup8_avx512(const vl_renderer *r,
                                                                         uint32_t px, uint32_t py,
                                                                         vl_ray_fx *const ray[8])
{
    const vl_camera *cam = &r->cam;
    const double *d = cam->forward;
    __m512d pxd = _mm512_add_pd(_mm512_set1_pd((double)px), _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7));
    __m512d sx = _mm512_mul_pd(_mm512_sub_pd(_mm512_add_pd(pxd, _mm512_set1_pd(0.5)),
                                             _mm512_set1_pd(0.5 * cam->width)),
                               _mm512_set1_pd(cam->pixel));
    double sy = (0.5 * cam->height - (double)py - 0.5) * cam->pixel;
    __m512d o[3], lo = _mm512_set1_pd(cam->t_min), hi = _mm512_set1_pd(HUGE_VAL);
    for (int i = 0; i < 3; i++) {
        o[i] = _mm512_add_pd(_mm512_add_pd(_mm512_set1_pd(cam->eye[i]),
                                           _mm512_mul_pd(sx, _mm512_set1_pd(cam->right[i]))),
                             _mm512_set1_pd(sy * cam->up[i]));
        __m512d inv = _mm512_set1_pd(r->inv_dir[i]);
        __m512d a = _mm512_mul_pd(_mm512_sub_pd(_mm512_setzero_pd(), o[i]), inv);
        __m512d b = _mm512_mul_pd(_mm512_sub_pd(_mm512_set1_pd(cam->box[i]), o[i]), inv);
        __mmask8 swap = _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ);
        __m512d a2 = _mm512_mask_blend_pd(swap, a, b), b2 = _mm512_mask_blend_pd(swap, b, a);
        lo = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a2, lo, _CMP_GT_OQ), lo, a2);
        hi = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(b2, hi, _CMP_LT_OQ), hi, b2);
    }
    unsigned hits = _mm512_cmp_pd_mask(hi, lo, _CMP_GT_OQ);
    if (!hits)
        return 0;
    __m512d t_in = lo, t_out = hi, h = _mm512_set1_pd(r->step_phys), j = _mm512_setzero_pd();
    const __m512d half = _mm512_set1_pd(0.5), inv_step = _mm512_set1_pd(r->inv_step);
    if (r->rs.jitter) {
        double jl[8];
        for (int l = 0; l < 8; l++)
            jl[l] = jitter_offset(px + (uint32_t)l, py);
        j = _mm512_loadu_pd(jl);
    }
    __m512d ka = ceil_fast8(_mm512_add_pd(_mm512_sub_pd(_mm512_mul_pd(t_in, inv_step), j), half));
    __m512d kb = floor_fast8(_mm512_sub_pd(_mm512_sub_pd(_mm512_mul_pd(t_out, inv_step), j), half));
    __mmask8 inside = _mm512_cmp_pd_mask(kb, ka, _CMP_GE_OQ);
    __m512d ka_front = _mm512_mul_pd(_mm512_sub_pd(_mm512_add_pd(ka, j), half), h);
    __m512d kb_back = _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(kb, j), half), h);
    __mmask8 one_cell = _mm512_cmp_pd_mask(kb, _mm512_sub_pd(ka, _mm512_set1_pd(1.0)), _CMP_EQ_OQ);
    __m512d none = _mm512_mask_blend_pd(one_cell, t_out, ka_front);
    __m512d front_end = _mm512_mask_blend_pd(inside, none, ka_front);
    __m512d back_start = _mm512_mask_blend_pd(inside, none, kb_back);
    front_end = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(front_end, t_out, _CMP_GT_OQ), front_end, t_out);
    back_start = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(back_start, t_in, _CMP_LT_OQ), back_start, t_in);
    int64_t pos[3][8], front[3][8], back[3][8];
    to_index8(r, o, d, _mm512_mul_pd(_mm512_add_pd(ka, j), h), pos);
    to_index8(r, o, d, _mm512_mul_pd(half, _mm512_add_pd(t_in, front_end)), front);
    to_index8(r, o, d, _mm512_mul_pd(half, _mm512_add_pd(back_start, t_out)), back);
    lane_terms lt;
    _mm512_storeu_pd(lt.lin, _mm512_sub_pd(front_end, t_in));
    _mm512_storeu_pd(lt.lout, _mm512_sub_pd(t_out, back_start));
    _mm512_storeu_pd(lt.ka, ka);
    _mm512_storeu_pd(lt.kb, kb);
    if (r->cover_on) {
        float t0[8], t1[8];
        cover_lanes(r, px, py, 8, t0, t1);
        __m512d f0 = _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtps_pd(_mm256_loadu_ps(t0)), inv_step), j);
        __m512d f1 = _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtps_pd(_mm256_loadu_ps(t1)), inv_step), j);
        _mm512_storeu_pd(lt.kf, ceil_fast8(f0));
        _mm512_storeu_pd(lt.kl, floor_fast8(f1));
    }
    lt.pos = pos[0], lt.front = front[0], lt.back = back[0];
    store_lanes(r, ray, hits, 8, &lt);
    return hits;
}
#endif

static int setup_ray(const vl_renderer *r, uint32_t px, uint32_t py, vl_ray_fx *ray)
{
#if VL_SETUP_AVX2
    if (r->setup_avx2)
        return setup_ray_avx2(r, px, py, ray);
#endif
    return setup_ray_with(r, px, py, ray, to_index_q32, 1);
}

static void background_pixel(const vl_renderer *r, vl_accum *acc)
{
    for (int c = 0; c < 3; c++)
        acc->c_q30[c] = r->ctx.background_q30[c];
    acc->t_q30 = VL_ONE_Q30;
}

/* Above every mask of eight lanes' hits (16 is one: lane 4 alone). */
#define NO_LANES 0x100u

/* Pixels x .. x + 7 (or x + 3) of row y in tile a set up at once where they can be (see
 * setup8_avx512, setup4_avx2): a bit per pixel that casts a ray (covered, and hitting
 * the box), *lanes of them; or NO_LANES where they are to be set up one by one. ray has
 * room for eight. */
static unsigned lanes_setup(const vl_renderer *r, const vl_area *a, uint32_t x, uint32_t y,
                            vl_ray_fx *const ray[8], unsigned *lanes)
{
#if VL_SETUP_AVX2
    if (!r->setup4 || x + 4 > a->width)
        return NO_LANES;
    *lanes = r->setup8 && x + 8 <= a->width ? 8 : 4;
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
    return cover & (*lanes == 8 ? setup8_avx512(r, a->x + x, a->y + y, ray)
                                : setup4_avx2(r, a->x + x, a->y + y, ray));
#else
    (void)r, (void)a, (void)x, (void)y, (void)ray, (void)lanes;
    return NO_LANES;
#endif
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
                        no_ray(&rays[i + l]);
                x += lanes, i += lanes;
                continue;
            }
            if (!covered(r, a->x + x, a->y + y) || !setup_ray(r, a->x + x, a->y + y, &rays[i]))
                no_ray(&rays[i]);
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
                hits = covered(r, a.x + x, a.y + y) && setup_ray(r, a.x + x, a.y + y, free_slot[0]);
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
    return setup_ray_with(r, x, y, ray, to_index_q32, 1);
}

int vl_renderer_setup_whole(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray)
{
    return setup_ray_with(r, x, y, ray, to_index_q32, 0);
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

int vl_renderer_setup_quad(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[4])
{
#if VL_SETUP_AVX2
    if (r->setup4)
        return (int)setup4_avx2(r, x, y, ray);
#else
    (void)r, (void)x, (void)y, (void)ray;
#endif
    return -1;
}

int vl_renderer_setup_eight(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[8])
{
#if VL_SETUP_AVX2
    if (r->setup8)
        return (int)setup8_avx512(r, x, y, ray);
#else
    (void)r, (void)x, (void)y, (void)ray;
#endif
    return -1;
}

uint64_t vl_renderer_nominal_samples(const vl_renderer *r)
{
    uint64_t n = 0;
    vl_ray_fx ray;
    for (uint32_t y = 0; y < r->rs.height; y++)
        for (uint32_t x = 0; x < r->rs.width; x++)
            if (setup_ray_with(r, x, y, &ray, to_index_q32, 0))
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
