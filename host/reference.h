/* The double-precision reference renderer: ground truth for every accuracy figure. */
#ifndef VL_REFERENCE_H
#define VL_REFERENCE_H

#include <stdint.h>
#include "scene.h"
#include "camera.h"
#include "vl_io.h"

/*
 * Solves the emission-absorption integral of DESIGN.md along each pixel's ray (the
 * camera of src/camera.h), in double precision, without early termination, with the
 * background composited behind: B_total = B + T_final * background. How it integrates
 * and how accurate it is: host/reference.c and docs/reference.md.
 */

/* Largest substep (voxels) of the Gauss rule; measured: see docs/reference.md. */
#define VL_REFERENCE_SUBSTEP_VOX 0.25

/* Called by the rendering thread after each of its rows with the rows finished so far
 * (over all threads); it decides itself how often to report. */
typedef void (*vl_reference_progress_fn)(void *ctx, uint32_t rows_done, uint32_t rows);

typedef struct {
    double substep_vox;                /* largest substep in voxels; 0 = VL_REFERENCE_SUBSTEP_VOX */
    uint32_t threads;                  /* 0 = one per core */
    vl_reference_progress_fn progress; /* NULL (default): none */
    void *progress_ctx;
} vl_reference_opts;

/* Fills the defaults above. */
void vl_reference_opts_defaults(vl_reference_opts *o);

/* What a ray's integration cost (summed over the image by vl_reference_render_stats). */
typedef struct {
    uint64_t pieces;   /* stretches between voxel-centre (or cell-face) planes */
    uint64_t skipped;  /* pieces proven empty (opacity 0 over the 8 voxels' range) */
    uint64_t substeps; /* Gauss substeps, 4 classifications each */
} vl_reference_stats;

typedef struct vl_reference vl_reference;

/* Prepares the camera and transfer function of a scene for a volume (which must
 * outlive the object). VL_ERR_ARG for an impossible camera, a non-positive unit or
 * substep, or transfer-function points out of order. */
int vl_reference_create(vl_reference **out, const vl_scene *s, const vl_raw_volume *vol,
                        const vl_reference_opts *opts);
void vl_reference_destroy(vl_reference *r);
const vl_camera *vl_reference_camera(const vl_reference *r);

/* One ray o + t d (physical units, d of unit length, t >= t_min): rgb with the background
 * composited, and the transmittance left before the background (may be NULL). */
void vl_reference_ray(const vl_reference *r, const double origin[3], const double dir[3],
                      double t_min, double rgb[3], double *transmittance,
                      vl_reference_stats *stats);
/* The ray of pixel (px, py) of the scene's camera. */
void vl_reference_pixel(const vl_reference *r, uint32_t px, uint32_t py, double rgb[3],
                        double *transmittance);

/* The effects' parts, for tests: the trilinear field in data units at a physical point
 * (clamped as the rays see it); its central-difference gradient (one voxel spacing either
 * side, data units per physical unit); the transmittance from x to the box along the
 * light, through the same extinction; the Henyey-Greenstein phase normalised to 1 over
 * the sphere. */
double vl_reference_field(const vl_reference *r, const double x[3]);
void vl_reference_gradient(const vl_reference *r, const double x[3], double g[3]);
double vl_reference_light(const vl_reference *r, const double x[3]);
double vl_reference_phase(double g, double cos_theta);

/* The whole image, width*height*3 floats, rows top to bottom, rows shared among threads
 * (the result does not depend on the thread count). 0 or a negative VL_ERR_ code. */
int vl_reference_render(const vl_scene *s, const vl_raw_volume *vol, const vl_reference_opts *opts,
                        float *rgb);
/* The same, also returning the integration cost. */
int vl_reference_render_stats(const vl_scene *s, const vl_raw_volume *vol,
                              const vl_reference_opts *opts, float *rgb, vl_reference_stats *stats);

#endif
