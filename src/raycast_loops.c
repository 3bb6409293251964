/* The sample loops: integer only (tools/check-integer-only.sh disassembles their ARM
 * objects to prove it).
 * Each loop is one generic function specialised at compile time by constant arguments,
 * one specialisation per kind of the list in loop_kinds.h, so the per-sample path has no
 * branch on a scene option. Sampling (sample.h), walking and skipping (walk.h) and
 * compositing (composite.h) are inlined into them. */
#include <string.h>
#include "raycast.h"
#include "composite.h"
#include "loop_kinds.h"
#include "sample.h"
#include "walk.h"

/* A front-to-back ray's start: empty, then its front partial segment. */
ALWAYS_INLINE void ray_front(const vl_loop_ctx *ctx, const vl_ray_fx *ray, state *s,
                             uint64_t *taken, vl_sampler sm, vl_compositor m, int g)
{
    start(ctx, s, g, m);
    if (end_visible(ctx, ray, 0)) {
        partial(ctx, s, sample_near_chunks(&ctx->vox, ray->end_pos_q32[0], ray->step_q32, sm),
                ray->end_pos_q32[0], ray->end_len_q16[0], g, m);
        (*taken)++;
    }
}

/* Its end: the back partial segment unless the ray is opaque, and the colour into acc. */
ALWAYS_INLINE void ray_back(const vl_loop_ctx *ctx, const vl_ray_fx *ray, state *s, vl_accum *acc,
                            uint64_t *taken, vl_sampler sm, vl_compositor m, int g)
{
    if (end_visible(ctx, ray, 1) && s->t > t_stop(ctx, m)) {
        partial(ctx, s, sample_near_chunks(&ctx->vox, ray->end_pos_q32[1], ray->step_q32, sm),
                ray->end_pos_q32[1], ray->end_len_q16[1], g, m);
        (*taken)++;
    }
    finish(ctx, s, acc, g, m);
}

/* ---- one ray at a time -------------------------------------------------------------- */

/* VL_CHUNK samples from p on, by the frame's backend (when the loop is chunked: then 1),
 * or not at all (0). The backend's sampler for the layout the ray reads: the z-pairs
 * where there are any and the direction suits them, else the rows. */
ALWAYS_INLINE int chunk_values(const vl_loop_ctx *ctx, const int64_t p[3], const int64_t d[3],
                               int chunked, uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])
{
    if (!chunked)
        return 0;
    int zpair = ctx->vox.zpair && zpairs_suit(d);
    ctx->chunk[zpair](&ctx->vox, p, d, &ctx->steps, out, top);
    return 1;
}

/*
 * One step of a front-to-back ray at p with `left` interior samples to go (and T above
 * the stop level): a run of samples in empty bricks skipped at once, or up to VL_CHUNK
 * samples composited (by SIMD where there is a path, stopping after the sample
 * that makes the ray opaque). Returns how many samples it passed; p follows.
 * It comes in two halves, so that several rays can take their samples before any of
 * them composites (see group_ftb): step_begin jumps (returning the samples passed), or
 * takes the SIMD chunk's values into q and top (setting *sampled, returning 0), or where
 * there is no SIMD path takes the whole step; step_end composites a sampled chunk.
 */
ALWAYS_INLINE uint32_t step_begin(const vl_loop_ctx *ctx, state *s, int64_t p[3],
                                  const int64_t d[3], const run_axes *ra, uint32_t left,
                                  uint32_t stop, uint64_t *taken, vl_sampler sm, vl_compositor m,
                                  int chunked, int g, uint32_t q[VL_CHUNK],
                                  uint32_t top[VL_CHUNK / 8], int *sampled)
{
    *sampled = 0;
    uint32_t e = brick_skip(ctx, p);
    if (e) {
        uint32_t k = run_length(p, ra, e, left);
        jump(p, d, k);
        return k;
    }
    if (chunk_values(ctx, p, d, chunked, q, top)) {
        *sampled = 1;
        return 0;
    }
    uint32_t j = 0;
    for (uint32_t end = left < VL_CHUNK ? left : VL_CHUNK; j < end && s->t > stop; j++) {
        uint32_t v = sample(&ctx->vox, p, sm);
        if (v >= ctx->invisible_below_q16) /* below it, nothing to add */
            interior(ctx, s, v, p, g, m);
        advance(p, d);
    }
    *taken += j;
    return j;
}

