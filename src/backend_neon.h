/* Internal: the NEON sample path for aarch64 and armhf (integer NEON only). */
#ifndef VL_BACKEND_NEON_H
#define VL_BACKEND_NEON_H

#include <stdint.h>
#include "raycast.h"

/* Whether this build has the NEON sampler at all (ARMv7-A and later, or AArch64). */
#if (defined(__aarch64__) || (defined(__arm__) && defined(__ARM_ARCH) && __ARM_ARCH >= 7)) &&      \
    !defined(VL_NO_NEON)
#define VL_HAVE_NEON 1
#else
#define VL_HAVE_NEON 0
#endif

/*
 * Whether the CPU runs the NEON sampler. AArch64 always has Advanced SIMD; a 32-bit
 * build whose baseline already includes NEON (-mfpu=neon*) has it too. Otherwise the
 * program says so at start-up from what the kernel reports (the core reads no OS
 * interface): vl_neon_set_available(getauxval(AT_HWCAP) & HWCAP_NEON). Not thread-safe:
 * call it before the first frame.
 */
int vl_neon_available(void);
void vl_neon_set_available(int has_neon);

/*
 * The trilinear values of the VL_CHUNK samples p + j d (j = 0 .. VL_CHUNK - 1) from the
 * 16-bit voxels (the _bytes ones: from an 8-bit volume's bytes), into out, and the largest value of each eight into top: the scalar
 * sampler's arithmetic lane by lane, with Q15 weights (VL_SAMPLE_TRILINEAR) or Q8 ones
 * (VL_SAMPLE_TRILINEAR_Q8), so the same bits. steps, when valid for d, gives the offsets
 * j d (an orthographic view's shared direction); else they are computed. Samples past
 * the ray's end read inside the volume (their indices are clamped to last_corner) and
 * are for the caller to ignore. Only where VL_HAVE_NEON and vl_neon_available().
 */
void vl_neon_sample_chunk_q15(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                              const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                              uint32_t top[VL_CHUNK / 8]);
void vl_neon_sample_chunk_q8(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                             const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                             uint32_t top[VL_CHUNK / 8]);
void vl_neon_sample_chunk_q15_bytes(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                    const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                                    uint32_t top[VL_CHUNK / 8]);
void vl_neon_sample_chunk_q8_bytes(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                   const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                                   uint32_t top[VL_CHUNK / 8]);

#endif
