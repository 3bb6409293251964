/* Device-test helper for the displays. In the guest it draws a known sequence of frames
 * through a display driver (drm:..., fbdev:...) and keeps the last one up until SIGTERM;
 * on the host it checks qemu's screendump of that picture, pixel for pixel.
 *
 *   vl_devtest_display_play draw SPEC WxH FIT [MODE] [--as UID:GID:GROUP]
 *   vl_devtest_display_play check SCREEN.ppm WxH|FRAME.ppm FIT
 *   vl_devtest_display_play kdmode TTY        (prints text or graphics)
 *
 * The frames: frame 0 fills the whole WxH frame with pattern 0; frames 1 and 2 flush one
 * tile each, of patterns 1 and 2. On a double-buffered display the buffer shown last was
 * drawn for frames 0 and 2 only, so the picture is right only if the driver brought it up
 * to date with frame 1's tile. The expected screen is worked out here independently of
 * display.c: the frame scaled by the fit rule, centred, black around. XRGB8888 throughout,
 * which qemu's screendump gives back exactly. */
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <grp.h>
#include <linux/kd.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include "display.h"

static const vl_area tiles[3] = {{0, 0, 0, 0}, {10, 12, 64, 32}, {100, 60, 50, 50}};

/* Pattern n at frame pixel (x, y), as 8-bit R, G, B. */
static void pattern(int n, uint32_t x, uint32_t y, uint8_t rgb[3])
{
    rgb[0] = (uint8_t)(x * 7 + (uint32_t)n * 85);
    rgb[1] = (uint8_t)(y * 5 + (uint32_t)n * 40);
    rgb[2] = (uint8_t)((x ^ y) * 3 + 1);
}

/* The pattern a frame pixel ends with after the three frames. */
static int final_pattern(uint32_t x, uint32_t y)
{
    for (int n = 2; n >= 1; n--) {
        const vl_area *t = &tiles[n];
        if (x >= t->x && x < t->x + t->width && y >= t->y && y < t->y + t->height)
            return n;
    }
    return 0;
}

static int parse_size(const char *s, uint32_t *w, uint32_t *h)
{
    return sscanf(s, "%ux%u", w, h) == 2 && *w && *h ? 0 : -1;
}

static volatile sig_atomic_t stop;
static void on_term(int sig)
{
    (void)sig;
    stop = 1;
}

static int draw(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "draw: SPEC WxH FIT [MODE] [--as UID:GID:GROUP]\n");
        return 2;
    }
    vl_display_options o;
    vl_display_options_default(&o);
    char err[256];
    o.scene_format = VL_XRGB8888;
    if (parse_size(argv[1], &o.frame_width, &o.frame_height) ||
        vl_display_parse_fit(argv[2], &o.fit, err, sizeof err)) {
        fprintf(stderr, "draw: bad size '%s' or fit '%s'\n", argv[1], argv[2]);
        return 2;
    }
    int i = 3;
    if (i < argc && strcmp(argv[i], "--as")) {
        if (vl_display_parse_mode(argv[i], &o.mode_width, &o.mode_height, err, sizeof err)) {
            fprintf(stderr, "draw: %s\n", err);
            return 2;
        }
        i++;
    }
    if (i + 1 < argc && !strcmp(argv[i], "--as")) {
        unsigned uid, gid, group;
        if (sscanf(argv[i + 1], "%u:%u:%u", &uid, &gid, &group) != 3) {
            fprintf(stderr, "draw: --as UID:GID:GROUP\n");
            return 2;
        }
        gid_t groups[1] = {group};
        if (setgroups(1, groups) || setgid(gid) || setuid(uid)) {
            perror("draw: dropping to the user");
            return 1;
        }
    }
    signal(SIGTERM, on_term);
    vl_display *d;
    if (vl_display_open_with(&d, argv[0], &o, err, sizeof err)) {
        fprintf(stderr, "draw: %s\n", err);
        return 1;
    }
    vl_area p = vl_display_placement(d);
    printf("VL-DISPLAY uid=%u screen=%ux%u frame=%ux%u place=%u,%u,%ux%u format=%s\n",
           (unsigned)getuid(), vl_display_screen_width(d), vl_display_screen_height(d),
           vl_display_width(d), vl_display_height(d), p.x, p.y, p.width, p.height,
           vl_display_format(d) == VL_XRGB8888 ? "xrgb8888" : "other");
    int rc = 0;
    if (vl_display_format(d) != VL_XRGB8888) {
        fprintf(stderr, "draw: the display does not take XRGB8888\n");
        rc = 1;
        goto done;
    }
    uint32_t fw = vl_display_width(d), fh = vl_display_height(d);
    uint32_t *px = malloc((size_t)fw * fh * 4);
    for (int n = 0; n < 3 && px; n++) {
        vl_area t = n ? tiles[n] : (vl_area){0, 0, fw, fh};
        for (uint32_t y = 0; y < t.height; y++)
            for (uint32_t x = 0; x < t.width; x++) {
                uint8_t c[3];
                pattern(n, t.x + x, t.y + y, c);
                px[y * t.width + x] = (uint32_t)c[0] << 16 | (uint32_t)c[1] << 8 | c[2];
            }
        if (vl_display_flush(d, &t, px, (size_t)t.width * 4) || vl_display_frame_done(d)) {
            fprintf(stderr, "draw: frame %d: %s\n", n, vl_display_error(d));
            rc = 1;
            break;
        }
    }
    free(px);
    if (!rc) {
        printf("VL-DISPLAY ready pid=%d\n", (int)getpid());
        fflush(stdout);
        while (!stop)
            pause();
    }
