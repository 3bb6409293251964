/* Internal: one backend per instruction set, the operations of the hot path that a CPU's
 * vector unit can do faster. The renderer picks one in vl_renderer_prepare; the loops
 * and the set-up call through its table and never test the CPU themselves. */
#ifndef VL_BACKEND_H
#define VL_BACKEND_H

#include <stdint.h>
#include "cover.h"
#include "raycast.h"
#include "setup.h"

/*
 * Every operation gives the same bits as the plain C code (the tests compare them). A
 * backend leaves NULL what it has no faster way for; the scalar backend fills what must
 * always exist. Adding an instruction set: one file src/backend_<isa>.c that defines a
 * const vl_backend, and one entry in vl_backends[] (src/backend.c). See
 * docs/architecture.md.
 */

/* vl_sample_chunk_fn: see raycast.h. The voxel layouts a chunk sampler reads
 * (vl_voxels): a 16-bit volume's rows, an 8-bit volume's z-pairs, its bytes. */
typedef enum { VL_LAYOUT_ROWS16, VL_LAYOUT_ZPAIRS, VL_LAYOUT_ROWS8, VL_LAYOUT_COUNT } vl_layout;

/* The rays of pixels px .. px + lanes - 1 of row py, as vl_setup_ray_plain makes them (cut
 * to the cover), for a frame with lanes_ok set; a bit per pixel whose ray hits the box
 * (its ray written; the others' left alone). */
typedef unsigned vl_setup_lanes_fn(const vl_setup_frame *f, uint32_t px, uint32_t py,
                                   vl_ray_fx *const ray[]);

/* One pixel's ray, cut to the cover: vl_setup_ray_plain(f, px, py, ray, 1). */
typedef int vl_setup_ray_fn(const vl_setup_frame *f, uint32_t px, uint32_t py, vl_ray_fx *ray);

/* vl_cover_brick_fn (cover.h): the blocks b->i0 .. b->i1, b->j0 .. b->j1 of cover (stride
 * blocks a row, whole groups of four) take in brick b's depths where their rays can meet
 * it. */

/* The most pixels a many-at-once set-up takes. */
#define VL_SETUP_LANES_MAX 8

/* Many-at-once set-up: a width (at most VL_SETUP_LANES_MAX) and its function. */
typedef struct {
    unsigned lanes; /* 0: none */
    vl_setup_lanes_fn *fn;
} vl_setup_lanes;

typedef struct {
    const char *name;
    /* Whether this CPU can run the backend (checked once per frame). */
    int (*available)(void);
    /* The widest vector it uses, in bits (render.simd = VL_SIMD_AVX2 takes 256 at most). */
    unsigned vector_bits;
    /* Chunk samplers per sampler kind (vl_sampler) and voxel layout (vl_layout). All or
     * none: where NULL, the loops sample one at a time in C, compositing as they go. */
    vl_sample_chunk_fn *chunk[VL_SAMPLER_COUNT][VL_LAYOUT_COUNT];
    vl_setup_ray_fn *setup_ray;     /* never NULL */
    vl_setup_lanes setup_lanes[2];  /* widest first; the row's tail takes the next */
    vl_cover_brick_fn *cover_brick; /* never NULL */
} vl_backend;

/* The scalar backend: plain C, every CPU. Its set-up and cover operations are also the
 * ones a backend takes that has no faster way for them. */
extern const vl_backend vl_backend_scalar;
vl_setup_ray_fn vl_scalar_setup_ray;
vl_cover_brick_fn vl_scalar_cover_brick;

/* The backend for render.simd (0: scalar; 1: the best this CPU has; VL_SIMD_AVX2: the
 * best with 8 lanes at most): never NULL. */
const vl_backend *vl_backend_choose(int simd);

#endif
