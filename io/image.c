/* Image files for the tools: PNG, PGM/PPM and PFM in; PFM and 8-bit PNG/PGM/PPM out; diffs. */
#include <errno.h>
#include <math.h>
#ifndef VL_NO_PNG
#include <png.h>
#endif
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "vl_error.h"
#include "vl_io.h"

/* Largest file vl_image_load reads: an RGB PFM of VL_IMAGE_MAX_PIXELS plus its header. */
#define VL_IMAGE_MAX_FILE_BYTES (VL_IMAGE_MAX_PIXELS * 12u + 4096u)
/* Deflate never expands data by more than about 1032:1, so a PNG whose pixels need more
 * bytes than that times its file size is lying about its size; checked before allocating. */
#define VL_DEFLATE_MAX_RATIO 1032u
/* vl_image_compare counts a pixel as different when a channel is off by more than one
 * 8-bit step. The slack absorbs the float rounding of k/255, so codes one step apart never
 * count: (float)(128/255.) - (float)(127/255.) exceeds 1/255 by 3e-8, so 1e-9 is too little. */
#define VL_DIFF_ONE_STEP (1.0 / 255.0 + 1e-6)
/* Header tokens longer than this are garbage, not numbers. */
#define VL_HEADER_TOKEN_MAX 64

typedef unsigned long long ull;

/* ---- shared checks ---------------------------------------------------------------- */

static int check_dims(const char *name, uint64_t w, uint64_t h, vl_err *err)
{
    if (w == 0 || h == 0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: image is %llux%llu", name, (ull)w,
                       (ull)h);
    if (w > VL_IMAGE_MAX_SIDE || h > VL_IMAGE_MAX_SIDE || w * h > VL_IMAGE_MAX_PIXELS)
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: absurd dimensions %llux%llu (limit %u per side, %llu pixels)", name,
                       (ull)w, (ull)h, VL_IMAGE_MAX_SIDE, (ull)VL_IMAGE_MAX_PIXELS);
    return 0;
}

/* Dimensions must have passed check_dims. */
static int image_alloc(vl_image *img, uint32_t w, uint32_t h, uint32_t channels, const char *name,
                       vl_err *err)
{
    size_t n = (size_t)w * h * channels;
    img->pixels = malloc(n * sizeof *img->pixels);
    if (!img->pixels)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory for a %ux%u image", name, w, h);
    img->width = w;
    img->height = h;
    img->channels = channels;
    return 0;
}

void vl_image_free(vl_image *img)
{
    if (!img)
        return;
    free(img->pixels);
    memset(img, 0, sizeof *img);
}

/* ---- PGM, PPM and PFM headers ------------------------------------------------------- */

typedef struct {
    const uint8_t *p;
    size_t len, pos;
    const char *name;
    int comments; /* Netpbm allows '#' comments between header fields; PFM does not */
} vl_hdr;

