/* The slice inbox: a fixed pool of slots filled by a source, committed at frame start. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "slice_ring.h"
#include "vl_error.h"

typedef struct {
    uint32_t z;
    uint64_t seq;
    uint64_t arrival_us;
} slot_info;

struct vl_slice_inbox {
    vl_slice_inbox_config cfg;
    size_t slice_bytes;
    uint8_t *pixels; /* capacity slots of slice_bytes */
    slot_info *info;

    pthread_mutex_t lock; /* guards everything below */
    uint32_t *free_slots; /* stack of free slot indices */
    uint32_t n_free;
    uint32_t *ready; /* FIFO of published slots, in arrival order */
    uint32_t ready_head, n_ready;
    int have_seq;
    uint64_t last_seq;
    vl_slice_inbox_counters c;

    /* render side only: arrival times of the slices the last commit stored */
    uint64_t *shown_arrivals;
    uint32_t n_shown;
};

uint64_t vl_fw_now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000000u + (uint64_t)t.tv_nsec / 1000u;
}

int vl_slice_inbox_create(vl_slice_inbox **out, const vl_slice_inbox_config *cfg)
{
    *out = NULL;
    size_t ts = vl_type_size(cfg->type);
    if (!cfg->width || !cfg->height || !cfg->depth || !ts)
        return VL_ERR_ARG;
    uint64_t bytes = (uint64_t)cfg->width * cfg->height * ts;
    uint32_t cap = cfg->capacity ? cfg->capacity : cfg->depth + 8;
    if (bytes > ((uint64_t)1 << 28) || (uint64_t)cap * bytes > ((uint64_t)1 << 31))
        return VL_ERR_RANGE;

    vl_slice_inbox *ib = calloc(1, sizeof *ib);
    if (!ib)
        return VL_ERR_NOMEM;
    ib->cfg = *cfg;
    ib->cfg.capacity = cap;
    ib->slice_bytes = (size_t)bytes;
    ib->pixels = malloc((size_t)cap * ib->slice_bytes);
    ib->info = calloc(cap, sizeof *ib->info);
    ib->free_slots = calloc(cap, sizeof *ib->free_slots);
    ib->ready = calloc(cap, sizeof *ib->ready);
    ib->shown_arrivals = calloc(cap, sizeof *ib->shown_arrivals);
    if (!ib->pixels || !ib->info || !ib->free_slots || !ib->ready || !ib->shown_arrivals)
        goto fail_alloc;
    if (pthread_mutex_init(&ib->lock, NULL))
        goto fail_alloc;
    for (uint32_t i = 0; i < cap; i++)
        ib->free_slots[i] = cap - 1 - i;
    ib->n_free = cap;
    *out = ib;
    return VL_OK;

fail_alloc:
    free(ib->pixels);
    free(ib->info);
    free(ib->free_slots);
    free(ib->ready);
    free(ib->shown_arrivals);
    free(ib);
    return VL_ERR_NOMEM;
}

void vl_slice_inbox_destroy(vl_slice_inbox *ib)
{
    if (!ib)
        return;
    pthread_mutex_destroy(&ib->lock);
    free(ib->pixels);
    free(ib->info);
    free(ib->free_slots);
    free(ib->ready);
    free(ib->shown_arrivals);
    free(ib);
}

static void count_drop_locked(vl_slice_inbox *ib, vl_drop_reason why, uint64_t n)
{
    ib->c.dropped_by[why] += n;
    ib->c.dropped += n;
}

/* Sequence bookkeeping; called with the lock held, before the slice is judged, so a
 * gap is counted even when the slice that reveals it is itself dropped. */
static void track_seq_locked(vl_slice_inbox *ib, uint64_t seq)
{
    if (ib->have_seq) {
        if (seq > ib->last_seq + 1)
            count_drop_locked(ib, VL_DROP_GAP, seq - ib->last_seq - 1);
        else if (seq <= ib->last_seq)
            ib->c.resyncs++;
    }
    ib->have_seq = 1;
    ib->last_seq = seq;
}

int vl_slice_inbox_put(vl_slice_inbox *ib, uint32_t z, uint64_t seq, const void *pixels,
                       size_t bytes, uint64_t arrival_us)
{
    pthread_mutex_lock(&ib->lock);
    ib->c.received++;
    track_seq_locked(ib, seq);
    int rc = VL_OK;
    uint32_t slot = 0;
    if (bytes != ib->slice_bytes || !pixels) {
        count_drop_locked(ib, VL_DROP_SIZE, 1);
        rc = VL_ERR_RANGE;
    } else if (z >= ib->cfg.depth) {
        count_drop_locked(ib, VL_DROP_Z, 1);
        rc = VL_ERR_RANGE;
    } else if (!ib->n_free) {
        count_drop_locked(ib, VL_DROP_OVERFLOW, 1);
        rc = VL_ERR_NO_DATA;
    } else {
        slot = ib->free_slots[--ib->n_free];
    }
    pthread_mutex_unlock(&ib->lock);
    if (rc)
        return rc;

    /* The slot is neither free nor ready: only this thread touches it while copying. */
    memcpy(ib->pixels + (size_t)slot * ib->slice_bytes, pixels, bytes);
    ib->info[slot] = (slot_info){z, seq, arrival_us};

    pthread_mutex_lock(&ib->lock);
    ib->ready[(ib->ready_head + ib->n_ready) % ib->cfg.capacity] = slot;
    ib->n_ready++;
    pthread_mutex_unlock(&ib->lock);
    return VL_OK;
}

