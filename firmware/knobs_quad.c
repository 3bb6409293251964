/* Quadrature decoding from line levels, and button debounce: pure state machines. */
#include "knob.h"
#include "vl_error.h"

/* Position of a state (A << 1 | B) in the Gray cycle 00 -> 01 -> 11 -> 10 (clockwise). */
static const uint8_t gray_index[4] = {0, 1, 3, 2};

int vl_quad_init(vl_quad *q, int steps_per_detent, unsigned a, unsigned b)
{
    if (steps_per_detent != VL_QUAD_FULL_STEP && steps_per_detent != VL_QUAD_HALF_STEP)
        return VL_ERR_ARG; /* one step per detent cannot tell bounce from a turn */
    q->pos = 0;
    q->detent_pos = 0;
    q->skipped = 0;
    q->state = (uint8_t)((a ? 2 : 0) | (b ? 1 : 0));
    q->prev_state = 4;
    q->dir = 0;
    q->pending = 0;
    q->steps = (uint8_t)steps_per_detent;
    return VL_OK;
}

int vl_quad_feed(vl_quad *q, unsigned a, unsigned b)
{
    uint8_t next = (uint8_t)((a ? 2 : 0) | (b ? 1 : 0));
    if (next == q->state)
        return 0; /* an edge whose line is back where it was: bounce, or a lost pair */
    int diff = (gray_index[next] - gray_index[q->state]) & 3;
    int back = next == q->prev_state;
    q->prev_state = q->state;
    q->state = next;
    if (diff == 2) {
        /* Both lines changed: one state went unseen. It lies in the direction of travel;
         * before any travel, wait for the next single step to say. */
        q->skipped++;
        if (q->dir)
            q->pos += 2 * q->dir;
        else
            q->pending = 1;
    } else {
        int d = diff == 1 ? 1 : -1;
        if (q->pending) {
            q->pos += 2 * d;
            q->pending = 0;
        }
        q->pos += d;
        if (!back || !q->dir)
            q->dir = (int8_t)d;
    }
    /* Emit on reaching the next boundary only: bounce across a boundary cannot repeat it. */
    int detents = 0;
    while (q->pos - q->detent_pos >= q->steps) {
        q->detent_pos += q->steps;
        detents++;
    }
    while (q->pos - q->detent_pos <= -(int32_t)q->steps) {
        q->detent_pos -= q->steps;
        detents--;
    }
    return detents;
}

void vl_debounce_init(vl_debounce *d, unsigned level, uint32_t debounce_us)
{
    d->last_edge_us = 0;
    d->debounce_us = debounce_us;
    d->stable = level ? 1 : 0;
    d->waiting = 0;
}

void vl_debounce_edge(vl_debounce *d, uint64_t t_us)
{
    d->last_edge_us = t_us;
    d->waiting = 1;
}

int vl_debounce_due(const vl_debounce *d, uint64_t now_us, uint64_t *wait_us)
{
    uint64_t at = d->last_edge_us + d->debounce_us;
    if (wait_us)
        *wait_us = d->waiting && now_us < at ? at - now_us : 0;
    return d->waiting && now_us >= at;
}

int vl_debounce_settle(vl_debounce *d, unsigned level)
{
    uint8_t l = level ? 1 : 0;
    d->waiting = 0;
    if (l == d->stable)
        return 0;
    d->stable = l;
    return l ? 1 : -1;
}