static int is_space(int c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

static void hdr_skip_space(vl_hdr *h)
{
    while (h->pos < h->len) {
        uint8_t c = h->p[h->pos];
        if (is_space(c)) {
            h->pos++;
        } else if (c == '#' && h->comments) {
            while (h->pos < h->len && h->p[h->pos] != '\n')
                h->pos++;
        } else {
            break;
        }
    }
}

/* Reads the next whitespace-terminated token into tok; `what` names the field in errors. */
static int hdr_token(vl_hdr *h, const char *what, char tok[VL_HEADER_TOKEN_MAX], vl_err *err)
{
    hdr_skip_space(h);
    size_t n = 0;
    while (h->pos < h->len && !is_space(h->p[h->pos]) && !(h->comments && h->p[h->pos] == '#')) {
        if (n + 1 >= VL_HEADER_TOKEN_MAX)
            return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: %s is too long", h->name, what);
        tok[n++] = (char)h->p[h->pos++];
    }
    tok[n] = '\0';
    if (h->pos >= h->len)
        return vl_fail(err, VL_ERR_FORMAT, "%s: truncated header (at %s)", h->name, what);
    if (n == 0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: %s missing", h->name, what);
    return 0;
}

static int hdr_uint(vl_hdr *h, const char *what, uint64_t *v, vl_err *err)
{
    char tok[VL_HEADER_TOKEN_MAX];
    int rc = hdr_token(h, what, tok, err);
    if (rc)
        return rc;
    uint64_t x = 0;
    for (const char *c = tok; *c; c++) {
        if (*c < '0' || *c > '9')
            return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: %s '%.64s' is not a number",
                           h->name, what, tok);
        if (x <= UINT32_MAX) /* saturate: anything this big is rejected later */
            x = x * 10 + (uint64_t)(*c - '0');
    }
    *v = x;
    return 0;
}

/* The raster starts after exactly one whitespace character following the last field. */
static int hdr_raster(vl_hdr *h, uint64_t bytes, vl_err *err)
{
    h->pos++;
    if (h->len - h->pos < bytes)
        return vl_fail(err, VL_ERR_FORMAT, "%s: truncated: %llu bytes of pixels, expected %llu",
                       h->name, (ull)(h->len - h->pos), (ull)bytes);
    return 0;
}

/* ---- PGM (P5) and PPM (P6) ---------------------------------------------------------- */

static int decode_pnm(const uint8_t *buf, size_t len, const char *name, uint32_t channels,
                      vl_image *out, vl_err *err)
{
    vl_hdr h = {buf, len, 2, name, 1};
    uint64_t w = 0, ht = 0, maxval = 0;
    int rc;
    if ((rc = hdr_uint(&h, "width", &w, err)) || (rc = hdr_uint(&h, "height", &ht, err)) ||
        (rc = hdr_uint(&h, "maxval", &maxval, err)) || (rc = check_dims(name, w, ht, err)))
        return rc;
    if (maxval < 1 || maxval > 65535)
        return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: maxval %llu (must be 1..65535)", name,
                       (ull)maxval);
    unsigned bytes = maxval > 255 ? 2 : 1; /* 16-bit samples are big-endian, per Netpbm */
    uint64_t n = w * ht * channels;
    if ((rc = hdr_raster(&h, n * bytes, err)) ||
        (rc = image_alloc(out, (uint32_t)w, (uint32_t)ht, channels, name, err)))
        return rc;
    const uint8_t *p = buf + h.pos;
    for (uint64_t i = 0; i < n; i++) {
        unsigned v = bytes == 2 ? (unsigned)p[2 * i] << 8 | p[2 * i + 1] : p[i];
        if (v > maxval) {
            vl_image_free(out);
            return vl_fail(err, VL_ERR_FORMAT, "%s: sample %u at index %llu exceeds maxval %llu",
                           name, v, (ull)i, (ull)maxval);
        }
        out->pixels[i] = (float)((double)v / (double)maxval);
    }
    return 0;
}

/* ---- PFM (Pf grey, PF RGB) ---------------------------------------------------------- */

