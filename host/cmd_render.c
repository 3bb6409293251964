/* voxlum render: one frame of a scene to an image file. */
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define MAX_SETS 256

static void usage(FILE *f)
{
    fprintf(f,
            "usage: voxlum render SCENE [-o FILE] [--threads T] [--set section.key=value ...]\n"
            "  FILE ending .png, .pgm, .ppm: 8-bit image in the scene's render.format\n"
            "       (grey8 gives one channel; rgb565 is shown at its 5/6/5-bit levels)\n"
            "  FILE ending .pfm: linear float RGB, unquantised (rows bottom to top, as PFM says)\n"
            "  default FILE: the scene's name with .png, in the current directory\n");
}

static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.');
    return dot ? dot + 1 : "";
}

/* Writes the prepared, rendered frame to path. 0 or 1 (message printed). */
int vl_cli_write_frame(const vl_renderer *r, const vl_scene *s, const char *path);
int vl_cli_write_frame(const vl_renderer *r, const vl_scene *s, const char *path)
{
    uint32_t w = s->render.width, h = s->render.height;
    size_t n = (size_t)w * h;
    vl_err err = {{0}};
    int rc = 1;
    const char *ext = extension(path);
    if (!strcmp(ext, "pfm")) {
        vl_image img = {w, h, 3, malloc(n * 3 * sizeof(float))};
        if (!img.pixels)
            goto oom;
        vl_renderer_read_float(r, img.pixels);
        rc = vl_image_save_pfm(path, &img, &err) ? 1 : 0;
        free(img.pixels);
    } else if (!strcmp(ext, "png") || !strcmp(ext, "pgm") || !strcmp(ext, "ppm")) {
        vl_format f = s->render.format;
        uint32_t channels = f == VL_GREY8 ? 1 : 3;
        if (!strcmp(ext, "pgm") && channels != 1) {
            f = VL_GREY8;
            channels = 1;
        } else if (!strcmp(ext, "ppm") && channels != 3) {
            f = VL_RGB888;
            channels = 3;
        }
        size_t bpp = vl_format_bytes_per_pixel(f);
        uint8_t *px = malloc(n * bpp), *out = malloc(n * channels);
        if (!px || !out) {
            free(px);
            free(out);
            goto oom;
        }
        vl_renderer_read_pixels(r, f, px, w * bpp);
        vl_pixels_to_u8(px, f, n, out);
        rc = vl_image_save_u8(path, out, w, h, channels, &err) ? 1 : 0;
        free(px);
        free(out);
    } else {
        snprintf(err.msg, sizeof err.msg,
                 "%s: unknown image type '.%s' (use .png, .pgm, .ppm or .pfm)", path, ext);
    }
    if (rc)
        fprintf(stderr, "voxlum: %s\n", err.msg);
    return rc;
oom:
    fprintf(stderr, "voxlum: %s: out of memory for a %ux%u image\n", path, w, h);
    return 1;
}

int vl_cmd_render(int argc, char **argv)
{
    const char *scene_path = NULL, *out_path = NULL;
    long threads = -1;
    char *sets[MAX_SETS];
    int n_sets = vl_cli_collect_sets(argc, argv, sets, MAX_SETS);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "-o") && i + 1 < argc) {
            out_path = argv[++i];
        } else if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            char *end;
            threads = strtol(argv[++i], &end, 10);
            if (*end || threads < 0 || threads > 256) {
                fprintf(stderr, "voxlum render: --threads: '%s' is not 0..256\n", argv[i]);
                return 1;
            }
        } else if (!strcmp(argv[i], "--set")) {
            i++;
        } else if (!strncmp(argv[i], "--set=", 6)) {
        } else if (argv[i][0] == '-' || scene_path) {
            fprintf(stderr, "voxlum render: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return 1;
        } else {
            scene_path = argv[i];
        }
    }
    if (!scene_path) {
        usage(stderr);
        return 1;
    }
    char default_out[VL_PATH_MAX];
    if (!out_path) {
        const char *base = strrchr(scene_path, '/');
        base = base ? base + 1 : scene_path;
        const char *dot = strrchr(base, '.');
        snprintf(default_out, sizeof default_out, "%.*s.png",
                 dot ? (int)(dot - base) : (int)strlen(base), base);
        out_path = default_out;
    }

    vl_cli_scene cs;
    if (vl_cli_scene_open(&cs, scene_path, sets, n_sets))
        return 1;
    int rc = 1;
    vl_renderer *r = NULL;
    const vl_scene *s = &cs.scene;
    if (vl_cli_renderer_open(&r, &cs, "render"))
        goto done;
    vl_cli_render_frame(r, threads >= 0 ? (uint32_t)threads : s->render.threads);
    size_t n = (size_t)s->render.width * s->render.height;
    float *rgb = n <= ((size_t)1 << 24) ? malloc(n * 3 * sizeof *rgb) : NULL;
    if (rgb) { /* larger images skip the check rather than double their memory */
        vl_renderer_read_float(r, rgb);
        vl_cli_warn_if_empty("render", &cs, rgb, n);
        free(rgb);
    }
    rc = vl_cli_write_frame(r, s, out_path);
done:
    vl_renderer_destroy(r);
    vl_cli_scene_close(&cs);
    return rc;
}
