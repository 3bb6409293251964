/* Internal: the one list of loop kinds, every combination of sampler, compositor, order,
 * chunked sampling and grey compositing that vl_renderer_prepare can choose. The sample
 * loops are generated from it (raycast_loops.c), and so is the table they are looked up
 * in: a kind not listed here has no loop. */
#ifndef VL_LOOP_KINDS_H
#define VL_LOOP_KINDS_H

/*
 * X(V, SMN, MN, SM, M, ORDER, CHUNKED, GREY, LOOPS): V, SMN and MN name the functions
 * (ftb<V>_<SMN>_<MN>, group<V>_..., shells<V>_...; btf_<SMN>_<MN> back to front: c for
 * chunked, g for grey); SM the sampler, M the compositor, ORDER FTB or BTF; LOOPS the
 * loops the kind has: RGS the ray, group and shells loops; RG no shells; RS no group (pre-integrated
 * segments span two samples, so they are taken one ray at a time); R the ray loop
 * alone (shells composite front to back only).
 *
 * Which exist: the fast preset pairs the Q8 weights with its Q15 table, the others the
 * Q15 weights with theirs, nearest goes with every preset. A chunk sampler exists only
 * for trilinear sampling; grey tables and chunks are used front to back, and never by
 * pre-integrated segments (their own table).
 */
#define VL_FTB_TRILINEAR(X, SMN, SM, MN, M)                                                        \
    X(, SMN, MN, SM, M, FTB, 0, 0, RGS)                                                            \
    X(g, SMN, MN, SM, M, FTB, 0, 1, RGS)                                                           \
    X(c, SMN, MN, SM, M, FTB, 1, 0, RGS)                                                           \
    X(cg, SMN, MN, SM, M, FTB, 1, 1, RGS)
#define VL_FTB_NEAREST(X, MN, M)                                                                   \
    X(, near, MN, VL_SAMPLE_NEAREST, M, FTB, 0, 0, RGS)                                            \
    X(g, near, MN, VL_SAMPLE_NEAREST, M, FTB, 0, 1, RGS)
#define VL_BTF(X, SMN, SM, MN, M) X(, SMN, MN, SM, M, BTF, 0, 0, R)
/* The effects: front to back, ray and group loops (RG), chunked where the backend has a
 * chunk sampler (each sample's position is then the chunk's start plus j steps). */
#define VL_FTB_EFFECT(X, MN, M)                                                                    \
    X(, tri, MN, VL_SAMPLE_TRILINEAR, M, FTB, 0, 0, RG)                                            \
    X(c, tri, MN, VL_SAMPLE_TRILINEAR, M, FTB, 1, 0, RG)                                           \
    X(, near, MN, VL_SAMPLE_NEAREST, M, FTB, 0, 0, RG)

#define VL_LOOP_KINDS(X)                                                                           \
    VL_FTB_TRILINEAR(X, tri, VL_SAMPLE_TRILINEAR, q30, VL_COMPOSITE_Q30)                           \
    VL_FTB_TRILINEAR(X, tri, VL_SAMPLE_TRILINEAR, q15, VL_COMPOSITE_Q15)                           \
    VL_FTB_TRILINEAR(X, tri8, VL_SAMPLE_TRILINEAR_Q8, q15fast, VL_COMPOSITE_Q15_FAST)              \
    VL_FTB_NEAREST(X, q30, VL_COMPOSITE_Q30)                                                       \
    VL_FTB_NEAREST(X, q15, VL_COMPOSITE_Q15)                                                       \
    VL_FTB_NEAREST(X, q15fast, VL_COMPOSITE_Q15_FAST)                                              \
    X(, tri, preint, VL_SAMPLE_TRILINEAR, VL_COMPOSITE_PREINT, FTB, 0, 0, RS)                      \
    X(, tri8, preint, VL_SAMPLE_TRILINEAR_Q8, VL_COMPOSITE_PREINT, FTB, 0, 0, RS)                  \
    X(, near, preint, VL_SAMPLE_NEAREST, VL_COMPOSITE_PREINT, FTB, 0, 0, RS)                       \
    VL_BTF(X, tri, VL_SAMPLE_TRILINEAR, q30, VL_COMPOSITE_Q30)                                     \
    VL_BTF(X, tri, VL_SAMPLE_TRILINEAR, q15, VL_COMPOSITE_Q15)                                     \
    VL_BTF(X, tri8, VL_SAMPLE_TRILINEAR_Q8, q15fast, VL_COMPOSITE_Q15_FAST)                        \
    VL_BTF(X, tri, VL_SAMPLE_TRILINEAR, preint, VL_COMPOSITE_PREINT)                               \
    VL_BTF(X, tri8, VL_SAMPLE_TRILINEAR_Q8, preint, VL_COMPOSITE_PREINT)                           \
    VL_BTF(X, near, VL_SAMPLE_NEAREST, q30, VL_COMPOSITE_Q30)                                      \
    VL_BTF(X, near, VL_SAMPLE_NEAREST, q15, VL_COMPOSITE_Q15)                                      \
    VL_BTF(X, near, VL_SAMPLE_NEAREST, q15fast, VL_COMPOSITE_Q15_FAST)                             \
    VL_BTF(X, near, VL_SAMPLE_NEAREST, preint, VL_COMPOSITE_PREINT)                                \
    VL_FTB_EFFECT(X, shade, VL_COMPOSITE_SHADED)                                                   \
    VL_FTB_EFFECT(X, shadegop, VL_COMPOSITE_SHADED_GOP)                                            \
    VL_FTB_EFFECT(X, scatter, VL_COMPOSITE_SCATTER)                                                \
    VL_FTB_EFFECT(X, shadescatter, VL_COMPOSITE_SHADED_SCATTER)                                    \
    VL_FTB_EFFECT(X, shadegopscatter, VL_COMPOSITE_SHADED_GOP_SCATTER)

#endif
