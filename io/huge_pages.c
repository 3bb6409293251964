/* An allocator for the core that asks for huge pages for its large arrays. */
#define _DEFAULT_SOURCE /* madvise */
#include <stdint.h>
#include <stdlib.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#include "vl_alloc.h"
#include "vl_io.h"

/* Arrays this large are the voxel copies: their samples cross a plane, and so a 4 KiB
 * page, nearly every step, and the small pages' TLB misses cost a sparse view a few
 * per cent. */
#define HUGE_ARRAY ((size_t)8 << 20)

static void *huge_calloc(size_t n, size_t size)
{
    void *p = calloc(n, size);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    /* calloc's large blocks are fresh mappings, untouched: asked before the first write,
     * the kernel backs the 2 MiB-aligned part with huge pages where it gives them on
     * request (transparent huge pages in "madvise" mode); only a hint, refused or not */
    if (p && size && n >= HUGE_ARRAY / size) {
        const uintptr_t huge = (uintptr_t)2 << 20;
        uintptr_t a = ((uintptr_t)p + huge - 1) & ~(huge - 1);
        uintptr_t e = ((uintptr_t)p + n * size) & ~(huge - 1);
        if (e > a)
            (void)madvise((void *)a, e - a, MADV_HUGEPAGE);
    }
#endif
    return p;
}

void vl_use_huge_pages(void)
{
    static const vl_allocator a = {huge_calloc, free};
    vl_set_allocator(&a);
}