ALWAYS_INLINE uint32_t step_end(const vl_loop_ctx *ctx, state *s, int64_t p[3], const int64_t d[3],
                                uint32_t left, uint32_t stop, uint64_t *taken, vl_compositor m,
                                int g, const uint32_t q[VL_CHUNK], const uint32_t top[VL_CHUNK / 8])
{
    /* the ray's last chunk may be short: only its first `left` values are the ray's */
    uint32_t n = left < VL_CHUNK ? left : VL_CHUNK, j = 0;
    for (int h = 0; j < n && s->t > stop; h++) {
        /* eight values all below the first visible one add nothing (beyond n, the
         * values only make the largest larger) */
        uint32_t end = j + 8 < n ? j + 8 : n;
        if (top[h] < ctx->invisible_below_q16) {
            j = end;
            continue;
        }
        int64_t pj[3] = {0, 0, 0}; /* the sample's position, for an effect */
        if (has_effect(m))
            for (int a = 0; a < 3; a++)
                pj[a] = p[a] + (int64_t)j * d[a];
        while (j < end) {
            interior(ctx, s, q[j++], pj, g, m);
            if (has_effect(m))
                advance(pj, d);
            if (s->t <= stop)
                break;
        }
    }
    jump(p, d, j);
    *taken += j;
    return j;
}

ALWAYS_INLINE uint32_t ray_step(const vl_loop_ctx *ctx, state *s, int64_t p[3], const int64_t d[3],
                                const run_axes *ra, uint32_t left, uint32_t stop, uint64_t *taken,
                                vl_sampler sm, vl_compositor m, int chunked, int g)
{
    uint32_t q[VL_CHUNK], top[VL_CHUNK / 8];
    int sampled;
    uint32_t k = step_begin(ctx, s, p, d, ra, left, stop, taken, sm, m, chunked, g, q, top,
                            &sampled);
    return sampled ? step_end(ctx, s, p, d, left, stop, taken, m, g, q, top) : k;
}

ALWAYS_INLINE uint32_t ray_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc,
                               vl_sampler sm, vl_compositor m, int chunked, int g)
{
    state s;
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    ray_front(ctx, ray, &s, &taken, sm, m, g);
    int64_t p[3] = {ray->pos_q32[0], ray->pos_q32[1], ray->pos_q32[2]};
    if (m == VL_COMPOSITE_PREINT) {
        for (int a = 0; a < 3; a++)
            p[a] -= ray->step_q32[a] / 2;
        uint32_t front = ray->n ? sample(&ctx->vox, p, sm) : 0;
        for (uint32_t i = 0; i < ray->n && s.t > stop; i++) {
            advance(p, ray->step_q32);
            uint32_t back = sample(&ctx->vox, p, sm);
            segment(ctx, &s, front, back, 0);
            front = back;
            taken++;
        }
    } else {
        const int64_t *d = ray->step_q32;
        run_axes ra = run_setup(ray, d);
        for (uint32_t i = 0; i < ray->n && s.t > stop;)
            i += ray_step(ctx, &s, p, d, &ra, ray->n - i, stop, &taken, sm, m, chunked, g);
    }
    ray_back(ctx, ray, &s, acc, &taken, sm, m, g);
    return (uint32_t)taken;
}

/*
 * VL_GROUP rays at once: each takes its steps in turn with the others', every ray's
 * samples of a round before any ray's compositing, so the core has independent chains
 * of work (the interpolation's loads and multiplies; a ray's compositing waits on its
 * own transmittance, sample after sample). Each ray sees exactly ray_ftb's steps, so the
 * bits are the same. Pre-integrated segments go through ray_ftb one ray at a time.
 */
typedef struct {
    state s;
    int64_t p[3];
    uint32_t i;
    run_axes ra;
} ray_walk;

