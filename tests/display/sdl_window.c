/* The SDL2 display in a real window (CTest runs it under Xvfb; without a window system it
 * is skipped): the window is the simulated screen's size, the frame lands in it centred
 * and scaled as on a panel, black around, and closing the window sends SIGTERM. The
 * window's pixels are read back through SDL's software renderer. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <SDL.h>
#include "display.h"
#include "vl_error.h"
#include "../stream/stream_test.h"

static uint32_t pattern(uint32_t x, uint32_t y)
{
    return (x * 9 & 255) << 16 | (y * 13 & 255) << 8 | ((x + y) * 5 & 255);
}

int main(void)
{
    /* the software renderer reads back what was presented, on any X server */
    SDL_SetHint(SDL_HINT_RENDER_DRIVER, "software");
    vl_display_options o;
    vl_display_options_default(&o);
    o.frame_width = 64;
    o.frame_height = 48;
    o.mode_width = 160; /* the window: a 160x120 "panel" */
    o.mode_height = 120;
    o.scene_format = VL_XRGB8888;
    vl_display *d;
    char err[256];
    int rc = vl_display_open_with(&d, "sdl", &o, err, sizeof err);
    if (rc == VL_ERR_NO_DEVICE || rc == VL_ERR_UNSUPPORTED) {
        printf("sdl_window: skipped: %s\n", err);
        return 77;
    }
    CHECK(rc == 0, "open: %s", err);
    if (rc)
        return vl_test_finish("sdl_window");
    printf("sdl_window: SDL video driver %s\n", SDL_GetCurrentVideoDriver());
    CHECK(vl_display_screen_width(d) == 160 && vl_display_screen_height(d) == 120,
          "the window is the mode's size: %ux%u", vl_display_screen_width(d),
          vl_display_screen_height(d));
    vl_area p = vl_display_placement(d);
    CHECK(p.x == 16 && p.y == 12 && p.width == 128 && p.height == 96,
          "x2, centred: %ux%u "
          "at %u,%u",
          p.width, p.height, p.x, p.y);
    uint32_t *px = malloc(64 * 48 * 4);
    for (uint32_t y = 0; y < 48; y++)
        for (uint32_t x = 0; x < 64; x++)
            px[y * 64 + x] = pattern(x, y);
    vl_area all = {0, 0, 64, 48};
    CHECK(vl_display_flush(d, &all, px, 64 * 4) == 0, "flush");
    CHECK(vl_display_frame_done(d) == 0, "frame_done: %s", vl_display_error(d));

    SDL_Window *win = SDL_GetWindowFromID(1);
    SDL_Renderer *ren = win ? SDL_GetRenderer(win) : NULL;
    uint32_t *shown = malloc(160 * 120 * 4);
    CHECK(ren && !SDL_RenderReadPixels(ren, NULL, SDL_PIXELFORMAT_RGB888, shown, 160 * 4),
          "reading the window back: %s", SDL_GetError());
    long wrong = 0;
    for (uint32_t y = 0; ren && y < 120; y++)
        for (uint32_t x = 0; x < 160; x++) {
            uint32_t want = 0;
            if (x >= 16 && x < 144 && y >= 12 && y < 108)
                want = pattern((x - 16) / 2, (y - 12) / 2);
            wrong += (shown[y * 160 + x] & 0xffffff) != want;
        }
    CHECK(wrong == 0, "%ld of 19200 window pixels differ from the frame x2 in black", wrong);

    /* the window closed: the loop's SIGTERM, held pending here */
    sigset_t term, pending;
    sigemptyset(&term);
    sigaddset(&term, SIGTERM);
    sigprocmask(SIG_BLOCK, &term, NULL);
    SDL_Event quit = {.type = SDL_QUIT};
    SDL_PushEvent(&quit);
    CHECK(vl_display_frame_done(d) == 0, "frame_done after closing");
    sigpending(&pending);
    CHECK(sigismember(&pending, SIGTERM), "closing the window sends SIGTERM");
    free(px);
    free(shown);
    vl_display_close(d);
    return vl_test_finish("sdl_window");
}
