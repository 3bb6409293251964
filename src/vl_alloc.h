/* Allocation hooks: the core allocates only at creation, through these (overridable). */
#ifndef VL_ALLOC_H
#define VL_ALLOC_H

#include <stddef.h>

typedef struct {
    void *(*calloc_fn)(size_t n, size_t size);
    void (*free_fn)(void *p);
} vl_allocator;

/* Replaces the allocator (NULL restores calloc/free). Not thread-safe; call at start-up. */
void vl_set_allocator(const vl_allocator *a);
void *vl_calloc(size_t n, size_t size);
void vl_free(void *p);

#endif
