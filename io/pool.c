/* The thread pool: persistent workers that sleep between runs (see vl_pool.h). */
#define _DEFAULT_SOURCE
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>
#include "vl_error.h"
#include "vl_pool.h"

struct vl_pool {
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    pthread_t tid[VL_POOL_MAX_THREADS];
    uint32_t started;     /* worker threads running, the caller not counted */
    uint64_t generation;  /* bumped per run: a worker takes each run once */
    uint32_t active;      /* workers still inside the current run */
    uint32_t run_workers; /* workers 1..run_workers-1 join this run */
    int quit;
    vl_pool_fn fn;
    void *ctx;
    uint32_t n_items;
    atomic_uint next;
};

uint32_t vl_pool_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (uint32_t)n;
}

static void take_items(vl_pool *p, uint32_t worker)
{
    for (;;) {
        uint32_t i = atomic_fetch_add(&p->next, 1);
        if (i >= p->n_items)
            break;
        p->fn(p->ctx, i, worker);
    }
}

typedef struct {
    vl_pool *p;
    uint32_t worker;
} worker_arg;

static void *worker_main(void *arg)
{
    worker_arg *wa = arg;
    vl_pool *p = wa->p;
    uint32_t me = wa->worker;
    free(wa);
    uint64_t seen = 0;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->quit && p->generation == seen)
            pthread_cond_wait(&p->wake, &p->lock);
        if (p->quit)
            break;
        seen = p->generation;
        if (me >= p->run_workers)
            continue;
        pthread_mutex_unlock(&p->lock);
        take_items(p, me);
        pthread_mutex_lock(&p->lock);
        if (--p->active == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

int vl_pool_create(vl_pool **out, uint32_t threads)
{
    *out = NULL;
    if (!threads)
        threads = vl_pool_cpu_count();
    if (threads > VL_POOL_MAX_THREADS)
        threads = VL_POOL_MAX_THREADS;
    vl_pool *p = calloc(1, sizeof *p);
    if (!p)
        return VL_ERR_NOMEM;
    if (pthread_mutex_init(&p->lock, NULL))
        goto fail_free;
    if (pthread_cond_init(&p->wake, NULL))
        goto fail_lock;
    if (pthread_cond_init(&p->done, NULL))
        goto fail_wake;
    atomic_init(&p->next, 0);
    for (uint32_t i = 1; i < threads; i++) {
        worker_arg *wa = malloc(sizeof *wa);
        if (!wa)
            break;
        wa->p = p;
        wa->worker = p->started + 1;
        if (pthread_create(&p->tid[p->started], NULL, worker_main, wa)) {
            free(wa);
            break;
        }
        p->started++;
    }
    *out = p;
    return VL_OK;

fail_wake:
    pthread_cond_destroy(&p->wake);
fail_lock:
    pthread_mutex_destroy(&p->lock);
fail_free:
    free(p);
    return VL_ERR_NOMEM;
}

void vl_pool_destroy(vl_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->quit = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (uint32_t i = 0; i < p->started; i++)
        pthread_join(p->tid[i], NULL);
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->wake);
    pthread_mutex_destroy(&p->lock);
    free(p);
}

uint32_t vl_pool_threads(const vl_pool *p)
{
    return p->started + 1;
}

void vl_pool_run(vl_pool *p, uint32_t n_items, vl_pool_fn fn, void *ctx, uint32_t max_workers)
{
    uint32_t workers = p->started + 1;
    if (max_workers && max_workers < workers)
        workers = max_workers;
    if (workers > n_items)
        workers = n_items ? n_items : 1;
    p->fn = fn;
    p->ctx = ctx;
    p->n_items = n_items;
    atomic_store(&p->next, 0);
    if (workers > 1) {
        pthread_mutex_lock(&p->lock);
        p->run_workers = workers;
        p->active = workers - 1;
        p->generation++;
        pthread_cond_broadcast(&p->wake);
        pthread_mutex_unlock(&p->lock);
    }
    take_items(p, 0);
    if (workers > 1) {
        pthread_mutex_lock(&p->lock);
        while (p->active)
            pthread_cond_wait(&p->done, &p->lock);
        pthread_mutex_unlock(&p->lock);
    }
}

static vl_pool *shared_pool;

static void destroy_shared(void)
{
    vl_pool_destroy(shared_pool);
    shared_pool = NULL;
}

vl_pool *vl_pool_shared(uint32_t threads)
{
    uint32_t want = threads ? threads : vl_pool_cpu_count();
    if (want > VL_POOL_MAX_THREADS)
        want = VL_POOL_MAX_THREADS;
    if (shared_pool && vl_pool_threads(shared_pool) >= want)
        return shared_pool;
    static int registered;
    if (!registered)
        registered = !atexit(destroy_shared);
    vl_pool_destroy(shared_pool);
    shared_pool = NULL;
    if (vl_pool_create(&shared_pool, want))
        shared_pool = NULL;
    return shared_pool;
}
