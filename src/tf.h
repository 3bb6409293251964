/* Transfer function: evaluation in data units, and the per-frame tables of the sample loops. */
#ifndef VL_TF_H
#define VL_TF_H

#include <stdint.h>
#include "scene.h"
#include "volume.h"
#include "precision.h"

/* Colour and opacity per unit distance at a value (linear between points, constant beyond). */
void vl_tf_eval(const vl_scene_transfer *tf, double value, double rgba[4]);

/* Extinction per voxel for an opacity per unit distance: -ln(1 - a) / unit_vox; +inf for a = 1. */
double vl_tf_extinction(double opacity, double unit_vox);

/* Table index of a 16-bit sample: entries sit at q = i << VL_TF_SHIFT, looked up by nearest. */
#define VL_TF_BITS 12
#define VL_TF_SHIFT (16 - VL_TF_BITS)
#define VL_TF_ROUND (1u << (VL_TF_SHIFT - 1))
#define VL_TF_ENTRIES ((1u << VL_TF_BITS) + 1)

typedef struct {
    uint32_t alpha_q30; /* opacity of one full step */
    uint32_t ca_q30[3]; /* colour times that opacity */
} vl_tf_step_entry;

typedef struct {
    uint64_t rho_q40;  /* extinction per voxel, VL_RHO_OPAQUE_Q40 for opacity 1 */
    uint32_t c_q30[3]; /* colour */
    uint32_t pad;
} vl_tf_rho_entry;

typedef struct {
    uint16_t alpha_q15; /* the Q15 presets' opacity of one full step */
    uint16_t c_q15[3];  /* colour, not premultiplied (see raycast_loops.c) */
} vl_tf_step16_entry;

/* Pre-integrated segments (Engel, Kraus and Ertl 2001): opacity and colour of a full step
 * whose value runs linearly from front to back. Entries sit at q = i << VL_PREINT_SHIFT
 * (so integer data values of 8-bit volumes are exact) and are looked up by nearest. */
#define VL_PREINT_SHIFT 8
#define VL_PREINT_ROUND (1u << (VL_PREINT_SHIFT - 1))
#define VL_PREINT_SIZE ((1u << (16 - VL_PREINT_SHIFT)) + 1)

/* The table of interior steps a frame reads, one per precision preset (precision.h):
 * fast16 (fast), step16 (balanced), step (high, and pre-integrated frames, whose skipping
 * reads it). Only that one is built, with rho (every preset's partial segments). */
typedef enum { VL_TF_FAST16, VL_TF_STEP16, VL_TF_STEP30 } vl_tf_interior;

typedef struct {
    vl_tf_step_entry step[VL_TF_ENTRIES];
    vl_tf_step16_entry step16[VL_TF_ENTRIES];
    vl_tf_step16_entry fast16[VL_FAST_TF_ENTRIES];
    vl_tf_rho_entry rho[VL_TF_ENTRIES];
    struct {
        uint32_t alpha_q30, ca_q30;
    } grey_step[VL_TF_ENTRIES]; /* step[] with one channel, built when grey (half the size) */
    double step_vox;            /* the step the table was built for */
    vl_tf_interior interior;    /* the interior table built (the others are stale) */
    int grey;                   /* every entry's three colour channels are equal */
} vl_tf_table;

/* Sub-segments per pre-integrated step, and the extinction/colour samples they visit. */
#define VL_PREINT_SUBSTEPS 32
#define VL_PREINT_FINE ((VL_PREINT_SIZE - 1) * VL_PREINT_SUBSTEPS)
typedef struct {
    double rho[VL_PREINT_FINE + 1];
    double col[VL_PREINT_FINE + 1][3];
} vl_preint_scratch;

/* Builds the pre-integrated table (VL_PREINT_SIZE^2 entries) for the step. */
void vl_tf_preint_build(vl_tf_step_entry *pre, vl_preint_scratch *scratch,
                        const vl_scene_transfer *tf, vl_value_map map, double step_vox);

/* Builds the interior table `interior`, rho, and grey_step where grey (after step), for a
 * step (voxels) under the volume's value map. */
void vl_tf_table_build(vl_tf_table *t, const vl_scene_transfer *tf, vl_value_map map,
                       double step_vox, vl_tf_interior interior);

/* The map from a volume's stored values to the data units the transfer function speaks:
 * the volume's own map, then the scene's rescale (data = slope * value + intercept).
 * VL_ERR_ARG where that is no rescale (slope not above 0, intercept not finite). */
int vl_tf_data_map(const vl_scene_volume *sv, vl_value_map stored, vl_value_map *data);

#endif