ALWAYS_INLINE uint32_t group_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *const *rays,
                                 vl_accum *const *acc, vl_sampler sm, vl_compositor m, int chunked,
                                 int g)
{
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    ray_walk w[VL_GROUP];
    for (int k = 0; k < VL_GROUP; k++) {
        ray_front(ctx, rays[k], &w[k].s, &taken, sm, m, g);
        for (int a = 0; a < 3; a++)
            w[k].p[a] = rays[k]->pos_q32[a];
        w[k].i = 0;
        w[k].ra = run_setup(rays[k], rays[k]->step_q32);
    }
    for (;;) {
        /* every ray's samples first, then their compositing: the loads and multiplies of
         * the four chunks can then overlap, and so can the four transmittance chains */
        int busy = 0, sampled[VL_GROUP];
        uint32_t q[VL_GROUP][VL_CHUNK], top[VL_GROUP][VL_CHUNK / 8];
        for (int k = 0; k < VL_GROUP; k++) {
            sampled[k] = 0;
            if (w[k].i < rays[k]->n && w[k].s.t > stop) {
                w[k].i += step_begin(ctx, &w[k].s, w[k].p, rays[k]->step_q32, &w[k].ra,
                                     rays[k]->n - w[k].i, stop, &taken, sm, m, chunked, g, q[k],
                                     top[k], &sampled[k]);
                busy = 1;
            }
        }
        if (!busy)
            break;
        for (int k = 0; k < VL_GROUP; k++)
            if (sampled[k])
                w[k].i += step_end(ctx, &w[k].s, w[k].p, rays[k]->step_q32, rays[k]->n - w[k].i,
                                   stop, &taken, m, g, q[k], top[k]);
    }
    for (int k = 0; k < VL_GROUP; k++)
        ray_back(ctx, rays[k], &w[k].s, acc[k], &taken, sm, m, g);
    return (uint32_t)taken;
}

ALWAYS_INLINE uint32_t ray_btf(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc,
                               vl_sampler sm, vl_compositor m)
{
    state s;
    uint32_t taken = 0;
    start(ctx, &s, 1, m);
    if (end_visible(ctx, ray, 1)) {
        partial(ctx, &s, sample(&ctx->vox, ray->end_pos_q32[1], sm), ray->end_pos_q32[1],
                ray->end_len_q16[1], 1, m);
        taken++;
    }
    int64_t p[3];
    for (int a = 0; a < 3; a++)
        p[a] = ray->pos_q32[a] + (int64_t)ray->n * ray->step_q32[a];
    if (m == VL_COMPOSITE_PREINT) {
        for (int a = 0; a < 3; a++)
            p[a] -= ray->step_q32[a] / 2;
        uint32_t back = ray->n ? sample(&ctx->vox, p, sm) : 0;
        for (uint32_t i = 0; i < ray->n; i++) {
            retreat(p, ray->step_q32);
            uint32_t front = sample(&ctx->vox, p, sm);
            segment(ctx, &s, front, back, 1);
            back = front;
            taken++;
        }
    } else {
        int64_t back[3] = {-ray->step_q32[0], -ray->step_q32[1], -ray->step_q32[2]};
        retreat(p, ray->step_q32); /* the back-most interior sample */
        run_axes ra = run_setup(ray, back);
        for (uint32_t i = 0; i < ray->n;) {
            uint32_t e = brick_skip(ctx, p), k = run_length(p, &ra, e ? e : 1, ray->n - i);
            if (e) {
                jump(p, back, k);
                i += k;
                continue;
            }
            for (uint32_t end = i + k; i < end; i++) {
                interior(ctx, &s, sample(&ctx->vox, p, sm), p, 1, m);
                taken++;
                advance(p, back);
            }
        }
    }
    if (end_visible(ctx, ray, 0)) {
        partial(ctx, &s, sample(&ctx->vox, ray->end_pos_q32[0], sm), ray->end_pos_q32[0],
                ray->end_len_q16[0], 1, m);
        taken++;
    }
    finish(ctx, &s, acc, 1, m);
    return taken;
}

#include "shells_loop.h"

/* ---- the specialisations: one per kind of the list (loop_kinds.h) -------------------- */

#define FTB_GREY(G) ((G) ? GREY : 0)

#define RAY_FTB(V, SMN, MN, SM, M, CH, G)                                                          \
    static uint32_t ftb##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r, vl_accum *a)   \
    {                                                                                              \
        return ray_ftb(c, r, a, SM, M, CH, FTB_GREY(G));                                           \
    }
#define SHELLS_FTB(V, SMN, MN, SM, M, CH, G)                                                       \
    static uint64_t shells##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r, uint32_t n, \
                                             vl_shell_pixel *st, vl_accum *a)                      \
    {                                                                                              \
        return shells_ftb(c, r, n, st, a, SM, M, CH, FTB_GREY(G));                                 \
    }
