/* The overlay's built-in bitmap font (overlay_font.c): one 5x7 glyph per printable ASCII
 * character, 0x20 (space) to 0x7e (~), as rows of '#' (lit) and '.' (not). */
#ifndef VL_OVERLAY_FONT_H
#define VL_OVERLAY_FONT_H

#define VL_FONT_FIRST 0x20
#define VL_FONT_GLYPHS 95
#define VL_FONT_WIDTH 5
#define VL_FONT_HEIGHT 7

extern const char vl_font5x7[VL_FONT_GLYPHS][VL_FONT_HEIGHT][VL_FONT_WIDTH + 1];

#endif
