/* The on-screen overlay: lines of text in a dark box at the top left of a frame, drawn
 * with the built-in 5x7 font (overlay_font.h) over the finished pixels. */
#ifndef VL_OVERLAY_H
#define VL_OVERLAY_H

#include <stddef.h>
#include <stdint.h>
#include "render.h"

/* The box's look. Each glyph cell is 5x7 font pixels plus one column and two rows of
 * space, the box has a margin of two font pixels, and a font pixel is scale x scale frame
 * pixels, scale = vl_overlay_scale(width, height). Grey levels are 8-bit; in RGB565 the
 * box is the nearest 5/6/5-bit level and the text is white. */
#define VL_OVERLAY_BOX_GREY 16
#define VL_OVERLAY_TEXT_GREY 255
#define VL_OVERLAY_CELL_WIDTH 6
#define VL_OVERLAY_CELL_HEIGHT 9
#define VL_OVERLAY_MARGIN 2

/* 1 up to 320x240, then one more per 320x240 that fits (2 on an 800x480 panel). */
uint32_t vl_overlay_scale(uint32_t width, uint32_t height);

/* Draws n_lines of text (printable ASCII; other bytes as '?') in a dark box at the top
   left of a frame in pixel format `format`; returns the box drawn, {0,0,0,0} for
   n_lines == 0. Leaves every pixel outside the box untouched. */
vl_area vl_overlay_draw(void *pixels, uint32_t width, uint32_t height, size_t stride,
                        vl_format format, const char *const *lines, int n_lines);

#endif
