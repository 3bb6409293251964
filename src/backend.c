/* The list of backends, and the choice of one per frame. */
#include "backend.h"
#include "backend_neon.h"
#include "backend_x86.h"
#include "scene.h"

#if VL_HAVE_AVX2
extern const vl_backend vl_backend_avx2, vl_backend_avx512;
#endif
#if VL_HAVE_NEON
extern const vl_backend vl_backend_neon;
#endif

/* Best first: the first one the CPU can run (and render.simd allows) is taken. An
 * instruction set's backend is added here. */
static const vl_backend *const vl_backends[] = {
#if VL_HAVE_AVX2
    &vl_backend_avx512,
    &vl_backend_avx2,
#endif
#if VL_HAVE_NEON
    &vl_backend_neon,
#endif
    &vl_backend_scalar,
};

const vl_backend *vl_backend_choose(int simd)
{
    if (!simd)
        return &vl_backend_scalar;
    unsigned widest = simd == VL_SIMD_AVX2 ? 256 : ~0u;
    for (size_t i = 0; i < sizeof vl_backends / sizeof vl_backends[0]; i++) {
        const vl_backend *b = vl_backends[i];
        if (b->vector_bits <= widest && b->available())
            return b;
    }
    return &vl_backend_scalar;
}
