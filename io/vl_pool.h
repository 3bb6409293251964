/* The thread pool: one set of persistent worker threads for the whole program. */
#ifndef VL_POOL_H
#define VL_POOL_H

#include <stdint.h>

/*
 * vl_pool_run(p, n, fn, ctx, max_workers) calls fn(ctx, item, worker) once for every item
 * in 0..n-1, spread over at most max_workers threads (0 = all of the pool's), the calling
 * thread being worker 0, and returns when every call has returned. Items are taken in
 * increasing order, one at a time, so uneven items balance themselves. Workers sleep on a
 * condition variable between runs: nothing is created or joined per run.
 *
 * One run at a time per pool (the caller's thread is part of it); fn must not call
 * vl_pool_run on the same pool.
 */
typedef struct vl_pool vl_pool;
typedef void (*vl_pool_fn)(void *ctx, uint32_t item, uint32_t worker);

#define VL_POOL_MAX_THREADS 256

/* threads: the workers, the caller included; 0 = one per online core. Threads that
 * cannot be started leave their share to the others (the pool is then smaller). */
int vl_pool_create(vl_pool **out, uint32_t threads);
void vl_pool_destroy(vl_pool *p);
uint32_t vl_pool_threads(const vl_pool *p);
void vl_pool_run(vl_pool *p, uint32_t n_items, vl_pool_fn fn, void *ctx, uint32_t max_workers);

/* The process's pool, made on first use with at least `threads` workers (0 = one per
 * core) and remade larger if a later caller asks for more. Not for concurrent callers.
 * NULL only when out of memory; the caller then runs the items itself. */
vl_pool *vl_pool_shared(uint32_t threads);
/* Online cores, at least 1. */
uint32_t vl_pool_cpu_count(void);

#endif
