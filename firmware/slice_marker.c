/* The slice marker codec, shared by the producer and the V4L2 source. */
#include <string.h>
#include "slice_marker.h"

uint32_t vl_fnv1a32(const void *p, size_t n)
{
    const uint8_t *b = p;
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 16777619u;
    }
    return h;
}

static void put32(uint8_t *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (uint8_t)(v >> (8 * i));
}

static uint32_t get32(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

void vl_marker_write(uint8_t *row0, uint32_t width, unsigned bytes_per_pixel,
                     const vl_slice_marker *m, uint32_t payload_hash)
{
    uint8_t b[VL_MARKER_BYTES];
    memcpy(b, "VLS1", 4);
    put32(b + 4, m->z);
    put32(b + 8, m->seq);
    put32(b + 12, m->depth);
    put32(b + 16, payload_hash);
    put32(b + 20, vl_fnv1a32(b, 20));
    memset(row0, 0, (size_t)width * bytes_per_pixel);
    for (unsigned i = 0; i < VL_MARKER_BYTES && i < width; i++)
        row0[(size_t)i * bytes_per_pixel] = b[i];
}

int vl_marker_read(const uint8_t *row0, uint32_t width, unsigned bytes_per_pixel,
                   uint32_t payload_hash, vl_slice_marker *m)
{
    if (width < VL_MARKER_BYTES)
        return VL_MARKER_NONE;
    uint8_t b[VL_MARKER_BYTES];
    for (unsigned i = 0; i < VL_MARKER_BYTES; i++) {
        b[i] = row0[(size_t)i * bytes_per_pixel];
        if (bytes_per_pixel == 2 && row0[(size_t)i * 2 + 1] != 0)
            return i < 4 ? VL_MARKER_NONE : VL_MARKER_BAD;
    }
    if (memcmp(b, "VLS1", 4))
        return VL_MARKER_NONE;
    if (get32(b + 20) != vl_fnv1a32(b, 20) || get32(b + 16) != payload_hash)
        return VL_MARKER_BAD;
    m->z = get32(b + 4);
    m->seq = get32(b + 8);
    m->depth = get32(b + 12);
    return 0;
}
