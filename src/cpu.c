/* What the CPU running us has, asked once per question of the compiler's run-time check. */
#include "cpu.h"

int vl_cpu_avx2(void)
{
#if defined(__x86_64__) && !defined(VL_NO_AVX2)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
#else
    return 0;
#endif
}

int vl_cpu_avx512(void)
{
#if defined(__x86_64__) && !defined(VL_NO_AVX2)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw");
#else
    return 0;
#endif
}

int vl_cpu_gathers(void)
{
    return vl_cpu_avx2();
}
