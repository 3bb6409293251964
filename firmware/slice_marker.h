/* The slice marker: a frame's first row saying which slice the rest of the frame is. */
#ifndef VL_SLICE_MARKER_H
#define VL_SLICE_MARKER_H

#include <stddef.h>
#include <stdint.h>

/*
 * For sources that carry the slice index ("marker" index mode). A frame is
 * width x (height + 1) pixels: row 0 is the marker, rows 1..height the slice.
 * The marker holds VL_MARKER_BYTES bytes, one per pixel in the pixel's low byte
 * (8-bit formats: the pixel; 16-bit little-endian formats: the first byte, the second
 * byte is 0), so it survives GREY, Y10, Y12 and Y16 alike. Bytes, little-endian:
 *   0..3   'V' 'L' 'S' '1'
 *   4..7   z, the slice index
 *   8..11  seq, the producer's sequence number (one per slice sent, not per frame)
 *   12..15 depth, the number of slices in the volume
 *   16..19 FNV-1a 32 of the slice bytes (rows 1..height, without row padding)
 *   20..23 FNV-1a 32 of bytes 0..19
 * The rest of row 0 is 0. A frame whose marker or checksum is wrong is dropped and
 * counted as corrupt; the same seq seen again (a repeated frame) is not a new slice.
 */
#define VL_MARKER_BYTES 24u

typedef struct {
    uint32_t z, seq, depth;
} vl_slice_marker;

uint32_t vl_fnv1a32(const void *p, size_t n);

/* Writes the marker into row 0 (width pixels of bytes_per_pixel 1 or 2). */
void vl_marker_write(uint8_t *row0, uint32_t width, unsigned bytes_per_pixel,
                     const vl_slice_marker *m, uint32_t payload_hash);
/* Reads the marker: 0 if valid and the payload hash matches, VL_MARKER_NONE if row 0
 * holds no marker at all (not one of our frames), VL_MARKER_BAD if it holds one that is
 * damaged or does not match the payload. */
#define VL_MARKER_NONE (-1)
#define VL_MARKER_BAD (-2)
int vl_marker_read(const uint8_t *row0, uint32_t width, unsigned bytes_per_pixel,
                   uint32_t payload_hash, vl_slice_marker *m);

#endif
