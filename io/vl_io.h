/* File formats shared by the tools and the kiosk: volumes, scene files, images. */
#ifndef VL_IO_H
#define VL_IO_H

#include <stdint.h>
#include <stddef.h>
#include <stdio.h>
#include "vl_types.h"
#include "scene.h"
#include "vl_limits.h"

/* One line naming the file and the problem, e.g. "head.nhdr:7: sizes: expected 3 values". */
typedef struct {
    char msg[512];
} vl_err;

/* Fills err->msg (printf-style) and returns code, so callers can `return vl_fail(...)`. */
int vl_fail(vl_err *err, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* Copies in to out (cap bytes with the NUL) with control bytes, DEL and bytes that are not
 * valid UTF-8 written as \xNN, cut with "..." when it does not fit. Returns the length. */
size_t vl_escape(const char *in, char *out, size_t cap);

/* Hints for the common header mistakes (io/err.c). The name among names[0..n) nearest to
 * word (edit distance ignoring case, a swap of neighbours counting one), or NULL when none
 * is within 2 edits and within a third of the word's length. */
const char *vl_hint_nearest(const char *word, const char *const *names, size_t n);
/* A format's words for a data size hint: its type names for 1, 2, 4 and 8 bytes per
 * sample, and the keys that give the type, the sizes and the bytes before the data
 * (skip_key NULL: the format has none there). */
typedef struct {
    const char *types[4];
    const char *type_key, *sizes_key, *skip_key;
} vl_hint_words;
/* " (...)" into out (cap bytes): which of sizes, type or skip most likely disagrees with a
 * data file of found bytes where the header implies dims x type_bytes. */
void vl_hint_data_size(char *out, size_t cap, uint64_t found, const uint32_t dims[3],
                       size_t type_bytes, const vl_hint_words *w);

/* Every file the program reads goes through these (io/open.c): the file is opened
 * non-blocking and checked with fstat before anything is read, so a FIFO, a device or a
 * folder named by mistake is refused with a message instead of hanging. `what` names the
 * role in messages ("volume", "scene", "data file"). *size may be NULL. */
int vl_io_open_regular(const char *path, const char *what, FILE **out, uint64_t *size, vl_err *err);
/* The same for a character device (V4L2, hidraw, fbdev): open(flags | O_NONBLOCK). */
int vl_io_open_char_device(const char *path, const char *what, int flags, int *out, vl_err *err);
/* A regular file of at most max_bytes, whole and NUL-terminated (len excludes the NUL). */
int vl_io_read_all(const char *path, const char *what, size_t max_bytes, char **out, size_t *len,
                   vl_err *err);
/* fread that survives EINTR and short counts; returns the items read, as fread. */
size_t vl_io_fread(void *dst, size_t size, size_t count, FILE *f);
const char *vl_io_file_kind(unsigned mode);

/* Where a volume's axes point in the patient's frame, when its file says (io/orient.c).
 * All zero: the file names no anatomical frame and the axes are kept as stored. */
typedef struct {
    int known;
    char stored[4];     /* where the file's +i, +j, +k pointed, e.g. "RAS" */
    const char *source; /* what said so: "sform", "qform", "space directions", ... */
    int has_origin;
    double origin_lps_mm[3]; /* centre of voxel (0,0,0) after reorientation, LPS */
} vl_orientation;

/* A volume as read from a file: samples in host byte order, x fastest, then y, then z. */
typedef struct {
    uint32_t dims[3];
    double spacing[3]; /* physical units per voxel (1 when the file says nothing) */
    vl_sample_type type;
    void *data;                /* dims[0]*dims[1]*dims[2] samples of `type` */
    double data_min, data_max; /* over all samples (NaN-free: NaN samples are an error) */
    vl_orientation orient;     /* known: axes reordered to +x left, +y superior, +z anterior */
} vl_raw_volume;

/* Largest volume the readers accept, checked on the header before any data is read:
 * VL_MAX_DIM a side (src/vl_limits.h), and a padded size the core can hold. */
#define VL_MAX_VOXELS ((uint64_t)1 << 31)

/* NRRD: attached or detached header, raw or gzip, see io/nrrd.c for what is supported. */
int vl_nrrd_load(const char *path, vl_raw_volume *out, vl_err *err);
/* The same; detached data files must lie in the header's folder or below it (after
 * symbolic links) unless data_anywhere is 1 (docs/scene-format.md, [volume] data_files). */
int vl_nrrd_load_from(const char *path, int data_anywhere, vl_raw_volume *out, vl_err *err);
/* How many integer conversions (%d or %i, with flags "-+ 0" and a width of at most 3
 * digits) a printf pattern for numbered file names holds, %% being a literal; -1 if it
 * holds any other conversion, which snprintf would read an argument that is not there for. */
int vl_int_pattern_count(const char *fmt);
/* Headerless raw file. */
int vl_rawfile_load(const char *path, const uint32_t dims[3], vl_sample_type type, vl_endian endian,
                    uint64_t byte_skip, const double spacing[3], vl_raw_volume *out, vl_err *err);
/* What a scene's [volume] section names: NRRD, NIfTI, MetaImage or a DICOM series when
 * the file says so (io/vl_volume.h, vl_volume_file_format), else raw with the section's
 * dims/type. Relative paths are resolved against scene_dir (may be NULL). */
int vl_volume_file_load(const vl_scene_volume *sv, const char *scene_dir, vl_raw_volume *out,
                        vl_err *err);
void vl_raw_volume_free(vl_raw_volume *v);
/* What the scene and its loaded volume must satisfy together, checked before either
 * renderer sees them (io/scene_check.c): spacings, data units (slope x values +
 * intercept), camera distance, shells order, image size. The message names the key, the
 * limit and what to change; `name` (the scene's path) prefixes it. */
int vl_scene_check_volume(const vl_scene *s, const vl_raw_volume *raw, const char *name,
                          vl_err *err);
/* The scene's own numbers against the parser's ranges (part of vl_scene_check_volume),
 * for scenes filled in code. */
int vl_scene_check_values(const vl_scene *s, const char *name, vl_err *err);
/* The ranges of the [effects] keys (docs/scene-format.md says why each is what it is);
 * the parser and vl_scene_check_values both hold scenes to them. */
#define VL_EFFECT_WEIGHT_MAX 1.0      /* ambient, diffuse, specular: 0..1 */
#define VL_EFFECT_SHININESS_MIN 1.0   /* Blinn-Phong exponent */
#define VL_EFFECT_SHININESS_MAX 256.0 /* highlight half width 4.2 degrees */
#define VL_EFFECT_LIGHT_MAX 16.0      /* light_color components: 0..16 */
#define VL_EFFECT_DIRECTION_MAX 1e6   /* |light_direction component| */
#define VL_EFFECT_DIRECTION_MIN_LEN 1e-6
#define VL_EFFECT_GRADIENT_BITS_MIN 2u
#define VL_EFFECT_GRADIENT_BITS_MAX 8u
/* An effect that both renderers must agree on is supported in this scene's render settings;
 * 0, or a negative error naming the key to change (part of vl_scene_check_volume). */
int vl_scene_check_effects(const vl_scene *s, const char *name, vl_err *err);
/* Sample i as a double, in data units. */
double vl_raw_volume_value(const vl_raw_volume *v, size_t i);

/* Scene files (io/scene_file.c). Parsing a buffer never touches the file system. */
int vl_scene_parse(const char *text, size_t len, const char *name, vl_scene *out, vl_err *err);
int vl_scene_load(const char *path, vl_scene *out, vl_err *err);
/* "section.key=value", as given to --set. */
int vl_scene_override(vl_scene *s, const char *assignment, vl_err *err);
/* Writes a scene back as text that vl_scene_parse reads to the same struct. Returns the
 * length written (no NUL), VL_ERR_RANGE if len is too small, the length it would write
 * when buf is NULL and len 0; docs/scene-format.md is the reference for the format. */
int vl_scene_format(const vl_scene *s, char *buf, size_t len);

/* Images (io/image.c). Float images are linear RGB, rows top to bottom in memory. */
typedef struct {
    uint32_t width, height;
    uint32_t channels; /* 1 or 3 */
    float *pixels;     /* width*height*channels, 0..1 for 8-bit sources */
} vl_image;
int vl_image_load(const char *path, vl_image *out, vl_err *err); /* PNG, PGM, PPM, PFM */
int vl_image_save_pfm(const char *path, const vl_image *img, vl_err *err);
/* 8-bit pixels, rows top to bottom: PNG (by extension .png), PGM (1 channel) or PPM (3). */
int vl_image_save_u8(const char *path, const uint8_t *px, uint32_t width, uint32_t height,
                     uint32_t channels, vl_err *err);
/* 0 in a build without libpng (VL_KIOSK_PNG=OFF), where PNG files are refused by name. */
int vl_image_png_supported(void);
void vl_image_free(vl_image *img);

typedef struct {
    double rmse, psnr_db, max_abs; /* on 0..1 values over all channels */
    double share_over_1_255;       /* share of pixels with any channel off by more than 1/255 */
} vl_image_diff;
int vl_image_compare(const vl_image *a, const vl_image *b, vl_image_diff *out, vl_err *err);

/* Largest image the readers accept, checked before any large allocation. */
#define VL_IMAGE_MAX_SIDE 65536u
#define VL_IMAGE_MAX_PIXELS ((uint64_t)1 << 28)
/* Decodes a PNG, PGM, PPM or PFM file held in memory (what vl_image_load does after
 * reading the file; the fuzzer's entry point). `name` only labels error messages. */
int vl_image_decode(const void *buf, size_t len, const char *name, vl_image *out, vl_err *err);

/* Installs an allocator for the core that asks the system for huge pages for large
 * arrays (the voxel copies); call at start-up, before any volume is made. */
void vl_use_huge_pages(void);

#endif