uint32_t vl_slice_inbox_room(vl_slice_inbox *ib)
{
    pthread_mutex_lock(&ib->lock);
    uint32_t n = ib->n_free;
    pthread_mutex_unlock(&ib->lock);
    return n;
}

void vl_slice_inbox_note_drop(vl_slice_inbox *ib, vl_drop_reason why, uint64_t n)
{
    if (why >= VL_DROP_REASONS)
        return;
    pthread_mutex_lock(&ib->lock);
    ib->c.received += n;
    count_drop_locked(ib, why, n);
    pthread_mutex_unlock(&ib->lock);
}

void vl_slice_inbox_resync(vl_slice_inbox *ib)
{
    pthread_mutex_lock(&ib->lock);
    ib->have_seq = 0;
    pthread_mutex_unlock(&ib->lock);
}

int vl_slice_inbox_commit(vl_slice_inbox *ib, vl_volume *v)
{
    /* Take only what is published now: slices published while we store these belong
     * to the next frame. */
    pthread_mutex_lock(&ib->lock);
    uint32_t n = ib->n_ready, head = ib->ready_head;
    pthread_mutex_unlock(&ib->lock);

    int rc = VL_OK;
    uint32_t stored = 0, failed = 0;
    ib->n_shown = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t slot = ib->ready[(head + i) % ib->cfg.capacity];
        const slot_info *si = &ib->info[slot];
        int r = vl_volume_put_slice(v, si->z, ib->pixels + (size_t)slot * ib->slice_bytes,
                                    ib->cfg.type, si->seq);
        if (r) {
            rc = r;
            failed++;
        } else {
            ib->shown_arrivals[ib->n_shown++] = si->arrival_us;
            stored++;
        }
    }

    pthread_mutex_lock(&ib->lock);
    for (uint32_t i = 0; i < n; i++)
        ib->free_slots[ib->n_free++] = ib->ready[(head + i) % ib->cfg.capacity];
    ib->ready_head = (head + n) % ib->cfg.capacity;
    ib->n_ready -= n;
    ib->c.committed += stored;
    if (failed)
        count_drop_locked(ib, VL_DROP_SIZE, failed);
    if (stored)
        ib->c.frames++;
    pthread_mutex_unlock(&ib->lock);
    return rc ? rc : (int)stored;
}

void vl_slice_inbox_frame_shown(vl_slice_inbox *ib, uint64_t shown_us)
{
    pthread_mutex_lock(&ib->lock);
    for (uint32_t i = 0; i < ib->n_shown; i++) {
        uint64_t a = ib->shown_arrivals[i];
        uint64_t lat = shown_us > a ? shown_us - a : 0;
        if (!ib->c.latency_count || lat < ib->c.latency_min_us)
            ib->c.latency_min_us = lat;
        if (lat > ib->c.latency_max_us)
            ib->c.latency_max_us = lat;
        ib->c.latency_sum_us += lat;
        ib->c.latency_count++;
    }
    ib->n_shown = 0;
    pthread_mutex_unlock(&ib->lock);
}

vl_slice_inbox_counters vl_slice_inbox_get_counters(vl_slice_inbox *ib)
{
    pthread_mutex_lock(&ib->lock);
    vl_slice_inbox_counters c = ib->c;
    pthread_mutex_unlock(&ib->lock);
    return c;
}

void vl_slice_inbox_format_counters(const vl_slice_inbox_counters *c, char *buf, size_t len)
{
    double mean = c->latency_count ? (double)c->latency_sum_us / c->latency_count : 0;
    snprintf(buf, len,
             "received %llu, committed %llu, dropped %llu (gap %llu, size %llu, z %llu, "
             "overflow %llu, corrupt %llu), resyncs %llu, latency min/mean/max %.2f/%.2f/%.2f ms",
             (unsigned long long)c->received, (unsigned long long)c->committed,
             (unsigned long long)c->dropped, (unsigned long long)c->dropped_by[VL_DROP_GAP],
             (unsigned long long)c->dropped_by[VL_DROP_SIZE],
             (unsigned long long)c->dropped_by[VL_DROP_Z],
             (unsigned long long)c->dropped_by[VL_DROP_OVERFLOW],
             (unsigned long long)c->dropped_by[VL_DROP_CORRUPT], (unsigned long long)c->resyncs,
             c->latency_min_us / 1000.0, mean / 1000.0, c->latency_max_us / 1000.0);
}
