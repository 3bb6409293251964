/* libFuzzer target: a MetaImage file with inline data, given as bytes, parsed in memory. */
#include <stddef.h>
#include <stdint.h>
#include "vl_volume.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vl_raw_volume v;
    vl_err err;
    if (vl_metaimage_parse_buffer(data, size, "fuzz.mha", &v, &err) == 0) {
        /* Touch every sample so the sanitizers see any read past what was filled. */
        size_t n = (size_t)v.dims[0] * v.dims[1] * v.dims[2];
        volatile double sum = 0;
        for (size_t i = 0; i < n; i++)
            sum += vl_raw_volume_value(&v, i);
        (void)sum;
        vl_raw_volume_free(&v);
    }
    return 0;
}
