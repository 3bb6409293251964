/* The slice marker: round trip in 8- and 16-bit pixels, damaged and absent markers told apart. */
#include <string.h>
#include "slice_marker.h"
#include "stream_test.h"

static void round_trip(unsigned bpp)
{
    enum { W = 40 };
    uint8_t row[W * 2], payload[100];
    for (int i = 0; i < 100; i++)
        payload[i] = (uint8_t)(i * 13);
    uint32_t h = vl_fnv1a32(payload, sizeof payload);
    vl_slice_marker m = {17, 123456789u, 93}, got;
    vl_marker_write(row, W, bpp, &m, h);
    CHECK(vl_marker_read(row, W, bpp, h, &got) == 0, "bpp %u: valid", bpp);
    CHECK(got.z == 17 && got.seq == 123456789u && got.depth == 93, "bpp %u: fields", bpp);
    CHECK(vl_marker_read(row, W, bpp, h ^ 1, &got) == VL_MARKER_BAD, "bpp %u: payload changed",
          bpp);
    row[5 * bpp] ^= 0x40; /* a bit of z flipped */
    CHECK(vl_marker_read(row, W, bpp, h, &got) == VL_MARKER_BAD, "bpp %u: damaged marker", bpp);
    memset(row, 0x80, sizeof row); /* a test pattern, not ours */
    CHECK(vl_marker_read(row, W, bpp, h, &got) == VL_MARKER_NONE, "bpp %u: no marker", bpp);
    CHECK(vl_marker_read(row, VL_MARKER_BYTES - 1, bpp, h, &got) == VL_MARKER_NONE,
          "bpp %u: too narrow", bpp);
}

int main(void)
{
    round_trip(1);
    round_trip(2);
    /* FNV-1a 32 of "a" is 0xe40c292c (published test vector) */
    CHECK(vl_fnv1a32("a", 1) == 0xe40c292cu, "fnv1a32 test vector");
    return vl_test_finish("test_slice_marker");
}
