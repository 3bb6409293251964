/* libFuzzer target: the image decoders (PFM, PGM, PPM, and PNG through libpng) on any bytes. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "vl_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vl_image img;
    vl_err err;
    if (vl_image_decode(data, size, "fuzz", &img, &err) != 0) {
        /* A failure leaves nothing to free and says so in one line. */
        if (img.pixels || !memchr(err.msg, '\0', sizeof err.msg) || strchr(err.msg, '\n'))
            abort();
        return 0;
    }
    if (img.width == 0 || img.height == 0 || img.width > VL_IMAGE_MAX_SIDE ||
        img.height > VL_IMAGE_MAX_SIDE || (uint64_t)img.width * img.height > VL_IMAGE_MAX_PIXELS ||
        (img.channels != 1 && img.channels != 3))
        abort();
    /* Reads every sample, so ASan sees a short allocation; no decoder may produce a
     * non-finite value. */
    size_t n = (size_t)img.width * img.height * img.channels;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(img.pixels[i]))
            abort();
    vl_image_diff d;
    if (vl_image_compare(&img, &img, &d, &err) != 0 || d.rmse != 0 || d.max_abs != 0)
        abort();
    vl_image_free(&img);
    return 0;
}