done:
    vl_display_close(d);
    printf("VL-DISPLAY closed\n");
    return rc;
}

/* A P6 image's size, the file left at its first pixel; NULL if it is none. */
static FILE *open_ppm(const char *path, unsigned *w, unsigned *h)
{
    FILE *f = fopen(path, "rb");
    unsigned maxval;
    if (f && (fscanf(f, "P6 %u %u %u", w, h, &maxval) != 3 || maxval != 255 || fgetc(f) == EOF ||
              !*w || !*h)) {
        fclose(f);
        f = NULL;
    }
    return f;
}

/* The expected screen, worked out from the documented fit rules. The frame: the three
 * patterns (WxH), or an image (FRAME.ppm, e.g. what `voxlum render` wrote). */
static int check(int argc, char **argv)
{
    uint32_t fw, fh;
    uint8_t *image = NULL;
    if (argc >= 3 && parse_size(argv[1], &fw, &fh)) {
        unsigned iw, ih;
        FILE *fi = open_ppm(argv[1], &iw, &ih);
        image = fi ? malloc((size_t)iw * ih * 3) : NULL;
        if (!image || fread(image, 3, (size_t)iw * ih, fi) != (size_t)iw * ih) {
            printf("FAIL cannot read the frame %s as a P6 image\n", argv[1]);
            return 1;
        }
        fclose(fi);
        fw = iw;
        fh = ih;
    } else if (argc < 3) {
        fprintf(stderr, "check: SCREEN.ppm WxH|FRAME.ppm FIT\n");
        return 2;
    }
    unsigned sw, sh;
    FILE *f = open_ppm(argv[0], &sw, &sh);
    if (!f) {
        printf("FAIL cannot read %s as a P6 image\n", argv[0]);
        return 1;
    }
    uint64_t pw = fw, ph = fh;
    if (!strcmp(argv[2], "integer")) {
        uint64_t k = sw / fw < sh / fh ? sw / fw : sh / fh;
        pw = fw * k;
        ph = fh * k;
    } else if (!strcmp(argv[2], "letterbox")) {
        if ((uint64_t)sw * fh <= (uint64_t)sh * fw) {
            pw = sw;
            ph = (uint64_t)fh * sw / fw;
        } else {
            ph = sh;
            pw = (uint64_t)fw * sh / fh;
        }
    }
    uint64_t px0 = (sw - pw) / 2, py0 = (sh - ph) / 2;
    long wrong = 0, first_x = -1, first_y = -1;
    for (uint32_t y = 0; y < sh; y++)
        for (uint32_t x = 0; x < sw; x++) {
            uint8_t got[3], want[3] = {0, 0, 0};
            if (fread(got, 1, 3, f) != 3) {
                printf("FAIL %s is truncated\n", argv[0]);
                return 1;
            }
            if (x >= px0 && x < px0 + pw && y >= py0 && y < py0 + ph) {
                uint32_t fx = (uint32_t)((x - px0) * fw / pw), fy = (uint32_t)((y - py0) * fh / ph);
                if (image)
                    memcpy(want, image + ((size_t)fy * fw + fx) * 3, 3);
                else
                    pattern(final_pattern(fx, fy), fx, fy, want);
            }
            if (memcmp(got, want, 3) && !wrong++) {
                first_x = x;
                first_y = y;
            }
        }
    fclose(f);
    free(image);
    if (wrong) {
        printf("FAIL %ld of %u pixels differ (first at %ld,%ld), screen %ux%u\n", wrong, sw * sh,
               first_x, first_y, sw, sh);
        return 1;
    }
    printf("PASS %u pixels equal, screen %ux%u, frame at %llu,%llu %llux%llu\n", sw * sh, sw, sh,
           (unsigned long long)px0, (unsigned long long)py0, (unsigned long long)pw,
           (unsigned long long)ph);
    return 0;
}

static int kdmode(const char *tty)
{
    int fd = open(tty, O_RDONLY | O_NOCTTY), m;
    if (fd < 0 || ioctl(fd, KDGETMODE, &m)) {
        perror(tty);
        return 1;
    }
    printf("%s\n", m == KD_GRAPHICS ? "graphics" : "text");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "draw"))
        return draw(argc - 2, argv + 2);
    if (argc >= 2 && !strcmp(argv[1], "check"))
        return check(argc - 2, argv + 2);
    if (argc == 3 && !strcmp(argv[1], "kdmode"))
        return kdmode(argv[2]);
    fprintf(stderr, "usage: vl_devtest_display_play draw|check|kdmode ...\n");
    return 2;
}
