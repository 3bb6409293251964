/* The core's allocator hooks, defaulting to the C library. */
#include <stdlib.h>
#include "vl_alloc.h"

static vl_allocator allocator = {calloc, free};

void vl_set_allocator(const vl_allocator *a)
{
    allocator.calloc_fn = a ? a->calloc_fn : calloc;
    allocator.free_fn = a ? a->free_fn : free;
}

void *vl_calloc(size_t n, size_t size)
{
    if (size && n > (size_t)-1 / size)
        return NULL;
    return allocator.calloc_fn(n, size);
}

void vl_free(void *p)
{
    if (p) /* a hook need not accept NULL */
        allocator.free_fn(p);
}
