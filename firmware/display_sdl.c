/* The SDL2 display (desktop): a window the size of the screen being simulated, the frame
 * drawn into a buffer in memory and shown as a streaming texture. */
#define _DEFAULT_SOURCE
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <SDL.h>
#include "display_driver.h"
#include "vl_error.h"

/* The window when nothing gives its size: a common panel's. */
#define VL_SDL_DEFAULT_WIDTH 640
#define VL_SDL_DEFAULT_HEIGHT 480

typedef struct {
    SDL_Window *window;
    SDL_Renderer *renderer;
    SDL_Texture *texture;
    uint8_t *fb; /* the screen, in the display's format */
    size_t pitch;
} sdl_display;

static int sdl_back_buffer(vl_display *d, uint8_t **pixels, size_t *pitch)
{
    sdl_display *s = d->drv;
    *pixels = s->fb;
    *pitch = s->pitch;
    return 0;
}

static int sdl_present(vl_display *d)
{
    sdl_display *s = d->drv;
    SDL_Event ev;
    while (SDL_PollEvent(&ev)) {
        /* the window closed is the kiosk stopped: the loop's own SIGTERM path */
        if (ev.type == SDL_QUIT)
            kill(getpid(), SIGTERM);
    }
    if (SDL_UpdateTexture(s->texture, NULL, s->fb, (int)s->pitch) ||
        SDL_RenderCopy(s->renderer, s->texture, NULL, NULL)) {
        snprintf(d->err, sizeof d->err, "display sdl: %s", SDL_GetError());
        return VL_ERR_IO;
    }
    SDL_RenderPresent(s->renderer);
    return 0;
}

static void sdl_free(sdl_display *s)
{
    if (s->texture)
        SDL_DestroyTexture(s->texture);
    if (s->renderer)
        SDL_DestroyRenderer(s->renderer);
    if (s->window)
        SDL_DestroyWindow(s->window);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    if (!SDL_WasInit(0))
        SDL_Quit(); /* nothing else of SDL in use: what it set up besides (D-Bus) goes */
    free(s->fb);
    free(s);
}

static void sdl_destroy(vl_display *d)
{
    sdl_free(d->drv);
}

static const vl_display_ops sdl_ops = {sdl_back_buffer, sdl_present, sdl_destroy};

int vl_display_sdl_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                        size_t err_len)
{
    (void)arg;
    uint32_t w = VL_SDL_DEFAULT_WIDTH, h = VL_SDL_DEFAULT_HEIGHT;
    if (o->mode_width) {
        w = o->mode_width;
        h = o->mode_height;
    } else if (o->frame_width && o->frame_height) {
        w = o->frame_width;
        h = o->frame_height;
    }
    /* SIGINT and SIGTERM stay the program's (its loop reads them from a signalfd) */
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    if (SDL_InitSubSystem(SDL_INIT_VIDEO)) {
        snprintf(err, err_len, "display sdl: no window system: %s", SDL_GetError());
        return VL_ERR_NO_DEVICE;
    }
    /* SDL falls back to drawing nowhere; a kiosk asked for a window wants one (unless
     * SDL_VIDEODRIVER asks for that driver by name) */
    const char *driver = SDL_GetCurrentVideoDriver(), *asked = getenv("SDL_VIDEODRIVER");
    if (driver && (!strcmp(driver, "offscreen") || !strcmp(driver, "dummy")) &&
        !(asked && strstr(asked, driver))) {
        snprintf(err, err_len,
                 "display sdl: no window system (DISPLAY and WAYLAND_DISPLAY "
                 "unset or unusable); SDL offers only its %s driver",
                 driver);
        SDL_QuitSubSystem(SDL_INIT_VIDEO);
        return VL_ERR_NO_DEVICE;
    }
    sdl_display *s = calloc(1, sizeof *s);
    if (!s) {
        SDL_QuitSubSystem(SDL_INIT_VIDEO);
        snprintf(err, err_len, "display sdl: out of memory");
        return VL_ERR_NOMEM;
    }
    int rgb565 = o->scene_format == VL_RGB565;
    d->format = rgb565 ? VL_RGB565 : VL_XRGB8888;
    s->pitch = (size_t)w * (rgb565 ? 2 : 4);
    s->fb = calloc(h, s->pitch);
    s->window = SDL_CreateWindow("voxlum", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, (int)w,
                                 (int)h, 0);
    s->renderer = s->window ? SDL_CreateRenderer(s->window, -1, 0) : NULL;
    /* SDL2's RGB888 is 32 bits a pixel, the top byte unused: our XRGB8888 */
    s->texture = s->renderer
                     ? SDL_CreateTexture(s->renderer,
                                         rgb565 ? SDL_PIXELFORMAT_RGB565 : SDL_PIXELFORMAT_RGB888,
                                         SDL_TEXTUREACCESS_STREAMING, (int)w, (int)h)
                     : NULL;
    if (!s->fb || !s->texture) {
        snprintf(err, err_len, "display sdl: cannot make a %ux%u window: %s", w, h,
                 s->fb ? SDL_GetError() : "out of memory");
        sdl_free(s);
        return VL_ERR_NO_DEVICE;
    }
    d->ops = &sdl_ops;
    d->drv = s;
    d->screen_width = w;
    d->screen_height = h;
    d->buffers = 1;
    return 0;
}