static int decode_pfm(const uint8_t *buf, size_t len, const char *name, uint32_t channels,
                      vl_image *out, vl_err *err)
{
    vl_hdr h = {buf, len, 2, name, 0};
    uint64_t w = 0, ht = 0;
    char tok[VL_HEADER_TOKEN_MAX];
    int rc;
    if ((rc = hdr_uint(&h, "width", &w, err)) || (rc = hdr_uint(&h, "height", &ht, err)) ||
        (rc = hdr_token(&h, "scale", tok, err)) || (rc = check_dims(name, w, ht, err)))
        return rc;
    char *end;
    double scale = strtod(tok, &end);
    if (*end != '\0' || !isfinite(scale) || scale == 0.0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: bad header: scale '%.64s' (want a non-zero number)",
                       name, tok);
    /* The scale's sign is the byte order; its magnitude is a hint we ignore, as most
     * readers do: samples are taken as stored. */
    int little = scale < 0;
    uint64_t row_n = w * channels;
    if ((rc = hdr_raster(&h, row_n * ht * 4, err)) ||
        (rc = image_alloc(out, (uint32_t)w, (uint32_t)ht, channels, name, err)))
        return rc;
    const uint8_t *p = buf + h.pos;
    for (uint64_t fy = 0; fy < ht; fy++) { /* file rows run bottom to top */
        float *dst = out->pixels + (ht - 1 - fy) * row_n;
        for (uint64_t i = 0; i < row_n; i++, p += 4) {
            uint32_t bits = little ? (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                                         (uint32_t)p[3] << 24
                                   : (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 |
                                         (uint32_t)p[0] << 24;
            float v;
            memcpy(&v, &bits, sizeof v);
            if (!isfinite(v)) {
                vl_image_free(out);
                return vl_fail(err, VL_ERR_FORMAT, "%s: non-finite sample at x=%llu y=%llu", name,
                               (ull)(i / channels), (ull)(ht - 1 - fy));
            }
            dst[i] = v;
        }
    }
    return 0;
}

#ifndef VL_NO_PNG
/* ---- PNG in ------------------------------------------------------------------------- */

typedef struct {
    char msg[256];
} vl_png_errbox;

typedef struct {
    vl_png_errbox box;
    const uint8_t *buf;
    size_t len, pos;
    int truncated;
    uint8_t *raw; /* decoded rows; freed by decode_png, also after a longjmp */
    png_bytep *rows;
} vl_png_src;

static void vl_png_on_error(png_structp png, png_const_charp msg)
{
    vl_png_errbox *box = png_get_error_ptr(png);
    snprintf(box->msg, sizeof box->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void vl_png_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static void vl_png_read_mem(png_structp png, png_bytep dst, size_t n)
{
    vl_png_src *s = png_get_io_ptr(png);
    if (n > s->len - s->pos) {
        s->truncated = 1;
        png_error(png, "truncated");
    }
    memcpy(dst, s->buf + s->pos, n);
    s->pos += n;
}

/* Everything that must survive a longjmp lives in *s or *out, not in locals. */
static int vl_png_decode_rows(png_structp png, png_infop info, vl_png_src *s, const char *name,
                              vl_image *out, vl_err *err)
{
    if (setjmp(png_jmpbuf(png))) {
        if (s->truncated)
            return vl_fail(err, VL_ERR_FORMAT, "%s: truncated PNG", name);
        return vl_fail(err, VL_ERR_FORMAT, "%s: bad PNG: %s", name, s->box.msg);
    }
    png_set_read_fn(png, s, vl_png_read_mem);
    png_read_info(png, info);
    uint32_t w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int rc = check_dims(name, w, h, err);
    if (rc)
        return rc;
    uint64_t file_bits = (uint64_t)w * h * png_get_channels(png, info) *
                         png_get_bit_depth(png, info);
    if (file_bits / 8 > (uint64_t)s->len * VL_DEFLATE_MAX_RATIO)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: truncated PNG: %ux%u pixels cannot fit in %llu bytes", name, w, h,
                       (ull)s->len);

    /* Alpha (including tRNS that expansion turns into alpha) is skipped below, not
     * composited; no gamma transform: samples are taken as stored, like PGM/PPM. */
    int type = png_get_color_type(png, info);
    if (type == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);

    unsigned in_c = png_get_channels(png, info), depth = png_get_bit_depth(png, info);
    uint32_t out_c = (png_get_color_type(png, info) & PNG_COLOR_MASK_COLOR) ? 3 : 1;
    size_t rowbytes = png_get_rowbytes(png, info);
    if ((depth != 8 && depth != 16) || in_c < out_c || rowbytes != (size_t)w * in_c * depth / 8)
        return vl_fail(err, VL_ERR_UNSUPPORTED, "%s: unsupported PNG (%u-bit, %u channels)", name,
                       depth, in_c);
    s->raw = malloc(rowbytes * h);
    s->rows = malloc(h * sizeof *s->rows);
    if (!s->raw || !s->rows)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory for a %ux%u image", name, w, h);
    for (uint32_t y = 0; y < h; y++)
        s->rows[y] = s->raw + (size_t)y * rowbytes;
    png_read_image(png, s->rows);

    if ((rc = image_alloc(out, w, h, out_c, name, err)))
        return rc;
    size_t n = (size_t)w * h;
    float *dst = out->pixels;
    for (size_t i = 0; i < n; i++) {
        const uint8_t *px = s->raw + i * in_c * (depth / 8);
        for (uint32_t c = 0; c < out_c; c++)
            *dst++ = depth == 16 ? (float)(((unsigned)px[2 * c] << 8 | px[2 * c + 1]) / 65535.0)
                                 : (float)(px[c] / 255.0);
    }
    return 0;
}

static int decode_png(const uint8_t *buf, size_t len, const char *name, vl_image *out, vl_err *err)
{
    vl_png_src s = {.buf = buf, .len = len};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &s.box, vl_png_on_error,
                                             vl_png_on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    int rc = info ? vl_png_decode_rows(png, info, &s, name, out, err)
                  : vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", name);
    png_destroy_read_struct(&png, &info, NULL);
    free(s.rows);
    free(s.raw);
    if (rc)
        vl_image_free(out);
    return rc;
}

#else
/* A build without libpng (cmake -DVL_KIOSK_PNG=OFF): PNG files are refused by name. */
static int decode_png(const uint8_t *buf, size_t len, const char *name, vl_image *out, vl_err *err)
{
    (void)buf;
    (void)len;
    (void)out;
    return vl_fail(err, VL_ERR_UNSUPPORTED, "%s: PNG needs a build with libpng (VL_KIOSK_PNG=ON)",
                   name);
}
#endif

int vl_image_png_supported(void)
{
#ifdef VL_NO_PNG
    return 0;
#else
    return 1;
#endif
}

/* ---- reading ------------------------------------------------------------------------ */

int vl_image_decode(const void *buf, size_t len, const char *name, vl_image *out, vl_err *err)
{
    static const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const uint8_t *p = buf;
    if (!out)
        return vl_fail(err, VL_ERR_ARG, "%s: no image to decode into", name);
    memset(out, 0, sizeof *out);
    if (!name)
        name = "(memory)";
    if (!p || len == 0)
        return vl_fail(err, VL_ERR_FORMAT, "%s: empty file", name);
    if (p[0] == png_sig[0]) {
        if (len < sizeof png_sig && !memcmp(p, png_sig, len))
            return vl_fail(err, VL_ERR_FORMAT, "%s: truncated PNG", name);
        if (len >= sizeof png_sig && !memcmp(p, png_sig, sizeof png_sig))
            return decode_png(p, len, name, out, err);
    }
    if (len >= 3 && p[0] == 'P' && (is_space(p[2]) || p[2] == '#')) {
        switch (p[1]) {
        case '5':
            return decode_pnm(p, len, name, 1, out, err);
        case '6':
            return decode_pnm(p, len, name, 3, out, err);
        }
    }
    if (len >= 3 && p[0] == 'P' && is_space(p[2])) {
        switch (p[1]) {
        case 'f':
            return decode_pfm(p, len, name, 1, out, err);
        case 'F':
            return decode_pfm(p, len, name, 3, out, err);
        }
    }
    if (len < 3 && p[0] == 'P')
        return vl_fail(err, VL_ERR_FORMAT, "%s: truncated header", name);
    return vl_fail(err, VL_ERR_FORMAT, "%s: bad magic (not PNG, PGM P5, PPM P6 or PFM)", name);
}

/* Reads a whole regular file (a FIFO is refused: it could block for ever). */
static int read_file(const char *path, uint8_t **buf, size_t *len, vl_err *err)
{
    const uint64_t limit = VL_IMAGE_MAX_FILE_BYTES + 1; /* one more byte shows "too large" */
    FILE *f;
    int open_rc = vl_io_open_regular(path, "image", &f, NULL, err);
    if (open_rc < 0)
        return open_rc;
    uint8_t *p = NULL;
    size_t n = 0, cap = 0;
    int rc = 0;
    while (cap < limit || n < cap) {
        if (n == cap) {
            uint64_t want = cap ? (uint64_t)cap * 2 : 65536;
            if (want > limit)
                want = limit;
            if (want > SIZE_MAX) {
                rc = vl_fail(err, VL_ERR_RANGE, "%s: too large for this machine", path);
                goto out_close;
            }
            uint8_t *np = realloc(p, (size_t)want);
            if (!np) {
                rc = vl_fail(err, VL_ERR_NOMEM, "%s: out of memory reading the file", path);
                goto out_close;
            }
            p = np;
            cap = (size_t)want;
        }
        size_t got = vl_io_fread(p + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f))
        rc = vl_fail(err, VL_ERR_IO, "%s: read error: %s", path, strerror(errno));
    else if (n > VL_IMAGE_MAX_FILE_BYTES)
        rc = vl_fail(err, VL_ERR_RANGE, "%s: file larger than %llu bytes", path,
                     (ull)VL_IMAGE_MAX_FILE_BYTES);
out_close:
    fclose(f);
    if (rc) {
        free(p);
        return rc;
    }
    *buf = p;
    *len = n;
    return 0;
}

int vl_image_load(const char *path, vl_image *out, vl_err *err)
{
    uint8_t *buf = NULL;
    size_t len = 0;
    if (out)
        memset(out, 0, sizeof *out);
    int rc = read_file(path, &buf, &len, err);
    if (rc)
        return rc;
    rc = vl_image_decode(buf, len, path, out, err);
    free(buf);
    return rc;
}

/* ---- writing ------------------------------------------------------------------------ */

/* Closes f; on any failure removes the partial file, so no half-written image survives. */
static int finish_write(FILE *f, const char *path, int rc, vl_err *err)
{
    int write_failed = ferror(f);
    int saved = errno;
    if (fclose(f) != 0 && !rc) {
        saved = errno;
        write_failed = 1;
    }
    if (write_failed && !rc)
        rc = vl_fail(err, VL_ERR_IO, "%s: write error: %s", path, strerror(saved));
    if (rc)
        remove(path);
    return rc;
}

int vl_image_save_pfm(const char *path, const vl_image *img, vl_err *err)
{
    if (!img || !img->pixels || (img->channels != 1 && img->channels != 3) ||
        check_dims(path, img->width, img->height, NULL))
        return vl_fail(err, VL_ERR_ARG, "%s: cannot write this image as PFM (%ux%u, %u channels)",
                       path, img ? img->width : 0, img ? img->height : 0, img ? img->channels : 0);
    size_t row_n = (size_t)img->width * img->channels;
    uint8_t *row = malloc(row_n * 4);
    if (!row)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", path);
    FILE *f = fopen(path, "wb");
    if (!f) {
        int rc = vl_fail(err, VL_ERR_IO, "%s: %s", path, strerror(errno));
        free(row);
        return rc;
    }
    /* Little-endian (negative scale), rows bottom to top, as the PFM spec lays them out. */
    fprintf(f, "%s\n%u %u\n-1.0\n", img->channels == 3 ? "PF" : "Pf", img->width, img->height);
    for (uint32_t y = img->height; y-- > 0;) {
        const float *src = img->pixels + (size_t)y * row_n;
        for (size_t i = 0; i < row_n; i++) {
            uint32_t bits;
            memcpy(&bits, &src[i], sizeof bits);
            row[4 * i] = (uint8_t)bits;
            row[4 * i + 1] = (uint8_t)(bits >> 8);
            row[4 * i + 2] = (uint8_t)(bits >> 16);
            row[4 * i + 3] = (uint8_t)(bits >> 24);
        }
        if (fwrite(row, 4, row_n, f) != row_n)
            break;
    }
    free(row);
    return finish_write(f, path, 0, err);
}

#ifndef VL_NO_PNG
static int vl_png_encode_rows(png_structp png, png_infop info, FILE *f, const vl_png_errbox *box,
                              const char *path, const uint8_t *px, uint32_t w, uint32_t h,
                              uint32_t channels, vl_err *err)
{
    if (setjmp(png_jmpbuf(png)))
        return vl_fail(err, VL_ERR_IO, "%s: PNG write failed: %s", path, box->msg);
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, 8, channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (uint32_t y = 0; y < h; y++)
        png_write_row(png, px + (size_t)y * w * channels);
    png_write_end(png, NULL);
    return 0;
}

static int save_png(FILE *f, const char *path, const uint8_t *px, uint32_t w, uint32_t h,
                    uint32_t channels, vl_err *err)
{
    vl_png_errbox box = {{0}};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &box, vl_png_on_error,
                                              vl_png_on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    int rc = info ? vl_png_encode_rows(png, info, f, &box, path, px, w, h, channels, err)
                  : vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", path);
    png_destroy_write_struct(&png, &info);
    return rc;
}

#else
static int save_png(FILE *f, const char *path, const uint8_t *px, uint32_t w, uint32_t h,
                    uint32_t channels, vl_err *err)
{
    (void)f;
    (void)px;
    (void)w;
    (void)h;
    (void)channels;
    return vl_fail(err, VL_ERR_UNSUPPORTED,
                   "%s: PNG needs a build with libpng (VL_KIOSK_PNG=ON); name it .ppm or .pgm",
                   path);
}
#endif

static int ends_with_png(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && !strcasecmp(path + n - 4, ".png");
}

int vl_image_save_u8(const char *path, const uint8_t *px, uint32_t width, uint32_t height,
                     uint32_t channels, vl_err *err)
{
    if (!px || (channels != 1 && channels != 3) || check_dims(path, width, height, NULL))
        return vl_fail(err, VL_ERR_ARG, "%s: cannot write a %ux%u image with %u channels", path,
                       width, height, channels);
    FILE *f = fopen(path, "wb");
    if (!f)
        return vl_fail(err, VL_ERR_IO, "%s: %s", path, strerror(errno));
    int rc = 0;
    if (ends_with_png(path)) {
        rc = save_png(f, path, px, width, height, channels, err);
    } else {
        size_t n = (size_t)width * height * channels;
        fprintf(f, "%s\n%u %u\n255\n", channels == 3 ? "P6" : "P5", width, height);
        fwrite(px, 1, n, f);
    }
    return finish_write(f, path, rc, err);
}

/* ---- comparing ---------------------------------------------------------------------- */

/* A grey image compared with an RGB one counts as RGB with the grey in all three
 * channels, so a grey render can be checked against a colour reference. Values are not
 * clamped: a PFM outside 0..1 contributes its real error. */
int vl_image_compare(const vl_image *a, const vl_image *b, vl_image_diff *out, vl_err *err)
{
    if (!a || !b || !out || !a->pixels || !b->pixels)
        return vl_fail(err, VL_ERR_ARG, "compare: missing image");
    if ((a->channels != 1 && a->channels != 3) || (b->channels != 1 && b->channels != 3))
        return vl_fail(err, VL_ERR_ARG, "compare: images need 1 or 3 channels, not %u and %u",
                       a->channels, b->channels);
    if (a->width != b->width || a->height != b->height || !a->width || !a->height)
        return vl_fail(err, VL_ERR_ARG, "size mismatch: %ux%u vs %ux%u", a->width, a->height,
                       b->width, b->height);
    uint32_t channels = a->channels > b->channels ? a->channels : b->channels;
    size_t step_a = a->channels == 1 ? 0 : 1, step_b = b->channels == 1 ? 0 : 1;
    size_t n = (size_t)a->width * a->height;
    double sum_sq = 0, max_abs = 0;
    uint64_t over = 0;
    for (size_t i = 0; i < n; i++) {
        const float *pa = a->pixels + i * a->channels, *pb = b->pixels + i * b->channels;
        int off = 0;
        for (uint32_t c = 0; c < channels; c++) {
            double d = fabs((double)pa[c * step_a] - (double)pb[c * step_b]);
            sum_sq += d * d;
            if (d > max_abs)
                max_abs = d;
            off |= d > VL_DIFF_ONE_STEP;
        }
        over += (uint64_t)off;
    }
    out->rmse = sqrt(sum_sq / ((double)n * channels));
    out->psnr_db = out->rmse > 0 ? 20.0 * log10(1.0 / out->rmse) : INFINITY;
    out->max_abs = max_abs;
    out->share_over_1_255 = (double)over / (double)n;
    return 0;
}
