/* Empty-space skipping: which bricks the frame's transfer table makes invisible, and how
 * far from each brick the nearest visible one is (the loops jump that far at once). */
#include <string.h>
#include "skip.h"
#include "precision.h"
#include "vl_alloc.h"

int vl_skip_init(vl_skip *k, size_t bricks)
{
    memset(k, 0, sizeof *k);
    k->empty = vl_calloc(bricks, 1);
    k->empty_prev = vl_calloc(bricks, 1);
    k->skip = vl_calloc(bricks, 1);
    k->scratch = vl_calloc(bricks, 1);
    k->visible_prefix = vl_calloc(VL_TF_ENTRIES + 1, sizeof *k->visible_prefix);
    return k->empty && k->empty_prev && k->skip && k->scratch && k->visible_prefix ? 0 : -1;
}

size_t vl_skip_bytes(size_t bricks)
{
    return 4 * bricks + (VL_TF_ENTRIES + 1) * sizeof(uint32_t);
}

void vl_skip_free(vl_skip *k)
{
    vl_free(k->empty);
    vl_free(k->empty_prev);
    vl_free(k->skip);
    vl_free(k->scratch);
    vl_free(k->visible_prefix);
    memset(k, 0, sizeof *k);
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
static void skip_distances(vl_skip *k, const uint32_t n[3])
{
    size_t count = (size_t)n[0] * n[1] * n[2];
    for (size_t i = 0; i < count; i++)
        k->skip[i] = k->empty[i] ? 255 : 0;
    chebyshev_pass(k->scratch, k->skip, n, 0);
    chebyshev_pass(k->skip, k->scratch, n, 1);
    chebyshev_pass(k->scratch, k->skip, n, 2);
    memcpy(k->skip, k->scratch, count);
}

/*
 * A brick is empty when every table entry its value range can reach is invisible: then
 * skipping its samples gives exactly the pixels that sampling them would (an invisible
 * sample changes neither colour nor transmittance, in every compositor). The marks are
 * recomputed every frame (a few thousand bricks), so slices written since the last frame
 * are covered; the distances only when a mark changed. Pre-integrated segments span two
 * samples, so they never skip.
 */
uint32_t vl_skip_update(vl_skip *k, vl_bricks b, const vl_tf_table *tf, vl_compositor m,
                        int enabled)
{
    size_t n = (size_t)b.n[0] * b.n[1] * b.n[2];
    uint32_t invisible_below_q16 = 0;
    if (!enabled || m == VL_COMPOSITE_PREINT) {
        memset(k->empty, 0, n);
    } else {
        uint32_t entries = m == VL_COMPOSITE_Q15_FAST ? VL_FAST_TF_ENTRIES : VL_TF_ENTRIES;
        uint32_t shift = m == VL_COMPOSITE_Q15_FAST ? VL_FAST_TF_SHIFT : VL_TF_SHIFT;
        k->visible_prefix[0] = 0;
        for (uint32_t i = 0; i < entries; i++)
            k->visible_prefix[i + 1] = k->visible_prefix[i] + (uint32_t)visible_entry(tf, i, m);
        uint32_t round = 1u << (shift - 1), first = 0;
        while (first < entries && k->visible_prefix[first + 1] == 0)
            first++;
        /* q16 looks up entry (q16 + round) >> shift: below the first visible entry's range
         * every value is invisible */
        invisible_below_q16 = first == entries ? 65536u : first ? (first << shift) - round : 0;
        for (size_t i = 0; i < n; i++) {
            uint32_t lo = (b.min_q16[i] + round) >> shift, hi = (b.max_q16[i] + round) >> shift;
            k->empty[i] = k->visible_prefix[hi + 1] == k->visible_prefix[lo];
        }
    }
    if (k->valid && !memcmp(k->empty, k->empty_prev, n))
        return invisible_below_q16;
    skip_distances(k, b.n);
    memcpy(k->empty_prev, k->empty, n);
    k->valid = 1;
    return invisible_below_q16;
}
