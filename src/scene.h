/* The scene description: what a scene file says, with defaults filled in one place. */
#ifndef VL_SCENE_H
#define VL_SCENE_H

#include "vl_types.h"

#define VL_TF_MAX_POINTS 256
#define VL_PATH_MAX 1024

typedef enum { VL_ORTHOGRAPHIC, VL_PERSPECTIVE } vl_projection;
typedef enum { VL_TRILINEAR, VL_NEAREST } vl_interpolation;
typedef enum { VL_FRONT_TO_BACK, VL_BACK_TO_FRONT } vl_order;
typedef enum { VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888 } vl_format;
typedef enum { VL_RAYCAST, VL_SHELLS } vl_algorithm;
#define VL_SIMD_AVX2 2 /* render.simd: SIMD, but 8 lanes at most */
#define VL_RAYS_AUTO 0 /* render.ray_stride: fewer rays where pixels are small (render.c) */
/* Fixed-point presets; their formats are documented in src/precision.h. */
typedef enum { VL_PRECISION_FAST, VL_PRECISION_BALANCED, VL_PRECISION_HIGH } vl_precision;

typedef struct {
    double value;   /* data units */
    double r, g, b; /* 0..1 */
    double opacity; /* per unit distance (vl_scene_transfer.unit_vox), 0..1 */
} vl_tf_point;

typedef struct {
    char file[VL_PATH_MAX]; /* as written in the scene: relative to the scene file */
    /* Headerless raw files only (has_dims set): */
    int has_dims;
    uint32_t dims[3];
    int has_type;
    vl_sample_type type;
    vl_endian endian; /* default little */
    int has_spacing;
    double spacing[3];  /* physical units per voxel; default 1 1 1 */
    uint64_t byte_skip; /* raw files: bytes before the data; default 0 */
    /* data units = slope * stored value + intercept (CT rescale); default 1 and 0 */
    double slope, intercept;
    int data_anywhere; /* NRRD data files outside the header's folder allowed; default 0 */
} vl_scene_volume;

typedef struct {
    double unit_vox; /* the distance, in voxels, the opacities refer to; default 1 */
    int n_points;
    vl_tf_point points
        [VL_TF_MAX_POINTS]; /* sorted by value (parser keeps file order; must be non-decreasing) */
} vl_scene_transfer;

typedef struct {
    vl_projection projection; /* default orthographic */
    double azimuth_deg;       /* default 0 */
    double elevation_deg;     /* default 0 */
    int distance_fit; /* 1 (default): perspective eye placed so the bounding sphere fills the fov */
    double distance;  /* physical units, eye to box centre; 0 = eye at the centre */
    double fov_deg;   /* vertical, perspective; default 30 */
    int pixel_size_fit; /* 1 (default): shorter image side spans the bounding sphere's diameter */
    double pixel_size_vox; /* orthographic: voxels per pixel */
    double roll_deg;       /* turns the image about the view direction; default 0 */
} vl_scene_camera;

typedef struct {
    uint32_t width, height;         /* default 256 x 256 */
    double step_vox;                /* sample distance in voxels; default 0.125 (see README) */
    vl_interpolation interpolation; /* default trilinear */
    vl_order order;                 /* default front-to-back */
    double termination;     /* transmittance at which a ray stops; default 0.002; 0 = never */
    uint32_t tile;          /* tile side in pixels; default 32 */
    uint32_t threads;       /* 0 (default) = one per core */
    vl_format format;       /* default rgb888 */
    int dither;             /* ordered dithering at output; default 0 */
    double background[3];   /* default 0 0 0 */
    vl_algorithm algorithm; /* default raycast */
    vl_precision precision; /* default high */
    int jitter;             /* interleaved 4x4 sample offsets against wood grain; default 0 */
    int preintegrated;      /* pre-integrated transfer function; default 0 */
    int skip_empty;         /* empty-space skipping by brick; default 1 */
    int simd;               /* SIMD sample path where the CPU has one: 0 off, 1 (the
                                 * default) the widest, VL_SIMD_AVX2 at most 8 lanes */
    uint32_t ray_stride;    /* pixels between the rays cast along each axis, the others
                             * interpolated: 1 (every pixel, the default), 2, 4 or
                             * VL_RAYS_AUTO (2 for small orthographic pixels, render.c) */
} vl_scene_render;

/* Optical effects beyond emission-absorption ([effects]); all off by default, and a
 * scene with none of them on renders with the emission-absorption loops unchanged. */
typedef struct {
    int shading;          /* Blinn-Phong lighting of the sample colour; default 0 (off) */
    double ambient;       /* default 0.3 */
    double diffuse;       /* default 0.7 */
    double specular;      /* default 0.2 */
    double shininess;     /* Blinn-Phong exponent; default 20 */
    int gradient_opacity; /* opacity scaled by the gradient magnitude; default 0 (off) */
    int scattering;       /* Blinn's single scattering of a directional light; default 0 (off) */
    double albedo;        /* 0..1; default 0.5 */
    double anisotropy;    /* Henyey-Greenstein g, -1..1 exclusive; default 0 */
    /* The direction in which the light travels, camera frame (x right, y up, z from the
     * scene towards the eye); default 0 0 -1, a headlight. Need not be normalised. */
    double light_direction[3];
    double light_color[3]; /* irradiance; may exceed 1; default 1 1 1 */
    /* Accuracy/time settings of the effects (swept by `voxlum accuracy`): */
    uint32_t gradient_bits; /* precision of the quantised gradient components */
    uint32_t light_grid;    /* voxels per light-volume cell along each axis (1, 2, 4) */
} vl_scene_effects;

typedef struct {
    vl_scene_volume volume;
    vl_scene_transfer transfer;
    vl_scene_camera camera;
    vl_scene_render render;
    vl_scene_effects effects;
} vl_scene;

/* Every default, documented above, in one place. */
void vl_scene_defaults(vl_scene *s);

/* Names as the scene file spells them. */
const char *vl_format_name(vl_format f);

#endif
