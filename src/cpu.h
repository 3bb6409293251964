/* Internal: what the CPU running us has (x86-64 only; elsewhere, nothing). */
#ifndef VL_CPU_H
#define VL_CPU_H

/* AVX2. */
int vl_cpu_avx2(void);
/* AVX-512 F, DQ and BW. */
int vl_cpu_avx512(void);
/* Whether an 8-bit volume's z-pairs (vl_voxels.zpair) can be read by a backend here: the
 * gathers that read them exist (AVX2). */
int vl_cpu_gathers(void);

#endif