#define GROUP_FTB(V, SMN, MN, SM, M, CH, G)                                                        \
    static uint32_t group##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *const *r,       \
                                            vl_accum *const *a)                                    \
    {                                                                                              \
        return group_ftb(c, r, a, SM, M, CH, FTB_GREY(G));                                         \
    }

/* The functions a kind has, by its LOOPS (loop_kinds.h), and its entry in the table. */
#define DEFINE_FTB_RGS(V, SMN, MN, SM, M, CH, G)                                                   \
    RAY_FTB(V, SMN, MN, SM, M, CH, G)                                                              \
    GROUP_FTB(V, SMN, MN, SM, M, CH, G) SHELLS_FTB(V, SMN, MN, SM, M, CH, G)
#define DEFINE_FTB_RG(V, SMN, MN, SM, M, CH, G)                                                    \
    RAY_FTB(V, SMN, MN, SM, M, CH, G) GROUP_FTB(V, SMN, MN, SM, M, CH, G)
#define DEFINE_FTB_RS(V, SMN, MN, SM, M, CH, G)                                                    \
    RAY_FTB(V, SMN, MN, SM, M, CH, G) SHELLS_FTB(V, SMN, MN, SM, M, CH, G)
#define DEFINE_BTF_R(V, SMN, MN, SM, M, CH, G)                                                     \
    static uint32_t btf##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r, vl_accum *a)   \
    {                                                                                              \
        return ray_btf(c, r, a, SM, M);                                                            \
    }
#define ENTRY_FTB_RGS(V, SMN, MN)                                                                  \
    ftb##V##_##SMN##_##MN, group##V##_##SMN##_##MN, shells##V##_##SMN##_##MN
#define ENTRY_FTB_RG(V, SMN, MN) ftb##V##_##SMN##_##MN, group##V##_##SMN##_##MN, NULL
#define ENTRY_FTB_RS(V, SMN, MN) ftb##V##_##SMN##_##MN, NULL, shells##V##_##SMN##_##MN
#define ENTRY_BTF_R(V, SMN, MN) btf##V##_##SMN##_##MN, NULL, NULL

#define ORDER_FTB VL_FRONT_TO_BACK
#define ORDER_BTF VL_BACK_TO_FRONT

#define DEFINE_KIND(V, SMN, MN, SM, M, ORDER, CH, G, LOOPS)                                        \
    DEFINE_##ORDER##_##LOOPS(V, SMN, MN, SM, M, CH, G)
VL_LOOP_KINDS(DEFINE_KIND)

#define TABLE_ENTRY(V, SMN, MN, SM, M, ORDER, CH, G, LOOPS)                                        \
    {{SM, M, ORDER_##ORDER, CH, G},                                                                \
     ENTRY_##ORDER##_##LOOPS(V, SMN, MN),                                                          \
     #ORDER #V "_" #SMN "_" #MN},
static const vl_loops loop_table[] = {VL_LOOP_KINDS(TABLE_ENTRY)};

void vl_chunk_steps_set(vl_chunk_steps *c, const int64_t d[3], size_t stride_y, size_t stride_z)
{
    const uint32_t stride[3] = {1, (uint32_t)stride_y, (uint32_t)stride_z};
    for (int j = 0; j < VL_CHUNK; j++)
        c->jd_at[j] = 0;
    for (int a = 0; a < 3; a++) {
        c->d[a] = d[a];
        for (int j = 0; j < VL_CHUNK; j++) {
            uint64_t jd = (uint64_t)d[a] * (uint64_t)j;
            c->jd_lo[a][j] = (uint32_t)jd;
            c->jd_at[j] += (uint32_t)(jd >> 32) * stride[a];
        }
    }
    c->valid = 1;
}

const vl_loops *vl_loops_find(vl_loop_kind k)
{
    for (size_t i = 0; i < sizeof loop_table / sizeof loop_table[0]; i++) {
        const vl_loop_kind *e = &loop_table[i].kind;
        if (e->sampler == k.sampler && e->compositor == k.compositor && e->order == k.order &&
            e->chunked == k.chunked && e->grey == k.grey)
            return &loop_table[i];
    }
    return NULL;
}
