/* The thread pool: every item runs exactly once per run, on a worker index below the
 * pool's size and the run's limit, run after run on the same threads; the shared pool
 * grows when asked for more. */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include "vl_pool.h"

#define ITEMS 1000

typedef struct {
    atomic_int count[ITEMS];
    atomic_int bad_worker;
    uint32_t limit;
    atomic_uint max_worker;
} run_ctx;

static void item(void *ctx, uint32_t i, uint32_t worker)
{
    run_ctx *c = ctx;
    atomic_fetch_add(&c->count[i], 1);
    if (worker >= c->limit)
        atomic_store(&c->bad_worker, 1);
    unsigned m = atomic_load(&c->max_worker);
    while (worker > m && !atomic_compare_exchange_weak(&c->max_worker, &m, worker))
        ;
    /* uneven work, so that items spread over the workers */
    volatile unsigned x = 0;
    for (unsigned k = 0; k < (i % 7) * 200; k++)
        x += k;
    (void)x;
}

static int check_run(vl_pool *p, uint32_t n, uint32_t max_workers)
{
    static run_ctx c;
    for (int i = 0; i < ITEMS; i++)
        atomic_init(&c.count[i], 0);
    atomic_init(&c.bad_worker, 0);
    atomic_init(&c.max_worker, 0);
    uint32_t size = vl_pool_threads(p);
    c.limit = max_workers && max_workers < size ? max_workers : size;
    vl_pool_run(p, n, item, &c, max_workers);
    for (uint32_t i = 0; i < ITEMS; i++) {
        int want = i < n ? 1 : 0;
        if (atomic_load(&c.count[i]) != want) {
            fprintf(stderr, "FAIL item %u ran %d times (n %u, max_workers %u)\n", i,
                    atomic_load(&c.count[i]), n, max_workers);
            return 1;
        }
    }
    if (atomic_load(&c.bad_worker)) {
        fprintf(stderr, "FAIL a worker index reached the limit %u\n", c.limit);
        return 1;
    }
    return 0;
}

int main(void)
{
    int fails = 0;
    vl_pool *p;
    if (vl_pool_create(&p, 4)) {
        fprintf(stderr, "FAIL create\n");
        return 1;
    }
    if (vl_pool_threads(p) != 4) {
        fprintf(stderr, "FAIL 4 threads asked, %u made\n", vl_pool_threads(p));
        fails++;
    }
    /* many runs back to back: a worker that missed or repeated a run shows as a count */
    for (int r = 0; r < 300; r++)
        fails += check_run(p, (uint32_t)(r * 37 % ITEMS), (uint32_t)(r % 6));
    fails += check_run(p, 0, 0);
    fails += check_run(p, 1, 0);
    vl_pool_destroy(p);

    vl_pool *s1 = vl_pool_shared(2);
    vl_pool *s2 = vl_pool_shared(1);
    if (!s1 || s1 != s2 || vl_pool_threads(s1) < 2) {
        fprintf(stderr, "FAIL the shared pool is not reused for a smaller request\n");
        fails++;
    }
    vl_pool *s3 = vl_pool_shared(6);
    if (!s3 || vl_pool_threads(s3) < 6) {
        fprintf(stderr, "FAIL the shared pool did not grow to 6\n");
        fails++;
    } else {
        fails += check_run(s3, ITEMS, 0);
    }
    printf("%d failure(s)\n", fails);
    return fails != 0;
}
