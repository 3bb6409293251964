/* Internal to raycast_loops.c: the shells loop (equidistant shells, object order), one
 * generic function specialised per loop kind there. It uses the ray loop's step (so
 * it must come after it) and gives the ray loop's bits. */
#ifndef VL_SHELLS_LOOP_H
#define VL_SHELLS_LOOP_H

/* Sorts pixel indices by the shell their ray enters at (Shell's method: small, in place,
 * deterministic; ties keep any order, since pixels do not depend on each other). */
static void sort_by_k0(uint32_t *idx, uint32_t n, const vl_ray_fx *rays)
{
    static const uint32_t gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
    for (int g = 0; g < 8; g++)
        for (uint32_t i = gaps[g]; i < n; i++) {
            uint32_t v = idx[i], j = i;
            for (; j >= gaps[g] && rays[idx[j - gaps[g]]].k0 > rays[v].k0; j -= gaps[g])
                idx[j] = idx[j - gaps[g]];
            idx[j] = v;
        }
}

/* The first partial segment of every pixel, and its state before the interior samples;
 * the pixels with samples to take go into order[], sorted by the shell they enter at. */
ALWAYS_INLINE uint32_t shells_start(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                    vl_shell_pixel *st, uint32_t *order, uint64_t *taken,
                                    vl_sampler sm, vl_compositor m, int g)
{
    uint32_t stop = t_stop(ctx, m), n_order = 0;
    for (uint32_t i = 0; i < n; i++) {
        state s;
        const vl_ray_fx *ray = &rays[i];
        ray_front(ctx, ray, &s, taken, sm, m, g);
        st[i].t = s.t;
        for (int c = 0; c < 3; c++)
            st[i].c[c] = s.c[c];
        for (int a = 0; a < 3; a++)
            st[i].p_q32[a] = ray->pos_q32[a];
        st[i].k = ray->k0;
        st[i].left = s.t > stop ? ray->n : 0;
        if (st[i].left) {
            if (m == VL_COMPOSITE_PREINT) {
                for (int a = 0; a < 3; a++)
                    st[i].p_q32[a] -= ray->step_q32[a] / 2;
                st[i].front = sample(&ctx->vox, st[i].p_q32, sm);
            }
            order[n_order++] = i;
        }
    }
    sort_by_k0(order, n_order, rays);
    return n_order;
}

/* The last partial segment of every pixel, and its colour into acc. */
ALWAYS_INLINE void shells_finish(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                 const vl_shell_pixel *st, vl_accum *acc, uint64_t *taken,
                                 vl_sampler sm, vl_compositor m, int g)
{
    for (uint32_t i = 0; i < n; i++) {
        state s = {st[i].t, {st[i].c[0], st[i].c[1], st[i].c[2]}};
        ray_back(ctx, &rays[i], &s, &acc[i], taken, sm, m, g);
    }
}

/* Passes ahead a pixel can wait in (further jumps wait at the last and are put back). */
#define SHELL_RING 64
#define NO_PIXEL UINT32_MAX

/*
 * The k-th samples of all rays lie on one sphere around the eye (a plane, orthographic).
 * The loop runs over the shells front to back, VL_CHUNK of them at a time: in each pass
 * every pixel of the tile whose next sample lies on those shells takes its step there
 * (VL_CHUNK samples, or a jump over empty bricks, which can put it passes ahead),
 * and the tile's accumulators hold each pixel's brightness between passes. So the tile
 * reads the volume one slab of shells after the other. Each pixel sees its samples in
 * the same order, through the same steps and arithmetic as in ray_ftb, so the image is
 * bit for bit the ray caster's. The tile stops as soon as every pixel is opaque or done.
 */
ALWAYS_INLINE uint64_t shells_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                  vl_shell_pixel *st, vl_accum *acc, vl_sampler sm, vl_compositor m,
                                  int chunked, int g)
{
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    /* acc is free until the end: it holds the pixels in the order their first shell comes */
    uint32_t *order = (uint32_t *)(void *)acc;
    uint32_t n_order = shells_start(ctx, rays, n, st, order, &taken, sm, m, g), next = 0;
    /* the pixels waiting for pass q are a list from wait[q % SHELL_RING], linked by next */
    uint32_t wait[SHELL_RING], waiting = 0;
    for (int b = 0; b < SHELL_RING; b++)
        wait[b] = NO_PIXEL;
    int64_t base = n_order ? rays[order[0]].k0 : 0, q = 0;
    while (next < n_order || waiting) {
        if (!waiting) /* nothing in between: go straight to the next entry */
            q = (rays[order[next]].k0 - base) / VL_CHUNK;
        int64_t k = base + q * VL_CHUNK; /* this pass: shells k .. k + VL_CHUNK - 1 */
        uint32_t list = wait[q % SHELL_RING];
        wait[q % SHELL_RING] = NO_PIXEL;
        for (; next < n_order && rays[order[next]].k0 < k + VL_CHUNK; next++, waiting++) {
            st[order[next]].next = list;
            list = order[next];
        }
        while (list != NO_PIXEL) {
            uint32_t i = list;
            vl_shell_pixel *px = &st[i];
            list = px->next;
            waiting--;
            if (px->k < k + VL_CHUNK) {
                const int64_t *d = rays[i].step_q32;
                int done;
                state s = {px->t, {px->c[0], px->c[1], px->c[2]}};
                if (m == VL_COMPOSITE_PREINT) {
                    /* pre-integrated segments span two samples: a shell at a time, no skipping */
                    advance(px->p_q32, d);
                    uint32_t back = sample(&ctx->vox, px->p_q32, sm);
                    segment(ctx, &s, px->front, back, 0);
                    px->front = back;
                    taken++;
                    px->k++;
                    done = --px->left == 0 || s.t <= stop;
                } else {
                    run_axes ra = run_setup(&rays[i], d);
                    uint32_t passed = ray_step(ctx, &s, px->p_q32, d, &ra, px->left, stop, &taken,
                                               sm, m, chunked, g);
                    px->k += passed;
                    px->left -= passed;
                    done = px->left == 0 || s.t <= stop;
                }
                px->t = s.t;
                for (int c = 0; c < 3; c++)
                    px->c[c] = s.c[c];
                if (done) {
                    px->left = 0;
                    continue;
                }
            }
            /* wait for the pass of the next sample: this one again, or a later one */
            waiting++;
            int64_t due = (px->k - base) / VL_CHUNK;
            if (due <= q) {
                px->next = list;
                list = i;
                continue;
            }
            if (due > q + SHELL_RING - 1)
                due = q + SHELL_RING - 1;
            px->next = wait[due % SHELL_RING];
            wait[due % SHELL_RING] = i;
        }
        q++;
        if (waiting && next == n_order) {
            /* skip the passes nobody waits for */
            int64_t empty = 0;
            while (empty < SHELL_RING - 1 && wait[(q + empty) % SHELL_RING] == NO_PIXEL)
                empty++;
            q += empty;
        }
    }
    shells_finish(ctx, rays, n, st, acc, &taken, sm, m, g);
    return taken;
}

#endif
