/* Internal: the x86-64 backends' shared parts (the AVX-512 backend uses the AVX2 one's
 * where it has nothing wider). */
#ifndef VL_BACKEND_X86_H
#define VL_BACKEND_X86_H

#include "backend.h"
#include "cpu.h"

#if defined(__x86_64__) && !defined(VL_NO_AVX2)
#define VL_HAVE_AVX2 1
vl_sample_chunk_fn vl_avx2_chunk_q15, vl_avx2_chunk_q8, vl_avx2_chunk_q15_zpair,
    vl_avx2_chunk_q8_zpair, vl_avx2_chunk_q15_bytes, vl_avx2_chunk_q8_bytes;
vl_setup_ray_fn vl_avx2_setup_ray;
vl_setup_lanes_fn vl_avx2_setup4;
vl_cover_brick_fn vl_avx2_cover_brick;
#else
#define VL_HAVE_AVX2 0
#endif

#endif
